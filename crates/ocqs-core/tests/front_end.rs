//! What a front end (the Python package, a command line) relies on the engine for, so that it
//! holds no check, default or computation of its own (issue 16): options by name with the
//! engine's defaults, the floors and gap of a bound handed back through serde, and results
//! serialisable field by field under the names the Python package reads.

use ocqs_core::task::LimitsSpec;
use ocqs_core::{
    lower_bound, plan, AngleUnit, LowerBound, Method, OptionValues, PathMode, PlanOptions, Task,
    TaskSpec, VerifyOptions, DEFAULT_TORQUE_RATE,
};

fn task(unit: &str) -> Task {
    Task::new(TaskSpec {
        angle_unit: unit.into(),
        via_points: vec![vec![0.0, 1.0], vec![1.0, -1.0], vec![2.0, 0.5]],
        limits: LimitsSpec {
            velocity: vec![1.0, 2.0],
            acceleration: vec![2.0, 3.0],
            jerk: vec![5.0, 6.0],
            ..Default::default()
        },
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn verify_options_by_name_take_the_engines_defaults() {
    assert_eq!(
        VerifyOptions::from_names(None, None, None).unwrap(),
        VerifyOptions::default()
    );
    let o = VerifyOptions::from_names(Some("constrained"), Some(250.0), Some(1e-6)).unwrap();
    assert_eq!(
        o,
        VerifyOptions::new(PathMode::Constrained)
            .torque_rate(250.0)
            .rtol(1e-6)
    );
    assert_eq!(VerifyOptions::default().torque_rate, DEFAULT_TORQUE_RATE);
    let e = VerifyOptions::from_names(Some("diagonal"), None, None).unwrap_err();
    assert_eq!(e, PathMode::parse("diagonal").unwrap_err());
    assert_eq!(e.location().field, "path");
}

#[test]
fn the_plan_defaults_are_the_engines_for_every_front_end() {
    let d = PlanOptions::default();
    assert_eq!((d.method, d.path), (Method::Strict, PathMode::Constrained));
    assert_eq!(d.torque_rate, DEFAULT_TORQUE_RATE);
    assert_eq!(OptionValues::default().resolve(AngleUnit::Rad).unwrap(), d);
}

#[test]
fn a_bound_read_back_through_serde_gives_the_same_floors_and_gaps() {
    let b = lower_bound(&task("rad"));
    let json = serde_json::to_value(&b).unwrap();
    for key in [
        "velocity_acceleration",
        "jerk",
        "per_joint_velocity_acceleration",
        "per_joint_jerk",
        "binding_joint",
        "constrained",
        "constrained_cuts",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
    let back: LowerBound = serde_json::from_value(json).unwrap();
    assert_eq!(back, b);
    // a front end hands back only the fields it keeps: the others read as their defaults, and the
    // floors and the gap depend on the three floors alone
    let partial: LowerBound = serde_json::from_value(serde_json::json!({
        "velocity_acceleration": b.velocity_acceleration,
        "jerk": b.jerk,
        "constrained": b.constrained,
    }))
    .unwrap();
    for path in [PathMode::Constrained, PathMode::Unconstrained] {
        assert_eq!(partial.floor(path), b.floor(path));
        assert_eq!(partial.gap(3.0, path), b.gap(3.0, path));
    }
    assert!(b.floor(PathMode::Constrained) >= b.floor(PathMode::Unconstrained));
    assert!(LowerBound::default()
        .gap(1.0, PathMode::Unconstrained)
        .is_nan());
}

#[test]
fn a_plan_result_serialises_under_the_names_the_python_package_reads() {
    let t = task("deg");
    let o = OptionValues {
        method: Some("paper".into()),
        path: Some("unconstrained".into()),
        ..OptionValues::default()
    };
    let r = plan(&t, &o.resolve(t.angle_unit()).unwrap()).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    assert_eq!(v["method"], "paper");
    assert_eq!(v["path"], "unconstrained");
    assert_eq!(v["duration"].as_f64().unwrap(), r.duration);
    for key in [
        "trajectory",
        "table",
        "stages",
        "search_history",
        "verification",
        "bounds",
        "notes",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    let row = &v["table"][0];
    for key in [
        "joint",
        "assumed_time",
        "initial_time",
        "search_phases",
        "searched_paths",
        "minimized_time",
        "compensated_time",
        "vanished_intervals",
    ] {
        assert!(row.get(key).is_some(), "{key}");
    }
    let step = &v["search_history"][0];
    for key in [
        "joint",
        "phase",
        "theta_add",
        "candidate_time",
        "accepted_time",
        "exchanged",
    ] {
        assert!(step.get(key).is_some(), "{key}");
    }
    // quantities by their report names; every violation and binding with its fields
    let ver = &v["verification"];
    assert_eq!(ver["ok"].as_bool().unwrap(), r.verification.ok);
    for q in r.verification.max_ratio.keys() {
        assert!(ver["max_ratio"].get(q.as_str()).is_some(), "{}", q.as_str());
    }
    for (x, y) in ver["violations"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&r.verification.violations)
    {
        assert_eq!(x["quantity"], y.quantity.as_str());
        assert_eq!(x["joint"].as_u64().unwrap() as usize, y.joint);
    }
    for (x, y) in ver["binding"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&r.verification.binding)
    {
        assert_eq!(x["quantity"], y.quantity.as_str());
        assert_eq!(x["segment"].as_u64().unwrap() as usize, y.segment);
    }
    assert_eq!(
        ver["passages"].as_array().unwrap().len(),
        r.verification.passages.len()
    );
}
