"""06 — Many tasks at once: plan_many plans them in parallel (Rust threads, the GIL released);
result i equals plan(tasks[i]).

    python examples/python/06_plan_many.py
"""
import numpy as np
import ocqs

# 200 three-joint tasks of five via points on a deterministic pattern
k, i, j = np.meshgrid(np.arange(200), np.arange(5), np.arange(3), indexing="ij")
via = np.sin((k * 7 + i * 3 + j * 5) * 0.37) * 1.5
tasks = [ocqs.Task(v, velocity=[1.0, 1.5, 2.0], acceleration=[2.0, 3.0, 4.0], jerk=[10.0, 15.0, 20.0]) for v in via]
results = ocqs.plan_many(tasks, method="strict")
verified = sum(r.verification.ok for r in results)
gaps = [r.bounds.gap(r.duration) for r in results]
print(f"{len(tasks)} tasks: {len(results)} planned, {verified} verified, mean gap to the floor {np.mean(gaps):.3f} %")
assert verified == len(tasks)
