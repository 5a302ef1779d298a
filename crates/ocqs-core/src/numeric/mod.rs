//! Small numerical building blocks shared by the planners, the verifier and the floors: real roots
//! of a quadratic, one-dimensional minimisation (Brent's method) and maximisation (golden
//! section), a compensated running sum (a clock that does not drift), and the named tolerances
//! of the strict planner.
//!
//! Layer 0 (`src/lib.rs`): it imports nothing of the crate, so every layer above may use it.
//! Each helper is tested against an independent computation (a dense eigen solve of the
//! companion matrix, bisection on the derivative, a fine grid).

mod minimize;
mod roots;
mod sum;
pub(crate) mod tolerance;

pub(crate) use minimize::{brent_min, golden_max, try_golden_max};
pub(crate) use roots::quadratic_roots;
pub(crate) use sum::CompensatedSum;
