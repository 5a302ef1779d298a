//! Plans of small random tasks with limits over many orders of magnitude, every method in every
//! mode: a verified plan, an honestly flagged one, or a typed error; never a panic or a hang
//! (run with `-timeout=`). Strict plans that fail their verification are counted on stderr.
#![no_main]

#[path = "../../crates/ocqs-core/tests/support/hostile.rs"]
mod hostile;

use hostile::{PlanOutcome, RUNS};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    // the bytes as numbers in [0, 1), two at a time; past the end, a fixed stream
    let mut k = 0usize;
    let mut u = || {
        k += 2;
        let hi = *data.get(k - 2).unwrap_or(&((k * 37) as u8)) as f64;
        let lo = *data.get(k - 1).unwrap_or(&((k * 11) as u8)) as f64;
        (hi * 256.0 + lo) / 65536.0
    };
    let spec = hostile::small_task(&mut u);
    let Some(task) = hostile::task_from_spec(spec) else {
        return;
    };
    // OCQS_FUZZ_TRACE=1: print the task and each run's time (to turn an artifact into a report)
    let trace = std::env::var_os("OCQS_FUZZ_TRACE").is_some();
    if trace {
        eprintln!("task: {}", task.to_toml().unwrap_or_default());
    }
    for (method, path) in RUNS {
        let start = std::time::Instant::now();
        let outcome = hostile::plan_checked(&task, method, path);
        if trace {
            eprintln!("{method:?} {path:?}: {outcome:?} in {:?}", start.elapsed());
        }
        if outcome == PlanOutcome::StrictUnverified {
            eprintln!("STRICT-UNVERIFIED {path:?}: {:?}", task.spec());
        }
    }
});
