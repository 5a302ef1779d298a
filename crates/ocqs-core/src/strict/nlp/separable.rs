//! The limit rows of a block in separable form: evaluation and products in `O(K + rows)`,
//! the jerk Hessian in `O(K²)`, where the condensed [`Poly`](super::transcription::Poly) rows
//! cost `O(K)` per row and `O(K²)` per row respectively (the rows of a block's last knots
//! depend on all its jerks).
//!
//! With `F_m` the cumulative fraction at knot `m`, the jerk `u_i` of piece `i < m` enters the
//! knot state at `F_m` through (`transcription.rs`, module doc)
//!
//! ```text
//! a_m: ra ĥ  · 2C_i        v_m: rv ĥ² · (2C_i F_m + B_i)        p_m: rp ĥ³ · (C_i F_m² + B_i F_m + A_i)
//! φ_i = (C_i, B_i, A_i) = (f_i/2, −f_i (F_i + f_i/2), (F_{i+1}³ − F_i³)/6)
//! ```
//!
//! (the cubic terms of `((F − F_i)³ − (F − F_{i+1})³)/6` cancel), so its coefficient in any
//! combination of knot states at knots `> i` is `β · φ_i` with one `β` per row. Every limit row
//! is a combination of the states at one knot or at the two knots of one piece, so a row is
//! `(deg, lead, β, γ, v0, a0, konst)` ([`SepRow`]): its jerks `u_i, i < lead` have the
//! coefficient `ĥ^deg β·φ_i`, `u_lead` has `ĥ^deg γ` (a piece's own jerk in a row that also uses
//! its end knot), and the via state enters as `ĥ^(deg−2) v0 · v̂0 + ĥ^(deg−1) a0 · â0`.
//! Products with the rows' Jacobian are then a prefix sum over the pieces (`G Δw`) or a
//! suffix sum over the leads (`Gᵀ y`), and `Gᵀ Σ G` restricted to the jerks is
//! `H_{i,i'} = φ_i · (S_{i'} φ_{i'} + T_{i'})` for `i < i'`, with `S_{i'}` the 3 × 3 suffix sum
//! of `σ β βᵀ` over the rows that lead after `i'` and `T_{i'}` the rows leading at `i'`.

use super::dense::{packed_outer, packed_times};
use super::transcription::{A0, U0, V0};

/// A limit row of a block in separable form (module doc); coefficients without their powers
/// of `ĥ`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct SepRow {
    /// power of `ĥ` of the jerk terms: 1 acceleration, 2 velocity, 3 position rows
    pub deg: i32,
    /// jerks before it enter by `β · φ_i`, the jerk at it by `γ`
    pub lead: usize,
    pub beta: [f64; 3],
    pub gamma: f64,
    /// coefficients of `v̂0` (times `ĥ^(deg−2)`) and `â0` (times `ĥ^(deg−1)`)
    pub v0: f64,
    pub a0: f64,
    pub konst: f64,
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl SepRow {
    /// `factor · self`.
    pub fn scaled(mut self, factor: f64) -> SepRow {
        self.beta.iter_mut().for_each(|b| *b *= factor);
        self.gamma *= factor;
        self.v0 *= factor;
        self.a0 *= factor;
        self.konst *= factor;
        self
    }

    /// `self + factor · ĥ^shift · other`, `other` a row of degree `self.deg − shift` leading
    /// at the same knot or at a neighbouring one (`phi` the block's [`phis`]). The earlier
    /// lead is kept: the later row's `β · φ` at it becomes a `γ`.
    pub fn plus(mut self, other: &SepRow, factor: f64, shift: i32, phi: &[[f64; 3]]) -> SepRow {
        assert_eq!(self.deg, other.deg + shift, "rows of one degree only");
        let mut o = other.scaled(factor);
        if o.lead == self.lead + 1 {
            debug_assert!(o.gamma == 0.0);
            o.gamma = dot3(&o.beta, &phi[self.lead]);
            o.lead = self.lead;
        } else if o.lead + 1 == self.lead {
            debug_assert!(self.gamma == 0.0);
            self.gamma = dot3(&self.beta, &phi[o.lead]);
            self.lead = o.lead;
        }
        assert_eq!(o.lead, self.lead, "rows one knot apart at most");
        for c in 0..3 {
            self.beta[c] += o.beta[c];
        }
        self.gamma += o.gamma;
        self.v0 += o.v0;
        self.a0 += o.a0;
        self.konst += o.konst;
        self
    }
}

/// `φ_i` of every piece (module doc); `frac` the fractions (the last cumulative one is one).
pub(super) fn phis(frac: &[f64]) -> Vec<[f64; 3]> {
    let k = frac.len();
    let mut f0 = 0.0;
    (0..k)
        .map(|i| {
            let f = frac[i];
            let f1 = if i + 1 == k { 1.0 } else { f0 + f };
            let out = [
                f / 2.0,
                -f * (f0 + f / 2.0),
                (f1 * f1 * f1 - f0 * f0 * f0) / 6.0,
            ];
            f0 = f1;
            out
        })
        .collect()
}

/// `c ĥ^e` and its first two derivatives in `ĥ` (zero for `c = 0`, whatever `e`); `hp[e] = ĥ^e`
/// for `e` in 0..=3 (a table: `powi` per row was a measurable part of the evaluation).
fn mono(c: f64, hp: &[f64; 4], e: i32) -> [f64; 3] {
    if c == 0.0 {
        return [0.0; 3];
    }
    let p = |k: i32| if k < 0 { 0.0 } else { hp[k as usize] };
    let ef = e as f64;
    [c * p(e), c * ef * p(e - 1), c * ef * (ef - 1.0) * p(e - 2)]
}

/// A row's coefficient groups at one `ĥ`, with their derivatives in `ĥ`: `[value, ∂, ∂²]` of
/// the jerks' power `ĥ^deg`, of the `v̂0` and of the `â0` coefficient.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Jet {
    pub u: [f64; 3],
    pub v0: [f64; 3],
    pub a0: [f64; 3],
}

/// One block's rows evaluated at a point, and the products with their Jacobian.
#[derive(Clone, Debug, Default)]
pub(super) struct SepWork {
    pub jet: Vec<Jet>,
    /// `Σ_{i<m} φ_i w_i`, m = 0..=K (scratch)
    prefix: Vec<[f64; 3]>,
    /// per lead: `Σ ω β` and `Σ ω γ` (scratch)
    bucket: Vec<[f64; 4]>,
    /// per lead knot: `Σ σ β βᵀ` (six entries), `Σ σ γ β`, `Σ σ γ²` of the last
    /// [`Self::add_jerk_gram`] (the Riccati sweep's stage terms, `riccati.rs`)
    pub gram: Vec<[f64; 10]>,
}

/// The rows' jerk part `β · Φ(lead) + γ u_lead` for the prefix sums `Φ` of `u`.
fn jerk_part(s: &SepRow, prefix: &[[f64; 3]], u: &[f64]) -> f64 {
    let direct = if s.lead < u.len() {
        s.gamma * u[s.lead]
    } else {
        0.0
    };
    dot3(&s.beta, &prefix[s.lead]) + direct
}

fn fill_prefix(prefix: &mut Vec<[f64; 3]>, phi: &[[f64; 3]], u: &[f64]) {
    prefix.clear();
    let mut acc = [0.0; 3];
    prefix.push(acc);
    for (f, &x) in phi.iter().zip(u) {
        for c in 0..3 {
            acc[c] += f[c] * x;
        }
        prefix.push(acc);
    }
}

impl SepWork {
    /// Values `d`, `∂d/∂ĥ`, `∂²d/∂ĥ²` of every row at the local point `w` (`(v0, a0, u, v1, a1,
    /// ĥ)`).
    pub fn evaluate(&mut self, rows: &[SepRow], phi: &[[f64; 3]], w: &[f64], out: [&mut [f64]; 3]) {
        let k = phi.len();
        let h = w[k + 4];
        let hp = [1.0, h, h * h, h * h * h];
        fill_prefix(&mut self.prefix, phi, &w[U0..U0 + k]);
        self.jet.clear();
        let [d, dh, dhh] = out;
        for (r, s) in rows.iter().enumerate() {
            let jet = Jet {
                u: mono(1.0, &hp, s.deg),
                v0: mono(s.v0, &hp, s.deg - 2),
                a0: mono(s.a0, &hp, s.deg - 1),
            };
            let ju = jerk_part(s, &self.prefix, &w[U0..U0 + k]);
            let val = |i: usize| jet.v0[i] * w[V0] + jet.a0[i] * w[A0] + jet.u[i] * ju;
            d[r] = s.konst + val(0);
            dh[r] = val(1);
            dhh[r] = val(2);
            self.jet.push(jet);
        }
    }

    /// `G Δw` without the `ĥ` column: every row's change for the local step `dl`
    /// (after [`Self::evaluate`]).
    pub fn times(&mut self, rows: &[SepRow], phi: &[[f64; 3]], dl: &[f64], out: &mut [f64]) {
        let k = phi.len();
        fill_prefix(&mut self.prefix, phi, &dl[U0..U0 + k]);
        for (r, s) in rows.iter().enumerate() {
            let jet = &self.jet[r];
            out[r] = jet.v0[0] * dl[V0]
                + jet.a0[0] * dl[A0]
                + jet.u[0] * jerk_part(s, &self.prefix, &dl[U0..U0 + k]);
        }
    }

    /// `gl += Σ_r y_r ∂d_r/∂w` over `v̂0, â0` and the jerks, with `ωᵤ_r` weighting the jerk
    /// part (`y_r · ĥ^deg` for the gradient itself; other weights give the Hessian's columns).
    pub fn transpose(
        &mut self,
        rows: &[SepRow],
        phi: &[[f64; 3]],
        weights: impl Fn(usize, &Jet) -> [f64; 3],
        gl: &mut [f64],
    ) {
        let k = phi.len();
        self.bucket.clear();
        self.bucket.resize(k + 1, [0.0; 4]);
        for (r, s) in rows.iter().enumerate() {
            let [wv, wa, wu] = weights(r, &self.jet[r]);
            gl[V0] += wv;
            gl[A0] += wa;
            let bk = &mut self.bucket[s.lead];
            for c in 0..3 {
                bk[c] += wu * s.beta[c];
            }
            bk[3] += wu * s.gamma;
        }
        let mut acc = [0.0; 3];
        for i in (0..k).rev() {
            for c in 0..3 {
                acc[c] += self.bucket[i + 1][c];
            }
            gl[U0 + i] += dot3(&acc, &phi[i]) + self.bucket[i][3];
        }
    }

    /// Add `Σ_r σ_r g_r g_rᵀ` restricted to the jerks (`g_r` the jerk part of row r's
    /// gradient) to the lower triangle of the row-major `n × n` matrix `hm`.
    pub fn add_jerk_gram(
        &mut self,
        rows: &[SepRow],
        phi: &[[f64; 3]],
        sig: &[f64],
        hm: &mut [f64],
        n: usize,
    ) {
        let k = phi.len();
        self.gram.clear();
        self.gram.resize(k + 1, [0.0; 10]);
        for (r, s) in rows.iter().enumerate() {
            let cu = self.jet[r].u[0];
            let w = sig[r] * cu * cu;
            let (b, g) = (&s.beta, s.gamma);
            let e = &mut self.gram[s.lead];
            for (x, p) in e.iter_mut().zip(packed_outer(b)) {
                *x += w * p;
            }
            for c in 0..3 {
                e[6 + c] += w * g * b[c];
            }
            e[9] += w * g * g;
        }
        let mut s = [0.0; 6];
        for i2 in (0..k).rev() {
            for (x, y) in s.iter_mut().zip(&self.gram[i2 + 1][..6]) {
                *x += y;
            }
            let f = &phi[i2];
            let sf = packed_times(&s, f);
            let t = &self.gram[i2];
            let q = [sf[0] + t[6], sf[1] + t[7], sf[2] + t[8]];
            let row = (U0 + i2) * n + U0;
            for (i, fi) in phi[..i2].iter().enumerate() {
                hm[row + i] += dot3(fi, &q);
            }
            hm[row + i2] += dot3(f, &sf) + t[9];
        }
    }

    /// Row `r`'s gradient over the local variables and `ĥ` (`n` entries; for tests and
    /// captures, `O(K)`).
    pub fn dense_gradient(&self, s: &SepRow, r: usize, phi: &[[f64; 3]], dh: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        let jet = &self.jet[r];
        out[V0] = jet.v0[0];
        out[A0] = jet.a0[0];
        for (i, f) in phi.iter().enumerate().take(s.lead) {
            out[U0 + i] = jet.u[0] * dot3(&s.beta, f);
        }
        if s.lead < phi.len() {
            out[U0 + s.lead] = jet.u[0] * s.gamma;
        }
        let n = out.len();
        out[n - 1] = dh;
    }
}

#[cfg(test)]
mod tests {
    use super::super::transcription::{block_rows, test_scale, BlockRows, Hulls};
    use super::*;

    /// Uniform in [−1, 1).
    fn rnd(seed: &mut u64) -> f64 {
        2.0 * super::super::test_uniform(seed) - 1.0
    }

    /// A block of `k` uneven pieces with every optional row, a random point `w` (ĥ last).
    fn random_block(k: usize, seed: &mut u64) -> (BlockRows, Vec<f64>) {
        let sc = test_scale();
        let raw: Vec<f64> = (0..k).map(|_| 1.2 + rnd(seed)).collect();
        let total: f64 = raw.iter().sum();
        let frac: Vec<f64> = raw.iter().map(|f| f / total).collect();
        let hulls = Hulls {
            velocity: vec![true; k],
            position: vec![true; k],
        };
        let rows = block_rows(&frac, &sc, 1.7, (0.9, -0.3), &hulls);
        let mut w: Vec<f64> = (0..k + 5).map(|_| rnd(seed)).collect();
        w[k + 4] = 1.1 + 0.5 * rnd(seed);
        (rows, w)
    }

    /// The condensed row's value, gradient over `w` (ĥ last) and second derivative in ĥ.
    fn poly_reference(b: &BlockRows, r: usize, w: &[f64]) -> (f64, Vec<f64>, f64) {
        let n = w.len();
        let h = w[n - 1];
        let hp = [1.0, h, h * h, h * h * h];
        let mut g = vec![0.0; n];
        let poly = &b.rows[r].poly;
        let (val, dh) = poly.gradient(&hp, w, |v, c| g[v] += c);
        g[n - 1] = dh;
        let ghh = poly.terms.iter().filter(|t| t.pow > 1).fold(0.0, |acc, t| {
            let p = t.pow as usize;
            acc + t.coef * (p * (p - 1)) as f64 * hp[p - 2] * w[t.var]
        });
        (val, g, ghh)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    /// Values, gradients and ĥ derivatives of the separable rows equal the condensed rows'.
    #[test]
    fn separable_rows_match_the_condensed_rows() {
        let mut seed = 7;
        for k in [1, 2, 5, 13] {
            let (b, w) = random_block(k, &mut seed);
            let nr = b.rows.len();
            let (mut d, mut dh, mut dhh) = (vec![0.0; nr], vec![0.0; nr], vec![0.0; nr]);
            let mut work = SepWork::default();
            work.evaluate(&b.sep, &b.phi, &w, [&mut d, &mut dh, &mut dhh]);
            let mut g = vec![0.0; w.len()];
            for r in 0..nr {
                let (val, gref, hh) = poly_reference(&b, r, &w);
                assert!(close(d[r], val), "k {k} row {r}: {} vs {val}", d[r]);
                assert!(close(dhh[r], hh), "k {k} row {r} ∂²/∂ĥ²");
                work.dense_gradient(&b.sep[r], r, &b.phi, dh[r], &mut g);
                for (a, (x, y)) in g.iter().zip(&gref).enumerate() {
                    assert!(close(*x, *y), "k {k} row {r} ∂/∂w{a}: {x} vs {y}");
                }
            }
        }
    }

    /// `times`, `transpose` and `add_jerk_gram` equal the products with the dense Jacobian.
    #[test]
    fn products_match_the_dense_jacobian() {
        let mut seed = 11;
        for k in [1, 3, 9] {
            let (b, w) = random_block(k, &mut seed);
            let (nr, n) = (b.rows.len(), w.len());
            let (mut d, mut dh, mut dhh) = (vec![0.0; nr], vec![0.0; nr], vec![0.0; nr]);
            let mut work = SepWork::default();
            work.evaluate(&b.sep, &b.phi, &w, [&mut d, &mut dh, &mut dhh]);
            let jac: Vec<Vec<f64>> = (0..nr)
                .map(|r| {
                    let mut g = vec![0.0; n];
                    work.dense_gradient(&b.sep[r], r, &b.phi, 0.0, &mut g);
                    g
                })
                .collect();
            let dl: Vec<f64> = (0..n).map(|_| rnd(&mut seed)).collect();
            let mut out = vec![0.0; nr];
            work.times(&b.sep, &b.phi, &dl, &mut out);
            for r in 0..nr {
                let want: f64 = jac[r].iter().zip(&dl).map(|(g, x)| g * x).sum();
                assert!(close(out[r], want), "G Δw row {r}");
            }
            let y: Vec<f64> = (0..nr).map(|_| rnd(&mut seed)).collect();
            let mut gl = vec![0.0; n];
            work.transpose(
                &b.sep,
                &b.phi,
                |r, j| [y[r] * j.v0[0], y[r] * j.a0[0], y[r] * j.u[0]],
                &mut gl,
            );
            for a in 0..n - 1 {
                let want: f64 = (0..nr).map(|r| y[r] * jac[r][a]).sum();
                assert!(close(gl[a], want), "Gᵀy entry {a}: {} vs {want}", gl[a]);
            }
            let sig: Vec<f64> = (0..nr).map(|_| 1.0 + rnd(&mut seed)).collect();
            let mut hm = vec![0.0; n * n];
            work.add_jerk_gram(&b.sep, &b.phi, &sig, &mut hm, n);
            for i in U0..U0 + k {
                for c in U0..=i {
                    let want: f64 = (0..nr).map(|r| sig[r] * jac[r][i] * jac[r][c]).sum();
                    assert!(close(hm[i * n + c], want), "Gᵀ Σ G ({i}, {c})");
                }
            }
        }
    }
}
