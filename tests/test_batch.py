"""plan_many: the same results as plan, in order, errors naming their task; executors (a process
pool, a dask LocalCluster) give the same results; tasks and results pickle."""

import concurrent.futures
import pickle

import numpy as np
import pytest

import ocqs


def tasks(n, seed=7):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        k = int(rng.integers(3, 12))
        out.append(ocqs.Task(rng.uniform(-90, 90, (k, 3)), velocity=rng.uniform(50, 150, 3),
                             acceleration=rng.uniform(30, 90, 3), jerk=rng.uniform(40, 80, 3), angle_unit="deg"))
    return out


def same(a, b):
    assert a.duration == b.duration
    assert a.trajectory == b.trajectory
    assert a.table == b.table
    assert a.verification.ok == b.verification.ok
    assert a.verification.max_ratio == b.verification.max_ratio


@pytest.mark.parametrize("method, path", [("paper", "unconstrained"), ("paper", "constrained"), ("lin1983", "constrained")])
def test_plan_many_equals_plan_in_order(method, path):
    ts = tasks(12)
    many = ocqs.plan_many(ts, method=method, path=path)
    assert len(many) == len(ts)
    for t, r in zip(ts, many):
        same(r, ocqs.plan(t, method=method, path=path))


def test_errors_name_their_task_or_are_returned():
    ts = tasks(4)
    ts.insert(2, ocqs.Task([[0.0], [0.0]], velocity=[1.0], acceleration=[1.0], jerk=[1.0]))  # the procedure cannot finish
    try:
        ocqs.plan(ts[2], method="paper")
    except ocqs.OcqsError:
        pass
    else:
        pytest.skip("the paper method plans this task")
    with pytest.raises(ocqs.OcqsError, match=r"tasks\[2\]"):
        ocqs.plan_many(ts, method="paper")
    out = ocqs.plan_many(ts, method="paper", errors="return")
    assert isinstance(out[2], ocqs.OcqsError)
    assert all(isinstance(r, ocqs.PlanResult) for i, r in enumerate(out) if i != 2)
    with pytest.raises(ocqs.TaskError):
        ocqs.plan_many([ts[0], "not a task"])
    with pytest.raises(ocqs.TaskError):
        ocqs.plan_many(ts, errors="ignore")
    with pytest.raises(ocqs.TaskError):
        ocqs.plan_many(ts, speed="ludicrous")
    assert ocqs.plan_many([]) == []


def test_tasks_and_results_pickle():
    t = ocqs.examples.puma600()
    r = ocqs.plan(t, method="lin1983", path="constrained")
    r2 = pickle.loads(pickle.dumps(r))
    same(r, r2)
    e = pickle.loads(pickle.dumps(ocqs.TaskError("x", field="f", joint=1, via_point=2)))
    assert (e.field, e.joint, e.via_point) == ("f", 1, 2)


def test_process_pool_executor_gives_the_same_results():
    ts = tasks(6)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as ex:
        out = ocqs.plan_many(ts, method="paper", executor=ex)
    for t, r in zip(ts, out):
        same(r, ocqs.plan(t, method="paper"))


def test_dask_local_cluster():
    distributed = pytest.importorskip("distributed")
    ts = tasks(5)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            out = ocqs.plan_many(ts, method="paper", executor=client)
    for t, r in zip(ts, out):
        same(r, ocqs.plan(t, method="paper"))
