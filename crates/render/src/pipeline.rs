//! World, camera, accelerator and render of a scene in either precision: one function generic
//! over [`shade::Precision`].

use crate::job::{Outcome, Stages, Stop};
use crate::stats::MemorySection;
use accel::{AccelKind, AccelParams};
use anyhow::anyhow;
use shade::{Control, Precision, Settings};

/// What to render and how.
pub struct Job<'a> {
    pub width: u32,
    pub height: u32,
    pub kind: AccelKind,
    pub params: &'a AccelParams,
    pub settings: &'a Settings,
    /// After the timed render, run the work-counting pass ([`shade::count_work`]) for the
    /// traversal steps and intersection tests (`--stats`); it is timed apart.
    pub count_work: bool,
}

/// Builds the world, camera and accelerator of `scene` in precision `P` and renders it; then,
/// for [`Job::count_work`], runs the counting pass, whose statistics (the render's rays and
/// hits, plus the accelerator's work) replace the render's. The scene is taken by value and
/// dropped once the world holds its primitives: the tree is built without it in memory (peak
/// memory).
pub fn run<P: Precision>(
    scene: scene::Scene,
    job: &Job<'_>,
    stages: &dyn Stages,
    control: Control<'_>,
) -> Result<Outcome, Stop> {
    let mut world = P::world(&scene).map_err(|e| Stop::Setup(anyhow!(e)))?;
    let camera = P::camera(scene.camera.as_ref(), &world, job.width, job.height)
        .map_err(|e| Stop::Setup(anyhow!(e)))?;
    drop(scene);
    let added_headlight = P::world_figures(&world).lights == 0;
    if added_headlight {
        // An unlit scene (OBJ and glTF files bring none) would render black.
        P::add_light_at_camera(&mut world, &camera);
    }

    let kind = job.kind;
    stages.building(kind);
    let t_build = std::time::Instant::now();
    let accel = P::build_accel(kind, &world, job.params);
    let build_seconds = t_build.elapsed().as_secs_f64();

    stages.rendering();
    let t_render = std::time::Instant::now();
    let mut rendered =
        P::render(&world, &accel, &camera, job.settings, control).map_err(Stop::Cancelled)?;
    let render_seconds = t_render.elapsed().as_secs_f64();

    let mut counting_seconds = None;
    if job.count_work {
        stages.counting();
        let t_count = std::time::Instant::now();
        let counted = P::count_work(&world, &accel, &camera, job.settings, control)
            .map_err(Stop::Cancelled)?;
        counting_seconds = Some(t_count.elapsed().as_secs_f64());
        // The same image, rays and hits (shade's tests check it); the work is the new figure.
        debug_assert_eq!(
            (rendered.stats.rays, rendered.stats.hits),
            (counted.stats.rays, counted.stats.hits)
        );
        rendered.stats = counted.stats;
    }

    let figures = P::world_figures(&world);
    let accel_bytes = P::accel_bytes(&accel);
    Ok(Outcome {
        rendered,
        build_seconds,
        render_seconds,
        counting_seconds,
        kind,
        tree: P::tree_stats(&accel),
        memory: MemorySection::new(
            figures.primitive_bytes,
            figures.shading_bytes,
            accel_bytes,
            P::bytes_per_primitive(&world, accel_bytes),
        ),
        triangles: figures.triangles,
        spheres: figures.spheres,
        lights: figures.lights,
        added_headlight,
    })
}
