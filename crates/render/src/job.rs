//! What a render job reports, the same in both precisions.

use crate::frames::Frame;
use crate::stats::MemorySection;
use accel::{AccelKind, TreeStats};
use shade::{Cancelled, Rendered};

/// What a render job produced for one frame, in terms that do not depend on the precision.
pub struct Outcome {
    /// The pixels of the job's window.
    pub rendered: Rendered,
    pub frame: Frame,
    pub build_seconds: f64,
    /// The time of [`shade::render`] alone (never of the counting pass).
    pub render_seconds: f64,
    /// The time of the work-counting pass, when it ran ([`crate::pipeline::Job::count_work`]).
    pub counting_seconds: Option<f64>,
    pub kind: AccelKind,
    /// `None` for brute force.
    pub tree: Option<TreeStats>,
    pub memory: MemorySection,
    pub triangles: usize,
    pub spheres: usize,
    pub lights: usize,
    /// The scene had no light: a white headlight was put at the camera.
    pub added_headlight: bool,
    /// With per-pixel counts (`--aov steps`, `tests` or `rays`): the render's own traversal
    /// steps and intersection tests (its packets, counted lane by lane) and its rays, which
    /// the per-pixel counts sum to; not the counting pass's.
    pub pixel_work: Option<(accel::RayCounts, u64)>,
}

/// Why a job stopped.
pub enum Stop {
    /// The scene does not fit the world or camera (bad input: exit status 2).
    Setup(anyhow::Error),
    Cancelled(Cancelled),
    /// A frame's outputs could not be written (exit status 1).
    Write(anyhow::Error),
}

/// The stages a job reports before it renders, for the progress display.
pub trait Stages {
    /// The accelerator build begins.
    fn building(&self, kind: AccelKind);
    /// The build (or the previous frame) is done; a frame's render begins.
    fn rendering(&self);
    /// The render is done; the work-counting pass (as many tiles again) begins.
    fn counting(&self);
}
