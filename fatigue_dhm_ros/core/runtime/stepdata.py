"""One lock-step of the simulation, as the in-process loop yields it (docs/reference/interfaces.md).

A plain container: no ROS imports. ``fatigue_dhm_ros.messages.step_messages`` turns it
into the contract topics; the nodes exchange exactly these fields over DDS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class StepData:
    """State and every stage's answer for step ``step`` at sim time ``time`` = step * dt."""

    step: int
    time: float                      # s
    q: np.ndarray                    # (36,) rad, names.COORDINATES order
    qd: np.ndarray                   # (36,) rad/s
    effort: np.ndarray               # (36,) N·m applied torque that led to this state
    base: np.ndarray                 # (13,) names.BASE_FIELDS
    tau_des: np.ndarray              # (36,) dummy controller
    max_torque: np.ndarray           # (36, 2) strength estimator, Γ_max
    fatigue_state: np.ndarray        # (36, 2, 3) fatigue model (MA, MR, MF)
    fatigued_max_torque: np.ndarray  # (36, 2)
    tau_cmd: np.ndarray              # (36,) constrained controller
    contact_wrenches: np.ndarray     # (2, 6) CONTACTS × WRENCH_FIELDS
    external_wrench: np.ndarray      # (nb, 6) bodies × WRENCH_FIELDS
    task_errors: np.ndarray          # (nt, 3) tasks × TASK_FIELDS
    task_state: np.ndarray | None = None   # (3,) TASK_STATE_FIELDS, runs with a task only
    exertion: np.ndarray | None = None     # (3,) EXERTION_FIELDS, runs with the exertion proxy only
    fatigue_units: np.ndarray | None = None   # (n_units, 3) MA, MR, MF of each 3CC unit, the same runs
