//! Serial robots from URDF: the chain of joints from a base link to a tip link.
//!
//! Rules: revolute and prismatic joints move (with their `<limit>`), continuous joints are
//! revolute without position limits, fixed joints are merged — the child link's inertia is added
//! to the moving link it hangs from, and the fixed transform is folded into the next joint's
//! `before` (or into the tip). Links that hang off the chain (side branches, and anything below the
//! tip) are merged rigidly at their zero joint position, except below a floating joint. A mimic,
//! floating, planar or spherical joint ON the chain is an error.

use super::robot::{
    Joint, JointLimits, JointType, LinkInertia, Robot, RobotSpec, STANDARD_GRAVITY,
};
use super::spatial::Body;
use crate::error::{Error, Location, Result};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// URDF rpy: R = Rz(yaw)·Ry(pitch)·Rx(roll) (fixed axes x, y, z in that order).
fn rpy(r: &[f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), r[2])
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), r[1])
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r[0])
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]), rpy(&p.rpy))
}

struct Tree<'a> {
    urdf: &'a urdf_rs::Robot,
    source: &'a str,
    link: HashMap<&'a str, usize>,
    parent_joint: HashMap<&'a str, usize>,
    children: HashMap<&'a str, Vec<usize>>,
}

impl<'a> Tree<'a> {
    fn err(&self, msg: impl std::fmt::Display) -> Error {
        Error::task(Location::field("urdf"), format!("{}: {msg}", self.source))
    }

    fn new(urdf: &'a urdf_rs::Robot, source: &'a str) -> Result<Tree<'a>> {
        let mut t = Tree {
            urdf,
            source,
            link: HashMap::new(),
            parent_joint: HashMap::new(),
            children: HashMap::new(),
        };
        for (i, l) in urdf.links.iter().enumerate() {
            if t.link.insert(l.name.as_str(), i).is_some() {
                return Err(t.err(format!("<link name=\"{}\"> appears twice", l.name)));
            }
        }
        for (j, jt) in urdf.joints.iter().enumerate() {
            for end in [&jt.parent.link, &jt.child.link] {
                if !t.link.contains_key(end.as_str()) {
                    return Err(t.err(format!(
                        "<joint name=\"{}\"> names link \"{end}\", which is not defined",
                        jt.name
                    )));
                }
            }
            if let Some(&other) = t.parent_joint.get(jt.child.link.as_str()) {
                return Err(t.err(format!(
                    "not a tree: link \"{}\" is the child of both <joint name=\"{}\"> and <joint name=\"{}\">",
                    jt.child.link, urdf.joints[other].name, jt.name
                )));
            }
            t.parent_joint.insert(jt.child.link.as_str(), j);
            t.children
                .entry(jt.parent.link.as_str())
                .or_default()
                .push(j);
        }
        Ok(t)
    }

    fn child_joints(&self, link: &str) -> &[usize] {
        self.children.get(link).map_or(&[], |v| v.as_slice())
    }

    /// Whether the subtree below joint j (itself included) has a non-fixed joint.
    fn moves(&self, j: usize, seen: &mut HashSet<usize>) -> bool {
        if !seen.insert(j) {
            return false;
        }
        let jt = &self.urdf.joints[j];
        jt.joint_type != urdf_rs::JointType::Fixed
            || self
                .child_joints(&jt.child.link)
                .iter()
                .any(|&c| self.moves(c, seen))
    }

    /// The joints from `base` to `tip` in order.
    fn chain(&self, base: &str, tip: Option<&str>) -> Result<Vec<usize>> {
        match tip {
            Some(tip) => {
                if !self.link.contains_key(tip) {
                    return Err(self.err(format!("tip link \"{tip}\" is not defined")));
                }
                let mut path = Vec::new();
                let mut at = tip;
                while at != base {
                    let Some(&j) = self.parent_joint.get(at) else {
                        return Err(self.err(format!(
                            "tip link \"{tip}\" does not hang below base link \"{base}\""
                        )));
                    };
                    if path.len() > self.urdf.joints.len() {
                        return Err(self.err("not a tree: the joints form a cycle"));
                    }
                    path.push(j);
                    at = self.urdf.joints[j].parent.link.as_str();
                }
                path.reverse();
                Ok(path)
            }
            None => {
                let mut path = Vec::new();
                let mut at = base;
                loop {
                    let kids = self.child_joints(at);
                    let moving: Vec<usize> = kids
                        .iter()
                        .copied()
                        .filter(|&c| self.moves(c, &mut HashSet::new()))
                        .collect();
                    let next = match (moving.len(), kids.len()) {
                        (1, _) => moving[0],
                        (0, 1) => kids[0],
                        (0, _) => break,
                        _ => {
                            let names: Vec<&str> = moving
                                .iter()
                                .map(|&c| self.urdf.joints[c].name.as_str())
                                .collect();
                            return Err(self.err(format!(
                                "not a serial chain: link \"{at}\" branches into several moving chains (joints {names:?}); give tip_link"
                            )));
                        }
                    };
                    if path.contains(&next) || path.len() > self.urdf.joints.len() {
                        return Err(self.err("not a tree: the joints form a cycle"));
                    }
                    path.push(next);
                    at = self.urdf.joints[next].child.link.as_str();
                }
                Ok(path)
            }
        }
    }

    /// Body of link `name` (inertial only), placed by `t` (body frame → link frame).
    fn link_body(&self, name: &str, t: &Isometry3<f64>) -> Result<Body> {
        let l = &self.urdf.links[self.link[name]];
        let i = &l.inertial;
        let m = i.mass.value;
        if !(m.is_finite() && m >= 0.0) {
            return Err(self.err(format!(
                "<link name=\"{name}\">: mass must be finite and >= 0, got {m}"
            )));
        }
        let it = &i.inertia;
        let ic = Matrix3::new(
            it.ixx, it.ixy, it.ixz, it.ixy, it.iyy, it.iyz, it.ixz, it.iyz, it.izz,
        );
        if !ic.iter().all(|x| x.is_finite()) {
            return Err(self.err(format!("<link name=\"{name}\">: inertia must be finite")));
        }
        let frame = t * pose(&i.origin);
        let r = frame.rotation.to_rotation_matrix().into_inner();
        Ok(Body::from_com(
            m,
            &frame.translation.vector,
            &(r * ic * r.transpose()),
        ))
    }

    /// Add to `body` every link rigidly carried by link `name` (placed by `t`) off the chain:
    /// side branches at their zero joint position, except below a floating joint.
    fn add_side_branches(
        &self,
        name: &str,
        t: &Isometry3<f64>,
        on_chain: &HashSet<usize>,
        body: &mut Body,
        depth: usize,
    ) -> Result<()> {
        if depth > self.urdf.joints.len() {
            return Err(self.err("not a tree: the joints form a cycle"));
        }
        for &c in self.child_joints(name) {
            if on_chain.contains(&c) {
                continue;
            }
            let jt = &self.urdf.joints[c];
            if jt.joint_type == urdf_rs::JointType::Floating {
                continue;
            }
            let tc = t * pose(&jt.origin);
            body.add(&self.link_body(&jt.child.link, &tc)?);
            self.add_side_branches(&jt.child.link, &tc, on_chain, body, depth + 1)?;
        }
        Ok(())
    }
}

fn joint_limits(tree: &Tree, jt: &urdf_rs::Joint, continuous: bool) -> Result<JointLimits> {
    let l = &jt.limit;
    let position = if continuous {
        None
    } else if l.lower > l.upper {
        return Err(tree.err(format!(
            "<joint name=\"{}\">: lower limit {} > upper limit {}",
            jt.name, l.lower, l.upper
        )));
    } else if l.lower < l.upper {
        // Either bound may be infinite (URDF 1.2 omits them); lower = upper (urdf-rs's default
        // for a missing <limit>) reads as "no position limit".
        Some([l.lower, l.upper])
    } else {
        None
    };
    let positive = |v: f64| (v.is_finite() && v > 0.0).then_some(v);
    Ok(JointLimits {
        position,
        velocity: positive(l.velocity),
        effort: positive(l.effort),
    })
}

/// The robot of a parsed URDF (`source` names it in errors): the chain of joints from `base`
/// (default: the unique root link) to `tip`, fixed joints and side branches merged into the
/// moving links' bodies; the robot's own checks reported as URDF errors.
fn build(
    urdf: &urdf_rs::Robot,
    source: &str,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<Robot> {
    let tree = Tree::new(urdf, source)?;
    if urdf.links.is_empty() {
        return Err(tree.err(
            "<robot> has no <link>: a robot is links joined by <joint>s (see the URDF spec)",
        ));
    }
    let base = base_link(&tree, base)?;
    let path = tree.chain(base, tip)?;
    let on_chain: HashSet<usize> = path.iter().copied().collect();
    let mut chain = Chain {
        tree: &tree,
        on_chain: &on_chain,
        joints: Vec::new(),
        links: Vec::new(),
        bodies: Vec::new(),
        acc: Isometry3::identity(),
    };
    for &j in &path {
        chain.push(&urdf.joints[j])?;
    }
    let Chain {
        joints,
        mut links,
        bodies,
        acc,
        ..
    } = chain;
    if joints.is_empty() {
        return Err(tree.err(format!(
            "no revolute, continuous or prismatic joint between \"{base}\" and the tip"
        )));
    }
    link_inertias(&tree, &mut links, &bodies, &joints)?;
    let name = if urdf.name.is_empty() {
        "urdf"
    } else {
        urdf.name.as_str()
    };
    // the robot's own checks (an inertia that is not positive semi-definite, ...) name the
    // file and the field `urdf`, like every other URDF error
    Robot::new(
        name,
        joints,
        links,
        Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        acc,
    )
    .map_err(|e| match e {
        Error::Task { .. } => tree.err(e),
        other => other,
    })
}

/// The chain's base link: `base` when given (it must be defined), else the unique root link.
fn base_link<'a>(tree: &Tree<'a>, base: Option<&'a str>) -> Result<&'a str> {
    if let Some(b) = base {
        if !tree.link.contains_key(b) {
            return Err(tree.err(format!("base link \"{b}\" is not defined")));
        }
        return Ok(b);
    }
    let roots: Vec<&str> = tree
        .urdf
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !tree.parent_joint.contains_key(n))
        .collect();
    match roots.as_slice() {
        [r] => Ok(*r),
        [] => Err(tree.err("no root link (the joints form a cycle)")),
        _ => Err(tree.err(format!("several root links {roots:?}; give base_link"))),
    }
}

/// The robot's joints and bodies, built joint by joint along the chain.
struct Chain<'t, 'a> {
    tree: &'t Tree<'a>,
    on_chain: &'t HashSet<usize>,
    joints: Vec<Joint>,
    /// one per moving joint, named; the inertia is filled in by [`link_inertias`]
    links: Vec<LinkInertia>,
    /// the rigid body each moving joint carries, in its joint frame
    bodies: Vec<Body>,
    /// fixed transform from the current moving body's frame (or the base) to the current link
    acc: Isometry3<f64>,
}

impl Chain<'_, '_> {
    /// Add joint `jt` of the chain: a fixed joint merges its child link into the current
    /// body (none before the first moving joint) and folds its transform into `acc`; a moving
    /// one starts a new body.
    fn push(&mut self, jt: &urdf_rs::Joint) -> Result<()> {
        let tree = self.tree;
        let child = jt.child.link.as_str();
        let origin = pose(&jt.origin);
        let Some(kind) = joint_kind(tree, jt)? else {
            self.acc *= origin;
            if let Some(b) = self.bodies.last_mut() {
                b.add(&tree.link_body(child, &self.acc)?);
                tree.add_side_branches(child, &self.acc, self.on_chain, b, 0)?;
            }
            return Ok(());
        };
        if jt.mimic.is_some() {
            return Err(tree.err(format!(
                "<joint name=\"{}\">: mimic joints are not supported on the chain",
                jt.name
            )));
        }
        let axis = Vector3::new(jt.axis.xyz[0], jt.axis.xyz[1], jt.axis.xyz[2]);
        if !(axis.iter().all(|x| x.is_finite()) && axis.norm() > 1e-12) {
            return Err(tree.err(format!(
                "<joint name=\"{}\">: axis {:?} must be non-zero",
                jt.name, jt.axis.xyz.0
            )));
        }
        let continuous = jt.joint_type == urdf_rs::JointType::Continuous;
        self.joints.push(Joint {
            name: jt.name.clone(),
            joint_type: kind,
            before: self.acc * origin,
            axis,
            after: Isometry3::identity(),
            limits: joint_limits(tree, jt, continuous)?,
        });
        self.acc = Isometry3::identity();
        let mut b = tree.link_body(child, &self.acc)?;
        tree.add_side_branches(child, &self.acc, self.on_chain, &mut b, 0)?;
        self.bodies.push(b);
        self.links.push(LinkInertia {
            name: child.to_string(),
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        });
        Ok(())
    }
}

/// The robot's joint type of a chain joint: `None` for a fixed one; an error for a type the
/// chain cannot carry (floating, planar, ...).
fn joint_kind(tree: &Tree, jt: &urdf_rs::Joint) -> Result<Option<JointType>> {
    match jt.joint_type {
        urdf_rs::JointType::Fixed => Ok(None),
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
            Ok(Some(JointType::Revolute))
        }
        urdf_rs::JointType::Prismatic => Ok(Some(JointType::Prismatic)),
        ref other => {
            let kind = format!("{other:?}").to_lowercase();
            Err(tree.err(format!(
                "<joint name=\"{}\">: type \"{kind}\" is not supported on the chain (only revolute, continuous, prismatic, fixed)",
                jt.name
            )))
        }
    }
}

/// Each moving link's mass, centre of mass and inertia about it from its merged body; a link
/// with none is an error.
fn link_inertias(
    tree: &Tree,
    links: &mut [LinkInertia],
    bodies: &[Body],
    joints: &[Joint],
) -> Result<()> {
    for ((l, b), jt) in links.iter_mut().zip(bodies).zip(joints) {
        if b.m == 0.0 && b.io.iter().all(|x| *x == 0.0) {
            return Err(tree.err(format!(
                "<link name=\"{}\"> (moved by joint \"{}\") has no inertia: give it an <inertial> with a mass",
                l.name, jt.name
            )));
        }
        let (c, ic) = b.to_com();
        l.mass = b.m;
        l.com = c;
        l.inertia = ic;
    }
    Ok(())
}

impl Robot {
    /// A serial robot from a URDF file: the chain from `base_link` (default: the unique root link)
    /// to `tip_link` (default: the end of the unique chain of moving joints, followed on through a
    /// lone fixed child such as a tool frame). The tip link's frame is the end effector; gravity
    /// is 9.81 m/s² along −z of the base link.
    ///
    /// `Error::task` on field `urdf`, the message naming the file and the element: a missing or
    /// unreadable file, malformed XML, links that do not form a tree, a chain that branches when
    /// no tip is given, an unsupported joint on the chain, a moving link without inertia.
    pub fn from_urdf(
        path: &Path,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> Result<Robot> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::task(
                Location::field("urdf"),
                format!("{source}: cannot read: {e}"),
            )
        })?;
        let robot = Robot::from_urdf_source(&text, &source, base_link, tip_link)?;
        // the absolute path, so that the task rebuilds from any working directory (a pickled
        // task in another process, a task file written elsewhere)
        let absolute = std::fs::canonicalize(path)
            .or_else(|_| std::path::absolute(path))
            .unwrap_or_else(|_| path.to_path_buf());
        Ok(robot.with_origin(RobotSpec {
            urdf: Some(absolute.display().to_string()),
            base_link: base_link.map(str::to_string),
            tip_link: tip_link.map(str::to_string),
            ..RobotSpec::default()
        }))
    }

    /// As [`Robot::from_urdf`], from the URDF text itself (errors name the source `<string>`).
    pub fn from_urdf_str(
        xml: &str,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> Result<Robot> {
        Robot::from_urdf_source(xml, "<string>", base_link, tip_link)
    }

    fn from_urdf_source(
        xml: &str,
        source: &str,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Robot> {
        // before the parser, which recurses per nesting level (a stack overflow is an abort)
        super::xml_shape::check_shape(xml, source)?;
        let urdf = urdf_rs::read_from_string(xml).map_err(|e| {
            Error::task(
                Location::field("urdf"),
                format!("{source}: malformed URDF: {e}"),
            )
        })?;
        build(&urdf, source, base, tip)
    }
}
