"""Fatigue node (3CC-r units of muscle groups, core/model/fatigue.py): desired_torque k + max_torque k ->
/dhm/fatigue_state k (MA, MR, MF of each direction's unit) + /dhm/fatigued_max_torque k
(τ_max(f) = Γ_max (1 − MF)); with the exertion proxy on (core/model/exertion.py) also /dhm/exertion k
(Borg CR-10 proxy) and /dhm/fatigue_units k (MA, MR, MF of each unit; the unit names are in its
ready message, so the recorder puts them into the bag metadata ``unit``)."""

from __future__ import annotations

import sys

from .. import messages
from ..core.runtime.scenario import Scenario
from ..core.runtime.stages import FatigueStage
from .base import LoopNode, main_for


class FatigueNode(LoopNode):
    ROLE = "fatigue_node"

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        scenario = Scenario.from_config(self.config)
        self.stage = FatigueStage(scenario)
        self.run_steps = scenario.steps

    def ready_info(self) -> dict:
        info = super().ready_info()
        if self.stage.proxy is not None:
            info["unit"] = list(self.stage.unit_names)
        return info

    def on_step(self, k: int, inputs: dict) -> dict:
        compartments, fatigued_max = self.stage(inputs[messages.DESIRED_TORQUE].effort,
                                                inputs[messages.MAX_TORQUE].array)
        t = k * self.dt
        out = {messages.FATIGUE_STATE: messages.cdr_array(messages.FATIGUE_STATE, t, k, compartments),
               messages.FATIGUED_MAX_TORQUE: messages.cdr_array(messages.FATIGUED_MAX_TORQUE, t, k, fatigued_max)}
        if self.stage.exertion is not None:
            out[messages.EXERTION] = messages.cdr_array(messages.EXERTION, t, k, self.stage.exertion)
            out[messages.FATIGUE_UNITS] = messages.cdr_array(messages.FATIGUE_UNITS, t, k, self.stage.unit_state)
        return out


def main(args=None) -> int:
    return main_for(FatigueNode, args)


if __name__ == "__main__":
    sys.exit(main())
