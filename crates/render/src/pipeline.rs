//! World, camera, accelerator and render of a scene in either precision: one function generic
//! over [`shade::Precision`].

use crate::frames::Frame;
use crate::job::{Outcome, Stages, Stop};
use crate::stats::MemorySection;
use accel::{AccelKind, AccelParams};
use anyhow::anyhow;
use shade::{Control, Precision, Settings, Window};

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
    /// The pixels to render: the whole image, a crop or a tile (checked to fit the image).
    pub window: Window,
    /// The frames to render, in order (one, of angle 0, outside a sequence).
    pub frames: &'a [Frame],
}

/// Builds the world and accelerator of `scene` in precision `P` once, then renders each of
/// the job's frames (the scene's view turned by the frame's angle, [`shade::orbit`]) and
/// hands it to `each` (which writes it) before the next; for [`Job::count_work`], runs the
/// counting pass after each render, whose statistics (the render's rays and hits, plus the
/// accelerator's work) replace the render's. The scene is taken by value and dropped once the
/// world holds its primitives: the tree is built without it in memory (peak memory).
///
/// A scene without lights gets a white headlight at each frame's camera: added to the world
/// itself when there is one frame, to a copy of it per frame otherwise (the tree does not
/// depend on the lights), so a frame is the same rendered alone or in its sequence.
pub fn run<P: Precision>(
    scene: scene::Scene,
    job: &Job<'_>,
    stages: &dyn Stages,
    control: Control<'_>,
    each: &mut dyn FnMut(Outcome) -> anyhow::Result<()>,
) -> Result<(), Stop> {
    let setup = |e: shade::CameraError| Stop::Setup(anyhow!(e));
    let mut world = P::world(&scene).map_err(|e| Stop::Setup(anyhow!(e)))?;
    let view = P::view(scene.camera.as_ref(), &world, job.width, job.height).map_err(setup)?;
    drop(scene);
    let cameras = job
        .frames
        .iter()
        .map(|f| {
            let turned = shade::orbit(&view, f.degrees);
            P::camera(Some(&turned), &world, job.width, job.height).map_err(setup)
        })
        .collect::<Result<Vec<_>, _>>()?;
    // An unlit scene (OBJ and glTF files bring none) would render black.
    let added_headlight = P::world_figures(&world).lights == 0;
    let per_frame_light = added_headlight && cameras.len() > 1;
    if added_headlight && !per_frame_light {
        P::add_light_at_camera(&mut world, &cameras[0]);
    }

    let kind = job.kind;
    stages.building(kind);
    let t_build = std::time::Instant::now();
    let accel = P::build_accel(kind, &world, job.params);
    let build_seconds = t_build.elapsed().as_secs_f64();

    let figures = P::world_figures(&world);
    let accel_bytes = P::accel_bytes(&accel);
    let tree = P::tree_stats(&accel);
    let memory = MemorySection::new(
        figures.primitive_bytes,
        figures.shading_bytes,
        accel_bytes,
        P::bytes_per_primitive(&world, accel_bytes),
    );
    let lights = figures.lights + usize::from(per_frame_light);

    for (frame, camera) in job.frames.iter().zip(&cameras) {
        let lit;
        let world = if per_frame_light {
            let mut w = world.clone();
            P::add_light_at_camera(&mut w, camera);
            lit = w;
            &lit
        } else {
            &world
        };
        stages.rendering();
        let t_render = std::time::Instant::now();
        let mut rendered =
            P::render_window(world, &accel, camera, &job.window, job.settings, control)
                .map_err(Stop::Cancelled)?;
        let render_seconds = t_render.elapsed().as_secs_f64();
        let pixel_work = job
            .settings
            .aovs
            .has_counts()
            .then(|| (rendered.stats.work, rendered.stats.rays.total()));

        let mut counting_seconds = None;
        if job.count_work {
            stages.counting();
            let t_count = std::time::Instant::now();
            // The paper's counted scalar pass: the image again, no AOVs.
            let plain = Settings {
                aovs: shade::AovSet::EMPTY,
                ..*job.settings
            };
            let counted = P::count_work_window(world, &accel, camera, &job.window, &plain, control)
                .map_err(Stop::Cancelled)?;
            counting_seconds = Some(t_count.elapsed().as_secs_f64());
            // The same image, rays and hits (shade's tests check it); the work is the new
            // figure.
            debug_assert_eq!(
                (rendered.stats.rays, rendered.stats.hits),
                (counted.stats.rays, counted.stats.hits)
            );
            rendered.stats = counted.stats;
        }

        each(Outcome {
            rendered,
            frame: *frame,
            build_seconds,
            render_seconds,
            counting_seconds,
            kind,
            tree,
            memory: memory.clone(),
            triangles: figures.triangles,
            spheres: figures.spheres,
            lights,
            added_headlight,
            pixel_work,
        })
        .map_err(Stop::Write)?;
    }
    Ok(())
}
