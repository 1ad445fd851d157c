//! Sampling a 2x2 texture with known texels at known points: each wrap mode, nearest and
//! bilinear, with a transform; the sRGB table against the IEC 61966-2-1 formula.

use super::*;
use scene::{texture_transform, IDENTITY_TRANSFORM};

/// Texels, rows from the top: black, white / red, blue (sRGB bytes).
fn four() -> Textures {
    Textures::new(vec![Texture {
        name: "four".into(),
        width: 2,
        height: 2,
        srgb: vec![0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 255],
    }])
}

fn reference(wrap: Wrap, filter: Filter) -> TextureRef {
    TextureRef {
        texture: 0,
        tex_coord: 0,
        wrap_s: wrap,
        wrap_t: wrap,
        filter,
        transform: IDENTITY_TRANSFORM,
    }
}

const BLACK: Color = Color::ZERO;
const WHITE: Color = Color::ONE;
const RED: Color = Color::X;
const BLUE: Color = Color::Z;

#[test]
fn nearest_picks_the_texel_under_the_point_in_each_wrap_mode() {
    let t = four();
    let at = |w: Wrap, u: f32, v: f32| t.sample(&reference(w, Filter::Nearest), [u, v]);
    for w in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
        assert_eq!(at(w, 0.25, 0.25), BLACK, "{w:?}");
        assert_eq!(at(w, 0.75, 0.25), WHITE, "{w:?}");
        assert_eq!(at(w, 0.25, 0.75), RED, "{w:?}");
        assert_eq!(at(w, 0.75, 0.75), BLUE, "{w:?}");
    }
    // u 1.25 is texel column 2, u 1.75 column 3, u -0.25 column -1.
    assert_eq!(at(Wrap::Repeat, 1.25, 0.25), BLACK);
    assert_eq!(at(Wrap::Repeat, 1.75, 0.25), WHITE);
    assert_eq!(at(Wrap::Repeat, -0.25, 0.25), WHITE);
    assert_eq!(at(Wrap::ClampToEdge, 1.25, 0.25), WHITE);
    assert_eq!(at(Wrap::ClampToEdge, 1.75, 0.25), WHITE);
    assert_eq!(at(Wrap::ClampToEdge, -0.25, 0.25), BLACK);
    assert_eq!(at(Wrap::MirroredRepeat, 1.25, 0.25), WHITE);
    assert_eq!(at(Wrap::MirroredRepeat, 1.75, 0.25), BLACK);
    assert_eq!(at(Wrap::MirroredRepeat, -0.25, 0.25), BLACK);
    assert_eq!(at(Wrap::MirroredRepeat, -0.75, 0.25), WHITE);
    // v wraps the same way down the columns.
    assert_eq!(at(Wrap::Repeat, 0.25, 1.75), RED);
    assert_eq!(at(Wrap::ClampToEdge, 0.25, 5.0), RED);
    assert_eq!(at(Wrap::MirroredRepeat, 0.25, 1.25), RED);
}

#[test]
fn bilinear_blends_linear_values_between_texel_centres() {
    let t = four();
    let at = |w: Wrap, u: f32, v: f32| t.sample(&reference(w, Filter::Linear), [u, v]);
    // At texel centres, the texel itself.
    assert_eq!(at(Wrap::Repeat, 0.25, 0.25), BLACK);
    assert_eq!(at(Wrap::Repeat, 0.75, 0.75), BLUE);
    // Half way between black and white: 0.5 linear (not the sRGB byte 128, 0.216).
    assert_eq!(at(Wrap::ClampToEdge, 0.5, 0.25), Color::splat(0.5));
    // The centre of the image: the mean of the four.
    let mean = (BLACK + WHITE + RED + BLUE) / 4.0;
    assert!((at(Wrap::Repeat, 0.5, 0.5) - mean).abs().max_element() < 1e-6);
    // A quarter of the way: 3/4 black + 1/4 white.
    assert!(
        (at(Wrap::Repeat, 0.375, 0.25) - Color::splat(0.25))
            .abs()
            .max_element()
            < 1e-6
    );
    // At the left edge u = 0, the neighbours are column -1 and 0.
    assert_eq!(at(Wrap::ClampToEdge, 0.0, 0.25), BLACK);
    assert_eq!(at(Wrap::Repeat, 0.0, 0.25), Color::splat(0.5));
    assert_eq!(at(Wrap::MirroredRepeat, 0.0, 0.25), BLACK);
    // At the bottom edge v = 1 with REPEAT: red and black, blended half and half.
    assert_eq!(at(Wrap::Repeat, 0.25, 1.0), (RED + BLACK) * 0.5);
}

#[test]
fn transform_offset_rotation_scale() {
    let t = four();
    let mut r = reference(Wrap::ClampToEdge, Filter::Nearest);
    // Scale 0.5 then offset 0.5 along u: (0.5, 0.5) → (0.75, 0.25), the white texel.
    r.transform = texture_transform([0.5, 0.0], 0.0, [0.5, 0.5]);
    assert_eq!(t.sample(&r, [0.5, 0.5]), WHITE);
    // (0.9, 1.0) → (0.95, 0.5): the lower right texel.
    assert_eq!(t.sample(&r, [0.9, 1.0]), BLUE);
    // The extension's example: offset [0, 1], rotation π/2, scale 0.5 maps the unit square
    // onto the lower left quadrant: (1, 0) → (0, 0.5), (0, 1) → (0.5, 1), (1, 1) → (0.5, 0.5).
    let m = texture_transform([0.0, 1.0], std::f32::consts::FRAC_PI_2, [0.5, 0.5]);
    let apply = |u: f32, v: f32| [m[0] * u + m[1] * v + m[2], m[3] * u + m[4] * v + m[5]];
    let close = |a: [f32; 2], b: [f32; 2]| (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6;
    assert!(close(apply(1.0, 0.0), [0.0, 0.5]), "{:?}", apply(1.0, 0.0));
    assert!(close(apply(0.0, 1.0), [0.5, 1.0]), "{:?}", apply(0.0, 1.0));
    assert!(close(apply(1.0, 1.0), [0.5, 0.5]), "{:?}", apply(1.0, 1.0));
    assert!(close(apply(0.0, 0.0), [0.0, 1.0]));
    // Sampled: the quadrant's lower left texel is red.
    r.transform = m;
    assert_eq!(t.sample(&r, [0.5, 0.5]), RED);
}

#[test]
fn srgb_decoding_is_exact() {
    let t = four();
    assert_eq!(t.to_linear[0], 0.0);
    assert_eq!(t.to_linear[255], 1.0);
    // Linear segment: 10 / 255 / 12.92.
    assert_eq!(t.to_linear[10], (10.0f64 / 255.0 / 12.92) as f32);
    // The power segment at 128: ((128/255 + 0.055) / 1.055)^2.4 = 0.2158605...
    assert_eq!(t.to_linear[128], 0.215_860_5_f32);
    assert_eq!(srgb_to_linear(0.5), ((0.5f64 + 0.055) / 1.055).powf(2.4));
    for (i, &x) in t.to_linear.iter().enumerate() {
        assert_eq!(x, srgb_to_linear(i as f64 / 255.0) as f32);
        if i > 0 {
            assert!(x > t.to_linear[i - 1], "monotone at {i}");
        }
    }
    // A texel of byte 128 samples as exactly that value.
    let grey = Textures::new(vec![Texture {
        name: "grey".into(),
        width: 1,
        height: 1,
        srgb: vec![128, 128, 128],
    }]);
    let r = reference(Wrap::Repeat, Filter::Linear);
    assert_eq!(grey.sample(&r, [0.3, 0.9]), Color::splat(0.215_860_5));
}

#[test]
fn far_and_non_finite_coordinates_do_not_panic() {
    let t = four();
    for w in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
        for f in [Filter::Nearest, Filter::Linear] {
            for uv in [
                [f32::NAN, 0.5],
                [f32::INFINITY, f32::NEG_INFINITY],
                [1e30, -1e30],
                [f32::MAX, f32::MIN],
            ] {
                let c = t.sample(&reference(w, f), uv);
                assert!(
                    c.is_finite() && c.min_element() >= 0.0,
                    "{w:?} {f:?} {uv:?}"
                );
            }
        }
    }
    // A reference to a texture that does not exist, or texels that do not match the size.
    let mut r = reference(Wrap::Repeat, Filter::Nearest);
    r.texture = 7;
    assert_eq!(t.sample(&r, [0.5, 0.5]), WHITE);
}
