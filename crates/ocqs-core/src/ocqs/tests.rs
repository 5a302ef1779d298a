//! Tests of the OCQS stages and of the whole §III.1–III.6 procedure.

use super::*;
use crate::examples::puma600_kinematic_spec;
#[allow(unused_imports)]
use crate::plan::PathMode as _PM;
use crate::task::{Task, TaskSpec};

fn puma() -> Task {
    Task::new(puma600_kinematic_spec()).unwrap()
}

fn opts(path: PathMode) -> PlanOptions {
    PlanOptions {
        path,
        ..PlanOptions::default()
    }
}

#[test]
fn puma_report() {
    let task = puma();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        for search in [false, true] {
            let o = PlanOptions {
                search,
                ..opts(path)
            };
            let p = plan_stages(&task, &o).unwrap();
            eprintln!("{path:?} search={search} h={:?}", p.intervals);
            for r in &p.table {
                eprintln!(
                    "  joint {} assumed {:.3} initial {:.3} phases {:?} paths {:?} minimized {:.3} compensated {:.3} vanished {:?}",
                    r.joint + 1,
                    r.assumed_time.unwrap(),
                    r.initial_time.unwrap(),
                    r.search_phases,
                    r.searched_paths,
                    r.minimized_time.unwrap(),
                    r.compensated_time.unwrap(),
                    r.vanished_intervals
                );
            }
            let out = plan_paper(&task, &o);
            eprintln!(
                "  stages {:?}; assemble: {:?}",
                p.stages,
                out.as_ref()
                    .map(|o| o.trajectory.duration())
                    .map_err(|e| e.to_string())
            );
        }
    }
}
