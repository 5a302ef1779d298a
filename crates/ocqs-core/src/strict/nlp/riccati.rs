//! The factor of a block's jerk Hessian in `O(K)`: a Riccati sweep over its knot states.
//!
//! In separable form (`separable.rs`) a block's limit rows see its jerks only through the knot
//! states `x_m = Σ_{i<m} φ_i u_i` (three numbers) and the jerk `u_m` at their lead knot, so
//! the jerk Hessian is `H = Σ_m J_mᵀ [[G_m, g_m], [g_mᵀ, c_m]] J_m` with `J_m u = (x_m, u_m)`:
//! `G_m`, `g_m` and `c_m` are the rows leading at `m`'s weighted `β βᵀ`, `γ β`, `γ²`, and `c_m`
//! also carries the jerk's own barrier weight. It is the Hessian of an optimal-control problem
//! with the dynamics `x_{m+1} = x_m + φ_m u_m`, whose backward Riccati sweep
//!
//! ```text
//! Π_K = G_K;   Q_uu = c_m + φ_mᵀ Π_{m+1} φ_m,   Q_xu = g_m + Π_{m+1} φ_m,
//!              Π_m = G_m + Π_{m+1} − Q_xu Q_xuᵀ / Q_uu
//! ```
//!
//! is the Cholesky factorisation `H = R Rᵀ` in reverse order: `R` upper triangular with
//! `R_mm = d_m = √Q_uu` and `R_{i,m} = φ_i · z_m`, `z_m = Q_xu / d_m` (`i < m`). Its pivots are
//! sums of non-negative terms (no cancellation, unlike the same recursion run forward), and the
//! solves with `R` and `Rᵀ` are running 3-vector sums. `O(K)` where the dense Cholesky of the
//! same matrix is `K³/6`.
//!
//! `Π` is updated by a subtraction and may lose definiteness by rounding; every factor is
//! therefore checked on one solve (the scaled residual of `H x = b` for a fixed `x`, `O(K)`)
//! and the caller falls back to the dense Cholesky when the check fails.

use super::dense::{packed_outer as outer, packed_times as sym_times};

/// Largest scaled residual `|H x̂ − b|_i / (√H_ii · max_j √H_jj |x̂_j|)` of the check solve that
/// a factor may leave (a backward-stable Cholesky's is a small multiple of `K ε`).
const BACKWARD_TOLERANCE: f64 = 1e-11;

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Most right-hand sides [`RiccatiFactor::solve_factor_cols`] takes at once.
const MAX_COLUMNS: usize = 8;

/// The stage terms of one lead knot: `G` (packed, six entries), `g` (three) and the rows' `γ²`
/// sum (one), as `SepWork::add_jerk_gram` accumulates them.
pub(super) type StageTerms = [f64; 10];

/// The factor `R` (`H = R Rᵀ`, module doc) of a block's jerk Hessian.
#[derive(Clone, Debug, Default)]
pub(super) struct RiccatiFactor {
    d: Vec<f64>,
    z: Vec<[f64; 3]>,
    /// the pieces' `φ` (the solves' other generator)
    phi: Vec<[f64; 3]>,
    /// scratch of the check: `√H_mm`, the test vector, its product, its solution, `H u`'s
    /// stage sums
    scale: Vec<f64>,
    x: Vec<f64>,
    b: Vec<f64>,
    xh: Vec<f64>,
    a: Vec<[f64; 3]>,
}

impl RiccatiFactor {
    /// Factor `H` of the pieces' `phi`, the lead knots' `stages` (`K + 1`) and the diagonal
    /// `extra` (the jerks' barrier weights); `false` if a pivot is not positive or the check
    /// solve's residual is above [`BACKWARD_TOLERANCE`] (use the dense factor then).
    pub fn factor(&mut self, phi: &[[f64; 3]], stages: &[StageTerms], extra: &[f64]) -> bool {
        let k = phi.len();
        self.phi.clear();
        self.phi.extend_from_slice(phi);
        self.d.resize(k, 0.0);
        self.z.resize(k, [0.0; 3]);
        let mut pi: [f64; 6] = std::array::from_fn(|j| stages[k][j]);
        for m in (0..k).rev() {
            let st = &stages[m];
            let pf = sym_times(&pi, &phi[m]);
            let quu = st[9] + extra[m] + dot3(&phi[m], &pf);
            if !(quu > 0.0 && quu.is_finite()) {
                return false;
            }
            let d = quu.sqrt();
            let z = [
                (st[6] + pf[0]) / d,
                (st[7] + pf[1]) / d,
                (st[8] + pf[2]) / d,
            ];
            for ((p, s), o) in pi.iter_mut().zip(st).zip(outer(&z)) {
                *p += s - o;
            }
            self.d[m] = d;
            self.z[m] = z;
        }
        self.check(stages, extra)
    }

    /// Solve `R y = b` in place (the first factor of `H = R Rᵀ`).
    pub fn solve_factor(&self, b: &mut [f64]) {
        let mut s = [0.0; 3];
        for m in (0..b.len()).rev() {
            let y = (b[m] - dot3(&self.phi[m], &s)) / self.d[m];
            for c in 0..3 {
                s[c] += self.z[m][c] * y;
            }
            b[m] = y;
        }
    }

    /// Solve `R Y = B` in place for up to [`MAX_COLUMNS`] columns of `b`, each of length `K`,
    /// one after another: one sweep for all (the block factor's eight right-hand sides).
    pub fn solve_factor_cols(&self, b: &mut [f64]) {
        let k = self.d.len();
        if k == 0 {
            return;
        }
        let ncols = b.len() / k;
        assert!(ncols <= MAX_COLUMNS, "{ncols} columns");
        let mut s = [[0.0; 3]; MAX_COLUMNS];
        for m in (0..k).rev() {
            let (phi, z, d) = (&self.phi[m], &self.z[m], self.d[m]);
            for (c, sc) in s.iter_mut().enumerate().take(ncols) {
                let y = (b[c * k + m] - dot3(phi, sc)) / d;
                for j in 0..3 {
                    sc[j] += z[j] * y;
                }
                b[c * k + m] = y;
            }
        }
    }

    /// Solve `Rᵀ X = Y` in place for the five columns of the row-major `K × 5` matrix `x`.
    pub fn solve_factor_t_rows5(&self, x: &mut [f64]) {
        let mut r = [[0.0; 3]; 5];
        for m in 0..self.d.len() {
            let (phi, z, d) = (&self.phi[m], &self.z[m], self.d[m]);
            for (c, rc) in r.iter_mut().enumerate() {
                let v = (x[m * 5 + c] - dot3(z, rc)) / d;
                for j in 0..3 {
                    rc[j] += phi[j] * v;
                }
                x[m * 5 + c] = v;
            }
        }
    }

    /// Solve `Rᵀ x = y` in place.
    pub fn solve_factor_t(&self, b: &mut [f64]) {
        let mut r = [0.0; 3];
        for (m, bm) in b.iter_mut().enumerate() {
            let x = (*bm - dot3(&self.z[m], &r)) / self.d[m];
            for c in 0..3 {
                r[c] += self.phi[m][c] * x;
            }
            *bm = x;
        }
    }

    /// `out = H u` from the stage terms (`O(K)`: the knot states forward, their weighted
    /// sums backward).
    fn times(&mut self, (stages, extra): (&[StageTerms], &[f64]), u: &[f64], out: &mut [f64]) {
        let k = u.len();
        self.a.resize(k + 1, [0.0; 3]);
        let mut x = [0.0; 3];
        for m in 0..=k {
            let st = &stages[m];
            let gx = sym_times(st, &x);
            let um = if m < k { u[m] } else { 0.0 };
            self.a[m] = [gx[0] + st[6] * um, gx[1] + st[7] * um, gx[2] + st[8] * um];
            if m < k {
                out[m] = dot3(&[st[6], st[7], st[8]], &x) + (st[9] + extra[m]) * um;
                for c in 0..3 {
                    x[c] += self.phi[m][c] * um;
                }
            }
        }
        let mut s = self.a[k];
        for m in (0..k).rev() {
            out[m] += dot3(&self.phi[m], &s);
            for c in 0..3 {
                s[c] += self.a[m][c];
            }
        }
    }

    /// `√H_mm` into `scale`, `H_mm = c_m + φ_mᵀ (Σ_{leads > m} G) φ_m`.
    fn diagonal_scale(&mut self, (stages, extra): (&[StageTerms], &[f64])) {
        let k = self.phi.len();
        let mut s: [f64; 6] = std::array::from_fn(|j| stages[k][j]);
        self.scale.resize(k, 0.0);
        for m in (0..k).rev() {
            let st = &stages[m];
            let phi = &self.phi[m];
            self.scale[m] = (st[9] + extra[m] + dot3(phi, &sym_times(&s, phi))).sqrt();
            for (p, g) in s.iter_mut().zip(st) {
                *p += g;
            }
        }
    }

    /// Solve `H x̂ = H x` for a fixed, diagonally scaled `x` of mixed signs and sizes, and
    /// compare the residual with what a backward-stable factor leaves.
    fn check(&mut self, stages: &[StageTerms], extra: &[f64]) -> bool {
        let k = self.d.len();
        let hess = (stages, extra);
        self.diagonal_scale(hess);
        let (scale, mut x, mut b, mut xh) = (
            std::mem::take(&mut self.scale),
            std::mem::take(&mut self.x),
            std::mem::take(&mut self.b),
            std::mem::take(&mut self.xh),
        );
        x.clear();
        x.extend((0..k).map(|i| {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            sign * (1.0 + (i % 3) as f64) / scale[i]
        }));
        b.resize(k, 0.0);
        self.times(hess, &x, &mut b);
        xh.clear();
        xh.extend_from_slice(&b);
        self.solve_factor(&mut xh);
        self.solve_factor_t(&mut xh);
        self.times(hess, &xh, &mut x);
        let size = (0..k).map(|i| scale[i] * xh[i].abs()).fold(0.0, f64::max);
        let ok = (0..k).all(|i| (x[i] - b[i]).abs() <= BACKWARD_TOLERANCE * scale[i] * size);
        (self.scale, self.x, self.b, self.xh) = (scale, x, b, xh);
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::super::dense::{cholesky, cholesky_solve};
    use super::*;

    /// Uniform in [−1, 1).
    fn rnd(seed: &mut u64) -> f64 {
        2.0 * super::super::test_uniform(seed) - 1.0
    }

    /// A random block: `k` pieces' `φ`, two rows leading at every knot (weights over `spread`
    /// orders of magnitude), jerk weights; its stage terms and its dense jerk Hessian.
    struct Case {
        phi: Vec<[f64; 3]>,
        stages: Vec<StageTerms>,
        extra: Vec<f64>,
        dense: Vec<f64>,
    }

    fn random(k: usize, spread: f64, seed: &mut u64) -> Case {
        let phi: Vec<[f64; 3]> = (0..k)
            .map(|_| [rnd(seed), 0.1 * rnd(seed), 0.01 * rnd(seed)])
            .collect();
        let mut stages = vec![[0.0; 10]; k + 1];
        let mut dense = vec![0.0; k * k];
        for (lead, st) in stages.iter_mut().enumerate() {
            for _ in 0..2 {
                let beta = [rnd(seed), rnd(seed), rnd(seed)];
                let gamma = if lead < k { rnd(seed) } else { 0.0 };
                let w = 10f64.powf(spread * rnd(seed));
                for (s, o) in st.iter_mut().zip(outer(&beta)) {
                    *s += w * o;
                }
                for c in 0..3 {
                    st[6 + c] += w * gamma * beta[c];
                }
                st[9] += w * gamma * gamma;
                let mut g = vec![0.0; k];
                for (i, gi) in g.iter_mut().enumerate().take(lead) {
                    *gi = dot3(&beta, &phi[i]);
                }
                if lead < k {
                    g[lead] = gamma;
                }
                for i in 0..k {
                    for j in 0..k {
                        dense[i * k + j] += w * g[i] * g[j];
                    }
                }
            }
        }
        let extra: Vec<f64> = (0..k).map(|_| 10f64.powf(spread * rnd(seed))).collect();
        for i in 0..k {
            dense[i * k + i] += extra[i];
        }
        Case {
            phi,
            stages,
            extra,
            dense,
        }
    }

    /// The Riccati factor solves as the dense Cholesky of the same matrix does, also with
    /// weights over 16 orders of magnitude, and its check accepts it; its `H u` is the dense
    /// product.
    #[test]
    fn riccati_factor_solves_as_the_dense_cholesky() {
        let mut seed = 3;
        for (k, spread) in [(1, 0.0), (4, 0.0), (20, 4.0), (60, 8.0), (150, 8.0)] {
            let c = random(k, spread, &mut seed);
            let mut f = RiccatiFactor::default();
            assert!(
                f.factor(&c.phi, &c.stages, &c.extra),
                "k {k}: check refused"
            );
            let u: Vec<f64> = (0..k).map(|_| rnd(&mut seed)).collect();
            let mut hu = vec![0.0; k];
            f.times((&c.stages, &c.extra), &u, &mut hu);
            for i in 0..k {
                let want: f64 = (0..k).map(|j| c.dense[i * k + j] * u[j]).sum();
                let size: f64 = (0..k).map(|j| (c.dense[i * k + j] * u[j]).abs()).sum();
                assert!((hu[i] - want).abs() <= 1e-12 * size, "k {k}: H u entry {i}");
            }
            // both solve H x = u with a componentwise backward error of rounding size
            // (|H x̂ − u|_i against Σ_j |H_ij x̂_j| + |u_i|), the dense Cholesky's and ours
            let mut l = c.dense.clone();
            assert!(cholesky(&mut l, k));
            let (mut x1, mut x2) = (u.clone(), u.clone());
            f.solve_factor(&mut x1);
            f.solve_factor_t(&mut x1);
            cholesky_solve(&l, k, &mut x2);
            let backward_error = |x: &[f64]| {
                (0..k)
                    .map(|i| {
                        let row = &c.dense[i * k..(i + 1) * k];
                        let hx: f64 = row.iter().zip(x).map(|(h, v)| h * v).sum();
                        let size: f64 = row.iter().zip(x).map(|(h, v)| (h * v).abs()).sum();
                        (hx - u[i]).abs() / (size + u[i].abs())
                    })
                    .fold(0.0, f64::max)
            };
            let (ours, dense) = (backward_error(&x1), backward_error(&x2));
            assert!(
                ours <= 1e-12,
                "k {k}: backward error {ours:e} (dense Cholesky {dense:e})"
            );
            assert!(dense <= 1e-12, "k {k}: the dense Cholesky's {dense:e}");
        }
    }

    /// The many-column solves equal the one-column ones, column by column.
    #[test]
    fn column_sweeps_equal_single_solves() {
        let mut seed = 9;
        let k = 17;
        let c = random(k, 3.0, &mut seed);
        let mut f = RiccatiFactor::default();
        assert!(f.factor(&c.phi, &c.stages, &c.extra));
        let b: Vec<f64> = (0..8 * k).map(|_| rnd(&mut seed)).collect();
        let mut many = b.clone();
        f.solve_factor_cols(&mut many);
        for (col, got) in b.chunks(k).zip(many.chunks(k)) {
            let mut one = col.to_vec();
            f.solve_factor(&mut one);
            assert_eq!(one, got);
        }
        let mut rows = b[..5 * k].to_vec();
        f.solve_factor_t_rows5(&mut rows);
        for col in 0..5 {
            let mut one: Vec<f64> = (0..k).map(|i| b[i * 5 + col]).collect();
            f.solve_factor_t(&mut one);
            let got: Vec<f64> = (0..k).map(|i| rows[i * 5 + col]).collect();
            assert_eq!(one, got);
        }
    }

    /// A matrix that is not positive definite is refused (a non-positive pivot).
    #[test]
    fn an_indefinite_matrix_is_refused() {
        let mut seed = 5;
        let mut c = random(8, 0.0, &mut seed);
        c.extra[5] = -1e3;
        assert!(!RiccatiFactor::default().factor(&c.phi, &c.stages, &c.extra));
    }
}
