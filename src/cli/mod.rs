//! The command line: flags, validation into typed configs, reports and exit codes.

pub mod accuracy;
pub mod analyze;
pub mod args;
pub mod bench;
pub mod compare;
pub mod crosscheck;
pub mod deck;
pub mod fit_size;
pub mod import;
pub mod lammps;
pub mod modulus;
pub mod plot;
pub mod reproduce;
pub mod run;
pub mod sweep;

use springnet::rundir::StopSignal;
use std::fmt;

/// Exit codes: 0 ok, 1 a comparison or check found a difference, 2 bad input, 3 numerical failure,
/// 130 / 143 stopped by SIGINT / SIGTERM with a checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// A comparison or check found a difference.
    Differs = 1,
    /// Bad input (flags, files) or a failed external run.
    BadInput = 2,
    /// Numerical failure (the integration became unstable).
    Numerical = 3,
    /// Stopped by SIGINT after writing what it had (a native run: its checkpoint) (128 + 2).
    Interrupted = 130,
    /// Stopped by SIGTERM after writing what it had (128 + 15).
    Terminated = 143,
}

/// An error on its way to `main`, with its exit code.
pub struct Failure {
    /// Exit code.
    pub exit: Exit,
    /// What happened, with context.
    pub error: anyhow::Error,
}

impl Failure {
    /// Bad input.
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            exit: Exit::BadInput,
            error: error.into(),
        }
    }
    /// Numerical failure.
    pub fn numerical(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            exit: Exit::Numerical,
            error: error.into(),
        }
    }
}

impl Failure {
    /// Stopped by `stop`'s signal: exit 130 (SIGINT) or 143 (SIGTERM).
    pub fn stopped(stop: &StopSignal, error: impl Into<anyhow::Error>) -> Self {
        Failure {
            exit: if stop.by_sigterm() {
                Exit::Terminated
            } else {
                Exit::Interrupted
            },
            error: error.into(),
        }
    }
}

impl fmt::Display for Failure {
    /// The error and its causes, each once: the library's errors name their cause in their own
    /// message (so that `{}` alone says it all), the command line's contexts do not.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&springnet::workflow::front_end::error_message(&self.error))
    }
}

impl fmt::Debug for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// Progress bar on stderr when it is a terminal and not silenced.
pub fn progress_bar(quiet: bool, total: u64, what: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    Some(springnet::workflow::front_end::progress_bar(total, what))
}

/// A progress callback for a run's (steps done, steps in all), drawing a bar as
/// [`progress_bar`] does.
pub fn progress_callback(quiet: bool, total: u64, what: &str) -> Option<Box<dyn FnMut(u64, u64)>> {
    let bar = progress_bar(quiet, total, what)?;
    Some(springnet::workflow::front_end::progress_callback(bar))
}
