"""``plan`` and ``plan_many``: the planners behind one call."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _ocqs
from ._convert import as_array
from .errors import OcqsError, TaskError
from .report import PAPER_TABLE3, PAPER_TIME_AFTER_SEARCH, PAPER_TIME_BEFORE_SEARCH, format_table
from .task import Task
from .trajectory import Trajectory
from .verification import LowerBound, Verification

@dataclass(frozen=True)
class SearchStep:
    """One candidate path of the §III.6 search (the data of the paper's figure 7)."""

    joint: int
    phase: int
    theta_add: float  # in the task's angle unit
    candidate_time: float
    accepted_time: float
    exchanged: int


@dataclass
class PlanResult:
    """What :func:`plan` returns.

    ``duration`` (s), ``trajectory`` (in the task's angle unit), ``table`` (Table 3's columns per
    joint, 0-based ``joint``; ``None`` where a method has no such stage), ``stages`` (total time after
    each stage), ``search_history``, ``verification`` (always :func:`ocqs.verify` of the trajectory),
    ``bounds`` (the floors of the task), ``notes``.
    """

    method: str
    path: str
    duration: float
    trajectory: Trajectory
    table: List[Dict[str, Any]]
    stages: List[Tuple[str, float]]
    search_history: List[SearchStep]
    verification: Verification
    bounds: LowerBound
    notes: List[str] = field(default_factory=list)

    @classmethod
    def _from_dict(cls, d: dict, angle_unit: str, robot: Any = None) -> "PlanResult":
        # the engine's PlanResult through serde; θ_add comes in radians (the engine's unit)
        k = 180.0 / math.pi if angle_unit == "deg" else 1.0
        return cls(
            method=d["method"],
            path=d["path"],
            duration=d["duration"],
            trajectory=Trajectory(d["trajectory"], robot=robot),
            table=[dict(r) for r in d["table"]],
            stages=[tuple(s) for s in d["stages"]],
            search_history=[SearchStep(s["joint"], s["phase"], s["theta_add"] * k, s["candidate_time"],
                                       s["accepted_time"], s["exchanged"]) for s in d["search_history"]],
            verification=Verification._from_dict(d["verification"]),
            bounds=LowerBound._from_dict(d["bounds"]),
            notes=list(d["notes"]),
        )

    @property
    def gap(self) -> float:
        """Percent above the best proven floor for this plan's path mode."""
        return self.bounds.gap(self.duration, self.path)

    def to_markdown(self) -> str:
        parts = [f"**ocqs {self.method}, {self.path} path: {self.duration:.3f} s** "
                 f"({self.gap:.1f} % above the floor {self.bounds.floor(self.path):.3f} s)",
                 "", format_table(self.table, markdown=True), "",
                 f"Verification: {self.verification.summary()}"]
        return "\n".join(parts)

    def _repr_html_(self) -> str:
        import html

        rows = "".join(
            "<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in r.values()) + "</tr>" for r in self.table
        )
        head = "".join(f"<th>{html.escape(k)}</th>" for k in (self.table[0].keys() if self.table else []))
        verdict = "✓ all limits honoured" if self.verification.ok else f"✗ {len(self.verification.violations)} violation(s)"
        return (
            f"<div><b>ocqs {self.method}, {self.path}: {self.duration:.3f} s</b> — {html.escape(verdict)}"
            f"<table><tr>{head}</tr>{rows}</table></div>"
        )

    def __str__(self) -> str:
        floor = self.bounds.floor()
        floors = (f"floors: velocity+acceleration {self.bounds.velocity_acceleration:.3f} s, "
                  f"with jerk {self.bounds.jerk:.3f} s")
        if self.path == "constrained":
            floors += f", constrained path {self.bounds.constrained:.3f} s"
        lines = [
            f"ocqs plan — method {self.method}, {self.path} path",
            f"total time {self.duration:.3f} s; {floors}; gap {self.gap:.1f} %",
            "",
            "Table 3 (ours):",
            format_table(self.table),
        ]
        if self.method == "paper":
            lines += [
                "",
                f"Table 3 (the paper's published figures, for comparison only; {PAPER_TIME_BEFORE_SEARCH} s before "
                f"and {PAPER_TIME_AFTER_SEARCH} s after the search, below the floor {floor:.3f} s):",
                format_table(PAPER_TABLE3, one_based=True),
            ]
        if self.stages:
            lines += ["", "stages: " + ", ".join(f"{n} {t:.3f} s" for n, t in self.stages)]
        lines += ["", "verification: " + self.verification.summary(), str(self.verification)]
        if self.binding:
            shown = self.binding[:_SHOWN_SEGMENTS]
            more = len(self.binding) - len(shown)
            lines += ["binding per segment (joint 0-based, ratio to its limit): " + "; ".join(
                f"{b.segment}: J{b.joint} {b.quantity} {b.ratio:.3f}" for b in shown) + (f"; … {more} more" if more else "")]
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)

    @property
    def binding(self):
        """Per segment (via point i to i + 1), what sets its pace: a list of
        :class:`ocqs.verification.Binding` (segment, joint, quantity, ratio), as the verifier found
        it — the joint and quantity (velocity, acceleration, jerk, torque) with the largest ratio
        to its limit there."""
        return self.verification.binding

    def __repr__(self) -> str:
        return f"ocqs.PlanResult(method={self.method!r}, path={self.path!r}, duration={self.duration:.4f}, ok={self.verification.ok})"


#: How many segments ``str(PlanResult)`` lists in its binding line.
_SHOWN_SEGMENTS = 12

#: The timing options of :func:`plan` (the task file's ``[timing]`` table has the same keys).
TIMING_OPTIONS = ("duration", "min_duration", "via_times", "cycle", "velocity_scaling", "acceleration_scaling",
                  "jerk_scaling")


def _timing(values: Dict[str, Any]) -> Dict[str, Any]:
    """Timing options as the engine takes them (numbers; via_times a list); the engine validates."""
    out: Dict[str, Any] = {}
    for k, v in values.items():
        if v is None:
            continue
        if k == "via_times":
            out[k] = as_array("via_times", v, 1).tolist()
        else:
            out[k] = _number(k, v)
    return out


def _options(method: Optional[str], path: Optional[str], theta_div, tol, quad_divisions, search, corridor,
             torque_rate, timing: Optional[Dict[str, Any]] = None, time_limit=None) -> dict:
    """The options as the engine takes them: Python values converted to its types (numbers,
    integers, bools, nested lists), ``None`` left out. Names, defaults, ranges and the angle unit
    of ``theta_div`` and ``corridor`` (the task's) are the engine's (``OptionValues::resolve``)."""
    out: Dict[str, Any] = {key: v for key, v in (("method", method), ("path", path)) if v is not None}
    for key in ("method", "path"):
        if key in out and not isinstance(out[key], str):
            raise TaskError(f"{key}: must be a name (a string), got {out[key]!r}", field=key)
    for key, v in (("time_limit", time_limit), ("theta_div", theta_div), ("tol", tol), ("torque_rate", torque_rate)):
        if v is not None:
            out[key] = _number(key, v)
    if quad_divisions is not None:
        out["quad_divisions"] = _integer("quad_divisions", quad_divisions)
    if search is not None:
        # a bool, not anything truthy: search="no" must not mean yes
        if not isinstance(search, (bool, np.bool_)):
            raise TaskError(f"search: must be True or False, got {search!r}", field="search")
        out["search"] = bool(search)
    if corridor is not None:
        try:
            c = np.asarray(corridor, dtype=float)
        except (TypeError, ValueError):
            raise TaskError(f"corridor: must be an (N, points, 2) array of numbers, got {type(corridor).__name__}",
                            field="corridor") from None
        if c.ndim != 3 or c.shape[2] != 2:
            raise TaskError(f"corridor: expected shape (joints, end points, 2), got {c.shape}", field="corridor")
        out["corridor"] = c.tolist()
    out.update(_timing(timing or {}))
    return out


#: The widest integer the glue passes on (i128): a larger one is saturated, and the engine
#: rejects it as too large, naming the option.
_INT_RANGE = (-(2**127), 2**127 - 1)


def _integer(name: str, value: Any) -> int:
    """An integer option (an integral float too), else a TaskError naming it; the engine checks its range."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer, float, np.floating)) \
            or not math.isfinite(value) or int(value) != value:
        raise TaskError(f"{name}: must be an integer >= 2, got {value!r}", field=name)
    return min(max(int(value), _INT_RANGE[0]), _INT_RANGE[1])


def _number(name: str, value: Any) -> float:
    """A real number option (the engine checks its range), else a TaskError naming it."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TaskError(f"{name}: must be a number, got {value!r}", field=name)
    return float(value)


def plan(
    task: Task,
    method: Optional[str] = None,
    path: Optional[str] = None,
    *,
    theta_div: Optional[float] = None,
    tol: Optional[float] = None,
    quad_divisions: Optional[int] = None,
    search: Optional[bool] = None,
    corridor: Optional[Any] = None,
    torque_rate: Optional[float] = None,
    duration: Optional[float] = None,
    min_duration: Optional[float] = None,
    via_times: Optional[Any] = None,
    cycle: Optional[float] = None,
    velocity_scaling: Optional[float] = None,
    acceleration_scaling: Optional[float] = None,
    jerk_scaling: Optional[float] = None,
    time_limit: Optional[float] = None,
) -> PlanResult:
    """Plan the fastest trajectory of ``task`` (or one of a given duration, on a control cycle, with
    scaled limits).

    Parameters
    ----------
    method : "strict" (default) | "paper" | "lin1983"
        ``"strict"``: every limit honoured; ``"paper"``: the OCQS procedure as published (its output
        can break the limits, which its ``verification`` then says); ``"lin1983"``: the cubic-spline
        interval scheduling the paper starts from.
    path : "constrained" (default) | "unconstrained"
        Constrained: every joint passes via point i at the same instant (the arm passes the via
        configurations themselves). Unconstrained: each joint passes its own via values in order;
        only start and end coincide.
    theta_div : float, optional
        First search step of §III.6 in the task's angle unit (default 10°).
    tol : float, optional
        Search tolerance of eq. 49 in seconds (default 0.01).
    quad_divisions : int, optional
        l of eq. 36, sub-intervals of each quadratic approximation (default 8, at least 2).
    search : bool, optional
        Run the §III.6 search (default True).
    corridor : (N, points, 2) array, optional
        Per joint and per searched segment end point, a ``[lower, upper]`` band the search keeps to.
    torque_rate : float, optional
        Rate (Hz) of the torque checks (default 1000).
    time_limit : float, optional
        Seconds after which the searches stop and the best plan found so far is returned, verified,
        with a note in ``notes`` (stages without a valid partial result, such as a torque slow-down,
        still finish, so a plan can end a little after the limit). Must be > 0.

    Timing options (keyword-only; each one not given is taken from the task's ``timing``, i.e. a task
    file's ``[timing]`` table):

    duration : float, optional
        Exactly this many seconds, every limit still honoured: the fastest plan played slower
        (uniform time scaling, any method) when every boundary velocity and acceleration is zero;
        with moving boundaries, method "strict" on the unconstrained path re-plans with every joint
        synchronised to it (elsewhere a TaskError). Below the fastest plan: ``InfeasibleError``
        giving that minimum and the proven floor.
    min_duration : float, optional
        At least this many seconds (the fastest plan when it is longer).
    via_times : (n,) array, optional
        The instant of every via point (first 0, increasing): method "strict", path "constrained"
        only (elsewhere a TaskError).
    cycle : float, optional
        Control cycle in seconds (e.g. 0.004): the total is rounded up to a multiple of it (a
        ``duration`` must be one); recorded as ``trajectory.cycle``, and exports then sample on
        its grid by default. A cycle <= 0 or longer than the motion is a TaskError.
    velocity_scaling, acceleration_scaling, jerk_scaling : float in (0, 1], optional
        Factors on the limits, as MoveIt's: the task is planned with scaled limits, and the
        result's ``verification`` and ``bounds`` are those of the scaled limits.

    Returns
    -------
    PlanResult, whose ``verification`` says what the trajectory honours.

    Ctrl-C stops a plan in progress within a fraction of a second (``KeyboardInterrupt``); a stop
    reaches every plan running in the process at that moment.
    """
    if not isinstance(task, Task):
        raise TaskError(f"task: must be an ocqs.Task, got {type(task).__name__}", field="task")
    timing = dict(duration=duration, min_duration=min_duration, via_times=via_times, cycle=cycle,
                  velocity_scaling=velocity_scaling, acceleration_scaling=acceleration_scaling, jerk_scaling=jerk_scaling)
    opts = _options(method, path, theta_div, tol, quad_divisions, search, corridor, torque_rate, timing, time_limit)
    return PlanResult._from_dict(_ocqs.plan(task._core, **opts), task.angle_unit, task.robot)


def plan_many(
    tasks: Sequence[Task],
    method: Optional[str] = None,
    path: Optional[str] = None,
    *,
    errors: str = "raise",
    executor: Any = None,
    **options: Any,
) -> List[Any]:
    """Plan many tasks in parallel (Rust threads, GIL released); result i equals ``plan(tasks[i])``.

    ``errors="raise"`` raises the first failing task's error with its index in the message;
    ``errors="return"`` puts the exception object in its place instead. ``executor``: any
    ``concurrent.futures.Executor`` (e.g. a dask.distributed ``Client``) to spread chunks of tasks
    over processes or machines.
    """
    tasks = list(tasks)
    if errors not in ("raise", "return"):
        raise TaskError(f"errors: must be 'raise' or 'return', got {errors!r}", field="errors")
    for i, t in enumerate(tasks):
        if not isinstance(t, Task):
            raise TaskError(f"tasks[{i}]: must be an ocqs.Task, got {type(t).__name__}", field="tasks", via_point=None)
    if not tasks:
        return []
    if executor is not None:
        chunks = _chunks(len(tasks), 4 * _workers(executor))
        futures = [executor.submit(plan_many, tasks[a:b], method, path, errors="return", **options) for a, b in chunks]
        results: List[Any] = []
        for (a, b), f in zip(chunks, futures):
            try:
                results.extend(f.result())
            except Exception as exc:  # the executor lost the chunk (a dead worker, a pickling error)
                err = OcqsError(
                    f"tasks[{a}:{b}]: the executor failed on these tasks: {type(exc).__name__}: {exc}",
                    field="tasks", via_point=None)
                err.__cause__ = exc
                results.extend([err] * (b - a))
    else:
        args = _opt_args(options)
        timing = {k: args.pop(k) for k in TIMING_OPTIONS}
        opts = _options(method, path, **args, timing=timing)
        raw = _ocqs.plan_many([t._core for t in tasks], **opts)
        results = [r if isinstance(r, BaseException) else PlanResult._from_dict(r, t.angle_unit, t.robot)
                   for r, t in zip(raw, tasks)]
    if errors == "raise":
        for i, r in enumerate(results):
            if isinstance(r, OcqsError) and str(r).startswith("tasks["):
                raise r  # already names its tasks (a chunk the executor lost)
            if isinstance(r, OcqsError):
                raise type(r)(f"tasks[{i}]: {r}", field=r.field, joint=r.joint, via_point=r.via_point) from r
            if isinstance(r, BaseException):
                raise r
    return results


def _opt_args(options: Dict[str, Any]) -> Dict[str, Any]:
    known = ("theta_div", "tol", "quad_divisions", "search", "corridor", "torque_rate", "time_limit") + TIMING_OPTIONS
    for k in options:
        if k not in known:
            raise TaskError(f"{k}: unknown option; expected one of {', '.join(known)}", field=k)
    return {k: options.get(k) for k in known}


def _workers(executor: Any) -> int:
    """How many workers an executor has: concurrent.futures pools and dask Clients both answer."""
    n = getattr(executor, "_max_workers", None)
    if not n and hasattr(executor, "nthreads"):
        try:
            n = sum(executor.nthreads().values())
        except Exception:  # pragma: no cover - a client that cannot answer
            n = None
    return max(1, int(n or os.cpu_count() or 1))


def _chunks(n: int, parts: int) -> List[Tuple[int, int]]:
    size = max(1, math.ceil(n / parts))
    return [(a, min(n, a + size)) for a in range(0, n, size)]


__all__ = ["plan", "plan_many", "PlanResult", "SearchStep"]
