//! Engine calls that Ctrl-C can stop.
//!
//! Python runs its SIGINT handler only on the main thread and only between bytecodes, so an
//! engine call that holds the calling thread for seconds would take Ctrl-C only after it returns.
//! [`run`] therefore runs the call on a worker thread (the GIL released) while the calling thread
//! wakes every [`POLL`] to let Python handle pending signals. When a handler raises (Ctrl-C's
//! `KeyboardInterrupt`, or a SIGTERM handler's exception), it asks the engine to stop
//! (`ocqs_core::interrupt`), waits for the worker to unwind, withdraws the request and raises
//! what the handler raised.
//!
//! The engine's parallel loops run in a rayon pool of this process ([`pool`]): rayon's global
//! pool does not survive `fork`, so a process forked after a plan (a `ProcessPoolExecutor`
//! worker on Linux) that used it would wait forever for threads it does not have.

use crate::convert::IntoPy;
use ocqs_core::interrupt;
use pyo3::prelude::*;
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How often the waiting thread lets Python handle signals: the engine's own checks between
/// iterations add their spacing to this.
const POLL: Duration = Duration::from_millis(25);

/// Stack of the worker thread: as much as a Python main thread has by default, so nothing that
/// fits there overflows here.
const WORKER_STACK: usize = 8 << 20;

/// The rayon pool of this process: made on first use, and made again in a forked child (whose
/// parent's pool threads did not come along).
fn pool() -> PyResult<Arc<rayon::ThreadPool>> {
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut slot = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((owner, p)) = slot.as_ref() {
        if *owner == pid {
            return Ok(p.clone());
        }
        // a forked child: the parent's pool cannot be used (nor dropped: its threads are gone)
        std::mem::forget(slot.take());
    }
    let p = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("ocqs-rayon-{i}"))
        .stack_size(WORKER_STACK)
        .build()
        .map(Arc::new)
        .map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start threads: {e}"))
        })?;
    *slot = Some((pid, p.clone()));
    Ok(p)
}

/// Wait up to [`POLL`] for the worker's result, the GIL released; hands the receiver back.
fn wait<T: Send>(py: Python<'_>, rx: Receiver<T>) -> (Option<T>, bool, Receiver<T>) {
    py.detach(move || match rx.recv_timeout(POLL) {
        Ok(v) => (Some(v), false, rx),
        Err(RecvTimeoutError::Timeout) => (None, false, rx),
        Err(RecvTimeoutError::Disconnected) => (None, true, rx),
    })
}

/// A panic of the engine (a bug) as `ocqs.OcqsError("internal error: …")`: an `Exception` a
/// caller can catch, where pyo3's `PanicException` is a `BaseException` that `except Exception`
/// lets through.
fn internal_error(py: Python<'_>, payload: &(dyn std::any::Any + Send)) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into());
    let message = format!("internal error (a bug in ocqs; please report it with the task): {what}");
    let build = || -> PyResult<PyErr> {
        let cls = py.import("ocqs.errors")?.getattr("OcqsError")?;
        Ok(PyErr::from_value(cls.call1((message.clone(),))?))
    };
    build().unwrap_or_else(|err| err)
}

/// Run `f` (an engine call) so that Ctrl-C stops it: see the module notes. Errors convert as
/// everywhere else; a panic on the worker (a bug) becomes `ocqs.OcqsError("internal error: …")`.
pub fn run<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> ocqs_core::Result<T> + Send,
{
    let pool = pool()?;
    std::thread::scope(|s| {
        let (tx, mut rx) = channel();
        let worker = std::thread::Builder::new()
            .name("ocqs-engine".into())
            .stack_size(WORKER_STACK)
            .spawn_scoped(s, move || {
                let _ = tx.send(pool.install(f));
            })
            .map_err(|e| {
                pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a thread: {e}"))
            })?;
        loop {
            let (got, gone, back) = wait(py, rx);
            rx = back;
            if let Some(result) = got {
                let _ = worker.join();
                return result.py_err(py);
            }
            if gone {
                // the worker ended without a result: it panicked
                return match worker.join() {
                    Err(payload) => Err(internal_error(py, payload.as_ref())),
                    Ok(()) => Err(pyo3::exceptions::PyRuntimeError::new_err(
                        "internal: the engine thread ended without a result",
                    )),
                };
            }
            if let Err(raised) = py.check_signals() {
                interrupt::request();
                let _ = py.detach(move || worker.join());
                interrupt::clear();
                return Err(raised);
            }
        }
    })
}
