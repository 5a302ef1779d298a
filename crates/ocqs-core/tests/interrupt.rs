//! Cancellation through `ocqs_core::interrupt` (its own test binary: the flag is process-wide, so
//! no other test may run beside these). Issue 17: Ctrl-C was ignored while the engine ran.

use ocqs_core::task::LimitsSpec;
use ocqs_core::{interrupt, plan, plan_many, Error, Method, PathMode, PlanOptions, Task, TaskSpec};
use std::sync::Mutex;
use std::time::Duration;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// A constrained task long enough (many seconds) that a plan is still running when stopped.
fn long_task(n_via: usize) -> Task {
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut row = [0.0f64; 6];
    let via: Vec<Vec<f64>> = (0..n_via)
        .map(|_| {
            for q in row.iter_mut() {
                *q += 80.0 * next() - 40.0;
            }
            row.to_vec()
        })
        .collect();
    Task::new(TaskSpec {
        angle_unit: "deg".into(),
        via_points: via,
        limits: LimitsSpec {
            velocity: vec![100.0, 95.0, 100.0, 150.0, 130.0, 110.0],
            acceleration: vec![45.0, 40.0, 75.0, 70.0, 90.0, 80.0],
            jerk: vec![60.0, 60.0, 55.0, 70.0, 75.0, 70.0],
            ..LimitsSpec::default()
        },
        ..TaskSpec::default()
    })
    .unwrap()
}

fn options(method: Method, path: PathMode) -> PlanOptions {
    PlanOptions::new(method, path)
}

#[test]
fn a_pending_request_stops_every_method_and_clearing_it_lets_them_run() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let task = long_task(6);
    interrupt::request();
    for method in [Method::Paper, Method::Strict, Method::Lin1983] {
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            let r = plan(&task, &options(method, path));
            assert!(matches!(r, Err(Error::Interrupted)), "{method:?} {path:?}");
        }
    }
    let many = plan_many(
        &[task.clone(), task.clone()],
        &options(Method::Strict, PathMode::Constrained),
    );
    assert!(many.iter().all(|r| matches!(r, Err(Error::Interrupted))));
    interrupt::clear();
    assert!(plan(&task, &options(Method::Strict, PathMode::Constrained)).is_ok());
}

/// A request from another thread while the constrained strict planner runs ends it with `Interrupted`, not an error of its own words nor a result.
#[test]
fn a_request_mid_plan_ends_it_with_interrupted() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    interrupt::clear();
    let task = long_task(200);
    // how long the plan takes uninterrupted on this machine, so the requests land inside it
    let start = std::time::Instant::now();
    assert!(plan(&task, &options(Method::Strict, PathMode::Constrained)).is_ok());
    let full_ms = start.elapsed().as_millis() as u64;
    for delay_ms in [full_ms / 20, full_ms / 4, full_ms / 2] {
        let t = task.clone();
        let worker = std::thread::spawn(move || {
            let start = std::time::Instant::now();
            let r = plan(&t, &options(Method::Strict, PathMode::Constrained));
            (r.map(|p| p.duration), start.elapsed())
        });
        std::thread::sleep(Duration::from_millis(delay_ms));
        let asked = std::time::Instant::now();
        interrupt::request();
        let (r, ran) = worker.join().unwrap();
        let stop = asked.elapsed();
        interrupt::clear();
        eprintln!(
            "stop requested after {delay_ms} ms of a {full_ms} ms plan: ran {ran:?}, \
             stopped {stop:?} after the request"
        );
        assert!(
            matches!(r, Err(Error::Interrupted)),
            "after {delay_ms} ms: {r:?} (ran {ran:?}: is the task long enough?)"
        );
    }
}
