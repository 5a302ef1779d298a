//! Cancellation: a process-wide flag that long computations poll between iterations.
//!
//! A caller that wants to stop a plan in progress (the Python layer on Ctrl-C, a server on a
//! timeout) calls [`request`]; every long loop of the planners calls [`check`] (or, where it has
//! no error path, [`requested`]) between iterations and unwinds with [`Error::Interrupted`]. The
//! caller [`clear`]s the flag once the call has returned. The flag is global to the process: a
//! request stops every plan running at that moment, on every thread.

use crate::error::{Error, Result};
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Ask every computation in progress to stop at its next check.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Withdraw a request (after the interrupted call has returned).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop was requested.
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// `Err(Error::Interrupted)` when a stop was requested.
#[inline]
pub fn check() -> Result<()> {
    if requested() {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}

/// A time limit on the plan running on this thread (`PlanOptions::time_limit`): the searches that
/// can stop with a valid result (the NLP's refinement rounds, the portfolio's designs, the LP
/// design's outer steps, the sweeps of the strict planners, the paper's §III.6 search) poll
/// [`stop_at_deadline`] and return the best they have. Unlike [`request`] it is per plan, not per
/// process: it lives in a thread-local that [`within`] carries into rayon tasks.
#[derive(Debug)]
pub struct Deadline {
    at: Instant,
    /// Set by the first search that stopped because of it (for the result's note).
    hit: AtomicBool,
}

thread_local! {
    static DEADLINE: RefCell<Option<Arc<Deadline>>> = const { RefCell::new(None) };
}

/// Restores the enclosing deadline when dropped (so a plan nested in another, or a rayon job run
/// by a thread while it waits, sees its own).
#[must_use = "the deadline is withdrawn when the guard drops"]
pub struct DeadlineGuard {
    previous: Option<Arc<Deadline>>,
}

impl Drop for DeadlineGuard {
    fn drop(&mut self) {
        let previous = self.previous.take();
        DEADLINE.with(|d| *d.borrow_mut() = previous);
    }
}

/// Install `deadline` on this thread until the guard drops.
pub fn install(deadline: Option<Arc<Deadline>>) -> DeadlineGuard {
    DeadlineGuard {
        previous: DEADLINE.with(|d| std::mem::replace(&mut *d.borrow_mut(), deadline)),
    }
}

/// A deadline `seconds` from now (`None`: no limit); install it with [`install`].
pub fn deadline_after(seconds: Option<f64>) -> Option<Arc<Deadline>> {
    let s = seconds?;
    // a limit beyond what an Instant holds is no limit
    let at = Instant::now().checked_add(Duration::try_from_secs_f64(s).ok()?)?;
    Some(Arc::new(Deadline {
        at,
        hit: AtomicBool::new(false),
    }))
}

/// The deadline installed on this thread, to hand to [`within`] in a rayon task.
pub fn current() -> Option<Arc<Deadline>> {
    DEADLINE.with(|d| d.borrow().clone())
}

/// Run `f` with `deadline` installed (the deadline of the thread that spawned a rayon task).
pub fn within<R>(deadline: Option<Arc<Deadline>>, f: impl FnOnce() -> R) -> R {
    let _guard = install(deadline);
    f()
}

/// Whether this thread's plan is past its time limit; records that a search stopped for it.
pub fn stop_at_deadline() -> bool {
    DEADLINE.with(|d| match &*d.borrow() {
        Some(dl) if Instant::now() >= dl.at => {
            dl.hit.store(true, Ordering::Relaxed);
            true
        }
        _ => false,
    })
}

/// Whether some search of the deadline's plan stopped because of it.
pub fn deadline_hit(deadline: &Option<Arc<Deadline>>) -> bool {
    deadline
        .as_ref()
        .is_some_and(|d| d.hit.load(Ordering::Relaxed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_deadline_is_per_thread_nested_and_carried_by_within() {
        assert!(!stop_at_deadline(), "no deadline installed");
        let past = deadline_after(Some(0.0));
        {
            let _g = install(past.clone());
            assert!(stop_at_deadline());
            {
                let _inner = install(deadline_after(Some(3600.0)));
                assert!(!stop_at_deadline(), "the inner plan has its own");
            }
            assert!(stop_at_deadline(), "restored after the inner plan");
            let elsewhere = std::thread::spawn(stop_at_deadline).join().unwrap();
            assert!(!elsewhere, "another thread has none");
            let carried = current();
            let within_other = std::thread::spawn(move || within(carried, stop_at_deadline));
            assert!(within_other.join().unwrap());
        }
        assert!(!stop_at_deadline(), "withdrawn when the guard dropped");
        assert!(deadline_hit(&past));
        assert!(deadline_after(None).is_none());
        assert!(
            deadline_after(Some(1e300)).is_none(),
            "beyond an Instant: no limit"
        );
    }
}
