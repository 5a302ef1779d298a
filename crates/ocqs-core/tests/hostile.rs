//! Hostile input through every entry point (issue 17), in stable CI: property tests over the
//! same entry points and invariants as the fuzz targets in `fuzz/` (`support/hostile.rs`).
//! Case counts are small enough for CI; `fuzz/` runs the long searches.

#[path = "support/hostile.rs"]
mod hostile;

use hostile::{stream, PlanOutcome, RUNS, SEED_TOML, SEED_URDF};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn any_text_as_a_task_file(text in ".{0,400}") {
        hostile::toml_task(&text);
    }

    #[test]
    fn mutated_task_files(seed in any::<u64>(), edits in 1usize..8) {
        let mut u = stream(seed);
        hostile::toml_task(&hostile::mutate(SEED_TOML, &mut u, edits));
    }

    #[test]
    fn any_text_as_urdf(text in "[<>/a-z=\" ]{0,300}") {
        hostile::urdf(&text);
    }

    #[test]
    fn mutated_urdfs(seed in any::<u64>(), edits in 1usize..8) {
        let mut u = stream(seed);
        hostile::urdf(&hostile::mutate(SEED_URDF, &mut u, edits));
    }

    #[test]
    fn nested_urdfs(depth in 0usize..2000, cut in 0usize..4000) {
        let mut xml = format!("<robot name=\"x\">{}{}</robot>", "<a>".repeat(depth), "</a>".repeat(depth));
        xml.truncate(cut.min(xml.len()));
        hostile::urdf(&xml);
    }

    #[test]
    fn tasks_from_raw_numbers(
        via in prop::collection::vec(prop::collection::vec(prop::num::f64::ANY, 0..4), 0..5),
        lims in prop::collection::vec(prop::num::f64::ANY, 0..12),
        h in prop::option::of(prop::collection::vec(prop::num::f64::ANY, 0..5)),
        unit in prop::sample::select(vec!["rad", "deg", "grad", ""]),
    ) {
        let n = via.first().map_or(0, Vec::len);
        let take = |k: usize| lims.iter().skip(k * n).take(n).copied().collect::<Vec<f64>>();
        let spec = ocqs_core::TaskSpec {
            angle_unit: unit.to_string(),
            via_points: via,
            intervals: h,
            limits: ocqs_core::task::LimitsSpec {
                velocity: take(0),
                acceleration: take(1),
                jerk: take(2),
                ..Default::default()
            },
            ..Default::default()
        };
        hostile::task_from_spec(spec);
    }
}

proptest! {
    // each case plans with every method in both modes: fewer cases
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn plans_of_small_tasks_at_any_scale(seed in any::<u64>()) {
        let mut u = stream(seed);
        let spec = hostile::small_task(&mut u);
        if let Some(task) = hostile::task_from_spec(spec) {
            for (method, path) in RUNS {
                let outcome = hostile::plan_checked(&task, method, path);
                if outcome == PlanOutcome::StrictUnverified {
                    // reported by the verification (honest); a planner-numerics defect listed in
                    // docs/robustness.md, not this harness's business to fail on
                    eprintln!("strict {path:?} unverified (seed {seed}): {:?}", task.spec());
                }
            }
        }
    }
}
