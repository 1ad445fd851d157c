//! Numerics at the extremes, each a small scene generated here (`sahara::fixtures::extreme`) whose
//! every pixel's expected content is known by construction in f64: shadow acne under grazing
//! light on large planes and spheres, grazing and axis-parallel rays, rays exactly in kd split
//! planes, a flat scene seen obliquely, scenes of one primitive, coincident primitives, a closed
//! mesh from inside and outside. Every image is rendered with none, bsp and kd, which must agree
//! pixel for pixel, and no pixel may be NaN or Inf.
//!
//! Self-shadowed ("acne") pixel, precisely: the pixel's ray meets, by construction, a surface
//! that faces the light (cosine above the case's margin) with nothing between that point and the
//! light, yet the pixel gets no direct light. With one light, `ks` 0 and no ambient term such a
//! pixel is exactly black, and a lit one positive.

use sahara::accel::{Accel, AccelKind, Query};
use sahara::fixtures::extreme::{self, Case, Check, Expect};
use sahara::geometry::{Ray, Vec3};
use sahara::shade::{render, Control, Settings, World};

const KINDS: [AccelKind; 3] = [AccelKind::None, AccelKind::Bsp, AccelKind::Kd];
/// Image edge of the rendered cases.
const SIZE: u32 = 65;

/// Renders `case` with none, bsp and kd; asserts every image is finite and the three agree
/// bit for bit; returns the image and its check.
fn render_all(case: &Case) -> (Vec<Vec3>, Check) {
    let world = World::new(&case.scene).unwrap();
    let mut first: Option<Vec<Vec3>> = None;
    for kind in KINDS {
        let accel = Accel::build(kind, &world);
        let out = render(
            &world,
            &accel,
            &case.camera,
            &Settings::default(),
            Control::default(),
        )
        .unwrap();
        let px = out.film.pixels().to_vec();
        let bad = px.iter().filter(|p| !p.is_finite()).count();
        assert_eq!(bad, 0, "{}, {kind}: {bad} NaN or Inf pixels", case.name);
        match &first {
            None => first = Some(px),
            Some(f) => {
                let diff = f.iter().zip(&px).position(|(a, b)| a != b);
                assert_eq!(diff, None, "{}: {kind} differs from none", case.name);
            }
        }
    }
    let px = first.unwrap();
    let check = case.check(&px);
    (px, check)
}

/// The expectations hold exactly: no acne, leak, spill or non-finite pixel, and enough pixels
/// were checked for that to mean something.
fn assert_clean(case: &Case, check: &Check, min_lit: usize, min_background: usize) {
    assert_eq!(
        (check.acne, check.leaks, check.spills, check.non_finite),
        (0, 0, 0, 0),
        "{}: {check:?}",
        case.name
    );
    assert!(
        check.lit >= min_lit && check.background >= min_background,
        "{}: too few pixels checked: {check:?}",
        case.name
    );
}

/// Shadow rays as a careless tracer casts them: from `ray.at(t)` with no origin offset.
/// Returns the number of Lit pixels this variant leaves in shadow.
fn naive_shadow_acne(case: &Case) -> usize {
    let world = World::new(&case.scene).unwrap();
    let accel = Accel::build(AccelKind::Kd, &world);
    let light = world.lights()[0].position;
    let (w, h) = (case.camera.width(), case.camera.height());
    let mut lit = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let ray = case.camera.ray(x, y);
            let unlit = match accel.nearest(&world, &ray, f32::INFINITY) {
                None => true,
                Some(hit) => {
                    let p = ray.at(hit.t);
                    let to = light - p;
                    let dist = to.length();
                    accel.occluded(&world, &Ray::new(p, to / dist), dist * (1.0 - 1e-5))
                }
            };
            // Encoded as the renderer's pixels would be: black when shadowed.
            lit.push(if unlit { Vec3::ZERO } else { Vec3::ONE });
        }
    }
    case.check(&lit).acne
}

#[test]
fn grazing_light_on_a_large_plane_casts_no_acne() {
    // Two triangles 2000 units on a side, 3000 units from the origin, lit 0.1 units above the
    // plane from up to 2500 units away.
    let case = extreme::grazing_plane(SIZE);
    let (_, check) = render_all(&case);
    assert_clean(&case, &check, 1500, 100);
    // The assertion catches acne: without the origin offset the same scene self-shadows.
    let naive = naive_shadow_acne(&case);
    assert!(
        naive > check.lit / 10,
        "the naive variant should show acne: {naive}"
    );
}

#[test]
fn grazing_light_on_large_spheres_casts_no_acne() {
    // Radius 1e3 and 1e5, the lit cap far from the coordinate planes (near y = 3 r).
    for radius in [1e3, 1e5] {
        let case = extreme::grazing_sphere_far(radius, SIZE);
        let (_, check) = render_all(&case);
        assert_clean(&case, &check, 600, 1000);
        // The assertion catches acne: without the origin offset the same scene self-shadows.
        let naive = naive_shadow_acne(&case);
        assert!(
            naive > check.lit / 10,
            "r = {radius}: the naive variant should show acne: {naive} of {}",
            check.lit
        );
    }
}

/// A large sphere whose lit cap lies near the plane y = 0. The hit point reprojected onto the
/// sphere (`centre + n r`) carries an error of the order of ulp(r) in y; an offset of 256 ulps
/// of y itself (Ray Tracing Gems ch. 6 alone) is far less near 0, and the shadow ray started
/// inside the sphere: 6 acne pixels of 723 lit at r = 1e3, 12 at r = 1e5 (65x65). The offset
/// now first clears the point's error box, sized from the sphere (`HIT_POINT_REL_ERROR`).
#[test]
fn grazing_light_on_a_large_sphere_at_a_coordinate_plane_casts_no_acne() {
    for radius in [1e3, 1e5] {
        let case = extreme::grazing_sphere_at_plane(radius, SIZE);
        let (_, check) = render_all(&case);
        assert_clean(&case, &check, 600, 1000);
    }
}

#[test]
fn a_flat_scene_seen_at_a_grazing_angle() {
    // 800 squares (1600 triangles) in the plane y = 0, seen from 3 degrees above it: every
    // cell of the kd-tree is flat along y. Present squares are lit, gaps show the background.
    let case = extreme::flat_checker(40, SIZE);
    let (_, check) = render_all(&case);
    assert_clean(&case, &check, 300, 300);
}

#[test]
fn rays_in_kd_split_planes() {
    let case = extreme::split_planes_box(8, SIZE);
    // The premise: the kd-tree splits at the face planes x = 1 or y = 1 that the middle
    // column's and row's rays lie in.
    let world = World::new(&case.scene).unwrap();
    let kd = Accel::build(AccelKind::Kd, &world);
    let planes: Vec<(usize, f32)> = kd
        .tree()
        .unwrap()
        .nodes()
        .iter()
        .filter(|n| !n.is_leaf())
        .map(|n| (n.axis(), n.split()))
        .collect();
    assert!(
        planes.contains(&(0, 1.0)) || planes.contains(&(1, 1.0)),
        "no split at x = 1 or y = 1: {planes:?}"
    );
    let r = case.camera.ray(SIZE / 2, SIZE / 2);
    assert_eq!(
        (r.origin.y, r.dir.y, r.origin.x, r.dir.x),
        (1.0, 0.0, 1.0, 0.0)
    );
    // The image agrees across accelerators (in render_all), the front face is lit and the
    // rays that miss show the background, the in-plane rays included (the middle row and
    // column outside the box).
    let (_, check) = render_all(&case);
    assert_clean(&case, &check, 700, 3000);
    let row = SIZE / 2;
    let in_plane_misses = (0..SIZE)
        .filter(|&x| case.expect[(row * SIZE + x) as usize] == Expect::Background)
        .count();
    assert!(in_plane_misses > 10, "{in_plane_misses}");
}

#[test]
fn axis_parallel_rays_agree_across_accelerators_and_hit_at_the_exact_distance() {
    // Rays along +-x, +-y and +-z, from a grid of origins that includes the face planes of the
    // box (split candidates), through `[-1, 1]^3` of 6 * 8^2 triangles: every accelerator finds
    // the same hit, and rays through the box's interior hit at exactly 4 - 1 = 3 (origin 4 away
    // from the centre).
    let case = extreme::split_planes_box(8, 3);
    let world = World::new(&case.scene).unwrap();
    let accels: Vec<Accel> = KINDS.iter().map(|&k| Accel::build(k, &world)).collect();
    let mut interior = 0;
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut dir = Vec3::ZERO;
            dir[axis] = sign;
            for i in 0..=24 {
                for j in 0..=24 {
                    let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
                    let mut o = Vec3::ZERO;
                    o[axis] = -4.0 * sign;
                    // Steps of 1/8 from -1.5 to 1.5: the grid's vertices, edges and the faces.
                    o[a] = -1.5 + i as f32 / 8.0;
                    o[b] = -1.5 + j as f32 / 8.0;
                    let ray = Ray::new(o, dir);
                    let hits: Vec<_> = accels
                        .iter()
                        .map(|acc| acc.nearest(&world, &ray, f32::INFINITY))
                        .collect();
                    assert!(
                        hits.iter().all(|h| *h == hits[0]),
                        "ray {o} {dir}: {hits:?}"
                    );
                    if o[a].abs() < 1.0 && o[b].abs() < 1.0 {
                        interior += 1;
                        let hit = hits[0].expect("a ray through the box's interior must hit");
                        assert_eq!(hit.t, 3.0, "ray {o} {dir}");
                    } else if o[a].abs() > 1.0 || o[b].abs() > 1.0 {
                        assert_eq!(hits[0], None, "ray {o} {dir} outside the box hit");
                    }
                }
            }
        }
    }
    assert_eq!(interior, 6 * 15 * 15);
}

#[test]
fn scenes_of_one_primitive() {
    for case in [extreme::one_triangle(1, SIZE), extreme::one_sphere(SIZE)] {
        let (_, check) = render_all(&case);
        assert_clean(&case, &check, 300, 300);
        // One primitive: each tree is a single leaf holding it (no split can beat that).
        let world = World::new(&case.scene).unwrap();
        for kind in [AccelKind::Bsp, AccelKind::Kd] {
            let st = Accel::build(kind, &world).stats();
            assert_eq!((st.leaves, st.references), (1, 1), "{}: {st:?}", case.name);
        }
    }
}

#[test]
fn coincident_triangles_do_not_shadow_each_other() {
    // 2000 copies of one triangle: a shadow ray from any of them must not be stopped by
    // the others, which lie in the same plane.
    let case = extreme::one_triangle(2000, SIZE);
    let (_, check) = render_all(&case);
    assert_clean(&case, &check, 300, 300);
}

#[test]
fn a_closed_mesh_lets_no_ray_through_and_is_lit_inside() {
    // 2 * 100 * 98 = 19 600 triangles (the 100k-triangle case is in tests/extremes.rs).
    for case in [
        extreme::closed_mesh_inside(100, SIZE),
        extreme::closed_mesh_outside(100, SIZE),
    ] {
        let (_, check) = render_all(&case);
        assert_clean(&case, &check, 1000, 0);
        assert!(check.hit >= 1300, "{}: {check:?}", case.name);
    }
}
