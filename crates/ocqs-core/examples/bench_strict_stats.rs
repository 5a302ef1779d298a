//! Measurements of the strict planner (not a test: the numbers of `docs/strict.md`; the output
//! is kept in `benches/results/strict_stats.txt`).
//!
//! `cargo run --release -p ocqs-core --example bench_strict_stats [n] [n_single] [n_c] [n_c_single]
//! [max_via_c]` (`max_via_c`: the constrained suite takes the first `n_c` tasks with at most that
//! many via points; `STRICT_STATS_SUITES_ONLY=1`: the random suites alone, no timings).
//! Every `Infeasible` is classified by the independent boundary test
//! (`strict::boundary::obstruction`): genuine, or a planner limitation.
//!
//! 1. Both path modes over seeded random tasks (`n`, default 2000, unconstrained; the first
//!    `n_c`, default `n`, constrained) (joints 1–7, via points
//!    2–50, limits log-uniform over two orders of magnitude, a third with nonzero boundary
//!    velocities), each through [`ocqs_core::plan`] (so every output is verified): counts
//!    ok / infeasible / failed check, the gap to the jerk floor and to the velocity–acceleration
//!    floor (min, p10, median, p90, max), plans per second with rayon (all tasks) and on one
//!    thread (the first `n_single`, default 500; constrained `n_c_single`, default 100).
//! 2. Release time per PUMA 600 plan (both modes; kinematic, Table 2 torque, joint 1 at 3 N·m;
//!    planner alone and `plan` with its verification incl. torque at 1 kHz), and a 100-via task.
//!
//! `OCQS_STATS_PATHS=unconstrained` (or `constrained`) limits every part to that path mode (the
//! constrained timings take about a minute).

use ocqs_core::examples::{puma600_kinematic_spec, puma600_spec};
use ocqs_core::internals::{obstruction, plan_strict};
use ocqs_core::{lower_bound, plan, Method, PathMode, PlanOptions, Task};
use rayon::prelude::*;
use std::time::Instant;

#[path = "support/tasks.rs"]
mod tasks;
use tasks::strict_suite;

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn opts(path: PathMode) -> PlanOptions {
    PlanOptions::new(Method::Strict, path)
}

/// Median wall time of `reps` calls (seconds).
fn time_it(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut ts: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    ts.sort_by(f64::total_cmp);
    ts[ts.len() / 2]
}

/// One random task of the suite, and whether its boundary velocities are nonzero.
struct Case {
    task: Task,
    moving: bool,
}

fn suite(n: usize) -> Vec<Case> {
    strict_suite(n)
        .into_iter()
        .map(|(spec, moving)| Case {
            task: Task::new(spec).expect("random task is valid"),
            moving,
        })
        .collect()
}

/// What became of one task.
enum Outcome {
    /// Verified: (gap to the jerk floor, gap to the v+a floor), relative.
    Ok(f64, f64),
    /// `Error::Infeasible` that is not an internal failure (a boundary state that cannot be met),
    /// and whether the independent test (`strict::boundary::obstruction`) confirms it.
    Infeasible(String, bool),
    /// Planned but the verifier rejects it, or an internal check failure.
    FailedCheck(String),
    /// Planned below the jerk floor (a bug in the planner or the floor).
    BelowFloor(f64),
}

fn outcome(task: &Task, path: PathMode) -> Outcome {
    match plan(task, &opts(path)) {
        Ok(r) if !r.verification.ok => {
            Outcome::FailedCheck(format!("{:?}", r.verification.violations.first()))
        }
        Ok(r) => {
            let g = r.duration / r.bounds.jerk - 1.0;
            // the floor is a certificate (rounding margin included): no tolerance
            if r.duration < r.bounds.jerk {
                Outcome::BelowFloor(g)
            } else {
                Outcome::Ok(g, r.duration / r.bounds.velocity_acceleration - 1.0)
            }
        }
        Err(e) => {
            let s = format!("{e}");
            if s.contains("internal") {
                Outcome::FailedCheck(s)
            } else {
                Outcome::Infeasible(s, obstruction(task).is_some())
            }
        }
    }
}

fn dist(name: &str, g: &mut [f64]) {
    g.sort_by(f64::total_cmp);
    println!(
        "  {name:26} n {:5}  min {:7.3} %  p10 {:7.3} %  median {:7.3} %  p90 {:7.3} %  max {:8.3} %",
        g.len(),
        100.0 * quantile(g, 0.0),
        100.0 * quantile(g, 0.1),
        100.0 * quantile(g, 0.5),
        100.0 * quantile(g, 0.9),
        100.0 * quantile(g, 1.0),
    );
}

fn random_suite(path: PathMode, n_tasks: usize, n_single: usize, max_via: usize) {
    // the first `n_tasks` tasks of the suite with at most `max_via` via points
    let cases: Vec<Case> = if max_via >= 50 {
        suite(n_tasks)
    } else {
        suite(2000)
            .into_iter()
            .filter(|c| c.task.n_via() <= max_via)
            .take(n_tasks)
            .collect()
    };
    let n_tasks = cases.len();
    let n_single = n_single.min(n_tasks);
    let threads = rayon::current_num_threads();
    {
        let t0 = Instant::now();
        let res: Vec<Outcome> = cases.par_iter().map(|c| outcome(&c.task, path)).collect();
        let par = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        for c in &cases[..n_single] {
            let _ = outcome(&c.task, path);
        }
        let single = t0.elapsed().as_secs_f64();
        let (mut ok, mut inf, mut bad, mut below, mut genuine) = (0, 0, 0, 0, 0);
        let (mut gj, mut gj_still, mut gj_moving, mut gva) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut reasons: std::collections::BTreeMap<String, usize> = Default::default();
        let mut bad_examples = Vec::new();
        let mut limitations = Vec::new();
        for (i, (c, o)) in cases.iter().zip(&res).enumerate() {
            match o {
                Outcome::Ok(j, va) => {
                    ok += 1;
                    gj.push(*j);
                    gva.push(*va);
                    if c.moving {
                        gj_moving.push(*j)
                    } else {
                        gj_still.push(*j)
                    }
                }
                Outcome::Infeasible(s, confirmed) => {
                    inf += 1;
                    if *confirmed {
                        genuine += 1;
                    } else if limitations.len() < 5 {
                        limitations.push(format!("task {i}: {s}"));
                    }
                    let key: String = s.split(':').take(2).collect::<Vec<_>>().join(":");
                    let key = format!(
                        "{key} [{}]",
                        if *confirmed {
                            "genuine"
                        } else {
                            "planner limitation"
                        }
                    );
                    *reasons.entry(key).or_default() += 1;
                }
                Outcome::FailedCheck(s) => {
                    bad += 1;
                    if bad_examples.len() < 3 {
                        bad_examples.push(format!("task {i}: {s}"));
                    }
                }
                Outcome::BelowFloor(g) => {
                    below += 1;
                    if bad_examples.len() < 3 {
                        bad_examples.push(format!("below the jerk floor by {g}"));
                    }
                }
            }
        }
        println!(
            "== strict {}, {n_tasks} random tasks (joints 1-7, via 2-{}, {} with moving boundary) ==",
            path.as_str(),
            max_via.min(50),
            cases.iter().filter(|c| c.moving).count()
        );
        println!(
            "ok (verified) {ok}   infeasible {inf} (genuine {genuine}, planner limitation {})   \
             failed check {bad}   below floor {below}",
            inf - genuine
        );
        for (k, n) in &reasons {
            println!("  infeasible {n:5}  {k}");
        }
        for s in &bad_examples {
            println!("  failed: {s}");
        }
        for s in &limitations {
            println!("  limitation: {s}");
        }
        println!("gap to the jerk floor (duration / floor - 1):");
        dist("all verified", &mut gj);
        dist("zero boundary velocity", &mut gj_still);
        dist("moving boundary", &mut gj_moving);
        println!("gap to the velocity-acceleration floor:");
        dist("all verified", &mut gva);
        println!(
            "speed (plan + verify): rayon {threads} threads {:.1} plans/s ({n_tasks} tasks, {:.2} s); \
             single thread {:.1} plans/s (first {n_single} tasks, {:.2} s)\n",
            n_tasks as f64 / par,
            par,
            n_single as f64 / single,
            single
        );
    }
}

/// The path modes to measure (`OCQS_STATS_PATHS`, default both).
fn paths() -> Vec<PathMode> {
    match std::env::var("OCQS_STATS_PATHS").as_deref() {
        Ok("unconstrained") => vec![PathMode::Unconstrained],
        Ok("constrained") => vec![PathMode::Constrained],
        _ => vec![PathMode::Unconstrained, PathMode::Constrained],
    }
}

fn main() {
    let arg = |i: usize, d: usize| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let n = arg(1, 2000);
    if std::env::var_os("STRICT_STATS_SUITES_ONLY").is_some() {
        // the random suites alone (e.g. the boundary classification): no timings
        random_suite(PathMode::Unconstrained, n, arg(2, 500), 50);
        random_suite(PathMode::Constrained, arg(3, n), arg(4, 100), arg(5, 50));
        return;
    }
    println!("== release timings (median of repeats; planner only, then plan() with verify) ==");
    for (name, spec) in [
        ("PUMA kinematic", puma600_kinematic_spec()),
        ("PUMA + robot, Table 2 torque", puma600_spec()),
        ("PUMA + robot, joint-1 3 N·m", {
            let mut s = puma600_spec();
            if let Some(t) = s.limits.torque.as_mut() {
                t[0] = 3.0;
            }
            s
        }),
    ] {
        let task = Task::new(spec).unwrap();
        for path in paths() {
            let o = opts(path);
            let res = plan(&task, &o);
            let (d, ok) = res
                .as_ref()
                .map(|r| (r.duration, r.verification.ok))
                .unwrap_or((f64::NAN, false));
            let reps = 11;
            let tp = time_it(reps, || {
                let _ = plan_strict(&task, &o);
            });
            let tv = time_it(reps, || {
                let _ = plan(&task, &o);
            });
            println!(
                "{name:30} {:13}: {d:.4} s, verified {ok}; planner {:.2} ms, plan+verify {:.2} ms",
                path.as_str(),
                1e3 * tp,
                1e3 * tv
            );
        }
    }
    let task = Task::new(tasks::hundred_via_task()).unwrap();
    let b0 = Instant::now();
    let b = lower_bound(&task);
    let tb = b0.elapsed().as_secs_f64();
    println!(
        "100-via task (6 joints): floors v/a {:.4} s, jerk {:.4} s ({:.2} ms)",
        b.velocity_acceleration,
        b.jerk,
        1e3 * tb
    );
    for path in paths() {
        let o = opts(path);
        // the constrained portfolio's spline member is slow here: one timed `plan` call only
        let tp = match path {
            PathMode::Unconstrained => time_it(5, || {
                let _ = plan_strict(&task, &o);
            }),
            PathMode::Constrained => f64::NAN,
        };
        let t0 = Instant::now();
        let res = plan(&task, &o);
        let tv = t0.elapsed().as_secs_f64();
        match res {
            Ok(r) => println!(
                "100-via {:13}: {:.4} s (gap {:.3} %), verified {}; planner {:.2} ms, plan+verify {:.2} ms",
                path.as_str(),
                r.duration,
                100.0 * (r.duration / b.jerk - 1.0),
                r.verification.ok,
                1e3 * tp,
                1e3 * tv
            ),
            Err(e) => println!("100-via {:13}: {e}; {:.2} ms", path.as_str(), 1e3 * tv),
        }
    }
    println!();
    if n == 0 {
        return;
    }
    for path in paths() {
        match path {
            PathMode::Unconstrained => random_suite(path, n, arg(2, 500), 50),
            PathMode::Constrained => random_suite(path, arg(3, n), arg(4, 100), arg(5, 50)),
        }
    }
}
