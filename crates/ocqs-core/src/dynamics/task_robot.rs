//! The robot of a task: building a [`Robot`] from a task file's `[robot]` table and handing it to
//! the [`Task`] as its inverse-dynamics model, and getting it back.
//!
//! These constructors of [`Task`] live here, a layer above the task, because building a robot
//! needs the dynamics (DH tables, URDF); the task module itself sees the robot only through the
//! [`crate::task::InverseDynamics`] trait ([`Task::with_model`]).

use super::robot::Robot;
use crate::error::Result;
use crate::task::{Task, TaskSpec};
use std::path::Path;
use std::sync::Arc;

impl Task {
    /// Validate a [`TaskSpec`] and convert it to SI units, building the robot of `spec.robot`
    /// (a relative URDF path is taken from the working directory).
    pub fn new(spec: TaskSpec) -> Result<Task> {
        Self::with_base_dir(spec, None)
    }

    /// As [`Task::new`], resolving a relative `robot.urdf` path against `base_dir`.
    pub fn with_base_dir(spec: TaskSpec, base_dir: Option<&Path>) -> Result<Task> {
        let robot = match &spec.robot {
            Some(r) => Some(Robot::from_spec(r, base_dir)?),
            None => None,
        };
        Self::with_robot(spec, robot)
    }

    /// As [`Task::new`], with an already built robot (which overrides `spec.robot`: the spec
    /// then names the robot's [`Robot::origin`] — a URDF by its absolute path — or none, so that
    /// [`Task::to_toml`] writes what rebuilds it, from any folder).
    pub fn with_robot(mut spec: TaskSpec, robot: Option<Robot>) -> Result<Task> {
        spec.robot = robot.as_ref().and_then(|r| r.origin().cloned());
        Self::with_model(spec, robot.map(|r| Arc::new(r) as _))
    }

    /// Read and validate a TOML task file; a relative URDF path is taken from the file's folder.
    pub fn from_toml_file(path: &Path) -> Result<Task> {
        Self::with_base_dir(TaskSpec::from_toml_file(path)?, path.parent())
    }

    /// The task's robot, when it has one and it is a [`Robot`] (not another
    /// [`crate::task::InverseDynamics`] model given to [`Task::with_model`]).
    pub fn robot(&self) -> Option<&Robot> {
        self.inverse_dynamics()?.as_any().downcast_ref::<Robot>()
    }
}
