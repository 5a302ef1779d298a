//! Structured primal–dual interior point for the margin LPs of the LP design
//! (`constrained/lp_formulation.rs`).
//!
//! The LP `min cᵀx  s.t.  E x = d,  G x + s = h,  s ≥ 0` of one joint is a discrete-time optimal
//! control problem: knot states `(p, v, a)`, one jerk per sub-piece, equality transitions from
//! knot to knot, inequality rows that each touch one piece (its two knots and its jerk), plus
//! the one margin variable `μ` that appears in every limit row. A general sparse solver
//! (clarabel) orders and factors the whole KKT matrix with AMD and a general sparse LDLᵀ on
//! every solve; here the variables and the transition multipliers are ordered stage by stage,
//! so the reduced Newton matrix
//!
//! ```text
//! [ GᵀDG + δI    Eᵀ  ]        D = Z S⁻¹
//! [ E           −δI  ]
//! ```
//!
//! is a **band** (half-width 4 without velocity hull rows, 7 with) with one dense border row and
//! column (`μ`), factored by a banded LDLᵀ with the border last (a bordered solve: the `μ` pivot
//! is the Schur complement), O(pieces) per iteration. The matrix is quasi-definite after the
//! static regularisation `δ` (as in clarabel: Goulart & Chen 2024, "Clarabel: an interior-point
//! solver for conic programs with quadratic objectives", §5), so the LDLᵀ exists in any order
//! (Vanderbei 1995, "Symmetric quasidefinite matrices", SIAM J. Optim. 5) and no pivoting is
//! needed; `δ`'s error in a Newton direction is left to the next iteration, whose residuals are
//! computed exactly. The iteration is Mehrotra's
//! predictor–corrector (Mehrotra 1992, "On the implementation of a primal-dual interior point
//! method", SIAM J. Optim. 2; Nocedal & Wright, *Numerical Optimization*, 2nd ed., Alg. 14.3)
//! from the least-squares starting point of Vandenberghe's CVXOPT (the same one clarabel uses
//! with `P = 0`). Single-entry equality rows fix a variable: it leaves the Newton system.
//!
//! There is no infeasibility certificate: an LP that does not converge returns `None` and the
//! caller falls back to clarabel (which does detect infeasibility).

/// A linear program `min cᵀx  s.t.  rows[0..n_eq]·x = b,  rows[n_eq..]·x ≤ b`, by rows.
pub(super) struct RowLp {
    pub nvar: usize,
    pub n_eq: usize,
    /// per row, its entries (column, value), each column at most once
    pub rows: Vec<Vec<(usize, f64)>>,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
}

/// Primal solution and duals of a [`RowLp`].
pub(super) struct IpmSolution {
    pub x: Vec<f64>,
    /// duals of every row in clarabel's convention: `c + Aᵀz = 0`, `z ≥ 0` on the inequalities
    pub z: Vec<f64>,
    /// interior-point iterations
    #[allow(dead_code)]
    pub iters: usize,
}

/// Diagnostics (printed by the LP design under `OCQS_LP_TRACE`): LPs solved, interior-point
/// iterations, LPs that did not converge (solved again by clarabel).
pub(super) static STATS: [std::sync::atomic::AtomicUsize; 3] = [
    std::sync::atomic::AtomicUsize::new(0),
    std::sync::atomic::AtomicUsize::new(0),
    std::sync::atomic::AtomicUsize::new(0),
];

/// Stopping tolerance (relative primal and dual residuals, relative complementarity gap).
const TOL: f64 = 1e-9;
/// Iteration limit: a well-posed margin LP converges in 10–20 iterations.
const MAX_ITER: usize = 80;
/// Fraction of the step to the boundary of the cone.
const STEP_FRAC: f64 = 0.99;
/// Static regularisation of the quasi-definite Newton matrix (clarabel's default 1e-8).
const STATIC_REG: f64 = 1e-8;
/// Dynamic regularisation: a pivot of the wrong sign or below `DYN_EPS` becomes `±DYN_DELTA`
/// (clarabel's defaults).
const DYN_EPS: f64 = 1e-13;
const DYN_DELTA: f64 = 2e-7;

/// The banded-plus-border symmetric Newton matrix and its LDLᵀ factor. Unknowns `0..nb` form
/// the band (half-width `bw`), unknown `nb` is the border (`μ`).
struct BandKkt {
    nb: usize,
    bw: usize,
    /// expected pivot sign of every unknown (+1 primal, −1 multiplier), border last
    sign: Vec<f64>,
    /// constant part (E, Eᵀ): lower band, row-major, `(i, j)` at `i·(bw+1) + j + bw − i`
    base: Vec<f64>,
    base_border: Vec<f64>,
    /// current unregularised matrix (band, border row incl. the corner at index nb)
    a: Vec<f64>,
    border: Vec<f64>,
    /// factor: unit lower band and border row, diagonal
    l: Vec<f64>,
    lb: Vec<f64>,
    d: Vec<f64>,
}

impl BandKkt {
    fn at(&self, i: usize, j: usize) -> usize {
        i * (self.bw + 1) + j + self.bw - i
    }

    /// `a = base + GᵀDG` with the row weights `w` (the products of `G`'s entries per row are
    /// precomputed in `sc`: they do not change between iterations).
    fn assemble(&mut self, sc: &Rows, w: &[f64]) {
        self.a.copy_from_slice(&self.base);
        self.border.copy_from_slice(&self.base_border);
        let na = self.a.len();
        for (r, &wr) in w.iter().enumerate() {
            for k in sc.ptr[r]..sc.ptr[r + 1] {
                let (t, v) = (sc.col[k], wr * sc.val[k]);
                if t < na {
                    self.a[t] += v;
                } else {
                    self.border[t - na] += v;
                }
            }
        }
    }

    /// The entries of `g gᵀ` (lower triangle) for every row `g` of `gm`, as targets in `a`
    /// (`a.len() + j` for the border row's entry j) and products.
    fn scatter(&self, gm: &Rows) -> Rows {
        let nb = self.nb;
        let mut sc = Rows {
            ptr: vec![0],
            col: Vec::new(),
            val: Vec::new(),
        };
        for r in 0..gm.len() {
            let row: Vec<(usize, f64)> = gm.row(r).collect();
            for (ia, &(sa, va)) in row.iter().enumerate() {
                for &(sb, vb) in &row[..=ia] {
                    let (i, j) = if sa >= sb { (sa, sb) } else { (sb, sa) };
                    sc.col.push(if i == nb {
                        self.a.len() + j
                    } else {
                        self.at(i, j)
                    });
                    sc.val.push(va * vb);
                }
            }
            sc.ptr.push(sc.col.len());
        }
        sc
    }

    /// LDLᵀ of `a + δ·sign` (banded, border last), with dynamic regularisation of bad pivots.
    fn factor(&mut self) {
        let (nb, bw) = (self.nb, self.bw);
        let w = bw + 1;
        self.l.copy_from_slice(&self.a);
        self.lb.copy_from_slice(&self.border);
        let mut wk = vec![0.0; w];
        for i in 0..nb {
            let j0 = i.saturating_sub(bw);
            // row i of L (left-looking): L(i,j) = (A(i,j) − Σ_k L(i,k) d_k L(j,k)) / d_j
            for j in j0..i {
                let mut s = self.l[i * w + j + bw - i];
                for k in j0..j {
                    s -= wk[k - j0] * self.l[j * w + k + bw - j];
                }
                wk[j - j0] = s; // L(i,j)·d_j
                self.l[i * w + j + bw - i] = s / self.d[j];
            }
            let mut di = self.l[i * w + bw] + STATIC_REG * self.sign[i];
            for k in j0..i {
                di -= wk[k - j0] * self.l[i * w + k + bw - i];
            }
            if !(di * self.sign[i] > DYN_EPS) {
                di = DYN_DELTA * self.sign[i];
            }
            self.d[i] = di;
        }
        // border row: L(μ,j) = (A(μ,j) − Σ_k L(μ,k) d_k L(j,k)) / d_j
        let mut dm = self.lb[nb] + STATIC_REG * self.sign[nb];
        for j in 0..nb {
            let j0 = j.saturating_sub(bw);
            let mut s = self.lb[j];
            for k in j0..j {
                s -= self.lb[k] * self.d[k] * self.l[j * w + k + bw - j];
            }
            let lj = s / self.d[j];
            self.lb[j] = lj;
            dm -= lj * s;
        }
        if !(dm * self.sign[nb] > DYN_EPS) {
            dm = DYN_DELTA * self.sign[nb];
        }
        self.d[nb] = dm;
    }

    /// Solve with the factor in place (`r` has `nb + 1` entries, border last).
    fn solve_factor(&self, r: &mut [f64]) {
        let (nb, bw) = (self.nb, self.bw);
        let w = bw + 1;
        for i in 0..nb {
            let j0 = i.saturating_sub(bw);
            let mut s = r[i];
            for k in j0..i {
                s -= self.l[i * w + k + bw - i] * r[k];
            }
            r[i] = s;
        }
        let mut s = r[nb];
        for k in 0..nb {
            s -= self.lb[k] * r[k];
        }
        r[nb] = s;
        for (ri, di) in r.iter_mut().zip(&self.d) {
            *ri /= di;
        }
        let xm = r[nb];
        for i in (0..nb).rev() {
            let mut s = r[i] - self.lb[i] * xm;
            for k in i + 1..(i + w).min(nb) {
                s -= self.l[k * w + i + bw - k] * r[k];
            }
            r[i] = s;
        }
    }

    /// Solve `A v = r` by the regularised factor. No iterative refinement: the Newton direction
    /// need not be exact (every iteration recomputes the true residuals). On the PUMA LPs
    /// (tolerance 1e-9) refinement changed neither the iteration count nor the result while it
    /// doubled the time; at a tolerance of 1e-10 one or two refinement steps kept 2–3 % of the
    /// LPs from stalling (8 % without), but cost more than the tolerance is worth here.
    fn solve(&self, r: &[f64], v: &mut [f64]) {
        v.copy_from_slice(r);
        self.solve_factor(v);
    }
}

/// Where a variable or row lives in the Newton system.
#[derive(Clone, Copy, PartialEq)]
enum Unit {
    Var(usize),
    Row(usize),
}

/// A sparse matrix by rows over the Newton unknowns (compressed rows).
struct Rows {
    ptr: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl Rows {
    fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.ptr[i]..self.ptr[i + 1];
        self.col[r.clone()]
            .iter()
            .copied()
            .zip(self.val[r].iter().copied())
    }
    fn len(&self) -> usize {
        self.ptr.len() - 1
    }
    /// `out_i = row_i · u`
    fn mul(&self, u: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for k in self.ptr[i]..self.ptr[i + 1] {
                acc += self.val[k] * u[self.col[k]];
            }
            *o = acc;
        }
    }
    /// `out += Σ_i w_i row_i`
    fn mul_t_add(&self, w: &[f64], out: &mut [f64]) {
        for (i, wi) in w.iter().enumerate() {
            for k in self.ptr[i]..self.ptr[i + 1] {
                out[self.col[k]] += self.val[k] * wi;
            }
        }
    }
}

/// Solve `lp` by the banded interior point. `var_key[j]` and `row_key[r]` (equality rows) order
/// the unknowns of the Newton system (ties by index, variables first); `border` is the one
/// variable coupled to everything (kept out of the band). `None` if it did not converge.
pub(super) fn solve(
    lp: &RowLp,
    var_key: &[usize],
    row_key: &[usize],
    border: usize,
) -> Option<IpmSolution> {
    let (nvar, n_eq) = (lp.nvar, lp.n_eq);
    let nrow = lp.rows.len();
    let m = nrow - n_eq;
    // single-entry equality rows fix their variable
    let mut fixed: Vec<Option<f64>> = vec![None; nvar];
    let mut fix_row = vec![false; n_eq];
    for r in 0..n_eq {
        if let [(col, v)] = lp.rows[r][..] {
            if fixed[col].is_some() || col == border || v == 0.0 {
                return None;
            }
            fixed[col] = Some(lp.b[r] / v);
            fix_row[r] = true;
        }
    }
    let mut units: Vec<(usize, Unit)> = Vec::with_capacity(nvar + n_eq);
    for j in 0..nvar {
        if j != border && fixed[j].is_none() {
            units.push((var_key[j], Unit::Var(j)));
        }
    }
    for r in 0..n_eq {
        if !fix_row[r] {
            units.push((row_key[r], Unit::Row(r)));
        }
    }
    units.sort_by_key(|u| u.0);
    let nb = units.len();
    let nk = nb + 1;
    let mut vslot = vec![usize::MAX; nvar];
    let mut sign = vec![1.0; nk];
    vslot[border] = nb;
    let mut eq_rows = Vec::new(); // (row, slot of its multiplier)
    for (s, (_, u)) in units.iter().enumerate() {
        match *u {
            Unit::Var(j) => vslot[j] = s,
            Unit::Row(r) => {
                eq_rows.push((r, s));
                sign[s] = -1.0;
            }
        }
    }
    // rows over the Newton unknowns; the fixed variables' part goes to the right-hand side
    let compress = |rows: &mut dyn Iterator<Item = usize>| {
        let mut out = Rows {
            ptr: vec![0],
            col: Vec::new(),
            val: Vec::new(),
        };
        let mut rhs = Vec::new();
        for r in rows {
            let mut bi = lp.b[r];
            for &(c, v) in &lp.rows[r] {
                match fixed[c] {
                    Some(xc) => bi -= v * xc,
                    None => {
                        out.col.push(vslot[c]);
                        out.val.push(v);
                    }
                }
            }
            out.ptr.push(out.col.len());
            rhs.push(bi);
        }
        (out, rhs)
    };
    let (gm, h) = compress(&mut (n_eq..nrow));
    let (em, d) = compress(&mut eq_rows.iter().map(|e| e.0));
    let eslot: Vec<usize> = eq_rows.iter().map(|e| e.1).collect();
    let mut bw = 0;
    for (k, &rs) in eslot.iter().enumerate() {
        for (s, _) in em.row(k) {
            if s < nb {
                bw = bw.max(s.abs_diff(rs));
            }
        }
    }
    for i in 0..gm.len() {
        for (sa, _) in gm.row(i) {
            for (sb, _) in gm.row(i) {
                if sa < nb && sb < nb {
                    bw = bw.max(sa.abs_diff(sb));
                }
            }
        }
    }
    let w = bw + 1;
    let mut kkt = BandKkt {
        nb,
        bw,
        sign,
        base: vec![0.0; nb * w],
        base_border: vec![0.0; nk],
        a: vec![0.0; nb * w],
        border: vec![0.0; nk],
        l: vec![0.0; nb * w],
        lb: vec![0.0; nk],
        d: vec![0.0; nk],
    };
    for (k, &rs) in eslot.iter().enumerate() {
        for (s, v) in em.row(k) {
            if s == nb {
                kkt.base_border[rs] += v;
            } else {
                let (i, j) = if rs > s { (rs, s) } else { (s, rs) };
                let at = kkt.at(i, j);
                kkt.base[at] += v;
            }
        }
    }
    let sc = kkt.scatter(&gm);
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let hnorm = norm(&h).max(norm(&d));
    let cnorm = norm(&lp.c);
    // the objective over the unknowns (multiplier slots 0)
    let mut cs = vec![0.0; nk];
    for j in 0..nvar {
        if vslot[j] != usize::MAX {
            cs[vslot[j]] = lp.c[j];
        }
    }
    let is_row: Vec<bool> = kkt.sign.iter().map(|s| *s < 0.0).collect();

    // u: the free variables at their slots and the multipliers y at theirs
    let mut u = vec![0.0; nk];
    let mut s = vec![0.0; m];
    let mut z = vec![0.0; m];
    let mut g = vec![0.0; m];
    let mut rhs = vec![0.0; nk];
    let mut dv = vec![0.0; nk];
    let ne = em.len();
    let mut ry = vec![0.0; ne];
    let mut yv = vec![0.0; ne];

    // --- start (CVXOPT): least squares with D = I ---
    kkt.assemble(&sc, &vec![1.0; m]);
    kkt.factor();
    // primal: min ‖Gx − h‖ s.t. Ex = d
    rhs.iter_mut().for_each(|r| *r = 0.0);
    gm.mul_t_add(&h, &mut rhs);
    for (k, &rs) in eslot.iter().enumerate() {
        rhs[rs] = d[k];
    }
    kkt.solve(&rhs, &mut dv);
    for i in 0..nk {
        if !is_row[i] {
            u[i] = dv[i];
        }
    }
    gm.mul(&u, &mut g);
    for i in 0..m {
        s[i] = h[i] - g[i];
    }
    shift(&mut s);
    // dual: min ‖z‖ s.t. Gᵀz + Eᵀy + c = 0
    for i in 0..nk {
        rhs[i] = -cs[i];
    }
    kkt.solve(&rhs, &mut dv);
    gm.mul(&dv, &mut z);
    for i in 0..nk {
        if is_row[i] {
            u[i] = dv[i];
        }
    }
    shift(&mut z);

    let mut rx = vec![0.0; nk];
    let mut rz = vec![0.0; m];
    let mut dwt = vec![0.0; m];
    let mut t = vec![0.0; m];
    let mut gd = vec![0.0; m];
    let mut wt = vec![0.0; m];
    let (mut ds_a, mut dz_a) = (vec![0.0; m], vec![0.0; m]);
    let (mut ds, mut dz) = (vec![0.0; m], vec![0.0; m]);
    let mut rc = vec![0.0; m];
    let mut iters = 0;
    let mut converged = false;
    while iters < MAX_ITER {
        // residuals
        gm.mul(&u, &mut g);
        for i in 0..m {
            rz[i] = g[i] + s[i] - h[i];
        }
        em.mul(&u, &mut ry);
        for k in 0..ne {
            ry[k] -= d[k];
            yv[k] = u[eslot[k]];
        }
        rx.copy_from_slice(&cs);
        em.mul_t_add(&yv, &mut rx);
        gm.mul_t_add(&z, &mut rx);
        for &rs in &eslot {
            rx[rs] = 0.0;
        }
        let gap: f64 = s.iter().zip(&z).map(|(a, b)| a * b).sum();
        let pobj: f64 = cs
            .iter()
            .zip(&u)
            .zip(&is_row)
            .filter(|(_, r)| !**r)
            .map(|((a, b), _)| a * b)
            .sum();
        let pres = norm(&rz).max(norm(&ry));
        let dres = norm(&rx);
        if !(pres.is_finite() && dres.is_finite() && gap.is_finite()) {
            return None;
        }
        if pres <= TOL * (1.0 + hnorm)
            && dres <= TOL * (1.0 + cnorm)
            && gap <= TOL * (1.0 + pobj.abs())
        {
            converged = true;
            break;
        }

        iters += 1;
        let mu = gap / m as f64;
        for i in 0..m {
            dwt[i] = z[i] / s[i];
        }
        kkt.assemble(&sc, &dwt);
        kkt.factor();
        // one Newton solve for a complementarity target rc (z∘ds + s∘dz = rc):
        // [H Eᵀ; E 0] [dx; dy] = [−r_x − GᵀD t; −r_y] with t = r_z + rc/z, then
        // dz = D (G dx + t), ds = −r_z − G dx
        let mut newton = |rc: &[f64], dv: &mut [f64], ds: &mut [f64], dz: &mut [f64]| {
            for i in 0..m {
                t[i] = rz[i] + rc[i] / z[i];
                wt[i] = -dwt[i] * t[i];
            }
            for (r, rr) in rhs.iter_mut().zip(&rx) {
                *r = -rr;
            }
            gm.mul_t_add(&wt, &mut rhs);
            for (k, &rs) in eslot.iter().enumerate() {
                rhs[rs] = -ry[k];
            }
            kkt.solve(&rhs, dv);
            gm.mul(dv, &mut gd);
            for i in 0..m {
                dz[i] = dwt[i] * (gd[i] + t[i]);
                ds[i] = -rz[i] - gd[i];
            }
        };
        // predictor (affine scaling)
        for i in 0..m {
            rc[i] = -s[i] * z[i];
        }
        newton(&rc, &mut dv, &mut ds_a, &mut dz_a);
        let a_aff = step(&s, &ds_a).min(step(&z, &dz_a)).min(1.0);
        let mu_aff: f64 = (0..m)
            .map(|i| (s[i] + a_aff * ds_a[i]) * (z[i] + a_aff * dz_a[i]))
            .sum::<f64>()
            / m as f64;
        let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
        // corrector (Mehrotra): centring plus the second-order term
        for i in 0..m {
            rc[i] = -s[i] * z[i] - ds_a[i] * dz_a[i] + sigma * mu;
        }
        newton(&rc, &mut dv, &mut ds, &mut dz);
        // separate primal and dual step lengths (Nocedal & Wright, (14.34)): 8 % fewer
        // iterations than a common one on the PUMA LPs
        let ap = (STEP_FRAC * step(&s, &ds)).min(1.0);
        let ad = (STEP_FRAC * step(&z, &dz)).min(1.0);
        for i in 0..nk {
            u[i] += if is_row[i] { ad } else { ap } * dv[i];
        }
        for i in 0..m {
            s[i] += ap * ds[i];
            z[i] += ad * dz[i];
        }
    }
    STATS[0].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    STATS[1].fetch_add(iters, std::sync::atomic::Ordering::Relaxed);
    if !converged {
        STATS[2].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        return None;
    }
    // back to the LP's variables and rows; a fixing row's dual from stationarity in its variable
    let mut x = vec![0.0; nvar];
    for j in 0..nvar {
        x[j] = match fixed[j] {
            Some(v) => v,
            None => u[vslot[j]],
        };
    }
    let mut zall = vec![0.0; nrow];
    for &(r, rs) in &eq_rows {
        zall[r] = u[rs];
    }
    zall[n_eq..].copy_from_slice(&z);
    let mut col_sum = vec![0.0; nvar];
    for (r, row) in lp.rows.iter().enumerate() {
        if r < n_eq && fix_row[r] {
            continue;
        }
        for &(c, v) in row {
            col_sum[c] += v * zall[r];
        }
    }
    for r in 0..n_eq {
        if fix_row[r] {
            let (c, v) = lp.rows[r][0];
            zall[r] = -(lp.c[c] + col_sum[c]) / v;
        }
    }
    Some(IpmSolution { x, z: zall, iters })
}

/// CVXOPT's shift into the cone: `v + (1 + α)` with `α = −min v` when `α ≥ 0`.
fn shift(v: &mut [f64]) {
    let a = -v.iter().fold(f64::INFINITY, |m, x| m.min(*x));
    if a >= -1e-8 {
        v.iter_mut().for_each(|x| *x += 1.0 + a);
    }
}

/// Largest `α ≤ ∞` with `v + α·dv ≥ 0`.
fn step(v: &[f64], dv: &[f64]) -> f64 {
    let mut a = f64::INFINITY;
    for (x, d) in v.iter().zip(dv) {
        if *d < 0.0 {
            a = a.min(-x / d);
        }
    }
    a
}
