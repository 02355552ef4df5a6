//! Running Debian's `lmp` on a deck folder, serially or under `mpirun`, with clear errors when it
//! is missing, stops with an ERROR, is killed, or leaves its output incomplete. The broken-bond
//! frames stream through a named pipe, so a long run does not fill the disk with bond lists.

use super::deck::{BONDS_FILE, INPUT_FILE};
use super::output::BondFrames;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// How to start LAMMPS.
#[derive(Clone, Debug, PartialEq)]
pub struct Lammps {
    /// The `lmp` executable.
    pub lmp: PathBuf,
    /// MPI ranks (1 = serial, no mpirun).
    pub np: usize,
    /// The MPI launcher when np > 1: the `mpirun` beside `lmp` if there is one (a virtual
    /// environment's MPICH for PyPI's LAMMPS), else the one on the PATH.
    pub mpirun: Option<PathBuf>,
}

/// What went wrong with a LAMMPS run.
#[derive(Debug, Error)]
pub enum RunnerError {
    #[error(
        "LAMMPS executable '{0}' not found. Install Debian's LAMMPS with `sudo apt-get \
        install lammps` (or `make lammps`), or name it with --lmp PATH"
    )]
    Missing(String),
    #[error(
        "mpirun not found (needed for --np {0}); Debian's lammps package brings Open MPI: \
        `sudo apt-get install lammps openmpi-bin`"
    )]
    NoMpirun(usize),
    #[error("LAMMPS stopped with an error: {line}\n  (log: {log})")]
    LammpsError { line: String, log: String },
    #[error(
        "LAMMPS exited with status {status} without an ERROR line (killed or crashed?); log: \
         {log}; the end of its output:\n{tail}"
    )]
    Crashed {
        status: String,
        log: String,
        /// The last lines LAMMPS (and MPI) printed, from lmp.out.
        tail: String,
    },
    #[error("starting LAMMPS: {0}")]
    Io(#[from] std::io::Error),
    /// Stopped by a signal: LAMMPS (and everything it started) was stopped too.
    #[error("stopped by a signal; LAMMPS was stopped too (log: {log})")]
    Interrupted { log: String },
    /// The broken-bond dump could not be read: never taken for "no bond broke".
    #[error("{file}: the broken-bond dump cannot be read: {message}")]
    BondDump { file: String, message: String },
}

/// Timing that LAMMPS reports.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LammpsTiming {
    /// Sum of the "Loop time" lines (seconds), LAMMPS's own timing of its runs.
    pub loop_seconds: f64,
    /// Wall-clock seconds of the whole process.
    pub wall_seconds: f64,
    /// The version LAMMPS printed on its first line ("22 Jul 2025 - Update 4").
    pub version: Option<String>,
}

impl Lammps {
    /// `lmp` from `explicit` or the PATH; checks that it exists.
    pub fn locate(explicit: Option<&Path>, np: usize) -> Result<Lammps, RunnerError> {
        let lmp = match explicit {
            Some(p) if p.components().count() > 1 => {
                if !p.is_file() {
                    return Err(RunnerError::Missing(p.display().to_string()));
                }
                // Absolute: LAMMPS runs in the deck folder, and mpirun looks it up from there.
                std::path::absolute(p)?
            }
            other => {
                let name = other
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "lmp".into());
                which(&name).ok_or(RunnerError::Missing(name))?
            }
        };
        let mpirun = if np > 1 {
            Some(mpirun_for(&lmp).ok_or(RunnerError::NoMpirun(np))?)
        } else {
            None
        };
        Ok(Lammps {
            lmp,
            np: np.max(1),
            mpirun,
        })
    }

    /// Runs the deck in `dir` (`in.springnet` there), logging to `dir/log.lammps` and
    /// `dir/lmp.out`. Returns LAMMPS's timing and the broken-bond frames.
    pub fn run(&self, dir: &Path) -> Result<(LammpsTiming, BondFrames), RunnerError> {
        self.run_until(dir, None)
    }

    /// [`Lammps::run`] that stops LAMMPS, its MPI launcher and its ranks (one process group)
    /// as soon as `stop` is set, and then answers [`RunnerError::Interrupted`].
    pub fn run_until(
        &self,
        dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<(LammpsTiming, BondFrames), RunnerError> {
        let (timing, frames) = self.launch(dir, stop, true)?;
        Ok((timing, frames.unwrap_or_default()))
    }

    /// Runs a deck that writes no broken-bond dump (the modulus protocol's), with the same
    /// logs, errors and stop handling as [`Lammps::run_until`].
    pub fn run_deck(
        &self,
        dir: &Path,
        stop: Option<&AtomicBool>,
    ) -> Result<LammpsTiming, RunnerError> {
        Ok(self.launch(dir, stop, false)?.0)
    }

    /// Starts LAMMPS in `dir` and waits for it; with `bonds`, reads the broken-bond frames
    /// from a named pipe (or the dump file where no pipe can be made).
    fn launch(
        &self,
        dir: &Path,
        stop: Option<&AtomicBool>,
        bonds: bool,
    ) -> Result<(LammpsTiming, Option<BondFrames>), RunnerError> {
        let started = std::time::Instant::now();
        let fifo = dir.join("bonds.fifo");
        let _ = std::fs::remove_file(&fifo);
        let have_fifo = bonds && make_fifo(&fifo);
        let bond_path = if have_fifo { "bonds.fifo" } else { BONDS_FILE };
        let mut cmd = if self.np > 1 {
            let mut c = Command::new(self.mpirun.as_deref().unwrap_or(Path::new("mpirun")));
            c.args(["-np", &self.np.to_string()]).arg(&self.lmp);
            // Open MPI refuses to run as root unless told; CI machines run as root.
            c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
                .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
            c
        } else {
            Command::new(&self.lmp)
        };
        let out = std::fs::File::create(dir.join("lmp.out"))?;
        if stop.is_some() {
            // Its own process group, so that a stop reaches mpirun's ranks too (without a stop
            // flag it stays in ours, and a terminal's Ctrl-C reaches it directly).
            std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
        }
        cmd.current_dir(dir)
            .args([
                "-in",
                INPUT_FILE,
                "-log",
                "log.lammps",
                "-var",
                "bondfile",
                bond_path,
            ])
            .env("OMP_NUM_THREADS", "1")
            .stdin(Stdio::null())
            .stdout(out.try_clone()?)
            .stderr(out);
        let reader = have_fifo.then(|| {
            let fifo = fifo.clone();
            std::thread::spawn(move || -> std::io::Result<BondFrames> {
                let file = std::fs::File::open(&fifo)?;
                BondFrames::read(BufReader::new(file))
            })
        });
        let status = cmd.spawn().map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                RunnerError::Missing(self.lmp.display().to_string())
            } else {
                RunnerError::Io(e)
            }
        });
        let mut interrupted = false;
        let status = match status {
            Ok(mut child) => loop {
                match child.try_wait() {
                    Ok(Some(status)) => break Ok(status),
                    Ok(None) => {}
                    Err(e) => break Err(e),
                }
                if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                    interrupted = true;
                    stop_group(&mut child);
                    break child.wait();
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            },
            Err(e) => {
                if let Some(handle) = reader {
                    while !handle.is_finished() {
                        unblock_reader(&fifo);
                        std::thread::sleep(std::time::Duration::from_millis(5));
                    }
                }
                let _ = std::fs::remove_file(&fifo);
                return Err(e);
            }
        };
        let frames = match reader {
            Some(handle) => {
                // If LAMMPS never opened the pipe, the reader still waits in open(): release it.
                while !handle.is_finished() {
                    unblock_reader(&fifo);
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                handle
                    .join()
                    .unwrap_or_else(|_| Err(std::io::Error::other("bond-frame reader panicked")))
                    .map(Some)
            }
            None if bonds => std::fs::File::open(dir.join(BONDS_FILE))
                .and_then(|f| BondFrames::read(BufReader::new(f)))
                .map(Some),
            None => Ok(None),
        };
        let _ = std::fs::remove_file(&fifo);
        let status = status?;
        let log = dir.join("log.lammps");
        if interrupted {
            return Err(RunnerError::Interrupted {
                log: log.display().to_string(),
            });
        }
        let output = std::fs::read_to_string(dir.join("lmp.out")).unwrap_or_default();
        if let Some(line) = output.lines().find(|l| l.starts_with("ERROR")) {
            return Err(RunnerError::LammpsError {
                line: line.to_string(),
                log: log.display().to_string(),
            });
        }
        if !status.success() {
            let lines: Vec<&str> = output.lines().filter(|l| !l.trim().is_empty()).collect();
            return Err(RunnerError::Crashed {
                status: status.to_string(),
                log: log.display().to_string(),
                tail: lines[lines.len().saturating_sub(8)..].join("\n"),
            });
        }
        let loop_seconds = loop_seconds_of_output(&output);
        let frames = frames.map_err(|e| RunnerError::BondDump {
            file: dir
                .join(if have_fifo { "bonds.fifo" } else { BONDS_FILE })
                .display()
                .to_string(),
            message: e.to_string(),
        })?;
        let version = version_of_output(&output);
        Ok((
            LammpsTiming {
                loop_seconds,
                wall_seconds: started.elapsed().as_secs_f64(),
                version,
            },
            frames,
        ))
    }

    /// The version line LAMMPS prints ("LAMMPS (29 Sep 2021 - Update 2)").
    pub fn version(&self) -> Option<String> {
        let out = Command::new(&self.lmp)
            .arg("-h")
            .stdin(Stdio::null())
            .output()
            .ok()?;
        BufReader::new(&out.stdout[..])
            .lines()
            .map_while(Result::ok)
            .find(|l| l.starts_with("Large-scale") || l.contains("LAMMPS ("))
    }
}

/// The sum of LAMMPS's "Loop time of S on ..." lines: its own timing of its runs (seconds).
pub fn loop_seconds_of_output(output: &str) -> f64 {
    output
        .lines()
        .filter_map(|l| {
            l.strip_prefix("Loop time of ")?
                .split_whitespace()
                .next()?
                .parse::<f64>()
                .ok()
        })
        .sum()
}

/// The version in LAMMPS's banner line "LAMMPS (29 Sep 2021 - Update 2)".
pub fn version_of_output(output: &str) -> Option<String> {
    output
        .lines()
        .find_map(|l| l.trim().strip_prefix("LAMMPS (")?.strip_suffix(')'))
        .map(str::to_string)
}

/// SIGTERM to the child's process group, SIGKILL after two seconds if it is still there.
fn stop_group(child: &mut std::process::Child) {
    let group = child.id() as libc::pid_t;
    // SAFETY: signalling a process group we created; errors (already gone) are harmless.
    unsafe { libc::kill(-group, libc::SIGTERM) };
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
    while std::time::Instant::now() < deadline {
        if let Ok(Some(_)) = child.try_wait() {
            // The leader is gone; make sure no rank outlives it.
            unsafe { libc::kill(-group, libc::SIGKILL) };
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // SAFETY: as above.
    unsafe { libc::kill(-group, libc::SIGKILL) };
}

fn make_fifo(path: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(path.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: a valid NUL-terminated path; mkfifo has no other preconditions.
    unsafe { libc::mkfifo(c.as_ptr(), 0o600) == 0 }
}

fn unblock_reader(fifo: &Path) {
    use std::os::unix::fs::OpenOptionsExt;
    // Non-blocking: fails at once (ENXIO) when nobody reads, which is fine.
    let _ = std::fs::OpenOptions::new()
        .write(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(fifo);
}

/// The `mpirun` that launches `lmp`: the one in the same folder (an MPI built with it), else
/// the PATH's.
fn mpirun_for(lmp: &Path) -> Option<PathBuf> {
    let beside = lmp
        .canonicalize()
        .ok()
        .and_then(|l| Some(l.parent()?.join("mpirun")))
        .filter(|p| p.is_file());
    let beside = beside.or_else(|| {
        lmp.parent()
            .map(|d| d.join("mpirun"))
            .filter(|p| p.is_file())
    });
    beside.or_else(|| which("mpirun"))
}

/// Looks a program up on the PATH.
pub fn which(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}
