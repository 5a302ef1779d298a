//! LP design, the inner problem: **one joint's margin LP at fixed segment durations**
//! (`docs/strict.md` §4b "Formulation", "Lazy velocity hull", "Margin instead of feasibility").
//!
//! Per joint a C2 piecewise cubic with one constant jerk per sub-piece of its own grid; the
//! variables are the knot states `(p, v, a)`, the jerks and the margin `μ`. For fixed piece
//! durations `τ` the transitions are linear equalities and every limit is a linear sufficient
//! condition (jerk and knot acceleration exact, knot velocity, the velocity hull after one de
//! Casteljau split, the position hull); velocity, acceleration and jerk rows are scaled to
//! `(1 − μ)·limit` and the LP maximises `μ`. The steps of [`JointLp::solve_rows`]: the piece
//! layout and units, the equality rows, the limit rows, the position rows, the solve (banded
//! interior point of `strict/lp_ipm.rs`, clarabel as the fallback), and the read-out with the
//! sensitivities of `lp_sensitivity.rs`.

use super::lp_sensitivity::{duration_gradient, hull_duals, position_duals, tau_sensitivities};
use crate::numeric::tolerance::LP_RTOL;
use crate::strict::lp_ipm;
use crate::task::Task;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Relative tightening of the velocity, acceleration and jerk limits inside the LP, so that the
/// interior-point tolerance (≈1e-8 relative) cannot carry the assembled trajectory over a limit.
pub const TIGHTEN: f64 = 1e-6;

/// The lower bound of the margin, `μ ≥ −MU_FLOOR`: keeps the LP bounded in μ when a joint is far
/// from feasible (a margin that negative only says "much too short"; its value is never used
/// beyond its sign and gradient).
const MU_FLOOR: f64 = 100.0;

/// The `piece` of an [`Entry`] that does not depend on a piece duration.
pub(super) const CONSTANT: usize = usize::MAX;

/// One joint's data in LP units (see [`JointLp::solve_rows`]).
pub(super) struct JointLp {
    pub(super) v: f64,
    pub(super) a: f64,
    pub(super) j: f64,
    pub(super) range: Option<[f64; 2]>,
    pub(super) q: Vec<f64>,
    /// boundary (v0, a0, v1, a1)
    pub(super) bnd: [f64; 4],
    /// solve with clarabel instead of the banded interior point of `strict::lp_ipm` (the
    /// reference in tests; the banded solver falls back to clarabel when it does not converge)
    pub(super) clarabel: bool,
}

impl JointLp {
    /// Joint `j` of `task`: its limits, range, via values and boundary state.
    pub(super) fn of(task: &Task, j: usize) -> JointLp {
        let lim = task.limits();
        JointLp {
            v: lim.velocity[j],
            a: lim.acceleration[j],
            j: lim.jerk[j],
            range: lim.position.as_ref().map(|p| p[j]),
            q: task.joint_via(j),
            bnd: [
                task.start_velocity()[j],
                task.start_acceleration()[j],
                task.end_velocity()[j],
                task.end_acceleration()[j],
            ],
            clarabel: false,
        }
    }
}

/// One entry of the constraint matrix: `coef · τ_piece^pow` (piece [`CONSTANT`]: constant).
#[derive(Clone, Copy)]
pub(super) struct Entry {
    pub(super) row: usize,
    pub(super) col: usize,
    pub(super) coef: f64,
    pub(super) pow: i32,
    pub(super) piece: usize,
}

impl Entry {
    /// A term of a linear form (its row is given when the form is pushed).
    fn term(col: usize, coef: f64, pow: i32, piece: usize) -> Entry {
        Entry {
            row: 0,
            col,
            coef,
            pow,
            piece,
        }
    }
}

/// Result of one joint's LP at one duration vector.
#[derive(Clone, Debug)]
pub(super) struct JointEval {
    pub(super) mu: f64,
    /// dμ/dh_i
    pub(super) grad: Vec<f64>,
    /// piece coefficients in joint units (power basis), if solved
    pub(super) coeffs: Vec<[f64; 4]>,
    /// per piece: normalised jerk `u/J` (limit ±(1 − μ))
    pub(super) jerk: Vec<f64>,
    /// per knot: normalised acceleration `a/A`
    pub(super) acc: Vec<f64>,
    /// per piece: `|∂μ/∂τ|·τ` (envelope theorem), the margin's sensitivity to the piece
    pub(super) sens: Vec<f64>,
    /// per piece: summed duals of the velocity hull's interior control-point rows
    pub(super) hull_dual: Vec<f64>,
    /// per piece: summed duals of the position hull's interior control-point rows
    pub(super) pos_dual: Vec<f64>,
    /// pieces solved without velocity hull rows whose exact velocity peak is over the limit
    pub(super) over: Vec<usize>,
}

impl JointEval {
    /// A joint whose LP has no solution: margin −∞, zero gradient.
    fn failed(nseg: usize) -> JointEval {
        JointEval {
            mu: f64::NEG_INFINITY,
            grad: vec![0.0; nseg],
            coeffs: vec![],
            jerk: vec![],
            acc: vec![],
            sens: vec![],
            hull_dual: vec![],
            pos_dual: vec![],
            over: vec![],
        }
    }
}

/// One joint's sub-piece grid: per segment the fractions of its duration (each summing to 1).
/// Only the via instants are shared between joints; inside a segment each joint has its own.
pub(super) type Grid = Vec<Vec<f64>>;

/// `k` equal sub-pieces in each of `nseg` segments.
pub(super) fn uniform_grid(nseg: usize, k: usize) -> Grid {
    vec![vec![1.0 / k as f64; k]; nseg]
}

/// The pieces of one joint's grid at durations `h`, and the LP's units and variable indices.
///
/// Units: `p̂ = (p − q0)/P`, `v̂ = v/V`, `â = a/A`, `û = u/J` with `P = V·mean(τ)` and the limits
/// tightened by [`TIGHTEN`], so the limits are `±1` and the transition coefficients of order one.
/// Variables: the knot positions, velocities and accelerations (`n + 1` each), the jerks (`n`),
/// then `μ`.
pub(super) struct Layout {
    /// segment of each piece
    pub(super) seg: Vec<usize>,
    /// duration of each piece
    pub(super) taus: Vec<f64>,
    /// fraction of its segment of each piece (`τ_m = h_seg(m) · f_m`)
    pub(super) fracs: Vec<f64>,
    /// knot index of the start of each segment (and the end of the last)
    start: Vec<usize>,
    /// knots that are via points (their positions are fixed)
    via_knot: Vec<bool>,
    /// number of pieces
    pub(super) n: usize,
    /// number of segments
    pub(super) nseg: usize,
    /// tightened limits
    vl: f64,
    al: f64,
    jl: f64,
    /// position unit `P`
    pu: f64,
    q0: f64,
}

impl Layout {
    fn new(jl: &JointLp, h: &[f64], grid: &[Vec<f64>]) -> Layout {
        let nseg = h.len();
        debug_assert_eq!(grid.len(), nseg);
        let mut seg = Vec::new();
        let mut taus = Vec::new();
        let mut fracs = Vec::new();
        let mut start = vec![0usize];
        for (i, g) in grid.iter().enumerate() {
            for &f in g {
                seg.push(i);
                taus.push(h[i] * f);
                fracs.push(f);
            }
            start.push(seg.len());
        }
        let n = seg.len();
        let mut via_knot = vec![false; n + 1];
        for &s in &start {
            via_knot[s] = true;
        }
        let tmean = taus.iter().sum::<f64>() / n as f64;
        let (vl, al, jlim) = (
            jl.v * (1.0 - TIGHTEN),
            jl.a * (1.0 - TIGHTEN),
            jl.j * (1.0 - TIGHTEN),
        );
        // (the floor keeps the unit positive for a zero-length grid)
        let pu = (vl * tmean).max(1e-300);
        Layout {
            seg,
            taus,
            fracs,
            start,
            via_knot,
            n,
            nseg,
            vl,
            al,
            jl: jlim,
            pu,
            q0: jl.q[0],
        }
    }
    fn ip(&self, m: usize) -> usize {
        m
    }
    fn iv(&self, m: usize) -> usize {
        self.n + 1 + m
    }
    fn ia(&self, m: usize) -> usize {
        2 * (self.n + 1) + m
    }
    fn iu(&self, m: usize) -> usize {
        3 * (self.n + 1) + m
    }
    fn imu(&self) -> usize {
        4 * self.n + 3
    }
    fn nvar(&self) -> usize {
        self.imu() + 1
    }
    /// The value of an entry at this layout's piece durations.
    pub(super) fn value(&self, e: &Entry) -> f64 {
        if e.piece == CONSTANT {
            e.coef
        } else {
            e.coef * self.taus[e.piece].powi(e.pow)
        }
    }
}

/// The LP's rows: `row · x = b` for the first `n_eq`, `row · x ≤ b` after.
pub(super) struct Rows {
    pub(super) ent: Vec<Entry>,
    pub(super) b: Vec<f64>,
    n_eq: usize,
    /// first of the six velocity hull rows of each piece, when it has them
    pub(super) hull_rows: Vec<Option<usize>>,
    /// first of the four position hull rows (interior control points) of each piece
    pub(super) pos_rows: Vec<usize>,
}

impl Rows {
    /// The index of the next row.
    fn row(&self) -> usize {
        self.b.len()
    }
    fn push(&mut self, row: usize, col: usize, coef: f64, pow: i32, piece: usize) {
        self.ent.push(Entry {
            row,
            col,
            coef,
            pow,
            piece,
        });
    }
    /// The equality `x[col] = val`.
    fn fix(&mut self, col: usize, val: f64) {
        self.push(self.row(), col, 1.0, 0, CONSTANT);
        self.b.push(val);
    }
    /// The pair `±(linear form) + μ ≤ 1` (a limit scaled to `(1 − μ)`).
    fn margin_pair(&mut self, imu: usize, f: &[Entry]) {
        for s in [1.0, -1.0] {
            let row = self.row();
            for e in f {
                self.push(row, e.col, s * e.coef, e.pow, e.piece);
            }
            self.push(row, imu, 1.0, 0, CONSTANT);
            self.b.push(1.0);
        }
    }
    /// The pair `lo ≤ linear form ≤ hi` (a hard bound).
    fn inside_pair(&mut self, lo: f64, hi: f64, f: &[Entry]) {
        for (s, bound) in [(1.0, hi), (-1.0, -lo)] {
            let row = self.row();
            for e in f {
                self.push(row, e.col, s * e.coef, e.pow, e.piece);
            }
            self.b.push(bound);
        }
    }
}

impl JointLp {
    #[cfg(test)]
    /// [`Self::solve_rows`] with the velocity hull rows on every piece.
    pub(super) fn solve(&self, h: &[f64], grid: &[Vec<f64>]) -> JointEval {
        let n = grid.iter().map(Vec::len).sum();
        self.solve_rows(h, grid, &vec![true; n])
    }

    /// [`Self::solve_rows`] with the velocity hull rows added lazily: only on the pieces in
    /// `hull` (kept across calls) and on those whose exact velocity peak went over the limit
    /// (added to `hull`, then solved again). The result satisfies the velocity limit exactly
    /// on the pieces without hull rows and by the hull on the others.
    pub(super) fn solve_lazy(
        &self,
        h: &[f64],
        grid: &[Vec<f64>],
        hull: &mut [bool],
    ) -> (JointEval, usize) {
        let mut solves = 1;
        loop {
            let e = self.solve_rows(h, grid, hull);
            if e.over.is_empty() {
                return (e, solves);
            }
            for &m in &e.over {
                hull[m] = true;
            }
            solves += 1;
        }
    }

    /// Build and solve the margin LP for segment durations `h` on the sub-piece grid `grid`
    /// (units: [`Layout`]).
    ///
    /// `hull[m]`: piece m carries the velocity hull rows (a sufficient condition for its
    /// interior); without them only the knot velocities are constrained, and the pieces whose
    /// exact interior extremum is over the limit are listed in [`JointEval::over`].
    pub(super) fn solve_rows(&self, h: &[f64], grid: &[Vec<f64>], hull: &[bool]) -> JointEval {
        let lay = Layout::new(self, h, grid);
        let mut rows = Rows {
            ent: Vec::with_capacity(40 * lay.n),
            b: Vec::new(),
            n_eq: 0,
            hull_rows: Vec::with_capacity(lay.n),
            pos_rows: Vec::new(),
        };
        self.equality_rows(&lay, &mut rows);
        rows.n_eq = rows.row();
        Self::limit_rows(&lay, hull, &mut rows);
        self.position_rows(&lay, &mut rows);
        // μ ≥ −MU_FLOOR
        rows.push(rows.row(), lay.imu(), -1.0, 0, CONSTANT);
        rows.b.push(MU_FLOOR);
        let solved = if self.clarabel {
            None
        } else {
            solve_banded(&lay, &rows)
        };
        match solved.or_else(|| solve_clarabel(&lay, &rows)) {
            Some((x, z)) => self.read_out(&lay, &rows, hull, &x, &z),
            None => JointEval::failed(lay.nseg),
        }
    }

    /// The equalities: the via positions, the boundary states, and per piece the three
    /// transitions of `(p, v, a)` under its constant jerk.
    fn equality_rows(&self, lay: &Layout, rows: &mut Rows) {
        let (vl, al, jl, pu) = (lay.vl, lay.al, lay.jl, lay.pu);
        rows.fix(lay.ip(0), 0.0);
        for i in 1..=lay.nseg {
            rows.fix(lay.ip(lay.start[i]), (self.q[i] - lay.q0) / pu);
        }
        let n = lay.n;
        rows.fix(lay.iv(0), self.bnd[0] / vl);
        rows.fix(lay.ia(0), self.bnd[1] / al);
        rows.fix(lay.iv(n), self.bnd[2] / vl);
        rows.fix(lay.ia(n), self.bnd[3] / al);
        for m in 0..n {
            // p̂1 − p̂0 − (V/P)τ v̂0 − (A/2P)τ² â0 − (J/6P)τ³ û = 0
            let row = rows.row();
            rows.push(row, lay.ip(m + 1), 1.0, 0, CONSTANT);
            rows.push(row, lay.ip(m), -1.0, 0, CONSTANT);
            rows.push(row, lay.iv(m), -vl / pu, 1, m);
            rows.push(row, lay.ia(m), -al / (2.0 * pu), 2, m);
            rows.push(row, lay.iu(m), -jl / (6.0 * pu), 3, m);
            rows.b.push(0.0);
            // v̂1 − v̂0 − (A/V)τ â0 − (J/2V)τ² û = 0
            let row = rows.row();
            rows.push(row, lay.iv(m + 1), 1.0, 0, CONSTANT);
            rows.push(row, lay.iv(m), -1.0, 0, CONSTANT);
            rows.push(row, lay.ia(m), -al / vl, 1, m);
            rows.push(row, lay.iu(m), -jl / (2.0 * vl), 2, m);
            rows.b.push(0.0);
            // â1 − â0 − (J/A)τ û = 0
            let row = rows.row();
            rows.push(row, lay.ia(m + 1), 1.0, 0, CONSTANT);
            rows.push(row, lay.ia(m), -1.0, 0, CONSTANT);
            rows.push(row, lay.iu(m), -jl / al, 1, m);
            rows.b.push(0.0);
        }
    }

    /// The margin rows: velocity and acceleration at the interior knots, the jerk of every
    /// piece, and the velocity hull on the pieces flagged in `hull`.
    fn limit_rows(lay: &Layout, hull: &[bool], rows: &mut Rows) {
        let (n, imu, c) = (lay.n, lay.imu(), CONSTANT);
        let lin = Entry::term;
        for m in 1..n {
            rows.margin_pair(imu, &[lin(lay.iv(m), 1.0, 0, c)]);
            rows.margin_pair(imu, &[lin(lay.ia(m), 1.0, 0, c)]);
        }
        for m in 0..n {
            rows.margin_pair(imu, &[lin(lay.iu(m), 1.0, 0, c)]);
            if !hull[m] {
                rows.hull_rows.push(None);
                continue;
            }
            // velocity control points after a split at τ/2 (b1 = v̂0 + (A/2V)τ â0):
            // (b0+b1)/2, (b0+2b1+b2)/4, (b1+b2)/2
            let r = lay.al / lay.vl;
            rows.hull_rows.push(Some(rows.row()));
            rows.margin_pair(
                imu,
                &[lin(lay.iv(m), 1.0, 0, c), lin(lay.ia(m), r / 4.0, 1, m)],
            );
            rows.margin_pair(
                imu,
                &[
                    lin(lay.iv(m), 0.75, 0, c),
                    lin(lay.iv(m + 1), 0.25, 0, c),
                    lin(lay.ia(m), r / 4.0, 1, m),
                ],
            );
            rows.margin_pair(
                imu,
                &[
                    lin(lay.iv(m), 0.5, 0, c),
                    lin(lay.iv(m + 1), 0.5, 0, c),
                    lin(lay.ia(m), r / 4.0, 1, m),
                ],
            );
        }
    }

    /// The position range (hard, not scaled by μ): the free knots and every piece's interior
    /// Bézier control points, kept [`LP_RTOL`] of the range inside it.
    fn position_rows(&self, lay: &Layout, rows: &mut Rows) {
        let Some([lo, hi]) = self.range else {
            return;
        };
        let (pu, q0, c) = (lay.pu, lay.q0, CONSTANT);
        let span = hi - lo;
        let (lo, hi) = (
            (lo + LP_RTOL * span - q0) / pu,
            (hi - LP_RTOL * span - q0) / pu,
        );
        let lin = Entry::term;
        let r = lay.vl / pu;
        for m in 0..lay.n {
            if !lay.via_knot[m] {
                rows.inside_pair(lo, hi, &[lin(lay.ip(m), 1.0, 0, c)]);
            }
            rows.pos_rows.push(rows.row());
            // c1 = p̂ + (V/3P)τ v̂, c2 = p̂ + (2V/3P)τ v̂ + (A/6P)τ² â
            rows.inside_pair(
                lo,
                hi,
                &[lin(lay.ip(m), 1.0, 0, c), lin(lay.iv(m), r / 3.0, 1, m)],
            );
            rows.inside_pair(
                lo,
                hi,
                &[
                    lin(lay.ip(m), 1.0, 0, c),
                    lin(lay.iv(m), 2.0 * r / 3.0, 1, m),
                    lin(lay.ia(m), lay.al / (6.0 * pu), 2, m),
                ],
            );
        }
    }

    /// The joint's evaluation from the LP's primal `x` and dual `z`: margin, pieces in joint
    /// units, the sensitivities, and the unflagged pieces whose exact velocity peak is over.
    fn read_out(
        &self,
        lay: &Layout,
        rows: &Rows,
        hull: &[bool],
        x: &[f64],
        z: &[f64],
    ) -> JointEval {
        let n = lay.n;
        let (vl, al, jl) = (lay.vl, lay.al, lay.jl);
        let dtau = tau_sensitivities(lay, &rows.ent, x, z);
        let grad = duration_gradient(lay, &dtau);
        let coeffs = (0..n)
            .map(|m| {
                let p0 = if lay.via_knot[m] {
                    self.q[lay.seg[m]]
                } else {
                    lay.q0 + lay.pu * x[lay.ip(m)]
                };
                [
                    p0,
                    vl * x[lay.iv(m)],
                    al * x[lay.ia(m)] / 2.0,
                    jl * x[lay.iu(m)] / 6.0,
                ]
            })
            .collect();
        let mu = x[lay.imu()];
        // pieces without hull rows whose exact velocity extremum exceeds the scaled limit
        // (v̂ is quadratic on a piece: v̂0 + (A/V) â0 s + (J/2V) û s²)
        let over = (0..n)
            .filter(|&m| {
                if hull[m] {
                    return false;
                }
                let (v0, a0, u) = (x[lay.iv(m)] * vl, x[lay.ia(m)] * al, x[lay.iu(m)] * jl);
                if u == 0.0 {
                    return false;
                }
                let s = -a0 / u;
                if !(s > 0.0 && s < lay.taus[m]) {
                    return false;
                }
                let peak = v0 + a0 * s + 0.5 * u * s * s;
                peak.abs() > (1.0 - mu) * vl * (1.0 + LP_RTOL)
            })
            .collect();
        JointEval {
            mu,
            over,
            grad,
            coeffs,
            jerk: (0..n).map(|m| x[lay.iu(m)]).collect(),
            acc: (0..=n).map(|m| x[lay.ia(m)]).collect(),
            sens: dtau
                .iter()
                .zip(&lay.taus)
                .map(|(d, t)| (d * t).abs())
                .collect(),
            hull_dual: hull_duals(&rows.hull_rows, z),
            pos_dual: position_duals(&rows.pos_rows, n, z),
        }
    }
}

/// The LP by the banded interior point of `strict/lp_ipm.rs`: `(x, z)`, or `None` when it does
/// not converge. The Newton system is put in stage order: knot m's state, its jerk, then the
/// three transition multipliers of piece m (rows `n_fix + 3m + t`).
fn solve_banded(lay: &Layout, rows: &Rows) -> Option<(Vec<f64>, Vec<f64>)> {
    let (n, nvar, imu, n_eq) = (lay.n, lay.nvar(), lay.imu(), rows.n_eq);
    let n_fix = lay.nseg + 5;
    let mut var_key = vec![0usize; nvar];
    for m in 0..=n {
        var_key[lay.ip(m)] = 8 * m;
        var_key[lay.iv(m)] = 8 * m + 1;
        var_key[lay.ia(m)] = 8 * m + 2;
        if m < n {
            var_key[lay.iu(m)] = 8 * m + 3;
        }
    }
    let mut row_key = vec![0usize; n_eq];
    for (r, k) in row_key.iter_mut().enumerate().skip(n_fix) {
        let (m, t) = ((r - n_fix) / 3, (r - n_fix) % 3);
        *k = 8 * m + 4 + t;
    }
    let mut lp_rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); rows.row()];
    for e in &rows.ent {
        lp_rows[e.row].push((e.col, lay.value(e)));
    }
    for r in &mut lp_rows {
        r.sort_by_key(|e| e.0);
        r.dedup_by(|a, b| {
            if a.0 == b.0 {
                b.1 += a.1;
                true
            } else {
                false
            }
        });
    }
    let mut c = vec![0.0; nvar];
    c[imu] = -1.0;
    let lp = lp_ipm::RowLp {
        nvar,
        n_eq,
        rows: lp_rows,
        b: rows.b.clone(),
        c,
    };
    lp_ipm::solve(&lp, &var_key, &row_key, imu).map(|s| (s.x, s.z))
}

/// The LP by clarabel (an LP is a QP with `P = 0`): `(x, z)`, or `None` when it fails.
fn solve_clarabel(lay: &Layout, rows: &Rows) -> Option<(Vec<f64>, Vec<f64>)> {
    let (nvar, nrow, n_eq) = (lay.nvar(), rows.row(), rows.n_eq);
    let a = csc(nrow, nvar, &rows.ent, |e| lay.value(e));
    let p = CscMatrix::<f64>::zeros((nvar, nvar));
    let mut qv = vec![0.0; nvar];
    qv[lay.imu()] = -1.0;
    let cones = [
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(nrow - n_eq),
    ];
    let mut solver = DefaultSolver::new(&p, &qv, &a, &rows.b, &cones, settings()).ok()?;
    solver.solve();
    let sol = &solver.solution;
    matches!(
        sol.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    )
    .then(|| (sol.x.clone(), sol.z.clone()))
}

/// Clarabel's settings for the LPs of the design (quiet, no presolve: the rows are few and the
/// fixed variables are needed by index).
pub(crate) fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .presolve_enable(false)
        .build()
        .expect("valid clarabel settings")
}

/// Compressed sparse column matrix from entries (duplicates summed).
pub(super) fn csc(
    nrow: usize,
    ncol: usize,
    ent: &[Entry],
    val: impl Fn(&Entry) -> f64,
) -> CscMatrix<f64> {
    csc_triplets(
        nrow,
        ncol,
        ent.iter().map(|e| (e.row, e.col, val(e))).collect(),
    )
}

/// Compressed sparse column matrix from `(row, col, value)` entries (duplicates summed in the
/// order given).
pub(crate) fn csc_triplets(
    nrow: usize,
    ncol: usize,
    mut ent: Vec<(usize, usize, f64)>,
) -> CscMatrix<f64> {
    // stable: duplicates keep their order, so their sum does not depend on the sort
    ent.sort_by_key(|e| (e.1, e.0));
    let mut colptr = vec![0usize; ncol + 1];
    let mut rowval = Vec::with_capacity(ent.len());
    let mut nzval: Vec<f64> = Vec::with_capacity(ent.len());
    let mut last = None;
    for (r, c, v) in ent {
        if last == Some((r, c)) {
            *nzval.last_mut().expect("an entry was pushed") += v;
            continue;
        }
        last = Some((r, c));
        rowval.push(r);
        nzval.push(v);
        colptr[c + 1] += 1;
    }
    for c in 0..ncol {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(nrow, ncol, colptr, rowval, nzval)
}
