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
    pub search_phases: Option<usize>,
    pub searched_paths: Option<usize>,
    /// After the search, before compensation.
    pub minimized_time: Option<f64>,
    /// After time compensation (§III.4): the same for every joint.
    pub compensated_time: Option<f64>,
    pub vanished_intervals: Option<usize>,
}

/// One candidate path of the §III.6 search (enough to draw the paper's figure 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchRecord {
    pub joint: usize,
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
    pub table: Vec<JointRow>,
    pub stages: Vec<(String, f64)>,
    pub search_history: Vec<SearchRecord>,
    pub notes: Vec<String>,
}
