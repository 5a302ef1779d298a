//! §III.2 (eqs. 14–28): time scaling of one two-cubic segment.

/// One cubic of a segment: its duration h and its local power-basis coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicPiece {
    pub h: f64,
    pub c: [f64; 4],
}

impl CubicPiece {
    /// The `order`-th derivative at local time `s`.
    pub fn eval(&self, s: f64, order: usize) -> f64 {
        crate::trajectory::poly_eval(&self.c, s, order)
    }

    /// Largest |velocity| on [0, h] and where it is (exact: the ends and the vertex of the
    /// velocity parabola). Ties go to the earliest candidate.
    pub fn speed_peak(&self) -> (f64, f64) {
        let mut best = (self.eval(0.0, 1).abs(), 0.0);
        let mut consider = |s: f64| {
            let v = self.eval(s, 1).abs();
            if v > best.0 {
                best = (v, s);
            }
        };
        if self.c[3] != 0.0 {
            let s = -self.c[2] / (3.0 * self.c[3]);
            if s > 0.0 && s < self.h {
                consider(s);
            }
        }
        consider(self.h);
        best
    }

    /// The same motion over [s0, s1] re-based to start at 0 (Taylor shift; c3 unchanged).
    pub fn sub_piece(&self, s0: f64, s1: f64) -> CubicPiece {
        CubicPiece {
            h: s1 - s0,
            c: [
                self.eval(s0, 0),
                self.eval(s0, 1),
                0.5 * self.eval(s0, 2),
                self.c[3],
            ],
        }
    }

    /// Eqs. 18–27: the duration times K, so velocity ÷ K, acceleration ÷ K², jerk ÷ K³. In the
    /// local power basis that is c_k ÷ K^k (the position values at the knots are unchanged).
    pub fn time_scaled(&self, k: f64) -> CubicPiece {
        CubicPiece {
            h: self.h * k,
            c: [
                self.c[0],
                self.c[1] / k,
                self.c[2] / (k * k),
                self.c[3] / (k * k * k),
            ],
        }
    }
}

/// The three ratios of eqs. 14–16 for one two-cubic segment, against the joint's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitRatios {
    /// Eq. 14: max over both cubics of |θ̇(t)| / θ̇limit.
    pub k1: f64,
    /// Eq. 15: max of |θ̈| at the three knots / θ̈limit (θ̈ is linear on a cubic, so this is its max).
    pub k2: f64,
    /// Eq. 16: max of |jerk| (constant on each cubic) / jerk limit.
    pub k3: f64,
}

impl LimitRatios {
    /// The scaling factor K of eq. 17: max(K1, √K2, ∛K3).
    pub fn scaling_factor(&self) -> f64 {
        self.k1.max(self.k2.sqrt()).max(self.k3.cbrt())
    }
}

/// Eqs. 14–16 for the two cubics of a segment. The paper writes the ratios without absolute
/// values; a limit bounds |·| (eqs. 5–7), so we take magnitudes.
pub fn limit_ratios(
    cubics: &[CubicPiece],
    velocity: f64,
    acceleration: f64,
    jerk: f64,
) -> LimitRatios {
    let mut r = LimitRatios {
        k1: 0.0,
        k2: 0.0,
        k3: 0.0,
    };
    for p in cubics {
        r.k1 = r.k1.max(p.speed_peak().0 / velocity);
        r.k2 =
            r.k2.max(p.eval(0.0, 2).abs() / acceleration)
                .max(p.eval(p.h, 2).abs() / acceleration);
        r.k3 = r.k3.max(p.eval(0.0, 3).abs() / jerk);
    }
    r
}

/// Eqs. 17–27: scale both cubics of a segment by their common K. Returns the scaled cubics and K.
/// K < 1 pulls the segment up to its binding limit, K > 1 pulls it down to it; afterwards
/// max(K1, √K2, ∛K3) = 1 exactly (up to rounding). A segment that does not move at all (K = 0)
/// keeps its position and gets zero durations: it needs no time.
pub fn scale_segment(
    cubics: [CubicPiece; 2],
    velocity: f64,
    acceleration: f64,
    jerk: f64,
) -> ([CubicPiece; 2], f64) {
    let k = limit_ratios(&cubics, velocity, acceleration, jerk).scaling_factor();
    if !(k > 0.0 && k.is_finite()) {
        let still = |p: &CubicPiece| CubicPiece {
            h: 0.0,
            c: [p.c[0], 0.0, 0.0, 0.0],
        };
        return ([still(&cubics[0]), still(&cubics[1])], 0.0);
    }
    ([cubics[0].time_scaled(k), cubics[1].time_scaled(k)], k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// After scaling the segment sits exactly at its binding limit, its knot positions are
        /// unchanged, and the scaled motion is the original one in stretched time (a brute-force
        /// check of eqs. 18–27 at sample points).
        #[test]
        fn scaling_lands_on_the_binding_limit(
            c in prop::collection::vec(-2.0f64..2.0, 8),
            h in prop::collection::vec(0.1f64..3.0, 2),
            lim in prop::collection::vec(0.1f64..2.0, 3),
        ) {
            let a = CubicPiece { h: h[0], c: [c[0], c[1], c[2], c[3]] };
            let b = CubicPiece { h: h[1], c: [a.eval(h[0], 0), c[5], c[6], c[7]] };
            let (s, k) = scale_segment([a, b], lim[0], lim[1], lim[2]);
            prop_assume!(k > 1e-6);
            let after = limit_ratios(&s, lim[0], lim[1], lim[2]).scaling_factor();
            prop_assert!((after - 1.0).abs() < 1e-12, "binding factor after scaling {after}");
            for (orig, sc) in [a, b].iter().zip(&s) {
                prop_assert!((sc.h - k * orig.h).abs() < 1e-12 * sc.h.max(1.0));
                for i in 0..=10 {
                    let u = i as f64 / 10.0;
                    prop_assert!((sc.eval(u * sc.h, 0) - orig.eval(u * orig.h, 0)).abs() < 1e-9);
                    prop_assert!((sc.eval(u * sc.h, 1) * k - orig.eval(u * orig.h, 1)).abs() < 1e-9);
                }
            }
        }

        /// The exact speed peak is never below a dense sample.
        #[test]
        fn speed_peak_is_the_max(c in prop::collection::vec(-2.0f64..2.0, 4), h in 0.1f64..3.0) {
            let p = CubicPiece { h, c: [c[0], c[1], c[2], c[3]] };
            let (vmax, s) = p.speed_peak();
            prop_assert!((p.eval(s, 1).abs() - vmax).abs() < 1e-12);
            for i in 0..=1000 {
                prop_assert!(p.eval(h * i as f64 / 1000.0, 1).abs() <= vmax + 1e-12);
            }
        }
    }
}
