//! Image output: 8-bit PNG (sRGB or linear) and 32-bit float OpenEXR, chosen by extension.
//!
//! A film of a window of the image (a crop, a tile) goes to OpenEXR as pbrt writes partial
//! images: the display window is the whole image, the data window the film's pixels (OpenEXR's
//! region of interest), so that `render assemble` can put tiles back in place. To PNG it is the
//! window's pixels alone.
//!
//! Every EXR carries the render's identity in the string attribute [`IDENTITY`] (see
//! `crate::identity`), so that `render assemble` can refuse tiles of different frames or renders.

use anyhow::{bail, Result};
use image::codecs::png::PngEncoder;
use image::ImageEncoder;
use shade::{Aovs, Film, Window};
use std::io::{Seek, Write};
use std::path::Path;

/// The OpenEXR header attribute (a string) holding what determines the pixels of a render.
pub const IDENTITY: &str = "sahara.render";

/// The image formats `render` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit RGB PNG.
    Png,
    /// Linear 32-bit float RGB OpenEXR.
    Exr,
}

impl Format {
    /// The format's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Png => "PNG",
            Format::Exr => "OpenEXR",
        }
    }

    /// The format of `path` by its extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            Some(other) => bail!(
                "{}: cannot write '.{other}' images (expected .png or .exr)",
                path.display()
            ),
            None => bail!(
                "{}: no file extension to choose the image format (expected .png or .exr)",
                path.display()
            ),
        }
    }
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value, clamped to `[0, 1]`.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// A value in `[0, 1]` (clamped; NaN becomes 0) to 8 bits, rounded as the peers round.
pub fn to_u8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// The film as 8-bit RGB rows: sRGB-encoded, or the linear values as they are (`linear`).
pub fn to_rgb8(film: &Film, linear: bool) -> Vec<u8> {
    let mut out = Vec::with_capacity(film.pixels().len() * 3);
    for p in film.pixels() {
        for c in p.to_array() {
            out.push(if linear {
                to_u8(c)
            } else {
                to_u8(linear_to_srgb(c))
            });
        }
    }
    out
}

/// Where a film lies: the size of the whole image and the window of it the film holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Placement {
    pub image: (u32, u32),
    pub window: Window,
}

impl Placement {
    /// A film that is the whole `width x height` image.
    pub fn full(width: u32, height: u32) -> Placement {
        Placement {
            image: (width, height),
            window: Window::full(width, height),
        }
    }
}

/// [`write`] with the AOV channels of `aovs` (the same window as `film`) beside `R`, `G`, `B`
/// in the EXR layer (see [`crate::exr_aov`]); without AOVs, exactly [`write`]. A PNG cannot
/// hold them: an error that says to use `.exr`.
pub fn write_with_aovs<W: Write + Seek>(
    film: &Film,
    aovs: &Aovs,
    at: &Placement,
    out: &mut W,
    format: Format,
    linear_png: bool,
    identity: Option<&str>,
) -> Result<()> {
    if aovs.set().is_empty() {
        return write(film, at, out, format, linear_png, identity);
    }
    if format == Format::Png {
        bail!(
            "AOV channels ({}) need an OpenEXR output: use .exr",
            aovs.set()
        );
    }
    if (aovs.width(), aovs.height()) != (film.width(), film.height()) {
        bail!(
            "AOVs of {}x{} pixels for a {}x{} film",
            aovs.width(),
            aovs.height(),
            film.width(),
            film.height()
        );
    }
    use exr::prelude::{Encoding, Image, Layer, WritableImage};
    let (image, attributes) = exr_attributes(at, identity)?;
    let size = (film.width() as usize, film.height() as usize);
    let channels = crate::exr_aov::channels(film, aovs);
    let layer = Layer::new(size, attributes, Encoding::default(), channels);
    Image::new(image, layer)
        .write()
        .to_buffered(out)
        .map_err(anyhow::Error::from)
}

/// The image attributes (display window: the whole image) and layer attributes (position:
/// the window's corner; the identity) of an EXR of a film at `at`.
fn exr_attributes(
    at: &Placement,
    identity: Option<&str>,
) -> Result<(exr::prelude::ImageAttributes, exr::prelude::LayerAttributes)> {
    use exr::prelude::{
        AttributeValue, ImageAttributes, IntegerBounds, LayerAttributes, Text, Vec2,
    };
    let (iw, ih) = at.image;
    let display = IntegerBounds::new(Vec2(0, 0), Vec2(iw as usize, ih as usize));
    let position = Vec2(at.window.x0 as i32, at.window.y0 as i32);
    let mut attributes = LayerAttributes::default().with_position(position);
    if let Some(id) = identity {
        let Some(text) = Text::new_or_none(id) else {
            bail!("the identity {id:?} is not Latin-1 text");
        };
        attributes
            .other
            .insert(Text::from(IDENTITY), AttributeValue::Text(text));
    }
    Ok((ImageAttributes::new(display), attributes))
}

/// Encodes `film`, the pixels of `at.window` of the image, in `format` into `out` (a file being
/// written atomically, in `render`); `linear_png` skips the sRGB curve for PNG. To EXR,
/// `identity` (if any) goes into the [`IDENTITY`] attribute; it must be Latin-1.
pub fn write<W: Write + Seek>(
    film: &Film,
    at: &Placement,
    out: &mut W,
    format: Format,
    linear_png: bool,
    identity: Option<&str>,
) -> Result<()> {
    if (film.width(), film.height()) != (at.window.width(), at.window.height()) {
        bail!(
            "a {}x{} film is not the window {}",
            film.width(),
            film.height(),
            at.window
        );
    }
    match format {
        Format::Png => {
            let buf = to_rgb8(film, linear_png);
            PngEncoder::new(out)
                .write_image(
                    &buf,
                    film.width(),
                    film.height(),
                    image::ExtendedColorType::Rgb8,
                )
                .map_err(anyhow::Error::from)
        }
        Format::Exr => {
            use exr::prelude::{Encoding, Image, Layer, SpecificChannels, Vec2, WritableImage};
            let w = film.width() as usize;
            let px = film.pixels();
            let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
                let p = px[y * w + x];
                (p.x, p.y, p.z)
            });
            let (image, attributes) = exr_attributes(at, identity)?;
            let size = (w, film.height() as usize);
            let layer = Layer::new(size, attributes, Encoding::default(), channels);
            Image::new(image, layer)
                .write()
                .to_buffered(out)
                .map_err(anyhow::Error::from)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(
            Format::from_path(Path::new("a/b.png")).unwrap(),
            Format::Png
        );
        assert_eq!(Format::from_path(Path::new("B.EXR")).unwrap(), Format::Exr);
        let e = Format::from_path(Path::new("x.jpg"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(".jpg") && e.contains(".png"), "{e}");
        assert!(Format::from_path(Path::new("noext")).is_err());
    }

    #[test]
    fn srgb_curve_and_rounding() {
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        assert_eq!(linear_to_srgb(7.0), linear_to_srgb(1.0));
        assert_eq!(to_u8(linear_to_srgb(1.0)), 255);
        assert_eq!(linear_to_srgb(-1.0), 0.0);
        // Linear 0.5 is sRGB 0.7354; the toe is linear.
        assert!((linear_to_srgb(0.5) - 0.735_357).abs() < 1e-5);
        assert!((linear_to_srgb(0.002) - 0.025_84).abs() < 1e-6);
        assert_eq!(to_u8(0.5), 128);
        assert_eq!(to_u8(1.0 / 255.0 * 0.49), 0);
        assert_eq!(to_u8(f32::NAN), 0);
        assert_eq!(to_u8(2.0), 255);
    }
}
