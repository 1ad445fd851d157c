//! Build options and kinds shared by both precisions.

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

/// Build options of every accelerator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AccelParams {
    pub bsp: BspParams,
    pub kd: KdParams,
}

/// Options of the BSP build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BspParams {
    /// Depth limit; `None` takes [`default_max_depth`](crate::default_max_depth) of the primitive count.
    pub max_depth: Option<u32>,
    /// A node with at most this many primitives becomes a leaf.
    pub min_prims: u32,
}

impl Default for BspParams {
    /// Chosen by a sweep of depth 12..32 and min-prims 1..8 on ships, tree and balls
    /// (issue 3's note): the midpoint tree wastes levels on empty space, so deep trees win
    /// (render time falls until depth ~32 on tree and balls), and 4 primitives per leaf was
    /// as fast as 1 or 2 with a third of the nodes. `8 + 1.3 log2 N` gives 21, 31 and 33 on
    /// the three scenes, at the measured optimum.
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

/// The default (binned) kd build makes a leaf of a node whose best split would lower the tree's
/// SAH cost, per ray entering the root, by less than this (in the units of `C_T`, `C_I`):
/// `(C_I N - cost) S(node) / S(root) <= MIN_GAIN`. Without it the SAH keeps cutting slivers of
/// empty space off a few slanted triangles down to the depth limit: on the paper's tree, depths
/// 27 to 31 hold 560 000 of 885 000 nodes for 0.01 % of the SAH cost. Measured (1024x1024 and
/// 384x384 renders, interleaved): tree 885k -> 113k nodes, traversal steps per ray -1.4 %,
/// intersection tests +12 %, render time unchanged within noise (median -9 % at 1 thread);
/// balls 1.39M -> 0.89M nodes, steps -1.7 %, tests +8 %, render unchanged (median -3 %); 1e-5
/// costs tree +80 % tests. The exact build ([`KdBuild::Exact`]) keeps the paper's rule (a leaf
/// only when no plane beats `C_I N`).
///
/// That was 1e-6. Once the packet walk followed distances instead of points, a step cost less
/// against a test, and 2e-6 won (2 threads, 1024x1024, min of 11 interleaved runs): tree 119k ->
/// 88k nodes, tests +7.8 %, steps -0.5 %, build 0.090 -> 0.074 s, render 0.204 -> 0.200 s;
/// balls 918k -> 761k nodes, tests +6 %, steps -0.9 %, build 0.378 -> 0.355 s, render 0.926 ->
/// 0.896 s (min of 5); ships unchanged. 3e-6 and 4e-6 built faster still (tree 0.069 and
/// 0.063 s) but rendered slower (balls 0.951 s at 3e-6, tree 0.213 s at 4e-6).
pub const MIN_GAIN: f64 = 2e-6;

/// Options of the kd-tree build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdParams {
    /// Cost of one traversal step (`C_T`).
    pub c_t: f32,
    /// Cost of one ray/primitive intersection test (`C_I`).
    pub c_i: f32,
    /// Fraction of the cost taken off a split that leaves one side empty (and not flat);
    /// 0 gives the paper's cost exactly.
    pub empty_bonus: f32,
    /// Depth limit; `None` takes [`default_max_depth`](crate::default_max_depth) of the primitive count.
    pub max_depth: Option<u32>,
    /// How candidate planes are found.
    pub build: KdBuild,
}

impl Default for KdParams {
    fn default() -> Self {
        KdParams {
            c_t: 15.0,
            c_i: 20.0,
            empty_bonus: 0.0,
            max_depth: None,
            build: KdBuild::binned(DEFAULT_BINS),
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
    /// nodes use the exact sweep. Faster to build, slightly worse tree.
    Binned { bins: u32, exact_below: u32 },
}

impl KdBuild {
    /// Binned SAH with `bins` bins above [`EXACT_BELOW`] primitives.
    pub fn binned(bins: u32) -> Self {
        KdBuild::Binned {
            bins,
            exact_below: EXACT_BELOW as u32,
        }
    }
}

impl std::str::FromStr for KdBuild {
    type Err = String;
    /// `exact`, `binned` (32 bins) or `binned:BINS` with 2 <= BINS <= 1024.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once(':') {
            None if s == "exact" => Ok(KdBuild::Exact),
            None if s == "binned" => Ok(KdBuild::binned(32)),
            Some(("binned", n)) => match n.parse::<u32>() {
                Ok(bins) if (2..=1024).contains(&bins) => Ok(KdBuild::binned(bins)),
                _ => Err(format!("bins must be an integer in 2..=1024, found '{n}'")),
            },
            _ => Err(format!(
                "unknown kd build '{s}' (expected exact, binned or binned:BINS)"
            )),
        }
    }
}
