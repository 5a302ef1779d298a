//! Torque rows of the full-space design (issue 14, beyond the paper): the actuator torques of
//! eq. 8 at every knot of a common grid, as rows of the problem of `problem.rs`.
//!
//! On a segment where every joint has the same piece fractions, knot `m` is one instant for all
//! joints, and there the robot's state `(θ, θ̇, θ̈)` is given by the knot polynomials of
//! `transcription.rs` (one per joint: polynomials in `ĥ_s`, linear in the joint's block
//! variables). The torque row of joint `i` is
//!
//! ```text
//! τ̂_i = τ_i(θ, θ̇, θ̈) / τlimit_i ∈ [−(1 − margin), 1 − margin]
//! τ(θ, θ̇, θ̈) = D(θ) θ̈ + h(θ, θ̇) + c(θ)      (eq. 52)
//! ```
//!
//! Unlike the kinematic rows it couples every joint of the segment. Its linearisation at a
//! point needs `∂τ/∂θ`, `∂τ/∂θ̇` and `D = ∂τ/∂θ̈`, taken from the inverse dynamics itself by
//! differences on the recursion: central in `θ` (step [`Q_STEP`] rad), central in `θ̇` (exact:
//! τ is quadratic in θ̇), forward in `θ̈` (exact: τ is affine in θ̈). The chain rule through the
//! knot polynomials then gives the row's gradient in `(ĥ_s, w)`.
//!
//! The rows hold at their instants only; between them the torque is checked by the torque
//! stage's scan after each solve (`torque_slp.rs`), which adds an instant where it exceeds the
//! rows' margin and solves again.

use super::ipm::{local_map, Layout};
use super::problem::Problem;
use super::transcription::{state_at, Poly};
use crate::task::TorqueEvaluator;

/// Step in θ (rad) of the central differences of τ.
const Q_STEP: f64 = 1e-6;

/// Where the torque rows sit and how to evaluate them.
pub(super) struct TorqueRows {
    /// the instants that carry rows: `(segment, fraction)`; each instant once (a via point is
    /// fraction 0 of the segment it starts, the last via point fraction 1 of the last segment)
    pub at: Vec<(usize, f64)>,
    /// per instant, per joint its state polynomials `(p̂, v̂, â)`
    polys: Vec<Vec<[Poly; 3]>>,
    /// |τ| limits (N·m)
    limit: Vec<f64>,
    /// the rows' bound: `1 − margin`
    pub bound: f64,
}

/// The instants of segment `s`: every joint's knots (as fractions) and the `extra` fractions
/// (where an earlier solve's torque exceeded the rows between them), then the widest gaps halved
/// until none is wider than `1/min_instants` of the segment.
fn instants(p: &Problem, s: usize, min_instants: usize, extra: &[f64]) -> Vec<f64> {
    let mut f: Vec<f64> = vec![0.0, 1.0];
    for j in 0..p.nj {
        let mut c = 0.0;
        for fm in &p.blocks[s * p.nj + j].frac {
            c += fm;
            f.push(c.min(1.0));
        }
    }
    f.extend(extra.iter().map(|e| e.clamp(0.0, 1.0)));
    f.sort_by(f64::total_cmp);
    f.dedup_by(|a, b| (*a - *b).abs() <= INSTANT_MERGE);
    let widest = 1.0 / min_instants as f64;
    loop {
        let i = (0..f.len() - 1)
            .max_by(|&a, &b| (f[a + 1] - f[a]).total_cmp(&(f[b + 1] - f[b])))
            .expect("two instants");
        if f[i + 1] - f[i] <= widest {
            return f;
        }
        f.insert(i + 1, (f[i] + f[i + 1]) / 2.0);
    }
}

/// Instants closer than this (fraction of the segment) are one.
const INSTANT_MERGE: f64 = 1e-6;

/// A linearised torque row: its value (normalised) and its gradient in `x` (entries may repeat
/// an index: they are summed).
#[derive(Clone, Debug, Default)]
pub(super) struct LinearRow {
    pub value: f64,
    pub grad: Vec<(usize, f64)>,
}

/// The state at one instant: per joint `(θ, θ̇, θ̈)` and the gradients of each in `x`.
struct KnotState {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// per joint, per quantity (θ, θ̇, θ̈) the gradient entries
    grad: Vec<[Vec<(usize, f64)>; 3]>,
}

impl TorqueRows {
    /// The rows of `p` for the limits `limit`, with the relative `margin` below them, at every
    /// joint's knots, at the instants `extra` (`(segment, fraction)`), and between them no gap
    /// wider than `1/min_instants` of the segment.
    pub fn new(
        p: &Problem,
        limit: &[f64],
        margin: f64,
        min_instants: usize,
        extra: &[(usize, f64)],
    ) -> TorqueRows {
        let mut at = Vec::new();
        for s in 0..p.nseg {
            let mine: Vec<f64> = extra.iter().filter(|e| e.0 == s).map(|e| e.1).collect();
            let f = instants(p, s, min_instants, &mine);
            let last = if s + 1 == p.nseg {
                f.len()
            } else {
                f.len() - 1
            };
            at.extend(f[..last].iter().map(|&fi| (s, fi)));
        }
        let polys = at
            .iter()
            .map(|&(s, f)| {
                (0..p.nj)
                    .map(|j| {
                        let b = &p.blocks[s * p.nj + j];
                        state_at(&b.frac, &p.scales[j], p.time, p.via[s][j], f)
                    })
                    .collect()
            })
            .collect();
        TorqueRows {
            at,
            polys,
            limit: limit.iter().map(|l| l.abs()).collect(),
            bound: 1.0 - margin,
        }
    }

    /// Number of rows: one per knot and joint.
    pub fn len(&self, p: &Problem) -> usize {
        self.at.len() * p.nj
    }

    /// The robot state at knot `(s, m)` (joint units) with, when `grads`, its gradients in `x`.
    fn state(&self, p: &Problem, lay: &Layout, x: &[f64], idx: usize, grads: bool) -> KnotState {
        let s = self.at[idx].0;
        let nj = p.nj;
        let hh = x[lay.h + s];
        let hp = [1.0, hh, hh * hh, hh * hh * hh];
        let mut st = KnotState {
            q: vec![0.0; nj],
            qd: vec![0.0; nj],
            qdd: vec![0.0; nj],
            grad: Vec::with_capacity(if grads { nj } else { 0 }),
        };
        for j in 0..nj {
            let bi = s * nj + j;
            let b = &p.blocks[bi];
            let map: Vec<usize> = local_map(p, lay, b).collect();
            let w: Vec<f64> = map.iter().map(|&i| x[i]).collect();
            let sc = &p.scales[j];
            let unit = [sc.p, sc.v, sc.a];
            let mut g3: [Vec<(usize, f64)>; 3] = Default::default();
            let mut vals = [0.0; 3];
            for c in 0..3 {
                let poly = &self.polys[idx][j][c];
                let (val, dh) = if grads {
                    let g = &mut g3[c];
                    poly.gradient(&hp, &w, |var, d| g.push((map[var], d * unit[c])))
                } else {
                    (poly.value(&hp, &w), 0.0)
                };
                if grads {
                    g3[c].push((lay.h + s, dh * unit[c]));
                }
                vals[c] = val;
            }
            st.q[j] = vals[0] * sc.p + sc.p_ref;
            st.qd[j] = vals[1] * sc.v;
            st.qdd[j] = vals[2] * sc.a;
            if grads {
                st.grad.push(g3);
            }
        }
        st
    }

    /// Every row's value at `x`, normalised (`τ_i/τlimit_i`), knot-major.
    pub fn values(
        &self,
        p: &Problem,
        lay: &Layout,
        x: &[f64],
        ev: &mut dyn TorqueEvaluator,
    ) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len(p));
        let mut tau = vec![0.0; p.nj];
        for idx in 0..self.at.len() {
            let st = self.state(p, lay, x, idx, false);
            ev.torques(&st.q, &st.qd, &st.qdd, &mut tau);
            out.extend(tau.iter().zip(&self.limit).map(|(t, l)| t / l));
        }
        out
    }

    /// Every row linearised at `x`, knot-major.
    pub fn linearise(
        &self,
        p: &Problem,
        lay: &Layout,
        x: &[f64],
        ev: &mut dyn TorqueEvaluator,
    ) -> Vec<LinearRow> {
        let nj = p.nj;
        let vstep: Vec<f64> = p.scales.iter().map(|s| s.v).collect();
        let mut out = Vec::with_capacity(self.len(p));
        for idx in 0..self.at.len() {
            let st = self.state(p, lay, x, idx, true);
            let (tau, jac) = jacobians(ev, &st, &vstep);
            for i in 0..nj {
                let mut row = LinearRow {
                    value: tau[i] / self.limit[i],
                    grad: Vec::new(),
                };
                for j in 0..nj {
                    for (c, d) in jac.iter().enumerate() {
                        let coef = d[i * nj + j] / self.limit[i];
                        if coef != 0.0 {
                            row.grad
                                .extend(st.grad[j][c].iter().map(|&(ix, g)| (ix, g * coef)));
                        }
                    }
                }
                out.push(row);
            }
        }
        out
    }
}

/// τ at a knot's state and `[∂τ/∂θ, ∂τ/∂θ̇, ∂τ/∂θ̈]` there, each `N × N` row-major
/// (`[i·N + j]` = ∂τ_i/∂x_j); `vstep[j]` the step in θ̇_j (its velocity limit: any step is exact).
fn jacobians(
    ev: &mut dyn TorqueEvaluator,
    st: &KnotState,
    vstep: &[f64],
) -> (Vec<f64>, [Vec<f64>; 3]) {
    let nj = st.q.len();
    let mut out: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; nj * nj]);
    let (mut tp, mut tm) = (vec![0.0; nj], vec![0.0; nj]);
    let mut base = vec![0.0; nj];
    ev.torques(&st.q, &st.qd, &st.qdd, &mut base);
    let mut y = [st.q.clone(), st.qd.clone(), st.qdd.clone()];
    for c in 0..3 {
        for j in 0..nj {
            let x0 = y[c][j];
            let step = match c {
                0 => Q_STEP,
                1 => vstep[j],
                _ => 1.0,
            };
            y[c][j] = x0 + step;
            ev.torques(&y[0], &y[1], &y[2], &mut tp);
            if c < 2 {
                y[c][j] = x0 - step;
                ev.torques(&y[0], &y[1], &y[2], &mut tm);
            }
            y[c][j] = x0;
            for i in 0..nj {
                out[c][i * nj + j] = if c < 2 {
                    (tp[i] - tm[i]) / (2.0 * step)
                } else {
                    (tp[i] - base[i]) / step
                };
            }
        }
    }
    (base, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_spec;
    use crate::task::Task;

    /// The instants hold every joint's knots and the extra fractions, and leave no gap wider
    /// than `1/min_instants` of the segment, however the knots cluster.
    #[test]
    fn instants_leave_no_wide_gap() {
        let task = Task::new(puma600_spec()).unwrap();
        let kin = crate::strict::nlp::plan_nlp(&task, None, &Default::default()).unwrap();
        let (p, _) = super::super::torque_slp::start_from(&task, &kin.trajectory);
        for s in 0..p.nseg {
            let f = instants(&p, s, 16, &[0.123_456]);
            assert!(f.windows(2).all(|w| w[1] - w[0] <= 1.0 / 16.0), "{f:?}");
            assert!(f.iter().any(|&x| (x - 0.123_456).abs() <= INSTANT_MERGE));
            for j in 0..p.nj {
                let mut c = 0.0;
                for fm in &p.blocks[s * p.nj + j].frac {
                    c += fm;
                    assert!(f.iter().any(|&x| (x - c.min(1.0)).abs() <= INSTANT_MERGE));
                }
            }
        }
    }

    /// The linearised torque rows agree with central differences of their values along random
    /// directions (the chain rule through the state polynomials and the RNEA differences).
    #[test]
    fn linearisation_matches_finite_differences() {
        let task = Task::new(puma600_spec()).unwrap();
        let kin = crate::strict::nlp::plan_nlp(&task, None, &Default::default()).unwrap();
        let (p, x) = super::super::torque_slp::start_from(&task, &kin.trajectory);
        let lay = Layout::of(&p);
        let limit = task.limits().torque.clone().unwrap();
        let rows = TorqueRows::new(&p, &limit, 0.0, 16, &[]);
        let model = task.inverse_dynamics().unwrap();
        let mut ev = model.evaluator();
        let lin = rows.linearise(&p, &lay, &x, ev.as_mut());
        let mut seed = 11u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..3 {
            let d: Vec<f64> = (0..x.len())
                .map(|i| if i < lay.z { 0.01 * rnd() } else { rnd() })
                .collect();
            let eps = 1e-5;
            let shifted = |sign: f64| -> Vec<f64> {
                x.iter().zip(&d).map(|(a, b)| a + sign * eps * b).collect()
            };
            let plus = rows.values(&p, &lay, &shifted(1.0), ev.as_mut());
            let minus = rows.values(&p, &lay, &shifted(-1.0), ev.as_mut());
            let mut worst = 0.0f64;
            for (r, row) in lin.iter().enumerate() {
                let fd = (plus[r] - minus[r]) / (2.0 * eps);
                let an: f64 = row.grad.iter().map(|&(i, g)| g * d[i]).sum();
                worst = worst.max((fd - an).abs() / (1.0 + fd.abs()));
            }
            assert!(worst < 1e-5, "directional derivative off by {worst:.3e}");
        }
        // and the values at the point are the linearisation's values
        let vals = rows.values(&p, &lay, &x, ev.as_mut());
        for (v, l) in vals.iter().zip(&lin) {
            assert!((v - l.value).abs() <= 1e-12 * (1.0 + v.abs()));
        }
    }
}
