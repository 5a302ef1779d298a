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

/// Eq. 8 through the task's robot; `Ok(evaluations)`, 0 when the task has no torque limits.
pub(super) fn check_torque(ctx: &Context, col: &mut Collector) -> Result<usize> {
    let (Some(robot), Some(limits)) = (ctx.task.robot(), ctx.task.spec().limits.torque.as_ref())
    else {
        return Ok(0);
    };
    check_torque_with(ctx, col, limits, |q, qd, qdd| {
        robot.inverse_dynamics(q, qd, qdd)
    })
}

/// Eq. 8 with any inverse dynamics `tau(θ, θ̇, θ̈)` (radians, N·m).
fn check_torque_with(
    ctx: &Context,
    col: &mut Collector,
    limits: &[f64],
    tau: impl Fn(&[f64], &[f64], &[f64]) -> Vec<f64>,
) -> Result<usize> {
    col.checked(Quantity::Torque);
    let traj = ctx.traj;
    let n = ctx.n_joints;
    let times = traj.check_times(ctx.opts.torque_rate)?;

    let mut evaluations = 0usize;
    // torques at one instant, signed, N·m
    let mut torque_at = |t: f64| -> Result<Vec<f64>> {
        let state: Vec<Vec<f64>> = (0..3)
            .map(|order| {
                traj.joints()
                    .iter()
                    .map(|p| p.eval(t, order) * ctx.to_rad)
                    .collect()
            })
            .collect();
        evaluations += 1;
        let out = tau(&state[0], &state[1], &state[2]);
        if out.len() != n {
            return Err(Error::task(
                Location::field("robot"),
                format!(
                    "inverse dynamics returned {} torques for {n} joints",
                    out.len()
                ),
            ));
        }
        Ok(out)
    };

    let mut sampled = Vec::with_capacity(times.len() * n);
    for &t in &times {
        sampled.extend(torque_at(t)?);
    }
    let ratio = |tau: f64, j: usize| super::sane(tau.abs() / limits[j]);
    for j in 0..n {
        let r: Vec<f64> = (0..times.len())
            .map(|s| ratio(sampled[s * n + j], j))
            .collect();
        let joint_max = r.iter().copied().fold(0.0, f64::max);
        for (s, &rs) in r.iter().enumerate() {
            let left = if s > 0 { r[s - 1] } else { f64::NEG_INFINITY };
            let right = r.get(s + 1).copied().unwrap_or(f64::NEG_INFINITY);
            // the first sample of a plateau counts, so a flat run over the limit is still seen
            let peak = rs > left && rs >= right;
            if !peak || !(rs >= REFINE_FLOOR || rs >= REFINE_NEAR * joint_max) {
                col.ratio(Quantity::Torque, j, times[s], rs);
                continue;
            }
            let a = times[s.saturating_sub(1)];
            let b = times[(s + 1).min(times.len() - 1)];
            let mut best = (rs, times[s], sampled[s * n + j]);
            let mut g = |t: f64| -> Result<f64> {
                let tau_j = torque_at(t)?[j];
                let rt = ratio(tau_j, j);
                if rt > best.0 {
                    best = (rt, t, tau_j);
                }
                Ok(rt)
            };
            golden_max(a, b, &mut g)?;
            let (rt, t, tau_j) = best;
            if ctx.over(rt) {
                let k = traj.joint(j).piece_index(t);
                col.violate(
                    k,
                    rt,
                    Violation::new(j, Quantity::Torque, t, tau_j, limits[j]),
                );
            } else {
                col.ratio(Quantity::Torque, j, t, rt);
            }
        }
    }
    Ok(evaluations)
}

/// Golden-section search for the maximum of `g` on [a, b] (`GOLDEN_STEPS` shrinks); `g` keeps
/// its own record of the best point it was asked about.
fn golden_max(a: f64, b: f64, g: &mut impl FnMut(f64) -> Result<f64>) -> Result<()> {
    if !(b > a) {
        return Ok(());
    }
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let mut c = b - phi * (b - a);
    let mut d = a + phi * (b - a);
    let (mut gc, mut gd) = (g(c)?, g(d)?);
    for _ in 0..GOLDEN_STEPS {
        if gc > gd {
            b = d;
            d = c;
            gd = gc;
            c = b - phi * (b - a);
            gc = g(c)?;
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + phi * (b - a);
            gd = g(d)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{Collector, Context, VerifyOptions};
    use super::*;
    use crate::task::{LimitsSpec, Task, TaskSpec};
    use crate::trajectory::{Piecewise, Trajectory};
    use crate::AngleUnit;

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
        let evals = check_torque_with(&ctx, &mut col, &[1.0], |q, _, _| {
            let x = (q[0] - centre) / width;
            vec![background + height * (-x * x).exp()]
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
