//! Speed of the PUMA 600 inverse dynamics (a measurement, not a test):
//! `cargo run --release -p ocqs-core --example bench_rnea_speed`.

use ocqs_core::dynamics::RneaWorkspace;
use ocqs_core::Robot;
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let r = Robot::puma600(true);
    let n = r.n_joints();
    let k = 10_000;
    let state = |s: usize, j: usize, f: f64| ((s * 7 + j * 3) as f64 * f).sin();
    let q: Vec<f64> = (0..k * n).map(|i| state(i / n, i % n, 0.37)).collect();
    let qd: Vec<f64> = (0..k * n).map(|i| state(i / n, i % n, 0.11)).collect();
    let qdd: Vec<f64> = (0..k * n).map(|i| state(i / n, i % n, 0.53)).collect();

    let mut ws = RneaWorkspace::new(&r);
    let mut tau = vec![0.0; n];
    let reps = 20;
    let t0 = Instant::now();
    for _ in 0..reps {
        for s in 0..k {
            let sl = s * n..(s + 1) * n;
            r.inverse_dynamics_into(&mut ws, &q[sl.clone()], &qd[sl.clone()], &qdd[sl], &mut tau)
                .unwrap();
            black_box(&tau);
        }
    }
    let per_state = t0.elapsed().as_secs_f64() / (reps * k) as f64;
    println!("single state, workspace: {:.3} µs", per_state * 1e6);

    // the planner's torque scans: joint frames, one batch of sin/cos (`dynamics/revolute.rs`)
    let t0 = Instant::now();
    for _ in 0..reps {
        for s in 0..k {
            let sl = s * n..(s + 1) * n;
            r.inverse_dynamics_scan_into(
                &mut ws,
                &q[sl.clone()],
                &qd[sl.clone()],
                &qdd[sl],
                &mut tau,
            )
            .unwrap();
            black_box(&tau);
        }
    }
    let per_state = t0.elapsed().as_secs_f64() / (reps * k) as f64;
    println!(
        "single state, joint frames (planner scans): {:.3} µs",
        per_state * 1e6
    );

    let mut tau2 = vec![0.0; n];
    let t0 = Instant::now();
    for _ in 0..reps {
        for s in 0..k / 2 {
            let (a, b) = (2 * s * n..(2 * s + 1) * n, (2 * s + 1) * n..(2 * s + 2) * n);
            r.inverse_dynamics_scan_pair_into(
                &mut ws,
                [&q[a.clone()], &q[b.clone()]],
                [&qd[a.clone()], &qd[b.clone()]],
                [&qdd[a], &qdd[b]],
                [&mut tau, &mut tau2],
            )
            .unwrap();
            black_box((&tau, &tau2));
        }
    }
    let per_state = t0.elapsed().as_secs_f64() / (reps * k) as f64;
    println!(
        "two states at once, joint frames: {:.3} µs per state",
        per_state * 1e6
    );

    let t0 = Instant::now();
    for s in 0..k {
        let sl = s * n..(s + 1) * n;
        black_box(r.inverse_dynamics(&q[sl.clone()], &qd[sl.clone()], &qdd[sl]));
    }
    println!(
        "single state, allocating: {:.3} µs",
        t0.elapsed().as_secs_f64() / k as f64 * 1e6
    );

    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t0 = Instant::now();
        black_box(r.inverse_dynamics_many(&q, &qd, &qdd).unwrap());
        best = best.min(t0.elapsed().as_secs_f64());
    }
    println!("10^4 states batched: {:.3} ms (best of {reps})", best * 1e3);

    let t0 = Instant::now();
    for s in 0..k {
        black_box(r.mass_matrix(&q[s * n..(s + 1) * n]));
    }
    println!(
        "mass matrix: {:.3} µs",
        t0.elapsed().as_secs_f64() / k as f64 * 1e6
    );

    let poses: Vec<_> = (0..1000).map(|s| r.fk(&q[s * n..(s + 1) * n])).collect();
    let t0 = Instant::now();
    for p in &poses {
        let _ = black_box(r.ik(p));
    }
    println!(
        "ik (all solutions): {:.3} µs",
        t0.elapsed().as_secs_f64() / 1000.0 * 1e6
    );
}
