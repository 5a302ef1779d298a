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
use crate::numeric::CompensatedSum;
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
        // on the pieces' own clock and states (`Profile::append_pieces`): a naive running time
        // drifts from the breaks over thousands of phases, and a residual acceleration after a
        // ramp to zero, integrated over a long cruise, would move the passages off the pieces
        let mut phases = Vec::new();
        let mut clock = CompensatedSum::default();
        for p in profiles {
            let mut s = p.start;
            for ph in &p.phases {
                if ph.duration > 0.0 {
                    phases.push((clock.value(), s, ph.jerk, ph.duration));
                    clock.add(ph.duration);
                }
                s = s.after_phase(ph.jerk, ph.duration);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Phase;
    use crate::strict::{dwell, to_piecewise};
    use crate::trajectory::Piecewise;

    /// The verifier's default tolerance on a via value, relative to the joint's range.
    const VIA_RTOL: f64 = 1e-9;

    fn phases(list: &[(f64, f64)]) -> Vec<Phase> {
        list.iter()
            .map(|&(duration, jerk)| Phase { duration, jerk })
            .collect()
    }

    /// The run of joint 5 of the 10⁴-via task (`examples/scale_sweep.rs`, `VIAS=10000 … 1 5`)
    /// whose cruise absorbs the synchronisation: from a turn, a ramp to a slow cruise that ends a
    /// rounding unit off zero acceleration, the cruise, a ramp into the next turn.
    fn long_cruise() -> Profile {
        let (ramp, hold, jerk) = (
            0.038699703174512975,
            0.015954804346065825,
            9.880459281257638,
        );
        Profile {
            start: State {
                p: -2.9913598295639883,
                v: 0.0,
                a: 0.22473004673079666,
            },
            phases: phases(&[
                (ramp, -jerk),
                (0.0, 0.0),
                (hold, jerk),
                (146660.7738402638, 0.0),
                (hold, jerk),
                (0.0, 0.0),
                (ramp, -jerk),
            ]),
        }
    }

    #[test]
    fn a_passage_inside_a_long_cruise_lies_on_the_pieces() {
        let run = long_cruise();
        // the premise: the ramp leaves a residual acceleration, which the pieces drop
        let s = run.phases[..3]
            .iter()
            .fold(run.start, |s, ph| s.advance(ph.jerk, ph.duration));
        assert!(s.a != 0.0 && s.a.abs() < 1e-15, "{s:?}");
        let profiles = vec![run.clone()];
        let pw = to_piecewise(&profiles, 0.0, run.duration(), 0).unwrap();
        let range = 6.0;
        let mut passage = Passage::new(&profiles, ROUNDING_RTOL * range);
        // via point 1521 of that task, passed half-way through the cruise
        let target = -0.256_755_776_319_127_7;
        let t = passage.next(target).unwrap();
        let miss = (pw.eval(t, 0) - target).abs();
        assert!(
            miss <= VIA_RTOL * range,
            "the pieces pass {miss} rad away at {t} s"
        );
    }

    /// Many short runs laid end to end, then one that ends moving: the pieces' clock must not
    /// drift from the exact sum of the durations (the last break is pinned to that sum, and the
    /// end position then moves by the speed times the drift) — joint 4 of the 10⁴-via task.
    #[test]
    fn the_pieces_of_many_runs_end_where_their_profiles_do() {
        let (ramp, hold, jerk) = (
            0.038699703174512975,
            0.015954804346065825,
            9.880459281257638,
        );
        let short = Profile {
            start: State {
                p: 0.0,
                v: 0.0,
                a: 0.0,
            },
            phases: phases(&[(ramp, jerk), (hold, 0.0), (3.1, 0.0), (ramp, -jerk)]),
        };
        let mut profiles = vec![short; 20_000];
        let last = Profile {
            start: State {
                p: 1.0,
                v: 1.1626919074639743,
                a: 0.0,
            },
            phases: phases(&[(0.7652519849666216, 0.0)]),
        };
        profiles.push(last.clone());
        // the exact sum of the durations, in integers of 2⁻⁶⁰ s
        let q = |v: f64| (v * 2f64.powi(60)) as i128;
        let exact: i128 = profiles
            .iter()
            .flat_map(|p| p.phases.iter().map(|ph| q(ph.duration)))
            .sum();
        let total = exact as f64 / 2f64.powi(60);
        let naive: f64 = profiles
            .iter()
            .flat_map(|p| p.phases.iter().map(|ph| ph.duration))
            .sum();
        assert!(
            (naive - total).abs() > 1e-9,
            "premise: the naive clock drifts"
        );
        let pw: Piecewise = to_piecewise(&profiles, 0.0, total, 0).unwrap();
        let end = pw.eval(pw.end(), 0);
        let want = last.end().p;
        // the verifier's tolerance on the last via point (a 1 rad range)
        assert!((end - want).abs() <= VIA_RTOL, "ends at {end}, not {want}");
    }

    /// A joint moving fast after a long dwell: a phase shorter than the ulp of its start time
    /// (merged into the next piece) and pieces whose rounded lengths are off their phases' by
    /// up to an ulp must still join without a position step (each piece is its phase expanded
    /// at its own rounded start) — joint 1 of the hostile task 265 of seed 18.
    #[test]
    fn pieces_join_however_their_breaks_round() {
        let jerk = 233.11024624490483;
        let moving = Profile {
            start: State {
                p: 31.97,
                v: -569.1094287582162,
                a: 0.0,
            },
            phases: phases(&[
                (8.511941924397004e-6, jerk),
                (2.6183296991482486e-11, 0.0),
                (2.419682271780718e-6, jerk),
                (3.215995854809347e-8, -jerk),
                (0.01, 0.0),
            ]),
        };
        let profiles = vec![dwell(31.97, 1217914.7988325), moving];
        let total: f64 = profiles.iter().map(|p| p.duration()).sum();
        let pw = to_piecewise(&profiles, 0.0, total, 0).unwrap();
        let (b, c) = (pw.breaks(), pw.coeffs());
        for k in 2..pw.n_pieces() {
            let left = crate::trajectory::poly_eval(&c[k - 1], b[k] - b[k - 1], 0);
            let step = c[k][0] - left;
            assert!(step.abs() <= 1e-12, "position step {step} at break {k}");
        }
    }
}
