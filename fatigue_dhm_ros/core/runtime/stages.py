"""The stages of one control step, as the nodes and the in-process loop call them.

Each stage owns one core object and maps contract arrays (names.COORDINATES order,
the layouts of docs/reference/contract.md) to contract arrays. A node wraps one stage (both controller
nodes a :class:`StepController`); the loop in core/runtime/loop.py chains physics, the step
controller, strength and fatigue. Because both call the same code with the same inputs
(bit-identical float64 arrays, decoded from the same layouts), the node graph and the
library produce the same trajectories.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ..control import ControlOutput, LQPController, LQPProblem
from ..control.posture_adaptation import PostureAdaptation
from ..control.posture_yield import PostureYield
from ..model.exertion import Exertion, exertion_on
from ..model.fatigue import FatigueConfig, FatigueModel, target_load
from ..model.state import base_state, pinocchio_state
from ..model.strength import StrengthModel
from ..simulation.motor_noise import MotorNoise
from ..simulation.physics import Physics
from .scenario import Scenario
from .task_control import ControllerTask, PhysicsTask


def external_list(bodies, wrenches: np.ndarray):
    """[(frame, wrench6 world)] for the controller from the /dhm/external_wrench payload."""
    return [(b, np.asarray(w, float)) for b, w in zip(bodies, wrenches)]


class PhysicsStage:
    """Pinocchio contact dynamics: publishes state k, applies torque command k."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.human = scenario.human
        config = scenario.config
        self.physics = Physics(scenario.human, config.physics, config.perturbation_schedule(), scenario.q0,
                               scenario.v0)
        self.step_index = 0
        self.effort = np.zeros(len(self.human.coord_v_idx))
        self.noise = MotorNoise(config.motor_noise, scenario.dt) if config.motor_noise.enabled else None
        # the scenario's task (core/control/task_plan.py): /dhm/task_state and the stop criterion
        self.task = None if scenario.task is None else PhysicsTask(scenario.task, self.human, scenario.q0)
        self.stop_reason: str | None = None
        self.stops_on_exertion = self.task is not None and scenario.task.spec.stop.criterion == "exertion"
        self._unit_names = FatigueConfig.from_params(scenario.params).unit_map.names if self.stops_on_exertion else ()

    @property
    def time(self) -> float:
        return self.step_index * self.scenario.dt

    @property
    def external_bodies(self) -> list[str]:
        return list(self.physics.external_bodies)

    def state(self) -> dict:
        """Arrays of state k: q, qd, effort (36,), base (13,), contact (2,6), external (nb,6);
        with a task also task_state (3,), and ``stop_reason`` is set at the state where the
        task's stop criterion holds (the run ends after this step)."""
        q, v, h = self.physics.q, self.physics.v, self.human
        out = {
            "q": np.array(q[h.coord_q_idx]), "qd": np.array(v[h.coord_v_idx]),
            "effort": self.effort.copy(), "base": base_state(q, v),
            "contact_wrenches": np.array(self.physics.contact_wrenches()),
            "external_wrench": np.array(self.physics.external_wrenches()).reshape(-1, 6),
        }
        if self.task is not None:
            k = self.step_index
            out["task_state"] = self.task.task_state(k)
            if self.stop_reason is None:
                self.stop_reason = self.task.check_stop(k, out["q"], out["qd"], out["base"])
        return out

    def note_exertion(self, step: int, exertion) -> str | None:
        """The /dhm/exertion payload of ``step`` (the current state's): with the task's stop
        criterion ``exertion`` sets ``stop_reason`` once its threshold is reached (the run
        ends after this step's command). Returns ``stop_reason``."""
        if self.stops_on_exertion and self.stop_reason is None:
            self.stop_reason = self.task.plan.spec.stop.exertion_reason(step, exertion, self._unit_names)
        return self.stop_reason

    def set_input_wrench(self, frame: str, wrench) -> None:
        """The /dhm/external_wrench_input on ``frame`` (world, at its origin), held from the
        state published next; raises ValueError for a frame that is not an input frame."""
        self.physics.set_input_wrench(frame, wrench)

    def prepare(self) -> None:
        """Precompute the torque-independent terms of the coming step (Physics.prepare):
        the physics node calls it after publishing state k, while the command is on its way."""
        self.physics.prepare()

    def apply(self, tau_cmd: np.ndarray) -> None:
        """Advance from step k to k+1 under the command of step k (raises SimulationDivergedError).

        With ``motor_noise.enabled`` the body receives the command plus motor noise
        (core/simulation/motor_noise.py); ``effort`` of the next state is the torque the body received.
        """
        tau = np.asarray(tau_cmd, float)
        if self.noise is not None:
            tau = self.noise(tau)
        self.physics.step(tau)
        self.effort = tau.copy()
        self.step_index += 1


class StepController:
    """The controller of one step: :meth:`build` the LQP of state k once, :meth:`nominal`
    solves it with the nominal bounds (τ_des, the paper's dummy controller), :meth:`bounded`
    with τ_max(f) (the command, the constrained controller).

    One LQPController builds; the two kinds of solve run on two sets of QP back ends, each
    warm-started from its own previous solves only (the nominal solves from the nominal
    ones), so the loop (one object, build + two solves) and the graph (the dummy node: build +
    nominal; the constrained node: build + nominal + bounded, the nominal optimum left in the
    problem for the reuse check) compute the same bits. ``bounded=False`` (the dummy node)
    makes no back ends for the bounded solve.

    With ``controller.adaptation.model: static_effort`` the posture reference of step k is
    advanced before its build from the arrays of step k − 1 (state, external wrenches,
    τ_max(f), Γ_max: core/control/posture_adaptation.py). τ_max(f) of step k − 1 is that of
    this controller's last bounded solve, or ``previous_bounds`` (the dummy node, which makes
    no bounded solve, receives it); Γ_max is recomputed from the state of step k − 1 with the
    strength stage's model. So every step controller of a run uses the same reference.
    """

    def __init__(self, scenario: Scenario, bodies, bounded: bool = True):
        self.scenario = scenario
        self.human = scenario.human
        self.bodies = list(bodies)
        self.controller = LQPController(scenario.human, scenario.config.controller, scenario.q0)
        self.task = (None if scenario.task is None else
                     ControllerTask(scenario.task, scenario.human, scenario.q0, self.controller))
        self.nominal_bounds = np.array(scenario.human.effort_limit)
        self.bounded_back_ends = self.controller.new_back_ends() if bounded else None
        # controller.tasks.posture.yield_time > 0: the bounded solves let the posture reference
        # yield while a bound binds (core/control/posture_yield.py)
        T = self.controller.cfg.posture_yield_time
        self.posture_yield = (PostureYield(self.controller, scenario.dt, T, self.bounded_back_ends)
                              if T > 0 and bounded else None)
        adaptation = self.controller.cfg.adaptation
        self.adaptation = (None if adaptation.model == "none" else
                           PostureAdaptation(self.controller, adaptation, scenario.dt))
        h = self.human
        self.strength = (None if self.adaptation is None else
                         StrengthModel(scenario.config.strength, h.mass, h.stature, h.sex))
        self._previous = None               # (q36, qd36, external) of the last build
        self._last_bounds = None            # τ_max(f) of the last bounded solve

    @property
    def task_names(self) -> list[str]:
        return list(self.controller.task_names)

    def build(self, step: int, q36, qd36, base, external, previous_bounds=None) -> LQPProblem:
        """The LQP of state ``step`` from its contract arrays (with a task: its references
        first; with adaptation: the posture reference, see the class doc)."""
        q, v = pinocchio_state(self.human, q36, qd36, base)
        if self.task is not None:
            self.task.update(step, q)
        external = external_list(self.bodies, external)
        if self.adaptation is not None:
            self._adapt(step, self._last_bounds if previous_bounds is None else previous_bounds)
            self._previous = (np.array(q36, float), np.array(qd36, float), [(b, w.copy()) for b, w in external])
        return self.controller.build(q, v, step * self.scenario.dt, external)

    def _adapt(self, step: int, bounds) -> None:
        """Advance the posture reference to that of ``step`` (nothing before τ_max(f) of a step is known)."""
        if self._previous is None or bounds is None:
            return
        q36, qd36, external = self._previous
        reference = self.adaptation.advance(step, self.controller.state, external, bounds,
                                            lambda: self.strength.max_torque(q36, qd36),
                                            lambda: self.strength.angle_slope(q36, qd36))
        self.controller.posture_task.reference[:] = reference

    def nominal(self, problem: LQPProblem) -> ControlOutput:
        """τ_des: ``problem`` under the nominal bounds; its optimum stays in the problem."""
        return self.controller.solve(problem, self.nominal_bounds, self.nominal_bounds)

    def bounded(self, problem: LQPProblem, bounds: np.ndarray) -> ControlOutput:
        """The command: ``problem`` under τ_max(f), ``bounds`` (36, 2) magnitudes [+q, −q]."""
        if self.bounded_back_ends is None:
            raise ValueError("this step controller was made without bounded solves (bounded=False)")
        self._last_bounds = bounds
        if self.posture_yield is not None:
            return self.posture_yield.solve(problem, bounds[:, 0], bounds[:, 1])
        return self.controller.solve(problem, bounds[:, 0], bounds[:, 1], self.bounded_back_ends)


class StrengthStage:
    """Γ_max (36, 2) for the current posture and joint velocities."""

    def __init__(self, scenario: Scenario):
        h = scenario.human
        self.model = StrengthModel(scenario.config.strength, h.mass, h.stature, h.sex)

    def __call__(self, q36, qd36) -> np.ndarray:
        return np.asarray(self.model.max_torque(q36, qd36), float)


class FatigueStage:
    """3CC-r: τ_des, Γ_max of step k -> (compartments (36,2,3), τ_max(f) (36,2)) of step k.

    With the exertion proxy on (core/model/exertion.py ``exertion_on``) each call also sets
    ``exertion`` (3,) and ``unit_state`` (n_units, 3) of the step (None otherwise)."""

    def __init__(self, scenario: Scenario | Mapping, dt: float | None = None):
        if isinstance(scenario, Scenario):
            params = scenario.params
            self.model = FatigueModel(scenario.config.fatigue, scenario.dt if dt is None else dt)
        else:
            params = scenario
            self.model = FatigueModel.from_params(scenario, dt)
        cfg = self.model.config
        self.proxy = (Exertion(self.model.dt, cfg.exertion_smoothing, cfg.exertion_rated() & ~self.model.units_at_rest)
                      if exertion_on(params) else None)
        self.exertion: np.ndarray | None = None
        self.unit_state: np.ndarray | None = None

    @property
    def unit_names(self) -> tuple:
        return self.model.unit_names

    def bag_metadata(self) -> dict:
        """The bag metadata of /dhm/fatigue_units' unit axis ({} when the topic is off)."""
        return {} if self.proxy is None else {"unit": list(self.unit_names)}

    def __call__(self, tau_des, gamma_max) -> tuple[np.ndarray, np.ndarray]:
        model = self.model
        model.step(target_load(tau_des, gamma_max))
        if self.proxy is not None:
            self.exertion = self.proxy.update(model.target_load, 1.0 - model.units.mf)
            self.unit_state = model.unit_state
        return model.state, model.fatigued_max_torque(gamma_max)   # state: a fresh array
