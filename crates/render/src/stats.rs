//! The `--stats FILE.json` document.
//!
//! Shape: `{"scene": {"triangles", "spheres", "lights"}, "accel": {"kind", "build_seconds", ...},
//! "precision": "f32" | "f64",
//! "render": {"seconds", "counting_seconds", "width", "height", "spp", "rays": {"primary",
//! "shadow", "reflection", "refraction"}, "hits": {...}, "traversal_steps", "intersection_tests",
//! and for a window of the image "window": {"x0", "x1", "y0", "y1"}, for a frame of a sequence
//! "frame", with `--aov` counts "pixel_counts": {"source", "traversal_steps",
//! "intersection_tests", "rays"}, the render path's totals the per-pixel channels sum to},
//! "memory": {"primitive_bytes", "shading_bytes", "accel_bytes", "bytes_per_primitive"}}`. The accel section takes any
//! further keys (tree structure figures) through [`AccelSection::extra`].

use serde::Serialize;
use serde_json::{Map, Value};
use shade::{ByKind, RenderStats};

#[derive(Debug, Serialize)]
pub struct StatsFile {
    pub scene: SceneSection,
    pub accel: AccelSection,
    /// `f32` or `f64` (`--precision`).
    pub precision: String,
    pub render: RenderSection,
    pub memory: MemorySection,
}

/// What the scene costs in memory, per part and per primitive (image and stacks excluded).
#[derive(Clone, Debug, Serialize)]
pub struct MemorySection {
    /// Triangles (36 bytes) and spheres (16 bytes).
    pub primitive_bytes: u64,
    /// Material ids and smooth-triangle normals.
    pub shading_bytes: u64,
    /// Tree nodes (8 bytes) and leaf references (4 bytes).
    pub accel_bytes: u64,
    /// All three over the number of primitives.
    pub bytes_per_primitive: f64,
}

impl MemorySection {
    /// The parts, and `bytes_per_primitive` from `World::bytes_per_primitive`.
    pub fn new(
        primitive_bytes: usize,
        shading_bytes: usize,
        accel_bytes: usize,
        bytes_per_primitive: f64,
    ) -> Self {
        MemorySection {
            primitive_bytes: primitive_bytes as u64,
            shading_bytes: shading_bytes as u64,
            accel_bytes: accel_bytes as u64,
            bytes_per_primitive,
        }
    }
}

#[derive(Debug, Serialize)]
pub struct SceneSection {
    pub triangles: u64,
    pub spheres: u64,
    pub lights: u64,
}

#[derive(Debug, Serialize)]
pub struct AccelSection {
    pub kind: String,
    pub build_seconds: f64,
    /// Further figures of the accelerator (nodes, leaves, depth, ...), flattened into this
    /// section.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

#[derive(Debug, Serialize)]
pub struct RenderSection {
    /// The time of the render users run (`shade::render`), the counting pass excluded.
    pub seconds: f64,
    /// The time of the separate work-counting pass (`shade::count_work`) that gave `rays`,
    /// `hits`, `traversal_steps` and `intersection_tests`.
    pub counting_seconds: f64,
    pub width: u32,
    pub height: u32,
    /// Primary rays per pixel (`--spp`).
    pub spp: u32,
    pub rays: Kinds,
    pub hits: Kinds,
    pub traversal_steps: u64,
    pub intersection_tests: u64,
    /// The pixels rendered, when not the whole `width x height` image (the counts are theirs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<WindowSection>,
    /// The frame's number in a `--frames` sequence.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<u32>,
    /// With `--aov` counts: the totals of the per-pixel channels, from the render itself.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pixel_counts: Option<PixelCounts>,
}

/// The render path's own work (`render.pixel_counts`): what the `steps`, `tests` and `rays`
/// AOV channels sum to over the pixels rendered. `traversal_steps` and `intersection_tests`
/// beside it in `render` are the paper's N_TS and N_IT, from the separate scalar counting pass.
#[derive(Debug, Serialize)]
pub struct PixelCounts {
    /// Says where the counts come from.
    pub source: &'static str,
    pub traversal_steps: u64,
    pub intersection_tests: u64,
    pub rays: u64,
}

impl PixelCounts {
    pub fn new((work, rays): (accel::RayCounts, u64)) -> PixelCounts {
        PixelCounts {
            source: "the render: 2x2 packets counted per lane, other rays one by one (docs/aov.md)",
            traversal_steps: work.traversal_steps,
            intersection_tests: work.intersection_tests,
            rays,
        }
    }
}

/// A window of the image: columns `x0..x1`, rows `y0..y1` (half-open).
#[derive(Debug, Serialize)]
pub struct WindowSection {
    pub x0: u32,
    pub x1: u32,
    pub y0: u32,
    pub y1: u32,
}

#[derive(Debug, Serialize)]
pub struct Kinds {
    pub primary: u64,
    pub shadow: u64,
    /// Mirror rays, total internal reflections included.
    pub reflection: u64,
    /// Rays transmitted through transmitters (0 in scenes without).
    pub refraction: u64,
}

impl From<ByKind> for Kinds {
    fn from(k: ByKind) -> Kinds {
        Kinds {
            primary: k.primary,
            shadow: k.shadow,
            reflection: k.reflection,
            refraction: k.refraction,
        }
    }
}

impl RenderSection {
    /// The section of a render of `seconds` counted in a pass of `counting_seconds`.
    pub fn new(
        (seconds, counting_seconds): (f64, f64),
        (width, height): (u32, u32),
        spp: u32,
        s: &RenderStats,
    ) -> RenderSection {
        RenderSection {
            seconds,
            counting_seconds,
            width,
            height,
            spp,
            rays: s.rays.into(),
            hits: s.hits.into(),
            traversal_steps: s.work.traversal_steps,
            intersection_tests: s.work.intersection_tests,
            window: None,
            frame: None,
            pixel_counts: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_and_flattened_accel_extras() {
        let mut extra = Map::new();
        extra.insert("nodes".into(), Value::from(7));
        let f = StatsFile {
            scene: SceneSection {
                triangles: 2,
                spheres: 3,
                lights: 1,
            },
            accel: AccelSection {
                kind: "none".into(),
                build_seconds: 0.5,
                extra,
            },
            precision: "f64".into(),
            render: RenderSection::new((1.5, 2.5), (4, 2), 9, &RenderStats::default()),
            memory: MemorySection::new(2 * 36 + 3 * 16, 10, 30, 32.0),
        };
        let v = serde_json::to_value(&f).unwrap();
        assert_eq!(v["memory"]["primitive_bytes"], 120);
        assert_eq!(v["precision"], "f64");
        assert_eq!(v["memory"]["bytes_per_primitive"], 32.0);
        assert_eq!(v["scene"]["spheres"], 3);
        assert_eq!(v["accel"]["kind"], "none");
        assert_eq!(v["accel"]["nodes"], 7);
        assert_eq!(v["render"]["width"], 4);
        assert_eq!(v["render"]["rays"]["reflection"], 0);
        assert_eq!(v["render"]["hits"]["refraction"], 0);
        assert_eq!(v["render"]["rays"].as_object().unwrap().len(), 4);
        assert_eq!(v["render"]["intersection_tests"], 0);
        assert_eq!(v.as_object().unwrap().len(), 5);
        assert_eq!(v["render"]["spp"], 9);
        assert_eq!(v["render"]["counting_seconds"], 2.5);
        assert_eq!(v["render"].as_object().unwrap().len(), 9);
    }
}
