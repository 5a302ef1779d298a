"""ocqs — minimum-time trajectories for robot arms through via points, under limits on position,
velocity, acceleration, jerk and actuator torque.

The OCQS algorithm (Optimum Cubic-Quadratic Splines) as published, an independent verifier, proven
lower bounds on the time, and a strict planner whose every trajectory honours every limit.

>>> import ocqs
>>> task = ocqs.examples.puma600()
>>> res = ocqs.plan(task, method="paper", path="unconstrained")
>>> print(res)                      # doctest: +SKIP
"""

from . import _ocqs
from . import examples, robots, spline
from .errors import InfeasibleError, MemoryBudgetError, OcqsError, TaskError
from .planning import PlanResult, SearchStep, plan, plan_many
from .robots import Robot
from .task import Limits, Task, load_task
from .trajectory import Sample, Trajectory
from .verification import LowerBound, Verification, Violation, lower_bound, verify

__version__ = _ocqs.__version__

__all__ = [
    "Task",
    "Limits",
    "load_task",
    "Trajectory",
    "Sample",
    "plan",
    "plan_many",
    "PlanResult",
    "SearchStep",
    "verify",
    "Verification",
    "Violation",
    "lower_bound",
    "LowerBound",
    "Robot",
    "robots",
    "examples",
    "OcqsError",
    "TaskError",
    "InfeasibleError",
    "MemoryBudgetError",
]
