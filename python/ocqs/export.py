"""Exports a controller or a colleague can consume: CSV samples, .npz, and a ROS 2
``trajectory_msgs/JointTrajectory``-shaped dict / YAML. Every file is written atomically."""

from __future__ import annotations

import io
import json
import math
import os
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from ._io import atomic_write, atomic_write_text
from .errors import TaskError

_DERIVS = (("q", ""), ("qd", "/s"), ("qdd", "/s^2"), ("qddd", "/s^3"))


def write_csv(trajectory, path: "str | os.PathLike[str]", rate: Optional[float] = None) -> None:
    """Samples at ``rate`` Hz (default: the control-cycle grid of a plan made with ``cycle=``):
    columns ``t``, then q, qd, qdd, qddd of every joint; the header row names each column with its
    unit (e.g. ``qd3 [deg/s]``)."""
    s = trajectory.sample(rate)
    unit = trajectory.angle_unit
    n = trajectory.n_joints
    header = ["t [s]"] + [f"{name}{j} [{unit}{suffix}]" for name, suffix in _DERIVS for j in range(n)]
    data = np.column_stack([s.t, s.q, s.qd, s.qdd, s.qddd])
    buf = io.StringIO()
    buf.write(",".join(header) + "\n")
    np.savetxt(buf, data, delimiter=",", fmt="%.17g")
    atomic_write_text(path, buf.getvalue())


def read_csv(path: "str | os.PathLike[str]"):
    """Read :func:`write_csv` output back: ``(header, data)``."""
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\n").split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def write_npz(trajectory, path: "str | os.PathLike[str]", rate: Optional[float] = None) -> None:
    """Samples (t, q, qd, qdd, qddd) plus the exact pieces (``breaks_j``, ``coeffs_j`` in PPoly's
    convention) and ``angle_unit``, in one compressed .npz."""
    s = trajectory.sample(rate)
    arrays: Dict[str, Any] = dict(t=s.t, q=s.q, qd=s.qd, qdd=s.qdd, qddd=s.qddd,
                                  angle_unit=np.array(trajectory.angle_unit), via_times=trajectory.via_times)
    for j, (b, c) in enumerate(trajectory.to_ppoly()):
        arrays[f"breaks_{j}"] = b
        arrays[f"coeffs_{j}"] = c
    atomic_write(path, lambda f: np.savez_compressed(f, **arrays), mode="wb")


#: Sample rate of the ROS export when neither a rate nor a control cycle is given (Hz).
DEFAULT_ROS_RATE = 100.0
_NANO = 1_000_000_000


def _sec_nanosec(t: float) -> Dict[str, int]:
    """A time in seconds as builtin_interfaces ``{sec, nanosec}``, nanosec in [0, 1e9)."""
    total = int(round(t * _NANO))
    return dict(sec=total // _NANO, nanosec=total % _NANO)


def to_joint_trajectory(trajectory, joint_names: Optional[Sequence[str]] = None, rate: Optional[float] = None,
                        frame_id: str = "", robot: Any = None) -> Dict[str, Any]:
    """ROS 2 ``trajectory_msgs/msg/JointTrajectory`` as a dict with every field (see
    :meth:`ocqs.Trajectory.to_joint_trajectory`): SI units whatever the angle unit; samples at
    ``rate`` Hz, else on the plan's control cycle, else at :data:`DEFAULT_ROS_RATE`; ``effort`` the
    torques of ``robot`` along the samples (empty lists without one)."""
    n = trajectory.n_joints
    if robot is not None and robot.n_joints != n:
        raise TaskError(f"robot: has {robot.n_joints} joints, the trajectory {n}", field="robot")
    if joint_names is None:
        joint_names = list(robot.joint_names) if robot is not None else [f"joint_{j + 1}" for j in range(n)]
    if isinstance(joint_names, str):
        raise TaskError("joint_names: must be a list of names, got one string", field="joint_names")
    joint_names = [str(x) for x in joint_names]
    if len(joint_names) != n:
        raise TaskError(f"joint_names: needs {n} names, got {len(joint_names)}", field="joint_names")
    if not isinstance(frame_id, str):
        raise TaskError(f"frame_id: must be a string, got {frame_id!r}", field="frame_id")
    if rate is None and trajectory.cycle is None:
        rate = DEFAULT_ROS_RATE
    s = trajectory.sample(rate)
    k = math.pi / 180.0 if trajectory.angle_unit == "deg" else 1.0
    effort = robot._core.torques_along(trajectory._core, s.t) if robot is not None else None
    points: List[Dict[str, Any]] = []
    for i, t in enumerate(s.t):
        points.append(
            dict(
                positions=(s.q[i] * k).tolist(),
                velocities=(s.qd[i] * k).tolist(),
                accelerations=(s.qdd[i] * k).tolist(),
                effort=[] if effort is None else effort[i].tolist(),
                time_from_start=_sec_nanosec(float(t)),
            )
        )
    header = dict(stamp=dict(sec=0, nanosec=0), frame_id=frame_id)
    return dict(header=header, joint_names=joint_names, points=points)


def _yaml_float(x: float) -> str:
    """A float YAML 1.1 (PyYAML's ``safe_load``, which ``ros2 topic pub`` uses) reads back as a
    float, exactly: the shortest round-trip decimal with a point in the mantissa and a signed
    exponent (``1e-05`` alone would be read as a string)."""
    x = float(x)
    if not math.isfinite(x):
        raise TaskError(f"joint trajectory: {x} is not a number ROS can take", field="points")
    text = repr(x)
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        if exponent[0] not in "+-":
            exponent = "+" + exponent
        text = f"{mantissa}e{exponent}"
    elif "." not in text:
        text += ".0"
    return text


def joint_trajectory_yaml(msg: Dict[str, Any]) -> str:
    """YAML text of a :func:`to_joint_trajectory` dict in the syntax ``ros2 topic pub /topic
    trajectory_msgs/msg/JointTrajectory "<yaml>"`` takes (block style; names as double-quoted
    strings; every float with a decimal point; no extra dependency)."""
    fl = lambda xs: "[" + ", ".join(_yaml_float(x) for x in xs) + "]"  # noqa: E731
    h = msg["header"]
    out = [
        "header:",
        f"  stamp: {{sec: {int(h['stamp']['sec'])}, nanosec: {int(h['stamp']['nanosec'])}}}",
        f"  frame_id: {json.dumps(h['frame_id'])}",
        "joint_names: [" + ", ".join(json.dumps(n) for n in msg["joint_names"]) + "]",
        "points:" if msg["points"] else "points: []",
    ]
    for p in msg["points"]:
        tfs = p["time_from_start"]
        out.append(f"- positions: {fl(p['positions'])}")
        out.append(f"  velocities: {fl(p['velocities'])}")
        out.append(f"  accelerations: {fl(p['accelerations'])}")
        out.append(f"  effort: {fl(p['effort'])}")
        out.append(f"  time_from_start: {{sec: {int(tfs['sec'])}, nanosec: {int(tfs['nanosec'])}}}")
    return "\n".join(out) + "\n"


def write_joint_trajectory_yaml(trajectory, path, rate: Optional[float] = None, joint_names=None, frame_id: str = "",
                                robot: Any = None) -> None:
    """:func:`joint_trajectory_yaml` of ``trajectory.to_joint_trajectory(...)`` into ``path`` (``rate``
    third, as before the message gained its header and effort)."""
    if robot is None:
        robot = trajectory.robot
    msg = to_joint_trajectory(trajectory, joint_names=joint_names, rate=rate, frame_id=frame_id, robot=robot)
    atomic_write_text(path, joint_trajectory_yaml(msg))


__all__ = ["write_csv", "read_csv", "write_npz", "to_joint_trajectory", "joint_trajectory_yaml", "write_joint_trajectory_yaml"]
