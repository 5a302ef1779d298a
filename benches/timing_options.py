"""Measurements behind docs/timing.md: how often each timing option gives a verified plan on random
tasks, what a control cycle costs on the constrained path, and how much longer than the winning
design's via instants the fixed-durations solve needs.

    python benches/timing_options.py outcomes 200      # 200 tasks, half with moving boundaries
    python benches/timing_options.py cycle-cost 60
    python benches/timing_options.py growth 25
"""

import collections
import sys
import time

import numpy as np

import ocqs


def random_task(rng, moving=False):
    """1–6 joints, 2–7 via points on a 1e-4 rad grid in [-3, 3], limits 0.1–10 (log-uniform)."""
    nj, nv = rng.integers(1, 7), rng.integers(2, 8)
    via = np.round(rng.uniform(-3, 3, (nv, nj)), 4)
    v, a, j = (10 ** rng.uniform(-1, 1, nj) for _ in range(3))
    kw = {}
    if moving:
        kw = dict(start_velocity=rng.uniform(-0.5, 0.5, nj) * v, end_velocity=rng.uniform(-0.5, 0.5, nj) * v,
                  start_acceleration=rng.uniform(-0.3, 0.3, nj) * a, end_acceleration=rng.uniform(-0.3, 0.3, nj) * a)
    return ocqs.Task(via, velocity=v, acceleration=a, jerk=j, **kw)


def outcomes(n, seed=1):
    rng = np.random.default_rng(seed)
    count = collections.Counter()
    for i in range(n):
        moving = i % 2 == 1
        t = random_task(rng, moving)
        for path in ("unconstrained", "constrained"):
            try:
                base = ocqs.plan(t, method="strict", path=path)
            except ocqs.OcqsError:
                count[(path, moving, "no fastest plan")] += 1
                continue
            for name, kw in (("duration x1.5", dict(duration=1.5 * base.duration)), ("cycle 4 ms", dict(cycle=0.004))):
                if kw.get("cycle", 0) > base.duration:
                    continue
                try:
                    r = ocqs.plan(t, method="strict", path=path, **kw)
                    count[(path, moving, name, "verified" if r.verification.ok else "NOT VERIFIED")] += 1
                except ocqs.InfeasibleError as e:
                    count[(path, moving, name, f"Infeasible ({e.field})")] += 1
    for k in sorted(count, key=str):
        print(k, count[k])


def cycle_cost(n, seed=7):
    rng = np.random.default_rng(seed)
    rel, ratio = [], []
    for _ in range(n):
        t = random_task(rng)
        t0 = time.perf_counter()
        base = ocqs.plan(t, method="strict", path="constrained")
        t1 = time.perf_counter()
        r = ocqs.plan(t, method="strict", path="constrained", cycle=0.004)
        t2 = time.perf_counter()
        rel.append(100 * (r.duration - base.duration) / base.duration)
        ratio.append((t2 - t1) / (t1 - t0))
    rel = np.array(rel)
    print(f"constrained, 4 ms cycle, {n} tasks at rest: total longer than the fastest by median {np.median(rel):.3f} %, "
          f"p90 {np.percentile(rel, 90):.3f} %, max {rel.max():.3f} %; planning time / fastest plan's: median "
          f"{np.median(ratio):.2f}")


def growth(n, seed=5):
    """The least factor on the winning design's via instants at which the fixed-durations solve
    (through `via_times`) finds a motion."""
    rng = np.random.default_rng(seed)
    count = collections.Counter()
    for _ in range(n):
        t = random_task(rng)
        base = ocqs.plan(t, method="strict", path="constrained")
        inst = base.trajectory.via_times[:, 0]
        if np.any(np.diff(inst) <= 0):
            count["zero-length segment"] += 1
            continue
        found = None
        for g in (1.0, 1.001, 1.003, 1.01, 1.03, 1.1, 1.3):
            try:
                ocqs.plan(t, method="strict", path="constrained", via_times=inst * g)
                found = g
                break
            except ocqs.InfeasibleError:
                pass
        count[found] += 1
    print(dict(sorted(count.items(), key=str)))


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "outcomes"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    {"outcomes": outcomes, "cycle-cost": cycle_cost, "growth": growth}[what](n)
