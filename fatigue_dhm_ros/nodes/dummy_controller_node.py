"""Dummy controller node: the LQP with nominal torque bounds; joint_states k + base_state k
+ external_wrench k -> /dhm/desired_torque k (τ_des in ``effort``). See controller_node.py."""

from __future__ import annotations

import sys

from .base import main_for
from .controller_node import ControllerNode


class DummyControllerNode(ControllerNode):
    ROLE = "dummy_controller_node"


def main(args=None) -> int:
    return main_for(DummyControllerNode, args)


if __name__ == "__main__":
    sys.exit(main())
