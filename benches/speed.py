"""Python-side speed, measured (never asserted in tests):

    python benches/speed.py [--quick]

* evaluating a 6-joint trajectory at 10^5 times;
* one plan per method on the paper's case (planning + verification, as ``ocqs.plan`` returns it);
* ``plan_many`` against a Python loop over ``plan`` (both cores);
* RNEA per state against pinocchio's C++ through its Python binding, per state, and batched;
* torque along the PUMA trajectory at 1 kHz;
* cost against the number of via points (8 → 10^4) and joints (1 → 12), with peak memory;
* the default planner (strict, constrained) against ruckig's stop-and-go plan and toppra on the
  same tasks in the same process, as ratios (absolute speed varies up to 5× between machines and
  hours; the ratios much less): PUMA 600 and random 6-joint tasks of 8 → 1000 via points, each
  ocqs plan in a fresh subprocess so that its peak memory is its own.

    python benches/speed.py --constrained-only    # just the last part (minutes; 1000 via points ~1 min)

Writes benches/results/speed.md and speed.json (constrained_speed.md / .json for the last part).
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import resource
import statistics
import sys
import time

import numpy as np

import ocqs

OUT = pathlib.Path(__file__).resolve().parent / "results"


def timeit(fn, repeat=7, number=1):
    best = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best.append((time.perf_counter() - t0) / number)
    return statistics.median(best)


def random_task(rng, n_via, n_joints=6):
    lim = lambda lo, hi: rng.uniform(lo, hi, n_joints)  # noqa: E731
    via = np.cumsum(rng.normal(scale=30.0, size=(n_via, n_joints)), axis=0)
    return ocqs.Task(via, velocity=lim(60, 150), acceleration=lim(40, 90), jerk=lim(50, 80), angle_unit="deg")


_CHILD = """
import json, resource, sys, time
import numpy as np, ocqs
sys.path.insert(0, {bench!r})
from speed import bench_task
task = bench_task({n}, {seed}, {kinematic})
times = []
for _ in range({repeat}):
    t0 = time.perf_counter()
    res = ocqs.plan(task)
    times.append(time.perf_counter() - t0)
print(json.dumps(dict(ms=1e3 * sorted(times)[len(times) // 2], duration=res.duration, ok=res.verification.ok,
                      notes=res.notes, peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)))
"""


def puma_kinematic() -> ocqs.Task:
    """The paper's PUMA 600 case without its robot: kinematic limits only."""
    p = ocqs.examples.puma600()
    return ocqs.Task(p.via_points, velocity=p.limits.velocity, acceleration=p.limits.acceleration,
                     jerk=p.limits.jerk, position=p.limits.position, angle_unit="deg")


def bench_task(n: int, seed: int, kinematic: bool) -> ocqs.Task:
    """n = 0: the PUMA 600 case (kinematic or with its torque limits); else a seeded random task."""
    if n == 0:
        return puma_kinematic() if kinematic else ocqs.examples.puma600()
    return random_task(np.random.default_rng(seed), n)


def _ocqs_in_child(n: int, seed: int, repeat: int, kinematic: bool = False) -> dict:
    """ocqs.plan(task) (the defaults: strict, constrained) in a fresh interpreter: its time and peak memory."""
    import subprocess

    code = _CHILD.format(bench=str(pathlib.Path(__file__).resolve().parent), n=n, seed=seed, repeat=repeat,
                         kinematic=kinematic)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def constrained_vs_peers(quick: bool) -> dict:
    """The default planner against ruckig (stop at every via point) and toppra, same tasks, same machine."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import peers

    rows = []
    cases = [("PUMA 600, kinematic", 0, True), ("PUMA 600, torque (Appendix D)", 0, False)]
    cases += [(f"random, {n} via points", n, False) for n in ([8, 32, 100] if quick else [8, 32, 100, 316, 1000])]
    for name, n, kin in cases:
        repeat = 5 if n <= 32 else (3 if n <= 100 else 1)
        o = _ocqs_in_child(n, 7, repeat, kin)
        task = bench_task(n, 7, kin)
        row = dict(case=name, n_via=task.n_via, ocqs_ms=o["ms"], ocqs_s=o["duration"], ocqs_ok=o["ok"],
                   peak_mb=o["peak_mb"], notes=o["notes"])
        for peer, fn in (("ruckig", peers.ruckig_plan), ("toppra", peers.toppra_plan)):
            try:
                ts, tr = [], None
                for _ in range(max(repeat, 3)):
                    tr, dt = fn(task)
                    ts.append(dt)
                row[f"{peer}_ms"] = 1e3 * statistics.median(ts)
                row[f"{peer}_s"] = tr.duration
                row[f"{peer}_ok"] = ocqs.verify(tr, task, path="constrained").ok
            except Exception as exc:  # a peer that is not installed or fails on the task
                row[f"{peer}_ms"] = float("nan")
                row[f"{peer}_error"] = f"{type(exc).__name__}: {exc}"
        rows.append(row)
        print(f"{name}: ocqs {row['ocqs_ms']:.1f} ms, ruckig {row['ruckig_ms']:.2f} ms, toppra {row['toppra_ms']:.1f} ms",
              file=sys.stderr)
    md = ["| task | via | ocqs plan() incl. verification | ocqs time | ruckig stop-and-go | × ruckig | toppra | × toppra "
          "| ocqs peak RSS |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['case']} | {r['n_via']} | {r['ocqs_ms']:.1f} ms | {r['ocqs_s']:.3f} s "
                  f"({'verified' if r['ocqs_ok'] else 'FAILS'}) | {r['ruckig_ms']:.2f} ms ({r.get('ruckig_s', float('nan')):.3f} s) "
                  f"| {r['ocqs_ms'] / r['ruckig_ms']:.0f}× | {r['toppra_ms']:.1f} ms | {r['ocqs_ms'] / r['toppra_ms']:.1f}× "
                  f"| {r['peak_mb']:.0f} MB |")
    text = "\n".join(md)
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "constrained_speed.md").write_text(text + "\n")
    (OUT / "constrained_speed.json").write_text(json.dumps(rows, indent=1, default=str))
    _scale_figure(rows)
    print(text)
    return dict(rows=rows)


def _scale_figure(rows) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    pts = [r for r in rows if r["case"].startswith("random")]
    if not pts:
        return
    x = [r["n_via"] for r in pts]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.loglog(x, [r["ocqs_ms"] for r in pts], "o-", label="ocqs strict constrained, plan() + verify")
    a.loglog(x, [r["ruckig_ms"] for r in pts], "s-", label="ruckig, stop at every via point")
    a.loglog(x, [r["toppra_ms"] for r in pts], "^-", label="toppra (v, a only)")
    xs = np.array([x[0], x[-1]], dtype=float)
    a.loglog(xs, xs * pts[0]["ocqs_ms"] / x[0], "k:", label="linear from the first point")
    a.set_xlabel("via points (6 joints)")
    a.set_ylabel("ms, same process and machine")
    a.legend(fontsize=8)
    a.grid(alpha=0.3, which="both")
    b.semilogx(x, [r["peak_mb"] for r in pts], "o-")
    b.set_xlabel("via points")
    b.set_ylabel("ocqs peak RSS of the planning process [MB]")
    b.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "scale_constrained.png", dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--constrained-only", action="store_true", help="only the default planner against its peers")
    args = ap.parse_args(argv)
    if args.constrained_only:
        constrained_vs_peers(args.quick)
        return 0
    rng = np.random.default_rng(1)
    rows = {}
    puma = ocqs.examples.puma600()
    traj = ocqs.plan(puma, method="strict", path="unconstrained").trajectory
    t = np.linspace(0, traj.duration, 100_000)
    rows["eval 6 joints × 1e5 times (ms)"] = 1e3 * timeit(lambda: traj(t, 1), repeat=9)
    for m, p in [("paper", "unconstrained"), ("paper", "constrained"), ("strict", "unconstrained"),
                 ("strict", "constrained"), ("lin1983", "constrained")]:
        rows[f"plan {m} {p}, with verification + torque (ms)"] = 1e3 * timeit(lambda: ocqs.plan(puma, method=m, path=p), repeat=5)
    kin = puma_kinematic()
    for m, p in [("paper", "unconstrained"), ("strict", "unconstrained"), ("strict", "constrained")]:
        rows[f"plan {m} {p}, kinematic task (ms)"] = 1e3 * timeit(lambda: ocqs.plan(kin, method=m, path=p), repeat=7)
    batch = [random_task(rng, int(rng.integers(5, 30))) for _ in range(40 if args.quick else 200)]
    loop = timeit(lambda: [ocqs.plan(x, method="strict", path="unconstrained") for x in batch], repeat=3)
    many = timeit(lambda: ocqs.plan_many(batch, method="strict", path="unconstrained"), repeat=3)
    rows["plan_many speed-up over a Python loop (strict, 2 cores)"] = loop / many
    rows["plan_many tasks per second (strict)"] = len(batch) / many
    robot = puma.robot
    q, qd, qdd = (rng.normal(size=6) for _ in range(3))
    rows["RNEA per state, ocqs from Python (µs)"] = 1e6 * timeit(lambda: robot.inverse_dynamics(q, qd, qdd), repeat=7, number=2000)
    try:
        sys.path.insert(0, str(pathlib.Path(__file__).parent.parent / "tests"))
        from test_dynamics import puma_pinocchio
        import pinocchio as pin

        model = puma_pinocchio(True)
        data = model.createData()
        rows["RNEA per state, pinocchio from Python (µs)"] = 1e6 * timeit(lambda: pin.rnea(model, data, q, qd, qdd), repeat=7, number=2000)
    except Exception as exc:  # pinocchio is a test extra
        rows["RNEA per state, pinocchio from Python (µs)"] = f"unavailable: {exc}"
    Q = rng.normal(size=(10_000, 6))
    rows["RNEA batched 1e4 states (ms)"] = 1e3 * timeit(lambda: robot.inverse_dynamics(Q, Q, Q), repeat=7)
    rows["torque along the PUMA trajectory at 1 kHz (ms)"] = 1e3 * timeit(lambda: robot.torques(traj, 1000.0), repeat=7)
    rows["floors, 100 via points (ms)"] = 1e3 * timeit(lambda: ocqs.lower_bound(random_task(rng, 100)), repeat=5)

    scale_via = []
    for n in [8, 32, 100, 316, 1000] + ([] if args.quick else [3162, 10_000]):
        task = random_task(rng, n)
        for m in ("strict", "paper"):
            try:
                dt = timeit(lambda: ocqs.plan(task, method=m, path="unconstrained"), repeat=3)
            except ocqs.OcqsError as exc:
                dt = float("nan")
            scale_via.append(dict(n_via=n, method=m, ms=1e3 * dt))
    scale_joints = []
    for N in [1, 2, 4, 6, 8, 12]:
        task = random_task(rng, 50, N)
        scale_joints.append(dict(n_joints=N, ms=1e3 * timeit(lambda: ocqs.plan(task, method="strict", path="unconstrained"),
                                                             repeat=3)))
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0

    OUT.mkdir(parents=True, exist_ok=True)
    md = ["| measurement | value |", "|---|---|"]
    for k, v in rows.items():
        md.append(f"| {k} | {v:.3f} |" if isinstance(v, float) else f"| {k} | {v} |")
    md += ["", "Cost against via points (6 joints, unconstrained path; planning + verification, ms):", "", "| via points | strict | paper |", "|---|---|---|"]
    for n in sorted({r["n_via"] for r in scale_via}):
        s = {r["method"]: r["ms"] for r in scale_via if r["n_via"] == n}
        md.append(f"| {n} | {s.get('strict', float('nan')):.2f} | {s.get('paper', float('nan')):.2f} |")
    md += ["", "Cost against joints (50 via points, strict unconstrained, ms):", "", "| joints | ms |", "|---|---|"]
    md += [f"| {r['n_joints']} | {r['ms']:.2f} |" for r in scale_joints]
    md += ["", f"Peak resident memory of the whole run: {peak_mb:.0f} MB."]
    text = "\n".join(md)
    (OUT / "speed.md").write_text(text + "\n")
    (OUT / "speed.json").write_text(json.dumps(dict(rows=rows, scale_via=scale_via, scale_joints=scale_joints, peak_mb=peak_mb), indent=1, default=str))
    _figure(scale_via, scale_joints)
    print(text)
    constrained_vs_peers(args.quick)
    return 0


def _figure(scale_via, scale_joints):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for m in ("strict", "paper"):
        pts = [(r["n_via"], r["ms"]) for r in scale_via if r["method"] == m and not math.isnan(r["ms"])]
        if pts:
            x, y = zip(*pts)
            a.loglog(x, y, "o-", label=m)
    xs = np.array([8, 10_000])
    a.loglog(xs, xs * (scale_via[0]["ms"] / 8), "k:", label="linear")
    a.set_xlabel("via points")
    a.set_ylabel("plan + verify [ms]")
    a.legend()
    a.grid(alpha=0.3, which="both")
    b.plot([r["n_joints"] for r in scale_joints], [r["ms"] for r in scale_joints], "o-")
    b.set_xlabel("joints (50 via points)")
    b.set_ylabel("strict plan + verify [ms]")
    b.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(OUT / "scale.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
