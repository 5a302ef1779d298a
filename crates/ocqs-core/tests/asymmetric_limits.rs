//! Asymmetric limits: velocity, acceleration and jerk given as `[lower, upper]` per joint, in the
//! task file, the verifier, the floors and the planners.

use ocqs_core::task::LimitsSpec;
use ocqs_core::{
    lower_bound, plan, verify, Error, Method, PathMode, Piecewise, PlanOptions, Quantity, Task,
    TaskSpec, Trajectory, VerifyOptions,
};
use proptest::prelude::*;

const FILE: &str = r#"
angle_unit = "deg"
via_points = [[0.0, 0.0], [30.0, -20.0], [10.0, 5.0]]
[limits]
velocity = [40.0, [-10.0, 60.0]]
acceleration = [[-30.0, 90.0], 50.0]
jerk = [200.0, 300.0]
"#;

fn task_file(text: &str) -> Result<Task, Error> {
    Task::new(TaskSpec::from_toml_str(text)?)
}

fn location(e: &Error) -> (String, Option<usize>) {
    (e.location().field.clone(), e.location().joint)
}

#[test]
fn mixed_entries_read_as_ranges_and_round_trip() {
    let task = task_file(FILE).unwrap();
    let l = task.limits();
    let d = 1f64.to_radians();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(l.velocity_range[0][0], -40.0 * d) && close(l.velocity_range[0][1], 40.0 * d));
    assert!(close(l.velocity_range[1][0], -10.0 * d) && close(l.velocity_range[1][1], 60.0 * d));
    // the symmetric part the planners use: min(-lower, upper)
    assert!(close(l.velocity[1], 10.0 * d) && close(l.acceleration[0], 30.0 * d));
    assert!(close(l.outer(2, 0), 90.0 * d) && close(l.toward(1, 1, -1.0), 10.0 * d));
    assert!(l.is_asymmetric());
    // jerk has magnitudes only: no range recorded in the spec, symmetric ranges in the limits
    assert!(task.spec().limits.jerk_range.is_none());
    assert_eq!(
        task.spec().limits.velocity_range.as_ref().unwrap()[0],
        [-40.0, 40.0]
    );
    // written back: a symmetric range as its magnitude, the others as pairs; read again, equal
    let text = toml::to_string(task.spec()).unwrap();
    assert!(text.contains("[-10.0, 60.0]"), "{text}");
    assert_eq!(TaskSpec::from_toml_str(&text).unwrap(), *task.spec());
}

#[test]
fn bad_ranges_name_the_field_and_the_joint() {
    let with = |line: &str| FILE.replace("velocity = [40.0, [-10.0, 60.0]]", line);
    for (line, field, joint) in [
        ("velocity = [40.0, [10.0, 60.0]]", "velocity", Some(1)),
        ("velocity = [40.0, [-60.0, -10.0]]", "velocity", Some(1)),
        ("velocity = [[5.0, -5.0], 40.0]", "velocity", Some(0)),
        ("velocity = [40.0, [-10.0, -10.0]]", "velocity", Some(1)),
        ("velocity = [40.0, [-10.0, nan]]", "velocity", Some(1)),
        ("velocity = [[-10.0, 60.0]]", "velocity", None),
        ("velocity = [40.0, -3.0]", "velocity", Some(1)),
    ] {
        let e = task_file(&with(line)).unwrap_err();
        assert!(matches!(e, Error::Task { .. }), "{line}: {e}");
        assert_eq!(location(&e), (field.to_string(), joint), "{line}: {e}");
    }
    // a boundary value outside its range (inside the magnitude of the other end)
    let e = task_file(&format!(
        "{FILE}[boundary]\nstart_velocity = [0.0, -20.0]\n"
    ))
    .unwrap_err();
    assert_eq!(location(&e), ("start_velocity".to_string(), Some(1)));
    assert!(e.to_string().contains("outside its range"), "{e}");
    // magnitudes and ranges at once (a Rust user can write both)
    let mut spec = TaskSpec::from_toml_str(FILE).unwrap();
    spec.limits.velocity = vec![1.0, 1.0];
    let e = Task::new(spec).unwrap_err();
    assert_eq!(location(&e), ("velocity".to_string(), None));
}

/// One joint moving at constant velocity `v` for 1 s (radians).
fn cruise(v: f64) -> Trajectory {
    let p = Piecewise::new(vec![0.0, 1.0], vec![[0.0, v, 0.0, 0.0]]).unwrap();
    Trajectory::new(vec![p], vec![], ocqs_core::AngleUnit::Rad).unwrap()
}

fn one_joint(velocity: [f64; 2]) -> Task {
    Task::new(TaskSpec {
        angle_unit: "rad".into(),
        via_points: vec![vec![0.0], vec![0.0]],
        limits: LimitsSpec {
            velocity_range: Some(vec![velocity]),
            acceleration: vec![1.0],
            jerk: vec![1.0],
            ..Default::default()
        },
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn the_verifier_checks_each_end_of_a_range() {
    let task = one_joint([-0.5, 2.0]);
    let check = |v: f64| {
        verify(
            &cruise(v),
            &task,
            &VerifyOptions::new(PathMode::Unconstrained),
        )
        .unwrap()
    };
    let velocity = |r: &ocqs_core::Verification| {
        r.violations
            .iter()
            .filter(|x| x.quantity == Quantity::Velocity)
            .cloned()
            .collect::<Vec<_>>()
    };
    // 1.9 toward + is inside (beyond the symmetric part 0.5): no velocity violation, ratio 0.95
    let up = check(1.9);
    assert!(velocity(&up).is_empty());
    assert!((up.max_ratio[&Quantity::Velocity] - 0.95).abs() < 1e-12);
    // −0.6 breaks the lower end: reported against −0.5, ratio 1.2, and said so
    let down = check(-0.6);
    let v = velocity(&down);
    assert_eq!(v.len(), 1);
    assert_eq!((v[0].value, v[0].limit), (-0.6, -0.5));
    assert!((down.max_ratio[&Quantity::Velocity] - 1.2).abs() < 1e-12);
    assert!(v[0].describe(ocqs_core::AngleUnit::Rad).contains("< -0.5"));
    // 2.2 breaks the upper end
    let v = velocity(&check(2.2));
    assert_eq!((v[0].value, v[0].limit), (2.2, 2.0));
}

fn strict(path: PathMode) -> PlanOptions {
    PlanOptions::new(Method::Strict, path)
}

#[test]
fn a_boundary_value_beyond_the_planners_symmetric_part_is_a_task_error() {
    let mut spec = TaskSpec::from_toml_str(FILE).unwrap();
    spec.boundary.start_velocity = Some(vec![0.0, 30.0]);
    let task = Task::new(spec).unwrap();
    let e = plan(&task, &strict(PathMode::Unconstrained)).unwrap_err();
    assert!(matches!(e, Error::Task { .. }));
    assert_eq!(location(&e), ("start_velocity".to_string(), Some(1)));
    assert!(e.to_string().contains("min(-lower, upper)"), "{e}");
}

/// A random task whose velocity, acceleration and jerk ranges are asymmetric by a factor of up to
/// 20 on either side, limits over two orders of magnitude, boundary values inside the
/// symmetric part.
fn asymmetric_task() -> impl Strategy<Value = TaskSpec> {
    (1usize..=4, 2usize..=6).prop_flat_map(|(nj, nv)| {
        let range = || (0.1f64..10.0, 0.05f64..1.0, any::<bool>());
        (
            prop::collection::vec(prop::collection::vec(-3.0f64..3.0, nj), nv),
            prop::collection::vec((range(), range(), range()), nj),
            prop::collection::vec((-0.5f64..0.5, -0.3f64..0.3), nj),
        )
            .prop_map(move |(via, lims, b)| {
                // magnitude m on one side, m·f on the other
                let r = |(m, f, low): (f64, f64, bool)| {
                    if low {
                        [-m * f, m]
                    } else {
                        [-m, m * f]
                    }
                };
                let inner = |x: [f64; 2]| (-x[0]).min(x[1]);
                let v: Vec<[f64; 2]> = lims.iter().map(|l| r(l.0)).collect();
                let a: Vec<[f64; 2]> = lims.iter().map(|l| r(l.1)).collect();
                TaskSpec {
                    angle_unit: "rad".into(),
                    via_points: via,
                    limits: LimitsSpec {
                        velocity_range: Some(v.clone()),
                        acceleration_range: Some(a.clone()),
                        jerk_range: Some(lims.iter().map(|l| r(l.2)).collect()),
                        ..Default::default()
                    },
                    boundary: ocqs_core::task::BoundarySpec {
                        start_velocity: Some(
                            b.iter().zip(&v).map(|(b, v)| b.0 * inner(*v)).collect(),
                        ),
                        start_acceleration: Some(
                            b.iter().zip(&a).map(|(b, a)| b.1 * inner(*a)).collect(),
                        ),
                        ..Default::default()
                    },
                    ..Default::default()
                }
            })
    })
}

/// The same task with symmetric limits `pick(range)` per joint and quantity.
fn symmetric(spec: &TaskSpec, pick: impl Fn([f64; 2]) -> f64) -> Task {
    let mut s = spec.clone();
    let l = &mut s.limits;
    l.velocity = spec.limits.ranges(1).into_iter().map(&pick).collect();
    l.acceleration = spec.limits.ranges(2).into_iter().map(&pick).collect();
    l.jerk = spec.limits.ranges(3).into_iter().map(&pick).collect();
    (l.velocity_range, l.acceleration_range, l.jerk_range) = (None, None, None);
    s.boundary = Default::default();
    Task::new(s).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// The planners honour asymmetric ranges (they plan in the symmetric part), the verifier
    /// agrees, and no verified plan is below the floors.
    #[test]
    fn strict_plans_honour_asymmetric_ranges(spec in asymmetric_task()) {
        let task = Task::new(spec).unwrap();
        let Ok(res) = plan(&task, &strict(PathMode::Unconstrained)) else {
            return Ok(()); // boundary states the symmetric part cannot meet (said, not hidden)
        };
        prop_assert!(res.verification.ok, "{}", res.verification);
        prop_assert!(res.duration >= res.bounds.jerk);
        prop_assert!(res.duration >= res.bounds.velocity_acceleration);
    }

    /// The direction-aware floors lie between the floors of the outer symmetric limits (a
    /// relaxation of every range) and of the inner ones (tighter than every range).
    #[test]
    fn floors_use_the_bound_toward_each_run(spec in asymmetric_task()) {
        let mut spec = spec;
        spec.boundary = Default::default();
        let task = Task::new(spec.clone()).unwrap();
        let b = lower_bound(&task);
        let outer = lower_bound(&symmetric(&spec, |r| (-r[0]).max(r[1])));
        let inner = lower_bound(&symmetric(&spec, |r| (-r[0]).min(r[1])));
        for (x, lo, hi) in [
            (b.jerk, outer.jerk, inner.jerk),
            (b.velocity_acceleration, outer.velocity_acceleration, inner.velocity_acceleration),
            (b.constrained, outer.constrained, inner.constrained),
        ] {
            prop_assert!(lo <= x * (1.0 + 1e-12) && x <= hi * (1.0 + 1e-12), "{lo} {x} {hi}");
        }
    }

    /// Joints whose via values only increase, velocity room only upward, acceleration and jerk
    /// symmetric: planned with velocity limit = the upper end, the trajectory never moves down
    /// (runs are monotone), so it honours the asymmetric task, and the floor, which uses the
    /// upper end for these runs, is not above it.
    #[test]
    fn a_plan_using_the_upper_room_is_not_below_the_floor(
        spec in asymmetric_task(),
        shrink in 0.01f64..1.0,
    ) {
        let mut spec = spec;
        spec.boundary = Default::default();
        for j in 0..spec.via_points[0].len() {
            let mut col: Vec<f64> = spec.via_points.iter().map(|r| r[j]).collect();
            col.sort_by(f64::total_cmp);
            for (r, x) in spec.via_points.iter_mut().zip(col) {
                r[j] = x;
            }
        }
        let l = &mut spec.limits;
        l.velocity_range = Some(l.ranges(1).iter().map(|r| [-r[1] * shrink, r[1]]).collect());
        let m = |r: &[f64; 2]| (-r[0]).max(r[1]);
        l.acceleration_range = Some(l.ranges(2).iter().map(|r| [-m(r), m(r)]).collect());
        l.jerk_range = Some(l.ranges(3).iter().map(|r| [-m(r), m(r)]).collect());
        let task = Task::new(spec.clone()).unwrap();
        let up = symmetric(&spec, |r| r[1]);
        let Ok(res) = plan(&up, &strict(PathMode::Unconstrained)) else { return Ok(()); };
        let v = verify(&res.trajectory, &task, &VerifyOptions::default()).unwrap();
        prop_assert!(v.ok, "{}", v);
        let b = lower_bound(&task);
        prop_assert!(res.duration >= b.jerk && res.duration >= b.velocity_acceleration);
        // and the floor is the one of the upper ends, not of the outer or inner magnitude
        prop_assert_eq!(b.jerk, lower_bound(&up).jerk);
    }
}
