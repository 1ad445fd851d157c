//! Accessors: their components as f64 (floats and normalised or plain integers, sparse
//! substitutions applied), every offset and stride checked against the buffer view first, and
//! the VEC3 attributes (positions, normals) built from them.

use super::{Loader, MAX_VIEWLESS_COUNT};
use crate::LoadError;
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::json;
use glam::DVec3;

impl<'a> Loader<'a> {
    /// The components of accessor `a` as f64 (integers converted, normalised ones mapped to
    /// −1..1 or 0..1), `count × multiplicity` of them, with every size checked first.
    pub(super) fn components(
        &mut self,
        a: &::gltf::Accessor<'_>,
        context: &str,
    ) -> Result<Vec<f64>, LoadError> {
        let element = format!("{context} (accessor {})", a.index());
        let n = a.dimensions().multiplicity();
        let ty = a.data_type();
        let csize = ty.size();
        let esize = csize * n;
        let count = a.count();
        let normalized = a.normalized();
        let mut out: Vec<f64>;
        match a.view() {
            Some(view) => {
                let stride = view.stride().unwrap_or(esize);
                if stride < esize {
                    return Err(self.err(
                        element,
                        format!(
                            "buffer view {} has a byteStride of {stride}, less than one element \
                             ({esize} bytes)",
                            view.index()
                        ),
                    ));
                }
                let need = match count {
                    0 => Some(0),
                    c => (c - 1)
                        .checked_mul(stride)
                        .and_then(|x| x.checked_add(esize))
                        .and_then(|x| x.checked_add(a.offset())),
                };
                if need.is_none_or(|need| need > view.length()) {
                    return Err(self.err(
                        element,
                        format!(
                            "count {count} × stride {stride} from offset {} needs {} bytes, but \
                             buffer view {} has {}",
                            a.offset(),
                            need.map_or("more than 2^64".to_owned(), |x| x.to_string()),
                            view.index(),
                            view.length()
                        ),
                    ));
                }
                self.load_view(&view, context)?;
                let bytes = self.view_slice(&view)?;
                out = Vec::with_capacity(count * n);
                for e in 0..count {
                    let base = a.offset() + e * stride;
                    for c in 0..n {
                        let at = base + c * csize;
                        let Some(b) = bytes.get(at..at + csize) else {
                            return Err(self.err(element, "element outside its buffer view"));
                        };
                        out.push(component(ty, b, normalized));
                    }
                }
            }
            None => {
                if count > MAX_VIEWLESS_COUNT {
                    return Err(self.err(
                        element,
                        format!(
                            "count {count} without a buffer view: at most {MAX_VIEWLESS_COUNT} \
                             are accepted"
                        ),
                    ));
                }
                out = vec![0.0; count * n];
            }
        }
        if let Some(sparse) = self
            .doc
            .as_json()
            .accessors
            .get(a.index())
            .and_then(|j| j.sparse.as_ref())
        {
            self.apply_sparse(sparse, &element, count, ty, n, normalized, &mut out)?;
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn apply_sparse(
        &mut self,
        sparse: &json::accessor::sparse::Sparse,
        element: &str,
        count: usize,
        ty: DataType,
        n: usize,
        normalized: bool,
        out: &mut [f64],
    ) -> Result<(), LoadError> {
        let doc = self.doc;
        let k = usize::try_from(sparse.count.0).unwrap_or(usize::MAX);
        if k > count {
            return Err(self.err(
                element,
                format!("sparse count {k} exceeds the accessor's count {count}"),
            ));
        }
        let itype = match sparse.indices.component_type {
            json::validation::Checked::Valid(json::accessor::IndexComponentType(t))
                if matches!(t, DataType::U8 | DataType::U16 | DataType::U32) =>
            {
                t
            }
            _ => {
                return Err(self.err(
                    element,
                    "sparse indices must be unsigned bytes, shorts or ints",
                ))
            }
        };
        let view_of = |index: usize| doc.views().nth(index);
        let (Some(iview), Some(vview)) = (
            view_of(sparse.indices.buffer_view.value()),
            view_of(sparse.values.buffer_view.value()),
        ) else {
            return Err(self.err(element, "sparse buffer view out of range"));
        };
        let ioff = usize::try_from(sparse.indices.byte_offset.0).unwrap_or(usize::MAX);
        let voff = usize::try_from(sparse.values.byte_offset.0).unwrap_or(usize::MAX);
        let isize_ = itype.size();
        let esize = ty.size() * n;
        let fits = |off: usize, size: usize, len: usize| {
            k.checked_mul(size)
                .and_then(|x| x.checked_add(off))
                .is_some_and(|x| x <= len)
        };
        if !fits(ioff, isize_, iview.length()) || !fits(voff, esize, vview.length()) {
            return Err(self.err(
                element,
                format!("sparse count {k} does not fit in its index or value buffer view"),
            ));
        }
        let indices: Vec<usize> = {
            self.load_view(&iview, element)?;
            let bytes = self.view_slice(&iview)?;
            let mut v = Vec::with_capacity(k);
            for j in 0..k {
                let at = ioff + j * isize_;
                let Some(b) = bytes.get(at..at + isize_) else {
                    return Err(self.err(element, "sparse index outside its buffer view"));
                };
                v.push(component(itype, b, false) as usize);
            }
            v
        };
        let values: Vec<f64> = {
            self.load_view(&vview, element)?;
            let bytes = self.view_slice(&vview)?;
            let csize = ty.size();
            let mut v = Vec::with_capacity(k * n);
            for j in 0..k * n {
                let at = voff + j * csize;
                let Some(b) = bytes.get(at..at + csize) else {
                    return Err(self.err(element, "sparse value outside its buffer view"));
                };
                v.push(component(ty, b, normalized));
            }
            v
        };
        for (j, &idx) in indices.iter().enumerate() {
            if idx >= count {
                return Err(self.err(
                    element,
                    format!("sparse index {idx} is out of range for {count} elements"),
                ));
            }
            out[idx * n..idx * n + n].copy_from_slice(&values[j * n..j * n + n]);
        }
        Ok(())
    }

    pub(super) fn vec3s(
        &mut self,
        a: &::gltf::Accessor<'_>,
        context: &str,
        semantic: &str,
    ) -> Result<Vec<DVec3>, LoadError> {
        if a.dimensions() != Dimensions::Vec3 {
            return Err(self.err(
                format!("{context} (accessor {})", a.index()),
                format!("{semantic} must be VEC3, found {:?}", a.dimensions()),
            ));
        }
        let c = self.components(a, context)?;
        let v: Vec<DVec3> = c
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect();
        if let Some(i) = v.iter().position(|p| !p.is_finite()) {
            return Err(self.err(
                format!("{context} (accessor {}) vertex {i}", a.index()),
                format!("{semantic} {} is not finite", v[i]),
            ));
        }
        Ok(v)
    }
}

/// One component at the start of `b` (`b` has its size), as f64.
pub(super) fn component(ty: DataType, b: &[u8], normalized: bool) -> f64 {
    let get = |i: usize| b.get(i).copied().unwrap_or(0);
    match ty {
        DataType::I8 => {
            let v = f64::from(get(0) as i8);
            if normalized {
                (v / 127.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U8 => {
            let v = f64::from(get(0));
            if normalized {
                v / 255.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = f64::from(i16::from_le_bytes([get(0), get(1)]));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = f64::from(u16::from_le_bytes([get(0), get(1)]));
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::U32 => f64::from(u32::from_le_bytes([get(0), get(1), get(2), get(3)])),
        DataType::F32 => f64::from(f32::from_le_bytes([get(0), get(1), get(2), get(3)])),
    }
}
