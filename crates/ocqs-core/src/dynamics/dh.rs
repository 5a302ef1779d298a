//! Robots from a standard Denavit–Hartenberg table, T_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i), and the
//! PUMA 600 of the paper's Appendix D.

use super::puma_ik::PumaGeometry;
use super::robot::{
    Joint, JointLimits, JointType, LinkInertia, Robot, RobotSpec, STANDARD_GRAVITY,
};
use super::spatial::parallel_axis;
use crate::error::{Error, Location, Result};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

/// One row of a standard DH table (radians, metres). For a revolute joint θ_i = q_i + `theta`
/// (`theta` an offset, usually 0) and `d` is fixed; for a prismatic joint d_i = q_i + `d` and
/// `theta` is fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    /// Revolute (θ moves) or prismatic (d moves).
    pub joint_type: JointType,
    /// θ: the joint-angle offset (revolute) or the fixed angle (prismatic), radians.
    pub theta: f64,
    /// d: the fixed offset along z (revolute) or the joint-travel offset (prismatic), metres.
    pub d: f64,
    /// a: the link length along x, metres.
    pub a: f64,
    /// α: the link twist about x, radians.
    pub alpha: f64,
}

impl DhRow {
    /// A revolute row with no offset.
    pub fn revolute(d: f64, a: f64, alpha: f64) -> DhRow {
        DhRow {
            joint_type: JointType::Revolute,
            theta: 0.0,
            d,
            a,
            alpha,
        }
    }
}

fn rz(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t),
    )
}

/// Tz(d)·Tx(a)·Rx(α).
fn tz_tx_rx(d: f64, a: f64, alpha: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(a, 0.0, d),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
    )
}

impl Robot {
    /// A robot from a standard DH table: one row, mass (kg), centre of mass (m, link frame i) and
    /// inertia about the centre of mass (kg·m², link-frame axes) per joint. Link frame i is DH
    /// frame i; the tip is frame N; gravity 9.81 m/s² along −z₀; no joint limits (see
    /// [`Robot::with_limits`], [`Robot::with_gravity`], [`Robot::with_name`]).
    ///
    /// A table of the PUMA kind (α = −90°, 0, 90°, −90°, 90°, 0; a₁ = a₄ = a₅ = a₆ = 0;
    /// d₃ = d₅ = 0; no offsets) gets the closed-form [`Robot::ik`].
    pub fn from_dh(
        rows: &[DhRow],
        masses: &[f64],
        coms: &[[f64; 3]],
        inertias: &[[[f64; 3]; 3]],
    ) -> Result<Robot> {
        let n = rows.len();
        for (field, len) in [
            ("masses", masses.len()),
            ("coms", coms.len()),
            ("inertias", inertias.len()),
        ] {
            if len != n {
                return Err(Error::task(
                    Location::field(field),
                    format!("needs one entry per DH row ({n}), got {len}"),
                ));
            }
        }
        let mut joints = Vec::with_capacity(n);
        let mut links = Vec::with_capacity(n);
        for (i, row) in rows.iter().enumerate() {
            if ![row.theta, row.d, row.a, row.alpha]
                .iter()
                .all(|x| x.is_finite())
            {
                return Err(Error::task(
                    Location::field("dh").joint(i),
                    "θ, d, a, α must be finite",
                ));
            }
            // Rz(q + θ₀) = Rz(q)·Rz(θ₀) for a revolute joint; Tz(q + d₀) = Tz(q)·Tz(d₀) for a
            // prismatic one, which sits after the fixed Rz(θ).
            let (before, after) = match row.joint_type {
                JointType::Revolute => (
                    Isometry3::identity(),
                    rz(row.theta) * tz_tx_rx(row.d, row.a, row.alpha),
                ),
                JointType::Prismatic => (rz(row.theta), tz_tx_rx(row.d, row.a, row.alpha)),
            };
            joints.push(Joint {
                name: format!("joint{}", i + 1),
                joint_type: row.joint_type,
                before,
                axis: Vector3::z(),
                after,
                limits: JointLimits::default(),
            });
            links.push(LinkInertia {
                name: format!("link{}", i + 1),
                mass: masses[i],
                com: Vector3::from(coms[i]),
                inertia: Matrix3::from_fn(|r, c| inertias[i][r][c]),
            });
        }
        let mut robot = Robot::new(
            "dh",
            joints,
            links,
            Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            Isometry3::identity(),
        )?;
        robot.puma = PumaGeometry::detect(rows);
        Ok(robot)
    }

    /// The PUMA 600 of Appendix D (standard DH, θ_i the joint variable itself: the φ column is
    /// the pictured pose, not an offset), with the loaded link 6 when `loaded`, the θ ranges as
    /// position limits and gravity 9.81 m/s² along −z₀.
    pub fn puma600(loaded: bool) -> Robot {
        let rows: Vec<DhRow> = PUMA600_DH
            .iter()
            .map(|&[alpha, a, d]| DhRow::revolute(d * 1e-3, a * 1e-3, alpha.to_radians()))
            .collect();
        let (masses, coms, inertias) = puma600_inertia(loaded);
        let limits = PUMA600_RANGE_DEG
            .iter()
            .map(|&[lo, hi]| JointLimits {
                position: Some([lo.to_radians(), hi.to_radians()]),
                velocity: None,
                effort: None,
            })
            .collect();
        // Constant data, checked by the tests: it cannot fail.
        Robot::from_dh(&rows, &masses, &coms, &inertias)
            .and_then(|r| r.with_limits(limits))
            .map(|r| r.with_name(if loaded { "puma600_loaded" } else { "puma600" }))
            .map(|r| {
                r.with_origin(RobotSpec {
                    model: Some("puma600".into()),
                    loaded: Some(loaded),
                    ..RobotSpec::default()
                })
            })
            .expect("the Appendix D data form a valid robot")
    }
}

/// Appendix D, DH columns per joint: α_i (degrees), a_i (mm), d_i (mm).
pub const PUMA600_DH: [[f64; 3]; 6] = [
    [-90.0, 0.0, 0.0],
    [0.0, 431.8, 149.09],
    [90.0, -20.32, 0.0],
    [-90.0, 0.0, 433.07],
    [90.0, 0.0, 0.0],
    [0.0, 0.0, 56.25],
];
/// Appendix D: θ ranges (degrees).
pub const PUMA600_RANGE_DEG: [[f64; 2]; 6] = [
    [-160.0, 160.0],
    [-225.0, 45.0],
    [-45.0, 225.0],
    [-110.0, 170.0],
    [-100.0, 100.0],
    [-266.0, 266.0],
];
/// Appendix D: link masses (kg), links 1–6, then the loaded link 6.
pub const PUMA600_MASS: [f64; 7] = [2.27, 15.91, 6.82, 3.18, 0.91, 0.45, 2.75];
/// Appendix D: centres of mass (cm) in the link frame, links 1–6, then the loaded link 6.
pub const PUMA600_COM_CM: [[f64; 3]; 7] = [
    [0.0, 0.0, 7.3],
    [-43.18, 0.0, 0.0],
    [0.0, 0.0, 10.0],
    [0.0, 10.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, 3.0],
    [0.0, 0.0, 8.018],
];
/// Appendix D: "radii of gyration" (cm²): squared radii k², about the link-frame axes through the
/// link-frame origin (Paul's pseudo-inertia convention), links 1–6, then the loaded link 6.
pub const PUMA600_GYRATION_CM2: [[f64; 3]; 7] = [
    [84.58, 170.9, 117.6],
    [62.85, 2323.0, 2369.0],
    [132.6, 416.7, 329.2],
    [106.3, 3.145, 103.1],
    [33.97, 33.97, 4.396],
    [120.1, 120.1, 6.667],
    [92.40, 92.40, 6.109],
];

/// Per-link masses (kg), centres of mass (m) and inertias about the centre of mass (kg·m²), as
/// [`Robot::from_dh`] takes them.
pub type LinkData = (Vec<f64>, Vec<[f64; 3]>, Vec<[[f64; 3]; 3]>);

/// Masses, centres of mass (m) and inertias about the centre of mass (kg·m²) of the six links:
/// I_origin = m·diag(k²) (already carrying the parallel-axis term), so
/// I_com = I_origin − m(|c|²·1 − c cᵀ).
pub fn puma600_inertia(loaded: bool) -> LinkData {
    let pick: [usize; 6] = [0, 1, 2, 3, 4, if loaded { 6 } else { 5 }];
    let mut masses = Vec::new();
    let mut coms = Vec::new();
    let mut inertias = Vec::new();
    for &k in &pick {
        let m = PUMA600_MASS[k];
        let c = Vector3::from(PUMA600_COM_CM[k]) * 1e-2;
        let g = Vector3::from(PUMA600_GYRATION_CM2[k]) * 1e-4;
        let i_origin = Matrix3::from_diagonal(&(g * m));
        let i_com = i_origin - parallel_axis(&c) * m;
        masses.push(m);
        coms.push([c.x, c.y, c.z]);
        inertias.push([
            [i_com[(0, 0)], i_com[(0, 1)], i_com[(0, 2)]],
            [i_com[(1, 0)], i_com[(1, 1)], i_com[(1, 2)]],
            [i_com[(2, 0)], i_com[(2, 1)], i_com[(2, 2)]],
        ]);
    }
    (masses, coms, inertias)
}

impl PumaGeometry {
    /// The closed-form geometry of a DH table of the PUMA kind, if `rows` is one.
    pub(crate) fn detect(rows: &[DhRow]) -> Option<PumaGeometry> {
        const ALPHA: [f64; 6] = [-FRAC_PI_2, 0.0, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.0];
        let tol = 1e-12;
        if rows.len() != 6 {
            return None;
        }
        let ok = rows.iter().zip(ALPHA).all(|(r, al)| {
            r.joint_type == JointType::Revolute && r.theta == 0.0 && (r.alpha - al).abs() < tol
        }) && [0usize, 3, 4, 5].iter().all(|&i| rows[i].a == 0.0)
            && rows[2].d == 0.0
            && rows[4].d == 0.0
            && rows[1].a != 0.0
            && (rows[2].a != 0.0 || rows[3].d != 0.0);
        ok.then(|| PumaGeometry {
            d1: rows[0].d,
            a2: rows[1].a,
            d2: rows[1].d,
            a3: rows[2].a,
            d4: rows[3].d,
            d6: rows[5].d,
        })
    }
}
