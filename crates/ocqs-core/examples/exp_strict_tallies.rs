//! Manual tallies of the strict planner over seeded random tasks (formerly the ignored tests
//! `zz_lin_timing` and `zz_count_categories`). Random tasks come from the shared seeded
//! generator of `support/tasks.rs` (the former tests drew from their proptest strategies; the
//! distribution here is the `strict_stats` suite's).
//!
//! `cargo run --release -p ocqs-core --example exp_strict_tallies -- EXPERIMENT [N]`, with
//! EXPERIMENT one of
//! - `lin-timing`: the slowest Lin 1983 plans over `N` (default 60) tasks of at most 20 via
//!   points (a timing probe, not a timed test);
//! - `categories`: `N` (default 20 000) tasks with moving boundaries, planned unconstrained,
//!   by outcome — planned, genuinely infeasible (the independent test of `strict::boundary`
//!   agrees), or which documented limitation (`docs/strict.md` §8).

#[path = "support/tasks.rs"]
mod tasks;

use ocqs_core::internals::{obstructions, plan_lin1983};
use ocqs_core::{plan, Error, Method, PathMode, PlanOptions, Task};
use std::collections::BTreeMap;
use std::time::Instant;
use tasks::{random_task, Rng};

fn lin_timing(n: usize) -> ocqs_core::Result<()> {
    let mut rng = Rng(0x11a_1983);
    let mut worst = Vec::new();
    for _ in 0..n {
        let (nj, nv) = (rng.int(1, 7), rng.int(2, 20));
        let task = Task::new(random_task(&mut rng, nj, nv, false))?;
        let t0 = Instant::now();
        let r = plan_lin1983(&task);
        let dt = t0.elapsed().as_secs_f64();
        worst.push((dt, task.n_via(), task.n_joints(), r.is_ok()));
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!(
        "slowest Lin 1983 plans (s, via, joints, ok): {:?}",
        &worst[..worst.len().min(8)]
    );
    Ok(())
}

fn categories(n: usize) -> ocqs_core::Result<()> {
    let mut opts = PlanOptions::default();
    opts.method = Method::Strict;
    opts.path = PathMode::Unconstrained;
    let mut rng = Rng(0xb0_0da7);
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for _ in 0..n {
        let (nj, nv) = (rng.int(1, 4), rng.int(2, 8));
        let task = Task::new(random_task(&mut rng, nj, nv, true))?;
        let obs = obstructions(&task);
        let key = match plan(&task, &opts) {
            Ok(_) => "planned".to_string(),
            Err(Error::Infeasible { at, message }) => {
                let j = at.joint;
                if at.field == "duration" {
                    "duration".into()
                } else if obs.iter().any(|o| Some(o.joint) == j) {
                    "genuine".into()
                } else if message.contains("together") {
                    "together".into()
                } else if message.contains("next to turn") {
                    "next to turn".into()
                } else {
                    format!("opposing accel ({})", at.field)
                }
            }
            Err(e) => format!("other {e}"),
        };
        *counts.entry(key).or_default() += 1;
    }
    eprintln!("{counts:?}");
    Ok(())
}

fn main() -> ocqs_core::Result<()> {
    let n = std::env::args().nth(2).and_then(|s| s.parse().ok());
    match std::env::args().nth(1).as_deref() {
        Some("lin-timing") => lin_timing(n.unwrap_or(60)),
        Some("categories") => categories(n.unwrap_or(20_000)),
        _ => {
            eprintln!("usage: exp_strict_tallies lin-timing|categories [N]");
            Ok(())
        }
    }
}
