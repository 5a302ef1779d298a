//! # ocqs-core
//!
//! Minimum-time joint trajectories for robot arms through via points, under limits on position,
//! velocity, acceleration, jerk and actuator torque: the OCQS algorithm (Optimum Cubic-Quadratic
//! Splines) of the paper in `shared/paper/ocqs-paper.md`, an independent verifier, proven lower
//! bounds on the time, and a strict planner that honours every limit.
//!
//! One home per paper section:
//!
//! | paper | module |
//! |---|---|
//! | §II, eqs. 1–8 | [`task`] |
//! | §III.1, App. A; App. B; App. C | [`spline`] |
//! | §III.1–III.6 | [`ocqs`] |
//! | §III.7, App. D | [`dynamics`] |
//! | verification, floors | [`mod@verify`], [`bounds`] |

pub mod bounds;
pub mod dynamics;
pub mod error;
pub mod examples;
pub mod lin1983;
pub mod ocqs;
pub mod plan;
pub mod profile;
pub mod retime;
pub mod spline;
pub mod strict;
pub mod task;
pub mod trajectory;
pub mod verify;

pub use bounds::{lower_bound, LowerBound};
pub use dynamics::{Robot, RobotSpec};
pub use error::{Error, Location, Result};
/// The linear-algebra crate of the public API (poses are `nalgebra::Matrix4<f64>`).
pub use nalgebra;
pub use plan::{plan, plan_many, JointRow, Method, PathMode, PlanOptions, PlanResult};
pub use task::{AngleUnit, LimitEntry, Limits, Task, TaskSpec, Timing};
pub use trajectory::{Piecewise, Trajectory};
pub use verify::{verify, Quantity, Verification, VerifyOptions, Violation};
