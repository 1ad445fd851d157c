//! The `--stats FILE.json` document.
//!
//! Shape: `{"scene": {"triangles", "spheres", "lights"}, "accel": {"kind", "build_seconds", ...},
//! "render": {"seconds", "width", "height", "rays": {"primary", "shadow", "reflection"},
//! "hits": {...}, "traversal_steps", "intersection_tests"}}`. The accel section takes any
//! further keys (tree structure figures) through [`AccelSection::extra`].

use serde::Serialize;
use serde_json::{Map, Value};
use shade::{ByKind, RenderStats};

#[derive(Debug, Serialize)]
pub struct StatsFile {
    pub scene: SceneSection,
    pub accel: AccelSection,
    pub render: RenderSection,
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
    pub seconds: f64,
    pub width: u32,
    pub height: u32,
    pub rays: Kinds,
    pub hits: Kinds,
    pub traversal_steps: u64,
    pub intersection_tests: u64,
}

#[derive(Debug, Serialize)]
pub struct Kinds {
    pub primary: u64,
    pub shadow: u64,
    pub reflection: u64,
}

impl From<ByKind> for Kinds {
    fn from(k: ByKind) -> Kinds {
        Kinds {
            primary: k.primary,
            shadow: k.shadow,
            reflection: k.reflection,
        }
    }
}

impl RenderSection {
    pub fn new(seconds: f64, width: u32, height: u32, s: &RenderStats) -> RenderSection {
        RenderSection {
            seconds,
            width,
            height,
            rays: s.rays.into(),
            hits: s.hits.into(),
            traversal_steps: s.work.traversal_steps,
            intersection_tests: s.work.intersection_tests,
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
            render: RenderSection::new(1.5, 4, 2, &RenderStats::default()),
        };
        let v = serde_json::to_value(&f).unwrap();
        assert_eq!(v["scene"]["spheres"], 3);
        assert_eq!(v["accel"]["kind"], "none");
        assert_eq!(v["accel"]["nodes"], 7);
        assert_eq!(v["render"]["width"], 4);
        assert_eq!(v["render"]["rays"]["reflection"], 0);
        assert_eq!(v["render"]["intersection_tests"], 0);
        assert_eq!(v.as_object().unwrap().len(), 3);
        assert_eq!(v["render"].as_object().unwrap().len(), 7);
    }
}
