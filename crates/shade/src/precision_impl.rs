//! [`crate::Precision`] for this precision's marker ([`crate::F32`] or [`crate::F64`]): each
//! function is the same-named one of this precision's types.

use super::acc::Accel;
use super::geo::{Real, Vec3};
use super::{Camera, World};
use crate::{
    CameraError, Cancelled, Color, Control, Precision, Rendered, Settings, Window, WorldError,
    WorldFigures,
};
use accel::{AccelKind, AccelParams, TreeStats};

impl Precision for super::Marker {
    type Real = Real;
    type Vec3 = Vec3;
    type World = World;
    type Camera = Camera;
    type Accel = Accel;

    fn world(scene: &scene::Scene) -> Result<World, WorldError> {
        World::new(scene)
    }

    fn camera(
        camera: Option<&scene::Camera>,
        world: &World,
        width: u32,
        height: u32,
    ) -> Result<Camera, CameraError> {
        Camera::for_scene(camera, &world.bounding_box(), width, height)
    }

    fn view(
        camera: Option<&scene::Camera>,
        world: &World,
        width: u32,
        height: u32,
    ) -> Result<scene::Camera, CameraError> {
        Camera::view_for_scene(camera, &world.bounding_box(), width, height)
    }

    fn add_light_at_camera(world: &mut World, camera: &Camera) {
        world.add_light(camera.origin(), None);
    }

    fn build_accel(kind: AccelKind, world: &World, params: &AccelParams) -> Accel {
        Accel::build_with(kind, world, params)
    }

    #[inline]
    fn render_window(
        world: &World,
        accel: &Accel,
        camera: &Camera,
        window: &Window,
        settings: &Settings,
        control: Control<'_>,
    ) -> Result<Rendered, Cancelled> {
        super::render_window(world, accel, camera, window, settings, control)
    }

    #[inline]
    fn count_work_window(
        world: &World,
        accel: &Accel,
        camera: &Camera,
        window: &Window,
        settings: &Settings,
        control: Control<'_>,
    ) -> Result<Rendered, Cancelled> {
        super::count_work_window(world, accel, camera, window, settings, control)
    }

    fn render_rows(
        world: &World,
        accel: &Accel,
        camera: &Camera,
        settings: &Settings,
        rows: &[u32],
    ) -> Vec<Color> {
        super::render_rows(world, accel, camera, settings, rows)
    }

    fn camera_size(camera: &Camera) -> (u32, u32) {
        (camera.width(), camera.height())
    }

    fn world_figures(world: &World) -> WorldFigures {
        WorldFigures {
            triangles: world.triangle_count(),
            spheres: world.sphere_count(),
            lights: world.lights().len(),
            primitive_bytes: world.primitive_bytes(),
            shading_bytes: world.shading_bytes(),
        }
    }

    fn bytes_per_primitive(world: &World, accel_bytes: usize) -> f64 {
        world.bytes_per_primitive(accel_bytes)
    }

    fn accel_bytes(accel: &Accel) -> usize {
        accel.memory_bytes()
    }

    fn tree_stats(accel: &Accel) -> Option<TreeStats> {
        accel.tree().map(|t| t.stats())
    }

    fn tree_sah_cost(accel: &Accel, c_t: f64, c_i: f64) -> Option<f64> {
        accel.tree().map(|t| t.sah_cost_at(c_t, c_i))
    }
}
