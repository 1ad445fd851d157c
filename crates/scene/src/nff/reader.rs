//! Reading a statement's numbers, colours, sizes and vertex counts from the tokens, with error
//! messages that name the line and say what was expected and what was found.

use super::lexer::{looks_numeric, show, Lexer};
use super::MAX_POLYGON_VERTICES;
use crate::LoadError;
use glam::{DVec3, Vec3};
use std::fmt;
use std::path::Path;

/// The statement being read: its keyword and the line of the keyword.
#[derive(Clone, Copy, Debug)]
pub(super) struct Stmt {
    pub(super) keyword: &'static str,
    pub(super) line: usize,
}

/// What a number is for, formatted only when an error needs it.
#[derive(Clone, Copy, Debug)]
pub(super) struct What {
    pub(super) name: &'static str,
    pub(super) component: Option<&'static str>,
    pub(super) vertex: Option<(usize, usize)>,
}

impl What {
    pub(super) const fn new(name: &'static str) -> Self {
        What {
            name,
            component: None,
            vertex: None,
        }
    }
    pub(super) fn component(self, c: &'static str) -> Self {
        What {
            component: Some(c),
            ..self
        }
    }
    pub(super) fn vertex(self, i: usize, n: usize) -> Self {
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

pub(super) struct Reader<'a> {
    pub(super) lex: Lexer<'a>,
    pub(super) path: &'a Path,
}

impl Reader<'_> {
    pub(super) fn error(&self, line: usize, message: String) -> LoadError {
        LoadError::Parse {
            path: self.path.to_path_buf(),
            line,
            message,
        }
    }

    /// Says which statement a token belongs to when it sits on a later line than the keyword.
    pub(super) fn context(stmt: Stmt, line: usize) -> String {
        if line == stmt.line {
            String::new()
        } else {
            format!(
                " (in the `{}` statement of line {})",
                stmt.keyword, stmt.line
            )
        }
    }

    pub(super) fn end_of_file(&self, stmt: Stmt, expected: fmt::Arguments<'_>) -> LoadError {
        self.error(
            stmt.line,
            format!(
                "expected {expected}, found the end of the file (the `{}` statement is incomplete)",
                stmt.keyword
            ),
        )
    }

    /// A finite number in f64 (positions and sizes keep the file's precision).
    pub(super) fn number(&mut self, stmt: Stmt, what: What) -> Result<f64, LoadError> {
        self.number_in::<f64>(stmt, what)
    }

    /// A number finite in f32 (colours and material weights).
    pub(super) fn number_f32(&mut self, stmt: Stmt, what: What) -> Result<f32, LoadError> {
        self.number_in::<f32>(stmt, what)
    }

    pub(super) fn number_in<F: std::str::FromStr + Finite>(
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

    pub(super) fn vec3(&mut self, stmt: Stmt, what: What) -> Result<DVec3, LoadError> {
        Ok(DVec3::new(
            self.number(stmt, what.component("x"))?,
            self.number(stmt, what.component("y"))?,
            self.number(stmt, what.component("z"))?,
        ))
    }

    pub(super) fn colour(&mut self, stmt: Stmt, what: &'static str) -> Result<Vec3, LoadError> {
        let what = What::new(what);
        Ok(Vec3::new(
            self.number_f32(stmt, what.component("red"))?,
            self.number_f32(stmt, what.component("green"))?,
            self.number_f32(stmt, what.component("blue"))?,
        ))
    }

    /// A whole number in `1..=max`, for image sizes.
    pub(super) fn dimension(
        &mut self,
        stmt: Stmt,
        what: &'static str,
        max: u32,
    ) -> Result<u32, LoadError> {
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
    pub(super) fn vertex_count(&mut self, stmt: Stmt) -> Result<usize, LoadError> {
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

    pub(super) fn next_is_number(&self) -> bool {
        self.lex.peek().is_some_and(|t| looks_numeric(t.text))
    }
}

/// Floats that can say whether they are finite (for the number parser).
pub(super) trait Finite: Copy {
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
