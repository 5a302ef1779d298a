//! The timing options on the soak's random tasks (issue 17): each task planned strict at its
//! fastest, then again with `duration` and `min_duration` 1.01 × that plan's total and with a
//! control cycle of 4 ms, counting what each retimed plan gives. A benchmark script, not CI.
//!
//! ```text
//! cargo run --release -p ocqs-core --example retime_sweep -- [TASKS] [constrained|unconstrained]
//!     [FROM]
//! ```
//!
//! Task i is the soak's (`hostile::small_task` from the stream of seed 1 and index i: 1–3
//! joints, 2–5 via points, limits over 12 decades, moving boundaries in 30 % of cases). Only the
//! tasks whose fastest plan verifies are retimed. Each failure prints one line (task, timing,
//! the message's first 160 characters); the summary counts them by the message's kind.

#[path = "../tests/support/hostile.rs"]
mod hostile;

use ocqs_core::{plan, Method, PathMode, PlanOptions, Task, Timing};
use std::collections::BTreeMap;

/// The soak's seed (`examples/soak.rs`), so that task i here is its task i.
const SEED: u64 = 1;
/// The retimed totals, as a multiple of the fastest plan's.
const SLOWER: f64 = 1.01;
/// The control cycle, seconds.
const CYCLE: f64 = 0.004;

/// A failure's kind: the reason the innermost solve gave (after the instants tried, when the
/// message lists them), without its numbers, so that they do not split it.
fn kind(message: &str) -> String {
    let reason = message.rsplit_once(" s (").map_or(message, |(_, r)| r);
    let words: String = reason
        .chars()
        .filter(|c| !c.is_ascii_digit() && !"[].,-+e".contains(*c) || c.is_alphabetic())
        .collect();
    words.chars().take(70).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let tasks: usize = args.first().map_or(600, |s| s.parse().expect("TASKS"));
    let path = match args.get(1).map(String::as_str) {
        Some("unconstrained") => PathMode::Unconstrained,
        _ => PathMode::Constrained,
    };
    let from: usize = args.get(2).map_or(0, |s| s.parse().expect("FROM"));
    let options = |timing: Timing| PlanOptions::new(Method::Strict, path).timing(timing);
    let mut planned = 0;
    let mut failed: BTreeMap<&str, usize> = BTreeMap::new();
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    let start = std::time::Instant::now();
    for i in from..tasks {
        let spec = hostile::soak_task(SEED, i);
        let Ok(task) = Task::new(spec) else { continue };
        let Ok(fastest) = plan(&task, &options(Timing::default())) else {
            continue;
        };
        if !fastest.verification.ok {
            continue;
        }
        planned += 1;
        eprintln!(
            "task {i}: fastest {:.6e} s ({:.1} s in)",
            fastest.duration,
            start.elapsed().as_secs_f64()
        );
        let t = fastest.duration;
        for (name, timing) in [
            ("duration", Timing::default().duration(SLOWER * t)),
            ("min_duration", Timing::default().min_duration(SLOWER * t)),
            ("cycle", Timing::default().cycle(CYCLE)),
        ] {
            let message = match plan(&task, &options(timing)) {
                Ok(r) if r.verification.ok => continue,
                Ok(r) => format!("not verified: {}", r.verification),
                Err(e) => e.to_string(),
            };
            *failed.entry(name).or_default() += 1;
            *kinds
                .entry(format!("{name}: {}", kind(&message)))
                .or_default() += 1;
            let short: String = message.chars().take(160).collect();
            println!("task {i} {name}: {short}");
        }
    }
    println!(
        "\n{path:?}, tasks {from}..{tasks}: {planned} fastest plans verified, retimed in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    for name in ["duration", "min_duration", "cycle"] {
        println!("  {name}: {} fail", failed.get(name).copied().unwrap_or(0));
    }
    for (k, n) in &kinds {
        println!("  {n:5}  {k}");
    }
}
