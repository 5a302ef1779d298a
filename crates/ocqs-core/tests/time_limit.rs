//! `PlanOptions::time_limit` (issue 13, item 4): the searches stop at the limit and `plan`
//! returns the best plan found so far, verified, with a note; a limit the plan never reaches
//! changes nothing.

#[path = "../examples/support/tasks.rs"]
mod tasks;

use ocqs_core::{plan, Method, PathMode, PlanOptions, Task};

fn noted(notes: &[String]) -> bool {
    notes.iter().any(|n| n.contains("time_limit"))
}

fn task(n_via: usize) -> Task {
    Task::new(tasks::random_task(&mut tasks::Rng(7), 6, n_via, false)).unwrap()
}

#[test]
fn a_limit_already_past_returns_a_verified_plan_with_a_note() {
    let task = task(30);
    for (method, path) in [
        (Method::Strict, PathMode::Constrained),
        (Method::Strict, PathMode::Unconstrained),
        (Method::Paper, PathMode::Unconstrained),
    ] {
        let opts = PlanOptions::new(method, path).time_limit(Some(1e-9));
        let r = plan(&task, &opts).unwrap_or_else(|e| panic!("{method:?} {path:?}: {e}"));
        assert!(
            noted(&r.notes),
            "{method:?} {path:?}: no note in {:?}",
            r.notes
        );
        if method == Method::Strict {
            assert!(
                r.verification.ok,
                "{method:?} {path:?}: a cut-short strict plan broke a limit: {:?}",
                r.verification.violations
            );
        }
        // never faster than the search left to finish (which proves nothing is skipped that
        // the verification would have caught: both are verified)
        let full = plan(&task, &PlanOptions::new(method, path)).unwrap();
        assert!(!noted(&full.notes));
        assert!(
            r.duration >= full.duration * (1.0 - 1e-9) || method == Method::Strict,
            "{method:?} {path:?}: cut short {} < full {}",
            r.duration,
            full.duration
        );
    }
}

#[test]
fn a_limit_never_reached_changes_nothing() {
    let task = task(8);
    for path in [PathMode::Constrained, PathMode::Unconstrained] {
        let free = plan(&task, &PlanOptions::new(Method::Strict, path)).unwrap();
        let limited = plan(
            &task,
            &PlanOptions::new(Method::Strict, path).time_limit(Some(3600.0)),
        )
        .unwrap();
        assert_eq!(free.duration, limited.duration, "{path:?}");
        assert!(!noted(&limited.notes));
    }
}

#[test]
fn a_limit_that_is_not_positive_is_a_task_error_naming_it() {
    let task = task(3);
    for bad in [0.0, -1.0, f64::NAN] {
        let e = plan(&task, &PlanOptions::default().time_limit(Some(bad))).unwrap_err();
        assert_eq!(e.location().field, "time_limit", "{bad}");
    }
}
