"""05 — A robot from a URDF, with torque limits: the strict planner slows the motion where the
inverse dynamics (τ = D(θ)θ̈ + h(θ, θ̇) + c(θ), eq. 52) would exceed them, and the verifier checks
the torques along the result.

    python examples/python/05_urdf_torque.py
"""
import os

import numpy as np
import ocqs

# examples/two_link.urdf: two links in a vertical plane, both joints about y, gravity −z
robot = ocqs.robots.from_urdf(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "two_link.urdf"))
via = [[0.0, 0.0], [-1.2, 1.5], [0.8, -0.5], [0.0, 0.0]]
kin = dict(velocity=[3.0, 4.0], acceleration=[40.0, 60.0], jerk=[800.0, 1200.0])
fast = ocqs.plan(ocqs.Task(via, **kin), method="strict")
task = ocqs.Task(via, **kin, torque=robot.joint_limits["effort"], robot=robot)  # the URDF's efforts
r = ocqs.plan(task, method="strict")
print(f"kinematic limits only: {fast.duration:.3f} s; with torque limits: {r.duration:.3f} s "
      f"(verified: {r.verification.ok})")
print(f"largest |τ|/limit along the result: {r.verification.max_ratio['torque']:.4f}")
t, tau = robot.torques(r.trajectory, rate=2.0)
for ti, row in zip(t, tau):
    print(f"  t = {ti:.3f} s: τ = {np.round(row, 2)}")
