"""The ``ocqs`` command line.

Exit codes: 0 success; 1 a verification that failed; 2 bad input (one line on stderr, no traceback);
130 stopped by Ctrl-C and 143 by SIGTERM (one line on stderr; files being written are left as they
were); 141 when the reader of standard output went away (``ocqs plan t.toml | head -1``: quiet, as
a program killed by SIGPIPE).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

from . import _ocqs
from .errors import InfeasibleError, OcqsError, TaskError


#: Exit statuses besides 0/1/2 (128 + the signal's number, as a shell reports a signal).
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
EXIT_BROKEN_PIPE = 141


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own errors are bad input too: exit 2, one line
        print(f"ocqs: error: {message} (see {self.prog} --help)", file=sys.stderr)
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

    pl = sub.add_parser("plan", help="plan a task file", description="Plan the task in TASK.toml.", epilog=(
        "Files: a regular file is written atomically (temp file, fsync, rename; its mode kept), a "
        "symlink through to its target, a FIFO or device (or '-', standard output) directly; a "
        "read-only file, a directory or a missing folder is an error. Ctrl-C stops the plan within a "
        "fraction of a second (exit 130). Exit 0 success, 1 a verification failed, 2 bad input."))
    pl.add_argument("task", metavar="TASK.toml")
    # the names are the engine's, and so is the default a missing option leaves (strict, constrained)
    pl.add_argument("--method", default=None, choices=_ocqs.METHODS, help="the planner (default: strict)")
    pl.add_argument("--path", default=None, choices=_ocqs.PATHS, help="the path mode (default: constrained)")
    pl.add_argument("--time-limit", type=float, metavar="S",
                    help="stop searching after S seconds and keep the best verified plan so far (noted)")
    pl.add_argument("--out", metavar="traj.json", help="write the trajectory (lossless JSON)")
    pl.add_argument("--csv", metavar="samples.csv", help="write samples at --rate")
    pl.add_argument("--rate", type=float, default=None,
                    help="sample rate for --csv, Hz (default: the --cycle grid when there is one, else 100)")
    pl.add_argument("--plot", metavar="fig.png", help="write a figure of the trajectory")
    t = pl.add_argument_group("timing (each overrides the task file's [timing] table)")
    t.add_argument("--duration", type=float, metavar="T",
                   help="exactly T seconds, every limit still honoured (exit 2 below the minimum, which it gives)")
    t.add_argument("--min-duration", type=float, metavar="T", help="at least T seconds")
    t.add_argument("--via-times", metavar="T0,T1,...",
                   help="the instant of every via point, comma-separated, first 0 (--method strict --path constrained)")
    t.add_argument("--cycle", type=float, metavar="DT",
                   help="control cycle in seconds: the total a multiple of it; --csv then samples on its grid")
    t.add_argument("--velocity-scaling", type=float, metavar="S", help="factor in (0, 1] on the velocity limits")
    t.add_argument("--acceleration-scaling", type=float, metavar="S", help="factor in (0, 1] on the acceleration limits")
    t.add_argument("--jerk-scaling", type=float, metavar="S", help="factor in (0, 1] on the jerk limits")

    v = sub.add_parser("verify", help="verify a trajectory against a task", description="Check traj.json against every limit of TASK.toml.")
    v.add_argument("trajectory", metavar="traj.json")
    v.add_argument("task", metavar="TASK.toml")
    v.add_argument("--path", default="constrained", choices=_ocqs.PATHS,
                   help="the path mode the trajectory was planned in (default constrained, as ocqs plan)")

    b = sub.add_parser("bound", help="lower bounds on the time of a task", description="Print the proven floors of TASK.toml.")
    b.add_argument("task", metavar="TASK.toml")
    return p


def _demo(args) -> int:
    from . import examples, lower_bound, plan
    from .report import PAPER_TIME_AFTER_SEARCH, PAPER_TIME_BEFORE_SEARCH
    from ._progress import progress

    if not args.no_plots:
        _check_out_folder(args.out)
    task = examples.puma600()
    bound = lower_bound(task)
    print("ocqs demo — the paper's PUMA 600 case (Tables 1–2, Appendix D, loaded link 6)\n")
    print(bound)
    print()
    runs = [(m, p) for m in ("paper", "strict", "lin1983") for p in ("unconstrained", "constrained")
            if not (m == "lin1983" and p == "unconstrained")]
    results = {}
    for method, path in progress(runs, desc="planning"):
        try:
            results[(method, path)] = plan(task, method=method, path=path)
        except OcqsError as exc:
            results[(method, path)] = exc
    for (method, path), res in results.items():
        print("=" * 100)
        if isinstance(res, Exception):
            print(f"{method}, {path}: not planned: {exc_line(res)}\n")
            continue
        print(res)
        print()
    print("=" * 100)
    print("Summary (the paper's own figures are shown for comparison, never as a target):")
    rows = [("the paper as published (§V)", "—", f"{PAPER_TIME_BEFORE_SEARCH:.3f} / {PAPER_TIME_AFTER_SEARCH:.3f}",
             "below the floors: cannot be physical")]
    for (method, path), res in results.items():
        if isinstance(res, Exception):
            rows.append((f"ocqs {method}", path, "—", f"not planned: {exc_line(res)}"))
        else:
            v = res.verification
            verdict = "every limit honoured" if v.ok else "breaks: " + ", ".join(
                sorted({x.quantity for x in v.violations}))
            time = f"{res.duration:.3f}"
            before = [t for n, t in res.stages if n == "compensated"]
            if any(n == "torque scaled" for n, _ in res.stages) and before:
                # the kinematic stages' time (Table 3) and what §III.7 made of it
                time = f"{before[-1]:.3f} → {res.duration:.3f} after §III.7"
            rows.append((f"ocqs {method}", path, time, verdict))
    rows.append(("floor, velocity + acceleration (exact)", "both", f"{bound.velocity_acceleration:.3f}", "—"))
    rows.append(("floor with jerk", "both", f"{bound.jerk:.3f}", "—"))
    rows.append(("floor, common via instants", "constrained", f"{bound.constrained:.3f}", "—"))
    w = [max(len(r[i]) for r in rows) for i in range(4)]
    for r in rows:
        print("  " + "  ".join(c.ljust(w[i]) for i, c in enumerate(r)))
    if not args.no_plots:
        _demo_figures(task, results, args.out)
    return 0


def _check_out_folder(out: str) -> None:
    """--out of ``demo`` must be a folder (made if missing): refuse a file before planning."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise TaskError(f"--out: {out} is not a folder", field="--out")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise TaskError(f"--out: cannot make the folder {out}: {exc.strerror}", field="--out") from None
    if not os.access(out, os.W_OK):
        raise TaskError(f"--out: the folder {out} is not writable", field="--out")


def exc_line(exc: Exception) -> str:
    return " ".join(str(exc).split())


def _demo_figures(task, results, out: str) -> None:
    try:
        from . import plots
    except ImportError as exc:  # pragma: no cover - plots import matplotlib lazily
        print(f"(no figures: {exc})")
        return
    try:
        plots._plt()
    except ImportError as exc:
        print(f"(no figures: {exc})")
        return
    written = []
    paper = results.get(("paper", "unconstrained"))
    if paper is not None and not isinstance(paper, Exception):
        written.append(_fig(plots.plot_search_history(paper, joint=0, path=os.path.join(out, "fig07_search_joint1.png"),
                                                      title="paper method: search, joint 1 (cf. the paper's figure 7)")))
        for j in range(task.n_joints):
            name = os.path.join(out, f"fig{8 + j:02d}_paper_joint{j + 1}.png")
            written.append(_fig(plots.plot_joint(paper.trajectory, j, task, paper.verification, path=name,
                                                 title=f"paper method, joint {j + 1} (cf. the paper's figure {8 + j})")))
        if task.robot is not None:
            for j, fig in ((0, 14), (2, 15)):
                name = os.path.join(out, f"fig{fig}_paper_torque_joint{j + 1}.png")
                written.append(_fig(plots.plot_torque(paper.trajectory, task.robot, task.limits.torque, joints=[j], path=name,
                                                      title=f"paper method: torque of joint {j + 1} (cf. figure {fig})")))
    for (method, path), res in results.items():
        if isinstance(res, Exception):
            continue
        name = os.path.join(out, f"{method}_{path}.png")
        written.append(_fig(plots.plot_trajectory(res.trajectory, task, res.verification, path=name,
                                                  title=f"{method}, {path}")))
        res.trajectory.save(os.path.join(out, f"{method}_{path}.json"))
        if task.robot is not None and task.limits.torque is not None:
            name = os.path.join(out, f"{method}_{path}_torque.png")
            written.append(_fig(plots.plot_torque(res.trajectory, task.robot, task.limits.torque, path=name,
                                                  title=f"{method}, {path}: joint torques")))
    print(f"\n{len(written)} figures (PNG) and the trajectories (JSON) written to {os.path.abspath(out)}/")


def _fig(fig):
    import matplotlib.pyplot as plt

    plt.close(fig)
    return fig


def _plan(args) -> int:
    from . import load_task, plan
    from ._progress import elapsed

    task = load_task(args.task)
    via_times = None
    if args.via_times is not None:
        try:
            via_times = [float(x) for x in args.via_times.split(",")]
        except ValueError:
            raise TaskError(f"via_times: expected comma-separated seconds, got {args.via_times!r}",
                            field="via_times") from None
    with elapsed("planning"):
        res = plan(task, method=args.method, path=args.path, duration=args.duration, min_duration=args.min_duration,
                   via_times=via_times, cycle=args.cycle, velocity_scaling=args.velocity_scaling,
                   acceleration_scaling=args.acceleration_scaling, jerk_scaling=args.jerk_scaling,
                   time_limit=args.time_limit)
    print(res)
    if args.out:
        res.trajectory.save(args.out)
    if args.csv:
        from .export import write_csv

        rate = args.rate if args.rate is not None or res.trajectory.cycle is not None else 100.0
        write_csv(res.trajectory, args.csv, rate)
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
    print("constrained floor cut at via points (0-based): " + ", ".join(map(str, b.constrained_cuts)))
    return 0


def _terminated(signum, frame):
    raise SystemExit(EXIT_TERMINATED)


def _say(message: str) -> None:
    """One line on stderr (a message that spans lines is joined)."""
    try:
        print("ocqs: " + " ".join(str(message).split()), file=sys.stderr)
        sys.stderr.flush()
    except (OSError, ValueError):  # stderr gone too: nothing left to tell
        pass


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so Python's exit flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: Optional[List[str]] = None) -> int:
    try:
        # SIGTERM ends a run like Ctrl-C does (the engine stops, temp files are removed), with 143
        import signal

        if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
            signal.signal(signal.SIGTERM, _terminated)
    except (ValueError, OSError):  # not the main thread: leave signals alone
        pass
    try:
        args = _parser().parse_args(argv)
        code = {"demo": _demo, "plan": _plan, "verify": _verify, "bound": _bound}[args.command](args)
        sys.stdout.flush()  # here, so that a reader gone away is a BrokenPipeError we handle
        return code
    except (TaskError, InfeasibleError, OcqsError) as exc:
        _say(f"error: {exc}")
        return 2
    except ImportError as exc:
        _say(f"error: {exc}")
        return 2
    except MemoryError as exc:  # an allocation outside the engine's budget checks (numpy, plots)
        _say(f"error: out of memory{': ' + str(exc) if str(exc) else ''}")
        return 2
    except KeyboardInterrupt:
        _say("interrupted")
        return EXIT_INTERRUPTED
    except SystemExit as exc:
        if exc.code == EXIT_TERMINATED:
            _say("terminated")
        raise
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except OSError as exc:  # a file the CLI itself opened (the engine and writers raise TaskError)
        where = f"{exc.filename}: " if exc.filename else ""
        _say(f"error: {where}{exc.strerror or exc}")
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
