//! The trade-off report: the records of the sweep, the extremes and the scale/offset table, and
//! their Markdown.

use super::sweep::*;
use serde::Serialize;

/// One line of the report.
#[derive(Clone, Debug, Serialize)]
pub struct Record {
    pub scene: String,
    pub knob: String,
    pub setting: String,
    pub accel: String,
    pub depth: u32,
    pub precision: String,
    pub spp: u32,
    /// Rows traced (all, unless brute force on a big scene).
    pub rows: usize,
    pub build_s: f64,
    pub render_s: f64,
    pub render_estimated: bool,
    pub sah_cost: f64,
    pub nodes: usize,
    pub rmse: f64,
    pub max_error: f64,
    pub srgb_diff_share: f64,
    /// Mean FLIP; `None` where only rows were traced.
    pub flip: Option<f64>,
    pub pareto: bool,
}

/// One line of the extremes report.
#[derive(Clone, Debug, Serialize)]
pub struct ExtremeRecord {
    pub scene: String,
    pub precision: String,
    pub accel: String,
    /// Against the f64 brute-force image.
    pub max_error: f64,
    pub acne: usize,
    pub leaks: usize,
    pub spills: usize,
    pub non_finite: usize,
    pub lit_checked: usize,
    pub hit_checked: usize,
    pub background_checked: usize,
}

/// One line of the scale/offset table.
#[derive(Clone, Debug, Serialize)]
pub struct ScaleRecord {
    /// The placement ("scale 1e-6", "offset 1e4", ...).
    pub scene: String,
    pub scale: f64,
    pub offset: f64,
    pub precision: String,
    pub accel: String,
    /// Against the f64 brute-force image of the unmoved scene.
    pub max_error: f64,
    /// Pixels differing by more than 1/255 after sRGB encoding, and of those holes (background
    /// against a surface), darker and lighter ones.
    pub differing: usize,
    pub holes: usize,
    pub darker: usize,
    pub lighter: usize,
    pub non_finite: usize,
    /// Bit for bit the image of brute force in the same precision.
    pub same_as_none: bool,
}

#[derive(Debug, Serialize)]
pub struct Report {
    pub mode: String,
    pub width: u32,
    pub height: u32,
    pub repeats: u32,
    pub threads: usize,
    pub reference: String,
    pub flip: String,
    pub notes: Vec<String>,
    pub records: Vec<Record>,
    pub extremes: Vec<ExtremeRecord>,
    pub scales: Vec<ScaleRecord>,
    pub seconds: f64,
}

pub(crate) fn markdown(r: &Report) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "# Accuracy against speed ({} run: {}x{}, {} threads, render time the median of {} \
         runs)\n\n",
        r.mode, r.width, r.height, r.threads, r.repeats
    ));
    s.push_str(&format!("Reference: {}.\n\n", r.reference));
    s.push_str(&format!(
        "Errors against the reference: RMSE and max in linear RGB, the share of pixels whose \
         sRGB values differ by more than 1/255, and {}. SAH cost at C_T {SAH_C_T}, C_I \
         {SAH_C_I} for every tree. P: on the scene's Pareto front of render time against \
         RMSE. `est.`: brute force traced on sampled rows, once, time scaled to the image (its \
         errors are those of the traced rows). Build times are of one build.\n\n",
        r.flip
    ));
    s.push_str(
        "| scene | knob | setting | build s | render s | SAH cost | nodes | RMSE | max err | \
         >1/255 sRGB | FLIP | P |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|:-:|\n",
    );
    for x in &r.records {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | {:.3}{} | {:.1} | {} | {:.2e} | {:.3} | {:.2} % | {} | {} |\n",
            x.scene,
            x.knob,
            x.setting,
            x.build_s,
            x.render_s,
            if x.render_estimated { " est." } else { "" },
            x.sah_cost,
            x.nodes,
            x.rmse,
            x.max_error,
            100.0 * x.srgb_diff_share,
            x.flip.map_or("-".to_string(), |f| format!("{f:.4}")),
            if x.pareto { "P" } else { "" }
        ));
    }
    s.push_str(
        "\n## Extremes\n\n| scene | precision | accel | max error | acne pixels | leak pixels | \
         spill pixels | NaN/Inf | checked lit / hit / background |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for x in &r.extremes {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3e} | {} | {} | {} | {} | {} / {} / {} |\n",
            x.scene,
            x.precision,
            x.accel,
            x.max_error,
            x.acne,
            x.leaks,
            x.spills,
            x.non_finite,
            x.lit_checked,
            x.hit_checked,
            x.background_checked
        ));
    }
    s.push_str(
        "\n## Scale and offset\n\n| scene | precision | accel | max error | differing pixels | \
         holes | darker | lighter | NaN/Inf | = none |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|:-:|\n",
    );
    for x in &r.scales {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3e} | {} | {} | {} | {} | {} | {} |\n",
            x.scene,
            x.precision,
            x.accel,
            x.max_error,
            x.differing,
            x.holes,
            x.darker,
            x.lighter,
            x.non_finite,
            if x.same_as_none { "yes" } else { "NO" }
        ));
    }
    s.push('\n');
    for n in &r.notes {
        s.push_str(&format!("- {n}\n"));
    }
    s
}
