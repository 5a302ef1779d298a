//! Closed-form inverse kinematics of the PUMA-type arm of Appendix D, derived for its DH table
//! (α = −90°, 0, 90°, −90°, 90°, 0; a₂ = 431.8 mm, d₂ = 149.09 mm, a₃ = −20.32 mm, d₄ = 433.07 mm,
//! d₆ = 56.25 mm), valid for any d₁ and any values of those five lengths.
//!
//! Derivation (cᵢ = cos θᵢ, c₂₃ = cos(θ₂+θ₃), …). Frames 4 and 5 share their origin, the wrist
//! centre p_w = p − d₆·a (a the approach, third column of R). Its position is
//!
//! ```text
//! p_w = ( c₁x₁ − s₁d₂,  s₁x₁ + c₁d₂,  d₁ − y₁ ),
//! x₁ = a₂c₂ + a₃c₂₃ + d₄s₂₃,   y₁ = a₂s₂ + a₃s₂₃ − d₄c₂₃ ,
//! ```
//!
//! so x₁ = ±√(p_x² + p_y² − d₂²) (the arm sign), θ₁ = atan2(p_y, p_x) − atan2(d₂, x₁);
//! x₁² + y₁² = a₂² + a₃² + d₄² + 2a₂(a₃c₃ + d₄s₃) gives θ₃ = β ∓ acos(K/L₃) with L₃ = √(a₃² + d₄²),
//! β = atan2(d₄, a₃) (the elbow sign); then (x₁, y₁) = Rot(θ₂)·(a₂ + a₃c₃ + d₄s₃, a₃s₃ − d₄c₃)
//! gives θ₂. The wrist: ³R₆ = Rz(θ₄)Rx(−90°)Rz(θ₅)Rx(90°)Rz(θ₆) has third column
//! (c₄s₅, s₄s₅, c₅), so θ₅ = atan2(±√(r₁₃² + r₂₃²), r₃₃) (the wrist sign),
//! θ₄ = atan2(±r₂₃, ±r₁₃), and θ₆ is the angle of the rotation left, ⁵R₆ = Rz(θ₆).

use super::robot::Robot;
use crate::error::{Error, Location, Result};
use nalgebra::{Matrix3, Matrix4, SMatrix, SVector, Vector3};
use std::f64::consts::PI;

/// The lengths the closed form uses (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PumaGeometry {
    pub d1: f64,
    pub a2: f64,
    pub d2: f64,
    pub a3: f64,
    pub d4: f64,
    pub d6: f64,
}

/// The three branch signs of a PUMA solution (each +1 or −1; 0 on the singular boundary):
/// `arm` = sign of x₁ = a₂c₂ + a₃c₂₃ + d₄s₂₃ (the wrist centre's signed distance from the joint-1
/// axis in the arm plane), `elbow` = sign of d₄c₃ − a₃s₃ (= sign of sin(β − θ₃)), `wrist` = sign
/// of sin θ₅. A motion that keeps all three keeps one closed-form branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Configuration {
    /// Sign of x₁ (left/right arm).
    pub arm: i8,
    /// Sign of d₄c₃ − a₃s₃ (elbow up/down).
    pub elbow: i8,
    /// Sign of sin θ₅ (wrist flip).
    pub wrist: i8,
}

fn sign(x: f64, scale: f64) -> i8 {
    if x.abs() <= 1e-12 * scale {
        0
    } else if x > 0.0 {
        1
    } else {
        -1
    }
}

/// θ wrapped to (−π, π].
fn wrap(t: f64) -> f64 {
    let w = (t + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// How close two joint vectors are as angles (largest difference modulo 2π).
fn angle_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrap(x - y).abs())
        .fold(0.0, f64::max)
}

/// Orientation and position error of `q` against the target (R, p): 6-vector (Δp, Δφ), Δφ the
/// small-rotation vector ½ Σ_k r_k × r*_k.
fn pose_error(robot: &Robot, q: &[f64], r: &Matrix3<f64>, p: &Vector3<f64>) -> SVector<f64, 6> {
    let frames = robot.frames(q);
    let (rq, pq) = robot.tip_frame(&frames[frames.len() - 1]);
    let dp = p - pq;
    let mut dphi = Vector3::zeros();
    for k in 0..3 {
        dphi += rq.column(k).cross(&r.column(k));
    }
    dphi *= 0.5;
    SVector::<f64, 6>::from_iterator(dp.iter().chain(dphi.iter()).copied())
}

/// Tolerances on the pose given to [`Robot::ik`].
const POSE_TOL: f64 = 1e-6;

impl Robot {
    fn puma_geometry(&self) -> Result<PumaGeometry> {
        self.puma.ok_or_else(|| {
            Error::task(
                Location::field("robot"),
                format!(
                    "closed-form inverse kinematics exists for PUMA-type arms only; {:?} is not one (ik_near(pose, reference) solves numerically)",
                    self.name()
                ),
            )
        })
    }

    fn split_pose(pose: &Matrix4<f64>) -> Result<(Matrix3<f64>, Vector3<f64>)> {
        let at = || Location::field("pose");
        if !pose.iter().all(|x| x.is_finite()) {
            return Err(Error::task(at(), "must be finite"));
        }
        let bottom = [pose[(3, 0)], pose[(3, 1)], pose[(3, 2)], pose[(3, 3)]];
        if (bottom[0].abs() + bottom[1].abs() + bottom[2].abs() + (bottom[3] - 1.0).abs())
            > POSE_TOL
        {
            return Err(Error::task(
                at(),
                format!("last row must be [0, 0, 0, 1], got {bottom:?}"),
            ));
        }
        let r: Matrix3<f64> = pose.fixed_view::<3, 3>(0, 0).into_owned();
        let p: Vector3<f64> = pose.fixed_view::<3, 1>(0, 3).into_owned();
        if (r.transpose() * r - Matrix3::identity()).abs().max() > POSE_TOL || r.determinant() < 0.0
        {
            return Err(Error::task(
                at(),
                "the upper-left 3 × 3 block must be a rotation (orthonormal, determinant +1)",
            ));
        }
        Ok((r, p))
    }

    /// Every closed-form solution, each angle wrapped to (−π, π], before range filtering, with
    /// its branch signs.
    fn puma_solutions(&self, pose: &Matrix4<f64>) -> Result<Vec<[f64; 6]>> {
        let g = self.puma_geometry()?;
        let (r, p) = Self::split_pose(pose)?;
        let pw = p - r.column(2) * g.d6 - Vector3::new(0.0, 0.0, g.d1);
        let (px, py, pz) = (pw.x, pw.y, pw.z);
        let scale = 1.0 + g.a2.abs() + g.d2.abs() + g.a3.abs() + g.d4.abs();
        let rho2 = px * px + py * py;
        let x1_sq = rho2 - g.d2 * g.d2;
        if x1_sq < -1e-12 * scale * scale {
            return Err(Error::infeasible(
                Location::field("pose"),
                format!(
                    "unreachable: the wrist centre is {:.6} m from the joint-1 axis, nearer than d2 = {} m",
                    rho2.sqrt(),
                    g.d2
                ),
            ));
        }
        let r1 = x1_sq.max(0.0).sqrt();
        let l3 = g.a3.hypot(g.d4);
        let beta = g.d4.atan2(g.a3);
        let y1 = -pz;
        let k = (x1_sq.max(0.0) + y1 * y1 - g.a2 * g.a2 - l3 * l3) / (2.0 * g.a2);
        if k.abs() > l3 * (1.0 + 1e-9) {
            return Err(Error::infeasible(
                Location::field("pose"),
                format!(
                    "unreachable: the wrist centre is {:.6} m from the shoulder, outside the arm's reach [{:.6}, {:.6}] m",
                    (x1_sq.max(0.0) + y1 * y1).sqrt(),
                    (g.a2.abs() - l3).abs(),
                    g.a2.abs() + l3
                ),
            ));
        }
        let gamma = (k / l3).clamp(-1.0, 1.0).acos();
        let mut out: Vec<[f64; 6]> = Vec::with_capacity(8);
        for arm in [1.0, -1.0] {
            let x1 = arm * r1;
            let t1 = py.atan2(px) - g.d2.atan2(x1);
            for elbow in [1.0, -1.0] {
                let t3 = beta - elbow * gamma;
                let (s3, c3) = t3.sin_cos();
                let (wx, wy) = (g.a2 + g.a3 * c3 + g.d4 * s3, g.a3 * s3 - g.d4 * c3);
                let t2 = y1.atan2(x1) - wy.atan2(wx);
                let r03: Matrix3<f64> = [t1, t2, t3]
                    .iter()
                    .zip(&self.kin)
                    .fold(Matrix3::identity(), |acc, (&t, kk)| acc * kk.transform(t).0);
                let r36 = r03.transpose() * r;
                let s5_abs = r36[(0, 2)].hypot(r36[(1, 2)]);
                for wrist in [1.0, -1.0] {
                    let t5 = (wrist * s5_abs).atan2(r36[(2, 2)]);
                    // At s₅ = 0 only θ₄ + θ₆ is determined: put it all in θ₆.
                    let t4 = if s5_abs > 1e-10 {
                        (wrist * r36[(1, 2)]).atan2(wrist * r36[(0, 2)])
                    } else {
                        0.0
                    };
                    let r35 = self.kin[3].transform(t4).0 * self.kin[4].transform(t5).0;
                    let m = r35.transpose() * r36;
                    let t6 = m[(1, 0)].atan2(m[(0, 0)]);
                    let mut q = [t1, t2, t3, t4, t5, t6].map(wrap);
                    self.polish(&mut q, &r, &p);
                    let q = q.map(wrap);
                    if !out.iter().any(|s| angle_distance(s, &q) < 1e-9) {
                        out.push(q);
                    }
                }
            }
        }
        Ok(out)
    }

    /// Up to two Newton steps on the pose residual when the closed form lost digits (near
    /// singular branches); a step is kept only if it lowers the residual.
    fn polish(&self, q: &mut [f64; 6], r: &Matrix3<f64>, p: &Vector3<f64>) {
        let mut e = pose_error(self, q, r, p);
        for _ in 0..2 {
            if e.norm() < 1e-13 {
                return;
            }
            let jac = SMatrix::<f64, 6, 6>::from_row_slice(&self.jacobian_unchecked(q));
            let Some(dq) = jac.lu().solve(&e) else {
                return;
            };
            let mut trial = *q;
            for (t, d) in trial.iter_mut().zip(dq.iter()) {
                *t += d;
            }
            let et = pose_error(self, &trial, r, p);
            if et.norm().is_nan() || et.norm() >= e.norm() {
                return;
            }
            *q = trial;
            e = et;
        }
    }

    /// The representative θ + 2πk of joint j inside its position range nearest `target`, or None
    /// if no representative lies in the range.
    fn in_range(&self, j: usize, theta: f64, target: f64) -> Option<f64> {
        let Some([lo, hi]) = self.joints()[j].limits.position else {
            return Some(theta + 2.0 * PI * ((target - theta) / (2.0 * PI)).round());
        };
        let tol = 1e-9;
        let k0 = ((target - theta) / (2.0 * PI)).round();
        (-4..=4)
            .map(|dk| theta + 2.0 * PI * (k0 + dk as f64))
            .filter(|t| *t >= lo - tol && *t <= hi + tol)
            .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
            .map(|t| t.clamp(lo, hi))
    }

    /// Every closed-form inverse-kinematics solution of a PUMA-type arm for the tip pose `pose`
    /// (4 × 4 homogeneous, metres): up to 8 (arm, elbow and wrist signs, see
    /// [`Configuration`]), each polished by Newton steps when useful, then FILTERED to the joint
    /// position ranges (each angle is the representative θ + 2πk inside the range nearest 0; a
    /// solution with no such representative for some joint is dropped). Coincident solutions at
    /// singular poses are returned once.
    ///
    /// Errors: `Error::task` on `pose` (not finite, not a rigid transform) or on `robot` (not a
    /// PUMA-type arm); `Error::infeasible` on `pose` when it is out of reach or reachable only
    /// outside the joint ranges.
    pub fn ik(&self, pose: &Matrix4<f64>) -> Result<Vec<Vec<f64>>> {
        let raw = self.puma_solutions(pose)?;
        let sols: Vec<Vec<f64>> = raw
            .iter()
            .filter_map(|q| {
                q.iter()
                    .enumerate()
                    .map(|(j, &t)| self.in_range(j, t, 0.0))
                    .collect::<Option<Vec<f64>>>()
            })
            .collect();
        if sols.is_empty() {
            return Err(Error::infeasible(
                Location::field("pose"),
                format!(
                    "all {} inverse-kinematics solutions lie outside the joint ranges",
                    raw.len()
                ),
            ));
        }
        Ok(sols)
    }

    /// The solution of [`Robot::ik`] nearest `reference` (smallest Σ(θ_j − ref_j)², each angle the
    /// in-range representative nearest ref_j): the way to follow one branch along a sequence of
    /// poses. Errors as [`Robot::ik`], and `Error::task` on `reference`. For a robot without the
    /// closed form, a numeric solve started at `reference` (see `ik_numeric`).
    pub fn ik_near(&self, pose: &Matrix4<f64>, reference: &[f64]) -> Result<Vec<f64>> {
        self.check_vector("reference", reference)?;
        if self.puma.is_none() {
            return self.ik_numeric(pose, reference);
        }
        let raw = self.puma_solutions(pose)?;
        raw.iter()
            .filter_map(|q| {
                q.iter()
                    .enumerate()
                    .map(|(j, &t)| self.in_range(j, t, reference[j]))
                    .collect::<Option<Vec<f64>>>()
            })
            .min_by(|a, b| {
                let d = |s: &Vec<f64>| {
                    s.iter()
                        .zip(reference)
                        .map(|(x, y)| (x - y).powi(2))
                        .sum::<f64>()
                };
                d(a).total_cmp(&d(b))
            })
            .ok_or_else(|| {
                Error::infeasible(
                    Location::field("pose"),
                    "all inverse-kinematics solutions lie outside the joint ranges",
                )
            })
    }

    /// Numeric inverse kinematics for any robot: damped least squares on the 6-D pose residual
    /// (Δq = Jᵀ(JJᵀ + λ²1)⁻¹e, steps capped at 0.5 rad or m), started at `reference`; it finds the
    /// solution the iteration reaches from there, typically the nearest one. Converged when the
    /// residual is below 1e-10. Position limits are then checked (revolute angles shifted by 2πk
    /// into range when possible). `Error::infeasible` on `pose` when it does not converge (out of
    /// reach, or fewer than 6 joints for a general pose) or lands outside the limits.
    fn ik_numeric(&self, pose: &Matrix4<f64>, reference: &[f64]) -> Result<Vec<f64>> {
        let (r, p) = Self::split_pose(pose)?;
        let n = self.n_joints();
        let mut q = reference.to_vec();
        let mut e = pose_error(self, &q, &r, &p);
        let mut lambda = 1e-3;
        for _ in 0..500 {
            if e.norm() < 1e-10 {
                break;
            }
            let jac = self.jacobian_unchecked(&q);
            let mut jjt = SMatrix::<f64, 6, 6>::identity() * (lambda * lambda);
            for a in 0..6 {
                for b in 0..6 {
                    jjt[(a, b)] += (0..n).map(|k| jac[a * n + k] * jac[b * n + k]).sum::<f64>();
                }
            }
            let Some(y) = jjt.lu().solve(&e) else {
                lambda *= 10.0;
                continue;
            };
            let mut dq: Vec<f64> = (0..n)
                .map(|k| (0..6).map(|a| jac[a * n + k] * y[a]).sum())
                .collect();
            let big = dq.iter().fold(0.0f64, |m, d| m.max(d.abs()));
            if big > 0.5 {
                dq.iter_mut().for_each(|d| *d *= 0.5 / big);
            }
            let trial: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a + b).collect();
            let et = pose_error(self, &trial, &r, &p);
            if et.norm() < e.norm() {
                q = trial;
                e = et;
                lambda = (lambda * 0.3).max(1e-9);
            } else {
                lambda *= 10.0;
                if lambda > 1e6 {
                    break;
                }
            }
        }
        if e.norm().is_nan() || e.norm() >= 1e-10 {
            return Err(Error::infeasible(
                Location::field("pose"),
                format!(
                    "numeric inverse kinematics did not reach the pose from the reference (residual {:.3e})",
                    e.norm()
                ),
            ));
        }
        for j in 0..n {
            let revolute = self.joints()[j].joint_type == super::robot::JointType::Revolute;
            let fitted = if revolute {
                self.in_range(j, q[j], reference[j])
            } else {
                match self.joints()[j].limits.position {
                    Some([lo, hi]) if q[j] < lo - 1e-9 || q[j] > hi + 1e-9 => None,
                    _ => Some(q[j]),
                }
            };
            match fitted {
                Some(t) => q[j] = t,
                None => {
                    return Err(Error::infeasible(
                        Location::field("pose").joint(j),
                        format!(
                            "the numeric solution puts joint {j} at {} outside its range",
                            q[j]
                        ),
                    ))
                }
            }
        }
        Ok(q)
    }

    /// The branch signs (arm, elbow, wrist) of the PUMA-type joint vector q; see
    /// [`Configuration`]. `Error::task` on `q`, or on `robot` for a non-PUMA arm.
    pub fn configuration_of(&self, q: &[f64]) -> Result<Configuration> {
        let g = self.puma_geometry()?;
        self.check_vector("q", q)?;
        let scale = g.a2.abs() + g.a3.abs() + g.d4.abs();
        let c2 = q[1].cos();
        let (s3, c3) = q[2].sin_cos();
        let (s23, c23) = (q[1] + q[2]).sin_cos();
        let x1 = g.a2 * c2 + g.a3 * c23 + g.d4 * s23;
        Ok(Configuration {
            arm: sign(x1, scale),
            elbow: sign(g.d4 * c3 - g.a3 * s3, scale),
            wrist: sign(q[4].sin(), 1.0),
        })
    }

    /// The via points θ_i (radians) of a sequence of tip poses H(t_i) (eq. 3), following one
    /// closed-form branch: (1) the first pose takes the solution of `configuration` if given, else
    /// the one nearest `reference` (default: zeros); (2) every later pose takes a solution with the
    /// previous pose's [`Configuration`], the nearest in joint space among several; when the
    /// configuration cannot be kept (a singular boundary), the nearest solution overall. Each
    /// angle is first moved by a multiple of 2π toward the previous via point while it stays in
    /// the joint's range.
    ///
    /// Errors: [`Error::infeasible`] on `poses` naming the via point of an unreachable pose;
    /// `Error::task` on `reference` (length, finiteness), and as [`Robot::ik`] (a robot without
    /// the closed form, a pose that is not a rigid transform).
    pub fn ik_sequence(
        &self,
        poses: &[Matrix4<f64>],
        configuration: Option<Configuration>,
        reference: Option<&[f64]>,
    ) -> Result<Vec<Vec<f64>>> {
        let n = self.n_joints();
        let mut prev = match reference {
            Some(r) => {
                self.check_vector("reference", r)?;
                r.to_vec()
            }
            None => vec![0.0; n],
        };
        let mut prev_conf = configuration;
        let mut rows = Vec::with_capacity(poses.len());
        for (i, pose) in poses.iter().enumerate() {
            let sols = self.ik(pose).map_err(|e| match e {
                Error::Infeasible { message, .. } => Error::infeasible(
                    Location::field("poses").via_point(i),
                    format!("poses[{i}] is unreachable: {message}"),
                ),
                other => other,
            })?;
            let sols: Vec<Vec<f64>> = sols.iter().map(|s| self.unwrap_toward(s, &prev)).collect();
            let confs = sols
                .iter()
                .map(|s| self.configuration_of(s))
                .collect::<Result<Vec<_>>>()?;
            let keep: Vec<usize> = (0..sols.len())
                .filter(|&k| prev_conf == Some(confs[k]))
                .collect();
            let pool = if keep.is_empty() {
                (0..sols.len()).collect()
            } else {
                keep
            };
            let distance =
                |s: &[f64]| -> f64 { s.iter().zip(&prev).map(|(a, b)| (a - b).powi(2)).sum() };
            // the first of equally near solutions, in the order of `ik`
            let best = pool
                .into_iter()
                .reduce(|a, b| {
                    if distance(&sols[b]) < distance(&sols[a]) {
                        b
                    } else {
                        a
                    }
                })
                .ok_or_else(|| {
                    Error::infeasible(
                        Location::field("poses").via_point(i),
                        format!("poses[{i}] is unreachable"),
                    )
                })?;
            prev = sols[best].clone();
            prev_conf = Some(confs[best]);
            rows.push(sols[best].clone());
        }
        Ok(rows)
    }

    /// `q` with each angle moved by 2πk, k ∈ {±1, ±2}, to the value nearest `reference` that
    /// stays inside the joint's position range (no range: any).
    fn unwrap_toward(&self, q: &[f64], reference: &[f64]) -> Vec<f64> {
        q.iter()
            .enumerate()
            .map(|(j, &x)| {
                let range = self.joints()[j].limits.position;
                let mut best = x;
                for k in [-2.0, -1.0, 1.0, 2.0] {
                    let c = x + 2.0 * PI * k;
                    let inside = range.is_none_or(|[lo, hi]| c >= lo && c <= hi);
                    if inside && (c - reference[j]).abs() < (best - reference[j]).abs() {
                        best = c;
                    }
                }
                best
            })
            .collect()
    }
}
