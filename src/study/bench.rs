//! The benchmark of `springnet bench`: the native solver against LAMMPS on identical decks, side by side in one
//! run on this machine: ns per atom-step (native 1 and 2 threads, fast and LAMMPS noise; LAMMPS
//! serial and under mpirun -np 2, timed by its own "Loop time"), ratios and peak memory.
//! Every measurement is a whole process of the springnet binary (its own timing, its peak
//! memory from wait4), run one after another. Measures; asserts nothing.

use crate::lammps::runner::which;
use crate::rundir::Summary;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use thiserror::Error;

/// What `springnet bench` measures, and where its report goes.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchOptions {
    /// Lattice sizes L of the per-step table.
    pub sizes: Vec<usize>,
    /// Atom-steps per measurement (steps = this / L^2, at least 200).
    pub atom_steps: f64,
    /// Native only (no LAMMPS runs).
    pub skip_lammps: bool,
    /// The Markdown report to write (its text below `<!-- analysis -->` is kept).
    pub report: PathBuf,
    /// Lattice sizes of the time-to-answer table; empty to skip it.
    pub answer_sizes: Vec<usize>,
    /// Rounds of the time-to-answer tables: every way once per round, in alternating order.
    pub answer_rounds: usize,
    /// Also time the whole figure-1(b) fracture run natively both methods.
    pub figure_run: bool,
    /// Lattice sizes of the time-to-answer table at the fast path's strongest validated friction
    /// (figure S4's damp = 0.01); empty to skip it.
    pub strong_friction_sizes: Vec<usize>,
    /// Lattice sizes of the two-thread table (one fast-path run on 1 and on 2 threads); empty
    /// to skip it.
    pub thread_sizes: Vec<usize>,
    /// Alternating pairs of 1- and 2-thread runs per size of that table.
    pub thread_pairs: usize,
    /// The springnet binary whose whole-process runs are timed.
    pub exe: PathBuf,
}

impl BenchOptions {
    /// The rounds of the time-to-answer tables: at least one.
    fn rounds(&self) -> usize {
        self.answer_rounds.max(1)
    }
}

/// A benchmark that could not be measured or reported.
#[derive(Debug, Error)]
pub enum BenchError {
    /// A timed run failed.
    #[error("{what}: {message}")]
    Run {
        /// Which measurement.
        what: String,
        /// What went wrong.
        message: String,
    },
    /// The scratch folder or the report cannot be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
}

fn failed(what: String) -> impl FnOnce(String) -> BenchError {
    move |message| BenchError::Run { what, message }
}

/// Seconds per simulated tau of each method, per size.
type Rates = Vec<(usize, Vec<f64>)>;

/// One timed run: ns per atom-step and peak resident memory (bytes).
#[derive(Clone, Copy, Debug)]
struct Timed {
    ns: f64,
    peak_rss: u64,
}

/// Runs the springnet binary itself with `args`, returns its summary's ns/atom-step and its
/// peak RSS (from wait4's rusage).
fn timed_run(exe: &Path, args: &[String], out: &Path) -> Result<Timed, String> {
    let child = Command::new(exe)
        .args(args)
        .arg("--out")
        .arg(out)
        .stdout(std::process::Stdio::null())
        .spawn()
        .map_err(|e| format!("starting {}: {e}", exe.display()))?;
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid out-parameter; pid is our child.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let waited = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    if !(waited == pid && libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0) {
        return Err(format!("springnet {} failed", args.join(" ")));
    }
    let summary = Summary::read(out)?;
    Ok(Timed {
        ns: summary.ns_per_atom_step,
        peak_rss: usage.ru_maxrss as u64 * 1024,
    })
}

fn scene_args(size: usize, steps: u64) -> Vec<String> {
    scene_args_at(size, steps, 0.001)
}

/// The fracture deck at T* = 1e-4 (kT = 0.1), erate 0.001: deformation, noise and break checks
/// on, for `steps` steps of `dt`.
fn scene_args_at(size: usize, steps: u64, dt: f64) -> Vec<String> {
    let strain = 0.001 * dt * steps as f64;
    [
        "--size",
        &size.to_string(),
        "--p",
        "0.65",
        "--tstar",
        "1e-4",
        "--lambda",
        "0.03",
        "--erate",
        "0.001",
        "--max-strain",
        &format!("{strain}"),
        "--equilibrate",
        "0",
        "--full-strain",
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// One method of reaching the answer, a column of the time-to-answer table: the command (an
/// engine), its scheme flags and its timestep.
struct Method {
    label: &'static str,
    command: &'static str,
    flags: Vec<String>,
    dt: f64,
}

/// The four ways at Langevin damping time `damp` (tau): each scheme at its step for that
/// friction ([`crate::scene::SchemeSpec::dt_at`]).
fn methods(damp: f64) -> Vec<Method> {
    let paper = crate::scene::PAPER_SCHEME.dt;
    let fast = crate::scene::FAST_SCHEME
        .dt_at(damp, crate::scene::FAST_SCHEME_MU)
        .unwrap_or(crate::scene::FAST_SCHEME.dt);
    let with_damp = |flags: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = flags.iter().map(|s| s.to_string()).collect();
        v.extend(["--damp".to_string(), damp.to_string()]);
        v
    };
    vec![
        Method {
            label: "LAMMPS, paper's scheme (dt 0.001)",
            command: "lammps",
            flags: with_damp(&["--scheme", "paper"]),
            dt: paper,
        },
        Method {
            label: "LAMMPS gjf vhalf at the fast dt",
            command: "lammps",
            flags: with_damp(&["--integrator", "gjf", "--dt", &fast.to_string()]),
            dt: fast,
        },
        Method {
            label: "native mirror (paper's scheme)",
            command: "run",
            flags: with_damp(&["--scheme", "paper"]),
            dt: paper,
        },
        Method {
            label: "native fast path (--scheme fast)",
            command: "run",
            flags: with_damp(&["--scheme", "fast"]),
            dt: fast,
        },
    ]
}

/// The simulated time (tau) that every way of the time-to-answer table runs at a size of
/// `atoms` nodes: the same window of the same scene for each (the break rate, and with it the
/// cost of rupture checks, neighbour rebuilds and percolation checks, changes along a run), as
/// long as the fast path needs for a quarter of `atom_steps` (a steady rate), in whole tau, at
/// least 1 and at most 50 (half a figure-1(b) run; LAMMPS's paper scheme takes ~70 s for it at
/// L = 128).
fn answer_window(atom_steps: f64, atoms: f64) -> f64 {
    (atom_steps / 4.0 / atoms * crate::scene::FAST_SCHEME.dt)
        .ceil()
        .clamp(1.0, 50.0)
}

/// The time-to-answer table at damping time `damp` (tau): wall seconds per simulated tau for
/// each way, measured side by side at each of `sizes` over the same simulated window
/// ([`answer_window`]) in `answer_rounds` rounds (every way once per round, the order reversed
/// every other round, so that a drift of the machine's speed falls on every way), with each
/// way's median and the medians of the rounds' ratios of the other ways' time to the fast
/// path's. Returns the table and each size's median rates.
fn time_to_answer(
    options: &BenchOptions,
    (sizes, damp): (&[usize], f64),
    tmp: &Path,
    have_lammps: bool,
    print_line: &dyn Fn(&str),
) -> Result<(String, Rates), BenchError> {
    let methods = methods(damp);
    let fast = methods.len() - 1;
    let mut table = String::from("| L | simulated tau (every way) | rounds | ");
    for w in &methods {
        let _ = write!(table, "{} (s/tau, median) | ", w.label);
    }
    table += "paper LAMMPS / fast native | paper LAMMPS / fast native, round by round | LAMMPS \
        gjf / fast native | native mirror / fast native | native GJF step / mirror step |\n|---|";
    table += &"---|".repeat(methods.len() + 7);
    table += "\n";
    let mut rates = Vec::new();
    for &size in sizes {
        let atoms = (size * size) as f64;
        let window = answer_window(options.atom_steps, atoms);
        let rounds = options.rounds();
        // s/tau of each way (NaN: not run), one row per round.
        let mut measured: Vec<Vec<f64>> = Vec::new();
        for round in 0..rounds {
            let mut order: Vec<usize> = (0..methods.len()).collect();
            if round % 2 == 1 {
                order.reverse();
            }
            let mut this_round = vec![f64::NAN; methods.len()];
            for k in order {
                let w = &methods[k];
                if w.command == "lammps" && !have_lammps {
                    continue;
                }
                let steps = (window / w.dt).round() as u64;
                let mut a = vec![w.command.to_string()];
                a.extend(scene_args_at(size, steps, w.dt));
                a.extend(w.flags.iter().cloned());
                let out = tmp.join(format!("answer{size}_{damp}_{k}_{round}"));
                let what = format!(
                    "time to answer, L = {size}, {}, round {}",
                    w.label,
                    round + 1
                );
                let t = timed_run(&options.exe, &a, &out).map_err(failed(what))?;
                this_round[k] = t.ns * 1e-9 * atoms / w.dt;
            }
            measured.push(this_round);
        }
        // The median of each way, and of each round's ratio to the fast path.
        let way = |k: usize| -> Vec<f64> { measured.iter().map(|r| r[k]).collect() };
        let row: Vec<f64> = (0..methods.len()).map(|k| median(way(k))).collect();
        let lead = |k: usize| -> Vec<f64> { measured.iter().map(|r| r[k] / r[fast]).collect() };
        print_line(&format!("L = {size}, damp = {damp}: median s/tau {row:?}"));
        let _ = write!(table, "| {size} | {window} | {rounds} | ");
        for r in &row {
            let _ = write!(table, "{} | ", crate::compare::report::sig(*r));
        }
        let by_round: Vec<String> = lead(0).iter().map(|r| format!("{r:.1}x")).collect();
        // One GJF step's cost over one mirror step's.
        let step_ratio: Vec<f64> = measured
            .iter()
            .map(|r| (r[fast] * methods[fast].dt) / (r[2] * methods[2].dt))
            .collect();
        let _ = writeln!(
            table,
            "{:.1}x | {} | {:.1}x | {:.1}x | {:.2}x |",
            median(lead(0)),
            by_round.join(", "),
            median(lead(1)),
            median(lead(2)),
            median(step_ratio)
        );
        rates.push((size, row));
    }
    Ok((table, rates))
}

/// The two-thread table: one fast-path run on 1 and on 2 threads, `thread_pairs` pairs per size
/// in alternating order (1 then 2, 2 then 1, ...) so that a drift of the machine's speed falls on
/// both sides, each pair's ratio, their median, and whether the pair's traces were identical.
fn two_threads(
    options: &BenchOptions,
    tmp: &Path,
    print_line: &dyn Fn(&str),
) -> Result<String, BenchError> {
    let dt = crate::scene::FAST_SCHEME.dt;
    let mut table = String::from(
        "| L | steps | pairs | 1T ns/atom-step (median) | 2T ns/atom-step (median) | ratio of \
        each pair (1T / 2T) | median ratio | traces identical |\n|---|---|---|---|---|---|---|---|\n",
    );
    for &size in &options.thread_sizes {
        let steps = ((options.atom_steps / (size * size) as f64) as u64)
            .max(200)
            .div_ceil(50)
            * 50;
        let mut base = vec!["run".to_string()];
        base.extend(scene_args_at(size, steps, dt));
        base.extend(["--scheme".to_string(), "fast".to_string()]);
        let (mut one, mut two, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
        let mut identical = true;
        for pair in 0..options.thread_pairs {
            let mut ns = [0.0; 2];
            let order = if pair % 2 == 0 { [1, 2] } else { [2, 1] };
            for threads in order {
                let mut a = base.clone();
                a.extend(["--threads".to_string(), threads.to_string()]);
                let out = tmp.join(format!("threads{size}_{pair}_{threads}"));
                let what = format!("two threads, L = {size}, pair {}, {threads}T", pair + 1);
                ns[threads - 1] = timed_run(&options.exe, &a, &out).map_err(failed(what))?.ns;
            }
            let trace = |t: usize| {
                std::fs::read(tmp.join(format!("threads{size}_{pair}_{t}/trace.csv"))).ok()
            };
            identical &= trace(1).is_some() && trace(1) == trace(2);
            one.push(ns[0]);
            two.push(ns[1]);
            ratios.push(ns[0] / ns[1]);
        }
        let list: Vec<String> = ratios.iter().map(|r| format!("{r:.2}")).collect();
        print_line(&format!(
            "L = {size}: 2 threads against 1, pair by pair: {}",
            list.join(", ")
        ));
        let _ = writeln!(
            table,
            "| {size} | {steps} | {} | {:.2} | {:.2} | {} | {:.2}x | {} |",
            ratios.len(),
            median(one),
            median(two),
            list.join(", "),
            median(ratios),
            if identical { "yes" } else { "no" }
        );
    }
    Ok(table)
}

/// The median of the values that were measured (not NaN); NaN of nothing.
fn median(v: Vec<f64>) -> f64 {
    use statrs::statistics::{Data, OrderStatistics};
    let measured: Vec<f64> = v.into_iter().filter(|x| !x.is_nan()).collect();
    if measured.is_empty() {
        return f64::NAN;
    }
    Data::new(measured).median()
}

/// The whole figure-1(b) run (L = 128, to failure) natively both ways; LAMMPS's from its rate.
fn figure_run(exe: &Path, tmp: &Path, rates: &[(usize, Vec<f64>)]) -> Result<String, BenchError> {
    let mut text = String::from("| way | simulated tau | wall s | source |\n|---|---|---|---|\n");
    let mut simulated = f64::NAN;
    for (k, scheme) in ["paper", "fast"].iter().enumerate() {
        let out = tmp.join(format!("figure1b_{scheme}"));
        let a: Vec<String> = ["run", "--scheme", scheme, "--quiet"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let what = || format!("figure 1(b) run, --scheme {scheme}");
        timed_run(exe, &a, &out).map_err(failed(what()))?;
        let summary = Summary::read(&out).map_err(failed(what()))?;
        let dt = [crate::scene::PAPER_SCHEME.dt, crate::scene::FAST_SCHEME.dt][k];
        simulated = summary.steps as f64 * dt;
        let wall = summary.ns_per_atom_step * 1e-9 * summary.steps as f64 * (128.0 * 128.0);
        let _ = writeln!(
            text,
            "| native --scheme {scheme} | {simulated:.1} | {wall:.1} | measured (whole run) |"
        );
    }
    if let Some((_, row)) = rates.iter().find(|(size, _)| *size == 128) {
        for (label, rate) in [
            ("LAMMPS, paper's scheme", row[0]),
            ("LAMMPS gjf at the fast dt", row[1]),
        ] {
            let _ = writeln!(
                text,
                "| {label} | {simulated:.1} | {:.0} | its measured s/tau at L \
                = 128 times the simulated tau |",
                rate * simulated
            );
        }
    }
    Ok(text)
}

/// `springnet bench`.
/// Runs every measurement of `options` and writes the report; `print_line` gets a line per size as it
/// is measured. Returns the report's path.
pub fn bench(options: &BenchOptions, print_line: &dyn Fn(&str)) -> Result<PathBuf, BenchError> {
    let args = options;
    let tmp = tempfile::tempdir().map_err(|source| BenchError::Io {
        path: std::env::temp_dir(),
        source,
    })?;
    let have_lammps = !args.skip_lammps && which("lmp").is_some();
    let have_mpi = have_lammps && which("mpirun").is_some();
    let mut table = String::new();
    let header = "| L | atoms | steps | native 1T fast | native 2T fast | native 1T lammps-noise \
        | LAMMPS 1 rank | LAMMPS 2 ranks | 1T vs LAMMPS | 2T vs LAMMPS 2 ranks | lammps-noise vs \
        LAMMPS | 2T speed-up | peak RSS native 1T (B/node) \
        |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    table += header;
    print_line(&format!(
        "{:>5} {:>8} {:>7} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7} {:>6} {:>8}",
        "L",
        "atoms",
        "steps",
        "nat1T",
        "nat2T",
        "natLmp",
        "lmp1",
        "lmp2",
        "1T/x",
        "2T/x",
        "exact/x",
        "2T/1T",
        "B/node"
    ));
    for &size in &args.sizes {
        let atoms = size * size;
        let steps = ((args.atom_steps / atoms as f64) as u64)
            .max(200)
            .div_ceil(100)
            * 100;
        let base = scene_args(size, steps);
        let with = |extra: &[&str]| -> Vec<String> {
            let mut v = vec!["run".to_string()];
            v.extend(base.iter().cloned());
            v.extend(extra.iter().map(|s| s.to_string()));
            v
        };
        let dir = |name: &str| tmp.path().join(format!("{name}{size}"));
        let run = |a: Vec<String>, name: &str| {
            timed_run(&args.exe, &a, &dir(name)).map_err(failed(format!("L = {size}, {name}")))
        };
        let fast1 = run(with(&[]), "fast1")?;
        let fast2 = run(with(&["--threads", "2"]), "fast2")?;
        let exact = run(with(&["--noise", "lammps"]), "exact")?;
        let lammps_ns = |np: usize| -> Result<f64, BenchError> {
            let mut a = vec!["lammps".to_string()];
            a.extend(base.iter().cloned());
            a.extend(["--np".to_string(), np.to_string()]);
            Ok(run(a, &format!("lmp{np}_"))?.ns)
        };
        let (l1, l2) = (
            if have_lammps { lammps_ns(1)? } else { f64::NAN },
            if have_mpi { lammps_ns(2)? } else { f64::NAN },
        );
        let bytes_per_node = fast1.peak_rss as f64 / atoms as f64;
        print_line(&format!(
            "{size:>5} {atoms:>8} {steps:>7} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>7.1} \
                {:>7.1} {:>7.1} {:>6.2} {:>8.0}",
            fast1.ns,
            fast2.ns,
            exact.ns,
            l1,
            l2,
            l1 / fast1.ns,
            l2 / fast2.ns,
            l1 / exact.ns,
            fast1.ns / fast2.ns,
            bytes_per_node
        ));
        let _ = writeln!(
            table,
            "| {size} | {atoms} | {steps} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1}x | \
                {:.1}x | {:.1}x | {:.2}x | {:.0} |",
            fast1.ns,
            fast2.ns,
            exact.ns,
            l1,
            l2,
            l1 / fast1.ns,
            l2 / fast2.ns,
            l1 / exact.ns,
            fast1.ns / fast2.ns,
            bytes_per_node
        );
    }
    let cpu = super::machine::cpu_model();
    let cores = super::machine::cores();
    let date = Command::new("date")
        .arg("-u")
        .arg("+%Y-%m-%d %H:%M UTC")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let (answer_table, rates) = if args.answer_sizes.is_empty() {
        (String::new(), Vec::new())
    } else {
        let sizes = (args.answer_sizes.as_slice(), 0.1);
        time_to_answer(args, sizes, tmp.path(), have_lammps, print_line)?
    };
    let strong_friction = crate::scene::FAST_SCHEME.min_damp();
    let (friction_table, _) = if args.strong_friction_sizes.is_empty() {
        (String::new(), Vec::new())
    } else {
        let sizes = (args.strong_friction_sizes.as_slice(), strong_friction);
        time_to_answer(args, sizes, tmp.path(), have_lammps, print_line)?
    };
    let threads_table = if args.thread_sizes.is_empty() || args.thread_pairs == 0 {
        String::new()
    } else {
        two_threads(args, tmp.path(), print_line)?
    };
    let figure = if args.figure_run {
        Some(figure_run(&args.exe, tmp.path(), &rates)?)
    } else {
        None
    };
    let mut doc = String::new();
    let _ = writeln!(
        doc,
        "# Performance: native against LAMMPS (measured by `springnet bench`)\n"
    );
    let _ = writeln!(
        doc,
        "Machine: {cpu}, {cores} cores. Date: {date}. Load average at the end: {}.\n",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let _ = writeln!(
        doc,
        "Scene: p = 0.65, T* = 1e-4, lambda = 0.03, erate 0.001, deformation \
        and rupture checks on, no equilibration; the same deck for both engines. ns per \
        atom-step: native from its step loop, LAMMPS from its own Loop time. Ratios are LAMMPS \
        time over native time (higher is better).\n"
    );
    doc += &table;
    if !answer_table.is_empty() {
        let _ = writeln!(
            doc,
            "\n## Time to the answer\n\nWall seconds per simulated tau on one \
            thread, the same fracture scene (p = 0.65, T* = 1e-4, erate 0.001, rupture checks and \
            trace rows every 0.1 tau, no equilibration) over the same simulated window in each \
            way; LAMMPS timed by its own Loop time (its setup excluded, its output inside the \
            loop included), serial; native from its step loop (network build and indexing \
            excluded, the run's setup force pass and its trace and broken-bond output included). \
            The fast path is `--scheme fast` (GJF at dt = {}, validated in docs/accuracy.md). \
            Every way runs once per round, {} rounds, the order reversed every other round; the \
            times are each way's median, the ratios the medians of the rounds' ratios of the \
            other way's time to the fast path's (the last column: one native GJF step's time \
            over one mirror step's).\n",
            crate::scene::FAST_SCHEME.dt,
            args.rounds()
        );
        doc += &answer_table;
    }
    if !friction_table.is_empty() {
        let _ = writeln!(
            doc,
            "\n### At figure S4's strongest friction (damp = {strong_friction}, zeta = {})\n\n\
            The same table with `--damp {strong_friction}`: the fast path takes GJF at dt = {} \
            there (docs/accuracy.md, \"Other frictions\"); LAMMPS's gjf at that dt.\n",
            1.0 / strong_friction,
            crate::scene::FAST_SCHEME
                .dt_at(strong_friction, crate::scene::FAST_SCHEME_MU)
                .unwrap_or(f64::NAN)
        );
        doc += &friction_table;
    }
    if !threads_table.is_empty() {
        let _ = writeln!(
            doc,
            "\n## Two threads on one run\n\nThe fast path (`--scheme fast`, GJF at dt = {}) on \
            the scene above, one run on 1 and on 2 threads (`--threads 2`), in alternating pairs; \
            ns per atom-step from the step loop. The traces of a pair must be byte-identical.\n",
            crate::scene::FAST_SCHEME.dt
        );
        doc += &threads_table;
    }
    if let Some(figure) = figure {
        let _ = writeln!(
            doc,
            "\n### One whole figure-1(b) run (L = 128, to failure)\n"
        );
        doc += &figure;
    }
    if let Some(dir) = args.report.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    let existing = std::fs::read_to_string(&args.report).unwrap_or_default();
    // Keep the hand-written analysis below the generated table, if there is one.
    let marker = "<!-- analysis -->";
    if let Some(pos) = existing.find(marker) {
        doc += "\n";
        doc += &existing[pos..];
    }
    crate::observe::files::write_atomic(&args.report, doc.as_bytes()).map_err(|source| {
        BenchError::Io {
            path: args.report.clone(),
            source,
        }
    })?;
    Ok(args.report.clone())
}
