//! Proven lower bounds on the total time of a task.

use crate::task::Task;

/// Floors on the total time (seconds).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LowerBound {
    /// Exact floor from velocity and acceleration limits alone.
    pub velocity_acceleration: f64,
    /// Floor with jerk limits too.
    pub jerk: f64,
    pub per_joint_velocity_acceleration: Vec<f64>,
    pub per_joint_jerk: Vec<f64>,
}

/// Floors of `task` (placeholder until the bounds land).
pub fn lower_bound(_task: &Task) -> LowerBound {
    LowerBound::default()
}
