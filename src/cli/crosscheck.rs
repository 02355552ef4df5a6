//! `springnet crosscheck`: the same networks natively and in LAMMPS with independent thermal
//! noise, then the statistical comparison of the two sets (`DIR/native/`, `DIR/lammps/`).

use super::args::SceneArgs;
use super::compare::verdict;
use super::{progress_bar, Failure};
use clap::Args;
use springnet::compare::comparison::CompareOptions;
use springnet::compare::report::{text_table, verdict_text};
use springnet::integrate::IntegratorKind;
use springnet::lammps::runner::Lammps;
use springnet::protocol::fracture::Perturbation;
use springnet::rundir::StopSignal;
use springnet::workflow::crosscheck::{crosscheck, lammps_side, Crosscheck, CrosscheckError};
use std::path::PathBuf;

/// Flags of `springnet crosscheck`.
#[derive(Args, Debug)]
pub struct CrosscheckArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Number of networks (seeds --seed, --seed + 1, ...), each run once per engine.
    #[arg(long, default_value_t = 16, value_name = "N")]
    pub seeds: u64,
    /// MPI ranks of each LAMMPS run.
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub np: usize,
    /// Runs at once [default: the number of cores].
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// The LAMMPS executable [default: lmp on the PATH].
    #[arg(long, value_name = "PATH")]
    pub lmp: Option<PathBuf>,
    /// Family-wise error rate over all tests (Holm).
    #[arg(long, default_value_t = 0.05, value_name = "A")]
    pub alpha: f64,
    /// Equivalence margin, as a fraction of each quantity's scale.
    #[arg(long, default_value_t = 0.05, value_name = "F")]
    pub margin: f64,
    /// Strain bin width.
    #[arg(long, default_value_t = 0.01, value_name = "S")]
    pub bin: f64,
    /// Also say how many networks per set would detect a difference of PCT % of each headline
    /// observable (peak stress, phi_p, failure strain, final broken fraction, temperature, the
    /// stress curve), from the spreads measured here: a planning answer.
    #[arg(long, value_name = "PCT", value_parser = super::args::percent)]
    pub resolve: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Integrator of the LAMMPS side: lammps (fix nve + fix langevin) or gjf (fix langevin ...
    /// gjf vhalf) [default: the native side's, --integrator or the --scheme's].
    #[arg(long, value_name = "INTEGRATOR", value_parser = lammps_integrator())]
    pub lammps_integrator: Option<IntegratorKind>,
    /// Timestep of the LAMMPS side, tau [default: the native side's]. Both sides keep the
    /// scene's times in tau (rupture checks and trace rows every --break-interval and
    /// --thermo-interval), so e.g. native `--scheme fast` against `--lammps-integrator lammps
    /// --lammps-dt 0.001` tests the fast path against the paper's LAMMPS.
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub lammps_dt: Option<f64>,
    /// Validation only: multiply the native spring constant (the stress unit stays the scene's mu).
    #[arg(long, hide = true, default_value_t = 1.0)]
    pub perturb_spring: f64,
    /// Validation only: native rupture stretch lambda instead of the scene's.
    #[arg(long, hide = true)]
    pub perturb_lambda: Option<f64>,
    /// Validation only: multiply the native damping time (0.5 = twice the friction).
    #[arg(long, hide = true, default_value_t = 1.0)]
    pub perturb_damp: f64,
    /// Validation only: native steps between rupture checks.
    #[arg(long, hide = true)]
    pub perturb_break_every: Option<u64>,
    /// Output folder: native/ and lammps/ run sets, report.md, comparison.csv, charts.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The integrators LAMMPS has a deck for: lammps and gjf.
fn lammps_integrator() -> impl clap::builder::TypedValueParser<Value = IntegratorKind> {
    use clap::builder::PossibleValue;
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new([
        PossibleValue::new("lammps").help("LAMMPS's fix nve + fix langevin (the mirror's scheme)"),
        PossibleValue::new("gjf").help("LAMMPS's fix langevin ... gjf vhalf"),
    ])
    .map(|name| match name.as_str() {
        "gjf" => IntegratorKind::Gjf,
        _ => IntegratorKind::Lammps,
    })
}

/// `springnet crosscheck`.
pub fn main(args: CrosscheckArgs) -> Result<(), Failure> {
    let scene = args.scene.scene().map_err(Failure::input)?;
    scene
        .refuse_noise_seed("crosscheck")
        .and_then(|()| scene.refuse_quasistatic("crosscheck"))
        .map_err(Failure::input)?;
    let native = scene.validate().map_err(Failure::input)?;
    let lammps_side =
        lammps_side(&native, args.lammps_integrator, args.lammps_dt).map_err(Failure::input)?;
    if args.seeds < 2 {
        return Err(Failure::input(CrosscheckError::TooFewSeeds(args.seeds)));
    }
    let lammps = Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?;
    let cores = springnet::study::machine::cores();
    // SIGINT / SIGTERM: the runs under way stop (LAMMPS with its ranks), say interrupted in
    // their status.json, and no new run starts; a rerun keeps the finished runs.
    let stop = StopSignal::install().map_err(Failure::input)?;
    let bar = progress_bar(args.quiet, 2 * args.seeds, "runs");
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let check = Crosscheck {
        native,
        lammps_side,
        seeds: args.seeds,
        lammps: &lammps,
        perturbation: Perturbation {
            spring_factor: args.perturb_spring,
            break_stretch: args.perturb_lambda,
            damp_factor: args.perturb_damp,
            break_every: args.perturb_break_every,
        },
        jobs: args.jobs.unwrap_or(cores).max(1),
        options: CompareOptions {
            alpha: args.alpha,
            margin: args.margin,
            bin: args.bin,
            resolve: args.resolve.map(|pct| pct / 100.0),
        },
        stop: &stop,
        on_run_ended: Some(&tick),
        out: args.out.clone(),
    };
    let result = crosscheck(&check);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let outcome = match result {
        Ok(outcome) => outcome,
        Err(e @ CrosscheckError::Stopped { .. }) => {
            let context = format!("stopped by {}", stop.name());
            return Err(Failure::stopped(
                &stop,
                anyhow::Error::new(e).context(context),
            ));
        }
        Err(e) => return Err(Failure::input(e)),
    };
    for f in &outcome.failures {
        eprintln!("springnet: failed: {f}");
    }
    let cmp = &outcome.comparison;
    print!("{}", text_table(cmp));
    print!("{}", verdict_text(cmp));
    println!(
        "native: {}\nLAMMPS: {}",
        outcome.native.describe(),
        outcome.lammps.describe()
    );
    println!("report: {}", args.out.join("report.md").display());
    if !outcome.failures.is_empty() {
        return Err(Failure::input(anyhow::anyhow!(
            "{} of {} runs failed (kept the others): {}",
            outcome.failures.len(),
            outcome.runs,
            outcome.failures.join("; ")
        )));
    }
    verdict(cmp, "native and LAMMPS differ")
}
