//! Strict planner, constrained path: **the portfolio** (`docs/strict.md` §4, §4b, §4c): the
//! full-space design of `strict::nlp` first, and the older members — the LP design
//! (`lp_design.rs`), the profile design (`profile_design.rs`) and the Lin et al. (1983) splines
//! (`crate::lin1983`) — each checked exactly by `strict::check`; the fastest wins; the
//! stop-and-go design (`stop_and_go.rs`) when all fail. Also the entry point at fixed segment
//! durations (`retime`'s constrained timing options).

use super::lp_design::LpOptions;
use super::profile_design::plan_profiles;
use crate::error::{Error, Location, Result};
use crate::report::MethodOutput;
use crate::strict::check;
use crate::task::Task;
use crate::trajectory::Trajectory;

/// Plan the constrained path: a portfolio of three designs, each checked exactly, the fastest
/// wins.
///
/// - the profile design of `profile_design.rs` (jerk-limited runs between searched via states);
/// - the Lin et al. (1983) spline baseline (`lin1983`): slower on typical tasks, but it
///   plans some tasks with boundary velocities that the profile design cannot (a joint whose
///   boundary segment cannot be slowed to the common time), and it bounds the result from above;
/// - the LP design of `lp_design.rs` (per joint a linear program over piecewise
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

/// The constrained strict planner: the full-space design of [`crate::strict::nlp`] (every joint's
/// motion and the segment durations solved together), through `post` (the torque stage).
///
/// The older designs (the portfolio of [`plan_with_post`]: LP design, profile design, Lin 1983)
/// run only when they can matter: when the full-space design fails (no convergence, or its
/// output fails the exact check — counted in the notes, never returned), and when the torque
/// stage had to slow its output down, since a design that is slower kinematically can need less
/// slowing (until torque rows are inside the full-space problem). With one joint every timing
/// is common and the unconstrained planner joins too. The fastest result wins. When every one
/// of them fails, the stop-and-go design (`stop_and_go.rs`) is the last resort.
pub fn plan_full_space(
    task: &Task,
    opts: &crate::strict::nlp::NlpOptions,
    post: &dyn Fn(MethodOutput) -> Result<MethodOutput>,
) -> Result<MethodOutput> {
    let kinematic = crate::strict::nlp::plan_nlp(task, None, opts);
    let before = kinematic
        .as_ref()
        .map_or(f64::NAN, |o| o.trajectory.duration());
    let mut full = kinematic.clone().and_then(post);
    let slowed = full
        .as_ref()
        .map_or(true, |o| !(o.trajectory.duration() <= before));
    // the torque stage slowed the kinematic design: the torque rows inside the full-space
    // problem, started from it
    let in_time = !(full.is_ok() && crate::interrupt::stop_at_deadline());
    // a failure of the torque-aware design is said whichever design wins
    let mut aware_failed = None;
    if let (true, true, Ok(kin)) = (slowed, in_time, &kinematic) {
        let aware = crate::strict::nlp::plan_nlp_torque(task, &kin.trajectory)
            .and_then(|o| o.map(post).transpose());
        match aware {
            Ok(Some(a)) => {
                let faster = full
                    .as_ref()
                    .map_or(true, |f| a.trajectory.duration() < f.trajectory.duration());
                if faster {
                    full = Ok(a);
                }
            }
            Ok(None) => {}
            Err(e) => aware_failed = Some(format!("torque-aware full-space design failed: {e}")),
        }
    }
    let single = (task.n_joints() == 1).then(|| {
        crate::strict::unconstrained::plan(task)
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
            Ok(_) => "the torque stage slowed the kinematic full-space design".to_string(),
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
            (Err(e), Err(_)) => last_resort(task, e, post),
        };
    }
    if let (Ok(b), Some(note)) = (best.as_mut(), aware_failed) {
        b.notes.push(note);
    }
    best.map(|b| no_slower_than_stopping(task, b, post))
}

/// `best`, or the stop-and-go design (`stop_and_go.rs`, through `post`) where that is faster.
/// A motion through the via points can always be as fast as one that stops at each of them, so
/// this bounds what the designs through them return where they stop short of it: on seed-1 soak
/// tasks with one joint's velocity limit far below the others', they were slower
/// (docs/robustness.md). Its segments are planned once and laid out only when their summed time
/// wins, so a task where the designs are faster pays only for the synchronised profiles.
fn no_slower_than_stopping(
    task: &Task,
    best: MethodOutput,
    post: &dyn Fn(MethodOutput) -> Result<MethodOutput>,
) -> MethodOutput {
    let t = best.trajectory.duration();
    let stopping = match super::stop_and_go::StopAndGo::plan(task) {
        Ok(s) if s.duration() < t => s,
        _ => return best,
    };
    match stopping.lay_out(task).and_then(post) {
        Ok(mut o) if o.trajectory.duration() < t => {
            o.notes.push(format!(
                "the designs through the via points found {t} s, slower than stopping at every \
                 via point: the stop-and-go design planned it"
            ));
            o
        }
        _ => best,
    }
}

/// When no other design found a plan (`e` the full-space design's error): the stop-and-go
/// design of `stop_and_go.rs`, through `post`, with a note saying why; else [`nothing_found`].
fn last_resort(
    task: &Task,
    e: Error,
    post: &dyn Fn(MethodOutput) -> Result<MethodOutput>,
) -> Result<MethodOutput> {
    crate::interrupt::check()?;
    match super::stop_and_go::plan_stop_and_go(task).and_then(post) {
        Ok(mut o) => {
            o.notes.push(format!(
                "no other constrained design found a plan ({e}; the LP \
                 design, the profile design and the Lin 1983 splines found none either): the \
                 stop-and-go design planned it, slower than a plan through the via points"
            ));
            Ok(o)
        }
        Err(last) => Err(nothing_found(e, &last)),
    }
}

/// The error when no constrained design found a plan: the full-space design's own error and the
/// stop-and-go design's (`last`), said for what it is (a failure to find one, not a proof that
/// none exists — the boundary states no trajectory meets are refused before planning, by
/// `strict::boundary`).
fn nothing_found(e: Error, last: &Error) -> Error {
    match e {
        Error::Infeasible { at, message } => Error::infeasible(
            at,
            format!(
                "no constrained strict plan found ({message}; the LP design, \
                 the profile design and the Lin 1983 splines found none either; the stop-and-go \
                 design: {last}): not a proof that none exists — limits many orders of \
                 magnitude apart are beyond these designs' numerics (docs/robustness.md)"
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
/// `like`, a plan through the same via points at other durations (the fastest one, retimed),
/// lends the solve its pieces' breaks (`lp_design::design_at`).
/// `TaskError` on `via_times` when `h` is malformed; `Infeasible` naming the joint when no motion
/// of it fits the durations.
pub fn plan_at_durations(
    task: &Task,
    h: &[f64],
    like: Option<&Trajectory>,
) -> Result<MethodOutput> {
    let nseg = task.n_via() - 1;
    if h.len() != nseg {
        return Err(Error::task(
            Location::field("via_times"),
            format!("needs {nseg} segment durations, got {}", h.len()),
        ));
    }
    let repeated = crate::strict::repeated::repeated_segments(task);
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
        let mut out = super::lp_design::plan_lp_at(task, h, like)?;
        out.trajectory = crate::strict::polish::exact_continuity(&out.trajectory, task)?;
        check(&out.trajectory, task, true)?;
        Ok(out)
    };
    crate::strict::repeated::plan_at_durations_with(task, h, &solve)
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
    let h0: Option<Vec<f64>> = start.map(|o| super::lp_design::via_intervals(&o.trajectory));
    // the LP's knot states meet its equalities to the solver's residual: re-integrate exactly
    let lpd = super::lp_design::plan_lp(task, h0.as_deref(), lp).and_then(|mut o| {
        o.trajectory = crate::strict::polish::exact_continuity(&o.trajectory, task)?;
        Ok(o)
    });
    let lpd = checked(lpd).and_then(post);
    crate::interrupt::check()?;
    let spline = spline.and_then(post);
    let prof = prof.and_then(post);
    // one joint: every timing is common, so the unconstrained planner's output (its runs are
    // time-optimal per joint, often at the floor) is a constrained trajectory too
    let single = (task.n_joints() == 1)
        .then(|| checked(crate::strict::unconstrained::plan(task)).and_then(post));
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
