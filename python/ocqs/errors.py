"""Exceptions raised by ocqs.

Every invalid input raises :class:`TaskError` (a :class:`ValueError`) whose message names the field,
the joint and the via point (0-based, as in the arrays); a task no trajectory can meet raises
:class:`InfeasibleError` saying which limit and where. Both derive from :class:`OcqsError`.
"""

from __future__ import annotations

from typing import Optional


class OcqsError(Exception):
    """Base class of every ocqs error. ``field``, ``joint`` and ``via_point`` locate the problem."""

    def __init__(
        self,
        message: str,
        *,
        field: Optional[str] = None,
        joint: Optional[int] = None,
        via_point: Optional[int] = None,
    ) -> None:
        super().__init__(message)
        self.field = field
        self.joint = joint
        self.via_point = via_point

    def __reduce__(self):  # keep the location through pickling (plan_many with executors)
        return (_rebuild, (type(self), str(self), self.field, self.joint, self.via_point))


def _rebuild(cls, message, field, joint, via_point):
    return cls(message, field=field, joint=joint, via_point=via_point)


class TaskError(OcqsError, ValueError):
    """Invalid input: the message names the field, joint and via point."""


class InfeasibleError(OcqsError):
    """No trajectory can meet the limits; the message says which limit and where."""


class MemoryBudgetError(TaskError, MemoryError):
    """A size the caller chose (a sample rate, an evaluation array, ``quad_divisions``) would take
    more memory than the budget allows (4 GiB, or the ``OCQS_MEMORY_BUDGET`` environment variable
    in bytes); raised before anything is allocated, saying how much it would take. It is both a
    :class:`TaskError` (bad input) and a :class:`MemoryError`."""


__all__ = ["OcqsError", "TaskError", "InfeasibleError", "MemoryBudgetError"]
