//! SIGINT and SIGTERM for the long commands: the first sets a stop flag the work looks at (a
//! run once per step, a LAMMPS child while it is waited for); a second one ends the process at
//! once.

use super::Exit;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// SIGINT and SIGTERM: the first sets the stop flag the run looks at once per step; a second
/// one while the checkpoint is written ends the process at once.
pub struct Signals {
    stop: Arc<AtomicBool>,
    terminate: Arc<AtomicBool>,
}

impl Signals {
    pub fn install() -> std::io::Result<Signals> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let signals = Signals {
            stop: Arc::new(AtomicBool::new(false)),
            terminate: Arc::new(AtomicBool::new(false)),
        };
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

    pub fn control(
        &self,
        checkpoint_every: Option<u64>,
    ) -> springnet::protocol::fracture::Control<'_> {
        springnet::protocol::fracture::Control {
            checkpoint_every,
            stop: Some(&self.stop),
        }
    }

    /// The stop flag (set by the first signal).
    pub fn stop(&self) -> &AtomicBool {
        &self.stop
    }

    pub fn name(&self) -> &'static str {
        if self.terminate.load(Ordering::Relaxed) {
            "SIGTERM"
        } else {
            "SIGINT"
        }
    }

    pub fn exit(&self) -> Exit {
        if self.terminate.load(Ordering::Relaxed) {
            Exit::Terminated
        } else {
            Exit::Interrupted
        }
    }
}
