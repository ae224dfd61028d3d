"""Weighted whole-body LQP controller (tasks, solver back ends, the controller)."""
from .axis_task import FrameAxesTask
from .lqp import ControllerConfig, ControlOutput, LQPController, LQPProblem
from .solvers import DenseQP, make_solver
from .tasks import (
    ComTask,
    ForceRegularizationTask,
    FramePositionTask,
    KinematicState,
    PostureTask,
    TorqueRegularizationTask,
)

__all__ = ["ControlOutput", "ControllerConfig", "LQPController", "LQPProblem", "DenseQP", "make_solver",
           "ComTask", "ForceRegularizationTask", "FrameAxesTask", "FramePositionTask", "KinematicState",
           "PostureTask", "TorqueRegularizationTask"]
