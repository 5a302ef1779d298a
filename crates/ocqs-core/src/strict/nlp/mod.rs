//! Strict planner, constrained path: the **full-space design** (beyond the paper).
//!
//! The same transcription as the LP design (`strict/constrained_lp.rs`: per joint and segment a
//! C2 piecewise cubic with constant-jerk pieces at fixed fractions of the segment, limits as
//! linear sufficient conditions on the knot states and Bézier control points), but the segment
//! durations are unknowns of one nonlinear program together with every joint's via states and
//! jerks, solved by a Newton-type primal–dual interior point (`ipm.rs`) whose linear algebra
//! eliminates the problem block by block (`kkt.rs`): cost per iteration linear in the via points,
//! tens of iterations per plan instead of the LP design's hundreds of LP solves.
//!
//! Files, in the order a plan goes through them: `transcription.rs` (one block's rows),
//! `problem.rs` (the whole problem), `start.rs` (the start), `ipm.rs` (the iteration),
//! `kkt.rs` + `dense.rs` (its linear algebra), then this file assembles the trajectory.

mod dense;
mod filter;
mod ipm;
mod kkt;
mod problem;
mod refine;
mod start;
mod transcription;

use crate::error::{Error, Location, Result};
use crate::report::{JointRow, MethodOutput};
use crate::task::Task;
use crate::trajectory::{Piecewise, Trajectory};
use crate::units::AngleUnit;
use ipm::Layout;
use problem::{Grids, HullSets, Problem};
use transcription::Hulls;

/// Options of the full-space design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NlpOptions {
    /// Equal constant-jerk pieces per joint and segment of the first grid (at least 3).
    pub pieces: usize,
    /// Rounds of adaptive splits after the first solve (each a warm-started solve).
    pub rounds: usize,
    /// Interior-point iterations at most, per solve.
    pub max_iter: usize,
}

impl Default for NlpOptions {
    fn default() -> Self {
        NlpOptions {
            pieces: 6,
            rounds: 3,
            max_iter: 200,
        }
    }
}

/// Solves that only add hull rows (no splits) after the last round, at most: each makes the
/// previous solution's violations between knots impossible, so one or two suffice.
const HULL_ROUNDS: usize = 4;

/// Barrier parameter and bound push of a warm start (the previous solution sits on its active
/// bounds; it is moved this far inside them and its multipliers set to this complementarity).
const WARM_MU: f64 = 1e-4;
const WARM_PUSH: f64 = 1e-3;

/// What the design found.
#[derive(Debug, Clone)]
pub(crate) struct NlpDesign {
    /// segment durations (seconds)
    pub h: Vec<f64>,
    /// per joint its pieces (power basis in joint units) and break fractions per segment
    pub coeffs: Vec<Vec<[f64; 4]>>,
    pub grids: Grids,
    pub iterations: usize,
    pub solves: usize,
    pub converged: bool,
}

/// A first guess of the segment durations: per segment the slowest joint's
/// `d/V + V/A + A/J` (a rest-to-rest estimate, long for short moves).
fn guess_durations(task: &Task) -> Vec<f64> {
    let l = task.limits();
    let q = task.via_points();
    (0..task.n_via() - 1)
        .map(|s| {
            (0..task.n_joints())
                .map(|j| {
                    let d = (q[s + 1][j] - q[s][j]).abs();
                    d / l.velocity[j]
                        + l.velocity[j] / l.acceleration[j]
                        + l.acceleration[j] / l.jerk[j]
                })
                .fold(1e-3, f64::max)
        })
        .collect()
}

/// Run the full-space design from durations `h0` (seconds; `None`: [`guess_durations`]).
pub(crate) fn design(task: &Task, h0: Option<&[f64]>, opts: &NlpOptions) -> Result<NlpDesign> {
    let nj = task.n_joints();
    let nseg = task.n_via() - 1;
    let h0: Vec<f64> = match h0 {
        Some(h) => h.to_vec(),
        None => guess_durations(task),
    };
    let k = opts.pieces.max(3);
    let grids: Grids = vec![vec![vec![1.0 / k as f64; k]; nseg]; nj];
    let all = std::env::var_os("OCQS_NLP_ALL_HULLS").is_some();
    let hulls: HullSets = vec![
        vec![
            Hulls {
                velocity: vec![all; k],
                position: vec![all; k]
            };
            nseg
        ];
        nj
    ];
    let time = h0.iter().sum::<f64>() / nseg as f64;
    let cold = ipm::Settings {
        max_iter: opts.max_iter,
        ..Default::default()
    };
    let warm = ipm::Settings {
        mu0: WARM_MU,
        push: WARM_PUSH,
        monotone_start: false,
        ..cold
    };
    let mut best: Option<(Problem, ipm::Iterate)> = None;
    let mut next: Option<ipm::Iterate> = None;
    let (mut iterations, mut solves) = (0, 0);
    let mut p = Problem::new(task, &grids, &hulls, time);
    for round in 0..=opts.rounds + HULL_ROUNDS {
        let (start, set) = match next.take() {
            None => (
                ipm::Start::Cold(start::start(&p, task.via_points(), &h0)),
                cold,
            ),
            Some(it) => (ipm::Start::Warm(it), warm),
        };
        let out = ipm::solve(&p, start, &set);
        iterations += out.iterations;
        solves += 1;
        if !out.converged {
            break;
        }
        let lay = Layout::of(&p);
        let r = refine::refine(&p, &lay, &out.iterate, round < opts.rounds);
        let done = r.splits == 0 && r.new_hulls == 0;
        if std::env::var_os("OCQS_NLP_TRACE").is_some() {
            eprintln!(
                "round {round}: {} iterations, total {:.6}, {} pieces; next: {} splits, {} hull pieces",
                out.iterations,
                (0..nseg).map(|s| out.iterate.x[s]).sum::<f64>() * time,
                p.n_u,
                r.splits,
                r.new_hulls
            );
        }
        // only a solution with no violation between its knots is kept
        let clean = r.new_hulls == 0;
        if done {
            if clean {
                best = Some((p, out.iterate));
            }
            break;
        }
        let q = Problem::new(task, &r.grids, &r.hulls, time);
        next = Some(refine::warm_iterate(
            &q,
            &p,
            &out.iterate,
            &r.spans,
            WARM_MU,
            WARM_PUSH,
        ));
        let solved = std::mem::replace(&mut p, q);
        if clean {
            best = Some((solved, out.iterate));
        }
    }
    let Some((p, it)) = best else {
        return Err(Error::infeasible(
            Location::field("via_points"),
            format!("full-space design: no convergence ({iterations} interior-point iterations)"),
        ));
    };
    let lay = Layout::of(&p);
    let x = &it.x;
    let h: Vec<f64> = (0..nseg).map(|s| x[lay.h + s] * time).collect();
    let coeffs = (0..nj)
        .map(|j| joint_pieces(&p, &lay, x, task, j))
        .collect();
    let grids = (0..nj)
        .map(|j| {
            (0..nseg)
                .map(|s| p.blocks[s * nj + j].frac.clone())
                .collect()
        })
        .collect();
    Ok(NlpDesign {
        h,
        coeffs,
        grids,
        iterations,
        solves,
        converged: true,
    })
}

/// Joint `j`'s pieces from the solution: from each via point's value and solved state, the
/// solved jerks integrated piece by piece (joint units).
fn joint_pieces(p: &Problem, lay: &Layout, x: &[f64], task: &Task, j: usize) -> Vec<[f64; 4]> {
    let sc = &p.scales[j];
    let q = task.via_points();
    let mut out = Vec::new();
    for s in 0..p.nseg {
        let b = &p.blocks[s * p.nj + j];
        let h = x[lay.h + s] * p.time;
        let z = lay.z + p.z_index(s, j);
        let (mut pp, mut v, mut a) = (q[s][j], x[z] * sc.v, x[z + 1] * sc.a);
        for (m, f) in b.frac.iter().enumerate() {
            let u = x[lay.u + b.u_off + m] * sc.j;
            let tau = h * f;
            out.push([pp, v, a / 2.0, u / 6.0]);
            pp += v * tau + a * tau * tau / 2.0 + u * tau.powi(3) / 6.0;
            v += a * tau + u * tau * tau / 2.0;
            a += u * tau;
        }
    }
    out
}

/// The trajectory of a design (radians): per-joint breaks from its grids, its pieces, the
/// via instants, then re-integrated exactly (`polish`).
fn trajectory(task: &Task, d: &NlpDesign) -> Result<Trajectory> {
    let nj = task.n_joints();
    let mut t_via = vec![0.0];
    for &hi in &d.h {
        let t0 = *t_via.last().expect("non-empty");
        t_via.push(t0 + hi);
    }
    let total = *t_via.last().expect("non-empty");
    let pieces = (0..nj)
        .map(|j| {
            let mut br = vec![0.0];
            for (s, g) in d.grids[j].iter().enumerate() {
                let (t0, t1) = (t_via[s], t_via[s + 1]);
                let mut f = 0.0;
                for &fm in &g[..g.len() - 1] {
                    f += fm;
                    br.push(t0 + (t1 - t0) * f);
                }
                br.push(t1);
            }
            Piecewise::new(br, d.coeffs[j].clone())
        })
        .collect::<Result<Vec<_>>>()?;
    let via_times: Vec<Vec<f64>> = t_via.iter().map(|&t| vec![t.min(total); nj]).collect();
    let traj = Trajectory::new(pieces, via_times, AngleUnit::Rad)?;
    crate::strict::polish::exact_continuity(&traj, task)
}

/// Plan the constrained path with the full-space design; the output passes `strict::check`.
pub fn plan_nlp(task: &Task, h0: Option<&[f64]>, opts: &NlpOptions) -> Result<MethodOutput> {
    let d = design(task, h0, opts)?;
    if !d.converged {
        return Err(Error::infeasible(
            Location::field("via_points"),
            format!(
                "full-space design: no convergence in {} iterations",
                d.iterations
            ),
        ));
    }
    let trajectory = trajectory(task, &d)?;
    crate::strict::check(&trajectory, task, true)?;
    let total = trajectory.duration();
    let table = (0..task.n_joints())
        .map(|j| JointRow {
            joint: j,
            compensated_time: Some(total),
            ..Default::default()
        })
        .collect();
    Ok(MethodOutput {
        trajectory,
        table,
        stages: vec![("full-space design".to_string(), total)],
        search_history: vec![],
        notes: vec![format!(
            "full-space design: {} interior-point iterations",
            d.iterations
        )],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::puma600_kinematic_spec;

    #[test]
    fn puma_full_space_design_verifies() {
        let task = Task::new(puma600_kinematic_spec()).unwrap();
        let out = plan_nlp(&task, None, &NlpOptions::default()).unwrap();
        let v = crate::verify(
            &out.trajectory,
            &task,
            &crate::VerifyOptions {
                path: crate::PathMode::Constrained,
                ..Default::default()
            },
        )
        .unwrap();
        eprintln!("{:?} {}", out.notes, out.trajectory.duration());
        assert!(v.ok, "{v}");
    }
}
