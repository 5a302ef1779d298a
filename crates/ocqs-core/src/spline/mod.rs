//! Splines of the paper's appendices: the clamped cubic spline (Appendix A), the quadratic
//! relation (Appendix B) and the equal-interval Hermite system (Appendix C).
//!
//! Every spline here hands back its pieces in the trajectory's local power basis
//! `[c0, c1, c2, c3]` (see [`crate::trajectory::Piecewise`]), so the planners and the Python layer
//! can assemble or compare them without knowing how they were fitted.

pub mod cubic;
pub mod hermite;
pub mod quadratic;
mod tridiagonal;

pub use cubic::{clamped_cubic_spline, ClampedBoundary, CubicSpline};
pub use hermite::{equal_interval_hermite, hermite_piece, HermiteSpline};
pub use quadratic::{quadratic_interval, quadratic_piece};
pub use tridiagonal::solve_tridiagonal;

/// Dense reference solve (faer, partial-pivot LU) for the tests: an independent computation
/// against which every O(m) solver here is checked.
#[cfg(test)]
pub(crate) fn dense_solve(a: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    use faer::prelude::*;
    let m = b.len();
    let am = Mat::<f64>::from_fn(m, m, |r, c| a[r][c]);
    let bm = Mat::<f64>::from_fn(m, 1, |r, _| b[r]);
    let x = am.partial_piv_lu().solve(&bm);
    (0..m).map(|r| x[(r, 0)]).collect()
}
