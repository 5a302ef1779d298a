//! The full-space constrained design against the constrained portfolio of today (LP design,
//! profile design, Lin 1983) on the first tasks of the `strict_stats` suite with at most 20 via
//! points (measurement, not a test).
//!
//! `cargo run --release -p ocqs-core --example bench_nlp_suite -- [tasks] [baseline file]`
//! The baseline's durations are computed once and cached in the file (default
//! `target/nlp_suite_baseline.txt`): the portfolio takes minutes. `DUMP=file` writes each
//! task's design duration and iterations. `PRODUCT=1` measures `plan()` with the strict
//! constrained defaults instead of the design alone.

#[path = "support/tasks.rs"]
mod tasks;

use ocqs_core::internals::{plan_constrained_portfolio, plan_nlp, NlpOptions};
use ocqs_core::{lower_bound, plan, verify, Method, PathMode, PlanOptions, Task, VerifyOptions};
use rayon::prelude::*;
use std::time::Instant;
use tasks::strict_suite;

fn main() {
    // ROUNDS=r: refinement rounds of the design (default NlpOptions's)
    let mut opts = NlpOptions::default();
    if let Some(r) = std::env::var("ROUNDS").ok().and_then(|s| s.parse().ok()) {
        opts.rounds = r;
    }
    // PIECES=k: pieces per joint and segment of the first grid
    if let Some(k) = std::env::var("PIECES").ok().and_then(|s| s.parse().ok()) {
        opts.pieces = k;
    }
    let n: usize = std::env::args().nth(1).map_or(300, |s| s.parse().unwrap());
    let file = std::env::args()
        .nth(2)
        .unwrap_or_else(|| "target/nlp_suite_baseline.txt".into());
    let cases: Vec<(Task, bool)> = strict_suite(2000)
        .into_iter()
        .map(|(s, m)| (Task::new(s).unwrap(), m))
        .filter(|(t, _)| t.n_via() <= 20)
        .take(n)
        .collect();
    if let Some(i) = std::env::var("ONLY")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
    {
        let t = &cases[i].0;
        eprintln!("task {i}: {:?}", t.spec());
        if std::env::var_os("PRODUCT").is_some() {
            let r = plan(t, &PlanOptions::new(Method::Strict, PathMode::Constrained));
            eprintln!("{:?}", r.map(|o| (o.duration, o.verification.ok, o.notes)));
            return;
        }
        let r = plan_nlp(t, None, &NlpOptions::default());
        eprintln!("{:?}", r.map(|o| (o.trajectory.duration(), o.notes)));
        return;
    }
    let baseline: Vec<f64> = match std::fs::read_to_string(&file) {
        Ok(text) if text.lines().count() >= cases.len() => text
            .lines()
            .map(|l| l.trim().parse().unwrap_or(f64::NAN))
            .collect(),
        _ => {
            let t0 = Instant::now();
            let b: Vec<f64> = cases
                .par_iter()
                .map(|(t, _)| {
                    plan_constrained_portfolio(t).map_or(f64::NAN, |o| o.trajectory.duration())
                })
                .collect();
            eprintln!("baseline: {:.1} s", t0.elapsed().as_secs_f64());
            let text: String = b.iter().map(|x| format!("{x:.12}\n")).collect();
            std::fs::write(&file, text).expect("write the baseline cache");
            b
        }
    };
    let vopts = VerifyOptions::new(PathMode::Constrained);
    // PRODUCT=1: `plan()` with the strict constrained defaults (the design's fallbacks and, on
    // one joint, the unconstrained planner included) instead of the design alone
    let product = std::env::var_os("PRODUCT").is_some();
    let popts = PlanOptions::new(Method::Strict, PathMode::Constrained);
    let t0 = Instant::now();
    let res: Vec<(Result<f64, String>, f64, usize)> = cases
        .iter()
        .map(|(t, _)| {
            let t1 = Instant::now();
            if product {
                let r = plan(t, &popts);
                let dt = t1.elapsed().as_secs_f64();
                return match r {
                    Ok(o) if o.verification.ok => (Ok(o.duration), dt, 0),
                    Ok(o) => (Err(format!("verification: {}", o.verification)), dt, 0),
                    Err(e) => (Err(e.to_string()), dt, 0),
                };
            }
            let r = plan_nlp(t, None, &opts);
            let dt = t1.elapsed().as_secs_f64();
            match r {
                Ok(o) => {
                    let v = verify(&o.trajectory, t, &vopts).unwrap();
                    let it: usize = o.notes[0]
                        .split_whitespace()
                        .nth(2)
                        .and_then(|s| s.parse().ok())
                        .unwrap_or(0);
                    if v.ok {
                        (Ok(o.trajectory.duration()), dt, it)
                    } else {
                        (Err(format!("verification: {v}")), dt, it)
                    }
                }
                Err(e) => (Err(e.to_string()), dt, 0),
            }
        })
        .collect();
    let wall = t0.elapsed().as_secs_f64();
    // DUMP=file: every task's design duration (NaN when it failed) and iterations, to compare
    // two versions of the design task by task
    if let Some(path) = std::env::var_os("DUMP") {
        let text: String = res
            .iter()
            .map(|(r, _, it)| format!("{:.12} {it}\n", r.as_ref().map_or(f64::NAN, |d| *d)))
            .collect();
        std::fs::write(path, text).expect("write the dump");
    }
    let (mut ok, mut fail, mut below, mut worse) = (0, 0, 0, 0);
    let mut rel = Vec::new();
    for (i, ((t, moving), (r, dt, it))) in cases.iter().zip(&res).enumerate() {
        let floor = lower_bound(t).constrained;
        match r {
            Ok(d) => {
                ok += 1;
                if *d < floor {
                    below += 1;
                }
                let b = baseline[i];
                let g = (d / b - 1.0) * 100.0;
                if b.is_finite() {
                    rel.push(g);
                    if g > 0.1 {
                        worse += 1;
                        println!(
                            "task {i}: {} joints, {} via{}: nlp {d:.6} vs portfolio {b:.6} ({g:+.3} %), {dt:.3} s, {it} it",
                            t.n_joints(),
                            t.n_via(),
                            if *moving { ", moving" } else { "" }
                        );
                    }
                }
            }
            Err(e) => {
                fail += 1;
                println!(
                    "task {i}: {} joints, {} via: FAILED {e}",
                    t.n_joints(),
                    t.n_via()
                );
            }
        }
    }
    rel.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let q = |p: f64| rel[((rel.len() - 1) as f64 * p).round() as usize];
    println!(
        "{} tasks: {ok} verified, {fail} failed, {below} below the constrained floor, {worse} more than +0.1 % slower than the portfolio",
        cases.len()
    );
    if !rel.is_empty() {
        println!(
            "nlp vs portfolio (%): min {:+.3} p10 {:+.3} median {:+.3} p90 {:+.3} max {:+.3}",
            q(0.0),
            q(0.1),
            q(0.5),
            q(0.9),
            q(1.0)
        );
    }
    let iterations: usize = res.iter().map(|r| r.2).sum();
    println!("interior-point iterations: {iterations} in all");
    let mut times: Vec<f64> = res.iter().map(|r| r.1).collect();
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "nlp wall {wall:.1} s on one thread; per plan median {:.1} ms, max {:.1} ms",
        times[times.len() / 2] * 1e3,
        times[times.len() - 1] * 1e3
    );
}
