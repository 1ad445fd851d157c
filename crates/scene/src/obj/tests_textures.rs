//! OBJ/MTL `map_Kd` with files the tests write: the texture decoded once, texture coordinates
//! flipped to the top-left origin and kept only for faces of textured materials, the image
//! beside its library and confined to the model's folder; missing and corrupt maps warn; no
//! panic on fuzzed map bytes.

use super::*;
use crate::gltf::tests_textures::png;
use proptest::prelude::*;
use std::path::PathBuf;

const TEXELS: [u8; 12] = [0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 255];

/// A textured quad (material `tex`) and an untextured triangle (`plain`) that also names `vt`s.
const OBJ: &str = "mtllib lib/m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                   vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n\
                   usemtl tex\nf 1/1 2/2 3/3 4/4\nusemtl plain\nf 1/5 2/5 3/5\nf 1/1 3/3 4/4\n";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sahara-scene-obj-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("lib")).unwrap();
    d
}

fn write(d: &Path, map: &str, image: Option<&[u8]>) -> Scene {
    std::fs::write(d.join("m.obj"), OBJ).unwrap();
    let mtl = format!(
        "newmtl tex\nKd 0.5 1 1\nmap_Kd {map}\nnewmtl plain\nKd 1 0 0\nnewmtl unused\nmap_Kd {map}\n"
    );
    std::fs::write(d.join("lib/m.mtl"), mtl).unwrap();
    if let Some(bytes) = image {
        std::fs::write(d.join("lib/four.png"), bytes).unwrap();
    }
    load(&d.join("m.obj"), &LoadOptions::default()).unwrap()
}

#[test]
fn map_kd_is_read_beside_its_library_with_flipped_vt() {
    let d = dir("map");
    let s = write(&d, "-s 1 1 1 four.png", Some(&png(2, 2, &TEXELS)));
    assert_eq!(
        s.textures.len(),
        1,
        "one image for both materials that name it"
    );
    assert_eq!(s.textures[0].srgb, TEXELS);
    let tex = s
        .materials
        .iter()
        .position(|m| m.texture.is_some())
        .unwrap();
    assert_eq!(s.materials[tex].color, Vec3::new(0.5, 1.0, 1.0));
    let m = s
        .meshes
        .iter()
        .find(|m| m.material as usize == tex)
        .unwrap();
    let uvs = m.uvs.as_ref().unwrap();
    assert_eq!(m.triangles.len(), 2);
    // Each vertex's uv is its (x, 1 - y): `vt` k is vertex k's corner, v flipped.
    for (p, uv) in m.positions.iter().zip(uvs) {
        assert_eq!(*uv, [p.x as f32, 1.0 - p.y as f32], "at {p}");
    }
    // The untextured material keeps one vertex per position (its `vt`s are dropped).
    let plain = s
        .meshes
        .iter()
        .find(|m| m.material as usize != tex)
        .unwrap();
    assert!(plain.uvs.is_none());
    assert_eq!(plain.triangles.len(), 2);
    assert_eq!(
        plain.positions.len(),
        4,
        "vertices shared across different vt"
    );
    assert!(
        !s.warnings.iter().any(|w| w.contains("not used")),
        "{:?}",
        s.warnings
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn missing_corrupt_and_outside_maps_warn() {
    let d = dir("bad");
    let mut half = png(2, 2, &TEXELS);
    half.truncate(half.len() / 2);
    for (map, image) in [
        ("nothing-here.png", None),
        ("four.png", Some(half.as_slice())),
        ("four.png", Some(b"P6 2 2 255 not a png".as_slice())),
        ("../../outside.png", None),
    ] {
        let s = write(&d, map, image);
        assert!(s.textures.is_empty(), "{map}");
        assert!(s.materials.iter().all(|m| m.texture.is_none()));
        assert!(s.meshes.iter().all(|m| m.uvs.is_none()));
        let w = s.warnings.iter().find(|w| w.contains("map_Kd")).unwrap();
        assert!(w.contains("\"tex\"") && w.contains(map), "{w}");
        if map.starts_with("..") {
            assert!(w.contains("outside the model's folder"), "{w}");
        }
        // The constant colour stays.
        assert!(s
            .materials
            .iter()
            .any(|m| m.color == Vec3::new(0.5, 1.0, 1.0)));
    }
    let _ = std::fs::remove_dir_all(&d);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// `map_Kd` images with bytes changed and cut, and mutated `map_Kd` statements: no panic.
    #[test]
    fn fuzzed_map_kd_never_panics(
        flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
        map in "[ -~]{0,12}",
    ) {
        let mut image = png(2, 2, &TEXELS);
        for (at, x) in flips {
            let n = image.len();
            image[at % n] ^= x;
        }
        if let Some(c) = cut {
            image.truncate(c % (image.len() + 1));
        }
        let mtl = format!("newmtl tex\nmap_Kd {map}\nnewmtl plain\nmap_Kd four.png\n");
        let s = parse_with(
            OBJ.as_bytes(),
            Path::new("/n/m.obj"),
            &|_| Ok(mtl.clone().into_bytes()),
            &|_, _| Ok(image.clone()),
        );
        if let Ok(s) = s {
            for t in &s.textures {
                prop_assert_eq!(t.srgb.len(), 3 * t.width as usize * t.height as usize);
            }
            for m in &s.meshes {
                if let Some(uv) = &m.uvs {
                    prop_assert_eq!(uv.len(), m.positions.len());
                }
            }
        }
    }
}
