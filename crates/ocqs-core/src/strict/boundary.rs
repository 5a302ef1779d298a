//! An independent test of the boundary states: can a joint starting in `(q0, v0, a0)` (ending in
//! `(qe, v1, a1)`) stay within its velocity limit and its position range at all?
//!
//! It shares nothing with the planner (no runs, no turns): from a moving state, the velocity that
//! is lowest at every instant is the one of the hardest brake (jerk `−J` until `a = −A`, then
//! `a = −A`; any admissible motion has `v' ≥ −A`, `v'' ≥ −J`, so its velocity is at least this
//! one everywhere). Hence the joint cannot come to `v = 0` sooner, nor after a shorter distance,
//! than this brake does (its velocity may still have `a ≠ 0` there, the joint then moves back).
//! If that least distance carries it past the position limit, or the brake's velocity (the least
//! possible) exceeds `V`, no trajectory whatsoever meets the boundary state: the task is
//! genuinely infeasible. The end is the same question for the time-reversed motion
//! `q̂(t) = q(T − t)` (velocity `−v1`, acceleration `a1`).
//!
//! The stop is forced unless the joint can move monotonically from start to end (one run, both
//! boundary velocities along it, enough distance for the speed change): see `stop_forced`.
//! These are necessary conditions, each boundary on its own; they are what the unconstrained
//! planner is measured against (`docs/strict.md` §3, the boundary tests).

use crate::bounds::JointRuns;
use crate::profile::{least_stop, ramp, run_min_distance, KinLimits, Profile, Side, State};
use crate::task::Task;

/// Why one boundary state cannot be met, for one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstruction {
    /// The joint (0-based).
    pub joint: usize,
    /// `start_velocity`, `start_acceleration`, `end_velocity` or `end_acceleration`.
    pub field: &'static str,
    /// Why no trajectory meets it.
    pub reason: String,
}

/// The least peak speed a joint at speed `u ≥ 0` with acceleration `w` along its motion reaches:
/// `u + w²/2J` when `w > 0` (the acceleration cannot drop faster than at rate J), else `u`; and
/// when `w < 0` with `w²/2J > u` the velocity must change sign and reach at least `w²/2J − u`
/// the other way (the acceleration cannot rise faster than at rate J). The larger of the two.
pub fn least_peak_speed(u: f64, w: f64, j_max: f64) -> f64 {
    let nat = w * w / (2.0 * j_max);
    if w > 0.0 {
        u + nat
    } else {
        u.max(nat - u)
    }
}

/// Whether joint j, leaving its start (`at_start`; else its end, time reversed) in direction `s`,
/// must come to `v = 0` at some instant: always, unless its via values make one monotone run in
/// direction `s` that ends (starts) moving the same way, over a distance at least the least
/// monotone change between the two boundary states (the time-optimal ramp of `profile::ramp`
/// with zero boundary accelerations; with nonzero ones the least distance of the run family).
fn stop_forced(task: &Task, j: usize, s: f64, at_start: bool) -> bool {
    let cut = JointRuns::new(&task.joint_via(j));
    if cut.n_runs() != 1 {
        return true;
    }
    let (_, _, dir, d) = cut.run(0);
    let (v0, v1) = (task.start_velocity()[j], task.end_velocity()[j]);
    let (a0, a1) = (task.start_acceleration()[j], task.end_acceleration()[j]);
    // the motion direction at this boundary must be the run's, the other end moving along it
    let this_ok = if at_start { dir == s } else { dir == -s };
    if !this_ok || dir * v0 <= 0.0 || dir * v1 <= 0.0 {
        return true;
    }
    let lim = KinLimits {
        velocity: task.limits().velocity[j],
        acceleration: task.limits().acceleration[j],
        jerk: task.limits().jerk[j],
    };
    if a0 == 0.0 && a1 == 0.0 {
        // the time-optimal speed change between the two boundary speeds
        let (u0, u1) = ((dir * v0).min(dir * v1), (dir * v0).max(dir * v1));
        let change = Profile {
            start: State {
                p: 0.0,
                v: u0,
                a: 0.0,
            },
            phases: ramp(0.0, u1 - u0, &lim).to_vec(),
        };
        return d < change.end().p;
    }
    // with boundary accelerations: the least distance of a monotone motion between the two
    // boundary states is that of the run family (`profile`, proven in `docs/strict.md` §1)
    let start = Side::Fixed {
        v: dir * v0,
        a: dir * a0,
    };
    let end = Side::Fixed {
        v: dir * v1,
        a: -dir * a1,
    };
    run_min_distance(&start, &end, &lim).is_none_or(|m| d < m)
}

/// One boundary state `(q, v, a)` (for the end: the reversed one) against the limits of joint j.
fn one_side(
    task: &Task,
    j: usize,
    q: f64,
    v: f64,
    a: f64,
    fields: (&'static str, &'static str),
) -> Option<Obstruction> {
    if v == 0.0 && a == 0.0 {
        return None;
    }
    let l = task.limits();
    let (vm, am, jm) = (l.velocity[j], l.acceleration[j], l.jerk[j]);
    let s = if v != 0.0 { v.signum() } else { a.signum() };
    let (u, w) = (v.abs(), s * a);
    let peak = least_peak_speed(u, w, jm);
    if peak > vm * (1.0 + 1e-9) {
        return Some(Obstruction {
            joint: j,
            field: fields.1,
            reason: format!(
                "moving at {u} with acceleration {w} along the motion, the speed reaches at \
                 least {peak} (one way or the other) > the velocity limit {vm}"
            ),
        });
    }
    let pos = l.position.as_ref()?;
    if !stop_forced(task, j, s, fields.0.starts_with("start")) {
        return None;
    }
    let [lo, hi] = pos[j];
    let room = if s > 0.0 { hi - q } else { q - lo };
    let (need, _) = least_stop(u, w, am, jm);
    (need > room + 1e-9 * (hi - lo)).then(|| Obstruction {
        joint: j,
        field: fields.0,
        reason: format!(
            "stopping from {u} rad/s (acceleration {w} along the motion) needs at least {need} \
             rad, {room} rad left before the position limit"
        ),
    })
}

/// Every boundary state of `task` that no trajectory can meet (joint order, start before end);
/// empty when every boundary state passes these necessary conditions.
pub fn obstructions(task: &Task) -> Vec<Obstruction> {
    let nv = task.n_via();
    (0..task.n_joints())
        .flat_map(|j| {
            let q = task.joint_via(j);
            [
                one_side(
                    task,
                    j,
                    q[0],
                    task.start_velocity()[j],
                    task.start_acceleration()[j],
                    ("start_velocity", "start_acceleration"),
                ),
                one_side(
                    task,
                    j,
                    q[nv - 1],
                    -task.end_velocity()[j],
                    task.end_acceleration()[j],
                    ("end_velocity", "end_acceleration"),
                ),
            ]
        })
        .flatten()
        .collect()
}

/// The first of `obstructions`, if any.
pub fn obstruction(task: &Task) -> Option<Obstruction> {
    obstructions(task).into_iter().next()
}
