"""Benchmark-only reference (issue 13, item 2): an independent full-space optimum, solved by IPOPT
(casadi) on a direct transcription, against ocqs's constrained strict planner (``ocqs.plan(task)``,
method "strict", path "constrained") on the first tasks of the constrained random suite
(``strict_stats`` suite, at most 20 via points).

The transcription, per segment s a duration h_s and per joint and segment K pieces of constant jerk
u with free piece fractions f (f >= 0, sum f = 1): exact integration of (p, v, a) across the pieces,
via-point positions pinned at the segment ends, v and a continuous at the via points, the task's
boundary v and a, |v| <= V and |a| <= A at every knot, |u| <= J, position limits at the knots (when
the task has them) and the Bézier hull of the velocity inside every piece (each quadratic piece
split at its middle: the hull is conservative, so the reference never relies on sampling).
Ranges (asymmetric limits) are used as given. Two starts: warm (ocqs's via times, uniform
fractions, ocqs's v, a and jerk) and cold (h_s from the largest |dq|/V + V/A + A/J); the better
converged one is the reference. Its solution is replayed in float64 (forward integration from the
start, no reset at the via points) and its worst limit ratio and via-point error are reported, so a
reference that breaks a limit shows.

    cargo run --release -p ocqs-core --example dump_suite -- 40 target/refnlp_tasks
    python benches/reference_nlp.py [--tasks 40] [--pieces 8] [--dir target/refnlp_tasks] [--solve-limit 60]

Writes benches/results/reference_nlp.txt.
"""

from __future__ import annotations

import argparse
import datetime
import math
import pathlib
import statistics
import sys
import time

import casadi as ca
import numpy as np

import ocqs

HERE = pathlib.Path(__file__).resolve().parent
CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def _ranges(x: np.ndarray, n: int) -> np.ndarray:
    """(N, 2) [lower, upper] from (N,) magnitudes or (N, 2) ranges."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        return np.stack([-x, x], axis=1)
    return x.reshape(n, 2)


class Problem:
    """The task in radians, limits as ranges, and the NLP built once (the starts differ only in x0)."""

    def __init__(self, task: "ocqs.Task", K: int, wall: float):
        self.wall = wall
        k = math.pi / 180.0 if task.angle_unit == "deg" else 1.0
        self.q = np.asarray(task.via_points, dtype=float) * k
        n, N = self.q.shape
        self.n, self.N, self.S, self.K = n, N, n - 1, K
        lim = task.limits
        self.V = _ranges(lim.velocity, N) * k
        self.A = _ranges(lim.acceleration, N) * k
        self.J = _ranges(lim.jerk, N) * k
        self.P = None if lim.position is None else np.asarray(lim.position, dtype=float).reshape(N, 2) * k
        self.v0 = np.asarray(task.start_velocity, dtype=float) * k
        self.v1 = np.asarray(task.end_velocity, dtype=float) * k
        self.a0 = np.asarray(task.start_acceleration, dtype=float) * k
        self.a1 = np.asarray(task.end_acceleration, dtype=float) * k
        # Magnitudes used to normalise the variables (v, a, u in units of their limit, time in T0).
        self.Vm = np.max(np.abs(self.V), axis=1)
        self.Am = np.max(np.abs(self.A), axis=1)
        self.Jm = np.max(np.abs(self.J), axis=1)
        self.h_cold = self.cold_intervals()
        self.T0 = float(np.median(self.h_cold))
        self._build()

    def cold_intervals(self) -> np.ndarray:
        dq = np.abs(np.diff(self.q, axis=0))
        vm = np.min(np.abs(self.V), axis=1)
        am = np.min(np.abs(self.A), axis=1)
        jm = np.min(np.abs(self.J), axis=1)
        return np.max(dq / vm + vm / am + am / jm, axis=1)

    # x layout: h (S) | per joint: v (n), a (n), then per segment u (K), f (K)
    def _build(self):
        n, N, S, K, T0 = self.n, self.N, self.S, self.K, self.T0
        nx = S + N * (2 * n + 2 * S * K)
        x = ca.SX.sym("x", nx)
        lbx = np.full(nx, -np.inf)
        ubx = np.full(nx, np.inf)
        lbx[:S] = 1e-6
        g, lbg, ubg = [], [], []

        def rows(expr, lo, hi):
            g.append(expr)
            lbg.append(lo)
            ubg.append(hi)

        h = x[:S] * T0
        self.idx = []
        off = S
        for j in range(N):
            iv = np.arange(off, off + n)
            ia = iv + n
            off += 2 * n
            segs = []
            for s in range(S):
                iu = np.arange(off, off + K)
                jf = iu + K
                off += 2 * K
                segs.append((iu, jf))
            self.idx.append((iv, ia, segs))
            Vl, Vu = self.V[j]
            Al, Au = self.A[j]
            Jl, Ju = self.J[j]
            Vm, Am, Jm = self.Vm[j], self.Am[j], self.Jm[j]
            lbx[iv], ubx[iv] = Vl / Vm, Vu / Vm
            lbx[ia], ubx[ia] = Al / Am, Au / Am
            lbx[iv[0]] = ubx[iv[0]] = self.v0[j] / Vm
            lbx[iv[-1]] = ubx[iv[-1]] = self.v1[j] / Vm
            lbx[ia[0]] = ubx[ia[0]] = self.a0[j] / Am
            lbx[ia[-1]] = ubx[ia[-1]] = self.a1[j] / Am
            for s in range(S):
                iu, jf = segs[s]
                lbx[iu], ubx[iu] = Jl / Jm, Ju / Jm
                lbx[jf], ubx[jf] = 0.0, 1.0
                rows(ca.sum1(x[jf]) - 1.0, 0.0, 0.0)
                pp = self.q[s, j]
                vv = x[iv[s]] * Vm
                aa = x[ia[s]] * Am
                # position rows in units of the segment's size, so every row is O(1)
                L = max(abs(self.q[s + 1, j] - self.q[s, j]), Vm * T0 * 1e-2)
                for k in range(K):
                    tau = h[s] * x[jf[k]]
                    u = x[iu[k]] * Jm
                    v1 = vv + aa * tau + u * tau**2 / 2
                    for c in (vv + aa * tau / 4, (3 * vv + v1) / 4 + aa * tau / 4, (vv + v1) / 2 + aa * tau / 4):
                        rows(c / Vm, Vl / Vm, Vu / Vm)
                    pp = pp + vv * tau + aa * tau**2 / 2 + u * tau**3 / 6
                    vv = v1
                    aa = aa + u * tau
                    if k < K - 1:
                        rows(vv / Vm, Vl / Vm, Vu / Vm)
                        rows(aa / Am, Al / Am, Au / Am)
                        if self.P is not None:
                            rows(pp / L, self.P[j, 0] / L, self.P[j, 1] / L)
                rows((pp - self.q[s + 1, j]) / L, 0.0, 0.0)
                rows(vv / Vm - x[iv[s + 1]], 0.0, 0.0)
                rows(aa / Am - x[ia[s + 1]], 0.0, 0.0)
        assert off == nx
        self.nx, self.lbx, self.ubx = nx, lbx, ubx
        self.lbg, self.ubg = np.array(lbg, dtype=float), np.array(ubg, dtype=float)
        nlp = {"x": x, "f": ca.sum1(x[:S]), "g": ca.vertcat(*g)}
        opts = {"print_time": False, "ipopt": {"print_level": 0, "max_iter": 3000, "tol": 1e-9, "constr_viol_tol": 1e-8, "sb": "yes",
                                                "max_wall_time": self.wall}}
        self.solver = ca.nlpsol("ref", "ipopt", nlp, opts)

    def x_cold(self) -> np.ndarray:
        x0 = np.zeros(self.nx)
        x0[: self.S] = self.h_cold / self.T0
        for j, (iv, ia, segs) in enumerate(self.idx):
            x0[iv[0]], x0[iv[-1]] = self.v0[j] / self.Vm[j], self.v1[j] / self.Vm[j]
            x0[ia[0]], x0[ia[-1]] = self.a0[j] / self.Am[j], self.a1[j] / self.Am[j]
            for iu, jf in segs:
                x0[jf] = 1.0 / self.K
        return x0

    def x_warm(self, traj: "ocqs.Trajectory", unit: str) -> np.ndarray:
        k = math.pi / 180.0 if unit == "deg" else 1.0
        t = np.asarray(traj.via_times, dtype=float)[:, 0]
        h = np.diff(t)
        x0 = np.zeros(self.nx)
        x0[: self.S] = h / self.T0
        vel = np.asarray(traj(t, 1), dtype=float).reshape(self.n, self.N) * k
        acc = np.asarray(traj(t, 2), dtype=float).reshape(self.n, self.N) * k
        K = self.K
        mids = np.concatenate([t[s] + h[s] * (np.arange(K) + 0.5) / K for s in range(self.S)])
        jerk = np.asarray(traj(mids, 3), dtype=float).reshape(self.S * K, self.N) * k
        for j, (iv, ia, segs) in enumerate(self.idx):
            x0[iv] = vel[:, j] / self.Vm[j]
            x0[ia] = acc[:, j] / self.Am[j]
            for s, (iu, jf) in enumerate(segs):
                x0[iu] = jerk[s * K:(s + 1) * K, j] / self.Jm[j]
                x0[jf] = 1.0 / K
        return np.clip(x0, self.lbx, self.ubx)

    def solve(self, x0: np.ndarray):
        t0 = time.perf_counter()
        r = self.solver(x0=x0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        st = self.solver.stats()
        x = np.asarray(r["x"], dtype=float).ravel()
        return {
            "status": st["return_status"],
            "ok": st["return_status"] in CONVERGED,
            "iter": st["iter_count"],
            "T": float(np.sum(x[: self.S]) * self.T0),
            "x": x,
            "sec": time.perf_counter() - t0,
        }

    def replay(self, x: np.ndarray):
        """Float64 forward integration of the solution from the start (no reset at the via points):
        the worst limit ratio (exact extrema inside the pieces), the largest via-point error (rad)
        and the largest end-boundary error."""
        h = x[: self.S] * self.T0

        def ratio(val, lo, hi):
            return max(val / hi if val > 0 else val / lo, 0.0)

        worst, pin, endv = 0.0, 0.0, 0.0
        for j, (iv, ia, segs) in enumerate(self.idx):
            Vl, Vu = self.V[j]
            Al, Au = self.A[j]
            Jl, Ju = self.J[j]
            p, v, a = self.q[0, j], x[iv[0]] * self.Vm[j], x[ia[0]] * self.Am[j]
            for s, (iu, jf) in enumerate(segs):
                f = x[jf]
                if np.min(f) < 0:
                    worst = max(worst, 1.0 + (-np.min(f)))
                taus = h[s] * f
                for k in range(self.K):
                    tau, u = taus[k], x[iu[k]] * self.Jm[j]
                    worst = max(worst, ratio(u, Jl, Ju), ratio(v, Vl, Vu), ratio(a, Al, Au))
                    if u != 0 and 0 < -a / u < tau:  # velocity extremum inside the piece
                        tc = -a / u
                        worst = max(worst, ratio(v + a * tc + u * tc**2 / 2, Vl, Vu))
                    if self.P is not None:
                        # position extrema: roots of v + a t + u t^2/2 in (0, tau)
                        cand = [0.0]
                        roots = np.roots([u / 2, a, v]) if u != 0 else ([-v / a] if a != 0 else [])
                        cand += [float(np.real(r)) for r in roots if abs(np.imag(r)) < 1e-12 and 0 < np.real(r) < tau]
                        for tc in cand:
                            pc = p + v * tc + a * tc**2 / 2 + u * tc**3 / 6
                            lo, hi = self.P[j]
                            span = max(hi - lo, 1e-300)
                            worst = max(worst, 1.0 + max(lo - pc, pc - hi, -1.0) / span)
                    p, v, a = p + v * tau + a * tau**2 / 2 + u * tau**3 / 6, v + a * tau + u * tau**2 / 2, a + u * tau
                worst = max(worst, ratio(v, Vl, Vu), ratio(a, Al, Au))
                pin = max(pin, abs(p - self.q[s + 1, j]))
            endv = max(endv, abs(v - self.v1[j]), abs(a - self.a1[j]))
        return worst, pin, endv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", type=int, default=40)
    ap.add_argument("--pieces", type=int, default=8)
    ap.add_argument("--dir", default="target/refnlp_tasks")
    ap.add_argument("--solve-limit", type=float, default=60.0, help="IPOPT wall-time limit per start (s)")
    ap.add_argument("--out", default=str(HERE / "results" / "reference_nlp.txt"))
    args = ap.parse_args()
    files = sorted(pathlib.Path(args.dir).glob("task_*.toml"))[: args.tasks]
    if not files:
        sys.exit(f"no task files in {args.dir}: run the dump_suite example first")
    K = args.pieces
    wall = time.perf_counter()
    lines = [
        "Reference NLP (issue 13, item 2): ocqs.plan(task) (strict, constrained) against an independent",
        f"full-space IPOPT optimum (casadi {ca.__version__}, ocqs {getattr(ocqs, '__version__', '?')}): K = {K} "
        "constant-jerk pieces per joint and segment, free fractions, velocity hull rows.",
        "command: python " + " ".join(sys.argv),
        f"date: {datetime.datetime.now().isoformat(timespec='seconds')}",
        f"tasks: {len(files)} from {args.dir} (strict_stats suite, <= 20 via points; dump_suite example)",
        "",
        "diff % = (ocqs - ref) / ref; start = the reference's start (warm: ocqs's via times; cold);",
        "replay = worst limit ratio of the reference in float64 (<= 1 + 1e-6 expected), pin = its",
        "largest via-point error (rad); ipopt s = both solves; */iter = IPOPT iterations; start* =",
        f"converged only to IPOPT's acceptable level. IPOPT: max_iter 3000, tol 1e-9, constr_viol_tol 1e-8, "
        f"{args.solve_limit:g} s wall limit per start (a start that hits it is not converged)",
        "",
        f"{'task':>4} {'n_via':>5} {'N':>2} {'ocqs s':>12} {'ok':>3} {'ref s':>12} {'diff %':>8} "
        f"{'start':>5} {'warm s/iter':>17} {'cold s/iter':>17} {'replay':>12} {'pin':>8} {'ipopt s':>7}",
    ]
    print("\n".join(lines), flush=True)
    diffs, unsolved, faster, slow, cheats, not_ok = [], [], [], [], [], []
    for i, path in enumerate(files):
        task = ocqs.load_task(path)
        res = ocqs.plan(task)
        T = res.duration
        ok = bool(res.verification.ok)
        if not ok:
            not_ok.append(i)
        pb = Problem(task, K, args.solve_limit)
        runs = {}
        try:
            runs["warm"] = pb.solve(pb.x_warm(res.trajectory, task.angle_unit))
        except Exception as e:  # noqa: BLE001 - a failed start is a result, not a crash
            runs["warm"] = {"ok": False, "status": f"error {e}", "T": math.nan, "sec": 0.0, "iter": 0}
        runs["cold"] = pb.solve(pb.x_cold())
        conv = {k: r for k, r in runs.items() if r["ok"]}
        fmt = lambda r: (f"{r['T']:12.6f}/{r['iter']:<4d}" if r["ok"]  # noqa: E731
                          else f"{r['status'][:12]:>12}/{r.get('iter', 0):<4d}")
        isec = sum(r["sec"] for r in runs.values())
        if not conv:
            unsolved.append(i)
            row = (f"{i:4d} {task.n_via:5d} {task.n_joints:2d} {T:12.6f} {'y' if ok else 'n':>3} {'unsolved':>12} "
                   f"{'':>8} {'':>5} {fmt(runs['warm'])} {fmt(runs['cold'])} {'':>12} {'':>8} {isec:7.1f}")
        else:
            best = min(conv, key=lambda k: conv[k]["T"])
            R = conv[best]["T"]
            worst, pin, endv = pb.replay(conv[best]["x"])
            d = (T - R) / R * 100.0
            diffs.append(d)
            if d < 0:
                faster.append(i)
            if d > 0.5:
                slow.append((i, task.n_via, d))
            if worst > 1 + 1e-6 or pin > 1e-6 or endv > 1e-6:
                cheats.append((i, worst, pin, endv))
            tag = best + ("*" if conv[best]["status"] != "Solve_Succeeded" else "")
            row = (f"{i:4d} {task.n_via:5d} {task.n_joints:2d} {T:12.6f} {'y' if ok else 'n':>3} {R:12.6f} {d:8.3f} "
                   f"{tag:>5} {fmt(runs['warm'])} {fmt(runs['cold'])} {worst:12.9f} {pin:8.1e} {isec:7.1f}")
        lines.append(row)
        print(row, flush=True)
    wall = time.perf_counter() - wall
    n = len(files)
    summary = ["", "summary"]
    summary.append(f"  reference solved: {n - len(unsolved)} / {n}" + (f" (unsolved: {unsolved})" if unsolved else ""))
    summary.append(f"  ocqs verified: {n - len(not_ok)} / {n}" + (f" (not verified: {not_ok})" if not_ok else ""))
    if diffs:
        summary.append(f"  (ocqs - ref) / ref: median {statistics.median(diffs):.3f} %, worst (max) {max(diffs):.3f} %, "
                       f"min {min(diffs):.3f} %, mean {statistics.fmean(diffs):.3f} %")
        summary.append(f"  ocqs faster than the reference (reference a local optimum or K too small): "
                       f"{len(faster)} / {len(diffs)}" + (f" {faster}" if faster else ""))
        summary.append(f"  ocqs > 0.5 % slower: {len(slow)}" +
                       ("".join(f"\n    task {i} (n_via {nv}): {d:.3f} %" for i, nv, d in slow)))
        summary.append(f"  references breaking a limit or a via point in the float64 replay (> 1e-6): {len(cheats)}" +
                       "".join(f"\n    task {i}: ratio {w:.9f}, pin {p:.1e}, end {e:.1e}" for i, w, p, e in cheats))
    summary.append(f"  wall time: {wall:.0f} s")
    lines += summary
    print("\n".join(summary))
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
