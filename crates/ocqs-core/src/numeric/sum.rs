//! A running sum that does not drift: Neumaier's compensated summation.
//!
//! The planners lay a joint's phases end to end on an absolute clock. Added naively, each phase
//! rounds the running time to the clock's ulp, and over thousands of phases at a large time the
//! roundings, biased by the phases' repeated lengths, add up to far more than an ulp — a break
//! or a via instant away from the exact sum of the durations before it, and a last break that
//! has to be pinned to the plan's duration, cutting or lengthening the last phase.

/// A running sum of terms kept to about one rounding of the exact sum, however many terms:
/// the naive sum plus the accumulated rounding errors of its additions.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct CompensatedSum {
    /// The naive running sum.
    sum: f64,
    /// The rounding errors of its additions, summed (far below one ulp of `sum` per term).
    comp: f64,
}

impl CompensatedSum {
    /// Add `x`; the rounding error of the naive addition goes to the compensation (exact:
    /// Fast2Sum with the larger magnitude first).
    pub(crate) fn add(&mut self, x: f64) {
        let t = self.sum + x;
        self.comp += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }

    /// `t` minus the sum, to about one rounding of the difference (not of the sum): how far an
    /// instant `t` near the sum lies from it.
    pub(crate) fn offset(&self, t: f64) -> f64 {
        (t - self.sum) - self.comp
    }

    /// The sum, rounded once. Equal to the naive sum while the accumulated error stays under
    /// half its ulp (a short sum is unchanged by the compensation).
    pub(crate) fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn many_small_terms_on_a_large_time_do_not_drift() {
        // 10⁵ phases of 0.1 s after 10⁵ s: the naive sum drifts by many ulps
        let (start, x, n) = (1e5, 0.1, 100_000);
        let mut naive = start;
        let mut s = CompensatedSum::default();
        s.add(start);
        for _ in 0..n {
            naive += x;
            s.add(x);
        }
        // the exact sum of the same doubles, in integers of 2⁻⁶⁰ s (both are multiples of it
        // well within an i128)
        let q = |v: f64| (v * 2f64.powi(60)) as i128;
        let exact = q(start) + n as i128 * q(x);
        let ulp = 2f64.powi(-35); // two ulps of the sum, 1.1·10⁵
        let err = |v: f64| ((q(v) - exact) as f64 / 2f64.powi(60)).abs();
        assert!(
            err(s.value()) <= ulp,
            "compensated error {}",
            err(s.value())
        );
        assert!(err(naive) > 100.0 * ulp, "naive error {}", err(naive));
    }

    #[test]
    fn offset_is_the_distance_to_the_exact_sum() {
        // 1 + 2⁻⁶⁰ is not a double: the sum keeps the tail in its compensation
        let mut s = CompensatedSum::default();
        s.add(1.0);
        s.add(2f64.powi(-60));
        assert_eq!(s.value(), 1.0);
        assert_eq!(s.offset(1.0), -(2f64.powi(-60)));
    }
}
