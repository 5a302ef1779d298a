"""The splines of Appendices A and C against independent computations: scipy's CubicSpline where the
formulations coincide, a dense numpy solve of the paper's system, and the boundary conditions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline, CubicSpline, PPoly

import ocqs
from ocqs.spline import clamped_cubic, hermite_equal_interval


def _random_knots(rng, m):
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 2.0, m - 1))])
    y = rng.normal(scale=3.0, size=m)
    return t, y


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(4, 40))
def test_clamped_spline_equals_scipy_with_the_derived_knots(seed, m):
    rng = np.random.default_rng(seed)
    t, y = _random_knots(rng, m)
    v0, a0, vn, an = rng.normal(size=4)
    s = clamped_cubic(t, y, v0, a0, vn, an)
    # given knots are kept; the two derived ones come from A.10 / A.11
    keep = np.ones(m, bool)
    keep[[1, m - 2]] = False
    np.testing.assert_array_equal(s.positions[keep], y[keep])
    # with every knot given (the derived ones too) and the end slopes clamped, scipy's spline is the
    # unique C2 cubic spline through them: it must be ours, and its end curvatures our presets
    ref = CubicSpline(t, s.positions, bc_type=((1, v0), (1, vn)))
    ours = PPoly(s.ppoly_coeffs(), t)
    tt = np.linspace(t[0], t[-1], 400)
    for nu in range(4):
        np.testing.assert_allclose(ours(tt, nu), ref(tt, nu), rtol=1e-8, atol=1e-8 * (1 + np.abs(ref(tt, nu)).max()))
    np.testing.assert_allclose([ref(t[0], 2), ref(t[-1], 2)], [a0, an], atol=1e-8 * (1 + abs(a0) + abs(an)))


def test_clamped_spline_is_c2_and_meets_its_boundary(rng):
    t, y = _random_knots(rng, 24)
    s = clamped_cubic(t, y, 0.5, -0.2, -1.0, 0.3)
    pp = PPoly(s.ppoly_coeffs(), t)
    eps = 1e-9
    for nu in range(3):
        left = pp(t[1:-1] - eps, nu)
        right = pp(t[1:-1] + eps, nu)
        np.testing.assert_allclose(left, right, atol=1e-6)
    np.testing.assert_allclose([pp(t[0], 1), pp(t[0], 2), pp(t[-1], 1), pp(t[-1], 2)], [0.5, -0.2, -1.0, 0.3], atol=1e-10)
    np.testing.assert_allclose(pp(t, 2), s.accelerations, atol=1e-9)


def test_clamped_spline_bad_input():
    with pytest.raises(ocqs.TaskError):
        clamped_cubic([0, 1, 2], [0, 1, 2])
    with pytest.raises(ocqs.TaskError):
        clamped_cubic([0, 1, 1, 2], [0, 1, 2, 3])
    with pytest.raises(ocqs.TaskError):
        clamped_cubic([0, 1, 2, 3], [0, np.nan, 2, 3])


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 30))
def test_hermite_system_matches_a_dense_solve_and_scipy_pieces(seed, l):
    rng = np.random.default_rng(seed)
    h = rng.uniform(0.01, 2.0)
    v = rng.normal(size=l + 1)
    start, end = rng.normal(size=2) * 5
    pos, pieces = hermite_equal_interval(h, v, start, end)
    assert pos[0] == start and pos[-1] == end
    # eqs. 38–40 as printed, solved densely: (3θ_{k-1} − 6θ_k + 3θ_{k+1})/h² = (−θ̇_{k-1} − θ̇_k + 2θ̇_{k+1})/h
    n = l - 1
    A = np.zeros((n, n))
    b = np.zeros(n)
    for r in range(n):
        k = r + 1
        A[r, r] = -6 / h**2
        if r > 0:
            A[r, r - 1] = 3 / h**2
        if r < n - 1:
            A[r, r + 1] = 3 / h**2
        b[r] = (-v[k - 1] - v[k] + 2 * v[k + 1]) / h
    b[0] -= 3 * start / h**2
    b[-1] -= 3 * end / h**2
    np.testing.assert_allclose(pos[1:-1], np.linalg.solve(A, b), rtol=1e-9, atol=1e-9 * (1 + np.abs(pos).max()))
    # each sub-interval is the Hermite cubic through its end positions and velocities
    x = h * np.arange(l + 1)
    ref = CubicHermiteSpline(x, pos, v)
    ours = PPoly(np.ascontiguousarray(pieces[:, ::-1].T), x)
    tt = np.linspace(0, x[-1], 200)
    np.testing.assert_allclose(ours(tt), ref(tt), rtol=1e-9, atol=1e-9 * (1 + np.abs(pos).max()))


def test_hermite_is_exact_for_a_true_quadratic():
    # velocities linear and the displacement they imply: the system reproduces the quadratic (eq. 32)
    h_quad, l, v0, v1, p0 = 2.0, 8, 1.0, 3.0, 0.5
    acc = (v1 - v0) / h_quad
    t = np.linspace(0, h_quad, l + 1)
    v = v0 + acc * t
    p1 = p0 + h_quad * (v0 + v1) / 2
    pos, _ = hermite_equal_interval(h_quad / l, v, p0, p1)
    np.testing.assert_allclose(pos, p0 + v0 * t + acc * t**2 / 2, rtol=1e-12)
