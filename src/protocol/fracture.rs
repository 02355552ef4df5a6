//! The fracture protocol (and its unbreakable variant): equilibrate at the rest box, then extend
//! along y at a constant engineering strain rate with periodic rupture checks, as two LAMMPS
//! `run` commands with `reset_timestep 0` between them, so that step 0 is the start of the
//! deformation.

use super::breaking::Breaker;
use super::checkpoint::{Checkpoint, OutputMarks, Progress};
use super::deform::Deform;
use super::engine::Engine;
use crate::cell::Cell;
use crate::forces::Spring;
use crate::integrate::Integrator;
use crate::network::{percolates_y, Network};
use crate::noise::{
    CounterNoise, IsSilent, Noise, NoiseState, RanMars, RanMarsError, RanMarsNoise, Silent,
};
use crate::observe::{BrokenRow, TraceRow};
use crate::scene::{NoiseKind, RunConfig};
use std::borrow::Cow;
use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use thiserror::Error;

/// Where a run sends what it measures.
pub trait RunSink {
    /// A trace row (every `thermo` steps of the deformation, step 0 included).
    fn row(&mut self, row: &TraceRow) -> io::Result<()>;
    /// Bonds that broke at one check.
    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()>;
    /// Progress: steps done out of the total (equilibration included).
    fn progress(&mut self, _done: u64, _total: u64) {}
    /// Whether this sink wants a [`Snapshot`] at `step` of `phase`. Asked only on trace-row
    /// steps (multiples of `thermo`, and step 0 of the deformation). Default: never.
    fn wants_snapshot(&self, _phase: Phase, _step: u64) -> bool {
        false
    }
    /// A read-only view of the state (observers that need positions: kurtosis, non-affinity,
    /// dumps).
    fn snapshot(&mut self, _snapshot: &Snapshot) -> io::Result<()> {
        Ok(())
    }
    /// Stores a checkpoint, after flushing the outputs and recording in
    /// [`Checkpoint::outputs`] how much of them it covers. Default: a sink that cannot resume
    /// drops it.
    fn checkpoint(&mut self, _checkpoint: &mut Checkpoint) -> io::Result<()> {
        Ok(())
    }
}

/// Which run of the protocol a snapshot comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// The equilibration at the rest box (steps counted from its start).
    Equilibrate,
    /// The deformation (step 0 = its start).
    Deform,
}

/// The state at one step, borrowed from the engine: observers read it and never mutate it.
pub struct Snapshot<'a> {
    /// Which run.
    pub phase: Phase,
    /// Step within that run.
    pub step: u64,
    /// Strain (Ly - Ly0) / Ly0 (0 during the equilibration).
    pub strain: f64,
    /// The box.
    pub cell: &'a crate::cell::Cell,
    /// Positions (length), wrapped only at rebuilds as in LAMMPS.
    pub x: &'a [f64],
    /// Positions (length).
    pub y: &'a [f64],
    /// Velocities (length / tau).
    pub vx: &'a [f64],
    /// Velocities (length / tau).
    pub vy: &'a [f64],
    /// Intact bonds.
    pub bonds: &'a crate::forces::BondList,
    /// Atom ids (1-based) of the nodes.
    pub tags: &'a [u64],
}

/// A sink that keeps everything in memory (tests, ensembles).
#[derive(Default, Debug, Clone)]
pub struct MemorySink {
    /// Trace rows.
    pub rows: Vec<TraceRow>,
    /// Broken bonds.
    pub broken: Vec<BrokenRow>,
}

impl RunSink for MemorySink {
    fn row(&mut self, row: &TraceRow) -> io::Result<()> {
        self.rows.push(row.clone());
        Ok(())
    }
    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()> {
        self.broken.extend_from_slice(rows);
        Ok(())
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Nodes simulated.
    pub n_nodes: usize,
    /// Bonds at the start of the deformation.
    pub n_bonds: usize,
    /// Strain at the check where the network stopped percolating in y, if it did.
    pub failure_strain: Option<f64>,
    /// Steps simulated (equilibration plus deformation).
    pub steps: u64,
    /// Wall-clock seconds of the time stepping.
    pub wall_seconds: f64,
    /// Neighbour-list rebuilds LAMMPS would have done.
    pub rebuilds: u64,
}

impl RunOutcome {
    /// Nanoseconds of wall time per node per step.
    pub fn ns_per_atom_step(&self) -> f64 {
        self.wall_seconds * 1e9 / (self.steps.max(1) as f64 * self.n_nodes.max(1) as f64)
    }
}

/// A run that could not finish.
#[derive(Debug, Error)]
pub enum RunError {
    #[error(
        "integration became unstable at step {step} (strain {strain:.6}): {why}; the longest bond was \
         {max_length:.4} l0. Use a smaller --dt (the velocity-Verlet limit of this network is about {limit:.4} tau)"
    )]
    Unstable {
        step: u64,
        strain: f64,
        max_length: f64,
        why: &'static str,
        limit: f64,
    },
    #[error("interrupted after step {step} of the {phase:?} run; a checkpoint was written")]
    Interrupted { phase: Phase, step: u64 },
    #[error("cannot resume from this checkpoint: {0}")]
    Checkpoint(String),
    #[error(transparent)]
    Noise(#[from] RanMarsError),
    #[error("writing the run's output: {0}")]
    Io(#[from] io::Error),
}

/// A deliberately wrong model for the native side of a validation run, to show that the
/// cross-check can fail. [`Perturbation::default`] is the true model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation {
    /// Multiplies the spring constant of the forces (the stress is still divided by the scene's mu).
    pub spring_factor: f64,
    /// Replaces the rupture stretch lambda.
    pub break_stretch: Option<f64>,
    /// Multiplies the damping time (0.5 doubles the friction).
    pub damp_factor: f64,
    /// Replaces the steps between rupture checks.
    pub break_every: Option<u64>,
}

impl Default for Perturbation {
    fn default() -> Self {
        Perturbation {
            spring_factor: 1.0,
            break_stretch: None,
            damp_factor: 1.0,
            break_every: None,
        }
    }
}

/// Runs the fracture (or unbreakable) protocol of `cfg` on `network`, sending rows to `sink`.
pub fn run(
    cfg: &RunConfig,
    network: &Network,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    run_perturbed(
        cfg,
        network,
        &Perturbation::default(),
        Control::default(),
        sink,
    )
}

/// The network as the run takes it: borrowed (then copied into the engine) or handed over
/// (then its columns become the engine's, and the run holds one copy of the state).
type Given<'a> = Cow<'a, Network>;

/// [`run`] with a deliberately wrong model (validation of the cross-check only; the default
/// perturbation is the true model) and a checkpoint and interrupt control.
pub fn run_perturbed(
    cfg: &RunConfig,
    network: &Network,
    wrong: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    start(cfg, Cow::Borrowed(network), wrong, control, sink)
}

/// [`run`] with checkpoints and an interrupt flag (`springnet run`); takes the network over.
pub fn run_controlled(
    cfg: &RunConfig,
    network: Network,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    start(
        cfg,
        Cow::Owned(network),
        &Perturbation::default(),
        control,
        sink,
    )
}

/// Binds `$integrator` to the integrator `$cfg` names (damping time `$damp`) and evaluates
/// `$body` with it: the one place where the integrator type is chosen (fracture and modulus
/// protocols both).
macro_rules! with_integrator {
    ($cfg:expr, $damp:expr, $integrator:ident => $body:expr) => {{
        use $crate::integrate::IntegratorKind;
        let (dt, damp, kt) = ($cfg.dt, $damp, $cfg.kt());
        match $cfg.integrator {
            IntegratorKind::Lammps => {
                let $integrator = $crate::integrate::lammps::LammpsScheme {
                    verlet: $crate::integrate::lammps::VelocityVerlet::new(dt),
                    langevin: $crate::integrate::lammps::Langevin::new(kt, damp, dt),
                };
                $body
            }
            IntegratorKind::Gjf => {
                let $integrator = $crate::integrate::gjf::Gjf::new(dt, damp, kt);
                $body
            }
            IntegratorKind::Baoab => {
                let $integrator = $crate::integrate::baoab::Baoab::new(dt, damp, kt);
                $body
            }
            IntegratorKind::Bd => {
                let $integrator = $crate::integrate::brownian::Brownian::new(dt, damp, kt);
                $body
            }
        }
    }};
}
pub(crate) use with_integrator;

fn start(
    cfg: &RunConfig,
    network: Given,
    wrong: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    with_integrator!(cfg, cfg.damp * wrong.damp_factor, integrator => with_noise(cfg, network, integrator, wrong, control, sink))
}

/// The noise source is chosen once per run, like the integrator.
fn with_noise<I: Integrator>(
    cfg: &RunConfig,
    network: Given,
    integrator: I,
    wrong: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    // Model no more than the scene needs: no random numbers at all at T* = 0.
    if cfg.tstar == 0.0 {
        return run_with(cfg, network, Silent, integrator, wrong, control, sink);
    }
    match cfg.noise {
        NoiseKind::Fast => run_with(
            cfg,
            network,
            CounterNoise::new(cfg.noise_seed),
            integrator,
            wrong,
            control,
            sink,
        ),
        NoiseKind::Lammps => run_with(
            cfg,
            network,
            RanMarsNoise(RanMars::new(cfg.noise_seed)?),
            integrator,
            wrong,
            control,
            sink,
        ),
    }
}

/// How a run is steered from outside: periodic checkpoints and an interrupt flag.
#[derive(Clone, Copy, Debug, Default)]
pub struct Control<'a> {
    /// Steps (equilibration and deformation counted together) between checkpoints; `None`:
    /// only when interrupted.
    pub checkpoint_every: Option<u64>,
    /// When set (by a signal handler), the run finishes its step, checkpoints and returns
    /// [`RunError::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
}

/// The engine of a scene on `network` with `integrator` (the one `with_integrator!` chose from
/// the scene), before any step.
pub fn engine_for<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    network: &Network,
    noise: N,
    integrator: I,
) -> Engine<N, I> {
    perturbed_engine(
        cfg,
        network.clone(),
        noise,
        integrator,
        &Perturbation::default(),
    )
    .0
}

/// The engine of a scene on `network`, and the network's atom tags (what the run keeps of it).
fn perturbed_engine<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    network: Network,
    noise: N,
    integrator: I,
    wrong: &Perturbation,
) -> (Engine<N, I>, Vec<u64>) {
    let spring = Spring {
        k: crate::units::lammps_bond_k(cfg.mu) * wrong.spring_factor,
        rest_length: crate::units::REST_LENGTH,
    };
    let (mut engine, tags) = Engine::from_network(network, spring, integrator, noise);
    engine.stress_unit = cfg.mu;
    if cfg.noise == NoiseKind::Fast {
        // The exact mirror keeps LAMMPS's summation order; the default run may use threads.
        engine.use_fast_kernel(cfg.threads);
    }
    (engine, tags)
}

fn run_with<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    network: Given,
    noise: N,
    integrator: I,
    wrong: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let (engine, tags) = perturbed_engine(cfg, network.into_owned(), noise, integrator, wrong);
    drive(cfg, &tags, engine, Progress::start(), wrong, control, sink)
}

/// Continues the run of `checkpoint` (the true model; its scene, its noise) into `sink`, which
/// must already hold the outputs up to the checkpoint.
pub fn resume(
    checkpoint: Checkpoint,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let cfg = &checkpoint.scene;
    if cfg.tstar == 0.0 {
        return resume_with(checkpoint, Silent, control, sink);
    }
    match (&checkpoint.noise, cfg.noise) {
        (NoiseState::Counter { seed, calls }, NoiseKind::Fast) => {
            let noise = CounterNoise::resume(*seed, *calls);
            resume_with(checkpoint, noise, control, sink)
        }
        (state, NoiseKind::Lammps) if RanMars::from_state(state).is_some() => {
            let noise = RanMarsNoise(RanMars::from_state(state).expect("checked"));
            resume_with(checkpoint, noise, control, sink)
        }
        _ => Err(RunError::Checkpoint(
            "its noise state does not match its scene's --noise".into(),
        )),
    }
}

fn resume_with<N: Noise + IsSilent>(
    checkpoint: Checkpoint,
    noise: N,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let scene = checkpoint.scene.clone();
    with_integrator!(scene, scene.damp, integrator => resume_engine(checkpoint, noise, integrator, control, sink))
}

fn resume_engine<N: Noise + IsSilent, I: Integrator>(
    checkpoint: Checkpoint,
    noise: N,
    integrator: I,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let Checkpoint {
        scene,
        progress,
        cell,
        nodes,
        bonds,
        tags,
        rebuild,
        kernel,
        integrator: columns,
        ..
    } = checkpoint;
    let network = Network {
        cell,
        x: nodes.x,
        y: nodes.y,
        vx: nodes.vx,
        vy: nodes.vy,
        tags,
        bonds: bonds.to_bonds(),
    };
    let wrong = Perturbation::default();
    let (mut engine, tags) = perturbed_engine(&scene, network, noise, integrator, &wrong);
    engine.nodes.fx = nodes.fx;
    engine.nodes.fy = nodes.fy;
    engine
        .integrator
        .restore_columns(columns)
        .map_err(RunError::Checkpoint)?;
    engine.rebuild.restore(rebuild);
    if let Some(kind) = kernel {
        engine.keep_kernel(kind);
    }
    engine.step = progress.step;
    drive(&scene, &tags, engine, progress, &wrong, control, sink)
}

/// The two runs of the protocol from wherever `at` stands (the start, or a checkpoint).
fn drive<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    tags: &[u64],
    mut engine: Engine<N, I>,
    mut at: Progress,
    wrong: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let started = Instant::now();
    let total = cfg.equilibrate_steps + cfg.deform_steps;
    let progress_every = (total / 200).max(1000);
    let limit = Limits {
        dt: cfg
            .integrator
            .stability_limit(cfg.mu, crate::units::friction_from_damp(cfg.damp)),
        jump: jump_limit(cfg, engine.rebuild.delay),
    };
    let steer = Steer {
        cfg,
        tags,
        control,
        started,
        wall_before: at.wall_seconds,
    };

    if at.phase == Phase::Equilibrate {
        // Run 1: equilibration at the rest box; nothing breaks.
        if at.step == 0 && cfg.equilibrate_steps > 0 {
            engine.setup();
        }
        for n in at.step + 1..=cfg.equilibrate_steps {
            let tally = n % cfg.thermo == 0 || n == cfg.equilibrate_steps;
            engine.step(None, tally);
            at.step = n;
            at.steps_done += 1;
            if tally {
                check_stable(&engine, n, 0.0, limit)?;
                if n % cfg.thermo == 0 && sink.wants_snapshot(Phase::Equilibrate, n) {
                    sink.snapshot(&snapshot(&engine, Phase::Equilibrate, n, 0.0, tags))?;
                }
            }
            if n % progress_every == 0 {
                sink.progress(n, total);
            }
            steer.after_step(&engine, &at, sink)?;
        }

        // Run 2: the deformation, numbered from step 0.
        engine.step = 0;
        at.phase = Phase::Deform;
        at.step = 0;
        at.ly0 = engine.cell.len[1];
        at.deform_y = [engine.cell.lo[1], engine.cell.hi[1]];
        at.n_bonds = engine.bonds.len();
        engine.setup();
        sink.row(&trace_row(&engine, 0, cfg.dt, at.ly0, at.broken_total))?;
        if sink.wants_snapshot(Phase::Deform, 0) {
            sink.snapshot(&snapshot(&engine, Phase::Deform, 0, 0.0, tags))?;
        }
    }
    let break_length = cfg.break_length().map(|l| {
        wrong
            .break_stretch
            .map_or(l, |x| crate::units::REST_LENGTH + x)
    });
    let break_every = wrong.break_every.unwrap_or(cfg.break_every);
    engine.breaker = break_length.map(|l| Breaker::new(break_every, l));
    let start_box = Cell::from_bounds(
        [engine.cell.lo[0], at.deform_y[0]],
        [engine.cell.hi[0], at.deform_y[1]],
    );
    let deform = Deform::new(&start_box, cfg.strain_rate, cfg.dt, cfg.deform_steps);
    let ly0 = at.ly0;
    let mut broken_rows = Vec::new();
    let mut percolating_confirmed = false;
    for n in at.step + 1..=cfg.deform_steps {
        let tally = n % cfg.thermo == 0;
        let strain_at_check = {
            let (lo, hi) = deform.bounds_at(n - 1);
            (hi - lo - ly0) / ly0
        };
        engine.step(Some(&deform), tally);
        at.step = n;
        at.steps_done += 1;
        if !engine.broken_now.is_empty() {
            at.broken_total += engine.broken_now.len() as u64;
            broken_rows.clear();
            broken_rows.extend(engine.broken_now.iter().map(|b| BrokenRow {
                step: n,
                strain: strain_at_check,
                bond: b.id,
                i: tags[b.i as usize],
                j: tags[b.j as usize],
            }));
            broken_rows.sort_by_key(|r| r.bond);
            sink.broken(&broken_rows)?;
            // Once a full check found the network percolating, breaks with detours cannot
            // change that (the same answer, without the check).
            if at.failure_strain.is_none()
                && !(percolating_confirmed && engine.breaks_keep_percolation())
            {
                let (nodes, bonds) = (&engine.nodes, &engine.bonds);
                if percolates_y(&engine.cell, &nodes.x, &nodes.y, &bonds.i, &bonds.j) {
                    percolating_confirmed = true;
                } else {
                    at.failure_strain = Some(strain_at_check);
                    at.stop_at_next_row = cfg.until_failure;
                }
            }
        }
        if tally {
            sink.row(&trace_row(&engine, n, cfg.dt, ly0, at.broken_total))?;
            if sink.wants_snapshot(Phase::Deform, n) {
                let strain = (engine.cell.len[1] - ly0) / ly0;
                sink.snapshot(&snapshot(&engine, Phase::Deform, n, strain, tags))?;
            }
            check_stable(&engine, n, (engine.cell.len[1] - ly0) / ly0, limit)?;
            if at.stop_at_next_row {
                break;
            }
        }
        if at.steps_done.is_multiple_of(progress_every) {
            sink.progress(at.steps_done, total);
        }
        if n < cfg.deform_steps {
            steer.after_step(&engine, &at, sink)?;
        }
    }
    sink.progress(total, total);
    Ok(RunOutcome {
        n_nodes: tags.len(),
        n_bonds: at.n_bonds,
        failure_strain: at.failure_strain,
        steps: at.steps_done,
        wall_seconds: steer.wall_seconds(),
        rebuilds: engine.rebuild.count,
    })
}

/// The driver's outside schedule: periodic checkpoints and the interrupt flag, looked at once
/// per step.
struct Steer<'a> {
    cfg: &'a RunConfig,
    tags: &'a [u64],
    control: Control<'a>,
    started: Instant,
    wall_before: f64,
}

impl Steer<'_> {
    fn wall_seconds(&self) -> f64 {
        self.wall_before + self.started.elapsed().as_secs_f64()
    }

    fn after_step<N: Noise + IsSilent, I: Integrator>(
        &self,
        engine: &Engine<N, I>,
        at: &Progress,
        sink: &mut dyn RunSink,
    ) -> Result<(), RunError> {
        let interrupted = self.control.stop.is_some_and(|s| s.load(Ordering::Relaxed));
        let due = self
            .control
            .checkpoint_every
            .is_some_and(|k| at.steps_done.is_multiple_of(k));
        if interrupted || due {
            let mut checkpoint = Checkpoint {
                scene: self.cfg.clone(),
                checkpoint_every: self.control.checkpoint_every,
                progress: Progress {
                    wall_seconds: self.wall_seconds(),
                    ..at.clone()
                },
                outputs: OutputMarks::default(),
                noise: engine.noise.state(),
                cell: engine.cell.clone(),
                nodes: engine.nodes.clone(),
                bonds: engine.bonds.clone(),
                tags: self.tags.to_vec(),
                rebuild: engine.rebuild.state(),
                kernel: Some(engine.kernel_kind()),
                integrator: engine.integrator.columns(),
                vector_unit: Some(crate::forces::bond_pass::Isa::detect().name().to_string()),
            };
            sink.checkpoint(&mut checkpoint)?;
        }
        if interrupted {
            return Err(RunError::Interrupted {
                phase: at.phase,
                step: at.step,
            });
        }
        Ok(())
    }
}

fn snapshot<'a, N: Noise + IsSilent, I: Integrator>(
    engine: &'a Engine<N, I>,
    phase: Phase,
    step: u64,
    strain: f64,
    tags: &'a [u64],
) -> Snapshot<'a> {
    Snapshot {
        phase,
        step,
        strain,
        cell: &engine.cell,
        x: &engine.nodes.x,
        y: &engine.nodes.y,
        vx: engine.reported_velocities().0,
        vy: engine.reported_velocities().1,
        bonds: &engine.bonds,
        tags,
    }
}

fn trace_row<N: Noise + IsSilent, I: Integrator>(
    engine: &Engine<N, I>,
    step: u64,
    dt: f64,
    ly0: f64,
    broken: u64,
) -> TraceRow {
    let (stress, stress_virial) = engine.stress();
    let ly = engine.cell.len[1];
    TraceRow {
        step,
        time: step as f64 * dt,
        strain: (ly - ly0) / ly0,
        stress,
        temperature: engine.temperature(),
        broken,
        stress_virial,
        ly,
        bonds: engine.bonds.len() as u64,
    }
}

/// What [`check_stable`] holds a run to: the integrator's stability limit on dt (for the
/// message) and the largest move between two neighbour-list builds ([`jump_limit`]).
#[derive(Clone, Copy)]
struct Limits {
    dt: f64,
    jump: f64,
}

/// The largest move of a node between two neighbour-list builds that the jump detector lets
/// pass (length): the furthest of one rest length and two physical reaches, each a speed
/// travelled straight for the builds' `delay` + 1 steps.
/// - Thermal motion (a hot, floppy network on a large step: T* = 1e-2 at dt = 0.02): 8 thermal
///   speeds sqrt(kT / m). Friction and springs keep a stable node well inside that; it is
///   passed with probability about exp(-32) per node and window.
/// - Rupture (a large lambda on a large step: lambda = 0.3 at dt = 0.02): a bond that snaps
///   frees its stored energy mu lambda^2 / 2, and a node whose six bonds all snap can take at
///   most six of them, a speed of sqrt(6 mu / m) lambda (9.5 l0 / tau for one bond at 0.3).
///   Such a node, freed at the end of an avalanche, flies; it is not unstable.
///
/// On the paper's scheme (dt = 0.001) and on the fast path at lambda = 0.03 and T* <= 1e-4 both
/// reaches are below one rest length.
fn jump_limit(cfg: &RunConfig, delay: u64) -> f64 {
    let window = (delay + 1) as f64 * cfg.dt;
    let thermal_speed = (cfg.kt() / crate::units::MASS).sqrt();
    let rupture_speed = cfg.break_stretch.map_or(0.0, |lambda| {
        (6.0 * cfg.mu / crate::units::MASS).sqrt() * lambda
    });
    (8.0 * thermal_speed * window)
        .max(rupture_speed * window)
        .max(crate::units::REST_LENGTH)
}

fn check_stable<N: Noise + IsSilent, I: Integrator>(
    engine: &Engine<N, I>,
    step: u64,
    strain: f64,
    limits: Limits,
) -> Result<(), RunError> {
    let t = engine.tally;
    let half_box = 0.5 * engine.cell.len[0].min(engine.cell.len[1]);
    let max_length = t.max_length_sq.sqrt();
    let finite =
        t.energy.is_finite() && t.virial_yy.is_finite() && engine.temperature().is_finite();
    let why = if !finite {
        "positions or velocities are no longer finite"
    } else if max_length > half_box {
        "a bond is longer than half the box"
    } else if engine.rebuild.largest_move_sq(&engine.nodes) > limits.jump * limits.jump {
        // Stable dynamics move a node less than the skin (0.3) between list rebuilds (hot
        // ones: less than the thermal reach); an unstable map can stay bounded (springs
        // folding through each other) but jumps.
        "a node jumped further than one rest length (and its thermal and rupture reach) within a few steps"
    } else {
        return Ok(());
    };
    Err(RunError::Unstable {
        step,
        strain,
        max_length,
        why,
        limit: limits.dt,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn the_jump_limit_is_one_rest_length_unless_thermal_motion_reaches_further() {
        let mut cfg = Scene::default_scene().validate().unwrap();
        let at = |cfg: &mut RunConfig, tstar: f64, dt: f64| {
            (cfg.tstar, cfg.dt) = (tstar, dt);
            jump_limit(cfg, 10)
        };
        // The paper's scheme at any T* of the paper, the fast path up to T* = 1e-4: one l0.
        assert_eq!(at(&mut cfg, 1e-2, 0.001), 1.0);
        assert_eq!(at(&mut cfg, 1e-4, 0.02), 1.0);
        // The fast path at T* = 1e-2: kT = 10, 8 sqrt(10) x 11 x 0.02 = 5.57 l0.
        approx::assert_relative_eq!(
            at(&mut cfg, 1e-2, 0.02),
            8.0 * 10f64.sqrt() * 0.22,
            max_relative = 1e-12
        );
        // Rupture at lambda = 0.3 on the fast path, cold: sqrt(6000) x 0.3 x 0.22 = 5.11 l0;
        // at the default lambda = 0.03 it stays one l0, and an unbreakable scene has none.
        cfg.break_stretch = Some(0.3);
        approx::assert_relative_eq!(
            at(&mut cfg, 1e-8, 0.02),
            6000f64.sqrt() * 0.3 * 0.22,
            max_relative = 1e-12
        );
        assert_eq!(at(&mut cfg, 1e-8, 0.001), 1.0);
        cfg.break_stretch = Some(0.03);
        assert_eq!(at(&mut cfg, 1e-4, 0.02), 1.0);
        cfg.break_stretch = None;
        assert_eq!(at(&mut cfg, 1e-8, 0.02), 1.0);
    }
}
