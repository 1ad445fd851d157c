//! Repository automation (the cargo-xtask pattern): `cargo xtask <command>`.
//!
//! Heavy, measured runs live here rather than in the test suite: they report figures, and the
//! tests stay quick.

use clap::{Parser, Subcommand};

mod scaling;

#[derive(Parser, Debug)]
#[command(name = "xtask", about = "sahara repository tasks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Times kd-tree builds on random triangle soups of growing size and fits the exponent.
    KdScaling(scaling::Args),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::KdScaling(args) => scaling::run(&args),
    }
}
