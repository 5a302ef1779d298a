//! # ocqs-core
//!
//! Minimum-time joint trajectories for robot arms through via points, under limits on position,
//! velocity, acceleration, jerk and actuator torque: the OCQS algorithm (Optimum Cubic-Quadratic
//! Splines) of the paper "An Optimum Trajectory Planner for Robot Manipulators in Joint-Space and
//! under Physical Constraints", an independent verifier, proven lower bounds on the time, and a
//! strict planner that honours every limit. Pure Rust; the Python package `ocqs` is built on it.
//!
//! ```
//! use ocqs_core::{examples, lower_bound, plan, verify, Method, PathMode, PlanOptions, Task};
//!
//! // The paper's PUMA 600 case: eight via points, six joints, Table 2's limits incl. torque.
//! let task = Task::new(examples::puma600_spec())?;
//! let options = PlanOptions::new(Method::Strict, PathMode::Unconstrained);
//! let result = plan(&task, &options)?;
//! assert!(result.verification.ok); // every limit honoured, torque included
//!
//! // A proven floor: no trajectory through these via points is faster.
//! let bounds = lower_bound(&task);
//! assert!(result.duration >= bounds.floor(PathMode::Unconstrained));
//! let gap = bounds.gap(result.duration, PathMode::Unconstrained);
//! println!("{:.3} s, {gap:.3} % above the floor", result.duration);
//!
//! // The verifier reads nothing but a trajectory and a task: it checks any trajectory.
//! let check = verify(&result.trajectory, &task, &Default::default())?;
//! assert_eq!(check.ok, result.verification.ok);
//! # Ok::<(), ocqs_core::Error>(())
//! ```
//!
//! More in `crates/ocqs-core/examples/` (`01_plan.rs`, `02_verify.rs`, ...: `cargo run --example
//! 01_plan`).
//!
//! ## The façade
//!
//! - Plan: [`plan()`], [`plan_many`] with [`PlanOptions`] ([`Method`], [`PathMode`], [`Timing`]:
//!   a duration, via instants, a control cycle, limit scaling), returning a [`PlanResult`] that
//!   is always verified.
//! - Check: [`verify()`] ([`VerifyOptions`], [`Verification`], [`Violation`]) and [`lower_bound`]
//!   ([`LowerBound`]).
//! - The problem: [`TaskSpec`] (the task-file schema) and [`Task`] (validated, SI units, its
//!   [`Limits`] symmetric or per direction, [`LimitEntry`]), with a [`Robot`] or any
//!   [`InverseDynamics`] model for torque limits.
//! - The result: [`Trajectory`], one [`Piecewise`] cubic per joint.
//! - Errors: [`Error`] with a [`Location`] (field, joint, via point).
//!
//! Namespaces for the rest: [`task`], [`trajectory`], [`mod@verify`], [`dynamics`] (the robot
//! model: DH, URDF, inverse dynamics, kinematics), [`spline`] (the paper's splines), [`examples`]
//! (the paper's tasks). The planners' stages are private modules, one home per paper section:
//!
//! | paper | module |
//! |---|---|
//! | §II, eqs. 1–8 | [`task`] |
//! | §III.1, App. A; App. B; App. C | [`spline`] |
//! | §III.1–III.7 | `ocqs` (one file per stage) |
//! | eq. 52, App. D | [`dynamics`] |
//! | verification, floors | [`mod@verify`], `bounds` |
//! | every limit honoured | `strict` |
//! | Lin, Chang & Luh (1983) | `lin1983` |
//!
//! ## Layers
//!
//! Imports point down only (the test `tests/layers.rs` fails on an upward import or a cycle;
//! `docs/layers.md`):
//!
//! | layer | modules | what |
//! |---|---|---|
//! | 0 | `error`, [`interrupt`], [`budget`], `numeric` | the error type, the stop request, the memory budget, the numerical helpers (roots, 1-D search, named tolerances) |
//! | 1 | `units` | [`AngleUnit`], [`PathMode`] |
//! | 2 | `profile`, [`spline`], [`trajectory`] | curves: jerk-limited runs, splines, piecewise cubics |
//! | 3 | [`task`], `options`, `report` | the problem (and the robot as the [`InverseDynamics`] trait), the options, the planners' reports |
//! | 4 | [`dynamics`], [`mod@verify`], `bounds`, [`examples`] | the robot model (implements the trait, builds a task's robot), the verifier, the floors, the paper's tasks |
//! | 5 | `lin1983`, `ocqs`, `strict` | the planners |
//! | 6 | [`mod@plan`], `retime` | dispatch, the timing options (stretch to a duration, via instants, the control cycle; calls the planners), and the verification of every result |
//! | 7 | this façade | re-exports |

#![warn(missing_docs)]

// layer 0
pub mod budget;
pub(crate) mod error;
pub mod interrupt;
pub(crate) mod numeric;
// layer 1
pub(crate) mod units;
// layer 2
pub(crate) mod profile;
pub mod spline;
pub mod trajectory;
// layer 3
pub(crate) mod options;
pub(crate) mod report;
pub mod task;
// layer 4
pub(crate) mod bounds;
pub mod dynamics;
pub mod examples;
pub mod verify;
// layer 5
pub(crate) mod lin1983;
pub(crate) mod ocqs;
pub(crate) mod strict;
// layer 6
pub mod plan;
pub(crate) mod retime;

pub use bounds::{lower_bound, LowerBound};
pub use dynamics::{Robot, RobotSpec};
pub use error::{Error, Location, Result};
/// What the measurement harnesses (`examples/bench_*.rs`, `benches/`) time on its own: not part
/// of the API, and may change without notice.
#[doc(hidden)]
pub mod internals {
    pub use crate::lin1983::plan_lin1983;
    pub use crate::report::MethodOutput;
    pub use crate::strict::boundary::{obstruction, obstructions, Obstruction};
    pub use crate::strict::check as strict_check;
    pub use crate::strict::constrained::plan as plan_constrained_portfolio;
    /// The members of the constrained portfolio alone (`examples/exp_*.rs`).
    pub use crate::strict::constrained::{
        plan_lp as plan_lp_design, plan_profiles as plan_profile_design, plan_stop_and_go,
        plan_with as plan_constrained_portfolio_with, via_intervals, LpOptions,
    };
    /// The interior point's Newton systems (`examples/bench_kkt_faer.rs`).
    pub use crate::strict::nlp::{capture_newton_systems, BlockSolver, KktSystem, NewtonSystem};
    pub use crate::strict::nlp::{
        plan_nlp, plan_nlp_torque, plan_nlp_torque_unconstrained, NlpOptions,
    };
    pub use crate::strict::plan_strict;
    pub use crate::strict::polish::exact_continuity;
    pub use crate::strict::torque::uniform_slowdown as torque_uniform_slowdown;
    pub use crate::strict::unconstrained::plan as plan_unconstrained;
}
/// The linear-algebra crate of the public API (poses are `nalgebra::Matrix4<f64>`).
pub use nalgebra;
pub use options::{Method, OptionValues, PlanOptions, DEFAULT_TORQUE_RATE};
pub use plan::{plan, plan_many, PlanResult};
/// Check that the README's Rust snippet compiles and runs (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeSnippets;
pub use report::{JointRow, SearchRecord};
pub use task::{InverseDynamics, LimitEntry, Limits, Task, TaskSpec, Timing, TorqueEvaluator};
pub use trajectory::{Piecewise, Trajectory};
pub use units::{AngleUnit, PathMode};
pub use verify::{verify, Quantity, Verification, VerifyOptions, Violation};
