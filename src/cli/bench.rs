//! `springnet bench`: the native solver against LAMMPS on identical decks, side by side
//! ([`springnet::study::bench`]). Measures; asserts nothing.

use super::Failure;
use clap::Args;
use springnet::study::bench::{bench, BenchOptions};
use std::path::PathBuf;

/// Flags of `springnet bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Lattice sizes L, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "32,64,128,256,512,1024")]
    pub sizes: Vec<usize>,
    /// Atom-steps per measurement (steps = this / L^2, at least 200).
    #[arg(long, default_value_t = 4e8)]
    pub atom_steps: f64,
    /// Native only (no LAMMPS runs).
    #[arg(long)]
    pub skip_lammps: bool,
    /// Markdown report to write.
    #[arg(long, default_value = "docs/performance.md")]
    pub report: PathBuf,
    /// Lattice sizes of the time-to-answer table (wall seconds per simulated tau: LAMMPS with the
    /// paper's scheme, LAMMPS's own gjf at the fast path's dt, the native mirror, the native fast
    /// path), comma-separated; the flag alone (no sizes) skips it.
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "64,128,256,512")]
    pub answer_sizes: Vec<usize>,
    /// Rounds of the time-to-answer tables (at least 1): each way runs once per round, in
    /// alternating order, and the tables give each way's median and the median of the rounds'
    /// ratios (one round is at the mercy of the machine's drift between the ways).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    pub answer_rounds: u64,
    /// Lattice sizes of the time-to-answer table at figure S4's strongest friction, damp = 0.01
    /// (the fast path's smallest validated damping time), comma-separated; the flag alone skips it.
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "128")]
    pub strong_friction_sizes: Vec<usize>,
    /// Lattice sizes of the two-thread table (one fast-path run on 1 and on 2 threads, in
    /// alternating pairs), comma-separated; the flag alone skips it.
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "512,1024")]
    pub thread_sizes: Vec<usize>,
    /// Alternating pairs of 1- and 2-thread runs per size of the two-thread table.
    #[arg(long, default_value_t = 5)]
    pub thread_pairs: usize,
    /// Print only the file written (the tables go to the report all the same).
    #[arg(long)]
    pub quiet: bool,
    /// Also time the whole figure-1(b) fracture run (L = 128 to failure) natively both ways
    /// (minutes); LAMMPS's time for it is the measured rate times the same simulated time.
    #[arg(long)]
    pub figure_run: bool,
}

/// `springnet bench`.
pub fn main(args: BenchArgs) -> Result<(), Failure> {
    let options = BenchOptions {
        sizes: args.sizes,
        atom_steps: args.atom_steps,
        skip_lammps: args.skip_lammps,
        report: args.report,
        answer_sizes: args.answer_sizes,
        answer_rounds: args.answer_rounds as usize,
        figure_run: args.figure_run,
        strong_friction_sizes: args.strong_friction_sizes,
        thread_sizes: args.thread_sizes,
        thread_pairs: args.thread_pairs,
        exe: std::env::current_exe().map_err(Failure::input)?,
    };
    let quiet = args.quiet;
    let print_line = |line: &str| {
        if !quiet {
            println!("{line}");
        }
    };
    let report = bench(&options, &print_line).map_err(Failure::input)?;
    println!("wrote {}", report.display());
    Ok(())
}
