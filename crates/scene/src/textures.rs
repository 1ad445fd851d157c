//! Textures as scene data: decoded images ([`Texture`], shared by every material that uses
//! them through [`Scene::textures`](crate::Scene::textures)) and how a material samples one
//! ([`TextureRef`]: sampler, texture coordinate set, `KHR_texture_transform`).
//!
//! Images are PNG or JPEG, decoded with the `image` crate under [`image::Limits`] (edge and
//! allocation limits checked from the header, before the pixels are decoded), kept as 8-bit
//! sRGB RGB texels (alpha dropped: alpha modes are not modelled). They stay 8-bit rather than
//! linear f32, because a texture then takes the memory of its pixels (3 bytes a texel, not 12),
//! and the renderer's 256-entry table makes the sRGB decoding of a texel exact and one load.
//! Sampling (wrap modes, filters) is the renderer's.

use std::io::Cursor;

/// Largest width or height of a texture image, in texels.
pub const MAX_TEXTURE_EDGE: u32 = 16384;

/// Largest allocation the image decoder may make for one texture, in bytes.
pub const MAX_TEXTURE_ALLOC: u64 = 512 << 20;

/// Largest encoded image file read, in bytes.
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// A decoded image: `width × height` texels, row by row from the top (glTF's texture
/// coordinate origin (0, 0) is the upper left corner of the first row), 3 sRGB-encoded bytes
/// (R, G, B) each.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Where the image came from (file or URI, or `image N`), for messages.
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// `3 × width × height` bytes.
    pub srgb: Vec<u8>,
}

/// How texture coordinates outside 0..1 are mapped (glTF sampler `wrapS`/`wrapT`, the OpenGL
/// modes of the same names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    #[default]
    Repeat,
    ClampToEdge,
    MirroredRepeat,
}

/// How a texel value is reconstructed between texel centres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Filter {
    /// Bilinear interpolation of the four nearest texels (the default).
    #[default]
    Linear,
    /// The texel under the point (a sampler whose `magFilter` is `NEAREST`).
    Nearest,
}

/// A material's use of a texture: which image, how it is sampled, which texture coordinates
/// (the mesh's [`Mesh::uvs`](crate::Mesh::uvs) hold that set) and their affine transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into [`Scene::textures`](crate::Scene::textures).
    pub texture: u32,
    /// The texture coordinate set (glTF `TEXCOORD_n`; the transform's override applied).
    pub tex_coord: u32,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    pub filter: Filter,
    /// `[a, b, c, d, e, f]`: the coordinates sampled are `(a u + b v + c, d u + e v + f)`.
    pub transform: [f32; 6],
}

/// The identity [`TextureRef::transform`].
pub const IDENTITY_TRANSFORM: [f32; 6] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

/// The transform of `KHR_texture_transform`: `translation × rotation × scale`. The rotation is
/// counter-clockwise in texture space by `rotation` radians, `u' = cos r u + sin r v`,
/// `v' = −sin r u + cos r v`: the reading under which the extension's own example ("offset
/// [0, 1], rotation π/2, scale 0.5: the lower left quadrant, rotated clockwise 90°") maps 0..1
/// into 0..1, as the Khronos TextureTransformTest sample and three.js do.
pub fn texture_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> [f32; 6] {
    let (s, c) = rotation.sin_cos();
    [
        c * scale[0],
        s * scale[1],
        offset[0],
        -s * scale[0],
        c * scale[1],
        offset[1],
    ]
}

/// Decodes a PNG or JPEG image to 8-bit sRGB RGB texels, with the size limits above checked
/// before any pixel is decoded; the error says what is wrong.
pub fn decode_image(bytes: &[u8], name: &str) -> Result<Texture, String> {
    use image_textures::{ImageFormat, ImageReader, Limits};
    let mut reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read the image: {e}"))?;
    match reader.format() {
        Some(ImageFormat::Png | ImageFormat::Jpeg) => {}
        Some(f) => return Err(format!("{f:?} images are not supported (PNG and JPEG are)")),
        None => return Err("not a PNG or JPEG image".to_owned()),
    }
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_EDGE);
    limits.max_image_height = Some(MAX_TEXTURE_EDGE);
    limits.max_alloc = Some(MAX_TEXTURE_ALLOC);
    reader.limits(limits);
    let image = reader
        .decode()
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    let (width, height) = (image.width(), image.height());
    if width == 0 || height == 0 {
        return Err("the image has no texels".to_owned());
    }
    let srgb = image.into_rgb8().into_raw();
    Ok(Texture {
        name: name.to_owned(),
        width,
        height,
        srgb,
    })
}
