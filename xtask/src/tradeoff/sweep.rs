//! What the trade-off sweep varies and what one setting measures: the precision, the image
//! coverage, the settings of the sweep one knob at a time from the default render, the
//! reference's, and the rows a setting traces. A leaf of the trade-off sweep: both precisions'
//! renders use it.

use sahara::accel::{AccelKind, AccelParams, BspParams, KdBuild, KdParams};
use sahara::geometry::Vec3;
use sahara::shade;
use serde::Serialize;

/// The reference's reflection depth.
pub(crate) const REFERENCE_DEPTH: u32 = 8;
/// Samples per pixel of the reference image.
pub(crate) const REFERENCE_SPP: u32 = 16;
/// The reference's kd build.
pub(crate) const REFERENCE_BUILD: KdBuild = KdBuild::Exact;
/// The SAH constants every tree's cost is reported at (the kd defaults).
pub(crate) const SAH_C_T: f64 = 15.0;
pub(crate) const SAH_C_I: f64 = 20.0;

/// Arithmetic of geometry, trees and intersection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Precision {
    /// f32: `geometry::single`, `accel::single`, `shade::single` (the crate roots).
    Single,
    /// f64: `geometry::double`, `accel::double`, `shade::double`.
    Double,
}

impl Precision {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Precision::Single => "f32",
            Precision::Double => "f64",
        }
    }
}

/// How much of the image a setting traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Coverage {
    Full,
    /// Every `stride`-th row (brute force on the big scenes); times are scaled to the image.
    Rows {
        stride: u32,
    },
}

/// One point of the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    /// The knob this setting varies ("base" for the default render, "reference").
    pub knob: &'static str,
    pub label: String,
    pub accel: AccelKind,
    pub params: AccelParams,
    /// Mirror bounces.
    pub depth: u32,
    pub precision: Precision,
    /// Samples per pixel; only 1 until `Settings::spp` lands.
    pub spp: u32,
    pub coverage: Coverage,
}

impl Setting {
    pub(crate) fn base() -> Setting {
        Setting {
            knob: "base",
            label: "f32, kd, depth 3 (the defaults)".to_string(),
            accel: AccelKind::Kd,
            params: AccelParams::default(),
            depth: shade::DEFAULT_MAX_DEPTH,
            precision: Precision::Single,
            spp: 1,
            coverage: Coverage::Full,
        }
    }

    /// The reference: the best image available (see the module's note).
    pub(crate) fn reference() -> Setting {
        Setting {
            knob: "reference",
            label: format!(
                "f64, kd exact, depth {REFERENCE_DEPTH}, {REFERENCE_SPP} spp (the reference)"
            ),
            params: AccelParams {
                kd: KdParams {
                    build: REFERENCE_BUILD,
                    ..KdParams::default()
                },
                ..AccelParams::default()
            },
            depth: REFERENCE_DEPTH,
            precision: Precision::Double,
            spp: REFERENCE_SPP,
            ..Setting::base()
        }
    }

    /// Settings whose images must be identical: same depth, precision and spp.
    pub(crate) fn image_class(&self) -> (u32, Precision, u32) {
        (self.depth, self.precision, self.spp)
    }
}

/// The sweep for a scene: one knob at a time from [`Setting::base`].
pub fn sweep(none_stride: u32) -> Vec<Setting> {
    let base = Setting::base();
    let kd = |knob, label: String, kd: KdParams| Setting {
        knob,
        label,
        params: AccelParams {
            kd,
            ..AccelParams::default()
        },
        ..Setting::base()
    };
    let bsp = |label: String, bsp: BspParams| Setting {
        knob: "bsp limits",
        label,
        accel: AccelKind::Bsp,
        params: AccelParams {
            bsp,
            ..AccelParams::default()
        },
        ..Setting::base()
    };
    let mut s = vec![base.clone()];
    for (label, build) in [
        ("kd exact".to_string(), KdBuild::Exact),
        (
            "kd binned:8".to_string(),
            KdBuild::binned(8).expect("8 bins"),
        ),
        (
            "kd binned:32".to_string(),
            KdBuild::binned(32).expect("32 bins"),
        ),
    ] {
        s.push(kd(
            "kd build",
            label,
            KdParams {
                build,
                ..KdParams::default()
            },
        ));
    }
    for depth in 1..=REFERENCE_DEPTH {
        if depth != base.depth {
            s.push(Setting {
                knob: "depth",
                label: format!("kd, depth {depth}"),
                depth,
                ..Setting::base()
            });
        }
    }
    for max_depth in [8, 16, 24] {
        s.push(kd(
            "kd max depth",
            format!("kd max depth {max_depth}"),
            KdParams {
                max_depth: Some(max_depth),
                ..KdParams::default()
            },
        ));
    }
    for c_t in [5.0, 30.0, 60.0] {
        s.push(kd(
            "C_T/C_I",
            format!("kd C_T {c_t}, C_I 20"),
            KdParams {
                c_t,
                ..KdParams::default()
            },
        ));
    }
    s.push(bsp("bsp (defaults)".to_string(), BspParams::default()));
    for max_depth in [16, 24] {
        s.push(bsp(
            format!("bsp max depth {max_depth}"),
            BspParams {
                max_depth: Some(max_depth),
                ..BspParams::default()
            },
        ));
    }
    for min_prims in [1, 16] {
        s.push(bsp(
            format!("bsp leaf <= {min_prims}"),
            BspParams {
                min_prims,
                ..BspParams::default()
            },
        ));
    }
    s.push(Setting {
        knob: "accel",
        label: if none_stride > 1 {
            format!("none (every {none_stride}th row, time scaled)")
        } else {
            "none".to_string()
        },
        accel: AccelKind::None,
        coverage: if none_stride > 1 {
            Coverage::Rows {
                stride: none_stride,
            }
        } else {
            Coverage::Full
        },
        ..Setting::base()
    });
    // Precision: the base in f64, with bsp, with brute force where it is cheap (traced in
    // full; on the big scenes f64 brute force runs on the sampled rows only, as the check of the
    // reference), and the reference itself for its time.
    let f64_of = |label: &str, accel| Setting {
        knob: "precision",
        label: label.to_string(),
        accel,
        precision: Precision::Double,
        ..Setting::base()
    };
    s.push(f64_of("f64, kd, depth 3", AccelKind::Kd));
    s.push(f64_of("f64, bsp, depth 3", AccelKind::Bsp));
    if none_stride <= 1 {
        s.push(f64_of("f64, none, depth 3", AccelKind::None));
    }
    s.push(Setting {
        knob: "precision",
        ..Setting::reference()
    });
    for spp in [4, 16] {
        s.push(Setting {
            knob: "spp",
            label: format!("f32, kd, depth 3, {spp} spp"),
            spp,
            ..Setting::base()
        });
    }
    s
}

/// What one setting measured.
pub struct Measured {
    pub build_s: f64,
    /// Median render time, scaled to the whole image for [`Coverage::Rows`].
    pub render_s: f64,
    /// SAH cost at `C_T` 15, `C_I` 20 (0 for brute force).
    pub sah_cost: f64,
    pub nodes: usize,
    /// The traced rows (all for [`Coverage::Full`]) and their pixels, row by row.
    pub rows: Vec<u32>,
    pub pixels: Vec<Vec3>,
}

/// The rows of `coverage` in an image of `height` rows: every `stride`-th, in the middle of
/// its band.
pub(crate) fn rows_of(coverage: Coverage, height: u32) -> Vec<u32> {
    match coverage {
        Coverage::Full => (0..height).collect(),
        Coverage::Rows { stride } => {
            let r: Vec<u32> = (stride / 2..height).step_by(stride as usize).collect();
            if r.is_empty() {
                vec![height / 2]
            } else {
                r
            }
        }
    }
}
