//! Seeded random tasks shared by `bench_strict_stats` and the criterion benches (`#[path]` module:
//! one definition, so the 100-via task measured in both is the same).

#![allow(dead_code)]

use ocqs_core::task::{BoundarySpec, LimitsSpec};
use ocqs_core::TaskSpec;

/// SplitMix64: a small seeded generator, so every run measures the same tasks.
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next() % (hi - lo + 1) as u64) as usize
    }
    /// Log-uniform over [lo, hi]: limits spread evenly over the orders of magnitude.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (self.uniform(lo.ln(), hi.ln())).exp()
    }
}

pub fn random_task(rng: &mut Rng, nj: usize, nv: usize, moving: bool) -> TaskSpec {
    let via: Vec<Vec<f64>> = (0..nv)
        .map(|_| (0..nj).map(|_| rng.uniform(-3.0, 3.0)).collect())
        .collect();
    let lim = |rng: &mut Rng| {
        (0..nj)
            .map(|_| rng.log_uniform(0.1, 10.0))
            .collect::<Vec<_>>()
    };
    let (v, a, j) = (lim(rng), lim(rng), lim(rng));
    let bnd = |rng: &mut Rng, scale: &[f64], f: f64| -> Option<Vec<f64>> {
        moving.then(|| {
            scale
                .iter()
                .map(|s| f * rng.uniform(-1.0, 1.0) * s)
                .collect()
        })
    };
    TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        limits: LimitsSpec {
            velocity: v.clone(),
            acceleration: a.clone(),
            jerk: j,
            ..Default::default()
        },
        boundary: BoundarySpec {
            start_velocity: bnd(rng, &v, 0.3),
            end_velocity: bnd(rng, &v, 0.3),
            start_acceleration: None,
            end_acceleration: None,
        },
        ..Default::default()
    }
}

/// The 100-via, 6-joint task of `bench_strict_stats` and the benches (seed 100, zero boundary values).
pub fn hundred_via_task() -> TaskSpec {
    random_task(&mut Rng(100), 6, 100, false)
}

/// The seeded suite of `strict_stats` (joints 1–7, via points 2–50, limits 0.1–10, a third of
/// the tasks with moving boundaries): `(task, moving)` for the first `n`.
pub fn strict_suite(n: usize) -> Vec<(TaskSpec, bool)> {
    let mut rng = Rng(0x0c95_2024);
    (0..n)
        .map(|_| {
            let nj = rng.int(1, 7);
            let nv = rng.int(2, 50);
            let moving = rng.int(0, 2) == 0;
            (random_task(&mut rng, nj, nv, moving), moving)
        })
        .collect()
}
