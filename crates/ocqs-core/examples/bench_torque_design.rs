//! Torque-aware constrained planning on the paper's case with one torque limit lowered until it
//! binds (issue 14): time, verification with torque, the notes, and the planning time; then the
//! unconstrained torque-aware experiment (`internals::plan_nlp_torque_unconstrained`).
//!
//! `cargo run --release -p ocqs-core --example bench_torque_design -- [JOINT LIMIT_NM]`
//! (default: joint 1 at 3 N·m; `PATHS=unconstrained` or `constrained` plans one path mode).
//! Timings here are not speed claims (no peer in the process).

use ocqs_core::{examples, plan, Method, PathMode, PlanOptions, Task};
use std::time::Instant;

fn main() -> ocqs_core::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let joint: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(1);
    let limit: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(3.0);
    let mut spec = examples::puma600_spec();
    if let Some(t) = spec.limits.torque.as_mut() {
        t[joint - 1] = limit;
    }
    let task = Task::new(spec)?;
    // PATHS=unconstrained (or constrained): that path mode only
    let only = std::env::var("PATHS").ok();
    for path in [PathMode::Constrained, PathMode::Unconstrained] {
        if only.as_deref().is_some_and(|p| p != path.as_str()) {
            continue;
        }
        let t0 = Instant::now();
        let res = plan(&task, &PlanOptions::new(Method::Strict, path))?;
        println!(
            "{:>13}: {:.4} s, verified (torque incl.) {}, planned in {:.2} s",
            path.as_str(),
            res.duration,
            res.verification.ok,
            t0.elapsed().as_secs_f64()
        );
        for n in &res.notes {
            println!("    {n}");
        }
    }
    // the unconstrained torque-aware experiment (not in the planner): the kinematic unconstrained
    // plan cut at its via passages, planned as a constrained task with the torque rows
    let t0 = Instant::now();
    let kin = ocqs_core::internals::plan_unconstrained(&task)?;
    match ocqs_core::internals::plan_nlp_torque_unconstrained(&task, &kin.trajectory) {
        Ok(Some(t)) => {
            let secs = t0.elapsed().as_secs_f64();
            let v = ocqs_core::verify(&t, &task, &ocqs_core::VerifyOptions::default())?;
            println!(
                "unconstrained, torque rows inside (experiment): {:.4} s, verified (torque incl.) \
                 {} (torque {:.4} of its limit), in {secs:.2} s",
                t.duration(),
                v.ok,
                v.max_ratio
                    .get(&ocqs_core::Quantity::Torque)
                    .copied()
                    .unwrap_or(0.0)
            );
            if !v.ok {
                println!("    {v}");
            }
        }
        Ok(None) => println!("unconstrained, torque rows inside (experiment): not applicable"),
        Err(e) => println!(
            "unconstrained, torque rows inside (experiment): {e} ({:.2} s)",
            t0.elapsed().as_secs_f64()
        ),
    }
    Ok(())
}
