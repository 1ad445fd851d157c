//! `KHR_lights_punctual` as the loader reads it: each light type with its photometric falloff,
//! placed and turned by its node (spot and directional directions along the node's −Z, scale
//! ignored), cone angles and ranges outside the extension's limits, and lights whose node gives
//! no position or direction.

use super::*;
use crate::{Falloff, LightKind};
use glam::{DVec3, Vec3};
use serde_json::{json, Value};

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            out.push(if k <= c.len() {
                char::from(A[(n >> (18 - 6 * k) & 63) as usize])
            } else {
                '='
            });
        }
    }
    out
}

/// A document of one unindexed triangle (node 0) and `lights`, each on the node of `nodes`
/// at the same position (node `i + 1` holds light `i`).
fn doc(lights: Value, nodes: Vec<Value>) -> Value {
    let mut bin = Vec::new();
    for v in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        bin.extend(v.to_le_bytes());
    }
    let mut all = vec![json!({"mesh": 0})];
    for (i, mut n) in nodes.into_iter().enumerate() {
        n["extensions"] = json!({"KHR_lights_punctual": {"light": i}});
        all.push(n);
    }
    let roots: Vec<usize> = (0..all.len()).collect();
    json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": lights}},
        "scenes": [{"nodes": roots}],
        "nodes": all,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36,
                     "uri": format!("data:application/octet-stream;base64,{}", base64(&bin))}]
    })
}

fn load(v: &Value) -> Result<Scene, LoadError> {
    parse(
        v.to_string().as_bytes(),
        Path::new("/nonexistent-sahara/lights.gltf"),
        &LoadOptions::default(),
    )
}

#[track_caller]
fn assert_near(a: DVec3, b: DVec3) {
    assert!((a - b).abs().max_element() < 1e-6, "{a} is not near {b}");
}

#[test]
fn each_light_type_is_placed_and_turned_by_its_node() {
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let lights = json!([
        {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 8.0, "range": 12.0},
        {"type": "spot", "intensity": 3.0, "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.5}},
        {"type": "spot", "intensity": 3.0, "spot": {}},
        {"type": "directional", "intensity": 2.0}
    ]);
    // 90° about +y: −Z turns to −X. Scale changes neither direction nor intensity.
    let turned = json!({"translation": [1.0, 2.0, 3.0], "rotation": [0.0, s, 0.0, s],
                        "scale": [5.0, 5.0, 5.0]});
    let sc = load(&doc(
        lights,
        vec![turned.clone(), turned.clone(), json!({}), turned],
    ))
    .unwrap();
    assert!(sc.warnings.is_empty(), "{:?}", sc.warnings);
    let l = &sc.lights;
    assert_eq!(l.len(), 4);
    assert_near(l[0].position, DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(l[0].kind, LightKind::Point);
    assert_eq!(l[0].color, Some(Vec3::new(8.0, 4.0, 2.0)));
    assert_eq!(l[0].falloff, Falloff::Photometric { range: Some(12.0) });
    let LightKind::Spot {
        direction,
        inner_cone,
        outer_cone,
    } = l[1].kind
    else {
        panic!("{:?}", l[1].kind)
    };
    assert_near(direction, DVec3::NEG_X);
    assert_near(l[1].position, DVec3::new(1.0, 2.0, 3.0));
    assert_eq!((inner_cone, outer_cone), (0.1f32.into(), 0.5f32.into()));
    assert_eq!(l[1].falloff, Falloff::Photometric { range: None });
    // The extension's defaults: inner 0, outer pi/4, along −Z.
    let LightKind::Spot {
        direction,
        inner_cone,
        outer_cone,
    } = l[2].kind
    else {
        panic!("{:?}", l[2].kind)
    };
    assert_near(direction, DVec3::NEG_Z);
    assert_eq!(inner_cone, 0.0);
    assert!((outer_cone - std::f64::consts::FRAC_PI_4).abs() < 1e-7);
    let LightKind::Directional { direction } = l[3].kind else {
        panic!("{:?}", l[3].kind)
    };
    assert_near(direction, DVec3::NEG_X);
    assert_eq!(l[3].position, DVec3::ZERO);
    assert_eq!(l[3].color, Some(Vec3::splat(2.0)));
}

#[test]
fn cones_and_ranges_outside_the_limits_are_clamped_with_a_warning() {
    let lights = json!([
        {"type": "spot", "spot": {"innerConeAngle": 1.2, "outerConeAngle": 3.0}},
        {"type": "point", "range": 0.0}
    ]);
    let sc = load(&doc(lights, vec![json!({}), json!({})])).unwrap();
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert_eq!(
        sc.lights[0].kind,
        LightKind::Spot {
            direction: DVec3::NEG_Z,
            inner_cone: 1.2f32.into(),
            outer_cone: half_pi
        }
    );
    assert_eq!(sc.lights[1].falloff, Falloff::Photometric { range: None });
    for w in [WARN_SPOT_CONE, WARN_LIGHT_RANGE] {
        assert!(sc.warnings.iter().any(|x| x == w), "{w}: {:?}", sc.warnings);
    }
}

#[test]
fn a_light_without_a_direction_is_an_error_naming_it() {
    let lights = json!([{"type": "point"}, {"type": "directional"}]);
    // A zero scale collapses the node's −Z axis: no direction.
    let flat = json!({"scale": [0.0, 0.0, 0.0]});
    let e = load(&doc(lights, vec![json!({}), flat]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("light 1 (node 2)") && e.contains("direction"),
        "{e}"
    );
}
