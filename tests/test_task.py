"""The task model of paper §II and its validation: every invalid task is a TaskError naming the
field, joint and via point; nothing crashes the interpreter."""

import pickle

import numpy as np
import pytest

import ocqs
from conftest import simple_task


def test_puma600_case_matches_tables_1_and_2(puma):
    assert puma.via_points.shape == (8, 6)
    assert puma.angle_unit == "deg"
    np.testing.assert_array_equal(puma.via_points[0], [10, 15, 45, 5, 10, 6])
    np.testing.assert_array_equal(puma.via_points[-1], [-50, 10, 50, -30, 10, 20])
    np.testing.assert_array_equal(puma.limits.velocity, [100, 95, 100, 150, 130, 110])
    np.testing.assert_array_equal(puma.limits.acceleration, [45, 40, 75, 70, 90, 80])
    np.testing.assert_array_equal(puma.limits.jerk, [60, 60, 55, 70, 75, 70])
    np.testing.assert_array_equal(puma.limits.torque, [97.6, 186.4, 89.4, 24.2, 20.1, 21.3])
    np.testing.assert_array_equal(puma.limits.position[3], [-110, 170])
    assert puma.robot.name.startswith("puma600") and puma.robot.n_joints == 6
    assert puma.intervals is None
    np.testing.assert_array_equal(puma.start_velocity, np.zeros(6))


def test_given_values_are_exposed_read_only():
    t = simple_task(intervals=[1.0, 2.0], start_velocity=[0.5, -1.0])
    np.testing.assert_array_equal(t.intervals, [1.0, 2.0])
    np.testing.assert_array_equal(t.start_velocity, [0.5, -1.0])
    with pytest.raises(ValueError):
        t.via_points[0, 0] = 5.0


def test_task_pickles():
    t = simple_task(intervals=[1.0, 2.0])
    back = pickle.loads(pickle.dumps(t))
    np.testing.assert_array_equal(back.via_points, t.via_points)
    np.testing.assert_array_equal(back.intervals, t.intervals)
    p = pickle.loads(pickle.dumps(ocqs.examples.puma600()))
    assert p.robot.name.startswith("puma600")


GOOD = dict(via_points=[[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]], velocity=[1.0, 2.0], acceleration=[2.0, 3.0], jerk=[5.0, 6.0])


@pytest.mark.parametrize(
    "change, field, joint, via",
    [
        (dict(via_points=[[0.0, 1.0], [np.nan, 0.0], [1.0, 1.0]]), "via_points", 0, 1),
        (dict(via_points=[[0.0, 1.0], [1.0, np.inf], [1.0, 1.0]]), "via_points", 1, 1),
        (dict(via_points=[[0.0, 1.0]]), "via_points", None, None),
        (dict(via_points=[0.0, 1.0, 2.0]), "via_points", None, None),
        (dict(via_points=np.zeros((3, 2, 1))), "via_points", None, None),
        (dict(via_points=[[0.0, 1.0], [1.0], [1.0, 1.0]]), "via_points", None, None),
        (dict(via_points=[["a", 1.0], [1.0, 2.0]]), "via_points", None, None),
        (dict(velocity=[1.0, 0.0]), "velocity", 1, None),
        (dict(velocity=[-1.0, 1.0]), "velocity", 0, None),
        (dict(acceleration=[1.0, np.nan]), "acceleration", 1, None),
        (dict(jerk=[1.0, 2.0, 3.0]), "jerk", None, None),
        (dict(jerk=[[1.0, 2.0]]), "jerk", None, None),
        (dict(position=[[-5, 5], [2, -2]]), "position", 1, None),
        (dict(position=[[-5, 5], [-0.5, 5]]), "via_points", 1, 1),
        (dict(position=[[-5, 5]]), "position", None, None),
        (dict(position=[-5, 5]), "position", None, None),
        (dict(start_velocity=[1.5, 0.0]), "start_velocity", 0, None),
        (dict(end_velocity=[0.0, -2.5]), "end_velocity", 1, None),
        (dict(start_acceleration=[0.0, 3.5]), "start_acceleration", 1, None),
        (dict(end_acceleration=[np.nan, 0.0]), "end_acceleration", 0, None),
        (dict(intervals=[1.0, 0.0]), "intervals", None, 1),
        (dict(intervals=[1.0, -2.0]), "intervals", None, 1),
        (dict(intervals=[1.0]), "intervals", None, None),
        (dict(intervals=[np.nan, 1.0]), "intervals", None, 0),
        (dict(angle_unit="grad"), "angle_unit", None, None),
        (dict(angle_unit=3), "angle_unit", None, None),
        (dict(torque=[1.0, 1.0]), "torque", None, None),
        (dict(robot="puma"), "robot", None, None),
    ],
)
def test_invalid_task_raises_task_error_naming_it(change, field, joint, via):
    kw = dict(GOOD)
    kw.update(change)
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.Task(**kw)
    e = info.value
    assert isinstance(e, ValueError) and isinstance(e, ocqs.OcqsError)
    assert e.field == field, str(e)
    assert field in str(e)
    if joint is not None:
        assert e.joint == joint and f"joint {joint}" in str(e)
    if via is not None:
        assert e.via_point == via and f"via point {via}" in str(e)


def test_robot_joint_count_must_match():
    with pytest.raises(ocqs.TaskError, match="robot"):
        simple_task(robot=ocqs.robots.puma600(), torque=[1.0, 1.0])


def test_unknown_method_and_path_are_task_errors(puma):
    with pytest.raises(ocqs.TaskError, match="method"):
        ocqs.plan(puma, method="fastest")
    with pytest.raises(ocqs.TaskError, match="path"):
        ocqs.plan(puma, path="diagonal")


def test_plan_options_are_checked(puma):
    for kw, field in [
        (dict(theta_div=0.0), "theta_div"),
        (dict(theta_div=-1.0), "theta_div"),
        (dict(tol=0.0), "tol"),
        (dict(quad_divisions=1), "quad_divisions"),
        (dict(quad_divisions=2.5), "quad_divisions"),
    ]:
        with pytest.raises(ocqs.TaskError) as info:
            ocqs.plan(puma, method="paper", **kw)
        assert info.value.field == field


def test_toml_round_trip(tmp_path):
    t = simple_task(intervals=[1.0, 2.0], position=[[-5, 5], [-5, 5]])
    p = tmp_path / "t.toml"
    p.write_text(t.to_toml())
    back = ocqs.load_task(p)
    np.testing.assert_array_equal(back.via_points, t.via_points)
    np.testing.assert_array_equal(back.limits.position, t.limits.position)
    np.testing.assert_array_equal(back.intervals, t.intervals)


def test_toml_errors_name_file_line_and_key(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('angle_unit = "deg"\nvia_points = [[0, 1], [1, 2]]\n[limits]\nvelocty = [1, 1]\n')
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.load_task(p)
    msg = str(info.value)
    assert "bad.toml" in msg and "velocty" in msg and "line 4" in msg
    with pytest.raises(ocqs.TaskError, match="cannot read"):
        ocqs.load_task(tmp_path / "missing.toml")


def test_example_task_file_is_the_paper_case(puma):
    import pathlib

    f = ocqs.load_task(pathlib.Path(__file__).parent.parent / "examples" / "puma600.toml")
    np.testing.assert_array_equal(f.via_points, puma.via_points)
    for name in ("velocity", "acceleration", "jerk", "torque", "position"):
        np.testing.assert_array_equal(getattr(f.limits, name), getattr(puma.limits, name))
    assert f.robot.name.startswith("puma600") and f.angle_unit == "deg"
