"""Constrained controller node: the LQP with |τ| ≤ τ_max(f); joint_states k + base_state k
+ external_wrench k + fatigued_max_torque k -> /dhm/torque_command k + /dhm/task_errors k.
See controller_node.py."""

from __future__ import annotations

import sys

from .base import main_for
from .controller_node import ControllerNode


class ConstrainedControllerNode(ControllerNode):
    ROLE = "constrained_controller_node"


def main(args=None) -> int:
    return main_for(ConstrainedControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
