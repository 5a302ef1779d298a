//! The torque-aware stage of the unconstrained path (issue 14, item 2; beyond the paper).
//!
//! In the unconstrained mode each joint passes its via values at its own instants, but the
//! torque couples the joints at every instant. The kinematic plan's via passages, of all joints
//! together, cut the motion into segments; planned as a **constrained** task through those
//! instants — each joint pinned to its via value where it passes one and to the kinematic plan's
//! position elsewhere — the torque-aware full-space design (`torque_slp.rs`) can reshape every
//! joint between the instants and move the instants themselves. Pinning the positions that are not
//! via values is a restriction (the result is feasible for the task, not its optimum); it keeps
//! the design's structure, whose segments end at fixed positions.
//!
//! The design's motion is then re-integrated between each joint's own via passages
//! (`polish::exact_continuity` on the task, not on the derived one): at the cut's other
//! instants the derived task pinned positions the task does not ask for, and a segment of the
//! cut between two joints' nearly simultaneous passages may hold too few pieces to land on such
//! a pin exactly.
//!
//! **Not in the planner** (an experiment, `examples/bench_torque_design.rs` runs it): its
//! sequential LP takes far longer than the uniform slow-down it would follow (measured in
//! docs/strict.md §5b).

use crate::error::Result;
use crate::strict::polish::exact_continuity;
use crate::strict::slow_repair::checked_or_slowed;
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::{AngleUnit, PathMode};

/// Passages of different joints closer than this (fraction of the duration) share one instant.
const SAME_INSTANT: f64 = 1e-9;

/// One instant of the cut: its time and, per joint, the via point it passes there (if any).
struct Instant {
    t: f64,
    via: Vec<Option<usize>>,
}

/// The instants of every joint's interior via passages in `kin`, with the start and the end;
/// `None` when one joint would pass two via points at one instant.
fn instants(kin: &Trajectory, n_via: usize) -> Option<Vec<Instant>> {
    let nj = kin.n_joints();
    let total = kin.duration();
    let vt = kin.via_times();
    let mut passages: Vec<(f64, usize, usize)> = (1..n_via - 1)
        .flat_map(|i| (0..nj).map(move |j| (i, j)))
        .map(|(i, j)| (vt[i][j], i, j))
        .collect();
    passages.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![Instant {
        t: 0.0,
        via: vec![Some(0); nj],
    }];
    for (t, i, j) in passages {
        let shared = out.len() > 1;
        let last = out.last_mut().expect("the start");
        if shared && t - last.t <= SAME_INSTANT * total {
            if last.via[j].is_some() {
                return None;
            }
            last.via[j] = Some(i);
        } else {
            let mut via = vec![None; nj];
            via[j] = Some(i);
            out.push(Instant { t, via });
        }
    }
    out.push(Instant {
        t: total,
        via: vec![Some(n_via - 1); nj],
    });
    Some(out)
}

/// The unconstrained plan with the torque rows inside the design, from the kinematic
/// unconstrained plan `kin` (radians): `Ok(None)` when the task has no torque limits or the cut
/// is degenerate. The result passes `strict::check` in the unconstrained mode; the torque stage
/// confirms its torque between the design's instants.
pub fn plan_nlp_torque_unconstrained(task: &Task, kin: &Trajectory) -> Result<Option<Trajectory>> {
    if task.limits().torque.is_none() {
        return Ok(None);
    }
    let nj = task.n_joints();
    let Some(cut) = instants(kin, task.n_via()) else {
        return Ok(None);
    };
    let unit = task.angle_unit().to_rad();
    let given = &task.spec().via_points;
    let points: Vec<Vec<f64>> = cut
        .iter()
        .map(|ins| {
            (0..nj)
                .map(|j| match ins.via[j] {
                    Some(i) => given[i][j],
                    None => kin.joint(j).eval(ins.t, 0) / unit,
                })
                .collect()
        })
        .collect();
    let derived = task.with_via_points(points)?;
    let start = Trajectory::new(
        kin.joints().to_vec(),
        cut.iter().map(|ins| vec![ins.t; nj]).collect(),
        AngleUnit::Rad,
    )?;
    let Some(d) = super::torque_slp::design(&derived, &start)? else {
        return Ok(None);
    };
    let raw = super::unpolished(&d)?;
    // each joint's via times: the instants where it passes its via points
    let t_cut: Vec<f64> = raw.via_times().iter().map(|r| r[0]).collect();
    let mut via_times = vec![vec![0.0; nj]; task.n_via()];
    for (k, ins) in cut.iter().enumerate() {
        for (j, v) in ins.via.iter().enumerate() {
            if let Some(i) = v {
                via_times[*i][j] = t_cut[k];
            }
        }
    }
    // re-integrated between each joint's own via passages, on the task (module doc)
    let traj = Trajectory::new(raw.joints().to_vec(), via_times, AngleUnit::Rad)?;
    let polished = exact_continuity(&traj, task)?;
    checked_or_slowed(polished, task, PathMode::Unconstrained).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Piecewise;

    fn traj(via_times: Vec<Vec<f64>>) -> Trajectory {
        let pw = Piecewise::new(vec![0.0, 3.0], vec![[0.0, 1.0, 0.0, 0.0]]).unwrap();
        Trajectory::new(vec![pw.clone(), pw], via_times, AngleUnit::Rad).unwrap()
    }

    /// The cut holds every joint's passages in time order, the passages of two joints at one
    /// instant share it, and one joint passing two via points at one instant is refused.
    #[test]
    fn the_cut_is_every_passage_in_time_order() {
        let t = traj(vec![
            vec![0.0, 0.0],
            vec![2.0, 1.0],
            vec![2.5, 2.0],
            vec![3.0, 3.0],
        ]);
        let cut = instants(&t, 4).unwrap();
        let times: Vec<f64> = cut.iter().map(|c| c.t).collect();
        assert_eq!(times, vec![0.0, 1.0, 2.0, 2.5, 3.0]);
        // at t = 2 both joints pass a via point: joint 1 its first, joint 2 its second
        assert_eq!(cut[2].via, vec![Some(1), Some(2)]);
        assert_eq!(cut[1].via, vec![None, Some(1)]);
        assert_eq!(cut[4].via, vec![Some(3), Some(3)]);
        let degenerate = traj(vec![
            vec![0.0, 0.0],
            vec![1.0, 1.0],
            vec![1.0, 2.0],
            vec![3.0, 3.0],
        ]);
        assert!(instants(&degenerate, 4).is_none());
    }
}
