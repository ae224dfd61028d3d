"""core/stages.py: ControllerStage.prepare (the constrained node's nominal pre-solve while
τ_max(f) is on its way) changes nothing but when the work is done."""
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core import names as N
from fatigue_dhm_ros.core.loop import Loop
from fatigue_dhm_ros.core.scenario import Scenario
from fatigue_dhm_ros.core.stages import ControllerStage

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"
ARM_ADD_R = N.COORDINATES.index("arm_add_r")


def pushed_state(steps=150):
    """State arrays of the reference scenario after ``steps`` loop steps (push on)."""
    loop = Loop(Scenario.from_file(CONFIG))
    for _ in range(steps):
        loop.step()
    s = loop.physics.state()
    return loop.physics.step_index, s, loop.physics.external_bodies


@pytest.mark.parametrize("cap", [None, 2.0])
def test_prepared_solve_equals_plain_solve(cap):
    """With bounds that do not bind (cap None) the prepared stage returns the nominal
    optimum; with the shoulder capped at 2 N·m below its demand it re-solves. Either way
    τ equals that of a stage that solved from scratch, bit for bit."""
    k, s, bodies = pushed_state()
    bounds = np.tile(np.asarray(Scenario.from_file(CONFIG).human.effort_limit)[:, None], (1, 2)) * 0.9
    if cap is not None:
        bounds[ARM_ADD_R, 0] = cap
    args = (k, s["q"], s["qd"], s["base"], s["external_wrench"])
    plain = ControllerStage(Scenario.from_file(CONFIG), bodies).solve(*args, bounds)
    prepared_stage = ControllerStage(Scenario.from_file(CONFIG), bodies)
    prepared_stage.prepare(*args)
    prepared = prepared_stage.solve(*args, bounds)
    np.testing.assert_array_equal(prepared.tau, plain.tau)
    np.testing.assert_array_equal(prepared.qdd, plain.qdd)
    if cap is None:
        assert "reused" in prepared.status
    else:
        assert "reused" not in prepared.status
        assert prepared.tau[ARM_ADD_R] <= cap + 1e-6
        assert abs(prepared.tau[ARM_ADD_R] - cap) < 1e-6     # the cap binds


def test_prepare_for_another_state_is_not_used():
    """A pre-solve of a different state (a stale step) cannot leak into the solve."""
    k, s, bodies = pushed_state()
    args = (k, s["q"], s["qd"], s["base"], s["external_wrench"])
    stage = ControllerStage(Scenario.from_file(CONFIG), bodies)
    other = s["q"].copy()
    other[ARM_ADD_R] += 0.05
    stage.prepare(k, other, s["qd"], s["base"], s["external_wrench"])
    got = stage.solve(*args)
    want = ControllerStage(Scenario.from_file(CONFIG), bodies).solve(*args)
    np.testing.assert_array_equal(got.tau, want.tau)
