//! `cargo xtask scenes [--out DIR] [--check]`: the paper's three test scenes as NFF files.
//!
//! Generates `ships`, `tree` and `balls` with [`sahara::spd`] and writes them to
//! `assets/generated/` (git-ignored), then loads each file back with `scene::nff::load` and
//! fails unless its counts are Table 1's. `--check` writes nothing: it regenerates the files in
//! memory and fails unless the files on disk are byte for byte the same (and Table 1's counts
//! hold for them).

use anyhow::{bail, ensure, Context, Result};
use sahara::scene::nff;
use sahara::spd::{Counts, PaperScene, PAPER_SCENES};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory [default: assets/generated in the workspace root].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write nothing: verify that the files in DIR are byte-identical to a fresh generation.
    #[arg(long)]
    check: bool,
}

/// The workspace root: the parent of this crate's manifest folder when it is still there (a
/// `cargo xtask` run from the source tree), else the current directory.
fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    match manifest.parent() {
        Some(root) if root.join("Cargo.toml").is_file() => root.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

pub fn run(args: &Args) -> Result<()> {
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("assets").join("generated"));
    if !args.check {
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
    }
    println!(
        "{} the paper's scenes in {}",
        if args.check { "checking" } else { "writing" },
        dir.display()
    );
    println!(
        "{:<6} {:>10} {:>9} {:>7} {:>10} {:>10} {:>10} {:>10}",
        "scene", "triangles", "spheres", "lights", "generate s", "write s", "load s", "MB"
    );
    let total = Instant::now();
    for p in &PAPER_SCENES {
        if args.check {
            check(p, &dir)?;
        } else {
            write(p, &dir)?;
        }
    }
    println!(
        "all counts equal Table 1 ({:.2} s in all)",
        total.elapsed().as_secs_f64()
    );
    if args.check {
        println!("the files on disk are byte-identical to a fresh generation");
    }
    Ok(())
}

/// Fails unless `counts` are Table 1's for `p`.
fn expect_table1(p: &PaperScene, counts: Counts, what: &str) -> Result<()> {
    ensure!(
        counts == p.table1,
        "{}: {what} has {counts}, but Table 1 says {}",
        p.name,
        p.table1
    );
    Ok(())
}

fn row(p: &PaperScene, counts: Counts, times: [f64; 3], bytes: usize) {
    println!(
        "{:<6} {:>10} {:>9} {:>7} {:>10.3} {:>10.3} {:>10.3} {:>10.1}",
        p.name,
        counts.triangles,
        counts.spheres,
        counts.lights,
        times[0],
        times[1],
        times[2],
        bytes as f64 / 1e6
    );
}

fn write(p: &PaperScene, dir: &Path) -> Result<()> {
    let start = Instant::now();
    let scene = p.generate();
    let generate = start.elapsed().as_secs_f64();
    expect_table1(p, Counts::of(&scene), "the generated scene")?;

    let path = dir.join(p.file_name());
    let temp = dir.join(format!("{}.tmp", p.file_name()));
    let start = Instant::now();
    let file = std::fs::File::create(&temp)
        .with_context(|| format!("cannot create {}", temp.display()))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    nff::write_to(&scene, &mut w)
        .and_then(|()| w.flush())
        .with_context(|| format!("cannot write {}", temp.display()))?;
    drop(w);
    std::fs::rename(&temp, &path)
        .with_context(|| format!("cannot move {} to {}", temp.display(), path.display()))?;
    let written = start.elapsed().as_secs_f64();
    drop(scene);

    let start = Instant::now();
    let loaded =
        nff::load(&path).with_context(|| format!("cannot load back {}", path.display()))?;
    let load = start.elapsed().as_secs_f64();
    let counts = Counts::of(&loaded);
    expect_table1(p, counts, &format!("{} as loaded back", path.display()))?;
    let bytes = std::fs::metadata(&path)
        .map(|m| m.len() as usize)
        .unwrap_or(0);
    row(p, counts, [generate, written, load], bytes);
    Ok(())
}

fn check(p: &PaperScene, dir: &Path) -> Result<()> {
    let start = Instant::now();
    let scene = p.generate();
    let generate = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let mut fresh = Vec::new();
    nff::write_to(&scene, &mut fresh).context("writing to memory")?;
    let written = start.elapsed().as_secs_f64();
    drop(scene);

    let path = dir.join(p.file_name());
    let on_disk = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            bail!(
                "{} is missing: run `cargo xtask scenes` to generate it",
                path.display()
            )
        }
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    if on_disk != fresh {
        let at = on_disk
            .iter()
            .zip(&fresh)
            .position(|(a, b)| a != b)
            .unwrap_or(on_disk.len().min(fresh.len()));
        let line = 1 + fresh[..at].iter().filter(|&&b| b == b'\n').count();
        bail!(
            "{} differs from a fresh generation (first at byte {at}, line {line}; {} bytes on disk, {} generated): run `cargo xtask scenes` to regenerate it",
            path.display(),
            on_disk.len(),
            fresh.len()
        );
    }
    let start = Instant::now();
    let text = std::str::from_utf8(&fresh).context("the NFF writer emits ASCII")?;
    let loaded =
        nff::parse(text, &path).with_context(|| format!("cannot parse {}", path.display()))?;
    let load = start.elapsed().as_secs_f64();
    let counts = Counts::of(&loaded);
    expect_table1(p, counts, &path.display().to_string())?;
    row(p, counts, [generate, written, load], fresh.len());
    Ok(())
}
