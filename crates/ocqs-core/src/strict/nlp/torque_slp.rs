//! The torque-aware full-space design (issue 14, beyond the paper): the problem of `problem.rs`
//! with the torque rows of `torque_rows.rs`, solved by **sequential linear programming** from a
//! kinematically feasible constrained trajectory.
//!
//! A torque row couples every joint of its segment, which the block elimination of `kkt.rs`
//! does not allow, so this design solves each linearisation as one sparse LP (clarabel) over
//! the steps `Δ = (Δĥ, Δz, Δu)`, with the classic ℓ1 exact-penalty trust-region method
//! (Fletcher's Sℓ1QP with a zero Hessian):
//!
//! ```text
//! minimise   Σ_s Δĥ_s + ρ Σ_r e_r
//! subject to |c_r + ∇c_r·Δ| ≤ e_r                       (end conditions)
//!            lo_r − e_r ≤ d_r + ∇d_r·Δ ≤ hi_r + e_r     (kinematic and torque rows)
//!            box bounds of ĥ, z, u;  |Δ_i| ≤ r (ĥ: r·ĥ_s)    (trust region)
//! ```
//!
//! A step is taken when the merit `φ = Σĥ + ρ·(violation)` falls by at least [`ACCEPT`] of what
//! the LP predicted; the radius grows after good steps and shrinks after poor ones. Every row
//! is linear in the block variables for fixed durations, so a step is wrong only through its
//! products with `Δĥ` and through the torque's curvature. A step that would be rejected because
//! the rows at the trial point are violated more than the LP's model predicted gets one
//! second-order correction (`torque_soc.rs`; Nocedal & Wright, Numerical Optimization, 2nd ed.,
//! §18.3) before the radius shrinks.
//!
//! The start is any constrained trajectory with constant jerk per piece (the kinematic design's
//! output): on the union of its joints' breaks in each segment it is exactly representable, so
//! the first point meets every kinematic row and only the torque rows are violated.

use super::ipm::{local_map, Layout};
use super::problem::{Grids, HullSets, Problem};
use super::torque_rows::{LinearRow, TorqueRows};
use super::transcription::Hulls;
use super::NlpDesign;
use crate::error::{Error, Location, Result};
use crate::options::DEFAULT_TORQUE_RATE;
use crate::strict::constrained::{csc_triplets, lp_settings};
use crate::strict::torque::{peaks_above, TorqueLimits};
use crate::task::Task;
use crate::trajectory::Trajectory;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Torque rows are no further apart than `1/MIN_INSTANTS` of their segment (besides sitting at
/// every joint's knots), so a segment has at least this many.
pub(super) const MIN_INSTANTS: usize = 16;
/// Relative margin of the torque rows below the limits (the torque between knots may exceed the
/// knots' values; the planner's torque stage removes what is left by scaling).
pub(super) const TORQUE_MARGIN: f64 = 5e-3;
/// Accept a step when the merit falls by at least this share of the predicted fall.
const ACCEPT: f64 = 0.1;
/// Grow the radius after a step whose actual fall is at least this share of the predicted.
const GOOD: f64 = 0.75;
/// Radius of the first step (normalised units).
const RADIUS0: f64 = 0.1;
/// The largest radius. Small, because an LP holds only the sides of the rows that a step inside
/// the radius can reach: at a larger radius the LPs grow more than their count falls, and the
/// work of the design (nonzeros × interior-point iterations, summed) with them (docs/strict.md
/// §5b, the torque suite).
const RADIUS_MAX: f64 = 0.2;
/// Stop when the radius falls below this.
const RADIUS_MIN: f64 = 1e-9;
/// Penalty weight of the first LP, its growth, and its cap.
const RHO0: f64 = 10.0;
const RHO_GROWTH: f64 = 10.0;
const RHO_MAX: f64 = 1e6;
/// A point whose total violation (normalised units) is below this is feasible.
const FEASIBLE: f64 = 1e-9;
/// Converged when the predicted fall of the merit is below this share of the time.
const STATIONARY: f64 = 1e-9;
/// Done when feasible and the predicted fall of the merit is below this share of the time (the
/// time cannot fall by more than the linear model promises to first order).
const DONE: f64 = 1e-7;
/// Done also when the violation is below this and the step moves the time by less than [`DONE`]
/// of it: near the solution each step's linearisation error and the LP solver's tolerances
/// (summed over thousands of rows) leave a violation of about this order, so [`FEASIBLE`] may
/// never be reached while the steps no longer move the time (the output is re-integrated
/// exactly and checked, and [`USABLE`] is far larger).
const NEARLY_FEASIBLE: f64 = 1e-7;
/// A point whose violation is below this when the trust radius has collapsed there is handed
/// on as it is, instead of raising the penalty weight and searching again from the first
/// radius: its residual is of the order [`NEARLY_FEASIBLE`] stops at, which the exact
/// re-integration closes within [`ROOM`] (docs/strict.md §5b: on the torque-aware unconstrained
/// experiment the searches after such a collapse took more than half of its LPs and never
/// moved the point).
const CLOSABLE: f64 = 1e-6;
/// The largest violation (normalised, ℓ1 over every row) of a point the design still hands on:
/// the output is re-integrated exactly and checked, and the torque stage scans it, so this only
/// bounds how far the re-integration has to move a point the LPs left short of feasible.
const USABLE: f64 = 1e-4;
/// LP solves at most (over every refinement round).
pub(super) const MAX_LPS: usize = 300;
/// Solves again after adding instants where the torque between the rows exceeds
/// `1 − TORQUE_MARGIN/2`, at most this many times.
const REFINE_ROUNDS: usize = 4;
/// Relative room left inside every kinematic limit (the jerk bounds, the via states' boxes and
/// the rows of velocity, acceleration and position): the exact re-integration of the output
/// (`strict::polish`) corrects the jerks, and so the motion, by about the end conditions'
/// residual, which after a sequential LP that stopped short is larger than the verifier's
/// relative tolerance.
const ROOM: f64 = 1e-5;

/// A linear row over `x`: value and gradient entries.
type Lin = LinearRow;

/// Each joint's breaks inside each segment of `traj`, as fractions of the segment: the grids on
/// which `traj` (constant jerk per piece) is exactly a point of the problem.
fn joint_grids(traj: &Trajectory, t_via: &[f64]) -> Grids {
    traj.joints()
        .iter()
        .map(|pw| {
            (0..t_via.len() - 1)
                .map(|s| {
                    let (t0, t1) = (t_via[s], t_via[s + 1]);
                    let h = t1 - t0;
                    let mut frac = Vec::new();
                    let mut last = 0.0;
                    let cuts = pw.breaks().iter().copied().filter(|&t| t > t0 && t < t1);
                    for c in cuts.map(|t| (t - t0) / h).chain([1.0]) {
                        if c - last > 0.0 {
                            frac.push(c - last);
                            last = c;
                        }
                    }
                    let sum: f64 = frac.iter().sum();
                    frac.iter().map(|f| f / sum).collect()
                })
                .collect()
        })
        .collect()
}

/// The problem on the grids of `traj` (every hull row on) and `traj` as its point.
pub(super) fn start_from(task: &Task, traj: &Trajectory) -> (Problem, Vec<f64>) {
    let nj = task.n_joints();
    let t_via: Vec<f64> = traj.via_times().iter().map(|r| r[0]).collect();
    let nseg = t_via.len() - 1;
    let grids = joint_grids(traj, &t_via);
    let has_range = task.limits().position.is_some();
    let hulls: HullSets = grids
        .iter()
        .map(|g| {
            g.iter()
                .map(|f| Hulls {
                    velocity: vec![true; f.len()],
                    position: vec![has_range; f.len()],
                })
                .collect()
        })
        .collect();
    let time = t_via[nseg] / nseg as f64;
    let p = Problem::new(task, &grids, &hulls, time);
    let lay = Layout::of(&p);
    let mut x = vec![0.0; lay.s];
    for s in 0..nseg {
        x[lay.h + s] = (t_via[s + 1] - t_via[s]) / time;
    }
    for i in 0..=nseg {
        for j in 0..nj {
            let z = lay.z + p.z_index(i, j);
            let sc = &p.scales[j];
            if p.z_free(i) {
                x[z] = traj.joint(j).eval(t_via[i], 1) / sc.v;
                x[z + 1] = traj.joint(j).eval(t_via[i], 2) / sc.a;
            } else {
                let bnd = p.boundary[j];
                let o = if i == 0 { 0 } else { 2 };
                x[z] = bnd[o];
                x[z + 1] = bnd[o + 1];
            }
        }
    }
    for b in &p.blocks {
        let (t0, h) = (t_via[b.seg], t_via[b.seg + 1] - t_via[b.seg]);
        let mut f = 0.0;
        for (m, fm) in b.frac.iter().enumerate() {
            let mid = t0 + h * (f + fm / 2.0);
            x[lay.u + b.u_off + m] = traj.joint(b.joint).eval(mid, 3) / p.scales[b.joint].j;
            f += fm;
        }
    }
    let (lo, hi) = box_bounds(&p, &lay);
    for (i, xi) in x.iter_mut().enumerate() {
        *xi = xi.clamp(lo[i], hi[i]);
    }
    (p, x)
}

/// `[lo, hi]` with [`ROOM`] left inside it at both ends (as it is when unbounded).
fn inside(lo: f64, hi: f64) -> (f64, f64) {
    let room = ROOM * (hi - lo) / 2.0;
    if room.is_finite() {
        (lo + room, hi - room)
    } else {
        (lo, hi)
    }
}

/// Bounds of `x = (ĥ, z, u)`: the fixed via states have `lo = hi`, the free ones and the jerks
/// keep [`ROOM`] inside their limits.
fn box_bounds(p: &Problem, lay: &Layout) -> (Vec<f64>, Vec<f64>) {
    let (mut lo, mut hi) = super::ipm::bounds(p, lay);
    lo.truncate(lay.s);
    hi.truncate(lay.s);
    for i in lay.z..lay.s {
        (lo[i], hi[i]) = inside(lo[i], hi[i]);
    }
    for i in [0, p.nseg] {
        for j in 0..p.nj {
            let z = lay.z + p.z_index(i, j);
            let bnd = p.boundary[j];
            let o = if i == 0 { 0 } else { 2 };
            lo[z..z + 2].copy_from_slice(&bnd[o..o + 2]);
            hi[z..z + 2].copy_from_slice(&bnd[o..o + 2]);
        }
    }
    (lo, hi)
}

/// The rows at a point: end conditions (equalities) and ranged rows (kinematic, then torque).
pub(super) struct Rows {
    pub ends: Vec<Lin>,
    pub ranged: Vec<(Lin, f64, f64)>,
}

impl Rows {
    /// ℓ1 violation of the rows.
    fn violation(&self) -> f64 {
        let e: f64 = self.ends.iter().map(|r| r.value.abs()).sum();
        let d: f64 = self
            .ranged
            .iter()
            .map(|(r, lo, hi)| (r.value - hi).max(lo - r.value).max(0.0))
            .sum();
        e + d
    }
}

/// The kinematic rows of every block at `x` (with gradients when `grads`).
fn kinematic_rows(p: &Problem, lay: &Layout, x: &[f64], grads: bool, out: &mut Rows) {
    for b in &p.blocks {
        let map: Vec<usize> = local_map(p, lay, b).collect();
        let w: Vec<f64> = map.iter().map(|&i| x[i]).collect();
        let hh = x[lay.h + b.seg];
        let hp = [1.0, hh, hh * hh, hh * hh * hh];
        let lin = |poly: &super::transcription::Poly| {
            if !grads {
                return Lin {
                    value: poly.value(&hp, &w),
                    grad: vec![],
                };
            }
            let mut grad = Vec::with_capacity(poly.terms.len() + 1);
            let (value, dh) = poly.gradient(&hp, &w, |v, d| grad.push((map[v], d)));
            grad.push((lay.h + b.seg, dh));
            Lin { value, grad }
        };
        out.ends.extend(b.rows.ends.iter().map(lin));
        out.ranged.extend(b.rows.rows.iter().map(|r| {
            let (lo, hi) = inside(r.lo, r.hi);
            (lin(&r.poly), lo, hi)
        }));
    }
}

/// One LP's step `d` at a point with merit `phi`: the LP's merit at `d` and the fall of the
/// merit it predicts.
struct LpStep {
    d: Vec<f64>,
    model_at: f64,
    phi: f64,
    pred: f64,
}

/// A step judged on the true merit: the point to take if accepted, its ratio of actual to
/// predicted fall, and the ratio of the second-order correction when one was solved.
struct Judged {
    x: Vec<f64>,
    ratio: f64,
    soc: Option<f64>,
}

/// The design's state: problem, rows, the robot's evaluator.
struct Slp<'a> {
    p: &'a Problem,
    lay: Layout,
    torque: TorqueRows,
    ev: Box<dyn crate::task::TorqueEvaluator + 'a>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Σ nonzeros × interior-point iterations of the LPs solved so far.
    work: u64,
}

impl Slp<'_> {
    fn rows(&mut self, x: &[f64], grads: bool) -> Rows {
        let mut rows = Rows {
            ends: vec![],
            ranged: vec![],
        };
        kinematic_rows(self.p, &self.lay, x, grads, &mut rows);
        let b = self.torque.bound;
        if grads {
            let lin = self
                .torque
                .linearise(self.p, &self.lay, x, self.ev.as_mut());
            rows.ranged.extend(lin.into_iter().map(|r| (r, -b, b)));
        } else {
            let vals = self.torque.values(self.p, &self.lay, x, self.ev.as_mut());
            rows.ranged.extend(vals.into_iter().map(|value| {
                (
                    Lin {
                        value,
                        grad: vec![],
                    },
                    -b,
                    b,
                )
            }));
        }
        rows
    }

    fn time(&self, x: &[f64]) -> f64 {
        x[self.lay.h..self.lay.h + self.p.nseg].iter().sum()
    }

    /// The merit `Σĥ + ρ·violation` at `x` with rows `rows`.
    fn merit(&self, x: &[f64], rows: &Rows, rho: f64) -> f64 {
        self.time(x) + rho * rows.violation()
    }

    /// The step `lp` from `x` (rows `rows`) judged on the true merit. When it would be rejected
    /// and the rows at the trial point are violated more than the LP's model predicted, one
    /// second-order correction is solved (`torque_soc.rs`; when `soc_allowed`) and the better of
    /// the two steps is kept, both judged against the first LP's predicted fall (Nocedal &
    /// Wright, Numerical Optimization, 2nd ed., §18.3).
    fn judge(
        &mut self,
        x: &[f64],
        rows: &Rows,
        lp: &LpStep,
        r: f64,
        rho: f64,
        soc_allowed: bool,
    ) -> Judged {
        let (xn, trial) = self.trial(x, &lp.d);
        let ratio = (lp.phi - self.merit(&xn, &trial, rho)) / lp.pred;
        let model_violation = (lp.model_at - self.time(&lp.d)) / rho;
        let mut out = Judged {
            x: xn,
            ratio,
            soc: None,
        };
        if ratio >= ACCEPT || trial.violation() <= model_violation || !soc_allowed {
            return out;
        }
        let taken: Vec<f64> = out.x.iter().zip(x).map(|(a, b)| a - b).collect();
        let corrected = super::torque_soc::corrected(rows, &trial, &taken);
        let Some((dc, _)) = self.step(x, &corrected, r, rho) else {
            out.soc = Some(f64::NEG_INFINITY);
            return out;
        };
        let (xc, trial_c) = self.trial(x, &dc);
        let ratio_c = (lp.phi - self.merit(&xc, &trial_c, rho)) / lp.pred;
        out.soc = Some(ratio_c);
        if ratio_c > ratio {
            (out.x, out.ratio) = (xc, ratio_c);
        }
        out
    }

    /// The point `x + d` inside the box bounds, and its rows' values.
    fn trial(&mut self, x: &[f64], d: &[f64]) -> (Vec<f64>, Rows) {
        let xn: Vec<f64> = x
            .iter()
            .zip(d)
            .enumerate()
            .map(|(i, (a, b))| (a + b).clamp(self.lo[i], self.hi[i]))
            .collect();
        let rows = self.rows(&xn, false);
        (xn, rows)
    }

    /// The LP of the linearisation `rows` at `x` with radius `r` and weight `rho`: the step
    /// and the LP's merit at it (`Σ Δĥ + ρ Σ e`), or `None` when the LP fails.
    fn step(&mut self, x: &[f64], rows: &Rows, r: f64, rho: f64) -> Option<(Vec<f64>, f64)> {
        let n = self.lay.s;
        // the trust region per variable, and within it the bounds
        let radius: Vec<f64> = (0..n)
            .map(|i| if i < self.lay.z { r * x[i] } else { r })
            .collect();
        let mut ent: Vec<(usize, usize, f64)> = Vec::new();
        let mut b: Vec<f64> = Vec::new();
        let (mut row, mut n_el) = (0, 0);
        let mut push = |grad: &[(usize, f64)], sign: f64, el: Option<usize>, rhs: f64| {
            for &(c, g) in grad {
                ent.push((row, c, sign * g));
            }
            if let Some(e) = el {
                ent.push((row, n + e, -1.0));
            }
            b.push(rhs);
            row += 1;
        };
        for r_ in &rows.ends {
            push(&r_.grad, 1.0, Some(n_el), -r_.value);
            push(&r_.grad, -1.0, Some(n_el), r_.value);
            n_el += 1;
        }
        for (r_, lo, hi) in &rows.ranged {
            // a side the step cannot reach inside the trust region is left out (most rows, once
            // the radius is small); a row violated at the point gets an elastic variable so that
            // the LP is feasible at Δ = 0
            let reach: f64 = r_.grad.iter().map(|&(c, g)| g.abs() * radius[c]).sum();
            let (up, down) = (r_.value + reach > *hi, r_.value - reach < *lo);
            let el = (r_.value > *hi || r_.value < *lo).then(|| {
                n_el += 1;
                n_el - 1
            });
            if up {
                push(&r_.grad, 1.0, el, hi - r_.value);
            }
            if down {
                push(&r_.grad, -1.0, el, r_.value - lo);
            }
        }
        let nvar = n + n_el;
        for e in 0..n_el {
            ent.push((row, n + e, -1.0));
            b.push(0.0);
            row += 1;
        }
        for i in 0..n {
            let up = (self.hi[i] - x[i]).min(radius[i]).max(0.0);
            let down = (x[i] - self.lo[i]).min(radius[i]).max(0.0);
            ent.push((row, i, 1.0));
            b.push(up);
            row += 1;
            ent.push((row, i, -1.0));
            b.push(down);
            row += 1;
        }
        let a = csc_triplets(row, nvar, ent);
        let pm = CscMatrix::<f64>::zeros((nvar, nvar));
        let mut q = vec![0.0; nvar];
        for qi in q.iter_mut().take(self.lay.h + self.p.nseg).skip(self.lay.h) {
            *qi = 1.0;
        }
        for qi in q.iter_mut().skip(n) {
            *qi = rho;
        }
        let cones = [SupportedConeT::NonnegativeConeT(row)];
        let t0 = std::time::Instant::now();
        let mut solver = DefaultSolver::new(&pm, &q, &a, &b, &cones, lp_settings()).ok()?;
        solver.solve();
        let sol = &solver.solution;
        self.work += (a.nnz() * sol.iterations as usize) as u64;
        if std::env::var_os("OCQS_SLP_TRACE").is_some() {
            eprintln!(
                "  lp: {} vars {} rows {} nnz, {} iterations, {:?}, {:.3} s",
                nvar,
                row,
                a.nnz(),
                sol.iterations,
                sol.status,
                t0.elapsed().as_secs_f64()
            );
        }
        if !matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return None;
        }
        let model: f64 = sol.x.iter().zip(&q).map(|(a, b)| a * b).sum();
        Some((sol.x[..n].to_vec(), model))
    }
}

/// What the sequential LP reached.
pub(super) struct SlpOutcome {
    pub x: Vec<f64>,
    pub lps: usize,
    pub violation: f64,
    /// Σ nonzeros × interior-point iterations of its LPs.
    pub work: u64,
}

/// Where the torque rows sit: no gap wider than `1/min_per_segment` of a segment, and at the
/// `extra` instants `(segment, fraction)` (besides every joint's knots; [`TorqueRows::new`]).
pub(super) struct Instants {
    pub min_per_segment: usize,
    pub extra: Vec<(usize, f64)>,
}

/// The sequential LP on `p` from `x0` with the torque limits `limit` (N·m) of `task`'s robot
/// and its rows at `at`, in at most `max_lps` LPs.
pub(super) fn solve(
    task: &Task,
    p: &Problem,
    x0: Vec<f64>,
    limit: &[f64],
    at: &Instants,
    max_lps: usize,
) -> Result<SlpOutcome> {
    let model = task.inverse_dynamics().ok_or_else(|| {
        Error::task(
            Location::field("robot"),
            "torque rows need a robot".to_string(),
        )
    })?;
    let lay = Layout::of(p);
    let (lo, hi) = box_bounds(p, &lay);
    let mut slp = Slp {
        p,
        lay,
        torque: TorqueRows::new(p, limit, TORQUE_MARGIN, at.min_per_segment, &at.extra),
        ev: model.evaluator(),
        lo,
        hi,
        work: 0,
    };
    let trace = std::env::var_os("OCQS_SLP_TRACE").is_some();
    let (mut x, mut r, mut rho) = (x0, RADIUS0, RHO0);
    let mut rows = slp.rows(&x, true);
    let mut lps = 0;
    while lps < max_lps && r > RADIUS_MIN {
        crate::interrupt::check()?;
        // past the plan's time limit the point in hand is the answer (if it is feasible)
        if crate::interrupt::stop_at_deadline() {
            break;
        }
        let viol = rows.violation();
        let phi = slp.time(&x) + rho * viol;
        let Some((d, model_at)) = slp.step(&x, &rows, r, rho) else {
            r /= 4.0;
            lps += 1;
            continue;
        };
        lps += 1;
        let pred = rho * viol - model_at;
        if pred <= STATIONARY * slp.time(&x) || (viol <= FEASIBLE && pred <= DONE * slp.time(&x)) {
            if viol <= FEASIBLE || rho >= RHO_MAX {
                break;
            }
            rho = (rho * RHO_GROWTH).min(RHO_MAX);
            continue;
        }
        if viol <= NEARLY_FEASIBLE && slp.time(&d).abs() <= DONE * slp.time(&x) {
            break;
        }
        let lp = LpStep {
            d,
            model_at,
            phi,
            pred,
        };
        let soc_allowed = lps < max_lps;
        let judged = slp.judge(&x, &rows, &lp, r, rho, soc_allowed);
        lps += usize::from(judged.soc.is_some());
        if trace {
            let soc = judged
                .soc
                .map_or(String::new(), |q| format!(" (SOC {q:.3})"));
            eprintln!(
                "slp {lps}: time {:.6} viol {viol:.3e} r {r:.2e} rho {rho:.0e} pred {pred:.3e} \
                 ratio {:.3}{soc}",
                slp.time(&x) * p.time,
                judged.ratio,
            );
        }
        let (xn, ratio) = (judged.x, judged.ratio);
        if ratio >= ACCEPT {
            x = xn;
            rows = slp.rows(&x, true);
            if ratio >= GOOD {
                r = (2.0 * r).min(RADIUS_MAX);
            }
        } else {
            r /= 4.0;
            // no step is taken any more from a point the re-integration can close: it is the
            // answer (a larger weight would only repeat the collapse)
            if r <= RADIUS_MIN && viol <= CLOSABLE {
                break;
            }
            // stuck at an infeasible point of the merit: a larger weight on the violation
            if r <= RADIUS_MIN && viol > FEASIBLE && rho < RHO_MAX {
                rho = (rho * RHO_GROWTH).min(RHO_MAX);
                r = RADIUS0;
            }
        }
    }
    let last = slp.rows(&x, false);
    let violation = last.violation();
    if trace {
        let n_kin = last.ranged.len() - slp.torque.len(p);
        let worst = |it: &mut dyn Iterator<Item = (usize, f64)>| {
            it.fold((0, 0.0f64), |b, (i, v)| if v > b.1 { (i, v) } else { b })
        };
        let ends = worst(&mut last.ends.iter().map(|r| r.value.abs()).enumerate());
        let kin = worst(
            &mut last.ranged[..n_kin]
                .iter()
                .map(|(r, lo, hi)| (r.value - hi).max(lo - r.value).max(0.0))
                .enumerate(),
        );
        let tq = worst(
            &mut last.ranged[n_kin..]
                .iter()
                .map(|(r, lo, hi)| (r.value - hi).max(lo - r.value).max(0.0))
                .enumerate(),
        );
        eprintln!(
            "slp end: worst end {ends:?} (block {}), kinematic {kin:?}, torque {tq:?}",
            ends.0 / 3
        );
    }
    Ok(SlpOutcome {
        x,
        lps,
        violation,
        work: slp.work,
    })
}

/// The torque-aware design from the constrained trajectory `start` (radians, constant jerk per
/// piece): `None` when the task has no torque limits.
pub(super) fn design(task: &Task, start: &Trajectory) -> Result<Option<NlpDesign>> {
    design_with(task, start, MIN_INSTANTS, REFINE_ROUNDS)
}

/// [`design`] with rows at least `min_instants` per segment and at most `rounds` refinements:
/// after each solve the torque between the rows is scanned as the torque stage scans it, and
/// where it exceeds `1 − TORQUE_MARGIN/2` an instant is added and the design solved again from
/// where it stopped.
fn design_with(
    task: &Task,
    start: &Trajectory,
    min_instants: usize,
    rounds: usize,
) -> Result<Option<NlpDesign>> {
    let (Some(limit), Some(lim)) = (task.limits().torque.as_deref(), TorqueLimits::of(task)) else {
        return Ok(None);
    };
    let (p, x0) = start_from(task, start);
    let mut at = Instants {
        min_per_segment: min_instants,
        extra: Vec::new(),
    };
    let (mut x, mut lps, mut work) = (x0, 0, 0);
    for round in 0..=rounds {
        let out = solve(task, &p, x, limit, &at, MAX_LPS.saturating_sub(lps))?;
        (x, lps, work) = (out.x, lps + out.lps, work + out.work);
        if out.violation > USABLE {
            return Err(Error::infeasible(
                Location::field("torque"),
                format!(
                    "torque-aware design: rows still violated by {:.3e} after {lps} LPs",
                    out.violation
                ),
            ));
        }
        if round == rounds || lps >= MAX_LPS || crate::interrupt::stop_at_deadline() {
            break;
        }
        let traj = super::trajectory(task, &design_at(&p, &x, task, lps, work))?;
        let target = 1.0 - TORQUE_MARGIN / 2.0;
        let peaks = peaks_above(lim, &traj, DEFAULT_TORQUE_RATE, target)?;
        if peaks.is_empty() {
            break;
        }
        let t_via: Vec<f64> = traj.via_times().iter().map(|r| r[0]).collect();
        for pk in &peaks {
            let s = t_via[1..p.nseg].partition_point(|&t| t <= pk.time);
            let f = (pk.time - t_via[s]) / (t_via[s + 1] - t_via[s]);
            at.extra.push((s, f));
        }
    }
    Ok(Some(design_at(&p, &x, task, lps, work)))
}

/// The design at the point `x` of `p`, reached in `lps` LPs of work `lp_work`.
fn design_at(p: &Problem, x: &[f64], task: &Task, lps: usize, lp_work: u64) -> NlpDesign {
    let lay = Layout::of(p);
    let nj = p.nj;
    let h: Vec<f64> = (0..p.nseg).map(|s| x[lay.h + s] * p.time).collect();
    let coeffs = (0..nj)
        .map(|j| super::joint_pieces(p, &lay, x, task, j))
        .collect();
    let grids = (0..nj)
        .map(|j| {
            (0..p.nseg)
                .map(|s| p.blocks[s * nj + j].frac.clone())
                .collect()
        })
        .collect();
    NlpDesign {
        h,
        coeffs,
        grids,
        iterations: lps,
        solves: lps,
        lp_work,
        converged: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_spec;
    use crate::strict::torque::MARGIN;

    /// Task 8 of the torque suite (`examples/bench_torque_suite.rs -- 100 14 8`): the PUMA 600
    /// through five random via points, joint 1 held to 0.83 of its kinematic peak torque.
    fn suite_task_8() -> Task {
        let mut spec = puma600_spec();
        let rad = |v: &mut [f64]| v.iter_mut().for_each(|x| *x = x.to_radians());
        let l = &mut spec.limits;
        for v in [&mut l.velocity, &mut l.acceleration, &mut l.jerk] {
            rad(v);
        }
        for r in l.position.as_mut().unwrap() {
            rad(r);
        }
        l.torque.as_mut().unwrap()[0] = 9.503357131669073;
        spec.angle_unit = "rad".into();
        spec.via_points = vec![
            vec![
                1.9477816878176566,
                -3.1671694358944458,
                2.220894837966114,
                1.823926134865735,
                0.8023908944517626,
                -1.609163235596716,
            ],
            vec![
                0.48168712539228364,
                -0.7830394414145099,
                3.4437237354849466,
                0.09709284502047888,
                0.5028597815042128,
                0.3864274576647482,
            ],
            vec![
                1.2246460382905,
                -3.093196051770787,
                0.329679791696036,
                -0.9874242316646504,
                -0.8211738399960011,
                2.5826252277201744,
            ],
            vec![
                -2.0915646767026437,
                -0.13750766790591484,
                3.428068246273593,
                1.9239483039214968,
                0.2871914572933465,
                1.300556271617065,
            ],
            vec![
                -1.0313482445053004,
                -0.345815483594321,
                0.6188221117006782,
                1.4342674800814914,
                -1.0184598623813423,
                0.3172852189787232,
            ],
        ];
        Task::new(spec).unwrap()
    }

    /// On suite task 8, with rows a quarter as dense as the design's, the torque peaks between the
    /// rows' instants, so the design alone leaves a peak that the torque stage would slow down;
    /// the refinement adds instants there until the torque stage's scan finds none.
    #[test]
    fn refinement_closes_the_torque_between_the_rows() {
        let task = suite_task_8();
        let kin = crate::strict::nlp::plan_nlp(&task, None, &Default::default()).unwrap();
        let lim = TorqueLimits::of(&task).unwrap();
        let peaks = |rounds: usize| {
            let d = design_with(&task, &kin.trajectory, MIN_INSTANTS / 4, rounds)
                .unwrap()
                .unwrap();
            let traj = super::super::trajectory(&task, &d).unwrap();
            peaks_above(lim, &traj, DEFAULT_TORQUE_RATE, 1.0 - MARGIN).unwrap()
        };
        assert!(!peaks(0).is_empty(), "the rows' instants were enough");
        let left = peaks(REFINE_ROUNDS);
        assert!(left.is_empty(), "{left:?}");
    }
}
