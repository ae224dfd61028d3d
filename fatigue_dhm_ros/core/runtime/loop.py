"""The in-process lock-step loop: the stages of the node graph chained without DDS.

Step k: physics state k -> the step controller builds the LQP of state k once and solves
it with the nominal bounds: τ_des(k); strength Γ_max(k) -> fatigue τ_max(f)(k) -> the same
LQP solved with τ_max(f): τ(k) -> physics advances to k+1. The node graph runs the very
same stages (core/runtime/stages.py) in the same order: the dummy node the build and the nominal
solve, the constrained node the build and both solves.
"""

from __future__ import annotations

from typing import Iterator

from .scenario import Scenario
from .stages import FatigueStage, PhysicsStage, StepController, StrengthStage
from .stepdata import StepData


class Loop:
    """Runs a scenario step by step; each :meth:`step` returns the StepData of one step."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.physics = PhysicsStage(scenario)
        bodies = self.physics.external_bodies
        self.controller = StepController(scenario, bodies)
        self.strength = StrengthStage(scenario)
        self.fatigue = FatigueStage(scenario)

    @property
    def task_names(self) -> list[str]:
        return self.controller.task_names

    @property
    def external_bodies(self) -> list[str]:
        return self.physics.external_bodies

    def step(self) -> StepData:
        k = self.physics.step_index
        s = self.physics.state()
        problem = self.controller.build(k, s["q"], s["qd"], s["base"], s["external_wrench"])
        desired = self.controller.nominal(problem)                       # nominal bounds: τ_des
        gamma = self.strength(s["q"], s["qd"])
        compartments, fatigued_max = self.fatigue(desired.tau, gamma)
        if self.fatigue.exertion is not None:
            self.physics.note_exertion(k, self.fatigue.exertion)   # the exertion stop (core/control/task_plan.py)
        command = self.controller.bounded(problem, fatigued_max)         # the same LQP under τ_max(f)
        data = StepData(
            step=k, time=k * self.scenario.dt, q=s["q"], qd=s["qd"], effort=s["effort"],
            base=s["base"], tau_des=desired.tau, max_torque=gamma, fatigue_state=compartments,
            fatigued_max_torque=fatigued_max, tau_cmd=command.tau,
            contact_wrenches=s["contact_wrenches"], external_wrench=s["external_wrench"],
            task_errors=command.task_errors, task_state=s.get("task_state"),
            exertion=self.fatigue.exertion, fatigue_units=self.fatigue.unit_state,
        )
        self.physics.apply(command.tau)
        return data

    @property
    def stop_reason(self) -> str | None:
        """Why the task's stop criterion ended the run (None: it did not)."""
        return self.physics.stop_reason

    def run(self, steps: int | None = None) -> Iterator[StepData]:
        """Yield StepData for ``steps`` steps (default: the scenario's duration), or up to
        the step where the task's stop criterion holds."""
        for _ in range(self.scenario.steps if steps is None else steps):
            yield self.step()
            if self.physics.stop_reason is not None:
                return
