//! Torque limits in the strict planner (paper §III.7, eqs. 51–57), applied after a path mode has
//! produced a kinematically feasible trajectory.
//!
//! The scaling law: playing a piece of motion `k` times slower divides θ̇ by k and θ̈ by k², so
//! the torque τ = D θ̈ + h + c (eq. 52) becomes (τ − c)/k² + c (eqs. 53–54); the least k that
//! brings a violation on the side of sign s = sign(τ) back to the limit is
//! K* = √(s(τ − c) / (|τlimit| − s c)) (eq. 56, with the sign the paper leaves implicit), and
//! K* ≥ 1 (eq. 57) because slowing never breaks the kinematic limits. When s·c ≥ |τlimit|,
//! gravity alone exceeds the limit at that configuration and no slowing helps: `Infeasible`.
//!
//! - Constrained path, and the fallback of the unconstrained one: a **global uniform time
//!   scaling** t → k t of the whole trajectory. It keeps the geometric path, so eq. 54 is exact
//!   and k is the largest K* along the path; it is exact kinematically only when every boundary
//!   velocity and acceleration is zero (otherwise they would be divided by k, k²).
//! - Unconstrained path: **local run slowing**, the paper's local scaling (§III.7, "scaling is
//!   once again performed on local selected segments") on the strict planner's structure. A run
//!   of one joint (between two stops at turns) that holds a violation is rebuilt with zero
//!   acceleration at its two stops and played K times slower (exact: it starts and ends at rest);
//!   the neighbouring runs are rebuilt with the zero turn acceleration, and all joints are then
//!   re-synchronised to the slowest. Which runs, and how much: with `own` the part of τ − c that
//!   joint j's own motion makes (τ at θ with the other joints' θ̇, θ̈ set to 0, minus c), slowing
//!   only joint j's run turns τ into `rest + own/K² + c`; if that can reach the limit, only that
//!   run is slowed by the K solving it, otherwise every joint's run at that instant is slowed by
//!   K* (eq. 56). Re-timing moves the other joints relative to the slowed one, so the torques are
//!   checked again and the step is repeated (at most [`MAX_ROUNDS`] rounds). The global scaling
//!   is computed too when it is exact, and the shorter of the two is returned, so the local stage
//!   is never slower than the uniform scaling.
//!
//! The planner aims at `(1 − MARGIN)·|τlimit|` so the verifier's own sampled check passes. Torque
//! is sampled at `torque_rate` Hz (coarser while iterating) plus every break, and every sampled
//! local maximum that could matter is refined by golden section between its neighbours.

use super::unconstrained::{prepare, JointMotion};
use super::{check, to_piecewise};
use crate::error::{Error, Location, Result};
use crate::numeric::tolerance::ULP_RTOL;
use crate::numeric::try_golden_max;
use crate::profile::{min_time_run, stretch_run, Profile, Side};
use crate::report::MethodOutput;
use crate::task::{InverseDynamics, Task, TorqueEvaluator};
use crate::trajectory::{poly_eval, Piecewise, Trajectory};
use crate::units::AngleUnit;
use crate::units::PathMode;
use rayon::prelude::*;

/// Relative margin below each torque limit that the planner aims at: the verifier refines peaks
/// to ~1e-7 of a sample interval, far inside it.
pub const MARGIN: f64 = 1e-3;
/// Cap on the slow-down rounds of the local stage (each one full torque scan).
pub const MAX_ROUNDS: usize = 60;
/// Sampling rate (Hz) of the scans while iterating; the final acceptance uses the plan's
/// `torque_rate`.
const COARSE_RATE: f64 = 200.0;
/// Sampled local maxima of |τ|/limit at or above this are refined.
const REFINE_FLOOR: f64 = 0.5;
/// Golden-section steps of a refinement (bracket of two sample intervals × 0.618^32 ≈ 2e-7).
const GOLDEN_STEPS: usize = 32;
/// Sample instants per parallel task of a scan (each task its own probe). Every sample and
/// refinement is computed as it would be sequentially and gathered in order: the peaks do not
/// depend on the thread count.
const SCAN_CHUNK: usize = 512;

/// The robot's inverse dynamics and its torque limits (N·m), when the task has both.
#[derive(Clone, Copy)]
pub(crate) struct TorqueLimits<'a> {
    pub robot: &'a dyn InverseDynamics,
    pub limit: &'a [f64],
}

impl<'a> TorqueLimits<'a> {
    pub fn of(task: &'a Task) -> Option<TorqueLimits<'a>> {
        Some(TorqueLimits {
            robot: task.inverse_dynamics()?,
            limit: task.limits().torque.as_deref()?,
        })
    }
    /// The limit the planner aims at.
    fn target(&self, j: usize) -> f64 {
        self.limit[j].abs() * (1.0 - MARGIN)
    }
}

/// A torque peak above the planning target.
#[derive(Debug, Clone)]
pub(crate) struct Peak {
    pub joint: usize,
    pub time: f64,
    /// τ_j (N·m).
    pub tau: f64,
    /// c_j(θ(t)), gravity alone.
    pub gravity: f64,
    /// The part of τ_j − c_j made by joint j's own velocity and acceleration.
    pub own: f64,
    /// `shares[i]`: the part of τ_j − c_j made by joint i's velocity and acceleration alone
    /// (`shares[j] == own`; the cross Coriolis terms are in none of them).
    pub shares: Vec<f64>,
}

impl Peak {
    /// Eq. 56 with the sign made explicit: the factor by which slowing *every* joint at this
    /// instant brings τ to `target`; `None` when gravity alone is at or beyond it.
    fn k_all(&self, target: f64) -> Option<f64> {
        let s = self.tau.signum();
        let room = target - s * self.gravity;
        (room > 0.0).then(|| (s * (self.tau - self.gravity) / room).max(1.0).sqrt())
    }
    /// The factor by which slowing only joint j's own motion brings τ to `target`
    /// (`rest + own/K² + c = target`), if it can.
    fn k_own(&self, target: f64) -> Option<f64> {
        let s = self.tau.signum();
        let own = s * self.own;
        let rest = s * (self.tau - self.gravity - self.own);
        let room = target - s * self.gravity - rest;
        (own > 0.0 && room > 0.0).then(|| (own / room).max(1.0).sqrt())
    }
    /// The joints whose own motion pushes τ_j toward the violated side, and the common factor by
    /// which slowing only them brings τ to `target` (`rest + S/K² + c = target`, S their summed
    /// shares), if it can.
    fn k_contributors(&self, target: f64) -> Option<(Vec<usize>, f64)> {
        let s = self.tau.signum();
        let who: Vec<usize> = (0..self.shares.len())
            .filter(|&i| s * self.shares[i] > 0.0)
            .collect();
        let sum: f64 = who.iter().map(|&i| s * self.shares[i]).sum();
        let rest = s * (self.tau - self.gravity) - sum;
        let room = target - s * self.gravity - rest;
        (sum > 0.0 && room > 0.0).then(|| (who, (sum / room).max(1.0).sqrt()))
    }
    fn infeasible(&self, limit: f64) -> Error {
        Error::infeasible(
            Location::field("torque").joint(self.joint),
            format!(
                "gravity alone needs {:.6} N·m at t = {:.6} s, beyond the limit {limit} N·m \
                 (less a {MARGIN} planning margin): no slowing of the motion can meet it",
                self.gravity, self.time
            ),
        )
    }
}

/// Torque evaluation along one trajectory (radians), by [`TorqueEvaluator::scan`]: for a
/// `Robot`, the joint-frame recursion of `dynamics/revolute.rs` when every joint is revolute
/// (the verifier checks the result with the generic one).
struct Probe<'a> {
    lim: TorqueLimits<'a>,
    ws: Box<dyn TorqueEvaluator + 'a>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    /// The second state of [`Probe::pair_from`].
    q2: Vec<f64>,
    qd2: Vec<f64>,
    qdd2: Vec<f64>,
    tau2: Vec<f64>,
}

/// θ, θ̇, θ̈ (radians) of every joint at `t` (one piece look-up per joint for the three
/// derivatives, the same values as `eval`); with `cursor`, stepping forward from it.
fn state_into(
    traj: &Trajectory,
    t: f64,
    mut cursor: Option<&mut [usize]>,
    q: &mut [f64],
    qd: &mut [f64],
    qdd: &mut [f64],
) {
    for (j, p) in traj.joints().iter().enumerate() {
        let k = p.piece_at(t, cursor.as_deref_mut().map(|c| &mut c[j]));
        let (c, s) = (&p.coeffs()[k], t - p.breaks()[k]);
        q[j] = poly_eval(c, s, 0);
        qd[j] = poly_eval(c, s, 1);
        qdd[j] = poly_eval(c, s, 2);
    }
}

/// Non-finite torques at `t` are an error naming the joint.
fn finite(tau: &[f64], t: f64) -> Result<()> {
    match tau.iter().position(|x| !x.is_finite()) {
        Some(j) => Err(Error::task(
            Location::field("robot").joint(j),
            format!("inverse dynamics is not finite at t = {t}"),
        )),
        None => Ok(()),
    }
}

impl<'a> Probe<'a> {
    fn new(lim: TorqueLimits<'a>) -> Probe<'a> {
        let n = lim.robot.n_joints();
        Probe {
            lim,
            ws: lim.robot.evaluator(),
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            tau: vec![0.0; n],
            q2: vec![0.0; n],
            qd2: vec![0.0; n],
            qdd2: vec![0.0; n],
            tau2: vec![0.0; n],
        }
    }

    /// τ(t) (eq. 52) into `self.tau`; non-finite torques are an error naming the joint.
    fn at(&mut self, traj: &Trajectory, t: f64) -> Result<()> {
        self.at_from(traj, t, None)
    }

    /// As [`Probe::at`]; with `cursor` (one piece index per joint, from the previous, earlier
    /// instant) the pieces are found by stepping forward from it, and the cursor is updated.
    fn at_from(&mut self, traj: &Trajectory, t: f64, cursor: Option<&mut [usize]>) -> Result<()> {
        state_into(traj, t, cursor, &mut self.q, &mut self.qd, &mut self.qdd);
        self.ws.scan(&self.q, &self.qd, &self.qdd, &mut self.tau)?;
        finite(&self.tau, t)
    }

    /// τ at two instants `ta` ≤ `tb` at once (the pair form of the joint-frame recursion) into
    /// `self.tau` and `self.tau2`, the pieces found from `cursor` forward; errors as
    /// [`Probe::at`], `ta`'s first.
    fn pair_from(
        &mut self,
        traj: &Trajectory,
        ta: f64,
        tb: f64,
        cursor: &mut [usize],
    ) -> Result<()> {
        state_into(
            traj,
            ta,
            Some(cursor),
            &mut self.q,
            &mut self.qd,
            &mut self.qdd,
        );
        state_into(
            traj,
            tb,
            Some(cursor),
            &mut self.q2,
            &mut self.qd2,
            &mut self.qdd2,
        );
        self.ws.scan_pair(
            [&self.q, &self.q2],
            [&self.qd, &self.qd2],
            [&self.qdd, &self.qdd2],
            [&mut self.tau, &mut self.tau2],
        )?;
        finite(&self.tau, ta)?;
        finite(&self.tau2, tb)
    }

    fn ratio(&self, j: usize) -> f64 {
        self.tau[j].abs() / self.lim.limit[j].abs()
    }

    /// Gravity and every joint's share of τ_j − c_j (see [`Peak::shares`]) at the state last
    /// evaluated by [`Probe::at`].
    fn split(&mut self, j: usize) -> Result<(f64, Vec<f64>)> {
        let n = self.q.len();
        let (qd, qdd) = (self.qd.clone(), self.qdd.clone());
        let z = vec![0.0; n];
        let mut c = vec![0.0; n];
        self.ws.scan(&self.q, &z, &z, &mut c)?;
        let mut shares = vec![0.0; n];
        let mut out = vec![0.0; n];
        for (i, share) in shares.iter_mut().enumerate() {
            let (mut ed, mut edd) = (z.clone(), z.clone());
            ed[i] = qd[i];
            edd[i] = qdd[i];
            self.ws.scan(&self.q, &ed, &edd, &mut out)?;
            *share = out[j] - c[j];
        }
        Ok((c[j], shares))
    }

    /// Every torque peak above the planning target `1 − MARGIN`: see [`Probe::scan_above`].
    fn scan(&mut self, traj: &Trajectory, rate: f64) -> Result<Vec<Peak>> {
        self.scan_above(traj, rate, 1.0 - MARGIN)
    }

    /// Every torque peak with |τ_j|/limit_j above `target`: samples at `rate` Hz plus every
    /// break, and each sampled local maximum at or above [`REFINE_FLOOR`] refined by golden
    /// section over its two neighbouring sample intervals.
    fn scan_above(&mut self, traj: &Trajectory, rate: f64, target: f64) -> Result<Vec<Peak>> {
        let n = traj.n_joints();
        let times = traj.check_times(rate)?;
        let lim = self.lim;
        // the samples in parallel chunks, each with its own probe; the first error in time order
        let mut r = vec![0.0; times.len() * n];
        let done: Vec<Result<()>> = r
            .par_chunks_mut(SCAN_CHUNK * n)
            .zip(times.par_chunks(SCAN_CHUNK))
            .map(|(out, ts)| {
                let mut p = Probe::new(lim);
                // the chunk's times increase: a forward cursor over every joint's pieces; the
                // samples two at a time (the last one of an odd chunk alone)
                let mut cursor = vec![0usize; n];
                let mut rows = out.chunks_exact_mut(n);
                for pair in ts.chunks(2) {
                    if let [ta, tb] = *pair {
                        p.pair_from(traj, ta, tb, &mut cursor)?;
                        let lim = p.lim.limit;
                        for tau in [&p.tau, &p.tau2] {
                            let row = rows.next().expect("a row per sample");
                            for (j, x) in row.iter_mut().enumerate() {
                                *x = tau[j].abs() / lim[j].abs();
                            }
                        }
                    } else {
                        p.at_from(traj, pair[0], Some(&mut cursor))?;
                        let row = rows.next().expect("a row per sample");
                        for (j, x) in row.iter_mut().enumerate() {
                            *x = p.ratio(j);
                        }
                    }
                }
                Ok(())
            })
            .collect();
        done.into_iter().collect::<Result<Vec<()>>>()?;
        // the sampled local maxima worth refining, in (joint, time) order
        let mut cands: Vec<(usize, usize)> = Vec::new();
        for j in 0..n {
            for s in 0..times.len() {
                let rs = r[s * n + j];
                let left = if s > 0 { r[(s - 1) * n + j] } else { -1.0 };
                let right = if s + 1 < times.len() {
                    r[(s + 1) * n + j]
                } else {
                    -1.0
                };
                if rs > left && rs >= right && rs >= REFINE_FLOOR {
                    cands.push((j, s));
                }
            }
        }
        let refined: Vec<Result<(f64, f64)>> = cands
            .par_iter()
            .map_init(
                || Probe::new(lim),
                |p, &(j, s)| {
                    let (a, b) = (
                        times[s.saturating_sub(1)],
                        times[(s + 1).min(times.len() - 1)],
                    );
                    p.refine(traj, j, a, b, (times[s], r[s * n + j]))
                },
            )
            .collect();
        let mut peaks = Vec::new();
        for (&(j, _), res) in cands.iter().zip(refined) {
            let (t, rt) = res?;
            if rt > target {
                self.at(traj, t)?;
                let tau = self.tau[j];
                let (gravity, shares) = self.split(j)?;
                peaks.push(Peak {
                    joint: j,
                    time: t,
                    tau,
                    gravity,
                    own: shares[j],
                    shares,
                });
            }
        }
        Ok(peaks)
    }

    /// Golden-section search for the largest |τ_j|/limit_j on [a, b], starting from `best`.
    fn refine(
        &mut self,
        traj: &Trajectory,
        j: usize,
        a: f64,
        b: f64,
        mut best: (f64, f64),
    ) -> Result<(f64, f64)> {
        // (an empty bracket evaluates nothing and keeps `best`)
        try_golden_max(a, b, GOLDEN_STEPS, |t| {
            self.at(traj, t)?;
            let rt = self.ratio(j);
            if rt > best.1 {
                best = (t, rt);
            }
            Ok(rt)
        })?;
        Ok(best)
    }

    /// Peaks above the planning target: [`Probe::violations_above`].
    fn violations(&mut self, traj: &Trajectory, rate: f64) -> Result<Vec<Peak>> {
        self.violations_above(traj, rate, 1.0 - MARGIN)
    }

    /// Peaks above `target` at `COARSE_RATE` first (cheap while iterating); when there are
    /// none, at the full `rate`, so a trajectory is accepted only by the fine scan.
    fn violations_above(&mut self, traj: &Trajectory, rate: f64, target: f64) -> Result<Vec<Peak>> {
        if rate > COARSE_RATE {
            let coarse = self.scan_above(traj, COARSE_RATE, target)?;
            if !coarse.is_empty() {
                return Ok(coarse);
            }
        }
        self.scan_above(traj, rate, target)
    }
}

/// Every torque peak of `traj` (radians) with |τ_j|/limit_j above `target`, refined as the
/// torque stage refines them: at the coarse rate first and, when it finds none, at `rate` — what
/// the torque-aware design adds its instants at (`strict::nlp::torque_slp`).
pub(crate) fn peaks_above(
    lim: TorqueLimits,
    traj: &Trajectory,
    rate: f64,
    target: f64,
) -> Result<Vec<Peak>> {
    Probe::new(lim).violations_above(traj, rate, target)
}

/// Gravity at the configurations every trajectory must pass (`rows` of the via points): beyond a
/// limit there, no timing helps (the arm passes that configuration; slowing only brings τ toward
/// c). Named by joint and via point.
pub(crate) fn check_gravity_at_vias(task: &Task, lim: TorqueLimits, rows: &[usize]) -> Result<()> {
    for &i in rows {
        let c = lim.robot.gravity(&task.via_points()[i])?;
        for (j, &cj) in c.iter().enumerate() {
            if cj.abs() >= lim.target(j) {
                return Err(Error::infeasible(
                    Location::field("torque").joint(j).via_point(i),
                    format!(
                        "gravity alone needs {cj:.6} N·m at this via point, beyond the limit {} \
                         N·m (less a {MARGIN} planning margin)",
                        lim.limit[j]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `t → k t` for a whole trajectory (the planner slows with k ≥ 1; any k > 0 scales): v, a, j
/// divided by k, k², k³; via times × k.
pub(crate) fn time_scaled(traj: &Trajectory, k: f64) -> Result<Trajectory> {
    let joints = traj
        .joints()
        .iter()
        .map(|p| {
            Piecewise::new(
                p.breaks().iter().map(|t| t * k).collect(),
                p.coeffs()
                    .iter()
                    .map(|c| [c[0], c[1] / k, c[2] / (k * k), c[3] / (k * k * k)])
                    .collect(),
            )
        })
        .collect::<Result<_>>()?;
    let via = traj
        .via_times()
        .iter()
        .map(|row| row.iter().map(|t| t * k).collect())
        .collect();
    Trajectory::new(joints, via, traj.angle_unit())
}

/// The uniform time scaling `t → k t` (eq. 56's largest K*) that brings a trajectory (radians)
/// within the task's torque limits, and k, at the default torque rate: the baseline the
/// torque-aware designs are measured against (`examples/bench_torque_*.rs`). `Ok(None)` when the
/// task has no torque limits.
pub fn uniform_slowdown(task: &Task, traj: &Trajectory) -> Result<Option<(Trajectory, f64)>> {
    let Some(lim) = TorqueLimits::of(task) else {
        return Ok(None);
    };
    global_scaling(task, lim, traj, crate::options::DEFAULT_TORQUE_RATE).map(Some)
}

/// Global uniform time scaling that just meets the torque limits (eqs. 54–56 over the whole
/// path): `(trajectory, k)`. Exact only with zero boundary values (`Infeasible` naming the joint
/// otherwise).
pub(crate) fn global_scaling(
    task: &Task,
    lim: TorqueLimits,
    traj: &Trajectory,
    rate: f64,
) -> Result<(Trajectory, f64)> {
    let mut probe = Probe::new(lim);
    let mut k = 1.0;
    let mut cur = traj.clone();
    for _ in 0..MAX_ROUNDS {
        crate::interrupt::check()?;
        let peaks = probe.violations(&cur, rate)?;
        if peaks.is_empty() {
            return Ok((cur, k));
        }
        if let Some(j) = task.moving_boundary() {
            return Err(Error::infeasible(
                Location::field("torque").joint(j),
                "the torque limits need the motion slowed, and uniform time scaling would change \
                 this joint's nonzero boundary velocity/acceleration (local re-timing of this \
                 path mode with moving boundaries is not built)",
            ));
        }
        let mut more: f64 = 1.0;
        for p in &peaks {
            let kp = p
                .k_all(lim.target(p.joint))
                .ok_or_else(|| p.infeasible(lim.limit[p.joint]))?;
            more = more.max(kp);
        }
        // a hair over the exact factor, so the refined peak lands strictly inside the target
        k *= more * (1.0 + 1e-7);
        cur = time_scaled(traj, k)?;
    }
    Err(Error::infeasible(
        Location::field("torque"),
        format!("uniform time scaling did not meet the torque limits in {MAX_ROUNDS} rounds"),
    ))
}

/// One joint of the local stage: its motion and, per run, the least slow-down factor the torque
/// asks for (1: untouched, time-optimal for the current turn accelerations). `m.x` holds the
/// *effective* turn accelerations (what the unslowed runs meet); a slowed run r keeps its own
/// time-optimal `base[r]` run, played `slow[r]` times slower, whose turn accelerations are then
/// divided by `slow[r]²`: these are the effective values at its two turns.
#[derive(Debug, Clone)]
struct Slowed {
    m: JointMotion,
    slow: Vec<f64>,
    /// The base accelerations (start, end) of each slowed run's time-optimal form.
    base: Vec<(f64, f64)>,
}

/// A run as placed in the assembled trajectory: its span and how many times slower it plays than
/// its time-optimal form (1 when it is stretched instead).
#[derive(Debug, Clone, Copy)]
struct Placed {
    t0: f64,
    t1: f64,
    scale: f64,
}

impl Slowed {
    /// Whether run r can be played slower exactly: both its ends are stops at turns, or at rest
    /// with zero acceleration at the task's boundary (time scaling keeps v = 0 and divides the
    /// acceleration by k², which the neighbouring run then meets).
    fn scalable_run(&self, r: usize) -> bool {
        let n = self.m.n();
        (r > 0 || self.m.first == Side::rest()) && (r + 1 < n || self.m.last == Side::rest())
    }

    /// The sides of run r's time-optimal base form.
    fn base_sides(&self, r: usize) -> (Side, Side) {
        let n = self.m.n();
        let (xs, xe) = self.base[r];
        (
            if r == 0 { self.m.first } else { Side::turn(xs) },
            if r + 1 == n {
                self.m.last
            } else {
                Side::turn(xe)
            },
        )
    }

    /// Run r's profile in joint coordinates at factor `k` (scalable: its base form played k times
    /// slower; otherwise stretched to k times its time, keeping its boundary state).
    fn run_profile(&self, r: usize, k: f64) -> Option<Profile> {
        let m = &self.m;
        let run = &m.runs[r];
        if k <= 1.0 {
            return Some(run.profile().oriented(m.pos[r], m.sign(r)));
        }
        if self.scalable_run(r) {
            return Some(run.profile().oriented(m.pos[r], m.sign(r)).time_scaled(k));
        }
        let (s, e) = m.sides(r, &m.x);
        let st = stretch_run(s, e, m.dist(r), &m.lim, run.duration() * k)?;
        Some(st.profile().oriented(m.pos[r], m.sign(r)))
    }

    /// Ask for run r at least `k` times slower than its time-optimal form. A scalable run keeps
    /// its turn accelerations, divided by k² (the neighbours, rebuilt, meet the smaller value:
    /// always feasible, the least distance of a run grows with them); a turn between two slowed
    /// runs gets acceleration 0 in both. `false` if nothing could be done.
    fn slow_run(&mut self, r: usize, k: f64) -> bool {
        if k <= self.slow[r] {
            return false;
        }
        let n = self.m.n();
        if !self.scalable_run(r) {
            if self.run_profile(r, k).is_none() {
                return false;
            }
            self.slow[r] = k;
            return true;
        }
        if self.slow[r] <= 1.0 {
            // its base: the current time-optimal run; a turn shared with a slowed neighbour
            // goes to 0 in both (each would otherwise ask for its own scaled value there)
            let mut xs = if r > 0 { self.m.x[r] } else { 0.0 };
            let mut xe = if r + 1 < n { self.m.x[r + 1] } else { 0.0 };
            if r > 0 && self.slow[r - 1] > 1.0 {
                xs = 0.0;
                self.base[r - 1].1 = 0.0;
            }
            if r + 1 < n && self.slow[r + 1] > 1.0 {
                xe = 0.0;
                self.base[r + 1].0 = 0.0;
            }
            self.base[r] = (xs, xe);
        }
        let old = (
            self.slow[r],
            self.base.clone(),
            self.m.runs.clone(),
            self.m.x.clone(),
        );
        self.slow[r] = k;
        if self.rebuild(r.saturating_sub(1), (r + 1).min(n - 1)) {
            true
        } else {
            (self.slow[r], self.base, self.m.runs, self.m.x) = old;
            false
        }
    }

    /// Recompute the effective turn accelerations around runs lo..=hi and rebuild those runs
    /// (slowed ones from their base sides, the others time-optimal for the effective values).
    fn rebuild(&mut self, lo: usize, hi: usize) -> bool {
        let n = self.m.n();
        for t in lo.max(1)..=(hi + 1).min(n - 1) {
            let from_left = (self.slow[t - 1] > 1.0 && self.scalable_run(t - 1))
                .then(|| self.base[t - 1].1 / (self.slow[t - 1] * self.slow[t - 1]));
            let from_right = (self.slow[t] > 1.0 && self.scalable_run(t))
                .then(|| self.base[t].0 / (self.slow[t] * self.slow[t]));
            match (from_left, from_right) {
                (Some(a), _) | (None, Some(a)) => self.m.x[t] = a,
                (None, None) => {}
            }
        }
        for q in lo..=hi {
            let run = if self.slow[q] > 1.0 && self.scalable_run(q) {
                let (s, e) = self.base_sides(q);
                min_time_run(s, e, self.m.dist(q), &self.m.lim)
            } else {
                self.m.run(q, &self.m.x)
            };
            match run {
                Some(run) => self.m.runs[q] = run,
                None => return false,
            }
        }
        true
    }

    fn own_duration(&self) -> f64 {
        let m = &self.m;
        m.edges()
            + (0..m.n())
                .map(|r| m.runs[r].duration() * self.slow[r].max(1.0))
                .sum::<f64>()
    }

    /// The joint brought to `t` (≥ its own time): its profiles (the layout of
    /// `JointMotion::via_times`), a copy of the motion they belong to, and where its runs are.
    fn assemble(&self, t: f64) -> Result<(Vec<Profile>, JointMotion, Vec<Placed>)> {
        let mut m = self.m.clone();
        let n = m.n();
        let own = self.own_duration();
        let k: Vec<f64> = self.slow.iter().map(|s| s.max(1.0)).collect();
        let mut global = 1.0;
        let extra = t - own;
        let fail = || {
            Error::infeasible(
                Location::field("torque").joint(m.j),
                format!(
                    "cannot bring this joint from {own} s to {t} s after the torque slow-down \
                     without breaking its boundary conditions"
                ),
            )
        };
        if extra > ULP_RTOL * t && (n > 0 || m.pre.is_some()) {
            if m.scalable() {
                // exact uniform time scaling of the whole joint (all its boundary values zero)
                global = t / own;
            } else {
                let mut order: Vec<usize> = (0..n).filter(|&r| k[r] <= 1.0).collect();
                order.sort_by(|&a, &b| m.runs[b].duration().total_cmp(&m.runs[a].duration()));
                let mut done = false;
                for r in order {
                    let (s, e) = m.sides(r, &m.x);
                    let target = m.runs[r].duration() + extra;
                    if let Some(run) = stretch_run(s, e, m.dist(r), &m.lim, target) {
                        m.runs[r] = run;
                        done = true;
                        break;
                    }
                }
                if !done {
                    if m.pre.is_some() {
                        m.dwell_after_pre += extra;
                    } else {
                        return Err(fail());
                    }
                }
            }
        }
        let slowed = Slowed {
            m: m.clone(),
            slow: k.clone(),
            base: self.base.clone(),
        };
        let mut out = Vec::new();
        let mut tc = 0.0;
        let mut push = |p: Profile, out: &mut Vec<Profile>| {
            let p = if global > 1.0 {
                p.time_scaled(global)
            } else {
                p
            };
            let span = (tc, tc + p.duration());
            tc = span.1;
            out.push(p);
            span
        };
        if let Some(p) = &m.pre {
            push(p.clone(), &mut out);
            if m.dwell_after_pre > 0.0 {
                push(super::dwell(p.end().p, m.dwell_after_pre), &mut out);
            }
        }
        let mut placed = Vec::with_capacity(n);
        for (r, &kr) in k.iter().enumerate().take(n) {
            let prof = slowed.run_profile(r, kr).ok_or_else(fail)?;
            let (t0, t1) = push(prof, &mut out);
            let scale = if kr <= 1.0 || slowed.scalable_run(r) {
                kr * global
            } else {
                1.0
            };
            placed.push(Placed { t0, t1, scale });
        }
        if let Some(p) = &m.post {
            push(p.clone(), &mut out);
        }
        Ok((out, m, placed))
    }
}

/// The local stage's state: every joint, and the trajectory they make.
struct Local<'a> {
    task: &'a Task,
    joints: Vec<Slowed>,
}

impl Local<'_> {
    fn assemble(&self) -> Result<(Trajectory, Vec<Vec<Placed>>)> {
        let t = self
            .joints
            .iter()
            .map(Slowed::own_duration)
            .fold(0.0f64, f64::max);
        let mut pieces = Vec::new();
        let mut cols = Vec::new();
        let mut placed = Vec::new();
        for s in &self.joints {
            let (profs, m, pl) = s.assemble(t)?;
            cols.push(m.via_times(&profs, t));
            pieces.push(to_piecewise(&profs, m.constant, t, m.j)?);
            placed.push(pl);
        }
        let via = (0..self.task.n_via())
            .map(|i| cols.iter().map(|c| c[i].min(t)).collect())
            .collect();
        Ok((Trajectory::new(pieces, via, AngleUnit::Rad)?, placed))
    }
}

/// The runs of one joint that hold instant `t` (two when it falls on the stop between them).
fn runs_at(placed: &[Placed], t: f64) -> Vec<usize> {
    let tol = 1e-9 * t.max(1.0);
    (0..placed.len())
        .filter(|&r| placed[r].t0 - tol <= t && t <= placed[r].t1 + tol)
        .collect()
}

/// Local run slowing for the unconstrained path (see the module doc); `Ok(None)` when it cannot
/// make progress (a violation that no run can absorb, or the round cap).
pub(crate) fn local_unconstrained(
    task: &Task,
    lim: TorqueLimits,
    rate: f64,
) -> Result<Option<(Trajectory, usize)>> {
    let (joints, _) = prepare(task)?;
    let mut local = Local {
        task,
        joints: joints
            .into_iter()
            .map(|m| {
                let n = m.n();
                Slowed {
                    m,
                    slow: vec![1.0; n],
                    base: vec![(0.0, 0.0); n],
                }
            })
            .collect(),
    };
    let mut probe = Probe::new(lim);
    for round in 0..MAX_ROUNDS {
        crate::interrupt::check()?;
        let (traj, placed) = local.assemble()?;
        let peaks = probe.violations(&traj, rate)?;
        if peaks.is_empty() {
            check(&traj, task, false)?;
            return Ok(Some((traj, round)));
        }
        for p in &peaks {
            let target = lim.target(p.joint);
            let k_all = p
                .k_all(target)
                .ok_or_else(|| p.infeasible(lim.limit[p.joint]))?;
            // a hair over the model's factor: the re-timing perturbs the rest of the torque
            let over = 1.0 + 1e-4;
            let own_runs = runs_at(&placed[p.joint], p.time);
            let mut progressed = false;
            if let (Some(k_own), false) = (p.k_own(target), own_runs.is_empty()) {
                for &r in &own_runs {
                    let k = placed[p.joint][r].scale.max(1.0) * k_own * over;
                    progressed |= local.joints[p.joint].slow_run(r, k);
                }
            }
            if !progressed {
                // joint j alone cannot absorb it: slow the joints whose motion pushes the torque
                // over, together; failing that every joint at that instant (eq. 56)
                let (who, k) = p
                    .k_contributors(target)
                    .unwrap_or_else(|| ((0..placed.len()).collect(), k_all));
                for &i in &who {
                    let pl = &placed[i];
                    for r in runs_at(pl, p.time) {
                        progressed |= local.joints[i].slow_run(r, pl[r].scale.max(1.0) * k * over);
                    }
                }
            }
            if !progressed {
                for (i, pl) in placed.iter().enumerate() {
                    for r in runs_at(pl, p.time) {
                        let k = pl[r].scale.max(1.0) * k_all * over;
                        progressed |= local.joints[i].slow_run(r, k);
                    }
                }
            }
            if !progressed {
                return Ok(None);
            }
        }
    }
    Ok(None)
}

/// The torque stage: `out` (from `mode`) returned unchanged when it meets the torque limits (or
/// the task has none), else slowed as the module doc describes. `rate`: the plan's torque rate.
pub(crate) fn apply(
    task: &Task,
    mode: PathMode,
    rate: f64,
    mut out: MethodOutput,
) -> Result<MethodOutput> {
    let Some(lim) = TorqueLimits::of(task) else {
        return Ok(out);
    };
    let rows: Vec<usize> = match mode {
        PathMode::Constrained => (0..task.n_via()).collect(),
        // only the start and the end configurations are common to every unconstrained timing
        PathMode::Unconstrained => vec![0, task.n_via() - 1],
    };
    check_gravity_at_vias(task, lim, &rows)?;
    // The mode's own output is accepted or not by the fine scan alone: the coarse pre-scan of
    // [`Probe::violations`] only saves work while iterating, and here one scan at `rate` settles
    // it (a trajectory with violations is scanned again by the stages below).
    if Probe::new(lim).scan(&out.trajectory, rate)?.is_empty() {
        return Ok(out);
    }
    let before = out.trajectory.duration();
    let global = global_scaling(task, lim, &out.trajectory, rate);
    let local = match mode {
        PathMode::Unconstrained => match local_unconstrained(task, lim, rate) {
            Ok(l) => l,
            // a local failure that is not a proof of infeasibility falls back to the global
            Err(e) if global.is_err() => return Err(e),
            Err(_) => None,
        },
        PathMode::Constrained => None,
    };
    let (traj, note) = match (local, global) {
        (Some((l, rounds)), Ok((g, k))) if l.duration() > g.duration() => (
            g,
            format!("torque: uniform scaling k = {k:.6} (local run slowing, {rounds} rounds, was slower: {:.6} s)", l.duration()),
        ),
        (Some((l, rounds)), _) => (
            l,
            format!("torque: local run slowing, {rounds} rounds"),
        ),
        (None, Ok((g, k))) => (g, format!("torque: uniform time scaling k = {k:.6}")),
        (None, Err(e)) => return Err(e),
    };
    check(&traj, task, matches!(mode, PathMode::Constrained))?;
    let t = traj.duration();
    for row in out.table.iter_mut() {
        row.compensated_time = Some(t);
    }
    out.stages.push(("torque limits met".into(), t));
    out.notes.push(format!("{note}: {before:.6} s → {t:.6} s"));
    out.trajectory = traj;
    Ok(out)
}
