//! `Task`: built from what the Python layer collected, validated by the engine.

use crate::convert::IntoPy;
use crate::robot::PyRobot;
use ocqs_core::task::{BoundarySpec, LimitsSpec};
use ocqs_core::{Error, Location, Task, TaskSpec, Timing};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

#[pyclass(name = "Task", module = "ocqs._ocqs", frozen)]
pub struct PyTask {
    pub inner: Task,
}

#[pymethods]
impl PyTask {
    #[new]
    /// `velocity`, `acceleration`, `jerk`: magnitudes per joint, or empty when the matching
    /// `*_range` (`[lower, upper]` per joint) is given. `timing_json`: the `[timing]` table as
    /// JSON (validated by the engine's schema).
    #[pyo3(signature = (via_points, velocity, acceleration, jerk, position=None, torque=None,
        robot=None, intervals=None, start_velocity=None, end_velocity=None,
        start_acceleration=None, end_acceleration=None, angle_unit="rad".to_string(),
        velocity_range=None, acceleration_range=None, jerk_range=None, timing_json=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        via_points: Vec<Vec<f64>>,
        velocity: Vec<f64>,
        acceleration: Vec<f64>,
        jerk: Vec<f64>,
        position: Option<Vec<[f64; 2]>>,
        torque: Option<Vec<f64>>,
        robot: Option<PyRef<'_, PyRobot>>,
        intervals: Option<Vec<f64>>,
        start_velocity: Option<Vec<f64>>,
        end_velocity: Option<Vec<f64>>,
        start_acceleration: Option<Vec<f64>>,
        end_acceleration: Option<Vec<f64>>,
        angle_unit: String,
        velocity_range: Option<Vec<[f64; 2]>>,
        acceleration_range: Option<Vec<[f64; 2]>>,
        jerk_range: Option<Vec<[f64; 2]>>,
        timing_json: Option<String>,
    ) -> PyResult<Self> {
        let timing: Timing = match timing_json {
            Some(text) => serde_json::from_str(&text)
                .map_err(|e| Error::task(Location::field("timing"), e.to_string()))
                .py_err(py)?,
            None => Timing::default(),
        };
        let spec = TaskSpec {
            angle_unit,
            via_points,
            intervals,
            limits: LimitsSpec {
                velocity,
                acceleration,
                jerk,
                position,
                torque,
                velocity_range,
                acceleration_range,
                jerk_range,
            },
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

    /// What the user gave (their unit), as JSON of the task-file schema.
    fn spec_json(&self) -> String {
        serde_json::to_string(self.inner.spec()).unwrap_or_default()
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
