//! `Robot`: built-in models, DH tables, URDF; dynamics and kinematics (radians, SI).

use crate::convert::{matrix, IntoPy};
use crate::trajectory::PyTrajectory;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use ocqs_core::dynamics::{DhRow, JointType};
use ocqs_core::Robot;
use pyo3::prelude::*;
use std::path::Path;

#[pyclass(name = "Robot", module = "ocqs._ocqs", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    pub inner: Robot,
}

fn flat(a: &PyReadonlyArray2<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

fn pose(p: &PyReadonlyArray2<'_, f64>) -> Option<ocqs_core::nalgebra::Matrix4<f64>> {
    let a = p.as_array();
    (a.shape() == [4, 4]).then(|| ocqs_core::nalgebra::Matrix4::from_fn(|r, c| a[[r, c]]))
}

#[pymethods]
impl PyRobot {
    #[staticmethod]
    fn puma600(loaded: bool) -> Self {
        PyRobot {
            inner: Robot::puma600(loaded),
        }
    }

    /// rows: (joint_type "revolute"|"prismatic", theta, d, a, alpha) per joint.
    #[staticmethod]
    #[pyo3(signature = (rows, masses, coms, inertias, name=None))]
    fn from_dh(
        py: Python<'_>,
        rows: Vec<(String, f64, f64, f64, f64)>,
        masses: Vec<f64>,
        coms: Vec<[f64; 3]>,
        inertias: Vec<[[f64; 3]; 3]>,
        name: Option<String>,
    ) -> PyResult<Self> {
        let mut dh = Vec::with_capacity(rows.len());
        for (i, (kind, theta, d, a, alpha)) in rows.into_iter().enumerate() {
            let joint_type = match kind.as_str() {
                "revolute" => JointType::Revolute,
                "prismatic" => JointType::Prismatic,
                other => {
                    return Err(crate::convert::to_pyerr(
                        py,
                        ocqs_core::Error::task(
                            ocqs_core::Location::field("rows").joint(i),
                            format!(
                                "joint type must be \"revolute\" or \"prismatic\", got {other:?}"
                            ),
                        ),
                    ))
                }
            };
            dh.push(DhRow {
                joint_type,
                theta,
                d,
                a,
                alpha,
            });
        }
        let mut r = Robot::from_dh(&dh, &masses, &coms, &inertias).py_err(py)?;
        if let Some(n) = name {
            r = r.with_name(n);
        }
        Ok(PyRobot { inner: r })
    }

    #[staticmethod]
    #[pyo3(signature = (path, base_link=None, tip_link=None))]
    fn from_urdf(
        py: Python<'_>,
        path: &str,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> PyResult<Self> {
        Ok(PyRobot {
            inner: Robot::from_urdf(Path::new(path), base_link, tip_link).py_err(py)?,
        })
    }

    #[staticmethod]
    #[pyo3(signature = (xml, base_link=None, tip_link=None))]
    fn from_urdf_string(
        py: Python<'_>,
        xml: &str,
        base_link: Option<&str>,
        tip_link: Option<&str>,
    ) -> PyResult<Self> {
        Ok(PyRobot {
            inner: Robot::from_urdf_str(xml, base_link, tip_link).py_err(py)?,
        })
    }

    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }
    #[getter]
    fn n_joints(&self) -> usize {
        self.inner.n_joints()
    }
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names()
    }
    /// Per joint `(position [lo, hi] or None, velocity or None, effort or None)`.
    #[getter]
    fn joint_limits(&self) -> Vec<(Option<[f64; 2]>, Option<f64>, Option<f64>)> {
        self.inner
            .limits()
            .iter()
            .map(|l| (l.position, l.velocity, l.effort))
            .collect()
    }
    #[getter]
    fn has_closed_form_ik(&self) -> bool {
        self.inner.has_closed_form_ik()
    }

    /// Batched inverse dynamics: q, qd, qdd (k, N) -> tau (k, N).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray2<'py, f64>,
        qd: PyReadonlyArray2<'py, f64>,
        qdd: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (k, n) = (q.as_array().nrows(), self.inner.n_joints());
        let (q, qd, qdd) = (flat(&q), flat(&qd), flat(&qdd));
        // (the engine's rayon pool, which survives a fork, and Ctrl-C)
        let tau =
            crate::interruptible::run(py, || self.inner.inverse_dynamics_many(&q, &qd, &qdd))?;
        matrix(py, k, n, tau)
    }

    /// One state (N,) each: the engine validates lengths and finiteness. No GIL release here: a
    /// 6-joint RNEA takes under a microsecond, less than releasing and re-taking the GIL.
    fn inverse_dynamics_one<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: PyReadonlyArray1<'py, f64>,
        qdd: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let tau = match (q.as_slice(), qd.as_slice(), qdd.as_slice()) {
            (Ok(q), Ok(qd), Ok(qdd)) => self.inner.try_inverse_dynamics(q, qd, qdd),
            _ => {
                let v = |a: &PyReadonlyArray1<'py, f64>| a.as_array().to_vec();
                self.inner.try_inverse_dynamics(&v(&q), &v(&qd), &v(&qdd))
            }
        }
        .py_err(py)?;
        Ok(PyArray1::from_vec(py, tau))
    }

    /// D(q) of eq. 52, (N, N).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q: Vec<f64> = q.as_array().to_vec();
        let n = self.inner.n_joints();
        matrix(py, n, n, self.inner.try_mass_matrix(&q).py_err(py)?)
    }

    /// 4×4 end-effector pose (metres).
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q: Vec<f64> = q.as_array().to_vec();
        let m = self.inner.try_fk(&q).py_err(py)?;
        matrix(
            py,
            4,
            4,
            (0..4)
                .flat_map(|r| (0..4).map(move |c| m[(r, c)]))
                .collect(),
        )
    }

    /// Every closed-form IK solution of a 4×4 pose, (k, N).
    fn ik<'py>(
        &self,
        py: Python<'py>,
        pose_: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = pose(&pose_).ok_or_else(|| {
            crate::convert::to_pyerr(
                py,
                ocqs_core::Error::task(ocqs_core::Location::field("pose"), "must be a 4×4 matrix"),
            )
        })?;
        let sols = self.inner.ik(&p).py_err(py)?;
        let n = self.inner.n_joints();
        let k = sols.len();
        matrix(py, k, n, sols.into_iter().flatten().collect())
    }

    /// The IK solution nearest `reference`.
    fn ik_near<'py>(
        &self,
        py: Python<'py>,
        pose_: PyReadonlyArray2<'py, f64>,
        reference: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = pose(&pose_).ok_or_else(|| {
            crate::convert::to_pyerr(
                py,
                ocqs_core::Error::task(ocqs_core::Location::field("pose"), "must be a 4×4 matrix"),
            )
        })?;
        let r: Vec<f64> = reference.as_array().to_vec();
        Ok(PyArray1::from_vec(
            py,
            self.inner.ik_near(&p, &r).py_err(py)?,
        ))
    }

    /// (arm, elbow, wrist) signs of a PUMA configuration.
    fn configuration_of(
        &self,
        py: Python<'_>,
        q: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(i8, i8, i8)> {
        let q: Vec<f64> = q.as_array().to_vec();
        let c = self.inner.configuration_of(&q).py_err(py)?;
        Ok((c.arm, c.elbow, c.wrist))
    }

    /// Torques (k, N) along a trajectory at the given times (reads its angle unit).
    fn torques_along<'py>(
        &self,
        py: Python<'py>,
        trajectory: PyRef<'py, PyTrajectory>,
        times: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let t: Vec<f64> = times.as_array().to_vec();
        let traj = &trajectory.inner;
        let tau = crate::interruptible::run(py, || self.inner.torques_along(traj, &t))?;
        matrix(py, t.len(), self.inner.n_joints(), tau)
    }
}
