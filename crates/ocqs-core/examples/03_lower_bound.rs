//! 03 — Proven lower bounds: no trajectory through the via points, under the limits, is faster.
//! Each planner's result is measured against the floor of its path mode.
//!
//! `cargo run --release -p ocqs-core --example 03_lower_bound`

use ocqs_core::{examples, lower_bound, plan, Method, PathMode, PlanOptions, Task};

fn main() -> ocqs_core::Result<()> {
    let task = Task::new(examples::puma600_kinematic_spec())?;
    let b = lower_bound(&task);
    println!(
        "velocity + acceleration only (exact): {:.3} s",
        b.velocity_acceleration
    );
    println!(
        "with jerk (relaxed turn accelerations): {:.3} s, bound by joint {}",
        b.jerk, b.binding_joint
    );
    println!(
        "constrained mode (cut at via points {:?}): {:.3} s",
        b.constrained_cuts, b.constrained
    );
    for (method, path) in [
        (Method::Strict, PathMode::Unconstrained),
        (Method::Strict, PathMode::Constrained),
        (Method::Lin1983, PathMode::Constrained),
    ] {
        let r = plan(&task, &PlanOptions::new(method, path))?;
        println!(
            "{:>8} {:>13}: {:.3} s, +{:.2} % over the floor {:.3} s (verified: {})",
            method.as_str(),
            path.as_str(),
            r.duration,
            b.gap(r.duration, path),
            b.floor(path),
            r.verification.ok
        );
        assert!(r.duration >= b.floor(path));
    }
    Ok(())
}
