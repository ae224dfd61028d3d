"""Posture that yields to a binding torque bound (``controller.tasks.posture.yield_time``).

The constrained controller holds the hand and the centre of mass with the unfatigued
posture as its reference (the posture task, weight 0.1, kp 20). When a fatigued bound
binds, it can hold the hand only in another posture (girdle elevated, arm abducted, trunk
bent); without this, its posture task pulls back to the unfatigued posture, where the
bound binds again, and the arm swings in a limit cycle (docs/limits.md: 6.8° of
abduction peak to peak, period 0.85 s, bench/limit_cycle.py). With a yield time T > 0 the
constrained controller's posture reference r follows the reached posture q while a
bound binds (first order, dr/dt = (q − r)/T, updated once per step from the state of
the step after a binding solve) and stays where it got to otherwise (the operator keeps
the adapted posture; it does not return as capacity recovers). Only the constrained
controller's solve changes: the posture gradient of the shared problem is shifted by
−w·kp·(r − r0) on the coordinates' accelerations, the same QP otherwise. With T = 0
(default) nothing changes.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .lqp import ControlOutput, LQPController, LQPProblem, QPBackEnds

BIND_TOL = 1e-6   # N·m: a torque this close to its bound counts as binding


class PostureYield:
    """Wraps :meth:`LQPController.solve` of the constrained controller (see module doc)."""

    def __init__(self, controller: LQPController, dt: float, yield_time: float,
                 back_ends: QPBackEnds | None = None):
        if not yield_time > 0:
            raise ValueError("PostureYield needs a yield time > 0 s")
        self.controller = controller
        self.back_ends = back_ends          # the QPs of the solves (None: the controller's own)
        task = controller.posture_task
        self.reference0 = task.reference.copy()
        self.reference = task.reference.copy()
        w = task.weight if task.weights is None else task.weights
        self._gain = np.broadcast_to(np.asarray(w, float) * task.kp, self.reference.shape).copy()
        self.rate = min(dt / yield_time, 1.0)
        self.binding = False

    def solve(self, problem: LQPProblem, tau_pos_max, tau_neg_max) -> ControlOutput:
        c = self.controller
        if self.binding:
            q = problem.state.q[c.q_idx]
            self.reference += (q - self.reference) * self.rate
        shift = self.reference - self.reference0
        if shift.any():
            g = problem.g.copy()
            g[c.v_idx] -= self._gain * shift
            problem = dataclasses.replace(problem, g=g, optimum=None)
        out = c.solve(problem, tau_pos_max, tau_neg_max, self.back_ends)
        self.binding = bool(((out.tau >= np.asarray(tau_pos_max) - BIND_TOL)
                             | (out.tau <= -np.asarray(tau_neg_max) + BIND_TOL)).any())
        return out
