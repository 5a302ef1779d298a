//! Repeated via points in the fixed-durations solve
//! ([`super::constrained::plan_at_durations`]).
//!
//! Where every joint has the same value at via points i and i+1 (a *repeated* via point), the
//! constrained planners pass both at one instant: a segment of zero duration. A control cycle
//! then gives that segment one cycle, and a segment that short is numerically degenerate for the
//! LP design at fixed durations: its knot states are met to the solver's residual, and the exact
//! re-integration (`polish.rs`) divides that residual by the cube of the segment's pieces, so the
//! jerk it returns can be far beyond the limit. Two ways out, used only where the solve of the
//! whole path fails or cannot be posed:
//!
//! * a segment of duration 0 between equal via points: the second via point is dropped, the rest
//!   solved, and its via instant recorded again (the motion passes both at once);
//! * a segment of duration h > 0 between equal via points: every joint **rests** there for h (the
//!   profile design's rule next to a repeated value, `constrained/profile_design.rs`), and the via points on
//!   either side are solved as separate blocks that end and start at rest. Over a short segment
//!   nothing else is possible anyway: to leave and come back to one value within h a joint's speed
//!   is below `J h² / 4`.

use super::check;
use crate::error::{Error, Result};
use crate::report::{JointRow, MethodOutput};
use crate::task::{BoundarySpec, Task, Timing};
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::AngleUnit;

/// The fixed-durations solve of a whole path without repeated via points.
pub(crate) type Solve<'a> = &'a dyn Fn(&Task, &[f64]) -> Result<MethodOutput>;

/// Per segment, whether every joint has the same value at both its via points.
pub(crate) fn repeated_segments(task: &Task) -> Vec<bool> {
    let q: Vec<Vec<f64>> = (0..task.n_joints()).map(|j| task.joint_via(j)).collect();
    (0..task.n_via() - 1)
        .map(|i| q.iter().all(|qj| qj[i] == qj[i + 1]))
        .collect()
}

/// The motion through `task`'s via points with segment durations `h` (validated by the caller:
/// positive, or 0 on a repeated segment): `solve` on the whole path, and where that fails, or
/// cannot be posed for a zero segment, the repeated via points handled as the module doc says.
pub(crate) fn plan_at_durations_with(task: &Task, h: &[f64], solve: Solve) -> Result<MethodOutput> {
    let repeated = repeated_segments(task);
    if h.contains(&0.0) {
        return without_zero_segments(task, h, &repeated, solve);
    }
    match solve(task, h) {
        Err(e @ Error::Infeasible { .. }) if repeated.contains(&true) => {
            // the whole path's error is the one to report when the blocks fail too
            resting_at_repeated(task, h, &repeated, solve).map_err(|_| e)
        }
        other => other,
    }
}

/// The sub-task of via points `a..=b` (kinematic: no robot, no torque limits, no timing), at rest
/// at an end that is not the task's own.
fn sub_task(task: &Task, a: usize, b: usize) -> Result<Task> {
    let mut spec = task.spec().clone();
    let last = spec.via_points.len() - 1;
    spec.via_points = spec.via_points[a..=b].to_vec();
    spec.intervals = spec.intervals.map(|h| h[a..b].to_vec());
    let bnd = &spec.boundary;
    spec.boundary = BoundarySpec {
        start_velocity: bnd.start_velocity.clone().filter(|_| a == 0),
        start_acceleration: bnd.start_acceleration.clone().filter(|_| a == 0),
        end_velocity: bnd.end_velocity.clone().filter(|_| b == last),
        end_acceleration: bnd.end_acceleration.clone().filter(|_| b == last),
    };
    spec.limits.torque = None;
    spec.robot = None;
    spec.timing = Timing::default();
    Task::with_model(spec, None)
}

/// Zero segments (between equal via points) merged: the later via point of each dropped, the
/// rest planned, and the dropped via points given their partner's instant back.
fn without_zero_segments(
    task: &Task,
    h: &[f64],
    repeated: &[bool],
    solve: Solve,
) -> Result<MethodOutput> {
    let keep: Vec<bool> = std::iter::once(true)
        .chain((0..h.len()).map(|i| !(h[i] == 0.0 && repeated[i])))
        .collect();
    let kept: Vec<usize> = (0..keep.len()).filter(|&i| keep[i]).collect();
    let mut spec = task.spec().clone();
    spec.via_points = kept.iter().map(|&i| spec.via_points[i].clone()).collect();
    spec.intervals = None;
    spec.limits.torque = None;
    spec.robot = None;
    spec.timing = Timing::default();
    let reduced = Task::with_model(spec, None)?;
    let h_kept: Vec<f64> = (0..h.len())
        .filter(|&i| keep[i + 1])
        .map(|i| h[i])
        .collect();
    let mut out = plan_at_durations_with(&reduced, &h_kept, solve)?;
    // each via point at the instant of the last kept one up to it
    let rows = out.trajectory.via_times();
    let mut via_times = Vec::with_capacity(keep.len());
    let mut r = 0;
    for (i, &k) in keep.iter().enumerate() {
        if k && i > 0 {
            r += 1;
        }
        via_times.push(rows[r].clone());
    }
    let joints = out.trajectory.joints().to_vec();
    out.trajectory = Trajectory::new(joints, via_times, out.trajectory.angle_unit())?;
    check(&out.trajectory, task, true)?;
    out.notes.push(format!(
        "{} repeated via point(s) passed at the instant of the one before (segment duration 0)",
        keep.len() - kept.len()
    ));
    Ok(out)
}

/// Every joint at rest through each repeated segment, the via points between them solved as
/// blocks (each by `solve`, at rest where it meets a repeated segment), then joined.
fn resting_at_repeated(
    task: &Task,
    h: &[f64],
    repeated: &[bool],
    solve: Solve,
) -> Result<MethodOutput> {
    let mut instants = vec![0.0];
    for &hi in h {
        instants.push(instants[instants.len() - 1] + hi);
    }
    let nj = task.n_joints();
    let mut breaks: Vec<Vec<f64>> = vec![vec![0.0]; nj];
    let mut coeffs: Vec<Vec<[f64; 4]>> = vec![vec![]; nj];
    let mut notes = vec![];
    let mut a = 0;
    for b in 0..=h.len() {
        if b < h.len() && !repeated[b] {
            continue;
        }
        // via points a..=b are one block
        if b > a {
            let block = solve(&sub_task(task, a, b)?, &h[a..b])?;
            append_block(&mut breaks, &mut coeffs, &block.trajectory, &instants, b);
            notes.extend(block.notes);
        }
        if b < h.len() {
            // the rest through the repeated segment b
            for j in 0..nj {
                coeffs[j].push([task.joint_via(j)[b], 0.0, 0.0, 0.0]);
                breaks[j].push(instants[b + 1]);
            }
        }
        a = b + 1;
    }
    let joints = breaks
        .into_iter()
        .zip(coeffs)
        .map(|(b, c)| Piecewise::new(b, c))
        .collect::<Result<Vec<_>>>()?;
    let via_times = instants.iter().map(|&t| vec![t; nj]).collect();
    let trajectory = Trajectory::new(joints, via_times, AngleUnit::Rad)?;
    check(&trajectory, task, true)?;
    let total = trajectory.duration();
    notes.push(
        "repeated via points: every joint at rest through the segment between two equal via \
         points, the via points between them planned as blocks"
            .to_string(),
    );
    Ok(MethodOutput {
        trajectory,
        table: JointRow::common_total(nj, total),
        stages: vec![(
            "LP design in blocks, rest at repeated via points".into(),
            total,
        )],
        search_history: vec![],
        notes,
    })
}

/// The pieces of `block` (starting at t = 0) appended after `breaks`' last instant, its last break
/// pinned to `instants[b]` (the block's end, as the whole path's sum of durations has it).
fn append_block(
    breaks: &mut [Vec<f64>],
    coeffs: &mut [Vec<[f64; 4]>],
    block: &Trajectory,
    instants: &[f64],
    b: usize,
) {
    for (j, p) in block.joints().iter().enumerate() {
        let offset = *breaks[j].last().expect("starts with 0");
        let n = p.n_pieces();
        breaks[j].extend(p.breaks()[1..n].iter().map(|t| t + offset));
        breaks[j].push(instants[b]);
        coeffs[j].extend_from_slice(p.coeffs());
    }
}
