//! Via points (paper §II, eq. 1): every joint passes θ_ij, i = 1..n, in order. On the
//! unconstrained path (§III.4.2) each joint does so on its own clock; on the constrained path
//! (§III.4.1) all joints pass via point i at one common instant.
//!
//! The trajectory's `via_times` are not trusted: the passages are found on the polynomials
//! themselves. q − θ is split into monotone sections (piece ends and roots of q̇), so each
//! section holds at most one crossing, bracketed and bisected to the last bit.

use super::{Collector, Context, Quantity, Violation};
use crate::numeric::quadratic_roots;
use crate::trajectory::{poly_eval, Piecewise};
use crate::units::PathMode;

/// Visit the monotone sections of q on [from, end] in time order, as (piece start, coefficients,
/// sa, sb) in the piece's local time; stop at the first `Some` that `visit` returns. With
/// `near = Some((θ, tol))`, pieces that cannot come within `tol` of θ are skipped unvisited:
/// |q(s) − c0| ≤ |c1| h + |c2| h² + |c3| h³ on the piece (a margin covers rounding).
fn sections<T>(
    p: &Piecewise,
    from: f64,
    near: Option<(f64, f64)>,
    mut visit: impl FnMut(f64, &[f64; 4], f64, f64) -> Option<T>,
) -> Option<T> {
    let k0 = p.piece_index(from);
    for k in k0..p.n_pieces() {
        let b0 = p.breaks()[k];
        let h = p.breaks()[k + 1] - b0;
        let c = &p.coeffs()[k];
        if let Some((target, tol)) = near {
            let reach = h * (c[1].abs() + h * (c[2].abs() + h * c[3].abs()));
            let margin = 1e-12 * (c[0].abs() + reach);
            if (c[0] - target).abs() > reach + tol + margin {
                continue;
            }
        }
        let s0 = if k == k0 {
            (from - b0).clamp(0.0, h)
        } else {
            0.0
        };
        // q̇ = c1 + 2 c2 s + 3 c3 s² changes sign only at its roots
        let mut cuts = [s0, f64::NAN, f64::NAN, h];
        let roots = quadratic_roots(3.0 * c[3], 2.0 * c[2], c[1]);
        for (slot, r) in cuts[1..3].iter_mut().zip(roots) {
            if r > s0 && r < h {
                *slot = r;
            }
        }
        if cuts[1] > cuts[2] {
            cuts.swap(1, 2);
        }
        let mut sa = s0;
        for &sb in cuts[1..].iter().filter(|s| !s.is_nan()) {
            if let Some(x) = visit(b0, c, sa, sb) {
                return Some(x);
            }
            sa = sb;
        }
    }
    None
}

/// The point of [a, b] next to where `inside` changes, on the side where it holds, given
/// `inside(a) == inside_at_a != inside(b)`. Bisection to adjacent floats: a bracketed solve that
/// cannot leave its bracket, whatever the cubic.
fn edge(a: f64, b: f64, inside_at_a: bool, inside: impl Fn(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (a, b);
    for _ in 0..1100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if inside(mid) == inside_at_a {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if inside_at_a {
        lo
    } else {
        hi
    }
}

/// The first instant t ≥ `from` at which joint `p` passes `target`: the first section whose start
/// is within `tol` of it, or the crossing inside the first section that straddles it.
fn first_passage(p: &Piecewise, target: f64, tol: f64, from: f64) -> Option<f64> {
    sections(p, from, Some((target, tol)), |b0, c, sa, sb| {
        let f = |s: f64| poly_eval(c, s, 0) - target;
        let (fa, fb) = (f(sa), f(sb));
        if fa.abs() <= tol {
            Some(b0 + sa)
        } else if (fa < 0.0) != (fb < 0.0) {
            Some(b0 + edge(sa, sb, fa < 0.0, |s| f(s) < 0.0))
        } else if fb.abs() <= tol {
            Some(b0 + sb)
        } else {
            None
        }
    })
}

/// Closest approach of joint `p` to `target` on [from, end]: on monotone sections |q − θ| is
/// smallest at a section end unless it crosses (then it is passed, not missed).
fn closest_approach(p: &Piecewise, target: f64, from: f64) -> f64 {
    let mut best = (f64::INFINITY, from);
    sections(p, from, None, |b0, c, sa, sb| {
        for s in [sa, sb] {
            let miss = (poly_eval(c, s, 0) - target).abs();
            if miss < best.0 {
                best = (miss, b0 + s);
            }
        }
        None::<()>
    });
    best.1
}

/// The instants of [from, end] at which |q − target| ≤ tol, as closed intervals in time order
/// (touching ones merged). On a monotone section the set is one interval, found by bisecting its
/// edges.
fn bands(p: &Piecewise, target: f64, tol: f64, from: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    sections(p, from, Some((target, tol)), |b0, c, sa, sb| {
        let f = |s: f64| poly_eval(c, s, 0) - target;
        let inside = |s: f64| f(s).abs() <= tol;
        let (fa, fb) = (f(sa), f(sb));
        let (ia, ib) = (fa.abs() <= tol, fb.abs() <= tol);
        let band = if ia && ib {
            Some((sa, sb))
        } else if ia {
            Some((sa, edge(sa, sb, true, inside)))
        } else if ib {
            Some((edge(sa, sb, false, inside), sb))
        } else if (fa < 0.0) != (fb < 0.0) {
            // jumps over the whole band inside the section: split at the crossing
            let r = edge(sa, sb, fa < 0.0, |s| f(s) < 0.0);
            if inside(r) {
                Some((edge(sa, r, false, inside), edge(r, sb, true, inside)))
            } else {
                None
            }
        } else {
            None
        };
        if let Some((ea, eb)) = band {
            let (ta, tb) = (b0 + ea, b0 + eb);
            match out.last_mut() {
                Some(last) if last.1 >= ta => last.1 = last.1.max(tb),
                _ => out.push((ta, tb)),
            }
        }
        None::<()>
    });
    out
}

/// The earliest interval of instants ≥ `from` inside one band of every joint (a sweep over
/// sorted bands).
fn earliest_common(bands: &[Vec<(f64, f64)>], from: f64) -> Option<(f64, f64)> {
    let mut t = from;
    let mut next = vec![0usize; bands.len()];
    loop {
        let mut moved = false;
        let mut end = f64::INFINITY;
        for (b, k) in bands.iter().zip(next.iter_mut()) {
            while *k < b.len() && b[*k].1 < t {
                *k += 1;
            }
            let (start, stop) = *b.get(*k)?;
            if start > t {
                t = start;
                moved = true;
            }
            end = end.min(stop);
        }
        if !moved {
            return Some((t, end));
        }
    }
}

/// Check one claimed passage: joint j at angle `q` (trajectory unit) at `time` for via point i.
/// The via value counts as met within `rtol` of the joint's range, plus the distance the joint
/// covers within the time axis' resolution at that instant: passed at speed `v` at `t`, the
/// instant of the passage, and with it the angle there, is known only to `v` times a few ulps of
/// `t` (a joint at 10⁸ °/s at t = 10⁴ s).
fn record(ctx: &Context, col: &mut Collector, j: usize, i: usize, time: f64, q: f64) {
    let miss = (q - ctx.via[i][j]).abs();
    let ratio = miss / ctx.range_scale[j];
    let speed = ctx.traj.joint(j).eval(time, 1).abs();
    let tol = ctx.angle_tol(j) + speed * super::limits::time_resolution(time);
    if miss > tol || miss.is_nan() {
        let limit = ctx.task.spec().via_points[i][j];
        let mut v = Violation::new(j, Quantity::ViaPoint, time, q * ctx.to_task, limit);
        v.via_point = Some(i);
        col.violate(i, ratio, v);
    } else {
        col.ratio(Quantity::ViaPoint, j, time, ratio);
    }
}

/// Among `candidates`, the instant at which most joints sit on via point i (ties: the earliest).
fn best_instant(ctx: &Context, i: usize, candidates: &[f64]) -> f64 {
    let on = |t: f64| {
        (0..ctx.n_joints)
            .filter(|&j| (ctx.traj.joint(j).eval(t, 0) - ctx.via[i][j]).abs() <= ctx.angle_tol(j))
            .count()
    };
    let mut best = (0usize, f64::INFINITY);
    for &t in candidates {
        let n = on(t);
        if n > best.0 || (n == best.0 && t < best.1) {
            best = (n, t);
        }
    }
    best.1
}

/// Eq. 1 on the path: the first and last via points at t = 0 and t = duration, the others
/// passed in order (unconstrained) or together (constrained); then the trajectory's own
/// `via_times`, if any, must name instants at which each joint is on its via value. Returns the
/// passages found, `[i][j]`.
pub(super) fn check_via_points(ctx: &Context, col: &mut Collector) -> Vec<Vec<f64>> {
    col.checked(Quantity::ViaPoint);
    let (n_via, n_joints) = (ctx.via.len(), ctx.n_joints);
    let mut passages = vec![vec![0.0; n_joints]; n_via];
    for (j, p) in ctx.traj.joints().iter().enumerate() {
        record(ctx, col, j, 0, 0.0, p.eval(0.0, 0));
        let last = p.n_pieces() - 1;
        let h = p.breaks()[last + 1] - p.breaks()[last];
        let q_end = poly_eval(&p.coeffs()[last], h, 0);
        record(ctx, col, j, n_via - 1, p.end(), q_end);
        passages[n_via - 1][j] = p.end();
    }
    match ctx.opts.path {
        PathMode::Unconstrained => {
            for (j, p) in ctx.traj.joints().iter().enumerate() {
                let mut from = 0.0;
                for i in 1..n_via - 1 {
                    let target = ctx.via[i][j];
                    // a missed via point: report the closest approach and go on from there, so
                    // the next via point is judged on the path the planner meant
                    let t = first_passage(p, target, ctx.angle_tol(j), from)
                        .unwrap_or_else(|| closest_approach(p, target, from));
                    record(ctx, col, j, i, t, p.eval(t, 0));
                    passages[i][j] = t;
                    from = t;
                }
            }
        }
        PathMode::Constrained => {
            let rows = ctx.traj.via_times();
            let slack = ctx.opts.rtol * ctx.traj.duration().max(1.0);
            let mut from = 0.0f64;
            for i in 1..n_via - 1 {
                let given: Vec<f64> = rows
                    .get(i)
                    .map(|r| r.iter().copied().filter(|&t| t >= from - slack).collect())
                    .unwrap_or_default();
                let common = if !given.is_empty() {
                    Some(best_instant(ctx, i, &given))
                } else {
                    let bands: Vec<_> = (0..n_joints)
                        .map(|j| bands(ctx.traj.joint(j), ctx.via[i][j], ctx.angle_tol(j), from))
                        .collect();
                    // the middle of a band, not its edge, where a joint sits on its value only up to
                    // the rounding of the bisection: the crossing itself, or the middle of a stop
                    let middle = |(a, b): (f64, f64)| 0.5 * (a + b);
                    earliest_common(&bands, from).map(middle).or_else(|| {
                        // no common instant: blame the joints off it where most joints agree
                        let mids: Vec<f64> = bands.iter().flatten().copied().map(middle).collect();
                        (!mids.is_empty()).then(|| best_instant(ctx, i, &mids))
                    })
                };
                match common {
                    Some(t) => {
                        for j in 0..n_joints {
                            record(ctx, col, j, i, t, ctx.traj.joint(j).eval(t, 0));
                            passages[i][j] = t;
                        }
                        from = from.max(t);
                    }
                    None => {
                        // no joint ever reaches its value again: each misses on its own
                        for (j, p) in ctx.traj.joints().iter().enumerate() {
                            let t = closest_approach(p, ctx.via[i][j], from);
                            record(ctx, col, j, i, t, p.eval(t, 0));
                            passages[i][j] = t;
                        }
                    }
                }
            }
        }
    }
    // What the trajectory claims about itself must hold too (users read `via_times`).
    for (i, row) in ctx.traj.via_times().iter().enumerate() {
        for (j, &t) in row.iter().enumerate() {
            if !col.has(j, Quantity::ViaPoint, i) {
                record(ctx, col, j, i, t, ctx.traj.joint(j).eval(t, 0));
            }
        }
    }
    passages
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piecewise(breaks: &[f64], coeffs: &[[f64; 4]]) -> Piecewise {
        Piecewise::new(breaks.to_vec(), coeffs.to_vec()).unwrap()
    }

    #[test]
    fn sections_are_monotone_and_cover_the_span() {
        // q = s³ − 3 s on [0, 3] (q̇ = 0 at s = 1) then a quadratic with its vertex inside
        let p = piecewise(
            &[0.0, 3.0, 5.0],
            &[[0.0, -3.0, 0.0, 1.0], [18.0, 0.0, -1.0, 0.0]],
        );
        let mut spans = Vec::new();
        sections(&p, 0.5, None, |b0, c, sa, sb| {
            let (qa, qb) = (poly_eval(c, sa, 0), poly_eval(c, sb, 0));
            for m in 1..50 {
                let s = sa + (sb - sa) * m as f64 / 50.0;
                let q = poly_eval(c, s, 0);
                assert!((q - qa) * (qb - qa) >= -1e-12 && (q - qb) * (qa - qb) >= -1e-12);
            }
            spans.push((b0 + sa, b0 + sb));
            None::<()>
        });
        assert_eq!(spans.first().unwrap().0, 0.5);
        assert!((spans[0].1 - 1.0).abs() < 1e-15);
        assert_eq!(spans.last().unwrap().1, 5.0);
        for w in spans.windows(2) {
            assert_eq!(w[0].1, w[1].0);
        }
    }

    #[test]
    fn first_passage_finds_crossings_and_touches() {
        // q = s³ − 3 s: −2 at s = 1 (a touch of −2), back to 0 at √3
        let p = piecewise(&[0.0, 3.0], &[[0.0, -3.0, 0.0, 1.0]]);
        let t = first_passage(&p, -2.0, 1e-12, 0.0).unwrap();
        assert!((t - 1.0).abs() < 1e-5, "touch at {t}");
        let t = first_passage(&p, 0.0, 1e-12, 0.5).unwrap();
        assert!((t - 3f64.sqrt()).abs() < 1e-14);
        assert!(first_passage(&p, -2.5, 1e-12, 0.0).is_none());
        assert!((closest_approach(&p, -2.5, 0.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bands_and_their_intersection() {
        let a = piecewise(&[0.0, 2.0], &[[0.0, 1.0, 0.0, 0.0]]); // q = t
        let b = piecewise(&[0.0, 2.0], &[[0.0, 0.0, 1.0, 0.0]]); // q = t²
        let ba = bands(&a, 1.0, 1e-3, 0.0);
        let bb = bands(&b, 1.0, 1e-3, 0.0);
        assert_eq!(ba.len(), 1);
        assert!((ba[0].0 - 0.999).abs() < 1e-12 && (ba[0].1 - 1.001).abs() < 1e-12);
        assert!((bb[0].0 - 0.999f64.sqrt()).abs() < 1e-12);
        let (t0, t1) = earliest_common(&[ba.clone(), bb.clone()], 0.0).unwrap();
        assert!((t0 - 0.999f64.sqrt()).abs() < 1e-12 && (t1 - 1.001f64.sqrt()).abs() < 1e-12);
        assert!(earliest_common(&[ba, bands(&b, 3.0, 1e-3, 0.0)], 0.0).is_none());
    }
}
