//! Strict planner, constrained path: the **LP design** (a member of the portfolio of
//! [`super::constrained::plan`]).
//!
//! **Per joint, for fixed segment durations, a linear program.** With the durations `h_i` of the
//! segments between via points fixed, the joints are independent. Each joint's motion is a C2
//! piecewise cubic with `k` equal sub-pieces per segment (`τ_i = h_i / k`). The variables are the
//! knot states `(p_m, v_m, a_m)` and one constant jerk `u_m` per sub-piece; the piece is
//! `p(s) = p_m + v_m s + a_m s²/2 + u_m s³/6`, so for fixed `τ` the transitions
//!
//! ```text
//! p_{m+1} = p_m + v_m τ + a_m τ²/2 + u_m τ³/6,   v_{m+1} = v_m + a_m τ + u_m τ²/2,
//! a_{m+1} = a_m + u_m τ
//! ```
//!
//! are linear equalities. The via values are fixed at segment ends (knots `i·k`), the boundary
//! velocity and acceleration at the first and last knot. Every limit becomes a *linear sufficient
//! condition*:
//!
//! - jerk `|u_m| ≤ J`: exact (the jerk is constant on a piece);
//! - acceleration `|a_m| ≤ A` at the knots: exact (the acceleration is linear on a piece);
//! - velocity: `v` is quadratic on a piece with Bézier control points `v_m`, `v_m + a_m τ/2`,
//!   `v_{m+1}`; the curve lies in their convex hull, and after one de Casteljau split at `τ/2`
//!   (five control points, all linear in the variables) the hull is four times tighter, so
//!   `|control point| ≤ V` is sufficient and nearly necessary for small `τ`;
//! - position range: the cubic's four Bézier control points `p_m`, `p_m + v_m τ/3`,
//!   `p_m + 2 v_m τ/3 + a_m τ²/6`, `p_{m+1}` inside `[lo, hi]`.
//!
//! Instead of a bare feasibility problem the LP **maximises a margin** `μ`: velocity,
//! acceleration and jerk limits are scaled to `(1 − μ)·limit` (position stays hard). The optimum
//! `μ_j(h)` is a continuous measure of how feasible the durations are for joint j (`μ_j ≥ 0` ⇔
//! feasible), it is always defined (a negative margin exists whenever the via values lie in the
//! range), and its derivative in `h_i` follows from the LP duals by the envelope theorem:
//! with the rows `A(τ) x ≤ b` and duals `z`, `dμ/dτ = −zᵀ (∂A/∂τ) x`.
//!
//! **Outer problem**: minimise `Σ h_i` subject to `min_j μ_j(h) ≥ 0`. Start from given durations
//! (the Lin 1983 via intervals, else a per-segment guess), scale them globally to the boundary
//! (`c ↦ min_j μ_j(c·h)` by safeguarded secant: with rest boundaries a feasible `h` stays feasible
//! when scaled up, since `v, a, j` scale by `1/c, 1/c², 1/c³`), then sequential linear programming
//! in `h`: linearise every joint's margin, minimise `Σ d` subject to `μ_j + ∇μ_jᵀ d ≥ 0` in a trust
//! region `|d_i| ≤ Δ h_i`, scale the step back to the boundary, keep it only if the total falls
//! (trust region grows), else shrink the trust region. A budget of LP solves bounds the work.
//!
//! **Solver.** Every joint's LP goes through a banded primal–dual interior point written for
//! its stage structure (`strict/lp_ipm.rs`: Mehrotra, stage-ordered quasi-definite LDLᵀ with the
//! margin as the one dense border); an LP it does not converge on is solved again by clarabel,
//! which is also the reference in the tests and solves the small trust-region LP in `h`.
//!
//! **Exactness.** The LP runs with every limit tightened by [`TIGHTEN`]; the trajectory is
//! assembled from the LP's knot states and jerks (via positions inserted exactly), and the
//! portfolio checks it with the exact per-piece extrema of `strict::check` before it can win.
//! The family is a restriction of the true problem (jerk switches only on the sub-piece grid,
//! conservative velocity hulls), so its time is an upper bound, never below the floors.

use crate::error::{Error, Location, Result};
use crate::numeric::tolerance::{LP_RTOL, ROUNDING_RTOL};
use crate::report::{JointRow, MethodOutput};
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::AngleUnit;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Relative tightening of the velocity, acceleration and jerk limits inside the LP, so that the
/// interior-point tolerance (≈1e-8 relative) cannot carry the assembled trajectory over a limit.
pub const TIGHTEN: f64 = 1e-6;

/// Options of the LP design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LpOptions {
    /// Equal sub-pieces per segment (`k`) of the last uniform level; at least 3 (the last
    /// segment must meet a boundary state). The search runs on `k = 6, 12, 24, …` up to this
    /// value, each level started from the previous one's durations (a coarse LP is several
    /// times cheaper), then refines every joint's grid adaptively (see `refine_grids`).
    pub pieces: usize,
    /// Budget of work, counted in sub-pieces per LP solve (one joint's LP costs its number of
    /// sub-pieces): bounds the time on large tasks. Running out keeps the best feasible
    /// durations found so far.
    pub budget: usize,
}

impl Default for LpOptions {
    fn default() -> Self {
        LpOptions {
            pieces: 6,
            budget: 40_000,
        }
    }
}

/// One joint's data in LP units (see [`JointLp::solve`]).
struct JointLp {
    v: f64,
    a: f64,
    j: f64,
    range: Option<[f64; 2]>,
    q: Vec<f64>,
    /// boundary (v0, a0, v1, a1)
    bnd: [f64; 4],
    /// solve with clarabel instead of the banded interior point of [`super::lp_ipm`] (the
    /// reference in tests; the banded solver falls back to clarabel when it does not converge)
    clarabel: bool,
}

impl JointLp {
    /// Joint `j` of `task`: its limits, range, via values and boundary state.
    fn of(task: &Task, j: usize) -> JointLp {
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

/// One entry of the constraint matrix: `coef · τ_piece^pow` (piece `usize::MAX`: constant).
#[derive(Clone, Copy)]
struct Entry {
    row: usize,
    col: usize,
    coef: f64,
    pow: i32,
    piece: usize,
}

/// Result of one joint's LP at one duration vector.
#[derive(Clone, Debug)]
struct JointEval {
    mu: f64,
    /// dμ/dh_i
    grad: Vec<f64>,
    /// piece coefficients in joint units (power basis), if solved
    coeffs: Vec<[f64; 4]>,
    /// per piece: normalised jerk `u/J` (limit ±(1 − μ))
    jerk: Vec<f64>,
    /// per knot: normalised acceleration `a/A`
    acc: Vec<f64>,
    /// per piece: `|∂μ/∂τ|·τ` (envelope theorem), the margin's sensitivity to the piece
    sens: Vec<f64>,
    /// per piece: summed duals of the velocity hull's interior control-point rows
    hull_dual: Vec<f64>,
    /// per piece: summed duals of the position hull's interior control-point rows
    pos_dual: Vec<f64>,
    /// pieces solved without velocity hull rows whose exact velocity peak is over the limit
    over: Vec<usize>,
}

/// One joint's sub-piece grid: per segment the fractions of its duration (each summing to 1).
/// Only the via instants are shared between joints; inside a segment each joint has its own.
type Grid = Vec<Vec<f64>>;

/// `k` equal sub-pieces in each of `nseg` segments.
fn uniform_grid(nseg: usize, k: usize) -> Grid {
    vec![vec![1.0 / k as f64; k]; nseg]
}

impl JointLp {
    #[cfg(test)]
    /// [`Self::solve_rows`] with the velocity hull rows on every piece.
    fn solve(&self, h: &[f64], grid: &[Vec<f64>]) -> JointEval {
        let n = grid.iter().map(Vec::len).sum();
        self.solve_rows(h, grid, &vec![true; n])
    }

    /// [`Self::solve_rows`] with the velocity hull rows added lazily: only on the pieces in
    /// `hull` (kept across calls) and on those whose exact velocity peak went over the limit
    /// (added to `hull`, then solved again). The result satisfies the velocity limit exactly
    /// on the pieces without hull rows and by the hull on the others.
    fn solve_lazy(&self, h: &[f64], grid: &[Vec<f64>], hull: &mut [bool]) -> (JointEval, usize) {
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

    /// Build and solve the margin LP for segment durations `h` on the sub-piece grid `grid`.
    ///
    /// Units: `p̂ = (p − q0)/P`, `v̂ = v/V`, `â = a/A`, `û = u/J` with `P = V·mean(τ)`, so the
    /// limits are `±1` and the transition coefficients are of order one.
    ///
    /// `hull[m]`: piece m carries the velocity hull rows (a sufficient condition for its
    /// interior); without them only the knot velocities are constrained, and the pieces whose
    /// exact interior extremum is over the limit are listed in [`JointEval::over`].
    fn solve_rows(&self, h: &[f64], grid: &[Vec<f64>], hull: &[bool]) -> JointEval {
        let nseg = h.len();
        debug_assert_eq!(grid.len(), nseg);
        // piece m belongs to segment seg[m]; knot start[i] is the start of segment i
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
        let (vl, al, jl) = (
            self.v * (1.0 - TIGHTEN),
            self.a * (1.0 - TIGHTEN),
            self.j * (1.0 - TIGHTEN),
        );
        let pu = (vl * tmean).max(1e-300);
        let q0 = self.q[0];
        let ip = |m: usize| m;
        let iv = |m: usize| n + 1 + m;
        let ia = |m: usize| 2 * (n + 1) + m;
        let iu = |m: usize| 3 * (n + 1) + m;
        let imu = 4 * n + 3;
        let nvar = imu + 1;
        let mut ent: Vec<Entry> = Vec::with_capacity(40 * n);
        let mut b: Vec<f64> = Vec::new();
        let c = usize::MAX;
        let push = |ent: &mut Vec<Entry>, row: usize, col: usize, coef: f64, pow: i32, pc| {
            ent.push(Entry {
                row,
                col,
                coef,
                pow,
                piece: pc,
            })
        };
        // --- equalities ---
        let mut row = 0usize;
        let fix = |ent: &mut Vec<Entry>, b: &mut Vec<f64>, row: &mut usize, col, val| {
            push(ent, *row, col, 1.0, 0, c);
            b.push(val);
            *row += 1;
        };
        fix(&mut ent, &mut b, &mut row, ip(0), 0.0);
        for i in 1..=nseg {
            fix(
                &mut ent,
                &mut b,
                &mut row,
                ip(start[i]),
                (self.q[i] - q0) / pu,
            );
        }
        fix(&mut ent, &mut b, &mut row, iv(0), self.bnd[0] / vl);
        fix(&mut ent, &mut b, &mut row, ia(0), self.bnd[1] / al);
        fix(&mut ent, &mut b, &mut row, iv(n), self.bnd[2] / vl);
        fix(&mut ent, &mut b, &mut row, ia(n), self.bnd[3] / al);
        for m in 0..n {
            // p̂1 − p̂0 − (V/P)τ v̂0 − (A/2P)τ² â0 − (J/6P)τ³ û = 0
            push(&mut ent, row, ip(m + 1), 1.0, 0, c);
            push(&mut ent, row, ip(m), -1.0, 0, c);
            push(&mut ent, row, iv(m), -vl / pu, 1, m);
            push(&mut ent, row, ia(m), -al / (2.0 * pu), 2, m);
            push(&mut ent, row, iu(m), -jl / (6.0 * pu), 3, m);
            b.push(0.0);
            row += 1;
            // v̂1 − v̂0 − (A/V)τ â0 − (J/2V)τ² û = 0
            push(&mut ent, row, iv(m + 1), 1.0, 0, c);
            push(&mut ent, row, iv(m), -1.0, 0, c);
            push(&mut ent, row, ia(m), -al / vl, 1, m);
            push(&mut ent, row, iu(m), -jl / (2.0 * vl), 2, m);
            b.push(0.0);
            row += 1;
            // â1 − â0 − (J/A)τ û = 0
            push(&mut ent, row, ia(m + 1), 1.0, 0, c);
            push(&mut ent, row, ia(m), -1.0, 0, c);
            push(&mut ent, row, iu(m), -jl / al, 1, m);
            b.push(0.0);
            row += 1;
        }
        let n_eq = row;
        // --- inequalities (row · x ≤ b) ---
        // ±(linear form) + μ ≤ 1
        let margin2 = |ent: &mut Vec<Entry>, b: &mut Vec<f64>, row: &mut usize, f: &[Entry]| {
            for s in [1.0, -1.0] {
                for e in f {
                    push(ent, *row, e.col, s * e.coef, e.pow, e.piece);
                }
                push(ent, *row, imu, 1.0, 0, c);
                b.push(1.0);
                *row += 1;
            }
        };
        let lin = |col: usize, coef: f64, pow: i32, piece: usize| Entry {
            row: 0,
            col,
            coef,
            pow,
            piece,
        };
        for m in 1..n {
            margin2(&mut ent, &mut b, &mut row, &[lin(iv(m), 1.0, 0, c)]);
            margin2(&mut ent, &mut b, &mut row, &[lin(ia(m), 1.0, 0, c)]);
        }
        let mut hull_rows = Vec::with_capacity(n);
        for m in 0..n {
            margin2(&mut ent, &mut b, &mut row, &[lin(iu(m), 1.0, 0, c)]);
            if !hull[m] {
                hull_rows.push(None);
                continue;
            }
            // velocity control points after a split at τ/2 (b1 = v̂0 + (A/2V)τ â0):
            // (b0+b1)/2, (b0+2b1+b2)/4, (b1+b2)/2
            let r = al / vl;
            hull_rows.push(Some(row));
            margin2(
                &mut ent,
                &mut b,
                &mut row,
                &[lin(iv(m), 1.0, 0, c), lin(ia(m), r / 4.0, 1, m)],
            );
            margin2(
                &mut ent,
                &mut b,
                &mut row,
                &[
                    lin(iv(m), 0.75, 0, c),
                    lin(iv(m + 1), 0.25, 0, c),
                    lin(ia(m), r / 4.0, 1, m),
                ],
            );
            margin2(
                &mut ent,
                &mut b,
                &mut row,
                &[
                    lin(iv(m), 0.5, 0, c),
                    lin(iv(m + 1), 0.5, 0, c),
                    lin(ia(m), r / 4.0, 1, m),
                ],
            );
        }
        let mut pos_rows = Vec::new();
        if let Some([lo, hi]) = self.range {
            let span = hi - lo;
            let (lo, hi) = (
                (lo + LP_RTOL * span - q0) / pu,
                (hi - LP_RTOL * span - q0) / pu,
            );
            let inside = |ent: &mut Vec<Entry>, b: &mut Vec<f64>, row: &mut usize, f: &[Entry]| {
                for (s, bound) in [(1.0, hi), (-1.0, -lo)] {
                    for e in f {
                        push(ent, *row, e.col, s * e.coef, e.pow, e.piece);
                    }
                    b.push(bound);
                    *row += 1;
                }
            };
            let r = vl / pu;
            for m in 0..n {
                if !via_knot[m] {
                    inside(&mut ent, &mut b, &mut row, &[lin(ip(m), 1.0, 0, c)]);
                }
                pos_rows.push(row);
                // c1 = p̂ + (V/3P)τ v̂, c2 = p̂ + (2V/3P)τ v̂ + (A/6P)τ² â
                inside(
                    &mut ent,
                    &mut b,
                    &mut row,
                    &[lin(ip(m), 1.0, 0, c), lin(iv(m), r / 3.0, 1, m)],
                );
                inside(
                    &mut ent,
                    &mut b,
                    &mut row,
                    &[
                        lin(ip(m), 1.0, 0, c),
                        lin(iv(m), 2.0 * r / 3.0, 1, m),
                        lin(ia(m), al / (6.0 * pu), 2, m),
                    ],
                );
            }
        }
        // μ ≥ −100 keeps the LP bounded below in μ when a joint is far from feasible
        push(&mut ent, row, imu, -1.0, 0, c);
        b.push(100.0);
        row += 1;
        let nrow = row;
        let val = |e: &Entry| {
            if e.piece == c {
                e.coef
            } else {
                e.coef * taus[e.piece].powi(e.pow)
            }
        };
        let fail = JointEval {
            mu: f64::NEG_INFINITY,
            grad: vec![0.0; nseg],
            coeffs: vec![],
            jerk: vec![],
            acc: vec![],
            sens: vec![],
            hull_dual: vec![],
            pos_dual: vec![],
            over: vec![],
        };
        let banded = if self.clarabel {
            None
        } else {
            // the Newton system in stage order: knot m's state, its jerk, then the three
            // transition multipliers of piece m (rows n_fix + 3m + t)
            let n_fix = nseg + 5;
            let mut var_key = vec![0usize; nvar];
            for m in 0..=n {
                var_key[ip(m)] = 8 * m;
                var_key[iv(m)] = 8 * m + 1;
                var_key[ia(m)] = 8 * m + 2;
                if m < n {
                    var_key[iu(m)] = 8 * m + 3;
                }
            }
            let mut row_key = vec![0usize; n_eq];
            for (r, k) in row_key.iter_mut().enumerate().skip(n_fix) {
                let (m, t) = ((r - n_fix) / 3, (r - n_fix) % 3);
                *k = 8 * m + 4 + t;
            }
            let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nrow];
            for e in &ent {
                rows[e.row].push((e.col, val(e)));
            }
            for r in &mut rows {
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
            let lp = super::lp_ipm::RowLp {
                nvar,
                n_eq,
                rows,
                b: b.clone(),
                c,
            };
            super::lp_ipm::solve(&lp, &var_key, &row_key, imu).map(|s| (s.x, s.z))
        };
        let Some((x, z)) = banded.or_else(|| {
            let a = csc(nrow, nvar, &ent, val);
            let p = CscMatrix::<f64>::zeros((nvar, nvar));
            let mut qv = vec![0.0; nvar];
            qv[imu] = -1.0;
            let cones = [
                SupportedConeT::ZeroConeT(n_eq),
                SupportedConeT::NonnegativeConeT(nrow - n_eq),
            ];
            let mut solver = DefaultSolver::new(&p, &qv, &a, &b, &cones, settings()).ok()?;
            solver.solve();
            let sol = &solver.solution;
            matches!(
                sol.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            )
            .then(|| (sol.x.clone(), sol.z.clone()))
        }) else {
            return fail;
        };
        let (x, z) = (&x, &z);
        // envelope theorem: dμ/dτ_m = −Σ_r z_r (∂A_r/∂τ_m · x)
        let mut dtau = vec![0.0; n];
        for e in &ent {
            if e.piece != c && e.pow > 0 {
                let d = e.coef * e.pow as f64 * taus[e.piece].powi(e.pow - 1);
                dtau[e.piece] -= z[e.row] * d * x[e.col];
            }
        }
        // τ_m = h_seg(m) · f_m
        let mut grad = vec![0.0; nseg];
        for (m, d) in dtau.iter().enumerate() {
            grad[seg[m]] += d * fracs[m];
        }
        let coeffs = (0..n)
            .map(|m| {
                let p0 = if via_knot[m] {
                    self.q[seg[m]]
                } else {
                    q0 + pu * x[ip(m)]
                };
                [p0, vl * x[iv(m)], al * x[ia(m)] / 2.0, jl * x[iu(m)] / 6.0]
            })
            .collect();
        // rows 2–5 of the six hull rows are the interior control points (the first pair is
        // the one next to v̂0, the last pair next to v̂1; all three pairs are interior here)
        let hull_dual = hull_rows
            .iter()
            .map(|r0| r0.map_or(0.0, |r0| (r0..r0 + 6).map(|r| z[r]).sum()))
            .collect();
        // pieces without hull rows whose exact velocity extremum exceeds the scaled limit
        // (v̂ is quadratic on a piece: v̂0 + (A/V) â0 s + (J/2V) û s²)
        let mu = x[imu];
        let over = (0..n)
            .filter(|&m| {
                if hull[m] {
                    return false;
                }
                let (v0, a0, u) = (x[iv(m)] * vl, x[ia(m)] * al, x[iu(m)] * jl);
                if u == 0.0 {
                    return false;
                }
                let s = -a0 / u;
                if !(s > 0.0 && s < taus[m]) {
                    return false;
                }
                let peak = v0 + a0 * s + 0.5 * u * s * s;
                peak.abs() > (1.0 - mu) * vl * (1.0 + LP_RTOL)
            })
            .collect();
        // the position hull's interior control points c1, c2 (four rows per piece)
        let pos_dual = if pos_rows.is_empty() {
            vec![0.0; n]
        } else {
            pos_rows
                .iter()
                .map(|&r0| (r0..r0 + 4).map(|r| z[r]).sum())
                .collect()
        };
        JointEval {
            mu,
            over,
            grad,
            coeffs,
            jerk: (0..n).map(|m| x[iu(m)]).collect(),
            acc: (0..=n).map(|m| x[ia(m)]).collect(),
            sens: dtau.iter().zip(&taus).map(|(d, t)| (d * t).abs()).collect(),
            hull_dual,
            pos_dual,
        }
    }
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .presolve_enable(false)
        .build()
        .expect("valid clarabel settings")
}

/// Compressed sparse column matrix from entries (duplicates summed).
fn csc(nrow: usize, ncol: usize, ent: &[Entry], val: impl Fn(&Entry) -> f64) -> CscMatrix<f64> {
    let mut order: Vec<usize> = (0..ent.len()).collect();
    order.sort_by_key(|&i| (ent[i].col, ent[i].row));
    let mut colptr = vec![0usize; ncol + 1];
    let mut rowval = Vec::with_capacity(ent.len());
    let mut nzval: Vec<f64> = Vec::with_capacity(ent.len());
    let mut last: Option<(usize, usize)> = None;
    for &i in &order {
        let e = &ent[i];
        let v = val(e);
        if last == Some((e.col, e.row)) {
            *nzval.last_mut().expect("an entry was pushed") += v;
            continue;
        }
        last = Some((e.col, e.row));
        rowval.push(e.row);
        nzval.push(v);
        colptr[e.col + 1] += 1;
    }
    for c in 0..ncol {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(nrow, ncol, colptr, rowval, nzval)
}

/// The outer search over the segment durations.
struct Outer {
    joints: Vec<JointLp>,
    /// every joint's current sub-piece grid
    grids: Vec<Grid>,
    /// every joint's pieces that carry velocity hull rows (grown lazily)
    hulls: Vec<Vec<bool>>,
    lps: usize,
    work: usize,
    max_work: usize,
}

impl Outer {
    fn eval(&mut self, h: &[f64]) -> Vec<JointEval> {
        self.lps += self.joints.len();
        self.work += self
            .grids
            .iter()
            .map(|g| g.iter().map(Vec::len).sum::<usize>())
            .sum::<usize>();
        let (ev, solves): (Vec<JointEval>, Vec<usize>) = {
            use rayon::prelude::*;
            self.joints
                .par_iter()
                .zip(&self.grids)
                .zip(self.hulls.par_iter_mut())
                .map(|((jl, g), hl)| jl.solve_lazy(h, g, hl))
                .unzip()
        };
        self.lps += solves.iter().sum::<usize>() - solves.len();
        ev
    }
    fn out(&self) -> bool {
        // a time limit ends the outer steps like the work budget: with the best design so far
        self.work >= self.max_work
            || crate::interrupt::requested()
            || crate::interrupt::stop_at_deadline()
    }
    fn margin(ev: &[JointEval]) -> f64 {
        ev.iter().map(|e| e.mu).fold(f64::INFINITY, f64::min)
    }
    /// The least factor `c` (near its bracket, feasible side) with `min_j μ_j(c·h) ≥ 0`, from the
    /// evaluation at `c = 1`; returns the scaled durations and their evaluation.
    fn to_boundary(
        &mut self,
        h: &[f64],
        ev1: Vec<JointEval>,
    ) -> Option<(Vec<f64>, Vec<JointEval>)> {
        let scaled = |c: f64| h.iter().map(|x| x * c).collect::<Vec<f64>>();
        let g1 = Self::margin(&ev1);
        // bracket: (c_in, g_in < 0) infeasible, (c_f, g_f ≥ 0) feasible
        let (mut cf, mut gf, mut evf);
        let (mut ci, mut gi);
        if g1 >= 0.0 {
            (cf, gf, evf) = (1.0, g1, ev1);
            // margin roughly scales like 1 − c^{-3}·(1 − g): predict where it vanishes
            let mut c = (1.0 - g1).max(0.05).cbrt();
            loop {
                if self.out() {
                    return Some((scaled(cf), evf));
                }
                let ev = self.eval(&scaled(c));
                let g = Self::margin(&ev);
                if g >= 0.0 {
                    (cf, gf, evf) = (c, g, ev);
                    c *= (1.0 - g).max(0.05).cbrt() * 0.999;
                    if cf < 1e-6 {
                        return None;
                    }
                } else {
                    (ci, gi) = (c, g);
                    break;
                }
            }
        } else {
            (ci, gi) = (1.0, g1);
            let mut c = (1.0 - g1).cbrt() * 1.001;
            loop {
                if self.out() || c > 1e6 {
                    return None;
                }
                let ev = self.eval(&scaled(c));
                let g = Self::margin(&ev);
                if g >= 0.0 {
                    (cf, gf, evf) = (c, g, ev);
                    break;
                }
                (ci, gi) = (c, g);
                c *= (1.0 - g.max(-1e3)).cbrt() * 1.001;
            }
        }
        // safeguarded secant (Illinois) on the bracket [ci, cf]
        let (mut wi, mut wf) = (1.0, 1.0);
        let mut side = 0i32;
        while gf > 1e-6 && (cf - ci).abs() > 1e-8 * cf && !self.out() {
            let gi_w = gi * wi;
            let gf_w = gf * wf;
            let mut c = (ci * gf_w - cf * gi_w) / (gf_w - gi_w);
            let lo = ci.min(cf);
            let hi = ci.max(cf);
            if !(c > lo && c < hi) {
                c = 0.5 * (ci + cf);
            }
            let ev = self.eval(&scaled(c));
            let g = Self::margin(&ev);
            if g >= 0.0 {
                (cf, gf, evf) = (c, g, ev);
                if side == 1 {
                    wi *= 0.5;
                }
                side = 1;
                wf = 1.0;
            } else {
                (ci, gi) = (c, g);
                if side == -1 {
                    wf *= 0.5;
                }
                side = -1;
                wi = 1.0;
            }
        }
        Some((scaled(cf), evf))
    }

    /// Sequential LP in the durations from `(h, ev)` (feasible) with trust region `delta0`,
    /// until the region is below `tol` or the work reaches `cap`; returns the best durations.
    #[allow(clippy::too_many_arguments)]
    fn slp(
        &mut self,
        mut h: Vec<f64>,
        mut ev: Vec<JointEval>,
        delta0: f64,
        tol: f64,
        cap: usize,
        name: &str,
        trace: bool,
    ) -> (Vec<f64>, Vec<JointEval>) {
        let mut delta = delta0;
        while delta > tol && self.work < cap && !self.out() {
            let total = h.iter().sum::<f64>();
            let Some(h1) = Outer::step(&h, &ev, delta) else {
                break;
            };
            let mut h1 = h1;
            let mut ev1 = self.eval(&h1);
            let g1 = Outer::margin(&ev1);
            // Newton-like corrections from the (usually slightly infeasible) trial point: the
            // same linearised LP at h1 in a smaller region lands closer to the true boundary
            // than a global scaling, which would give back time in every segment
            for _ in 0..2 {
                if Outer::margin(&ev1) >= 0.0 || self.out() {
                    break;
                }
                let Some(hc) = Outer::step(&h1, &ev1, 0.5 * delta) else {
                    break;
                };
                h1 = hc;
                ev1 = self.eval(&h1);
            }
            let before = self.lps;
            // a feasible trial is kept as it is (the next step moves it to the boundary);
            // an infeasible one is scaled back to the boundary
            let r = if Outer::margin(&ev1) >= 0.0 {
                Some((h1.clone(), ev1))
            } else {
                self.to_boundary(&h1, ev1)
            };
            if trace {
                eprintln!(
                    "SLP {name} delta {delta:.2e} total {total:.6} step {:.6} g1 {g1:.3e} -> {:?} ({} LPs)",
                    h1.iter().sum::<f64>(),
                    r.as_ref()
                        .map(|(h, e)| (h.iter().sum::<f64>(), Outer::margin(e))),
                    self.lps - before
                );
            }
            match r {
                Some((h2, ev2))
                    if Outer::margin(&ev2) >= 0.0
                        && h2.iter().sum::<f64>() < total * (1.0 - 1e-10) =>
                {
                    let gain = total - h2.iter().sum::<f64>();
                    h = h2;
                    ev = ev2;
                    if gain > 1e-3 * total * delta {
                        delta = (delta * 2.0).min(0.5);
                    }
                }
                _ => delta *= 0.3,
            }
        }
        (h, ev)
    }

    /// One trust-region LP in the durations: minimise `Σ d` with every joint's linearised margin
    /// non-negative and `|d_i| ≤ Δ h_i`.
    fn step(h: &[f64], ev: &[JointEval], delta: f64) -> Option<Vec<f64>> {
        let n = h.len();
        let mut ent = Vec::new();
        let mut b = Vec::new();
        let mut row = 0;
        for e in ev {
            // −∇μᵀ d ≤ μ
            for (i, g) in e.grad.iter().enumerate() {
                if *g != 0.0 {
                    ent.push(Entry {
                        row,
                        col: i,
                        coef: -g,
                        pow: 0,
                        piece: usize::MAX,
                    });
                }
            }
            if !e.mu.is_finite() {
                return None;
            }
            b.push(e.mu);
            row += 1;
        }
        for (i, hi) in h.iter().enumerate() {
            for s in [1.0, -1.0] {
                ent.push(Entry {
                    row,
                    col: i,
                    coef: s,
                    pow: 0,
                    piece: usize::MAX,
                });
                b.push(delta * hi);
                row += 1;
            }
        }
        let a = csc(row, n, &ent, |e| e.coef);
        let p = CscMatrix::<f64>::zeros((n, n));
        let q = vec![1.0; n];
        let cones = [SupportedConeT::NonnegativeConeT(row)];
        let mut s = DefaultSolver::new(&p, &q, &a, &b, &cones, settings()).ok()?;
        s.solve();
        matches!(
            s.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
        .then(|| {
            h.iter()
                .zip(&s.solution.x)
                .map(|(hi, d)| (hi + d).max(hi * (1.0 - delta)))
                .collect()
        })
    }
}

/// A piece matters to a joint's margin when `|∂μ/∂τ|·τ` (the margin's change per relative change
/// of the piece) or the dual of one of its velocity hull rows exceeds this. The duals of the
/// margin rows sum to one (stationarity in μ), and a binding joint's `Σ τ ∂μ/∂τ` is of order
/// three (the jerk margin scales like `1 − c⁻³`), so this is small but far above the
/// interior-point noise of inactive rows.
const SENS_MIN: f64 = 1e-4;

/// Rounds of adaptive splits after the uniform levels.
const REFINE_ROUNDS: usize = 4;

/// Split the sub-pieces that restrict a joint: one round of adaptive refinement.
///
/// Only joints whose margin is nearly binding (`μ < 0.02`) are refined, and in them only pieces
/// whose duration matters (`|∂μ/∂τ|·τ` at least 1e-3 of the joint's largest). Such a piece is
/// split when
/// - its jerk is not saturated (`|u| < (1 − μ)J`) and it is not part of a zero-jerk plateau
///   (a velocity or acceleration arc: the jerk and a neighbour's both ≈ 0): the bang-bang
///   switch lies inside it; the split is placed where a switch from the left neighbour's jerk
///   to the right one's gives the same acceleration change (`θ = (u − u_R)/(u_L − u_R)`,
///   clamped to [0.2, 0.8]), else at the middle;
/// - or a velocity hull row binds (dual > 0) with a nonzero acceleration at a knot: the hull
///   over-estimates the velocity peak inside the piece, and halving tightens it fourfold.
///
/// A split keeps every old knot, so the new family contains the old one: the durations stay
/// feasible and the total cannot rise. Returns the new grids and the number of splits.
fn refine_grids(grids: &[Grid], ev: &[JointEval]) -> (Vec<Grid>, usize) {
    let mut out = Vec::with_capacity(grids.len());
    let mut splits = 0;
    for (g, e) in grids.iter().zip(ev) {
        if e.mu >= 0.02 || e.jerk.is_empty() {
            out.push(g.clone());
            continue;
        }
        let lim = 1.0 - e.mu;
        let sens = &e.sens;
        let u = &e.jerk;
        let n = u.len();
        let mut ng = Vec::with_capacity(g.len());
        let mut m = 0;
        for gi in g {
            let mut row = Vec::with_capacity(2 * gi.len());
            for &f in gi {
                let um = u[m];
                let ul = if m > 0 { u[m - 1] } else { um };
                let ur = if m + 1 < n { u[m + 1] } else { um };
                let eps = 1e-3;
                let active = sens[m] > SENS_MIN;
                let plateau = um.abs() < eps && (ul.abs() < eps || ur.abs() < eps);
                let unsat = um.abs() < lim * (1.0 - eps) && !plateau;
                let hull =
                    e.hull_dual[m] > SENS_MIN && (e.acc[m].abs() > eps || e.acc[m + 1].abs() > eps);
                let pos = e.pos_dual[m] > SENS_MIN;
                if (active && (unsat || hull)) || pos {
                    let theta = if unsat && (ul - ur).abs() > eps {
                        ((um - ur) / (ul - ur)).clamp(0.2, 0.8)
                    } else {
                        0.5
                    };
                    row.push(f * theta);
                    row.push(f * (1.0 - theta));
                    splits += 1;
                } else {
                    row.push(f);
                }
                m += 1;
            }
            ng.push(row);
        }
        out.push(ng);
    }
    (out, splits)
}

/// Hull flags of a finer grid `new` (containing `old`): every new piece inherits the flag of the
/// old piece it lies in, so a piece that needed hull rows keeps them after a split.
fn inherit_flags(old: &Grid, new: &Grid, flags: &[bool]) -> Vec<bool> {
    let mut out = Vec::new();
    let mut m_old = 0;
    for (go, gn) in old.iter().zip(new) {
        let (mut end_old, mut pos) = (0.0, 0.0);
        let mut k = 0;
        for &f in gn {
            // advance to the old piece containing the middle of this new piece
            let mid = pos + 0.5 * f;
            while k < go.len() && end_old + go[k] <= mid {
                end_old += go[k];
                k += 1;
            }
            out.push(flags[m_old + k.min(go.len() - 1)]);
            pos += f;
        }
        m_old += go.len();
    }
    out
}

/// Result of the LP design: durations, per-joint pieces and the search stages.
pub(crate) struct LpDesign {
    pub h: Vec<f64>,
    /// every joint's sub-piece grid of the returned pieces
    pub grids: Vec<Grid>,
    pub coeffs: Vec<Vec<[f64; 4]>>,
    pub stages: Vec<(String, f64)>,
    pub lps: usize,
}

/// Run the LP design from the segment durations `h0` (`None`: a per-segment guess).
pub(crate) fn design(task: &Task, h0: Option<&[f64]>, opts: &LpOptions) -> Result<LpDesign> {
    let nj = task.n_joints();
    let n = task.n_via();
    let k = opts.pieces.max(3);
    let joints: Vec<JointLp> = (0..nj).map(|j| JointLp::of(task, j)).collect();
    let guess: Vec<f64> = match h0 {
        Some(h) if h.len() == n - 1 && h.iter().all(|x| *x > 0.0 && x.is_finite()) => h.to_vec(),
        _ => (0..n - 1)
            .map(|i| {
                joints
                    .iter()
                    .map(|jl| {
                        let d = (jl.q[i + 1] - jl.q[i]).abs();
                        d / jl.v + jl.v / jl.a + jl.a / jl.j
                    })
                    .fold(1e-3, f64::max)
            })
            .collect(),
    };
    let mut levels = vec![];
    let mut kl = 6.min(k);
    while kl < k {
        levels.push(kl);
        kl *= 2;
    }
    levels.push(k);
    // stages: the uniform levels, then rounds of adaptive splits
    let nstage = levels.len() + REFINE_ROUNDS;
    let mut o = Outer {
        joints,
        grids: vec![uniform_grid(n - 1, levels[0]); nj],
        hulls: vec![vec![false; levels[0] * (n - 1)]; nj],
        lps: 0,
        work: 0,
        max_work: opts.budget.max(4 * nj * k * (n - 1)),
    };
    let infeasible =
        |msg: &str| Error::infeasible(Location::field("via_points"), format!("LP design: {msg}"));
    let ev = o.eval(&guess);
    let (mut h, mut ev) = o
        .to_boundary(&guess, ev)
        .ok_or_else(|| infeasible("no feasible scaling of the start durations"))?;
    if Outer::margin(&ev) < 0.0 {
        return Err(infeasible("no feasible start"));
    }
    let mut stages = vec![(
        format!(
            "LP design (k = {}): start durations scaled to the limits",
            levels[0]
        ),
        h.iter().sum::<f64>(),
    )];
    // OCQS_LP_TRACE=1 prints every trust-region step (diagnostics only)
    let trace = std::env::var_os("OCQS_LP_TRACE").is_some();
    let mut ev_grids = o.grids.clone();
    let mut ev_hulls = o.hulls.clone();
    let mut prev_total = f64::INFINITY;
    // stage nstage is the final polish on the last grid (tight tolerance, all that is left)
    let mut li = 0;
    while li <= nstage {
        let last = li == nstage;
        let name;
        if last {
            name = "the final grid".to_string();
        } else if li < levels.len() {
            name = format!("k = {}", levels[li]);
        } else {
            let total = h.iter().sum::<f64>();
            // a round that gained almost nothing ends the refinement
            if total > prev_total * (1.0 - 1e-6) {
                li = nstage;
                continue;
            }
            prev_total = total;
            let splits: usize;
            (o.grids, splits) = refine_grids(&o.grids, &ev);
            name = format!(
                "adaptive round {} ({splits} splits, {} pieces)",
                li + 1 - levels.len(),
                o.grids
                    .iter()
                    .map(|g| g.iter().map(Vec::len).sum::<usize>())
                    .sum::<usize>()
            );
            if splits == 0 {
                li = nstage;
                continue;
            }
        }
        if o.out() {
            break;
        }
        if li > 0 && !last {
            // every new grid contains the previous one (k doubles; a split keeps the old
            // knots), so the previous durations stay feasible; re-scale them to the finer
            // family's boundary
            if li < levels.len() {
                o.grids = vec![uniform_grid(n - 1, levels[li]); nj];
            }
            o.hulls = (0..nj)
                .map(|j| inherit_flags(&ev_grids[j], &o.grids[j], &ev_hulls[j]))
                .collect();
            let e = o.eval(&h);
            let total = h.iter().sum::<f64>();
            match o.to_boundary(&h, e) {
                // (lazily added hull rows could in principle cost a little margin; a finer
                // grid that would lengthen the motion is not taken)
                Some((h2, e2))
                    if Outer::margin(&e2) >= 0.0
                        && h2.iter().sum::<f64>() <= total * (1.0 + ROUNDING_RTOL) =>
                {
                    h = h2;
                    ev = e2;
                }
                _ => {
                    o.grids = ev_grids.clone();
                    break;
                }
            }
        }
        ev_grids = o.grids.clone();
        ev_hulls = o.hulls.clone();
        // what is left is shared equally by the remaining stages (a stage that stops early
        // leaves its share to the next ones); the final polish spends the rest
        let cap = if last {
            o.max_work
        } else {
            o.work + (o.max_work - o.work.min(o.max_work)) / (nstage + 1 - li)
        };
        let tol = if last { 1e-5 } else { 1e-2 };
        let delta0 = if li == 0 { 0.2 } else { 0.02 };
        (h, ev) = o.slp(h, ev, delta0, tol, cap, &name, trace);
        stages.push((
            format!(
                "LP design: durations by sequential LP at {name} ({} LP solves so far)",
                o.lps
            ),
            h.iter().sum::<f64>(),
        ));
        li += 1;
    }
    crate::interrupt::check()?;
    if trace {
        eprintln!(
            "banded interior point (process totals): LPs, iterations, fallbacks to clarabel {:?}",
            super::lp_ipm::STATS
        );
    }
    let coeffs = ev.into_iter().map(|e| e.coeffs).collect();
    Ok(LpDesign {
        h,
        grids: ev_grids,
        coeffs,
        stages,
        lps: o.lps,
    })
}

/// Sub-pieces per segment of the uniform grid that [`design_at`] starts from.
const FIXED_PIECES: usize = 12;

/// The LP design at **fixed** segment durations `h` (seconds): every joint's margin LP on a
/// uniform grid of [`FIXED_PIECES`], then rounds of adaptive splits of the joints whose margin is
/// negative or nearly so (`refine_grids`), until every joint is feasible. `Infeasible` naming the
/// first joint without a feasible motion when none is found (the durations are too short for it,
/// or the grid cannot represent a motion that fits).
pub(crate) fn design_at(task: &Task, h: &[f64]) -> Result<LpDesign> {
    let nj = task.n_joints();
    let nseg = task.n_via() - 1;
    let mut o = Outer {
        joints: (0..nj).map(|j| JointLp::of(task, j)).collect(),
        grids: vec![uniform_grid(nseg, FIXED_PIECES); nj],
        hulls: vec![vec![false; FIXED_PIECES * nseg]; nj],
        lps: 0,
        work: 0,
        max_work: usize::MAX,
    };
    let mut ev = o.eval(h);
    for _ in 0..REFINE_ROUNDS {
        if Outer::margin(&ev) >= 0.0 {
            break;
        }
        let (grids, splits) = refine_grids(&o.grids, &ev);
        if splits == 0 {
            break;
        }
        o.hulls = (0..nj)
            .map(|j| inherit_flags(&o.grids[j], &grids[j], &o.hulls[j]))
            .collect();
        o.grids = grids;
        ev = o.eval(h);
    }
    if let Some(j) = ev.iter().position(|e| !(e.mu >= 0.0)) {
        return Err(Error::infeasible(
            Location::field("via_times").joint(j),
            format!(
                "no motion of this joint fits the given segment durations (margin {:.3e} of its \
                 limits after {} LP solves)",
                ev[j].mu, o.lps
            ),
        ));
    }
    let total = h.iter().sum::<f64>();
    Ok(LpDesign {
        h: h.to_vec(),
        grids: o.grids,
        coeffs: ev.into_iter().map(|e| e.coeffs).collect(),
        stages: vec![("LP design at fixed durations".to_string(), total)],
        lps: o.lps,
    })
}

/// A joint's break times from the via instants `t_via` and its grid: the via instants exactly,
/// the interior knots at the cumulative fractions.
fn grid_breaks(t_via: &[f64], grid: &[Vec<f64>]) -> Vec<f64> {
    let mut br = vec![t_via[0]];
    for (i, g) in grid.iter().enumerate() {
        let (t0, t1) = (t_via[i], t_via[i + 1]);
        let mut f = 0.0;
        for &fm in &g[..g.len() - 1] {
            f += fm;
            br.push(t0 + (t1 - t0) * f);
        }
        br.push(t1);
    }
    br
}

/// The via intervals `h_i` of a constrained trajectory (its via instants are shared; joint 0's
/// are read): the start durations the LP design takes from another portfolio member.
pub(crate) fn via_intervals(traj: &Trajectory) -> Vec<f64> {
    let t: Vec<f64> = traj.via_times().iter().map(|r| r[0]).collect();
    t.windows(2).map(|w| w[1] - w[0]).collect()
}

/// Plan the constrained path with the LP design, starting from `h0` (e.g. the Lin 1983 via
/// intervals). The output is checked by the caller.
pub(crate) fn plan_lp(task: &Task, h0: Option<&[f64]>, opts: &LpOptions) -> Result<MethodOutput> {
    assemble(task, design(task, h0, opts)?)
}

/// [`design_at`] as a trajectory: the motion whose segment durations are exactly `h`.
pub(crate) fn plan_lp_at(task: &Task, h: &[f64]) -> Result<MethodOutput> {
    assemble(task, design_at(task, h)?)
}

/// The trajectory of an LP design: per-joint breaks from its grids, its pieces, via instants.
fn assemble(task: &Task, d: LpDesign) -> Result<MethodOutput> {
    let nj = task.n_joints();
    let mut t_via = vec![0.0];
    for &hi in &d.h {
        let t0 = *t_via.last().expect("non-empty");
        t_via.push(t0 + hi);
    }
    let total = *t_via.last().expect("non-empty");
    let pieces = d
        .coeffs
        .iter()
        .zip(&d.grids)
        .map(|(c, g)| Piecewise::new(grid_breaks(&t_via, g), c.clone()))
        .collect::<Result<Vec<_>>>()?;
    let via_times: Vec<Vec<f64>> = t_via.iter().map(|&t| vec![t.min(total); nj]).collect();
    let trajectory = Trajectory::new(pieces, via_times, AngleUnit::Rad)?;
    let table = (0..nj)
        .map(|j| JointRow {
            joint: j,
            compensated_time: Some(total),
            ..Default::default()
        })
        .collect();
    Ok(MethodOutput {
        trajectory,
        table,
        stages: d.stages,
        search_history: vec![],
        notes: vec![format!(
            "LP design: {:.1} jerk pieces per joint and segment (mean, adaptive grids), {} LP solves",
            d.grids
                .iter()
                .map(|g| g.iter().map(Vec::len).sum::<usize>())
                .sum::<usize>() as f64
                / (nj * d.h.len()) as f64,
            d.lps
        )],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_kinematic_spec;
    use crate::task::{BoundarySpec, LimitsSpec, TaskSpec};
    use proptest::prelude::*;

    fn joint(task: &Task, j: usize) -> JointLp {
        JointLp::of(task, j)
    }

    /// The paper's case through the whole portfolio: the output checks, the LP design is a
    /// member with a reported time below the Lin 1983 baseline, and nothing is below the floor.
    #[test]
    fn puma_lp_design_beats_the_splines() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        // debug builds use fewer pieces so the test stays quick; release uses the defaults
        let opts = if cfg!(debug_assertions) {
            LpOptions {
                pieces: 6,
                budget: 40_000,
            }
        } else {
            LpOptions::default()
        };
        let out = crate::strict::constrained::plan_with(&task, &opts).unwrap();
        crate::strict::check(&out.trajectory, &task, true).unwrap();
        let t = out.trajectory.duration();
        let t_lin = crate::lin1983::plan_lin1983(&task)
            .unwrap()
            .trajectory
            .duration();
        let floor = crate::bounds::lower_bound(&task).constrained;
        eprintln!(
            "PUMA constrained: portfolio {t:.4} s, Lin 1983 {t_lin:.4} s, floor {floor:.4} s; \
             {:?}; {:?}",
            out.stages, out.notes
        );
        assert!(t < t_lin, "{t} vs {t_lin}");
        assert!(t >= floor, "{t} below the floor {floor}");
        assert!(
            out.notes.iter().any(|n| n.contains("the LP design won")),
            "{:?}",
            out.notes
        );
    }

    /// Fixed durations: the Lin 1983 via intervals (feasible for the splines, so for the family
    /// too) and their stretch by 1.3 give a checked, verified motion with exactly those via
    /// instants; a 0.6 scale of them (below the constrained floor's total) is `Infeasible`.
    #[test]
    fn fixed_durations_are_met_exactly_or_refused() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let lin = crate::lin1983::plan_lin1983(&task).unwrap();
        let h = via_intervals(&lin.trajectory);
        for scale in [1.0, 1.3] {
            let hs: Vec<f64> = h.iter().map(|x| x * scale).collect();
            let out = crate::strict::constrained::plan_at_durations(&task, &hs).unwrap();
            let got = via_intervals(&out.trajectory);
            for (a, b) in got.iter().zip(&hs) {
                assert!((a - b).abs() <= 1e-12 * b.max(1.0), "{a} vs {b}");
            }
            crate::strict::tests::assert_verified(
                &out.trajectory,
                &task,
                crate::PathMode::Constrained,
            );
        }
        let floor = crate::bounds::lower_bound(&task).constrained;
        let total: f64 = h.iter().sum();
        let short: Vec<f64> = h.iter().map(|x| x * 0.6).collect();
        assert!(0.6 * total < floor);
        let err = crate::strict::constrained::plan_at_durations(&task, &short).unwrap_err();
        assert!(matches!(err, Error::Infeasible { .. }), "{err}");
        assert!(err.location().joint.is_some(), "{err}");
        let bad = crate::strict::constrained::plan_at_durations(&task, &h[1..]).unwrap_err();
        assert!(matches!(bad, Error::Task { .. }), "{bad}");
    }

    /// The single-segment cross-check cases `(d, V, A, J, exact)`: one rest-to-rest segment and
    /// its exact jerk-limited least time by [`crate::profile::min_time_run`].
    fn single_segment_cases() -> Vec<(f64, f64, f64, f64, f64)> {
        use crate::profile::{min_time_run, KinLimits, Side};
        [
            (10.0, 1.0, 1.0, 1.0),
            (1.0, 2.0, 1.5, 3.0),
            (0.2, 1.0, 2.0, 5.0),
            (3.0, 0.5, 4.0, 2.0),
        ]
        .into_iter()
        .map(|(d, v, a, jk)| {
            let lim = KinLimits {
                velocity: v,
                acceleration: a,
                jerk: jk,
            };
            let exact = min_time_run(Side::rest(), Side::rest(), d, &lim)
                .unwrap()
                .duration();
            (d, v, a, jk, exact)
        })
        .collect()
    }

    /// Independent cross-check on one rest-to-rest segment of one joint: the LP family's least
    /// time (bisection on the duration) is never below the exact jerk-limited optimum of
    /// [`crate::profile::min_time_run`] and within a few per cent of it.
    #[test]
    fn single_segment_is_near_the_exact_optimum() {
        for (d, v, a, jk, exact) in single_segment_cases() {
            let jl = JointLp {
                v,
                a,
                j: jk,
                range: None,
                q: vec![0.0, d],
                bnd: [0.0; 4],
                clarabel: false,
            };
            let k = 12;
            let (mut lo, mut hi) = (0.5 * exact, 2.0 * exact);
            assert!(jl.solve(&[hi], &uniform_grid(1, k)).mu >= 0.0);
            while hi - lo > 1e-6 * hi {
                let mid = 0.5 * (lo + hi);
                if jl.solve(&[mid], &uniform_grid(1, k)).mu >= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            eprintln!(
                "D {d}: LP {hi:.5} s, exact {exact:.5} s, +{:.2} %",
                (hi / exact - 1.0) * 100.0
            );
            assert!(
                hi >= exact * (1.0 - 1e-9),
                "LP {hi} below the optimum {exact}"
            );
            assert!(hi <= exact * 1.05, "LP {hi} vs optimum {exact}");
        }
    }

    /// Relative step of the central differences: the margin is accurate to the interior-point
    /// tolerance (1e-9), so a step of 1e-5·h leaves ~5e-5 of noise in the difference quotient
    /// (the size of the tolerance below); 1e-4·h leaves ~5e-6.
    const FD_STEP: f64 = 1e-4;

    /// The banded interior point of `lp_ipm` agrees with clarabel on the same LPs: margin and
    /// envelope gradient on every PUMA joint, on uniform k = 6 grids (all hull rows and lazy
    /// ones) and on the refined grids of two adaptive rounds.
    #[test]
    fn banded_interior_point_agrees_with_clarabel() {
        let (task, h, grids, _) = puma_refined();
        let h: Vec<f64> = h.iter().map(|x| x * 0.97).collect();
        let mut cases = 0;
        for j in 0..task.n_joints() {
            let mut jl = joint(&task, j);
            for g in [&grids[0][j], &grids[2][j]] {
                let n: usize = g.iter().map(Vec::len).sum();
                for all_rows in [true, false] {
                    let rows = vec![all_rows; n];
                    jl.clarabel = false;
                    let a = jl.solve_rows(&h, g, &rows);
                    jl.clarabel = true;
                    let b = jl.solve_rows(&h, g, &rows);
                    assert!(a.mu.is_finite() && b.mu.is_finite());
                    assert!(
                        (a.mu - b.mu).abs() <= 1e-8,
                        "joint {j}: μ {} vs clarabel {}",
                        a.mu,
                        b.mu
                    );
                    for (ga, gb) in a.grad.iter().zip(&b.grad) {
                        assert!(
                            (ga - gb).abs() <= 1e-6 * (1.0 + gb.abs()),
                            "joint {j}: dμ/dh {ga} vs clarabel {gb}"
                        );
                    }
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 4 * task.n_joints());
    }

    /// The envelope-theorem gradient of the margin agrees with central differences.
    #[test]
    fn gradient_matches_finite_differences() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let lin = crate::lin1983::plan_lin1983(&task).unwrap();
        let h: Vec<f64> = via_intervals(&lin.trajectory)
            .iter()
            .map(|h| h * 0.9)
            .collect();
        for j in 0..task.n_joints() {
            let jl = joint(&task, j);
            let g6 = uniform_grid(h.len(), 6);
            let e = jl.solve(&h, &g6);
            for i in 0..h.len() {
                let mut hp = h.clone();
                let eps = FD_STEP * h[i];
                hp[i] += eps;
                let mut hm = h.clone();
                hm[i] -= eps;
                let fd = (jl.solve(&hp, &g6).mu - jl.solve(&hm, &g6).mu) / (2.0 * eps);
                assert!(
                    (e.grad[i] - fd).abs() <= 1e-3 * (fd.abs() + 0.01),
                    "joint {j} segment {i}: dμ/dh {} vs {fd}",
                    e.grad[i]
                );
            }
        }
    }

    /// PUMA durations slightly inside the k = 6 boundary and every joint's grid after one and
    /// two adaptive rounds (from the uniform k = 6 evaluation there).
    fn puma_refined() -> (Task, Vec<f64>, Vec<Vec<Grid>>, Vec<Vec<JointEval>>) {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let d = design(
            &task,
            None,
            &LpOptions {
                pieces: 6,
                budget: 20_000,
            },
        )
        .unwrap();
        let h = d.h;
        let joints: Vec<JointLp> = (0..task.n_joints()).map(|j| joint(&task, j)).collect();
        let mut grids = vec![vec![uniform_grid(h.len(), 6); joints.len()]];
        let mut evs = vec![];
        for _ in 0..2 {
            let g = grids.last().unwrap();
            let ev: Vec<JointEval> = joints
                .iter()
                .zip(g)
                .map(|(jl, g)| jl.solve(&h, g))
                .collect();
            let (ng, splits) = refine_grids(g, &ev);
            assert!(splits > 0);
            evs.push(ev);
            grids.push(ng);
        }
        (task, h, grids, evs)
    }

    /// A refined grid keeps every old knot (so it contains the old family), and at the same
    /// durations no joint's margin falls; so the time never rises from one round to the next.
    #[test]
    fn refinement_contains_the_old_grid_and_never_lowers_the_margin() {
        let (task, h, grids, evs) = puma_refined();
        let mut t_via = vec![0.0];
        for hi in &h {
            t_via.push(t_via.last().unwrap() + hi);
        }
        for j in 0..task.n_joints() {
            let jl = joint(&task, j);
            for r in 0..2 {
                let old = grid_breaks(&t_via, &grids[r][j]);
                let new = grid_breaks(&t_via, &grids[r + 1][j]);
                for t in &old {
                    assert!(
                        new.iter().any(|s| (s - t).abs() <= 1e-12 * t_via[h.len()]),
                        "joint {j} round {r}: knot {t} lost"
                    );
                }
                for g in &grids[r + 1][j] {
                    assert!((g.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                    assert!(g.iter().all(|f| *f > 0.0));
                }
                let mu_new = jl.solve(&h, &grids[r + 1][j]).mu;
                assert!(
                    mu_new >= evs[r][j].mu - 1e-7,
                    "joint {j} round {r}: margin {} -> {mu_new}",
                    evs[r][j].mu
                );
            }
        }
        // the whole design: every stage's total is at most the previous one's
        let d = design(&task, None, &LpOptions::default()).unwrap();
        for w in d.stages.windows(2) {
            assert!(w[1].1 <= w[0].1 * (1.0 + 1e-12), "{:?}", d.stages);
        }
    }

    /// The envelope-theorem gradient agrees with central differences on refined
    /// (non-uniform, per-joint) grids too.
    #[test]
    fn gradient_matches_finite_differences_on_refined_grids() {
        let (task, h, grids, _) = puma_refined();
        // slightly inside the boundary so that the duals are unique
        let h: Vec<f64> = h.iter().map(|x| x * 0.97).collect();
        for j in 0..task.n_joints() {
            let jl = joint(&task, j);
            let g = &grids[2][j];
            let e = jl.solve(&h, g);
            for i in 0..h.len() {
                let eps = FD_STEP * h[i];
                let mut hp = h.clone();
                hp[i] += eps;
                let mut hm = h.clone();
                hm[i] -= eps;
                let fd = (jl.solve(&hp, g).mu - jl.solve(&hm, g).mu) / (2.0 * eps);
                assert!(
                    (e.grad[i] - fd).abs() <= 1e-3 * (fd.abs() + 0.01),
                    "joint {j} segment {i}: dμ/dh {} vs {fd}",
                    e.grad[i]
                );
            }
        }
    }

    /// One rest-to-rest segment through the whole design: never below the exact optimum of
    /// [`crate::profile::min_time_run`], and the adaptive grid brings it within 0.5 %.
    #[test]
    fn single_segment_design_is_near_the_exact_optimum() {
        for (d, v, a, jk, exact) in single_segment_cases() {
            let task = Task::new(TaskSpec {
                angle_unit: "rad".into(),
                via_points: vec![vec![0.0], vec![d]],
                limits: LimitsSpec {
                    velocity: vec![v],
                    acceleration: vec![a],
                    jerk: vec![jk],
                    ..Default::default()
                },
                ..Default::default()
            })
            .unwrap();
            let out = plan_lp(&task, None, &LpOptions::default()).unwrap();
            crate::strict::check(&out.trajectory, &task, true).unwrap();
            let t = out.trajectory.duration();
            eprintln!(
                "D {d}: design {t:.5} s, exact {exact:.5} s, +{:.3} %",
                (t / exact - 1.0) * 100.0
            );
            assert!(
                t >= exact * (1.0 - 1e-9),
                "design {t} below the optimum {exact}"
            );
            assert!(t <= exact * 1.005, "design {t} vs optimum {exact}");
        }
    }

    /// Lazily added velocity hull rows: the margin is at least the all-rows margin (fewer
    /// rows), and the velocity is still within the scaled limit exactly on every piece
    /// (interior extrema included), on a velocity-limited segment and on every PUMA joint.
    #[test]
    fn lazy_hull_rows_keep_the_velocity_exact() {
        let one = JointLp {
            v: 1.0,
            a: 1.0,
            j: 1.0,
            range: None,
            q: vec![0.0, 10.0],
            bnd: [0.0; 4],
            clarabel: false,
        };
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let lin = crate::lin1983::plan_lin1983(&task).unwrap();
        let h: Vec<f64> = via_intervals(&lin.trajectory)
            .iter()
            .map(|h| h * 0.9)
            .collect();
        let mut cases = vec![(one, vec![12.3], uniform_grid(1, 5))];
        for j in 0..task.n_joints() {
            cases.push((joint(&task, j), h.clone(), uniform_grid(h.len(), 6)));
        }
        let mut added = 0;
        for (jl, h, g) in &cases {
            let full = jl.solve(h, g);
            let n = g.iter().map(Vec::len).sum();
            let mut flags = vec![false; n];
            let (e, solves) = jl.solve_lazy(h, g, &mut flags);
            added += solves - 1;
            assert!(
                e.mu >= full.mu - 1e-7,
                "lazy {} vs all rows {}",
                e.mu,
                full.mu
            );
            let vmax = (1.0 - e.mu) * jl.v * (1.0 + 1e-7);
            let mut t_via = vec![0.0];
            for hi in h {
                t_via.push(t_via.last().unwrap() + hi);
            }
            let br = grid_breaks(&t_via, g);
            for (m, c) in e.coeffs.iter().enumerate() {
                let tau = br[m + 1] - br[m];
                let mut peak = c[1]
                    .abs()
                    .max((c[1] + 2.0 * c[2] * tau + 3.0 * c[3] * tau * tau).abs());
                if c[3] != 0.0 {
                    let s = -c[2] / (3.0 * c[3]);
                    if s > 0.0 && s < tau {
                        peak = peak.max((c[1] + 2.0 * c[2] * s + 3.0 * c[3] * s * s).abs());
                    }
                }
                assert!(peak <= vmax, "piece {m}: |v| {peak} over {vmax}");
            }
        }
        // the velocity-limited segment needs some rows
        assert!(added > 0);
    }

    fn small_task() -> impl Strategy<Value = TaskSpec> {
        (1usize..=4, 2usize..=6, any::<bool>(), any::<bool>()).prop_flat_map(
            |(nj, nv, bnd, rng)| {
                (
                    prop::collection::vec(prop::collection::vec(-3.0f64..3.0, nj), nv),
                    prop::collection::vec((0.1f64..10.0, 0.1f64..10.0, 0.1f64..10.0), nj),
                    prop::collection::vec(
                        (-0.5f64..0.5, -0.3f64..0.3, -0.5f64..0.5, -0.3f64..0.3),
                        nj,
                    ),
                )
                    .prop_map(move |(via, lims, b)| {
                        let f = if bnd { 1.0 } else { 0.0 };
                        let bv = |sel: fn(&(f64, f64, f64, f64)) -> f64,
                                  l: fn(&(f64, f64, f64)) -> f64| {
                            Some(
                                b.iter()
                                    .zip(&lims)
                                    .map(|(b, lm)| f * sel(b) * l(lm))
                                    .collect(),
                            )
                        };
                        // a position range just around the via values (it binds) or none
                        let position = rng.then(|| {
                            (0..nj)
                                .map(|j| {
                                    let lo = via.iter().map(|p| p[j]).fold(f64::INFINITY, f64::min);
                                    let hi =
                                        via.iter().map(|p| p[j]).fold(f64::NEG_INFINITY, f64::max);
                                    [lo - 0.02, hi + 0.02]
                                })
                                .collect()
                        });
                        TaskSpec {
                            angle_unit: "rad".into(),
                            via_points: via.clone(),
                            limits: LimitsSpec {
                                velocity: lims.iter().map(|l| l.0).collect(),
                                acceleration: lims.iter().map(|l| l.1).collect(),
                                jerk: lims.iter().map(|l| l.2).collect(),
                                position,
                                ..Default::default()
                            },
                            boundary: BoundarySpec {
                                start_velocity: bv(|b| b.0, |l| l.0),
                                start_acceleration: bv(|b| b.1, |l| l.1),
                                end_velocity: bv(|b| b.2, |l| l.0),
                                end_acceleration: bv(|b| b.3, |l| l.1),
                            },
                            ..Default::default()
                        }
                    })
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(50))]
        /// Every LP design output passes the exact check and lies above the jerk floor; a task
        /// it cannot plan is an `Infeasible` error, never a bad trajectory.
        #[test]
        fn lp_outputs_pass_the_exact_check(spec in small_task()) {
            let task = Task::new(spec).unwrap();
            let opts = LpOptions { pieces: 5, budget: 5_000 };
            match plan_lp(&task, None, &opts) {
                Ok(out) => {
                    let r = crate::strict::check(&out.trajectory, &task, true);
                    prop_assert!(r.is_ok(), "{r:?}");
                    let floor = crate::bounds::lower_bound(&task).constrained;
                    prop_assert!(out.trajectory.duration() >= floor * (1.0 - 1e-9));
                    // re-integrated exactly (as the portfolio does), it passes the exact check
                    // and then the verifier — or the check refuses it: on rare tasks the LP's
                    // residuals need a jerk correction larger than its tightening (seen: jerk
                    // 4.6e-5 and acceleration 8.9e-5 over a 0.1 limit), and the portfolio then
                    // drops the member (docs/strict.md §4b); never a bad trajectory unnoticed
                    let exact = crate::strict::polish::exact_continuity(&out.trajectory, &task);
                    prop_assert!(exact.is_ok(), "{exact:?}");
                    let exact = exact.unwrap();
                    if crate::strict::check(&exact, &task, true).is_ok() {
                        let v = crate::verify::verify(&exact, &task, &crate::verify::VerifyOptions {
                            path: crate::units::PathMode::Constrained,
                            ..Default::default()
                        }).unwrap();
                        prop_assert!(v.ok, "{:?}", v.violations);
                    }
                }
                Err(Error::Infeasible { .. }) => {}
                Err(e) => prop_assert!(false, "{e}"),
            }
        }
    }
}
#[cfg(test)]
#[test]
#[ignore = "manual trace: K, M, OCQS_LP_TRACE"]
fn zz_trace() {
    let task = Task::new(crate::examples::puma600_kinematic_spec()).unwrap();
    let lin = crate::lin1983::plan_lin1983(&task).unwrap();
    let h0 = via_intervals(&lin.trajectory);
    let k: usize = std::env::var("K")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(6);
    let m: usize = std::env::var("M")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600);
    let start = std::env::var("START").unwrap_or_default();
    let h0: Option<Vec<f64>> = match start.as_str() {
        "guess" => None,
        "profile" => {
            let p =
                crate::strict::constrained::plan_profiles(&task, Some(&lin.trajectory)).unwrap();
            Some(via_intervals(&p.trajectory))
        }
        "uniform" => Some(vec![1.0; h0.len()]),
        _ => Some(h0),
    };
    eprintln!("start {h0:?}");
    let out = plan_lp(
        &task,
        h0.as_deref(),
        &LpOptions {
            pieces: k,
            budget: m,
        },
    )
    .unwrap();
    let t: Vec<f64> = out.trajectory.via_times().iter().map(|r| r[0]).collect();
    eprintln!(
        "final h {:?}",
        t.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>()
    );
    eprintln!("{:?}", out.stages);
    crate::strict::check(&out.trajectory, &task, true).unwrap();
}

/// Manual measurement (not a timed test): the constrained portfolio on PUMA 600 and on a
/// deterministic random 20-via, 6-joint task; times, wall clock and the verifier's verdict.
/// `cargo test --release -p ocqs-core --lib zz_bench -- --ignored --nocapture`
#[cfg(test)]
#[test]
#[ignore = "manual measurement"]
fn zz_bench() {
    use crate::task::{LimitsSpec, TaskSpec};
    use crate::{verify, PathMode, VerifyOptions};
    let mut g = 2024u64;
    let mut rnd = |lo: f64, hi: f64| {
        g = g
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((g >> 11) as f64 / (1u64 << 53) as f64)
    };
    let (nj, nv) = (6, 20);
    let via = (0..nv)
        .map(|_| (0..nj).map(|_| rnd(-3.0, 3.0)).collect())
        .collect();
    let mut lim = || (0..nj).map(|_| rnd(0.5, 5.0)).collect::<Vec<f64>>();
    let (v, a, j) = (lim(), lim(), lim());
    let random = Task::new(TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        limits: LimitsSpec {
            velocity: v,
            acceleration: a,
            jerk: j,
            ..Default::default()
        },
        ..Default::default()
    })
    .unwrap();
    let puma = Task::new(crate::examples::puma600_kinematic_spec()).unwrap();
    let vopts = VerifyOptions {
        path: PathMode::Constrained,
        ..Default::default()
    };
    for (name, task) in [("PUMA 600", &puma), ("random 20 via, 6 joints", &random)] {
        let t0 = std::time::Instant::now();
        let mut o = LpOptions::default();
        if let Some(b) = std::env::var("M").ok().and_then(|s| s.parse().ok()) {
            o.budget = b;
        }
        if let Some(k) = std::env::var("K").ok().and_then(|s| s.parse().ok()) {
            o.pieces = k;
        }
        let out = crate::strict::constrained::plan_with(task, &o).unwrap();
        let wall = t0.elapsed().as_secs_f64();
        crate::strict::check(&out.trajectory, task, true).unwrap();
        let ok = verify(&out.trajectory, task, &vopts).unwrap().ok;
        eprintln!(
            "{name}: {:.4} s (jerk floor {:.4} s), verified {ok}, plan() {wall:.2} s wall; {:?}",
            out.trajectory.duration(),
            crate::bounds::lower_bound(task).jerk,
            out.notes
        );
        for (s, t) in &out.stages {
            eprintln!("  {s}: {t:.4}");
        }
    }
}

/// Manual measurement (not a timed test): wall time of each constrained portfolio member on
/// PUMA 600 (`cargo test --release -p ocqs-core --lib zz_members -- --ignored --nocapture`).
#[cfg(test)]
#[test]
#[ignore = "manual measurement"]
fn zz_members() {
    use std::time::Instant;
    let task = Task::new(crate::examples::puma600_kinematic_spec()).unwrap();
    let reps = 5;
    for _ in 0..2 {
        let t0 = Instant::now();
        let mut lin = None;
        for _ in 0..reps {
            lin = Some(crate::lin1983::plan_lin1983(&task).unwrap());
        }
        let t_lin = t0.elapsed().as_secs_f64() / reps as f64;
        let lin = lin.unwrap();
        let t0 = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(
                crate::strict::constrained::plan_profiles(&task, Some(&lin.trajectory)).unwrap(),
            );
        }
        let t_prof = t0.elapsed().as_secs_f64() / reps as f64;
        let h0 = via_intervals(&lin.trajectory);
        let t0 = Instant::now();
        let mut out = None;
        for _ in 0..reps {
            out = Some(plan_lp(&task, Some(&h0), &LpOptions::default()).unwrap());
        }
        let t_lp = t0.elapsed().as_secs_f64() / reps as f64;
        let out = out.unwrap();
        let t0 = Instant::now();
        for _ in 0..reps {
            let e = crate::strict::polish::exact_continuity(&out.trajectory, &task).unwrap();
            crate::strict::check(&e, &task, true).unwrap();
        }
        let t_pol = t0.elapsed().as_secs_f64() / reps as f64;
        eprintln!(
            "Lin 1983 {:.1} ms, profile design {:.1} ms, LP design {:.1} ms ({:.4} s, {:?}), \
             polish + check {:.2} ms",
            t_lin * 1e3,
            t_prof * 1e3,
            t_lp * 1e3,
            out.trajectory.duration(),
            out.notes,
            t_pol * 1e3
        );
    }
}

/// Manual experiment (not a timed test): the LP design on PUMA 600 from random start
/// durations (the Lin 1983 via intervals times `exp(U(−S, S))` per segment), to see whether
/// other basins of the outer problem exist. `N` starts, spread `S`, options `K`, `M`.
/// `N=30 S=0.7 cargo test --release -p ocqs-core --lib zz_multistart -- --ignored --nocapture`
#[cfg(test)]
#[test]
#[ignore = "manual experiment"]
fn zz_multistart() {
    use rayon::prelude::*;
    let task = Task::new(crate::examples::puma600_kinematic_spec()).unwrap();
    let lin = crate::lin1983::plan_lin1983(&task).unwrap();
    let h_lin = via_intervals(&lin.trajectory);
    let env = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (n, s) = (env("N", 30.0) as usize, env("S", 0.7));
    let opts = LpOptions {
        pieces: env("K", 6.0) as usize,
        budget: env("M", 40_000.0) as usize,
    };
    let mut g = 77u64;
    let starts: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            h_lin
                .iter()
                .map(|h| {
                    g = g
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let u = (g >> 11) as f64 / (1u64 << 53) as f64;
                    h * (s * (2.0 * u - 1.0)).exp()
                })
                .collect()
        })
        .collect();
    let res: Vec<(usize, f64, Vec<f64>, usize)> = starts
        .par_iter()
        .enumerate()
        .map(|(i, h0)| match design(&task, Some(h0), &opts) {
            Ok(d) => (i, d.h.iter().sum::<f64>(), d.h, d.lps),
            Err(_) => (i, f64::NAN, vec![], 0),
        })
        .collect();
    for (i, tot, h, lps) in &res {
        let hs: Vec<String> = h.iter().map(|x| format!("{x:.3}")).collect();
        eprintln!(
            "start {i:2}: total {tot:.4} s, {lps} LPs, h [{}]",
            hs.join(", ")
        );
    }
    let best = res.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    eprintln!("lin start h {h_lin:?}; best {best:.4} s");
}

/// Manual experiment: the LP design from the Lin 1983 intervals vs from the unconstrained strict
/// plan's per-segment slowest joint, on random tasks. `N` tasks.
#[cfg(test)]
#[test]
#[ignore = "manual experiment"]
fn zz_seed_from_unconstrained() {
    use crate::task::{LimitsSpec, TaskSpec};
    use rayon::prelude::*;
    let mut g = 99u64;
    let mut rnd = move || {
        g = g
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (g >> 11) as f64 / (1u64 << 53) as f64
    };
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let tasks: Vec<Task> = (0..n)
        .map(|_| {
            let nj = 1 + (rnd() * 6.0) as usize;
            let nv = 3 + (rnd() * 10.0) as usize;
            let via = (0..nv)
                .map(|_| (0..nj).map(|_| -3.0 + 6.0 * rnd()).collect())
                .collect();
            let mut lim = || {
                (0..nj)
                    .map(|_| (0.1f64.ln() + rnd() * 100f64.ln()).exp())
                    .collect::<Vec<f64>>()
            };
            let (v, a, j) = (lim(), lim(), lim());
            Task::new(TaskSpec {
                angle_unit: "rad".into(),
                via_points: via,
                limits: LimitsSpec {
                    velocity: v,
                    acceleration: a,
                    jerk: j,
                    ..Default::default()
                },
                ..Default::default()
            })
            .unwrap()
        })
        .collect();
    let rows: Vec<String> = tasks
        .par_iter()
        .enumerate()
        .map(|(i, task)| {
            let opts = LpOptions::default();
            let lin = crate::lin1983::plan_lin1983(task).unwrap();
            let h_lin = via_intervals(&lin.trajectory);
            let un = super::unconstrained::plan(task).unwrap();
            let vt = un.trajectory.via_times();
            let bind = (0..task.n_joints())
                .max_by(|&x, &y| {
                    let f = |j: usize| un.table[j].minimized_time.unwrap_or(0.0);
                    f(x).total_cmp(&f(y))
                })
                .unwrap();
            let h_un: Vec<f64> = (0..task.n_via() - 1)
                .map(|s| (vt[s + 1][bind] - vt[s][bind]).max(1e-3))
                .collect();
            let a = design(task, Some(&h_lin), &opts).map(|d| d.h.iter().sum::<f64>());
            let b = design(task, Some(&h_un), &opts).map(|d| d.h.iter().sum::<f64>());
            let (a, b) = (a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN));
            format!(
                "task {i:2} ({} joints, {} via): from Lin {a:.4}, from unconstrained {b:.4} ({:+.2} %), unconstrained plan {:.4}, constrained floor {:.4}",
                task.n_joints(),
                task.n_via(),
                100.0 * (b / a - 1.0),
                un.trajectory.duration(),
                crate::bounds::lower_bound(task).constrained
            )
        })
        .collect();
    for r in rows {
        eprintln!("{r}");
    }
}
