//! Ctrl-C during a long run. The core's checked loops ask every few thousand
//! steps whether to stop; from the thread that released the interpreter lock
//! the answer is Python's: its signal handlers run (`check_signals`, which
//! acts on the main thread only) and the first error they raise, a
//! KeyboardInterrupt, is kept to be raised once the loop has stopped.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

/// How often a batch's waiting thread runs the signal handlers.
const POLL: Duration = Duration::from_millis(20);

/// Bumped by [`cancel_batches`]: every batch running when it changes stops.
static GENERATION: AtomicU64 = AtomicU64::new(0);

/// Stop every batch now running in this process (a Ctrl-C caught on the main
/// thread while batches run on other threads: `heli.sweep` on a thread pool).
#[pyfunction]
pub fn cancel_batches() {
    GENERATION.fetch_add(1, Ordering::Relaxed);
}

/// The first error a Python signal handler raised, if any.
#[derive(Default)]
pub(crate) struct SignalCheck {
    error: Option<PyErr>,
}

impl SignalCheck {
    /// Run the pending signal handlers; true once one has raised.
    pub(crate) fn stop(&mut self) -> bool {
        if self.error.is_none() {
            self.error = Python::attach(|py| py.check_signals()).err();
        }
        self.error.is_some()
    }

    /// `value`, or the error a handler raised.
    pub(crate) fn result<T>(self, value: T) -> PyResult<T> {
        self.error.map_or(Ok(value), Err)
    }
}

/// Run `work(cancel)` on a thread of its own while this one (without the
/// interpreter lock) runs the signal handlers every [`POLL`]; a handler that
/// raises, or [`cancel_batches`], sets `cancel`, which the work's checked loops read.
pub(crate) fn run_interruptibly<T: Send>(work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let generation = GENERATION.load(Ordering::Relaxed);
    let cancel = AtomicBool::new(false);
    let mut check = SignalCheck::default();
    let cancel = &cancel;
    let value = std::thread::scope(|scope| {
        let (done, finished) = mpsc::channel();
        let worker = scope.spawn(move || {
            let value = work(cancel);
            let _ = done.send(());
            value
        });
        let mut cancelled = false;
        while let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(POLL) {
            if check.stop() || GENERATION.load(Ordering::Relaxed) != generation {
                cancel.store(true, Ordering::Relaxed);
                cancelled = true;
            }
        }
        (worker.join().expect("a batch worker does not panic"), cancelled)
    });
    match (check.result(value.0)?, value.1) {
        (_, true) => Err(pyo3::exceptions::PyKeyboardInterrupt::new_err("the batch was cancelled")),
        (v, false) => Ok(v),
    }
}
