//! Strict planner, constrained path: every joint is at via point i at one common instant t_i
//! (`docs/strict.md` §4, §4b; the full-space design of §4c is `strict::nlp`).
//!
//! One file per step:
//!
//! - `portfolio.rs`: the entry points — the full-space design with the older designs as its
//!   fallback, the portfolio of those designs (the fastest checked member wins), and the plan at
//!   fixed segment durations;
//! - `profile_design.rs`, `profile_search.rs`: the profile design (§4) — time-synchronised
//!   jerk-limited runs between via states, and the block search over those states;
//! - the LP design (§4b): `lp_design.rs` (its stages and the assembled trajectory),
//!   `lp_formulation.rs` (one joint's margin LP at fixed durations), `lp_sensitivity.rs` (the
//!   margin's gradient from the duals), `lp_outer.rs` (the durations: global scaling and
//!   sequential LP), `lp_refine.rs` (adaptive grids); the LP solver is `strict/lp_ipm.rs`;
//! - `stop_and_go.rs`: the last resort — every joint at rest at every interior via point, each
//!   segment the unconstrained strict plan of its two via points;
//! - the spline design: the Lin et al. (1983) baseline of [`crate::lin1983`] (C2 cubic splines
//!   with shared knot times, globally scaled to the binding limit).

mod lp_design;
mod lp_formulation;
mod lp_outer;
mod lp_refine;
mod lp_sensitivity;
mod portfolio;
mod profile_design;
mod stop_and_go;

pub use lp_design::TIGHTEN;
pub(crate) use lp_formulation::{csc_triplets, settings as lp_settings};
pub use portfolio::{plan, plan_at_durations, plan_full_space};
// the tests and the measurement examples (through `crate::internals`) run the members alone
pub use lp_design::{plan_lp, via_intervals, LpOptions};
pub use portfolio::plan_with;
pub use profile_design::plan_profiles;
pub use stop_and_go::{plan_stop_and_go, plan_stop_and_go_lengthened};

#[cfg(test)]
mod lp_tests;
