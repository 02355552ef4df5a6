//! `springnet accuracy`: every integrator on a ladder of timesteps, cost against error; or
//! where the protocol fails (`--scan`), each integrator's stability limit (`--stability`), or a
//! scheme against the paper's over a grid (`--grid`).

use super::args::SceneArgs;
use super::{Exit, Failure};
use clap::Args;
use springnet::integrate::IntegratorKind;
use springnet::protocol::modulus::{ModulusTimes, SAMPLE_INTERVAL_TAU};
use springnet::scene::RunConfig;
use springnet::study::accuracy::{GridOptions, LadderOptions, ScanParameter};
use springnet::workflow::accuracy;
use std::path::PathBuf;

/// Flags of `springnet accuracy`.
#[derive(Args, Debug)]
pub struct AccuracyArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Integrators to compare.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "lammps,gjf,baoab,bd"
    )]
    pub integrators: Vec<IntegratorKind>,
    /// Timesteps (tau), comma-separated; each must divide the scene's --break-interval and
    /// --thermo-interval (the runs keep those times in tau).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.00025,0.0005,0.001,0.002,0.004,0.005,0.01,0.0125,0.02,0.025"
    )]
    pub dt_ladder: Vec<f64>,
    /// Networks per point.
    #[arg(long, default_value_t = 4)]
    pub seeds: u64,
    /// Simulated time of each run at rest (tau).
    #[arg(long, default_value_t = 20.0)]
    pub rest_tau: f64,
    /// Strains where broken fractions are compared, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.1,0.2")]
    pub broken_at: Vec<f64>,
    /// Instead of the timestep ladder, scan where the protocol fails: `break-every` (steps
    /// between rupture checks) or `erate` (strain rate), over --values and --tstars.
    #[arg(long, value_enum)]
    pub scan: Option<springnet::study::accuracy::ScanParameter>,
    /// Values of the scanned parameter, comma-separated [default: 1,10,100,1000 for
    /// break-every; 0.0005,0.001,0.002,0.005,0.01 for erate].
    #[arg(long, value_delimiter = ',')]
    pub values: Vec<f64>,
    /// Temperatures of the scan or the grid, comma-separated (melting is lambda^2/2 = 4.5e-4 at
    /// lambda 0.03) [default: 1e-6,1e-5,1e-4,4.5e-4 for --scan; 1e-7,1e-6,1e-5,1e-4,3e-4 for --grid;
    /// 1e-8,1e-6,1e-4,1e-3,1e-2 for --grid --unbreakable and --grid --modulus].
    #[arg(long, value_delimiter = ',')]
    pub tstars: Vec<f64>,
    /// Instead of the ladder, validate the scene's scheme (say --scheme fast, or --integrator gjf
    /// --dt 0.005) against the paper's (lammps at dt = 0.001, times kept in tau) on peak stress,
    /// phi_p and failure strain, over --tstars x --p-values with --seeds networks each, paired by
    /// network, each grid point with networks of its own. Runs stop at failure, at the latest at
    /// --max-strain (give 1.0 so that every network fails). With --unbreakable: the stress at
    /// 10, 30, 60 and 100 % of --max-strain instead (each averaged over +-1 % of it). Writes
    /// grid.csv and grid.md; exit 1 if a row or an observable's combined z over the grid differs
    /// (Holm, --alpha) by more than --margin-sd, or if a row has fewer than two pairs to compare.
    #[arg(long, conflicts_with_all = ["scan", "stability"])]
    pub grid: bool,
    /// With --grid: run the linear modulus protocol (`springnet modulus`: 100 tau to equilibrate,
    /// --modulus-average to average, at strain 0 and at 0.015) instead of the deformation, and
    /// compare Young's modulus E and Gamma_mech. Bonds do not break in it.
    #[arg(long, requires = "grid")]
    pub modulus: bool,
    /// Averaging time of --modulus at each strain, tau (the paper's 1900 by default; the
    /// comparison of two schemes holds at any length both share).
    #[arg(
        long,
        default_value_t = 1900.0,
        value_name = "TAU",
        requires = "modulus"
    )]
    pub modulus_average: f64,
    /// Bond probabilities of the grid, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.55,0.65,0.75,0.9")]
    pub p_values: Vec<f64>,
    /// Family-wise error rate of the grid's verdict.
    #[arg(long, default_value_t = 0.05, value_name = "A")]
    pub alpha: f64,
    /// Equivalence margin of the grid, in standard deviations of the paper's ensemble (network
    /// to network): a difference the grid finds but shows to be smaller does not fail it.
    /// (`compare` and `crosscheck` take `--margin`, a fraction of each quantity's scale.)
    #[arg(long, default_value_t = springnet::study::accuracy::GRID_MARGIN_SD, value_name = "SD")]
    pub margin_sd: f64,
    /// Instead of the ladder, bisect each integrator's largest stable dt on the full lattice and
    /// on the scene's diluted network (stability.csv), against the analytic limits.
    #[arg(long, conflicts_with = "scan")]
    pub stability: bool,
    /// Output folder for accuracy.csv and accuracy.svg (scan.csv and scan.svg with --scan).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print only errors and the files written (no tables, no progress line).
    #[arg(long)]
    pub quiet: bool,
    /// Instead of running, redraw DIR/accuracy.svg from the ladder's DIR/accuracy.csv (--out DIR).
    #[arg(long, conflicts_with_all = ["scan", "stability", "grid"])]
    pub replot: bool,
}

/// `springnet accuracy`.
pub fn main(args: AccuracyArgs) -> Result<(), Failure> {
    if args.replot {
        let svg = accuracy::replot(&args.out).map_err(Failure::input)?;
        println!("wrote {}", svg.display());
        return Ok(());
    }
    let scene = args.scene.scene().map_err(Failure::input)?;
    scene
        .refuse_noise_seed("accuracy")
        .and_then(|()| scene.refuse_quasistatic("accuracy"))
        .map_err(Failure::input)?;
    let base = scene.validate().map_err(Failure::input)?;
    if base.tstar <= 0.0 {
        return Err(Failure::input(anyhow::anyhow!(
            "--tstar {}: the equilibrium errors need T* > 0",
            base.tstar
        )));
    }
    if let Some(parameter) = args.scan {
        return scan(&base, parameter, &args);
    }
    if args.grid {
        return grid(&base, &args);
    }
    if args.stability {
        return stability(&base, &args);
    }
    ladder(&base, &args)
}

/// The timestep ladder.
fn ladder(base: &RunConfig, args: &AccuracyArgs) -> Result<(), Failure> {
    let mut dts = args.dt_ladder.clone();
    if dts.iter().any(|&d| !(d > 0.0 && d.is_finite())) {
        return Err(Failure::input(anyhow::anyhow!(
            "--dt-ladder: every timestep must be finite and > 0"
        )));
    }
    dts.sort_by(f64::total_cmp);
    for &kind in &args.integrators {
        for &dt in &dts {
            base.at_timestep(kind, dt)
                .map_err(|e| Failure::input(anyhow::anyhow!("--dt-ladder {dt}: {e}")))?;
        }
    }
    if args.seeds < 2 || args.rest_tau <= 0.0 {
        return Err(Failure::input(anyhow::anyhow!(
            "--seeds must be >= 2 and --rest-tau > 0"
        )));
    }
    let opts = LadderOptions {
        integrators: args.integrators.clone(),
        dts,
        seeds: args.seeds,
        rest_tau: args.rest_tau,
        broken_at: args.broken_at.clone(),
    };
    if !args.quiet {
        eprintln!(
            "running {} integrators x {} timesteps x {} networks x 2 runs ...",
            opts.integrators.len(),
            opts.dts.len(),
            opts.seeds
        );
    }
    let rows = accuracy::ladder(base, &opts, &args.out).map_err(Failure::input)?;
    if !args.quiet {
        println!(
            "{:<8} {:>9} {:>8} {:>10} {:>10} {:>10} {:>8}",
            "method", "dt", "ns/a-s", "T_err", "conf_err", "peak/SEM", "stable"
        );
        for r in &rows {
            println!(
                "{:<8} {:>9} {:>8.2} {:>10.4} {:>10.4} {:>10.2} {:>8}",
                r.integrator,
                r.dt,
                r.ns_per_atom_step,
                r.temperature_error,
                r.config_error,
                r.peak_stress_error,
                r.stable
            );
        }
    }
    println!(
        "wrote {} and {}",
        args.out.join("accuracy.csv").display(),
        args.out.join("accuracy.svg").display()
    );
    Ok(())
}

/// `springnet accuracy --stability`.
fn stability(base: &RunConfig, args: &AccuracyArgs) -> Result<(), Failure> {
    let rows = accuracy::stability(base, &args.integrators, args.rest_tau, &args.out)
        .map_err(Failure::input)?;
    if !args.quiet {
        println!(
            "{:<8} {:>5} {:>12} {:>12} {:>12} {:>7}",
            "method", "p", "stable dt", "unstable dt", "analytic", "ratio"
        );
        for r in &rows {
            println!(
                "{:<8} {:>5} {:>12.5} {:>12.5} {:>12.5} {:>7.3}",
                r.integrator,
                r.p,
                r.largest_stable_dt,
                r.smallest_unstable_dt,
                r.analytic_limit,
                r.ratio
            );
        }
    }
    println!("wrote {}", args.out.join("stability.csv").display());
    Ok(())
}

/// `springnet accuracy --scan`.
fn scan(base: &RunConfig, parameter: ScanParameter, args: &AccuracyArgs) -> Result<(), Failure> {
    let tstars = if args.tstars.is_empty() {
        vec![1e-6, 1e-5, 1e-4, 4.5e-4]
    } else {
        args.tstars.clone()
    };
    let values = if !args.values.is_empty() {
        args.values.clone()
    } else {
        match parameter {
            ScanParameter::BreakEvery => vec![1.0, 10.0, 100.0, 1000.0],
            ScanParameter::Erate => vec![0.0005, 0.001, 0.002, 0.005, 0.01],
        }
    };
    if values
        .iter()
        .chain(&tstars)
        .any(|v| !(v.is_finite() && *v >= 0.0))
        || values.iter().any(|&v| v <= 0.0)
    {
        return Err(Failure::input(anyhow::anyhow!(
            "--values and --tstars must be finite, values > 0 and temperatures >= 0"
        )));
    }
    let rows = accuracy::scan(base, parameter, &values, &tstars, args.seeds, &args.out)
        .map_err(Failure::input)?;
    if !args.quiet {
        println!(
            "{:>10} {:>9} {:>12} {:>10} {:>10}",
            "value", "T*", "peak", "sem", "broken"
        );
        for r in &rows {
            println!(
                "{:>10} {:>9.1e} {:>12.6} {:>10.2e} {:>10.4}",
                r.value, r.tstar, r.peak_stress, r.peak_stress_sem, r.broken_fraction_final
            );
        }
    }
    println!(
        "wrote {} and {}",
        args.out.join("scan.csv").display(),
        args.out.join("scan.svg").display()
    );
    Ok(())
}

/// `springnet accuracy --grid`.
fn grid(scheme: &RunConfig, args: &AccuracyArgs) -> Result<(), Failure> {
    let tstars = match (args.tstars.is_empty(), scheme.break_stretch) {
        (false, _) => args.tstars.clone(),
        (true, _) if args.modulus => vec![1e-8, 1e-6, 1e-4, 1e-3, 1e-2],
        (true, Some(_)) => vec![1e-7, 1e-6, 1e-5, 1e-4, 3e-4],
        (true, None) => vec![1e-8, 1e-6, 1e-4, 1e-3, 1e-2],
    };
    if args.modulus
        && !(args.modulus_average >= SAMPLE_INTERVAL_TAU && args.modulus_average.is_finite())
    {
        return Err(Failure::input(anyhow::anyhow!(
            "--modulus-average {}: must be a time in tau of at least one sample interval ({} tau)",
            args.modulus_average,
            SAMPLE_INTERVAL_TAU
        )));
    }
    let modulus = args.modulus.then(|| ModulusTimes {
        equilibrate_tau: args.scene.equilibrate.unwrap_or(100.0),
        average_tau: args.modulus_average,
        ..ModulusTimes::PAPER
    });
    if tstars.iter().any(|t| !(t.is_finite() && *t >= 0.0))
        || args.p_values.iter().any(|p| !(0.0..=1.0).contains(p))
    {
        return Err(Failure::input(anyhow::anyhow!(
            "--tstars must be finite and >= 0, --p-values in [0, 1]"
        )));
    }
    if args.seeds < 2
        || !(args.alpha > 0.0 && args.alpha < 1.0)
        || !(args.margin_sd >= 0.0 && args.margin_sd.is_finite())
    {
        return Err(Failure::input(anyhow::anyhow!(
            "--seeds must be >= 2, --alpha in (0, 1) and --margin-sd finite and >= 0"
        )));
    }
    let name = match scheme.scheme {
        Some(s) => format!(
            "{} ({:?} at dt = {})",
            s.spec().name,
            scheme.integrator,
            scheme.dt
        )
        .to_lowercase(),
        None => format!("{:?} at dt = {}", scheme.integrator, scheme.dt).to_lowercase(),
    };
    let opts = GridOptions {
        tstars,
        p_values: args.p_values.clone(),
        seeds: args.seeds,
        modulus,
    };
    if !args.quiet {
        eprintln!(
            "running {name} and the paper's scheme on {} x {} grid points x {} networks ({}) ...",
            opts.tstars.len(),
            opts.p_values.len(),
            opts.seeds,
            match (modulus, scheme.break_stretch) {
                (Some(m), _) => format!(
                    "the modulus protocol, {} + {} tau at each strain, E and Gamma_mech",
                    m.equilibrate_tau, m.average_tau
                ),
                (None, Some(_)) => format!("rupture checks every {} tau", scheme.break_interval),
                (None, None) => format!(
                    "unbreakable, the stress at {:?} of strain {}",
                    springnet::study::accuracy::UNBREAKABLE_STRAIN_FRACTIONS,
                    scheme.max_strain
                ),
            }
        );
    }
    let report = accuracy::grid(scheme, &opts, args.alpha, args.margin_sd, &name, &args.out)
        .map_err(Failure::input)?;
    print!("{}", report.markdown);
    println!(
        "wrote {} and {}",
        args.out.join("grid.csv").display(),
        args.out.join("grid.md").display()
    );
    if report.verdict.agree {
        Ok(())
    } else {
        Err(Failure {
            exit: Exit::Differs,
            error: anyhow::anyhow!(
                "{name} differs from the paper's scheme somewhere on the grid (grid.md)"
            ),
        })
    }
}
