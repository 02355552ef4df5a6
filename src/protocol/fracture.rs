//! The fracture protocol (and its unbreakable variant): equilibrate at the rest box, then extend
//! along y at a constant engineering strain rate with periodic rupture checks, as two LAMMPS
//! `run` commands; step 0 is the start of the deformation (the deck's `reset_timestep 0`, or,
//! with rupture during the equilibration too, its steps read back shifted). Bonds broken during
//! the equilibration (`break_during_equilibration`) are numbered -E ... 0.

use super::bond_types::BondTypes;
use super::breaking::Breaker;
use super::checkpoint::{Checkpoint, OutputMarks, Progress};
use super::deform::Deform;
use super::engine::Engine;
use super::outcome::{RunError, RunOutcome};
use super::phase::Phase;
use super::sink::{RunSink, Snapshot};
use super::stability::{check_stable, jump_limit, Limits};
use crate::cell::Cell;
use crate::integrate::with_integrator;
use crate::integrate::Integrator;
use crate::network::{percolates_y, Network};
use crate::noise::{CounterNoise, IsSilent, Noise, NoiseState, RanMars, RanMarsNoise, Silent};
use crate::observe::{BrokenRow, TraceRow};
use crate::scene::{NoiseKind, RunConfig};
use std::borrow::Cow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A deliberately wrong model for the native side of a validation run, to show that the
/// cross-check can fail. [`Perturbation::NONE`] (the default) is the true model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation {
    /// Multiplies the spring constant of the forces (the stress is still divided by the scene's
    /// mu).
    pub spring_factor: f64,
    /// Replaces the rupture stretch lambda.
    pub break_stretch: Option<f64>,
    /// Multiplies the damping time (0.5 doubles the friction).
    pub damp_factor: f64,
    /// Replaces the steps between rupture checks.
    pub break_every: Option<u64>,
}

impl Perturbation {
    /// The true model: nothing changed.
    pub const NONE: Perturbation = Perturbation {
        spring_factor: 1.0,
        break_stretch: None,
        damp_factor: 1.0,
        break_every: None,
    };
}

impl Default for Perturbation {
    fn default() -> Self {
        Perturbation::NONE
    }
}

/// Runs the fracture (or unbreakable) protocol of `cfg` on `network`, sending rows to `sink`.
pub fn run(
    cfg: &RunConfig,
    network: &Network,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    run_controlled(cfg, Cow::Borrowed(network), Control::default(), sink)
}

/// [`run`] with periodic checkpoints and an interrupt flag. A network handed over
/// (`Cow::Owned`) becomes the engine's state, so the run holds one copy of it; a borrowed one is
/// copied.
pub fn run_controlled(
    cfg: &RunConfig,
    network: Cow<'_, Network>,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    start(cfg, network, &Perturbation::NONE, control, sink)
}

/// [`run_controlled`] with a deliberately wrong model: the validation of the cross-check only.
pub fn run_perturbed(
    cfg: &RunConfig,
    network: &Network,
    perturbation: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    start(cfg, Cow::Borrowed(network), perturbation, control, sink)
}

fn start(
    cfg: &RunConfig,
    network: Cow<'_, Network>,
    perturbation: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    if let Some(settings) = &cfg.aqs {
        if *perturbation != Perturbation::NONE {
            return Err(RunError::PerturbedQuasistatic);
        }
        return super::aqs::run(cfg, settings, network, control.stop, sink);
    }
    with_integrator!(cfg, cfg.damp * perturbation.damp_factor, integrator => with_noise(cfg, network, integrator, perturbation, control, sink))
}

/// The noise source is chosen once per run, like the integrator.
fn with_noise<I: Integrator>(
    cfg: &RunConfig,
    network: Cow<'_, Network>,
    integrator: I,
    perturbation: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    // Model no more than the scene needs: no random numbers at all at T* = 0.
    if cfg.tstar == 0.0 {
        return run_with(
            cfg,
            network,
            Silent,
            integrator,
            perturbation,
            control,
            sink,
        );
    }
    match cfg.noise {
        NoiseKind::Fast => run_with(
            cfg,
            network,
            CounterNoise::new(cfg.noise_seed),
            integrator,
            perturbation,
            control,
            sink,
        ),
        NoiseKind::Lammps => run_with(
            cfg,
            network,
            RanMarsNoise(RanMars::new(cfg.noise_seed)?),
            integrator,
            perturbation,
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
) -> Result<Engine<N, I>, RunError> {
    let types = BondTypes::of(cfg, network)?;
    Ok(engine_with(cfg, network, &types, noise, integrator))
}

/// [`engine_for`] with the bond types `types` made from `network`.
pub fn engine_with<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    network: &Network,
    types: &BondTypes,
    noise: N,
    integrator: I,
) -> Engine<N, I> {
    build_engine(cfg, network.clone(), types, noise, integrator).0
}

/// The engine of a scene on `network` whose bonds have the run types `types` (made from this
/// network at the start of the run), and the network's atom tags (what the run keeps of it).
fn build_engine<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    mut network: Network,
    types: &BondTypes,
    noise: N,
    integrator: I,
) -> (Engine<N, I>, Vec<u64>) {
    types.assign(&mut network);
    let springs = types.springs();
    let (mut engine, tags) = Engine::from_network(network, springs[0], integrator, noise);
    engine.set_springs(springs);
    engine.stress_unit = cfg.mu;
    engine.mass = cfg.mass;
    if cfg.noise == NoiseKind::Fast {
        // The exact mirror keeps LAMMPS's summation order; the default run may use threads.
        engine.use_fast_kernel(cfg.threads);
    }
    (engine, tags)
}

fn run_with<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    network: Cow<'_, Network>,
    noise: N,
    integrator: I,
    perturbation: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let types = BondTypes::of(cfg, &network)?
        .perturbed(perturbation.spring_factor, perturbation.break_stretch);
    let (engine, tags) = build_engine(cfg, network.into_owned(), &types, noise, integrator);
    let kept = Kept {
        tags: &tags,
        types: &types,
    };
    drive(
        cfg,
        kept,
        engine,
        Progress::start(),
        perturbation,
        control,
        sink,
    )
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
        bond_types,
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
        coeffs: Vec::new(),
    };
    // The types the run started with (the bonds carry their kinds): a rest length taken from
    // the geometry is the start's, not the checkpoint's.
    let types = match bond_types {
        Some(types) => BondTypes {
            types,
            kind: network.bonds.iter().map(|b| b.kind).collect(),
        },
        None => BondTypes::of(&scene, &network)?,
    };
    let (mut engine, tags) = build_engine(&scene, network, &types, noise, integrator);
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
    let kept = Kept {
        tags: &tags,
        types: &types,
    };
    drive(
        &scene,
        kept,
        engine,
        progress,
        &Perturbation::NONE,
        control,
        sink,
    )
}

/// What a run keeps of its network besides the engine's state: the atom ids and the bond types
/// it started with.
#[derive(Clone, Copy)]
struct Kept<'a> {
    tags: &'a [u64],
    types: &'a BondTypes,
}

/// The two runs of the protocol from wherever `at` stands (the start, or a checkpoint).
fn drive<N: Noise + IsSilent, I: Integrator>(
    cfg: &RunConfig,
    kept: Kept<'_>,
    mut engine: Engine<N, I>,
    mut at: Progress,
    perturbation: &Perturbation,
    control: Control,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let Kept { tags, types } = kept;
    let started = Instant::now();
    let total = cfg.equilibrate_steps + cfg.deform_steps;
    let progress_every = (total / 200).max(1000);
    let limit = Limits {
        dt: cfg
            .integrator
            .stability_limit(types.stiffest() / cfg.mass, 1.0 / cfg.damp),
        jump: jump_limit(
            cfg,
            engine.rebuild.delay,
            types.stiffest(),
            types.largest_stretch(),
        ),
    };
    let schedule = CheckpointSchedule {
        cfg,
        types,
        tags,
        control,
        started,
        wall_before: at.wall_seconds,
    };

    let break_every = perturbation.break_every.unwrap_or(cfg.break_every);
    let breaker = || {
        types
            .break_lengths()
            .map(|lengths| Breaker::by_kind(break_every, &lengths))
    };
    let mut breaks = Breaks::default();
    let mut deformation_done = false;
    if at.phase == Phase::Equilibrate {
        // Run 1: equilibration at the rest box; bonds break only when the scene says so.
        if at.step == 0 {
            at.n_bonds = engine.bonds.len();
            if cfg.equilibrate_steps > 0 {
                engine.setup();
            }
        }
        if cfg.break_during_equilibration {
            engine.breaker = breaker();
        }
        let equilibrate_steps = cfg.equilibrate_steps as i64;
        for n in at.step + 1..=cfg.equilibrate_steps {
            let tally = n % cfg.thermo == 0 || n == cfg.equilibrate_steps;
            engine.step(None, tally);
            at.step = n;
            at.steps_done += 1;
            if !engine.broken_now.is_empty() {
                let step = n as i64 - equilibrate_steps;
                breaks.record(&mut engine, tags, &mut at, cfg, (step, 0.0), sink)?;
            }
            if tally {
                check_stable(&engine, n, 0.0, engine.temperature(), limit)?;
                if n % cfg.thermo == 0 && sink.wants_snapshot(Phase::Equilibrate, n) {
                    sink.snapshot(&snapshot(&engine, Phase::Equilibrate, n, 0.0, tags))?;
                }
            }
            if n % progress_every == 0 {
                sink.progress(n, total);
            }
            schedule.after_step(&mut engine, &at, sink)?;
        }

        // Run 2: the deformation, numbered from step 0.
        engine.step = 0;
        at.phase = Phase::Deform;
        at.step = 0;
        at.ly0 = engine.cell.len[1];
        at.deform_y = [engine.cell.lo[1], engine.cell.hi[1]];
        if !cfg.break_during_equilibration {
            at.n_bonds = engine.bonds.len();
        }
        engine.setup();
        sink.row(&trace_row(&engine, 0, cfg.dt, at.ly0, at.broken_total))?;
        if sink.wants_snapshot(Phase::Deform, 0) {
            sink.snapshot(&snapshot(&engine, Phase::Deform, 0, 0.0, tags))?;
        }
        // A network that failed during the equilibration stops at the deformation's first row.
        deformation_done = at.stop_at_next_row;
    }
    engine.breaker = breaker();
    let start_box = Cell::from_bounds(
        [engine.cell.lo[0], at.deform_y[0]],
        [engine.cell.hi[0], at.deform_y[1]],
    );
    let deform = Deform::new(&start_box, cfg.strain_rate, cfg.dt, cfg.deform_steps);
    let ly0 = at.ly0;
    let first = if deformation_done {
        cfg.deform_steps + 1
    } else {
        at.step + 1
    };
    // The loop below settles the positions before anything reads them.
    engine.defer_remap = true;
    for n in first..=cfg.deform_steps {
        let tally = n % cfg.thermo == 0;
        let strain_at_check = {
            let (lo, hi) = deform.bounds_at(n - 1);
            (hi - lo - ly0) / ly0
        };
        engine.step(Some(&deform), tally);
        at.step = n;
        at.steps_done += 1;
        if !engine.broken_now.is_empty() {
            breaks.record(
                &mut engine,
                tags,
                &mut at,
                cfg,
                (n as i64, strain_at_check),
                sink,
            )?;
        }
        if tally {
            engine.settle();
            let row = trace_row(&engine, n, cfg.dt, ly0, at.broken_total);
            sink.row(&row)?;
            let strain = (engine.cell.len[1] - ly0) / ly0;
            if sink.wants_snapshot(Phase::Deform, n) {
                sink.snapshot(&snapshot(&engine, Phase::Deform, n, strain, tags))?;
            }
            check_stable(&engine, n, strain, row.temperature, limit)?;
            if at.stop_at_next_row || sink.done() {
                break;
            }
        }
        if at.steps_done.is_multiple_of(progress_every) {
            sink.progress(at.steps_done, total);
        }
        if n < cfg.deform_steps {
            schedule.after_step(&mut engine, &at, sink)?;
        }
    }
    engine.settle();
    engine.defer_remap = false;
    sink.progress(total, total);
    let strain = (engine.cell.len[1] - ly0) / ly0;
    sink.finished(&snapshot(&engine, Phase::Deform, at.step, strain, tags))?;
    Ok(RunOutcome {
        n_nodes: tags.len(),
        n_bonds: at.n_bonds,
        failure_strain: at.failure_strain,
        steps: at.steps_done,
        wall_seconds: schedule.wall_seconds(),
        rebuilds: engine.rebuild.count,
    })
}

/// What the driver keeps between the steps that break bonds.
#[derive(Default)]
struct Breaks {
    /// The broken rows of one step (a buffer reused from step to step).
    rows: Vec<BrokenRow>,
    /// A full check found the network percolating since the last break without a detour.
    percolating_confirmed: bool,
}

impl Breaks {
    /// The bonds the engine's last step broke: counted, sent to `sink` as broken rows at
    /// `(step, strain)` (the step numbered from the deformation's start, the strain of the box
    /// the check saw), and the network's percolation in y checked until it fails.
    fn record<N: Noise + IsSilent, I: Integrator>(
        &mut self,
        engine: &mut Engine<N, I>,
        tags: &[u64],
        at: &mut Progress,
        cfg: &RunConfig,
        (step, strain): (i64, f64),
        sink: &mut dyn RunSink,
    ) -> Result<(), RunError> {
        engine.settle();
        at.broken_total += engine.broken_now.len() as u64;
        self.rows.clear();
        self.rows
            .extend(engine.broken_now.iter().map(|b| BrokenRow {
                step,
                strain,
                bond: b.id,
                i: tags[b.i as usize],
                j: tags[b.j as usize],
            }));
        self.rows.sort_by_key(|r| r.bond);
        sink.broken(&self.rows)?;
        // Once a full check found the network percolating, breaks with detours cannot change
        // that (the same answer, without the check).
        if at.failure_strain.is_none()
            && !(self.percolating_confirmed && engine.breaks_keep_percolation())
        {
            let (nodes, bonds) = (&engine.nodes, &engine.bonds);
            if percolates_y(&engine.cell, &nodes.x, &nodes.y, &bonds.i, &bonds.j) {
                self.percolating_confirmed = true;
            } else {
                at.failure_strain = Some(strain);
                at.stop_at_next_row = cfg.until_failure;
            }
        }
        Ok(())
    }
}

/// The driver's outside schedule: periodic checkpoints and the interrupt flag, looked at once
/// per step.
struct CheckpointSchedule<'a> {
    cfg: &'a RunConfig,
    types: &'a BondTypes,
    tags: &'a [u64],
    control: Control<'a>,
    started: Instant,
    wall_before: f64,
}

impl CheckpointSchedule<'_> {
    fn wall_seconds(&self) -> f64 {
        self.wall_before + self.started.elapsed().as_secs_f64()
    }

    fn after_step<N: Noise + IsSilent, I: Integrator>(
        &self,
        engine: &mut Engine<N, I>,
        at: &Progress,
        sink: &mut dyn RunSink,
    ) -> Result<(), RunError> {
        let interrupted = self.control.stop.is_some_and(|s| s.load(Ordering::Relaxed));
        let due = self
            .control
            .checkpoint_every
            .is_some_and(|k| at.steps_done.is_multiple_of(k));
        if interrupted || due {
            engine.settle();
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
                vector_unit: Some(crate::simd::Isa::detect().name().to_string()),
                bond_types: Some(self.types.types.clone()),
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
    let ((stress, stress_virial), temperature) = engine.stress_and_temperature();
    let ly = engine.cell.len[1];
    TraceRow {
        step,
        time: step as f64 * dt,
        strain: (ly - ly0) / ly0,
        stress,
        temperature,
        broken,
        stress_virial,
        ly,
        bonds: engine.bonds.len() as u64,
    }
}
