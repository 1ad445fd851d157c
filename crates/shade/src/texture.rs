//! Texture sampling: the glTF 2.0 sampler model (spec section 3.8.4 "Texture Data", 5.26
//! "Sampler"), which takes its wrap modes and filters from OpenGL (OpenGL 4.6 core profile,
//! section 8.14.2 "Coordinate Wrapping and Texel Selection").
//!
//! A texture coordinate `(u, v)` has its origin at the upper left of the image, `u` along the
//! rows and `v` down the columns; texel `(i, j)` covers `[i, i + 1) / W × [j, j + 1) / H`.
//! - Nearest: the texel `(floor(u W), floor(v H))`, wrapped.
//! - Linear (bilinear): the four texels around `(u W − ½, v H − ½)`, each wrapped, blended by
//!   the fractional parts; the blend is of linear values (sRGB decoded first), so filtering
//!   does not darken edges between bright and dark texels.
//! - Wrap, on integer texel indices `i` of an edge of `n` texels: REPEAT `i mod n`;
//!   CLAMP_TO_EDGE `clamp(i, 0, n − 1)`; MIRRORED_REPEAT `m = i mod 2n`, `m` if `m < n` else
//!   `2n − 1 − m`.
//!
//! sRGB texels are decoded with the IEC 61966-2-1 curve through a 256-entry table built once
//! per world, exact to f32 rounding of the f64 formula. Mipmaps are not modelled: one ray per
//! pixel samples the base level (minification aliases, as any point sample does).

use crate::Color;
use scene::{Filter, Texture, TextureRef, Wrap};

/// The IEC 61966-2-1 sRGB decoding of an encoded value `c` in 0..1.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A scene's decoded images and the sRGB table that turns their bytes into linear values.
#[derive(Clone, Debug)]
pub struct Textures {
    images: Vec<Texture>,
    to_linear: [f32; 256],
}

impl Default for Textures {
    fn default() -> Self {
        Textures::new(Vec::new())
    }
}

impl Textures {
    /// The textures `images`; the table is built only when there are some.
    pub fn new(images: Vec<Texture>) -> Textures {
        let to_linear = if images.is_empty() {
            [0.0; 256]
        } else {
            std::array::from_fn(|i| srgb_to_linear(i as f64 / 255.0) as f32)
        };
        Textures { images, to_linear }
    }

    pub fn len(&self) -> usize {
        self.images.len()
    }

    pub fn is_empty(&self) -> bool {
        self.images.is_empty()
    }

    /// Bytes of texel data.
    pub fn bytes(&self) -> usize {
        self.images.iter().map(|t| t.srgb.len()).sum()
    }

    /// The linear colour of texture reference `r` at texture coordinates `uv` (before
    /// `r.transform`; coordinates that are not finite after it are taken as 0). A texture whose texel data does not match its size samples as white.
    #[inline]
    pub fn sample(&self, r: &TextureRef, uv: [f32; 2]) -> Color {
        let Some(t) = self.images.get(r.texture as usize) else {
            return Color::ONE;
        };
        let (w, h) = (t.width as i64, t.height as i64);
        if w == 0 || h == 0 || t.srgb.len() as i64 != 3 * w * h {
            return Color::ONE;
        }
        let m = &r.transform;
        let finite = |x: f32| if x.is_finite() { x } else { 0.0 };
        let u = finite(m[0] * uv[0] + m[1] * uv[1] + m[2]);
        let v = finite(m[3] * uv[0] + m[4] * uv[1] + m[5]);
        let texel = |i: i64, j: i64| -> Color {
            let k = 3 * (wrap(j, h, r.wrap_t) * w + wrap(i, w, r.wrap_s)) as usize;
            let b = &t.srgb[k..k + 3];
            Color::new(
                self.to_linear[b[0] as usize],
                self.to_linear[b[1] as usize],
                self.to_linear[b[2] as usize],
            )
        };
        // Coordinates in texels; `as` saturates far values and maps NaN to 0.
        let (x, y) = (f64::from(u) * w as f64, f64::from(v) * h as f64);
        match r.filter {
            Filter::Nearest => texel(x.floor() as i64, y.floor() as i64),
            Filter::Linear => {
                let (x, y) = (x - 0.5, y - 0.5);
                let (x0, y0) = (x.floor(), y.floor());
                let (a, b) = ((x - x0) as f32, (y - y0) as f32);
                let (i, j) = (x0 as i64, y0 as i64);
                let (i1, j1) = (i.saturating_add(1), j.saturating_add(1));
                // `x + (y − x) a`: exact where neighbours are equal (a constant texture samples
                // as its texel value).
                let lerp = |x: Color, y: Color, a: f32| x + (y - x) * a;
                let top = lerp(texel(i, j), texel(i1, j), a);
                let bottom = lerp(texel(i, j1), texel(i1, j1), a);
                lerp(top, bottom, b)
            }
        }
    }
}

/// Texel index `i` wrapped onto an edge of `n > 0` texels (module docs).
#[inline]
fn wrap(i: i64, n: i64, mode: Wrap) -> i64 {
    match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n {
                m
            } else {
                2 * n - 1 - m
            }
        }
    }
}

#[cfg(test)]
mod tests_textures;
