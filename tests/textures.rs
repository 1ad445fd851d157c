//! Textures and vertex colours end to end: a 2x2 texture with known texels on a quad seen face
//! on (each quadrant its texel's colour, through every accelerator, packets and ray by ray, in
//! f32 and f64); vertex colours multiplying the base colour; the Khronos Duck (through
//! `SAHARA_MODELS`, skipped with a note where it is unset) yellow where its texture is.

use glam::{DVec3, Vec3};
use sahara::accel::{Accel, AccelKind};
use sahara::scene::{
    Filter, Light, Material, Mesh, Scene, Texture, TextureRef, Wrap, IDENTITY_TRANSFORM,
};
use sahara::shade::{count_work, render, Camera, Control, Film, Settings, World};
use std::path::PathBuf;

const W: u32 = 32;

/// The unit quad `[-1, 1]²` at z = 0 facing +z, uv (0, 0) at its upper left (−1, 1).
fn quad(material: u32, uvs: bool, colors: Option<Vec<Vec3>>) -> Mesh {
    Mesh {
        positions: vec![
            DVec3::new(-1.0, 1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(-1.0, -1.0, 0.0),
        ],
        normals: None,
        colors,
        uvs: uvs.then(|| vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
        triangles: vec![[0, 3, 2], [0, 2, 1]],
        material,
    }
}

fn matte(color: Vec3, texture: Option<TextureRef>) -> Material {
    Material {
        color,
        kd: 1.0,
        ks: 0.0,
        shine: 1.0,
        transmittance: 0.0,
        ior: 1.0,
        texture,
    }
}

fn scene(material: Material, mesh: Mesh) -> Scene {
    Scene {
        lights: vec![Light::whitted(DVec3::new(0.0, 0.0, 50.0), None)],
        materials: vec![material],
        meshes: vec![mesh],
        textures: vec![Texture {
            name: "four".into(),
            width: 2,
            height: 2,
            srgb: vec![0, 0, 0, 255, 255, 255, 255, 0, 0, 0, 0, 255],
        }],
        ..Scene::default()
    }
}

fn nearest() -> TextureRef {
    TextureRef {
        texture: 0,
        tex_coord: 0,
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::Repeat,
        filter: Filter::Nearest,
        transform: IDENTITY_TRANSFORM,
    }
}

/// Renders `s` face on (the quad fills the middle of a W x W image), f32, with `kind`; the film
/// of the packet renderer and that of the ray-by-ray counting pass.
fn films(s: &Scene, kind: AccelKind) -> (Film, Film) {
    let world = World::new(s).unwrap();
    let accel = Accel::build(kind, &world);
    let cam = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0, W, W).unwrap();
    let st = Settings::default();
    let a = render(&world, &accel, &cam, &st, Control::default()).unwrap();
    let b = count_work(&world, &accel, &cam, &st, Control::default()).unwrap();
    (a.film, b.film)
}

/// The pixel at fractions (fx, fy) of the image, y down.
fn at(f: &Film, fx: f32, fy: f32) -> Vec3 {
    f.get((fx * W as f32) as u32, (fy * W as f32) as u32)
}

#[test]
fn each_quadrant_shows_its_texel() {
    let s = scene(
        matte(Vec3::new(1.0, 1.0, 0.5), Some(nearest())),
        quad(0, true, None),
    );
    let (first, _) = films(&s, AccelKind::None);
    for kind in [AccelKind::None, AccelKind::Bsp, AccelKind::Kd] {
        let (packets, rays) = films(&s, kind);
        assert_eq!(
            packets, first,
            "{kind:?}: same image with every accelerator"
        );
        assert_eq!(packets, rays, "{kind:?}: packets and single rays agree");
    }
    let f = &first;
    // Upper left: black; upper right: white × (1, 1, 0.5); lower left red; lower right blue × 0.5.
    assert_eq!(at(f, 0.4, 0.4), Vec3::ZERO);
    let white = at(f, 0.6, 0.4);
    assert!(white.x > 0.9 && white.y == white.x && (white.z - 0.5 * white.x).abs() < 1e-6);
    let red = at(f, 0.4, 0.6);
    assert!(red.x > 0.9 && red.y == 0.0 && red.z == 0.0, "{red}");
    let blue = at(f, 0.6, 0.6);
    assert!(blue.z > 0.45 && blue.x == 0.0 && blue.y == 0.0, "{blue}");
    // f64 gives the same colours.
    let world = sahara::shade::double::World::new(&s).unwrap();
    let accel = sahara::accel::double::Accel::build(AccelKind::Kd, &world);
    let cam = sahara::shade::double::Camera::look_at(
        DVec3::new(0.0, 0.0, 4.0),
        DVec3::ZERO,
        DVec3::Y,
        40.0,
        W,
        W,
    )
    .unwrap();
    let d = sahara::shade::double::render(
        &world,
        &accel,
        &cam,
        &Settings::default(),
        Control::default(),
    )
    .unwrap();
    for (fx, fy) in [(0.4, 0.4), (0.6, 0.4), (0.4, 0.6), (0.6, 0.6)] {
        let (a, b) = (at(f, fx, fy), at(&d.film, fx, fy));
        assert!((a - b).abs().max_element() < 1e-4, "{a} {b}");
    }
}

#[test]
fn textured_material_without_uvs_and_vertex_colours() {
    // The same material on a mesh without texture coordinates: the constant colour.
    let s = scene(
        matte(Vec3::new(1.0, 1.0, 0.5), Some(nearest())),
        quad(0, false, None),
    );
    let world = World::new(&s).unwrap();
    assert_eq!(
        world.shading_bytes(),
        2 * 2 + 12,
        "no side table: material indices and the 12 texel bytes"
    );
    let (f, _) = films(&s, AccelKind::Kd);
    let c = at(&f, 0.4, 0.4);
    assert!(
        c.x > 0.9 && c.y == c.x && (c.z - 0.5 * c.x).abs() < 1e-6,
        "{c}"
    );
    // Vertex colours multiply the base colour: red and green corners blend across the quad.
    let colors = vec![Vec3::X, Vec3::X, Vec3::Y, Vec3::Y];
    let s = scene(
        matte(Vec3::new(0.5, 1.0, 1.0), None),
        quad(0, false, Some(colors)),
    );
    let world = World::new(&s).unwrap();
    assert!(world.shading_bytes() > 2 * 2 + 12, "colours stored");
    let (f, rays) = films(&s, AccelKind::Kd);
    assert_eq!(f, rays);
    let top = at(&f, 0.5, 0.3);
    let bottom = at(&f, 0.5, 0.7);
    assert!(
        top.x > 0.0 && top.z == 0.0 && top.x * 2.0 > top.y / 2.0,
        "{top}"
    );
    assert!(bottom.y > bottom.x * 2.0 && bottom.z == 0.0, "{bottom}");
    // At the middle row, half red (× 0.5) and half green (× 1).
    let mid = f.get(W / 2, W / 2);
    assert!(((mid.y / mid.x) - 2.0).abs() < 0.4, "{mid}");
}

fn models() -> Option<PathBuf> {
    match std::env::var_os("SAHARA_MODELS") {
        Some(d) if PathBuf::from(&d).join("Duck.glb").is_file() => Some(PathBuf::from(d)),
        _ => {
            println!("skipped: SAHARA_MODELS is unset or has no Duck.glb");
            None
        }
    }
}

/// Hue in degrees of a linear RGB colour, and its saturation (max − min over max).
fn hue_saturation(c: Vec3) -> (f32, f32) {
    let (max, min) = (c.max_element(), c.min_element());
    if max <= 0.0 {
        return (0.0, 0.0);
    }
    let d = max - min;
    let h = if d == 0.0 {
        0.0
    } else if max == c.x {
        60.0 * ((c.y - c.z) / d).rem_euclid(6.0)
    } else if max == c.y {
        60.0 * ((c.z - c.x) / d + 2.0)
    } else {
        60.0 * ((c.x - c.y) / d + 4.0)
    };
    (h, d / max)
}

#[test]
fn the_duck_is_yellow() {
    let Some(dir) = models() else { return };
    let s = sahara::scene::load(&dir.join("Duck.glb")).unwrap();
    assert_eq!(s.textures.len(), 1, "{:?}", s.warnings);
    assert!(s.materials.iter().any(|m| m.texture.is_some()));
    assert!(
        !s.warnings.iter().any(|w| w.contains("not used")),
        "{:?}",
        s.warnings
    );
    let mut world = World::new(&s).unwrap();
    let accel = Accel::build(AccelKind::Kd, &world);
    let (w, h) = (96, 72);
    let cam = Camera::framing(&world.bounding_box(), w, h).unwrap();
    world.add_light(cam.origin(), None);
    let out = render(
        &world,
        &accel,
        &cam,
        &Settings::default(),
        Control::default(),
    )
    .unwrap();
    let (mut hit, mut yellow) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let c = out.film.get(x, y);
            if c == world.background() || c.max_element() < 0.05 {
                continue;
            }
            hit += 1;
            let (hue, sat) = hue_saturation(c);
            if (40.0..70.0).contains(&hue) && sat > 0.5 {
                yellow += 1;
            }
        }
    }
    assert!(hit > 1000, "the duck fills the frame ({hit} pixels)");
    // Most of the duck is its yellow body (the beak is orange, the eyes dark).
    assert!(yellow * 10 > hit * 7, "{yellow} yellow of {hit} lit pixels");
}
