//! What a caller chooses of a plan: the planner ([`Method`]) and its options ([`PlanOptions`]).
//! Below the planners, which all take them; above [`crate::units`].

use crate::error::{Error, Location, Result};
use crate::task::{Task, Timing};
use crate::units::{AngleUnit, PathMode};
use serde::{Deserialize, Serialize};
use std::str::FromStr;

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
    /// Every method's name, as [`Method::parse`] reads them (the one list: the Python package
    /// and the command line read it from here).
    pub const NAMES: [&'static str; 3] = ["paper", "strict", "lin1983"];

    /// Parse `"paper"`, `"strict"` or `"lin1983"`; anything else is an [`Error::Task`] on `method`
    /// listing [`Method::NAMES`].
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "paper" => Ok(Method::Paper),
            "strict" => Ok(Method::Strict),
            "lin1983" => Ok(Method::Lin1983),
            other => Err(Error::task(
                Location::field("method"),
                format!(
                    "unknown method '{other}'; expected one of {}",
                    Method::NAMES.join(", ")
                ),
            )),
        }
    }
    /// The name [`Method::parse`] reads.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Strict => "strict",
            Method::Lin1983 => "lin1983",
        }
    }
}

impl FromStr for Method {
    type Err = Error;
    /// [`Method::parse`], for `"strict".parse::<Method>()`.
    fn from_str(s: &str) -> Result<Self> {
        Method::parse(s)
    }
}

impl FromStr for PathMode {
    type Err = Error;
    /// [`PathMode::parse`], for `"constrained".parse::<PathMode>()`.
    fn from_str(s: &str) -> Result<Self> {
        PathMode::parse(s)
    }
}

/// The rate (Hz) at which torque is checked along a trajectory unless told otherwise: the default
/// of [`PlanOptions::torque_rate`] and [`crate::VerifyOptions::torque_rate`].
pub const DEFAULT_TORQUE_RATE: f64 = 1000.0;

/// Options of [`crate::plan()`]. Angles here are in radians (the engine's unit); the Python layer converts.
///
/// Built with [`PlanOptions::new`] and the setters, so code keeps compiling when options are
/// added (`#[non_exhaustive]`).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PlanOptions {
    /// Which planner.
    pub method: Method,
    /// Common via instants for every joint, or each joint its own (§III.4).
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
    /// Seconds after which the searches stop and the best plan found so far is returned (with a
    /// note saying so); `None` searches to the end. Stages that have no valid partial result
    /// (a torque slow-down, the verification) still run to completion, so a plan can end a
    /// little after its limit.
    pub time_limit: Option<f64>,
}

/// The safe default: method strict, path constrained (every limit honoured, every joint at via
/// point i at the same instant); the paper's own procedure is `Method::Paper`.
impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            method: Method::Strict,
            path: PathMode::Constrained,
            theta_div: 10f64.to_radians(),
            tol: 0.01,
            quad_divisions: 8,
            search: true,
            corridor: None,
            torque_rate: DEFAULT_TORQUE_RATE,
            timing: Timing::default(),
            time_limit: None,
        }
    }
}

impl PlanOptions {
    /// Check every option; [`Error::Task`] naming the first invalid one.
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
        if let Some(s) = self.time_limit {
            if !(s > 0.0) {
                return Err(Error::task(
                    Location::field("time_limit"),
                    format!("must be > 0 seconds, got {s}"),
                ));
            }
        }
        self.timing.validate()
    }
}

/// A builder: `PlanOptions::new(Method::Strict, PathMode::Constrained).torque_rate(2000.0)`. Each
/// setter replaces one field and keeps the others; [`crate::plan()`] validates the whole. Code
/// that builds options this way keeps compiling when options are added.
impl PlanOptions {
    /// The defaults, with `method` and `path`.
    pub fn new(method: Method, path: PathMode) -> Self {
        PlanOptions {
            method,
            path,
            ..PlanOptions::default()
        }
    }
    /// Sets [`PlanOptions::method`].
    pub fn method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }
    /// Sets [`PlanOptions::path`].
    pub fn path(mut self, path: PathMode) -> Self {
        self.path = path;
        self
    }
    /// Sets [`PlanOptions::theta_div`] (radians).
    pub fn theta_div(mut self, theta_div: f64) -> Self {
        self.theta_div = theta_div;
        self
    }
    /// Sets [`PlanOptions::tol`] (seconds).
    pub fn tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }
    /// Sets [`PlanOptions::quad_divisions`].
    pub fn quad_divisions(mut self, quad_divisions: usize) -> Self {
        self.quad_divisions = quad_divisions;
        self
    }
    /// Sets [`PlanOptions::search`].
    pub fn search(mut self, search: bool) -> Self {
        self.search = search;
        self
    }
    /// Sets [`PlanOptions::corridor`] (radians).
    pub fn corridor(mut self, corridor: Option<Vec<Vec<[f64; 2]>>>) -> Self {
        self.corridor = corridor;
        self
    }
    /// Sets [`PlanOptions::torque_rate`] (Hz).
    pub fn torque_rate(mut self, torque_rate: f64) -> Self {
        self.torque_rate = torque_rate;
        self
    }
    /// Sets [`PlanOptions::timing`] (seconds; the scaling factors in (0, 1]).
    pub fn timing(mut self, timing: Timing) -> Self {
        self.timing = timing;
        self
    }
    /// Sets [`PlanOptions::time_limit`] (seconds).
    pub fn time_limit(mut self, seconds: Option<f64>) -> Self {
        self.time_limit = seconds;
        self
    }
}

/// Plan options as a front end holds them (the Python package, a command line, a file): the
/// method and path mode by name, angles in the task's unit, every option optional (`None`: the
/// default of [`PlanOptions::default`]). [`OptionValues::resolve`] turns them into
/// [`PlanOptions`]: the one place where a name is parsed, a default applied and an angle option
/// converted to radians, so that a Rust user and a Python user get the same options and the
/// same errors. The values themselves are checked by [`PlanOptions::validate`] (in
/// [`crate::plan()`]), as for options built in Rust.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OptionValues {
    /// A name of [`Method::NAMES`].
    pub method: Option<String>,
    /// A name of [`PathMode::NAMES`].
    pub path: Option<String>,
    /// [`PlanOptions::theta_div`] in the task's angle unit.
    pub theta_div: Option<f64>,
    /// [`PlanOptions::tol`] (seconds).
    pub tol: Option<f64>,
    /// [`PlanOptions::quad_divisions`] as any integer a caller can hold: a negative or oversized
    /// one is an [`Error::Task`] naming the option, not a wrapped value.
    pub quad_divisions: Option<i128>,
    /// [`PlanOptions::search`].
    pub search: Option<bool>,
    /// [`PlanOptions::corridor`] in the task's angle unit.
    pub corridor: Option<Vec<Vec<[f64; 2]>>>,
    /// [`PlanOptions::torque_rate`] (Hz).
    pub torque_rate: Option<f64>,
    /// [`PlanOptions::timing`].
    pub timing: Timing,
    /// [`PlanOptions::time_limit`] (seconds).
    pub time_limit: Option<f64>,
}

impl OptionValues {
    /// The [`PlanOptions`] these values give for a task whose angles are in `unit`: names
    /// parsed ([`Method::parse`], [`PathMode::parse`]), every option not given its default,
    /// `theta_div` and `corridor` converted to radians. Errors: [`Error::Task`] naming the
    /// option (an unknown name, a `quad_divisions` below 2 or beyond `usize`).
    pub fn resolve(&self, unit: AngleUnit) -> Result<PlanOptions> {
        let d = PlanOptions::default();
        let method = self.method.as_deref().map_or(Ok(d.method), Method::parse)?;
        let path = self.path.as_deref().map_or(Ok(d.path), PathMode::parse)?;
        let quad_divisions = match self.quad_divisions {
            None => d.quad_divisions,
            // the message of PlanOptions::validate, which cannot see a negative l
            Some(l) if l < 2 => {
                return Err(Error::task(
                    Location::field("quad_divisions"),
                    format!("l must be at least 2, got {l}"),
                ))
            }
            Some(l) => usize::try_from(l).map_err(|_| {
                Error::task(
                    Location::field("quad_divisions"),
                    format!("{l} is too large"),
                )
            })?,
        };
        let k = unit.to_rad();
        let corridor = self.corridor.as_ref().map(|c| {
            c.iter()
                .map(|joint| joint.iter().map(|[lo, hi]| [lo * k, hi * k]).collect())
                .collect()
        });
        Ok(PlanOptions::new(method, path)
            .theta_div(self.theta_div.map_or(d.theta_div, |t| t * k))
            .tol(self.tol.unwrap_or(d.tol))
            .quad_divisions(quad_divisions)
            .search(self.search.unwrap_or(d.search))
            .corridor(corridor)
            .torque_rate(self.torque_rate.unwrap_or(d.torque_rate))
            .timing(self.timing.clone())
            .time_limit(self.time_limit))
    }

    /// [`OptionValues::resolve`] for a batch planned with one set of options
    /// ([`crate::plan_many`]): the tasks' common angle unit. Angle options (`theta_div`,
    /// `corridor`) for tasks of different units are an [`Error::Task`] on `theta_div` (one value
    /// cannot mean both); without them any mix of units is fine.
    pub fn resolve_for(&self, tasks: &[Task]) -> Result<PlanOptions> {
        let unit = tasks.first().map_or(AngleUnit::Rad, Task::angle_unit);
        let angles = self.theta_div.is_some() || self.corridor.is_some();
        if angles && tasks.iter().any(|t| t.angle_unit() != unit) {
            return Err(Error::task(
                Location::field("theta_div"),
                "angle options (theta_div, corridor) need tasks of one angle unit in a batch",
            ));
        }
        self.resolve(unit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builder_sets_one_field_each_and_keeps_the_defaults() {
        let d = PlanOptions::default();
        let o = PlanOptions::new(Method::Strict, PathMode::Constrained);
        assert_eq!(
            o,
            PlanOptions {
                method: Method::Strict,
                path: PathMode::Constrained,
                ..d.clone()
            }
        );
        let corridor = Some(vec![vec![[-1.0, 1.0]]]);
        let timing = Timing {
            min_duration: Some(3.0),
            cycle: Some(0.004),
            ..Timing::default()
        };
        let o = d
            .clone()
            .method(Method::Lin1983)
            .path(PathMode::Constrained)
            .theta_div(0.1)
            .tol(0.5)
            .quad_divisions(3)
            .search(false)
            .corridor(corridor.clone())
            .torque_rate(250.0)
            .timing(timing.clone())
            .time_limit(Some(0.5));
        assert_eq!(
            o,
            PlanOptions {
                method: Method::Lin1983,
                path: PathMode::Constrained,
                theta_div: 0.1,
                tol: 0.5,
                quad_divisions: 3,
                search: false,
                corridor,
                torque_rate: 250.0,
                timing,
                time_limit: Some(0.5),
            }
        );
        // the builder does not validate; plan() does, naming the field
        let late = d.clone().time_limit(Some(0.0));
        assert_eq!(late.validate().unwrap_err().location().field, "time_limit");
        let bad = d.quad_divisions(1);
        assert_eq!(
            bad.validate().unwrap_err().location().field,
            "quad_divisions"
        );
    }

    #[test]
    fn unknown_names_are_task_errors_listing_the_names() {
        let e = Method::parse("fastest").unwrap_err();
        assert_eq!(e.location().field, "method");
        assert_eq!(
            e.to_string(),
            "method: unknown method 'fastest'; expected one of paper, strict, lin1983"
        );
        let e = "diagonal".parse::<PathMode>().unwrap_err();
        assert_eq!(e.location().field, "path");
        assert_eq!(
            e.to_string(),
            "path: unknown path mode 'diagonal'; expected one of constrained, unconstrained"
        );
        for name in Method::NAMES {
            assert_eq!(name.parse::<Method>().unwrap().as_str(), name);
        }
        for name in PathMode::NAMES {
            assert_eq!(name.parse::<PathMode>().unwrap().as_str(), name);
        }
        // the front ends' route reports the same error
        let values = OptionValues {
            method: Some("fastest".into()),
            ..OptionValues::default()
        };
        assert_eq!(
            values.resolve(AngleUnit::Rad).unwrap_err(),
            Method::parse("fastest").unwrap_err()
        );
        let values = OptionValues {
            path: Some("diagonal".into()),
            ..OptionValues::default()
        };
        assert_eq!(
            values.resolve(AngleUnit::Deg).unwrap_err().location().field,
            "path"
        );
    }

    #[test]
    fn values_not_given_take_the_defaults() {
        assert_eq!(
            OptionValues::default().resolve(AngleUnit::Deg).unwrap(),
            PlanOptions::default()
        );
        let values = OptionValues {
            method: Some("paper".into()),
            path: Some("unconstrained".into()),
            tol: Some(0.5),
            quad_divisions: Some(3),
            search: Some(false),
            torque_rate: Some(250.0),
            time_limit: Some(2.0),
            ..OptionValues::default()
        };
        assert_eq!(
            values.resolve(AngleUnit::Rad).unwrap(),
            PlanOptions::new(Method::Paper, PathMode::Unconstrained)
                .tol(0.5)
                .quad_divisions(3)
                .search(false)
                .torque_rate(250.0)
                .time_limit(Some(2.0))
        );
    }

    #[test]
    fn angle_options_are_read_in_the_tasks_unit() {
        let values = OptionValues {
            theta_div: Some(5.0),
            corridor: Some(vec![vec![[-90.0, 180.0]]]),
            ..OptionValues::default()
        };
        let o = values.resolve(AngleUnit::Deg).unwrap();
        assert!((o.theta_div - 5f64.to_radians()).abs() < 1e-15);
        let c = o.corridor.unwrap();
        assert!((c[0][0][0] + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((c[0][0][1] - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(values.resolve(AngleUnit::Rad).unwrap().theta_div, 5.0);
    }

    #[test]
    fn quad_divisions_out_of_range_name_the_option() {
        for (l, message) in [
            (1, "l must be at least 2, got 1"),
            (-3, "l must be at least 2, got -3"),
            (1i128 << 70, "1180591620717411303424 is too large"),
        ] {
            let values = OptionValues {
                quad_divisions: Some(l),
                ..OptionValues::default()
            };
            let e = values.resolve(AngleUnit::Rad).unwrap_err();
            assert_eq!(e.location().field, "quad_divisions");
            assert_eq!(e.to_string(), format!("quad_divisions: {message}"));
        }
    }

    #[test]
    fn a_batch_of_mixed_units_refuses_angle_options_only() {
        let task = |unit: &str| {
            Task::new(crate::task::TaskSpec {
                angle_unit: unit.into(),
                via_points: vec![vec![0.0], vec![1.0]],
                limits: crate::task::LimitsSpec {
                    velocity: vec![1.0],
                    acceleration: vec![1.0],
                    jerk: vec![1.0],
                    ..Default::default()
                },
                ..Default::default()
            })
            .unwrap()
        };
        let mixed = [task("rad"), task("deg")];
        assert!(OptionValues::default().resolve_for(&mixed).is_ok());
        let angles = OptionValues {
            theta_div: Some(1.0),
            ..OptionValues::default()
        };
        assert_eq!(
            angles.resolve_for(&mixed).unwrap_err().location().field,
            "theta_div"
        );
        let degrees = [task("deg"), task("deg")];
        assert_eq!(
            angles.resolve_for(&degrees).unwrap().theta_div,
            1f64.to_radians()
        );
        assert_eq!(angles.resolve_for(&[]).unwrap().theta_div, 1.0);
    }
}
