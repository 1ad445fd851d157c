//! The loaders' one error type, [`LoadError`]: what went wrong, in which file, and where in it
//! (the line of a parse error, the element of a bad OBJ vertex or face or glTF node, mesh,
//! primitive, accessor or buffer), so that the CLI can report it as it is.

use std::path::PathBuf;

/// Why a scene could not be loaded. Every variant names the file; parse errors name the line,
/// element errors the element of the file (an OBJ vertex or face, a glTF node, mesh, primitive,
/// accessor or buffer) and what was wrong with it.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: unknown scene format (expected .nff, .obj, .gltf, .glb or .ply)")]
    UnknownFormat { path: PathBuf },
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{path}: the scene has no primitives")]
    Empty { path: PathBuf },
    /// A problem with one element of a file that has no useful line numbers (binary files,
    /// glTF JSON after parsing, OBJ data as the OBJ reader returns it). `element` names it, e.g.
    /// `mesh 0 primitive 1 (accessor 3)`, `node 7`, `buffer 0`, `GLB header`.
    #[error("{path}: {element}: {message}")]
    Element {
        path: PathBuf,
        element: String,
        message: String,
    },
    /// A file the model references (a glTF buffer URI, an OBJ `mtllib`) resolves outside the
    /// model's folder: refused unless [`crate::LoadOptions::allow_outside_uris`] is set.
    #[error(
        "{path}: {element}: the URI {uri:?} points outside the model's folder and was not read \
         (allow URIs outside the model's folder to read it)"
    )]
    OutsideUri {
        path: PathBuf,
        element: String,
        uri: String,
    },
}

impl LoadError {
    pub(crate) fn element(
        path: &std::path::Path,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> LoadError {
        LoadError::Element {
            path: path.to_path_buf(),
            element: element.into(),
            message: message.into(),
        }
    }
}
