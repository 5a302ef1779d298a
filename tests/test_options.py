"""Timing options (duration, min_duration, via_times, cycle, scaling factors) and asymmetric limits,
through the Python API: what they promise, checked by the independent verifier; bad input named."""

import math
import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ocqs
from conftest import simple_task


def fastest(task, **kw):
    return ocqs.plan(task, method="strict", path="unconstrained", **kw)


@pytest.fixture(scope="module")
def puma_kinematic():
    p = ocqs.examples.puma600()
    return ocqs.Task(p.via_points, velocity=p.limits.velocity, acceleration=p.limits.acceleration, jerk=p.limits.jerk,
                     position=p.limits.position, angle_unit="deg")


def test_duration_is_exact_and_verified(puma_kinematic):
    base = fastest(puma_kinematic)
    res = fastest(puma_kinematic, duration=21.5)
    assert res.duration == 21.5 == res.trajectory.duration
    assert res.verification.ok
    # uniform time scaling: the velocity ratio divided by k (an independent check: the verifier's)
    k = 21.5 / base.duration
    assert res.verification.max_ratio["velocity"] * k == pytest.approx(base.verification.max_ratio["velocity"], rel=1e-9)
    assert any("slower" in n for n in res.notes)


def test_below_the_minimum_gives_the_minimum(puma_kinematic):
    base = fastest(puma_kinematic)
    with pytest.raises(ocqs.InfeasibleError) as e:
        fastest(puma_kinematic, duration=base.duration / 2)
    assert e.value.field == "duration"
    assert f"{base.duration}" in str(e.value) and "floor" in str(e.value)


def test_min_duration(puma_kinematic):
    base = fastest(puma_kinematic)
    assert fastest(puma_kinematic, min_duration=1.0).duration == base.duration
    assert fastest(puma_kinematic, min_duration=40.0).duration == 40.0


def test_cycle_rounds_up_and_exports_sample_on_its_grid(puma_kinematic, tmp_path):
    dt = 0.004
    base = fastest(puma_kinematic)
    res = fastest(puma_kinematic, cycle=dt)
    n = res.duration / dt
    assert n == round(n) and base.duration <= res.duration < base.duration + dt
    traj = res.trajectory
    assert traj.cycle == dt and res.verification.ok
    # the default grid is i·dt, end included; the CSV and the ROS message use it
    t = traj.sample().t
    np.testing.assert_array_equal(t, np.arange(len(t)) * dt)
    assert t[-1] == traj.duration
    traj.to_csv(tmp_path / "s.csv")
    _, data = ocqs.export.read_csv(tmp_path / "s.csv")
    np.testing.assert_array_equal(data[:, 0], t)
    msg = traj.to_joint_trajectory()
    assert len(msg["points"]) == len(t)
    assert msg["points"][1]["time_from_start"] == {"sec": 0, "nanosec": 4_000_000}
    # survives JSON and pickling
    again = ocqs.Trajectory.from_json(traj.to_json())
    assert again.cycle == dt and again == traj
    assert pickle.loads(pickle.dumps(traj)).cycle == dt
    # without a cycle a rate is needed
    with pytest.raises(ocqs.TaskError) as e:
        base.trajectory.to_csv(tmp_path / "x.csv")
    assert e.value.field == "rate"


def test_a_duration_on_a_cycle_must_be_a_multiple(puma_kinematic):
    assert fastest(puma_kinematic, duration=20.0, cycle=0.004).duration == pytest.approx(20.0, rel=1e-15)
    with pytest.raises(ocqs.TaskError) as e:
        fastest(puma_kinematic, duration=20.001, cycle=0.004)
    assert e.value.field == "duration" and "multiple" in str(e.value)


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(cycle=0.0), "cycle"),
        (dict(cycle=-1.0), "cycle"),
        (dict(cycle=1e3), "cycle"),  # longer than the motion
        (dict(velocity_scaling=0.0), "velocity_scaling"),
        (dict(velocity_scaling=1.01), "velocity_scaling"),
        (dict(acceleration_scaling=-0.5), "acceleration_scaling"),
        (dict(jerk_scaling=float("nan")), "jerk_scaling"),
        (dict(duration=-3.0), "duration"),
        (dict(min_duration=float("inf")), "min_duration"),
        (dict(duration=20.0, min_duration=10.0), "min_duration"),
        (dict(via_times=[0.0, 1.0]), "via_times"),
        (dict(velocity_scaling="fast"), "velocity_scaling"),
    ],
)
def test_bad_timing_options_are_task_errors_naming_the_field(puma_kinematic, kw, field):
    with pytest.raises(ocqs.TaskError) as e:
        fastest(puma_kinematic, **kw)
    assert e.value.field == field, str(e.value)
    assert isinstance(e.value, ValueError)


def test_given_via_times_are_the_instants_the_verifier_finds(puma_kinematic):
    base = ocqs.plan(puma_kinematic, method="strict", path="constrained")
    t = base.trajectory.via_times[:, 0] * 1.2
    t[4:] += 1.5
    res = ocqs.plan(puma_kinematic, method="strict", path="constrained", via_times=t)
    assert res.verification.ok and res.duration == t[-1]
    np.testing.assert_allclose(res.trajectory.via_times, np.repeat(t[:, None], 6, axis=1), rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.verification.passages, np.repeat(t[:, None], 6, axis=1), atol=1e-6)
    with pytest.raises(ocqs.TaskError) as e:
        ocqs.plan(puma_kinematic, method="strict", path="constrained", via_times=t[::-1])
    assert e.value.field == "via_times"


def test_a_constrained_cycle_puts_every_via_instant_on_the_grid(puma_kinematic):
    dt = 0.01
    res = ocqs.plan(puma_kinematic, method="strict", path="constrained", cycle=dt)
    assert res.verification.ok
    steps = res.trajectory.via_times[:, 0] / dt
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    with pytest.raises(ocqs.TaskError) as e:
        ocqs.plan(puma_kinematic, method="lin1983", path="constrained", cycle=dt)
    assert e.value.field == "cycle" and '"strict"' in str(e.value)


def test_via_times_need_strict_constrained(puma_kinematic):
    for method, path in (("paper", "constrained"), ("strict", "unconstrained"), ("lin1983", "constrained")):
        with pytest.raises(ocqs.TaskError) as e:
            ocqs.plan(puma_kinematic, method=method, path=path, via_times=np.arange(8) * 3.0)
        assert e.value.field == "via_times" and '"strict"' in str(e.value)


def test_moving_boundaries_stretch_with_strict_unconstrained_only():
    task = simple_task(start_velocity=[0.3, -0.5], end_acceleration=[0.0, 1.0])
    base = fastest(task)
    res = fastest(task, duration=base.duration + 1.25)
    assert res.duration == pytest.approx(base.duration + 1.25, rel=1e-9)
    assert res.verification.ok, res.verification
    np.testing.assert_allclose(res.trajectory(0.0, 1), [0.3, -0.5], atol=1e-12)
    with pytest.raises(ocqs.TaskError) as e:
        ocqs.plan(task, method="lin1983", path="constrained", duration=100.0)
    assert e.value.field == "duration" and '"strict"' in str(e.value)


def test_scaling_factors_scale_what_is_verified(puma_kinematic):
    base = fastest(puma_kinematic)
    res = fastest(puma_kinematic, velocity_scaling=0.5, acceleration_scaling=0.3)
    assert res.verification.ok and res.duration >= base.duration
    assert any("scaled" in n for n in res.notes)
    unscaled = ocqs.verify(res.trajectory, puma_kinematic)
    assert unscaled.max_ratio["velocity"] <= 0.5 * (1 + 1e-9)
    assert unscaled.max_ratio["acceleration"] <= 0.3 * (1 + 1e-9)


def test_plan_many_takes_the_timing_options(puma_kinematic):
    (res,) = ocqs.plan_many([puma_kinematic], method="strict", path="unconstrained", duration=30.0, cycle=0.01)
    assert res.duration == pytest.approx(30.0, rel=1e-15) and res.trajectory.cycle == 0.01


TOML = """
angle_unit = "rad"
via_points = [[0.0, 0.0], [1.0, -0.5], [0.5, 0.5]]
[limits]
velocity = [1.0, [-0.5, 2.0]]
acceleration = [[-1.0, 3.0], 2.0]
jerk = [5.0, 5.0]
[timing]
min_duration = 12.0
cycle = 0.01
velocity_scaling = 0.8
"""


def test_task_files_carry_timing_and_mixed_limits(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(TOML)
    task = ocqs.load_task(path)
    np.testing.assert_array_equal(task.limits.velocity, [[-1.0, 1.0], [-0.5, 2.0]])
    np.testing.assert_array_equal(task.limits.jerk, [5.0, 5.0])
    assert task.timing == {"min_duration": 12.0, "cycle": 0.01, "velocity_scaling": 0.8}
    res = ocqs.plan(task, method="strict", path="unconstrained")
    assert res.duration == pytest.approx(12.0, rel=1e-12) and res.trajectory.cycle == 0.01
    # the plan's options win (a duration replaces the file's min_duration)
    res = ocqs.plan(task, method="strict", path="unconstrained", duration=15.0)
    assert res.duration == pytest.approx(15.0, rel=1e-12)
    # round trips: TOML, pickle
    again = tmp_path / "again.toml"
    again.write_text(task.to_toml())
    back = ocqs.load_task(again)
    np.testing.assert_array_equal(back.limits.velocity, task.limits.velocity)
    assert back.timing == task.timing
    assert pickle.loads(pickle.dumps(task)).timing == task.timing
    bad = tmp_path / "bad.toml"
    bad.write_text(TOML.replace("cycle = 0.01", "cylce = 0.01"))
    with pytest.raises(ocqs.TaskError) as e:
        ocqs.load_task(bad)
    assert "did you mean `cycle`" in str(e.value)


def test_asymmetric_limits_given_and_checked():
    task = ocqs.Task([[0.0], [1.0], [-0.5]], velocity=[[-0.5, 2.0]], acceleration=[1.0], jerk=[4.0])
    np.testing.assert_array_equal(task.limits.velocity, [[-0.5, 2.0]])
    res = fastest(task)
    assert res.verification.ok
    # planned in the symmetric part [-0.5, 0.5]: never faster than 0.5 either way
    v = res.trajectory.sample(200.0).qd
    assert v.max() <= 0.5 * (1 + 1e-9) and v.min() >= -0.5 * (1 + 1e-9)
    # the verifier reads the exact range: 1.5 upward is fine, −0.6 is not
    up = ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0]), np.array([[1.5], [0.0]]))])
    down = ocqs.Trajectory.from_ppoly([(np.array([0.0, 1.0]), np.array([[-0.6], [0.0]]))])
    one = ocqs.Task([[0.0], [0.0]], velocity=[[-0.5, 2.0]], acceleration=[1.0], jerk=[1.0])
    assert "velocity" not in {x.quantity for x in ocqs.verify(up, one).violations}
    (bad,) = [x for x in ocqs.verify(down, one).violations if x.quantity == "velocity"]
    assert (bad.value, bad.limit) == (-0.6, -0.5)
    assert ocqs.verify(down, one).max_ratio["velocity"] == pytest.approx(1.2)


@pytest.mark.parametrize(
    "velocity, joint",
    [([[0.5, 2.0], 1.0], 0), ([1.0, [-2.0, -0.5]], 1), ([[1.0, -1.0], 1.0], 0), ([1.0, [-1.0, float("nan")]], 1)],
)
def test_bad_ranges_name_field_and_joint(velocity, joint):
    with pytest.raises(ocqs.TaskError) as e:
        simple_task(velocity=velocity)
    assert (e.value.field, e.value.joint) == ("velocity", joint), str(e.value)


def test_a_limit_of_the_wrong_shape_is_a_task_error():
    with pytest.raises(ocqs.TaskError) as e:
        simple_task(velocity=[[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    assert e.value.field == "velocity"


# -- properties over random tasks (limits over three orders of magnitude) --------------------------
limit = st.floats(0.05, 50.0)


@st.composite
def rest_to_rest_task(draw):
    n_j = draw(st.integers(1, 3))
    n_v = draw(st.integers(2, 5))
    # via values on a 1e-4 grid: distances far below it (1e-119 rad) are a known failure of the
    # run solver, not of the timing options tested here (reported separately)
    via = draw(st.lists(st.lists(st.integers(-20000, 20000).map(lambda i: i * 1e-4), min_size=n_j, max_size=n_j),
                        min_size=n_v, max_size=n_v))
    lims = [draw(st.lists(limit, min_size=n_j, max_size=n_j)) for _ in range(3)]
    if np.ptp(np.array(via), axis=0).max() < 1e-3:
        via[-1][0] += 0.5  # something moves
    return ocqs.Task(via, velocity=lims[0], acceleration=lims[1], jerk=lims[2])


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(task=rest_to_rest_task(), k=st.floats(1.0, 6.0), constrained=st.booleans())
def test_every_stretched_plan_verifies_and_lasts_the_time_asked(task, k, constrained):
    path = "constrained" if constrained else "unconstrained"
    base = ocqs.plan(task, method="strict", path=path)
    target = k * base.duration
    res = ocqs.plan(task, method="strict", path=path, duration=target)
    assert res.duration == target and res.trajectory.duration == target
    assert res.verification.ok, str(res.verification)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(task=rest_to_rest_task(), s=st.tuples(*[st.floats(0.01, 1.0)] * 3))
def test_scaling_factors_give_a_plan_that_verifies_against_the_scaled_limits(task, s):
    base = fastest(task)
    res = fastest(task, velocity_scaling=s[0], acceleration_scaling=s[1], jerk_scaling=s[2])
    assert res.duration >= base.duration * (1 - 1e-12)
    lim = task.limits
    scaled = ocqs.Task(task.via_points, velocity=lim.velocity * s[0], acceleration=lim.acceleration * s[1],
                       jerk=lim.jerk * s[2])
    v = ocqs.verify(res.trajectory, scaled)
    assert v.ok, str(v)


@settings(max_examples=25, deadline=None)
@given(task=rest_to_rest_task(), dt=st.sampled_from([0.001, 0.004, 0.01, 0.0333]))
def test_cycle_totals_are_multiples(task, dt):
    base = fastest(task)
    if dt > base.duration:
        with pytest.raises(ocqs.TaskError):
            fastest(task, cycle=dt)
        return
    res = fastest(task, cycle=dt)
    steps = res.duration / dt
    assert abs(steps - round(steps)) < 1e-9 and res.duration >= base.duration
    assert res.duration - base.duration < dt * (1 + 1e-9)
    assert res.verification.ok
    assert math.isclose(res.trajectory.sample().t[-1], res.duration)
