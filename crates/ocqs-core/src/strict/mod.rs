//! The strict planner: minimum time with every limit honoured (beyond the paper).
//!
//! Every joint motion is a chain of jerk-limited [`crate::profile`] runs, so position, velocity,
//! acceleration and jerk limits hold exactly by construction; [`check`] re-verifies every output
//! with the exact per-piece extrema before it is returned.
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
pub mod torque;
pub mod unconstrained;

use crate::error::{Error, Location, Result};
use crate::options::PlanOptions;
use crate::profile::{ramp, KinLimits, Phase, Profile, State};
use crate::report::MethodOutput;
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::PathMode;

/// Plan with every limit honoured, in the path mode of `options`.
///
/// With a robot and torque limits, the mode's trajectory then goes through `torque::apply`
/// (§III.7): returned unchanged when it meets them, else slowed locally or uniformly until it
/// does; without them the mode's output is returned as it is. In the constrained mode every
/// portfolio member goes through it, and the fastest result wins.
pub fn plan_strict(task: &Task, options: &PlanOptions) -> Result<MethodOutput> {
    let torque = |out| torque::apply(task, options.path, options.torque_rate, out);
    match options.path {
        PathMode::Unconstrained => torque(unconstrained::plan(task)?),
        // every member of the portfolio goes through the torque stage before they are compared
        PathMode::Constrained => {
            constrained::plan_full_space(task, &nlp::NlpOptions::default(), &torque)
        }
    }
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
    let mut t = 0.0;
    for s in segments {
        t = s.append_pieces(t, &mut breaks, &mut coeffs);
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

/// Check a strict output exactly (per-piece extrema): limits, position range, via points, boundary
/// conditions. A failure here is a bug, reported as [`Error::infeasible`] rather than returned.
pub fn check(traj: &Trajectory, task: &Task, constrained: bool) -> Result<()> {
    let lim = task.limits();
    let rt = 1e-9;
    for (j, p) in traj.joints().iter().enumerate() {
        for k in 0..p.n_pieces() {
            for (order, name) in [(1usize, "velocity"), (2, "acceleration"), (3, "jerk")] {
                // the exact range (asymmetric limits), not the symmetric part the runs use
                let [lo, hi] = lim.range(order, j);
                let e = p.extremum(k, order);
                if e.max > hi * (1.0 + rt) || e.min < lo * (1.0 + rt) {
                    return Err(Error::infeasible(
                        Location::field(name).joint(j),
                        format!(
                            "internal: strict output reaches [{}, {}] outside [{lo}, {hi}] \
                             at t = {}",
                            e.min, e.max, e.time
                        ),
                    ));
                }
            }
            if let Some(pos) = &lim.position {
                let e = p.extremum(k, 0);
                let [lo, hi] = pos[j];
                let tol = rt * (hi - lo);
                if e.min < lo - tol || e.max > hi + tol {
                    return Err(Error::infeasible(
                        Location::field("position").joint(j),
                        format!(
                            "the motion needs [{}, {}], outside the range [{lo}, {hi}] \
                             (a boundary velocity that cannot be brought to rest in time)",
                            e.min, e.max
                        ),
                    ));
                }
            }
        }
        // acceleration continuity at the breaks (a jump would be an infinite jerk)
        for k in 1..p.n_pieces() {
            let t = p.breaks()[k];
            let h = t - p.breaks()[k - 1];
            let left = crate::trajectory::poly_eval(&p.coeffs()[k - 1], h, 2);
            let right = crate::trajectory::poly_eval(&p.coeffs()[k], 0.0, 2);
            let lv = crate::trajectory::poly_eval(&p.coeffs()[k - 1], h, 1);
            let rv = crate::trajectory::poly_eval(&p.coeffs()[k], 0.0, 1);
            if (left - right).abs() > 1e-7 * lim.acceleration[j]
                || (lv - rv).abs() > 1e-7 * lim.velocity[j]
            {
                return Err(Error::infeasible(
                    Location::field("acceleration").joint(j),
                    format!("internal: discontinuity at t = {t}"),
                ));
            }
        }
        // via points passed at the recorded times
        let q = task.joint_via(j);
        let scale = q.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for (i, row) in traj.via_times().iter().enumerate() {
            let t = row[j];
            let x = p.eval(t.min(traj.duration()), 0);
            if (x - q[i]).abs() > 1e-7 * scale {
                return Err(Error::infeasible(
                    Location::field("via_points").joint(j).via_point(i),
                    format!("internal: passes {x} at t = {t}, not {}", q[i]),
                ));
            }
            if i > 0 && t < traj.via_times()[i - 1][j] {
                return Err(Error::infeasible(
                    Location::field("via_times").joint(j).via_point(i),
                    "internal: via points out of order",
                ));
            }
            if constrained && (t - row[0]).abs() > 1e-9 * traj.duration().max(1.0) {
                return Err(Error::infeasible(
                    Location::field("via_times").joint(j).via_point(i),
                    "internal: joints pass the via point at different times",
                ));
            }
        }
        let d = traj.duration();
        let ends = [
            (p.eval(0.0, 1), task.start_velocity()[j], "start_velocity"),
            (p.eval(d, 1), task.end_velocity()[j], "end_velocity"),
            (
                p.eval(0.0, 2),
                task.start_acceleration()[j],
                "start_acceleration",
            ),
            (p.eval(d, 2), task.end_acceleration()[j], "end_acceleration"),
        ];
        for (i, (got, want, name)) in ends.into_iter().enumerate() {
            let unit = if i < 2 {
                lim.velocity[j]
            } else {
                lim.acceleration[j]
            };
            if (got - want).abs() > 1e-7 * unit {
                return Err(Error::infeasible(
                    Location::field(name).joint(j),
                    format!("internal: boundary value {got}, wanted {want}"),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod boundary_tests;
#[cfg(test)]
pub(crate) mod tests;
#[cfg(test)]
mod torque_tests;
