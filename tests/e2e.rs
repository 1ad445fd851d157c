//! End to end: an NFF text through the loader, the world, every accelerator and the renderer,
//! checked against facts computed here analytically (shadows, mirror, misses).

use glam::Vec3;
use sahara::accel::{Accel, AccelKind};
use sahara::shade::{render, Camera, Control, Film, Settings, World};

const W: u32 = 96;
const H: u32 = 72;
const LIGHT: Vec3 = Vec3::new(0.0, 10.0, 0.0);
const BACKGROUND: Vec3 = Vec3::new(0.1, 0.2, 0.3);

/// Ground `|x|, |z| <= 4` at y = 0; a mirror wall `|x| <= 2, 0 <= y <= 3` at z = -3; a red
/// sphere in front of the mirror; a white blocker floating above the ground; one light above.
const SCENE: &str = "\
v
from 0 2 8
at 0 1 0
up 0 1 0
angle 50
hither 1
resolution 96 72
b 0.1 0.2 0.3
l 0 10 0
# ground
f 0.8 0.8 0.8 1 0 0 0 1
p 4
-4 0 -4
-4 0 4
4 0 4
4 0 -4
# a perfect mirror, no diffuse, no visible highlight
f 0 0 0 0 1 1000000 0 1
p 4
-2 0 -3
2 0 -3
2 3 -3
-2 3 -3
# red sphere
f 1 0 0 1 0 0 0 1
s 1 0.5 1 0.5
# blocker
f 1 1 1 1 0 0 0 1
s -1.5 2 0 0.4
";

const RED: (Vec3, f32) = (Vec3::new(1.0, 0.5, 1.0), 0.5);
const BLOCKER: (Vec3, f32) = (Vec3::new(-1.5, 2.0, 0.0), 0.4);

fn sphere_t(o: Vec3, d: Vec3, (c, r): (Vec3, f32)) -> Option<f32> {
    let f = o - c;
    let b = f.dot(d);
    let disc = b * b - (f.dot(f) - r * r);
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    [-b - s, -b + s].into_iter().find(|&t| t > 1e-4)
}

/// Distance along unit `d` to the plane `p[axis] = at` within the rectangle `lo..hi` of the
/// other two coordinates.
fn rect_t(o: Vec3, d: Vec3, axis: usize, at: f32, lo: Vec3, hi: Vec3) -> Option<f32> {
    if d[axis] == 0.0 {
        return None;
    }
    let t = (at - o[axis]) / d[axis];
    let p = o + d * t;
    let inside = (0..3).all(|k| k == axis || (p[k] >= lo[k] && p[k] <= hi[k]));
    (t > 1e-4 && inside).then_some(t)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum What {
    Ground,
    Mirror,
    Red,
    Blocker,
}

/// The nearest object along the unit ray, every object grown by `grow` (negative: shrunk).
fn nearest_grown(o: Vec3, d: Vec3, grow: f32) -> Option<(What, f32)> {
    let g = Vec3::splat(grow);
    let ground = rect_t(o, d, 1, 0.0, Vec3::splat(-4.0) - g, Vec3::splat(4.0) + g);
    let mirror = rect_t(
        o,
        d,
        2,
        -3.0,
        Vec3::new(-2.0, 0.0, 0.0) - g,
        Vec3::new(2.0, 3.0, 0.0) + g,
    );
    let hits = [
        (What::Ground, ground),
        (What::Mirror, mirror),
        (What::Red, sphere_t(o, d, (RED.0, RED.1 + grow))),
        (What::Blocker, sphere_t(o, d, (BLOCKER.0, BLOCKER.1 + grow))),
    ];
    hits.into_iter()
        .filter_map(|(w, t)| t.map(|t| (w, t)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// What the ray sees, when that is clear: `Some(None)` for a clear miss, `Some(Some(hit))`
/// when the same object is nearest with every object shrunk or grown by a margin, `None` near
/// silhouettes and edges, where the analytic answer and the renderer's may part by rounding.
fn sees(o: Vec3, d: Vec3) -> Option<Option<(What, f32)>> {
    const M: f32 = 0.02;
    match (nearest_grown(o, d, -M), nearest_grown(o, d, M)) {
        (None, None) => Some(None),
        (Some((a, _)), Some((b, _))) if a == b => Some(nearest_grown(o, d, 0.0)),
        _ => None,
    }
}

/// Whether the segment from `p` to the light passes clearly through one of `spheres`
/// (`Some(true)`), clearly outside all (`Some(false)`), or too close to a rim to say.
fn shadowed_by(p: Vec3, spheres: &[(Vec3, f32)]) -> Option<bool> {
    let d = (LIGHT - p).normalize();
    let mut clear = true;
    for &(c, r) in spheres {
        let t = (c - p).dot(d).clamp(0.0, (LIGHT - p).length());
        let dist = (p + d * t - c).length();
        if dist < r - 0.03 {
            return Some(true);
        }
        clear &= dist > r + 0.03;
    }
    clear.then_some(false)
}

fn scene_and_films() -> (Camera, Vec<(AccelKind, Film)>) {
    let dir = std::env::temp_dir().join(format!("sahara-e2e-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("e2e.nff");
    std::fs::write(&path, SCENE).unwrap();
    let scene = sahara::scene::load(&path).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(scene.resolution, Some((W, H)));
    assert_eq!(scene.background, BACKGROUND);
    let world = World::new(&scene).unwrap();
    assert_eq!((world.triangle_count(), world.sphere_count()), (4, 2));
    let camera = Camera::from_scene(scene.camera.as_ref().unwrap(), W, H).unwrap();
    let films = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd]
        .into_iter()
        .map(|kind| {
            let accel = Accel::build(kind, &world);
            let out = render(
                &world,
                &accel,
                &camera,
                &Settings::default(),
                Control::default(),
            )
            .unwrap();
            assert_eq!(out.stats.rays.primary, u64::from(W * H));
            (kind, out.film)
        })
        .collect();
    (camera, films)
}

#[test]
fn rendered_pixels_obey_shadows_mirrors_and_misses() {
    let (camera, films) = scene_and_films();
    let film = &films[0].1;

    // Every accelerator renders the same image as brute force.
    for (kind, f) in &films[1..] {
        assert!(f == film, "{kind:?} differs from brute force");
    }

    let (mut misses, mut shadow_pairs, mut mirror_red, mut mirror_sky) = (0, 0, 0, 0);
    for y in 0..H {
        for x in 0..W {
            let ray = camera.ray(x, y);
            let (o, d) = (ray.origin, ray.dir);
            let c = film.get(x, y);
            match sees(o, d) {
                Some(None) => {
                    // A miss is the background, exactly.
                    assert_eq!(c, BACKGROUND, "miss at ({x}, {y})");
                    misses += 1;
                }
                Some(Some((What::Ground, t))) => {
                    // A shadowed ground pixel is darker than its lit neighbours.
                    if shadowed_by(o + d * t, &[RED, BLOCKER]) != Some(true) {
                        continue;
                    }
                    assert_eq!(c, Vec3::ZERO, "({x}, {y}): no ambient, a shadow is black");
                    let (xi, yi) = (x as i64, y as i64);
                    for (nx, ny) in [(xi - 1, yi), (xi + 1, yi), (xi, yi - 1), (xi, yi + 1)] {
                        if nx < 0 || ny < 0 || nx >= i64::from(W) || ny >= i64::from(H) {
                            continue;
                        }
                        let r2 = camera.ray(nx as u32, ny as u32);
                        if let Some(Some((What::Ground, t2))) = sees(r2.origin, r2.dir) {
                            if shadowed_by(r2.origin + r2.dir * t2, &[RED, BLOCKER]) == Some(false)
                            {
                                let lit = film.get(nx as u32, ny as u32);
                                assert!(c.x < lit.x, "({x}, {y}) {c:?} vs lit {lit:?}");
                                shadow_pairs += 1;
                            }
                        }
                    }
                }
                Some(Some((What::Mirror, t))) => {
                    let p = o + d * t;
                    let r = Vec3::new(d.x, d.y, -d.z);
                    match sees(p, r) {
                        Some(Some((What::Red, t))) => {
                            // The mirror shows the red sphere: red and nothing else, as bright
                            // as the sphere itself where the light reaches it.
                            assert!(c.y == 0.0 && c.z == 0.0, "({x}, {y}) {c:?}");
                            let q = p + r * t;
                            let n = (q - RED.0).normalize();
                            let ndl = n.dot((LIGHT - q).normalize());
                            if ndl > 0.05 && shadowed_by(q, &[BLOCKER]) == Some(false) {
                                assert!((c.x - ndl).abs() < 0.01, "({x}, {y}) {c:?} vs {ndl}");
                                mirror_red += 1;
                            }
                        }
                        Some(None) => {
                            // Reflected sky: the background times Ks = 1.
                            assert_eq!(c, BACKGROUND, "mirror sky at ({x}, {y})");
                            mirror_sky += 1;
                        }
                        _ => {}
                    }
                }
                _ => {}
            }
        }
    }
    // The checks above ran on enough pixels to mean something.
    eprintln!("checked {misses} misses, {shadow_pairs} shadow edges, {mirror_red} red and {mirror_sky} sky mirror pixels");
    assert!(misses > 100, "{misses} misses");
    assert!(shadow_pairs >= 3, "{shadow_pairs} shadow edges");
    assert!(mirror_red >= 5, "{mirror_red} red mirror pixels");
    assert!(mirror_sky >= 10, "{mirror_sky} sky mirror pixels");
}

#[test]
fn the_example_scene_loads_cleanly_and_every_accelerator_agrees() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/example.nff");
    let scene = sahara::scene::load(&path).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let world = World::new(&scene).unwrap();
    assert_eq!(world.smooth_triangle_count(), 2, "the pp panel is smooth");
    let (w, h) = scene.resolution.unwrap();
    let camera = Camera::from_scene(scene.camera.as_ref().unwrap(), w, h).unwrap();
    let mut reference: Option<(Film, sahara::shade::ByKind)> = None;
    for kind in [AccelKind::None, AccelKind::Bsp, AccelKind::Kd] {
        let accel = Accel::build(kind, &world);
        let out = render(
            &world,
            &accel,
            &camera,
            &Settings::default(),
            Control::default(),
        )
        .unwrap();
        match &reference {
            None => {
                // The peer (embree_whitted.c, 320x240, depth 3) casts exactly these rays here.
                let r = out.stats.rays;
                assert_eq!(
                    (r.primary, r.shadow, r.reflection),
                    (76_800, 116_453, 11_397)
                );
                reference = Some((out.film, out.stats.rays));
            }
            Some((film, rays)) => {
                assert!(&out.film == film, "{kind:?} image differs from brute force");
                assert_eq!(&out.stats.rays, rays, "{kind:?}");
            }
        }
    }
}
