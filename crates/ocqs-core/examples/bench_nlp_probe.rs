//! Scratch timing of the full-space constrained design (not a test).
use ocqs_core::examples::puma600_kinematic_spec;
use ocqs_core::internals::{plan_nlp, NlpOptions};
use ocqs_core::Task;
use std::time::Instant;

#[path = "support/tasks.rs"]
mod tasks;

fn main() {
    // VIA=n: a random 6-joint task with n via points (seed 100, as the 100-via task of
    // bench_strict_stats); otherwise the paper's PUMA case
    let task = match std::env::var("VIA")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
    {
        Some(n) => Task::new(tasks::random_task(&mut tasks::Rng(100), 6, n, false)).unwrap(),
        None => Task::new(puma600_kinematic_spec()).unwrap(),
    };
    let k: usize = std::env::args().nth(1).map_or(8, |s| s.parse().unwrap());
    let rounds: usize = std::env::args().nth(2).map_or(3, |s| s.parse().unwrap());
    let opts = NlpOptions {
        pieces: k,
        rounds,
        ..Default::default()
    };
    let mut best = f64::INFINITY;
    let mut out = None;
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    for _ in 0..reps {
        let t0 = Instant::now();
        let o = plan_nlp(&task, None, &opts).unwrap();
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(o);
    }
    let o = out.unwrap();
    println!(
        "k={k} total {:.6} s, best {:.3} ms, {:?}",
        o.trajectory.duration(),
        best * 1e3,
        o.notes
    );
}
