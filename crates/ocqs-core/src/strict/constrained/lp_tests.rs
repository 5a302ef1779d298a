//! Tests of the LP design (`docs/strict.md` §4b): the PUMA case, fixed durations, the single
//! segment against its exact optimum, the banded interior point against clarabel, the
//! gradients against finite differences, grid refinement and the lazy velocity hull.

use super::lp_design::*;
use super::lp_formulation::*;
use super::lp_refine::*;
use crate::error::Error;
use crate::examples::puma600_kinematic_spec;
use crate::task::Task;
use crate::task::{BoundarySpec, LimitsSpec, TaskSpec};
use proptest::prelude::*;

fn joint(task: &Task, j: usize) -> JointLp {
    JointLp::of(task, j)
}

/// The paper's case through the whole portfolio: the output checks, the LP design is a
/// member with a reported time below the Lin 1983 baseline, and nothing is below the floor.
#[test]
fn puma_lp_design_beats_the_splines() {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    // debug builds use fewer pieces so the test stays quick; release uses the defaults
    let opts = if cfg!(debug_assertions) {
        LpOptions {
            pieces: 6,
            budget: 40_000,
        }
    } else {
        LpOptions::default()
    };
    let out = crate::strict::constrained::plan_with(&task, &opts).unwrap();
    crate::strict::check(&out.trajectory, &task, true).unwrap();
    let t = out.trajectory.duration();
    let t_lin = crate::lin1983::plan_lin1983(&task)
        .unwrap()
        .trajectory
        .duration();
    let floor = crate::bounds::lower_bound(&task).constrained;
    eprintln!(
        "PUMA constrained: portfolio {t:.4} s, Lin 1983 {t_lin:.4} s, floor {floor:.4} s; \
             {:?}; {:?}",
        out.stages, out.notes
    );
    assert!(t < t_lin, "{t} vs {t_lin}");
    assert!(t >= floor, "{t} below the floor {floor}");
    assert!(
        out.notes.iter().any(|n| n.contains("the LP design won")),
        "{:?}",
        out.notes
    );
}

/// Fixed durations: the Lin 1983 via intervals (feasible for the splines, so for the family
/// too) and their stretch by 1.3 give a checked, verified motion with exactly those via
/// instants; a 0.6 scale of them (below the constrained floor's total) is `Infeasible`.
#[test]
fn fixed_durations_are_met_exactly_or_refused() {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let lin = crate::lin1983::plan_lin1983(&task).unwrap();
    let h = via_intervals(&lin.trajectory);
    for scale in [1.0, 1.3] {
        let hs: Vec<f64> = h.iter().map(|x| x * scale).collect();
        let out = crate::strict::constrained::plan_at_durations(&task, &hs, None).unwrap();
        let got = via_intervals(&out.trajectory);
        for (a, b) in got.iter().zip(&hs) {
            assert!((a - b).abs() <= 1e-12 * b.max(1.0), "{a} vs {b}");
        }
        crate::strict::tests::assert_verified(&out.trajectory, &task, crate::PathMode::Constrained);
    }
    let floor = crate::bounds::lower_bound(&task).constrained;
    let total: f64 = h.iter().sum();
    let short: Vec<f64> = h.iter().map(|x| x * 0.6).collect();
    assert!(0.6 * total < floor);
    let err = crate::strict::constrained::plan_at_durations(&task, &short, None).unwrap_err();
    assert!(matches!(err, Error::Infeasible { .. }), "{err}");
    assert!(err.location().joint.is_some(), "{err}");
    let bad = crate::strict::constrained::plan_at_durations(&task, &h[1..], None).unwrap_err();
    assert!(matches!(bad, Error::Task { .. }), "{bad}");
}

/// The single-segment cross-check cases `(d, V, A, J, exact)`: one rest-to-rest segment and
/// its exact jerk-limited least time by [`crate::profile::min_time_run`].
fn single_segment_cases() -> Vec<(f64, f64, f64, f64, f64)> {
    use crate::profile::{min_time_run, KinLimits, Side};
    [
        (10.0, 1.0, 1.0, 1.0),
        (1.0, 2.0, 1.5, 3.0),
        (0.2, 1.0, 2.0, 5.0),
        (3.0, 0.5, 4.0, 2.0),
    ]
    .into_iter()
    .map(|(d, v, a, jk)| {
        let lim = KinLimits {
            velocity: v,
            acceleration: a,
            jerk: jk,
        };
        let exact = min_time_run(Side::rest(), Side::rest(), d, &lim)
            .unwrap()
            .duration();
        (d, v, a, jk, exact)
    })
    .collect()
}

/// Independent cross-check on one rest-to-rest segment of one joint: the LP family's least
/// time (bisection on the duration) is never below the exact jerk-limited optimum of
/// [`crate::profile::min_time_run`] and within a few per cent of it.
#[test]
fn single_segment_is_near_the_exact_optimum() {
    for (d, v, a, jk, exact) in single_segment_cases() {
        let jl = JointLp {
            v,
            a,
            j: jk,
            range: None,
            q: vec![0.0, d],
            bnd: [0.0; 4],
            clarabel: false,
        };
        let k = 12;
        let (mut lo, mut hi) = (0.5 * exact, 2.0 * exact);
        assert!(jl.solve(&[hi], &uniform_grid(1, k)).mu >= 0.0);
        while hi - lo > 1e-6 * hi {
            let mid = 0.5 * (lo + hi);
            if jl.solve(&[mid], &uniform_grid(1, k)).mu >= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        eprintln!(
            "D {d}: LP {hi:.5} s, exact {exact:.5} s, +{:.2} %",
            (hi / exact - 1.0) * 100.0
        );
        assert!(
            hi >= exact * (1.0 - 1e-9),
            "LP {hi} below the optimum {exact}"
        );
        assert!(hi <= exact * 1.05, "LP {hi} vs optimum {exact}");
    }
}

/// Relative step of the central differences: the margin is accurate to the interior-point
/// tolerance (1e-9), so a step of 1e-5·h leaves ~5e-5 of noise in the difference quotient
/// (the size of the tolerance below); 1e-4·h leaves ~5e-6.
const FD_STEP: f64 = 1e-4;

/// The banded interior point of `lp_ipm` agrees with clarabel on the same LPs: margin and
/// envelope gradient on every PUMA joint, on uniform k = 6 grids (all hull rows and lazy
/// ones) and on the refined grids of two adaptive rounds.
#[test]
fn banded_interior_point_agrees_with_clarabel() {
    let (task, h, grids, _) = puma_refined();
    let h: Vec<f64> = h.iter().map(|x| x * 0.97).collect();
    let mut cases = 0;
    for j in 0..task.n_joints() {
        let mut jl = joint(&task, j);
        for g in [&grids[0][j], &grids[2][j]] {
            let n: usize = g.iter().map(Vec::len).sum();
            for all_rows in [true, false] {
                let rows = vec![all_rows; n];
                jl.clarabel = false;
                let a = jl.solve_rows(&h, g, &rows);
                jl.clarabel = true;
                let b = jl.solve_rows(&h, g, &rows);
                assert!(a.mu.is_finite() && b.mu.is_finite());
                assert!(
                    (a.mu - b.mu).abs() <= 1e-8,
                    "joint {j}: μ {} vs clarabel {}",
                    a.mu,
                    b.mu
                );
                for (ga, gb) in a.grad.iter().zip(&b.grad) {
                    assert!(
                        (ga - gb).abs() <= 1e-6 * (1.0 + gb.abs()),
                        "joint {j}: dμ/dh {ga} vs clarabel {gb}"
                    );
                }
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 4 * task.n_joints());
}

/// The envelope-theorem gradient of the margin agrees with central differences.
#[test]
fn gradient_matches_finite_differences() {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let lin = crate::lin1983::plan_lin1983(&task).unwrap();
    let h: Vec<f64> = via_intervals(&lin.trajectory)
        .iter()
        .map(|h| h * 0.9)
        .collect();
    for j in 0..task.n_joints() {
        let jl = joint(&task, j);
        let g6 = uniform_grid(h.len(), 6);
        let e = jl.solve(&h, &g6);
        for i in 0..h.len() {
            let mut hp = h.clone();
            let eps = FD_STEP * h[i];
            hp[i] += eps;
            let mut hm = h.clone();
            hm[i] -= eps;
            let fd = (jl.solve(&hp, &g6).mu - jl.solve(&hm, &g6).mu) / (2.0 * eps);
            assert!(
                (e.grad[i] - fd).abs() <= 1e-3 * (fd.abs() + 0.01),
                "joint {j} segment {i}: dμ/dh {} vs {fd}",
                e.grad[i]
            );
        }
    }
}

/// PUMA durations slightly inside the k = 6 boundary and every joint's grid after one and
/// two adaptive rounds (from the uniform k = 6 evaluation there).
fn puma_refined() -> (Task, Vec<f64>, Vec<Vec<Grid>>, Vec<Vec<JointEval>>) {
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let d = design(
        &task,
        None,
        &LpOptions {
            pieces: 6,
            budget: 20_000,
        },
    )
    .unwrap();
    let h = d.h;
    let joints: Vec<JointLp> = (0..task.n_joints()).map(|j| joint(&task, j)).collect();
    let mut grids = vec![vec![uniform_grid(h.len(), 6); joints.len()]];
    let mut evs = vec![];
    for _ in 0..2 {
        let g = grids.last().unwrap();
        let ev: Vec<JointEval> = joints
            .iter()
            .zip(g)
            .map(|(jl, g)| jl.solve(&h, g))
            .collect();
        let (ng, splits) = refine_grids(g, &ev);
        assert!(splits > 0);
        evs.push(ev);
        grids.push(ng);
    }
    (task, h, grids, evs)
}

/// A refined grid keeps every old knot (so it contains the old family), and at the same
/// durations no joint's margin falls; so the time never rises from one round to the next.
#[test]
fn refinement_contains_the_old_grid_and_never_lowers_the_margin() {
    let (task, h, grids, evs) = puma_refined();
    let mut t_via = vec![0.0];
    for hi in &h {
        t_via.push(t_via.last().unwrap() + hi);
    }
    for j in 0..task.n_joints() {
        let jl = joint(&task, j);
        for r in 0..2 {
            let old = grid_breaks(&t_via, &grids[r][j]);
            let new = grid_breaks(&t_via, &grids[r + 1][j]);
            for t in &old {
                assert!(
                    new.iter().any(|s| (s - t).abs() <= 1e-12 * t_via[h.len()]),
                    "joint {j} round {r}: knot {t} lost"
                );
            }
            for g in &grids[r + 1][j] {
                assert!((g.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                assert!(g.iter().all(|f| *f > 0.0));
            }
            let mu_new = jl.solve(&h, &grids[r + 1][j]).mu;
            assert!(
                mu_new >= evs[r][j].mu - 1e-7,
                "joint {j} round {r}: margin {} -> {mu_new}",
                evs[r][j].mu
            );
        }
    }
    // the whole design: every stage's total is at most the previous one's
    let d = design(&task, None, &LpOptions::default()).unwrap();
    for w in d.stages.windows(2) {
        assert!(w[1].1 <= w[0].1 * (1.0 + 1e-12), "{:?}", d.stages);
    }
}

/// The envelope-theorem gradient agrees with central differences on refined
/// (non-uniform, per-joint) grids too.
#[test]
fn gradient_matches_finite_differences_on_refined_grids() {
    let (task, h, grids, _) = puma_refined();
    // slightly inside the boundary so that the duals are unique
    let h: Vec<f64> = h.iter().map(|x| x * 0.97).collect();
    for j in 0..task.n_joints() {
        let jl = joint(&task, j);
        let g = &grids[2][j];
        let e = jl.solve(&h, g);
        for i in 0..h.len() {
            let eps = FD_STEP * h[i];
            let mut hp = h.clone();
            hp[i] += eps;
            let mut hm = h.clone();
            hm[i] -= eps;
            let fd = (jl.solve(&hp, g).mu - jl.solve(&hm, g).mu) / (2.0 * eps);
            assert!(
                (e.grad[i] - fd).abs() <= 1e-3 * (fd.abs() + 0.01),
                "joint {j} segment {i}: dμ/dh {} vs {fd}",
                e.grad[i]
            );
        }
    }
}

/// One rest-to-rest segment through the whole design: never below the exact optimum of
/// [`crate::profile::min_time_run`], and the adaptive grid brings it within 0.5 %.
#[test]
fn single_segment_design_is_near_the_exact_optimum() {
    for (d, v, a, jk, exact) in single_segment_cases() {
        let task = Task::new(TaskSpec {
            angle_unit: "rad".into(),
            via_points: vec![vec![0.0], vec![d]],
            limits: LimitsSpec {
                velocity: vec![v],
                acceleration: vec![a],
                jerk: vec![jk],
                ..Default::default()
            },
            ..Default::default()
        })
        .unwrap();
        let out = plan_lp(&task, None, &LpOptions::default()).unwrap();
        crate::strict::check(&out.trajectory, &task, true).unwrap();
        let t = out.trajectory.duration();
        eprintln!(
            "D {d}: design {t:.5} s, exact {exact:.5} s, +{:.3} %",
            (t / exact - 1.0) * 100.0
        );
        assert!(
            t >= exact * (1.0 - 1e-9),
            "design {t} below the optimum {exact}"
        );
        assert!(t <= exact * 1.005, "design {t} vs optimum {exact}");
    }
}

/// Lazily added velocity hull rows: the margin is at least the all-rows margin (fewer
/// rows), and the velocity is still within the scaled limit exactly on every piece
/// (interior extrema included), on a velocity-limited segment and on every PUMA joint.
#[test]
fn lazy_hull_rows_keep_the_velocity_exact() {
    let one = JointLp {
        v: 1.0,
        a: 1.0,
        j: 1.0,
        range: None,
        q: vec![0.0, 10.0],
        bnd: [0.0; 4],
        clarabel: false,
    };
    let task = Task::new(puma600_kinematic_spec()).unwrap();
    let lin = crate::lin1983::plan_lin1983(&task).unwrap();
    let h: Vec<f64> = via_intervals(&lin.trajectory)
        .iter()
        .map(|h| h * 0.9)
        .collect();
    let mut cases = vec![(one, vec![12.3], uniform_grid(1, 5))];
    for j in 0..task.n_joints() {
        cases.push((joint(&task, j), h.clone(), uniform_grid(h.len(), 6)));
    }
    let mut added = 0;
    for (jl, h, g) in &cases {
        let full = jl.solve(h, g);
        let n = g.iter().map(Vec::len).sum();
        let mut flags = vec![false; n];
        let (e, solves) = jl.solve_lazy(h, g, &mut flags);
        added += solves - 1;
        assert!(
            e.mu >= full.mu - 1e-7,
            "lazy {} vs all rows {}",
            e.mu,
            full.mu
        );
        let vmax = (1.0 - e.mu) * jl.v * (1.0 + 1e-7);
        let mut t_via = vec![0.0];
        for hi in h {
            t_via.push(t_via.last().unwrap() + hi);
        }
        let br = grid_breaks(&t_via, g);
        for (m, c) in e.coeffs.iter().enumerate() {
            let tau = br[m + 1] - br[m];
            let mut peak = c[1]
                .abs()
                .max((c[1] + 2.0 * c[2] * tau + 3.0 * c[3] * tau * tau).abs());
            if c[3] != 0.0 {
                let s = -c[2] / (3.0 * c[3]);
                if s > 0.0 && s < tau {
                    peak = peak.max((c[1] + 2.0 * c[2] * s + 3.0 * c[3] * s * s).abs());
                }
            }
            assert!(peak <= vmax, "piece {m}: |v| {peak} over {vmax}");
        }
    }
    // the velocity-limited segment needs some rows
    assert!(added > 0);
}

fn small_task() -> impl Strategy<Value = TaskSpec> {
    (1usize..=4, 2usize..=6, any::<bool>(), any::<bool>()).prop_flat_map(|(nj, nv, bnd, rng)| {
        (
            prop::collection::vec(prop::collection::vec(-3.0f64..3.0, nj), nv),
            prop::collection::vec((0.1f64..10.0, 0.1f64..10.0, 0.1f64..10.0), nj),
            prop::collection::vec((-0.5f64..0.5, -0.3f64..0.3, -0.5f64..0.5, -0.3f64..0.3), nj),
        )
            .prop_map(move |(via, lims, b)| {
                let f = if bnd { 1.0 } else { 0.0 };
                let bv = |sel: fn(&(f64, f64, f64, f64)) -> f64, l: fn(&(f64, f64, f64)) -> f64| {
                    Some(
                        b.iter()
                            .zip(&lims)
                            .map(|(b, lm)| f * sel(b) * l(lm))
                            .collect(),
                    )
                };
                // a position range just around the via values (it binds) or none
                let position = rng.then(|| {
                    (0..nj)
                        .map(|j| {
                            let lo = via.iter().map(|p| p[j]).fold(f64::INFINITY, f64::min);
                            let hi = via.iter().map(|p| p[j]).fold(f64::NEG_INFINITY, f64::max);
                            [lo - 0.02, hi + 0.02]
                        })
                        .collect()
                });
                TaskSpec {
                    angle_unit: "rad".into(),
                    via_points: via.clone(),
                    limits: LimitsSpec {
                        velocity: lims.iter().map(|l| l.0).collect(),
                        acceleration: lims.iter().map(|l| l.1).collect(),
                        jerk: lims.iter().map(|l| l.2).collect(),
                        position,
                        ..Default::default()
                    },
                    boundary: BoundarySpec {
                        start_velocity: bv(|b| b.0, |l| l.0),
                        start_acceleration: bv(|b| b.1, |l| l.1),
                        end_velocity: bv(|b| b.2, |l| l.0),
                        end_acceleration: bv(|b| b.3, |l| l.1),
                    },
                    ..Default::default()
                }
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(50))]
    /// Every LP design output lies above the jerk floor and, re-integrated exactly as the
    /// portfolio does, passes the exact check or is refused by it; a task it cannot plan is an
    /// `Infeasible` error, never a bad trajectory.
    #[test]
    fn lp_outputs_pass_the_exact_check(spec in small_task()) {
        let task = Task::new(spec).unwrap();
        let opts = LpOptions { pieces: 5, budget: 5_000 };
        match plan_lp(&task, None, &opts) {
            Ok(out) => {
                // (not the raw output: it carries the LP's residuals, steps at breaks that on
                // rare tasks exceed the verifier's tolerance — the cases seen are in the
                // regression file; no design returns it unpolished)
                let floor = crate::bounds::lower_bound(&task).constrained;
                prop_assert!(out.trajectory.duration() >= floor * (1.0 - 1e-9));
                // re-integrated exactly (as the portfolio does), it passes the exact check
                // and then the verifier — or the check refuses it: on rare tasks the LP's
                // residuals need a jerk correction larger than its tightening (seen: jerk
                // 4.6e-5 and acceleration 8.9e-5 over a 0.1 limit), and the portfolio then
                // drops the member (docs/strict.md §4b); never a bad trajectory unnoticed
                let exact = crate::strict::polish::exact_continuity(&out.trajectory, &task);
                prop_assert!(exact.is_ok(), "{exact:?}");
                let exact = exact.unwrap();
                if crate::strict::check(&exact, &task, true).is_ok() {
                    let v = crate::verify::verify(&exact, &task, &crate::verify::VerifyOptions {
                        path: crate::units::PathMode::Constrained,
                        ..Default::default()
                    }).unwrap();
                    prop_assert!(v.ok, "{:?}", v.violations);
                }
            }
            Err(Error::Infeasible { .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}
