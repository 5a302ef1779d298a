"""02 — The independent verifier: it reads nothing but a trajectory and a task, and checks every
limit exactly on every piece (torque sampled with refinement around peaks).

The paper's own procedure (§III.1–III.6) breaks the limits by construction; the verifier says where.
A hand-written trajectory is checked the same way.

    python examples/python/02_verify.py
"""
import numpy as np
import ocqs

# 1. The paper's method on its own case (kinematic limits): every result of plan() comes verified.
puma = ocqs.examples.puma600()
lim = puma.limits
task = ocqs.Task(puma.via_points, lim.velocity, lim.acceleration, lim.jerk, position=lim.position, angle_unit="deg")
paper = ocqs.plan(task, method="paper", path="unconstrained")
print(f"paper method: {paper.duration:.3f} s, verified: {paper.verification.ok}")
for quantity, ratio in paper.verification.max_ratio.items():
    print(f"  {quantity:>12}: worst |value|/limit {ratio:.3e}")

# 2. Any trajectory: one joint from 0 to 1 rad in 2 s along q(t) = (3t² − t³)/4, whose peak
#    velocity 0.75 rad/s is above the task's 0.5 rad/s. Pieces in scipy's PPoly convention.
task = ocqs.Task([[0.0], [1.0]], velocity=[0.5], acceleration=[2.0], jerk=[2.0])
cubic = (np.array([0.0, 2.0]), np.array([[-0.25], [0.75], [0.0], [0.0]]))
traj = ocqs.Trajectory.from_ppoly([cubic], via_times=[[0.0], [2.0]])
v = ocqs.verify(traj, task)
print("hand-written cubic verified:", v.ok)
for x in v.violations:
    print(f"  {x.quantity} of joint {x.joint} at t = {x.time:.3f} s: {x.value:.3f} against {x.limit:.3f}")
