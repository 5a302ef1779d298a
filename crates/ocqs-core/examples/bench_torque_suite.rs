//! Torque suite (issue 14, item 3): the torque-aware constrained strict planner against today's
//! uniform slow-down, on tasks whose torque limits bind.
//!
//! `cargo run --release -p ocqs-core --example bench_torque_suite -- [N] [SEED] [INDEX]`
//! (defaults: N = 100 random tasks, SEED = 14; with INDEX only that task of the suite is run, with
//! its notes and the torque-aware design's own time; the output of the default run is kept in `benches/results/torque_suite.txt`).
//!
//! 1. The UR5 example (`examples/ur5.toml`, the robot from `examples/ur5.urdf`): its URDF effort
//!    limits scaled by 0.8× the factor at which the first of them binds (the largest
//!    peak |τ_j| / effort_j of its kinematic constrained plan).
//! 2. N random tasks, even indices the loaded PUMA 600 (Table 2's velocity, acceleration and jerk
//!    limits, Appendix D's ranges), odd indices the UR5 (the URDF's velocities and ranges,
//!    accelerations uniform in 5–15 rad/s², jerks in 50–200 rad/s³), 3–8 via points drawn
//!    uniformly inside 80 % of each joint's range (UR5: inside ±0.9π), zero boundary values. Task
//!    i draws from its own SplitMix64 (`support/tasks.rs`) seeded `SEED + i`. From the kinematic
//!    constrained plan (`internals::plan_strict`, no torque limits) the peak |τ_j| and the peak
//!    gravity torque |c_j(θ(t))| along it (1 kHz); one or two joints (drawn among those whose peak
//!    exceeds their gravity peak by more than 1.05/0.95 and is at least 2 % of the model's limit,
//!    so that no limit is absurdly small) get the limit max(u · peak, 1.05 · gravity peak), u
//!    uniform in [0.5, 0.9]; the other joints keep the model's limits. A draw with no such joint is
//!    drawn again (from the same generator, at most 10 times), so every task has a binding limit.
//!
//! For each task: the kinematic time, the uniform slow-down of the kinematic plan
//! (`internals::torque_uniform_slowdown`, eq. 56's K, verified too), the torque-aware plan
//! (`plan` with `Method::Strict`, `PathMode::Constrained`: verified with torque), its wall time,
//! which design won and the torque-aware design's LP count and LP work Σ(nonzeros × interior-point
//! iterations), a figure that does not depend on the machine (from `PlanResult::notes`). Planning
//! times are single runs on whatever machine runs this — not speed claims (no peer is timed in the
//! process).

use ocqs_core::examples::{
    PUMA600_ACCELERATION_DEG, PUMA600_JERK_DEG, PUMA600_RANGE_DEG, PUMA600_TORQUE,
    PUMA600_VELOCITY_DEG,
};
use ocqs_core::internals::{plan_nlp_torque, plan_strict, torque_uniform_slowdown};
use ocqs_core::task::LimitsSpec;
use ocqs_core::{
    plan, verify, Error, Method, PathMode, PlanOptions, PlanResult, Robot, Task, TaskSpec,
    Trajectory, VerifyOptions, DEFAULT_TORQUE_RATE,
};
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[path = "support/tasks.rs"]
mod tasks;
use tasks::Rng;

fn repo_file(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn opts() -> PlanOptions {
    PlanOptions::new(Method::Strict, PathMode::Constrained)
}

/// Peak |τ_j| and peak |c_j(θ)| (gravity alone) along `traj` (radians), sampled at 1 kHz.
fn peaks(robot: &Robot, traj: &Trajectory) -> ocqs_core::Result<(Vec<f64>, Vec<f64>)> {
    let n = robot.n_joints();
    let (t, tau) = robot.torques_sampled(traj, DEFAULT_TORQUE_RATE)?;
    let q = traj.eval_many(&t, 0)?;
    let mut peak = vec![0.0f64; n];
    let mut grav = vec![0.0f64; n];
    for (row, qrow) in tau.chunks_exact(n).zip(q.chunks_exact(n)) {
        let g = robot.try_gravity(qrow)?;
        for j in 0..n {
            peak[j] = peak[j].max(row[j].abs());
            grav[j] = grav[j].max(g[j].abs());
        }
    }
    Ok((peak, grav))
}

/// Which design the constrained planner returned, from its notes.
fn design(notes: &[String]) -> String {
    if notes.iter().any(|n| n.contains("the older designs won")) {
        let member = notes
            .iter()
            .find_map(|n| {
                n.strip_suffix(" won")
                    .and_then(|s| s.rsplit(": ").next())
                    .filter(|_| n.starts_with("constrained strict portfolio"))
            })
            .unwrap_or("?");
        return format!("older: {}", member.trim_start_matches("the "));
    }
    if notes
        .iter()
        .any(|n| n.starts_with("torque-aware full-space design:"))
    {
        return "torque-aware full-space".into();
    }
    if notes.iter().any(|n| n.starts_with("torque: ")) {
        return "kinematic full-space, slowed by the torque stage".into();
    }
    "kinematic full-space (torque not binding)".into()
}

/// The torque-aware design's LP count and LP work, from its note ("…; N LPs, LP work W (…)").
fn design_lps(notes: &[String]) -> Option<(usize, f64)> {
    let note = notes
        .iter()
        .find(|n| n.starts_with("torque-aware full-space design:"))?;
    let (head, tail) = note.rsplit_once(" LPs, LP work ")?;
    let lps = head.rsplit(' ').next()?.parse().ok()?;
    let work = tail.split(' ').next()?.parse().ok()?;
    Some((lps, work))
}

/// One task's numbers.
#[derive(Default)]
struct Outcome {
    model: &'static str,
    n_via: usize,
    binding: String,
    kinematic: Option<f64>,
    uniform: Option<(f64, f64, bool)>,
    planned: Option<(f64, bool)>,
    wall: f64,
    design: String,
    lps: Option<(usize, f64)>,
    error: Option<(&'static str, String)>,
    notes: Vec<String>,
}

impl Outcome {
    fn line(&self, label: &str) -> String {
        let f = |t: Option<f64>| t.map_or("—".to_string(), |t| format!("{t:.4}"));
        let uni = self.uniform.map_or("—".to_string(), |(t, k, ok)| {
            format!("{t:.4} (k {k:.4}{})", if ok { "" } else { ", UNVERIFIED" })
        });
        let pl = self.planned.map_or("—".to_string(), |(t, ok)| {
            format!("{t:.4} {}", if ok { "verified" } else { "UNVERIFIED" })
        });
        let ratio = match (self.planned, self.uniform) {
            (Some((p, _)), Some((u, _, _))) => format!("{:.4}", p / u),
            _ => "—".into(),
        };
        let mut s = format!(
            "{label:>4} {:<5} via {} bind [{}] | kin {} s | uniform {} s | plan {} s, ratio {ratio}, \
             {:.2} s wall | {} | LPs {}",
            self.model,
            self.n_via,
            self.binding,
            f(self.kinematic),
            uni,
            pl,
            self.wall,
            self.design,
            self.lps
                .map_or("—".to_string(), |(l, w)| format!("{l}, work {w:.3e}"))
        );
        if let Some((kind, msg)) = &self.error {
            s += &format!(" | {kind}: {msg}");
        }
        s
    }
}

/// What `Outcome::binding` says of a draw with no joint to bind (redrawn).
const NONE_BINDABLE: &str = "none bindable";
/// How many times a random task is drawn again when no joint can be made to bind.
const MAX_REDRAWS: usize = 10;

/// Plan `spec` (radians, no torque) kinematically, set the torque limits `limits(peak, gravity
/// peak)` returns (`None`: no joint can be made to bind; nothing more is done), then the baseline
/// and the torque-aware plan.
fn run(
    spec: TaskSpec,
    robot: &Robot,
    model: &'static str,
    probe_aware: bool,
    limits: impl FnOnce(&[f64], &[f64]) -> Option<(Vec<f64>, String)>,
) -> Outcome {
    let mut o = Outcome {
        model,
        n_via: spec.via_points.len(),
        ..Default::default()
    };
    let kin = Task::new(spec.clone()).and_then(|t| plan_strict(&t, &opts()));
    let kin = match kin {
        Ok(k) => k,
        Err(e) => {
            o.error = Some(("kinematic plan failed", e.to_string()));
            return o;
        }
    };
    o.kinematic = Some(kin.trajectory.duration());
    let (peak, grav) = match peaks(robot, &kin.trajectory) {
        Ok(p) => p,
        Err(e) => {
            o.error = Some(("torque sampling failed", e.to_string()));
            return o;
        }
    };
    let Some((lim, binding)) = limits(&peak, &grav) else {
        o.binding = NONE_BINDABLE.into();
        return o;
    };
    o.binding = binding;
    let mut spec = spec;
    spec.limits.torque = Some(lim);
    let task = match Task::with_robot(spec, Some(robot.clone())) {
        Ok(t) => t,
        Err(e) => {
            o.error = Some(("task", e.to_string()));
            return o;
        }
    };
    match torque_uniform_slowdown(&task, &kin.trajectory) {
        Ok(Some((traj, k))) => {
            let ok = verify(&traj, &task, &VerifyOptions::new(PathMode::Constrained))
                .map(|v| v.ok)
                .unwrap_or(false);
            o.uniform = Some((traj.duration(), k, ok));
        }
        Ok(None) => {}
        Err(e) => o.notes.push(format!("uniform slow-down failed: {e}")),
    }
    if probe_aware {
        // the torque-aware design on its own, before the torque stage and the portfolio
        let note = match plan_nlp_torque(&task, &kin.trajectory) {
            Ok(Some(a)) => {
                let v = verify(
                    &a.trajectory,
                    &task,
                    &VerifyOptions::new(PathMode::Constrained),
                );
                let ok = match &v {
                    Ok(v) if v.ok => "verified with torque".to_string(),
                    Ok(v) => format!(
                        "NOT verified with torque ({})",
                        v.violations
                            .first()
                            .map_or(String::new(), |x| x.describe(v.angle_unit))
                    ),
                    Err(e) => format!("verifier error: {e}"),
                };
                format!(
                    "torque-aware design alone: {:.4} s, {ok} [{}]",
                    a.trajectory.duration(),
                    a.notes.join("; ")
                )
            }
            Ok(None) => "torque-aware design alone: no torque limits".into(),
            Err(e) => format!("torque-aware design alone failed: {e}"),
        };
        o.notes.push(note);
    }
    let t0 = Instant::now();
    let r: ocqs_core::Result<PlanResult> = plan(&task, &opts());
    o.wall = t0.elapsed().as_secs_f64();
    match r {
        Ok(r) => {
            o.planned = Some((r.duration, r.verification.ok));
            o.design = design(&r.notes);
            o.lps = design_lps(&r.notes);
            if !r.verification.ok {
                let unit = r.verification.angle_unit;
                o.notes.extend(
                    r.verification
                        .violations
                        .iter()
                        .take(3)
                        .map(|v| format!("violation: {}", v.describe(unit))),
                );
            }
            o.notes.extend(r.notes);
        }
        Err(e @ Error::Infeasible { .. }) => o.error = Some(("Infeasible", e.to_string())),
        Err(e) => o.error = Some(("error", e.to_string())),
    }
    o
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_radians()).collect()
}

/// Random task `i` of the suite (radians, no torque limits), its model's name and its ranges.
fn random_spec(i: usize, rng: &mut Rng, ur5: &Robot) -> (TaskSpec, &'static str, Vec<f64>) {
    let puma = i.is_multiple_of(2);
    let nv = rng.int(3, 8);
    let (range, velocity, acceleration, jerk, model_torque, name): (Vec<[f64; 2]>, _, _, _, _, _) =
        if puma {
            (
                PUMA600_RANGE_DEG
                    .iter()
                    .map(|r| [r[0].to_radians(), r[1].to_radians()])
                    .collect(),
                deg(&PUMA600_VELOCITY_DEG),
                deg(&PUMA600_ACCELERATION_DEG),
                deg(&PUMA600_JERK_DEG),
                PUMA600_TORQUE.to_vec(),
                "PUMA",
            )
        } else {
            let lim = ur5.limits();
            (
                lim.iter()
                    .map(|l| l.position.unwrap_or([-TAU, TAU]))
                    .collect(),
                lim.iter().map(|l| l.velocity.unwrap_or(3.15)).collect(),
                (0..6).map(|_| rng.uniform(5.0, 15.0)).collect(),
                (0..6).map(|_| rng.uniform(50.0, 200.0)).collect(),
                lim.iter().map(|l| l.effort.unwrap_or(150.0)).collect(),
                "UR5",
            )
        };
    let via = (0..nv)
        .map(|_| {
            range
                .iter()
                .map(|&[lo, hi]| {
                    if puma {
                        let m = 0.1 * (hi - lo);
                        rng.uniform(lo + m, hi - m)
                    } else {
                        let h = 0.9 * std::f64::consts::PI;
                        rng.uniform(lo.max(-h), hi.min(h))
                    }
                })
                .collect()
        })
        .collect();
    let spec = TaskSpec {
        angle_unit: "rad".into(),
        via_points: via,
        limits: LimitsSpec {
            velocity,
            acceleration,
            jerk,
            position: Some(range),
            ..LimitsSpec::default()
        },
        ..TaskSpec::default()
    };
    (spec, name, model_torque)
}

/// The torque limits of a random task: one or two joints bound (see the module doc), the rest the
/// model's; the binding list says each lowered joint with its u and any joint the model's own
/// limit binds. `None` when no joint qualifies.
fn random_limits(
    rng: &mut Rng,
    model: &[f64],
    peak: &[f64],
    grav: &[f64],
) -> Option<(Vec<f64>, String)> {
    let cand: Vec<usize> = (0..peak.len())
        .filter(|&j| 1.05 * grav[j] < 0.95 * peak[j] && peak[j] >= 0.02 * model[j])
        .collect();
    if cand.is_empty() {
        return None;
    }
    let mut lim = model.to_vec();
    let mut desc = Vec::new();
    let count = rng.int(1, 2).min(cand.len());
    let mut pool = cand;
    for _ in 0..count {
        let j = pool.remove(rng.int(0, pool.len() - 1));
        let u = rng.uniform(0.5, 0.9);
        lim[j] = (u * peak[j]).max(1.05 * grav[j]);
        desc.push(format!("{}: u {u:.2} → {:.3} N·m", j + 1, lim[j]));
    }
    for j in 0..peak.len() {
        if lim[j] == model[j] && model[j] < peak[j] {
            desc.push(format!("{}: model's {} N·m", j + 1, model[j]));
        }
    }
    Some((lim, desc.join(", ")))
}

fn stats(label: &str, v: &mut [f64], unit: &str) {
    if v.is_empty() {
        println!("  {label}: none");
        return;
    }
    v.sort_by(f64::total_cmp);
    let med = if v.len() % 2 == 1 {
        v[v.len() / 2]
    } else {
        0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
    };
    println!(
        "  {label}: median {med:.4}{unit}, min {:.4}{unit}, max {:.4}{unit} (n = {})",
        v[0],
        v[v.len() - 1],
        v.len()
    );
}

fn main() -> ocqs_core::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(100);
    let seed: u64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(14);
    let only: Option<usize> = args.get(2).and_then(|a| a.parse().ok());
    let ur5 = Robot::from_urdf(&repo_file("examples/ur5.urdf"), None, None)?;
    let puma = Robot::puma600(true);
    let efforts: Vec<f64> = ur5.limits().iter().filter_map(|l| l.effort).collect();

    // 1. the UR5 example, its URDF efforts scaled until one binds
    if only.is_none() {
        let mut spec = TaskSpec::from_toml_file(&repo_file("examples/ur5.toml"))?;
        spec.robot = None;
        spec.limits.torque = None;
        println!("UR5 example (examples/ur5.toml, efforts of examples/ur5.urdf scaled by s):");
        let mut factor = f64::NAN;
        let o = run(spec, &ur5, "UR5", true, |peak, grav| {
            let f = (0..peak.len())
                .map(|j| peak[j] / efforts[j])
                .fold(0.0, f64::max);
            factor = f;
            let s = 0.8 * f;
            let lim: Vec<f64> = efforts.iter().map(|e| e * s).collect();
            let bind: Vec<String> = (0..peak.len())
                .filter(|&j| lim[j] < peak[j])
                .map(|j| format!("{}", j + 1))
                .collect();
            let below: Vec<String> = (0..peak.len())
                .filter(|&j| lim[j] <= grav[j])
                .map(|j| format!("{}", j + 1))
                .collect();
            let mut d = format!(
                "s = 0.8 × {f:.4} = {s:.4}; binding joints {}",
                bind.join(" ")
            );
            if !below.is_empty() {
                d += &format!("; below the gravity peak: joints {}", below.join(" "));
            }
            Some((lim, d))
        });
        println!("{}", o.line("ur5"));
        for n in &o.notes {
            println!("       {n}");
        }
        println!("  (first binding factor {factor:.4})\n");
    }

    // 2. the random suite
    println!("Random tasks (seed {seed}; task i from SplitMix64(seed + i)); times in s:");
    let mut outs = Vec::new();
    let range: Vec<usize> = match only {
        Some(i) => vec![i],
        None => (0..n).collect(),
    };
    let t_all = Instant::now();
    let mut redrawn = 0;
    for i in range {
        let mut rng = Rng(seed.wrapping_add(i as u64));
        // a draw on which no joint can be made to bind is drawn again from the same generator
        let mut redraws = 0;
        let o = loop {
            let (spec, name, model_torque) = random_spec(i, &mut rng, &ur5);
            let robot = if name == "PUMA" { &puma } else { &ur5 };
            let o = run(spec, robot, name, only.is_some(), |p, g| {
                random_limits(&mut rng, &model_torque, p, g)
            });
            if o.binding != NONE_BINDABLE || redraws == MAX_REDRAWS {
                break o;
            }
            redraws += 1;
        };
        redrawn += redraws;
        println!("{}", o.line(&i.to_string()));
        if redraws > 0 {
            println!("       (drawn again {redraws}×: no joint could be made to bind)");
        }
        let noteworthy = |n: &String| {
            only.is_some()
                || n.contains("failed")
                || n.starts_with("violation")
                || n.starts_with("uniform")
        };
        for note in o.notes.iter().filter(|n| noteworthy(n)) {
            println!("       {note}");
        }
        if o.wall > 60.0 {
            println!("       (took more than 60 s)");
        }
        outs.push((i, o));
    }
    let total = t_all.elapsed().as_secs_f64();

    // summary
    let count = |f: &dyn Fn(&Outcome) -> bool| outs.iter().filter(|(_, o)| f(o)).count();
    println!(
        "\nSummary over {} random tasks ({:.0} s in all; {redrawn} draws redrawn because no joint \
         could be made to bind):",
        outs.len(),
        total
    );
    println!(
        "  torque-aware plan: {} verified, {} unverified, {} Infeasible, {} other errors; \
         {} kinematic plans failed; {} with no bindable joint after {MAX_REDRAWS} redraws",
        count(&|o| matches!(o.planned, Some((_, true)))),
        count(&|o| matches!(o.planned, Some((_, false)))),
        count(&|o| matches!(o.error, Some(("Infeasible", _)))),
        count(&|o| matches!(o.error, Some(("error", _)))),
        count(&|o| o.kinematic.is_none()),
        count(&|o| o.binding == NONE_BINDABLE),
    );
    println!(
        "  uniform slow-down: {} verified, {} unverified, {} failed",
        count(&|o| matches!(o.uniform, Some((_, _, true)))),
        count(&|o| matches!(o.uniform, Some((_, _, false)))),
        count(&|o| o.kinematic.is_some() && o.binding != NONE_BINDABLE && o.uniform.is_none()),
    );
    let mut designs: Vec<(String, usize)> = Vec::new();
    for (_, o) in &outs {
        if o.planned.is_some() {
            match designs.iter_mut().find(|(d, _)| *d == o.design) {
                Some((_, c)) => *c += 1,
                None => designs.push((o.design.clone(), 1)),
            }
        }
    }
    for (d, c) in &designs {
        println!("  design {d}: {c}");
    }
    let (lps, work) = outs
        .iter()
        .filter_map(|(_, o)| o.lps)
        .fold((0, 0.0), |(l, w), (lo, wo)| (l + lo, w + wo));
    println!("  torque-aware design: {lps} LPs, LP work {work:.3e} in all");
    for model in ["PUMA", "UR5", "all"] {
        let sel: Vec<&Outcome> = outs
            .iter()
            .map(|(_, o)| o)
            .filter(|o| model == "all" || o.model == model)
            .collect();
        let mut ratio: Vec<f64> = sel
            .iter()
            .filter_map(|o| match (o.planned, o.uniform) {
                (Some((p, true)), Some((u, _, true))) => Some(p / u),
                _ => None,
            })
            .collect();
        let mut wall: Vec<f64> = sel
            .iter()
            .filter(|o| o.planned.is_some() || matches!(o.error, Some(("Infeasible" | "error", _))))
            .map(|o| o.wall)
            .collect();
        println!("  {model}:");
        stats(
            "plan / uniform slow-down (both verified; < 1 is faster)",
            &mut ratio,
            "",
        );
        stats("planning wall time of plan()", &mut wall, " s");
    }
    let failures: Vec<String> = outs
        .iter()
        .filter(|(_, o)| o.error.is_some() || matches!(o.planned, Some((_, false))))
        .map(|(i, o)| {
            format!(
                "    task {i} ({}): {}",
                o.model,
                o.error
                    .as_ref()
                    .map_or("unverified".to_string(), |(k, m)| format!("{k}: {m}"))
            )
        })
        .collect();
    if !failures.is_empty() {
        println!("  failures:");
        for f in failures {
            println!("{f}");
        }
    }
    Ok(())
}
