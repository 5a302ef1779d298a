//! `Robot`: built-in models, URDF, dynamics and kinematics (radians, SI).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use ocqs_core::Robot;
use pyo3::prelude::*;

#[pyclass(name = "Robot", module = "ocqs._ocqs", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    pub inner: Robot,
}

#[pymethods]
impl PyRobot {
    #[staticmethod]
    fn puma600(loaded: bool) -> Self {
        PyRobot {
            inner: Robot::puma600(loaded),
        }
    }
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }
    #[getter]
    fn n_joints(&self) -> usize {
        self.inner.n_joints()
    }
    /// Batched inverse dynamics: rows of q, qd, qdd (k, N) -> tau (k, N).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: Vec<Vec<f64>>,
        qd: Vec<Vec<f64>>,
        qdd: Vec<Vec<f64>>,
    ) -> Bound<'py, PyArray2<f64>> {
        let n = self.inner.n_joints();
        let k = q.len();
        let out: Vec<f64> = py.detach(|| {
            (0..k)
                .flat_map(|r| self.inner.inverse_dynamics(&q[r], &qd[r], &qdd[r]))
                .collect()
        });
        Array2::from_shape_vec((k, n), out)
            .expect("k × N torques")
            .into_pyarray(py)
    }
    /// 4×4 end-effector pose.
    fn fk<'py>(&self, py: Python<'py>, q: Vec<f64>) -> Bound<'py, PyArray2<f64>> {
        let m = self.inner.fk(&q);
        let rows: Vec<f64> = (0..4)
            .flat_map(|r| (0..4).map(move |c| m[(r, c)]))
            .collect();
        Array2::from_shape_vec((4, 4), rows)
            .expect("4×4")
            .into_pyarray(py)
    }
}
