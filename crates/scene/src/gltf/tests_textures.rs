//! glTF base-colour textures and vertex colours with files the tests write: a 2x2 PNG with
//! known texels embedded in a GLB buffer view, in a `data:` URI and as an external file, shared
//! by two materials; samplers, `texCoord` sets and `KHR_texture_transform`; `COLOR_0`; missing,
//! corrupt and outside images (a warning and the constant colour); no panic on fuzzed images.

use super::tests::{base64, glb, temp_dir};
use super::*;
use crate::{Filter, Wrap, IDENTITY_TRANSFORM};
use glam::Vec3;
use proptest::prelude::*;
use serde_json::{json, Value};

/// Black, white / red, blue (rows from the top), as sRGB bytes.
const TEXELS: [u8; 12] = [0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 255];

pub(crate) fn png(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    let img = image_textures::RgbImage::from_raw(width, height, rgb.to_vec()).unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image_textures::ImageFormat::Png)
        .unwrap();
    out.into_inner()
}

/// A unit quad: positions (48 bytes), TEXCOORD_0 (32), TEXCOORD_1 (32), indices (12), COLOR_0
/// as normalised u8 VEC4 (16): 140 bytes.
fn quad_bin() -> Vec<u8> {
    let mut b = Vec::new();
    for v in [0f32, 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.] {
        b.extend(v.to_le_bytes());
    }
    for v in [0f32, 1., 1., 1., 1., 0., 0., 0.] {
        b.extend(v.to_le_bytes());
    }
    for v in [0.5f32, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5] {
        b.extend(v.to_le_bytes());
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        b.extend(i.to_le_bytes());
    }
    b.extend([
        255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255,
    ]);
    b
}

/// A document of the quad (buffer 0, `buffer`), with `images`, two materials using texture 0
/// (`info` is material 0's texture info) and the quad drawn with material 0 and, by a second
/// node, material 1.
fn textured(buffer: Value, images: Value, info: Value, sampler: Value) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"mesh": 1, "translation": [0, 0, -1]}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 2},
                             "indices": 3, "material": 0}]},
            {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "COLOR_0": 4},
                             "indices": 3, "material": 1}]}
        ],
        "materials": [
            {"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1, 1, 1], "metallicFactor": 0,
                                      "baseColorTexture": info}},
            {"pbrMetallicRoughness": {"metallicFactor": 0, "baseColorTexture": {"index": 0}}}
        ],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [sampler],
        "images": images,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
            {"bufferView": 4, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC4"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 32},
            {"buffer": 0, "byteOffset": 80, "byteLength": 32},
            {"buffer": 0, "byteOffset": 112, "byteLength": 12},
            {"buffer": 0, "byteOffset": 124, "byteLength": 16}
        ],
        "buffers": [buffer]
    })
}

fn data(bytes: &[u8], mime: &str) -> String {
    format!("data:{mime};base64,{}", base64(bytes))
}

fn parse_in(dir: &Path, name: &str, bytes: &[u8]) -> Scene {
    parse(bytes, &dir.join(name), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("unexpected error: {e}"))
}

/// The checks every source of the 2x2 image must pass.
fn check_textured(s: &Scene) {
    assert_eq!(s.textures.len(), 1, "decoded once for two materials");
    let t = &s.textures[0];
    assert_eq!((t.width, t.height), (2, 2));
    assert_eq!(t.srgb, TEXELS);
    let (a, b) = (s.materials[0], s.materials[1]);
    assert_eq!(a.texture.unwrap().texture, 0);
    assert_eq!(b.texture.unwrap().texture, 0);
    assert_eq!(
        a.color,
        Vec3::new(0.5, 1.0, 1.0),
        "the factor stays the colour"
    );
    let textured: Vec<&crate::Mesh> = s.meshes.iter().filter(|m| m.uvs.is_some()).collect();
    assert_eq!(textured.len(), 2);
    let uvs = textured[0].uvs.as_ref().unwrap();
    assert_eq!(uvs.len(), textured[0].positions.len());
    assert!(
        !s.warnings.iter().any(|w| w.contains("not used")),
        "{:?}",
        s.warnings
    );
}

fn sampler() -> Value {
    json!({})
}

#[test]
fn image_in_a_data_uri() {
    let bin = quad_bin();
    let v = textured(
        json!({"byteLength": bin.len(), "uri": data(&bin, "application/octet-stream")}),
        json!([{"uri": data(&png(2, 2, &TEXELS), "image/png")}]),
        json!({"index": 0}),
        sampler(),
    );
    let s = parse_in(
        Path::new("/nonexistent-sahara"),
        "t.gltf",
        v.to_string().as_bytes(),
    );
    check_textured(&s);
}

#[test]
fn image_in_an_external_file_and_refused_outside() {
    let dir = temp_dir("textures-external");
    let bin = quad_bin();
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    std::fs::write(dir.join("maps/four texels.png"), png(2, 2, &TEXELS)).unwrap();
    let v = textured(
        json!({"byteLength": bin.len(), "uri": "quad.bin"}),
        json!([{"uri": "maps/four%20texels.png"}]),
        json!({"index": 0}),
        sampler(),
    );
    check_textured(&parse_in(&dir, "t.gltf", v.to_string().as_bytes()));
    // The same image reached from outside the model's folder: a warning, the constant colour.
    let sub = dir.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(sub.join("quad.bin"), &bin).unwrap();
    let v = textured(
        json!({"byteLength": bin.len(), "uri": "quad.bin"}),
        json!([{"uri": "../maps/four%20texels.png"}]),
        json!({"index": 0}),
        sampler(),
    );
    let s = parse_in(&sub, "t.gltf", v.to_string().as_bytes());
    assert!(s.textures.is_empty() && s.materials[0].texture.is_none());
    assert!(
        s.meshes.iter().all(|m| m.uvs.is_none()),
        "no texture: no uvs"
    );
    let w = s
        .warnings
        .iter()
        .find(|w| w.contains("four%20texels"))
        .unwrap();
    assert!(
        w.contains("outside the model's folder") && w.contains("material 0"),
        "{w}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn image_in_a_glb_buffer_view() {
    let mut bin = quad_bin();
    let image = png(2, 2, &TEXELS);
    let at = bin.len();
    bin.extend(&image);
    let mut v = textured(
        json!({"byteLength": bin.len()}),
        json!([{"bufferView": 5, "mimeType": "image/png"}]),
        json!({"index": 0}),
        sampler(),
    );
    v["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": at, "byteLength": image.len()}));
    let file = glb(v.to_string().as_bytes(), Some(&bin));
    check_textured(&parse_in(Path::new("/nonexistent-sahara"), "t.glb", &file));
}

#[test]
fn jpeg_images_decode() {
    let img = image_textures::RgbImage::from_pixel(8, 8, image_textures::Rgb([200, 150, 50]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image_textures::ImageFormat::Jpeg)
        .unwrap();
    let bin = quad_bin();
    let v = textured(
        json!({"byteLength": bin.len(), "uri": data(&bin, "application/octet-stream")}),
        json!([{"uri": data(out.get_ref(), "image/jpeg")}]),
        json!({"index": 0}),
        sampler(),
    );
    let s = parse_in(Path::new("/n"), "t.gltf", v.to_string().as_bytes());
    let t = &s.textures[0];
    assert_eq!((t.width, t.height), (8, 8));
    for px in t.srgb.chunks(3) {
        for (c, want) in px.iter().zip([200u8, 150, 50]) {
            assert!(c.abs_diff(want) <= 3, "{px:?}");
        }
    }
}

#[test]
fn sampler_tex_coord_and_transform() {
    let bin = quad_bin();
    let info = json!({"index": 0, "texCoord": 0, "extensions": {"KHR_texture_transform":
        {"offset": [0.5, 0.25], "rotation": 0.0, "scale": [2.0, 3.0], "texCoord": 1}}});
    let v = textured(
        json!({"byteLength": bin.len(), "uri": data(&bin, "application/octet-stream")}),
        json!([{"uri": data(&png(2, 2, &TEXELS), "image/png")}]),
        info,
        json!({"wrapS": 33071, "wrapT": 33648, "magFilter": 9728}),
    );
    let s = parse_in(Path::new("/n"), "t.gltf", v.to_string().as_bytes());
    let t = s.materials[0].texture.unwrap();
    assert_eq!(
        (t.wrap_s, t.wrap_t),
        (Wrap::ClampToEdge, Wrap::MirroredRepeat)
    );
    assert_eq!(t.filter, Filter::Nearest);
    assert_eq!(
        t.tex_coord, 1,
        "the transform's texCoord overrides the info's"
    );
    assert_eq!(t.transform, [2.0, 0.0, 0.5, 0.0, 3.0, 0.25]);
    // Material 1: the same texture (so sampler), no transform, set 0.
    let d = s.materials[1].texture.unwrap();
    assert_eq!(
        (d.wrap_s, d.wrap_t, d.filter),
        (t.wrap_s, t.wrap_t, t.filter)
    );
    assert_eq!((d.tex_coord, d.transform), (0, IDENTITY_TRANSFORM));
    // Material 0's mesh holds TEXCOORD_1 (all 0.5), material 1's TEXCOORD_0.
    let m0 = s.meshes.iter().find(|m| m.material == 0).unwrap();
    assert!(m0.uvs.as_ref().unwrap().iter().all(|uv| *uv == [0.5, 0.5]));
    let m1 = s.meshes.iter().find(|m| m.material == 1).unwrap();
    assert!(m1.uvs.as_ref().unwrap().contains(&[0.0, 1.0]));
}

#[test]
fn color_0_becomes_vertex_colours() {
    let bin = quad_bin();
    let v = textured(
        json!({"byteLength": bin.len(), "uri": data(&bin, "application/octet-stream")}),
        json!([{"uri": data(&png(2, 2, &TEXELS), "image/png")}]),
        json!({"index": 0}),
        sampler(),
    );
    let s = parse_in(Path::new("/n"), "t.gltf", v.to_string().as_bytes());
    let m1 = s.meshes.iter().find(|m| m.material == 1).unwrap();
    let colours = m1.colors.as_ref().unwrap();
    assert_eq!(colours.len(), m1.positions.len());
    // Vertex k of the quad is (x, y) = (k in 1,2: 1; k in 2,3: 1): its colour by position.
    for (p, c) in m1.positions.iter().zip(colours) {
        let want = match (p.x as i32, p.y as i32) {
            (0, 0) => Vec3::X,
            (1, 0) => Vec3::Y,
            (1, 1) => Vec3::Z,
            _ => Vec3::ONE,
        };
        assert_eq!(*c, want, "at {p}");
    }
    let m0 = s.meshes.iter().find(|m| m.material == 0).unwrap();
    assert!(m0.colors.is_none(), "a primitive without COLOR_0 has none");
}

#[test]
fn missing_and_corrupt_images_warn_and_keep_the_constant_colour() {
    let bin = quad_bin();
    let mut bad_png = png(2, 2, &TEXELS);
    bad_png.truncate(bad_png.len() / 2);
    for (image, what) in [
        (json!({"uri": "no-such-image.png"}), "\"no-such-image.png\""),
        (
            json!({"uri": data(b"GIF89a not really", "image/gif")}),
            "image 0 (data: URI)",
        ),
        (
            json!({"uri": data(&bad_png, "image/png")}),
            "image 0 (data: URI)",
        ),
    ] {
        let v = textured(
            json!({"byteLength": bin.len(), "uri": data(&bin, "application/octet-stream")}),
            json!([image]),
            json!({"index": 0}),
            sampler(),
        );
        let s = parse_in(
            Path::new("/nonexistent-sahara"),
            "t.gltf",
            v.to_string().as_bytes(),
        );
        assert!(s.textures.is_empty());
        assert!(s.materials.iter().all(|m| m.texture.is_none()));
        assert_eq!(s.materials[0].color, Vec3::new(0.5, 1.0, 1.0));
        let w: Vec<&String> = s.warnings.iter().filter(|w| w.contains(what)).collect();
        // One warning per material that uses the image (decoded, and failed, once).
        assert!(!w.is_empty(), "{what}: {:?}", s.warnings);
        assert!(
            w[0].contains("material 0") && w[0].contains("constant colour"),
            "{}",
            w[0]
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// A GLB whose embedded image is a PNG with bytes changed and cut: never a panic, and the
    /// image either decodes to the size it says or is a warning.
    #[test]
    fn fuzzed_glb_images_never_panic(
        flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6),
        cut in proptest::option::of(any::<usize>()),
        junk in proptest::collection::vec(any::<u8>(), 0..64),
    ) {
        let mut image = png(2, 2, &TEXELS);
        for (at, x) in flips {
            let n = image.len();
            image[at % n] ^= x;
        }
        if let Some(c) = cut {
            image.truncate(c % (image.len() + 1));
        }
        image.extend(junk);
        let mut bin = quad_bin();
        let at = bin.len();
        bin.extend(&image);
        let mut v = textured(
            json!({"byteLength": bin.len()}),
            json!([{"bufferView": 5, "mimeType": "image/png"}]),
            json!({"index": 0}),
            sampler(),
        );
        v["bufferViews"].as_array_mut().unwrap()
            .push(json!({"buffer": 0, "byteOffset": at, "byteLength": image.len()}));
        let file = glb(v.to_string().as_bytes(), Some(&bin));
        let s = parse(&file, Path::new("/n/t.glb"), &LoadOptions::default()).unwrap();
        for t in &s.textures {
            prop_assert_eq!(t.srgb.len(), 3 * t.width as usize * t.height as usize);
        }
        prop_assert!(s.textures.len() == 1 || s.warnings.iter().any(|w| w.contains("image 0")));
    }
}
