//! The strict planner at limits far from order one (issue 17, item 2): a verified plan or a
//! typed error that is not an internal one, whatever the scales; equivalent limits give the same
//! plan. The measurement over many more tasks is `examples/scale_sweep.rs` (docs/robustness.md).

#[path = "support/hostile.rs"]
mod hostile;
#[path = "../examples/support/tasks.rs"]
mod tasks;

use ocqs_core::task::LimitsSpec;
use ocqs_core::{plan, Error, Method, PathMode, PlanOptions, Task, TaskSpec};
use proptest::prelude::*;

/// The issue's two-joint task with the given limits (rad).
fn issue_task(v: f64, a: f64, j: f64) -> Task {
    Task::new(TaskSpec {
        angle_unit: "rad".into(),
        via_points: vec![vec![0.0, 0.0], vec![1.0, 2.0], vec![0.5, -1.0]],
        limits: LimitsSpec {
            velocity: vec![v, v],
            acceleration: vec![a, a],
            jerk: vec![j, j],
            ..LimitsSpec::default()
        },
        ..TaskSpec::default()
    })
    .expect("a valid task")
}

fn strict(task: &Task, path: PathMode) -> ocqs_core::PlanResult {
    let r = plan(task, &PlanOptions::new(Method::Strict, path))
        .unwrap_or_else(|e| panic!("{path:?}: {e}"));
    assert!(
        r.verification.ok,
        "{path:?}: {:?}",
        r.verification.violations.first()
    );
    r
}

/// Issue 17, item 2: the 10⁴-via unconstrained plan verifies (`VIAS=10000 PATHS=Unconstrained
/// cargo run --release -p ocqs-core --example scale_sweep -- 1 5`; docs/robustness.md, "Large
/// unconstrained tasks"): very long cruises and tens of thousands of phases. The via instants
/// were found on profile states that kept a ramp's residual acceleration through a cruise the
/// pieces hold at zero, and the pieces' naive running clock drifted from the durations' sum, so
/// the pinned last piece ended off its via value.
#[test]
fn ten_thousand_via_points_plan_verified_unconstrained() {
    let task = Task::new(tasks::random_task(&mut tasks::Rng(5), 6, 10_000, true)).unwrap();
    strict(&task, PathMode::Unconstrained);
}

/// The hostile tasks of `scale_sweep -- 300 18` whose unconstrained plans were internal errors
/// (via points missed: via instants off the pieces; position steps: pieces whose breaks round
/// an ulp off their phases at a large time, or a long cruise from far away whose end the
/// verifier could only compute to ulps of its terms), and one that a drift-free clock alone
/// broke (a phase shorter than an ulp of its start time).
#[test]
fn hostile_tasks_of_seed_18_plan_verified_unconstrained() {
    for i in [6u64, 17, 128, 192, 241, 265, 269, 299] {
        let mut rng = tasks::Rng(18 ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let mut u = || rng.uniform(0.0, 1.0);
        let task = Task::new(hostile::small_task(&mut u)).expect("a valid task");
        let r = plan(
            &task,
            &PlanOptions::new(Method::Strict, PathMode::Unconstrained),
        )
        .unwrap_or_else(|e| panic!("task {i}: {e}"));
        assert!(
            r.verification.ok,
            "task {i}: {:?}",
            r.verification.violations.first()
        );
    }
}

#[test]
fn a_jerk_limit_far_above_the_acceleration_limit_plans_verified() {
    // was "internal: strict output reaches 2.0000000056 > 2" (rounding of the ramps' breaks)
    let r = strict(&issue_task(1.0, 2.0, 3e7), PathMode::Unconstrained);
    // the jerk ramps last 7e-8 s: the acceleration-limited plan's time, to a few 1e-7
    let trapezoid = strict(&issue_task(1.0, 2.0, 3e9), PathMode::Unconstrained);
    assert!((r.duration - trapezoid.duration).abs() < 1e-5 * r.duration);
}

#[test]
fn velocity_limits_that_cannot_bind_give_the_plan_of_any_other_such_limit() {
    // 1e150 was "no joint moves" (unconstrained) and 1e50 lost 2x against 1e30, silently
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let reference = strict(&issue_task(1e30, 2.0, 4.0), path).duration;
        for v in [1e6, 1e50, 1e150, 1e300] {
            let r = strict(&issue_task(v, 2.0, 4.0), path);
            assert!(
                (r.duration - reference).abs() <= 1e-9 * reference,
                "{path:?} velocity {v:e}: {} s, {reference} s at 1e30",
                r.duration
            );
            if v > 1e6 {
                assert!(
                    r.notes.iter().any(|n| n.contains("cannot bind")),
                    "{path:?}"
                );
            }
        }
    }
}

#[test]
fn ordinary_limits_are_untouched() {
    let r = strict(&issue_task(1.0, 2.0, 4.0), PathMode::Unconstrained);
    assert!(!r.notes.iter().any(|n| n.contains("cannot bind")));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Limits log-uniform over 12 decades around a base that spans 12 more, via points at a scale
    /// of their own: a strict plan that is returned verifies (it reported violations on 18 of
    /// 100 such tasks before the working limits), and whatever is not planned is a typed error;
    /// a boundary state no trajectory meets is refused in both path modes, naming it.
    #[test]
    fn strict_plans_at_any_scale_verify(draws in proptest::collection::vec(0.0f64..1.0, 64)) {
        let mut it = draws.into_iter().cycle();
        let mut u = || it.next().unwrap_or(0.5);
        let Some(task) = hostile::task_from_spec(hostile::small_task(&mut u)) else {
            return Ok(());
        };
        // a boundary state no trajectory meets (a necessary condition, `strict::boundary`)
        let obstruction = ocqs_core::internals::obstruction(&task);
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            match plan(&task, &PlanOptions::new(Method::Strict, path)) {
                Ok(r) => {
                    prop_assert!(obstruction.is_none(), "{path:?} planned an obstructed task");
                    prop_assert!(
                        r.verification.ok,
                        "{path:?}: {:?}\n{}",
                        r.verification.violations.first(),
                        task.to_toml().unwrap_or_default()
                    )
                }
                Err(e @ (Error::Task { .. } | Error::Infeasible { .. })) => {
                    if let Some(o) = &obstruction {
                        prop_assert_eq!(&e.location().field, o.field, "{:?}: {}", path, e);
                        prop_assert_eq!(e.location().joint, Some(o.joint));
                    }
                }
                Err(e) => prop_assert!(false, "{path:?}: {e}"),
            }
        }
    }
}
