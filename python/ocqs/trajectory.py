"""The trajectory type every planner returns: per joint a piecewise polynomial of degree ≤ 3."""

from __future__ import annotations

import os
from typing import Any, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import _ocqs
from ._convert import as_array
from ._io import atomic_write_text
from .errors import TaskError


#: The largest integer the engine's ``usize`` holds (64-bit platforms).
_USIZE_MAX = 2**64 - 1


class Sample(NamedTuple):
    """Samples at a fixed rate: ``t`` (k,), and (k, N) position, velocity, acceleration, jerk."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray


class Trajectory:
    """A joint trajectory: per joint a piecewise cubic with its own breaks, all on [0, duration].

    Call it to evaluate: ``traj(t, order=0)`` gives position (order 0), velocity (1), acceleration
    (2) or jerk (3) in the trajectory's ``angle_unit``; a scalar ``t`` gives (N,), an array (k,)
    gives (k, N). Times outside [0, duration] raise ``ValueError`` (an ``ocqs.TaskError``).
    """

    __slots__ = ("_core", "_robot")

    def __init__(self, core: "_ocqs.Trajectory", robot: Any = None) -> None:
        if not isinstance(core, _ocqs.Trajectory):
            raise TypeError("use Trajectory.from_ppoly / from_json, or get one from ocqs.plan")
        self._core = core
        # the robot of the task it was planned for (efforts and joint names of the ROS export)
        self._robot = robot

    # -- shape ------------------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        return self._core.duration

    @property
    def n_joints(self) -> int:
        return self._core.n_joints

    @property
    def angle_unit(self) -> str:
        return self._core.angle_unit

    @property
    def cycle(self) -> Optional[float]:
        """The control cycle (s) the plan was made for (``plan(..., cycle=dt)``), else None: the
        duration is then a multiple of it, and exports sample on its grid by default."""
        return self._core.cycle

    @property
    def robot(self):
        """The robot of the task this trajectory was planned for (``None`` when there was none)."""
        return self._robot

    @property
    def via_times(self) -> np.ndarray:
        """(n, N): when joint j passes via point i (rows equal on a constrained path)."""
        return self._core.via_times

    # -- evaluation -------------------------------------------------------------------------------
    def __call__(self, t: Any, order: int = 0) -> np.ndarray:
        # a non-negative integer is what the engine's usize takes; it checks order <= 3 itself
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 0:
            raise TaskError(f"order: must be 0, 1, 2 or 3, got {order!r}", field="order")
        try:
            arr = np.asarray(t, dtype=np.float64)
        except (TypeError, ValueError):
            raise TaskError(f"t: must be a number or a 1-D array of numbers, got {type(t).__name__}", field="t") from None
        order = min(int(order), _USIZE_MAX)  # saturated: the engine rejects it as above 3
        if arr.ndim == 0:
            return self._core.eval(arr.reshape(1), order)[0]
        if arr.ndim != 1:
            raise TaskError(f"t: must be a number or a 1-D array, got shape {arr.shape}", field="t")
        return self._core.eval(np.ascontiguousarray(arr), order)

    def sample_times(self, rate: Optional[float] = None) -> np.ndarray:
        """Times at ``rate`` Hz from 0 to the duration (the end always included); with no rate, the
        grid ``i · cycle`` of a plan made on a control cycle (else a TaskError)."""
        if rate is not None:
            if isinstance(rate, (bool, np.bool_)) or not isinstance(rate, (int, float, np.integer, np.floating)):
                raise TaskError(f"rate: must be a number of Hz, got {rate!r}", field="rate")
            return self._core.sample_times(float(rate))
        return self._core.cycle_times()

    def sample(self, rate: Optional[float] = None) -> Sample:
        """Samples at ``rate`` Hz from 0 to the duration (the end time always included); with no
        rate, on the control-cycle grid of a plan made with ``cycle=``."""
        t = self.sample_times(rate)
        return Sample(t, *(self._core.eval(t, k) for k in range(4)))

    # -- pieces -----------------------------------------------------------------------------------
    def to_ppoly(self) -> List[Tuple[np.ndarray, np.ndarray]]:
        """Per joint ``(breaks (k+1,), coeffs (4, k))`` in scipy.interpolate.PPoly's convention
        (``coeffs[m, i]`` multiplies ``(t - breaks[i])**(3 - m)``); ``PPoly(c, x)`` reproduces it."""
        return [(b, np.ascontiguousarray(c[:, ::-1].T)) for b, c in self._core.pieces()]

    @classmethod
    def from_ppoly(
        cls,
        pieces: Sequence[Any],
        angle_unit: str = "rad",
        via_times: Optional[Any] = None,
    ) -> "Trajectory":
        """Build from per-joint ``(breaks, coeffs)`` pairs in PPoly's convention, or PPoly objects.

        Coefficient arrays of order below 4 are padded; higher orders must have zero leading rows.
        Every joint must start at 0 and all must end at the same time.
        """
        out = []
        for j, p in enumerate(pieces):
            if hasattr(p, "x") and hasattr(p, "c"):
                breaks, coeffs = p.x, p.c
            else:
                try:
                    breaks, coeffs = p
                except (TypeError, ValueError):
                    raise TaskError(f"pieces[{j}]: must be (breaks, coeffs) or a PPoly", field="pieces", joint=j) from None
            b = as_array(f"pieces[{j}].breaks", breaks, 1)
            c = np.array(coeffs, dtype=np.float64)
            if c.ndim != 2 or c.shape[1] != b.size - 1:
                raise TaskError(
                    f"pieces[{j}].coeffs: expected shape (order, {b.size - 1}), got {c.shape}", field="pieces", joint=j
                )
            if c.shape[0] > 4:
                if np.any(c[: c.shape[0] - 4] != 0):
                    raise TaskError(f"pieces[{j}]: degree above 3 is not supported", field="pieces", joint=j)
                c = c[c.shape[0] - 4 :]
            if c.shape[0] < 4:
                c = np.vstack([np.zeros((4 - c.shape[0], c.shape[1])), c])
            asc = c[::-1].T  # (k, 4), ascending powers
            out.append((b.tolist(), asc.tolist()))
        vt = None if via_times is None else as_array("via_times", via_times, 2).tolist()
        return cls(_ocqs.Trajectory.from_pieces(out, angle_unit, vt))

    def to_unit(self, angle_unit: str) -> "Trajectory":
        """The same motion with angles in ``"rad"`` or ``"deg"``."""
        return Trajectory(self._core.to_unit(angle_unit), robot=self._robot)

    # -- files ------------------------------------------------------------------------------------
    def to_json(self) -> str:
        """Lossless JSON (every float as its shortest round-trip decimal)."""
        return self._core.to_json()

    @classmethod
    def from_json(cls, text: str) -> "Trajectory":
        return cls(_ocqs.Trajectory.from_json(text))

    def save(self, path: "str | os.PathLike[str]") -> None:
        """Write :meth:`to_json` to ``path`` atomically (a temp file renamed into place)."""
        atomic_write_text(path, self.to_json())

    @classmethod
    def load(cls, path: "str | os.PathLike[str]") -> "Trajectory":
        """Read a file written by :meth:`save`. An unreadable file, or one that is not UTF-8 JSON
        of a trajectory, raises :class:`ocqs.TaskError` naming the path."""
        name = os.fspath(path)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as exc:
            raise TaskError(f"{name}: cannot read trajectory file: {exc.strerror}", field=name) from None
        except UnicodeDecodeError as exc:
            raise TaskError(
                f"{name}: not a trajectory file (not UTF-8 text: byte {exc.start} is {exc.object[exc.start]:#04x})",
                field=name,
            ) from None
        try:
            return cls.from_json(text)
        except TaskError as exc:
            raise TaskError(f"{name}: not a trajectory file: {exc}", field=name) from None

    # -- exports (see ocqs.export) -----------------------------------------------------------------
    def to_csv(self, path: "str | os.PathLike[str]", rate: Optional[float] = None) -> None:
        """Samples at ``rate`` Hz as CSV (t, q, qd, qdd, qddd per joint; header with units); with no
        rate, on the control-cycle grid of a plan made with ``cycle=``."""
        from .export import write_csv

        write_csv(self, path, rate)

    def to_npz(self, path: "str | os.PathLike[str]", rate: Optional[float] = None) -> None:
        """Samples and exact pieces in one .npz (no rate: the control-cycle grid)."""
        from .export import write_npz

        write_npz(self, path, rate)

    def to_joint_trajectory(
        self,
        joint_names: Optional[Sequence[str]] = None,
        rate: Optional[float] = None,
        frame_id: str = "",
        *,
        robot: Any = None,
    ) -> dict:
        """A ROS 2 ``trajectory_msgs/msg/JointTrajectory`` as a dict with every field of the
        message: ``header {stamp {sec, nanosec}, frame_id}``, ``joint_names``, ``points`` of
        ``positions``, ``velocities``, ``accelerations``, ``effort`` and ``time_from_start {sec,
        nanosec}``. Always SI (radians, rad/s, rad/s², N·m), whatever the angle unit.

        ``joint_names``: default the robot's (the URDF's names for a URDF robot), else
        ``joint_1`` … ``joint_N``; a list of the wrong length is a TaskError. ``rate`` (Hz): default
        the control cycle of a plan made with ``cycle=``, else 100 Hz. ``effort``: the torques of
        ``robot`` (default: the robot of the task it was planned for) by inverse dynamics at every
        point, empty without a robot. :func:`ocqs.export.joint_trajectory_yaml` writes it in the
        syntax ``ros2 topic pub`` takes."""
        from .export import to_joint_trajectory

        return to_joint_trajectory(self, joint_names=joint_names, rate=rate, frame_id=frame_id,
                                   robot=self._robot if robot is None else robot)

    def plot(self, task=None, verification=None, **kw):
        """A matplotlib Figure of position, velocity, acceleration and jerk per joint, with the
        task's limits drawn and violations marked."""
        from .plots import plot_trajectory

        return plot_trajectory(self, task, verification=verification, **kw)

    # -- python protocol --------------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        return isinstance(other, Trajectory) and self._core == other._core

    def __reduce__(self):
        return (_rebuild_trajectory, (self.to_json(), self._robot))

    def __repr__(self) -> str:
        pieces = sum(len(b) - 1 for b, _ in self._core.pieces())
        return (
            f"ocqs.Trajectory(duration={self.duration:.4f} s, {self.n_joints} joints, "
            f"{pieces} pieces, angle_unit={self.angle_unit!r})"
        )


def _rebuild_trajectory(text: str, robot: Any = None) -> Trajectory:
    return Trajectory(_ocqs.Trajectory.from_json(text), robot=robot)


__all__ = ["Trajectory", "Sample"]
