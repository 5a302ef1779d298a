//! Step 4b of the unconstrained planner: a run that arrives from far away, laid out from its end.
//!
//! A boundary velocity braked at a small acceleration stops far beyond the via values (10¹⁶ rad
//! for 3·10⁹ rad/s braked at 84 rad/s², soak task 481 of seed 7), and the run back starts
//! there. Integrated from its start, every state near its end carries the rounding of the far
//! positions (ulps of 10¹⁶ are 8 rad): the run ends rad off the turn it stops at, and a cubic
//! piece that starts far away cannot show the via values it passes near its end to better than
//! ulps of its first coefficient. So such a run is laid out from its exact end instead: each
//! phase's start state integrated backward from the stop, and a phase that arrives from far
//! away cut into parts whose starts come [`SPLIT_RATIO`] times closer to its end each time, so
//! that every part's value is known to ulps of where it is, not of where the run began.
//!
//! A run that starts near but drifts off its stop (a very long, very slow cruise integrating
//! the rounding of its ramps' velocity) is bridged instead: its cruise joins the phases before
//! it, laid out from the start, to those after it, laid out from the exact end.
//!
//! Both are seen by the pieces (`Profile::append_pieces`) and the via passages (`passage`)
//! alike: they are profiles laid end to end like any other.

use crate::profile::{Phase, Profile, State};

/// A run starting more than this many times the joint's value scale away is laid out from its
/// end. Ordinary runs start at a via value or a brake's stop next to one, well inside it, and
/// stay as they are, bit for bit; beyond it, integrating from the start loses more than the
/// verifier's via tolerance allows (10⁻⁹ of the range against ε·4096 ≈ 10⁻¹²).
const FAR: f64 = 4096.0;

/// A run whose end, laid out from its start, is off its stop by more than this fraction of the
/// joint's value scale is laid out again ([`bridged`]): three orders below the verifier's via
/// and continuity tolerances, and far above what ordinary runs drift (a few ε), which stay as
/// they are, bit for bit.
const DRIFT_RTOL: f64 = 1e-12;

/// The ratio between the distances from a phase's end of the starts of two successive parts
/// of a phase that arrives from far away (the first part's start is this many value scales
/// out). A cubic piece's value near its end is known only to ulps of its start: each part's
/// end is then known to a few 10⁻¹³ of its own distance, within the continuity and via
/// tolerances there.
const SPLIT_RATIO: f64 = 1024.0;

/// The run `p` (joint coordinates) ending at `end_p` exactly, as profiles laid end to end: `p`
/// itself when it ends there to [`DRIFT_RTOL`] of `scale` (the joint's largest |via value|);
/// laid out from its end ([`laid_out_backward`]) when it starts more than [`FAR`] times
/// `scale` away; else its cruise bridging the phases before it and those after it, laid out
/// backward from the end ([`bridged`]).
pub(super) fn anchored_at_end(p: Profile, end_p: f64, scale: f64) -> Vec<Profile> {
    if !(scale > 0.0) {
        return vec![p];
    }
    if p.start.p.abs() > FAR * scale.max(end_p.abs()) {
        return laid_out_backward(&p, end_p, scale);
    }
    let end = forward_end(&p);
    if (end.p - end_p).abs() > DRIFT_RTOL * scale {
        if let Some(out) = bridged(&p, end, end_p) {
            return out;
        }
    }
    vec![p]
}

/// `p` as one profile per phase, or per part of a phase ([`cut_offsets`]), each starting at
/// its state integrated backward from the end state (`end_p`, with the velocity and
/// acceleration `p` ends with). Only the first start then differs from `p`'s, by ulps of the
/// far position, where the next break's continuity tolerance is ulps of it too.
fn laid_out_backward(p: &Profile, end_p: f64, scale: f64) -> Vec<Profile> {
    let mut s = State {
        p: end_p,
        ..forward_end(p)
    };
    // from the end backward
    let mut parts = Vec::new();
    for ph in p.phases.iter().rev().filter(|ph| ph.duration > 0.0) {
        let mut later = 0.0;
        for sigma in cut_offsets(s, *ph, scale) {
            parts.push(one_phase(
                s.before_phase(ph.jerk, sigma),
                ph.jerk,
                sigma - later,
            ));
            later = sigma;
        }
        let start = s.before_phase(ph.jerk, ph.duration);
        parts.push(one_phase(start, ph.jerk, ph.duration - later));
        s = start;
    }
    parts.reverse();
    parts
}

/// `p` with its longest phase of zero jerk (the cruise) joining the phases before it, laid out
/// from `p`'s start, to those after it, laid out backward from its end (`end` with position
/// `end_p`): the cruise's velocity is the one that covers the distance between the two in its
/// duration. A cruise of 10⁹ s at 10⁻¹² rad/s (a run stretched to a slow joint's time, soak
/// task 2551 of seed 7) integrates the rounding of the ramps' velocity, 10⁻¹⁷ rad/s, to 10⁻⁸
/// rad at its end; bridged, the velocity changes by that rounding and the run ends on its
/// stop. `None` without such a phase, or when bridging would change the velocity by more
/// than [`DRIFT_RTOL`] of the run's peak speed (the phase is too short to take the drift up).
fn bridged(p: &Profile, end: State, end_p: f64) -> Option<Vec<Profile>> {
    let (k, cruise) = p
        .phases
        .iter()
        .enumerate()
        .filter(|(_, ph)| ph.jerk == 0.0 && ph.duration > 0.0)
        .max_by(|a, b| a.1.duration.total_cmp(&b.1.duration))?;
    let head = Profile {
        start: p.start,
        phases: p.phases[..k].to_vec(),
    };
    let from = forward_end(&head);
    let mut s = State { p: end_p, ..end };
    let mut tail = Vec::new();
    for ph in p.phases[k + 1..]
        .iter()
        .rev()
        .filter(|ph| ph.duration > 0.0)
    {
        let start = s.before_phase(ph.jerk, ph.duration);
        tail.push(one_phase(start, ph.jerk, ph.duration));
        s = start;
    }
    let d = cruise.duration;
    let v = (s.p - from.p - 0.5 * from.a * d * d) / d;
    // a short phase of zero jerk cannot take the drift up within the velocity's rounding
    if !((v - from.v).abs() <= DRIFT_RTOL * peak_speed(p)) {
        return None;
    }
    tail.push(one_phase(State { v, ..from }, cruise.jerk, d));
    tail.push(head);
    tail.reverse();
    Some(tail)
}

/// The state `p` ends in, as its pieces lay it out ([`State::after_phase`]).
fn forward_end(p: &Profile) -> State {
    p.phases
        .iter()
        .fold(p.start, |s, ph| s.after_phase(ph.jerk, ph.duration))
}

/// The largest |velocity| at the phase ends of `p` (its peak: the runs are monotone, their
/// velocity extrema sit at phase ends).
fn peak_speed(p: &Profile) -> f64 {
    let mut s = p.start;
    let mut peak = s.v.abs();
    for ph in &p.phases {
        s = s.after_phase(ph.jerk, ph.duration);
        peak = peak.max(s.v.abs());
    }
    peak
}

/// A profile of one phase of `jerk` lasting `duration`, from `start`.
fn one_phase(start: State, jerk: f64, duration: f64) -> Profile {
    Profile {
        start,
        phases: vec![Phase { duration, jerk }],
    }
}

/// Where to cut a phase ending in `end` whose start lies far from that end: the offsets σ
/// before its end (ascending, inside the phase) at which its distance from the end is `m`
/// times [`SPLIT_RATIO`], its square, …, `m` the larger of `scale` and |end| (a run is
/// monotone: the distance grows with σ). None when the whole phase is within the first.
fn cut_offsets(end: State, ph: Phase, scale: f64) -> Vec<f64> {
    let distance = |sigma: f64| (end.before_phase(ph.jerk, sigma).p - end.p).abs();
    let total = distance(ph.duration);
    let mut out = Vec::new();
    let mut d = scale.max(end.p.abs()) * SPLIT_RATIO;
    while d < total && d.is_finite() {
        let sigma = offset_at(&distance, d, ph.duration);
        if sigma > out.last().copied().unwrap_or(0.0) && sigma < ph.duration {
            out.push(sigma);
        }
        d *= SPLIT_RATIO;
    }
    out
}

/// The offset in `[0, duration]` at which the increasing `distance` reaches `d` (bisection to
/// adjacent floats).
fn offset_at(distance: &impl Fn(f64) -> f64, d: f64, duration: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, duration);
    for _ in 0..1100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if distance(mid) < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strict::to_piecewise;
    use crate::trajectory::Piecewise;

    /// The verifier's default tolerance on a via value, relative to the joint's range.
    const VIA_RTOL: f64 = 1e-9;

    /// Joint 0 of soak task 481 of seed 7 (`soak --seed 7 --only 481 --combo 1`): its
    /// largest |via value|, the range of its via values, the turn its run back stops at, and
    /// the via value it passes on the way.
    const SCALE: f64 = 1331.5285464497267;
    const RANGE: f64 = 1331.5285464497267 + 1222.0291483558028;
    const STOP: f64 = -1222.0291483558028;
    const VIA: f64 = -473.78084853111466;

    /// That joint's run back from the stop of its start brake, 5.7·10¹⁶ rad out, to its turn.
    fn run_back() -> Profile {
        let (hold, ramp, jerk) = (25950336.453068137, 0.005227687189554773, 16087.513504859073);
        let phases = [
            (hold, 0.0),
            (ramp, jerk),
            (3.66562873913895e-8, 0.0),
            (ramp, jerk),
            (25950336.45306519, 0.0),
            (2.9482378676984297e-6, -jerk),
        ];
        Profile {
            start: State {
                p: 5.663494763412365e16,
                v: 0.0,
                a: -84.10048826114118,
            },
            phases: phases
                .iter()
                .map(|&(duration, jerk)| Phase { duration, jerk })
                .collect(),
        }
    }

    /// The first instant at which `pw` crosses `target` (bisection on the first piece whose
    /// ends straddle it).
    fn crossing(pw: &Piecewise, target: f64) -> f64 {
        let b = pw.breaks();
        let above = |t: f64| pw.eval(t, 0) > target;
        let k = (0..pw.n_pieces())
            .find(|&k| above(b[k]) != above(b[k + 1]))
            .expect("a crossing");
        let (mut lo, mut hi) = (b[k], b[k + 1]);
        while 0.5 * (lo + hi) > lo && 0.5 * (lo + hi) < hi {
            let mid = 0.5 * (lo + hi);
            if above(mid) == above(b[k]) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    #[test]
    fn a_run_back_from_far_away_ends_on_its_stop_and_passes_its_via_value() {
        let run = run_back();
        // the premise: laid out from its far start, the run ends 10 rad off its stop and
        // passes its via value rad off
        assert!((forward_end(&run).p - STOP).abs() > 1.0);
        let before = to_piecewise(std::slice::from_ref(&run), 0.0, run.duration(), 0).unwrap();
        let t = crossing(&before, VIA);
        assert!((before.eval(t, 0) - VIA).abs() > 1.0);
        let parts = anchored_at_end(run, STOP, SCALE);
        let total: f64 = parts.iter().map(|p| p.duration()).sum();
        let pw = to_piecewise(&parts, 0.0, total, 0).unwrap();
        let end = pw.eval(pw.end(), 0);
        assert!((end - STOP).abs() <= VIA_RTOL * RANGE, "ends at {end}");
        let t = crossing(&pw, VIA);
        let miss = (pw.eval(t, 0) - VIA).abs();
        assert!(miss <= VIA_RTOL * RANGE, "passes {miss} rad off at {t} s");
    }

    /// The second joint's run 3 of soak task 2551 of seed 7, stretched to 2.9·10⁹ s: ramps
    /// to a cruise at 1.1·10⁻¹² rad/s, the cruise, ramps into the turn at its end.
    fn slow_cruise() -> Profile {
        let jerk = 2.105568723955963;
        let phases = [
            (0.2127068497857834, -jerk),
            (0.08810606198916741, jerk),
            (2856391815.8487034, 0.0),
            (0.07626771232529649, jerk),
            (0.184126545471811, -jerk),
        ];
        Profile {
            start: State {
                p: -8.992683885198994e-5,
                v: 0.0,
                a: 0.26235552176482846,
            },
            phases: phases
                .iter()
                .map(|&(duration, jerk)| Phase { duration, jerk })
                .collect(),
        }
    }

    #[test]
    fn a_long_slow_cruise_is_bridged_onto_its_stop() {
        let (run, stop) = (slow_cruise(), 0.007708154514607164);
        // the premise: laid out from its start, the run ends 8·10⁻⁹ rad off its stop
        let drift = forward_end(&run).p - stop;
        assert!(drift.abs() > VIA_RTOL * stop, "{drift}");
        let parts = anchored_at_end(run.clone(), stop, stop);
        let total: f64 = parts.iter().map(|p| p.duration()).sum();
        let pw = to_piecewise(&parts, 0.0, total, 0).unwrap();
        let end = pw.eval(pw.end(), 0);
        // (to the time axis' resolution at 2.9·10⁹ s: the last break is pinned to the sum)
        assert!((end - stop).abs() <= VIA_RTOL * stop, "ends at {end}");
        // the cruise's velocity moved by the rounding of its ramps' only
        let cruise = parts.iter().find(|p| p.duration() > 1e9).unwrap();
        let before = forward_end(&Profile {
            start: run.start,
            phases: run.phases[..2].to_vec(),
        });
        assert!((cruise.start.v - before.v).abs() <= DRIFT_RTOL * peak_speed(&run));
    }

    #[test]
    fn a_run_from_a_via_value_is_laid_out_as_it_is() {
        let mut run = run_back();
        run.start.p = SCALE;
        assert_eq!(anchored_at_end(run.clone(), STOP, SCALE), vec![run]);
    }
}
