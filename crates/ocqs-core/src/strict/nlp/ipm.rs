//! A primal–dual interior point for the full-space problem of `problem.rs` (beyond the paper):
//! Newton steps on the barrier KKT conditions with the exact Lagrangian curvature, and the
//! adaptive barrier parameter of Mehrotra's predictor–corrector: an affine probe (μ = 0) with
//! the same factorisation decides how far μ falls (`σ = (μ_aff/μ)³`), and its second-order term
//! corrects the step; separate primal and dual fraction-to-the-boundary step lengths. The
//! structured linear algebra is `kkt.rs`.
//!
//! Unknowns in one vector `x = (ĥ, z, u, s)`: durations, via states (those at the first and
//! last via point fixed), jerks, and one slack per limit row (`d(x) − s = 0`,
//! `lo ≤ s ≤ hi`); bounds on `ĥ` (below), `z`, `u` and `s` carry multipliers `zl, zu ≥ 0`; the
//! end conditions `c(x) = 0` multipliers `y_c`, the rows `y_d`.
//!
//! Eliminating the bound multipliers and the slacks from the Newton system leaves (`Σ` the
//! barrier weights `zl/(x − lo) + zu/(hi − x)`, `μ_l`, `μ_u` the per-bound targets)
//!
//! ```text
//! [ W + Σ_x + J_dᵀ Σ_s J_d   J_cᵀ ] [Δx ]   [ −(∇f + J_cᵀ y_c + J_dᵀ ỹ + b_x) ]
//! [ J_c                      0    ] [Δy_c] = [ −c                              ]
//! ỹ = Σ_s (d − s) + b_s,   b = −μ_l/(x − lo) + μ_u/(hi − x),
//! Δs = J_d Δx + d − s,   Δy_d = Σ_s Δs − y_d + b_s,   Δzl = μ_l/(x − lo) − zl − Σ_l Δx, …
//! ```
//!
//! (tested against a dense Newton solve of the whole primal–dual system).

use super::dense::Band;
use super::kkt::{border, BlockFactor};
use super::problem::{Block, Problem};
use super::separable::{Jet, SepWork};
use super::transcription::{Poly, A0, U0, V0};

/// Settings of [`solve`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Settings {
    pub max_iter: usize,
    /// stop when the primal error (normalised units) and the mean complementarity are below
    /// this and the scaled dual error below `dual_tol`
    pub tol: f64,
    pub dual_tol: f64,
    /// barrier parameter of the start (its complementarity)
    pub mu0: f64,
    /// how far the start is pushed inside its bounds (fraction of the bound interval)
    pub push: f64,
    /// start in the monotone mode (a cold start far from the solution) rather than the free one
    pub monotone_start: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iter: 200,
            tol: 1e-9,
            dual_tol: 1e-6,
            mu0: 0.1,
            push: 1e-2,
            monotone_start: true,
        }
    }
}

/// Acceptable termination: a feasible point without barrier whose scaled dual error stays
/// below this for [`ACCEPTABLE_ITERATIONS`] consecutive iterations is taken as the solution.
const ACCEPTABLE_DUAL: f64 = 1e-4;
/// The primal error of an acceptable point: far below the limits' tightening (`TIGHTEN`,
/// relative 1e-6), and the polish re-integrates the motion exactly.
const ACCEPTABLE_PRIMAL: f64 = 1e-7;
const ACCEPTABLE_ITERATIONS: usize = 5;
/// The barrier parameter of an acceptable point that no longer moves, relative to the tolerance.
const ACCEPTABLE_MU: f64 = 10.0;
/// The scaled dual error such a stalled point must be below (tighter than [`ACCEPTABLE_DUAL`]:
/// a line search that can no longer move makes any point "still").
const STALLED_DUAL: f64 = 1e-6;
/// Relative change of the total duration below which an iterate counts as still.
const STILL: f64 = 1e-12;
/// Iterations in a row at one point (total and primal error unchanged) after which the solve
/// is stuck: the line search can no longer move it.
const STUCK_ITERATIONS: usize = 10;
/// A solve that is stuck or out of iterations returns the last point of the barrier path it
/// met — feasible ([`ACCEPTABLE_PRIMAL`]), its barrier problem solved ([`ACCEPTABLE_DUAL`]) —
/// when that point's barrier parameter is below this: its durations are then within about μ of
/// the optimum, and the output is re-integrated and checked like any other.
const FALLBACK_MU: f64 = 1e-6;
/// Largest relative change of a segment duration in one step.
const H_STEP: f64 = 0.25;
/// Fraction-to-the-boundary factor (at least; `1 − μ` when that is closer to one).
const TAU_MIN: f64 = 0.99;
/// Smallest barrier parameter, relative to the tolerance: below it the barrier weights reach
/// `1/μ` and the reduced system's duration rows lose their accuracy.
const MU_FLOOR: f64 = 0.1;
/// First regularisation of the durations' diagonal when the inertia is wrong.
const DELTA_W0: f64 = 1e-6;
/// Largest regularisation tried before the linearisation is given up.
const DELTA_W_MAX: f64 = 1e12;
/// Scale of the dual error: multipliers larger on average than this scale it down (IPOPT's
/// `s_max`), since the stationarity residual grows with them.
const DUAL_SCALE: f64 = 100.0;

/// The iterate.
#[derive(Clone, Debug)]
pub(super) struct Iterate {
    /// primal `(ĥ, z, u, s)`
    pub x: Vec<f64>,
    pub zl: Vec<f64>,
    pub zu: Vec<f64>,
    /// end-condition multipliers, 3 per block
    pub yc: Vec<f64>,
    /// row multipliers
    pub yd: Vec<f64>,
}

/// How a solve ended.
#[derive(Clone, Debug)]
pub(super) struct Outcome {
    pub iterate: Iterate,
    pub iterations: usize,
    pub converged: bool,
}

/// Offsets of the parts of `x`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Layout {
    pub h: usize,
    pub z: usize,
    pub u: usize,
    pub s: usize,
    pub n: usize,
}

impl Layout {
    pub fn of(p: &Problem) -> Layout {
        let h = 0;
        let z = p.nseg;
        let u = z + p.n_z();
        let s = u + p.n_u;
        Layout {
            h,
            z,
            u,
            s,
            n: s + p.n_rows,
        }
    }
}

/// Bounds of every entry of `x` (±∞ where none; the fixed via states have none and never move).
pub(super) fn bounds(p: &Problem, lay: &Layout) -> (Vec<f64>, Vec<f64>) {
    let mut lo = vec![f64::NEG_INFINITY; lay.n];
    let mut hi = vec![f64::INFINITY; lay.n];
    lo[lay.h..lay.h + p.nseg].copy_from_slice(&p.h_min);
    for i in 1..p.nseg {
        for j in 0..p.nj {
            let zb = p.z_box(j);
            for c in 0..2 {
                let q = lay.z + p.z_index(i, j) + c;
                lo[q] = zb[c][0];
                hi[q] = zb[c][1];
            }
        }
    }
    for b in &p.blocks {
        let jb = p.scales[b.joint].j_box;
        for m in 0..b.k() {
            lo[lay.u + b.u_off + m] = jb[0];
            hi[lay.u + b.u_off + m] = jb[1];
        }
        for (r, row) in b.rows.rows.iter().enumerate() {
            lo[lay.s + b.row_off + r] = row.lo;
            hi[lay.s + b.row_off + r] = row.hi;
        }
    }
    (lo, hi)
}

/// The positions in `x` of a block's local variables `(v0, a0, u, v1, a1)` and `ĥ`, in order.
pub(super) fn local_map(p: &Problem, lay: &Layout, b: &Block) -> impl Iterator<Item = usize> {
    let z0 = lay.z + p.z_index(b.seg, b.joint);
    let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
    let u0 = lay.u + b.u_off;
    [z0, z0 + 1]
        .into_iter()
        .chain(u0..u0 + b.k())
        .chain([z1, z1 + 1, lay.h + b.seg])
}

fn powers(h: f64) -> [f64; 4] {
    [1.0, h, h * h, h * h * h]
}

/// One block's workspace, kept across iterations.
#[derive(Clone, Debug, Default)]
struct BlockWork {
    /// local variables `(v0, a0, u, v1, a1, ĥ)`
    w: Vec<f64>,
    /// row values and their first and second derivatives in `ĥ` (the gradient over the other
    /// variables is the separable form's, `separable.rs`)
    d: Vec<f64>,
    gh: Vec<f64>,
    ghh: Vec<f64>,
    sep: SepWork,
    /// per-row weights of [`Self::add_row_gradients`], and row changes (scratch)
    ys: Vec<f64>,
    dd: Vec<f64>,
    /// one Hessian column (n, scratch)
    col: Vec<f64>,
    /// end conditions and their gradients (3 × n, dense)
    c: [f64; 3],
    cg: Vec<f64>,
    /// local Hessian (n × n)
    hm: Vec<f64>,
    factor: BlockFactor,
    /// interior right-hand side, then solution (k + 3)
    ri: Vec<f64>,
    /// local gradient (n)
    gl: Vec<f64>,
}

/// Add the curvature `y ∇²(poly)` to the local Hessian `hm` (`n × n`; only the `ĥ` row and
/// column are nonzero: the rows are linear in the variables for a fixed duration).
fn add_curvature(poly: &Poly, y: f64, hp: &[f64; 4], w: &[f64], hm: &mut [f64], n: usize) {
    if y == 0.0 {
        return;
    }
    let hl = n - 1;
    for t in &poly.terms {
        let pw = t.pow as usize;
        if pw == 0 {
            continue;
        }
        let d1 = y * t.coef * pw as f64 * hp[pw - 1];
        hm[hl * n + t.var] += d1;
        hm[t.var * n + hl] += d1;
        if pw > 1 {
            hm[hl * n + hl] += y * t.coef * (pw * (pw - 1)) as f64 * hp[pw - 2] * w[t.var];
        }
    }
}

impl BlockWork {
    /// Gather the local variables of `b` from `x` and evaluate its rows and end conditions.
    fn evaluate(&mut self, p: &Problem, lay: &Layout, b: &Block, x: &[f64]) {
        let n = b.k() + 5;
        self.w.clear();
        self.w.extend(local_map(p, lay, b).map(|q| x[q]));
        let hp = powers(self.w[n - 1]);
        let nr = b.rows.rows.len();
        for v in [&mut self.d, &mut self.gh, &mut self.ghh] {
            v.resize(nr, 0.0);
        }
        let out = [&mut self.d[..], &mut self.gh[..], &mut self.ghh[..]];
        self.sep.evaluate(&b.rows.sep, &b.rows.phi, &self.w, out);
        self.cg.clear();
        self.cg.resize(3 * n, 0.0);
        for e in 0..3 {
            let cg = &mut self.cg[e * n..(e + 1) * n];
            let mut val = b.rows.ends[e].konst;
            for t in &b.rows.ends[e].terms {
                let pw = t.pow as usize;
                let ch = t.coef * hp[pw];
                val += ch * self.w[t.var];
                cg[t.var] += ch;
                if pw > 0 {
                    cg[n - 1] += t.coef * pw as f64 * hp[pw - 1] * self.w[t.var];
                }
            }
            self.c[e] = val;
        }
    }

    /// `gl += Σ_r ys_r ∇d_r` over the local variables and `ĥ` (after [`Self::evaluate`]).
    fn add_row_gradients(&mut self, b: &Block) {
        let ys = &self.ys;
        let weights = |r: usize, j: &Jet| [ys[r] * j.v0[0], ys[r] * j.a0[0], ys[r] * j.u[0]];
        self.sep
            .transpose(&b.rows.sep, &b.rows.phi, weights, &mut self.gl);
        let hl = self.gl.len() - 1;
        self.gl[hl] += ys.iter().zip(&self.gh).map(|(y, g)| y * g).sum::<f64>();
    }

    /// Add `Σ_r σ_r g_r g_rᵀ + y_r ∇²d_r` to the lower triangle of `hm` in its `v̂0`, `â0` and
    /// `ĥ` columns (the jerk–jerk part is [`SepWork::add_jerk_gram`]'s): each column is a
    /// weighted `Gᵀ` product, the rows being linear in everything but `ĥ`.
    fn add_border_columns(&mut self, b: &Block, sig: &[f64], yd: &[f64]) {
        let n = b.k() + 5;
        let hl = n - 1;
        let gh = &self.gh;
        for partner in [V0, A0, hl] {
            self.col.clear();
            self.col.resize(n, 0.0);
            let weights = |r: usize, j: &Jet| {
                let (s, y) = (sig[r], yd[r]);
                match partner {
                    V0 => [
                        s * j.v0[0] * j.v0[0],
                        s * j.v0[0] * j.a0[0],
                        s * j.v0[0] * j.u[0],
                    ],
                    A0 => [0.0, s * j.a0[0] * j.a0[0], s * j.a0[0] * j.u[0]],
                    _ => [
                        s * gh[r] * j.v0[0] + y * j.v0[1],
                        s * gh[r] * j.a0[0] + y * j.a0[1],
                        s * gh[r] * j.u[0] + y * j.u[1],
                    ],
                }
            };
            self.sep
                .transpose(&b.rows.sep, &b.rows.phi, weights, &mut self.col);
            // lower triangle: v̂0 and â0 precede the jerks, ĥ is last
            for (a, &v) in self.col.iter().enumerate().take(U0 + b.k()) {
                if partner == hl {
                    self.hm[hl * n + a] += v;
                } else if a >= partner {
                    self.hm[a * n + partner] += v;
                }
            }
        }
        let curv = (0..gh.len()).map(|r| sig[r] * gh[r] * gh[r] + yd[r] * self.ghh[r]);
        self.hm[hl * n + hl] += curv.sum::<f64>();
    }

    /// Form the local Hessian `Σ_s g gᵀ + W + Σ_u` (rows' slack weights `sig_s`, the jerks'
    /// bound weights `sig_u`, multipliers `yd`, `yc`), factor the interior and return the
    /// border's Schur complement; `None` on a numerical failure.
    fn factor(
        &mut self,
        b: &Block,
        sig_s: &[f64],
        sig_u: &[f64],
        yd: &[f64],
        yc: &[f64],
    ) -> Option<[f64; 25]> {
        let k = b.k();
        let n = k + 5;
        let hp = powers(self.w[n - 1]);
        self.hm.clear();
        self.hm.resize(n * n, 0.0);
        self.sep
            .add_jerk_gram(&b.rows.sep, &b.rows.phi, sig_s, &mut self.hm, n);
        self.add_border_columns(b, sig_s, yd);
        for e in 0..3 {
            add_curvature(&b.rows.ends[e], yc[e], &hp, &self.w, &mut self.hm, n);
        }
        for m in 0..k {
            self.hm[(U0 + m) * n + U0 + m] += sig_u[m];
        }
        for i in 0..n {
            for j in 0..i {
                self.hm[j * n + i] = self.hm[i * n + j];
            }
        }
        let mut schur = [0.0; 25];
        let stages = Some((&b.rows.phi[..], &self.sep.gram[..], sig_u));
        self.factor
            .factor(k, &self.hm, &self.cg, &mut schur, stages)
            .then_some(schur)
    }
}

/// Row values of one block at a point (a small reusable workspace).
#[derive(Clone, Debug, Default)]
pub(super) struct RowValues(BlockWork);

impl RowValues {
    /// The values of block `b`'s limit rows at `x`.
    pub fn rows(&mut self, p: &Problem, lay: &Layout, b: &Block, x: &[f64]) -> &[f64] {
        self.0.evaluate(p, lay, b, x);
        &self.0.d
    }
}

/// A search direction.
#[derive(Clone, Debug, Default)]
pub(super) struct Direction {
    pub dx: Vec<f64>,
    dzl: Vec<f64>,
    dzu: Vec<f64>,
    pub dyc: Vec<f64>,
    dyd: Vec<f64>,
}

impl Direction {
    /// Whether every component is finite (a failed linear solve gives NaN).
    fn finite(&self) -> bool {
        [&self.dx, &self.dzl, &self.dzu, &self.dyc, &self.dyd]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()))
    }
}

/// The solver's state over the iterations.
pub(super) struct Solver<'a> {
    p: &'a Problem,
    lay: Layout,
    lo: Vec<f64>,
    hi: Vec<f64>,
    works: Vec<BlockWork>,
    /// the reduced matrix before regularisation, and its factor
    band0: Band,
    band: Band,
    sig: Vec<f64>,
    /// reciprocal gaps to the lower and upper bounds (zero without a bound)
    rl: Vec<f64>,
    ru: Vec<f64>,
    bterm: Vec<f64>,
    rhs: Vec<f64>,
}

impl<'a> Solver<'a> {
    pub(super) fn new(p: &'a Problem) -> Solver<'a> {
        let lay = Layout::of(p);
        let (lo, hi) = bounds(p, &lay);
        let m = p.reduced_size();
        let bw = p.reduced_bandwidth();
        Solver {
            p,
            lay,
            lo,
            hi,
            works: vec![BlockWork::default(); p.blocks.len()],
            band0: Band::new(m, bw),
            band: Band::new(m, bw),
            sig: vec![0.0; lay.n],
            rl: vec![0.0; lay.n],
            ru: vec![0.0; lay.n],
            bterm: vec![0.0; lay.n],
            rhs: vec![0.0; m],
        }
    }

    /// Evaluate every block at `x`; the primal infeasibility `max(|c|, |d − s|)`.
    pub(super) fn evaluate(&mut self, x: &[f64]) -> f64 {
        let (p, lay) = (self.p, self.lay);
        let mut inf: f64 = 0.0;
        for (b, wk) in p.blocks.iter().zip(&mut self.works) {
            wk.evaluate(p, &lay, b, x);
            let row = |r: usize, d: &f64| (d - x[lay.s + b.row_off + r]).abs();
            inf = wk.c.iter().fold(inf, |m, c| m.max(c.abs()));
            inf =
                wk.d.iter()
                    .enumerate()
                    .fold(inf, |m, (r, d)| m.max(row(r, d)));
        }
        inf
    }

    /// Factor the linearisation at `it` (after [`Self::evaluate`]): every block's interior,
    /// then the reduced system, regularising the durations until it is definite. Returns the
    /// regularisation used, `None` on failure.
    pub(super) fn factorise(&mut self, it: &Iterate, delta_prev: f64) -> Option<f64> {
        let (p, lay) = (self.p, self.lay);
        // reciprocal gaps (zero where there is no bound), shared by everything this iteration
        for i in 0..lay.n {
            self.rl[i] = if self.lo[i].is_finite() {
                1.0 / (it.x[i] - self.lo[i])
            } else {
                0.0
            };
            self.ru[i] = if self.hi[i].is_finite() {
                1.0 / (self.hi[i] - it.x[i])
            } else {
                0.0
            };
            self.sig[i] = it.zl[i] * self.rl[i] + it.zu[i] * self.ru[i];
        }
        self.band0.clear();
        for (bi, b) in p.blocks.iter().enumerate() {
            let nr = b.rows.rows.len();
            let sig_s = &self.sig[lay.s + b.row_off..lay.s + b.row_off + nr];
            let sig_u = &self.sig[lay.u + b.u_off..lay.u + b.u_off + b.k()];
            let yd = &it.yd[b.row_off..b.row_off + nr];
            let schur = self.works[bi].factor(b, sig_s, sig_u, yd, &it.yc[3 * bi..3 * bi + 3])?;
            let pos = border_pos(p, b);
            for a in 0..5 {
                let Some(pa) = pos[a] else { continue };
                for c in 0..=a {
                    if let Some(pc) = pos[c] {
                        self.band0.add(pa, pc, schur[a * 5 + c]);
                    }
                }
            }
        }
        for s in 0..p.nseg {
            self.band0.add(p.h_pos(s), p.h_pos(s), self.sig[lay.h + s]);
        }
        for i in 1..p.nseg {
            for j in 0..p.nj {
                for c in 0..2 {
                    let q = lay.z + p.z_index(i, j) + c;
                    self.band0
                        .add(p.z_pos(i, j, c), p.z_pos(i, j, c), self.sig[q]);
                }
            }
        }
        let mut delta = 0.0;
        loop {
            self.band.clone_from(&self.band0);
            if delta > 0.0 {
                // IPOPT's δ_w on the border variables (durations and via states; the block
                // interiors are definite by construction)
                for i in 0..self.band.n {
                    self.band.add(i, i, delta);
                }
            }
            if self.band.cholesky() {
                return Some(delta);
            }
            delta = match (delta == 0.0, delta_prev > 0.0) {
                (true, true) => (delta_prev / 3.0).max(DELTA_W0 * 1e-6),
                (true, false) => DELTA_W0,
                (false, _) => delta * 10.0,
            };
            if delta > DELTA_W_MAX {
                if std::env::var_os("OCQS_NLP_TRACE").is_some() {
                    let bad = (0..self.band0.n)
                        .filter(|&i| !self.band0.get(i, i).is_finite())
                        .count();
                    let neg = (0..self.band0.n)
                        .filter(|&i| self.band0.get(i, i) <= 0.0)
                        .collect::<Vec<_>>();
                    eprintln!("nlp: reduced system not definite: {bad} non-finite diagonal entries, non-positive at {neg:?}; h {:?}", &it.x[..p.nseg]);
                }
                return None;
            }
        }
    }

    /// The Newton direction for the per-bound barrier targets `ml`, `mu` (module doc).
    pub(super) fn direction(&mut self, it: &Iterate, ml: &[f64], mu: &[f64], out: &mut Direction) {
        let (p, lay) = (self.p, self.lay);
        let nx = lay.n;
        for i in 0..nx {
            self.bterm[i] = mu[i] * self.ru[i] - ml[i] * self.rl[i];
        }
        self.rhs.iter_mut().for_each(|r| *r = 0.0);
        for (bi, b) in p.blocks.iter().enumerate() {
            let wk = &mut self.works[bi];
            let k = b.k();
            local_gradient(wk, (b, bi), &lay, (&self.sig, &self.bterm), it);
            wk.ri.clear();
            wk.ri.extend((0..k).map(|m| -wk.gl[U0 + m]));
            wk.ri.extend(wk.c.iter().map(|c| -c));
            let xt = wk.factor.xt(&wk.ri);
            wk.factor.solve_interior(&mut wk.ri);
            let bd = border(k);
            for (a, pa) in border_pos(p, b).into_iter().enumerate() {
                if let Some(pa) = pa {
                    self.rhs[pa] += -wk.gl[bd[a]] - xt[a];
                }
            }
        }
        for s in 0..p.nseg {
            self.rhs[p.h_pos(s)] += -1.0 - self.bterm[lay.h + s];
        }
        for i in 1..p.nseg {
            for j in 0..p.nj {
                for c in 0..2 {
                    self.rhs[p.z_pos(i, j, c)] -= self.bterm[lay.z + p.z_index(i, j) + c];
                }
            }
        }
        self.band.solve(&mut self.rhs);
        // recover the full step
        let d = out;
        d.dx.clear();
        d.dx.resize(nx, 0.0);
        d.dyc.resize(3 * p.blocks.len(), 0.0);
        d.dyd.resize(p.n_rows, 0.0);
        for s in 0..p.nseg {
            d.dx[lay.h + s] = self.rhs[p.h_pos(s)];
        }
        for i in 1..p.nseg {
            for j in 0..p.nj {
                for c in 0..2 {
                    d.dx[lay.z + p.z_index(i, j) + c] = self.rhs[p.z_pos(i, j, c)];
                }
            }
        }
        for (bi, b) in p.blocks.iter().enumerate() {
            let wk = &mut self.works[bi];
            let k = b.k();
            let n = k + 5;
            let pos = border_pos(p, b);
            let db: [f64; 5] = std::array::from_fn(|a| pos[a].map_or(0.0, |q| self.rhs[q]));
            wk.factor.back(&mut wk.ri, &db);
            d.dx[lay.u + b.u_off..lay.u + b.u_off + k].copy_from_slice(&wk.ri[..k]);
            d.dyc[3 * bi..3 * bi + 3].copy_from_slice(&wk.ri[k..]);
            // the local step (v0, a0, u, v1, a1, ĥ), reusing the gradient buffer
            let bd = border(k);
            let dl = &mut wk.gl;
            for a in 0..5 {
                dl[bd[a]] = db[a];
            }
            dl[U0..U0 + k].copy_from_slice(&wk.ri[..k]);
            let nr = b.rows.rows.len();
            let q0 = lay.s + b.row_off;
            wk.dd.resize(nr, 0.0);
            wk.sep.times(&b.rows.sep, &b.rows.phi, dl, &mut wk.dd);
            for r in 0..nr {
                let q = q0 + r;
                let dd = wk.dd[r] + wk.gh[r] * dl[n - 1];
                let ds = dd + wk.d[r] - it.x[q];
                d.dx[q] = ds;
                d.dyd[b.row_off + r] = self.sig[q] * ds - it.yd[b.row_off + r] + self.bterm[q];
            }
        }
        d.dzl.resize(nx, 0.0);
        d.dzu.resize(nx, 0.0);
        for i in 0..nx {
            // no bound: rl = zl = 0 (ru = zu = 0), so the step is zero
            d.dzl[i] = self.rl[i] * (ml[i] - it.zl[i] * d.dx[i]) - it.zl[i];
            d.dzu[i] = self.ru[i] * (mu[i] + it.zu[i] * d.dx[i]) - it.zu[i];
        }
    }

    /// Where each of `(ĥ, z, u)` sits among the unknowns of the whole Newton system of
    /// [`Self::assemble`] (`usize::MAX` for the fixed via states), and how many there are:
    /// the order of `x`, the fixed via states left out; the end-condition multipliers follow.
    fn kkt_index(&self) -> (Vec<usize>, usize) {
        let lay = self.lay;
        let mut next = 0;
        let idx = (0..lay.s)
            .map(|i| {
                let fixed_z = i >= lay.z && i < lay.u && !self.lo[i].is_finite();
                if fixed_z {
                    usize::MAX
                } else {
                    next += 1;
                    next - 1
                }
            })
            .collect();
        (idx, next)
    }

    /// The whole Newton system the block elimination solves (module doc of `kkt.rs`: the
    /// slacks and bound multipliers eliminated), over `(ĥ, z, u)` (the fixed via states left
    /// out) and the end-condition multipliers `y_c`, with the regularisations of the last
    /// [`Self::factorise`] (`delta_w` the one it returned) and the right-hand side of the
    /// targets `ml`, `mu`: lower-triangle entries (to be summed where repeated) and the
    /// right-hand side. Its solution is [`Self::kkt_solution`] of [`Self::direction`]'s.
    pub(super) fn assemble(
        &mut self,
        it: &Iterate,
        (ml, mu): (&[f64], &[f64]),
        delta_w: f64,
    ) -> super::capture::KktSystem {
        let (p, lay) = (self.p, self.lay);
        let (kidx, np) = self.kkt_index();
        let dim = np + 3 * p.blocks.len();
        for i in 0..lay.n {
            self.bterm[i] = mu[i] * self.ru[i] - ml[i] * self.rl[i];
        }
        let mut entries = Vec::new();
        let mut rhs = vec![0.0; dim];
        for (bi, b) in p.blocks.iter().enumerate() {
            let wk = &mut self.works[bi];
            local_gradient(wk, (b, bi), &lay, (&self.sig, &self.bterm), it);
            let map: Vec<usize> = local_map(p, &lay, b)
                .map(|q| kidx[q])
                .chain((0..3).map(|e| np + 3 * bi + e))
                .collect();
            wk.factor.kkt_entries(&wk.hm, &wk.cg, |i, j, v| {
                let (a, c) = (map[i], map[j]);
                if a != usize::MAX && c != usize::MAX {
                    entries.push((a.max(c), a.min(c), v));
                }
            });
            for (a, &q) in map.iter().take(b.k() + 5).enumerate() {
                if q != usize::MAX {
                    rhs[q] -= wk.gl[a];
                }
            }
            for e in 0..3 {
                rhs[np + 3 * bi + e] = -wk.c[e];
            }
        }
        for q in 0..lay.u {
            let Some(&k) = kidx.get(q).filter(|&&k| k != usize::MAX) else {
                continue;
            };
            entries.push((k, k, self.sig[q] + delta_w));
            rhs[k] -= self.bterm[q] + if q < lay.z { 1.0 } else { 0.0 };
        }
        // the block elimination's pivot order: block interiors, then the banded system's order
        let mut order = Vec::with_capacity(dim);
        for (bi, b) in p.blocks.iter().enumerate() {
            // the jerks last to first: the Riccati sweep's order (`riccati.rs`)
            order.extend((0..b.k()).rev().map(|m| kidx[lay.u + b.u_off + m]));
            order.extend((0..3).map(|e| np + 3 * bi + e));
        }
        let mut reduced = vec![usize::MAX; p.reduced_size()];
        for s in 0..p.nseg {
            reduced[p.h_pos(s)] = kidx[lay.h + s];
        }
        for i in (1..p.nseg).filter(|&i| p.z_free(i)) {
            for j in 0..p.nj {
                for c in 0..2 {
                    reduced[p.z_pos(i, j, c)] = kidx[lay.z + p.z_index(i, j) + c];
                }
            }
        }
        order.extend(reduced);
        super::capture::KktSystem {
            dim,
            primal: np,
            entries,
            rhs,
            order,
        }
    }

    /// The unknowns of [`Self::assemble`]'s system from a direction.
    pub(super) fn kkt_solution(&self, d: &Direction) -> Vec<f64> {
        let (kidx, np) = self.kkt_index();
        let mut out = vec![0.0; np + d.dyc.len()];
        for (i, &k) in kidx.iter().enumerate() {
            if k != usize::MAX {
                out[k] = d.dx[i];
            }
        }
        out[np..].copy_from_slice(&d.dyc);
        out
    }

    /// Largest steps in (0, 1] keeping primal gaps and multipliers above `(1 − τ)` of theirs.
    fn step_lengths(&self, it: &Iterate, d: &Direction, tau: f64) -> (f64, f64) {
        let (mut ap, mut ad) = (1.0f64, 1.0f64);
        // the durations are the only nonlinearity: a step that changes one by more than a
        // fraction of itself leaves the region where the linearisation holds
        for s in 0..self.p.nseg {
            let (h, dh) = (it.x[self.lay.h + s], d.dx[self.lay.h + s]);
            if dh.abs() > H_STEP * h {
                ap = ap.min(H_STEP * h / dh.abs());
            }
        }
        for i in 0..it.x.len() {
            if self.lo[i].is_finite() {
                if d.dx[i] < 0.0 {
                    ap = ap.min(-tau * (it.x[i] - self.lo[i]) / d.dx[i]);
                }
                if d.dzl[i] < 0.0 {
                    ad = ad.min(-tau * it.zl[i] / d.dzl[i]);
                }
            }
            if self.hi[i].is_finite() {
                if d.dx[i] > 0.0 {
                    ap = ap.min(tau * (self.hi[i] - it.x[i]) / d.dx[i]);
                }
                if d.dzu[i] < 0.0 {
                    ad = ad.min(-tau * it.zu[i] / d.dzu[i]);
                }
            }
        }
        (ap, ad)
    }

    /// `(Σ gap·z, number of bounds)`, after steps `(ap, ad)` along `d` if given.
    fn complementarity(&self, it: &Iterate, d: Option<(&Direction, f64, f64)>) -> (f64, usize) {
        let (mut sum, mut cnt) = (0.0, 0);
        for i in 0..it.x.len() {
            let (dx, dl, du, ap, ad) = match d {
                Some((d, ap, ad)) => (d.dx[i], d.dzl[i], d.dzu[i], ap, ad),
                None => (0.0, 0.0, 0.0, 0.0, 0.0),
            };
            if self.lo[i].is_finite() {
                sum += (it.x[i] + ap * dx - self.lo[i]) * (it.zl[i] + ad * dl);
                cnt += 1;
            }
            if self.hi[i].is_finite() {
                sum += (self.hi[i] - it.x[i] - ap * dx) * (it.zu[i] + ad * du);
                cnt += 1;
            }
        }
        (sum, cnt)
    }

    /// Scaled dual infeasibility of the iterate (after [`Self::evaluate`]).
    fn dual_error(&mut self, it: &Iterate) -> f64 {
        let (p, lay) = (self.p, self.lay);
        // the stationarity residual of every unknown, gathered in `bterm`'s buffer
        let r = &mut self.bterm;
        r.iter_mut().for_each(|v| *v = 0.0);
        for s in 0..p.nseg {
            r[lay.h + s] = 1.0;
        }
        for (bi, b) in p.blocks.iter().enumerate() {
            let wk = &mut self.works[bi];
            let n = b.k() + 5;
            wk.gl.clear();
            wk.gl.resize(n, 0.0);
            let yd = &it.yd[b.row_off..b.row_off + b.rows.rows.len()];
            wk.ys.clear();
            wk.ys.extend_from_slice(yd);
            wk.add_row_gradients(b);
            for (rr, y) in yd.iter().enumerate() {
                // slack stationarity: −y − zl + zu
                r[lay.s + b.row_off + rr] -= y;
            }
            for e in 0..3 {
                for a in 0..n {
                    wk.gl[a] += it.yc[3 * bi + e] * wk.cg[e * n + a];
                }
            }
            for (a, q) in local_map(p, &lay, b).enumerate() {
                r[q] += wk.gl[a];
            }
        }
        let mut err: f64 = 0.0;
        let mut ysum = 0.0;
        for i in 0..lay.n {
            let fixed_z = i >= lay.z && i < lay.u && !self.lo[i].is_finite();
            if !fixed_z {
                let e = (r[i] - it.zl[i] + it.zu[i]).abs();
                err = err.max(e);
                ysum += it.zl[i] + it.zu[i];
            }
        }
        let ynorm = ysum + it.yd.iter().chain(&it.yc).map(|y| y.abs()).sum::<f64>();
        let ymean = ynorm / (2 * lay.n + it.yc.len()) as f64;
        err / (ymean / DUAL_SCALE).max(1.0)
    }
}

/// Block `bi`'s part of the gradient in the Newton system's right-hand side, into `wk.gl`
/// (local variables): the rows' gradients weighted by `ỹ = Σ_s (d − s) + b_s`, the end
/// conditions' by `y_c`, and the jerks' bound terms `b_u` (`sig`, `bterm` of every unknown).
fn local_gradient(
    wk: &mut BlockWork,
    (b, bi): (&Block, usize),
    lay: &Layout,
    (sig, bterm): (&[f64], &[f64]),
    it: &Iterate,
) {
    let k = b.k();
    let n = k + 5;
    wk.gl.clear();
    wk.gl.resize(n, 0.0);
    let nr = b.rows.rows.len();
    let q0 = lay.s + b.row_off;
    let (sig, bterm_s, xs) = (&sig[q0..q0 + nr], &bterm[q0..q0 + nr], &it.x[q0..q0 + nr]);
    wk.ys.clear();
    wk.ys
        .extend((0..nr).map(|r| sig[r] * (wk.d[r] - xs[r]) + bterm_s[r]));
    wk.add_row_gradients(b);
    for e in 0..3 {
        let y = it.yc[3 * bi + e];
        for a in 0..n {
            wk.gl[a] += y * wk.cg[e * n + a];
        }
    }
    for m in 0..k {
        wk.gl[U0 + m] += bterm[lay.u + b.u_off + m];
    }
}

/// Positions in the reduced system of a block's border `(v0, a0, v1, a1, ĥ)` (`None`: fixed).
fn border_pos(p: &Problem, b: &Block) -> [Option<usize>; 5] {
    let (s, j) = (b.seg, b.joint);
    let z = |i: usize, c: usize| p.z_free(i).then(|| p.z_pos(i, j, c));
    [z(s, 0), z(s, 1), z(s + 1, 0), z(s + 1, 1), Some(p.h_pos(s))]
}

/// Growth of the KKT error a free-mode step may not exceed against the largest of the last
/// [`KKT_MEMORY`] accepted ones (IPOPT's non-monotone `kkt-error` globalisation of the adaptive
/// barrier); a step that does is taken back and the solver continues in monotone mode.
const KKT_DECREASE: f64 = 0.9999;
const KKT_MEMORY: usize = 4;
/// Monotone mode: the barrier problem counts as solved when its error is below this many μ;
/// μ then falls to `min(MU_LINEAR·μ, μ^MU_SUPERLINEAR)` (IPOPT's Fiacco–McCormick update).
const BARRIER_SOLVED: f64 = 10.0;
const MU_LINEAR: f64 = 0.2;
const MU_SUPERLINEAR: f64 = 1.5;
/// μ of the monotone mode when it is entered, relative to the mean complementarity there.
const MONOTONE_ENTRY: f64 = 0.8;
/// Backtracking steps of the filter line search before the shortest step is taken anyway.
const MAX_BACKTRACK: usize = 30;
/// Monotone steps in a row refused by the filter at every trial length after which the solve
/// has stalled (a point the filter blocks, where a restoration phase would be needed): it ends
/// as stuck rather than creeping on by `2^-MAX_BACKTRACK` steps to its iteration cap.
const STALLED_SEARCHES: usize = 5;

/// How the barrier parameter is chosen.
enum Mode {
    /// Mehrotra's adaptive μ, full fraction-to-the-boundary steps judged by the KKT error
    Free,
    /// fixed μ and a filter line search until its barrier problem is solved
    Monotone {
        mu: f64,
        filter: super::filter::Filter,
        /// the KKT error when the mode was entered: back to the free mode once it has fallen
        /// below [`MONOTONE_EXIT`] of it
        entry: f64,
    },
}

/// Fraction of the entry KKT error below which the monotone mode hands back to the free mode.
const MONOTONE_EXIT: f64 = 0.5;

impl<'a> Solver<'a> {
    /// The constraint violation `θ = Σ|c| + Σ|d − s|` and the barrier objective
    /// `φ = Σĥ − μ Σ log(gaps)` at `x` (values only); `None` outside the bounds.
    fn theta_phi(&mut self, x: &[f64], mu: f64, scratch: &mut BlockWork) -> Option<(f64, f64)> {
        let (p, lay) = (self.p, self.lay);
        let mut theta = 0.0;
        for b in &p.blocks {
            scratch.evaluate(p, &lay, b, x);
            theta += scratch.c.iter().map(|c| c.abs()).sum::<f64>();
            for (r, d) in scratch.d.iter().enumerate() {
                theta += (d - x[lay.s + b.row_off + r]).abs();
            }
        }
        let mut phi = x[lay.h..lay.h + p.nseg].iter().sum::<f64>();
        for i in 0..lay.n {
            for gap in [x[i] - self.lo[i], self.hi[i] - x[i]] {
                if gap.is_finite() {
                    if !(gap > 0.0) {
                        return None;
                    }
                    phi -= mu * gap.ln();
                }
            }
        }
        Some((theta, phi))
    }

    /// Directional derivative of the barrier objective along `d`.
    fn barrier_slope(&self, it: &Iterate, d: &Direction, mu: f64) -> f64 {
        let lay = self.lay;
        let mut g = d.dx[lay.h..lay.h + self.p.nseg].iter().sum::<f64>();
        for i in 0..lay.n {
            if self.lo[i].is_finite() {
                g -= mu * d.dx[i] / (it.x[i] - self.lo[i]);
            }
            if self.hi[i].is_finite() {
                g += mu * d.dx[i] / (self.hi[i] - it.x[i]);
            }
        }
        g
    }

    /// `max |gap·z − μ|` over every bound.
    fn centrality(&self, it: &Iterate, mu: f64) -> f64 {
        let mut e: f64 = 0.0;
        for i in 0..self.lay.n {
            if self.lo[i].is_finite() {
                e = e.max(((it.x[i] - self.lo[i]) * it.zl[i] - mu).abs());
            }
            if self.hi[i].is_finite() {
                e = e.max(((self.hi[i] - it.x[i]) * it.zu[i] - mu).abs());
            }
        }
        e
    }
}

/// Take the step `(ap, ad)` along `d`: primal and equality multipliers by `ap`, bound
/// multipliers by `ad`.
fn take_step(it: &mut Iterate, d: &Direction, ap: f64, ad: f64) {
    for i in 0..it.x.len() {
        it.x[i] += ap * d.dx[i];
        it.zl[i] += ad * d.dzl[i];
        it.zu[i] += ad * d.dzu[i];
    }
    for (y, dy) in it.yc.iter_mut().zip(&d.dyc) {
        *y += ap * dy;
    }
    for (y, dy) in it.yd.iter_mut().zip(&d.dyd) {
        *y += ap * dy;
    }
}

/// Where a solve starts.
pub(super) enum Start {
    /// a primal `(ĥ, z, u)`; slacks and multipliers are initialised here
    Cold(Vec<f64>),
    /// a whole iterate (e.g. a previous solution carried to a refined grid)
    Warm(Iterate),
}

/// Solve from `start`. Returns the last iterate and whether it converged.
///
/// Two modes (Nocedal, Wächter & Waltz 2009, as in IPOPT's adaptive barrier): *free* — μ by
/// Mehrotra's probe, the full step to the boundary, kept if the KKT error does not grow against
/// the last few; otherwise the step is taken back and the *monotone* mode solves barrier
/// problems of fixed, decreasing μ with the filter line search, returning to the free mode once
/// one is solved.
pub(super) fn solve(p: &Problem, start: Start, set: &Settings) -> Outcome {
    let mut sv = Solver::new(p);
    let mut it = match start {
        Start::Cold(x) => initial_iterate(&mut sv, &x, set),
        Start::Warm(it) => it,
    };
    let trace = std::env::var_os("OCQS_NLP_TRACE").is_some();
    let mut delta_w = 0.0;
    let mut buf = Buffers::new(&it);
    let mut mode = initial_mode(&mut sv, &it, set, &mut buf.scratch);
    let mut history: Vec<f64> = Vec::with_capacity(KKT_MEMORY);
    let mut saved: Option<Iterate> = None;
    let mut stop = Termination::new();
    // the last point of the barrier path met, for a solve that ends stuck or out of iterations
    // (`None` also when that point's barrier is above `FALLBACK_MU`: it would not be returned)
    let mut on_path: Option<Iterate> = None;
    let mut stuck = Stuck::default();
    // once a free step has been taken back, the solve stays monotone (see `next_barrier`)
    let mut free_failed = false;
    // monotone steps in a row that the filter refused at every trial length
    let mut rejections = 0;
    let failed = |it: Iterate, iter| Outcome {
        iterate: it,
        iterations: iter,
        converged: false,
    };
    let fell_back = |on_path: Option<Iterate>, it: Iterate, iter| match on_path {
        Some(point) => {
            if trace {
                eprintln!(
                    "nlp {iter:3}: stuck or out of iterations: the barrier path's last point"
                );
            }
            Outcome {
                iterate: point,
                iterations: iter,
                converged: true,
            }
        }
        None => failed(it, iter),
    };
    for iter in 0..set.max_iter {
        // a time limit fails this solve: the rounds keep the last clean solution
        if crate::interrupt::requested() || crate::interrupt::stop_at_deadline() {
            return failed(it, iter); // `plan` reports an interruption
        }
        let m = Measures::at(&mut sv, &it);
        // free mode: judge the last step by the KKT error; take it back if it grew
        if let (Mode::Free, Some(prev)) = (&mode, saved.take()) {
            let worst = history.iter().copied().fold(0.0, f64::max);
            if !(m.kkt <= KKT_DECREASE * worst) {
                it = prev;
                free_failed = true;
                let (entered, mu) = enter_monotone(&mut sv, &it, set, worst, &mut buf.scratch);
                mode = entered;
                history.clear();
                if trace {
                    let kkt = m.kkt;
                    eprintln!("nlp {iter:3}: KKT error {kkt:.2e} > {worst:.2e}: back, monotone mode at mu {mu:.2e}");
                }
                continue;
            }
        }
        let delta_prev = delta_w;
        let Some(dw) = sv.factorise(&it, delta_prev) else {
            if trace {
                eprintln!("nlp: the linearisation could not be factored");
            }
            return failed(it, iter);
        };
        delta_w = dw;
        if trace {
            trace_iteration(p, &sv.lay, &it, iter, &m, delta_w, &mode);
        }
        if stop.reached(p, &sv.lay, &it, &m, set) {
            return Outcome {
                iterate: it,
                iterations: iter,
                converged: true,
            };
        }
        if m.pinf <= ACCEPTABLE_PRIMAL && m.dinf <= ACCEPTABLE_DUAL {
            // cloned only when it could be returned (the early path points never are)
            on_path = (m.mu_avg <= FALLBACK_MU).then(|| it.clone());
        }
        if stuck.at(p, &sv.lay, &it, &m) {
            return fell_back(on_path, it, iter);
        }
        match &mut mode {
            Mode::Free => {
                let (ap, ad) = free_direction(&mut sv, &it, &m, set, &mut buf);
                super::capture::record(p, &it, delta_prev, (&buf.ml, &buf.mu_t), &buf.dir);
                if history.len() == KKT_MEMORY {
                    history.remove(0);
                }
                history.push(m.kkt);
                saved = Some(it.clone());
                if !buf.dir.finite() {
                    return failed(it, iter);
                }
                take_step(&mut it, &buf.dir, ap, ad);
            }
            Mode::Monotone { mu, filter, entry } => {
                if next_barrier(
                    &mut sv,
                    &it,
                    &m,
                    (mu, filter, *entry, !free_failed),
                    set,
                    &mut buf.scratch,
                    trace,
                ) {
                    mode = Mode::Free;
                    history.clear();
                    history.push(m.kkt);
                    continue;
                }
                let mu = *mu;
                let (ap, ad) = monotone_direction(&mut sv, &it, mu, &mut buf);
                super::capture::record(p, &it, delta_prev, (&buf.ml, &buf.mu_t), &buf.dir);
                // a point outside its bounds (a non-finite step) ends the solve as failed
                let Some((alpha, accepted)) =
                    filter_line_search(&mut sv, &it, mu, filter, ap, &mut buf)
                else {
                    return failed(it, iter);
                };
                rejections = if accepted { 0 } else { rejections + 1 };
                if rejections >= STALLED_SEARCHES {
                    if trace {
                        eprintln!("nlp {iter:3}: the line search stalled");
                    }
                    return fell_back(on_path, it, iter);
                }
                if trace {
                    eprintln!("      monotone mu {mu:.2e}: step {alpha:.2e} of {ap:.2e}");
                }
                if !buf.dir.finite() {
                    return failed(it, iter);
                }
                take_step(&mut it, &buf.dir, alpha, ad);
            }
        }
    }
    fell_back(on_path, it, set.max_iter)
}

/// How long the iterate has not moved (see [`STUCK_ITERATIONS`]).
#[derive(Default)]
struct Stuck {
    last: Option<(f64, f64)>,
    run: usize,
}

impl Stuck {
    /// Whether `it` (with measures `m`) has been the same point for [`STUCK_ITERATIONS`].
    fn at(&mut self, p: &Problem, lay: &Layout, it: &Iterate, m: &Measures) -> bool {
        let now = (it.x[lay.h..lay.h + p.nseg].iter().sum::<f64>(), m.pinf);
        self.run = if self.last == Some(now) {
            self.run + 1
        } else {
            0
        };
        self.last = Some(now);
        self.run >= STUCK_ITERATIONS
    }
}

/// Work vectors of [`solve`], allocated once and reused by every iteration.
struct Buffers {
    /// the affine (predictor) direction of the free mode
    aff: Direction,
    /// the direction taken
    dir: Direction,
    /// per-bound complementarity targets `μ_l`, `μ_u`
    ml: Vec<f64>,
    mu_t: Vec<f64>,
    /// zero targets (the affine probe)
    zero: Vec<f64>,
    /// the trial point of the line search
    trial: Vec<f64>,
    scratch: BlockWork,
}

impl Buffers {
    fn new(it: &Iterate) -> Buffers {
        let n = it.x.len();
        Buffers {
            aff: Direction::default(),
            dir: Direction::default(),
            ml: vec![0.0; n],
            mu_t: vec![0.0; n],
            zero: vec![0.0; n],
            trial: it.x.clone(),
            scratch: BlockWork::default(),
        }
    }
}

/// The error measures of an iterate (the rows evaluated at it as a side effect).
struct Measures {
    /// primal error
    pinf: f64,
    /// scaled dual error
    dinf: f64,
    /// sum of the complementarity products
    csum: f64,
    /// their mean
    mu_avg: f64,
    /// the KKT error `pinf + dinf + mu_avg`
    kkt: f64,
}

impl Measures {
    fn at(sv: &mut Solver, it: &Iterate) -> Measures {
        let pinf = sv.evaluate(&it.x);
        let (csum, ccnt) = sv.complementarity(it, None);
        let mu_avg = csum / ccnt.max(1) as f64;
        let dinf = sv.dual_error(it);
        Measures {
            pinf,
            dinf,
            csum,
            mu_avg,
            kkt: pinf + dinf + mu_avg,
        }
    }
}

/// The mode of the first iteration: monotone at `μ0` with a filter sized by the start's
/// violation when the settings ask for it (a cold start), free otherwise.
fn initial_mode(sv: &mut Solver, it: &Iterate, set: &Settings, scratch: &mut BlockWork) -> Mode {
    if !set.monotone_start {
        return Mode::Free;
    }
    sv.evaluate(&it.x);
    let theta0 = sv.theta_phi(&it.x, set.mu0, scratch).map_or(1.0, |t| t.0);
    Mode::Monotone {
        mu: set.mu0,
        filter: super::filter::Filter::new(theta0),
        entry: f64::INFINITY,
    }
}

/// The monotone mode entered at `it` (a free step just taken back): μ a fraction of the mean
/// complementarity there, a fresh filter, `worst` the KKT error to fall below. Returns the
/// mode and the μ before its floor (for the trace).
fn enter_monotone(
    sv: &mut Solver,
    it: &Iterate,
    set: &Settings,
    worst: f64,
    scratch: &mut BlockWork,
) -> (Mode, f64) {
    sv.evaluate(&it.x);
    let (c, n) = sv.complementarity(it, None);
    let mu = MONOTONE_ENTRY * c / n.max(1) as f64;
    let theta0 = sv.theta_phi(&it.x, mu, scratch).map_or(1.0, |t| t.0);
    let mode = Mode::Monotone {
        mu: mu.max(set.tol * MU_FLOOR),
        filter: super::filter::Filter::new(theta0),
        entry: worst,
    };
    (mode, mu)
}

/// One line of the `OCQS_NLP_TRACE` trace: the total duration and the error measures.
fn trace_iteration(
    p: &Problem,
    lay: &Layout,
    it: &Iterate,
    iter: usize,
    m: &Measures,
    delta_w: f64,
    mode: &Mode,
) {
    let (pinf, dinf, mu_avg) = (m.pinf, m.dinf, m.mu_avg);
    eprintln!(
        "nlp {iter:3}: total {:.9} primal {pinf:.2e} dual {dinf:.2e} mu {mu_avg:.2e} delta_w {delta_w:.1e} {}",
        it.x[lay.h..lay.h + p.nseg].iter().sum::<f64>() * p.time,
        if matches!(mode, Mode::Free) { "free" } else { "monotone" }
    );
}

/// The termination test's memory: how many acceptable iterations in a row, and the last total.
struct Termination {
    acceptable_run: usize,
    last_total: f64,
}

impl Termination {
    fn new() -> Termination {
        Termination {
            acceptable_run: 0,
            last_total: f64::INFINITY,
        }
    }

    /// Whether `it` is the solution: converged, or stalled at an acceptable point for
    /// [`ACCEPTABLE_ITERATIONS`] iterations.
    ///
    /// (The dual error of a degenerate problem can stop falling short of the tolerance while
    /// the point is feasible and the barrier gone: IPOPT's "acceptable" termination. Also
    /// acceptable: a feasible point without barrier whose total no longer moves — the dual
    /// residual left on jerks that nothing active depends on, in a block that does not bind, is
    /// a degeneracy of the multipliers, not of the durations. And a still, dual-acceptable
    /// point whose barrier stalled just above the tolerance: the monotone mode's line search
    /// can no longer move it, and each such iteration costs tens of backtracking evaluations.)
    fn reached(
        &mut self,
        p: &Problem,
        lay: &Layout,
        it: &Iterate,
        m: &Measures,
        set: &Settings,
    ) -> bool {
        let (pinf, dinf, mu_avg) = (m.pinf, m.dinf, m.mu_avg);
        let total: f64 = it.x[lay.h..lay.h + p.nseg].iter().sum();
        let still = (total - self.last_total).abs() <= STILL * total;
        self.last_total = total;
        let acceptable = pinf <= ACCEPTABLE_PRIMAL
            && ((mu_avg <= set.tol && (dinf <= ACCEPTABLE_DUAL || still))
                || (mu_avg <= ACCEPTABLE_MU * set.tol && dinf <= STALLED_DUAL && still));
        self.acceptable_run = if acceptable {
            self.acceptable_run + 1
        } else {
            0
        };
        (pinf <= set.tol && dinf <= set.dual_tol && mu_avg <= set.tol)
            || self.acceptable_run >= ACCEPTABLE_ITERATIONS
    }
}

/// The free mode's direction into `buf.dir` (Mehrotra's predictor–corrector) and its
/// fraction-to-the-boundary step lengths `(primal, dual)`.
fn free_direction(
    sv: &mut Solver,
    it: &Iterate,
    m: &Measures,
    set: &Settings,
    buf: &mut Buffers,
) -> (f64, f64) {
    // predictor: the affine direction (μ = 0) and how far it gets
    sv.direction(it, &buf.zero, &buf.zero, &mut buf.aff);
    let (ap, ad) = sv.step_lengths(it, &buf.aff, 1.0);
    let (caff, _) = sv.complementarity(it, Some((&buf.aff, ap, ad)));
    // Mehrotra's centring: (affine complementarity / current)^3
    let sigma = (caff / m.csum.max(f64::MIN_POSITIVE))
        .clamp(0.0, 1.0)
        .powi(3);
    let mu = (sigma * m.mu_avg).max(set.tol * MU_FLOOR);
    // corrector: target μ less the affine step's second-order term
    let aff = &buf.aff;
    for i in 0..sv.lay.n {
        buf.ml[i] = if sv.lo[i].is_finite() {
            mu - aff.dx[i] * aff.dzl[i]
        } else {
            0.0
        };
        buf.mu_t[i] = if sv.hi[i].is_finite() {
            mu + aff.dx[i] * aff.dzu[i]
        } else {
            0.0
        };
    }
    sv.direction(it, &buf.ml, &buf.mu_t, &mut buf.dir);
    sv.step_lengths(it, &buf.dir, TAU_MIN.max(1.0 - mu))
}

/// Monotone mode, before its step: if the barrier problem at `mu` is solved, either hand back
/// to the free mode (returns `true`: `may_free` and the KKT error has fallen below
/// [`MONOTONE_EXIT`] of `entry`) or lower μ by the Fiacco–McCormick update and forget the filter.
/// (`may_free` is false once a free step of this solve was taken back: going back to the free
/// mode after that costs a wasted factorisation each time its step is refused again, and on the
/// suite of docs/strict.md §4c it never paid.)
fn next_barrier(
    sv: &mut Solver,
    it: &Iterate,
    m: &Measures,
    (mu, filter, entry, may_free): (&mut f64, &mut super::filter::Filter, f64, bool),
    set: &Settings,
    scratch: &mut BlockWork,
    trace: bool,
) -> bool {
    let e_mu = m.pinf.max(m.dinf).max(sv.centrality(it, *mu));
    if e_mu > BARRIER_SOLVED * *mu {
        return false;
    }
    if may_free && m.kkt <= MONOTONE_EXIT * entry {
        if trace {
            eprintln!("      barrier problem at mu {mu:.2e} solved: free mode");
        }
        return true;
    }
    *mu = (MU_LINEAR * *mu)
        .min(mu.powf(MU_SUPERLINEAR))
        .max(set.tol * MU_FLOOR);
    *filter = super::filter::Filter::new(sv.theta_phi(&it.x, *mu, scratch).map_or(1.0, |t| t.0));
    if trace {
        eprintln!("      barrier problem solved: mu {mu:.2e}");
    }
    false
}

/// The monotone mode's direction into `buf.dir` (every bound's target `mu`) and its
/// fraction-to-the-boundary step lengths `(primal, dual)`.
fn monotone_direction(sv: &mut Solver, it: &Iterate, mu: f64, buf: &mut Buffers) -> (f64, f64) {
    for i in 0..sv.lay.n {
        buf.ml[i] = if sv.lo[i].is_finite() { mu } else { 0.0 };
        buf.mu_t[i] = if sv.hi[i].is_finite() { mu } else { 0.0 };
    }
    sv.direction(it, &buf.ml, &buf.mu_t, &mut buf.dir);
    sv.step_lengths(it, &buf.dir, TAU_MIN.max(1.0 - mu))
}

/// The filter line search along `buf.dir` from the primal step `ap`: halved until the filter
/// accepts, at most [`MAX_BACKTRACK`] times (then the shortest step is taken anyway). Returns
/// the step and whether the filter accepted it; `None` when `it` itself is outside its bounds.
fn filter_line_search(
    sv: &mut Solver,
    it: &Iterate,
    mu: f64,
    filter: &mut super::filter::Filter,
    ap: f64,
    buf: &mut Buffers,
) -> Option<(f64, bool)> {
    let cur = sv.theta_phi(&it.x, mu, &mut buf.scratch)?;
    let gphi = sv.barrier_slope(it, &buf.dir, mu);
    let mut alpha = ap;
    for _ in 0..MAX_BACKTRACK {
        for i in 0..sv.lay.n {
            buf.trial[i] = it.x[i] + alpha * buf.dir.dx[i];
        }
        let t = sv
            .theta_phi(&buf.trial, mu, &mut buf.scratch)
            .unwrap_or((f64::INFINITY, f64::INFINITY));
        if filter.accept(cur, gphi, alpha, t) {
            return Some((alpha, true));
        }
        alpha *= 0.5;
    }
    Some((alpha, false))
}

/// The start: the given primal `(ĥ, z, u)` pushed inside its bounds, slacks at the rows' values
/// (pushed inside theirs), bound multipliers at `μ0/gap`, row multipliers from the slacks'
/// stationarity, end-condition multipliers zero.
fn initial_iterate(sv: &mut Solver, start: &[f64], set: &Settings) -> Iterate {
    let (p, lay) = (sv.p, sv.lay);
    let mut x = vec![0.0; lay.n];
    x[..lay.s].copy_from_slice(&start[..lay.s]);
    sv.evaluate(&x);
    for (b, wk) in p.blocks.iter().zip(&sv.works) {
        x[lay.s + b.row_off..lay.s + b.row_off + wk.d.len()].copy_from_slice(&wk.d);
    }
    for i in 0..lay.n {
        let (l, h) = (sv.lo[i], sv.hi[i]);
        if l.is_finite() && h.is_finite() {
            let m = set.push * (h - l);
            x[i] = x[i].clamp(l + m, h - m);
        } else if l.is_finite() {
            x[i] = x[i].max(l + set.push * l.abs().max(1.0));
        } else if h.is_finite() {
            x[i] = x[i].min(h - set.push * h.abs().max(1.0));
        }
    }
    let zl: Vec<f64> = (0..lay.n)
        .map(|i| {
            if sv.lo[i].is_finite() {
                set.mu0 / (x[i] - sv.lo[i])
            } else {
                0.0
            }
        })
        .collect();
    let zu: Vec<f64> = (0..lay.n)
        .map(|i| {
            if sv.hi[i].is_finite() {
                set.mu0 / (sv.hi[i] - x[i])
            } else {
                0.0
            }
        })
        .collect();
    let yd = (0..p.n_rows)
        .map(|r| zu[lay.s + r] - zl[lay.s + r])
        .collect();
    Iterate {
        x,
        zl,
        zu,
        yc: vec![0.0; 3 * p.blocks.len()],
        yd,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strict::nlp::transcription::Hulls;
    use crate::task::Task;
    use crate::task::{LimitsSpec, TaskSpec};
    use nalgebra::{DMatrix, DVector};

    fn small_task(position: bool) -> Task {
        Task::new(TaskSpec {
            angle_unit: "rad".into(),
            via_points: vec![
                vec![0.0, 0.5],
                vec![1.0, -0.3],
                vec![1.5, 0.4],
                vec![0.2, 0.1],
            ],
            limits: LimitsSpec {
                velocity: vec![1.0, 1.5],
                acceleration: vec![2.0, 1.2],
                jerk: vec![5.0, 3.0],
                position: position.then(|| vec![[-1.0, 2.0], [-1.0, 1.0]]),
                ..Default::default()
            },
            ..Default::default()
        })
        .unwrap()
    }

    fn small_problem(position: bool) -> (Problem, Vec<f64>) {
        let task = small_task(position);
        let grids = vec![vec![vec![0.2, 0.5, 0.3]; 3]; 2];
        // hull rows on some pieces only
        let hl = Hulls {
            velocity: vec![true, false, true],
            position: vec![false, true, true],
        };
        let hulls = vec![vec![hl; 3]; 2];
        let p = Problem::new(&task, &grids, &hulls, 2.0);
        let x0 = super::super::start::start(&p);
        (p, x0)
    }

    fn rnd(seed: &mut u64) -> f64 {
        super::super::test_uniform(seed)
    }

    /// The analytic row and end-condition gradients agree with central differences of the values.
    #[test]
    fn gradients_match_finite_differences() {
        let (p, x0) = small_problem(true);
        let lay = Layout::of(&p);
        let mut x = vec![0.0; lay.n];
        x[..lay.s].copy_from_slice(&x0);
        for b in &p.blocks {
            let n = b.k() + 5;
            let mut wk = BlockWork::default();
            wk.evaluate(&p, &lay, b, &x);
            let nr = b.rows.rows.len();
            // dense gradient of each row from its support
            let mut dense = vec![0.0; nr * n];
            for r in 0..nr {
                let row = &mut dense[r * n..(r + 1) * n];
                wk.sep
                    .dense_gradient(&b.rows.sep[r], r, &b.rows.phi, wk.gh[r], row);
            }
            for (a, q) in local_map(&p, &lay, b).enumerate() {
                let eps = 1e-6;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[q] += eps;
                xm[q] -= eps;
                let (mut wp, mut wm) = (BlockWork::default(), BlockWork::default());
                wp.evaluate(&p, &lay, b, &xp);
                wm.evaluate(&p, &lay, b, &xm);
                for r in 0..nr {
                    let fd = (wp.d[r] - wm.d[r]) / (2.0 * eps);
                    assert!(
                        (fd - dense[r * n + a]).abs() < 1e-6 * (1.0 + fd.abs()),
                        "row {r} var {a}"
                    );
                }
                for e in 0..3 {
                    let fd = (wp.c[e] - wm.c[e]) / (2.0 * eps);
                    assert!(
                        (fd - wk.cg[e * n + a]).abs() < 1e-6 * (1.0 + fd.abs()),
                        "end {e} var {a}"
                    );
                }
            }
        }
    }

    /// The structured Newton direction equals a dense solve of the full primal–dual system,
    /// whose Jacobian is taken by finite differences of the KKT residual (so the curvature,
    /// the slack elimination and the block elimination are all checked).
    #[test]
    fn direction_matches_a_dense_newton_solve() {
        for position in [false, true] {
            let (p, x0) = small_problem(position);
            let mut sv = Solver::new(&p);
            let lay = sv.lay;
            let (lo, hi) = (sv.lo.clone(), sv.hi.clone());
            let mut it = initial_iterate(&mut sv, &x0, &Settings::default());
            let mut seed = 3u64;
            for v in it.yc.iter_mut().chain(it.yd.iter_mut()) {
                *v = 0.1 * (rnd(&mut seed) - 0.5);
            }
            for i in 0..lay.n {
                it.zl[i] *= 0.5 + rnd(&mut seed);
                it.zu[i] *= 0.5 + rnd(&mut seed);
            }
            let mu_t = 0.03;
            let ml: Vec<f64> = (0..lay.n)
                .map(|i| if lo[i].is_finite() { mu_t } else { 0.0 })
                .collect();
            let mu: Vec<f64> = (0..lay.n)
                .map(|i| if hi[i].is_finite() { mu_t } else { 0.0 })
                .collect();
            sv.evaluate(&it.x);
            let dw = sv.factorise(&it, 0.0).expect("factors");
            assert_eq!(dw, 0.0, "this test needs an iterate without regularisation");
            let mut d = Direction::default();
            sv.direction(&it, &ml, &mu, &mut d);
            // unknowns: free entries of x, y_c, y_d, zl (finite lo), zu (finite hi)
            let free: Vec<usize> = (0..lay.n)
                .filter(|&i| !(i >= lay.z && i < lay.u && !lo[i].is_finite()))
                .collect();
            let lows: Vec<usize> = (0..lay.n).filter(|&i| lo[i].is_finite()).collect();
            let highs: Vec<usize> = (0..lay.n).filter(|&i| hi[i].is_finite()).collect();
            let nunk = free.len() + it.yc.len() + it.yd.len() + lows.len() + highs.len();
            let pack = |it: &Iterate| -> Vec<f64> {
                free.iter()
                    .map(|&i| it.x[i])
                    .chain(it.yc.iter().copied())
                    .chain(it.yd.iter().copied())
                    .chain(lows.iter().map(|&i| it.zl[i]))
                    .chain(highs.iter().map(|&i| it.zu[i]))
                    .collect()
            };
            let unpack = |v: &[f64]| -> Iterate {
                let mut o = it.clone();
                let mut q = 0;
                let mut next = || {
                    q += 1;
                    v[q - 1]
                };
                for &i in &free {
                    o.x[i] = next();
                }
                for y in o.yc.iter_mut().chain(o.yd.iter_mut()) {
                    *y = next();
                }
                for &i in &lows {
                    o.zl[i] = next();
                }
                for &i in &highs {
                    o.zu[i] = next();
                }
                o
            };
            // the perturbed KKT residual, from the analytic first derivatives
            let residual = |v: &[f64]| -> Vec<f64> {
                let o = unpack(v);
                let mut rx = vec![0.0; lay.n];
                for s in 0..p.nseg {
                    rx[lay.h + s] = 1.0;
                }
                let mut cres = Vec::new();
                let mut dres = vec![0.0; p.n_rows];
                for (bi, b) in p.blocks.iter().enumerate() {
                    let n = b.k() + 5;
                    let mut wk = BlockWork::default();
                    wk.evaluate(&p, &lay, b, &o.x);
                    let map: Vec<usize> = local_map(&p, &lay, b).collect();
                    let mut g = vec![0.0; n];
                    for r in 0..b.rows.rows.len() {
                        let y = o.yd[b.row_off + r];
                        wk.sep
                            .dense_gradient(&b.rows.sep[r], r, &b.rows.phi, wk.gh[r], &mut g);
                        for (a, ga) in g.iter().enumerate() {
                            rx[map[a]] += y * ga;
                        }
                        let qs = lay.s + b.row_off + r;
                        rx[qs] -= y;
                        dres[b.row_off + r] = wk.d[r] - o.x[qs];
                    }
                    for e in 0..3 {
                        for (a, &q) in map.iter().enumerate() {
                            rx[q] += o.yc[3 * bi + e] * wk.cg[e * n + a];
                        }
                    }
                    cres.extend_from_slice(&wk.c);
                }
                let mut out: Vec<f64> = free.iter().map(|&i| rx[i] - o.zl[i] + o.zu[i]).collect();
                out.extend(cres);
                out.extend(dres);
                out.extend(lows.iter().map(|&i| (o.x[i] - lo[i]) * o.zl[i] - ml[i]));
                out.extend(highs.iter().map(|&i| (hi[i] - o.x[i]) * o.zu[i] - mu[i]));
                out
            };
            let v0 = pack(&it);
            let f0 = residual(&v0);
            let mut jac = DMatrix::<f64>::zeros(nunk, nunk);
            for c in 0..nunk {
                let eps = 1e-6 * (1.0 + v0[c].abs());
                let (mut vp, mut vm) = (v0.clone(), v0.clone());
                vp[c] += eps;
                vm[c] -= eps;
                let (fp, fm) = (residual(&vp), residual(&vm));
                for r in 0..nunk {
                    jac[(r, c)] = (fp[r] - fm[r]) / (2.0 * eps);
                }
            }
            let want = jac.lu().solve(&(-DVector::from_vec(f0))).expect("regular");
            let got: Vec<f64> = free
                .iter()
                .map(|&i| d.dx[i])
                .chain(d.dyc.iter().copied())
                .chain(d.dyd.iter().copied())
                .chain(lows.iter().map(|&i| d.dzl[i]))
                .chain(highs.iter().map(|&i| d.dzu[i]))
                .collect();
            let scale = want.amax().max(1.0);
            for q in 0..nunk {
                assert!(
                    (got[q] - want[q]).abs() < 1e-5 * scale,
                    "unknown {q} of {nunk}: {} vs {}",
                    got[q],
                    want[q]
                );
            }
        }
    }

    /// `b − A x` for the symmetric system given by its lower triangle.
    fn residual_vec(k: &crate::strict::nlp::KktSystem, x: &[f64]) -> Vec<f64> {
        let mut r = k.rhs.clone();
        for &(i, j, v) in &k.entries {
            r[i] -= v * x[j];
            if i != j {
                r[j] -= v * x[i];
            }
        }
        r
    }

    /// `‖b − A x‖ / ‖b‖`.
    fn residual(k: &crate::strict::nlp::KktSystem, x: &[f64]) -> f64 {
        let n2 = |v: &[f64]| v.iter().map(|y| y * y).sum::<f64>().sqrt();
        n2(&residual_vec(k, x)) / n2(&k.rhs)
    }

    /// A whole Newton system solved by faer's sparse LDLᵀ (no pivoting), as
    /// `examples/bench_kkt_faer.rs` solves it: in the block elimination's pivot order, or with
    /// faer's AMD ordering and iterative refinement (its tiny `−δ_c` pivots, met before the
    /// jerks they couple to, make the unrefined solve inaccurate).
    fn faer_solve(k: &crate::strict::nlp::KktSystem, block_order: bool) -> Vec<f64> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
        use faer::perm::PermRef;
        use faer::sparse::linalg::cholesky::{
            factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering,
        };
        use faer::sparse::{SparseColMat, Triplet};
        use faer::{Conj, MatMut, Par, Side};
        let trip: Vec<Triplet<usize, usize, f64>> = k
            .entries
            .iter()
            .map(|&(i, j, v)| Triplet::new(i, j, v))
            .collect();
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(k.dim, k.dim, &trip).unwrap();
        let mut inv = vec![0; k.dim];
        for (i, &o) in k.order.iter().enumerate() {
            inv[o] = i;
        }
        let ord = if block_order {
            SymmetricOrdering::Custom(PermRef::new_checked(&k.order, &inv, k.dim))
        } else {
            SymmetricOrdering::Amd
        };
        let sym = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            ord,
            CholeskySymbolicParams::default(),
        )
        .unwrap();
        let mut l = vec![0.0; sym.len_val()];
        let mut mem = MemBuffer::new(
            sym.factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default())
                .or(sym.solve_in_place_scratch::<f64>(1, Par::Seq)),
        );
        let ldlt = sym
            .factorize_numeric_ldlt(
                &mut l,
                a.as_ref(),
                Side::Lower,
                LdltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .unwrap();
        let mut solve = |v: &mut [f64]| {
            ldlt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(v, k.dim, 1),
                Par::Seq,
                MemStack::new(&mut mem),
            )
        };
        let mut x = k.rhs.clone();
        solve(&mut x);
        for _ in 0..10 {
            if residual(k, &x) < 1e-14 {
                break;
            }
            let mut r = residual_vec(k, &x);
            solve(&mut r);
            x.iter_mut().zip(&r).for_each(|(xi, ri)| *xi += ri);
        }
        x
    }

    /// `‖a − b‖ / ‖b‖` (Euclidean norms).
    fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
        let d = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
        (d / b.iter().map(|y| y * y).sum::<f64>()).sqrt()
    }

    /// Residual, relative to the right-hand side's norm, of a solution of a system at rounding
    /// level (the block elimination's on a perturbed iterate).
    const ROUNDING_RESIDUAL: f64 = 1e-12;
    /// Relative difference of two solutions of the same well-conditioned system.
    const SAME_SOLUTION: f64 = 1e-8;
    /// Residual left by any solve of a captured system: the late ones are ill-conditioned
    /// (barrier weights ~ 1/μ), a different system would leave residuals of order one.
    const CAPTURED_RESIDUAL: f64 = 1e-6;
    /// Largest 2-norm condition number of a captured system on which the two solutions are
    /// compared (above it a residual-sized difference in the data moves the solution visibly).
    const WELL_CONDITIONED: f64 = 1e10;

    /// The assembled system's matrix, dense: the lower triangle summed where repeated, mirrored.
    fn dense_matrix(k: &crate::strict::nlp::KktSystem) -> DMatrix<f64> {
        let mut a = DMatrix::<f64>::zeros(k.dim, k.dim);
        for &(i, j, v) in &k.entries {
            a[(i, j)] += v;
            if i != j {
                a[(j, i)] += v;
            }
        }
        a
    }

    /// A whole Newton system solved by nalgebra's dense LU with partial pivoting, the test's
    /// reference: the pivots are chosen by size in each column, so it does not break down on a
    /// nonsingular system however its pivots are scaled.
    fn pivoted_solve(k: &crate::strict::nlp::KktSystem) -> Vec<f64> {
        let x = dense_matrix(k)
            .lu()
            .solve(&DVector::from_column_slice(&k.rhs))
            .expect("a nonsingular Newton system");
        x.as_slice().to_vec()
    }

    /// The 2-norm condition number `σ_max / σ_min` (infinite if `σ_min` is zero).
    fn condition(k: &crate::strict::nlp::KktSystem) -> f64 {
        let sv = dense_matrix(k).singular_values();
        sv.max() / sv.min()
    }

    /// The assembled system and the block elimination's solution on a perturbed iterate of the
    /// small task (multipliers moved off the start's, target complementarities 0.02 and 0.03).
    fn perturbed_system(position: bool) -> (crate::strict::nlp::KktSystem, Vec<f64>) {
        let (p, x0) = small_problem(position);
        let mut sv = Solver::new(&p);
        let lay = sv.lay;
        let mut it = initial_iterate(&mut sv, &x0, &Settings::default());
        let mut seed = 5u64;
        for v in it.yc.iter_mut().chain(it.yd.iter_mut()) {
            *v = 0.1 * (rnd(&mut seed) - 0.5);
        }
        for i in 0..lay.n {
            it.zl[i] *= 0.5 + rnd(&mut seed);
            it.zu[i] *= 0.5 + rnd(&mut seed);
        }
        let target = |b: &[f64], m: f64| -> Vec<f64> {
            b.iter()
                .map(|v| if v.is_finite() { m } else { 0.0 })
                .collect()
        };
        let (ml, mu) = (target(&sv.lo, 0.02), target(&sv.hi, 0.03));
        sv.evaluate(&it.x);
        let dw = sv.factorise(&it, 0.0).expect("factors");
        let mut d = Direction::default();
        sv.direction(&it, &ml, &mu, &mut d);
        let kkt = sv.assemble(&it, (&ml, &mu), dw);
        assert_eq!(kkt.dim, kkt.primal + it.yc.len());
        let xb = sv.kkt_solution(&d);
        (kkt, xb)
    }

    /// On the perturbed iterate (a well-conditioned system) the block elimination's solution
    /// is at rounding level in the assembled system and equals the pivoted reference's and
    /// faer's sparse LDLᵀ's, in either ordering.
    fn check_perturbed_iterate(position: bool) {
        let (kkt, xb) = perturbed_system(position);
        let res = residual(&kkt, &xb);
        assert!(
            res < ROUNDING_RESIDUAL,
            "position {position}: residual {res:e}"
        );
        let rel = relative_difference(&xb, &pivoted_solve(&kkt));
        assert!(
            rel < SAME_SOLUTION,
            "position {position}: {rel:e} from the pivoted LU"
        );
        for block_order in [true, false] {
            let xf = faer_solve(&kkt, block_order);
            let rel = relative_difference(&xf, &xb);
            assert!(
                rel < SAME_SOLUTION,
                "position {position}, block order {block_order}: relative difference \
                 {rel:e}, residual {:e}",
                residual(&kkt, &xf)
            );
        }
    }

    /// At every iteration of a design of the small task the captured system's block
    /// elimination reproduces the interior point's own direction exactly, and it and the
    /// pivoted reference both leave residuals below [`CAPTURED_RESIDUAL`] in the assembled
    /// system; where the system is well-conditioned the two solutions agree. Returns how many
    /// systems were compared.
    fn check_captured_design() -> usize {
        let task = small_task(true);
        let select: Vec<usize> = (0..1000).collect();
        let (out, seen, systems) = crate::strict::nlp::capture_newton_systems(&select, || {
            super::super::design(&task, None, &super::super::NlpOptions::default())
        });
        assert!(out.is_ok());
        assert!(seen > 5 && systems.len() == seen, "{seen} iterations");
        let mut compared = 0;
        for sys in &systems {
            let mut bs = sys.solver();
            assert!(bs.factor());
            bs.solve();
            let got = bs.solution();
            let i = sys.index();
            assert_eq!(got, bs.recorded(), "iteration {i}");
            let kkt = bs.kkt();
            let want = pivoted_solve(&kkt);
            let (res, res_ref) = (residual(&kkt, &got), residual(&kkt, &want));
            assert!(res < CAPTURED_RESIDUAL, "iteration {i}: residual {res:e}");
            assert!(
                res_ref < CAPTURED_RESIDUAL,
                "iteration {i}: LU's {res_ref:e}"
            );
            if condition(&kkt) <= WELL_CONDITIONED {
                let rel = relative_difference(&got, &want);
                assert!(
                    rel < SAME_SOLUTION,
                    "iteration {i}: {rel:e} from the pivoted LU"
                );
                compared += 1;
            }
        }
        compared
    }

    /// The whole Newton system assembled for the sparse comparison (`Solver::assemble`) is
    /// the one the block elimination solves, checked against an independent solve of it: a
    /// dense LU with partial pivoting. On a perturbed iterate of a small task the two (and
    /// faer's sparse LDLᵀ) give the same direction; at every iteration of a design of the task
    /// both leave small residuals in the assembled system, and their directions agree on the
    /// systems with a condition number up to [`WELL_CONDITIONED`].
    ///
    /// The reference there is pivoted because the late systems are quasi-definite but badly
    /// scaled (barrier weights ~ 1/μ, 2-norm condition numbers near or beyond 1/ε): an LDLᵀ with
    /// its pivot order fixed in advance, as faer's sparse one, can meet a pivot that rounding
    /// has left tiny and break down (it did on one late system of this design, docs/strict.md
    /// §4c), whereas partial pivoting chooses each pivot by size and cannot break down on a
    /// nonsingular system. On those systems the solution is not determined to working
    /// precision, so two sound solves agree in their residuals, not in their digits.
    #[test]
    fn assembled_kkt_matches_block_elimination() {
        for position in [false, true] {
            check_perturbed_iterate(position);
        }
        let compared = check_captured_design();
        assert!(
            compared > 10,
            "{compared} well-conditioned systems compared"
        );
    }
}
