//! The loaders on real model files made by other tools (see `shared/models/README.md`), found
//! through the environment variable `SAHARA_MODELS`. Skipped, with a note, where it is unset or
//! the folder is missing (a fresh clone); `.ci/run` sets it.
//!
//! Facts checked, read from the files themselves (counting `v` and `f` lines, and the GLB's JSON):
//! - `stanford-bunny.obj` (MeshLab): 35 947 `v` of which the faces use 34 834 (only those are
//!   kept), 69 451 triangular `f`, one `vn 0 0 0` that every
//!   face uses (so no usable normals), `mtllib scene/test.mtl` that does not exist beside it;
//!   bounds (−0.094690, 0.032987, −0.061874) to (0.061009, 0.187321, 0.058800).
//! - `teapot.obj` (Blender): 3 644 `v`, 6 320 triangular `f`, the same zero normal and missing
//!   library; bounds (−3, 0, −2) to (3.434, 3.15, 2).
//! - `Box.glb`: not the plain Khronos sample the README describes but its Draco-compressed
//!   variant (`extensionsRequired: ["KHR_draco_mesh_compression"]`, accessors without buffer
//!   views, 1 200 bytes): one node with a matrix whose child has the mesh, one material "Red"
//!   (baseColorFactor 0.8 0 0, metallic 0, roughness 1); its decoding is checked in
//!   `compressed.rs`.

use glam::Vec3;
use scene::Scene;
use std::path::PathBuf;

fn models() -> Option<PathBuf> {
    match std::env::var_os("SAHARA_MODELS") {
        Some(d) if PathBuf::from(&d).is_dir() => Some(PathBuf::from(d)),
        Some(d) => {
            println!(
                "skipped: SAHARA_MODELS={} is not a folder",
                PathBuf::from(d).display()
            );
            None
        }
        None => {
            println!(
                "skipped: SAHARA_MODELS is not set (the real models live outside the project)"
            );
            None
        }
    }
}

fn bounds(s: &Scene) -> (glam::DVec3, glam::DVec3) {
    let mut lo = glam::DVec3::INFINITY;
    let mut hi = glam::DVec3::NEG_INFINITY;
    for m in &s.meshes {
        for p in &m.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    (lo, hi)
}

#[track_caller]
fn assert_near(a: impl Into<glam::DVec3>, b: impl Into<glam::DVec3>) {
    let (a, b) = (a.into(), b.into());
    assert!((a - b).abs().max_element() < 1e-6, "{a} is not near {b}");
}

#[track_caller]
fn check_obj(s: &Scene, triangles: usize, vertices: usize, lo: Vec3, hi: Vec3) {
    assert_eq!(s.triangle_count(), triangles);
    assert_eq!(
        s.meshes.len(),
        1,
        "one material, no usable normals: one flat mesh"
    );
    assert!(s.meshes[0].normals.is_none());
    assert_eq!(s.meshes[0].positions.len(), vertices);
    assert_eq!(s.materials, vec![scene::Material::default()]);
    assert!(s.camera.is_none() && s.lights.is_empty());
    let (a, b) = bounds(s);
    assert_near(a, lo);
    assert_near(b, hi);
    let w = s.warnings.join("\n");
    assert!(
        w.contains("scene/test.mtl") && w.contains("zero length"),
        "{w}"
    );
}

#[test]
fn stanford_bunny() {
    let Some(dir) = models() else { return };
    let s = scene::load(&dir.join("stanford-bunny.obj")).unwrap();
    check_obj(
        &s,
        69_451,
        34_834,
        Vec3::new(-0.094690, 0.032987, -0.061874),
        Vec3::new(0.061009, 0.187321, 0.058800),
    );
}

#[test]
fn utah_teapot() {
    let Some(dir) = models() else { return };
    let s = scene::load(&dir.join("teapot.obj")).unwrap();
    // 3 644 `v` lines, of which some are duplicates by value: all referenced, all kept.
    check_obj(
        &s,
        6_320,
        3_644,
        Vec3::new(-3.0, 0.0, -2.0),
        Vec3::new(3.434, 3.15, 2.0),
    );
}
