//! Whether a strict output that fails its check ([`super::check`]) fails by less than its
//! own trajectory can resolve in double precision (issue 17, limits and boundary speeds many
//! orders of magnitude apart).
//!
//! A cubic piece evaluates its position to about Horner's rounding of its terms (`8ε` times
//! their sum, the bound the verifier's continuity check allows), and its breaks are rounded to
//! a few ulps of their instant, which moves the position by the velocity times that. A joint
//! that a boundary speed of 10⁸ °/s carries 10¹⁰ ° away and back resolves its positions there
//! only to ~10⁻⁵ °: via values closer together than that cannot be told apart by any evaluation
//! of that joint's pieces. Such a failure is not an error of the planner's logic but of the
//! scale, and is said so (an `Infeasible` saying what the resolution is), where other failures
//! stay "internal".

use crate::trajectory::{poly_eval, Piecewise};
use crate::verify::{Quantity, Violation};

/// Multiple of `ε` in Horner's rounding bound of a cubic's value (as `verify::limits`).
const HORNER_EPS: f64 = 8.0;
/// Ulps of an instant a break may be rounded by (as the working limits' `TIME_ULPS` margin
/// allows for the pieces' breaks).
const BREAK_ULPS: f64 = 4.0;

/// The coarsest position resolution over joint `p`'s pieces (its unit): at each piece's ends,
/// Horner's rounding of its terms plus the distance its speed covers in [`BREAK_ULPS`] ulps of
/// the instant.
pub(crate) fn position_resolution(p: &Piecewise) -> f64 {
    (0..p.n_pieces())
        .map(|k| {
            let (b0, b1) = (p.breaks()[k], p.breaks()[k + 1]);
            let (c, h) = (&p.coeffs()[k], b1 - b0);
            let terms =
                c[0].abs() + (c[1] * h).abs() + (c[2] * h * h).abs() + (c[3] * h * h * h).abs();
            let speed = c[1].abs().max(poly_eval(c, h, 1).abs());
            HORNER_EPS * f64::EPSILON * terms + BREAK_ULPS * f64::EPSILON * b1.abs() * speed
        })
        .fold(0.0f64, f64::max)
}

/// The position error a violation stands for (the trajectory's unit): a via value missed or a
/// position jump at a break; `None` for the others (a limit exceeded, a velocity or
/// acceleration jump, a boundary value), which no position resolution explains.
fn position_miss(v: &Violation) -> Option<f64> {
    match (v.quantity, v.of, v.jump) {
        (_, Some(Quantity::Position), Some(jump)) => Some(jump.abs()),
        (Quantity::ViaPoint, None, None) => Some((v.value - v.limit).abs()),
        _ => None,
    }
}

/// When `v` (found on `joints`, in their unit `unit`) misses by no more than its joint's
/// position resolution: why, for the error message.
pub(crate) fn beyond_resolution(joints: &[Piecewise], v: &Violation, unit: &str) -> Option<String> {
    let miss = position_miss(v)?;
    let p = joints.get(v.joint)?;
    let res = position_resolution(p);
    (miss <= res).then(|| {
        format!(
            "not representable in double precision at this scale: joint {}'s motion resolves \
             its positions only to {res:.3e} {unit} (its pieces' terms and speeds), and the plan \
             misses by {miss:.3e} {unit}",
            v.joint
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A piece around 10¹⁰ at speed 10⁸ resolves positions to ~10⁻⁵; one near 0 at speed 1 to
    /// ~10⁻¹⁵ (the bound against hand-computed terms).
    #[test]
    fn resolution_follows_the_terms_and_the_speed() {
        let far = Piecewise::new(vec![0.0, 100.0], vec![[1e10, -1e8, 0.0, 0.0]]).unwrap();
        let expected = 8.0 * f64::EPSILON * (1e10 + 1e10) + 4.0 * f64::EPSILON * 100.0 * 1e8;
        assert!((position_resolution(&far) - expected).abs() <= 1e-12 * expected);
        let near = Piecewise::new(vec![0.0, 1.0], vec![[0.0, 1.0, 0.0, 0.0]]).unwrap();
        assert!(position_resolution(&near) < 1e-14);
    }

    #[test]
    fn only_position_misses_within_the_resolution_are_beyond_it() {
        let far = Piecewise::new(vec![0.0, 100.0], vec![[1e10, -1e8, 0.0, 0.0]]).unwrap();
        let mut via = Violation {
            joint: 0,
            quantity: Quantity::ViaPoint,
            time: 0.0,
            value: 1e-6,
            limit: 2e-6,
            via_point: Some(1),
            of: None,
            jump: None,
        };
        assert!(beyond_resolution(std::slice::from_ref(&far), &via, "rad").is_some());
        via.limit = 1.0;
        assert!(beyond_resolution(std::slice::from_ref(&far), &via, "rad").is_none());
        let over = Violation {
            quantity: Quantity::Velocity,
            value: 2.0,
            limit: 1.0,
            via_point: None,
            ..via
        };
        assert!(beyond_resolution(&[far], &over, "rad").is_none());
    }
}
