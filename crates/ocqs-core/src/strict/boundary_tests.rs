//! Moving boundaries in the unconstrained strict planner, against the independent test of
//! `strict::boundary`: the planner refuses only what no trajectory can do (or, with boundary
//! accelerations, the documented limitations), and everything it returns verifies.

use crate::bounds::lower_bound;
use crate::error::Error;
use crate::options::{Method, PlanOptions};
use crate::strict::boundary::obstructions;
use crate::strict::plan_strict;
use crate::task::{BoundarySpec, LimitsSpec, Task, TaskSpec, Timing};
use crate::units::PathMode;
use proptest::prelude::*;

fn opts() -> PlanOptions {
    PlanOptions {
        method: Method::Strict,
        path: PathMode::Unconstrained,
        ..Default::default()
    }
}

/// Plan, and when planned: the exact check, the verifier, above the jerk floor (to its 1e-7
/// precision). Returns the planner's result.
fn plan_checked(task: &Task) -> Result<crate::trajectory::Trajectory, Error> {
    let out = plan_strict(task, &opts())?;
    let traj = out.trajectory;
    super::check(&traj, task, false).expect("check");
    let v = crate::verify::verify(
        &traj,
        task,
        &crate::verify::VerifyOptions {
            path: PathMode::Unconstrained,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(v.ok, "verifier: {:?}", v.violations);
    let floor = lower_bound(task).jerk;
    assert!(
        traj.duration() >= floor * (1.0 - 1e-7),
        "{} below the jerk floor {floor}",
        traj.duration()
    );
    Ok(traj)
}

fn one_joint(via: &[f64], lim: (f64, f64, f64), range: Option<[f64; 2]>, b: [f64; 4]) -> Task {
    Task::new(TaskSpec {
        angle_unit: "rad".into(),
        via_points: via.iter().map(|&q| vec![q]).collect(),
        limits: LimitsSpec {
            velocity: vec![lim.0],
            acceleration: vec![lim.1],
            jerk: vec![lim.2],
            position: range.map(|r| vec![r]),
            ..Default::default()
        },
        boundary: BoundarySpec {
            start_velocity: Some(vec![b[0]]),
            start_acceleration: Some(vec![b[1]]),
            end_velocity: Some(vec![b[2]]),
            end_acceleration: Some(vec![b[3]]),
        },
        ..Default::default()
    })
    .unwrap()
}

/// Hand case: moving at 0.8 rad/s toward a turn 0.1 rad ahead (V = A = J = 1); the hardest stop
/// needs 0.8 − 1/6 + 0.3²/2 = 0.678 rad, so the joint must pass the turn value, stop beyond it
/// and come back — planned, verified, the via value passed, inside the range [−2, 1].
#[test]
fn a_start_velocity_toward_a_near_turn_overshoots_it() {
    let task = one_joint(
        &[0.0, 0.1, -1.0],
        (1.0, 1.0, 1.0),
        Some([-2.0, 1.0]),
        [0.8, 0.0, 0.0, 0.0],
    );
    assert!(obstructions(&task).is_empty());
    let traj = plan_checked(&task).expect("feasible by overshooting");
    let p = &traj.joints()[0];
    let t1 = traj.via_times()[1][0];
    assert!((p.eval(t1, 0) - 0.1).abs() < 1e-7, "via value passed");
    assert!(
        p.eval(t1, 1) > 0.0,
        "crossed while still moving: an overshoot"
    );
    let peak = (0..=2000)
        .map(|i| p.eval(traj.duration() * i as f64 / 2000.0, 0))
        .fold(f64::MIN, f64::max);
    let need = 0.8 - 1.0 / 6.0 + 0.045;
    assert!(peak >= need - 1e-3 && peak <= 1.0, "peak {peak}");
}

/// The same with the position limit at 0.5 rad: stopping needs 0.678 rad, so no trajectory
/// exists — `Infeasible` naming joint 0 and `start_velocity`, confirmed by the independent test.
#[test]
fn an_overshoot_past_the_position_limit_is_infeasible() {
    let task = one_joint(
        &[0.0, 0.1, -1.0],
        (1.0, 1.0, 1.0),
        Some([-2.0, 0.5]),
        [0.8, 0.0, 0.0, 0.0],
    );
    let obs = obstructions(&task);
    assert_eq!(obs.len(), 1);
    assert_eq!((obs[0].joint, obs[0].field), (0, "start_velocity"));
    match plan_checked(&task) {
        Err(Error::Infeasible { at, message }) => {
            assert_eq!((at.field.as_str(), at.joint), ("start_velocity", Some(0)));
            assert!(message.contains("position limit"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

/// The end's mirror image: arriving at the last via value (0.9) at −0.8 rad/s along the last run
/// from a turn at 1.0 needs a run-up of 0.678 rad, so the joint turns beyond 1.0.
#[test]
fn an_end_velocity_after_a_near_turn_turns_beyond_it() {
    let task = one_joint(
        &[0.0, 1.0, 0.9],
        (1.0, 1.0, 1.0),
        Some([-1.0, 2.0]),
        [0.0, 0.0, -0.8, 0.0],
    );
    let traj = plan_checked(&task).expect("feasible by turning beyond the turn value");
    let p = &traj.joints()[0];
    let peak = (0..=2000)
        .map(|i| p.eval(traj.duration() * i as f64 / 2000.0, 0))
        .fold(f64::MIN, f64::max);
    assert!((0.9 + 0.678 - 1e-3..=2.0).contains(&peak), "peak {peak}");
    // with the range ending at 1.4 the run-up cannot fit
    let task = one_joint(
        &[0.0, 1.0, 0.9],
        (1.0, 1.0, 1.0),
        Some([-1.0, 1.4]),
        [0.0, 0.0, -0.8, 0.0],
    );
    assert!(!obstructions(&task).is_empty());
    match plan_checked(&task) {
        Err(Error::Infeasible { at, .. }) => {
            assert_eq!((at.field.as_str(), at.joint), ("end_velocity", Some(0)))
        }
        other => panic!("{other:?}"),
    }
}

/// A random moving-boundary task: 1–4 joints, 2–8 via points, limits over two orders of
/// magnitude, boundary velocities up to 0.9 V of either sign; half the tasks with a position
/// range a random margin (often tight) around the via values; with `accel`, boundary
/// accelerations up to 0.5 A too.
fn moving_task() -> impl Strategy<Value = (TaskSpec, bool)> {
    (1usize..=4, 2usize..=8, any::<bool>(), any::<bool>()).prop_flat_map(|(nj, nv, ranged, acc)| {
        (
            prop::collection::vec(prop::collection::vec(-3.0f64..3.0, nj), nv),
            prop::collection::vec((0.1f64..10.0, 0.1f64..10.0, 0.1f64..10.0), nj),
            prop::collection::vec((-0.9f64..0.9, -0.5f64..0.5, -0.9f64..0.9, -0.5f64..0.5), nj),
            prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), nj),
        )
            .prop_map(move |(via, lims, b, margin)| {
                let fa = if acc { 1.0 } else { 0.0 };
                let position = ranged.then(|| {
                    (0..nj)
                        .map(|j| {
                            let lo = via.iter().map(|r| r[j]).fold(f64::INFINITY, f64::min);
                            let hi = via.iter().map(|r| r[j]).fold(f64::NEG_INFINITY, f64::max);
                            // margins spread over orders of magnitude: 1e-3 .. 1 rad
                            let m = |u: f64| 10f64.powf(-3.0 + 3.0 * u);
                            [lo - m(margin[j].0), hi + m(margin[j].1)]
                        })
                        .collect()
                });
                let spec = TaskSpec {
                    angle_unit: "rad".into(),
                    via_points: via,
                    limits: LimitsSpec {
                        velocity: lims.iter().map(|l| l.0).collect(),
                        acceleration: lims.iter().map(|l| l.1).collect(),
                        jerk: lims.iter().map(|l| l.2).collect(),
                        position,
                        ..Default::default()
                    },
                    boundary: BoundarySpec {
                        start_velocity: Some(b.iter().zip(&lims).map(|(b, l)| b.0 * l.0).collect()),
                        start_acceleration: Some(
                            b.iter().zip(&lims).map(|(b, l)| fa * b.1 * l.1).collect(),
                        ),
                        end_velocity: Some(b.iter().zip(&lims).map(|(b, l)| b.2 * l.0).collect()),
                        end_acceleration: Some(
                            b.iter().zip(&lims).map(|(b, l)| fa * b.3 * l.1).collect(),
                        ),
                    },
                    ..Default::default()
                };
                (spec, acc)
            })
    })
}

/// Whether joint j's boundary state on `field`'s side has an acceleration opposing its velocity
/// (at the end: in the time-reversed motion), the condition of the documented limitations.
fn opposing(task: &Task, j: usize, field: &str) -> bool {
    let (v, a) = if field.starts_with("start") {
        (task.start_velocity()[j], task.start_acceleration()[j])
    } else {
        (-task.end_velocity()[j], task.end_acceleration()[j])
    };
    v * a < 0.0
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(128)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]
    /// Every output verifies (exact check, verifier, above the jerk floor). Every refusal is an
    /// `Infeasible` for a boundary field of a joint, and is either confirmed by the independent
    /// stopping-distance test, or one of the documented planner limitations: a boundary
    /// acceleration opposing the velocity (braked to a = 0), a start and an end that push the
    /// same stop of a joint, a stop that fits but whose turn acceleration leaves
    /// the neighbouring runs short of room (cascades beyond one more turn are not tried), or
    /// (`duration`) a joint with moving boundaries that
    /// cannot be slowed to the common time. Conversely, a task the independent test rules out is
    /// never planned.
    #[test]
    fn moving_boundaries_are_refused_only_when_impossible((spec, _acc) in moving_task()) {
        let task = Task::new(spec).unwrap();
        let obs = obstructions(&task);
        match plan_checked(&task) {
            Ok(_) => prop_assert!(obs.is_empty(), "planned, but {obs:?}"),
            Err(Error::Infeasible { at, message }) => {
                let j = at.joint.expect("names a joint");
                let field = at.field.as_str();
                // documented limitation (docs/strict.md §8): a joint whose moving boundary
                // forces a large turn acceleration cannot always be slowed to a much longer
                // common time (no stop at rest to dwell at, no run that stretches that far)
                if field == "duration" {
                    prop_assert!(message.contains("cannot slow this joint"), "{message}");
                    prop_assert!(
                        task.start_velocity()[j] != 0.0 || task.end_velocity()[j] != 0.0
                            || task.start_acceleration()[j] != 0.0
                            || task.end_acceleration()[j] != 0.0
                    );
                    return Ok(());
                }
                prop_assert!(
                    ["start_velocity", "start_acceleration", "end_velocity", "end_acceleration"]
                        .contains(&field),
                    "{field}: {message}"
                );
                let confirmed = obs.iter().any(|o| o.joint == j);
                // both boundaries of the joint move, and push the same stop
                let coupled = message.contains("together")
                    && task.start_velocity()[j] != 0.0
                    && task.end_velocity()[j] != 0.0;
                let documented = message.contains("planner limitation")
                    && (opposing(&task, j, field) || message.contains("next to turn"));
                prop_assert!(
                    confirmed || coupled || documented,
                    "refused joint {j} {field}: {message}; independent test: {obs:?}"
                );
            }
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

/// Soak task 12253 (seed 1, `soak --seed 1 --only 12253`): the end state, braked to rest in
/// reversed time, stops before the start, past the only run's turn, which the per-joint layout
/// cannot take.
fn brake_past_a_turn_task() -> Task {
    let spec = TaskSpec::from_toml_str(
        r#"
angle_unit = "deg"
via_points = [[-250.10049697455156], [-259.88793667009804]]
[limits]
velocity = [3445701.986181252]
acceleration = [963025.535680001]
jerk = [5742.177452452828]
[boundary]
start_velocity = [355065.6575262613]
end_velocity = [1066799.9127303748]
start_acceleration = [-22138.339832217036]
end_acceleration = [217220.40896207892]
"#,
    )
    .unwrap();
    Task::new(spec).unwrap()
}

/// Whether `notes` say that the constrained plan stands in for the per-joint planner's refusal.
fn noted_in_place(notes: &[String]) -> bool {
    notes
        .iter()
        .any(|n| n.contains("could not brake the boundary velocity"))
}

/// [`brake_past_a_turn_task`]: the constrained strict plan passes the via points and is returned
/// in its place, verified on the unconstrained path, noted, and above the unconstrained floors.
#[test]
fn a_brake_past_a_turn_returns_the_constrained_plan() {
    let task = brake_past_a_turn_task();
    let res = refused_then_planned(&task);
    assert!(noted_in_place(&res.notes), "{:?}", res.notes);
    // the layout that passes the turn planned it too, more slowly, and a note says so
    let passing = super::unconstrained::plan_passing_turns(&task, None).unwrap();
    assert!(passing.trajectory.duration() > res.duration);
    assert!(
        res.notes
            .iter()
            .any(|n| n.contains("pass the turns they reach planned")),
        "{:?}",
        res.notes
    );
}

/// The first per-joint layout refuses `task` with a brake past a turn, and `plan` returns a
/// verified plan no shorter than the unconstrained floors: that plan.
fn refused_then_planned(task: &Task) -> crate::plan::PlanResult {
    let refused = super::unconstrained::plan(task).unwrap_err();
    assert!(
        super::unconstrained::is_brake_past_turn(&refused),
        "{refused}"
    );
    let res = crate::plan::plan(task, &opts()).unwrap();
    assert!(res.verification.ok, "{:?}", res.verification.violations);
    let floor = res.bounds.jerk.max(res.bounds.velocity_acceleration);
    assert!(
        res.duration >= floor * (1.0 - 1e-7),
        "{} < {floor}",
        res.duration
    );
    res
}

/// Soak tasks (seed 1) whose boundary brake the per-joint layout refuses and the constrained
/// planner cannot plan either: 14101 (the end's brake, time reversed, stops behind the start,
/// which moves), 18538 (behind the stop placed for a start moving away) and 11981 (the start's
/// brake, not forced, passes the first turn; the end's stops behind the start's brake).
fn brakes_past_turns_without_constrained_plan() -> Vec<Task> {
    [
        r#"
angle_unit = "rad"
via_points = [[-19.52118470509764, 22.880777947080272], [-9.880468793484944, -2.685093833781158]]
[limits]
velocity = [32765.91174764256, 560018.4799074624]
acceleration = [108178534.65519397, 5352.237166045271]
jerk = [35529978284.37671, 18629127939.51324]
[boundary]
start_velocity = [5355.628669841819, 42562.8470436074]
end_velocity = [-11093.476549154033, 253000.94755066058]
start_acceleration = [816999.6549630548, 1650.0515676103857]
end_acceleration = [-51094261.44409615, 1103.6824438002054]
"#,
        r#"
angle_unit = "deg"
via_points = [[31.730028716662687, 19.666067426467002], [-19.870090342446506, -53.281627372012885]]
[limits]
velocity = [9964.519155937061, 16.86563876213422]
acceleration = [4830.161179026808, 0.1734799412147642]
jerk = [223.3298495795847, 0.0007865088376128174]
[boundary]
start_velocity = [974.4533817210468, 3.5261423577756186]
end_velocity = [865.5429959475642, -1.4906027780472926]
start_acceleration = [195.38757183098673, 0.019455001596607204]
end_acceleration = [1592.5952227302735, 0.05942365722914845]
"#,
        r#"
angle_unit = "rad"
via_points = [[0.000006814268341707986, 0.00000582132072933557, -0.000009440011814793412], [0.0000032991809556990768, 0.0000022810199575967416, -0.000007608683160845306], [-0.0000015484443966922218, 0.000008294601075934484, 0.0000033025457113672943], [-0.000009285297531389735, -0.000005001095205701747, 0.0000007362391996935367], [-0.0000037120457713965507, -0.000008951650542259908, -0.000004686309467731277]]
[limits]
velocity = [124928.40186994986, 398735248.5919341, 3751648863.487634]
acceleration = [12151017.598358344, 1.2127368504871714, 9211.58216253829]
jerk = [37319352.00976471, 271819.21855806146, 870585.343820262]
[boundary]
start_velocity = [42101.776265587556, -130542579.88274954, -591934035.7488908]
end_velocity = [-45697.1098002199, 174055645.24553373, -896539391.1072657]
start_acceleration = [-3051127.286607825, -0.1411408941661743, -2754.871359090101]
end_acceleration = [-3436509.9880560795, 0.5934156090165278, -1940.9668993298608]
"#,
    ]
    .iter()
    .map(|toml| Task::new(TaskSpec::from_toml_str(toml).unwrap()).unwrap())
    .collect()
}

/// [`brakes_past_turns_without_constrained_plan`]: the layout whose brakes pass the turns plans
/// each task, verified, without the constrained plan's note, above the unconstrained floors, and
/// retimed to a longer duration too (before: the brake refusal, fastest and retimed).
#[test]
fn a_brake_past_a_turn_is_laid_out_passing_it() {
    for task in brakes_past_turns_without_constrained_plan() {
        let res = refused_then_planned(&task);
        assert!(!noted_in_place(&res.notes), "{:?}", res.notes);
        let longer = res.duration * 1.01;
        let timed = opts().timing(Timing::default().duration(longer));
        let res = crate::plan::plan(&task, &timed).unwrap();
        assert!(res.verification.ok, "{:?}", res.verification.violations);
        assert!(
            (res.duration - longer).abs() <= 1e-9 * longer,
            "{}",
            res.duration
        );
    }
}

/// [`brake_past_a_turn_task`] retimed (`duration`, `min_duration`, `cycle`, both of the first and
/// last): the per-joint planner refuses every target the same way, and the constrained plan
/// re-planned at the instants asked for takes its place, verified on the unconstrained path,
/// noted, and lasting what was asked (before: the brake refusal, under every timing option).
#[test]
fn a_brake_past_a_turn_is_retimed_by_the_constrained_plan() {
    let task = brake_past_a_turn_task();
    let fastest = crate::plan::plan(&task, &opts()).unwrap().duration;
    let (longer, dt) = (fastest * 1.01, 0.004);
    let on_cycle = (longer / dt).ceil() * dt;
    for (timing, total) in [
        (Timing::default().duration(longer), Some(longer)),
        (Timing::default().min_duration(longer), Some(longer)),
        (Timing::default().cycle(dt), None),
        (
            Timing::default().duration(on_cycle).cycle(dt),
            Some(on_cycle),
        ),
    ] {
        let res = crate::plan::plan(&task, &opts().timing(timing.clone())).unwrap();
        assert!(
            res.verification.ok,
            "{timing:?}: {:?}",
            res.verification.violations
        );
        assert!(noted_in_place(&res.notes), "{timing:?}: {:?}", res.notes);
        let d = res.duration;
        if let Some(t) = total {
            assert!((d - t).abs() <= 1e-9 * t, "{timing:?}: {d} s, not {t} s");
        }
        if timing.cycle.is_some() {
            let k = (d / dt).round();
            assert!(
                k * dt >= fastest && (k * dt - d).abs() <= 1e-9 * d,
                "{timing:?}: {d} s"
            );
        }
    }
}
