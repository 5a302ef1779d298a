//! Inverse dynamics of paper §III.7: τ = D(θ)θ̈ + h(θ, θ̇) + c(θ) (eqs. 51–52), by the recursive
//! Newton–Euler algorithm (the paper used Hollerbach's recursive Lagrangian form, which gives the
//! same torques), and the mass matrix D(θ) by the composite-rigid-body algorithm.
//!
//! The recursion is written in link coordinates with spatial (6-D) quantities split in two
//! 3-vectors. Gravity enters as a fictitious upward acceleration of the base, a₀ = −g, so one
//! pass gives all of D θ̈ + h + c.

use super::revolute::PairWorkspace;
use super::robot::Robot;
use super::spatial::Body;
use crate::error::{Error, Location, Result};
use crate::task::inverse_dynamics::check_lengths;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// Scratch space for [`Robot::inverse_dynamics_into`]: per-link transforms and forces, sized once
/// for a robot so that repeated calls allocate nothing.
#[derive(Debug, Clone)]
pub struct RneaWorkspace {
    pub(super) r: Vec<Matrix3<f64>>,
    p: Vec<Vector3<f64>>,
    pub(super) n: Vec<Vector3<f64>>,
    pub(super) f: Vec<Vector3<f64>>,
    /// sin q_i, cos q_i for the joint-frame recursion.
    pub(super) sin: Vec<f64>,
    pub(super) cos: Vec<f64>,
    /// For two states at once ([`Robot::inverse_dynamics_scan_pair`]).
    pub(super) pair: PairWorkspace,
}

impl RneaWorkspace {
    /// Scratch space sized for `robot`.
    pub fn new(robot: &Robot) -> RneaWorkspace {
        let k = robot.n_joints();
        RneaWorkspace {
            r: vec![Matrix3::zeros(); k],
            p: vec![Vector3::zeros(); k],
            n: vec![Vector3::zeros(); k],
            f: vec![Vector3::zeros(); k],
            sin: vec![0.0; k],
            cos: vec![0.0; k],
            pair: PairWorkspace::new(k),
        }
    }
    fn fits(&self, n: usize) -> bool {
        self.r.len() == n
    }
}

/// States per rayon task in the batched calls: large enough that the split costs little.
const BATCH_CHUNK: usize = 256;

impl Robot {
    /// The recursion itself (eqs. 51–52); lengths are the caller's responsibility.
    ///
    /// Forward, link i from its parent: ω_i = Rᵀω + s_w q̇, v_i = Rᵀ(v + ω × p) + s_v q̇,
    /// a_i = X a_{i−1} + S q̈ + (ω_i, v_i) ×ₘ S q̇, and the body force f_i = I_i a_i + v_i ×* I_i v_i.
    /// Backward: τ_i = S_iᵀ f_i, and f_i (moved to the parent frame) adds to the parent's force.
    #[inline]
    pub(crate) fn rnea_core(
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
        for (i, k) in self.kin.iter().enumerate() {
            let (r, p) = k.transform(q[i]);
            let rt = r.transpose();
            let sw_qd = k.s_w * qd[i];
            let sv_qd = k.s_v * qd[i];
            let wi = rt * w + sw_qd;
            let vi = rt * (v + w.cross(&p)) + sv_qd;
            let dwi = rt * dw + k.s_w * qdd[i] + wi.cross(&sw_qd);
            let dvi =
                rt * (dv + dw.cross(&p)) + k.s_v * qdd[i] + wi.cross(&sv_qd) + vi.cross(&sw_qd);
            let (na, fa) = k.body.apply(&dwi, &dvi);
            let (nv, fv) = k.body.apply(&wi, &vi);
            ws.n[i] = na + wi.cross(&nv) + vi.cross(&fv);
            ws.f[i] = fa + wi.cross(&fv);
            ws.r[i] = r;
            ws.p[i] = p;
            w = wi;
            v = vi;
            dw = dwi;
            dv = dvi;
        }
        let mut nc = Vector3::zeros();
        let mut fc = Vector3::zeros();
        for i in (0..self.kin.len()).rev() {
            let k = &self.kin[i];
            let n = ws.n[i] + nc;
            let f = ws.f[i] + fc;
            tau[i] = k.s_w.dot(&n) + k.s_v.dot(&f);
            fc = ws.r[i] * f;
            nc = ws.r[i] * n + ws.p[i].cross(&fc);
        }
    }

    /// τ = D(θ)θ̈ + h(θ, θ̇) + c(θ) (eq. 52) by recursive Newton–Euler, with gravity.
    ///
    /// Never panics: arguments of the wrong length give a vector of N NaN (use
    /// [`Robot::try_inverse_dynamics`] to learn why); non-finite inputs propagate as NaN.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        let n = self.n_joints();
        if q.len() != n || qd.len() != n || qdd.len() != n {
            return vec![f64::NAN; n];
        }
        let mut tau = vec![0.0; n];
        self.rnea_core(
            &mut RneaWorkspace::new(self),
            q,
            qd,
            qdd,
            &self.gravity_vector(),
            &mut tau,
        );
        tau
    }

    /// As [`Robot::inverse_dynamics`], checking that q, qd, qdd each hold N finite values
    /// (`Error::task` naming `q`, `qd` or `qdd` and the joint).
    pub fn try_inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Vec<f64>> {
        self.check_vector("q", q)?;
        self.check_vector("qd", qd)?;
        self.check_vector("qdd", qdd)?;
        Ok(self.inverse_dynamics(q, qd, qdd))
    }

    /// Eq. 52 into `tau` with a caller-held workspace: no allocation. Checks lengths only
    /// (`Error::task` on `q`, `qd`, `qdd`, `tau` or `workspace`); NaN inputs give NaN torques.
    pub fn inverse_dynamics_into(
        &self,
        ws: &mut RneaWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        self.check_into(ws, q, qd, qdd, tau)?;
        self.rnea_core(ws, q, qd, qdd, &self.gravity_vector(), tau);
        Ok(())
    }

    /// Eq. 52 for the planner's torque scans (`strict::torque`): the joint-frame recursion of
    /// [`super::revolute`] when every joint is revolute, else [`Robot::rnea_core`]. The same
    /// checks as [`Robot::inverse_dynamics_into`]; the verifier does not use it.
    pub(crate) fn inverse_dynamics_scan(
        &self,
        ws: &mut RneaWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        self.check_into(ws, q, qd, qdd, tau)?;
        match &self.revolute {
            Some(chain) => chain.inverse_dynamics(ws, q, qd, qdd, &self.gravity_vector(), tau),
            None => self.rnea_core(ws, q, qd, qdd, &self.gravity_vector(), tau),
        }
        Ok(())
    }

    /// [`Robot::inverse_dynamics_scan`] for two states at once (`[s]`, s = 0, 1): the joint-frame
    /// recursion with every quantity a pair of SIMD lanes when every joint is revolute, else two
    /// calls of the generic one.
    pub(crate) fn inverse_dynamics_scan_pair(
        &self,
        ws: &mut RneaWorkspace,
        q: [&[f64]; 2],
        qd: [&[f64]; 2],
        qdd: [&[f64]; 2],
        tau: [&mut [f64]; 2],
    ) -> Result<()> {
        let [t0, t1] = tau;
        self.check_into(ws, q[0], qd[0], qdd[0], t0)?;
        self.check_into(ws, q[1], qd[1], qdd[1], t1)?;
        let g = self.gravity_vector();
        match &self.revolute {
            Some(chain) => chain.inverse_dynamics_pair(&mut ws.pair, q, qd, qdd, &g, [t0, t1]),
            None => {
                self.rnea_core(ws, q[0], qd[0], qdd[0], &g, t0);
                self.rnea_core(ws, q[1], qd[1], qdd[1], &g, t1);
            }
        }
        Ok(())
    }

    /// As [`Robot::inverse_dynamics_scan_into`], two states at once; for the benchmarks.
    #[doc(hidden)]
    pub fn inverse_dynamics_scan_pair_into(
        &self,
        ws: &mut RneaWorkspace,
        q: [&[f64]; 2],
        qd: [&[f64]; 2],
        qdd: [&[f64]; 2],
        tau: [&mut [f64]; 2],
    ) -> Result<()> {
        self.inverse_dynamics_scan_pair(ws, q, qd, qdd, tau)
    }

    /// [`Robot::inverse_dynamics_into`] by the planner's torque-scan path (the joint-frame
    /// recursion for an all-revolute robot), exposed for the benchmarks (`bench_rnea_speed`,
    /// `hot_paths`); not part of the API.
    #[doc(hidden)]
    pub fn inverse_dynamics_scan_into(
        &self,
        ws: &mut RneaWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        self.inverse_dynamics_scan(ws, q, qd, qdd, tau)
    }

    fn check_into(
        &self,
        ws: &RneaWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &[f64],
    ) -> Result<()> {
        let n = self.n_joints();
        check_lengths(n, [q, qd, qdd, tau])?;
        if !ws.fits(n) {
            return Err(Error::task(
                Location::field("workspace"),
                "was made for a robot with another number of joints",
            ));
        }
        Ok(())
    }

    /// Eq. 52 over k states at once: q, qd, qdd row-major k × N, result row-major k × N.
    /// Large batches are split over threads. `Error::task` names the argument whose length is not
    /// a multiple of N or differs from q's, and the state (as `via_point`) and joint of a
    /// non-finite value.
    pub fn inverse_dynamics_many(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Vec<f64>> {
        let n = self.n_joints();
        self.check_batch(q, qd, qdd)?;
        let mut tau = vec![0.0; q.len()];
        let g = self.gravity_vector();
        let chunk = BATCH_CHUNK * n;
        tau.par_chunks_mut(chunk).enumerate().for_each(|(c, out)| {
            let mut ws = RneaWorkspace::new(self);
            let base = c * chunk;
            for (s, t) in out.chunks_exact_mut(n).enumerate() {
                let o = base + s * n;
                self.rnea_core(&mut ws, &q[o..o + n], &qd[o..o + n], &qdd[o..o + n], &g, t);
            }
        });
        Ok(tau)
    }

    fn check_batch(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<()> {
        let n = self.n_joints();
        if !q.len().is_multiple_of(n) {
            return Err(Error::task(
                Location::field("q"),
                format!("length {} is not a multiple of {n} joints", q.len()),
            ));
        }
        for (field, a) in [("qd", qd), ("qdd", qdd)] {
            if a.len() != q.len() {
                return Err(Error::task(
                    Location::field(field),
                    format!("needs as many values as q ({}), got {}", q.len(), a.len()),
                ));
            }
        }
        for (field, a) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if let Some(i) = a.iter().position(|x| !x.is_finite()) {
                return Err(Error::task(
                    Location::field(field).via_point(i / n).joint(i % n),
                    format!(
                        "must be finite, got {} (state {}, joint {})",
                        a[i],
                        i / n,
                        i % n
                    ),
                ));
            }
        }
        Ok(())
    }

    /// c(θ) of eqs. 51–56: the torque that holds the arm still against gravity (NaN on a wrong
    /// length, as [`Robot::inverse_dynamics`]).
    pub fn gravity(&self, q: &[f64]) -> Vec<f64> {
        let z = vec![0.0; self.n_joints()];
        self.inverse_dynamics(q, &z, &z)
    }

    /// As [`Robot::gravity`], checking q.
    pub fn try_gravity(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.check_vector("q", q)?;
        Ok(self.gravity(q))
    }

    /// h(θ, θ̇) + c(θ) of eq. 52: the torque at zero acceleration (NaN on a wrong length).
    pub fn coriolis_gravity(&self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        let z = vec![0.0; self.n_joints()];
        self.inverse_dynamics(q, qd, &z)
    }

    /// As [`Robot::coriolis_gravity`], checking q and qd.
    pub fn try_coriolis_gravity(&self, q: &[f64], qd: &[f64]) -> Result<Vec<f64>> {
        self.check_vector("q", q)?;
        self.check_vector("qd", qd)?;
        Ok(self.coriolis_gravity(q, qd))
    }

    /// D(θ) of eq. 52, row-major N × N, by the composite-rigid-body algorithm: the composite
    /// inertia of links i..N, I^c_i, gives D_ii = S_iᵀ I^c_i S_i, and the force I^c_i S_i carried
    /// down to each earlier frame j gives D_ji = D_ij = S_jᵀ (ᵢXⱼ)ᵀ I^c_i S_i.
    /// A wrong length gives N × N NaN.
    pub fn mass_matrix(&self, q: &[f64]) -> Vec<f64> {
        let n = self.n_joints();
        if q.len() != n {
            return vec![f64::NAN; n * n];
        }
        let tf: Vec<_> = self
            .kin
            .iter()
            .zip(q)
            .map(|(k, &qi)| k.transform(qi))
            .collect();
        let mut ic: Vec<Body> = self.kin.iter().map(|k| k.body).collect();
        for i in (1..n).rev() {
            let moved = ic[i].to_parent(&tf[i].0, &tf[i].1);
            ic[i - 1].add(&moved);
        }
        let mut d = vec![0.0; n * n];
        for i in 0..n {
            let k = &self.kin[i];
            let (mut nn, mut ff) = ic[i].apply(&k.s_w, &k.s_v);
            d[i * n + i] = k.s_w.dot(&nn) + k.s_v.dot(&ff);
            for j in (0..i).rev() {
                let (r, p) = &tf[j + 1];
                ff = r * ff;
                nn = r * nn + p.cross(&ff);
                let kj = &self.kin[j];
                let dij = kj.s_w.dot(&nn) + kj.s_v.dot(&ff);
                d[i * n + j] = dij;
                d[j * n + i] = dij;
            }
        }
        d
    }

    /// As [`Robot::mass_matrix`], checking q.
    pub fn try_mass_matrix(&self, q: &[f64]) -> Result<Vec<f64>> {
        self.check_vector("q", q)?;
        Ok(self.mass_matrix(q))
    }

    /// Kinetic energy ½ θ̇ᵀ D(θ) θ̇ (J).
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let n = self.n_joints();
        if qd.len() != n {
            return f64::NAN;
        }
        let d = self.mass_matrix(q);
        let mut e = 0.0;
        for i in 0..n {
            for j in 0..n {
                e += qd[i] * d[i * n + j] * qd[j];
            }
        }
        0.5 * e
    }

    /// Potential energy −Σ m_i g·c_i (J), c_i the centre of mass of link i in the base frame;
    /// zero at the base origin. Its gradient is c(θ) (eq. 52).
    pub fn potential_energy(&self, q: &[f64]) -> f64 {
        let g = self.gravity_vector();
        if self.check_vector("q", q).is_err() {
            return f64::NAN;
        }
        self.frames(q)
            .iter()
            .zip(&self.kin)
            .map(|((r, p), k)| {
                // m·c in the base frame = m·p + R·h.
                let mc = p * k.body.m + r * k.body.h;
                -g.dot(&mc)
            })
            .sum()
    }
}
