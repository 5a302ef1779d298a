//! `plan`, `plan_many`, `verify`, `lower_bound`: engine results to plain Python objects.

use crate::convert::{to_pyerr, IntoPy};
use crate::task::PyTask;
use crate::trajectory::PyTrajectory;
use ocqs_core::plan::{Method, PathMode, PlanOptions, PlanResult};
use ocqs_core::verify::{Verification, VerifyOptions};
use ocqs_core::{LowerBound, Task, Timing};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn verification_dict<'py>(py: Python<'py>, v: &Verification) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("ok", v.ok)?;
    let viol = PyList::empty(py);
    for x in &v.violations {
        viol.append((
            x.joint,
            x.quantity.as_str(),
            x.time,
            x.value,
            x.limit,
            x.via_point,
        ))?;
    }
    d.set_item("violations", viol)?;
    let ratios = PyDict::new(py);
    for (q, r) in &v.max_ratio {
        ratios.set_item(q.as_str(), *r)?;
    }
    d.set_item("max_ratio", ratios)?;
    d.set_item("passages", v.passages.clone())?;
    let binding = PyList::empty(py);
    for b in &v.binding {
        binding.append((b.segment, b.joint, b.quantity.as_str(), b.ratio))?;
    }
    d.set_item("binding", binding)?;
    d.set_item("text", v.to_string())?;
    Ok(d)
}

fn bounds_dict<'py>(py: Python<'py>, b: &LowerBound) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("velocity_acceleration", b.velocity_acceleration)?;
    d.set_item("jerk", b.jerk)?;
    d.set_item(
        "per_joint_velocity_acceleration",
        b.per_joint_velocity_acceleration.clone(),
    )?;
    d.set_item("per_joint_jerk", b.per_joint_jerk.clone())?;
    d.set_item("constrained", b.constrained)?;
    d.set_item("constrained_cuts", b.constrained_cuts.clone())?;
    Ok(d)
}

fn result_dict<'py>(py: Python<'py>, r: PlanResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("method", r.method.as_str())?;
    d.set_item("path", r.path.as_str())?;
    d.set_item("duration", r.duration)?;
    let table = PyList::empty(py);
    for row in &r.table {
        let t = PyDict::new(py);
        t.set_item("joint", row.joint)?;
        t.set_item("assumed_time", row.assumed_time)?;
        t.set_item("initial_time", row.initial_time)?;
        t.set_item("search_phases", row.search_phases)?;
        t.set_item("searched_paths", row.searched_paths)?;
        t.set_item("minimized_time", row.minimized_time)?;
        t.set_item("compensated_time", row.compensated_time)?;
        t.set_item("vanished_intervals", row.vanished_intervals)?;
        table.append(t)?;
    }
    d.set_item("table", table)?;
    d.set_item("stages", r.stages.clone())?;
    let hist = PyList::empty(py);
    for s in &r.search_history {
        hist.append((
            s.joint,
            s.phase,
            s.theta_add,
            s.candidate_time,
            s.accepted_time,
            s.exchanged,
        ))?;
    }
    d.set_item("search_history", hist)?;
    d.set_item("verification", verification_dict(py, &r.verification)?)?;
    d.set_item("bounds", bounds_dict(py, &r.bounds)?)?;
    d.set_item("notes", r.notes.clone())?;
    d.set_item(
        "trajectory",
        Py::new(
            py,
            PyTrajectory {
                inner: r.trajectory,
            },
        )?,
    )?;
    Ok(d)
}

#[allow(clippy::too_many_arguments)]
fn options(
    py: Python<'_>,
    method: Option<&str>,
    path: Option<&str>,
    theta_div: Option<f64>,
    tol: Option<f64>,
    quad_divisions: Option<usize>,
    search: Option<bool>,
    corridor: Option<Vec<Vec<[f64; 2]>>>,
    torque_rate: Option<f64>,
    timing: Timing,
    time_limit: Option<f64>,
) -> PyResult<PlanOptions> {
    let d = PlanOptions::default();
    Ok(PlanOptions::new(
        method.map_or(Ok(d.method), Method::parse).py_err(py)?,
        path.map_or(Ok(d.path), PathMode::parse).py_err(py)?,
    )
    .theta_div(theta_div.unwrap_or(d.theta_div))
    .tol(tol.unwrap_or(d.tol))
    .quad_divisions(quad_divisions.unwrap_or(d.quad_divisions))
    .search(search.unwrap_or(d.search))
    .corridor(corridor)
    .torque_rate(torque_rate.unwrap_or(d.torque_rate))
    .timing(timing)
    .time_limit(time_limit))
}

/// The timing options as the engine's [`Timing`] (validated there).
#[allow(clippy::too_many_arguments)]
fn timing(
    duration: Option<f64>,
    min_duration: Option<f64>,
    via_times: Option<Vec<f64>>,
    cycle: Option<f64>,
    velocity_scaling: Option<f64>,
    acceleration_scaling: Option<f64>,
    jerk_scaling: Option<f64>,
) -> Timing {
    Timing::default()
        .duration(duration)
        .min_duration(min_duration)
        .via_times(via_times)
        .cycle(cycle)
        .velocity_scaling(velocity_scaling)
        .acceleration_scaling(acceleration_scaling)
        .jerk_scaling(jerk_scaling)
}

/// Plan one task; angles in options are radians.
#[pyfunction]
#[pyo3(signature = (task, method=None, path=None, theta_div=None, tol=None,
    quad_divisions=None, search=None, corridor=None, torque_rate=None, duration=None,
    min_duration=None, via_times=None, cycle=None, velocity_scaling=None,
    acceleration_scaling=None, jerk_scaling=None, time_limit=None))]
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    task: PyRef<'py, PyTask>,
    method: Option<&str>,
    path: Option<&str>,
    theta_div: Option<f64>,
    tol: Option<f64>,
    quad_divisions: Option<usize>,
    search: Option<bool>,
    corridor: Option<Vec<Vec<[f64; 2]>>>,
    torque_rate: Option<f64>,
    duration: Option<f64>,
    min_duration: Option<f64>,
    via_times: Option<Vec<f64>>,
    cycle: Option<f64>,
    velocity_scaling: Option<f64>,
    acceleration_scaling: Option<f64>,
    jerk_scaling: Option<f64>,
    time_limit: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options(
        py,
        method,
        path,
        theta_div,
        tol,
        quad_divisions,
        search,
        corridor,
        torque_rate,
        timing(
            duration,
            min_duration,
            via_times,
            cycle,
            velocity_scaling,
            acceleration_scaling,
            jerk_scaling,
        ),
        time_limit,
    )?;
    let t: &Task = &task.inner;
    let r = crate::interruptible::run(py, || ocqs_core::plan(t, &opts))?;
    result_dict(py, r)
}

/// Plan many tasks in parallel; each entry is a result dict or the exception it raised.
#[pyfunction]
#[pyo3(signature = (tasks, method=None, path=None, theta_div=None, tol=None,
    quad_divisions=None, search=None, corridor=None, torque_rate=None, duration=None,
    min_duration=None, via_times=None, cycle=None, velocity_scaling=None,
    acceleration_scaling=None, jerk_scaling=None, time_limit=None))]
#[allow(clippy::too_many_arguments)]
pub fn plan_many<'py>(
    py: Python<'py>,
    tasks: Vec<PyRef<'py, PyTask>>,
    method: Option<&str>,
    path: Option<&str>,
    theta_div: Option<f64>,
    tol: Option<f64>,
    quad_divisions: Option<usize>,
    search: Option<bool>,
    corridor: Option<Vec<Vec<[f64; 2]>>>,
    torque_rate: Option<f64>,
    duration: Option<f64>,
    min_duration: Option<f64>,
    via_times: Option<Vec<f64>>,
    cycle: Option<f64>,
    velocity_scaling: Option<f64>,
    acceleration_scaling: Option<f64>,
    jerk_scaling: Option<f64>,
    time_limit: Option<f64>,
) -> PyResult<Vec<Py<PyAny>>> {
    let opts = options(
        py,
        method,
        path,
        theta_div,
        tol,
        quad_divisions,
        search,
        corridor,
        torque_rate,
        timing(
            duration,
            min_duration,
            via_times,
            cycle,
            velocity_scaling,
            acceleration_scaling,
            jerk_scaling,
        ),
        time_limit,
    )?;
    let owned: Vec<Task> = tasks.iter().map(|t| t.inner.clone()).collect();
    let results = crate::interruptible::run(py, || Ok(ocqs_core::plan_many(&owned, &opts)))?;
    // a stop request mid-batch: the batch is interrupted, not a list of interrupted tasks
    if results
        .iter()
        .any(|r| matches!(r, Err(ocqs_core::Error::Interrupted)))
    {
        return Err(to_pyerr(py, ocqs_core::Error::Interrupted));
    }
    results
        .into_iter()
        .map(|r| match r {
            Ok(r) => Ok(result_dict(py, r)?.into_any().unbind()),
            Err(e) => Ok(to_pyerr(py, e).into_value(py).into_any()),
        })
        .collect()
}

/// Verify a trajectory against a task.
#[pyfunction]
#[pyo3(signature = (trajectory, task, path="unconstrained", torque_rate=1000.0, rtol=None))]
pub fn verify<'py>(
    py: Python<'py>,
    trajectory: PyRef<'py, PyTrajectory>,
    task: PyRef<'py, PyTask>,
    path: &str,
    torque_rate: f64,
    rtol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let mode = PathMode::parse(path).py_err(py)?;
    let mut opts = VerifyOptions::new(mode).torque_rate(torque_rate);
    if let Some(r) = rtol {
        opts = opts.rtol(r);
    }
    let (tr, t) = (&trajectory.inner, &task.inner);
    let v = crate::interruptible::run(py, || ocqs_core::verify(tr, t, &opts))?;
    verification_dict(py, &v)
}

/// Floors on the total time of a task.
#[pyfunction]
pub fn lower_bound<'py>(py: Python<'py>, task: PyRef<'py, PyTask>) -> PyResult<Bound<'py, PyDict>> {
    let t = &task.inner;
    let b = crate::interruptible::run(py, || Ok(ocqs_core::lower_bound(t)))?;
    bounds_dict(py, &b)
}
