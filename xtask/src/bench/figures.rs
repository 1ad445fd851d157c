//! The bench's figures and how a cell prints them: the median and spread of repeated runs,
//! the machine a run was measured on, seconds and rates to three significant figures. A leaf:
//! it knows nothing of the bench, the peers or the reports that use it.

use serde::{Deserialize, Serialize};

/// Median, minimum and maximum of repeated measurements.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    /// Of a non-empty list (the median of an even count is the mean of the middle two).
    pub fn of(values: &[f64]) -> Spread {
        assert!(!values.is_empty(), "a spread of no values");
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Spread {
            median,
            min: v[0],
            max: v[n - 1],
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Machine {
    /// Worker threads of the rayon pool the bench ran on.
    pub threads: u32,
    /// `std::thread::available_parallelism`.
    pub cores: u32,
    pub cpu: String,
    /// UTC, when the runs ended.
    pub date: String,
    /// `/proc/loadavg` (1, 5, 15 min) before and after the runs.
    pub load_before: [f64; 3],
    pub load_after: [f64; 3],
    /// `git rev-parse --short HEAD` when the runs started (`+dirty`: tracked files changed).
    pub git_commit: String,
    /// A debug build's times mean nothing; `cargo xtask` builds in release.
    pub debug_build: bool,
}

/// Seconds for a table cell: three significant figures, whole seconds from 100 s, with hours
/// and minutes from an hour on.
pub fn secs(s: f64) -> String {
    if s >= 3600.0 {
        let m = (s / 60.0).round() as u64;
        format!("{s:.0} ({} h {} min)", m / 60, m % 60)
    } else if s >= 100.0 {
        format!("{s:.0}")
    } else if s >= 10.0 {
        format!("{s:.1}")
    } else if s >= 1.0 {
        format!("{s:.2}")
    } else if s >= 0.001 {
        format!("{s:.3}")
    } else {
        format!("{s:.1e}")
    }
}

/// [`secs`] without the hours and minutes.
pub fn short_secs(s: f64) -> String {
    let t = secs(s);
    match t.split_once(' ') {
        Some((n, _)) => n.to_string(),
        None => t,
    }
}

/// Three significant figures (for rates).
pub fn sig3(x: f64) -> String {
    if !(x > 0.0) || x >= 100.0 {
        format!("{x:.0}")
    } else {
        let digits = (2 - x.log10().floor() as i32).clamp(0, 9) as usize;
        format!("{x:.digits$}")
    }
}
