"""The task in the control loop: time-varying frame references and the stop.

:class:`ControllerTask` (one per controller stage) sets, before the LQP of state k is
built, each moved frame task's reference through ``FramePositionTask.set_reference``
(position, velocity, acceleration, rotation): the task's desired acceleration is then the
PD law around the moving reference plus the reference's own acceleration (feed-forward),

    ẍ_des = a_ref − kp (x − p_ref) − kd (ẋ − v_ref),

so a minimum-jerk reach is tracked without the lag of a fixed-target PD law.
:class:`PhysicsTask` gives physics the task state of each state and the stop decision.
Both run a :class:`~fatigue_dhm_ros.core.control.task_plan.TaskRunner` on the published state of
each step, so the node graph and the in-process loop compute the same bits.
"""

from __future__ import annotations

import numpy as np

from ..control.task_plan import TaskPlan, TaskRunner
from ..model.state import pinocchio_state


class ControllerTask:
    """The task as a controller stage sees it: the references of the LQPController's frame
    tasks, set from the state of each step."""

    def __init__(self, plan: TaskPlan, human, q0, controller):
        self.human = human
        self.runner = TaskRunner(plan, human, q0)
        self.tasks = {t.name: t for t in controller.frame_tasks if t.name in plan.frames}

    def update(self, step: int, q) -> None:
        """Set the references of state ``step``; ``q``: its pinocchio configuration."""
        for name, (p, v, a, R) in self.runner.update(step, q).items():
            self.tasks[name].set_reference(p, v, a, R)


class PhysicsTask:
    """The task as physics sees it: /dhm/task_state of each state and the stop decision."""

    def __init__(self, plan: TaskPlan, human, q0):
        self.plan = plan
        self.human = human
        self.runner = TaskRunner(plan, human, q0)

    def task_state(self, step: int) -> np.ndarray:
        return self.plan.spec.task_state(step)

    def check_stop(self, step: int, q36, qd36, base) -> str | None:
        """The stop reason once the criterion holds at state ``step`` (the run ends after it)."""
        q, _ = pinocchio_state(self.human, q36, qd36, base)
        return self.runner.check_stop(step, q)
