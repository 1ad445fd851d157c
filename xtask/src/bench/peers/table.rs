//! The peer table: the renderers and the job they are given, the per-scene records over the
//! repeats, sahara's ratios over each peer, the image differences, and their Markdown for the
//! README's "Against the peers" section.

use crate::bench::figures::{secs, sig3, Machine, Spread};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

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

    pub(crate) fn is_sahara(self) -> bool {
        matches!(self, Renderer::SaharaBsp | Renderer::SaharaKd)
    }

    /// The Table 2 accelerator of a sahara renderer.
    pub(crate) fn accel(self) -> Option<&'static str> {
        match self {
            Renderer::SaharaBsp => Some("bsp"),
            Renderer::SaharaKd => Some("kd"),
            _ => None,
        }
    }

    /// Its image file in the work folder.
    pub(crate) fn image_name(self, stem: &str) -> String {
        match self {
            Renderer::Embree => format!("{stem}.embree.ppm"),
            r => format!("{stem}.{}.png", r.key()),
        }
    }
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

/// The scene column of a table row: the scene's name (and a space) on the first of its rows,
/// empty on the rows after it; `last` is the scene of the row before.
fn first_of_scene<'a>(scene: &'a str, last: &mut &'a str) -> String {
    let cell = if scene == *last {
        String::new()
    } else {
        format!("{scene} ")
    };
    *last = scene;
    cell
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
            let scene = first_of_scene(&r.scene, &mut last);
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
                let scene = first_of_scene(&r.scene, &mut last);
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
