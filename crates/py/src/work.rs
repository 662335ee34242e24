//! Long calls (synthesis, repair, recovery, a run) run on a worker thread
//! with the GIL released, so other Python threads go on (a ROS node's
//! callbacks), while this thread checks every few milliseconds whether
//! Ctrl-C was pressed: only the main thread, holding the GIL, can see
//! Python's signals. On Ctrl-C the worker is asked to give up
//! (`mend_synth::interrupt`), joined, and `KeyboardInterrupt` raised.

use crate::errors::SynthesisError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How often the waiting thread looks at Python's signals.
const SIGNAL_PERIOD: Duration = Duration::from_millis(20);

/// The main thread's stack: the solver's recursion on large formulas is
/// sized for it, not for a spawned thread's 2 MiB default.
const WORKER_STACK: usize = 8 << 20;

/// Runs `work` on a worker thread, the GIL released; `work` gets the
/// interrupt flag (set on Ctrl-C) for parts that look at it themselves.
pub fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let flag = Arc::new(AtomicBool::new(false));
    std::thread::scope(|scope| {
        let (done_tx, done_rx) = mpsc::channel::<()>();
        // Behind a lock only to be shared with the GIL-free wait below.
        let done_rx = Mutex::new(done_rx);
        let worker_flag = flag.clone();
        let handle = std::thread::Builder::new()
            .name("mend-worker".into())
            .stack_size(WORKER_STACK)
            .spawn_scoped(scope, move || {
                let seen = worker_flag.clone();
                let out = mend_synth::interrupt::interruptible(worker_flag, || work(&seen));
                // The waiting side may be gone (it was interrupted): fine.
                let _ = done_tx.send(());
                out
            })
            .map_err(|e| SynthesisError::new_err(format!("cannot start a worker thread: {e}")))?;
        let mut interrupted = None;
        loop {
            match py.detach(|| {
                done_rx.lock().map_or(Err(RecvTimeoutError::Disconnected), |rx| rx.recv_timeout(SIGNAL_PERIOD))
            }) {
                Ok(()) | Err(RecvTimeoutError::Disconnected) => break,
                Err(RecvTimeoutError::Timeout) => {}
            }
            if interrupted.is_none() {
                if let Err(e) = py.check_signals() {
                    flag.store(true, Ordering::Relaxed);
                    interrupted = Some(e);
                }
            }
        }
        let joined = py.detach(|| handle.join());
        match (interrupted, joined) {
            (Some(e), _) => Err(e),
            (None, Ok(out)) => Ok(out),
            (None, Err(_)) => Err(SynthesisError::new_err("internal error: mend's worker thread panicked")),
        }
    })
}
