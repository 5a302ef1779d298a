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
    for (method, path) in RUNS {
        if hostile::plan_checked(&task, method, path) == PlanOutcome::StrictUnverified {
            eprintln!("STRICT-UNVERIFIED {path:?}: {:?}", task.spec());
        }
    }
});
