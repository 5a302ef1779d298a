//! The timing stage after every method's own plan: a total duration asked for (`duration`,
//! `min_duration`), and durations on a control cycle (`cycle`). One place for every method.
//!
//! * Zero boundary velocities and accelerations (every joint, both ends): **uniform time
//!   scaling** `t → k t`, `k ≥ 1` ([`crate::trajectory::Trajectory::stretched`]): velocity / k,
//!   acceleration / k², jerk / k³, so no kinematic limit can be broken that was not broken
//!   before, and the boundary values stay zero. Torque becomes `(τ − c)/k² + c` (eq. 54), which can only leave its limit
//!   where gravity `c` alone is beyond it; the verifier, as always, decides.
//! * Nonzero boundary states (scaling would divide them by k, k²): the strict unconstrained
//!   planner synchronises every joint to the total asked for
//!   ([`crate::strict::unconstrained::plan_to`]); the strict constrained planner re-plans at the
//!   fastest plan's segment durations times k ([`crate::strict::constrained::plan_at_durations`]);
//!   other methods say which can.
//! * Fixed via instants (`via_times`, strict constrained only) are planned by the same
//!   fixed-durations solve; on a constrained path a `cycle` rounds every via instant of the
//!   (stretched) fastest plan up to a multiple of it and re-plans there (each segment rounded up
//!   on its own when that fails, then the same at instants a little longer: [`CYCLE_GROWTH`]).
//! * Below the method's fastest plan: `Error::Infeasible` giving that minimum and the proven
//!   floor.
//!
//! Scaling factors (`velocity_scaling` …) are not applied here but on the task itself
//! ([`Task::scaled`]) before planning, so the plan, its verification and its floors all see the
//! scaled limits.

use crate::bounds::LowerBound;
use crate::error::{Error, Location, Result};
use crate::numeric::tolerance::DURATION_RTOL;
use crate::options::{Method, PlanOptions};
use crate::report::MethodOutput;
use crate::strict::unconstrained::is_brake_past_turn;
use crate::task::{Task, Timing};
use crate::trajectory::Trajectory;
use crate::units::PathMode;

/// Whether every joint starts and ends at rest with zero acceleration.
pub fn rests_at_both_ends(task: &Task) -> bool {
    [
        task.start_velocity(),
        task.end_velocity(),
        task.start_acceleration(),
        task.end_acceleration(),
    ]
    .iter()
    .all(|v| v.iter().all(|&x| x == 0.0))
}

/// The option that asks for the total `target` (for error messages): `duration`,
/// `min_duration` or `cycle`.
fn asking_field(timing: &Timing) -> &'static str {
    if timing.duration.is_some() {
        "duration"
    } else if timing.min_duration.is_some() {
        "min_duration"
    } else {
        "cycle"
    }
}

/// The smallest multiple of `cycle` that is ≥ `t` (computed as an integer times `cycle`, so
/// exports can sample on the grid `i · cycle`). A `t` that is itself `k · cycle` comes back
/// unchanged (from the nearest integer up: `t / cycle` can round above `k`, and its ceiling would
/// add a cycle).
pub fn round_up_to_cycle(t: f64, cycle: f64) -> f64 {
    let mut k = (t / cycle).round().max(1.0);
    while k * cycle < t {
        k += 1.0;
    }
    k * cycle
}

/// Whether `t` is a multiple of `cycle`, to [`DURATION_RTOL`] of `t`.
fn is_multiple(t: f64, cycle: f64) -> bool {
    let k = (t / cycle).round();
    k >= 1.0 && (k * cycle - t).abs() <= DURATION_RTOL * t.max(cycle)
}

/// The total duration the options ask for, given the fastest plan's `fastest` seconds:
/// `duration` itself, at least `min_duration`, or the fastest; then rounded up to the cycle.
pub fn target_duration(
    timing: &Timing,
    fastest: f64,
    bounds: &LowerBound,
    options: &PlanOptions,
) -> Result<f64> {
    let floor = floor(bounds, options.path);
    let minimum = |field: &str, asked: f64| {
        Error::infeasible(
            Location::field(field),
            format!(
                "{asked} s is below the minimum: the fastest {} plan ({} path) takes {fastest} s \
                 (no trajectory can take less than the proven floor {floor} s)",
                options.method.as_str(),
                options.path.as_str()
            ),
        )
    };
    let mut t = match (timing.duration, timing.min_duration) {
        (Some(d), _) if d < fastest => return Err(minimum("duration", d)),
        (Some(d), _) => d,
        (None, Some(m)) => m.max(fastest),
        (None, None) => fastest,
    };
    if let Some(dt) = timing.cycle {
        if dt > t {
            return Err(Error::task(
                Location::field("cycle"),
                format!("{dt} s is longer than the motion ({t} s)"),
            ));
        }
        if timing.duration.is_some() {
            if !is_multiple(t, dt) {
                return Err(Error::task(
                    Location::field("duration"),
                    format!(
                        "{t} s is not a multiple of the cycle {dt} s (e.g. {} s)",
                        round_up_to_cycle(t, dt)
                    ),
                ));
            }
            // the grid's own number, so that exports sample exactly on it
            t = (t / dt).round() * dt;
            if t < fastest {
                return Err(minimum("duration", t));
            }
        } else {
            t = round_up_to_cycle(t, dt);
        }
    }
    Ok(t)
}

/// The best proven floor of a path mode (`PlanResult.gap`'s in Python).
fn floor(bounds: &LowerBound, path: PathMode) -> f64 {
    let best = bounds.jerk.max(bounds.velocity_acceleration);
    match path {
        PathMode::Constrained => best.max(bounds.constrained),
        PathMode::Unconstrained => best,
    }
}

/// Bring `out` (radians) to the duration the timing options ask for, and record the cycle.
/// `bounds` are the task's floors (for the message below the minimum).
pub fn apply(
    task: &Task,
    options: &PlanOptions,
    timing: &Timing,
    bounds: &LowerBound,
    mut out: MethodOutput,
) -> Result<MethodOutput> {
    let fastest = out.trajectory.duration();
    let constrained_strict =
        options.method == Method::Strict && options.path == PathMode::Constrained;
    if timing.via_times.is_some() {
        // planned at the given instants already ([`plan_at_via_times`])
        out.trajectory = out.trajectory.with_cycle(timing.cycle)?;
        return Ok(out);
    }
    if timing.cycle.is_some() && options.path == PathMode::Constrained && !constrained_strict {
        return Err(Error::task(
            Location::field("cycle"),
            format!(
                "on a constrained path every via instant a multiple of the cycle needs method \
                 \"strict\" (its fixed-durations solve); method {:?} can round only the total, \
                 on path \"unconstrained\"",
                options.method.as_str()
            ),
        ));
    }
    let target = target_duration(timing, fastest, bounds, options)?;
    let moving = !rests_at_both_ends(task);
    if constrained_strict && (timing.cycle.is_some() || (target != fastest && moving)) {
        out = replan_constrained(task, options, timing, &out, target)?;
    } else if target != fastest {
        out = stretch(task, options, timing, out, target)?;
    }
    out.trajectory = out.trajectory.with_cycle(timing.cycle)?;
    Ok(out)
}

/// The constrained strict motion through the via instants `instants` (seconds, the first 0):
/// the fixed-durations solve (lent the breaks of `like`, the plan being retimed, when there is
/// one), then the torque stage, which must leave it unchanged (it would slow the instants); the
/// end pinned to the last instant. Errors name `field`.
fn at_instants(
    task: &Task,
    options: &PlanOptions,
    instants: &[f64],
    like: Option<&Trajectory>,
    field: &str,
) -> Result<MethodOutput> {
    // each retry of the cycle rounding is one of these: a stop request ends the search here
    crate::interrupt::check()?;
    let h: Vec<f64> = instants.windows(2).map(|w| w[1] - w[0]).collect();
    // the solve names `via_times` or the limit it could not meet; the user asked for `field`
    let rename = |e: Error| match e {
        Error::Infeasible { at, message } => Error::infeasible(
            Location {
                field: field.to_string(),
                ..at.clone()
            },
            format!(
                "no strict motion found through the via instants {instants:?} s ({}: {message})",
                at.field
            ),
        ),
        other => other,
    };
    let last = instants[instants.len() - 1];
    let mut out = retimed(task, options, Some(last), field, |task| {
        crate::strict::constrained::plan_at_durations(task, &h, like).map_err(rename)
    })?;
    out.trajectory = out.trajectory.stretched(last)?;
    Ok(out)
}

/// `solve`'s constrained strict motion, planned with the working limits of the fastest plan
/// (`strict::with_working_limits`, their margins covering `total` seconds when given), then the
/// torque stage, which must leave it unchanged (it would slow the via instants). Errors name
/// `field`.
fn retimed(
    task: &Task,
    options: &PlanOptions,
    total: Option<f64>,
    field: &str,
    solve: impl FnOnce(&Task) -> Result<MethodOutput>,
) -> Result<MethodOutput> {
    let mut planned = f64::NAN;
    let out = crate::strict::with_working_limits(task, total, |task| {
        let out = solve(task)?;
        planned = out.trajectory.duration();
        crate::strict::torque::apply(task, PathMode::Constrained, options.torque_rate, out)
    })?;
    let got = out.trajectory.duration();
    if (got - planned).abs() > DURATION_RTOL * planned {
        return Err(Error::infeasible(
            Location::field(field),
            format!(
                "at these via instants the torque limits are broken; slowed until they hold the \
                 motion lasts {got} s instead of {planned} s"
            ),
        ));
    }
    Ok(out)
}

/// The last resort of a retimed total: the stop-and-go design (every joint at rest at every
/// interior via point), its segments lengthened in proportion until they last `target` seconds
/// in all; with a fixed total, an error when it takes longer than that.
fn stop_and_go_to(
    task: &Task,
    options: &PlanOptions,
    (target, fixed_total): (f64, bool),
    field: &str,
) -> Result<MethodOutput> {
    let lengthen = |own: &[f64]| -> Vec<f64> {
        let k = (target / own.iter().sum::<f64>()).max(1.0);
        own.iter().map(|t| t * k).collect()
    };
    let mut res = retimed(task, options, Some(target), field, |task| {
        crate::strict::constrained::plan_stop_and_go_lengthened(task, &lengthen)
    })?;
    let got = res.trajectory.duration();
    if fixed_total {
        if (got - target).abs() > DURATION_RTOL * target {
            return Err(Error::infeasible(
                Location::field(field),
                format!("the stop-and-go design lasts {got} s, not {target} s"),
            ));
        }
        res.trajectory = res.trajectory.stretched(target)?;
    }
    res.notes.push(format!(
        "{field}: no motion through the via points found at the fastest plan's via instants \
         stretched; the stop-and-go design instead, {got} s"
    ));
    res.stages.push((format!("stop-and-go to {field}"), got));
    Ok(res)
}

/// The last resort on a cycle: the stop-and-go design (every joint at rest at every interior via
/// point), each segment's time rounded up to a multiple of `dt`, and with a fixed total the
/// cycles left over given to the longest segment. Slower than a motion through the via points,
/// but its segments start and end at rest, so each can be lengthened on its own, which the
/// fixed-durations solve at rounded instants could not always do.
fn stop_and_go_on_cycle(
    task: &Task,
    options: &PlanOptions,
    dt: f64,
    (target, fixed_total): (f64, bool),
    field: &str,
) -> Result<MethodOutput> {
    let lengthen = |own: &[f64]| -> Vec<f64> {
        let mut w: Vec<f64> = own.iter().map(|&t| round_up_to_cycle(t, dt)).collect();
        let left = ((target - w.iter().sum::<f64>()) / dt).round();
        let longest = (0..w.len()).max_by(|&a, &b| w[a].total_cmp(&w[b]));
        if let (true, true, Some(i)) = (fixed_total, left > 0.0, longest) {
            w[i] = ((w[i] / dt).round() + left) * dt;
        }
        w
    };
    retimed(task, options, Some(target), field, |task| {
        crate::strict::constrained::plan_stop_and_go_lengthened(task, &lengthen)
    })
}

/// Plan the strict constrained path through the given via instants (option `via_times`, each a
/// multiple of `timing.cycle` when there is one: checked in [`check_against_task`]).
pub fn plan_at_via_times(
    task: &Task,
    options: &PlanOptions,
    via_times: &[f64],
) -> Result<MethodOutput> {
    let mut out = at_instants(task, options, via_times, None, "via_times")?;
    out.notes.push(format!(
        "via_times: every joint at via point i at the given instant (fixed-durations LP design), \
         total {} s",
        via_times[via_times.len() - 1]
    ));
    out.stages.push((
        "at the given via instants".into(),
        out.trajectory.duration(),
    ));
    Ok(out)
}

/// The via instants `instants` (increasing, the first 0) each rounded up to a multiple of
/// `cycle`, kept strictly increasing (a multiple later than the previous one); the last becomes
/// at least `total` (itself a multiple). With `fixed_total` the last is `total` exactly: where
/// keeping them apart pushed the instants past it (a repeated via point near the end: its two
/// instants one cycle apart), the last ones are moved back, each one cycle before the next.
fn instants_on_cycle(instants: &[f64], cycle: f64, total: f64, fixed_total: bool) -> Vec<f64> {
    let mut out = Vec::with_capacity(instants.len());
    out.push(0.0);
    for &t in &instants[1..] {
        let prev = *out.last().unwrap_or(&0.0);
        let mut r = round_up_to_cycle(t, cycle);
        if r <= prev {
            r = round_up_to_cycle(prev + cycle, cycle);
        }
        out.push(r);
    }
    if let Some(last) = out.last_mut() {
        *last = last.max(total);
    }
    let n = out.len();
    if fixed_total && out[n - 1] > total {
        // in whole cycles, so that every instant stays a multiple
        let steps = |t: f64| (t / cycle).round();
        let mut back = out.clone();
        back[n - 1] = total;
        for i in (1..n - 1).rev() {
            let before_next = steps(back[i + 1]) - 1.0;
            if steps(back[i]) > before_next {
                back[i] = before_next * cycle;
            }
        }
        // fewer cycles in the total than segments: the instants as they were (the caller says
        // the total cannot hold them)
        if back[1] > 0.0 {
            return back;
        }
    }
    out
}

/// Every segment of `instants` rounded up to a multiple of `cycle` on its own (the cumulative
/// instants are then multiples too, and no segment is shorter than before).
fn segments_on_cycle(instants: &[f64], cycle: f64) -> Vec<f64> {
    let mut out = vec![0.0];
    for w in instants.windows(2) {
        let prev = *out.last().unwrap_or(&0.0);
        let steps = (round_up_to_cycle(w[1] - w[0], cycle) / cycle).round();
        out.push(((prev / cycle).round() + steps) * cycle);
    }
    out
}

/// The strict constrained plan `out` brought to `target` seconds by re-planning at fixed
/// durations: its via instants times `target / fastest` (moving boundaries, no cycle), and on a
/// cycle those instants rounded up to multiples of it.
fn replan_constrained(
    task: &Task,
    options: &PlanOptions,
    timing: &Timing,
    out: &MethodOutput,
    target: f64,
) -> Result<MethodOutput> {
    let field = asking_field(timing);
    let fastest = out.trajectory.duration();
    let k = target / fastest;
    let Some(mut instants) = via_instants(&out.trajectory) else {
        return Err(Error::infeasible(
            Location::field(field),
            "internal: the constrained plan has no via instants",
        ));
    };
    instants.iter_mut().for_each(|t| *t *= k);
    if let Some(last) = instants.last_mut() {
        *last = target;
    }
    let fixed_total = timing.duration.is_some();
    let Some(dt) = timing.cycle else {
        let mut res = match at_instants(task, options, &instants, Some(&out.trajectory), field) {
            Err(e @ Error::Infeasible { .. }) => {
                // the motion through the via points' error says more
                return stop_and_go_to(task, options, (target, fixed_total), field).map_err(|_| e);
            }
            other => other?,
        };
        res.notes.push(format!(
            "{field}: segment durations of the fastest plan ({fastest:.6} s) times \
             {k:.6}, re-planned at fixed durations (boundary states kept)"
        ));
        res.stages.push((format!("re-planned to {field}"), target));
        return Ok(res);
    };
    let (mut res, how) = on_the_cycle(
        task,
        options,
        &instants,
        &out.trajectory,
        dt,
        (target, fixed_total),
        field,
    )?;
    if fixed_total && (res.trajectory.duration() - target).abs() > DURATION_RTOL * target {
        return Err(Error::infeasible(
            Location::field("duration"),
            format!(
                "{target} s cannot hold every via instant on the cycle {dt} s: they need {} s",
                res.trajectory.duration()
            ),
        ));
    }
    res.notes.push(format!(
        "cycle: via instants on multiples of {dt} s ({how}), re-planned at fixed durations; \
         total {} s (fastest plan {fastest:.6} s)",
        res.trajectory.duration()
    ));
    res.stages.push((
        "via instants on the cycle".into(),
        res.trajectory.duration(),
    ));
    Ok(res)
}

/// How much longer than the fastest plan's the via instants may be made, in turn, when the
/// fixed-durations solve finds no motion at the rounded ones: that solve (the LP design on its
/// grids) cannot always reproduce the timing of the portfolio member that won (how often, and
/// what the growth costs: `docs/timing.md`, "Control cycles").
const CYCLE_GROWTH: [f64; 7] = [1.0, 1.001, 1.003, 1.01, 1.03, 1.1, 1.3];

/// The constrained strict motion with every via instant a multiple of `dt`, from the instants
/// of the fastest (stretched) plan: each instant rounded up, else each segment rounded up,
/// then, while the total is free (`fixed_total` false), the same at instants a little longer
/// ([`CYCLE_GROWTH`]); every solve lent the breaks of `like`, the fastest plan. When none finds a
/// motion, [`stop_and_go_on_cycle`]. Returns the motion and how it was found.
fn on_the_cycle(
    task: &Task,
    options: &PlanOptions,
    instants: &[f64],
    like: &Trajectory,
    dt: f64,
    (target, fixed_total): (f64, bool),
    field: &str,
) -> Result<(MethodOutput, String)> {
    let mut last_error = None;
    for g in CYCLE_GROWTH {
        if fixed_total && g > 1.0 {
            break;
        }
        let grown: Vec<f64> = instants.iter().map(|t| t * g).collect();
        let rounded = instants_on_cycle(&grown, dt, round_up_to_cycle(target * g, dt), fixed_total);
        let mut tries = vec![(rounded, "each via instant rounded up")];
        if !fixed_total {
            // a segment the rounding shortened may be too short: round every segment up
            tries.push((segments_on_cycle(&grown, dt), "each segment rounded up"));
        }
        for (at, how) in tries {
            match at_instants(task, options, &at, Some(like), field) {
                Ok(res) => {
                    let grown = if g > 1.0 {
                        format!(", instants of the fastest plan × {g} first")
                    } else {
                        String::new()
                    };
                    return Ok((res, format!("{how}{grown}")));
                }
                Err(e @ Error::Infeasible { .. }) => last_error = Some(e),
                Err(e) => return Err(e),
            }
        }
    }
    match stop_and_go_on_cycle(task, options, dt, (target, fixed_total), field) {
        Ok(res) => Ok((
            res,
            "the stop-and-go design, each segment rounded up".into(),
        )),
        // the motion through the via points' error says more
        Err(Error::Infeasible { .. }) => Err(last_error.unwrap_or_else(|| {
            Error::infeasible(
                Location::field(field),
                "no via instants on the cycle were tried",
            )
        })),
        Err(e) => Err(e),
    }
}

/// The common via instants of a constrained trajectory (the first joint's column).
fn via_instants(traj: &Trajectory) -> Option<Vec<f64>> {
    let vt = traj.via_times();
    (vt.len() >= 2).then(|| vt.iter().map(|row| row[0]).collect())
}

/// `out` played or re-planned to last exactly `target > out`'s duration.
fn stretch(
    task: &Task,
    options: &PlanOptions,
    timing: &Timing,
    mut out: MethodOutput,
    mut target: f64,
) -> Result<MethodOutput> {
    let fastest = out.trajectory.duration();
    let field = asking_field(timing);
    if rests_at_both_ends(task) {
        out.trajectory = out.trajectory.stretched(target)?;
        out.notes.push(format!(
            "{field}: the fastest plan ({fastest:.6} s) played k = {:.6} times slower \
             (uniform time scaling) to last {target} s",
            target / fastest
        ));
    } else if options.method == Method::Strict && options.path == PathMode::Unconstrained {
        let (res, reached) = replan_moving(task, options, timing, &out, target)?;
        out = res;
        target = reached;
    } else {
        return Err(Error::task(
            Location::field(field),
            format!(
                "stretching a plan whose boundary velocities or accelerations are not zero \
                 needs method \"strict\" with path \"unconstrained\" (a uniform time scaling \
                 would change them); method {:?}, path {:?} cannot",
                options.method.as_str(),
                options.path.as_str()
            ),
        ));
    }
    out.stages.push((format!("stretched to {field}"), target));
    let got = out.trajectory.duration();
    if (got - target).abs() > DURATION_RTOL * target {
        return Err(Error::infeasible(
            Location::field(field),
            format!(
                "the plan stretched to {target} s lasts {got} s (the torque limits need more \
                 time at that duration)"
            ),
        ));
    }
    Ok(out)
}

/// `out`, the fastest strict unconstrained plan of a task with moving boundaries, re-planned to
/// `target`: every joint synchronised to it ([`replan_unconstrained_on`]). Returns the plan and
/// its total.
///
/// A brake the per-joint planner cannot lay out (`unconstrained::is_brake_past_turn`) is
/// answered as `plan_strict` answers it for the fastest plan: see [`replan_past_a_turn`].
fn replan_moving(
    task: &Task,
    options: &PlanOptions,
    timing: &Timing,
    out: &MethodOutput,
    target: f64,
) -> Result<(MethodOutput, f64)> {
    match replan_unconstrained_on(task, options, timing, target, false) {
        Err(e) if is_brake_past_turn(&e) => {
            replan_past_a_turn(task, options, timing, out, target, e)
        }
        planned => {
            let (res, reached) = planned?;
            Ok((
                synchronised_notes(res, timing, out, target, reached),
                reached,
            ))
        }
    }
}

/// [`replan_moving`] when the per-joint layout refused a brake past a turn (`refused`): the
/// layout that passes such turns re-planned to `target`, and the constrained plan retimed as on
/// the constrained path ([`replan_constrained`]) put in place by
/// [`crate::strict::in_place_of_brake`] when it passes the unconstrained check and meets the
/// timing asked for ([`meets_timing`]); the shorter is kept ([`crate::strict::shorter_of`]).
/// `out` is the fastest plan, either of the two: its via instants are only instants to try, the
/// checks still decide.
fn replan_past_a_turn(
    task: &Task,
    options: &PlanOptions,
    timing: &Timing,
    out: &MethodOutput,
    target: f64,
    refused: Error,
) -> Result<(MethodOutput, f64)> {
    let passing = replan_unconstrained_on(task, options, timing, target, true)
        .map(|(res, reached)| synchronised_notes(res, timing, out, target, reached));
    let in_place = crate::strict::in_place_of_brake(task, refused.clone(), || {
        let res = replan_constrained(task, options, timing, out, target)?;
        meets_timing(res, timing, target)
    });
    let res = crate::strict::shorter_of(passing, in_place, refused)?;
    let reached = res.trajectory.duration();
    Ok((res, reached))
}

/// `res`, every joint synchronised to `reached` for the `target` asked, with notes saying so.
fn synchronised_notes(
    mut res: MethodOutput,
    timing: &Timing,
    out: &MethodOutput,
    target: f64,
    reached: f64,
) -> MethodOutput {
    let field = asking_field(timing);
    res.notes.push(format!(
        "{field}: every joint synchronised to {reached} s (fastest plan {:.6} s; boundary \
         states kept)",
        out.trajectory.duration()
    ));
    if reached != target {
        res.notes.push(format!(
            "cycle: a joint cannot last {target} s exactly with its boundary states; the next \
             multiple of the cycle it can last is {reached} s"
        ));
    }
    res
}

/// `res` when its total is what the timing asks of a retimed plan: `target` exactly with a
/// `duration`, else at least `target`; a multiple of the cycle when there is one. The constrained
/// retiming should guarantee this itself; checked here because a plan standing in for a refusal
/// must not answer a different request.
fn meets_timing(res: MethodOutput, timing: &Timing, target: f64) -> Result<MethodOutput> {
    let got = res.trajectory.duration();
    let total_ok = if timing.duration.is_some() {
        (got - target).abs() <= DURATION_RTOL * target
    } else {
        got >= target * (1.0 - DURATION_RTOL)
    };
    let cycle_ok = timing.cycle.is_none_or(|dt| is_multiple(got, dt));
    if total_ok && cycle_ok {
        return Ok(res);
    }
    Err(Error::infeasible(
        Location::field(asking_field(timing)),
        format!("the retimed plan lasts {got} s, not what was asked ({target} s)"),
    ))
}

/// Doublings of the extra cycles [`replan_unconstrained_on`] tries (up to 2^20 cycles more).
const MAX_CYCLE_DOUBLINGS: u32 = 20;

/// [`replan_unconstrained`] at `target`; when that is infeasible (a joint with moving boundaries
/// cannot take every duration) and the total is free on a cycle (no `duration`), at later
/// multiples of the cycle: 1, 2, 4 … cycles more until one plans, then bisection down to the
/// first that does between the last failure and it. Returns the plan and its total.
fn replan_unconstrained_on(
    task: &Task,
    options: &PlanOptions,
    timing: &Timing,
    target: f64,
    passing: bool,
) -> Result<(MethodOutput, f64)> {
    let first = replan_unconstrained(task, options, target, passing);
    let (Err(err @ Error::Infeasible { .. }), Some(dt), None) =
        (&first, timing.cycle, timing.duration)
    else {
        return first.map(|o| (o, target));
    };
    let k0 = (target / dt).round();
    let at = |extra: u64| {
        let t = (k0 + extra as f64) * dt;
        replan_unconstrained(task, options, t, passing).map(|o| (o, t))
    };
    let (mut lo, mut hi) = (0u64, None);
    for i in 0..=MAX_CYCLE_DOUBLINGS {
        let extra = 1u64 << i;
        match at(extra) {
            Ok(found) => {
                hi = Some((extra, found));
                break;
            }
            Err(Error::Infeasible { .. }) => lo = extra,
            Err(e) => return Err(e),
        }
    }
    let Some((mut hi_extra, mut best)) = hi else {
        return Err(err.clone());
    };
    while hi_extra - lo > 1 {
        let mid = lo + (hi_extra - lo) / 2;
        match at(mid) {
            Ok(found) => {
                hi_extra = mid;
                best = found;
            }
            Err(Error::Infeasible { .. }) => lo = mid,
            Err(e) => return Err(e),
        }
    }
    Ok(best)
}

/// The strict unconstrained planner with every joint synchronised to `target`, then its torque
/// stage (which returns the trajectory unchanged when it meets the torque limits); `passing`:
/// with the layout whose brakes pass the turns they carry the joint past
/// (`unconstrained::plan_passing_turns`).
fn replan_unconstrained(
    task: &Task,
    options: &PlanOptions,
    target: f64,
    passing: bool,
) -> Result<MethodOutput> {
    // each retry of the cycle search is one of these: a stop request ends the search here
    crate::interrupt::check()?;
    // with the working limits of the fastest plan (`strict::with_working_limits`), their margins
    // covering this total
    crate::strict::with_working_limits(task, Some(target), |task| {
        let out = if passing {
            crate::strict::unconstrained::plan_passing_turns(task, Some(target))?
        } else {
            crate::strict::unconstrained::plan_to(task, Some(target))?
        };
        crate::strict::torque::apply(task, PathMode::Unconstrained, options.torque_rate, out)
    })
}

/// The planners use the symmetric part of each limit (`Limits::velocity` …, the largest
/// magnitudes inside the ranges); a boundary value inside an asymmetric range but beyond that
/// part is a `TaskError` naming it, not a plan that breaks it.
pub fn check_boundary_in_planner_box(task: &Task) -> Result<()> {
    let l = task.limits();
    if !l.is_asymmetric() {
        return Ok(());
    }
    for (name, values, limit) in [
        ("start_velocity", task.start_velocity(), &l.velocity),
        ("end_velocity", task.end_velocity(), &l.velocity),
        (
            "start_acceleration",
            task.start_acceleration(),
            &l.acceleration,
        ),
        ("end_acceleration", task.end_acceleration(), &l.acceleration),
    ] {
        for (j, (&x, &m)) in values.iter().zip(limit.iter()).enumerate() {
            if x.abs() > m {
                let k = task.angle_unit().to_rad();
                return Err(Error::task(
                    Location::field(name).joint(j),
                    format!(
                        "{} is inside its asymmetric range but beyond {}, the symmetric part \
                         min(-lower, upper) the planners honour (the ranges' extra room is not \
                         used by any planner yet)",
                        x / k,
                        m / k
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Options that need a task to be checked: `via_times` has one instant per via point and is
/// given only where it can be honoured.
pub fn check_against_task(task: &Task, options: &PlanOptions, timing: &Timing) -> Result<()> {
    if let Some(t) = &timing.via_times {
        if t.len() != task.n_via() {
            return Err(Error::task(
                Location::field("via_times"),
                format!(
                    "needs {} instants (one per via point), got {}",
                    task.n_via(),
                    t.len()
                ),
            ));
        }
        if !(options.method == Method::Strict && options.path == PathMode::Constrained) {
            return Err(Error::task(
                Location::field("via_times"),
                format!(
                    "given via instants need method \"strict\" with path \"constrained\" (every \
                     joint at via point i at its instant); method {:?}, path {:?} cannot",
                    options.method.as_str(),
                    options.path.as_str()
                ),
            ));
        }
        if let Some(dt) = timing.cycle {
            if let Some(i) = t.iter().position(|&x| x != 0.0 && !is_multiple(x, dt)) {
                return Err(Error::task(
                    Location::field("via_times").via_point(i),
                    format!(
                        "{} s is not a multiple of the cycle {dt} s (e.g. {} s)",
                        t[i],
                        round_up_to_cycle(t[i], dt)
                    ),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
