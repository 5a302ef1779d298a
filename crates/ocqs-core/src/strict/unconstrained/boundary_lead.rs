//! Step 1 of the unconstrained planner: how a joint leaves its start state and reaches its end
//! state.
//!
//! A boundary state `(v, a)` is classified once, before any run exists ([`lead`]): at rest,
//! straight into the first run, moving away from it (a run out to a new stop first), or a brake
//! to rest. The end is the start of the time-reversed motion ([`reversed`]: state `(−v1, a1)`), so
//! one classification serves both ends. What the class asks of the stops is done by
//! `motion` (placing them) and `turns` (pushing them out far enough).

use crate::error::{Error, Location, Result};
use crate::numeric::tolerance::{POSITION_RTOL, ROUNDING_RTOL};
use crate::profile::{KinLimits, Phase, Profile, Side, State};
use crate::strict::boundary::least_peak_speed;
use crate::strict::brake;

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
pub(super) const START: (&str, &str) = ("start_velocity", "start_acceleration");
pub(super) const END: (&str, &str) = ("end_velocity", "end_acceleration");

/// How a joint leaves its start state `(v, a)` (the end: how it reaches its end state, seen as
/// the start of the time-reversed motion, `(−v1, a1)`).
#[derive(Debug)]
pub(super) enum Lead {
    /// At rest with zero acceleration.
    Rest,
    /// Straight into the first run, whose start side this is (run coordinates).
    Direct(Side),
    /// Moving away from the first run (or the joint has none): first a run in direction `dir`
    /// from this side to a new stop (placed by [`JointMotion::settle`]: at least the hardest
    /// stop's distance, often with a turn acceleration), then on.
    ///
    /// [`JointMotion::settle`]: super::JointMotion::settle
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
pub(super) fn lead(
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

/// `Error::Infeasible` on `field` when the brake to rest `p` leaves the joint's position range:
/// the brake is the planner's only way out of such a state, so the task is refused, naming it.
pub(super) fn brake_in_range(
    p: &Profile,
    range: Option<[f64; 2]>,
    field: &str,
    j: usize,
) -> Result<()> {
    let r = p.range();
    let in_range = range.is_none_or(|[lo, hi]| {
        let tol = POSITION_RTOL * (hi - lo);
        r.p_min >= lo - tol && r.p_max <= hi + tol
    });
    if in_range {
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
}
