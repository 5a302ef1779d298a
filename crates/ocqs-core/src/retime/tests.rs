//! Tests of the timing options: durations, cycles and scaling factors, on the paper's case and
//! as properties over random tasks (limits over two orders of magnitude).

use super::*;
use crate::error::Error;
use crate::examples::puma600_kinematic_spec;
use crate::plan::{plan, PlanResult};
use crate::strict::tests::{assert_retimed, random_task};
use crate::task::TaskSpec;
use crate::verify::{verify, Quantity, VerifyOptions};
use proptest::prelude::*;

fn opts(method: Method, path: PathMode, timing: Timing) -> PlanOptions {
    PlanOptions {
        method,
        path,
        timing,
        ..Default::default()
    }
}

fn strict_unconstrained(timing: Timing) -> PlanOptions {
    opts(Method::Strict, PathMode::Unconstrained, timing)
}

fn puma() -> Task {
    Task::new(puma600_kinematic_spec()).unwrap()
}

fn field_of(e: &Error) -> &str {
    &e.location().field
}

/// `task` with its boundary values all zero (uniform scaling is exact for it).
fn at_rest(mut spec: TaskSpec) -> Task {
    spec.boundary = Default::default();
    Task::new(spec).unwrap()
}

#[test]
fn a_duration_stretches_the_fastest_plan_exactly() {
    let task = puma();
    let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    let t = 1.37 * fastest.duration;
    let res = plan(
        &task,
        &strict_unconstrained(Timing {
            duration: Some(t),
            ..Default::default()
        }),
    )
    .unwrap();
    assert_eq!(res.duration, t);
    assert!(res.verification.ok, "{}", res.verification);
    // uniform time scaling: the velocity ratio is divided by k exactly (to rounding)
    let r = |r: &PlanResult, q| r.verification.max_ratio[&q];
    let k = t / fastest.duration;
    let (v0, v1) = (r(&fastest, Quantity::Velocity), r(&res, Quantity::Velocity));
    assert!((v1 * k - v0).abs() < 1e-9 * v0, "{v0} {v1} {k}");
    let (a0, a1) = (
        r(&fastest, Quantity::Acceleration),
        r(&res, Quantity::Acceleration),
    );
    assert!((a1 * k * k - a0).abs() < 1e-9 * a0);
    // the via instants scale with it
    for (row0, row1) in fastest
        .trajectory
        .via_times()
        .iter()
        .zip(res.trajectory.via_times())
    {
        for (a, b) in row0.iter().zip(row1) {
            assert!((a * k - b).abs() < 1e-9 * t);
        }
    }
}

#[test]
fn below_the_minimum_is_infeasible_and_says_the_minimum() {
    let task = puma();
    let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    let e = plan(
        &task,
        &strict_unconstrained(Timing {
            duration: Some(0.9 * fastest.duration),
            ..Default::default()
        }),
    )
    .unwrap_err();
    match &e {
        Error::Infeasible { at, message } => {
            assert_eq!(at.field, "duration");
            assert!(
                message.contains(&format!("{}", fastest.duration)),
                "{message}"
            );
            assert!(message.contains("floor"), "{message}");
        }
        other => panic!("expected Infeasible, got {other:?}"),
    }
}

#[test]
fn min_duration_is_a_lower_end_only() {
    let task = puma();
    let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    let below = plan(
        &task,
        &strict_unconstrained(Timing {
            min_duration: Some(0.5 * fastest.duration),
            ..Default::default()
        }),
    )
    .unwrap();
    assert_eq!(below.duration, fastest.duration);
    let above = plan(
        &task,
        &strict_unconstrained(Timing {
            min_duration: Some(20.0),
            ..Default::default()
        }),
    )
    .unwrap();
    assert_eq!(above.duration, 20.0);
    assert!(above.verification.ok);
}

#[test]
fn a_cycle_rounds_the_total_up_to_a_multiple() {
    let task = puma();
    let dt = 0.004;
    let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    let res = plan(
        &task,
        &strict_unconstrained(Timing {
            cycle: Some(dt),
            ..Default::default()
        }),
    )
    .unwrap();
    let k = res.duration / dt;
    assert_eq!(k, k.round(), "{}", res.duration);
    assert!(res.duration >= fastest.duration && res.duration < fastest.duration + dt);
    assert_eq!(res.trajectory.cycle(), Some(dt));
    assert!(res.verification.ok);
    // with a duration: it must be a multiple
    let e = plan(
        &task,
        &strict_unconstrained(Timing {
            cycle: Some(dt),
            duration: Some(20.001),
            ..Default::default()
        }),
    )
    .unwrap_err();
    assert_eq!(field_of(&e), "duration");
    let ok = plan(
        &task,
        &strict_unconstrained(Timing {
            cycle: Some(dt),
            duration: Some(20.0),
            ..Default::default()
        }),
    )
    .unwrap();
    assert_eq!(ok.duration, 5000.0 * dt);
}

#[test]
fn bad_timing_values_are_task_errors_naming_the_field() {
    let task = puma();
    let cases: Vec<(Timing, &str)> = vec![
        (
            Timing {
                cycle: Some(0.0),
                ..Default::default()
            },
            "cycle",
        ),
        (
            Timing {
                cycle: Some(-0.004),
                ..Default::default()
            },
            "cycle",
        ),
        (
            Timing {
                cycle: Some(100.0),
                ..Default::default()
            },
            "cycle",
        ),
        (
            Timing {
                duration: Some(f64::NAN),
                ..Default::default()
            },
            "duration",
        ),
        (
            Timing {
                velocity_scaling: Some(0.0),
                ..Default::default()
            },
            "velocity_scaling",
        ),
        (
            Timing {
                acceleration_scaling: Some(1.5),
                ..Default::default()
            },
            "acceleration_scaling",
        ),
        (
            Timing {
                jerk_scaling: Some(f64::NAN),
                ..Default::default()
            },
            "jerk_scaling",
        ),
        (
            Timing {
                duration: Some(20.0),
                min_duration: Some(10.0),
                ..Default::default()
            },
            "min_duration",
        ),
        (
            Timing {
                via_times: Some(vec![0.0, 1.0]),
                ..Default::default()
            },
            "via_times",
        ),
    ];
    for (timing, field) in cases {
        let e = plan(&task, &strict_unconstrained(timing.clone())).unwrap_err();
        assert!(matches!(e, Error::Task { .. }), "{timing:?}: {e:?}");
        assert_eq!(field_of(&e), field, "{timing:?}: {e}");
    }
}

#[test]
fn via_times_elsewhere_than_strict_constrained_name_what_can() {
    let task = puma();
    let via: Vec<f64> = (0..task.n_via()).map(|i| 3.0 * i as f64).collect();
    for (method, path) in [
        (Method::Paper, PathMode::Constrained),
        (Method::Strict, PathMode::Unconstrained),
        (Method::Lin1983, PathMode::Constrained),
    ] {
        let e = plan(
            &task,
            &opts(
                method,
                path,
                Timing {
                    via_times: Some(via.clone()),
                    ..Default::default()
                },
            ),
        )
        .unwrap_err();
        assert_eq!(field_of(&e), "via_times");
        assert!(e.to_string().contains("\"strict\""), "{e}");
    }
}

#[test]
fn moving_boundaries_stretch_only_where_they_can() {
    let mut spec = puma600_kinematic_spec();
    spec.boundary.start_velocity = Some(vec![10.0, 0.0, -5.0, 0.0, 0.0, 20.0]);
    spec.boundary.end_acceleration = Some(vec![0.0, 0.0, 0.0, 5.0, 0.0, 0.0]);
    let task = Task::new(spec).unwrap();
    let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    let t = fastest.duration + 2.5;
    let timing = Timing {
        duration: Some(t),
        ..Default::default()
    };
    let res = plan(&task, &strict_unconstrained(timing.clone())).unwrap();
    assert!(
        (res.duration - t).abs() <= 1e-9 * t,
        "{} vs {t}",
        res.duration
    );
    assert!(res.verification.ok, "{}", res.verification);
    for method in [Method::Paper, Method::Lin1983] {
        let own = opts(method, PathMode::Unconstrained, Timing::default());
        let fastest = plan(&task, &own).unwrap().duration;
        let timing = Timing {
            duration: Some(1.5 * fastest),
            ..Default::default()
        };
        let e = plan(&task, &opts(method, PathMode::Unconstrained, timing)).unwrap_err();
        assert!(matches!(e, Error::Task { .. }), "{method:?}: {e:?}");
        assert_eq!(field_of(&e), "duration");
    }
}

#[test]
fn every_method_stretches_a_rest_to_rest_task() {
    let task = puma();
    for (method, path) in [
        (Method::Paper, PathMode::Unconstrained),
        (Method::Lin1983, PathMode::Constrained),
        (Method::Strict, PathMode::Constrained),
    ] {
        let fastest = plan(&task, &opts(method, path, Timing::default())).unwrap();
        let t = 2.0 * fastest.duration;
        let res = plan(
            &task,
            &opts(
                method,
                path,
                Timing {
                    duration: Some(t),
                    ..Default::default()
                },
            ),
        )
        .unwrap();
        assert_eq!(res.duration, t, "{method:?}");
        // whatever the method breaks, slower breaks no more of it
        for (q, r) in &fastest.verification.max_ratio {
            if q.order().is_some_and(|o| o > 0) {
                assert!(res.verification.max_ratio[q] <= r * (1.0 + 1e-12), "{q:?}");
            }
        }
    }
}

#[test]
fn scaled_limits_are_what_is_verified() {
    let task = puma();
    let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    let s = [0.5, 0.25, 0.8];
    let res = plan(
        &task,
        &strict_unconstrained(Timing {
            velocity_scaling: Some(s[0]),
            acceleration_scaling: Some(s[1]),
            jerk_scaling: Some(s[2]),
            ..Default::default()
        }),
    )
    .unwrap();
    assert!(res.verification.ok);
    assert!(res.duration >= fastest.duration);
    assert!(res.notes.iter().any(|n| n.contains("scaled")));
    // against the unscaled limits the ratios are within the factors
    let v = verify(&res.trajectory, &task, &VerifyOptions::default()).unwrap();
    for (q, f) in [
        (Quantity::Velocity, s[0]),
        (Quantity::Acceleration, s[1]),
        (Quantity::Jerk, s[2]),
    ] {
        assert!(
            v.max_ratio[&q] <= f * (1.0 + 1e-9),
            "{q:?} {}",
            v.max_ratio[&q]
        );
    }
    // a boundary value beyond a scaled limit names its field and the factor
    let mut spec = puma600_kinematic_spec();
    spec.boundary.start_velocity = Some(vec![90.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let moving = Task::new(spec).unwrap();
    let e = plan(
        &moving,
        &strict_unconstrained(Timing {
            velocity_scaling: Some(0.1),
            ..Default::default()
        }),
    )
    .unwrap_err();
    assert_eq!(field_of(&e), "start_velocity");
    assert!(e.to_string().contains("velocity_scaling 0.1"), "{e}");
}

#[test]
fn the_task_files_timing_is_a_default_the_options_override() {
    let mut spec = puma600_kinematic_spec();
    spec.timing = Timing {
        min_duration: Some(30.0),
        cycle: Some(0.01),
        ..Default::default()
    };
    let task = Task::new(spec).unwrap();
    let from_file = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    assert_eq!(from_file.duration, 30.0);
    assert_eq!(from_file.trajectory.cycle(), Some(0.01));
    // a total in the options replaces the file's total (not an error: duration and
    // min_duration count as one field), the file's cycle stays
    let overridden = plan(
        &task,
        &strict_unconstrained(Timing {
            duration: Some(25.0),
            ..Default::default()
        }),
    )
    .unwrap();
    assert_eq!(overridden.duration, 25.0);
    assert_eq!(overridden.trajectory.cycle(), Some(0.01));
}

/// The common via instants of a constrained result.
fn instants(res: &PlanResult) -> Vec<f64> {
    res.trajectory.via_times().iter().map(|r| r[0]).collect()
}

fn strict_constrained(timing: Timing) -> PlanOptions {
    opts(Method::Strict, PathMode::Constrained, timing)
}

#[test]
fn given_via_instants_are_kept_and_verified() {
    let task = puma();
    let fastest = plan(&task, &strict_constrained(Timing::default())).unwrap();
    // the fastest plan's instants, each segment 30 % longer and the third 2 s longer still
    let base = instants(&fastest);
    let mut t = vec![0.0];
    for (i, w) in base.windows(2).enumerate() {
        let extra = if i == 2 { 2.0 } else { 0.0 };
        t.push(t[i] + (w[1] - w[0]) * 1.3 + extra);
    }
    let res = plan(
        &task,
        &strict_constrained(Timing {
            via_times: Some(t.clone()),
            ..Default::default()
        }),
    )
    .unwrap();
    assert!(res.verification.ok, "{}", res.verification);
    assert_eq!(res.duration, t[t.len() - 1]);
    for (a, b) in instants(&res).iter().zip(&t) {
        assert!((a - b).abs() <= 1e-9 * res.duration, "{a} vs {b}");
    }
    // the verifier finds every joint at via point i at that instant
    for (i, row) in res.verification.passages.iter().enumerate() {
        for p in row {
            assert!((p - t[i]).abs() <= 1e-6, "via {i}: {p} vs {}", t[i]);
        }
    }
    // instants too tight for a segment: infeasible, naming via_times
    let mut tight = t.clone();
    for x in tight.iter_mut().skip(2) {
        *x -= 0.9 * (t[2] - t[1]);
    }
    let e = plan(
        &task,
        &strict_constrained(Timing {
            via_times: Some(tight),
            ..Default::default()
        }),
    )
    .unwrap_err();
    assert!(matches!(e, Error::Infeasible { .. }), "{e:?}");
    assert_eq!(field_of(&e), "via_times");
    // on a cycle they must be multiples of it
    let e = plan(
        &task,
        &strict_constrained(Timing {
            via_times: Some(t),
            cycle: Some(0.004),
            ..Default::default()
        }),
    )
    .unwrap_err();
    assert_eq!(
        (field_of(&e), e.location().via_point),
        ("via_times", Some(1))
    );
}

#[test]
fn a_constrained_cycle_puts_every_via_instant_on_the_grid() {
    let task = puma();
    let dt = 0.004;
    let fastest = plan(&task, &strict_constrained(Timing::default())).unwrap();
    let res = plan(
        &task,
        &strict_constrained(Timing {
            cycle: Some(dt),
            ..Default::default()
        }),
    )
    .unwrap();
    assert!(res.verification.ok, "{}", res.verification);
    for t in instants(&res) {
        let k = t / dt;
        assert!((k - k.round()).abs() < 1e-9, "{t}");
    }
    assert!(res.duration >= fastest.duration);
    assert_eq!(res.trajectory.cycle(), Some(dt));
    eprintln!(
        "constrained cycle: {} -> {} s; {:?}",
        fastest.duration, res.duration, res.notes
    );
}

#[test]
fn a_constrained_plan_with_moving_boundaries_is_re_planned_to_the_duration() {
    let mut spec = puma600_kinematic_spec();
    spec.boundary.start_velocity = Some(vec![10.0, 0.0, -5.0, 0.0, 0.0, 20.0]);
    let task = Task::new(spec).unwrap();
    let fastest = plan(&task, &strict_constrained(Timing::default())).unwrap();
    let t = 1.25 * fastest.duration;
    let res = plan(
        &task,
        &strict_constrained(Timing {
            duration: Some(t),
            ..Default::default()
        }),
    )
    .unwrap();
    assert_eq!(res.duration, t);
    assert!(res.verification.ok, "{}", res.verification);
    // the instants are the fastest plan's, scaled
    for (a, b) in instants(&res).iter().zip(instants(&fastest)) {
        assert!((a - 1.25 * b).abs() <= 1e-9 * t);
    }
}

/// A random task (benches/timing_options.py, seed 1, task 99) whose joint 0 cannot last the
/// rounded total 18.888 s with its boundary states (it can last 21.79 s and longer): with a free
/// total on a cycle the next multiple it can last is taken; with a fixed duration it is an
/// `Infeasible` on `duration` naming the joint and what it can last.
#[test]
fn a_joint_with_a_gap_in_its_durations_takes_a_later_multiple() {
    let task = Task::new(
        TaskSpec::from_toml_str(
            r#"
angle_unit = "rad"
via_points = [[-1.844, -2.337, -1.3511], [0.5482, 2.4649, -1.388], [1.4822, 2.6977, -0.8028]]
[limits]
velocity = [3.533271866227278, 9.654279539518232, 0.30722353201184466]
acceleration = [1.246220755858615, 5.628982992212318, 0.18892513448004325]
jerk = [0.1417837987536776, 1.890833711768581, 1.5416234402364777]
[boundary]
start_velocity = [1.4365516623259356, 1.527939806048587, 0.12503121212116594]
end_velocity = [0.07816471682940966, 1.2184163609392218, 0.0993244380157929]
start_acceleration = [-0.06541714840289167, -0.31765163905855875, 0.022578556137244295]
end_acceleration = [-0.32868319810693186, -0.12829611242806452, -0.03975395734974901]
"#,
        )
        .unwrap(),
    )
    .unwrap();
    let dt = 0.004;
    let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
    let res = plan(
        &task,
        &strict_unconstrained(Timing {
            cycle: Some(dt),
            ..Default::default()
        }),
    )
    .unwrap();
    assert!(res.verification.ok, "{}", res.verification);
    let k = res.duration / dt;
    assert!((k - k.round()).abs() < 1e-9 && res.duration > fastest.duration + dt);
    assert!(
        res.notes.iter().any(|n| n.contains("next multiple")),
        "{:?}",
        res.notes
    );
    let e = plan(
        &task,
        &strict_unconstrained(Timing {
            duration: Some(18.888),
            ..Default::default()
        }),
    )
    .unwrap_err();
    assert!(matches!(e, Error::Infeasible { .. }));
    assert_eq!((field_of(&e), e.location().joint), ("duration", Some(0)));
    assert!(e.to_string().contains("and longer"), "{e}");
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(24)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]
    /// A duration k ≥ 1 times the fastest plan's: every stretched plan lasts exactly that long
    /// and verifies, in both path modes for a task at rest at both ends and on the unconstrained
    /// path with moving boundaries.
    #[test]
    fn stretched_plans_verify_and_last_the_time_asked(
        spec in random_task(6),
        k in 1.0f64..8.0,
        constrained in any::<bool>(),
    ) {
        let path = if constrained { PathMode::Constrained } else { PathMode::Unconstrained };
        let task = if constrained { at_rest(spec) } else { Task::new(spec).unwrap() };
        let Ok(fastest) = plan(&task, &strict_unconstrained(Timing::default()).with_path(path))
        else {
            return Ok(()); // infeasible boundary states: nothing to stretch
        };
        let t = k * fastest.duration;
        let timing = Timing { duration: Some(t), ..Default::default() };
        match plan(&task, &strict_unconstrained(timing).with_path(path)) {
            Ok(res) => {
                prop_assert!((res.duration - t).abs() <= 1e-9 * t, "{} vs {t}", res.duration);
                prop_assert!(res.verification.ok, "{}", res.verification);
            }
            // moving boundaries leave gaps in the durations a joint can take: said, not hidden
            Err(Error::Infeasible { at, message }) => {
                prop_assert!(!rests_at_both_ends(&task), "{at}: {message}");
                prop_assert_eq!(at.field.as_str(), "duration");
            }
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    /// Scaling factors s: the plan verifies against s · limits and is no faster than the
    /// unscaled plan.
    #[test]
    fn scaled_plans_verify_against_the_scaled_limits(
        spec in random_task(5),
        s in (0.02f64..=1.0, 0.02f64..=1.0, 0.02f64..=1.0),
    ) {
        let task = at_rest(spec);
        let Ok(fastest) = plan(&task, &strict_unconstrained(Timing::default())) else {
            return Ok(());
        };
        let timing = Timing {
            velocity_scaling: Some(s.0),
            acceleration_scaling: Some(s.1),
            jerk_scaling: Some(s.2),
            ..Default::default()
        };
        let res = plan(&task, &strict_unconstrained(timing)).unwrap();
        prop_assert!(res.verification.ok, "{}", res.verification);
        prop_assert!(res.duration >= fastest.duration * (1.0 - 1e-12));
        // against the unscaled limits every ratio is within its factor
        let v = verify(&res.trajectory, &task, &VerifyOptions::default()).unwrap();
        for (q, f) in [(Quantity::Velocity, s.0), (Quantity::Acceleration, s.1), (Quantity::Jerk, s.2)] {
            prop_assert!(v.max_ratio[&q] <= f * (1.0 + 1e-9), "{:?} {} > {}", q, v.max_ratio[&q], f);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases() / 2))]
    /// Constrained strict plans on a cycle, moving boundaries included: every via instant a
    /// multiple of it and verified, or an `Infeasible` on `cycle` (a segment the rounding cannot
    /// fit), never a bad trajectory.
    #[test]
    fn constrained_cycles_put_every_instant_on_the_grid(
        spec in random_task(5),
        dt in prop::sample::select(vec![0.001, 0.004, 0.02]),
    ) {
        let task = Task::new(spec).unwrap();
        let Ok(fastest) = plan(&task, &strict_constrained(Timing::default())) else {
            return Ok(());
        };
        if dt > fastest.duration {
            return Ok(());
        }
        match plan(&task, &strict_constrained(Timing { cycle: Some(dt), ..Default::default() })) {
            Ok(res) => {
                prop_assert!(res.verification.ok, "{}", res.verification);
                for t in instants(&res) {
                    let k = t / dt;
                    prop_assert!((k - k.round()).abs() < 1e-9, "{t}");
                }
                prop_assert!(res.duration >= fastest.duration);
            }
            Err(Error::Infeasible { at, .. }) => prop_assert_eq!(at.field.as_str(), "cycle"),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

impl PlanOptions {
    fn with_path(mut self, path: PathMode) -> Self {
        self.path = path;
        self
    }
}

/// Two joints through four via points, the pair `repeat, repeat + 1` equal (every joint), at rest
/// at both ends or moving at the start.
fn with_repeated_via_point(repeat: usize, moving: bool) -> Task {
    let mut via = vec![vec![0.0, 0.0], vec![1.0, -0.5], vec![0.2, 0.3]];
    via.insert(repeat + 1, via[repeat].clone());
    let mut spec = TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        ..Default::default()
    };
    spec.limits.velocity = vec![1.0, 1.5];
    spec.limits.acceleration = vec![2.0, 2.0];
    spec.limits.jerk = vec![5.0, 8.0];
    if moving {
        spec.boundary.start_velocity = Some(vec![0.3, -0.2]);
    }
    Task::new(spec).unwrap()
}

/// A repeated via point on a control cycle: the constrained planner passes the pair at one
/// instant (at the first and the last via point here) or rests briefly between them, a cycle
/// gives their segment at least one cycle, and the fixed-durations solve plans it (every joint at
/// rest there when the whole-path solve fails: at the first and the last via point it did, with
/// a jerk 4.5 times the limit from the re-integration of the one-cycle segment). With a fixed
/// total a pair at the end is held one cycle before it (rounding up pushed it one cycle past).
#[test]
fn a_repeated_via_point_on_a_cycle_rests_one_cycle() {
    let dt = 0.004;
    for (repeat, moving) in [(0, false), (1, false), (2, false), (1, true), (2, true)] {
        let task = with_repeated_via_point(repeat, moving);
        let fastest = plan(&task, &strict_constrained(Timing::default())).unwrap();
        let res = plan(
            &task,
            &strict_constrained(Timing {
                cycle: Some(dt),
                ..Default::default()
            }),
        )
        .unwrap_or_else(|e| panic!("repeat {repeat}, moving {moving}: {e}"));
        assert!(res.verification.ok, "{}", res.verification);
        let t = instants(&res);
        for &x in &t {
            assert!(((x / dt) - (x / dt).round()).abs() < 1e-9, "{x}");
        }
        let held = t[repeat + 1] - t[repeat];
        assert!(held >= dt * (1.0 - 1e-9), "{repeat}: {t:?}");
        assert!(res.duration >= fastest.duration);
        // a fixed total on the cycle: a pair at the end held one cycle before it
        let total = round_up_to_cycle(1.3 * fastest.duration, dt);
        let res = plan(
            &task,
            &strict_constrained(Timing {
                cycle: Some(dt),
                duration: Some(total),
                ..Default::default()
            }),
        )
        .unwrap_or_else(|e| panic!("repeat {repeat}, moving {moving}, {total} s: {e}"));
        assert!(res.verification.ok, "{}", res.verification);
        assert_eq!(res.duration, total);
        let t = instants(&res);
        assert!(t[repeat + 1] - t[repeat] >= dt * (1.0 - 1e-9), "{t:?}");
    }
}

/// The fixed-durations solve takes a zero segment between equal via points (both passed at one
/// instant, as the constrained planner does) and rejects it anywhere else.
#[test]
fn a_zero_segment_is_allowed_between_equal_via_points_only() {
    let task = with_repeated_via_point(1, true);
    let h = [1.8, 0.0, 1.7];
    let out = crate::strict::constrained::plan_at_durations(&task, &h, None).unwrap();
    let t: Vec<f64> = out.trajectory.via_times().iter().map(|r| r[0]).collect();
    assert_eq!(t.len(), 4);
    assert!(
        (t[1] - 1.8).abs() < 1e-9 && (t[2] - t[1]).abs() < 1e-12,
        "{t:?}"
    );
    assert!((out.trajectory.duration() - 3.5).abs() < 1e-9);
    let v = verify(
        &out.trajectory,
        &task,
        &VerifyOptions {
            path: PathMode::Constrained,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(v.ok, "{v}");
    let e =
        crate::strict::constrained::plan_at_durations(&task, &[0.0, 1.0, 1.7], None).unwrap_err();
    assert!(matches!(e, Error::Task { .. }), "{e:?}");
    assert_eq!(
        (field_of(&e), e.location().via_point),
        ("via_times", Some(1))
    );
}

/// A multiple of the cycle rounds to itself, also where `t / cycle` rounds above the integer
/// (1009 · 0.004 / 0.004 = 1009.0000000000001 in floating point), and anything above it to the
/// next multiple.
#[test]
fn a_multiple_of_the_cycle_rounds_to_itself() {
    for dt in [0.001, 0.004, 0.02, 1.0 / 3.0] {
        for k in 1..5000u32 {
            let t = f64::from(k) * dt;
            assert_eq!(round_up_to_cycle(t, dt), t, "{k} · {dt}");
            let above = t * (1.0 + 1e-12);
            assert_eq!(
                round_up_to_cycle(above, dt),
                f64::from(k + 1) * dt,
                "{k} · {dt}"
            );
        }
    }
    assert_eq!(round_up_to_cycle(0.0, 0.004), 0.004);
}

/// Soak seed 1, task 599: one joint, moving boundaries, a jerk 2·10⁶ times its acceleration
/// limit (planned with that jerk lowered: `strict/working_limits.rs`).
const SOAK_1_599: &str = r#"
angle_unit = "deg"
via_points = [[-11427.662335965413], [4276.728730177704], [1067.4114022033739]]
[limits]
velocity = [264.582846020269]
acceleration = [0.7413196100267603]
jerk = [1470843.3689337547]
[boundary]
start_velocity = [98.27365681695093]
end_velocity = [-72.0093170881197]
start_acceleration = [0.21953023695964544]
end_acceleration = [0.26990240254583886]
"#;

/// Soak seed 1, task 481: two joints, moving boundaries, limits six decades apart (planned
/// with margins below the velocity and acceleration limits, nothing capped).
const SOAK_1_481: &str = r#"
angle_unit = "deg"
via_points = [[0.1678333934860115, -0.1669548601481625], [0.07539350195406623, 0.2072536407218984], [0.13207024598961895, -0.2979315483803215], [-0.03378366250382412, -0.03263416981215913]]
[limits]
velocity = [231.1523291240995, 0.0001680306996820531]
acceleration = [8.28575327161828, 0.00017766567154053463]
jerk = [376.75286990461825, 4.66426320556247]
[boundary]
start_velocity = [34.61856999978677, 0.00002975515391275886]
end_velocity = [42.52947934795681, 0.000010632462750773026]
start_acceleration = [-3.7611574597257444, -0.000017120201160965014]
end_acceleration = [-2.668384714310298, 0.000023557783333915028]
"#;

/// A slower plan than the fastest one that verified is a verified plan too (issue 17): the
/// re-plans to a duration, a minimum duration or a cycle are made with the same working limits
/// as the fastest plan (`strict::with_working_limits`), their margins over the longer total;
/// with the task's own limits these were refused as "not representable".
#[test]
fn retimed_plans_use_the_working_limits_of_the_fastest() {
    for (name, toml, capped) in [("599", SOAK_1_599, true), ("481", SOAK_1_481, false)] {
        let task = Task::new(TaskSpec::from_toml_str(toml).unwrap()).unwrap();
        let fastest = plan(&task, &strict_unconstrained(Timing::default())).unwrap();
        assert!(fastest.verification.ok, "{name}: {}", fastest.verification);
        let t = fastest.duration;
        for (timing, at_least) in [
            (Timing::default().duration(1.01 * t), 1.01 * t),
            // 1000 times: longer than the fastest plan's margins cover
            (Timing::default().min_duration(1e3 * t), 1e3 * t),
            (Timing::default().cycle(0.004), t),
        ] {
            let res = plan(&task, &strict_unconstrained(timing.clone()))
                .unwrap_or_else(|e| panic!("{name}, {timing:?}: {e}"));
            assert_retimed(name, &res, &timing, at_least);
            let noted = res.notes.iter().any(|n| n.contains("planned with"));
            assert_eq!(noted, capped, "{name}, {timing:?}: {:?}", res.notes);
        }
    }
}

/// Soak seed 1, task 50: one joint, one segment, moving boundaries, a jerk 5·10⁶ times its
/// acceleration limit (its jerk ramps last 2·10⁻⁷ s of a 2 s motion).
const SOAK_1_50: &str = r#"
angle_unit = "rad"
via_points = [[-0.0002594535212311623], [0.0004236019601659737]]
[limits]
velocity = [0.0006581042165525386]
acceleration = [0.0007516757099565573]
jerk = [3999.9383592987924]
[boundary]
start_velocity = [-0.00015456879634803033]
end_velocity = [0.00006899151246835523]
start_acceleration = [0.00006131625587483753]
end_acceleration = [0.00019945477644713595]
"#;

/// Soak seed 1, task 40: one joint at rest at both ends, jerk ramps of 10⁻² s in segments of
/// 10³ s, on a 4 ms control cycle.
const SOAK_1_40: &str = r#"
angle_unit = "rad"
via_points = [[-3588.6193568993876], [1105.031425242948], [-1565.6345910505763]]
[limits]
velocity = [2.296829426699467]
acceleration = [335190.3323887449]
jerk = [24628827.994100384]
"#;

/// A constrained plan retimed at fixed durations keeps the fastest plan's breaks: on these two
/// tasks the uniform grid of the fixed-durations solve has no piece short enough for the jerk
/// ramps, and 1 % more time (or a cycle's rounding) is too little for the refinement to find
/// them: "no motion of this joint fits the given segment durations" before.
#[test]
fn constrained_retiming_keeps_the_breaks_of_the_fastest_plan() {
    let slower: fn(f64) -> Timing = |t| Timing::default().duration(1.01 * t);
    let on_cycle: fn(f64) -> Timing = |_| Timing::default().cycle(0.004);
    for (name, toml, timing) in [("50", SOAK_1_50, slower), ("40", SOAK_1_40, on_cycle)] {
        let task = Task::new(TaskSpec::from_toml_str(toml).unwrap()).unwrap();
        let fastest = plan(&task, &strict_constrained(Timing::default())).unwrap();
        assert!(fastest.verification.ok, "{name}: {}", fastest.verification);
        let t = fastest.duration;
        let timing = timing(t);
        let res = plan(&task, &strict_constrained(timing.clone()))
            .unwrap_or_else(|e| panic!("{name}, {timing:?}: {e}"));
        assert_retimed(name, &res, &timing, t);
        if let Some(dt) = timing.cycle {
            for row in &res.trajectory.via_times()[1..] {
                assert!(is_multiple(row[0], dt), "{name}: via instant {}", row[0]);
            }
        }
    }
}

/// Soak seed 1, task 18: three joints at rest at both ends, segments of 10⁷ s whose jerk ramps
/// last seconds, on a 4 ms control cycle.
const SOAK_1_18: &str = r#"
angle_unit = "deg"
via_points = [[150.77669455680712, -448.61946705586803, -292.04058435703894], [-45.88508707138586, -204.0974986556788, -512.2823783409108], [240.7124036980082, -308.7388687824324, 419.90571000151186], [-501.90339376626054, 414.4764032298834, 302.74913182475547]]
[limits]
velocity = [0.000052917876821159335, 0.00009326782291717466, 0.00003420211717863317]
acceleration = [7610.2194004499115, 0.0000799328947290986, 0.20977671883957633]
jerk = [0.00004732641168487098, 0.00015573055133783915, 0.0012507455379848437]
"#;

/// Where the fixed-durations solve finds no motion at any rounded via instants (here its LP
/// fails outright: pieces of 10⁵ s for ramps of seconds), the cycle is met by the stop-and-go
/// design with each segment rounded up, said in the notes: "no motion of this joint fits"
/// before.
#[test]
fn a_cycle_no_rounded_instants_admit_is_met_by_stopping_at_the_via_points() {
    let task = Task::new(TaskSpec::from_toml_str(SOAK_1_18).unwrap()).unwrap();
    let fastest = plan(&task, &strict_constrained(Timing::default())).unwrap();
    let res = plan(&task, &strict_constrained(Timing::default().cycle(0.004))).unwrap();
    assert!(res.verification.ok, "{}", res.verification);
    assert!(res.duration >= fastest.duration, "{} s", res.duration);
    assert!(
        res.notes.iter().any(|n| n.contains("stop-and-go design")),
        "{:?}",
        res.notes
    );
    for row in &res.trajectory.via_times()[1..] {
        assert!(is_multiple(row[0], 0.004), "via instant {}", row[0]);
    }
}
