//! Tests of the OCQS stages together and of the whole §III.1–III.6 procedure.

use super::*;
use crate::examples::puma600_kinematic_spec;
use crate::options::Method;
use crate::plan::plan;
use crate::task::{LimitsSpec, Task, TaskSpec};
use crate::trajectory::poly_eval;
use proptest::prelude::*;

fn puma() -> Task {
    Task::new(puma600_kinematic_spec()).unwrap()
}

fn opts(path: PathMode) -> PlanOptions {
    PlanOptions {
        path,
        ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
    }
}

/// Largest |derivative| / limit over the whole trajectory, per order (1: velocity, 2: acceleration,
/// 3: jerk), from the exact per-piece extrema.
fn max_ratios(traj: &Trajectory, task: &Task) -> [f64; 4] {
    let lim = task.limits();
    let mut r = [0.0f64; 4];
    for (j, p) in traj.joints().iter().enumerate() {
        for k in 0..p.n_pieces() {
            for (order, l) in [
                (1, lim.velocity[j]),
                (2, lim.acceleration[j]),
                (3, lim.jerk[j]),
            ] {
                r[order] = r[order].max(p.extremum(k, order).max_abs / l);
            }
        }
    }
    r
}

/// Invariants every planned trajectory must satisfy, whatever the task.
fn check_trajectory(
    task: &Task,
    o: &PlanOptions,
    out: &MethodOutput,
) -> std::result::Result<(), TestCaseError> {
    let traj = &out.trajectory;
    let via = task.via_points();
    let n = task.n_via();
    let scale = 1.0 + via.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    prop_assert_eq!(traj.via_times().len(), n);
    for j in 0..task.n_joints() {
        let p = traj.joint(j);
        // every joint passes every via point exactly, in order
        for i in 0..n {
            let t = traj.via_times()[i][j];
            let q = p.eval(t, 0);
            prop_assert!(
                (q - via[i][j]).abs() < 1e-8 * scale,
                "joint {j} via {i}: {q} vs {}",
                via[i][j]
            );
            if i > 0 {
                prop_assert!(t >= traj.via_times()[i - 1][j] - 1e-12);
            }
        }
        // C1 everywhere: windows and quadratic approximations share position and velocity
        let (b, c) = (p.breaks(), p.coeffs());
        for k in 0..p.n_pieces() - 1 {
            let h = b[k + 1] - b[k];
            for order in 0..2 {
                let l = poly_eval(&c[k], h, order);
                let r = poly_eval(&c[k + 1], 0.0, order);
                // the rounding of evaluating piece k at its end grows with the size of its terms
                let terms: f64 = (order..4)
                    .map(|p| {
                        (c[k][p] * h.powi((p - order) as i32)).abs()
                            * (p.max(1) as f64).powi(order as i32)
                    })
                    .sum();
                // and the break times are absolute: b[k+1] − b[k] differs from the piece's own
                // length by a few ulps of b[k+1], which the next derivative turns into a jump
                let dh = 8.0 * f64::EPSILON * b[k + 1].abs();
                let slope = poly_eval(&c[k], h, order + 1).abs();
                prop_assert!(
                    (l - r).abs() < 1e-9 * (1.0 + terms) * scale + slope * dh,
                    "joint {j} order {order} at break {k}: {l} vs {r} (h {h}, {:?})",
                    c[k]
                );
            }
        }
        prop_assert!(c.iter().flatten().all(|x| x.is_finite()));
    }
    // compensated times are one for all joints
    let d = traj.duration();
    for row in &out.table {
        let ct = row.compensated_time.unwrap();
        prop_assert!(
            (ct - d).abs() < 1e-9 * d.max(1.0),
            "joint {} compensated {ct} vs {d}",
            row.joint
        );
        // the search never lengthens a joint's time
        prop_assert!(row.minimized_time.unwrap() <= row.initial_time.unwrap() + 1e-12);
        prop_assert!(row.search_phases.unwrap() <= search::MAX_PHASES);
    }
    if o.path == PathMode::Constrained {
        for (i, row) in traj.via_times().iter().enumerate() {
            for &t in row {
                prop_assert!(
                    (t - row[0]).abs() < 1e-9 * d.max(1.0),
                    "via {i} passed at {t} and {}",
                    row[0]
                );
            }
        }
    }
    Ok(())
}

#[test]
fn puma_both_modes_hold_the_invariants_and_report() {
    let task = puma();
    let mut totals = Vec::new();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        for search in [false, true] {
            let o = PlanOptions {
                search,
                ..opts(path)
            };
            let p = plan_stages(&task, &o).unwrap();
            let out = plan_paper(&task, &o).unwrap();
            check_trajectory(&task, &o, &out).unwrap();
            let r = max_ratios(&out.trajectory, &task);
            eprintln!(
                "{path:?} search={search}: duration {:.3} s; assumed h = {:?}; max |v|/V {:.2}, |a|/A {:.2}, |j|/J {:.2}",
                out.trajectory.duration(),
                p.intervals.iter().map(|h| (h * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
                r[1],
                r[2],
                r[3]
            );
            for row in &out.table {
                eprintln!(
                    "| {} | {:.3} | {:.3} | {} | {} | {:.3} | {:.3} | {} |",
                    row.joint + 1,
                    row.assumed_time.unwrap(),
                    row.initial_time.unwrap(),
                    row.search_phases.unwrap(),
                    row.searched_paths.unwrap(),
                    row.minimized_time.unwrap(),
                    row.compensated_time.unwrap(),
                    row.vanished_intervals.unwrap()
                );
            }
            totals.push(out.trajectory.duration());
        }
    }
    // constrained never faster than unconstrained, with and without the search
    assert!(totals[2] >= totals[0] - 1e-12 && totals[3] >= totals[1] - 1e-12);
    // the search never makes the total longer
    assert!(totals[1] <= totals[0] && totals[3] <= totals[2] + 1e-12);
}

/// §III.5: every quadratic becomes exactly l = `quad_divisions` pieces of h_quad / l each.
#[test]
fn each_quadratic_becomes_l_pieces() {
    let task = puma();
    for l in [2, 5, 8] {
        let o = PlanOptions {
            quad_divisions: l,
            ..opts(PathMode::Constrained)
        };
        let p = plan_stages(&task, &o).unwrap();
        for jp in &p.joints {
            let (pw, _) = assemble_joint(jp, l).unwrap();
            let windows: usize = jp
                .segments
                .iter()
                .map(|s| s.window.iter().filter(|c| c.h >= 1e-12).count())
                .sum();
            assert_eq!(pw.n_pieces(), windows + l * jp.quads.len());
            // the pieces of quadratic 0 start right after window 0
            let w0 = jp.segments[0].window.len();
            let b = pw.breaks();
            for k in 0..l {
                let h = b[w0 + k + 1] - b[w0 + k];
                assert!((h - jp.quads[0].h_quad / l as f64).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn deterministic_bit_for_bit() {
    let task = puma();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let a = plan_paper(&task, &opts(path)).unwrap();
        let b = plan_paper(&task, &opts(path)).unwrap();
        assert_eq!(a.trajectory, b.trajectory);
        assert_eq!(a.table, b.table);
        assert_eq!(a.search_history, b.search_history);
    }
}

#[test]
fn every_segment_sits_at_its_binding_limit_before_contraction() {
    let task = puma();
    let p = plan_stages(&task, &opts(PathMode::Unconstrained)).unwrap();
    let lim = task.limits();
    for jp in &p.joints {
        let j = jp.joint;
        for s in &jp.segments {
            let r =
                scaling::limit_ratios(&s.cubics, lim.velocity[j], lim.acceleration[j], lim.jerk[j]);
            assert!(
                (r.scaling_factor() - 1.0).abs() < 1e-12,
                "joint {j} segment {}: {r:?}",
                s.index
            );
            // contraction only cuts: the window is never longer than the scaled segment
            assert!(s.duration() <= s.cubics[0].h + s.cubics[1].h + 1e-12);
        }
    }
}

#[test]
fn search_history_never_increases_and_counts_paths() {
    let task = puma();
    let p = plan_stages(&task, &opts(PathMode::Unconstrained)).unwrap();
    for row in &p.table {
        let recs: Vec<_> = p
            .search_history
            .iter()
            .filter(|r| r.joint == row.joint)
            .collect();
        assert_eq!(recs.len(), row.searched_paths.unwrap());
        let mut last = row.initial_time.unwrap();
        for r in &recs {
            assert!(
                r.accepted_time <= last + 1e-12,
                "joint {} went up: {} after {last}",
                r.joint,
                r.accepted_time
            );
            if r.exchanged == 0 {
                assert!((r.accepted_time - last).abs() <= 1e-12 * last);
            }
            last = r.accepted_time;
        }
        assert!((last - row.minimized_time.unwrap()).abs() < 1e-9);
        // each phase tries at least u = 1 and u = 2, both signs
        assert!(row.searched_paths.unwrap() >= 4 * row.search_phases.unwrap());
        // phases are numbered 1..=phases in order
        assert!(recs.windows(2).all(|w| w[0].phase <= w[1].phase));
        assert_eq!(
            recs.last().map(|r| r.phase),
            Some(row.search_phases.unwrap())
        );
    }
}

#[test]
fn global_scaling_lands_on_the_binding_limit() {
    let task = puma();
    let (h, passes) = initial::assumed_intervals(&task).unwrap();
    assert!(passes >= 1);
    let k = initial::global_scaling_factor(&task, &h).unwrap();
    assert!((k - 1.0).abs() < 1e-9, "K after global scaling {k}");
    // given intervals are taken as they are
    let given = task.with_intervals(Some(vec![3.0; 7])).unwrap();
    assert_eq!(
        initial::assumed_intervals(&given).unwrap(),
        (vec![3.0; 7], 0)
    );
}

#[test]
fn compensation_equalises() {
    let task = puma();
    let o = PlanOptions {
        search: false,
        ..opts(PathMode::Constrained)
    };
    let p = plan_stages(&task, &o).unwrap();
    let d0 = p.joints[0].interval_durations();
    for jp in &p.joints {
        for (a, b) in jp.interval_durations().iter().zip(&d0) {
            assert!((a - b).abs() < 1e-9);
        }
        // time is only ever added, to quadratics
        for q in &jp.quads {
            assert!(q.h_quad >= q.h_eq29 - 1e-12);
        }
    }
    // unconstrained: shares add up to t_add and go to quadratics only
    let o = PlanOptions {
        search: false,
        ..opts(PathMode::Unconstrained)
    };
    let p = plan_stages(&task, &o).unwrap();
    for (jp, &t) in p.joints.iter().zip(&p.t_add) {
        let added: f64 = jp.quads.iter().map(|q| q.h_quad - q.h_eq29).sum();
        assert!(
            (added - t).abs() < 1e-9,
            "joint {}: {added} vs {t}",
            jp.joint
        );
        assert!(jp.quads.iter().all(|q| q.h_quad >= q.h_eq29 - 1e-12));
    }
    assert!(p.t_add.contains(&0.0), "the slowest joint gets nothing");
    // eq. 35: the shares are proportional to h_diff = h* − h_quad (eqs. 32–33) where positive
    for (jp, &t) in p.joints.iter().zip(&p.t_add) {
        let mut h_diff = Vec::new();
        for (i, q) in jp.quads.iter().enumerate() {
            let (a, b) = (&jp.segments[i], &jp.segments[i + 1]);
            let hs = crate::spline::quadratic_interval(
                a.end_position,
                b.start_position,
                a.end_velocity,
                b.start_velocity,
            );
            h_diff.push(hs.map_or(0.0, |h| (h - q.h_eq29).max(0.0)));
        }
        let sum: f64 = h_diff.iter().sum();
        if t > 0.0 && sum > 0.0 {
            for (q, d) in jp.quads.iter().zip(&h_diff) {
                assert!((q.h_quad - q.h_eq29 - d / sum * t).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn quadratic_approximation_is_exact_at_h_star() {
    // a true quadratic: from (0, 1) at constant acceleration 0.5 for 2 s → (3, 2); h* = 2
    let pieces = quadratic::approximate_quadratic(2.0, 5, (0.0, 1.0), (3.0, 2.0), 0, 0).unwrap();
    assert_eq!(pieces.len(), 5);
    let mut t = 0.0;
    for p in &pieces {
        for i in 0..=4 {
            let s = p.h * i as f64 / 4.0;
            let exact = (t + s) + 0.25 * (t + s) * (t + s);
            assert!((p.eval(s, 0) - exact).abs() < 1e-12);
            assert!((p.eval(s, 2) - 0.5).abs() < 1e-9);
        }
        t += p.h;
    }
    // not at h*: the ends are still met, the acceleration is no longer constant
    let pieces = quadratic::approximate_quadratic(1.0, 5, (0.0, 1.0), (3.0, 2.0), 0, 0).unwrap();
    let last = pieces.last().unwrap();
    assert!((last.eval(last.h, 0) - 3.0).abs() < 1e-12);
    assert!((last.eval(last.h, 1) - 2.0).abs() < 1e-12);
}

#[test]
fn zero_length_quadratic_with_a_gap_is_infeasible() {
    let e = quadratic::approximate_quadratic(0.0, 4, (0.0, 1.0), (0.5, 1.0), 3, 2).unwrap_err();
    match e {
        Error::Infeasible { at, .. } => {
            assert_eq!((at.joint, at.via_point), (Some(3), Some(2)));
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
    assert!(
        quadratic::approximate_quadratic(0.0, 4, (0.5, 1.0), (0.5, 1.0), 0, 0)
            .unwrap()
            .is_empty()
    );
    assert!(quadratic::approximate_quadratic(f64::NAN, 4, (0.0, 1.0), (0.5, 1.0), 0, 0).is_err());
}

#[test]
fn options_are_validated() {
    let task = puma();
    let bad = [
        (
            "theta_div",
            PlanOptions {
                theta_div: 0.0,
                ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
            },
        ),
        (
            "theta_div",
            PlanOptions {
                theta_div: -1.0,
                ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
            },
        ),
        (
            "tol",
            PlanOptions {
                tol: 0.0,
                ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
            },
        ),
        (
            "tol",
            PlanOptions {
                tol: -0.1,
                ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
            },
        ),
        (
            "quad_divisions",
            PlanOptions {
                quad_divisions: 1,
                ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
            },
        ),
    ];
    for (field, o) in bad {
        match plan_paper(&task, &o) {
            Err(Error::Task { at, .. }) => assert_eq!(at.field, field),
            other => panic!("{field}: expected a task error, got {other:?}"),
        }
    }
}

#[test]
fn corridor_is_validated_and_honoured() {
    let task = puma();
    let n = task.n_via();
    let movable = subdivide::movable_knots(n);
    // a band of ±2° around every unsearched end point
    let corridor: Vec<Vec<[f64; 2]>> = (0..task.n_joints())
        .map(|j| {
            let pos = subdivide::knot_positions(&task.joint_via(j));
            movable
                .iter()
                .map(|&k| [pos[k] - 0.035, pos[k] + 0.035])
                .collect()
        })
        .collect();
    let o = PlanOptions {
        corridor: Some(corridor.clone()),
        ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
    };
    let p = plan_stages(&task, &o).unwrap();
    let free = plan_stages(
        &task,
        &PlanOptions::new(Method::Paper, PathMode::Unconstrained),
    )
    .unwrap();
    // the corridor can only cost time
    for (a, b) in p.table.iter().zip(&free.table) {
        assert!(
            a.minimized_time.unwrap() >= b.minimized_time.unwrap() - 1e-9
                || a.minimized_time <= a.initial_time
        );
    }
    let out = plan_paper(&task, &o).unwrap();
    check_trajectory(&task, &o, &out).unwrap();
    // a band that excludes the path near via point 3 of joint 2 is refused, naming both
    let mut bad = corridor.clone();
    let b = 5; // end point 5 belongs to segment 3
    assert_eq!(subdivide::segment_of_end_point(b), 3);
    bad[2][b] = [bad[2][b][1] + 0.1, bad[2][b][1] + 0.2];
    match plan_paper(
        &task,
        &PlanOptions {
            corridor: Some(bad),
            ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
        },
    ) {
        Err(Error::Task { at, .. }) => {
            assert_eq!(
                (at.field.as_str(), at.joint, at.via_point),
                ("corridor", Some(2), Some(3))
            );
        }
        other => panic!("expected a corridor task error, got {other:?}"),
    }
    // wrong shapes
    let mut short = corridor.clone();
    short[1].pop();
    assert!(matches!(
        plan_paper(
            &task,
            &PlanOptions {
                corridor: Some(short),
                ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
            }
        ),
        Err(Error::Task { .. })
    ));
    assert!(matches!(
        plan_paper(
            &task,
            &PlanOptions {
                corridor: Some(corridor[..3].to_vec()),
                ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
            }
        ),
        Err(Error::Task { .. })
    ));
}

#[test]
fn search_keeps_end_points_in_the_position_bounds() {
    // tight position limits: the search must clamp, and the joint's knots stay inside
    let mut spec = puma600_kinematic_spec();
    spec.limits.position = Some(vec![
        [-60.0, 140.0],
        [-80.0, 35.0],
        [-20.0, 205.0],
        [-105.0, 115.0],
        [-65.0, 55.0],
        [-15.0, 85.0],
    ]);
    let task = Task::new(spec).unwrap();
    let lim = task.limits().position.clone().unwrap();
    let bounds = search_bounds(
        &task,
        &PlanOptions::new(Method::Paper, PathMode::Unconstrained),
    )
    .unwrap();
    let n = task.n_via();
    let times = subdivide::knot_times(&initial::assumed_intervals(&task).unwrap().0);
    let movable = subdivide::movable_knots(n);
    for j in 0..task.n_joints() {
        let pos = subdivide::knot_positions(&task.joint_via(j));
        let l = task.limits();
        let ctx = search::JointSearch {
            joint: j,
            times: &times,
            positions: &pos,
            boundary: initial::boundary(&task, j),
            velocity: l.velocity[j],
            acceleration: l.acceleration[j],
            jerk: l.jerk[j],
            movable: &movable,
            bounds: &bounds[j],
        };
        let init = search::build_segments(
            &times,
            &pos,
            &ctx.boundary,
            ctx.velocity,
            ctx.acceleration,
            ctx.jerk,
        )
        .unwrap();
        let out = search::search_joint(&ctx, init, 10f64.to_radians(), 0.01).unwrap();
        for &e in &out.end_points {
            assert!(e >= lim[j][0] && e <= lim[j][1]);
        }
    }
}

#[test]
fn torque_stage_hooks_scale_and_refit() {
    let task = puma();
    let p = plan_stages(&task, &opts(PathMode::Unconstrained)).unwrap();
    let mut jp = p.joints[0].clone();
    let before = jp.clone();
    let k = 1;
    let a_before = jp.quadratic_acceleration(k - 1);
    let a_after = jp.quadratic_acceleration(k);
    jp.scale_segment(k, 1.5);
    assert!((jp.segments[k].duration() - 1.5 * before.segments[k].duration()).abs() < 1e-12);
    assert!(
        (jp.segments[k].start_velocity * 1.5 - before.segments[k].start_velocity).abs() < 1e-12
    );
    // eqs. 58–61: the neighbouring quadratics keep their accelerations
    if let (Some(a), Some(b)) = (a_before, jp.quadratic_acceleration(k - 1)) {
        assert!((a.abs() - b.abs()).abs() < 1e-9 * a.abs().max(1.0));
    }
    if let (Some(a), Some(b)) = (a_after, jp.quadratic_acceleration(k)) {
        assert!((a.abs() - b.abs()).abs() < 1e-9 * a.abs().max(1.0));
    }
    // eq. 62: the quadratic's interval grows by K*
    let mut jq = before.clone();
    jq.scale_quadratic(2, 1.2);
    assert!((jq.quads[2].h_quad - 1.2 * before.quads[2].h_quad).abs() < 1e-12);
    // the via points are still passed exactly after re-assembly
    for plan in [&jp, &jq] {
        let (pw, vt) = assemble_joint(plan, 8).unwrap();
        for (i, &t) in vt.iter().enumerate() {
            assert!((pw.eval(t, 0) - task.via_points()[i][0]).abs() < 1e-9);
        }
    }
}

#[test]
fn plan_dispatches_to_the_paper_method() {
    let task = puma();
    let r = plan(
        &task,
        &PlanOptions {
            method: Method::Paper,
            ..PlanOptions::new(Method::Paper, PathMode::Unconstrained)
        },
    )
    .unwrap();
    assert_eq!(r.trajectory.angle_unit(), crate::units::AngleUnit::Deg);
    assert_eq!(r.table.len(), 6);
    assert_eq!(r.stages.len(), 4);
}

/// Two via points, rest to rest: the clamped spline is symmetric, both windows end at the same
/// speed, so eq. 29 gives the quadratic between them no time at all while it must still cover the
/// gap between the windows. The paper's procedure has no answer; we say so, naming joint and
/// quadratic. With three uneven via points the same joint plans.
#[test]
fn two_via_points_and_one_joint() {
    let spec = |via: Vec<Vec<f64>>| TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        intervals: None,
        limits: LimitsSpec {
            velocity: vec![1.0],
            acceleration: vec![1.0],
            jerk: vec![1.0],
            ..Default::default()
        },
        ..TaskSpec::default()
    };
    let task = Task::new(spec(vec![vec![0.0], vec![1.0]])).unwrap();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        match plan_paper(&task, &opts(path)) {
            Err(Error::Infeasible { at, .. }) => {
                assert_eq!((at.joint, at.via_point), (Some(0), Some(0)))
            }
            other => panic!("expected infeasible, got {other:?}"),
        }
    }
    let task = Task::new(spec(vec![vec![0.0], vec![1.0], vec![1.5]])).unwrap();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let o = opts(path);
        let out = plan_paper(&task, &o).unwrap();
        check_trajectory(&task, &o, &out).unwrap();
    }
}

fn random_task(
    n: usize,
    joints: usize,
    seed: &[f64],
    with_intervals: bool,
    boundary: bool,
) -> Task {
    let via: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..joints)
                .map(|j| 2.5 * seed[(i * 7 + j) % seed.len()])
                .collect()
        })
        .collect();
    let lim = |base: f64, off: usize| -> Vec<f64> {
        (0..joints)
            .map(|j| base * (1.0 + seed[(off + j) % seed.len()].abs()))
            .collect()
    };
    let spec = TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        intervals: with_intervals.then(|| {
            (0..n - 1)
                .map(|i| 0.5 + 2.0 * seed[(3 * i + 1) % seed.len()].abs())
                .collect()
        }),
        limits: LimitsSpec {
            velocity: lim(1.0, 11),
            acceleration: lim(0.8, 23),
            jerk: lim(1.2, 37),
            position: Some(vec![[-3.0, 3.0]; joints]),
            ..Default::default()
        },
        // boundary values within a sixth of their limits (the limits are ≥ base)
        boundary: if boundary {
            let part = |base: f64, off: usize, sd: usize| -> Option<Vec<f64>> {
                Some(
                    lim(base, off)
                        .iter()
                        .enumerate()
                        .map(|(j, x)| x * seed[(j + sd) % 64] / 2.0)
                        .collect(),
                )
            };
            crate::task::BoundarySpec {
                start_velocity: part(0.3, 11, 5),
                end_velocity: part(0.3, 11, 9),
                start_acceleration: part(0.24, 23, 13),
                end_acceleration: part(0.24, 23, 17),
            }
        } else {
            crate::task::BoundarySpec::default()
        },
        ..TaskSpec::default()
    };
    Task::new(spec).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Random tasks (2–30 via points, 1–7 joints): the planner either returns a trajectory that
    /// holds every invariant, or an infeasibility naming a joint; never a panic or a NaN. The
    /// constrained path is never faster than the unconstrained one.
    #[test]
    fn random_tasks_hold_the_invariants(
        n in 2usize..31,
        joints in 1usize..8,
        seed in prop::collection::vec(-1.0f64..1.0, 64),
        with_intervals in any::<bool>(),
        search in any::<bool>(),
        boundary in any::<bool>(),
    ) {
        let task = random_task(n, joints, &seed, with_intervals, boundary);
        let mut totals = [None, None];
        for (m, path) in [PathMode::Unconstrained, PathMode::Constrained].into_iter().enumerate() {
            let o = PlanOptions { search, ..opts(path) };
            match plan_paper(&task, &o) {
                Ok(out) => {
                    check_trajectory(&task, &o, &out)?;
                    totals[m] = Some(out.trajectory.duration());
                }
                Err(Error::Infeasible { at, .. }) => prop_assert!(at.joint.is_some(), "infeasible without a joint: {at:?}"),
                Err(e) => prop_assert!(false, "unexpected error {e}"),
            }
        }
        if let [Some(u), Some(c)] = totals {
            prop_assert!(c >= u - 1e-9 * u.max(1.0), "constrained {c} faster than unconstrained {u}");
        }
    }
}

/// Regression (CI): one joint resting at the same value over four via points, with a start
/// acceleration and an end velocity — the paper's interval guesses must not make the clamped
/// spline system singular.
#[test]
fn repeated_via_points_with_moving_boundaries_plan() {
    let mut seed = vec![0.0; 64];
    for (i, v) in [
        (0, 0.7531450626086148),
        (9, 0.3068356897266829),
        (13, -0.9423395687898843),
        (35, -0.7610645670401806),
        (42, -0.7667427465249093),
    ] {
        seed[i] = v;
    }
    let task = random_task(7, 1, &seed, false, true);
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let o = PlanOptions {
            search: false,
            ..opts(path)
        };
        match plan_paper(&task, &o) {
            Ok(out) => check_trajectory(&task, &o, &out).unwrap(),
            Err(Error::Infeasible { at, .. }) => assert!(at.joint.is_some(), "{at:?}"),
            Err(e) => panic!("{path:?}: unexpected error {e}"),
        }
    }
}
