"""The independent verifier and the lower bounds on the time, as Python objects."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, NamedTuple, Optional

import numpy as np

from . import _ocqs

QUANTITIES = ("position", "velocity", "acceleration", "jerk", "torque", "via_point", "boundary")


class Violation(NamedTuple):
    """One broken limit: joint (0-based), quantity, time (s), value and limit (task units; N·m)."""

    joint: int
    quantity: str
    time: float
    value: float
    limit: float
    #: the via point a ``via_point`` violation concerns (None for the others)
    via_point: Optional[int] = None


class Binding(NamedTuple):
    """What sets the pace of one segment (via point ``segment`` to ``segment + 1``): the joint
    (0-based) and quantity ("velocity", "acceleration", "jerk" or "torque") with the largest
    |value| / limit there, and that ratio (1: the limit is reached)."""

    segment: int
    joint: int
    quantity: str
    ratio: float


@dataclass(frozen=True)
class Verification:
    """What a trajectory honours. ``ok`` is True when there is no violation; ``max_ratio`` maps each
    checked quantity to the max over joints and time of |value| / limit (inf for a jump; for a
    ``[lower, upper]`` range, value / the bound on its side). A violation's ``limit`` is the
    magnitude, or for a range the bound crossed (signed)."""

    ok: bool
    violations: List[Violation] = field(default_factory=list)
    max_ratio: Dict[str, float] = field(default_factory=dict)
    #: (n, N) instants at which each joint was found passing each via point (NaN where it never did)
    passages: Optional[np.ndarray] = None
    #: per segment, the limit closest to binding there (:class:`Binding`)
    binding: List[Binding] = field(default_factory=list)
    _text: str = field(default="", repr=False)

    @classmethod
    def _from_dict(cls, d: dict) -> "Verification":
        """From the engine's ``Verification`` through serde (plus ``text``, its table)."""
        return cls(ok=d["ok"],
                   violations=[Violation(v["joint"], v["quantity"], v["time"], v["value"], v["limit"], v.get("via_point"))
                               for v in d["violations"]],
                   max_ratio=dict(d["max_ratio"]),
                   passages=np.array(d["passages"], dtype=float),
                   binding=[Binding(b["segment"], b["joint"], b["quantity"], b["ratio"]) for b in d["binding"]],
                   _text=d["text"])

    def __bool__(self) -> bool:  # pragma: no cover - explicit is better; kept for `if v:` readers
        return self.ok

    def summary(self) -> str:
        """One line: the verdict and the worst ratios."""
        worst = ", ".join(f"{q} {_fmt_ratio(r)}" for q, r in self.max_ratio.items())
        verdict = "all limits honoured" if self.ok else f"{len(self.violations)} violation(s)"
        return f"{verdict} (max value/limit: {worst})"

    def __str__(self) -> str:
        """The engine's table: per quantity the worst ratio, where, and the verdict; then the first
        violations."""
        return self._text or self.summary()


def _fmt_ratio(r: float) -> str:
    return "inf (jump)" if math.isinf(r) else f"{r:.4f}"


@dataclass(frozen=True)
class LowerBound:
    """Proven floors on the total time (seconds).

    ``velocity_acceleration``: exact floor from velocity and acceleration limits alone.
    ``jerk``: a floor that includes jerk limits (both path modes). ``per_joint``: dict of (N,)
    arrays for both. ``constrained``: a floor for the constrained path mode (all joints at via
    point i at one instant; ``>= jerk``), from cutting the task at the via points
    ``constrained_cuts`` (0-based, first and last included).
    """

    velocity_acceleration: float
    jerk: float
    per_joint: Dict[str, np.ndarray]
    constrained: float = float("nan")
    constrained_cuts: tuple = ()

    @classmethod
    def _from_dict(cls, d: dict) -> "LowerBound":
        """From the engine's ``LowerBound`` through serde."""
        return cls(
            velocity_acceleration=d["velocity_acceleration"],
            jerk=d["jerk"],
            per_joint={
                "velocity_acceleration": np.asarray(d["per_joint_velocity_acceleration"], dtype=float),
                "jerk": np.asarray(d["per_joint_jerk"], dtype=float),
            },
            constrained=d["constrained"],
            constrained_cuts=tuple(d["constrained_cuts"]),
        )

    def _engine(self) -> dict:
        """These floors as the engine's ``LowerBound`` reads them (serde field names)."""
        return dict(
            velocity_acceleration=float(self.velocity_acceleration),
            jerk=float(self.jerk),
            per_joint_velocity_acceleration=[float(x) for x in self.per_joint.get("velocity_acceleration", ())],
            per_joint_jerk=[float(x) for x in self.per_joint.get("jerk", ())],
            constrained=float(self.constrained),
            constrained_cuts=[int(i) for i in self.constrained_cuts],
        )

    def floor(self, path: str = "unconstrained") -> float:
        """The best proven floor for ``path`` ("unconstrained" or "constrained"), seconds: the larger
        of the two joint floors, and for "constrained" the constrained floor too (the engine's
        ``LowerBound::floor``)."""
        return _ocqs.lower_bound_floor(self._engine(), path)

    def gap(self, duration: float, path: str = "unconstrained") -> float:
        """How far ``duration`` is above the best floor for ``path``, in percent (NaN when the floor
        is 0; the engine's ``LowerBound::gap``)."""
        return _ocqs.lower_bound_gap(self._engine(), float(duration), path)

    def __str__(self) -> str:
        return (
            f"floor (velocity+acceleration, exact): {self.velocity_acceleration:.3f} s\n"
            f"floor (with jerk):                    {self.jerk:.3f} s\n"
            f"floor (constrained path):             {self.constrained:.3f} s"
        )


def verify(trajectory, task, path: Optional[str] = None, torque_rate: Optional[float] = None) -> Verification:
    """Check ``trajectory`` against every limit of ``task``, exactly on every piece.

    Position range, velocity, acceleration and jerk (an acceleration jump is a jerk violation with
    value inf), via points passed in order (``path="constrained"``: all joints at via point i at one
    instant; default ``"unconstrained"``), boundary velocities and accelerations, and torque when the
    task has a robot and torque limits (sampled at ``torque_rate`` Hz with refinement around peaks;
    default the engine's ``DEFAULT_TORQUE_RATE``, 1000 Hz). ``None`` takes the engine's default.
    """
    from .task import Task
    from .trajectory import Trajectory
    from .errors import TaskError
    from .planning import _number

    if not isinstance(trajectory, Trajectory):
        raise TaskError(f"trajectory: must be an ocqs.Trajectory, got {type(trajectory).__name__}", field="trajectory")
    if not isinstance(task, Task):
        raise TaskError(f"task: must be an ocqs.Task, got {type(task).__name__}", field="task")
    if path is not None and not isinstance(path, str):
        raise TaskError(f"path: must be a name (a string), got {path!r}", field="path")
    rate = None if torque_rate is None else _number("torque_rate", torque_rate)
    return Verification._from_dict(_ocqs.verify(trajectory._core, task._core, path, rate))


def lower_bound(task) -> LowerBound:
    """Proven lower bounds on the time any trajectory of ``task`` can take (both path modes)."""
    from .task import Task
    from .errors import TaskError

    if not isinstance(task, Task):
        raise TaskError(f"task: must be an ocqs.Task, got {type(task).__name__}", field="task")
    return LowerBound._from_dict(_ocqs.lower_bound(task._core))


__all__ = ["Violation", "Verification", "LowerBound", "verify", "lower_bound"]
