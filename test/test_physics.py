"""Physics: conservation laws, contact behaviour, perturbation schedule, parameters."""
import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.control import LQPController
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.human import build_human
from fatigue_dhm_ros.core.simulation.perturbation import Perturbation, PerturbationSchedule
from fatigue_dhm_ros.core.simulation.physics import Physics, SimulationDivergedError

G = G0 = 9.81
HEAVY = np.array([c.startswith(("lumbar", "hip", "knee", "arm_flex", "elbow")) for c in names.COORDINATES])


@pytest.fixture(scope="module")
def human():
    return build_human()


def _floating(human, height=1.5):
    q = human.standing_configuration({"elbow_flex_r": 1.2, "knee_angle_l": 0.4})
    q[2] += height
    return q


def test_free_fall_com_accelerates_at_g(human):
    """No contact: whatever the joint torques do, the CoM falls with a = g (Newton)."""
    rng = np.random.default_rng(0)
    q0 = _floating(human)
    v0 = np.zeros(human.model.nv)
    v0[human.coord_v_idx] = rng.normal(0.0, 0.3, 36) * HEAVY
    v0[:3] = [0.3, -0.2, 0.5]
    p = Physics.from_params({"physics.substeps": 8}, human, q0, v0)
    c0, p0 = p.com(), p.momentum()[:3]
    pin.centerOfMass(p.model, p.data, p.q, p.v)
    vc0 = np.array(p.data.vcom[0])
    T = 0.3
    for k in range(int(round(T / 0.01))):
        p.step(rng.normal(0.0, 3.0, 36) * HEAVY)
    a = 2.0 * (p.com() - c0 - vc0 * T) / T ** 2
    assert np.all(p.corner_forces() == 0.0)
    np.testing.assert_allclose(a, [0.0, 0.0, -G], atol=0.01 * G)
    np.testing.assert_allclose((p.momentum()[:3] - p0) / T, [0.0, 0.0, -human.mass * G],
                               atol=0.01 * human.mass * G)


def test_zero_gravity_impulse_equals_momentum_change(human):
    """Free-floating body, no gravity, no contact: the change of linear momentum equals the
    applied impulse (scheduled push + input wrench). Semi-implicit Euler is first order:
    the error shrinks with the substep and is < 1 % at 16 substeps."""
    h = build_human()
    h.model.gravity = pin.Motion.Zero()
    q0 = _floating(h, height=2.0)
    flat = {"perturbations.names": ["push"], "perturbations.push.frame": "head",
            "perturbations.push.force": [0.0, -15.0, 0.0], "perturbations.push.start": 0.0,
            "perturbations.input_frames": ["head"]}
    extra = np.zeros(6)
    extra[0] = 30.0
    T = 0.2
    impulse = np.array([30.0 * T, -15.0 * T, 0.0])
    errors = {}
    for sub in (2, 16):
        p = Physics.from_params({**flat, "physics.substeps": sub}, h, q0)
        assert p.external_bodies == ("head",)
        m0 = p.momentum()
        p.set_input_wrench("head", extra)
        for _ in range(20):
            p.step(np.zeros(36))
        np.testing.assert_allclose(p.external_wrenches(), [[30, -15, 0, 0, 0, 0]])
        errors[sub] = np.linalg.norm(p.momentum()[:3] - m0[:3] - impulse)
    assert errors[16] < 0.01 * np.linalg.norm(impulse)
    assert errors[16] < errors[2] / 4.0        # first-order convergence (ratio 8 ideal)
    with pytest.raises(ValueError, match="grip_l"):
        p.set_input_wrench("grip_l", np.zeros(6))


def test_standing_on_corners_supports_weight_rigid_and_point(human):
    """Static torques from the controller: both contact models carry m·g, split left/right."""
    q0 = human.standing_configuration({})
    for model in ("point", "rigid6d"):
        p = Physics.from_params({"physics.contact_model": model}, human, q0)
        c = LQPController.from_params({}, human, q0)
        for _ in range(50):
            out = c.solve(c.build(p.q, p.v, p.t), human.effort_limit, human.effort_limit)
            p.step(out.tau)
        w = p.contact_wrenches()
        assert w[:, 2].sum() == pytest.approx(human.mass * G, rel=1e-3), model
        assert w[0, 2] == pytest.approx(w[1, 2], rel=0.05), model
        assert np.linalg.norm(p.q[:3] - q0[:3]) < 1e-3, model


def test_body_tips_over_the_toes_when_pushed(human):
    """A forward push at the head the controller does not know about: the point-contact
    feet pivot about the toes (heels lift, carry no force), the rigid model cannot."""
    q0 = human.standing_configuration({})
    flat = {"perturbations.names": ["shove"], "perturbations.shove.frame": "head",
            "perturbations.shove.force": [250.0, 0.0, 0.0], "perturbations.shove.start": 0.1,
            "perturbations.shove.hold": 0.25, "perturbations.shove.ramp": 0.0,
            "physics.min_pelvis_height_ratio": 0.3}
    p = Physics.from_params(flat, human, q0)
    c = LQPController.from_params({}, human, q0)
    heel = [i for i, (s, cn) in enumerate((s, cn) for s in names.SIDES for cn in names.FOOT_CORNERS)
            if cn.startswith("heel")]
    toe = [i for i in range(8) if i not in heel]
    lifted = False
    for _ in range(60):
        out = c.solve(c.build(p.q, p.v, p.t), human.effort_limit, human.effort_limit)   # unaware of the push
        try:
            p.step(out.tau)
        except SimulationDivergedError:
            break
        pin.framesForwardKinematics(p.model, p.data, p.q)
        z = np.array([p.data.oMf[p.model.getFrameId(names.corner_frame(s, cn))].translation[2]
                      for s in names.SIDES for cn in names.FOOT_CORNERS])
        if z[heel].min() > 0.01:
            lifted = True
            f = p.corner_forces()
            assert np.all(np.abs(f[heel, 2]) < 1e-6)
            assert f[toe, 2].sum() > 0.3 * human.mass * G
            assert np.all(np.abs(z[toe]) < 2e-3)       # toes stay on the floor
            break
    assert lifted, "the heels never lifted"


def test_point_contacts_are_unilateral_and_frictional(human):
    """Corner forces: normal ≥ 0, tangential inside the friction cone."""
    q0 = human.standing_configuration({"elbow_flex_r": 1.57})
    mu = 0.8
    flat = {"physics.friction": mu, "perturbations.names": ["push"],
            "perturbations.push.frame": "grip_r", "perturbations.push.force": [0.0, -15.0, 0.0]}
    p = Physics.from_params(flat, human, q0)
    c = LQPController.from_params(flat, human, q0)
    for _ in range(50):
        ext = list(zip(p.external_bodies, p.external_wrenches()))
        p.step(c.solve(c.build(p.q, p.v, p.t, ext), human.effort_limit, human.effort_limit).tau)
        f = p.corner_forces()
        assert np.all(f[:, 2] >= -1e-9)
        assert np.all(np.hypot(f[:, 0], f[:, 1]) <= mu * f[:, 2] + 1e-6)
    # contact wrenches are the sum of the corner forces
    np.testing.assert_allclose(p.contact_wrenches()[:, :3].sum(axis=0), f.sum(axis=0), rtol=0.05)


def test_diverged_raises_with_a_clear_message(human):
    q0 = _floating(human, height=0.0)
    v0 = np.zeros(human.model.nv)
    v0[human.coord_v_idx[names.COORDINATES.index("wrist_flex_r")]] = 1e4
    with pytest.raises(SimulationDivergedError, match="wrist_flex_r"):
        Physics.from_params({}, human, q0, v0)
    p = Physics.from_params({"physics.min_pelvis_height_ratio": 0.9}, human, _floating(human, 1.0))
    with pytest.raises(SimulationDivergedError, match="pelvis fell"):
        for _ in range(100):
            p.step(np.zeros(36))


def test_perturbation_profile_trapezoid():
    p = Perturbation("push", "grip_r", (0.0, -10.0, 0.0), (1.0, 0.0, 0.0),
                     start=1.0, ramp=0.5, hold=2.0, release=1.0)
    times = [0.0, 0.99, 1.25, 1.5, 3.0, 3.5, 4.0, 4.5, 10.0]
    expected = [0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 0.5, 0.0, 0.0]
    assert [p.profile(t) for t in times] == pytest.approx(expected)
    np.testing.assert_allclose(p.wrench(1.25), [0.0, -5.0, 0.0, 0.5, 0.0, 0.0])


def test_schedule_from_params_and_errors():
    flat = {"perturbations.names": ["a", "b"],
            "perturbations.a.frame": "grip_r", "perturbations.a.force": [1.0, 2.0, 3.0],
            "perturbations.b.frame": "grip_r", "perturbations.b.force": [1.0, 0.0, 0.0],
            "perturbations.b.start": 2.0}
    s = PerturbationSchedule.from_params(flat)
    assert s.bodies == ("grip_r", "grip_l")
    np.testing.assert_allclose(s.wrenches(0.5)[0], [1, 2, 3, 0, 0, 0])
    np.testing.assert_allclose(s.wrenches(2.5)[0], [2, 2, 3, 0, 0, 0])
    with pytest.raises(ParameterError, match="perturbations.a.forse"):
        PerturbationSchedule.from_params({**flat, "perturbations.a.forse": [0, 0, 0]})
    with pytest.raises(ParameterError, match="perturbations.a.force"):
        PerturbationSchedule.from_params({**flat, "perturbations.a.force": [0, 0]})
    with pytest.raises(ParameterError, match="perturbations.c.frame"):
        PerturbationSchedule.from_params({**flat, "perturbations.names": ["a", "c"]})


def test_physics_parameter_errors(human):
    with pytest.raises(ParameterError, match="physics.substep"):
        Physics.from_params({"physics.substep": 2}, human)
    with pytest.raises(ParameterError, match="physics.contact_model"):
        Physics.from_params({"physics.contact_model": "soft"}, human)
    with pytest.raises(ValueError, match="no frame 'palm'"):
        Physics.from_params({"perturbations.input_frames": ["palm"]}, human)


def test_contact_step_agrees_with_pinocchio_admm(human, monkeypatch):
    """Our contact problem (inscribed 8-face pyramid, DAQP) against Pinocchio 4's ADMM on
    the exact Coulomb cone, same Delassus G and g, for a sticking standing state: the
    corner distribution is not unique (4 corners per rigid foot), the foot impulses are."""
    from fatigue_dhm_ros.core.simulation import physics
    q0 = human.standing_configuration({"elbow_flex_r": 1.57})
    p = Physics.from_params({"physics.substeps": 1}, human, q0)
    cap = {}
    real = physics.daqp.solve

    def spy(G, g, *a, **k):
        out = real(G, g, *a, **k)
        cap.update(G=G.copy(), g=g.copy(), lam=out[0].copy())
        return out

    monkeypatch.setattr(physics.daqp, "solve", spy)
    p.step(np.random.default_rng(0).normal(0.0, 5.0, 36))
    nc = 8
    perm = np.concatenate([[nc + 2 * i, nc + 2 * i + 1, i] for i in range(nc)])  # corner-major xyz
    G, g, lam = cap["G"][np.ix_(perm, perm)], cap["g"][perm], cap["lam"][perm]
    cms = []
    for _ in range(nc):
        point = pin.PointContactConstraintModel(human.model, 1)
        point.setFriction(0.8)                     # the physics' μ, here as an exact cone
        cms.append(pin.ConstraintModel(point))
    cds = [cm.createData() for cm in cms]
    settings = pin.ADMMSolverSettings()
    settings.max_iterations = 5000
    settings.absolute_feasibility_tol = settings.absolute_complementarity_tol = 1e-10
    result = pin.ADMMSolverResult()
    pin.ADMMConstraintSolver(3 * nc).solve(pin.DelassusOperatorDense(G), g, cms, cds, settings, result)
    lam_admm = np.array(result.retrieveConstraintImpulses())
    # foot impulses (force, moment about the sole origin) from the corner positions
    pin.framesForwardKinematics(p.model, p.data, q0)
    pos = np.array([p.data.oMf[p.model.getFrameId(names.corner_frame(s, c))].translation
                    for s in names.SIDES for c in names.FOOT_CORNERS])

    def foot_impulses(sol):
        out = []
        for k, side in enumerate(names.SIDES):
            o = p.data.oMf[p.model.getFrameId(names.sole_frame(side))].translation
            f = sol.reshape(nc, 3)[4 * k:4 * k + 4]
            out.append(np.r_[f.sum(0), np.cross(pos[4 * k:4 * k + 4] - o, f).sum(0)])
        return np.array(out)

    ours, theirs = foot_impulses(lam), foot_impulses(lam_admm)
    np.testing.assert_allclose(ours, theirs, rtol=1e-4, atol=1e-6 * np.abs(ours).max())
    assert np.abs(G @ lam + g).max() < 1e-8          # sticking: no corner velocity
    assert lam.reshape(nc, 3)[:, 2].sum() > 0.5 * human.mass * G0 * p.h   # carries the body


def test_contact_problem_rows_match_corner_jacobians(human, monkeypatch):
    """The Delassus matrix and free velocity the substep hands to DAQP, built from the two
    sole Jacobians and the corner map, equal those from pinocchio's own corner-frame
    Jacobians (rows: normals of the corners in reach, then x, y of each), for all corners
    in reach and for a subset (the row gather of the other branch)."""
    from fatigue_dhm_ros.core.simulation import physics
    q0 = human.standing_configuration({"elbow_flex_r": 1.57})
    p = Physics.from_params({}, human, q0)
    m, d = p.model, p.model.createData()
    pin.computeJointJacobians(m, d, p.q)
    pin.updateFramePlacements(m, d)
    Jc = np.array([pin.getFrameJacobian(m, d, m.getFrameId(names.corner_frame(s, c)),
                                        pin.LOCAL_WORLD_ALIGNED)[:3]
                   for s in names.SIDES for c in names.FOOT_CORNERS])      # (8, 3, nv)
    Minv = pin.computeMinverse(m, d, p.q)
    Minv = np.triu(Minv) + np.triu(Minv, 1).T
    cap = {}
    real = physics.daqp.solve

    def spy(G, g, *a, **k):
        cap.update(G=G.copy())
        return real(G, g, *a, **k)

    monkeypatch.setattr(physics.daqp, "solve", spy)
    for active in (np.arange(8), np.array([0, 2, 3, 5, 6])):
        dist = p.cfg.contact_distance
        heights = np.array([d.oMf[m.getFrameId(names.corner_frame(s, c))].translation[2]
                            for s in names.SIDES for c in names.FOOT_CORNERS])
        lift = np.where(np.isin(np.arange(8), active), 0.0, 10.0 * dist)
        monkeypatch.setattr(p, "_update_corners",
                            lambda real_update=physics.Physics._update_corners.__get__(p): real_update() + lift)
        p.q, p.v = q0.copy(), np.zeros(m.nv)
        p.step(np.zeros(36))
        rows = np.concatenate([Jc[active, 2], Jc[active, :2].reshape(-1, m.nv)])
        G = rows @ Minv @ rows.T
        nc = len(active)
        reg = p.cfg.contact_regularization * (np.trace(G) / (3 * nc) + 1e-12)
        np.testing.assert_allclose(cap["G"], G + reg * np.eye(3 * nc), rtol=1e-10, atol=1e-12)
        assert np.all(p.corner_forces()[np.setdiff1d(np.arange(8), active)] == 0.0)
        assert np.all(heights[active] < dist)


def test_prepared_step_gives_the_same_bits(human, monkeypatch):
    """Physics.prepare (the node's precomputation while the command is on its way) changes
    no bit of the trajectory, is used when the state is unchanged, and is dropped when the
    input wrench changes before the step."""
    q0 = human.standing_configuration({"elbow_flex_r": 1.5})
    flat = {"perturbations.names": ["push"], "perturbations.push.frame": "grip_r",
            "perturbations.push.force": [0.0, -15.0, 0.0], "perturbations.push.start": 0.05,
            "perturbations.push.ramp": 0.05}
    plain, prepared = (Physics.from_params(flat, human, q0) for _ in range(2))
    c = LQPController.from_params({}, human, q0)
    built = []
    real = Physics._state_terms
    monkeypatch.setattr(Physics, "_state_terms", lambda self, ext: built.append(self) or real(self, ext))
    for k in range(40):
        ext = list(zip(plain.external_bodies, plain.external_wrenches()))
        out = c.solve(c.build(plain.q, plain.v, plain.t, ext), human.effort_limit, human.effort_limit)
        prepared.prepare()
        n = len(built)
        if k == 30:                       # an input wrench after prepare(), before the step
            for p in (plain, prepared):
                p.set_input_wrench("grip_r", [0.0, 0.0, -5.0, 0.0, 0.0, 0.0])
        plain.step(out.tau)
        prepared.step(out.tau)
        # the prepared terms were used (no second build), except when the input changed
        assert built[n:].count(prepared) == (1 if k == 30 else 0)
        np.testing.assert_array_equal(prepared.q, plain.q)
        np.testing.assert_array_equal(prepared.v, plain.v)
        np.testing.assert_array_equal(prepared.contact_wrenches(), plain.contact_wrenches())
    grip = plain.external_wrenches()[plain.external_bodies.index("grip_r")]
    assert grip[2] == -5.0 and grip[1] < -14.0
