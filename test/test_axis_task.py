"""The partial frame task (core/control/axis_task.py): its error and Jacobian against
finite differences of the model's forward kinematics, its rows against the selected rows of
the full position task, and the Fuller elbow-height task in the loop."""
import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.core.control import FrameAxesTask, FramePositionTask, KinematicState, LQPController
from fatigue_dhm_ros.core.control.axis_task import axis_indices
from fatigue_dhm_ros.core.model.human import build_human


@pytest.fixture(scope="module")
def human():
    return build_human()


def state_at(human, q, v):
    st = KinematicState(human.model, human.model.createData())
    st.update(q, v)
    return st


def arm_state(human, seed):
    rng = np.random.default_rng(seed)
    q = human.standing_configuration({"arm_flex_r": 1.0, "arm_add_r": -0.8, "elbow_flex_r": 1.5,
                                      "sc_elevation_r": 0.2})
    v = np.zeros(human.model.nv)
    v[human.coord_v_idx] = rng.normal(0.0, 0.3, 36)
    v[:6] = rng.normal(0.0, 0.05, 6)
    return q, v


@pytest.mark.parametrize("axes, relative", [((2,), None), ((0, 2), None), ((1,), None), ((2,), "thorax")])
def test_error_and_jacobian_against_finite_differences(human, axes, relative):
    """e(q ⊕ h·dq) − e(q ⊖ h·dq) ≈ 2h · J dq (central differences on the configuration
    manifold, pinocchio.integrate), for random directions dq that move base and joints;
    with ``relative`` the target moves with that frame."""
    m = human.model
    fid = m.getFrameId("forearm_r")
    q, v = arm_state(human, 3)
    st = state_at(human, q, v)
    target = st.placement(fid).translation + np.array([0.05, -0.03, 0.02])
    rel = origin = None
    if relative:
        rel = m.getFrameId(relative)
        origin = st.placement(rel).translation + np.array([0.01, 0.02, -0.04])    # where it was at build time
    task = FrameAxesTask("elbow_r", fid, target, weight=10.0, kp=100.0, axes=axes, relative_frame_id=rel,
                         relative_origin=origin)
    err = task.compute_error(st)
    # the error: current − target on the selected axes, 0 elsewhere (the target moved with
    # the relative frame by its displacement since build time)
    full = st.placement(fid).translation - target
    if relative:
        full = full - (st.placement(rel).translation - origin)
    want = np.zeros(3)
    want[list(axes)] = full[list(axes)]
    np.testing.assert_array_equal(err, want)
    J = task.jacobian(st)
    assert J.shape == (len(axes), m.nv)
    rng = np.random.default_rng(4)
    h = 1e-6
    for _ in range(5):
        dq = rng.normal(0.0, 1.0, m.nv)
        ep = task.compute_error(state_at(human, pin.integrate(m, q, h * dq), v))
        em = task.compute_error(state_at(human, pin.integrate(m, q, -h * dq), v))
        fd = (ep - em)[list(axes)] / (2 * h)
        np.testing.assert_allclose(J @ dq, fd, rtol=1e-6, atol=1e-7)


def test_rows_are_the_selected_rows_of_the_full_position_task(human):
    """A second implementation: the full 3-row task's rows (tested against pinocchio in
    test_tasks.py) restricted to the axes, moving reference with feed-forward."""
    m = human.model
    fid = m.getFrameId("forearm_r")
    st = state_at(human, *arm_state(human, 5))
    n = m.nv + 24
    p, vr, a = np.array([0.1, -0.3, 1.4]), np.array([0.2, 0.0, -0.1]), np.array([0.0, 0.4, 0.7])
    full = FramePositionTask("elbow_r", fid, np.zeros(3), 10.0, 100.0, 20.0)
    part = FrameAxesTask("elbow_r", fid, np.zeros(3), 10.0, 100.0, 20.0, axes=(2,))
    R, rho = np.zeros((6, n)), np.zeros(6)
    full.set_reference(p, vr, a)
    part.set_reference(p, vr, a)
    assert full.write_rows(st, full.compute_error(st), R, rho) == 3
    R1, rho1 = np.zeros((6, n)), np.zeros(6)
    assert part.write_rows(st, part.compute_error(st), R1, rho1) == 1
    np.testing.assert_array_equal(R1[0], R[2])
    assert rho1[0] == pytest.approx(rho[2], rel=1e-14, abs=1e-12)
    assert not R1[1:].any() and not rho1[1:].any()


def test_axis_names():
    assert axis_indices(["z"]) == (2,) and axis_indices(["z", "x"]) == (0, 2)
    for bad in ([], ["z", "z"], ["up"]):
        with pytest.raises(ValueError, match="axes must be"):
            axis_indices(bad)


def test_the_controller_holds_a_height_and_leaves_the_other_axes_free(human):
    """A height-only task on the elbow 5 cm above where it starts, nothing else asked of the
    arm but the posture: the LQP accelerates the elbow upwards (kp e = 100 · 0.05 = 5 m/s²
    at rest, minus what the posture and torque costs take) and the horizontal acceleration
    of the elbow stays small compared with it."""
    q0 = human.standing_configuration({"arm_flex_r": 1.2, "elbow_flex_r": 1.0})
    flat = {"controller.frame_tasks": ["elbow_r"], "controller.tasks.elbow_r.frame": "forearm_r",
            "controller.tasks.elbow_r.axes": ["z"], "controller.tasks.elbow_r.weight": 10.0}
    ctl = LQPController.from_params(flat, human, q0)
    task = ctl.frame_tasks[0]
    assert isinstance(task, FrameAxesTask)
    fid = human.model.getFrameId("forearm_r")
    ctl.state.update(q0, np.zeros(human.model.nv))
    start = ctl.state.placement(fid).translation.copy()
    task.set_reference(start + np.array([0.3, 0.3, 0.05]))     # x, y of the reference: ignored
    pb = ctl.build(q0, np.zeros(human.model.nv), 0.0)
    np.testing.assert_allclose(pb.task_errors[0], [0.0, 0.0, -0.05], atol=1e-12)
    big = np.full(36, 1e4)
    out = ctl.solve(pb, big, big)
    acc = ctl.state.frame_jacobian(fid)[:3] @ out.qdd + ctl.state.frame_drift(fid)[:3]
    assert 2.0 < acc[2] <= 5.0 + 1e-6
    assert np.hypot(acc[0], acc[1]) < 0.5 * acc[2]
