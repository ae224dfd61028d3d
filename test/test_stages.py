"""core/runtime/stages.py: one problem per state, solved with the nominal and the fatigued bounds by
one StepController as the loop and the constrained node do; the same bits as separate
problems and as two controllers."""
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.runtime.stages import StepController

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"
ARM_ADD_R = names.COORDINATES.index("arm_add_r")


def pushed_state(steps=150):
    """State arrays of the reference scenario after ``steps`` loop steps (push on)."""
    loop = Loop(Scenario.from_file(CONFIG))
    for _ in range(steps):
        loop.step()
    s = loop.physics.state()
    return loop.physics.step_index, s, loop.physics.external_bodies


@pytest.mark.parametrize("cap", [None, 2.0])
def test_problem_solved_after_the_nominal_solve_equals_a_fresh_solve(cap):
    """With bounds that do not bind (cap None) the constrained stage returns the nominal
    optimum the dummy stage left in the problem; with the shoulder capped at 2 N·m below
    its demand it re-solves. Either way τ equals that of a stage that built and solved a
    problem of its own, bit for bit."""
    k, s, bodies = pushed_state()
    scenario = Scenario.from_file(CONFIG)
    bounds = np.tile(np.asarray(scenario.human.effort_limit)[:, None], (1, 2)) * 0.9
    if cap is not None:
        bounds[ARM_ADD_R, 0] = cap
    args = (k, s["q"], s["qd"], s["base"], s["external_wrench"])
    alone = StepController(scenario, bodies)
    plain = alone.bounded(alone.build(*args), bounds)
    step = StepController(scenario, bodies)
    problem = step.build(*args)
    nominal = step.nominal(problem)
    shared = step.bounded(problem, bounds)
    np.testing.assert_array_equal(shared.tau, plain.tau)
    np.testing.assert_array_equal(shared.qdd, plain.qdd)
    assert problem.time == k * scenario.dt
    if cap is None:
        assert "reused" in shared.status
        np.testing.assert_array_equal(shared.tau, nominal.tau)
    else:
        assert "reused" not in shared.status
        assert abs(shared.tau[ARM_ADD_R] - cap) < 1e-6     # the cap binds


def test_node_roles_repeat_the_loop_bit_for_bit():
    """The graph's two controller roles as the nodes run them, fed the loop's states: the
    dummy's StepController (no bounded back ends) gives the loop's τ_des, the constrained
    node's (one build, the nominal and the bounded solve) the loop's command, bit for bit,
    with the shoulder's bound binding from step 120 on (re-solves, not only reuses)."""
    scenario = Scenario.from_file(CONFIG)
    loop = Loop(scenario)
    bodies = loop.external_bodies
    dummy, constrained = StepController(scenario, bodies, bounded=False), StepController(scenario, bodies)
    assert dummy.bounded_back_ends is None
    resolved = 0
    for k in range(200):
        s = loop.physics.state()
        args = (k, s["q"], s["qd"], s["base"], s["external_wrench"])
        problem = loop.controller.build(*args)
        desired = loop.controller.nominal(problem)
        _, fatigued = loop.fatigue(desired.tau, loop.strength(s["q"], s["qd"]))
        if k >= 120:
            fatigued = fatigued.copy()
            fatigued[ARM_ADD_R, 0] = min(fatigued[ARM_ADD_R, 0], 2.0)
        command = loop.controller.bounded(problem, fatigued)
        loop.physics.apply(command.tau)
        np.testing.assert_array_equal(dummy.nominal(dummy.build(*args)).tau, desired.tau)
        mine = constrained.build(*args)
        constrained.nominal(mine)
        out = constrained.bounded(mine, fatigued)
        np.testing.assert_array_equal(out.tau, command.tau)
        resolved += "reused" not in out.status
    assert resolved >= 40
