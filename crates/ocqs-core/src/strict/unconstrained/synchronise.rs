//! Step 4 of the unconstrained planner: bring every joint to one duration.
//!
//! Each joint is planned at its own minimum time; the path is unconstrained, so only the start
//! and the end must coincide, and every joint is slowed to the slowest one's time. A joint with
//! zero boundary values is played slower by an exact uniform time scaling `t → k t` (v, a, j
//! divided by k, k², k³). Otherwise its boundary states must be kept: one run is stretched (a
//! lower peak velocity), or the joint dwells at rest somewhere, possibly after a turn is made a
//! rest. Moving boundaries can leave gaps in the durations a joint can take; then the common time
//! is raised to one every joint reaches ([`JointMotion::later_duration`]) and all start over.

use super::anchor::anchored_at_end;
use super::JointMotion;
use crate::error::{Error, Location, Result};
use crate::numeric::tolerance::ULP_RTOL;
use crate::profile::{stretch_run, Profile, Side};
use crate::strict::dwell;

/// The joints synchronised to one duration: `target` when given (the duration asked for; a
/// joint that cannot last exactly that long is `Error::Infeasible` naming it), else `t` (the
/// slowest joint's own time), raised when a joint cannot last `t` to a duration it certainly
/// reaches (at most 4 attempts). Returns the synchronised joints, their profiles and the
/// common duration.
pub(super) fn synchronise_joints(
    joints: &[JointMotion],
    t: f64,
    target: Option<f64>,
) -> Result<(Vec<JointMotion>, Vec<Vec<Profile>>, f64)> {
    let mut t = target.unwrap_or(t);
    for _ in 0..4 {
        let mut js = joints.to_vec();
        match js
            .iter_mut()
            .map(|m| m.synchronise(t))
            .collect::<Result<Vec<_>>>()
        {
            Ok(p) => return Ok((js, p, t)),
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
    Err(Error::infeasible(
        Location::field("duration"),
        "cannot bring the joints to one duration (moving boundaries)",
    ))
}

impl JointMotion {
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
        // a run (or the end's brake) arriving from far beyond the via values, or drifting off
        // its stop, is laid out from its exact end (`anchor`)
        let values = self.cut.values.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (r, run) in self.runs.iter().enumerate() {
            dwell_here(r, &mut out);
            let p = run.profile().oriented(self.pos[r], self.sign(r));
            let p = match scale {
                Some(k) => p.time_scaled(k),
                None => p,
            };
            out.extend(anchored_at_end(p, self.pos[r + 1], values));
        }
        dwell_here(self.runs.len(), &mut out);
        if let Some(p) = &self.post {
            // the end brake, played backward, ends at the last via value
            let qe = self.cut.values.last().copied().unwrap_or(p.end().p);
            out.extend(anchored_at_end(p.clone(), qe, values));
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
        if self.dwell_at_a_rested_turn(t) || self.stretch_after_a_lower_turn(t) {
            return Ok(self.profiles(None));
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

    /// The first turn that can be made a rest (acceleration 0, pushed outward if its runs then
    /// need more room) with the joint still within `t`: the joint becomes that, dwelling there
    /// for the rest of `t`. Whether one was found.
    fn dwell_at_a_rested_turn(&mut self, t: f64) -> bool {
        for k in 1..self.n() {
            let mut alt = self.clone();
            alt.x[k] = 0.0;
            if alt.settle(k, true).is_err() || !alt.resolve_runs() {
                continue;
            }
            let own2 = alt.duration();
            if own2 <= t {
                alt.dwell_at = Some((k, t - own2));
                *self = alt;
                return true;
            }
        }
        false
    }

    /// A lower acceleration at one turn (same stops) can make a run stretchable: the first turn
    /// and factor (0.75 down to 0.03) with which one run stretches to `t`; the joint becomes
    /// that. Whether one was found.
    fn stretch_after_a_lower_turn(&mut self, t: f64) -> bool {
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
                    return true;
                }
            }
        }
        false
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
}
