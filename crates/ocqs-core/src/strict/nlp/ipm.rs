//! A primal–dual interior point for the full-space problem of `problem.rs` (beyond the paper):
//! Newton steps on the barrier KKT conditions with the exact Lagrangian curvature, the adaptive
//! barrier parameter of Mehrotra's predictor–corrector (an affine probe with the same
//! factorisation decides how far μ falls; its second-order term corrects the step),
//! fraction-to-the-boundary step lengths, and an ℓ1-penalty merit line search. The structured
//! linear algebra is `kkt.rs`.
//!
//! Unknowns in one vector `x = (ĥ, z, u, s)`: durations, via states (those at the first and
//! last via point fixed), jerks, and one slack per limit row (`d(x) − s = 0`,
//! `lo ≤ s ≤ hi`); bounds on `ĥ` (below), `z`, `u` and `s` carry multipliers `zl, zu ≥ 0`; the
//! end conditions `c(x) = 0` multipliers `y_c`, the rows `y_d`.

use super::dense::Band;
use super::kkt::{border, BlockFactor};
use super::problem::Problem;
use super::transcription::U0;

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
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iter: 200,
            tol: 1e-9,
            dual_tol: 1e-6,
            mu0: 0.1,
            push: 1e-2,
        }
    }
}

/// Fraction-to-the-boundary factor (at least; `1 − μ` when that is closer to one).
const TAU_MIN: f64 = 0.99;
/// Armijo constant of the merit line search.
const ARMIJO: f64 = 1e-4;
/// Backtracking steps before a step is taken anyway.
const MAX_BACKTRACK: usize = 0;
/// Smallest barrier parameter, relative to the tolerance: below it the barrier weights reach
/// `1/μ` and the reduced system's durations rows lose their accuracy.
const MU_FLOOR: f64 = 0.1;
/// First regularisation of the durations' diagonal when the inertia is wrong.
const DELTA_W0: f64 = 1e-6;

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
    /// final scaled errors (primal, dual, complementarity)
    pub errors: [f64; 3],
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
    lo[lay.h..lay.h + p.nseg].fill(p.h_min);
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

/// A block's local variables `(v0, a0, u, v1, a1)` and `ĥ` gathered from `x`.
fn gather(p: &Problem, lay: &Layout, bi: usize, x: &[f64], w: &mut Vec<f64>) -> f64 {
    let b = &p.blocks[bi];
    let k = b.k();
    w.clear();
    let z0 = lay.z + p.z_index(b.seg, b.joint);
    let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
    w.extend_from_slice(&x[z0..z0 + 2]);
    w.extend_from_slice(&x[lay.u + b.u_off..lay.u + b.u_off + k]);
    w.extend_from_slice(&x[z1..z1 + 2]);
    x[lay.h + b.seg]
}

fn powers(h: f64) -> [f64; 4] {
    [1.0, h, h * h, h * h * h]
}

/// Evaluations of one block at one point.
#[derive(Clone, Debug, Default)]
struct BlockEval {
    /// row values
    d: Vec<f64>,
    /// row gradients, rows × (L+1) (local variables, then ĥ)
    g: Vec<f64>,
    /// end-condition values and gradients (3 × (L+1))
    c: [f64; 3],
    cg: Vec<f64>,
}

/// Evaluate the rows of block `bi` (values and gradients) at `x`.
fn eval_block(
    p: &Problem,
    lay: &Layout,
    bi: usize,
    x: &[f64],
    w: &mut Vec<f64>,
    out: &mut BlockEval,
) {
    let b = &p.blocks[bi];
    let hh = gather(p, lay, bi, x, w);
    let hp = powers(hh);
    let n = b.k() + 5;
    let hl = n - 1;
    let nr = b.rows.rows.len();
    out.d.resize(nr, 0.0);
    out.g.clear();
    out.g.resize(nr * n, 0.0);
    out.cg.clear();
    out.cg.resize(3 * n, 0.0);
    let grad = |poly: &super::transcription::Poly, g: &mut [f64]| -> f64 {
        let mut val = poly.konst;
        for t in &poly.terms {
            let pw = t.pow as usize;
            let ch = t.coef * hp[pw];
            val += ch * w[t.var];
            g[t.var] += ch;
            if pw > 0 {
                g[hl] += t.coef * pw as f64 * hp[pw - 1] * w[t.var];
            }
        }
        val
    };
    for (r, row) in b.rows.rows.iter().enumerate() {
        out.d[r] = grad(&row.poly, &mut out.g[r * n..(r + 1) * n]);
    }
    for e in 0..3 {
        out.c[e] = grad(&b.rows.ends[e], &mut out.cg[e * n..(e + 1) * n]);
    }
}

/// Row values and end values of block `bi` at `x` (no derivatives): for the line search.
fn values_block(
    p: &Problem,
    lay: &Layout,
    bi: usize,
    x: &[f64],
    w: &mut Vec<f64>,
    d: &mut [f64],
) -> [f64; 3] {
    let b = &p.blocks[bi];
    let hh = gather(p, lay, bi, x, w);
    let hp = powers(hh);
    for (r, row) in b.rows.rows.iter().enumerate() {
        d[r] = row.poly.value(&hp, w);
    }
    std::array::from_fn(|e| b.rows.ends[e].value(&hp, w))
}

/// Add the curvature `Σ y ∇²(row)` of `poly` with multiplier `y` to the local Hessian `hm`
/// (`n × n`; only the `ĥ` row and column are nonzero: the rows are linear in the variables).
fn add_curvature(
    poly: &super::transcription::Poly,
    y: f64,
    hp: &[f64; 4],
    w: &[f64],
    hm: &mut [f64],
    n: usize,
) {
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

/// Everything of one iteration's linearisation: evaluations, factors, the reduced system.
struct Linear {
    evals: Vec<BlockEval>,
    factors: Vec<BlockFactor>,
    /// the reduced matrix before regularisation, and its factor
    band0: Band,
    band: Band,
    /// regularisation used on the durations' diagonal
    delta_w: f64,
}

/// Barrier weights `Σ = zl/(x − lo) + zu/(hi − x)`.
fn sigma(it: &Iterate, lo: &[f64], hi: &[f64]) -> Vec<f64> {
    (0..it.x.len())
        .map(|i| {
            let mut s = 0.0;
            if lo[i].is_finite() {
                s += it.zl[i] / (it.x[i] - lo[i]);
            }
            if hi[i].is_finite() {
                s += it.zu[i] / (hi[i] - it.x[i]);
            }
            s
        })
        .collect()
}

/// A search direction.
#[derive(Clone, Debug)]
struct Direction {
    dx: Vec<f64>,
    dzl: Vec<f64>,
    dzu: Vec<f64>,
    dyc: Vec<f64>,
    dyd: Vec<f64>,
}

/// The solver's state over the iterations.
struct Solver<'a> {
    p: &'a Problem,
    lay: Layout,
    lo: Vec<f64>,
    hi: Vec<f64>,
    w: Vec<f64>,
}

impl<'a> Solver<'a> {
    /// Linearise at `it`: evaluate every block, form and factor its interior, assemble and
    /// factor the reduced system (regularising the durations until it is definite).
    fn linearise(&mut self, it: &Iterate, sig: &[f64], delta_prev: f64) -> Option<Linear> {
        let p = self.p;
        let lay = self.lay;
        let nb = p.blocks.len();
        let mut evals = vec![BlockEval::default(); nb];
        let mut factors = vec![BlockFactor::default(); nb];
        let mut band0 = Band::new(p.reduced_size(), p.reduced_bandwidth());
        let mut hm = Vec::new();
        for bi in 0..nb {
            let b = &p.blocks[bi];
            let k = b.k();
            let n = k + 5;
            eval_block(p, &lay, bi, &it.x, &mut self.w, &mut evals[bi]);
            let ev = &evals[bi];
            let hh = it.x[lay.h + b.seg];
            let hp = powers(hh);
            hm.clear();
            hm.resize(n * n, 0.0);
            for (r, row) in b.rows.rows.iter().enumerate() {
                let q = lay.s + b.row_off + r;
                let sr = sig[q];
                let g = &ev.g[r * n..(r + 1) * n];
                let vars = &b.row_vars[r];
                // Σ_d g gᵀ over the row's support and ĥ
                for &a in vars.iter().chain([n - 1].iter()) {
                    let ga = sr * g[a];
                    for &c in vars.iter().chain([n - 1].iter()) {
                        hm[a * n + c] += ga * g[c];
                    }
                }
                add_curvature(&row.poly, it.yd[b.row_off + r], &hp, &self.w, &mut hm, n);
            }
            for e in 0..3 {
                add_curvature(&b.rows.ends[e], it.yc[3 * bi + e], &hp, &self.w, &mut hm, n);
            }
            for m in 0..k {
                hm[(U0 + m) * n + U0 + m] += sig[lay.u + b.u_off + m];
            }
            let mut schur = [0.0; 25];
            if !factors[bi].factor(k, &hm, &ev.cg, &mut schur) {
                if std::env::var_os("OCQS_NLP_TRACE").is_some() {
                    eprintln!("nlp: block {bi} interior not definite");
                }
                return None;
            }
            let pos = self.border_pos(bi);
            for a in 0..5 {
                let Some(pa) = pos[a] else { continue };
                for c in 0..=a {
                    let Some(pc) = pos[c] else { continue };
                    band0.add(pa, pc, schur[a * 5 + c]);
                }
            }
        }
        // the border variables' own barrier weights
        for s in 0..p.nseg {
            band0.add(p.h_pos(s), p.h_pos(s), sig[lay.h + s]);
        }
        for i in 1..p.nseg {
            for j in 0..p.nj {
                for c in 0..2 {
                    let q = lay.z + p.z_index(i, j) + c;
                    band0.add(p.z_pos(i, j, c), p.z_pos(i, j, c), sig[q]);
                }
            }
        }
        let mut delta = 0.0;
        loop {
            let mut band = band0.clone();
            if delta > 0.0 {
                for s in 0..p.nseg {
                    band.add(p.h_pos(s), p.h_pos(s), delta);
                }
            }
            if band.cholesky() {
                return Some(Linear {
                    evals,
                    factors,
                    band0,
                    band,
                    delta_w: delta,
                });
            }
            delta = if delta == 0.0 {
                if delta_prev > 0.0 {
                    (delta_prev / 3.0).max(1e-12)
                } else {
                    DELTA_W0
                }
            } else {
                delta * 10.0
            };
            if delta > 1e12 {
                return None;
            }
        }
    }

    /// Positions in the reduced system of a block's border `(v0, a0, v1, a1, ĥ)` (`None`: fixed).
    fn border_pos(&self, bi: usize) -> [Option<usize>; 5] {
        let p = self.p;
        let b = &p.blocks[bi];
        let (s, j) = (b.seg, b.joint);
        let z = |i: usize, c: usize| p.z_free(i).then(|| p.z_pos(i, j, c));
        [z(s, 0), z(s, 1), z(s + 1, 0), z(s + 1, 1), Some(p.h_pos(s))]
    }

    /// The Newton direction for the barrier targets `ml`, `mu` (per bound: μ less the
    /// predictor–corrector term; zero for the affine probe).
    fn direction(
        &mut self,
        it: &Iterate,
        lin: &mut Linear,
        sig: &[f64],
        ml: &[f64],
        mu: &[f64],
    ) -> Direction {
        let p = self.p;
        let lay = self.lay;
        let (lo, hi) = (&self.lo, &self.hi);
        let nx = it.x.len();
        // barrier gradient term per entry: −ml/(x − lo) + mu/(hi − x)
        let bterm: Vec<f64> = (0..nx)
            .map(|i| {
                let mut t = 0.0;
                if lo[i].is_finite() {
                    t -= ml[i] / (it.x[i] - lo[i]);
                }
                if hi[i].is_finite() {
                    t += mu[i] / (hi[i] - it.x[i]);
                }
                t
            })
            .collect();
        let mut rhs = vec![0.0; p.reduced_size()];
        let mut interior: Vec<Vec<f64>> = Vec::with_capacity(p.blocks.len());
        for bi in 0..p.blocks.len() {
            let b = &p.blocks[bi];
            let k = b.k();
            let n = k + 5;
            let ev = &lin.evals[bi];
            // local gradient: Σ_r ỹ_r g_r + Σ_e y_c g_e (+ the jerks' barrier terms)
            let mut gl = vec![0.0; n];
            for r in 0..b.rows.rows.len() {
                let q = lay.s + b.row_off + r;
                let yt = sig[q] * (ev.d[r] - it.x[q]) + bterm[q];
                if yt != 0.0 {
                    for &a in b.row_vars[r].iter().chain([n - 1].iter()) {
                        gl[a] += yt * ev.g[r * n + a];
                    }
                }
            }
            for e in 0..3 {
                let y = it.yc[3 * bi + e];
                for a in 0..n {
                    gl[a] += y * ev.cg[e * n + a];
                }
            }
            for m in 0..k {
                gl[U0 + m] += bterm[lay.u + b.u_off + m];
            }
            let mut ri: Vec<f64> = (0..k)
                .map(|m| -gl[U0 + m])
                .chain(ev.c.iter().map(|c| -c))
                .collect();
            let xt = lin.factors[bi].xt(&ri);
            lin.factors[bi].solve_interior(&mut ri);
            let bd = border(k);
            for (a, pa) in self.border_pos(bi).into_iter().enumerate() {
                if let Some(pa) = pa {
                    rhs[pa] += -gl[bd[a]] - xt[a];
                }
            }
            interior.push(ri);
        }
        for s in 0..p.nseg {
            rhs[p.h_pos(s)] += -1.0 - bterm[lay.h + s];
        }
        for i in 1..p.nseg {
            for j in 0..p.nj {
                for c in 0..2 {
                    rhs[p.z_pos(i, j, c)] -= bterm[lay.z + p.z_index(i, j) + c];
                }
            }
        }
        lin.band.solve(&mut rhs);
        // recover the full step
        let mut dx = vec![0.0; nx];
        for s in 0..p.nseg {
            dx[lay.h + s] = rhs[p.h_pos(s)];
        }
        for i in 1..p.nseg {
            for j in 0..p.nj {
                for c in 0..2 {
                    dx[lay.z + p.z_index(i, j) + c] = rhs[p.z_pos(i, j, c)];
                }
            }
        }
        let mut dyc = vec![0.0; 3 * p.blocks.len()];
        let mut dyd = vec![0.0; p.n_rows];
        for (bi, mut ri) in interior.into_iter().enumerate() {
            let b = &p.blocks[bi];
            let k = b.k();
            let n = k + 5;
            let pos = self.border_pos(bi);
            let db: [f64; 5] = std::array::from_fn(|a| pos[a].map_or(0.0, |q| rhs[q]));
            lin.factors[bi].back(&mut ri, &db);
            dx[lay.u + b.u_off..lay.u + b.u_off + k].copy_from_slice(&ri[..k]);
            dyc[3 * bi..3 * bi + 3].copy_from_slice(&ri[k..]);
            // local step (v0, a0, u, v1, a1, ĥ)
            let bd = border(k);
            let mut dl = vec![0.0; n];
            for a in 0..5 {
                dl[bd[a]] = db[a];
            }
            dl[U0..U0 + k].copy_from_slice(&ri[..k]);
            let ev = &lin.evals[bi];
            for r in 0..b.rows.rows.len() {
                let q = lay.s + b.row_off + r;
                let dd: f64 = b.row_vars[r]
                    .iter()
                    .chain([n - 1].iter())
                    .map(|&a| ev.g[r * n + a] * dl[a])
                    .sum();
                let ds = dd + ev.d[r] - it.x[q];
                dx[q] = ds;
                dyd[b.row_off + r] = sig[q] * ds - it.yd[b.row_off + r] + bterm[q];
            }
        }
        // bound multipliers
        let mut dzl = vec![0.0; nx];
        let mut dzu = vec![0.0; nx];
        for i in 0..nx {
            if lo[i].is_finite() {
                let g = it.x[i] - lo[i];
                dzl[i] = ml[i] / g - it.zl[i] - it.zl[i] / g * dx[i];
            }
            if hi[i].is_finite() {
                let g = hi[i] - it.x[i];
                dzu[i] = mu[i] / g - it.zu[i] + it.zu[i] / g * dx[i];
            }
        }
        Direction {
            dx,
            dzl,
            dzu,
            dyc,
            dyd,
        }
    }

    /// Largest steps in (0, 1] keeping primal gaps and multipliers above `(1 − τ)` of theirs.
    fn step_lengths(&self, it: &Iterate, d: &Direction, tau: f64) -> (f64, f64) {
        let (mut ap, mut ad) = (1.0f64, 1.0f64);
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

    /// `(Σ gap·z, number of bounds)`, optionally after steps `(ap, ad)` along `d`.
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

    /// Infeasibility `(Σ|c|, Σ|d − s|, max of both)` and the barrier objective at `x`.
    fn merit_parts(&mut self, x: &[f64], mu: f64) -> Option<(f64, f64, f64)> {
        let p = self.p;
        let lay = self.lay;
        let mut inf1 = 0.0;
        let mut infmax: f64 = 0.0;
        let mut d = Vec::new();
        for bi in 0..p.blocks.len() {
            let b = &p.blocks[bi];
            d.resize(b.rows.rows.len(), 0.0);
            let c = values_block(p, &lay, bi, x, &mut self.w, &mut d);
            for v in c {
                inf1 += v.abs();
                infmax = infmax.max(v.abs());
            }
            for (r, dr) in d.iter().enumerate() {
                let e = (dr - x[lay.s + b.row_off + r]).abs();
                inf1 += e;
                infmax = infmax.max(e);
            }
        }
        let mut barrier = x[lay.h..lay.h + p.nseg].iter().sum::<f64>();
        for i in 0..x.len() {
            if self.lo[i].is_finite() {
                let g = x[i] - self.lo[i];
                if !(g > 0.0) {
                    return None;
                }
                barrier -= mu * g.ln();
            }
            if self.hi[i].is_finite() {
                let g = self.hi[i] - x[i];
                if !(g > 0.0) {
                    return None;
                }
                barrier -= mu * g.ln();
            }
        }
        Some((barrier, inf1, infmax))
    }

    /// Scaled dual infeasibility of the iterate (needs the linearisation's evaluations).
    fn dual_error(&self, it: &Iterate, lin: &Linear) -> f64 {
        let p = self.p;
        let lay = self.lay;
        let nx = it.x.len();
        let mut r = vec![0.0; nx];
        for s in 0..p.nseg {
            r[lay.h + s] = 1.0;
        }
        for (bi, b) in p.blocks.iter().enumerate() {
            let k = b.k();
            let n = k + 5;
            let ev = &lin.evals[bi];
            let mut gl = vec![0.0; n];
            for rr in 0..b.rows.rows.len() {
                let y = it.yd[b.row_off + rr];
                for &a in b.row_vars[rr].iter().chain([n - 1].iter()) {
                    gl[a] += y * ev.g[rr * n + a];
                }
                // slack stationarity: −y − zl + zu
                let q = lay.s + b.row_off + rr;
                r[q] += -y;
            }
            for e in 0..3 {
                for a in 0..n {
                    gl[a] += it.yc[3 * bi + e] * ev.cg[e * n + a];
                }
            }
            let z0 = lay.z + p.z_index(b.seg, b.joint);
            let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
            let targets = [z0, z0 + 1]
                .into_iter()
                .chain((0..k).map(|m| lay.u + b.u_off + m))
                .chain([z1, z1 + 1, lay.h + b.seg]);
            for (a, q) in targets.enumerate() {
                r[q] += gl[a];
            }
        }
        let mut err: f64 = 0.0;
        let mut ysum = 0.0;
        for i in 0..nx {
            let fixed_z = i >= lay.z && i < lay.u && !self.lo[i].is_finite();
            if fixed_z {
                continue;
            }
            let e = (r[i] - it.zl[i] + it.zu[i]).abs();
            if e > err && std::env::var_os("OCQS_NLP_TRACE_DUAL").is_some() {
                eprintln!("   dual max at {i} (h {} z {} u {} s {}): {e:.3e} x {} lo {} hi {} zl {} zu {}", lay.h, lay.z, lay.u, lay.s, it.x[i], self.lo[i], self.hi[i], it.zl[i], it.zu[i]);
            }
            err = err.max(e);
            ysum += it.zl[i] + it.zu[i];
        }
        let ymean = (ysum
            + it.yd.iter().map(|y| y.abs()).sum::<f64>()
            + it.yc.iter().map(|y| y.abs()).sum::<f64>())
            / (2 * nx + it.yc.len()) as f64;
        err / (ymean / 100.0).max(1.0)
    }
}

/// Solve from `start` (primal; multipliers initialised here). Returns the last iterate and
/// whether it converged.
pub(super) fn solve(p: &Problem, start: &[f64], set: &Settings) -> Outcome {
    let lay = Layout::of(p);
    let (lo, hi) = bounds(p, &lay);
    let mut sv = Solver {
        p,
        lay,
        lo,
        hi,
        w: Vec::new(),
    };
    let mut it = initial_iterate(&mut sv, start, set);
    let mut delta_w = 0.0;
    let mut nu = 1.0;
    let mut errors = [f64::INFINITY; 3];
    for iter in 0..set.max_iter {
        let sig = sigma(&it, &sv.lo, &sv.hi);
        let Some(mut lin) = sv.linearise(&it, &sig, delta_w) else {
            if std::env::var_os("OCQS_NLP_TRACE").is_some() {
                eprintln!("nlp: linearisation failed");
            }
            return Outcome {
                iterate: it,
                iterations: iter,
                converged: false,
                errors,
            };
        };
        delta_w = lin.delta_w;
        let (csum, ccnt) = sv.complementarity(&it, None);
        let mu_avg = csum / ccnt.max(1) as f64;
        let Some((_, _, pinf)) = sv.merit_parts(&it.x, 0.0) else {
            if std::env::var_os("OCQS_NLP_TRACE").is_some() {
                eprintln!("nlp: iterate left its bounds");
            }
            break;
        };
        let dinf = sv.dual_error(&it, &lin);
        errors = [pinf, dinf, mu_avg];
        if std::env::var_os("OCQS_NLP_TRACE").is_some() {
            eprintln!(
                "nlp {iter:3}: total {:.9} primal {pinf:.2e} dual {dinf:.2e} mu {mu_avg:.2e} delta_w {delta_w:.1e}",
                it.x[lay.h..lay.h + p.nseg].iter().sum::<f64>() * p.time
            );
        }
        if pinf <= set.tol && dinf <= set.dual_tol && mu_avg <= set.tol {
            return Outcome {
                iterate: it,
                iterations: iter,
                converged: true,
                errors,
            };
        }
        // predictor: the affine direction (μ = 0)
        let zero = vec![0.0; it.x.len()];
        let aff = sv.direction(&it, &mut lin, &sig, &zero, &zero);
        let (ap, ad) = sv.step_lengths(&it, &aff, 1.0);
        let (caff, _) = sv.complementarity(&it, Some((&aff, ap, ad)));
        let sigma_c = (caff / csum.max(1e-300)).clamp(0.0, 1.0).powi(3);
        let mu = (sigma_c * mu_avg).max(set.tol * MU_FLOOR);
        // corrector: target μ less the second-order term of the affine step
        let mut ml = vec![0.0; it.x.len()];
        let mut mu_t = vec![0.0; it.x.len()];
        for i in 0..it.x.len() {
            if sv.lo[i].is_finite() {
                ml[i] = mu - aff.dx[i] * aff.dzl[i];
            }
            if sv.hi[i].is_finite() {
                mu_t[i] = mu + aff.dx[i] * aff.dzu[i];
            }
        }
        let d = sv.direction(&it, &mut lin, &sig, &ml, &mu_t);
        let tau = TAU_MIN.max(1.0 - mu);
        let (ap, ad) = sv.step_lengths(&it, &d, tau);
        // merit line search (ℓ1 penalty on the equalities, barrier at μ)
        let y_max = it
            .yc
            .iter()
            .zip(&d.dyc)
            .chain(it.yd.iter().zip(&d.dyd))
            .map(|(y, dy)| (y + dy).abs())
            .fold(0.0, f64::max);
        nu = f64::max(nu, 1.1 * y_max + 1e-3);
        let (b0, inf0, _) = sv.merit_parts(&it.x, mu).expect("the iterate is interior");
        let phi0 = b0 + nu * inf0;
        let mut slope = d.dx[lay.h..lay.h + p.nseg].iter().sum::<f64>() - nu * inf0;
        for i in 0..it.x.len() {
            if sv.lo[i].is_finite() {
                slope -= mu * d.dx[i] / (it.x[i] - sv.lo[i]);
            }
            if sv.hi[i].is_finite() {
                slope += mu * d.dx[i] / (sv.hi[i] - it.x[i]);
            }
        }
        let mut alpha = ap;
        let mut trial = it.x.clone();
        for _ in 0..MAX_BACKTRACK {
            for i in 0..trial.len() {
                trial[i] = it.x[i] + alpha * d.dx[i];
            }
            if let Some((b1, inf1, _)) = sv.merit_parts(&trial, mu) {
                if b1 + nu * inf1 <= phi0 + ARMIJO * alpha * slope.min(0.0) {
                    break;
                }
            }
            alpha *= 0.5;
        }
        if std::env::var_os("OCQS_NLP_TRACE").is_some() {
            eprintln!("      sigma {sigma_c:.2e} aff ({:.2e}, {:.2e}) step ap {ap:.2e} ad {ad:.2e} alpha {alpha:.2e} nu {nu:.2e} slope {slope:.2e}", 
                sv.step_lengths(&it, &aff, 1.0).0, sv.step_lengths(&it, &aff, 1.0).1);
        }
        for i in 0..it.x.len() {
            it.x[i] += alpha * d.dx[i];
            it.zl[i] += ad * d.dzl[i];
            it.zu[i] += ad * d.dzu[i];
        }
        for (y, dy) in it.yc.iter_mut().zip(&d.dyc) {
            *y += alpha * dy;
        }
        for (y, dy) in it.yd.iter_mut().zip(&d.dyd) {
            *y += alpha * dy;
        }
    }
    Outcome {
        iterate: it,
        iterations: set.max_iter,
        converged: false,
        errors,
    }
}

/// The start: the given primal `(ĥ, z, u)` pushed inside its bounds, slacks at the rows' values
/// (pushed inside theirs), bound multipliers at `μ0/gap`, row multipliers from the slacks'
/// stationarity, end-condition multipliers zero.
fn initial_iterate(sv: &mut Solver, start: &[f64], set: &Settings) -> Iterate {
    let p = sv.p;
    let lay = sv.lay;
    let mut x = vec![0.0; lay.n];
    x[..lay.s].copy_from_slice(&start[..lay.s]);
    for bi in 0..p.blocks.len() {
        let b = &p.blocks[bi];
        let mut d = vec![0.0; b.rows.rows.len()];
        values_block(p, &lay, bi, &x, &mut sv.w, &mut d);
        x[lay.s + b.row_off..lay.s + b.row_off + d.len()].copy_from_slice(&d);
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
    use crate::task::Task;
    use crate::task::{LimitsSpec, TaskSpec};
    use nalgebra::{DMatrix, DVector};

    fn small_problem(position: bool) -> (Problem, Vec<f64>) {
        let task = Task::new(TaskSpec {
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
        .unwrap();
        let grids = vec![vec![vec![0.2, 0.5, 0.3]; 3]; 2];
        let h = [2.0, 1.5, 2.5];
        let p = Problem::new(&task, &grids, 2.0);
        let x0 = super::super::start::start(&p, task.via_points(), &h);
        (p, x0)
    }

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The analytic row and end-condition gradients agree with central differences of the values.
    #[test]
    fn gradients_match_finite_differences() {
        let (p, x0) = small_problem(true);
        let lay = Layout::of(&p);
        let mut x = vec![0.0; lay.n];
        x[..lay.s].copy_from_slice(&x0);
        let mut w = Vec::new();
        for bi in 0..p.blocks.len() {
            let b = &p.blocks[bi];
            let n = b.k() + 5;
            let mut ev = BlockEval::default();
            eval_block(&p, &lay, bi, &x, &mut w, &mut ev);
            // local index → global index of x
            let z0 = lay.z + p.z_index(b.seg, b.joint);
            let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
            let map: Vec<usize> = [z0, z0 + 1]
                .into_iter()
                .chain((0..b.k()).map(|m| lay.u + b.u_off + m))
                .chain([z1, z1 + 1, lay.h + b.seg])
                .collect();
            let nr = b.rows.rows.len();
            for (a, &q) in map.iter().enumerate() {
                let eps = 1e-6;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[q] += eps;
                xm[q] -= eps;
                let (mut dp, mut dm) = (vec![0.0; nr], vec![0.0; nr]);
                let cp = values_block(&p, &lay, bi, &xp, &mut w, &mut dp);
                let cm = values_block(&p, &lay, bi, &xm, &mut w, &mut dm);
                for r in 0..nr {
                    let fd = (dp[r] - dm[r]) / (2.0 * eps);
                    assert!(
                        (fd - ev.g[r * n + a]).abs() < 1e-6 * (1.0 + fd.abs()),
                        "row {r} var {a}"
                    );
                }
                for e in 0..3 {
                    let fd = (cp[e] - cm[e]) / (2.0 * eps);
                    assert!(
                        (fd - ev.cg[e * n + a]).abs() < 1e-6 * (1.0 + fd.abs()),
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
            let lay = Layout::of(&p);
            let (lo, hi) = bounds(&p, &lay);
            let mut sv = Solver {
                p: &p,
                lay,
                lo: lo.clone(),
                hi: hi.clone(),
                w: Vec::new(),
            };
            let mut it = initial_iterate(&mut sv, &x0, &Settings::default());
            let mut seed = 3u64;
            for v in it.yc.iter_mut().chain(it.yd.iter_mut()) {
                *v = rnd(&mut seed) - 0.5;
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
            let sig = sigma(&it, &lo, &hi);
            let mut lin = sv.linearise(&it, &sig, 0.0).expect("definite");
            assert_eq!(
                lin.delta_w, 0.0,
                "this test needs an iterate without regularisation"
            );
            let d = sv.direction(&it, &mut lin, &sig, &ml, &mu);
            // unknowns: free entries of x, y_c, y_d, zl (finite lo), zu (finite hi)
            let free: Vec<usize> = (0..lay.n)
                .filter(|&i| !(i >= lay.z && i < lay.u && !lo[i].is_finite()))
                .collect();
            let lows: Vec<usize> = (0..lay.n).filter(|&i| lo[i].is_finite()).collect();
            let highs: Vec<usize> = (0..lay.n).filter(|&i| hi[i].is_finite()).collect();
            let (nf, nc, nd) = (free.len(), it.yc.len(), it.yd.len());
            let nunk = nf + nc + nd + lows.len() + highs.len();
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
                for &i in &free {
                    o.x[i] = v[q];
                    q += 1;
                }
                for y in o.yc.iter_mut().chain(o.yd.iter_mut()) {
                    *y = v[q];
                    q += 1;
                }
                for &i in &lows {
                    o.zl[i] = v[q];
                    q += 1;
                }
                for &i in &highs {
                    o.zu[i] = v[q];
                    q += 1;
                }
                o
            };
            // the perturbed KKT residual, from the analytic first derivatives
            let residual = |v: &[f64]| -> Vec<f64> {
                let o = unpack(v);
                let mut w = Vec::new();
                let mut rx = vec![0.0; lay.n];
                for s in 0..p.nseg {
                    rx[lay.h + s] = 1.0;
                }
                let mut cres = Vec::new();
                let mut dres = vec![0.0; p.n_rows];
                for (bi, b) in p.blocks.iter().enumerate() {
                    let n = b.k() + 5;
                    let mut ev = BlockEval::default();
                    eval_block(&p, &lay, bi, &o.x, &mut w, &mut ev);
                    let z0 = lay.z + p.z_index(b.seg, b.joint);
                    let z1 = lay.z + p.z_index(b.seg + 1, b.joint);
                    let map: Vec<usize> = [z0, z0 + 1]
                        .into_iter()
                        .chain((0..b.k()).map(|m| lay.u + b.u_off + m))
                        .chain([z1, z1 + 1, lay.h + b.seg])
                        .collect();
                    for (a, &q) in map.iter().enumerate() {
                        for r in 0..b.rows.rows.len() {
                            rx[q] += o.yd[b.row_off + r] * ev.g[r * n + a];
                        }
                        for e in 0..3 {
                            rx[q] += o.yc[3 * bi + e] * ev.cg[e * n + a];
                        }
                    }
                    for r in 0..b.rows.rows.len() {
                        let q = lay.s + b.row_off + r;
                        rx[q] -= o.yd[b.row_off + r];
                        dres[b.row_off + r] = ev.d[r] - o.x[q];
                    }
                    cres.extend_from_slice(&ev.c);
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
            let got = {
                let mut g = Vec::with_capacity(nunk);
                g.extend(free.iter().map(|&i| d.dx[i]));
                g.extend(d.dyc.iter().copied());
                g.extend(d.dyd.iter().copied());
                g.extend(lows.iter().map(|&i| d.dzl[i]));
                g.extend(highs.iter().map(|&i| d.dzu[i]));
                g
            };
            let scale = want.amax().max(1.0);
            for q in 0..nunk {
                assert!(
                    (got[q] - want[q]).abs() < 1e-5 * scale,
                    "unknown {q} of {nunk} (free {nf}, yc {nc}, yd {nd}): {} vs {}",
                    got[q],
                    want[q]
                );
            }
        }
    }
}
