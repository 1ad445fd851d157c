//! `render --heatmap` end to end: the PNG beside the image holds the image's pixels in the
//! colour map with a colour bar beside them, a fixed scale clamps, and bad values exit 2
//! before any work and write nothing.

use std::path::{Path, PathBuf};

mod common;

use common::{example, render, stderr};

fn scratch(name: &str) -> PathBuf {
    common::scratch("heatmap", name)
}

fn viridis(t: f64) -> [u8; 3] {
    let c = colorous::VIRIDIS.eval_continuous(t);
    [c.r, c.g, c.b]
}

/// The scale's top the summary reports for `kind`.
fn reported_top(e: &str, kind: &str) -> f64 {
    let key = format!("({kind} heatmap, scale 0 to ");
    let at = e
        .find(&key)
        .unwrap_or_else(|| panic!("no {kind} heatmap in: {e}"))
        + key.len();
    e[at..].split(')').next().unwrap().parse().unwrap()
}

#[test]
fn heatmaps_beside_a_png_show_each_pixel_in_the_colour_map_with_a_bar() {
    let d = scratch("png");
    let out = d.join("out.png");
    let (steps, tests) = (d.join("steps.png"), d.join("tests.png"));
    let o = render(&[
        example().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "120",
        "--heatmap",
        &format!("steps={}", steps.display()),
        "--heatmap",
        &format!("tests:8={}", tests.display()),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    let top = reported_top(&e, "steps");
    assert!(top >= 1.0 && top.fract() == 0.0, "{top}");
    assert_eq!(reported_top(&e, "tests"), 8.0);
    let (w, h) = (120u32, 90u32);
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (w, h));

    // Auto scale: every image pixel is the colour of a whole count in 0..=top, the top's
    // colour is there, and the bar beside the image runs from the top's colour to 0's.
    let map = image::open(&steps).unwrap().to_rgb8();
    assert!(map.width() > w && map.height() >= h);
    let palette: Vec<[u8; 3]> = (0..=top as u32)
        .map(|k| viridis(f64::from(k) / top))
        .collect();
    let mut seen_top = false;
    for y in 0..h {
        for x in 0..w {
            let p = map.get_pixel(x, y).0;
            assert!(
                palette.contains(&p),
                "pixel {x},{y} {p:?} is no count's colour"
            );
            seen_top |= p == viridis(1.0);
        }
    }
    assert!(seen_top, "no pixel at the scale's top");
    let column: Vec<[u8; 3]> = (0..map.height())
        .map(|y| map.get_pixel(w + 14, y).0)
        .collect();
    let first = column
        .iter()
        .position(|p| *p == viridis(1.0))
        .expect("the bar's top");
    let last = column
        .iter()
        .rposition(|p| *p == viridis(0.0))
        .expect("the bar's bottom");
    assert!(last > first + 50, "bar rows {first}..{last}");

    // Fixed scale 8: counts of 8 and more all take the top colour, and the top label gets a
    // '+' when some exceed it (tests on this scene reach above 8).
    let fixed = image::open(&tests).unwrap().to_rgb8();
    let top_px = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| fixed.get_pixel(x, y).0 == viridis(1.0))
        .count();
    assert!(top_px > 100, "only {top_px} pixels at the top colour");
    assert!(fixed.width() > map.width() - 20);
    std::fs::remove_dir_all(&d).unwrap();
}

/// The UINT channel `name` of the EXR at `p`, and the layer's width.
fn exr_uint(p: &Path, name: &str) -> Option<(usize, Vec<u32>)> {
    use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
    let img = read_all_flat_layers_from_file(p).unwrap();
    let layer = &img.layer_data[0];
    let c = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)?;
    match &c.sample_data {
        FlatSamples::U32(v) => Some((layer.size.0, v.clone())),
        _ => panic!("{name} is not UINT"),
    }
}

#[test]
fn each_pixel_is_the_colour_of_its_count_in_the_exr() {
    let d = scratch("exact");
    let out = d.join("out.exr");
    let (steps, rays) = (d.join("steps.png"), d.join("rays.png"));
    let o = render(&[
        example().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "80",
        "--aov",
        "steps",
        "--heatmap",
        &format!("steps={}", steps.display()),
        "--heatmap",
        &format!("rays:3={}", rays.display()),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, counts) = exr_uint(&out, "steps").expect("the steps channel");
    // rays was recorded for its heatmap alone: not in the file.
    assert!(exr_uint(&out, "rays").is_none());
    let top = f64::from(*counts.iter().max().unwrap());
    assert_eq!(reported_top(&stderr(&o), "steps"), top);
    let map = image::open(&steps).unwrap().to_rgb8();
    for (i, &c) in counts.iter().enumerate() {
        let (x, y) = ((i % w) as u32, (i / w) as u32);
        assert_eq!(
            map.get_pixel(x, y).0,
            viridis(f64::from(c) / top),
            "pixel {x},{y}"
        );
    }
    // rays:3: a pixel of 3 rays or more takes the top colour (the primary ray, shadow rays to
    // two lights and reflections: some reach it, some do not).
    let r = image::open(&rays).unwrap().to_rgb8();
    let at_top = (0..60)
        .flat_map(|y| (0..80).map(move |x| (x, y)))
        .filter(|&(x, y)| r.get_pixel(x, y).0 == viridis(1.0))
        .count();
    assert!(at_top > 0 && at_top < 80 * 60, "{at_top}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_heatmap_values_exit_2_and_write_nothing() {
    let d = scratch("bad");
    let out = d.join("out.png");
    let missing = d.join("no/such/folder/h.png");
    let missing = format!("steps={}", missing.display());
    for (arg, says) in [
        ("nodes=h.png", "unknown count 'nodes'"),
        ("steps:0=h.png", "not a positive finite number"),
        ("steps:many=h.png", "not a positive finite number"),
        ("steps", "expected KIND=FILE.png"),
        ("steps=", "no file after '='"),
        ("steps=h.jpg", "must end in .png"),
        (missing.as_str(), "cannot write there"),
    ] {
        let o = render(&[
            example().to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--heatmap",
            arg,
        ]);
        assert_eq!(o.status.code(), Some(2), "{arg}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{arg}: {}", stderr(&o));
        assert!(!out.exists(), "{arg}: the image was written");
    }
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
    std::fs::remove_dir_all(&d).unwrap();
}
