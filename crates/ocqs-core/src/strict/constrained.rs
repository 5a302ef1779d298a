//! Strict planner, constrained path: every joint is at via point i at one common instant t_i.
//!
//! The segment between via points i and i+1 lasts `h_i` for every joint. Per joint, the state at
//! each via point is chosen: at a *turn* (local extremum of the joint's values) it stops with an
//! acceleration `x ≥ 0` toward its next motion; where it *passes* (strictly monotone through) it
//! moves at a velocity `w ≥ 0` along its motion with zero acceleration; next to a repeated value it
//! rests. Given the via states, each joint's segment is a monotone [`crate::profile`] run whose
//! least time is `T*_ij` and which can be stretched to the durations of [`stretch_intervals`]; the
//! segment lasts `h_i = max_j T*_ij`, feasible when `h_i` lies in every joint's intervals.
//!
//! Start: every via state at rest (`x = w = 0`), always feasible (rest-to-rest runs stretch without
//! bound). Then a coordinate search over the via states, in the spirit of the paper's §III.6
//! search: for each (via point, joint) variable a coarse scan of its range, refined by golden
//! section, minimising `h_{i−1} + h_i`, accepting only feasible improvements; sweeps until a sweep
//! gains less than 1e-9 of the total.

use super::unconstrained::reversed;
use super::{brake, check, dwell, joint_limits, to_piecewise};
use crate::error::{Error, Location, Result};
use crate::plan::{JointRow, MethodOutput};
use crate::profile::{
    in_intervals, min_time_run, stretch_intervals, stretch_run, KinLimits, Profile, Side,
};
use crate::task::{AngleUnit, Task};
use crate::trajectory::Trajectory;

/// The kind of state a joint has at an interior via point.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Turn,
    Pass,
    Rest,
}

/// The state of joint j at via point i.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ViaState {
    /// Task boundary (joint coordinates).
    Boundary {
        v: f64,
        a: f64,
    },
    /// Stop with acceleration magnitude x toward the next motion.
    Turn(f64),
    /// Pass at speed w along the motion, zero acceleration.
    Pass(f64),
    Rest,
}

/// One joint's segment: an optional brake, the run (or a rest), an optional reversed brake.
#[derive(Debug, Clone)]
struct Segment {
    pre: Option<Profile>,
    /// start position, sign, sides, distance
    run: Option<(f64, f64, Side, Side, f64)>,
    post: Option<Profile>,
    at: f64,
}

impl Segment {
    fn edges(&self) -> f64 {
        self.pre.as_ref().map_or(0.0, |p| p.duration())
            + self.post.as_ref().map_or(0.0, |p| p.duration())
    }
    /// Least time of the segment and the durations it can be stretched to; None if it has no
    /// monotone run.
    fn times(&self, lim: &KinLimits) -> Option<SegTimes> {
        let e = self.edges();
        match self.run {
            None => Some(SegTimes {
                fast: e,
                reach: vec![(e, f64::INFINITY)],
            }),
            Some((_, _, s, t, d)) => {
                let fast = e + min_time_run(s, t, d, lim)?.duration();
                let reach = if self.pre.is_some() || self.post.is_some() {
                    // a dwell at the brake's rest absorbs any extra time
                    vec![(fast, f64::INFINITY)]
                } else {
                    stretch_intervals(s, t, d, lim)?
                        .into_iter()
                        .map(|(a, b)| (a + e, b + e))
                        .collect()
                };
                Some(SegTimes { fast, reach })
            }
        }
    }
    /// The profiles lasting exactly `h`.
    fn profiles(&self, h: f64, lim: &KinLimits) -> Option<Vec<Profile>> {
        let mut out = Vec::new();
        let e = self.edges();
        if let Some(p) = &self.pre {
            out.push(p.clone());
        }
        match self.run {
            None => {
                let rest = h - e;
                if rest > 0.0 {
                    let p = self.pre.as_ref().map_or(self.at, |p| p.end().p);
                    out.push(dwell(p, rest));
                }
            }
            Some((p0, s, a, b, d)) => {
                let fast = min_time_run(a, b, d, lim)?;
                let want = h - e;
                let run = if self.pre.is_some() || self.post.is_some() {
                    if want > fast.duration() {
                        let at = self.pre.as_ref().map_or(p0, |p| p.end().p);
                        if self.pre.is_some() {
                            out.push(dwell(at, want - fast.duration()));
                            fast
                        } else {
                            let r = fast.profile().oriented(p0, s);
                            out.push(r.clone());
                            out.push(dwell(r.end().p, want - fast.duration()));
                            if let Some(p) = &self.post {
                                out.push(p.clone());
                            }
                            return Some(out);
                        }
                    } else {
                        fast
                    }
                } else {
                    stretch_run(a, b, d, lim, want)?
                };
                out.push(run.profile().oriented(p0, s));
            }
        }
        if let Some(p) = &self.post {
            out.push(p.clone());
        }
        Some(out)
    }
}

/// Least time of one joint's segment and the durations it can be stretched to.
#[derive(Debug, Clone, Default)]
struct SegTimes {
    fast: f64,
    reach: Vec<(f64, f64)>,
}

struct Planner<'a> {
    task: &'a Task,
    lims: Vec<KinLimits>,
    /// q[j][i]
    q: Vec<Vec<f64>>,
    kinds: Vec<Vec<Kind>>,
    states: Vec<Vec<ViaState>>,
    /// cached times of segment i for joint j: times[j][i]
    times: Vec<Vec<SegTimes>>,
}

impl<'a> Planner<'a> {
    fn segment(&self, j: usize, i: usize, states: &[ViaState]) -> Option<Segment> {
        let lim = &self.lims[j];
        let (qa, qb) = (self.q[j][i], self.q[j][i + 1]);
        let d = (qb - qa).abs();
        let s = (qb - qa).signum();
        let mut seg = Segment {
            pre: None,
            run: None,
            post: None,
            at: qa,
        };
        let mut pa = qa;
        let mut pb = qb;
        let start = match states[i] {
            ViaState::Boundary { v, a } => {
                let side = Side::Fixed { v: s * v, a: s * a };
                if d > 0.0 && side.is_direct(lim) {
                    side
                } else if v == 0.0 && a == 0.0 {
                    Side::rest()
                } else {
                    let p = brake(qa, v, a, lim)?;
                    pa = p.end().p;
                    seg.pre = Some(p);
                    Side::rest()
                }
            }
            ViaState::Turn(x) => Side::turn(x),
            ViaState::Pass(w) => Side::Fixed { v: w, a: 0.0 },
            ViaState::Rest => Side::rest(),
        };
        let end = match states[i + 1] {
            ViaState::Boundary { v, a } => {
                let side = Side::Fixed {
                    v: s * v,
                    a: -s * a,
                };
                if d > 0.0 && side.is_direct(lim) {
                    side
                } else if v == 0.0 && a == 0.0 {
                    Side::rest()
                } else {
                    let p = reversed(&brake(qb, -v, a, lim)?);
                    pb = p.start.p;
                    seg.post = Some(p);
                    Side::rest()
                }
            }
            ViaState::Turn(x) => Side::turn(x),
            ViaState::Pass(w) => Side::Fixed { v: w, a: 0.0 },
            ViaState::Rest => Side::rest(),
        };
        let dd = (pb - pa).abs();
        if dd > 0.0 {
            let ss = (pb - pa).signum();
            if d > 0.0 && ss != s {
                return None; // a brake carried the joint past the segment's end
            }
            // after a brake both sides are at rest, so the direction may be either
            seg.run = Some((pa, ss, start, end, dd));
        }
        Some(seg)
    }

    fn seg_times(&self, j: usize, i: usize, states: &[ViaState]) -> Option<SegTimes> {
        self.segment(j, i, states)?.times(&self.lims[j])
    }

    /// h_i for the cached times, if feasible.
    fn h(&self, i: usize, override_j: Option<(usize, &SegTimes)>) -> f64 {
        let nj = self.q.len();
        let t = |j: usize| match override_j {
            Some((oj, tt)) if oj == j => tt,
            _ => &self.times[j][i],
        };
        let h = (0..nj).map(|j| t(j).fast).fold(0.0f64, f64::max);
        if (0..nj).all(|j| in_intervals(&t(j).reach, h)) {
            h
        } else {
            f64::INFINITY
        }
    }

    fn total(&self) -> f64 {
        (0..self.q[0].len() - 1).map(|i| self.h(i, None)).sum()
    }

    /// Cost h_{i−1} + h_i with joint j's state at via i set to `st`.
    fn local_cost(&self, j: usize, i: usize, st: ViaState) -> Option<(f64, SegTimes, SegTimes)> {
        let mut states = self.states[j].clone();
        states[i] = st;
        let t0 = self.seg_times(j, i - 1, &states)?;
        let t1 = self.seg_times(j, i, &states)?;
        let c = self.h(i - 1, Some((j, &t0))) + self.h(i, Some((j, &t1)));
        c.is_finite().then_some((c, t0, t1))
    }

    fn search(&mut self) {
        let nj = self.q.len();
        let n = self.q[0].len();
        for _sweep in 0..6 {
            let before = self.total();
            for i in 1..n - 1 {
                for j in 0..nj {
                    let kind = self.kinds[j][i];
                    let (hi, make): (f64, fn(f64) -> ViaState) = match kind {
                        Kind::Rest => continue,
                        Kind::Turn => (
                            self.lims[j]
                                .acceleration
                                .min((2.0 * self.lims[j].jerk * self.lims[j].velocity).sqrt()),
                            ViaState::Turn,
                        ),
                        Kind::Pass => (self.lims[j].velocity, ViaState::Pass),
                    };
                    let cur = match self.states[j][i] {
                        ViaState::Turn(x) | ViaState::Pass(x) => x,
                        _ => 0.0,
                    };
                    let f = |v: f64| {
                        self.local_cost(j, i, make(v))
                            .map_or(f64::INFINITY, |c| c.0)
                    };
                    let mut best = (cur, f(cur));
                    // coarse scan, then golden section around the best cell
                    let cells = 12;
                    let mut best_cell = 0;
                    for c in 0..=cells {
                        let v = hi * c as f64 / cells as f64;
                        let fv = f(v);
                        if fv < best.1 {
                            best = (v, fv);
                            best_cell = c;
                        }
                    }
                    if best.0 != cur || best_cell > 0 {
                        let g = 0.5 * (5f64.sqrt() - 1.0);
                        let step = hi / cells as f64;
                        let (mut a, mut b) = ((best.0 - step).max(0.0), (best.0 + step).min(hi));
                        let mut c = b - g * (b - a);
                        let mut d = a + g * (b - a);
                        let (mut fc, mut fd) = (f(c), f(d));
                        for _ in 0..24 {
                            if fc <= fd {
                                b = d;
                                d = c;
                                fd = fc;
                                c = b - g * (b - a);
                                fc = f(c);
                            } else {
                                a = c;
                                c = d;
                                fc = fd;
                                d = a + g * (b - a);
                                fd = f(d);
                            }
                        }
                        for (v, fv) in [(c, fc), (d, fd)] {
                            if fv < best.1 {
                                best = (v, fv);
                            }
                        }
                    }
                    if best.0 != cur && best.1.is_finite() {
                        if let Some((_, t0, t1)) = self.local_cost(j, i, make(best.0)) {
                            self.states[j][i] = make(best.0);
                            self.times[j][i - 1] = t0;
                            self.times[j][i] = t1;
                        }
                    }
                }
            }
            let after = self.total();
            if before - after <= 1e-9 * before {
                break;
            }
        }
    }
}

/// Plan the constrained path.
pub fn plan(task: &Task) -> Result<MethodOutput> {
    let nj = task.n_joints();
    let n = task.n_via();
    let lims: Vec<KinLimits> = (0..nj).map(|j| joint_limits(task, j)).collect();
    let q: Vec<Vec<f64>> = (0..nj).map(|j| task.joint_via(j)).collect();
    let kinds: Vec<Vec<Kind>> = q
        .iter()
        .map(|qj| {
            (0..n)
                .map(|i| {
                    if i == 0 || i == n - 1 {
                        return Kind::Rest;
                    }
                    let p = (qj[i] - qj[i - 1]) * (qj[i + 1] - qj[i]);
                    if p < 0.0 {
                        Kind::Turn
                    } else if p > 0.0 {
                        Kind::Pass
                    } else {
                        Kind::Rest
                    }
                })
                .collect()
        })
        .collect();
    let states: Vec<Vec<ViaState>> = (0..nj)
        .map(|j| {
            (0..n)
                .map(|i| {
                    if i == 0 {
                        ViaState::Boundary {
                            v: task.start_velocity()[j],
                            a: task.start_acceleration()[j],
                        }
                    } else if i == n - 1 {
                        ViaState::Boundary {
                            v: task.end_velocity()[j],
                            a: task.end_acceleration()[j],
                        }
                    } else {
                        match kinds[j][i] {
                            Kind::Turn => ViaState::Turn(0.0),
                            Kind::Pass => ViaState::Pass(0.0),
                            Kind::Rest => ViaState::Rest,
                        }
                    }
                })
                .collect()
        })
        .collect();
    let mut pl = Planner {
        task,
        lims,
        q,
        kinds,
        states,
        times: vec![],
    };
    let mut times = vec![vec![SegTimes::default(); n - 1]; nj];
    for (j, row) in times.iter_mut().enumerate() {
        for (i, t) in row.iter_mut().enumerate() {
            *t = pl.seg_times(j, i, &pl.states[j]).ok_or_else(|| {
                let (field, at) = if i == 0 {
                    ("start_velocity", 0)
                } else {
                    ("end_velocity", n - 1)
                };
                Error::infeasible(
                    Location::field(field).joint(j).via_point(at),
                    "the boundary velocity and acceleration cannot be brought to rest before \
                     the next via point within the limits",
                )
            })?;
        }
    }
    pl.times = times;
    let stop_all = pl.total();
    if !stop_all.is_finite() {
        // name the joint whose segment cannot last as long as the slowest joint's
        for i in 0..n - 1 {
            let h = (0..nj).map(|j| pl.times[j][i].fast).fold(0.0f64, f64::max);
            if let Some(j) = (0..nj).find(|&j| !in_intervals(&pl.times[j][i].reach, h)) {
                return Err(Error::infeasible(
                    Location::field("duration").joint(j).via_point(i),
                    format!(
                        "with its boundary velocity and acceleration this joint cannot take the \
                         {h} s the slowest joint needs between via points {i} and {}",
                        i + 1
                    ),
                ));
            }
        }
    }
    pl.search();
    let h: Vec<f64> = (0..n - 1).map(|i| pl.h(i, None)).collect();
    let mut t_via = vec![0.0; n];
    for i in 0..n - 1 {
        t_via[i + 1] = t_via[i] + h[i];
    }
    let total = t_via[n - 1];
    if total <= 0.0 {
        return Err(Error::task(
            Location::field("via_points"),
            "no joint moves: every via point is the same and the boundary values are zero",
        ));
    }
    let mut pieces = Vec::with_capacity(nj);
    let mut own = Vec::with_capacity(nj);
    for j in 0..nj {
        let mut profs = Vec::new();
        for (i, &hi) in h.iter().enumerate() {
            let seg = pl.segment(j, i, &pl.states[j]).ok_or_else(|| {
                Error::infeasible(
                    Location::field("via_points").joint(j).via_point(i),
                    "internal",
                )
            })?;
            let p = seg.profiles(hi, &pl.lims[j]).ok_or_else(|| {
                Error::infeasible(
                    Location::field("duration").joint(j).via_point(i),
                    "internal: segment cannot be stretched to the common time",
                )
            })?;
            profs.extend(p);
        }
        own.push(pl.times[j].iter().map(|t| t.fast).sum::<f64>());
        pieces.push(to_piecewise(&profs, pl.q[j][0], total, j)?);
    }
    let via_times: Vec<Vec<f64>> = t_via.iter().map(|&t| vec![t.min(total); nj]).collect();
    let traj = Trajectory::new(pieces, via_times, AngleUnit::Rad)?;
    check(&traj, pl.task, true)?;
    let table = (0..nj)
        .map(|j| JointRow {
            joint: j,
            minimized_time: Some(own[j]),
            compensated_time: Some(total),
            ..Default::default()
        })
        .collect();
    Ok(MethodOutput {
        trajectory: traj,
        table,
        stages: vec![
            ("stops at every via point".into(), stop_all),
            ("via states searched".into(), total),
        ],
        search_history: vec![],
        notes: vec![],
    })
}
