//! The generators against their formulas and check values: Table 1's counts, sane and
//! deterministic scenes that survive an NFF round trip.

use super::*;
use glam::DVec3;

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

/// Every number finite, radii positive, indices in range, normals unit, camera usable.
fn assert_sane(scene: &Scene) {
    let cam = scene.camera.expect("a camera");
    assert!(cam.from.is_finite() && cam.at.is_finite() && cam.up.is_finite());
    let view = cam.at - cam.from;
    assert!(view.length() > 0.0);
    assert!(view.normalize().cross(cam.up.normalize()).length() > 0.1);
    assert!(cam.fov_y_deg > 0.0 && cam.fov_y_deg < 180.0);
    assert_eq!(scene.resolution, Some((RESOLUTION, RESOLUTION)));
    assert!(scene.background.is_finite());
    for l in &scene.lights {
        assert!(l.position.is_finite());
        assert_eq!(l.color, None);
    }
    for s in &scene.spheres {
        assert!(s.center.is_finite() && s.radius.is_finite() && s.radius > 0.0);
        assert!((s.material as usize) < scene.materials.len());
    }
    for m in &scene.meshes {
        assert!((m.material as usize) < scene.materials.len());
        assert!(m.positions.iter().all(|p| p.is_finite()));
        if let Some(n) = &m.normals {
            assert_eq!(n.len(), m.positions.len());
            assert!(
                n.iter().all(|v| (v.length() - 1.0).abs() < 1e-4),
                "unit normals"
            );
        }
        for t in &m.triangles {
            assert!(t.iter().all(|&i| (i as usize) < m.positions.len()));
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            assert!((b - a).cross(c - a).length() > 0.0, "degenerate triangle");
        }
    }
    for mat in &scene.materials {
        let numbers = [mat.kd, mat.ks, mat.shine, mat.transmittance, mat.ior];
        assert!(mat.color.is_finite() && numbers.iter().all(|x| x.is_finite()));
    }
}

/// What a file round trip keeps: counts, camera, resolution, background, lights, materials.
fn assert_round_trip(scene: &Scene) {
    let text = scene::nff::write(scene);
    let back = scene::nff::parse(&text, "generated.nff".as_ref()).expect("parses");
    assert_eq!(Counts::of(&back), Counts::of(scene));
    assert_eq!(back.camera, scene.camera);
    assert_eq!(back.resolution, scene.resolution);
    assert_eq!(back.background, scene.background);
    assert_eq!(back.lights, scene.lights);
    assert_eq!(back.materials, scene.materials);
    assert_eq!(back.spheres, scene.spheres);
    let smooth = |s: &Scene| -> usize {
        s.meshes
            .iter()
            .filter(|m| m.normals.is_some())
            .map(|m| m.triangles.len())
            .sum()
    };
    assert_eq!(smooth(&back), smooth(scene));
}

#[test]
fn balls_counts_follow_the_formula_and_the_check_values_hold() {
    assert_eq!(balls_sphere_count(0), 1);
    assert_eq!(balls_sphere_count(1), 10);
    assert_eq!(balls_sphere_count(BALLS_SIZE_FACTOR), 597_871);
    for d in 0..=3 {
        let s = balls(d);
        assert_eq!(
            Counts::of(&s),
            Counts {
                triangles: 2,
                spheres: balls_sphere_count(d),
                lights: 3
            }
        );
        assert_sane(&s);
    }
    let s = balls(2);
    // SPD-SCENES.md: written depth first, the root's first child and its first child.
    assert_eq!(s.spheres[0].center, DVec3::ZERO);
    assert_eq!(s.spheres[0].radius, 0.5);
    assert!(close(
        s.spheres[1].center,
        DVec3::new(0.272166, 0.272166, 0.544331),
        1e-6
    ));
    assert!((s.spheres[1].radius - 0.166667).abs() < 1e-6);
    assert!(close(
        s.spheres[2].center,
        DVec3::new(0.420314, 0.420314, 0.618405),
        1e-6
    ));
    assert!((s.spheres[2].radius - 0.0555556).abs() < 1e-7);
    // The root's nine children touch it: depth first, child k starts at 1 + k * |subflake|.
    for k in 0..9 {
        let c = s.spheres[1 + k * balls_sphere_count(1)];
        assert!((c.radius - 0.5 / 3.0).abs() < 1e-7);
        assert!((c.center.length() - (0.5 + 0.5 / 3.0)).abs() < 1e-6);
    }
    // The floor and the view of SPD.
    let cam = s.camera.unwrap();
    assert_eq!(cam.from, DVec3::new(2.1, 1.3, 1.7));
    assert_eq!(cam.hither, 0.01);
    assert_eq!(s.background, glam::Vec3::new(0.078, 0.361, 0.753));
    assert_eq!(s.materials[s.spheres[0].material as usize].ks, 0.5);
    let floor = &s.meshes[0];
    assert!(floor
        .positions
        .iter()
        .all(|p| p.z == -0.5 && p.x.abs() == 12.0));
}

#[test]
fn sphereflake_children_touch_their_parents() {
    // Every sphere of balls(2) but the root touches the sphere of three times its radius it
    // grew from: depth first, the parent is the last earlier sphere of that radius.
    let s = balls(2);
    for (i, c) in s.spheres.iter().enumerate().skip(1) {
        let parent = s.spheres[..i]
            .iter()
            .rev()
            .find(|p| (p.radius - 3.0 * c.radius).abs() < 1e-6)
            .unwrap();
        let d = (c.center - parent.center).length();
        assert!((d - (parent.radius + c.radius)).abs() < 1e-6, "sphere {i}");
    }
}

#[test]
fn tree_counts_follow_the_formula_and_the_check_value_holds() {
    assert_eq!(tree_branch_count(0), 1);
    assert_eq!(tree_branch_count(TREE_SIZE_FACTOR), 4095);
    assert_eq!(TREE_TRIANGLES_PER_BRANCH, 44);
    for d in 0..=4 {
        let s = tree(d);
        assert_eq!(
            Counts::of(&s),
            Counts {
                triangles: 2 + tree_branch_count(d) * 44,
                spheres: 0,
                lights: 7
            }
        );
        assert_sane(&s);
    }
    let b = tree_branches(3);
    assert_eq!(b.len(), 15);
    assert_eq!(b[0].base, DVec3::ZERO);
    assert_eq!(b[0].apex, DVec3::Z);
    assert!((b[0].base_radius - 0.15).abs() < 1e-7);
    // SPD-SCENES.md: the first child of the trunk (to the digits given: 1 + 0.65 cos 40° is
    // 1.4979288).
    assert!(close(b[1].base, DVec3::new(0.0, 0.0, 1.0), 1e-6));
    assert!((b[1].base_radius - 0.1005).abs() < 1e-7);
    assert!(close(b[1].apex, DVec3::new(0.417812, 0.0, 1.49793), 5e-6));
    assert!((b[1].apex.x - 0.417812).abs() < 1e-6);
    assert!((b[1].apex_radius - 0.067335).abs() < 1e-7);
    // Children start where their parent ends.
    assert!(close(b[1].base, b[0].apex, 1e-6));
    assert!(close(b[2].base, b[1].apex, 1e-6));

    // The tessellation of that branch: 24 cone vertices on the two rings, 12 on the joint sphere.
    let s = tree(3);
    let m = &s.meshes[1];
    assert!(m.normals.is_some());
    let first = 36; // vertices of the trunk
    let axis = (b[1].apex - b[1].base).normalize();
    for k in 0..24 {
        let p = m.positions[first + k];
        let (centre, r) = if k % 2 == 0 {
            (b[1].base, b[1].base_radius)
        } else {
            (b[1].apex, b[1].apex_radius)
        };
        assert!(((p - centre).dot(axis)).abs() < 1e-5);
        assert!(((p - centre).length() - r).abs() < 1e-5);
    }
    for k in 24..36 {
        let p = m.positions[first + k];
        assert!(((p - b[1].apex).length() - b[1].apex_radius).abs() < 1e-5);
    }
    let cam = s.camera.unwrap();
    assert_eq!(cam.from, DVec3::new(4.5, 0.4, 2.0));
    assert_eq!(cam.hither, 1.0);
    // Nothing reflects.
    assert!(s.materials.iter().all(|m| m.ks == 0.0));
}

#[test]
fn ships_has_the_papers_counts_and_a_mirror_sea() {
    let s = ships();
    assert_eq!(Counts::of(&s), PAPER_SCENES[0].table1);
    assert_sane(&s);
    let sea = &s.meshes[0];
    assert_eq!(sea.triangles.len(), 2);
    assert!(s.materials[sea.material as usize].ks > 0.0);
    // Everything but the sea floats above it, the hulls reaching a little below.
    let lowest = s
        .meshes
        .iter()
        .skip(1)
        .flat_map(|m| &m.positions)
        .map(|p| p.z)
        .fold(f64::INFINITY, f64::min);
    assert!((-2.0..0.0).contains(&lowest));
    // The camera looks down a little, at the fleet.
    let cam = s.camera.unwrap();
    assert!(cam.from.z > 0.0 && cam.at.z < cam.from.z);
}

#[test]
fn generation_is_deterministic() {
    let pairs = [(ships(), ships()), (tree(4), tree(4)), (balls(3), balls(3))];
    for (a, b) in &pairs {
        assert_eq!(a, b);
        assert_eq!(scene::nff::write(a), scene::nff::write(b));
    }
}

#[test]
fn scenes_survive_an_nff_round_trip() {
    assert_round_trip(&ships());
    assert_round_trip(&tree(3));
    assert_round_trip(&balls(2));
}

#[test]
fn paper_scenes_have_table_1s_counts() {
    // Full size: balls is 600k spheres, tree 180k triangles (a fraction of a second each).
    for p in PAPER_SCENES {
        let start = std::time::Instant::now();
        let s = p.generate();
        let took = start.elapsed();
        assert_eq!(Counts::of(&s), p.table1, "{}", p.name);
        eprintln!("{}: {} in {took:?}", p.name, p.table1);
    }
    assert_eq!(
        PAPER_SCENES.map(|p| p.file_name()),
        ["ships.nff", "tree.nff", "balls.nff"]
    );
}
