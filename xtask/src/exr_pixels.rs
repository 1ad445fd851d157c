//! `cargo xtask exr-pixels FILE.exr`: an OpenEXR image's pixels in a canonical byte stream, so
//! that two EXRs written differently (header attributes, compression, chunk order) compare equal
//! exactly when their windows, channels and sample bits are equal.
//!
//! The render farm's test and `scripts/slurm/farm-table.sh` pipe it into `cmp` and `sha256sum`
//! to prove that a frame assembled from tiles is the one-machine render. The stream is one text
//! line, `exr-pixels display=X,Y,W,H` and per layer `data=X,Y,W,H channels=NAME:TYPE,...`, then
//! each layer's channels in the file's order, each channel's samples row by row as little-endian
//! bits (f16, f32 or u32): the same bits give the same stream, `-0.0` and `0.0` differ, as do two
//! NaNs of different payloads.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result};
use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The EXR file to dump to standard output.
    file: PathBuf,
}

pub fn run(args: &Args) -> Result<()> {
    let bytes = canonical(&args.file)?;
    let mut out = std::io::stdout().lock();
    out.write_all(&bytes)
        .and_then(|()| out.flush())
        .context("writing the pixels to standard output")
}

/// The canonical stream of `path` (see the module doc).
pub fn canonical(path: &std::path::Path) -> Result<Vec<u8>> {
    let image = read_all_flat_layers_from_file(path)
        .with_context(|| format!("{}: cannot read it as OpenEXR", path.display()))?;
    let d = image.attributes.display_window;
    let mut head = format!(
        "exr-pixels display={},{},{},{}",
        d.position.x(),
        d.position.y(),
        d.size.x(),
        d.size.y()
    );
    let mut body = Vec::new();
    for layer in &image.layer_data {
        let p = layer.attributes.layer_position;
        let channels: Vec<String> = layer
            .channel_data
            .list
            .iter()
            .map(|c| {
                let ty = match c.sample_data {
                    FlatSamples::F16(_) => "f16",
                    FlatSamples::F32(_) => "f32",
                    FlatSamples::U32(_) => "u32",
                };
                format!("{}:{ty}", c.name)
            })
            .collect();
        head += &format!(
            " data={},{},{},{} channels={}",
            p.x(),
            p.y(),
            layer.size.x(),
            layer.size.y(),
            channels.join(",")
        );
        for c in &layer.channel_data.list {
            match &c.sample_data {
                FlatSamples::F16(v) => v
                    .iter()
                    .for_each(|s| body.extend(s.to_bits().to_le_bytes())),
                FlatSamples::F32(v) => v
                    .iter()
                    .for_each(|s| body.extend(s.to_bits().to_le_bytes())),
                FlatSamples::U32(v) => v.iter().for_each(|s| body.extend(s.to_le_bytes())),
            }
        }
    }
    head.push('\n');
    let mut bytes = head.into_bytes();
    bytes.extend(body);
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};

    fn write(path: &std::path::Path, value: impl Fn(usize, usize) -> f32 + Sync) {
        let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
            let v = value(p.x(), p.y());
            (v, v * 2.0, v * 3.0)
        });
        Image::from_channels((3, 2), channels)
            .write()
            .to_file(path)
            .unwrap();
    }

    #[test]
    fn same_pixels_same_stream_and_one_bit_changes_it() {
        let dir = std::env::temp_dir().join(format!("xtask-exr-pixels-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b, c) = (dir.join("a.exr"), dir.join("b.exr"), dir.join("c.exr"));
        write(&a, |x, y| (x + 3 * y) as f32 * 0.25);
        write(&b, |x, y| (x + 3 * y) as f32 * 0.25);
        write(&c, |x, y| {
            let v = (x + 3 * y) as f32 * 0.25;
            if (x, y) == (2, 1) {
                f32::from_bits(v.to_bits() + 1)
            } else {
                v
            }
        });
        let (sa, sb, sc) = (
            canonical(&a).unwrap(),
            canonical(&b).unwrap(),
            canonical(&c).unwrap(),
        );
        let head = String::from_utf8_lossy(&sa[..sa.iter().position(|&x| x == b'\n').unwrap()])
            .into_owned();
        assert_eq!(
            head,
            "exr-pixels display=0,0,3,2 data=0,0,3,2 channels=B:f32,G:f32,R:f32"
        );
        assert_eq!(sa.len(), head.len() + 1 + 3 * 6 * 4);
        assert_eq!(sa, sb);
        assert_ne!(sa, sc);
        let err = canonical(&dir.join("missing.exr")).unwrap_err();
        assert!(format!("{err:#}").contains("missing.exr"), "{err:#}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
