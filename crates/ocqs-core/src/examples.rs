//! The paper's case (§V): the PUMA 600 through the 8 via points of Table 1 under the limits of
//! Table 2 and the joint ranges of Appendix D.

use crate::task::{BoundarySpec, LimitsSpec, RobotSpec, TaskSpec};

/// Table 1: joint variables (degrees), one row per via point.
pub const PUMA600_VIA_POINTS_DEG: [[f64; 6]; 8] = [
    [10.0, 15.0, 45.0, 5.0, 10.0, 6.0],
    [60.0, 25.0, 180.0, 20.0, 30.0, 40.0],
    [75.0, 30.0, 200.0, 60.0, -40.0, 80.0],
    [130.0, -45.0, 120.0, 110.0, -60.0, 70.0],
    [110.0, -55.0, 15.0, 20.0, 10.0, -10.0],
    [100.0, -70.0, -10.0, 60.0, 50.0, 10.0],
    [-10.0, -10.0, 100.0, -100.0, -40.0, 30.0],
    [-50.0, 10.0, 50.0, -30.0, 10.0, 20.0],
];
/// Table 2: velocity limits (deg/s).
pub const PUMA600_VELOCITY_DEG: [f64; 6] = [100.0, 95.0, 100.0, 150.0, 130.0, 110.0];
/// Table 2: acceleration limits (deg/s²).
pub const PUMA600_ACCELERATION_DEG: [f64; 6] = [45.0, 40.0, 75.0, 70.0, 90.0, 80.0];
/// Table 2: jerk limits (deg/s³).
pub const PUMA600_JERK_DEG: [f64; 6] = [60.0, 60.0, 55.0, 70.0, 75.0, 70.0];
/// Table 2: torque limits (N·m).
pub const PUMA600_TORQUE: [f64; 6] = [97.6, 186.4, 89.4, 24.2, 20.1, 21.3];
/// Appendix D: θ ranges (degrees).
pub const PUMA600_RANGE_DEG: [[f64; 2]; 6] = [
    [-160.0, 160.0],
    [-225.0, 45.0],
    [-45.0, 225.0],
    [-110.0, 170.0],
    [-100.0, 100.0],
    [-266.0, 266.0],
];

/// The Table 1–2 task in degrees with the loaded PUMA 600 and its torque limits; no intervals
/// (the planner chooses them by global scaling, as the paper did).
pub fn puma600_spec() -> TaskSpec {
    TaskSpec {
        angle_unit: "deg".into(),
        via_points: PUMA600_VIA_POINTS_DEG.iter().map(|r| r.to_vec()).collect(),
        intervals: None,
        limits: LimitsSpec {
            velocity: PUMA600_VELOCITY_DEG.to_vec(),
            acceleration: PUMA600_ACCELERATION_DEG.to_vec(),
            jerk: PUMA600_JERK_DEG.to_vec(),
            position: Some(PUMA600_RANGE_DEG.to_vec()),
            torque: Some(PUMA600_TORQUE.to_vec()),
            ..Default::default()
        },
        boundary: BoundarySpec::default(),
        robot: Some(RobotSpec {
            model: Some("puma600".into()),
            loaded: Some(true),
            ..Default::default()
        }),
        timing: Default::default(),
    }
}

/// As [`puma600_spec`] without robot and torque limits (the kinematic part of the case).
pub fn puma600_kinematic_spec() -> TaskSpec {
    let mut s = puma600_spec();
    s.limits.torque = None;
    s.robot = None;
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::Task;

    #[test]
    fn the_paper_case_validates() {
        let t = Task::new(puma600_spec()).unwrap();
        assert_eq!((t.n_via(), t.n_joints()), (8, 6));
        assert!((t.via_points()[1][2] - 180f64.to_radians()).abs() < 1e-15);
        Task::new(puma600_kinematic_spec()).unwrap();
    }
}
