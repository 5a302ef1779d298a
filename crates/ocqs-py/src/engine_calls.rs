//! Bindings of engine functions the Python layer calls directly (issue #16): the best floor of a
//! path mode and the gap to it (`LowerBound::floor`/`gap`, on the bound read back through serde),
//! and the IK branch following of `Task.from_poses` (`Robot::ik_sequence`). Conversion only.

use crate::convert::{matrix, IntoPy};
use crate::robot::PyRobot;
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray3};
use ocqs_core::dynamics::Configuration;
use ocqs_core::nalgebra::Matrix4;
use ocqs_core::{Error, Location, LowerBound, PathMode};
use pyo3::prelude::*;
use pythonize::depythonize;

/// A bound handed back from Python (the serde fields of `ocqs.lower_bound`'s dict) as the
/// engine's [`LowerBound`].
fn bound(b: &Bound<'_, PyAny>) -> PyResult<LowerBound> {
    Ok(depythonize(b)?)
}

/// `LowerBound::floor` of `bound` for `path`.
#[pyfunction]
pub fn lower_bound_floor(py: Python<'_>, bound: &Bound<'_, PyAny>, path: &str) -> PyResult<f64> {
    let path = PathMode::parse(path).py_err(py)?;
    Ok(self::bound(bound)?.floor(path))
}

/// `LowerBound::gap` of `duration` for `path`, percent.
#[pyfunction]
pub fn lower_bound_gap(
    py: Python<'_>,
    bound: &Bound<'_, PyAny>,
    duration: f64,
    path: &str,
) -> PyResult<f64> {
    let path = PathMode::parse(path).py_err(py)?;
    Ok(self::bound(bound)?.gap(duration, path))
}

/// `Robot::ik_sequence`: (n, 4, 4) poses to (n, N) via points (radians).
#[pyfunction]
#[pyo3(signature = (robot, poses, configuration=None, reference=None))]
pub fn ik_sequence<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    poses: PyReadonlyArray3<'py, f64>,
    configuration: Option<(i8, i8, i8)>,
    reference: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = poses.as_array();
    if a.shape()[1..] != [4, 4] {
        return Err(Error::task(
            Location::field("poses"),
            format!("expected shape (n, 4, 4), got {:?}", a.shape()),
        ))
        .py_err(py);
    }
    let h: Vec<Matrix4<f64>> = (0..a.shape()[0])
        .map(|i| Matrix4::from_fn(|r, c| a[[i, r, c]]))
        .collect();
    let conf = configuration.map(|(arm, elbow, wrist)| Configuration { arm, elbow, wrist });
    let reference: Option<Vec<f64>> = reference.map(|r| r.as_array().to_vec());
    let r = &robot.inner;
    let rows = py
        .detach(|| r.ik_sequence(&h, conf, reference.as_deref()))
        .py_err(py)?;
    let n = r.n_joints();
    matrix(py, rows.len(), n, rows.into_iter().flatten().collect())
}
