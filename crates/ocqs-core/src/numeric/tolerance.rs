//! Named tolerances of the strict planner (`docs/strict.md` §1, §3, §4), instead of literals.
//!
//! All are *relative*: a caller multiplies by the scale of what it compares (a limit, a
//! duration, a range). `f64::EPSILON` ≈ 2.2e-16 is one rounding unit.

/// Equal up to the rounding of a short computation: about 4500 rounding units. A run's time,
/// distance or peak velocity is a sum of a few products (`docs/strict.md` §1–§2: errors well
/// under 1e-13 relative), so two values that should coincide (a peak computed at exactly the
/// velocity limit, a total that did not really fall, a break time recomputed from its pieces)
/// differ by far less; any real difference in a plan is far larger.
pub(crate) const ROUNDING_RTOL: f64 = 1e-12;

/// A few rounding units (ε ≈ 2.2e-16): "not longer than" for a duration compared with itself
/// after a cheap recomputation (a stretch that needs no extra time).
pub(crate) const ULP_RTOL: f64 = 1e-15;

/// Width, relative to the searched range, at which Brent's method on a turn acceleration stops
/// (`docs/strict.md` §3: "tolerance 1e-10 of the range"): the summed
/// time of two runs is flat at its optimum, so a narrower bracket gains nothing measurable,
/// while a wider one would leave edges of the feasible range visibly unused.
pub(crate) const SEARCH_RTOL: f64 = 1e-10;

/// The accuracy of the LP design's interior point (`strict/lp_ipm.rs` stops at 1e-9 relative
/// residuals and gap, `docs/strict.md` §4b): a margin from an LP solution is only trusted to
/// this, so a velocity peak within it of the scaled limit is not "over", and the position rows
/// keep this much of the range free so that the solver's residual cannot carry a knot out.
pub(crate) const LP_RTOL: f64 = 1e-9;

/// The strict planner's slack on a position range, relative to its width: ten times inside the
/// 1e-9 of `strict::check`, so a motion the planner lets touch a range end also passes the
/// check, while a brake that really leaves the range (by a physical amount) is still refused.
pub(crate) const POSITION_RTOL: f64 = 1e-10;

/// A retimed plan must last the duration asked for to this relative precision (the uniform
/// scaling pins the last break exactly; a re-planned one sums its phases), and two plans of one
/// task whose totals differ by less count as equally long (`strict::shorter_of`).
pub(crate) const DURATION_RTOL: f64 = 1e-9;
