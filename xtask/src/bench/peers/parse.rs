//! Reading what the renderers leave behind: the timings POV-Ray, Embree and sahara's `render`
//! print, `/usr/bin/time -v`'s peak memory, and their images (PPM, PNG) with the differences
//! between two of them.

use anyhow::{ensure, Context, Result};
use std::path::Path;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reported {
    /// Reading the scene (POV-Ray: parsing, which includes building its meshes).
    pub parse_s: Option<f64>,
    /// Embree: copying the geometry into its buffers (`setup_s`), before `build_s`.
    pub setup_s: Option<f64>,
    /// The acceleration structure (POV-Ray: "Bounding Time"; Embree: `rtcCommitScene`).
    pub build_s: f64,
    pub render_s: f64,
    /// All rays (POV-Ray: "Rays" plus "Shadow Ray Tests").
    pub rays: u64,
}

/// The seconds in `(... seconds)` of a POV-Ray time line.
fn paren_seconds(line: &str) -> Option<f64> {
    let end = line.rfind(" seconds)")?;
    let start = line[..end].rfind('(')?;
    line[start + 1..end].trim().parse().ok()
}

/// POV-Ray 3.7's statistics (stdout and stderr, with carriage returns): "Parse Time",
/// "Bounding Time", "Trace Time" (the figures in parentheses), "Rays:" and "Shadow Ray Tests:".
pub fn parse_povray(log: &str) -> Result<Reported> {
    let (mut parse, mut bound, mut trace, mut rays, mut shadow) = (None, None, None, None, None);
    for line in log.split(['\r', '\n']) {
        let l = line.trim_start();
        if l.starts_with("Parse Time:") {
            parse = paren_seconds(l);
        } else if l.starts_with("Bounding Time:") {
            bound = paren_seconds(l);
        } else if l.starts_with("Trace Time:") {
            trace = paren_seconds(l);
        } else if let Some(rest) = line.strip_prefix("Rays:") {
            rays = rest
                .split_whitespace()
                .next()
                .and_then(|t| t.parse::<u64>().ok());
        } else if let Some(rest) = line.strip_prefix("Shadow Ray Tests:") {
            shadow = rest
                .split_whitespace()
                .next()
                .and_then(|t| t.parse::<u64>().ok());
        }
    }
    let need = |v: Option<f64>, what: &str| v.with_context(|| format!("POV-Ray printed no {what}"));
    Ok(Reported {
        parse_s: Some(need(parse, "Parse Time")?),
        setup_s: None,
        build_s: need(bound, "Bounding Time")?,
        render_s: need(trace, "Trace Time")?,
        rays: rays.context("POV-Ray printed no Rays")? + shadow.unwrap_or(0),
    })
}

/// embree_whitted's report: `parse_s`, `setup_s`, `build_s`, `render_s` lines and `rays primary
/// P shadow S reflect R total T`.
pub fn parse_embree(log: &str) -> Result<Reported> {
    let mut r = Reported::default();
    let (mut build, mut render, mut rays) = (None, None, None);
    for line in log.lines() {
        let mut t = line.split_whitespace();
        let key = t.next();
        let value = t.next();
        let num = || value.and_then(|v| v.parse::<f64>().ok());
        match key {
            Some("parse_s") => r.parse_s = num(),
            Some("setup_s") => r.setup_s = num(),
            Some("build_s") => build = num(),
            Some("render_s") => render = num(),
            Some("rays") => {
                let words: Vec<&str> = line.split_whitespace().collect();
                rays = words
                    .iter()
                    .position(|&w| w == "total")
                    .and_then(|i| words.get(i + 1))
                    .and_then(|v| v.parse::<u64>().ok());
            }
            _ => {}
        }
    }
    r.build_s = build.context("the Embree peer printed no build_s")?;
    r.render_s = render.context("the Embree peer printed no render_s")?;
    r.rays = rays.context("the Embree peer printed no ray total")?;
    Ok(r)
}

/// sahara's `render --stats` document: `accel.build_seconds`, `render.seconds`, `render.rays`.
pub fn parse_sahara_stats(json: &str) -> Result<Reported> {
    let v: serde_json::Value = serde_json::from_str(json).context("not JSON")?;
    let f = |a: &str, b: &str| {
        v[a][b]
            .as_f64()
            .with_context(|| format!("no {a}.{b} in the statistics"))
    };
    let rays = &v["render"]["rays"];
    let mut total = 0;
    for k in ["primary", "shadow", "reflection"] {
        total += rays[k]
            .as_u64()
            .with_context(|| format!("no render.rays.{k} in the statistics"))?;
    }
    Ok(Reported {
        parse_s: None,
        setup_s: None,
        build_s: f("accel", "build_seconds")?,
        render_s: f("render", "seconds")?,
        rays: total,
    })
}

/// The peak resident set size in KiB from GNU time's `-v` report.
pub fn parse_time_v(text: &str) -> Option<u64> {
    text.lines().find_map(|l| {
        l.trim()
            .strip_prefix("Maximum resident set size (kbytes):")
            .and_then(|v| v.trim().parse().ok())
    })
}

/// A binary PPM (P6, 8 bits): width, height and the RGB bytes.
pub fn parse_ppm(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>)> {
    let mut pos = 0;
    let mut fields = Vec::new();
    while fields.len() < 4 {
        while pos < bytes.len() && (bytes[pos].is_ascii_whitespace() || bytes[pos] == b'#') {
            if bytes[pos] == b'#' {
                while pos < bytes.len() && bytes[pos] != b'\n' {
                    pos += 1;
                }
            } else {
                pos += 1;
            }
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        ensure!(pos > start, "a truncated PPM header");
        fields.push(std::str::from_utf8(&bytes[start..pos]).context("a PPM header")?);
    }
    ensure!(fields[0] == "P6", "not a binary PPM (P6)");
    let num = |s: &str| s.parse::<u32>().context("a PPM header number");
    let (w, h, max) = (num(fields[1])?, num(fields[2])?, num(fields[3])?);
    ensure!(max == 255, "a PPM with maxval {max} (255 expected)");
    pos += 1; // the single whitespace after maxval
    let n = w as usize * h as usize * 3;
    ensure!(bytes.len() >= pos + n, "a truncated PPM ({w}x{h})");
    Ok((w, h, bytes[pos..pos + n].to_vec()))
}

/// Compares two RGB8 buffers of the same size.
pub fn diff_rgb8(a: &[u8], b: &[u8]) -> Result<(f64, f64, u8)> {
    ensure!(
        a.len() == b.len() && a.len().is_multiple_of(3) && !a.is_empty(),
        "images of different sizes ({} and {} bytes)",
        a.len(),
        b.len()
    );
    let (mut sum, mut over, mut max) = (0u64, 0u64, 0u8);
    for (pa, pb) in a.chunks_exact(3).zip(b.chunks_exact(3)) {
        let mut m = 0;
        for (x, y) in pa.iter().zip(pb) {
            let d = x.abs_diff(*y);
            sum += u64::from(d);
            m = m.max(d);
        }
        max = max.max(m);
        over += u64::from(m > 10);
    }
    Ok((
        sum as f64 / a.len() as f64,
        over as f64 / (a.len() / 3) as f64,
        max,
    ))
}

/// An image file as RGB8 (PPM by its extension, anything else through `image`).
pub(crate) fn read_rgb8(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    if path.extension().is_some_and(|e| e == "ppm") {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        return parse_ppm(&bytes).with_context(|| path.display().to_string());
    }
    let img = image::open(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .to_rgb8();
    Ok((img.width(), img.height(), img.into_raw()))
}
