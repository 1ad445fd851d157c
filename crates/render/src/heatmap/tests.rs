//! Unit tests of the heatmap: colours at known counts, clamping, the colour bar and its
//! labels, argument parsing.

use super::*;

fn viridis(t: f64) -> [u8; 3] {
    let c = colorous::VIRIDIS.eval_continuous(t);
    [c.r, c.g, c.b]
}

#[test]
fn zero_is_the_dark_end_and_the_top_the_bright_end() {
    let values = [0.0, 5.0, 10.0, 2.5];
    let top = scale_top(values, Scale::Auto);
    assert_eq!(top, 10.0);
    let h = draw(&values, 2, 2, top, false, "steps");
    assert_eq!(h.pixel(0, 0), viridis(0.0));
    assert_eq!(h.pixel(0, 1), viridis(1.0));
    assert_eq!(h.pixel(1, 0), viridis(0.5));
    assert_eq!(h.pixel(1, 1), viridis(0.25));
    // Viridis: dark purple at 0, yellow at 1.
    assert_eq!(viridis(0.0), [68, 1, 84]);
    assert_eq!(viridis(1.0), [253, 231, 37]);
}

#[test]
fn a_fixed_max_clamps_above_it_and_marks_its_label() {
    let values = [0.0, 50.0, 100.0, 400.0];
    let top = scale_top(values, Scale::Fixed(100.0));
    assert_eq!(top, 100.0);
    let h = draw(&values, 4, 1, top, true, "tests");
    assert_eq!(h.pixel(2, 0), viridis(1.0));
    assert_eq!(h.pixel(3, 0), viridis(1.0));
    assert_eq!(h.pixel(1, 0), viridis(0.5));
    let (v, d) = ticks(100.0);
    assert_eq!(v, [0.0, 20.0, 40.0, 60.0, 80.0, 100.0]);
    assert_eq!(ticks(3.0).0, [0.0, 1.0, 2.0, 3.0]);
    assert_eq!(d, 0);
    // The '+' after the top label widens the canvas by one glyph.
    let unclamped = draw(&[0.0, 50.0, 100.0, 40.0], 4, 1, 100.0, true, "tests");
    assert_eq!(
        h.layout.canvas.0,
        unclamped.layout.canvas.0 + font::ADVANCE * h.layout.scale
    );
}

#[test]
fn an_all_zero_image_is_the_bottom_colour() {
    let values = [0.0; 6];
    let top = scale_top(values, Scale::Auto);
    assert_eq!(top, 1.0);
    let h = draw(&values, 3, 2, top, false, "rays");
    assert!((0..3).all(|x| (0..2).all(|y| h.pixel(x, y) == viridis(0.0))));
}

#[test]
fn the_colour_bar_runs_from_the_top_colour_down_to_zero_with_labelled_ticks() {
    let (w, hgt) = (300u32, 300u32);
    let values: Vec<f64> = (0..w * hgt).map(|i| f64::from(i % 97)).collect();
    let h = draw(&values, w, hgt, 96.0, false, "steps");
    let l = h.layout;
    assert!(l.canvas.0 > w && l.canvas.1 >= hgt);
    let mid = l.bar_x + l.bar_w / 2;
    assert_eq!(h.pixel(mid, l.bar_top), viridis(1.0));
    assert_eq!(h.pixel(mid, l.bar_bottom - 1), viridis(0.0));
    // Lightness falls down the bar.
    let luma =
        |c: [u8; 3]| 0.2126 * f64::from(c[0]) + 0.7152 * f64::from(c[1]) + 0.0722 * f64::from(c[2]);
    let mut last = f64::INFINITY;
    for y in (l.bar_top..l.bar_bottom).step_by(8) {
        let v = luma(h.pixel(mid, y));
        assert!(v <= last + 1.0, "bar not monotonic at row {y}");
        last = v;
    }
    // Ink right of the bar (ticks and numbers) and above it (the title); none in the image.
    let ink = |x0: u32, x1: u32, y0: u32, y1: u32| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| h.pixel(x, y) == INK)
            .count()
    };
    assert!(ink(l.bar_x + l.bar_w, l.canvas.0, l.bar_top, l.canvas.1) > 50);
    assert!(ink(l.bar_x, l.canvas.0, 0, l.bar_top) > 10);
    assert_eq!(ink(0, w, 0, hgt), 0);
    // The tick at 0 sits on the bar's bottom row, the top's on its top row.
    let tick_x = l.bar_x + l.bar_w + 1;
    assert_eq!(h.pixel(tick_x, l.bar_bottom - 1), INK);
    assert_eq!(h.pixel(tick_x, l.bar_top), INK);
    let mut png = Vec::new();
    h.write_png(&mut png).unwrap();
    let back = image::load_from_memory(&png).unwrap().to_rgb8();
    assert_eq!(back.dimensions(), l.canvas);
    assert_eq!(back.as_raw(), &h.rgb);
}

#[test]
fn a_tiny_image_gets_a_canvas_tall_enough_for_its_bar() {
    let h = draw(&[1.0], 1, 1, 1.0, false, "rays");
    assert!(h.layout.canvas.1 > 80);
    assert!(h.layout.bar_bottom > h.layout.bar_top + 50);
}

#[test]
fn ticks_and_labels() {
    let (v, d) = ticks(0.5);
    assert_eq!(v, [0.0, 0.1, 0.2, 0.30000000000000004, 0.4, 0.5]);
    assert_eq!(d, 1);
    assert_eq!(label(0.30000000000000004, 1), "0.3");
    assert_eq!(label(1234.0, 0), "1234");
    assert_eq!(label(12.5, 0), "12.5");
    let (v, _) = ticks(1037.0);
    assert_eq!(v.first(), Some(&0.0));
    assert_eq!(v.last(), Some(&1037.0));
    assert_eq!(v, [0.0, 200.0, 400.0, 600.0, 800.0, 1037.0]);
    // Labels at least 3/4 of a step apart.
    let (v, _) = ticks(95.0);
    assert_eq!(v, [0.0, 20.0, 40.0, 60.0, 80.0, 95.0]);
}

#[test]
fn arguments_parse_and_bad_ones_say_why() {
    assert_eq!(
        parse_heatmap("steps=a/h.png").unwrap(),
        HeatmapArg {
            kind: CountKind::Steps,
            scale: Scale::Auto,
            path: "a/h.png".into()
        }
    );
    assert_eq!(
        parse_heatmap("tests:250=t.PNG").unwrap().scale,
        Scale::Fixed(250.0)
    );
    assert_eq!(
        parse_heatmap("rays:0.5=r.png").unwrap().kind,
        CountKind::Rays
    );
    for (bad, says) in [
        ("nodes=a.png", "unknown count 'nodes'"),
        ("steps", "expected KIND=FILE.png"),
        ("steps=", "no file after '='"),
        ("steps=a.jpg", "must end in .png"),
        ("steps:0=a.png", "not a positive finite number"),
        ("steps:-3=a.png", "not a positive finite number"),
        ("steps:abc=a.png", "not a positive finite number"),
        ("steps:inf=a.png", "not a positive finite number"),
    ] {
        let e = parse_heatmap(bad).unwrap_err();
        assert!(e.contains(says), "{bad}: {e}");
    }
}
