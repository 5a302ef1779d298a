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
    let red = Reduced::new(lp, var_key, row_key, border)?;
    let kkt = BandKkt::new(&red);
    let mut ipm = Ipm::new(lp, &red, kkt);
    ipm.start();
    let (converged, iters) = ipm.run()?;
    STATS[0].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    STATS[1].fetch_add(iters, std::sync::atomic::Ordering::Relaxed);
    if !converged {
        STATS[2].fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        return None;
    }
    Some(red.solution(lp, &ipm.u, &ipm.z, iters))
}

/// The LP over the unknowns of the Newton system: the variables fixed by single-entry equality
/// rows substituted out, the other variables and the equality rows' multipliers ordered by their
/// keys (the band), the border variable last.
struct Reduced {
    /// The value of every variable a fixing row fixes.
    fixed: Vec<Option<f64>>,
    /// Whether each equality row is a fixing row (it leaves the Newton system).
    fix_row: Vec<bool>,
    /// Each free variable's slot among the unknowns (`usize::MAX` when fixed; the border `nb`).
    vslot: Vec<usize>,
    /// Every other equality row and the slot of its multiplier, in slot order.
    eq_rows: Vec<(usize, usize)>,
    /// The multiplier slots of `eq_rows` alone.
    eslot: Vec<usize>,
    /// Unknowns in the band (the border is unknown `nb`).
    nb: usize,
    /// Expected pivot sign of every unknown: +1 a variable, −1 a multiplier.
    sign: Vec<f64>,
    /// The inequality rows `G` over the unknowns and their right-hand side `h`.
    gm: Rows,
    h: Vec<f64>,
    /// The remaining equality rows `E` over the unknowns and their right-hand side `d`.
    em: Rows,
    d: Vec<f64>,
    /// The objective over the unknowns (0 at the multiplier slots).
    cs: Vec<f64>,
}

impl Reduced {
    /// `None` when a fixing row is degenerate (a zero entry, a variable fixed twice, or the
    /// border fixed): the caller falls back to clarabel.
    fn new(lp: &RowLp, var_key: &[usize], row_key: &[usize], border: usize) -> Option<Reduced> {
        let (nvar, n_eq) = (lp.nvar, lp.n_eq);
        let nrow = lp.rows.len();
        let (fixed, fix_row) = fixing_rows(lp, border)?;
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
        let mut eq_rows = Vec::new();
        for (s, (_, u)) in units.iter().enumerate() {
            match *u {
                Unit::Var(j) => vslot[j] = s,
                Unit::Row(r) => {
                    eq_rows.push((r, s));
                    sign[s] = -1.0;
                }
            }
        }
        let (gm, h) = compress(lp, &fixed, &vslot, &mut (n_eq..nrow));
        let (em, d) = compress(lp, &fixed, &vslot, &mut eq_rows.iter().map(|e| e.0));
        let eslot: Vec<usize> = eq_rows.iter().map(|e| e.1).collect();
        let mut cs = vec![0.0; nk];
        for j in 0..nvar {
            if vslot[j] != usize::MAX {
                cs[vslot[j]] = lp.c[j];
            }
        }
        Some(Reduced {
            fixed,
            fix_row,
            vslot,
            eq_rows,
            eslot,
            nb,
            sign,
            gm,
            h,
            em,
            d,
            cs,
        })
    }

    /// Back to the LP's variables and rows from the unknowns `u` and the inequality duals `z`;
    /// a fixing row's dual from stationarity in its variable.
    fn solution(&self, lp: &RowLp, u: &[f64], z: &[f64], iters: usize) -> IpmSolution {
        let (nvar, n_eq) = (lp.nvar, lp.n_eq);
        let nrow = lp.rows.len();
        let mut x = vec![0.0; nvar];
        for j in 0..nvar {
            x[j] = match self.fixed[j] {
                Some(v) => v,
                None => u[self.vslot[j]],
            };
        }
        let mut zall = vec![0.0; nrow];
        for &(r, rs) in &self.eq_rows {
            zall[r] = u[rs];
        }
        zall[n_eq..].copy_from_slice(z);
        let mut col_sum = vec![0.0; nvar];
        for (r, row) in lp.rows.iter().enumerate() {
            if r < n_eq && self.fix_row[r] {
                continue;
            }
            for &(c, v) in row {
                col_sum[c] += v * zall[r];
            }
        }
        for r in 0..n_eq {
            if self.fix_row[r] {
                let (c, v) = lp.rows[r][0];
                zall[r] = -(lp.c[c] + col_sum[c]) / v;
            }
        }
        IpmSolution { x, z: zall, iters }
    }
}

/// The single-entry equality rows, which fix their variable: the fixed values and which rows
/// they are. `None` on a degenerate one (see [`Reduced::new`]).
fn fixing_rows(lp: &RowLp, border: usize) -> Option<(Vec<Option<f64>>, Vec<bool>)> {
    let mut fixed: Vec<Option<f64>> = vec![None; lp.nvar];
    let mut fix_row = vec![false; lp.n_eq];
    for r in 0..lp.n_eq {
        if let [(col, v)] = lp.rows[r][..] {
            if fixed[col].is_some() || col == border || v == 0.0 {
                return None;
            }
            fixed[col] = Some(lp.b[r] / v);
            fix_row[r] = true;
        }
    }
    Some((fixed, fix_row))
}

/// The LP's rows `rows` over the Newton unknowns (columns at their slots `vslot`), the fixed
/// variables' part moved to the right-hand side.
fn compress(
    lp: &RowLp,
    fixed: &[Option<f64>],
    vslot: &[usize],
    rows: &mut dyn Iterator<Item = usize>,
) -> (Rows, Vec<f64>) {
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
}

impl BandKkt {
    /// The Newton matrix of `red` with its constant part (`E`, `Eᵀ`) in place: the band's
    /// half-width is the widest coupling of two band unknowns by an equality row (a variable
    /// and its multiplier) or by an inequality row (two variables).
    fn new(red: &Reduced) -> BandKkt {
        let (nb, em, gm) = (red.nb, &red.em, &red.gm);
        let nk = nb + 1;
        let mut bw = 0;
        for (k, &rs) in red.eslot.iter().enumerate() {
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
            sign: red.sign.clone(),
            base: vec![0.0; nb * w],
            base_border: vec![0.0; nk],
            a: vec![0.0; nb * w],
            border: vec![0.0; nk],
            l: vec![0.0; nb * w],
            lb: vec![0.0; nk],
            d: vec![0.0; nk],
        };
        for (k, &rs) in red.eslot.iter().enumerate() {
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
        kkt
    }
}

/// The largest magnitude in `v` (0 when empty).
fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Where the iteration stands after its residuals are computed.
enum Progress {
    /// A residual or the gap is not finite: give up (no statistics kept).
    Diverged,
    /// Within [`TOL`]: stop.
    Converged,
    /// Go on; the complementarity gap `sᵀz`.
    Gap(f64),
}

/// Mehrotra's predictor–corrector on a [`Reduced`] LP: the iterate `(u, s, z)`, its residuals,
/// the Newton matrix and the work vectors (allocated once, reused every iteration).
struct Ipm<'a> {
    red: &'a Reduced,
    kkt: BandKkt,
    /// The products of `G`'s entries per row, as targets in the Newton matrix ([`BandKkt::scatter`]).
    sc: Rows,
    /// Number of inequality rows.
    m: usize,
    /// Scales of the convergence test: the right-hand sides' and the objective's largest entries.
    hnorm: f64,
    cnorm: f64,
    /// Whether each unknown is a multiplier (its step is the dual step length).
    is_row: Vec<bool>,
    /// The free variables at their slots and the multipliers y at theirs.
    u: Vec<f64>,
    /// Slacks and duals of the inequality rows.
    s: Vec<f64>,
    z: Vec<f64>,
    /// Residuals: dual (`c + Eᵀy + Gᵀz`, over the variables), equality, inequality.
    rx: Vec<f64>,
    ry: Vec<f64>,
    rz: Vec<f64>,
    /// Newton weights `D = z/s`, the complementarity target, and the two directions (predictor,
    /// corrector; `dv` is shared: the corrector's overwrites the predictor's).
    dwt: Vec<f64>,
    rc: Vec<f64>,
    dv: Vec<f64>,
    ds_a: Vec<f64>,
    dz_a: Vec<f64>,
    ds: Vec<f64>,
    dz: Vec<f64>,
    /// Work vectors: `G u`, the multipliers alone, the Newton right-hand side, `t`, `G dv`,
    /// `−D t`.
    g: Vec<f64>,
    yv: Vec<f64>,
    rhs: Vec<f64>,
    t: Vec<f64>,
    gd: Vec<f64>,
    wt: Vec<f64>,
}

impl<'a> Ipm<'a> {
    fn new(lp: &RowLp, red: &'a Reduced, kkt: BandKkt) -> Ipm<'a> {
        let sc = kkt.scatter(&red.gm);
        let hnorm = max_abs(&red.h).max(max_abs(&red.d));
        let cnorm = max_abs(&lp.c);
        let is_row: Vec<bool> = kkt.sign.iter().map(|s| *s < 0.0).collect();
        let (m, nk, ne) = (red.gm.len(), red.nb + 1, red.em.len());
        Ipm {
            red,
            kkt,
            sc,
            m,
            hnorm,
            cnorm,
            is_row,
            u: vec![0.0; nk],
            s: vec![0.0; m],
            z: vec![0.0; m],
            rx: vec![0.0; nk],
            ry: vec![0.0; ne],
            rz: vec![0.0; m],
            dwt: vec![0.0; m],
            rc: vec![0.0; m],
            dv: vec![0.0; nk],
            ds_a: vec![0.0; m],
            dz_a: vec![0.0; m],
            ds: vec![0.0; m],
            dz: vec![0.0; m],
            g: vec![0.0; m],
            yv: vec![0.0; ne],
            rhs: vec![0.0; nk],
            t: vec![0.0; m],
            gd: vec![0.0; m],
            wt: vec![0.0; m],
        }
    }

    /// CVXOPT's starting point: least squares with `D = I`, primal and dual each shifted into
    /// the cone.
    fn start(&mut self) {
        let (red, nk, m) = (self.red, self.red.nb + 1, self.m);
        self.kkt.assemble(&self.sc, &vec![1.0; m]);
        self.kkt.factor();
        // primal: min ‖Gx − h‖ s.t. Ex = d
        self.rhs.iter_mut().for_each(|r| *r = 0.0);
        red.gm.mul_t_add(&red.h, &mut self.rhs);
        for (k, &rs) in red.eslot.iter().enumerate() {
            self.rhs[rs] = red.d[k];
        }
        self.kkt.solve(&self.rhs, &mut self.dv);
        for i in 0..nk {
            if !self.is_row[i] {
                self.u[i] = self.dv[i];
            }
        }
        red.gm.mul(&self.u, &mut self.g);
        for i in 0..m {
            self.s[i] = red.h[i] - self.g[i];
        }
        shift(&mut self.s);
        // dual: min ‖z‖ s.t. Gᵀz + Eᵀy + c = 0
        for i in 0..nk {
            self.rhs[i] = -red.cs[i];
        }
        self.kkt.solve(&self.rhs, &mut self.dv);
        red.gm.mul(&self.dv, &mut self.z);
        for i in 0..nk {
            if self.is_row[i] {
                self.u[i] = self.dv[i];
            }
        }
        shift(&mut self.z);
    }

    /// Iterate until converged or [`MAX_ITER`]: `(converged, iterations)`, `None` when it
    /// diverged.
    fn run(&mut self) -> Option<(bool, usize)> {
        let mut iters = 0;
        while iters < MAX_ITER {
            match self.residuals() {
                Progress::Diverged => return None,
                Progress::Converged => return Some((true, iters)),
                Progress::Gap(gap) => {
                    iters += 1;
                    self.step(gap / self.m as f64);
                }
            }
        }
        Some((false, iters))
    }

    /// The residuals at the current iterate, and whether they and the gap are within [`TOL`]
    /// (relative to the right-hand sides, the objective, the primal objective).
    fn residuals(&mut self) -> Progress {
        let red = self.red;
        red.gm.mul(&self.u, &mut self.g);
        for i in 0..self.m {
            self.rz[i] = self.g[i] + self.s[i] - red.h[i];
        }
        red.em.mul(&self.u, &mut self.ry);
        for k in 0..red.em.len() {
            self.ry[k] -= red.d[k];
            self.yv[k] = self.u[red.eslot[k]];
        }
        self.rx.copy_from_slice(&red.cs);
        red.em.mul_t_add(&self.yv, &mut self.rx);
        red.gm.mul_t_add(&self.z, &mut self.rx);
        for &rs in &red.eslot {
            self.rx[rs] = 0.0;
        }
        let gap: f64 = self.s.iter().zip(&self.z).map(|(a, b)| a * b).sum();
        let pobj: f64 = red
            .cs
            .iter()
            .zip(&self.u)
            .zip(&self.is_row)
            .filter(|(_, r)| !**r)
            .map(|((a, b), _)| a * b)
            .sum();
        let pres = max_abs(&self.rz).max(max_abs(&self.ry));
        let dres = max_abs(&self.rx);
        if !(pres.is_finite() && dres.is_finite() && gap.is_finite()) {
            return Progress::Diverged;
        }
        if pres <= TOL * (1.0 + self.hnorm)
            && dres <= TOL * (1.0 + self.cnorm)
            && gap <= TOL * (1.0 + pobj.abs())
        {
            return Progress::Converged;
        }
        Progress::Gap(gap)
    }

    /// One predictor–corrector step from the current iterate (`mu` its mean complementarity):
    /// the affine-scaling direction, Mehrotra's centring `σ = (μ_aff/μ)³` and second-order term,
    /// then separate primal and dual step lengths.
    fn step(&mut self, mu: f64) {
        let m = self.m;
        let (s, z) = (&self.s, &self.z);
        for i in 0..m {
            self.dwt[i] = z[i] / s[i];
        }
        self.kkt.assemble(&self.sc, &self.dwt);
        self.kkt.factor();
        // predictor (affine scaling)
        for i in 0..m {
            self.rc[i] = -self.s[i] * self.z[i];
        }
        self.newton(false);
        let (s, z, ds_a, dz_a) = (&self.s, &self.z, &self.ds_a, &self.dz_a);
        let a_aff = step(s, ds_a).min(step(z, dz_a)).min(1.0);
        let mu_aff: f64 = (0..m)
            .map(|i| (s[i] + a_aff * ds_a[i]) * (z[i] + a_aff * dz_a[i]))
            .sum::<f64>()
            / m as f64;
        let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
        // corrector (Mehrotra): centring plus the second-order term
        for i in 0..m {
            self.rc[i] = -s[i] * z[i] - ds_a[i] * dz_a[i] + sigma * mu;
        }
        self.newton(true);
        // separate primal and dual step lengths (Nocedal & Wright, (14.34)): 8 % fewer
        // iterations than a common one on the PUMA LPs
        let ap = (STEP_FRAC * step(&self.s, &self.ds)).min(1.0);
        let ad = (STEP_FRAC * step(&self.z, &self.dz)).min(1.0);
        for i in 0..self.u.len() {
            self.u[i] += if self.is_row[i] { ad } else { ap } * self.dv[i];
        }
        for i in 0..m {
            self.s[i] += ap * self.ds[i];
            self.z[i] += ad * self.dz[i];
        }
    }

    /// One Newton solve for the complementarity target `rc` (z∘ds + s∘dz = rc), with the factor
    /// in place: `[H Eᵀ; E 0] [dx; dy] = [−r_x − GᵀD t; −r_y]` with `t = r_z + rc/z`, then
    /// `dz = D (G dx + t)`, `ds = −r_z − G dx`. Into `dv` and the corrector's `(ds, dz)`, or the
    /// predictor's `(ds_a, dz_a)`.
    fn newton(&mut self, corrector: bool) {
        let red = self.red;
        for i in 0..self.m {
            self.t[i] = self.rz[i] + self.rc[i] / self.z[i];
            self.wt[i] = -self.dwt[i] * self.t[i];
        }
        for (r, rr) in self.rhs.iter_mut().zip(&self.rx) {
            *r = -rr;
        }
        red.gm.mul_t_add(&self.wt, &mut self.rhs);
        for (k, &rs) in red.eslot.iter().enumerate() {
            self.rhs[rs] = -self.ry[k];
        }
        self.kkt.solve(&self.rhs, &mut self.dv);
        red.gm.mul(&self.dv, &mut self.gd);
        let (ds, dz) = if corrector {
            (&mut self.ds, &mut self.dz)
        } else {
            (&mut self.ds_a, &mut self.dz_a)
        };
        for i in 0..self.m {
            dz[i] = self.dwt[i] * (self.gd[i] + self.t[i]);
            ds[i] = -self.rz[i] - self.gd[i];
        }
    }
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
