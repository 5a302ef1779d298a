//! Tests of the strict planner's torque stage (§III.7) on the paper's case.

use super::torque::{global_scaling, local_unconstrained, time_scaled, TorqueLimits};
use crate::error::Error;
use crate::examples::{puma600_kinematic_spec, puma600_spec};
use crate::options::{Method, PlanOptions};
use crate::strict::plan_strict;
use crate::task::{Task, TaskSpec};
use crate::units::PathMode;
use crate::verify::{verify, Quantity, VerifyOptions};

fn opts(path: PathMode) -> PlanOptions {
    PlanOptions {
        method: Method::Strict,
        path,
        ..Default::default()
    }
}

/// The paper's case with joint 1 (index 0, no gravity: only dynamics loads it) limited to 3 N·m.
fn joint1_limited() -> TaskSpec {
    let mut s = puma600_spec();
    if let Some(t) = s.limits.torque.as_mut() {
        t[0] = 3.0;
    }
    s
}

fn verified(task: &Task, traj: &crate::trajectory::Trajectory, path: PathMode) {
    let v = verify(
        &traj.to_unit(task.angle_unit()),
        task,
        &VerifyOptions {
            path,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(v.ok, "{:?}", v.violations);
    assert_eq!(v.passed(Quantity::Torque), Some(true));
}

#[test]
fn unconstrained_joint1_limit_is_met_and_no_slower_than_uniform_scaling() {
    let task = Task::new(joint1_limited()).unwrap();
    let free = plan_strict(
        &Task::new(puma600_kinematic_spec()).unwrap(),
        &opts(PathMode::Unconstrained),
    )
    .unwrap();
    // the kinematic optimum breaks the 3 N·m limit on joint 1: the stage must do something
    let lim = TorqueLimits::of(&task).unwrap();
    let (uniform, k) = global_scaling(&task, lim, &free.trajectory, 1000.0).unwrap();
    assert!(
        k > 1.0,
        "the kinematic optimum already meets 3 N·m (k = {k})"
    );
    verified(&task, &uniform, PathMode::Unconstrained);

    let out = plan_strict(&task, &opts(PathMode::Unconstrained)).unwrap();
    verified(&task, &out.trajectory, PathMode::Unconstrained);
    let (t, t0, tu) = (
        out.trajectory.duration(),
        free.trajectory.duration(),
        uniform.duration(),
    );
    eprintln!(
        "joint-1 3 N·m: {t} s (kinematic {t0} s, uniform {tu} s); {:?}",
        out.notes
    );
    assert!(t > t0, "{t} not longer than the kinematic {t0}");
    assert!(
        t <= tu * (1.0 + 1e-12),
        "local {t} slower than uniform {tu}"
    );
}

#[test]
fn constrained_joint1_limit_is_met() {
    let task = Task::new(joint1_limited()).unwrap();
    let free = plan_strict(
        &Task::new(puma600_kinematic_spec()).unwrap(),
        &opts(PathMode::Constrained),
    )
    .unwrap();
    let out = plan_strict(&task, &opts(PathMode::Constrained)).unwrap();
    verified(&task, &out.trajectory, PathMode::Constrained);
    let (t, t0) = (out.trajectory.duration(), free.trajectory.duration());
    eprintln!(
        "constrained joint-1 3 N·m: {t} s (kinematic {t0} s) {:?}",
        out.notes
    );
    // a torque limit cannot make the optimum faster; the torque-aware design also polishes the
    // kinematic design it starts from, so it may end a little below it
    assert!(t >= t0 * (1.0 - 1e-4), "{t} < {t0}");
    // every member went through the torque stage: never slower than slowing the kinematic
    // winner alone
    let winner = super::constrained::plan(&task).unwrap();
    let slowed = super::torque::apply(&task, PathMode::Constrained, 1000.0, winner).unwrap();
    verified(&task, &slowed.trajectory, PathMode::Constrained);
    assert!(
        t <= slowed.trajectory.duration(),
        "{t} > {}",
        slowed.trajectory.duration()
    );
}

#[test]
fn uniform_scaling_just_meets_the_limit() {
    // the factor is the least one: 1 % faster than it breaks the limit again
    let task = Task::new(joint1_limited()).unwrap();
    let free = plan_strict(
        &Task::new(puma600_kinematic_spec()).unwrap(),
        &opts(PathMode::Unconstrained),
    )
    .unwrap();
    let lim = TorqueLimits::of(&task).unwrap();
    let (_, k) = global_scaling(&task, lim, &free.trajectory, 1000.0).unwrap();
    let faster = time_scaled(&free.trajectory, k * 0.99).unwrap();
    let v = verify(
        &faster.to_unit(task.angle_unit()),
        &task,
        &VerifyOptions::default(),
    )
    .unwrap();
    assert_eq!(v.passed(Quantity::Torque), Some(false));
}

#[test]
fn the_paper_limits_leave_the_kinematic_plan_unchanged() {
    // Table 2's torque limits are met by the kinematic optimum: the stage must not touch it
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let with = plan_strict(&Task::new(puma600_spec()).unwrap(), &opts(path)).unwrap();
        let without =
            plan_strict(&Task::new(puma600_kinematic_spec()).unwrap(), &opts(path)).unwrap();
        assert_eq!(with.trajectory, without.trajectory, "{path:?}");
        assert_eq!(with.stages, without.stages);
        // and the verifier agrees, torque included (1 kHz + refinement)
        verified(&Task::new(puma600_spec()).unwrap(), &with.trajectory, path);
    }
}

#[test]
fn a_limit_below_gravity_is_infeasible() {
    // joint 2 (index 1) holds the arm against gravity: 1 N·m cannot hold it at the start
    let mut s = puma600_spec();
    if let Some(t) = s.limits.torque.as_mut() {
        t[1] = 1.0;
    }
    let task = Task::new(s).unwrap();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        match plan_strict(&task, &opts(path)) {
            Err(Error::Infeasible { at, message }) => {
                assert_eq!(at.joint, Some(1), "{message}");
                assert_eq!(at.via_point, Some(0), "{message}");
                assert!(message.contains("gravity"), "{message}");
            }
            other => panic!(
                "{path:?}: expected Infeasible, got {:?}",
                other.map(|o| o.notes)
            ),
        }
    }
}

#[test]
fn without_a_robot_the_mode_output_is_returned_as_is() {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let staged = plan_strict(&task, &opts(PathMode::Unconstrained)).unwrap();
    let bare = super::unconstrained::plan(&task).unwrap();
    assert_eq!(staged.trajectory, bare.trajectory);
    assert_eq!(staged.notes, bare.notes);
}

#[test]
fn local_run_slowing_alone_meets_the_joint1_limit() {
    // the local stage's own result (whether or not the uniform scaling beats it) verifies
    let task = Task::new(joint1_limited()).unwrap();
    let lim = TorqueLimits::of(&task).unwrap();
    let (traj, rounds) = local_unconstrained(&task, lim, 1000.0)
        .unwrap()
        .expect("local run slowing converges on the paper's case");
    verified(&task, &traj, PathMode::Unconstrained);
    eprintln!("local: {} s in {rounds} rounds", traj.duration());
    assert!(rounds >= 1 && traj.duration() > 13.6);
}

#[test]
fn a_binding_limit_is_met_and_only_as_slow_as_needed() {
    // both modes with joint 1 at 3 N·m: the returned plan verifies with torque, and played 1 %
    // faster it breaks a limit again — unconstrained the torque limit (the slow-down is the
    // least of its kind); constrained, where the torque rows are inside the design, whichever
    // limit sets the time
    let task = Task::new(joint1_limited()).unwrap();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let out = plan_strict(&task, &opts(path)).unwrap();
        verified(&task, &out.trajectory, path);
        let faster = time_scaled(&out.trajectory, 0.99).unwrap();
        let v = verify(
            &faster.to_unit(task.angle_unit()),
            &task,
            &VerifyOptions {
                path,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(!v.ok, "{path:?}: 1 % faster breaks no limit");
        if path == PathMode::Unconstrained {
            assert_eq!(v.passed(Quantity::Torque), Some(false), "{path:?}");
        }
        eprintln!(
            "{path:?} joint-1 3 N·m: {} s {:?}",
            out.trajectory.duration(),
            out.notes
        );
    }
}

#[test]
fn torque_rows_inside_the_constrained_design_reshape_instead_of_slowing() {
    // issue 14: joint 1 at 3 N·m. Uniform slowing of the kinematic design needs k ≈ 1.2; with
    // the torque rows inside the full-space problem the other joints reshape their motion and
    // the plan stays within 0.4 % of the kinematic time (goal ≤ 16.10 s), verified with torque
    let task = Task::new(joint1_limited()).unwrap();
    let out = plan_strict(&task, &opts(PathMode::Constrained)).unwrap();
    verified(&task, &out.trajectory, PathMode::Constrained);
    let kinematic = Task::new(puma600_kinematic_spec()).unwrap();
    let free = plan_strict(&kinematic, &opts(PathMode::Constrained)).unwrap();
    let (t, t0) = (out.trajectory.duration(), free.trajectory.duration());
    assert!(
        out.notes.iter().any(|n| n.contains("torque-aware")),
        "{:?}",
        out.notes
    );
    assert!(t <= 16.10, "{t} s (kinematic {t0} s)");
    eprintln!("joint-1 3 N·m constrained: {t} s, kinematic {t0} s");
}

#[test]
fn past_the_time_limit_the_torque_aware_design_gives_way() {
    // with a time limit already spent, the kinematic design in hand is slowed uniformly (what
    // the torque stage guarantees) and the sequential LP of the torque-aware design is not run
    let task = Task::new(joint1_limited()).unwrap();
    let mut o = opts(PathMode::Constrained);
    o.time_limit = Some(1e-6);
    let res = crate::plan::plan(&task, &o).unwrap();
    assert!(res.verification.ok);
    assert!(
        !res.notes.iter().any(|n| n.contains("torque-aware")),
        "{:?}",
        res.notes
    );
}
