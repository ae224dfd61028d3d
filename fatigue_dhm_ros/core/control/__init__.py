"""Weighted whole-body LQP controller (tasks, solver back ends, the controller)."""
from fatigue_dhm_ros.core.control.axis_task import FrameAxesTask
from fatigue_dhm_ros.core.control.lqp import ControllerConfig, ControlOutput, LQPController, LQPProblem
from fatigue_dhm_ros.core.control.solvers import DenseQP, make_solver
from fatigue_dhm_ros.core.control.tasks import (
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
