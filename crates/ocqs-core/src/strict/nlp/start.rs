//! The start of the interior point: segment durations from a cheap design, via states from the
//! via values' shape, and per block the least-norm jerks that meet its end conditions.

use super::ipm::Layout;
use super::problem::Problem;
use super::transcription::U0;

/// Fraction of a joint's velocity limit its start velocity at a monotone via point takes (at
/// most; the secant velocity through the neighbouring via points when that is slower).
const START_SPEED: f64 = 0.5;
/// How far inside the jerk limit the start's jerks are clipped.
const START_JERK: f64 = 0.95;

/// The primal start `(ĥ, z, u)` of `p` for segment durations `h` (seconds), laid out as
/// [`Layout`] without the slacks.
pub(super) fn start(p: &Problem, q: &[Vec<f64>], h: &[f64]) -> Vec<f64> {
    let lay = Layout::of(p);
    let mut x = vec![0.0; lay.s];
    for s in 0..p.nseg {
        x[lay.h + s] = h[s] / p.time;
    }
    for j in 0..p.nj {
        let bnd = p.boundary[j];
        let z0 = lay.z + p.z_index(0, j);
        x[z0] = bnd[0];
        x[z0 + 1] = bnd[1];
        let zn = lay.z + p.z_index(p.nseg, j);
        x[zn] = bnd[2];
        x[zn + 1] = bnd[3];
        for i in 1..p.nseg {
            let (a, b, c) = (q[i - 1][j], q[i][j], q[i + 1][j]);
            // pass a monotone via value at the secant speed (capped); stop at a turn
            let v = if (b - a) * (c - b) > 0.0 {
                let secant = (c - a) / (h[i - 1] + h[i]) / p.scales[j].v;
                secant.clamp(-START_SPEED, START_SPEED)
            } else {
                0.0
            };
            x[lay.z + p.z_index(i, j)] = v;
        }
    }
    let mut w = Vec::new();
    for b in &p.blocks {
        let k = b.k();
        let hh = x[lay.h + b.seg];
        let hp = [1.0, hh, hh * hh, hh * hh * hh];
        let z0 = lay.z + p.z_index(b.seg, b.joint);
        let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
        w.clear();
        w.extend_from_slice(&x[z0..z0 + 2]);
        w.extend(std::iter::repeat_n(0.0, k));
        w.extend_from_slice(&x[z1..z1 + 2]);
        // the end conditions are affine in the jerks: c(u) = c0 + C u; least-norm u with c = 0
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
        let jb = p.scales[b.joint].j_box;
        for (m, col) in cm.iter().enumerate() {
            let u = -(col[0] * lam[0] + col[1] * lam[1] + col[2] * lam[2]);
            x[lay.u + b.u_off + m] = u.clamp(START_JERK * jb[0], START_JERK * jb[1]);
        }
    }
    x
}
