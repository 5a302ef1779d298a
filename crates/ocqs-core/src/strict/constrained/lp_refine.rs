//! LP design: **adaptive grid refinement** (`docs/strict.md` §4b "Adaptive grids"): split the
//! sub-pieces of the nearly binding joints where a bang-bang jerk switch lies inside a piece or
//! a hull row (not the limit) binds, so the jerk can switch off the uniform grid.

use super::lp_formulation::{Grid, JointEval};
use crate::numeric::tolerance::ROUNDING_RTOL;

/// A piece matters to a joint's margin when `|∂μ/∂τ|·τ` (the margin's change per relative change
/// of the piece) or the dual of one of its velocity hull rows exceeds this. The duals of the
/// margin rows sum to one (stationarity in μ), and a binding joint's `Σ τ ∂μ/∂τ` is of order
/// three (the jerk margin scales like `1 − c⁻³`), so this is small but far above the
/// interior-point noise of inactive rows.
const SENS_MIN: f64 = 1e-4;

/// Rounds of adaptive splits after the uniform levels.
pub(super) const REFINE_ROUNDS: usize = 4;

/// Split the sub-pieces that restrict a joint: one round of adaptive refinement.
///
/// Only joints whose margin is nearly binding (`μ < 0.02`) are refined, and in them only pieces
/// whose duration matters (`|∂μ/∂τ|·τ` at least 1e-3 of the joint's largest). Such a piece is
/// split when
/// - its jerk is not saturated (`|u| < (1 − μ)J`) and it is not part of a zero-jerk plateau
///   (a velocity or acceleration arc: the jerk and a neighbour's both ≈ 0): the bang-bang
///   switch lies inside it; the split is placed where a switch from the left neighbour's jerk
///   to the right one's gives the same acceleration change (`θ = (u − u_R)/(u_L − u_R)`,
///   clamped to [0.2, 0.8]), else at the middle;
/// - or a velocity hull row binds (dual > 0) with a nonzero acceleration at a knot: the hull
///   over-estimates the velocity peak inside the piece, and halving tightens it fourfold.
///
/// A split keeps every old knot, so the new family contains the old one: the durations stay
/// feasible and the total cannot rise. Returns the new grids and the number of splits.
pub(super) fn refine_grids(grids: &[Grid], ev: &[JointEval]) -> (Vec<Grid>, usize) {
    let mut out = Vec::with_capacity(grids.len());
    let mut splits = 0;
    for (g, e) in grids.iter().zip(ev) {
        if e.mu >= 0.02 || e.jerk.is_empty() {
            out.push(g.clone());
            continue;
        }
        let lim = 1.0 - e.mu;
        let sens = &e.sens;
        let u = &e.jerk;
        let n = u.len();
        let mut ng = Vec::with_capacity(g.len());
        let mut m = 0;
        for gi in g {
            let mut row = Vec::with_capacity(2 * gi.len());
            for &f in gi {
                let um = u[m];
                let ul = if m > 0 { u[m - 1] } else { um };
                let ur = if m + 1 < n { u[m + 1] } else { um };
                let eps = 1e-3;
                let active = sens[m] > SENS_MIN;
                let plateau = um.abs() < eps && (ul.abs() < eps || ur.abs() < eps);
                let unsat = um.abs() < lim * (1.0 - eps) && !plateau;
                let hull =
                    e.hull_dual[m] > SENS_MIN && (e.acc[m].abs() > eps || e.acc[m + 1].abs() > eps);
                let pos = e.pos_dual[m] > SENS_MIN;
                if (active && (unsat || hull)) || pos {
                    let theta = if unsat && (ul - ur).abs() > eps {
                        ((um - ur) / (ul - ur)).clamp(0.2, 0.8)
                    } else {
                        0.5
                    };
                    row.push(f * theta);
                    row.push(f * (1.0 - theta));
                    splits += 1;
                } else {
                    row.push(f);
                }
                m += 1;
            }
            ng.push(row);
        }
        out.push(ng);
    }
    (out, splits)
}

/// Hull flags of a finer grid `new` (containing `old`): every new piece inherits the flag of the
/// old piece it lies in, so a piece that needed hull rows keeps them after a split.
pub(super) fn inherit_flags(old: &Grid, new: &Grid, flags: &[bool]) -> Vec<bool> {
    let mut out = Vec::new();
    let mut m_old = 0;
    for (go, gn) in old.iter().zip(new) {
        let (mut end_old, mut pos) = (0.0, 0.0);
        let mut k = 0;
        for &f in gn {
            // advance to the old piece containing the middle of this new piece
            let mid = pos + 0.5 * f;
            while k < go.len() && end_old + go[k] <= mid {
                end_old += go[k];
                k += 1;
            }
            out.push(flags[m_old + k.min(go.len() - 1)]);
            pos += f;
        }
        m_old += go.len();
    }
    out
}

/// Narrowest piece that [`grid_with_breaks`] keeps, in rounding tolerances of its instant
/// (`ROUNDING_RTOL · max(|t|, 1)`): `polish::exact_continuity` finds a via instant's break within
/// one of them, so a break closer than that to a via instant would be taken for it, and a sliver
/// that thin adds an LP column that can do nothing.
const MIN_GAP: f64 = 4.0;

/// `grid` refined at the breaks of `joint` (a plan's pieces of one joint through the same via
/// instants `t_via`): every old break kept, every break of the plan inside a segment added. So
/// the new family contains the old one and the plan's own motion, played at other segment
/// durations, whose breaks sit at the same fractions of each segment.
pub(super) fn grid_with_breaks(grid: &Grid, joint: &[f64], t_via: &[f64]) -> Grid {
    grid.iter()
        .enumerate()
        .map(|(s, g)| {
            let (t0, t1) = (t_via[s], t_via[s + 1]);
            let mut at: Vec<f64> = g
                .iter()
                .scan(0.0, |f, w| {
                    *f += w;
                    Some(*f)
                })
                .collect();
            at.pop(); // the segment's end, 1
            at.extend(
                joint
                    .iter()
                    .filter(|&&b| b > t0 && b < t1)
                    .map(|&b| (b - t0) / (t1 - t0)),
            );
            let min = MIN_GAP * ROUNDING_RTOL * t1.abs().max(1.0) / (t1 - t0);
            widths_at(at, min)
        })
        .collect()
}

/// The piece widths of a segment cut at the fractions `at` (any order, inside (0, 1)), cuts
/// closer than `min` to the previous one or to the end merged.
fn widths_at(mut at: Vec<f64>, min: f64) -> Vec<f64> {
    at.sort_by(f64::total_cmp);
    let mut widths = Vec::with_capacity(at.len() + 1);
    let mut last = 0.0;
    for f in at {
        if f - last >= min && 1.0 - f >= min {
            widths.push(f - last);
            last = f;
        }
    }
    widths.push(1.0 - last);
    widths
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cumulative cuts of a segment's widths.
    fn cuts(widths: &[f64]) -> Vec<f64> {
        widths
            .iter()
            .scan(0.0, |f, w| {
                *f += w;
                Some(*f)
            })
            .collect()
    }

    #[test]
    fn a_grid_with_a_plans_breaks_keeps_both_and_drops_slivers() {
        let grid: Grid = vec![vec![0.5, 0.5], vec![1.0]];
        let t_via = [0.0, 2.0, 6.0];
        // a break at 1.0 is the old cut; 1e-12 s after 0.5 and 6 - 1e-12 are slivers; 2.0 is a
        // via instant
        let plan = [0.0, 0.5, 0.5 + 1e-12, 1.0, 1.5, 2.0, 3.0, 6.0 - 1e-12, 6.0];
        let out = grid_with_breaks(&grid, &plan, &t_via);
        for w in &out {
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15, "{w:?}");
            assert!(w.iter().all(|&x| x > 1e-9), "{w:?}");
        }
        let first = cuts(&out[0]);
        let want = [0.25, 0.5, 0.75, 1.0];
        assert_eq!(first.len(), want.len(), "{first:?}");
        for (c, w) in first.iter().zip(want) {
            assert!((c - w).abs() < 1e-12, "{first:?}");
        }
        assert_eq!(out[1].len(), 2, "{:?}", out[1]);
        assert!((out[1][0] - 0.25).abs() < 1e-15, "{:?}", out[1]);
    }
}
