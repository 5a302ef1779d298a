//! A design output a hair over its limits, slowed uniformly until it is not (issue 17).
//!
//! The full-space design's solution meets its rows to the interior point's tolerance, and its
//! exact re-integration moves the jerks by that residual: on rare tasks (limits many orders of
//! magnitude apart) the output ends 10⁻⁶ relative over a velocity, acceleration or jerk limit, and
//! `strict::check` refuses it — the portfolio then fell back to designs up to 40 % slower (soak
//! task 20328 of seed 1). Played `k` times slower (`t → k t`), a trajectory's velocity, acceleration
//! and jerk divide by `k`, `k²`, `k³`; with every boundary velocity and acceleration zero the
//! slowed motion meets the same via points and boundary values. So an output whose only
//! violations are limit excesses of at most [`REPAIR_MAX`] is slowed by the least such `k` and
//! checked again; it costs that fraction of its duration. (When the output is accepted, the
//! older designs of the portfolio do not run: on the rare task where one of them is faster, that
//! is lost — see docs/robustness.md for what it gained and lost on the extreme-scale sweep.)

use super::check;
use crate::error::Result;
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::PathMode;
use crate::verify::{Quantity, VerifyOptions};

/// The largest relative excess of a limit that a uniform slow-down repairs: a residual of the
/// designs' solvers, far below any loss a fallback design costs.
pub(crate) const REPAIR_MAX: f64 = 1e-5;

/// Added to the slow-down factor so that the rounding of the stretched pieces stays inside.
const REPAIR_ROOM: f64 = 1e-9;

/// `traj` when it passes `strict::check` on `path`; else, when its only violations are
/// velocity, acceleration or jerk excesses of at most [`REPAIR_MAX`] and the task's boundary
/// states are at rest, `traj` slowed uniformly by the least factor that removes them, checked;
/// else the check's error.
pub(crate) fn checked_or_slowed(
    traj: Trajectory,
    task: &Task,
    path: PathMode,
) -> Result<Trajectory> {
    let constrained = path == PathMode::Constrained;
    let Err(e) = check(&traj, task, constrained) else {
        return Ok(traj);
    };
    let Some(k) = slow_down(&traj, task, path) else {
        return Err(e);
    };
    let slowed = traj.stretched(traj.duration() * k)?;
    check(&slowed, task, constrained)
        .map(|()| slowed)
        .map_err(|_| e)
}

/// The factor that brings every limit excess of `traj` under its limit, when each is at most
/// [`REPAIR_MAX`], nothing else is violated and the boundary states are at rest.
fn slow_down(traj: &Trajectory, task: &Task, path: PathMode) -> Option<f64> {
    if task.moving_boundary().is_some() {
        return None;
    }
    let in_unit = traj.to_unit(task.angle_unit());
    let opts = VerifyOptions::new(path);
    let v = crate::verify::verify_kinematics(&in_unit, task, &opts).ok()?;
    let mut k = 1.0f64;
    for x in &v.violations {
        let order = match (x.quantity, x.of) {
            (Quantity::Velocity, None) => 1.0,
            (Quantity::Acceleration, None) => 2.0,
            (Quantity::Jerk, None) => 3.0,
            _ => return None,
        };
        let ratio = (x.value / x.limit).abs();
        if !(ratio <= 1.0 + REPAIR_MAX) {
            return None;
        }
        k = k.max(ratio.powf(1.0 / order));
    }
    Some(k * (1.0 + REPAIR_ROOM))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_kinematic_spec;

    /// `plan` played `k` times as long (`k < 1`: faster; `Trajectory::stretched` only slows).
    fn played(plan: &Trajectory, k: f64) -> Trajectory {
        crate::strict::torque::time_scaled(plan, k).unwrap()
    }

    fn puma_plan() -> (Task, Trajectory) {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let opts = crate::strict::nlp::NlpOptions::default();
        let plan = crate::strict::nlp::plan_nlp(&task, None, &opts).unwrap();
        (task, plan.trajectory)
    }

    /// A verified constrained plan played 3·10⁻⁶ faster breaks a limit by about that much less
    /// the design's own margin (`TIGHTEN`, 10⁻⁶); the repair gives it back verified, no longer
    /// than the plan itself (to the room it keeps).
    #[test]
    fn a_plan_a_hair_too_fast_is_slowed_back_within_its_limits() {
        let (task, plan) = puma_plan();
        let t = plan.duration();
        let fast = played(&plan, 1.0 - 3e-6);
        assert!(
            check(&fast, &task, true).is_err(),
            "played faster it must break a limit"
        );
        let repaired = checked_or_slowed(fast, &task, PathMode::Constrained).unwrap();
        crate::strict::tests::assert_verified(&repaired, &task, PathMode::Constrained);
        assert!(
            repaired.duration() <= t * (1.0 + 1e-8),
            "{} vs {t}",
            repaired.duration()
        );
    }

    /// Too far over (10⁻³ faster), it is refused as before.
    #[test]
    fn a_plan_far_over_its_limits_is_refused() {
        let (task, plan) = puma_plan();
        assert!(
            checked_or_slowed(played(&plan, 1.0 - 1e-3), &task, PathMode::Constrained).is_err()
        );
    }
}
