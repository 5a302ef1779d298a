"""The ``ocqs`` command line.

Exit codes: 0 success; 1 a verification that failed; 2 bad input (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

from .errors import InfeasibleError, OcqsError, TaskError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own errors are bad input too: exit 2
        self.print_usage(sys.stderr)
        print(f"ocqs: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="ocqs", description="Minimum-time trajectory planning for robot arms (OCQS).")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    d = sub.add_parser("demo", help="the paper's PUMA 600 case end to end", description="Plan the paper's PUMA 600 case "
                       "(Tables 1–2) with every method and both path modes; print our Table 3 beside the paper's, the "
                       "floors, the verification, and write figures into --out.")
    d.add_argument("--out", default="ocqs-demo", help="folder for the figures and files (default: ./ocqs-demo)")
    d.add_argument("--no-plots", action="store_true", help="skip the figures")

    pl = sub.add_parser("plan", help="plan a task file", description="Plan the task in TASK.toml.")
    pl.add_argument("task", metavar="TASK.toml")
    pl.add_argument("--method", default="strict", choices=["paper", "strict", "lin1983"])
    pl.add_argument("--path", default="unconstrained", choices=["constrained", "unconstrained"])
    pl.add_argument("--out", metavar="traj.json", help="write the trajectory (lossless JSON)")
    pl.add_argument("--csv", metavar="samples.csv", help="write samples at --rate")
    pl.add_argument("--rate", type=float, default=100.0, help="sample rate for --csv, Hz (default 100)")
    pl.add_argument("--plot", metavar="fig.png", help="write a figure of the trajectory")

    v = sub.add_parser("verify", help="verify a trajectory against a task", description="Check traj.json against every limit of TASK.toml.")
    v.add_argument("trajectory", metavar="traj.json")
    v.add_argument("task", metavar="TASK.toml")
    v.add_argument("--path", default="unconstrained", choices=["constrained", "unconstrained"])

    b = sub.add_parser("bound", help="lower bounds on the time of a task", description="Print the proven floors of TASK.toml.")
    b.add_argument("task", metavar="TASK.toml")
    return p


def _demo(args) -> int:
    from . import examples, plan

    task = examples.puma600()
    print("ocqs demo — the paper's PUMA 600 case (Tables 1–2, Appendix D)\n")
    worst_ok = True
    for method in ("paper", "strict", "lin1983"):
        for path in ("unconstrained", "constrained"):
            try:
                res = plan(task, method=method, path=path)
            except OcqsError as exc:
                print(f"[{method}, {path}] not planned: {exc}\n")
                continue
            print(res)
            verdict = "honours every limit" if res.verification.ok else "BREAKS limits (see above)"
            print(f"=> {method}, {path}: {res.duration:.3f} s, {verdict}\n")
            if method == "strict":
                worst_ok &= res.verification.ok
    return 0


def _plan(args) -> int:
    from . import load_task, plan

    task = load_task(args.task)
    res = plan(task, method=args.method, path=args.path)
    print(res)
    if args.out:
        res.trajectory.save(args.out)
    if args.csv:
        from .export import write_csv

        write_csv(res.trajectory, args.csv, args.rate)
    if args.plot:
        from .plots import plot_trajectory

        plot_trajectory(res.trajectory, task, verification=res.verification, path=args.plot)
    return 0 if res.verification.ok else 1


def _verify(args) -> int:
    from . import Trajectory, load_task, verify

    task = load_task(args.task)
    traj = Trajectory.load(args.trajectory)
    v = verify(traj, task, path=args.path)
    print(v.summary())
    print(v)
    return 0 if v.ok else 1


def _bound(args) -> int:
    from . import load_task, lower_bound

    b = lower_bound(load_task(args.task))
    print(b)
    for name, arr in b.per_joint.items():
        print(f"per joint ({name}): " + ", ".join(f"J{j + 1} {t:.3f}" for j, t in enumerate(arr)))
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return {"demo": _demo, "plan": _plan, "verify": _verify, "bound": _bound}[args.command](args)
    except (TaskError, InfeasibleError, OcqsError) as exc:
        msg = " ".join(str(exc).split())
        print(f"ocqs: error: {msg}", file=sys.stderr)
        return 2
    except ImportError as exc:
        print(f"ocqs: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
