//! Forward kinematics and the geometric Jacobian of the tip frame.

use super::robot::Robot;
use crate::error::Result;
use nalgebra::{Matrix3, Matrix4, Vector3};

/// A rigid transform as (R, p): R the frame's axes and p its origin, in the reference frame.
pub(crate) type Frame = (Matrix3<f64>, Vector3<f64>);

pub(crate) fn homogeneous(f: &Frame) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&f.0);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&f.1);
    m
}

impl Robot {
    /// ⁰T_i for every link i (base frame), no checks.
    pub(crate) fn frames(&self, q: &[f64]) -> Vec<Frame> {
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        self.kin
            .iter()
            .zip(q)
            .map(|(k, &qi)| {
                let (ri, pi) = k.transform(qi);
                p += r * pi;
                r *= ri;
                (r, p)
            })
            .collect()
    }

    /// The tip frame from the last link frame.
    pub(crate) fn tip_frame(&self, last: &Frame) -> Frame {
        let t = self.tip();
        let rt = t.rotation.to_rotation_matrix().into_inner();
        (last.0 * rt, last.1 + last.0 * t.translation.vector)
    }

    /// Pose of every link frame in the base frame, ⁰T_1 … ⁰T_N (4 × 4 homogeneous, metres).
    pub fn try_link_frames(&self, q: &[f64]) -> Result<Vec<Matrix4<f64>>> {
        self.check_vector("q", q)?;
        Ok(self.frames(q).iter().map(homogeneous).collect())
    }

    /// End-effector pose ⁰T_N · tip (metres); `Error::task` on `q` of the wrong length or with
    /// non-finite values.
    pub fn try_fk(&self, q: &[f64]) -> Result<Matrix4<f64>> {
        self.check_vector("q", q)?;
        let frames = self.frames(q);
        Ok(homogeneous(&self.tip_frame(&frames[frames.len() - 1])))
    }

    /// Geometric Jacobian of the tip frame in the base frame, row-major 6 × N: rows 0–2 the
    /// velocity of the tip origin, rows 3–5 the angular velocity, per unit joint rate.
    pub fn try_jacobian(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.check_vector("q", q)?;
        Ok(self.jacobian_unchecked(q))
    }

    pub(crate) fn jacobian_unchecked(&self, q: &[f64]) -> Vec<f64> {
        let n = self.n_joints();
        let frames = self.frames(q);
        let tip = self.tip_frame(&frames[n - 1]);
        let mut jac = vec![0.0; 6 * n];
        for (i, (k, (r, p))) in self.kin.iter().zip(&frames).enumerate() {
            // S_i in the base frame: angular part R s_w, linear part the velocity of the base
            // origin-coincident point, moved to the tip: v_tip = R s_v + ω × (p_tip − p_i).
            let w = r * k.s_w;
            let v = r * k.s_v + w.cross(&(tip.1 - p));
            for row in 0..3 {
                jac[row * n + i] = v[row];
                jac[(row + 3) * n + i] = w[row];
            }
        }
        jac
    }
}
