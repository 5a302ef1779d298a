//! `plan`, `plan_many`, `verify`, `lower_bound`: options in, engine results out as plain Python
//! objects through their serde impls (pythonize). Names, defaults and checks are the engine's
//! ([`OptionValues::resolve`], [`VerifyOptions::from_names`]).

use crate::convert::{to_pyerr, IntoPy};
use crate::task::PyTask;
use crate::trajectory::PyTrajectory;
use ocqs_core::plan::PlanResult;
use ocqs_core::verify::{Verification, VerifyOptions};
use ocqs_core::OptionValues;
use ocqs_core::{LowerBound, Task, Timing};
use pyo3::prelude::*;
use pythonize::pythonize;

/// A verification as a dict of its serde fields, plus `text`, its `Display` table.
fn verification_dict<'py>(py: Python<'py>, v: &Verification) -> PyResult<Bound<'py, PyAny>> {
    let d = pythonize(py, v)?;
    d.set_item("text", v.to_string())?;
    Ok(d)
}

/// A plan result as a dict of its serde fields, but `trajectory` the engine object itself (the
/// Python `Trajectory` wraps it) and `verification` with its `text`.
fn result_dict<'py>(py: Python<'py>, r: PlanResult) -> PyResult<Bound<'py, PyAny>> {
    let d = pythonize(py, &r)?;
    d.set_item("verification", verification_dict(py, &r.verification)?)?;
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

/// The options as given (angles in the task's unit, `None` for a default): the engine resolves them.
#[allow(clippy::too_many_arguments)]
fn values(
    method: Option<&str>,
    path: Option<&str>,
    theta_div: Option<f64>,
    tol: Option<f64>,
    quad_divisions: Option<i128>,
    search: Option<bool>,
    corridor: Option<Vec<Vec<[f64; 2]>>>,
    torque_rate: Option<f64>,
    timing: Timing,
    time_limit: Option<f64>,
) -> OptionValues {
    OptionValues {
        method: method.map(str::to_owned),
        path: path.map(str::to_owned),
        theta_div,
        tol,
        quad_divisions,
        search,
        corridor,
        torque_rate,
        timing,
        time_limit,
    }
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

/// Plan one task; angles in options are in the task's unit (the engine converts them).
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
    quad_divisions: Option<i128>,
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
) -> PyResult<Bound<'py, PyAny>> {
    let values = values(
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
    );
    let t: &Task = &task.inner;
    let opts = values.resolve(t.angle_unit()).py_err(py)?;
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
    quad_divisions: Option<i128>,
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
    let values = values(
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
    );
    let owned: Vec<Task> = tasks.iter().map(|t| t.inner.clone()).collect();
    let opts = values.resolve_for(&owned).py_err(py)?;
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

/// Verify a trajectory against a task; `None` takes the engine's default.
#[pyfunction]
#[pyo3(signature = (trajectory, task, path=None, torque_rate=None, rtol=None))]
pub fn verify<'py>(
    py: Python<'py>,
    trajectory: PyRef<'py, PyTrajectory>,
    task: PyRef<'py, PyTask>,
    path: Option<&str>,
    torque_rate: Option<f64>,
    rtol: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let opts = VerifyOptions::from_names(path, torque_rate, rtol).py_err(py)?;
    let (tr, t) = (&trajectory.inner, &task.inner);
    let v = crate::interruptible::run(py, || ocqs_core::verify(tr, t, &opts))?;
    verification_dict(py, &v)
}

/// Floors on the total time of a task, as a dict of [`LowerBound`]'s serde fields.
#[pyfunction]
pub fn lower_bound<'py>(py: Python<'py>, task: PyRef<'py, PyTask>) -> PyResult<Bound<'py, PyAny>> {
    let t = &task.inner;
    let b: LowerBound = crate::interruptible::run(py, || Ok(ocqs_core::lower_bound(t)))?;
    Ok(pythonize(py, &b)?)
}
