//! `springnet`: native simulations, LAMMPS decks and cross-checks of thermal spring networks.

mod cli;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Thermal fracture of elastic spring networks: a native solver that mirrors LAMMPS, LAMMPS
/// decks for the same scene, and statistical cross-checks between the two.
#[derive(Parser, Debug)]
#[command(name = "springnet", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Vector unit of the native spring kernels (their last bits depend on it; summary.json and
    /// checkpoints record the one used): auto = the best this CPU has. Force the one a run
    /// recorded to reproduce it bit for bit on another CPU.
    #[arg(long, global = true, value_name = "UNIT", default_value = "auto", value_parser = ["auto", "avx512", "avx2", "portable"])]
    isa: String,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the native solver on a scene (default: the paper's figure 1(b), on the paper's
    /// scheme unless --scheme fast).
    Run(cli::run::RunArgs),
    /// Write the LAMMPS deck (network.data + in.springnet) of a scene.
    Deck(cli::deck::DeckArgs),
    /// Write the deck, run LAMMPS on it, and read its output into the same run files.
    Lammps(cli::lammps::LammpsArgs),
    /// Read a deck that LAMMPS ran by hand back into trace.csv, broken.csv and summary.json.
    Import(cli::import::ImportArgs),
    /// Compare two sets of run folders statistically (exit 1 when they differ).
    Compare(cli::compare::CompareArgs),
    /// Run the same networks natively and in LAMMPS and compare them statistically.
    Crosscheck(cli::crosscheck::CrosscheckArgs),
    /// Speed against accuracy: every integrator on a ladder of timesteps.
    Accuracy(cli::accuracy::AccuracyArgs),
    /// Benchmark the native solver against LAMMPS on identical decks (measures, asserts nothing).
    Bench(cli::bench::BenchArgs),
    /// Linear modulus of the pruned network: E, Gamma_mech, dr_fluc (DIR/modulus.json).
    Modulus(cli::modulus::ModulusArgs),
    /// Recompute the descriptors of a run folder (DIR/analysis.json).
    Analyze(cli::analyze::AnalyzeArgs),
    /// Run a grid of scenes x seeds in parallel (resumable), or emit it as a Slurm job array.
    Sweep(cli::sweep::SweepArgs),
    /// Fit sigma_p(L) = (L/alpha)^(-beta) + sigma_inf with standard errors; L_min of the stress drop.
    FitSize(cli::fit_size::FitSizeArgs),
    /// Paper figures (SVG) from a sweep, modulus runs, or one run's network.
    Plot(cli::plot::PlotArgs),
    /// One figure of the paper at its own scale (or scaled down), on the fast scheme by default:
    /// its grid run, its panels drawn.
    Reproduce(cli::reproduce::ReproduceArgs),
}

/// The command line, with the help of the flags that mean something else in one command: the
/// scene flag --equilibrate is the equilibration at each strain in `modulus` (100 tau).
fn command() -> clap::Command {
    Cli::command().mut_subcommand("modulus", |modulus| {
        modulus.mut_arg("equilibrate", |arg| {
            arg.help("Equilibration at each strain before averaging, tau [default: 100]")
        })
    })
}

fn main() -> ExitCode {
    // Like any Unix tool: `springnet ... | head` ends quietly when head closes the pipe, instead
    // of a panic on the next print.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    let parsed = command()
        .try_get_matches()
        .and_then(|matches| Cli::from_arg_matches(&matches));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    if let Some(isa) = springnet::simd::Isa::from_name(&cli.isa) {
        if let Err(e) = isa.force() {
            eprintln!("springnet: error: {e}");
            return ExitCode::from(cli::Exit::BadInput as u8);
        }
    }
    let result = match cli.command {
        Command::Run(args) => cli::run::main(args),
        Command::Deck(args) => cli::deck::main(args),
        Command::Lammps(args) => cli::lammps::main(args),
        Command::Import(args) => cli::import::main(args),
        Command::Compare(args) => cli::compare::main(args),
        Command::Crosscheck(args) => cli::crosscheck::main(args),
        Command::Accuracy(args) => cli::accuracy::main(args),
        Command::Bench(args) => cli::bench::main(args),
        Command::Modulus(args) => cli::modulus::main(args),
        Command::Analyze(args) => cli::analyze::main(args),
        Command::Sweep(args) => cli::sweep::main(args),
        Command::FitSize(args) => cli::fit_size::main(args),
        Command::Plot(args) => cli::plot::main(args),
        Command::Reproduce(args) => cli::reproduce::main(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("springnet: error: {failure}");
            ExitCode::from(failure.exit as u8)
        }
    }
}
