"""Faults and hostile input (issue 17): no crash, no lost file, no silent wrong plan.

Each test reproduces one defect the hostile probes found; each failed before its fix.
"""

import os
import pathlib
import pickle
import signal
import stat
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import ocqs
from ocqs._io import atomic_write, atomic_write_text

ROOT = pathlib.Path(__file__).resolve().parent.parent
PUMA = ROOT / "examples" / "puma600.toml"


def run_cli(*args, cwd=None, **kw):
    return subprocess.run([sys.executable, "-m", "ocqs", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600, **kw)


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    return lines[0]


def small_traj():
    t = ocqs.Task([[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]], velocity=[1, 2], acceleration=[2, 3], jerk=[5, 6])
    return t, ocqs.plan(t, method="strict").trajectory


# -- 1. deep URDF ----------------------------------------------------------------------------------

def test_deeply_nested_urdf_is_a_task_error_not_a_segfault():
    code = textwrap.dedent("""
        import ocqs
        xml = '<robot name="x">' + '<a>' * 100000 + '</a>' * 100000 + '</robot>'
        try:
            ocqs.robots.from_urdf_string(xml)
        except ocqs.TaskError as exc:
            print("TaskError:", exc)
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, (r.returncode, r.stderr[-500:])
    assert "TaskError" in r.stdout and "deeper than" in r.stdout


def test_deep_urdf_named_by_a_task_file(tmp_path):
    (tmp_path / "deep.urdf").write_text('<robot name="x">' + "<a>" * 50000 + "</a>" * 50000 + "</robot>")
    (tmp_path / "t.toml").write_text(
        'via_points = [[0], [1]]\n[limits]\nvelocity = [1]\nacceleration = [1]\njerk = [1]\n'
        '[robot]\nurdf = "deep.urdf"\n')
    r = run_cli("bound", tmp_path / "t.toml")
    assert r.returncode == 2 and "deeper than" in one_line(r.stderr)


# -- 5. writes ------------------------------------------------------------------------------------

def test_write_follows_a_symlink_to_its_target(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
    # a chain of links and a dangling link (the target is created)
    link2 = tmp_path / "link2.json"
    link2.symlink_to(link)
    atomic_write_text(link2, "newer")
    assert target.read_text() == "newer" and link2.is_symlink() and link.is_symlink()
    dangling = tmp_path / "dangling.json"
    dangling.symlink_to(tmp_path / "created.json")
    atomic_write_text(dangling, "made")
    assert (tmp_path / "created.json").read_text() == "made" and dangling.is_symlink()
    assert not list(tmp_path.glob(".ocqs-*"))


def test_write_into_a_fifo_reaches_its_reader(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = subprocess.Popen(["cat", str(fifo)], stdout=subprocess.PIPE)
    atomic_write_text(fifo, "through the pipe")
    out, _ = reader.communicate(timeout=30)
    assert out == b"through the pipe"
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_devices_are_written_not_replaced(tmp_path):
    # a null device of our own: were the write to replace it, only this copy would be lost (never
    # point such a test at /dev/null itself: the defect it guards against replaces it)
    dev = tmp_path / "null"
    try:
        os.mknod(dev, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        with open(dev, "w") as f:
            f.write("probe")
    except (PermissionError, OSError) as exc:
        pytest.skip(f"cannot make a device node here: {exc}")
    before = os.stat(dev)
    atomic_write_text(dev, "nothing")
    after = os.stat(dev)
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev
    assert not list(tmp_path.glob(".ocqs-*"))


def test_dash_writes_to_stdout(capsys):
    atomic_write_text("-", "to stdout\n")
    assert capsys.readouterr().out == "to stdout\n"


def test_read_only_missing_folder_and_directory_are_refused_naming_the_path(tmp_path):
    ro = tmp_path / "ro.json"
    ro.write_text("keep")
    ro.chmod(0o444)
    with pytest.raises(ocqs.TaskError, match="read-only") as info:
        atomic_write_text(ro, "overwrite")
    assert str(ro) in str(info.value) and ".tmp" not in str(info.value)
    assert ro.read_text() == "keep"
    with pytest.raises(ocqs.TaskError, match="does not exist") as info:
        atomic_write_text(tmp_path / "nope" / "x.json", "x")
    assert str(tmp_path / "nope" / "x.json") in str(info.value)
    with pytest.raises(ocqs.TaskError, match="is a directory"):
        atomic_write_text(tmp_path, "x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ro.json"]


def test_mode_is_kept_and_new_files_get_the_umask(tmp_path):
    f = tmp_path / "m.json"
    f.write_text("x")
    f.chmod(0o640)
    atomic_write_text(f, "y")
    assert stat.S_IMODE(os.stat(f).st_mode) == 0o640 and f.read_text() == "y"
    old = os.umask(0o027)
    try:
        atomic_write_text(tmp_path / "new.json", "z")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new.json").st_mode) == 0o640


def test_sigterm_mid_write_leaves_the_old_file_and_no_temp(tmp_path):
    # (an exception mid-write: tests/test_export.py::test_atomic_write_leaves_old_file_on_failure)
    f = tmp_path / "keep.json"
    f.write_text("old")

    def terminated(fh):
        fh.write("half")
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(1)  # the handler runs here
        fh.write("never")

    with pytest.raises(SystemExit) as info:
        atomic_write(f, terminated)
    assert info.value.code == 143
    assert f.read_text() == "old" and not list(tmp_path.glob(".ocqs-*"))
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_every_writer_goes_through_the_helper(tmp_path):
    _, traj = small_traj()
    target = tmp_path / "t.dat"
    target.write_text("old")
    link = tmp_path / "l"
    for write in (traj.save, lambda p: traj.to_csv(p, 10), lambda p: traj.to_npz(p, 10),
                  lambda p: ocqs.export.write_joint_trajectory_yaml(traj, p, 10)):
        if link.exists() or link.is_symlink():
            link.unlink()
        link.symlink_to(target)
        write(link)
        assert link.is_symlink() and target.read_bytes() != b"old"
        target.write_text("old")


TINY = ('via_points = [[0.0, 1.0], [1.0, -1.0], [2.0, 0.5]]\n[limits]\nvelocity = [1, 2]\n'
        'acceleration = [2, 3]\njerk = [5, 6]\n')


def test_cli_bad_output_paths_exit_2_with_one_line(tmp_path):
    tiny = tmp_path / "tiny.toml"
    tiny.write_text(TINY)
    ro = tmp_path / "ro.json"
    ro.write_text("keep")
    ro.chmod(0o444)
    cases = [
        ("--out", tmp_path / "missing" / "t.json", "does not exist"),
        ("--out", tmp_path, "is a directory"),
        ("--out", ro, "read-only"),
        ("--csv", tmp_path / "missing" / "s.csv", "does not exist"),
        ("--plot", tmp_path / "missing" / "f.png", "does not exist"),
    ]
    for flag, path, why in cases:
        r = run_cli("plan", tiny, flag, path)
        assert r.returncode == 2, (flag, path, r.stderr)
        line = one_line(r.stderr)
        assert why in line and str(path) in line and ".tmp" not in line, line
    assert ro.read_text() == "keep"
    f = tmp_path / "a_file"
    f.write_text("x")
    r = run_cli("demo", "--out", f)
    assert r.returncode == 2 and "not a folder" in one_line(r.stderr)


def test_cli_verify_on_a_binary_file_and_trajectory_load(tmp_path):
    b = tmp_path / "bin.json"
    b.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ocqs.TaskError, match="not UTF-8"):
        ocqs.Trajectory.load(b)
    r = run_cli("verify", b, PUMA)
    assert r.returncode == 2 and "not a trajectory file" in one_line(r.stderr)
    (tmp_path / "notjson.json").write_text("{ not json")
    with pytest.raises(ocqs.TaskError, match="not a trajectory file"):
        ocqs.Trajectory.load(tmp_path / "notjson.json")


def test_cli_broken_pipe_is_quiet():
    r = subprocess.run(f"{sys.executable} -m ocqs plan {PUMA} --method paper | head -1", shell=True,
                       capture_output=True, text=True, timeout=600,
                       executable="/bin/bash")
    assert r.stdout.startswith("ocqs plan"), r.stdout
    assert r.stderr == "", r.stderr
    r = subprocess.run(f"set -o pipefail; {sys.executable} -m ocqs plan {PUMA} --method paper | head -c 1",
                       shell=True, capture_output=True, text=True, timeout=600, executable="/bin/bash")
    # 1: the paper plan breaks limits (its verification says so); 141: the pipe closed first
    assert r.stderr == "" and r.returncode in (1, 141), (r.returncode, r.stderr)


def test_cli_argparse_errors_take_one_line():
    for args in (["plan"], ["plan", PUMA, "--method", "nope"], ["frobnicate"], ["plan", PUMA, "--rate", "x"]):
        r = run_cli(*args)
        assert r.returncode == 2
        assert one_line(r.stderr).startswith("ocqs")


# -- 6. memory ------------------------------------------------------------------------------------

def test_huge_sample_counts_raise_before_allocating():
    _, traj = small_traj()
    with pytest.raises(ocqs.MemoryBudgetError, match="would take") as info:
        traj.sample(7e7 * 100)
    assert isinstance(info.value, MemoryError) and isinstance(info.value, ocqs.TaskError)
    assert info.value.field == "rate"


def test_huge_export_rates_raise_and_write_nothing(tmp_path):
    _, traj = small_traj()
    with pytest.raises(MemoryError):
        ocqs.export.write_csv(traj, tmp_path / "s.csv", 1e12)
    assert not list(tmp_path.iterdir())


def test_huge_evaluation_arrays_raise(monkeypatch):
    _, traj = small_traj()
    monkeypatch.setenv("OCQS_MEMORY_BUDGET", "1e6")
    with pytest.raises(ocqs.MemoryBudgetError, match="evaluating 1000000 times"):
        traj(np.full(10**6, 0.5))
    assert traj(np.full(1000, 0.5)).shape == (1000, 2)


def test_huge_quad_divisions_raise(puma):
    with pytest.raises(ocqs.MemoryBudgetError, match="quad_divisions"):
        ocqs.plan(puma, method="paper", quad_divisions=10**7)
    with pytest.raises(ocqs.TaskError, match="quad_divisions"):
        ocqs.plan(puma, method="paper", quad_divisions=2**70)


def test_cli_huge_rate_exits_2(tmp_path):
    r = run_cli("plan", PUMA, "--method", "paper", "--csv", tmp_path / "s.csv", "--rate", "1e12")
    assert r.returncode == 2 and "would take" in one_line(r.stderr)
    assert not list(tmp_path.iterdir())


# -- 7. pickles and executors ---------------------------------------------------------------------

def _ur5_task_file(tmp_path):
    from ocqs.robots import urdf_search_path

    for d in urdf_search_path():
        src = pathlib.Path(d) / "ur_description" / "urdf" / "ur5_robot.urdf"
        if src.exists():
            break
    else:
        pytest.skip("example-robot-data is not installed")
    folder = tmp_path / "tasks"
    folder.mkdir()
    (folder / "ur5.urdf").write_text(src.read_text())
    (folder / "t.toml").write_text(
        "via_points = [[0, 0, 0, 0, 0, 0], [1, -1, 1, 0.5, 0.5, 0.5], [0.5, 0, 0.2, 0, 0, 1]]\n"
        "[limits]\nvelocity = [1, 1, 1, 1, 1, 1]\nacceleration = [2, 2, 2, 2, 2, 2]\njerk = [5, 5, 5, 5, 5, 5]\n"
        "torque = [150, 150, 150, 28, 28, 28]\n"
        '[robot]\nurdf = "ur5.urdf"\ntip_link = "ee_link"\n')
    return folder


def test_pickle_of_a_task_with_a_relative_urdf_loads_elsewhere(tmp_path):
    folder = _ur5_task_file(tmp_path)
    code = textwrap.dedent(f"""
        import os, pickle, ocqs
        os.chdir({str(folder)!r})
        t = ocqs.load_task("t.toml")
        blob = pickle.dumps(t)
        os.chdir("/")
        back = pickle.loads(blob)
        assert back.robot.n_joints == 6
        assert (back.via_points == t.via_points).all()
        print("ok")
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "ok" in r.stdout, r.stderr[-800:]


def test_plan_many_with_a_process_pool_names_a_lost_chunk(tmp_path):
    from concurrent.futures import ProcessPoolExecutor

    folder = _ur5_task_file(tmp_path)
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        t = ocqs.load_task("t.toml")
    finally:
        os.chdir(cwd)
    with ProcessPoolExecutor(max_workers=2) as pool:
        res = ocqs.plan_many([t, t], method="strict", executor=pool)
    assert all(r.duration > 0 for r in res)

    class Unpicklable:
        def __reduce__(self):
            raise TypeError("cannot pickle this")

    class BadTask(ocqs.Task):
        __slots__ = ()

        def __reduce__(self):
            return (Unpicklable, ())

    bad = BadTask.__new__(BadTask)
    for name in ocqs.Task.__slots__:
        object.__setattr__(bad, name, getattr(t, name))
    with ProcessPoolExecutor(max_workers=1) as pool:
        with pytest.raises(ocqs.OcqsError, match=r"tasks\[0:1\]: the executor failed"):
            ocqs.plan_many([bad], executor=pool)


# -- 8. the small ones ----------------------------------------------------------------------------

def test_to_toml_keeps_the_robot_and_loads_back(tmp_path, puma):
    text = puma.to_toml()
    assert "[robot]" in text and 'model = "puma600"' in text
    p = tmp_path / "t.toml"
    p.write_text(text)
    back = ocqs.load_task(p)
    assert back.robot is not None and back.robot.n_joints == 6
    np.testing.assert_array_equal(back.limits.torque, puma.limits.torque)
    assert back.to_toml() == text
    # a task built in Python with a robot object
    t = ocqs.Task(puma.via_points, velocity=puma.limits.velocity, acceleration=puma.limits.acceleration,
                  jerk=puma.limits.jerk, torque=puma.limits.torque, robot=ocqs.robots.puma600(),
                  angle_unit="deg")
    assert "[robot]" in t.to_toml()


def test_to_toml_of_a_urdf_task_loads_from_another_folder(tmp_path):
    folder = _ur5_task_file(tmp_path)
    t = ocqs.load_task(folder / "t.toml")
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / "t.toml").write_text(t.to_toml())
    back = ocqs.load_task(other / "t.toml")
    assert back.robot.joint_names == t.robot.joint_names


def test_to_toml_refuses_a_robot_without_a_file_form(puma):
    from ocqs.robots import from_dh

    r = from_dh([(0, 0, 1, 0)], masses=[1.0], coms=[[0.5, 0, 0]], inertias=[np.eye(3) * 0.01])
    t = ocqs.Task([[0.0], [1.0]], velocity=[1], acceleration=[1], jerk=[1], torque=[100], robot=r)
    with pytest.raises(ocqs.TaskError, match="DH table") as info:
        t.to_toml()
    assert info.value.field == "robot"


def test_option_types_are_checked(puma):
    for kw, field in [(dict(search="no"), "search"), (dict(search=1), "search"), (dict(theta_div="x"), "theta_div"),
                      (dict(tol=None or "0.1"), "tol"), (dict(quad_divisions="8"), "quad_divisions"),
                      (dict(torque_rate=[1]), "torque_rate")]:
        with pytest.raises(ocqs.TaskError) as info:
            ocqs.plan(puma, method="paper", **kw)
        assert info.value.field == field, kw


def test_lin1983_says_it_does_not_honour_torque(puma):
    # the paper's case with torque limits a twentieth of Table 2's: Lin's splines break them
    kw = puma._kwargs()
    kw["torque"] = puma.limits.torque / 20
    res = ocqs.plan(ocqs.Task(**kw), method="lin1983", path="constrained")
    assert any("torque" in n and "not honoured" in n for n in res.notes), res.notes
    torque_viol = [v for v in res.verification.violations if v.quantity == "torque"]
    ratio = res.verification.max_ratio["torque"]
    # whatever torque it reaches, the verification reports it (on the paper's case: far above)
    assert ratio > 1.0 and torque_viol and not res.verification.ok


def test_task_file_errors_print_no_rust_debug_form(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text('via_points = [[0], [1]]\n[limits]\nvelocity = [1]\nacceleration = [1]\njerk = [1]\n'
                 '[robot]\nmodel = "puma6000"\n')
    with pytest.raises(ocqs.TaskError) as info:
        ocqs.load_task(p)
    assert '"puma6000"' in str(info.value) and "Some(" not in str(info.value)


def test_truncated_and_linkless_urdfs_say_what_is_wrong():
    with pytest.raises(ocqs.TaskError, match="truncated"):
        ocqs.robots.from_urdf_string('<robot name="x"><link name="a"/>')
    with pytest.raises(ocqs.TaskError, match="no <link>"):
        ocqs.robots.from_urdf_string('<robot name="x"></robot>')


# -- 4. interrupts --------------------------------------------------------------------------------

def _long_task_file(tmp_path, n_via=200):
    rng = np.random.default_rng(7)
    via = np.cumsum(rng.uniform(-40, 40, size=(n_via, 6)), axis=0)
    rows = ",\n".join("[" + ", ".join(f"{x:.3f}" for x in r) + "]" for r in via)
    p = tmp_path / "long.toml"
    p.write_text(f'angle_unit = "deg"\nvia_points = [\n{rows}\n]\n[limits]\n'
                 "velocity = [100, 95, 100, 150, 130, 110]\nacceleration = [45, 40, 75, 70, 90, 80]\n"
                 "jerk = [60, 60, 55, 70, 75, 70]\n")
    return p


#: Generous bound on the time from SIGINT to exit (the measured figure is in docs/robustness.md).
STOP_BOUND_S = 3.0


def _interrupt(cmd, started_marker, tmp_path, delay=0.5):
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    # wait until the engine runs (the marker line), then a little more
    line = proc.stdout.readline()
    assert started_marker in line, (line, proc.stderr.read() if proc.poll() is not None else "")
    time.sleep(delay)
    assert proc.poll() is None, "finished before the signal: make the task longer"
    t0 = time.monotonic()
    sent = time.time()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    return proc.returncode, out, err, time.monotonic() - t0, sent


def test_ctrl_c_stops_a_long_constrained_cli_plan(tmp_path):
    task = _long_task_file(tmp_path)
    # the marker: python -c prints it just before calling the CLI's main
    cmd = [sys.executable, "-c", "import sys, ocqs.cli; print('go', flush=True); "
           f"sys.exit(ocqs.cli.main(['plan', {str(task)!r}, '--path', 'constrained']))"]
    rc, out, err, latency, _ = _interrupt(cmd, "go", tmp_path)
    print(f"CLI: exit {rc} {latency:.3f} s after SIGINT")
    assert rc == 130, (rc, err)
    assert one_line(err) == "ocqs: interrupted"
    assert latency < STOP_BOUND_S


@pytest.mark.parametrize("call", ["plan", "plan_many"])
def test_keyboard_interrupt_stops_plan_and_plan_many(tmp_path, call):
    task = _long_task_file(tmp_path)
    body = {"plan": "ocqs.plan(t, method='strict', path='constrained')",
            "plan_many": "ocqs.plan_many([t] * 4, method='strict', path='constrained')"}[call]
    code = textwrap.dedent(f"""
        import time, ocqs
        t = ocqs.load_task({str(task)!r})
        print("go", flush=True)
        try:
            {body}
            print("finished")
        except KeyboardInterrupt:
            print("KeyboardInterrupt at", time.time(), flush=True)
        # the flag was withdrawn: the next plan runs to the end
        r = ocqs.plan(ocqs.examples.puma600(), method="paper", path="unconstrained")
        print("after", r.verification.ok is not None)
    """)
    rc, out, err, latency, sent = _interrupt([sys.executable, "-c", code], "go", tmp_path)
    assert rc == 0, err
    assert "KeyboardInterrupt" in out and "after True" in out, out
    raised = float(out.split("KeyboardInterrupt at")[1].split()[0]) - sent
    print(f"{call}: KeyboardInterrupt {raised:.3f} s after SIGINT; the script ended {latency:.3f} s after it")
    assert raised < STOP_BOUND_S
    assert latency < STOP_BOUND_S + 5.0
