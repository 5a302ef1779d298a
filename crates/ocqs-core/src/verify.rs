//! The independent verifier: what a trajectory honours, checked exactly on every piece.

use crate::error::Result;
use crate::plan::PathMode;
use crate::task::Task;
use crate::trajectory::Trajectory;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a violation is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Position,
    Velocity,
    Acceleration,
    Jerk,
    Torque,
    ViaPoint,
    Boundary,
}

impl Quantity {
    pub const ALL: [Quantity; 7] = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Acceleration,
        Quantity::Jerk,
        Quantity::Torque,
        Quantity::ViaPoint,
        Quantity::Boundary,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Jerk => "jerk",
            Quantity::Torque => "torque",
            Quantity::ViaPoint => "via_point",
            Quantity::Boundary => "boundary",
        }
    }
}

/// One broken limit: values and limits in the task's angle unit (torque in N·m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    pub joint: usize,
    pub quantity: Quantity,
    pub time: f64,
    pub value: f64,
    pub limit: f64,
}

/// Options of [`verify`].
#[derive(Debug, Clone, PartialEq)]
pub struct VerifyOptions {
    pub path: PathMode,
    /// Torque is checked at this rate (Hz) with local refinement around peaks.
    pub torque_rate: f64,
    /// Relative tolerance: a value within `rtol` of its limit counts as on it.
    pub rtol: f64,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        VerifyOptions {
            path: PathMode::Unconstrained,
            torque_rate: 1000.0,
            rtol: 1e-9,
        }
    }
}

/// The verdict.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Verification {
    pub ok: bool,
    pub violations: Vec<Violation>,
    /// max over joints and time of |value| / limit, per quantity checked.
    pub max_ratio: BTreeMap<Quantity, f64>,
}

/// Verify `traj` against `task` (placeholder until the verifier lands).
pub fn verify(_traj: &Trajectory, _task: &Task, _opts: &VerifyOptions) -> Result<Verification> {
    Ok(Verification::default())
}
