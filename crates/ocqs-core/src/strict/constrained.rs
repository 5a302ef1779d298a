//! Strict planner, constrained path: every joint is at via point i at one common instant t_i.
//!
//! [`plan`] is a portfolio of three designs, each checked exactly by `check`; the fastest wins
//! (the third, the LP design, lives in [`super::constrained_lp`]).
//!
//! **Profile design.** The segment between via points i and i+1 lasts `h_i` for every joint. Per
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
//! (`constrained_search.rs`): all joints' states at one via point re-chosen at once, which is
//! moving the via time with every joint re-optimised for it.
//!
//! **Spline design.** The Lin et al. (1983) baseline of [`crate::lin1983`]: C2 cubic splines
//! with shared knot times, globally scaled to the binding limit.

#[path = "constrained_search.rs"]
mod search;

use super::constrained_lp::LpOptions;
use super::unconstrained::reversed;
use super::{brake, check, dwell, joint_limits, to_piecewise};
use crate::error::{Error, Location, Result};
use crate::profile::{
    in_intervals, min_time_run, stretch_intervals, stretch_run, KinLimits, Profile, Side,
};
use crate::report::{JointRow, MethodOutput};
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::AngleUnit;

/// The kind of state a joint has at an interior via point.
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

/// Plan the constrained path: a portfolio of three designs, each checked exactly, the fastest
/// wins.
///
/// - the profile design of this module (jerk-limited runs between searched via states);
/// - the Lin et al. (1983) spline baseline (`lin1983`): slower on typical tasks, but it
///   plans some tasks with boundary velocities that the profile design cannot (a joint whose
///   boundary segment cannot be slowed to the common time), and it bounds the result from above;
/// - the LP design of `strict::constrained_lp` (per joint a linear program over piecewise
///   cubics with constant-jerk sub-pieces on adaptive per-joint grids, durations by sequential
///   LP), started from the via intervals of the faster of the other two members.
///
/// With one joint every timing is common, and the unconstrained planner of
/// `strict::unconstrained` joins as a fourth member (its output is often at the floor).
///
/// A member that fails (or whose output fails the exact check) drops out.
/// `MethodOutput::notes` says which design won and every member's time.
pub fn plan(task: &Task) -> Result<MethodOutput> {
    plan_with(task, &LpOptions::default())
}

/// The constrained strict planner: the full-space design of [`super::nlp`] (every joint's
/// motion and the segment durations solved together), through `post` (the torque stage).
///
/// The older designs (the portfolio of [`plan_with_post`]: LP design, profile design, Lin 1983)
/// run only when they can matter: when the full-space design fails (no convergence, or its
/// output fails the exact check — counted in the notes, never returned), and when the torque
/// stage had to slow its output down, since a design that is slower kinematically can need less
/// slowing (until torque rows are inside the full-space problem). With one joint every timing
/// is common and the unconstrained planner joins too. The fastest result wins.
pub fn plan_full_space(
    task: &Task,
    opts: &super::nlp::NlpOptions,
    post: &dyn Fn(MethodOutput) -> Result<MethodOutput>,
) -> Result<MethodOutput> {
    let kinematic = super::nlp::plan_nlp(task, None, opts);
    let before = kinematic
        .as_ref()
        .map_or(f64::NAN, |o| o.trajectory.duration());
    let full = kinematic.and_then(post);
    let slowed = full
        .as_ref()
        .map_or(true, |o| !(o.trajectory.duration() <= before));
    let single = (task.n_joints() == 1).then(|| {
        super::unconstrained::plan(task)
            .and_then(|o| check(&o.trajectory, task, true).map(|()| o))
            .and_then(post)
    });
    let mut best = match (full, single) {
        (Ok(a), Some(Ok(b))) if b.trajectory.duration() < a.trajectory.duration() => Ok(b),
        (Ok(a), _) => Ok(a),
        (Err(_), Some(Ok(b))) => Ok(b),
        (Err(e), _) => Err(e),
    };
    // past a time limit, a full-space design in hand is the answer
    if slowed && !(best.is_ok() && crate::interrupt::stop_at_deadline()) {
        let reason = match &best {
            Ok(_) => "the torque stage slowed the full-space design".to_string(),
            Err(e) => format!("full-space design failed ({e})"),
        };
        let other = plan_with_post(task, &LpOptions::default(), post);
        best = match (best, other) {
            (Ok(a), Ok(b)) if b.trajectory.duration() < a.trajectory.duration() => {
                let mut b = b;
                b.notes.push(format!("{reason}: the older designs won"));
                Ok(b)
            }
            (Ok(mut a), _) => {
                a.notes
                    .push(format!("{reason}; the older designs were no faster"));
                Ok(a)
            }
            (Err(_), Ok(mut b)) => {
                b.notes
                    .push(format!("{reason}: the older designs planned it"));
                Ok(b)
            }
            (Err(e), Err(_)) => Err(nothing_found(e)),
        };
    }
    best
}

/// The error when no constrained design found a plan: the full-space design's own error, said
/// for what it is (a failure to find one, not a proof that none exists — the boundary states
/// no trajectory meets are refused before planning, by `strict::boundary`).
fn nothing_found(e: Error) -> Error {
    match e {
        Error::Infeasible { at, message } => Error::infeasible(
            at,
            format!(
                "no constrained strict plan found ({message}; the LP design, the profile design \
                 and the Lin 1983 splines found none either): not a proof that none exists — \
                 limits many orders of magnitude apart are beyond these designs' numerics \
                 (docs/robustness.md)"
            ),
        ),
        other => other,
    }
}

/// The constrained strict motion whose segment durations are exactly `h` (seconds, one per
/// segment between consecutive via points): what `via_times`, a control `cycle` and a stretched
/// `duration` with moving boundaries need. Every joint is planned for the given durations (the
/// LP design at fixed durations), re-integrated exactly and checked like every strict output.
/// Between two equal via points (every joint the same value) a segment may last 0, or rest any
/// positive time when the solve of the whole path fails there (`repeated.rs`: a cycle gives such
/// a segment one cycle).
/// `TaskError` on `via_times` when `h` is malformed; `Infeasible` naming the joint when no motion
/// of it fits the durations.
pub fn plan_at_durations(task: &Task, h: &[f64]) -> Result<MethodOutput> {
    let nseg = task.n_via() - 1;
    if h.len() != nseg {
        return Err(Error::task(
            Location::field("via_times"),
            format!("needs {nseg} segment durations, got {}", h.len()),
        ));
    }
    let repeated = super::repeated::repeated_segments(task);
    let allowed = |i: usize| h[i].is_finite() && (h[i] > 0.0 || (h[i] == 0.0 && repeated[i]));
    if let Some(i) = (0..nseg).position(|i| !allowed(i)) {
        return Err(Error::task(
            Location::field("via_times").via_point(i + 1),
            format!(
                "via times must increase strictly (or stay, between two equal via points); \
                 segment {i} lasts {} s",
                h[i]
            ),
        ));
    }
    let solve = |task: &Task, h: &[f64]| -> Result<MethodOutput> {
        let mut out = super::constrained_lp::plan_lp_at(task, h)?;
        out.trajectory = super::polish::exact_continuity(&out.trajectory, task)?;
        check(&out.trajectory, task, true)?;
        Ok(out)
    };
    super::repeated::plan_at_durations_with(task, h, &solve)
}

/// [`plan`] with the LP design's options (sub-pieces per segment, budget of LP solves).
pub fn plan_with(task: &Task, lp: &LpOptions) -> Result<MethodOutput> {
    plan_with_post(task, lp, &Ok)
}

/// [`plan_with`], each member's checked output passed through `post` (the torque stage) before
/// the members are compared: a member that is slower kinematically can need less slowing for
/// torque and win after it.
pub fn plan_with_post(
    task: &Task,
    lp: &LpOptions,
    post: &dyn Fn(MethodOutput) -> Result<MethodOutput>,
) -> Result<MethodOutput> {
    let checked =
        |r: Result<MethodOutput>| r.and_then(|o| check(&o.trajectory, task, true).map(|()| o));
    // the splines' clamped solve meets the boundary values and continuity to its residual:
    // re-integrated exactly like the LP design's output (cubic pieces have constant jerk)
    let spline = checked(crate::lin1983::plan_lin1983(task).and_then(|mut o| {
        o.trajectory = crate::strict::polish::exact_continuity(&o.trajectory, task)?;
        Ok(o)
    }));
    crate::interrupt::check()?;
    let prof = plan_profiles(task, spline.as_ref().ok().map(|o| &o.trajectory));
    crate::interrupt::check()?;
    // the LP design starts from the via intervals of the faster of the other two members
    let start = match (&spline, &prof) {
        (Ok(s), Ok(p)) if p.trajectory.duration() < s.trajectory.duration() => Some(p),
        (Ok(s), _) => Some(s),
        (Err(_), Ok(p)) => Some(p),
        _ => None,
    };
    let h0: Option<Vec<f64>> = start.map(|o| super::constrained_lp::via_intervals(&o.trajectory));
    // the LP's knot states meet its equalities to the solver's residual: re-integrate exactly
    let lpd = super::constrained_lp::plan_lp(task, h0.as_deref(), lp).and_then(|mut o| {
        o.trajectory = super::polish::exact_continuity(&o.trajectory, task)?;
        Ok(o)
    });
    let lpd = checked(lpd).and_then(post);
    crate::interrupt::check()?;
    let spline = spline.and_then(post);
    let prof = prof.and_then(post);
    // one joint: every timing is common, so the unconstrained planner's output (its runs are
    // time-optimal per joint, often at the floor) is a constrained trajectory too
    let single =
        (task.n_joints() == 1).then(|| checked(super::unconstrained::plan(task)).and_then(post));
    let time = |r: &Result<MethodOutput>| {
        r.as_ref()
            .map_or(f64::INFINITY, |o| o.trajectory.duration())
    };
    let fmt = |t: f64| {
        if t.is_finite() {
            format!("{t:.4} s")
        } else {
            "infeasible".to_string()
        }
    };
    let mut members = vec![
        ("the profile design", prof),
        ("the LP design", lpd),
        ("the Lin 1983 splines", spline),
    ];
    let times: Vec<f64> = members.iter().map(|(_, r)| time(r)).collect();
    let mut summary = format!(
        "constrained strict portfolio: profile design {}, LP design {}, Lin 1983 splines {}",
        fmt(times[0]),
        fmt(times[1]),
        fmt(times[2])
    );
    if let Some(r) = single {
        summary += &format!(", unconstrained planner (one joint) {}", fmt(time(&r)));
        members.push(("the unconstrained planner (one joint)", r));
    }
    let times: Vec<f64> = members.iter().map(|(_, r)| time(r)).collect();
    let mut best = 0;
    for (i, t) in times.iter().enumerate() {
        if *t < times[best] {
            best = i;
        }
    }
    let mut first_err = None;
    for (i, (name, r)) in members.into_iter().enumerate() {
        match r {
            Ok(mut o) if i == best => {
                o.notes.push(format!("{summary}: {name} won"));
                return Ok(o);
            }
            Err(e) if first_err.is_none() => first_err = Some(e),
            _ => {}
        }
    }
    Err(first_err.unwrap_or_else(|| {
        Error::infeasible(
            Location::field("via_points"),
            "internal: no portfolio member",
        )
    }))
}

/// The profile design: via states searched by block moves, segments time-synchronised.
pub(crate) fn plan_profiles(task: &Task, seed: Option<&Trajectory>) -> Result<MethodOutput> {
    let nj = task.n_joints();
    let n = task.n_via();
    let lims: Vec<KinLimits> = (0..nj).map(|j| joint_limits(task, j)).collect();
    let q: Vec<Vec<f64>> = (0..nj).map(|j| task.joint_via(j)).collect();
    let kinds: Vec<Vec<Kind>> = q
        .iter()
        .map(|qj| {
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
        })
        .collect();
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
    let mut pl = Planner {
        task,
        lims,
        q,
        kinds,
        states,
        times: vec![],
    };
    let mut times = vec![vec![SegTimes::default(); n - 1]; nj];
    for (j, row) in times.iter_mut().enumerate() {
        for (i, t) in row.iter_mut().enumerate() {
            *t = pl.seg_times(j, i, &pl.states[j]).ok_or_else(|| {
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
    pl.times = times;
    let stop_all = pl.total();
    if !stop_all.is_finite() {
        // name the joint whose segment cannot last as long as the slowest joint's
        for i in 0..n - 1 {
            let h = (0..nj).map(|j| pl.times[j][i].fast).fold(0.0f64, f64::max);
            if let Some(j) = (0..nj).find(|&j| !in_intervals(&pl.times[j][i].reach, h)) {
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
    }
    pl.search();
    let mut stages = vec![
        ("stops at every via point".to_string(), stop_all),
        ("via states searched from rest".to_string(), pl.total()),
    ];
    if let Some(seed) = seed {
        // a second start: the via states of the spline design, which moves through every via
        // point (turns included) and often sits in a better basin of the search
        if let Some((states, times)) = pl.seeded(seed) {
            let old = (
                std::mem::replace(&mut pl.states, states),
                std::mem::replace(&mut pl.times, times),
            );
            pl.search();
            stages.push((
                "via states searched from the splines".to_string(),
                pl.total(),
            ));
            if !(pl.total() < stages[1].1) {
                (pl.states, pl.times) = old;
            }
        }
    }
    let h: Vec<f64> = (0..n - 1).map(|i| pl.h(i, None)).collect();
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
        let mut profs = Vec::new();
        for (i, &hi) in h.iter().enumerate() {
            let seg = pl.segment(j, i, &pl.states[j]).ok_or_else(|| {
                Error::infeasible(
                    Location::field("via_points").joint(j).via_point(i),
                    "internal",
                )
            })?;
            let p = seg.profiles(hi, &pl.lims[j]).ok_or_else(|| {
                Error::infeasible(
                    Location::field("duration").joint(j).via_point(i),
                    "internal: segment cannot be stretched to the common time",
                )
            })?;
            profs.extend(p);
        }
        own.push(pl.times[j].iter().map(|t| t.fast).sum::<f64>());
        pieces.push(to_piecewise(&profs, pl.q[j][0], total, j)?);
    }
    let via_times: Vec<Vec<f64>> = t_via.iter().map(|&t| vec![t.min(total); nj]).collect();
    let traj = Trajectory::new(pieces, via_times, AngleUnit::Rad)?;
    check(&traj, pl.task, true)?;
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
