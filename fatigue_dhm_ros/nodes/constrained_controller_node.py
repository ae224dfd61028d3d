"""Constrained controller node: LQP with |τ| ≤ τ_max(f); joint_states k + base_state k +
external_wrench k + fatigued_max_torque k -> /dhm/torque_command k + /dhm/task_errors k.

Its ready message carries the task and body orders, which the recorder writes into the
bag's custom metadata.
"""

from __future__ import annotations

import sys

from .. import messages as M
from .base import main_for
from .dummy_controller_node import DummyControllerNode


STATE_INPUTS = (M.JOINT_STATES, M.BASE_STATE, M.EXTERNAL_WRENCH)


class ConstrainedControllerNode(DummyControllerNode):
    ROLE = "constrained_controller_node"

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        self.task_names = self.stage.task_names

    def ready_info(self) -> dict:
        return {**super().ready_info(), "task": self.task_names, "body": self.bodies}

    def on_partial(self, k: int, inputs: dict) -> None:
        """The state of step k is complete, τ_max(f) is not: solve with the nominal bounds
        now (ControllerStage.prepare), while the dummy controller and the fatigue node work
        on the same step, so only the bound check or re-solve is left when τ_max(f) comes."""
        if M.FATIGUED_MAX_TORQUE in inputs or not all(t in inputs for t in STATE_INPUTS):
            return
        js = inputs[M.JOINT_STATES]
        try:
            self.stage.prepare(k, js.position, js.velocity, inputs[M.BASE_STATE].array,
                               inputs[M.EXTERNAL_WRENCH].array)
        except Exception as exc:  # noqa: BLE001 - solve() repeats the work and reports it
            self.get_logger().debug(f"step {k}: nominal pre-solve failed ({exc})")

    def on_step(self, k: int, inputs: dict) -> dict:
        out = self.solve(k, inputs)
        t = k * self.dt
        return {M.TORQUE_COMMAND: M.cdr_joint_state(t, effort=out.tau),
                M.TASK_ERRORS: M.cdr_array(M.TASK_ERRORS, t, k, out.task_errors)}


def main(args=None) -> int:
    return main_for(ConstrainedControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
