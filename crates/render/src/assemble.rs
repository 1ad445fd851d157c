//! `render assemble`: the tiles of a frame rendered in pieces (`render --tiles N --tile I`,
//! `--crop`, `--pixel-bounds` to `.exr`) put back into the whole image, byte for byte the
//! image one `render` of the whole frame writes.
//!
//! Each tile is an OpenEXR file whose display window is the whole image and whose data window
//! is the tile (OpenEXR's region of interest, as pbrt writes partial images). The tiles must
//! share the display window and the channels (`R`, `G`, `B` and the same AOV channels of
//! `render --aov`, kept with their types: see [`crate::exr_aov`]), must not overlap, and must
//! cover the image;
//! otherwise the command lists what is wrong (the overlapping or the missing pixel ranges),
//! exits with status 2 and writes nothing. With `--stats OUT.json` it also sums the tiles'
//! statistics documents, found beside each tile: `TILE.exr`'s is `TILE.json` ([`stats_path`]).
//!
//! The tiles must also share their identity, the [`IDENTITY`] header attribute `render` writes
//! (what decides the pixels: scene, frame, size, spp, depth, precision), so that same-size
//! tiles of different frames or scenes are refused; tiles without it (EXRs from elsewhere)
//! assemble only if none has it.

use crate::cli::{MAX_PIXELS, MAX_SIZE};
use crate::output::{Format, Placement, IDENTITY};
use crate::Failure;
use anyhow::anyhow;
use clap::Parser;
use serde_json::{Map, Value};
use shade::{AovSet, Aovs, Film, Window};
use std::path::{Path, PathBuf};

/// Put the EXR tiles of a frame back together into the whole image.
#[derive(Debug, Parser)]
#[command(
    name = "render assemble",
    version,
    long_about = "Put the EXR tiles of a frame (render --tiles N --tile I, --crop or \
                  --pixel-bounds, written to .exr) back together into the whole image. The \
                  tiles must share the display window, channels and render identity (the \
                  sahara.render attribute: scene, frame, size, spp, depth, precision; tiles \
                  without it only if none has it), must not overlap and must cover the frame; otherwise the missing or overlapping pixel ranges are listed \
                  (exit status 2) and nothing is written. The result equals a render of the \
                  whole frame byte for byte."
)]
pub struct AssembleArgs {
    /// The whole image: .exr (linear 32-bit float) or .png (8-bit sRGB).
    #[arg(short, long, value_name = "OUT.exr|OUT.png")]
    pub output: PathBuf,
    /// Also sum the tiles' statistics into this file: each TILE.exr's statistics are read from
    /// TILE.json beside it (as `render --tiles N --tile I -o TILE.exr --stats TILE.json`
    /// writes them); counts are summed, times given as sum and maximum.
    #[arg(long, value_name = "OUT.json")]
    pub stats: Option<PathBuf>,
    /// Write linear values to PNG, without the sRGB curve.
    #[arg(long)]
    pub linear_png: bool,
    /// No summary.
    #[arg(short, long)]
    pub quiet: bool,
    /// The tiles, in any order.
    #[arg(required = true, value_name = "TILE.exr")]
    pub tiles: Vec<PathBuf>,
}

/// The statistics document of `tile`: its name with the extension `.json`.
pub fn stats_path(tile: &Path) -> PathBuf {
    tile.with_extension("json")
}

/// The channels `render` writes: what assemble puts together (in OpenEXR's sorted order).
const CHANNELS: [&str; 3] = ["B", "G", "R"];

/// What a tile's header says.
#[derive(Clone, Debug, PartialEq)]
struct TileHeader {
    path: PathBuf,
    /// The display window's size (its corner must be the origin).
    image: (u32, u32),
    /// The data window.
    window: Window,
    /// Channel names and sample types.
    channels: Vec<(String, String)>,
    /// The render's identity ([`IDENTITY`]), if the file has one.
    identity: Option<String>,
}

fn input(msg: String) -> Failure {
    Failure::Input(anyhow!(msg))
}

/// Reads and checks one tile's header: one flat layer inside its display window.
fn read_header(path: &Path) -> Result<TileHeader, Failure> {
    let shown = path.display();
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| {
        input(format!(
            "{shown}: not a readable OpenEXR tile ({e}); expected the .exr of `render \
             --tiles N --tile I`"
        ))
    })?;
    let [h] = meta.headers.as_slice() else {
        return Err(input(format!(
            "{shown}: {} layers; a tile has one",
            meta.headers.len()
        )));
    };
    if h.deep {
        return Err(input(format!(
            "{shown}: deep data; a tile holds flat pixels"
        )));
    }
    let display = h.shared_attributes.display_window;
    if display.position.x() != 0 || display.position.y() != 0 {
        return Err(input(format!(
            "{shown}: the display window starts at ({}, {}), not at the origin",
            display.position.x(),
            display.position.y()
        )));
    }
    let (iw, ih) = (display.size.x(), display.size.y());
    // The limits `render` applies to the images it makes, checked before the gap search walks
    // the rows or the whole film is allocated.
    if iw as u64 > u64::from(MAX_SIZE) || ih as u64 > u64::from(MAX_SIZE) {
        return Err(input(format!(
            "{shown}: the {iw}x{ih} display window exceeds {MAX_SIZE} pixels per edge, the \
             largest image render makes"
        )));
    }
    if iw as u64 * ih as u64 > MAX_PIXELS {
        return Err(input(format!(
            "{shown}: the {iw}x{ih} display window is {} pixels, more than the {MAX_PIXELS} \
             render accepts",
            iw as u64 * ih as u64
        )));
    }
    let pos = h.own_attributes.layer_position;
    let size = h.layer_size;
    let fits = pos.x() >= 0
        && pos.y() >= 0
        && pos.x() as usize + size.x() <= iw
        && pos.y() as usize + size.y() <= ih
        && size.x() > 0
        && size.y() > 0;
    if !fits {
        return Err(input(format!(
            "{shown}: the data window ({}, {}) + {}x{} is not inside the {iw}x{ih} display \
             window",
            pos.x(),
            pos.y(),
            size.x(),
            size.y()
        )));
    }
    let (x0, y0) = (pos.x() as u32, pos.y() as u32);
    let key = exr::prelude::Text::from(IDENTITY);
    let identity = match h
        .own_attributes
        .other
        .get(&key)
        .or_else(|| h.shared_attributes.other.get(&key))
    {
        None => None,
        Some(exr::prelude::AttributeValue::Text(t)) => Some(t.to_string()),
        Some(other) => {
            return Err(input(format!(
                "{shown}: the {IDENTITY} attribute is not text ({other:?})"
            )))
        }
    };
    Ok(TileHeader {
        path: path.to_path_buf(),
        image: (iw as u32, ih as u32),
        window: Window {
            x0,
            x1: x0 + size.x() as u32,
            y0,
            y1: y0 + size.y() as u32,
        },
        channels: h
            .channels
            .list
            .iter()
            .map(|c| (c.name.to_string(), format!("{:?}", c.sample_type)))
            .collect(),
        identity,
    })
}

fn channel_names(c: &[(String, String)]) -> String {
    c.iter()
        .map(|(n, t)| format!("{n} ({t})"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The tiles' common display window size and AOVs; an error naming the first tile that
/// differs from the first in its display window, its channels or its identity (the
/// [`IDENTITY`] attribute, or its absence), or channels other than `render`'s.
fn check_alike(tiles: &[TileHeader]) -> Result<((u32, u32), AovSet), Failure> {
    let first = &tiles[0];
    let shown = |id: &Option<String>| match id {
        Some(s) => format!("{IDENTITY} \"{s}\""),
        None => format!("no {IDENTITY} attribute"),
    };
    for t in &tiles[1..] {
        if t.image != first.image {
            return Err(input(format!(
                "{}: display window {}x{}, but {} has {}x{}: tiles of different images",
                t.path.display(),
                t.image.0,
                t.image.1,
                first.path.display(),
                first.image.0,
                first.image.1
            )));
        }
        if t.channels != first.channels {
            return Err(input(format!(
                "{}: channels {}, but {} has {}",
                t.path.display(),
                channel_names(&t.channels),
                first.path.display(),
                channel_names(&first.channels)
            )));
        }
    }
    // After the sizes and channels, which name the difference more plainly when they differ.
    for t in &tiles[1..] {
        if t.identity != first.identity {
            return Err(input(format!(
                "{}: {}, but {} has {}: tiles of different frames or renders",
                t.path.display(),
                shown(&t.identity),
                first.path.display(),
                shown(&first.identity)
            )));
        }
    }
    let want: Vec<(String, String)> = CHANNELS
        .iter()
        .map(|n| (n.to_string(), "F32".to_string()))
        .collect();
    let rgb: Vec<(String, String)> = first
        .channels
        .iter()
        .filter(|(n, _)| CHANNELS.contains(&n.as_str()))
        .cloned()
        .collect();
    if rgb != want {
        return Err(input(format!(
            "{}: channels {}; expected those render writes, {} (and the AOV channels of --aov)",
            first.path.display(),
            channel_names(&first.channels),
            channel_names(&want)
        )));
    }
    let aovs = crate::exr_aov::aov_set(&first.channels)
        .map_err(|e| input(format!("{}: {e}", first.path.display())))?;
    Ok((first.image, aovs))
}

/// Every pair of tiles that share pixels, with the pixels they share.
fn overlaps(tiles: &[TileHeader]) -> Vec<String> {
    let mut found = Vec::new();
    for (i, a) in tiles.iter().enumerate() {
        for b in &tiles[i + 1..] {
            let both = a.window.intersection(&b.window);
            if !both.is_empty() {
                found.push(format!(
                    "{} and {} overlap in pixels {both}",
                    a.path.display(),
                    b.path.display()
                ));
            }
        }
    }
    found
}

/// The pixels of a `width x height` image outside every window, as rectangles (rows with the
/// same uncovered columns merged).
pub fn missing(windows: &[Window], (width, height): (u32, u32)) -> Vec<Window> {
    let mut done: Vec<Window> = Vec::new();
    let mut open: Vec<Window> = Vec::new();
    for y in 0..height {
        let mut spans: Vec<(u32, u32)> = windows
            .iter()
            .filter(|w| (w.y0..w.y1).contains(&y))
            .map(|w| (w.x0, w.x1))
            .collect();
        spans.sort_unstable();
        let mut gaps = Vec::new();
        let mut x = 0;
        for (x0, x1) in spans {
            if x0 > x {
                gaps.push((x, x0));
            }
            x = x.max(x1);
        }
        if x < width {
            gaps.push((x, width));
        }
        // Extend the rectangles open on the row above whose columns are this row's gaps.
        let mut next = Vec::new();
        for r in open.drain(..) {
            if let Some(at) = gaps.iter().position(|&(a, b)| (a, b) == (r.x0, r.x1)) {
                gaps.remove(at);
                next.push(Window { y1: y + 1, ..r });
            } else {
                done.push(r);
            }
        }
        next.extend(gaps.into_iter().map(|(x0, x1)| Window {
            x0,
            x1,
            y0: y,
            y1: y + 1,
        }));
        open = next;
    }
    done.extend(open);
    done.sort_by_key(|w| (w.y0, w.x0));
    done
}

/// A list of problems as one line, the first few in full.
fn listed(what: &str, items: &[String]) -> String {
    const SHOWN: usize = 8;
    let mut s = format!("{what}: {}", items[..items.len().min(SHOWN)].join("; "));
    if items.len() > SHOWN {
        s.push_str(&format!("; and {} more", items.len() - SHOWN));
    }
    s
}

/// Reads the R, G and B samples of `tile` into `pixels` (the whole image, `width` wide), and
/// its AOV channels into `aovs` (the whole image's).
fn read_pixels(
    tile: &TileHeader,
    pixels: &mut [glam::Vec3],
    aovs: &mut Aovs,
    width: u32,
) -> Result<(), Failure> {
    use exr::prelude::{read, FlatSamples, ReadChannels, ReadLayers};
    let shown = tile.path.display();
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .pedantic()
        .from_file(&tile.path)
        .map_err(|e| input(format!("{shown}: cannot read the tile's pixels ({e})")))?;
    let layer = &image.layer_data;
    let channel = |name: &str| {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .and_then(|c| match &c.sample_data {
                FlatSamples::F32(v) => Some(v),
                _ => None,
            })
            .ok_or_else(|| input(format!("{shown}: no 32-bit float channel {name}")))
    };
    let (r, g, b) = (channel("R")?, channel("G")?, channel("B")?);
    let w = &tile.window;
    let (tw, th) = (w.width() as usize, w.height() as usize);
    if r.len() != tw * th || g.len() != tw * th || b.len() != tw * th {
        return Err(input(format!(
            "{shown}: {} samples for a {tw}x{th} data window",
            r.len()
        )));
    }
    for y in 0..th {
        for x in 0..tw {
            let i = y * tw + x;
            let dst = (w.y0 as usize + y) * width as usize + w.x0 as usize + x;
            pixels[dst] = glam::Vec3::new(r[i], g[i], b[i]);
        }
    }
    let set = aovs.set();
    if !set.is_empty() {
        let list = &layer.channel_data.list;
        let part = crate::exr_aov::read(list, set, (tw as u32, th as u32))
            .map_err(|e| input(format!("{shown}: {e}")))?;
        aovs.paste(&part, w.x0, w.y0);
    }
    Ok(())
}

/// Whether a statistics key is a time (summed, and its maximum kept).
fn is_time(key: &str) -> bool {
    key == "seconds" || key.ends_with("_seconds")
}

/// Keys of the render section that describe the frame, the same in every tile (kept).
const SHAPE_KEYS: [&str; 4] = ["width", "height", "spp", "frame"];

/// Sums the values under `key` of the documents `docs` (tile name, value): objects key by
/// key, whole numbers summed, times as `{"sum", "max"}`; any other value must be the same in
/// every tile. `at` is the key's path for messages.
fn merge(at: &str, key: &str, docs: &[(&Path, &Value)]) -> Result<Value, String> {
    let (first_path, first) = docs[0];
    let differs = |p: &Path| {
        format!(
            "{}: {at} differs from {}'s: statistics of different renders",
            p.display(),
            first_path.display()
        )
    };
    match first {
        Value::Object(m) => {
            let mut out = Map::new();
            for (k, _) in m {
                if at == "render" && k == "window" {
                    continue;
                }
                let mut vals = Vec::with_capacity(docs.len());
                for &(p, d) in docs {
                    let v = d.get(k).ok_or_else(|| {
                        let dot = if at.is_empty() { "" } else { "." };
                        format!("{}: {at}{dot}{k} is missing", p.display())
                    })?;
                    vals.push((p, v));
                }
                let path = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                out.insert(k.clone(), merge(&path, k, &vals)?);
            }
            Ok(Value::Object(out))
        }
        Value::Number(_) if is_time(key) => {
            let mut sum = 0.0;
            let mut max = f64::NEG_INFINITY;
            for &(p, v) in docs {
                let t = v
                    .as_f64()
                    .ok_or_else(|| format!("{}: {at} is not a number", p.display()))?;
                sum += t;
                max = max.max(t);
            }
            Ok(serde_json::json!({ "sum": sum, "max": max }))
        }
        Value::Number(n)
            if n.is_u64() && at.starts_with("render.") && !SHAPE_KEYS.contains(&key) =>
        {
            let mut sum: u64 = 0;
            for &(p, v) in docs {
                let c = v
                    .as_u64()
                    .ok_or_else(|| format!("{}: {at} is not a count", p.display()))?;
                sum = sum
                    .checked_add(c)
                    .ok_or_else(|| format!("{at}: the sum overflows"))?;
            }
            Ok(Value::from(sum))
        }
        _ => {
            for &(p, v) in &docs[1..] {
                if v != first {
                    return Err(differs(p));
                }
            }
            Ok(first.clone())
        }
    }
}

/// The window a tile's statistics say were rendered: `render.window`, or the whole image.
fn stats_window(doc: &Value) -> Option<Window> {
    let r = doc.get("render")?;
    let num = |v: &Value, k: &str| v.get(k)?.as_u64().and_then(|n| u32::try_from(n).ok());
    match r.get("window") {
        Some(w) => Some(Window {
            x0: num(w, "x0")?,
            x1: num(w, "x1")?,
            y0: num(w, "y0")?,
            y1: num(w, "y1")?,
        }),
        None => Some(Window::full(num(r, "width")?, num(r, "height")?)),
    }
}

/// The statistics of the whole frame from the tiles' documents: `tiles` (their number), then
/// every section of the first tile's document, merged ([`merge`]): in `render`, counts
/// (rays, hits, traversal steps, intersection tests and any other whole number but the
/// frame's width, height, spp and number) summed; times everywhere (`seconds`,
/// `counting_seconds`, `build_seconds`) as `{"sum", "max"}`; everything else equal in all
/// tiles (else an error).
fn sum_stats(tiles: &[TileHeader]) -> Result<Value, Failure> {
    let mut docs = Vec::with_capacity(tiles.len());
    for t in tiles {
        let p = stats_path(&t.path);
        let text = std::fs::read_to_string(&p).map_err(|e| {
            input(format!(
                "{}: cannot read the statistics of {} ({e}); --stats reads each TILE.exr's \
                 from TILE.json beside it (render --stats TILE.json)",
                p.display(),
                t.path.display()
            ))
        })?;
        let doc: Value = serde_json::from_str(&text)
            .map_err(|e| input(format!("{}: not a statistics document ({e})", p.display())))?;
        if !doc.is_object() || doc.get("render").is_none() {
            return Err(input(format!(
                "{}: not a statistics document of render (no \"render\" section)",
                p.display()
            )));
        }
        match stats_window(&doc) {
            Some(w) if w == t.window => {}
            Some(w) => {
                return Err(input(format!(
                    "{}: the statistics of pixels {w}, but {} holds pixels {}",
                    p.display(),
                    t.path.display(),
                    t.window
                )))
            }
            None => {
                return Err(input(format!(
                    "{}: render.width, render.height or render.window is missing",
                    p.display()
                )))
            }
        }
        docs.push((p, doc));
    }
    let refs: Vec<(&Path, &Value)> = docs.iter().map(|(p, d)| (p.as_path(), d)).collect();
    let merged = merge("", "", &refs).map_err(input)?;
    let mut out = Map::new();
    out.insert("tiles".into(), Value::from(tiles.len()));
    if let Value::Object(m) = merged {
        out.extend(m);
    }
    Ok(Value::Object(out))
}

/// Runs `render assemble`.
pub fn run(args: &AssembleArgs) -> Result<(), Failure> {
    let format = Format::from_path(&args.output).map_err(Failure::Input)?;
    // Ctrl-C removes the temporary files and ends the process at once (nothing cooperative
    // runs here): the targets stay as they were.
    if let Err(e) = crate::interrupt::install() {
        if !args.quiet {
            eprintln!("warning: no Ctrl-C handler ({e}): an interrupt ends the process at once");
        }
    }
    let mut headers = Vec::with_capacity(args.tiles.len());
    for t in &args.tiles {
        headers.push(read_header(t)?);
    }
    let ((width, height), aov_set) = check_alike(&headers)?;
    if format == Format::Png && !aov_set.is_empty() {
        return Err(input(format!(
            "{}: the tiles hold AOV channels ({aov_set}), which a PNG cannot: use an .exr output",
            args.output.display()
        )));
    }
    // The whole image keeps the tiles' identity: it is the one-machine render byte for byte.
    let identity = headers[0].identity.clone();
    let overlapping = overlaps(&headers);
    if !overlapping.is_empty() {
        return Err(input(listed("tiles overlap", &overlapping)));
    }
    let windows: Vec<Window> = headers.iter().map(|h| h.window).collect();
    let gaps = missing(&windows, (width, height));
    if !gaps.is_empty() {
        let items: Vec<String> = gaps.iter().map(|w| format!("pixels {w}")).collect();
        return Err(input(listed(
            &format!(
                "the tiles do not cover the {width}x{height} image; missing ({} range{})",
                gaps.len(),
                if gaps.len() == 1 { "" } else { "s" }
            ),
            &items,
        )));
    }
    let stats = args
        .stats
        .as_ref()
        .map(|_| sum_stats(&headers))
        .transpose()?;
    let mut pixels = vec![glam::Vec3::ZERO; width as usize * height as usize];
    let mut aovs = Aovs::new(aov_set, width, height);
    for h in &headers {
        read_pixels(h, &mut pixels, &mut aovs, width)?;
    }
    let film = Film::from_pixels(width, height, pixels)
        .ok_or_else(|| Failure::Other(anyhow!("the assembled film has the wrong size")))?;
    // Atomically, as every output: temporary files renamed over the targets.
    crate::write_outputs(
        &args.output,
        (&film, &aovs),
        &Placement::full(width, height),
        format,
        args.linear_png,
        identity.as_deref(),
        args.stats.as_deref().zip(stats.as_ref()),
    )
    .map_err(Failure::Other)?;
    if !args.quiet {
        eprintln!(
            "assembled {} tiles into {}x{}: wrote {}",
            headers.len(),
            width,
            height,
            args.output.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(x0: u32, x1: u32, y0: u32, y1: u32) -> Window {
        Window { x0, x1, y0, y1 }
    }

    #[test]
    fn missing_pixels_are_merged_into_rectangles() {
        assert!(missing(&[w(0, 4, 0, 3)], (4, 3)).is_empty());
        assert_eq!(missing(&[], (4, 3)), [w(0, 4, 0, 3)]);
        // Two bands with a gap of rows between them, and a notch in the lower one.
        let got = missing(&[w(0, 10, 0, 2), w(0, 10, 5, 8), w(0, 3, 3, 5)], (10, 8));
        assert_eq!(got, [w(0, 10, 2, 3), w(3, 10, 3, 5)]);
        // A hole in the middle.
        let got = missing(
            &[w(0, 6, 0, 1), w(0, 2, 1, 3), w(4, 6, 1, 3), w(0, 6, 3, 4)],
            (6, 4),
        );
        assert_eq!(got, [w(2, 4, 1, 3)]);
    }

    #[test]
    fn statistics_sum_counts_and_time_and_keep_the_rest() {
        let a = serde_json::json!({
            "scene": {"triangles": 4}, "precision": "f32",
            "accel": {"kind": "kd", "build_seconds": 0.5, "nodes": 9},
            "render": {"seconds": 1.0, "width": 10, "height": 4, "spp": 1,
                       "rays": {"primary": 20, "refraction": 3}, "traversal_steps": 7,
                       "window": {"x0": 0, "x1": 10, "y0": 0, "y1": 2}},
        });
        let mut b = a.clone();
        b["render"]["seconds"] = 3.0.into();
        b["render"]["rays"]["primary"] = 20.into();
        b["render"]["rays"]["refraction"] = 5.into();
        b["render"]["traversal_steps"] = 1.into();
        b["accel"]["build_seconds"] = 0.25.into();
        let docs = [(Path::new("a.json"), &a), (Path::new("b.json"), &b)];
        let m = merge("", "", &docs).unwrap();
        assert_eq!(
            m["render"]["seconds"],
            serde_json::json!({"sum": 4.0, "max": 3.0})
        );
        assert_eq!(m["render"]["rays"]["primary"], 40);
        // A counter the merge does not know by name is summed too.
        assert_eq!(m["render"]["rays"]["refraction"], 8);
        assert_eq!(m["render"]["traversal_steps"], 8);
        assert_eq!(
            (m["render"]["width"].clone(), m["render"]["spp"].clone()),
            (10.into(), 1.into())
        );
        assert!(m["render"].get("window").is_none());
        assert_eq!(m["accel"]["build_seconds"]["max"], 0.5);
        assert_eq!(m["accel"]["nodes"], 9);
        assert_eq!(m["scene"]["triangles"], 4);
        let mut c = a.clone();
        c["precision"] = "f64".into();
        let e = merge(
            "",
            "",
            &[(Path::new("a.json"), &a), (Path::new("c.json"), &c)],
        )
        .unwrap_err();
        assert!(
            e.contains("c.json") && e.contains("precision differs"),
            "{e}"
        );
        let mut d = a.clone();
        d["render"]["rays"]
            .as_object_mut()
            .unwrap()
            .remove("refraction");
        let e = merge(
            "",
            "",
            &[(Path::new("a.json"), &a), (Path::new("d.json"), &d)],
        )
        .unwrap_err();
        assert!(e.contains("render.rays.refraction is missing"), "{e}");
    }
}
