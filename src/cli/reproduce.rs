//! `springnet reproduce FIGURE`: the paper's grid for one figure (src/study/paper.rs), run as
//! sweeps (or modulus points) on the validated fast path or the paper's scheme, resumable, on
//! every core or emitted as Slurm arrays; then the figure's panels as SVG and the tables behind
//! them as CSV.
//!
//! Layout under `--out` (default runs/paper): `pool/NAME/runs/RUN` holds the run folders, shared
//! by every figure whose grid draws on them (figures 4, 5, 6 and 8 share the L = 128 fracture
//! runs); `FIGURE/partK/` is one sweep of the figure (plan.json, results.csv, summary.csv, its
//! `runs` a link into the pool); `FIGURE/figures/` the panels, `FIGURE/tables/` the CSVs and
//! `FIGURE/reproduce.json` the grid, the scale and the commands.

use super::sweep::Emit;
use super::{Exit, Failure};
use anyhow::{anyhow, Context};
use clap::Args;
use springnet::compare::report::figures::{LineChart, Series};
use springnet::compare::report::sig;
use springnet::rundir::StopSignal;
use springnet::scene::Scheme;
use springnet::study::paper::{with_schemes, Figure, Part, Protocol, Scale};
use springnet::study::sweep::slurm::{sbatch_output, shell_quote};
use springnet::study::sweep::SweepEngine;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Flags of `springnet reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// The figure, in the paper's order: linear (fig. 2), nonlinear (3), macro (4), damage (5),
    /// patterns (6), size (7), heterogeneity (8), driving (supplement S4).
    #[arg(value_enum)]
    pub figure: Figure,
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
    /// fast: GJF at dt = 0.02, validated against the paper's scheme (docs/accuracy.md);
    /// paper: LAMMPS's scheme at dt = 0.001.
    #[arg(long, value_enum, default_value = "fast")]
    pub scheme: Scheme,
    /// Solver of the fracture and unbreakable runs.
    #[arg(long, value_enum, default_value = "native")]
    pub engine: SweepEngine,
    /// Runs at once [default: the number of cores].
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
    /// Print the grid and the number of runs, run nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// No progress bars or messages.
    #[arg(long)]
    pub quiet: bool,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "runs/paper")]
    pub out: PathBuf,
}

/// What reproduce.json records.
#[derive(serde::Serialize)]
struct Record<'a> {
    figure: &'a str,
    paper_figure: &'a str,
    scheme: Scheme,
    engine: SweepEngine,
    scaled: &'a str,
    parts: &'a [PartRecord],
    commands: Vec<String>,
    /// Wall time of this invocation (a resumed or --plot-only call counts only its own part).
    wall_seconds: f64,
    /// What the figure's finished runs cost, whenever they ran: the sum of their summaries'
    /// wall_seconds, each run on one core (fracture and unbreakable parts), and of the modulus
    /// points' network_seconds (one network on one core; points written before 2026-12-17's
    /// third stop count 0).
    run_core_seconds: f64,
    /// The finished runs (a modulus point: its percolating networks) that sum counts.
    runs_finished: usize,
    cores: usize,
    figures: Vec<String>,
}

/// A part and the scheme that ran it.
#[derive(serde::Serialize)]
struct PartRecord {
    #[serde(flatten)]
    part: Part,
    scheme: Scheme,
}

/// `springnet reproduce`.
pub fn main(args: ReproduceArgs) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let scale = Scale {
        seeds: args.seeds,
        sizes: nonempty(&args.sizes),
        p: nonempty(&args.p_values),
    };
    if args.seeds == Some(0) || args.sizes.iter().any(|&l| l < 4 || l % 2 != 0) {
        return Err(Failure::input(anyhow!(
            "--seeds must be at least 1 and --sizes even and at least 4"
        )));
    }
    let (scaled, scale_note) = scale.apply(&args.figure.parts()).map_err(Failure::input)?;
    let (parts, scheme_note) = with_schemes(&scaled, args.scheme);
    let note = [scale_note, scheme_note]
        .into_iter()
        .filter(|n| !n.is_empty())
        .collect::<Vec<_>>()
        .join("; ");
    let fig_dir = args.out.join(args.figure.name());
    let commands = commands(&args, &parts, &fig_dir);
    let total: u64 = parts.iter().map(|(p, _)| p.runs()).sum();
    if args.dry_run {
        println!(
            "reproduce {} (figure {}): {} parts, {total} runs{}",
            args.figure.name(),
            args.figure.number(),
            parts.len(),
            if note.is_empty() {
                String::new()
            } else {
                format!("; {note}")
            }
        );
        for ((part, scheme), c) in parts.iter().zip(&commands) {
            println!(
                "  {} runs ({} scheme): {}\n    {}",
                part.runs(),
                scheme.spec().name,
                part.source,
                c.iter()
                    .map(|a| shell_quote(Path::new(a)))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        return Ok(());
    }
    std::fs::create_dir_all(&fig_dir)
        .with_context(|| format!("creating {}", fig_dir.display()))
        .map_err(Failure::input)?;
    // The commands that run the figure's points (recorded by --plot-only too).
    let all_commands: Vec<String> = commands
        .iter()
        .flat_map(|c| c.split(|a| a == "&&").map(|point| point.join(" ")))
        .collect();
    if !args.plot_only {
        let signals = StopSignal::install().map_err(Failure::input)?;
        for (k, ((part, scheme), part_commands)) in parts.iter().zip(&commands).enumerate() {
            link_pool(&args, part, *scheme, &part_dir(&fig_dir, k)).map_err(Failure::input)?;
            let points: Vec<&[String]> = part_commands.split(|a| a == "&&").collect();
            if args.emit.is_some() && part.protocol == Protocol::Modulus {
                write_modulus_array(&args, &part_dir(&fig_dir, k), &points)
                    .map_err(Failure::input)?;
                continue;
            }
            say(
                &args,
                &format!("part {} of {}: {}", k + 1, parts.len(), part.source),
            );
            for (i, c) in points.iter().enumerate() {
                let point = (part.protocol == Protocol::Modulus)
                    .then(|| point_out(c))
                    .flatten();
                if let Some(dir) = &point {
                    say(
                        &args,
                        &format!(
                            "  point {} of {}: {}",
                            i + 1,
                            points.len(),
                            dir.file_name()
                                .map_or(String::new(), |n| n.to_string_lossy().into_owned())
                        ),
                    );
                }
                let began = std::time::Instant::now();
                run_child(c, &signals)?;
                if let Some(dir) = &point {
                    say(&args, &point_summary(dir, began.elapsed()));
                }
            }
        }
        if args.emit.is_some() {
            let script = write_submit(&fig_dir, &parts).map_err(Failure::input)?;
            say(&args, &format!("submit with: bash {}; then draw with: springnet reproduce {} --plot-only --out {}", script.display(), args.figure.name(), args.out.display()));
            return Ok(());
        }
    }
    let figures = draw(args.figure, &fig_dir, &parts, &note, &args).map_err(Failure::input)?;
    let (run_core_seconds, runs_finished) =
        run_cost(&args, &fig_dir, &parts).map_err(Failure::input)?;
    let record = Record {
        figure: args.figure.name(),
        paper_figure: args.figure.number(),
        scheme: args.scheme,
        engine: args.engine,
        scaled: &note,
        parts: &parts
            .iter()
            .map(|(p, s)| PartRecord {
                part: p.clone(),
                scheme: *s,
            })
            .collect::<Vec<_>>(),
        commands: all_commands,
        wall_seconds: started.elapsed().as_secs_f64(),
        run_core_seconds,
        runs_finished,
        cores: std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
        figures: figures.iter().map(|f| f.display().to_string()).collect(),
    };
    let text = serde_json::to_string_pretty(&record).expect("record serialises") + "\n";
    springnet::observe::files::write_atomic(&fig_dir.join("reproduce.json"), text.as_bytes())
        .map_err(Failure::input)?;
    if !args.quiet {
        for f in &figures {
            println!("{}", f.display());
        }
    }
    Ok(())
}

/// The `--out` folder of one child command.
fn point_out(command: &[String]) -> Option<PathBuf> {
    command
        .iter()
        .position(|w| w == "--out")
        .and_then(|k| command.get(k + 1))
        .map(PathBuf::from)
}

/// One line on a finished modulus point, for a log that has no progress bar (a batch job's):
/// E, Gamma_mech, its networks and the wall time it took here (near zero when kept from before).
fn point_summary(dir: &Path, wall: std::time::Duration) -> String {
    match springnet::study::elasticity::ModulusPoint::read(dir) {
        Ok(q) => format!(
            "    E / mu = {} ± {}, Gamma_mech = {} ± {}, {} networks ({} percolating), {:.0} s",
            sig(q.youngs_modulus),
            sig(q.youngs_modulus_sem),
            sig(q.gamma_mech),
            sig(q.gamma_mech_sem),
            q.networks,
            q.percolating,
            wall.as_secs_f64()
        ),
        Err(e) => format!("    {e}"),
    }
}

/// `None` for a flag not given (an empty list).
fn nonempty<T: Clone>(v: &[T]) -> Option<Vec<T>> {
    (!v.is_empty()).then(|| v.to_vec())
}

fn say(args: &ReproduceArgs, message: &str) {
    if !args.quiet {
        eprintln!("{message}");
    }
}

fn part_dir(fig_dir: &Path, k: usize) -> PathBuf {
    fig_dir.join(format!("part{}", k + 1))
}

/// The folder of one point (L, p, T*) of a modulus part, in its pool.
fn modulus_point_dir(
    args: &ReproduceArgs,
    part: &Part,
    scheme: Scheme,
    size: usize,
    p: f64,
    tstar: f64,
) -> PathBuf {
    pool_dir(args, part, scheme).join(format!("L{size}_p{p}_T{tstar:e}"))
}

/// The finished points of a modulus part's grid (the pool may hold other sizes and p of
/// earlier, scaled-down invocations; they are not this figure's).
fn finished_modulus_points(args: &ReproduceArgs, part: &Part, scheme: Scheme) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    for &size in &part.sizes {
        for &p in &part.p {
            for &t in &part.tstar {
                dirs.push(modulus_point_dir(args, part, scheme, size, p, t));
            }
        }
    }
    dirs.retain(|d| d.join("modulus.json").exists());
    dirs
}

fn pool_dir(args: &ReproduceArgs, part: &Part, scheme: Scheme) -> PathBuf {
    let scheme = scheme.spec().name;
    let engine = match args.engine {
        SweepEngine::Native => "native",
        SweepEngine::Lammps => "lammps",
    };
    args.out.join("pool").join(part.pool(scheme, engine))
}

/// The part's folder, with its `runs` a link into the pool. A link into another pool (the part
/// ran on another scheme or engine before, say before its T* entered the fast path's validated
/// range) is pointed at this one; the other pool's runs stay where they are.
fn link_pool(args: &ReproduceArgs, part: &Part, scheme: Scheme, dir: &Path) -> anyhow::Result<()> {
    let runs = std::path::absolute(pool_dir(args, part, scheme).join("runs"))?;
    std::fs::create_dir_all(&runs).with_context(|| format!("creating {}", runs.display()))?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let link = dir.join("runs");
    match std::fs::read_link(&link) {
        Ok(target) if target == runs => return Ok(()),
        Ok(_) => {
            std::fs::remove_file(&link).with_context(|| format!("replacing {}", link.display()))?
        }
        Err(_) if std::fs::symlink_metadata(&link).is_ok() => {
            anyhow::bail!("{} is not a link into the pool", link.display())
        }
        Err(_) => {}
    }
    std::os::unix::fs::symlink(&runs, &link)
        .with_context(|| format!("linking {}", link.display()))?;
    Ok(())
}

fn list<T: ToString>(v: &[T]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// The springnet commands of each part (several, joined by "&&", for modulus points).
fn commands(args: &ReproduceArgs, parts: &[(Part, Scheme)], fig_dir: &Path) -> Vec<Vec<String>> {
    let s = |v: &str| v.to_string();
    parts
        .iter()
        .enumerate()
        .map(|(k, (part, part_scheme))| {
            let scheme = part_scheme.spec().name;
            let common = |c: &mut Vec<String>| {
                c.extend([
                    s("--seed"),
                    s("1"),
                    s("--erate"),
                    part.strain_rate.to_string(),
                    s("--damp"),
                    part.damp.to_string(),
                    s("--scheme"),
                    s(scheme),
                    s("--quiet"),
                ]);
                if let Some(j) = args.jobs {
                    c.extend([s("--jobs"), j.to_string()]);
                }
            };
            let engine = |c: &mut Vec<String>| {
                if args.engine == SweepEngine::Lammps {
                    c.extend([s("--engine"), s("lammps"), s("--np"), args.np.to_string()]);
                    if let Some(lmp) = &args.lmp {
                        c.extend([s("--lmp"), lmp.display().to_string()]);
                    }
                }
            };
            match part.protocol {
                Protocol::Modulus => {
                    let mut all = Vec::new();
                    for &size in &part.sizes {
                        for &p in &part.p {
                            for &t in &part.tstar {
                                if !all.is_empty() {
                                    all.push(s("&&"));
                                }
                                let out = modulus_point_dir(args, part, *part_scheme, size, p, t);
                                all.extend([
                                    s("modulus"),
                                    s("--size"),
                                    size.to_string(),
                                    s("--p"),
                                    p.to_string(),
                                    s("--tstar"),
                                    format!("{t:e}"),
                                    s("--seeds"),
                                    part.seeds.to_string(),
                                ]);
                                all.extend([
                                    s("--equilibrate"),
                                    s("100"),
                                    s("--average"),
                                    s("1900"),
                                    s("--strain"),
                                    s("0.015"),
                                    s("--reuse"),
                                ]);
                                common(&mut all);
                                engine(&mut all);
                                all.extend([s("--out"), out.display().to_string()]);
                            }
                        }
                    }
                    all
                }
                Protocol::Fracture | Protocol::Unbreakable => {
                    let mut c = vec![
                        s("sweep"),
                        s("--sizes"),
                        list(&part.sizes),
                        s("--p-values"),
                        list(&part.p),
                        s("--tstars"),
                        part.tstar
                            .iter()
                            .map(|t| format!("{t:e}"))
                            .collect::<Vec<_>>()
                            .join(","),
                    ];
                    match part.lambda {
                        Some(l) => c.extend([s("--lambdas"), l.to_string()]),
                        None => c.extend([s("--unbreakable"), s("--max-strain"), s("1.0")]),
                    }
                    c.extend([s("--seeds"), part.seeds.to_string()]);
                    common(&mut c);
                    engine(&mut c);
                    if args.emit.is_some() {
                        c.extend([s("--emit"), s("slurm")]);
                    }
                    c.extend([s("--out"), part_dir(fig_dir, k).display().to_string()]);
                    c
                }
            }
        })
        .collect()
}

/// Runs one springnet command as a child; SIGINT / SIGTERM stop it too (it records interrupted
/// in its run folders; running reproduce again resumes).
fn run_child(command: &[String], signals: &StopSignal) -> Result<(), Failure> {
    let exe = std::env::current_exe().map_err(Failure::input)?;
    let mut cmd = Command::new(exe);
    cmd.args(command);
    if let Some(isa) = springnet::simd::forced() {
        cmd.args(["--isa", isa.name()]); // the children run on the unit this command was given
    }
    let mut child = cmd.spawn().map_err(Failure::input)?;
    let status = loop {
        if let Some(status) = child.try_wait().map_err(Failure::input)? {
            break status;
        }
        if signals.requested() {
            // SAFETY: signalling our own child.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
            let _ = child.wait();
            return Err(Failure::stopped(
                signals,
                anyhow!(
                    "stopped by {}; run the same command again to resume",
                    signals.name()
                ),
            ));
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    match status.code() {
        Some(0) => Ok(()),
        Some(code) => Err(Failure {
            exit: if code == 3 {
                Exit::Numerical
            } else {
                Exit::BadInput
            },
            error: anyhow!("springnet {} exited with {code}", command.join(" ")),
        }),
        None => Err(Failure::input(anyhow!(
            "springnet {} was killed",
            command.join(" ")
        ))),
    }
}

/// The Slurm array of a modulus part, in its part folder.
const MODULUS_SLURM_FILE: &str = "modulus.slurm";

/// A Slurm job array with one task per modulus point of a part (`springnet modulus` over the
/// point's networks), run from the folder `reproduce` was started in so the pool paths hold.
/// A finished point is kept (`modulus --reuse`).
fn write_modulus_array(
    args: &ReproduceArgs,
    dir: &Path,
    points: &[&[String]],
) -> anyhow::Result<PathBuf> {
    let exe = std::path::absolute(std::env::current_exe()?)?;
    let cwd = std::env::current_dir()?;
    let logs = std::path::absolute(dir.join("slurm"))?;
    // Slurm opens each task's --output file before the script runs.
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    // Each task runs --jobs networks at once (one without --jobs: the task's single CPU); in
    // LAMMPS each of them takes --np ranks, one Slurm task per rank.
    let jobs = args.jobs.unwrap_or(1).max(1);
    let (ranks, cpus) = if args.engine == SweepEngine::Lammps {
        (args.np.max(1) * jobs, 1)
    } else {
        (1, jobs)
    };
    let mut script = format!(
        "#!/bin/bash\n\
         # springnet reproduce {figure}: {n} linear-modulus points as a Slurm job array (one task per\n\
         # point, its networks in turn). Submit with: sbatch {this}\n\
         # A finished point is kept (modulus --reuse); draw afterwards with reproduce --plot-only.\n\
         #SBATCH --job-name=springnet-modulus\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks={ranks}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --output={output}\n\
         set -euo pipefail\n\
         cd {cwd}\n\
         case \"${{SLURM_ARRAY_TASK_ID:?run under sbatch or set SLURM_ARRAY_TASK_ID}}\" in\n",
        figure = args.figure.name(),
        n = points.len(),
        this = shell_quote(&std::path::absolute(dir.join(MODULUS_SLURM_FILE))?),
        last = points.len().saturating_sub(1),
        output = sbatch_output(&logs, "task_%a.out"),
        cwd = shell_quote(&cwd),
    );
    for (k, words) in points.iter().enumerate() {
        let quoted = |w: &String| shell_quote(Path::new(w));
        let command = words.iter().map(quoted).collect::<Vec<_>>().join(" ");
        script += &format!("  {k}) exec {} {command} ;;\n", shell_quote(&exe));
    }
    script += "  *) echo \"no task $SLURM_ARRAY_TASK_ID in this array\" >&2; exit 2 ;;\nesac\n";
    let path = dir.join(MODULUS_SLURM_FILE);
    springnet::observe::files::write_atomic(&path, script.as_bytes())?;
    Ok(path)
}

/// FIGURE/submit.sh: sbatch of every part's array (a sweep's, or a modulus part's).
fn write_submit(fig_dir: &Path, parts: &[(Part, Scheme)]) -> anyhow::Result<PathBuf> {
    let mut script = String::from("#!/bin/bash\n# Submits every Slurm array of this figure; afterwards draw it with reproduce --plot-only.\nset -euo pipefail\n");
    for (k, (part, _)) in parts.iter().enumerate() {
        let dir = part_dir(fig_dir, k);
        let array = if part.protocol == Protocol::Modulus {
            MODULUS_SLURM_FILE
        } else {
            springnet::study::sweep::SLURM_FILE
        };
        script += &format!(
            "sbatch {}\n",
            shell_quote(&std::path::absolute(dir.join(array))?)
        );
    }
    let path = fig_dir.join("submit.sh");
    springnet::observe::files::write_atomic(&path, script.as_bytes())?;
    Ok(path)
}

/// The summed wall_seconds and the count of the finished runs of the figure's sweep parts (a run
/// two parts share counts once).
fn run_cost(
    args: &ReproduceArgs,
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
) -> anyhow::Result<(f64, usize)> {
    // A modulus point counts its percolating networks and their core-seconds (0 in reports
    // older than the field).
    let (mut modulus_seconds, mut modulus_networks) = (0.0, 0);
    for (part, scheme) in parts
        .iter()
        .filter(|(p, _)| p.protocol == Protocol::Modulus)
    {
        for point in finished_modulus_points(args, part, *scheme) {
            // A report that cannot be read counts nothing here; drawing names it.
            let Some(v) = std::fs::read_to_string(point.join("modulus.json"))
                .ok()
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            else {
                continue;
            };
            modulus_networks += v
                .get("runs")
                .and_then(|r| r.as_array())
                .map_or(0, |r| r.len());
            modulus_seconds += v
                .get("network_seconds")
                .and_then(|s| s.as_f64())
                .unwrap_or(0.0);
        }
    }
    let mut seen = std::collections::BTreeMap::new();
    for (k, _) in parts
        .iter()
        .enumerate()
        .filter(|(_, (p, _))| p.protocol != Protocol::Modulus)
    {
        let dir = part_dir(fig_dir, k);
        for run in springnet::study::sweep::Plan::read(&dir)?.runs {
            let folder = springnet::study::sweep::run_dir(&dir, &run);
            if springnet::rundir::is_finished(&folder) {
                let cost = springnet::rundir::Summary::read(&folder)
                    .map(|s| s.wall_seconds)
                    .unwrap_or(0.0);
                seen.insert(std::fs::canonicalize(&folder).unwrap_or(folder), cost);
            }
        }
    }
    Ok((
        modulus_seconds + seen.values().sum::<f64>(),
        modulus_networks + seen.len(),
    ))
}

/// Draws the figure's panels into FIGURE/figures and its tables into FIGURE/tables.
fn draw(
    figure: Figure,
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
    note: &str,
    args: &ReproduceArgs,
) -> anyhow::Result<Vec<PathBuf>> {
    let (figs, tables) = (fig_dir.join("figures"), fig_dir.join("tables"));
    for d in [&figs, &tables] {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    let mut written = Vec::new();
    for (k, (part, scheme)) in parts.iter().enumerate() {
        let dir = part_dir(fig_dir, k);
        let out = if parts.len() > 1 && figure != Figure::Size {
            figs.join(format!("part{}", k + 1))
        } else {
            figs.clone()
        };
        match part.protocol {
            Protocol::Modulus => {
                // One set of panels and tables per size (figures/L64/, tables/L64/ when there
                // are several).
                for &size in &part.sizes {
                    let one = Part {
                        sizes: vec![size],
                        ..part.clone()
                    };
                    let points = finished_modulus_points(args, &one, *scheme);
                    anyhow::ensure!(
                        !points.is_empty(),
                        "no finished point of L = {size} of this grid in {}",
                        pool_dir(args, part, *scheme).display()
                    );
                    let (out, tables) = if part.sizes.len() > 1 {
                        (
                            out.join(format!("L{size}")),
                            tables.join(format!("L{size}")),
                        )
                    } else {
                        (out.clone(), tables.clone())
                    };
                    for d in [&out, &tables] {
                        std::fs::create_dir_all(d)?;
                    }
                    written.extend(super::linear_figures::modulus_figures(
                        &points,
                        &out,
                        &tables,
                        Some(&Figure::LINEAR_PANEL_B),
                    )?);
                }
            }
            Protocol::Fracture | Protocol::Unbreakable => {
                springnet::study::sweep::write_tables(
                    &dir,
                    &springnet::study::sweep::Plan::read(&dir)?,
                )?;
                std::fs::copy(
                    dir.join(springnet::study::sweep::SUMMARY_FILE),
                    tables.join(format!("part{}_summary.csv", k + 1)),
                )?;
                std::fs::copy(
                    dir.join(springnet::study::sweep::RESULTS_FILE),
                    tables.join(format!("part{}_results.csv", k + 1)),
                )?;
                std::fs::create_dir_all(&out)?;
                match figure {
                    Figure::Patterns => {
                        written.extend(pattern_pictures(&dir, &out, |_| true, None)?)
                    }
                    Figure::Heterogeneity => {
                        written.extend(super::plot::sweep_figures(&dir, None, &out)?);
                        let (tstars, strain) = Figure::HETEROGENEITY_MAPS;
                        written.extend(pattern_pictures(
                            &dir,
                            &out,
                            |t| tstars.contains(&t),
                            Some(strain),
                        )?);
                    }
                    Figure::Size => {}
                    _ => {
                        // The tables behind the panels (figure 3's stress ratio) go with the others.
                        for f in super::plot::sweep_figures(&dir, None, &out)? {
                            if f.extension().is_some_and(|e| e == "csv") {
                                let to = tables.join(format!(
                                    "part{}_{}",
                                    k + 1,
                                    f.file_name().expect("a file").to_string_lossy()
                                ));
                                std::fs::rename(&f, &to)?;
                                written.push(to);
                            } else {
                                written.push(f);
                            }
                        }
                    }
                }
            }
        }
    }
    if figure == Figure::Size {
        written.extend(size_panels(fig_dir, parts, &figs, &tables)?);
    }
    if figure == Figure::Driving {
        let summaries: Vec<(&Part, PathBuf)> = parts
            .iter()
            .enumerate()
            .map(|(k, (part, _))| {
                (
                    part,
                    part_dir(fig_dir, k).join(springnet::study::sweep::SUMMARY_FILE),
                )
            })
            .collect();
        written.extend(super::driving_figures::driving_panels(
            &summaries, &figs, &tables,
        )?);
    }
    if !note.is_empty() {
        for f in written
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "svg"))
        {
            stamp(f, note)?;
        }
    }
    Ok(written)
}

/// The network pictures of the first network of every (p, T*) of the part whose T* `pick`s:
/// broken bonds, and bond extension (map and histogram) at `at_strain` (default: the peak).
/// Figure 6 takes every T* at the peak; figure 8(a-d) two T* at 10 % strain.
fn pattern_pictures(
    dir: &Path,
    out: &Path,
    pick: impl Fn(f64) -> bool,
    at_strain: Option<f64>,
) -> anyhow::Result<Vec<PathBuf>> {
    let plan = springnet::study::sweep::Plan::read(dir)?;
    let mut written = Vec::new();
    for run in plan
        .runs
        .iter()
        .filter(|r| r.scene.seed == 1 && pick(r.scene.tstar))
    {
        let run_dir = springnet::study::sweep::run_dir(dir, run);
        if springnet::rundir::is_finished(&run_dir) {
            let o = out.join(&run.name);
            std::fs::create_dir_all(&o)?;
            // A network that failed before the strain asked for is drawn at its peak (the
            // picture's title gives the strain).
            let failed_before = |s: f64| {
                springnet::rundir::Summary::read(&run_dir)
                    .ok()
                    .and_then(|m| m.failure_strain)
                    .is_some_and(|f| f < s)
            };
            let strain = at_strain.filter(|&s| !failed_before(s));
            written.extend(super::plot::network_figures(&run_dir, strain, &o)?);
        }
    }
    Ok(written)
}

/// Figure 7: sigma_p and Delta sigma_max against L per T*, one chart per (p, lambda), and the
/// finite-size fit of each (`springnet fit-size` on the merged table).
fn size_panels(
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
    figs: &Path,
    tables: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let mut fits = Vec::new();
    let mut pairs: Vec<(f64, Option<f64>)> =
        parts.iter().map(|(p, _)| (p.p[0], p.lambda)).collect();
    pairs.dedup();
    for (p, lambda) in pairs {
        let lam = lambda.unwrap_or(0.0);
        let mut rows: Vec<csv::StringRecord> = Vec::new();
        let mut header = None;
        for (k, _) in parts
            .iter()
            .enumerate()
            .filter(|(_, (part, _))| part.p[0] == p && part.lambda == lambda)
        {
            let mut reader = csv::Reader::from_path(
                part_dir(fig_dir, k).join(springnet::study::sweep::SUMMARY_FILE),
            )?;
            header = Some(reader.headers()?.clone());
            rows.extend(reader.records().collect::<Result<Vec<_>, _>>()?);
        }
        let header = header.ok_or_else(|| anyhow!("no summary for p = {p}"))?;
        let col = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| anyhow!("summary.csv has no {name}"))
        };
        let (cl, ct, cs, cse, cd, cdse) = (
            col("size")?,
            col("tstar")?,
            col("peak_stress")?,
            col("peak_stress_sem")?,
            col("max_stress_drop")?,
            col("max_stress_drop_sem")?,
        );
        let table = tables.join(format!("size_p{p}_lam{lam}.csv"));
        let mut w = csv::Writer::from_path(&table)?;
        w.write_record(&header)?;
        for r in &rows {
            w.write_record(r)?;
        }
        w.flush()?;
        written.push(table.clone());
        let mut tstars: Vec<f64> = rows.iter().filter_map(|r| r[ct].parse().ok()).collect();
        tstars.sort_by(f64::total_cmp);
        tstars.dedup();
        let num = |r: &csv::StringRecord, c: usize| r[c].parse::<f64>().unwrap_or(f64::NAN);
        let mut series = Vec::new();
        for &t in &tstars {
            let mut at: Vec<&csv::StringRecord> = rows.iter().filter(|r| num(r, ct) == t).collect();
            at.sort_by(|a, b| num(a, cl).total_cmp(&num(b, cl)));
            series.push(Series {
                label: format!("sigma_p, T* = {t:.2e}"),
                points: at
                    .iter()
                    .map(|r| (num(r, cl), num(r, cs), num(r, cse)))
                    .collect(),
            });
            series.push(Series {
                label: format!("Delta sigma_max, T* = {t:.2e}"),
                points: at
                    .iter()
                    .map(|r| (num(r, cl), num(r, cd), num(r, cdse)))
                    .collect(),
            });
        }
        let chart = LineChart {
            title: format!("Peak stress and largest drop against L (p = {p}, lambda = {lam})"),
            x_label: "L".into(),
            y_label: "stress / mu".into(),
            log_x: true,
            log_y: true,
            markers: true,
            series,
        };
        let path = figs.join(format!("size_p{p}_lam{lam}.svg"));
        chart.write(&path)?;
        written.push(path);
        // The finite-size law per T* (`springnet fit-size`; a group with too few sizes has
        // no fit, which fit.json says).
        let fit = tables.join(format!("fit_p{p}_lam{lam}.json"));
        let exe = std::env::current_exe()?;
        Command::new(exe)
            .arg("fit-size")
            .arg(&table)
            .arg("--out")
            .arg(&fit)
            .arg("--quiet")
            .status()?;
        if fit.exists() {
            fits.push((
                p,
                lam,
                serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&fit)?)?,
            ));
            written.push(fit);
        }
    }
    // (e) sigma_p_inf / sigma_p_inf,ath against T* / (lambda^2 / 2), the athermal reference being
    // each pair's lowest T*; (f) L_min against T*.
    let (mut ratio, mut l_min) = (Vec::new(), Vec::new());
    for (p, lam, groups) in &fits {
        // (T*, sigma_inf, its SE, L_min, whether L_min is only a lower bound)
        let mut points: Vec<(f64, f64, f64, Option<f64>, bool)> = groups
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|g| {
                let num = |k: &str| g[k].as_f64();
                Some((
                    num("tstar")?,
                    num("sigma_inf").unwrap_or(f64::NAN),
                    num("sigma_inf_se").unwrap_or(0.0),
                    num("l_min"),
                    g["l_min_is_lower_bound"].as_bool().unwrap_or(false),
                ))
            })
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let label = format!("p = {p}, lambda = {lam}");
        if let Some(&(_, reference, ..)) = points.iter().find(|q| q.1.is_finite()) {
            let melting = lam * lam / 2.0;
            ratio.push(Series {
                label: label.clone(),
                points: points
                    .iter()
                    .filter(|q| q.1.is_finite())
                    .map(|q| (q.0 / melting, q.1 / reference, q.2 / reference))
                    .collect(),
            });
        }
        // An L_min at the largest size is a lower bound: drawn as a series of its own.
        let l_min_of = |bound: bool| {
            points
                .iter()
                .filter(|q| q.4 == bound)
                .filter_map(|q| Some((q.0, q.3?, 0.0)))
                .collect()
        };
        l_min.extend(
            [
                Series {
                    label: label.clone(),
                    points: l_min_of(false),
                },
                Series {
                    label: format!("{label}: at least (the largest L)"),
                    points: l_min_of(true),
                },
            ]
            .into_iter()
            .filter(|s| !s.points.is_empty()),
        );
    }
    for (name, chart) in [
        (
            "sigma_inf_ratio_vs_tstar.svg",
            LineChart {
                title: "Peak stress of the infinite network over its athermal value".into(),
                x_label: "T* / (lambda^2 / 2)".into(),
                y_label: "sigma_p_inf / sigma_p_inf,ath".into(),
                log_x: true,
                log_y: false,
                markers: true,
                series: ratio,
            },
        ),
        (
            "l_min_vs_tstar.svg",
            LineChart {
                title: "Size of the smallest largest stress drop".into(),
                x_label: "T*".into(),
                y_label: "L_min".into(),
                log_x: true,
                log_y: true,
                markers: true,
                series: l_min,
            },
        ),
    ] {
        if chart.series.iter().any(|s| !s.points.is_empty()) {
            let path = figs.join(name);
            chart.write(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Writes `note` on an SVG figure, one clause ("; "-separated) per line along its bottom edge.
fn stamp(path: &Path, note: &str) -> anyhow::Result<()> {
    let svg = std::fs::read_to_string(path)?;
    let Some(end) = svg.rfind("</svg>") else {
        return Ok(());
    };
    let height: f64 = svg
        .split_once("height=\"")
        .and_then(|(_, rest)| rest.split('"').next())
        .and_then(|h| h.trim_end_matches("px").parse().ok())
        .unwrap_or(600.0);
    let lines: Vec<&str> = note.split("; ").collect();
    let mut text = String::new();
    for (k, line) in lines.iter().enumerate() {
        let escaped = line
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let y = height - 4.0 - 11.0 * (lines.len() - 1 - k) as f64;
        text += &format!("<text x=\"6\" y=\"{y}\" font-family=\"sans-serif\" font-size=\"10\" fill=\"#b00000\">{escaped}</text>\n");
    }
    springnet::observe::files::write_atomic(
        path,
        format!("{}{}{}", &svg[..end], text, &svg[end..]).as_bytes(),
    )?;
    Ok(())
}
