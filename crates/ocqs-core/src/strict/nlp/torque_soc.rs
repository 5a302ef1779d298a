//! Second-order correction (SOC) of the torque-aware sequential LP (`torque_slp.rs`): when the
//! rows at a trial point `x + d` are violated more than the LP's linear model predicted (the
//! products of `Δĥ` with the block variables and the torque's curvature), the LP is solved once
//! more from `x` with the same gradients and each row's constant replaced by
//!
//! ```text
//! c(x + d) − ∇c(x)·d
//! ```
//!
//! so that its linear model is exact at `d` to second order (Nocedal & Wright, Numerical
//! Optimization, 2nd ed., §18.3, eq. 18.51; Fletcher's SOC for the Sℓ1QP method). The corrected
//! step is judged against the first LP's predicted fall of the merit and taken when it is better
//! than the uncorrected one.

use super::torque_rows::LinearRow;
use super::torque_slp::Rows;

/// The SOC rows: the gradients of `at` (the linearisation at `x`) with the constants
/// `c(x + d) − ∇c(x)·d`, where `trial` holds the values at `x + d` (same rows, same order).
pub(super) fn corrected(at: &Rows, trial: &Rows, d: &[f64]) -> Rows {
    let shift = |row: &LinearRow, value_at_trial: f64| LinearRow {
        value: value_at_trial - row.grad.iter().map(|&(i, g)| g * d[i]).sum::<f64>(),
        grad: row.grad.clone(),
    };
    Rows {
        ends: at
            .ends
            .iter()
            .zip(&trial.ends)
            .map(|(r, t)| shift(r, t.value))
            .collect(),
        ranged: at
            .ranged
            .iter()
            .zip(&trial.ranged)
            .map(|((r, lo, hi), (t, _, _))| (shift(r, t.value), *lo, *hi))
            .collect(),
    }
}
