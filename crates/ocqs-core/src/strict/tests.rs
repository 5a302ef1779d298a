//! Tests of the strict planner: the paper's case, and properties over random tasks.

use crate::bounds::lower_bound;
use crate::examples::puma600_kinematic_spec;
use crate::options::PlanOptions;
use crate::strict::constrained::LpOptions;
use crate::strict::plan_strict;
use crate::task::{BoundarySpec, LimitsSpec, Task, TaskSpec};
use crate::trajectory::Trajectory;
use crate::units::PathMode;
use proptest::prelude::*;

fn opts(path: PathMode) -> PlanOptions {
    PlanOptions {
        method: crate::options::Method::Strict,
        path,
        ..Default::default()
    }
}

/// The LP design's options for the debug test runs (the defaults in release).
fn light_lp() -> LpOptions {
    if cfg!(debug_assertions) {
        LpOptions {
            pieces: 6,
            budget: 20_000,
        }
    } else {
        LpOptions::default()
    }
}

/// The independent verifier accepts `traj` for `task` in `path` mode (shared by the strict
/// planners' tests).
pub(crate) fn assert_verified(traj: &Trajectory, task: &Task, path: PathMode) {
    let v = crate::verify::verify(traj, task, &crate::verify::VerifyOptions::new(path)).unwrap();
    assert!(v.ok, "{v}");
}

/// A retimed plan of task `name` verifies and lasts at least `at_least` seconds, exactly the
/// `duration` asked for when there is one (shared by the retiming tests).
pub(crate) fn assert_retimed(
    name: &str,
    res: &crate::plan::PlanResult,
    timing: &crate::task::Timing,
    at_least: f64,
) {
    use crate::numeric::tolerance::DURATION_RTOL;
    assert!(
        res.verification.ok,
        "{name}, {timing:?}: {}",
        res.verification
    );
    assert!(
        res.duration >= at_least * (1.0 - DURATION_RTOL),
        "{name}, {timing:?}: {} s",
        res.duration
    );
    if let Some(d) = timing.duration {
        assert!(
            (res.duration - d).abs() <= DURATION_RTOL * d,
            "{name}: {}",
            res.duration
        );
    }
}

#[test]
fn puma_unconstrained_meets_the_goal() {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let out = plan_strict(&task, &opts(PathMode::Unconstrained)).unwrap();
    assert_verified(&out.trajectory, &task, PathMode::Unconstrained);
    let b = lower_bound(&task);
    let t = out.trajectory.duration();
    eprintln!("unconstrained {t} floor {} {:?}", b.jerk, out.stages);
    // the floors are certificates (bounds: rounding margin included): no tolerance
    assert!(t >= b.jerk, "{t} below the floor {}", b.jerk);
    assert!(t <= 13.9, "{t}");
}

#[test]
fn puma_constrained_is_feasible_and_improves_on_stopping() {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let out = super::constrained::plan_with(&task, &light_lp()).unwrap();
    assert_verified(&out.trajectory, &task, PathMode::Constrained);
    let b = lower_bound(&task);
    let t = out.trajectory.duration();
    eprintln!(
        "constrained {t} floor {} (constrained floor {}) {:?} {:?}",
        b.jerk, b.constrained, out.stages, out.notes
    );
    assert!(t >= b.jerk, "{t} below the floor {}", b.jerk);
    assert!(
        t >= b.constrained,
        "{t} below the constrained floor {}",
        b.constrained
    );
    // the portfolio holds the spline baseline, so it is never slower than it
    let lin = crate::lin1983::plan_lin1983(&task).unwrap();
    assert!(t <= lin.trajectory.duration() * (1.0 + 1e-12), "{t}");
    assert!(
        out.notes.iter().any(|n| n.contains("won")),
        "{:?}",
        out.notes
    );
}

/// The profile design alone: feasible, and each search stage only gains (block moves keep a move
/// only when the exact cost falls; the seeded start is kept only when it ends faster).
#[test]
fn puma_constrained_profile_design_only_gains() {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let lin = crate::lin1983::plan_lin1983(&task).unwrap();
    let out = super::constrained::plan_profiles(&task, Some(&lin.trajectory)).unwrap();
    assert_verified(&out.trajectory, &task, PathMode::Constrained);
    let t = out.trajectory.duration();
    eprintln!("profile design {t} {:?}", out.stages);
    let stop_all = out.stages[0].1;
    let from_rest = out.stages[1].1;
    assert!(from_rest < stop_all, "{from_rest} vs {stop_all}");
    assert!(t <= from_rest * (1.0 + 1e-12), "{t} vs {from_rest}");
    // the seeded start was tried (the spline states can be relaxed into a feasible start)
    assert_eq!(out.stages.len(), 3, "{:?}", out.stages);
}

/// A random task: joints 1–7, via points 2–`max_via`, limits over two orders of magnitude,
/// boundary velocities (and accelerations) a fraction of the limits, of either sign.
pub(crate) fn random_task(max_via: usize) -> impl Strategy<Value = TaskSpec> {
    (1usize..=7, 2usize..=max_via, any::<bool>()).prop_flat_map(|(nj, nv, bnd)| {
        (
            prop::collection::vec(prop::collection::vec(-3.0f64..3.0, nj), nv),
            prop::collection::vec((0.1f64..10.0, 0.1f64..10.0, 0.1f64..10.0), nj),
            prop::collection::vec((-0.5f64..0.5, -0.3f64..0.3, -0.5f64..0.5, -0.3f64..0.3), nj),
        )
            .prop_map(move |(via, lims, b)| {
                let mut via = via;
                // repeated values (plateaus) happen in practice: make some
                if nv > 3 {
                    via[2] = via[1].clone();
                }
                let f = if bnd { 1.0 } else { 0.0 };
                TaskSpec {
                    angle_unit: "rad".into(),
                    via_points: via,
                    limits: LimitsSpec {
                        velocity: lims.iter().map(|l| l.0).collect(),
                        acceleration: lims.iter().map(|l| l.1).collect(),
                        jerk: lims.iter().map(|l| l.2).collect(),
                        ..Default::default()
                    },
                    boundary: BoundarySpec {
                        start_velocity: Some(
                            b.iter().zip(&lims).map(|(b, l)| f * b.0 * l.0).collect(),
                        ),
                        start_acceleration: Some(
                            b.iter().zip(&lims).map(|(b, l)| f * b.1 * l.1).collect(),
                        ),
                        end_velocity: Some(
                            b.iter().zip(&lims).map(|(b, l)| f * b.2 * l.0).collect(),
                        ),
                        end_acceleration: Some(
                            b.iter().zip(&lims).map(|(b, l)| f * b.3 * l.1).collect(),
                        ),
                    },
                    ..Default::default()
                }
            })
    })
}

/// Cases of the random-task property: `PROPTEST_CASES` when set (e.g. 5000 for the issue's
/// "thousands of random tasks"), else a modest default that keeps the debug `cargo test` short.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(32)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]
    /// Every strict output passes the exact check (limits, via points passed at the recorded
    /// times, boundary) and the verifier, lies above both floors, and the jerk floor lies above
    /// the velocity–acceleration floor; tasks of 1–7 joints and 2–50 via points. Boundary states
    /// that cannot be met are an `Infeasible` error naming a joint, never a panic.
    #[test]
    fn strict_outputs_are_feasible_and_above_the_floors(spec in random_task(50), constrained in any::<bool>()) {
        // constrained tasks are cut to 20 via points: the portfolio's Lin 1983 member alone can
        // take minutes on 50 in a test build (unconstrained keeps all 50)
        let mut spec = spec;
        if constrained {
            spec.via_points.truncate(20);
        }
        let task = Task::new(spec).unwrap();
        let path = if constrained { PathMode::Constrained } else { PathMode::Unconstrained };
        let b = lower_bound(&task);
        prop_assert!(b.jerk >= b.velocity_acceleration);
        prop_assert!(b.constrained >= b.jerk);
        let planned = if constrained {
            super::constrained::plan_with(&task, &LpOptions { pieces: 3, budget: 600 })
        } else {
            plan_strict(&task, &opts(path))
        };
        match planned {
            Ok(out) => {
                let t = out.trajectory.duration();
                prop_assert!(t >= b.jerk, "{t} < floor {}", b.jerk);
                if constrained {
                    prop_assert!(t >= b.constrained, "{t} < constrained floor {}", b.constrained);
                }
                // every block floor holds between the recorded passages, joint by joint
                let bf = crate::bounds::constrained::BlockFloors::new(&task);
                let vt = out.trajectory.via_times();
                for j in 0..task.n_joints() {
                    for a in 0..vt.len() {
                        for bb in a + 1..vt.len() {
                            let f = bf.joint_block(j, a, bb);
                            prop_assert!(vt[bb][j] - vt[a][j] >= f * (1.0 - 1e-9) - 1e-12,
                                "joint {j} via {a}..{bb}: {} < block floor {f}", vt[bb][j] - vt[a][j]);
                        }
                    }
                }
                prop_assert!(super::check(&out.trajectory, &task, constrained).is_ok());
                let v = crate::verify::verify(&out.trajectory, &task, &crate::verify::VerifyOptions {
                    path, ..Default::default()
                }).unwrap();
                prop_assert!(v.ok, "verifier: {:?}", v.violations);
            }
            Err(crate::error::Error::Infeasible { at, .. }) => {
                prop_assert!(at.joint.is_some(), "{at:?}");
            }
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

/// Found by hypothesis (tests/test_verify.py): the LP design's knot states met its equalities only
/// to ~3e-9, a velocity step the verifier (rtol 1e-9) reads as an infinite acceleration. The LP
/// output is now re-integrated exactly (`polish`); the plan must verify with no violation.
#[test]
fn lp_design_output_is_exactly_continuous() {
    let via = [
        1.7258483004029372,
        -1.0401700560281444,
        -0.9146631838444239,
        -0.5,
        -0.25,
        0.0,
    ];
    let spec = TaskSpec {
        angle_unit: "rad".into(),
        via_points: via.iter().map(|&x| vec![x, -0.5 * x]).collect(),
        limits: LimitsSpec {
            velocity: vec![1.5, 3.0],
            acceleration: vec![1.0, 1.0],
            jerk: vec![1.0, 0.5],
            ..Default::default()
        },
        ..Default::default()
    };
    let task = Task::new(spec).unwrap();
    let res = crate::plan(&task, &opts(PathMode::Constrained)).unwrap();
    assert!(res.verification.ok, "{}", res.verification);
    assert!(res.duration >= lower_bound(&task).constrained);
}

/// Brent's minimiser against a dense scan (10^5 points) on unimodal functions: smooth, with a
/// kink at the minimum, flat-bottomed, and minima at either end.
#[test]
fn brent_finds_the_minimum() {
    use crate::numeric::brent_min;
    // (function, lower end, upper end)
    type Case = (Box<dyn Fn(f64) -> f64>, f64, f64);
    let cases: Vec<Case> = vec![
        (Box::new(|x: f64| (x - 0.3).powi(2) + 1.0), 0.0, 2.0),
        (Box::new(|x: f64| (x - 1.234).abs() + 0.1 * x), 0.0, 3.0),
        (
            Box::new(|x: f64| (x - 0.7).max(0.0).powi(3) - x.min(0.7)),
            0.0,
            1.0,
        ),
        (Box::new(|x: f64| x * x * x), 0.0, 5.0),
        (Box::new(|x: f64| -x.sqrt()), 0.0, 4.0),
        (Box::new(|x: f64| (3.0 * x).cosh()), -1.0, 0.5),
    ];
    for (i, (f, a, b)) in cases.iter().enumerate() {
        let (x, fx) = brent_min(f, *a, *b, 1e-10 * (b - a));
        assert!(x >= *a && x <= *b);
        assert_eq!(fx, f(x));
        let dense = (0..=100_000)
            .map(|k| f(a + (b - a) * k as f64 / 1e5))
            .fold(f64::INFINITY, f64::min);
        assert!(fx <= dense + 1e-9, "case {i}: {fx} at {x} vs dense {dense}");
    }
}

/// The optimised turn accelerations are coordinate-wise optimal: for every turn of every PUMA
/// joint, a dense scan of its whole range `[0, min(A, √(2JV))]` (others held) finds no pair of
/// runs faster than the chosen value by more than 1e-9 s. (This failed by 1.2e-4 s on joint 4's
/// turn 2 while the search assumed the feasible accelerations to be `[0, cap]`: a run's least
/// distance is not monotone in a turn acceleration, and that turn was stuck at the lower edge of
/// its feasible range, 13.601296 s in all; searching the range around the current value: 13.600768 s.)
#[test]
fn turn_accelerations_are_coordinatewise_optimal() {
    use crate::profile::min_time_run;
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let (joints, _) = super::unconstrained::prepare(&task).unwrap();
    for m in &joints {
        let xmax = m
            .lim
            .acceleration
            .min((2.0 * m.lim.jerk * m.lim.velocity).sqrt());
        for k in 1..m.n() {
            let pair = |v: f64| {
                let mut x = m.x.clone();
                x[k] = v;
                let (s0, e0) = m.sides(k - 1, &x);
                let (s1, e1) = m.sides(k, &x);
                match (
                    min_time_run(s0, e0, m.dist(k - 1), &m.lim),
                    min_time_run(s1, e1, m.dist(k), &m.lim),
                ) {
                    (Some(a), Some(b)) => a.duration() + b.duration(),
                    _ => f64::INFINITY,
                }
            };
            let chosen = pair(m.x[k]);
            assert!(chosen.is_finite());
            for i in 0..=2000 {
                let v = xmax * i as f64 / 2000.0;
                assert!(
                    pair(v) >= chosen - 1e-9,
                    "joint {} turn {k}: {} at x = {v} beats {chosen} at {}",
                    m.j,
                    pair(v),
                    m.x[k]
                );
            }
        }
    }
}

/// One joint: every timing is common, so the constrained portfolio is never slower than the
/// unconstrained planner (a member there), and both verify in the constrained mode.
#[test]
fn one_joint_constrained_is_no_slower_than_unconstrained() {
    let task = Task::new(TaskSpec {
        angle_unit: "rad".into(),
        via_points: [0.0, 1.0, -0.5, 2.0, 0.3, 1.5]
            .iter()
            .map(|q| vec![*q])
            .collect(),
        limits: LimitsSpec {
            velocity: vec![1.0],
            acceleration: vec![0.8],
            jerk: vec![2.0],
            ..Default::default()
        },
        boundary: BoundarySpec {
            start_velocity: Some(vec![-0.4]),
            end_velocity: Some(vec![0.3]),
            ..Default::default()
        },
        ..Default::default()
    })
    .unwrap();
    let un = plan_strict(&task, &opts(PathMode::Unconstrained)).unwrap();
    let con = super::constrained::plan_with(&task, &light_lp()).unwrap();
    assert_verified(&con.trajectory, &task, PathMode::Constrained);
    assert_verified(&un.trajectory, &task, PathMode::Constrained);
    let (tu, tc) = (un.trajectory.duration(), con.trajectory.duration());
    eprintln!(
        "one joint: unconstrained {tu}, constrained {tc} {:?}",
        con.notes
    );
    assert!(tc <= tu, "{tc} > {tu}");
    assert!(tc >= lower_bound(&task).constrained);
}
