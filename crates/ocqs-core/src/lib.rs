//! # ocqs-core
//!
//! Minimum-time joint trajectories for robot arms through via points, under limits on position,
//! velocity, acceleration, jerk and actuator torque: the OCQS algorithm (Optimum Cubic-Quadratic
//! Splines) of the paper "An Optimum Trajectory Planner for Robot Manipulators in Joint-Space and
//! under Physical Constraints", an independent verifier, proven lower bounds on the time, and a
//! strict planner that honours every limit.
//!
//! One home per paper section:
//!
//! | paper | module |
//! |---|---|
//! | §II, eqs. 1–8 | [`task`] |
//! | §III.1, App. A; App. B; App. C | [`spline`] |
//! | §III.1–III.7 | [`ocqs`] |
//! | eq. 52, App. D | [`dynamics`] |
//! | verification, floors | [`mod@verify`], [`bounds`] |
//!
//! ## Layers
//!
//! Imports point down only (the test `tests/layers.rs` fails on an upward import or a cycle):
//!
//! | layer | modules | what |
//! |---|---|---|
//! | 0 | [`error`] | the error type |
//! | 1 | [`units`] | [`AngleUnit`], [`PathMode`] |
//! | 2 | [`profile`], [`spline`], [`trajectory`] | curves: jerk-limited runs, splines, piecewise cubics |
//! | 3 | [`task`], [`options`], [`report`] | the planning problem (and the robot as an [`task::InverseDynamics`] trait), the options, the planners' reports |
//! | 4 | [`dynamics`], [`mod@verify`], [`bounds`], [`examples`] | the robot model (implements the trait, builds a task's robot), the verifier, the floors, the paper's tasks |
//! | 5 | [`lin1983`], [`ocqs`], [`strict`] | the planners |
//! | 6 | [`mod@plan`] | dispatch and verification of every result |
//! | 7 | this façade | re-exports |

// layer 0
pub mod error;
// layer 1
pub mod units;
// layer 2
pub mod profile;
pub mod spline;
pub mod trajectory;
// layer 3
pub mod options;
pub mod report;
pub mod task;
// layer 4
pub mod bounds;
pub mod dynamics;
pub mod examples;
pub mod verify;
// layer 5
pub mod lin1983;
pub mod ocqs;
pub mod strict;
// layer 6
pub mod plan;

pub use bounds::{lower_bound, LowerBound};
pub use dynamics::{Robot, RobotSpec};
pub use error::{Error, Location, Result};
/// The linear-algebra crate of the public API (poses are `nalgebra::Matrix4<f64>`).
pub use nalgebra;
pub use options::{Method, PlanOptions};
pub use plan::{plan, plan_many, PlanResult};
pub use report::{JointRow, MethodOutput, SearchRecord};
pub use task::{InverseDynamics, Limits, Task, TaskSpec, TorqueEvaluator};
pub use trajectory::{Piecewise, Trajectory};
pub use units::{AngleUnit, PathMode};
pub use verify::{verify, Quantity, Verification, VerifyOptions, Violation};
