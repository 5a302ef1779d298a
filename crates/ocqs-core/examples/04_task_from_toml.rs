//! 04 — Your own task, from TOML (the schema of task files: `angle_unit`, `via_points`,
//! `intervals`, `[limits]`, `[boundary]`, `[robot]`; unknown keys are errors), and the paper's
//! task file from disk.
//!
//! `cargo run --release -p ocqs-core --example 04_task_from_toml`

use ocqs_core::{plan, Error, PathMode, PlanOptions, Task, TaskSpec};
use std::path::Path;

const MY_TASK: &str = r#"
angle_unit = "deg"
via_points = [[0, 0, 0], [45, -30, 60], [90, 10, 20], [30, 40, -10]]

[limits]
velocity = [120, 100, 150]
acceleration = [300, 250, 400]
jerk = [1500, 1200, 2000]
position = [[-180, 180], [-90, 90], [-120, 120]]

[boundary]
start_velocity = [10, 0, 0]
"#;

fn main() -> ocqs_core::Result<()> {
    let task = Task::new(TaskSpec::from_toml_str(MY_TASK)?)?;
    let options = PlanOptions::new(ocqs_core::Method::Strict, PathMode::Constrained);
    let r = plan(&task, &options)?;
    println!(
        "my task: {:.3} s, verified: {}",
        r.duration, r.verification.ok
    );

    // A typo is an error naming the key, with a suggestion.
    match TaskSpec::from_toml_str(&MY_TASK.replace("velocity = [120", "velocty = [120")) {
        Err(Error::Task { message, .. }) => println!("a typo: {message}"),
        other => println!("unexpected: {other:?}"),
    }

    // The paper's case as a file (relative URDF paths would be taken from the file's folder).
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/puma600.toml");
    let puma = Task::from_toml_file(&file)?;
    let r = plan(&puma, &options)?;
    println!(
        "{}: {:.3} s, verified: {}",
        file.display(),
        r.duration,
        r.verification.ok
    );
    Ok(())
}
