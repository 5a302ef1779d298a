//! 07 — Via points from end-effector poses H(t_i) (eq. 3): the PUMA's closed-form inverse
//! kinematics, one branch (arm, elbow, wrist) kept along the sequence.
//!
//! `cargo run --release -p ocqs-core --example 07_from_poses`

use ocqs_core::task::LimitsSpec;
use ocqs_core::{plan, Method, PathMode, PlanOptions, Robot, Task, TaskSpec};

fn main() -> ocqs_core::Result<()> {
    let robot = Robot::puma600(true);
    // poses along a joint path inside one configuration (in practice: from a CAD or a camera)
    let q0 = [0.3, -0.8, 0.9, 0.4, 0.7, 0.2];
    let step = [1.0, 0.5, -0.4, 0.8, 0.3, -1.0];
    let poses: Vec<_> = (0..6)
        .map(|k| {
            let q: Vec<f64> = (0..6).map(|j| q0[j] + 0.15 * k as f64 * step[j]).collect();
            robot.fk(&q)
        })
        .collect();
    let conf = robot.configuration_of(&q0)?;
    let via = robot.ik_sequence(&poses, Some(conf), None)?;
    println!("configuration kept: {conf:?}");
    let spec = TaskSpec {
        via_points: via,
        limits: LimitsSpec {
            velocity: vec![1.7, 1.6, 1.7, 2.6, 2.2, 1.9],
            acceleration: vec![0.8, 0.7, 1.3, 1.2, 1.5, 1.4],
            jerk: vec![1.0, 1.0, 1.0, 1.2, 1.3, 1.2],
            ..LimitsSpec::default()
        },
        ..TaskSpec::default()
    };
    let task = Task::with_robot(spec, Some(robot))?;
    let options = PlanOptions::new(Method::Strict, PathMode::Constrained);
    let r = plan(&task, &options)?;
    println!(
        "{:.3} s through {} poses, verified: {}",
        r.duration,
        poses.len(),
        r.verification.ok
    );
    Ok(())
}
