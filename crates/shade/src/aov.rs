//! Arbitrary output variables (AOVs): per-pixel channels a render writes beside its colour,
//! named as pbrt-v4's gbuffer film and Mitsuba's `aov` integrator name them, and the per-pixel
//! work counts of the render path.
//!
//! | [`Aov`] | channels | value per pixel |
//! |---|---|---|
//! | `depth` | `Z` | distance along the first sample's primary ray to its hit, `+inf` on a miss |
//! | `normal` | `N.X`, `N.Y`, `N.Z` | shading normal at that hit, facing the ray; 0 on a miss |
//! | `albedo` | `albedo.R`, `albedo.G`, `albedo.B` | diffuse reflectance there ([`Kd` x colour](crate::albedo)); 0 on a miss |
//! | `primitive` | `primitive` | index of the primitive hit ([`crate::World`]'s order), `u32::MAX` on a miss |
//! | `steps` | `steps` | traversal steps of all the pixel's rays, summed over its samples |
//! | `tests` | `tests` | ray-primitive intersection tests of all the pixel's rays, summed |
//! | `rays` | `rays` | rays cast for the pixel: primary, shadow, reflection and refraction, summed |
//!
//! `primitive` and the counts are unsigned integers ([`Aov::is_uint`]): a primitive index
//! above 2^24 and a count above 2^24 would not survive a 32-bit float, and exact counts are
//! what lets their sum over the image be checked against the render's totals. Counts saturate
//! at `u32::MAX` per pixel.
//!
//! An empty [`AovSet`] (the default in [`crate::Settings`]) renders exactly as without AOVs:
//! the tile loop takes its plain branch and allocates nothing for them.

use crate::{Color, Window};
use std::fmt;

/// One kind of AOV (see the module's table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Aov {
    Depth,
    Normal,
    Albedo,
    Primitive,
    Steps,
    Tests,
    Rays,
}

impl Aov {
    /// Every kind, in channel-set order.
    pub const ALL: [Aov; 7] = [
        Aov::Depth,
        Aov::Normal,
        Aov::Albedo,
        Aov::Primitive,
        Aov::Steps,
        Aov::Tests,
        Aov::Rays,
    ];

    /// The name `--aov` takes.
    pub fn name(self) -> &'static str {
        match self {
            Aov::Depth => "depth",
            Aov::Normal => "normal",
            Aov::Albedo => "albedo",
            Aov::Primitive => "primitive",
            Aov::Steps => "steps",
            Aov::Tests => "tests",
            Aov::Rays => "rays",
        }
    }

    /// The kind named `name` ([`Aov::name`]).
    pub fn from_name(name: &str) -> Option<Aov> {
        Aov::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The image channels of this kind, as pbrt and Mitsuba name them.
    pub fn channels(self) -> &'static [&'static str] {
        match self {
            Aov::Depth => &["Z"],
            Aov::Normal => &["N.X", "N.Y", "N.Z"],
            Aov::Albedo => &["albedo.R", "albedo.G", "albedo.B"],
            Aov::Primitive => &["primitive"],
            Aov::Steps => &["steps"],
            Aov::Tests => &["tests"],
            Aov::Rays => &["rays"],
        }
    }

    /// Whether the channels hold unsigned 32-bit integers (the primitive index and the
    /// counts) rather than 32-bit floats.
    pub fn is_uint(self) -> bool {
        matches!(self, Aov::Primitive | Aov::Steps | Aov::Tests | Aov::Rays)
    }

    /// Whether this is one of the per-pixel work counts (`steps`, `tests`, `rays`).
    pub fn is_count(self) -> bool {
        matches!(self, Aov::Steps | Aov::Tests | Aov::Rays)
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

impl fmt::Display for Aov {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The bits of the count kinds in an [`AovSet`].
const COUNT_BITS: u8 = 1 << Aov::Steps as u8 | 1 << Aov::Tests as u8 | 1 << Aov::Rays as u8;

/// A set of [`Aov`] kinds (empty by default); iterates in [`Aov::ALL`]'s order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct AovSet(u8);

/// A bad `--aov` list.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AovError {
    #[error(
        "unknown AOV `{0}` (expected one of depth, normal, albedo, primitive, steps, tests, rays)"
    )]
    Unknown(String),
    #[error("AOV `{0}` given twice")]
    Duplicate(Aov),
    #[error("empty AOV list (expected names separated by commas: depth,normal,...)")]
    Empty,
}

impl AovSet {
    /// No AOV.
    pub const EMPTY: AovSet = AovSet(0);

    /// Every AOV.
    pub fn all() -> AovSet {
        Aov::ALL.into_iter().collect()
    }

    /// Parses a comma-separated list of names ([`Aov::name`]) in any order; an unknown name,
    /// a name given twice or an empty item is an error.
    pub fn parse_list(list: &str) -> Result<AovSet, AovError> {
        if list.trim().is_empty() {
            return Err(AovError::Empty);
        }
        let mut set = AovSet::EMPTY;
        for item in list.split(',') {
            let item = item.trim();
            if item.is_empty() {
                return Err(AovError::Empty);
            }
            let a = Aov::from_name(item).ok_or_else(|| AovError::Unknown(item.to_string()))?;
            if set.contains(a) {
                return Err(AovError::Duplicate(a));
            }
            set.insert(a);
        }
        Ok(set)
    }

    pub fn insert(&mut self, a: Aov) {
        self.0 |= a.bit();
    }

    pub fn contains(&self, a: Aov) -> bool {
        self.0 & a.bit() != 0
    }

    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }

    /// Whether any of `steps`, `tests`, `rays` is in the set.
    #[inline]
    pub fn has_counts(&self) -> bool {
        self.0 & COUNT_BITS != 0
    }

    /// Whether any of `depth`, `normal`, `albedo`, `primitive` is in the set.
    #[inline]
    pub fn has_surface(&self) -> bool {
        self.0 & !COUNT_BITS != 0
    }

    /// The kinds in the set, in [`Aov::ALL`]'s order.
    pub fn iter(&self) -> impl Iterator<Item = Aov> + '_ {
        Aov::ALL.into_iter().filter(|a| self.contains(*a))
    }

    /// The channel names of the set, in order.
    pub fn channels(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.iter().flat_map(|a| a.channels().iter().copied())
    }
}

impl FromIterator<Aov> for AovSet {
    fn from_iter<I: IntoIterator<Item = Aov>>(iter: I) -> Self {
        let mut s = AovSet::EMPTY;
        for a in iter {
            s.insert(a);
        }
        s
    }
}

impl fmt::Display for AovSet {
    /// The names, comma-separated (what [`AovSet::parse_list`] reads back).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<_> = self.iter().map(Aov::name).collect();
        f.write_str(&names.join(","))
    }
}

/// One pixel's AOV values (the defaults are a miss with no work).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelAov {
    pub depth: f32,
    pub normal: [f32; 3],
    pub albedo: Color,
    pub primitive: u32,
    pub steps: u32,
    pub tests: u32,
    pub rays: u32,
}

impl Default for PixelAov {
    fn default() -> Self {
        PixelAov {
            depth: f32::INFINITY,
            normal: [0.0; 3],
            albedo: Color::ZERO,
            primitive: u32::MAX,
            steps: 0,
            tests: 0,
            rays: 0,
        }
    }
}

/// The AOV buffers of a rendered window (or of one tile): one `Option<Vec<..>>` per kind,
/// `Some` for the kinds asked for, each row-major over the window (row 0 at the top), as the
/// [`crate::Film`] is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Aovs {
    width: u32,
    height: u32,
    pub depth: Option<Vec<f32>>,
    pub normal: Option<Vec<[f32; 3]>>,
    pub albedo: Option<Vec<Color>>,
    pub primitive: Option<Vec<u32>>,
    pub steps: Option<Vec<u32>>,
    pub tests: Option<Vec<u32>>,
    pub rays: Option<Vec<u32>>,
}

impl Aovs {
    /// Buffers for the kinds of `set` over `width x height` pixels, each pixel a miss with no
    /// work ([`PixelAov::default`]); nothing allocated for an empty set.
    pub fn new(set: AovSet, width: u32, height: u32) -> Aovs {
        let n = width as usize * height as usize;
        let p = PixelAov::default();
        let buf = |a: Aov, v| set.contains(a).then(|| vec![v; n]);
        Aovs {
            width,
            height,
            depth: set.contains(Aov::Depth).then(|| vec![p.depth; n]),
            normal: set.contains(Aov::Normal).then(|| vec![p.normal; n]),
            albedo: set.contains(Aov::Albedo).then(|| vec![p.albedo; n]),
            primitive: buf(Aov::Primitive, p.primitive),
            steps: buf(Aov::Steps, 0),
            tests: buf(Aov::Tests, 0),
            rays: buf(Aov::Rays, 0),
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The kinds held.
    pub fn set(&self) -> AovSet {
        let mut s = AovSet::EMPTY;
        let mut put = |a, present: bool| {
            if present {
                s.insert(a)
            }
        };
        put(Aov::Depth, self.depth.is_some());
        put(Aov::Normal, self.normal.is_some());
        put(Aov::Albedo, self.albedo.is_some());
        put(Aov::Primitive, self.primitive.is_some());
        put(Aov::Steps, self.steps.is_some());
        put(Aov::Tests, self.tests.is_some());
        put(Aov::Rays, self.rays.is_some());
        s
    }

    /// Stores pixel `i` (row-major index) of the kinds held.
    #[inline]
    pub fn put(&mut self, i: usize, p: &PixelAov) {
        fn set<T: Copy>(b: &mut Option<Vec<T>>, i: usize, v: T) {
            if let Some(b) = b {
                b[i] = v;
            }
        }
        set(&mut self.depth, i, p.depth);
        set(&mut self.normal, i, p.normal);
        set(&mut self.albedo, i, p.albedo);
        set(&mut self.primitive, i, p.primitive);
        set(&mut self.steps, i, p.steps);
        set(&mut self.tests, i, p.tests);
        set(&mut self.rays, i, p.rays);
    }

    /// Pixel `(x, y)`'s values (the defaults for kinds not held); panics outside.
    pub fn get(&self, x: u32, y: u32) -> PixelAov {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside"
        );
        let i = y as usize * self.width as usize + x as usize;
        let d = PixelAov::default();
        fn at<T: Copy>(b: &Option<Vec<T>>, i: usize, or: T) -> T {
            b.as_ref().map_or(or, |b| b[i])
        }
        PixelAov {
            depth: at(&self.depth, i, d.depth),
            normal: at(&self.normal, i, d.normal),
            albedo: at(&self.albedo, i, d.albedo),
            primitive: at(&self.primitive, i, d.primitive),
            steps: at(&self.steps, i, 0),
            tests: at(&self.tests, i, 0),
            rays: at(&self.rays, i, 0),
        }
    }

    /// Copies all of `tile` (the same kinds) into these buffers with its pixel `(0, 0)` at
    /// `(x0, y0)`; panics unless it fits.
    pub fn paste(&mut self, tile: &Aovs, x0: u32, y0: u32) {
        assert!(x0 + tile.width <= self.width && y0 + tile.height <= self.height);
        let (w, tw) = (self.width as usize, tile.width as usize);
        fn rows<T: Copy>(
            dst: &mut Option<Vec<T>>,
            src: &Option<Vec<T>>,
            at: (usize, usize),
            w: (usize, usize),
        ) {
            if let (Some(d), Some(s)) = (dst, src) {
                for (r, row) in s.chunks_exact(w.1).enumerate() {
                    let o = (at.1 + r) * w.0 + at.0;
                    d[o..o + w.1].copy_from_slice(row);
                }
            }
        }
        if tw == 0 {
            return;
        }
        let at = (x0 as usize, y0 as usize);
        rows(&mut self.depth, &tile.depth, at, (w, tw));
        rows(&mut self.normal, &tile.normal, at, (w, tw));
        rows(&mut self.albedo, &tile.albedo, at, (w, tw));
        rows(&mut self.primitive, &tile.primitive, at, (w, tw));
        rows(&mut self.steps, &tile.steps, at, (w, tw));
        rows(&mut self.tests, &tile.tests, at, (w, tw));
        rows(&mut self.rays, &tile.rays, at, (w, tw));
    }

    /// The sums over all pixels of the `steps`, `tests` and `rays` held (0 for those not
    /// held), to compare with a render's totals.
    pub fn count_sums(&self) -> (u64, u64, u64) {
        let sum = |b: &Option<Vec<u32>>| {
            b.as_ref()
                .map_or(0, |b| b.iter().map(|&c| u64::from(c)).sum())
        };
        (sum(&self.steps), sum(&self.tests), sum(&self.rays))
    }
}

/// What [`crate::Control::on_tile`] is shown after each finished tile: the tile's pixels in
/// image coordinates, its colours and its AOVs, row-major at the tile's width.
#[derive(Clone, Copy, Debug)]
pub struct TileDone<'a> {
    /// The tile's pixels, in the coordinates of the whole image (not of the window rendered).
    pub rect: Window,
    /// Linear RGB, `rect.width() * rect.height()` of them.
    pub rgb: &'a [Color],
    /// The tile's AOVs ([`Aovs::width`] is `rect.width()`; no buffer when none was asked for).
    pub aovs: &'a Aovs,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_in_any_order_and_reject_bad_names() {
        let s = AovSet::parse_list("rays,depth, normal").unwrap();
        assert_eq!(s.to_string(), "depth,normal,rays");
        assert_eq!(
            s.channels().collect::<Vec<_>>(),
            ["Z", "N.X", "N.Y", "N.Z", "rays"]
        );
        assert!(s.has_counts() && s.has_surface());
        assert_eq!(
            AovSet::parse_list("depth,depth"),
            Err(AovError::Duplicate(Aov::Depth))
        );
        assert_eq!(
            AovSet::parse_list("depth,heat"),
            Err(AovError::Unknown("heat".into()))
        );
        assert_eq!(AovSet::parse_list("depth,"), Err(AovError::Empty));
        assert_eq!(AovSet::parse_list(""), Err(AovError::Empty));
        assert_eq!(
            AovSet::parse_list(&AovSet::all().to_string()),
            Ok(AovSet::all())
        );
        assert!(AovSet::default().is_empty());
    }

    #[test]
    fn buffers_hold_the_kinds_asked_and_paste_tiles() {
        let set = AovSet::parse_list("primitive,steps").unwrap();
        let mut a = Aovs::new(set, 4, 3);
        assert_eq!(a.set(), set);
        assert!(a.depth.is_none() && a.normal.is_none());
        assert_eq!(a.get(3, 2).primitive, u32::MAX);
        let mut t = Aovs::new(set, 2, 2);
        let p = PixelAov {
            primitive: 7,
            steps: 5,
            ..PixelAov::default()
        };
        t.put(3, &p);
        a.paste(&t, 2, 1);
        assert_eq!(a.get(3, 2).primitive, 7);
        assert_eq!(a.get(3, 2).steps, 5);
        assert_eq!(a.get(2, 2).primitive, u32::MAX);
        assert_eq!(a.count_sums(), (5, 0, 0));
        assert!(Aovs::new(AovSet::EMPTY, 100, 100).set().is_empty());
    }
}
