//! 05 — A robot from a URDF, with torque limits: the strict planner slows the motion where the
//! inverse dynamics (τ = D(θ)θ̈ + h(θ, θ̇) + c(θ), eq. 52) would exceed them, and the verifier
//! checks the torques along the result.
//!
//! `cargo run --release -p ocqs-core --example 05_urdf_torque`

use ocqs_core::task::LimitsSpec;
use ocqs_core::{plan, Method, PathMode, PlanOptions, Quantity, Robot, Task, TaskSpec};

/// Two links in a vertical plane: joint 1 at the base, joint 2 at the end of a 0.5 m link, both
/// about y; gravity acts along −z.
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0.25 0 0"/><mass value="4.0"/>
      <inertia ixx="0.01" iyy="0.09" izz="0.09" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.2 0 0"/><mass value="2.0"/>
      <inertia ixx="0.005" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="45" velocity="3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <origin xyz="0.5 0 0"/><parent link="upper"/><child link="fore"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="15" velocity="4"/>
  </joint>
</robot>"#;

fn main() -> ocqs_core::Result<()> {
    let robot = Robot::from_urdf_str(ARM, None, None)?;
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
