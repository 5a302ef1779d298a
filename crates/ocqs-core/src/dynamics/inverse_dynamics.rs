//! The adapter from [`Robot`] to the [`InverseDynamics`] trait the verifier and the torque stages
//! see (defined with the task, below them): the recursive Newton–Euler algorithm of
//! [`super::rnea`], one workspace per evaluator.
//!
//! [`TorqueEvaluator::torques`] is the generic link-frame recursion (what the verifier trusts);
//! the planners' scans use the joint-frame recursion of [`super::revolute`] when every joint is
//! revolute (checked against the generic one in the dynamics tests).

use super::rnea::RneaWorkspace;
use super::robot::Robot;
use crate::error::Result;
use crate::task::{InverseDynamics, TorqueEvaluator};
use nalgebra::Vector3;
use std::any::Any;

/// A robot with its own RNEA workspace and its gravity vector, computed once.
struct RobotEvaluator<'a> {
    robot: &'a Robot,
    ws: RneaWorkspace,
    gravity: Vector3<f64>,
}

impl TorqueEvaluator for RobotEvaluator<'_> {
    fn torques(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        self.robot
            .rnea_core(&mut self.ws, q, qd, qdd, &self.gravity, tau)
    }
    fn scan(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) -> Result<()> {
        self.robot
            .inverse_dynamics_scan(&mut self.ws, q, qd, qdd, tau)
    }
    fn scan_pair(
        &mut self,
        q: [&[f64]; 2],
        qd: [&[f64]; 2],
        qdd: [&[f64]; 2],
        tau: [&mut [f64]; 2],
    ) -> Result<()> {
        self.robot
            .inverse_dynamics_scan_pair(&mut self.ws, q, qd, qdd, tau)
    }
}

impl InverseDynamics for Robot {
    fn n_joints(&self) -> usize {
        Robot::n_joints(self)
    }
    fn evaluator(&self) -> Box<dyn TorqueEvaluator + '_> {
        Box::new(RobotEvaluator {
            robot: self,
            ws: RneaWorkspace::new(self),
            gravity: self.gravity_vector(),
        })
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn gravity(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.try_gravity(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Through the trait, the same torques bit for bit as the robot's own methods.
    #[test]
    fn the_trait_gives_the_robot_s_torques() {
        let robot = Robot::puma600(true);
        let model: &dyn InverseDynamics = &robot;
        let q = [0.3, -0.7, 1.1, 0.2, -0.4, 0.9];
        let qd = [0.5, -0.2, 0.1, 1.0, -0.3, 0.7];
        let qdd = [1.0, 2.0, -1.5, 0.4, 0.0, -2.2];
        let mut ev = model.evaluator();
        let mut tau = [0.0; 6];
        ev.torques(&q, &qd, &qdd, &mut tau);
        assert_eq!(tau.to_vec(), robot.inverse_dynamics(&q, &qd, &qdd));
        let mut scan = [0.0; 6];
        ev.scan(&q, &qd, &qdd, &mut scan).unwrap();
        let mut direct = [0.0; 6];
        robot
            .inverse_dynamics_scan_into(&mut RneaWorkspace::new(&robot), &q, &qd, &qdd, &mut direct)
            .unwrap();
        assert_eq!(scan, direct);
        assert_eq!(model.gravity(&q).unwrap(), robot.gravity(&q));
        assert_eq!(model.gravity(&q[..5]).unwrap_err().location().field, "q");
        assert!(model.as_any().downcast_ref::<Robot>() == Some(&robot));
    }
}
