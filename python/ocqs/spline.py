"""The splines of the paper's appendices (the planners use them; exposed for users and checks).

* :func:`clamped_cubic` — Appendix A (Lin et al. 1983): a cubic spline with velocity and
  acceleration preset at both ends; the positions of the 2nd and next-to-last knots are derived.
* :func:`hermite_equal_interval` — Appendix C / eqs. 36–41: l equal sub-intervals with prescribed
  velocities and end positions; interior positions from the paper's tridiagonal system.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _ocqs
from ._convert import as_array


class ClampedCubic(NamedTuple):
    times: np.ndarray
    #: knot positions; entries 1 and m−2 are the derived ones (A.10, A.11)
    positions: np.ndarray
    accelerations: np.ndarray
    #: (m−1, 4) ascending local powers per piece
    pieces: np.ndarray

    def ppoly_coeffs(self) -> np.ndarray:
        """(4, m−1) in scipy.interpolate.PPoly's convention (highest power first)."""
        return np.ascontiguousarray(self.pieces[:, ::-1].T)


def clamped_cubic(times, positions, start_velocity=0.0, start_acceleration=0.0, end_velocity=0.0,
                  end_acceleration=0.0) -> ClampedCubic:
    """Fit the clamped cubic spline of Appendix A in O(m); ``positions[1]`` and ``positions[-2]``
    are ignored (derived). Needs at least 4 knots."""
    t = as_array("times", times, 1)
    p = as_array("positions", positions, 1)
    pos, acc, pieces = _ocqs.clamped_cubic(t.tolist(), p.tolist(), (float(start_velocity), float(start_acceleration),
                                                                     float(end_velocity), float(end_acceleration)))
    return ClampedCubic(t, pos, acc, pieces)


def hermite_equal_interval(h: float, velocities, start: float, end: float):
    """Solve eqs. 38–41 for the interior positions of l = len(velocities) − 1 sub-intervals of length
    ``h``; returns ``(positions (l+1,), pieces (l, 4))``."""
    v = as_array("velocities", velocities, 1)
    return _ocqs.hermite_equal_interval(float(h), v.tolist(), float(start), float(end))


__all__ = ["clamped_cubic", "hermite_equal_interval", "ClampedCubic"]
