//! `cargo xtask bench --peers`: sahara against the peer renderers of `../shared/peers`
//! (POV-Ray 3.7 and the Whitted renderer on Embree 3) on the same NFF files, the same job.
//!
//! Each renderer runs as a child process on the scene file the peers read (the paper's scenes
//! are `assets/generated/{ships,tree,balls}.nff`, as `cargo xtask scenes` writes them; they are
//! checked byte for byte against a fresh generation and rewritten when missing or stale; reduced
//! scenes go to `<out>/peers/`), once per repeat, right after sahara's in-process Table 2 runs of
//! that repeat, so that drift of the shared machine hits all of them alike:
//!
//! - sahara: the `render` binary (`--accel bsp` and `--accel kd`, `--linear-png`, `--stats`),
//!   for its peak memory, its process time and the image the peers are compared with;
//! - POV-Ray: `povray` on the SDL `nff2pov.py` makes of the file (`max_trace_level` = depth + 1);
//! - Embree: `embree_whitted` (built by `build_embree.sh`).
//!
//! Every child runs under `/usr/bin/time -v` (peak resident set size) when it is there. The peers'
//! own parse, build and render times are read from what they print, as `run_bench.sh` reads them
//! ([`parse_povray`], [`parse_embree`]); sahara's build and render are the in-process Table 2
//! medians of the same run (the `render` binary's own figures are kept beside them).
//!
//! A peer that is not installed is left out with a one-line hint; `--peers` never fails for
//! that. One that is installed and fails is an error.

use crate::bench::report::{secs, sig3, Machine, Report, Spread};
use crate::bench::SceneSpec;
use anyhow::{bail, ensure, Context, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// Where the peers are and what runs sahara.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// `../shared/peers` (nff2pov.py, build_embree.sh).
    pub peers_dir: Option<PathBuf>,
    /// The Embree peer binary [default: $EMBREE_BIN, else /tmp/peers_bin/embree_whitted].
    pub embree_bin: Option<PathBuf>,
    /// sahara's `render` binary [default: built with `cargo build --release -p render`].
    pub render_bin: Option<PathBuf>,
}

/// The job every renderer is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Job {
    pub width: u32,
    pub height: u32,
    /// Mirror bounces after the primary ray.
    pub depth: u32,
    pub threads: u32,
}

/// The renderers of the peer table, in its order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Renderer {
    SaharaBsp,
    SaharaKd,
    PovRay,
    Embree,
}

pub const RENDERERS: [Renderer; 4] = [
    Renderer::SaharaBsp,
    Renderer::SaharaKd,
    Renderer::PovRay,
    Renderer::Embree,
];

impl Renderer {
    /// The key in the JSON and in file names.
    pub fn key(self) -> &'static str {
        match self {
            Renderer::SaharaBsp => "sahara-bsp",
            Renderer::SaharaKd => "sahara-kd",
            Renderer::PovRay => "povray",
            Renderer::Embree => "embree",
        }
    }

    /// The name in tables and charts.
    pub fn label(self) -> &'static str {
        match self {
            Renderer::SaharaBsp => "sahara BSP",
            Renderer::SaharaKd => "sahara kd",
            Renderer::PovRay => "POV-Ray",
            Renderer::Embree => "Embree",
        }
    }

    pub fn from_key(key: &str) -> Option<Renderer> {
        RENDERERS.into_iter().find(|r| r.key() == key)
    }

    fn is_sahara(self) -> bool {
        matches!(self, Renderer::SaharaBsp | Renderer::SaharaKd)
    }

    /// The Table 2 accelerator of a sahara renderer.
    fn accel(self) -> Option<&'static str> {
        match self {
            Renderer::SaharaBsp => Some("bsp"),
            Renderer::SaharaKd => Some("kd"),
            _ => None,
        }
    }

    /// Its image file in the work folder.
    fn image_name(self, stem: &str) -> String {
        match self {
            Renderer::Embree => format!("{stem}.embree.ppm"),
            r => format!("{stem}.{}.png", r.key()),
        }
    }
}

/// What a renderer reported of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reported {
    /// Reading the scene (POV-Ray: parsing, which includes building its meshes).
    pub parse_s: Option<f64>,
    /// Embree: copying the geometry into its buffers (`setup_s`), before `build_s`.
    pub setup_s: Option<f64>,
    /// The acceleration structure (POV-Ray: "Bounding Time"; Embree: `rtcCommitScene`).
    pub build_s: f64,
    pub render_s: f64,
    /// All rays (POV-Ray: "Rays" plus "Shadow Ray Tests").
    pub rays: u64,
}

/// The seconds in `(... seconds)` of a POV-Ray time line.
fn paren_seconds(line: &str) -> Option<f64> {
    let end = line.rfind(" seconds)")?;
    let start = line[..end].rfind('(')?;
    line[start + 1..end].trim().parse().ok()
}

/// POV-Ray 3.7's statistics (stdout and stderr, with carriage returns): "Parse Time",
/// "Bounding Time", "Trace Time" (the figures in parentheses), "Rays:" and "Shadow Ray Tests:".
pub fn parse_povray(log: &str) -> Result<Reported> {
    let (mut parse, mut bound, mut trace, mut rays, mut shadow) = (None, None, None, None, None);
    for line in log.split(['\r', '\n']) {
        let l = line.trim_start();
        if l.starts_with("Parse Time:") {
            parse = paren_seconds(l);
        } else if l.starts_with("Bounding Time:") {
            bound = paren_seconds(l);
        } else if l.starts_with("Trace Time:") {
            trace = paren_seconds(l);
        } else if let Some(rest) = line.strip_prefix("Rays:") {
            rays = rest
                .split_whitespace()
                .next()
                .and_then(|t| t.parse::<u64>().ok());
        } else if let Some(rest) = line.strip_prefix("Shadow Ray Tests:") {
            shadow = rest
                .split_whitespace()
                .next()
                .and_then(|t| t.parse::<u64>().ok());
        }
    }
    let need = |v: Option<f64>, what: &str| v.with_context(|| format!("POV-Ray printed no {what}"));
    Ok(Reported {
        parse_s: Some(need(parse, "Parse Time")?),
        setup_s: None,
        build_s: need(bound, "Bounding Time")?,
        render_s: need(trace, "Trace Time")?,
        rays: rays.context("POV-Ray printed no Rays")? + shadow.unwrap_or(0),
    })
}

/// embree_whitted's report: `parse_s`, `setup_s`, `build_s`, `render_s` lines and `rays primary
/// P shadow S reflect R total T`.
pub fn parse_embree(log: &str) -> Result<Reported> {
    let mut r = Reported::default();
    let (mut build, mut render, mut rays) = (None, None, None);
    for line in log.lines() {
        let mut t = line.split_whitespace();
        let key = t.next();
        let value = t.next();
        let num = || value.and_then(|v| v.parse::<f64>().ok());
        match key {
            Some("parse_s") => r.parse_s = num(),
            Some("setup_s") => r.setup_s = num(),
            Some("build_s") => build = num(),
            Some("render_s") => render = num(),
            Some("rays") => {
                let words: Vec<&str> = line.split_whitespace().collect();
                rays = words
                    .iter()
                    .position(|&w| w == "total")
                    .and_then(|i| words.get(i + 1))
                    .and_then(|v| v.parse::<u64>().ok());
            }
            _ => {}
        }
    }
    r.build_s = build.context("the Embree peer printed no build_s")?;
    r.render_s = render.context("the Embree peer printed no render_s")?;
    r.rays = rays.context("the Embree peer printed no ray total")?;
    Ok(r)
}

/// sahara's `render --stats` document: `accel.build_seconds`, `render.seconds`, `render.rays`.
pub fn parse_sahara_stats(json: &str) -> Result<Reported> {
    let v: serde_json::Value = serde_json::from_str(json).context("not JSON")?;
    let f = |a: &str, b: &str| {
        v[a][b]
            .as_f64()
            .with_context(|| format!("no {a}.{b} in the statistics"))
    };
    let rays = &v["render"]["rays"];
    let mut total = 0;
    for k in ["primary", "shadow", "reflection"] {
        total += rays[k]
            .as_u64()
            .with_context(|| format!("no render.rays.{k} in the statistics"))?;
    }
    Ok(Reported {
        parse_s: None,
        setup_s: None,
        build_s: f("accel", "build_seconds")?,
        render_s: f("render", "seconds")?,
        rays: total,
    })
}

/// The peak resident set size in KiB from GNU time's `-v` report.
pub fn parse_time_v(text: &str) -> Option<u64> {
    text.lines().find_map(|l| {
        l.trim()
            .strip_prefix("Maximum resident set size (kbytes):")
            .and_then(|v| v.trim().parse().ok())
    })
}

/// A binary PPM (P6, 8 bits): width, height and the RGB bytes.
pub fn parse_ppm(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>)> {
    let mut pos = 0;
    let mut fields = Vec::new();
    while fields.len() < 4 {
        while pos < bytes.len() && (bytes[pos].is_ascii_whitespace() || bytes[pos] == b'#') {
            if bytes[pos] == b'#' {
                while pos < bytes.len() && bytes[pos] != b'\n' {
                    pos += 1;
                }
            } else {
                pos += 1;
            }
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        ensure!(pos > start, "a truncated PPM header");
        fields.push(std::str::from_utf8(&bytes[start..pos]).context("a PPM header")?);
    }
    ensure!(fields[0] == "P6", "not a binary PPM (P6)");
    let num = |s: &str| s.parse::<u32>().context("a PPM header number");
    let (w, h, max) = (num(fields[1])?, num(fields[2])?, num(fields[3])?);
    ensure!(max == 255, "a PPM with maxval {max} (255 expected)");
    pos += 1; // the single whitespace after maxval
    let n = w as usize * h as usize * 3;
    ensure!(bytes.len() >= pos + n, "a truncated PPM ({w}x{h})");
    Ok((w, h, bytes[pos..pos + n].to_vec()))
}

/// How far apart two 8-bit RGB images are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImageDiff {
    pub scene: String,
    pub a: String,
    pub b: String,
    /// Mean absolute difference per 8-bit channel.
    pub mean_abs_diff: f64,
    /// Share of the pixels whose largest channel difference exceeds 10 (as imgdiff.py counts).
    pub frac_pixels_over_10: f64,
    pub max_diff: u8,
}

/// Compares two RGB8 buffers of the same size.
pub fn diff_rgb8(a: &[u8], b: &[u8]) -> Result<(f64, f64, u8)> {
    ensure!(
        a.len() == b.len() && a.len().is_multiple_of(3) && !a.is_empty(),
        "images of different sizes ({} and {} bytes)",
        a.len(),
        b.len()
    );
    let (mut sum, mut over, mut max) = (0u64, 0u64, 0u8);
    for (pa, pb) in a.chunks_exact(3).zip(b.chunks_exact(3)) {
        let mut m = 0;
        for (x, y) in pa.iter().zip(pb) {
            let d = x.abs_diff(*y);
            sum += u64::from(d);
            m = m.max(d);
        }
        max = max.max(m);
        over += u64::from(m > 10);
    }
    Ok((
        sum as f64 / a.len() as f64,
        over as f64 / (a.len() / 3) as f64,
        max,
    ))
}

/// An image file as RGB8 (PPM by its extension, anything else through `image`).
fn read_rgb8(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    if path.extension().is_some_and(|e| e == "ppm") {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        return parse_ppm(&bytes).with_context(|| path.display().to_string());
    }
    let img = image::open(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .to_rgb8();
    Ok((img.width(), img.height(), img.into_raw()))
}

/// One renderer on one scene over the repeats: medians (and spreads).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PeerRecord {
    pub scene: String,
    /// `sahara-bsp`, `sahara-kd`, `povray`, `embree`.
    pub renderer: String,
    pub runs: u32,
    /// What the ratios use. Peers: their own reports; sahara: the in-process Table 2 medians of
    /// the same run (the `render` binary's own when Table 2 did not measure that accelerator).
    pub build_s: Spread,
    pub render_s: Spread,
    /// Median over the runs of build + render.
    pub total_s: f64,
    /// Reading the scene, as the renderer reports it (sahara's `render` does not).
    pub parse_s: Option<Spread>,
    /// Embree's geometry buffer setup before its build.
    pub setup_s: Option<Spread>,
    /// For sahara: the `render` binary's own build and render figures.
    pub process_build_s: Option<Spread>,
    pub process_render_s: Option<Spread>,
    /// Wall time of the whole process (reading the file, building, rendering, writing).
    pub wall_s: Spread,
    /// Median peak resident set size (`/usr/bin/time -v`), MiB.
    pub peak_rss_mib: Option<f64>,
    /// All rays of one run, as the renderer counts them.
    pub rays: u64,
}

/// sahara over a peer, for one scene (below 1: sahara is faster or smaller).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Ratio {
    pub scene: String,
    pub ours: String,
    pub peer: String,
    /// `None` where the peer reports zero (POV-Ray's bounding time on meshes).
    pub build: Option<f64>,
    pub render: Option<f64>,
    pub total: Option<f64>,
    pub peak_memory: Option<f64>,
}

/// `a / b` when that is a finite number.
fn div(a: f64, b: f64) -> Option<f64> {
    Some(a / b).filter(|x| x.is_finite())
}

/// The peer part of a bench report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PeerReport {
    pub job: Job,
    pub repeats: u32,
    /// Peers left out, with what to do about it.
    pub missing: Vec<String>,
    /// The scene file every renderer read, per scene.
    pub scene_files: Vec<(String, String)>,
    pub records: Vec<PeerRecord>,
    pub ratios: Vec<Ratio>,
    pub image_diffs: Vec<ImageDiff>,
    pub notes: Vec<String>,
}

/// One run's figures.
#[derive(Clone, Copy, Debug)]
struct Sample {
    reported: Reported,
    wall_s: f64,
    peak_rss_kib: Option<u64>,
}

/// A scene as the children see it.
#[derive(Clone, Debug)]
struct SceneFiles {
    name: String,
    /// File names in the work folder share this stem.
    stem: String,
    nff: PathBuf,
    pov: Option<PathBuf>,
}

/// The tools found and the runs so far.
#[derive(Debug)]
pub struct Peers {
    job: Job,
    work: PathBuf,
    render: PathBuf,
    povray: Option<PathBuf>,
    nff2pov: Option<PathBuf>,
    embree: Option<PathBuf>,
    time: Option<PathBuf>,
    /// sahara accelerators to run as children (of bsp and kd, those Table 2 runs).
    sahara: Vec<Renderer>,
    missing: Vec<String>,
    scenes: Vec<SceneFiles>,
    samples: Vec<(String, Renderer, Sample)>,
    verbose: bool,
}

/// `name` on the PATH.
fn which(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// Builds sahara's `render` binary (release) and returns its path.
fn build_render() -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "build",
            "--release",
            "-p",
            "render",
            "--message-format=json-render-diagnostics",
        ])
        .current_dir(crate::bench::workspace_root())
        .stderr(Stdio::inherit())
        .output()
        .context("cannot run cargo to build the render binary")?;
    ensure!(
        out.status.success(),
        "cargo build --release -p render failed"
    );
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if v["reason"] == "compiler-artifact" && v["target"]["name"] == "render" {
            if let Some(exe) = v["executable"].as_str() {
                return Ok(PathBuf::from(exe));
            }
        }
    }
    bail!("cargo built no render executable")
}

impl Peers {
    /// Finds the peers (a hint for each one missing) and sahara's `render` binary.
    pub fn detect(
        opts: &Options,
        out_dir: &Path,
        job: Job,
        accels: &[&str],
        verbose: bool,
    ) -> Result<Peers> {
        let root = crate::bench::workspace_root();
        let peers_dir = opts
            .peers_dir
            .clone()
            .unwrap_or_else(|| root.join("..").join("shared").join("peers"));
        let mut missing = Vec::new();
        let nff2pov = peers_dir.join("nff2pov.py");
        let python = which("python3");
        let povray = match (which("povray"), python.is_some(), nff2pov.is_file()) {
            (Some(p), true, true) => Some(p),
            (None, _, _) => {
                missing.push(
                    "POV-Ray: `povray` is not on the PATH (apt-get install -y povray)".into(),
                );
                None
            }
            (Some(_), false, _) => {
                missing.push("POV-Ray: python3 (for nff2pov.py) is not on the PATH".into());
                None
            }
            (Some(_), true, false) => {
                missing.push(format!(
                    "POV-Ray: {} is missing (--peers-dir)",
                    nff2pov.display()
                ));
                None
            }
        };
        let embree_bin = opts
            .embree_bin
            .clone()
            .or_else(|| std::env::var_os("EMBREE_BIN").map(PathBuf::from))
            .unwrap_or_else(|| PathBuf::from("/tmp/peers_bin/embree_whitted"));
        let embree = if embree_bin.is_file() {
            Some(embree_bin)
        } else {
            missing.push(format!(
                "Embree: {} is missing (run {})",
                embree_bin.display(),
                peers_dir.join("build_embree.sh").display()
            ));
            None
        };
        let time = Some(PathBuf::from("/usr/bin/time")).filter(|p| p.is_file());
        if time.is_none() {
            missing.push(
                "peak memory: /usr/bin/time is missing (apt-get install -y time)".to_string(),
            );
        }
        let render = match &opts.render_bin {
            Some(p) => p.clone(),
            None => build_render()?,
        };
        ensure!(render.is_file(), "no render binary at {}", render.display());
        let sahara = [Renderer::SaharaBsp, Renderer::SaharaKd]
            .into_iter()
            .filter(|r| r.accel().is_some_and(|a| accels.contains(&a)))
            .collect();
        let work = out_dir.join("peers");
        std::fs::create_dir_all(work.join("logs"))
            .with_context(|| format!("cannot create {}", work.display()))?;
        for m in &missing {
            eprintln!("peers: {m}; left out");
        }
        Ok(Peers {
            job,
            work,
            render,
            povray,
            nff2pov: Some(nff2pov),
            embree,
            time,
            sahara,
            missing,
            scenes: Vec::new(),
            samples: Vec::new(),
            verbose,
        })
    }

    fn renderers(&self) -> Vec<Renderer> {
        let mut v = self.sahara.clone();
        if self.povray.is_some() {
            v.push(Renderer::PovRay);
        }
        if self.embree.is_some() {
            v.push(Renderer::Embree);
        }
        v
    }

    /// Writes (or checks) every scene's NFF file and converts it for POV-Ray; nothing timed.
    pub fn prepare(&mut self, specs: &[SceneSpec]) -> Result<()> {
        for spec in specs {
            let name = spec.name.to_string();
            let scene = spec.generate();
            let mut fresh = Vec::new();
            sahara::scene::nff::write_to(&scene, &mut fresh).context("writing NFF to memory")?;
            drop(scene);
            let (nff, stem) = if spec.is_paper_size() {
                let dir = crate::bench::workspace_root()
                    .join("assets")
                    .join("generated");
                (dir.join(format!("{name}.nff")), name.clone())
            } else {
                let stem = format!("{name}-{}", spec.size_factor);
                (self.work.join(format!("{stem}.nff")), stem)
            };
            let same = std::fs::read(&nff).is_ok_and(|b| b == fresh);
            if !same {
                if let Some(dir) = nff.parent() {
                    std::fs::create_dir_all(dir)
                        .with_context(|| format!("cannot create {}", dir.display()))?;
                }
                eprintln!(
                    "peers: writing {} (missing or not what `cargo xtask scenes` writes now)",
                    nff.display()
                );
                std::fs::write(&nff, &fresh)
                    .with_context(|| format!("cannot write {}", nff.display()))?;
            }
            let pov = match (&self.povray, &self.nff2pov) {
                (Some(_), Some(script)) => {
                    let pov = self.work.join(format!("{stem}.pov"));
                    let out = Command::new("python3")
                        .arg(script)
                        .arg(&nff)
                        .arg(&pov)
                        .output()
                        .context("cannot run python3 nff2pov.py")?;
                    ensure!(
                        out.status.success(),
                        "nff2pov.py {} failed: {}",
                        nff.display(),
                        String::from_utf8_lossy(&out.stderr)
                    );
                    // nff2pov.py writes max_trace_level 4 (the primary ray and 3 bounces).
                    let text = std::fs::read_to_string(&pov)?;
                    let level = format!("max_trace_level {}", self.job.depth + 1);
                    ensure!(
                        text.contains("max_trace_level 4"),
                        "{}: no max_trace_level 4 to set",
                        pov.display()
                    );
                    if self.job.depth != 3 {
                        std::fs::write(&pov, text.replacen("max_trace_level 4", &level, 1))?;
                    }
                    Some(pov)
                }
                _ => None,
            };
            self.scenes.push(SceneFiles {
                name,
                stem,
                nff,
                pov,
            });
        }
        Ok(())
    }

    /// Runs every renderer once on `spec` (repeat `r`, from 0).
    pub fn run_repeat(&mut self, spec: &SceneSpec, r: u32) -> Result<()> {
        let name = spec.name.to_string();
        let files = self
            .scenes
            .iter()
            .find(|s| s.name == name)
            .cloned()
            .with_context(|| format!("{name} was not prepared"))?;
        for renderer in self.renderers() {
            let sample = self.run_one(&files, renderer, r)?;
            if self.verbose {
                eprintln!(
                    "  {name} {:<10} run {}: build {:.3} s, render {:.3} s, process {:.2} s, peak {}",
                    renderer.label(),
                    r + 1,
                    sample.reported.build_s,
                    sample.reported.render_s,
                    sample.wall_s,
                    sample
                        .peak_rss_kib
                        .map_or("–".to_string(), |k| format!("{:.0} MiB", k as f64 / 1024.0))
                );
            }
            self.samples.push((name.clone(), renderer, sample));
        }
        Ok(())
    }

    fn run_one(&self, files: &SceneFiles, renderer: Renderer, r: u32) -> Result<Sample> {
        let job = self.job;
        let tag = format!("{}.{}.{}", files.stem, renderer.key(), r + 1);
        let log_path = self.work.join("logs").join(format!("{tag}.log"));
        let time_path = self.work.join("logs").join(format!("{tag}.time"));
        let stats_path = self
            .work
            .join(format!("{}.{}.json", files.stem, renderer.key()));
        let image = renderer.image_name(&files.stem);
        let (program, args): (PathBuf, Vec<String>) = match renderer {
            Renderer::SaharaBsp | Renderer::SaharaKd => (
                self.render.clone(),
                vec![
                    files.nff.display().to_string(),
                    "-o".into(),
                    image,
                    "--linear-png".into(),
                    "--accel".into(),
                    renderer.accel().unwrap_or("kd").into(),
                    "--threads".into(),
                    job.threads.to_string(),
                    "--depth".into(),
                    job.depth.to_string(),
                    "--width".into(),
                    job.width.to_string(),
                    "--height".into(),
                    job.height.to_string(),
                    "--quiet".into(),
                    "--stats".into(),
                    stats_path.display().to_string(),
                ],
            ),
            Renderer::PovRay => (
                self.povray.clone().context("no povray")?,
                vec![
                    format!(
                        "+I{}",
                        files.pov.as_ref().context("no .pov file")?.display()
                    ),
                    format!("+O{image}"),
                    format!("+W{}", job.width),
                    format!("+H{}", job.height),
                    "-D".into(),
                    "-V".into(),
                    format!("+WT{}", job.threads),
                    "File_Gamma=1.0".into(),
                ],
            ),
            Renderer::Embree => (
                self.embree.clone().context("no Embree peer")?,
                vec![
                    files.nff.display().to_string(),
                    "-w".into(),
                    job.width.to_string(),
                    "-h".into(),
                    job.height.to_string(),
                    "-t".into(),
                    job.threads.to_string(),
                    "-d".into(),
                    job.depth.to_string(),
                    "-o".into(),
                    image,
                ],
            ),
        };
        let log = std::fs::File::create(&log_path)
            .with_context(|| format!("cannot create {}", log_path.display()))?;
        let mut cmd = match &self.time {
            Some(time) => {
                let mut c = Command::new(time);
                c.arg("-v").arg("-o").arg(&time_path).arg(&program);
                c
            }
            None => Command::new(&program),
        };
        // POV-Ray may only write below its working folder: every output is named relative to it.
        cmd.args(&args)
            .current_dir(&self.work)
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log);
        let t = Instant::now();
        let status = cmd
            .status()
            .with_context(|| format!("cannot run {}", program.display()))?;
        let wall_s = t.elapsed().as_secs_f64();
        let text = std::fs::read_to_string(&log_path).unwrap_or_default();
        if !status.success() {
            let tail: Vec<&str> = text.lines().rev().take(5).collect();
            bail!(
                "{} failed on {} ({status}); {}:\n{}",
                renderer.label(),
                files.nff.display(),
                log_path.display(),
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            );
        }
        let reported = match renderer {
            Renderer::PovRay => parse_povray(&text),
            Renderer::Embree => parse_embree(&text),
            _ => std::fs::read_to_string(&stats_path)
                .with_context(|| format!("cannot read {}", stats_path.display()))
                .and_then(|j| parse_sahara_stats(&j)),
        }
        .with_context(|| format!("{}: {}", renderer.label(), log_path.display()))?;
        let peak_rss_kib = self
            .time
            .as_ref()
            .and_then(|_| std::fs::read_to_string(&time_path).ok())
            .and_then(|t| parse_time_v(&t));
        Ok(Sample {
            reported,
            wall_s,
            peak_rss_kib,
        })
    }

    /// Medians, ratios and image differences; `table2` gives sahara's in-process figures.
    pub fn report(&self, table2: &Report, repeats: u32) -> Result<PeerReport> {
        let mut records = Vec::new();
        let mut image_diffs = Vec::new();
        for files in &self.scenes {
            for renderer in self.renderers() {
                let runs: Vec<&Sample> = self
                    .samples
                    .iter()
                    .filter(|(s, r, _)| *s == files.name && *r == renderer)
                    .map(|(_, _, x)| x)
                    .collect();
                if runs.is_empty() {
                    continue;
                }
                let spread = |f: &dyn Fn(&Sample) -> f64| {
                    Spread::of(&runs.iter().map(|s| f(s)).collect::<Vec<_>>())
                };
                let opt_spread = |f: &dyn Fn(&Sample) -> Option<f64>| {
                    let v: Option<Vec<f64>> = runs.iter().map(|s| f(s)).collect();
                    v.map(|v| Spread::of(&v))
                };
                let p_build = spread(&|s| s.reported.build_s);
                let p_render = spread(&|s| s.reported.render_s);
                let p_total = spread(&|s| s.reported.build_s + s.reported.render_s).median;
                let in_process = renderer.accel().and_then(|a| {
                    table2
                        .records
                        .iter()
                        .find(|r| r.scene == files.name && r.accel == a)
                });
                let (build_s, render_s, total_s) = match in_process {
                    Some(rec) => (rec.build_s, rec.render_s, rec.total_s),
                    None => (p_build, p_render, p_total),
                };
                let rss: Option<Vec<f64>> = runs
                    .iter()
                    .map(|s| s.peak_rss_kib.map(|k| k as f64 / 1024.0))
                    .collect();
                records.push(PeerRecord {
                    scene: files.name.clone(),
                    renderer: renderer.key().to_string(),
                    runs: runs.len() as u32,
                    build_s,
                    render_s,
                    total_s,
                    parse_s: opt_spread(&|s| s.reported.parse_s),
                    setup_s: opt_spread(&|s| s.reported.setup_s),
                    process_build_s: renderer.is_sahara().then_some(p_build),
                    process_render_s: renderer.is_sahara().then_some(p_render),
                    wall_s: spread(&|s| s.wall_s),
                    peak_rss_mib: rss.map(|v| Spread::of(&v).median),
                    rays: runs[0].reported.rays,
                });
            }
            let renderers = self.renderers();
            let pairs = [
                (Renderer::SaharaKd, Renderer::Embree),
                (Renderer::PovRay, Renderer::Embree),
                (Renderer::SaharaKd, Renderer::PovRay),
            ];
            for (a, b) in pairs {
                if !(renderers.contains(&a) && renderers.contains(&b)) {
                    continue;
                }
                let (pa, pb) = (
                    self.work.join(a.image_name(&files.stem)),
                    self.work.join(b.image_name(&files.stem)),
                );
                let (wa, ha, ia) = read_rgb8(&pa)?;
                let (wb, hb, ib) = read_rgb8(&pb)?;
                ensure!(
                    (wa, ha) == (wb, hb),
                    "{} is {wa}x{ha}, {} {wb}x{hb}",
                    pa.display(),
                    pb.display()
                );
                let (mean, frac, max) = diff_rgb8(&ia, &ib)?;
                image_diffs.push(ImageDiff {
                    scene: files.name.clone(),
                    a: a.key().to_string(),
                    b: b.key().to_string(),
                    mean_abs_diff: mean,
                    frac_pixels_over_10: frac,
                    max_diff: max,
                });
            }
        }
        let ratios = ratios(&records);
        let mut notes = vec![
            format!(
                "Every renderer ran the same job on the same NFF file: {}x{}, one primary ray per \
                 pixel, hard shadows, mirror reflections to depth {}, {} threads; POV-Ray reads \
                 it through nff2pov.py (max_trace_level {}). Each repeat ran sahara's in-process \
                 Table 2 runs, then the `render` binary (bsp, kd), POV-Ray and Embree as child \
                 processes, one after the other; figures are medians of {repeats} runs.",
                self.job.width,
                self.job.height,
                self.job.depth,
                self.job.threads,
                self.job.depth + 1
            ),
            "Build, render, total: sahara's are its in-process Table 2 medians (the render \
             binary's own figures are in the JSON); the peers' are what they print: POV-Ray's \
             Bounding Time and Trace Time (its Parse Time, which includes building its meshes, \
             is in the parse column), Embree's rtcCommitScene (its geometry buffer setup is in \
             the JSON) and render time. Total = build + render, parsing excluded, as in Table 2."
                .to_string(),
            "Process: wall time of the whole child process (reading the file, building, \
             rendering, writing the image). Peak memory: its maximum resident set size from \
             /usr/bin/time -v (MiB)."
                .to_string(),
            "Ratios are sahara over the peer: below 1 sahara is faster (or smaller).".to_string(),
        ];
        if self.povray.is_some() {
            notes.push(
                "Rays are counted by each renderer; POV-Ray counts some last-level mirror rays it \
                 never traces and its shadow ray tests include cache hits, so its totals run high."
                    .to_string(),
            );
        }
        Ok(PeerReport {
            job: self.job,
            repeats,
            missing: self.missing.clone(),
            scene_files: self
                .scenes
                .iter()
                .map(|s| (s.name.clone(), s.nff.display().to_string()))
                .collect(),
            records,
            ratios,
            image_diffs,
            notes,
        })
    }
}

/// sahara (bsp, kd) over each peer, per scene.
pub fn ratios(records: &[PeerRecord]) -> Vec<Ratio> {
    let mut out = Vec::new();
    let find = |scene: &str, r: Renderer| {
        records
            .iter()
            .find(|x| x.scene == scene && x.renderer == r.key())
    };
    let mut scenes: Vec<&str> = Vec::new();
    for r in records {
        if !scenes.contains(&r.scene.as_str()) {
            scenes.push(&r.scene);
        }
    }
    for scene in scenes {
        for ours in [Renderer::SaharaKd, Renderer::SaharaBsp] {
            for peer in [Renderer::PovRay, Renderer::Embree] {
                let (Some(a), Some(b)) = (find(scene, ours), find(scene, peer)) else {
                    continue;
                };
                out.push(Ratio {
                    scene: scene.to_string(),
                    ours: ours.key().to_string(),
                    peer: peer.key().to_string(),
                    build: div(a.build_s.median, b.build_s.median),
                    render: div(a.render_s.median, b.render_s.median),
                    total: div(a.total_s, b.total_s),
                    peak_memory: a
                        .peak_rss_mib
                        .zip(b.peak_rss_mib)
                        .and_then(|(x, y)| div(x, y)),
                });
            }
        }
    }
    out
}

/// A ratio for a table cell: `0.42x`.
pub fn ratio(x: f64) -> String {
    if !x.is_finite() {
        "–".to_string()
    } else if x >= 100.0 {
        format!("{x:.0}x")
    } else if x >= 10.0 {
        format!("{x:.1}x")
    } else {
        format!("{x:.2}x")
    }
}

/// Seconds for a cell; a reported zero (POV-Ray's bounding of a scene of meshes) stays "0".
fn cell(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else {
        secs(x)
    }
}

fn label_of(key: &str) -> &str {
    match Renderer::from_key(key) {
        Some(r) => r.label(),
        None => key,
    }
}

impl PeerReport {
    /// The peer tables as Markdown, ready for the README's "Against the peers" section.
    pub fn markdown(&self, machine: &Machine, chart: Option<&str>) -> String {
        let mut s = String::new();
        let j = &self.job;
        let _ = writeln!(
            s,
            "### Against the peers: {}x{}, reflections to depth {}, shadows, {} threads",
            j.width, j.height, j.depth, j.threads
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "Measured {} with `cargo xtask bench --peers` on {} cores ({}), commit {}, load \
             average {:.2} before and {:.2} after (1 min). Seconds (memory in MiB), median of {} \
             runs.",
            machine.date,
            machine.cores,
            machine.cpu,
            machine.git_commit,
            machine.load_before[0],
            machine.load_after[0],
            self.repeats
        );
        for m in &self.missing {
            let _ = writeln!(s, "\nLeft out: {m}.");
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "| scene | renderer | parse | build | render | total | process | peak memory | rays |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|");
        let mut last = "";
        for r in &self.records {
            let scene = if r.scene == last {
                String::new()
            } else {
                format!("{} ", r.scene)
            };
            last = &r.scene;
            let _ = writeln!(
                s,
                "| {scene}| {} | {} | {} | {} | {} | {} | {} | {} M |",
                label_of(&r.renderer),
                r.parse_s.map_or("–".to_string(), |p| cell(p.median)),
                cell(r.build_s.median),
                cell(r.render_s.median),
                cell(r.total_s),
                cell(r.wall_s.median),
                r.peak_rss_mib
                    .map_or("–".to_string(), |m| format!("{m:.0}")),
                sig3(r.rays as f64 / 1e6),
            );
        }
        if !self.ratios.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "| scene | sahara / peer | build | render | total | peak memory |"
            );
            let _ = writeln!(s, "|---|---|---:|---:|---:|---:|");
            let mut last = "";
            for r in &self.ratios {
                let scene = if r.scene == last {
                    String::new()
                } else {
                    format!("{} ", r.scene)
                };
                last = &r.scene;
                let _ = writeln!(
                    s,
                    "| {scene}| {} / {} | {} | {} | {} | {} |",
                    label_of(&r.ours),
                    label_of(&r.peer),
                    r.build.map_or("–".to_string(), ratio),
                    r.render.map_or("–".to_string(), ratio),
                    r.total.map_or("–".to_string(), ratio),
                    r.peak_memory.map_or("–".to_string(), ratio),
                );
            }
        }
        if !self.image_diffs.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "| scene | images | mean abs. difference (8-bit channel) | pixels off by > 10 | largest |"
            );
            let _ = writeln!(s, "|---|---|---:|---:|---:|");
            for d in &self.image_diffs {
                let _ = writeln!(
                    s,
                    "| {} | {} vs {} | {:.3} | {:.3} % | {} |",
                    d.scene,
                    label_of(&d.a),
                    label_of(&d.b),
                    d.mean_abs_diff,
                    100.0 * d.frac_pixels_over_10,
                    d.max_diff
                );
            }
        }
        if let Some(chart) = chart {
            let _ = writeln!(s);
            let _ = writeln!(s, "![render times against the peers]({chart})");
        }
        let _ = writeln!(s);
        for n in &self.notes {
            let _ = writeln!(s, "- {n}");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The statistics POV-Ray 3.7.0.10 printed here for ships at 256x256 (abridged, with its
    /// carriage returns).
    const POVRAY_LOG: &str = "==== [Parsing...] ========\r\n\
Parser Time\n  Parse Time:       0 hours  0 minutes  2 seconds (2.918 seconds)\n\
              using 1 thread(s) with 2.900 CPU-seconds total\n\
  Bounding Time:    0 hours  0 minutes  2 seconds (2.370 seconds)\n\
              using 1 thread(s) with 2.360 CPU-seconds total\n\
Pixels:            65536   Samples:               0   Smpls/Pxl: 0.00\n\
Rays:             104177   Saved:                 0   Max Level: 4/4\n\
Mesh                            327679           59674     18.21\n\
Shadow Ray Tests:             95840   Succeeded:                  4281\n\
Shadow Cache Hits:             4063\n\
Reflected Rays:               38641\n\
Render Time:\n  Photon Time:      No photons\n\
  Trace Time:       0 hours  0 minutes  4 seconds (4.204 seconds)\n\
              using 2 thread(s) with 8.083 CPU-seconds total\nPOV-Ray finished\n";

    const EMBREE_LOG: &str = "scene: assets/generated/balls.nff\n\
  spheres 597871  triangles 2  lights 3  materials 5  (cones skipped 0)\n\
parse_s 0.331\n\
setup_s 0.012 (geometry buffers)\n\
build_s 0.128 (rtcCommitScene, quality high, 2 threads)\n\
render_s 0.921 (1024x1024, 2 threads, max depth 3)\n\
rays primary 1048576 shadow 3847194 reflect 727770 total 5623540\n\
mrays_per_s 6.106\nwrote balls.embree.ppm\n";

    const TIME_V: &str = "\tCommand being timed: \"povray +Iships.pov\"\n\
\tUser time (seconds): 0.11\n\
\tMaximum resident set size (kbytes): 18652\n\
\tExit status: 0\n";

    #[test]
    fn povray_statistics() {
        let r = parse_povray(POVRAY_LOG).unwrap();
        assert_eq!(r.parse_s, Some(2.918));
        assert_eq!(r.build_s, 2.370);
        assert_eq!(r.render_s, 4.204);
        assert_eq!(r.rays, 104_177 + 95_840);
        assert!(parse_povray("Rays: 5\n").is_err());
        assert!(parse_povray(&POVRAY_LOG.replace("Trace Time", "Trace")).is_err());
    }

    #[test]
    fn embree_report() {
        let r = parse_embree(EMBREE_LOG).unwrap();
        assert_eq!(r.parse_s, Some(0.331));
        assert_eq!(r.setup_s, Some(0.012));
        assert_eq!(r.build_s, 0.128);
        assert_eq!(r.render_s, 0.921);
        assert_eq!(r.rays, 5_623_540);
        assert!(parse_embree(&EMBREE_LOG.replace("render_s", "x")).is_err());
    }

    #[test]
    fn sahara_stats_and_time() {
        let json = r#"{"scene": {"triangles": 2}, "accel": {"kind": "kd", "build_seconds": 1.5},
            "render": {"seconds": 1.25, "rays": {"primary": 10, "shadow": 20, "reflection": 3}}}"#;
        let r = parse_sahara_stats(json).unwrap();
        assert_eq!((r.build_s, r.render_s, r.rays), (1.5, 1.25, 33));
        assert!(parse_sahara_stats("{}").is_err());
        assert_eq!(parse_time_v(TIME_V), Some(18652));
        assert_eq!(parse_time_v("nothing"), None);
    }

    #[test]
    fn ppm_and_differences() {
        let mut ppm = b"P6\n# a comment\n2 1\n255\n".to_vec();
        ppm.extend([10, 20, 30, 40, 50, 60]);
        let (w, h, px) = parse_ppm(&ppm).unwrap();
        assert_eq!((w, h), (2, 1));
        assert_eq!(px, vec![10, 20, 30, 40, 50, 60]);
        assert!(parse_ppm(b"P3\n1 1\n255\n").is_err());
        assert!(parse_ppm(b"P6\n2 2\n255\n\x01\x02").is_err());
        let (mean, frac, max) = diff_rgb8(&px, &[10, 20, 30, 40, 50, 72]).unwrap();
        assert!((mean - 2.0).abs() < 1e-12);
        assert_eq!((frac, max), (0.5, 12));
        assert!(diff_rgb8(&px, &[1, 2, 3]).is_err());
    }

    fn record(scene: &str, renderer: Renderer, build: f64, render: f64, mem: f64) -> PeerRecord {
        let s = |x: f64| Spread {
            median: x,
            min: x,
            max: x,
        };
        PeerRecord {
            scene: scene.to_string(),
            renderer: renderer.key().to_string(),
            runs: 3,
            build_s: s(build),
            render_s: s(render),
            total_s: build + render,
            parse_s: (!renderer.is_sahara()).then(|| s(0.3)),
            setup_s: None,
            process_build_s: None,
            process_render_s: None,
            wall_s: s(build + render + 1.0),
            peak_rss_mib: Some(mem),
            rays: 5_623_540,
        }
    }

    fn records_for_zero() -> Vec<PeerRecord> {
        vec![
            record("tree", Renderer::SaharaKd, 1.0, 1.0, 1.0),
            record("tree", Renderer::PovRay, 1.0, 1.0, 1.0),
        ]
    }

    #[test]
    fn ratios_and_markdown() {
        let records = vec![
            record("balls", Renderer::SaharaBsp, 0.25, 1.5, 300.0),
            record("balls", Renderer::SaharaKd, 1.5, 1.25, 400.0),
            record("balls", Renderer::PovRay, 2.5, 5.0, 800.0),
            record("balls", Renderer::Embree, 0.125, 1.0, 200.0),
        ];
        let r = ratios(&records);
        assert_eq!(r.len(), 4);
        let kd_embree = r
            .iter()
            .find(|x| x.ours == "sahara-kd" && x.peer == "embree")
            .unwrap();
        assert_eq!(kd_embree.build, Some(12.0));
        assert_eq!(kd_embree.render, Some(1.25));
        assert!((kd_embree.total.unwrap() - 2.75 / 1.125).abs() < 1e-12);
        assert_eq!(kd_embree.peak_memory, Some(2.0));
        let kd_pov = r
            .iter()
            .find(|x| x.ours == "sahara-kd" && x.peer == "povray")
            .unwrap();
        assert_eq!(kd_pov.render, Some(0.25));
        // A peer's zero build makes no ratio.
        let mut zero = records_for_zero();
        zero[1].build_s.median = 0.0;
        assert_eq!(ratios(&zero)[0].build, None);
        assert_eq!(ratio(0.25), "0.25x");
        assert_eq!(ratio(12.0), "12.0x");
        assert_eq!(ratio(f64::NAN), "–");

        let report = PeerReport {
            job: Job {
                width: 1024,
                height: 1024,
                depth: 3,
                threads: 2,
            },
            repeats: 3,
            missing: vec![],
            scene_files: vec![],
            records,
            ratios: r,
            image_diffs: vec![ImageDiff {
                scene: "balls".into(),
                a: "sahara-kd".into(),
                b: "embree".into(),
                mean_abs_diff: 0.8,
                frac_pixels_over_10: 0.001,
                max_diff: 200,
            }],
            notes: vec!["a note".into()],
        };
        let machine = Machine {
            threads: 2,
            cores: 2,
            cpu: "AMD EPYC".into(),
            date: "2026-12-14 18:00 UTC".into(),
            load_before: [1.0, 1.0, 1.0],
            load_after: [2.0, 2.0, 2.0],
            git_commit: "abc1234".into(),
            debug_build: false,
        };
        let md = report.markdown(&machine, Some("assets/docs/peers-render.png"));
        assert!(
            md.contains("| balls | sahara BSP | – | 0.250 | 1.50 | 1.75 |"),
            "{md}"
        );
        assert!(
            md.contains("| | Embree | 0.300 | 0.125 | 1.00 | 1.12 | 2.12 | 200 | 5.62 M |"),
            "{md}"
        );
        assert!(
            md.contains("| balls | sahara kd / POV-Ray | 0.60x | 0.25x | 0.37x | 0.50x |"),
            "{md}"
        );
        assert!(
            md.contains("| | sahara kd / Embree | 12.0x | 1.25x | 2.44x | 2.00x |"),
            "{md}"
        );
        assert!(
            md.contains("| balls | sahara kd vs Embree | 0.800 | 0.100 % | 200 |"),
            "{md}"
        );
        assert!(md.contains("![render times against the peers](assets/docs/peers-render.png)"));
        assert!(md.contains("2 cores (AMD EPYC), commit abc1234"), "{md}");
        // The JSON reads back to the same Markdown.
        let back: PeerReport =
            serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
        assert_eq!(
            back.markdown(&machine, None),
            report.markdown(&machine, None)
        );
    }
}
