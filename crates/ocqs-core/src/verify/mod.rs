//! The independent verifier: what a trajectory honours, checked exactly on every piece.
//!
//! [`verify`] reads nothing but the [`Trajectory`] and the [`Task`]: no planner state. It checks
//!
//! * the limits of paper §II, eqs. 4–7 (position range, |velocity|, |acceleration|, |jerk|, or
//!   their exact `[lower, upper]` ranges when asymmetric) in closed form on every piece
//!   (`limits`), and continuity of position, velocity and
//!   acceleration at every break;
//! * the via points of eq. 1, each joint passing its values in order, or (constrained path,
//!   §III.4.1) all joints together (`via`);
//! * the boundary velocities and accelerations at t = 0 and t = duration (`limits`);
//! * the torque limits of eq. 8 through the robot's inverse dynamics (eq. 52), sampled and refined
//!   around every peak (`torque`).
//!
//! Tolerances are relative (see [`VerifyOptions::rtol`] and `docs/notes-verify.md`): a limit is
//! broken when |value| > limit · (1 + rtol).

mod limits;
mod torque;
mod via;

use crate::error::{Error, Location, Result};
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::AngleUnit;
use crate::units::PathMode;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// What a violation is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Outside the position range (eq. 4).
    Position,
    /// |θ̇| above its limit (eq. 5), or a jump of the position.
    Velocity,
    /// |θ̈| above its limit (eq. 6), or a jump of the velocity.
    Acceleration,
    /// |θ⃛| above its limit (eq. 7), or a jump of the acceleration.
    Jerk,
    /// |τ| above its limit (eq. 8).
    Torque,
    /// A via point missed (eq. 1), or passed out of order or not together.
    ViaPoint,
    /// A boundary velocity or acceleration not met.
    Boundary,
}

impl Quantity {
    /// Every quantity, in the order of the reports.
    pub const ALL: [Quantity; 7] = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Acceleration,
        Quantity::Jerk,
        Quantity::Torque,
        Quantity::ViaPoint,
        Quantity::Boundary,
    ];
    /// The name the reports use (`"via_point"`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Jerk => "jerk",
            Quantity::Torque => "torque",
            Quantity::ViaPoint => "via_point",
            Quantity::Boundary => "boundary",
        }
    }

    /// The time derivative of the angle this quantity is (0 position … 3 jerk), if it is one.
    pub fn order(self) -> Option<usize> {
        match self {
            Quantity::Position => Some(0),
            Quantity::Velocity => Some(1),
            Quantity::Acceleration => Some(2),
            Quantity::Jerk => Some(3),
            _ => None,
        }
    }

    /// The quantity that is the `order`-th derivative of the angle (0..=3).
    pub fn of_order(order: usize) -> Option<Quantity> {
        match order {
            0 => Some(Quantity::Position),
            1 => Some(Quantity::Velocity),
            2 => Some(Quantity::Acceleration),
            3 => Some(Quantity::Jerk),
            _ => None,
        }
    }

    /// Unit of this quantity when angles are in `unit` (torque in N·m; via points are angles).
    pub fn unit(self, unit: AngleUnit) -> String {
        let a = unit.as_str();
        match self {
            Quantity::Position | Quantity::ViaPoint => a.to_string(),
            Quantity::Velocity => format!("{a}/s"),
            Quantity::Acceleration => format!("{a}/s²"),
            Quantity::Jerk => format!("{a}/s³"),
            Quantity::Torque => "N·m".to_string(),
            // a boundary value's unit is that of the quantity in `Violation::of`
            Quantity::Boundary => String::new(),
        }
    }
}

/// One broken limit: values and limits in the task's angle unit (torque in N·m).
///
/// Conventions (see `docs/notes-verify.md`):
/// * a limit (`Position`, `Velocity`, `Acceleration`, `Jerk`, `Torque`): `time` and signed `value`
///   of the worst point on the piece; `limit` is the bound (for `Position`, and for a velocity,
///   acceleration or jerk given as a `[lower, upper]` range, the end of the range that is
///   crossed, signed; for a magnitude the magnitude);
/// * a discontinuity at a break: a jump of derivative d is reported as derivative d + 1 with
///   `value = inf` (an acceleration jump is infinite jerk, a velocity jump infinite acceleration,
///   a position jump infinite velocity); `of` names the quantity that jumps and `jump` its step
///   (right − left);
/// * `ViaPoint`: `via_point` says which; `limit` is the via value θ_ij, `value` the closest
///   approach (unconstrained path) or the joint's angle at the common instant (constrained path),
///   `time` when that is;
/// * `Boundary`: `of` says velocity or acceleration; `value` is the trajectory's, `limit` the
///   value the task requires.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    /// The joint (0-based).
    pub joint: usize,
    /// What is violated.
    pub quantity: Quantity,
    /// When (seconds): the worst instant of the excursion.
    pub time: f64,
    /// The trajectory's value there (task unit; signed).
    pub value: f64,
    /// The limit it breaks (or the value the task requires).
    pub limit: f64,
    /// For `ViaPoint`: the via point (0-based).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub via_point: Option<usize>,
    /// For `Boundary`: the quantity whose boundary value is wrong; for a discontinuity: the
    /// quantity that jumps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub of: Option<Quantity>,
    /// For a discontinuity: right minus left value of `of` at the break (task unit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jump: Option<f64>,
}

impl Violation {
    fn new(joint: usize, quantity: Quantity, time: f64, value: f64, limit: f64) -> Self {
        Violation {
            joint,
            quantity,
            time,
            value,
            limit,
            via_point: None,
            of: None,
            jump: None,
        }
    }
}

/// Options of [`verify`].
///
/// Built with [`VerifyOptions::new`] and the setters, so code keeps compiling when options are
/// added (`#[non_exhaustive]`).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct VerifyOptions {
    /// Which via-point rule applies (§III.4).
    pub path: PathMode,
    /// Torque is checked at this rate (Hz) plus every break, with local refinement around peaks.
    pub torque_rate: f64,
    /// Relative tolerance: a value within `rtol` of its limit counts as on it. Via points and
    /// continuity use `rtol` relative to the joint's range (or to the limit of the quantity).
    pub rtol: f64,
    /// Added to `rtol` for joint j's velocity, acceleration and jerk limits (`limit_slack[j]`):
    /// the strict planner's own check of a plan made with working limits that far below the
    /// task's (`strict::working_limits`); empty (no slack) for every verification a user sees.
    pub(crate) limit_slack: Vec<[f64; 3]>,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        VerifyOptions {
            path: PathMode::Unconstrained,
            torque_rate: crate::options::DEFAULT_TORQUE_RATE,
            rtol: 1e-9,
            limit_slack: Vec::new(),
        }
    }
}

impl VerifyOptions {
    /// The options a front end gives by name (`path` a name of [`PathMode::NAMES`]), `None`
    /// keeping the default: the one place where the verifier's defaults apply for Python users
    /// as for Rust ones. An unknown path is an [`Error::Task`] on `path`; the values are
    /// checked by [`verify`].
    pub fn from_names(
        path: Option<&str>,
        torque_rate: Option<f64>,
        rtol: Option<f64>,
    ) -> Result<VerifyOptions> {
        let d = VerifyOptions::default();
        Ok(VerifyOptions {
            path: path.map_or(Ok(d.path), PathMode::parse)?,
            torque_rate: torque_rate.unwrap_or(d.torque_rate),
            rtol: rtol.unwrap_or(d.rtol),
            ..d
        })
    }
}

/// A builder: `VerifyOptions::new(PathMode::Constrained).torque_rate(2000.0)`; each setter
/// replaces one field and keeps the others.
impl VerifyOptions {
    /// The defaults, with `path`.
    pub fn new(path: PathMode) -> Self {
        VerifyOptions {
            path,
            ..VerifyOptions::default()
        }
    }
    /// Sets [`VerifyOptions::path`].
    pub fn path(mut self, path: PathMode) -> Self {
        self.path = path;
        self
    }
    /// Sets [`VerifyOptions::torque_rate`] (Hz).
    pub fn torque_rate(mut self, torque_rate: f64) -> Self {
        self.torque_rate = torque_rate;
        self
    }
    /// Sets [`VerifyOptions::rtol`].
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.rtol = rtol;
        self
    }
}

/// Where the largest ratio of one quantity is.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Worst {
    /// max |value| / limit.
    pub ratio: f64,
    /// The joint where it is.
    pub joint: usize,
    /// When (seconds).
    pub time: f64,
}

/// The verdict (serialisable: the Python glue converts it through serde; quantities as their
/// [`Quantity::as_str`] names).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Verification {
    /// Nothing violated.
    pub ok: bool,
    /// The worst point of each excursion: at most one per (joint, quantity, run of adjacent
    /// pieces over the limit) — per (joint, via point) for `ViaPoint` — sorted by time.
    pub violations: Vec<Violation>,
    /// max over joints and time of |value| / limit, per quantity checked (for a `[lower, upper]`
    /// range, value / the bound on its side). For `Position` the ratio
    /// is |q − centre| / half-width of the range (1 on a bound); for `ViaPoint` the miss
    /// |q − θ_ij| / joint range and for `Boundary` |error| / limit of that quantity (feasible
    /// while ≤ rtol); a jump gives inf.
    pub max_ratio: BTreeMap<Quantity, f64>,
    /// Where each `max_ratio` is attained.
    pub worst: BTreeMap<Quantity, Worst>,
    /// `per_joint[j][q]`: the ratio of `max_ratio` restricted to joint j.
    pub per_joint: Vec<BTreeMap<Quantity, f64>>,
    /// `passages[i][j]`: the instant the verifier found joint j passing via point i (for a missed
    /// via point, the instant reported in its violation). Independent of `Trajectory::via_times`.
    pub passages: Vec<Vec<f64>>,
    /// The unit of the values in `violations` (the task's).
    pub angle_unit: AngleUnit,
    /// Inverse-dynamics evaluations spent on the torque check (0 when there is none).
    pub torque_evaluations: usize,
    /// `binding[i]`: what sets the pace of segment i (from via point i to i + 1, each joint
    /// between its own passages): the joint and quantity with the largest ratio there.
    pub binding: Vec<Binding>,
}

/// The limit closest to binding in one segment of a trajectory: the joint and the quantity
/// (velocity, acceleration, jerk or torque) whose |value| / limit is largest between the
/// segment's via passages. A ratio of 1 means the limit is reached there; well below 1, no limit
/// sets the segment's duration alone (the via points, the other segments or the planner do).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Binding {
    /// The segment: from via point `segment` to `segment + 1`.
    pub segment: usize,
    /// 0-based joint.
    pub joint: usize,
    /// Velocity, acceleration, jerk or torque.
    pub quantity: Quantity,
    /// Largest |value| / limit of that quantity in the segment.
    pub ratio: f64,
}

/// The quantities a segment's binding is chosen among.
const PACE: [Quantity; 4] = [
    Quantity::Velocity,
    Quantity::Acceleration,
    Quantity::Jerk,
    Quantity::Torque,
];

impl Verification {
    /// The verdict on one quantity: checked and without violations.
    pub fn passed(&self, q: Quantity) -> Option<bool> {
        self.max_ratio
            .get(&q)
            .map(|_| !self.violations.iter().any(|v| v.quantity == q))
    }
}

/// What every check reads: the trajectory, the task's limits converted to the trajectory's unit,
/// and the tolerances. Reported numbers go back to the task's unit through `to_task`.
struct Context<'a> {
    traj: &'a Trajectory,
    task: &'a Task,
    opts: &'a VerifyOptions,
    n_joints: usize,
    /// Multiply an angle (or derivative) in the trajectory's unit by this for the task's unit.
    to_task: f64,
    /// Multiply an angle in the trajectory's unit by this for radians (dynamics).
    to_rad: f64,
    /// `[lower, upper]` of velocity, acceleration and jerk (index `order − 1`) per joint, in the
    /// trajectory's unit (`[-m, m]` for a magnitude).
    ranges: [Vec<[f64; 2]>; 3],
    /// Whether the task gave that quantity as ranges (then a violation reports the bound it
    /// crosses, signed; else the magnitude).
    ranged: [bool; 3],
    position: Option<Vec<[f64; 2]>>,
    /// `via[i][j]` in the trajectory's unit.
    via: Vec<Vec<f64>>,
    /// The joint's range (trajectory unit): tolerance scale of via points and position jumps.
    range_scale: Vec<f64>,
}

impl<'a> Context<'a> {
    fn new(traj: &'a Trajectory, task: &'a Task, opts: &'a VerifyOptions) -> Result<Self> {
        let n_joints = task.n_joints();
        if traj.n_joints() != n_joints {
            return Err(Error::task(
                Location::field("trajectory"),
                format!("has {} joints but the task has {n_joints}", traj.n_joints()),
            ));
        }
        if !traj.via_times().is_empty() && traj.via_times().len() != task.n_via() {
            return Err(Error::task(
                Location::field("via_times"),
                format!(
                    "has {} rows but the task has {} via points",
                    traj.via_times().len(),
                    task.n_via()
                ),
            ));
        }
        if !(opts.rtol.is_finite() && opts.rtol >= 0.0) {
            return Err(Error::task(
                Location::field("rtol"),
                format!("must be finite and ≥ 0, got {}", opts.rtol),
            ));
        }
        if !(opts.torque_rate.is_finite() && opts.torque_rate > 0.0) {
            return Err(Error::task(
                Location::field("torque_rate"),
                format!("must be > 0 Hz, got {}", opts.torque_rate),
            ));
        }
        // The user's own numbers (task unit) scaled once; the factor is exactly 1 when the units
        // agree, so a trajectory in the task's unit is compared with the very numbers given.
        let (traj_k, task_k) = (traj.angle_unit().to_rad(), task.angle_unit().to_rad());
        let to_traj = task_k / traj_k;
        let spec = task.spec();
        let conv = |v: &[f64]| v.iter().map(|x| x * to_traj).collect::<Vec<_>>();
        let position = spec
            .limits
            .position
            .as_ref()
            .map(|p| p.iter().map(|&[a, b]| [a * to_traj, b * to_traj]).collect());
        let via: Vec<Vec<f64>> = spec.via_points.iter().map(|r| conv(r)).collect();
        let range_scale = (0..n_joints)
            .map(|j| {
                let (lo, hi) = via.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
                    (a.0.min(r[j]), a.1.max(r[j]))
                });
                let width = position
                    .as_ref()
                    .map_or(0.0, |p: &Vec<[f64; 2]>| p[j][1] - p[j][0]);
                // rounding scales with |θ| too; 1 rad floors it for a joint that does not move
                (hi - lo)
                    .max(width)
                    .max(lo.abs())
                    .max(hi.abs())
                    .max(1.0 / traj_k)
            })
            .collect();
        Ok(Context {
            traj,
            task,
            opts,
            n_joints,
            to_task: traj_k / task_k,
            to_rad: traj_k,
            ranges: [1, 2, 3].map(|order| {
                spec.limits
                    .ranges(order)
                    .iter()
                    .map(|&[lo, hi]| [lo * to_traj, hi * to_traj])
                    .collect()
            }),
            ranged: [
                spec.limits.velocity_range.is_some(),
                spec.limits.acceleration_range.is_some(),
                spec.limits.jerk_range.is_some(),
            ],
            position,
            via,
            range_scale,
        })
    }

    /// The largest magnitude the limit on the `order`-th derivative (1..=3) of joint j admits,
    /// trajectory unit: the scale of tolerances.
    fn limit(&self, order: usize, j: usize) -> f64 {
        let [lo, hi] = self.ranges[order - 1][j];
        (-lo).max(hi)
    }

    /// The range of the `order`-th derivative (1..=3) of joint j, trajectory unit.
    fn range(&self, order: usize, j: usize) -> [f64; 2] {
        self.ranges[order - 1][j]
    }

    /// The limit a violation of the `order`-th derivative of joint j on the side of `value`
    /// reports, in the task's unit: the magnitude when one was given, else the bound crossed.
    fn reported_limit(&self, order: usize, j: usize, value: f64) -> f64 {
        let [lo, hi] = self.task.spec().limits.ranges(order)[j];
        match (self.ranged[order - 1], value < 0.0) {
            (false, _) => hi,
            (true, true) => lo,
            (true, false) => hi,
        }
    }

    /// Tolerance of "equal angles" for joint j (trajectory unit).
    fn angle_tol(&self, j: usize) -> f64 {
        self.opts.rtol * self.range_scale[j]
    }

    /// Is a ratio over its limit of 1?
    fn over(&self, ratio: f64) -> bool {
        !(ratio <= 1.0 + self.opts.rtol)
    }

    /// Is joint j's ratio of the `order`-th derivative (1 velocity, 2 acceleration, 3 jerk) over
    /// its limit of 1, with that joint's limit slack?
    fn over_limit(&self, ratio: f64, j: usize, order: usize) -> bool {
        let slack = self
            .opts
            .limit_slack
            .get(j)
            .and_then(|s| s.get(order - 1))
            .copied()
            .unwrap_or(0.0);
        !(ratio <= 1.0 + self.opts.rtol + slack)
    }
}

/// Key that keeps at most one violation per (joint, quantity, piece or via point).
type Key = (usize, Quantity, usize);

/// Gathers ratios and violations; keeps the worst violation per [`Key`].
struct Collector {
    worst: BTreeMap<Quantity, Worst>,
    per_joint: Vec<BTreeMap<Quantity, f64>>,
    violations: BTreeMap<Key, (f64, Violation)>,
    /// `cuts[j]`: joint j's passages of the interior via points, in order (set by [`Self::segments`]).
    cuts: Vec<Vec<f64>>,
    /// `pace[(i · joints + j) · 4 + q]`: the largest ratio of `PACE[q]` of joint j in segment i.
    pace: Vec<f64>,
}

/// NaN (a broken model or input) counts as the worst possible ratio, never as fine.
fn sane(ratio: f64) -> f64 {
    if ratio.is_nan() {
        f64::INFINITY
    } else {
        ratio
    }
}

impl Collector {
    fn new(n_joints: usize) -> Self {
        Collector {
            worst: BTreeMap::new(),
            per_joint: vec![BTreeMap::new(); n_joints],
            violations: BTreeMap::new(),
            cuts: vec![Vec::new(); n_joints],
            pace: Vec::new(),
        }
    }

    /// Segment the time axis of every joint at its passages (`[i][j]`, via points in order), so
    /// that each ratio recorded from now on also counts towards its segment's binding.
    fn segments(&mut self, passages: &[Vec<f64>]) {
        let (n, nj) = (passages.len(), self.per_joint.len());
        if n < 2 {
            return;
        }
        self.cuts = (0..nj)
            .map(|j| passages[1..n - 1].iter().map(|row| row[j]).collect())
            .collect();
        self.pace = vec![0.0; (n - 1) * nj * PACE.len()];
    }

    /// Count `ratio` of `q` at `time` towards the binding of its segment (also called per
    /// piece and per sample by the checks that hand the collector only a joint's worst).
    fn pace_ratio(&mut self, q: Quantity, joint: usize, time: f64, ratio: f64) {
        let (Some(k), false) = (PACE.iter().position(|p| *p == q), self.pace.is_empty()) else {
            return;
        };
        let cuts = &self.cuts[joint];
        let seg = cuts.partition_point(|c| *c <= time).min(cuts.len());
        let at = (seg * self.per_joint.len() + joint) * PACE.len() + k;
        if ratio > self.pace[at] {
            self.pace[at] = ratio;
        }
    }

    /// Per segment, the (joint, quantity) of the largest ratio.
    fn binding(&self) -> Vec<Binding> {
        let nj = self.per_joint.len();
        let per_seg = nj * PACE.len();
        if per_seg == 0 {
            return Vec::new();
        }
        self.pace
            .chunks(per_seg)
            .enumerate()
            .map(|(segment, c)| {
                let (at, ratio) =
                    c.iter()
                        .copied()
                        .enumerate()
                        .fold((0, -1.0), |b, (i, r)| if r > b.1 { (i, r) } else { b });
                Binding {
                    segment,
                    joint: at / PACE.len(),
                    quantity: PACE[at % PACE.len()],
                    ratio,
                }
            })
            .collect()
    }

    /// Declare a quantity checked (ratio 0 until something larger is seen).
    fn checked(&mut self, q: Quantity) {
        self.worst.entry(q).or_default();
        for m in &mut self.per_joint {
            m.entry(q).or_insert(0.0);
        }
    }

    fn ratio(&mut self, q: Quantity, joint: usize, time: f64, ratio: f64) {
        let ratio = sane(ratio);
        self.pace_ratio(q, joint, time, ratio);
        let w = self.worst.entry(q).or_default();
        if ratio > w.ratio {
            *w = Worst { ratio, joint, time };
        }
        let p = self.per_joint[joint].entry(q).or_insert(0.0);
        if ratio > *p {
            *p = ratio;
        }
    }

    /// Record a violation under `key`, keeping the worse one of a pair.
    fn violate(&mut self, index: usize, ratio: f64, v: Violation) {
        let ratio = sane(ratio);
        self.ratio(v.quantity, v.joint, v.time, ratio);
        let key = (v.joint, v.quantity, index);
        match self.violations.get(&key) {
            Some((r, _)) if *r >= ratio => {}
            _ => {
                self.violations.insert(key, (ratio, v));
            }
        }
    }

    fn has(&self, joint: usize, q: Quantity, index: usize) -> bool {
        self.violations.contains_key(&(joint, q, index))
    }

    fn finish(
        self,
        passages: Vec<Vec<f64>>,
        unit: AngleUnit,
        torque_evaluations: usize,
    ) -> Verification {
        let binding = self.binding();
        // One excursion over a limit usually spans adjacent pieces (a velocity peak across the
        // end of a ramp and the cruise): keep the worst of each run of adjacent pieces, so the
        // list has one line per excursion. Keys sort by (joint, quantity, piece).
        let mut kept: Vec<(Key, f64, Violation)> = Vec::new();
        for (key, (ratio, v)) in self.violations {
            let merges = key.1 != Quantity::ViaPoint && key.1 != Quantity::Boundary;
            match kept.last_mut() {
                Some((last, r, w))
                    if merges && (last.0, last.1) == (key.0, key.1) && last.2 + 1 == key.2 =>
                {
                    last.2 = key.2;
                    if ratio > *r {
                        *r = ratio;
                        *w = v;
                    }
                }
                _ => kept.push((key, ratio, v)),
            }
        }
        let mut violations: Vec<Violation> = kept.into_iter().map(|(_, _, v)| v).collect();
        violations.sort_by(|a, b| {
            a.time
                .total_cmp(&b.time)
                .then(a.joint.cmp(&b.joint))
                .then(a.quantity.cmp(&b.quantity))
                .then(a.via_point.cmp(&b.via_point))
        });
        Verification {
            binding,
            ok: violations.is_empty(),
            violations,
            max_ratio: self.worst.iter().map(|(q, w)| (*q, w.ratio)).collect(),
            worst: self.worst,
            per_joint: self.per_joint,
            passages,
            angle_unit: unit,
            torque_evaluations,
        }
    }
}

/// Verify `traj` against `task`: limits (eqs. 4–7) exactly per piece, continuity, via points
/// (eq. 1) in order or together (`opts.path`), boundary values, and torque (eq. 8) when the task
/// has a robot and torque limits. The trajectory may be in either angle unit; violations are
/// reported in the task's.
pub fn verify(traj: &Trajectory, task: &Task, opts: &VerifyOptions) -> Result<Verification> {
    verify_with(traj, task, opts, true)
}

/// [`verify`] without the torque check: the kinematic verdict (limits, continuity, via points,
/// boundary values), as the strict planner checks its own outputs (`strict::check`) at every
/// stage; `plan` then runs the whole [`verify`] on what it returns.
pub(crate) fn verify_kinematics(
    traj: &Trajectory,
    task: &Task,
    opts: &VerifyOptions,
) -> Result<Verification> {
    verify_with(traj, task, opts, false)
}

fn verify_with(
    traj: &Trajectory,
    task: &Task,
    opts: &VerifyOptions,
    with_torque: bool,
) -> Result<Verification> {
    let ctx = Context::new(traj, task, opts)?;
    let mut col = Collector::new(ctx.n_joints);
    // the passages first: they cut each joint's time axis into the segments of `binding`
    let passages = via::check_via_points(&ctx, &mut col);
    col.segments(&passages);
    limits::check_limits(&ctx, &mut col);
    limits::check_continuity(&ctx, &mut col);
    limits::check_boundary(&ctx, &mut col);
    let evaluations = if with_torque {
        torque::check_torque(&ctx, &mut col)?
    } else {
        0
    };
    Ok(col.finish(passages, task.angle_unit(), evaluations))
}

/// A ratio as a person reads it: 4 decimals near 1, scientific when tiny, `inf` for a jump.
fn fmt_ratio(r: f64) -> String {
    if r.is_infinite() {
        "inf".to_string()
    } else if r == 0.0 {
        "0".to_string()
    } else if (1e-3..1e6).contains(&r) {
        format!("{r:.4}")
    } else {
        format!("{r:.2e}")
    }
}

/// A number with up to 6 significant digits.
fn fmt_num(x: f64) -> String {
    if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    } else {
        format!("{x:.5e}")
    }
}

/// How many violations the summary lists before "… and N more".
const SHOWN_VIOLATIONS: usize = 5;

impl Violation {
    /// One line, in `unit` (the task's angle unit).
    pub fn describe(&self, unit: AngleUnit) -> String {
        let head = format!("t = {} s  joint {}", fmt_num(self.time), self.joint);
        let q = self.quantity;
        match (q, self.of, self.jump) {
            (_, Some(of), Some(jump)) => format!(
                "{head}  {}: {} jumps by {} {}",
                q.as_str(),
                of.as_str(),
                fmt_num(jump),
                of.unit(unit)
            ),
            (Quantity::ViaPoint, ..) => format!(
                "{head}  via point {} missed: at {} instead of {} {}",
                self.via_point.map_or("?".to_string(), |i| i.to_string()),
                fmt_num(self.value),
                fmt_num(self.limit),
                unit.as_str()
            ),
            (Quantity::Boundary, of, _) => {
                let of = of.unwrap_or(Quantity::Velocity);
                format!(
                    "{head}  boundary {} {} instead of {} {}",
                    of.as_str(),
                    fmt_num(self.value),
                    fmt_num(self.limit),
                    of.unit(unit)
                )
            }
            (Quantity::Position, ..) => format!(
                "{head}  position {} beyond {} {}",
                fmt_num(self.value),
                fmt_num(self.limit),
                unit.as_str()
            ),
            // the lower end of a range (asymmetric limits): signed value and bound
            _ if self.limit < 0.0 => format!(
                "{head}  {} {} < {} {} (×{})",
                q.as_str(),
                fmt_num(self.value),
                fmt_num(self.limit),
                q.unit(unit),
                fmt_ratio(self.value / self.limit)
            ),
            _ => format!(
                "{head}  |{}| {} > {} {} (×{})",
                q.as_str(),
                fmt_num(self.value.abs()),
                fmt_num(self.limit),
                q.unit(unit),
                fmt_ratio(self.value.abs() / self.limit)
            ),
        }
    }
}

impl fmt::Display for Verification {
    /// A table read at a glance: per quantity the worst ratio, where it is, and the verdict; then
    /// the first few violations.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.ok {
            writeln!(f, "verification ✓ every check passed")?;
        } else {
            writeln!(
                f,
                "verification ✗ {} violation{}",
                self.violations.len(),
                if self.violations.len() == 1 { "" } else { "s" }
            )?;
        }
        writeln!(
            f,
            "  {:<13} {:>11} {:>15} {:>12}",
            "quantity", "worst ratio", "joint (0-based)", "time (s)"
        )?;
        for (q, w) in &self.worst {
            let verdict = if self.passed(*q) == Some(true) {
                "✓"
            } else {
                "✗"
            };
            writeln!(
                f,
                "  {:<13} {:>11} {:>15} {:>12}  {verdict}",
                q.as_str(),
                fmt_ratio(w.ratio),
                w.joint,
                fmt_num(w.time)
            )?;
        }
        for v in self.violations.iter().take(SHOWN_VIOLATIONS) {
            writeln!(f, "  {}", v.describe(self.angle_unit))?;
        }
        if self.violations.len() > SHOWN_VIOLATIONS {
            writeln!(
                f,
                "  … and {} more",
                self.violations.len() - SHOWN_VIOLATIONS
            )?;
        }
        Ok(())
    }
}
