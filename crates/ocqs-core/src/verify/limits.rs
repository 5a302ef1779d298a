//! Kinematic limits (paper §II, eqs. 4–7) in closed form per piece, continuity at the breaks, and
//! the boundary values at both ends.

use super::{Collector, Context, Quantity, Violation};
use crate::trajectory::poly_eval;

/// Eqs. 5–7: |θ̇| ≤ θ̇limit, |θ̈| ≤ θ̈limit, |θ⃛| ≤ θ⃛limit (or `lower ≤ x ≤ upper` for a range:
/// the piece's maximum against `upper`, its minimum against `lower`), and eq. 4: θlimit⁻ ≤ θ ≤ θlimit⁺,
/// everywhere, not only at the knots t_i the paper writes them at: the extremum of each
/// derivative on each piece is exact (`Piecewise::extremum`: piece ends and roots of the next
/// derivative), so nothing between samples can hide.
pub(super) fn check_limits(ctx: &Context, col: &mut Collector) {
    for q in [Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk] {
        col.checked(q);
    }
    if ctx.position.is_some() {
        col.checked(Quantity::Position);
    }
    let spec = &ctx.task.spec().limits;
    for (j, p) in ctx.traj.joints().iter().enumerate() {
        // the joint's worst (ratio, time) per order, handed to the collector once per joint
        let mut best = [(0.0f64, 0.0f64); 4];
        let mut note = |order: usize, ratio: f64, time: f64| {
            let ratio = super::sane(ratio);
            if ratio > best[order].0 {
                best[order] = (ratio, time);
            }
        };
        for k in 0..p.n_pieces() {
            for order in 1..=3 {
                let q = Quantity::of_order(order).unwrap_or(Quantity::Jerk);
                let e = p.extremum(k, order);
                // value / bound on its side: the maximum against the upper end, the minimum
                // against the lower (|value| / limit for a symmetric range)
                let [lo, hi] = ctx.range(order, j);
                let (up, down) = (e.max / hi, e.min / lo);
                let (ratio, value, time) = if up >= down || down.is_nan() {
                    (up, e.max, e.t_max)
                } else {
                    (down, e.min, e.t_min)
                };
                col.pace_ratio(q, j, time, super::sane(ratio));
                if ctx.over_limit(ratio, j, order) {
                    let limit = ctx.reported_limit(order, j, value);
                    let v = Violation::new(j, q, time, value * ctx.to_task, limit);
                    col.violate(k, ratio, v);
                } else {
                    note(order, ratio, time);
                }
            }
            if let (Some(range), Some(given)) = (&ctx.position, &spec.position) {
                let [lo, hi] = range[j];
                // the range as a ball: centre c, radius r, so that ratio 1 is on either bound
                let (c, r) = (0.5 * (lo + hi), 0.5 * (hi - lo));
                let e = p.extremum(k, 0);
                let bounds = [
                    (e.min, e.t_min, given[j][0], true),
                    (e.max, e.t_max, given[j][1], false),
                ];
                for (value, time, limit, lower) in bounds {
                    let ratio = (value - c).abs() / r;
                    // the minimum can only cross the lower bound, the maximum the upper one
                    let beyond = if lower { value < c } else { value > c };
                    if beyond && ctx.over(ratio) {
                        let v =
                            Violation::new(j, Quantity::Position, time, value * ctx.to_task, limit);
                        col.violate(k, ratio, v);
                    } else {
                        note(0, ratio, time);
                    }
                }
            }
        }
        for (order, &(ratio, time)) in best.iter().enumerate() {
            if order > 0 || ctx.position.is_some() {
                let q = Quantity::of_order(order).unwrap_or(Quantity::Jerk);
                col.ratio(q, j, time, ratio);
            }
        }
    }
}

/// Floating-point resolution of an instant `t`, seconds: a few ulps of it (and of the piece's
/// length, for pieces that start at 0).
pub(super) fn time_resolution(t: f64) -> f64 {
    TIME_ULPS * f64::EPSILON * t.abs()
}

/// Ulps of the time axis within which a step of derivative d is indistinguishable from a ramp at
/// the limit of derivative d + 1 (see [`check_continuity`]).
const TIME_ULPS: f64 = 4.0;

/// The step of derivative `order` that the limit of derivative `order + 1` covers within the
/// time resolution at `t`: a jump smaller than this is a ramp shorter than the instant can be
/// told apart from its neighbours in floating point (a jerk limit of 10⁸ ramps 2 rad/s² in
/// 2·10⁻⁸ s, and at t = 2 s one ulp of time is 4.4·10⁻¹⁶ s). Nothing for a position step.
fn resolvable_step(ctx: &Context, order: usize, j: usize, t: f64) -> f64 {
    if order == 0 {
        return 0.0;
    }
    ctx.limit(order + 1, j) * time_resolution(t)
}

/// The rounding error bound of [`poly_eval`] of derivative `order` at `s`: Horner's scheme on a
/// cubic errs by at most a few rounding units of the sum of its terms' magnitudes, not of its
/// result — a long cruise from far away (c0 ≈ −c1·s, both huge) ends near 0 known only to ulps
/// of its terms.
fn horner_rounding(c: &[f64; 4], s: f64, order: usize) -> f64 {
    let s = s.abs();
    let terms = match order {
        0 => c[0].abs() + s * (c[1].abs() + s * (c[2].abs() + s * c[3].abs())),
        1 => c[1].abs() + s * (2.0 * c[2].abs() + s * 3.0 * c[3].abs()),
        2 => 2.0 * c[2].abs() + 6.0 * c[3].abs() * s,
        _ => 6.0 * c[3].abs(),
    };
    HORNER_ULPS * f64::EPSILON * terms
}

/// Rounding units of the terms' magnitude that bound Horner's error on a cubic (γ₆ = 6ε/(1−6ε),
/// rounded up).
const HORNER_ULPS: f64 = 8.0;

/// Continuity of θ, θ̇ and θ̈ at every interior break of every joint: a step in derivative d is
/// an infinite derivative d + 1 (an acceleration jump is a jerk violation of value inf). The
/// tolerance is `rtol` relative to the larger of the quantity's scale (limit, or the joint's
/// range for θ) and the values themselves, which covers the rounding of `c0 + c1 h + c2 h² +
/// c3 h³` at the left end of a piece, plus for θ̇ and θ̈ the step that the next derivative's
/// limit covers within the time axis' resolution at the break ([`resolvable_step`]): with limits
/// many orders of magnitude apart (jerk 10⁸ against acceleration 2), the pieces' rounding
/// otherwise reads as an infinite jerk.
pub(super) fn check_continuity(ctx: &Context, col: &mut Collector) {
    for (j, p) in ctx.traj.joints().iter().enumerate() {
        let (b, c) = (p.breaks(), p.coeffs());
        for k in 1..p.n_pieces() {
            let h = b[k] - b[k - 1];
            for order in 0..=2 {
                let left = poly_eval(&c[k - 1], h, order);
                let right = poly_eval(&c[k], 0.0, order);
                let scale = if order == 0 {
                    ctx.range_scale[j]
                } else {
                    ctx.limit(order, j)
                };
                let tol = ctx.opts.rtol * scale.max(left.abs()).max(right.abs())
                    + resolvable_step(ctx, order, j, b[k])
                    + horner_rounding(&c[k - 1], h, order);
                if (right - left).abs() > tol || !(right - left).is_finite() {
                    let q = Quantity::of_order(order + 1).unwrap_or(Quantity::Jerk);
                    let limit = ctx.reported_limit(order + 1, j, right - left);
                    let mut v = Violation::new(j, q, b[k], f64::INFINITY, limit);
                    v.of = Quantity::of_order(order);
                    v.jump = Some((right - left) * ctx.to_task);
                    col.violate(k, f64::INFINITY, v);
                }
            }
        }
    }
}

/// θ̇ and θ̈ at t = 0 and t = duration equal the task's start and end values (Appendix A presets
/// them; zero by default). Tolerance `rtol` relative to the velocity or acceleration limit, plus
/// at the end the step the next derivative's limit covers within the time resolution of the
/// duration (as for continuity); the ratio recorded is |error| / limit.
pub(super) fn check_boundary(ctx: &Context, col: &mut Collector) {
    col.checked(Quantity::Boundary);
    let spec = &ctx.task.spec().boundary;
    let given = |v: &Option<Vec<f64>>, j: usize| v.as_ref().map_or(0.0, |v| v[j]);
    for (j, p) in ctx.traj.joints().iter().enumerate() {
        let (b, c) = (p.breaks(), p.coeffs());
        let last = p.n_pieces() - 1;
        let h = b[last + 1] - b[last];
        let ends = [
            (0, b[0], &c[0], 0.0, 1, &spec.start_velocity),
            (1, b[0], &c[0], 0.0, 2, &spec.start_acceleration),
            (2, p.end(), &c[last], h, 1, &spec.end_velocity),
            (3, p.end(), &c[last], h, 2, &spec.end_acceleration),
        ];
        for (index, time, coeffs, s, order, wanted) in ends {
            let value = poly_eval(coeffs, s, order);
            let required = given(wanted, j);
            // the user's number in the trajectory's unit (`to_task` is exactly 1 when they agree)
            let error = (value - required / ctx.to_task).abs();
            let ratio = error / ctx.limit(order, j);
            let allowed =
                ctx.opts.rtol + resolvable_step(ctx, order, j, time) / ctx.limit(order, j);
            if ratio > allowed || ratio.is_nan() {
                let mut v =
                    Violation::new(j, Quantity::Boundary, time, value * ctx.to_task, required);
                v.of = Quantity::of_order(order);
                col.violate(index, ratio, v);
            } else {
                col.ratio(Quantity::Boundary, j, time, ratio);
            }
        }
    }
}
