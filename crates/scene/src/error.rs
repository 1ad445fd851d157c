use std::path::PathBuf;

/// Why a scene could not be loaded. Every variant names the file; parse errors name the line.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: unknown scene format (expected .nff)")]
    UnknownFormat { path: PathBuf },
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{path}: the scene has no primitives")]
    Empty { path: PathBuf },
}
