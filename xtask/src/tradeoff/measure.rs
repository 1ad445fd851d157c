//! The trade-off measurements: each scene's reference (checked against brute force), every
//! setting of the sweep in its precision with the identical-image check and the error metrics,
//! the extremes report and the scale/offset table.

use super::config::{Args, FULL_SIZE, QUICK_BALLS, QUICK_SIZE, QUICK_TREE};
use super::metrics;
use super::precision::{image, render_setting as render_in, Prepared};
use super::report::{ExtremeRecord, Record, Report, ScaleRecord};
use super::sweep::*;
use anyhow::{anyhow, bail, ensure, Result};
use sahara::accel::AccelKind;
use sahara::fixtures::{extreme, scaled};
use sahara::geometry::Vec3;
use sahara::scene::Scene;
use sahara::shade::{self, Settings, F32, F64};
use sahara::spd;
use std::time::Instant;

/// A scene ready to render in both precisions.
pub struct SceneCase {
    pub name: String,
    pub single: Prepared<F32>,
    pub double: Prepared<F64>,
}

impl SceneCase {
    pub(crate) fn new(name: String, scene: Scene, size: u32) -> Result<SceneCase> {
        let single = Prepared::new(&name, &scene, size, size)?;
        let double = Prepared::new(&name, &scene, size, size)?;
        Ok(SceneCase {
            name,
            single,
            double,
        })
    }

    pub(crate) fn width(&self) -> u32 {
        self.single.camera.width()
    }

    pub(crate) fn height(&self) -> u32 {
        self.single.camera.height()
    }
}

/// Builds and renders one setting in its precision (`precision.rs`).
pub fn render_setting(case: &SceneCase, s: &Setting, repeats: u32) -> Result<Measured> {
    let settings = Settings {
        max_depth: s.depth,
        spp: s.spp,
        ..Settings::default()
    };
    let sah = (SAH_C_T, SAH_C_I);
    match s.precision {
        Precision::Single => render_in(&case.single, &case.name, s, &settings, repeats, sah),
        Precision::Double => render_in(&case.double, &case.name, s, &settings, repeats, sah),
    }
}

/// The rows `rows` of a full image.
pub(crate) fn select_rows(full: &[Vec3], width: u32, rows: &[u32]) -> Vec<Vec3> {
    let w = width as usize;
    rows.iter()
        .flat_map(|&y| full[y as usize * w..(y as usize + 1) * w].iter().copied())
        .collect()
}

pub(crate) fn measure(args: &Args) -> Result<Report> {
    let start = Instant::now();
    let size = args
        .size
        .unwrap_or(if args.quick { QUICK_SIZE } else { FULL_SIZE });
    let repeats = args.repeats.unwrap_or(if args.quick { 1 } else { 3 });
    let none_every = args.none_every.unwrap_or(if args.quick { 16 } else { 64 });
    let (tree_sf, balls_sf) = if args.quick {
        (QUICK_TREE, QUICK_BALLS)
    } else {
        (spd::TREE_SIZE_FACTOR, spd::BALLS_SIZE_FACTOR)
    };
    let scenes = [
        ("ships()".to_string(), spd::ships(), 1),
        (format!("tree({tree_sf})"), spd::tree(tree_sf), none_every),
        (
            format!("balls({balls_sf})"),
            spd::balls(balls_sf),
            none_every,
        ),
    ];
    let mut records = Vec::new();
    let mut notes = Vec::new();
    for (name, scene, stride) in scenes {
        let case = SceneCase::new(name.clone(), scene, size)?;
        eprintln!(
            "{name}: {} triangles, {} spheres, {size}x{size}",
            case.single.world.triangle_count(),
            case.single.world.sphere_count()
        );
        let (recs, note) = measure_scene(&case, &sweep(stride), stride, repeats)?;
        records.extend(recs);
        notes.push(note);
    }
    let extreme_size = if args.quick { 33 } else { 65 };
    let mesh = if args.quick { 2_000 } else { 20_000 };
    let extremes = measure_extremes(extreme_size, mesh)?;
    notes.push(format!(
        "Extremes: the scenes of `sahara::fixtures::extreme` at {extreme_size}x{extreme_size}, \
         meshes of about {mesh} triangles, depth 3, each through the same view in f32 and f64. \
         Max error against the f64 brute-force image. Acne: pixels that see a surface facing \
         the light with no occluder by construction (f64 analytic geometry) that got no direct \
         light; leaks: pixels whose ray meets a surface by construction that show the \
         background; spills: the reverse."
    ));
    let t = Instant::now();
    let scales = measure_scales()?;
    notes.push(format!(
        "Scale and offset: `assets/example.nff` with every point mapped to `p * scale + \
         offset` in f64 (offsets along ({}, {}, {}), at scale 1), at {}x{}, depth 3 \
         ({:.1} s). Errors against the f64 brute-force image of the unmoved scene (scale 1, \
         offset 0). Differing: pixels one of whose sRGB channels differs by more than 1/255; \
         of those, holes: background on one side and a surface on the other; darker: surplus \
         shadow (acne); lighter: missing shadow or a misplaced reflection or highlight.",
        scaled::DIRECTION.x,
        scaled::DIRECTION.y,
        scaled::DIRECTION.z,
        scaled::WIDTH,
        scaled::HEIGHT,
        t.elapsed().as_secs_f64()
    ));
    Ok(Report {
        mode: if args.quick { "quick" } else { "full" }.to_string(),
        width: size,
        height: size,
        repeats,
        threads: rayon::current_num_threads(),
        reference: format!(
            "f64, kd exact, depth {REFERENCE_DEPTH}, {REFERENCE_SPP} spp, checked against f64 \
             brute force at {REFERENCE_SPP} spp"
        ),
        flip: "mean FLIP (LDR, 67 pixels per degree) of the 8-bit sRGB images, nv-flip 0.1.2"
            .to_string(),
        notes,
        records,
        extremes,
        scales,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The sweep on one scene: the reference (checked against brute force), every setting, the
/// identical-image check, the error metrics and the Pareto front.
pub(crate) fn measure_scene(
    case: &SceneCase,
    settings: &[Setting],
    none_stride: u32,
    repeats: u32,
) -> Result<(Vec<Record>, String)> {
    let (w, h) = (case.width(), case.height());
    let reference = render_setting(case, &Setting::reference(), 1)?;
    // Brute force at the reference's settings, on the same rows as the sweep's `none`.
    let brute = Setting {
        accel: AccelKind::None,
        coverage: if none_stride > 1 {
            Coverage::Rows {
                stride: none_stride,
            }
        } else {
            Coverage::Full
        },
        ..Setting::reference()
    };
    let t = Instant::now();
    let b = render_setting(case, &brute, 1)?;
    ensure!(
        b.pixels == select_rows(&reference.pixels, w, &b.rows),
        "{}: the reference differs from brute force",
        case.name
    );
    let note = format!(
        "{}: the reference agrees with brute force bit for bit on {} of {h} rows (checked in \
         {:.1} s).",
        case.name,
        b.rows.len(),
        t.elapsed().as_secs_f64()
    );

    let mut measured: Vec<(&Setting, Measured)> = Vec::new();
    for s in settings {
        // Brute force on the big scenes takes seconds per row: one run is enough for a time
        // that is thousands of times the trees'.
        let runs = if s.coverage == Coverage::Full {
            repeats
        } else {
            1
        };
        let m = render_setting(case, s, runs)?;
        eprintln!(
            "  {:<44} build {:>7.3} s  render {:>8.3} s",
            s.label, m.build_s, m.render_s
        );
        measured.push((s, m));
    }
    // Equal depth, precision and spp: the same image, whatever the tree.
    for (i, (s, m)) in measured.iter().enumerate() {
        if let Some((s0, m0)) = measured[..i]
            .iter()
            .find(|(o, om)| o.image_class() == s.image_class() && om.rows.len() == h as usize)
        {
            let expect = select_rows(&m0.pixels, w, &m.rows);
            if let Some(p) = expect.iter().zip(&m.pixels).position(|(a, b)| a != b) {
                bail!(
                    "{}: '{}' and '{}' made different images (pixel {p} of the traced rows)",
                    case.name,
                    s0.label,
                    s.label
                );
            }
        }
    }
    let mut records: Vec<Record> = measured
        .iter()
        .map(|(s, m)| {
            let full = m.rows.len() == h as usize;
            let r = select_rows(&reference.pixels, w, &m.rows);
            Record {
                scene: case.name.clone(),
                knob: s.knob.to_string(),
                setting: s.label.clone(),
                accel: s.accel.name().to_string(),
                depth: s.depth,
                precision: s.precision.name().to_string(),
                spp: s.spp,
                rows: m.rows.len(),
                build_s: m.build_s,
                render_s: m.render_s,
                render_estimated: !full,
                sah_cost: m.sah_cost,
                nodes: m.nodes,
                rmse: metrics::rmse(&m.pixels, &r),
                max_error: metrics::max_error(&m.pixels, &r),
                srgb_diff_share: metrics::srgb_diff_share(&m.pixels, &r),
                flip: full.then(|| metrics::flip_mean(&r, &m.pixels, w, h)),
                pareto: false,
            }
        })
        .collect();
    let points: Vec<(f64, f64)> = records.iter().map(|r| (r.render_s, r.rmse)).collect();
    for (r, on) in records.iter_mut().zip(metrics::pareto_front(&points)) {
        r.pareto = on;
    }
    Ok((records, note))
}

/// The extremes report: every extreme scene x precision x accelerator.
pub(crate) fn measure_extremes(size: u32, mesh_triangles: u32) -> Result<Vec<ExtremeRecord>> {
    const KINDS: [AccelKind; 3] = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd];
    let mut out = Vec::new();
    for case in extreme::cases(size, mesh_triangles) {
        let err = |e: anyhow::Error| anyhow!("{}: {e}", case.name);
        let w32 = shade::World::new(&case.scene).map_err(|e| anyhow!("{}: {e}", case.name))?;
        let w64 =
            shade::double::World::new(&case.scene).map_err(|e| anyhow!("{}: {e}", case.name))?;
        let camera64 = case.camera64();
        let mut films = Vec::new();
        for kind in KINDS {
            films.push((
                Precision::Single,
                kind,
                image::<F32>(&w32, &case.camera, kind).map_err(err)?,
            ));
        }
        for kind in KINDS {
            films.push((
                Precision::Double,
                kind,
                image::<F64>(&w64, &camera64, kind).map_err(err)?,
            ));
        }
        // The f64 brute-force image: the reference of both precisions.
        let reference = films[KINDS.len()].2.clone();
        for (precision, kind, film) in films {
            let check = case.check(&film);
            out.push(ExtremeRecord {
                scene: case.name.to_string(),
                precision: precision.name().to_string(),
                accel: kind.name().to_string(),
                max_error: metrics::max_error(&film, &reference),
                acne: check.acne,
                leaks: check.leaks,
                spills: check.spills,
                non_finite: check.non_finite,
                lit_checked: check.lit,
                hit_checked: check.hit,
                background_checked: check.background,
            });
        }
    }
    Ok(out)
}

/// The scale/offset table: the example scene at every placement x precision x accelerator,
/// against the f64 brute-force image of the unmoved scene.
pub(crate) fn measure_scales() -> Result<Vec<ScaleRecord>> {
    const KINDS: [AccelKind; 3] = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd];
    let (w, h) = (scaled::WIDTH, scaled::HEIGHT);
    let base = scaled::example();
    let reference = {
        let p = Prepared::<F64>::new("example", &base, w, h)?;
        image::<F64>(&p.world, &p.camera, AccelKind::None)?
    };
    let mut out = Vec::new();
    for placement in scaled::placements() {
        let scene = scaled::scene(&placement);
        let name = &placement.name;
        let single = Prepared::<F32>::new(name, &scene, w, h)?;
        let double = Prepared::<F64>::new(name, &scene, w, h)?;
        for precision in [Precision::Single, Precision::Double] {
            let mut none: Option<Vec<Vec3>> = None;
            for kind in KINDS {
                let image = match precision {
                    Precision::Single => image::<F32>(&single.world, &single.camera, kind),
                    Precision::Double => image::<F64>(&double.world, &double.camera, kind),
                }
                .map_err(|e| anyhow!("{name}: {e}"))?;
                let d = scaled::diff(&image, &reference, base.background);
                let none = none.get_or_insert_with(|| image.clone());
                out.push(ScaleRecord {
                    scene: name.clone(),
                    scale: placement.scale,
                    offset: placement.offset,
                    precision: precision.name().to_string(),
                    accel: kind.name().to_string(),
                    max_error: d.max_error,
                    differing: d.differing,
                    holes: d.geometry,
                    darker: d.darker,
                    lighter: d.lighter,
                    non_finite: d.non_finite,
                    same_as_none: *none == image,
                });
            }
        }
    }
    Ok(out)
}
