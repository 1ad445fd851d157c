//! The NFF loader (work in progress).
use crate::{LoadError, Scene};
use std::path::Path;

/// Loads an NFF file.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    Err(LoadError::Empty {
        path: path.to_path_buf(),
    })
}
