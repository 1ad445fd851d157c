//! `cargo xtask bench [--quick] [--scenes ships,tree,balls] [--accels bsp,kd,none] [--repeats N]`:
//! the paper's Table 2, measured.
//!
//! For each scene (generated in memory by [`sahara::spd`]; parsing is not part of Table 2) and
//! each accelerator: the build time, the render time and their total at 1024x1024 with
//! reflections to depth 3 and shadows, the median and the min–max spread of `--repeats` runs
//! (each run builds the accelerator afresh and renders; the runs of the accelerators of a scene
//! are interleaved so that drift of the shared machine hits them alike). Timed runs are
//! `shade::render`; the traversal steps and intersection tests (N_TS, N_IT) come from one
//! separate counted pass (`shade::count_work`) over the same pixels.
//!
//! Rendering goes through the library as the `render` command does: `World::new`,
//! `Camera::for_scene`, `Accel::build_with` with the default parameters, `shade::render`.
//! `none` (brute force) on tree and balls would take hours: there it traces every
//! `--none-every`-th row only (default 64, in the middle of each band) through the same
//! integrator, `shade::Whitted::trace` ([`rows`]), and the render time is the time of those rows
//! times `height / rows`, marked "est.". Ships is rendered in full with `none`.
//!
//! Before it reports anything the bench checks, and fails unless, every accelerator made the
//! same image bit for bit (bsp and kd over the whole film; `none` on the sampled rows when it
//! is estimated, against the other films' rows) with the same rays of each kind, and that the
//! counted pass saw the same rays as the timed runs.
//!
//! Output: Markdown on stdout and in `target/bench/table2.md`, the records in
//! `target/bench/table2.json` (`table2-quick.*` for `--quick`, so that CI does not overwrite a
//! full run). `--update-readme` also rewrites README.md's Table 2 block and, with `--peers`, its
//! peers block between their markers ([`readme`]).

mod chart;
mod config;
mod figures;
mod host;
mod measure;
mod peers;
mod readme;
mod report;
mod rows;
mod spec;

#[cfg(test)]
mod tests;

pub use config::Args;

use anyhow::{Context, Result};
use config::Config;
use host::workspace_root;
use report::Report;
use std::path::Path;

pub fn run(args: &Args) -> Result<()> {
    if let Some(path) = &args.from_json {
        return reprint(path, args.update_readme);
    }
    let config = Config::from_args(args)?;
    if cfg!(debug_assertions) {
        eprintln!("warning: a debug build: run `cargo xtask bench` (release) for real figures");
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        pool = pool.num_threads(n as usize);
    }
    let pool = pool.build().context("cannot start the thread pool")?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("target").join("bench"));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let stem = if args.quick { "table2-quick" } else { "table2" };

    let mut peers = if args.peers {
        let job = peers::Job {
            width: config.width,
            height: config.height,
            depth: config.depth,
            threads: pool.current_num_threads() as u32,
        };
        let accels: Vec<&str> = config.accels.iter().map(|a| a.name()).collect();
        let opts = peers::Options {
            peers_dir: args.peers_dir.clone(),
            embree_bin: args.embree_bin.clone(),
            render_bin: args.render_bin.clone(),
        };
        let mut p = peers::Peers::detect(&opts, &dir, job, &accels, config.verbose)?;
        p.prepare(&config.scenes)?;
        Some(p)
    } else {
        None
    };
    let mut report = pool.install(|| {
        measure::measure_with(&config, &mut |spec, r| match peers.as_mut() {
            Some(p) => p.run_repeat(spec, r),
            None => Ok(()),
        })
    })?;
    if let Some(p) = &peers {
        report.peers = Some(p.report(&report, config.repeats)?);
    }
    let md = report.markdown();
    println!("{md}");

    let md_path = dir.join(format!("{stem}.md"));
    let json_path = dir.join(format!("{stem}.json"));
    std::fs::write(&md_path, &md).with_context(|| format!("cannot write {}", md_path.display()))?;
    let json = serde_json::to_string_pretty(&report).context("cannot encode the report")?;
    std::fs::write(&json_path, json + "\n")
        .with_context(|| format!("cannot write {}", json_path.display()))?;
    println!(
        "wrote {} and {} ({:.1} s in all)",
        md_path.display(),
        json_path.display(),
        report.bench_s
    );
    write_peer_outputs(&report, &json_path)?;
    if args.update_readme {
        readme::update(&workspace_root().join("README.md"), &report)?;
    }
    Ok(())
}

/// Beside `json_path` (`table2.json`): the peer section alone (`table2-peers.md`, for the
/// README) and the chart (`table2-peers.png`), when the report has peers.
fn write_peer_outputs(report: &Report, json_path: &Path) -> Result<()> {
    let Some(peers) = &report.peers else {
        return Ok(());
    };
    let stem = json_path
        .file_stem()
        .map_or("table2".into(), |s| s.to_string_lossy().to_string());
    let png = json_path.with_file_name(format!("{stem}-peers.png"));
    let md = json_path.with_file_name(format!("{stem}-peers.md"));
    chart::draw(peers, &png)?;
    let section = peers.markdown(&report.machine, Some(readme::PEERS_CHART));
    std::fs::write(&md, section).with_context(|| format!("cannot write {}", md.display()))?;
    println!(
        "wrote {} and {} (copy the chart to assets/docs/peers-render.png for the README)",
        md.display(),
        png.display()
    );
    Ok(())
}

/// Prints and writes the Markdown of the report saved in `path`.
fn reprint(path: &Path, update_readme: bool) -> Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let report: Report = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a bench report", path.display()))?;
    let md = report.markdown();
    println!("{md}");
    let md_path = path.with_extension("md");
    std::fs::write(&md_path, &md).with_context(|| format!("cannot write {}", md_path.display()))?;
    println!("wrote {}", md_path.display());
    write_peer_outputs(&report, path)?;
    if update_readme {
        readme::update(&workspace_root().join("README.md"), &report)?;
    }
    Ok(())
}
