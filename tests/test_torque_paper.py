"""§III.7 local torque scaling through Python: the PUMA 600 case (Tables 1–2) with joint 1's torque
limit lowered to 3 N·m. Joint 1's axis is vertical, so gravity gives it nothing and only the motion
can break the limit; the planner must stretch the offending places, and the torque computed here
with the robot's inverse dynamics (not the planner's numbers) must stay within 3 N·m."""

import math

import numpy as np
import pytest

import ocqs

LIMIT = 3.0


def _with_torque(task, joint, limit, robot=True):
    """A copy of ``task`` with joint ``joint``'s torque limit replaced (or without robot and torque
    limits when ``robot`` is False: the kinematic plan the stage starts from)."""
    lim = task.limits
    torque = np.array(lim.torque, dtype=float)
    torque[joint] = limit
    return ocqs.Task(
        via_points=task.via_points,
        velocity=lim.velocity,
        acceleration=lim.acceleration,
        jerk=lim.jerk,
        position=lim.position,
        torque=torque if robot else None,
        robot=task.robot if robot else None,
        angle_unit=task.angle_unit,
    )


def _dense_torques(robot, trajectory, rate=1000.0):
    """(q in rad, τ in N·m) at ``rate`` Hz plus every break of every joint."""
    t = [trajectory.sample(rate).t]
    t += [breaks for breaks, _ in trajectory.to_ppoly()]
    t = np.unique(np.concatenate(t))
    t = t[(t >= 0.0) & (t <= trajectory.duration)]
    rad = trajectory.to_unit("rad")
    q, qd, qdd = (rad(t, k) for k in range(3))
    return q, robot.inverse_dynamics(q, qd, qdd)


def _k_star(tau, c, limit):
    """Eq. 56 on the side of the violation, K* ≥ 1 (eq. 57); arrays."""
    s = np.where(tau < 0.0, -1.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        k2 = np.where(np.abs(tau) > limit, s * (tau - c) / (limit - s * c), 1.0)
    return np.sqrt(np.maximum(k2, 1.0))


@pytest.mark.parametrize("path", ["unconstrained", "constrained"])
def test_puma_joint1_limit_3nm_through_python(path):
    base = ocqs.examples.puma600()
    task = _with_torque(base, 0, LIMIT)
    kinematic = _with_torque(base, 0, LIMIT, robot=False)

    r = ocqs.plan(task, method="paper", path=path)
    unscaled = ocqs.plan(kinematic, method="paper", path=path)
    t0, t1 = unscaled.duration, r.duration

    # the stage shows in the result: a stage after "compensated", and a note
    names = [name for name, _ in r.stages]
    assert "torque scaled" in names, r.stages
    assert names.index("torque scaled") > names.index("compensated")
    assert math.isclose(dict(r.stages)["torque scaled"], t1, rel_tol=1e-12)
    assert math.isclose(dict(r.stages)["compensated"], t0, rel_tol=1e-12)
    notes = [n for n in r.notes if n.startswith("torque scaling (§III.7)")]
    assert notes and "every torque within its limit" in notes[0], r.notes
    assert "torque scaled" not in [name for name, _ in unscaled.stages]

    # the engine's own verifier agrees
    assert r.verification.max_ratio["torque"] <= 1.0 + 1e-9, r.verification
    assert not [v for v in r.verification.violations if v.quantity in ("torque", "via_point")]

    # independently: inverse dynamics along the returned trajectory
    robot = task.robot
    _, tau = _dense_torques(robot, r.trajectory)
    peak = float(np.max(np.abs(tau[:, 0])))
    assert peak <= LIMIT * (1.0 + 1e-6), peak

    # only as much longer as needed: longer than the unscaled plan (which breaks the limit), and
    # no longer than the classical global scaling of the whole unscaled trajectory by the worst K*
    # (eq. 54 is exact for a uniform scaling, so that is always feasible and the local procedure
    # exists to beat it)
    q0, tau0 = _dense_torques(robot, unscaled.trajectory, rate=10000.0)
    c0 = robot.gravity(q0)
    limits = np.asarray(task.limits.torque, dtype=float)
    assert np.all(np.abs(c0) < limits[None, :])  # gravity alone is within every limit
    k_glob = float(np.max(_k_star(tau0, c0, limits[None, :])))
    assert k_glob > 1.0
    # slack 1e-3: the planner's K* comes from the verifier's refined peaks, ours from samples
    assert t0 < t1 <= k_glob * t0 * (1.0 + 1e-3), (t0, t1, k_glob)


def test_gravity_beyond_a_limit_raises_infeasible_naming_the_joint():
    task = _with_torque(ocqs.examples.puma600(), 1, 1.0)
    with pytest.raises(ocqs.InfeasibleError) as e:
        ocqs.plan(task, method="paper", path="unconstrained")
    assert e.value.field == "torque"
    assert e.value.joint == 1
    assert "gravity" in str(e.value)
