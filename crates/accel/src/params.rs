//! Build options and kinds shared by both precisions, with their defaults in one place: each
//! option type has a `Default`, a validating constructor or `validate` returning a
//! [`ParamError`] with a message for the user, and `FromStr`/`Display` where a command line
//! names it.

/// Which accelerator to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccelKind {
    /// Test every primitive: the oracle every tree is checked against.
    None,
    /// Midpoint BSP tree (paper section 3.1).
    Bsp,
    /// SAH kd-tree (paper section 3.2).
    Kd,
}

impl AccelKind {
    /// The name the command line uses (`none`, `bsp`, `kd`).
    pub fn name(self) -> &'static str {
        match self {
            AccelKind::None => "none",
            AccelKind::Bsp => "bsp",
            AccelKind::Kd => "kd",
        }
    }
}

impl std::str::FromStr for AccelKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(AccelKind::None),
            "bsp" => Ok(AccelKind::Bsp),
            "kd" => Ok(AccelKind::Kd),
            other => Err(format!(
                "unknown accelerator '{other}' (expected none, bsp or kd)"
            )),
        }
    }
}

impl std::fmt::Display for AccelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An invalid build option; the message names the option, the value and what is accepted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamError(String);

impl ParamError {
    fn new(message: String) -> Self {
        ParamError(message)
    }
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParamError {}

/// Checks a depth limit against [`MAX_TREE_DEPTH`](crate::MAX_TREE_DEPTH).
fn check_depth(max_depth: Option<u32>) -> Result<(), ParamError> {
    match max_depth {
        Some(d) if d > crate::MAX_TREE_DEPTH => Err(ParamError::new(format!(
            "max depth {d} exceeds the limit of {}",
            crate::MAX_TREE_DEPTH
        ))),
        _ => Ok(()),
    }
}

/// Checks an SAH cost figure (`C_T` or `C_I`, named `name`): finite and positive.
fn check_cost(name: &str, c: f32) -> Result<(), ParamError> {
    if c.is_finite() && c > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(format!(
            "{name} {c} is not a finite number > 0"
        )))
    }
}

/// Build options of every accelerator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AccelParams {
    pub bsp: BspParams,
    pub kd: KdParams,
}

impl AccelParams {
    /// Checks both trees' options.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.bsp.validate()?;
        self.kd.validate()
    }
}

/// Options of the BSP build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BspParams {
    /// Depth limit; `None` takes [`default_max_depth`](crate::default_max_depth) of the primitive count.
    pub max_depth: Option<u32>,
    /// A node with at most this many primitives becomes a leaf (at least 1).
    pub min_prims: u32,
}

impl BspParams {
    /// `C_T` and `C_I` weighing the SAH cost in the BSP's statistics (the BSP is built without
    /// a cost model): the kd-tree's default figures, so that the two trees' costs compare.
    pub const STATS_COSTS: (f32, f32) = (15.0, 20.0);

    /// The options after checking them: `min_prims >= 1`, `max_depth` at most
    /// [`MAX_TREE_DEPTH`](crate::MAX_TREE_DEPTH).
    pub fn new(max_depth: Option<u32>, min_prims: u32) -> Result<Self, ParamError> {
        let p = BspParams {
            max_depth,
            min_prims,
        };
        p.validate().map(|()| p)
    }

    /// Whether the options are valid (see [`BspParams::new`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_depth(self.max_depth)?;
        if self.min_prims == 0 {
            return Err(ParamError::new("min prims 0 is not an integer >= 1".into()));
        }
        Ok(())
    }
}

impl Default for BspParams {
    /// The depth of [`default_max_depth`](crate::default_max_depth) and 4 primitives per
    /// leaf. The midpoint tree spends levels on empty space, so deep trees render fastest
    /// (on the paper's ships, tree and balls, `8 + 1.3 log2 N` gives depths 21, 31 and 33, at
    /// the measured optimum), and 4 primitives per leaf render as fast as 1 or 2 with a third
    /// of the nodes.
    fn default() -> Self {
        BspParams {
            max_depth: None,
            min_prims: 4,
        }
    }
}

/// By default, nodes with at most this many primitives are built with the exact sweep (64 and
/// 16 made the same trees on tree and balls within 1 % of traversal steps; 32 built fastest).
pub const EXACT_BELOW: usize = 32;

/// Bins of the default build: binned SAH above [`EXACT_BELOW`] primitives, the exact sweep
/// below (the hybrid of Mitsuba). Measured on the paper's tree and balls (2 cores): 25 % (tree)
/// and 45 % (balls) less build time than [`KdBuild::Exact`] for 10 % (tree) and 1 % (balls)
/// more traversal steps and no more intersection tests; 32 bins cost tree 16 % more steps,
/// 256 bins a worse tree (planes off the primitives' boundaries in small nodes).
pub const DEFAULT_BINS: u32 = 128;

/// The bin counts a binned build accepts.
pub const BINS_RANGE: std::ops::RangeInclusive<u32> = 2..=1024;

/// The default (binned) kd build makes a leaf of a node whose best split would lower the tree's
/// SAH cost, per ray entering the root, by less than this (in the units of `C_T`, `C_I`):
/// `(C_I N - cost) S(node) / S(root) <= MIN_GAIN`. Without it the SAH keeps cutting slivers of
/// empty space off a few slanted triangles down to the depth limit (on the paper's tree, most
/// nodes at depths 27 to 31 for 0.01 % of the SAH cost). With it the paper's tree has 88k
/// nodes instead of 885k and balls 761k instead of 1.39M, for fewer traversal steps, about 8 %
/// more intersection tests and a faster build and render; a larger gain (3e-6, 4e-6) builds
/// faster still but renders slower. The exact build ([`KdBuild::Exact`]) keeps the paper's rule
/// (a leaf only when no plane beats `C_I N`).
pub const MIN_GAIN: f64 = 2e-6;

/// Options of the kd-tree build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdParams {
    /// Cost of one traversal step (`C_T`).
    pub c_t: f32,
    /// Cost of one ray/primitive intersection test (`C_I`).
    pub c_i: f32,
    /// Fraction of the cost taken off a split that leaves one side empty (and not flat), in
    /// `[0, 1)`; 0 gives the paper's cost exactly.
    pub empty_bonus: f32,
    /// Depth limit; `None` takes [`default_max_depth`](crate::default_max_depth) of the primitive count.
    pub max_depth: Option<u32>,
    /// How candidate planes are found.
    pub build: KdBuild,
}

impl KdParams {
    /// Default `C_T`.
    pub const DEFAULT_C_T: f32 = 15.0;
    /// Default `C_I`.
    pub const DEFAULT_C_I: f32 = 20.0;

    /// The options after checking them: `c_t` and `c_i` finite and positive, `empty_bonus` in
    /// `[0, 1)`, `max_depth` at most [`MAX_TREE_DEPTH`](crate::MAX_TREE_DEPTH), `build` valid.
    pub fn new(
        c_t: f32,
        c_i: f32,
        empty_bonus: f32,
        max_depth: Option<u32>,
        build: KdBuild,
    ) -> Result<Self, ParamError> {
        let p = KdParams {
            c_t,
            c_i,
            empty_bonus,
            max_depth,
            build,
        };
        p.validate().map(|()| p)
    }

    /// The default options with the exact build ([`KdBuild::Exact`]): the paper's tree.
    pub fn exact() -> Self {
        KdParams {
            build: KdBuild::Exact,
            ..KdParams::default()
        }
    }

    /// Whether the options are valid (see [`KdParams::new`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_sah(self.c_t, self.c_i, self.empty_bonus)?;
        check_depth(self.max_depth)?;
        self.build.validate()
    }
}

/// Checks the figures of an SAH cost: `c_t`, `c_i` finite and positive, `empty_bonus` in
/// `[0, 1)`.
pub(crate) fn check_sah(c_t: f32, c_i: f32, empty_bonus: f32) -> Result<(), ParamError> {
    check_cost("C_T", c_t)?;
    check_cost("C_I", c_i)?;
    if (0.0..1.0).contains(&empty_bonus) {
        Ok(())
    } else {
        Err(ParamError::new(format!(
            "empty bonus {empty_bonus} is not in [0, 1)"
        )))
    }
}

impl Default for KdParams {
    fn default() -> Self {
        KdParams {
            c_t: KdParams::DEFAULT_C_T,
            c_i: KdParams::DEFAULT_C_I,
            empty_bonus: 0.0,
            max_depth: None,
            build: KdBuild::default(),
        }
    }
}

/// The kd build strategy: a speed knob only, the traversal stays exact either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KdBuild {
    /// Every primitive boundary is a candidate (Wald & Havran 2006): the best SAH tree.
    Exact,
    /// Nodes with more than `exact_below` primitives evaluate the cost at `bins - 1` evenly
    /// spaced planes per axis (binned SAH after Wald 2007 and Shevtsov et al. 2007); smaller
    /// nodes use the exact sweep. Faster to build, slightly worse tree. `bins` is in
    /// [`BINS_RANGE`].
    Binned { bins: u32, exact_below: u32 },
}

impl KdBuild {
    /// Binned SAH with `bins` bins (in [`BINS_RANGE`]) above [`EXACT_BELOW`] primitives.
    pub fn binned(bins: u32) -> Result<Self, ParamError> {
        let b = KdBuild::Binned {
            bins,
            exact_below: EXACT_BELOW as u32,
        };
        b.validate().map(|()| b)
    }

    /// Whether the strategy is valid: a binned build's `bins` in [`BINS_RANGE`].
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            KdBuild::Binned { bins, .. } if !BINS_RANGE.contains(&bins) => {
                Err(ParamError::new(format!(
                    "bins must be an integer in {}..={}, found {bins}",
                    BINS_RANGE.start(),
                    BINS_RANGE.end()
                )))
            }
            _ => Ok(()),
        }
    }
}

impl Default for KdBuild {
    /// Binned SAH with [`DEFAULT_BINS`] bins above [`EXACT_BELOW`] primitives.
    fn default() -> Self {
        KdBuild::Binned {
            bins: DEFAULT_BINS,
            exact_below: EXACT_BELOW as u32,
        }
    }
}

impl std::str::FromStr for KdBuild {
    type Err = ParamError;
    /// `exact`, `binned` ([`DEFAULT_BINS`] bins, the default build) or `binned:BINS` with
    /// BINS in [`BINS_RANGE`].
    fn from_str(s: &str) -> Result<Self, ParamError> {
        match s.split_once(':') {
            None if s == "exact" => Ok(KdBuild::Exact),
            None if s == "binned" => KdBuild::binned(DEFAULT_BINS),
            Some(("binned", n)) => match n.parse::<u32>() {
                Ok(bins) => KdBuild::binned(bins),
                _ => Err(ParamError::new(format!(
                    "bins must be an integer in {}..={}, found '{n}'",
                    BINS_RANGE.start(),
                    BINS_RANGE.end()
                ))),
            },
            _ => Err(ParamError::new(format!(
                "unknown kd build '{s}' (expected exact, binned or binned:BINS)"
            ))),
        }
    }
}

impl std::fmt::Display for KdBuild {
    /// The form [`KdBuild::from_str`](std::str::FromStr::from_str) reads: `exact` or
    /// `binned:BINS` (the threshold `exact_below` has no spelling; it is [`EXACT_BELOW`] when
    /// parsed).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KdBuild::Exact => f.write_str("exact"),
            KdBuild::Binned { bins, .. } => write!(f, "binned:{bins}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kd_build_names_and_one_default() {
        assert_eq!("exact".parse(), Ok(KdBuild::Exact));
        // `binned` alone is the default build, and the default prints as what parses to it.
        assert_eq!("binned".parse(), Ok(KdBuild::default()));
        assert_eq!(KdParams::default().build, KdBuild::default());
        assert_eq!(
            KdBuild::default().to_string().parse(),
            Ok(KdBuild::default())
        );
        assert_eq!(
            KdBuild::default().to_string(),
            format!("binned:{DEFAULT_BINS}")
        );
        assert_eq!("binned:8".parse(), KdBuild::binned(8));
        assert_eq!(KdBuild::Exact.to_string(), "exact");
        for bad in [
            "binned:1",
            "binned:x",
            "binned:",
            "binned:1025",
            "sah",
            "exact:3",
        ] {
            let e = bad.parse::<KdBuild>().unwrap_err();
            assert!(!e.to_string().is_empty(), "{bad}");
        }
        assert!(KdBuild::binned(1)
            .unwrap_err()
            .to_string()
            .contains("2..=1024"));
    }

    #[test]
    fn constructors_check_their_options() {
        assert_eq!(
            KdParams::new(15.0, 20.0, 0.0, None, KdBuild::default()),
            Ok(KdParams::default())
        );
        assert_eq!(BspParams::new(None, 4), Ok(BspParams::default()));
        assert_eq!(KdParams::exact().build, KdBuild::Exact);
        AccelParams::default().validate().unwrap();
        let bad_kd = [
            (0.0, 20.0, 0.0, None, "C_T"),
            (15.0, f32::INFINITY, 0.0, None, "C_I"),
            (15.0, 20.0, 1.5, None, "empty bonus"),
            (15.0, 20.0, f32::NAN, None, "empty bonus"),
            (15.0, 20.0, 0.0, Some(99), "max depth"),
        ];
        for (c_t, c_i, bonus, depth, what) in bad_kd {
            let e = KdParams::new(c_t, c_i, bonus, depth, KdBuild::Exact).unwrap_err();
            assert!(e.to_string().contains(what), "{e}");
        }
        let binned_1 = KdBuild::Binned {
            bins: 1,
            exact_below: 32,
        };
        assert!(KdParams::new(15.0, 20.0, 0.0, None, binned_1).is_err());
        assert!(BspParams::new(None, 0)
            .unwrap_err()
            .to_string()
            .contains("min prims"));
        assert!(BspParams::new(Some(61), 4).is_err());
        assert_eq!(
            BspParams::STATS_COSTS,
            (KdParams::DEFAULT_C_T, KdParams::DEFAULT_C_I)
        );
    }
}
