//! The planning entry point: [`plan`] dispatches a validated [`Task`] to one method and returns a
//! [`PlanResult`] whose verification is always computed, by [`crate::verify()`], on what is returned.

use crate::bounds::{lower_bound, LowerBound};
use crate::error::{Location, Result};
use crate::retime;
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::verify::{verify, Verification, VerifyOptions};
use rayon::prelude::*;

// The types a plan is made of live below the planners; re-exported here, their old home.
pub use crate::options::{Method, PlanOptions};
pub use crate::report::{JointRow, SearchRecord};
pub use crate::units::PathMode;

/// What [`plan`] returns (serialisable: the Python glue converts it through serde).
#[derive(Debug, Clone, serde::Serialize)]
pub struct PlanResult {
    /// The planner that made it.
    pub method: Method,
    /// The path mode asked for.
    pub path: PathMode,
    /// Total time (seconds).
    pub duration: f64,
    /// In the task's angle unit.
    pub trajectory: Trajectory,
    /// Per-joint rows of the paper's Table 3.
    pub table: Vec<JointRow>,
    /// (stage name, total time after it), in order.
    pub stages: Vec<(String, f64)>,
    /// Every candidate path of the §III.6 search (empty for the other methods).
    pub search_history: Vec<SearchRecord>,
    /// Always [`verify`] of `trajectory` against the task.
    pub verification: Verification,
    /// The task's floors ([`crate::lower_bound`]).
    pub bounds: LowerBound,
    /// Human-readable notes a method adds (e.g. how many torque scalings it applied).
    pub notes: Vec<String>,
}

/// Plan `task` with `options`. The trajectory comes back in the task's angle unit, verified.
///
/// The timing options (`options.timing`, else the task's `[timing]` table) act in three
/// places: the scaling factors multiply the task's limits before anything else, so the plan,
/// its verification and its floors are those of the scaled task; the method plans its fastest
/// trajectory; `retime::apply` then stretches it to the duration asked for and rounds it to
/// the control cycle.
///
/// With `options.time_limit`, the searches stop at the limit and the best plan found so far is
/// returned, verified, with a note.
///
/// A stop requested through [`crate::interrupt::request`] ends it with [`crate::Error::Interrupted`]
/// (whatever error an interrupted stage reported on its way out).
pub fn plan(task: &Task, options: &PlanOptions) -> Result<PlanResult> {
    options.validate()?;
    let deadline = crate::interrupt::deadline_after(options.time_limit);
    let _deadline = crate::interrupt::install(deadline.clone());
    if options.method == Method::Paper {
        check_quad_budget(task, options.quad_divisions)?;
    }
    let timing = options.timing.or(&task.spec().timing);
    timing.validate()?;
    let scaled = task.scaled(timing.scaling())?;
    let task = &scaled;
    retime::check_boundary_in_planner_box(task)?;
    retime::check_against_task(task, options, &timing)?;
    crate::interrupt::check()?;
    let out = match (&timing.via_times, options.method) {
        // strict, constrained (`check_against_task`): the given instants, not the fastest plan
        (Some(t), _) => retime::plan_at_via_times(task, options, t),
        (None, Method::Paper) => crate::ocqs::plan_paper(task, options),
        (None, Method::Strict) => crate::strict::plan_strict(task, options),
        // Lin et al. plan one knot time per via point for all joints: always a constrained path
        (None, Method::Lin1983) => crate::lin1983::plan_lin1983(task),
    };
    // an interrupted stage may have failed in its own words (a search cut short finds nothing)
    crate::interrupt::check()?;
    let out = out?;
    let bounds = lower_bound(task);
    // the retiming may re-plan (fixed durations, synchronised joints): interruptible the same way
    let out = retime::apply(task, options, &timing, &bounds, out);
    crate::interrupt::check()?;
    let mut out = out?;
    if timing.scaling() != [1.0; 3] {
        let [v, a, j] = timing.scaling();
        out.notes.push(format!(
            "limits scaled by velocity_scaling {v}, acceleration_scaling {a}, jerk_scaling {j} \
             before planning: the verification and the floors are those of the scaled limits"
        ));
    }
    if crate::interrupt::deadline_hit(&deadline) {
        out.notes.push(format!(
            "time_limit of {} s reached: the search stopped early and this is the best plan it \
             had found (verified below like every plan)",
            options.time_limit.unwrap_or(f64::NAN)
        ));
    }
    let trajectory = out.trajectory.to_unit(task.angle_unit());
    let verification = verify(
        &trajectory,
        task,
        &VerifyOptions {
            path: options.path,
            torque_rate: options.torque_rate,
            ..VerifyOptions::default()
        },
    )?;
    Ok(PlanResult {
        method: options.method,
        path: options.path,
        duration: trajectory.duration(),
        trajectory,
        table: out.table,
        stages: out.stages,
        search_history: out.search_history,
        verification,
        bounds,
        notes: out.notes,
    })
}

/// Plan many tasks in parallel (rayon); result i is exactly `plan(&tasks[i], options)`. After a
/// stop request every task not yet finished is [`crate::Error::Interrupted`] (checked per task).
pub fn plan_many(tasks: &[Task], options: &PlanOptions) -> Vec<Result<PlanResult>> {
    tasks.par_iter().map(|t| plan(t, options)).collect()
}

/// Bytes per piece of the paper planner's output: 4 coefficients and a break, in the radian
/// trajectory, its copy in the task's unit and the verifier's working copies.
const PIECE_BYTES: f64 = 4.0 * 5.0 * crate::budget::F64_BYTES;

/// The paper planner splits every quadratic of eq. 29 into `l` pieces (eq. 36): refuse an `l`
/// whose pieces would not fit the memory budget, before planning.
fn check_quad_budget(task: &Task, l: usize) -> Result<()> {
    // per joint at most one quadratic before, between and after the two-cubic segments
    let quadratics = task.n_joints() as f64 * (2.0 * task.n_via() as f64 + 1.0);
    crate::budget::check(
        Location::field("quad_divisions"),
        || format!("l = {l} pieces for each of up to {quadratics} quadratics"),
        quadratics * l as f64 * PIECE_BYTES,
    )
}
