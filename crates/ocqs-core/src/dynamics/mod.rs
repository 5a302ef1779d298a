//! Manipulator dynamics of paper §III.7 and Appendix D: robots (DH tables, URDF), the recursive
//! Newton–Euler inverse dynamics (the τ = D θ̈ + h + c of eqs. 51–52), the mass matrix D(θ),
//! kinematics (forward, Jacobian, the PUMA's closed-form inverse), and torques along a trajectory.
//! (The local torque scaling K* of eqs. 53–63 sits with the planner that uses it,
//! `ocqs::torque_scaling`.)

mod dh;
mod inverse_dynamics;
mod kinematics;
mod puma_ik;
mod revolute;
mod rnea;
mod robot;
mod spatial;
mod task_robot;
mod torques;
mod urdf;
mod xml_shape;

#[cfg(test)]
mod tests;

pub use dh::{
    puma600_inertia, DhRow, LinkData, PUMA600_COM_CM, PUMA600_DH, PUMA600_GYRATION_CM2,
    PUMA600_MASS, PUMA600_RANGE_DEG,
};
pub use puma_ik::Configuration;
pub use rnea::RneaWorkspace;
pub use robot::{
    resolve_urdf, Joint, JointLimits, JointType, LinkInertia, Robot, RobotSpec, STANDARD_GRAVITY,
    URDF_PATH_VAR,
};
pub use xml_shape::MAX_XML_DEPTH;
