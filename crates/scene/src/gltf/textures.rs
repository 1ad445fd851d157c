//! glTF base-colour textures: the image (a GLB buffer view, a `data:` URI, or an external file
//! resolved inside the model's folder like buffers), decoded once per image however many
//! materials use it; the sampler (glTF 2.0 spec, section 5.26 "Sampler": `wrapS`/`wrapT`,
//! `magFilter`); the `texCoord` set and `KHR_texture_transform`. A texture that cannot be used
//! is a warning naming it and its material, and the material keeps its constant colour.

use super::buffers::decode_data_uri;
use super::Loader;
use crate::files;
use crate::{
    decode_image, texture_transform, Filter, TextureRef, Wrap, IDENTITY_TRANSFORM,
    MAX_IMAGE_FILE_BYTES,
};
use ::gltf::texture::{MagFilter, WrappingMode};

impl<'a> Loader<'a> {
    /// The texture reference of a material's `baseColorTexture`, or `None` (with a warning
    /// naming the image and the material) when its image cannot be read or decoded.
    pub(super) fn base_color_texture(
        &mut self,
        material: &::gltf::Material<'_>,
        info: &::gltf::texture::Info<'_>,
    ) -> Option<TextureRef> {
        let texture = info.texture();
        let image = texture.source();
        let texture_index = match self.images.get(&image.index()) {
            Some(&done) => done,
            None => {
                let decoded = self.decode(&image);
                let done = match decoded {
                    Ok(t) => {
                        self.scene.textures.push(t);
                        Ok(self.scene.textures.len() as u32 - 1)
                    }
                    Err(reason) => Err(reason),
                };
                let slot = done.as_ref().ok().copied();
                if let Err((what, reason)) = done {
                    let name = material
                        .index()
                        .map_or("(default)".to_owned(), |i| i.to_string());
                    let m = format!(
                        "the base colour texture of material {name} ({what}) is not used \
                         ({reason}): the material's constant colour is used"
                    );
                    self.warn(&m);
                }
                self.images.insert(image.index(), slot);
                slot
            }
        }?;
        let sampler = texture.sampler();
        let wrap = |w: WrappingMode| match w {
            WrappingMode::Repeat => Wrap::Repeat,
            WrappingMode::ClampToEdge => Wrap::ClampToEdge,
            WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        };
        let filter = match sampler.mag_filter() {
            Some(MagFilter::Nearest) => Filter::Nearest,
            _ => Filter::Linear,
        };
        let (tex_coord, transform) = match info.texture_transform() {
            Some(t) => {
                let finite = |x: f32| if x.is_finite() { x } else { 0.0 };
                let [ox, oy] = t.offset().map(finite);
                let [sx, sy] = t.scale();
                let scale = [sx, sy].map(|s| if s.is_finite() { s } else { 1.0 });
                let m = texture_transform([ox, oy], finite(t.rotation()), scale);
                (t.tex_coord().unwrap_or(info.tex_coord()), m)
            }
            None => (info.tex_coord(), IDENTITY_TRANSFORM),
        };
        Some(TextureRef {
            texture: texture_index,
            tex_coord,
            wrap_s: wrap(sampler.wrap_s()),
            wrap_t: wrap(sampler.wrap_t()),
            filter,
            transform,
        })
    }

    /// Reads and decodes an image; on failure, what it is (`image 0 (buffer view 3)`, its URI)
    /// and why.
    fn decode(&mut self, image: &::gltf::Image<'_>) -> Result<crate::Texture, (String, String)> {
        let element = format!("image {}", image.index());
        match image.source() {
            ::gltf::image::Source::View { view, .. } => {
                let what = format!("{element} (buffer view {})", view.index());
                let fail = |e: crate::LoadError| (what.clone(), e.to_string());
                self.load_view(&view, &what).map_err(fail)?;
                let bytes = self.view_slice(&view).map_err(fail)?;
                decode_image(bytes, &what).map_err(|m| (what.clone(), m))
            }
            ::gltf::image::Source::Uri { uri, .. } => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let what = format!("{element} (data: URI)");
                    let bytes = decode_data_uri(rest).map_err(|m| (what.clone(), m))?;
                    decode_image(&bytes, &what).map_err(|m| (what.clone(), m))
                } else {
                    let what = format!("{element} {uri:?}");
                    let file = self
                        .external(uri, &element)
                        .map_err(|e| (what.clone(), e.to_string()))?;
                    let bytes = files::read_regular(&file, None, MAX_IMAGE_FILE_BYTES)
                        .map_err(|m| (what.clone(), m))?;
                    decode_image(&bytes, uri).map_err(|m| (what.clone(), m))
                }
            }
        }
    }
}
