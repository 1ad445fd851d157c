//! The PLY data after the header: ASCII tokens or binary scalars of either byte order, read
//! element by element in header order; vertices and faces kept, other elements skipped. Every
//! element count is checked against the bytes left before anything is allocated from it.

use super::header::{Element, Format, Header, Kind, Scalar};
use crate::LoadError;
use glam::{DVec3, Vec3};
use std::path::Path;

/// What the vertex and face elements hold.
#[derive(Debug, Default)]
pub(super) struct Data {
    pub positions: Vec<DVec3>,
    pub normals: Option<Vec<Vec3>>,
    pub colors: Option<Vec<Vec3>>,
    pub triangles: Vec<[u32; 3]>,
}

/// A cursor over the data: the byte position, and for ASCII the line of the last token.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    format: Format,
    /// Line of the next token (ASCII).
    line: usize,
    /// Where the value being read starts: its line (ASCII) or byte offset (binary).
    at_line: usize,
    at_byte: usize,
}

impl<'a> Reader<'a> {
    /// The next ASCII token, skipping whitespace and counting line ends (LF, CRLF, CR).
    fn token(&mut self) -> Option<&'a [u8]> {
        let b = self.bytes;
        while let Some(&c) = b.get(self.pos) {
            match c {
                b'\n' => self.line += 1,
                b'\r' => {
                    if b.get(self.pos + 1) != Some(&b'\n') {
                        self.line += 1;
                    }
                }
                b' ' | b'\t' | 0x0b | 0x0c => {}
                _ => break,
            }
            self.pos += 1;
        }
        self.at_line = self.line;
        self.at_byte = self.pos;
        let start = self.pos;
        while b.get(self.pos).is_some_and(|c| !c.is_ascii_whitespace()) {
            self.pos += 1;
        }
        (self.pos > start).then(|| &b[start..self.pos])
    }

    /// One value of type `ty`, as f64 (exact for every integer type).
    fn value(&mut self, ty: Scalar) -> Result<f64, String> {
        match self.format {
            Format::Ascii => {
                let Some(t) = self.token() else {
                    return Err("truncated: the file ends before this value".to_owned());
                };
                let text = std::str::from_utf8(t).unwrap_or("?");
                let bad = || format!("{text:?} is not a number of type {}", name(ty));
                if ty.is_integer() {
                    let v: i64 = text.parse().map_err(|_| bad())?;
                    let (lo, hi) = ty.range();
                    if v < lo || v > hi {
                        return Err(format!("{v} is out of range for type {}", name(ty)));
                    }
                    Ok(v as f64)
                } else if ty == Scalar::F32 {
                    text.parse::<f32>().map(f64::from).map_err(|_| bad())
                } else {
                    text.parse::<f64>().map_err(|_| bad())
                }
            }
            Format::BinaryLe | Format::BinaryBe => {
                self.at_byte = self.pos;
                let n = ty.size();
                let Some(b) = self.bytes.get(self.pos..self.pos + n) else {
                    return Err(format!(
                        "truncated: a {} needs {n} bytes, the file ends at byte {}",
                        name(ty),
                        self.bytes.len()
                    ));
                };
                self.pos += n;
                let mut a = [0u8; 8];
                a[..n].copy_from_slice(b);
                if self.format == Format::BinaryBe {
                    a[..n].reverse();
                }
                Ok(match ty {
                    Scalar::I8 => f64::from(a[0] as i8),
                    Scalar::U8 => f64::from(a[0]),
                    Scalar::I16 => f64::from(i16::from_le_bytes([a[0], a[1]])),
                    Scalar::U16 => f64::from(u16::from_le_bytes([a[0], a[1]])),
                    Scalar::I32 => f64::from(i32::from_le_bytes([a[0], a[1], a[2], a[3]])),
                    Scalar::U32 => f64::from(u32::from_le_bytes([a[0], a[1], a[2], a[3]])),
                    Scalar::F32 => f64::from(f32::from_le_bytes([a[0], a[1], a[2], a[3]])),
                    Scalar::F64 => f64::from_le_bytes(a),
                })
            }
        }
    }

    /// Skips one property (a scalar, or a list with its items).
    fn skip(&mut self, kind: Kind) -> Result<(), String> {
        match kind {
            Kind::Scalar(s) => self.value(s).map(drop),
            Kind::List(c, item) => {
                let n = list_count(self.value(c)?)?;
                if self.format != Format::Ascii {
                    let bytes = n.checked_mul(item.size() as u64);
                    let end = bytes.and_then(|b| (self.pos as u64).checked_add(b));
                    match end {
                        Some(end) if end <= self.bytes.len() as u64 => {
                            self.pos = end as usize;
                            return Ok(());
                        }
                        _ => {
                            return Err(format!(
                                "truncated: a list of {n} {} runs past the end of the file \
                                 (byte {})",
                                name(item),
                                self.bytes.len()
                            ))
                        }
                    }
                }
                for _ in 0..n {
                    self.value(item)?;
                }
                Ok(())
            }
        }
    }
}

/// The type name used in messages (the file may use either name).
fn name(ty: Scalar) -> &'static str {
    match ty {
        Scalar::I8 => "char",
        Scalar::U8 => "uchar",
        Scalar::I16 => "short",
        Scalar::U16 => "ushort",
        Scalar::I32 => "int",
        Scalar::U32 => "uint",
        Scalar::F32 => "float",
        Scalar::F64 => "double",
    }
}

fn list_count(v: f64) -> Result<u64, String> {
    if v < 0.0 {
        Err(format!("list count {v} is negative"))
    } else {
        Ok(v as u64)
    }
}

/// Where each vertex property of interest is (indices into the element's properties).
struct VertexLayout {
    xyz: [usize; 3],
    normal: Option<[usize; 3]>,
    color: Option<([usize; 3], [Scalar; 3])>,
}

fn scalar_triple(e: &Element, names: [&str; 3]) -> Option<[usize; 3]> {
    let i = names.map(|n| e.property(n));
    match i {
        [Some(a), Some(b), Some(c)] => Some([a, b, c]),
        _ => None,
    }
}

/// Reads the data of every element in header order.
pub(super) fn read(bytes: &[u8], header: &Header, path: &Path) -> Result<Data, LoadError> {
    let at_element = |e: &Element, m: String| LoadError::Parse {
        path: path.to_path_buf(),
        line: e.line,
        message: format!("element {}: {m}", e.name),
    };
    let left = (bytes.len() - header.data_start.min(bytes.len())) as u64;
    let mut need = 0u64;
    for e in &header.elements {
        let min = e.min_item_bytes(header.format);
        need = min
            .checked_mul(e.count)
            .and_then(|x| x.checked_add(need))
            .unwrap_or(u64::MAX);
        // The last ASCII value of the file may lack its separator: one byte of slack.
        let slack = u64::from(header.format == Format::Ascii);
        if need > left.saturating_add(slack) {
            return Err(at_element(
                e,
                format!(
                    "{} items impossible for the file size: with the elements before it they need \
                     at least {need} bytes, {left} follow the header (truncated file?)",
                    e.count
                ),
            ));
        }
    }
    let Some(vertex) = header.elements.iter().find(|e| e.name == "vertex") else {
        return Err(LoadError::element(
            path,
            "element vertex",
            "the file has no vertex element",
        ));
    };
    let nv = vertex.count;
    if nv > u64::from(u32::MAX) {
        return Err(at_element(
            vertex,
            format!("{nv} vertices: more than 32-bit indices reach"),
        ));
    }
    let Some(xyz) = scalar_triple(vertex, ["x", "y", "z"]) else {
        return Err(at_element(vertex, "needs the properties x, y and z".into()));
    };
    let is_scalar = |i: usize| matches!(vertex.properties[i].kind, Kind::Scalar(_));
    if !xyz.iter().all(|&i| is_scalar(i)) {
        return Err(at_element(vertex, "x, y and z must be scalars".into()));
    }
    let normal =
        scalar_triple(vertex, ["nx", "ny", "nz"]).filter(|n| n.iter().all(|&i| is_scalar(i)));
    let color = [
        ["red", "green", "blue"],
        ["r", "g", "b"],
        ["diffuse_red", "diffuse_green", "diffuse_blue"],
    ]
    .into_iter()
    .find_map(|names| scalar_triple(vertex, names))
    .filter(|c| c.iter().all(|&i| is_scalar(i)))
    .map(|c| {
        let ty = c.map(|i| match vertex.properties[i].kind {
            Kind::Scalar(s) | Kind::List(s, _) => s,
        });
        (c, ty)
    });
    let layout = VertexLayout { xyz, normal, color };
    let mut r = Reader {
        bytes,
        pos: header.data_start,
        format: header.format,
        line: header.data_line,
        at_line: header.data_line,
        at_byte: header.data_start,
    };
    let mut data = Data::default();
    for e in &header.elements {
        let result = match e.name.as_str() {
            "vertex" => read_vertices(&mut r, e, &layout, &mut data),
            "face" => read_faces(&mut r, e, nv as u32, &mut data),
            _ => (0..e.count).try_for_each(|item| {
                e.properties
                    .iter()
                    .try_for_each(|p| r.skip(p.kind))
                    .map_err(|m| (item, m))
            }),
        };
        if let Err((item, message)) = result {
            return Err(match header.format {
                Format::Ascii => LoadError::Parse {
                    path: path.to_path_buf(),
                    line: r.at_line,
                    message: format!("element {} {item}: {message}", e.name),
                },
                _ => LoadError::element(
                    path,
                    format!("element {} {item} (byte {})", e.name, r.at_byte),
                    message,
                ),
            });
        }
    }
    Ok(data)
}

type ItemResult = Result<(), (u64, String)>;

fn read_vertices(r: &mut Reader, e: &Element, l: &VertexLayout, data: &mut Data) -> ItemResult {
    let n = e.count as usize; // checked against the file size: this fits
    data.positions.reserve_exact(n);
    if l.normal.is_some() {
        data.normals = Some(Vec::with_capacity(n));
    }
    if l.color.is_some() {
        data.colors = Some(Vec::with_capacity(n));
    }
    let mut values = vec![0.0f64; e.properties.len()];
    for item in 0..e.count {
        for (v, p) in values.iter_mut().zip(&e.properties) {
            match p.kind {
                Kind::Scalar(s) => *v = r.value(s).map_err(|m| (item, m))?,
                kind => r.skip(kind).map_err(|m| (item, m))?,
            }
        }
        let p = DVec3::new(values[l.xyz[0]], values[l.xyz[1]], values[l.xyz[2]]);
        if !p.is_finite() || !p.as_vec3().is_finite() {
            return Err((
                item,
                format!("position {p} is not finite (in single precision)"),
            ));
        }
        data.positions.push(p);
        if let (Some(n), Some(out)) = (l.normal, &mut data.normals) {
            out.push(Vec3::new(
                values[n[0]] as f32,
                values[n[1]] as f32,
                values[n[2]] as f32,
            ));
        }
        if let (Some((c, ty)), Some(out)) = (l.color, &mut data.colors) {
            let channel = |k: usize| {
                let v = values[c[k]];
                let v = if ty[k].is_integer() {
                    v / ty[k].max()
                } else {
                    v
                };
                super::srgb_to_linear(v as f32)
            };
            out.push(Vec3::new(channel(0), channel(1), channel(2)));
        }
    }
    Ok(())
}

fn read_faces(r: &mut Reader, e: &Element, nv: u32, data: &mut Data) -> ItemResult {
    let Some(list) = e
        .property("vertex_indices")
        .or_else(|| e.property("vertex_index"))
    else {
        return Err((
            0,
            "the face element has no list property vertex_indices (or vertex_index)".to_owned(),
        ));
    };
    let Kind::List(count_ty, item_ty) = e.properties[list].kind else {
        return Err((0, "vertex_indices must be a list".to_owned()));
    };
    data.triangles.reserve(e.count as usize); // checked against the file size
    let mut poly: Vec<u32> = Vec::new();
    for item in 0..e.count {
        for (k, p) in e.properties.iter().enumerate() {
            if k != list {
                r.skip(p.kind).map_err(|m| (item, m))?;
                continue;
            }
            let n = list_count(r.value(count_ty).map_err(|m| (item, m))?).map_err(|m| (item, m))?;
            if n < 3 {
                return Err((
                    item,
                    format!("a face of {n} vertices: at least 3 are needed"),
                ));
            }
            poly.clear();
            for j in 0..n {
                let v = r.value(item_ty).map_err(|m| (item, m))?;
                if v < 0.0 || v.fract() != 0.0 || v >= f64::from(nv) {
                    return Err((
                        item,
                        format!(
                            "vertex index {v} (entry {j}) is out of range for {nv} vertices \
                             (0 to {})",
                            i64::from(nv) - 1
                        ),
                    ));
                }
                poly.push(v as u32);
            }
            // A fan around the first vertex: (0, j, j + 1).
            for w in poly[1..].windows(2) {
                data.triangles.push([poly[0], w[0], w[1]]);
            }
        }
    }
    Ok(())
}
