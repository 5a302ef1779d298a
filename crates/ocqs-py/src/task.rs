//! `Task`: built from what the Python layer collected, validated by the engine.

use crate::convert::IntoPy;
use crate::robot::PyRobot;
use ocqs_core::task::{BoundarySpec, LimitsSpec};
use ocqs_core::{Error, LimitEntry, Location, Task, TaskSpec, Timing};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pythonize::{depythonize, pythonize};
use std::path::Path;

#[pyclass(name = "Task", module = "ocqs._ocqs", frozen)]
pub struct PyTask {
    pub inner: Task,
}

#[pymethods]
impl PyTask {
    #[new]
    /// `velocity`, `acceleration`, `jerk`: per joint a magnitude or a `[lower, upper]` range
    /// (a list may mix both: the engine reads it, `LimitsSpec::from_entries`).
    /// `timing`: the `[timing]` table as a dict of plain values, read through serde (the
    /// engine's schema, `Timing`).
    #[pyo3(signature = (via_points, velocity, acceleration, jerk, position=None, torque=None,
        robot=None, intervals=None, start_velocity=None, end_velocity=None,
        start_acceleration=None, end_acceleration=None, angle_unit="rad".to_string(),
        timing=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        via_points: Vec<Vec<f64>>,
        velocity: &Bound<'_, PyAny>,
        acceleration: &Bound<'_, PyAny>,
        jerk: &Bound<'_, PyAny>,
        position: Option<Vec<[f64; 2]>>,
        torque: Option<Vec<f64>>,
        robot: Option<PyRef<'_, PyRobot>>,
        intervals: Option<Vec<f64>>,
        start_velocity: Option<Vec<f64>>,
        end_velocity: Option<Vec<f64>>,
        start_acceleration: Option<Vec<f64>>,
        end_acceleration: Option<Vec<f64>>,
        angle_unit: String,
        timing: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let timing: Timing = match timing {
            Some(table) => depythonize(table)
                .map_err(|e| Error::task(Location::field("timing"), e.to_string()))
                .py_err(py)?,
            None => Timing::default(),
        };
        let limits = LimitsSpec::from_entries(
            limit_entries(py, "velocity", velocity)?,
            limit_entries(py, "acceleration", acceleration)?,
            limit_entries(py, "jerk", jerk)?,
            position,
            torque,
        );
        let spec = TaskSpec {
            angle_unit,
            via_points,
            intervals,
            limits,
            boundary: BoundarySpec {
                start_velocity,
                end_velocity,
                start_acceleration,
                end_acceleration,
            },
            robot: None,
            timing,
        };
        let robot = robot.map(|r| r.inner.clone());
        Ok(PyTask {
            inner: Task::with_robot(spec, robot).py_err(py)?,
        })
    }

    /// The validated task as the user gave it (their unit), as a TOML string.
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        self.inner.to_toml().py_err(py)
    }

    /// What the user gave (their unit) in the task-file schema, through serde (pythonize):
    /// dicts, lists and numbers, as a task file has them.
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize(py, self.inner.spec())?)
    }

    /// The limits as the engine read them, in the user's unit: `velocity`, `acceleration`,
    /// `jerk` each the magnitudes, or every joint's `[lower, upper]` when any was given as a
    /// range; `position`, `torque` as given (or `None`).
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let l = &self.inner.spec().limits;
        let d = PyDict::new(py);
        for (name, magnitudes, ranges) in [
            ("velocity", &l.velocity, &l.velocity_range),
            ("acceleration", &l.acceleration, &l.acceleration_range),
            ("jerk", &l.jerk, &l.jerk_range),
        ] {
            match ranges {
                Some(r) => d.set_item(name, r.clone())?,
                None => d.set_item(name, magnitudes.clone())?,
            }
        }
        d.set_item("position", l.position.clone())?;
        d.set_item("torque", l.torque.clone())?;
        Ok(d)
    }

    /// The boundary conditions by name, in the user's unit: as given, the engine's zeros where
    /// not given (`BoundarySpec::values`).
    fn boundary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in self.inner.spec().boundary.values(self.inner.n_joints()) {
            d.set_item(name, v)?;
        }
        Ok(d)
    }

    #[getter]
    fn robot(&self) -> Option<PyRobot> {
        self.inner.robot().map(|r| PyRobot { inner: r.clone() })
    }
}

/// One velocity, acceleration or jerk list (plain Python numbers: the package converted numpy
/// values), an entry per joint read through serde as a [`LimitEntry`]; an entry that is neither
/// a number nor a `[lower, upper]` pair is an error naming `field` and the joint.
fn limit_entries(
    py: Python<'_>,
    field: &str,
    value: &Bound<'_, PyAny>,
) -> PyResult<Vec<LimitEntry>> {
    let Ok(items) = value.extract::<Vec<Bound<'_, PyAny>>>() else {
        return Err(Error::task(
            Location::field(field),
            format!(
                "must be a list, one limit per joint, got {}",
                describe(value)
            ),
        ))
        .py_err(py);
    };
    items
        .iter()
        .enumerate()
        .map(|(j, item)| {
            depythonize::<LimitEntry>(item)
                .map_err(|_| {
                    Error::task(
                        Location::field(field).joint(j),
                        format!(
                            "must be a magnitude or a [lower, upper] range, got {}",
                            describe(item)
                        ),
                    )
                })
                .py_err(py)
        })
        .collect()
}

/// A short `repr` of a Python value for a message.
fn describe(value: &Bound<'_, PyAny>) -> String {
    let text = value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    if text.chars().count() > 80 {
        format!("{}…", text.chars().take(80).collect::<String>())
    } else {
        text
    }
}

/// Read a task file: returns the validated task.
#[pyfunction]
pub fn task_from_toml(py: Python<'_>, path: &str) -> PyResult<PyTask> {
    let task = py
        .detach(|| Task::from_toml_file(Path::new(path)))
        .py_err(py)?;
    Ok(PyTask { inner: task })
}

/// A built-in example task (`"puma600"`: the paper's Tables 1–2 case).
#[pyfunction]
pub fn example_task(py: Python<'_>, name: &str) -> PyResult<PyTask> {
    let spec = match name {
        "puma600" => ocqs_core::examples::puma600_spec(),
        other => {
            return Err(crate::convert::to_pyerr(
                py,
                ocqs_core::Error::task(
                    ocqs_core::Location::field("name"),
                    format!("unknown example {other:?}"),
                ),
            ))
        }
    };
    Ok(PyTask {
        inner: Task::new(spec).py_err(py)?,
    })
}
