//! One-dimensional jerk-limited motion profiles (constant-jerk phases), shared by the lower bounds
//! and the strict planner.
//!
//! A profile is a start state and a list of phases of constant jerk; each phase is one cubic piece,
//! so a profile becomes [`crate::trajectory::Piecewise`] pieces exactly (no fitting).
//!
//! The central object is a *run*: a motion in one direction over a distance `D > 0` (run
//! coordinates: the motion is toward `+`), from a start side to an end side, under `|v| ≤ V`,
//! `|a| ≤ A`, `|j| ≤ J`, with `v ≥ 0` throughout (monotone, so a run never overshoots the via values
//! it passes nor leaves the interval between its end positions). Its structure is the 7-phase one
//! (jerk `+J, 0, −J`, cruise, `−J, 0, +J`): a *ramp* from the start state to a peak velocity `v_m`
//! with zero acceleration, a cruise at `v_m`, and the mirror ramp down to the end state. Every
//! degenerate case (no hold at ±A, no cruise, a valley instead of a peak when the end acceleration
//! already carries more velocity than needed) is the same formula with some durations zero.
//!
//! Optimality (proof in `docs/strict.md`, §1): for a fixed duration, the family's member has
//! a velocity that dominates every feasible velocity pointwise (a convexity argument on the phases
//! where its jerk is −J), so it covers the largest distance; hence the member that covers `D`
//! exactly is time-optimal. The test `profile::tests::beats_every_lattice_trajectory` checks this
//! against an exhaustive search over bang-bang jerk sequences on a time lattice.

/// Kinematic limits of one joint: `|v| ≤ velocity`, `|a| ≤ acceleration`, `|j| ≤ jerk` (all > 0).
use crate::numeric::{quadratic_roots, CompensatedSum};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinLimits {
    pub velocity: f64,
    pub acceleration: f64,
    pub jerk: f64,
}

/// A phase of constant jerk.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Phase {
    pub duration: f64,
    pub jerk: f64,
}

/// Position, velocity, acceleration at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub p: f64,
    pub v: f64,
    pub a: f64,
}

impl State {
    /// The state after `t` seconds of constant jerk `jerk` (exact Taylor series of a cubic).
    #[inline]
    pub fn advance(self, jerk: f64, t: f64) -> State {
        State {
            p: self.p + t * (self.v + t * (0.5 * self.a + t * jerk / 6.0)),
            v: self.v + t * (self.a + 0.5 * t * jerk),
            a: self.a + t * jerk,
        }
    }

    /// The state after one phase of a profile as it is laid out in time ([`Profile::append_pieces`]
    /// and every instant found on the profile, e.g. the via passages): [`State::advance`], except
    /// that a ramp meant to end at zero acceleration ends there exactly. Its rounding residual,
    /// held through a long cruise, integrates to a position drift (½·a·h²): the next profile,
    /// starting at its exact position, would show it as a jump, and an instant found on the
    /// unrounded state would be off the pieces by the drift over the speed.
    #[inline]
    pub fn after_phase(self, jerk: f64, t: f64) -> State {
        let mut s = self.advance(jerk, t);
        if s.a.abs() <= ZERO_ACCELERATION_ULPS * f64::EPSILON * (self.a.abs() + (jerk * t).abs()) {
            s.a = 0.0;
        }
        s
    }

    /// The state `t` seconds before this one under constant jerk `jerk`, with the zero
    /// acceleration of [`State::after_phase`] (a phase laid out backward from its end: a ramp
    /// that starts at zero acceleration starts there exactly).
    #[inline]
    pub fn before_phase(self, jerk: f64, t: f64) -> State {
        let mut s = self.advance(jerk, -t);
        if s.a.abs() <= ZERO_ACCELERATION_ULPS * f64::EPSILON * (self.a.abs() + (jerk * t).abs()) {
            s.a = 0.0;
        }
        s
    }
}

/// A start state and constant-jerk phases.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Profile {
    pub start: State,
    pub phases: Vec<Phase>,
}

/// Range of velocity and acceleration over a profile (exact: per phase, the velocity extremum sits
/// at a phase end or where the acceleration crosses zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileRange {
    pub v_min: f64,
    pub v_max: f64,
    pub a_max_abs: f64,
    pub j_max_abs: f64,
    pub p_min: f64,
    pub p_max: f64,
}

impl Profile {
    pub fn duration(&self) -> f64 {
        self.phases.iter().map(|p| p.duration).sum()
    }

    /// State at the end of the last phase.
    pub fn end(&self) -> State {
        self.phases
            .iter()
            .fold(self.start, |s, ph| s.advance(ph.jerk, ph.duration))
    }

    /// The same motion expressed as `origin + sign·p` (sign ±1): run coordinates to joint ones.
    pub fn oriented(&self, origin: f64, sign: f64) -> Profile {
        Profile {
            start: State {
                p: origin + sign * self.start.p,
                v: sign * self.start.v,
                a: sign * self.start.a,
            },
            phases: self
                .phases
                .iter()
                .map(|ph| Phase {
                    duration: ph.duration,
                    jerk: sign * ph.jerk,
                })
                .collect(),
        }
    }

    /// The same motion played `k` times slower (`t → k t`): v, a, j divided by k, k², k³.
    pub fn time_scaled(&self, k: f64) -> Profile {
        Profile {
            start: State {
                p: self.start.p,
                v: self.start.v / k,
                a: self.start.a / (k * k),
            },
            phases: self
                .phases
                .iter()
                .map(|ph| Phase {
                    duration: ph.duration * k,
                    jerk: ph.jerk / (k * k * k),
                })
                .collect(),
        }
    }

    /// Exact ranges of position, velocity, acceleration and jerk.
    pub fn range(&self) -> ProfileRange {
        let mut r = ProfileRange {
            v_min: self.start.v,
            v_max: self.start.v,
            a_max_abs: self.start.a.abs(),
            j_max_abs: 0.0,
            p_min: self.start.p,
            p_max: self.start.p,
        };
        let mut s = self.start;
        for ph in &self.phases {
            if ph.duration <= 0.0 {
                continue;
            }
            r.j_max_abs = r.j_max_abs.max(ph.jerk.abs());
            let e = s.advance(ph.jerk, ph.duration);
            let mut cands = vec![e];
            // velocity extremum where a(t) = a + j t = 0
            if ph.jerk != 0.0 {
                let tz = -s.a / ph.jerk;
                if tz > 0.0 && tz < ph.duration {
                    cands.push(s.advance(ph.jerk, tz));
                }
            }
            // position extrema where v(t) = 0: roots of v + a t + j t²/2 (NaN: none)
            for tz in quadratic_roots(0.5 * ph.jerk, s.a, s.v) {
                if tz > 0.0 && tz < ph.duration {
                    cands.push(s.advance(ph.jerk, tz));
                }
            }
            for c in cands {
                r.v_min = r.v_min.min(c.v);
                r.v_max = r.v_max.max(c.v);
                r.a_max_abs = r.a_max_abs.max(c.a.abs());
                r.p_min = r.p_min.min(c.p);
                r.p_max = r.p_max.max(c.p);
            }
            s = e;
        }
        r
    }

    /// Append one cubic piece per phase, starting at the absolute time `clock` holds and
    /// advancing it. The clock is a compensated sum, so the breaks of thousands of phases do not
    /// drift from the exact sums of their durations; each break is that sum rounded, and each
    /// piece is its phase's motion expanded at its rounded start break (not at the phase's exact
    /// start a fraction of an ulp away), so that two pieces agree at the break between them
    /// however the breaks rounded: a piece whose length is off its phase's by an ulp of a large
    /// time would otherwise end off the next one by the speed times that ulp. Phases too short
    /// to separate two breaks in floating point are merged into their successor (their state
    /// change, below rounding, is carried by the exact state integration).
    pub fn append_pieces(
        &self,
        clock: &mut CompensatedSum,
        breaks: &mut Vec<f64>,
        coeffs: &mut Vec<[f64; 4]>,
    ) {
        if breaks.is_empty() {
            breaks.push(clock.value());
        }
        let mut s = self.start;
        for ph in &self.phases {
            if ph.duration <= 0.0 {
                continue;
            }
            let from = *breaks.last().unwrap_or(&0.0);
            // the piece's start break minus the phase's exact start (zero, or under an ulp or
            // two of the time)
            let lead = clock.offset(from);
            clock.add(ph.duration);
            let t_end = clock.value();
            if t_end > from {
                let c = s.advance(ph.jerk, lead);
                coeffs.push([c.p, c.v, 0.5 * c.a, ph.jerk / 6.0]);
                breaks.push(t_end);
            }
            s = s.after_phase(ph.jerk, ph.duration);
        }
    }
}

/// An acceleration within this many ulps of the terms that made it is zero (see
/// [`State::after_phase`]).
const ZERO_ACCELERATION_ULPS: f64 = 8.0;

/// The least distance and the least time in which a joint moving at speed `u ≥ 0` with
/// acceleration `w` (both along its motion) can reach `v = 0`, under `|a| ≤ a_max`, `|j| ≤ j_max`:
/// the hardest brake. `(0, 0)` when `u = 0` and `w ≤ 0` (already not moving forward).
pub fn least_stop(u: f64, w: f64, a_max: f64, j_max: f64) -> (f64, f64) {
    if u <= 0.0 && w <= 0.0 {
        return (0.0, 0.0);
    }
    // phase 1: jerk −J from w down to −A; v(t) = u + w t − J t²/2 first reaches 0 at t_z
    let t1 = ((w + a_max) / j_max).max(0.0);
    let t_z = (w + (w * w + 2.0 * j_max * u).sqrt()) / j_max;
    let p = |t: f64| u * t + 0.5 * w * t * t - j_max * t * t * t / 6.0;
    if t_z <= t1 {
        return (p(t_z), t_z);
    }
    // phase 2: hold at −A
    let v1 = u + w * t1 - 0.5 * j_max * t1 * t1;
    (p(t1) + v1 * v1 / (2.0 * a_max), t1 + v1 / a_max)
}

/// The time-optimal *ramp*: bring the acceleration from `a_s` to 0 while changing the velocity by
/// `dv`, under `|a| ≤ A`, `|j| ≤ J` (no velocity limit). With `a_e = 0` the double integrator's
/// optimal control has at most one switch plus an arc on `|a| = A`: a *peak* (`+J`, hold at the
/// peak `a_pk`, `−J`) when `dv ≥ a_s|a_s|/(2J)` — the velocity a straight ramp to 0 gives — with
/// `a_pk² = J·dv + a_s²/2` (from `dv = (a_pk² − a_s²)/(2J) + (a_pk² − 0)/(2J)`), clipped at A with a
/// hold of `(dv − (2A² − a_s²)/(2J))/A`; otherwise the mirror image (a *valley*).
pub fn ramp(a_s: f64, dv: f64, lim: &KinLimits) -> [Phase; 3] {
    let (am, j) = (lim.acceleration, lim.jerk);
    let natural = a_s * a_s.abs() / (2.0 * j);
    let (sig, a_s, dv) = if dv >= natural {
        (1.0, a_s, dv)
    } else {
        (-1.0, -a_s, -dv)
    };
    let pk2 = (j * dv + 0.5 * a_s * a_s).max(0.0);
    let mut pk = pk2.sqrt();
    let mut hold = 0.0;
    if pk >= am {
        pk = am;
        hold = ((dv - (2.0 * am * am - a_s * a_s) / (2.0 * j)) / am).max(0.0);
    }
    // the peak is never below the start acceleration (dv ≥ natural guarantees it up to rounding)
    let pk = pk.max(a_s);
    [
        Phase {
            duration: (pk - a_s) / j,
            jerk: sig * j,
        },
        Phase {
            duration: hold,
            jerk: 0.0,
        },
        Phase {
            duration: pk / j,
            jerk: -sig * j,
        },
    ]
}

/// Duration, velocity gain and displacement of ramp phases started at velocity `v0`, acceleration `a0`.
fn ramp_effect(v0: f64, a0: f64, ph: &[Phase; 3]) -> (f64, f64) {
    let mut s = State {
        p: 0.0,
        v: v0,
        a: a0,
    };
    let mut t = 0.0;
    for p in ph {
        s = s.advance(p.jerk, p.duration);
        t += p.duration;
    }
    (t, s.p)
}

/// One end of a run, in run coordinates (motion toward `+`). For the end side, `a` is the
/// acceleration *of the mirror image* (time reversed and negated: `−a(T)`), so a turn at the end
/// (decelerating at `−x`) is `Fixed { v: 0, a: x }`, the same as a turn at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Side {
    /// Velocity and acceleration given.
    Fixed { v: f64, a: f64 },
    /// Velocity given, acceleration free in `[−A, A]` (the relaxation of the floors).
    Free { v: f64 },
}

impl Side {
    /// A stop at a turn with acceleration magnitude `x` toward the run.
    pub fn turn(x: f64) -> Side {
        Side::Fixed { v: 0.0, a: x }
    }
    pub fn rest() -> Side {
        Side::Fixed { v: 0.0, a: 0.0 }
    }
    fn v(&self) -> f64 {
        match *self {
            Side::Fixed { v, .. } | Side::Free { v } => v,
        }
    }
    /// The least peak velocity a peak-shaped ramp from this side can have.
    fn natural(&self, lim: &KinLimits) -> f64 {
        match *self {
            Side::Fixed { v, a } => v + a * a.abs() / (2.0 * lim.jerk),
            Side::Free { v } => v,
        }
    }
    /// Whether the run can start from this side without first moving backward: `v ≥ 0` and, if the
    /// acceleration points backward, the velocity it loses (`a²/2J`) does not bring it below 0.
    pub fn is_direct(&self, lim: &KinLimits) -> bool {
        self.v() >= 0.0 && self.natural(lim) >= 0.0
    }
    /// The ramp phases from this side to `(v_m, a = 0)` and the start acceleration they use.
    ///
    /// At or above the side's natural velocity the ramp is a peak, computed from the excess
    /// `e = v_m − natural ≥ 0` ([`peak_ramp`]): `v_m − v` compared with `a|a|/2J` would pick the
    /// valley branch by rounding right at the natural velocity, and its `√(J·dv − a²/2)` of a
    /// rounding residue (~1e-8 relative) would perturb the least distance and the time.
    fn ramp_to(&self, v_m: f64, lim: &KinLimits) -> ([Phase; 3], f64) {
        match *self {
            Side::Fixed { v, a } => {
                let nat = self.natural(lim);
                // (a natural velocity a rounding unit above the velocity limit counts as on it:
                // see `least_peak`)
                if v_m >= nat - NATURAL_SLACK * nat.abs() {
                    (peak_ramp(a, (v_m - nat).max(0.0), lim), a)
                } else {
                    (ramp(a, v_m - v, lim), a)
                }
            }
            Side::Free { v } => {
                // start at the peak itself: no +J phase, a hold at A when clipped, then −J
                let (am, j) = (lim.acceleration, lim.jerk);
                let x = 2.0 * j * (v_m - v).max(0.0);
                let (pk, hold) = if x > am * am {
                    (am, (x - am * am) / (2.0 * j * am))
                } else {
                    (x.sqrt(), 0.0)
                };
                (
                    [
                        Phase {
                            duration: 0.0,
                            jerk: j,
                        },
                        Phase {
                            duration: hold,
                            jerk: 0.0,
                        },
                        Phase {
                            duration: pk / j,
                            jerk: -j,
                        },
                    ],
                    pk,
                )
            }
        }
    }
}

/// The peak-shaped ramp from acceleration `a_s` to 0 whose peak velocity exceeds the natural
/// velocity `v + a_s|a_s|/2J` by `e ≥ 0`: `a_pk² = a_s⁺² + J e` (the `J·dv + a_s²/2` of [`ramp`]
/// written without the cancellation), clipped at A with a hold of `(a_pk² − A²)/(J A)`.
fn peak_ramp(a_s: f64, e: f64, lim: &KinLimits) -> [Phase; 3] {
    let (am, j) = (lim.acceleration, lim.jerk);
    let ap = a_s.max(0.0);
    let pk2 = ap * ap + j * e;
    let (pk, hold) = if pk2 > am * am {
        (am, (pk2 - am * am) / (j * am))
    } else {
        (pk2.sqrt(), 0.0)
    };
    let pk = pk.max(a_s);
    [
        Phase {
            duration: (pk - a_s) / j,
            jerk: j,
        },
        Phase {
            duration: hold,
            jerk: 0.0,
        },
        Phase {
            duration: pk / j,
            jerk: -j,
        },
    ]
}

/// A solved run: ramp up to `v_m`, cruise, ramp down (the right ramp is stored as its mirror).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    pub v_m: f64,
    pub cruise: f64,
    left: [Phase; 3],
    right_mirror: [Phase; 3],
    a_start: f64,
    v_start: f64,
}

impl Run {
    pub fn duration(&self) -> f64 {
        self.left.iter().map(|p| p.duration).sum::<f64>()
            + self.cruise
            + self.right_mirror.iter().map(|p| p.duration).sum::<f64>()
    }
    /// The run as a profile in run coordinates, starting at position 0.
    pub fn profile(&self) -> Profile {
        let mut phases: Vec<Phase> = self.left.to_vec();
        phases.push(Phase {
            duration: self.cruise,
            jerk: 0.0,
        });
        // mirror q̃(t) = −q(T−t) keeps the jerk and reverses the order of the phases
        phases.extend(self.right_mirror.iter().rev().copied());
        Profile {
            start: State {
                p: 0.0,
                v: self.v_start,
                a: self.a_start,
            },
            phases,
        }
    }
}

/// Duration and displacement of the run with peak velocity `v_m` and no cruise.
fn run_at(start: &Side, end: &Side, v_m: f64, lim: &KinLimits) -> (f64, f64, Run) {
    let (t, d, _, r) = run_eval(start, end, v_m, lim);
    (t, d, r)
}

/// As [`run_at`], with the derivative of the displacement in `v_m` (valid on the peak branch of
/// both ramps, i.e. `v_m` at least both natural velocities). Per ramp with peak acceleration `p`
/// (clipped or not, fixed or free start): `dD/dv_m = v_m/p + p/(2J)` (and `dT/dv_m = 1/p`);
/// infinite where a peak is 0 (the displacement has a square-root foot there).
fn run_eval(start: &Side, end: &Side, v_m: f64, lim: &KinLimits) -> (f64, f64, f64, Run) {
    let (l, a0) = start.ramp_to(v_m, lim);
    let (r, a1) = end.ramp_to(v_m, lim);
    let (tl, dl) = ramp_effect(start.v(), a0, &l);
    let (tr, dr) = ramp_effect(end.v(), a1, &r);
    let j = lim.jerk;
    let slope = |ph: &[Phase; 3]| {
        let p = ph[2].duration * j;
        v_m / p + p / (2.0 * j)
    };
    (
        tl + tr,
        dl + dr,
        slope(&l) + slope(&r),
        Run {
            v_m,
            cruise: 0.0,
            left: l,
            right_mirror: r,
            a_start: a0,
            v_start: start.v(),
        },
    )
}

/// Rounding slack on a side's natural velocity `v + a|a|/2J`: a natural velocity this far (relative)
/// above the velocity limit is taken as on it (a turn whose acceleration is exactly `√(2JV)`
/// computes a natural velocity a unit above V).
const NATURAL_SLACK: f64 = 4.0 * f64::EPSILON;

/// The least peak velocity of a run between these sides, if the monotone family exists at all
/// (both sides direct, and the peak within the velocity limit).
fn least_peak(start: &Side, end: &Side, lim: &KinLimits) -> Option<f64> {
    if !start.is_direct(lim) || !end.is_direct(lim) {
        return None;
    }
    let v_lo = start.natural(lim).max(end.natural(lim)).max(0.0);
    if v_lo > lim.velocity * (1.0 + NATURAL_SLACK) {
        return None;
    }
    Some(v_lo.min(lim.velocity))
}

/// The shortest distance a monotone run between these sides can cover (peak at the least
/// velocity, no cruise); `None` if no monotone run exists.
pub fn run_min_distance(start: &Side, end: &Side, lim: &KinLimits) -> Option<f64> {
    let v_lo = least_peak(start, end, lim)?;
    Some(run_at(start, end, v_lo, lim).1)
}

/// The time-optimal monotone run over distance `d` between the sides; `None` if `d` is shorter than
/// [`run_min_distance`] (the sides' accelerations cannot be met so close) or no run exists.
///
/// The peak velocity is the root of the displacement, which increases with `v_m` (each ramp's
/// velocity rises pointwise with it), found by `lower_member`; the member's remaining distance
/// (a few rounding units) is made up by a cruise, so the distance is exact and no limit is exceeded.
pub fn min_time_run(start: Side, end: Side, d: f64, lim: &KinLimits) -> Option<Run> {
    min_time_run_from(start, end, d, lim, None)
}

/// As [`min_time_run`], the peak's Newton iteration started from `hint` (a peak velocity, e.g.
/// that of the same run with a nearby turn acceleration) instead of the bracket's secant: the
/// same run to the root-finder's tolerance (16 rounding units of `d`), in fewer evaluations
/// when the hint is close. `None` (or a hint outside the family's peaks) is [`min_time_run`].
pub fn min_time_run_from(
    start: Side,
    end: Side,
    d: f64,
    lim: &KinLimits,
    hint: Option<f64>,
) -> Option<Run> {
    let (mut r, dd) = lower_member(&start, &end, d, lim, hint)?;
    if r.v_m > 0.0 {
        r.cruise = ((d - dd) / r.v_m).max(0.0);
    }
    Some(r)
}

/// Whether [`min_time_run`] finds a run (the least distance fits in `d`), without solving it.
pub fn run_fits(start: &Side, end: &Side, d: f64, lim: &KinLimits) -> bool {
    least_peak(start, end, lim)
        .is_some_and(|v_lo| run_at(start, end, v_lo, lim).1 <= d * (1.0 + 1e-12) + 1e-300)
}

/// A lower bound on the least time of a monotone run over `d` between the sides (`None` when
/// [`min_time_run`] has none): the duration of the family member whose computed displacement is
/// at most `d`, with no cruise added. The family's time and displacement both increase with the
/// peak, so a member with displacement `≤ d` lasts at most as long as the optimum `T*(d)`; the
/// member is within a few rounding units of the optimum. (Callers that need a certificate subtract
/// a margin for the rounding of the computation itself; see `bounds`.)
pub fn min_time_lower(start: Side, end: Side, d: f64, lim: &KinLimits) -> Option<f64> {
    let (mut r, dd) = lower_member(&start, &end, d, lim, None)?;
    // at the velocity limit the optimum cruises: its time there is exact up to rounding
    if r.v_m >= lim.velocity && dd < d {
        r.cruise = (d - dd) / r.v_m;
    }
    Some(r.duration())
}

/// Relative margin of [`min_time_floor`] for the rounding of the run computation: the member's
/// time and displacement are sums and products of a few positive terms (a handful of rounding
/// units each, no cancellation beyond the `(a_pk² − A²)` of a clipped hold, which is linear), the
/// root is met to 16 units of `d`, and a relative error δ in the distance moves the optimal time
/// by at most δ (`dT*/dD ≤ 1/v_m` and `T* ≥ D/v_m`): well under 1e-13 in all; 1e-12 leaves a
/// factor 10 or more.
pub const FLOOR_MARGIN: f64 = 1e-12;

/// [`min_time_lower`] less [`FLOOR_MARGIN`]: a certified lower bound on the exact least time of a
/// monotone run over `d` between the sides.
#[cfg(test)]
pub fn min_time_floor(start: Side, end: Side, d: f64, lim: &KinLimits) -> Option<f64> {
    min_time_lower(start, end, d, lim).map(|t| t * (1.0 - FLOOR_MARGIN))
}

/// The member of the family (no cruise) with the largest peak whose displacement is at most `d`
/// (clamped to `d` when the least-peak member overshoots it by the 1e-12 feasibility slack), and
/// that displacement; `None` when no run fits.
///
/// Root finding in `s = √(v_m − v_lo)` (so the square-root foot of a ramp whose peak starts at 0
/// becomes smooth): Newton with the exact derivative ([`run_eval`]), safeguarded by the bracket
/// `[s_lo, s_hi]` (`D(s_lo) ≤ d < D(s_hi)`, bisection when a step leaves it), stopped once the lower
/// end is within 16 rounding units of `d` or the bracket is two floats wide. A step from above is
/// nudged down by two units so that it lands below the root. Typically 4–7 evaluations (from
/// the secant), where bisection to the same precision takes ~50. With a `hint` strictly inside
/// the family's peaks, the first evaluation is at the hint; when it lies above the root it is the
/// bracket's upper end and the velocity-limit member is not evaluated (the root is below it).
/// Cross-checked against bisection in `tests::newton_agrees_with_bisection`, with and without
/// hints.
fn lower_member(
    start: &Side,
    end: &Side,
    d: f64,
    lim: &KinLimits,
    hint: Option<f64>,
) -> Option<(Run, f64)> {
    let v_lo = least_peak(start, end, lim)?;
    let (_, d_lo, run_lo) = run_at(start, end, v_lo, lim);
    if d_lo > d * (1.0 + 1e-12) + 1e-300 {
        return None;
    }
    let vmax = lim.velocity;
    let mut best = (run_lo, d_lo.min(d));
    let tol = 16.0 * f64::EPSILON * d;
    let hint = hint.filter(|&h| h > v_lo && h < vmax && d_lo < d);
    let (mut slo, mut shi) = (0.0f64, (vmax - v_lo).sqrt());
    let mut s;
    if let Some(h) = hint {
        s = (h - v_lo).sqrt();
        let (_, dm, slope, rm) = run_eval(start, end, h, lim);
        let g = dm - d;
        if g > 0.0 {
            // above the root, so below the velocity limit's member: the bracket is [0, s]
            shi = s;
        } else {
            if -g <= tol {
                return Some((rm, dm));
            }
            let (_, d_hi, run_hi) = run_at(start, end, vmax, lim);
            if d_hi <= d {
                return Some((run_hi, d_hi));
            }
            slo = s;
            best = (rm, dm);
        }
        let mut next = s - g / (2.0 * s * slope);
        if g > 0.0 {
            next -= 2.0 * f64::EPSILON * s;
        }
        s = if next.is_finite() { next } else { f64::NAN };
    } else {
        let (_, d_hi, run_hi) = run_at(start, end, vmax, lim);
        if d_hi <= d {
            return Some((run_hi, d_hi));
        }
        if d_lo >= d {
            return Some(best);
        }
        let (glo, ghi) = (d_lo - d, d_hi - d);
        // first guess: the secant of the bracket
        s = slo - glo * (shi - slo) / (ghi - glo);
    }
    for _ in 0..200 {
        if !(s > slo && s < shi) {
            s = 0.5 * (slo + shi);
            if s <= slo || s >= shi {
                break;
            }
        }
        let v = (v_lo + s * s).min(vmax);
        let (_, dm, slope, rm) = run_eval(start, end, v, lim);
        let g = dm - d;
        if g <= 0.0 {
            slo = s;
            best = (rm, dm);
            if -g <= tol {
                break;
            }
        } else {
            shi = s;
        }
        let gp = 2.0 * s * slope;
        let mut next = s - g / gp;
        if g > 0.0 {
            next -= 2.0 * f64::EPSILON * s;
        }
        s = if next.is_finite() { next } else { f64::NAN };
    }
    Some(best)
}

/// Samples of the peak velocity used to map the durations a run can be stretched to: from the
/// time-optimal peak down toward 0, denser near 0 (where the cruise, and so the time, blows up).
const STRETCH_GRID: usize = 48;

/// Total time (cruise included) of the run with peak `v`, or `None` when its ramps alone cover
/// more than `d` (no cruise fits).
fn stretched_at(start: &Side, end: &Side, d: f64, v: f64, lim: &KinLimits) -> Option<(f64, Run)> {
    if v <= 0.0 {
        return None;
    }
    let (t, dd, mut r) = run_at(start, end, v, lim);
    if dd > d {
        return None;
    }
    r.cruise = (d - dd) / v;
    Some((t + r.cruise, r))
}

fn stretch_grid(
    start: &Side,
    end: &Side,
    d: f64,
    lim: &KinLimits,
    v_top: f64,
) -> Vec<(f64, Option<f64>)> {
    (0..=STRETCH_GRID)
        .map(|k| {
            let f = (STRETCH_GRID - k) as f64 / STRETCH_GRID as f64;
            let v = v_top * f * f;
            (v, stretched_at(start, end, d, v, lim).map(|x| x.0))
        })
        .collect()
}

/// The durations a monotone run between the sides can last, as closed intervals (the last one
/// unbounded when the ramps to a standstill cover less than `d`, so the cruise can slow to a
/// dwell). Lowering the peak velocity below the time-optimal one lengthens the cruise; below the
/// sides' natural velocities the ramps turn into valleys whose distance can exceed `d` over a
/// middle range of peaks, which splits the durations into two intervals. The map is sampled on
/// `STRETCH_GRID` peaks (each interval is the hull of its samples: exact at sampled ends;
/// [`stretch_run`] re-solves and the planner checks every output). `None` when no run exists.
pub fn stretch_intervals(
    start: Side,
    end: Side,
    d: f64,
    lim: &KinLimits,
) -> Option<Vec<(f64, f64)>> {
    let fast = min_time_run(start, end, d, lim)?;
    let grid = stretch_grid(&start, &end, d, lim, fast.v_m);
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut cur: Option<(f64, f64)> = Some((fast.duration(), fast.duration()));
    for &(_, t) in grid.iter().skip(1) {
        match (t, cur.as_mut()) {
            (Some(t), Some(c)) => {
                c.0 = c.0.min(t);
                c.1 = c.1.max(t);
            }
            (Some(t), None) => cur = Some((t, t)),
            (None, Some(_)) => out.extend(cur.take()),
            (None, None) => {}
        }
    }
    let (_, d0, _) = run_at(&start, &end, 0.0, lim);
    if let Some(mut c) = cur {
        if d0 < d * (1.0 - 1e-12) {
            c.1 = f64::INFINITY;
        }
        out.push(c);
    }
    Some(out)
}

/// A monotone run over `d` between the sides lasting exactly `duration` (≥ the minimum): the peak
/// velocity is lowered below the time-optimal one and a longer cruise covers the distance; below
/// the sides' natural velocities the ramps turn into valleys, and as `v_m → 0` the cruise becomes
/// a dwell. The peak is bracketed on the grid of [`stretch_intervals`] (highest bracket first) and
/// refined by bisection. `None` if no such run exists. The duration is met to rounding.
pub fn stretch_run(start: Side, end: Side, d: f64, lim: &KinLimits, duration: f64) -> Option<Run> {
    let fast = min_time_run(start, end, d, lim)?;
    if duration <= fast.duration() {
        return Some(fast);
    }
    let accept = |t: f64, r: &Run| {
        let pr = r.profile().range();
        pr.v_min >= -1e-12 * lim.velocity
            && pr.v_max <= lim.velocity * (1.0 + 1e-12)
            && pr.a_max_abs <= lim.acceleration * (1.0 + 1e-12)
            && (t - duration).abs() <= 1e-9 * duration.max(1.0)
    };
    let mut grid = stretch_grid(&start, &end, d, lim, fast.v_m);
    grid[0].1 = Some(fast.duration());
    for w in grid.windows(2) {
        let ((v_hi, t_hi), (v_lo, t_lo)) = (w[0], w[1]);
        let (Some(t_hi), Some(t_lo)) = (t_hi, t_lo) else {
            continue;
        };
        if (t_hi - duration) * (t_lo - duration) > 0.0 {
            continue;
        }
        // T(v) − duration changes sign on [v_lo, v_hi], both ends valid: bisect
        let up_is_long = t_hi >= duration;
        let (mut lo, mut hi) = (v_lo, v_hi);
        let mut best = stretched_at(&start, &end, d, if up_is_long { v_hi } else { v_lo }, lim);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let Some((t, r)) = stretched_at(&start, &end, d, mid, lim) else {
                break;
            };
            if (t >= duration) == up_is_long {
                hi = mid;
            } else {
                lo = mid;
            }
            if (t - duration).abs() < best.map_or(f64::INFINITY, |b| (b.0 - duration).abs()) {
                best = Some((t, r));
            }
        }
        if let Some((t, r)) = best {
            if accept(t, &r) {
                return Some(r);
            }
        }
    }
    // below the last grid peak the time grows without bound if the ramps to rest fit in d
    let v_last = grid[STRETCH_GRID - 1].0;
    let (_, d0, _) = run_at(&start, &end, 0.0, lim);
    if d0 < d * (1.0 - 1e-12) {
        let (mut lo, mut hi) = (0.0, v_last);
        let mut best = None;
        for _ in 0..400 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            match stretched_at(&start, &end, d, mid, lim) {
                Some((t, r)) if t >= duration => {
                    lo = mid;
                    best = Some((t, r));
                }
                _ => hi = mid,
            }
        }
        if let Some((t, r)) = best {
            if accept(t, &r) {
                return Some(r);
            }
        }
    }
    None
}

/// Whether `duration` lies in one of the `intervals` (with a relative margin of 1e-9 inside the
/// upper ends, so a stretch to it is certain to converge).
pub fn in_intervals(intervals: &[(f64, f64)], duration: f64) -> bool {
    intervals
        .iter()
        .any(|&(a, b)| duration >= a * (1.0 - 1e-12) && duration <= b * (1.0 - 1e-9))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_stop_by_hand() {
        // from 1 m/s at a = 0 with A = 1, J large: about v²/2A = 0.5 m in about 1 s
        let (d, t) = least_stop(1.0, 0.0, 1.0, 1e6);
        assert!((d - 0.5).abs() < 1e-5 && (t - 1.0).abs() < 1e-5, "{d} {t}");
        // A not reached: v = J t²/2 = 1 at t = √2 (J = 1), d = t³/3 = 2√2/3
        let (d, t) = least_stop(1.0, 0.0, 10.0, 1.0);
        assert!((t - 2f64.sqrt()).abs() < 1e-12);
        assert!((d - 2.0 * 2f64.sqrt() / 3.0).abs() < 1e-12, "{d}");
        // at rest, or already accelerating backward from rest: no distance
        assert_eq!(least_stop(0.0, -1.0, 1.0, 1.0), (0.0, 0.0));
    }
    use proptest::prelude::*;
    use std::collections::HashMap;

    fn lim(v: f64, a: f64, j: f64) -> KinLimits {
        KinLimits {
            velocity: v,
            acceleration: a,
            jerk: j,
        }
    }

    /// Every member of the family honours the limits, is monotone, covers d and meets its sides.
    fn check_run(r: &Run, start: Side, end: Side, d: f64, l: &KinLimits) {
        let p = r.profile();
        let rg = p.range();
        let e = p.end();
        let tol = 1e-9;
        assert!(rg.v_min >= -tol * l.velocity, "not monotone: {rg:?}");
        assert!(rg.v_max <= l.velocity * (1.0 + tol), "{rg:?}");
        assert!(rg.a_max_abs <= l.acceleration * (1.0 + tol), "{rg:?}");
        assert!(rg.j_max_abs <= l.jerk * (1.0 + tol));
        assert!((e.p - d).abs() <= tol * d.max(1.0), "{} vs {d}", e.p);
        assert!(rg.p_max <= d * (1.0 + tol) && rg.p_min >= -tol * d);
        if let Side::Fixed { v, a } = start {
            assert!((p.start.v - v).abs() < 1e-12 && (p.start.a - a).abs() < 1e-12);
        }
        if let Side::Fixed { v, a } = end {
            assert!((e.v - v).abs() <= 1e-9 * l.velocity, "end v {} vs {v}", e.v);
            assert!(
                (-e.a - a).abs() <= 1e-9 * l.acceleration,
                "end a {} vs {a}",
                -e.a
            );
        }
    }

    #[test]
    fn rest_to_rest_hand_cases() {
        // V, A, J = 1: the full 7-phase profile for long D: T = D/V + V/A + A/J = D + 2
        let l = lim(1.0, 1.0, 1.0);
        let r = min_time_run(Side::rest(), Side::rest(), 10.0, &l).unwrap();
        assert!((r.duration() - 12.0).abs() < 1e-9, "{}", r.duration());
        // short D, jerk only: D = 2 (T/4)³ J·... : T = (32 D / J)^(1/3) for a pure +J−J−J+J... profile
        let r = min_time_run(Side::rest(), Side::rest(), 0.25, &l).unwrap();
        assert!((r.duration() - (32.0f64 * 0.25).cbrt()).abs() < 1e-9);
        // free ends at rest (the floor's relaxation): one −J ramp from a_p to −a_p:
        // D = (2/3) a_p³/J², T = 2 a_p/J
        let free = Side::Free { v: 0.0 };
        let d = 2.0 / 3.0 * 0.5f64.powi(3);
        let r = min_time_run(free, free, d, &l).unwrap();
        assert!((r.duration() - 1.0).abs() < 1e-9, "{}", r.duration());
    }

    #[test]
    fn turn_accelerations_are_infeasible_for_short_runs() {
        let l = lim(1.0, 1.0, 1.0);
        let dmin = run_min_distance(&Side::turn(1.0), &Side::turn(1.0), &l).unwrap();
        // one −J ramp from 1 to −1: D = (2/3)·1³
        assert!((dmin - 2.0 / 3.0).abs() < 1e-12);
        assert!(min_time_run(Side::turn(1.0), Side::turn(1.0), 0.6, &l).is_none());
        assert!(min_time_run(Side::turn(1.0), Side::turn(1.0), 0.7, &l).is_some());
    }

    /// Exhaustive search over bang-bang jerk sequences on a lattice of step dt (integers: a in
    /// units of J·dt, v in J·dt²/2, p in J·dt³/6), the velocity kept in [0, V]: the largest
    /// distance coverable in n steps between lattice states (`end = None`: end acceleration free).
    fn lattice_max_distance(
        ka_max: i64,
        kv_max: i64,
        start: (i64, i64),
        end: (i64, Option<i64>),
        n: usize,
    ) -> Option<i64> {
        let mut cur: HashMap<(i64, i64), i64> = HashMap::new();
        cur.insert((start.0, start.1), 0);
        for _ in 0..n {
            let mut next: HashMap<(i64, i64), i64> = HashMap::with_capacity(cur.len() * 2);
            for (&(ka, kv), &kp) in &cur {
                for s in [-1i64, 0, 1] {
                    let ka2 = ka + s;
                    let kv2 = kv + 2 * ka + s;
                    if ka2.abs() > ka_max || kv2 < 0 || kv2 > kv_max {
                        continue;
                    }
                    let kp2 = kp + 3 * kv + 3 * ka + s;
                    let e = next.entry((ka2, kv2)).or_insert(i64::MIN);
                    *e = (*e).max(kp2);
                }
            }
            cur = next;
        }
        cur.iter()
            .filter(|(&(ka, kv), _)| kv == end.0 && end.1.is_none_or(|e| ka == e))
            .map(|(_, &kp)| kp)
            .max()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]
        /// Time-optimality: no lattice trajectory covers a distance in less time than the run the
        /// solver builds for it, and the solver's time is close to the lattice's (within a few
        /// steps, the lattice's own coarseness).
        #[test]
        fn beats_every_lattice_trajectory(
            ka_max in 3i64..9, kv_ratio in 1i64..12, a_s in 0i64..9, a_e in 0i64..9,
            v_s in 0i64..40, n in 10usize..45, free in any::<bool>(),
        ) {
            let dt = 0.1;
            let a_s = a_s.min(ka_max);
            let a_e = a_e.min(ka_max);
            let kv_max = ka_max * ka_max * kv_ratio;
            let v_s = v_s.min(kv_max);
            let l = lim(kv_max as f64 * dt * dt / 2.0, ka_max as f64 * dt, 1.0);
            // the lattice's end acceleration is the actual one, ≤ 0 at a stop: −a_e
            let end_acc = if free { None } else { Some(-a_e) };
            if let Some(kp) = lattice_max_distance(ka_max, kv_max, (a_s, v_s), (0, end_acc), n) {
                let d = kp as f64 * dt.powi(3) / 6.0;
                prop_assume!(d > 1e-9);
                let start = Side::Fixed { v: v_s as f64 * dt * dt / 2.0, a: a_s as f64 * dt };
                let end = if free { Side::Free { v: 0.0 } } else { Side::turn(a_e as f64 * dt) };
                let r = min_time_run(start, end, d, &l);
                let dmin = run_min_distance(&start, &end, &l);
                // a lattice distance exactly on the least distance must be accepted (the free
                // end's ramp used to pick its valley branch by rounding there and put the least
                // distance ~1e-8 too high: proptest-regressions/profile.txt, 0.1333333333 vs
                // 0.1333333352); only min_time_run's own 1e-12 feasibility slack remains
                prop_assert!(
                    r.is_some(),
                    "lattice reaches d = {d} but the solver finds no run (least distance {dmin:?})"
                );
                let r = r.unwrap();
                check_run(&r, start, end, d, &l);
                let t_lat = n as f64 * dt;
                prop_assert!(r.duration() <= t_lat * (1.0 + 1e-9), "{} > lattice {}", r.duration(), t_lat);
                // the floors' certified time never exceeds a time the lattice achieves (the bare
                // lower member can, by a rounding unit, when the lattice is exactly optimal)
                let t_low = min_time_floor(start, end, d, &l).unwrap();
                prop_assert!(t_low <= t_lat, "certified floor {t_low} > lattice {t_lat}");
            }
        }

        /// The Newton solver of [`lower_member`] against plain bisection of the peak velocity on
        /// the same displacement (the solver before it, to adjacent floats): same existence, same
        /// time to 1e-9 (bisection in `v_m` resolves a square-root foot only to ~√ε); the lower
        /// member covers at most `d`, and its time is within 1e-13 of the run with its cruise.
        #[test]
        fn newton_agrees_with_bisection(
            v in 0.1f64..10.0, a in 0.1f64..10.0, j in 0.1f64..10.0, d in 1e-4f64..50.0,
            xs in 0.0f64..1.0, xe in 0.0f64..1.0, vs in 0.0f64..1.0, ve in 0.0f64..1.0,
            kind in 0usize..4, h in 0.0f64..1.2,
        ) {
            let l = lim(v, a, j);
            let xmax = a.min((2.0 * j * v).sqrt());
            let (fs, fe) = (kind & 1 == 1, kind & 2 == 2);
            let start = if fs { Side::Free { v: vs * v * 0.5 } } else {
                Side::Fixed { v: vs * v * 0.5, a: (2.0 * xs - 1.0) * xmax * 0.7 }
            };
            let end = if fe { Side::Free { v: ve * v * 0.3 } } else { Side::turn(xe * xmax) };
            let r = min_time_run(start, end, d, &l);
            let reference = least_peak(&start, &end, &l).and_then(|v_lo| {
                let (_, d_lo, run_lo) = run_at(&start, &end, v_lo, &l);
                if d_lo > d * (1.0 + 1e-12) + 1e-300 {
                    return None;
                }
                let (_, d_hi, run_hi) = run_at(&start, &end, v, &l);
                let (mut best, mut lo, mut hi) = ((run_lo, d_lo.min(d)), v_lo, v);
                if d_hi <= d {
                    best = (run_hi, d_hi);
                } else {
                    loop {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        let (_, dm, rm) = run_at(&start, &end, mid, &l);
                        if dm <= d { lo = mid; best = (rm, dm); } else { hi = mid; }
                    }
                }
                Some(best.0.duration() + (d - best.1).max(0.0) / best.0.v_m)
            });
            prop_assert_eq!(r.is_some(), reference.is_some());
            prop_assert_eq!(r.is_some(), run_fits(&start, &end, d, &l));
            if let (Some(r), Some(t_ref)) = (r, reference) {
                check_run(&r, start, end, d, &l);
                prop_assert!((r.duration() - t_ref).abs() <= 1e-9 * t_ref, "{} vs {t_ref}", r.duration());
                let (m, dd) = lower_member(&start, &end, d, &l, None).unwrap();
                prop_assert!(dd <= d && run_at(&start, &end, m.v_m, &l).1 == dd);
                // started from a hint (a peak anywhere in [0, 1.2 V], so also outside the family):
                // the same run to the root's tolerance
                let (mh, ddh) = lower_member(&start, &end, d, &l, Some(h * v)).unwrap();
                prop_assert!(ddh <= d && run_at(&start, &end, mh.v_m, &l).1 == ddh);
                let rh = min_time_run_from(start, end, d, &l, Some(h * v)).unwrap();
                check_run(&rh, start, end, d, &l);
                prop_assert!((rh.duration() - t_ref).abs() <= 1e-9 * t_ref);
                prop_assert!(
                    (rh.duration() - r.duration()).abs() <= 1e-13 * r.duration(),
                    "hint {}: {} vs {}", h * v, rh.duration(), r.duration()
                );
                let t_low = min_time_lower(start, end, d, &l).unwrap();
                prop_assert!(t_low <= r.duration(), "{t_low} > {}", r.duration());
                prop_assert!(t_low >= r.duration() * (1.0 - 1e-13), "{t_low} vs {}", r.duration());
            }
        }

        /// Solver output is always within limits, exact in distance and ends; the stretched runs
        /// meet their duration exactly; time is monotone in distance.
        #[test]
        fn runs_are_feasible_and_stretch_exactly(
            v in 0.1f64..10.0, a in 0.1f64..10.0, j in 0.1f64..10.0, d in 1e-3f64..50.0,
            xs in 0.0f64..1.0, xe in 0.0f64..1.0, vs in 0.0f64..1.0, extra in 0.0f64..3.0,
        ) {
            let l = lim(v, a, j);
            let xmax = a.min((2.0 * j * v).sqrt());
            let start = Side::Fixed { v: vs * v * 0.5, a: xs * xmax * 0.7 };
            let end = Side::turn(xe * xmax);
            if let Some(r) = min_time_run(start, end, d, &l) {
                check_run(&r, start, end, d, &l);
                if let Some(r2) = min_time_run(start, end, d * 1.1, &l) {
                    prop_assert!(r2.duration() >= r.duration() * (1.0 - 1e-12));
                }
                let target = r.duration() * (1.0 + extra);
                if let Some(s) = stretch_run(start, end, d, &l, target) {
                    check_run(&s, start, end, d, &l);
                    prop_assert!((s.duration() - target).abs() <= 1e-9 * target);
                } else {
                    // failure to stretch is only allowed when the ends carry acceleration
                    prop_assert!(xs > 0.0 || xe > 0.0 || vs > 0.0);
                }
                // from rest with zero accelerations, any duration is reachable
                let rr = stretch_run(Side::rest(), Side::rest(), d, &l, target * 3.0 + 1.0);
                prop_assert!(rr.is_some());
            } else {
                let dmin = run_min_distance(&start, &end, &l);
                prop_assert!(dmin.is_none_or(|m| m > d));
            }
        }
    }
}
