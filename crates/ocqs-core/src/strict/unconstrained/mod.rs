//! Strict planner, unconstrained path: each joint passes its own via values in order; only the
//! start and the end coincide.
//!
//! Per joint: stop exactly at every turn (forced, see `bounds`), pass the other via values while
//! moving monotonically, each run between stops a time-optimal [`crate::profile`] run. The
//! acceleration at a turn is shared by the two runs that meet there (one decelerates into it, the
//! other starts with it), so it is chosen to minimise their summed time: a coordinate descent over
//! the turns, each a 1-D Brent search within the range both runs admit (each run's peak solved
//! from its last one). Then every joint is brought to the slowest joint's time: an exact uniform
//! time scaling `t → k t` (v, a, j divided by k, k², k³) when its boundary values are zero,
//! otherwise one run is stretched (lower peak velocity) or the joint dwells at rest.
//!
//! The steps, one file each, in the order [`plan_to`] takes them:
//!
//! 1. `boundary_lead`: how a joint leaves its start state and reaches its end state (at rest,
//!    straight into the first run, away from it, or a brake to rest);
//! 2. `motion`: [`JointMotion`], one joint's stops, runs and brakes, built from the task;
//! 3. `turns`: the stops where the joint reverses — extra turns, a stop placed for a moving
//!    boundary (`settle`), the coordinate descent over the turn accelerations;
//! 4. `synchronise`: every joint brought to one duration (uniform scaling, a stretched run, a
//!    dwell); `anchor`: a run arriving from far beyond the via values laid out from its end;
//! 5. `passage`: each joint's via instants, the first passages of its via values.

mod anchor;
mod boundary_lead;
mod motion;
mod passage;
mod synchronise;
mod turns;

pub(crate) use boundary_lead::reversed;
pub(crate) use motion::{is_brake_past_turn, JointMotion};

use crate::error::{Error, Location, Result};
use crate::report::{JointRow, MethodOutput};
use crate::strict::{check, to_piecewise};
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::AngleUnit;
use rayon::prelude::*;

/// Every joint's motion at its own minimum time (turn accelerations optimised, not yet
/// synchronised), and the time with all turn accelerations zero (a stage of the report). The
/// torque stage (`strict::torque`) starts from these.
pub(crate) fn prepare(task: &Task) -> Result<(Vec<JointMotion>, f64)> {
    prepare_with(task, JointMotion::new)
}

/// How a joint's motion is laid out: [`JointMotion::new`], or [`JointMotion::passing_turns`]
/// for the tasks the first refuses with a brake past a turn.
type LayoutOf = fn(&Task, usize) -> Result<JointMotion>;

/// [`prepare`] with each joint laid out by `layout`.
fn prepare_with(task: &Task, layout: LayoutOf) -> Result<(Vec<JointMotion>, f64)> {
    let mut joints: Vec<JointMotion> = (0..task.n_joints())
        .map(|j| layout(task, j))
        .collect::<Result<_>>()?;
    let stop_all = joints.iter().map(|m| m.duration()).fold(0.0f64, f64::max);
    // the joints are independent until they are synchronised: one per rayon task (the result
    // does not depend on the thread count)
    let deadline = crate::interrupt::current();
    joints.par_iter_mut().for_each(|m| {
        crate::interrupt::within(deadline.clone(), || m.optimise_turns());
    });
    crate::interrupt::check()?;
    Ok((joints, stop_all))
}

/// Plan the unconstrained path.
pub fn plan(task: &Task) -> Result<MethodOutput> {
    plan_to(task, None)
}

/// [`plan_to`] with every joint laid out by [`JointMotion::passing_turns`]: the second try for
/// a task [`plan_to`] refuses with a brake past a turn ([`is_brake_past_turn`]).
pub(crate) fn plan_passing_turns(task: &Task, target: Option<f64>) -> Result<MethodOutput> {
    plan_to_with(task, target, JointMotion::passing_turns)
}

/// Every joint's motion synchronised to one duration, before it becomes pieces.
pub(crate) struct Synchronised {
    pub joints: Vec<JointMotion>,
    /// `profiles[j]`: joint j's profiles, one after the other, lasting `t` in all (empty: the
    /// joint holds at `joints[j].constant`).
    pub profiles: Vec<Vec<crate::profile::Profile>>,
    /// The common duration.
    pub t: f64,
    /// Each joint's own least time.
    pub own: Vec<f64>,
    /// The time with every turn acceleration zero (a stage of the report).
    pub stop_all: f64,
}

/// The steps of [`plan_to`] up to the synchronised profiles (the stop-and-go design of the
/// constrained path joins such profiles segment after segment).
pub(crate) fn synchronised(task: &Task, target: Option<f64>) -> Result<Synchronised> {
    synchronised_with(task, target, JointMotion::new)
}

/// [`synchronised`], and where it refuses a brake past a turn ([`is_brake_past_turn`]) the
/// same with every joint laid out by [`JointMotion::passing_turns`]; the first refusal stands
/// when that fails too. (The stop-and-go design's segments: their only alternative is no plan.)
pub(crate) fn synchronised_passing(task: &Task, target: Option<f64>) -> Result<Synchronised> {
    match synchronised(task, target) {
        Err(e) if is_brake_past_turn(&e) => {
            synchronised_with(task, target, JointMotion::passing_turns).map_err(|_| e)
        }
        out => out,
    }
}

/// [`synchronised`] with each joint laid out by `layout`.
fn synchronised_with(task: &Task, target: Option<f64>, layout: LayoutOf) -> Result<Synchronised> {
    let (joints, stop_all) = prepare_with(task, layout)?;
    let own: Vec<f64> = joints.iter().map(|m| m.duration()).collect();
    let t_own = own.iter().copied().fold(0.0f64, f64::max);
    if t_own <= 0.0 {
        return Err(Error::task(
            Location::field("via_points"),
            "no joint moves: every via point is the same and the boundary values are zero",
        ));
    }
    if let Some(tt) = target {
        if tt < t_own {
            return Err(Error::infeasible(
                Location::field("duration"),
                format!("{tt} s is below the slowest joint's least time {t_own} s"),
            ));
        }
    }
    // synchronise; a joint that cannot last t (moving boundaries leave gaps in the durations it
    // can take) raises t to a duration it certainly reaches, and all joints start over (not
    // with a target: that is the duration asked for)
    let (joints, profiles, t) = synchronise::synchronise_joints(&joints, t_own, target)?;
    Ok(Synchronised {
        joints,
        profiles,
        t,
        own,
        stop_all,
    })
}

/// Plan the unconstrained path with every joint synchronised to `target` seconds when given
/// (at least the slowest joint's own time, else `Error::Infeasible` on `duration`), else to
/// the slowest joint's time. With a target, a joint that cannot last exactly that long (moving
/// boundaries leave gaps in the durations it can take) is `Error::Infeasible` naming it.
pub fn plan_to(task: &Task, target: Option<f64>) -> Result<MethodOutput> {
    plan_to_with(task, target, JointMotion::new)
}

/// [`plan_to`] with each joint laid out by `layout`.
fn plan_to_with(task: &Task, target: Option<f64>, layout: LayoutOf) -> Result<MethodOutput> {
    let nj = task.n_joints();
    let Synchronised {
        joints,
        profiles,
        t,
        own,
        stop_all,
    } = synchronised_with(task, target, layout)?;
    let mut pieces = Vec::with_capacity(nj);
    let mut via_cols = Vec::with_capacity(nj);
    for (m, profs) in joints.iter().zip(&profiles) {
        via_cols.push(m.via_times(profs, t));
        pieces.push(to_piecewise(profs, m.constant, t, m.j)?);
    }
    let nv = task.n_via();
    let via_times: Vec<Vec<f64>> = (0..nv)
        .map(|i| via_cols.iter().map(|c| c[i].min(t)).collect())
        .collect();
    let traj = Trajectory::new(pieces, via_times, AngleUnit::Rad)?;
    check(&traj, task, false)?;
    let table = (0..nj)
        .map(|j| JointRow {
            joint: j,
            minimized_time: Some(own[j]),
            compensated_time: Some(t),
            ..Default::default()
        })
        .collect();
    Ok(MethodOutput {
        trajectory: traj,
        table,
        stages: vec![
            ("stops at turns, zero turn accelerations".into(), stop_all),
            (
                "turn accelerations optimised".into(),
                own.iter().copied().fold(0.0f64, f64::max),
            ),
            ("joints synchronised".into(), t),
        ],
        search_history: vec![],
        notes: vec![],
    })
}
