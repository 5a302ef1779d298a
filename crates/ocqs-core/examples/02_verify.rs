//! 02 — The independent verifier: it reads nothing but a trajectory and a task, and checks every
//! limit exactly on every piece (torque sampled with refinement around peaks).
//!
//! The paper's own procedure (§III.1–III.6) breaks the limits by construction; the verifier says
//! where. A hand-written trajectory is checked the same way.
//!
//! `cargo run --release -p ocqs-core --example 02_verify`

use ocqs_core::{
    examples, plan, verify, AngleUnit, Method, PathMode, Piecewise, PlanOptions, Quantity, Task,
    TaskSpec, Trajectory, VerifyOptions,
};

fn main() -> ocqs_core::Result<()> {
    // 1. The paper's method on its own case: every result of `plan` comes verified.
    let task = Task::new(examples::puma600_kinematic_spec())?;
    let paper = plan(
        &task,
        &PlanOptions::new(Method::Paper, PathMode::Unconstrained),
    )?;
    println!(
        "paper method: {:.3} s, verified: {}",
        paper.duration, paper.verification.ok
    );
    for (quantity, ratio) in &paper.verification.max_ratio {
        let w = &paper.verification.worst[quantity];
        println!(
            "  {:>12}: worst |value|/limit {ratio:.3e} (joint {}, t = {:.3} s)",
            quantity.as_str(),
            w.joint,
            w.time
        );
    }

    // 2. Any trajectory: one joint from 0 to 1 rad in 2 s along q(t) = (3t² − t³)/4, whose peak
    //    velocity 0.75 rad/s is above the task's 0.5 rad/s.
    let spec = TaskSpec::from_toml_str(
        "via_points = [[0.0], [1.0]]\n[limits]\nvelocity = [0.5]\nacceleration = [2.0]\njerk = [2.0]\n",
    )?;
    let task = Task::new(spec)?;
    let cubic = Piecewise::new(vec![0.0, 2.0], vec![[0.0, 0.0, 0.75, -0.25]])?;
    let traj = Trajectory::new(vec![cubic], vec![vec![0.0], vec![2.0]], AngleUnit::Rad)?;
    let v = verify(&traj, &task, &VerifyOptions::default())?;
    println!("hand-written cubic verified: {}", v.ok);
    for x in &v.violations {
        println!(
            "  {} of joint {} at t = {:.3} s: {:.3} against {:.3}",
            x.quantity.as_str(),
            x.joint,
            x.time,
            x.value,
            x.limit
        );
    }
    assert!(v
        .violations
        .iter()
        .any(|x| x.quantity == Quantity::Velocity));
    Ok(())
}
