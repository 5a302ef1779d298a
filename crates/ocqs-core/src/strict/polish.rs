//! Exact continuity for a piecewise-constant-jerk trajectory that comes from a numerical solver.
//!
//! The LP design (`constrained/lp_design.rs`) returns knot states `(p, v, a)` and jerks that satisfy the
//! transition equalities only to the solver's residual (~1e-9). The verifier treats any step in
//! position, velocity or acceleration above `rtol = 1e-9` of its scale as an infinite derivative,
//! so such a residual can fail it. Here each joint is **re-integrated** from its exact start state
//! with the solver's jerks, so continuity holds by construction, and the drift that integration
//! accumulates over a segment is removed by the least-norm change of that segment's jerks that
//! lands exactly on the target state at its end (the via value, the solver's velocity and
//! acceleration there; the task's boundary values at the end). The change is of the order of the
//! residual, far inside the LP's `TIGHTEN` margin; `strict::check` re-checks every limit anyway.

use crate::error::{Error, Location, Result};
use crate::numeric::tolerance::ROUNDING_RTOL;
use crate::task::Task;
use crate::trajectory::{poly_eval, Piecewise, Trajectory};
use nalgebra::{Matrix3, Vector3};

/// The effect on the end state `(p, v, a)` of a segment of a unit jerk change on a piece of
/// duration `tau` followed by `rest` seconds (pieces integrate `a += u τ`, `v += a τ + u τ²/2`, ...).
fn influence(tau: f64, rest: f64) -> Vector3<f64> {
    Vector3::new(
        tau.powi(3) / 6.0 + tau * tau * rest / 2.0 + tau * rest * rest / 2.0,
        tau * tau / 2.0 + tau * rest,
        tau,
    )
}

/// State after `tau` seconds of constant jerk `u` from `(p, v, a)`.
fn advance(s: Vector3<f64>, u: f64, tau: f64) -> Vector3<f64> {
    Vector3::new(
        s[0] + s[1] * tau + s[2] * tau * tau / 2.0 + u * tau.powi(3) / 6.0,
        s[1] + s[2] * tau + u * tau * tau / 2.0,
        s[2] + u * tau,
    )
}

/// Re-integrate one joint (radians) through its segments `[seg[i], seg[i+1])` (break indices).
fn polish_joint(
    p: &Piecewise,
    seg: &[usize],
    via: &[f64],
    start: Vector3<f64>,
    end_va: (f64, f64),
) -> Result<Piecewise> {
    let (b, c) = (p.breaks(), p.coeffs());
    let mut coeffs = Vec::with_capacity(c.len());
    let mut s = start;
    let last = seg.len() - 2;
    for (i, w) in seg.windows(2).enumerate() {
        let (lo, hi) = (w[0], w[1]);
        let mut u: Vec<f64> = (lo..hi).map(|k| 6.0 * c[k][3]).collect();
        let tau: Vec<f64> = (lo..hi).map(|k| b[k + 1] - b[k]).collect();
        // the target at the segment's end: the via value exactly; velocity and acceleration the
        // mean of the solver's two one-sided values there (the task's at the very end)
        let (v_t, a_t) = if i == last {
            end_va
        } else {
            let hl = b[hi] - b[hi - 1];
            (
                0.5 * (poly_eval(&c[hi - 1], hl, 1) + poly_eval(&c[hi], 0.0, 1)),
                0.5 * (poly_eval(&c[hi - 1], hl, 2) + poly_eval(&c[hi], 0.0, 2)),
            )
        };
        let target = Vector3::new(via[i + 1], v_t, a_t);
        let reach = |u: &[f64]| {
            u.iter()
                .zip(&tau)
                .fold(s, |st, (&uk, &t)| advance(st, uk, t))
        };
        let err = target - reach(&u);
        if u.len() >= 3 {
            let mut rest = 0.0;
            let mut cols = vec![Vector3::zeros(); u.len()];
            for k in (0..u.len()).rev() {
                cols[k] = influence(tau[k], rest);
                rest += tau[k];
            }
            let gram: Matrix3<f64> = cols.iter().map(|m| m * m.transpose()).sum();
            let y = gram.lu().solve(&err).ok_or_else(|| {
                Error::infeasible(
                    Location::field("via_points").via_point(i + 1),
                    "internal: singular correction of the LP's jerks",
                )
            })?;
            for (uk, m) in u.iter_mut().zip(&cols) {
                *uk += m.dot(&y);
            }
        }
        for (&uk, &t) in u.iter().zip(&tau) {
            coeffs.push([s[0], s[1], s[2] / 2.0, uk / 6.0]);
            s = advance(s, uk, t);
        }
        // land exactly on the via value (the correction already put it within rounding)
        s[0] = via[i + 1];
    }
    Piecewise::new(b.to_vec(), coeffs)
}

/// `traj` (radians, constrained: one via instant per via point, each a break of every joint)
/// re-integrated so that position, velocity and acceleration are continuous by construction and
/// the via and boundary values are met exactly (module doc).
pub fn exact_continuity(traj: &Trajectory, task: &Task) -> Result<Trajectory> {
    let n = task.n_via();
    let mut joints = Vec::with_capacity(task.n_joints());
    for (j, p) in traj.joints().iter().enumerate() {
        let b = p.breaks();
        let mut seg = Vec::with_capacity(n);
        for (i, row) in traj.via_times().iter().enumerate() {
            let t = row[j];
            let k = b.partition_point(|&x| x < t - ROUNDING_RTOL * t.abs().max(1.0));
            if k >= b.len() || (b[k] - t).abs() > ROUNDING_RTOL * t.abs().max(1.0) {
                return Err(Error::infeasible(
                    Location::field("via_times").via_point(i).joint(j),
                    "internal: a via instant is not a break of the LP trajectory",
                ));
            }
            seg.push(k);
        }
        let via = task.joint_via(j);
        let start = Vector3::new(
            via[0],
            task.start_velocity()[j],
            task.start_acceleration()[j],
        );
        let end = (task.end_velocity()[j], task.end_acceleration()[j]);
        joints.push(polish_joint(p, &seg, &via, start, end)?);
    }
    Trajectory::new(joints, traj.via_times().to_vec(), traj.angle_unit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn influence_matches_a_finite_difference_of_the_integration() {
        let s = Vector3::new(0.3, -0.2, 0.5);
        let (u, tau, rest) = (0.7, 0.4, 1.3);
        let run = |u: f64| advance(advance(s, u, tau), 0.0, rest);
        let fd = (run(u + 1e-3) - run(u - 1e-3)) / 2e-3;
        assert!(
            (fd - influence(tau, rest)).norm() < 1e-9,
            "{fd} vs {}",
            influence(tau, rest)
        );
    }
}
