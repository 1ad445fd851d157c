//! MTL `map_Kd`: the diffuse colour map of a material, an image file named relative to the
//! material library's folder and confined to the model's folder as libraries are, decoded once
//! however many materials name it; and the `vt` texture coordinates of the faces that use it,
//! flipped to glTF's convention (OBJ's `v` runs up from the bottom of the image, glTF's down
//! from the top).

use crate::files;
use crate::{
    decode_image, Filter, Scene, TextureRef, Wrap, IDENTITY_TRANSFORM, MAX_IMAGE_FILE_BYTES,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Images already decoded (by their reference relative to the model), or why they could not be.
#[derive(Debug, Default)]
pub(super) struct Maps {
    done: HashMap<PathBuf, Option<u32>>,
}

/// The file name of a `map_Kd` statement: the text after any options (`-s 1 1 1 -bm 2 file`),
/// taken as its last word when it starts with an option.
fn file_name(map: &str) -> &str {
    let map = map.trim();
    if map.starts_with('-') {
        map.split_whitespace().last().unwrap_or(map)
    } else {
        map
    }
}

/// The reference of `map` relative to the model's folder: beside the library that defines the
/// material (`library`'s folder), or the model's folder when that is unknown.
fn reference(library: Option<&Path>, map: &str) -> PathBuf {
    let name = Path::new(file_name(map));
    match library.and_then(Path::parent) {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(name),
        _ => name.to_path_buf(),
    }
}

impl Maps {
    /// The texture of material `material`'s `map_Kd` `map`, decoded on first use; `None`, with a
    /// warning naming the file and the material, when it cannot be read or decoded.
    pub(super) fn texture(
        &mut self,
        scene: &mut Scene,
        warnings: &mut Vec<String>,
        images: &super::ReadMap<'_>,
        library: Option<&Path>,
        material: &str,
        map: &str,
    ) -> Option<TextureRef> {
        let key = reference(library, map);
        let index = match self.done.get(&key) {
            Some(&done) => done,
            None => {
                let name = file_name(map);
                let decoded = images(library, Path::new(name))
                    .and_then(|bytes| decode_image(&bytes, &key.display().to_string()));
                let done = match decoded {
                    Ok(t) => {
                        scene.textures.push(t);
                        Some(scene.textures.len() as u32 - 1)
                    }
                    Err(reason) => {
                        let m = format!(
                            "texture map_Kd {name:?} of material {material:?} not used ({reason}): \
                             the material's constant colour is used"
                        );
                        if !warnings.contains(&m) {
                            warnings.push(m);
                        }
                        None
                    }
                };
                self.done.insert(key, done);
                done
            }
        }?;
        Some(TextureRef {
            texture: index,
            tex_coord: 0,
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            filter: Filter::Linear,
            transform: IDENTITY_TRANSFORM,
        })
    }
}

/// The texture coordinates of a tobj mesh, one `(u, 1 − v)` per position (non-finite ones 0),
/// or `None` (with a warning) when its faces have none.
pub(super) fn uvs(
    m: &tobj::Mesh,
    positions: usize,
    warnings: &mut Vec<String>,
) -> Option<Vec<[f32; 2]>> {
    if m.texcoords.len() != 2 * positions {
        let w = "faces of a material with map_Kd without texture coordinates (`vt`) use its \
                 constant colour"
            .to_owned();
        if !warnings.contains(&w) {
            warnings.push(w);
        }
        return None;
    }
    let finite = |x: f32| if x.is_finite() { x } else { 0.0 };
    Some(
        m.texcoords
            .chunks_exact(2)
            .map(|c| [finite(c[0]), finite(1.0 - c[1])])
            .collect(),
    )
}

/// Reads the image `map` of a material of `library` (both as the files write them), resolved
/// inside the model's folder `dir` unless `allow_outside`.
pub(super) fn read_map(
    dir: &Path,
    library: Option<&Path>,
    map: &Path,
    allow_outside: bool,
) -> Result<Vec<u8>, String> {
    let reference = reference(library, &map.to_string_lossy());
    match files::resolve(dir, &reference, allow_outside) {
        Err(files::Outside) => Err(format!(
            "{} is outside the model's folder: not read (URIs outside the folder are not allowed)",
            reference.display()
        )),
        Ok(full) => files::read_regular(&full, None, MAX_IMAGE_FILE_BYTES),
    }
}
