//! Running the peers: finding them (a hint for each one missing), writing and converting the
//! scene files, one run of every renderer per repeat as a child process, and the medians, ratios
//! and image differences of those runs.

use super::parse::{
    diff_rgb8, parse_embree, parse_povray, parse_sahara_stats, parse_time_v, read_rgb8, Reported,
};
use super::table::{ratios, ImageDiff, Job, PeerRecord, PeerReport, Renderer};
use crate::bench::figures::Spread;
use crate::bench::host::workspace_root;
use crate::bench::report::Report;
use crate::bench::spec::SceneSpec;
use anyhow::{bail, ensure, Context, Result};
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
        .current_dir(workspace_root())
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
        let root = workspace_root();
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
                let dir = workspace_root().join("assets").join("generated");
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
