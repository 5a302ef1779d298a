"""The Trajectory contract: evaluation of every order agrees with scipy's PPoly, pieces round-trip,
JSON is lossless, bad times and orders are ValueErrors."""

import json
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import PPoly

import ocqs


def random_pieces(rng, n_joints=3, duration=4.0):
    pieces = []
    for _ in range(n_joints):
        k = int(rng.integers(1, 12))
        inner = np.sort(rng.uniform(0, duration, k - 1))
        breaks = np.concatenate([[0.0], inner, [duration]])
        breaks = np.unique(breaks)
        coeffs = rng.normal(size=(4, breaks.size - 1))
        pieces.append((breaks, coeffs))
    return pieces


def test_every_order_agrees_with_scipy_ppoly(rng):
    pieces = random_pieces(rng)
    traj = ocqs.Trajectory.from_ppoly(pieces)
    t = np.linspace(0, traj.duration, 1001)
    for order in range(4):
        ours = traj(t, order=order)
        for j, (b, c) in enumerate(pieces):
            ref = PPoly(c, b)(t, nu=order)
            np.testing.assert_allclose(ours[:, j], ref, rtol=1e-12, atol=1e-12)


def test_to_ppoly_round_trips_into_scipy(rng):
    pieces = random_pieces(rng)
    traj = ocqs.Trajectory.from_ppoly([PPoly(c, b) for b, c in pieces])
    for (b0, c0), (b1, c1) in zip(pieces, traj.to_ppoly()):
        np.testing.assert_array_equal(b0, b1)
        np.testing.assert_array_equal(c0, c1)


def test_scalar_and_array_shapes_and_errors(rng):
    traj = ocqs.Trajectory.from_ppoly(random_pieces(rng))
    assert traj(0.5).shape == (3,)
    assert traj(np.array([0.1, 0.2])).shape == (2, 3)
    assert traj(traj.duration).shape == (3,)
    for bad in (-1e-9, traj.duration * (1 + 1e-9), np.nan):
        with pytest.raises(ValueError):
            traj(bad)
    with pytest.raises(ValueError):
        traj(np.array([0.1, 99.0]))
    for order in (-1, 4, 1.5, True):
        with pytest.raises(ValueError):
            traj(0.1, order=order)


def test_lower_order_coefficients_are_padded():
    traj = ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0, 2.0]), np.array([[1.0, 2.0], [0.0, 1.0]]))])
    np.testing.assert_allclose(traj(np.array([0.5, 1.5])), [[0.5], [2.0]])


def test_bad_pieces_are_task_errors():
    with pytest.raises(ocqs.TaskError):
        ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0]), np.zeros((4, 2)))])
    with pytest.raises(ocqs.TaskError):
        ocqs.Trajectory.from_ppoly([(np.array([0.0, 0.0]), np.zeros((4, 1)))])
    with pytest.raises(ocqs.TaskError):  # joints must end together
        ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0]), np.zeros((4, 1))), (np.array([0.0, 2.0]), np.zeros((4, 1)))])
    with pytest.raises(ocqs.TaskError):
        ocqs.Trajectory.from_ppoly([(np.array([1.0, 2.0]), np.zeros((4, 1)))])
    with pytest.raises(ocqs.TaskError):
        ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0]), np.full((4, 1), np.nan))])
    with pytest.raises(ocqs.TaskError):
        ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0]), np.ones((5, 1)))])


def test_json_is_lossless_and_pickles(rng, tmp_path):
    vt = np.array([[0.0, 0.0, 0.0], [4.0, 4.0, 4.0]])
    traj = ocqs.Trajectory.from_ppoly(random_pieces(rng), angle_unit="deg", via_times=vt)
    back = ocqs.Trajectory.from_json(traj.to_json())
    assert back == traj
    assert back.angle_unit == "deg"
    np.testing.assert_array_equal(back.via_times, vt)
    assert json.loads(traj.to_json())["angle_unit"] == "deg"
    assert pickle.loads(pickle.dumps(traj)) == traj
    p = tmp_path / "t.json"
    traj.save(p)
    assert ocqs.Trajectory.load(p) == traj
    assert not list(tmp_path.glob(".ocqs-*")), "no temp file left behind"


def test_sample_includes_both_ends(rng):
    traj = ocqs.Trajectory.from_ppoly(random_pieces(rng, duration=1.005))
    s = traj.sample(100.0)
    assert s.t[0] == 0.0 and s.t[-1] == traj.duration
    assert np.all(np.diff(s.t) > 0)
    np.testing.assert_array_equal(s.qd, traj(s.t, 1))
    with pytest.raises(ValueError):
        traj.sample(0.0)


def test_unit_conversion(rng):
    traj = ocqs.Trajectory.from_ppoly(random_pieces(rng))
    deg = traj.to_unit("deg")
    t = np.linspace(0, traj.duration, 50)
    np.testing.assert_allclose(deg(t, 2), np.degrees(traj(t, 2)), rtol=1e-13)


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 3))
def test_property_agrees_with_ppoly(seed, order):
    rng = np.random.default_rng(seed)
    pieces = random_pieces(rng, n_joints=int(rng.integers(1, 7)), duration=float(rng.uniform(0.1, 50)))
    traj = ocqs.Trajectory.from_ppoly(pieces)
    t = np.sort(rng.uniform(0, traj.duration, 200))
    ours = traj(t, order)
    for j, (b, c) in enumerate(pieces):
        ref = PPoly(c, b)(t, nu=order)
        np.testing.assert_allclose(ours[:, j], ref, rtol=1e-10, atol=1e-9)
