"""The LQP controller node: joint_states k + base_state k + external_wrench k (+ the
optional bounds input /dhm/fatigued_max_torque k) -> its torques of step k.

One class serves both roles of the graph (nodes/base.py GRAPH), each with one
StepController (core/runtime/stages.py), the loop's: without the bounds input it is the dummy
controller (build, nominal solve -> /dhm/desired_torque), with it the constrained controller
(build, nominal solve, bounded solve under τ_max(f) -> /dhm/torque_command +
/dhm/task_errors; its ready message carries the task and body orders, which the recorder
writes into the bag).

The constrained role builds the LQP of step k as soon as the state is complete and
solves it with the nominal bounds at once, as the loop does, while the dummy node and the
fatigue node work on the same step: when τ_max(f) comes, only the reuse check (the nominal
optimum satisfies τ_max(f) and none of its binding bounds is loosened) or the re-solve is
left. The nominal solve repeats the dummy node's (another process) so that the problem
holds the nominal optimum, as in the loop: one build and two solves per step.

With posture adaptation the dummy node also reads /dhm/fatigued_max_torque: the message of
step k − 1 counts as an input of step k (there is none for step 0), so that its step
controller advances the posture reference of step k from the same arrays as the
constrained node's, which remembers τ_max(f) of its own last bounded solve.
"""

from __future__ import annotations

from .. import messages
from ..core.runtime.scenario import Scenario
from ..core.runtime.stages import StepController
from .base import LoopNode

STATE_INPUTS = (messages.JOINT_STATES, messages.BASE_STATE, messages.EXTERNAL_WRENCH)
BOUNDS_INPUT = messages.FATIGUED_MAX_TORQUE


class ControllerNode(LoopNode):
    """Base of DummyControllerNode and ConstrainedControllerNode (which set ROLE only)."""

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        self.scenario = Scenario.from_config(self.config)
        self.run_steps = self.scenario.steps
        self.bodies = list(self.config.external_bodies)
        self.shapes[messages.EXTERNAL_WRENCH] = (len(self.bodies), None)
        self.bounded = messages.TORQUE_COMMAND in self.outputs
        self.stage = StepController(self.scenario, self.bodies, bounded=self.bounded)
        # the dummy with posture adaptation: τ_max(f) of step k − 1 is an input of step k
        self.lagged_bounds = not self.bounded and BOUNDS_INPUT in self.inputs
        if self.lagged_bounds:
            self._pending[0] = {BOUNDS_INPUT: None}       # step 0 has no previous bounds
        self.problem = None                 # (step, LQPProblem, nominal ControlOutput) of the last state

    def decode(self, topic: str, raw: bytes):
        k, value = super().decode(topic, raw)
        if self.lagged_bounds and topic == BOUNDS_INPUT:
            return k + 1, value                           # τ_max(f) of step k enters step k + 1
        return k, value

    def _on_input(self, topic: str, msg) -> None:
        if self.lagged_bounds and topic == BOUNDS_INPUT and self.next_step >= self.run_steps:
            return                                        # the last step's bounds enter no step
        super()._on_input(topic, msg)

    def ready_info(self) -> dict:
        info = super().ready_info()
        if messages.TASK_ERRORS in self.outputs:
            info.update(task=self.stage.task_names, body=self.bodies)
        return info

    def problem_of(self, k: int, inputs: dict):
        """(LQP, its nominal solution) of step k, built and solved once."""
        if self.problem is None or self.problem[0] != k:
            js = inputs[messages.JOINT_STATES]
            previous = inputs.get(BOUNDS_INPUT) if self.lagged_bounds else None
            problem = self.stage.build(k, js.position, js.velocity, inputs[messages.BASE_STATE].array,
                                       inputs[messages.EXTERNAL_WRENCH].array,
                                       None if previous is None else previous.array)
            self.problem = (k, problem, self.stage.nominal(problem))
        return self.problem[1:]

    def on_partial(self, k: int, inputs: dict) -> None:
        """The state of step k is complete, τ_max(f) is not: build and pre-solve now."""
        if self.bounded and BOUNDS_INPUT not in inputs and all(t in inputs for t in STATE_INPUTS):
            try:
                self.problem_of(k, inputs)
            except ValueError as exc:       # on_step builds again and reports it
                self.get_logger().debug(f"step {k}: building the LQP failed ({exc})")

    def on_step(self, k: int, inputs: dict) -> dict:
        problem, out = self.problem_of(k, inputs)
        if self.bounded:
            out = self.stage.bounded(problem, inputs[BOUNDS_INPUT].array)
        t = k * self.dt
        msgs = {self.outputs[0]: messages.cdr_joint_state(t, effort=out.tau)}
        if messages.TASK_ERRORS in self.outputs:
            msgs[messages.TASK_ERRORS] = messages.cdr_array(messages.TASK_ERRORS, t, k, out.task_errors)
        return msgs
