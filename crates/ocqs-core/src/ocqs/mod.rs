//! The OCQS procedure of §III.1–III.6 (and the §III.7 torque stage from [`crate::dynamics`]).

use crate::error::{Error, Location, Result};
use crate::plan::{MethodOutput, PlanOptions};
use crate::task::Task;

/// Plan with the published procedure (placeholder until it lands).
pub fn plan_paper(_task: &Task, _options: &PlanOptions) -> Result<MethodOutput> {
    Err(Error::task(
        Location::field("method"),
        "the paper method is not available in this build yet",
    ))
}
