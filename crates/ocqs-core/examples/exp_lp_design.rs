//! Manual experiments and measurements of the constrained strict planner's LP design
//! (`docs/strict.md` §4b), formerly ignored `zz_*` tests. Not timed tests: each prints what it
//! measures. Random tasks come from the shared seeded generator of `support/tasks.rs`.
//!
//! `cargo run --release -p ocqs-core --example exp_lp_design -- EXPERIMENT`, with EXPERIMENT one of
//! - `trace`: the LP design on PUMA 600 from the Lin 1983 intervals (`START=guess|profile|uniform`
//!   for other starts), options `K` (pieces) and `M` (budget); `OCQS_LP_TRACE=1` prints every
//!   trust-region step;
//! - `bench`: the constrained portfolio on PUMA 600 and a seeded random 20-via, 6-joint task:
//!   times, wall clock, the verifier's verdict (`K`, `M` as above);
//! - `members`: wall time of each portfolio member on PUMA 600;
//! - `multistart`: the LP design from `N` random start durations (the Lin 1983 intervals times
//!   `exp(U(−S, S))` per segment), to see whether other basins of the outer problem exist;
//! - `seed`: the LP design from the Lin 1983 intervals vs from the unconstrained plan's
//!   binding joint, on `N` seeded random tasks.

#[path = "support/tasks.rs"]
mod tasks;

use ocqs_core::internals::{
    exact_continuity, plan_constrained_portfolio_with, plan_lin1983, plan_lp_design,
    plan_profile_design, plan_unconstrained, strict_check, via_intervals, LpOptions,
};
use ocqs_core::{lower_bound, verify, PathMode, Task, VerifyOptions};
use rayon::prelude::*;
use std::time::Instant;
use tasks::{random_task, Rng};

fn env<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn puma() -> Task {
    Task::new(ocqs_core::examples::puma600_kinematic_spec()).expect("the paper's task")
}

fn lp_options() -> LpOptions {
    let d = LpOptions::default();
    LpOptions {
        pieces: env("K", d.pieces),
        budget: env("M", d.budget),
    }
}

fn trace() -> ocqs_core::Result<()> {
    let task = puma();
    let lin = plan_lin1983(&task)?;
    let h_lin = via_intervals(&lin.trajectory);
    let h0: Option<Vec<f64>> = match std::env::var("START").unwrap_or_default().as_str() {
        "guess" => None,
        "profile" => Some(via_intervals(
            &plan_profile_design(&task, Some(&lin.trajectory))?.trajectory,
        )),
        "uniform" => Some(vec![1.0; h_lin.len()]),
        _ => Some(h_lin),
    };
    eprintln!("start {h0:?}");
    let out = plan_lp_design(&task, h0.as_deref(), &lp_options())?;
    eprintln!("final h {:?}", via_intervals(&out.trajectory));
    eprintln!("{:?}", out.stages);
    strict_check(&out.trajectory, &task, true)
}

fn bench() -> ocqs_core::Result<()> {
    let random = Task::new(random_task(&mut Rng(2024), 6, 20, false))?;
    let vopts = VerifyOptions::new(PathMode::Constrained);
    for (name, task) in [("PUMA 600", &puma()), ("random 20 via, 6 joints", &random)] {
        let t0 = Instant::now();
        let out = plan_constrained_portfolio_with(task, &lp_options())?;
        let wall = t0.elapsed().as_secs_f64();
        strict_check(&out.trajectory, task, true)?;
        let ok = verify(&out.trajectory, task, &vopts)?.ok;
        eprintln!(
            "{name}: {:.4} s (jerk floor {:.4} s), verified {ok}, {wall:.2} s wall; {:?}",
            out.trajectory.duration(),
            lower_bound(task).jerk,
            out.notes
        );
        for (s, t) in &out.stages {
            eprintln!("  {s}: {t:.4}");
        }
    }
    Ok(())
}

fn members() -> ocqs_core::Result<()> {
    let task = puma();
    let reps = 5;
    let mean = |t0: Instant| t0.elapsed().as_secs_f64() / reps as f64;
    for _ in 0..2 {
        let t0 = Instant::now();
        let mut lin = None;
        for _ in 0..reps {
            lin = Some(plan_lin1983(&task)?);
        }
        let t_lin = mean(t0);
        let lin = lin.expect("planned");
        let t0 = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(plan_profile_design(&task, Some(&lin.trajectory))?);
        }
        let t_prof = mean(t0);
        let h0 = via_intervals(&lin.trajectory);
        let t0 = Instant::now();
        let mut out = None;
        for _ in 0..reps {
            out = Some(plan_lp_design(&task, Some(&h0), &LpOptions::default())?);
        }
        let t_lp = mean(t0);
        let out = out.expect("planned");
        let t0 = Instant::now();
        for _ in 0..reps {
            let e = exact_continuity(&out.trajectory, &task)?;
            strict_check(&e, &task, true)?;
        }
        let t_pol = mean(t0);
        eprintln!(
            "Lin 1983 {:.1} ms, profile design {:.1} ms, LP design {:.1} ms ({:.4} s, {:?}), \
             polish + check {:.2} ms",
            t_lin * 1e3,
            t_prof * 1e3,
            t_lp * 1e3,
            out.trajectory.duration(),
            out.notes,
            t_pol * 1e3
        );
    }
    Ok(())
}

fn multistart() -> ocqs_core::Result<()> {
    let task = puma();
    let h_lin = via_intervals(&plan_lin1983(&task)?.trajectory);
    let (n, s): (usize, f64) = (env("N", 30), env("S", 0.7));
    let opts = lp_options();
    let mut rng = Rng(77);
    let starts: Vec<Vec<f64>> = (0..n)
        .map(|_| h_lin.iter().map(|h| h * rng.uniform(-s, s).exp()).collect())
        .collect();
    let res: Vec<(usize, f64, Vec<f64>)> = starts
        .par_iter()
        .enumerate()
        .map(|(i, h0)| match plan_lp_design(&task, Some(h0), &opts) {
            Ok(o) => (i, o.trajectory.duration(), via_intervals(&o.trajectory)),
            Err(_) => (i, f64::NAN, vec![]),
        })
        .collect();
    for (i, tot, h) in &res {
        let hs: Vec<String> = h.iter().map(|x| format!("{x:.3}")).collect();
        eprintln!("start {i:2}: total {tot:.4} s, h [{}]", hs.join(", "));
    }
    let best = res.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    eprintln!("lin start h {h_lin:?}; best {best:.4} s");
    Ok(())
}

fn seed() -> ocqs_core::Result<()> {
    let n: usize = env("N", 20);
    let mut rng = Rng(99);
    let tasks: Vec<Task> = (0..n)
        .map(|_| {
            let (nj, nv) = (rng.int(1, 6), rng.int(3, 12));
            Task::new(random_task(&mut rng, nj, nv, false))
        })
        .collect::<ocqs_core::Result<_>>()?;
    let rows: Vec<String> = tasks
        .par_iter()
        .enumerate()
        .map(|(i, task)| {
            let opts = LpOptions::default();
            let lin = plan_lin1983(task).expect("Lin 1983 plans rest boundaries");
            let h_lin = via_intervals(&lin.trajectory);
            let un = plan_unconstrained(task).expect("the unconstrained planner plans it");
            let vt = un.trajectory.via_times();
            let time = |j: usize| un.table[j].minimized_time.unwrap_or(0.0);
            let bind = (0..task.n_joints())
                .max_by(|&x, &y| time(x).total_cmp(&time(y)))
                .expect("a joint");
            let h_un: Vec<f64> = (0..task.n_via() - 1)
                .map(|s| (vt[s + 1][bind] - vt[s][bind]).max(1e-3))
                .collect();
            let total = |h: &[f64]| {
                plan_lp_design(task, Some(h), &opts).map_or(f64::NAN, |o| o.trajectory.duration())
            };
            let (a, b) = (total(&h_lin), total(&h_un));
            format!(
                "task {i:2} ({} joints, {} via): from Lin {a:.4}, from unconstrained {b:.4} \
                 ({:+.2} %), unconstrained plan {:.4}, constrained floor {:.4}",
                task.n_joints(),
                task.n_via(),
                100.0 * (b / a - 1.0),
                un.trajectory.duration(),
                lower_bound(task).constrained
            )
        })
        .collect();
    for r in rows {
        eprintln!("{r}");
    }
    Ok(())
}

fn main() -> ocqs_core::Result<()> {
    match std::env::args().nth(1).as_deref() {
        Some("trace") => trace(),
        Some("bench") => bench(),
        Some("members") => members(),
        Some("multistart") => multistart(),
        Some("seed") => seed(),
        _ => {
            eprintln!("usage: exp_lp_design trace|bench|members|multistart|seed");
            Ok(())
        }
    }
}
