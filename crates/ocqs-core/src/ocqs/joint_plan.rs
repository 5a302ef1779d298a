//! The per-joint plan the stages hand to each other: a chain of two-cubic segment windows
//! (§III.2–III.3) joined by quadratics (§III.4–III.5). The §III.7 torque stage scales single
//! segments or quadratics of it and re-fits the neighbours (eqs. 58–63) through the methods here.

use super::compensation::h_quad;
use super::contraction::TwoCubicSegment;

/// One quadratic between windows k and k+1: its interval h_quad (eq. 29, then lengthened by §III.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadratic {
    /// The current interval.
    pub h_quad: f64,
    /// The full-acceleration interval of eq. 29 it started from.
    pub h_eq29: f64,
}

/// Where an instant of a joint's plan lies (§III.7: "a violation in the torque value of a joint can
/// occur either at a cubic or at a quadratic segment").
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Place {
    /// Window k of two-cubic segment k (§III.7.1).
    Segment(usize),
    /// Quadratic i, between windows i and i + 1 (§III.7.2).
    Quadratic(usize),
}

/// The plan of one joint: n windows and the n − 1 quadratics between them.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPlan {
    /// 0-based joint index.
    pub joint: usize,
    /// θ̈limit_j (eq. 6): the quadratics' acceleration of eq. 29.
    pub acceleration_limit: f64,
    pub segments: Vec<TwoCubicSegment>,
    pub quads: Vec<Quadratic>,
}

impl JointPlan {
    /// Join the windows with eq. 29 quadratics.
    pub fn new(joint: usize, acceleration_limit: f64, segments: Vec<TwoCubicSegment>) -> JointPlan {
        let quads = segments
            .windows(2)
            .map(|w| {
                let h = h_quad(w[0].end_velocity, w[1].start_velocity, acceleration_limit);
                Quadratic {
                    h_quad: h,
                    h_eq29: h,
                }
            })
            .collect();
        JointPlan {
            joint,
            acceleration_limit,
            segments,
            quads,
        }
    }

    /// The joint's travelling time: all windows plus all quadratics.
    pub fn total_time(&self) -> f64 {
        self.segments.iter().map(|s| s.duration()).sum::<f64>()
            + self.quads.iter().map(|q| q.h_quad).sum::<f64>()
    }

    /// Cubic intervals that vanished in the contraction, over all segments.
    pub fn vanished_intervals(&self) -> usize {
        self.segments.iter().map(|s| s.vanished).sum()
    }

    /// Duration of each original interval i (via point i to via point i+1) on this joint.
    pub fn interval_durations(&self) -> Vec<f64> {
        let n = self.segments.len();
        (0..n.saturating_sub(1))
            .map(|i| {
                let a = &self.segments[i];
                let b = &self.segments[i + 1];
                (a.duration() - a.via_time) + self.quads[i].h_quad + b.via_time
            })
            .collect()
    }

    /// Acceleration of quadratic `i` as it stands (eq. 59/61: Δv / h_quad); `None` when its
    /// interval is zero.
    pub fn quadratic_acceleration(&self, i: usize) -> Option<f64> {
        let q = self.quads[i];
        let dv = self.segments[i + 1].start_velocity - self.segments[i].end_velocity;
        if q.h_quad > 0.0 {
            Some(dv / q.h_quad)
        } else {
            None
        }
    }

    /// Eqs. 58–61: after a neighbouring window changed its end velocity, give quadratic `i` the
    /// interval that keeps its previous acceleration `old_acceleration` (eq. 59/61) with the new
    /// velocities. The paper's ratio is signed; we take its magnitude so an interval is never
    /// negative, and without a usable previous acceleration (zero interval, or zero Δv) we fall back
    /// to eq. 29.
    pub fn refit_quadratic(&mut self, i: usize, old_acceleration: Option<f64>) {
        let dv = self.segments[i + 1].start_velocity - self.segments[i].end_velocity;
        let h = match old_acceleration {
            Some(a) if a != 0.0 && a.is_finite() => (dv / a).abs(),
            _ => h_quad(
                self.segments[i].end_velocity,
                self.segments[i + 1].start_velocity,
                self.acceleration_limit,
            ),
        };
        self.quads[i].h_quad = h;
    }

    /// §III.7.1 (eqs. 18–27, 58–61): a torque violation in window `k`. Stretch the window by K*
    /// and re-fit the quadratics on both sides at their previous accelerations.
    pub fn scale_segment(&mut self, k: usize, k_star: f64) {
        let before = k.checked_sub(1).map(|i| self.quadratic_acceleration(i));
        let after = (k < self.quads.len()).then(|| self.quadratic_acceleration(k));
        self.segments[k] = self.segments[k].time_scaled(k_star);
        if let Some(a) = before {
            self.refit_quadratic(k - 1, a);
        }
        if let Some(a) = after {
            self.refit_quadratic(k, a);
        }
    }

    /// §III.7.2 (eqs. 62–63): a torque violation in quadratic `i`. The windows on both sides are
    /// stretched by K* (their own outer quadratics re-fitted as in §III.7.1) and the quadratic's
    /// acceleration drops by K*², which with the velocities ÷ K* makes its interval K*·h_quad.
    pub fn scale_quadratic(&mut self, i: usize, k_star: f64) {
        let h_old = self.quads[i].h_quad;
        self.scale_segment(i, k_star);
        self.scale_segment(i + 1, k_star);
        self.quads[i].h_quad = h_old * k_star;
    }
}
