//! LP design: **the margin's sensitivities** from the LP duals (`docs/strict.md` §4b "Margin
//! instead of feasibility", and the split rules of "Adaptive grids").
//!
//! Envelope theorem: with the rows `A(τ) x ≤ b` and duals `z` at the optimum, the margin's
//! derivative in a piece duration is `∂μ/∂τ_m = −zᵀ (∂A/∂τ_m) x`, and `∂τ_m/∂h_i = f_m` for the
//! pieces of segment i. The duals of a piece's hull rows say whether the hull (not the limit
//! itself) binds there — a reason to split the piece.

use super::lp_formulation::{Entry, Layout, CONSTANT};

/// `∂μ/∂τ_m` for every piece: only the entries with a power of `τ` depend on it.
pub(super) fn tau_sensitivities(lay: &Layout, ent: &[Entry], x: &[f64], z: &[f64]) -> Vec<f64> {
    let mut dtau = vec![0.0; lay.n];
    for e in ent {
        if e.piece != CONSTANT && e.pow > 0 {
            let d = e.coef * e.pow as f64 * lay.taus[e.piece].powi(e.pow - 1);
            dtau[e.piece] -= z[e.row] * d * x[e.col];
        }
    }
    dtau
}

/// `dμ/dh_i` from the piece sensitivities (`τ_m = h_seg(m) · f_m`).
pub(super) fn duration_gradient(lay: &Layout, dtau: &[f64]) -> Vec<f64> {
    let mut grad = vec![0.0; lay.nseg];
    for (m, d) in dtau.iter().enumerate() {
        grad[lay.seg[m]] += d * lay.fracs[m];
    }
    grad
}

/// Per piece, the summed duals of its six velocity hull rows (0 without them). Rows 2–5 of the
/// six are the interior control points; the first pair is next to `v̂0`, the last next to `v̂1`,
/// and after the split all three pairs are interior.
pub(super) fn hull_duals(hull_rows: &[Option<usize>], z: &[f64]) -> Vec<f64> {
    hull_rows
        .iter()
        .map(|r0| r0.map_or(0.0, |r0| (r0..r0 + 6).map(|r| z[r]).sum()))
        .collect()
}

/// Per piece, the summed duals of the position hull's interior control points `c1`, `c2` (four
/// rows); zeros without a position range.
pub(super) fn position_duals(pos_rows: &[usize], n: usize, z: &[f64]) -> Vec<f64> {
    if pos_rows.is_empty() {
        vec![0.0; n]
    } else {
        pos_rows
            .iter()
            .map(|&r0| (r0..r0 + 4).map(|r| z[r]).sum())
            .collect()
    }
}
