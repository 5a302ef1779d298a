//! Step 5 of the unconstrained planner: when each joint passes its via points.
//!
//! On the unconstrained path each joint passes its own via values in order, on its own clock
//! (§III.4.2), so a via instant is per joint: the first instant, after the previous via point's,
//! at which the synchronised profiles are at the via value (within a rounding unit of the values'
//! scale: a turn, where the joint stops, is met there). A value passed while moving (also one a
//! boundary carries the joint past before it comes back) is found by bisection on a monotone
//! piece of a phase ([`Passage`]).

use super::JointMotion;
use crate::numeric::tolerance::ROUNDING_RTOL;
use crate::profile::{Profile, State};

impl JointMotion {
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
