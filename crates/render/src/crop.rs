//! Which pixels a render covers: the whole image, a crop window (`--crop`, in fractions, or
//! `--pixel-bounds`, in pixels), or one tile of a frame split for a render farm (`--tiles N
//! --tile I`). The conventions are pbrt-v4's: pixel bounds are half-open, y runs down from the
//! top, and a crop `X0,X1,Y0,Y1` covers the pixels `[ceil(W X0), ceil(W X1)) x [ceil(H Y0),
//! ceil(H Y1))`, so that windows whose fractions meet tile the image without gaps or overlaps.
//!
//! Tiles are horizontal bands of whole rows: tile `I` of `N` holds the rows
//! `[ceil(I H / N), ceil((I + 1) H / N))`, full width, so the tiles' heights differ by at most
//! one row (near-equal area) and `N` may be at most the image's height.

use shade::Window;

/// `--crop X0,X1,Y0,Y1`: a window in fractions of the image, `0 <= X0 < X1 <= 1`, the same in y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crop {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

/// What part of the image to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// The whole image.
    Full,
    /// `--crop`.
    Crop(Crop),
    /// `--pixel-bounds`.
    Pixels(Window),
    /// `--tiles N --tile I`: `(I, N)`.
    Tile(u32, u32),
}

/// Four comma-separated items parsed by `one`, with `what` in the message when there are not.
fn four<T>(s: &str, one: impl Fn(&str) -> Result<T, String>, want: &str) -> Result<[T; 4], String> {
    let items: Vec<&str> = s.split(',').map(str::trim).collect();
    if items.len() != 4 {
        return Err(format!("{} values given; {want}", items.len()));
    }
    let mut v = Vec::with_capacity(4);
    for t in items {
        v.push(one(t).map_err(|e| format!("{e}; {want}"))?);
    }
    v.try_into()
        .map_err(|_| format!("4 values expected; {want}"))
}

/// Parses `--crop`: four fractions in `[0, 1]`, each minimum below its maximum.
pub fn parse_crop(s: &str) -> Result<Crop, String> {
    const WANT: &str = "expected X0,X1,Y0,Y1: fractions of the image's width and height with \
                        0 <= X0 < X1 <= 1 and 0 <= Y0 < Y1 <= 1, y down from the top (e.g. \
                        0.25,0.75,0,0.5)";
    let [x0, x1, y0, y1] = four(
        s,
        |t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("'{t}' is not a finite number"))
        },
        WANT,
    )?;
    if [x0, x1, y0, y1].iter().any(|v| !(0.0..=1.0).contains(v)) {
        return Err(format!("a value lies outside 0..1; {WANT}"));
    }
    if !(x0 < x1 && y0 < y1) {
        return Err(format!("the window is empty; {WANT}"));
    }
    Ok(Crop { x0, x1, y0, y1 })
}

/// Parses `--pixel-bounds`: four pixel coordinates, each minimum below its maximum (the image
/// size is checked once it is known, [`Region::window`]).
pub fn parse_pixel_bounds(s: &str) -> Result<Window, String> {
    const WANT: &str = "expected X0,X1,Y0,Y1: pixel columns X0..X1 and rows Y0..Y1, half-open, \
                        row 0 at the top, with X0 < X1 and Y0 < Y1 (e.g. 0,160,40,120)";
    let [x0, x1, y0, y1] = four(
        s,
        |t| {
            t.parse::<u32>()
                .map_err(|_| format!("'{t}' is not a whole number >= 0"))
        },
        WANT,
    )?;
    if !(x0 < x1 && y0 < y1) {
        return Err(format!("the window is empty; {WANT}"));
    }
    Ok(Window { x0, x1, y0, y1 })
}

/// `ceil(n f)` for `f` in `[0, 1]`, as pbrt-v4 rounds crop windows.
fn scaled(n: u32, f: f64) -> u32 {
    ((f64::from(n) * f).ceil() as u32).min(n)
}

/// The rows of tile `index` of `count` in an image `height` rows high.
pub fn tile_rows(index: u32, count: u32, height: u32) -> (u32, u32) {
    let edge = |i: u32| (u64::from(i) * u64::from(height)).div_ceil(u64::from(count)) as u32;
    (edge(index), edge(index + 1))
}

impl Region {
    /// The pixels of a `width x height` image this region covers; an error (a message for
    /// exit status 2) when they are none or lie outside the image.
    pub fn window(&self, width: u32, height: u32) -> Result<Window, String> {
        let size = format!("{width}x{height}");
        match *self {
            Region::Full => Ok(Window::full(width, height)),
            Region::Crop(c) => {
                let w = Window {
                    x0: scaled(width, c.x0),
                    x1: scaled(width, c.x1),
                    y0: scaled(height, c.y0),
                    y1: scaled(height, c.y1),
                };
                if w.is_empty() {
                    Err(format!(
                        "--crop {},{},{},{} holds no pixel of the {size} image (pixel bounds \
                         {w}: [ceil(W X0), ceil(W X1)) x [ceil(H Y0), ceil(H Y1)))",
                        c.x0, c.x1, c.y0, c.y1
                    ))
                } else {
                    Ok(w)
                }
            }
            Region::Pixels(w) => {
                if w.fits(width, height) {
                    Ok(w)
                } else {
                    Err(format!(
                        "--pixel-bounds {},{},{},{} lies outside the {size} image (columns \
                         0..{width}, rows 0..{height})",
                        w.x0, w.x1, w.y0, w.y1
                    ))
                }
            }
            Region::Tile(index, count) => {
                if count > height {
                    return Err(format!(
                        "--tiles {count}: the {size} image has {height} rows, and tiles are \
                         bands of whole rows: at most {height} tiles"
                    ));
                }
                let (y0, y1) = tile_rows(index, count, height);
                Ok(Window {
                    x0: 0,
                    x1: width,
                    y0,
                    y1,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crop_strings_are_parsed_and_checked() {
        assert_eq!(
            parse_crop("0.25, 0.75,0,1").unwrap(),
            Crop {
                x0: 0.25,
                x1: 0.75,
                y0: 0.0,
                y1: 1.0
            }
        );
        for (bad, says) in [
            ("0,1,0", "3 values given"),
            ("0,1,0,1,1", "5 values given"),
            ("0,x,0,1", "'x' is not a finite number"),
            ("0,nan,0,1", "not a finite number"),
            ("0,1.5,0,1", "outside 0..1"),
            ("-0.1,1,0,1", "outside 0..1"),
            ("0.5,0.5,0,1", "empty"),
            ("0,1,0.7,0.2", "empty"),
            ("", "1 values given"),
        ] {
            let e = parse_crop(bad).unwrap_err();
            assert!(e.contains(says) && e.contains("X0,X1,Y0,Y1"), "{bad}: {e}");
        }
        assert_eq!(
            parse_pixel_bounds("1,2,3,4").unwrap(),
            Window {
                x0: 1,
                x1: 2,
                y0: 3,
                y1: 4
            }
        );
        for (bad, says) in [
            ("1,2,3", "3 values"),
            ("1,-2,3,4", "'-2' is not a whole number"),
            ("1,2.5,3,4", "'2.5'"),
            ("2,2,0,4", "empty"),
            ("0,2,5,4", "empty"),
        ] {
            let e = parse_pixel_bounds(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn crops_round_up_as_pbrt_does_and_meet_without_gaps() {
        let c = |x0, x1, y0, y1| Region::Crop(Crop { x0, x1, y0, y1 });
        assert_eq!(
            c(0.25, 0.75, 0.0, 0.5).window(320, 240).unwrap(),
            Window {
                x0: 80,
                x1: 240,
                y0: 0,
                y1: 120
            }
        );
        // 7 * 0.3 = 2.1 -> 3; 5 * 0.5 = 2.5 -> 3.
        assert_eq!(
            c(0.3, 1.0, 0.5, 1.0).window(7, 5).unwrap(),
            Window {
                x0: 3,
                x1: 7,
                y0: 3,
                y1: 5
            }
        );
        let left = c(0.0, 0.3, 0.0, 1.0).window(7, 5).unwrap();
        let right = c(0.3, 1.0, 0.0, 1.0).window(7, 5).unwrap();
        assert_eq!(left.x1, right.x0);
        // Too thin for any pixel.
        let e = c(0.01, 0.02, 0.0, 1.0).window(10, 10).unwrap_err();
        assert!(e.contains("holds no pixel"), "{e}");
        assert_eq!(Region::Full.window(3, 2).unwrap(), Window::full(3, 2));
        let px = Region::Pixels(Window {
            x0: 0,
            x1: 11,
            y0: 0,
            y1: 2,
        });
        assert!(px.window(10, 10).unwrap_err().contains("outside the 10x10"));
        assert!(px.window(11, 2).is_ok());
    }

    #[test]
    fn tiles_are_near_equal_bands_covering_every_row_once() {
        for (count, height) in [
            (1, 1),
            (1, 60),
            (4, 60),
            (7, 60),
            (7, 7),
            (3, 10),
            (16, 241),
        ] {
            let mut next = 0;
            let mut sizes = Vec::new();
            for i in 0..count {
                let w = Region::Tile(i, count).window(13, height).unwrap();
                assert_eq!((w.x0, w.x1, w.y0), (0, 13, next), "{i}/{count} of {height}");
                assert!(!w.is_empty());
                sizes.push(w.height());
                next = w.y1;
            }
            assert_eq!(next, height);
            let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
            assert!(hi - lo <= 1, "{sizes:?}");
        }
        let e = Region::Tile(0, 9).window(20, 8).unwrap_err();
        assert!(e.contains("at most 8 tiles"), "{e}");
    }
}
