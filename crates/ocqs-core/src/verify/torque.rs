//! Torque limits (paper eq. 8): |τ_j(t)| ≤ τlimit_j with τ = D(θ) θ̈ + h(θ, θ̇) + c(θ) (eq. 52)
//! from the robot's inverse dynamics, in radians.
//!
//! τ(t) is not a polynomial, so it is sampled: at `torque_rate` Hz from t = 0, plus every break of
//! every joint (where the jerk, hence dτ/dt, may jump). Around every sampled local maximum of
//! |τ_j| / τlimit_j that could matter (ratio ≥ [`REFINE_FLOOR`], or within [`REFINE_NEAR`] of the
//! joint's sampled maximum), a golden-section search over the two neighbouring sample intervals
//! finds the peak between samples.

use super::{Collector, Context, Quantity, Violation};
use crate::error::{Error, Location, Result};
use crate::numeric::golden_max;
use crate::trajectory::poly_eval;
use rayon::prelude::*;

/// Sampled local maxima at or above this ratio are refined: a peak that crosses the limit must
/// rise from below half of it to above it within one sample interval to be missed, i.e. |dτ/dt|
/// ≥ τlimit / (2 Δt) — with a 1 ms step, half the limit per millisecond, which bounded jerk
/// (checked exactly) does not produce.
pub const REFINE_FLOOR: f64 = 0.5;
/// ... and local maxima within this fraction of the joint's sampled maximum, so `max_ratio` is
/// the refined peak even when it is far below the limit.
pub const REFINE_NEAR: f64 = 0.9;
/// Golden-section steps: the bracket of two sample intervals shrinks by 0.618^30 ≈ 5e-7.
const GOLDEN_STEPS: usize = 30;

/// Eq. 8 through the task's inverse-dynamics model; `Ok(evaluations)`, 0 when the task has no torque limits.
pub(super) fn check_torque(ctx: &Context, col: &mut Collector) -> Result<usize> {
    let (Some(model), Some(limits)) = (
        ctx.task.inverse_dynamics(),
        ctx.task.spec().limits.torque.as_ref(),
    ) else {
        return Ok(0);
    };
    if model.n_joints() != ctx.n_joints {
        return Err(Error::task(
            Location::field("robot"),
            format!(
                "has {} joints, the trajectory {}",
                model.n_joints(),
                ctx.n_joints
            ),
        ));
    }
    // one evaluator (its own scratch space) per worker: the model's reference torques
    check_torque_with(ctx, col, limits, || {
        let mut ev = model.evaluator();
        move |q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]| ev.torques(q, qd, qdd, out)
    })
}

/// Sample instants per parallel task (each task its own inverse-dynamics workspace).
const CHUNK: usize = 512;

/// θ, θ̇, θ̈ (radians) of every joint at `t` into `state` (3 × N): the same piece and the same
/// polynomial evaluation as `Piecewise::eval`.
fn state_at(ctx: &Context, t: f64, state: &mut [f64]) {
    state_at_from(ctx, t, state, None)
}

/// As [`state_at`]; with `cursor` (a piece index per joint from an earlier instant) the pieces
/// are found by stepping forward from it (`Piecewise::piece_index_from`, the same pieces), and
/// the cursor is updated.
fn state_at_from(ctx: &Context, t: f64, state: &mut [f64], mut cursor: Option<&mut [usize]>) {
    let n = ctx.n_joints;
    for (j, p) in ctx.traj.joints().iter().enumerate() {
        let k = p.piece_at(t, cursor.as_deref_mut().map(|c| &mut c[j]));
        let (c, s) = (&p.coeffs()[k], t - p.breaks()[k]);
        for order in 0..3 {
            state[order * n + j] = poly_eval(c, s, order) * ctx.to_rad;
        }
    }
}

/// Eq. 8 with any inverse dynamics: `make()` gives a worker's `tau(θ, θ̇, θ̈, out)` (radians,
/// N·m). The samples and the refinements run in parallel chunks; every value is computed as it
/// would be sequentially and the results are reported in the sequential order, so the outcome
/// does not depend on the thread count.
fn check_torque_with<M, F>(
    ctx: &Context,
    col: &mut Collector,
    limits: &[f64],
    make: M,
) -> Result<usize>
where
    M: Fn() -> F + Sync,
    F: FnMut(&[f64], &[f64], &[f64], &mut [f64]),
{
    col.checked(Quantity::Torque);
    let n = ctx.n_joints;
    let times = ctx.traj.check_times(ctx.opts.torque_rate)?;
    let sampled = sample_torques(ctx, &times, &make);
    let ratios: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            (0..times.len())
                .map(|s| ratio(sampled[s * n + j], limits[j]))
                .collect()
        })
        .collect();
    let tasks = peaks_to_refine(&ratios);
    let samples = Samples {
        times: &times,
        torques: &sampled,
        ratios: &ratios,
    };
    let refined = refine_peaks(ctx, &samples, limits, &tasks, &make);
    let refinements = tasks.iter().zip(&refined);
    Ok(times.len() + report(ctx, col, &samples, limits, refinements))
}

/// `|τ| / τlimit`, made sane (a non-finite torque counts as far over the limit).
fn ratio(tau: f64, limit: f64) -> f64 {
    super::sane(tau.abs() / limit)
}

/// The sampled torques: what [`check_torque_with`] works from.
struct Samples<'a> {
    /// the sample instants
    times: &'a [f64],
    /// the signed torques, `times.len() × N` row-major
    torques: &'a [f64],
    /// per joint, the ratio to its limit at every instant
    ratios: &'a [Vec<f64>],
}

/// A refined peak: `(ratio, instant, signed torque)`.
type Peak = (f64, f64, f64);

/// The signed torques (N·m) of every joint at every instant of `times`, `times.len() × N`
/// row-major, computed in parallel chunks of [`CHUNK`] instants.
fn sample_torques<M, F>(ctx: &Context, times: &[f64], make: &M) -> Vec<f64>
where
    M: Fn() -> F + Sync,
    F: FnMut(&[f64], &[f64], &[f64], &mut [f64]),
{
    let n = ctx.n_joints;
    let mut sampled = vec![0.0; times.len() * n];
    sampled
        .par_chunks_mut(CHUNK * n)
        .zip(times.par_chunks(CHUNK))
        .for_each(|(out, ts)| {
            let mut tau = make();
            let mut state = vec![0.0; 3 * n];
            // increasing times within a chunk: a forward cursor over the pieces
            let mut cursor = vec![0usize; n];
            for (row, &t) in out.chunks_exact_mut(n).zip(ts) {
                state_at_from(ctx, t, &mut state, Some(&mut cursor));
                let (q, rest) = state.split_at(n);
                let (qd, qdd) = rest.split_at(n);
                tau(q, qd, qdd, row);
            }
        });
    sampled
}

/// The sampled local maxima to refine, as `(joint, sample)`, in the order they are reported:
/// a peak at or above [`REFINE_FLOOR`] or within [`REFINE_NEAR`] of its joint's maximum.
fn peaks_to_refine(ratios: &[Vec<f64>]) -> Vec<(usize, usize)> {
    let mut tasks: Vec<(usize, usize)> = Vec::new();
    for (j, r) in ratios.iter().enumerate() {
        let joint_max = r.iter().copied().fold(0.0, f64::max);
        for (s, &rs) in r.iter().enumerate() {
            let left = if s > 0 { r[s - 1] } else { f64::NEG_INFINITY };
            let right = r.get(s + 1).copied().unwrap_or(f64::NEG_INFINITY);
            // the first sample of a plateau counts, so a flat run over the limit is still seen
            let peak = rs > left && rs >= right;
            if peak && (rs >= REFINE_FLOOR || rs >= REFINE_NEAR * joint_max) {
                tasks.push((j, s));
            }
        }
    }
    tasks
}

/// Every peak of `tasks` refined by a golden-section search over its two neighbouring sample
/// intervals (in parallel): the largest ratio seen (the sample's own at least) and how many
/// torque evaluations it took.
fn refine_peaks<M, F>(
    ctx: &Context,
    samples: &Samples,
    limits: &[f64],
    tasks: &[(usize, usize)],
    make: &M,
) -> Vec<(Peak, usize)>
where
    M: Fn() -> F + Sync,
    F: FnMut(&[f64], &[f64], &[f64], &mut [f64]),
{
    let (n, times) = (ctx.n_joints, samples.times);
    tasks
        .par_iter()
        .map_init(
            || (make(), vec![0.0; 3 * n], vec![0.0; n]),
            |(tau, state, out), &(j, s)| {
                let a = times[s.saturating_sub(1)];
                let b = times[(s + 1).min(times.len() - 1)];
                let mut best = (samples.ratios[j][s], times[s], samples.torques[s * n + j]);
                let mut evaluations = 0usize;
                let mut g = |t: f64| -> f64 {
                    // torques at one instant, signed, N·m
                    state_at(ctx, t, state);
                    let (q, rest) = state.split_at(n);
                    let (qd, qdd) = rest.split_at(n);
                    tau(q, qd, qdd, out);
                    evaluations += 1;
                    let tau_j = out[j];
                    let rt = ratio(tau_j, limits[j]);
                    if rt > best.0 {
                        best = (rt, t, tau_j);
                    }
                    rt
                };
                golden_max(a, b, GOLDEN_STEPS, &mut g);
                (best, evaluations)
            },
        )
        .collect()
}

/// Hand the samples and the refined peaks to the collector in the sequential order (pace,
/// largest ratios, violations); returns the refinements' torque evaluations.
fn report<'a>(
    ctx: &Context,
    col: &mut Collector,
    samples: &Samples,
    limits: &[f64],
    refinements: impl Iterator<Item = (&'a (usize, usize), &'a (Peak, usize))>,
) -> usize {
    let times = samples.times;
    let mut evaluations = 0;
    let mut next = refinements.peekable();
    for (j, r) in samples.ratios.iter().enumerate() {
        // The collector keeps the first largest ratio it is given; so does `pending` over a
        // stretch of ratios, which it hands on in one call (before each violation, which the
        // collector also counts as a ratio, and at the joint's end): the same record as one call
        // per sample, without a map look-up per sample.
        let mut pending: Option<(f64, f64)> = None;
        let note = |rt: f64, t: f64, pending: &mut Option<(f64, f64)>| match *pending {
            Some((best, _)) if rt <= best => {}
            _ => *pending = Some((rt, t)),
        };
        for (s, &rs) in r.iter().enumerate() {
            col.pace_ratio(Quantity::Torque, j, times[s], super::sane(rs));
            let Some(&(_, &((rt, t, tau_j), evals))) = next.peek().filter(|x| *x.0 == (j, s))
            else {
                note(rs, times[s], &mut pending);
                continue;
            };
            next.next();
            evaluations += evals;
            col.pace_ratio(Quantity::Torque, j, t, super::sane(rt));
            if ctx.over(rt) {
                if let Some((best, tb)) = pending.take() {
                    col.ratio(Quantity::Torque, j, tb, best);
                }
                let k = ctx.traj.joint(j).piece_index(t);
                col.violate(
                    k,
                    rt,
                    Violation::new(j, Quantity::Torque, t, tau_j, limits[j]),
                );
            } else {
                note(rt, t, &mut pending);
            }
        }
        if let Some((best, tb)) = pending {
            col.ratio(Quantity::Torque, j, tb, best);
        }
    }
    evaluations
}

#[cfg(test)]
mod tests {
    use super::super::{Collector, Context, VerifyOptions};
    use super::*;
    use crate::task::{LimitsSpec, Task, TaskSpec};
    use crate::trajectory::{Piecewise, Trajectory};
    use crate::units::AngleUnit;

    /// q(t) = t on [0, 1]: the synthetic torque below is then a function of time alone.
    fn setup() -> (Trajectory, Task) {
        let p = Piecewise::new(
            vec![0.0, 0.5, 1.0],
            vec![[0.0, 1.0, 0.0, 0.0], [0.5, 1.0, 0.0, 0.0]],
        )
        .unwrap();
        let traj = Trajectory::new(vec![p], vec![], AngleUnit::Rad).unwrap();
        let task = Task::new(TaskSpec {
            angle_unit: "rad".into(),
            via_points: vec![vec![0.0], vec![1.0]],
            limits: LimitsSpec {
                velocity: vec![2.0],
                acceleration: vec![1.0],
                jerk: vec![1.0],
                ..Default::default()
            },
            ..Default::default()
        })
        .unwrap();
        (traj, task)
    }

    fn run(background: f64, height: f64, width: f64, centre: f64) -> (f64, f64, usize, usize) {
        let (traj, task) = setup();
        let opts = VerifyOptions::default();
        let ctx = Context::new(&traj, &task, &opts).unwrap();
        let mut col = Collector::new(1);
        let evals = check_torque_with(&ctx, &mut col, &[1.0], || {
            move |q: &[f64], _: &[f64], _: &[f64], out: &mut [f64]| {
                let x = (q[0] - centre) / width;
                out[0] = background + height * (-x * x).exp();
            }
        })
        .unwrap();
        let v = col.finish(vec![], AngleUnit::Rad, evals);
        let w = v.worst[&Quantity::Torque];
        (w.ratio, w.time, v.violations.len(), evals)
    }

    #[test]
    fn a_narrow_peak_between_samples_is_found() {
        // 0.8 ms wide, centred 0.37 ms after a 1 kHz sample: the samples read ≈ 0.83
        let (ratio, time, n_violations, evals) = run(0.4, 1.0, 4e-4, 0.30037);
        assert!((ratio - 1.4).abs() < 1e-9, "refined peak {ratio}");
        assert!((time - 0.30037).abs() < 1e-7);
        assert_eq!(n_violations, 1);
        assert!(evals > 1001);
    }

    #[test]
    fn the_maximum_is_refined_far_below_the_limit() {
        let (ratio, time, n_violations, _) = run(0.0, 0.2, 1e-4, 0.70061);
        assert!((ratio - 0.2).abs() < 1e-9, "refined peak {ratio}");
        assert!((time - 0.70061).abs() < 1e-7);
        assert_eq!(n_violations, 0);
    }

    #[test]
    fn flat_torque_costs_no_refinement() {
        let (ratio, _, n, evals) = run(0.3, 0.0, 1.0, 0.0);
        assert_eq!((ratio, n), (0.3, 0));
        // samples (1001, the break at 0.5 is one of them) plus one refinement at t = 0
        assert_eq!(evals, 1001 + GOLDEN_STEPS + 2);
    }
}
