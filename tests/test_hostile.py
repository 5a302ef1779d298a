"""Hostile input through the Python API (issue 17), as Hypothesis draws it: whatever goes in, what
comes out is a value or an ``ocqs`` error (TaskError / InfeasibleError / MemoryBudgetError) — never
another exception, a crash, or a plan whose verification is not the verifier's verdict.

The Rust side has the same harness over the engine's entry points (crates/ocqs-core/tests/hostile.rs
and the fuzz targets in fuzz/); docs/robustness.md has the long runs' numbers.
"""

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ocqs

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: Anything a user may pass where a number or an array is expected.
junk = st.one_of(
    st.none(), st.booleans(), st.integers(-10**30, 10**30), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5), st.binary(max_size=5), st.lists(st.floats(), max_size=3),
    st.lists(st.lists(st.floats(), max_size=3), max_size=3), st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
)

finite_or_not = st.floats(allow_nan=True, allow_infinity=True, width=64)


def ocqs_or_value(fn, *args, **kw):
    """Call ``fn``: a value, or an ocqs error (the only exceptions bad input may raise)."""
    try:
        return fn(*args, **kw)
    except ocqs.OcqsError:
        return None


@SETTINGS
@given(via=junk, v=junk, a=junk, j=junk, pos=junk, h=junk, unit=junk)
def test_task_construction_from_junk(via, v, a, j, pos, h, unit):
    ocqs_or_value(ocqs.Task, via, v, a, j, position=pos, intervals=h, angle_unit=unit)


@SETTINGS
@given(st.data())
def test_task_construction_from_shaped_numbers(data):
    n = data.draw(st.integers(0, 4))
    nj = data.draw(st.integers(0, 3))
    arr = lambda *shape: np.array(data.draw(st.lists(finite_or_not, min_size=math.prod(shape),  # noqa: E731
                                                     max_size=math.prod(shape)))).reshape(shape)
    t = ocqs_or_value(ocqs.Task, arr(n, nj), arr(nj), arr(nj), arr(nj))
    if t is not None:
        assert np.all(np.isfinite(t.via_points)) and np.all(t.limits.velocity > 0)


def small_task(data):
    """1–3 joints, 2–5 via points; limits log-uniform over 12 decades around a base scale that
    spans 12 decades itself; via points at a scale of their own."""
    nj = data.draw(st.integers(1, 3))
    nv = data.draw(st.integers(2, 5))
    base = 10.0 ** data.draw(st.floats(-6, 6))
    reach = 10.0 ** data.draw(st.floats(-6, 6))
    via = reach * np.array(data.draw(st.lists(st.floats(-1, 1), min_size=nv * nj, max_size=nv * nj))).reshape(nv, nj)
    lim = lambda: base * 10.0 ** np.array(data.draw(st.lists(st.floats(-6, 6), min_size=nj, max_size=nj)))  # noqa: E731
    return ocqs_or_value(ocqs.Task, via, lim(), lim(), lim())


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_plans_at_any_scale_are_verified_or_typed_errors(data):
    task = small_task(data)
    if task is None:
        return
    method, path = data.draw(st.sampled_from([("paper", "unconstrained"), ("paper", "constrained"),
                                              ("strict", "unconstrained"), ("strict", "constrained"),
                                              ("lin1983", "constrained")]))
    res = ocqs_or_value(ocqs.plan, task, method=method, path=path)
    if res is None:
        return
    assert math.isfinite(res.duration) and res.duration > 0
    # the reported verification is the verifier's own verdict on the returned trajectory
    assert ocqs.verify(res.trajectory, task, path=path).ok == res.verification.ok


@SETTINGS
@given(rate=junk, t=junk, order=junk)
def test_trajectory_calls_with_junk(rate, t, order):
    traj = _traj()
    ocqs_or_value(traj.sample, rate)
    ocqs_or_value(traj, t, order=order)


@SETTINGS
@given(rate=st.floats(allow_nan=True, allow_infinity=True))
def test_sample_rates_of_any_size(rate):
    s = ocqs_or_value(_traj().sample, rate)
    if s is not None:
        assert s.t[0] == 0 and s.t[-1] == _traj().duration and np.all(np.diff(s.t) > 0)


@SETTINGS
@given(st.text(max_size=300))
def test_trajectory_json_from_any_text(text):
    ocqs_or_value(ocqs.Trajectory.from_json, text)


@SETTINGS
@given(st.binary(max_size=300))
def test_task_files_and_trajectory_files_of_any_bytes(tmp_path_factory, blob):
    d = tmp_path_factory.mktemp("hostile")
    p = d / "x.toml"
    p.write_bytes(blob)
    ocqs_or_value(ocqs.load_task, p)
    ocqs_or_value(ocqs.Trajectory.load, p)


@SETTINGS
@given(st.text(alphabet="<>/=\" abcdefghijklmnoprstuvwxyz", max_size=300), st.integers(0, 400))
def test_urdf_text_of_any_shape(text, depth):
    ocqs_or_value(ocqs.robots.from_urdf_string, "<a>" * depth + text + "</a>" * depth)


@SETTINGS
@given(kw=st.dictionaries(st.sampled_from(["theta_div", "tol", "quad_divisions", "search", "torque_rate", "corridor"]),
                          junk, max_size=3))
def test_plan_options_of_any_type(kw):
    ocqs_or_value(ocqs.plan, _task(), method="paper", **kw)


@SETTINGS
@given(name=st.text(max_size=8).filter(lambda s: "\x00" not in s and "/" not in s))
def test_writes_to_odd_names_are_typed_errors_or_files(tmp_path_factory, name):
    # no "/" in the name: every target stays inside the test's folder (or is that folder, "..")
    d = tmp_path_factory.mktemp("w")
    target = os.path.join(str(d), name) if name not in ("", "-") else str(d / "plain.json")
    ocqs_or_value(_traj().save, target)
    assert not [f for f in os.listdir(d) if f.startswith(".ocqs-")]


_CACHE = {}


def _task():
    if "task" not in _CACHE:
        _CACHE["task"] = ocqs.Task([[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]], velocity=[1, 2], acceleration=[2, 3], jerk=[5, 6])
    return _CACHE["task"]


def _traj():
    if "traj" not in _CACHE:
        _CACHE["traj"] = ocqs.plan(_task(), method="strict").trajectory
    return _CACHE["traj"]


def test_the_harness_can_fail():
    """The helper lets only ocqs errors through: anything else reaches the test."""
    with pytest.raises(ZeroDivisionError):
        ocqs_or_value(lambda: 1 / 0)
