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
//! - Negative cone radii (the format's "inside-out" cones) are read as their absolute value; one of
//!   the two radii may be 0 (a pointed cone).
//! - Primitives before any `f` use [`Material::default`], added to the materials when first needed.
//!
//! # Errors
//! Every error names the file and the 1-based line, and says what was expected and what was found,
//! e.g. `scene.nff:12: expected a number for the sphere radius, found "abc"`. A statement cut off
//! by the end of the file is reported at the line of its keyword. NaN and infinite numbers, polygons
//! of fewer than 3 or more than [`MAX_POLYGON_VERTICES`] vertices, non-positive sphere radii and
//! resolutions that are not whole numbers in `1..=`[`MAX_RESOLUTION`] are errors; a scene without
//! any primitive is [`LoadError::Empty`].
//!
//! # Memory and speed
//! One pass over the text; tokens are slices of it (no allocation per token, no regex). Polygons
//! are appended to one open mesh per material and kind (with or without normals), so a file of a
//! million `p 3` triangles gives one mesh, not a million. No allocation is sized from a count in
//! the file beyond what the rest of the file could hold.

use crate::{Camera, Light, LoadError, Material, Mesh, Scene, SphereDesc};
use glam::{DVec3, Vec3};
use std::fmt;
use std::io;
use std::path::Path;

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

const WARN_TRANSMITTANCE: &str =
    "refraction ignored: some materials have T > 0, and the tracer reflects only";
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

// ---------------------------------------------------------------------------------------------
// Tokens

/// A whitespace-separated word of the file, with its 1-based line.
#[derive(Clone, Copy, Debug)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

/// Splits the text into tokens, skipping whitespace and `#` comments.
#[derive(Clone, Debug)]
struct Lexer<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

impl<'a> Lexer<'a> {
    fn next_token(&mut self) -> Option<Token<'a>> {
        let bytes = self.text.as_bytes();
        loop {
            let &b = bytes.get(self.pos)?;
            match b {
                b'\n' => {
                    self.line += 1;
                    self.pos += 1;
                }
                b'#' => {
                    self.pos += bytes[self.pos..]
                        .iter()
                        .position(|&c| c == b'\n')
                        .unwrap_or(bytes.len() - self.pos);
                }
                _ if is_space(b) => self.pos += 1,
                _ => break,
            }
        }
        let start = self.pos;
        self.pos += bytes[start..]
            .iter()
            .position(|&c| is_space(c) || c == b'#')
            .unwrap_or(bytes.len() - start);
        // Token boundaries are ASCII bytes or the end, hence char boundaries.
        Some(Token {
            text: &self.text[start..self.pos],
            line: self.line,
        })
    }

    fn peek(&self) -> Option<Token<'a>> {
        self.clone().next_token()
    }

    /// Bytes not yet read: an upper bound for anything the rest of the file can hold.
    fn remaining(&self) -> usize {
        self.text.len() - self.pos
    }
}

/// Could this token be meant as a number? (Keywords start with a letter; `nan` and `inf` are
/// numbers here, so that they are reported as such.)
fn looks_numeric(t: &str) -> bool {
    matches!(t.as_bytes().first(), Some(b'0'..=b'9' | b'+' | b'-' | b'.'))
        || t.parse::<f32>().is_ok()
}

/// A token quoted for a message, cut short if long.
fn show(t: &str) -> String {
    const MAX_CHARS: usize = 40;
    match t.char_indices().nth(MAX_CHARS) {
        Some((cut, _)) => format!("{:?}...", &t[..cut]),
        None => format!("{t:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Reading numbers with messages that say what was expected

/// The statement being read: its keyword and the line of the keyword.
#[derive(Clone, Copy, Debug)]
struct Stmt {
    keyword: &'static str,
    line: usize,
}

/// What a number is for, formatted only when an error needs it.
#[derive(Clone, Copy, Debug)]
struct What {
    name: &'static str,
    component: Option<&'static str>,
    vertex: Option<(usize, usize)>,
}

impl What {
    const fn new(name: &'static str) -> Self {
        What {
            name,
            component: None,
            vertex: None,
        }
    }
    fn component(self, c: &'static str) -> Self {
        What {
            component: Some(c),
            ..self
        }
    }
    fn vertex(self, i: usize, n: usize) -> Self {
        What {
            vertex: Some((i, n)),
            ..self
        }
    }
}

impl fmt::Display for What {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(c) = self.component {
            write!(f, "{c} of ")?;
        }
        f.write_str(self.name)?;
        if let Some((i, n)) = self.vertex {
            write!(f, " (vertex {i} of {n})")?;
        }
        Ok(())
    }
}

struct Reader<'a> {
    lex: Lexer<'a>,
    path: &'a Path,
}

impl Reader<'_> {
    fn error(&self, line: usize, message: String) -> LoadError {
        LoadError::Parse {
            path: self.path.to_path_buf(),
            line,
            message,
        }
    }

    /// Says which statement a token belongs to when it sits on a later line than the keyword.
    fn context(stmt: Stmt, line: usize) -> String {
        if line == stmt.line {
            String::new()
        } else {
            format!(
                " (in the `{}` statement of line {})",
                stmt.keyword, stmt.line
            )
        }
    }

    fn end_of_file(&self, stmt: Stmt, expected: fmt::Arguments<'_>) -> LoadError {
        self.error(
            stmt.line,
            format!(
                "expected {expected}, found the end of the file (the `{}` statement is incomplete)",
                stmt.keyword
            ),
        )
    }

    /// A finite number in f64 (positions and sizes keep the file's precision).
    fn number(&mut self, stmt: Stmt, what: What) -> Result<f64, LoadError> {
        self.number_in::<f64>(stmt, what)
    }

    /// A number finite in f32 (colours and material weights).
    fn number_f32(&mut self, stmt: Stmt, what: What) -> Result<f32, LoadError> {
        self.number_in::<f32>(stmt, what)
    }

    fn number_in<F: std::str::FromStr + Finite>(
        &mut self,
        stmt: Stmt,
        what: What,
    ) -> Result<F, LoadError> {
        let Some(tok) = self.lex.next_token() else {
            return Err(self.end_of_file(stmt, format_args!("a number for {what}")));
        };
        match tok.text.parse::<F>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(self.error(
                tok.line,
                format!(
                    "expected a finite number for {what}, found {}{}",
                    show(tok.text),
                    Self::context(stmt, tok.line)
                ),
            )),
            Err(_) => Err(self.error(
                tok.line,
                format!(
                    "expected a number for {what}, found {}{}",
                    show(tok.text),
                    Self::context(stmt, tok.line)
                ),
            )),
        }
    }

    fn vec3(&mut self, stmt: Stmt, what: What) -> Result<DVec3, LoadError> {
        Ok(DVec3::new(
            self.number(stmt, what.component("x"))?,
            self.number(stmt, what.component("y"))?,
            self.number(stmt, what.component("z"))?,
        ))
    }

    fn colour(&mut self, stmt: Stmt, what: &'static str) -> Result<Vec3, LoadError> {
        let what = What::new(what);
        Ok(Vec3::new(
            self.number_f32(stmt, what.component("red"))?,
            self.number_f32(stmt, what.component("green"))?,
            self.number_f32(stmt, what.component("blue"))?,
        ))
    }

    /// A whole number in `1..=max`, for image sizes.
    fn dimension(&mut self, stmt: Stmt, what: &'static str, max: u32) -> Result<u32, LoadError> {
        let Some(tok) = self.lex.next_token() else {
            return Err(self.end_of_file(stmt, format_args!("a whole number for {what}")));
        };
        let digits = tok.text.bytes().all(|b| b.is_ascii_digit());
        match tok.text.parse::<u64>() {
            Ok(n) if digits && (1..=u64::from(max)).contains(&n) => Ok(n as u32),
            _ => Err(self.error(
                tok.line,
                format!(
                    "expected a whole number from 1 to {max} for {what}, found {}{}",
                    show(tok.text),
                    Self::context(stmt, tok.line)
                ),
            )),
        }
    }

    /// The vertex count of `p`/`pp`: a whole number in `3..=MAX_POLYGON_VERTICES`.
    fn vertex_count(&mut self, stmt: Stmt) -> Result<usize, LoadError> {
        let Some(tok) = self.lex.next_token() else {
            return Err(self.end_of_file(stmt, format_args!("the polygon's vertex count")));
        };
        let ctx = Self::context(stmt, tok.line);
        if !tok.text.bytes().all(|b| b.is_ascii_digit()) {
            return Err(self.error(
                tok.line,
                format!(
                    "expected a whole number of vertices after `{}`, found {}{ctx}",
                    stmt.keyword,
                    show(tok.text)
                ),
            ));
        }
        match tok.text.parse::<u64>() {
            Ok(n) if n < 3 => Err(self.error(
                tok.line,
                format!("expected a polygon of at least 3 vertices, found a vertex count of {n}{ctx}"),
            )),
            Ok(n) if n <= u64::from(MAX_POLYGON_VERTICES) => Ok(n as usize),
            _ => Err(self.error(
                tok.line,
                format!(
                    "expected at most {MAX_POLYGON_VERTICES} vertices in a polygon, found a vertex count of {}{ctx}",
                    show(tok.text)
                ),
            )),
        }
    }

    fn next_is_number(&self) -> bool {
        self.lex.peek().is_some_and(|t| looks_numeric(t.text))
    }
}

// ---------------------------------------------------------------------------------------------
// Statements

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

    fn finish(mut self) -> Result<Scene, LoadError> {
        if self.scene.materials.iter().any(|m| m.transmittance > 0.0) {
            self.warn(WARN_TRANSMITTANCE);
        }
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

    /// `v` and the viewpoint keywords after it.
    fn view(&mut self, line: usize) -> Result<(), LoadError> {
        let (mut from, mut at, mut up, mut angle, mut hither, mut resolution) =
            (None, None, None, None, None, None);
        while let Some(tok) = self.r.lex.peek() {
            let keyword: &'static str = match tok.text {
                "from" => "from",
                "at" => "at",
                "up" => "up",
                "angle" => "angle",
                "hither" => "hither",
                "resolution" => "resolution",
                _ => break,
            };
            self.r.lex.next_token();
            let stmt = Stmt {
                keyword,
                line: tok.line,
            };
            let seen = match keyword {
                "from" => from.is_some(),
                "at" => at.is_some(),
                "up" => up.is_some(),
                "angle" => angle.is_some(),
                "hither" => hither.is_some(),
                _ => resolution.is_some(),
            };
            if seen {
                return Err(self.r.error(
                    tok.line,
                    format!("`{keyword}` appears twice in the viewpoint block of line {line}"),
                ));
            }
            match keyword {
                "from" => from = Some(self.r.vec3(stmt, What::new("the `from` point"))?),
                "at" => at = Some(self.r.vec3(stmt, What::new("the `at` point"))?),
                "up" => up = Some(self.r.vec3(stmt, What::new("the `up` vector"))?),
                "angle" => {
                    let a = self.r.number(stmt, What::new("the field-of-view angle"))?;
                    if !(a > 0.0 && a < 180.0) {
                        return Err(self.r.error(
                            tok.line,
                            format!("expected a field-of-view angle between 0 and 180 degrees (exclusive), found {a}"),
                        ));
                    }
                    angle = Some(a);
                }
                "hither" => {
                    let h = self.r.number(stmt, What::new("the hither distance"))?;
                    if h < 0.0 {
                        return Err(self.r.error(
                            tok.line,
                            format!("expected a non-negative hither distance, found {h}"),
                        ));
                    }
                    hither = Some(h);
                }
                _ => {
                    let w = self.r.dimension(stmt, "the image width", MAX_RESOLUTION)?;
                    let h = self.r.dimension(stmt, "the image height", MAX_RESOLUTION)?;
                    resolution = Some((w, h));
                }
            }
        }
        let missing = [
            ("from", from.is_none()),
            ("at", at.is_none()),
            ("up", up.is_none()),
            ("angle", angle.is_none()),
        ]
        .into_iter()
        .find(|&(_, missing)| missing);
        let (Some(from), Some(at), Some(up), Some(angle)) = (from, at, up, angle) else {
            let key = missing.map_or("from", |(k, _)| k);
            return Err(self.r.error(
                line,
                format!(
                    "the viewpoint block lacks `{key}` (expected from, at, up and angle; \
                     hither and resolution are optional)"
                ),
            ));
        };
        let dir = at - from;
        if dir == DVec3::ZERO {
            return Err(self.r.error(
                line,
                "expected distinct `from` and `at` points in the viewpoint block".to_owned(),
            ));
        }
        if up.normalize_or_zero().cross(dir.normalize()).length() < 1e-6 {
            return Err(self.r.error(
                line,
                "expected an `up` vector that is not zero and not parallel to the viewing direction"
                    .to_owned(),
            ));
        }
        if self.scene.camera.is_some() {
            self.warn(WARN_SEVERAL_VIEWS);
        }
        self.scene.camera = Some(Camera {
            from,
            at,
            up,
            fov_y_deg: angle,
            hither: hither.unwrap_or(0.0),
        });
        self.scene.resolution = resolution;
        Ok(())
    }

    fn light(&mut self, line: usize) -> Result<(), LoadError> {
        let stmt = Stmt { keyword: "l", line };
        let position = self.r.vec3(stmt, What::new("the light position"))?;
        let color = if self.r.next_is_number() {
            Some(self.r.colour(stmt, "the light colour")?)
        } else {
            None
        };
        self.scene.lights.push(Light { position, color });
        Ok(())
    }

    fn material(&mut self, line: usize) -> Result<(), LoadError> {
        let stmt = Stmt { keyword: "f", line };
        let color = self.r.colour(stmt, "the material colour")?;
        let kd = self
            .r
            .number_f32(stmt, What::new("the diffuse weight Kd"))?;
        let ks = self
            .r
            .number_f32(stmt, What::new("the specular weight Ks"))?;
        let shine = self.r.number_f32(stmt, What::new("the Phong exponent"))?;
        let (transmittance, ior) = if self.r.next_is_number() {
            (
                self.r.number_f32(stmt, What::new("the transmittance T"))?,
                self.r
                    .number_f32(stmt, What::new("the index of refraction"))?,
            )
        } else {
            (0.0, 1.0)
        };
        let index = u32::try_from(self.scene.materials.len())
            .map_err(|_| self.r.error(line, "too many materials".to_owned()))?;
        self.scene.materials.push(Material {
            color,
            kd,
            ks,
            shine,
            transmittance,
            ior,
        });
        self.material = Some(index);
        self.flat_mesh = None;
        self.smooth_mesh = None;
        Ok(())
    }

    /// The current material, adding the default one when no `f` came yet.
    fn material_index(&mut self) -> u32 {
        match self.material {
            Some(m) => m,
            None => {
                let m = self.scene.materials.len() as u32; // 0: nothing added before the first `f`
                self.scene.materials.push(Material::default());
                self.material = Some(m);
                m
            }
        }
    }

    /// The open mesh of the current material (with or without normals) that can take `vertices`
    /// more vertices, created when needed.
    fn mesh_for(&mut self, smooth: bool, vertices: usize) -> usize {
        let material = self.material_index();
        let slot = if smooth {
            self.smooth_mesh
        } else {
            self.flat_mesh
        };
        if let Some(i) = slot {
            if (self.scene.meshes[i].positions.len() + vertices) as u64 <= MESH_VERTEX_LIMIT {
                return i;
            }
        }
        self.scene.meshes.push(Mesh {
            positions: Vec::new(),
            normals: smooth.then(Vec::new),
            triangles: Vec::new(),
            material,
        });
        let i = self.scene.meshes.len() - 1;
        if smooth {
            self.smooth_mesh = Some(i);
        } else {
            self.flat_mesh = Some(i);
        }
        i
    }

    fn sphere(&mut self, line: usize) -> Result<(), LoadError> {
        let stmt = Stmt { keyword: "s", line };
        let center = self.r.vec3(stmt, What::new("the sphere centre"))?;
        let radius_line = self.r.lex.peek().map_or(line, |t| t.line);
        let radius = self.r.number(stmt, What::new("the sphere radius"))?;
        if radius <= 0.0 {
            return Err(self.r.error(
                radius_line,
                format!(
                    "expected a positive sphere radius, found {radius}{}",
                    Reader::context(stmt, radius_line)
                ),
            ));
        }
        let material = self.material_index();
        self.scene.spheres.push(SphereDesc {
            center,
            radius,
            material,
        });
        Ok(())
    }

    /// `p n` or `pp n` and its vertices, appended to the open mesh as a triangle fan.
    fn polygon(&mut self, line: usize, smooth: bool) -> Result<(), LoadError> {
        let stmt = Stmt {
            keyword: if smooth { "pp" } else { "p" },
            line,
        };
        let n = self.r.vertex_count(stmt)?;
        // Each vertex takes at least 3 (or 6) one-character numbers and their separators.
        let fits = self.r.lex.remaining() / if smooth { 12 } else { 6 };
        let reserve = n.min(fits);
        let mi = self.mesh_for(smooth, n);
        let mesh = &mut self.scene.meshes[mi];
        let base = mesh.positions.len() as u32; // mesh_for keeps every index below 2^32
        mesh.positions.reserve(reserve);
        mesh.triangles.reserve(reserve.saturating_sub(2));
        let what_p = What::new("the polygon vertex");
        let what_n = What::new("the polygon vertex normal");
        let mut zero_normal = false;
        match &mut mesh.normals {
            Some(normals) => {
                normals.reserve(reserve);
                for i in 1..=n {
                    mesh.positions.push(self.r.vec3(stmt, what_p.vertex(i, n))?);
                    let nrm = self.r.vec3(stmt, what_n.vertex(i, n))?.as_vec3();
                    zero_normal |= nrm == Vec3::ZERO;
                    normals.push(nrm);
                }
            }
            None => {
                for i in 1..=n {
                    mesh.positions.push(self.r.vec3(stmt, what_p.vertex(i, n))?);
                }
            }
        }
        mesh.triangles
            .extend((1..n as u32 - 1).map(|k| [base, base + k, base + k + 1]));
        if zero_normal {
            self.warn(WARN_ZERO_NORMALS);
        }
        Ok(())
    }

    /// `c`: an open cone (or cylinder) from a base circle to an apex circle, tessellated into
    /// [`CONE_SEGMENTS`] segments with smooth normals.
    ///
    /// The surface point at angle θ and height t is `B + t (A - B) + r(t) e(θ)`, with `e(θ)` the
    /// unit radial direction and `r` linear from `rb` to `ra`; its normal is
    /// `h e(θ) + (rb - ra) d` (normalised), `h` the axis length and `d` the axis direction.
    /// At a pointed end (radius 0) each segment gets its own tip vertex whose normal is that of
    /// the segment's middle, so the tip shades smoothly. Positions in f64, normals stored in f32.
    fn cone(&mut self, line: usize) -> Result<(), LoadError> {
        const S: usize = CONE_SEGMENTS as usize;
        let stmt = Stmt { keyword: "c", line };
        let base = self.r.vec3(stmt, What::new("the cone base centre"))?;
        let rb = self
            .r
            .number(stmt, What::new("the cone base radius"))?
            .abs();
        let apex = self.r.vec3(stmt, What::new("the cone apex centre"))?;
        let ra = self
            .r
            .number(stmt, What::new("the cone apex radius"))?
            .abs();
        if rb == 0.0 && ra == 0.0 {
            return Err(self.r.error(
                line,
                "expected a non-zero radius at the cone base or apex, found 0 at both".to_owned(),
            ));
        }
        let (b, a) = (base, apex);
        let axis = a - b;
        let h = axis.length();
        if h == 0.0 {
            return Err(self.r.error(
                line,
                "expected distinct cone base and apex centres, found the same point".to_owned(),
            ));
        }
        let d = axis / h;
        let u = d.any_orthonormal_vector();
        let v = d.cross(u); // (u, v, d) is right-handed: the ring runs counter-clockwise about d
        let slant = h.hypot(rb - ra);
        let (cos_a, sin_a) = (h / slant, (rb - ra) / slant);
        let radial = |k: f64| {
            let t = std::f64::consts::TAU * k / S as f64;
            u * t.cos() + v * t.sin()
        };
        // Vertices 0..S: the base ring (or tips); S..2S: the apex ring (or tips).
        let mut pos = [DVec3::ZERO; 2 * S];
        let mut nrm = [Vec3::ZERO; 2 * S];
        for (end, (centre, r)) in [(b, rb), (a, ra)].into_iter().enumerate() {
            for j in 0..S {
                let e = radial(j as f64 + if r == 0.0 { 0.5 } else { 0.0 });
                pos[end * S + j] = centre + e * r;
                nrm[end * S + j] = (e * cos_a + d * sin_a).as_vec3();
            }
        }
        if !pos.iter().all(|p| p.is_finite()) {
            return Err(self.r.error(
                line,
                "expected a cone with finite coordinates, found coordinates that overflow"
                    .to_owned(),
            ));
        }
        let mi = self.mesh_for(true, 2 * S);
        let mesh = &mut self.scene.meshes[mi];
        let first = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&pos);
        if let Some(normals) = &mut mesh.normals {
            normals.extend_from_slice(&nrm);
        }
        let s = S as u32;
        for j in 0..s {
            let j1 = (j + 1) % s;
            let (b0, b1, t0, t1) = (first + j, first + j1, first + s + j, first + s + j1);
            if rb > 0.0 && ra > 0.0 {
                mesh.triangles.push([b0, b1, t1]);
                mesh.triangles.push([b0, t1, t0]);
            } else if ra == 0.0 {
                mesh.triangles.push([b0, b1, t0]); // t0: the tip over the segment j..j+1
            } else {
                mesh.triangles.push([b0, t1, t0]); // b0: the tip under the segment j..j+1
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Writer

/// A number written so that it reads back to the same value, short for common magnitudes
/// (an `f32` is written as the shortest text that reads back to it as f32).
struct Num(f64);

impl From<f32> for Num {
    fn from(x: f32) -> Num {
        // Through its shortest decimal text: 0.1f32 is written "0.1", not 0.10000000149...
        Num(x.to_string().parse().unwrap_or(f64::from(x)))
    }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

struct V3(DVec3);

impl From<Vec3> for V3 {
    fn from(v: Vec3) -> V3 {
        V3(DVec3::new(
            Num::from(v.x).0,
            Num::from(v.y).0,
            Num::from(v.z).0,
        ))
    }
}

impl fmt::Display for V3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {} {}", Num(self.0.x), Num(self.0.y), Num(self.0.z))
    }
}

/// Writes a scene as NFF text (see [`write_to`]).
pub fn write(scene: &Scene) -> String {
    let mut out = Vec::new();
    write_to(scene, &mut out).expect("writing to a Vec<u8> cannot fail");
    String::from_utf8(out).expect("the NFF writer emits ASCII only")
}

/// Writes a scene as NFF to `w` (wrap files in a `BufWriter`).
///
/// Spheres are written as `s`, mesh triangles as `pp 3` (meshes with normals) or `p 3` (without),
/// every material as `f` followed by the primitives that use it; numbers are written exactly, so
/// [`parse`] reads back the same values. Meshes come back with one vertex triple per triangle
/// (shared vertices are not kept). Not written: `resolution` without a camera, warnings,
/// triangles with an out-of-range vertex index (a comment says so). Primitives whose material
/// index has no material are written last, and read back with the last material (or the default
/// one when there is none).
pub fn write_to<W: io::Write>(scene: &Scene, w: &mut W) -> io::Result<()> {
    writeln!(
        w,
        "# NFF written by sahara-scene: {} spheres, {} triangles, {} lights, {} materials",
        scene.spheres.len(),
        scene.triangle_count(),
        scene.lights.len(),
        scene.materials.len()
    )?;
    if let Some(c) = &scene.camera {
        writeln!(w, "v")?;
        writeln!(w, "from {}", V3(c.from))?;
        writeln!(w, "at {}", V3(c.at))?;
        writeln!(w, "up {}", V3(c.up))?;
        writeln!(w, "angle {}", Num(c.fov_y_deg))?;
        writeln!(w, "hither {}", Num(c.hither))?;
        if let Some((width, height)) = scene.resolution {
            writeln!(w, "resolution {width} {height}")?;
        }
    }
    writeln!(w, "b {}", V3::from(scene.background))?;
    for l in &scene.lights {
        match l.color {
            Some(c) => writeln!(w, "l {} {}", V3(l.position), V3::from(c))?,
            None => writeln!(w, "l {}", V3(l.position))?,
        }
    }
    let n_mat = scene.materials.len();
    let key = |m: u32| (m as usize).min(n_mat);
    let mut spheres: Vec<&SphereDesc> = scene.spheres.iter().collect();
    spheres.sort_by_key(|s| key(s.material)); // stable: file order within a material
    let mut meshes: Vec<(usize, &Mesh)> = scene.meshes.iter().enumerate().collect();
    meshes.sort_by_key(|(_, m)| key(m.material));
    let (mut si, mut mi) = (0, 0);
    for m in 0..=n_mat {
        if let Some(mat) = scene.materials.get(m) {
            writeln!(
                w,
                "f {} {} {} {} {} {}",
                V3::from(mat.color),
                Num::from(mat.kd),
                Num::from(mat.ks),
                Num::from(mat.shine),
                Num::from(mat.transmittance),
                Num::from(mat.ior)
            )?;
        } else if si < spheres.len() || mi < meshes.len() {
            writeln!(w, "# primitives whose material index has no material:")?;
        }
        while let Some(s) = spheres.get(si).filter(|s| key(s.material) == m) {
            writeln!(w, "s {} {}", V3(s.center), Num(s.radius))?;
            si += 1;
        }
        while let Some(&(index, mesh)) = meshes.get(mi).filter(|(_, x)| key(x.material) == m) {
            write_mesh(w, index, mesh)?;
            mi += 1;
        }
    }
    Ok(())
}

fn write_mesh<W: io::Write>(w: &mut W, index: usize, mesh: &Mesh) -> io::Result<()> {
    let p = &mesh.positions;
    for (k, tri) in mesh.triangles.iter().enumerate() {
        let valid = |len: usize| tri.iter().all(|&i| (i as usize) < len);
        match &mesh.normals {
            Some(n) if valid(p.len()) && valid(n.len()) => {
                writeln!(w, "pp 3")?;
                for &i in tri {
                    writeln!(w, "{} {}", V3(p[i as usize]), V3::from(n[i as usize]))?;
                }
            }
            None if valid(p.len()) => {
                writeln!(w, "p 3")?;
                for &i in tri {
                    writeln!(w, "{}", V3(p[i as usize]))?;
                }
            }
            _ => writeln!(
                w,
                "# skipped triangle {k} of mesh {index}: vertex index out of range"
            )?,
        }
    }
    Ok(())
}

/// Floats that can say whether they are finite (for the number parser).
trait Finite: Copy {
    fn is_finite(self) -> bool;
}

impl Finite for f32 {
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
}

impl Finite for f64 {
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}

#[cfg(test)]
mod tests;
