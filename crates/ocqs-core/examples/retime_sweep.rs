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
//! tasks whose fastest plan verifies are retimed; a retimed plan fails when it does not verify or
//! its total is not the one asked for. Each failure prints one line (task, timing,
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

/// Relative tolerance on a retimed total.
const TOTAL_RTOL: f64 = 1e-9;

/// What is wrong with a retimed plan's total `got` (the fastest plan's `t`), if anything: a
/// `duration` exactly, a `min_duration` at least, on a cycle a multiple of it.
fn wrong_total(name: &str, got: f64, t: f64) -> Option<String> {
    let target = SLOWER * t;
    let ok = match name {
        "duration" => (got - target).abs() <= TOTAL_RTOL * target,
        "min_duration" => got >= target * (1.0 - TOTAL_RTOL),
        _ => ((got / CYCLE).round() * CYCLE - got).abs() <= TOTAL_RTOL * got,
    };
    (!ok).then(|| format!("wrong total: {got} s (fastest {t} s)"))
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
    // the retimed plans that took the stop-and-go design: their total over the fastest plan's
    let mut stop_and_go: Vec<f64> = Vec::new();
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
                Ok(r) if r.verification.ok => match wrong_total(name, r.duration, t) {
                    None => {
                        if r.notes.iter().any(|n| n.contains("stop-and-go design")) {
                            stop_and_go.push(r.duration / t);
                            println!(
                                "task {i} {name}: stop-and-go, {:.4} x the fastest",
                                r.duration / t
                            );
                        }
                        continue;
                    }
                    Some(m) => m,
                },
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
    stop_and_go.sort_by(f64::total_cmp);
    if let (Some(lo), Some(hi)) = (stop_and_go.first(), stop_and_go.last()) {
        let median = stop_and_go[stop_and_go.len() / 2];
        println!(
            "  stop-and-go: {} verified plans, {lo:.4} / {median:.4} / {hi:.4} x the fastest \
             (min / median / max)",
            stop_and_go.len()
        );
    }
    for (k, n) in &kinds {
        println!("  {n:5}  {k}");
    }
}
