//! The start of the interior point: a **feasible** stop-and-go motion on the grid.
//!
//! Every interior via state at rest, every block its least-norm jerks meeting its end
//! conditions, and each segment's duration the least (from its proven floor up, growing by
//! the limits' scaling laws) at which every joint's block keeps all its rows inside
//! [`START_MARGIN`] of their limits. From a feasible point the interior point only has to trade
//! time against limits; an infeasible start (a guess shorter than the grid allows) sent the
//! iterates into regions where the Newton steps were poor.

use super::ipm::Layout;
use super::problem::{Block, Problem};
use super::transcription::{RowKind, U0};

/// Fraction of every limit the start may use.
const START_MARGIN: f64 = 0.95;
/// Growth steps of a segment's duration before the start is taken as it is.
const START_GROWTHS: usize = 60;

/// The least-norm jerks of block `b` meeting its end conditions for the durations and via states
/// in `x` (the end conditions are affine in the jerks: `c(u) = c0 + C u`); written into `x`.
fn fit_jerks(p: &Problem, lay: &Layout, b: &Block, x: &mut [f64]) {
    let k = b.k();
    let hh = x[lay.h + b.seg];
    let hp = [1.0, hh, hh * hh, hh * hh * hh];
    let z0 = lay.z + p.z_index(b.seg, b.joint);
    let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
    let mut w = Vec::with_capacity(k + 4);
    w.extend_from_slice(&x[z0..z0 + 2]);
    w.extend(std::iter::repeat_n(0.0, k));
    w.extend_from_slice(&x[z1..z1 + 2]);
    let c0: [f64; 3] = std::array::from_fn(|e| b.rows.ends[e].value(&hp, &w));
    let mut cm = vec![[0.0; 3]; k];
    for e in 0..3 {
        for t in &b.rows.ends[e].terms {
            if t.var >= U0 && t.var < U0 + k {
                cm[t.var - U0][e] += t.coef * hp[t.pow as usize];
            }
        }
    }
    let gram = nalgebra::Matrix3::from_fn(|r, c| cm.iter().map(|col| col[r] * col[c]).sum());
    let lam = gram
        .lu()
        .solve(&nalgebra::Vector3::new(c0[0], c0[1], c0[2]))
        .unwrap_or_else(nalgebra::Vector3::zeros);
    for (m, col) in cm.iter().enumerate() {
        x[lay.u + b.u_off + m] = -(col[0] * lam[0] + col[1] * lam[1] + col[2] * lam[2]);
    }
}

/// How much of its limits block `b` uses at `x`, per kind `[velocity, acceleration, jerk]`
/// (the largest value over bound; position rows are left out: a rest-to-rest fit stays between
/// its via values).
fn usage(p: &Problem, lay: &Layout, b: &Block, x: &[f64]) -> [f64; 3] {
    let k = b.k();
    let hh = x[lay.h + b.seg];
    let hp = [1.0, hh, hh * hh, hh * hh * hh];
    let z0 = lay.z + p.z_index(b.seg, b.joint);
    let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
    let mut w: Vec<f64> = x[z0..z0 + 2].to_vec();
    w.extend_from_slice(&x[lay.u + b.u_off..lay.u + b.u_off + k]);
    w.extend_from_slice(&x[z1..z1 + 2]);
    let ratio = |v: f64, lo: f64, hi: f64| if v >= 0.0 { v / hi } else { v / lo };
    let mut out = [0.0f64; 3];
    for (row, kind) in b.rows.rows.iter().zip(&b.rows.kinds) {
        let slot = match kind {
            RowKind::Vel(_) | RowKind::VelHull(_) => 0,
            RowKind::Acc(_) => 1,
            RowKind::Pos(_) | RowKind::PosHull(_) => continue,
        };
        out[slot] = out[slot].max(ratio(row.poly.value(&hp, &w), row.lo, row.hi));
    }
    let jb = p.scales[b.joint].j_box;
    for m in 0..k {
        out[2] = out[2].max(ratio(x[lay.u + b.u_off + m], jb[0], jb[1]));
    }
    out
}

/// The primal start `(ĥ, z, u)` of `p` (module doc), laid out as [`Layout`] without the slacks.
pub(super) fn start(p: &Problem) -> Vec<f64> {
    let lay = Layout::of(p);
    let mut x = vec![0.0; lay.s];
    for j in 0..p.nj {
        let bnd = p.boundary[j];
        let z0 = lay.z + p.z_index(0, j);
        x[z0..z0 + 2].copy_from_slice(&bnd[..2]);
        let zn = lay.z + p.z_index(p.nseg, j);
        x[zn..zn + 2].copy_from_slice(&bnd[2..]);
    }
    for s in 0..p.nseg {
        let blocks = &p.blocks[s * p.nj..(s + 1) * p.nj];
        let mut h = p.h_min[s].max(super::problem::H_FLOOR_MIN) / START_MARGIN;
        for _ in 0..START_GROWTHS {
            x[lay.h + s] = h;
            let mut worst = [0.0f64; 3];
            for b in blocks {
                fit_jerks(p, &lay, b, &mut x);
                let us = usage(p, &lay, b, &x);
                for (w, u) in worst.iter_mut().zip(us) {
                    *w = w.max(u);
                }
            }
            // rest-to-rest motions scale as 1/h, 1/h², 1/h³ in velocity, acceleration, jerk
            let grow = (worst[0] / START_MARGIN)
                .max((worst[1] / START_MARGIN).sqrt())
                .max((worst[2] / START_MARGIN).cbrt());
            if grow <= 1.0 {
                break;
            }
            h *= grow.max(1.0 + 1e-3);
        }
    }
    x
}
