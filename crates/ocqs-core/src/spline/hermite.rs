//! The equal-interval cubic spline of Appendix C (eqs. C.1–C.8), used by §III.5 (eqs. 36–41) to
//! approximate a quadratic whose interval cannot be the exact one of eq. 32.
//!
//! l equal sub-intervals of length h carry l + 1 points; the velocities at all of them and the two
//! end positions are given, the l − 1 interior positions are unknown. Row k (k = 1 … l−1, 0-based
//! points) is eq. C.6,
//! (3θ_{k−1} − 6θ_k + 3θ_{k+1})/h² = (−θ̇_{k−1} − θ̇_k + 2θ̇_{k+1})/h,
//! with the known θ_0 and θ_l moved to the right (C.7, C.8). Each sub-interval is then the Hermite
//! cubic C.1 through its end positions and velocities.

use crate::error::{Error, Location, Result};
use crate::spline::tridiagonal::solve_tridiagonal;

/// The solved system of Appendix C: the l + 1 points, their positions and velocities.
#[derive(Debug, Clone, PartialEq)]
pub struct HermiteSpline {
    /// Sub-interval length h (eq. 36: h_div = h_quad / l).
    pub h: f64,
    /// Values at the knots.
    pub positions: Vec<f64>,
    /// First derivatives at the knots (the unknowns of the tridiagonal system).
    pub velocities: Vec<f64>,
}

impl HermiteSpline {
    /// Number of sub-intervals l.
    pub fn n_intervals(&self) -> usize {
        self.positions.len() - 1
    }

    /// Sub-interval k as the Hermite cubic of eq. C.1 in the local power basis:
    /// c0 = θ_k, c1 = θ̇_k, c2 = (3Δ/h − 2θ̇_k − θ̇_{k+1})/h, c3 = (θ̇_k + θ̇_{k+1} − 2Δ/h)/h²
    /// with Δ = θ_{k+1} − θ_k.
    pub fn piece(&self, k: usize) -> [f64; 4] {
        hermite_piece(
            self.h,
            self.positions[k],
            self.positions[k + 1],
            self.velocities[k],
            self.velocities[k + 1],
        )
    }

    /// All l pieces, each lasting h.
    pub fn pieces(&self) -> Vec<[f64; 4]> {
        (0..self.n_intervals()).map(|k| self.piece(k)).collect()
    }
}

/// The Hermite cubic (eq. C.1) on [0, h] through (θ_0, θ̇_0) and (θ_1, θ̇_1), power basis.
pub fn hermite_piece(h: f64, p0: f64, p1: f64, v0: f64, v1: f64) -> [f64; 4] {
    let slope = (p1 - p0) / h;
    [
        p0,
        v0,
        (3.0 * slope - 2.0 * v0 - v1) / h,
        (v0 + v1 - 2.0 * slope) / (h * h),
    ]
}

/// Solve eqs. C.6–C.8 (the paper's eqs. 38–41) for the interior positions.
///
/// `h` is the sub-interval h_div, `velocities` the l + 1 point velocities θ̇_w (eq. 37 makes them
/// linear in time, but any are accepted), `start`/`end` the fixed end positions. Needs l ≥ 2.
///
/// The matrix is 3/h² times the second-difference matrix tridiag(1, −2, 1): weakly diagonally
/// dominant in every row and strictly in the first and last, hence irreducibly dominant and
/// non-singular, and the Thomas pivots −2, −3/2, −4/3, … never approach zero; no pivoting is needed.
pub fn equal_interval_hermite(
    h: f64,
    velocities: &[f64],
    start: f64,
    end: f64,
) -> Result<HermiteSpline> {
    let points = velocities.len();
    if points < 3 {
        return Err(Error::task(
            Location::field("quad_divisions"),
            format!(
                "the Appendix C system needs l ≥ 2 sub-intervals, got {}",
                points.saturating_sub(1)
            ),
        ));
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(Error::task(
            Location::field("h_div"),
            format!("sub-interval must be finite and > 0, got {h}"),
        ));
    }
    if !(start.is_finite() && end.is_finite()) || velocities.iter().any(|v| !v.is_finite()) {
        return Err(Error::task(
            Location::field("positions"),
            "end positions and velocities must be finite",
        ));
    }
    let n = points - 2;
    let inv_h2 = 1.0 / (h * h);
    let sub = vec![3.0 * inv_h2; n];
    let diag = vec![-6.0 * inv_h2; n];
    let sup = vec![3.0 * inv_h2; n];
    let mut rhs: Vec<f64> = (1..=n)
        .map(|k| (-velocities[k - 1] - velocities[k] + 2.0 * velocities[k + 1]) / h)
        .collect();
    // C.7 and C.8: the known end positions
    rhs[0] -= 3.0 * inv_h2 * start;
    rhs[n - 1] -= 3.0 * inv_h2 * end;
    let inner = solve_tridiagonal(&sub, &diag, &sup, &rhs).ok_or_else(|| {
        Error::task(
            Location::field("h_div"),
            "the Appendix C system could not be solved (sub-interval too small)",
        )
    })?;
    let mut positions = Vec::with_capacity(points);
    positions.push(start);
    positions.extend_from_slice(&inner);
    positions.push(end);
    Ok(HermiteSpline {
        h,
        positions,
        velocities: velocities.to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::dense_solve;
    use crate::trajectory::poly_eval;
    use proptest::prelude::*;

    proptest! {
        /// Agreement with a dense solve of eqs. 38–41 as printed, and the Hermite pieces interpolate
        /// the positions and velocities (C0 and C1 across sub-intervals).
        #[test]
        fn agrees_with_dense_solve(
            l in 2usize..30,
            h in 0.01f64..2.0,
            v in prop::collection::vec(-2.0f64..2.0, 31),
            ends in prop::collection::vec(-3.0f64..3.0, 2),
        ) {
            let vel = &v[..=l];
            let s = equal_interval_hermite(h, vel, ends[0], ends[1]).unwrap();
            let n = l - 1;
            let mut a = vec![vec![0.0; n]; n];
            let mut b = vec![0.0; n];
            for r in 0..n {
                let k = r + 1;
                a[r][r] = -6.0 / (h * h);
                if r > 0 { a[r][r - 1] = 3.0 / (h * h); }
                if r + 1 < n { a[r][r + 1] = 3.0 / (h * h); }
                b[r] = (-vel[k - 1] - vel[k] + 2.0 * vel[k + 1]) / h;
            }
            b[0] -= 3.0 * ends[0] / (h * h);
            b[n - 1] -= 3.0 * ends[1] / (h * h);
            let x = dense_solve(&a, &b);
            for r in 0..n {
                prop_assert!((s.positions[r + 1] - x[r]).abs() < 1e-8 * (1.0 + x[r].abs()));
            }
            for k in 0..l {
                let c = s.piece(k);
                prop_assert!((poly_eval(&c, 0.0, 0) - s.positions[k]).abs() < 1e-9);
                prop_assert!((poly_eval(&c, h, 0) - s.positions[k + 1]).abs() < 1e-9 * (1.0 + s.positions[k+1].abs()));
                prop_assert!((poly_eval(&c, 0.0, 1) - vel[k]).abs() < 1e-12);
                prop_assert!((poly_eval(&c, h, 1) - vel[k + 1]).abs() < 1e-7 * (1.0 + vel[k + 1].abs()));
            }
        }

        /// For a true quadratic (h_quad = h* of eq. 32) the system is exact: every piece is the
        /// quadratic itself (no cubic term, the constant acceleration).
        #[test]
        fn exact_for_a_true_quadratic(l in 2usize..20, p0 in -2.0f64..2.0, v0 in -2.0f64..2.0, acc in -3.0f64..3.0, hq in 0.1f64..4.0) {
            let h = hq / l as f64;
            let vel: Vec<f64> = (0..=l).map(|w| v0 + acc * h * w as f64).collect();
            let end = p0 + v0 * hq + 0.5 * acc * hq * hq;
            let s = equal_interval_hermite(h, &vel, p0, end).unwrap();
            for k in 0..=l {
                let t = h * k as f64;
                prop_assert!((s.positions[k] - (p0 + v0 * t + 0.5 * acc * t * t)).abs() < 1e-9);
            }
            for k in 0..l {
                let c = s.piece(k);
                prop_assert!(c[3].abs() < 1e-6, "cubic term {}", c[3]);
                prop_assert!((2.0 * c[2] - acc).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn rejects_bad_input() {
        assert!(equal_interval_hermite(1.0, &[0.0, 1.0], 0.0, 1.0).is_err());
        assert!(equal_interval_hermite(0.0, &[0.0, 1.0, 2.0], 0.0, 1.0).is_err());
        assert!(equal_interval_hermite(f64::NAN, &[0.0, 1.0, 2.0], 0.0, 1.0).is_err());
        assert!(equal_interval_hermite(1.0, &[0.0, f64::INFINITY, 2.0], 0.0, 1.0).is_err());
    }
}
