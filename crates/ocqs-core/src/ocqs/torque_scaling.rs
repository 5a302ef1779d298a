//! §III.7 (eqs. 53–63): local torque scaling of the OCQS plan.
//!
//! After the kinematic stages, the torque τ = D θ̈ + h + c (eq. 52) is evaluated along the planned
//! trajectory by the independent verifier ([`crate::verify::verify`]: `torque_rate` Hz plus every
//! break, refined around peaks). Where joint j exceeds |τlimit_j| at an instant t, the local factor
//! K* of eq. 56 is computed with the gravity c(θ(t)) there, and every joint's window or quadratic
//! at t is stretched by K* (§III.7.1 via [`JointPlan::scale_segment`], eqs. 18–27 and 58–61;
//! §III.7.2 via [`JointPlan::scale_quadratic`], eqs. 62–63). The stretches act on the plans before
//! §III.4, which are compensated afresh and re-checked, until no torque exceeds its limit. The
//! local result is held to the classical global scaling the paper argues against (whole input
//! stretched by the worst K*, exact by eq. 54): when the local passes would take longer, or do not
//! converge within [`MAX_TORQUE_PASSES`], the stage takes the global scaling and says so.
//! Gravity that alone exceeds a limit is [`Error::Infeasible`]. Every reading of the paper is in
//! `docs/paper-notes.md`, section "§III.7 torque scaling".

use super::{assemble_trajectory_places, compensation, JointPlan, Place};
use crate::error::{Error, Location, Result};
use crate::options::PlanOptions;
use crate::task::{InverseDynamics, Task};
use crate::trajectory::Trajectory;
use crate::units::PathMode;
use crate::verify::{verify, Quantity, Verification, VerifyOptions};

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
/// `None` when gravity alone exceeds the limit (|c| > |τlimit|: as K* grows τ tends to c, which
/// does not scale), or sits exactly on it on the side of a violation (only K* = ∞ would do).
pub fn local_scaling_factor(tau: f64, gravity: f64, limit: f64) -> Option<f64> {
    let limit = limit.abs();
    if gravity.is_nan() || gravity.abs() > limit {
        return None;
    }
    if tau.abs() <= limit {
        return Some(1.0);
    }
    let side = tau.signum();
    let headroom = limit - side * gravity;
    if headroom.is_nan() || headroom <= 0.0 {
        return None;
    }
    // s(τ − c) = |τ| − s c > |τlimit| − s c = headroom > 0, so K* > 1
    let excess = side * (tau - gravity);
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
    /// `Some(K)` when the local passes gave way to the global scaling of the whole input by K
    /// (they would have taken longer, or did not converge within [`MAX_TORQUE_PASSES`]).
    pub global_factor: Option<f64>,
}

impl TorqueScalingReport {
    /// One line for `MethodOutput.notes`.
    pub fn describe(&self) -> String {
        let mut outcome = match self.global_factor {
            None => String::new(),
            Some(k) => format!(
                "local scaling would have taken longer than (or not converged within \
                 {MAX_TORQUE_PASSES} passes of) the global scaling, so the whole trajectory was \
                 stretched by K = {k:.4} instead; "
            ),
        };
        if self.remaining == 0 {
            outcome.push_str("every torque within its limit");
        } else {
            outcome.push_str(&format!(
                "{} torque violation{} left",
                self.remaining,
                if self.remaining == 1 { "" } else { "s" }
            ));
        }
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
/// like gap/h², so a shortened neighbour is the next, worse, violation (on the PUMA case, see
/// `docs/paper-notes.md`, "§III.7 torque scaling").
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
fn check_gravity(
    traj: &Trajectory,
    robot: &dyn InverseDynamics,
    limits: &[f64],
    rate: f64,
) -> Result<()> {
    let times = traj.check_times(rate)?;
    let n = traj.n_joints();
    let q = traj.eval_many(&times, 0)?;
    for (s, row) in q.chunks_exact(n).enumerate() {
        let c = robot.gravity(row)?;
        for (j, (&cj, &lim)) in c.iter().zip(limits).enumerate() {
            if cj.is_nan() || cj.abs() > lim.abs() {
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

/// K* for every torque violation of `v` on `traj` (eq. 56 with the gravity there), or the
/// `Infeasible` error of a violation that gravity alone makes hopeless.
fn requests_of(
    traj: &Trajectory,
    v: &Verification,
    robot: &dyn InverseDynamics,
    limits: &[f64],
) -> Result<Vec<Request>> {
    let mut requests = Vec::new();
    for x in v
        .violations
        .iter()
        .filter(|x| x.quantity == Quantity::Torque)
    {
        let q = traj.eval(x.time, 0)?;
        let c = robot.gravity(&q)?;
        let k = local_scaling_factor(x.value, c[x.joint], limits[x.joint]).ok_or_else(|| {
            let i = via_point_before(traj, x.joint, x.time);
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
            k_star: k,
        });
    }
    // largest K* first; ties by time then joint, so the outcome never depends on hash order
    requests.sort_by(|a, b| {
        b.k_star
            .total_cmp(&a.k_star)
            .then(a.time.total_cmp(&b.time))
            .then(a.joint.cmp(&b.joint))
    });
    Ok(requests)
}

/// Every window and quadratic of every joint stretched by `k`: the whole trajectory time-scaled
/// uniformly (θ̇ ÷ k, θ̈ ÷ k², positions and via points kept, a constrained path still
/// constrained), for which eq. 54 holds exactly at every instant.
fn globally_scaled(plans: &[JointPlan], k: f64) -> Vec<JointPlan> {
    plans
        .iter()
        .map(|p| {
            let mut p = p.clone();
            for s in &mut p.segments {
                *s = s.time_scaled(k);
            }
            for q in &mut p.quads {
                q.h_quad *= k;
            }
            p
        })
        .collect()
}

/// Relative margin on the global factor: eq. 54 is exact for a uniform scaling, so only rounding
/// (and the verifier's 1e-9 tolerance) needs room.
const GLOBAL_MARGIN: f64 = 1e-6;

/// Cap on rounds of the global fallback (each multiplies the factor by the K* still needed).
const MAX_GLOBAL_ROUNDS: usize = 8;

/// Run the §III.7 stage on compensated joint plans. Returns the final trajectory (radians) and
/// what was done; `plans` become the final plans. A no-op returning `Ok(None)` when the task has
/// no robot or no torque limits.
///
/// Local scaling (§III.7.1/§III.7.2) runs pass after pass. Its result is accepted only while it
/// is shorter than the classical global scaling the paper argues against (the whole input
/// stretched by the worst K* of the first check, which eq. 54 makes exactly feasible): a pass
/// that would reach that time, or the cap of [`MAX_TORQUE_PASSES`], gives way to the global
/// scaling, and the report says so.
///
/// Errors: [`Error::infeasible`] on `torque` naming the joint, the instant and the via point
/// before it, when gravity alone exceeds the limit on the path; errors of assembly as
/// [`crate::ocqs::assemble_trajectory`].
pub fn torque_scaling(
    task: &Task,
    options: &PlanOptions,
    plans: &mut [JointPlan],
) -> Result<Option<(Trajectory, TorqueScalingReport)>> {
    let (Some(robot), Some(limits)) = (task.inverse_dynamics(), task.limits().torque.as_ref())
    else {
        return Ok(None);
    };
    let total = |plans: &[JointPlan]| plans.iter().map(|p| p.total_time()).fold(0.0, f64::max);
    let verify_options = VerifyOptions {
        path: options.path,
        torque_rate: options.torque_rate,
        ..VerifyOptions::default()
    };
    let check = |plans: &[JointPlan]| -> Result<(Trajectory, Vec<Vec<Place>>, Vec<Request>)> {
        let (traj, places) = assemble_trajectory_places(plans, options.quad_divisions)?;
        check_gravity(&traj, robot, limits, options.torque_rate)?;
        let v = verify(&traj, task, &verify_options)?;
        let requests = requests_of(&traj, &v, robot, limits)?;
        Ok((traj, places, requests))
    };
    let input = plans.to_vec();
    let time_before = total(&input);
    let mut report = TorqueScalingReport {
        passes: 0,
        violations_found: 0,
        places_scaled: 0,
        max_k_star: 1.0,
        time_before,
        time_after: time_before,
        remaining: 0,
        global_factor: None,
    };
    let margin = 1.0 / (1.0 - TORQUE_MARGIN).sqrt();
    // The stage works on the plans as §III.3/§III.6 left them, before §III.4 (their quadratics
    // at eq. 29): scaling a compensated quadratic would multiply the time compensation added to
    // it by K* too, and that time is not what breaks the torque. Every pass compensates a copy
    // afresh; with nothing to scale that copy is exactly the stage's input.
    let mut base: Vec<JointPlan> = input
        .iter()
        .map(|p| JointPlan::new(p.joint, p.acceleration_limit, p.segments.clone()))
        .collect();
    let mut global_time = f64::INFINITY;
    let mut k_first = 1.0;
    loop {
        crate::interrupt::check()?;
        let mut compensated = base.clone();
        recompensate(&mut compensated, options.path)?;
        let t = total(&compensated);
        if t >= global_time {
            break;
        }
        let (traj, places, requests) = check(&compensated)?;
        if requests.is_empty() {
            report.time_after = t;
            plans.clone_from_slice(&compensated);
            return Ok(Some((traj, report)));
        }
        if report.passes == 0 {
            k_first = requests[0].k_star;
            global_time = k_first * time_before;
        }
        if report.passes == MAX_TORQUE_PASSES {
            break;
        }
        report.violations_found += requests.len();
        // every joint's place at the instant, from the pieces of the trajectory just checked:
        // all requests of a pass refer to that trajectory, and scaling never renumbers places
        let mut stretched: Vec<Vec<bool>> =
            base.iter().map(|p| vec![false; p.segments.len()]).collect();
        for r in &requests {
            let k_star = r.k_star * margin;
            for (jj, plan) in base.iter_mut().enumerate() {
                let piece = traj.joint(jj).piece_index(r.time);
                let place = places[jj][piece];
                let segs = stretched_segments(place);
                // a joint already stretched here in this pass (by a larger K*) waits for the next
                // check: compounding two factors on one window would overshoot
                if segs.clone().any(|k| stretched[jj][k]) {
                    continue;
                }
                scale_place(plan, place, k_star);
                for k in segs {
                    stretched[jj][k] = true;
                }
                report.places_scaled += 1;
            }
            report.max_k_star = report.max_k_star.max(k_star);
        }
        report.passes += 1;
    }

    // the global scaling of the input: exact by eq. 54, re-checked (the verifier's refined peaks
    // may sit a hair above the first check's) and multiplied by what is still needed
    let mut k = k_first;
    let mut round = 0;
    loop {
        crate::interrupt::check()?;
        let factor = k * (1.0 + GLOBAL_MARGIN);
        let scaled = globally_scaled(&input, factor);
        let (traj, _, requests) = check(&scaled)?;
        round += 1;
        report.global_factor = Some(factor);
        report.time_after = total(&scaled);
        report.remaining = requests.len();
        plans.clone_from_slice(&scaled);
        match requests.first() {
            Some(r) if round < MAX_GLOBAL_ROUNDS => k = factor * r.k_star,
            _ => return Ok(Some((traj, report))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::{puma600_kinematic_spec, puma600_spec};
    use crate::options::Method;
    use crate::plan::{plan, PlanResult};
    use crate::units::AngleUnit;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    /// The PUMA 600 case of Tables 1–2 with the torque limit of joint `j` replaced.
    fn puma_with_torque(j: usize, limit: f64) -> Task {
        let mut spec = puma600_spec();
        spec.limits.torque.as_mut().unwrap()[j] = limit;
        Task::new(spec).unwrap()
    }

    fn options(path: PathMode) -> PlanOptions {
        PlanOptions {
            path,
            ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
        }
    }

    /// Torques along `r`'s trajectory from the robot's inverse dynamics at `rate` Hz plus every
    /// break (the stage's own numbers are not used): (times, radians positions, torques).
    fn dense_torques(task: &Task, traj: &Trajectory, rate: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut t = traj.sample_times(rate).unwrap();
        for p in traj.joints() {
            t.extend_from_slice(p.breaks());
        }
        t.sort_by(f64::total_cmp);
        t.dedup();
        t.retain(|&x| x <= traj.duration());
        let robot = task.robot().unwrap();
        let tau = robot.torques_along(traj, &t).unwrap();
        let q = traj.to_unit(AngleUnit::Rad).eval_many(&t, 0).unwrap();
        (t, q, tau)
    }

    fn stage(r: &PlanResult, name: &str) -> Option<f64> {
        r.stages.iter().find(|(n, _)| n == name).map(|&(_, t)| t)
    }

    #[test]
    fn local_scaling_factor_hand_values() {
        // eq. 56 on the positive side: (10 − 2) / (6 − 2) = 2, K* = √2
        let k = local_scaling_factor(10.0, 2.0, 6.0).unwrap();
        assert!(close(k, 2f64.sqrt()), "{k}");
        // and eq. 54 with that K* lands exactly on the limit
        assert!(close((10.0 - 2.0) / (k * k) + 2.0, 6.0));
        // the mirror on the negative side: −(−10 − 2) / (6 + 2) = 1.5
        let k = local_scaling_factor(-10.0, 2.0, 6.0).unwrap();
        assert!(close(k, 1.5f64.sqrt()), "{k}");
        assert!(close((-10.0 - 2.0) / (k * k) + 2.0, -6.0));
        // no gravity: K* = √(|τ| / |τlimit|)
        assert!(close(local_scaling_factor(12.0, 0.0, 3.0).unwrap(), 2.0));
        // the limit is read as |τlimit| (eq. 55)
        assert_eq!(
            local_scaling_factor(10.0, 2.0, -6.0),
            local_scaling_factor(10.0, 2.0, 6.0)
        );
        // within the limit (on it included): eq. 57, K* = 1, time is never shortened
        for (tau, c) in [(5.0, 2.0), (-6.0, 2.0), (6.0, -3.0), (0.0, 0.0), (1.0, 5.0)] {
            assert_eq!(local_scaling_factor(tau, c, 6.0), Some(1.0), "{tau} {c}");
        }
        // gravity alone beyond the limit, or on it on the violation's side: no K* helps
        for (tau, c) in [
            (10.0, 7.0),
            (-10.0, -7.0),
            (7.0, -8.0),
            (-7.5, 6.5),
            (8.0, 6.0),
        ] {
            assert_eq!(local_scaling_factor(tau, c, 6.0), None, "{tau} {c}");
        }
    }

    #[test]
    fn local_scaling_factor_is_at_least_one_and_reaches_the_limit() {
        // a fixed linear congruential sequence: many (τ, c, limit) without a random crate
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..10_000 {
            let limit = 0.1 + 100.0 * next();
            let c = (2.0 * next() - 1.0) * 1.2 * limit;
            let tau = (2.0 * next() - 1.0) * 5.0 * limit;
            match local_scaling_factor(tau, c, limit) {
                Some(k) => {
                    assert!(k >= 1.0, "K* = {k} for τ {tau} c {c} limit {limit}");
                    let new = (tau - c) / (k * k) + c; // eq. 54
                    assert!(new.abs() <= limit * (1.0 + 1e-12), "{new} > {limit}");
                    if tau.abs() > limit {
                        // the least K* that does it: the limit is met exactly
                        assert!((new.abs() - limit).abs() <= 1e-9 * limit);
                    }
                }
                None => assert!(c.abs() > limit || tau.abs() > limit, "{tau} {c} {limit}"),
            }
        }
    }

    /// The case: PUMA 600 (Tables 1–2) with joint 1's torque limit at 3 N·m. Joint 1's
    /// axis is vertical, so gravity gives it nothing and only the motion can break its limit.
    #[test]
    fn puma_joint1_limit_3nm_is_met() {
        const LIMIT: f64 = 3.0;
        let task = puma_with_torque(0, LIMIT);
        let kinematic = Task::new(puma600_kinematic_spec()).unwrap();
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            // the stage's checks at 200 Hz plus every break (debug builds are slow; the scaled
            // trajectory is far longer than the unscaled one, so this is still dense)
            let o = PlanOptions {
                torque_rate: 200.0,
                ..options(path)
            };
            let unscaled = plan(&kinematic, &o).unwrap();
            let r = plan(&task, &o).unwrap();
            let t0 = unscaled.duration;
            let t1 = r.duration;
            // the stage ran after the kinematic stages and says what it did
            assert!(close(stage(&r, "compensated").unwrap(), t0), "{path:?}");
            assert!(close(stage(&r, "torque scaled").unwrap(), t1), "{path:?}");
            let note = r
                .notes
                .iter()
                .find(|n| n.starts_with("torque scaling (§III.7)"))
                .expect("a note of the stage");
            assert!(note.contains("every torque within its limit"), "{note}");

            // independently of the stage: inverse dynamics densely along the result
            let (_, _, tau) = dense_torques(&task, &r.trajectory, 1000.0);
            let peak = tau
                .chunks_exact(6)
                .map(|row| row[0].abs())
                .fold(0.0, f64::max);
            assert!(
                peak <= LIMIT * (1.0 + 1e-6),
                "{path:?}: peak |τ1| {peak} N·m"
            );
            // every other limit the unscaled plan met is still met, the via points included
            for q in [
                crate::verify::Quantity::ViaPoint,
                crate::verify::Quantity::Torque,
            ] {
                assert_eq!(r.verification.passed(q), Some(true), "{path:?} {q:?}");
            }

            // Only as much longer as needed. Lower: the unscaled plan breaks the limit, so some
            // time must be added. Upper: the classical global scaling (§III.7: "a global value
            // for K* over the trajectories of all joints"): stretching the whole unscaled
            // trajectory uniformly by K_glob = max over t and j of eq. 56 scales τ − c by 1/K_glob²
            // everywhere (eq. 54 holds exactly for a uniform scaling) and so meets every limit in
            // K_glob·T0. The local procedure exists to beat that ("inefficient in terms of time");
            // a result above it would mean the local stretches, re-fits and re-compensation cost
            // more than the blunt remedy (the stage itself falls back to it when its local passes
            // would reach it). K_glob here comes from samples at 10 kHz, the stage's from the
            // verifier's refined peaks, which may lie a hair higher: hence the 1e-3 slack.
            let (_, q, tau) = dense_torques(&task, &unscaled.trajectory, 10_000.0);
            let robot = task.robot().unwrap();
            let limits = task.limits().torque.clone().unwrap();
            let mut k_glob = 1.0f64;
            for (qs, ts) in q.chunks_exact(6).zip(tau.chunks_exact(6)) {
                let c = robot.gravity(qs);
                for j in 0..6 {
                    k_glob = k_glob.max(local_scaling_factor(ts[j], c[j], limits[j]).unwrap());
                }
            }
            assert!(k_glob > 1.0, "the unscaled plan must break the limit");
            assert!(t1 > t0, "{path:?}: {t1} ≤ {t0}");
            assert!(
                t1 <= k_glob * t0 * (1.0 + 1e-3),
                "{path:?}: {t1} > K_glob {k_glob} × {t0}"
            );
            println!(
                "{path:?}: T {t0:.4} → {t1:.4} s (global scaling {:.4} s, K_glob {k_glob:.4}), \
                 peak |τ1| {peak:.4} N·m; {note}",
                k_glob * t0
            );
        }
    }

    #[test]
    fn gravity_beyond_a_limit_is_infeasible_naming_the_joint() {
        // joint 2 (index 1) carries the upper arm: far more than 1 N·m of gravity anywhere
        let task = puma_with_torque(1, 1.0);
        let err = plan(
            &task,
            &PlanOptions::new(Method::Paper, PathMode::Unconstrained),
        )
        .unwrap_err();
        let Error::Infeasible { at, message } = &err else {
            panic!("expected Infeasible, got {err}");
        };
        assert_eq!(at.field, "torque");
        assert_eq!(at.joint, Some(1));
        assert!(at.via_point.is_some(), "{err}");
        assert!(
            message.contains("joint 1") && message.contains("t = "),
            "{message}"
        );
        assert!(message.contains("gravity"), "{message}");
    }

    #[test]
    fn generous_torque_limits_leave_the_plan_unchanged() {
        // Table 2's limits are NOT generous for this plan (its §III.5 quadratics break them by
        // orders of magnitude, docs/results.md), so "generous" is 10× the peak |τ_j| of the
        // kinematic plan, sampled densely
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            let o = options(path);
            let without = plan(&Task::new(puma600_kinematic_spec()).unwrap(), &o).unwrap();
            let reference = Task::new(puma600_spec()).unwrap();
            let (_, _, tau) = dense_torques(&reference, &without.trajectory, 2000.0);
            let mut peak = [0.0f64; 6];
            for row in tau.chunks_exact(6) {
                for j in 0..6 {
                    peak[j] = peak[j].max(row[j].abs());
                }
            }
            let mut spec = puma600_spec();
            spec.limits.torque = Some(peak.iter().map(|p| 10.0 * p).collect());
            let with = plan(&Task::new(spec).unwrap(), &o).unwrap();
            assert_eq!(with.trajectory, without.trajectory, "{path:?}");
            assert_eq!(with.duration, without.duration);
            let after = stage(&with, "torque scaled").expect("the stage ran");
            assert!(
                close(after, without.duration),
                "{after} {}",
                without.duration
            );
            assert_eq!(stage(&without, "torque scaled"), None);
            assert!(
                with.notes.iter().any(|n| n.contains("0 passes")),
                "{:?}",
                with.notes
            );
            assert_eq!(
                with.verification.passed(crate::verify::Quantity::Torque),
                Some(true)
            );
        }
    }

    #[test]
    fn no_robot_or_no_torque_limits_is_a_no_op() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let mut plans = crate::ocqs::plan_stages(
            &task,
            &PlanOptions::new(Method::Paper, PathMode::Unconstrained),
        )
        .unwrap()
        .joints;
        let before = plans.clone();
        assert!(torque_scaling(
            &task,
            &PlanOptions::new(Method::Paper, PathMode::Unconstrained),
            &mut plans
        )
        .unwrap()
        .is_none());
        assert_eq!(plans, before);
    }
}
