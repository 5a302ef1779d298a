//! Strict planner, unconstrained path: each joint passes its own via values in order; only the
//! start and the end coincide.
//!
//! Per joint: stop exactly at every turn (forced, see `bounds`), pass the other via values while
//! moving monotonically, each run between stops a time-optimal [`crate::profile`] run. The
//! acceleration at a turn is shared by the two runs that meet there (one decelerates into it, the
//! other starts with it), so it is chosen to minimise their summed time: a coordinate descent over
//! the turns, each a 1-D golden-section search within the range both runs admit. Then every joint
//! is brought to the slowest joint's time: an exact uniform time scaling `t → k t` (v, a, j divided
//! by k, k², k³) when its boundary values are zero, otherwise one run is stretched (lower peak
//! velocity) or the joint dwells at rest.

use super::{brake, check, dwell, joint_limits, to_piecewise};
use crate::bounds::JointRuns;
use crate::error::{Error, Location, Result};
use crate::plan::{JointRow, MethodOutput};
use crate::profile::{
    min_time_run, run_fits, stretch_run, KinLimits, Phase, Profile, Run, Side, State,
};
use crate::task::{AngleUnit, Task};
use crate::trajectory::Trajectory;

/// Time reversal `q̂(t) = q(T − t)`: velocity and jerk change sign, acceleration does not.
pub(crate) fn reversed(p: &Profile) -> Profile {
    let e = p.end();
    Profile {
        start: State {
            p: e.p,
            v: -e.v,
            a: e.a,
        },
        phases: p
            .phases
            .iter()
            .rev()
            .map(|ph| Phase {
                duration: ph.duration,
                jerk: -ph.jerk,
            })
            .collect(),
    }
}

/// One joint's motion: an optional brake at the start, runs between stops, an optional brake
/// (played backward) at the end.
#[derive(Debug, Clone)]
pub(crate) struct JointMotion {
    pub j: usize,
    pub lim: KinLimits,
    pub cut: JointRuns,
    pub pre: Option<Profile>,
    pub post: Option<Profile>,
    /// Positions of the stops (run r goes from pos[r] to pos[r+1]).
    pub pos: Vec<f64>,
    pub first: Side,
    pub last: Side,
    /// Turn acceleration magnitudes, x[r] at the start of run r (x[0] unused).
    pub x: Vec<f64>,
    pub runs: Vec<Run>,
    /// A dwell at rest inserted after the pre-brake (synchronisation).
    pub dwell_after_pre: f64,
    pub constant: f64,
}

impl JointMotion {
    pub(crate) fn n(&self) -> usize {
        self.pos.len().saturating_sub(1)
    }
    pub(crate) fn sign(&self, r: usize) -> f64 {
        (self.pos[r + 1] - self.pos[r]).signum()
    }
    pub(crate) fn dist(&self, r: usize) -> f64 {
        (self.pos[r + 1] - self.pos[r]).abs()
    }
    pub(crate) fn sides(&self, r: usize, x: &[f64]) -> (Side, Side) {
        let n = self.n();
        let s = if r == 0 { self.first } else { Side::turn(x[r]) };
        let e = if r + 1 == n {
            self.last
        } else {
            Side::turn(x[r + 1])
        };
        (s, e)
    }
    pub(crate) fn run(&self, r: usize, x: &[f64]) -> Option<Run> {
        let (s, e) = self.sides(r, x);
        min_time_run(s, e, self.dist(r), &self.lim)
    }
    pub(crate) fn edges(&self) -> f64 {
        self.pre.as_ref().map_or(0.0, |p| p.duration())
            + self.post.as_ref().map_or(0.0, |p| p.duration())
            + self.dwell_after_pre
    }
    pub fn duration(&self) -> f64 {
        self.edges() + self.runs.iter().map(|r| r.duration()).sum::<f64>()
    }

    /// Set up joint j: cut at turns, resolve the boundary states (directly into the first/last
    /// run when they point along it, else through a brake to rest), all turn accelerations 0.
    pub fn new(task: &Task, j: usize) -> Result<JointMotion> {
        let lim = joint_limits(task, j);
        let q = task.joint_via(j);
        let cut = JointRuns::new(&q);
        let (v0, a0) = (task.start_velocity()[j], task.start_acceleration()[j]);
        let (v1, a1) = (task.end_velocity()[j], task.end_acceleration()[j]);
        let n = cut.n_runs();
        let mut pos: Vec<f64> = cut.stops.iter().map(|&k| cut.values[k]).collect();
        let (q0, qe) = (q[0], q[q.len() - 1]);
        let mut m = JointMotion {
            j,
            lim,
            cut,
            pre: None,
            post: None,
            pos: vec![],
            first: Side::rest(),
            last: Side::rest(),
            x: vec![0.0; n + 1],
            runs: vec![],
            dwell_after_pre: 0.0,
            constant: q0,
        };
        let braking = |p0: f64, v: f64, a: f64, field: &str| {
            brake(p0, v, a, &lim).ok_or_else(|| {
                Error::infeasible(
                    Location::field(field).joint(j),
                    format!("cannot brake from velocity {v} with acceleration {a} within the velocity limit"),
                )
            })
        };
        let still = v0 == 0.0 && a0 == 0.0 && v1 == 0.0 && a1 == 0.0;
        if n == 0 {
            if still {
                return Ok(m);
            }
            let pre = braking(q0, v0, a0, "start_velocity")?;
            let post = reversed(&braking(qe, -v1, a1, "end_velocity")?);
            let (pb, pe) = (pre.end().p, post.start.p);
            m.pre = Some(pre);
            m.post = Some(post);
            m.pos = if pb != pe { vec![pb, pe] } else { vec![] };
            m.x = vec![0.0; m.pos.len()];
        } else {
            let s0 = (pos[1] - pos[0]).signum();
            let first = Side::Fixed {
                v: s0 * v0,
                a: s0 * a0,
            };
            if first.is_direct(&lim) {
                m.first = first;
            } else {
                let pre = braking(q0, v0, a0, "start_velocity")?;
                pos[0] = pre.end().p;
                m.pre = Some(pre);
            }
            let sl = (pos[n] - pos[n - 1]).signum();
            let last = Side::Fixed {
                v: sl * v1,
                a: -sl * a1,
            };
            if last.is_direct(&lim) {
                m.last = last;
            } else {
                let post = reversed(&braking(qe, -v1, a1, "end_velocity")?);
                pos[n] = post.start.p;
                m.post = Some(post);
            }
            // a brake must not carry the joint past the next stop
            for r in 0..n {
                let s = (m.cut.values[m.cut.stops[r + 1]] - m.cut.values[m.cut.stops[r]]).signum();
                if (pos[r + 1] - pos[r]) * s <= 0.0 {
                    let field = if r == 0 {
                        "start_velocity"
                    } else {
                        "end_velocity"
                    };
                    return Err(Error::infeasible(
                        Location::field(field).joint(j),
                        "braking the boundary velocity carries the joint past its next turn",
                    ));
                }
            }
            m.pos = pos;
        }
        m.runs = (0..m.n())
            .map(|r| {
                m.run(r, &m.x).ok_or_else(|| {
                    let (field, at) = if r == 0 {
                        ("start_velocity", 0)
                    } else {
                        ("end_velocity", task.n_via() - 1)
                    };
                    Error::infeasible(
                        Location::field(field).joint(j).via_point(at),
                        "the boundary velocity and acceleration cannot be brought to rest \
                         before the next turn within the limits",
                    )
                })
            })
            .collect::<Result<_>>()?;
        Ok(m)
    }

    /// Choose the turn accelerations (coordinate descent, golden section per turn).
    pub fn optimise_turns(&mut self) {
        let n = self.n();
        if n < 2 {
            return;
        }
        let xmax = self
            .lim
            .acceleration
            .min((2.0 * self.lim.jerk * self.lim.velocity).sqrt());
        let mut x = self.x.clone();
        let mut total: f64 = self.runs.iter().map(|r| r.duration()).sum();
        // the neighbours' values (bits) when turn k was last optimised: its search depends on
        // nothing else, so with the same neighbours it would return the same value again
        let mut seen: Vec<Option<(u64, u64)>> = vec![None; n];
        for _sweep in 0..4 {
            let before = total;
            for k in 1..n {
                let key = (x[k - 1].to_bits(), x[k + 1].to_bits());
                if seen[k] == Some(key) {
                    continue;
                }
                seen[k] = Some(key);
                // the two runs meeting at turn k, with acceleration v there (others held)
                let sides = |v: f64| {
                    let (s0, _) = self.sides(k - 1, &x);
                    let (_, e1) = self.sides(k, &x);
                    ((s0, Side::turn(v)), (Side::turn(v), e1))
                };
                let fits = |v: f64| {
                    let ((s0, e0), (s1, e1)) = sides(v);
                    run_fits(&s0, &e0, self.dist(k - 1), &self.lim)
                        && run_fits(&s1, &e1, self.dist(k), &self.lim)
                };
                // the feasible range around the current value (feasible: its runs exist). A
                // run's least distance is not monotone in a turn acceleration (from a turn
                // below the other end's, a larger one can shorten it), so both ends are sought
                let cur = x[k];
                let edge = |mut ok: f64, mut bad: f64| {
                    for _ in 0..60 {
                        let mid = 0.5 * (ok + bad);
                        if mid == ok || mid == bad {
                            break;
                        }
                        if fits(mid) {
                            ok = mid;
                        } else {
                            bad = mid;
                        }
                    }
                    ok
                };
                let cap = if fits(xmax) { xmax } else { edge(cur, xmax) };
                let floor = if cur == 0.0 || fits(0.0) {
                    0.0
                } else {
                    edge(cur, 0.0)
                };
                let f = |v: f64| {
                    let ((s0, e0), (s1, e1)) = sides(v);
                    match (
                        min_time_run(s0, e0, self.dist(k - 1), &self.lim),
                        min_time_run(s1, e1, self.dist(k), &self.lim),
                    ) {
                        (Some(a), Some(b)) => a.duration() + b.duration(),
                        _ => f64::INFINITY,
                    }
                };
                // Brent's minimisation on [0, cap], then the best of it, both ends and the
                // current value (so the pair's time never rises)
                let (xb, fb) = brent_min(&f, floor, cap, 1e-10 * cap);
                let mut best = (x[k], f(x[k]));
                for (v, fv) in [(floor, f(floor)), (cap, f(cap)), (xb, fb)] {
                    if fv < best.1 {
                        best = (v, fv);
                    }
                }
                x[k] = best.0;
            }
            let runs: Option<Vec<Run>> = (0..n).map(|r| self.run(r, &x)).collect();
            if let Some(runs) = runs {
                total = runs.iter().map(|r| r.duration()).sum();
                if total <= before {
                    self.runs = runs;
                    self.x = x.clone();
                }
            }
            if before - total <= 1e-12 * before {
                break;
            }
        }
    }

    /// Whether uniform time scaling is exact for this joint (zero boundary values, no brakes).
    pub(crate) fn scalable(&self) -> bool {
        self.pre.is_none()
            && self.post.is_none()
            && self.first == Side::rest()
            && self.last == Side::rest()
    }

    /// The joint's profiles, played `k ≥ 1` times slower when `scale` is given.
    fn profiles(&self, scale: Option<f64>) -> Vec<Profile> {
        let mut out = Vec::new();
        if let Some(p) = &self.pre {
            out.push(p.clone());
            if self.dwell_after_pre > 0.0 {
                out.push(dwell(p.end().p, self.dwell_after_pre));
            }
        }
        for (r, run) in self.runs.iter().enumerate() {
            let p = run.profile().oriented(self.pos[r], self.sign(r));
            out.push(match scale {
                Some(k) => p.time_scaled(k),
                None => p,
            });
        }
        if let Some(p) = &self.post {
            out.push(p.clone());
        }
        out
    }

    /// Bring the joint to duration `t` exactly (≥ its own time); returns its profiles.
    pub fn synchronise(&mut self, t: f64) -> Result<Vec<Profile>> {
        let own = self.duration();
        if t <= own * (1.0 + 1e-15) || self.n() == 0 && self.pre.is_none() {
            return Ok(self.profiles(None));
        }
        if self.scalable() {
            return Ok(self.profiles(Some(t / own)));
        }
        let extra = t - own;
        let mut order: Vec<usize> = (0..self.n()).collect();
        order.sort_by(|&a, &b| self.runs[b].duration().total_cmp(&self.runs[a].duration()));
        for r in order {
            let (s, e) = self.sides(r, &self.x);
            let target = self.runs[r].duration() + extra;
            if let Some(run) = stretch_run(s, e, self.dist(r), &self.lim, target) {
                self.runs[r] = run;
                return Ok(self.profiles(None));
            }
        }
        if self.pre.is_some() {
            self.dwell_after_pre = extra;
            return Ok(self.profiles(None));
        }
        Err(Error::infeasible(
            Location::field("duration").joint(self.j),
            format!(
                "cannot slow this joint from {own} s to the slowest joint's {t} s without \
                 breaking its boundary conditions"
            ),
        ))
    }

    /// When the joint passes each via point, given its profiles laid end to end.
    pub(crate) fn via_times(&self, profiles: &[Profile], total: f64) -> Vec<f64> {
        let nv = self.cut.dedup_of_via.len();
        let mut out = vec![0.0; nv];
        if self.n() == 0 {
            out[nv - 1] = total;
            return out;
        }
        // start time of each run
        let offset = usize::from(self.pre.is_some()) + usize::from(self.dwell_after_pre > 0.0);
        let mut starts = Vec::with_capacity(profiles.len());
        let mut t = 0.0;
        for p in profiles {
            starts.push(t);
            t += p.duration();
        }
        let m = self.cut.values.len() - 1;
        for (i, &k) in self.cut.dedup_of_via.iter().enumerate() {
            if k == 0 {
                continue;
            }
            if k == m {
                out[i] = total;
                continue;
            }
            // the run holding dedup index k: stops[r] < k ≤ stops[r+1]
            let r = self.cut.stops.partition_point(|&s| s < k) - 1;
            let pr = &profiles[offset + r];
            out[i] = if self.cut.stops[r + 1] == k {
                starts[offset + r] + pr.duration()
            } else {
                let target = self.cut.values[k];
                starts[offset + r]
                    + pr.time_at_position(target, self.sign(r))
                        .unwrap_or(pr.duration())
            };
        }
        out
    }
}

/// Brent's method for a minimum of `f` on `[a, b]`: parabolic steps through the three best points
/// when they fall well inside the bracket and shrink the step, golden-section steps otherwise;
/// stops when the bracket around the best point is within `4·tol` (plus 2e-16 relative). Returns
/// the best point found and its value. For a unimodal `f` it brackets the same minimum as a
/// golden-section search, in fewer evaluations when `f` is smooth near it (the summed time of
/// two runs is, except at regime changes, where the golden steps take over). Checked against a
/// dense scan in `tests::brent_finds_the_minimum`.
pub(crate) fn brent_min(f: &impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    const CG: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
    let (mut a, mut b) = (a, b);
    let mut x = a + CG * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        let tol1 = tol + 2e-16 * x.abs() + 1e-300;
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if m >= x { tol1 } else { -tol1 };
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= m { a - x } else { b - x };
            d = CG * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

/// Every joint's motion at its own minimum time (turn accelerations optimised, not yet
/// synchronised), and the time with all turn accelerations zero (a stage of the report). The
/// torque stage (`strict::torque`) starts from these.
pub(crate) fn prepare(task: &Task) -> Result<(Vec<JointMotion>, f64)> {
    let mut joints: Vec<JointMotion> = (0..task.n_joints())
        .map(|j| JointMotion::new(task, j))
        .collect::<Result<_>>()?;
    let stop_all = joints.iter().map(|m| m.duration()).fold(0.0f64, f64::max);
    for m in joints.iter_mut() {
        m.optimise_turns();
    }
    Ok((joints, stop_all))
}

/// Plan the unconstrained path.
pub fn plan(task: &Task) -> Result<MethodOutput> {
    let nj = task.n_joints();
    let (mut joints, stop_all) = prepare(task)?;
    let own: Vec<f64> = joints.iter().map(|m| m.duration()).collect();
    let t = own.iter().copied().fold(0.0f64, f64::max);
    if t <= 0.0 {
        return Err(Error::task(
            Location::field("via_points"),
            "no joint moves: every via point is the same and the boundary values are zero",
        ));
    }
    let mut pieces = Vec::with_capacity(nj);
    let mut via_cols = Vec::with_capacity(nj);
    for m in joints.iter_mut() {
        let profs = m.synchronise(t)?;
        via_cols.push(m.via_times(&profs, t));
        pieces.push(to_piecewise(&profs, m.constant, t, m.j)?);
    }
    let nv = task.n_via();
    let via_times: Vec<Vec<f64>> = (0..nv)
        .map(|i| via_cols.iter().map(|c| c[i].min(t)).collect())
        .collect();
    let traj = Trajectory::new(pieces, via_times, AngleUnit::Rad)?;
    check(&traj, task, false)?;
    let table = (0..nj)
        .map(|j| JointRow {
            joint: j,
            minimized_time: Some(own[j]),
            compensated_time: Some(t),
            ..Default::default()
        })
        .collect();
    Ok(MethodOutput {
        trajectory: traj,
        table,
        stages: vec![
            ("stops at turns, zero turn accelerations".into(), stop_all),
            ("turn accelerations optimised".into(), t),
            ("joints synchronised".into(), t),
        ],
        search_history: vec![],
        notes: vec![],
    })
}
