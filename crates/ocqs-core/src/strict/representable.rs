//! Whether a strict output that fails its check ([`super::check`]) fails by less than its
//! own trajectory can resolve in double precision (issue 17, limits and boundary speeds many
//! orders of magnitude apart).
//!
//! A cubic piece evaluates its position to about Horner's rounding of its terms (`8ε` times
//! their sum, the bound the verifier's continuity check allows), and its breaks are rounded to
//! a few ulps of their instant, which moves the position by the velocity times that. A joint
//! that a boundary speed of 10⁸ °/s carries 10¹⁰ ° away and back resolves its positions there
//! only to ~10⁻⁵ °: via values closer together than that cannot be told apart by any evaluation
//! of that joint's pieces. Likewise a velocity or acceleration: a piece runs its phase's
//! acceleration or jerk over its rounded breaks, so at 10¹³ s (an ulp of 2·10⁻³ s) a velocity
//! is known only to that rate times a few ulps, and a limit exceeded by less than that is
//! exceeded for an ulp of time no time axis in double precision can shorten. Such a failure is
//! not an error of the planner's logic but of the scale, and is said so (an `Infeasible` saying
//! what the resolution is) when every violation found is within it; other failures stay
//! "internal".

use crate::trajectory::{poly_eval, Piecewise};
use crate::units::AngleUnit;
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

/// Joint `p`'s velocity (`order` 1) or acceleration (`order` 2) resolution on piece `k` (its
/// unit per second, per second²): Horner's rounding of that derivative's terms plus how far the
/// next derivative moves it in [`BREAK_ULPS`] ulps of the piece's end instant. A piece starts
/// with its phase's exact state but spans its rounded breaks, so it runs past its phase by up to
/// that much; and a phase shorter than an ulp is merged into its successor
/// (`Profile::append_pieces`), which then runs its own jerk or acceleration over the whole
/// piece. The next derivative is linear or constant on a cubic: it is largest at an end.
fn derivative_resolution(p: &Piecewise, k: usize, order: usize) -> f64 {
    let (c, b1) = (&p.coeffs()[k], p.breaks()[k + 1]);
    let h = b1 - p.breaks()[k];
    let terms = match order {
        1 => c[1].abs() + 2.0 * (c[2] * h).abs() + 3.0 * (c[3] * h * h).abs(),
        _ => 2.0 * c[2].abs() + 6.0 * (c[3] * h).abs(),
    };
    let rate = poly_eval(c, 0.0, order + 1)
        .abs()
        .max(poly_eval(c, h, order + 1).abs());
    HORNER_EPS * f64::EPSILON * terms + BREAK_ULPS * f64::EPSILON * b1.abs() * rate
}

/// The position error a violation stands for (the trajectory's unit): a via value missed or a
/// position jump at a break; `None` for the others, which [`derivative_miss`] takes.
fn position_miss(v: &Violation) -> Option<f64> {
    match (v.quantity, v.of, v.jump) {
        (_, Some(Quantity::Position), Some(jump)) => Some(jump.abs()),
        (Quantity::ViaPoint, None, None) => Some((v.value - v.limit).abs()),
        _ => None,
    }
}

/// A velocity or acceleration error of `v` on joint `p`: the quantity, the error (a limit's
/// excess, or a jump at a break) and the resolution it is measured against (that of the piece
/// the extremum is on; for a jump, both pieces' at its break, either of which may be off).
/// `None` for any other violation: no resolution explains a jerk over its limit (a piece's
/// jerk is its phase's, exactly) or a boundary value (the exact state at 0 or the end).
fn derivative_miss(p: &Piecewise, v: &Violation) -> Option<(Quantity, f64, f64)> {
    match (v.quantity, v.of, v.jump) {
        (q @ (Quantity::Velocity | Quantity::Acceleration), None, None) => {
            let order = q.order()?;
            let k = violating_piece(p, v, order)?;
            // the reported limit is the bound on the value's side (ranges contain 0)
            let excess = v.value.abs() - v.limit.abs();
            (excess > 0.0).then(|| (q, excess, derivative_resolution(p, k, order)))
        }
        (_, Some(q @ (Quantity::Velocity | Quantity::Acceleration)), Some(jump)) => {
            let order = q.order()?;
            let interior = &p.breaks()[1..p.n_pieces()];
            let k = 1 + interior.iter().position(|&b| b == v.time)?;
            let res = derivative_resolution(p, k - 1, order) + derivative_resolution(p, k, order);
            Some((q, jump.abs(), res))
        }
        _ => None,
    }
}

/// The piece whose extremum of derivative `order` is `v`'s value at `v`'s instant: the check
/// reports one piece's extremum as it is (`verify::limits`, in the trajectory's own unit), so
/// the match is exact.
fn violating_piece(p: &Piecewise, v: &Violation, order: usize) -> Option<usize> {
    (0..p.n_pieces()).find(|&k| {
        let e = p.extremum(k, order);
        (e.max == v.value && e.t_max == v.time) || (e.min == v.value && e.t_min == v.time)
    })
}

/// Why a position missed by `miss` against joint `j`'s resolution `res` (`unit`) is the scale's.
fn position_why(j: usize, miss: f64, res: f64, unit: AngleUnit) -> String {
    let u = unit.as_str();
    format!(
        "not representable in double precision at this scale: joint {j}'s motion resolves its \
         positions only to {res:.3e} {u} (its pieces' terms and speeds), and the plan misses by \
         {miss:.3e} {u}"
    )
}

/// Why `v`'s velocity or acceleration error `miss` (quantity `q`) against the resolution `res`
/// is the scale's.
fn derivative_why(v: &Violation, q: Quantity, miss: f64, res: f64, unit: AngleUnit) -> String {
    let next = q
        .order()
        .and_then(|o| Quantity::of_order(o + 1))
        .unwrap_or(q);
    let how = if v.jump.is_some() {
        "jumps by"
    } else {
        "exceeds its limit by"
    };
    format!(
        "not representable in double precision at this scale: joint {}'s motion resolves its \
         {q} only to {res:.3e} {u} at t = {:.3e} s (its terms, and its {next} over a few ulps \
         of the instant), and the plan's {q} {how} {miss:.3e} {u}",
        v.joint,
        v.time,
        q = q.as_str(),
        next = next.as_str(),
        u = q.unit(unit),
    )
}

/// When `v` (found on `joints`, in `unit`) errs by no more than its joint's resolution: why.
fn within_resolution(joints: &[Piecewise], v: &Violation, unit: AngleUnit) -> Option<String> {
    let p = joints.get(v.joint)?;
    if let Some(miss) = position_miss(v) {
        let res = position_resolution(p);
        return (miss <= res).then(|| position_why(v.joint, miss, res, unit));
    }
    let (q, miss, res) = derivative_miss(p, v)?;
    (miss <= res).then(|| derivative_why(v, q, miss, res, unit))
}

/// When every violation in `found` (on `joints`, in their unit `unit`) errs by no more than its
/// joint's resolution: why, for the error message (the first one's). `None` as soon as one
/// does not (or `found` is empty): a single error beyond the resolution is the planner's, and
/// the failure stays "internal".
pub(crate) fn beyond_resolution(
    joints: &[Piecewise],
    found: &[Violation],
    unit: AngleUnit,
) -> Option<String> {
    let mut why = found.iter().map(|v| within_resolution(joints, v, unit));
    let first = why.next()??;
    why.all(|w| w.is_some()).then_some(first)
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
    fn a_position_miss_within_the_resolution_is_beyond_it() {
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
        let joints = std::slice::from_ref(&far);
        assert!(beyond_resolution(joints, std::slice::from_ref(&via), AngleUnit::Rad).is_some());
        via.limit = 1.0;
        assert!(beyond_resolution(joints, &[via.clone()], AngleUnit::Rad).is_none());
        // a velocity that is no piece's extremum is not the pieces' rounding
        let over = Violation {
            quantity: Quantity::Velocity,
            value: 2.0,
            limit: 1.0,
            via_point: None,
            ..via
        };
        assert!(beyond_resolution(joints, &[over], AngleUnit::Rad).is_none());
        assert!(beyond_resolution(joints, &[], AngleUnit::Rad).is_none());
    }

    /// Start of the ramp in the velocity tests: at 10¹³ s an ulp is 2⁻⁹ s ≈ 2·10⁻³ s.
    const FAR: f64 = 1e13;
    /// The ramp's acceleration (rad/s²).
    const RAMP: f64 = 1e-6;

    /// A joint cruising at its velocity limit 1 rad/s until [`FAR`], then accelerating at
    /// [`RAMP`] for `ramp` seconds (soak task 42127's shape: a short phase at the end of a
    /// cruise of 10¹³ s); and the check's violation, the ramp piece's maximum against limit 1.
    fn ramp_after_cruise(ramp: f64) -> (Piecewise, Violation) {
        let far = FAR + ramp;
        let coeffs = vec![[0.0, 1.0, 0.0, 0.0], [FAR, 1.0, 0.5 * RAMP, 0.0]];
        let p = Piecewise::new(vec![0.0, FAR, far], coeffs).unwrap();
        let e = p.extremum(1, 1);
        let v = Violation {
            joint: 0,
            quantity: Quantity::Velocity,
            time: e.t_max,
            value: e.max,
            limit: 1.0,
            via_point: None,
            of: None,
            jump: None,
        };
        (p, v)
    }

    /// The same ramp's excess over its limit, in units of the piece's velocity resolution.
    fn excess_in_resolutions(p: &Piecewise, v: &Violation) -> f64 {
        (v.value - v.limit) / derivative_resolution(p, 1, 1)
    }

    /// A velocity over its limit for one ulp of 10¹³ s, by its acceleration times that ulp, is
    /// under the resolution (the acceleration over 4 ulps) and not representable; the same
    /// ramp held 200 ulps exceeds by over 10 resolutions and stays internal.
    #[test]
    fn a_velocity_excess_within_its_resolution_is_not_representable() {
        let ulp = FAR - f64::from_bits(FAR.to_bits() - 1);
        let (p, v) = ramp_after_cruise(ulp);
        assert!(v.value > 1.0);
        assert!(excess_in_resolutions(&p, &v) < 1.0);
        let why = beyond_resolution(&[p], &[v], AngleUnit::Rad).expect("within the resolution");
        assert!(why.starts_with("not representable"), "{why}");
        assert!(why.contains("velocity") && why.contains("rad/s"), "{why}");
        let (p, v) = ramp_after_cruise(200.0 * ulp);
        assert!(excess_in_resolutions(&p, &v) > 10.0);
        assert!(beyond_resolution(&[p], &[v], AngleUnit::Rad).is_none());
    }

    /// The classification needs every violation within its resolution: one beyond it among
    /// several (here a second joint's long ramp, listed last) keeps the failure internal.
    #[test]
    fn one_violation_beyond_its_resolution_keeps_the_failure_internal() {
        let ulp = FAR - f64::from_bits(FAR.to_bits() - 1);
        let (near, v0) = ramp_after_cruise(ulp);
        let (long, mut v1) = ramp_after_cruise(200.0 * ulp);
        v1.joint = 1;
        let joints = [near, long];
        let within = [v0.clone(), v0.clone()];
        assert!(beyond_resolution(&joints, &within, AngleUnit::Rad).is_some());
        assert!(beyond_resolution(&joints, &[v0.clone(), v1.clone()], AngleUnit::Rad).is_none());
        assert!(beyond_resolution(&joints, &[v1, v0], AngleUnit::Rad).is_none());
    }

    /// A velocity jump at a break of 10¹³ s by less than the two pieces' resolution is the
    /// scale's; one of 1 rad/s is not.
    #[test]
    fn a_velocity_jump_within_its_resolution_is_not_representable() {
        let coeffs = vec![
            [0.0, 1.0, 0.5 * RAMP, 0.0],
            [FAR, 1.0 + 1e-9, 0.5 * RAMP, 0.0],
        ];
        let p = Piecewise::new(vec![0.0, FAR, 2.0 * FAR], coeffs).unwrap();
        let mut jump = Violation {
            joint: 0,
            quantity: Quantity::Acceleration,
            time: FAR,
            value: f64::INFINITY,
            limit: 1.0,
            via_point: None,
            of: Some(Quantity::Velocity),
            jump: Some(1e-9),
        };
        let joints = std::slice::from_ref(&p);
        let why = beyond_resolution(joints, std::slice::from_ref(&jump), AngleUnit::Deg);
        assert!(why.is_some_and(|w| w.contains("jumps by") && w.contains("deg/s")));
        jump.jump = Some(1.0);
        assert!(beyond_resolution(joints, &[jump], AngleUnit::Deg).is_none());
    }
}
