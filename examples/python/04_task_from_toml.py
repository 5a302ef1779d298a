"""04 — Your own task from a TOML task file, ``examples/three_joints.toml`` (the schema of task files:
``angle_unit``, ``via_points``, ``intervals``, ``[limits]``, ``[boundary]``, ``[robot]``; unknown
keys are errors), and the paper's task file.

    python examples/python/04_task_from_toml.py
"""
import os
import tempfile

import ocqs

here = os.path.dirname(os.path.abspath(__file__))
task = ocqs.Task.from_toml(os.path.join(here, "..", "three_joints.toml"))
r = ocqs.plan(task, method="strict", path="constrained")
print(f"my task: {r.duration:.3f} s, verified: {r.verification.ok}")

# a typo is an error naming the key, with a suggestion
with open(os.path.join(here, "..", "three_joints.toml")) as f:
    text = f.read().replace("velocity = [120", "velocty = [120")
with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "typo.toml")
    with open(path, "w") as f:
        f.write(text)
    try:
        ocqs.Task.from_toml(path)
    except ocqs.TaskError as e:
        print("a typo:", str(e).splitlines()[-1])

# the paper's case as a file (relative URDF paths are taken from the file's folder)
puma = ocqs.Task.from_toml(os.path.join(here, "..", "puma600.toml"))
r = ocqs.plan(puma, method="strict", path="constrained")
print(f"examples/puma600.toml: {r.duration:.3f} s, verified: {r.verification.ok}")
