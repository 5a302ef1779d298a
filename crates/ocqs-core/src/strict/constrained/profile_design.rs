//! Strict planner, constrained path: **the profile design** (`docs/strict.md` §4), a member of
//! the portfolio (`portfolio.rs`).
//!
//! The segment between via points i and i+1 lasts `h_i` for every joint. Per
//! joint, the state at each via point is chosen: at a *turn* (local extremum of the joint's values)
//! it stops with an acceleration `x ≥ 0` toward its next motion, or passes the value while still
//! moving either way (`ViaState::Moving`: the stop happens before or after the via time, inside a
//! braking piece of the adjacent segment); where it *passes* (strictly monotone through) it moves
//! at `w ≥ 0` along its motion with any acceleration `a ∈ [−A, A]`; next to a repeated value it
//! rests. Given the via states, each joint's segment is a monotone [`crate::profile`] run (after a
//! brake, if a state moves against it) whose least time is `T*_ij` and which can be stretched to
//! the durations of [`stretch_intervals`]; the segment lasts `h_i = max_j T*_ij`, feasible when
//! `h_i` lies in every joint's intervals.
//!
//! Starts: every via state at rest (always feasible: rest-to-rest runs stretch without bound), and
//! the via states of the spline design (relaxed toward rest where the profile family cannot join
//! them or cannot stretch to the common time). From each, block moves over the via points
//! (`profile_search.rs`): all joints' states at one via point re-chosen at once, which is
//! moving the via time with every joint re-optimised for it.

#[path = "profile_search.rs"]
mod search;

use crate::error::{Error, Location, Result};
use crate::profile::{
    in_intervals, min_time_run, stretch_intervals, stretch_run, KinLimits, Profile, Side,
};
use crate::report::{JointRow, MethodOutput};
use crate::strict::unconstrained::reversed;
use crate::strict::{brake, check, dwell, joint_limits, to_piecewise};
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::AngleUnit;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Turn,
    Pass,
    Rest,
}

/// The state of joint j at via point i.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ViaState {
    /// Task boundary (joint coordinates).
    Boundary {
        v: f64,
        a: f64,
    },
    /// A turn passed while still moving (joint coordinates, either sign): the joint reaches the
    /// via value at the common instant but stops beyond it (overshoot, `v` along the incoming
    /// motion) or has already stopped and returns (`v` along the outgoing motion). The segment
    /// whose direction `v` opposes starts (or ends) with a time-optimal brake to rest, like a
    /// boundary state; the stop instant is no longer tied to the via time, which is what lets a
    /// turning joint keep pace with the others.
    Moving {
        v: f64,
        a: f64,
    },
    /// Stop with acceleration magnitude x toward the next motion.
    Turn(f64),
    /// Pass at speed `w ≥ 0` along the motion with acceleration `a` along the motion (either
    /// sign; continuous across the via point, so the two adjacent runs share it).
    Pass(f64, f64),
    Rest,
}

/// One joint's segment: an optional brake, the run (or a rest), an optional reversed brake.
#[derive(Debug, Clone)]
struct Segment {
    pre: Option<Profile>,
    /// start position, sign, sides, distance
    run: Option<(f64, f64, Side, Side, f64)>,
    post: Option<Profile>,
    at: f64,
}

impl Segment {
    fn edges(&self) -> f64 {
        self.pre.as_ref().map_or(0.0, |p| p.duration())
            + self.post.as_ref().map_or(0.0, |p| p.duration())
    }
    /// Least time of the segment and the durations it can be stretched to; None if it has no
    /// monotone run.
    fn times(&self, lim: &KinLimits) -> Option<SegTimes> {
        let e = self.edges();
        match self.run {
            None => Some(SegTimes {
                fast: e,
                reach: vec![(e, f64::INFINITY)],
            }),
            Some((_, _, s, t, d)) => {
                let fast = e + min_time_run(s, t, d, lim)?.duration();
                let reach = if self.pre.is_some() || self.post.is_some() {
                    // a dwell at the brake's rest absorbs any extra time
                    vec![(fast, f64::INFINITY)]
                } else {
                    stretch_intervals(s, t, d, lim)?
                        .into_iter()
                        .map(|(a, b)| (a + e, b + e))
                        .collect()
                };
                Some(SegTimes { fast, reach })
            }
        }
    }
    /// The profiles lasting exactly `h`.
    fn profiles(&self, h: f64, lim: &KinLimits) -> Option<Vec<Profile>> {
        let mut out = Vec::new();
        let e = self.edges();
        if let Some(p) = &self.pre {
            out.push(p.clone());
        }
        match self.run {
            None => {
                let rest = h - e;
                if rest > 0.0 {
                    let p = self.pre.as_ref().map_or(self.at, |p| p.end().p);
                    out.push(dwell(p, rest));
                }
            }
            Some((p0, s, a, b, d)) => {
                let fast = min_time_run(a, b, d, lim)?;
                let want = h - e;
                let run = if self.pre.is_some() || self.post.is_some() {
                    if want > fast.duration() {
                        let at = self.pre.as_ref().map_or(p0, |p| p.end().p);
                        if self.pre.is_some() {
                            out.push(dwell(at, want - fast.duration()));
                            fast
                        } else {
                            let r = fast.profile().oriented(p0, s);
                            out.push(r.clone());
                            out.push(dwell(r.end().p, want - fast.duration()));
                            if let Some(p) = &self.post {
                                out.push(p.clone());
                            }
                            return Some(out);
                        }
                    } else {
                        fast
                    }
                } else {
                    stretch_run(a, b, d, lim, want)?
                };
                out.push(run.profile().oriented(p0, s));
            }
        }
        if let Some(p) = &self.post {
            out.push(p.clone());
        }
        Some(out)
    }
}

/// Least time of one joint's segment and the durations it can be stretched to.
#[derive(Debug, Clone, Default)]
struct SegTimes {
    fast: f64,
    reach: Vec<(f64, f64)>,
}

struct Planner<'a> {
    task: &'a Task,
    lims: Vec<KinLimits>,
    /// q[j][i]
    q: Vec<Vec<f64>>,
    kinds: Vec<Vec<Kind>>,
    states: Vec<Vec<ViaState>>,
    /// cached times of segment i for joint j: times[j][i]
    times: Vec<Vec<SegTimes>>,
}

impl<'a> Planner<'a> {
    /// Whether a brake stays inside joint j's position range (a brake overshoots its via value;
    /// the runs never leave the interval between their via values).
    fn in_range(&self, j: usize, p: &Profile) -> bool {
        match &self.task.limits().position {
            None => true,
            Some(pos) => {
                let r = p.range();
                let [lo, hi] = pos[j];
                r.p_min >= lo && r.p_max <= hi
            }
        }
    }

    fn segment(&self, j: usize, i: usize, states: &[ViaState]) -> Option<Segment> {
        let lim = &self.lims[j];
        let (qa, qb) = (self.q[j][i], self.q[j][i + 1]);
        let d = (qb - qa).abs();
        let s = (qb - qa).signum();
        let mut seg = Segment {
            pre: None,
            run: None,
            post: None,
            at: qa,
        };
        let mut pa = qa;
        let mut pb = qb;
        let start = match states[i] {
            ViaState::Boundary { v, a } | ViaState::Moving { v, a } => {
                let side = Side::Fixed { v: s * v, a: s * a };
                if d > 0.0 && side.is_direct(lim) {
                    side
                } else if v == 0.0 && a == 0.0 {
                    Side::rest()
                } else {
                    let p = brake(qa, v, a, lim)?;
                    if !self.in_range(j, &p) {
                        return None;
                    }
                    pa = p.end().p;
                    seg.pre = Some(p);
                    Side::rest()
                }
            }
            ViaState::Turn(x) => Side::turn(x),
            ViaState::Pass(w, a) => Side::Fixed { v: w, a },
            ViaState::Rest => Side::rest(),
        };
        let end = match states[i + 1] {
            ViaState::Boundary { v, a } | ViaState::Moving { v, a } => {
                let side = Side::Fixed {
                    v: s * v,
                    a: -s * a,
                };
                if d > 0.0 && side.is_direct(lim) {
                    side
                } else if v == 0.0 && a == 0.0 {
                    Side::rest()
                } else {
                    let p = reversed(&brake(qb, -v, a, lim)?);
                    if !self.in_range(j, &p) {
                        return None;
                    }
                    pb = p.start.p;
                    seg.post = Some(p);
                    Side::rest()
                }
            }
            ViaState::Turn(x) => Side::turn(x),
            // the end side holds the mirror image's acceleration (−a along the motion)
            ViaState::Pass(w, a) => Side::Fixed { v: w, a: -a },
            ViaState::Rest => Side::rest(),
        };
        let dd = (pb - pa).abs();
        if dd > 0.0 {
            let ss = (pb - pa).signum();
            if d > 0.0 && ss != s {
                return None; // a brake carried the joint past the segment's end
            }
            // after a brake both sides are at rest, so the direction may be either
            seg.run = Some((pa, ss, start, end, dd));
        }
        Some(seg)
    }

    /// Via states read off a constrained trajectory `seed` (its velocity and acceleration at the
    /// via times) and their segment times, if every segment has a run.
    fn seeded(&self, seed: &Trajectory) -> Option<(Vec<Vec<ViaState>>, Vec<Vec<SegTimes>>)> {
        let nj = self.q.len();
        let n = self.q[0].len();
        let mut states = self.states.clone();
        for (j, row) in states.iter_mut().enumerate() {
            let p = seed.joint(j);
            for (i, st) in row.iter_mut().enumerate().take(n - 1).skip(1) {
                let t = seed.via_times()[i][j];
                let (v, a) = (p.eval(t, 1), p.eval(t, 2));
                let l = &self.lims[j];
                let (v, a) = (
                    v.clamp(-l.velocity, l.velocity),
                    a.clamp(-l.acceleration, l.acceleration),
                );
                let s = (self.q[j][i + 1] - self.q[j][i]).signum();
                *st = match self.kinds[j][i] {
                    Kind::Rest => ViaState::Rest,
                    Kind::Pass if s * v >= 0.0 => ViaState::Pass(s * v, s * a),
                    Kind::Pass | Kind::Turn => ViaState::Moving { v, a },
                };
            }
        }
        // the profile family cannot join every pair of spline states (e.g. a deceleration
        // through a short segment): relax the ends of such a segment toward rest until it can
        let relax = |st: ViaState| match st {
            ViaState::Pass(w, a) if a != 0.0 => ViaState::Pass(w, 0.0),
            ViaState::Pass(..) | ViaState::Moving { .. } => match st {
                ViaState::Moving { .. } => ViaState::Turn(0.0),
                _ => ViaState::Pass(0.0, 0.0),
            },
            other => other,
        };
        // relaxing one end can break the neighbouring segment: repeat (rest always joins)
        for j in (0..nj).flat_map(|j| [j; 4]) {
            for i in 0..n - 1 {
                for _ in 0..3 {
                    if self.seg_times(j, i, &states[j]).is_some() {
                        break;
                    }
                    if i > 0 {
                        states[j][i] = relax(states[j][i]);
                    }
                    if i + 1 < n - 1 {
                        states[j][i + 1] = relax(states[j][i + 1]);
                    }
                }
            }
        }
        let all_times = |states: &[Vec<ViaState>]| {
            (0..nj)
                .map(|j| {
                    (0..n - 1)
                        .map(|i| self.seg_times(j, i, &states[j]))
                        .collect::<Option<Vec<_>>>()
                })
                .collect::<Option<Vec<_>>>()
        };
        let mut times = all_times(&states)?;
        // a joint that cannot be stretched to its segment's common time: relax its ends too
        for _ in 0..3 * n {
            let mut changed = false;
            for i in 0..n - 1 {
                let h = (0..nj).map(|j| times[j][i].fast).fold(0.0f64, f64::max);
                for j in 0..nj {
                    if !in_intervals(&times[j][i].reach, h) {
                        for k in [i, i + 1] {
                            if k > 0 && k < n - 1 && relax(states[j][k]) != states[j][k] {
                                states[j][k] = relax(states[j][k]);
                                changed = true;
                            }
                        }
                    }
                }
            }
            if !changed {
                break;
            }
            times = all_times(&states)?;
        }
        Some((states, times))
    }

    fn seg_times(&self, j: usize, i: usize, states: &[ViaState]) -> Option<SegTimes> {
        self.segment(j, i, states)?.times(&self.lims[j])
    }

    /// h_i for the cached times, if feasible.
    fn h(&self, i: usize, override_j: Option<(usize, &SegTimes)>) -> f64 {
        let nj = self.q.len();
        let t = |j: usize| match override_j {
            Some((oj, tt)) if oj == j => tt,
            _ => &self.times[j][i],
        };
        let h = (0..nj).map(|j| t(j).fast).fold(0.0f64, f64::max);
        if (0..nj).all(|j| in_intervals(&t(j).reach, h)) {
            h
        } else {
            f64::INFINITY
        }
    }

    fn total(&self) -> f64 {
        (0..self.q[0].len() - 1).map(|i| self.h(i, None)).sum()
    }
}

/// The profile design: via states searched by block moves, segments time-synchronised.
pub fn plan_profiles(task: &Task, seed: Option<&Trajectory>) -> Result<MethodOutput> {
    let mut pl = Planner::at_rest(task);
    pl.times = pl.rest_times()?;
    let stop_all = pl.total();
    if !stop_all.is_finite() {
        pl.no_common_time()?;
    }
    pl.search();
    let mut stages = vec![
        ("stops at every via point".to_string(), stop_all),
        ("via states searched from rest".to_string(), pl.total()),
    ];
    if let Some(seed) = seed {
        pl.search_from_seed(seed, &mut stages);
    }
    pl.output(stages)
}

/// What a joint does at each via point, from its via values alone: at the ends and next to a
/// repeated value it rests; elsewhere it turns (a local extremum) or passes (strictly monotone
/// through).
fn via_kinds(qj: &[f64]) -> Vec<Kind> {
    let n = qj.len();
    (0..n)
        .map(|i| {
            if i == 0 || i == n - 1 {
                return Kind::Rest;
            }
            let p = (qj[i] - qj[i - 1]) * (qj[i + 1] - qj[i]);
            if p < 0.0 {
                Kind::Turn
            } else if p > 0.0 {
                Kind::Pass
            } else {
                Kind::Rest
            }
        })
        .collect()
}

impl<'a> Planner<'a> {
    /// The first start of the search: the task's boundary states at the ends, every other via
    /// state at rest (a turn with zero acceleration, a pass at zero speed). The segment times
    /// are not yet computed.
    fn at_rest(task: &'a Task) -> Planner<'a> {
        let nj = task.n_joints();
        let n = task.n_via();
        let lims: Vec<KinLimits> = (0..nj).map(|j| joint_limits(task, j)).collect();
        let q: Vec<Vec<f64>> = (0..nj).map(|j| task.joint_via(j)).collect();
        let kinds: Vec<Vec<Kind>> = q.iter().map(|qj| via_kinds(qj)).collect();
        let states: Vec<Vec<ViaState>> = (0..nj)
            .map(|j| {
                (0..n)
                    .map(|i| {
                        if i == 0 {
                            ViaState::Boundary {
                                v: task.start_velocity()[j],
                                a: task.start_acceleration()[j],
                            }
                        } else if i == n - 1 {
                            ViaState::Boundary {
                                v: task.end_velocity()[j],
                                a: task.end_acceleration()[j],
                            }
                        } else {
                            match kinds[j][i] {
                                Kind::Turn => ViaState::Turn(0.0),
                                Kind::Pass => ViaState::Pass(0.0, 0.0),
                                Kind::Rest => ViaState::Rest,
                            }
                        }
                    })
                    .collect()
            })
            .collect();
        Planner {
            task,
            lims,
            q,
            kinds,
            states,
            times: vec![],
        }
    }

    /// Every joint's segment times at the current via states; a segment without a run can
    /// only be a boundary one (the inner states are at rest): `Error::Infeasible` naming that
    /// boundary.
    fn rest_times(&self) -> Result<Vec<Vec<SegTimes>>> {
        let (nj, n) = (self.task.n_joints(), self.task.n_via());
        let mut times = vec![vec![SegTimes::default(); n - 1]; nj];
        for (j, row) in times.iter_mut().enumerate() {
            for (i, t) in row.iter_mut().enumerate() {
                *t = self.seg_times(j, i, &self.states[j]).ok_or_else(|| {
                    let (field, at) = if i == 0 {
                        ("start_velocity", 0)
                    } else {
                        ("end_velocity", n - 1)
                    };
                    Error::infeasible(
                        Location::field(field).joint(j).via_point(at),
                        "the boundary velocity and acceleration cannot be brought to rest before \
                         the next via point within the limits",
                    )
                })?;
            }
        }
        Ok(times)
    }

    /// With every via state at rest some segment has no common duration: name the joint whose
    /// segment cannot last as long as the slowest joint's (moving boundaries leave gaps in the
    /// durations a segment can take). `Ok` when no joint is found (the search goes on).
    fn no_common_time(&self) -> Result<()> {
        let (nj, n) = (self.task.n_joints(), self.task.n_via());
        for i in 0..n - 1 {
            let h = (0..nj)
                .map(|j| self.times[j][i].fast)
                .fold(0.0f64, f64::max);
            if let Some(j) = (0..nj).find(|&j| !in_intervals(&self.times[j][i].reach, h)) {
                return Err(Error::infeasible(
                    Location::field("duration").joint(j).via_point(i),
                    format!(
                        "with its boundary velocity and acceleration this joint cannot take the \
                         {h} s the slowest joint needs between via points {i} and {}",
                        i + 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A second start: the via states of the spline design `seed`, which moves through every
    /// via point (turns included) and often sits in a better basin of the search. Its stage is
    /// recorded; its result kept only when faster than the search from rest (`stages[1]`).
    fn search_from_seed(&mut self, seed: &Trajectory, stages: &mut Vec<(String, f64)>) {
        let Some((states, times)) = self.seeded(seed) else {
            return;
        };
        let old = (
            std::mem::replace(&mut self.states, states),
            std::mem::replace(&mut self.times, times),
        );
        self.search();
        stages.push((
            "via states searched from the splines".to_string(),
            self.total(),
        ));
        if !(self.total() < stages[1].1) {
            (self.states, self.times) = old;
        }
    }

    /// The trajectory of the current via states: every segment lasts the slowest joint's time
    /// (`h`), each joint's run stretched to it; checked in the constrained mode.
    fn output(&self, stages: Vec<(String, f64)>) -> Result<MethodOutput> {
        let (nj, n) = (self.task.n_joints(), self.task.n_via());
        let h: Vec<f64> = (0..n - 1).map(|i| self.h(i, None)).collect();
        let mut t_via = vec![0.0; n];
        for i in 0..n - 1 {
            t_via[i + 1] = t_via[i] + h[i];
        }
        let total = t_via[n - 1];
        if total <= 0.0 {
            return Err(Error::task(
                Location::field("via_points"),
                "no joint moves: every via point is the same and the boundary values are zero",
            ));
        }
        let mut pieces = Vec::with_capacity(nj);
        let mut own = Vec::with_capacity(nj);
        for j in 0..nj {
            let profs = self.joint_profiles(j, &h)?;
            own.push(self.times[j].iter().map(|t| t.fast).sum::<f64>());
            pieces.push(to_piecewise(&profs, self.q[j][0], total, j)?);
        }
        let via_times: Vec<Vec<f64>> = t_via.iter().map(|&t| vec![t.min(total); nj]).collect();
        let traj = Trajectory::new(pieces, via_times, AngleUnit::Rad)?;
        check(&traj, self.task, true)?;
        let table = (0..nj)
            .map(|j| JointRow {
                joint: j,
                minimized_time: Some(own[j]),
                compensated_time: Some(total),
                ..Default::default()
            })
            .collect();
        Ok(MethodOutput {
            trajectory: traj,
            table,
            stages,
            search_history: vec![],
            notes: vec![],
        })
    }

    /// Joint j's profiles, segment i stretched to last `h[i]` (the search keeps every segment
    /// feasible at its common time, so a failure here is internal).
    fn joint_profiles(&self, j: usize, h: &[f64]) -> Result<Vec<Profile>> {
        let mut profs = Vec::new();
        for (i, &hi) in h.iter().enumerate() {
            let seg = self.segment(j, i, &self.states[j]).ok_or_else(|| {
                Error::infeasible(
                    Location::field("via_points").joint(j).via_point(i),
                    "internal",
                )
            })?;
            let p = seg.profiles(hi, &self.lims[j]).ok_or_else(|| {
                Error::infeasible(
                    Location::field("duration").joint(j).via_point(i),
                    "internal: segment cannot be stretched to the common time",
                )
            })?;
            profs.extend(p);
        }
        Ok(profs)
    }
}
