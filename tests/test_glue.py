"""The Python package is pure glue (issue 16): names, defaults, checks and computations are the
engine's, and the package passes values through; these tests catch a check or list creeping back."""

import pickle

import numpy as np
import pytest

import ocqs
from ocqs import _ocqs


def small_task(unit="rad"):
    return ocqs.Task([[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]], velocity=[1, 2], acceleration=[2, 3], jerk=[5, 6],
                     angle_unit=unit)


class _Reached(Exception):
    """Raised by a stand-in for the engine: the call got that far."""


def test_names_reach_the_engine_unchecked(monkeypatch):
    # the package holds no list of names: whatever is given goes to the engine, which decides
    seen = {}

    def engine_plan(core, **opts):
        seen.update(opts)
        raise _Reached

    monkeypatch.setattr(_ocqs, "plan", engine_plan)
    with pytest.raises(_Reached):
        ocqs.plan(small_task(), method="fastest", path="diagonal")
    assert seen["method"] == "fastest" and seen["path"] == "diagonal"
    assert not hasattr(ocqs.planning, "METHODS") and not hasattr(ocqs.planning, "PATHS")


@pytest.mark.parametrize("kw, field, message", [
    (dict(method="fastest"), "method", "method: unknown method 'fastest'; expected one of paper, strict, lin1983"),
    (dict(path="diagonal"), "path",
     "path: unknown path mode 'diagonal'; expected one of constrained, unconstrained"),
    (dict(quad_divisions=-1), "quad_divisions", "quad_divisions: l must be at least 2, got -1"),
    (dict(quad_divisions=2**70), "quad_divisions", f"quad_divisions: {2**70} is too large"),
])
def test_an_invalid_option_is_the_engines_error(kw, field, message):
    # the message is the one a Rust user gets from OptionValues::resolve (crates/ocqs-core/src/options.rs)
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.plan(small_task(), **kw)
    assert str(info.value) == message
    assert info.value.field == field
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.plan_many([small_task()], **kw)
    assert str(info.value) == message


def test_the_names_and_defaults_are_the_engines():
    assert list(_ocqs.METHODS) == ["paper", "strict", "lin1983"]
    assert list(_ocqs.PATHS) == ["constrained", "unconstrained"]
    assert _ocqs.DEFAULT_TORQUE_RATE == 1000.0
    from ocqs.cli import _parser

    sub = next(a for a in _parser()._actions if a.dest == "command").choices["plan"]
    choices = {a.dest: a.choices for a in sub._actions}
    assert list(choices["method"]) == list(_ocqs.METHODS) and list(choices["path"]) == list(_ocqs.PATHS)
    # nothing given: the engine's defaults (strict, constrained)
    res = ocqs.plan(small_task())
    assert (res.method, res.path) == ("strict", "constrained")


def test_verify_defaults_are_the_engines():
    t = small_task()
    traj = ocqs.plan(t, method="paper", path="unconstrained").trajectory
    a = ocqs.verify(traj, t)
    b = ocqs.verify(traj, t, path="unconstrained", torque_rate=_ocqs.DEFAULT_TORQUE_RATE)
    assert a.max_ratio == b.max_ratio and a.ok == b.ok
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.verify(traj, t, path="diagonal")
    assert info.value.field == "path"


def test_angle_options_are_converted_by_the_engine_per_batch():
    # one value cannot mean radians and degrees: the engine refuses it, naming theta_div
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.plan_many([small_task("rad"), small_task("deg")], method="paper", theta_div=5.0)
    assert info.value.field == "theta_div"
    # a degree task's theta_div is read in degrees: 10 deg is the default, so the same plan
    t = small_task("deg")
    a = ocqs.plan(t, method="paper", path="unconstrained")
    b = ocqs.plan(t, method="paper", path="unconstrained", theta_div=10.0)
    assert a.duration == b.duration
    assert [s.theta_add for s in a.search_history] == [s.theta_add for s in b.search_history]


def test_floors_and_gaps_are_the_engines_and_survive_a_pickle():
    b = ocqs.lower_bound(small_task())
    engine = _ocqs.lower_bound(small_task()._core)
    for path in ("constrained", "unconstrained"):
        assert b.floor(path) == _ocqs.lower_bound_floor(engine, path)
        assert b.gap(3.0, path) == _ocqs.lower_bound_gap(engine, 3.0, path)
    assert b.floor("constrained") == max(b.velocity_acceleration, b.jerk, b.constrained)
    back = pickle.loads(pickle.dumps(b))
    assert back.floor("constrained") == b.floor("constrained")
    np.testing.assert_array_equal(back.per_joint["jerk"], b.per_joint["jerk"])
    with pytest.raises(ocqs.TaskError):
        b.floor("diagonal")


def test_results_come_through_serde_with_their_python_types():
    res = ocqs.plan(small_task("deg"), method="paper", path="unconstrained")
    assert isinstance(res.duration, float)
    assert isinstance(res.trajectory, ocqs.Trajectory)
    assert isinstance(res.verification.passages, np.ndarray) and res.verification.passages.shape == (3, 2)
    assert all(isinstance(v, ocqs.Violation) for v in res.verification.violations)
    assert set(res.verification.max_ratio) <= set(ocqs.verification.QUANTITIES)
    assert all(isinstance(s, tuple) and isinstance(s[0], str) for s in res.stages)
    assert list(res.table[0]) == ["joint", "assumed_time", "initial_time", "search_phases", "searched_paths",
                                  "minimized_time", "compensated_time", "vanished_intervals"]
    assert isinstance(res.bounds.per_joint["velocity_acceleration"], np.ndarray)
    assert res.search_history and isinstance(res.search_history[0], ocqs.SearchStep)


def test_the_cycle_grid_is_the_engines():
    res = ocqs.plan(small_task(), cycle=0.004)
    t = res.trajectory.sample_times()
    assert t[0] == 0.0 and t[-1] == res.trajectory.duration
    np.testing.assert_allclose(np.diff(t), 0.004, rtol=1e-9)
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.plan(small_task()).trajectory.sample_times()
    assert info.value.field == "rate"


BOUNDARY = ("start_velocity", "end_velocity", "start_acceleration", "end_acceleration")


class _Engine:
    """A stand-in for ``_ocqs.Task`` that wraps the real one, so a test can change what it answers."""

    real = _ocqs.Task

    def __init__(self, *args, **kwargs):
        self.core = self.real(*args, **kwargs)

    def __getattr__(self, name):
        return getattr(self.core, name)


def test_a_boundary_not_given_is_the_engines_zeros(monkeypatch):
    t = small_task("deg")
    for name in BOUNDARY:
        v = getattr(t, name)
        assert v.dtype == np.float64 and v.shape == (2,) and not v.flags.writeable
        np.testing.assert_array_equal(v, [0.0, 0.0])
        assert v.tolist() == t._core.boundary()[name]
    assert not any(name in t.to_toml() for name in BOUNDARY)  # nothing given, nothing written
    # given values come back exactly as given, in the task's unit
    g = ocqs.Task(t.via_points, velocity=[1, 2], acceleration=[2, 3], jerk=[5, 6], start_velocity=[0.1, -0.3],
                  angle_unit="deg")
    assert g.start_velocity.tolist() == [0.1, -0.3] and g.end_velocity.tolist() == [0.0, 0.0]
    assert pickle.loads(pickle.dumps(g)).start_velocity.tolist() == [0.1, -0.3]

    # the package holds no default of its own: it shows what the engine answers
    class Engine(_Engine):
        def boundary(self):
            return {k: [7.0] * len(v) for k, v in self.core.boundary().items()}

    monkeypatch.setattr(_ocqs, "Task", Engine)
    assert small_task().end_acceleration.tolist() == [7.0, 7.0]


def test_a_mixed_limit_list_is_read_by_the_engine(monkeypatch):
    seen = []

    class Engine(_Engine):
        def __init__(self, *args, **kwargs):
            seen.append(args)
            super().__init__(*args, **kwargs)

    via = [[0.0, 0.0], [1.0, -0.5], [0.5, 0.5]]
    mixed = dict(velocity=[1.0, np.array([-0.5, 2.0])], acceleration=[[-1.0, 3.0], np.float64(2.0)], jerk=[5.0, 5.0])
    monkeypatch.setattr(_ocqs, "Task", Engine)
    ocqs.Task(via, **mixed)
    # the package passes the list as given (plain numbers); turning it into ranges is the engine's
    (args,) = seen
    assert args[1:4] == ([1.0, [-0.5, 2.0]], [[-1.0, 3.0], 2.0], [5.0, 5.0])
    monkeypatch.undo()

    t = ocqs.Task(via, **mixed)
    np.testing.assert_array_equal(t.limits.velocity, [[-1.0, 1.0], [-0.5, 2.0]])
    np.testing.assert_array_equal(t.limits.acceleration, [[-1.0, 3.0], [-2.0, 2.0]])
    np.testing.assert_array_equal(t.limits.jerk, [5.0, 5.0])
    assert not t.limits.velocity.flags.writeable
    # planned within the symmetric part of each range, verified against the exact ranges
    res = ocqs.plan(t, method="strict", path="unconstrained")
    assert res.verification.ok
    qd = res.trajectory.sample(200.0).qd
    assert np.abs(qd[:, 1]).max() <= 0.5 * (1 + 1e-9)
    up = ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0]), np.array([[1.5], [0.0]]))] * 2)
    one = ocqs.Task([[0.0, 0.0], [0.0, 0.0]], **mixed)
    # 1.5 upward breaks joint 0's [-1, 1], not joint 1's [-0.5, 2]
    violations = ocqs.verify(up, one).violations
    assert [v.joint for v in violations if v.quantity == "velocity"] == [0]
    assert pickle.loads(pickle.dumps(t)).limits.velocity.tolist() == t.limits.velocity.tolist()


@pytest.mark.parametrize("velocity, joint, word", [
    ([1.0, [-0.5, 2.0, 3.0]], 1, "range"),
    ([[-0.5, 2.0], "fast"], 1, "'fast'"),
    ([[-0.5, 2.0], None], 1, "None"),
    ([1.0, [0.5, 2.0]], 1, "0 inside"),
    ([[-0.5, 2.0], -1.0], 1, "a magnitude must be > 0, got -1"),
    ([[-0.5, 2.0], 1.0, [-1.0]], 2, "range"),
])
def test_a_bad_entry_of_a_mixed_limit_list_names_the_joint(velocity, joint, word):
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.Task([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]], velocity=velocity + [1.0] * (3 - len(velocity)),
                  acceleration=[1.0] * 3, jerk=[1.0] * 3)
    e = info.value
    assert (e.field, e.joint) == ("velocity", joint), str(e)
    assert f"velocity (joint {joint})" in str(e) and word in str(e), str(e)


def test_the_task_spec_and_timing_come_through_serde(monkeypatch, tmp_path):
    seen = []

    class Engine(_Engine):
        def __init__(self, *args, **kwargs):
            seen.append(args)
            super().__init__(*args, **kwargs)

    timing = {"cycle": np.float64(0.01), "via_times": np.array([0.0, 1.0, 2.5]), "velocity_scaling": None}
    monkeypatch.setattr(_ocqs, "Task", Engine)
    ocqs.Task([[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]], velocity=[1, 2], acceleration=[2, 3], jerk=[5, 6], timing=timing)
    # the table reaches the engine as plain Python values (no JSON text), None left out
    assert seen[0][-1] == {"cycle": 0.01, "via_times": [0.0, 1.0, 2.5]}
    monkeypatch.undo()
    assert not hasattr(_ocqs.Task, "spec_json")

    t = ocqs.Task([[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]], velocity=[1, [-0.5, 2]], acceleration=[2, 3], jerk=[5, 6],
                  start_velocity=[0.5, 0.0], timing=timing, angle_unit="deg")
    spec = t._core.spec()
    assert spec["timing"] == {"via_times": [0.0, 1.0, 2.5], "cycle": 0.01}
    assert spec["angle_unit"] == "deg" and spec["boundary"] == {"start_velocity": [0.5, 0.0]}
    assert [list(v) if isinstance(v, (list, tuple)) else v for v in spec["limits"]["velocity"]] == [1.0, [-0.5, 2.0]]
    assert t.timing == {"via_times": [0.0, 1.0, 2.5], "cycle": 0.01}
    # a task file's table comes back the same way
    path = tmp_path / "t.toml"
    path.write_text(t.to_toml())
    back = ocqs.load_task(path)
    assert back.timing == t.timing and back.limits.velocity.tolist() == [[-1.0, 1.0], [-0.5, 2.0]]
    # the engine's schema checks the table, naming the field
    for bad, field, word in [({"cylce": 0.01}, "timing", "unknown field `cylce`"),
                             ({"cycle": "fast"}, "timing", "str"), ({"cycle": -1.0}, "cycle", "> 0")]:
        with pytest.raises(ocqs.TaskError) as info:
            ocqs.Task(t.via_points, velocity=[1, 2], acceleration=[2, 3], jerk=[5, 6], timing=bad)
        assert info.value.field == field and word in str(info.value), str(info.value)
