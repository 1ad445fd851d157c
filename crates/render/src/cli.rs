//! The command line of `render`: its arguments, their parsers and the rules that need no
//! scene (image size, tree parameters).

use crate::crop::{self, Crop, Region};
use accel::{AccelKind, AccelParams, BspParams, KdParams};
use clap::{Parser, ValueEnum};
use glam::{DVec3, Vec3};
use shade::Window;
use std::path::PathBuf;

/// The accelerator used when `--accel` is not given (parsed by `AccelKind::from_str`).
pub const DEFAULT_ACCEL: &str = "kd";
/// Image size when neither the command line nor the scene gives one.
pub const DEFAULT_SIZE: (u32, u32) = (1024, 1024);
/// The largest image edge accepted.
pub const MAX_SIZE: u32 = 16384;
/// The most pixels accepted in all (2^27, e.g. 16384x8192: a 1.5 GiB film of linear RGB
/// floats, plus the 8-bit copy being encoded).
pub const MAX_PIXELS: u64 = 1 << 27;
/// The largest `--depth`: mirror bounces recurse on the stack.
pub const MAX_DEPTH: u32 = 64;

/// The precision of geometry, trees and intersection (`--precision`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Precision {
    /// Single precision (f32): the default; smaller and faster.
    F32,
    /// Double precision (f64): for scenes far from the origin or at extreme scales.
    F64,
}

/// Render a scene with sahara's Whitted ray tracer.
#[derive(Debug, Parser)]
#[command(
    name = "render",
    version,
    about,
    after_help = "Tiles rendered to .exr are put back together with `render assemble -o OUT \
                  TILE.exr...` (see `render assemble --help`)."
)]
pub struct Args {
    /// Scene file: .nff, .obj (+ its .mtl), .gltf or .glb (Draco and meshopt decoded), .ply.
    pub scene: PathBuf,
    /// Output image: .png (8-bit sRGB) or .exr (linear 32-bit float).
    #[arg(short, long, default_value = "out.png")]
    pub output: PathBuf,
    /// Acceleration structure: "none" (brute force) or a tree of the accel crate (an unknown
    /// name lists them).
    #[arg(long, default_value = DEFAULT_ACCEL)]
    pub accel: AccelKind,
    /// Depth limit of the BSP or kd-tree [default: 8 + 1.3 log2 N, at most 60].
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=i64::from(accel::MAX_TREE_DEPTH)))]
    pub max_depth: Option<u32>,
    /// BSP: a node with at most this many primitives becomes a leaf.
    #[arg(long, default_value_t = accel::BspParams::default().min_prims,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub min_prims: u32,
    /// kd-tree: cost of a traversal step (C_T in the SAH).
    #[arg(long, default_value_t = accel::KdParams::default().c_t)]
    pub ct: f32,
    /// kd-tree: cost of an intersection test (C_I in the SAH).
    #[arg(long, default_value_t = accel::KdParams::default().c_i)]
    pub ci: f32,
    /// kd-tree: fraction of the cost taken off splits that cut off empty space (0 = the
    /// paper's cost).
    #[arg(long, default_value_t = accel::KdParams::default().empty_bonus)]
    pub empty_bonus: f32,
    /// kd-tree build: "exact" (every primitive boundary a candidate, O(N log N)) or
    /// "binned[:BINS]" (SAH at BINS-1 planes per axis above 32 primitives, the exact sweep
    /// below: faster build, slightly worse tree; the picture is the same; "binned" alone is
    /// the default).
    #[arg(long, default_value_t = accel::KdBuild::default())]
    pub kd_build: accel::KdBuild,
    /// Precision of geometry, trees and intersection: f32 (default; 8-byte tree nodes) or f64
    /// (16-byte nodes, about twice the primitive memory; exact far from the origin and at
    /// extreme scales, where f32 shows acne and holes). Colours are f32 either way.
    #[arg(long, value_enum, default_value = "f32")]
    pub precision: Precision,
    /// Image width [default: the scene's, else 1024; with --height only, the scene's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE as i64))]
    pub width: Option<u32>,
    /// Image height [default: the scene's, else 1024; with --width only, the scene's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SIZE as i64))]
    pub height: Option<u32>,
    /// Camera in place of the scene's (or of the automatic framing): from x,y,z, at x,y,z,
    /// up x,y,z and the vertical field of view in degrees, 10 numbers.
    #[arg(long, value_name = "FX,FY,FZ,AX,AY,AZ,UX,UY,UZ,FOV", allow_hyphen_values = true,
          value_parser = parse_camera)]
    pub camera: Option<CameraArg>,
    /// A point light at x,y,z with colour r,g,b [default colour: white]; repeat for more. The
    /// lights given replace the scene's. Intensities are colour / sqrt(number of lights).
    #[arg(long, value_name = "X,Y,Z[,R,G,B]", allow_hyphen_values = true,
          value_parser = parse_light)]
    pub light: Vec<LightArg>,
    /// Read files a model references (glTF buffers and images, OBJ material libraries and
    /// texture maps) even when they lie outside the model's folder (absolute paths, `..`,
    /// symbolic links leading out).
    #[arg(long)]
    pub allow_outside_uris: bool,
    /// Bounces (reflections or refractions) after the primary ray.
    #[arg(long, default_value_t = shade::DEFAULT_MAX_DEPTH,
          value_parser = clap::value_parser!(u32).range(0..=MAX_DEPTH as i64))]
    pub depth: u32,
    /// Primary rays per pixel (antialiasing), averaged: a k x k grid when N = k^2, else a
    /// stratified lattice. Costs N times the render time of 1; the default 1 is the paper's
    /// (and the peers') one ray through each pixel centre.
    #[arg(long, default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..=i64::from(shade::MAX_SPP)))]
    pub spp: u32,
    /// Ambient term K: adds K * Kd * colour at every hit.
    #[arg(long, default_value_t = 0.0, value_parser = parse_ambient)]
    pub ambient: f32,
    /// Worker threads [default: one per core].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Write linear values to PNG, without the sRGB curve (as the peer renderers do).
    #[arg(long)]
    pub linear_png: bool,
    /// Scale the image by 2^EV before writing it (before the sRGB curve for PNG; EXR pixels
    /// are scaled too, and the exposure is part of their identity): for photometric glTF
    /// lights, whose radiances are in physical units. A finite number in -100..=100.
    #[arg(long, value_name = "EV", default_value_t = 0.0, allow_hyphen_values = true,
          value_parser = crate::exposure::parse_exposure)]
    pub exposure: f32,
    /// Write render statistics as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub stats: Option<PathBuf>,
    /// Extra channels in the EXR output beside R, G, B (comma-separated, any subset, any
    /// order): depth (Z), normal (N.X, N.Y, N.Z), albedo (albedo.R, .G, .B), primitive (UINT),
    /// and the render's per-pixel work counts steps, tests, rays (UINT, summed over --spp
    /// samples). See docs/aov.md.
    #[arg(long, value_name = "LIST", value_parser = parse_aovs)]
    pub aov: Option<shade::AovSet>,
    /// No progress bar, warnings or summary.
    #[arg(short, long)]
    pub quiet: bool,
    /// Render only a window of the image, in fractions of its width and height, y down from
    /// the top (pbrt's crop window): the pixels [ceil(W X0), ceil(W X1)) x [ceil(H Y0),
    /// ceil(H Y1)). To .exr: the full image's display window, the crop as data window; to .png:
    /// the crop alone.
    #[arg(long, value_name = "X0,X1,Y0,Y1", value_parser = crop::parse_crop,
          conflicts_with_all = ["pixel_bounds", "tiles"])]
    pub crop: Option<Crop>,
    /// Render only the pixel columns X0..X1 and rows Y0..Y1 (half-open, row 0 at the top).
    #[arg(long, value_name = "X0,X1,Y0,Y1", value_parser = crop::parse_pixel_bounds,
          conflicts_with = "tiles")]
    pub pixel_bounds: Option<Window>,
    /// Split the image into N tiles (with --tile): horizontal bands of whole rows, tile I
    /// holding rows [ceil(I H / N), ceil((I+1) H / N)), so heights differ by one row at most;
    /// N at most the image's height.
    #[arg(long, value_name = "N", requires = "tile",
          value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SIZE)))]
    pub tiles: Option<u32>,
    /// Render tile I (0-based) of --tiles N: a job array's task.
    #[arg(long, value_name = "I", requires = "tiles")]
    pub tile: Option<u32>,
    /// Render a sequence of N frames orbiting the scene (with --orbit); the output name holds
    /// the frame number as %d or %0Nd (e.g. -o out_%04d.png). The tree is built once.
    #[arg(long, value_name = "N", requires = "orbit",
          value_parser = clap::value_parser!(u32).range(1..=MAX_FRAMES as i64))]
    pub frames: Option<u32>,
    /// Degrees the camera turns over the --frames sequence, about the look-at point around the
    /// camera's up vector (counter-clockwise seen from above for positive angles): frame k at
    /// k * DEGREES / N, so 360 loops without repeating frame 0.
    #[arg(long, value_name = "DEGREES", requires = "frames", allow_hyphen_values = true,
          value_parser = parse_orbit)]
    pub orbit: Option<f64>,
    /// Render frame K (0-based) of the --frames sequence alone, to its name in the sequence: a
    /// job array's task.
    #[arg(long, value_name = "K", requires = "frames")]
    pub frame: Option<u32>,
    /// Heatmaps and the tev preview.
    #[command(flatten)]
    pub viz: crate::cli_viz::VizArgs,
}

/// The most frames of a `--frames` sequence.
pub const MAX_FRAMES: u32 = 1_000_000;

fn parse_orbit(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("'{s}' is not a finite number of degrees"))
}

/// `--aov`: a list of AOV names.
fn parse_aovs(s: &str) -> Result<shade::AovSet, String> {
    shade::AovSet::parse_list(s).map_err(|e| e.to_string())
}

/// `--camera`: a look-at camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraArg {
    pub from: DVec3,
    pub at: DVec3,
    pub up: DVec3,
    pub fov_y_deg: f64,
}

/// `--light`: a point light; `color` `None` is white.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightArg {
    pub position: DVec3,
    pub color: Option<Vec3>,
}

/// Comma-separated finite numbers (in f64: positions keep what was typed).
pub fn parse_numbers(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|t| {
            let t = t.trim();
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("'{t}' is not a finite number"))
        })
        .collect()
}

pub fn parse_camera(s: &str) -> Result<CameraArg, String> {
    const WANT: &str = "expected 10 comma-separated numbers: from x,y,z, at x,y,z, up x,y,z and \
                        the vertical field of view in degrees (e.g. 0,1,5,0,0,0,0,1,0,45)";
    let v = parse_numbers(s).map_err(|e| format!("{e}; {WANT}"))?;
    if v.len() != 10 {
        return Err(format!("{} numbers given; {WANT}", v.len()));
    }
    let c = CameraArg {
        from: DVec3::new(v[0], v[1], v[2]),
        at: DVec3::new(v[3], v[4], v[5]),
        up: DVec3::new(v[6], v[7], v[8]),
        fov_y_deg: v[9],
    };
    if c.from == c.at {
        return Err(format!(
            "from and at are the same point: no view direction; {WANT}"
        ));
    }
    if c.up == DVec3::ZERO {
        return Err(format!("the up vector is zero; {WANT}"));
    }
    if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
        return Err(format!(
            "the field of view {} is not between 0 and 180 degrees (exclusive)",
            c.fov_y_deg
        ));
    }
    Ok(c)
}

pub fn parse_light(s: &str) -> Result<LightArg, String> {
    const WANT: &str = "expected x,y,z or x,y,z,r,g,b (3 or 6 comma-separated numbers, colour \
                        components >= 0)";
    let v = parse_numbers(s).map_err(|e| format!("{e}; {WANT}"))?;
    let position = match v.len() {
        3 | 6 => DVec3::new(v[0], v[1], v[2]),
        n => return Err(format!("{n} numbers given; {WANT}")),
    };
    let color = (v.len() == 6).then(|| Vec3::new(v[3] as f32, v[4] as f32, v[5] as f32));
    if color.is_some_and(|c| c.min_element() < 0.0 || !c.is_finite()) {
        return Err(format!("a colour component is negative; {WANT}"));
    }
    Ok(LightArg { position, color })
}

pub fn parse_ambient(s: &str) -> Result<f32, String> {
    let k: f32 = s.parse().map_err(|e| format!("{e}"))?;
    if k.is_finite() && k >= 0.0 {
        Ok(k)
    } else {
        Err(format!("{s} is not a finite number >= 0"))
    }
}

impl Args {
    /// The part of the image to render, checked against what needs no image size (a tile
    /// index below the count).
    pub fn region(&self) -> Result<Region, String> {
        if let (Some(n), Some(i)) = (self.tiles, self.tile) {
            if i >= n {
                return Err(format!(
                    "--tile {i} of --tiles {n}: tiles are numbered 0 to {}",
                    n - 1
                ));
            }
            return Ok(Region::Tile(i, n));
        }
        Ok(match (self.crop, self.pixel_bounds) {
            (Some(c), _) => Region::Crop(c),
            (_, Some(w)) => Region::Pixels(w),
            _ => Region::Full,
        })
    }

    /// `--frame K` checked against `--frames N`.
    pub fn check_frame(&self) -> Result<(), String> {
        match (self.frames, self.frame) {
            (Some(n), Some(k)) if k >= n => Err(format!(
                "--frame {k} of --frames {n}: frames are numbered 0 to {}",
                n - 1
            )),
            _ => Ok(()),
        }
    }

    /// The tree options given on the command line, checked by the accel crate's constructors.
    pub fn accel_params(&self) -> Result<AccelParams, accel::ParamError> {
        Ok(AccelParams {
            bsp: BspParams::new(self.max_depth, self.min_prims)?,
            kd: KdParams::new(
                self.ct,
                self.ci,
                self.empty_bonus,
                self.max_depth,
                self.kd_build,
            )?,
        })
    }
}

/// The image size: both given, or one given and the other from the scene's aspect, or the
/// scene's resolution, or [`DEFAULT_SIZE`]; an error when an edge exceeds [`MAX_SIZE`] or the
/// whole [`MAX_PIXELS`] (checked before anything of that size is allocated).
pub fn image_size(
    width: Option<u32>,
    height: Option<u32>,
    scene: Option<(u32, u32)>,
) -> Result<(u32, u32), String> {
    let (sw, sh) = scene
        .filter(|&(w, h)| w > 0 && h > 0)
        .unwrap_or(DEFAULT_SIZE);
    let derive = |given: u32, num: u32, den: u32| {
        ((f64::from(given) * f64::from(num) / f64::from(den)).round() as u64).max(1)
    };
    let (w, h) = match (width, height) {
        (Some(w), Some(h)) => (u64::from(w), u64::from(h)),
        (Some(w), None) => (u64::from(w), derive(w, sh, sw)),
        (None, Some(h)) => (derive(h, sw, sh), u64::from(h)),
        (None, None) => (u64::from(sw), u64::from(sh)),
    };
    if w > u64::from(MAX_SIZE) || h > u64::from(MAX_SIZE) {
        return Err(format!(
            "image size {w}x{h} exceeds {MAX_SIZE} pixels per edge (set --width/--height)"
        ));
    }
    if w * h > MAX_PIXELS {
        return Err(format!(
            "image size {w}x{h} is {} pixels, more than the {MAX_PIXELS} accepted (set \
             --width/--height)",
            w * h
        ));
    }
    Ok((w as u32, h as u32))
}

pub fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn size_rules() {
        assert_eq!(image_size(None, None, None), Ok((1024, 1024)));
        assert_eq!(image_size(None, None, Some((320, 240))), Ok((320, 240)));
        assert_eq!(
            image_size(Some(640), None, Some((320, 240))),
            Ok((640, 480))
        );
        assert_eq!(
            image_size(None, Some(120), Some((320, 240))),
            Ok((160, 120))
        );
        assert_eq!(
            image_size(Some(10), Some(20), Some((320, 240))),
            Ok((10, 20))
        );
        assert_eq!(image_size(Some(100), None, None), Ok((100, 100)));
        assert_eq!(image_size(Some(1), None, Some((1000, 1))), Ok((1, 1)));
        assert!(image_size(None, None, Some((40000, 10))).is_err());
        assert!(image_size(Some(16384), None, Some((1, 2))).is_err());
        // A zero scene resolution is ignored.
        assert_eq!(image_size(None, None, Some((0, 5))), Ok((1024, 1024)));
        // The total is capped too: each edge may reach the limit, not both.
        assert_eq!(image_size(Some(16384), Some(8192), None), Ok((16384, 8192)));
        let e = image_size(Some(16384), Some(16384), None).unwrap_err();
        assert!(e.contains("268435456 pixels"), "{e}");
        assert!(image_size(None, None, Some((16384, 16384))).is_err());
        assert!(image_size(None, Some(16384), Some((1, 1))).is_err());
    }

    #[test]
    fn camera_and_light_arguments() {
        let c = parse_camera("1, 2,3,0,0,0,0,1,0,45").unwrap();
        assert_eq!(c.from, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!((c.at, c.up, c.fov_y_deg), (DVec3::ZERO, DVec3::Y, 45.0));
        for (bad, says) in [
            ("1,2,3", "3 numbers given"),
            ("1,2,3,0,0,0,0,1,0,45,7", "11 numbers"),
            ("1,2,x,0,0,0,0,1,0,45", "'x' is not a finite number"),
            ("1,2,3,0,0,0,0,1,0,inf", "not a finite number"),
            ("1,1,1,1,1,1,0,1,0,45", "same point"),
            ("0,0,1,0,0,0,0,0,0,45", "up vector is zero"),
            ("0,0,1,0,0,0,0,1,0,180", "between 0 and 180"),
            ("0,0,1,0,0,0,0,1,0,0", "between 0 and 180"),
        ] {
            let e = parse_camera(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
        assert!(parse_camera("1,2").unwrap_err().contains("expected 10"));

        assert_eq!(
            parse_light("-1,2,3").unwrap(),
            LightArg {
                position: DVec3::new(-1.0, 2.0, 3.0),
                color: None
            }
        );
        assert_eq!(
            parse_light("0,0,0,1,0.5,0").unwrap().color,
            Some(Vec3::new(1.0, 0.5, 0.0))
        );
        for bad in ["1,2", "1,2,3,4", "1,2,3,1,1,-1", "1,nan,3", ""] {
            let e = parse_light(bad).unwrap_err();
            assert!(e.contains("expected x,y,z"), "{bad}: {e}");
        }

        // Negative numbers are values, not flags; lights repeat.
        let a = Args::try_parse_from([
            "render",
            "m.obj",
            "--camera",
            "-1,-2,-3,0,0,0,0,1,0,30",
            "--light",
            "-5,5,5",
            "--light",
            "1,1,1,0,0,1",
            "--allow-outside-uris",
        ])
        .unwrap();
        assert_eq!(a.camera.unwrap().from, DVec3::new(-1.0, -2.0, -3.0));
        assert_eq!(a.light.len(), 2);
        assert_eq!(a.light[1].color, Some(Vec3::Z));
        assert!(a.allow_outside_uris);
        let a = Args::try_parse_from(["render", "m.obj"]).unwrap();
        assert!(a.camera.is_none() && a.light.is_empty() && !a.allow_outside_uris);
    }

    #[test]
    fn arguments_are_validated() {
        let parse = |a: &[&str]| Args::try_parse_from([&["render", "s.nff"], a].concat());
        assert!(parse(&[]).is_ok());
        let a = parse(&[]).unwrap();
        assert_eq!((a.depth, a.ambient, a.accel), (3, 0.0, AccelKind::Kd));
        assert_eq!(a.kd_build, accel::KdBuild::default());
        assert_eq!(a.accel_params(), Ok(AccelParams::default()));
        let bad_ct = parse(&["--ct", "0"]).unwrap().accel_params().unwrap_err();
        assert!(bad_ct.to_string().contains("C_T"), "{bad_ct}");
        for (name, kind) in [
            ("none", AccelKind::None),
            ("bsp", AccelKind::Bsp),
            ("kd", AccelKind::Kd),
        ] {
            assert_eq!(parse(&["--accel", name]).unwrap().accel, kind);
        }
        assert_eq!(a.output, PathBuf::from("out.png"));
        assert!(parse(&["--width", "0"]).is_err());
        assert!(parse(&["--height", "-3"]).is_err());
        assert!(parse(&["--depth", "1000"]).is_err());
        assert!(parse(&["--ambient", "NaN"]).is_err());
        assert!(parse(&["--ambient", "inf"]).is_err());
        assert!(parse(&["--ambient", "-1"]).is_err());
        assert!(parse(&["--accel", "octree"]).is_err());
        assert!(parse(&["--threads", "0"]).is_err());
        assert!(parse(&["--spp", "0"]).is_err());
        assert!(parse(&["--spp", "5000"]).is_err());
        assert_eq!(parse(&["--spp", "16"]).unwrap().spp, 16);
        assert_eq!(a.spp, 1);
        assert_eq!(a.precision, Precision::F32);
        assert_eq!(
            parse(&["--precision", "f64"]).unwrap().precision,
            Precision::F64
        );
        assert!(parse(&["--precision", "f16"]).is_err());
        assert!(parse(&["--ambient", "0.1", "--depth", "0", "--linear-png"]).is_ok());
    }

    #[test]
    fn windows_tiles_and_frames_are_validated() {
        let parse = |a: &[&str]| Args::try_parse_from([&["render", "s.nff"], a].concat());
        let region = |a: &[&str]| parse(a).unwrap().region();
        assert_eq!(region(&[]), Ok(Region::Full));
        assert_eq!(
            region(&["--tiles", "4", "--tile", "3"]),
            Ok(Region::Tile(3, 4))
        );
        let e = region(&["--tiles", "4", "--tile", "4"]).unwrap_err();
        assert!(e.contains("numbered 0 to 3"), "{e}");
        assert!(matches!(
            region(&["--crop", "0,0.5,0.5,1"]),
            Ok(Region::Crop(_))
        ));
        assert!(matches!(
            region(&["--pixel-bounds", "1,2,3,4"]),
            Ok(Region::Pixels(_))
        ));
        // One way of choosing the window at a time; a tile count needs its index and back.
        for bad in [
            &["--crop", "0,1,0,1", "--pixel-bounds", "0,1,0,1"][..],
            &["--crop", "0,1,0,1", "--tiles", "2", "--tile", "0"],
            &["--pixel-bounds", "0,1,0,1", "--tiles", "2", "--tile", "0"],
            &["--tiles", "2"],
            &["--tile", "0"],
            &["--tiles", "0", "--tile", "0"],
            &["--crop", "0,2,0,1"],
            &["--frames", "3"],
            &["--orbit", "90"],
            &["--frame", "1"],
            &["--frames", "0", "--orbit", "1"],
            &["--frames", "2", "--orbit", "inf"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?}");
        }
        let a = parse(&["--frames", "8", "--orbit", "-90", "--frame", "7"]).unwrap();
        assert_eq!(
            (a.frames, a.orbit, a.frame),
            (Some(8), Some(-90.0), Some(7))
        );
        assert!(a.check_frame().is_ok());
        let a = parse(&["--frames", "8", "--orbit", "360", "--frame", "8"]).unwrap();
        assert!(a.check_frame().unwrap_err().contains("numbered 0 to 7"));
    }
}
