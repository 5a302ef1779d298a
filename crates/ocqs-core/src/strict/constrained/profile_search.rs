//! Block search over the via states of the constrained strict planner (`docs/strict.md` §4).
//!
//! The segment times couple the joints through a maximum (`h_i = max_j T*_ij`), so moving one
//! joint's state at a time stalls as soon as the binding joint of a segment changes. A *block move*
//! instead re-chooses the states of **every** joint at one via point i at once, minimising
//! `h_{i−1} + h_i` with the states at i − 1 and i + 1 held. This is the same as moving the via time
//! `t_i` between its neighbours with each joint's state re-optimised for it: for a candidate
//! `h_{i−1} = H`, every joint independently takes, among its sampled states whose segment i − 1
//! fits in `H`, the one with the fastest segment i, and `h_i` is the slowest of those. Scanning H
//! over all sampled segment-(i − 1) times finds the best pair exactly on the samples; the samples
//! are then refined around each joint's choice (a grid halved per level). The current states are
//! always among the candidates, so a block move never loses time; sweeps alternate direction.

use super::{Kind, Planner, SegTimes, ViaState};
use crate::numeric::tolerance::ROUNDING_RTOL;
use crate::profile::in_intervals;

/// Grid cells of the first sampling level: turn accelerations on `[0, cap]`, pass velocities on
/// `[0, V]`, pass accelerations on `[−A, A]`.
const TURN_CELLS: usize = 12;
const PASS_V_CELLS: usize = 8;
const PASS_A_CELLS: usize = 8;
/// Moving states at a turn: velocities `±V·MOVING_V_SPAN·k/MOVING_V_CELLS`, accelerations
/// `±A·k/MOVING_A_CELLS`.
const MOVING_V_CELLS: usize = 4;
const MOVING_V_SPAN: f64 = 0.5;
const MOVING_A_CELLS: usize = 3;
/// Refinement levels after the first (each halves the grid spacing around the choice).
const LEVELS: usize = 6;
/// Sweeps over the via points at most; they stop when a sweep gains less than 1e-9 of the total.
const SWEEPS: usize = 12;

/// One sampled state of one joint at the via point, with its two adjacent segments' times.
struct Cand {
    st: ViaState,
    t0: SegTimes,
    t1: SegTimes,
}

impl<'a> Planner<'a> {
    /// The largest turn acceleration a stop can have: the acceleration limit, and the velocity a
    /// jerk-limited ramp from `x` to 0 gains (`x²/2J ≤ V`).
    fn turn_cap(&self, j: usize) -> f64 {
        let l = &self.lims[j];
        l.acceleration.min((2.0 * l.jerk * l.velocity).sqrt())
    }

    /// States of joint j at via i on the grid of `level` around `centre` (the whole range at
    /// level 0), the centre included.
    fn grid(&self, j: usize, i: usize, level: usize, centre: ViaState) -> Vec<ViaState> {
        let l = &self.lims[j];
        let mut out = vec![centre];
        match self.kinds[j][i] {
            Kind::Rest => {}
            Kind::Turn => {
                let cap = self.turn_cap(j);
                let step = cap / TURN_CELLS as f64;
                let (sv, sa) = (
                    l.velocity / MOVING_V_CELLS as f64,
                    l.acceleration / MOVING_A_CELLS as f64,
                );
                let f = 1.0 / (1u64 << level) as f64;
                if level == 0 {
                    out.extend((0..=TURN_CELLS).map(|k| ViaState::Turn(step * k as f64)));
                    // passing the turn's value while moving: small speeds either way
                    let n = MOVING_V_CELLS as i32;
                    let m = MOVING_A_CELLS as i32;
                    for kv in -n..=n {
                        for ka in -m..=m {
                            if kv != 0 {
                                out.push(ViaState::Moving {
                                    v: sv * kv as f64 * MOVING_V_SPAN,
                                    a: sa * ka as f64,
                                });
                            }
                        }
                    }
                } else if let ViaState::Turn(x) = centre {
                    for k in [-1.0, 1.0] {
                        out.push(ViaState::Turn((x + k * step * f).clamp(0.0, cap)));
                    }
                } else if let ViaState::Moving { v, a } = centre {
                    for dv in [-1.0, 0.0, 1.0] {
                        for da in [-1.0, 0.0, 1.0] {
                            if dv == 0.0 && da == 0.0 {
                                continue;
                            }
                            out.push(ViaState::Moving {
                                v: (v + dv * sv * MOVING_V_SPAN * f).clamp(-l.velocity, l.velocity),
                                a: (a + da * sa * f).clamp(-l.acceleration, l.acceleration),
                            });
                        }
                    }
                }
            }
            Kind::Pass => {
                let (sv, sa) = (
                    l.velocity / PASS_V_CELLS as f64,
                    2.0 * l.acceleration / PASS_A_CELLS as f64,
                );
                if level == 0 {
                    for kv in 0..=PASS_V_CELLS {
                        for ka in 0..=PASS_A_CELLS {
                            out.push(ViaState::Pass(
                                sv * kv as f64,
                                -l.acceleration + sa * ka as f64,
                            ));
                        }
                    }
                } else if let ViaState::Pass(w, a) = centre {
                    let f = 1.0 / (1u64 << level) as f64;
                    for dv in [-1.0, 0.0, 1.0] {
                        for da in [-1.0, 0.0, 1.0] {
                            if dv == 0.0 && da == 0.0 {
                                continue;
                            }
                            out.push(ViaState::Pass(
                                (w + dv * sv * f).clamp(0.0, l.velocity),
                                (a + da * sa * f).clamp(-l.acceleration, l.acceleration),
                            ));
                        }
                    }
                }
            }
        }
        out
    }

    /// Evaluate candidate states (those with no monotone run on either side are dropped).
    fn evaluate(&self, j: usize, i: usize, states: Vec<ViaState>) -> Vec<Cand> {
        let mut row = self.states[j].clone();
        states
            .into_iter()
            .filter_map(|st| {
                row[i] = st;
                let t0 = self.seg_times(j, i - 1, &row)?;
                let t1 = self.seg_times(j, i, &row)?;
                Some(Cand { st, t0, t1 })
            })
            .collect()
    }

    /// The best pair `(h_{i−1}, h_i)` over the candidates: its cost and each joint's choice.
    fn select(cands: &[Vec<Cand>]) -> Option<(f64, Vec<usize>)> {
        let lo0 = cands
            .iter()
            .map(|c| c.iter().map(|x| x.t0.fast).fold(f64::INFINITY, f64::min))
            .fold(0.0f64, f64::max);
        let lo1 = cands
            .iter()
            .map(|c| c.iter().map(|x| x.t1.fast).fold(f64::INFINITY, f64::min))
            .fold(0.0f64, f64::max);
        if !(lo0.is_finite() && lo1.is_finite()) {
            return None;
        }
        let mut h0s: Vec<f64> = cands
            .iter()
            .flat_map(|c| c.iter().map(|x| x.t0.fast))
            .filter(|&h| h >= lo0)
            .collect();
        h0s.sort_by(f64::total_cmp);
        h0s.dedup();
        let mut best: Option<(f64, Vec<usize>)> = None;
        for &h0 in &h0s {
            if best.as_ref().is_some_and(|b| h0 + lo1 >= b.0) {
                break; // every later H costs more
            }
            // each joint's fastest segment i among the states whose segment i − 1 fits in h0
            let mut pick = Vec::with_capacity(cands.len());
            let mut h1 = 0.0f64;
            for c in cands {
                let k = (0..c.len())
                    .filter(|&k| in_intervals(&c[k].t0.reach, h0))
                    .min_by(|&a, &b| c[a].t1.fast.total_cmp(&c[b].t1.fast));
                let Some(k) = k else { break };
                h1 = h1.max(c[k].t1.fast);
                pick.push(k);
            }
            if pick.len() < cands.len() {
                continue;
            }
            // the slower h_i must be reachable by every joint too (stretch intervals)
            let mut ok = true;
            for (c, p) in cands.iter().zip(pick.iter_mut()) {
                if in_intervals(&c[*p].t1.reach, h1) {
                    continue;
                }
                match (0..c.len())
                    .find(|&k| in_intervals(&c[k].t0.reach, h0) && in_intervals(&c[k].t1.reach, h1))
                {
                    Some(k) => *p = k,
                    None => {
                        ok = false;
                        break;
                    }
                }
            }
            let cost = h0 + h1;
            if ok && best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, pick));
            }
        }
        best
    }

    /// One block move at via point i; returns whether the total improved.
    fn block_move(&mut self, i: usize) -> bool {
        let nj = self.q.len();
        let before = self.h(i - 1, None) + self.h(i, None);
        let mut centre: Vec<ViaState> = (0..nj).map(|j| self.states[j][i]).collect();
        let mut found: Option<(f64, Vec<Cand>)> = None;
        for level in 0..=LEVELS {
            let cands: Vec<Vec<Cand>> = (0..nj)
                .map(|j| self.evaluate(j, i, self.grid(j, i, level, centre[j])))
                .collect();
            let Some((cost, pick)) = Self::select(&cands) else {
                break;
            };
            let chosen: Vec<Cand> = cands
                .into_iter()
                .zip(&pick)
                .map(|(mut c, &k)| c.swap_remove(k))
                .collect();
            centre = chosen.iter().map(|c| c.st).collect();
            found = Some((cost, chosen));
        }
        let Some((_, chosen)) = found else {
            return false;
        };
        let saved: Vec<(ViaState, SegTimes, SegTimes)> = (0..nj)
            .map(|j| {
                (
                    self.states[j][i],
                    self.times[j][i - 1].clone(),
                    self.times[j][i].clone(),
                )
            })
            .collect();
        for (j, c) in chosen.into_iter().enumerate() {
            self.states[j][i] = c.st;
            self.times[j][i - 1] = c.t0;
            self.times[j][i] = c.t1;
        }
        let after = self.h(i - 1, None) + self.h(i, None);
        if after < before * (1.0 - ROUNDING_RTOL) {
            return true;
        }
        // not better on the exact cost (ties, or a stretch that the samples missed): keep the old
        for (j, (st, t0, t1)) in saved.into_iter().enumerate() {
            self.states[j][i] = st;
            self.times[j][i - 1] = t0;
            self.times[j][i] = t1;
        }
        false
    }

    /// Alternating sweeps of block moves over the interior via points.
    pub(super) fn search(&mut self) {
        let n = self.q[0].len();
        if n < 3 {
            return;
        }
        for sweep in 0..SWEEPS {
            let before = self.total();
            let order: Vec<usize> = if sweep % 2 == 0 {
                (1..n - 1).collect()
            } else {
                (1..n - 1).rev().collect()
            };
            for i in order {
                // every block move keeps the motion valid, so a time limit can stop here too
                if crate::interrupt::requested() || crate::interrupt::stop_at_deadline() {
                    return; // `plan` reports an interruption
                }
                self.block_move(i);
            }
            let after = self.total();
            if !(before - after > 1e-9 * before) {
                break;
            }
        }
    }
}
