//! §III.6 (eqs. 42–50): the multi-phase search over the end points of the two-cubic segments.
//!
//! A candidate path moves every movable end point (never a via point, never the two derived
//! knots) by θ_add = ±u·θ_div from the positions accepted so far (clamped to the position bounds of
//! eq. 4 and the optional corridor), is refitted (§III.1), scaled (§III.2) and contracted (§III.3),
//! and each of its segments replaces the accepted one when eq. 44 (eq. 45 for the first) holds.
//! u grows until a step u + 1 exchanges nothing (the total of u + 1 equals that of u); the next
//! phase restarts from the accepted positions with θ_div/10 (eq. 48), then θ_div/100 (eq. 50)…,
//! until a phase gains less than tol (eq. 49).

use super::contraction::{contract, TwoCubicSegment, ViaPlace};
use super::scaling::{scale_segment, CubicPiece};
use crate::error::Result;
use crate::report::SearchRecord;
use crate::spline::{clamped_cubic_spline, ClampedBoundary};

/// At most this many phases (θ_div/10^7 is far below any useful step).
pub const MAX_PHASES: usize = 8;
/// At most this many steps u per phase (the clamping to the bounds stops it much earlier).
pub const MAX_STEPS: usize = 400;

/// What the search of one joint needs.
#[derive(Debug, Clone)]
pub struct JointSearch<'a> {
    pub joint: usize,
    pub times: &'a [f64],
    /// The subdivided positions of §III.1 (the unsearched path).
    pub positions: &'a [f64],
    pub boundary: ClampedBoundary,
    pub velocity: f64,
    pub acceleration: f64,
    pub jerk: f64,
    /// Movable knots (ascending) and their [lower, upper] bounds: eq. 4 ∩ the corridor.
    pub movable: &'a [usize],
    pub bounds: &'a [[f64; 2]],
}

/// §III.1–III.3 for one joint's knot positions: fit, then scale and contract every segment.
pub fn build_segments(
    times: &[f64],
    positions: &[f64],
    boundary: &ClampedBoundary,
    velocity: f64,
    acceleration: f64,
    jerk: f64,
) -> Result<Vec<TwoCubicSegment>> {
    let s = clamped_cubic_spline(times, positions, boundary)?;
    let n = times.len() / 3;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let piece = |i: usize| CubicPiece {
            h: times[i + 1] - times[i],
            c: s.piece(i),
        };
        let (cubics, factor) = scale_segment(
            [piece(3 * k), piece(3 * k + 1)],
            velocity,
            acceleration,
            jerk,
        );
        let via = if k == 0 {
            ViaPlace::Start
        } else if k == n - 1 {
            ViaPlace::End
        } else {
            ViaPlace::Middle
        };
        out.push(contract(k, via, cubics, factor));
    }
    Ok(out)
}

/// The joint's time with eq. 29 quadratics: Σ windows + Σ |Δθ̇| / θ̈limit.
pub fn joint_time(segments: &[TwoCubicSegment], acceleration: f64) -> f64 {
    segments.iter().map(|s| s.duration()).sum::<f64>()
        + segments
            .windows(2)
            .map(|w| (w[1].start_velocity - w[0].end_velocity).abs() / acceleration)
            .sum::<f64>()
}

/// Result of the search for one joint.
#[derive(Debug, Clone)]
pub struct SearchOutcome {
    pub segments: Vec<TwoCubicSegment>,
    /// The accepted end point positions (same order as `movable`).
    #[cfg_attr(not(test), allow(dead_code))] // read by the tests
    pub end_points: Vec<f64>,
    pub phases: usize,
    pub searched_paths: usize,
    pub history: Vec<SearchRecord>,
}

/// Eqs. 42–45: the time a segment is worth, its two cubics plus the quadratic that leads into it
/// from the accepted previous segment. The paper's eq. 42 has no absolute value; an interval is a
/// magnitude (eq. 29), so we take |Δθ̇|.
fn t_value(prev: Option<&TwoCubicSegment>, seg: &TwoCubicSegment, acceleration: f64) -> f64 {
    seg.duration()
        + prev.map_or(0.0, |p| {
            (seg.start_velocity - p.end_velocity).abs() / acceleration
        })
}

/// The search of §III.6 for one joint, from the initial segments.
///
/// Acceptance. Eq. 44 only counts the quadratic before a segment, so accepting several segments of
/// one candidate at once could lengthen the quadratic after one of them by more than it gained. We
/// accept greedily, segment by segment in order, and keep an exchange only when the joint's total
/// (windows + eq. 29 quadratics) strictly drops: the search can never lengthen a joint's time.
/// Termination: each phase stops at the first u ≥ 2 that exchanges nothing (or at [`MAX_STEPS`]),
/// and there are at most [`MAX_PHASES`] phases.
pub fn search_joint(
    ctx: &JointSearch<'_>,
    initial: Vec<TwoCubicSegment>,
    theta_div: f64,
    tol: f64,
) -> Result<SearchOutcome> {
    let a_lim = ctx.acceleration;
    let mut accepted = initial;
    let mut end_points: Vec<f64> = ctx.movable.iter().map(|&k| ctx.positions[k]).collect();
    let mut total = joint_time(&accepted, a_lim);
    let mut phases = 0;
    let mut searched_paths = 0;
    let mut history = Vec::new();
    let mut trial_positions = ctx.positions.to_vec();
    let mut trial_ends = end_points.clone();
    let mut step = theta_div;
    'phases: for phase in 1..=MAX_PHASES {
        phases = phase;
        let before_phase = total;
        let base = end_points.clone();
        for u in 1..=MAX_STEPS {
            crate::interrupt::check()?;
            // every exchange keeps the accepted path valid: a time limit ends the search here
            if crate::interrupt::stop_at_deadline() {
                break 'phases;
            }
            let mut exchanged_at_u = 0;
            for sign in [1.0, -1.0] {
                let theta_add = sign * u as f64 * step;
                for (b, &k) in ctx.movable.iter().enumerate() {
                    let [lo, hi] = ctx.bounds[b];
                    trial_ends[b] = (base[b] + theta_add).clamp(lo, hi);
                    trial_positions[k] = trial_ends[b];
                }
                let candidate = build_segments(
                    ctx.times,
                    &trial_positions,
                    &ctx.boundary,
                    ctx.velocity,
                    ctx.acceleration,
                    ctx.jerk,
                )?;
                searched_paths += 1;
                let candidate_time = joint_time(&candidate, a_lim);
                let mut exchanged = 0;
                let n = accepted.len();
                for k in 0..n {
                    let cand = &candidate[k];
                    let prev = if k > 0 { Some(&accepted[k - 1]) } else { None };
                    // eq. 44 (eq. 45 for the first segment, whose t_value has no quadratic)
                    if t_value(prev, cand, a_lim) >= t_value(prev, &accepted[k], a_lim) {
                        continue;
                    }
                    // the change of the joint's total: window k and the quadratics on both sides
                    let old = &accepted[k];
                    let mut delta = cand.duration() - old.duration();
                    if let Some(p) = prev {
                        delta += ((cand.start_velocity - p.end_velocity).abs()
                            - (old.start_velocity - p.end_velocity).abs())
                            / a_lim;
                    }
                    if k + 1 < n {
                        let nx = &accepted[k + 1];
                        delta += ((nx.start_velocity - cand.end_velocity).abs()
                            - (nx.start_velocity - old.end_velocity).abs())
                            / a_lim;
                    }
                    if delta < -1e-12 * (1.0 + total) {
                        accepted[k] = cand.clone();
                        total += delta;
                        exchanged += 1;
                        // segment k owns end points 2k − 1 and 2k (`segment_of_end_point`):
                        // visit only those, so an exchange costs O(1), not O(n)
                        for b in (2 * k).saturating_sub(1)..(2 * k + 1).min(end_points.len()) {
                            if super::subdivide::segment_of_end_point(b) == k {
                                end_points[b] = trial_ends[b];
                            }
                        }
                    }
                }
                // recompute exactly, so rounding in the running sum cannot accumulate
                total = joint_time(&accepted, a_lim);
                exchanged_at_u += exchanged;
                history.push(SearchRecord {
                    joint: ctx.joint,
                    phase,
                    theta_add,
                    candidate_time,
                    accepted_time: total,
                    exchanged,
                });
            }
            if u >= 2 && exchanged_at_u == 0 {
                break;
            }
        }
        if before_phase - total < tol {
            break;
        }
        step /= 10.0; // eqs. 48, 50
    }
    Ok(SearchOutcome {
        segments: accepted,
        end_points,
        phases,
        searched_paths,
        history,
    })
}
