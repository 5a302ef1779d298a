"""Adapters that run the peer planners on an ocqs.Task and hand back an exact ocqs.Trajectory, so
that every method is judged by the same verifier.

* toppra: time-optimal path parametrisation of a cubic spline path through the via points, under
  velocity and acceleration limits (and torque through its inverse-dynamics constraint when the task
  has a robot). No jerk limit exists in toppra. Its output is a scipy CubicSpline in time: converted
  exactly.
* ruckig (open-source version): no intermediate waypoints, so the motion stops at every via point;
  each segment is one time-synchronised jerk-limited move. Its profiles are constant-jerk phases:
  converted exactly into cubic pieces.
"""

from __future__ import annotations

import math
import time
from typing import Optional, Tuple

import numpy as np

import ocqs


class Missing(RuntimeError):
    """A peer is not installed."""


def _radians(task: ocqs.Task):
    k = math.pi / 180.0 if task.angle_unit == "deg" else 1.0
    L = task.limits
    return (task.via_points * k, L.velocity * k, L.acceleration * k, L.jerk * k)


def toppra_plan(task: ocqs.Task, torque: bool = True) -> Tuple[ocqs.Trajectory, float]:
    """(trajectory in the task's unit, planning seconds)."""
    try:
        import toppra as ta
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError as exc:  # pragma: no cover - depends on the bench extra
        raise Missing("toppra is not installed (pip install 'ocqs[bench]')") from exc
    ta.setup_logging("WARNING")
    q, v, a, _ = _radians(task)
    t0 = time.perf_counter()
    # path parameter: cumulative chord length of the via points, normalised to [0, 1]
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    ss = chord / chord[-1] if chord[-1] > 0 else np.linspace(0, 1, len(q))
    path = ta.SplineInterpolator(ss, q)
    cons = [constraint.JointVelocityConstraint(np.column_stack([-v, v])),
            constraint.JointAccelerationConstraint(np.column_stack([-a, a]))]
    if torque and task.robot is not None and task.limits.torque is not None:
        robot = task.robot
        lim = np.asarray(task.limits.torque, dtype=float)
        cons.append(constraint.JointTorqueConstraint(
            lambda qq, qd, qdd: robot.inverse_dynamics(qq, qd, qdd), np.column_stack([-lim, lim]), np.zeros(len(lim))))
    inst = algo.TOPPRA(cons, path, gridpoints=np.linspace(0, 1, 401), parametrizer="ParametrizeSpline")
    jt = inst.compute_trajectory()
    elapsed = time.perf_counter() - t0
    if jt is None:
        raise RuntimeError("toppra found no parametrisation")
    cs = jt.cspl
    x = cs.x - cs.x[0]
    k = 180.0 / math.pi if task.angle_unit == "deg" else 1.0
    pieces = [(x, cs.c[:, :, j] * k) for j in range(task.n_joints)]
    return ocqs.Trajectory.from_ppoly(pieces, angle_unit=task.angle_unit), elapsed


def ruckig_plan(task: ocqs.Task) -> Tuple[ocqs.Trajectory, float]:
    """Stop at every via point: one synchronised rest-to-rest ruckig move per segment."""
    try:
        from ruckig import InputParameter, Result, Ruckig, Trajectory
    except ImportError as exc:  # pragma: no cover
        raise Missing("ruckig is not installed (pip install 'ocqs[bench]')") from exc
    q, v, a, j = _radians(task)
    n, N = q.shape
    t0 = time.perf_counter()
    otg = Ruckig(N)
    breaks = [[0.0] for _ in range(N)]
    coeffs = [[] for _ in range(N)]
    via_times = [0.0]
    start = 0.0
    for i in range(n - 1):
        inp = InputParameter(N)
        inp.current_position = q[i].tolist()
        inp.target_position = q[i + 1].tolist()
        inp.current_velocity = [0.0] * N
        inp.target_velocity = [0.0] * N
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = v.tolist(), a.tolist(), j.tolist()
        tr = Trajectory(N)
        res = otg.calculate(inp, tr)
        if res not in (Result.Working, Result.Finished):
            raise RuntimeError(f"ruckig failed on segment {i}: {res}")
        for d in range(N):
            pr = tr.profiles[0][d]
            t = start
            # from rest no brake pre-phase is needed; the seven phases are constant jerk
            for k in range(7):
                h = pr.t[k]
                if h <= 1e-15:
                    continue
                coeffs[d].append([pr.p[k], pr.v[k], pr.a[k] / 2.0, pr.j[k] / 6.0])
                t += h
                breaks[d].append(t)
            end = start + tr.duration
            if end - t > 1e-12 or t == start:
                # the DOF arrived early (or does not move): it rests at its target
                coeffs[d].append([float(q[i + 1][d]), 0.0, 0.0, 0.0])
                breaks[d].append(end)
            else:
                breaks[d][-1] = end  # synchronised: every DOF ends the segment together
        start += tr.duration
        via_times.append(start)
    elapsed = time.perf_counter() - t0
    k = 180.0 / math.pi if task.angle_unit == "deg" else 1.0
    pieces = []
    for d in range(N):
        c = np.array(coeffs[d]) * k  # (pieces, 4) ascending
        pieces.append((np.array(breaks[d]), c[:, ::-1].T))
    vt = np.repeat(np.array(via_times)[:, None], N, axis=1)
    return ocqs.Trajectory.from_ppoly(pieces, angle_unit=task.angle_unit, via_times=vt), elapsed
