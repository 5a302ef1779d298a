//! Units and modes every layer shares: the unit of joint angles at the engine's edge
//! ([`AngleUnit`]) and how the joints are tied together in time ([`PathMode`], paper §III.4).
//! Only [`crate::error`] lies below.

use crate::error::{Error, Location, Result};
use serde::{Deserialize, Serialize};

/// Unit of joint angles (and of their derivatives per second^k) at the edge of the engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    /// Radians (the engine's own unit).
    #[default]
    Rad,
    /// Degrees.
    Deg,
}

impl AngleUnit {
    /// Parse `"rad"` or `"deg"`; anything else is a [`Error::Task`] on `angle_unit`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "rad" => Ok(AngleUnit::Rad),
            "deg" => Ok(AngleUnit::Deg),
            other => Err(Error::task(
                Location::field("angle_unit"),
                format!("unknown angle unit {other:?}; expected \"rad\" or \"deg\""),
            )),
        }
    }
    /// The name [`AngleUnit::parse`] reads.
    pub fn as_str(self) -> &'static str {
        match self {
            AngleUnit::Rad => "rad",
            AngleUnit::Deg => "deg",
        }
    }
    /// Multiply a value in this unit by this to get radians.
    pub fn to_rad(self) -> f64 {
        match self {
            AngleUnit::Rad => 1.0,
            AngleUnit::Deg => std::f64::consts::PI / 180.0,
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
    /// Every path mode's name, as [`PathMode::parse`] reads them (the one list: the Python
    /// package and the command line read it from here).
    pub const NAMES: [&'static str; 2] = ["constrained", "unconstrained"];

    /// Parse `"constrained"` or `"unconstrained"`; anything else is an [`Error::Task`] on `path`
    /// listing [`PathMode::NAMES`].
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "constrained" => Ok(PathMode::Constrained),
            "unconstrained" => Ok(PathMode::Unconstrained),
            other => Err(Error::task(
                Location::field("path"),
                format!(
                    "unknown path mode '{other}'; expected one of {}",
                    PathMode::NAMES.join(", ")
                ),
            )),
        }
    }
    /// The name [`PathMode::parse`] reads.
    pub fn as_str(self) -> &'static str {
        match self {
            PathMode::Constrained => "constrained",
            PathMode::Unconstrained => "unconstrained",
        }
    }
}
