//! Tests of the precision study on a small sphereflake.

use super::study::study;

#[test]
fn the_replay_reproduces_both_renders_and_the_oracle_agrees_with_f64_almost_everywhere() {
    let s = study(2, 48).unwrap();
    assert_eq!(s.replay_mismatches, [0, 0]);
    let f64_vs_oracle = &s.pairs[2];
    assert!(f64_vs_oracle.over_2_levels < 0.01, "{f64_vs_oracle:?}");
}

#[test]
fn double_double_division_and_normalisation_keep_their_106_bits() {
    use super::dd::{dd, div, D3};
    // Where `twofloat`'s own division keeps only f64's 53 bits (an error of 5.6e-17).
    let third = div(dd(1.0), dd(3.0));
    assert!((third * dd(3.0) - dd(1.0)).hi().abs() < 1e-30);
    let v = D3::of(glam::DVec3::new(-0.3, -0.9, -0.7)).normalize();
    assert!((v.length() - dd(1.0)).hi().abs() < 1e-30);
    // A point put on the plane z = -0.5 along a ray stays on it to double-double precision.
    let o = D3::of(glam::DVec3::new(2.1, 1.3, 1.7));
    let t = div(dd(-0.5) - o.z, v.z);
    assert!(((o + v * t).z + dd(0.5)).hi().abs() < 1e-30);
}
