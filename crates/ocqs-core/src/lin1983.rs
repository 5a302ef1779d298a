//! The baseline the paper starts from: cubic-spline interval scheduling in the manner of Lin, Chang
//! & Luh (1983). Each joint follows the clamped cubic spline of Appendix A through its via points
//! plus two extra knots (in the first and last intervals, positions derived by A.10/A.11); all
//! joints share the knot times (a constrained path); the interval lengths are optimised for the
//! minimum total time under velocity, acceleration and jerk limits.
//!
//! The optimisation uses the scaling property behind eqs. 18–27: multiplying every interval by c
//! divides velocity, acceleration and jerk by c, c², c³, so for any *shape* of the interval vector
//! the global factor K = max(K1, √K2, ∛K3) (eqs. 14–17 taken over all joints and pieces) makes it
//! exactly feasible, and the total time is K·Σh. What remains is to choose the shape: a
//! deterministic pattern search in log-interval space (single-interval moves and transfers between
//! neighbours, taken when they gain more than 1e-9, halving the step until 1e-7), which copes with the max() kinks that stall gradient
//! methods (Lin et al. used a direct search too; SLSQP on the same formulation does worse on the
//! paper's case: `docs/numerics.md`).

use crate::error::{Error, Location, Result};
use crate::report::{JointRow, MethodOutput};
use crate::spline::{clamped_cubic_spline, ClampedBoundary, CubicSpline};
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::AngleUnit;

/// Smallest step of the pattern search (relative change of an interval).
const MIN_STEP: f64 = 1e-7;
/// A move is taken only when it shortens the total by more than this (relative). With a
/// threshold at rounding level (1e-14) the search could crawl along a flat valley for minutes
/// (a 1-joint, 19-via task: 325 s), never halving its step; gains below 1e-9 are far below
/// anything reported.
const MIN_GAIN: f64 = 1e-9;
/// Safety net on the number of evaluations (each fits and scales every joint's spline).
const MAX_EVALS: usize = 20_000;

/// The spline layout of one task: knots are the via points with one extra knot in the middle of
/// the first and of the last interval (n + 2 knots, n + 1 sub-intervals).
struct Layout<'a> {
    task: &'a Task,
    boundary_zero: bool,
}

impl<'a> Layout<'a> {
    fn new(task: &'a Task) -> Self {
        let zero = |v: &[f64]| v.iter().all(|&x| x == 0.0);
        let boundary_zero = zero(task.start_velocity())
            && zero(task.end_velocity())
            && zero(task.start_acceleration())
            && zero(task.end_acceleration());
        Layout {
            task,
            boundary_zero,
        }
    }

    /// Knot positions of joint j: θ_1, (extra), θ_2 … θ_{n−1}, (extra), θ_n.
    fn knot_positions(&self, j: usize) -> Vec<f64> {
        let q = self.task.joint_via(j);
        let n = q.len();
        let mut p = Vec::with_capacity(n + 2);
        p.push(q[0]);
        p.push(0.0); // derived by A.10
        p.extend_from_slice(&q[1..n - 1]);
        p.push(0.0); // derived by A.11
        p.push(q[n - 1]);
        p
    }

    fn fit(&self, sub: &[f64]) -> Result<Vec<CubicSpline>> {
        let mut times = Vec::with_capacity(sub.len() + 1);
        times.push(0.0);
        for &h in sub {
            times.push(times[times.len() - 1] + h);
        }
        let t = self.task;
        (0..t.n_joints())
            .map(|j| {
                let b = ClampedBoundary {
                    start_velocity: t.start_velocity()[j],
                    start_acceleration: t.start_acceleration()[j],
                    end_velocity: t.end_velocity()[j],
                    end_acceleration: t.end_acceleration()[j],
                };
                // knot times this scheme chose, not the user's: a spline it cannot solve is the
                // scheme's failure on this task (an `Infeasible` naming the joint), not bad input
                clamped_cubic_spline(&times, &self.knot_positions(j), &b).map_err(|e| match e {
                    Error::Task { at, message } => Error::infeasible(
                        Location::field(at.field).joint(j),
                        format!("the Lin 1983 scheme cannot plan this task: {message}"),
                    ),
                    other => other,
                })
            })
            .collect()
    }

    /// K = max over joints and pieces of (K1, √K2, ∛K3), eqs. 14–17 applied globally.
    fn scaling_factor(&self, splines: &[CubicSpline]) -> f64 {
        let lim = self.task.limits();
        let mut k = 0.0f64;
        for (j, s) in splines.iter().enumerate() {
            for (h, c) in s.pieces() {
                let p = Piecewise::new(vec![0.0, h], vec![c]).expect("spline pieces are finite");
                let v = p.extremum(0, 1).max_abs / lim.velocity[j];
                let a = p.extremum(0, 2).max_abs / lim.acceleration[j];
                let jerk = (6.0 * c[3]).abs() / lim.jerk[j];
                k = k.max(v).max(a.sqrt()).max(jerk.cbrt());
            }
        }
        k
    }

    /// The feasible total time of a shape `sub` and the scaled intervals. With zero boundary
    /// conditions one factor is exact; otherwise the preset boundary velocities do not scale, so
    /// the factor is refined until the fitted spline sits on its binding limit.
    fn scaled(&self, sub: &[f64]) -> Result<(f64, Vec<f64>)> {
        let mut h = sub.to_vec();
        for _ in 0..60 {
            let k = self.scaling_factor(&self.fit(&h)?);
            if !(k.is_finite() && k > 0.0) {
                return Err(Error::infeasible(
                    Location::field("intervals"),
                    "no finite scaling factor",
                ));
            }
            h.iter_mut().for_each(|x| *x *= k);
            if self.boundary_zero || (k - 1.0).abs() < 1e-12 {
                break;
            }
        }
        // the loop above converges from below or above; make sure the result is feasible
        let mut k = self.scaling_factor(&self.fit(&h)?);
        let mut guard = 0;
        while k > 1.0 && guard < 60 {
            h.iter_mut().for_each(|x| *x *= k.max(1.0 + 1e-12));
            k = self.scaling_factor(&self.fit(&h)?);
            guard += 1;
        }
        if k > 1.0 + 1e-9 {
            return Err(Error::infeasible(
                Location::field("boundary"),
                "the boundary velocities cannot be met by a clamped spline within the limits",
            ));
        }
        Ok((h.iter().sum(), h))
    }
}

/// The starting shape: each via interval as long as its slowest joint needs at full velocity,
/// the first and last split in halves by the extra knots.
fn initial_shape(task: &Task) -> Vec<f64> {
    let lim = task.limits();
    let q = task.via_points();
    let n = q.len();
    let mut h: Vec<f64> = (0..n - 1)
        .map(|i| {
            (0..task.n_joints())
                .map(|j| (q[i + 1][j] - q[i][j]).abs() / lim.velocity[j])
                .fold(0.0, f64::max)
                .max(1e-3)
        })
        .collect();
    if n == 2 {
        // both extra knots fall in the one interval
        return vec![h[0] / 3.0; 3];
    }
    let (first, last) = (h[0] / 2.0, h[n - 2] / 2.0);
    h[0] = first;
    h.insert(0, first);
    let l = h.len();
    h[l - 1] = last;
    h.push(last);
    h
}

/// Plan with the Lin et al. (1983) scheme. The path is constrained (one knot time per via point).
pub fn plan_lin1983(task: &Task) -> Result<MethodOutput> {
    let layout = Layout::new(task);
    let shape = initial_shape(task);
    let (t0, _) = layout.scaled(&shape)?;
    let mut x: Vec<f64> = shape.iter().map(|h| h.ln()).collect();
    let eval = |x: &[f64]| -> f64 {
        let h: Vec<f64> = x.iter().map(|v| v.exp()).collect();
        layout.scaled(&h).map(|(t, _)| t).unwrap_or(f64::INFINITY)
    };
    let mut best = eval(&x);
    let mut step = 0.5;
    let dim = x.len();
    let mut evals = 0usize;
    while step > MIN_STEP && evals < MAX_EVALS {
        crate::interrupt::check()?;
        let mut improved = false;
        // single-interval moves, then transfers between neighbours
        let mut moves: Vec<(usize, Option<usize>)> = (0..dim).map(|i| (i, None)).collect();
        moves.extend((0..dim.saturating_sub(1)).map(|i| (i, Some(i + 1))));
        for (i, k) in moves {
            for sign in [1.0, -1.0] {
                let mut y = x.clone();
                y[i] += sign * step;
                if let Some(k) = k {
                    y[k] -= sign * step;
                }
                let f = eval(&y);
                evals += 1;
                if f < best * (1.0 - MIN_GAIN) {
                    best = f;
                    x = y;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    let h: Vec<f64> = x.iter().map(|v| v.exp()).collect();
    let (total, h) = layout.scaled(&h)?;
    let splines = layout.fit(&h)?;
    let joints = splines
        .iter()
        .map(|s| {
            let pieces = s.pieces();
            let mut breaks = vec![0.0];
            for (d, _) in &pieces {
                breaks.push(breaks[breaks.len() - 1] + d);
            }
            Piecewise::new(breaks, pieces.into_iter().map(|(_, c)| c).collect())
        })
        .collect::<Result<Vec<_>>>()?;
    // via point i sits at knot i (i = 0), i + 1 (interior) or n + 1 (the last)
    let knots = &splines[0].times;
    let n = task.n_via();
    let via_times: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let k = if i == 0 {
                0
            } else if i == n - 1 {
                n + 1
            } else {
                i + 1
            };
            vec![knots[k]; task.n_joints()]
        })
        .collect();
    let trajectory = Trajectory::new(joints, via_times, AngleUnit::Rad)?;
    let table = (0..task.n_joints())
        .map(|j| JointRow {
            joint: j,
            assumed_time: Some(t0),
            initial_time: Some(t0),
            minimized_time: Some(total),
            compensated_time: Some(total),
            ..JointRow::default()
        })
        .collect();
    Ok(MethodOutput {
        trajectory,
        table,
        stages: vec![
            ("global scaling".into(), t0),
            ("interval optimisation".into(), total),
        ],
        search_history: vec![],
        notes: lin_notes(task, h.len(), t0, total),
    })
}

fn lin_notes(task: &Task, intervals: usize, t0: f64, total: f64) -> Vec<String> {
    let mut notes = vec![format!(
        "Lin et al. 1983: clamped cubic splines through the via points and two extra knots, \
         {intervals} intervals optimised from {t0:.3} s to {total:.3} s"
    )];
    if task.limits().torque.is_some() {
        // the scheme schedules intervals against kinematic limits only (as published)
        notes.push(
            "Lin et al. 1983: torque limits are not part of the scheme and are not honoured here \
             (the verification checks them; method \"strict\" honours them)"
                .to_string(),
        );
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_kinematic_spec;

    #[test]
    fn optimisation_never_loses_to_the_global_scaling_start() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let out = plan_lin1983(&task).unwrap();
        let t0 = out.stages[0].1;
        let t = out.trajectory.duration();
        assert!(t < t0, "optimised {t} vs start {t0}");
        eprintln!("lin1983 on the paper's case: {t0:.3} s -> {t:.3} s");
        // every limit exactly met at the binding one: K of the result is 1
        let layout = Layout::new(&task);
        let h: Vec<f64> = {
            let p = out.trajectory.joint(0).breaks();
            p.windows(2).map(|w| w[1] - w[0]).collect()
        };
        let k = layout.scaling_factor(&layout.fit(&h).unwrap());
        assert!((k - 1.0).abs() < 1e-9, "K = {k}");
    }
}
