//! `Trajectory`: evaluation, pieces, JSON.

use crate::convert::{matrix, IntoPy};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use ocqs_core::trajectory::Piecewise;
use ocqs_core::{AngleUnit, Trajectory};
use pyo3::prelude::*;

#[pyclass(name = "Trajectory", module = "ocqs._ocqs", frozen)]
#[derive(Clone)]
pub struct PyTrajectory {
    pub inner: Trajectory,
}

#[pymethods]
impl PyTrajectory {
    /// Build from per-joint pieces: `pieces[j] = (breaks (k+1,), coeffs (k, 4) ascending powers)`.
    #[staticmethod]
    #[pyo3(signature = (pieces, angle_unit="rad", via_times=None))]
    fn from_pieces(
        py: Python<'_>,
        pieces: Vec<(Vec<f64>, Vec<[f64; 4]>)>,
        angle_unit: &str,
        via_times: Option<Vec<Vec<f64>>>,
    ) -> PyResult<Self> {
        let unit = AngleUnit::parse(angle_unit).py_err(py)?;
        let joints = pieces
            .into_iter()
            .enumerate()
            .map(|(j, (b, c))| {
                Piecewise::new(b, c).map_err(|e| match e {
                    ocqs_core::Error::Task { mut at, message } => {
                        at.joint = Some(j);
                        ocqs_core::Error::Task { at, message }
                    }
                    other => other,
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .py_err(py)?;
        Ok(PyTrajectory {
            inner: Trajectory::new(joints, via_times.unwrap_or_default(), unit).py_err(py)?,
        })
    }

    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        Ok(PyTrajectory {
            inner: Trajectory::from_json(text).py_err(py)?,
        })
    }

    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    #[getter]
    fn n_joints(&self) -> usize {
        self.inner.n_joints()
    }
    #[getter]
    fn angle_unit(&self) -> &'static str {
        self.inner.angle_unit().as_str()
    }
    /// The control cycle (s) the plan was made for, or None.
    #[getter]
    fn cycle(&self) -> Option<f64> {
        self.inner.cycle()
    }

    /// (n, N) times each joint passes each via point; (0, N) when unknown.
    #[getter]
    fn via_times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let vt = self.inner.via_times();
        let n = self.inner.n_joints();
        matrix(py, vt.len(), n, vt.iter().flatten().copied().collect())
    }

    /// Values of the `order`-th derivative at the times `t` (k,) -> (k, N).
    fn eval<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        order: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ts = t.as_array();
        let owned;
        let slice = match ts.as_slice() {
            Some(s) => s,
            None => {
                owned = ts.to_vec();
                &owned[..]
            }
        };
        let k = slice.len();
        let out = py
            .detach(|| self.inner.eval_many(slice, order))
            .py_err(py)?;
        matrix(py, k, self.inner.n_joints(), out)
    }

    /// The control-cycle grid, end included (a TaskError on `rate` without a cycle).
    fn cycle_times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(py, self.inner.cycle_times().py_err(py)?))
    }

    /// Sample times at `rate` Hz, end included.
    fn sample_times<'py>(&self, py: Python<'py>, rate: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(
            py,
            self.inner.sample_times(rate).py_err(py)?,
        ))
    }

    /// Per joint `(breaks, coeffs)` with coeffs (k, 4) in ascending powers of local time.
    fn pieces<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Vec<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)>> {
        self.inner
            .joints()
            .iter()
            .map(|p| {
                let c: Vec<f64> = p.coeffs().iter().flatten().copied().collect();
                Ok((
                    PyArray1::from_vec(py, p.breaks().to_vec()),
                    matrix(py, p.n_pieces(), 4, c)?,
                ))
            })
            .collect()
    }

    fn to_unit(&self, py: Python<'_>, unit: &str) -> PyResult<Self> {
        let u = AngleUnit::parse(unit).py_err(py)?;
        Ok(PyTrajectory {
            inner: self.inner.to_unit(u),
        })
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}
