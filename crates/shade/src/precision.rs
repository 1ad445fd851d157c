//! [`Precision`]: the world, camera, accelerator and renderer of one precision behind one type
//! parameter, so that the layers above shade (the render command, the cross-crate tests, the
//! xtask sweeps) write one generic function where they would otherwise copy it per precision.
//!
//! [`F32`] is [`crate::single`] over `accel::single`, [`F64`] is [`crate::double`] over
//! `accel::double`; both implementations are one source (`precision_impl.rs`, compiled in
//! each). The trait offers what those layers call, nothing more: geometry stays behind the
//! associated types, and the results (films, statistics, figures) are the same types in both.

use crate::{CameraError, Cancelled, Color, Control, Rendered, Settings, Window, WorldError};
use accel::{AccelKind, AccelParams, TreeStats};

/// Single precision: [`crate::single`] and `accel::single` (8-byte tree nodes; the default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct F32;

/// Double precision: [`crate::double`] and `accel::double` (for scenes far from the origin or
/// at extreme scales).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct F64;

/// A world's size figures, the same in both precisions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WorldFigures {
    pub triangles: usize,
    pub spheres: usize,
    pub lights: usize,
    /// [`crate::World::primitive_bytes`]: the primitives themselves.
    pub primitive_bytes: usize,
    /// [`crate::World::shading_bytes`]: material ids and smooth-triangle normals.
    pub shading_bytes: usize,
}

/// One precision of shade and accel: [`F32`] or [`F64`].
///
/// Every function is the same-named one of that precision's types (`World::new`,
/// `Camera::for_scene`, `Accel::build_with`, [`crate::render`], [`crate::count_work`], ...),
/// so a generic caller builds, renders and measures exactly what a caller of the concrete
/// types does, bit for bit.
pub trait Precision: Copy + Default + Send + Sync + std::fmt::Debug + 'static {
    /// The scalar of geometry and trees: `f32` or `f64`.
    type Real: Copy + Send + Sync + std::fmt::Debug + PartialOrd + Into<f64> + 'static;
    /// The 3-vector of geometry: `glam::Vec3` or `glam::DVec3`.
    type Vec3: Copy + Send + Sync + std::fmt::Debug + PartialEq + 'static;
    /// `shade::single::World` or `shade::double::World`.
    type World: Clone + Send + Sync + std::fmt::Debug;
    /// `shade::single::Camera` or `shade::double::Camera`.
    type Camera: Clone + Send + Sync + std::fmt::Debug;
    /// `accel::single::Accel` or `accel::double::Accel`.
    type Accel: Send + Sync + std::fmt::Debug;

    /// `World::new`: `scene` flattened for tracing in this precision.
    fn world(scene: &scene::Scene) -> Result<Self::World, WorldError>;

    /// `Camera::for_scene`: the scene's camera (`scene.camera`), or the framing of `world`'s
    /// bounds when it has none, at `width x height`.
    fn camera(
        camera: Option<&scene::Camera>,
        world: &Self::World,
        width: u32,
        height: u32,
    ) -> Result<Self::Camera, CameraError>;

    /// `Camera::view_for_scene`: the look-at view [`Precision::camera`] builds its camera from
    /// (the scene's camera, or the framing of `world`'s bounds), to be turned by
    /// [`crate::orbit`] and given back to [`Precision::camera`].
    fn view(
        camera: Option<&scene::Camera>,
        world: &Self::World,
        width: u32,
        height: u32,
    ) -> Result<scene::Camera, CameraError>;

    /// Adds a white point light at `camera`'s origin to `world` (`World::add_light`), which
    /// rescales every light's intensity for the new count.
    fn add_light_at_camera(world: &mut Self::World, camera: &Self::Camera);

    /// `Accel::build_with`: the accelerator of `kind` over `world`.
    fn build_accel(kind: AccelKind, world: &Self::World, params: &AccelParams) -> Self::Accel;

    /// [`crate::render`]: the render users run (and time).
    fn render(
        world: &Self::World,
        accel: &Self::Accel,
        camera: &Self::Camera,
        settings: &Settings,
        control: Control<'_>,
    ) -> Result<Rendered, Cancelled> {
        let (width, height) = Self::camera_size(camera);
        let full = Window::full(width, height);
        Self::render_window(world, accel, camera, &full, settings, control)
    }

    /// [`crate::render_window`]: [`Precision::render`]'s pixels of `window` alone, bit for bit.
    fn render_window(
        world: &Self::World,
        accel: &Self::Accel,
        camera: &Self::Camera,
        window: &Window,
        settings: &Settings,
        control: Control<'_>,
    ) -> Result<Rendered, Cancelled>;

    /// [`crate::count_work_window`]: [`Precision::count_work`] of `window` alone.
    fn count_work_window(
        world: &Self::World,
        accel: &Self::Accel,
        camera: &Self::Camera,
        window: &Window,
        settings: &Settings,
        control: Control<'_>,
    ) -> Result<Rendered, Cancelled>;

    /// [`crate::count_work`]: the separate, slower pass that also counts the accelerator's
    /// traversal steps and intersection tests; the same image, rays and hits as
    /// [`Precision::render`].
    fn count_work(
        world: &Self::World,
        accel: &Self::Accel,
        camera: &Self::Camera,
        settings: &Settings,
        control: Control<'_>,
    ) -> Result<Rendered, Cancelled> {
        let (width, height) = Self::camera_size(camera);
        let full = Window::full(width, height);
        Self::count_work_window(world, accel, camera, &full, settings, control)
    }

    /// [`crate::render_rows`]: [`Precision::render`]'s pixels of the image rows `rows` only,
    /// for timing and checking a sample of rows where a full render takes too long.
    fn render_rows(
        world: &Self::World,
        accel: &Self::Accel,
        camera: &Self::Camera,
        settings: &Settings,
        rows: &[u32],
    ) -> Vec<Color>;

    /// `Camera::width` and `Camera::height`: the image size of `camera`.
    fn camera_size(camera: &Self::Camera) -> (u32, u32);

    /// The counts and memory figures of `world`.
    fn world_figures(world: &Self::World) -> WorldFigures;

    /// `World::bytes_per_primitive`: primitives, shading data and `accel_bytes` over the number
    /// of primitives.
    fn bytes_per_primitive(world: &Self::World, accel_bytes: usize) -> f64;

    /// `Accel::memory_bytes`: what the accelerator keeps beyond the primitives.
    fn accel_bytes(accel: &Self::Accel) -> usize;

    /// The structure figures of the accelerator's tree (`Tree::stats`); `None` for brute force.
    fn tree_stats(accel: &Self::Accel) -> Option<TreeStats>;

    /// `Tree::sah_cost_at`: the SAH cost of the accelerator's tree weighed with `c_t` and
    /// `c_i` instead of its build's constants, to compare trees built with different ones on
    /// one scale; `None` for brute force.
    fn tree_sah_cost(accel: &Self::Accel, c_t: f64, c_i: f64) -> Option<f64>;
}
