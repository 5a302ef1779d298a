//! The strict planner: minimum time with every limit honoured (beyond the paper).
//!
//! Every joint motion is a chain of jerk-limited [`crate::profile`] runs, so position, velocity,
//! acceleration and jerk limits hold exactly by construction; [`check`] re-verifies every output
//! with the verifier's kinematic checks (exact per-piece extrema) before it is returned.
//!
//! - [`unconstrained`]: each joint stops exactly at its turns and passes its other via values
//!   while moving monotonically; the turn accelerations are chosen per joint to minimise its time;
//!   the joints are then brought to the slowest one's time.
//! - [`constrained`]: all joints pass via point i at one instant t_i; a portfolio of a profile
//!   design (time-synchronised runs between searched via states), the LP design
//!   (piecewise-constant jerk on a sub-grid, durations by sequential LP) and the Lin 1983
//!   splines; one file per step in `strict/constrained/`.
//! - [`torque`]: the torque limits (§III.7) applied to either mode's output.
//!
//! Design and numbers: `docs/strict.md` (§3–4 the modes, §5 torque, §6 measurements).

pub mod boundary;
// (dead code: entry points kept for the measurement examples and tests)
#[allow(dead_code, clippy::type_complexity)]
pub mod constrained;
mod lp_ipm;
// The full-space constrained solver, under construction (not yet wired into the portfolio): its
// dead code and style lints are allowed until it is; correctness lints stay on.
#[allow(dead_code, clippy::style, clippy::complexity)]
pub mod nlp;
pub(crate) mod polish;
mod repeated;
mod representable;
pub(crate) mod slow_repair;
pub mod torque;
pub mod unconstrained;
mod working_limits;

use crate::error::{Error, Location, Result};
use crate::numeric::CompensatedSum;
use crate::options::PlanOptions;
use crate::profile::{ramp, KinLimits, Phase, Profile, State};
use crate::report::MethodOutput;
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::PathMode;
use crate::verify::{Quantity, VerifyOptions};

/// Plan with every limit honoured, in the path mode of `options`.
///
/// With a robot and torque limits, the mode's trajectory then goes through `torque::apply`
/// (§III.7): returned unchanged when it meets them, else slowed locally or uniformly until it
/// does; without them the mode's output is returned as it is. In the constrained mode every
/// portfolio member goes through it, and the fastest result wins. On the unconstrained path a
/// boundary brake the per-joint planner cannot lay out is answered by the constrained plan,
/// noted, when there is one (`constrained_in_place`).
pub fn plan_strict(task: &Task, options: &PlanOptions) -> Result<MethodOutput> {
    // a boundary state no trajectory meets is the task's, whatever the mode (the constrained
    // designs would only report that they found nothing), said in the task's own limits
    if let Some(o) = boundary::obstruction(task) {
        return Err(Error::infeasible(
            Location::field(o.field).joint(o.joint),
            o.reason,
        ));
    }
    with_working_limits(task, None, |t| plan_with(t, options))
}

/// `plan` run on the task with its working limits (`working_limits.rs`: safe for floating
/// point, tighter than the task's or equal to them; the task itself when nothing changes), the
/// limits it capped noted on its output. Every strict plan of the task goes through here: the
/// fastest plan ([`plan_strict`]) and its re-plans to a duration or cycle (`retime`), so a slower
/// plan is made with the same limits as the fastest one that verified (issue 17). The caller's
/// verification is still against the task's own limits. `duration`: the total a re-plan is
/// asked to last, its margins made over it when it is longer than the fastest plan's estimate
/// (`working_limits::working_task`); `None` for the fastest plan.
pub(crate) fn with_working_limits(
    task: &Task,
    duration: Option<f64>,
    plan: impl FnOnce(&Task) -> Result<MethodOutput>,
) -> Result<MethodOutput> {
    let working = working_limits::working_task(task, duration);
    let mut out = plan(working.as_ref().map_or(task, |(w, _)| w))?;
    if let Some((_, w)) = &working {
        out.notes
            .extend(w.capped.iter().map(|(j, q, why, from, to)| {
                format!(
                    "joint {}'s {q} limit {from:.3e} (SI units) {why}: planned with {to:.3e}",
                    j + 1
                )
            }));
    }
    Ok(out)
}

/// [`plan_strict`] with the limits as they are.
fn plan_with(task: &Task, options: &PlanOptions) -> Result<MethodOutput> {
    let torque = |out| torque::apply(task, options.path, options.torque_rate, out);
    match options.path {
        PathMode::Unconstrained => match unconstrained::plan(task) {
            Err(e) if unconstrained::is_brake_past_turn(&e) => past_a_turn(task, options, e),
            out => torque(out?),
        },
        // every member of the portfolio goes through the torque stage before they are compared
        PathMode::Constrained => {
            constrained::plan_full_space(task, &nlp::NlpOptions::default(), &torque)
        }
    }
}

/// A task the per-joint layout refused with `refused`, a brake past a turn: the layout that
/// passes such turns (`unconstrained::plan_passing_turns`) and the constrained plan in place
/// ([`constrained_in_place`]) are both planned and the shorter is kept. Neither is the faster
/// on every task: the per-joint brake ends at rest with zero acceleration, the constrained plan
/// keeps the joints together.
fn past_a_turn(task: &Task, options: &PlanOptions, refused: Error) -> Result<MethodOutput> {
    let passing = unconstrained::plan_passing_turns(task, None)
        .and_then(|out| torque::apply(task, PathMode::Unconstrained, options.torque_rate, out));
    let passing_took = passing.as_ref().ok().map(|o| o.trajectory.duration());
    let in_place = constrained_in_place(task, options, refused.clone());
    let mut out = shorter_of(passing, in_place, refused)?;
    // the constrained plan's note says the per-joint planner could not brake; say that the
    // layout which passes the turn did, only more slowly
    if let Some(t) = passing_took.filter(|&t| out.trajectory.duration() < t) {
        out.notes.push(format!(
            "the per-joint layout whose brakes pass the turns they reach planned {t} s, longer"
        ));
    }
    Ok(out)
}

/// The shorter of two plans of one task, or the one that succeeded; `refused` when both fail.
/// Neither failure is a proof: a layout's least time or range, a constrained design finding
/// nothing, so the refusal that names the planner's limitation stands. Totals the same to the
/// precision a retimed total is met with count as a tie, which `first` wins: two plans retimed
/// to one duration differ only by rounding.
pub(crate) fn shorter_of(
    first: Result<MethodOutput>,
    second: Result<MethodOutput>,
    refused: Error,
) -> Result<MethodOutput> {
    let shorter = |a: &MethodOutput, b: &MethodOutput| {
        b.trajectory.duration()
            < a.trajectory.duration() * (1.0 - crate::numeric::tolerance::DURATION_RTOL)
    };
    match (first, second) {
        (Ok(a), Ok(b)) if shorter(&a, &b) => Ok(b),
        (Ok(a), _) => Ok(a),
        (Err(_), Ok(b)) => Ok(b),
        (Err(_), Err(_)) => Err(refused),
    }
}

/// The constrained strict plan in place of an unconstrained one the per-joint planner refused
/// with `refused`, a brake it cannot lay out ([`unconstrained::is_brake_past_turn`]), through
/// [`in_place_of_brake`].
fn constrained_in_place(
    task: &Task,
    options: &PlanOptions,
    refused: Error,
) -> Result<MethodOutput> {
    // the torque stage in constrained mode keeps the joints together at the via points
    let torque = |out| torque::apply(task, PathMode::Constrained, options.torque_rate, out);
    in_place_of_brake(task, refused, || {
        constrained::plan_full_space(task, &nlp::NlpOptions::default(), &torque)
    })
}

/// A constrained strict plan (`planned`) in place of an unconstrained one the per-joint planner
/// refused with `refused`, a brake it cannot lay out ([`unconstrained::is_brake_past_turn`]):
/// the fastest plan here, the one retimed to a duration or cycle in `retime`. A constrained plan
/// passes every via point, all joints at once, so it is a valid unconstrained plan too, though
/// possibly slower than the unconstrained optimum. Kept, with a note, only when `planned`
/// succeeds and passes the unconstrained check; otherwise `refused` stands unchanged, since the
/// constrained designs failing is no proof either.
pub(crate) fn in_place_of_brake(
    task: &Task,
    refused: Error,
    planned: impl FnOnce() -> Result<MethodOutput>,
) -> Result<MethodOutput> {
    let checked = planned().and_then(|out| check(&out.trajectory, task, false).map(|()| out));
    let Ok(mut out) = checked else {
        return Err(refused);
    };
    out.notes.push(format!(
        "the unconstrained per-joint planner could not brake the boundary velocity ({refused}): \
         this is the constrained strict plan (every joint at each via point at the same instant), \
         valid on the unconstrained path but possibly slower than an unconstrained optimum"
    ));
    Ok(out)
}

/// The symmetric limits the runs of joint `j` are planned with ([`Task::kin_limits`]: the
/// largest magnitudes inside its ranges, so a run honours an asymmetric range too).
pub(crate) fn joint_limits(task: &Task, j: usize) -> KinLimits {
    task.kin_limits(j)
}

/// The time-optimal brake from `(v0, a0)` to rest with zero acceleration, starting at `p0`
/// (joint coordinates); used when a boundary state moves away from its first run. `None` when
/// the brake itself would exceed the velocity limit (e.g. moving at V and still accelerating).
pub(crate) fn brake(p0: f64, v0: f64, a0: f64, lim: &KinLimits) -> Option<Profile> {
    let ph = ramp(a0, -v0, lim);
    let prof = Profile {
        start: State {
            p: p0,
            v: v0,
            a: a0,
        },
        phases: ph.to_vec(),
    };
    let r = prof.range();
    (r.v_max <= lim.velocity * (1.0 + 1e-12) && r.v_min >= -lim.velocity * (1.0 + 1e-12))
        .then_some(prof)
}

/// Concatenate profiles of one joint into a [`Piecewise`] lasting exactly `duration` (the last
/// break is pinned to it; the profiles' durations add up to it to rounding). A joint that never
/// moves is one constant piece.
pub(crate) fn to_piecewise(
    segments: &[Profile],
    hold_at: f64,
    duration: f64,
    j: usize,
) -> Result<Piecewise> {
    let mut breaks = Vec::new();
    let mut coeffs = Vec::new();
    let mut clock = CompensatedSum::default();
    for s in segments {
        s.append_pieces(&mut clock, &mut breaks, &mut coeffs);
    }
    if coeffs.is_empty() {
        breaks = vec![0.0, duration.max(f64::MIN_POSITIVE)];
        coeffs = vec![[hold_at, 0.0, 0.0, 0.0]];
    } else if let Some(last) = breaks.last_mut() {
        if (*last - duration).abs() > 1e-9 * duration.max(1.0) {
            return Err(Error::infeasible(
                Location::field("duration").joint(j),
                format!("internal: joint lasts {last} s, not {duration} s"),
            ));
        }
        if breaks.len() >= 2 && duration > breaks[breaks.len() - 2] {
            *breaks.last_mut().unwrap_or(&mut 0.0) = duration;
        }
    }
    Piecewise::new(breaks, coeffs)
}

/// A constant-acceleration-free dwell of `t` seconds at rest.
pub(crate) fn dwell(p: f64, t: f64) -> Profile {
    Profile {
        start: State { p, v: 0.0, a: 0.0 },
        phases: vec![Phase {
            duration: t,
            jerk: 0.0,
        }],
    }
}

/// Check a strict output (radians) with the verifier's kinematic checks at its own tolerance
/// (`verify::verify_kinematics`: per-piece extrema of v, a, j; the position range; continuity of
/// θ, θ̇, θ̈ at every break within the time axis' resolution; via points in order, together on the
/// constrained path; boundary values). A failure is a bug, reported as an internal
/// [`Error::infeasible`] rather than returned — except a position range the motion must leave,
/// which is the task's (a boundary velocity that cannot be brought to rest in time), and
/// violations that all miss (a position) or exceed (a velocity or acceleration) by less than
/// the trajectory resolves in double precision, which are its scale's (`representable.rs`).
pub fn check(traj: &Trajectory, task: &Task, constrained: bool) -> Result<()> {
    let path = if constrained {
        PathMode::Constrained
    } else {
        PathMode::Unconstrained
    };
    let unit = task.angle_unit();
    let in_unit = traj.to_unit(unit);
    let mut opts = VerifyOptions::new(path);
    opts.limit_slack = task.working_slack().to_vec();
    let v = crate::verify::verify_kinematics(&in_unit, task, &opts)?;
    let Some(first) = v.violations.first() else {
        return Ok(());
    };
    let at = Location::field(first.quantity.as_str()).joint(first.joint);
    if first.quantity == Quantity::Position {
        return Err(Error::infeasible(
            at,
            format!(
                "the motion needs {} {}, outside the position range (a boundary velocity that \
                 cannot be brought to rest in time)",
                first.value,
                unit.as_str()
            ),
        ));
    }
    let at = match first.via_point {
        Some(i) => at.via_point(i),
        None => at,
    };
    let found = first.describe(unit);
    if let Some(why) = representable::beyond_resolution(in_unit.joints(), &v.violations, unit) {
        return Err(Error::infeasible(at, format!("{why} ({found})")));
    }
    Err(Error::infeasible(
        at,
        format!("internal: strict output fails its check: {found}"),
    ))
}

#[cfg(test)]
mod boundary_tests;
#[cfg(test)]
pub(crate) mod tests;
#[cfg(test)]
mod torque_tests;
