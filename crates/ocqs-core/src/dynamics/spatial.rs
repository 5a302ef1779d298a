//! The few pieces of rigid-body algebra the recursions need, written with 3-vectors: a motion is
//! (ω, v) with v the velocity of the frame origin; a force is (n, f) with n the moment about the
//! frame origin. A rigid body is stored by its mass m, first moment h = m·c and rotational inertia
//! about the frame origin I_o = I_c + m(|c|²·1 − c cᵀ), so that no step divides by the mass.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// S(x) = |x|²·1 − x xᵀ = −[x]×²: the parallel-axis term of a unit point mass at x.
#[inline(always)]
pub(crate) fn parallel_axis(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * x.norm_squared() - x * x.transpose()
}

/// A rotation Q with Q·z = axis (axis a unit vector): the joint's motion is then about z.
pub(crate) fn rotation_taking_z_to(axis: &Vector3<f64>) -> Matrix3<f64> {
    let z = Vector3::z();
    match Rotation3::rotation_between(&z, axis) {
        Some(r) => r.into_inner(),
        // rotation_between gives up only for (anti)parallel vectors; z → −z is a half turn about x.
        None if axis.z < 0.0 => {
            Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI).into_inner()
        }
        None => Matrix3::identity(),
    }
}

/// A rigid body's spatial inertia in some frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Body {
    pub m: f64,
    /// First moment m·c.
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin.
    pub io: Matrix3<f64>,
}

impl Body {
    #[cfg(test)]
    pub fn zero() -> Body {
        Body {
            m: 0.0,
            h: Vector3::zeros(),
            io: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass and inertia about the centre of mass (parallel-axis theorem).
    pub fn from_com(m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Body {
        Body {
            m,
            h: c * m,
            io: ic + parallel_axis(c) * m,
        }
    }

    /// Centre of mass and inertia about it (the origin for a massless body).
    pub fn to_com(self) -> (Vector3<f64>, Matrix3<f64>) {
        if self.m > 0.0 {
            let c = self.h / self.m;
            (c, self.io - parallel_axis(&c) * self.m)
        } else {
            (Vector3::zeros(), self.io)
        }
    }

    /// The spatial momentum (n, f) = I·(ω, v): n = I_o ω + h × v, f = m v − h × ω.
    #[inline(always)]
    pub fn apply(&self, w: &Vector3<f64>, v: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        (self.io * w + self.h.cross(v), v * self.m - self.h.cross(w))
    }

    /// The same body expressed in a parent frame in which this frame has axes `r` and origin `p`
    /// (Xᵀ I X): m unchanged, h' = R h + m p, and
    /// I_o' = R I_o Rᵀ + m S(p) + 2 (p·R h) 1 − p (R h)ᵀ − (R h) pᵀ.
    #[inline(always)]
    pub fn to_parent(self, r: &Matrix3<f64>, p: &Vector3<f64>) -> Body {
        let rh = r * self.h;
        let io = r * self.io * r.transpose()
            + parallel_axis(p) * self.m
            + Matrix3::identity() * (2.0 * p.dot(&rh))
            - p * rh.transpose()
            - rh * p.transpose();
        Body {
            m: self.m,
            h: rh + p * self.m,
            io,
        }
    }

    pub fn add(&mut self, other: &Body) {
        self.m += other.m;
        self.h += other.h;
        self.io += other.io;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body given as point masses: its spatial inertia is the plain sum over the points, in any
    /// frame, so moving the cloud and re-summing checks `to_parent` independently.
    fn cloud_body(points: &[(f64, Vector3<f64>)]) -> Body {
        let mut b = Body::zero();
        for (m, x) in points {
            b.add(&Body::from_com(*m, x, &Matrix3::zeros()));
        }
        b
    }

    #[test]
    fn to_parent_agrees_with_moving_the_point_masses() {
        let pts = [
            (1.3, Vector3::new(0.1, -0.2, 0.3)),
            (0.7, Vector3::new(-0.4, 0.05, 0.2)),
            (2.1, Vector3::new(0.0, 0.3, -0.1)),
        ];
        let r = Rotation3::from_euler_angles(0.3, -1.1, 2.0).into_inner();
        let p = Vector3::new(0.5, -0.7, 0.2);
        let moved: Vec<_> = pts.iter().map(|(m, x)| (*m, r * x + p)).collect();
        let a = cloud_body(&pts).to_parent(&r, &p);
        let b = cloud_body(&moved);
        assert!((a.m - b.m).abs() < 1e-14);
        assert!((a.h - b.h).norm() < 1e-14);
        assert!((a.io - b.io).norm() < 1e-13);
        let (c, ic) = b.to_com();
        let back = Body::from_com(b.m, &c, &ic);
        assert!((back.io - b.io).norm() < 1e-13);
    }

    #[test]
    fn z_goes_to_the_axis() {
        for a in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
            Vector3::new(0.0, 1.0, 0.0),
        ] {
            let q = rotation_taking_z_to(&a);
            assert!((q * Vector3::z() - a).norm() < 1e-14);
            assert!((q.transpose() * q - Matrix3::identity()).norm() < 1e-14);
            assert!((q.determinant() - 1.0).abs() < 1e-14);
        }
    }
}
