//! 01 — Plan the paper's case: a PUMA 600 through the eight via points of Table 1 under the
//! limits of Table 2 (torque included), with the strict planner, in both path modes.
//!
//! `cargo run --release -p ocqs-core --example 01_plan`

use ocqs_core::{examples, plan, Method, PathMode, PlanOptions, Task};

fn main() -> ocqs_core::Result<()> {
    let task = Task::new(examples::puma600_spec())?;
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let options = PlanOptions::new(Method::Strict, path);
        let result = plan(&task, &options)?;
        println!(
            "{:>13}: {:.3} s, {:.2} % above the proven floor of {:.3} s, every limit honoured: {}",
            path.as_str(),
            result.duration,
            result.bounds.gap(result.duration, path),
            result.bounds.floor(path),
            result.verification.ok,
        );
        // the trajectory is in the task's unit (degrees here), one piecewise cubic per joint
        let q = result.trajectory.eval(result.duration / 2.0, 0)?;
        println!("  joint angles half-way (deg): {q:.2?}");
    }
    Ok(())
}
