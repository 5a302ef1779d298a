//! What the planners report besides the trajectory: the rows of the paper's Table 3
//! ([`JointRow`]), the §III.6 search history ([`SearchRecord`]) and a planner's whole output
//! before verification ([`MethodOutput`]). Below the planners, which fill them in.

use crate::trajectory::Trajectory;
use serde::{Deserialize, Serialize};

/// One row of the paper's Table 3 (per joint). Columns a method does not have are `None`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct JointRow {
    /// 0-based joint index.
    pub joint: usize,
    /// Total of the assumed intervals h_i (the paper's 32.481 s).
    pub assumed_time: Option<f64>,
    /// After scaling, contraction and eq. 29 quadratics, before the search.
    pub initial_time: Option<f64>,
    /// Phases of the §III.6 search (eq. 49 stops it).
    pub search_phases: Option<usize>,
    /// Candidate paths the search evaluated.
    pub searched_paths: Option<usize>,
    /// After the search, before compensation.
    pub minimized_time: Option<f64>,
    /// After time compensation (§III.4): the same for every joint.
    pub compensated_time: Option<f64>,
    /// Intervals contracted to nothing (§III.3).
    pub vanished_intervals: Option<usize>,
}

impl JointRow {
    /// The rows of a constrained design, whose Table 3 has one column: the common total.
    pub(crate) fn common_total(n_joints: usize, total: f64) -> Vec<JointRow> {
        (0..n_joints)
            .map(|joint| JointRow {
                joint,
                compensated_time: Some(total),
                ..JointRow::default()
            })
            .collect()
    }
}

/// One candidate path of the §III.6 search (enough to draw the paper's figure 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchRecord {
    /// 0-based joint index.
    pub joint: usize,
    /// Search phase (0-based): θ_add halves from one phase to the next.
    pub phase: usize,
    /// θ_add of eq. 46/48 (radians).
    pub theta_add: f64,
    /// Joint time of the candidate path (sum of its windows and eq. 29 quadratics).
    pub candidate_time: f64,
    /// Joint time of the accepted path after this candidate.
    pub accepted_time: f64,
    /// Two-cubic segments exchanged.
    pub exchanged: usize,
}

/// What a method's planner hands back before verification.
#[derive(Debug, Clone)]
pub struct MethodOutput {
    /// In radians.
    pub trajectory: Trajectory,
    /// Per-joint rows of the paper's Table 3.
    pub table: Vec<JointRow>,
    /// (stage name, total time after it), in order.
    pub stages: Vec<(String, f64)>,
    /// Every candidate path of the §III.6 search (empty for the other methods).
    pub search_history: Vec<SearchRecord>,
    /// Human-readable notes (e.g. how many torque scalings were applied).
    pub notes: Vec<String>,
}
