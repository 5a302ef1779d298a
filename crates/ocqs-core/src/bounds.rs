//! Proven lower bounds on the total time of a task (independent of the paper's procedure).
//!
//! Both floors decompose each joint's via sequence at its *turns* (local extrema of the sequence
//! with consecutive repeats merged). A joint must stop (v = 0) at or beyond every turn value, so
//! between two consecutive stops it makes a rest-to-rest motion (in velocity) over at least the
//! distance between the two turn values; the time of such a motion only grows with the distance.
//! Summing the least time of each *run* gives a floor for the joint, and the slowest joint binds
//! (every joint starts and ends together, in either path mode). Proofs: `docs/strict.md` §2.
//!
//! - [`LowerBound::velocity_acceleration`]: each run is a bang-bang motion under `|v| ≤ V`,
//!   `|a| ≤ A` (`T = D/V + V/A` if `D ≥ V²/A`, else `2√(D/A)` from rest to rest). Exact in the
//!   unconstrained mode with zero boundary velocities (the joints that are not the slowest one can
//!   be slowed down to it), a floor otherwise.
//! - [`LowerBound::jerk`]: each run is the time-optimal jerk-limited motion with the accelerations
//!   at interior turns relaxed (free in `[−A, A]`, independently at each end of each run) and the
//!   task's boundary values at the global start and end; each run's least time is bounded from
//!   below by [`crate::profile::min_time_lower`] (the family member that covers at most the
//!   distance, solved to full precision: a time ≤ the exact optimum).
//!
//! Both floors are certificates in floating point: the sum of a joint's runs is multiplied by
//! `1 − FLOOR_MARGIN − 2 n ε` (n runs), which covers the rounding of each run's time
//! ([`FLOOR_MARGIN`], argued there) and of the sum; so no exactly feasible trajectory is below
//! them, and planner outputs can be compared with them without a tolerance.

use crate::profile::{least_stop, min_time_lower, KinLimits, Side, FLOOR_MARGIN};
use crate::task::Task;
use crate::units::PathMode;
use serde::{Deserialize, Serialize};

/// The symmetric limits a floor of joint `j` may assume for a motion in direction `dir` (±1):
/// velocity the range's bound toward `dir`, acceleration and jerk the largest magnitude either
/// range admits. A relaxation of the exact ranges for any motion whose floor argument bounds the
/// velocity only toward the motion (the run family's optimality proof and the cut pieces of
/// `docs/strict.md` §2, §2b use `w ≤ V`, `|w'| ≤ A`, `|w''| ≤ J` and nothing else), so the floors
/// stay proven with asymmetric limits; with symmetric ones it is the limits themselves.
pub(crate) fn floor_limits(task: &Task, j: usize, dir: f64) -> KinLimits {
    let l = task.limits();
    KinLimits {
        velocity: l.toward(1, j, dir),
        acceleration: l.outer(2, j),
        jerk: l.outer(3, j),
    }
}

pub mod constrained;

/// Floors on the total time (seconds). Serialisable both ways (a field left out reads as its
/// default), so that a front end can hand a bound back for [`LowerBound::floor`] and
/// [`LowerBound::gap`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct LowerBound {
    /// Floor from velocity and acceleration limits alone (exact for zero boundary velocities in
    /// the unconstrained mode).
    pub velocity_acceleration: f64,
    /// Floor with jerk limits too (accelerations at turns relaxed).
    pub jerk: f64,
    /// [`LowerBound::velocity_acceleration`] of each joint alone.
    pub per_joint_velocity_acceleration: Vec<f64>,
    /// [`LowerBound::jerk`] of each joint alone.
    pub per_joint_jerk: Vec<f64>,
    /// 0-based index of the joint that binds the jerk floor.
    pub binding_joint: usize,
    /// Floor for the constrained path mode (common via instants; ≥ `jerk`), from cutting the
    /// task at via points (`bounds::constrained::constrained_floor`).
    pub constrained: f64,
    /// The via points (0-based, first and last included) of the cut that gives `constrained`.
    pub constrained_cuts: Vec<usize>,
}

impl LowerBound {
    /// The best proven floor for `path` (seconds): the larger of the two joint floors, and in the
    /// constrained mode the constrained floor too.
    pub fn floor(&self, path: PathMode) -> f64 {
        let best = self.velocity_acceleration.max(self.jerk);
        match path {
            PathMode::Constrained => best.max(self.constrained),
            PathMode::Unconstrained => best,
        }
    }

    /// How far `duration` is above [`LowerBound::floor`] for `path`, in percent (NaN when the
    /// floor is 0: a task whose joints need not move).
    pub fn gap(&self, duration: f64, path: PathMode) -> f64 {
        let floor = self.floor(path);
        if floor > 0.0 {
            100.0 * (duration - floor) / floor
        } else {
            f64::NAN
        }
    }
}

/// A joint's via sequence cut at its turns: the runs between consecutive stops.
#[derive(Debug, Clone, PartialEq)]
pub struct JointRuns {
    /// For each via point, its index in the deduplicated sequence (repeats share one).
    pub dedup_of_via: Vec<usize>,
    /// The deduplicated values `u_0..u_m`.
    pub values: Vec<f64>,
    /// Indices into `values` of the stops: 0, every turn, m (only when m > 0).
    pub stops: Vec<usize>,
}

impl JointRuns {
    /// Cut the via values `q` of one joint.
    pub fn new(q: &[f64]) -> JointRuns {
        let mut values: Vec<f64> = Vec::with_capacity(q.len());
        let mut dedup_of_via = Vec::with_capacity(q.len());
        for &x in q {
            if values.last() != Some(&x) {
                values.push(x);
            }
            dedup_of_via.push(values.len() - 1);
        }
        let m = values.len() - 1;
        let mut stops = vec![0];
        for k in 1..m {
            if (values[k] - values[k - 1]) * (values[k + 1] - values[k]) < 0.0 {
                stops.push(k);
            }
        }
        if m > 0 {
            stops.push(m);
        }
        JointRuns {
            dedup_of_via,
            values,
            stops,
        }
    }
    /// Number of runs (0 when the joint never moves between via values).
    pub fn n_runs(&self) -> usize {
        self.stops.len().saturating_sub(1)
    }
    /// Start value, end value, direction (±1) and distance of run r.
    pub fn run(&self, r: usize) -> (f64, f64, f64, f64) {
        let (a, b) = (self.values[self.stops[r]], self.values[self.stops[r + 1]]);
        ((a), (b), (b - a).signum(), (b - a).abs())
    }
}

/// Least time of a monotone motion under `|v| ≤ V`, `|a| ≤ A` over `d` from velocity `va` to `vb`
/// (both toward the motion, ≥ 0): accelerate at A to the peak `v_p`, cruise, decelerate at A.
/// When `d` is too short for the velocity change the trajectory must overshoot; the time to change
/// the velocity, `|vb − va|/A`, is then still a floor.
pub fn va_run_time(d: f64, va: f64, vb: f64, v: f64, a: f64) -> f64 {
    let need = (va * va - vb * vb).abs() / (2.0 * a);
    if d < need {
        return (va - vb).abs() / a;
    }
    let vp = (a * d + 0.5 * (va * va + vb * vb)).sqrt().min(v);
    let ramps = (2.0 * vp * vp - va * va - vb * vb) / (2.0 * a);
    let cruise = if vp > 0.0 {
        (d - ramps).max(0.0) / vp
    } else {
        0.0
    };
    (vp - va) / a + (vp - vb) / a + cruise
}

/// Boundary of a run at the global start or end, in run coordinates (`v` toward the motion; `a`
/// as the run sees it at that side: actual at the start, mirrored `−a(T)` at the end).
#[derive(Debug, Clone, Copy)]
struct BoundarySide {
    v: f64,
    a: f64,
}

/// Jerk floor of one run: sides relaxed where the task leaves them free, and wherever the fixed
/// boundary state does not admit a monotone run (a relaxation only lowers the time).
fn jerk_run_time(
    d: f64,
    start: Option<BoundarySide>,
    end: Option<BoundarySide>,
    lim: &KinLimits,
) -> f64 {
    // a boundary moving away from the run must first stop: at least the hardest brake's time
    // (`least_stop`: jerk toward −A at once, then −A; its velocity is the least at every instant,
    // so no brake reaches v = 0 sooner — at least |v|/A, and much more when J is small), having
    // overshot by at least the hardest brake's distance (v > 0 until the stop, and the hardest
    // brake's v is the least). The run then starts from rest with a free acceleration over at
    // least d plus that overshoot (the relaxed family's time grows with the distance, §2).
    let mut extra = 0.0;
    let mut dd = d;
    let mut side = |b: Option<BoundarySide>| -> (Side, Side) {
        match b {
            None => (Side::Free { v: 0.0 }, Side::Free { v: 0.0 }),
            Some(b) if b.v < 0.0 => {
                let (over, t) = least_stop(-b.v, -b.a, lim.acceleration, lim.jerk);
                extra += t;
                dd += over;
                (Side::Free { v: 0.0 }, Side::Free { v: 0.0 })
            }
            Some(b) => (Side::Fixed { v: b.v, a: b.a }, Side::Free { v: b.v }),
        }
    };
    let (s_fixed, s_free) = side(start);
    let (e_fixed, e_free) = side(end);
    let d = dd;
    for (s, e) in [
        (s_fixed, e_fixed),
        (s_free, e_fixed),
        (s_fixed, e_free),
        (s_free, e_free),
    ] {
        if let Some(t) = min_time_lower(s, e, d, lim) {
            return extra + t;
        }
    }
    // d shorter than the least distance of the relaxed family: the trajectory overshoots. The
    // family's time at its least distance is no proof here (the family starts its brake from
    // a = 0, the hardest brake from the boundary's own acceleration is shorter); what holds for
    // any trajectory is that it is not monotone, so v = 0 at some instant: a boundary moving
    // toward the run must be brought to rest before the first such instant, and the end reached
    // from rest after the last one (time reversed) — each at least the hardest brake's time,
    // in disjoint intervals (also disjoint from a moving-away side's brake in `extra`, which
    // ends at the first stop or starts at the last one)
    let stop = |b: Option<BoundarySide>| match b {
        Some(b) if b.v >= 0.0 => least_stop(b.v, b.a, lim.acceleration, lim.jerk).1,
        _ => 0.0,
    };
    extra + stop(start) + stop(end)
}

/// Both floors of one run over `d` (velocity–acceleration, jerk); `None` sides are stops at
/// turns (rest, acceleration free), `Some` the task's boundary state in run coordinates.
fn run_floors(
    d: f64,
    start: Option<BoundarySide>,
    end: Option<BoundarySide>,
    lim: &KinLimits,
) -> (f64, f64) {
    let (vmax, amax) = (lim.velocity, lim.acceleration);
    // velocity–acceleration: a side moving away first stops (|v|/A) and, having overshot by
    // v²/2A, comes back over that much more distance
    let mut extra = 0.0;
    let mut dd = d;
    let mut side_v = |b: Option<BoundarySide>| match b {
        Some(b) if b.v < 0.0 => {
            extra += -b.v / amax;
            dd += b.v * b.v / (2.0 * amax);
            0.0
        }
        Some(b) => b.v,
        None => 0.0,
    };
    let (va, vb) = (side_v(start), side_v(end));
    let tv = extra + va_run_time(dd, va, vb, vmax, amax);
    // both are floors of the same run, so is their maximum
    (tv, jerk_run_time(d, start, end, lim).max(tv))
}

/// The jerk floor of one run (the larger of both floors of [`run_floors`]).
fn jerk_run_floor(
    d: f64,
    start: Option<BoundarySide>,
    end: Option<BoundarySide>,
    lim: &KinLimits,
) -> f64 {
    run_floors(d, start, end, lim).1
}

/// Both floors of one joint: (velocity–acceleration, jerk).
fn joint_floors(task: &Task, j: usize) -> (f64, f64) {
    // velocity is not used when the joint never moves (only the brakes, A and J)
    let lim = floor_limits(task, j, 1.0);
    let amax = lim.acceleration;
    let runs = JointRuns::new(&task.joint_via(j));
    let (v0, v1) = (task.start_velocity()[j], task.end_velocity()[j]);
    let (a0, a1) = (task.start_acceleration()[j], task.end_acceleration()[j]);
    let n = runs.n_runs();
    if n == 0 {
        // the joint ends where it started: a nonzero boundary velocity forces a reversal, so the
        // start must be braked to rest (before the first stop) and the end reached from rest
        // (after the last one, time reversed: velocity −v1, acceleration a1), in disjoint
        // intervals; each at least |v|/A and at least the hardest brake's time
        let brake = |v: f64, a: f64| least_stop(v.abs(), a * v.signum(), amax, lim.jerk).1;
        let t_va = (v0.abs() + v1.abs()) / amax;
        let t_j = brake(v0, a0) + brake(-v1, a1);
        return (
            t_va * (1.0 - FLOOR_MARGIN),
            t_va.max(t_j) * (1.0 - FLOOR_MARGIN),
        );
    }
    let (mut t_va, mut t_j) = (0.0, 0.0);
    for r in 0..n {
        let (_, _, s, d) = runs.run(r);
        let start = (r == 0).then_some(BoundarySide {
            v: s * v0,
            a: s * a0,
        });
        let end = (r == n - 1).then_some(BoundarySide {
            v: s * v1,
            a: -s * a1,
        });
        let (tv, tj) = run_floors(d, start, end, &floor_limits(task, j, s));
        t_va += tv;
        t_j += tj;
    }
    // rounding of the run times and of their sum (module docs)
    let keep = 1.0 - FLOOR_MARGIN - 2.0 * n as f64 * f64::EPSILON;
    (t_va * keep, t_j * keep)
}

/// The floors of `task` (seconds); valid for both path modes.
pub fn lower_bound(task: &Task) -> LowerBound {
    let nj = task.n_joints();
    let mut b = LowerBound::default();
    for j in 0..nj {
        let (va, jk) = joint_floors(task, j);
        b.per_joint_velocity_acceleration.push(va);
        b.per_joint_jerk.push(jk);
        if jk > b.jerk {
            b.jerk = jk;
            b.binding_joint = j;
        }
        b.velocity_acceleration = b.velocity_acceleration.max(va);
    }
    let (c, cuts) = constrained::constrained_floor(task);
    b.constrained = c.max(b.jerk).max(b.velocity_acceleration);
    b.constrained_cuts = cuts;
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_kinematic_spec;
    use crate::task::{LimitsSpec, TaskSpec};

    #[test]
    fn puma_velocity_acceleration_floor_is_joint_4() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let b = lower_bound(&task);
        // by hand from Tables 1–2, joint 4 (index 3): runs 105, 90, 40, 160, 70 deg, all shorter
        // than V²/A = 321 deg, so Σ 2√(D/A) with A = 70 deg/s²
        let hand: f64 = [105.0f64, 90.0, 40.0, 160.0, 70.0]
            .iter()
            .map(|d| 2.0 * (d / 70.0).sqrt())
            .sum();
        assert!((hand - 11.253).abs() < 5e-4);
        assert!((b.velocity_acceleration - hand).abs() < 1e-9, "{b:?}");
        assert!((b.per_joint_velocity_acceleration[3] - hand).abs() < 1e-9);
        // the jerk floor lies between the v/a floor and a feasible 13.67 s
        assert!(b.jerk >= b.velocity_acceleration && b.jerk < 13.67, "{b:?}");
    }

    #[test]
    fn floor_and_gap_take_the_mode_s_best_floor() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let b = lower_bound(&task);
        let joint = b.velocity_acceleration.max(b.jerk);
        assert_eq!(b.floor(PathMode::Unconstrained), joint);
        // on the PUMA case the common via instants cost time: the constrained floor is above
        assert!(b.constrained > joint);
        assert_eq!(b.floor(PathMode::Constrained), b.constrained);
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            let f = b.floor(path);
            assert_eq!(b.gap(f, path), 0.0);
            assert!((b.gap(1.5 * f, path) - 50.0).abs() < 1e-12);
        }
        // a task whose joints need not move has floor 0 and no gap
        let mut still = puma600_kinematic_spec();
        still.via_points = vec![still.via_points[0].clone(); 2];
        let s = lower_bound(&Task::new(still).unwrap());
        assert_eq!(s.floor(PathMode::Constrained), 0.0);
        assert!(s.gap(1.0, PathMode::Unconstrained).is_nan());
    }

    #[test]
    fn runs_cut_at_turns() {
        let r = JointRuns::new(&[0.0, 1.0, 1.0, 2.0, 0.5, 0.5, 0.7]);
        assert_eq!(r.values, vec![0.0, 1.0, 2.0, 0.5, 0.7]);
        assert_eq!(r.stops, vec![0, 2, 3, 4]);
        assert_eq!(r.dedup_of_via, vec![0, 1, 1, 2, 3, 3, 4]);
        assert_eq!(JointRuns::new(&[3.0, 3.0]).n_runs(), 0);
    }

    #[test]
    fn single_move_floors_by_hand() {
        // one joint, one run of 10 rad, V = A = J = 1: v/a floor D/V + V/A = 11, jerk floor 12
        let spec = TaskSpec {
            angle_unit: "rad".into(),
            via_points: vec![vec![0.0], vec![10.0]],
            limits: LimitsSpec {
                velocity: vec![1.0],
                acceleration: vec![1.0],
                jerk: vec![1.0],
                ..Default::default()
            },
            ..Default::default()
        };
        let b = lower_bound(&Task::new(spec).unwrap());
        // certificates: at most the exact values, below them only by the rounding margin
        assert!(b.velocity_acceleration <= 11.0 && b.velocity_acceleration >= 11.0 * (1.0 - 2e-12));
        assert!(b.jerk <= 12.0 && b.jerk >= 12.0 * (1.0 - 2e-12), "{b:?}");
    }

    /// A boundary velocity away from the run must be braked under the jerk limit: with J small
    /// the hardest brake (jerk −J from a = 0) takes √(2u/J), far more than u/A, and overshoots
    /// by u·t − J t³/6.
    #[test]
    fn moving_away_boundary_brakes_with_the_jerk_limit() {
        let task = |via: f64, v0: f64| {
            Task::new(TaskSpec {
                angle_unit: "rad".into(),
                via_points: vec![vec![0.0], vec![via]],
                limits: LimitsSpec {
                    velocity: vec![10.0],
                    acceleration: vec![1.0],
                    jerk: vec![0.1],
                    ..Default::default()
                },
                boundary: crate::task::BoundarySpec {
                    start_velocity: Some(vec![v0]),
                    ..Default::default()
                },
                ..Default::default()
            })
            .unwrap()
        };
        // u = 0.5, J = 0.1: t = √(2u/J) = √10 (< A/J = 10, so −A is never reached)
        let t_brake = 10f64.sqrt();
        let over = 0.5 * t_brake - 0.1 * t_brake.powi(3) / 6.0;
        // the joint that never moves: brake, then come back (v/a: u/A = 0.5)
        let b = lower_bound(&task(0.0, 0.5));
        assert!(
            b.jerk <= t_brake && b.jerk >= t_brake * (1.0 - 2e-12),
            "{b:?}"
        );
        assert!((b.velocity_acceleration - 0.5).abs() < 1e-9, "{b:?}");
        // a run of 1 rad started moving away: the brake, then from rest over 1 + overshoot,
        // at least 2√(D/A) by the v/a bound of that rest-to-rest part
        let t = task(1.0, -0.5);
        let b = lower_bound(&t);
        let at_least = (t_brake + 2.0 * (1.0 + over).sqrt()) * (1.0 - 2e-12);
        assert!(b.jerk >= at_least, "{} < {at_least}", b.jerk);
        let out = crate::strict::unconstrained::plan(&t).unwrap();
        crate::strict::check(&out.trajectory, &t, false).unwrap();
        assert!(
            out.trajectory.duration() >= b.jerk,
            "{} {b:?}",
            out.trajectory.duration()
        );
        eprintln!(
            "moving away: floor {} (brake {t_brake}, overshoot {over}), planned {}",
            b.jerk,
            out.trajectory.duration()
        );
    }
}
