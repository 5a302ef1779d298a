//! What a caller chooses of a plan: the planner ([`Method`]) and its options ([`PlanOptions`]).
//! Below the planners, which all take them; above [`crate::units`].

use crate::error::{Error, Location, Result};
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

/// Options of [`crate::plan()`]. Angles here are in radians (the engine's unit); the Python layer converts.
#[derive(Debug, Clone, PartialEq)]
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
        Ok(())
    }
}
