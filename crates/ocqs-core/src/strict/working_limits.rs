//! The limits the strict planner plans with: the task's own, made safe for floating point
//! (issue 17: limits many orders of magnitude apart). docs/strict.md §1a.
//!
//! Two changes, each only ever *tightening* a limit, so a plan made with the working limits
//! honours the task's; `plan` verifies it against the task's own limits.
//!
//! 1. **Caps on limits that cannot bind.** A joint that travels `D` in all, starting and ending
//!    at speeds up to `v₀` and accelerations up to `a₀`, never needs a velocity above
//!    `v₀ + a₀²/(2J) + min(√(A·D), J^⅓ (D/2)^⅔)` (the peak of a bang-bang move over all of `D`,
//!    in acceleration or in jerk, on top of the boundary speed and what braking a boundary
//!    acceleration adds), nor an acceleration above `a₀ + √(2·J·V)` (a jerk-limited swing across
//!    the whole velocity range). A limit more than [`CAP_SLACK`] times above that bound cannot
//!    set any duration, but left at, say, 10¹⁵⁰ its squares and cubes overflow; it is planned
//!    with [`CAP_SLACK`] times the bound instead (equivalent limits give the same plan).
//! 2. **A margin for the time axis' resolution.** A profile's pieces start at sums of phase
//!    durations; at an instant `t` those are rounded to a few ulps of `t`, and a piece of jerk
//!    `J` evaluated over its rounded length ends its ramp `J·ulp(t)` beyond where the exact
//!    ramp stops — the limit itself when the ramp ends on it. With the jerk limit 10⁷ times the
//!    acceleration limit that is a few 10⁻⁹ of it, more than the verifier's tolerance. Each
//!    velocity and acceleration limit is planned `TIME_ULPS · ε · T · (next limit)` below the
//!    task's, `T` an over-estimate of the duration (the stop-and-go time, [`DURATION_SLACK`]
//!    times): the rounding then stays inside the task's limit. Margins below [`MIN_MARGIN`] of
//!    the limit are not applied (ordinary tasks plan with their limits bit for bit); a ramp
//!    whose margin would exceed [`MAX_MARGIN`] is lengthened until it does not (the jerk, or
//!    acceleration, lowered: [`least_phase`]), never below what the boundary states need.

use crate::profile::{least_stop, min_time_run, KinLimits, Side};
use crate::task::Task;

/// How far above the largest value a motion can use a limit is still taken as it is.
pub(crate) const CAP_SLACK: f64 = 1e3;

/// The shortest phase a velocity or acceleration limit may make the planner resolve, relative to
/// the shortest segment's stop-and-go time: a ramp `A/J` (or `V/A`) shorter than that is planned
/// that long (the jerk, or acceleration, limit lowered to make it so). Each such ramp then costs
/// at most this fraction of a segment; the ramps the task's limits would make could not be told
/// apart from their neighbours on a floating-point time axis much beyond it.
const RAMP_FLOOR: f64 = 1e-8;

/// Ulps of the duration that bound the rounding of a break time (sums of phase durations).
const TIME_ULPS: f64 = 16.0;

/// The stop-and-go time times this over-estimates the duration of a strict plan.
const DURATION_SLACK: f64 = 4.0;

/// Relative margins below this are not applied: they are below the verifier's own tolerance by
/// three orders, and leaving them out keeps ordinary tasks bit-identical.
const MIN_MARGIN: f64 = 1e-12;

/// A margin above this would be a limit the floating-point time axis cannot honour at all (the
/// verifier then reports it); the planner keeps at most this much.
const MAX_MARGIN: f64 = 1e-3;

/// What changed, per joint: the factor on the velocity, acceleration and jerk limits.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WorkingLimits {
    pub factors: Vec<[f64; 3]>,
    /// Limits that were capped, for a note: (joint, quantity, why, the task's, planned with).
    pub capped: Vec<(usize, &'static str, &'static str, f64, f64)>,
}

impl WorkingLimits {
    /// How far, relative to joint j's working velocity, acceleration and jerk limits, a plan
    /// may exceed them and still honour the task's own: `1/factor − 1` — what `strict::check`
    /// allows, and no more (a joint planned with its own limits gets none: another joint's
    /// margin would let its plan through over the task's limit).
    pub fn slack(&self) -> Vec<[f64; 3]> {
        self.factors
            .iter()
            .map(|f| f.map(|x| 1.0 / x - 1.0))
            .collect()
    }
}

/// The task the strict planner plans: `None` when it is the task itself (nothing to change),
/// else a copy with the working limits, and what was capped. `duration`: the total a re-plan
/// is asked to last (`retime`), when it is known; the margins then cover the rounding over it
/// too (`None`, the fastest plan: over [`DURATION_SLACK`] times the stop-and-go time).
pub(crate) fn working_task(task: &Task, duration: Option<f64>) -> Option<(Task, WorkingLimits)> {
    let w = working_limits(task, duration);
    if w.factors.iter().all(|f| *f == [1.0; 3]) {
        return None;
    }
    // a copy the task's own validation refuses (a boundary value on a limit, rounded) is planned
    // with the task's limits as they are
    task.scaled_per_joint(&w.factors)
        .ok()
        .map(|t| (t.with_working_slack(w.slack()), w))
}

/// The factors of [`working_task`].
pub(crate) fn working_limits(task: &Task, duration: Option<f64>) -> WorkingLimits {
    let nj = task.n_joints();
    let mut w = Work {
        lims: (0..nj).map(|j| task.kin_limits(j)).collect(),
        out: WorkingLimits {
            factors: vec![[1.0; 3]; nj],
            capped: Vec::new(),
        },
    };
    for j in 0..nj {
        let (fv, fa) = caps(task, j, &w.lims[j]);
        w.cap(j, 0, fv, CANNOT_BIND);
        w.cap(j, 1, fa, CANNOT_BIND);
    }
    let (total, shortest) = stop_and_go(task, &w.lims);
    if !(total.is_finite() && total > 0.0) {
        return w.out;
    }
    // a retimed plan longer than the estimate rounds its break times over its own duration
    let t_est = (DURATION_SLACK * total).max(duration.unwrap_or(0.0));
    let least_phase = least_phase(shortest, t_est);
    if least_phase > 0.0 {
        for j in 0..nj {
            let l = w.lims[j];
            let least_a = least_factor(task, j, 2) / w.out.factors[j][1];
            w.cap(
                j,
                1,
                (l.velocity / (least_phase * l.acceleration)).max(least_a),
                TOO_SHORT,
            );
            let l = w.lims[j];
            let least_j = least_jerk_factor(task, j, &l);
            w.cap(
                j,
                2,
                (l.acceleration / (least_phase * l.jerk)).max(least_j),
                TOO_SHORT,
            );
        }
    }
    for j in 0..nj {
        for (q, d) in margins(&w.lims[j], t_est).into_iter().enumerate() {
            let least = least_factor(task, j, q + 1) / w.out.factors[j][q];
            w.out.factors[j][q] *= (1.0 - d).max(least.min(1.0));
        }
    }
    w.out
}

/// The shortest ramp `A/J` (or `V/A`) the planner may be asked to resolve: [`RAMP_FLOOR`] of the
/// shortest segment, and at least the ramp whose rounding margin at the plan's end `t_est`
/// ([`margins`]) is [`MAX_MARGIN`] of its limit. A shorter ramp, late in a long plan (another
/// joint's brake from a huge boundary speed lasting 10⁸ s), lasts a few ulps of its start
/// instant, and `J·ulp(t)` then exceeds any margin the acceleration can keep: planned at this
/// length, the rounding stays inside the margin. 0 when neither bound is positive.
fn least_phase(shortest: f64, t_est: f64) -> f64 {
    let by_segment = if shortest.is_finite() && shortest > 0.0 {
        RAMP_FLOOR * shortest
    } else {
        0.0
    };
    let by_resolution = TIME_ULPS * f64::EPSILON * t_est / MAX_MARGIN;
    by_segment.max(by_resolution)
}

/// How many times the least jerk a boundary state needs ([`least_jerk_factor`]) a jerk limit
/// is kept above when it is lowered: room for the velocity margin applied after it.
const JERK_ROOM: f64 = 2.0;

/// The least factor on joint `j`'s jerk limit (as in `l`) that leaves its boundary states
/// feasible: moving at `u` with acceleration `w` along the motion, the speed reaches at least
/// `u + w²/(2J)` (`w > 0`; else `w²/(2J) − u`, `strict::boundary::least_peak_speed`), so the
/// jerk is kept at [`JERK_ROOM`] times the one that brings that to the velocity limit. A jerk
/// lowered for the time axis must not make the task infeasible (soak task 1759 of seed 7: a
/// start at 0.002 rad/s with 0.65 rad/s² along the motion then reached 0.056 rad/s, over its
/// 0.020 rad/s limit, and the plan was refused for it).
fn least_jerk_factor(task: &Task, j: usize, l: &KinLimits) -> f64 {
    let ends = [
        (task.start_velocity()[j], task.start_acceleration()[j]),
        (-task.end_velocity()[j], task.end_acceleration()[j]),
    ];
    ends.iter()
        .filter(|(v, a)| *v != 0.0 || *a != 0.0)
        .map(|&(v, a)| {
            let s = if v != 0.0 { v.signum() } else { a.signum() };
            let (u, w) = (v.abs(), s * a);
            let room = if w > 0.0 {
                l.velocity - u
            } else {
                l.velocity + u
            };
            if room > 0.0 {
                JERK_ROOM * w * w / (2.0 * room) / l.jerk
            } else {
                1.0
            }
        })
        .fold(0.0f64, f64::max)
}

/// The limits as capped so far, and the factors that make them.
struct Work {
    lims: Vec<KinLimits>,
    out: WorkingLimits,
}

impl Work {
    /// Multiply joint `j`'s limit of quantity `q` (0 velocity, 1 acceleration, 2 jerk) by `f` when
    /// it is below 1, and say why.
    fn cap(&mut self, j: usize, q: usize, f: f64, why: &'static str) {
        if !(f < 1.0 && f > 0.0) {
            return;
        }
        let l = &mut self.lims[j];
        let m = match q {
            0 => &mut l.velocity,
            1 => &mut l.acceleration,
            _ => &mut l.jerk,
        };
        self.out.capped.push((j, QUANTITIES[q], why, *m, *m * f));
        *m *= f;
        self.out.factors[j][q] *= f;
    }
}

/// The quantities of a factor's index.
const QUANTITIES: [&str; 3] = ["velocity", "acceleration", "jerk"];

/// Why a limit was capped: it cannot bind (equivalent limits).
pub(crate) const CANNOT_BIND: &str = "cannot bind on this task";

/// Why a limit was capped: its phases would be shorter than the time axis can resolve.
pub(crate) const TOO_SHORT: &str = "makes phases too short for the time axis";

/// The relative margins `[velocity, acceleration]` that cover the rounding of break times over
/// `duration` seconds: each limit's next limit times [`TIME_ULPS`] ulps of the duration, as a
/// fraction of the limit ([`margin`]).
fn margins(l: &KinLimits, duration: f64) -> [f64; 2] {
    let rho = TIME_ULPS * f64::EPSILON * duration;
    [
        margin(l.acceleration * rho / l.velocity),
        margin(l.jerk * rho / l.acceleration),
    ]
}

/// A relative margin as applied: 0 below [`MIN_MARGIN`], at most [`MAX_MARGIN`].
fn margin(delta: f64) -> f64 {
    if delta.is_finite() && delta >= MIN_MARGIN {
        delta.min(MAX_MARGIN)
    } else {
        0.0
    }
}

/// The factors (≤ 1) that bring joint `j`'s velocity and acceleration limits down to
/// [`CAP_SLACK`] times the most a motion of the task can use (module doc, item 1); 1 where the
/// limit is not that far above it, or the joint does not move at all.
fn caps(task: &Task, j: usize, l: &KinLimits) -> (f64, f64) {
    let q = task.joint_via(j);
    let travel: f64 = q.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    let [v0, a0] = boundary_magnitudes(task, j);
    let by_acceleration = (l.acceleration * travel).sqrt();
    let by_jerk = l.jerk.cbrt() * (0.5 * travel).powf(2.0 / 3.0);
    let v_need = v0 + a0 * a0 / (2.0 * l.jerk) + by_acceleration.min(by_jerk);
    let fv = cap_factor(l.velocity, v_need);
    let a_need = a0 + (2.0 * l.jerk * l.velocity * fv).sqrt();
    (fv, cap_factor(l.acceleration, a_need))
}

/// `CAP_SLACK · need / limit` when that is below 1 (and `need` is a positive finite number).
fn cap_factor(limit: f64, need: f64) -> f64 {
    let cap = CAP_SLACK * need;
    if need > 0.0 && cap.is_finite() && limit > cap {
        cap / limit
    } else {
        1.0
    }
}

/// The largest |boundary velocity| and |boundary acceleration| of joint `j` (both ends).
fn boundary_magnitudes(task: &Task, j: usize) -> [f64; 2] {
    let v0 = task.start_velocity()[j]
        .abs()
        .max(task.end_velocity()[j].abs());
    let a0 = task.start_acceleration()[j]
        .abs()
        .max(task.end_acceleration()[j].abs());
    [v0, a0]
}

/// The least factor on joint `j`'s limit of derivative `order` (1 velocity, 2 acceleration) that
/// still admits its boundary values inside the task's range scaled by it (a margin never makes a
/// valid task invalid).
fn least_factor(task: &Task, j: usize, order: usize) -> f64 {
    let [lo, hi] = task.limits().range(order, j);
    let ends = if order == 1 {
        [task.start_velocity()[j], task.end_velocity()[j]]
    } else {
        [task.start_acceleration()[j], task.end_acceleration()[j]]
    };
    // a few ulps up: the product with the limit must not round below the boundary value
    ends.iter()
        .map(|&b| if b > 0.0 { b / hi } else { b / lo })
        .fold(0.0f64, f64::max)
        * (1.0 + 4.0 * f64::EPSILON)
}

/// The stop-and-go time of the task with limits `lims` (every joint at rest at every via point,
/// each segment as long as its slowest joint, plus the brakes of moving boundaries; strict plans
/// are faster: an over-estimate of their duration for the margins), and its shortest segment
/// in which a joint moves.
fn stop_and_go(task: &Task, lims: &[KinLimits]) -> (f64, f64) {
    let nv = task.n_via();
    let (mut total, mut shortest) = (0.0, f64::INFINITY);
    for i in 1..nv {
        let slowest = (0..task.n_joints())
            .map(|j| {
                let d = (task.via_points()[i][j] - task.via_points()[i - 1][j]).abs();
                min_time_run(Side::rest(), Side::rest(), d, &lims[j]).map_or(0.0, |r| r.duration())
            })
            .fold(0.0f64, f64::max);
        total += slowest;
        if slowest > 0.0 {
            shortest = shortest.min(slowest);
        }
    }
    for (j, l) in lims.iter().enumerate() {
        for (v, a) in [
            (task.start_velocity()[j], task.start_acceleration()[j]),
            (task.end_velocity()[j], task.end_acceleration()[j]),
        ] {
            let w = if v < 0.0 { -a } else { a };
            total += least_stop(v.abs(), w, l.acceleration, l.jerk).1;
        }
    }
    (total, shortest)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{LimitsSpec, TaskSpec};

    fn task(v: f64, a: f64, j: f64) -> Task {
        Task::new(TaskSpec {
            angle_unit: "rad".into(),
            via_points: vec![vec![0.0, 0.0], vec![1.0, 2.0], vec![0.5, -1.0]],
            limits: LimitsSpec {
                velocity: vec![v, v],
                acceleration: vec![a, a],
                jerk: vec![j, j],
                ..LimitsSpec::default()
            },
            ..TaskSpec::default()
        })
        .expect("valid task")
    }

    #[test]
    fn ordinary_limits_are_kept_bit_for_bit() {
        assert!(working_task(&task(1.0, 2.0, 5.0), None).is_none());
    }

    #[test]
    fn a_velocity_that_cannot_bind_is_capped_to_the_same_value_at_any_size() {
        let a = working_limits(&task(1e50, 2.0, 5.0), None);
        let b = working_limits(&task(1e150, 2.0, 5.0), None);
        let va = 1e50 * a.factors[0][0];
        let vb = 1e150 * b.factors[0][0];
        assert!((va - vb).abs() <= 1e-12 * va, "{va} vs {vb}");
        // 10³ times the most the move can use: the jerk-limited peak over the 1.5 rad that
        // joint 1 travels, J^⅓·(D/2)^⅔ (below √(A·D) here)
        let peak = 5.0f64.cbrt() * 0.75f64.powf(2.0 / 3.0);
        assert!((va / (CAP_SLACK * peak) - 1.0).abs() < 1e-9, "{va}");
        assert!(a.capped.iter().all(|c| c.2 == CANNOT_BIND));
        assert_eq!(a.capped.len(), 2);
    }

    #[test]
    fn a_jerk_far_above_the_acceleration_gets_a_margin_on_the_acceleration() {
        let w = working_limits(&task(1.0, 2.0, 3e7), None);
        let fa = w.factors[0][1];
        assert!(fa < 1.0 && fa > 1.0 - MAX_MARGIN, "{fa}");
        assert_eq!(w.factors[0][0], 1.0, "velocity needs no margin");
        assert!(w.capped.is_empty());
    }
}
