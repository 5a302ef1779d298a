//! Robot model (placeholder: the dynamics work replaces the bodies; the signatures are the contract
//! the verifier, the planners and the Python layer code against).

use crate::error::{Error, Location, Result};
use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};
use std::path::Path;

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
}

/// A serial manipulator. All angles in radians, torques in N·m.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    name: String,
    n_joints: usize,
}

impl Robot {
    /// Build the robot a task file's `[robot]` table names.
    pub fn from_spec(spec: &RobotSpec, _base_dir: Option<&Path>) -> Result<Robot> {
        match spec.model.as_deref() {
            Some("puma600") => Ok(Robot::puma600(spec.loaded.unwrap_or(true))),
            other => Err(Error::task(
                Location::field("robot"),
                format!("unknown robot {other:?}"),
            )),
        }
    }
    /// The PUMA 600 of Appendix D.
    pub fn puma600(_loaded: bool) -> Robot {
        Robot {
            name: "puma600".into(),
            n_joints: 6,
        }
    }
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }
    /// τ = D(θ) θ̈ + h(θ, θ̇) + c(θ) (eq. 52) by recursive Newton–Euler.
    pub fn inverse_dynamics(&self, _q: &[f64], _qd: &[f64], _qdd: &[f64]) -> Vec<f64> {
        vec![0.0; self.n_joints]
    }
    /// c(θ) of eq. 52: the torque that holds the arm still against gravity.
    pub fn gravity(&self, q: &[f64]) -> Vec<f64> {
        let z = vec![0.0; self.n_joints];
        self.inverse_dynamics(q, &z, &z)
    }
    /// End-effector pose (metres).
    pub fn fk(&self, _q: &[f64]) -> Matrix4<f64> {
        Matrix4::identity()
    }
}
