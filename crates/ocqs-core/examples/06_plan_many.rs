//! 06 — Many tasks at once: `plan_many` plans them in parallel (rayon); result i is exactly
//! `plan(&tasks[i], options)`.
//!
//! `cargo run --release -p ocqs-core --example 06_plan_many`

use ocqs_core::task::LimitsSpec;
use ocqs_core::{plan_many, Method, PathMode, PlanOptions, Task, TaskSpec};

fn main() -> ocqs_core::Result<()> {
    // 200 three-joint tasks of five via points on a deterministic pattern
    let tasks: Vec<Task> = (0..200)
        .map(|k| {
            let via = (0..5)
                .map(|i| {
                    (0..3)
                        .map(|j| ((k * 7 + i * 3 + j * 5) as f64 * 0.37).sin() * 1.5)
                        .collect()
                })
                .collect();
            Task::new(TaskSpec {
                via_points: via,
                limits: LimitsSpec {
                    velocity: vec![1.0, 1.5, 2.0],
                    acceleration: vec![2.0, 3.0, 4.0],
                    jerk: vec![10.0, 15.0, 20.0],
                    ..LimitsSpec::default()
                },
                ..TaskSpec::default()
            })
        })
        .collect::<ocqs_core::Result<_>>()?;
    let options = PlanOptions::new(Method::Strict, PathMode::Unconstrained);
    let results = plan_many(&tasks, &options);
    let ok: Vec<_> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
    let verified = ok.iter().filter(|r| r.verification.ok).count();
    let gaps: Vec<f64> = ok
        .iter()
        .map(|r| r.bounds.gap(r.duration, PathMode::Unconstrained))
        .collect();
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    println!(
        "{} tasks: {} planned, {verified} verified, mean gap to the floor {mean:.3} %",
        tasks.len(),
        ok.len()
    );
    Ok(())
}
