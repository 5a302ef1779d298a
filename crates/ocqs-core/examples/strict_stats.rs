//! Measurements of the strict planner (not a test: numbers for `docs/notes-strict-torque.md`).
//!
//! `cargo run --release -p ocqs-core --example strict_stats [n_tasks]`
//!
//! 1. Gap to the jerk floor of strict unconstrained over seeded random tasks (joints 1–7, via
//!    points 2–50, limits over two orders of magnitude, a third with nonzero boundary
//!    velocities): median, p90, max, failures by reason; every output verified.
//! 2. Release time per PUMA 600 plan (both modes, with and without the robot), per 100-via task,
//!    and the floors of a 100-via task.

use ocqs_core::bounds::lower_bound;
use ocqs_core::examples::{puma600_kinematic_spec, puma600_spec};
use ocqs_core::strict::plan_strict;
use ocqs_core::task::{BoundarySpec, LimitsSpec};
use ocqs_core::{plan, Method, PathMode, PlanOptions, Task, TaskSpec};
use std::collections::BTreeMap;
use std::time::Instant;

/// SplitMix64: a small seeded generator, so every run measures the same tasks.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next() % (hi - lo + 1) as u64) as usize
    }
    /// Log-uniform over [lo, hi]: limits spread evenly over the orders of magnitude.
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (self.uniform(lo.ln(), hi.ln())).exp()
    }
}

fn random_task(rng: &mut Rng, nj: usize, nv: usize, moving: bool) -> TaskSpec {
    let via: Vec<Vec<f64>> = (0..nv)
        .map(|_| (0..nj).map(|_| rng.uniform(-3.0, 3.0)).collect())
        .collect();
    let lim = |rng: &mut Rng| {
        (0..nj)
            .map(|_| rng.log_uniform(0.1, 10.0))
            .collect::<Vec<_>>()
    };
    let (v, a, j) = (lim(rng), lim(rng), lim(rng));
    let bnd = |rng: &mut Rng, scale: &[f64], f: f64| -> Option<Vec<f64>> {
        moving.then(|| {
            scale
                .iter()
                .map(|s| f * rng.uniform(-1.0, 1.0) * s)
                .collect()
        })
    };
    TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        limits: LimitsSpec {
            velocity: v.clone(),
            acceleration: a.clone(),
            jerk: j,
            ..Default::default()
        },
        boundary: BoundarySpec {
            start_velocity: bnd(rng, &v, 0.3),
            end_velocity: bnd(rng, &v, 0.3),
            start_acceleration: None,
            end_acceleration: None,
        },
        ..Default::default()
    }
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn opts(path: PathMode) -> PlanOptions {
    PlanOptions {
        method: Method::Strict,
        path,
        ..Default::default()
    }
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

fn main() {
    let n_tasks: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let mut rng = Rng(0x0c95_2024);
    let mut gaps = Vec::new();
    let mut gaps_still = Vec::new();
    let mut failures: BTreeMap<String, usize> = BTreeMap::new();
    let mut unverified = 0usize;
    let mut worst = (0.0, String::new());
    for i in 0..n_tasks {
        let nj = rng.int(1, 7);
        let nv = rng.int(2, 50);
        let moving = rng.int(0, 2) == 0;
        let spec = random_task(&mut rng, nj, nv, moving);
        let task = Task::new(spec).expect("random task is valid");
        match plan(&task, &opts(PathMode::Unconstrained)) {
            Ok(res) => {
                if !res.verification.ok {
                    unverified += 1;
                }
                let gap = res.duration / res.bounds.jerk - 1.0;
                if gap > worst.0 {
                    worst = (
                        gap,
                        format!("task {i}: {nj} joints, {nv} via, moving {moving}"),
                    );
                }
                gaps.push(gap);
                if !moving {
                    gaps_still.push(gap);
                }
            }
            Err(e) => {
                let key = format!("{e}")
                    .split(':')
                    .take(2)
                    .collect::<Vec<_>>()
                    .join(":");
                *failures.entry(key).or_default() += 1;
            }
        }
    }
    for g in [&mut gaps, &mut gaps_still] {
        g.sort_by(f64::total_cmp);
    }
    println!("== strict unconstrained, {n_tasks} random tasks ==");
    for (name, g) in [("all", &gaps), ("zero boundary", &gaps_still)] {
        println!(
            "{name}: planned {}  gap to jerk floor: median {:.3} %  p90 {:.3} %  max {:.3} %",
            g.len(),
            100.0 * quantile(g, 0.5),
            100.0 * quantile(g, 0.9),
            100.0 * g.last().copied().unwrap_or(f64::NAN),
        );
    }
    println!("worst: {:.3} % ({})", 100.0 * worst.0, worst.1);
    println!("verification failures: {unverified}");
    println!("failed to plan: {}", failures.values().sum::<usize>());
    for (k, n) in &failures {
        println!("  {n:5}  {k}");
    }

    println!("\n== release timings (median of repeats; planner only, then plan() with verify) ==");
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
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            let o = opts(path);
            let res = plan(&task, &o);
            let (d, ok) = res
                .as_ref()
                .map(|r| (r.duration, r.verification.ok))
                .unwrap_or((f64::NAN, false));
            let reps = 5;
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
    let mut rng = Rng(100);
    let task = Task::new(random_task(&mut rng, 6, 100, false)).unwrap();
    let b0 = Instant::now();
    let b = lower_bound(&task);
    let tb = b0.elapsed().as_secs_f64();
    println!(
        "100-via task (6 joints): floors v/a {:.4} s, jerk {:.4} s ({:.2} ms)",
        b.velocity_acceleration,
        b.jerk,
        1e3 * tb
    );
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let o = opts(path);
        let res = plan(&task, &o);
        let tp = time_it(3, || {
            let _ = plan_strict(&task, &o);
        });
        match res {
            Ok(r) => println!(
                "100-via {:13}: {:.4} s (gap {:.3} %), verified {}; planner {:.2} ms",
                path.as_str(),
                r.duration,
                100.0 * (r.duration / b.jerk - 1.0),
                r.verification.ok,
                1e3 * tp
            ),
            Err(e) => println!("100-via {:13}: {e}; {:.2} ms", path.as_str(), 1e3 * tp),
        }
    }
}
