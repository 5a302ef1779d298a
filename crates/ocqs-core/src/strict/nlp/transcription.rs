//! The transcription of one joint's motion over one segment (a *block*): `K` constant-jerk
//! pieces at fixed fractions `f_k` of the segment's duration `h`, condensed onto the block's
//! variables.
//!
//! Local variables `w = (v0, a0, u_0, …, u_{K−1}, v1, a1)`: the via state at the segment's start,
//! the jerks, the via state at its end (normalised: `v̂ = v/V`, `â = a/A`, `û = u/J`; the
//! duration is `ĥ = h/T` with one time scale `T` for the task). With `F_m = Σ_{k<m} f_k` the
//! knot states are polynomials in `ĥ` that are linear in `w` (integrating the constant jerks):
//!
//! ```text
//! a_m = a0 + h Σ_{k<m} f_k u_k
//! v_m = v0 + a0 h F_m + h² Σ_{k<m} f_k (F_m − F_k − f_k/2) u_k
//! p_m = p0 + v0 h F_m + a0 h² F_m²/2 + h³ Σ_{k<m} ((F_m − F_k)³ − (F_m − F_{k+1})³)/6 · u_k
//! ```
//!
//! so every row of the problem — the end conditions `p_K = q1, v_K = v1, a_K = a1` and the limit
//! rows — is a [`Poly`]: `c + Σ coef · ĥ^pow · w[var]`. The limit rows are the sufficient
//! conditions of the LP design (`strict/constrained/lp_*.rs`): acceleration and velocity at the
//! interior knots (exact for the acceleration, which is linear on a piece), the velocity's Bézier
//! control points after one de Casteljau split at `τ/2` (`v_k + a_k τ/4`,
//! `(3v_k + v_{k+1})/4 + a_k τ/4`, `(v_k + v_{k+1})/2 + a_k τ/4`, `τ = h f_k`), and with a
//! position range the knots and the cubic's interior control points (`p_k + v_k τ/3`,
//! `p_{k+1} − v_{k+1} τ/3`). The jerk limit is a bound on `u` (exact).

use super::separable::{phis, SepRow};

/// Index of `v0` in a block's local variables.
pub(super) const V0: usize = 0;
/// Index of `a0`.
pub(super) const A0: usize = 1;
/// Index of the first jerk `u_0`.
pub(super) const U0: usize = 2;

/// One term `coef · ĥ^pow · w[var]` of a [`Poly`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Term {
    pub var: usize,
    pub pow: u8,
    pub coef: f64,
}

/// A row over a block's local variables: `konst + Σ coef · ĥ^pow · w[var]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Poly {
    pub konst: f64,
    pub terms: Vec<Term>,
}

impl Poly {
    fn var(var: usize, coef: f64, pow: u8) -> Poly {
        Poly {
            konst: 0.0,
            terms: vec![Term { var, pow, coef }],
        }
    }

    /// `self + factor · ĥ^shift · other`; `other` must have no constant when shifted (the
    /// constant would become a term in `ĥ` alone, which no row of this transcription has).
    fn plus(mut self, other: &Poly, factor: f64, shift: u8) -> Poly {
        debug_assert!(shift == 0 || other.konst == 0.0);
        self.konst += factor * other.konst;
        for t in &other.terms {
            self.terms.push(Term {
                var: t.var,
                pow: t.pow + shift,
                coef: factor * t.coef,
            });
        }
        self.merged()
    }

    /// Terms with the same variable and power summed (fewer terms to evaluate).
    fn merged(mut self) -> Poly {
        self.terms.sort_by_key(|t| (t.var, t.pow));
        let mut out: Vec<Term> = Vec::with_capacity(self.terms.len());
        for t in self.terms {
            match out.last_mut() {
                Some(l) if l.var == t.var && l.pow == t.pow => l.coef += t.coef,
                _ => out.push(t),
            }
        }
        self.terms = out;
        self
    }

    /// Value at `(ĥ, w)`; `hp[p] = ĥ^p`.
    pub fn value(&self, hp: &[f64; 4], w: &[f64]) -> f64 {
        self.terms.iter().fold(self.konst, |acc, t| {
            acc + t.coef * hp[t.pow as usize] * w[t.var]
        })
    }

    /// Value and derivative in `ĥ` at `(ĥ, w)`, and `visit(var, ∂/∂w[var])` for every term (a
    /// variable with several terms is visited once per term: the caller sums).
    pub fn gradient(
        &self,
        hp: &[f64; 4],
        w: &[f64],
        mut visit: impl FnMut(usize, f64),
    ) -> (f64, f64) {
        let (mut val, mut dh) = (self.konst, 0.0);
        for t in &self.terms {
            let pw = t.pow as usize;
            let ch = t.coef * hp[pw];
            val += ch * w[t.var];
            visit(t.var, ch);
            if pw > 0 {
                dh += t.coef * pw as f64 * hp[pw - 1] * w[t.var];
            }
        }
        (val, dh)
    }
}

/// One joint's scales and normalised limits, shared by its blocks.
#[derive(Clone, Copy, Debug)]
pub(super) struct JointScale {
    /// velocity, acceleration and jerk units (the limits' magnitudes)
    pub v: f64,
    pub a: f64,
    pub j: f64,
    /// position unit and origin: `p̂ = (p − p_ref)/P`
    pub p: f64,
    pub p_ref: f64,
    /// normalised bounds `[lo, hi]` of velocity, acceleration, jerk (tightened)
    pub v_box: [f64; 2],
    pub a_box: [f64; 2],
    pub j_box: [f64; 2],
    /// normalised position range, if any
    pub p_box: Option<[f64; 2]>,
}

/// A limit row with its bounds.
#[derive(Clone, Debug)]
pub(super) struct Row {
    pub poly: Poly,
    pub lo: f64,
    pub hi: f64,
}

/// Which kind of limit a row states (for the refinement and the reports).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum RowKind {
    /// acceleration at interior knot m
    Acc(usize),
    /// velocity at interior knot m
    Vel(usize),
    /// an interior velocity control point of piece k
    VelHull(usize),
    /// position at interior knot m
    Pos(usize),
    /// an interior position control point of piece k
    PosHull(usize),
}

/// The rows of one block: its end conditions and limit rows.
#[derive(Clone, Debug)]
pub(super) struct BlockRows {
    /// number of pieces
    pub k: usize,
    /// `p_K − q1`, `v_K − v1`, `a_K − a1` (normalised), zero at a solution
    pub ends: [Poly; 3],
    pub rows: Vec<Row>,
    pub kinds: Vec<RowKind>,
    /// the limit rows in separable form (`separable.rs`), one per row, and the pieces' `φ_i`
    pub sep: Vec<SepRow>,
    pub phi: Vec<[f64; 3]>,
}

impl BlockRows {
    /// Number of local variables `(v0, a0, u_0..u_{K−1}, v1, a1)`.
    pub fn n_local(&self) -> usize {
        self.k + 4
    }
    /// Index of `v1` (then `a1`).
    pub fn v1(&self) -> usize {
        self.k + 2
    }
}

/// The cumulative fractions `F_m`, m = 0..=K; the last is exactly one (rounding of the sum).
fn cumulative(frac: &[f64]) -> Vec<f64> {
    let k = frac.len();
    let mut cum = vec![0.0; k + 1];
    for m in 0..k {
        cum[m + 1] = cum[m] + frac[m];
    }
    cum[k] = 1.0;
    cum
}

/// The jerk's weight in the normalised acceleration, velocity and position: `J T/A`,
/// `J T²/V`, `J T³/P`.
fn jerk_ratios(sc: &JointScale, time: f64) -> (f64, f64, f64) {
    (
        sc.j * time / sc.a,
        sc.j * time * time / sc.v,
        sc.j * time.powi(3) / sc.p,
    )
}

/// The knot polynomials `(p_m, v_m, a_m)`, m = 0..=K, of a block (see the module doc), in
/// normalised units; `time` is the task's time scale `T`, `p0` the via value at the start.
pub(super) fn knot_polys(frac: &[f64], sc: &JointScale, time: f64, p0: f64) -> Vec<[Poly; 3]> {
    let (k, cum) = (frac.len(), cumulative(frac));
    let (ra, rv, rp) = jerk_ratios(sc, time);
    (0..=k)
        .map(|m| {
            let fm = cum[m];
            let mut a = Poly::var(A0, 1.0, 0);
            let mut v =
                Poly::var(V0, 1.0, 0).plus(&Poly::var(A0, sc.a * time / sc.v * fm, 1), 1.0, 0);
            let mut p = Poly {
                konst: (p0 - sc.p_ref) / sc.p,
                terms: vec![],
            }
            .plus(&Poly::var(V0, sc.v * time / sc.p * fm, 1), 1.0, 0)
            .plus(
                &Poly::var(A0, sc.a * time * time / sc.p * fm * fm / 2.0, 2),
                1.0,
                0,
            );
            for kk in 0..m {
                let (fk, ck, ck1) = (frac[kk], cum[kk], cum[kk + 1]);
                a.terms.push(Term {
                    var: U0 + kk,
                    pow: 1,
                    coef: ra * fk,
                });
                v.terms.push(Term {
                    var: U0 + kk,
                    pow: 2,
                    coef: rv * fk * (fm - ck - fk / 2.0),
                });
                p.terms.push(Term {
                    var: U0 + kk,
                    pow: 3,
                    coef: rp * ((fm - ck).powi(3) - (fm - ck1).powi(3)) / 6.0,
                });
            }
            [p, v, a]
        })
        .collect()
}

/// The knot states `(p_m, v_m, a_m)` of [`knot_polys`] as separable rows (`separable.rs`,
/// module doc: the jerk coefficients `ra ĥ 2C_i`, `rv ĥ² (2C_i F + B_i)`, `rp ĥ³ (C_i F² + B_i F
/// + A_i)` at the knot's cumulative fraction `F`).
fn knot_seps(frac: &[f64], sc: &JointScale, time: f64, p0: f64) -> Vec<[SepRow; 3]> {
    let (k, cum) = (frac.len(), cumulative(frac));
    let (ra, rv, rp) = jerk_ratios(sc, time);
    (0..=k)
        .map(|lead| {
            let f = cum[lead];
            let row = |deg, beta, v0, a0, konst| SepRow {
                deg,
                lead,
                beta,
                gamma: 0.0,
                v0,
                a0,
                konst,
            };
            let p = row(
                3,
                [rp * f * f, rp * f, rp],
                sc.v * time / sc.p * f,
                sc.a * time * time / sc.p * f * f / 2.0,
                (p0 - sc.p_ref) / sc.p,
            );
            let v = row(2, [2.0 * rv * f, rv, 0.0], 1.0, sc.a * time / sc.v * f, 0.0);
            let a = row(1, [2.0 * ra, 0.0, 0.0], 0.0, 1.0, 0.0);
            [p, v, a]
        })
        .collect()
}

/// The state polynomials `(p̂, v̂, â)` at fraction `f` ∈ [0, 1] of a block's segment (inside a
/// piece, not only at its knots): the knot polynomials of the piece that holds `f`, advanced by
/// its constant jerk over the rest (`τ = T ĥ δ`, `δ = f − F_k`).
pub(super) fn state_at(frac: &[f64], sc: &JointScale, time: f64, p0: f64, f: f64) -> [Poly; 3] {
    let knots = knot_polys(frac, sc, time, p0);
    let k = frac.len();
    let mut start = 0.0;
    let mut kk = 0;
    while kk + 1 < k && start + frac[kk] <= f {
        start += frac[kk];
        kk += 1;
    }
    let d = (f - start).max(0.0);
    if d == 0.0 || f >= 1.0 {
        let m = if f >= 1.0 { k } else { kk };
        return knots[m].clone();
    }
    let [p, v, a] = &knots[kk];
    let u = Poly::var(U0 + kk, 1.0, 0);
    let a_out = a.clone().plus(&u, sc.j * time / sc.a * d, 1);
    let v_out = v.clone().plus(a, sc.a * time / sc.v * d, 1).plus(
        &u,
        sc.j * time * time / sc.v * d * d / 2.0,
        2,
    );
    let p_out = p
        .clone()
        .plus(v, sc.v * time / sc.p * d, 1)
        .plus(a, sc.a * time * time / sc.p * d * d / 2.0, 2)
        .plus(&u, sc.j * time.powi(3) / sc.p * d.powi(3) / 6.0, 3);
    [p_out, v_out, a_out]
}

/// Which optional rows a block carries: per piece, the velocity hull rows and (with a position
/// range) the position hull rows. Without them a piece's interior is unconstrained and is
/// checked at its exact extremum after the solve (`mod.rs` adds the rows where needed).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Hulls {
    pub velocity: Vec<bool>,
    pub position: Vec<bool>,
}

impl Hulls {
    pub fn none(k: usize) -> Hulls {
        Hulls {
            velocity: vec![false; k],
            position: vec![false; k],
        }
    }
}

/// The rows of a block: `frac` the piece fractions (summing to one), `q0`, `q1` the via values
/// at its ends (joint units), `time` the task's time scale, `hulls` the optional rows.
pub(super) fn block_rows(
    frac: &[f64],
    sc: &JointScale,
    time: f64,
    (q0, q1): (f64, f64),
    hulls: &Hulls,
) -> BlockRows {
    let k = frac.len();
    let knots = knot_polys(frac, sc, time, q0);
    let (v1, a1) = (k + 2, k + 3);
    let [pk, vk, ak] = &knots[k];
    let ends = [
        pk.clone().plus(
            &Poly {
                konst: -(q1 - sc.p_ref) / sc.p,
                terms: vec![],
            },
            1.0,
            0,
        ),
        vk.clone().plus(&Poly::var(v1, -1.0, 0), 1.0, 0),
        ak.clone().plus(&Poly::var(a1, -1.0, 0), 1.0, 0),
    ];
    let seps = knot_seps(frac, sc, time, q0);
    let phi = phis(frac);
    let (mut rows, mut sep, mut kinds) = (Vec::new(), Vec::new(), Vec::new());
    let mut push = |(poly, s): (Poly, SepRow), b: [f64; 2], kind: RowKind| {
        rows.push(Row {
            poly,
            lo: b[0],
            hi: b[1],
        });
        sep.push(s);
        kinds.push(kind);
    };
    for m in 1..k {
        let ([_, v, a], [_, sv, sa]) = (&knots[m], &seps[m]);
        push((a.clone(), *sa), sc.a_box, RowKind::Acc(m));
        push((v.clone(), *sv), sc.v_box, RowKind::Vel(m));
    }
    // velocity control points: v_k + (A/V)(f_k/4) τ-term · a_k, with τ = T ĥ f_k
    let (ra, v_box) = (sc.a * time / sc.v, sc.v_box);
    for kk in (0..k).filter(|&kk| hulls.velocity[kk]) {
        let ([_, vk0, ak0], vk1) = (&knots[kk], &knots[kk + 1][1]);
        let ([_, sv0, sa0], sv1) = (&seps[kk], &seps[kk + 1][1]);
        let quarter = ra * frac[kk] / 4.0;
        for (w0, w1) in [(1.0, 0.0), (0.75, 0.25), (0.5, 0.5)] {
            let c = match w1 {
                0.0 => vk0.clone(),
                _ => Poly::default().plus(vk0, w0, 0).plus(vk1, w1, 0),
            }
            .plus(ak0, quarter, 1);
            let sr = sv0
                .scaled(w0)
                .plus(sv1, w1, 0, &phi)
                .plus(sa0, quarter, 1, &phi);
            push((c, sr), v_box, RowKind::VelHull(kk));
        }
    }
    if let Some(pb) = sc.p_box {
        let rp = sc.v * time / sc.p;
        for m in 1..k {
            push((knots[m][0].clone(), seps[m][0]), pb, RowKind::Pos(m));
        }
        for kk in (0..k).filter(|&kk| hulls.position[kk]) {
            let third = rp * frac[kk] / 3.0;
            for (at, sign) in [(kk, 1.0), (kk + 1, -1.0)] {
                let ([p, v, _], [sp, sv, _]) = (&knots[at], &seps[at]);
                let row = (
                    p.clone().plus(v, sign * third, 1),
                    sp.plus(sv, sign * third, 1, &phi),
                );
                push(row, pb, RowKind::PosHull(kk));
            }
        }
    }
    BlockRows {
        k,
        ends,
        rows,
        kinds,
        sep,
        phi,
    }
}

/// Uneven scales with a position range, for the module tests.
#[cfg(test)]
pub(super) fn test_scale() -> JointScale {
    JointScale {
        v: 1.3,
        a: 0.7,
        j: 2.1,
        p: 1.3 * 1.7,
        p_ref: 0.4,
        v_box: [-1.0, 1.0],
        a_box: [-1.0, 1.0],
        j_box: [-1.0, 1.0],
        p_box: Some([-5.0, 5.0]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrate the pieces one by one (the LP design's transitions) and compare with the
    /// condensed knot polynomials.
    #[test]
    fn knot_polynomials_match_piecewise_integration() {
        let sc = test_scale();
        let frac = [0.1, 0.25, 0.3, 0.2, 0.15];
        let (time, h_hat, p0) = (1.7, 1.3, 0.9);
        let w = [0.3, -0.4, 0.9, -0.2, 0.5, -1.0, 0.7, 0.0, 0.0];
        let knots = knot_polys(&frac, &sc, time, p0);
        let h = time * h_hat;
        let hp = [1.0, h_hat, h_hat * h_hat, h_hat.powi(3)];
        let (mut p, mut v, mut a) = (p0, w[V0] * sc.v, w[A0] * sc.a);
        for m in 0..=frac.len() {
            let [pp, vp, ap] = &knots[m];
            assert!(
                (pp.value(&hp, &w) * sc.p + sc.p_ref - p).abs() < 1e-12,
                "p at {m}"
            );
            assert!((vp.value(&hp, &w) * sc.v - v).abs() < 1e-12, "v at {m}");
            assert!((ap.value(&hp, &w) * sc.a - a).abs() < 1e-12, "a at {m}");
            if m < frac.len() {
                let (tau, u) = (h * frac[m], w[U0 + m] * sc.j);
                p += v * tau + a * tau * tau / 2.0 + u * tau.powi(3) / 6.0;
                v += a * tau + u * tau * tau / 2.0;
                a += u * tau;
            }
        }
    }

    /// The state inside a piece is the piece integrated from its start knot.
    #[test]
    fn state_inside_a_piece_matches_integration() {
        let sc = test_scale();
        let frac = [0.1, 0.25, 0.3, 0.2, 0.15];
        let (time, h_hat, p0): (f64, f64, f64) = (1.7, 1.3, 0.9);
        let w = [0.3, -0.4, 0.9, -0.2, 0.5, -1.0, 0.7, 0.0, 0.0];
        let hp = [1.0, h_hat, h_hat * h_hat, h_hat.powi(3)];
        let knots = knot_polys(&frac, &sc, time, p0);
        for f in [0.0, 0.05, 0.1, 0.2, 0.5, 0.77, 0.99, 1.0] {
            let [p, v, a] = state_at(&frac, &sc, time, p0, f);
            // the piece holding f and the time from its start (seconds)
            let (mut kk, mut start) = (0, 0.0);
            while kk + 1 < frac.len() && start + frac[kk] <= f {
                start += frac[kk];
                kk += 1;
            }
            let tau = time * h_hat * (f - start);
            let (pk, vk, ak) = (
                knots[kk][0].value(&hp, &w) * sc.p + sc.p_ref,
                knots[kk][1].value(&hp, &w) * sc.v,
                knots[kk][2].value(&hp, &w) * sc.a,
            );
            let u = w[U0 + kk] * sc.j;
            let pe = pk + vk * tau + ak * tau * tau / 2.0 + u * tau.powi(3) / 6.0;
            let ve = vk + ak * tau + u * tau * tau / 2.0;
            let ae = ak + u * tau;
            assert!(
                (p.value(&hp, &w) * sc.p + sc.p_ref - pe).abs() < 1e-12,
                "p at {f}"
            );
            assert!((v.value(&hp, &w) * sc.v - ve).abs() < 1e-12, "v at {f}");
            assert!((a.value(&hp, &w) * sc.a - ae).abs() < 1e-12, "a at {f}");
        }
    }

    /// The velocity hull rows bound the exact velocity of each piece from above (a sampled
    /// check of the convex-hull property on random states).
    #[test]
    fn velocity_hull_contains_the_piece() {
        let sc = test_scale();
        let frac = [0.2, 0.5, 0.3];
        let all = Hulls {
            velocity: vec![true; 3],
            position: vec![true; 3],
        };
        let b = block_rows(&frac, &sc, 1.0, (0.0, 1.0), &all);
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..200 {
            let w: Vec<f64> = (0..b.n_local()).map(|_| rnd()).collect();
            let h_hat = 0.5 + rnd().abs() * 2.0;
            let hp = [1.0, h_hat, h_hat * h_hat, h_hat.powi(3)];
            let knots = knot_polys(&frac, &sc, 1.0, 0.0);
            for kk in 0..frac.len() {
                let hull: Vec<f64> = b
                    .rows
                    .iter()
                    .zip(&b.kinds)
                    .filter(|(_, kd)| **kd == RowKind::VelHull(kk))
                    .map(|(r, _)| r.poly.value(&hp, &w))
                    .collect();
                let v0 = knots[kk][1].value(&hp, &w);
                let v1 = knots[kk + 1][1].value(&hp, &w);
                let hi = hull
                    .iter()
                    .copied()
                    .chain([v0, v1])
                    .fold(f64::MIN, f64::max);
                let lo = hull
                    .iter()
                    .copied()
                    .chain([v0, v1])
                    .fold(f64::MAX, f64::min);
                let (a0, u) = (knots[kk][2].value(&hp, &w) * sc.a, w[U0 + kk] * sc.j);
                let tau = h_hat * frac[kk];
                for i in 0..=20 {
                    let s = tau * i as f64 / 20.0;
                    let v = (v0 * sc.v + a0 * s + u * s * s / 2.0) / sc.v;
                    assert!(
                        v <= hi + 1e-12 && v >= lo - 1e-12,
                        "{v} not in [{lo}, {hi}]"
                    );
                }
            }
        }
    }
}
