//! The OCQS procedure of §III.1–III.7 (`method = "paper"`), one file per stage in the paper's
//! words, and the intermediate [`JointPlan`] the §III.7 torque stage works on.
//!
//! | stage | file |
//! |---|---|
//! | assumed intervals (global scaling, §V / Lin et al. 1983) | [`initial`] |
//! | §III.1 subdivision, eqs. 9–13 | [`subdivide`] |
//! | §III.2 time scaling, eqs. 14–28 | [`scaling`] |
//! | §III.3 interval contraction | [`contraction`] |
//! | §III.4 time compensation, eqs. 29–35 | [`compensation`] |
//! | §III.5 quadratic approximation, eqs. 36–41 | [`quadratic`] |
//! | §III.6 search, eqs. 42–50 | [`search`] |
//! | §III.7 torque scaling, eqs. 53–63 | [`torque_scaling`] |

pub mod compensation;
pub mod contraction;
pub mod initial;
pub mod joint_plan;
pub mod quadratic;
pub mod scaling;
pub mod search;
pub mod subdivide;
pub mod torque_scaling;

pub use joint_plan::{JointPlan, Place};
pub use scaling::CubicPiece;

use crate::error::{Error, Location, Result};
use crate::options::PlanOptions;
use crate::report::{JointRow, MethodOutput, SearchRecord};
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::{AngleUnit, PathMode};

/// Pieces shorter than this (seconds) are dropped when a trajectory is assembled: a window or
/// quadratic of zero length has no motion to carry, and the trajectory's breaks must increase.
const MIN_PIECE: f64 = 1e-12;

/// Everything the stages produced, before the trajectory is assembled.
#[derive(Debug, Clone)]
pub struct PaperPlan {
    /// Assumed intervals h_i (eq. 2 or global scaling).
    pub intervals: Vec<f64>,
    /// Global-scaling passes (0 when the task gave the intervals).
    pub global_passes: usize,
    /// Per joint, after the search (or the initial plan without it), compensated.
    pub joints: Vec<JointPlan>,
    pub table: Vec<JointRow>,
    pub stages: Vec<(String, f64)>,
    pub search_history: Vec<SearchRecord>,
    /// t_add_j of eq. 30 (constrained: the sum of eq. 31).
    #[cfg_attr(not(test), allow(dead_code))] // read by the tests
    pub t_add: Vec<f64>,
}

/// The per-joint bounds of the moved end points: eq. 4 intersected with `options.corridor`.
/// A band that does not hold its end point's unsearched position (so the initial path already
/// leaves the corridor near that via point) is an [`Error::Task`] on `corridor`, naming the joint
/// and the via point of the segment it belongs to.
pub fn search_bounds(task: &Task, options: &PlanOptions) -> Result<Vec<Vec<[f64; 2]>>> {
    let n = task.n_via();
    let movable = subdivide::movable_knots(n);
    let mut out = Vec::with_capacity(task.n_joints());
    if let Some(c) = &options.corridor {
        if c.len() != task.n_joints() {
            return Err(Error::task(
                Location::field("corridor"),
                format!(
                    "needs one row per joint ({}), got {}",
                    task.n_joints(),
                    c.len()
                ),
            ));
        }
    }
    for j in 0..task.n_joints() {
        let pos = subdivide::knot_positions(&task.joint_via(j));
        let limit = task
            .limits()
            .position
            .as_ref()
            .map_or([f64::NEG_INFINITY, f64::INFINITY], |p| p[j]);
        let band = options.corridor.as_ref().map(|c| &c[j]);
        if let Some(band) = band {
            if band.len() != movable.len() {
                return Err(Error::task(
                    Location::field("corridor").joint(j),
                    format!(
                        "needs one [lower, upper] band per moved segment end point ({}), got {}",
                        movable.len(),
                        band.len()
                    ),
                ));
            }
        }
        let mut row = Vec::with_capacity(movable.len());
        for (b, &k) in movable.iter().enumerate() {
            let seg = subdivide::segment_of_end_point(b);
            let mut lo_hi = limit;
            if let Some(band) = band {
                let [lo, hi] = band[b];
                let at = || Location::field("corridor").joint(j).via_point(seg);
                if !(lo.is_finite() && hi.is_finite()) || lo > hi {
                    return Err(Error::task(
                        at(),
                        format!("band {b} must be finite with lower ≤ upper, got [{lo}, {hi}]"),
                    ));
                }
                if pos[k] < lo || pos[k] > hi {
                    return Err(Error::task(
                        at(),
                        format!(
                            "band {b} [{lo}, {hi}] excludes the path near via point {seg}: its \
                             end point of two-cubic segment {seg} lies at {}",
                            pos[k]
                        ),
                    ));
                }
                lo_hi = [lo_hi[0].max(lo), lo_hi[1].min(hi)];
            }
            if lo_hi[0] > lo_hi[1] {
                return Err(Error::infeasible(
                    Location::field("corridor").joint(j).via_point(seg),
                    format!("the search cannot stay in bounds at end point {b} of segment {seg}"),
                ));
            }
            row.push(lo_hi);
        }
        out.push(row);
    }
    Ok(out)
}

/// Run §III.1–III.4 (and §III.6 when `options.search`), without assembling the trajectory.
pub fn plan_stages(task: &Task, options: &PlanOptions) -> Result<PaperPlan> {
    options.validate()?;
    let bounds = search_bounds(task, options)?;
    let (intervals, global_passes) = initial::assumed_intervals(task)?;
    let assumed: f64 = intervals.iter().sum();
    let times = subdivide::knot_times(&intervals);
    let movable = subdivide::movable_knots(task.n_via());
    let lim = task.limits();
    let mut joints = Vec::with_capacity(task.n_joints());
    let mut table = Vec::with_capacity(task.n_joints());
    let mut history = Vec::new();
    let mut initial_max = 0.0f64;
    let mut minimized_max = 0.0f64;
    for j in 0..task.n_joints() {
        let pos = subdivide::knot_positions(&task.joint_via(j));
        let b = initial::boundary(task, j);
        let (v, a, jk) = (lim.velocity[j], lim.acceleration[j], lim.jerk[j]);
        let initial = search::build_segments(&times, &pos, &b, v, a, jk)?;
        let initial_time = search::joint_time(&initial, a);
        let (segments, phases, paths) = if options.search {
            let ctx = search::JointSearch {
                joint: j,
                times: &times,
                positions: &pos,
                boundary: b,
                velocity: v,
                acceleration: a,
                jerk: jk,
                movable: &movable,
                bounds: &bounds[j],
            };
            let out = search::search_joint(&ctx, initial, options.theta_div, options.tol)?;
            history.extend(out.history);
            (out.segments, out.phases, out.searched_paths)
        } else {
            (initial, 0, 0)
        };
        let plan = JointPlan::new(j, a, segments);
        let minimized = plan.total_time();
        initial_max = initial_max.max(initial_time);
        minimized_max = minimized_max.max(minimized);
        table.push(JointRow {
            joint: j,
            assumed_time: Some(assumed),
            initial_time: Some(initial_time),
            search_phases: Some(phases),
            searched_paths: Some(paths),
            minimized_time: Some(minimized),
            compensated_time: None,
            vanished_intervals: Some(plan.vanished_intervals()),
        });
        joints.push(plan);
    }
    let t_add = match options.path {
        PathMode::Constrained => compensation::compensate_constrained(&mut joints),
        PathMode::Unconstrained => compensation::compensate_unconstrained(&mut joints)?,
    };
    let compensated = joints.iter().map(|p| p.total_time()).fold(0.0f64, f64::max);
    for (row, p) in table.iter_mut().zip(&joints) {
        row.compensated_time = Some(p.total_time());
    }
    let stages = vec![
        ("assumed".to_string(), assumed),
        ("initial".to_string(), initial_max),
        ("minimized".to_string(), minimized_max),
        ("compensated".to_string(), compensated),
    ];
    Ok(PaperPlan {
        intervals,
        global_passes,
        joints,
        table,
        stages,
        search_history: history,
        t_add,
    })
}

/// §III.5 and assembly: one joint's windows and quadratic approximations (l = `quad_divisions`
/// sub-intervals each) as a [`Piecewise`], with the instants it passes each via point.
#[cfg(test)]
pub fn assemble_joint(plan: &JointPlan, quad_divisions: usize) -> Result<(Piecewise, Vec<f64>)> {
    let (pw, via_times, _) = assemble_joint_places(plan, quad_divisions)?;
    Ok((pw, via_times))
}

/// As [`assemble_joint`], also returning the [`Place`] each piece of the [`Piecewise`] came from
/// (so the §III.7 stage maps an instant, through `Piecewise::piece_index`, to the window or
/// quadratic that produced it, with the very breaks the trajectory has).
pub fn assemble_joint_places(
    plan: &JointPlan,
    quad_divisions: usize,
) -> Result<(Piecewise, Vec<f64>, Vec<Place>)> {
    let mut breaks = vec![0.0];
    let mut coeffs = Vec::new();
    let mut places = Vec::new();
    let mut t = 0.0;
    let mut via_times = Vec::with_capacity(plan.segments.len());
    let mut push = |p: &CubicPiece, t: &mut f64, place: Place| {
        if p.h >= MIN_PIECE {
            *t += p.h;
            breaks.push(*t);
            coeffs.push(p.c);
            places.push(place);
        }
    };
    for (k, s) in plan.segments.iter().enumerate() {
        via_times.push(t + s.via_time);
        for p in &s.window {
            push(p, &mut t, Place::Segment(k));
        }
        if k < plan.quads.len() {
            let next = &plan.segments[k + 1];
            let pieces = quadratic::approximate_quadratic(
                plan.quads[k].h_quad,
                quad_divisions,
                (s.end_position, s.end_velocity),
                (next.start_position, next.start_velocity),
                plan.joint,
                k,
            )?;
            for p in &pieces {
                push(p, &mut t, Place::Quadratic(k));
            }
        }
    }
    if coeffs.is_empty() {
        return Err(Error::infeasible(
            Location::field("via_points").joint(plan.joint),
            "the joint's plan has no duration left to carry its motion",
        ));
    }
    let pw = Piecewise::new(breaks, coeffs).map_err(|e| {
        Error::infeasible(
            Location::field("trajectory").joint(plan.joint),
            format!("the assembled plan is not a valid piecewise cubic: {e}"),
        )
    })?;
    Ok((pw, via_times, places))
}

/// Assemble the compensated joint plans into a [`Trajectory`] in radians; `via_times[i][j]`.
pub fn assemble_trajectory(plans: &[JointPlan], quad_divisions: usize) -> Result<Trajectory> {
    Ok(assemble_trajectory_places(plans, quad_divisions)?.0)
}

/// As [`assemble_trajectory`], with `places[j][p]`: the [`Place`] piece p of joint j came from.
pub fn assemble_trajectory_places(
    plans: &[JointPlan],
    quad_divisions: usize,
) -> Result<(Trajectory, Vec<Vec<Place>>)> {
    let mut joints = Vec::with_capacity(plans.len());
    let mut per_joint = Vec::with_capacity(plans.len());
    let mut places = Vec::with_capacity(plans.len());
    for p in plans {
        let (pw, vt, pl) = assemble_joint_places(p, quad_divisions)?;
        joints.push(pw);
        per_joint.push(vt);
        places.push(pl);
    }
    let n_via = per_joint.first().map_or(0, |v| v.len());
    let via_times: Vec<Vec<f64>> = (0..n_via)
        .map(|i| per_joint.iter().map(|v| v[i]).collect())
        .collect();
    let trajectory = Trajectory::new(joints, via_times, AngleUnit::Rad).map_err(|e| {
        Error::infeasible(
            Location::field("trajectory"),
            format!("the compensated joints do not form one trajectory: {e}"),
        )
    })?;
    Ok((trajectory, places))
}

/// Plan with the published procedure: §III.1–III.6, then, when the task has a robot and torque
/// limits, the §III.7 local torque scaling ([`torque_scaling`]), whose outcome
/// goes in `notes` and as the stage "torque scaled" in `stages`. Without them the output is that of
/// the kinematic stages alone.
pub fn plan_paper(task: &Task, options: &PlanOptions) -> Result<MethodOutput> {
    let mut plan = plan_stages(task, options)?;
    let mut notes = Vec::new();
    if task.intervals().is_none() {
        notes.push(format!(
            "assumed intervals by global scaling ({} pass{}): total {:.6} s",
            plan.global_passes,
            if plan.global_passes == 1 { "" } else { "es" },
            plan.intervals.iter().sum::<f64>()
        ));
    }
    let trajectory = match torque_scaling::torque_scaling(task, options, &mut plan.joints)? {
        Some((trajectory, report)) => {
            notes.push(report.describe());
            plan.stages
                .push(("torque scaled".to_string(), report.time_after));
            trajectory
        }
        None => assemble_trajectory(&plan.joints, options.quad_divisions)?,
    };
    Ok(MethodOutput {
        trajectory,
        table: plan.table,
        stages: plan.stages,
        search_history: plan.search_history,
        notes,
    })
}

#[cfg(test)]
mod tests;
