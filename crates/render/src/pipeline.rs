//! World, camera, accelerator and render in one precision: compiled once per precision (see
//! `single.rs` and `double.rs`), over `shade::$p` and `accel::$p`.

use super::{acc, sh};
use crate::job::{Outcome, Stages, Stop};
use crate::stats::MemorySection;
use accel::{AccelKind, AccelParams};
use anyhow::anyhow;
use shade::{Control, Settings};

/// Builds the world, camera and accelerator of `scene` and renders it. The scene is taken by
/// value and dropped once the world holds its primitives: the tree is built without it in
/// memory (peak memory).
#[allow(clippy::too_many_arguments)]
pub fn run(
    scene: scene::Scene,
    width: u32,
    height: u32,
    kind: AccelKind,
    params: &AccelParams,
    settings: &Settings,
    stages: &dyn Stages,
    control: Control<'_>,
) -> Result<Outcome, Stop> {
    let mut world = sh::World::new(&scene).map_err(|e| Stop::Setup(anyhow!(e)))?;
    let camera = sh::Camera::for_scene(scene.camera.as_ref(), &world.bounding_box(), width, height)
        .map_err(|e| Stop::Setup(anyhow!(e)))?;
    drop(scene);
    let added_headlight = world.lights().is_empty();
    if added_headlight {
        // An unlit scene (OBJ and glTF files bring none) would render black.
        world.add_light(camera.origin(), None);
    }

    stages.building(kind);
    let t_build = std::time::Instant::now();
    let accel = acc::Accel::build_with(kind, &world, params);
    let build_seconds = t_build.elapsed().as_secs_f64();

    stages.rendering();
    let t_render = std::time::Instant::now();
    let rendered =
        sh::render(&world, &accel, &camera, settings, control).map_err(Stop::Cancelled)?;
    let render_seconds = t_render.elapsed().as_secs_f64();

    Ok(Outcome {
        rendered,
        build_seconds,
        render_seconds,
        kind,
        tree: accel.tree().map(|t| t.stats()),
        memory: MemorySection::new(
            world.primitive_bytes(),
            world.shading_bytes(),
            accel.memory_bytes(),
            world.bytes_per_primitive(accel.memory_bytes()),
        ),
        triangles: world.triangle_count(),
        spheres: world.sphere_count(),
        lights: world.lights().len(),
        added_headlight,
    })
}
