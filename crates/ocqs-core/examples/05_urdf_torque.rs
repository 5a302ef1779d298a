//! 05 — A robot from a URDF, with torque limits: the strict planner slows the motion where the
//! inverse dynamics (τ = D(θ)θ̈ + h(θ, θ̇) + c(θ), eq. 52) would exceed them, and the verifier
//! checks the torques along the result.
//!
//! `cargo run --release -p ocqs-core --example 05_urdf_torque`

use ocqs_core::task::LimitsSpec;
use ocqs_core::{plan, Method, PathMode, PlanOptions, Quantity, Robot, Task, TaskSpec};
use std::path::Path;

fn main() -> ocqs_core::Result<()> {
    // examples/two_link.urdf: two links in a vertical plane, both joints about y, gravity −z
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/two_link.urdf");
    let robot = Robot::from_urdf(&urdf, None, None)?;
    // the URDF's <limit effort> values, N·m
    let efforts: Vec<f64> = robot.limits().iter().filter_map(|l| l.effort).collect();
    let spec = TaskSpec {
        via_points: vec![
            vec![0.0, 0.0],
            vec![-1.2, 1.5],
            vec![0.8, -0.5],
            vec![0.0, 0.0],
        ],
        limits: LimitsSpec {
            velocity: vec![3.0, 4.0],
            acceleration: vec![40.0, 60.0],
            jerk: vec![800.0, 1200.0],
            torque: Some(efforts),
            ..LimitsSpec::default()
        },
        ..TaskSpec::default()
    };
    let kinematic = Task::new(TaskSpec {
        limits: LimitsSpec {
            torque: None,
            ..spec.limits.clone()
        },
        ..spec.clone()
    })?;
    let with_torque = Task::with_robot(spec, Some(robot.clone()))?;
    let options = PlanOptions::new(Method::Strict, PathMode::Unconstrained);
    let fast = plan(&kinematic, &options)?;
    let r = plan(&with_torque, &options)?;
    println!(
        "kinematic limits only: {:.3} s; with torque limits: {:.3} s (verified: {})",
        fast.duration, r.duration, r.verification.ok
    );
    println!(
        "largest |τ|/limit along the result: {:.4}",
        r.verification.max_ratio[&Quantity::Torque]
    );
    // torques at a few instants from the robot's inverse dynamics (N·m, row-major k × N)
    let times: Vec<f64> = (0..5).map(|k| k as f64 * r.duration / 4.0).collect();
    let tau = robot.torques_along(&r.trajectory, &times)?;
    for (t, row) in times.iter().zip(tau.chunks(robot.n_joints())) {
        println!("  t = {t:.3} s: τ = {row:.2?}");
    }
    Ok(())
}
