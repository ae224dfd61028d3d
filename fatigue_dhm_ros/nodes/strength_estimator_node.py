"""Strength estimator node: joint_states k -> /dhm/max_torque k (Γ_max, joint × direction, ≥ 0)."""

from __future__ import annotations

import sys

from .. import messages
from ..core.runtime.scenario import Scenario
from ..core.runtime.stages import StrengthStage
from .base import LoopNode, main_for


class StrengthEstimatorNode(LoopNode):
    ROLE = "strength_estimator_node"

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        scenario = Scenario.from_config(self.config)
        self.stage = StrengthStage(scenario)
        self.run_steps = scenario.steps

    def on_step(self, k: int, inputs: dict) -> dict:
        js = inputs[messages.JOINT_STATES]
        gamma = self.stage(js.position, js.velocity)
        return {messages.MAX_TORQUE: messages.cdr_array(messages.MAX_TORQUE, k * self.dt, k, gamma)}


def main(args=None) -> int:
    return main_for(StrengthEstimatorNode, args)


if __name__ == "__main__":
    sys.exit(main())
