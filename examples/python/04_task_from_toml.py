"""04 — Your own task from a TOML task file (the schema: ``angle_unit``, ``via_points``,
``intervals``, ``[limits]``, ``[boundary]``, ``[robot]``; unknown keys are errors).

    python examples/python/04_task_from_toml.py
"""
import os
import tempfile

import ocqs

MY_TASK = """
angle_unit = "deg"
via_points = [[0, 0, 0], [45, -30, 60], [90, 10, 20], [30, 40, -10]]

[limits]
velocity = [120, 100, 150]
acceleration = [300, 250, 400]
jerk = [1500, 1200, 2000]
position = [[-180, 180], [-90, 90], [-120, 120]]

[boundary]
start_velocity = [10, 0, 0]
"""

with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "my_task.toml")
    with open(path, "w") as f:
        f.write(MY_TASK)
    task = ocqs.Task.from_toml(path)
    r = ocqs.plan(task, method="strict", path="constrained")
    print(f"my task: {r.duration:.3f} s, verified: {r.verification.ok}")

    # a typo is an error naming the key, with a suggestion
    with open(path, "w") as f:
        f.write(MY_TASK.replace("velocity = [120", "velocty = [120"))
    try:
        ocqs.Task.from_toml(path)
    except ocqs.TaskError as e:
        print("a typo:", str(e).splitlines()[-1])

# the paper's case as a file (relative URDF paths are taken from the file's folder)
here = os.path.dirname(os.path.abspath(__file__))
puma = ocqs.Task.from_toml(os.path.join(here, "..", "puma600.toml"))
r = ocqs.plan(puma, method="strict", path="constrained")
print(f"examples/puma600.toml: {r.duration:.3f} s, verified: {r.verification.ok}")
