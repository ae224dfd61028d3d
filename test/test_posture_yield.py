"""controller.tasks.posture.yield_time: the constrained posture reference yields while a bound binds."""
import numpy as np
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.control import ControllerConfig, LQPController
from fatigue_dhm_ros.core.control.posture_yield import PostureYield
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.human import build_human

I_ADD = names.COORDINATES.index("arm_add_r")


@pytest.fixture(scope="module")
def human():
    return build_human()


def test_reference_follows_the_posture_only_after_a_binding_solve(human):
    q0 = human.standing_configuration({"elbow_flex_r": np.pi / 2})
    q = q0.copy()
    q[human.coord_q_idx[I_ADD]] -= 0.2                # the arm abducted 11° from the reference
    v = np.zeros(human.nv)
    ctrl = LQPController.from_params({}, human, q0)
    py = PostureYield(ctrl, dt=0.01, yield_time=0.5)
    free = np.array(human.effort_limit, float)
    tight = free.copy()
    tight[I_ADD] = 1e-3                                # the adduction bound binds

    out = py.solve(ctrl.build(q, v, 0.0), free, free)  # nothing binds: the plain solve, reference kept
    np.testing.assert_array_equal(out.tau, ctrl.solve(ctrl.build(q, v, 0.0), free, free).tau)
    assert not py.binding and not (py.reference - py.reference0).any()

    py.solve(ctrl.build(q, v, 0.0), tight, tight)      # binds: the next solve moves the reference
    assert py.binding
    out = py.solve(ctrl.build(q, v, 0.0), tight, tight)
    r1 = py.reference0 + 0.01 / 0.5 * (q[human.coord_q_idx] - py.reference0)
    np.testing.assert_allclose(py.reference, r1, rtol=0, atol=1e-15)

    # a second implementation: a controller whose posture task has r1 as its reference
    other = LQPController.from_params({}, human, q0)
    other.posture_task.reference[:] = r1
    ref = other.solve(other.build(q, v, 0.0), tight, tight)
    np.testing.assert_allclose(out.tau, ref.tau, rtol=0, atol=1e-7)
    assert abs(out.tau[I_ADD]) <= 1e-3 + 1e-9


def test_yield_time_parameter(human):
    assert ControllerConfig.from_params({}).posture_yield_time == 0.0
    assert ControllerConfig.from_params({"controller.tasks.posture.yield_time": 1.0}).posture_yield_time == 1.0
    with pytest.raises(ParameterError, match="controller.tasks.posture.yield_time"):
        ControllerConfig.from_params({"controller.tasks.posture.yield_time": -1.0})
    with pytest.raises(ValueError):
        PostureYield(LQPController.from_params({}, human), 0.01, 0.0)
