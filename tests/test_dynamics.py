"""Dynamics and kinematics against pinocchio (an independent implementation): the PUMA 600 built
from Appendix D's numbers, and the UR5 and Panda URDFs shipped in example-robot-data."""

import glob
import math
import os
import pathlib
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import ocqs

pin = pytest.importorskip("pinocchio")

# Appendix D (degrees, mm, kg, cm, cm²) — typed from the paper, independently of the engine's copy
DH = [(-90, 0.0, 0.0), (0, 431.8, 149.09), (90, -20.32, 0.0), (-90, 0.0, 433.07), (90, 0.0, 0.0), (0, 0.0, 56.25)]
MASS = [2.27, 15.91, 6.82, 3.18, 0.91, 0.45]
COM = [(0, 0, 7.3), (-43.18, 0, 0), (0, 0, 10), (0, 10, 0), (0, 0, 1.0), (0, 0, 3.0)]
K2 = [(84.58, 170.9, 117.6), (62.85, 2323.0, 2369.0), (132.6, 416.7, 329.2), (106.3, 3.145, 103.1), (33.97, 33.97, 4.396),
      (120.1, 120.1, 6.667)]
LOADED6 = (2.75, (0, 0, 8.018), (92.40, 92.40, 6.109))


def _dh_after(alpha_deg, a_mm, d_mm):
    """Tz(d)·Tx(a)·Rx(α) as a pinocchio SE3."""
    al = math.radians(alpha_deg)
    R = np.array([[1, 0, 0], [0, math.cos(al), -math.sin(al)], [0, math.sin(al), math.cos(al)]])
    return pin.SE3(R, np.array([a_mm / 1000.0, 0.0, d_mm / 1000.0]))


def puma_pinocchio(loaded: bool):
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for i, (alpha, a, d) in enumerate(DH):
        jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        m, c, k2 = MASS[i], COM[i], K2[i]
        if loaded and i == 5:
            m, c, k2 = LOADED6
        c = np.array(c) / 100.0
        # radii of gyration squared about the link-frame origin (Paul's convention): subtract the
        # parallel-axis term of every offset axis to get the inertia about the centre of mass
        i_origin = m * np.diag(np.array(k2) / 1e4)
        i_com = i_origin - m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
        after = _dh_after(alpha, a, d)  # joint frame -> DH link frame i
        model.appendBodyToJoint(jid, after.act(pin.Inertia(m, c, i_com)), pin.SE3.Identity())
        model.addFrame(pin.Frame(f"link{i + 1}", jid, jid, after, pin.FrameType.OP_FRAME))
        parent, placement = jid, after
    return model


def _compare_rnea(ours, model, rng, n_states=40):
    data = model.createData()
    n = model.nq
    q = rng.uniform(-math.pi, math.pi, (n_states, n))
    qd = rng.normal(scale=2.0, size=(n_states, n))
    qdd = rng.normal(scale=5.0, size=(n_states, n))
    tau = ours.inverse_dynamics(q, qd, qdd)
    for k in range(n_states):
        ref = pin.rnea(model, data, q[k], qd[k], qdd[k])
        np.testing.assert_allclose(tau[k], ref, rtol=1e-9, atol=1e-9 * (1 + np.abs(ref).max()))
    g = ours.gravity(q)
    for k in range(0, n_states, 7):
        ref = pin.computeGeneralizedGravity(model, data, q[k])
        np.testing.assert_allclose(g[k], ref, rtol=1e-9, atol=1e-9 * (1 + np.abs(ref).max()))
        M = ours.mass_matrix(q[k])
        Mref = pin.crba(model, data, q[k])
        Mref = np.triu(Mref) + np.triu(Mref, 1).T
        np.testing.assert_allclose(M, Mref, rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("loaded", [False, True])
def test_puma600_rnea_agrees_with_pinocchio(loaded, rng):
    _compare_rnea(ocqs.robots.puma600(loaded=loaded), puma_pinocchio(loaded), rng)


def test_puma600_fk_agrees_with_pinocchio(rng):
    ours = ocqs.robots.puma600()
    model = puma_pinocchio(True)
    data = model.createData()
    fid = model.getFrameId("link6")
    for _ in range(20):
        q = rng.uniform(-math.pi, math.pi, 6)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(ours.fk(q), data.oMf[fid].homogeneous, atol=1e-12)


def test_puma600_joint1_carries_no_gravity(rng):
    g = ocqs.robots.puma600().gravity(rng.uniform(-3, 3, (50, 6)))
    assert np.abs(g[:, 0]).max() < 1e-9


def test_puma600_ik_round_trip_every_configuration(rng):
    robot = ocqs.robots.puma600()
    lo, hi = robot.joint_limits["position"].T
    seen = 0
    for _ in range(40):
        q = rng.uniform(np.maximum(lo, -2.5), np.minimum(hi, 2.5))
        H = robot.fk(q)
        sols = robot.ik(H)
        assert sols.shape[0] >= 1
        assert np.min(np.abs(np.angle(np.exp(1j * (sols - q)))).max(axis=1)) < 1e-6, "the original q is among the solutions"
        for s in sols:
            np.testing.assert_allclose(robot.fk(s), H, atol=1e-9)
        seen += len({robot.configuration_of(s) for s in sols})
    assert seen > 40  # several configurations per pose, not one


def test_unreachable_pose_is_infeasible():
    robot = ocqs.robots.puma600()
    H = np.eye(4)
    H[:3, 3] = [5.0, 0.0, 0.0]
    with pytest.raises(ocqs.InfeasibleError):
        robot.ik(H)


def _robots_dir():
    for base in {sys.prefix, os.path.dirname(os.path.dirname(pin.__file__))}:
        hits = glob.glob(os.path.join(base, "**", "example-robot-data", "robots"), recursive=True)
        if hits:
            return pathlib.Path(hits[0])
    pytest.skip("example-robot-data is not installed")


def _without_fingers(path: pathlib.Path, tmp_path: pathlib.Path) -> pathlib.Path:
    tree = ET.parse(path)
    root = tree.getroot()
    for el in list(root):
        if el.tag in ("link", "joint") and "finger" in el.get("name", ""):
            root.remove(el)
    out = tmp_path / path.name
    tree.write(out)
    return out


@pytest.mark.parametrize("name, rel, tip", [
    ("ur5", "ur_description/urdf/ur5_robot.urdf", "tool0"),
    ("panda", "panda_description/urdf/panda.urdf", "panda_hand"),
])
def test_urdf_dynamics_and_fk_agree_with_pinocchio(name, rel, tip, rng, tmp_path):
    path = _robots_dir() / rel
    if name == "panda":
        path = _without_fingers(path, tmp_path)
    ours = ocqs.robots.from_urdf(path, tip_link=tip)
    model = pin.buildModelFromUrdf(str(path))
    assert ours.n_joints == model.nq
    assert ours.joint_names == [model.names[i] for i in range(1, model.njoints)]
    _compare_rnea(ours, model, rng)
    data = model.createData()
    fid = model.getFrameId(tip)
    for _ in range(10):
        q = rng.uniform(-2, 2, model.nq)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(ours.fk(q), data.oMf[fid].homogeneous, atol=1e-10)
    # URDF limits are carried
    lim = ours.joint_limits
    np.testing.assert_allclose(lim["effort"], model.effortLimit, rtol=1e-12)
    np.testing.assert_allclose(lim["velocity"], model.velocityLimit, rtol=1e-12)


def test_bad_urdf_inputs(tmp_path):
    with pytest.raises(ocqs.TaskError, match="missing.urdf"):
        ocqs.robots.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(ocqs.TaskError):
        ocqs.robots.from_urdf(bad)


def test_bad_states_are_task_errors():
    r = ocqs.robots.puma600()
    with pytest.raises(ocqs.TaskError):
        r.inverse_dynamics(np.zeros(5), np.zeros(5), np.zeros(5))
    with pytest.raises(ocqs.TaskError):
        r.inverse_dynamics(np.full(6, np.nan), np.zeros(6), np.zeros(6))
    with pytest.raises(ocqs.TaskError):
        r.inverse_dynamics(np.zeros((2, 6)), np.zeros((3, 6)), np.zeros((2, 6)))


def test_torques_along_a_trajectory_match_inverse_dynamics():
    task = ocqs.examples.puma600()
    traj = ocqs.plan(task, method="lin1983", path="constrained").trajectory
    t, tau = task.robot.torques(traj, rate=50.0)
    s = traj.sample(50.0)
    ref = task.robot.inverse_dynamics(np.radians(s.q), np.radians(s.qd), np.radians(s.qdd))
    np.testing.assert_allclose(tau, ref, rtol=1e-12, atol=1e-12)


def test_task_from_poses_keeps_one_configuration_and_names_unreachable(rng):
    robot = ocqs.robots.puma600()
    lo, hi = robot.joint_limits["position"].T
    # a smooth joint path inside one configuration, turned into poses
    q0 = np.array([0.3, -0.8, 0.9, 0.4, 0.7, 0.2])
    path = [q0 + 0.15 * k * np.array([1, 0.5, -0.4, 0.8, 0.3, -1.0]) for k in range(6)]
    poses = np.array([robot.fk(q) for q in path])
    kw = dict(velocity=np.ones(6), acceleration=np.ones(6), jerk=np.ones(6))
    task = ocqs.Task.from_poses(robot, poses, configuration=robot.configuration_of(q0), **kw)
    confs = {robot.configuration_of(q) for q in task.via_points}
    assert confs == {robot.configuration_of(q0)}
    for q, H in zip(task.via_points, poses):
        np.testing.assert_allclose(robot.fk(q), H, atol=1e-9)
    np.testing.assert_allclose(task.via_points, np.array(path), atol=1e-7)
    deg = ocqs.Task.from_poses(robot, poses, reference=q0, angle_unit="deg", **{k: np.degrees(v) for k, v in kw.items()})
    np.testing.assert_allclose(np.radians(deg.via_points), task.via_points, atol=1e-9)
    bad = poses.copy()
    bad[3, :3, 3] = [3.0, 0.0, 0.0]
    with pytest.raises(ocqs.InfeasibleError, match=r"poses\[3\]") as info:
        ocqs.Task.from_poses(robot, bad, **kw)
    assert info.value.via_point == 3
