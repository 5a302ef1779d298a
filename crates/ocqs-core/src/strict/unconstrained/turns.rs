//! Step 3 of the unconstrained planner: the turns, where the joint stops and reverses.
//!
//! The acceleration at a turn is shared by the two runs that meet there (one decelerates into it,
//! the other starts with it), and a stop placed for a moving boundary must leave both runs room
//! enough to meet their sides. Three operations on a [`JointMotion`]:
//!
//! - `insert_turns`: a single run whose two moving boundaries cannot share it becomes three (go
//!   past the end, come back behind the start, then the run-up);
//! - `settle`: place one stop and choose its acceleration, pushing it outward by the least amount
//!   that makes both runs feasible;
//! - [`JointMotion::optimise_turns`]: the coordinate descent over the turn accelerations, each a
//!   1-D Brent search on the two adjacent runs' summed time, within the range both runs admit.

use super::boundary_lead::{END, START};
use super::JointMotion;
use crate::error::{Error, Location, Result};
use crate::numeric::brent_min;
use crate::numeric::tolerance::{POSITION_RTOL, ROUNDING_RTOL, SEARCH_RTOL};
use crate::profile::{min_time_run, min_time_run_from, run_fits, run_min_distance, Run, Side};
use std::cell::Cell;

/// Turn k and the two runs meeting there, as [`JointMotion::settle`] sees them.
struct Site {
    k: usize,
    /// The joint's number of runs.
    n: usize,
    /// The direction in which the turn moves outward (run k−1's direction): pushing it that way
    /// lengthens both runs by the same amount.
    out: f64,
    /// Lengths of run k−1 (into the turn) and of run k (out of it).
    d_in: f64,
    d_out: f64,
    /// The far sides of the two runs: run k−1's start, run k's end.
    s_prev: Side,
    e_next: Side,
    /// Room left before the position limit, outward (with its tolerance).
    room: Option<f64>,
    /// A stop that moves is moved by this much more (its position is rounded).
    eps: f64,
}

/// A neighbouring turn pushed out too: (its index, by how much).
type Neighbour = Option<(usize, f64)>;

impl Site {
    /// `e` plus the rounding margin when it is an extension at all, else 0.
    fn margin(&self, e: f64) -> f64 {
        if e > 0.0 {
            e + self.eps
        } else {
            0.0
        }
    }

    /// The ways to give the two runs their least lengths `m1` (run k−1) and `m2` (run k):
    /// push the turn out by what both need (the first), or by run k−1's share only and push the
    /// next turn out for run k's rest (or by run k's share and the previous turn for run k−1's).
    fn placements(&self, m1: f64, m2: f64) -> Vec<(f64, Neighbour)> {
        let (k, d_in, d_out, eps) = (self.k, self.d_in, self.d_out, self.eps);
        let both = self.margin(
            0.0f64
                .max(m1 - d_in)
                .max(m2 - d_out)
                .max(eps - d_in)
                .max(eps - d_out),
        );
        let mut options = vec![(both, None)];
        if k + 1 < self.n {
            let e = self.margin(0.0f64.max(m1 - d_in).max(eps - d_in));
            let p = self.margin(m2 - d_out - e);
            if p > 0.0 {
                options.push((e, Some((k + 1, p))));
            }
        }
        if k >= 2 {
            let e = self.margin(0.0f64.max(m2 - d_out).max(eps - d_out));
            let p = self.margin(m1 - d_in - e);
            if p > 0.0 {
                options.push((e, Some((k - 1, p))));
            }
        }
        options
    }
}

impl JointMotion {
    /// Replace the single run by three (two when a boundary is at rest): past its end to a stop,
    /// back behind its start to a stop, then to the end meeting the end state — the way to meet
    /// two moving boundaries too close to each other. `rest_only`: both new stops at rest (a
    /// dwell fits there). Sets the runs.
    pub(super) fn insert_turns(&mut self, rest_only: bool) -> Result<()> {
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
    pub(super) fn settle(&mut self, k: usize, rest_only: bool) -> Result<()> {
        let site = self.site(k);
        // (time, x, extension, a neighbouring stop pushed out too)
        let mut best: Option<(f64, f64, f64, Neighbour)> = None;
        // the least extension each run asks for over the candidates (for the error)
        let (mut need_in, mut need_out) = (f64::INFINITY, f64::INFINITY);
        for x in self.turn_candidates(&site, rest_only) {
            let t = Side::turn(x);
            let (Some(m1), Some(m2)) = (
                run_min_distance(&site.s_prev, &t, &self.lim),
                run_min_distance(&t, &site.e_next, &self.lim),
            ) else {
                continue;
            };
            need_in = need_in.min(m1 - site.d_in);
            need_out = need_out.min(m2 - site.d_out);
            for (ext, nb) in site.placements(m1, m2) {
                if site.room.is_some_and(|r| ext > r) {
                    continue;
                }
                let Some(time) = self.placement_time(&site, t, ext, nb) else {
                    continue;
                };
                if best.is_none_or(|b| time < b.0) {
                    best = Some((time, x, ext, nb));
                }
            }
        }
        let Some((_, x, ext, nb)) = best else {
            return Err(self.settle_failure(&site, need_in, need_out));
        };
        self.pos[k] += site.out * ext;
        self.x[k] = x;
        if let Some((i, p)) = nb {
            self.pos[i] += self.dir(i - 1) * p;
        }
        Ok(())
    }

    /// Turn k and its two runs at the current stops and turn accelerations.
    fn site(&self, k: usize) -> Site {
        let n = self.n();
        let out = self.dir(k - 1);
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
        let scale = self.pos.iter().fold(1.0f64, |s, p| s.max(p.abs()));
        let room = self.range.map(|[lo, hi]| {
            let tol = POSITION_RTOL * (hi - lo);
            if out > 0.0 {
                hi + tol - self.pos[k]
            } else {
                self.pos[k] - lo + tol
            }
        });
        Site {
            k,
            n,
            out,
            d_in: out * (self.pos[k] - self.pos[k - 1]),
            d_out: out * (self.pos[k] - self.pos[k + 1]),
            s_prev,
            e_next,
            room,
            eps: ROUNDING_RTOL * scale,
        }
    }

    /// The turn accelerations `settle` tries at a site: a grid of 13 on `[0, x_max]`, the
    /// acceleration of the hardest stop from each neighbouring boundary side (with it the run's
    /// least distance is the hardest-brake distance), and the current one; only 0 when the stop
    /// must be at rest.
    fn turn_candidates(&self, site: &Site, rest_only: bool) -> Vec<f64> {
        if rest_only {
            return vec![0.0];
        }
        let lim = self.lim;
        let xmax = self.x_max();
        let mut cands: Vec<f64> = (0..=12).map(|i| xmax * i as f64 / 12.0).collect();
        for side in [site.s_prev, site.e_next] {
            if let Side::Fixed { v, a } = side {
                let nat = (v + a * a.abs() / (2.0 * lim.jerk)).max(0.0);
                cands.push((2.0 * lim.jerk * nat).sqrt().min(xmax));
            }
        }
        cands.push(self.x[site.k]);
        cands
    }

    /// The summed time of the two runs at the site with turn acceleration side `t`, the turn
    /// pushed out by `ext` and the neighbour `nb` pushed out too (plus the extra time of the run
    /// beyond that neighbour); `None` when a run does not exist or the neighbour leaves the range.
    fn placement_time(&self, site: &Site, t: Side, ext: f64, nb: Neighbour) -> Option<f64> {
        let k = site.k;
        let (p_in, p_out) = match nb {
            Some((i, p)) if i < k => (p, 0.0),
            Some((_, p)) => (0.0, p),
            None => (0.0, 0.0),
        };
        let (Some(r1), Some(r2)) = (
            min_time_run(site.s_prev, t, site.d_in + ext + p_in, &self.lim),
            min_time_run(t, site.e_next, site.d_out + ext + p_out, &self.lim),
        ) else {
            return None;
        };
        let more = match nb {
            Some((i, p)) => self.push_cost(i, if i < k { i - 1 } else { i }, p)?,
            None => 0.0,
        };
        Some(r1.duration() + r2.duration() + more)
    }

    /// A neighbouring turn i pushed out by p lengthens the run beyond it (run `beyond`): the
    /// extra time of that run, if it stays feasible and inside the range.
    fn push_cost(&self, i: usize, beyond: usize, p: f64) -> Option<f64> {
        let o = self.dir(i - 1);
        let q = self.pos[i] + o * p;
        if self.range.is_some_and(|[lo, hi]| {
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
    }

    /// Why no candidate settled the site: which boundary asks for too much room (the start's
    /// run k−1, the end's run k, or both each fitting alone), and how much.
    fn settle_failure(&self, site: &Site, need_in: f64, need_out: f64) -> Error {
        let (k, n) = (site.k, site.n);
        let start_side = k == 1 && self.first != Side::rest();
        let end_side = k + 1 == n && self.last != Side::rest();
        let room = site.room.unwrap_or(f64::INFINITY);
        if start_side && end_side && need_in <= room && need_out <= room {
            return Error::infeasible(
                Location::field(START.0).joint(self.j),
                format!(
                    "the start and the end both push turn {k} outward: each fits alone ({need_in} \
                     and {need_out} rad, {room} rad left before the position limit), not \
                     together with one turn acceleration (planner limitation)"
                ),
            );
        }
        let (field, side, need) = if start_side && (!end_side || need_in > room) {
            (START.0, site.s_prev, need_in)
        } else if end_side {
            (END.0, site.e_next, need_out)
        } else {
            (START.0, site.s_prev, need_in)
        };
        let (u, w) = match side {
            Side::Fixed { v, a } => (v, a),
            Side::Free { v } => (v, 0.0),
        };
        if need <= room {
            return Error::infeasible(
                Location::field(field).joint(self.j),
                format!(
                    "stopping from {u} rad/s needs {need} rad beyond {}, which fits ({room} rad \
                     left before the position limit), but with that turn acceleration the runs \
                     next to turn {k} need more room than pushing one more turn out gives \
                     (planner limitation)",
                    self.pos[k]
                ),
            );
        }
        Error::infeasible(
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
        )
    }

    /// Choose the turn accelerations: coordinate descent (at most 4 sweeps), a Brent search per
    /// turn ([`JointMotion::best_turn_acceleration`]); a sweep is kept when the total time does
    /// not rise, and the descent stops when a sweep gains less than a rounding unit.
    pub fn optimise_turns(&mut self) {
        let n = self.n();
        if n < 2 {
            return;
        }
        let xmax = self.x_max();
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
                x[k] = self.best_turn_acceleration(k, &x, xmax);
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

    /// The acceleration at turn k (the others held at `x`) that minimises the summed time of the
    /// two runs meeting there: Brent's method on the feasible range around the current value,
    /// then the best of it, both ends of the range and the current value (so the pair's time
    /// never rises).
    fn best_turn_acceleration(&self, k: usize, x: &[f64], xmax: f64) -> f64 {
        // the two runs meeting at turn k, with acceleration v there (others held)
        let sides = |v: f64| {
            let (s0, _) = self.sides(k - 1, x);
            let (_, e1) = self.sides(k, x);
            ((s0, Side::turn(v)), (Side::turn(v), e1))
        };
        let fits = |v: f64| {
            let ((s0, e0), (s1, e1)) = sides(v);
            run_fits(&s0, &e0, self.dist(k - 1), &self.lim)
                && run_fits(&s1, &e1, self.dist(k), &self.lim)
        };
        // the feasible range around the current value (feasible: its runs exist). A run's
        // least distance is not monotone in a turn acceleration (from a turn below the other
        // end's, a larger one can shorten it), so both ends are sought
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
        // each run's peak is solved from the last peak found for it (the search moves v by
        // ever smaller steps, so the Newton iteration starts next to the root)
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
        let (xb, fb) = brent_min(&f, floor, cap, SEARCH_RTOL * cap);
        let mut best = (x[k], f(x[k]));
        for (v, fv) in [(floor, f(floor)), (cap, f(cap)), (xb, fb)] {
            if fv < best.1 {
                best = (v, fv);
            }
        }
        best.0
    }
}
