//! The recursive Newton–Euler algorithm specialised to an all-revolute chain, for the planner's
//! torque scans (`strict::torque`); the verifier keeps the generic [`Robot::rnea_core`], so the
//! two are independent computations of eq. 52 and agree to rounding (`dynamics::tests`).
//!
//! The recursion runs in **joint frames** instead of link frames (Featherstone, *Rigid Body
//! Dynamics Algorithms*, 2008, §4.4 and Table 5.1: the joint transform is `X_J(q)·X_T`): frame
//! J_i is the link frame of joint i's parent, moved by `before_i·Q_i·Rz(q_i)` (Q_i taking z to
//! the axis, as in [`super::robot::JointKinematics`]), so that joint i rotates about J_i's own z
//! axis through its origin. There the motion subspace is S_i = (z, 0): S q̇ and the velocity
//! products with it are component picks (ω × z q̇ = (ω_y q̇, −ω_x q̇, 0)), the linear part of S
//! drops out, τ_i = S_iᵀ f_i is the z component of the moment, and the fixed transform
//! `after_i·before_{i+1}` merges into one constant rotation `T` and offset `p` per joint, so that
//! J_{i−1} → J_i is `R = T·Rz(q)` (12 products from cos q, sin q) with p constant. Each link's
//! inertia is moved once into its joint frame. Why: a 1 kHz torque check evaluates thousands of
//! states per plan and this recursion is most of the torque stage (measurements in
//! `docs/numerics.md`). The scans take their samples two at a time through
//! [`RevoluteChain::inverse_dynamics_pair`], the same recursion with every scalar a pair of SSE2
//! lanes.

use super::rnea::RneaWorkspace;
use super::robot::Robot;
use super::spatial::Body;
use nalgebra::{Matrix3, Vector3};

/// Joint i of an all-revolute chain, in joint frames.
#[derive(Debug, Clone, PartialEq)]
struct RevoluteLink {
    /// Axes of J_i at q_i = 0 in J_{i−1} (the base frame for i = 0).
    t: Matrix3<f64>,
    /// Origin of J_i in J_{i−1}.
    p: Vector3<f64>,
    /// Link i's inertia in J_i (constant: J_i moves with the link).
    body: Body,
}

/// An all-revolute chain prepared for [`RevoluteChain::inverse_dynamics`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RevoluteChain {
    links: Vec<RevoluteLink>,
    /// The same, every constant in both lanes (aligned, so the pair recursion multiplies by
    /// them straight from memory).
    pairs: Vec<PairLink>,
}

/// A [`RevoluteLink`] with each number in both lanes: columns of T, p, columns of I_o, h, m.
#[derive(Debug, Clone, PartialEq)]
struct PairLink {
    t: [V2; 3],
    p: V2,
    io: [V2; 3],
    h: V2,
    m: L2,
}

impl RevoluteChain {
    /// The chain of `robot`, or `None` when a joint is prismatic (the generic recursion serves).
    ///
    /// From the link-frame form `R_i = rb_i·Rz(q_i)·ra_i`, `p_i = pb_i + rb_i·Rz(q_i)·pa_i`:
    /// J_i sits at `pb_i` with axes `rb_i·Rz(q_i)` in link frame i−1, and link frame i−1 sits at
    /// `pa_{i−1}` with axes `ra_{i−1}` in J_{i−1}; so `T_i = ra_{i−1}·rb_i`,
    /// `p_i = pa_{i−1} + ra_{i−1}·pb_i` (i = 0: `rb_0`, `pb_0`), and link i's body in J_i is its
    /// link-frame body moved by (ra_i, pa_i).
    pub fn of(robot: &Robot) -> Option<RevoluteChain> {
        if robot.kin.iter().any(|k| k.prismatic) {
            return None;
        }
        let mut links = Vec::with_capacity(robot.kin.len());
        let mut prev: Option<(Matrix3<f64>, Vector3<f64>)> = None;
        for k in &robot.kin {
            let (t, p) = match prev {
                None => (k.rb, k.pb),
                Some((ra, pa)) => (ra * k.rb, pa + ra * k.pb),
            };
            links.push(RevoluteLink {
                t,
                p,
                body: k.body.to_parent(&k.ra, &k.pa),
            });
            prev = Some((k.ra, k.pa));
        }
        let pairs = links
            .iter()
            .map(|l| PairLink {
                t: [0, 1, 2].map(|k| V2::splat(&l.t.column(k).into())),
                p: V2::splat(&l.p),
                io: [0, 1, 2].map(|k| V2::splat(&l.body.io.column(k).into())),
                h: V2::splat(&l.body.h),
                m: L2([l.body.m; 2]),
            })
            .collect();
        Some(RevoluteChain { links, pairs })
    }

    #[cfg(test)]
    pub fn n_joints(&self) -> usize {
        self.links.len()
    }

    /// τ = D(θ)θ̈ + h(θ, θ̇) + c(θ) (eq. 52) under `gravity` (base frame), as
    /// [`Robot::rnea_core`] but in joint frames (module doc). Lengths are the caller's
    /// responsibility (every slice and the workspace sized for this chain).
    ///
    /// The sines and cosines of all joints first, by [`sin_cos_into`].
    ///
    /// Forward, link i from its parent with R = T·Rz(q_i): ω_i = Rᵀω + z q̇_i,
    /// v_i = Rᵀ(v + ω × p), ω̇_i = Rᵀω̇ + z q̈_i + ω_i × z q̇_i, a_i = Rᵀ(a + ω̇ × p) + v_i × z q̇_i
    /// (spatial acceleration), the body force n_i = I_o ω̇_i + h × a_i + ω_i × (I_o ω_i + h × v_i)
    /// − v_i × (h × ω_i), f_i = m a_i − h × ω̇_i + ω_i × (m v_i − h × ω_i) (the v_i × m v_i term
    /// of the generic form is zero). Backward: τ_i = (n_i)_z, and (R f, R n + p × R f) adds to the
    /// parent's force.
    #[inline]
    pub fn inverse_dynamics(
        &self,
        ws: &mut RneaWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity: &Vector3<f64>,
        tau: &mut [f64],
    ) {
        let mut w = Vector3::zeros();
        let mut v = Vector3::zeros();
        let mut dw = Vector3::zeros();
        let mut dv = -gravity;
        sin_cos_into(q, &mut ws.sin, &mut ws.cos);
        for (i, l) in self.links.iter().enumerate() {
            let (s, c) = (ws.sin[i], ws.cos[i]);
            let (t0, t1) = (l.t.column(0), l.t.column(1));
            // T·Rz(q): Rz mixes the first two columns of T
            let r =
                Matrix3::from_columns(&[t0 * c + t1 * s, t1 * c - t0 * s, l.t.column(2).into()]);
            let (qdi, qddi) = (qd[i], qdd[i]);
            let mut wi = r.tr_mul(&w);
            wi.z += qdi;
            let vi = r.tr_mul(&(v + w.cross(&l.p)));
            let dwi = r.tr_mul(&dw) + Vector3::new(wi.y * qdi, -wi.x * qdi, qddi);
            let dvi = r.tr_mul(&(dv + dw.cross(&l.p))) + Vector3::new(vi.y * qdi, -vi.x * qdi, 0.0);
            let b = &l.body;
            let hw = b.h.cross(&wi);
            let nv = b.io * wi + b.h.cross(&vi);
            let fv = vi * b.m - hw;
            ws.n[i] = b.io * dwi + b.h.cross(&dvi) + wi.cross(&nv) - vi.cross(&hw);
            ws.f[i] = dvi * b.m - b.h.cross(&dwi) + wi.cross(&fv);
            ws.r[i] = r;
            w = wi;
            v = vi;
            dw = dwi;
            dv = dvi;
        }
        let mut nc = Vector3::zeros();
        let mut fc = Vector3::zeros();
        for i in (0..self.links.len()).rev() {
            let n = ws.n[i] + nc;
            let f = ws.f[i] + fc;
            tau[i] = n.z;
            fc = ws.r[i] * f;
            nc = ws.r[i] * n + self.links[i].p.cross(&fc);
        }
    }
}

/// One quantity of two states (lanes): each operation on it is one packed SSE2 instruction, so
/// the scans evaluate their samples two at a time ([`RevoluteChain::inverse_dynamics_pair`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(16))]
struct L2([f64; 2]);

impl std::ops::Add for L2 {
    type Output = L2;
    #[inline(always)]
    fn add(self, o: L2) -> L2 {
        L2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
}
impl std::ops::Sub for L2 {
    type Output = L2;
    #[inline(always)]
    fn sub(self, o: L2) -> L2 {
        L2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
}
impl std::ops::Mul for L2 {
    type Output = L2;
    #[inline(always)]
    fn mul(self, o: L2) -> L2 {
        L2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

/// A 3-vector of two states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct V2 {
    x: L2,
    y: L2,
    z: L2,
}

impl V2 {
    const ZERO: V2 = V2 {
        x: L2([0.0; 2]),
        y: L2([0.0; 2]),
        z: L2([0.0; 2]),
    };
    #[inline(always)]
    fn splat(v: &Vector3<f64>) -> V2 {
        V2 {
            x: L2([v.x; 2]),
            y: L2([v.y; 2]),
            z: L2([v.z; 2]),
        }
    }
    #[inline(always)]
    fn add(self, o: V2) -> V2 {
        V2 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    fn sub(self, o: V2) -> V2 {
        V2 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline(always)]
    fn times(self, k: L2) -> V2 {
        V2 {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }
    #[inline(always)]
    fn dot(self, o: V2) -> L2 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    fn cross(self, o: V2) -> V2 {
        V2 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
}

/// Scratch space of [`RevoluteChain::inverse_dynamics_pair`].
#[derive(Debug, Clone)]
pub(crate) struct PairWorkspace {
    /// Per joint, both states: the body moment and force.
    n: Vec<V2>,
    f: Vec<V2>,
    /// The q of both states, joint-major, and their sines and cosines.
    q: Vec<f64>,
    sin: Vec<f64>,
    cos: Vec<f64>,
}

impl PairWorkspace {
    pub fn new(n: usize) -> PairWorkspace {
        PairWorkspace {
            n: vec![V2::ZERO; n],
            f: vec![V2::ZERO; n],
            q: vec![0.0; 2 * n],
            sin: vec![0.0; 2 * n],
            cos: vec![0.0; 2 * n],
        }
    }
}

impl RevoluteChain {
    /// [`RevoluteChain::inverse_dynamics`] for two states at once, `q[s]`, `qd[s]`, `qdd[s]` →
    /// `tau[s]` (s = 0, 1): the same recursion, every scalar a pair of lanes (`L2`).
    pub fn inverse_dynamics_pair(
        &self,
        ws: &mut PairWorkspace,
        q: [&[f64]; 2],
        qd: [&[f64]; 2],
        qdd: [&[f64]; 2],
        gravity: &Vector3<f64>,
        tau: [&mut [f64]; 2],
    ) {
        let nj = self.links.len();
        for i in 0..nj {
            ws.q[2 * i] = q[0][i];
            ws.q[2 * i + 1] = q[1][i];
        }
        sin_cos_into(&ws.q, &mut ws.sin, &mut ws.cos);
        let mut w = V2::ZERO;
        let mut v = V2::ZERO;
        let mut dw = V2::ZERO;
        let mut dv = V2::splat(&-gravity);
        for (i, l) in self.pairs.iter().enumerate() {
            let s = L2([ws.sin[2 * i], ws.sin[2 * i + 1]]);
            let c = L2([ws.cos[2 * i], ws.cos[2 * i + 1]]);
            // Rᵀx = Rz(q)ᵀ(Tᵀx): only cos q, sin q vary, R is never formed
            let tr = |x: V2| {
                let y = V2 {
                    x: l.t[0].dot(x),
                    y: l.t[1].dot(x),
                    z: l.t[2].dot(x),
                };
                V2 {
                    x: c * y.x + s * y.y,
                    y: c * y.y - s * y.x,
                    z: y.z,
                }
            };
            let qdi = L2([qd[0][i], qd[1][i]]);
            let qddi = L2([qdd[0][i], qdd[1][i]]);
            let mut wi = tr(w);
            wi.z = wi.z + qdi;
            let vi = tr(v.add(w.cross(l.p)));
            let mut dwi = tr(dw);
            dwi.x = dwi.x + wi.y * qdi;
            dwi.y = dwi.y - wi.x * qdi;
            dwi.z = dwi.z + qddi;
            let mut dvi = tr(dv.add(dw.cross(l.p)));
            dvi.x = dvi.x + vi.y * qdi;
            dvi.y = dvi.y - vi.x * qdi;
            let io = |x: V2| {
                l.io[0]
                    .times(x.x)
                    .add(l.io[1].times(x.y))
                    .add(l.io[2].times(x.z))
            };
            let hw = l.h.cross(wi);
            let nv = io(wi).add(l.h.cross(vi));
            let fv = vi.times(l.m).sub(hw);
            ws.n[i] = io(dwi)
                .add(l.h.cross(dvi))
                .add(wi.cross(nv))
                .sub(vi.cross(hw));
            ws.f[i] = dvi.times(l.m).sub(l.h.cross(dwi)).add(wi.cross(fv));
            w = wi;
            v = vi;
            dw = dwi;
            dv = dvi;
        }
        let mut nc = V2::ZERO;
        let mut fc = V2::ZERO;
        let [tau0, tau1] = tau;
        for i in (0..nj).rev() {
            let n = ws.n[i].add(nc);
            let f = ws.f[i].add(fc);
            tau0[i] = n.z.0[0];
            tau1[i] = n.z.0[1];
            let l = &self.pairs[i];
            let s = L2([ws.sin[2 * i], ws.sin[2 * i + 1]]);
            let c = L2([ws.cos[2 * i], ws.cos[2 * i + 1]]);
            // R x = T(Rz(q) x)
            let rot = |x: V2| {
                let (u0, u1) = (c * x.x - s * x.y, s * x.x + c * x.y);
                l.t[0]
                    .times(u0)
                    .add(l.t[1].times(u1))
                    .add(l.t[2].times(x.z))
            };
            fc = rot(f);
            nc = rot(n).add(l.p.cross(fc));
        }
    }
}

/// |x| up to which [`sin_cos_into`] reduces by its own three-part π/2 (beyond, `f64::sin_cos`):
/// the multiple k of π/2 stays below 2^20, so k times each 33-bit part of π/2 is exact.
const FAST_RANGE: f64 = 1e6;

/// sin x and cos x of every element of `x`, as `f64::sin_cos` to within a unit in the last place
/// or two (each is within one of the exact value); non-finite inputs give NaN, as there.
///
/// fdlibm's method, written without branches so that the loop over the joints vectorises:
/// x = k·π/2 + r with k the nearest integer (by adding and subtracting 1.5·2^52, whose low
/// mantissa bits are then k mod 4) and r by Cody–Waite with three 33-bit parts of π/2 and their
/// tail (FreeBSD msun `e_rem_pio2.c`, the medium-size branch without its refinement test: the
/// third part is always applied); sin r and cos r on |r| ≤ π/4 by the minimax polynomials of
/// msun `k_sin.c` and `k_cos.c` (errors < 1 ulp); the quadrant k mod 4 swaps and negates them.
/// Why: libm's `sin_cos` are opaque calls, one at a time, and six of them are a large part of a
/// state (`docs/numerics.md`); checked against `f64::sin_cos` in
/// `tests::sin_cos_agrees_with_the_library`.
#[inline]
// the msun constants are written as msun prints them (more digits than an f64 holds, each parsing
// to the double msun means), so that they can be checked against the source
#[allow(clippy::excessive_precision)]
pub(crate) fn sin_cos_into(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    // msun e_rem_pio2.c: pio2_1 (first 33 bits of π/2), pio2_2, pio2_3 (next 33 each), pio2_3t
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
    const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
    const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;
    // msun's invpio2 = 6.36619772367581382433e-1, the same double as 2/π
    const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
    const TOINT: f64 = 1.5 / f64::EPSILON; // 1.5·2^52: its unit in the last place is 1
                                           // msun k_sin.c
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    // msun k_cos.c
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    for ((&x, s_out), c_out) in x.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
        let t = x * INV_PIO2 + TOINT;
        let quadrant = t.to_bits() & 3;
        let k = t - TOINT;
        let r = x - k * PIO2_1 - k * PIO2_2 - k * PIO2_3 - k * PIO2_3T;
        let z = r * r;
        let w = z * z;
        let rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
        let s = r + z * r * (S1 + z * rs);
        let rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
        let hz = 0.5 * z;
        let one_hz = 1.0 - hz;
        let c = one_hz + (((1.0 - one_hz) - hz) + z * rc);
        // quadrant 1 and 3 swap sin and cos; sin is negated in 2, 3 and cos in 1, 2
        let swap = 0u64.wrapping_sub(quadrant & 1);
        let (sb, cb) = (s.to_bits(), c.to_bits());
        let sin_b = (sb & !swap) | (cb & swap);
        let cos_b = (cb & !swap) | (sb & swap);
        *s_out = f64::from_bits(sin_b ^ ((quadrant & 2) << 62));
        *c_out = f64::from_bits(cos_b ^ (((quadrant + 1) & 2) << 62));
    }
    for ((&x, s_out), c_out) in x.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
        // |x| ≥ 1e6 rad is no joint angle, but must not be wrong: the library's reduction
        if !(x.abs() <= FAST_RANGE) && x.is_finite() {
            (*s_out, *c_out) = x.sin_cos();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// Against the library's `sin_cos` (glibc's): within 2ε relative (1ε at most seen), over
    /// random angles of every joint range, near every multiple of π/2 up to 10^4 (where the
    /// reduction cancels), tiny and huge angles and non-finite ones.
    #[test]
    fn sin_cos_agrees_with_the_library() {
        let mut xs = vec![
            0.0, -0.0, 1e-300, -1e-300, 1e-8, 3.0, 7.5, 1e5, -1e5, 9.9e5, 1e6, 1e7,
        ];
        xs.extend([1e20, -3e15, f64::MAX, f64::MIN_POSITIVE]);
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200_000 {
            xs.push((next() - 0.5) * 40.0);
        }
        for _ in 0..20_000 {
            xs.push((next() - 0.5) * 2e4);
        }
        for k in -6400i32..=6400 {
            let c = k as f64 * FRAC_PI_2;
            for d in [
                0.0,
                1e-15,
                -1e-15,
                1e-9,
                -1e-9,
                std::f64::consts::FRAC_PI_4,
                -std::f64::consts::FRAC_PI_4,
            ] {
                xs.push(c + d);
            }
            if k != 0 {
                // the neighbouring floats (same sign, so one bit up and down)
                xs.push(f64::from_bits(c.to_bits() + 1));
                xs.push(f64::from_bits(c.to_bits() - 1));
            }
        }
        let mut s = vec![0.0; xs.len()];
        let mut c = vec![0.0; xs.len()];
        sin_cos_into(&xs, &mut s, &mut c);
        for (i, &x) in xs.iter().enumerate() {
            let (se, ce) = x.sin_cos();
            for (got, want) in [(s[i], se), (c[i], ce)] {
                let tol = 2.0 * f64::EPSILON * want.abs().max(f64::MIN_POSITIVE);
                assert!((got - want).abs() <= tol, "x = {x:e}: {got:e} vs {want:e}");
            }
        }
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let (mut s, mut c) = ([0.0; 3], [0.0; 3]);
        sin_cos_into(&bad, &mut s, &mut c);
        assert!(s.iter().chain(&c).all(|v| v.is_nan()));
    }
}
