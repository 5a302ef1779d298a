//! The quadratic relation of Appendix B: with the velocity linear over an interval (B.1), the end
//! positions and velocities fix its length, h* = 2(θ_{i+1} − θ_i)/(θ̇_i + θ̇_{i+1}) (B.8, eq. 32).

use crate::error::{Error, Location, Result};

/// The interval h* of eq. 32 / B.8 that lets a quadratic join (θ_0, θ̇_0) to (θ_1, θ̇_1).
///
/// Guarded: a zero sum of velocities, or a sign of the sum opposite to the displacement, leaves no
/// positive interval; that is an [`Error::Infeasible`] (field `quadratic`), never ±inf or NaN.
/// A zero displacement with a zero velocity sum is also refused (every h fits, none is implied).
pub fn quadratic_interval(p0: f64, p1: f64, v0: f64, v1: f64) -> Result<f64> {
    let sum = v0 + v1;
    let dp = p1 - p0;
    let h = 2.0 * dp / sum;
    if sum == 0.0 || !(h.is_finite() && h > 0.0) {
        return Err(Error::infeasible(
            Location::field("quadratic"),
            format!(
                "no positive interval joins θ = {p0} (θ̇ = {v0}) to θ = {p1} (θ̇ = {v1}) with a \
                 quadratic: eq. 32 gives 2·{dp}/{sum}"
            ),
        ));
    }
    Ok(h)
}

/// The quadratic of B.1 on [0, h] starting at θ_0 with velocity linear from θ̇_0 to θ̇_1, in the
/// local power basis. It ends at θ_1 only when h is the h* of [`quadratic_interval`].
pub fn quadratic_piece(h: f64, p0: f64, v0: f64, v1: f64) -> [f64; 4] {
    [p0, v0, (v1 - v0) / (2.0 * h), 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::poly_eval;
    use proptest::prelude::*;

    proptest! {
        /// With h = h*, the quadratic of B.1 reaches the end position and velocity (B.8).
        #[test]
        fn h_star_joins_the_ends(p0 in -3.0f64..3.0, dp in -3.0f64..3.0, v0 in -2.0f64..2.0, v1 in -2.0f64..2.0) {
            match quadratic_interval(p0, p0 + dp, v0, v1) {
                Ok(h) => {
                    prop_assert!(h > 0.0 && h.is_finite());
                    let c = quadratic_piece(h, p0, v0, v1);
                    prop_assert!((poly_eval(&c, h, 0) - (p0 + dp)).abs() < 1e-9 * (1.0 + h));
                    prop_assert!((poly_eval(&c, h, 1) - v1).abs() < 1e-9);
                }
                Err(e) => {
                    // refused exactly when no positive finite interval exists
                    let infeasible = matches!(e, Error::Infeasible { .. });
                    prop_assert!(infeasible);
                    prop_assert!(dp * (v0 + v1) <= 0.0 || !(2.0 * dp / (v0 + v1)).is_finite());
                }
            }
        }
    }

    #[test]
    fn guards() {
        assert!(quadratic_interval(0.0, 1.0, 1.0, -1.0).is_err());
        assert!(quadratic_interval(0.0, 1.0, -1.0, -0.5).is_err());
        assert!(quadratic_interval(0.0, 0.0, 0.0, 0.0).is_err());
        assert!(quadratic_interval(0.0, 0.0, 1.0, 1.0).is_err());
        assert_eq!(quadratic_interval(0.0, 2.0, 1.0, 1.0).unwrap(), 2.0);
    }
}
