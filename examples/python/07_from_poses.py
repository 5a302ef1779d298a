"""07 — Via points from end-effector poses H(t_i) (eq. 3): the PUMA's closed-form inverse
kinematics, one branch (arm, elbow, wrist) kept along the sequence.

    python examples/python/07_from_poses.py
"""
import numpy as np
import ocqs

robot = ocqs.robots.puma600()
# poses along a joint path inside one configuration (in practice: from a CAD or a camera)
q0 = np.array([0.3, -0.8, 0.9, 0.4, 0.7, 0.2])
step = np.array([1.0, 0.5, -0.4, 0.8, 0.3, -1.0])
poses = np.array([robot.fk(q0 + 0.15 * k * step) for k in range(6)])
conf = robot.configuration_of(q0)
task = ocqs.Task.from_poses(robot, poses, configuration=conf,
                            velocity=[1.7, 1.6, 1.7, 2.6, 2.2, 1.9],
                            acceleration=[0.8, 0.7, 1.3, 1.2, 1.5, 1.4],
                            jerk=[1.0, 1.0, 1.0, 1.2, 1.3, 1.2])
print("configuration kept:", conf)
r = ocqs.plan(task, method="strict", path="constrained")
print(f"{r.duration:.3f} s through {len(poses)} poses, verified: {r.verification.ok}")
