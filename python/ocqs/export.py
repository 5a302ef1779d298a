"""Exports a controller or a colleague can consume: CSV samples, .npz, and a ROS 2
``trajectory_msgs/JointTrajectory``-shaped dict / YAML. Every file is written atomically."""

from __future__ import annotations

import io
import math
import os
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from ._io import atomic_write, atomic_write_text
from .errors import TaskError

_DERIVS = (("q", ""), ("qd", "/s"), ("qdd", "/s^2"), ("qddd", "/s^3"))


def write_csv(trajectory, path: "str | os.PathLike[str]", rate: float) -> None:
    """Samples at ``rate`` Hz: columns ``t``, then q, qd, qdd, qddd of every joint; the header row
    names each column with its unit (e.g. ``qd3 [deg/s]``)."""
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


def write_npz(trajectory, path: "str | os.PathLike[str]", rate: float) -> None:
    """Samples (t, q, qd, qdd, qddd) plus the exact pieces (``breaks_j``, ``coeffs_j`` in PPoly's
    convention) and ``angle_unit``, in one compressed .npz."""
    s = trajectory.sample(rate)
    arrays: Dict[str, Any] = dict(t=s.t, q=s.q, qd=s.qd, qdd=s.qdd, qddd=s.qddd,
                                  angle_unit=np.array(trajectory.angle_unit), via_times=trajectory.via_times)
    for j, (b, c) in enumerate(trajectory.to_ppoly()):
        arrays[f"breaks_{j}"] = b
        arrays[f"coeffs_{j}"] = c
    atomic_write(path, lambda f: np.savez_compressed(f, **arrays), mode="wb")


def to_joint_trajectory(trajectory, rate: float, joint_names: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    """A dict shaped like ROS 2 ``trajectory_msgs/msg/JointTrajectory``: ``joint_names`` and
    ``points`` with ``positions``, ``velocities``, ``accelerations`` (radians, as ROS expects) and
    ``time_from_start`` ``{sec, nanosec}``, sampled at ``rate`` Hz."""
    n = trajectory.n_joints
    if joint_names is None:
        joint_names = [f"joint_{j + 1}" for j in range(n)]
    joint_names = [str(x) for x in joint_names]
    if len(joint_names) != n:
        raise TaskError(f"joint_names: needs {n} names, got {len(joint_names)}", field="joint_names")
    s = trajectory.sample(rate)
    k = math.pi / 180.0 if trajectory.angle_unit == "deg" else 1.0
    points: List[Dict[str, Any]] = []
    for i, t in enumerate(s.t):
        sec = int(math.floor(t))
        nanosec = int(round((t - sec) * 1e9))
        if nanosec >= 1_000_000_000:
            sec, nanosec = sec + 1, nanosec - 1_000_000_000
        points.append(
            dict(
                positions=(s.q[i] * k).tolist(),
                velocities=(s.qd[i] * k).tolist(),
                accelerations=(s.qdd[i] * k).tolist(),
                effort=[],
                time_from_start=dict(sec=sec, nanosec=nanosec),
            )
        )
    return dict(header=dict(frame_id=""), joint_names=joint_names, points=points)


def joint_trajectory_yaml(msg: Dict[str, Any]) -> str:
    """YAML text of a :func:`to_joint_trajectory` dict (block style, no extra dependency)."""
    fl = lambda xs: "[" + ", ".join(repr(float(x)) for x in xs) + "]"  # noqa: E731
    out = ["header:", "  frame_id: ''", "joint_names: [" + ", ".join(repr(n) for n in msg["joint_names"]) + "]", "points:"]
    for p in msg["points"]:
        out.append(f"- positions: {fl(p['positions'])}")
        out.append(f"  velocities: {fl(p['velocities'])}")
        out.append(f"  accelerations: {fl(p['accelerations'])}")
        out.append("  effort: []")
        out.append(f"  time_from_start: {{sec: {p['time_from_start']['sec']}, nanosec: {p['time_from_start']['nanosec']}}}")
    return "\n".join(out) + "\n"


def write_joint_trajectory_yaml(trajectory, path, rate: float, joint_names=None) -> None:
    atomic_write_text(path, joint_trajectory_yaml(to_joint_trajectory(trajectory, rate, joint_names)))


__all__ = ["write_csv", "read_csv", "write_npz", "to_joint_trajectory", "joint_trajectory_yaml", "write_joint_trajectory_yaml"]
