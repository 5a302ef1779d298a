//! Strict plans of small tasks whose limits span many orders of magnitude (issue 17, item 2):
//! how many verify, how many are typed errors, and which are not. A measurement, not a test
//! (the CI property test is `tests/scale.rs`).
//!
//! `cargo run --release -p ocqs-core --example scale_sweep -- [TASKS] [SEED]`; `ONLY=i` plans
//! task i alone and prints its task file; `SHOW_ALL=1` prints every error; `DURATIONS=1` every
//! verified plan's duration (to compare two builds task by task).

#[path = "../tests/support/hostile.rs"]
mod hostile;
#[path = "support/tasks.rs"]
mod tasks;

use ocqs_core::{Method, PathMode, Task};
use std::time::Instant;

fn task_at(seed: u64, i: usize) -> Option<Task> {
    let mut rng = tasks::Rng(seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut u = || rng.uniform(0.0, 1.0);
    let spec = hostile::small_task(&mut u);
    let task = Task::new(spec).ok()?;
    if std::env::var_os("NORMALISE").is_some() {
        return normalised(&task);
    }
    Some(task)
}

/// The task in units where each joint's via span is 1 and the slowest joint's unit move lasts
/// about 1 s (an experiment: what planner-side normalisation could give).
fn normalised(task: &Task) -> Option<Task> {
    let nj = task.n_joints();
    let via = task.via_points();
    let span: Vec<f64> = (0..nj)
        .map(|j| {
            let q = task.joint_via(j);
            let (lo, hi) = q
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            if hi > lo {
                hi - lo
            } else {
                1.0
            }
        })
        .collect();
    let l = task.limits();
    let t = (0..nj)
        .map(|j| {
            let (v, a, jk) = (
                l.velocity[j] / span[j],
                l.acceleration[j] / span[j],
                l.jerk[j] / span[j],
            );
            (1.0 / v).max((4.0 / a).sqrt()).max((32.0 / jk).cbrt())
        })
        .fold(0.0f64, f64::max);
    let mut spec = task.spec().clone();
    spec.angle_unit = "rad".into();
    spec.via_points = via
        .iter()
        .map(|r| (0..nj).map(|j| (r[j] - via[0][j]) / span[j]).collect())
        .collect();
    spec.limits.velocity = (0..nj).map(|j| l.velocity[j] * t / span[j]).collect();
    spec.limits.acceleration = (0..nj)
        .map(|j| l.acceleration[j] * t * t / span[j])
        .collect();
    spec.limits.jerk = (0..nj).map(|j| l.jerk[j] * t * t * t / span[j]).collect();
    let b = &mut spec.boundary;
    b.start_velocity = Some(
        (0..nj)
            .map(|j| task.start_velocity()[j] * t / span[j])
            .collect(),
    );
    b.end_velocity = Some(
        (0..nj)
            .map(|j| task.end_velocity()[j] * t / span[j])
            .collect(),
    );
    b.start_acceleration = Some(
        (0..nj)
            .map(|j| task.start_acceleration()[j] * t * t / span[j])
            .collect(),
    );
    b.end_acceleration = Some(
        (0..nj)
            .map(|j| task.end_acceleration()[j] * t * t / span[j])
            .collect(),
    );
    Task::new(spec).ok()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(17);
    let only: Option<usize> = std::env::var("ONLY").ok().and_then(|s| s.parse().ok());
    if let Some(nv) = std::env::var("VIAS").ok().and_then(|s| s.parse().ok()) {
        return many_vias(nv, seed);
    }
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    let t0 = Instant::now();
    for i in 0..n {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        let Some(task) = task_at(seed, i) else {
            *counts.entry("invalid task".into()).or_default() += 1;
            continue;
        };
        if only.is_some() {
            println!("{}", task.to_toml().unwrap_or_default());
        }
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            let t = Instant::now();
            let opts = ocqs_core::PlanOptions::new(Method::Strict, path);
            let out = ocqs_core::plan(&task, &opts);
            let key = match &out {
                Ok(r) if r.verification.ok => {
                    if std::env::var_os("DURATIONS").is_some() {
                        println!("duration task {i} {path:?} {:.12e}", r.duration);
                    }
                    let last_resort = r
                        .notes
                        .iter()
                        .any(|n| n.contains("stop-and-go design planned"));
                    if last_resort {
                        "verified (stop-and-go design)".to_string()
                    } else {
                        "verified".to_string()
                    }
                }
                Ok(r) => {
                    if only.is_some() {
                        println!("notes: {:?}", r.notes);
                    }
                    let v = r.verification.violations.first();
                    println!("task {i} {path:?}: UNVERIFIED {v:?}");
                    "unverified".into()
                }
                Err(e) => {
                    let m = e.to_string();
                    let internal = m.contains("internal") || m.contains("no joint moves");
                    if internal || only.is_some() || std::env::var_os("SHOW_ALL").is_some() {
                        println!("task {i} {path:?}: {m}");
                    }
                    if internal {
                        "internal error".into()
                    } else if m.contains("no constrained strict plan found") {
                        "InfeasibleError: no design found a plan".into()
                    } else {
                        match e {
                            ocqs_core::Error::Task { .. } => "TaskError".into(),
                            ocqs_core::Error::Infeasible { .. } => "InfeasibleError".into(),
                            other => format!("other error {other}"),
                        }
                    }
                }
            };
            let dt = t.elapsed().as_secs_f64();
            if dt > 2.0 {
                println!("task {i} {path:?}: slow {dt:.1} s ({key})");
            }
            *counts.entry(format!("{path:?} {key}")).or_default() += 1;
        }
    }
    println!(
        "{n} tasks, seed {seed}, {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    for (k, c) in counts {
        println!("  {k}: {c}");
    }
}

/// `VIAS=n`: one 6-joint task of n random via points (limits 0.1–10, moving boundaries), both
/// path modes: its verification and time (issue 17: the 10⁴-via unconstrained plan verifies).
fn many_vias(nv: usize, seed: u64) {
    let spec = tasks::random_task(&mut tasks::Rng(seed), 6, nv, true);
    let task = Task::new(spec).expect("a valid task");
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        if std::env::var("PATHS").is_ok_and(|p| !p.contains(&format!("{path:?}"))) {
            continue;
        }
        let t = Instant::now();
        match ocqs_core::plan(&task, &ocqs_core::PlanOptions::new(Method::Strict, path)) {
            Ok(r) => {
                println!(
                    "{nv} via {path:?}: {:.3} s, verified {}, {:?}, {:.1} s to plan",
                    r.duration,
                    r.verification.ok,
                    r.verification.violations.first(),
                    t.elapsed().as_secs_f64()
                );
                if let Some(v) = r.verification.violations.first() {
                    let p = &r.trajectory.joints()[v.joint];
                    let b = p.breaks();
                    let k = b.partition_point(|&x| x < v.time - 1e-9);
                    for i in k.saturating_sub(3)..(k + 3).min(b.len() - 1) {
                        println!(
                            "  piece {i} [{:.9}, {:.9}] h {:.3e} {:?}",
                            b[i],
                            b[i + 1],
                            b[i + 1] - b[i],
                            p.coeffs()[i]
                        );
                    }
                    let vt: Vec<f64> = r
                        .trajectory
                        .via_times()
                        .iter()
                        .map(|row| row[v.joint])
                        .collect();
                    let i = vt.partition_point(|&x| x < v.time - 1e-6);
                    println!(
                        "  via times near: {:?}",
                        &vt[i.saturating_sub(2)..(i + 2).min(vt.len())]
                    );
                    println!(
                        "  via values near: {:?}",
                        &task.joint_via(v.joint)[i.saturating_sub(2)..(i + 2).min(vt.len())]
                    );
                }
            }
            Err(e) => println!(
                "{nv} via {path:?}: {e} ({:.1} s)",
                t.elapsed().as_secs_f64()
            ),
        }
    }
}
