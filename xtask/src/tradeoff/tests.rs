//! The sweep's settings, the precisions and sampled rows against full renders, and a tiny
//! scene's sweep end to end.

use super::measure::*;
use super::report::*;
use super::sweep::*;
use super::*;
use sahara::accel::{AccelKind, KdBuild};
use sahara::fixtures::{extreme, scaled};
use sahara::spd;

#[test]
fn the_sweep_varies_one_knob_at_a_time() {
    let s = sweep(8);
    assert_eq!(s[0], Setting::base());
    for x in &s {
        let reference = x.label == Setting::reference().label;
        assert_eq!(x.spp != 1, x.knob == "spp" || reference, "{}", x.label);
    }
    let spps: Vec<u32> = s
        .iter()
        .filter(|x| x.knob == "spp")
        .map(|x| x.spp)
        .collect();
    assert_eq!(spps, vec![4, 16]);
    // Every setting but the depth sweep and the reference renders at the default depth;
    // only the precision knob renders in f64.
    for x in &s {
        let reference = x.label == Setting::reference().label;
        assert_eq!(x.depth != 3, x.knob == "depth" || reference, "{}", x.label);
        assert_eq!(
            x.precision == Precision::Double,
            x.knob == "precision",
            "{}",
            x.label
        );
    }
    assert!(s.iter().any(|x| x.depth == REFERENCE_DEPTH));
    // Brute force: f32 on sampled rows; f64 only where it is traced in full.
    let none: Vec<_> = s.iter().filter(|x| x.accel == AccelKind::None).collect();
    assert_eq!(none.len(), 1);
    assert_eq!(none[0].coverage, Coverage::Rows { stride: 8 });
    let full = sweep(1);
    let none: Vec<_> = full.iter().filter(|x| x.accel == AccelKind::None).collect();
    assert_eq!(none.len(), 2);
    assert!(none.iter().all(|x| x.coverage == Coverage::Full));
    assert!(none.iter().any(|x| x.precision == Precision::Double));
    let labels: Vec<&str> = s.iter().map(|x| x.label.as_str()).collect();
    for l in [
        "kd exact",
        "kd binned:8",
        "kd binned:32",
        "bsp (defaults)",
        "kd C_T 60, C_I 20",
        "f64, kd, depth 3",
        "f64, bsp, depth 3",
    ] {
        assert!(labels.contains(&l), "{l}");
    }
    let r = Setting::reference();
    assert_eq!(
        (r.precision, r.accel, r.params.kd.build, r.depth, r.spp),
        (Precision::Double, AccelKind::Kd, KdBuild::Exact, 8, 16)
    );
}

#[test]
fn f64_and_spp_render_and_sampled_rows_match_the_full_render() {
    let case = SceneCase::new("ships".into(), spd::ships(), 8).unwrap();
    let f32_image = render_setting(&case, &Setting::base(), 1).unwrap();
    let f64_setting = Setting {
        precision: Precision::Double,
        ..Setting::base()
    };
    let f64_image = render_setting(&case, &f64_setting, 1).unwrap();
    assert_eq!(f64_image.pixels.len(), 64);
    // The same picture, not the same bits.
    assert!(metrics::rmse(&f32_image.pixels, &f64_image.pixels) < 0.05);
    assert!(f64_image.sah_cost > 0.0 && f64_image.nodes > 0);
    // 4 spp: antialiased, so not the 1-spp image; the row-sampled path (brute force on
    // big scenes) traces the same pixels as the full render, bit for bit.
    let spp4 = Setting {
        spp: 4,
        ..Setting::base()
    };
    let full = render_setting(&case, &spp4, 1).unwrap();
    assert_ne!(full.pixels, f32_image.pixels);
    let rows = Setting {
        coverage: Coverage::Rows { stride: 4 },
        ..spp4
    };
    let sampled = render_setting(&case, &rows, 1).unwrap();
    let w = case.width() as usize;
    for (k, &y) in sampled.rows.iter().enumerate() {
        let y = y as usize;
        assert_eq!(
            sampled.pixels[k * w..(k + 1) * w],
            full.pixels[y * w..(y + 1) * w],
            "row {y}"
        );
    }
}

#[test]
fn rows_cover_the_image_or_a_sample() {
    assert_eq!(rows_of(Coverage::Full, 3), vec![0, 1, 2]);
    assert_eq!(
        rows_of(Coverage::Rows { stride: 4 }, 16),
        vec![2, 6, 10, 14]
    );
    assert_eq!(rows_of(Coverage::Rows { stride: 64 }, 16), vec![8]);
}

#[test]
fn a_tiny_scene_sweep_checks_images_and_fills_the_report() {
    let case = SceneCase::new("tree(2)".into(), spd::tree(2), 16).unwrap();
    let (records, note) = measure_scene(&case, &sweep(4), 4, 1).unwrap();
    assert!(note.contains("agrees with brute force"), "{note}");
    assert_eq!(records.len(), sweep(4).len());
    for r in &records {
        assert!(r.rmse.is_finite() && r.max_error.is_finite());
        if r.depth == REFERENCE_DEPTH && r.precision == "f64" {
            assert_eq!((r.rmse, r.max_error, r.srgb_diff_share), (0.0, 0.0, 0.0));
        }
        assert_eq!(r.flip.is_some(), r.accel != "none", "{}", r.setting);
    }
    // All settings of depth 3, one precision and 1 spp made one image: the same errors.
    for precision in ["f32", "f64"] {
        let mut same = records.iter().filter(|r| {
            r.depth == 3 && r.spp == 1 && r.accel != "none" && r.precision == precision
        });
        let base = same.next().unwrap();
        for r in same {
            assert_eq!(
                (r.rmse, r.max_error),
                (base.rmse, base.max_error),
                "{}",
                r.setting
            );
        }
    }
    // More samples come closer to the 16-spp reference.
    let err = |spp: u32| {
        records
            .iter()
            .find(|r| r.knob == "spp" && r.spp == spp)
            .map(|r| r.rmse)
            .unwrap()
    };
    let base = records.iter().find(|r| r.knob == "base").unwrap().rmse;
    assert!(
        err(16) < err(4) && err(4) < base,
        "{base} {} {}",
        err(4),
        err(16)
    );
    assert!(records.iter().any(|r| r.pareto));
    let report = Report {
        mode: "test".into(),
        width: 16,
        height: 16,
        repeats: 1,
        threads: 1,
        reference: "r".into(),
        flip: "f".into(),
        notes: vec![note],
        records,
        extremes: measure_extremes(9, 50).unwrap(),
        scales: measure_scales().unwrap(),
        seconds: 0.0,
    };
    let md = markdown(&report);
    assert!(md.contains("| tree(2) | base |"), "{md}");
    assert!(md.contains("| one sphere | f32 | kd |"), "{md}");
    assert!(md.contains("| one sphere | f64 | kd |"), "{md}");
    assert!(md.contains("| offset 1e7 | f32 | kd |"), "{md}");
    assert_eq!(report.extremes.len(), 6 * extreme::cases(9, 50).len());
    for e in report.extremes.iter().filter(|e| e.precision == "f64") {
        assert_eq!(e.non_finite, 0, "{}", e.scene);
        if e.accel == "none" {
            assert_eq!(e.max_error, 0.0);
        }
    }
    assert_eq!(report.scales.len(), 2 * 3 * scaled::placements().len());
    // The unmoved scene in f64 is the reference itself.
    let identity = report
        .scales
        .iter()
        .find(|x| x.scene == "scale 1e0" && x.precision == "f64" && x.accel == "none")
        .unwrap();
    assert_eq!((identity.max_error, identity.differing), (0.0, 0));
}
