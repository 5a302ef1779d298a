//! The one trajectory type every planner fills in and the verifier reads: per joint a piecewise
//! polynomial of degree ≤ 3 with its own breaks, in the local power basis
//! `q(t) = c0 + c1·s + c2·s² + c3·s³`, `s = t − breaks[k]` on piece k.
//!
//! Joints may have different knots (the paper's unconstrained path gives each joint its own
//! intervals), but all start at 0 and end at the same duration.

use crate::budget;
use crate::error::{Error, Location, Result};
use crate::numeric::quadratic_roots;
use crate::units::AngleUnit;
use serde::{Deserialize, Serialize};

/// Relative tolerance for joint end times to count as one duration.
const END_RTOL: f64 = 1e-9;

/// Piecewise cubic of one joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Piecewise {
    breaks: Vec<f64>,
    /// Ascending powers of the local time `s`: `[c0, c1, c2, c3]` per piece.
    coeffs: Vec<[f64; 4]>,
}

/// Value range of one derivative on one piece, found in closed form (roots of the next derivative).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// Largest |value| on the piece.
    pub max_abs: f64,
    /// Signed value at that point.
    pub value: f64,
    /// Absolute time of that point.
    pub time: f64,
    /// Smallest value on the piece.
    pub min: f64,
    /// Largest value on the piece.
    pub max: f64,
    /// Absolute time of the smallest value.
    pub t_min: f64,
    /// Absolute time of the largest value.
    pub t_max: f64,
}

/// Evaluate the `order`-th derivative (0..=3) of `c0 + c1 s + c2 s² + c3 s³` at `s` (Horner).
#[inline]
pub fn poly_eval(c: &[f64; 4], s: f64, order: usize) -> f64 {
    match order {
        0 => c[0] + s * (c[1] + s * (c[2] + s * c[3])),
        1 => c[1] + s * (2.0 * c[2] + s * 3.0 * c[3]),
        2 => 2.0 * c[2] + 6.0 * c[3] * s,
        3 => 6.0 * c[3],
        _ => 0.0,
    }
}

impl Piecewise {
    /// Build from `k+1` strictly increasing breaks and `k` coefficient rows.
    pub fn new(breaks: Vec<f64>, coeffs: Vec<[f64; 4]>) -> Result<Self> {
        let at = || Location::field("breaks");
        if coeffs.is_empty() || breaks.len() != coeffs.len() + 1 {
            return Err(Error::task(
                at(),
                format!(
                    "need k+1 breaks for k ≥ 1 pieces, got {} breaks and {} pieces",
                    breaks.len(),
                    coeffs.len()
                ),
            ));
        }
        for (k, w) in breaks.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite()) || w[1] <= w[0] {
                return Err(Error::task(
                    at().via_point(k),
                    format!(
                        "breaks must be finite and increasing: {} then {}",
                        w[0], w[1]
                    ),
                ));
            }
        }
        for (k, c) in coeffs.iter().enumerate() {
            if c.iter().any(|x| !x.is_finite()) {
                return Err(Error::task(
                    Location::field("coeffs").via_point(k),
                    "coefficients must be finite",
                ));
            }
        }
        Ok(Piecewise { breaks, coeffs })
    }

    /// Break times, one more than the pieces.
    pub fn breaks(&self) -> &[f64] {
        &self.breaks
    }
    /// Coefficients `[c0, c1, c2, c3]` of each piece, in the local time `s = t − break`.
    pub fn coeffs(&self) -> &[[f64; 4]] {
        &self.coeffs
    }
    /// Number of cubic pieces.
    pub fn n_pieces(&self) -> usize {
        self.coeffs.len()
    }
    /// First break (time).
    pub fn start(&self) -> f64 {
        self.breaks[0]
    }
    /// Last break (time).
    pub fn end(&self) -> f64 {
        self.breaks[self.breaks.len() - 1]
    }

    /// Index of the piece holding `t` (the last piece holds its end; times beyond clamp).
    #[inline]
    pub fn piece_index(&self, t: f64) -> usize {
        let k = self.breaks.partition_point(|&b| b <= t);
        k.saturating_sub(1).min(self.coeffs.len() - 1)
    }

    /// [`Piecewise::piece_index`] found by stepping forward from piece `from` (a cursor for
    /// increasing sample times): the same index, cheaper when `t` lies in or just after piece
    /// `from`. Falls back to the binary search when `t` is before piece `from`.
    #[inline]
    pub fn piece_index_from(&self, t: f64, from: usize) -> usize {
        let last = self.coeffs.len() - 1;
        let mut k = from.min(last);
        if k > 0 && !(self.breaks[k] <= t) {
            return self.piece_index(t);
        }
        while k < last && self.breaks[k + 1] <= t {
            k += 1;
        }
        k
    }

    /// The piece holding `t`: with `cursor` (the piece of an earlier, smaller instant) by
    /// [`Piecewise::piece_index_from`], and the cursor moves to it; else by binary search.
    #[inline]
    pub fn piece_at(&self, t: f64, cursor: Option<&mut usize>) -> usize {
        match cursor {
            Some(c) => {
                *c = self.piece_index_from(t, *c);
                *c
            }
            None => self.piece_index(t),
        }
    }

    /// The `order`-th derivative at `t`.
    #[inline]
    pub fn eval(&self, t: f64, order: usize) -> f64 {
        let k = self.piece_index(t);
        poly_eval(&self.coeffs[k], t - self.breaks[k], order)
    }

    /// Value range of the `order`-th derivative on piece `k`, exactly: the extrema of a polynomial
    /// of degree ≤ 3 − order lie at the piece ends or at the real roots of its derivative.
    pub fn extremum(&self, k: usize, order: usize) -> Extremum {
        let (t0, h) = (self.breaks[k], self.breaks[k + 1] - self.breaks[k]);
        let c = &self.coeffs[k];
        let mut cands = [0.0, h, f64::NAN, f64::NAN];
        if order == 0 {
            // roots of q'(s) = c1 + 2 c2 s + 3 c3 s²
            let [r1, r2] = quadratic_roots(3.0 * c[3], 2.0 * c[2], c[1]);
            cands[2] = r1;
            cands[3] = r2;
        } else if order == 1 && c[3] != 0.0 {
            // q''(s) = 2 c2 + 6 c3 s = 0
            cands[2] = -c[2] / (3.0 * c[3]);
        }
        let mut e = Extremum {
            max_abs: -1.0,
            value: 0.0,
            time: t0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            t_min: t0,
            t_max: t0,
        };
        for &s in cands.iter() {
            if !(s.is_finite() && (0.0..=h).contains(&s)) {
                continue;
            }
            let v = poly_eval(c, s, order);
            if v.abs() > e.max_abs {
                e.max_abs = v.abs();
                e.value = v;
                e.time = t0 + s;
            }
            if v < e.min {
                e.min = v;
                e.t_min = t0 + s;
            }
            if v > e.max {
                e.max = v;
                e.t_max = t0 + s;
            }
        }
        e
    }

    /// The same motion played `k` times slower (`t → k t`, k > 0): breaks times k, the
    /// coefficient of `s^m` divided by `k^m`, so velocity is divided by k, acceleration by k²,
    /// jerk by k³. The last break is set to `end` (the caller's exact `k · duration`).
    ///
    /// A piece a few rounding units long can collapse to zero length when its breaks are
    /// multiplied by k: it is dropped (the next piece starts where it started, to rounding).
    pub fn time_scaled(&self, k: f64, end: f64) -> Result<Piecewise> {
        let n = self.coeffs.len();
        let mut breaks = vec![0.0];
        let mut coeffs = Vec::with_capacity(n);
        for (i, c) in self.coeffs.iter().enumerate() {
            let to = if i + 1 == n {
                end
            } else {
                self.breaks[i + 1] * k
            };
            let from = *breaks.last().unwrap_or(&0.0);
            if to > from || (i + 1 == n && coeffs.is_empty()) {
                breaks.push(to);
                coeffs.push([c[0], c[1] / k, c[2] / (k * k), c[3] / (k * k * k)]);
            } else if i + 1 == n {
                // the last piece collapsed: the previous one ends at `end` instead
                if let Some(last) = breaks.last_mut() {
                    *last = end;
                }
            }
        }
        breaks[0] = self.breaks[0] * k;
        Piecewise::new(breaks, coeffs)
    }

    /// Scale the angle values (all coefficients) by `k`.
    pub fn scaled(&self, k: f64) -> Piecewise {
        Piecewise {
            breaks: self.breaks.clone(),
            coeffs: self.coeffs.iter().map(|c| c.map(|x| x * k)).collect(),
        }
    }
}

/// Relative gap below a trajectory's duration that [`Trajectory::stretched`] accepts as rounding.
pub const PIN_RTOL: f64 = 1e-12;

/// A planned joint trajectory: one [`Piecewise`] per joint, the instants each joint passes each via
/// point, and the unit its angles are in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    angle_unit: AngleUnit,
    duration: f64,
    joints: Vec<Piecewise>,
    /// `via_times[i][j]`: when joint j passes via point i; empty when unknown.
    via_times: Vec<Vec<f64>>,
    /// The control cycle (seconds) the plan was made for, when it was: the duration is a
    /// multiple of it, and exports sample on its grid by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cycle: Option<f64>,
}

impl Trajectory {
    /// Build and check: every joint starts at 0 and all end together; `via_times` (if not empty)
    /// has one row of N times per via point, each inside [0, duration].
    pub fn new(
        joints: Vec<Piecewise>,
        via_times: Vec<Vec<f64>>,
        angle_unit: AngleUnit,
    ) -> Result<Self> {
        if joints.is_empty() {
            return Err(Error::task(
                Location::field("pieces"),
                "a trajectory needs at least one joint",
            ));
        }
        let duration = joints
            .iter()
            .map(|p| p.end())
            .fold(f64::NEG_INFINITY, f64::max);
        for (j, p) in joints.iter().enumerate() {
            if p.start() != 0.0 {
                return Err(Error::task(
                    Location::field("breaks").joint(j),
                    format!("must start at t = 0, got {}", p.start()),
                ));
            }
            if (p.end() - duration).abs() > END_RTOL * duration.max(1.0) {
                return Err(Error::task(
                    Location::field("breaks").joint(j),
                    format!("ends at {} but another joint ends at {duration}", p.end()),
                ));
            }
        }
        let n_joints = joints.len();
        for (i, row) in via_times.iter().enumerate() {
            if row.len() != n_joints {
                return Err(Error::task(
                    Location::field("via_times").via_point(i),
                    format!("needs {n_joints} times, got {}", row.len()),
                ));
            }
            for (j, &t) in row.iter().enumerate() {
                if !(t.is_finite() && t >= 0.0 && t <= duration * (1.0 + END_RTOL)) {
                    return Err(Error::task(
                        Location::field("via_times").via_point(i).joint(j),
                        format!("{t} is outside [0, {duration}]"),
                    ));
                }
            }
        }
        Ok(Trajectory {
            angle_unit,
            duration,
            joints,
            via_times,
            cycle: None,
        })
    }

    /// The same trajectory recording the control cycle it was planned for (`None`: none).
    pub fn with_cycle(mut self, cycle: Option<f64>) -> Result<Trajectory> {
        if let Some(dt) = cycle {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(Error::task(
                    Location::field("cycle"),
                    format!("must be a finite time > 0 seconds, got {dt}"),
                ));
            }
        }
        self.cycle = cycle;
        Ok(self)
    }

    /// The control cycle the plan was made for, if any.
    pub fn cycle(&self) -> Option<f64> {
        self.cycle
    }

    /// The same motion played slower so that it lasts exactly `duration` (≥ its own; uniform
    /// time scaling `t → k t`, `k = duration / self.duration()`): velocities are divided by k,
    /// accelerations by k², jerks by k³, via instants multiplied by k. Exact for the limits
    /// (they can only be met better) and for zero boundary velocities and accelerations, which
    /// stay zero; a nonzero one is divided too (the caller decides whether that is allowed).
    ///
    /// A `duration` within [`PIN_RTOL`] below the trajectory's own is a rounding difference (a
    /// sum of segment durations against their total): the end is then only pinned to it.
    pub fn stretched(&self, duration: f64) -> Result<Trajectory> {
        if !(duration.is_finite() && duration >= self.duration * (1.0 - PIN_RTOL)) {
            return Err(Error::task(
                Location::field("duration"),
                format!(
                    "a stretch needs a finite duration ≥ the trajectory's {} s, got {duration}",
                    self.duration
                ),
            ));
        }
        let k = duration / self.duration;
        let joints = self
            .joints
            .iter()
            .map(|p| p.time_scaled(k, duration))
            .collect::<Result<Vec<_>>>()?;
        let via_times = self
            .via_times
            .iter()
            .map(|row| row.iter().map(|t| (t * k).min(duration)).collect())
            .collect();
        Trajectory::new(joints, via_times, self.angle_unit)?.with_cycle(self.cycle)
    }

    /// Total time T (seconds).
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Number of joints N.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }
    /// The unit of the joint values and their derivatives.
    pub fn angle_unit(&self) -> AngleUnit {
        self.angle_unit
    }
    /// Every joint's piecewise cubic.
    pub fn joints(&self) -> &[Piecewise] {
        &self.joints
    }
    /// Joint `j`'s piecewise cubic (panics when `j` ≥ N).
    pub fn joint(&self, j: usize) -> &Piecewise {
        &self.joints[j]
    }
    /// `via_times()[i][j]`: when joint j passes via point i (seconds).
    pub fn via_times(&self) -> &[Vec<f64>] {
        &self.via_times
    }

    /// Check that `t` lies in [0, duration].
    pub fn check_time(&self, t: f64) -> Result<()> {
        if !(t >= 0.0 && t <= self.duration) {
            return Err(Error::task(
                Location::field("t"),
                format!("time {t} is outside [0, {}]", self.duration),
            ));
        }
        Ok(())
    }

    /// The `order`-th derivative (0..=3) of every joint at `t`.
    pub fn eval(&self, t: f64, order: usize) -> Result<Vec<f64>> {
        self.check_time(t)?;
        check_order(order)?;
        Ok(self.joints.iter().map(|p| p.eval(t, order)).collect())
    }

    /// Row-major (k × N) values of the `order`-th derivative at many times. Sorted times are walked
    /// piece by piece; unsorted ones fall back to a binary search each.
    pub fn eval_many(&self, ts: &[f64], order: usize) -> Result<Vec<f64>> {
        check_order(order)?;
        let n = self.joints.len();
        budget::check(
            Location::field("t"),
            || format!("evaluating {} times × {n} joints", ts.len()),
            ts.len() as f64 * n as f64 * budget::F64_BYTES,
        )?;
        if let Some(&t) = ts.iter().find(|&&t| !(t >= 0.0 && t <= self.duration)) {
            self.check_time(t)?;
        }
        let mut out = vec![0.0; ts.len() * n];
        let sorted = ts.windows(2).all(|w| w[0] <= w[1]);
        if sorted {
            // one cursor per joint walks its breaks once; rows are written contiguously
            let mut cursor = vec![0usize; n];
            for (row, &t) in out.chunks_exact_mut(n).zip(ts) {
                for ((slot, p), k) in row.iter_mut().zip(&self.joints).zip(cursor.iter_mut()) {
                    let last = p.coeffs.len() - 1;
                    while *k < last && p.breaks[*k + 1] <= t {
                        *k += 1;
                    }
                    *slot = poly_eval(&p.coeffs[*k], t - p.breaks[*k], order);
                }
            }
        } else {
            for (row, &t) in out.chunks_exact_mut(n).zip(ts) {
                for (slot, p) in row.iter_mut().zip(&self.joints) {
                    *slot = p.eval(t, order);
                }
            }
        }
        Ok(out)
    }

    /// The number of steps of a sample at `rate` Hz (`field` names the rate), each time bringing
    /// `values_per_time` floats, checked against the memory budget before anything is allocated.
    fn sample_count(&self, rate: f64, field: &str, values_per_time: usize) -> Result<usize> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::task(
                Location::field(field),
                format!("must be a finite rate > 0 Hz, got {rate}"),
            ));
        }
        let steps = (self.duration * rate).floor();
        budget::check(
            Location::field(field),
            || {
                format!(
                    "{rate} Hz over {} s ({:.3e} samples of {} joints)",
                    self.duration,
                    steps + 1.0,
                    self.joints.len()
                )
            },
            (steps + 1.0) * values_per_time as f64 * budget::F64_BYTES,
        )?;
        Ok(steps as usize)
    }

    /// Sample times at `rate` Hz from 0, with the end time always included.
    pub fn sample_times(&self, rate: f64) -> Result<Vec<f64>> {
        // the times serve a sample of position, velocity, acceleration and jerk of every joint
        let values_per_time = 1 + 4 * self.joints.len();
        let steps = self.sample_count(rate, "rate", values_per_time)?;
        let mut ts: Vec<f64> = (0..=steps)
            .map(|k| k as f64 / rate)
            .filter(|&t| t <= self.duration)
            .collect();
        if ts.last().is_none_or(|&t| t < self.duration) {
            ts.push(self.duration);
        }
        Ok(ts)
    }

    /// The control-cycle grid `i · cycle`, `i = 0 ..= round(duration / cycle)`, its last point the
    /// duration itself (a plan made on a cycle lasts a multiple of it, so only rounding moves it):
    /// the times exports sample at when no rate is given. An [`Error::Task`] on `rate` when the
    /// trajectory was not planned on a cycle (a rate is then needed).
    pub fn cycle_times(&self) -> Result<Vec<f64>> {
        let Some(dt) = self.cycle else {
            return Err(Error::task(
                Location::field("rate"),
                "needed (the trajectory was not planned on a control cycle)",
            ));
        };
        // as a sample at 1 / cycle Hz: the same memory budget before allocating
        self.sample_count(1.0 / dt, "cycle", 1 + 4 * self.joints.len())?;
        let steps = ((self.duration / dt).round() as usize).max(1);
        let mut ts: Vec<f64> = (0..=steps).map(|i| i as f64 * dt).collect();
        if let Some(last) = ts.last_mut() {
            *last = self.duration;
        }
        Ok(ts)
    }

    /// [`Trajectory::sample_times`] at `rate` Hz plus every break of every joint, sorted, without
    /// repeats, within [0, duration]: the instants a torque check evaluates (a peak of τ often
    /// sits at a break, where θ̈ may jump).
    pub fn check_times(&self, rate: f64) -> Result<Vec<f64>> {
        // each check time carries a state (3 values per joint) and a torque (1 per joint)
        self.sample_count(rate, "torque_rate", 1 + 4 * self.joints.len())?;
        let mut times = self.sample_times(rate)?;
        for p in &self.joints {
            times.extend_from_slice(p.breaks());
        }
        times.sort_by(f64::total_cmp);
        times.dedup();
        let d = self.duration;
        times.retain(|&t| (0.0..=d).contains(&t));
        Ok(times)
    }

    /// The same motion with angles in `unit`.
    pub fn to_unit(&self, unit: AngleUnit) -> Trajectory {
        if unit == self.angle_unit {
            return self.clone();
        }
        let k = self.angle_unit.to_rad() / unit.to_rad();
        Trajectory {
            angle_unit: unit,
            duration: self.duration,
            joints: self.joints.iter().map(|p| p.scaled(k)).collect(),
            via_times: self.via_times.clone(),
            cycle: self.cycle,
        }
    }

    /// Lossless JSON (shortest round-trip decimal for every float).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Read [`Trajectory::to_json`] output back, re-checking every invariant.
    pub fn from_json(text: &str) -> Result<Trajectory> {
        let raw: Trajectory = serde_json::from_str(text)
            .map_err(|e| Error::task(Location::field("trajectory JSON"), e.to_string()))?;
        let joints = raw
            .joints
            .into_iter()
            .map(|p| Piecewise::new(p.breaks, p.coeffs))
            .collect::<Result<Vec<_>>>()?;
        Trajectory::new(joints, raw.via_times, raw.angle_unit)?.with_cycle(raw.cycle)
    }
}

fn check_order(order: usize) -> Result<()> {
    if order > 3 {
        return Err(Error::task(
            Location::field("order"),
            format!("must be 0, 1, 2 or 3, got {order}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forward_cursor_finds_the_binary_search_piece() {
        let breaks = vec![0.0, 0.25, 0.25 + 1e-12, 0.7, 1.3, 2.0];
        let coeffs = vec![[0.0; 4]; breaks.len() - 1];
        let p = Piecewise::new(breaks.clone(), coeffs).unwrap();
        // increasing times through every break (exactly on it, and a hair either side), beyond
        // both ends, and a cursor carried along as in the torque scans
        let mut ts: Vec<f64> = (0..=2200).map(|i| i as f64 * 1e-3 - 0.1).collect();
        for &b in &breaks {
            ts.extend([b, b - 1e-15, b + 1e-15]);
        }
        ts.sort_by(f64::total_cmp);
        let mut c = 0;
        for &t in &ts {
            c = p.piece_index_from(t, c);
            assert_eq!(c, p.piece_index(t), "t = {t}");
        }
        // any hint, any time (a hint past the answer falls back to the search)
        for &t in ts
            .iter()
            .chain(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY])
        {
            for from in 0..breaks.len() + 2 {
                assert_eq!(
                    p.piece_index_from(t, from),
                    p.piece_index(t),
                    "t = {t}, {from}"
                );
            }
        }
    }

    fn sample() -> Trajectory {
        let a = Piecewise::new(
            vec![0.0, 1.0, 3.0],
            vec![[0.0, 1.0, -0.5, 0.1], [0.6, 0.3, 0.2, -0.05]],
        )
        .unwrap();
        let b = Piecewise::new(vec![0.0, 3.0], vec![[1.0, 0.0, 0.0, 0.01]]).unwrap();
        Trajectory::new(
            vec![a, b],
            vec![vec![0.0, 0.0], vec![3.0, 3.0]],
            AngleUnit::Rad,
        )
        .unwrap()
    }

    #[test]
    fn extrema_match_dense_sampling() {
        let t = sample();
        for p in t.joints() {
            for k in 0..p.n_pieces() {
                for order in 0..4 {
                    let e = p.extremum(k, order);
                    let (t0, t1) = (p.breaks()[k], p.breaks()[k + 1]);
                    let mut dense = 0.0f64;
                    for i in 0..=10_000 {
                        let tt = t0 + (t1 - t0) * i as f64 / 10_000.0;
                        let c = &p.coeffs()[k];
                        dense = dense.max(poly_eval(c, tt - t0, order).abs());
                    }
                    assert!(
                        e.max_abs >= dense - 1e-12,
                        "exact extremum below a sampled value"
                    );
                    assert!(
                        e.max_abs - dense < 1e-6,
                        "exact extremum not attained: {} vs {}",
                        e.max_abs,
                        dense
                    );
                }
            }
        }
    }

    #[test]
    fn eval_many_sorted_equals_unsorted() {
        let t = sample();
        let ts: Vec<f64> = (0..100).map(|i| 3.0 * i as f64 / 99.0).collect();
        let mut rev = ts.clone();
        rev.reverse();
        let a = t.eval_many(&ts, 1).unwrap();
        let b = t.eval_many(&rev, 1).unwrap();
        for r in 0..ts.len() {
            for j in 0..2 {
                assert_eq!(a[r * 2 + j], b[(ts.len() - 1 - r) * 2 + j]);
            }
        }
        assert!(t.eval(3.0001, 0).is_err());
        assert!(t.eval(-1e-12, 0).is_err());
        assert!(t.eval(1.0, 4).is_err());
    }

    #[test]
    fn json_round_trip_is_exact() {
        let t = sample().to_unit(AngleUnit::Deg);
        let back = Trajectory::from_json(&t.to_json()).unwrap();
        assert_eq!(t, back);
    }

    #[test]
    fn rejects_mismatched_ends() {
        let a = Piecewise::new(vec![0.0, 1.0], vec![[0.0; 4]]).unwrap();
        let b = Piecewise::new(vec![0.0, 2.0], vec![[0.0; 4]]).unwrap();
        assert!(Trajectory::new(vec![a, b], vec![], AngleUnit::Rad).is_err());
        assert!(Piecewise::new(vec![0.0, 0.0], vec![[0.0; 4]]).is_err());
    }

    #[test]
    fn the_cycle_grid_ends_on_the_duration_and_needs_a_cycle() {
        // 0.3 s on a 0.1 s cycle: 0.1 · 3 is 0.30000000000000004, the grid ends on 0.3 itself
        let p = Piecewise::new(vec![0.0, 0.3], vec![[0.0, 1.0, 0.0, 0.0]]).unwrap();
        let t = Trajectory::new(vec![p], Vec::new(), AngleUnit::Rad).unwrap();
        assert_eq!(
            t.cycle_times().unwrap_err().location().field,
            "rate",
            "no cycle: a rate is needed"
        );
        let t = t.with_cycle(Some(0.1)).unwrap();
        let grid = t.cycle_times().unwrap();
        assert_eq!(grid.len(), 4);
        assert_eq!(grid[0], 0.0);
        assert_eq!(grid[1], 0.1);
        assert_eq!(*grid.last().unwrap(), 0.3);
    }
}
