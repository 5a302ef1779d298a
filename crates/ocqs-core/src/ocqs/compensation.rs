//! §III.4 (eqs. 29–35): the quadratics between windows and the time compensation that gives every
//! joint the same travelling time.

use super::joint_plan::JointPlan;
use crate::error::Result;
use crate::spline::quadratic_interval;

/// Eq. 29: the interval of a quadratic at the full acceleration θ̈limit between the velocity at the
/// end of one window and the velocity at the start of the next, h_quad = |Δθ̇| / θ̈limit.
pub fn h_quad(v_start: f64, v_end: f64, acceleration_limit: f64) -> f64 {
    (v_end - v_start).abs() / acceleration_limit
}

/// Eq. 30: t_add_j, the time each joint lacks to the slowest one (the paper's "lagging" joints are
/// the faster ones: time can only be added, so every joint is brought up to the slowest).
pub fn t_add(plans: &[JointPlan]) -> Vec<f64> {
    let slowest = plans
        .iter()
        .map(|p| p.total_time())
        .fold(f64::NEG_INFINITY, f64::max);
    plans.iter().map(|p| slowest - p.total_time()).collect()
}

/// §III.4.1, eq. 31 (constrained path): every original interval i must last the same on every
/// joint, so the via points are passed together. Eq. 31 as printed equalises the quadratics only;
/// an interval also holds parts of two windows, whose lengths differ between joints, so we equalise
/// the whole interval durations D_ij: D_i = max_j D_ij and quadratic i of joint j grows by
/// D_i − D_ij (the added time of eq. 31 is their sum). Returns t_add_j.
pub fn compensate_constrained(plans: &mut [JointPlan]) -> Vec<f64> {
    let durations: Vec<Vec<f64>> = plans.iter().map(|p| p.interval_durations()).collect();
    let n_int = durations.first().map_or(0, |d| d.len());
    let mut added = vec![0.0; plans.len()];
    for i in 0..n_int {
        let longest = durations
            .iter()
            .map(|d| d[i])
            .fold(f64::NEG_INFINITY, f64::max);
        for (j, p) in plans.iter_mut().enumerate() {
            let extra = longest - durations[j][i];
            p.quads[i].h_quad += extra;
            added[j] += extra;
        }
    }
    added
}

/// The shares of §III.4.2 for one joint (eqs. 32–35). h*_i (eq. 32) is what quadratic i would need
/// to fit exactly; h_diff,i = h*_i − h_quad,i (eq. 33); h_add = Σ h_diff (eq. 34). Eq. 35 as printed
/// *sets* h_quad,i to the share (h_diff,i / h_add)·t_add, which would throw away the eq. 29 interval;
/// we read it as h_quad,i += share. Only quadratics that need time (h_diff > 0) take a share:
/// a negative h_diff (already too long) or a quadratic with no valid h* (eq. 32 refused) gets none.
/// If no quadratic needs time, t_add is spread equally. Returns the added time per quadratic.
pub fn unconstrained_shares(plan: &JointPlan, t_add: f64) -> Vec<f64> {
    let nq = plan.quads.len();
    if nq == 0 || t_add <= 0.0 {
        return vec![0.0; nq];
    }
    let h_diff: Vec<f64> = (0..nq)
        .map(|i| {
            let (a, b) = (&plan.segments[i], &plan.segments[i + 1]);
            match quadratic_interval(
                a.end_position,
                b.start_position,
                a.end_velocity,
                b.start_velocity,
            ) {
                Ok(h_star) => (h_star - plan.quads[i].h_quad).max(0.0),
                Err(_) => 0.0,
            }
        })
        .collect();
    let h_add: f64 = h_diff.iter().sum();
    if h_add > 0.0 && h_add.is_finite() {
        h_diff.iter().map(|d| d / h_add * t_add).collect()
    } else {
        vec![t_add / nq as f64; nq]
    }
}

/// §III.4.2 (unconstrained path): bring every joint up to the slowest by eqs. 32–35. Returns t_add_j.
pub fn compensate_unconstrained(plans: &mut [JointPlan]) -> Result<Vec<f64>> {
    let add = t_add(plans);
    for (p, &t) in plans.iter_mut().zip(&add) {
        let shares = unconstrained_shares(p, t);
        for (q, s) in p.quads.iter_mut().zip(shares) {
            q.h_quad += s;
        }
    }
    Ok(add)
}
