//! The planning entry point: [`plan`] dispatches a validated [`Task`] to one method and returns a
//! [`PlanResult`] whose verification is always computed, by [`crate::verify()`], on what is returned.

use crate::bounds::{lower_bound, LowerBound};
use crate::error::{Error, Location, Result};
use crate::retime;
use crate::task::{Task, Timing};
use crate::trajectory::Trajectory;
use crate::verify::{verify, Verification, VerifyOptions};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The OCQS procedure as published (§III.1–III.7).
    Paper,
    /// Every limit honoured.
    Strict,
    /// The cubic-spline interval scheduling of Lin, Chang & Luh (1983).
    Lin1983,
}

impl Method {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "paper" => Ok(Method::Paper),
            "strict" => Ok(Method::Strict),
            "lin1983" => Ok(Method::Lin1983),
            other => Err(Error::task(
                Location::field("method"),
                format!("unknown method {other:?}; expected \"paper\", \"strict\" or \"lin1983\""),
            )),
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Strict => "strict",
            Method::Lin1983 => "lin1983",
        }
    }
}

/// How the joints are tied together in time (§III.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PathMode {
    /// Every joint passes via point i at the same instant (§III.4.1).
    Constrained,
    /// Each joint passes its own via values in order; only start and end coincide (§III.4.2).
    Unconstrained,
}

impl PathMode {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "constrained" => Ok(PathMode::Constrained),
            "unconstrained" => Ok(PathMode::Unconstrained),
            other => Err(Error::task(
                Location::field("path"),
                format!(
                    "unknown path mode {other:?}; expected \"constrained\" or \"unconstrained\""
                ),
            )),
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            PathMode::Constrained => "constrained",
            PathMode::Unconstrained => "unconstrained",
        }
    }
}

/// Options of [`plan`]. Angles here are in radians (the engine's unit); the Python layer converts.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    pub method: Method,
    pub path: PathMode,
    /// θ_div of §III.6, the first search step (radians; the paper's 10°).
    pub theta_div: f64,
    /// tol of eq. 49, seconds: stop the search when a phase gains less.
    pub tol: f64,
    /// l of eq. 36: sub-intervals of each quadratic approximation (≥ 2).
    pub quad_divisions: usize,
    /// Run the §III.6 search (the paper's "initial" trajectory is the one without it).
    pub search: bool,
    /// Optional corridor for the search (§IV): per joint, per two-cubic segment end point that
    /// the search moves, a `[lower, upper]` band in radians; `None` uses the position limits only.
    pub corridor: Option<Vec<Vec<[f64; 2]>>>,
    /// Rate (Hz) at which torque is checked along the trajectory, with refinement around peaks.
    pub torque_rate: f64,
    /// Total duration, via instants, control cycle and limit scaling factors ([`Timing`]); a
    /// field not given here is taken from the task's `[timing]` table. Empty: the fastest plan.
    pub timing: Timing,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            method: Method::Paper,
            path: PathMode::Unconstrained,
            theta_div: 10f64.to_radians(),
            tol: 0.01,
            quad_divisions: 8,
            search: true,
            corridor: None,
            torque_rate: 1000.0,
            timing: Timing::default(),
        }
    }
}

impl PlanOptions {
    pub fn validate(&self) -> Result<()> {
        if !(self.theta_div.is_finite() && self.theta_div > 0.0) {
            return Err(Error::task(
                Location::field("theta_div"),
                format!("must be > 0, got {}", self.theta_div),
            ));
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(Error::task(
                Location::field("tol"),
                format!("must be > 0 seconds, got {}", self.tol),
            ));
        }
        if self.quad_divisions < 2 {
            return Err(Error::task(
                Location::field("quad_divisions"),
                format!("l must be at least 2, got {}", self.quad_divisions),
            ));
        }
        if !(self.torque_rate.is_finite() && self.torque_rate > 0.0) {
            return Err(Error::task(
                Location::field("torque_rate"),
                format!("must be > 0 Hz, got {}", self.torque_rate),
            ));
        }
        self.timing.validate()
    }
}

/// One row of the paper's Table 3 (per joint). Columns a method does not have are `None`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct JointRow {
    /// 0-based joint index.
    pub joint: usize,
    /// Total of the assumed intervals h_i (the paper's 32.481 s).
    pub assumed_time: Option<f64>,
    /// After scaling, contraction and eq. 29 quadratics, before the search.
    pub initial_time: Option<f64>,
    pub search_phases: Option<usize>,
    pub searched_paths: Option<usize>,
    /// After the search, before compensation.
    pub minimized_time: Option<f64>,
    /// After time compensation (§III.4): the same for every joint.
    pub compensated_time: Option<f64>,
    pub vanished_intervals: Option<usize>,
}

/// One candidate path of the §III.6 search (enough to draw the paper's figure 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchRecord {
    pub joint: usize,
    pub phase: usize,
    /// θ_add of eq. 46/48 (radians).
    pub theta_add: f64,
    /// Joint time of the candidate path (sum of its windows and eq. 29 quadratics).
    pub candidate_time: f64,
    /// Joint time of the accepted path after this candidate.
    pub accepted_time: f64,
    /// Two-cubic segments exchanged.
    pub exchanged: usize,
}

/// What [`plan`] returns.
#[derive(Debug, Clone)]
pub struct PlanResult {
    pub method: Method,
    pub path: PathMode,
    pub duration: f64,
    /// In the task's angle unit.
    pub trajectory: Trajectory,
    pub table: Vec<JointRow>,
    /// (stage name, total time after it), in order.
    pub stages: Vec<(String, f64)>,
    pub search_history: Vec<SearchRecord>,
    /// Always [`verify`] of `trajectory` against the task.
    pub verification: Verification,
    pub bounds: LowerBound,
    /// Human-readable notes a method adds (e.g. how many torque scalings it applied).
    pub notes: Vec<String>,
}

/// What a method's planner hands back before verification.
#[derive(Debug, Clone)]
pub struct MethodOutput {
    /// In radians.
    pub trajectory: Trajectory,
    pub table: Vec<JointRow>,
    pub stages: Vec<(String, f64)>,
    pub search_history: Vec<SearchRecord>,
    pub notes: Vec<String>,
}

/// Plan `task` with `options`. The trajectory comes back in the task's angle unit, verified.
///
/// The timing options (`options.timing`, else the task's `[timing]` table) act in three
/// places: the scaling factors multiply the task's limits before anything else, so the plan,
/// its verification and its floors are those of the scaled task; the method plans its fastest
/// trajectory; [`retime::apply`] then stretches it to the duration asked for and rounds it to
/// the control cycle.
pub fn plan(task: &Task, options: &PlanOptions) -> Result<PlanResult> {
    options.validate()?;
    let timing = options.timing.or(&task.spec().timing);
    timing.validate()?;
    let scaled = task.scaled(timing.scaling())?;
    let task = &scaled;
    retime::check_boundary_in_planner_box(task)?;
    retime::check_against_task(task, options, &timing)?;
    let out = match (&timing.via_times, options.method) {
        // strict, constrained (`check_against_task`): the given instants, not the fastest plan
        (Some(t), _) => retime::plan_at_via_times(task, options, t)?,
        (None, Method::Paper) => crate::ocqs::plan_paper(task, options)?,
        (None, Method::Strict) => crate::strict::plan_strict(task, options)?,
        // Lin et al. plan one knot time per via point for all joints: always a constrained path
        (None, Method::Lin1983) => crate::lin1983::plan_lin1983(task)?,
    };
    let bounds = lower_bound(task);
    let mut out = retime::apply(task, options, &timing, &bounds, out)?;
    if timing.scaling() != [1.0; 3] {
        let [v, a, j] = timing.scaling();
        out.notes.push(format!(
            "limits scaled by velocity_scaling {v}, acceleration_scaling {a}, jerk_scaling {j} \
             before planning: the verification and the floors are those of the scaled limits"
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

/// Plan many tasks in parallel (rayon); result i is exactly `plan(&tasks[i], options)`.
pub fn plan_many(tasks: &[Task], options: &PlanOptions) -> Vec<Result<PlanResult>> {
    tasks.par_iter().map(|t| plan(t, options)).collect()
}
