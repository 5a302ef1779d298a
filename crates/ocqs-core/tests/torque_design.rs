//! The torque-aware constrained design on the UR5 example (issue 14, item 3): its URDF efforts
//! scaled by 0.225 so that joint 2 binds hard (uniform slowing of the kinematic plan needs
//! k ≈ 2.09). The design's sequential LP ends short of converged on this task; the room it keeps
//! inside the kinematic limits lets its exact re-integration pass the check, so the plan is the
//! design's and not the slowed older one's (docs/strict.md §5b, `bench_torque_suite`).

use ocqs_core::{plan, Method, PathMode, PlanOptions, Robot, Task, TaskSpec};
use std::path::{Path, PathBuf};

fn repo_file(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

#[test]
fn the_ur5_example_with_a_binding_torque_limit_keeps_the_designs_plan() {
    let ur5 = Robot::from_urdf(&repo_file("examples/ur5.urdf"), None, None).unwrap();
    let efforts: Vec<f64> = ur5.limits().iter().filter_map(|l| l.effort).collect();
    let mut spec = TaskSpec::from_toml_file(&repo_file("examples/ur5.toml")).unwrap();
    spec.robot = None;
    spec.limits.torque = Some(efforts.iter().map(|e| e * 0.225).collect());
    let task = Task::with_robot(spec, Some(ur5)).unwrap();
    let res = plan(
        &task,
        &PlanOptions::new(Method::Strict, PathMode::Constrained),
    )
    .unwrap();
    assert!(res.verification.ok, "{}", res.verification);
    // kinematic 2.908 s; the kinematic plan slowed uniformly 6.086 s, the slowed LP design 6.054 s
    assert!(res.duration < 4.0, "{} s: {:?}", res.duration, res.notes);
    assert!(
        res.notes.iter().any(|n| n.contains("torque-aware")),
        "{:?}",
        res.notes
    );
}
