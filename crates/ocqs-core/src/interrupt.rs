//! Cancellation: a process-wide flag that long computations poll between iterations.
//!
//! A caller that wants to stop a plan in progress (the Python layer on Ctrl-C, a server on a
//! timeout) calls [`request`]; every long loop of the planners calls [`check`] (or, where it has
//! no error path, [`requested`]) between iterations and unwinds with [`Error::Interrupted`]. The
//! caller [`clear`]s the flag once the call has returned. The flag is global to the process: a
//! request stops every plan running at that moment, on every thread.

use crate::error::{Error, Result};
use std::sync::atomic::{AtomicBool, Ordering};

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
