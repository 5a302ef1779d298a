//! `ocqs._ocqs`: the PyO3 glue. It only converts types and errors and releases the GIL around
//! engine calls (long ones on a worker thread that Ctrl-C can stop, see `interruptible`);
//! everything a user reads (docstrings, shapes, units) lives in `python/ocqs`.

mod convert;
mod engine_calls;
mod interruptible;
mod planning;
mod robot;
mod spline;
mod task;
mod trajectory;

use pyo3::prelude::*;

#[pymodule]
fn _ocqs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<task::PyTask>()?;
    m.add_class::<trajectory::PyTrajectory>()?;
    m.add_class::<robot::PyRobot>()?;
    m.add_function(wrap_pyfunction!(planning::plan, m)?)?;
    m.add_function(wrap_pyfunction!(planning::plan_many, m)?)?;
    m.add_function(wrap_pyfunction!(planning::verify, m)?)?;
    m.add_function(wrap_pyfunction!(planning::lower_bound, m)?)?;
    m.add_function(wrap_pyfunction!(task::task_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(task::example_task, m)?)?;
    m.add_function(wrap_pyfunction!(spline::clamped_cubic, m)?)?;
    m.add_function(wrap_pyfunction!(spline::hermite_equal_interval, m)?)?;
    m.add_function(wrap_pyfunction!(engine_calls::lower_bound_floor, m)?)?;
    m.add_function(wrap_pyfunction!(engine_calls::lower_bound_gap, m)?)?;
    m.add_function(wrap_pyfunction!(engine_calls::ik_sequence, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // the engine's names and defaults, for the Python layer's signatures, help and CLI choices
    // (it holds no list of its own)
    m.add("METHODS", ocqs_core::Method::NAMES.to_vec())?;
    m.add("PATHS", ocqs_core::PathMode::NAMES.to_vec())?;
    m.add("DEFAULT_TORQUE_RATE", ocqs_core::DEFAULT_TORQUE_RATE)?;
    Ok(())
}
