"""Dummy controller node: LQP with nominal torque bounds; joint_states k + base_state k +
external_wrench k -> /dhm/desired_torque k (τ_des in ``effort``)."""

from __future__ import annotations

import sys

from .. import messages as M
from ..core.perturbation import PerturbationSchedule
from ..core.scenario import Scenario
from ..core.stages import ControllerStage
from .base import LoopNode, main_for


class DummyControllerNode(LoopNode):
    ROLE = "dummy_controller_node"
    BOUNDS = None  # nominal bounds (human.effort_limit)

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        self.scenario = Scenario.from_params(self.flat)
        self.bodies = list(PerturbationSchedule.from_params(self.flat).bodies)
        self.stage = ControllerStage(self.scenario, self.bodies)
        self.shapes[M.EXTERNAL_WRENCH] = (len(self.bodies), None)

    def solve(self, k: int, inputs: dict):
        js = inputs[M.JOINT_STATES]
        bounds = inputs[M.FATIGUED_MAX_TORQUE].array if M.FATIGUED_MAX_TORQUE in inputs else None
        return self.stage.solve(k, js.position, js.velocity, inputs[M.BASE_STATE].array,
                                inputs[M.EXTERNAL_WRENCH].array, bounds)

    def on_step(self, k: int, inputs: dict) -> dict:
        out = self.solve(k, inputs)
        return {M.DESIRED_TORQUE: M.cdr_joint_state(k * self.dt, effort=out.tau)}


def main(args=None) -> int:
    return main_for(DummyControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
