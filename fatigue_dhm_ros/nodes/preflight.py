"""Every check the launched nodes run on their parameters, run once before any of them starts.

``fatigue-dhm launch`` calls :func:`check_node_params` on the flat parameters it will give the
nodes (file plus overrides): the objects each node builds in its ``__init__`` are built here
from the same parameters by the same constructors (the scenario and the stages of the
in-process loop: physics with its perturbations, the controllers, strength, fatigue; the
launch, recorder and viewer settings), so a key, type or range any node would refuse fails
here as one ParameterError naming it (exit 2), not as seven processes printing it.
"""

from __future__ import annotations

from typing import Any, Mapping

from ..core.runtime.loop import Loop
from ..core.runtime.scenario import Scenario
from ..messages.scene import SceneWriter
from .base import run_graph


def check_node_params(flat: Mapping[str, Any]) -> Scenario:
    """Build what the nodes build from ``flat``; the scenario, or a ParameterError naming the key."""
    scenario = Scenario.from_params(flat)   # the configuration tree: every key every node reads
    loop = Loop(scenario)                 # the stages the nodes build: physics, controller, strength, fatigue
    run_graph(scenario.params)
    scenario.config.recorder.require_path()   # recorder_node
    SceneWriter(scenario, loop.task_names, loop.external_bodies)   # viewer_node and recorder_node (viz.*)
    return scenario
