//! 08 — Your own dynamics model: the verifier and the torque stages see a robot only through the
//! `InverseDynamics` trait, so any model (another library's, a learned one, a closed form) can
//! carry a task's torque limits.
//!
//! Here: a point mass m on a massless rod of length r swinging in a vertical plane, one joint,
//! θ from the downward vertical: τ = m r² θ̈ + m g r sin θ.
//!
//! `cargo run --release -p ocqs-core --example 08_own_dynamics`

use ocqs_core::task::LimitsSpec;
use ocqs_core::{
    plan, InverseDynamics, Method, PathMode, PlanOptions, Quantity, Task, TaskSpec, TorqueEvaluator,
};
use std::any::Any;
use std::sync::Arc;

const G: f64 = 9.81;

#[derive(Debug)]
struct Pendulum {
    mass: f64,
    length: f64,
}

/// Needs no scratch space; the planners make one evaluator per worker thread.
struct PendulumTorques<'a>(&'a Pendulum);

impl TorqueEvaluator for PendulumTorques<'_> {
    fn torques(&mut self, q: &[f64], _qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        let (m, r) = (self.0.mass, self.0.length);
        tau[0] = m * r * r * qdd[0] + m * G * r * q[0].sin();
    }
}

impl InverseDynamics for Pendulum {
    fn n_joints(&self) -> usize {
        1
    }
    fn evaluator(&self) -> Box<dyn TorqueEvaluator + '_> {
        Box::new(PendulumTorques(self))
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

fn main() -> ocqs_core::Result<()> {
    let pendulum = Pendulum {
        mass: 2.0,
        length: 0.5,
    };
    // holding it horizontal takes m g r = 9.81 N·m; the limit leaves 20 % for accelerating
    let limit = 1.2 * pendulum.mass * G * pendulum.length;
    let spec = TaskSpec {
        via_points: vec![vec![0.0], vec![1.5], vec![-0.5], vec![0.0]],
        limits: LimitsSpec {
            velocity: vec![4.0],
            acceleration: vec![20.0],
            jerk: vec![200.0],
            torque: Some(vec![limit]),
            ..LimitsSpec::default()
        },
        ..TaskSpec::default()
    };
    let task = Task::with_model(spec, Some(Arc::new(pendulum)))?;
    let options = PlanOptions::new(Method::Strict, PathMode::Unconstrained);
    let r = plan(&task, &options)?;
    println!(
        "{:.3} s, verified: {}, largest |τ|/limit {:.4}",
        r.duration,
        r.verification.ok,
        r.verification.max_ratio[&Quantity::Torque]
    );
    Ok(())
}
