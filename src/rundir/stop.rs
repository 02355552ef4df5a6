//! Stopping long work from outside. The first SIGINT or SIGTERM (or a caller's
//! [`StopSignal::request`]) sets a flag that a native run looks at once per step and a LAMMPS
//! child is watched for while it is waited for: the work then stops cleanly (a native run writes
//! its checkpoint) and its folder says interrupted. A second signal ends the process at once.

use crate::protocol::fracture::Control;
use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A stop request, set by a signal or by the caller.
#[derive(Clone, Debug, Default)]
pub struct StopSignal {
    stop: Arc<AtomicBool>,
    terminate: Arc<AtomicBool>,
}

impl StopSignal {
    /// A stop that only [`StopSignal::request`] sets (no signal handler).
    pub fn new() -> StopSignal {
        StopSignal::default()
    }

    /// A stop that SIGINT and SIGTERM set; a second signal, while the work is still stopping
    /// (a checkpoint being written), ends the process with 128 + the signal number.
    pub fn install() -> io::Result<StopSignal> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let signals = StopSignal::new();
        for signal in [SIGINT, SIGTERM] {
            signal_hook::flag::register_conditional_shutdown(
                signal,
                128 + signal,
                Arc::clone(&signals.stop),
            )?;
            signal_hook::flag::register(signal, Arc::clone(&signals.stop))?;
        }
        signal_hook::flag::register(SIGTERM, Arc::clone(&signals.terminate))?;
        Ok(signals)
    }

    /// Asks the work to stop, as SIGINT would.
    pub fn request(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Whether a stop was asked for.
    pub fn requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// The flag itself, for the loops that look at it.
    pub fn flag(&self) -> &AtomicBool {
        &self.stop
    }

    /// A run's control: checkpoints every `checkpoint_every` steps and this stop.
    pub fn control(&self, checkpoint_every: Option<u64>) -> Control<'_> {
        Control {
            checkpoint_every,
            stop: Some(&self.stop),
        }
    }

    /// Whether SIGTERM (rather than SIGINT or a request) stopped the work.
    pub fn by_sigterm(&self) -> bool {
        self.terminate.load(Ordering::Relaxed)
    }

    /// The signal's name, for messages: "SIGTERM" or "SIGINT".
    pub fn name(&self) -> &'static str {
        if self.by_sigterm() {
            "SIGTERM"
        } else {
            "SIGINT"
        }
    }
}
