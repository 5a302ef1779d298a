//! 04 — Your own task from a TOML task file, `examples/three_joints.toml` (the schema of task
//! files: `angle_unit`, `via_points`, `intervals`, `[limits]`, `[boundary]`, `[robot]`; unknown
//! keys are errors), and the paper's task file.
//!
//! `cargo run --release -p ocqs-core --example 04_task_from_toml`

use ocqs_core::{plan, Error, Method, PathMode, PlanOptions, Task, TaskSpec};
use std::path::Path;

fn main() -> ocqs_core::Result<()> {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let file = examples.join("three_joints.toml");
    let task = Task::from_toml_file(&file)?;
    let options = PlanOptions::new(Method::Strict, PathMode::Constrained);
    let r = plan(&task, &options)?;
    println!(
        "my task: {:.3} s, verified: {}",
        r.duration, r.verification.ok
    );

    // A typo is an error naming the key, with a suggestion.
    let text = std::fs::read_to_string(&file).expect("examples/three_joints.toml is readable");
    match TaskSpec::from_toml_str(&text.replace("velocity = [120", "velocty = [120")) {
        Err(Error::Task { message, .. }) => println!("a typo: {message}"),
        other => println!("unexpected: {other:?}"),
    }

    // The paper's case (a relative URDF path would be taken from the file's folder).
    let puma = Task::from_toml_file(&examples.join("puma600.toml"))?;
    let r = plan(&puma, &options)?;
    println!(
        "examples/puma600.toml: {:.3} s, verified: {}",
        r.duration, r.verification.ok
    );
    Ok(())
}
