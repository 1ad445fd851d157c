//! Tests of the precision study on a small sphereflake.

use super::study::study;

#[test]
fn the_replay_reproduces_both_renders_and_the_oracle_agrees_with_f64_almost_everywhere() {
    let s = study(2, 48).unwrap();
    assert_eq!(s.replay_mismatches, [0, 0]);
    let f64_vs_oracle = &s.pairs[2];
    assert!(f64_vs_oracle.over_2_levels < 0.01, "{f64_vs_oracle:?}");
}
