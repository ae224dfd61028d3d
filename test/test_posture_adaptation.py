"""core/control/posture_adaptation.py: the posture reference drifts down the fatigue-weighted
static effort within the null space of the feet and the tasks, not at all when fresh; the
dummy's lagged bounds give the loop's reference bit for bit; bad keys fail naming them."""
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.control import ControllerConfig
from fatigue_dhm_ros.core.control.posture_adaptation import PostureAdaptation
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.runtime.stages import StepController

ROOT = Path(__file__).resolve().parents[1]
ADAPTIVE = ROOT / "config" / "reference_adaptive.yaml"
FULLER = ROOT / "config" / "fuller_reaching.yaml"
ROT = names.COORDINATES.index("arm_rot_r")


def pushed(steps=200):
    """The adaptive reference loop after ``steps`` steps (the 15 N push on from 1 s)."""
    loop = Loop(Scenario.from_file(ADAPTIVE))
    for _ in range(steps):
        data = loop.step()
    return loop, data


def test_fresh_operator_keeps_the_posture_exactly():
    """τ_max(f) = Γ_max (no fatigue): the weights are 0 and the reference is r0 bit for bit."""
    loop, data = pushed(150)
    adaptation = loop.controller.adaptation
    adaptation.reference[:] = adaptation.reference0
    external = [(b, w) for b, w in zip(loop.external_bodies, data.external_wrench)]
    for k in range(10, 40):
        ref = adaptation.advance(k, loop.controller.controller.state, external, data.max_torque,
                                 lambda: data.max_torque)
    np.testing.assert_array_equal(ref, adaptation.reference0)


def test_the_drift_sheds_the_fatigued_torque_and_keeps_hand_com_and_feet():
    """arm_rot_r at a quarter of its capacity: the target step, applied to the body's
    configuration, lowers that coordinate's static torque (computeStaticTorque at the moved
    configuration, not the linear model) and moves the hand, the CoM and the soles by
    second-order amounts only (< 1 % of the step's size in metres per radian)."""
    loop, data = pushed(200)
    step = loop.controller
    adaptation, ctrl = step.adaptation, step.controller
    st = ctrl.state
    fatigued = data.max_torque.copy()
    fatigued[ROT] *= 0.25
    external = [(b, w) for b, w in zip(loop.external_bodies, data.external_wrench)]
    q = st.q.copy()
    fext = adaptation._external_forces(st, external)
    tau0 = pin.computeStaticTorque(ctrl.model, adaptation.data, q, fext)[ctrl.v_idx].copy()
    hand = st.placement(ctrl.frame_tasks[0].frame_id).translation.copy()
    com = st.com.copy()
    target = adaptation._target(st, external, fatigued, data.max_torque)
    delta = target - adaptation.reference
    assert np.abs(delta).max() > 1e-3                       # it moves (rad)
    # the same move of the body: the null-space step in the velocity space whose coordinate
    # part is delta (least squares over the basis: the coordinates determine it)
    Z = adaptation._null_space(st)
    z = np.linalg.lstsq(Z[ctrl.v_idx], delta, rcond=None)[0]
    dv = Z @ z
    eps = 0.1                                                # a tenth of the step: the linear regime
    q1 = pin.integrate(ctrl.model, q, eps * dv)
    tau1 = pin.computeStaticTorque(ctrl.model, adaptation.data, q1, fext)[ctrl.v_idx]
    assert abs(tau1[ROT]) < abs(tau0[ROT])
    data1 = ctrl.model.createData()
    pin.framesForwardKinematics(ctrl.model, data1, q1)
    size = eps * np.linalg.norm(dv)
    assert np.linalg.norm(data1.oMf[ctrl.frame_tasks[0].frame_id].translation - hand) < 0.01 * size
    assert np.linalg.norm(pin.centerOfMass(ctrl.model, data1, q1) - com) < 0.01 * size
    for sole in ctrl.soles.sole_ids:
        assert np.linalg.norm(data1.oMf[sole].translation - st.placement(sole).translation) < 0.01 * size


def test_reference_relaxes_with_the_time_constant():
    """A constant target: after T the reference has covered 1 − 1/e of the way (exact
    first-order steps of dt)."""
    loop, _ = pushed(1)
    adaptation = loop.controller.adaptation
    T, dt = adaptation.config.time_constant, loop.scenario.dt
    adaptation.target = adaptation.reference0 + 0.1
    adaptation.every = 10 ** 9                          # keep the target
    for k in range(1, round(T / dt) + 1):
        adaptation.advance(k, None, [], None, None)
    np.testing.assert_allclose(adaptation.reference - adaptation.reference0, 0.1 * (1 - np.exp(-1.0)), rtol=1e-9)


def test_dummy_with_lagged_bounds_gives_the_loops_reference_and_torques():
    """The dummy node's step controller (no bounded solves) given τ_max(f) of step k − 1
    with the state of step k: the loop's τ_des and posture reference, bit for bit, with
    the reference moving (the imposed curve lowers the shoulder's capacity from the start)."""
    scenario = Scenario.from_file(ADAPTIVE)
    loop = Loop(scenario)
    dummy = StepController(scenario, loop.external_bodies, bounded=False)
    previous = None
    for k in range(300):
        s = loop.physics.state()
        mine = dummy.nominal(dummy.build(k, s["q"], s["qd"], s["base"], s["external_wrench"], previous))
        data = loop.step()
        np.testing.assert_array_equal(mine.tau, data.tau_des)
        np.testing.assert_array_equal(dummy.controller.posture_task.reference,
                                      loop.controller.controller.posture_task.reference)
        previous = data.fatigued_max_torque
    moved = loop.controller.adaptation.reference - loop.controller.adaptation.reference0
    assert np.abs(moved).max() > 1e-6


@pytest.mark.parametrize("key, value, text", [
    ("controller.adaptation.model", "fatigue", "controller.adaptation.model"),
    ("controller.adaptation.time_constant", 0.0, "controller.adaptation.time_constant"),
    ("controller.adaptation.speed", 1.0, "unknown parameter 'controller.adaptation.speed'"),
    ("controller.adaptation.capacity_angle", "sometimes", "controller.adaptation.capacity_angle"),
    ("controller.adaptation.support_margin", -0.01, "controller.adaptation.support_margin"),
])
def test_bad_keys_fail_naming_them(key, value, text):
    with pytest.raises(ParameterError, match=text):
        ControllerConfig.from_params({key: value})


def test_unknown_null_space_task_is_named():
    scenario = Scenario.from_file(ADAPTIVE)
    loop = Loop(scenario)
    cfg = ControllerConfig.from_params({**scenario.params, "controller.adaptation.tasks": ["elbow_r"]})
    with pytest.raises(ParameterError, match=r"controller.adaptation.tasks.*elbow_r"):
        PostureAdaptation(loop.controller.controller, cfg.adaptation, scenario.dt)


def test_effort_gradient_matches_a_finite_difference_of_torques_and_strength_curves():
    """2 Jᵀ(c ρ) of ``linearise`` is the gradient of Φ_f = Σ c_i (τ_i / Γ_max,i)² over the
    null-space basis: checked against central differences of Φ_f along each basis vector,
    τ from Pinocchio's computeStaticTorque and Γ_max from the strength model at the moved
    configurations (c held, as the fatigue state is). Holding Γ_max at the state's value
    (the model's first form) misses the strength curves' slope and fails the same check."""
    scenario = Scenario.from_file(FULLER)
    loop = Loop(scenario)
    for _ in range(120):
        data = loop.step()
    step = loop.controller
    adaptation, ctrl, strength = step.adaptation, step.controller, step.strength
    st = ctrl.state
    q36, qd36 = data.q, data.qd
    gamma = strength.max_torque(q36, qd36)
    fatigued = gamma * np.linspace(0.5, 0.9, 36)[:, None]       # every unit partly fatigued
    external = [(b, w) for b, w in zip(loop.external_bodies, data.external_wrench)]
    slope = strength.angle_slope(q36, qd36)
    rho, c, J, SZ, Z = adaptation.linearise(st, external, fatigued, gamma, slope)
    side = (rho < 0).astype(int)
    rows = np.arange(36)
    fext = adaptation._external_forces(st, external)
    q = st.q.copy()

    def effort(v):
        qv = pin.integrate(ctrl.model, q, v)
        tau = pin.computeStaticTorque(ctrl.model, ctrl.model.createData(), qv, fext)[ctrl.v_idx]
        g = strength.max_torque(q36 + v[ctrl.v_idx], qd36)[rows, side]
        return float(np.sum(c * (tau / g) ** 2))

    h = 1e-5
    fd = np.array([(effort(h * Z[:, k]) - effort(-h * Z[:, k])) / (2 * h) for k in range(Z.shape[1])])
    gradient = 2 * J.T @ (c * rho)
    np.testing.assert_allclose(gradient, fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max())
    held = adaptation.linearise(st, external, fatigued, gamma, None)
    wrong = 2 * held[2].T @ (c * held[0])
    assert np.abs(wrong - fd).max() > 0.05 * np.abs(fd).max()


def test_angle_slope_is_the_strength_curves_own_derivative():
    """StrengthModel.angle_slope against a one-coordinate difference of max_torque (the
    all-angles-at-once difference it uses is valid because each analytic row depends on its
    own angle only)."""
    scenario = Scenario.from_file(FULLER)
    strength = StepController(scenario, []).strength
    q = np.zeros(36)
    q[names.COORDINATES.index("arm_flex_r")] = 0.66
    q[names.COORDINATES.index("arm_add_r")] = -0.99
    q[names.COORDINATES.index("elbow_flex_r")] = 1.8
    qd = np.zeros(36)
    slope = strength.angle_slope(q, qd)
    for coord in ("arm_flex_r", "arm_add_r", "elbow_flex_r", "lumbar_extension"):
        i = names.COORDINATES.index(coord)
        e = np.zeros(36)
        e[i] = 1e-4
        one = (strength.max_torque(q + e, qd)[i] - strength.max_torque(q - e, qd)[i]) / 2e-4
        np.testing.assert_allclose(slope[i], one, rtol=1e-5, atol=1e-6)
    assert np.abs(slope[names.COORDINATES.index("arm_flex_r")]).max() > 1.0    # N·m/rad: a real slope


def test_a_free_com_target_stops_the_margin_inside_the_support_polygon():
    """Hand calculation: sole corners on the rectangle |x| ≤ 0.10, |y| ≤ 0.05 m and a margin
    of 0.03 m leave |x| ≤ 0.07, |y| ≤ 0.02; a goal 0.2 m ahead stops at x = 0.07 on its line,
    one inside stays, and a start outside the shrunk polygon does not move."""
    scenario = Scenario.from_file(FULLER, {"controller.adaptation.tasks": ["hand_r", "elbow_r"]})
    loop = Loop(scenario)
    adaptation = loop.controller.adaptation
    assert adaptation.com_task is loop.controller.controller.com_task
    corners = iter([(0.10, 0.05), (0.10, -0.05), (-0.10, 0.05), (-0.10, -0.05)] * 2)
    placements = {c: pin.SE3(np.eye(3), np.array([*next(corners), 0.0])) for c in adaptation.corner_ids}

    class State:
        def placement(self, fid):
            return placements[fid]

    start = np.array([0.0, 0.0, 0.9])
    np.testing.assert_allclose(adaptation.within_support(State(), start, np.array([0.2, 0.01, 0.8])),
                               [0.07, 0.0035, 0.865], atol=1e-12)
    np.testing.assert_allclose(adaptation.within_support(State(), start, np.array([0.01, 0.01, 0.9])),
                               [0.01, 0.01, 0.9], atol=1e-12)
    outside = np.array([0.0, 0.03, 0.9])
    np.testing.assert_array_equal(adaptation.within_support(State(), outside, np.array([0.0, 0.0, 0.9])), outside)
