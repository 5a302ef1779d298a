//! The robot as the verifier and the torque stages see it: an inverse-dynamics model,
//! τ = D(θ) θ̈ + h(θ, θ̇) + c(θ) (paper eq. 52), behind a trait.
//!
//! The algorithms that check or scale torques (eq. 8, §III.7) need nothing of a robot but its
//! number of joints and its torques at a state; [`crate::dynamics::Robot`] (DH tables, URDF, the
//! recursive Newton–Euler algorithm) implements this trait beside its own definition, and any
//! other model can be handed to a [`crate::Task`] in its place ([`crate::Task::with_model`]).
//! Defining the interface here, below the verifier, the floors and the planners, keeps every one
//! of them independent of how a robot is modelled.

use crate::error::{Error, Location, Result};
use std::any::Any;
use std::fmt;

/// A manipulator's inverse dynamics (eq. 52) in radians, N·m (N for a prismatic joint).
///
/// Implementations must be deterministic: the same state gives the same torques, bit for bit,
/// whichever evaluator computes them, so that results do not depend on the thread count.
pub trait InverseDynamics: fmt::Debug + Send + Sync {
    /// Number of joints N.
    fn n_joints(&self) -> usize;
    /// A torque evaluator with its own scratch space; the parallel checks make one per worker.
    fn evaluator(&self) -> Box<dyn TorqueEvaluator + '_>;
    /// The model as [`Any`], so that a caller who knows its concrete type can get it back
    /// (`Task::robot` does, for a [`crate::dynamics::Robot`]).
    fn as_any(&self) -> &dyn Any;

    /// c(θ) of eqs. 51–56: the torque that holds the arm still at `q` against gravity.
    /// `Error::task` on `q` when it does not hold N values or one is not finite (naming the joint).
    fn gravity(&self, q: &[f64]) -> Result<Vec<f64>> {
        let n = self.n_joints();
        if q.len() != n {
            return Err(Error::task(
                Location::field("q"),
                format!("needs {n} values (one per joint), got {}", q.len()),
            ));
        }
        if let Some(j) = q.iter().position(|x| !x.is_finite()) {
            return Err(Error::task(
                Location::field("q").joint(j),
                format!("must be finite, got {}", q[j]),
            ));
        }
        let zero = vec![0.0; n];
        let mut tau = vec![0.0; n];
        self.evaluator().torques(q, &zero, &zero, &mut tau);
        Ok(tau)
    }
}

/// Torques at given states, with scratch space held between calls (no allocation per call).
pub trait TorqueEvaluator {
    /// τ at the state (θ, θ̇, θ̈) into `tau`: the reference computation, the one the verifier
    /// trusts. Every slice holds N values (the caller's responsibility); a non-finite input gives
    /// non-finite torques.
    fn torques(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]);

    /// τ for the planners' torque scans: the same torques to rounding, by the fastest computation
    /// the model has (the default is [`TorqueEvaluator::torques`]). `Error::task` naming the
    /// argument whose length is not N.
    fn scan(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) -> Result<()> {
        check_lengths(q.len(), [q, qd, qdd, tau])?;
        self.torques(q, qd, qdd, tau);
        Ok(())
    }

    /// [`TorqueEvaluator::scan`] at two states at once (`[s]`, s = 0, 1); the default is two
    /// calls.
    fn scan_pair(
        &mut self,
        q: [&[f64]; 2],
        qd: [&[f64]; 2],
        qdd: [&[f64]; 2],
        tau: [&mut [f64]; 2],
    ) -> Result<()> {
        let [t0, t1] = tau;
        self.scan(q[0], qd[0], qdd[0], t0)?;
        self.scan(q[1], qd[1], qdd[1], t1)
    }
}

/// The four state slices of one evaluation (`q`, `qd`, `qdd`, `tau`) all hold `n` values;
/// `Error::task` naming the first that does not.
pub(crate) fn check_lengths(n: usize, slices: [&[f64]; 4]) -> Result<()> {
    for (field, v) in ["q", "qd", "qdd", "tau"].into_iter().zip(slices) {
        if v.len() != n {
            return Err(Error::task(
                Location::field(field),
                format!("needs {n} values (one per joint), got {}", v.len()),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mass m on a vertical slide (one prismatic joint, q up): τ = m (q̈ + g), by hand.
    #[derive(Debug)]
    struct Slide {
        mass: f64,
    }
    const G: f64 = 9.81;
    struct SlideEvaluator<'a>(&'a Slide);
    impl TorqueEvaluator for SlideEvaluator<'_> {
        fn torques(&mut self, _q: &[f64], _qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
            tau[0] = self.0.mass * (qdd[0] + G);
        }
    }
    impl InverseDynamics for Slide {
        fn n_joints(&self) -> usize {
            1
        }
        fn evaluator(&self) -> Box<dyn TorqueEvaluator + '_> {
            Box::new(SlideEvaluator(self))
        }
        fn as_any(&self) -> &dyn Any {
            self
        }
    }

    #[test]
    fn the_provided_methods_follow_the_model() {
        let s = Slide { mass: 2.0 };
        assert_eq!(s.gravity(&[0.7]).unwrap(), vec![2.0 * G]);
        let mut ev = s.evaluator();
        let (mut a, mut b) = ([0.0], [0.0]);
        ev.scan_pair(
            [&[0.3], &[-1.2]],
            [&[0.0], &[0.0]],
            [&[4.0], &[0.5]],
            [&mut a, &mut b],
        )
        .unwrap();
        let mut c = [0.0];
        ev.torques(&[-1.2], &[0.0], &[0.5], &mut c);
        assert_eq!(b, c);
        assert_eq!(a, [2.0 * (4.0 + G)]);
        assert!(s.as_any().downcast_ref::<Slide>().is_some());
    }

    #[test]
    fn bad_states_are_errors_naming_them() {
        let s = Slide { mass: 1.0 };
        let at = s.gravity(&[f64::NAN]).unwrap_err().location().clone();
        assert_eq!((at.field.as_str(), at.joint), ("q", Some(0)));
        assert_eq!(s.gravity(&[0.0, 1.0]).unwrap_err().location().field, "q");
        let mut tau = [0.0; 2];
        let e = s
            .evaluator()
            .scan(&[0.0], &[0.0], &[0.0], &mut tau)
            .unwrap_err();
        assert_eq!(e.location().field, "tau");
    }
}
