"""A smoke test of the benchmark harness's code path (the full runs are benchmarks, not tests)."""

import json
import pathlib
import sys

import pytest

BENCHES = pathlib.Path(__file__).resolve().parent.parent / "benches"
sys.path.insert(0, str(BENCHES))


def test_compare_harness_runs_and_reports_every_method(tmp_path):
    import compare

    assert compare.main(["--quick", "--n-random", "1", "--no-docs", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "compare.json").read_text())
    names = {r["method"] for r in data["case"]}
    assert {"ocqs strict", "ocqs paper", "lin1983"} <= names
    for r in data["case"]:
        assert ("error" in r) or (r["time"] > 0 and r["floor"] > 0), r
        if r["method"] == "ocqs strict" and "error" not in r:
            assert r["ok"], r
        if "error" not in r:
            # floors are certificates; a verified trajectory is within rtol = 1e-9 of its limits
            slack = 0.0 if r["method"] == "ocqs strict" else 1e-9
            assert r["time"] >= r["floor"] * (1 - slack) or not r["ok"], "a verified trajectory beat a proven floor"
    md = (tmp_path / "compare.md").read_text()
    assert "| method |" in md


def test_peer_adapters_give_exact_trajectories():
    import numpy as np
    import peers

    import ocqs

    task = ocqs.examples.puma600()
    try:
        traj, _ = peers.ruckig_plan(task)
    except peers.Missing:
        pytest.skip("ruckig not installed")
    v = ocqs.verify(traj, task, path="constrained")
    assert v.ok, str(v)  # stop at every via point: always feasible
    np.testing.assert_allclose(traj(traj.via_times[3, 0]), task.via_points[3], atol=1e-9)
