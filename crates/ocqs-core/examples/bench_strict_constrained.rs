//! Measurements of the constrained strict planner (not a test): the PUMA 600 time and speed, the
//! gap to the floors (jerk floor; constrained floor, `bounds::constrained`) over a deterministic
//! random suite, and the speed on 100 via points.
//! `cargo run --release -p ocqs-core --example bench_strict_constrained [suite size] [100-via task: 0|1]`
//! (defaults 40 and 1; `0 0` times PUMA alone).

use ocqs_core::examples::puma600_kinematic_spec;
use ocqs_core::internals::plan_strict;
use ocqs_core::task::{LimitsSpec, TaskSpec};
use ocqs_core::{lower_bound, verify, PathMode, PlanOptions, Task, VerifyOptions};
use std::time::Instant;

/// A small deterministic generator (64-bit LCG, top bits), so the suite is the same every run.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn random_task(g: &mut Lcg, nj: usize, nv: usize) -> Task {
    let via = (0..nv)
        .map(|_| (0..nj).map(|_| g.range(-3.0, 3.0)).collect())
        .collect();
    let mut lim = || (0..nj).map(|_| g.range(0.1, 10.0)).collect::<Vec<f64>>();
    let (v, a, j) = (lim(), lim(), lim());
    Task::new(TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        limits: LimitsSpec {
            velocity: v,
            acceleration: a,
            jerk: j,
            ..Default::default()
        },
        ..Default::default()
    })
    .expect("valid random task")
}

fn main() {
    let opts = PlanOptions::new(ocqs_core::Method::Strict, PathMode::Constrained);
    let vopts = VerifyOptions::new(PathMode::Constrained);
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let t0 = Instant::now();
    let out = plan_strict(&task, &opts).unwrap();
    let first = t0.elapsed().as_secs_f64();
    let reps = 5;
    let t0 = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(plan_strict(&task, &opts).unwrap());
    }
    let ms = t0.elapsed().as_secs_f64() * 1e3 / reps as f64;
    let v = verify(&out.trajectory, &task, &vopts).unwrap();
    println!(
        "PUMA constrained {:.4} s (jerk floor {:.4} s, constrained floor {:.4} s), verified {}, \
         {ms:.1} ms per plan (first {:.1} ms)",
        out.trajectory.duration(),
        lower_bound(&task).jerk,
        lower_bound(&task).constrained,
        v.ok,
        first * 1e3
    );
    for (name, t) in &out.stages {
        println!("  stage {name}: {t:.4} s");
    }
    for n in &out.notes {
        println!("  note: {n}");
    }

    let size: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let mut g = Lcg(2024);
    let mut gaps = Vec::new();
    let mut gaps_c = Vec::new();
    let (mut failed, mut below) = (0, 0);
    let t0 = Instant::now();
    for _ in 0..size {
        let nj = 1 + (g.next() * 7.0) as usize;
        let nv = 2 + (g.next() * 11.0) as usize;
        let task = random_task(&mut g, nj.min(7), nv.min(12));
        match plan_strict(&task, &opts) {
            Ok(o) => {
                let ok = verify(&o.trajectory, &task, &vopts).unwrap().ok;
                if !ok {
                    failed += 1;
                }
                let b = lower_bound(&task);
                let t = o.trajectory.duration();
                if t < b.constrained * (1.0 - 1e-9) {
                    below += 1;
                }
                gaps.push(t / b.jerk - 1.0);
                gaps_c.push(t / b.constrained - 1.0);
            }
            Err(_) => failed += 1,
        }
    }
    let suite_ms = t0.elapsed().as_secs_f64() * 1e3 / size as f64;
    println!(
        "random suite ({size} tasks, 1-7 joints, 2-12 via points): failures {failed}, \
         below the constrained floor {below}, {suite_ms:.1} ms per plan"
    );
    for (name, g) in [
        ("jerk floor", &mut gaps),
        ("constrained floor", &mut gaps_c),
    ] {
        if g.is_empty() {
            continue;
        }
        g.sort_by(f64::total_cmp);
        let q = |f: f64| g[((g.len() - 1) as f64 * f).round() as usize] * 100.0;
        println!(
            "  gap to the {name}: p10 {:.2} %, quartiles {:.2} / {:.2} / {:.2} %, p90 {:.2} %, max {:.2} %",
            q(0.1),
            q(0.25),
            q(0.5),
            q(0.75),
            q(0.9),
            q(1.0)
        );
    }

    if std::env::args().nth(2).as_deref() == Some("0") {
        return;
    }
    let mut g = Lcg(7);
    let big = random_task(&mut g, 6, 100);
    let t0 = Instant::now();
    let o = plan_strict(&big, &opts).unwrap();
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    println!(
        "100 via points, 6 joints: {:.3} s (jerk floor {:.3} s, constrained floor {:.3} s), {ms:.0} ms, verified {}",
        o.trajectory.duration(),
        lower_bound(&big).jerk,
        lower_bound(&big).constrained,
        verify(&o.trajectory, &big, &vopts).unwrap().ok
    );
}
