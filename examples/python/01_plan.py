"""01 — Plan the paper's case: a PUMA 600 through the eight via points of Table 1 under the limits
of Table 2 (torque included), with the strict planner, in both path modes.

    python examples/python/01_plan.py
"""
import ocqs

task = ocqs.examples.puma600()  # degrees
for path in ("unconstrained", "constrained"):
    res = ocqs.plan(task, method="strict", path=path)
    print(f"{path:>13}: {res.duration:.3f} s, {res.bounds.gap(res.duration, path):.2f} % above the proven "
          f"floor of {res.bounds.floor(path):.3f} s, every limit honoured: {res.verification.ok}")
    # the trajectory is in the task's unit (degrees here), one piecewise cubic per joint
    print("  joint angles half-way (deg):", res.trajectory(res.duration / 2).round(2))
