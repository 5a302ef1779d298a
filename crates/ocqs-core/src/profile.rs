//! One-dimensional jerk-limited motion profiles (constant-jerk phases), shared by the lower bounds
//! and the strict planner.
