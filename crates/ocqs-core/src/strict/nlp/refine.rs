//! Between solves: the rows a solution still needs, and a grid that follows its switches.
//!
//! - **Lazy hull rows.** A piece without velocity (position) hull rows is constrained only at
//!   its knots; its exact interior extremum is checked on the solution, and a piece over the
//!   limit gets the hull rows and the problem is solved again (the rows are sufficient, so the
//!   result is then feasible everywhere).
//! - **Splits at switches.** In a block that binds its segment's duration, a piece whose jerk is
//!   neither saturated nor zero between zero-jerk neighbours holds a bang-bang switch. A switch
//!   from the left neighbour's jerk `u_L` to the right one's `u_R` with the piece's change of
//!   acceleration lies at `θ = (u − u_R)/(u_L − u_R)` of it; the piece is cut in three around
//!   that estimate, `[0, θ − w]`, `[θ − w, θ + w]`, `[θ + w, 1]`, so that the next solve can put
//!   the switch into a piece a fifth of the size while both sides saturate (the switch's
//!   position converges geometrically, round by round). A piece whose velocity hull binds away
//!   from zero acceleration is halved (the hull over-estimates its peak).
//!
//! A split keeps the previous solution in the new family, so a round can only lower the time;
//! the previous solution is carried over as the next solve's warm start ([`warm_iterate`]).
//! (Merging neighbouring pieces of equal saturated jerk was tried to keep the grids small: the
//! next solves converged worse — 16.078 s instead of 16.064 s after one PUMA round — and
//! slower; not kept.)

use super::ipm::{Iterate, Layout};
use super::problem::{Block, Grids, HullSets, Problem};
use super::transcription::{Hulls, RowKind};
use crate::strict::constrained::TIGHTEN;

/// A block binds its segment when its share of the duration's stationarity,
/// `|∂(Lagrangian of the block)/∂ĥ|`, exceeds this (the shares of a segment sum to one).
const BINDING: f64 = 1e-3;
/// Relative slack below the jerk limit under which a jerk counts as unsaturated, and the
/// size of a normalised jerk or acceleration that counts as zero.
const EPS: f64 = 1e-3;
/// A row multiplier above this marks its row as active.
const ROW_ACTIVE: f64 = 1e-4;
/// Half-width of the middle piece of a split at a switch, as a fraction of the split piece.
const SWITCH_HALF_WIDTH: f64 = 0.2;
/// Smallest outer part of a split at a switch (fraction of the piece).
const SWITCH_MARGIN: f64 = 0.02;

/// The next grids and hull rows, and for every piece of the new grids the range of old pieces
/// it covers (a piece of a split covers its old piece).
pub(super) struct Refined {
    pub grids: Grids,
    pub hulls: HullSets,
    pub spans: Vec<Vec<(usize, usize)>>,
    pub splits: usize,
    pub new_hulls: usize,
}

/// The interior stationary value of the velocity `v(s) = v0 + a0 s + u s²/2` on `(0, τ)`, if any.
fn interior_velocity(v0: f64, a0: f64, u: f64, tau: f64) -> Option<f64> {
    let s = -a0 / u;
    (u != 0.0 && s > 0.0 && s < tau).then(|| v0 + a0 * s + 0.5 * u * s * s)
}

/// Whether the cubic `p0 + v0 s + a0 s²/2 + u s³/6` (joint units, `s` in seconds) leaves
/// `[lo, hi]` at a stationary point inside `(0, τ)`.
fn piece_leaves(p0: f64, v0: f64, a0: f64, u: f64, tau: f64, b: [f64; 2]) -> bool {
    let mut roots = [f64::NAN; 2];
    if u != 0.0 {
        let disc = a0 * a0 - 2.0 * u * v0;
        if disc >= 0.0 {
            let r = disc.sqrt();
            roots = [(-a0 + r) / u, (-a0 - r) / u];
        }
    } else if a0 != 0.0 {
        roots[0] = -v0 / a0;
    }
    roots.iter().any(|&s| {
        s > 0.0 && s < tau && {
            let x = p0 + v0 * s + a0 * s * s / 2.0 + u * s * s * s / 6.0;
            x < b[0] || x > b[1]
        }
    })
}

/// The per-piece facts of one block's solution that the refinement reads.
struct PieceFacts {
    /// normalised jerks
    u: Vec<f64>,
    /// normalised acceleration at every knot
    acc: Vec<f64>,
    /// the pieces that need hull rows now (the old flags plus new violations)
    hulls: Hulls,
    /// summed |multipliers| of each piece's velocity hull rows
    hull_dual: Vec<f64>,
}

/// Read block `bi`'s solution: jerks, knot accelerations, hull violations between knots.
fn facts(p: &Problem, lay: &Layout, it: &Iterate, bi: usize, new_hulls: &mut usize) -> PieceFacts {
    let b = &p.blocks[bi];
    let k = b.k();
    let sc = &p.scales[b.joint];
    let tau_unit = it.x[lay.h + b.seg] * p.time;
    let u: Vec<f64> = (0..k).map(|m| it.x[lay.u + b.u_off + m]).collect();
    let z = lay.z + p.z_index(b.seg, b.joint);
    let (mut q, mut v, mut a) = (p.via[b.seg][b.joint], it.x[z] * sc.v, it.x[z + 1] * sc.a);
    let (vlo, vhi) = (sc.v_box[0] * sc.v, sc.v_box[1] * sc.v);
    let pbox = sc
        .p_box
        .map(|pb| [pb[0] * sc.p + sc.p_ref, pb[1] * sc.p + sc.p_ref]);
    let mut acc = Vec::with_capacity(k + 1);
    let mut hulls = b.hulls.clone();
    let (mut over_v, mut over_p) = (false, false);
    for m in 0..k {
        acc.push(a / sc.a);
        let (uj, tau) = (u[m] * sc.j, tau_unit * b.frac[m]);
        if let Some(peak) = interior_velocity(v, a, uj, tau) {
            over_v |= !hulls.velocity[m] && (peak > vhi || peak < vlo);
        }
        if let Some(pb) = pbox {
            over_p |= !hulls.position[m] && piece_leaves(q, v, a, uj, tau, pb);
        }
        q += v * tau + a * tau * tau / 2.0 + uj * tau.powi(3) / 6.0;
        v += a * tau + 0.5 * uj * tau * tau;
        a += uj * tau;
    }
    acc.push(a / sc.a);
    // a block that leaves a limit between two knots gets the hull rows on all its pieces: its
    // neighbouring pieces come near the same limit, and each later addition costs a solve
    for (over, flags) in [(over_v, &mut hulls.velocity), (over_p, &mut hulls.position)] {
        if over {
            *new_hulls += flags.iter().filter(|f| !**f).count();
            flags.iter_mut().for_each(|f| *f = true);
        }
    }
    let mut hull_dual = vec![0.0; k];
    for (r, kind) in b.rows.kinds.iter().enumerate() {
        let y = it.yd[b.row_off + r].abs();
        if let RowKind::VelHull(m) = *kind {
            hull_dual[m] += y;
        }
    }
    PieceFacts {
        u,
        acc,
        hulls,
        hull_dual,
    }
}

/// How an old piece goes into the new grid: as it is, or cut into parts (fractions of the
/// piece, summing to one).
fn fate(m: usize, f: &PieceFacts, split: bool) -> Option<Vec<f64>> {
    let u = &f.u;
    let k = u.len();
    let lim = 1.0 - TIGHTEN;
    let (ul, ur) = (u[m.saturating_sub(1)], u[(m + 1).min(k - 1)]);
    let plateau = u[m].abs() < EPS && (ul.abs() < EPS || ur.abs() < EPS);
    let switch = u[m].abs() < lim * (1.0 - EPS) && !plateau;
    let hull_binds =
        f.hull_dual[m] > ROW_ACTIVE && (f.acc[m].abs() > EPS || f.acc[m + 1].abs() > EPS);
    if !split {
        None
    } else if switch && (ul - ur).abs() > EPS {
        let w = SWITCH_HALF_WIDTH;
        let th = ((u[m] - ur) / (ul - ur)).clamp(w + SWITCH_MARGIN, 1.0 - w - SWITCH_MARGIN);
        Some(vec![th - w, 2.0 * w, 1.0 - th - w])
    } else if switch || hull_binds {
        Some(vec![0.5, 0.5])
    } else {
        None
    }
}

/// Refine after a solve of `p` that ended at `it`: hull rows where the solution leaves a limit
/// between knots, and (with `split`) the splits and merges of the module doc.
pub(super) fn refine(p: &Problem, lay: &Layout, it: &Iterate, split: bool) -> Refined {
    let mut grids: Grids = vec![Vec::with_capacity(p.nseg); p.nj];
    let mut hulls: HullSets = vec![Vec::with_capacity(p.nseg); p.nj];
    let mut spans = vec![Vec::new(); p.blocks.len()];
    let (mut splits, mut new_hulls) = (0, 0);
    for (bi, b) in p.blocks.iter().enumerate() {
        let f = facts(p, lay, it, bi, &mut new_hulls);
        let binding = block_share(p, lay, it, bi) > BINDING;
        let mut frac = Vec::with_capacity(2 * b.k());
        let mut hl = Hulls {
            velocity: vec![],
            position: vec![],
        };
        for m in 0..b.k() {
            let parts = fate(m, &f, split && binding).unwrap_or_else(|| vec![1.0]);
            splits += usize::from(parts.len() > 1);
            for x in parts {
                frac.push(x * b.frac[m]);
                hl.velocity.push(f.hulls.velocity[m]);
                hl.position.push(f.hulls.position[m]);
                spans[bi].push((m, m));
            }
        }
        grids[b.joint].push(frac);
        hulls[b.joint].push(hl);
    }
    Refined {
        grids,
        hulls,
        spans,
        splits,
        new_hulls,
    }
}

/// A block's local variables from the iterate.
fn local(p: &Problem, lay: &Layout, it: &Iterate, b: &Block) -> Vec<f64> {
    let z0 = lay.z + p.z_index(b.seg, b.joint);
    let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
    let mut w = vec![it.x[z0], it.x[z0 + 1]];
    w.extend_from_slice(&it.x[lay.u + b.u_off..lay.u + b.u_off + b.k()]);
    w.extend_from_slice(&[it.x[z1], it.x[z1 + 1]]);
    w
}

/// `|∂L_b/∂ĥ|`: block `bi`'s share of its segment's duration stationarity (`Σ_r y_r ∂d_r/∂ĥ +
/// Σ_e y_c ∂c_e/∂ĥ`).
fn block_share(p: &Problem, lay: &Layout, it: &Iterate, bi: usize) -> f64 {
    let b = &p.blocks[bi];
    let hh = it.x[lay.h + b.seg];
    let hp = [1.0, hh, hh * hh, hh * hh * hh];
    let w = local(p, lay, it, b);
    let dh = |poly: &super::transcription::Poly| -> f64 {
        poly.terms
            .iter()
            .filter(|t| t.pow > 0)
            .map(|t| t.coef * t.pow as f64 * hp[t.pow as usize - 1] * w[t.var])
            .sum()
    };
    let mut s = 0.0;
    for (r, row) in b.rows.rows.iter().enumerate() {
        s += it.yd[b.row_off + r] * dh(&row.poly);
    }
    for e in 0..3 {
        s += it.yc[3 * bi + e] * dh(&b.rows.ends[e]);
    }
    s.abs()
}

/// For every knot of a refined block, the old block's knot it was (`None`: a knot a split
/// inserted).
fn old_knots(spans: &[(usize, usize)], k_old: usize) -> Vec<Option<usize>> {
    let k = spans.len();
    (0..=k)
        .map(|m| match m {
            0 => Some(0),
            m if m == k => Some(k_old),
            m => (spans[m].0 == spans[m - 1].1 + 1).then_some(spans[m].0),
        })
        .collect()
}

/// The old row that a row of the refined block `nb` continues, if any: a knot row at a kept
/// knot, or a hull row of a piece that is an old piece unchanged (the n-th of its kind there).
fn old_row(
    nb: &Block,
    ob: &Block,
    r: usize,
    knots: &[Option<usize>],
    spans: &[(usize, usize)],
) -> Option<usize> {
    let kind = nb.rows.kinds[r];
    let unchanged = |m: usize| {
        let (a, e) = spans[m];
        a == e && spans.iter().filter(|&&s| s == (a, e)).count() == 1
    };
    let target = match kind {
        RowKind::Acc(m) => RowKind::Acc(knots[m]?),
        RowKind::Vel(m) => RowKind::Vel(knots[m]?),
        RowKind::Pos(m) => RowKind::Pos(knots[m]?),
        RowKind::VelHull(m) if unchanged(m) => RowKind::VelHull(spans[m].0),
        RowKind::PosHull(m) if unchanged(m) => RowKind::PosHull(spans[m].0),
        _ => return None,
    };
    // the n-th row of this kind in the new block is the n-th in the old one
    let nth = nb.rows.kinds[..r].iter().filter(|&&q| q == kind).count();
    ob.rows
        .kinds
        .iter()
        .enumerate()
        .filter(|(_, &q)| q == target)
        .nth(nth)
        .map(|(i, _)| i)
}

/// The previous solve's iterate carried to the refined problem `p`: durations, via states and
/// the rows that continue old rows with their slacks and multipliers; each new piece with the
/// jerk of the old piece it covers and its bound multipliers (shared by duration among the parts
/// of a split); new rows at their values.
/// Then every bounded pair is moved `push` inside its bounds and given complementarity `mu`,
/// keeping the difference of its two multipliers (the dual residual): a warm interior point
/// needs room to move, which the previous solution, on its active bounds, does not have.
pub(super) fn warm_iterate(
    p: &Problem,
    old: &Problem,
    it: &Iterate,
    spans: &[Vec<(usize, usize)>],
    mu: f64,
    push: f64,
) -> Iterate {
    let (lay, lo) = (Layout::of(p), Layout::of(old));
    let (lb, ub) = super::ipm::bounds(p, &lay);
    let mut x = vec![0.0; lay.n];
    let mut zl = vec![0.0; lay.n];
    let mut zu = vec![0.0; lay.n];
    // durations and via states: same positions
    x[..lay.u].copy_from_slice(&it.x[..lo.u]);
    zl[..lay.u].copy_from_slice(&it.zl[..lo.u]);
    zu[..lay.u].copy_from_slice(&it.zu[..lo.u]);
    let mut yd = vec![0.0; p.n_rows];
    let mut work = super::ipm::RowValues::default();
    for (bi, b) in p.blocks.iter().enumerate() {
        let ob = &old.blocks[bi];
        let sp = &spans[bi];
        for (m, &(a, e)) in sp.iter().enumerate() {
            let covered: f64 = ob.frac[a..=e].iter().sum();
            let share = b.frac[m] / covered;
            let q = lay.u + b.u_off + m;
            x[q] = it.x[lo.u + ob.u_off + a];
            for om in a..=e {
                zl[q] += it.zl[lo.u + ob.u_off + om] * share;
                zu[q] += it.zu[lo.u + ob.u_off + om] * share;
            }
        }
        let knots = old_knots(sp, ob.k());
        let d = work.rows(p, &lay, b, &x).to_vec();
        for r in 0..b.rows.rows.len() {
            let q = lay.s + b.row_off + r;
            if let Some(or) = old_row(b, ob, r, &knots, sp) {
                let oq = lo.s + ob.row_off + or;
                x[q] = it.x[oq];
                zl[q] = it.zl[oq];
                zu[q] = it.zu[oq];
            } else {
                x[q] = d[r];
            }
        }
    }
    for i in 0..lay.n {
        let (l, h) = (lb[i], ub[i]);
        let diff = zu[i] - zl[i];
        match (l.is_finite(), h.is_finite()) {
            (true, true) => {
                let m = push * (h - l);
                x[i] = x[i].clamp(l + m, h - m);
                let (cl, cu) = (mu / (x[i] - l), mu / (h - x[i]));
                (zl[i], zu[i]) = if diff >= 0.0 {
                    (cl, diff + cl.max(cu))
                } else {
                    (cu.max(cl) - diff, cu)
                };
            }
            (true, false) => {
                x[i] = x[i].max(l + push * l.abs().max(1.0));
                zl[i] = zl[i].max(mu / (x[i] - l));
            }
            _ => {}
        }
    }
    // a new row's multiplier from its slack's stationarity (−y − zl + zu = 0)
    for b in &p.blocks {
        for r in 0..b.rows.rows.len() {
            let q = lay.s + b.row_off + r;
            yd[b.row_off + r] = zu[q] - zl[q];
        }
    }
    Iterate {
        x,
        zl,
        zu,
        yc: it.yc.clone(),
        yd,
    }
}
