"""Planning time of a torque-binding plan against its peers, in one process (issue 14, item 4).

The paper's PUMA 600 task (Tables 1-2, Appendix D's robot with the loaded link 6) with one
joint's torque limit lowered until it binds (default joint 1 at 3 N·m): `ocqs.plan` with its
defaults (strict, constrained; the torque-aware design and the verification with torque), then
ruckig's stop-and-go plan and toppra (with its torque constraint) of the same task. Absolute
times vary between machines and hours; the ratios are the figure.

    python benches/torque_speed.py [--joint 1] [--limit 3.0] [--repeat 2]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import ocqs  # noqa: E402
import peers  # noqa: E402


def binding_task(joint: int, limit: float) -> ocqs.Task:
    """The PUMA task with joint `joint` (1-based) held to `limit` N·m."""
    p = ocqs.examples.puma600()
    torque = np.array(p.limits.torque, dtype=float)
    torque[joint - 1] = limit
    lim = p.limits
    return ocqs.Task(p.via_points, velocity=lim.velocity, acceleration=lim.acceleration, jerk=lim.jerk,
                     position=lim.position, torque=torque, robot=p.robot, angle_unit=p.angle_unit)


def timed(fn, repeat: int):
    """(median seconds, last result) of `repeat` calls."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--joint", type=int, default=1)
    ap.add_argument("--limit", type=float, default=3.0)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    task = binding_task(args.joint, args.limit)
    t_ocqs, res = timed(lambda: ocqs.plan(task), args.repeat)
    print(f"ocqs plan (strict, constrained): {t_ocqs * 1e3:.0f} ms, {res.duration:.4f} s, "
          f"verified with torque: {res.verification.ok}")
    for name, fn in (("ruckig stop-and-go", peers.ruckig_plan), ("toppra with torque", peers.toppra_plan)):
        try:
            runs = [fn(task) for _ in range(max(args.repeat, 5))]
        except Exception as exc:  # a peer that is not installed or fails on the task
            print(f"{name}: {type(exc).__name__}: {exc}")
            continue
        t_peer = statistics.median(dt for _, dt in runs)
        traj = runs[-1][0]
        ok = ocqs.verify(traj, task, path="constrained").ok
        print(f"{name}: {t_peer * 1e3:.3f} ms, {traj.duration:.3f} s, verified: {ok}; "
              f"ocqs / {name.split()[0]} = {t_ocqs / t_peer:.0f}x")


if __name__ == "__main__":
    main()
