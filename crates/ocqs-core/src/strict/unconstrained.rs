//! Strict planner, unconstrained path: each joint passes its own via values in order; only the
//! start and the end coincide.
//!
//! Per joint: stop exactly at every turn (forced, see `bounds`), pass the other via values while
//! moving monotonically, each run between stops a time-optimal [`crate::profile`] run. The
//! acceleration at a turn is shared by the two runs that meet there (one decelerates into it, the
//! other starts with it), so it is chosen to minimise their summed time: a coordinate descent over
//! the turns, each a 1-D Brent search within the range both runs admit (each run's peak solved
//! from its last one). Then every joint is brought to the slowest joint's time: an exact uniform
//! time scaling `t → k t` (v, a, j divided by k, k², k³) when its boundary values are zero,
//! otherwise one run is stretched (lower peak velocity) or the joint dwells at rest.

use super::boundary::least_peak_speed;
use super::{brake, check, dwell, joint_limits, to_piecewise};
use crate::bounds::JointRuns;
use crate::error::{Error, Location, Result};
use crate::numeric::brent_min;
use crate::numeric::tolerance::{POSITION_RTOL, ROUNDING_RTOL, SEARCH_RTOL, ULP_RTOL};
use crate::profile::{
    min_time_run, min_time_run_from, run_fits, run_min_distance, stretch_run, KinLimits, Phase,
    Profile, Run, Side, State,
};
use crate::report::{JointRow, MethodOutput};
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::AngleUnit;
use rayon::prelude::*;
use std::cell::Cell;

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

/// The `(velocity, acceleration)` field names of the start and of the end.
const START: (&str, &str) = ("start_velocity", "start_acceleration");
const END: (&str, &str) = ("end_velocity", "end_acceleration");

/// How a joint leaves its start state `(v, a)` (the end: how it reaches its end state, seen as
/// the start of the time-reversed motion, `(−v1, a1)`).
#[derive(Debug)]
enum Lead {
    /// At rest with zero acceleration.
    Rest,
    /// Straight into the first run, whose start side this is (run coordinates).
    Direct(Side),
    /// Moving away from the first run (or the joint has none): first a run in direction `dir`
    /// from this side to a new stop (placed by [`JointMotion::settle`]: at least the hardest
    /// stop's distance, often with a turn acceleration), then on.
    Away { side: Side, dir: f64 },
    /// The velocity must change sign whatever the jerk (the acceleration opposes it and is too
    /// strong to be cancelled before `v = 0`), or it moves away while already decelerating: the
    /// time-optimal brake to rest with zero acceleration, then on from there.
    Brake(Profile),
}

/// Classify a boundary state (joint coordinates `(p, v, a)`; `run_dir` the direction of the first
/// run, `None` when there is none). `Error::Infeasible` naming the acceleration (or velocity)
/// field when even the least peak speed `|v| + a²/2J` (acceleration along the velocity) exceeds
/// the velocity limit: no trajectory meets that state.
fn lead(
    boundary: State,
    run_dir: Option<f64>,
    lim: &KinLimits,
    j: usize,
    fields: (&str, &str),
    force_brake: bool,
) -> Result<Lead> {
    let State { p: p0, v, a } = boundary;
    if v == 0.0 && a == 0.0 {
        return Ok(Lead::Rest);
    }
    let s = if v != 0.0 { v.signum() } else { a.signum() };
    let (u, w) = (s * v, s * a);
    let peak = least_peak_speed(u, w, lim.jerk);
    if peak > lim.velocity * (1.0 + ROUNDING_RTOL) {
        let field = if a != 0.0 { fields.1 } else { fields.0 };
        return Err(Error::infeasible(
            Location::field(field).joint(j),
            format!(
                "moving at {u} rad/s with acceleration {w} along the motion, the speed reaches \
                 at least {peak} > the velocity limit {}",
                lim.velocity
            ),
        ));
    }
    let side = Side::Fixed { v: u, a: w };
    if side.is_direct(lim) && !(force_brake && w < 0.0) {
        if run_dir == Some(s) {
            return Ok(Lead::Direct(side));
        }
        if w >= 0.0 {
            return Ok(Lead::Away { side, dir: s });
        }
    }
    brake(p0, v, a, lim).map(Lead::Brake).ok_or_else(|| {
        Error::infeasible(
            Location::field(if a != 0.0 { fields.1 } else { fields.0 }).joint(j),
            format!(
                "cannot brake from velocity {v} with acceleration {a} within the velocity limit"
            ),
        )
    })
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
    /// A dwell at stop k (at rest there, zero acceleration), before run k (synchronisation).
    pub dwell_at: Option<(usize, f64)>,
    /// Direction (±1) of run 0; the runs alternate.
    pub dir0: f64,
    /// The joint's position range, if any.
    pub range: Option<[f64; 2]>,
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
            + self.dwell_at.map_or(0.0, |d| d.1)
    }
    pub fn duration(&self) -> f64 {
        self.edges() + self.runs.iter().map(|r| r.duration()).sum::<f64>()
    }

    /// Set up joint j: cut at turns, resolve the boundary states (see [`Lead`]), place the stops
    /// that the boundary states move ([`JointMotion::settle`]), turn accelerations 0 elsewhere.
    pub fn new(task: &Task, j: usize) -> Result<JointMotion> {
        match Self::build(task, j, [false, false]) {
            Err(e) => {
                // a boundary acceleration opposing the velocity: the runs first bring it to 0;
                // the brake to rest keeps decelerating and stops sooner — try it on that side
                let field = e.location().field.clone();
                let opp_start = task.start_velocity()[j] * task.start_acceleration()[j] < 0.0;
                let opp_end = -task.end_velocity()[j] * task.end_acceleration()[j] < 0.0;
                let force = [
                    opp_start && field.starts_with("start"),
                    opp_end && field.starts_with("end"),
                ];
                if force.iter().any(|&f| f) {
                    if let Ok(m) = Self::build(task, j, force) {
                        return Ok(m);
                    }
                }
                Err(e)
            }
            ok => ok,
        }
    }

    fn build(task: &Task, j: usize, force_brake: [bool; 2]) -> Result<JointMotion> {
        let lim = joint_limits(task, j);
        let q = task.joint_via(j);
        let cut = JointRuns::new(&q);
        let (v0, a0) = (task.start_velocity()[j], task.start_acceleration()[j]);
        let (v1, a1) = (task.end_velocity()[j], task.end_acceleration()[j]);
        let n0 = cut.n_runs();
        let stops: Vec<f64> = cut.stops.iter().map(|&k| cut.values[k]).collect();
        let (q0, qe) = (q[0], q[q.len() - 1]);
        let range = task.limits().position.as_ref().map(|p| p[j]);
        let mut m = JointMotion {
            j,
            lim,
            cut,
            pre: None,
            post: None,
            pos: vec![],
            first: Side::rest(),
            last: Side::rest(),
            x: vec![],
            runs: vec![],
            dwell_after_pre: 0.0,
            dwell_at: None,
            dir0: 1.0,
            range: None,
            constant: q0,
        };
        let in_range = |lo_p: f64, hi_p: f64| {
            range.is_none_or(|[lo, hi]| {
                let tol = POSITION_RTOL * (hi - lo);
                lo_p >= lo - tol && hi_p <= hi + tol
            })
        };
        let brake_range = |p: &Profile, field: &str| {
            let r = p.range();
            if in_range(r.p_min, r.p_max) {
                Ok(())
            } else {
                Err(Error::infeasible(
                    Location::field(field).joint(j),
                    format!(
                        "the brake from velocity {} with acceleration {} to rest needs [{}, {}], \
                         outside the position range {:?} (planner limitation when the \
                         acceleration opposes the velocity: it brakes to a = 0)",
                        p.start.v, p.start.a, r.p_min, r.p_max, range
                    ),
                ))
            }
        };
        // the start: run 0's direction (when known) and the stops so far
        let s0 = (n0 > 0).then(|| (stops[1] - stops[0]).signum());
        let mut dir0 = s0;
        let mut pos = vec![q0];
        let mut placeholders = Vec::new();
        let mut consumed_first = false;
        match lead(
            State {
                p: q0,
                v: v0,
                a: a0,
            },
            s0,
            &lim,
            j,
            START,
            force_brake[0],
        )? {
            Lead::Rest => {}
            Lead::Direct(side) => m.first = side,
            Lead::Away { side, dir } => {
                m.first = side;
                pos.push(q0);
                placeholders.push(1);
                dir0 = Some(dir);
            }
            Lead::Brake(p) => {
                brake_range(&p, START.0)?;
                pos[0] = p.end().p;
                if n0 > 0 && (stops[1] - pos[0]) * s0.unwrap_or(0.0) <= 0.0 {
                    // the brake passes the first turn (or the end) and stops beyond it: that
                    // turn is consumed, the next run starts from the brake's stop
                    if !force_brake[0] || stops[1] == pos[0] {
                        return Err(Error::infeasible(
                            Location::field(START.0).joint(j),
                            "braking the boundary velocity to rest carries the joint past its \
                             next turn (planner limitation: the acceleration opposes the velocity)",
                        ));
                    }
                    consumed_first = n0 >= 2;
                    dir0 = s0.map(|d| -d);
                }
                m.pre = Some(p);
            }
        }
        pos.extend_from_slice(&stops[if consumed_first { 2 } else { 1 }..]);
        if n0 == 0 && pos.len() > 1 {
            // moved away from a joint that never moves between via values: come back
            pos.push(qe);
        }
        // the end, as the start of the time-reversed motion
        let n = pos.len() - 1;
        let last_dir = dir0.map(|d| if n % 2 == 1 { d } else { -d });
        let back = (n > 0).then(|| -last_dir.unwrap_or(0.0));
        match lead(
            State {
                p: qe,
                v: -v1,
                a: a1,
            },
            back,
            &lim,
            j,
            END,
            force_brake[1],
        )? {
            Lead::Rest => {
                if n == 0 && pos[0] != qe {
                    dir0 = Some((qe - pos[0]).signum());
                    pos.push(qe);
                }
            }
            Lead::Direct(side) => m.last = side,
            Lead::Away { side, dir } => {
                m.last = side;
                if n == 0 {
                    // the placeholder stop sits at qe: pos = [start, qe, qe]
                    pos.extend([qe, qe]);
                    dir0 = Some(dir);
                } else {
                    pos.insert(n, qe);
                }
                placeholders.push(pos.len() - 2);
            }
            Lead::Brake(p) => {
                brake_range(&p, END.0)?;
                let pe = p.end().p;
                let post = reversed(&p);
                if n == 0 {
                    if pos[0] != pe {
                        dir0 = Some((pe - pos[0]).signum());
                        pos.push(pe);
                    }
                } else {
                    if (pe - pos[n - 1]) * last_dir.unwrap_or(0.0) <= 0.0 {
                        // passes the last turn (time reversed): consume it, when it is a
                        // via turn (not a stop placed for the start, not the start itself)
                        if !force_brake[1] || n < 2 || placeholders.contains(&(n - 1)) {
                            return Err(Error::infeasible(
                                Location::field(END.0).joint(j),
                                "braking the boundary velocity (time reversed) carries the joint \
                                 past its previous turn (planner limitation: the acceleration \
                                 opposes the velocity)",
                            ));
                        }
                        pos.remove(n - 1);
                        let n = pos.len() - 1;
                        pos[n] = pe;
                    } else {
                        pos[n] = pe;
                    }
                }
                m.post = Some(post);
            }
        }
        m.pos = pos;
        m.dir0 = dir0.unwrap_or(1.0);
        m.x = vec![0.0; m.pos.len()];
        m.range = range;
        // a single run that its two moving boundaries cannot share: go past its end, come back
        if m.n() == 1 && m.run_signed(0, &m.x).is_none() {
            m.insert_turns(false)?;
        }
        for &k in &placeholders {
            m.settle(k, false)?;
        }
        // a boundary run too short to meet its boundary state: overshoot the turn it ends at
        let n = m.n();
        if n >= 2 {
            if m.run_signed(0, &m.x).is_none() {
                m.settle(1, false)?;
            }
            if m.run_signed(n - 1, &m.x).is_none() {
                m.settle(n - 1, false)?;
            }
        }
        m.runs = (0..m.n())
            .map(|r| {
                m.run_signed(r, &m.x).ok_or_else(|| {
                    let field = if r == 0 { START.0 } else { END.0 };
                    Error::infeasible(
                        Location::field(field).joint(j),
                        format!(
                            "internal: run {r} from {} to {} cannot meet its sides",
                            m.pos[r],
                            m.pos[r + 1]
                        ),
                    )
                })
            })
            .collect::<Result<_>>()?;
        Ok(m)
    }

    /// Direction of run r (±1): the runs alternate, every stop between them being a turn.
    fn dir(&self, r: usize) -> f64 {
        if r.is_multiple_of(2) {
            self.dir0
        } else {
            -self.dir0
        }
    }

    /// Run r at its signed length (`None` when the length is not positive or too short for the
    /// sides).
    fn run_signed(&self, r: usize, x: &[f64]) -> Option<Run> {
        let d = self.dir(r) * (self.pos[r + 1] - self.pos[r]);
        if d <= 0.0 {
            return None;
        }
        let (s, e) = self.sides(r, x);
        min_time_run(s, e, d, &self.lim)
    }

    /// Replace the single run by three (two when a boundary is at rest): past its end to a stop,
    /// back behind its start to a stop, then to the end meeting the end state — the way to meet
    /// two moving boundaries too close to each other. `rest_only`: both new stops at rest (a
    /// dwell fits there). Sets the runs.
    fn insert_turns(&mut self, rest_only: bool) -> Result<()> {
        let (p0, p1) = (self.pos[0], self.pos[1]);
        let (fs, ls) = (self.first != Side::rest(), self.last != Side::rest());
        let placeholders: &[usize] = if fs && ls {
            // both new stops start at p0: the first one goes out as far as the start needs
            self.pos = vec![p0, p0, p0, p1];
            &[1, 2]
        } else if fs {
            self.pos = vec![p0, p1, p1];
            &[1]
        } else {
            self.pos = vec![p0, p0, p1];
            self.dir0 = -self.dir0;
            &[1]
        };
        self.x = vec![0.0; self.pos.len()];
        for &k in placeholders {
            self.settle(k, rest_only)?;
        }
        self.runs = (0..self.n())
            .map(|r| self.run_signed(r, &self.x))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                Error::infeasible(
                    Location::field(START.0).joint(self.j),
                    "internal: the runs of the extra turns cannot meet their sides",
                )
            })?;
        Ok(())
    }

    /// Place stop k (a turn between runs k−1 and k) and choose its acceleration: push it outward
    /// (in the direction of run k−1, which lengthens both runs by the same amount) by the least
    /// amount that makes both runs feasible, for each candidate acceleration (a grid, plus the
    /// ones of the hardest stop from each neighbouring boundary side), inside the position range;
    /// keep the fastest. `Error::Infeasible` naming the boundary field when no candidate fits.
    fn settle(&mut self, k: usize, rest_only: bool) -> Result<()> {
        let range = self.range;
        let n = self.n();
        let lim = self.lim;
        let out = self.dir(k - 1);
        let d_in = out * (self.pos[k] - self.pos[k - 1]);
        let d_out = out * (self.pos[k] - self.pos[k + 1]);
        let s_prev = if k == 1 {
            self.first
        } else {
            Side::turn(self.x[k - 1])
        };
        let e_next = if k + 1 == n {
            self.last
        } else {
            Side::turn(self.x[k + 1])
        };
        let xmax = lim.acceleration.min((2.0 * lim.jerk * lim.velocity).sqrt());
        let mut cands: Vec<f64> = (0..=12).map(|i| xmax * i as f64 / 12.0).collect();
        for side in [s_prev, e_next] {
            if let Side::Fixed { v, a } = side {
                let nat = (v + a * a.abs() / (2.0 * lim.jerk)).max(0.0);
                cands.push((2.0 * lim.jerk * nat).sqrt().min(xmax));
            }
        }
        cands.push(self.x[k]);
        if rest_only {
            cands = vec![0.0];
        }
        let scale = self.pos.iter().fold(1.0f64, |s, p| s.max(p.abs()));
        let eps = ROUNDING_RTOL * scale;
        let room = range.map(|[lo, hi]| {
            let tol = POSITION_RTOL * (hi - lo);
            if out > 0.0 {
                hi + tol - self.pos[k]
            } else {
                self.pos[k] - lo + tol
            }
        });
        // (time, x, extension, a neighbouring stop pushed out too: (index, amount))
        type Settled = (f64, f64, f64, Option<(usize, f64)>);
        let mut best: Option<Settled> = None;
        let (mut need_in, mut need_out) = (f64::INFINITY, f64::INFINITY);
        // a neighbouring turn i pushed out by p lengthens the run beyond it (run `beyond`):
        // the extra time of that run, if it stays feasible and inside the range
        let push = |i: usize, beyond: usize, p: f64| -> Option<f64> {
            let o = self.dir(i - 1);
            let q = self.pos[i] + o * p;
            if range.is_some_and(|[lo, hi]| {
                let tol = POSITION_RTOL * (hi - lo);
                q < lo - tol || q > hi + tol
            }) {
                return None;
            }
            let mut alt = self.clone();
            alt.pos[i] = q;
            let new = alt.run_signed(beyond, &alt.x)?.duration();
            let old = self
                .run_signed(beyond, &self.x)
                .map_or(new, |r| r.duration());
            Some(new - old)
        };
        for &x in &cands {
            let t = Side::turn(x);
            let (Some(m1), Some(m2)) = (
                run_min_distance(&s_prev, &t, &lim),
                run_min_distance(&t, &e_next, &lim),
            ) else {
                continue;
            };
            need_in = need_in.min(m1 - d_in);
            need_out = need_out.min(m2 - d_out);
            let margin = |e: f64| if e > 0.0 { e + eps } else { 0.0 };
            // (plus a margin when it moves: the stop's position is rounded)
            let both = margin(
                0.0f64
                    .max(m1 - d_in)
                    .max(m2 - d_out)
                    .max(eps - d_in)
                    .max(eps - d_out),
            );
            let mut options = vec![(both, None)];
            // or push the next turn out for run k's share (the previous one for run k−1's)
            if k + 1 < n {
                let e = margin(0.0f64.max(m1 - d_in).max(eps - d_in));
                let p = margin(m2 - d_out - e);
                if p > 0.0 {
                    options.push((e, Some((k + 1, p))));
                }
            }
            if k >= 2 {
                let e = margin(0.0f64.max(m2 - d_out).max(eps - d_out));
                let p = margin(m1 - d_in - e);
                if p > 0.0 {
                    options.push((e, Some((k - 1, p))));
                }
            }
            for (ext, nb) in options {
                if room.is_some_and(|r| ext > r) {
                    continue;
                }
                let (p_in, p_out) = match nb {
                    Some((i, p)) if i < k => (p, 0.0),
                    Some((_, p)) => (0.0, p),
                    None => (0.0, 0.0),
                };
                let (Some(r1), Some(r2)) = (
                    min_time_run(s_prev, t, d_in + ext + p_in, &lim),
                    min_time_run(t, e_next, d_out + ext + p_out, &lim),
                ) else {
                    continue;
                };
                let more = match nb {
                    Some((i, p)) => match push(i, if i < k { i - 1 } else { i }, p) {
                        Some(m) => m,
                        None => continue,
                    },
                    None => 0.0,
                };
                let time = r1.duration() + r2.duration() + more;
                if best.is_none_or(|b| time < b.0) {
                    best = Some((time, x, ext, nb));
                }
            }
        }
        if let Some((_, x, ext, nb)) = best {
            self.pos[k] += out * ext;
            self.x[k] = x;
            if let Some((i, p)) = nb {
                self.pos[i] += self.dir(i - 1) * p;
            }
            return Ok(());
        }
        // which boundary asks for too much room
        let start_side = k == 1 && self.first != Side::rest();
        let end_side = k + 1 == n && self.last != Side::rest();
        let room = room.unwrap_or(f64::INFINITY);
        if start_side && end_side && need_in <= room && need_out <= room {
            return Err(Error::infeasible(
                Location::field(START.0).joint(self.j),
                format!(
                    "the start and the end both push turn {k} outward: each fits alone ({need_in} \
                     and {need_out} rad, {room} rad left before the position limit), not \
                     together with one turn acceleration (planner limitation)"
                ),
            ));
        }
        let (field, side, need) = if start_side && (!end_side || need_in > room) {
            (START.0, s_prev, need_in)
        } else if end_side {
            (END.0, e_next, need_out)
        } else {
            (START.0, s_prev, need_in)
        };
        let (u, w) = match side {
            Side::Fixed { v, a } => (v, a),
            Side::Free { v } => (v, 0.0),
        };
        if need <= room {
            return Err(Error::infeasible(
                Location::field(field).joint(self.j),
                format!(
                    "stopping from {u} rad/s needs {need} rad beyond {}, which fits ({room} rad \
                     left before the position limit), but with that turn acceleration the runs \
                     next to turn {k} need more room than pushing one more turn out gives \
                     (planner limitation)",
                    self.pos[k]
                ),
            ));
        }
        Err(Error::infeasible(
            Location::field(field).joint(self.j),
            format!(
                "stopping from {u} rad/s (acceleration {w} along the motion{}) needs {need} rad \
                 beyond {}, {room} rad left before the position limit{}",
                if field == END.0 {
                    ", time reversed"
                } else {
                    ""
                },
                self.pos[k],
                if w < 0.0 {
                    " (planner limitation: with the acceleration opposing the velocity the runs \
                     first bring it to 0, the hardest stop is shorter)"
                } else {
                    ""
                }
            ),
        ))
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
            // each sweep keeps what it gained, so a time limit can stop between sweeps
            if crate::interrupt::requested() || crate::interrupt::stop_at_deadline() {
                return; // `prepare` reports an interruption
            }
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
                // each run's peak is solved from the last peak found for it (the search moves
                // v by ever smaller steps, so the Newton iteration starts next to the root)
                let peaks: Cell<[Option<f64>; 2]> = Cell::new([None; 2]);
                let f = |v: f64| {
                    let ((s0, e0), (s1, e1)) = sides(v);
                    let [h0, h1] = peaks.get();
                    match (
                        min_time_run_from(s0, e0, self.dist(k - 1), &self.lim, h0),
                        min_time_run_from(s1, e1, self.dist(k), &self.lim, h1),
                    ) {
                        (Some(a), Some(b)) => {
                            peaks.set([Some(a.v_m), Some(b.v_m)]);
                            a.duration() + b.duration()
                        }
                        _ => f64::INFINITY,
                    }
                };
                // Brent's minimisation on [0, cap], then the best of it, both ends and the
                // current value (so the pair's time never rises)
                let (xb, fb) = brent_min(&f, floor, cap, SEARCH_RTOL * cap);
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
            if before - total <= ROUNDING_RTOL * before {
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
        let dwell_here = |k: usize, out: &mut Vec<Profile>| {
            if let Some((kd, t)) = self.dwell_at {
                if kd == k && t > 0.0 {
                    out.push(dwell(self.pos[k], t));
                }
            }
        };
        for (r, run) in self.runs.iter().enumerate() {
            dwell_here(r, &mut out);
            let p = run.profile().oriented(self.pos[r], self.sign(r));
            out.push(match scale {
                Some(k) => p.time_scaled(k),
                None => p,
            });
        }
        dwell_here(self.runs.len(), &mut out);
        if let Some(p) = &self.post {
            out.push(p.clone());
        }
        out
    }

    /// A stop where the joint is at rest with zero acceleration (a dwell fits there), if any.
    fn rest_stop(&self) -> Option<usize> {
        let n = self.n();
        if n == 0 {
            return None;
        }
        if self.first == Side::rest() {
            return Some(0);
        }
        if let Some(k) = (1..n).find(|&k| self.x[k] == 0.0) {
            return Some(k);
        }
        (self.last == Side::rest()).then_some(n)
    }

    /// Re-solve every run at the current stops and turn accelerations; whether all exist.
    fn resolve_runs(&mut self) -> bool {
        match (0..self.n())
            .map(|r| self.run_signed(r, &self.x))
            .collect::<Option<Vec<_>>>()
        {
            Some(runs) => {
                self.runs = runs;
                true
            }
            None => false,
        }
    }

    /// Stretch one run (longest first) so that the joint lasts `t`; whether one could be.
    fn stretch_one(&mut self, t: f64) -> bool {
        let extra = t - self.duration();
        let mut order: Vec<usize> = (0..self.n()).collect();
        order.sort_by(|&a, &b| self.runs[b].duration().total_cmp(&self.runs[a].duration()));
        for r in order {
            let (s, e) = self.sides(r, &self.x);
            let target = self.runs[r].duration() + extra;
            if let Some(run) = stretch_run(s, e, self.dist(r), &self.lim, target) {
                self.runs[r] = run;
                return true;
            }
        }
        false
    }

    /// Bring the joint to duration `t` exactly (≥ its own time); returns its profiles.
    ///
    /// A joint with zero boundary values is played slower (exact time scaling). Otherwise, in
    /// order: stretch one run (longest first); dwell after the start brake; dwell at a stop at
    /// rest; make one turn a rest (its acceleration 0, the two runs re-solved) and dwell there;
    /// lower one turn's acceleration and stretch; for a single run, extra turns.
    pub fn synchronise(&mut self, t: f64) -> Result<Vec<Profile>> {
        let own = self.duration();
        if t <= own * (1.0 + ULP_RTOL) || self.n() == 0 && self.pre.is_none() {
            return Ok(self.profiles(None));
        }
        if self.scalable() {
            return Ok(self.profiles(Some(t / own)));
        }
        let extra = t - own;
        if self.stretch_one(t) {
            return Ok(self.profiles(None));
        }
        if self.pre.is_some() {
            self.dwell_after_pre = extra;
            return Ok(self.profiles(None));
        }
        if let Some(k) = self.rest_stop() {
            self.dwell_at = Some((k, extra));
            return Ok(self.profiles(None));
        }
        for k in 1..self.n() {
            // turn k at rest (pushed outward if its runs then need more room), a dwell there
            let mut alt = self.clone();
            alt.x[k] = 0.0;
            if alt.settle(k, true).is_err() || !alt.resolve_runs() {
                continue;
            }
            let own2 = alt.duration();
            if own2 <= t {
                alt.dwell_at = Some((k, t - own2));
                *self = alt;
                return Ok(self.profiles(None));
            }
        }
        // a lower acceleration at one turn (same stops) can make a run stretchable
        for k in 1..self.n() {
            for f in [0.75, 0.5, 0.25, 0.1, 0.03] {
                let mut alt = self.clone();
                alt.x[k] *= f;
                let (Some(r1), Some(r2)) =
                    (alt.run_signed(k - 1, &alt.x), alt.run_signed(k, &alt.x))
                else {
                    continue;
                };
                alt.runs[k - 1] = r1;
                alt.runs[k] = r2;
                if alt.duration() <= t && alt.stretch_one(t) {
                    *self = alt;
                    return Ok(self.profiles(None));
                }
            }
        }
        // a single run between two moving boundaries: two extra turns at rest, a dwell there
        // (first with the fastest turn accelerations, synchronised in turn — it has stops —,
        // then with both turns at rest)
        if self.n() == 1 && self.pre.is_none() && self.post.is_none() {
            for rest_only in [false, true] {
                let mut alt = self.clone();
                if alt.insert_turns(rest_only).is_ok() && alt.duration() <= t {
                    if let Ok(p) = alt.synchronise(t) {
                        *self = alt;
                        return Ok(p);
                    }
                }
            }
        }
        Err(Error::infeasible(
            Location::field("duration").joint(self.j),
            format!(
                "cannot slow this joint from {own} s to the slowest joint's {t} s without \
                 breaking its boundary conditions"
            ),
        ))
    }

    /// The least duration above `t` that this joint certainly reaches: the own time of one of
    /// its other structures with a stop at rest (a turn made a rest; a single run given two
    /// extra turns at rest), from which every longer duration is a dwell away.
    pub(crate) fn later_duration(&self, t: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        let mut consider = |d: f64| {
            if d > t && best.is_none_or(|b| d < b) {
                best = Some(d);
            }
        };
        for k in 1..self.n() {
            let mut alt = self.clone();
            alt.x[k] = 0.0;
            if alt.settle(k, true).is_ok() && alt.resolve_runs() {
                consider(alt.duration());
            }
        }
        if self.n() == 1 && self.pre.is_none() && self.post.is_none() {
            let mut alt = self.clone();
            if alt.insert_turns(true).is_ok() {
                consider(alt.duration());
            }
        }
        best
    }

    /// When the joint passes each via point, given its profiles laid end to end: the first
    /// instant, after the previous via point's, at which it is at the via value (a stop exactly
    /// at a turn value within 1e-12 of the values' scale); the last via point at the end.
    pub(crate) fn via_times(&self, profiles: &[Profile], total: f64) -> Vec<f64> {
        let nv = self.cut.dedup_of_via.len();
        let mut out = vec![0.0; nv];
        let scale = self.cut.values.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let mut passage = Passage::new(profiles, ROUNDING_RTOL * scale);
        for i in 1..nv.saturating_sub(1) {
            let k = self.cut.dedup_of_via[i];
            out[i] = if k == self.cut.dedup_of_via[i - 1] {
                out[i - 1]
            } else {
                passage.next(self.cut.values[k]).unwrap_or(total)
            };
        }
        if nv > 1 {
            out[nv - 1] = total;
        }
        out
    }
}

/// The phases of profiles laid end to end, and a cursor: finds successive first passages.
struct Passage {
    /// (start time, start state, jerk, duration) of every phase.
    phases: Vec<(f64, State, f64, f64)>,
    /// Current phase and the time inside it.
    at: (usize, f64),
    tol: f64,
}

impl Passage {
    fn new(profiles: &[Profile], tol: f64) -> Passage {
        let mut phases = Vec::new();
        let mut t = 0.0;
        for p in profiles {
            let mut s = p.start;
            for ph in &p.phases {
                if ph.duration > 0.0 {
                    phases.push((t, s, ph.jerk, ph.duration));
                }
                s = s.advance(ph.jerk, ph.duration);
                t += ph.duration;
            }
        }
        Passage {
            phases,
            at: (0, 0.0),
            tol,
        }
    }

    /// The first instant from the cursor on at which the position is `target` (each phase is
    /// split where its velocity vanishes, so the pieces are monotone; bisection inside).
    fn next(&mut self, target: f64) -> Option<f64> {
        let (i0, tau0) = self.at;
        for i in i0..self.phases.len() {
            let (t0, s, jk, dur) = self.phases[i];
            let from = if i == i0 { tau0 } else { 0.0 };
            let mut cuts = vec![from];
            // v(τ) = v + a τ + j τ²/2 = 0
            let (qa, qb, qc) = (0.5 * jk, s.a, s.v);
            // the textbook pair, not the cancellation-free `numeric::quadratic_roots`: the
            // passages are bisected between these cuts, and the cancellation-free roots move
            // some via instants by rounding units (the bisection's last step lands elsewhere);
            // kept so that the planner's outputs stay bit-identical
            let mut roots = Vec::new();
            if qa == 0.0 {
                if qb != 0.0 {
                    roots.push(-qc / qb);
                }
            } else {
                let d = qb * qb - 4.0 * qa * qc;
                if d >= 0.0 {
                    let sq = d.sqrt();
                    roots.push((-qb - sq) / (2.0 * qa));
                    roots.push((-qb + sq) / (2.0 * qa));
                }
            }
            roots.sort_by(f64::total_cmp);
            cuts.extend(roots.into_iter().filter(|&r| r > from && r < dur));
            cuts.push(dur);
            let f = |tau: f64| s.advance(jk, tau).p - target;
            for w in cuts.windows(2) {
                let (mut lo, mut hi) = (w[0], w[1]);
                let (flo, fhi) = (f(lo), f(hi));
                if flo.abs() <= self.tol {
                    self.at = (i, lo);
                    return Some(t0 + lo);
                }
                if flo * fhi < 0.0 {
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        if (f(mid) < 0.0) == (flo < 0.0) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    self.at = (i, hi);
                    return Some(t0 + hi);
                }
                if fhi.abs() <= self.tol {
                    self.at = (i, hi);
                    return Some(t0 + hi);
                }
            }
        }
        None
    }
}

/// Every joint's motion at its own minimum time (turn accelerations optimised, not yet
/// synchronised), and the time with all turn accelerations zero (a stage of the report). The
/// torque stage (`strict::torque`) starts from these.
pub(crate) fn prepare(task: &Task) -> Result<(Vec<JointMotion>, f64)> {
    let mut joints: Vec<JointMotion> = (0..task.n_joints())
        .map(|j| JointMotion::new(task, j))
        .collect::<Result<_>>()?;
    let stop_all = joints.iter().map(|m| m.duration()).fold(0.0f64, f64::max);
    // the joints are independent until they are synchronised: one per rayon task (the result
    // does not depend on the thread count)
    let deadline = crate::interrupt::current();
    joints.par_iter_mut().for_each(|m| {
        crate::interrupt::within(deadline.clone(), || m.optimise_turns());
    });
    crate::interrupt::check()?;
    Ok((joints, stop_all))
}

/// Plan the unconstrained path.
pub fn plan(task: &Task) -> Result<MethodOutput> {
    plan_to(task, None)
}

/// Plan the unconstrained path with every joint synchronised to `target` seconds when given
/// (at least the slowest joint's own time, else `Error::Infeasible` on `duration`), else to
/// the slowest joint's time. With a target, a joint that cannot last exactly that long (moving
/// boundaries leave gaps in the durations it can take) is `Error::Infeasible` naming it.
pub fn plan_to(task: &Task, target: Option<f64>) -> Result<MethodOutput> {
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
    let t_own = t;
    if let Some(tt) = target {
        if tt < t {
            return Err(Error::infeasible(
                Location::field("duration"),
                format!("{tt} s is below the slowest joint's least time {t} s"),
            ));
        }
    }
    // synchronise; a joint that cannot last t (moving boundaries leave gaps in the durations it
    // can take) raises t to a duration it certainly reaches, and all joints start over (not
    // with a target: that is the duration asked for)
    let mut t = target.unwrap_or(t);
    let mut synced = None;
    for _ in 0..4 {
        let mut js = joints.clone();
        match js
            .iter_mut()
            .map(|m| m.synchronise(t))
            .collect::<Result<Vec<_>>>()
        {
            Ok(p) => {
                synced = Some((js, p));
                break;
            }
            Err(e) => {
                let later = e
                    .location()
                    .joint
                    .filter(|_| e.location().field == "duration")
                    .and_then(|j| joints[j].later_duration(t));
                match (later, target) {
                    (Some(tl), Some(tt)) => {
                        return Err(Error::infeasible(
                            e.location().clone(),
                            format!(
                                "this joint cannot last exactly {tt} s with its boundary \
                                 velocities and accelerations; it can last {tl} s and longer"
                            ),
                        ))
                    }
                    (Some(tl), None) if tl > t => t = tl,
                    _ => return Err(e),
                }
            }
        }
    }
    let Some((synced_joints, profiles)) = synced else {
        return Err(Error::infeasible(
            Location::field("duration"),
            "cannot bring the joints to one duration (moving boundaries)",
        ));
    };
    joints = synced_joints;
    let mut pieces = Vec::with_capacity(nj);
    let mut via_cols = Vec::with_capacity(nj);
    for (m, profs) in joints.iter().zip(&profiles) {
        via_cols.push(m.via_times(profs, t));
        pieces.push(to_piecewise(profs, m.constant, t, m.j)?);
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
            ("turn accelerations optimised".into(), t_own),
            ("joints synchronised".into(), t),
        ],
        search_history: vec![],
        notes: vec![],
    })
}
