//! Strict planner, constrained path: the **stop-and-go design**, the portfolio's last resort
//! (`docs/strict.md` §4d).
//!
//! Every joint comes to rest at every interior via point; segment i is the unconstrained strict
//! plan (`strict::unconstrained`, its synchronised profiles) of the two-via-point task from via
//! point i to via point i+1 (the task's boundary state at the path's ends, rest between), so all
//! joints leave via point i together and the segment lasts as long as its slowest joint. With
//! two via points each joint's timing is common, so each segment is a constrained motion, and
//! rest states join them with continuous position, velocity and acceleration. It is slower than
//! the other designs wherever a joint could keep moving through a via point (the floors of
//! `bounds::constrained` say how much), but it is planned by the per-joint runs that stay sound
//! over the widest range of limits: it turns a task the other designs cannot plan into a
//! verified plan instead of an error.

use crate::error::{Error, Location, Result};
use crate::numeric::CompensatedSum;
use crate::profile::Profile;
use crate::report::{JointRow, MethodOutput};
use crate::strict::unconstrained::{synchronised_passing, Synchronised};
use crate::strict::{check, dwell, to_piecewise};
use crate::task::Task;
use crate::trajectory::Trajectory;
use crate::units::AngleUnit;

/// Plan the constrained path stopping at every interior via point; the output passes
/// `strict::check`. An error of a segment's plan names that segment's via points.
pub fn plan_stop_and_go(task: &Task) -> Result<MethodOutput> {
    StopAndGo::plan(task)?.lay_out(task)
}

/// The stop-and-go design's segments, planned and not yet laid out: what it takes to know how
/// long the motion lasts, so that a caller comparing it with another plan lays it out only
/// when it wins.
pub(crate) struct StopAndGo(Vec<Option<Synchronised>>);

impl StopAndGo {
    /// Each segment's synchronised profiles ([`plan_segments`]).
    pub(crate) fn plan(task: &Task) -> Result<StopAndGo> {
        plan_segments(task).map(StopAndGo)
    }

    /// How long the motion lasts: the sum of its segments' times.
    pub(crate) fn duration(&self) -> f64 {
        let mut total = CompensatedSum::default();
        for s in self.0.iter().flatten() {
            total.add(s.t);
        }
        total.value()
    }

    /// The segments joined into one trajectory, checked ([`finish`]).
    pub(crate) fn lay_out(&self, task: &Task) -> Result<MethodOutput> {
        finish(
            task,
            &self.0,
            "stop-and-go design: every joint rests at every interior via point",
        )
    }
}

/// [`plan_stop_and_go`] with every segment made to last longer: `lengthen` is given each
/// segment's least stop-and-go time (0 where nothing moves) and returns the times wanted, none
/// shorter; each segment that must last longer is planned again to its time (the synchronised
/// profiles to a target). A retiming's last resort (a control cycle: every via instant a
/// multiple of it): the segments start and end at rest, so each can take its own time.
pub fn plan_stop_and_go_lengthened(
    task: &Task,
    lengthen: &dyn Fn(&[f64]) -> Vec<f64>,
) -> Result<MethodOutput> {
    let mut segments = plan_segments(task)?;
    let own: Vec<f64> = segments
        .iter()
        .map(|s| s.as_ref().map_or(0.0, |s| s.t))
        .collect();
    let wanted = lengthen(&own);
    for (i, (seg, (&t, &w))) in segments.iter_mut().zip(own.iter().zip(&wanted)).enumerate() {
        if w < t {
            return Err(Error::infeasible(
                Location::field("via_points").via_point(i + 1),
                format!(
                    "stop-and-go design, segment {i} → {}: {w} s is below its {t} s",
                    i + 1
                ),
            ));
        }
        if w > t {
            crate::interrupt::check()?;
            let two = task.segment(i)?;
            *seg = Some(lengthened(&two, seg.take(), w).map_err(|e| at_segment(e, i))?);
        }
    }
    finish(
        task,
        &segments,
        "stop-and-go design: every joint rests at every interior via point, each segment \
         lengthened to its time",
    )
}

/// Segment `two` (a two-via-point task) over `w` seconds: its synchronised profiles to that
/// target. A segment where nothing moves (`planned` is `None`) lasts no time and cannot be
/// lengthened (its via points may share an instant).
fn lengthened(two: &Task, planned: Option<Synchronised>, w: f64) -> Result<Synchronised> {
    match planned {
        Some(_) => synchronised_passing(two, Some(w)),
        None => Err(Error::infeasible(
            Location::field("via_points"),
            format!("no joint moves in this segment: it lasts no time, not {w} s"),
        )),
    }
}

/// The segments joined and checked, with `note`.
fn finish(task: &Task, segments: &[Option<Synchronised>], note: &str) -> Result<MethodOutput> {
    let trajectory = concatenate(task, segments)?;
    check(&trajectory, task, true)?;
    let total = trajectory.duration();
    Ok(MethodOutput {
        trajectory,
        table: JointRow::common_total(task.n_joints(), total),
        stages: vec![("stop-and-go design".to_string(), total)],
        search_history: vec![],
        notes: vec![note.to_string()],
    })
}

/// Each segment's synchronised profiles (the unconstrained strict planner's steps before its
/// pieces, with the layout that passes a turn where a boundary's brake carries a joint past
/// one), `None` for a segment where no joint moves and both ends are at rest (it lasts no
/// time).
fn plan_segments(task: &Task) -> Result<Vec<Option<Synchronised>>> {
    let nseg = task.n_via() - 1;
    (0..nseg)
        .map(|i| {
            crate::interrupt::check()?;
            let seg = task.segment(i)?;
            if is_still(&seg) {
                return Ok(None);
            }
            synchronised_passing(&seg, None)
                .map(Some)
                .map_err(|e| at_segment(e, i))
        })
        .collect()
}

/// Whether no joint moves in a two-via-point task and its boundary values are zero.
fn is_still(seg: &Task) -> bool {
    let v = seg.via_points();
    v[0] == v[1] && seg.moving_boundary().is_none()
}

/// A segment's error, said for the whole task: the via point it ends at.
fn at_segment(e: Error, i: usize) -> Error {
    match e {
        Error::Infeasible { message, .. } => Error::infeasible(
            Location::field("via_points").via_point(i + 1),
            format!("stop-and-go design, segment {i} → {}: {message}", i + 1),
        ),
        other => other,
    }
}

/// The segments one after the other: each joint's profiles joined into one sequence (a joint
/// that does not move in a segment dwells for it) and made pieces on one drift-free clock, as
/// the unconstrained planner does (`strict::to_piecewise`: pieces shorter than the time axis'
/// resolution at their instant are merged, not lost); via point i at the start of segment i
/// for every joint.
fn concatenate(task: &Task, segments: &[Option<Synchronised>]) -> Result<Trajectory> {
    let nj = task.n_joints();
    let mut profiles: Vec<Vec<Profile>> = vec![Vec::new(); nj];
    let mut clock = CompensatedSum::default();
    let mut via_times = vec![vec![0.0; nj]];
    for (i, seg) in segments.iter().enumerate() {
        if let Some(s) = seg {
            clock.add(s.t);
            for (j, profs) in s.profiles.iter().enumerate() {
                if profs.is_empty() {
                    profiles[j].push(dwell(task.via_points()[i][j], s.t));
                } else {
                    profiles[j].extend(profs.iter().cloned());
                }
            }
        }
        via_times.push(vec![clock.value(); nj]);
    }
    let total = clock.value();
    let joints = profiles
        .iter()
        .enumerate()
        .map(|(j, p)| to_piecewise(p, task.via_points()[0][j], total, j))
        .collect::<Result<Vec<_>>>()?;
    Trajectory::new(joints, via_times, AngleUnit::Rad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_kinematic_spec;
    use crate::profile::{min_time_run, Side};
    use crate::strict::tests::assert_verified;
    use crate::strict::unconstrained::{is_brake_past_turn, synchronised};
    use crate::task::BoundarySpec;
    use crate::units::PathMode;

    /// The sum over segments of the slowest joint's rest-to-rest least time, from the runs
    /// directly: what a stop-and-go motion through rest via points lasts.
    fn rest_to_rest_total(task: &Task) -> f64 {
        (1..task.n_via())
            .map(|i| {
                (0..task.n_joints())
                    .map(|j| {
                        let d = (task.via_points()[i][j] - task.via_points()[i - 1][j]).abs();
                        let lim = crate::strict::joint_limits(task, j);
                        min_time_run(Side::rest(), Side::rest(), d, &lim)
                            .map_or(0.0, |r| r.duration())
                    })
                    .fold(0.0f64, f64::max)
            })
            .sum()
    }

    #[test]
    fn stops_at_every_via_point_and_lasts_the_slowest_joints_runs() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let out = plan_stop_and_go(&task).unwrap();
        let traj = &out.trajectory;
        assert_verified(traj, &task, PathMode::Constrained);
        let expected = rest_to_rest_total(&task);
        assert!(
            (traj.duration() - expected).abs() <= 1e-9 * expected,
            "{} vs {expected}",
            traj.duration()
        );
        // every joint at rest at every via instant (the interior ones included)
        for row in traj.via_times() {
            let t = row[0];
            assert!(row.iter().all(|&x| x == t));
            for order in 1..=2 {
                let v = traj.eval(t, order).unwrap();
                assert!(
                    v.iter().all(|x| x.abs() < 1e-9),
                    "order {order} at {t}: {v:?}"
                );
            }
        }
    }

    /// Above the constrained floor, and above the full-space design's plan (a motion that may
    /// keep moving through the via points can only be faster).
    #[test]
    fn lies_between_the_floor_and_above_the_plan_through_the_via_points() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let stop = plan_stop_and_go(&task).unwrap().trajectory.duration();
        let floor = crate::bounds::lower_bound(&task).constrained;
        let opts = crate::strict::nlp::NlpOptions::default();
        let full = crate::strict::nlp::plan_nlp(&task, None, &opts).unwrap();
        let full = full.trajectory.duration();
        assert!(
            floor <= full && full < stop,
            "floor {floor}, full {full}, stop {stop}"
        );
    }

    /// Each segment lengthened to the next tenth of a second (and one of them by a further
    /// second) lasts exactly that, at rest at every via instant, and verifies.
    #[test]
    fn lengthened_segments_last_what_was_asked_and_verify() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let own: Vec<f64> = plan_segments(&task)
            .unwrap()
            .iter()
            .map(|s| s.as_ref().map_or(0.0, |s| s.t))
            .collect();
        let wanted = |own: &[f64]| -> Vec<f64> {
            let mut w: Vec<f64> = own.iter().map(|t| (t * 10.0).ceil() / 10.0).collect();
            w[1] += 1.0;
            w
        };
        let out = plan_stop_and_go_lengthened(&task, &wanted).unwrap();
        assert_verified(&out.trajectory, &task, PathMode::Constrained);
        let t: Vec<f64> = out.trajectory.via_times().iter().map(|r| r[0]).collect();
        for (i, (w, seg)) in wanted(&own).iter().zip(t.windows(2)).enumerate() {
            assert!(
                (seg[1] - seg[0] - w).abs() <= 1e-9 * w,
                "segment {i}: {seg:?}, {w}"
            );
            let v = out.trajectory.eval(seg[1], 1).unwrap();
            assert!(
                v.iter().all(|x| x.abs() < 1e-9),
                "velocity at via point {}: {v:?}",
                i + 1
            );
        }
        // shorter than a segment's own time: refused, naming the segment's end
        let short = |own: &[f64]| own.iter().map(|t| 0.5 * t).collect();
        let e = plan_stop_and_go_lengthened(&task, &short).unwrap_err();
        assert!(matches!(e, Error::Infeasible { .. }), "{e}");
        assert!(e.to_string().contains("segment 0"), "{e}");
    }

    /// Seed-1 soak task 4603: a boundary's brake carries a joint past a turn of a first or last
    /// segment, which the default per-joint layout refuses.
    const SOAK_1_4603: &str = r#"
angle_unit = "deg"
via_points = [[2159.8446661165262, 470.9714880159249, -2488.8197785461703], [-723.1626962362922, -2400.5479759338477, -2130.09097655342], [2128.640827500636, -639.1344333304705, 3824.776926704891]]
[limits]
velocity = [4501701.776479434, 14.30986166317759, 1146393898.6297655]
acceleration = [3.8046147064170444, 45750.994413650566, 2430051247.571201]
jerk = [44300.33600773255, 8156759370.566547, 2906029405.7286515]
[boundary]
start_velocity = [1862163.6055880075, -1.6855337603205527, 448603416.21122515]
end_velocity = [-746229.5241721038, 6.815739615244166, -852846.5303630923]
start_acceleration = [1.4617835271342794, 2714.8950411049123, -36689426.255861685]
end_acceleration = [0.34438232292190313, 15382.98141236406, -885433378.4677557]
"#;

    /// A segment whose boundary brake passes a turn is laid out by the layout that passes it
    /// (`unconstrained::synchronised_passing`), so the stop-and-go design plans soak task 4603
    /// and the constrained path verifies (before: "no constrained strict plan found", the
    /// stop-and-go design refusing the brake), also retimed to a longer duration.
    #[test]
    fn a_segment_whose_brake_passes_a_turn_is_planned() {
        let task = Task::new(crate::task::TaskSpec::from_toml_str(SOAK_1_4603).unwrap()).unwrap();
        let refused = (0..task.n_via() - 1).any(|i| {
            let seg = task.segment(i).unwrap();
            synchronised(&seg, None).is_err_and(|e| is_brake_past_turn(&e))
        });
        assert!(
            refused,
            "no segment's default layout refuses a brake past a turn"
        );
        let opts = crate::options::PlanOptions::default();
        let res = crate::plan::plan(&task, &opts).unwrap();
        assert!(res.verification.ok, "{}", res.verification);
        assert!(
            res.notes.iter().any(|n| n.contains("stop-and-go design")),
            "{:?}",
            res.notes
        );
        let longer = 1.5 * res.duration;
        let timing = crate::task::Timing::default().duration(longer);
        let res = crate::plan::plan(&task, &opts.timing(timing.clone())).unwrap();
        crate::strict::tests::assert_retimed("4603", &res, &timing, longer);
    }

    /// Soak seed 1, task 49: three joints, joint 0's velocity limit 10⁻⁴ of joint 2's and
    /// 10⁻¹⁰ of joint 1's. The designs through the via points found 118 764 s; stopping at every
    /// via point takes 69 230 s.
    const SOAK_1_49: &str = r#"
angle_unit = "deg"
via_points = [[35.21027538613615, 48.87737987173607, -30.00028149450678], [-5.599393452730996, -30.280472395397293, -43.15520987824793], [-20.45693289398486, -53.85170654176163, 28.098868937360393], [32.492628324301464, 40.71558757833178, -42.257070142186045], [-38.9727652933028, 39.984600725556476, -4.914541449890485]]
[limits]
velocity = [0.0026012518683399613, 25065155.7931104, 0.21012234713065553]
acceleration = [15606.395613236356, 121692.3232304495, 16159.308733655838]
jerk = [2639.326415930336, 0.31643935120021793, 14136.28855837745]
"#;

    /// The constrained plan is never slower than stopping at every via point: where the designs
    /// through the via points stop short of that (task 49), the stop-and-go design is returned,
    /// noted; where they are faster (PUMA), their plan is.
    #[test]
    fn the_constrained_plan_is_no_slower_than_stopping_at_every_via_point() {
        let opts = crate::options::PlanOptions::default();
        let task49 = Task::new(crate::task::TaskSpec::from_toml_str(SOAK_1_49).unwrap()).unwrap();
        let puma = Task::new(puma600_kinematic_spec()).unwrap();
        for (name, task, stops) in [("49", task49, true), ("PUMA", puma, false)] {
            let res = crate::plan::plan(&task, &opts).unwrap();
            assert!(res.verification.ok, "{name}: {}", res.verification);
            // (the plan is made with the working limits, on task 49 a little below the task's:
            // its stop-and-go motion 2·10⁻⁵ longer than the task's own)
            let stop = StopAndGo::plan(&task).unwrap().duration();
            assert!(
                res.duration <= stop * (1.0 + 1e-4),
                "{name}: {} > {stop}",
                res.duration
            );
            let noted = res.notes.iter().any(|n| n.contains("slower than stopping"));
            assert_eq!(noted, stops, "{name}: {:?}", res.notes);
        }
    }

    #[test]
    fn moving_boundaries_and_a_repeated_via_point_plan_verified() {
        let mut spec = puma600_kinematic_spec();
        let n = spec.via_points[0].len();
        // a via point repeated: a segment where no joint moves lasts no time
        let v = spec.via_points[2].clone();
        spec.via_points.insert(2, v);
        spec.boundary = BoundarySpec {
            start_velocity: Some(vec![1.0; n]),
            end_velocity: Some(vec![-1.0; n]),
            ..BoundarySpec::default()
        };
        let task = Task::new(spec).unwrap();
        let out = plan_stop_and_go(&task).unwrap();
        assert_verified(&out.trajectory, &task, PathMode::Constrained);
        let t = out.trajectory.via_times();
        assert_eq!(t[2][0], t[3][0]);
    }
}
