//! The real binary's emitted Slurm arrays on a real Slurm: the test brings up a one-node cluster
//! on this machine (munged, slurmctld and slurmd as root, a generated slurm.conf in a temporary
//! folder), submits `springnet sweep --emit slurm` arrays (native and `--engine lammps`) and
//! `springnet reproduce --emit slurm` scripts with sbatch, waits for them, checks `--collect`,
//! the tables and `--plot-only`, and tears the daemons down. `make test` installs Debian's
//! slurm-wlm and munge when they are missing; where the daemons cannot start, the test fails with
//! their logs (it never skips).

mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The daemons this test started, stopped when it ends (also on a failed assertion).
struct Cluster {
    dir: tempfile::TempDir,
    daemons: Vec<Child>,
    munged_pid: Option<String>,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for d in &mut self.daemons {
            let _ = d.kill();
            let _ = d.wait();
        }
        if let Some(pid) = &self.munged_pid {
            let _ = Command::new("kill").arg(pid).status();
        }
    }
}

impl Cluster {
    fn conf(&self) -> PathBuf {
        self.dir.path().join("slurm.conf")
    }

    fn logs(&self) -> String {
        ["slurmctld.log", "slurmd.log"]
            .iter()
            .map(|f| {
                format!(
                    "--- {f}:\n{}",
                    std::fs::read_to_string(self.dir.path().join(f)).unwrap_or_default()
                )
            })
            .collect()
    }

    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", self.conf());
        c
    }
}

fn which(program: &str) -> bool {
    springnet::lammps::runner::which(program).is_some()
}

/// Runs `c` and waits for it: its stdout then stderr.
fn output(c: &mut Command) -> String {
    support::text(&c.output().expect("command runs"))
}

/// munged running (reused if it answers, else started and later stopped).
fn ensure_munge() -> Option<String> {
    let works = || {
        Command::new("sh")
            .arg("-c")
            .arg("munge -n | unmunge >/dev/null 2>&1")
            .status()
            .map(|s| s.success())
            .unwrap_or(false)
    };
    if works() {
        return None;
    }
    std::fs::create_dir_all("/run/munge").expect("creating /run/munge");
    let _ = Command::new("chown")
        .args(["munge:munge", "/run/munge"])
        .status();
    let status = Command::new("munged")
        .arg("--force")
        .status()
        .expect("munged runs");
    assert!(status.success(), "munged did not start");
    let deadline = Instant::now() + Duration::from_secs(10);
    while !works() {
        assert!(
            Instant::now() < deadline,
            "munged started but does not answer"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    std::fs::read_to_string("/run/munge/munged.pid")
        .ok()
        .map(|p| p.trim().to_string())
}

/// A one-node cluster: this host with its cores, ports chosen from the process id.
fn start_cluster() -> Cluster {
    for program in ["slurmctld", "slurmd", "sbatch", "squeue", "sinfo", "munged"] {
        assert!(
            which(program),
            "{program} is missing: `make test` installs Debian's slurm-wlm and munge"
        );
    }
    let munged_pid = ensure_munge();
    let dir = tempfile::tempdir().unwrap();
    let host = output(Command::new("hostname").arg("-s"))
        .trim()
        .to_string();
    let cpus = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let port = 20_000 + (std::process::id() % 20_000) as u16;
    let d = dir.path().display();
    for sub in ["state", "spool"] {
        std::fs::create_dir_all(dir.path().join(sub)).unwrap();
    }
    let conf = format!(
        "ClusterName=springnettest\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\n\
         StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\nSlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
         SlurmctldPort={port}\nSlurmdPort={}\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nReturnToService=2\n\
         SchedulerType=sched/backfill\nSelectType=select/cons_tres\nSelectTypeParameters=CR_Core\nMpiDefault=none\n\
         SlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\n\
         NodeName={host} CPUs={cpus} RealMemory=1000 State=UNKNOWN\nPartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
        port + 1
    );
    std::fs::write(dir.path().join("slurm.conf"), conf).unwrap();
    let mut cluster = Cluster {
        dir,
        daemons: Vec::new(),
        munged_pid,
    };
    for daemon in ["slurmctld", "slurmd"] {
        // -D: in the foreground, so that the test owns the process and stops it.
        let child = cluster
            .command(daemon)
            .args(["-D", "-f"])
            .arg(cluster.conf())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("{daemon} does not start: {e}"));
        cluster.daemons.push(child);
    }
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let state = output(cluster.command("sinfo").args(["-h", "-o", "%t"]));
        if state.trim() == "idle" {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the one-node Slurm cluster did not come up (sinfo says {state:?}):\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    cluster
}

/// Emits a small sweep as a Slurm array into `dir`, submits it, waits, and collects it.
fn submit_and_collect(cluster: &Cluster, dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "sweep",
        "--sizes",
        "8",
        "--p-values",
        "0.65",
        "--tstars",
        "1e-4",
        "--seeds",
        "2",
        "--erate",
        "0.01",
        "--max-strain",
        "0.02",
        "--equilibrate",
        "0.5",
        "--emit",
        "slurm",
        "--quiet",
        "--out",
    ];
    let d = dir.to_str().unwrap();
    args.push(d);
    args.extend(extra);
    let o = support::command().args(&args).output().unwrap();
    assert!(
        o.status.success(),
        "emit: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let submitted = output(
        cluster
            .command("sbatch")
            .arg("--parsable")
            .arg(dir.join("sweep.slurm")),
    );
    let job = submitted.trim().split(';').next().unwrap_or("").to_string();
    assert!(
        !job.is_empty() && job.chars().all(|c| c.is_ascii_digit()),
        "sbatch: {submitted}\n{}",
        cluster.logs()
    );
    let deadline = Instant::now() + Duration::from_secs(300);
    while !output(cluster.command("squeue").args(["-h", "-j", &job]))
        .trim()
        .is_empty()
    {
        assert!(
            Instant::now() < deadline,
            "job {job} still queued or running after 300 s\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let logs: String = (0..2)
        .map(|k| {
            std::fs::read_to_string(dir.join(format!("slurm/task_{k}.out")))
                .unwrap_or_else(|e| format!("task_{k}.out: {e}"))
        })
        .collect();
    let o = support::command()
        .args(["sweep", "--collect", d])
        .output()
        .unwrap();
    let collected =
        String::from_utf8_lossy(&o.stderr).into_owned() + &String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && collected.contains("2 of 2 runs finished"),
        "{extra:?}: --collect says {collected}\ntask logs: {logs}\n{}",
        cluster.logs()
    );
    let results = std::fs::read_to_string(dir.join("results.csv")).expect("results.csv");
    assert_eq!(
        results.lines().count(),
        3,
        "{extra:?}: a header and one row per run:\n{results}"
    );
}

#[test]
fn emitted_arrays_run_under_a_real_slurm_and_collect() {
    let started = Instant::now();
    let cluster = start_cluster();
    let tmp = tempfile::tempdir().unwrap();
    submit_and_collect(&cluster, &tmp.path().join("native"), &[]);
    assert!(which("lmp"), "lmp is not installed: run `make lammps`");
    submit_and_collect(
        &cluster,
        &tmp.path().join("lammps"),
        &["--engine", "lammps"],
    );
    // Each LAMMPS run under mpirun on two ranks: the array asks Slurm for two tasks per run.
    let np2 = tmp.path().join("lammps-np2");
    submit_and_collect(&cluster, &np2, &["--engine", "lammps", "--np", "2"]);
    assert!(std::fs::read_to_string(np2.join("sweep.slurm"))
        .unwrap()
        .contains("#SBATCH --ntasks=2"));
    for run in std::fs::read_dir(np2.join("runs")).unwrap().flatten() {
        let log = std::fs::read_to_string(run.path().join("lmp.out")).unwrap();
        assert!(
            log.contains("2 by 1 by 1 MPI processor grid"),
            "{} ran on two ranks:\n{log}",
            run.path().display()
        );
    }
    reproduce_through_slurm(&cluster, &tmp.path().join("paper"));
    linear_through_slurm(&cluster, &tmp.path().join("linear"));
    eprintln!("slurm test: {:.1} s", started.elapsed().as_secs_f64());
}

/// Waits until nothing is queued or running, at most `seconds`.
fn wait_for_empty_queue(cluster: &Cluster, seconds: u64, what: &str) {
    let deadline = Instant::now() + Duration::from_secs(seconds);
    while !output(cluster.command("squeue").args(["-h"]))
        .trim()
        .is_empty()
    {
        assert!(
            Instant::now() < deadline,
            "{what} still queued or running after {seconds} s\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// `reproduce --emit slurm` for a scaled-down figure, its submit.sh run against the cluster,
/// then `--plot-only` draws the figure from what the arrays wrote.
fn reproduce_through_slurm(cluster: &Cluster, out: &Path) {
    let quick = [
        "reproduce",
        "nonlinear",
        "--seeds",
        "1",
        "--sizes",
        "8",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = support::command()
        .args(quick)
        .args(["--emit", "slurm"])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "emit: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let submitted = output(cluster.command("bash").arg(out.join("nonlinear/submit.sh")));
    assert_eq!(
        submitted.matches("Submitted batch job").count(),
        2,
        "submit.sh: {submitted}\n{}",
        cluster.logs()
    );
    wait_for_empty_queue(cluster, 300, "the figure's arrays");
    let o = support::command()
        .args(quick)
        .arg("--plot-only")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "plot-only: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    for panel in [
        "part1/stress_strain_p0.56.svg",
        "part2/stress_strain_p0.9.svg",
    ] {
        assert!(
            out.join("nonlinear/figures").join(panel).exists(),
            "no {panel}"
        );
    }
}

/// `reproduce linear --emit slurm`: one array task per modulus point, each point's modulus.json
/// written by the task, and `--plot-only` draws E against p and T* from them. L = 4 keeps the
/// paper's 2000 tau per strain cheap.
fn linear_through_slurm(cluster: &Cluster, out: &Path) {
    let quick = [
        "reproduce",
        "linear",
        "--seeds",
        "1",
        "--sizes",
        "4",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = support::command()
        .args(quick)
        .args(["--emit", "slurm"])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "emit: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let script = std::fs::read_to_string(out.join("linear/part1/modulus.slurm")).unwrap();
    // 11 p x 7 T*, all on the fast path (validated for the modulus protocol up to T* = 1e-2).
    assert!(script.contains("#SBATCH --array=0-76"), "{script}");
    let submitted = output(cluster.command("bash").arg(out.join("linear/submit.sh")));
    assert_eq!(
        submitted.matches("Submitted batch job").count(),
        1,
        "submit.sh: {submitted}\n{}",
        cluster.logs()
    );
    wait_for_empty_queue(cluster, 600, "the linear arrays");
    let pool = |scheme: &str| {
        out.join(format!(
            "pool/modulus_unbreakable_rate0.001_damp0.1_{scheme}_native"
        ))
    };
    let points: usize = std::fs::read_dir(pool("fast"))
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("modulus.json").exists())
        .count();
    let logs =
        std::fs::read_to_string(out.join("linear/part1/slurm/task_0.out")).unwrap_or_default();
    assert_eq!(
        points,
        77,
        "every point of the grid ran under Slurm; task 0 says: {logs}\n{}",
        cluster.logs()
    );
    let o = support::command()
        .args(quick)
        .arg("--plot-only")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "plot-only: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let svgs = std::fs::read_dir(out.join("linear/figures"))
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "svg"))
        .count();
    assert!(svgs >= 2, "{svgs} panels");
}
