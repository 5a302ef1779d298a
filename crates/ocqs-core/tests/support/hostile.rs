//! The engine's entry points as hostile input reaches them, and what must hold whatever the
//! input: one definition shared by the stable property harness (`tests/hostile.rs`, run in CI)
//! and the coverage-guided fuzz targets (`fuzz/`, nightly, long runs).
//!
//! Allowed outcomes: a value, or a typed error (`Task`, `Infeasible`, `Memory`). Never a panic,
//! an abort, a hang, or a plan whose reported verification is not the verifier's verdict on the
//! trajectory returned. A strict plan that fails its verification is reported honestly by the
//! verification; it is counted (`PlanOutcome::StrictUnverified`) for the planners' numerics, not
//! treated as a crash here.

#![allow(dead_code)]

use ocqs_core::task::{BoundarySpec, LimitsSpec};
use ocqs_core::{
    plan, verify, Error, Method, PathMode, PlanOptions, Robot, Task, TaskSpec, VerifyOptions,
};

/// Every error an entry point may return on hostile input.
pub fn allowed(e: &Error) -> bool {
    matches!(
        e,
        Error::Task { .. } | Error::Infeasible { .. } | Error::Memory { .. }
    )
}

fn must_be_allowed(what: &str, e: &Error) {
    assert!(allowed(e), "{what}: unexpected error {e:?}");
    let msg = e.to_string();
    assert!(
        !msg.contains("Some(") && !msg.contains("None,"),
        "{what}: Rust debug form in a message: {msg}"
    );
}

/// A task file's text: parsed and validated, or a typed error. A task that loads writes back a
/// task file that loads to the same task.
pub fn toml_task(text: &str) {
    let spec = match TaskSpec::from_toml_str(text) {
        Ok(s) => s,
        Err(e) => return must_be_allowed("task file", &e),
    };
    // a robot named by a relative path would be read from the working directory: not here
    if spec.robot.as_ref().is_some_and(|r| r.urdf.is_some()) {
        return;
    }
    match Task::new(spec) {
        Ok(task) => {
            let again = task.to_toml().expect("a task from a task file writes one");
            let back = TaskSpec::from_toml_str(&again).expect("what to_toml writes parses");
            let back = Task::new(back).expect("what to_toml writes loads");
            assert_eq!(back.spec(), task.spec(), "task file round trip");
        }
        Err(e) => must_be_allowed("task", &e),
    }
}

/// URDF text: a robot, or a typed error naming `urdf`.
pub fn urdf(text: &str) {
    match Robot::from_urdf_str(text, None, None) {
        Ok(r) => assert!(r.n_joints() > 0),
        Err(e) => {
            must_be_allowed("urdf", &e);
            assert_eq!(e.location().field, "urdf");
        }
    }
}

/// A task from raw parts: a task, or a typed error.
pub fn task_from_spec(spec: TaskSpec) -> Option<Task> {
    match Task::new(spec) {
        Ok(t) => Some(t),
        Err(e) => {
            must_be_allowed("Task::new", &e);
            None
        }
    }
}

/// What one plan gave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanOutcome {
    Verified,
    /// A paper or Lin 1983 plan whose verification reports violations (honest: those methods
    /// do not promise every limit).
    Flagged,
    /// A strict plan whose verification reports violations: honest, but a planner defect.
    StrictUnverified,
    TypedError,
}

/// Plan `task` with `method` in `path`: a result whose verification is the verifier's own
/// verdict on the returned trajectory, or a typed error. Panics on anything else.
pub fn plan_checked(task: &Task, method: Method, path: PathMode) -> PlanOutcome {
    match check_plan(task, &PlanOptions::new(method, path)) {
        Ok(checked) => checked.outcome,
        Err(defect) => panic!("{defect}"),
    }
}

/// What [`check_plan`] found of a plan that kept the promises.
#[derive(Debug)]
pub struct Checked {
    pub outcome: PlanOutcome,
    /// The typed error, for `PlanOutcome::TypedError`.
    pub error: Option<Error>,
    /// The plan, when there is one.
    pub result: Option<ocqs_core::PlanResult>,
}

/// The checks of [`plan_checked`] without panicking on a broken promise: `Err` says, in one
/// line, which promise the plan broke (an untyped error, a bad duration, a reported verification
/// that is not the verifier's verdict on the trajectory returned). A panic inside `plan` itself
/// still unwinds (the caller catches it).
pub fn check_plan(task: &Task, opts: &PlanOptions) -> Result<Checked, String> {
    let (method, path) = (opts.method, opts.path);
    let r = match plan(task, opts) {
        Err(e) => {
            if !allowed(&e) {
                return Err(format!("plan: unexpected error {e:?}"));
            }
            let msg = e.to_string();
            if msg.contains("Some(") || msg.contains("None,") {
                return Err(format!("plan: Rust debug form in a message: {msg}"));
            }
            return Ok(Checked {
                outcome: PlanOutcome::TypedError,
                error: Some(e),
                result: None,
            });
        }
        Ok(r) => r,
    };
    if !(r.duration.is_finite() && r.duration > 0.0) {
        return Err(format!("duration {}", r.duration));
    }
    if r.duration != r.trajectory.duration() {
        return Err(format!(
            "duration {} but the trajectory lasts {}",
            r.duration,
            r.trajectory.duration()
        ));
    }
    let again = verify(
        &r.trajectory,
        task,
        &VerifyOptions::new(path).torque_rate(opts.torque_rate),
    )
    .map_err(|e| format!("a returned trajectory does not verify: {e}"))?;
    if again.ok != r.verification.ok {
        return Err(format!(
            "reported verification differs: reported ok = {}, verify says ok = {} ({} \
             violations{})",
            r.verification.ok,
            again.ok,
            again.violations.len(),
            again
                .violations
                .first()
                .map(|v| format!(
                    ", first: {:?} of joint {} at t = {}",
                    v.quantity, v.joint, v.time
                ))
                .unwrap_or_default()
        ));
    }
    // the same verdict in every detail (Debug text: a NaN ratio equals itself)
    if format!("{again:?}") != format!("{:?}", r.verification) {
        return Err(format!(
            "reported verification differs in detail (both ok = {}): {} violations reported, {} \
             re-computed",
            again.ok,
            r.verification.violations.len(),
            again.violations.len()
        ));
    }
    let outcome = match (r.verification.ok, method) {
        (true, _) => PlanOutcome::Verified,
        (false, Method::Strict) => PlanOutcome::StrictUnverified,
        (false, _) => PlanOutcome::Flagged,
    };
    Ok(Checked {
        outcome,
        error: None,
        result: Some(r),
    })
}

/// A stream of numbers in [0, 1) from a seed (SplitMix64).
pub fn stream(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed;
    move || {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The seed of soak task `index`'s stream: a function of (seed, index) only (SplitMix64's
/// finaliser, a bijection: distinct indices give distinct streams).
fn soak_seed(seed: u64, index: usize) -> u64 {
    fn mix(mut z: u64) -> u64 {
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    mix(mix(seed) ^ index as u64)
}

/// Task `index` of the soak seeded `seed` (`examples/soak.rs`; before validation).
pub fn soak_task(seed: u64, index: usize) -> TaskSpec {
    small_task(&mut stream(soak_seed(seed, index)))
}

/// A small task from numbers in [0, 1) (a fuzzer's bytes or a property test's draws): 1–3
/// joints, 2–5 via points, limits log-uniform over 12 orders of magnitude around a base scale
/// that itself spans 12, via points at a scale of their own, optional moving boundaries.
pub fn small_task(u: &mut impl FnMut() -> f64) -> TaskSpec {
    let nj = 1 + (u() * 3.0) as usize;
    let nv = 2 + (u() * 4.0) as usize;
    let decade = |u: &mut dyn FnMut() -> f64, lo: f64, hi: f64| 10f64.powf(lo + (hi - lo) * u());
    let base = decade(u, -6.0, 6.0);
    let reach = decade(u, -6.0, 6.0);
    let via: Vec<Vec<f64>> = (0..nv)
        .map(|_| (0..nj).map(|_| reach * (2.0 * u() - 1.0)).collect())
        .collect();
    let lim = |u: &mut dyn FnMut() -> f64| -> Vec<f64> {
        (0..nj).map(|_| base * decade(u, -6.0, 6.0)).collect()
    };
    let (v, a, j) = (lim(u), lim(u), lim(u));
    let moving = u() < 0.3;
    let bnd = |u: &mut dyn FnMut() -> f64, s: &[f64]| -> Option<Vec<f64>> {
        moving.then(|| s.iter().map(|x| 0.5 * x * (2.0 * u() - 1.0)).collect())
    };
    let boundary = BoundarySpec {
        start_velocity: bnd(u, &v),
        end_velocity: bnd(u, &v),
        start_acceleration: bnd(u, &a),
        end_acceleration: bnd(u, &a),
    };
    TaskSpec {
        angle_unit: if u() < 0.5 { "rad" } else { "deg" }.into(),
        via_points: via,
        limits: LimitsSpec {
            velocity: v,
            acceleration: a,
            jerk: j,
            ..LimitsSpec::default()
        },
        boundary,
        ..TaskSpec::default()
    }
}

/// Every method in every mode it has (Lin 1983 plans a constrained path only).
pub const RUNS: [(Method, PathMode); 5] = [
    (Method::Paper, PathMode::Unconstrained),
    (Method::Paper, PathMode::Constrained),
    (Method::Strict, PathMode::Unconstrained),
    (Method::Strict, PathMode::Constrained),
    (Method::Lin1983, PathMode::Constrained),
];

/// A valid task file to mutate (the paper's case, kinematic limits only).
pub const SEED_TOML: &str = r#"angle_unit = "deg"
via_points = [
  [ 10,  15,  45],
  [ 60,  25, 180],
  [ 75,  30, 200],
  [-50,  10,  50],
]
intervals = [1.0, 2.0, 1.5]

[limits]
velocity     = [100, 95, 100]
acceleration = [ 45, 40,  75]
jerk         = [ 60, 60,  55]
position     = [[-160, 160], [-225, 45], [-45, 225]]

[boundary]
start_velocity = [0, 1, 0]

[robot]
model = "puma600"
"#;

/// A valid two-joint URDF to mutate.
pub const SEED_URDF: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0 0 0.2" rpy="0 0 0"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="fore"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/><origin xyz="0 0 0.4" rpy="1.5708 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="flange" type="fixed"><parent link="fore"/><child link="tool"/><origin xyz="0.3 0 0" rpy="0 0 0"/></joint>
</robot>
"#;

/// `seed` changed by edits drawn from `u`: cut, repeat or delete a span, insert hostile text.
pub fn mutate(seed: &str, u: &mut impl FnMut() -> f64, edits: usize) -> String {
    const INSERTS: [&str; 16] = [
        "<",
        ">",
        "/>",
        "\"",
        "'",
        "=",
        "[",
        "]",
        "nan",
        "inf",
        "-1e308",
        "1e999",
        "\u{0}",
        "<a>",
        "\n[limits]\n",
        "é",
    ];
    let mut s: Vec<char> = seed.chars().collect();
    for _ in 0..edits {
        if s.is_empty() {
            break;
        }
        let at = (u() * s.len() as f64) as usize % s.len();
        let len = 1 + (u() * 12.0) as usize;
        let end = (at + len).min(s.len());
        match (u() * 4.0) as usize {
            0 => s.truncate(at),
            1 => {
                let span: Vec<char> = s[at..end].to_vec();
                let times = 1 + (u() * 3.0) as usize;
                for _ in 0..times {
                    s.splice(at..at, span.iter().copied());
                }
            }
            2 => {
                s.drain(at..end);
            }
            _ => {
                let ins = INSERTS[(u() * INSERTS.len() as f64) as usize % INSERTS.len()];
                s.splice(at..at, ins.chars());
            }
        }
    }
    s.into_iter().collect()
}
