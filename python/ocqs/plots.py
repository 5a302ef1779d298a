"""Figures a person would rather look at than read: position, velocity, acceleration and jerk per
joint with the limits drawn and violations marked (the paper's figures 8–13), torque along the
trajectory (figures 14–15), and the search history (figure 7). Uses matplotlib (a dependency of ocqs)."""

from __future__ import annotations

import math
from typing import Iterable, List, Optional, Sequence

import numpy as np

from ._io import atomic_write

_ROWS = (("position", ""), ("velocity", "/s"), ("acceleration", "/s²"), ("jerk", "/s³"))
_LIMIT_OF = {"velocity": "velocity", "acceleration": "acceleration", "jerk": "jerk"}


def _plt():
    try:
        import matplotlib

        if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
            try:
                matplotlib.use("Agg")
            except Exception:  # pragma: no cover - another backend is already active
                pass
        import matplotlib.pyplot as plt
    except ImportError:
        raise ImportError("ocqs plots need matplotlib (a dependency of ocqs): pip install matplotlib") from None
    return plt


def _dense_times(traj, per_piece: int = 24) -> np.ndarray:
    """Times that resolve every piece (and both sides of every break, so jumps show as jumps)."""
    ts = [np.linspace(0.0, traj.duration, 1500)]
    for b, _ in traj.to_ppoly():
        for a, z in zip(b[:-1], b[1:]):
            ts.append(np.linspace(a, z, per_piece))
    t = np.unique(np.concatenate(ts))
    return t


def _unit_factor(task, traj) -> float:
    """Multiply a task-unit value by this to get the trajectory's unit."""
    if task is None or task.angle_unit == traj.angle_unit:
        return 1.0
    return 180.0 / math.pi if traj.angle_unit == "deg" else math.pi / 180.0


def _draw_joint(axes, traj, j, task, verification, t, values, color="C0"):
    unit = traj.angle_unit
    k = _unit_factor(task, traj)
    for row, (ax, (name, suffix)) in enumerate(zip(axes, _ROWS)):
        y = values[row][:, j]
        if name == "jerk":
            # jerk is constant per piece: draw it as steps (a jump in acceleration is an inf spike)
            ax.step(t, y, where="post", color=color, lw=1.2)
        else:
            ax.plot(t, y, color=color, lw=1.4)
        ax.grid(alpha=0.3)
        ax.set_ylabel(f"{name}\n[{unit}{suffix}]", fontsize=8)
        if task is not None:
            lim = None
            if name == "position" and task.limits.position is not None:
                lo, hi = task.limits.position[j] * k
                for v in (lo, hi):
                    ax.axhline(v, color="crimson", ls="--", lw=0.9, alpha=0.7)
            elif name in _LIMIT_OF:
                given = np.asarray(getattr(task.limits, _LIMIT_OF[name]))[j] * k
                # a magnitude m is the range [-m, m]; an asymmetric limit is drawn as given
                lower, upper = (given[0], given[1]) if np.ndim(given) == 1 else (-given, given)
                lim = max(-lower, upper)
                for v in (lower, upper):
                    ax.axhline(v, color="crimson", ls="--", lw=0.9, alpha=0.7)
            if name == "position":
                vt = traj.via_times
                if vt.shape[0] == task.via_points.shape[0]:
                    ax.plot(vt[:, j], task.via_points[:, j] * k, "o", ms=4, color="k", zorder=5, label="via points")
            if lim is not None:
                top = max(1.25 * lim, 1.05 * float(np.max(np.abs(y))) if y.size else lim)
                ax.set_ylim(-top, top)
        if verification is not None:
            bad = [v for v in verification.violations if v.joint == j and v.quantity == name]
            for v in bad:
                if math.isinf(v.value):
                    ax.axvline(v.time, color="red", lw=0.8, alpha=0.5)
                else:
                    ax.plot([v.time], [v.value * k], "x", color="red", ms=7, mew=2, zorder=6)
            if bad:
                ax.set_title(f"{len(bad)} {name} violation(s)", fontsize=8, color="red", loc="right")
    axes[-1].set_xlabel("time [s]")


def plot_trajectory(traj, task=None, verification=None, joints: Optional[Sequence[int]] = None,
                    path=None, title: Optional[str] = None):
    """All joints side by side: rows position, velocity, acceleration, jerk; limits dashed red;
    via points black; violations red (× at the value, a vertical line for a jump). Returns the
    Figure; writes a PNG when ``path`` is given."""
    plt = _plt()
    joints = list(range(traj.n_joints)) if joints is None else list(joints)
    t = _dense_times(traj)
    values = [traj(t, order) for order in range(4)]
    fig, axes = plt.subplots(4, len(joints), figsize=(3.0 * len(joints) + 1, 8.5), sharex=True, squeeze=False)
    for c, j in enumerate(joints):
        _draw_joint(axes[:, c], traj, j, task, verification, t, values, color=f"C{j % 10}")
        axes[0, c].set_title(f"joint {j + 1}", fontsize=10, loc="left")
        if c > 0:
            for ax in axes[:, c]:
                ax.set_ylabel("")
    _suptitle(fig, traj, verification, title)
    fig.tight_layout()
    _save(fig, path)
    return fig


def plot_joint(traj, j: int, task=None, verification=None, path=None, title: Optional[str] = None):
    """One joint, four stacked panels (the layout of the paper's figures 8–13)."""
    plt = _plt()
    t = _dense_times(traj)
    values = [traj(t, order) for order in range(4)]
    fig, axes = plt.subplots(4, 1, figsize=(8, 8.5), sharex=True)
    _draw_joint(axes, traj, j, task, verification, t, values, color=f"C{j % 10}")
    _suptitle(fig, traj, verification, title or f"joint {j + 1}")
    fig.tight_layout()
    _save(fig, path)
    return fig


def plot_torque(traj, robot, limits=None, joints: Optional[Iterable[int]] = None, rate: Optional[float] = None,
                path=None, title: Optional[str] = None):
    """Torque along the trajectory (paper figures 14–15), limits dashed red, excess shaded."""
    plt = _plt()
    t, tau = robot.torques(traj, rate)
    joints = list(range(traj.n_joints)) if joints is None else list(joints)
    fig, axes = plt.subplots(len(joints), 1, figsize=(8, 2.4 * len(joints) + 0.6), sharex=True, squeeze=False)
    for ax, j in zip(axes[:, 0], joints):
        ax.plot(t, tau[:, j], color=f"C{j % 10}", lw=1.3)
        ax.set_ylabel(f"τ{j + 1} [N·m]")
        ax.grid(alpha=0.3)
        if limits is not None:
            lim = float(limits[j])
            ax.axhline(lim, color="crimson", ls="--", lw=0.9)
            ax.axhline(-lim, color="crimson", ls="--", lw=0.9)
            over = np.abs(tau[:, j]) > lim
            if over.any():
                ax.fill_between(t, tau[:, j], np.sign(tau[:, j]) * lim, where=over, color="red", alpha=0.3)
                ax.set_title("over the limit", fontsize=8, color="red", loc="right")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title or "joint torques", fontsize=11)
    fig.tight_layout()
    _save(fig, path)
    return fig


def plot_search_history(result, joint: int = 0, path=None, title: Optional[str] = None):
    """The §III.6 search of one joint (the paper's figure 7): the time of every candidate path and
    of the accepted path, phase by phase."""
    plt = _plt()
    hist = [s for s in result.search_history if s.joint == joint]
    fig, ax = plt.subplots(figsize=(8, 4))
    if not hist:
        ax.text(0.5, 0.5, "no search history for this joint", ha="center", va="center", transform=ax.transAxes)
    else:
        idx = np.arange(len(hist))
        phases = np.array([s.phase for s in hist])
        for p in np.unique(phases):
            m = phases == p
            ax.scatter(idx[m], [hist[i].candidate_time for i in idx[m]], s=18, label=f"phase {p} candidates", alpha=0.7)
        ax.plot(idx, [s.accepted_time for s in hist], "k-", lw=1.6, label="accepted path")
        ax.set_xlabel("searched path")
        ax.set_ylabel(f"joint {joint + 1} time [s]")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    ax.set_title(title or f"search history, joint {joint + 1}")
    fig.tight_layout()
    _save(fig, path)
    return fig


def _suptitle(fig, traj, verification, title):
    text = title or "trajectory"
    text += f" — {traj.duration:.3f} s"
    if verification is not None:
        text += ", all limits honoured" if verification.ok else f", {len(verification.violations)} violation(s)"
    fig.suptitle(text, fontsize=11, color="black" if verification is None or verification.ok else "darkred")


def _save(fig, path):
    if path is not None:
        atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=110), mode="wb")


__all__ = ["plot_trajectory", "plot_joint", "plot_torque", "plot_search_history"]
