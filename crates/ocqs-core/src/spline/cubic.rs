//! The clamped cubic spline of Appendix A (Lin, Chang & Luh 1983), acceleration formulation.
//!
//! Through m knots t_1 < … < t_m with positions θ_i, the knot accelerations θ̈_i are the unknowns
//! of eq. A.8; velocity and acceleration are preset at both ends (A.9–A.12). Two of the m positions
//! are then not data but derived: θ_2 and θ_{m−1} follow from A.10 and A.11, which is what lets a
//! cubic spline meet four boundary conditions. Substituting A.10/A.11 into A.8 keeps the system
//! tridiagonal in θ̈_2 … θ̈_{m−1}; [`clamped_cubic_spline`] builds and solves it in O(m).

use crate::error::{Error, Location, Result};
use crate::spline::tridiagonal::solve_tridiagonal;
use crate::trajectory::Piecewise;

/// Preset end conditions of Appendix A: θ̇_1, θ̈_1 (A.9) at the start and θ̇_m, θ̈_m (A.12) at the end.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClampedBoundary {
    /// First-derivative value at the first knot.
    pub start_velocity: f64,
    /// Second-derivative value at the first knot.
    pub start_acceleration: f64,
    /// First-derivative value at the last knot.
    pub end_velocity: f64,
    /// Second-derivative value at the last knot.
    pub end_acceleration: f64,
}

/// A fitted clamped cubic spline: knot times, knot positions (θ_2 and θ_{m−1} the derived ones)
/// and knot accelerations, which together fix every piece (eqs. A.1, A.6).
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// Knot times (strictly increasing).
    pub times: Vec<f64>,
    /// Values at the knots.
    pub positions: Vec<f64>,
    /// Second derivatives at the knots (the unknowns of the tridiagonal system).
    pub accelerations: Vec<f64>,
}

impl CubicSpline {
    /// Number of knots m.
    pub fn n_knots(&self) -> usize {
        self.times.len()
    }

    /// Piece i (0-based, on [t_i, t_{i+1}]) in the local power basis `[c0, c1, c2, c3]`, from
    /// eq. A.6: c0 = θ_i, c2 = θ̈_i/2, c3 = (θ̈_{i+1} − θ̈_i)/(6h), and the velocity term of A.5
    /// at the left end, c1 = (θ_{i+1} − θ_i)/h − h(2θ̈_i + θ̈_{i+1})/6.
    pub fn piece(&self, i: usize) -> [f64; 4] {
        let h = self.times[i + 1] - self.times[i];
        let (p0, p1) = (self.positions[i], self.positions[i + 1]);
        let (a0, a1) = (self.accelerations[i], self.accelerations[i + 1]);
        [
            p0,
            (p1 - p0) / h - h * (2.0 * a0 + a1) / 6.0,
            0.5 * a0,
            (a1 - a0) / (6.0 * h),
        ]
    }

    /// All m − 1 pieces with their durations h_i (eq. A.2).
    pub fn pieces(&self) -> Vec<(f64, [f64; 4])> {
        (0..self.times.len() - 1)
            .map(|i| (self.times[i + 1] - self.times[i], self.piece(i)))
            .collect()
    }

    /// The spline as a [`Piecewise`] with the knot times as breaks.
    pub fn to_piecewise(&self) -> Result<Piecewise> {
        let m = self.times.len();
        Piecewise::new(
            self.times.clone(),
            (0..m - 1).map(|i| self.piece(i)).collect(),
        )
    }

    /// Knot velocities (eq. A.5 at each knot; the last one at the right end of the last piece).
    pub fn velocities(&self) -> Vec<f64> {
        let m = self.times.len();
        let mut v: Vec<f64> = (0..m - 1).map(|i| self.piece(i)[1]).collect();
        let h = self.times[m - 1] - self.times[m - 2];
        let c = self.piece(m - 2);
        v.push(c[1] + 2.0 * c[2] * h + 3.0 * c[3] * h * h);
        v
    }
}

/// Fit the clamped cubic spline of Appendix A through `times` and `positions`, with both end
/// velocities and accelerations preset (A.9–A.12). `positions[1]` and `positions[m−2]` are ignored:
/// they are derived by A.10 and A.11 and returned in [`CubicSpline::positions`]. Needs m ≥ 4.
///
/// The system. Row i (i = 2 … m−1, 1-based) is eq. A.8,
/// h_{i−1}θ̈_{i−1} + 2(h_{i−1}+h_i)θ̈_i + h_iθ̈_{i+1} = 6[(θ_{i+1}−θ_i)/h_i − (θ_i−θ_{i−1})/h_{i−1}],
/// with θ̈_1, θ̈_m known (A.9, A.12, moved to the right) and every occurrence of θ_2 and θ_{m−1}
/// replaced by A.10, θ_2 = θ_1 + h_1θ̇_1 + h_1²θ̈_1/3 + h_1²θ̈_2/6, and A.11,
/// θ_{m−1} = θ_m − h_{m−1}θ̇_m + h_{m−1}²θ̈_m/3 + h_{m−1}²θ̈_{m−1}/6. Each substitution only touches
/// the coefficient of θ̈_2 (or θ̈_{m−1}) in rows 2–3 (or m−2 – m−1), so the matrix stays tridiagonal.
///
/// Why the Thomas algorithm (no pivoting) is safe here, for m ≥ 6: row 2 becomes
/// (3h_1 + 2h_2 + h_1²/h_2)θ̈_2 + h_2θ̈_3 and is strictly diagonally dominant; row 3's sub-diagonal
/// becomes h_2 − h_1²/h_2, which may exceed the diagonal, but its elimination multiplier
/// (h_2 − h_1²/h_2)/(3h_1 + 2h_2 + h_1²/h_2) lies in (−1, 1/2), and the updated pivot
/// 2(h_2+h_3) − h_2(h_2 − h_1²/h_2)/(3h_1+2h_2+h_1²/h_2) ≥ 1.5h_2 + 2h_3 > h_3. From there every row
/// is the classic strictly dominant spline row, and the last row (the mirror of row 2) only gains
/// pivot. All multipliers are bounded by 1 and all pivots positive, so elimination is backward
/// stable. (m = 4, 5 are accepted too; the tests check them against a dense solve.)
pub fn clamped_cubic_spline(
    times: &[f64],
    positions: &[f64],
    boundary: &ClampedBoundary,
) -> Result<CubicSpline> {
    let m = times.len();
    if m < 4 {
        return Err(Error::task(
            Location::field("times"),
            format!("the clamped spline of Appendix A needs at least 4 knots, got {m}"),
        ));
    }
    if positions.len() != m {
        return Err(Error::task(
            Location::field("positions"),
            format!(
                "has {} values but there are {m} knot times",
                positions.len()
            ),
        ));
    }
    for (i, w) in times.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(Error::task(
                Location::field("times").via_point(i + 1),
                format!(
                    "knot times must be finite and increasing: {} then {}",
                    w[0], w[1]
                ),
            ));
        }
    }
    if let Some(i) = positions.iter().position(|x| !x.is_finite()) {
        return Err(Error::task(
            Location::field("positions").via_point(i),
            "must be finite",
        ));
    }
    let b = boundary;
    for (name, x) in [
        ("start_velocity", b.start_velocity),
        ("start_acceleration", b.start_acceleration),
        ("end_velocity", b.end_velocity),
        ("end_acceleration", b.end_acceleration),
    ] {
        if !x.is_finite() {
            return Err(Error::task(Location::field(name), "must be finite"));
        }
    }
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let (h1, hl) = (h[0], h[m - 2]);
    // θ_k = base_k + gain_k·θ̈_k for the two derived knots (0-based 1 and m−2): A.10 and A.11
    let base2 = positions[0] + h1 * b.start_velocity + h1 * h1 * b.start_acceleration / 3.0;
    let gain2 = h1 * h1 / 6.0;
    let base_l = positions[m - 1] - hl * b.end_velocity + hl * hl * b.end_acceleration / 3.0;
    let gain_l = hl * hl / 6.0;

    // unknowns θ̈_k for 0-based k = 1 … m−2, stored at index k−1
    let n = m - 2;
    let (mut sub, mut diag, mut sup, mut rhs) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for r in 0..n {
        let i = r + 1; // 0-based knot of this A.8 row
        let (hp, hn) = (h[i - 1], h[i]);
        // left-hand side of A.8; θ̈_1 and θ̈_m are known and move to the right
        let mut lhs = [hp, 2.0 * (hp + hn), hn]; // coefficients of θ̈_{i−1}, θ̈_i, θ̈_{i+1}
        let mut right = 0.0;
        // right-hand side of A.8 as coefficients of θ_{i−1}, θ_i, θ_{i+1}
        let theta_coef = [6.0 / hp, -6.0 / hp - 6.0 / hn, 6.0 / hn];
        for (d, &c) in theta_coef.iter().enumerate() {
            let k = i + d - 1;
            if k == 1 {
                right += c * base2;
                lhs[d] -= c * gain2;
            } else if k == m - 2 {
                right += c * base_l;
                lhs[d] -= c * gain_l;
            } else {
                right += c * positions[k];
            }
        }
        if i == 1 {
            right -= lhs[0] * b.start_acceleration;
        } else {
            sub[r] = lhs[0];
        }
        if i == m - 2 {
            right -= lhs[2] * b.end_acceleration;
        } else {
            sup[r] = lhs[2];
        }
        diag[r] = lhs[1];
        rhs[r] = right;
    }
    let inner = solve_tridiagonal(&sub, &diag, &sup, &rhs).ok_or_else(|| {
        Error::task(
            Location::field("times"),
            "the clamped spline system is singular for these knot times",
        )
    })?;
    let mut accelerations = Vec::with_capacity(m);
    accelerations.push(b.start_acceleration);
    accelerations.extend_from_slice(&inner);
    accelerations.push(b.end_acceleration);
    let mut pos = positions.to_vec();
    pos[1] = base2 + gain2 * accelerations[1];
    pos[m - 2] = base_l + gain_l * accelerations[m - 2];
    Ok(CubicSpline {
        times: times.to_vec(),
        positions: pos,
        accelerations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::dense_solve;
    use crate::trajectory::poly_eval;
    use proptest::prelude::*;

    /// An independent formulation: unknowns θ̈_2 … θ̈_{m−1}, θ_2, θ_{m−1}, with A.8 rows exactly
    /// as printed plus A.10 and A.11 as two more rows, solved densely.
    fn dense_reference(t: &[f64], p: &[f64], b: &ClampedBoundary) -> (Vec<f64>, f64, f64) {
        let m = t.len();
        let n = m - 2;
        let size = n + 2;
        let (i2, il) = (n, n + 1); // columns of θ_2 and θ_{m−1}
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let mut a = vec![vec![0.0; size]; size];
        let mut rhs = vec![0.0; size];
        let acc_col = |k: usize| k - 1; // 0-based knot k in 1..=m−2
        for r in 0..n {
            let i = r + 1;
            let (hp, hn) = (h[i - 1], h[i]);
            for (d, c) in [(0usize, hp), (1, 2.0 * (hp + hn)), (2, hn)] {
                let k = i + d - 1;
                if k == 0 {
                    rhs[r] -= c * b.start_acceleration;
                } else if k == m - 1 {
                    rhs[r] -= c * b.end_acceleration;
                } else {
                    a[r][acc_col(k)] += c;
                }
            }
            for (d, c) in [(0usize, 6.0 / hp), (1, -6.0 / hp - 6.0 / hn), (2, 6.0 / hn)] {
                let k = i + d - 1;
                if k == 1 {
                    a[r][i2] -= c;
                } else if k == m - 2 {
                    a[r][il] -= c;
                } else {
                    rhs[r] += c * p[k];
                }
            }
        }
        // A.10: θ_2 − h_1²/6 θ̈_2 = θ_1 + h_1 θ̇_1 + h_1²/3 θ̈_1
        a[n][i2] = 1.0;
        a[n][acc_col(1)] -= h[0] * h[0] / 6.0;
        rhs[n] = p[0] + h[0] * b.start_velocity + h[0] * h[0] * b.start_acceleration / 3.0;
        // A.11
        let hl = h[m - 2];
        a[n + 1][il] = 1.0;
        a[n + 1][acc_col(m - 2)] -= hl * hl / 6.0;
        rhs[n + 1] = p[m - 1] - hl * b.end_velocity + hl * hl * b.end_acceleration / 3.0;
        let x = dense_solve(&a, &rhs);
        (x[..n].to_vec(), x[i2], x[il])
    }

    fn check_spline(
        t: &[f64],
        p: &[f64],
        b: &ClampedBoundary,
    ) -> std::result::Result<(), TestCaseError> {
        let s = clamped_cubic_spline(t, p, b).unwrap();
        let m = t.len();
        let scale = 1.0 + p.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let hmin = t
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let tol = 1e-9 * scale / (hmin * hmin).min(1.0);
        // dense solve agreement
        let (acc, p2, pl) = dense_reference(t, p, b);
        for k in 1..m - 1 {
            prop_assert!(
                (s.accelerations[k] - acc[k - 1]).abs() < tol,
                "θ̈ at knot {k}"
            );
        }
        prop_assert!((s.positions[1] - p2).abs() < tol);
        prop_assert!((s.positions[m - 2] - pl).abs() < tol);
        // positions reproduced at every given knot, derived ones at theirs
        let pieces = s.pieces();
        for (i, (hh, c)) in pieces.iter().enumerate() {
            prop_assert!((poly_eval(c, 0.0, 0) - s.positions[i]).abs() < tol);
            prop_assert!(
                (poly_eval(c, *hh, 0) - s.positions[i + 1]).abs() < tol,
                "end of piece {i}"
            );
            if i != 1 && i != m - 2 {
                prop_assert_eq!(s.positions[i], p[i]);
            }
        }
        // C2 continuity at interior knots
        for i in 0..m - 2 {
            let (hh, c) = &pieces[i];
            let (_, d) = &pieces[i + 1];
            for order in 0..3 {
                let l = poly_eval(c, *hh, order);
                let r = poly_eval(d, 0.0, order);
                prop_assert!(
                    (l - r).abs() < tol * (1.0 + l.abs()),
                    "order {order} at knot {}",
                    i + 1
                );
            }
        }
        // boundary conditions
        let (hl, cl) = &pieces[m - 2];
        prop_assert!((poly_eval(&pieces[0].1, 0.0, 1) - b.start_velocity).abs() < tol);
        prop_assert!((poly_eval(&pieces[0].1, 0.0, 2) - b.start_acceleration).abs() < tol);
        prop_assert!((poly_eval(cl, *hl, 1) - b.end_velocity).abs() < tol);
        prop_assert!((poly_eval(cl, *hl, 2) - b.end_acceleration).abs() < tol);
        let v = s.velocities();
        prop_assert!((v[m - 1] - b.end_velocity).abs() < tol);
        Ok(())
    }

    proptest! {
        #[test]
        fn agrees_with_dense_solve_and_is_c2(
            m in 4usize..40,
            hs in prop::collection::vec(0.05f64..3.0, 40),
            ps in prop::collection::vec(-3.0f64..3.0, 40),
            bc in prop::collection::vec(-1.0f64..1.0, 4),
        ) {
            let mut t = vec![0.0];
            for i in 0..m - 1 { t.push(t[i] + hs[i]); }
            let b = ClampedBoundary { start_velocity: bc[0], start_acceleration: bc[1], end_velocity: bc[2], end_acceleration: bc[3] };
            check_spline(&t, &ps[..m], &b)?;
        }
    }

    /// A cubic polynomial meeting the boundary data is reproduced exactly (brute-force check of
    /// the whole construction: the spline space contains every global cubic).
    #[test]
    fn reproduces_a_global_cubic() {
        let q = [0.3, -1.2, 0.7, 0.25];
        let t = [0.0, 0.4, 1.0, 1.3, 2.1, 2.5, 3.0];
        let p: Vec<f64> = t.iter().map(|&x| poly_eval(&q, x, 0)).collect();
        let b = ClampedBoundary {
            start_velocity: poly_eval(&q, 0.0, 1),
            start_acceleration: poly_eval(&q, 0.0, 2),
            end_velocity: poly_eval(&q, 3.0, 1),
            end_acceleration: poly_eval(&q, 3.0, 2),
        };
        let s = clamped_cubic_spline(&t, &p, &b).unwrap();
        let pw = s.to_piecewise().unwrap();
        for i in 0..=60 {
            let x = 3.0 * i as f64 / 60.0;
            for order in 0..4 {
                assert!(
                    (pw.eval(x, order) - poly_eval(&q, x, order)).abs() < 1e-9,
                    "order {order} at {x}"
                );
            }
        }
        for (i, &x) in t.iter().enumerate() {
            assert!((s.accelerations[i] - poly_eval(&q, x, 2)).abs() < 1e-10);
            assert!((s.positions[i] - p[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn rejects_bad_input() {
        let b = ClampedBoundary::default();
        assert!(clamped_cubic_spline(&[0.0, 1.0, 2.0], &[0.0; 3], &b).is_err());
        assert!(clamped_cubic_spline(&[0.0, 1.0, 1.0, 2.0], &[0.0; 4], &b).is_err());
        assert!(
            clamped_cubic_spline(&[0.0, 1.0, 2.0, 3.0], &[0.0, f64::NAN, 0.0, 0.0], &b).is_err()
        );
        assert!(clamped_cubic_spline(&[0.0, 1.0, 2.0, 3.0], &[0.0; 3], &b).is_err());
    }
}
