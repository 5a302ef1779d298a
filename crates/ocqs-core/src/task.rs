//! The planning task of paper §II: via points θ_ij (eq. 1), optional intervals h_i (eq. 2), and the
//! limits on position (eq. 4), velocity (eq. 5), acceleration (eq. 6), jerk (eq. 7) and torque
//! (eq. 8), plus boundary velocities and accelerations (Appendix A presets them).
//!
//! Two types: [`TaskSpec`] is what a user writes (in their `angle_unit`, the serde schema of task
//! files), [`Task`] is the validated task in SI units (radians) that every algorithm takes. Every
//! way to a `Task` goes through [`Task::with_model`], so every algorithm may rely on the
//! invariants it checks.
//!
//! The task sees its robot only as an [`InverseDynamics`] model. Building a
//! [`crate::dynamics::Robot`] from the `[robot]` table happens a layer above, in the dynamics
//! module (`dynamics/task_robot.rs`: [`Task::new`], [`Task::from_toml_file`], [`Task::with_robot`],
//! [`Task::robot`]).

use crate::error::{Error, Location, Result};
use crate::profile::KinLimits;
pub use crate::units::AngleUnit;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

pub mod inverse_dynamics;
pub use inverse_dynamics::{InverseDynamics, TorqueEvaluator};

/// Limits as written by the user (task-file `[limits]` table), in the task's angle unit.
///
/// Velocity, acceleration and jerk are per joint either a magnitude `m` (`|x| ≤ m`, in
/// `velocity` …) or a range `[lower, upper]` with `lower < 0 < upper` (in `velocity_range` …,
/// which then replaces the magnitudes). A task file writes both forms in one list,
/// `velocity = [1.0, [-0.5, 2.0]]` (see [`LimitEntry`]); a list with any range reads as ranges,
/// a magnitude `m` in it as `[-m, m]` ([`LimitsSpec::from_entries`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(from = "LimitsFile", into = "LimitsFile")]
pub struct LimitsSpec {
    /// |θ̇| limits (angle unit / s), eq. 5.
    pub velocity: Vec<f64>,
    /// |θ̈| limits (angle unit / s²), eq. 6.
    pub acceleration: Vec<f64>,
    /// |θ⃛| limits (angle unit / s³), eq. 7.
    pub jerk: Vec<f64>,
    /// `[lower, upper]` per joint (angle unit), eq. 4.
    pub position: Option<Vec<[f64; 2]>>,
    /// N·m (or N for a prismatic joint); needs a robot.
    pub torque: Option<Vec<f64>>,
    /// `[lower, upper]` per joint instead of `velocity` (asymmetric limits).
    pub velocity_range: Option<Vec<[f64; 2]>>,
    /// `[lower, upper]` per joint instead of `acceleration` (asymmetric limits).
    pub acceleration_range: Option<Vec<[f64; 2]>>,
    /// `[lower, upper]` per joint instead of `jerk` (asymmetric limits).
    pub jerk_range: Option<Vec<[f64; 2]>>,
}

/// One joint's velocity, acceleration or jerk limit as a task file writes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LimitEntry {
    /// `|x| ≤ m`.
    Magnitude(f64),
    /// `lower ≤ x ≤ upper`, `lower < 0 < upper`.
    Range([f64; 2]),
}

/// The `[limits]` table as the file has it (the serde form of [`LimitsSpec`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct LimitsFile {
    velocity: Vec<LimitEntry>,
    acceleration: Vec<LimitEntry>,
    jerk: Vec<LimitEntry>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    position: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    torque: Option<Vec<f64>>,
}

/// Magnitudes when every entry is one, else every entry as a range.
fn split_entries(entries: Vec<LimitEntry>) -> (Vec<f64>, Option<Vec<[f64; 2]>>) {
    let magnitudes: Option<Vec<f64>> = entries
        .iter()
        .map(|e| match e {
            LimitEntry::Magnitude(m) => Some(*m),
            LimitEntry::Range(_) => None,
        })
        .collect();
    match magnitudes {
        Some(m) => (m, None),
        None => (
            vec![],
            Some(
                entries
                    .iter()
                    .map(|e| match *e {
                        LimitEntry::Magnitude(m) => [-m, m],
                        LimitEntry::Range(r) => r,
                    })
                    .collect(),
            ),
        ),
    }
}

/// The file's list: the ranges when given (a symmetric one written as its magnitude), else
/// the magnitudes.
fn join_entries(magnitudes: Vec<f64>, ranges: Option<Vec<[f64; 2]>>) -> Vec<LimitEntry> {
    match ranges {
        None => magnitudes.into_iter().map(LimitEntry::Magnitude).collect(),
        Some(r) => r
            .into_iter()
            .map(|[lo, hi]| {
                if lo == -hi {
                    LimitEntry::Magnitude(hi)
                } else {
                    LimitEntry::Range([lo, hi])
                }
            })
            .collect(),
    }
}

impl From<LimitsFile> for LimitsSpec {
    fn from(f: LimitsFile) -> Self {
        LimitsSpec::from_entries(f.velocity, f.acceleration, f.jerk, f.position, f.torque)
    }
}

impl From<LimitsSpec> for LimitsFile {
    fn from(s: LimitsSpec) -> Self {
        LimitsFile {
            velocity: join_entries(s.velocity, s.velocity_range),
            acceleration: join_entries(s.acceleration, s.acceleration_range),
            jerk: join_entries(s.jerk, s.jerk_range),
            position: s.position,
            torque: s.torque,
        }
    }
}

impl LimitsSpec {
    /// Limits from velocity, acceleration and jerk lists as a task file writes them, one
    /// [`LimitEntry`] per joint: a list of magnitudes stays magnitudes, a list with any range
    /// reads as ranges (a magnitude `m` in it as `[-m, m]`). The one reading of such lists, for
    /// task files and the Python constructor; the values are checked by [`Task::new`].
    pub fn from_entries(
        velocity: Vec<LimitEntry>,
        acceleration: Vec<LimitEntry>,
        jerk: Vec<LimitEntry>,
        position: Option<Vec<[f64; 2]>>,
        torque: Option<Vec<f64>>,
    ) -> LimitsSpec {
        let (velocity, velocity_range) = split_entries(velocity);
        let (acceleration, acceleration_range) = split_entries(acceleration);
        let (jerk, jerk_range) = split_entries(jerk);
        LimitsSpec {
            velocity,
            acceleration,
            jerk,
            position,
            torque,
            velocity_range,
            acceleration_range,
            jerk_range,
        }
    }

    /// The `[lower, upper]` ranges of the `order`-th derivative (1 velocity, 2 acceleration,
    /// 3 jerk) as given (a magnitude `m` as `[-m, m]`), in the task's unit. Valid after
    /// [`Task::new`] accepted the spec.
    pub fn ranges(&self, order: usize) -> Vec<[f64; 2]> {
        let (magnitudes, ranges) = match order {
            1 => (&self.velocity, &self.velocity_range),
            2 => (&self.acceleration, &self.acceleration_range),
            _ => (&self.jerk, &self.jerk_range),
        };
        match ranges {
            Some(r) => r.clone(),
            None => magnitudes.iter().map(|&m| [-m, m]).collect(),
        }
    }
}

/// Timing of a plan (task-file `[timing]` table, and [`crate::PlanOptions::timing`]); every
/// field optional. In a plan the options given to [`crate::plan()`] win over the task file's,
/// field by field ([`Timing::or`]). Seconds; scaling factors are plain numbers.
///
/// Built with its setters (`Timing::default().duration(20.0).cycle(0.004)`), so code keeps
/// compiling when a field is added (`#[non_exhaustive]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Timing {
    /// Exactly this total time, every limit still honoured (the fastest plan stretched).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// At least this total time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_duration: Option<f64>,
    /// The instant of every via point (n values, the first 0, increasing); constrained path,
    /// strict method.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub via_times: Option<Vec<f64>>,
    /// Control cycle: the total (and on a constrained path every via instant) a multiple of it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle: Option<f64>,
    /// Factor in (0, 1] on the velocity limits (MoveIt's convention, as the two below).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_scaling: Option<f64>,
    /// Factor in (0, 1] on the acceleration limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_scaling: Option<f64>,
    /// Factor in (0, 1] on the jerk limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jerk_scaling: Option<f64>,
}

/// A builder: each setter takes a value or `None` (`Timing::default().duration(20.0)`,
/// `.cycle(None)`) and keeps the other fields; [`Timing::validate`] (and [`crate::plan()`])
/// checks the whole.
impl Timing {
    /// Sets [`Timing::duration`] (seconds).
    pub fn duration(mut self, seconds: impl Into<Option<f64>>) -> Self {
        self.duration = seconds.into();
        self
    }
    /// Sets [`Timing::min_duration`] (seconds).
    pub fn min_duration(mut self, seconds: impl Into<Option<f64>>) -> Self {
        self.min_duration = seconds.into();
        self
    }
    /// Sets [`Timing::via_times`] (seconds, one per via point).
    pub fn via_times(mut self, instants: impl Into<Option<Vec<f64>>>) -> Self {
        self.via_times = instants.into();
        self
    }
    /// Sets [`Timing::cycle`] (seconds).
    pub fn cycle(mut self, seconds: impl Into<Option<f64>>) -> Self {
        self.cycle = seconds.into();
        self
    }
    /// Sets [`Timing::velocity_scaling`] (in (0, 1]).
    pub fn velocity_scaling(mut self, factor: impl Into<Option<f64>>) -> Self {
        self.velocity_scaling = factor.into();
        self
    }
    /// Sets [`Timing::acceleration_scaling`] (in (0, 1]).
    pub fn acceleration_scaling(mut self, factor: impl Into<Option<f64>>) -> Self {
        self.acceleration_scaling = factor.into();
        self
    }
    /// Sets [`Timing::jerk_scaling`] (in (0, 1]).
    pub fn jerk_scaling(mut self, factor: impl Into<Option<f64>>) -> Self {
        self.jerk_scaling = factor.into();
        self
    }
}

impl Timing {
    /// Field by field, `self`'s value where given, else `fallback`'s; `duration`,
    /// `min_duration` and `via_times` (each fixes the total) count as one field, so a total given
    /// in `self` replaces any of the three in `fallback`.
    pub fn or(&self, fallback: &Timing) -> Timing {
        let mut fallback = fallback.clone();
        if self.duration.is_some() || self.min_duration.is_some() || self.via_times.is_some() {
            fallback.duration = None;
            fallback.min_duration = None;
            fallback.via_times = None;
        }
        Timing {
            duration: self.duration.or(fallback.duration),
            min_duration: self.min_duration.or(fallback.min_duration),
            via_times: self
                .via_times
                .clone()
                .or_else(|| fallback.via_times.clone()),
            cycle: self.cycle.or(fallback.cycle),
            velocity_scaling: self.velocity_scaling.or(fallback.velocity_scaling),
            acceleration_scaling: self.acceleration_scaling.or(fallback.acceleration_scaling),
            jerk_scaling: self.jerk_scaling.or(fallback.jerk_scaling),
        }
    }

    /// Whether nothing is asked (the method's own fastest plan).
    pub fn is_empty(&self) -> bool {
        *self == Timing::default()
    }

    /// The scaling factors (velocity, acceleration, jerk), 1 where not given.
    pub fn scaling(&self) -> [f64; 3] {
        [
            self.velocity_scaling.unwrap_or(1.0),
            self.acceleration_scaling.unwrap_or(1.0),
            self.jerk_scaling.unwrap_or(1.0),
        ]
    }

    /// Check every given value on its own (the checks against a task are in the plan): times
    /// finite and > 0, scaling factors in (0, 1], `via_times` starting at 0 and increasing, and
    /// no two ways of fixing the total at once. Errors name the field (and the via point).
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("duration", self.duration),
            ("min_duration", self.min_duration),
            ("cycle", self.cycle),
        ] {
            if let Some(x) = v {
                if !(x.is_finite() && x > 0.0) {
                    return Err(Error::task(
                        Location::field(name),
                        format!("must be a finite time > 0 seconds, got {x}"),
                    ));
                }
            }
        }
        for (name, v) in [
            ("velocity_scaling", self.velocity_scaling),
            ("acceleration_scaling", self.acceleration_scaling),
            ("jerk_scaling", self.jerk_scaling),
        ] {
            if let Some(x) = v {
                if !(x > 0.0 && x <= 1.0) {
                    return Err(Error::task(
                        Location::field(name),
                        format!("must be in (0, 1] (a fraction of the limits), got {x}"),
                    ));
                }
            }
        }
        if let Some(t) = &self.via_times {
            if t.len() < 2 {
                return Err(Error::task(
                    Location::field("via_times"),
                    format!(
                        "needs one instant per via point (at least 2), got {}",
                        t.len()
                    ),
                ));
            }
            if t[0] != 0.0 {
                return Err(Error::task(
                    Location::field("via_times").via_point(0),
                    format!("the first via point is passed at t = 0, got {}", t[0]),
                ));
            }
            for i in 1..t.len() {
                if !(t[i].is_finite() && t[i] > t[i - 1]) {
                    return Err(Error::task(
                        Location::field("via_times").via_point(i),
                        format!(
                            "must be finite and later than via point {}'s {} s, got {}",
                            i - 1,
                            t[i - 1],
                            t[i]
                        ),
                    ));
                }
            }
        }
        let totals: Vec<&str> = [
            ("duration", self.duration.is_some()),
            ("min_duration", self.min_duration.is_some()),
            ("via_times", self.via_times.is_some()),
        ]
        .iter()
        .filter(|(_, given)| *given)
        .map(|(name, _)| *name)
        .collect();
        if totals.len() > 1 {
            return Err(Error::task(
                Location::field(totals[1]),
                format!(
                    "{} and {} both fix the total time: give one",
                    totals[0], totals[1]
                ),
            ));
        }
        Ok(())
    }
}

/// Boundary conditions (task-file `[boundary]` table); each defaults to zero.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BoundarySpec {
    /// Joint velocities at t = 0 (angle unit / s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_velocity: Option<Vec<f64>>,
    /// Joint velocities at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_velocity: Option<Vec<f64>>,
    /// Joint accelerations at t = 0 (angle unit / s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_acceleration: Option<Vec<f64>>,
    /// Joint accelerations at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_acceleration: Option<Vec<f64>>,
}

impl BoundarySpec {
    /// The four conditions by name (start velocity, end velocity, start acceleration, end
    /// acceleration), in the task's unit, as given, each `n_joints` zeros where not given: the
    /// one place of that default ([`Task::with_model`] validates these values; the Python
    /// `Task.start_velocity` … read them back).
    pub fn values(&self, n_joints: usize) -> [(&'static str, Vec<f64>); 4] {
        let value = |v: &Option<Vec<f64>>| v.clone().unwrap_or_else(|| vec![0.0; n_joints]);
        [
            ("start_velocity", value(&self.start_velocity)),
            ("end_velocity", value(&self.end_velocity)),
            ("start_acceleration", value(&self.start_acceleration)),
            ("end_acceleration", value(&self.end_acceleration)),
        ]
    }
}

/// The `[robot]` table of a task file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A built-in model: `"puma600"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// For `puma600`: carry the loaded link 6 of Appendix D (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loaded: Option<bool>,
    /// Path of a URDF file (relative to the task file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// For `urdf`: the link the chain starts from (default: the URDF's unique root).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_link: Option<String>,
    /// For `urdf`: the link whose frame is the end effector (default: the end of the unique chain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
}

/// A task as the user writes it: the one schema of task files (TOML) and of the Python constructor.
/// `TaskSpec::default()` is the empty task in radians (as a file without `angle_unit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// `"rad"` (default) or `"deg"`: the unit of every angle of the task.
    #[serde(default = "default_unit")]
    pub angle_unit: String,
    /// Rows are via points, columns joints (eq. 1).
    pub via_points: Vec<Vec<f64>>,
    /// h_i of eq. 2, seconds; `None` lets the planner choose them by global scaling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intervals: Option<Vec<f64>>,
    /// The `[limits]` table.
    pub limits: LimitsSpec,
    /// The `[boundary]` table (zero velocities and accelerations when absent).
    #[serde(default)]
    pub boundary: BoundarySpec,
    /// The `[robot]` table: the robot whose torques the `torque` limits bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotSpec>,
    /// Optional `[timing]` table: duration, cycle, scaling factors … ([`Timing`]).
    #[serde(default, skip_serializing_if = "Timing::is_empty")]
    pub timing: Timing,
}

fn default_unit() -> String {
    "rad".to_string()
}

impl Default for TaskSpec {
    fn default() -> Self {
        TaskSpec {
            angle_unit: default_unit(),
            via_points: Vec::new(),
            intervals: None,
            limits: LimitsSpec::default(),
            boundary: BoundarySpec::default(),
            robot: None,
            timing: Timing::default(),
        }
    }
}

impl TaskSpec {
    /// Read a TOML task file. Errors name the file, and the line and key (toml's own message).
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::task(
                Location::field(path.display().to_string()),
                format!("cannot read task file: {e}"),
            )
        })?;
        toml::from_str::<TaskSpec>(&text).map_err(|e| {
            Error::task(
                Location::field(path.display().to_string()),
                explain_toml_error(e.to_string().trim_end()),
            )
        })
    }

    /// Parse a TOML task file's text. Errors name the line and key (toml's own message).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| {
            Error::task(
                Location::field("task file"),
                explain_toml_error(&e.to_string()),
            )
        })
    }
}

/// toml's message, plus a "did you mean" for an unknown key close to a known one.
fn explain_toml_error(message: &str) -> String {
    let mut out = message.to_string();
    if let Some(rest) = message.split("unknown field `").nth(1) {
        let unknown = rest.split('`').next().unwrap_or("");
        let expected: Vec<&str> = rest
            .split("expected")
            .nth(1)
            .map(|e| e.split('`').skip(1).step_by(2).collect())
            .unwrap_or_default();
        if let Some(best) = expected
            .iter()
            .map(|k| (edit_distance(unknown, k), *k))
            .filter(|(d, k)| *d <= 2.max(k.len() / 3))
            .min()
        {
            out.push_str(&format!(" (did you mean `{}`?)", best.1));
        }
    }
    out
}

/// Levenshtein distance, for the suggestions of [`explain_toml_error`].
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Validated limits in SI units (radians).
///
/// Velocity, acceleration and jerk come twice. `*_range` is the exact `[lower, upper]` of each
/// joint (`[-m, m]` when a magnitude was given): what the verifier, the strict planner's own
/// check and the floors use. `velocity`, `acceleration`, `jerk` are the largest symmetric magnitudes inside
/// those ranges, `min(-lower, upper)`: what the run-based planners (paper, lin1983, strict)
/// plan with, so their trajectories honour the ranges but do not use the extra room of an
/// asymmetric one.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// |θ̇| limits the planners use (rad/s), eq. 5: `min(-lower, upper)` of `velocity_range`.
    pub velocity: Vec<f64>,
    /// |θ̈| limits the planners use (rad/s²), eq. 6: `min(-lower, upper)` of `acceleration_range`.
    pub acceleration: Vec<f64>,
    /// |θ⃛| limits the planners use (rad/s³), eq. 7: `min(-lower, upper)` of `jerk_range`.
    pub jerk: Vec<f64>,
    /// `[lower, upper]` per joint, eq. 4.
    pub position: Option<Vec<[f64; 2]>>,
    /// |τ| limits (N·m, N for a prismatic joint), eq. 8.
    pub torque: Option<Vec<f64>>,
    /// The exact velocity `[lower, upper]` per joint (rad/s).
    pub velocity_range: Vec<[f64; 2]>,
    /// The exact acceleration `[lower, upper]` per joint (rad/s²).
    pub acceleration_range: Vec<[f64; 2]>,
    /// The exact jerk `[lower, upper]` per joint (rad/s³).
    pub jerk_range: Vec<[f64; 2]>,
}

impl Limits {
    /// The exact range of the `order`-th derivative (1 velocity, 2 acceleration, 3 jerk) of
    /// joint `j`.
    pub fn range(&self, order: usize, j: usize) -> [f64; 2] {
        match order {
            1 => self.velocity_range[j],
            2 => self.acceleration_range[j],
            _ => self.jerk_range[j],
        }
    }
    /// The largest magnitude the range admits, `max(-lower, upper)` (a relaxation of it).
    pub fn outer(&self, order: usize, j: usize) -> f64 {
        let [lo, hi] = self.range(order, j);
        (-lo).max(hi)
    }
    /// The bound in direction `dir` (`upper` for `dir > 0`, `-lower` otherwise), as a magnitude.
    pub fn toward(&self, order: usize, j: usize, dir: f64) -> f64 {
        let [lo, hi] = self.range(order, j);
        if dir > 0.0 {
            hi
        } else {
            -lo
        }
    }
    /// Whether any velocity, acceleration or jerk range is asymmetric.
    pub fn is_asymmetric(&self) -> bool {
        [
            &self.velocity_range,
            &self.acceleration_range,
            &self.jerk_range,
        ]
        .iter()
        .any(|r| r.iter().any(|&[lo, hi]| lo != -hi))
    }
}

/// The ranges of one of velocity, acceleration, jerk: `ranges` when given (then `magnitudes`
/// must be empty), else `[-m, m]` for every magnitude. Errors name `field` and the joint.
fn limit_ranges(
    field: &str,
    magnitudes: &[f64],
    ranges: &Option<Vec<[f64; 2]>>,
    n_joints: usize,
) -> Result<Vec<[f64; 2]>> {
    let Some(ranges) = ranges else {
        check_vector(field, magnitudes, n_joints, true)?;
        return Ok(magnitudes.iter().map(|&m| [-m, m]).collect());
    };
    if !magnitudes.is_empty() {
        return Err(Error::task(
            Location::field(field),
            "give magnitudes or [lower, upper] ranges, not both",
        ));
    }
    if ranges.len() != n_joints {
        return Err(Error::task(
            Location::field(field),
            format!(
                "has {} values but the via points have {n_joints} joints",
                ranges.len()
            ),
        ));
    }
    for (j, &[lo, hi]) in ranges.iter().enumerate() {
        let at = || Location::field(field).joint(j);
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(Error::task(
                at(),
                format!("range must be finite, got [{lo}, {hi}]"),
            ));
        }
        if lo >= hi {
            // [-m, m] with m <= 0: a magnitude of a mixed list, or a range written so
            let hint = if lo == -hi {
                format!(" (a magnitude must be > 0, got {hi})")
            } else {
                String::new()
            };
            return Err(Error::task(
                at(),
                format!("lower bound {lo} must be below upper bound {hi}{hint}"),
            ));
        }
        if !(lo < 0.0 && hi > 0.0) {
            return Err(Error::task(
                at(),
                format!("range [{lo}, {hi}] must contain 0 inside (lower < 0 < upper)"),
            ));
        }
    }
    Ok(ranges.clone())
}

/// A validated task in SI units (radians, seconds, N·m). Built only by [`Task::with_model`]
/// (which [`Task::new`] and the other constructors call).
#[derive(Debug, Clone)]
pub struct Task {
    via_points: Vec<Vec<f64>>,
    intervals: Option<Vec<f64>>,
    limits: Limits,
    start_velocity: Vec<f64>,
    end_velocity: Vec<f64>,
    start_acceleration: Vec<f64>,
    end_acceleration: Vec<f64>,
    angle_unit: AngleUnit,
    /// The robot's inverse dynamics (shared by the copies of [`Task::with_intervals`]).
    model: Option<Arc<dyn InverseDynamics>>,
    spec: TaskSpec,
    /// `[velocity, acceleration, jerk]` per joint: how far, relative to this task's limits, they
    /// are below those of the task they were made from (the strict planner's working limits,
    /// `strict::working_limits`): how far `strict::check` may let a plan exceed them. Empty for
    /// a task given by a user.
    working_slack: Vec<[f64; 3]>,
}

fn check_vector(field: &str, v: &[f64], n_joints: usize, positive: bool) -> Result<()> {
    if v.len() != n_joints {
        return Err(Error::task(
            Location::field(field),
            format!(
                "has {} values but the via points have {n_joints} joints",
                v.len()
            ),
        ));
    }
    for (j, &x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::task(
                Location::field(field).joint(j),
                format!("must be finite, got {x}"),
            ));
        }
        if positive && x <= 0.0 {
            return Err(Error::task(
                Location::field(field).joint(j),
                format!("must be > 0, got {x}"),
            ));
        }
    }
    Ok(())
}

/// The via points' shape: at least two rows of the same, non-zero number of joints, every
/// value finite. Returns `(n, N)`: via points and joints.
fn check_via_points(via_points: &[Vec<f64>]) -> Result<(usize, usize)> {
    let n = via_points.len();
    if n < 2 {
        return Err(Error::task(
            Location::field("via_points"),
            format!("needs at least 2 via points (rows), got {n}"),
        ));
    }
    let n_joints = via_points[0].len();
    if n_joints == 0 {
        return Err(Error::task(
            Location::field("via_points").via_point(0),
            "has no joints (empty row)",
        ));
    }
    for (i, row) in via_points.iter().enumerate() {
        if row.len() != n_joints {
            return Err(Error::task(
                Location::field("via_points").via_point(i),
                format!("has {} joints but via point 0 has {n_joints}", row.len()),
            ));
        }
        for (j, &x) in row.iter().enumerate() {
            if !x.is_finite() {
                return Err(Error::task(
                    Location::field("via_points").via_point(i).joint(j),
                    format!("must be finite, got {x}"),
                ));
            }
        }
    }
    Ok((n, n_joints))
}

/// The position ranges (eq. 4): one finite `[lower, upper]` per joint, lower below upper,
/// every via point inside its joint's range.
fn check_position(pos: &[[f64; 2]], via_points: &[Vec<f64>], n_joints: usize) -> Result<()> {
    if pos.len() != n_joints {
        return Err(Error::task(
            Location::field("position"),
            format!(
                "has {} rows but the via points have {n_joints} joints",
                pos.len()
            ),
        ));
    }
    for (j, &[lo, hi]) in pos.iter().enumerate() {
        if !lo.is_finite() || !hi.is_finite() {
            return Err(Error::task(
                Location::field("position").joint(j),
                format!("range must be finite, got [{lo}, {hi}]"),
            ));
        }
        if lo >= hi {
            return Err(Error::task(
                Location::field("position").joint(j),
                format!("lower bound {lo} must be below upper bound {hi}"),
            ));
        }
        for (i, row) in via_points.iter().enumerate() {
            if row[j] < lo || row[j] > hi {
                return Err(Error::task(
                    Location::field("via_points").via_point(i).joint(j),
                    format!("{} lies outside the position range [{lo}, {hi}]", row[j]),
                ));
            }
        }
    }
    Ok(())
}

/// Torque limits (positive, one per joint) need a model; a model must have the via points'
/// number of joints.
fn check_torque_model(
    torque: Option<&[f64]>,
    model: Option<&dyn InverseDynamics>,
    n_joints: usize,
) -> Result<()> {
    if let Some(tau) = torque {
        check_vector("torque", tau, n_joints, true)?;
        if model.is_none() {
            return Err(Error::task(
                Location::field("torque"),
                "torque limits need a robot to compute torques with (give `robot`)",
            ));
        }
    }
    if let Some(r) = model {
        if r.n_joints() != n_joints {
            return Err(Error::task(
                Location::field("robot"),
                format!(
                    "has {} joints but the via points have {n_joints}",
                    r.n_joints()
                ),
            ));
        }
    }
    Ok(())
}

/// The four boundary conditions (start and end velocity, start and end acceleration, in the
/// task's angle unit), each checked against its limit's range (`velocity`, `acceleration`,
/// in the task's unit).
fn boundary_values(
    spec: &TaskSpec,
    velocity: &[[f64; 2]],
    acceleration: &[[f64; 2]],
    n_joints: usize,
) -> Result<Vec<Vec<f64>>> {
    let l = &spec.limits;
    let mut bounds = Vec::with_capacity(4);
    for (i, (name, v)) in spec.boundary.values(n_joints).into_iter().enumerate() {
        // two velocities, then two accelerations
        let (lim, given) = if i < 2 {
            (velocity, &l.velocity_range)
        } else {
            (acceleration, &l.acceleration_range)
        };
        check_vector(name, &v, n_joints, false)?;
        for j in 0..n_joints {
            let [lo, hi] = lim[j];
            if v[j] < lo || v[j] > hi {
                let message = if given.is_some() {
                    format!("{} is outside its range [{lo}, {hi}]", v[j])
                } else {
                    format!("|{}| exceeds its limit {hi}", v[j])
                };
                return Err(Error::task(Location::field(name).joint(j), message));
            }
        }
        bounds.push(v);
    }
    Ok(bounds)
}

/// The fixed intervals: one finite, positive duration per pair of the `n` via points.
fn check_intervals(h: &[f64], n: usize) -> Result<()> {
    if h.len() != n - 1 {
        return Err(Error::task(
            Location::field("intervals"),
            format!(
                "needs {} values (one per pair of via points), got {}",
                n - 1,
                h.len()
            ),
        ));
    }
    for (i, &x) in h.iter().enumerate() {
        if !x.is_finite() || x <= 0.0 {
            return Err(Error::task(
                Location::field("intervals").via_point(i),
                format!("must be finite and > 0 seconds, got {x}"),
            ));
        }
    }
    Ok(())
}

/// The limits in SI units: the velocity, acceleration and jerk `ranges` (validated, in the
/// task's unit) and the position ranges scaled by `k` (radians per unit), the magnitudes the
/// inner ones `min(-lower, upper)`; torques as given.
fn si_limits(l: &LimitsSpec, ranges: [Vec<[f64; 2]>; 3], k: f64) -> Limits {
    let si = |r: Vec<[f64; 2]>| r.iter().map(|&[a, b]| [a * k, b * k]).collect::<Vec<_>>();
    let [velocity, acceleration, jerk] = ranges;
    let (velocity_range, acceleration_range, jerk_range) =
        (si(velocity), si(acceleration), si(jerk));
    let inner = |r: &[[f64; 2]]| r.iter().map(|&[a, b]| (-a).min(b)).collect::<Vec<_>>();
    Limits {
        velocity: inner(&velocity_range),
        acceleration: inner(&acceleration_range),
        jerk: inner(&jerk_range),
        position: l
            .position
            .as_ref()
            .map(|p| p.iter().map(|&[a, b]| [a * k, b * k]).collect()),
        torque: l.torque.clone(),
        velocity_range,
        acceleration_range,
        jerk_range,
    }
}

impl Task {
    /// Validate a [`TaskSpec`] and convert it to SI units, with `model` as the robot's inverse
    /// dynamics (it overrides `spec.robot`, which is kept as given). `Error::Task` naming the
    /// field, joint and via point of the first invalid value; torque limits without a model, or a
    /// model with another number of joints, are errors on `torque` and `robot`.
    pub fn with_model(spec: TaskSpec, model: Option<Arc<dyn InverseDynamics>>) -> Result<Task> {
        let unit = AngleUnit::parse(&spec.angle_unit)?;
        let k = unit.to_rad();
        let (n, n_joints) = check_via_points(&spec.via_points)?;
        let l = &spec.limits;
        let velocity = limit_ranges("velocity", &l.velocity, &l.velocity_range, n_joints)?;
        let acceleration = limit_ranges(
            "acceleration",
            &l.acceleration,
            &l.acceleration_range,
            n_joints,
        )?;
        let jerk = limit_ranges("jerk", &l.jerk, &l.jerk_range, n_joints)?;
        if let Some(pos) = &l.position {
            check_position(pos, &spec.via_points, n_joints)?;
        }
        check_torque_model(l.torque.as_deref(), model.as_deref(), n_joints)?;
        let bounds = boundary_values(&spec, &velocity, &acceleration, n_joints)?;
        if let Some(h) = &spec.intervals {
            check_intervals(h, n)?;
        }
        if let Some(t) = &spec.timing.via_times {
            if t.len() != n {
                return Err(Error::task(
                    Location::field("via_times"),
                    format!("needs {n} instants (one per via point), got {}", t.len()),
                ));
            }
        }
        spec.timing.validate()?;
        let scale = |v: &Vec<f64>| v.iter().map(|x| x * k).collect::<Vec<_>>();
        let limits = si_limits(l, [velocity, acceleration, jerk], k);
        let mut it = bounds.into_iter().map(|v| scale(&v));
        Ok(Task {
            via_points: spec.via_points.iter().map(scale).collect(),
            intervals: spec.intervals.clone(),
            limits,
            start_velocity: it.next().unwrap_or_default(),
            end_velocity: it.next().unwrap_or_default(),
            start_acceleration: it.next().unwrap_or_default(),
            end_acceleration: it.next().unwrap_or_default(),
            angle_unit: unit,
            model,
            spec,
            working_slack: Vec::new(),
        })
    }

    /// Number of via points n.
    pub fn n_via(&self) -> usize {
        self.via_points.len()
    }
    /// Number of joints N.
    pub fn n_joints(&self) -> usize {
        self.via_points[0].len()
    }
    /// θ_ij in radians: row i is via point i.
    pub fn via_points(&self) -> &[Vec<f64>] {
        &self.via_points
    }
    /// The via values of joint `j` in order (one column of eq. 1).
    pub fn joint_via(&self, j: usize) -> Vec<f64> {
        self.via_points.iter().map(|r| r[j]).collect()
    }
    /// h_i of eq. 2 (seconds), when the task gave them.
    pub fn intervals(&self) -> Option<&[f64]> {
        self.intervals.as_deref()
    }
    /// The limits, in radians.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }
    /// Joint `j`'s velocity, acceleration and jerk limits (radians) as the profiles take them:
    /// the largest symmetric magnitudes inside its ranges (`Limits::velocity` …), so a run
    /// planned with them honours an asymmetric range too ([`Limits::range`] is the exact one).
    pub fn kin_limits(&self, j: usize) -> KinLimits {
        let l = &self.limits;
        KinLimits {
            velocity: l.velocity[j],
            acceleration: l.acceleration[j],
            jerk: l.jerk[j],
        }
    }
    /// Boundary velocities at t = 0 (rad/s).
    pub fn start_velocity(&self) -> &[f64] {
        &self.start_velocity
    }
    /// Boundary velocities at the end (rad/s).
    pub fn end_velocity(&self) -> &[f64] {
        &self.end_velocity
    }
    /// Boundary accelerations at t = 0 (rad/s²).
    pub fn start_acceleration(&self) -> &[f64] {
        &self.start_acceleration
    }
    /// Boundary accelerations at the end (rad/s²).
    pub fn end_acceleration(&self) -> &[f64] {
        &self.end_acceleration
    }
    /// The unit the user wrote the task in (results come back in it).
    pub fn angle_unit(&self) -> AngleUnit {
        self.angle_unit
    }
    /// The robot's inverse dynamics, when the task has a robot.
    pub fn inverse_dynamics(&self) -> Option<&dyn InverseDynamics> {
        self.model.as_deref()
    }
    /// What the user gave, in their unit.
    pub fn spec(&self) -> &TaskSpec {
        &self.spec
    }
    /// The task as a task file (TOML, in the user's unit) that `Task::from_toml_file` reads back
    /// from any folder: a URDF robot is named by its absolute path. A robot without a task-file
    /// form (a DH table, URDF text, changed gravity or limits, another dynamics model) is an
    /// [`Error::Task`] on `robot`, rather than a file that drops it and cannot be loaded.
    pub fn to_toml(&self) -> Result<String> {
        if self.model.is_some() && self.spec.robot.is_none() {
            return Err(Error::task(
                Location::field("robot"),
                "this robot was built from a DH table or URDF text, or is another dynamics \
                 model, or its gravity or limits were changed: a task file cannot name it (save \
                 its URDF to a file and build the robot with from_urdf, or write the task \
                 without the robot)",
            ));
        }
        toml::to_string(&self.spec).map_err(|e| {
            Error::task(
                Location::field("task"),
                format!("cannot write as TOML: {e}"),
            )
        })
    }

    /// A copy whose velocity, acceleration and jerk limits of joint `j` (magnitudes or both ends
    /// of each range) are multiplied by `factors[j]`, validated like the original. The strict
    /// planner's working limits (`strict::working_limits`) are made this way.
    pub(crate) fn scaled_per_joint(&self, factors: &[[f64; 3]]) -> Result<Task> {
        let mut spec = self.spec.clone();
        let l = &mut spec.limits;
        for (q, (magnitudes, ranges)) in [
            (&mut l.velocity, &mut l.velocity_range),
            (&mut l.acceleration, &mut l.acceleration_range),
            (&mut l.jerk, &mut l.jerk_range),
        ]
        .into_iter()
        .enumerate()
        {
            for (j, f) in factors.iter().enumerate() {
                if let Some(m) = magnitudes.get_mut(j) {
                    *m *= f[q];
                }
                if let Some([lo, hi]) = ranges.as_mut().and_then(|r| r.get_mut(j)) {
                    *lo *= f[q];
                    *hi *= f[q];
                }
            }
        }
        Task::with_model(spec, self.model.clone())
    }

    /// The first joint whose boundary velocity or acceleration is nonzero (a uniform time
    /// scaling would change it); `None` when every boundary state is at rest.
    pub(crate) fn moving_boundary(&self) -> Option<usize> {
        (0..self.n_joints()).find(|&j| {
            self.start_velocity[j] != 0.0
                || self.end_velocity[j] != 0.0
                || self.start_acceleration[j] != 0.0
                || self.end_acceleration[j] != 0.0
        })
    }

    /// This task with the margins its limits keep below those of the task it was made from
    /// (the field's doc).
    pub(crate) fn with_working_slack(mut self, slack: Vec<[f64; 3]>) -> Task {
        self.working_slack = slack;
        self
    }

    /// The margins of [`Task::with_working_slack`] (empty: none).
    pub(crate) fn working_slack(&self) -> &[[f64; 3]] {
        &self.working_slack
    }

    /// Segment `i` alone: the two-via-point task from via point i to via point i+1 (with this
    /// task's limits, robot and working slack), at rest at the ends that are interior via points
    /// and with this task's boundary values at the path's ends. The stop-and-go design plans each.
    pub(crate) fn segment(&self, i: usize) -> Result<Task> {
        let last = self.n_via() - 2;
        let seg = self.through(self.spec.via_points[i..=i + 1].to_vec(), |b| {
            if i > 0 {
                b.start_velocity = None;
                b.start_acceleration = None;
            }
            if i < last {
                b.end_velocity = None;
                b.end_acceleration = None;
            }
        })?;
        Ok(seg.with_working_slack(self.working_slack.clone()))
    }

    /// A copy through `via_points` (task unit) without intervals or timing, its boundary table
    /// edited by `boundary`, validated like the original (the robot shared).
    fn through(
        &self,
        via_points: Vec<Vec<f64>>,
        boundary: impl FnOnce(&mut BoundarySpec),
    ) -> Result<Task> {
        let mut spec = self.spec.clone();
        spec.via_points = via_points;
        spec.intervals = None;
        spec.timing = Timing::default();
        boundary(&mut spec.boundary);
        Task::with_model(spec, self.model.clone())
    }

    /// A copy through other via points (rows via points, in the task's own unit), without
    /// intervals or timing, validated like the original: the strict planner's torque stage plans
    /// the unconstrained path as a constrained one through the instants of its via passages.
    pub(crate) fn with_via_points(&self, via_points: Vec<Vec<f64>>) -> Result<Task> {
        self.through(via_points, |_| {})
    }

    /// A copy with other intervals (validated like the original).
    pub fn with_intervals(&self, intervals: Option<Vec<f64>>) -> Result<Task> {
        let mut spec = self.spec.clone();
        spec.intervals = intervals;
        Task::with_model(spec, self.model.clone())
    }

    /// A copy whose velocity, acceleration and jerk limits (magnitudes or both ends of each
    /// range) are multiplied by `factors` (the scaling factors of [`Timing::scaling`], in
    /// (0, 1]); the copy is validated like the original, so a boundary value beyond a scaled
    /// limit is an error, which then says which factor made it so.
    pub fn scaled(&self, factors: [f64; 3]) -> Result<Task> {
        if factors == [1.0; 3] {
            return Ok(self.clone());
        }
        let mut spec = self.spec.clone();
        let l = &mut spec.limits;
        for (f, magnitudes, ranges) in [
            (factors[0], &mut l.velocity, &mut l.velocity_range),
            (factors[1], &mut l.acceleration, &mut l.acceleration_range),
            (factors[2], &mut l.jerk, &mut l.jerk_range),
        ] {
            magnitudes.iter_mut().for_each(|m| *m *= f);
            if let Some(r) = ranges {
                r.iter_mut().for_each(|[lo, hi]| {
                    *lo *= f;
                    *hi *= f;
                });
            }
        }
        Task::with_model(spec, self.model.clone()).map_err(|e| match e {
            Error::Task { at, message } => Error::task(
                at,
                format!(
                    "{message} (limits scaled by velocity_scaling {}, acceleration_scaling {}, \
                     jerk_scaling {})",
                    factors[0], factors[1], factors[2]
                ),
            ),
            other => other,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good() -> TaskSpec {
        TaskSpec {
            angle_unit: "deg".into(),
            via_points: vec![vec![0.0, 10.0], vec![20.0, -10.0], vec![5.0, 0.0]],
            intervals: None,
            limits: LimitsSpec {
                velocity: vec![10.0, 20.0],
                acceleration: vec![5.0, 5.0],
                jerk: vec![3.0, 3.0],
                position: Some(vec![[-90.0, 90.0], [-90.0, 90.0]]),
                ..Default::default()
            },
            ..Default::default()
        }
    }

    fn err_of(f: impl FnOnce(&mut TaskSpec)) -> Location {
        let mut s = good();
        f(&mut s);
        match Task::new(s) {
            Err(Error::Task { at, .. }) => at,
            other => panic!("expected a task error, got {other:?}"),
        }
    }

    #[test]
    fn converts_to_radians_and_keeps_the_spec() {
        let t = Task::new(good()).unwrap();
        assert!((t.via_points()[1][0] - 20f64.to_radians()).abs() < 1e-15);
        assert!((t.limits().velocity[1] - 20f64.to_radians()).abs() < 1e-15);
        assert_eq!(t.spec().via_points[1][0], 20.0);
        assert_eq!(t.start_velocity(), &[0.0, 0.0]);
    }

    #[test]
    fn every_invalid_case_is_an_error_naming_it() {
        let at = err_of(|s| s.via_points[1][1] = f64::NAN);
        assert_eq!(
            (at.field.as_str(), at.via_point, at.joint),
            ("via_points", Some(1), Some(1))
        );
        let at = err_of(|s| s.via_points.truncate(1));
        assert_eq!(at.field, "via_points");
        let at = err_of(|s| s.via_points[2].push(1.0));
        assert_eq!((at.field.as_str(), at.via_point), ("via_points", Some(2)));
        let at = err_of(|s| s.limits.jerk[1] = 0.0);
        assert_eq!((at.field.as_str(), at.joint), ("jerk", Some(1)));
        let at = err_of(|s| s.limits.velocity.pop().map(|_| ()).unwrap_or(()));
        assert_eq!(at.field, "velocity");
        let at = err_of(|s| s.via_points[2][0] = 95.0);
        assert_eq!(
            (at.field.as_str(), at.via_point, at.joint),
            ("via_points", Some(2), Some(0))
        );
        let at = err_of(|s| s.limits.position = Some(vec![[1.0, -1.0], [0.0, 1.0]]));
        assert_eq!((at.field.as_str(), at.joint), ("position", Some(0)));
        let at = err_of(|s| s.boundary.end_acceleration = Some(vec![0.0, 6.0]));
        assert_eq!((at.field.as_str(), at.joint), ("end_acceleration", Some(1)));
        let at = err_of(|s| s.intervals = Some(vec![1.0, -1.0]));
        assert_eq!((at.field.as_str(), at.via_point), ("intervals", Some(1)));
        let at = err_of(|s| s.angle_unit = "turns".into());
        assert_eq!(at.field, "angle_unit");
        let at = err_of(|s| s.limits.torque = Some(vec![1.0, 1.0]));
        assert_eq!(at.field, "torque");
    }

    #[test]
    fn a_boundary_not_given_is_zeros_in_the_users_unit() {
        let mut s = good();
        s.boundary.start_velocity = Some(vec![0.1, -0.3]);
        let t = Task::new(s).unwrap();
        let values = t.spec().boundary.values(t.n_joints());
        assert_eq!(
            values.each_ref().map(|(name, _)| *name),
            [
                "start_velocity",
                "end_velocity",
                "start_acceleration",
                "end_acceleration"
            ]
        );
        // as given (degrees, not a round trip through radians), zeros where absent
        assert_eq!(values[0].1, [0.1, -0.3]);
        for (_, v) in &values[1..] {
            assert_eq!(v, &[0.0, 0.0]);
        }
        assert_eq!(t.end_velocity(), &[0.0, 0.0]);
        assert!((t.start_velocity()[1] - (-0.3f64).to_radians()).abs() < 1e-15);
        // a value not given stays absent in the spec (and in its task file)
        assert_eq!(t.spec().boundary.end_velocity, None);
        assert!(!t.to_toml().unwrap().contains("end_velocity"));
    }

    #[test]
    fn a_mixed_limit_list_reads_as_ranges_in_one_place() {
        use LimitEntry::{Magnitude as M, Range as R};
        let l = LimitsSpec::from_entries(
            vec![M(1.0), R([-0.5, 2.0])],
            vec![R([-1.0, 3.0]), M(2.0)],
            vec![M(5.0), M(5.0)],
            None,
            None,
        );
        assert_eq!(
            (l.velocity.as_slice(), l.velocity_range.as_deref()),
            (&[][..], Some(&[[-1.0, 1.0], [-0.5, 2.0]][..]))
        );
        assert_eq!(
            l.acceleration_range.as_deref(),
            Some(&[[-1.0, 3.0], [-2.0, 2.0]][..])
        );
        assert_eq!((l.jerk.as_slice(), &l.jerk_range), (&[5.0, 5.0][..], &None));
        // a task file's lists read the same way
        let text = "via_points = [[0.0, 0.0], [1.0, -0.5]]\n[limits]\n\
                    velocity = [1.0, [-0.5, 2.0]]\nacceleration = [[-1.0, 3.0], 2.0]\n\
                    jerk = [5.0, 5.0]\n";
        assert_eq!(TaskSpec::from_toml_str(text).unwrap().limits, l);
        // and the task plans within the exact ranges
        let spec = TaskSpec {
            via_points: vec![vec![0.0, 0.0], vec![1.0, -0.5]],
            limits: l,
            ..Default::default()
        };
        let t = Task::new(spec.clone()).unwrap();
        assert_eq!(t.limits().velocity_range[1], [-0.5, 2.0]);
        assert_eq!(t.limits().velocity, [1.0, 0.5]);
        // a bad entry of a mixed list is an error naming the field and the joint
        for (entries, says) in [
            (vec![M(1.0), R([0.5, 2.0])], "must contain 0 inside"),
            (
                vec![R([-0.5, 2.0]), M(-1.0)],
                "a magnitude must be > 0, got -1",
            ),
        ] {
            let mut bad = spec.clone();
            bad.limits =
                LimitsSpec::from_entries(entries, vec![M(1.0); 2], vec![M(1.0); 2], None, None);
            match Task::new(bad) {
                Err(Error::Task { at, message }) => {
                    assert_eq!((at.field.as_str(), at.joint), ("velocity", Some(1)));
                    assert!(message.contains(says), "{message}");
                }
                other => panic!("expected a task error, got {other:?}"),
            }
        }
    }

    #[test]
    fn unknown_keys_get_a_suggestion() {
        let text = "via_points = [[0.0], [1.0]]\n[limits]\nvelocty = [1.0]\nacceleration = [1.0]\njerk = [1.0]\n";
        match TaskSpec::from_toml_str(text) {
            Err(Error::Task { message, .. }) => {
                assert!(message.contains("did you mean `velocity`?"), "{message}")
            }
            other => panic!("expected an error, got {other:?}"),
        }
    }
}
