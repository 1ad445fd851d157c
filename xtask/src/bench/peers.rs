//! `cargo xtask bench --peers`: sahara against the peer renderers of `../shared/peers`
//! (POV-Ray 3.7 and the Whitted renderer on Embree 3) on the same NFF files, the same job.
//!
//! Each renderer runs as a child process on the scene file the peers read (the paper's scenes
//! are `assets/generated/{ships,tree,balls}.nff`, as `cargo xtask scenes` writes them; they are
//! checked byte for byte against a fresh generation and rewritten when missing or stale; reduced
//! scenes go to `<out>/peers/`), once per repeat, right after sahara's in-process Table 2 runs of
//! that repeat, so that drift of the shared machine hits all of them alike:
//!
//! - sahara: the `render` binary (`--accel bsp` and `--accel kd`, `--linear-png`, `--stats`),
//!   for its peak memory, its process time and the image the peers are compared with;
//! - POV-Ray: `povray` on the SDL `nff2pov.py` makes of the file (`max_trace_level` = depth + 1);
//! - Embree: `embree_whitted` (built by `build_embree.sh`).
//!
//! Every child runs under `/usr/bin/time -v` (peak resident set size) when it is there. The peers'
//! own parse, build and render times are read from what they print, as `run_bench.sh` reads them
//! ([`parse_povray`], [`parse_embree`]); sahara's build and render are the in-process Table 2
//! medians of the same run (the `render` binary's own figures are kept beside them).
//!
//! A peer that is not installed is left out with a one-line hint; `--peers` never fails for
//! that. One that is installed and fails is an error.

mod parse;
mod run;
pub mod table;

pub use run::{Options, Peers};
pub use table::Job;

#[cfg(test)]
mod tests;
