//! Eric Haines' Neutral File Format (NFF), the format the Standard Procedural Databases (SPD)
//! write: reader ([`parse`], [`load`]) and writer ([`write`], [`write_to`]).
//!
//! # Statements
//!
//! | statement | meaning |
//! |---|---|
//! | `v` | viewpoint block, followed by `from x y z`, `at x y z`, `up x y z`, `angle deg`, `hither d`, `resolution w h` |
//! | `b r g b` | background colour |
//! | `l x y z [r g b]` | point light, colour optional ([`Light::color`] is `None` without it) |
//! | `f r g b Kd Ks shine T ior` | material; every `f` adds one, and the primitives after it use it |
//! | `s x y z r` | sphere |
//! | `p n` + n × `x y z` | polygon, fan-triangulated |
//! | `pp n` + n × `x y z nx ny nz` | polygon with vertex normals, fan-triangulated |
//! | `c` + `bx by bz br` + `ax ay az ar` | open cone or cylinder, tessellated ([`CONE_SEGMENTS`]) |
//! | `# ...` | comment to the end of the line (also in the middle of a line) |
//!
//! The file is read as a stream of whitespace-separated tokens, so line breaks may fall anywhere:
//! a cone may be written on one line (as SPD 3.x does) or on three (as the format description and
//! older SPD versions do), a viewpoint block on one line or six. Line numbers are kept for errors.
//!
//! # What is accepted beyond the format description
//! - The viewpoint keywords may come in any order; `from`, `at`, `up` and `angle` are required,
//!   `hither` (default 0) and `resolution` (default: none) are optional. They are only valid
//!   directly after `v`. A second `v` block replaces the first, with a warning.
//! - `f` with six numbers (no `T` and `ior`) means `T = 0`, `ior = 1`, as older files have it.
//!   A material with `T > 0` (a transmitter) needs a finite positive index of refraction; with
//!   `T <= 0` (opaque) the index is kept as written and never used (SPD writes `0 0` or `0 1`).
//! - Negative cone radii (the format's "inside-out" cones) are read as their absolute value; one of
//!   the two radii may be 0 (a pointed cone).
//! - Primitives before any `f` use [`Material::default`], added to the materials when first needed.
//!
//! # Errors
//! Every error names the file and the 1-based line, and says what was expected and what was found,
//! e.g. `scene.nff:12: expected a number for the sphere radius, found "abc"`. A statement cut off
//! by the end of the file is reported at the line of its keyword. NaN and infinite numbers, polygons
//! of fewer than 3 or more than [`MAX_POLYGON_VERTICES`] vertices, non-positive sphere radii, transmitters
//! without a positive index of refraction and resolutions that are not whole numbers in `1..=`[`MAX_RESOLUTION`] are errors; a scene without
//! any primitive is [`LoadError::Empty`].
//!
//! # Memory and speed
//! One pass over the text; tokens are slices of it (no allocation per token, no regex). Polygons
//! are appended to one open mesh per material and kind (with or without normals), so a file of a
//! million `p 3` triangles gives one mesh, not a million. No allocation is sized from a count in
//! the file beyond what the rest of the file could hold.

use crate::{LoadError, Scene};
use std::path::Path;

use lexer::{looks_numeric, show, Lexer};
use reader::{Reader, Stmt};

/// Number of segments around the axis of a tessellated cone (`c`). A cone with two non-zero radii
/// becomes `2 * CONE_SEGMENTS` triangles (a strip of quads), a pointed cone `CONE_SEGMENTS`
/// triangles. 32 keeps silhouettes smooth at 1024² for SPD's `tree` (4095 cones: 262 080 triangles).
pub const CONE_SEGMENTS: u32 = 32;

/// Largest vertex count of one `p`/`pp` polygon. Real polygons have a handful of vertices; the
/// limit turns a corrupt count (say 10¹²) into an error before anything is allocated.
pub const MAX_POLYGON_VERTICES: u32 = 1 << 20;

/// Largest image width or height accepted in `resolution`, so that `width * height` pixels stay
/// allocatable (65 536² is 4 Gi pixels; anything beyond is a corrupt file).
pub const MAX_RESOLUTION: u32 = 1 << 16;

/// The number of vertices one mesh may hold (indices are `u32`).
const MESH_VERTEX_LIMIT: u64 = 1 << 32;

const WARN_SEVERAL_VIEWS: &str = "several viewpoint blocks: the last one is used";
const WARN_ZERO_NORMALS: &str = "some `pp` vertex normals have zero length";
const WARN_NOT_UTF8: &str = "bytes that are not UTF-8 were found in comments and ignored";

/// Loads an NFF file.
///
/// The file is read as bytes; bytes that are not UTF-8 are tolerated inside comments (with a
/// warning in [`Scene::warnings`]) and are a parse error anywhere else.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    match std::str::from_utf8(&bytes) {
        Ok(text) => parse(text, path),
        Err(_) => {
            // Invalid bytes become U+FFFD, which cannot form a keyword or a number: outside a
            // comment they make a parse error naming their line, inside one they are harmless.
            let text = String::from_utf8_lossy(&bytes);
            let mut scene = parse(&text, path)?;
            scene.warnings.push(WARN_NOT_UTF8.to_owned());
            Ok(scene)
        }
    }
}

/// Parses NFF text. `path` only names the file in errors.
///
/// ```
/// let scene = scene::nff::parse("f 1 0 0 1 0 0 0 1\ns 0 0 0 2\n", "x.nff".as_ref()).unwrap();
/// assert_eq!(scene.spheres[0].radius, 2.0);
/// assert_eq!(scene.materials[0].color, glam::Vec3::X);
/// ```
pub fn parse(text: &str, path: &Path) -> Result<Scene, LoadError> {
    let mut parser = Parser {
        r: Reader {
            lex: Lexer {
                text,
                pos: 0,
                line: 1,
            },
            path,
        },
        scene: Scene::default(),
        material: None,
        flat_mesh: None,
        smooth_mesh: None,
    };
    parser.statements()?;
    parser.finish()
}

struct Parser<'a> {
    r: Reader<'a>,
    scene: Scene,
    /// Material of the primitives that follow; `None` before the first `f` (and before the
    /// default material was needed).
    material: Option<u32>,
    /// The mesh (index into `scene.meshes`) that polygons without normals of the current material
    /// are appended to.
    flat_mesh: Option<usize>,
    /// Same for polygons with normals and cones.
    smooth_mesh: Option<usize>,
}

impl Parser<'_> {
    fn statements(&mut self) -> Result<(), LoadError> {
        while let Some(tok) = self.r.lex.next_token() {
            let line = tok.line;
            match tok.text {
                "v" => self.view(line)?,
                "b" => {
                    let stmt = Stmt { keyword: "b", line };
                    self.scene.background = self.r.colour(stmt, "the background colour")?;
                }
                "l" => self.light(line)?,
                "f" => self.material(line)?,
                "s" => self.sphere(line)?,
                "p" => self.polygon(line, false)?,
                "pp" => self.polygon(line, true)?,
                "c" => self.cone(line)?,
                "from" | "at" | "up" | "angle" | "hither" | "resolution" => {
                    return Err(self.r.error(
                        line,
                        format!(
                            "`{}` belongs to a viewpoint block: expected `v` before it",
                            tok.text
                        ),
                    ))
                }
                other if looks_numeric(other) => {
                    return Err(self.r.error(
                        line,
                        format!(
                            "expected a statement (v, b, l, f, s, p, pp, c), found {}: \
                             too many numbers in the statement before?",
                            show(other)
                        ),
                    ))
                }
                other => {
                    return Err(self.r.error(
                        line,
                        format!(
                            "unknown statement {}: expected one of v, b, l, f, s, p, pp, c \
                             (or a # comment)",
                            show(other)
                        ),
                    ))
                }
            }
        }
        Ok(())
    }

    fn finish(self) -> Result<Scene, LoadError> {
        if self.scene.is_empty() {
            return Err(LoadError::Empty {
                path: self.r.path.to_path_buf(),
            });
        }
        Ok(self.scene)
    }

    fn warn(&mut self, message: &str) {
        if !self.scene.warnings.iter().any(|w| w == message) {
            self.scene.warnings.push(message.to_owned());
        }
    }
}

mod entities;
mod lexer;
mod polygons;
mod reader;
mod writer;

pub use writer::{write, write_to};

#[cfg(test)]
mod tests;
