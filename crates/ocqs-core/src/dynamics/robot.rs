//! The serial-chain robot model every dynamics routine works on.
//!
//! One representation fits both standard Denavit–Hartenberg tables and URDF: joint i carries a
//! fixed transform `before` (parent link frame → joint frame), a motion about/along a unit `axis`
//! of the joint frame (rotation by θ_i for a revolute joint, translation by d_i for a prismatic
//! one), and a fixed transform `after` (moved joint frame → link frame i). So
//!
//! ```text
//! ⁰T_i = ⁰T_{i−1} · before_i · Motion(axis_i, q_i) · after_i .
//! ```
//!
//! Standard DH, T_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i), is `before = 1`, `axis = z`,
//! `after = Tz(d)·Tx(a)·Rx(α)`; URDF is `before = origin(xyz, rpy)`, `axis = axis`, `after = 1`.
//! Each link carries its mass, centre of mass and inertia tensor about the centre of mass, both in
//! its own link frame. All angles are radians, lengths metres, torques N·m (N for a prismatic joint).

use super::puma_ik::PumaGeometry;
use super::revolute::RevoluteChain;
use super::spatial::{rotation_taking_z_to, Body};
use crate::error::{Error, Location, Result};
pub use crate::task::RobotSpec;
use nalgebra::{Isometry3, Matrix3, Matrix4, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The kind of motion a joint makes about / along its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    /// Rotation by q (radians) about the axis.
    Revolute,
    /// Translation by q (metres) along the axis.
    Prismatic,
}

/// Optional per-joint limits (as a URDF `<limit>` gives them). Position in rad (m for prismatic),
/// velocity in rad/s (m/s), effort in N·m (N).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct JointLimits {
    /// `[lower, upper]`.
    pub position: Option<[f64; 2]>,
    /// |q̇| limit.
    pub velocity: Option<f64>,
    /// |τ| limit (N·m, N for a prismatic joint).
    pub effort: Option<f64>,
}

/// One joint of the chain: `before`, then the motion along `axis` (a unit vector of the joint
/// frame), then `after`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name (the URDF's; `joint1`, `joint2`, ... for a DH table).
    pub name: String,
    /// Revolute or prismatic.
    pub joint_type: JointType,
    /// Parent link frame → joint frame (fixed).
    pub before: Isometry3<f64>,
    /// Axis of the motion in the joint frame (normalised by [`Robot::new`]).
    pub axis: Vector3<f64>,
    /// Moved joint frame → this joint's link frame (fixed).
    pub after: Isometry3<f64>,
    /// What the model says of the joint's limits (a URDF `<limit>`).
    pub limits: JointLimits,
}

/// The inertial data of the link a joint moves, in that link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkInertia {
    /// The link's name.
    pub name: String,
    /// kg.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes of the link frame (kg·m²).
    pub inertia: Matrix3<f64>,
}

/// What the recursions need of joint i, precomputed once: the motion is re-expressed about the
/// z axis (`before·Q`, `Qᵀ·after` with Q taking z to the axis) so that only a cos/sin (or one
/// translation) depends on q, and the motion subspace S_i = (s_w, s_v) is constant in link frame i.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointKinematics {
    pub prismatic: bool,
    pub rb: Matrix3<f64>,
    pub pb: Vector3<f64>,
    pub ra: Matrix3<f64>,
    pub pa: Vector3<f64>,
    /// Angular part of S_i in link frame i.
    pub s_w: Vector3<f64>,
    /// Linear part of S_i (velocity of the link-frame origin per unit joint rate).
    pub s_v: Vector3<f64>,
    pub body: Body,
    /// Revolute: `rb·Rz(q)·ra = rot[0] + cos q·rot[1] + sin q·rot[2]` and
    /// `pb + rb·Rz(q)·pa = pos[0] + cos q·pos[1] + sin q·pos[2]` (Rz = E₃ + c·(E₁ + E₂) + s·K),
    /// precomputed so that a transform costs 18 products instead of 63.
    pub rot: [Matrix3<f64>; 3],
    pub pos: [Vector3<f64>; 3],
}

impl JointKinematics {
    /// Parent-to-child transform of link i at joint value q: (R, p) with R the child axes in
    /// parent coordinates and p the child origin in parent coordinates.
    #[inline(always)]
    pub fn transform(&self, q: f64) -> (Matrix3<f64>, Vector3<f64>) {
        if self.prismatic {
            let r = self.rb * self.ra;
            let p = self.pb + self.rb * (self.pa + Vector3::new(0.0, 0.0, q));
            (r, p)
        } else {
            let (s, c) = q.sin_cos();
            (
                self.rot[0] + self.rot[1] * c + self.rot[2] * s,
                self.pos[0] + self.pos[1] * c + self.pos[2] * s,
            )
        }
    }
}

/// A serial manipulator. All angles in radians, torques in N·m.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    name: String,
    joints: Vec<Joint>,
    links: Vec<LinkInertia>,
    gravity: Vector3<f64>,
    tip: Isometry3<f64>,
    pub(crate) kin: Vec<JointKinematics>,
    /// `kin` in joint frames when every joint is revolute (the planner's torque scans).
    pub(crate) revolute: Option<RevoluteChain>,
    pub(crate) puma: Option<PumaGeometry>,
    /// The `[robot]` table that rebuilds this robot (a built-in model, or a URDF file by its
    /// absolute path), when it has one: a robot from a DH table or URDF text, or one whose
    /// gravity or limits were changed, has none.
    origin: Option<RobotSpec>,
}

/// Standard gravity of the paper's case (m/s²).
pub const STANDARD_GRAVITY: f64 = 9.81;

fn finite_iso(t: &Isometry3<f64>) -> bool {
    t.translation.vector.iter().all(|x| x.is_finite())
        && t.rotation.coords.iter().all(|x| x.is_finite())
}

/// [`Robot::new`]'s whole-robot checks: at least one joint, one link per joint, finite
/// gravity and tip transform.
fn check_shape(
    joints: &[Joint],
    links: &[LinkInertia],
    gravity: &Vector3<f64>,
    tip: &Isometry3<f64>,
) -> Result<()> {
    if joints.is_empty() {
        return Err(Error::task(
            Location::field("joints"),
            "a robot needs at least one joint",
        ));
    }
    if links.len() != joints.len() {
        return Err(Error::task(
            Location::field("links"),
            format!(
                "needs one link per joint ({}), got {}",
                joints.len(),
                links.len()
            ),
        ));
    }
    if !gravity.iter().all(|g| g.is_finite()) {
        return Err(Error::task(Location::field("gravity"), "must be finite"));
    }
    if !finite_iso(tip) {
        return Err(Error::task(Location::field("tip"), "must be finite"));
    }
    Ok(())
}

/// Check joint `j` (finite transforms, a finite non-zero axis, ordered position limits,
/// positive velocity and effort limits) and normalise its axis.
fn check_joint(j: usize, jt: &mut Joint) -> Result<()> {
    let at = || Location::field("joints").joint(j);
    if !finite_iso(&jt.before) || !finite_iso(&jt.after) {
        return Err(Error::task(at(), "fixed transforms must be finite"));
    }
    let norm = jt.axis.norm();
    if !(norm.is_finite() && norm > 1e-12) {
        return Err(Error::task(
            at(),
            format!(
                "axis {:?} must be a finite non-zero vector",
                jt.axis.as_slice()
            ),
        ));
    }
    jt.axis /= norm;
    let l = &jt.limits;
    if let Some([lo, hi]) = l.position {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Err(Error::task(
                Location::field("position").joint(j),
                format!("limits [{lo}, {hi}] need lower <= upper"),
            ));
        }
    }
    for (field, v) in [("velocity", l.velocity), ("effort", l.effort)] {
        if let Some(v) = v {
            if v.is_nan() || v <= 0.0 {
                return Err(Error::task(
                    Location::field(field).joint(j),
                    format!("limit must be > 0, got {v}"),
                ));
            }
        }
    }
    Ok(())
}

/// Check link `j` (finite, non-negative mass; finite centre of mass and inertia; an inertia
/// symmetric to rounding and positive semi-definite) and make its inertia exactly symmetric.
fn check_link(j: usize, l: &mut LinkInertia) -> Result<()> {
    let at = || Location::field("links").joint(j);
    if !(l.mass.is_finite() && l.mass >= 0.0) {
        return Err(Error::task(
            at(),
            format!(
                "mass of link {:?} must be finite and >= 0, got {}",
                l.name, l.mass
            ),
        ));
    }
    if !l.com.iter().all(|x| x.is_finite()) || !l.inertia.iter().all(|x| x.is_finite()) {
        return Err(Error::task(
            at(),
            format!(
                "centre of mass and inertia of link {:?} must be finite",
                l.name
            ),
        ));
    }
    let scale = l.inertia.abs().max().max(1e-300);
    if (l.inertia - l.inertia.transpose()).abs().max() > 1e-9 * scale {
        return Err(Error::task(
            at(),
            format!("inertia of link {:?} is not symmetric", l.name),
        ));
    }
    l.inertia = (l.inertia + l.inertia.transpose()) * 0.5;
    let min_eig = l.inertia.symmetric_eigenvalues().min();
    if min_eig < -1e-9 * scale {
        return Err(Error::task(
            at(),
            format!(
                "inertia of link {:?} is not positive semi-definite (eigenvalue {min_eig})",
                l.name
            ),
        ));
    }
    Ok(())
}

impl JointKinematics {
    /// The precomputed kinematics of joint `jt` moving link `l`: its fixed transforms in the
    /// frame whose z is the axis, the motion subspace in link coordinates, the link's body, and
    /// the revolute transform's constant, cosine and sine parts.
    fn of(jt: &Joint, l: &LinkInertia) -> JointKinematics {
        let q = rotation_taking_z_to(&jt.axis);
        let rb = jt.before.rotation.to_rotation_matrix().into_inner() * q;
        let pb = jt.before.translation.vector;
        let ra = q.transpose() * jt.after.rotation.to_rotation_matrix().into_inner();
        let pa = q.transpose() * jt.after.translation.vector;
        let z_link = ra.transpose() * Vector3::z();
        let prismatic = jt.joint_type == JointType::Prismatic;
        let (s_w, s_v) = if prismatic {
            (Vector3::zeros(), z_link)
        } else {
            // The axis passes through the joint-frame origin, at −raᵀ·pa in the link
            // frame; the link origin then moves with ω × (0 − r) = r × ω.
            let r = -(ra.transpose() * pa);
            (z_link, r.cross(&z_link))
        };
        let parts = [
            Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
            Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
            Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ];
        JointKinematics {
            prismatic,
            rb,
            pb,
            ra,
            pa,
            s_w,
            s_v,
            body: Body::from_com(l.mass, &l.com, &l.inertia),
            rot: parts.map(|e| rb * e * ra),
            pos: [
                pb + rb * parts[0] * pa,
                rb * parts[1] * pa,
                rb * parts[2] * pa,
            ],
        }
    }
}

impl Robot {
    /// Build and check a robot from its joints and links (one link per joint, the link joint i
    /// moves), the gravity vector in the base frame (m/s²) and the fixed tip transform from the
    /// last link frame to the end-effector frame.
    ///
    /// Errors (`Error::task` naming `joints` / `links` / `gravity` / `tip` and the joint, 0-based):
    /// no joints, counts that differ, non-finite numbers, a zero axis, negative mass, an inertia
    /// that is not symmetric or not positive semi-definite, position limits with lower > upper,
    /// non-positive velocity or effort limits.
    pub fn new(
        name: impl Into<String>,
        joints: Vec<Joint>,
        links: Vec<LinkInertia>,
        gravity: Vector3<f64>,
        tip: Isometry3<f64>,
    ) -> Result<Robot> {
        let mut joints = joints;
        let mut links = links;
        check_shape(&joints, &links, &gravity, &tip)?;
        for (j, jt) in joints.iter_mut().enumerate() {
            check_joint(j, jt)?;
        }
        for (j, l) in links.iter_mut().enumerate() {
            check_link(j, l)?;
        }
        let kin = joints
            .iter()
            .zip(&links)
            .map(|(jt, l)| JointKinematics::of(jt, l))
            .collect();
        let mut robot = Robot {
            name: name.into(),
            joints,
            links,
            gravity,
            tip,
            kin,
            revolute: None,
            puma: None,
            origin: None,
        };
        robot.revolute = RevoluteChain::of(&robot);
        Ok(robot)
    }

    /// Build the robot a task file's `[robot]` table names: `model = "puma600"` (with `loaded`),
    /// or `urdf = "path"` (see [`resolve_urdf`]) with optional `base_link`/`tip_link`.
    pub fn from_spec(spec: &RobotSpec, base_dir: Option<&Path>) -> Result<Robot> {
        match (spec.model.as_deref(), spec.urdf.as_deref()) {
            (Some(_), Some(_)) => Err(Error::task(
                Location::field("robot"),
                "give either `model` or `urdf`, not both",
            )),
            (Some("puma600"), None) => {
                if spec.base_link.is_some() || spec.tip_link.is_some() {
                    return Err(Error::task(
                        Location::field("robot"),
                        "`base_link`/`tip_link` apply to `urdf` only",
                    ));
                }
                Ok(Robot::puma600(spec.loaded.unwrap_or(true)))
            }
            (None, Some(path)) => {
                if spec.loaded.is_some() {
                    return Err(Error::task(
                        Location::field("robot.loaded"),
                        "`loaded` applies to `model = \"puma600\"` only",
                    ));
                }
                let full = resolve_urdf(Path::new(path), base_dir);
                Robot::from_urdf(&full, spec.base_link.as_deref(), spec.tip_link.as_deref())
            }
            (Some(other), None) => Err(Error::task(
                Location::field("robot.model"),
                format!(
                    "unknown robot model \"{other}\"; expected \"puma600\" (or give a `urdf` path)"
                ),
            )),
            (None, None) => Err(Error::task(
                Location::field("robot"),
                "needs `model = \"puma600\"` or `urdf = \"path/to/robot.urdf\"`",
            )),
        }
    }

    /// The same robot under another name.
    pub fn with_name(mut self, name: impl Into<String>) -> Robot {
        self.name = name.into();
        self
    }
    /// The `[robot]` table that rebuilds this robot, if it has one (see the field's notes).
    pub fn origin(&self) -> Option<&RobotSpec> {
        self.origin.as_ref()
    }
    /// The same robot, recorded as built from `origin` (which must rebuild it).
    pub(crate) fn with_origin(mut self, origin: RobotSpec) -> Robot {
        self.origin = Some(origin);
        self
    }
    /// The same robot under another gravity vector (base frame, m/s²).
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Robot> {
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(Error::task(Location::field("gravity"), "must be finite"));
        }
        if gravity != self.gravity {
            self.origin = None; // a task file cannot say this gravity
        }
        self.gravity = gravity;
        Ok(self)
    }
    /// The same robot with other joint limits (one per joint).
    pub fn with_limits(self, limits: Vec<JointLimits>) -> Result<Robot> {
        if limits.len() != self.n_joints() {
            return Err(Error::task(
                Location::field("limits"),
                format!("needs {} entries, got {}", self.n_joints(), limits.len()),
            ));
        }
        let mut joints = self.joints.clone();
        for (jt, l) in joints.iter_mut().zip(limits) {
            jt.limits = l;
        }
        let puma = self.puma;
        let mut r = Robot::new(self.name, joints, self.links, self.gravity, self.tip)?;
        r.puma = puma;
        Ok(r)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of joints N.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }
    /// The joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The inertial data of the link each joint moves.
    pub fn links(&self) -> &[LinkInertia] {
        &self.links
    }
    /// The joints' names, base to tip.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }
    /// Gravity vector in the base frame (m/s²).
    pub fn gravity_vector(&self) -> Vector3<f64> {
        self.gravity
    }
    /// Fixed transform from the last link frame to the end-effector (tip) frame.
    pub fn tip(&self) -> Isometry3<f64> {
        self.tip
    }
    /// Per-joint limits (position, velocity, effort), `None` where not given.
    pub fn limits(&self) -> Vec<JointLimits> {
        self.joints.iter().map(|j| j.limits).collect()
    }
    /// Whether the closed-form PUMA-type inverse kinematics applies to this robot.
    pub fn has_closed_form_ik(&self) -> bool {
        self.puma.is_some()
    }

    /// Links whose inertia about the centre of mass breaks the triangle inequality of principal
    /// moments (I_a + I_b >= I_c), so no real mass distribution has it: `(joint index, link name,
    /// principal moments)`. Such a link is still accepted (the RNEA does not need it physical).
    pub fn inertia_issues(&self) -> Vec<(usize, String, [f64; 3])> {
        let mut out = Vec::new();
        for (j, l) in self.links.iter().enumerate() {
            let e = l.inertia.symmetric_eigenvalues();
            let (a, b, c) = (e[0], e[1], e[2]);
            let tol = 1e-12 * (a.abs() + b.abs() + c.abs());
            if a + b < c - tol || b + c < a - tol || a + c < b - tol {
                out.push((j, l.name.clone(), [a, b, c]));
            }
        }
        out
    }

    /// End-effector pose (metres): ⁰T_N · tip. On arguments of the wrong length or non-finite
    /// values this returns a matrix of NaN rather than panicking; [`Robot::try_fk`] reports why.
    pub fn fk(&self, q: &[f64]) -> Matrix4<f64> {
        self.try_fk(q)
            .unwrap_or_else(|_| Matrix4::from_element(f64::NAN))
    }

    /// Check a state vector: length N, every value finite.
    pub(crate) fn check_vector(&self, field: &str, v: &[f64]) -> Result<()> {
        let n = self.n_joints();
        if v.len() != n {
            return Err(Error::task(
                Location::field(field),
                format!("needs {n} values (one per joint), got {}", v.len()),
            ));
        }
        if let Some(j) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::task(
                Location::field(field).joint(j),
                format!("must be finite, got {}", v[j]),
            ));
        }
        Ok(())
    }
}

/// Environment variable listing extra directories (the platform's path-list syntax, `:` on Unix)
/// searched for a relative `robot.urdf` path that is not found next to the task file — as
/// `ROS_PACKAGE_PATH` does for packages. The Python package adds example-robot-data's `robots`
/// directory when that package is installed, so `examples/ur5.toml` can name its URDF portably.
pub const URDF_PATH_VAR: &str = "OCQS_URDF_PATH";

/// Where a task file's `urdf` path points: an absolute path as given; a relative one against
/// `base_dir` (the task file's directory) if it exists there, else the first directory of
/// [`URDF_PATH_VAR`] holding it, else against `base_dir` (so the loader's error names that path).
pub fn resolve_urdf(path: &Path, base_dir: Option<&Path>) -> std::path::PathBuf {
    if path.is_absolute() {
        return path.to_path_buf();
    }
    let local = match base_dir {
        Some(dir) => dir.join(path),
        None => path.to_path_buf(),
    };
    if local.exists() {
        return local;
    }
    std::env::var_os(URDF_PATH_VAR)
        .into_iter()
        .flat_map(|v| std::env::split_paths(&v).collect::<Vec<_>>())
        .map(|dir| dir.join(path))
        .find(|p| p.exists())
        .unwrap_or(local)
}
