//! `EXT_meshopt_compression` and `KHR_meshopt_compression`: buffer views whose bytes are
//! meshoptimizer-encoded (the vertex codec for `ATTRIBUTES`, the index codecs for `TRIANGLES`
//! and `INDICES`, then the `OCTAHEDRAL`, `QUATERNION`, `EXPONENTIAL` or `COLOR` filter), decoded
//! once by the `meshopt` crate (bindings to the reference meshoptimizer decoders, built with the
//! C++ compiler by `cc`: no cmake) when an accessor first reads the view.
//!
//! The extension (glTF 2.0 extension registry) names the compressed range of another buffer, the
//! element count and stride: `count × byteStride` bytes decoded, which must equal the view's
//! `byteLength` and may not exceed [`MAX_DECODED_VIEW`] (checked before allocating: a few bytes
//! of a vertex stream can legitimately decode to a great many, so the ceiling is absolute). The
//! mode's and filter's conditions on count and stride are checked before the decoders run
//! (they assert them). The view's own buffer is the uncompressed fallback, which is never read
//! (such buffers usually have no data at all).

use super::Loader;
use crate::LoadError;
use ::gltf::json;

/// The extension names, either of which marks a compressed view.
pub(super) const EXTENSIONS: [&str; 2] = ["EXT_meshopt_compression", "KHR_meshopt_compression"];

/// Largest decoded buffer view accepted, in bytes.
pub const MAX_DECODED_VIEW: usize = 1 << 30;

/// The parameters of a compressed view.
struct Compressed {
    buffer: usize,
    offset: usize,
    length: usize,
    stride: usize,
    count: usize,
    mode: String,
    filter: String,
}

fn field(ext: &json::Value, name: &str) -> Option<usize> {
    ext.get(name)
        .and_then(json::Value::as_u64)
        .and_then(|x| usize::try_from(x).ok())
}

impl<'a> Loader<'a> {
    /// Decodes view `view` when it is meshopt-compressed and not yet decoded; `Ok(false)` when
    /// it is a plain view.
    pub(super) fn meshopt_view(
        &mut self,
        view: &::gltf::buffer::View<'_>,
        context: &str,
    ) -> Result<bool, LoadError> {
        let doc = self.doc;
        let Some((name, ext)) = doc
            .as_json()
            .buffer_views
            .get(view.index())
            .and_then(|v| v.extensions.as_ref())
            .and_then(|e| {
                EXTENSIONS
                    .iter()
                    .find_map(|n| Some((*n, e.others.get(*n)?)))
            })
        else {
            return Ok(false);
        };
        if self.decoded_views.contains_key(&view.index()) {
            return Ok(true);
        }
        let element = format!("{context} (buffer view {}, {name})", view.index());
        let bad = |what: &str| {
            self.err(
                &element,
                format!("the extension's {what} is missing or invalid"),
            )
        };
        let c = Compressed {
            buffer: field(ext, "buffer").ok_or_else(|| bad("buffer"))?,
            offset: field(ext, "byteOffset").unwrap_or(0),
            length: field(ext, "byteLength").ok_or_else(|| bad("byteLength"))?,
            stride: field(ext, "byteStride").ok_or_else(|| bad("byteStride"))?,
            count: field(ext, "count").ok_or_else(|| bad("count"))?,
            mode: ext
                .get("mode")
                .and_then(json::Value::as_str)
                .ok_or_else(|| bad("mode"))?
                .to_owned(),
            filter: ext
                .get("filter")
                .and_then(json::Value::as_str)
                .unwrap_or("NONE")
                .to_owned(),
        };
        let size = c
            .count
            .checked_mul(c.stride)
            .filter(|&s| s <= MAX_DECODED_VIEW);
        let Some(size) = size else {
            return Err(self.err(
                element,
                format!(
                    "count {} × byteStride {} exceeds the {MAX_DECODED_VIEW} bytes a decoded view \
                     may have",
                    c.count, c.stride
                ),
            ));
        };
        if size != view.length() {
            return Err(self.err(
                element,
                format!(
                    "count {} × byteStride {} is {size} bytes, but the view's byteLength is {}",
                    c.count,
                    c.stride,
                    view.length()
                ),
            ));
        }
        let Some(buffer) = doc.buffers().nth(c.buffer) else {
            return Err(self.err(element, format!("buffer {} is out of range", c.buffer)));
        };
        self.ensure_buffer(&buffer)?;
        let data = self.buffer_data(c.buffer);
        let end = c.offset.checked_add(c.length);
        let Some(encoded) = end.and_then(|end| data.get(c.offset..end)) else {
            return Err(self.err(
                element,
                format!(
                    "byteOffset {} + byteLength {} exceeds buffer {} ({} bytes)",
                    c.offset,
                    c.length,
                    c.buffer,
                    data.len()
                ),
            ));
        };
        let decoded = decode(encoded, &c).map_err(|m| self.err(&element, m))?;
        self.decoded_views.insert(view.index(), decoded);
        Ok(true)
    }
}

/// Decodes `count × stride` bytes from `encoded` by mode and filter, every precondition of the
/// decoders checked first.
fn decode(encoded: &[u8], c: &Compressed) -> Result<Vec<u8>, String> {
    let failed =
        |e: meshopt::Error| format!("meshopt decoding failed ({e:?}): corrupt or truncated data");
    let mut bytes = match c.mode.as_str() {
        "ATTRIBUTES" => {
            if c.stride == 0 || c.stride > 256 || !c.stride.is_multiple_of(4) {
                return Err(format!(
                    "byteStride {} for ATTRIBUTES: a multiple of 4 up to 256 is needed",
                    c.stride
                ));
            }
            decode_vertices(encoded, c.count, c.stride).map_err(failed)?
        }
        "TRIANGLES" | "INDICES" => {
            if c.mode == "TRIANGLES" && !c.count.is_multiple_of(3) {
                return Err(format!(
                    "count {} for TRIANGLES is not a multiple of 3",
                    c.count
                ));
            }
            let triangles = c.mode == "TRIANGLES";
            match c.stride {
                2 => {
                    let v: Vec<u16> = if triangles {
                        meshopt::decode_index_buffer(encoded, c.count)
                    } else {
                        meshopt::decode_index_sequence(encoded, c.count)
                    }
                    .map_err(failed)?;
                    v.iter().flat_map(|x| x.to_le_bytes()).collect()
                }
                4 => {
                    let v: Vec<u32> = if triangles {
                        meshopt::decode_index_buffer(encoded, c.count)
                    } else {
                        meshopt::decode_index_sequence(encoded, c.count)
                    }
                    .map_err(failed)?;
                    v.iter().flat_map(|x| x.to_le_bytes()).collect()
                }
                s => return Err(format!("byteStride {s} for {}: 2 or 4 is needed", c.mode)),
            }
        }
        m => {
            return Err(format!(
                "mode {m:?}: expected ATTRIBUTES, TRIANGLES or INDICES"
            ))
        }
    };
    if c.filter != "NONE" && c.mode != "ATTRIBUTES" {
        return Err(format!(
            "filter {} on mode {}: filters apply to ATTRIBUTES",
            c.filter, c.mode
        ));
    }
    filter(&mut bytes, &c.filter, c.stride)?;
    Ok(bytes)
}

/// The meshopt vertex decoder at a stride known at run time: one instantiation per multiple of
/// 4 up to 256 (the decoder's element is an array of `stride / 4` words).
fn decode_vertices(encoded: &[u8], count: usize, stride: usize) -> meshopt::Result<Vec<u8>> {
    /// One element of `K` words (`Default` for any `K`, which arrays lack past 32).
    #[derive(Clone, Copy)]
    #[repr(transparent)]
    struct Words<const K: usize>([u32; K]);
    impl<const K: usize> Default for Words<K> {
        fn default() -> Self {
            Words([0; K])
        }
    }
    fn words<const K: usize>(encoded: &[u8], count: usize) -> meshopt::Result<Vec<u8>> {
        let v: Vec<Words<K>> = meshopt::decode_vertex_buffer(encoded, count)?;
        // The decoder wrote bytes into the words' memory: native order gives them back.
        Ok(v.iter()
            .flat_map(|w| w.0)
            .flat_map(u32::to_ne_bytes)
            .collect())
    }
    macro_rules! by_stride {
        ($($k:literal)*) => {
            match stride / 4 {
                $($k => words::<$k>(encoded, count),)*
                _ => unreachable!("stride checked by the caller"),
            }
        };
    }
    by_stride!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30
        31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60
        61 62 63 64)
}

/// Applies a filter in place to decoded `ATTRIBUTES` bytes of element size `stride`.
fn filter(bytes: &mut [u8], name: &str, stride: usize) -> Result<(), String> {
    let need = |ok: bool, what: &str| {
        if ok {
            Ok(())
        } else {
            Err(format!(
                "filter {name} needs {what}, the byteStride is {stride}"
            ))
        }
    };
    match name {
        "NONE" => {}
        "OCTAHEDRAL" | "COLOR" => {
            need(stride == 4 || stride == 8, "a byteStride of 4 or 8")?;
            let color = name == "COLOR";
            if stride == 4 {
                let mut v: Vec<[i8; 4]> = bytes
                    .chunks_exact(4)
                    .map(|c| [c[0] as i8, c[1] as i8, c[2] as i8, c[3] as i8])
                    .collect();
                if color {
                    let mut u: Vec<[u8; 4]> = v.iter().map(|c| c.map(|x| x as u8)).collect();
                    meshopt::decode_filter_color(&mut u);
                    v = u.iter().map(|c| c.map(|x| x as i8)).collect();
                } else {
                    meshopt::decode_filter_oct(&mut v);
                }
                for (out, c) in bytes.chunks_exact_mut(4).zip(&v) {
                    out.copy_from_slice(&c.map(|x| x as u8));
                }
            } else {
                let mut v = i16s(bytes);
                if color {
                    let mut u: Vec<[u16; 4]> = v.iter().map(|c| c.map(|x| x as u16)).collect();
                    meshopt::decode_filter_color(&mut u);
                    v = u.iter().map(|c| c.map(|x| x as i16)).collect();
                } else {
                    meshopt::decode_filter_oct(&mut v);
                }
                put_i16s(bytes, &v);
            }
        }
        "QUATERNION" => {
            need(stride == 8, "a byteStride of 8")?;
            let mut v = i16s(bytes);
            meshopt::decode_filter_quat(&mut v);
            put_i16s(bytes, &v);
        }
        "EXPONENTIAL" => {
            need(
                stride.is_multiple_of(4),
                "a byteStride that is a multiple of 4",
            )?;
            // Each 32-bit value is decoded on its own: one word per element is the same.
            let mut v: Vec<[u32; 1]> = bytes
                .chunks_exact(4)
                .map(|c| [u32::from_le_bytes([c[0], c[1], c[2], c[3]])])
                .collect();
            meshopt::decode_filter_exp(&mut v);
            for (out, w) in bytes.chunks_exact_mut(4).zip(&v) {
                out.copy_from_slice(&w[0].to_le_bytes());
            }
        }
        other => {
            return Err(format!(
                "filter {other:?}: expected NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL or COLOR"
            ))
        }
    }
    Ok(())
}

fn i16s(bytes: &[u8]) -> Vec<[i16; 4]> {
    bytes
        .chunks_exact(8)
        .map(|c| std::array::from_fn(|k| i16::from_le_bytes([c[2 * k], c[2 * k + 1]])))
        .collect()
}

fn put_i16s(bytes: &mut [u8], v: &[[i16; 4]]) {
    for (out, c) in bytes.chunks_exact_mut(8).zip(v) {
        for (k, x) in c.iter().enumerate() {
            out[2 * k..2 * k + 2].copy_from_slice(&x.to_le_bytes());
        }
    }
}
