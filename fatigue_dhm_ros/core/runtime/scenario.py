"""A scenario: one ``ros__parameters`` file with everything a run needs.

Top-level prefixes and who reads them:

- ``human.*``          operator (core/model/human.py)
- ``sim.dt``, ``sim.duration``  control period and default run length, s
- ``scenario.*``       name, description, initial posture (rad, OpenSim coordinate names)
- ``physics.*``, ``perturbations.*``  contact physics and external wrenches (core/simulation/physics.py;
  the perturbation frames are checked against the model's body frames here)
- ``controller.*``     LQP tasks, weights, solver (core/control/)
- ``strength.*``       Γ_max model (core/model/strength.py)
- ``fatigue.*``        3CC-r model (core/model/fatigue.py)
- ``motor_noise.*``    signal-dependent torque noise at the body, off by default (core/simulation/motor_noise.py)
- ``task.*``           phases, hand targets, force exertions, cycles, stop (core/control/task_plan.py)
- ``launch.*``, ``recorder.*``  the node graph (tools/launcher.py, nodes/recorder_node.py)
- ``viz.*``            viewer topics: /tf, markers, wrenches (core/viz/scene.py)
- ``ergonomics.*``     RULA/REBA/EN 1005-4 thresholds and task factors (core/analysis/ergonomics/settings.py)

The flat parameters are read once into the configuration tree (core/runtime/config_tree.py
``ScenarioConfig``); every stage — in-process loop and nodes alike — builds its part from
its own config of that tree, and a bag's stored parameters are enough to re-run it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..config.params import ParameterError, load_params
from ..control.task_plan import TaskPlan, task_plan
from ..model import names
from ..model.human import HumanModel
from .config_tree import TOP_LEVEL, ScenarioConfig, check_top_level

__all__ = ["Scenario", "TOP_LEVEL", "check_top_level"]


@dataclass
class Scenario:
    """The configuration tree of a run (core/runtime/config_tree.py) plus what is derived from it:
    the operator, the initial state and the task resolved for the operator."""

    params: dict
    human: HumanModel
    dt: float
    duration: float
    name: str
    q0: np.ndarray
    v0: np.ndarray
    task: TaskPlan | None = None     # the ``task`` section resolved for this operator
    config: ScenarioConfig | None = None

    @classmethod
    def from_params(cls, flat: Mapping[str, Any]) -> "Scenario":
        return cls.from_config(ScenarioConfig.from_params(flat))

    @classmethod
    def from_config(cls, config: ScenarioConfig) -> "Scenario":
        """Build the operator and the initial state of the tree ``config`` (ParameterError when
        an initial angle is outside the operator's range of motion)."""
        human = config.human.build()
        for coord, value in config.scenario.initial_posture:
            i = names.COORDINATES.index(coord)
            if not human.lower[i] <= value <= human.upper[i]:
                raise ParameterError(f"parameter 'scenario.initial_posture.{coord}' = {value} rad is outside "
                                     f"the range of motion [{human.lower[i]:.3f}, {human.upper[i]:.3f}] rad")
        q0 = human.standing_configuration(dict(config.scenario.initial_posture))
        task = task_plan(config.task, human, config.controller)
        config.perturbation_schedule().check_frames(human.body_frames)   # before anything runs or is written
        return cls(config.params, human, config.sim.dt, config.duration, config.scenario.name, q0,
                   np.zeros(human.nv), task, config)

    @classmethod
    def from_file(cls, path: str | Path, overrides: Mapping[str, Any] | None = None) -> "Scenario":
        flat = load_params(path)
        flat.update(overrides or {})
        return cls.from_params(flat)

    @property
    def steps(self) -> int:
        """Number of control steps in ``duration``."""
        return int(round(self.duration / self.dt))
