"""The planning task of paper §II: via points θ_ij (eq. 1), intervals h_i (eq. 2), limits (eqs. 4–8)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Optional, Sequence

import numpy as np

from . import _ocqs
from ._convert import as_array, readonly
from .errors import TaskError

ArrayLike = Any


@dataclass(frozen=True)
class Limits:
    """Joint limits as given, in the task's ``angle_unit`` (torque in N·m).

    ``velocity``, ``acceleration``, ``jerk``: (N,) magnitudes, or (N, 2) ``[lower, upper]`` ranges
    when given so (asymmetric limits); ``position``: (N, 2) ``[lower, upper]`` or None;
    ``torque``: (N,) or None.
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    position: Optional[np.ndarray] = None
    torque: Optional[np.ndarray] = None


class Task:
    """A validated planning task.

    Parameters
    ----------
    via_points : (n, N) array, n >= 2
        Row i is via point i; column j is joint j (paper eq. 1), in ``angle_unit``.
    velocity, acceleration, jerk : (N,) arrays > 0, or (N, 2) ``[lower, upper]`` with lower < 0 < upper
        Limits of eqs. 5–7 in ``angle_unit`` per s, s², s³: a magnitude per joint (``|x| <= m``),
        or a range per joint (asymmetric limits; a list may mix both, ``[1.0, [-0.5, 2.0]]``,
        a magnitude then meaning ``[-m, m]``). The verifier and the floors use the exact ranges;
        the planners plan within ``min(-lower, upper)`` (so they honour the ranges without using
        the extra room of the larger side).
    position : (N, 2) array, optional
        ``[lower, upper]`` per joint (eq. 4). Every via point must lie inside.
    torque : (N,) array, optional
        Actuator limits in N·m (eq. 8); needs ``robot``.
    robot : ocqs.Robot, optional
        The manipulator whose dynamics turn motion into torque.
    intervals : (n-1,) array, optional
        h_i of eq. 2 in seconds, from a task planner. ``None``: the planner chooses them by global
        scaling (as the paper did).
    start_velocity, end_velocity, start_acceleration, end_acceleration : (N,) arrays, optional
        Boundary conditions (default 0).
    angle_unit : "rad" or "deg"
    timing : dict, optional
        Defaults for :func:`ocqs.plan` of this task (a task file's ``[timing]`` table): keys
        ``duration``, ``min_duration``, ``via_times``, ``cycle``, ``velocity_scaling``,
        ``acceleration_scaling``, ``jerk_scaling`` (see :func:`ocqs.plan`). Options given to
        ``plan`` win.

    Raises
    ------
    ocqs.TaskError
        For any invalid input, naming the field, joint and via point (0-based).
    """

    __slots__ = ("_core", "_via_points", "_limits", "_robot", "_intervals", "_angle_unit", "_boundary", "_timing")

    def __init__(
        self,
        via_points: ArrayLike,
        velocity: ArrayLike,
        acceleration: ArrayLike,
        jerk: ArrayLike,
        position: Optional[ArrayLike] = None,
        torque: Optional[ArrayLike] = None,
        robot: Optional["Robot"] = None,  # noqa: F821
        intervals: Optional[ArrayLike] = None,
        start_velocity: Optional[ArrayLike] = None,
        end_velocity: Optional[ArrayLike] = None,
        start_acceleration: Optional[ArrayLike] = None,
        end_acceleration: Optional[ArrayLike] = None,
        angle_unit: str = "rad",
        timing: Optional[dict] = None,
    ) -> None:
        from .robots import Robot

        if not isinstance(angle_unit, str):
            raise TaskError(f"angle_unit: must be \"rad\" or \"deg\", got {angle_unit!r}", field="angle_unit")
        vp = as_array("via_points", via_points, 2)
        vec = lambda name, v: None if v is None else as_array(name, v, 1)  # noqa: E731
        lim = {k: _limit_values(k, v) for k, v in (("velocity", velocity), ("acceleration", acceleration), ("jerk", jerk))}
        if timing is not None and not isinstance(timing, dict):
            raise TaskError(f"timing: must be a dict, got {type(timing).__name__}", field="timing")
        timing = None if not timing else {k: (_plain(v) if v is not None else None) for k, v in timing.items()}
        timing = None if not timing else {k: v for k, v in timing.items() if v is not None}
        pos = None if position is None else as_array("position", position, 2, (None, 2))
        tau = vec("torque", torque)
        h = vec("intervals", intervals)
        bnd = {
            name: vec(name, v)
            for name, v in (
                ("start_velocity", start_velocity),
                ("end_velocity", end_velocity),
                ("start_acceleration", start_acceleration),
                ("end_acceleration", end_acceleration),
            )
        }
        if robot is not None and not isinstance(robot, Robot):
            raise TaskError(f"robot: must be an ocqs.Robot, got {type(robot).__name__}", field="robot")
        core = _ocqs.Task(
            vp.tolist(),
            lim["velocity"],
            lim["acceleration"],
            lim["jerk"],
            None if pos is None else pos.tolist(),
            None if tau is None else tau.tolist(),
            None if robot is None else robot._core,
            None if h is None else h.tolist(),
            *(None if bnd[k] is None else bnd[k].tolist() for k in bnd),
            angle_unit,
            timing,
        )
        self._core = core
        self._via_points = readonly(vp)
        # as the engine read them: a list mixing magnitudes and ranges comes back as ranges
        given = {k: None if v is None else readonly(np.array(v, dtype=np.float64)) for k, v in core.limits().items()}
        self._limits = Limits(**given)
        self._robot = robot
        self._intervals = None if h is None else readonly(h)
        self._angle_unit = angle_unit
        # as given, the engine's default (zeros) where not given
        self._boundary = {k: readonly(np.array(v, dtype=np.float64)) for k, v in core.boundary().items()}
        self._timing = dict(core.spec().get("timing", {}))

    # -- construction from files and the engine --------------------------------------------------
    @classmethod
    def _from_core(cls, core: "_ocqs.Task", robot: Optional["Robot"] = None) -> "Task":  # noqa: F821
        from .robots import Robot

        spec = core.spec()
        lim = spec["limits"]
        b = spec.get("boundary", {})
        if robot is None and core.robot is not None:
            robot = Robot._wrap(core.robot, recipe=("spec", spec.get("robot")))
        return cls(
            spec["via_points"],
            velocity=lim["velocity"],
            acceleration=lim["acceleration"],
            jerk=lim["jerk"],
            position=lim.get("position"),
            torque=lim.get("torque"),
            robot=robot,
            intervals=spec.get("intervals"),
            start_velocity=b.get("start_velocity"),
            end_velocity=b.get("end_velocity"),
            start_acceleration=b.get("start_acceleration"),
            end_acceleration=b.get("end_acceleration"),
            angle_unit=spec["angle_unit"],
            timing=spec.get("timing"),
        )

    @classmethod
    def from_toml(cls, path: "str | os.PathLike[str]") -> "Task":
        """Read a TOML task file (schema in the README). Errors name the file, line and key.

        A relative ``robot.urdf`` path is looked up next to the file, then in
        :func:`ocqs.robots.urdf_search_path` (``OCQS_URDF_PATH``, example-robot-data)."""
        from .robots import _export_urdf_search_path

        _export_urdf_search_path()
        return cls._from_core(_ocqs.task_from_toml(os.fspath(path)))

    @classmethod
    def from_poses(
        cls,
        robot: "Robot",  # noqa: F821
        poses: ArrayLike,
        *,
        configuration: Optional[Sequence[int]] = None,
        reference: Optional[ArrayLike] = None,
        angle_unit: str = "rad",
        **kwargs: Any,
    ) -> "Task":
        """A task whose via points are the inverse kinematics of end-effector poses H(t_i) (eq. 3).

        ``poses``: (n, 4, 4) homogeneous transforms (metres). One consistent configuration is kept
        along the sequence: the rule is (1) the first pose takes the solution of ``configuration``
        (the (arm, elbow, wrist) signs of :meth:`Robot.configuration_of`) if given, else the one
        nearest ``reference`` (default: zeros); (2) every later pose takes the solution with the same
        configuration signs as the previous pose's, and among several the nearest in joint space;
        if the configuration cannot be kept (a singular boundary), the nearest solution overall.
        Angles are unwrapped by multiples of 2π toward the previous via point while they stay in the
        robot's joint range. The limits and other fields go in ``kwargs`` (in ``angle_unit``).
        An unreachable pose raises :class:`ocqs.InfeasibleError` naming its index.
        """
        from .robots import Robot

        if not isinstance(robot, Robot):
            raise TaskError(f"robot: must be an ocqs.Robot, got {type(robot).__name__}", field="robot")
        try:
            H = np.ascontiguousarray(poses, dtype=float)
        except (TypeError, ValueError):
            raise TaskError(f"poses: must be numbers, got {type(poses).__name__}", field="poses") from None
        if H.ndim != 3:
            raise TaskError(f"poses: expected shape (n, 4, 4), got {H.shape}", field="poses")
        # the (4, 4) shape, the reference's length and the branch following are the engine's
        # (Robot::ik_sequence); the angles come back in radians, converted here to the task's unit
        ref = None if reference is None else as_array("reference", reference, 1)
        conf = None if configuration is None else tuple(int(c) for c in configuration)
        via = _ocqs.ik_sequence(robot._core, H, conf, ref)
        if angle_unit == "deg":
            via = np.degrees(via)
        return cls(via, robot=robot, angle_unit=angle_unit, **kwargs)

    def to_toml(self) -> str:
        """The task as a TOML task file that :func:`load_task` reads back from any folder (a URDF
        robot is named by its absolute path). A robot with no task-file form (built from a DH table
        or URDF text) raises :class:`ocqs.TaskError` on ``robot``."""
        return self._core.to_toml()

    # -- what was given ---------------------------------------------------------------------------
    @property
    def via_points(self) -> np.ndarray:
        """(n, N) via points in ``angle_unit``."""
        return self._via_points

    @property
    def limits(self) -> Limits:
        return self._limits

    @property
    def robot(self):
        return self._robot

    @property
    def intervals(self) -> Optional[np.ndarray]:
        """(n-1,) seconds, or None when the planner chooses them."""
        return self._intervals

    @property
    def angle_unit(self) -> str:
        return self._angle_unit

    @property
    def start_velocity(self) -> np.ndarray:
        return self._boundary["start_velocity"]

    @property
    def end_velocity(self) -> np.ndarray:
        return self._boundary["end_velocity"]

    @property
    def start_acceleration(self) -> np.ndarray:
        return self._boundary["start_acceleration"]

    @property
    def end_acceleration(self) -> np.ndarray:
        return self._boundary["end_acceleration"]

    @property
    def timing(self) -> dict:
        """The ``[timing]`` defaults given (a copy; empty when none): ``duration``, ``cycle`` …"""
        return dict(self._timing)

    @property
    def n_via(self) -> int:
        return self._via_points.shape[0]

    @property
    def n_joints(self) -> int:
        return self._via_points.shape[1]

    def with_intervals(self, intervals: Optional[ArrayLike]) -> "Task":
        """A copy with other intervals h_i."""
        kw = self._kwargs()
        kw["intervals"] = intervals
        return Task(**kw)

    def _kwargs(self) -> dict:
        lim = self._limits
        return dict(
            via_points=self._via_points,
            velocity=lim.velocity,
            acceleration=lim.acceleration,
            jerk=lim.jerk,
            position=lim.position,
            torque=lim.torque,
            robot=self._robot,
            intervals=self._intervals,
            angle_unit=self._angle_unit,
            timing=self._timing or None,
            **self._boundary,
        )

    def __reduce__(self):
        return (_rebuild_task, (self._kwargs(),))

    def __repr__(self) -> str:
        r = f", robot={self._robot.name}" if self._robot is not None else ""
        return f"ocqs.Task({self.n_via} via points × {self.n_joints} joints, angle_unit={self._angle_unit!r}{r})"


def _limit_values(field: str, value: ArrayLike) -> list:
    """A velocity, acceleration or jerk limit as plain numbers for the engine: (N,) magnitudes or
    (N, 2) ranges converted as arrays; a list whose entries differ in shape (a task file's
    ``[1.0, [-0.5, 2.0]]``) entry by entry, the engine reading each as a magnitude or a range
    (``LimitsSpec::from_entries``) and naming the joint of one that is neither. Values are
    checked by the engine."""
    try:
        arr = np.array(value, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        if isinstance(value, (list, tuple)):
            return _plain(value)
        raise TaskError(f"{field}: must be numbers, got {value!r:.80} ({exc})", field=field) from None
    if arr.ndim == 1 or (arr.ndim == 2 and arr.shape[1] == 2):
        return arr.tolist()
    raise TaskError(
        f"{field}: must be (joints,) magnitudes or (joints, 2) [lower, upper] ranges; got shape {arr.shape}", field=field
    )


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as plain Python numbers and lists (what the engine's serde reads)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _rebuild_task(kwargs: dict) -> Task:
    return Task(**kwargs)


def load_task(path: "str | os.PathLike[str]") -> Task:
    """Read a TOML task file; same as :meth:`Task.from_toml`."""
    return Task.from_toml(path)


__all__ = ["Task", "Limits", "load_task"]
