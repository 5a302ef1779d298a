//! LP design, the outer problem: **the segment durations** (`docs/strict.md` §4b "Outer problem"
//! in the module doc of `lp_design.rs`): minimise `Σ h_i` subject to `min_j μ_j(h) ≥ 0`.
//!
//! Every joint's margin LP is solved at a duration vector ([`Outer::eval`], in parallel);
//! [`Outer::scale_to_boundary`] scales the durations globally to the boundary `min_j μ_j(c·h) = 0`
//! (safeguarded secant), and [`Outer::slp`] takes sequential-LP steps in `h`: the margins
//! linearised by their gradients ([`Outer::step`], a trust-region LP solved by clarabel), the
//! step scaled back to the boundary and kept only if the total falls.

use super::lp_formulation::{csc, settings, Entry, Grid, JointEval, JointLp, CONSTANT};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// The outer search over the segment durations.
pub(super) struct Outer {
    pub(super) joints: Vec<JointLp>,
    /// every joint's current sub-piece grid
    pub(super) grids: Vec<Grid>,
    /// every joint's pieces that carry velocity hull rows (grown lazily)
    pub(super) hulls: Vec<Vec<bool>>,
    /// LP solves so far
    pub(super) lps: usize,
    /// work so far, in sub-pieces per LP solve
    pub(super) work: usize,
    /// the work budget
    pub(super) max_work: usize,
}

impl Outer {
    pub(super) fn eval(&mut self, h: &[f64]) -> Vec<JointEval> {
        self.lps += self.joints.len();
        self.work += self
            .grids
            .iter()
            .map(|g| g.iter().map(Vec::len).sum::<usize>())
            .sum::<usize>();
        let (ev, solves): (Vec<JointEval>, Vec<usize>) = {
            use rayon::prelude::*;
            self.joints
                .par_iter()
                .zip(&self.grids)
                .zip(self.hulls.par_iter_mut())
                .map(|((jl, g), hl)| jl.solve_lazy(h, g, hl))
                .unzip()
        };
        self.lps += solves.iter().sum::<usize>() - solves.len();
        ev
    }
    pub(super) fn out(&self) -> bool {
        // a time limit ends the outer steps like the work budget: with the best design so far
        self.work >= self.max_work
            || crate::interrupt::requested()
            || crate::interrupt::stop_at_deadline()
    }
    pub(super) fn margin(ev: &[JointEval]) -> f64 {
        ev.iter().map(|e| e.mu).fold(f64::INFINITY, f64::min)
    }
    /// The least factor `c` (near its bracket, feasible side) with `min_j μ_j(c·h) ≥ 0`, from the
    /// evaluation at `c = 1`; returns the scaled durations and their evaluation.
    pub(super) fn scale_to_boundary(
        &mut self,
        h: &[f64],
        ev1: Vec<JointEval>,
    ) -> Option<(Vec<f64>, Vec<JointEval>)> {
        let scaled = |c: f64| h.iter().map(|x| x * c).collect::<Vec<f64>>();
        let g1 = Self::margin(&ev1);
        // bracket: (c_in, g_in < 0) infeasible, (c_f, g_f ≥ 0) feasible
        let (mut cf, mut gf, mut evf);
        let (mut ci, mut gi);
        if g1 >= 0.0 {
            (cf, gf, evf) = (1.0, g1, ev1);
            // margin roughly scales like 1 − c^{-3}·(1 − g): predict where it vanishes
            let mut c = (1.0 - g1).max(0.05).cbrt();
            loop {
                if self.out() {
                    return Some((scaled(cf), evf));
                }
                let ev = self.eval(&scaled(c));
                let g = Self::margin(&ev);
                if g >= 0.0 {
                    (cf, gf, evf) = (c, g, ev);
                    c *= (1.0 - g).max(0.05).cbrt() * 0.999;
                    if cf < 1e-6 {
                        return None;
                    }
                } else {
                    (ci, gi) = (c, g);
                    break;
                }
            }
        } else {
            (ci, gi) = (1.0, g1);
            let mut c = (1.0 - g1).cbrt() * 1.001;
            loop {
                if self.out() || c > 1e6 {
                    return None;
                }
                let ev = self.eval(&scaled(c));
                let g = Self::margin(&ev);
                if g >= 0.0 {
                    (cf, gf, evf) = (c, g, ev);
                    break;
                }
                (ci, gi) = (c, g);
                c *= (1.0 - g.max(-1e3)).cbrt() * 1.001;
            }
        }
        // safeguarded secant (Illinois) on the bracket [ci, cf]
        let (mut wi, mut wf) = (1.0, 1.0);
        let mut side = 0i32;
        while gf > 1e-6 && (cf - ci).abs() > 1e-8 * cf && !self.out() {
            let gi_w = gi * wi;
            let gf_w = gf * wf;
            let mut c = (ci * gf_w - cf * gi_w) / (gf_w - gi_w);
            let lo = ci.min(cf);
            let hi = ci.max(cf);
            if !(c > lo && c < hi) {
                c = 0.5 * (ci + cf);
            }
            let ev = self.eval(&scaled(c));
            let g = Self::margin(&ev);
            if g >= 0.0 {
                (cf, gf, evf) = (c, g, ev);
                if side == 1 {
                    wi *= 0.5;
                }
                side = 1;
                wf = 1.0;
            } else {
                (ci, gi) = (c, g);
                if side == -1 {
                    wf *= 0.5;
                }
                side = -1;
                wi = 1.0;
            }
        }
        Some((scaled(cf), evf))
    }

    /// Sequential LP in the durations from `(h, ev)` (feasible) with trust region `delta0`,
    /// until the region is below `tol` or the work reaches `cap`; returns the best durations.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn slp(
        &mut self,
        mut h: Vec<f64>,
        mut ev: Vec<JointEval>,
        delta0: f64,
        tol: f64,
        cap: usize,
        name: &str,
        trace: bool,
    ) -> (Vec<f64>, Vec<JointEval>) {
        let mut delta = delta0;
        while delta > tol && self.work < cap && !self.out() {
            let total = h.iter().sum::<f64>();
            let Some(h1) = Outer::step(&h, &ev, delta) else {
                break;
            };
            let mut h1 = h1;
            let mut ev1 = self.eval(&h1);
            let g1 = Outer::margin(&ev1);
            // Newton-like corrections from the (usually slightly infeasible) trial point: the
            // same linearised LP at h1 in a smaller region lands closer to the true boundary
            // than a global scaling, which would give back time in every segment
            for _ in 0..2 {
                if Outer::margin(&ev1) >= 0.0 || self.out() {
                    break;
                }
                let Some(hc) = Outer::step(&h1, &ev1, 0.5 * delta) else {
                    break;
                };
                h1 = hc;
                ev1 = self.eval(&h1);
            }
            let before = self.lps;
            // a feasible trial is kept as it is (the next step moves it to the boundary);
            // an infeasible one is scaled back to the boundary
            let r = if Outer::margin(&ev1) >= 0.0 {
                Some((h1.clone(), ev1))
            } else {
                self.scale_to_boundary(&h1, ev1)
            };
            if trace {
                eprintln!(
                    "SLP {name} delta {delta:.2e} total {total:.6} step {:.6} g1 {g1:.3e} -> {:?} ({} LPs)",
                    h1.iter().sum::<f64>(),
                    r.as_ref()
                        .map(|(h, e)| (h.iter().sum::<f64>(), Outer::margin(e))),
                    self.lps - before
                );
            }
            match r {
                Some((h2, ev2))
                    if Outer::margin(&ev2) >= 0.0
                        && h2.iter().sum::<f64>() < total * (1.0 - 1e-10) =>
                {
                    let gain = total - h2.iter().sum::<f64>();
                    h = h2;
                    ev = ev2;
                    if gain > 1e-3 * total * delta {
                        delta = (delta * 2.0).min(0.5);
                    }
                }
                _ => delta *= 0.3,
            }
        }
        (h, ev)
    }

    /// One trust-region LP in the durations: minimise `Σ d` with every joint's linearised margin
    /// non-negative and `|d_i| ≤ Δ h_i`.
    pub(super) fn step(h: &[f64], ev: &[JointEval], delta: f64) -> Option<Vec<f64>> {
        let n = h.len();
        let mut ent = Vec::new();
        let mut b = Vec::new();
        let mut row = 0;
        for e in ev {
            // −∇μᵀ d ≤ μ
            for (i, g) in e.grad.iter().enumerate() {
                if *g != 0.0 {
                    ent.push(Entry {
                        row,
                        col: i,
                        coef: -g,
                        pow: 0,
                        piece: CONSTANT,
                    });
                }
            }
            if !e.mu.is_finite() {
                return None;
            }
            b.push(e.mu);
            row += 1;
        }
        for (i, hi) in h.iter().enumerate() {
            for s in [1.0, -1.0] {
                ent.push(Entry {
                    row,
                    col: i,
                    coef: s,
                    pow: 0,
                    piece: CONSTANT,
                });
                b.push(delta * hi);
                row += 1;
            }
        }
        let a = csc(row, n, &ent, |e| e.coef);
        let p = CscMatrix::<f64>::zeros((n, n));
        let q = vec![1.0; n];
        let cones = [SupportedConeT::NonnegativeConeT(row)];
        let mut s = DefaultSolver::new(&p, &q, &a, &b, &cones, settings()).ok()?;
        s.solve();
        matches!(
            s.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
        .then(|| {
            h.iter()
                .zip(&s.solution.x)
                .map(|(hi, d)| (hi + d).max(hi * (1.0 - delta)))
                .collect()
        })
    }
}
