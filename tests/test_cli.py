"""The CLI driven as a user would: subprocess, exit codes, one-line errors, files written."""

import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import ocqs

ROOT = pathlib.Path(__file__).resolve().parent.parent
PUMA = ROOT / "examples" / "puma600.toml"


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "ocqs", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=600)


def test_help_for_every_command():
    r = run("--help")
    assert r.returncode == 0 and "demo" in r.stdout and "plan" in r.stdout
    for cmd in ("demo", "plan", "verify", "bound"):
        r = run(cmd, "--help")
        assert r.returncode == 0, r.stderr
        assert "usage" in r.stdout.lower()


def test_bound_prints_the_floors():
    r = run("bound", PUMA)
    assert r.returncode == 0, r.stderr
    assert "floor" in r.stdout
    # the three floors, as the library computes them, and the constrained floor's cut
    b = ocqs.lower_bound(ocqs.load_task(PUMA))
    for value in (b.velocity_acceleration, b.jerk, b.constrained):
        assert f"{value:.3f} s" in r.stdout
    assert "cut at via points (0-based): " + ", ".join(map(str, b.constrained_cuts)) in r.stdout


def _not_blank_png(path: pathlib.Path):
    import matplotlib.image as mpimg

    assert path.stat().st_size > 10_000, f"{path.name} is suspiciously small"
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    assert float(np.std(img[..., :3])) > 0.02, f"{path.name} looks blank"


def test_demo_writes_figures(tmp_path):
    r = run("demo", "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert "Table 3" in r.stdout and "7.167" in r.stdout and "14.215" in r.stdout
    assert "floor" in r.stdout
    # it says where the figures are
    assert f"written to {(tmp_path / 'out').resolve()}" in r.stdout
    pngs = sorted((tmp_path / "out").glob("*.png"))
    names = {p.name for p in pngs}
    assert "fig07_search_joint1.png" in names
    assert all(f"fig{8 + j:02d}_paper_joint{j + 1}.png" in names for j in range(6))
    for p in pngs[:4] + pngs[-2:]:
        _not_blank_png(p)


def test_plan_then_verify_round_trip(tmp_path):
    out, csv, fig = tmp_path / "t.json", tmp_path / "s.csv", tmp_path / "f.png"
    r = run("plan", PUMA, "--method", "lin1983", "--path", "constrained", "--out", out, "--csv", csv, "--rate", "50",
            "--plot", fig)
    assert r.returncode in (0, 1), r.stderr
    traj = ocqs.Trajectory.load(out)
    assert traj.n_joints == 6 and traj.angle_unit == "deg"
    header, data = ocqs.export.read_csv(csv)
    s = traj.sample(50.0)
    np.testing.assert_allclose(data[:, 0], s.t)
    np.testing.assert_allclose(data[:, 1:7], s.q, rtol=1e-15, atol=1e-12)
    _not_blank_png(fig)
    v = run("verify", out, PUMA, "--path", "constrained")
    assert v.returncode == r.returncode, v.stdout + v.stderr
    res = ocqs.plan(ocqs.load_task(PUMA), method="lin1983", path="constrained")
    assert (v.returncode == 0) == res.verification.ok


def _one_line_error(r):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    assert lines and lines[-1].startswith("ocqs: error:")
    return lines[-1]


def test_bad_inputs_exit_2_with_one_line(tmp_path):
    _one_line_error(run("plan", tmp_path / "missing.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    _one_line_error(run("plan", bad))
    bad.write_text('title = "a TOML file, but not a task"\n')
    _one_line_error(run("bound", bad))
    bad.write_text(PUMA.read_text().replace("velocity     =", "velocty =", 1))
    msg = _one_line_error(run("bound", bad))
    assert "did you mean `velocity`" in msg
    bad.write_text(PUMA.read_text().replace('angle_unit = "deg"', "angle_unit = 5"))
    _one_line_error(run("bound", bad))
    bad.write_text(PUMA.read_text().replace("[ 10,  15,  45", "[ 10,  15,  300", 1))
    msg = _one_line_error(run("bound", bad))
    assert "via point 0" in msg and "joint 2" in msg
    bad.write_text(PUMA.read_text().replace('model = "puma600"\nloaded = true', 'urdf = "nowhere.urdf"'))
    _one_line_error(run("bound", bad))
    _one_line_error(run("plan", PUMA, "--method", "nonsense"))
    _one_line_error(run("verify", tmp_path / "missing.json", PUMA))
    (tmp_path / "garbage.json").write_text("{not json")
    _one_line_error(run("verify", tmp_path / "garbage.json", PUMA))


def test_ur5_example_plans_and_verifies_with_its_urdf(tmp_path):
    """examples/ur5.toml names its URDF relative to example-robot-data (found via the search path);
    the strict plan honours every limit, torque from the URDF's dynamics included."""
    if ocqs.robots._example_robot_data_dir() is None:
        pytest.skip("example-robot-data is not installed")
    ur5 = ROOT / "examples" / "ur5.toml"
    task = ocqs.load_task(ur5)
    assert task.robot is not None and task.robot.n_joints == 6
    out = tmp_path / "ur5.json"
    r = run("plan", ur5, "--method", "strict", "--out", out)
    assert r.returncode == 0, r.stdout + r.stderr
    r = run("verify", out, ur5)
    assert r.returncode == 0, r.stdout + r.stderr
    res = ocqs.plan(task, method="strict", path="constrained")
    assert res.verification.ok, res.verification
    # the floors are certificates (rounded downward): no tolerance
    assert res.trajectory.duration >= ocqs.lower_bound(task).constrained >= ocqs.lower_bound(task).jerk


def test_a_urdf_missing_from_every_search_dir_is_exit_code_2(tmp_path):
    bad = tmp_path / "t.toml"
    bad.write_text((ROOT / "examples" / "ur5.toml").read_text().replace("ur5_robot.urdf", "nope.urdf"))
    r = run("bound", bad)
    assert r.returncode == 2
    assert "nope.urdf" in r.stderr and "Traceback" not in r.stderr


def test_timing_flags_and_the_cycle_grid(tmp_path):
    out, csv = tmp_path / "t.json", tmp_path / "s.csv"
    r = run("plan", PUMA, "--method", "strict", "--path", "unconstrained", "--duration", "20", "--cycle", "0.004",
            "--velocity-scaling", "0.9", "--out", out, "--csv", csv)
    assert r.returncode == 0, r.stderr
    traj = ocqs.Trajectory.load(out)
    assert traj.duration == pytest.approx(20.0, rel=1e-15) and traj.cycle == 0.004
    from ocqs import export

    _, data = export.read_csv(csv)
    np.testing.assert_array_equal(data[:, 0], np.arange(5001) * 0.004)  # the cycle's grid, not 100 Hz
    assert "scaled" in r.stdout


def test_timing_flags_override_the_task_files_table(tmp_path):
    task = tmp_path / "t.toml"
    task.write_text(PUMA.read_text().replace("[robot]", "[timing]\nmin_duration = 30.0\n\n[robot]", 1))
    out = tmp_path / "t.json"
    assert run("plan", task, "--method", "strict", "--path", "unconstrained", "--out", out).returncode == 0
    assert ocqs.Trajectory.load(out).duration == pytest.approx(30.0, rel=1e-12)
    assert run("plan", task, "--method", "strict", "--path", "unconstrained", "--duration", "25",
               "--out", out).returncode == 0
    assert ocqs.Trajectory.load(out).duration == pytest.approx(25.0, rel=1e-12)


@pytest.mark.parametrize(
    "flags, word",
    [
        (["--duration", "3"], "minimum"),
        (["--cycle", "0"], "cycle"),
        (["--cycle", "-0.004"], "cycle"),
        (["--cycle", "1000"], "longer than the motion"),
        (["--velocity-scaling", "1.5"], "velocity_scaling"),
        (["--acceleration-scaling", "0"], "acceleration_scaling"),
        (["--jerk-scaling", "nan"], "jerk_scaling"),
        (["--min-duration", "-1"], "min_duration"),
        (["--via-times", "0,1,x"], "via_times"),
        (["--via-times", "0,1,2"], "via_times"),
        (["--cycle", "abc"], "--cycle"),
    ],
)
def test_bad_timing_flags_exit_2_with_one_line(flags, word):
    msg = _one_line_error(run("plan", PUMA, "--method", "strict", "--path", "unconstrained", *flags))
    assert word in msg, msg


def test_matplotlib_is_a_default_dependency():
    """`pip install . && ocqs demo` draws its figures on a fresh machine: matplotlib is installed
    with ocqs, not in an extra."""
    tomllib = pytest.importorskip("tomllib")
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    assert any(d.replace(" ", "").startswith("matplotlib") for d in deps), deps


def test_the_timing_example_file(tmp_path):
    """examples/puma600_timing.toml: an asymmetric velocity limit, scaling factors, a minimum
    duration and a control cycle, all from the file."""
    out = tmp_path / "t.json"
    r = run("plan", ROOT / "examples" / "puma600_timing.toml", "--method", "strict", "--path", "constrained",
            "--out", out)
    assert r.returncode == 0, r.stdout + r.stderr
    traj = ocqs.Trajectory.load(out)
    assert traj.duration == pytest.approx(30.0, rel=1e-12) and traj.cycle == 0.004
    steps = traj.via_times[:, 0] / 0.004
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    task = ocqs.load_task(ROOT / "examples" / "puma600_timing.toml")
    assert task.limits.velocity.shape == (6, 2)
