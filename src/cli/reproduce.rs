//! `springnet reproduce FIGURE`: the paper's grid for one figure, run here (resumable) or
//! written as Slurm arrays, then its panels and tables ([`springnet::workflow::reproduce`]).

use super::sweep::Emit;
use super::Failure;
use clap::builder::{PossibleValue, PossibleValuesParser};
use clap::Args;
use clap::ValueEnum;
use springnet::rundir::StopSignal;
use springnet::scene::{ProtocolKind, Scheme};
use springnet::study::paper::estimate::{hours, EstimateError, Estimator, PartEstimate};
use springnet::study::paper::jobs::Settings;
use springnet::study::paper::run::PartRun;
use springnet::study::paper::{Figure, PaperError, Scale};
use springnet::study::sweep::slurm::shell_quote;
use springnet::study::Solver;
use springnet::workflow::reproduce::Reproduce;
use std::path::PathBuf;

/// Flags of `springnet reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// The figure, in the paper's order: linear (fig. 2), nonlinear (3), macro (4), damage (5),
    /// patterns (6), size (7), heterogeneity (8), driving (supplement S4); or all of them.
    #[arg(value_parser = figure_values())]
    pub figure: String,
    /// Networks per point, at most [default: the paper's]; the figures say so when fewer.
    #[arg(long, value_name = "N")]
    pub seeds: Option<u64>,
    /// Lattice sizes instead of the paper's, comma-separated; the figures say so. Each size
    /// keeps the network count the paper gives its size range (figure 7).
    #[arg(long, value_delimiter = ',', value_name = "L,...")]
    pub sizes: Vec<usize>,
    /// Only these bond probabilities of the figure's grid, comma-separated (figure 7: one
    /// (p, lambda) pair each); the figures say so.
    #[arg(long, value_delimiter = ',', value_name = "P,...")]
    pub p_values: Vec<f64>,
    /// fast: GJF at dt = 0.02 (0.01 at damp = 0.01), validated against the paper's scheme
    /// (docs/accuracy.md);
    /// paper: LAMMPS's scheme at dt = 0.001.
    #[arg(long, value_enum, default_value = "fast")]
    pub scheme: Scheme,
    /// dynamics: every part as the paper runs it; aqs: besides, the fracture runs' athermal
    /// reference as quasi-static fracture at T* = 0 (strain steps of 1e-3, FIRE to a largest
    /// force of 1e-4, the rupture rule one bond at a time; native only), against which figure
    /// 4(d)'s sigma_p / sigma_p,ath is drawn as well as against the lowest T*. macro only.
    #[arg(long, value_enum, default_value = "dynamics", value_name = "NAME")]
    pub protocol: ProtocolKind,
    /// LAMMPS's bond_coeff K of every spring, E = K (r - r0)^2 [default: mu / 2]; mu stays the
    /// unit of stress and T*. Its figures and pools are folders of their own (FIGURE_K1000,
    /// pool/..._K1000). At K = 1000 the parts run on the fast path at dt = 0.01 (validated
    /// there); at any other K every part runs the paper's scheme.
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub bond_coeff: Option<f64>,
    /// Solver of the runs and of the modulus points.
    #[arg(long, value_enum, default_value = "native")]
    pub engine: Solver,
    /// Runs at once of each sweep, networks at once of each modulus point [default: the number
    /// of cores; for modulus points in LAMMPS, divided by --np].
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// The LAMMPS executable (--engine lammps) [default: lmp on the PATH].
    #[arg(long, value_name = "PATH")]
    pub lmp: Option<PathBuf>,
    /// MPI ranks of each LAMMPS run (--engine lammps).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub np: usize,
    /// Write the plans and Slurm array scripts (and FIGURE/submit.sh) instead of running.
    #[arg(long, value_enum)]
    pub emit: Option<Emit>,
    /// Draw the figure from the runs already there (after a Slurm array), run nothing.
    #[arg(long, conflicts_with = "emit")]
    pub plot_only: bool,
    /// Print the grid, its runs and their estimated core-hours on this machine; run none of
    /// them. The estimate's calibration (three pairs of short native runs per lattice size and
    /// scheme) is cached in --out/calibration.json.
    #[arg(long)]
    pub dry_run: bool,
    /// No progress bars or messages.
    #[arg(long)]
    pub quiet: bool,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "runs/paper")]
    pub out: PathBuf,
}

/// `None` for a flag not given (an empty list).
fn nonempty<T: Clone>(v: &[T]) -> Option<Vec<T>> {
    (!v.is_empty()).then(|| v.to_vec())
}

/// `springnet reproduce`.
pub fn main(args: ReproduceArgs) -> Result<(), Failure> {
    let quiet = args.quiet;
    let note = |message: &str| {
        if !quiet {
            eprintln!("{message}");
        }
    };
    if args.figure == ALL && args.protocol == ProtocolKind::Aqs {
        return Err(Failure::input(PaperError::NoQuasistaticReference(
            "all (every figure)".into(),
        )));
    }
    let plans = figures(&args.figure)
        .into_iter()
        .map(|figure| request(&args, figure).plan())
        .collect::<Result<Vec<_>, _>>()
        .map_err(Failure::input)?;
    if args.dry_run {
        let stop = StopSignal::install().map_err(Failure::input)?;
        let mut estimator = Estimator::new(&args.out, &note, Some(stop.flag()));
        let mut all = Vec::new();
        for plan in &plans {
            let estimates = plan
                .estimate(&mut estimator)
                .map_err(|e| estimate_failure(e, &stop))?;
            print!("{}", plan.describe(estimates.as_deref()));
            match estimates {
                Some(estimates) => all.extend(estimates),
                None => {
                    println!("{NOT_ESTIMATED}");
                    return Ok(());
                }
            }
        }
        let total = PartEstimate::total(&all);
        let cores = springnet::study::machine::cores();
        println!(
            "total: {} core-hours ({} hours on this machine's {cores} cores); {}",
            hours(total.core_hours()),
            hours(total.core_hours() / cores as f64),
            total.describe()
        );
        return Ok(());
    }
    let stop = StopSignal::install().map_err(Failure::input)?;
    let mut estimator = Estimator::new(&args.out, &note, Some(stop.flag()));
    for plan in &plans {
        let started = std::time::Instant::now();
        let runs_here = !args.plot_only && args.emit.is_none();
        let estimates = match runs_here {
            true => {
                // Each figure's own estimate: the figures before it have run.
                estimator.forget_counted();
                let estimates = plan
                    .estimate(&mut estimator)
                    .map_err(|e| estimate_failure(e, &stop))?;
                let described = estimates
                    .as_deref()
                    .map(|e| PartEstimate::total(e).describe());
                note(&format!(
                    "{}: {}",
                    plan.request.figure.name(),
                    described.as_deref().unwrap_or(NOT_ESTIMATED)
                ));
                estimates
            }
            false => None,
        };
        if !args.plot_only {
            let exe = std::env::current_exe().map_err(Failure::input)?;
            let warn = |message: &str| eprintln!("springnet: warning: {message}");
            let run = PartRun {
                settings: &plan.request.settings,
                stop: &stop,
                exe: &exe,
                note: &note,
                warn: &warn,
            };
            match plan.run(&run) {
                Ok(Some(script)) => {
                    note(&format!(
                        "submit with: bash {}; then draw with: springnet {}",
                        script.display(),
                        plot_only_command(&args, plan.request.figure)
                    ));
                    continue;
                }
                Ok(None) => {}
                Err(e) => return Err(failure((e.is_stop(), e.is_numerical()), e, &stop)),
            }
        }
        let estimate = estimates.as_deref().map(|e| (e, estimator.calibration()));
        let figures = plan.draw(started, estimate).map_err(Failure::input)?;
        if !quiet {
            for f in &figures {
                println!("{}", f.display());
            }
        }
    }
    Ok(())
}

/// `reproduce FIGURE --plot-only` with the flags that shape the figure's grid, so that it draws
/// the parts the Slurm arrays ran.
fn plot_only_command(args: &ReproduceArgs, figure: Figure) -> String {
    let mut words = vec![
        "reproduce".to_string(),
        figure.name().to_string(),
        "--plot-only".into(),
    ];
    let list = |v: &[String]| v.join(",");
    if let Some(n) = args.seeds {
        words.extend(["--seeds".into(), n.to_string()]);
    }
    if !args.sizes.is_empty() {
        let sizes: Vec<String> = args.sizes.iter().map(|l| l.to_string()).collect();
        words.extend(["--sizes".into(), list(&sizes)]);
    }
    if !args.p_values.is_empty() {
        let p: Vec<String> = args.p_values.iter().map(|p| p.to_string()).collect();
        words.extend(["--p-values".into(), list(&p)]);
    }
    if args.scheme != Scheme::Fast {
        words.extend(["--scheme".into(), args.scheme.spec().name.to_string()]);
    }
    if args.protocol == ProtocolKind::Aqs {
        words.extend(["--protocol".into(), "aqs".into()]);
    }
    if let Some(k) = args.bond_coeff {
        words.extend(["--bond-coeff".into(), k.to_string()]);
    }
    if args.engine == Solver::Lammps {
        words.extend(["--engine".into(), "lammps".into()]);
    }
    words.extend(["--out".into(), args.out.display().to_string()]);
    let quoted: Vec<String> = words
        .iter()
        .map(|w| shell_quote(std::path::Path::new(w)))
        .collect();
    quoted.join(" ")
}

/// The figures `FIGURE` names: one, or every figure in the paper's order for `all`.
fn figures(name: &str) -> Vec<Figure> {
    match name {
        ALL => Figure::ALL.to_vec(),
        one => vec![Figure::from_str(one, true).expect("clap accepted only figure names")],
    }
}

/// The request for one figure from the flags.
fn request(args: &ReproduceArgs, figure: Figure) -> Reproduce {
    Reproduce {
        figure,
        scale: Scale {
            seeds: args.seeds,
            sizes: nonempty(&args.sizes),
            p: nonempty(&args.p_values),
        },
        scheme: args.scheme,
        quasistatic: args.protocol == ProtocolKind::Aqs,
        settings: Settings {
            jobs: args.jobs,
            solver: args.engine,
            np: args.np,
            lmp: args.lmp.clone(),
            emit: args.emit.is_some(),
            bond_coeff: args.bond_coeff,
        },
        out: args.out.clone(),
    }
}

/// What the estimate says of LAMMPS runs.
const NOT_ESTIMATED: &str = "estimate: not made for --engine lammps (the calibration times the \
                             native solver)";

/// The exit of an estimate that failed ([`failure`]).
fn estimate_failure(e: EstimateError, stop: &StopSignal) -> Failure {
    failure((e.is_stop(), e.is_numerical()), e, stop)
}

/// The exit of a failure that is `(stopped, numerical)`: stopped by a signal (130/143), a run
/// that became unstable (3), else bad input (2).
fn failure(
    (stopped, numerical): (bool, bool),
    e: impl std::error::Error + Send + Sync + 'static,
    stop: &StopSignal,
) -> Failure {
    if stopped {
        let context = format!("stopped by {}", stop.name());
        Failure::stopped(stop, anyhow::Error::new(e).context(context))
    } else if numerical {
        Failure::numerical(e)
    } else {
        Failure::input(e)
    }
}

/// `FIGURE`'s values: the figures' names and `all`.
fn figure_values() -> PossibleValuesParser {
    let mut values: Vec<PossibleValue> = Figure::ALL
        .iter()
        .filter_map(|f| f.to_possible_value())
        .collect();
    values.push(PossibleValue::new(ALL).help("Every figure, in the paper's order"));
    PossibleValuesParser::new(values)
}

const ALL: &str = "all";
