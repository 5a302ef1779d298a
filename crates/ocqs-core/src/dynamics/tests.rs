//! Tests of the dynamics against independent computations: energy (power identity, finite
//! differences of the potential and of link velocities), linearity, an independent DH matrix
//! product, the inverse kinematics round trip, and URDF against a hand-built equivalent.

use super::*;
use crate::error::Error;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::AngleUnit;
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix4, Translation3, UnitQuaternion, Vector3,
};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// A small deterministic generator, seeded by proptest, for building whole random robots.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec3(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(-s, s),
            self.uniform(-s, s),
            self.uniform(-s, s),
        )
    }
    fn rotation(&mut self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(
            self.uniform(-PI, PI),
            self.uniform(-PI, PI),
            self.uniform(-PI, PI),
        )
    }
    fn iso(&mut self, s: f64) -> Isometry3<f64> {
        let t = self.vec3(s);
        Isometry3::from_parts(Translation3::from(t), self.rotation())
    }
}

/// A random physical inertia about the centre of mass: principal moments obeying the triangle
/// inequality (from a random mass distribution's second moments), in random axes.
fn random_inertia(rng: &mut Rng, m: f64) -> Matrix3<f64> {
    let (a, b, c) = (
        rng.uniform(0.001, 0.05),
        rng.uniform(0.001, 0.05),
        rng.uniform(0.001, 0.05),
    );
    let d = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * m;
    let r = rng.rotation().to_rotation_matrix().into_inner();
    r * d * r.transpose()
}

fn random_robot(seed: u64) -> Robot {
    random_robot_with(seed, 0.25)
}

/// A random chain of 1–7 joints, each prismatic with probability `p_prismatic`.
fn random_robot_with(seed: u64, p_prismatic: f64) -> Robot {
    let mut rng = Rng(seed | 1);
    let n = 1 + (rng.next() * 7.0) as usize;
    let mut joints = Vec::new();
    let mut links = Vec::new();
    for i in 0..n {
        let prismatic = rng.next() < p_prismatic;
        joints.push(Joint {
            name: format!("j{i}"),
            joint_type: if prismatic {
                JointType::Prismatic
            } else {
                JointType::Revolute
            },
            before: rng.iso(0.3),
            axis: rng.vec3(1.0) + Vector3::new(0.0, 0.0, 0.2),
            after: if rng.next() < 0.5 {
                rng.iso(0.3)
            } else {
                Isometry3::identity()
            },
            limits: JointLimits::default(),
        });
        let m = rng.uniform(0.2, 5.0);
        links.push(LinkInertia {
            name: format!("l{i}"),
            mass: m,
            com: rng.vec3(0.2),
            inertia: random_inertia(&mut rng, m),
        });
    }
    let g = rng.vec3(10.0);
    Robot::new("random", joints, links, g, rng.iso(0.2)).unwrap()
}

fn random_state(rng: &mut Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| rng.uniform(-s, s)).collect()
}

fn mat(d: &[f64], n: usize) -> DMatrix<f64> {
    DMatrix::from_row_slice(n, n, d)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn scale_of(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(1.0, f64::max)
}

/// Total energy E = ½ q̇ᵀ D q̇ + V.
fn energy(r: &Robot, q: &[f64], qd: &[f64]) -> f64 {
    r.kinetic_energy(q, qd) + r.potential_energy(q)
}

/// Kinetic energy from finite differences of the link frames alone (no mass matrix): each link's
/// centre-of-mass velocity and angular velocity, then Σ ½ m |v|² + ½ ωᵀ (R I Rᵀ) ω.
fn kinetic_energy_by_differences(r: &Robot, q: &[f64], qd: &[f64]) -> f64 {
    let h = 1e-6;
    let shift = |s: f64| -> Vec<Matrix4<f64>> {
        let qs: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + s * b).collect();
        r.try_link_frames(&qs).unwrap()
    };
    let (fp, fm, f0) = (shift(h), shift(-h), shift(0.0));
    let mut e = 0.0;
    for (i, l) in r.links().iter().enumerate() {
        let com = |f: &Matrix4<f64>| (f * l.com.push(1.0)).xyz();
        let v = (com(&fp[i]) - com(&fm[i])) / (2.0 * h);
        let rot = |f: &Matrix4<f64>| f.fixed_view::<3, 3>(0, 0).into_owned();
        let dr = (rot(&fp[i]) - rot(&fm[i])) / (2.0 * h);
        let w_hat = dr * rot(&f0[i]).transpose();
        let w = Vector3::new(w_hat[(2, 1)], w_hat[(0, 2)], w_hat[(1, 0)]);
        let r0 = rot(&f0[i]);
        e += 0.5 * l.mass * v.norm_squared() + 0.5 * w.dot(&(r0 * l.inertia * r0.transpose() * w));
    }
    e
}

fn robots_under_test(seed: u64) -> Vec<Robot> {
    vec![
        random_robot(seed),
        Robot::puma600(true),
        Robot::puma600(false),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_and_matches_unit_accelerations(seed in any::<u64>()) {
        for r in robots_under_test(seed) {
            let n = r.n_joints();
            let mut rng = Rng(seed ^ 0xABCD);
            let q = random_state(&mut rng, n, PI);
            let d = r.mass_matrix(&q);
            let dm = mat(&d, n);
            prop_assert!((&dm - dm.transpose()).abs().max() <= 1e-12 * dm.abs().max());
            prop_assert!(dm.clone().cholesky().is_some(), "D not positive definite: {dm}");
            // Column j of D is the torque of unit acceleration j with no velocity and no gravity,
            // by the Newton–Euler recursion (a different algorithm from the composite bodies).
            let r0 = r.clone().with_gravity(Vector3::zeros()).unwrap();
            for j in 0..n {
                let mut e = vec![0.0; n];
                e[j] = 1.0;
                let col = r0.inverse_dynamics(&q, &vec![0.0; n], &e);
                let dcol: Vec<f64> = (0..n).map(|i| d[i * n + j]).collect();
                prop_assert!(max_abs_diff(&col, &dcol) <= 1e-10 * scale_of(&dcol));
            }
        }
    }

    #[test]
    fn inverse_dynamics_is_affine_in_acceleration(seed in any::<u64>()) {
        for r in robots_under_test(seed) {
            let n = r.n_joints();
            let mut rng = Rng(seed ^ 0x1234);
            let q = random_state(&mut rng, n, PI);
            let qd = random_state(&mut rng, n, 2.0);
            let qdd = random_state(&mut rng, n, 5.0);
            let tau = r.try_inverse_dynamics(&q, &qd, &qdd).unwrap();
            let hc = r.coriolis_gravity(&q, &qd);
            let dq = mat(&r.mass_matrix(&q), n) * DVector::from_column_slice(&qdd);
            let expect: Vec<f64> = (0..n).map(|i| dq[i] + hc[i]).collect();
            prop_assert!(max_abs_diff(&tau, &expect) <= 1e-10 * scale_of(&tau));
        }
    }

    #[test]
    fn gravity_is_the_gradient_of_the_potential(seed in any::<u64>()) {
        for r in robots_under_test(seed) {
            let n = r.n_joints();
            let mut rng = Rng(seed ^ 0x77);
            let q = random_state(&mut rng, n, PI);
            let c = r.gravity(&q);
            let h = 1e-6;
            for j in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[j] += h;
                qm[j] -= h;
                let dv = (r.potential_energy(&qp) - r.potential_energy(&qm)) / (2.0 * h);
                prop_assert!((dv - c[j]).abs() <= 1e-6 * scale_of(&c), "joint {j}: {dv} vs {}", c[j]);
            }
        }
    }

    #[test]
    fn kinetic_energy_agrees_with_link_velocities(seed in any::<u64>()) {
        for r in robots_under_test(seed) {
            let n = r.n_joints();
            let mut rng = Rng(seed ^ 0x99);
            let q = random_state(&mut rng, n, PI);
            let qd = random_state(&mut rng, n, 2.0);
            let a = r.kinetic_energy(&q, &qd);
            let b = kinetic_energy_by_differences(&r, &q, &qd);
            prop_assert!((a - b).abs() <= 1e-6 * a.abs().max(1e-3), "{a} vs {b}");
        }
    }

    /// τ·q̇ = dE/dt along a smooth motion, E kinetic plus potential, with gravity.
    #[test]
    fn power_identity_along_a_smooth_trajectory(seed in any::<u64>()) {
        for r in robots_under_test(seed) {
            let n = r.n_joints();
            let mut rng = Rng(seed ^ 0x5555);
            let q0 = random_state(&mut rng, n, PI);
            let amp = random_state(&mut rng, n, 1.0);
            let om: Vec<f64> = (0..n).map(|_| rng.uniform(0.5, 3.0)).collect();
            let at = |t: f64| {
                let q: Vec<f64> = (0..n).map(|j| q0[j] + amp[j] * (om[j] * t).sin()).collect();
                let qd: Vec<f64> = (0..n).map(|j| amp[j] * om[j] * (om[j] * t).cos()).collect();
                let qdd: Vec<f64> = (0..n).map(|j| -amp[j] * om[j] * om[j] * (om[j] * t).sin()).collect();
                (q, qd, qdd)
            };
            for t in [0.1, 0.7, 1.9] {
                let (q, qd, qdd) = at(t);
                let tau = r.inverse_dynamics(&q, &qd, &qdd);
                let power: f64 = tau.iter().zip(&qd).map(|(a, b)| a * b).sum();
                let h = 1e-5;
                let (qp, qdp, _) = at(t + h);
                let (qm, qdm, _) = at(t - h);
                let (ep, em) = (energy(&r, &qp, &qdp), energy(&r, &qm, &qdm));
                let de = (ep - em) / (2.0 * h);
                let s = tau.iter().zip(&qd).map(|(a, b)| (a * b).abs()).sum::<f64>().max(1e-3);
                // the central difference of E carries E's rounding over 2h: with a large
                // potential energy and a nearly still arm that term dominates (a seed had
                // E·ε/h ≈ 2e-9 against a power of 5e-4); allow 64 ulps of E per evaluation
                let rounding = 64.0 * f64::EPSILON * ep.abs().max(em.abs()) / h;
                prop_assert!(
                    (power - de).abs() <= 1e-6 * s + rounding,
                    "t {t}: τ·q̇ = {power}, dE/dt = {de}"
                );
            }
        }
    }

    #[test]
    fn jacobian_matches_differences_of_fk(seed in any::<u64>()) {
        let r = random_robot(seed);
        let n = r.n_joints();
        let mut rng = Rng(seed ^ 0x31);
        let q = random_state(&mut rng, n, PI);
        let jac = r.try_jacobian(&q).unwrap();
        let t0 = r.fk(&q);
        let h = 1e-6;
        for j in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let d = (r.fk(&qp) - r.fk(&qm)) / (2.0 * h);
            let v = d.fixed_view::<3, 1>(0, 3).into_owned();
            let w_hat = d.fixed_view::<3, 3>(0, 0) * t0.fixed_view::<3, 3>(0, 0).transpose();
            let w = Vector3::new(w_hat[(2, 1)], w_hat[(0, 2)], w_hat[(1, 0)]);
            for k in 0..3 {
                prop_assert!((jac[k * n + j] - v[k]).abs() < 1e-7);
                prop_assert!((jac[(k + 3) * n + j] - w[k]).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn batched_and_workspace_calls_equal_single_calls(seed in any::<u64>()) {
        let r = random_robot(seed);
        let n = r.n_joints();
        let mut rng = Rng(seed ^ 0x4242);
        let k = 300 + (rng.next() * 300.0) as usize; // spans more than one parallel chunk
        let q = random_state(&mut rng, k * n, PI);
        let qd = random_state(&mut rng, k * n, 2.0);
        let qdd = random_state(&mut rng, k * n, 5.0);
        let many = r.inverse_dynamics_many(&q, &qd, &qdd).unwrap();
        let mut ws = RneaWorkspace::new(&r);
        let mut tau = vec![0.0; n];
        for s in 0..k {
            let sl = s * n..(s + 1) * n;
            let one = r.inverse_dynamics(&q[sl.clone()], &qd[sl.clone()], &qdd[sl.clone()]);
            r.inverse_dynamics_into(&mut ws, &q[sl.clone()], &qd[sl.clone()], &qdd[sl.clone()], &mut tau).unwrap();
            prop_assert_eq!(&one, &tau);
            prop_assert_eq!(&one[..], &many[sl]);
        }
    }
}

/// The UR5 of example-robot-data's `ur_description/urdf/ur5_robot.urdf` (the file `examples/ur5.toml`
/// names), its kinematic and inertial elements verbatim: joint axes along y as well as z, so the
/// joint frames of `revolute` differ from the link frames.
const UR5_URDF: &str = r#"<robot name="ur5">
<link name="base_link"><inertial><mass value="4.0"/><origin rpy="0 0 0" xyz="0.0 0.0 0.0"/><inertia ixx="0.00443333156" ixy="0.0" ixz="0.0" iyy="0.00443333156" iyz="0.0" izz="0.0072"/></inertial></link>
<joint name="shoulder_pan_joint" type="revolute"><parent link="base_link"/><child link="shoulder_link"/><origin rpy="0.0 0.0 0.0" xyz="0.0 0.0 0.089159"/><axis xyz="0 0 1"/><limit effort="150.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.15"/></joint>
<link name="shoulder_link"><inertial><mass value="3.7"/><origin rpy="0 0 0" xyz="0.0 0.0 0.0"/><inertia ixx="0.010267495893" ixy="0.0" ixz="0.0" iyy="0.010267495893" iyz="0.0" izz="0.00666"/></inertial></link>
<joint name="shoulder_lift_joint" type="revolute"><parent link="shoulder_link"/><child link="upper_arm_link"/><origin rpy="0.0 1.57079632679 0.0" xyz="0.0 0.13585 0.0"/><axis xyz="0 1 0"/><limit effort="150.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.15"/></joint>
<link name="upper_arm_link"><inertial><mass value="8.393"/><origin rpy="0 0 0" xyz="0.0 0.0 0.28"/><inertia ixx="0.22689067591" ixy="0.0" ixz="0.0" iyy="0.22689067591" iyz="0.0" izz="0.0151074"/></inertial></link>
<joint name="elbow_joint" type="revolute"><parent link="upper_arm_link"/><child link="forearm_link"/><origin rpy="0.0 0.0 0.0" xyz="0.0 -0.1197 0.425"/><axis xyz="0 1 0"/><limit effort="150.0" lower="-3.14159265359" upper="3.14159265359" velocity="3.15"/></joint>
<link name="forearm_link"><inertial><mass value="2.275"/><origin rpy="0 0 0" xyz="0.0 0.0 0.25"/><inertia ixx="0.049443313556" ixy="0.0" ixz="0.0" iyy="0.049443313556" iyz="0.0" izz="0.004095"/></inertial></link>
<joint name="wrist_1_joint" type="revolute"><parent link="forearm_link"/><child link="wrist_1_link"/><origin rpy="0.0 1.57079632679 0.0" xyz="0.0 0.0 0.39225"/><axis xyz="0 1 0"/><limit effort="28.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.2"/></joint>
<link name="wrist_1_link"><inertial><mass value="1.219"/><origin rpy="0 0 0" xyz="0.0 0.0 0.0"/><inertia ixx="0.111172755531" ixy="0.0" ixz="0.0" iyy="0.111172755531" iyz="0.0" izz="0.21942"/></inertial></link>
<joint name="wrist_2_joint" type="revolute"><parent link="wrist_1_link"/><child link="wrist_2_link"/><origin rpy="0.0 0.0 0.0" xyz="0.0 0.093 0.0"/><axis xyz="0 0 1"/><limit effort="28.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.2"/></joint>
<link name="wrist_2_link"><inertial><mass value="1.219"/><origin rpy="0 0 0" xyz="0.0 0.0 0.0"/><inertia ixx="0.111172755531" ixy="0.0" ixz="0.0" iyy="0.111172755531" iyz="0.0" izz="0.21942"/></inertial></link>
<joint name="wrist_3_joint" type="revolute"><parent link="wrist_2_link"/><child link="wrist_3_link"/><origin rpy="0.0 0.0 0.0" xyz="0.0 0.0 0.09465"/><axis xyz="0 1 0"/><limit effort="28.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.2"/></joint>
<link name="wrist_3_link"><inertial><mass value="0.1879"/><origin rpy="0 0 0" xyz="0.0 0.0 0.0"/><inertia ixx="0.0171364731454" ixy="0.0" ixz="0.0" iyy="0.0171364731454" iyz="0.0" izz="0.033822"/></inertial></link>
<joint name="ee_fixed_joint" type="fixed"><parent link="wrist_3_link"/><child link="ee_link"/><origin rpy="0.0 0.0 1.57079632679" xyz="0.0 0.0823 0.0"/></joint>
<link name="ee_link"><inertial><mass value="0"/><origin rpy="0 0 0" xyz="0 0 0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>"#;

/// The planner's joint-frame recursion (`revolute`), alone and in its pair form (two states in
/// SIMD lanes, each state in either lane), against the generic link-frame one (`rnea_core`,
/// which the verifier uses): the PUMA 600 (loaded and not), the UR5 and random all-revolute
/// chains, states with angles up to ±2π and large rates, under each robot's gravity and a random
/// one; relative to the size of the state's terms (the largest |τ| of the state, of gravity
/// alone and of the motion alone). A chain with a prismatic
/// joint has no joint-frame form (the scans fall back to the generic recursion).
#[test]
fn revolute_recursion_agrees_with_the_generic_one() {
    let ur5 = Robot::from_urdf_str(UR5_URDF, None, Some("ee_link")).unwrap();
    assert_eq!(ur5.n_joints(), 6);
    let mut robots = vec![Robot::puma600(true), Robot::puma600(false), ur5];
    robots.extend((0..40u64).map(|s| random_robot_with(s * 7919 + 1, 0.0)));
    let mut rng = Rng(0x5eed);
    let mut worst = 0.0f64;
    for r0 in robots {
        let g = rng.vec3(10.0);
        for r in [r0.clone(), r0.with_gravity(g).unwrap()] {
            let chain = r.revolute.as_ref().expect("all revolute");
            let n = r.n_joints();
            assert_eq!(chain.n_joints(), n);
            let mut ws = RneaWorkspace::new(&r);
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            // the size of a state's torque terms: the largest |τ| of the state, of gravity alone
            // and of the motion alone (a torque that cancels to ~0 is still computed from them)
            let size = |q: &[f64], qd: &[f64], qdd: &[f64], tau: &[f64]| {
                let (mut c, mut m) = (vec![0.0; n], vec![0.0; n]);
                let z = vec![0.0; n];
                r.rnea_core(
                    &mut RneaWorkspace::new(&r),
                    q,
                    &z,
                    &z,
                    &r.gravity_vector(),
                    &mut c,
                );
                r.rnea_core(
                    &mut RneaWorkspace::new(&r),
                    q,
                    qd,
                    qdd,
                    &Vector3::zeros(),
                    &mut m,
                );
                tau.iter()
                    .chain(&c)
                    .chain(&m)
                    .map(|x| x.abs())
                    .fold(1e-300, f64::max)
            };
            for k in 0..200 {
                let q = random_state(&mut rng, n, 2.0 * PI);
                let (sv, sa) = if k % 2 == 0 { (2.0, 5.0) } else { (10.0, 50.0) };
                let qd = random_state(&mut rng, n, sv);
                let qdd = random_state(&mut rng, n, sa);
                let gv = r.gravity_vector();
                r.rnea_core(&mut ws, &q, &qd, &qdd, &gv, &mut a);
                chain.inverse_dynamics(&mut ws, &q, &qd, &qdd, &gv, &mut b);
                let scale = size(&q, &qd, &qdd, &a);
                let rel = max_abs_diff(&a, &b) / scale;
                worst = worst.max(rel);
                assert!(
                    rel < 1e-12,
                    "{} state {k}: {a:?} vs {b:?} ({rel:e})",
                    r.name()
                );
                r.inverse_dynamics_scan(&mut ws, &q, &qd, &qdd, &mut b)
                    .unwrap();
                assert!(max_abs_diff(&a, &b) <= 1e-12 * scale);
                // the pair form, this state in either lane next to another one
                let q2 = random_state(&mut rng, n, 2.0 * PI);
                let qd2 = random_state(&mut rng, n, sv);
                let qdd2 = random_state(&mut rng, n, sa);
                let mut a2 = vec![0.0; n];
                r.rnea_core(&mut ws, &q2, &qd2, &qdd2, &gv, &mut a2);
                let scale2 = size(&q2, &qd2, &qdd2, &a2);
                let (mut p0, mut p1) = (vec![0.0; n], vec![0.0; n]);
                for swap in [false, true] {
                    let (s0, s1) = if swap {
                        ((&q2, &qd2, &qdd2), (&q, &qd, &qdd))
                    } else {
                        ((&q, &qd, &qdd), (&q2, &qd2, &qdd2))
                    };
                    r.inverse_dynamics_scan_pair(
                        &mut ws,
                        [s0.0, s1.0],
                        [s0.1, s1.1],
                        [s0.2, s1.2],
                        [&mut p0, &mut p1],
                    )
                    .unwrap();
                    let (this, other) = if swap { (&p1, &p0) } else { (&p0, &p1) };
                    let rel = max_abs_diff(&a, this) / scale;
                    worst = worst.max(rel);
                    assert!(
                        rel < 1e-12,
                        "{} pair state {k}: {a:?} vs {this:?} ({rel:e})",
                        r.name()
                    );
                    assert!(max_abs_diff(&a2, other) <= 1e-12 * scale2);
                }
            }
        }
    }
    assert!(
        worst > 0.0,
        "two roundings of different sums should differ somewhere"
    );
    let mixed = (0..200u64)
        .map(|s| random_robot_with(s, 0.5))
        .find(|r| {
            r.joints()
                .iter()
                .any(|j| j.joint_type == JointType::Prismatic)
        })
        .unwrap();
    assert!(mixed.revolute.is_none());
}

// ---------------------------------------------------------------- the PUMA 600 of Appendix D

/// The DH matrix written out, independent of the model's transform composition.
fn dh_matrix(theta: f64, d: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct, //
        st,
        ct * ca,
        -ct * sa,
        a * st, //
        0.0,
        sa,
        ca,
        d, //
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn puma_fk_by_hand(q: &[f64]) -> Matrix4<f64> {
    PUMA600_DH
        .iter()
        .zip(q)
        .fold(Matrix4::identity(), |t, (&[alpha, a, d], &th)| {
            t * dh_matrix(th, d / 1000.0, a / 1000.0, alpha.to_radians())
        })
}

fn random_puma_q(rng: &mut Rng) -> Vec<f64> {
    PUMA600_RANGE_DEG
        .iter()
        .map(|&[lo, hi]| rng.uniform(lo, hi).to_radians())
        .collect()
}

#[test]
fn puma_fk_equals_the_product_of_dh_matrices() {
    let r = Robot::puma600(true);
    let mut rng = Rng(7);
    for _ in 0..200 {
        let q = random_puma_q(&mut rng);
        assert!((r.fk(&q) - puma_fk_by_hand(&q)).abs().max() < 1e-13);
    }
    // θ = 0 is the zero of the joint variable itself (φ is not an offset): at q = 0 the tip sits
    // at x = a2 + a3... = 0.4318 − 0.02032 (a3 along x), y = d2, z = d4 + d6.
    let t = r.fk(&[0.0; 6]);
    let p = t.fixed_view::<3, 1>(0, 3);
    assert!((p[0] - (0.4318 - 0.02032)).abs() < 1e-12);
    assert!((p[1] - 0.14909).abs() < 1e-12);
    assert!((p[2] - (0.43307 + 0.05625)).abs() < 1e-12);
}

#[test]
fn puma_joint_1_carries_no_gravity_torque() {
    for loaded in [true, false] {
        let r = Robot::puma600(loaded);
        let mut rng = Rng(11);
        for _ in 0..100 {
            let q = random_puma_q(&mut rng);
            let c = r.gravity(&q);
            assert!(c[0].abs() < 1e-12, "c1 = {}", c[0]);
            assert!(c[1].abs() > 1e-3 || c[2].abs() > 1e-3);
        }
    }
}

#[test]
fn puma_data_of_appendix_d() {
    let r = Robot::puma600(true);
    assert_eq!((r.n_joints(), r.name()), (6, "puma600_loaded"));
    assert!(r.has_closed_form_ik());
    assert_eq!(r.gravity_vector(), Vector3::new(0.0, 0.0, -9.81));
    let l = &r.limits()[1];
    assert!((l.position.unwrap()[0] - (-225f64).to_radians()).abs() < 1e-15);
    // Loaded and unloaded differ in link 6 only.
    let u = Robot::puma600(false);
    assert_eq!(r.links()[..5], u.links()[..5]);
    assert!((r.links()[5].mass - 2.75).abs() < 1e-15 && (u.links()[5].mass - 0.45).abs() < 1e-15);
    // Paul's convention: about the link origin the diagonal inertia is m·k² (k² in cm²).
    for (i, l) in r.links().iter().enumerate() {
        let k = if i == 5 { 6 } else { i };
        let c = l.com;
        let io = l.inertia + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * l.mass;
        for a in 0..3 {
            assert!(
                (io[(a, a)] - PUMA600_MASS[k] * PUMA600_GYRATION_CM2[k][a] * 1e-4).abs() < 1e-12
            );
        }
        assert!(io[(0, 1)].abs() + io[(0, 2)].abs() + io[(1, 2)].abs() < 1e-15);
    }
    // Link 4's centre-of-mass inertia breaks the triangle inequality (I_xx > I_yy + I_zz);
    // the others do not.
    let issues = r.inertia_issues();
    assert_eq!(issues.iter().map(|x| x.0).collect::<Vec<_>>(), vec![3]);
}

fn puma_without_limits() -> Robot {
    let r = Robot::puma600(true);
    let n = r.n_joints();
    r.with_limits(vec![JointLimits::default(); n]).unwrap()
}

#[test]
fn puma_ik_round_trip_gives_eight_distinct_configurations() {
    let free = puma_without_limits();
    let limited = Robot::puma600(true);
    let mut rng = Rng(2024);
    let mut generic = 0;
    for _ in 0..300 {
        let q = random_puma_q(&mut rng);
        let h = limited.fk(&q);
        let sols = free.ik(&h).unwrap();
        for s in &sols {
            assert!(
                (free.fk(s) - h).abs().max() < 1e-10,
                "FK(IK(H)) != H for {s:?}"
            );
        }
        // Away from the singular boundaries every pose has all eight branches.
        let c = free.configuration_of(&q).unwrap();
        if c.arm != 0 && c.elbow != 0 && c.wrist != 0 && q[4].sin().abs() > 1e-3 {
            assert_eq!(sols.len(), 8, "q = {q:?}");
            generic += 1;
            let mut confs: Vec<_> = sols
                .iter()
                .map(|s| free.configuration_of(s).unwrap())
                .collect();
            confs.sort_by_key(|c| (c.arm, c.elbow, c.wrist));
            confs.dedup();
            assert_eq!(confs.len(), 8);
        }
        // The limited robot returns the in-range ones, and the original is among them, with its
        // configuration.
        let sols = limited.ik(&h).unwrap();
        assert!(sols.len() <= 8);
        for s in &sols {
            assert!((limited.fk(s) - h).abs().max() < 1e-10);
            for (j, l) in limited.limits().iter().enumerate() {
                let [lo, hi] = l.position.unwrap();
                assert!(s[j] >= lo && s[j] <= hi);
            }
        }
        let near = limited.ik_near(&h, &q).unwrap();
        assert!(max_abs_diff(&near, &q) < 1e-8, "{near:?} vs {q:?}");
        assert_eq!(
            limited.configuration_of(&near).unwrap(),
            limited.configuration_of(&q).unwrap()
        );
    }
    assert!(generic > 250);
}

#[test]
fn puma_ik_errors() {
    let r = Robot::puma600(true);
    // Out of reach: 2 m away.
    let mut far = Matrix4::identity();
    far[(0, 3)] = 2.0;
    assert!(matches!(r.ik(&far), Err(Error::Infeasible { .. })));
    // The wrist centre on the joint-1 axis is nearer than d2.
    let mut axis = Matrix4::identity();
    axis[(2, 3)] = 0.3 + 0.05625;
    assert!(matches!(r.ik(&axis), Err(Error::Infeasible { .. })));
    // Not a rigid transform.
    let mut bad = r.fk(&[0.1; 6]);
    bad[(0, 0)] *= 2.0;
    let e = r.ik(&bad).unwrap_err();
    assert!(matches!(e, Error::Task { .. }) && e.location().field == "pose");
    bad[(0, 0)] = f64::NAN;
    assert!(matches!(r.ik(&bad), Err(Error::Task { .. })));
    // Not a PUMA.
    let e = random_robot(5).ik(&Matrix4::identity()).unwrap_err();
    assert!(matches!(e, Error::Task { .. }) && e.location().field == "robot");
    assert!(random_robot(5).configuration_of(&[0.0]).is_err());
    // A pose reachable only outside the ranges: joint 5 at 150° (range ±100°), every branch out.
    let q = [0.3, -0.5, 0.4, 0.2, 150f64.to_radians(), 0.1];
    let h = puma_fk_by_hand(&q);
    match r.ik(&h) {
        Ok(sols) => {
            for s in sols {
                assert!(s[4].abs() <= 100f64.to_radians() + 1e-12);
            }
        }
        Err(e) => assert!(matches!(e, Error::Infeasible { .. })),
    }
}

/// A smooth joint path inside one configuration, turned into poses and back: `ik_sequence` keeps
/// the configuration and returns the path; an unreachable pose is `Infeasible` naming its index.
#[test]
fn ik_sequence_follows_one_branch() {
    let r = Robot::puma600(true);
    let q0 = [0.3, -0.8, 0.9, 0.4, 0.7, 0.2];
    let step = [1.0, 0.5, -0.4, 0.8, 0.3, -1.0];
    let path: Vec<Vec<f64>> = (0..6)
        .map(|k| (0..6).map(|j| q0[j] + 0.15 * k as f64 * step[j]).collect())
        .collect();
    let poses: Vec<Matrix4<f64>> = path.iter().map(|q| r.fk(q)).collect();
    let conf = r.configuration_of(&q0).unwrap();
    let via = r.ik_sequence(&poses, Some(conf), None).unwrap();
    for ((q, h), want) in via.iter().zip(&poses).zip(&path) {
        assert_eq!(r.configuration_of(q).unwrap(), conf);
        assert!((r.fk(q) - h).abs().max() < 1e-9);
        assert!(max_abs_diff(q, want) < 1e-7, "{q:?} vs {want:?}");
    }
    // from a reference instead of a configuration: the same branch (q0 is its nearest solution)
    let near = r.ik_sequence(&poses, None, Some(&q0)).unwrap();
    for (a, b) in near.iter().zip(&via) {
        assert!(max_abs_diff(a, b) < 1e-9);
    }
    // the default reference (zeros) may pick another branch, but keeps whichever it picks
    let from_zero = r.ik_sequence(&poses, None, None).unwrap();
    let first = r.configuration_of(&from_zero[0]).unwrap();
    assert!(from_zero
        .iter()
        .all(|q| r.configuration_of(q).unwrap() == first));
    let mut bad = poses.clone();
    bad[3][(0, 3)] = 3.0;
    bad[3][(1, 3)] = 0.0;
    bad[3][(2, 3)] = 0.0;
    let e = r.ik_sequence(&bad, None, None).unwrap_err();
    assert!(matches!(e, Error::Infeasible { .. }), "{e}");
    assert_eq!(
        (e.location().field.as_str(), e.location().via_point),
        ("poses", Some(3))
    );
    assert!(e.to_string().contains("poses[3]"), "{e}");
    let e = r.ik_sequence(&poses, None, Some(&[0.0; 5])).unwrap_err();
    assert_eq!(e.location().field, "reference");
    let e = random_robot(5)
        .ik_sequence(&[Matrix4::identity()], None, None)
        .unwrap_err();
    assert_eq!(e.location().field, "robot");
}

#[test]
fn puma_ik_at_a_singular_wrist() {
    let r = puma_without_limits();
    let q = [0.4, -0.7, 0.9, 0.3, 0.0, -0.2];
    let h = r.fk(&q);
    let sols = r.ik(&h).unwrap();
    // θ5 = 0 merges the wrist flip of this branch only (the other arm/elbow branches reach the
    // pose with θ5 ≠ 0): 7 distinct solutions, each exact, one of them singular with
    // θ4 + θ6 as in q.
    assert_eq!(sols.len(), 7);
    for s in &sols {
        assert!((r.fk(s) - h).abs().max() < 1e-10);
    }
    let singular: Vec<_> = sols.iter().filter(|s| s[4].abs() < 1e-9).collect();
    assert_eq!(singular.len(), 1);
    let d = (singular[0][3] + singular[0][5]) - (q[3] + q[5]);
    assert!((d - 2.0 * PI * (d / (2.0 * PI)).round()).abs() < 1e-9);
}

#[test]
fn numeric_ik_for_other_robots_reaches_the_pose() {
    let mut reached = 0;
    for seed in 1..40u64 {
        let r = random_robot(seed);
        let n = r.n_joints();
        let mut rng = Rng(seed ^ 0xFEED);
        let q0 = random_state(&mut rng, n, PI);
        let h = r.fk(&q0);
        let start: Vec<f64> = q0.iter().map(|x| x + rng.uniform(-0.1, 0.1)).collect();
        // The pose is reachable (by q0) and the start is near: the iteration must get there.
        let q = r.ik_near(&h, &start).unwrap();
        assert!((r.fk(&q) - h).abs().max() < 1e-9);
        reached += 1;
    }
    assert_eq!(reached, 39);
    // The plain call still says the closed form is for PUMA-type arms.
    assert!(random_robot(2).ik(&Matrix4::identity()).is_err());
    let mut far = Matrix4::identity();
    far[(0, 3)] = 100.0;
    let r = random_robot(4);
    assert!(matches!(
        r.ik_near(&far, &vec![0.0; r.n_joints()]),
        Err(Error::Infeasible { .. })
    ));
}

// ---------------------------------------------------------------- checks and errors

#[test]
fn bad_shapes_and_values_name_the_argument() {
    let r = Robot::puma600(true);
    let z = [0.0; 6];
    let e = r.try_inverse_dynamics(&z[..5], &z, &z).unwrap_err();
    assert_eq!(e.location().field, "q");
    let mut nan = z;
    nan[3] = f64::NAN;
    let e = r.try_inverse_dynamics(&z, &nan, &z).unwrap_err();
    assert_eq!(
        (e.location().field.as_str(), e.location().joint),
        ("qd", Some(3))
    );
    let e = r.try_mass_matrix(&nan).unwrap_err();
    assert_eq!(e.location().field, "q");
    assert!(r.try_gravity(&z[..2]).is_err());
    assert!(r.try_coriolis_gravity(&z, &z[..1]).is_err());
    assert!(r.try_fk(&nan).is_err());
    // The plain versions do not panic: NaN of the right shape.
    assert!(r
        .inverse_dynamics(&z[..5], &z, &z)
        .iter()
        .all(|x| x.is_nan()));
    assert_eq!(r.mass_matrix(&z[..1]).len(), 36);
    assert!(r.fk(&z[..3]).iter().all(|x| x.is_nan()));
    assert!(r.gravity(&[]).iter().all(|x| x.is_nan()));
    // Batches.
    let e = r
        .inverse_dynamics_many(&[0.0; 13], &[0.0; 13], &[0.0; 13])
        .unwrap_err();
    assert_eq!(e.location().field, "q");
    let e = r
        .inverse_dynamics_many(&[0.0; 12], &[0.0; 12], &[0.0; 6])
        .unwrap_err();
    assert_eq!(e.location().field, "qdd");
    let mut q = vec![0.0; 12];
    q[8] = f64::INFINITY;
    let e = r
        .inverse_dynamics_many(&q, &[0.0; 12], &[0.0; 12])
        .unwrap_err();
    assert_eq!(
        (e.location().via_point, e.location().joint),
        (Some(1), Some(2))
    );
    let mut ws = RneaWorkspace::new(&random_robot(3));
    let mut tau = [0.0; 6];
    if random_robot(3).n_joints() != 6 {
        assert!(r
            .inverse_dynamics_into(&mut ws, &z, &z, &z, &mut tau)
            .is_err());
    }
    let mut ws = RneaWorkspace::new(&r);
    assert!(r
        .inverse_dynamics_into(&mut ws, &z, &z, &z, &mut tau[..4])
        .is_err());
}

#[test]
fn robot_new_rejects_bad_data() {
    let good = random_robot(9);
    let rebuild = |f: &dyn Fn(&mut Vec<Joint>, &mut Vec<LinkInertia>)| {
        let mut j = good.joints().to_vec();
        let mut l = good.links().to_vec();
        f(&mut j, &mut l);
        Robot::new("x", j, l, good.gravity_vector(), good.tip())
    };
    assert!(rebuild(&|_, _| {}).is_ok());
    let e = rebuild(&|_, l| l[0].mass = -1.0).unwrap_err();
    assert_eq!(
        (e.location().field.as_str(), e.location().joint),
        ("links", Some(0))
    );
    assert!(rebuild(&|j, _| j[0].axis = Vector3::zeros()).is_err());
    assert!(rebuild(&|_, l| l[0].inertia[(0, 1)] += 1.0).is_err());
    assert!(rebuild(&|_, l| l[0].inertia = -Matrix3::identity()).is_err());
    assert!(rebuild(&|j, _| j[0].limits.position = Some([1.0, -1.0])).is_err());
    assert!(rebuild(&|j, _| j[0].limits.velocity = Some(0.0)).is_err());
    assert!(rebuild(&|_, l| l.pop().map(|_| ()).unwrap_or(())).is_err());
    assert!(Robot::new("x", vec![], vec![], Vector3::zeros(), Isometry3::identity()).is_err());
    assert!(good
        .clone()
        .with_gravity(Vector3::new(f64::NAN, 0.0, 0.0))
        .is_err());
    assert!(Robot::from_dh(
        &[DhRow::revolute(0.0, 1.0, 0.0)],
        &[1.0, 2.0],
        &[[0.0; 3]],
        &[[[0.0; 3]; 3]]
    )
    .is_err());
}

#[test]
fn from_dh_detects_the_puma_kind_only() {
    let (m, c, i) = puma600_inertia(true);
    let rows: Vec<DhRow> = PUMA600_DH
        .iter()
        .map(|&[al, a, d]| DhRow::revolute(d * 1e-3, a * 1e-3, al.to_radians()))
        .collect();
    assert!(Robot::from_dh(&rows, &m, &c, &i)
        .unwrap()
        .has_closed_form_ik());
    let mut other = rows.clone();
    other[4].d = 0.1;
    assert!(!Robot::from_dh(&other, &m, &c, &i)
        .unwrap()
        .has_closed_form_ik());
    // A DH prismatic joint with an offset: d = q + d0.
    let rows = [
        DhRow {
            joint_type: JointType::Prismatic,
            theta: 0.4,
            d: 0.2,
            a: 0.1,
            alpha: FRAC_PI_2,
        },
        DhRow {
            joint_type: JointType::Revolute,
            theta: 0.3,
            d: 0.05,
            a: 0.3,
            alpha: 0.0,
        },
    ];
    let r = Robot::from_dh(&rows, &[1.0, 1.0], &[[0.0; 3]; 2], &[[[0.0; 3]; 3]; 2]).unwrap();
    let q = [0.15, -0.6];
    let by_hand =
        dh_matrix(0.4, 0.2 + q[0], 0.1, FRAC_PI_2) * dh_matrix(0.3 + q[1], 0.05, 0.3, 0.0);
    assert!((r.fk(&q) - by_hand).abs().max() < 1e-14);
}

#[test]
fn robot_spec_builds_the_puma_and_rejects_the_rest() {
    let spec = RobotSpec {
        model: Some("puma600".into()),
        loaded: Some(false),
        ..Default::default()
    };
    assert_eq!(
        Robot::from_spec(&spec, None).unwrap(),
        Robot::puma600(false)
    );
    let spec = RobotSpec {
        model: Some("stanford".into()),
        ..Default::default()
    };
    assert!(Robot::from_spec(&spec, None).is_err());
    let spec = RobotSpec {
        model: Some("puma600".into()),
        urdf: Some("x.urdf".into()),
        ..Default::default()
    };
    assert!(Robot::from_spec(&spec, None).is_err());
    assert!(Robot::from_spec(&RobotSpec::default(), None).is_err());
    let spec: RobotSpec = toml::from_str("urdf = \"a.urdf\"\ntip_link = \"tool\"").unwrap();
    assert_eq!(spec.tip_link.as_deref(), Some("tool"));
}

// ---------------------------------------------------------------- torques along a trajectory

#[test]
fn torques_along_a_trajectory_in_degrees() {
    let r = Robot::puma600(true);
    // Joint j: θ(t) = c0 + c1 t + c2 t² + c3 t³ (degrees) on one piece over [0, 2].
    let coeffs: Vec<[f64; 4]> = (0..6)
        .map(|j| [10.0 * j as f64, 5.0, -3.0 + j as f64, 0.5])
        .collect();
    let joints: Vec<Piecewise> = coeffs
        .iter()
        .map(|c| Piecewise::new(vec![0.0, 2.0], vec![*c]).unwrap())
        .collect();
    let traj = Trajectory::new(joints, vec![], AngleUnit::Deg).unwrap();
    let times = [0.0, 0.3, 1.1, 2.0];
    let tau = r.torques_along(&traj, &times).unwrap();
    for (k, &t) in times.iter().enumerate() {
        let d = |c: &[f64; 4], o: usize| match o {
            0 => c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t,
            1 => c[1] + 2.0 * c[2] * t + 3.0 * c[3] * t * t,
            _ => 2.0 * c[2] + 6.0 * c[3] * t,
        };
        let s = |o| {
            coeffs
                .iter()
                .map(|c| d(c, o).to_radians())
                .collect::<Vec<f64>>()
        };
        let expect = r.inverse_dynamics(&s(0), &s(1), &s(2));
        assert!(max_abs_diff(&tau[k * 6..(k + 1) * 6], &expect) < 1e-9);
    }
    assert!(r.torques_along(&traj, &[3.0]).is_err());
    let (t, tau) = r.torques_sampled(&traj, 10.0).unwrap();
    assert_eq!((t.len(), tau.len()), (21, 126));
    let e = random_robot(1).torques_along(&traj, &times);
    if random_robot(1).n_joints() != 6 {
        assert_eq!(e.unwrap_err().location().field, "trajectory");
    }
}

// ---------------------------------------------------------------- URDF

/// Mass, centre of mass and inertia about it of point masses: sums, independent of the model.
fn cloud_inertia(points: &[(f64, Vector3<f64>)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let m: f64 = points.iter().map(|p| p.0).sum();
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.1 * p.0) / m;
    let i = points.iter().fold(Matrix3::zeros(), |a, (mi, x)| {
        let r = x - c;
        a + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * *mi
    });
    (m, c, i)
}

fn rx(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}
fn rpy_matrix(r: [f64; 3]) -> Matrix3<f64> {
    rz(r[2]) * ry(r[1]) * rx(r[0])
}
fn hom(r: Matrix3<f64>, p: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
    m
}
fn apply(t: &Matrix4<f64>, x: &Vector3<f64>) -> Vector3<f64> {
    (t * x.push(1.0)).xyz()
}

/// An `<inertial>` for a point cloud given in the link frame, written in a rotated inertial frame.
fn inertial_xml(points: &[(f64, Vector3<f64>)], rpy: [f64; 3]) -> String {
    let (m, c, i) = cloud_inertia(points);
    let q = rpy_matrix(rpy);
    let il = q.transpose() * i * q; // the tensor in the inertial frame's axes
    format!(
        r#"<inertial><origin xyz="{} {} {}" rpy="{} {} {}"/><mass value="{m}"/>
           <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
        c.x,
        c.y,
        c.z,
        rpy[0],
        rpy[1],
        rpy[2],
        il[(0, 0)],
        il[(0, 1)],
        il[(0, 2)],
        il[(1, 1)],
        il[(1, 2)],
        il[(2, 2)]
    )
}

fn pts(seed: u64, k: usize) -> Vec<(f64, Vector3<f64>)> {
    let mut rng = Rng(seed);
    (0..k)
        .map(|_| (rng.uniform(0.2, 2.0), rng.vec3(0.25)))
        .collect()
}

/// A 3-joint arm (revolute with a θ offset, revolute, prismatic) as a DH robot and as a URDF
/// whose link 2 is split in two by a fixed joint, and whose tip is a tool on a fixed joint with a
/// general rpy. Returns (DH robot, URDF text, tool transform from DH frame 3).
fn dh_and_urdf() -> (Robot, String, Matrix4<f64>) {
    let rows = [
        DhRow {
            joint_type: JointType::Revolute,
            theta: 0.2,
            d: 0.3,
            a: 0.1,
            alpha: FRAC_PI_2,
        },
        DhRow {
            joint_type: JointType::Revolute,
            theta: 0.0,
            d: 0.05,
            a: 0.4,
            alpha: 0.0,
        },
        DhRow {
            joint_type: JointType::Prismatic,
            theta: 0.3,
            d: 0.1,
            a: 0.05,
            alpha: -FRAC_PI_2,
        },
    ];
    // F_i: URDF link i frame → DH frame i.
    let f1 = hom(
        rz(0.2) * rx(FRAC_PI_2),
        rz(0.2) * Vector3::new(0.1, 0.0, 0.3),
    );
    let f2 = hom(Matrix3::identity(), Vector3::new(0.4, 0.0, 0.05));
    let f3 = hom(rx(-FRAC_PI_2), Vector3::new(0.05, 0.0, 0.1));
    // Point clouds in DH frames; link 2's in two parts, the second carried by a fixed joint G.
    let p1 = pts(1, 4);
    let p2a = pts(2, 3);
    let p2b = pts(3, 3);
    let p3 = pts(4, 4);
    let tool_pts = pts(5, 3);
    let g_rpy = [0.3, -0.4, 1.1];
    let g = hom(rpy_matrix(g_rpy), Vector3::new(0.02, -0.03, 0.07));
    let tool_rpy = [-0.7, 0.25, 2.2];
    let tool = hom(rpy_matrix(tool_rpy), Vector3::new(0.01, 0.02, 0.15));

    let in_frame = |t: &Matrix4<f64>, p: &[(f64, Vector3<f64>)]| -> Vec<(f64, Vector3<f64>)> {
        p.iter().map(|(m, x)| (*m, apply(t, x))).collect()
    };
    // DH side: link 2 = both parts; link 3 = p3 plus the tool's points (tool frame → DH 3).
    let mut l2 = p2a.clone();
    l2.extend(p2b.iter().cloned());
    let mut l3 = p3.clone();
    l3.extend(in_frame(&tool, &tool_pts));
    let mut masses = vec![];
    let mut coms = vec![];
    let mut inertias = vec![];
    for cloud in [&p1, &l2, &l3] {
        let (m, c, i) = cloud_inertia(cloud);
        masses.push(m);
        coms.push([c.x, c.y, c.z]);
        inertias.push([
            [i[(0, 0)], i[(0, 1)], i[(0, 2)]],
            [i[(1, 0)], i[(1, 1)], i[(1, 2)]],
            [i[(2, 0)], i[(2, 1)], i[(2, 2)]],
        ]);
    }
    let dh = Robot::from_dh(&rows, &masses, &coms, &inertias).unwrap();

    // URDF side: clouds expressed in URDF link frames (x_urdf = F x_dh), part b of link 2 in the
    // frame of the fixed child (G⁻¹ F2 x).
    let g_inv = g.try_inverse().unwrap();
    let u1 = inertial_xml(&in_frame(&f1, &p1), [0.1, 0.2, 0.3]);
    let u2a = inertial_xml(&in_frame(&f2, &p2a), [0.0, 0.0, 0.0]);
    let u2b = inertial_xml(&in_frame(&(g_inv * f2), &p2b), [-0.5, 0.4, 0.1]);
    let u3 = inertial_xml(&in_frame(&f3, &p3), [0.7, 0.0, -0.2]);
    let ut = inertial_xml(&tool_pts, [0.0, 0.3, 0.0]);
    let urdf = format!(
        r#"<?xml version="1.0"?>
<robot name="three">
  <link name="base"/>
  <link name="l1">{u1}</link>
  <link name="l2">{u2a}</link>
  <link name="l2b">{u2b}</link>
  <link name="l3">{u3}</link>
  <link name="dh3"/>
  <link name="tool">{ut}</link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2.5" effort="30" velocity="3"/>
  </joint>
  <joint name="j2" type="continuous">
    <origin xyz="{f1x} {f1y} 0.3" rpy="{a1} 0 0.2"/>
    <parent link="l1"/><child link="l2"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j2b" type="fixed">
    <origin xyz="0.02 -0.03 0.07" rpy="{g0} {g1} {g2}"/>
    <parent link="l2"/><child link="l2b"/>
  </joint>
  <joint name="j3" type="prismatic">
    <origin xyz="0.4 0 0.05" rpy="0 0 0.3"/>
    <parent link="l2"/><child link="l3"/>
    <axis xyz="0 0 1"/><limit lower="-0.1" upper="0.2" effort="100" velocity="0.5"/>
  </joint>
  <joint name="j3f" type="fixed">
    <origin xyz="0.05 0 0.1" rpy="{a3} 0 0"/>
    <parent link="l3"/><child link="dh3"/>
  </joint>
  <joint name="jt" type="fixed">
    <origin xyz="0.01 0.02 0.15" rpy="{t0} {t1} {t2}"/>
    <parent link="dh3"/><child link="tool"/>
  </joint>
</robot>"#,
        f1x = 0.1 * 0.2f64.cos(),
        f1y = 0.1 * 0.2f64.sin(),
        a1 = FRAC_PI_2,
        a3 = -FRAC_PI_2,
        g0 = g_rpy[0],
        g1 = g_rpy[1],
        g2 = g_rpy[2],
        t0 = tool_rpy[0],
        t1 = tool_rpy[1],
        t2 = tool_rpy[2],
    );
    (dh, urdf, tool)
}

#[test]
fn urdf_with_fixed_joints_equals_the_hand_built_robot() {
    let (dh, urdf, tool) = dh_and_urdf();
    let u = Robot::from_urdf_str(&urdf, None, None).unwrap();
    assert_eq!(u.n_joints(), 3);
    assert_eq!(u.joint_names(), vec!["j1", "j2", "j3"]);
    assert_eq!(u.name(), "three");
    let lim = u.limits();
    assert_eq!(lim[0].position, Some([-2.0, 2.5]));
    assert_eq!((lim[0].velocity, lim[0].effort), (Some(3.0), Some(30.0)));
    assert_eq!(lim[1].position, None); // continuous
    assert_eq!(lim[2].position, Some([-0.1, 0.2]));
    assert_eq!(u.joints()[2].joint_type, JointType::Prismatic);
    let mut rng = Rng(99);
    for _ in 0..50 {
        let q = random_state(&mut rng, 3, 2.0);
        let qd = random_state(&mut rng, 3, 2.0);
        let qdd = random_state(&mut rng, 3, 4.0);
        assert!((u.fk(&q) - dh.fk(&q) * tool).abs().max() < 1e-12);
        let a = u.inverse_dynamics(&q, &qd, &qdd);
        let b = dh.inverse_dynamics(&q, &qd, &qdd);
        assert!(
            max_abs_diff(&a, &b) < 1e-10 * scale_of(&b),
            "{a:?} vs {b:?}"
        );
        assert!(max_abs_diff(&u.mass_matrix(&q), &dh.mass_matrix(&q)) < 1e-12);
    }
    // The same through a file and a task-file spec, relative to its directory.
    let dir = std::env::temp_dir().join(format!("ocqs-dyn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("three.urdf"), &urdf).unwrap();
    let spec = RobotSpec {
        urdf: Some("three.urdf".into()),
        tip_link: Some("dh3".into()),
        ..Default::default()
    };
    let f = Robot::from_spec(&spec, Some(&dir)).unwrap();
    let q = [0.3, -0.2, 0.05];
    // Tip at dh3: the tool's mass still rides on link 3, the pose is DH frame 3.
    assert!((f.fk(&q) - dh.fk(&q)).abs().max() < 1e-12);
    assert!(max_abs_diff(&f.gravity(&q), &dh.gravity(&q)) < 1e-10);
    let e = Robot::from_urdf(&dir.join("missing.urdf"), None, None).unwrap_err();
    assert!(e.to_string().contains("missing.urdf"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

const LINK_I: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn urdf_of(links: &[&str], joints: &str) -> String {
    let ls: String = links
        .iter()
        .map(|l| format!(r#"<link name="{l}">{LINK_I}</link>"#))
        .collect();
    format!(r#"<robot name="t">{ls}{joints}</robot>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint>"#
    )
}

fn urdf_error(xml: &str, base: Option<&str>, tip: Option<&str>) -> String {
    match Robot::from_urdf_str(xml, base, tip) {
        Ok(_) => panic!("accepted: {xml}"),
        Err(e) => {
            assert!(matches!(e, Error::Task { .. }));
            assert_eq!(e.location().field, "urdf");
            e.to_string()
        }
    }
}

#[test]
fn urdf_bad_inputs_are_task_errors_naming_the_element() {
    let chain = |kind2: &str, extra2: &str| {
        urdf_of(
            &["a", "b", "c"],
            &(joint("ja", "revolute", "a", "b", "") + &joint("jb", kind2, "b", "c", extra2)),
        )
    };
    assert!(Robot::from_urdf_str(&chain("revolute", ""), None, None).is_ok());
    assert!(urdf_error("<robot name=\"x\"><link name=", None, None).contains("malformed"));
    assert!(urdf_error(&chain("floating", ""), None, None).contains("jb"));
    assert!(urdf_error(&chain("planar", ""), None, None).contains("jb"));
    assert!(urdf_error(&chain("revolute", r#"<mimic joint="ja"/>"#), None, None).contains("mimic"));
    // A branch into two moving chains with no tip given; a tip resolves it.
    let branch = urdf_of(
        &["a", "b", "c", "d"],
        &(joint("ja", "revolute", "a", "b", "")
            + &joint("jb", "revolute", "b", "c", "")
            + &joint("jc", "revolute", "b", "d", "")),
    );
    let msg = urdf_error(&branch, None, None);
    assert!(msg.contains("\"b\"") && msg.contains("tip_link"), "{msg}");
    let r = Robot::from_urdf_str(&branch, None, Some("d")).unwrap();
    assert_eq!(r.joint_names(), vec!["ja", "jc"]);
    // The side branch c is carried rigidly by b: its mass counts.
    assert!((r.links()[0].mass - 2.0).abs() < 1e-15);
    // A moving link without inertia.
    let bare = r#"<robot name="t"><link name="a"/><link name="b"/>
        <joint name="ja" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let msg = urdf_error(bare, None, None);
    assert!(
        msg.contains("<link name=\"b\">") && msg.contains("inertia"),
        "{msg}"
    );
    // Not a tree: a link with two parents; an undefined link; several roots.
    let two = urdf_of(
        &["a", "b", "c"],
        &(joint("ja", "revolute", "a", "c", "") + &joint("jb", "revolute", "b", "c", "")),
    );
    assert!(urdf_error(&two, None, None).contains("not a tree"));
    let undefined = urdf_of(&["a"], &joint("ja", "revolute", "a", "zz", ""));
    assert!(urdf_error(&undefined, None, None).contains("zz"));
    let roots = urdf_of(
        &["a", "b", "c", "d"],
        &(joint("ja", "revolute", "a", "b", "") + &joint("jc", "revolute", "c", "d", "")),
    );
    assert!(urdf_error(&roots, None, None).contains("base_link"));
    assert!(Robot::from_urdf_str(&roots, Some("c"), None).is_ok());
    // Tips and bases that do not fit.
    assert!(urdf_error(&chain("revolute", ""), None, Some("nope")).contains("nope"));
    assert!(urdf_error(&chain("revolute", ""), Some("c"), Some("a")).contains("does not hang"));
    assert!(urdf_error(&chain("revolute", ""), Some("zz"), None).contains("zz"));
    // Only fixed joints: nothing moves.
    assert!(urdf_error(&chain("fixed", ""), Some("b"), None).contains("no revolute"));
    // Zero axis, negative mass.
    let zero_axis =
        chain("revolute", "").replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>", 1);
    assert!(urdf_error(&zero_axis, None, None).contains("axis"));
    let neg = chain("revolute", "").replacen("<mass value=\"1\"/>", "<mass value=\"-1\"/>", 2);
    assert!(urdf_error(&neg, None, None).contains("mass"));
}

/// Issue 17: 10⁵ nested elements overflowed the XML parser's stack (a segfault, no message).
/// The nesting is refused before parsing, on a thread with the default 2 MiB stack.
#[test]
fn deeply_nested_urdf_is_a_task_error_not_a_stack_overflow() {
    let deep = |d: usize| {
        format!(
            "<robot name=\"x\">{}{}</robot>",
            "<a>".repeat(d),
            "</a>".repeat(d)
        )
    };
    let worker = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let msg = urdf_error(&deep(100_000), None, None);
            assert!(msg.contains("deeper than") && msg.contains("<a>"), "{msg}");
            // just inside the limit the parser runs (and finds no link) without overflowing
            let msg = urdf_error(&deep(crate::dynamics::MAX_XML_DEPTH - 1), None, None);
            assert!(msg.contains("no <link>"), "{msg}");
        })
        .unwrap();
    worker.join().unwrap();
}

/// Issue 17: a truncated file said "No elements found", a linkless one "the joints form a cycle".
#[test]
fn truncated_empty_and_linkless_urdfs_say_what_is_wrong() {
    let msg = urdf_error("<robot name=\"x\"><link name=\"a\"/>", None, None);
    assert!(
        msg.contains("<robot> is closed") && msg.contains("truncated"),
        "{msg}"
    );
    let msg = urdf_error("<robot name=\"x\"><link name=\"a", None, None);
    assert!(msg.contains("ends inside the tag <link"), "{msg}");
    let msg = urdf_error("<robot name=\"x\"><!-- cut", None, None);
    assert!(msg.contains("comment"), "{msg}");
    let msg = urdf_error("", None, None);
    assert!(msg.contains("no XML element"), "{msg}");
    let msg = urdf_error("<robot name=\"x\"></robot>", None, None);
    assert!(msg.contains("no <link>"), "{msg}");
    let msg = urdf_error("<robot name=\"x\"/>", None, None);
    assert!(msg.contains("no <link>"), "{msg}");
    let msg = urdf_error("<robot name=\"x\"></robot></robot>", None, None);
    assert!(msg.contains("never opened"), "{msg}");
    // quoted '>' and '/>' inside attributes, comments, CDATA and declarations do not confuse it
    let ok = urdf_of(
        &["a", "b"],
        &joint("ja", "revolute", "a", "b", "<!-- <x> -->"),
    )
    .replacen(
        "<robot name=\"t\">",
        "<?xml version=\"1.0\"?><!DOCTYPE robot><robot name=\"t\" note=\"a > b /> c\">",
        1,
    );
    assert!(Robot::from_urdf_str(&ok, None, None).is_ok());
}

/// Found by the `urdf` fuzz target: the robot's own checks named the field `links`, not the file.
#[test]
fn urdf_inertia_errors_name_the_file() {
    let chain = urdf_of(&["a", "b"], &joint("ja", "revolute", "a", "b", ""));
    let bad = chain.replacen(
        r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
        r#"<inertia ixx="0.0" ixy="5.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>"#,
        2,
    );
    let msg = urdf_error(&bad, None, None);
    assert!(
        msg.contains("<string>") && msg.contains("positive semi-definite"),
        "{msg}"
    );
}

/// Issue 17: `unknown robot Some("puma6000")` printed Rust's debug form of an Option.
#[test]
fn robot_spec_errors_print_no_rust_debug_form() {
    let spec = RobotSpec {
        model: Some("puma6000".into()),
        ..RobotSpec::default()
    };
    let msg = Robot::from_spec(&spec, None).unwrap_err().to_string();
    assert!(
        msg.contains("\"puma6000\"") && !msg.contains("Some("),
        "{msg}"
    );
    let msg = Robot::from_spec(&RobotSpec::default(), None)
        .unwrap_err()
        .to_string();
    assert!(!msg.contains("None") && msg.contains("model"), "{msg}");
}
