//! Torques along a planned trajectory: eq. 52 evaluated at many instants, for the verifier and the
//! planners' torque checks (§III.7).

use super::robot::{JointType, Robot};
use crate::error::{Error, Location, Result};
use crate::trajectory::Trajectory;

impl Robot {
    /// τ(t) = D θ̈ + h + c (eq. 52) at each of `times` along `trajectory`, row-major k × N (N·m;
    /// N for a prismatic joint). The trajectory's angles are read in its own unit and converted to
    /// radians (revolute joints only: a prismatic joint's values are metres in either unit).
    ///
    /// Errors: `Error::task` on `trajectory` when its joint count differs from the robot's, on `t`
    /// for a time outside [0, duration], and on `q`/`qd`/`qdd` if the trajectory is not finite.
    pub fn torques_along(&self, trajectory: &Trajectory, times: &[f64]) -> Result<Vec<f64>> {
        let n = self.n_joints();
        if trajectory.n_joints() != n {
            return Err(Error::task(
                Location::field("trajectory"),
                format!(
                    "has {} joints but robot {:?} has {n}",
                    trajectory.n_joints(),
                    self.name()
                ),
            ));
        }
        let mut q = trajectory.eval_many(times, 0)?;
        let mut qd = trajectory.eval_many(times, 1)?;
        let mut qdd = trajectory.eval_many(times, 2)?;
        let k = trajectory.angle_unit().to_rad();
        if k != 1.0 {
            for (j, jt) in self.joints().iter().enumerate() {
                if jt.joint_type == JointType::Revolute {
                    for a in [&mut q, &mut qd, &mut qdd] {
                        for row in a.chunks_exact_mut(n) {
                            row[j] *= k;
                        }
                    }
                }
            }
        }
        self.inverse_dynamics_many(&q, &qd, &qdd)
    }

    /// Sample times at `rate` Hz over the trajectory (end included) and the torques there:
    /// `(t, τ)` with τ row-major k × N. Errors as [`Robot::torques_along`] and on `rate`.
    pub fn torques_sampled(
        &self,
        trajectory: &Trajectory,
        rate: f64,
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let t = trajectory.sample_times(rate)?;
        let tau = self.torques_along(trajectory, &t)?;
        Ok((t, tau))
    }
}
