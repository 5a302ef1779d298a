//! The Newton step's linear system, solved block by block.
//!
//! With the slacks and bound multipliers eliminated (`ipm.rs`), the step solves
//!
//! ```text
//! [ H    J_cᵀ ] [Δx ]   [ −g ]       H = W + Σ_x + J_dᵀ Σ_d J_d
//! [ J_c  −δ_c ] [Δy_c] = [ −c ]
//! ```
//!
//! (`W` the Lagrangian's curvature, `Σ` the barrier weights, `d` the limit rows, `c` the end
//! conditions). Every row belongs to one block (one joint over one segment), so in the ordering
//! *block interiors first* the matrix is block diagonal with a border: a block's interior is its
//! jerks and its three end-condition multipliers, its border the segment's duration `ĥ_s` and
//! the joint's via states at both ends. Eliminating a block's interior — a dense Cholesky of its
//! jerk Hessian `H_uu` (positive definite: every jerk has barrier terms) and of the 3 × 3 Schur
//! complement `C_u H_uu⁻¹ C_uᵀ + δ_c I` — leaves a 5 × 5 contribution on its border. Summed, the
//! border's system over `(ĥ_0, z_1, ĥ_1, z_2, …)` is banded with half-bandwidth `2N + 2` and is
//! positive definite exactly when the whole matrix has the inertia of a local minimiser (its
//! other pivots have the right signs by construction), so a failed banded Cholesky is the
//! inertia test: the duration diagonal is then regularised (the curvature `W` only couples
//! `ĥ_s` with the block's variables; every other direction is barrier-positive).
//! The jerk Hessian `H_uu` is factored by a Riccati sweep over the block's knot states
//! (`riccati.rs`, `O(K)`; the dense Cholesky when that fails its check), in reverse order.
//! Cost per block: `O(K² + rows)` to form its Hessian (the rows' separable form,
//! `separable.rs`), `O(K)` to factor and solve; linear in the via points.

use super::dense::{cholesky, cholesky_solve, forward};
use super::riccati::{RiccatiFactor, StageTerms};
use super::transcription::{A0, U0, V0};

/// Border of a block, as local indices: `v0, a0, v1, a1, ĥ` (for `K` pieces, `L = K + 4`).
pub(super) fn border(k: usize) -> [usize; 5] {
    [V0, A0, k + 2, k + 3, k + 4]
}

/// The dot product `aᵀb`.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
}

/// Dual regularisation of the end conditions, relative to the largest diagonal entry of their
/// 3 × 3 Schur complement `C_u H_uu⁻¹ C_uᵀ` (which becomes tiny and rounding-dominated when
/// every jerk sits at a bound, `H_uu ~ 1/μ`); raised a hundredfold per failed factorisation.
const DELTA_C: f64 = 1e-13;
/// Attempts at the dual regularisation before the block is reported as failed.
const DELTA_C_TRIES: usize = 4;

/// A factor `F` of a block's jerk Hessian, `H_uu = F Fᵀ`: the Riccati sweep's (`riccati.rs`,
/// `O(K)`, `F` upper triangular) when the stage terms are given and it passes its check, else
/// the dense Cholesky factor (`F = L` lower triangular).
#[derive(Clone, Debug, Default)]
struct JerkFactor {
    k: usize,
    /// the dense factor (k × k), when `use_riccati` is false
    luu: Vec<f64>,
    riccati: RiccatiFactor,
    use_riccati: bool,
    /// the shift of the diagonal used (zero unless the dense Cholesky failed)
    delta_u: f64,
}

impl JerkFactor {
    /// Factor the jerk block of the local Hessian `h` (`(k+5)²`, row-major); `false` if even
    /// the shifted dense Cholesky fails.
    fn factor(&mut self, k: usize, h: &[f64], stages: Option<Stages>) -> bool {
        self.k = k;
        self.delta_u = 0.0;
        self.use_riccati =
            stages.is_some_and(|(phi, st, extra)| self.riccati.factor(phi, st, extra));
        self.use_riccati || self.factor_dense(h)
    }

    /// The dense Cholesky factor into `luu`, the diagonal shifted until it succeeds (at most
    /// [`DELTA_C_TRIES`] times).
    fn factor_dense(&mut self, h: &[f64]) -> bool {
        let k = self.k;
        let n = k + 5;
        self.luu.resize(k * k, 0.0);
        let maxdiag = (0..k)
            .map(|i| h[(U0 + i) * n + U0 + i])
            .fold(f64::MIN_POSITIVE, f64::max);
        let mut delta = 0.0;
        for _ in 0..=DELTA_C_TRIES {
            for i in 0..k {
                for j in 0..k {
                    self.luu[i * k + j] = h[(U0 + i) * n + U0 + j];
                }
                self.luu[i * k + i] += delta;
            }
            if cholesky(&mut self.luu, k) {
                self.delta_u = delta;
                return true;
            }
            // positive definite in exact arithmetic (barrier terms on every jerk): a failure is
            // the rounding of large rank-one terms; a relative diagonal shift restores it
            delta = if delta == 0.0 {
                DELTA_C * maxdiag
            } else {
                delta * 100.0
            };
        }
        false
    }

    /// `F Y = B` in place for the columns of `b`, each of length `k`, one after another.
    fn solve_factor_cols(&self, b: &mut [f64]) {
        if self.use_riccati {
            self.riccati.solve_factor_cols(b);
        } else {
            b.chunks_mut(self.k.max(1))
                .for_each(|col| forward(&self.luu, self.k, col));
        }
    }

    /// `Fᵀ X = T` in place for the five columns of the row-major `k × 5` matrix `x`.
    fn solve_factor_t_5(&self, x: &mut [f64]) {
        let k = self.k;
        if self.use_riccati {
            self.riccati.solve_factor_t_rows5(x);
            return;
        }
        // each strided entry of L loaded once, the five sums independent (one column at a
        // time was latency-bound)
        for i in (0..k).rev() {
            let mut s: [f64; 5] = std::array::from_fn(|b| x[i * 5 + b]);
            for m in i + 1..k {
                let l = self.luu[m * k + i];
                for b in 0..5 {
                    s[b] -= l * x[m * 5 + b];
                }
            }
            let d = self.luu[i * k + i];
            for b in 0..5 {
                x[i * 5 + b] = s[b] / d;
            }
        }
    }

    /// `H_uu x = b` in place.
    fn solve(&self, b: &mut [f64]) {
        if self.use_riccati {
            self.riccati.solve_factor(b);
            self.riccati.solve_factor_t(b);
        } else {
            cholesky_solve(&self.luu, self.k, b);
        }
    }
}

/// A jerk Hessian as the Riccati sweep takes it (`riccati.rs`): the pieces' `φ`, the lead
/// knots' stage terms and the jerks' own diagonal weights.
pub(super) type Stages<'a> = (&'a [[f64; 3]], &'a [StageTerms], &'a [f64]);

/// A block's factored interior and its coupling to the border.
#[derive(Clone, Debug, Default)]
pub(super) struct BlockFactor {
    k: usize,
    /// the factor of `H_uu`
    jerks: JerkFactor,
    /// `C_u` (3 × k)
    cu: Vec<f64>,
    /// Cholesky factor of `C_u H_uu⁻¹ C_uᵀ + δ_c I`
    ls: [f64; 9],
    /// `L⁻¹ C_uᵀ` (3 columns of length k) and `L⁻¹ H_ub` (5 columns)
    z: Vec<f64>,
    y: Vec<f64>,
    /// `X = M_ii⁻¹ M_ib`, (k + 3) × 5 row-major
    x: Vec<f64>,
    /// scratch of length k
    tmp: Vec<f64>,
    /// the dual regularisation used
    delta_c: f64,
}

impl BlockFactor {
    /// Factor the block whose full local Hessian is `h` (`(L+1)²`, row-major over the local
    /// variables and `ĥ`) and end-condition gradients `cg` (`3 × (L+1)`); write the border's
    /// Schur complement (5 × 5) into `schur`. `false` if `H_uu` is not definite (cannot happen
    /// with barrier terms on every jerk; a numerical failure).
    ///
    /// With L Lᵀ = H_uu (L the `JerkFactor`'s F, upper triangular for the Riccati sweep's),
    /// Z = L⁻¹ C_uᵀ, Y = L⁻¹ H_ub, S = ZᵀZ + δ_c I, E = ZᵀY − C_b:
    ///   X = M_ii⁻¹ [H_ub; C_b] = [L⁻ᵀ (Y − Z S⁻¹ E); S⁻¹ E],
    ///   Schur = H_bb − [H_ub; C_b]ᵀ X = H_bb − YᵀY + Eᵀ S⁻¹ E
    /// (forward substitutions for all eight columns, backward ones for the five of X).
    /// `stages`: the jerk Hessian's, for an `O(K)` factor (`riccati.rs`).
    pub fn factor(
        &mut self,
        k: usize,
        h: &[f64],
        cg: &[f64],
        schur: &mut [f64; 25],
        stages: Option<Stages>,
    ) -> bool {
        self.k = k;
        if !self.jerks.factor(k, h, stages) {
            return false;
        }
        let s = self.end_condition_columns(k, cg);
        if !self.factor_end_conditions(&s) {
            return false;
        }
        self.border_columns(k, h);
        let w = self.border_schur(k, h, cg, schur);
        self.interior_columns(k, &w);
        true
    }

    /// `C_u` and `Z = L⁻¹ C_uᵀ` (the end conditions' jerk gradients, 3 columns); returns
    /// `ZᵀZ = C_u H_uu⁻¹ C_uᵀ` (3 × 3).
    fn end_condition_columns(&mut self, k: usize, cg: &[f64]) -> [f64; 9] {
        let n = k + 5;
        self.cu.resize(3 * k, 0.0);
        self.z.resize(3 * k, 0.0);
        for e in 0..3 {
            for i in 0..k {
                self.cu[e * k + i] = cg[e * n + U0 + i];
            }
        }
        self.z.copy_from_slice(&self.cu);
        self.jerks.solve_factor_cols(&mut self.z);
        let mut s = [0.0; 9];
        for e in 0..3 {
            for f in 0..=e {
                let v = dot(&self.z[e * k..(e + 1) * k], &self.z[f * k..(f + 1) * k]);
                s[e * 3 + f] = v;
                s[f * 3 + e] = v;
            }
        }
        s
    }

    /// The Cholesky factor of `S = ZᵀZ + δ_c I` into `ls`, `δ_c` raised until it succeeds
    /// (at most [`DELTA_C_TRIES`] times); `false` if it never does.
    fn factor_end_conditions(&mut self, s: &[f64; 9]) -> bool {
        let scale = s[0].max(s[4]).max(s[8]).max(f64::MIN_POSITIVE);
        let mut delta = DELTA_C * scale;
        for _ in 0..DELTA_C_TRIES {
            let mut sd = *s;
            for e in 0..3 {
                sd[e * 3 + e] += delta;
            }
            if cholesky(&mut sd, 3) {
                self.ls = sd;
                self.delta_c = delta;
                return true;
            }
            delta *= 100.0;
        }
        false
    }

    /// `Y = L⁻¹ H_ub`, column by column (5 columns of length k, one per border variable).
    fn border_columns(&mut self, k: usize, h: &[f64]) {
        let n = k + 5;
        self.y.resize(5 * k, 0.0);
        for (b, &lb) in border(k).iter().enumerate() {
            let col = &mut self.y[b * k..(b + 1) * k];
            for i in 0..k {
                col[i] = h[(U0 + i) * n + lb];
            }
        }
        self.jerks.solve_factor_cols(&mut self.y);
    }

    /// The border's Schur complement `H_bb − YᵀY + Eᵀ S⁻¹ E` into `schur`, with
    /// `E = ZᵀY − C_b`; returns `W = S⁻¹ E` (3 × 5).
    fn border_schur(
        &self,
        k: usize,
        h: &[f64],
        cg: &[f64],
        schur: &mut [f64; 25],
    ) -> [[f64; 5]; 3] {
        let n = k + 5;
        let bd = border(k);
        let mut e_m = [[0.0; 5]; 3];
        let mut w = [[0.0; 5]; 3];
        for b in 0..5 {
            let yb = &self.y[b * k..(b + 1) * k];
            let mut col = [0.0; 3];
            for e in 0..3 {
                col[e] = dot(&self.z[e * k..(e + 1) * k], yb) - cg[e * n + bd[b]];
                e_m[e][b] = col[e];
            }
            cholesky_solve(&self.ls, 3, &mut col);
            for e in 0..3 {
                w[e][b] = col[e];
            }
        }
        for b in 0..5 {
            for a in 0..=b {
                let v = h[bd[a] * n + bd[b]]
                    - dot(&self.y[a * k..(a + 1) * k], &self.y[b * k..(b + 1) * k])
                    + (0..3).map(|e| e_m[e][a] * w[e][b]).sum::<f64>();
                schur[a * 5 + b] = v;
                schur[b * 5 + a] = v;
            }
        }
        w
    }

    /// `X = M_ii⁻¹ M_ib` (what the back substitution needs): bottom rows `W = S⁻¹ E`, top
    /// rows `L⁻ᵀ (Y − Z W)`.
    fn interior_columns(&mut self, k: usize, w: &[[f64; 5]; 3]) {
        self.x.resize((k + 3) * 5, 0.0);
        for i in 0..k {
            for b in 0..5 {
                let zw = (0..3).map(|e| self.z[e * k + i] * w[e][b]).sum::<f64>();
                self.x[i * 5 + b] = self.y[b * k + i] - zw;
            }
        }
        self.jerks.solve_factor_t_5(&mut self.x[..k * 5]);
        for e in 0..3 {
            self.x[(k + e) * 5..(k + e + 1) * 5].copy_from_slice(&w[e]);
        }
    }

    /// Solve `M_ii [x1; x2] = [r1; r2]` in place (`r` of length k + 3): `x1` the jerks' part,
    /// `x2` the end-condition multipliers'.
    pub fn solve_interior(&mut self, r: &mut [f64]) {
        let k = self.k;
        let (r1, r2) = r.split_at_mut(k);
        self.tmp.resize(k, 0.0);
        self.tmp.copy_from_slice(r1);
        self.jerks.solve(&mut self.tmp);
        let mut x2 = [0.0; 3];
        for e in 0..3 {
            x2[e] = (0..k)
                .map(|i| self.cu[e * k + i] * self.tmp[i])
                .sum::<f64>()
                - r2[e];
        }
        cholesky_solve(&self.ls, 3, &mut x2);
        for i in 0..k {
            r1[i] -= (0..3).map(|e| self.cu[e * k + i] * x2[e]).sum::<f64>();
        }
        self.jerks.solve(r1);
        r2.copy_from_slice(&x2);
    }

    /// `Xᵀ r = M_ibᵀ M_ii⁻¹ r`: the interior right-hand side `r` (before it is solved) carried
    /// to the border.
    pub fn xt(&self, r: &[f64]) -> [f64; 5] {
        let mut out = [0.0; 5];
        for (i, ri) in r.iter().enumerate() {
            for (b, o) in out.iter_mut().enumerate() {
                *o += self.x[i * 5 + b] * ri;
            }
        }
        out
    }

    /// `y − X Δb` in place: the interior step from its solved right-hand side `y` and the
    /// border step `db`.
    pub fn back(&self, y: &mut [f64], db: &[f64; 5]) {
        for (i, yi) in y.iter_mut().enumerate() {
            *yi -= (0..5).map(|b| self.x[i * 5 + b] * db[b]).sum::<f64>();
        }
    }

    /// The lower triangle of the block's whole system `[[H, Cᵀ], [C, −δ_c I]]` as the factor
    /// solved it (with its regularisations), for `h`, `cg` as given to [`Self::factor`]: `push`
    /// gets `(row, column, value)` over the local indices (the `L + 1` variables, then the 3
    /// end-condition multipliers at `L + 1 …`). What the block elimination solves, assembled
    /// for a general sparse solver (`ipm.rs`'s `Solver::assemble`, the tests).
    pub fn kkt_entries(&self, h: &[f64], cg: &[f64], mut push: impl FnMut(usize, usize, f64)) {
        let n = self.k + 5;
        for i in 0..n {
            for j in 0..=i {
                let jerk_diagonal = i == j && (U0..U0 + self.k).contains(&i);
                let shift = if jerk_diagonal {
                    self.jerks.delta_u
                } else {
                    0.0
                };
                push(i, j, h[i * n + j] + shift);
            }
        }
        for e in 0..3 {
            for j in 0..n {
                push(n + e, j, cg[e * n + j]);
            }
            push(n + e, n + e, -self.delta_c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// The block elimination solves the bordered KKT system exactly: compare with a dense LU
    /// of the whole `[[H, Cᵀ], [C, −δ_c]]` on a random block.
    #[test]
    fn block_elimination_matches_a_dense_solve() {
        let k = 6;
        let n = k + 5;
        let mut s = 11u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let b = DMatrix::<f64>::from_fn(n, n, |_, _| rnd());
        let mut hm = &b * b.transpose();
        for i in 0..n {
            hm[(i, i)] += 0.5;
        }
        let cm = DMatrix::<f64>::from_fn(3, n, |_, _| rnd());
        let h: Vec<f64> = (0..n * n).map(|q| hm[(q / n, q % n)]).collect();
        let cg: Vec<f64> = (0..3 * n).map(|q| cm[(q / n, q % n)]).collect();
        let mut f = BlockFactor::default();
        let mut schur = [0.0; 25];
        assert!(f.factor(k, &h, &cg, &mut schur, None));
        // full system in the order: all n local vars, then 3 multipliers (what the sparse
        // comparison of `ipm.rs` assembles, block by block)
        let mut full = DMatrix::<f64>::zeros(n + 3, n + 3);
        f.kkt_entries(&h, &cg, |i, j, v| {
            full[(i, j)] += v;
            if i != j {
                full[(j, i)] += v;
            }
        });
        assert_eq!(full.view((0, 0), (n, n)), hm.view((0, 0), (n, n)));
        assert_eq!(full.view((n, 0), (3, n)), cm);
        let rhs = DVector::<f64>::from_fn(n + 3, |_, _| rnd());
        let want = full.clone().lu().solve(&rhs).unwrap();
        // structured: interior rhs, reduced border solve (dense 5 × 5 here), back-substitution
        let bd = border(k);
        let mut ri: Vec<f64> = (0..k)
            .map(|i| rhs[U0 + i])
            .chain((0..3).map(|e| rhs[n + e]))
            .collect();
        let xt = f.xt(&ri);
        f.solve_interior(&mut ri);
        let sm = DMatrix::<f64>::from_fn(5, 5, |a, b| schur[a * 5 + b]);
        let rb = DVector::<f64>::from_fn(5, |a, _| rhs[bd[a]] - xt[a]);
        let db = sm.lu().solve(&rb).unwrap();
        let db: [f64; 5] = std::array::from_fn(|a| db[a]);
        f.back(&mut ri, &db);
        for a in 0..5 {
            assert!((db[a] - want[bd[a]]).abs() < 1e-9, "border {a}");
        }
        for i in 0..k {
            assert!((ri[i] - want[U0 + i]).abs() < 1e-9, "jerk {i}");
        }
        for e in 0..3 {
            assert!((ri[k + e] - want[n + e]).abs() < 1e-9, "multiplier {e}");
        }
    }
}
