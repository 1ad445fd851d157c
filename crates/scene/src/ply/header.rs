//! The PLY header: `ply`, `format`, `element`, `property`, `comment`, `obj_info` and
//! `end_header` lines (ended by LF, CRLF or CR), into [`Header`]. A leaf of the PLY reader.

use crate::LoadError;
use std::path::Path;

/// Largest header accepted, in bytes: real headers have a few hundred.
pub const MAX_HEADER: usize = 1 << 20;

/// The encoding of the data after the header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Format {
    Ascii,
    BinaryLe,
    BinaryBe,
}

/// A scalar type of the format, by any of its two names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub(super) fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The largest value of an integer type (the full scale of an integer colour).
    pub(super) fn max(self) -> f64 {
        match self {
            Scalar::I8 => 127.0,
            Scalar::U8 => 255.0,
            Scalar::I16 => 32767.0,
            Scalar::U16 => 65535.0,
            Scalar::I32 => 2147483647.0,
            Scalar::U32 => 4294967295.0,
            Scalar::F32 | Scalar::F64 => 1.0,
        }
    }

    /// The range of an integer type, for ASCII values.
    pub(super) fn range(self) -> (i64, i64) {
        match self {
            Scalar::I8 => (-128, 127),
            Scalar::U8 => (0, 255),
            Scalar::I16 => (-32768, 32767),
            Scalar::U16 => (0, 65535),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::F32 | Scalar::F64 => (i64::MIN, i64::MAX),
        }
    }
}

/// A property: a scalar, or a list (count type, item type).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Scalar(Scalar),
    List(Scalar, Scalar),
}

#[derive(Clone, Debug)]
pub(super) struct Property {
    pub name: String,
    pub kind: Kind,
}

#[derive(Clone, Debug)]
pub(super) struct Element {
    pub name: String,
    pub count: u64,
    pub properties: Vec<Property>,
    /// The header line of its `element` statement.
    pub line: usize,
}

impl Element {
    /// The fewest bytes one item can take: binary, the scalars' sizes plus each list's count;
    /// ASCII, 2 per scalar or list count (a digit and a separator).
    pub(super) fn min_item_bytes(&self, format: Format) -> u64 {
        self.properties
            .iter()
            .map(|p| match (format, p.kind) {
                (Format::Ascii, _) => 2,
                (_, Kind::Scalar(s)) | (_, Kind::List(s, _)) => s.size() as u64,
            })
            .sum()
    }

    pub(super) fn property(&self, name: &str) -> Option<usize> {
        self.properties.iter().position(|p| p.name == name)
    }
}

#[derive(Clone, Debug)]
pub(super) struct Header {
    pub format: Format,
    pub elements: Vec<Element>,
    /// Byte offset of the data (just after the `end_header` line).
    pub data_start: usize,
    /// Line number (1-based) of the first data line.
    pub data_line: usize,
}

/// Splits `bytes[at..]` at the next line end (LF, CRLF or CR): the line and the offset after its
/// terminator, or `None` when no terminator follows. `cr_only` is the file's style when its first
/// line ended by a lone CR: then a CR ends the line even if LF follows (binary data may start
/// with byte 10).
fn next_line(bytes: &[u8], at: usize, cr_only: bool) -> Option<(&[u8], usize)> {
    let rest = bytes.get(at..)?;
    let end = rest.iter().position(|&b| b == b'\n' || b == b'\r')?;
    let after = if rest[end] == b'\r' && !cr_only && rest.get(end + 1) == Some(&b'\n') {
        end + 2
    } else {
        end + 1
    };
    Some((&rest[..end], at + after))
}

/// Parses the header of a PLY file.
pub(super) fn parse(bytes: &[u8], path: &Path) -> Result<Header, LoadError> {
    let err = |line: usize, message: String| LoadError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let cr_only = match bytes.get(..4) {
        Some(b"ply\n") => false,
        Some(b"ply\r") => bytes.get(4) != Some(&b'\n'),
        _ => {
            return Err(err(
                1,
                "not a PLY file: it does not start with the line \"ply\"".to_owned(),
            ))
        }
    };
    let mut at = 0usize;
    let mut line_no = 0usize;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if at > MAX_HEADER {
            return Err(err(
                line_no,
                format!("the header is longer than {MAX_HEADER} bytes without end_header"),
            ));
        }
        let Some((line, next)) = next_line(bytes, at, cr_only) else {
            let what = if at >= bytes.len() {
                "the file ends"
            } else {
                "the last line has no line end"
            };
            return Err(err(
                line_no + 1,
                format!("the header has no end_header line ({what})"),
            ));
        };
        line_no += 1;
        at = next;
        if line_no == 1 {
            continue; // "ply"
        }
        let Ok(text) = std::str::from_utf8(line) else {
            return Err(err(
                line_no,
                "the header line is not text (no end_header before binary data?)".to_owned(),
            ));
        };
        let mut words = text.split_ascii_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let words: Vec<&str> = words.collect();
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                if format.is_some() {
                    return Err(err(line_no, "a second format line".to_owned()));
                }
                let f = match words.first().copied() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::BinaryLe,
                    Some("binary_big_endian") => Format::BinaryBe,
                    other => {
                        return Err(err(
                            line_no,
                            format!(
                                "format {other:?}: expected ascii, binary_little_endian or \
                                 binary_big_endian"
                            ),
                        ))
                    }
                };
                if words.get(1).copied() != Some("1.0") || words.len() != 2 {
                    return Err(err(
                        line_no,
                        format!("format version {:?}: expected 1.0", words.get(1)),
                    ));
                }
                format = Some(f);
            }
            "element" => {
                let [name, count] = words[..] else {
                    return Err(err(line_no, "expected \"element NAME COUNT\"".to_owned()));
                };
                let Ok(count) = count.parse::<u64>() else {
                    return Err(err(
                        line_no,
                        format!("element {name}: count {count:?} is not a non-negative integer"),
                    ));
                };
                if elements.iter().any(|e| e.name == name) {
                    return Err(err(line_no, format!("a second element {name}")));
                }
                elements.push(Element {
                    name: name.to_owned(),
                    count,
                    properties: Vec::new(),
                    line: line_no,
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(line_no, "a property before any element".to_owned()));
                };
                let scalar = |name: &str| {
                    Scalar::from_name(name).ok_or_else(|| {
                        err(
                            line_no,
                            format!(
                                "unknown type {name:?}: expected char uchar short ushort int \
                                 uint float double or int8 uint8 int16 uint16 int32 uint32 \
                                 float32 float64"
                            ),
                        )
                    })
                };
                let (kind, name) = match words[..] {
                    ["list", count, item, name] => {
                        let count = scalar(count)?;
                        if !count.is_integer() {
                            return Err(err(
                                line_no,
                                format!("list {name}: its count type must be an integer type"),
                            ));
                        }
                        (Kind::List(count, scalar(item)?), name)
                    }
                    [ty, name] if ty != "list" => (Kind::Scalar(scalar(ty)?), name),
                    _ => {
                        return Err(err(
                            line_no,
                            "expected \"property TYPE NAME\" or \"property list COUNT_TYPE \
                             ITEM_TYPE NAME\""
                                .to_owned(),
                        ))
                    }
                };
                if element.property(name).is_some() {
                    return Err(err(
                        line_no,
                        format!("element {}: a second property {name}", element.name),
                    ));
                }
                element.properties.push(Property {
                    name: name.to_owned(),
                    kind,
                });
            }
            "end_header" => {
                if !words.is_empty() {
                    return Err(err(line_no, "text after end_header".to_owned()));
                }
                let Some(format) = format else {
                    return Err(err(line_no, "the header has no format line".to_owned()));
                };
                return Ok(Header {
                    format,
                    elements,
                    data_start: at,
                    data_line: line_no + 1,
                });
            }
            other => {
                return Err(err(
                    line_no,
                    format!(
                        "unknown header keyword {other:?}: expected format, element, property, \
                         comment, obj_info or end_header"
                    ),
                ))
            }
        }
    }
}
