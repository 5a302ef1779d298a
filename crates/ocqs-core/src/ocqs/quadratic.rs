//! §III.5 (eqs. 36–41, Appendix C): each quadratic interval h_quad, which in general is not the
//! h* that would let a true quadratic join its ends (eq. 32), is approximated by an l-interval
//! equal-spacing spline whose knot velocities are linear in time (eq. 37) and whose interior
//! positions solve the tridiagonal system of eqs. 38–41.
//!
//! "l" is ambiguous in the paper: eq. 36 divides h_quad into l sub-intervals, Appendix C calls l
//! the number of points. We take l as the number of sub-intervals (eq. 36): l + 1 points, l − 1
//! unknown positions. When h_quad = h* the system reproduces the quadratic exactly.

use super::scaling::CubicPiece;
use crate::error::{Error, Location, Result};
use crate::spline::equal_interval_hermite;

/// Smallest interval (seconds) treated as a quadratic. Eq. 29 gives exactly zero whenever the
/// windows on both sides end at the same velocity (rounding leaves ~1e-16 s); below this the
/// quadratic is dropped if its ends coincide, and refused otherwise, since covering a finite gap in
/// no time needs an unbounded velocity.
pub const MIN_QUAD_INTERVAL: f64 = 1e-9;

/// Eqs. 36–41: the l pieces (each h_quad / l long) approximating the quadratic from
/// (θ_0, θ̇_0) to (θ_1, θ̇_1) in h_quad. `joint` and `quad` (0-based, between segments quad and
/// quad+1) name it in an error. An empty result means a dropped zero-length quadratic.
pub fn approximate_quadratic(
    h_quad: f64,
    l: usize,
    (p0, v0): (f64, f64),
    (p1, v1): (f64, f64),
    joint: usize,
    quad: usize,
) -> Result<Vec<CubicPiece>> {
    let at = || Location::field("quadratic").joint(joint).via_point(quad);
    if !h_quad.is_finite() {
        return Err(Error::infeasible(
            at(),
            format!("quadratic {quad} (between two-cubic segments {quad} and {}) has no finite interval", quad + 1),
        ));
    }
    if h_quad < MIN_QUAD_INTERVAL {
        if (p1 - p0).abs() <= 1e-12 * (1.0 + p0.abs()) {
            return Ok(Vec::new());
        }
        return Err(Error::infeasible(
            at(),
            format!(
                "quadratic {quad} (between two-cubic segments {quad} and {}) must cover {} rad but \
                 its interval is {h_quad:.3e} s (eq. 29 with equal window velocities, and no time \
                 added by the compensation)",
                quad + 1,
                p1 - p0
            ),
        ));
    }
    let h_div = h_quad / l as f64; // eq. 36
                                   // eq. 37: knot velocities on the straight line from θ̇_0 to θ̇_1
    let velocities: Vec<f64> = (0..=l)
        .map(|w| v0 + w as f64 * (v1 - v0) / l as f64)
        .collect();
    let s = equal_interval_hermite(h_div, &velocities, p0, p1)
        .map_err(|e| Error::infeasible(at(), format!("quadratic {quad}: {e}")))?;
    Ok(s.pieces()
        .into_iter()
        .map(|c| CubicPiece { h: h_div, c })
        .collect())
}
