//! The assumed intervals: given by a task planner (eq. 2), or, as in the paper's §V, found by a
//! global scaling in the manner of Lin, Chang & Luh (1983).

use super::scaling::{limit_ratios, CubicPiece};
use super::subdivide::{knot_positions, knot_times};
use crate::error::{Error, Location, Result};
use crate::spline::{clamped_cubic_spline, ClampedBoundary};
use crate::task::Task;

/// How many times the global factor is re-applied at most. With zero boundary velocities and
/// accelerations the spline is time-scale covariant and one pass lands on K = 1; non-zero boundary
/// values are not scaled with time, so the refit moves a little and we repeat.
const MAX_GLOBAL_PASSES: usize = 30;

/// The clamped spline of §III.1 for joint `j` through the subdivided points.
pub fn joint_spline_pieces(
    task: &Task,
    j: usize,
    times: &[f64],
    positions: &[f64],
) -> Result<Vec<CubicPiece>> {
    let b = boundary(task, j);
    let s = clamped_cubic_spline(times, positions, &b)?;
    Ok(s.pieces()
        .into_iter()
        .map(|(h, c)| CubicPiece { h, c })
        .collect())
}

/// Boundary conditions of joint `j` (A.9–A.12).
pub fn boundary(task: &Task, j: usize) -> ClampedBoundary {
    ClampedBoundary {
        start_velocity: task.start_velocity()[j],
        start_acceleration: task.start_acceleration()[j],
        end_velocity: task.end_velocity()[j],
        end_acceleration: task.end_acceleration()[j],
    }
}

/// The global factor: eqs. 14–17 applied to every cubic piece of every joint's spline at once.
pub fn global_scaling_factor(task: &Task, intervals: &[f64]) -> Result<f64> {
    let times = knot_times(intervals);
    let lim = task.limits();
    let mut k = 0.0f64;
    for j in 0..task.n_joints() {
        let pos = knot_positions(&task.joint_via(j));
        let pieces = joint_spline_pieces(task, j, &times, &pos)?;
        let r = limit_ratios(&pieces, lim.velocity[j], lim.acceleration[j], lim.jerk[j]);
        k = k.max(r.scaling_factor());
    }
    Ok(k)
}

/// The assumed intervals h_i and the number of global-scaling passes (0 when the task gives them).
///
/// Start (our choice; the paper does not give its own): h_i = max_j |θ_{i+1,j} − θ_{i,j}| / θ̇limit_j,
/// the time the slowest joint needs at full speed. An interval in which no joint moves gets the
/// mean of the others (it still has to be passed). Then fit every joint's clamped spline through
/// the subdivided points, take the global K of eqs. 14–17 and multiply every h_i by it.
pub fn assumed_intervals(task: &Task) -> Result<(Vec<f64>, usize)> {
    if let Some(h) = task.intervals() {
        return Ok((h.to_vec(), 0));
    }
    let n = task.n_via();
    let via = task.via_points();
    let v = &task.limits().velocity;
    let mut h: Vec<f64> = (0..n - 1)
        .map(|i| {
            (0..task.n_joints())
                .map(|j| (via[i + 1][j] - via[i][j]).abs() / v[j])
                .fold(0.0, f64::max)
        })
        .collect();
    let moving: Vec<f64> = h.iter().copied().filter(|&x| x > 0.0).collect();
    let fill = if moving.is_empty() {
        // no joint moves between any via points: only non-zero boundary values could need time
        1.0
    } else {
        moving.iter().sum::<f64>() / moving.len() as f64
    };
    for x in h.iter_mut() {
        if *x <= 0.0 {
            *x = fill;
        }
    }
    let mut passes = 0;
    let mut last_gap = f64::INFINITY;
    for _ in 0..MAX_GLOBAL_PASSES {
        let k = global_scaling_factor(task, &h)?;
        passes += 1;
        if !(k > 0.0 && k.is_finite()) {
            return Err(Error::task(
                Location::field("via_points"),
                "no joint moves anywhere (all via points coincide and the boundary values are zero): \
                 there is nothing to plan",
            ));
        }
        // Boundary values that do not scale with time can make the passes diverge (a fixed start
        // acceleration overshoots further the longer the first interval): stop at the first pass
        // that does not bring K closer to 1. These are only the assumed intervals; §III.2 scales
        // every segment onto its limits afterwards.
        let gap = (k - 1.0).abs();
        if passes > 1 && gap >= last_gap {
            break;
        }
        last_gap = gap;
        for x in h.iter_mut() {
            *x *= k;
        }
        if gap < 1e-12 {
            break;
        }
    }
    Ok((h, passes))
}
