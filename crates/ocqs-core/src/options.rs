//! What a caller chooses of a plan: the planner ([`Method`]) and its options ([`PlanOptions`]).
//! Below the planners, which all take them; above [`crate::units`].

use crate::error::{Error, Location, Result};
use crate::task::Timing;
use crate::units::PathMode;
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
    /// Parse `"paper"`, `"strict"` or `"lin1983"`; anything else is an [`Error::Task`] on `method`.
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
    /// The name [`Method::parse`] reads.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Strict => "strict",
            Method::Lin1983 => "lin1983",
        }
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
}
