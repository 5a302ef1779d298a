"""03 — Proven lower bounds: no trajectory through the via points, under the limits, is faster.
Each planner's result is measured against the floor of its path mode.

    python examples/python/03_lower_bound.py
"""
import ocqs

task = ocqs.examples.puma600()
b = ocqs.lower_bound(task)
print(b)
print("constrained floor cuts the task at via points", b.constrained_cuts)
for method, path in (("strict", "unconstrained"), ("strict", "constrained"), ("lin1983", "constrained")):
    r = ocqs.plan(task, method=method, path=path)
    print(f"{method:>8} {path:>13}: {r.duration:.3f} s, +{b.gap(r.duration, path):.2f} % over the floor "
          f"{b.floor(path):.3f} s (verified: {r.verification.ok})")
