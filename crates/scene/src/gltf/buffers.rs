//! Buffers and buffer views: the GLB `BIN` chunk, `data:` URIs (base64, percent-encoding) and
//! external files (resolved inside the model's folder unless allowed out), each loaded once
//! when a mesh first needs it, with every length checked against its source; meshopt-compressed
//! views are decoded instead (see `meshopt`).

use super::Loader;
use crate::files;
use crate::LoadError;
use std::borrow::Cow;
use std::path::PathBuf;

impl<'a> Loader<'a> {
    /// Loads buffer `b` if not yet loaded.
    pub(super) fn ensure_buffer(&mut self, b: &::gltf::Buffer<'_>) -> Result<(), LoadError> {
        let i = b.index();
        if self.buffers.get(i).is_some_and(Option::is_some) {
            return Ok(());
        }
        let element = format!("buffer {i}");
        let want = b.length();
        let data: Cow<'a, [u8]> = match b.source() {
            ::gltf::buffer::Source::Bin => match self.bin {
                Some(bin) => Cow::Borrowed(bin),
                None => {
                    return Err(self.err(
                        element,
                        "has no URI, and the file has no GLB BIN chunk to stand for it",
                    ))
                }
            },
            ::gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    Cow::Owned(decode_data_uri(rest).map_err(|m| self.err(&element, m))?)
                } else {
                    let file = self.external(uri, &element)?;
                    let want64 = u64::try_from(want).unwrap_or(u64::MAX);
                    Cow::Owned(
                        files::read_regular(&file, Some(want64), 0)
                            .map_err(|m| self.err(&element, format!("cannot read {uri:?}: {m}")))?,
                    )
                }
            }
        };
        if data.len() < want {
            return Err(self.err(
                element,
                format!(
                    "byteLength is {want}, but its data has only {} bytes (truncated?)",
                    data.len()
                ),
            ));
        }
        let data = match data {
            Cow::Borrowed(d) => Cow::Borrowed(&d[..want]),
            Cow::Owned(mut d) => {
                d.truncate(want);
                Cow::Owned(d)
            }
        };
        if let Some(slot) = self.buffers.get_mut(i) {
            *slot = Some(data);
        }
        Ok(())
    }

    pub(super) fn buffer_data(&self, i: usize) -> &[u8] {
        self.buffers
            .get(i)
            .and_then(|b| b.as_deref())
            .unwrap_or(&[])
    }

    /// Where an external buffer URI points, if it may be read.
    pub(super) fn external(&self, uri: &str, element: &str) -> Result<PathBuf, LoadError> {
        let outside = || LoadError::OutsideUri {
            path: self.path.to_path_buf(),
            element: element.to_owned(),
            uri: uri.to_owned(),
        };
        let decoded = percent_decode(uri).ok_or_else(|| {
            self.err(
                element,
                format!("{uri:?} is not a valid URI (bad % escape, or not UTF-8)"),
            )
        })?;
        let reference = match uri_scheme(&decoded) {
            Some(s) if s.eq_ignore_ascii_case("file") => {
                let rest = &decoded[5..];
                let file = match rest.strip_prefix("//") {
                    Some(r) => {
                        let host_end = r.find('/').unwrap_or(r.len());
                        let host = &r[..host_end];
                        if !host.is_empty() && !host.eq_ignore_ascii_case("localhost") {
                            return Err(
                                self.err(element, format!("{uri:?} names another host: not read"))
                            );
                        }
                        &r[host_end..]
                    }
                    None => rest,
                };
                if !self.allow_outside {
                    return Err(outside());
                }
                PathBuf::from(file)
            }
            // A Windows drive letter (`C:/...`): an absolute path.
            Some(s) if s.len() == 1 => {
                if !self.allow_outside {
                    return Err(outside());
                }
                PathBuf::from(decoded)
            }
            Some(s) => {
                return Err(self.err(
                    element,
                    format!(
                        "URI scheme {s:?} is not supported: buffers are read from relative paths, \
                         file: and data: URIs"
                    ),
                ))
            }
            None => PathBuf::from(decoded),
        };
        files::resolve(&self.dir, &reference, self.allow_outside).map_err(|_| outside())
    }

    /// Loads the buffer of a view when needed, or decodes a meshopt-compressed view; `context`
    /// (the mesh and primitive) names decoding errors.
    pub(super) fn load_view(
        &mut self,
        view: &::gltf::buffer::View<'_>,
        context: &str,
    ) -> Result<(), LoadError> {
        if self.meshopt_view(view, context)? {
            return Ok(());
        }
        self.ensure_buffer(&view.buffer())
    }

    /// The bytes of a buffer view (after [`Self::load_view`]), checked against its buffer.
    pub(super) fn view_slice(&self, view: &::gltf::buffer::View<'_>) -> Result<&[u8], LoadError> {
        if let Some(decoded) = self.decoded_views.get(&view.index()) {
            return Ok(decoded);
        }
        let buffer = view.buffer();
        let data = self.buffer_data(buffer.index());
        let end = view.offset().checked_add(view.length());
        match end.and_then(|end| data.get(view.offset()..end)) {
            Some(bytes) => Ok(bytes),
            None => Err(self.err(
                format!("buffer view {}", view.index()),
                format!(
                    "offset {} + length {} exceeds buffer {} ({} bytes)",
                    view.offset(),
                    view.length(),
                    buffer.index(),
                    data.len()
                ),
            )),
        }
    }
}

/// The scheme of a URI (`data`, `file`, `http`...), if it has one: letters, digits, `+-.`
/// starting with a letter, before a `:` that comes before any `/`.
pub(super) fn uri_scheme(uri: &str) -> Option<&str> {
    let colon = uri.find(':')?;
    let scheme = &uri[..colon];
    let mut chars = scheme.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.')))
    .then_some(scheme)
}

/// `%XX` escapes decoded; `None` for a bad escape or bytes that are not UTF-8.
pub(super) fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The bytes of a `data:` URI (`rest` is what follows `data:`): base64 when the media type ends
/// in `;base64`, else percent-encoded.
pub(super) fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let Some((meta, data)) = rest.split_once(',') else {
        return Err("the data: URI has no ',' before its data".to_owned());
    };
    if meta.to_ascii_lowercase().ends_with(";base64") {
        base64_decode(data).map_err(|m| format!("the data: URI is not valid base64: {m}"))
    } else {
        percent_decode(data)
            .map(String::into_bytes)
            .ok_or_else(|| "the data: URI has a bad % escape".to_owned())
    }
}

/// Standard (and URL-safe) base64, padding optional, ASCII whitespace ignored.
pub(super) fn base64_decode(s: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    let mut padded = false;
    for (i, c) in s.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => {
                padded = true;
                continue;
            }
            b' ' | b'\t' | b'\r' | b'\n' => continue,
            _ => {
                return Err(format!(
                    "character {:?} at position {i} is not base64",
                    char::from(c)
                ))
            }
        };
        if padded {
            return Err(format!("data after the '=' padding at position {i}"));
        }
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}
