//! Work that runs with the GIL released and stops on Ctrl-C: it runs on its own thread while
//! the caller's thread, without the GIL, looks every few milliseconds whether it is done and,
//! with the GIL for a moment, whether Python has a signal to handle. On `KeyboardInterrupt` the
//! work is asked to stop (a native run writes its checkpoint and its folder says interrupted),
//! waited for, and the exception raised.

use crate::errors::SpringnetError;
use pyo3::prelude::*;
use springnet::rundir::StopSignal;
use std::time::{Duration, Instant};

/// How often Python's pending signals are looked at while work runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` with the GIL released; Ctrl-C (any Python exception a signal handler raises)
/// requests `stop`, waits for the work to stop, and raises.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &StopSignal,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|scope| {
        let handle = scope.spawn(work);
        let wait = |limit: Option<Duration>| {
            let started = Instant::now();
            while !handle.is_finished() && limit.is_none_or(|l| started.elapsed() < l) {
                std::thread::sleep(Duration::from_millis(2));
            }
        };
        while !handle.is_finished() {
            py.detach(|| wait(Some(SIGNAL_POLL)));
            if let Err(signal) = py.check_signals() {
                stop.request();
                py.detach(|| wait(None));
                let _ = handle.join();
                return Err(signal);
            }
        }
        handle.join().map_err(internal_error)
    })
}

/// Runs `work`, which writes nothing (reading and preparing: a lattice made, a network or a set
/// of run folders read), with the GIL released on a thread of its own. Ctrl-C raises at once:
/// the thread is left to finish and what it made is dropped, so no stop needs to reach it.
pub fn abandonable<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (sender, receiver) = std::sync::mpsc::channel();
    // Waited on without the GIL, so it must be shareable with the thread that waits.
    let receiver = std::sync::Mutex::new(receiver);
    let worker = std::thread::spawn(move || {
        // The receiver is gone when the caller was interrupted: nothing to hand over then.
        let _ = sender.send(work());
    });
    loop {
        let wait = || {
            receiver
                .lock()
                .expect("one waiter")
                .recv_timeout(SIGNAL_POLL)
        };
        match py.detach(wait) {
            Ok(done) => return Ok(done),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => py.check_signals()?,
            // The work panicked before it could hand anything over.
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(match worker.join() {
                    Err(panic) => internal_error(panic),
                    Ok(()) => internal_error(Box::new("the work ended without a result")),
                })
            }
        }
    }
}

/// A panic of the work as the exception that asks for a report.
fn internal_error(panic: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default();
    SpringnetError::new_err(format!("internal error (please report it): {what}"))
}
