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
    strict_as(&format!("{path:?}"), task, path)
}

/// The strict plan of `task` in `path`, verified; `label` names it in a failure.
fn strict_as(label: &str, task: &Task, path: PathMode) -> ocqs_core::PlanResult {
    let r = plan(task, &PlanOptions::new(Method::Strict, path))
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    assert!(
        r.verification.ok,
        "{label}: {:?}",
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

/// Task `i` of `scale_sweep -- 300 18` (seed 18; `hostile::small_task`).
fn sweep_task(i: u64) -> Task {
    let mut rng = tasks::Rng(18 ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut u = || rng.uniform(0.0, 1.0);
    Task::new(hostile::small_task(&mut u)).expect("a valid task")
}

/// The hostile tasks of `scale_sweep -- 300 18` whose unconstrained plans were internal errors
/// (via points missed: via instants off the pieces; position steps: pieces whose breaks round
/// an ulp off their phases at a large time, or a long cruise from far away whose end the
/// verifier could only compute to ulps of its terms), and one that a drift-free clock alone
/// broke (a phase shorter than an ulp of its start time). Since 2026-12-22 also tasks 134 and
/// 232 (acceleration ramps a few ulps of their start instant long, `J·ulp(t)` over the limit)
/// and 184 (a run back from −5·10¹¹ rad, integrated from there, ended 1.7·10⁻⁴ rad off its
/// stop).
#[test]
fn hostile_tasks_of_seed_18_plan_verified_unconstrained() {
    for i in [6u64, 17, 128, 134, 184, 192, 232, 241, 265, 269, 299] {
        strict_as(
            &format!("task {i}"),
            &sweep_task(i),
            PathMode::Unconstrained,
        );
    }
}

/// The hostile tasks of `scale_sweep -- 300 18` that no constrained design planned ("no
/// constrained strict plan found": the full-space design did not converge, the older designs
/// failed their checks) although their unconstrained plans verify: since 2026-12-22 the
/// portfolio's last resort, the stop-and-go design (`strict/constrained/stop_and_go.rs`), plans
/// them verified.
#[test]
fn hostile_tasks_of_seed_18_plan_verified_constrained() {
    for i in [15u64, 61, 134, 209] {
        strict_as(&format!("task {i}"), &sweep_task(i), PathMode::Constrained);
    }
}

/// Soak tasks 4182 and 30198 of seed 1 (`soak --seed 1 --only I`; 20328 is a third case of the
/// same): strict constrained plans returned with `verification.ok == false` (a velocity 10⁻⁶
/// relative over, a jerk over in its last digits). `strict::check` allowed every joint the largest working-limit margin of any
/// joint (and on the jerk, which gets none), so the full-space design's output, over the limit
/// of a joint planned with its own limits, passed it. The slack is now per joint and per
/// quantity, what its working limits keep below the task's (`WorkingLimits::slack`).
#[test]
fn the_check_allows_a_joint_only_its_own_working_margin() {
    let tasks = [
        (
            4182,
            "angle_unit = \"deg\"
via_points = [[-9.44478190351594, -4.509107525654711], [12.04349375574491, -11.037744237278163], \
[5.295992016074318, -3.497782440594115], [6.378383901841046, 2.619591241726499]]
[limits]
velocity = [4096941.276324331, 0.007278895600855503]
acceleration = [3204.8070648962075, 0.008582747182558206]
jerk = [1189889862.3212838, 23.257598868017986]",
        ),
        (
            30198,
            "angle_unit = \"deg\"
via_points = [[-8438.85929390678, -5371.7034104257655, 13781.347441184098], \
[-6844.8822729403055, 22896.391745651552, -1329.2652705831883], \
[19056.326790608637, -21147.245393086847, -21326.890291482934], \
[2286.516084519276, 2057.0920198248987, -14168.325904470283], \
[17636.50539987101, -6795.974995235324, -1766.3376252518965]]
[limits]
velocity = [1140440531.342544, 573.6049951629349, 606123.7275090261]
acceleration = [1730.470512198365, 11315926817.131643, 3564374.0017214213]
jerk = [931321933.9155673, 0.11178832113152007, 281.95536146154535]",
        ),
    ];
    for (i, toml) in tasks {
        let task = TaskSpec::from_toml_str(toml)
            .and_then(Task::new)
            .unwrap_or_else(|e| panic!("task {i}: {e}"));
        strict_as(&format!("soak task {i}"), &task, PathMode::Constrained);
    }
}

/// Soak task 3577 of seed 1: a start speed of 9·10⁷ °/s carries joint 2 about 10¹⁰ ° past via
/// values 10⁻⁶ ° apart, and back through them at 10⁸ °/s, where its pieces resolve positions only
/// to ~10⁻⁴ °. Its check failed as "internal"; it is a verified plan or an `Infeasible` saying it
/// is not representable at this scale, never an internal error (`strict/representable.rs`).
#[test]
fn a_miss_below_the_double_precision_resolution_is_said_so() {
    let toml = "angle_unit = \"deg\"
via_points = [[-0.000001426514805370582, -0.0000000010879334428797724], \
[0.000002096596139354254, -0.0000006458524085132018], \
[0.0000013203235235379246, -0.0000018143820752905188]]
[limits]
velocity = [0.23745832751888674, 590776180.5454512]
acceleration = [1.5782490315348232, 1288036.3302483072]
jerk = [199201.92457487667, 34756.06421079644]
[boundary]
start_velocity = [-0.01068749473882108, 90851357.77418774]
end_velocity = [0.08840238031914015, -161990468.49948668]
start_acceleration = [-0.5796456362163755, -545136.6377158056]
end_acceleration = [0.1788513894962077, -220331.0560528942]";
    let task = TaskSpec::from_toml_str(toml).and_then(Task::new).unwrap();
    match plan(
        &task,
        &PlanOptions::new(Method::Strict, PathMode::Unconstrained),
    ) {
        Ok(r) => assert!(r.verification.ok, "{:?}", r.verification.violations.first()),
        Err(Error::Infeasible { message, .. }) => {
            assert!(message.starts_with("not representable"), "{message}")
        }
        Err(e) => panic!("{e}"),
    }
}

/// Soak task 70945 of seed 1 and sweep task 170 of seed 18: a joint cruising at its velocity
/// limit for 10¹²–10¹³ s, then a phase shorter than an ulp of that instant, which its piece runs
/// over a whole ulp: the velocity 1.3× (2.2×) over its limit for one ulp. Their checks failed as
/// "internal"; the excess is below the velocity's resolution there (its acceleration over a few
/// ulps of the instant), so it is an `Infeasible` saying it is not representable at this scale
/// (`strict/representable.rs`), or a verified plan.
#[test]
fn a_velocity_over_for_an_ulp_at_a_large_time_is_said_so() {
    let toml = "angle_unit = \"rad\"
via_points = [[1392.474498640429, 1363.2675867263454], [407.02839279768625, -1110.106904991207]]
[limits]
velocity = [0.0000000006431578918016453, 0.00010905733541931844]
acceleration = [0.000021086187162030724, 0.000001583731894616898]
jerk = [0.09905355683655327, 0.000016006079869119936]
[boundary]
start_velocity = [0.00000000029082391224404, 0.000038463958200930426]
end_velocity = [-0.00000000010778277107762218, -0.000016933178288969968]
start_acceleration = [0.0000037250827178234562, -0.00000030941917069510476]
end_acceleration = [-0.000001127791450682213, 0.00000045242121563804073]";
    let soak = TaskSpec::from_toml_str(toml).and_then(Task::new).unwrap();
    for (name, task) in [
        ("soak task 70945", soak),
        ("sweep task 170", sweep_task(170)),
    ] {
        let opts = PlanOptions::new(Method::Strict, PathMode::Unconstrained);
        match plan(&task, &opts) {
            Ok(r) => assert!(r.verification.ok, "{name}: {:?}", r.verification.violations),
            Err(Error::Infeasible { message, .. }) => {
                assert!(
                    message.starts_with("not representable"),
                    "{name}: {message}"
                )
            }
            Err(e) => panic!("{name}: {e}"),
        }
    }
}

/// A strict unconstrained plan of a task file, verified.
fn strict_toml(name: &str, toml: &str) {
    let task = TaskSpec::from_toml_str(toml)
        .and_then(Task::new)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    strict_as(name, &task, PathMode::Unconstrained);
}

/// Soak tasks 1 and 793 of seed 7 (`soak --seed 7 --only I --combo 1`): one joint brakes a
/// boundary speed for 10⁷–10⁸ s, and another's acceleration ramps (A/J of 8·10⁻¹⁰ s, raised
/// to 5·10⁻⁷ s by the floor relative to the shortest segment) then last a few ulps of their
/// start instants: `J·ulp(t)` overshot the acceleration limit by 7.7 % and 38 % (the margin
/// for the time axis is at most 10⁻³ of a limit). The shortest ramp is now also bounded by the
/// time resolution at the plan's end (`strict/working_limits.rs::least_phase`).
#[test]
fn short_ramps_late_in_a_long_plan_stay_within_the_acceleration_limit() {
    strict_toml(
        "soak 7/1",
        r#"angle_unit = "rad"
via_points = [[0.07462198969096699, 0.04162096268333748], [0.017688489830025845, 0.06617436495426231], [0.013701572252255712, -0.0026987630885752516], [-0.0868833009938181, 0.0859665781324678], [-0.09205066806962536, 0.08503708496529674]]
[limits]
velocity = [217102.0144576526, 0.00048781956857786243]
acceleration = [0.0001734597902565143, 0.00003691849163960956]
jerk = [0.0000522255495513882, 45633.87321448645]
[boundary]
start_velocity = [-51879.10312095781, -0.00020619614432779732]
end_velocity = [22531.448921675037, -0.0001557538467341954]
start_acceleration = [0.00007554296794222061, -0.000016019269988478264]
end_acceleration = [-0.000054704305025086654, 0.000016631163079805672]
"#,
    );
    strict_toml(
        "soak 7/793",
        r#"angle_unit = "deg"
via_points = [[0.0000007900857617807395, 0.00000011254699584491198], [-0.0000011424473505335682, -0.0000006924381625227375], [0.0000010375989017814404, -0.0000006143263219464025], [0.00000036744631942895407, -0.0000007740900609027739]]
[limits]
velocity = [0.0000334466235803451, 776.1872483583142]
acceleration = [0.0016176877118565885, 0.00002786034419785394]
jerk = [1253.1995307838874, 7240105.072356425]
[boundary]
start_velocity = [-0.000002246460408093123, -167.36500319213252]
end_velocity = [-0.000008338119847114775, -330.94730402008906]
start_acceleration = [0.0008032028525664646, -0.000011784034586658015]
end_acceleration = [-0.0005611406965637062, -0.000009774814368320529]
"#,
    );
}

/// Soak task 1759 of seed 7: the jerk limit lowered for the time axis (a 2.4·10¹⁰ s plan,
/// another joint's brake) must not make a boundary state infeasible — the second joint's start, at
/// 0.002 rad/s with 0.65 rad/s² along the motion, reaches 0.056 rad/s under a lowered jerk,
/// over its 0.020 rad/s limit, and the plan was refused with that (false) reason; the jerk
/// is now kept where the boundary states need it (`working_limits::least_jerk_factor`).
#[test]
fn the_jerk_lowered_for_the_time_axis_keeps_boundary_states_feasible() {
    strict_toml(
        "soak 7/1759",
        r#"angle_unit = "rad"
via_points = [[10053.265818608075, -506.47787692487555], [5915.936014519872, -7133.734576538215], [14538.399854408222, 17226.53904880316]]
[limits]
velocity = [805432.9889809627, 0.019845299866303737]
acceleration = [0.000052735505132838135, 1.4459799359930159]
jerk = [0.002838766484321136, 428.7083005503932]
[boundary]
start_velocity = [335632.7634831017, -0.0020533447150844026]
end_velocity = [306819.01572185877, -0.00951163493203623]
start_acceleration = [0.000022993595591597774, -0.6546122171986937]
end_acceleration = [0.000015741071346687297, -0.6909588409507242]
"#,
    );
}

/// Soak task 2551 of seed 7: a run of the second joint is stretched to the slow joint's 2.9·10⁹ s, a
/// cruise at 1.1·10⁻¹² rad/s whose velocity, the residue of its ramps', carries their rounding
/// (10⁻¹⁷ rad/s): at the cruise's end the joint was 8·10⁻⁹ rad off, and the next run, starting
/// at its exact stop, showed a position jump. The cruise now bridges the ramps before it and
/// those after it, laid out from the run's exact end (`anchor::bridged`).
#[test]
fn a_long_slow_cruise_ends_on_its_stop() {
    strict_toml(
        "soak 7/2551",
        r#"angle_unit = "rad"
via_points = [[0.003162984244480817, 0.00003757653314844133, 0.004863778034834102], [-0.006307013949610146, 0.002625522385042065, -0.00024251851548565495], [0.009874871393958852, -0.00008992683885198994, -0.006270601822542429], [0.004374799770775882, 0.007708154514607164, 0.006274431786202373], [0.005812295770574819, 0.006189206821873477, -0.004944271571542263]]
[limits]
velocity = [0.4652824508954108, 0.04376019888036058, 0.2723142583923264]
acceleration = [0.00000000024125842676699455, 0.37205568281263, 0.00021861735085098433]
jerk = [0.00000000580785177246264, 2.105568723955963, 0.0000008865082869695528]
[boundary]
start_velocity = [0.1427417056183794, -0.0004792898281960896, -0.001427741735234743]
end_velocity = [-0.14258662129312313, 0.003426782942642158, 0.028643150836123406]
start_acceleration = [-0.00000000010364155348843516, 0.0904002850483424, -0.000003118153343357177]
end_acceleration = [-0.00000000011586155712869257, -0.0484107172048899, 0.00007138912433128157]
"#,
    );
}

/// Soak tasks 97, 187, 481 and 763 of seed 7: a boundary speed braked at a small acceleration
/// stops 10⁷–10²⁷ (rad or °) beyond the via values, and the run back was integrated from that
/// far stop, so every state near its end carried ulps of the far position: the run ended off
/// the turn it stops at (task 763: at 9216 instead of 8703.78 °, ulps of 5·10²⁷ being 10¹²) and
/// the cubic piece arriving from far away showed a via value passed near its end only to ulps
/// of its start (task 481: −476 instead of −473.78 rad). Such a run is now laid out from its
/// exact end (`strict/unconstrained/anchor.rs`).
#[test]
fn runs_back_from_far_brake_stops_meet_their_via_values() {
    strict_toml(
        "soak 7/97",
        r#"angle_unit = "deg"
via_points = [[0.13172640009040368], [-1.229669098019678], [-0.1376382994413746], [0.7185058936308578], [3.139342578288086]]
[limits]
velocity = [152.39226635460747]
acceleration = [0.0000008916542912807291]
jerk = [80.96400208123065]
[boundary]
start_velocity = [62.597014299066515]
end_velocity = [-4.413903540280689]
start_acceleration = [-0.00000000878801899030675]
end_acceleration = [-0.00000016946696824225845]
"#,
    );
    strict_toml(
        "soak 7/187",
        r#"angle_unit = "deg"
via_points = [[391.5963364327748], [608.2690397290747], [421.7528380306995], [-314.98550417147663]]
[limits]
velocity = [106347947868.75421]
acceleration = [28.58827710467825]
jerk = [1346730477.570388]
[boundary]
start_velocity = [-18857040746.461056]
end_velocity = [42534013019.763565]
start_acceleration = [7.4112788399035185]
end_acceleration = [10.444419446475594]
"#,
    );
    strict_toml(
        "soak 7/481",
        r#"angle_unit = "rad"
via_points = [[1331.5285464497267, 83.4304747185309], [-473.78084853111466, 1354.613463461626], [-1222.0291483558028, 469.9054147781793], [1222.926245992716, -746.9282441577478], [-655.474001599355, -1643.8740113419046]]
[limits]
velocity = [6414503499.852943, 953393.9698942474]
acceleration = [84.11492820965928, 598.5974216002156]
jerk = [16087.513504859073, 923505.0748533715]
[boundary]
start_velocity = [3086430542.644033, 64802.39280825449]
end_velocity = [-2226386943.392557, 323371.61295754387]
start_acceleration = [36.31326927945888, -174.55901515788133]
end_acceleration = [-26.65486163084379, 204.25370763484923]
"#,
    );
    strict_toml(
        "soak 7/763",
        r#"angle_unit = "deg"
via_points = [[-116792.90063258432, -179623.8396864299, 151782.5188383956], [-73274.4867083004, -16892.527818398485, 18280.11846747511], [15281.017960488398, 112164.49291254001, -31820.455472037156], [8703.777753416995, -128300.21813212064, -28131.949887514333], [78604.29892196142, -16140.183589423368, 99952.68633015043]]
[limits]
velocity = [1172818051.9593103, 82.31192980767389, 63.58664465007526]
acceleration = [0.02428503398622717, 0.08423545315209217, 0.08437290832121642]
jerk = [0.0680794793241353, 0.007589733855262991, 0.009283115557239882]
[boundary]
start_velocity = [518037861.23196405, -7.988802776687277, 12.569402241521418]
end_velocity = [-128292368.82902129, 19.93011435023065, 5.221298094394731]
start_acceleration = [-0.005156707160758093, -0.00359420957663078, -0.0020815999864526643]
end_acceleration = [0.010210205689463304, -0.017420978054516652, -0.03266763456790049]
"#,
    );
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
