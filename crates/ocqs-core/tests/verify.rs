//! The verifier against trajectories whose feasibility is known without any planner: jerk-limited
//! S-curves built by integrating constant-jerk phases exactly, compressed in time, with broken
//! via points, jumps, ranges and boundaries; and random piecewise cubics against dense sampling.

use ocqs_core::task::{BoundarySpec, LimitsSpec};
use ocqs_core::verify::Worst;
use ocqs_core::{
    verify, AngleUnit, PathMode, Piecewise, Quantity, Task, TaskSpec, Trajectory, Verification,
    VerifyOptions,
};
use proptest::prelude::*;

/// Integrates constant-jerk phases exactly from a state (q, v, a): each phase is one piece
/// `[q, v, a/2, j/6]`, the state after it the closed-form integral.
struct Builder {
    breaks: Vec<f64>,
    coeffs: Vec<[f64; 4]>,
    q: f64,
    v: f64,
    a: f64,
}

impl Builder {
    fn new(q: f64) -> Self {
        Builder {
            breaks: vec![0.0],
            coeffs: vec![],
            q,
            v: 0.0,
            a: 0.0,
        }
    }
    fn t(&self) -> f64 {
        *self.breaks.last().unwrap()
    }
    fn push(&mut self, jerk: f64, h: f64) {
        if h <= 0.0 {
            return;
        }
        self.coeffs.push([self.q, self.v, 0.5 * self.a, jerk / 6.0]);
        self.q += self.v * h + self.a * h * h / 2.0 + jerk * h * h * h / 6.0;
        self.v += self.a * h + jerk * h * h / 2.0;
        self.a += jerk * h;
        let t = self.t() + h;
        self.breaks.push(t);
    }
    /// Dwell until `t` (or snap the last break onto it when it is already there up to rounding).
    fn align(&mut self, t: f64) {
        if t - self.t() > 1e-12 * t.max(1.0) {
            self.push(0.0, t - self.t());
        } else if let Some(last) = self.breaks.last_mut() {
            *last = t;
        }
    }
    fn finish(&self) -> Piecewise {
        Piecewise::new(self.breaks.clone(), self.coeffs.clone()).unwrap()
    }
}

/// The seven phases of a rest-to-rest S-curve reaching exactly velocity `v`, acceleration `a`
/// and jerk `j` (needs v ≥ a²/j), cruising for `cruise`, in direction `sign`.
fn s_curve(b: &mut Builder, sign: f64, [v, a, j]: [f64; 3], cruise: f64) {
    let tj = a / j;
    let ta = v / a - tj;
    assert!(ta >= 0.0, "v ≥ a²/j needed");
    for (jerk, h) in [
        (sign * j, tj),
        (0.0, ta),
        (-sign * j, tj),
        (0.0, cruise),
        (-sign * j, tj),
        (0.0, ta),
        (sign * j, tj),
    ] {
        b.push(jerk, h);
    }
}

fn s_curve_time([v, a, j]: [f64; 3], cruise: f64) -> f64 {
    let tj = a / j;
    4.0 * tj + 2.0 * (v / a - tj) + cruise
}

/// Limits (deg): velocity, acceleration, jerk per joint; every joint satisfies v ≥ a²/j.
const LIMITS: [[f64; 3]; 3] = [[100.0, 45.0, 60.0], [95.0, 40.0, 60.0], [120.0, 75.0, 70.0]];

/// A stop-and-go motion: segment i moves joint j by an S-curve with profile
/// `fraction[j] × LIMITS[j]`, direction `moves[i][j].0` and cruise `moves[i][j].1`; all joints
/// stop together (`aligned`) or each runs its segments back to back and they meet at the end.
/// Returns the trajectory (degrees) and the via values it stops at.
struct Motion {
    traj: Trajectory,
    via: Vec<Vec<f64>>,
}

fn stop_and_go(fraction: &[[f64; 3]], moves: &[Vec<(f64, f64)>], aligned: bool) -> Motion {
    let n = fraction.len();
    let start: Vec<f64> = (0..n).map(|j| 10.0 * j as f64 - 5.0).collect();
    let mut builders: Vec<Builder> = start.iter().map(|&q| Builder::new(q)).collect();
    let profile = |j: usize| -> [f64; 3] { [0, 1, 2].map(|m| fraction[j][m] * LIMITS[j][m]) };
    let mut via = vec![start.clone()];
    let mut via_times = vec![vec![0.0; n]];
    for seg in moves {
        let seg_time = (0..n)
            .map(|j| s_curve_time(profile(j), seg[j].1))
            .fold(0.0, f64::max);
        let end = builders[0].t() + seg_time;
        let mut row_t = vec![];
        for (j, b) in builders.iter_mut().enumerate() {
            if seg[j].0 != 0.0 {
                s_curve(b, seg[j].0, profile(j), seg[j].1);
            }
            if aligned {
                b.align(end);
            }
            row_t.push(if aligned { end } else { b.t() });
        }
        via.push(builders.iter().map(|b| b.q).collect());
        via_times.push(row_t);
    }
    let end = builders.iter().map(|b| b.t()).fold(0.0, f64::max);
    for b in &mut builders {
        b.align(end);
    }
    if let Some(last) = via_times.last_mut() {
        *last = vec![end; n];
    }
    let traj = Trajectory::new(
        builders.iter().map(|b| b.finish()).collect(),
        via_times,
        AngleUnit::Deg,
    )
    .unwrap();
    Motion { traj, via }
}

/// Three joints, three segments: up, down, up again (via 1 is the highest point of joints 0, 1).
fn three_segments() -> Vec<Vec<(f64, f64)>> {
    vec![
        vec![(1.0, 0.5), (1.0, 0.5), (1.0, 0.2)],
        vec![(-1.0, 0.2), (-1.0, 0.2), (-1.0, 0.6)],
        vec![(1.0, 0.0), (1.0, 0.0), (1.0, 0.3)],
    ]
}

const FULL: [[f64; 3]; 3] = [[1.0; 3]; 3];
const MIXED: [[f64; 3]; 3] = [[1.0, 1.0, 1.0], [0.9, 0.5, 0.5], [0.5, 0.5, 0.5]];

fn task_spec(unit: &str, via: &[Vec<f64>]) -> TaskSpec {
    let k = if unit == "rad" {
        1f64.to_radians()
    } else {
        1.0
    };
    let scale = |m: usize| LIMITS.iter().map(|l| l[m] * k).collect::<Vec<_>>();
    TaskSpec {
        angle_unit: unit.into(),
        via_points: via
            .iter()
            .map(|r| r.iter().map(|x| x * k).collect())
            .collect(),
        intervals: None,
        limits: LimitsSpec {
            velocity: scale(0),
            acceleration: scale(1),
            jerk: scale(2),
            ..Default::default()
        },
        boundary: BoundarySpec::default(),
        ..Default::default()
    }
}

fn task(unit: &str, via: &[Vec<f64>]) -> Task {
    Task::new(task_spec(unit, via)).unwrap()
}

fn run(traj: &Trajectory, task: &Task, path: PathMode) -> Verification {
    verify(traj, task, &VerifyOptions::new(path)).unwrap()
}

const KINEMATIC: [Quantity; 3] = [Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk];

/// Scale a trajectory in time: q_new(t) = q(k t) — breaks / k, coefficient c_m × k^m.
fn compress(traj: &Trajectory, k: f64) -> Trajectory {
    let joints = traj
        .joints()
        .iter()
        .map(|p| {
            Piecewise::new(
                p.breaks().iter().map(|b| b / k).collect(),
                p.coeffs()
                    .iter()
                    .map(|c| [c[0], c[1] * k, c[2] * k * k, c[3] * k * k * k])
                    .collect(),
            )
            .unwrap()
        })
        .collect();
    let via_times = traj
        .via_times()
        .iter()
        .map(|r| r.iter().map(|t| t / k).collect())
        .collect();
    Trajectory::new(joints, via_times, traj.angle_unit()).unwrap()
}

#[test]
fn an_s_curve_on_its_limits_passes_with_ratio_one() {
    let m = stop_and_go(&FULL, &three_segments(), true);
    for unit in ["deg", "rad"] {
        let t = task(unit, &m.via);
        for path in [PathMode::Unconstrained, PathMode::Constrained] {
            let v = run(&m.traj, &t, path);
            assert!(v.ok, "{unit} {path:?}\n{v}");
            for q in KINEMATIC {
                for j in 0..3 {
                    let r = v.per_joint[j][&q];
                    assert!((r - 1.0).abs() < 1e-12, "{q:?} joint {j}: {r}");
                }
            }
            assert!(v.max_ratio[&Quantity::ViaPoint] < 1e-12);
            assert!(v.max_ratio[&Quantity::Boundary] < 1e-12);
            assert!(!v.max_ratio.contains_key(&Quantity::Torque));
            assert!(!v.max_ratio.contains_key(&Quantity::Position));
        }
    }
    // the same motion in radians against the degree task: the unit is read, not assumed
    let v = run(
        &m.traj.to_unit(AngleUnit::Rad),
        &task("deg", &m.via),
        PathMode::Constrained,
    );
    assert!(v.ok, "{v}");
    assert!((v.max_ratio[&Quantity::Jerk] - 1.0).abs() < 1e-12);
}

#[test]
fn constrained_search_without_via_times_finds_the_common_stops() {
    let m = stop_and_go(&FULL, &three_segments(), true);
    let bare = Trajectory::new(m.traj.joints().to_vec(), vec![], AngleUnit::Deg).unwrap();
    let v = run(&bare, &task("deg", &m.via), PathMode::Constrained);
    assert!(v.ok, "{v}");
    for (i, row) in m.traj.via_times().iter().enumerate() {
        for j in 0..3 {
            // the slowest joint is within tolerance of its stop for ±(6 tol / j)^(1/3) ≈ 3 ms
            // around it; the middle of the common interval is the stop up to that asymmetry
            let t = v.passages[i][j];
            assert!((t - row[j]).abs() < 1e-3, "via {i}: {t} vs {}", row[j]);
            assert_eq!(t, v.passages[i][0]);
        }
    }
}

#[test]
fn compressed_in_time_the_ratios_scale_by_k_powers() {
    let m = stop_and_go(&MIXED, &three_segments(), true);
    for k in [1.2, 0.8] {
        let fast = compress(&m.traj, k);
        for unit in ["deg", "rad"] {
            let t = task(unit, &m.via);
            let v = run(&fast, &t, PathMode::Constrained);
            let mut expected_violations = std::collections::BTreeSet::new();
            for (order, q) in KINEMATIC.iter().enumerate() {
                let power = (order + 1) as i32;
                let mut max: f64 = 0.0;
                for j in 0..3 {
                    let want = MIXED[j][order] * k.powi(power);
                    let got = v.per_joint[j][q];
                    assert!(
                        (got / want - 1.0).abs() < 1e-12,
                        "{q:?} j{j}: {got} vs {want}"
                    );
                    if want > 1.0 + 1e-9 {
                        expected_violations.insert((j, *q));
                    }
                    max = max.max(want);
                }
                assert!((v.max_ratio[q] / max - 1.0).abs() < 1e-12);
            }
            let found: std::collections::BTreeSet<_> =
                v.violations.iter().map(|x| (x.joint, x.quantity)).collect();
            assert_eq!(found, expected_violations, "k = {k}\n{v}");
            assert_eq!(v.ok, expected_violations.is_empty());
            // values are reported in the task's unit, limits are the task's own numbers
            let to_task = if unit == "rad" {
                1f64.to_radians()
            } else {
                1.0
            };
            for &(j, q) in &expected_violations {
                let order = q.order().unwrap();
                let lim = LIMITS[j][order - 1] * to_task;
                let want = MIXED[j][order - 1] * k.powi(order as i32) * lim;
                let mut worst: f64 = 0.0;
                for x in v
                    .violations
                    .iter()
                    .filter(|x| (x.joint, x.quantity) == (j, q))
                {
                    assert!((x.limit / lim - 1.0).abs() < 1e-15);
                    assert!(x.value.abs() > x.limit && x.value.abs() <= want * (1.0 + 1e-12));
                    worst = worst.max(x.value.abs());
                }
                assert!((worst / want - 1.0).abs() < 1e-12, "{worst} vs {want}");
            }
            assert!(v.violations.windows(2).all(|w| w[0].time <= w[1].time));
        }
    }
}

#[test]
fn a_via_point_out_of_reach_is_missed_at_the_closest_approach() {
    let m = stop_and_go(&FULL, &three_segments(), true);
    let mut via = m.via.clone();
    // joint 1 peaks at via 1 and never comes back as high
    assert!(via[3][1] < via[1][1]);
    let peak = via[1][1];
    via[1][1] += 5.0;
    let v = run(&m.traj, &task("deg", &via), PathMode::Unconstrained);
    // without via_times the miss is the path's; with them the trajectory's claim fails the same way
    let bare = Trajectory::new(m.traj.joints().to_vec(), vec![], AngleUnit::Deg).unwrap();
    let v2 = run(&bare, &task("deg", &via), PathMode::Unconstrained);
    for v in [&v, &v2] {
        assert_eq!(v.violations.len(), 1, "{v}");
        let x = &v.violations[0];
        assert_eq!(
            (x.joint, x.quantity, x.via_point),
            (1, Quantity::ViaPoint, Some(1))
        );
        assert!((x.value - peak).abs() < 1e-9 && x.limit == via[1][1]);
        // joint 1 is the slowest joint of segment 0: it arrives at its peak as the segment ends
        let arrival = s_curve_time(LIMITS[1], 0.5);
        // the arrival is flat (a double root of q̇): located to ~(6 ε |θ| / j)^(1/3) ≈ 1e-5 s
        assert!((x.time - arrival).abs() < 1e-4, "{} vs {arrival}", x.time);
    }
}

#[test]
fn via_points_passed_out_of_order_are_reported() {
    // every joint moves up three times: its via values increase
    let up = vec![
        vec![(1.0, 0.3); 3],
        vec![(1.0, 0.1); 3],
        vec![(1.0, 0.2); 3],
    ];
    let m = stop_and_go(&FULL, &up, true);
    let mut via = m.via.clone();
    // joint 2 is asked for its second stop before its first
    via[1][2] = m.via[2][2];
    via[2][2] = m.via[1][2];
    let bare = Trajectory::new(m.traj.joints().to_vec(), vec![], AngleUnit::Deg).unwrap();
    let v = run(&bare, &task("deg", &via), PathMode::Unconstrained);
    assert_eq!(v.violations.len(), 1, "{v}");
    let x = &v.violations[0];
    assert_eq!((x.joint, x.via_point), (2, Some(2)));
    // the closest it comes afterwards is where it already is: its second stop
    assert!((x.value - m.via[2][2]).abs() < 1e-9);
    let rows = m.traj.via_times();
    assert!(v.passages[1][2] > rows[1][2] && v.passages[1][2] <= rows[2][2] + 1e-9);
    // in order, the same trajectory is fine
    assert!(run(&bare, &task("deg", &m.via), PathMode::Unconstrained).ok);
}

/// One joint: rest, a jerk phase up to acceleration a, then a kick of (dq, dv, da), then back to
/// rest. Returns the trajectory and its via values (start, end).
fn kicked(dq: f64, dv: f64, da: f64) -> (Trajectory, Vec<Vec<f64>>) {
    let [_, a, j] = LIMITS[0].map(|x| 0.5 * x);
    let tj = a / j;
    let mut b = Builder::new(0.0);
    b.push(j, tj);
    b.q += dq;
    b.v += dv;
    b.a += da;
    // back to zero acceleration, then a constant-jerk phase that ends at rest
    let a_now = b.a;
    let ta = (a_now / j).abs();
    b.push(-a_now.signum() * j, ta);
    let v_now = b.v;
    // with a = 0, v ≠ 0: a symmetric triangle of acceleration brings it to rest
    let t_half = (v_now.abs() / j).sqrt();
    b.push(-v_now.signum() * j, t_half);
    b.push(v_now.signum() * j, t_half);
    let traj = Trajectory::new(vec![b.finish()], vec![], AngleUnit::Deg).unwrap();
    let end = b.q;
    (traj, vec![vec![0.0], vec![end]])
}

fn one_joint_task(via: &[Vec<f64>]) -> Task {
    let mut spec = task_spec("deg", &[vec![0.0; 3], vec![0.0; 3]]);
    spec.via_points = via.to_vec();
    for v in [
        &mut spec.limits.velocity,
        &mut spec.limits.acceleration,
        &mut spec.limits.jerk,
    ] {
        v.truncate(1);
    }
    Task::new(spec).unwrap()
}

#[test]
fn jumps_are_infinite_derivatives() {
    let a = 0.5 * LIMITS[0][1];
    for (kick, of, q) in [
        ([0.0, 0.0, -0.8 * a], Quantity::Acceleration, Quantity::Jerk),
        ([0.0, 3.0, 0.0], Quantity::Velocity, Quantity::Acceleration),
        ([2.0, 0.0, 0.0], Quantity::Position, Quantity::Velocity),
    ] {
        let (traj, via) = kicked(kick[0], kick[1], kick[2]);
        let v = run(&traj, &one_joint_task(&via), PathMode::Unconstrained);
        assert_eq!(v.violations.len(), 1, "{v}");
        let x = &v.violations[0];
        assert_eq!((x.quantity, x.of), (q, Some(of)));
        assert_eq!(x.value, f64::INFINITY);
        let step = kick[of.order().unwrap()];
        assert!((x.jump.unwrap() - step).abs() < 1e-12, "{:?}", x.jump);
        assert!((x.time - a / (0.5 * LIMITS[0][2])).abs() < 1e-12);
        assert_eq!(v.max_ratio[&q], f64::INFINITY);
        assert!(format!("{v}").contains("jumps by"));
    }
    // and without a kick nothing is reported
    let (traj, via) = kicked(0.0, 0.0, 0.0);
    assert!(run(&traj, &one_joint_task(&via), PathMode::Unconstrained).ok);
}

#[test]
fn leaving_the_position_range_is_reported_with_its_ratio() {
    // joint 0 goes up 0.5 s of cruise, then comes back most of the way, with no via at the top
    let mut b = Builder::new(0.0);
    s_curve(&mut b, 1.0, LIMITS[0], 0.5);
    let top = b.q;
    let t_top = b.t();
    s_curve(&mut b, -1.0, LIMITS[0], 0.0);
    let end = b.q;
    let traj = Trajectory::new(vec![b.finish()], vec![], AngleUnit::Deg).unwrap();
    let mut spec = one_joint_task(&[vec![0.0], vec![end]]).spec().clone();
    let (lo, hi) = (-5.0, end + 0.5 * (top - end));
    spec.limits.position = Some(vec![[lo, hi]]);
    let v = run(&traj, &Task::new(spec).unwrap(), PathMode::Unconstrained);
    assert!(!v.ok);
    assert!(v.violations.iter().all(|x| x.quantity == Quantity::Position
        && x.limit == hi
        && x.value > hi
        && x.value <= top + 1e-9));
    let want = (top - 0.5 * (lo + hi)) / (0.5 * (hi - lo));
    let w: Worst = v.worst[&Quantity::Position];
    assert!((w.ratio - want).abs() < 1e-12, "{} vs {want}", w.ratio);
    assert!((w.time - t_top).abs() < 1e-9);
    // a range that holds the top passes, on the top exactly
    let mut spec = one_joint_task(&[vec![0.0], vec![end]]).spec().clone();
    spec.limits.position = Some(vec![[-top, top]]);
    let v = run(&traj, &Task::new(spec).unwrap(), PathMode::Unconstrained);
    assert!(v.ok, "{v}");
    assert!((v.max_ratio[&Quantity::Position] - 1.0).abs() < 1e-12);
}

#[test]
fn a_wrong_boundary_velocity_is_reported() {
    let m = stop_and_go(&FULL, &three_segments(), true);
    let mut spec = task_spec("deg", &m.via);
    spec.boundary.start_velocity = Some(vec![0.0, 7.5, 0.0]);
    spec.boundary.end_acceleration = Some(vec![0.0, 0.0, -4.0]);
    let v = run(&m.traj, &Task::new(spec).unwrap(), PathMode::Unconstrained);
    let got: Vec<_> = v
        .violations
        .iter()
        .map(|x| (x.joint, x.quantity, x.of, x.time, x.limit))
        .collect();
    let end = m.traj.duration();
    let b = Quantity::Boundary;
    let want = vec![
        (1, b, Some(Quantity::Velocity), 0.0, 7.5),
        (2, b, Some(Quantity::Acceleration), end, -4.0),
    ];
    assert_eq!(got, want, "{v}");
    assert!(v.violations.iter().all(|x| x.value.abs() < 1e-12));
    assert!((v.max_ratio[&Quantity::Boundary] - 7.5 / LIMITS[1][0]).abs() < 1e-15);
}

#[test]
fn constrained_path_needs_one_instant_per_via_point() {
    // every joint runs its segments back to back on its own clock; they meet only at the end
    let moves: Vec<Vec<(f64, f64)>> = vec![
        vec![(1.0, 0.5), (1.0, 0.5), (1.0, 0.0)],
        vec![(-1.0, 0.2), (-1.0, 0.2), (-1.0, 0.4)],
        vec![(1.0, 0.0), (1.0, 0.0), (1.0, 0.9)],
    ];
    let m = stop_and_go(&[[1.0; 3], [0.9, 1.0, 1.0], [1.0; 3]], &moves, false);
    let rows = m.traj.via_times();
    for i in 1..rows.len() - 1 {
        assert!((rows[i][0] - rows[i][1]).abs() > 0.1 && (rows[i][2] - rows[i][0]).abs() > 0.1);
    }
    let t = task("deg", &m.via);
    // each joint on its own clock passes in order
    let free = run(&m.traj, &t, PathMode::Unconstrained);
    assert!(free.ok, "{free}");
    for i in 0..m.via.len() {
        for j in 0..3 {
            // a stop is approached as j (t_i − t)³ / 6: q is within rounding of θ over the last
            // (6 ε |θ| / j)^(1/3) ≈ 1e-5 s, and any instant there is a passage
            assert!((free.passages[i][j] - rows[i][j]).abs() < 1e-4);
        }
    }
    // together they do not
    let tied = run(&m.traj, &t, PathMode::Constrained);
    assert!(!tied.ok);
    let bare = Trajectory::new(m.traj.joints().to_vec(), vec![], AngleUnit::Deg).unwrap();
    let tied_bare = run(&bare, &t, PathMode::Constrained);
    assert!(!tied_bare.ok);
    for v in [&tied, &tied_bare] {
        for i in 1..m.via.len() - 1 {
            let at_i: Vec<_> = v
                .violations
                .iter()
                .filter(|x| x.via_point == Some(i))
                .collect();
            assert!(!at_i.is_empty(), "via {i}\n{v}");
            // the reported value is where the joint is at the common instant
            for x in at_i {
                let q = m.traj.joint(x.joint).eval(x.time, 0);
                assert!((x.value - q).abs() < 1e-12);
                assert!((x.value - x.limit).abs() > 1e-6, "{x:?}\n{v}");
            }
        }
    }
}

#[test]
fn constrained_blames_the_odd_joint() {
    // joints 0 and 1 are one motion on two limits sets scaled alike; joint 2 is late at via 1
    let moves: Vec<Vec<(f64, f64)>> = vec![
        vec![(1.0, 0.3), (1.0, 0.3), (1.0, 0.3)],
        vec![(1.0, 0.1), (1.0, 0.1), (1.0, 0.1)],
    ];
    let m = stop_and_go(&FULL, &moves, true);
    let mut rows = m.traj.via_times().to_vec();
    // claim joint 2 reaches via 1 at another instant than joints 0 and 1 do
    rows[1][2] = rows[1][0] + 0.3;
    let lie = Trajectory::new(m.traj.joints().to_vec(), rows.clone(), AngleUnit::Deg).unwrap();
    let v = run(&lie, &task("deg", &m.via), PathMode::Constrained);
    assert_eq!(v.violations.len(), 1, "{v}");
    let x = &v.violations[0];
    assert_eq!((x.joint, x.via_point), (2, Some(1)));
    // the trajectory's own claim about joint 2 is what fails
    assert!((x.time - rows[1][2]).abs() < 1e-12);
}

#[test]
fn errors_name_the_mismatch() {
    let m = stop_and_go(&FULL, &three_segments(), true);
    let one = Trajectory::new(vec![m.traj.joint(0).clone()], vec![], AngleUnit::Deg).unwrap();
    let e = verify(&one, &task("deg", &m.via), &VerifyOptions::default()).unwrap_err();
    assert_eq!(e.location().field, "trajectory");
    let e = verify(
        &m.traj,
        &task("deg", &m.via[..3]),
        &VerifyOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.location().field, "via_times");
    let bad = VerifyOptions::default().rtol(f64::NAN);
    assert!(verify(&m.traj, &task("deg", &m.via), &bad).is_err());
}

#[test]
fn the_summary_reads_at_a_glance() {
    let m = stop_and_go(&MIXED, &three_segments(), true);
    let v = run(
        &compress(&m.traj, 1.2),
        &task("deg", &m.via),
        PathMode::Constrained,
    );
    let s = format!("{v}");
    println!("{s}");
    assert!(s.starts_with("verification ✗"));
    for q in ["velocity", "acceleration", "jerk", "via_point", "boundary"] {
        assert!(s.contains(q), "{s}");
    }
    assert!(s.contains("deg/s³"));
    let ok = run(&m.traj, &task("deg", &m.via), PathMode::Constrained);
    assert!(format!("{ok}").starts_with("verification ✓"));
}

/// A random C² piecewise cubic: random initial state, random jerk phases, integrated exactly.
fn random_cubic(q0: f64, v0: f64, a0: f64, phases: &[(f64, f64)]) -> Piecewise {
    let mut b = Builder::new(q0);
    b.v = v0;
    b.a = a0;
    for &(jerk, h) in phases {
        b.push(jerk, h);
    }
    b.finish()
}

fn phases() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((-80.0..80.0f64, 0.005..1.5f64), 1..30)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Exact extrema agree with dense sampling: never below it beyond rounding, never above it
    /// by more than the sampling error bound (sup of the next derivative × half a step).
    #[test]
    fn max_ratios_equal_dense_sampling(
        q0 in -50.0..50.0f64, v0 in -30.0..30.0f64, a0 in -20.0..20.0f64, ph in phases(),
        unit in prop::sample::select(vec!["deg", "rad"]),
    ) {
        let p = random_cubic(q0, v0, a0, &ph);
        let traj = Trajectory::new(vec![p.clone()], vec![], AngleUnit::Deg).unwrap();
        let end = p.eval(p.end(), 0);
        let mut spec = one_joint_task(&[vec![q0], vec![end]]).spec().clone();
        let (lo, hi) = (q0.min(end) - 40.0, q0.max(end) + 40.0);
        spec.limits.position = Some(vec![[lo, hi]]);
        let k = if unit == "rad" { 1f64.to_radians() } else { 1.0 };
        spec.angle_unit = unit.into();
        spec.via_points = vec![vec![q0 * k], vec![end * k]];
        for v in [&mut spec.limits.velocity, &mut spec.limits.acceleration, &mut spec.limits.jerk] {
            v[0] *= k;
        }
        spec.limits.position = Some(vec![[lo * k, hi * k]]);
        spec.boundary.start_velocity = None;
        let v = verify(&traj, &Task::new(spec).unwrap(), &VerifyOptions::default()).unwrap();
        prop_assert_eq!(v.max_ratio[&Quantity::Jerk].is_finite(), true);
        let lim = [LIMITS[0][0], LIMITS[0][1], LIMITS[0][2]];
        let (c, r) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        const M: usize = 400;
        for order in 0..=3 {
            let (mut dense, mut slack): (f64, f64) = (0.0, 0.0);
            for (kk, cf) in p.coeffs().iter().enumerate() {
                let h = p.breaks()[kk + 1] - p.breaks()[kk];
                // sup of the next derivative on the piece, from the coefficients
                let next = match order {
                    0 => cf[1].abs() + 2.0 * cf[2].abs() * h + 3.0 * cf[3].abs() * h * h,
                    1 => 2.0 * cf[2].abs() + 6.0 * cf[3].abs() * h,
                    2 => 6.0 * cf[3].abs(),
                    _ => 0.0,
                };
                let scale = if order == 0 { r } else { lim[order - 1] };
                slack = slack.max(next * h / M as f64 / 2.0 / scale);
                for m in 0..=M {
                    let s = h * m as f64 / M as f64;
                    let x = cf[0] + s * (cf[1] + s * (cf[2] + s * cf[3]));
                    let d = [x,
                        cf[1] + 2.0 * cf[2] * s + 3.0 * cf[3] * s * s,
                        2.0 * cf[2] + 6.0 * cf[3] * s,
                        6.0 * cf[3]][order];
                    let ratio = if order == 0 { (d - c).abs() / r } else { d.abs() / scale };
                    dense = dense.max(ratio);
                }
            }
            let q = [Quantity::Position, Quantity::Velocity, Quantity::Acceleration, Quantity::Jerk][order];
            let exact = v.max_ratio[&q];
            prop_assert!(exact >= dense * (1.0 - 1e-12) - 1e-12, "{:?}: {} < dense {}", q, exact, dense);
            prop_assert!(exact <= dense + slack + 1e-12, "{:?}: {} > dense {} + {}", q, exact, dense, slack);
        }
    }

    /// Via points taken from the path at increasing instants are always found, each no later
    /// than where it was taken, and brute force sees no earlier passage.
    #[test]
    fn via_points_sampled_from_the_path_are_found_in_order(
        q0 in -50.0..50.0f64, v0 in -30.0..30.0f64, ph in phases(),
        picks in prop::collection::vec(0.0..1.0f64, 0..6),
    ) {
        let p = random_cubic(q0, v0, 0.0, &ph);
        let end_t = p.end();
        let mut ts: Vec<f64> = picks.iter().map(|u| u * end_t).collect();
        ts.sort_by(f64::total_cmp);
        let mut via = vec![vec![q0]];
        via.extend(ts.iter().map(|&t| vec![p.eval(t, 0)]));
        via.push(vec![p.eval(end_t, 0)]);
        let mut spec = one_joint_task(&via).spec().clone();
        for l in [&mut spec.limits.velocity, &mut spec.limits.acceleration, &mut spec.limits.jerk] {
            l[0] = 1e6;
        }
        spec.boundary.start_velocity = Some(vec![v0]);
        let traj = Trajectory::new(vec![p.clone()], vec![], AngleUnit::Deg).unwrap();
        let v = verify(&traj, &Task::new(spec).unwrap(), &VerifyOptions::default()).unwrap();
        let via_v: Vec<_> = v.violations.iter().filter(|x| x.quantity == Quantity::ViaPoint).collect();
        prop_assert!(via_v.is_empty(), "{}", v);
        let mut from = 0.0;
        for (i, &t) in ts.iter().enumerate() {
            let found = v.passages[i + 1][0];
            prop_assert!(found >= from && found <= t + 1e-9, "via {}: {} not in [{}, {}]", i + 1, found, from, t);
            // brute force: q − θ keeps one sign (and stays off it) before the passage
            let target = via[i + 1][0];
            let f0 = p.eval(from, 0) - target;
            let tol = 1e-9 * target.abs().max(57.3).max(1.0);
            if f0.abs() > tol {
                for m in 0..=2000 {
                    let tt = from + (found - from) * m as f64 / 2000.0 * (1.0 - 1e-9);
                    let f = p.eval(tt, 0) - target;
                    prop_assert!(f * f0 > 0.0 || f.abs() <= 1e3 * tol, "earlier passage at {}", tt);
                }
            }
            from = found;
        }
    }
}

/// Not a test: prints how long one verification of a 6-joint, 300-piece trajectory takes. Run
/// once in release: `cargo test --release -p ocqs-core --test verify -- --ignored --nocapture`.
#[test]
#[ignore]
fn measure_speed() {
    let n_joints = 6;
    let joints: Vec<Piecewise> = (0..n_joints)
        .map(|j| {
            // a deterministic C² wiggle: jerk phases of varying sign and length
            let ph: Vec<(f64, f64)> = (0..300)
                .map(|k| {
                    let x = ((k * 7 + j * 13) % 17) as f64 / 17.0;
                    (40.0 * (x - 0.5), 0.02 + 0.03 * x)
                })
                .collect();
            random_cubic(5.0 * j as f64, 0.0, 0.0, &ph)
        })
        .collect();
    let end = joints.iter().map(|p| p.end()).fold(0.0, f64::max);
    let joints: Vec<Piecewise> = joints
        .into_iter()
        .map(|p| {
            let mut b = p.breaks().to_vec();
            let scale = end / p.end();
            b.iter_mut().for_each(|t| *t *= scale);
            if let Some(last) = b.last_mut() {
                *last = end;
            }
            let c = p
                .coeffs()
                .iter()
                .map(|c| {
                    [
                        c[0],
                        c[1] / scale,
                        c[2] / scale.powi(2),
                        c[3] / scale.powi(3),
                    ]
                })
                .collect();
            Piecewise::new(b, c).unwrap()
        })
        .collect();
    let ts: Vec<f64> = (0..8).map(|i| end * i as f64 / 7.0).collect();
    let via: Vec<Vec<f64>> = ts
        .iter()
        .map(|&t| joints.iter().map(|p| p.eval(t, 0)).collect())
        .collect();
    let rows: Vec<Vec<f64>> = ts.iter().map(|&t| vec![t; n_joints]).collect();
    let traj = Trajectory::new(joints, rows, AngleUnit::Deg).unwrap();
    let mut spec = task_spec("deg", &vec![vec![0.0; 3]; 2]);
    spec.via_points = via;
    for l in [
        &mut spec.limits.velocity,
        &mut spec.limits.acceleration,
        &mut spec.limits.jerk,
    ] {
        *l = vec![1e4; n_joints];
    }
    let t = Task::new(spec).unwrap();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let v = run(&traj, &t, path);
        let runs = 2000;
        let start = std::time::Instant::now();
        for _ in 0..runs {
            std::hint::black_box(run(&traj, &t, path));
        }
        let per = start.elapsed().as_secs_f64() / runs as f64;
        println!(
            "{path:?}: {} pieces per joint, {} violations, {:.1} µs per verify",
            traj.joint(0).n_pieces(),
            v.violations.len(),
            per * 1e6
        );
    }
}

/// Limits many orders of magnitude apart (jerk 10⁸ against acceleration 2.5, issue 17): an
/// acceleration step that the jerk limit ramps within the time axis' floating-point resolution
/// at the break is rounding, not an infinite jerk; a step a hundred times larger still is.
#[test]
fn a_step_below_the_time_resolution_of_a_huge_jerk_limit_is_not_a_jump() {
    let jerk = 1e8;
    let build = |da: f64| {
        let mut b = Builder::new(0.0);
        b.push(jerk, 2e-8); // a = 2
        b.push(0.0, 1.0);
        b.a += da;
        let a = b.a;
        b.push(-jerk, a / jerk);
        // brake at −2: ramp down, hold, ramp back to zero, ending at rest
        let ramp = 2.0 / jerk;
        let hold = (b.v - 2.0 * ramp) / 2.0;
        b.push(-jerk, ramp);
        b.push(0.0, hold);
        b.push(jerk, ramp);
        let end = b.q;
        let traj = Trajectory::new(vec![b.finish()], vec![], AngleUnit::Rad).unwrap();
        let spec = TaskSpec {
            angle_unit: "rad".into(),
            via_points: vec![vec![0.0], vec![end]],
            limits: LimitsSpec {
                velocity: vec![10.0],
                acceleration: vec![2.5],
                jerk: vec![jerk],
                ..LimitsSpec::default()
            },
            ..TaskSpec::default()
        };
        run(&traj, &Task::new(spec).unwrap(), PathMode::Unconstrained)
    };
    // rtol·A = 2.5e-9 < 1e-8 < J · 4ε · t ≈ 9e-8 at t ≈ 1 s
    let small = build(1e-8);
    assert!(small.ok, "{small}");
    let large = build(1e-6);
    assert!(!large.ok);
    assert_eq!(large.violations[0].quantity, Quantity::Jerk);
    assert_eq!(large.violations[0].of, Some(Quantity::Acceleration));
}

/// `binding`: per segment the joint and quantity with the largest ratio between its passages.
/// Joint 1 cruises at its velocity limit in every segment while the others stay below 0.7 of
/// every limit; a motion played slower moves every ratio down by the known powers.
#[test]
fn binding_names_the_joint_and_quantity_that_sets_each_segment() {
    let fractions = [[0.6, 0.6, 0.6], [1.0, 0.7, 0.7], [0.5, 0.5, 0.5]];
    let m = stop_and_go(&fractions, &three_segments(), true);
    let t = task("deg", &m.via);
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let v = run(&m.traj, &t, path);
        assert!(v.ok, "{v}");
        assert_eq!(v.binding.len(), 3);
        for (i, b) in v.binding.iter().enumerate() {
            assert_eq!(b.segment, i);
            assert_eq!((b.joint, b.quantity), (1, Quantity::Velocity), "{b:?}");
            assert!((b.ratio - 1.0).abs() < 1e-12, "{b:?}");
        }
    }
    // twice as slow: velocity ratios halve, acceleration quarter: joint 1's velocity still sets it
    let slow = compress(&m.traj, 0.5);
    let v = run(&slow, &t, PathMode::Constrained);
    for b in &v.binding {
        assert_eq!((b.joint, b.quantity), (1, Quantity::Velocity), "{b:?}");
        assert!((b.ratio - 0.5).abs() < 1e-12, "{b:?}");
    }
}

/// The `plan_small` fuzz artifact of docs/robustness.md (limits 10⁻¹ to 10⁹ on moves of 10⁻⁵ °):
/// the strict unconstrained plan's "jerk jump" was the rounding of its pieces at a break, within
/// the time axis' resolution; both strict plans verify.
#[test]
fn the_extreme_scale_fuzz_reproducer_verifies() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fuzz/reproducers/strict-unconstrained-1.toml"
    );
    let task = Task::from_toml_file(std::path::Path::new(file)).unwrap();
    for path in [PathMode::Unconstrained, PathMode::Constrained] {
        let r = ocqs_core::plan(
            &task,
            &ocqs_core::PlanOptions::new(ocqs_core::Method::Strict, path),
        )
        .unwrap();
        assert!(r.verification.ok, "{path:?}: {}", r.verification);
    }
}

/// A long cruise from far away ending near zero (c0 = −7.5·10¹¹ rad, c1·h = +7.5·10¹¹ rad: a
/// boundary velocity braked over 10⁶ s and brought back, issue 17's hostile task 192 of seed 18):
/// Horner's value at the piece's end is only known to ulps of its terms, so a next piece that
/// starts at the correctly rounded end is no position step, although the difference is far
/// above `rtol` of the joint's range and of the values there.
#[test]
fn a_position_step_within_the_rounding_of_the_terms_is_not_a_jump() {
    let (c0, v) = (-749541100859.29, 331253.9142798463);
    // a cruise length that ends within 331 rad of zero, where the product rounds far from the
    // exact sum
    let h0 = -c0 / v;
    let h = (0..1000)
        .map(|k| h0 + 1e-6 * k as f64)
        .max_by(|&a, &b| {
            let miss = |h: f64| ((c0 + h * v) - v.mul_add(h, c0)).abs();
            miss(a).total_cmp(&miss(b))
        })
        .unwrap();
    let (left, exact) = (c0 + h * v, v.mul_add(h, c0));
    assert!(
        left.abs() < 400.0 && (left - exact).abs() > 1e-6,
        "premise: {left}, {exact}"
    );
    let cruise = |q: f64, h: f64| (h, [q, v, 0.0, 0.0]);
    let pieces = [cruise(c0, h), cruise(exact, 1.0)];
    let breaks = vec![0.0, pieces[0].0, pieces[0].0 + pieces[1].0];
    let p = Piecewise::new(breaks, pieces.iter().map(|x| x.1).collect()).unwrap();
    let traj = Trajectory::new(vec![p], vec![], AngleUnit::Rad).unwrap();
    let spec = TaskSpec {
        angle_unit: "rad".into(),
        via_points: vec![vec![0.0], vec![300.0]],
        limits: LimitsSpec {
            velocity: vec![1e6],
            acceleration: vec![1.0],
            jerk: vec![1.0],
            ..LimitsSpec::default()
        },
        ..TaskSpec::default()
    };
    let v = run(&traj, &Task::new(spec).unwrap(), PathMode::Unconstrained);
    let steps: Vec<_> = v
        .violations
        .iter()
        .filter(|x| x.of == Some(Quantity::Position))
        .collect();
    assert!(steps.is_empty(), "{steps:?}");
}
