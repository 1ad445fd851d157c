//! What the bench measured, as JSON records and as Markdown beside the paper's Table 2.

use super::figures::{secs, short_secs, sig3, Machine, Spread};
use super::peers::table::PeerReport;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The paper's Table 2 (seconds; a 2006-era single machine, 1024x1024, reflections to the third
/// level, shadows). The paper gives only the total without acceleration.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PaperRow {
    pub scene: &'static str,
    pub build_bsp_s: f64,
    pub build_kd_s: f64,
    pub render_bsp_s: f64,
    pub render_kd_s: f64,
    pub total_bsp_s: f64,
    pub total_kd_s: f64,
    pub total_none_s: f64,
}

pub const PAPER_TABLE2: [PaperRow; 3] = [
    PaperRow {
        scene: "ships",
        build_bsp_s: 0.01,
        build_kd_s: 0.01,
        render_bsp_s: 4.58,
        render_kd_s: 3.85,
        total_bsp_s: 4.59,
        total_kd_s: 3.86,
        total_none_s: 120.35,
    },
    PaperRow {
        scene: "tree",
        build_bsp_s: 0.97,
        build_kd_s: 2.22,
        render_bsp_s: 1.32,
        render_kd_s: 0.82,
        total_bsp_s: 2.29,
        total_kd_s: 3.04,
        // 13 h 46 min
        total_none_s: 13.0 * 3600.0 + 46.0 * 60.0,
    },
    PaperRow {
        scene: "balls",
        build_bsp_s: 0.70,
        build_kd_s: 4.58,
        render_bsp_s: 94.42,
        render_kd_s: 12.13,
        total_bsp_s: 95.12,
        total_kd_s: 16.71,
        // 19 h 52 min
        total_none_s: 19.0 * 3600.0 + 52.0 * 60.0,
    },
];

pub fn paper_row(scene: &str) -> Option<&'static PaperRow> {
    PAPER_TABLE2.iter().find(|r| r.scene == scene)
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rays {
    pub primary: u64,
    pub shadow: u64,
    pub reflection: u64,
    pub total: u64,
}

impl From<sahara::shade::ByKind> for Rays {
    fn from(k: sahara::shade::ByKind) -> Rays {
        Rays {
            primary: k.primary,
            shadow: k.shadow,
            reflection: k.reflection,
            total: k.total(),
        }
    }
}

/// The shape of a BSP or kd-tree (zeros for brute force).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TreeFigures {
    pub nodes: u64,
    pub leaves: u64,
    pub empty_leaves: u64,
    pub max_depth: u32,
    pub references: u64,
    pub avg_leaf_prims: f64,
    pub sah_cost: f64,
}

impl From<sahara::accel::TreeStats> for TreeFigures {
    fn from(t: sahara::accel::TreeStats) -> TreeFigures {
        TreeFigures {
            nodes: t.nodes as u64,
            leaves: t.leaves as u64,
            empty_leaves: t.empty_leaves as u64,
            max_depth: t.max_depth,
            references: t.references as u64,
            avg_leaf_prims: t.avg_leaf_prims,
            sah_cost: t.sah_cost,
        }
    }
}

/// One (scene, accelerator) cell of Table 2 and its figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record {
    pub scene: String,
    pub accel: String,
    pub width: u32,
    pub height: u32,
    /// Mirror bounces after the primary ray.
    pub depth: u32,
    pub threads: u32,
    pub repeats: u32,
    /// Accelerator build (brute force: setting up the index range).
    pub build_s: Spread,
    /// Render of the whole image; when `estimated`, the time of the sampled rows times
    /// `height / sampled_rows`.
    pub render_s: Spread,
    /// Median over the runs of build + render.
    pub total_s: f64,
    /// Whether `render_s` is extrapolated from a sample of rows.
    pub estimated: bool,
    /// Rows traced in each timed run (`height` when not estimated).
    pub sampled_rows: u32,
    /// Every `row_stride`-th row was traced (1: all of them).
    pub row_stride: u32,
    /// The measured time of the traced rows (equal to `render_s` when not estimated).
    pub sampled_render_s: Spread,
    /// Rays traced in one timed run (the sampled rows only, when estimated).
    pub rays: Rays,
    /// `rays.total / sampled_render_s.median`, in millions.
    pub mrays_per_s: f64,
    pub tree: TreeFigures,
    /// From the separate counted pass (`shade::count_work`) over the same pixels.
    pub traversal_steps: u64,
    pub intersection_tests: u64,
    /// Havran's N_TS and N_IT: traversal steps and intersection tests per ray (all kinds).
    pub nts_per_ray: f64,
    pub nit_per_ray: f64,
    /// Primitives, shading data and tree over the number of primitives (what `--stats` calls
    /// `memory.bytes_per_primitive`); 0 in results saved before it was recorded.
    #[serde(default)]
    pub bytes_per_primitive: f64,
}

/// A scene as benchmarked.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneInfo {
    pub name: String,
    /// The `sahara::spd` call that made it, e.g. `tree(11)`.
    pub generator: String,
    /// Whether it is the scene of the paper's Table 1 rendered as in Table 2 (1024x1024,
    /// depth 3): only then is the speed-up against the paper shown.
    pub comparable_to_paper: bool,
    pub triangles: u64,
    pub spheres: u64,
    pub lights: u64,
    /// Generating it in memory (not part of Table 2).
    pub generate_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    /// `full`, `quick` or `custom`.
    pub mode: String,
    pub machine: Machine,
    pub scenes: Vec<SceneInfo>,
    pub records: Vec<Record>,
    /// The paper's Table 2, for reference (not read back: the Markdown takes it from
    /// [`PAPER_TABLE2`]).
    #[serde(skip_deserializing)]
    pub paper: Vec<PaperRow>,
    /// How the figures were obtained and what was verified.
    pub notes: Vec<String>,
    /// Wall time of the whole bench.
    pub bench_s: f64,
    /// `--peers`: POV-Ray and Embree on the same job, with sahara's `render` binary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peers: Option<PeerReport>,
}

fn speedup(paper: f64, ours: f64) -> String {
    let x = paper / ours;
    if x >= 100.0 {
        format!("{x:.0}x")
    } else if x >= 10.0 {
        format!("{x:.1}x")
    } else {
        format!("{x:.2}x")
    }
}

impl Report {
    fn record(&self, scene: &str, accel: &str) -> Option<&Record> {
        self.records
            .iter()
            .find(|r| r.scene == scene && r.accel == accel)
    }

    /// The whole report as Markdown: [`Report::table2_markdown`], then the details of every
    /// run, the notes and the peer tables.
    pub fn markdown(&self) -> String {
        let mut s = self.table2_markdown();
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "| scene | accel | build s (min–max) | render s (min–max) | rays primary / shadow / reflection | Mrays/s | nodes | leaves | depth | references | N_TS/ray | N_IT/ray | bytes/prim |"
        );
        let _ = writeln!(
            s,
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for r in &self.records {
            let spread = |x: &Spread| {
                format!(
                    "{} ({}–{})",
                    short_secs(x.median),
                    short_secs(x.min),
                    short_secs(x.max)
                )
            };
            let tree = |v: u64| {
                if r.accel == "none" {
                    "–".to_string()
                } else {
                    v.to_string()
                }
            };
            let rays = if r.estimated {
                format!(
                    "{} / {} / {} (in {} rows)",
                    r.rays.primary, r.rays.shadow, r.rays.reflection, r.sampled_rows
                )
            } else {
                format!(
                    "{} / {} / {}",
                    r.rays.primary, r.rays.shadow, r.rays.reflection
                )
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {}{} | {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} |",
                r.scene,
                r.accel,
                spread(&r.build_s),
                spread(&r.render_s),
                if r.estimated { " est." } else { "" },
                rays,
                sig3(r.mrays_per_s),
                tree(r.tree.nodes),
                tree(r.tree.leaves),
                tree(u64::from(r.tree.max_depth)),
                tree(r.tree.references),
                r.nts_per_ray,
                r.nit_per_ray,
                r.bytes_per_primitive,
            );
        }
        let _ = writeln!(s);
        for n in &self.notes {
            let _ = writeln!(s, "- {n}");
        }
        if let Some(peers) = &self.peers {
            let _ = writeln!(s);
            s.push_str(&peers.markdown(&self.machine, None));
        }
        s
    }

    /// Table 2 in the paper's layout (ours, the paper's, the speed-up) under a heading and the
    /// line saying where and when it was measured: the README's results block.
    pub fn table2_markdown(&self) -> String {
        let mut s = String::new();
        let m = &self.machine;
        let any = self.records.first();
        let _ = writeln!(
            s,
            "### Table 2 ({} mode): {}x{}, reflections to depth {}, shadows",
            self.mode,
            any.map_or(0, |r| r.width),
            any.map_or(0, |r| r.height),
            any.map_or(0, |r| r.depth),
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{}, {} threads on {} cores ({}), load average {:.2} / {:.2} / {:.2} before and \
             {:.2} / {:.2} / {:.2} after, commit {}{}. Seconds, median of {} runs.",
            m.date,
            m.threads,
            m.cores,
            m.cpu,
            m.load_before[0],
            m.load_before[1],
            m.load_before[2],
            m.load_after[0],
            m.load_after[1],
            m.load_after[2],
            m.git_commit,
            if m.debug_build {
                " (DEBUG BUILD: times are meaningless)"
            } else {
                ""
            },
            any.map_or(0, |r| r.repeats),
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "| scene | | build BSP | build KD | render BSP | render KD | total BSP | total KD | total without BSP/KD |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|");
        for info in &self.scenes {
            let name = info.name.as_str();
            let cell = |accel: &str, f: fn(&Record) -> f64| {
                self.record(name, accel).map_or("–".to_string(), |r| {
                    let est = if r.estimated { " est." } else { "" };
                    format!("{}{est}", secs(f(r)))
                })
            };
            let build = |r: &Record| r.build_s.median;
            let render = |r: &Record| r.render_s.median;
            let total = |r: &Record| r.total_s;
            let _ = writeln!(
                s,
                "| {} | sahara | {} | {} | {} | {} | {} | {} | {} |",
                info.generator,
                cell("bsp", build),
                cell("kd", build),
                cell("bsp", render),
                cell("kd", render),
                cell("bsp", total),
                cell("kd", total),
                cell("none", total),
            );
            let Some(p) = paper_row(name).filter(|_| info.comparable_to_paper) else {
                continue;
            };
            let _ = writeln!(
                s,
                "| | paper | {} | {} | {} | {} | {} | {} | {} |",
                secs(p.build_bsp_s),
                secs(p.build_kd_s),
                secs(p.render_bsp_s),
                secs(p.render_kd_s),
                secs(p.total_bsp_s),
                secs(p.total_kd_s),
                secs(p.total_none_s),
            );
            let up = |accel: &str, f: fn(&Record) -> f64, paper: f64| {
                self.record(name, accel)
                    .map_or("–".to_string(), |r| speedup(paper, f(r)))
            };
            let _ = writeln!(
                s,
                "| | speed-up | {} | {} | {} | {} | {} | {} | {} |",
                up("bsp", build, p.build_bsp_s),
                up("kd", build, p.build_kd_s),
                up("bsp", render, p.render_bsp_s),
                up("kd", render, p.render_kd_s),
                up("bsp", total, p.total_bsp_s),
                up("kd", total, p.total_kd_s),
                up("none", total, p.total_none_s),
            );
        }
        if self.scenes.iter().any(|i| !i.comparable_to_paper) {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "Scenes or settings that differ from the paper's are shown without its figures."
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreads_and_cells() {
        let s = Spread::of(&[3.0, 1.0, 2.0]);
        assert_eq!((s.median, s.min, s.max), (2.0, 1.0, 3.0));
        assert_eq!(Spread::of(&[4.0, 1.0]).median, 2.5);
        assert_eq!(secs(49_560.0), "49560 (13 h 46 min)");
        assert_eq!(secs(4.584), "4.58");
        assert_eq!(short_secs(49_560.0), "49560");
        assert_eq!(short_secs(0.5), "0.500");
        assert_eq!(secs(0.0123), "0.012");
        assert_eq!(speedup(4.58, 0.5), "9.16x");
        assert_eq!(sig3(0.0027073), "0.00271");
        assert_eq!(sig3(2.554), "2.55");
        assert_eq!(sig3(21.84), "21.8");
        assert_eq!(sig3(123.4), "123");
        // The paper's none totals are its hours and minutes.
        assert_eq!(secs(PAPER_TABLE2[2].total_none_s), "71520 (19 h 52 min)");
    }
}
