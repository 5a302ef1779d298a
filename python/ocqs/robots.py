"""Robots: the PUMA 600 of the paper's Appendix D, DH tables, URDF files; dynamics and kinematics.

Angles in radians here (dynamics are always in radians), lengths in metres, torques in N·m —
except :meth:`Robot.torques`, which reads a trajectory in its own angle unit.
"""

from __future__ import annotations

import os
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

from . import _ocqs
from ._convert import as_array
from .errors import TaskError


class Robot:
    """A serial manipulator (build with :func:`puma600`, :func:`from_dh` or :func:`from_urdf`)."""

    __slots__ = ("_core", "_recipe")

    def __init__(self, *_: Any, **__: Any) -> None:
        raise TypeError("use ocqs.robots.puma600(), from_dh() or from_urdf()")

    @classmethod
    def _wrap(cls, core: "_ocqs.Robot", recipe: Tuple) -> "Robot":
        self = object.__new__(cls)
        self._core = core
        self._recipe = recipe
        return self

    # -- description ----------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._core.name

    @property
    def n_joints(self) -> int:
        return self._core.n_joints

    @property
    def joint_names(self) -> List[str]:
        return self._core.joint_names

    @property
    def joint_limits(self) -> dict:
        """Limits the model carries (URDF ``<limit>``, PUMA ranges): ``position`` (N, 2),
        ``velocity`` (N,), ``effort`` (N,); NaN where a joint has none."""
        lims = self._core.joint_limits
        pos = np.array([p if p is not None else (np.nan, np.nan) for p, _, _ in lims], dtype=float).reshape(-1, 2)
        vel = np.array([np.nan if v is None else v for _, v, _ in lims], dtype=float)
        eff = np.array([np.nan if e is None else e for _, _, e in lims], dtype=float)
        return dict(position=pos, velocity=vel, effort=eff)

    # -- dynamics -------------------------------------------------------------------------------
    def _states(self, *arrays: Tuple[str, Any]):
        n = self.n_joints
        out = []
        single = None
        for name, a in arrays:
            try:
                arr = np.array(a, dtype=np.float64)
            except (TypeError, ValueError):
                raise TaskError(f"{name}: must be numbers", field=name) from None
            if arr.ndim == 1:
                arr, s = arr[None, :], True
            elif arr.ndim == 2:
                s = False
            else:
                raise TaskError(f"{name}: must be (N,) or (k, N), got shape {arr.shape}", field=name)
            # the row width is the shape of the conversion; finiteness and equal row counts are the
            # engine's checks (Robot::inverse_dynamics_many)
            if arr.shape[1] != n:
                raise TaskError(f"{name}: needs {n} joints per row, got shape {np.shape(a)}", field=name)
            single = s if single is None else single
            out.append(np.ascontiguousarray(arr))
        return out, single

    def inverse_dynamics(self, q: Any, qd: Any, qdd: Any) -> np.ndarray:
        """τ = D(q) q̈ + h(q, q̇) + c(q) (paper eq. 52) by recursive Newton–Euler; (N,) or (k, N)."""
        try:
            # the common per-state call, three (N,) float64 arrays: the engine checks lengths and
            # finiteness itself (TaskError); anything else fails the conversion (TypeError) and
            # takes the general path below
            return self._core.inverse_dynamics_one(q, qd, qdd)
        except TypeError:
            pass
        (q, qd, qdd), single = self._states(("q", q), ("qd", qd), ("qdd", qdd))
        tau = self._core.inverse_dynamics(q, qd, qdd)
        return tau[0] if single else tau

    def gravity(self, q: Any) -> np.ndarray:
        """c(q) of eq. 52: the torque that holds the arm still; (N,) or (k, N)."""
        (q,), single = self._states(("q", q))
        z = np.zeros_like(q)
        tau = self._core.inverse_dynamics(q, z, z)
        return tau[0] if single else tau

    def mass_matrix(self, q: Any) -> np.ndarray:
        """D(q) of eq. 52, (N, N)."""
        return self._core.mass_matrix(as_array("q", q, 1, (self.n_joints,)))

    def torques(self, trajectory, rate: Optional[float] = None):
        """``(t, tau)``: torque (k, N) in N·m along ``trajectory`` sampled at ``rate`` Hz (default
        the engine's torque-check rate, 1000 Hz; the end included; the trajectory's angles are read
        in its own unit)."""
        t = trajectory._core.sample_times(float(_ocqs.DEFAULT_TORQUE_RATE if rate is None else rate))
        return t, self._core.torques_along(trajectory._core, t)

    # -- kinematics -----------------------------------------------------------------------------
    def fk(self, q: Any) -> np.ndarray:
        """4×4 homogeneous end-effector pose (metres)."""
        return self._core.fk(as_array("q", q, 1, (self.n_joints,)))

    def ik(self, pose: Any) -> np.ndarray:
        """Every closed-form solution of a 4×4 pose, (k, N) (PUMA: up to 8 arm/elbow/wrist
        configurations). An unreachable pose raises :class:`ocqs.InfeasibleError`."""
        return self._core.ik(as_array("pose", pose, 2, (4, 4)))

    def ik_near(self, pose: Any, reference: Any) -> np.ndarray:
        """The IK solution closest to ``reference`` (N,)."""
        return self._core.ik_near(as_array("pose", pose, 2, (4, 4)), as_array("reference", reference, 1, (self.n_joints,)))

    def configuration_of(self, q: Any) -> Tuple[int, int, int]:
        """The (arm, elbow, wrist) signs of a PUMA joint vector (±1; 0 on a singular boundary)."""
        return self._core.configuration_of(as_array("q", q, 1, (self.n_joints,)))

    def __reduce__(self):
        return (_rebuild_robot, (self._recipe,))

    def __repr__(self) -> str:
        return f"ocqs.Robot({self.name!r}, {self.n_joints} joints)"


def _rebuild_robot(recipe: Tuple) -> Robot:
    kind = recipe[0]
    if kind == "puma600":
        return puma600(loaded=recipe[1])
    if kind == "urdf":
        return from_urdf(*recipe[1:])
    if kind == "urdf_string":
        return from_urdf_string(*recipe[1:])
    if kind == "dh":
        return from_dh(**recipe[1])
    if kind == "spec":
        spec = recipe[1] or {}
        if spec.get("model") == "puma600":
            return puma600(loaded=spec.get("loaded", True))
        if spec.get("urdf"):
            return from_urdf(spec["urdf"], spec.get("base_link"), spec.get("tip_link"))
    raise TaskError(f"robot: cannot rebuild {recipe!r}", field="robot")


def puma600(loaded: bool = True) -> Robot:
    """The PUMA 600 of the paper's Appendix D (``loaded``: link 6 carries the load)."""
    return Robot._wrap(_ocqs.Robot.puma600(bool(loaded)), ("puma600", bool(loaded)))


def from_dh(rows: Sequence[Sequence[Any]], masses: Sequence[float], coms: Any, inertias: Any,
            name: Optional[str] = None) -> Robot:
    """A robot from a standard DH table (T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i); radians, metres).

    ``rows``: per joint ``(theta_offset, d, a, alpha)`` for a revolute joint, or
    ``("prismatic", theta, d_offset, a, alpha)``; ``masses`` (N,) kg; ``coms`` (N, 3) m in link
    frame i; ``inertias`` (N, 3, 3) kg·m² about the centre of mass, link-frame axes.
    """
    parsed = []
    for i, r in enumerate(rows):
        r = list(r)
        kind = "revolute"
        if r and isinstance(r[0], str):
            kind, r = r[0], r[1:]
        if len(r) != 4:
            raise TaskError(f"rows[{i}]: expected (theta, d, a, alpha), got {rows[i]!r}", field="rows", joint=i)
        parsed.append((kind, *map(float, r)))
    m = as_array("masses", masses, 1)
    c = as_array("coms", coms, 2, (None, 3))
    inert = np.asarray(inertias, dtype=float)
    if inert.ndim != 3 or inert.shape[1:] != (3, 3):
        raise TaskError(f"inertias: expected shape (N, 3, 3), got {inert.shape}", field="inertias")
    core = _ocqs.Robot.from_dh(parsed, m.tolist(), c.tolist(), inert.tolist(), name)
    recipe = ("dh", dict(rows=[tuple(r) for r in rows], masses=m.tolist(), coms=c.tolist(), inertias=inert.tolist(), name=name))
    return Robot._wrap(core, recipe)


def from_urdf(path: "str | os.PathLike[str]", base_link: Optional[str] = None, tip_link: Optional[str] = None) -> Robot:
    """A serial chain read from a URDF file (fixed joints merged; limits read from ``<limit>``).
    A missing, malformed or branching file (without ``tip_link``) raises :class:`ocqs.TaskError`
    naming the file and element."""
    p = os.fspath(path)
    core = _ocqs.Robot.from_urdf(p, base_link, tip_link)
    # rebuilt by its absolute path, so that a pickle loads from any working directory
    return Robot._wrap(core, ("urdf", os.path.abspath(p), base_link, tip_link))


def from_urdf_string(xml: str, base_link: Optional[str] = None, tip_link: Optional[str] = None) -> Robot:
    """As :func:`from_urdf`, from the XML text."""
    return Robot._wrap(_ocqs.Robot.from_urdf_string(xml, base_link, tip_link), ("urdf_string", xml, base_link, tip_link))


__all__ = ["Robot", "puma600", "from_dh", "from_urdf", "from_urdf_string"]


def urdf_search_path() -> List[str]:
    """Directories searched for a task file's relative ``robot.urdf`` path that is not found next
    to the file: the entries of the ``OCQS_URDF_PATH`` environment variable (``os.pathsep``
    separated), then example-robot-data's ``robots`` directory when that package is installed (so
    ``examples/ur5.toml`` names ``ur_description/urdf/ur5_robot.urdf`` portably)."""
    dirs = [d for d in os.environ.get("OCQS_URDF_PATH", "").split(os.pathsep) if d]
    erd = _example_robot_data_dir()
    if erd is not None and erd not in dirs:
        dirs.append(erd)
    return dirs


def _example_robot_data_dir() -> Optional[str]:
    import site
    import sys

    rel = os.path.join("share", "example-robot-data", "robots")
    bases = [sys.prefix]
    try:
        bases += site.getsitepackages()
    except AttributeError:  # some virtualenvs
        pass
    for base in bases:
        for cand in (os.path.join(base, rel), os.path.join(base, "cmeel.prefix", rel)):
            if os.path.isdir(cand):
                return cand
    return None


def _export_urdf_search_path() -> None:
    """Make :func:`urdf_search_path` the engine's (which reads ``OCQS_URDF_PATH``)."""
    os.environ["OCQS_URDF_PATH"] = os.pathsep.join(urdf_search_path())
