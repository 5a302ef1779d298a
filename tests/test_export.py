"""Exports reloaded and compared with the trajectory; atomic writes."""

import math

import numpy as np
import pytest

import ocqs
from ocqs import export


@pytest.fixture(scope="module")
def traj():
    return ocqs.plan(ocqs.examples.puma600(), method="lin1983", path="constrained").trajectory


def test_csv_matches_samples(traj, tmp_path):
    p = tmp_path / "s.csv"
    traj.to_csv(p, rate=25.0)
    header, data = export.read_csv(p)
    assert header[0] == "t [s]" and header[1] == "q0 [deg]" and "qd5 [deg/s]" in header and "qddd0 [deg/s^3]" in header
    s = traj.sample(25.0)
    np.testing.assert_array_equal(data[:, 0], s.t)
    for k, arr in enumerate((s.q, s.qd, s.qdd, s.qddd)):
        np.testing.assert_array_equal(data[:, 1 + 6 * k : 7 + 6 * k], arr)


def test_npz_has_samples_and_exact_pieces(traj, tmp_path):
    p = tmp_path / "s.npz"
    traj.to_npz(p, rate=10.0)
    z = np.load(p)
    assert str(z["angle_unit"]) == "deg"
    np.testing.assert_array_equal(z["q"], traj.sample(10.0).q)
    pieces = [(z[f"breaks_{j}"], z[f"coeffs_{j}"]) for j in range(6)]
    assert ocqs.Trajectory.from_ppoly(pieces, angle_unit="deg", via_times=z["via_times"]) == traj


def test_joint_trajectory_shape_and_units(traj):
    msg = traj.to_joint_trajectory(rate=20.0, joint_names=[f"j{i}" for i in range(6)])
    assert msg["joint_names"] == [f"j{i}" for i in range(6)]
    pts = msg["points"]
    s = traj.sample(20.0)
    assert len(pts) == len(s.t)
    for p, t, q, qd in zip(pts[::7], s.t[::7], s.q[::7], s.qd[::7]):
        assert set(p) >= {"positions", "velocities", "accelerations", "time_from_start"}
        tt = p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9
        assert abs(tt - t) < 1e-9 and 0 <= p["time_from_start"]["nanosec"] < 1_000_000_000
        np.testing.assert_allclose(p["positions"], np.radians(q), rtol=1e-14)
        np.testing.assert_allclose(p["velocities"], np.radians(qd), rtol=1e-14, atol=1e-15)
    with pytest.raises(ocqs.TaskError):
        traj.to_joint_trajectory(rate=20.0, joint_names=["a"])
    text = export.joint_trajectory_yaml(msg)
    assert text.startswith("header:") and text.count("- positions:") == len(pts)


def test_atomic_write_leaves_old_file_on_failure(tmp_path):
    from ocqs._io import atomic_write

    p = tmp_path / "x.txt"
    p.write_text("old")

    def boom(f):
        f.write("partial")
        raise RuntimeError("interrupted")

    with pytest.raises(RuntimeError):
        atomic_write(p, boom)
    assert p.read_text() == "old"
    assert not list(tmp_path.glob(".ocqs-*"))  # the temp file is gone too
    assert not list(tmp_path.glob(".ocqs-*"))


def test_atomic_write_gives_the_mode_of_a_plain_open(tmp_path):
    """mkstemp's private 0600 must not leak into exports: a new file gets 0666 less the umask,
    an existing file keeps its mode."""
    import os
    import stat

    from ocqs._io import atomic_write_text

    umask = os.umask(0o022)
    try:
        new = tmp_path / "new.txt"
        atomic_write_text(new, "x")
        assert stat.S_IMODE(new.stat().st_mode) == 0o644
        old = tmp_path / "old.txt"
        old.write_text("y")
        old.chmod(0o640)
        atomic_write_text(old, "z")
        assert stat.S_IMODE(old.stat().st_mode) == 0o640 and old.read_text() == "z"
    finally:
        os.umask(umask)
