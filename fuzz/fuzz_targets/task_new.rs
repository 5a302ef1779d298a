//! Task construction from raw numbers: the bytes read as f64 (any bit pattern: NaN, ±∞,
//! subnormals), shaped into via points, limits, intervals and boundary values.
#![no_main]

#[path = "../../crates/ocqs-core/tests/support/hostile.rs"]
mod hostile;

use ocqs_core::task::{BoundarySpec, LimitsSpec};
use ocqs_core::TaskSpec;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if data.len() < 3 {
        return;
    }
    let (nj, nv, flags) = (data[0] as usize % 4, data[1] as usize % 6, data[2]);
    let mut nums = data[3..]
        .chunks(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b[..c.len()].copy_from_slice(c);
            f64::from_le_bytes(b)
        })
        .chain(std::iter::repeat(1.0));
    let mut take = |n: usize| (&mut nums).take(n).collect::<Vec<f64>>();
    let via: Vec<Vec<f64>> = (0..nv).map(|_| take(nj)).collect();
    let limits = LimitsSpec {
        velocity: take(nj),
        acceleration: take(nj),
        jerk: take(nj),
        position: (flags & 1 != 0).then(|| take(2 * nj).chunks(2).map(|c| [c[0], c[1]]).collect()),
        torque: None,
        // asymmetric limits: velocity as [lower, upper] ranges (which replace the magnitudes)
        velocity_range: (flags & 128 != 0)
            .then(|| take(2 * nj).chunks(2).map(|c| [c[0], c[1]]).collect()),
        acceleration_range: None,
        jerk_range: None,
    };
    let intervals = (flags & 2 != 0).then(|| take(nv.saturating_sub(1)));
    let boundary = BoundarySpec {
        start_velocity: (flags & 4 != 0).then(|| take(nj)),
        end_velocity: (flags & 8 != 0).then(|| take(nj)),
        start_acceleration: (flags & 16 != 0).then(|| take(nj)),
        end_acceleration: (flags & 32 != 0).then(|| take(nj)),
    };
    let spec = TaskSpec {
        angle_unit: if flags & 64 != 0 { "deg" } else { "rad" }.into(),
        via_points: via,
        intervals,
        limits,
        boundary,
        robot: None,
        timing: Default::default(),
    };
    hostile::task_from_spec(spec);
});
