//! Strict planner, constrained path: the **full-space design** (beyond the paper).
//!
//! The same transcription as the LP design (`strict/constrained/lp_*.rs`: per joint and segment a
//! C2 piecewise cubic with constant-jerk pieces at fixed fractions of the segment, limits as
//! linear sufficient conditions on the knot states and Bézier control points), but the segment
//! durations are unknowns of one nonlinear program together with every joint's via states and
//! jerks, solved by a Newton-type primal–dual interior point (`ipm.rs`) whose linear algebra
//! eliminates the problem block by block (`kkt.rs`): cost per iteration linear in the via points,
//! tens of iterations per plan instead of the LP design's hundreds of LP solves.
//!
//! Files, in the order a plan goes through them: `transcription.rs` (one block's rows),
//! `problem.rs` (the whole problem), `start.rs` (the start), `ipm.rs` (the iteration),
//! `kkt.rs` + `dense.rs` (its linear algebra), then this file assembles the trajectory;
//! `capture.rs` keeps the iterations' Newton systems for measurement.

mod capture;
mod dense;
mod filter;
mod ipm;
mod kkt;
mod problem;
mod refine;
mod riccati;
mod separable;
mod start;
mod torque_rows;
mod torque_slp;
mod torque_soc;
mod torque_unconstrained;
mod transcription;

use crate::error::{Error, Location, Result};
use crate::profile::Side;
use crate::report::{JointRow, MethodOutput};
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::AngleUnit;
pub use capture::{capture as capture_newton_systems, BlockSolver, KktSystem, NewtonSystem};
use ipm::Layout;
use problem::{Grids, HullSets, Problem};
pub use torque_unconstrained::plan_nlp_torque_unconstrained;
use transcription::Hulls;

/// Options of the full-space design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NlpOptions {
    /// Equal constant-jerk pieces per joint and segment of the first grid (at least 3).
    pub pieces: usize,
    /// Rounds of adaptive splits after the first solve (each a warm-started solve).
    pub rounds: usize,
    /// Interior-point iterations at most, per solve.
    pub max_iter: usize,
}

impl Default for NlpOptions {
    fn default() -> Self {
        NlpOptions {
            pieces: 6,
            rounds: 3,
            max_iter: 200,
        }
    }
}

/// Solves that only add hull rows (no splits) after the last round, at most: each makes the
/// previous solution's violations between knots impossible, so one or two suffice.
const HULL_ROUNDS: usize = 4;

/// Barrier parameter and bound push of a warm start (the previous solution sits on its active
/// bounds; it is moved this far inside them and its multipliers set to this complementarity).
/// Re-centring well inside pays: on the 300-task suite (`examples/bench_nlp_suite.rs`) 1e-3 and
/// 1e-2 took fewer iterations than 1e-4 and 1e-5, and 1e-6 more (docs/strict.md §4c).
const WARM_MU: f64 = 1e-3;
const WARM_PUSH: f64 = 1e-2;
/// Barrier parameter and bound push of the start of a hull-only round (after the last split
/// round): the grid is the one just solved and only the hull rows of the pieces that left a
/// limit between knots are new, so the solution is kept nearly as it is. Re-centred at
/// [`WARM_MU`] instead, such a round re-ran most of the barrier path (docs/strict.md §4c).
const HULL_WARM_MU: f64 = 1e-6;
const HULL_WARM_PUSH: f64 = 1e-4;
/// Iteration cap of a warm round: a refined grid started next to the last solution converges in
/// a few tens of iterations or not at all (then the last clean solution is kept), so a failing
/// round should not run to the cold solve's cap.
const WARM_MAX_ITER: usize = 80;

/// Tolerance of the split rounds' solves (`ipm::Settings::tol`; the scaled dual error's is
/// [`SPLIT_DUAL_TOL`]). Their solution only decides the next grid and is then pushed
/// [`WARM_MU`] inside its bounds for the next solve, so the digits a 1e-9 solve adds are thrown
/// away; the hull-only rounds that end the design solve to the full tolerance.
const SPLIT_TOL: f64 = 1e-6;
const SPLIT_DUAL_TOL: f64 = 1e-4;

/// Tolerance of the rounds that end the design (primal error and mean complementarity; the
/// split rounds use [`SPLIT_TOL`]). The output is re-integrated exactly and checked against
/// limits tightened by a relative `TIGHTEN`, so the solve need not go to 1e-9; one decade
/// looser, the re-integration moved a jerk across its tightened limit (measurements in
/// docs/strict.md §4c).
const FINAL_TOL: f64 = 1e-8;

/// What the design found.
#[derive(Debug, Clone)]
pub(crate) struct NlpDesign {
    /// segment durations (seconds)
    pub h: Vec<f64>,
    /// per joint its pieces (power basis in joint units) and break fractions per segment
    pub coeffs: Vec<Vec<[f64; 4]>>,
    pub grids: Grids,
    pub iterations: usize,
    pub solves: usize,
    /// Σ nonzeros × interior-point iterations of the LPs of a sequential-LP design (0 for the
    /// interior point's designs).
    pub lp_work: u64,
    pub converged: bool,
}

/// A first guess of the segment durations, between two bounds known per segment: the proven
/// floor `max_j F_j(s, s+1)` (`bounds::constrained`) and the stop-and-go time (every joint at
/// rest at every via point, each segment the slowest joint's time-optimal rest-to-rest run: a
/// feasible timing). The optimum passes the via points moving, so it lies between them; the
/// geometric mean is the start. A segment where no joint moves gets a small share of the others.
fn guess_durations(task: &Task) -> Vec<f64> {
    let q = task.via_points();
    let floors = crate::bounds::constrained::BlockFloors::new(task);
    let h: Vec<f64> = (0..task.n_via() - 1)
        .map(|s| {
            let stop_go = (0..task.n_joints())
                .map(|j| {
                    let d = (q[s + 1][j] - q[s][j]).abs();
                    let lim = task.kin_limits(j);
                    crate::profile::min_time_run(Side::rest(), Side::rest(), d, &lim)
                        .map_or(0.0, |r| r.duration())
                })
                .fold(0.0, f64::max);
            (floors.block(s, s + 1) * stop_go)
                .sqrt()
                .max(floors.block(s, s + 1))
        })
        .collect();
    let mean = h.iter().sum::<f64>() / h.len() as f64;
    let small = if mean > 0.0 {
        REPEATED_SHARE * mean
    } else {
        1.0
    };
    h.into_iter()
        .map(|x| if x > 0.0 { x } else { small })
        .collect()
}

/// The first grid of a block: the phases of the joint's time-optimal rest-to-rest run over the
/// segment (`profile::min_time_run`: jerk ramps, acceleration holds, a cruise), as fractions of
/// its duration — the pieces on which the constant jerks of a bang-bang motion sit — with the
/// longest pieces halved until there are at least `min_pieces`; `min_pieces` equal pieces when
/// the joint does not move. Also whether the run comes near the velocity limit.
fn phase_grid(task: &Task, j: usize, s: usize, min_pieces: usize) -> (Vec<f64>, bool) {
    let q = task.via_points();
    let d = (q[s + 1][j] - q[s][j]).abs();
    let lim = task.kin_limits(j);
    let run = (d > 0.0)
        .then(|| crate::profile::min_time_run(Side::rest(), Side::rest(), d, &lim))
        .flatten();
    let Some(run) = run else {
        return (vec![1.0 / min_pieces as f64; min_pieces], false);
    };
    let fast = run.v_m >= FAST_RUN * lim.velocity;
    let total = run.duration();
    let mut frac: Vec<f64> = run
        .profile()
        .phases
        .iter()
        .map(|ph| ph.duration / total)
        .filter(|f| *f > PHASE_MIN)
        .collect();
    if frac.is_empty() {
        // limits so far from the move that every phase is negligible (or not finite): equal pieces
        return (vec![1.0 / min_pieces as f64; min_pieces], fast);
    }
    while frac.len() < min_pieces {
        let (i, f) = frac
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0), |b, (i, f)| if f > b.1 { (i, f) } else { b });
        frac[i] = f / 2.0;
        frac.insert(i, f / 2.0);
    }
    let sum: f64 = frac.iter().sum();
    (frac.iter().map(|f| f / sum).collect(), fast)
}

/// A block whose rest-to-rest run peaks above this fraction of the velocity limit carries the
/// velocity hull rows on every piece from the first solve (its velocity is likely to bind
/// between knots, and adding the rows later costs a solve each time).
const FAST_RUN: f64 = 0.8;

/// Phases shorter than this fraction of their run are dropped from a first grid.
const PHASE_MIN: f64 = 1e-6;

/// The start duration of a segment whose via points are the same for every joint, as a share of
/// the mean of the others.
const REPEATED_SHARE: f64 = 0.05;

/// Run the full-space design from durations `h0` (seconds; `None`: [`guess_durations`]).
///
/// When no round of the first grid converges, the design is run once more from the first grid
/// with [`RETRY_PIECES`] pieces: the interior point's path depends on the grid, and a cold solve
/// whose line search stalls on one grid converged on the other on every such task of the suite
/// (docs/strict.md §4c).
pub(crate) fn design(task: &Task, h0: Option<&[f64]>, opts: &NlpOptions) -> Result<NlpDesign> {
    let h0: Vec<f64> = match h0 {
        Some(h) => h.to_vec(),
        None => guess_durations(task),
    };
    let k = opts.pieces.max(3);
    let spent = match design_on(task, &h0, k, opts) {
        Ok(d) => return Ok(d),
        Err(Failed::Stop(e)) => return Err(e),
        Err(Failed::NoConvergence(spent)) => spent,
    };
    let retry = if k == RETRY_PIECES {
        k + 2
    } else {
        RETRY_PIECES
    };
    if std::env::var_os("OCQS_NLP_TRACE").is_some() {
        eprintln!("design: no convergence from a first grid of {k} pieces; again from {retry}");
    }
    match design_on(task, &h0, retry, opts) {
        Ok(mut d) => {
            d.iterations += spent;
            Ok(d)
        }
        Err(Failed::Stop(e)) => Err(e),
        Err(Failed::NoConvergence(more)) => Err(Error::infeasible(
            Location::field("via_points"),
            format!(
                "full-space design: no convergence ({} interior-point iterations, first grids of \
                 {k} and {retry} pieces)",
                spent + more
            ),
        )),
    }
}

/// Pieces per joint and segment of the first grid of the second attempt (see [`design`]); two
/// more when the first attempt already had these.
const RETRY_PIECES: usize = 4;

/// Why [`design_on`] has no design.
enum Failed {
    /// a stop request or a time limit (an error to pass on as it is)
    Stop(Error),
    /// no round converged, after this many interior-point iterations
    NoConvergence(usize),
}

/// The first grid of every block ([`phase_grid`] with at least `k` pieces) and its hull rows
/// (velocity hulls on the blocks whose rest-to-rest run comes near the velocity limit).
fn first_grid(task: &Task, k: usize) -> (Grids, HullSets) {
    let (nj, nseg) = (task.n_joints(), task.n_via() - 1);
    let first: Vec<Vec<(Vec<f64>, bool)>> = (0..nj)
        .map(|j| (0..nseg).map(|s| phase_grid(task, j, s, k)).collect())
        .collect();
    let grids: Grids = first
        .iter()
        .map(|g| g.iter().map(|(f, _)| f.clone()).collect())
        .collect();
    let hulls: HullSets = first
        .iter()
        .map(|g| {
            g.iter()
                .map(|(f, fast)| Hulls {
                    velocity: vec![*fast; f.len()],
                    position: vec![false; f.len()],
                })
                .collect()
        })
        .collect();
    (grids, hulls)
}

/// The design's rounds from the first grid of `k` pieces: a cold solve, split rounds, hull-only
/// rounds; the last solution with no violation between its knots is the design.
fn design_on(
    task: &Task,
    h0: &[f64],
    k: usize,
    opts: &NlpOptions,
) -> std::result::Result<NlpDesign, Failed> {
    let nj = task.n_joints();
    let nseg = task.n_via() - 1;
    let (grids, hulls) = first_grid(task, k);
    let time = h0.iter().sum::<f64>() / nseg as f64;
    let cold = ipm::Settings {
        max_iter: opts.max_iter,
        tol: FINAL_TOL,
        ..Default::default()
    };
    let warm = ipm::Settings {
        max_iter: opts.max_iter.min(WARM_MAX_ITER),
        mu0: WARM_MU,
        push: WARM_PUSH,
        monotone_start: false,
        ..cold
    };
    let mut best: Option<(Problem, ipm::Iterate)> = None;
    let mut next: Option<ipm::Iterate> = None;
    let (mut iterations, mut solves) = (0, 0);
    let mut p = Problem::new(task, &grids, &hulls, time);
    for round in 0..=opts.rounds + HULL_ROUNDS {
        crate::interrupt::check().map_err(Failed::Stop)?;
        let (start, set) = match next.take() {
            None => (ipm::Start::Cold(start::start(&p)), cold),
            Some(it) => (ipm::Start::Warm(it), warm),
        };
        // a split round's solution only decides the next grid
        let set = if round < opts.rounds {
            ipm::Settings {
                tol: SPLIT_TOL,
                dual_tol: SPLIT_DUAL_TOL,
                ..set
            }
        } else {
            set
        };
        let out = ipm::solve(&p, start, &set);
        iterations += out.iterations;
        solves += 1;
        if !out.converged {
            break;
        }
        let lay = Layout::of(&p);
        let r = refine::refine(&p, &lay, &out.iterate, round < opts.rounds);
        let done = r.splits == 0 && r.new_hulls == 0;
        if std::env::var_os("OCQS_NLP_TRACE").is_some() {
            eprintln!(
                "round {round}: {} iterations, total {:.6}, {} pieces; next: {} splits, {} hull pieces",
                out.iterations,
                (0..nseg).map(|s| out.iterate.x[s]).sum::<f64>() * time,
                p.n_u,
                r.splits,
                r.new_hulls
            );
        }
        // only a solution with no violation between its knots is kept
        let clean = r.new_hulls == 0;
        if done {
            if clean {
                best = Some((p, out.iterate));
            }
            break;
        }
        let q = Problem::new(task, &r.grids, &r.hulls, time);
        // a hull-only round keeps the grid: its start is the last solution with rows added
        let (mu, push) = if round >= opts.rounds {
            (HULL_WARM_MU, HULL_WARM_PUSH)
        } else {
            (WARM_MU, WARM_PUSH)
        };
        next = Some(refine::warm_iterate(
            &q,
            &p,
            &out.iterate,
            &r.spans,
            mu,
            push,
        ));
        let solved = std::mem::replace(&mut p, q);
        if clean {
            best = Some((solved, out.iterate));
        }
    }
    let Some((p, it)) = best else {
        // an interior point cut short by a stop request or a time limit is not a non-convergence
        crate::interrupt::check().map_err(Failed::Stop)?;
        if crate::interrupt::stop_at_deadline() {
            return Err(Failed::Stop(Error::infeasible(
                Location::field("via_points"),
                format!("full-space design: time limit reached ({iterations} interior-point iterations)"),
            )));
        }
        return Err(Failed::NoConvergence(iterations));
    };
    let lay = Layout::of(&p);
    let x = &it.x;
    let h: Vec<f64> = (0..nseg).map(|s| x[lay.h + s] * time).collect();
    let coeffs = (0..nj)
        .map(|j| joint_pieces(&p, &lay, x, task, j))
        .collect();
    let grids = (0..nj)
        .map(|j| {
            (0..nseg)
                .map(|s| p.blocks[s * nj + j].frac.clone())
                .collect()
        })
        .collect();
    Ok(NlpDesign {
        h,
        coeffs,
        grids,
        iterations,
        solves,
        lp_work: 0,
        converged: true,
    })
}

/// Joint `j`'s pieces from the solution: from each via point's value and solved state, the
/// solved jerks integrated piece by piece (joint units).
fn joint_pieces(p: &Problem, lay: &Layout, x: &[f64], task: &Task, j: usize) -> Vec<[f64; 4]> {
    let sc = &p.scales[j];
    let q = task.via_points();
    let mut out = Vec::new();
    for s in 0..p.nseg {
        let b = &p.blocks[s * p.nj + j];
        let h = x[lay.h + s] * p.time;
        let z = lay.z + p.z_index(s, j);
        let (mut pp, mut v, mut a) = (q[s][j], x[z] * sc.v, x[z + 1] * sc.a);
        for (m, f) in b.frac.iter().enumerate() {
            let u = x[lay.u + b.u_off + m] * sc.j;
            let tau = h * f;
            out.push([pp, v, a / 2.0, u / 6.0]);
            pp += v * tau + a * tau * tau / 2.0 + u * tau.powi(3) / 6.0;
            v += a * tau + u * tau * tau / 2.0;
            a += u * tau;
        }
    }
    out
}

/// One joint's breaks and pieces over the via instants `t_via` (its `grids`' fractions of each
/// segment): a piece whose end does not come after its start on the float64 time axis is left
/// out, since no break can hold it (a segment the torque-aware design shrank to the resolution
/// of its instant); the next piece starts from the state it reached.
fn joint_breaks(
    t_via: &[f64],
    grids: &[Vec<f64>],
    coeffs: &[[f64; 4]],
) -> (Vec<f64>, Vec<[f64; 4]>) {
    let mut br = vec![0.0];
    let mut kept = Vec::with_capacity(coeffs.len());
    let mut piece = coeffs.iter();
    for (s, g) in grids.iter().enumerate() {
        let (t0, t1) = (t_via[s], t_via[s + 1]);
        let mut f = 0.0;
        for (m, &fm) in g.iter().enumerate() {
            f += fm;
            let end = if m + 1 == g.len() {
                t1
            } else {
                t0 + (t1 - t0) * f
            };
            let c = piece.next().expect("one piece per fraction");
            if end > *br.last().expect("non-empty") {
                br.push(end);
                kept.push(*c);
            }
        }
    }
    (br, kept)
}

/// The trajectory of a design (radians): [`unpolished`], re-integrated exactly (`polish`).
fn trajectory(task: &Task, d: &NlpDesign) -> Result<Trajectory> {
    crate::strict::polish::exact_continuity(&unpolished(d)?, task)
}

/// The trajectory of a design as its solver left it (radians): per-joint breaks from its grids
/// ([`joint_breaks`]), its pieces, one via instant per via point for every joint.
fn unpolished(d: &NlpDesign) -> Result<Trajectory> {
    let mut t_via = vec![0.0];
    for &hi in &d.h {
        let t0 = *t_via.last().expect("non-empty");
        t_via.push(t0 + hi);
    }
    let total = *t_via.last().expect("non-empty");
    let pieces = d
        .grids
        .iter()
        .zip(&d.coeffs)
        .map(|(grids, coeffs)| {
            let (br, kept) = joint_breaks(&t_via, grids, coeffs);
            Piecewise::new(br, kept)
        })
        .collect::<Result<Vec<_>>>()?;
    let nj = pieces.len();
    let via_times: Vec<Vec<f64>> = t_via.iter().map(|&t| vec![t.min(total); nj]).collect();
    Trajectory::new(pieces, via_times, AngleUnit::Rad)
}

/// Plan the constrained path with the full-space design; the output passes `strict::check`.
pub fn plan_nlp(task: &Task, h0: Option<&[f64]>, opts: &NlpOptions) -> Result<MethodOutput> {
    let d = design(task, h0, opts)?;
    if !d.converged {
        return Err(Error::infeasible(
            Location::field("via_points"),
            format!(
                "full-space design: no convergence in {} iterations",
                d.iterations
            ),
        ));
    }
    let note = format!(
        "full-space design: {} interior-point iterations",
        d.iterations
    );
    output(task, &d, "full-space design", note)
}

/// The checked output of a design: its trajectory re-integrated exactly, `strict::check`ed in
/// the constrained mode (slowed uniformly when it is a solver's residual over a limit:
/// `strict::slow_repair`), with one stage `stage` and the note `note`.
fn output(task: &Task, d: &NlpDesign, stage: &str, note: String) -> Result<MethodOutput> {
    let trajectory = crate::strict::slow_repair::checked_or_slowed(
        trajectory(task, d)?,
        task,
        crate::units::PathMode::Constrained,
    )?;
    let total = trajectory.duration();
    Ok(MethodOutput {
        trajectory,
        table: JointRow::common_total(task.n_joints(), total),
        stages: vec![(stage.to_string(), total)],
        search_history: vec![],
        notes: vec![note],
    })
}

/// Plan the constrained path with the torque rows inside the full-space problem
/// (`torque_slp.rs`), from the constrained trajectory `start` (the kinematic design's output:
/// constant jerk per piece, radians). `Ok(None)` when the task has no torque limits. The output
/// passes `strict::check` (kinematic); the torque stage then confirms the torque between knots.
pub fn plan_nlp_torque(task: &Task, start: &Trajectory) -> Result<Option<MethodOutput>> {
    // gravity alone beyond a limit at a via point: no motion through it meets the limit
    if let Some(lim) = crate::strict::torque::TorqueLimits::of(task) {
        let vias: Vec<usize> = (0..task.n_via()).collect();
        crate::strict::torque::check_gravity_at_vias(task, lim, &vias)?;
    }
    let Some(d) = torque_slp::design(task, start)? else {
        return Ok(None);
    };
    let note = format!(
        "torque-aware full-space design: torque rows at every knot, no more than 1/{} of a \
         segment apart, and at the peaks found between them; {} LPs, LP work {:.3e} (Σ \
         nonzeros × interior-point iterations)",
        torque_slp::MIN_INSTANTS,
        d.iterations,
        d.lp_work as f64
    );
    output(task, &d, "torque-aware full-space design", note).map(Some)
}

/// A reproducible uniform draw in [0, 1) for the module tests (a 64-bit LCG).
#[cfg(test)]
fn test_uniform(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_kinematic_spec;
    use crate::strict::tests::assert_verified;
    use crate::PathMode;

    /// A piece shorter than the time axis' resolution at its instant is left out and the breaks
    /// stay increasing (the torque-aware unconstrained stage shrank a segment of its cut that
    /// far, and the trajectory was refused: "breaks must be finite and increasing"); pieces that
    /// are representable are all kept, each segment's last one ending on its via instant.
    #[test]
    fn a_piece_below_the_time_resolution_is_left_out() {
        let t1 = 2.342246670900657;
        // segment 1 lasts 4 ulps of t1, its first piece a quarter of that: below one ulp
        let t_via = [0.0, t1, t1 + 4.0 * f64::EPSILON * t1, 3.0];
        let grids = vec![vec![0.5, 0.5], vec![0.1, 0.9], vec![1.0]];
        let coeffs: Vec<[f64; 4]> = (0..5).map(|k| [k as f64, 0.0, 0.0, 0.0]).collect();
        let (br, kept) = joint_breaks(&t_via, &grids, &coeffs);
        assert!(br.windows(2).all(|w| w[1] > w[0]), "{br:?}");
        assert_eq!(br.len(), kept.len() + 1);
        assert_eq!(kept.len(), 4, "{kept:?}");
        // piece 2 (the sliver) is the one left out; the segment's second piece keeps its place
        assert_eq!(
            kept.iter().map(|c| c[0]).collect::<Vec<_>>(),
            [0.0, 1.0, 3.0, 4.0]
        );
        assert_eq!(br[2], t1);
        assert_eq!(br[3], t_via[2]);
        assert_eq!(*br.last().unwrap(), 3.0);
        // nothing below the resolution: every piece kept
        let (br, kept) = joint_breaks(&[0.0, 1.0, 2.0], &[vec![0.5, 0.5], vec![1.0]], &coeffs[..3]);
        assert_eq!((br, kept.len()), (vec![0.0, 0.5, 1.0, 2.0], 3));
    }

    /// A task on which the monotone mode once met a point outside its bounds and panicked
    /// (found by a hypothesis property): now a plan that verifies, or a typed error.
    #[test]
    fn no_panic_on_a_point_outside_the_bounds() {
        let via = [
            -0.6872399350276301,
            2.0,
            1.8540179304663305,
            1.2004938023603158,
            -0.7289581837756545,
            -4.242664049340544e-12,
            1.8540179304663305,
            1.7523535322330694,
        ];
        let (v, a, j) = (1.5642242459059774, 2.7983722765546197, 1.8540179304663305);
        let spec = crate::task::TaskSpec {
            via_points: via.iter().map(|&x| vec![x, -0.5 * x]).collect(),
            limits: crate::task::LimitsSpec {
                velocity: vec![v, 2.0 * v],
                acceleration: vec![a, a],
                jerk: vec![j, 0.5 * j],
                ..Default::default()
            },
            ..Default::default()
        };
        let task = Task::new(spec).unwrap();
        if let Ok(out) = plan_nlp(&task, None, &NlpOptions::default()) {
            assert_verified(&out.trajectory, &task, PathMode::Constrained);
        }
    }

    /// Issue 17's two-joint task (rad) with the same velocity, acceleration and jerk limits `v`,
    /// `a`, `j` on both joints.
    fn issue_17_task(v: f64, a: f64, j: f64) -> Task {
        let spec = crate::task::TaskSpec {
            via_points: vec![vec![0.0, 0.0], vec![1.0, 2.0], vec![0.5, -1.0]],
            limits: crate::task::LimitsSpec {
                velocity: vec![v, v],
                acceleration: vec![a, a],
                jerk: vec![j, j],
                ..Default::default()
            },
            ..Default::default()
        };
        Task::new(spec).unwrap()
    }

    /// A jerk limit 5·10⁴ times the acceleration limit: the interior point meets the barrier
    /// path close to the optimum and then sticks (its line search cannot move the point). Once a
    /// failure that sent the plan to the older designs (13 s of LPs); now the path's last
    /// point is the design, within 10⁻⁵ of the acceleration-limited time.
    #[test]
    fn a_stuck_interior_point_returns_the_last_point_of_its_barrier_path() {
        let task = issue_17_task(1.0, 2.0, 1e5);
        let out = plan_nlp(&task, None, &NlpOptions::default()).unwrap();
        assert_verified(&out.trajectory, &task, PathMode::Constrained);
        // joint 2 reverses at via point 1, so it stops there: 2 rad then 3 rad at 1 rad/s with
        // 0.5 s ramps at 2 rad/s² (2.5 s + 3.5 s) is the floor for any jerk limit
        let trapezoid = 6.0;
        let t = out.trajectory.duration();
        assert!(t >= trapezoid && t <= trapezoid * (1.0 + 1e-5), "{t} s");
    }

    /// Limits 150 orders of magnitude above the move (issue 17's probe): every phase of the
    /// first grid's run is negligible; once an index panic, now a grid of equal pieces and a
    /// plan or a typed error.
    #[test]
    fn huge_velocity_limits_do_not_panic() {
        let task = issue_17_task(1e150, 1.0, 1.0);
        let (frac, _) = phase_grid(&task, 0, 0, 6);
        assert_eq!(frac.len(), 6);
        assert!((frac.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        if let Ok(out) = plan_nlp(&task, None, &NlpOptions::default()) {
            assert_verified(&out.trajectory, &task, PathMode::Constrained);
        }
    }

    #[test]
    fn puma_full_space_design_verifies() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let out = plan_nlp(&task, None, &NlpOptions::default()).unwrap();
        assert_verified(&out.trajectory, &task, PathMode::Constrained);
    }
}
