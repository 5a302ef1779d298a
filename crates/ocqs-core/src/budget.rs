//! The memory budget: sizes a caller chooses (sample rates, evaluation arrays, `quad_divisions`)
//! are checked against it before anything is allocated, so an absurd request is an
//! [`Error::Memory`] saying how much it would take instead of an allocation failure, which
//! aborts the process.
//!
//! The budget is [`DEFAULT_BUDGET_BYTES`], or the number of bytes in the environment variable
//! [`BUDGET_VAR`] (read at each check, e.g. `OCQS_MEMORY_BUDGET=32e9`).

use crate::error::{Error, Location, Result};

/// Bytes one request may take unless [`BUDGET_VAR`] says otherwise: 4 GiB.
pub const DEFAULT_BUDGET_BYTES: f64 = 4.0 * GIB;

/// Environment variable overriding [`DEFAULT_BUDGET_BYTES`] (a number of bytes, `> 0`).
pub const BUDGET_VAR: &str = "OCQS_MEMORY_BUDGET";

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Bytes of one `f64`.
pub const F64_BYTES: f64 = 8.0;

/// The budget in force, in bytes.
pub fn budget_bytes() -> f64 {
    std::env::var(BUDGET_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|b| b.is_finite() && *b > 0.0)
        .unwrap_or(DEFAULT_BUDGET_BYTES)
}

/// A byte count for people: `14.4 GB` style (decimal units), or bytes below a kilobyte.
pub fn human_bytes(b: f64) -> String {
    let units = [(1e12, "TB"), (1e9, "GB"), (1e6, "MB"), (1e3, "kB")];
    units.iter().find(|(u, _)| b >= *u).map_or_else(
        || format!("{b:.0} bytes"),
        |(u, name)| format!("{:.3} {name}", b / u),
    )
}

/// `Ok` when `bytes` (what `what` would take, computed in floating point so that it cannot
/// overflow) fits the budget; else an [`Error::Memory`] at `at` saying how much it would take.
pub fn check(at: Location, what: impl FnOnce() -> String, bytes: f64) -> Result<()> {
    let budget = budget_bytes();
    if bytes.is_nan() || bytes > budget {
        return Err(Error::Memory {
            at,
            message: format!(
                "{} would take {} of memory, above the budget of {} (set {BUDGET_VAR} to a \
                 number of bytes to allow more)",
                what(),
                human_bytes(bytes),
                human_bytes(budget)
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_budget_requests_say_how_much_they_would_take() {
        assert!(check(Location::field("x"), || "a".into(), 1e6).is_ok());
        let e = check(Location::field("rate"), || "1e9 samples".into(), 3e10).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::Memory { .. }));
        assert!(
            msg.starts_with("rate: 1e9 samples would take 30.000 GB"),
            "{msg}"
        );
        assert!(check(Location::field("x"), || "a".into(), f64::INFINITY).is_err());
        assert!(check(Location::field("x"), || "a".into(), f64::NAN).is_err());
        assert_eq!(human_bytes(512.0), "512 bytes");
    }
}
