"""Robots: the PUMA 600 of the paper's Appendix D, DH tables, URDF files; dynamics and kinematics.

Angles in radians here (dynamics are always in radians), lengths in metres, torques in N·m —
except :meth:`Robot.torques`, which reads a trajectory in its own angle unit.
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

from . import _ocqs
from ._convert import as_array
from .errors import TaskError


class Robot:
    """A serial manipulator (build with :func:`puma600`, :func:`from_dh` or :func:`from_urdf`)."""

    __slots__ = ("_core", "_recipe")

    def __init__(self, *_: Any, **__: Any) -> None:
        raise TypeError("use ocqs.robots.puma600(), from_dh() or from_urdf()")

    @classmethod
    def _wrap(cls, core: "_ocqs.Robot", recipe: Tuple) -> "Robot":
        self = object.__new__(cls)
        self._core = core
        self._recipe = recipe
        return self

    @property
    def name(self) -> str:
        return self._core.name

    @property
    def n_joints(self) -> int:
        return self._core.n_joints

    def _states(self, *arrays: Tuple[str, Any]):
        n = self.n_joints
        out = []
        single = None
        for name, a in arrays:
            arr = np.asarray(a, dtype=np.float64)
            if arr.ndim == 1:
                arr = arr[None, :]
                s = True
            elif arr.ndim == 2:
                s = False
            else:
                raise TaskError(f"{name}: must be (N,) or (k, N), got shape {arr.shape}", field=name)
            if arr.shape[1] != n:
                raise TaskError(f"{name}: needs {n} joints, got shape {np.asarray(a).shape}", field=name)
            if not np.all(np.isfinite(arr)):
                raise TaskError(f"{name}: must be finite", field=name)
            single = s if single is None else single
            out.append(arr)
        k = {a.shape[0] for a in out}
        if len(k) != 1:
            raise TaskError("q, qd, qdd: must have the same number of rows", field=arrays[0][0])
        return out, single

    def inverse_dynamics(self, q: Any, qd: Any, qdd: Any) -> np.ndarray:
        """τ = D(q) q̈ + h(q, q̇) + c(q) (paper eq. 52) by recursive Newton–Euler; (N,) or (k, N)."""
        (q, qd, qdd), single = self._states(("q", q), ("qd", qd), ("qdd", qdd))
        tau = self._core.inverse_dynamics(q.tolist(), qd.tolist(), qdd.tolist())
        return tau[0] if single else tau

    def gravity(self, q: Any) -> np.ndarray:
        """c(q) of eq. 52: the torque that holds the arm still."""
        (q,), single = self._states(("q", q))
        z = np.zeros_like(q)
        tau = self._core.inverse_dynamics(q.tolist(), z.tolist(), z.tolist())
        return tau[0] if single else tau

    def fk(self, q: Any) -> np.ndarray:
        """4×4 homogeneous end-effector pose (metres)."""
        qv = as_array("q", q, 1, (self.n_joints,))
        return self._core.fk(qv.tolist())

    def torques(self, trajectory, rate: float = 1000.0):
        """``(t, tau)``: torque (k, N) in N·m along ``trajectory`` sampled at ``rate`` Hz."""
        s = trajectory.sample(rate)
        k = np.pi / 180.0 if trajectory.angle_unit == "deg" else 1.0
        return s.t, self.inverse_dynamics(s.q * k, s.qd * k, s.qdd * k)

    def __reduce__(self):
        return (_rebuild_robot, (self._recipe,))

    def __repr__(self) -> str:
        return f"ocqs.Robot({self.name!r}, {self.n_joints} joints)"


def _rebuild_robot(recipe: Tuple) -> Robot:
    kind = recipe[0]
    if kind == "puma600":
        return puma600(loaded=recipe[1])
    if kind == "spec":
        spec = recipe[1] or {}
        if spec.get("model") == "puma600":
            return puma600(loaded=spec.get("loaded", True))
    raise TaskError(f"robot: cannot rebuild {recipe!r}", field="robot")


def puma600(loaded: bool = True) -> Robot:
    """The PUMA 600 of the paper's Appendix D (``loaded``: link 6 carries the load)."""
    return Robot._wrap(_ocqs.Robot.puma600(bool(loaded)), ("puma600", bool(loaded)))


__all__ = ["Robot", "puma600"]
