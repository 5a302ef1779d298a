//! The Thomas algorithm: Gaussian elimination without pivoting on a tridiagonal system, O(m).
//!
//! Hand-written rather than a banded LU from `faer`: the systems of Appendices A and C are tiny
//! (24 knots in the paper's case) and solved thousands of times by the §III.6 search, so a
//! dependency-free loop without allocation beyond two vectors is both the fastest and the easiest
//! to audit. Elimination without pivoting is safe only when every pivot stays well away from zero;
//! each caller documents why its matrix satisfies that (diagonal dominance or the explicit bound on
//! the multipliers), and this routine still refuses a zero or non-finite pivot instead of dividing.

/// Solve `sub[i]·x[i−1] + diag[i]·x[i] + sup[i]·x[i+1] = rhs[i]` for `i = 0..m`
/// (`sub[0]` and `sup[m−1]` are ignored). Returns `None` if a pivot is zero or not finite.
pub fn solve_tridiagonal(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Option<Vec<f64>> {
    let m = diag.len();
    if sub.len() != m || sup.len() != m || rhs.len() != m {
        return None;
    }
    if m == 0 {
        return Some(Vec::new());
    }
    // forward sweep: c'[i] = sup[i] / pivot, d'[i] = (rhs[i] − sub[i]·d'[i−1]) / pivot
    let mut c = vec![0.0; m];
    let mut d = vec![0.0; m];
    let mut pivot = diag[0];
    if pivot == 0.0 || !pivot.is_finite() {
        return None;
    }
    c[0] = sup[0] / pivot;
    d[0] = rhs[0] / pivot;
    for i in 1..m {
        pivot = diag[i] - sub[i] * c[i - 1];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        c[i] = if i + 1 < m { sup[i] / pivot } else { 0.0 };
        d[i] = (rhs[i] - sub[i] * d[i - 1]) / pivot;
    }
    // back substitution
    for i in (0..m - 1).rev() {
        d[i] -= c[i] * d[i + 1];
    }
    if d.iter().all(|x| x.is_finite()) {
        Some(d)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Agreement with a dense LU (faer) on random diagonally dominant systems.
        #[test]
        fn agrees_with_dense_lu(m in 1usize..40, seed in prop::collection::vec(-1.0f64..1.0, 160)) {
            let sub: Vec<f64> = (0..m).map(|i| seed[i]).collect();
            let sup: Vec<f64> = (0..m).map(|i| seed[40 + i]).collect();
            let diag: Vec<f64> = (0..m).map(|i| 2.5 + seed[80 + i]).collect();
            let rhs: Vec<f64> = (0..m).map(|i| 3.0 * seed[120 + i]).collect();
            let x = solve_tridiagonal(&sub, &diag, &sup, &rhs).unwrap();
            let a = faer::Mat::<f64>::from_fn(m, m, |r, c| {
                if r == c { diag[r] } else if c + 1 == r { sub[r] } else if r + 1 == c { sup[r] } else { 0.0 }
            });
            let b = faer::Mat::<f64>::from_fn(m, 1, |r, _| rhs[r]);
            let y = faer::prelude::Solve::solve(&a.partial_piv_lu(), &b);
            for i in 0..m {
                prop_assert!((x[i] - y[(i, 0)]).abs() < 1e-10, "row {i}: {} vs {}", x[i], y[(i, 0)]);
            }
        }
    }

    #[test]
    fn refuses_zero_pivot() {
        assert!(solve_tridiagonal(&[0.0, 1.0], &[0.0, 1.0], &[1.0, 0.0], &[1.0, 1.0]).is_none());
        assert!(solve_tridiagonal(&[0.0], &[1.0, 2.0], &[0.0], &[1.0]).is_none());
    }
}
