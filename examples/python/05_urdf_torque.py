"""05 — A robot from a URDF, with torque limits: the strict planner slows the motion where the
inverse dynamics (τ = D(θ)θ̈ + h(θ, θ̇) + c(θ), eq. 52) would exceed them, and the verifier checks
the torques along the result.

    python examples/python/05_urdf_torque.py
"""
import numpy as np
import ocqs

# Two links in a vertical plane: joint 1 at the base, joint 2 at the end of a 0.5 m link, both
# about y; gravity acts along −z.
ARM = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0.25 0 0"/><mass value="4.0"/>
      <inertia ixx="0.01" iyy="0.09" izz="0.09" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.2 0 0"/><mass value="2.0"/>
      <inertia ixx="0.005" iyy="0.03" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="45" velocity="3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <origin xyz="0.5 0 0"/><parent link="upper"/><child link="fore"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="15" velocity="4"/>
  </joint>
</robot>"""

robot = ocqs.robots.from_urdf_string(ARM)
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
