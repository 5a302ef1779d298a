"""The ROS 2 export: every field of trajectory_msgs/msg/JointTrajectory, SI units, efforts from the
robot's inverse dynamics, and a YAML text checked against the message definitions the way
`ros2 topic pub` fills a message (ROS itself is not installable here)."""

import math
import pathlib
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ocqs
from ocqs import export

yaml = pytest.importorskip("yaml")

MSG = pathlib.Path(__file__).resolve().parent / "data" / "ros2_joint_trajectory.msg"
ROOT = "trajectory_msgs/msg/JointTrajectory"
INT_RANGE = {"int32": (-(2**31), 2**31 - 1), "uint32": (0, 2**32 - 1)}


def message_definitions():
    """{type name: [(field, type)]} from the fixture (the .msg files of ROS 2)."""
    defs, current = {}, None
    for line in MSG.read_text().splitlines():
        line = line.strip()
        if line.startswith("==="):
            current = line[3:].strip()
            defs[current] = []
        elif line and not line.startswith("#") and current:
            ftype, name = line.split()
            defs[current].append((name, ftype))
    return defs


def resolve(ftype, package, defs):
    """A field type's full name (a bare name is in the package of the message using it)."""
    base = ftype[:-2] if ftype.endswith("[]") else ftype
    if "/" in base:
        pkg, name = base.split("/")
        full = f"{pkg}/msg/{name}"
    else:
        full = f"{package}/msg/{base}"
    return full if full in defs else base


def check_message(value, type_name, defs, where="msg"):
    """rosidl_runtime_py.set_message_fields' rules: the value is a dict whose keys are fields of the
    message (no other key); nested messages are dicts, arrays lists; float64 elements are Python
    floats (the generated setters assert it), int32/uint32 ints in range, strings str. Returns
    the set of fields seen anywhere (to check that every field was filled)."""
    fields = dict(defs[type_name])
    assert isinstance(value, dict), f"{where}: a message must be a mapping, got {type(value).__name__}"
    unknown = set(value) - set(fields)
    assert not unknown, f"{where}: {type_name} has no field {sorted(unknown)}"
    seen = set()
    package = type_name.split("/")[0]
    for name, ftype in fields.items():
        seen.add(f"{type_name}.{name}")
        assert name in value, f"{where}.{name}: missing"
        v = value[name]
        array = ftype.endswith("[]")
        elems = v if array else [v]
        if array:
            assert isinstance(v, list), f"{where}.{name}: {ftype} needs a list"
        full = resolve(ftype, package, defs)
        for i, e in enumerate(elems):
            at = f"{where}.{name}[{i}]" if array else f"{where}.{name}"
            if full in defs:
                seen |= check_message(e, full, defs, at)
            elif full == "float64":
                assert type(e) is float and math.isfinite(e), f"{at}: float64 needs a float, got {e!r}"
            elif full in INT_RANGE:
                lo, hi = INT_RANGE[full]
                assert type(e) is int and lo <= e <= hi, f"{at}: {full} out of range: {e!r}"
            elif full == "string":
                assert isinstance(e, str), f"{at}: string needs str, got {e!r}"
            else:  # pragma: no cover - the fixture has no other type
                raise AssertionError(f"{at}: unknown type {full}")
    return seen


@pytest.fixture(scope="module")
def puma_plan():
    return ocqs.plan(ocqs.examples.puma600(), method="strict", path="unconstrained")


def test_the_fixture_is_read():
    defs = message_definitions()
    assert dict(defs[ROOT]) == {"header": "std_msgs/Header", "joint_names": "string[]",
                                "points": "JointTrajectoryPoint[]"}
    assert [n for n, _ in defs["trajectory_msgs/msg/JointTrajectoryPoint"]] == [
        "positions", "velocities", "accelerations", "effort", "time_from_start"]


def test_every_field_in_si_with_efforts(puma_plan):
    traj = puma_plan.trajectory
    msg = traj.to_joint_trajectory(rate=10.0, frame_id="base_link")
    defs = message_definitions()
    seen = check_message(msg, ROOT, defs)
    assert seen == {f"{t}.{n}" for t, fs in defs.items() for n, _ in fs}, "a field was not filled"
    assert msg["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "base_link"}
    # the robot's joint names (the PUMA model's own)
    assert msg["joint_names"] == traj.robot.joint_names
    s = traj.sample(10.0)
    assert len(msg["points"]) == len(s.t)
    robot = ocqs.robots.puma600(loaded=True)
    for p, t, q, qd, qdd in list(zip(msg["points"], s.t, s.q, s.qd, s.qdd))[::9]:
        tt = p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9
        assert abs(tt - t) <= 1e-9
        np.testing.assert_allclose(p["positions"], np.radians(q), rtol=1e-15)
        np.testing.assert_allclose(p["accelerations"], np.radians(qdd), rtol=1e-14, atol=1e-15)
        # effort: inverse dynamics of the task's robot at that state, in radians (independent call)
        tau = robot.inverse_dynamics(np.radians(q), np.radians(qd), np.radians(qdd))
        np.testing.assert_allclose(p["effort"], tau, rtol=1e-9, atol=1e-9)


def test_joint_names_defaults_and_errors():
    task = ocqs.Task([[0.0, 0.0], [1.0, 1.0]], velocity=[1.0, 1.0], acceleration=[1.0, 1.0], jerk=[1.0, 1.0])
    traj = ocqs.plan(task, method="strict").trajectory
    msg = traj.to_joint_trajectory()
    assert msg["joint_names"] == ["joint_1", "joint_2"]
    assert all(p["effort"] == [] for p in msg["points"])  # no robot: no efforts
    # no rate and no cycle: 100 Hz
    assert len(msg["points"]) == len(traj.sample(100.0).t)
    for bad in (["a"], ["a", "b", "c"], "ab"):
        with pytest.raises(ocqs.TaskError) as e:
            traj.to_joint_trajectory(joint_names=bad)
        assert e.value.field == "joint_names"
    with pytest.raises(ocqs.TaskError) as e:
        traj.to_joint_trajectory(robot=ocqs.robots.puma600())
    assert e.value.field == "robot"


def test_the_yaml_is_what_ros2_topic_pub_takes(puma_plan):
    msg = puma_plan.trajectory.to_joint_trajectory(rate=5.0, joint_names=["j 1", 'j"2', "j3", "j4", "j5", "j:6"],
                                                   frame_id="world")
    text = export.joint_trajectory_yaml(msg)
    loaded = yaml.safe_load(text)
    check_message(loaded, ROOT, message_definitions())
    # what was sent is what ROS reads: exactly (every float as its shortest round-trip decimal)
    assert loaded == msg


def test_the_robot_travels_with_the_trajectory(puma_plan, tmp_path):
    traj = pickle.loads(pickle.dumps(puma_plan.trajectory))
    assert traj.robot is not None
    assert traj.to_joint_trajectory(rate=2.0) == puma_plan.trajectory.to_joint_trajectory(rate=2.0)
    path = tmp_path / "m.yaml"
    export.write_joint_trajectory_yaml(traj, path, rate=2.0)
    assert yaml.safe_load(path.read_text()) == traj.to_joint_trajectory(rate=2.0)


def test_degrees_are_exported_in_radians():
    deg = ocqs.Task([[0.0], [90.0]], velocity=[30.0], acceleration=[60.0], jerk=[200.0], angle_unit="deg")
    traj = ocqs.plan(deg, method="strict").trajectory
    last = traj.to_joint_trajectory(rate=50.0)["points"][-1]
    assert last["positions"][0] == pytest.approx(math.pi / 2, rel=1e-15)


@settings(max_examples=200, deadline=None)
@given(x=st.floats(allow_nan=False, allow_infinity=False) | st.sampled_from([0.0, -0.0, 1e-5, 1e16, 5e-324, 1.0]))
def test_yaml_floats_read_back_as_the_same_float(x):
    loaded = yaml.safe_load(f"v: {export._yaml_float(x)}")["v"]
    assert type(loaded) is float and loaded == x


@settings(max_examples=200, deadline=None)
@given(t=st.floats(0.0, 1e6))
def test_time_from_start_is_sec_and_nanosec(t):
    d = export._sec_nanosec(t)
    assert 0 <= d["nanosec"] < 1_000_000_000 and d["sec"] >= 0
    assert abs(d["sec"] + d["nanosec"] * 1e-9 - t) <= 0.5e-9 + 1e-15 * t
