//! The splines of the paper's appendices, exposed for users and for cross-checks against scipy.

use crate::convert::{matrix, IntoPy};
use numpy::{PyArray1, PyArray2};
use ocqs_core::spline::{clamped_cubic_spline, equal_interval_hermite, ClampedBoundary};
use pyo3::prelude::*;

fn pieces<'py>(py: Python<'py>, p: Vec<[f64; 4]>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    matrix(py, p.len(), 4, p.into_iter().flatten().collect())
}

/// Appendix A: `(positions with the two derived knots, knot accelerations, pieces (m−1, 4))`.
#[pyfunction]
pub fn clamped_cubic<'py>(
    py: Python<'py>,
    times: Vec<f64>,
    positions: Vec<f64>,
    boundary: (f64, f64, f64, f64),
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
)> {
    let b = ClampedBoundary {
        start_velocity: boundary.0,
        start_acceleration: boundary.1,
        end_velocity: boundary.2,
        end_acceleration: boundary.3,
    };
    let s = clamped_cubic_spline(&times, &positions, &b).py_err(py)?;
    let p: Vec<[f64; 4]> = s.pieces().into_iter().map(|(_, c)| c).collect();
    Ok((
        PyArray1::from_vec(py, s.positions),
        PyArray1::from_vec(py, s.accelerations),
        pieces(py, p)?,
    ))
}

/// Appendix C / eqs. 36–41: `(positions, pieces (l, 4))`.
#[pyfunction]
pub fn hermite_equal_interval<'py>(
    py: Python<'py>,
    h: f64,
    velocities: Vec<f64>,
    start: f64,
    end: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
    let s = equal_interval_hermite(h, &velocities, start, end).py_err(py)?;
    let p = s.pieces();
    Ok((PyArray1::from_vec(py, s.positions), pieces(py, p)?))
}
