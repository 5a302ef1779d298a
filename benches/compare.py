"""Side by side, in one run, on the same tasks: every ocqs method and both path modes, toppra,
ruckig (stop at every via point) and the Lin et al. 1983 baseline. Every trajectory is judged by the
same verifier (ocqs.verify) and measured against the same proven floor.

    python benches/compare.py            # the paper's case + a seeded random suite
    python benches/compare.py --quick    # under a minute

Writes benches/results/compare.md, compare.json and figures, and refreshes the block between the
markers in docs/results.md.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import statistics
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import ocqs  # noqa: E402
import peers  # noqa: E402

RESULTS = HERE / "results"
DOCS = HERE.parent / "docs" / "results.md"
BEGIN, END = "<!-- compare:begin -->", "<!-- compare:end -->"
KINEMATIC = ("position", "velocity", "acceleration", "jerk", "torque")


def random_task(rng: np.random.Generator, n_via: int) -> ocqs.Task:
    """6 joints, via points inside the PUMA 600 ranges, limits of Table 2 scaled 0.5–2× per joint."""
    base = ocqs.examples.puma600()
    lo, hi = base.limits.position.T
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    via = mid + rng.uniform(-0.6, 0.6, (n_via, 6)) * half
    s = lambda x: x * rng.uniform(0.5, 2.0, 6)  # noqa: E731
    return ocqs.Task(via, velocity=s(base.limits.velocity), acceleration=s(base.limits.acceleration),
                     jerk=s(base.limits.jerk), position=base.limits.position, angle_unit="deg")


def _ocqs_runner(method: str, path: str) -> Callable:
    def run(task):
        t0 = time.perf_counter()
        res = ocqs.plan(task, method=method, path=path)
        return res.trajectory, time.perf_counter() - t0
    return run


def methods(include_peers: bool = True) -> List[Tuple[str, str, Callable]]:
    out = [(f"ocqs {m}", p, _ocqs_runner(m, p)) for m in ("strict", "paper") for p in ("unconstrained", "constrained")]
    out.append(("lin1983", "constrained", _ocqs_runner("lin1983", "constrained")))
    if include_peers:
        out.append(("toppra", "constrained", peers.toppra_plan))
        out.append(("ruckig (stop at via points)", "constrained", peers.ruckig_plan))
    return out


def run_one(name: str, path: str, fn: Callable, task: ocqs.Task, repeats: int) -> Dict[str, Any]:
    row: Dict[str, Any] = dict(method=name, path=path)
    try:
        traj, _ = fn(task)
        times = []
        for _ in range(repeats):
            _, dt = fn(task)
            times.append(dt)
    except peers.Missing as exc:
        row.update(error=str(exc))
        return row
    except Exception as exc:  # a planner that fails on a task is a result too
        row.update(error=f"{type(exc).__name__}: {' '.join(str(exc).split())}")
        return row
    v = ocqs.verify(traj, task, path=path)
    floor = ocqs.lower_bound(task)
    best = floor.floor(path)  # the constrained path has its own, higher floor (common via instants)
    worst = max((r for q, r in v.max_ratio.items() if q in KINEMATIC), default=float("nan"))
    row.update(time=traj.duration, floor=best, gap=100.0 * (traj.duration - best) / best if best > 0 else float("nan"),
               ok=v.ok, broken=sorted({x.quantity for x in v.violations}), worst_ratio=worst,
               ratios=v.max_ratio, plan_ms=1e3 * statistics.median(times))
    return row


def fmt_row(r: Dict[str, Any]) -> List[str]:
    if "error" in r:
        return [r["method"], r["path"], "—", "—", "—", r["error"][:70], "—"]
    verdict = "yes" if r["ok"] else "no: " + ", ".join(r["broken"])
    wr = "inf (jump)" if math.isinf(r["worst_ratio"]) else f"{r['worst_ratio']:.3g}"
    return [r["method"], r["path"], f"{r['time']:.3f}", f"{r['gap']:+.1f} %", wr, verdict, f"{r['plan_ms']:.2f}"]


HEAD = ["method", "path", "total time (s)", "gap to floor", "worst limit ratio", "every limit honoured", "planning (ms)"]


def md_table(rows: List[List[str]]) -> str:
    out = ["| " + " | ".join(HEAD) + " |", "|" + "---|" * len(HEAD)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="a small suite, under a minute")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--n-random", type=int, default=None, help="random tasks (default 30, quick 5)")
    ap.add_argument("--out", default=str(RESULTS))
    ap.add_argument("--no-docs", action="store_true", help="do not refresh docs/results.md")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n_random = args.n_random if args.n_random is not None else (5 if args.quick else 30)
    repeats = 3 if args.quick else 7
    for mod in ("toppra", "ruckig"):
        try:
            __import__(mod)
        except ImportError:
            print(f"note: {mod} is not installed; its rows say so (pip install 'ocqs[bench]')")

    puma = ocqs.examples.puma600()
    floor = ocqs.lower_bound(puma)
    print(f"paper's case: floors {floor.velocity_acceleration:.3f} s (v+a), {floor.jerk:.3f} s (jerk), "
          f"{floor.constrained:.3f} s (constrained path)")
    case_rows = [run_one(n, p, f, puma, repeats) for n, p, f in methods()]
    for r in case_rows:
        print("  " + " | ".join(fmt_row(r)))

    rng = np.random.default_rng(args.seed)
    suite = [random_task(rng, int(rng.integers(3, 51))) for _ in range(n_random)]
    suite_rows: Dict[str, List[Dict[str, Any]]] = {}
    for i, task in enumerate(suite):
        for n, p, f in methods():
            suite_rows.setdefault(f"{n}|{p}", []).append(run_one(n, p, f, task, 1))
    summary = []
    for key, rows in suite_rows.items():
        n, p = key.split("|")
        good = [r for r in rows if "error" not in r]
        gaps = [r["gap"] for r in good]
        summary.append(dict(method=n, path=p, tasks=len(rows), planned=len(good), verified=sum(r["ok"] for r in good),
                            median_gap=statistics.median(gaps) if gaps else float("nan"),
                            worst_gap=max(gaps) if gaps else float("nan"),
                            median_ms=statistics.median([r["plan_ms"] for r in good]) if good else float("nan")))

    md = [f"### The paper's case (PUMA 600, Tables 1–2, torque limits with the loaded link 6)", "",
          f"Floors: velocity + acceleration (exact) **{floor.velocity_acceleration:.3f} s**, with jerk **{floor.jerk:.3f} s**, "
          f"constrained path (common via instants) **{floor.constrained:.3f} s**. "
          "The paper reports 14.215 s before and 7.167 s after its search — below these floors.", "",
          md_table([fmt_row(r) for r in case_rows]), "",
          f"### Random suite ({n_random} tasks, seed {args.seed}: 6 joints, 3–50 via points, limits 0.5–2× Table 2)", "",
          "| method | path | planned | verified | median gap | worst gap | median planning (ms) |", "|---|---|---|---|---|---|---|"]
    for s in summary:
        md.append(f"| {s['method']} | {s['path']} | {s['planned']}/{s['tasks']} | {s['verified']}/{s['planned']} | "
                  f"{s['median_gap']:+.1f} % | {s['worst_gap']:+.1f} % | {s['median_ms']:.2f} |")
    md.append("")
    md.append(f"Generated by `python benches/compare.py{' --quick' if args.quick else ''}` on {time.strftime('%Y-%m-%d')}; "
              "gap = (time − best floor of the row's path mode) / that floor; verified = `ocqs.verify` finds no violation.")
    text = "\n".join(md)
    (out / "compare.md").write_text(text + "\n")
    (out / "compare.json").write_text(json.dumps(dict(case=case_rows, suite=summary), indent=1, default=str))
    _figures(case_rows, suite_rows, floor, out)
    if not args.no_docs and DOCS.exists():
        doc = DOCS.read_text()
        if BEGIN in doc and END in doc:
            a, b = doc.index(BEGIN) + len(BEGIN), doc.index(END)
            DOCS.write_text(doc[:a] + "\n" + text + "\n" + doc[b:])
    print(text)
    return 0


def _figures(case_rows, suite_rows, floor, out: pathlib.Path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    rows = [r for r in case_rows if "error" not in r]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    labels = [f"{r['method']}\n{r['path']}" for r in rows]
    colors = ["tab:green" if r["ok"] else "tab:red" for r in rows]
    times = [r["time"] for r in rows]
    # a bar far beyond the others (the paper's plan after §III.7) would squash the rest: cut the
    # axis at 2.5x the floor and write the value on the cut bar
    xmax = max(2.5 * max(floor.jerk, floor.velocity_acceleration, 1e-9), 1.1 * min(times))
    ax.barh(labels, [min(t, xmax) for t in times], color=colors)
    for y, t in enumerate(times):
        ax.text(min(t, xmax) * 0.99, y, f"{t:.3f} s" + (" →" if t > xmax else ""), va="center", ha="right",
                fontsize=8, color="white")
    ax.set_xlim(0, xmax)
    ax.axvline(floor.velocity_acceleration, color="k", ls=":", label="floor v+a (exact)")
    ax.axvline(floor.jerk, color="k", ls="--", label="floor with jerk")
    ax.axvline(floor.constrained, color="k", ls="-.", label="floor, constrained path")
    ax.set_xlabel("total time [s]  (green: every limit honoured, red: breaks limits)")
    ax.set_title("the paper's PUMA 600 case")
    ax.legend(fontsize=8, loc="lower right", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(out / "compare_puma.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    data, names = [], []
    for key, rs in suite_rows.items():
        g = [r["gap"] for r in rs if "error" not in r and r["ok"]]
        if g:
            data.append(g)
            names.append(key.replace("|", "\n"))
    if data:
        try:
            ax.boxplot(data, tick_labels=names, orientation="horizontal")
        except TypeError:  # matplotlib < 3.10
            ax.boxplot(data, labels=names, vert=False)
        ax.set_xlabel("gap to the floor [%] (verified trajectories only)")
        ax.set_title("random suite")
        fig.tight_layout()
        fig.savefig(out / "compare_suite.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
