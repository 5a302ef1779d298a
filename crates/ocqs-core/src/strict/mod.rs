//! The strict planner: minimum time with every limit honoured (beyond the paper).

use crate::error::{Error, Location, Result};
use crate::plan::{MethodOutput, PlanOptions};
use crate::task::Task;

/// Plan with every limit honoured (placeholder until it lands).
pub fn plan_strict(_task: &Task, _options: &PlanOptions) -> Result<MethodOutput> {
    Err(Error::task(
        Location::field("method"),
        "the strict method is not available in this build yet",
    ))
}
