//! Criterion benchmarks of the hot paths: `cargo bench -p ocqs-core` (HTML in target/criterion).
//!
//! spline solve (24 knots and a curve up to 10^5), a whole plan per method on the paper's case,
//! the verifier, RNEA per state and batched, floors; the strict unconstrained planner alone
//! (PUMA kinematic, PUMA with Table 2 torque limits incl. its 1 kHz torque stage, the 100-via
//! task of `bench_strict_stats`) and `plan()` with the verifier.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use ocqs_core::dynamics::RneaWorkspace;
use ocqs_core::examples::{puma600_kinematic_spec, puma600_spec};
use ocqs_core::internals::plan_strict;
use ocqs_core::spline::{clamped_cubic_spline, ClampedBoundary};
use ocqs_core::verify::VerifyOptions;
use ocqs_core::{lower_bound, plan, verify, Method, PathMode, PlanOptions, Robot, Task};
use std::hint::black_box;

#[path = "../examples/support/tasks.rs"]
mod tasks;

fn knots(m: usize) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..m)
        .map(|i| i as f64 * 0.5 + 0.01 * ((i * 7) % 5) as f64)
        .collect();
    let p: Vec<f64> = (0..m).map(|i| ((i as f64) * 0.7).sin()).collect();
    (t, p)
}

fn splines(c: &mut Criterion) {
    let mut g = c.benchmark_group("clamped_spline");
    for m in [24usize, 100, 1_000, 10_000, 100_000] {
        let (t, p) = knots(m);
        g.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter(|| {
                clamped_cubic_spline(black_box(&t), black_box(&p), &ClampedBoundary::default())
                    .unwrap()
            })
        });
    }
    g.finish();
}

fn plans(c: &mut Criterion) {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let mut g = c.benchmark_group("plan_puma600");
    g.sample_size(20);
    for (method, path) in [
        (Method::Paper, PathMode::Unconstrained),
        (Method::Paper, PathMode::Constrained),
        (Method::Strict, PathMode::Unconstrained),
        (Method::Strict, PathMode::Constrained),
        (Method::Lin1983, PathMode::Constrained),
    ] {
        let opts = PlanOptions::new(method, path);
        if plan(&task, &opts).is_err() {
            continue;
        }
        g.bench_function(format!("{}_{}", method.as_str(), path.as_str()), |b| {
            b.iter(|| plan(black_box(&task), &opts).unwrap())
        });
    }
    g.finish();
}

fn strict_unconstrained(c: &mut Criterion) {
    let opts = PlanOptions::new(Method::Strict, PathMode::Unconstrained);
    let mut g = c.benchmark_group("strict_unconstrained");
    g.sample_size(20);
    for (name, spec) in [
        ("puma600_kinematic", puma600_kinematic_spec()),
        ("puma600_torque_1khz", puma600_spec()),
        ("via100_6joints", tasks::hundred_via_task()),
    ] {
        let task = Task::new(spec).unwrap();
        g.bench_function(format!("planner_{name}"), |b| {
            b.iter(|| plan_strict(black_box(&task), &opts).unwrap())
        });
        g.bench_function(format!("plan_verified_{name}"), |b| {
            b.iter(|| plan(black_box(&task), &opts).unwrap())
        });
    }
    g.finish();
}

fn verifier(c: &mut Criterion) {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let opts = PlanOptions::new(Method::Lin1983, PathMode::Constrained);
    let traj = plan(&task, &opts).unwrap().trajectory;
    let vo = VerifyOptions::new(PathMode::Constrained);
    c.bench_function("verify_puma600_no_torque", |b| {
        b.iter(|| verify(black_box(&traj), &task, &vo).unwrap())
    });
    let with_robot = Task::new(puma600_spec()).unwrap();
    let mut g = c.benchmark_group("verify_torque");
    g.sample_size(10);
    g.bench_function("verify_puma600_torque_1khz", |b| {
        b.iter(|| verify(black_box(&traj), &with_robot, &vo).unwrap())
    });
    g.finish();
    c.bench_function("lower_bound_puma600", |b| {
        b.iter(|| lower_bound(black_box(&task)))
    });
}

fn dynamics(c: &mut Criterion) {
    let robot = Robot::puma600(true);
    let q = [0.1, -0.4, 0.7, 0.2, -0.3, 0.5];
    let qd = [0.3, 0.2, -0.1, 0.5, 0.4, -0.2];
    let qdd = [1.0, -0.5, 0.2, 0.3, -0.7, 0.1];
    c.bench_function("rnea_puma600_state", |b| {
        b.iter(|| robot.inverse_dynamics(black_box(&q), &qd, &qdd))
    });
    let mut ws = RneaWorkspace::new(&robot);
    let mut tau = [0.0; 6];
    c.bench_function("rnea_puma600_state_workspace", |b| {
        b.iter(|| {
            robot
                .inverse_dynamics_into(&mut ws, black_box(&q), &qd, &qdd, &mut tau)
                .unwrap()
        })
    });
    // the planner's torque scans: the joint-frame recursion (`dynamics/revolute.rs`)
    c.bench_function("rnea_puma600_state_joint_frames", |b| {
        b.iter(|| {
            robot
                .inverse_dynamics_scan_into(&mut ws, black_box(&q), &qd, &qdd, &mut tau)
                .unwrap()
        })
    });
    let k = 10_000;
    let rep = |x: &[f64; 6]| {
        (0..k)
            .flat_map(|i| x.map(|v| v + 1e-4 * i as f64))
            .collect::<Vec<f64>>()
    };
    let (qs, qds, qdds) = (rep(&q), rep(&qd), rep(&qdd));
    c.bench_function("rnea_puma600_batch_1e4", |b| {
        b.iter(|| {
            robot
                .inverse_dynamics_many(black_box(&qs), &qds, &qdds)
                .unwrap()
        })
    });
}

criterion_group!(
    benches,
    splines,
    plans,
    strict_unconstrained,
    verifier,
    dynamics
);
criterion_main!(benches);
