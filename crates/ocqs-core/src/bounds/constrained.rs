//! A floor for the **constrained** path mode (all joints at via point i at one instant `t_i`).
//!
//! The floors of the parent module hold in both modes but ignore the common via instants; on the
//! paper's case they bind through joint 4 alone. Here the via instants are used: cut the task at
//! any set of via points `0 = c_0 < c_1 < … < c_m = n − 1`. The blocks `[t_{c_r}, t_{c_{r+1}}]`
//! are disjoint time intervals common to every joint, so
//!
//! `T ≥ Σ_r max_j F_j(c_r, c_{r+1})`,
//!
//! where `F_j(a, b)` is any lower bound on `t_b − t_a` for joint j alone. The largest such sum
//! over all cuts is found by dynamic programming over the via points (`best[b] = max_{a<b}
//! best[a] + max_j F_j(a, b)`; the single block `[0, n−1]` is the joint floor itself, so the result
//! is never below [`super::LowerBound::jerk`]).
//!
//! `F_j(a, b)` (proof in `docs/strict.md` §2b): the turns of joint j whose neighbouring distinct
//! values both lie inside the block force stops `τ_k ∈ (t_a, t_b)` (the argument of §2); between
//! consecutive stops the runs are the parent module's (rest to rest, accelerations free). From the
//! cut `t_a` to the first stop the joint starts at `q_a` in *any* state and must gain at least the
//! distance `d` to the turn value and be at rest there: its velocity `w(s)` obeys
//! `w ≤ min(V, A (T − s))`, so `d ≤ ∫ min(V, A(T − s)) ds`, i.e. `T ≥ √(2d/A)` for `d ≤ V²/2A`,
//! else `d/V + V/2A` ([`cut_to_stop`]). Mirror for the last stop to the cut at `t_b`. With no stop
//! inside the block the joint covers `|q_b − q_a|` at a speed at most V. At the global start or end
//! (a = 0 or b = n − 1) the task's boundary state is used instead of a cut, as in the parent floor.

use super::{floor_limits, jerk_run_floor, joint_floors, BoundarySide, JointRuns};
use crate::profile::{KinLimits, FLOOR_MARGIN};
use crate::task::Task;

/// Least time from a cut (any state) to rest at distance `d` (or from rest to a cut: the mirror).
pub fn cut_to_stop(d: f64, lim: &KinLimits) -> f64 {
    let (v, a) = (lim.velocity, lim.acceleration);
    if d <= v * v / (2.0 * a) {
        (2.0 * d / a).sqrt()
    } else {
        d / v + v / (2.0 * a)
    }
}

/// Least time from a fixed boundary velocity `v0` (toward the motion when ≥ 0) over `d` to a cut
/// (end velocity free in `[−V, V]`): accelerate at A toward the motion, capped at V; a boundary
/// moving away first stops (`|v0|/A`) and comes back over the extra `v0²/2A`.
pub fn boundary_to_cut(d: f64, v0: f64, lim: &KinLimits) -> f64 {
    let (v, a) = (lim.velocity, lim.acceleration);
    let (extra, d, v0) = if v0 < 0.0 {
        (-v0 / a, d + v0 * v0 / (2.0 * a), 0.0)
    } else {
        (0.0, d, v0.min(v))
    };
    // reach V after (V² − v0²)/2A, then cruise
    let d_acc = (v * v - v0 * v0) / (2.0 * a);
    extra
        + if d <= d_acc {
            ((v0 * v0 + 2.0 * a * d).sqrt() - v0) / a
        } else {
            (v - v0) / a + (d - d_acc) / v
        }
}

/// One joint's pieces, prepared so that `F_j(a, b)` costs O(log n).
struct JointBlocks {
    /// [`floor_limits`] toward `+` and toward `−` (equal for symmetric limits).
    up: KinLimits,
    down: KinLimits,
    /// Via values of the joint.
    q: Vec<f64>,
    /// Turns: (first via index of the turn's group of equal values, last via index, value).
    turns: Vec<(usize, usize, f64)>,
    /// `prefix[k]` = Σ of the rest-to-rest run floors between turns 0..k (`prefix[0] = 0`).
    prefix: Vec<f64>,
    /// Fixed boundary: the floor of the run from the start to turn 0 / from the last turn to the
    /// end (the parent floor's first/last run), and the boundary velocities toward the motion.
    first_run: f64,
    last_run: f64,
    v0: f64,
    v1: f64,
    /// The whole joint's floor (block [0, n − 1]).
    whole: f64,
}

impl JointBlocks {
    fn new(task: &Task, j: usize) -> JointBlocks {
        let (up, down) = (floor_limits(task, j, 1.0), floor_limits(task, j, -1.0));
        let toward = |dir: f64| if dir > 0.0 { up } else { down };
        let q = task.joint_via(j);
        let runs = JointRuns::new(&q);
        let m = runs.values.len() - 1;
        // via index range of every deduplicated value
        let mut first = vec![usize::MAX; m + 1];
        let mut last = vec![0; m + 1];
        for (i, &u) in runs.dedup_of_via.iter().enumerate() {
            first[u] = first[u].min(i);
            last[u] = i;
        }
        let interior = if runs.stops.len() > 2 {
            &runs.stops[1..runs.stops.len() - 1]
        } else {
            &[][..]
        };
        let turns: Vec<(usize, usize, f64)> = interior
            .iter()
            .map(|&u| (first[u], last[u], runs.values[u]))
            .collect();
        let mut prefix = vec![0.0];
        for w in turns.windows(2) {
            let d = (w[1].2 - w[0].2).abs();
            let lim = toward(w[1].2 - w[0].2);
            let t = prefix.last().unwrap() + jerk_run_floor(d, None, None, &lim);
            prefix.push(t);
        }
        let (v0, v1) = (task.start_velocity()[j], task.end_velocity()[j]);
        let (a0, a1) = (task.start_acceleration()[j], task.end_acceleration()[j]);
        let (first_run, last_run) = match (turns.first(), turns.last()) {
            (Some(f), Some(l)) => {
                let (s0, s1) = ((f.2 - q[0]).signum(), (q[q.len() - 1] - l.2).signum());
                let start = BoundarySide {
                    v: s0 * v0,
                    a: s0 * a0,
                };
                let end = BoundarySide {
                    v: s1 * v1,
                    a: -s1 * a1,
                };
                (
                    jerk_run_floor((f.2 - q[0]).abs(), Some(start), None, &toward(s0)),
                    jerk_run_floor((q[q.len() - 1] - l.2).abs(), None, Some(end), &toward(s1)),
                )
            }
            _ => (0.0, 0.0),
        };
        JointBlocks {
            up,
            down,
            whole: joint_floors(task, j).1,
            q,
            turns,
            prefix,
            first_run,
            last_run,
            v0,
            v1,
        }
    }

    /// The floor limits for a motion toward the sign of `dir`.
    fn toward(&self, dir: f64) -> &KinLimits {
        if dir > 0.0 {
            &self.up
        } else {
            &self.down
        }
    }

    /// `F_j(a, b)`: a floor on `t_b − t_a` for this joint alone (module doc).
    fn block(&self, a: usize, b: usize) -> f64 {
        let n = self.q.len();
        if a == 0 && b == n - 1 {
            return self.whole;
        }
        // turns whose group and both neighbouring distinct values lie inside [a, b]
        let lo = self.turns.partition_point(|t| t.0 <= a);
        let hi = self.turns.partition_point(|t| t.1 < b);
        let (qa, qb) = (self.q[a], self.q[b]);
        if lo >= hi {
            let d = (qb - qa).abs();
            let s = (qb - qa).signum();
            let lim = self.toward(s);
            return if a == 0 {
                boundary_to_cut(d, s * self.v0, lim)
            } else if b == n - 1 {
                boundary_to_cut(d, s * self.v1, lim)
            } else {
                d / lim.velocity
            };
        }
        let (f, l) = (&self.turns[lo], &self.turns[hi - 1]);
        let head = if a == 0 {
            self.first_run
        } else {
            cut_to_stop((f.2 - qa).abs(), self.toward(f.2 - qa))
        };
        let tail = if b == n - 1 {
            self.last_run
        } else {
            cut_to_stop((qb - l.2).abs(), self.toward(qb - l.2))
        };
        head + (self.prefix[hi - 1] - self.prefix[lo]) + tail
    }
}

/// The longest block (in via intervals) the cut search considers: exact for tasks of up to
/// `MAX_BLOCK + 1` via points; beyond, any cut is still a floor, so the window trades only
/// tightness for time (measured in `docs/strict.md` §2b: a few times faster on long tasks, the
/// same floor to the digits printed).
pub const MAX_BLOCK: usize = 48;

/// The block floors `F_j(a, b)` of a task, and their best cut.
pub struct BlockFloors {
    joints: Vec<JointBlocks>,
}

impl BlockFloors {
    pub fn new(task: &Task) -> BlockFloors {
        BlockFloors {
            joints: (0..task.n_joints())
                .map(|j| JointBlocks::new(task, j))
                .collect(),
        }
    }

    /// `F_j(a, b)`: a floor on the time joint `j` needs from passing via point `a` to passing via
    /// point `b` (`a < b`), whatever its states there; valid in both path modes.
    #[cfg(test)]
    pub fn joint_block(&self, j: usize, a: usize, b: usize) -> f64 {
        self.joints[j].block(a, b)
    }

    /// `max_j F_j(a, b)`: a floor on `t_b − t_a` in the constrained mode.
    pub fn block(&self, a: usize, b: usize) -> f64 {
        self.joints
            .iter()
            .map(|jb| jb.block(a, b))
            .fold(0.0, f64::max)
    }

    /// The largest `Σ_r max_j F_j(c_r, c_{r+1})` over all cuts whose blocks span at most
    /// [`MAX_BLOCK`] via intervals, and the cut (dynamic programming over the via points,
    /// O(n · MAX_BLOCK · joints · log n)). Any cut gives a floor, so the window only trades
    /// tightness for time on long tasks; the whole task as one block is §2's joint floor, which
    /// the caller takes the maximum with.
    pub fn best_cut(&self) -> (f64, Vec<usize>) {
        let n = self.joints.first().map_or(0, |jb| jb.q.len());
        if n < 2 {
            return (0.0, (0..n).collect());
        }
        let mut best = vec![f64::NEG_INFINITY; n];
        let mut from = vec![0usize; n];
        best[0] = 0.0;
        for b in 1..n {
            for a in b.saturating_sub(MAX_BLOCK)..b {
                let t = best[a] + self.block(a, b);
                if t > best[b] {
                    best[b] = t;
                    from[b] = a;
                }
            }
        }
        let mut cuts = vec![n - 1];
        while *cuts.last().unwrap() > 0 {
            cuts.push(from[*cuts.last().unwrap()]);
        }
        cuts.reverse();
        (best[n - 1], cuts)
    }
}

/// The constrained-mode floor (seconds) and the cut via points that give it. Like the parent's
/// floors, a certificate in floating point: the best cut's sum is multiplied by
/// `1 − FLOOR_MARGIN − 4 n ε` (each closed-form piece is within a few ulps; the prefix
/// differences and the sum over blocks add at most ~2 n rounding units of the total).
pub fn constrained_floor(task: &Task) -> (f64, Vec<usize>) {
    let (t, cuts) = BlockFloors::new(task).best_cut();
    let keep = 1.0 - FLOOR_MARGIN - 4.0 * task.n_via() as f64 * f64::EPSILON;
    (t * keep, cuts)
}

/// The velocity–acceleration part of a rest-to-rest run, for tests.
#[cfg(test)]
fn va_rest_to_rest(d: f64, lim: &KinLimits) -> f64 {
    super::va_run_time(d, 0.0, 0.0, lim.velocity, lim.acceleration)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::lower_bound;
    use crate::examples::puma600_kinematic_spec;
    use crate::strict::tests::random_task;
    use proptest::prelude::*;

    #[test]
    fn cut_pieces_are_the_closed_forms() {
        let lim = KinLimits {
            velocity: 2.0,
            acceleration: 1.0,
            jerk: 5.0,
        };
        // short: pure deceleration at A from √(2Ad)
        assert!((cut_to_stop(1.0, &lim) - 2f64.sqrt()).abs() < 1e-15);
        // long: cruise at V, then V/A to stop (d = 2 + 6)
        assert!((cut_to_stop(8.0, &lim) - (3.0 + 2.0)).abs() < 1e-15);
        // from rest: a cut needs half of a rest-to-rest run's acceleration phases
        assert!(boundary_to_cut(1.0, 0.0, &lim) < va_rest_to_rest(1.0, &lim));
        // moving away: stop (0.5 s), come back over 1 + 0.125
        let t = boundary_to_cut(1.0, -0.5, &lim);
        assert!((t - (0.5 + (2.0 * 1.125f64).sqrt())).abs() < 1e-12);
    }

    #[test]
    fn puma_constrained_floor_is_above_the_joint_floor() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let b = lower_bound(&task);
        let (c, cuts) = constrained_floor(&task);
        assert!(c >= b.jerk, "{c} < {}", b.jerk);
        assert_eq!(cuts.first(), Some(&0));
        assert_eq!(cuts.last(), Some(&(task.n_via() - 1)));
        eprintln!(
            "PUMA constrained floor {c:.4} s (jerk floor {:.4} s), cuts {cuts:?}",
            b.jerk
        );
    }

    proptest! {
        /// The dynamic programme finds the best cut: equal to brute force over all 2^(n−2) cuts,
        /// never below the joint floor, and its cut's blocks add up to it.
        #[test]
        fn best_cut_is_the_brute_force_maximum(spec in random_task(8)) {
            let task = Task::new(spec).unwrap();
            let bf = BlockFloors::new(&task);
            let n = task.n_via();
            let (c, cuts) = bf.best_cut();
            let mut brute = f64::NEG_INFINITY;
            for mask in 0u32..(1 << (n - 2)) {
                let mut pts = vec![0];
                pts.extend((1..n - 1).filter(|i| mask >> (i - 1) & 1 == 1));
                pts.push(n - 1);
                let t: f64 = pts.windows(2).map(|w| bf.block(w[0], w[1])).sum();
                brute = brute.max(t);
            }
            prop_assert!((c - brute).abs() <= 1e-12 * c.max(1.0), "{c} vs {brute}");
            let sum: f64 = cuts.windows(2).map(|w| bf.block(w[0], w[1])).sum();
            prop_assert!((sum - c).abs() <= 1e-12 * c.max(1.0));
            prop_assert!(c >= lower_bound(&task).jerk * (1.0 - 1e-12));
        }
    }
}
