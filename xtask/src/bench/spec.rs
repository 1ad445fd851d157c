//! The scenes a bench run measures: which of the paper's scenes, at what size factor, and how
//! each is generated in memory. A leaf of the bench.

use sahara::scene::Scene;
use sahara::spd;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SceneName {
    Ships,
    Tree,
    Balls,
}

impl std::fmt::Display for SceneName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl SceneName {
    pub fn name(self) -> &'static str {
        match self {
            SceneName::Ships => "ships",
            SceneName::Tree => "tree",
            SceneName::Balls => "balls",
        }
    }
}

/// A scene to benchmark: which, at what size factor (ignored for ships).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneSpec {
    pub name: SceneName,
    pub size_factor: u32,
}

impl SceneSpec {
    /// The scene of Table 1.
    pub fn paper(name: SceneName) -> SceneSpec {
        let size_factor = match name {
            SceneName::Ships => 0,
            SceneName::Tree => spd::TREE_SIZE_FACTOR,
            SceneName::Balls => spd::BALLS_SIZE_FACTOR,
        };
        SceneSpec { name, size_factor }
    }

    pub fn generate(&self) -> Scene {
        match self.name {
            SceneName::Ships => spd::ships(),
            SceneName::Tree => spd::tree(self.size_factor),
            SceneName::Balls => spd::balls(self.size_factor),
        }
    }

    pub(crate) fn generator(&self) -> String {
        match self.name {
            SceneName::Ships => "ships()".to_string(),
            n => format!("{}({})", n.name(), self.size_factor),
        }
    }

    pub(crate) fn is_paper_size(&self) -> bool {
        *self == SceneSpec::paper(self.name)
    }
}
