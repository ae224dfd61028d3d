"""Tasks compute their own cost rows (core/control/tasks.py), checked against pinocchio's
frame velocity and acceleration directly; the moving reference of a frame task (#11); a
task class registered by name is what ``controller.tasks.<name>.type`` builds."""
import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.control import FrameAxesTask, FramePositionTask, KinematicState, LQPController
from fatigue_dhm_ros.core.control.tasks import TASK_TYPES, register_task
from fatigue_dhm_ros.core.model.human import build_human


@pytest.fixture(scope="module")
def human():
    return build_human()


def moving_state(human, seed=1):
    rng = np.random.default_rng(seed)
    q = human.standing_configuration({"elbow_flex_r": 1.4, "arm_flex_r": 0.3})
    v = np.zeros(human.model.nv)
    v[human.coord_v_idx] = rng.normal(0.0, 0.3, 36)
    v[:6] = rng.normal(0.0, 0.05, 6)
    st = KinematicState(human.model, human.model.createData())
    st.update(q, v)
    return st


def rows(task, st, n):
    R, rho = np.zeros((6, n)), np.zeros(6)
    d = task.write_rows(st, task.compute_error(st), R, rho)
    return R[:d], rho[:d]


def test_frame_task_rows_follow_the_pd_law_with_feed_forward(human):
    st = moving_state(human)
    m, d = human.model, st.data
    fid = m.getFrameId("grip_r")
    n = m.nv + 24
    task = FramePositionTask("hand_r", fid, np.zeros(3), weight=4.0, kp=100.0, kd=20.0)
    p_ref, v_ref, a_ref = np.array([0.3, -0.2, 1.1]), np.array([0.1, 0.0, -0.2]), np.array([0.0, 0.5, 1.0])
    task.set_reference(p_ref, v_ref, a_ref)
    R, rho = rows(task, st, n)
    # independent: pinocchio's frame velocity and classical acceleration at q̈ = 0
    vel = pin.getFrameVelocity(m, d, fid, pin.LOCAL_WORLD_ALIGNED).linear
    drift = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL_WORLD_ALIGNED).linear
    pos = d.oMf[fid].translation
    want_b = a_ref - 100.0 * (pos - p_ref) - 20.0 * (vel - v_ref) - drift
    J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
    np.testing.assert_allclose(R[:, :m.nv], 2.0 * J, atol=1e-12)
    assert not R[:, m.nv:].any()                          # no corner-force columns
    np.testing.assert_allclose(rho, -2.0 * want_b, rtol=1e-12, atol=1e-10)


def test_a_fixed_reference_is_the_feed_forward_free_law(human):
    """set_reference(p) gives the bits of a task built with target p; zero feed-forward the
    same numbers."""
    st = moving_state(human, 2)
    fid = human.model.getFrameId("grip_r")
    n = human.model.nv + 24
    p = np.array([0.25, -0.15, 1.05])
    built = FramePositionTask("hand_r", fid, p, 10.0, 100.0)
    moved = FramePositionTask("hand_r", fid, np.zeros(3), 10.0, 100.0)
    moved.set_reference(p)
    for a, b in zip(rows(built, st, n), rows(moved, st, n)):
        np.testing.assert_array_equal(a, b)
    moved.set_reference(p, np.zeros(3), np.zeros(3))
    for a, b in zip(rows(built, st, n), rows(moved, st, n)):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-12)


def test_bad_references_are_rejected_by_name(human):
    task = FramePositionTask("hand_r", 1, np.zeros(3), 10.0, 100.0)
    with pytest.raises(ValueError, match="hand_r.*reference velocity"):
        task.set_reference(np.zeros(3), [0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="hand_r.*reference position"):
        task.set_reference([0.0, 1.0])
    with pytest.raises(ValueError, match="rotation matrix"):
        task.set_reference(np.zeros(3), rotation=2.0 * np.eye(3))


def test_the_rotation_check_decides_as_numpy_allclose():
    """tasks._is_rotation (the every-step check of a reference orientation) against the
    test it replaces, np.allclose(R Rᵀ, I, atol=1e-9), on rotations, rotations perturbed
    around both tolerances (1e-9 off the diagonal, 1e-5 + 1e-9 on it), scaled matrices,
    reflections, NaN and other shapes."""
    from fatigue_dhm_ros.core.control.tasks import _is_rotation

    rng = np.random.default_rng(3)
    cases = [np.eye(3), -np.eye(3), 2.0 * np.eye(3), np.full((3, 3), np.nan), np.eye(4), np.eye(3)[:2]]
    for _ in range(300):
        R = pin.exp3(rng.normal(0.0, 2.0, 3))
        cases.append(R)
        for size in (1e-10, 4e-10, 1e-9, 3e-9, 2e-6, 5e-6, 1e-5, 3e-5):
            cases.append(R + rng.normal(0.0, size, (3, 3)))
            cases.append(R * (1.0 + rng.uniform(-size, size)))
    decided = {True: 0, False: 0}
    for R in cases:
        expected = R.shape == (3, 3) and bool(np.allclose(R @ R.T, np.eye(3), atol=1e-9))
        assert _is_rotation(R) == expected, R
        decided[expected] += 1
    assert min(decided.values()) > 300          # both answers are exercised


def test_the_controller_follows_a_reference_set_between_builds(human):
    """A reference at the hand's current position and velocity with a feed-forward
    acceleration: the solution accelerates the hand by that amount (other tasks cost
    little against it), without any change to the controller."""
    q = human.standing_configuration({"elbow_flex_r": 1.5707963267948966})
    v = np.zeros(human.model.nv)
    c = LQPController.from_params({}, human, q)
    task = c.frame_tasks[0]
    limits = human.effort_limit

    def hand_acceleration(out, problem):
        st = problem.state
        return st.frame_jacobian(task.frame_id)[:3] @ out.qdd + st.frame_drift(task.frame_id)[:3]

    problem = c.build(q, v, 0.0)
    still = hand_acceleration(c.solve(problem, limits, limits), problem)
    a_ref = np.array([0.0, 0.0, 0.5])
    task.set_reference(problem.state.placement(task.frame_id).translation.copy(), np.zeros(3), a_ref)
    problem = c.build(q, v, 0.0)
    moved = hand_acceleration(c.solve(problem, limits, limits), problem)
    print(f"hand acceleration: fixed reference {still}, feed-forward {a_ref} -> {moved}")
    assert np.linalg.norm(still) < 0.01
    np.testing.assert_allclose(moved, a_ref, atol=0.05)


def test_a_registered_task_class_is_built_by_its_type_name(human):
    """One class and its name: ``type: frame_half`` builds it (here a frame task at half the
    configured weight); the built-in types are the defaults; a bad type fails naming the key."""
    @register_task("frame_half")
    class HalfWeight(FramePositionTask):
        @classmethod
        def from_config(cls, name, tc, model, data):
            task = super().from_config(name, tc, model, data)
            task.weight *= 0.5
            return task
    try:
        c = LQPController.from_params({"controller.tasks.hand_r.type": "frame_half",
                                       "controller.tasks.hand_r.weight": 8.0}, human)
        assert type(c.frame_tasks[0]) is HalfWeight and c.frame_tasks[0].weight == 4.0
        st = KinematicState(human.model, c.data)
        st.update(human.standing_configuration({}), np.zeros(human.model.nv))
        np.testing.assert_array_equal(c.frame_tasks[0].jacobian(st), st.frame_jacobian(c.frame_tasks[0].frame_id)[:3])
    finally:
        del TASK_TYPES["frame_half"]
    c = LQPController.from_params({"controller.frame_tasks": ["hand_r", "elbow_r"],
                                   "controller.tasks.elbow_r.frame": "forearm_r",
                                   "controller.tasks.elbow_r.axes": ["z"]}, human)
    assert [type(t) for t in c.frame_tasks] == [FramePositionTask, FrameAxesTask]
    with pytest.raises(ParameterError, match="controller.tasks.hand_r.type"):
        LQPController.from_params({"controller.tasks.hand_r.type": "frame_half"}, human)
    with pytest.raises(ParameterError, match="controller.tasks.hand_r.type"):
        LQPController.from_params({"controller.tasks.hand_r.type": "frame", "controller.tasks.hand_r.axes": ["z"]},
                                  human)
