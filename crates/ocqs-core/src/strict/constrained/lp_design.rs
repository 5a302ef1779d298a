//! Strict planner, constrained path: the **LP design** (`docs/strict.md` §4b; a member of the
//! portfolio of [`super::plan`], and the fallback of the full-space design of §4c). This file
//! is its driver: the stages (uniform levels, adaptive rounds, final polish) and the assembled
//! trajectory; the steps live beside it — the per-joint LP in `lp_formulation.rs`, its
//! sensitivities in `lp_sensitivity.rs`, the durations in `lp_outer.rs`, the grid refinement
//! in `lp_refine.rs`.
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

use super::lp_formulation::{uniform_grid, Grid, JointEval, JointLp};
use super::lp_outer::Outer;
use super::lp_refine::{grid_with_breaks, inherit_flags, refine_grids, REFINE_ROUNDS};
use crate::error::{Error, Location, Result};
use crate::numeric::tolerance::ROUNDING_RTOL;
use crate::report::{JointRow, MethodOutput};
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::AngleUnit;

pub use super::lp_formulation::TIGHTEN;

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
    let guess = start_durations(&joints, n, h0);
    let levels = uniform_levels(k);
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
        .scale_to_boundary(&guess, ev)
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
            if total > prev_total * (1.0 - ROUND_GAIN_MIN) {
                li = nstage;
                continue;
            }
            prev_total = total;
            let splits: usize;
            (o.grids, splits) = refine_grids(&o.grids, &ev);
            name = format!(
                "adaptive round {} ({splits} splits, {} pieces)",
                li + 1 - levels.len(),
                total_pieces(&o.grids)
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
            if li < levels.len() {
                o.grids = vec![uniform_grid(n - 1, levels[li]); nj];
            }
            match o.move_to_finer_grids(&ev_grids, &ev_hulls, &h) {
                Some((h2, e2)) => (h, ev) = (h2, e2),
                None => break,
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
        let tol = if last {
            FINAL_TRUST_MIN
        } else {
            STAGE_TRUST_MIN
        };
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
            crate::strict::lp_ipm::STATS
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

/// The relative gain below which a round of adaptive splits ends the refinement.
const ROUND_GAIN_MIN: f64 = 1e-6;

/// Trust-region radius (relative to each `h_i`) at which a stage's sequential LP stops: coarse
/// on the intermediate grids (their durations are only a start for the next), fine on the last.
const STAGE_TRUST_MIN: f64 = 1e-2;
/// See [`STAGE_TRUST_MIN`]: the final polish on the last grid.
const FINAL_TRUST_MIN: f64 = 1e-5;

/// The start durations: `h0` when it is a valid duration vector, else per segment the slowest
/// joint's rest-to-rest guess `d/V + V/A + A/J` (at least 1 ms).
fn start_durations(joints: &[JointLp], n: usize, h0: Option<&[f64]>) -> Vec<f64> {
    match h0 {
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
    }
}

/// The uniform levels `k = 6, 12, 24, …` below `k`, then `k` (a coarse LP is several times
/// cheaper, and its durations start the next level).
fn uniform_levels(k: usize) -> Vec<usize> {
    let mut levels = vec![];
    let mut kl = 6.min(k);
    while kl < k {
        levels.push(kl);
        kl *= 2;
    }
    levels.push(k);
    levels
}

/// Sub-pieces over every joint's grid.
fn total_pieces(grids: &[Grid]) -> usize {
    grids.iter().map(pieces).sum()
}

impl Outer {
    /// Move from the evaluated grids (`old`, with their hull flags) to the finer ones in
    /// `self.grids`: every new grid contains the old one (k doubles; a split keeps the old
    /// knots), so the durations `h` stay feasible; they are re-scaled to the finer family's
    /// boundary. `None` (and the old grids restored) when that would lengthen the motion:
    /// lazily added hull rows could in principle cost a little margin.
    fn move_to_finer_grids(
        &mut self,
        old: &[Grid],
        old_hulls: &[Vec<bool>],
        h: &[f64],
    ) -> Option<(Vec<f64>, Vec<JointEval>)> {
        self.hulls = (0..self.joints.len())
            .map(|j| inherit_flags(&old[j], &self.grids[j], &old_hulls[j]))
            .collect();
        let e = self.eval(h);
        let total = h.iter().sum::<f64>();
        match self.scale_to_boundary(h, e) {
            Some((h2, e2))
                if Outer::margin(&e2) >= 0.0
                    && h2.iter().sum::<f64>() <= total * (1.0 + ROUNDING_RTOL) =>
            {
                Some((h2, e2))
            }
            _ => {
                self.grids = old.to_vec();
                None
            }
        }
    }
}

/// Sub-pieces per segment of the uniform grid that [`design_at`] starts from.
const FIXED_PIECES: usize = 12;

/// Joint `j`'s first grid at fixed durations: [`FIXED_PIECES`] equal pieces per segment, cut
/// also at the fractions of each segment where `like`'s pieces of the joint break. The fixed
/// durations are a plan's via instants moved a little (stretched, rounded onto a cycle), and the
/// design that planned them lays its pieces where the jerk switches, which a uniform grid can
/// miss by more than the little time added. Without `like`, or when it passes other via points
/// (a block of a path cut at repeated via points), the uniform grid.
fn start_grid(task: &Task, j: usize, like: Option<&Trajectory>) -> Grid {
    let nseg = task.n_via() - 1;
    let uniform = uniform_grid(nseg, FIXED_PIECES);
    match like {
        Some(t) if t.via_times().len() == nseg + 1 && j < t.joints().len() => {
            let t_via: Vec<f64> = t.via_times().iter().map(|row| row[j]).collect();
            grid_with_breaks(&uniform, t.joints()[j].breaks(), &t_via)
        }
        _ => uniform,
    }
}

/// Sub-pieces of a joint's grid, over all segments.
fn pieces(grid: &Grid) -> usize {
    grid.iter().map(Vec::len).sum()
}

/// The LP design at **fixed** segment durations `h` (seconds): every joint's margin LP on a
/// uniform grid of [`FIXED_PIECES`] (refined at the breaks of `like`, a plan through the same
/// via points, when there is one: [`start_grid`]), then rounds of adaptive splits of the joints
/// whose margin is negative or nearly so (`refine_grids`), until every joint is feasible.
/// `Infeasible` naming the first joint without a feasible motion when none is found (the
/// durations are too short for it, or the grid cannot represent a motion that fits).
pub(crate) fn design_at(task: &Task, h: &[f64], like: Option<&Trajectory>) -> Result<LpDesign> {
    let nj = task.n_joints();
    let grids: Vec<Grid> = (0..nj).map(|j| start_grid(task, j, like)).collect();
    let mut o = Outer {
        joints: (0..nj).map(|j| JointLp::of(task, j)).collect(),
        hulls: grids.iter().map(|g| vec![false; pieces(g)]).collect(),
        grids,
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
pub(super) fn grid_breaks(t_via: &[f64], grid: &[Vec<f64>]) -> Vec<f64> {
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
pub fn via_intervals(traj: &Trajectory) -> Vec<f64> {
    let t: Vec<f64> = traj.via_times().iter().map(|r| r[0]).collect();
    t.windows(2).map(|w| w[1] - w[0]).collect()
}

/// Plan the constrained path with the LP design, starting from `h0` (e.g. the Lin 1983 via
/// intervals). The output is checked by the caller.
pub fn plan_lp(task: &Task, h0: Option<&[f64]>, opts: &LpOptions) -> Result<MethodOutput> {
    assemble(task, design(task, h0, opts)?)
}

/// [`design_at`] as a trajectory: the motion whose segment durations are exactly `h`.
pub(crate) fn plan_lp_at(
    task: &Task,
    h: &[f64],
    like: Option<&Trajectory>,
) -> Result<MethodOutput> {
    assemble(task, design_at(task, h, like)?)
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
    Ok(MethodOutput {
        trajectory,
        table: JointRow::common_total(nj, total),
        stages: d.stages,
        search_history: vec![],
        notes: vec![format!(
            "LP design: {:.1} jerk pieces per joint and segment (mean, adaptive grids), {} LP solves",
            total_pieces(&d.grids) as f64
                / (nj * d.h.len()) as f64,
            d.lps
        )],
    })
}
