//! Manipulator dynamics of paper §III.7 and Appendix D: robots (DH tables, URDF), the recursive
//! Newton–Euler inverse dynamics (the τ = D θ̈ + h + c of eqs. 51–52), kinematics, and the local
//! torque scaling K* of eqs. 53–63.

mod robot;
pub use robot::{Robot, RobotSpec};
