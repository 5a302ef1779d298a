//! The filter line search of Wächter & Biegler (2006, "On the implementation of an
//! interior-point filter line-search algorithm", IPOPT), used when the interior point falls back
//! to a fixed barrier parameter (`ipm.rs`, monotone mode): a trial point is accepted when it
//! improves the constraint violation `θ` or the barrier objective `φ` enough against the
//! current point and every point remembered in the filter, with Armijo's condition on `φ` when
//! the step is mostly an objective step ("switching condition").

/// Filter margins `γ_θ`, `γ_φ`, switching exponents `s_θ`, `s_φ` and `δ`, Armijo's `η`
/// (the paper's values).
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const DELTA: f64 = 1.0;
const ETA: f64 = 1e-4;

/// The filter: pairs `(θ, φ)` no accepted point may be worse than in both.
#[derive(Clone, Debug)]
pub(super) struct Filter {
    entries: Vec<(f64, f64)>,
    /// violations above this are never accepted; below `theta_min` Armijo steps are allowed
    theta_max: f64,
    theta_min: f64,
}

impl Filter {
    /// A filter for a barrier problem starting at violation `theta0`.
    pub fn new(theta0: f64) -> Filter {
        Filter {
            entries: Vec::new(),
            theta_max: 1e4 * theta0.max(1.0),
            theta_min: 1e-4 * theta0.max(1.0),
        }
    }

    fn acceptable(&self, theta: f64, phi: f64) -> bool {
        self.entries.iter().all(|&(t, p)| theta < t || phi < p)
    }

    /// Judge the trial `(θ_t, φ_t)` of step length `alpha` from the current `(θ, φ)` with the
    /// barrier objective's directional derivative `gphi`; an accepted step that was not an
    /// Armijo step adds the current point (with margins) to the filter.
    pub fn accept(&mut self, cur: (f64, f64), gphi: f64, alpha: f64, trial: (f64, f64)) -> bool {
        let ((theta, phi), (tt, pt)) = (cur, trial);
        if !(tt.is_finite() && pt.is_finite()) || tt > self.theta_max || !self.acceptable(tt, pt) {
            return false;
        }
        let switching = gphi < 0.0 && alpha * (-gphi).powf(S_PHI) > DELTA * theta.powf(S_THETA);
        if switching && theta <= self.theta_min {
            return pt <= phi + ETA * alpha * gphi;
        }
        let ok = tt <= (1.0 - GAMMA_THETA) * theta || pt <= phi - GAMMA_PHI * theta;
        if ok {
            self.entries
                .push(((1.0 - GAMMA_THETA) * theta, phi - GAMMA_PHI * theta));
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_filter_rejects_what_is_worse_in_both_measures() {
        let mut f = Filter::new(1.0);
        // a step that halves the violation is accepted and remembered
        assert!(f.accept((1.0, 5.0), 1.0, 1.0, (0.5, 5.5)));
        // worse than the remembered point in both: rejected
        assert!(!f.accept((0.5, 5.5), 1.0, 1.0, (1.2, 6.0)));
        // better objective at a larger violation than remembered: still acceptable
        assert!(f.accept((0.5, 5.5), 1.0, 1.0, (0.49, 4.0)));
        // a huge violation is never accepted
        assert!(!f.accept((0.5, 5.5), 1.0, 1.0, (1e5, -1e9)));
        // nearly feasible and an objective step: Armijo decides
        let mut g = Filter::new(1.0);
        assert!(g.accept((1e-6, 1.0), -1.0, 1.0, (1e-6, 0.9)));
        assert!(!g.accept((1e-6, 1.0), -1.0, 1.0, (1e-6, 1.0)));
    }
}
