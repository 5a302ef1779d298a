//! The full-space constrained design (issue 13) on suite tasks where its first cold solve stalls:
//! the filter line search refuses every trial step, which used to run the solve to its
//! iteration cap and hand the task to the slow LP portfolio. The design now ends such a solve
//! early and starts again from a second first grid (`strict/nlp/mod.rs`, `design`).

#[path = "../examples/support/tasks.rs"]
mod tasks;

use ocqs_core::internals::{plan_nlp, NlpOptions};
use ocqs_core::{lower_bound, verify, PathMode, Task, VerifyOptions};

/// Task `i` of the suite of `examples/bench_nlp_suite.rs` (the strict suite's tasks with at most
/// 20 via points).
fn suite_task(i: usize) -> Task {
    tasks::strict_suite(2000)
        .into_iter()
        .filter(|(s, _)| s.via_points.len() <= 20)
        .map(|(s, _)| Task::new(s).unwrap())
        .nth(i)
        .unwrap()
}

#[test]
fn the_design_converges_where_its_first_grid_stalls() {
    // 134: 6 joints, 10 via points; 287: 3 joints, 11 via points (both stall on the first grid
    // of the default 6 pieces)
    for i in [134, 287] {
        let task = suite_task(i);
        let out = plan_nlp(&task, None, &NlpOptions::default())
            .unwrap_or_else(|e| panic!("suite task {i}: {e}"));
        let v = verify(
            &out.trajectory,
            &task,
            &VerifyOptions::new(PathMode::Constrained),
        )
        .unwrap();
        assert!(v.ok, "suite task {i}: {:?}", v.violations);
        let floor = lower_bound(&task).constrained;
        assert!(
            out.trajectory.duration() >= floor,
            "suite task {i}: {} s below the constrained floor {floor} s",
            out.trajectory.duration()
        );
    }
}
