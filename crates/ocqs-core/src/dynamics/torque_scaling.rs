//! §III.7 (eqs. 53–63): local torque scaling of the OCQS plan.
//!
//! After the kinematic stages, the torque τ = D θ̈ + h + c (eq. 52) is evaluated along the planned
//! trajectory by the independent verifier ([`crate::verify::verify`]: `torque_rate` Hz plus every
//! break, refined around peaks). Where joint j exceeds |τlimit_j| at an instant t, the local factor
//! K* of eq. 56 is computed with the gravity c(θ(t)) there, and every joint's window or quadratic
//! at t is stretched by K* (§III.7.1 via [`JointPlan::scale_segment`], eqs. 18–27 and 58–61;
//! §III.7.2 via [`JointPlan::scale_quadratic`], eqs. 62–63). The joints are then compensated
//! again (§III.4) and the trajectory re-checked, until no torque exceeds its limit or
//! [`MAX_TORQUE_PASSES`] passes have run. See `docs/notes-torque.md` for every reading.

use crate::dynamics::Robot;
use crate::error::{Error, Location, Result};
use crate::ocqs::{assemble_trajectory_places, compensation, JointPlan, Place};
use crate::plan::{PathMode, PlanOptions};
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::verify::{verify, Quantity, VerifyOptions};

/// Fraction of the dynamic headroom |τlimit| − c left unused by each K*: eq. 56 aims exactly at
/// the limit, so any shift of the peak after scaling (the neighbouring quadratics are re-fitted
/// and the joints re-compensated, which eq. 54 does not see) would leave it a hair above and the
/// loop would creep. Aiming at c + (1 − margin)(|τlimit| − c) multiplies K* by 1/√(1 − margin)
/// ≈ 1.005: 0.5 % more time on the scaled places only.
pub const TORQUE_MARGIN: f64 = 0.01;

/// Cap on check–scale–compensate passes; a plan still over a limit after it is returned as it is,
/// and the verification (computed by `plan` on it) reports what is left.
pub const MAX_TORQUE_PASSES: usize = 40;

/// Eqs. 54–57: the local scaling factor K* for a joint whose torque is `tau` at an instant where
/// gravity alone gives `gravity` (c_j of eq. 51), against `limit` (|τlimit_j|).
///
/// Scaling time by K* divides θ̇ by K* and θ̈ by K*², so τ − c (both D θ̈ and the quadratic h term)
/// divides by K*² (eq. 54). Eq. 56 as printed, √((τ − c)/(|τlimit| − c)), holds only for a
/// violation on the positive side; we take the limit on the side s = sign τ of the violation:
/// K*² = s(τ − c) / (|τlimit| − s c), which is eq. 56 for s = +1 and its mirror for s = −1.
/// K* ≥ 1 (eq. 57): a torque within its limit gives 1 (time is never shortened).
///
/// `None` when gravity alone reaches the limit on that side (|τlimit| − s c ≤ 0): no K* can help,
/// since c does not scale.
pub fn local_scaling_factor(tau: f64, gravity: f64, limit: f64) -> Option<f64> {
    let limit = limit.abs();
    let side = if tau < 0.0 { -1.0 } else { 1.0 };
    let headroom = limit - side * gravity;
    if !(headroom > 0.0) {
        return None;
    }
    let excess = side * (tau - gravity);
    if !(excess > headroom) {
        return Some(1.0);
    }
    Some((excess / headroom).sqrt())
}

/// What the stage did, for `MethodOutput.notes` and `stages`.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueScalingReport {
    /// Passes that scaled something (each followed by re-compensation).
    pub passes: usize,
    /// Torque violations found over all passes (one per joint and trajectory piece and pass).
    pub violations_found: usize,
    /// Windows or quadratics scaled, counted once per joint and pass.
    pub places_scaled: usize,
    /// Largest K* applied (1 when nothing was scaled).
    pub max_k_star: f64,
    /// Travelling time before and after the stage (s).
    pub time_before: f64,
    pub time_after: f64,
    /// Torque violations the verifier still reports after the last pass (0 when converged).
    pub remaining: usize,
}

impl TorqueScalingReport {
    /// One line for `MethodOutput.notes`.
    pub fn describe(&self) -> String {
        let outcome = if self.remaining == 0 {
            "every torque within its limit".to_string()
        } else {
            format!(
                "stopped at the cap of {MAX_TORQUE_PASSES} passes with {} torque violation{} left",
                self.remaining,
                if self.remaining == 1 { "" } else { "s" }
            )
        };
        format!(
            "torque scaling (§III.7): {} pass{}, {} violation{} found, {} place{} scaled \
             (max K* {:.4}), {:+.3} s ({:.3} → {:.3} s); {outcome}",
            self.passes,
            if self.passes == 1 { "" } else { "es" },
            self.violations_found,
            if self.violations_found == 1 { "" } else { "s" },
            self.places_scaled,
            if self.places_scaled == 1 { "" } else { "s" },
            self.max_k_star,
            self.time_after - self.time_before,
            self.time_before,
            self.time_after,
        )
    }
}

/// One torque violation turned into a request: stretch every joint's place at `time` by `k_star`.
#[derive(Debug, Clone, Copy)]
struct Request {
    joint: usize,
    time: f64,
    k_star: f64,
}

/// The segments a scaling of `place` stretches (and so whose neighbouring quadratics it re-fits).
fn stretched_segments(place: Place) -> std::ops::RangeInclusive<usize> {
    match place {
        Place::Segment(k) => k..=k,
        // eq. 62: the cubic intervals on both sides of the quadratic are scaled too
        Place::Quadratic(i) => i..=i + 1,
    }
}

/// Stretch `place` of one joint by K* (§III.7.1 or §III.7.2) and re-fit its neighbouring
/// quadratics by eqs. 58–61, never shorter than they were.
///
/// Why the floor: eqs. 58–61 keep a neighbour's acceleration, so a lower junction velocity
/// shortens it. For an exact quadratic that keeps its torque; but the paper's quadratic is the
/// §III.5 approximation, which must still cover the same position gap, and its accelerations grow
/// like gap/h², so a shortened neighbour is the next, worse, violation (measured on the PUMA case:
/// the worst torque ratio went from 1.0e3 to 7.1e3 in one pass, the time from 5.5 s to 86 s).
/// Eq. 57 (K* ≥ 1: scaling never speeds anything up) is read as holding for the neighbours too.
fn scale_place(plan: &mut JointPlan, place: Place, k_star: f64) {
    let before: Vec<f64> = plan.quads.iter().map(|q| q.h_quad).collect();
    match place {
        Place::Segment(k) => plan.scale_segment(k, k_star),
        Place::Quadratic(i) => plan.scale_quadratic(i, k_star),
    }
    for (q, h) in plan.quads.iter_mut().zip(before) {
        q.h_quad = q.h_quad.max(h);
    }
}

/// The via point joint j last passed at `t` (for error messages).
fn via_point_before(traj: &Trajectory, j: usize, t: f64) -> usize {
    traj.via_times()
        .iter()
        .rposition(|row| row[j] <= t)
        .unwrap_or(0)
}

/// "Gravity that alone exceeds a limit anywhere on the path": |c_j(θ(t))| > |τlimit_j| at one of
/// the torque check's instants (`rate` Hz plus every break) is infeasible — c(θ) depends on the
/// path only, which time scaling never changes, so no K* can fix it.
fn check_gravity(traj: &Trajectory, robot: &Robot, limits: &[f64], rate: f64) -> Result<()> {
    let mut times = traj.sample_times(rate)?;
    for p in traj.joints() {
        times.extend_from_slice(p.breaks());
    }
    times.sort_by(f64::total_cmp);
    times.dedup();
    let duration = traj.duration();
    times.retain(|&t| t <= duration);
    let n = traj.n_joints();
    let q = traj.eval_many(&times, 0)?;
    for (s, row) in q.chunks_exact(n).enumerate() {
        let c = robot.try_gravity(row)?;
        for (j, (&cj, &lim)) in c.iter().zip(limits).enumerate() {
            if !(cj.abs() <= lim.abs()) {
                let t = times[s];
                let i = via_point_before(traj, j, t);
                return Err(Error::infeasible(
                    Location::field("torque").joint(j).via_point(i),
                    format!(
                        "gravity alone needs {cj:.4} N·m on joint {j} at t = {t:.6} s (after via \
                         point {i}), beyond its limit {lim} N·m: no time scaling (§III.7, eq. 56) \
                         can bring the torque within it"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// §III.4 again after a scaling: constrained, equal via-to-via interval times (eq. 31 as read in
/// `compensation`); unconstrained, equal totals (eqs. 30, 32–35). Both only add time to
/// quadratics, so the scaled places keep their K*.
fn recompensate(plans: &mut [JointPlan], path: PathMode) -> Result<()> {
    match path {
        PathMode::Constrained => {
            compensation::compensate_constrained(plans);
        }
        PathMode::Unconstrained => {
            compensation::compensate_unconstrained(plans)?;
        }
    }
    Ok(())
}

/// Run the §III.7 stage on compensated joint plans. Returns the final trajectory (radians) and
/// what was done. A no-op returning `Ok(None)` when the task has no robot or no torque limits.
///
/// Errors: [`Error::infeasible`] on `torque` naming the joint, the instant and the via point
/// before it, when gravity alone exceeds the limit on the path; errors of assembly as
/// [`crate::ocqs::assemble_trajectory`].
pub fn torque_scaling(
    task: &Task,
    options: &PlanOptions,
    plans: &mut [JointPlan],
) -> Result<Option<(Trajectory, TorqueScalingReport)>> {
    let (Some(robot), Some(limits)) = (task.robot(), task.limits().torque.as_ref()) else {
        return Ok(None);
    };
    let total = |plans: &[JointPlan]| plans.iter().map(|p| p.total_time()).fold(0.0, f64::max);
    let verify_options = VerifyOptions {
        path: options.path,
        torque_rate: options.torque_rate,
        ..VerifyOptions::default()
    };
    let mut report = TorqueScalingReport {
        passes: 0,
        violations_found: 0,
        places_scaled: 0,
        max_k_star: 1.0,
        time_before: total(plans),
        time_after: total(plans),
        remaining: 0,
    };
    let margin = 1.0 / (1.0 - TORQUE_MARGIN).sqrt();
    loop {
        let (traj, places) = assemble_trajectory_places(plans, options.quad_divisions)?;
        check_gravity(&traj, robot, limits, options.torque_rate)?;
        let v = verify(&traj, task, &verify_options)?;
        let violations: Vec<_> = v
            .violations
            .iter()
            .filter(|x| x.quantity == Quantity::Torque)
            .collect();
        if violations.is_empty() || report.passes == MAX_TORQUE_PASSES {
            report.remaining = violations.len();
            report.time_after = total(plans);
            return Ok(Some((traj, report)));
        }
        report.violations_found += violations.len();
        eprintln!(
            "DBG pass {} T {:.4} viol {} max torque ratio {:?} evals {}",
            report.passes,
            total(plans),
            violations.len(),
            v.max_ratio.get(&Quantity::Torque),
            v.torque_evaluations
        );

        let mut requests = Vec::with_capacity(violations.len());
        for x in &violations {
            let q = traj.eval(x.time, 0)?;
            let c = robot.try_gravity(&q)?;
            let k = local_scaling_factor(x.value, c[x.joint], limits[x.joint]).ok_or_else(|| {
                let i = via_point_before(&traj, x.joint, x.time);
                Error::infeasible(
                    Location::field("torque").joint(x.joint).via_point(i),
                    format!(
                        "gravity alone needs {:.4} N·m on joint {} at t = {:.6} s (after via point \
                         {i}), at or beyond its limit {} N·m on the side of the violation",
                        c[x.joint], x.joint, x.time, limits[x.joint]
                    ),
                )
            })?;
            requests.push(Request {
                joint: x.joint,
                time: x.time,
                k_star: k * margin,
            });
        }
        // largest K* first; ties by time then joint, so the outcome never depends on hash order
        requests.sort_by(|a, b| {
            b.k_star
                .total_cmp(&a.k_star)
                .then(a.time.total_cmp(&b.time))
                .then(a.joint.cmp(&b.joint))
        });

        // every joint's place at the instant, from the pieces of the trajectory just checked:
        // all requests of a pass refer to that trajectory, and scaling never renumbers places
        let mut stretched: Vec<Vec<bool>> =
            plans.iter().map(|p| vec![false; p.segments.len()]).collect();
        for r in &requests {
            for (jj, plan) in plans.iter_mut().enumerate() {
                let piece = traj.joint(jj).piece_index(r.time);
                let place = places[jj][piece];
                let segs = stretched_segments(place);
                // a joint already stretched here in this pass (by a larger K*) waits for the next
                // check: compounding two factors on one window would overshoot
                if segs.clone().any(|k| stretched[jj][k]) {
                    continue;
                }
                scale_place(plan, place, r.k_star);
                for k in segs {
                    stretched[jj][k] = true;
                }
                report.places_scaled += 1;
            }
            report.max_k_star = report.max_k_star.max(r.k_star);
        }
        recompensate(plans, options.path)?;
        report.passes += 1;
    }
}


#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_spec;
    use crate::plan::plan;

    #[test]
    fn explore() {
        {
            let task = Task::new(puma600_spec()).unwrap();
            let p = crate::ocqs::plan_stages(&task, &PlanOptions::default()).unwrap();
            let traj = crate::ocqs::assemble_trajectory(&p.joints, 8).unwrap();
            let robot = task.robot().unwrap();
            let (_, tau) = robot.torques_sampled(&traj, 1000.0).unwrap();
            let mut mx = [0.0f64; 6];
            for row in tau.chunks(6) { for j in 0..6 { mx[j] = mx[j].max(row[j].abs()); } }
            println!("peak |tau| per joint {mx:?}");
        }
        for torque0 in [97.6, 3.0] {
            for path in [PathMode::Unconstrained, PathMode::Constrained] {
                let mut spec = puma600_spec();
                spec.limits.torque.as_mut().unwrap()[0] = torque0;
                let task = Task::new(spec).unwrap();
                let o = PlanOptions { path, ..PlanOptions::default() };
                match plan(&task, &o) {
                    Ok(r) => {
                        println!("{torque0} {path:?}: {:?}", r.notes);
                        println!("  stages {:?}", r.stages);
                        println!("  torque ratio {:?} ok {}", r.verification.max_ratio.get(&Quantity::Torque), r.verification.passed(Quantity::Torque).unwrap());
                    }
                    Err(e) => println!("{torque0} {path:?}: ERR {e}"),
                }
            }
        }
    }
}
