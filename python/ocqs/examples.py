"""Example tasks."""

from __future__ import annotations

from . import _ocqs
from .robots import puma600 as _puma600_robot
from .task import Task


def puma600(loaded: bool = True) -> Task:
    """The paper's case (§V): Tables 1–2 via points and limits, Appendix D joint ranges, torque
    limits, and the PUMA 600 robot (loaded link 6); ``angle_unit="deg"``; no intervals (the planner
    chooses them by global scaling)."""
    core = _ocqs.example_task("puma600")
    return Task._from_core(core, robot=_puma600_robot(loaded=loaded))


__all__ = ["puma600"]
