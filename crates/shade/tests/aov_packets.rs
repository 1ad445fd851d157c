//! The surface AOVs (depth, normal, albedo, primitive) that the render takes from its 2x2
//! packets' primary hits, against a single-ray reference: each pixel's first sample's ray
//! traced alone (`Query::nearest`, `World::surface`, `shade::albedo`), bit for bit, on the
//! example scene (spheres, flat and smoothly shaded triangles, a mirror), in f32 and f64,
//! with and without the counts, at one and four samples, for a window whose size is odd so
//! that packets along its edges have inactive lanes.

use accel::{AccelKind, AccelParams};
use shade::{Aov, AovSet, Control, PixelAov, Precision, Rendered, Settings};
use std::path::Path;

fn example() -> scene::Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/example.nff");
    scene::load(&path).expect("the example scene loads")
}

const W: u32 = 37;
const H: u32 = 23;

fn surface_set(counts: bool) -> AovSet {
    let mut s = AovSet::EMPTY;
    for a in [Aov::Depth, Aov::Normal, Aov::Albedo, Aov::Primitive] {
        s.insert(a);
    }
    if counts {
        s.insert(Aov::Steps);
    }
    s
}

/// The single-ray reference of every pixel, for one precision's modules.
macro_rules! reference {
    ($name:ident, $shade:ident, $accel:ident, $p:ty) => {
        fn $name(scene: &scene::Scene, spp: u32) -> Vec<PixelAov> {
            use accel::$accel::Query;
            let world = <$p as Precision>::world(scene).unwrap();
            let camera = <$p as Precision>::camera(scene.camera.as_ref(), &world, W, H).unwrap();
            let accel =
                <$p as Precision>::build_accel(AccelKind::Kd, &world, &AccelParams::default());
            let (dx, dy) = shade::sample_offsets(spp)[0];
            let mut out = Vec::new();
            for y in 0..H {
                for x in 0..W {
                    let ray = camera.ray_at(x, y, dx as _, dy as _);
                    let mut p = PixelAov::default();
                    if let Some(hit) = accel.nearest(&world, &ray, f64::INFINITY as _) {
                        let s: shade::$shade::SurfacePoint = world.surface(&ray, &hit);
                        let n = s.shading_normal;
                        p.depth = hit.t as f32;
                        p.normal = [n.x as f32, n.y as f32, n.z as f32];
                        p.albedo = shade::$shade::albedo(&world.materials()[s.material], &s);
                        p.primitive = hit.prim;
                    }
                    out.push(p);
                }
            }
            out
        }
    };
}
reference!(reference_f32, single, single, shade::F32);
reference!(reference_f64, double, double, shade::F64);

fn rendered<P: Precision>(scene: &scene::Scene, spp: u32, counts: bool) -> Rendered {
    let world = P::world(scene).unwrap();
    let camera = P::camera(scene.camera.as_ref(), &world, W, H).unwrap();
    let accel = P::build_accel(AccelKind::Kd, &world, &AccelParams::default());
    let s = Settings {
        aovs: surface_set(counts),
        spp,
        ..Settings::default()
    };
    P::render(&world, &accel, &camera, &s, Control::default()).unwrap()
}

fn bits(p: &PixelAov) -> (u32, [u32; 3], [u32; 3], u32) {
    (
        p.depth.to_bits(),
        p.normal.map(f32::to_bits),
        p.albedo.to_array().map(f32::to_bits),
        p.primitive,
    )
}

fn check<P: Precision>(reference: fn(&scene::Scene, u32) -> Vec<PixelAov>) {
    let scene = example();
    for spp in [1, 4] {
        let want = reference(&scene, spp);
        let (mut hits, mut misses) = (0, 0);
        for counts in [false, true] {
            let got = rendered::<P>(&scene, spp, counts);
            for y in 0..H {
                for x in 0..W {
                    let (g, w) = (got.aovs.get(x, y), &want[(y * W + x) as usize]);
                    assert_eq!(
                        bits(&g),
                        bits(w),
                        "pixel ({x}, {y}), spp {spp}, counts {counts}"
                    );
                    if w.primitive == u32::MAX {
                        misses += 1;
                    } else {
                        hits += 1;
                    }
                }
            }
        }
        // The window sees both the scene and the sky.
        assert!(hits > 0 && misses > 0, "{hits} hits, {misses} misses");
    }
}

#[test]
fn packet_aovs_are_the_single_rays_f32() {
    check::<shade::F32>(reference_f32);
}

#[test]
fn packet_aovs_are_the_single_rays_f64() {
    check::<shade::F64>(reference_f64);
}
