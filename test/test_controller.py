"""LQP controller in closed loop with the physics, plus solver-level checks.

Closed-loop numbers are checked against independent quantities: m·g, the applied push
(Newton), the support polygon from the corner frames, the torque bounds given.
"""
import logging

import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.control import LQPController
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.human import build_human
from fatigue_dhm_ros.core.simulation.physics import Physics

G = 9.81
PUSH = {"perturbations.names": ["push"], "perturbations.push.frame": "grip_r",
        "perturbations.push.force": [0.0, -15.0, 0.0], "perturbations.push.start": 0.2,
        "perturbations.push.ramp": 0.5}
ELBOW = {"elbow_flex_r": np.pi / 2}
I_ADD = names.COORDINATES.index("arm_add_r")


@pytest.fixture(scope="module")
def human():
    return build_human()


def corner_positions(p):
    pin.framesForwardKinematics(p.model, p.data, p.q)
    return np.array([p.data.oMf[p.model.getFrameId(names.corner_frame(s, c))].translation
                     for s in names.SIDES for c in names.FOOT_CORNERS])


def run(human, flat, q0, seconds, bounds=None, every=None):
    """Closed loop controller → physics. ``bounds(out_nominal) -> (pos, neg)`` optional."""
    p = Physics.from_params(flat, human, q0)
    c = LQPController.from_params(flat, human, q0)
    pos = neg = human.effort_limit
    if bounds is not None:
        pos, neg = bounds
    log = []
    for k in range(int(round(seconds / 0.01))):
        ext = list(zip(p.external_bodies, p.external_wrenches()))
        out = c.solve(c.build(p.q, p.v, p.t, ext), pos, neg)
        p.step(out.tau)
        if every is not None:
            every(k, p, out)
        log.append(out)
    return p, c, log


@pytest.mark.slow   # 30 sim s
def test_quiet_standing_30s(human):
    q0 = human.standing_configuration({})
    mg = human.mass * G
    z0 = corner_positions(Physics.from_params({}, human, q0))[:, 2]
    worst = {"lift": 0.0, "fz": 0.0, "fmin": np.inf}

    def check(k, p, out):
        if k % 10:
            return
        z = corner_positions(p)[:, 2]
        worst["lift"] = max(worst["lift"], float(np.max(z - z0)))
        worst["fz"] = max(worst["fz"], abs(p.contact_wrenches()[:, 2].sum() - mg) / mg)
        worst["fmin"] = min(worst["fmin"], float(p.corner_forces()[:, 2].min()))

    p, c, log = run(human, {}, q0, 30.0, every=check)
    drift = np.linalg.norm(p.q[:3] - q0[:3])
    print(f"quiet standing 30 s: pelvis drift {drift * 1e3:.3f} mm, max corner lift "
          f"{worst['lift'] * 1e6:.2f} µm, min corner fz {worst['fmin']:.1f} N, "
          f"max |ΣFz − mg|/mg {worst['fz'] * 100:.4f} %")
    assert drift < 5e-3
    assert worst["lift"] < 1e-4          # no corner leaves the floor (0.1 mm)
    assert worst["fmin"] > 0.0           # every corner keeps carrying load
    assert worst["fz"] < 0.01
    assert not any(o.relaxed for o in log)


def _cop_inside(p, w):
    """Per-foot CoP from the wrench at the sole origin lies inside that foot's corners, and
    the total CoP inside the hull of all eight corners."""
    corners = corner_positions(p)
    pin.framesForwardKinematics(p.model, p.data, p.q)
    total_f, total_m = np.zeros(3), np.zeros(3)
    for foot, side in enumerate(names.SIDES):
        o = p.data.oMf[p.model.getFrameId(names.sole_frame(side))].translation
        f, m = w[foot, :3], w[foot, 3:]
        cop = o[:2] + np.array([-m[1], m[0]]) / f[2]
        pts = corners[4 * foot:4 * foot + 4, :2]
        assert pts[:, 0].min() < cop[0] < pts[:, 0].max()
        assert pts[:, 1].min() < cop[1] < pts[:, 1].max()
        total_f += f
        total_m += m + np.cross(o, f)
    cop = np.array([-total_m[1], total_m[0]]) / total_f[2]
    from scipy.spatial import Delaunay
    assert Delaunay(corners[:, :2]).find_simplex(cop) >= 0
    return cop


def test_reference_push_hand_held_newton_and_cop(human):
    q0 = human.standing_configuration(ELBOW)
    corners0 = corner_positions(Physics.from_params({}, human, q0))
    p, c, log = run(human, PUSH, q0, 3.0)
    slip = np.abs(corner_positions(p) - corners0).max()
    assert slip < 1e-4                       # the feet stick: no corner moved 0.1 mm
    err = np.linalg.norm(log[-1].task_errors[0])
    w = p.contact_wrenches()
    cop = _cop_inside(p, w)
    print(f"reference push: hand error {err * 1e3:.3f} mm, ΣFy contact {w[:, 1].sum():.4f} N, "
          f"ΣFx {w[:, 0].sum():.4f} N, CoP {cop}")
    assert c.task_names[0] == "hand_r" and c.task_names[1] == "com"
    assert err < 0.01
    assert w[:, 1].sum() == pytest.approx(15.0, abs=0.5)   # floor balances the push
    assert abs(w[:, 0].sum()) < 0.5
    assert w[:, 2].sum() == pytest.approx(human.mass * G, rel=0.01)


@pytest.mark.parametrize("fy, direction", [(-15.0, "positive"), (15.0, "negative")])
def test_halved_shoulder_bound_holds_and_other_joints_take_over(human, fy, direction):
    """A push along −y on the right hand (the reference push) pulls the arm outward: the
    shoulder holds it with adduction torque (arm_add_r > 0). Along +y it needs abduction
    (arm_add_r < 0, the negative direction). Either way: halve the bound of the demanded
    direction."""
    q0 = human.standing_configuration(ELBOW)
    push = {**PUSH, "perturbations.push.force": [0.0, fy, 0.0]}
    _, _, nominal = run(human, push, q0, 2.0)
    demand = nominal[-1].tau[I_ADD]
    print(f"push {fy:+.0f} N along y: arm_add_r demand {demand:.3f} N·m "
          f"(arm_add > 0 is adduction)")
    assert abs(demand) > 2.0
    assert ("positive" if demand > 0 else "negative") == direction
    pos = human.effort_limit.copy()
    neg = human.effort_limit.copy()
    limit = 0.5 * abs(demand)
    (pos if demand > 0 else neg)[I_ADD] = limit
    worst = [0.0]

    def check(k, p, out):
        worst[0] = max(worst[0], float(np.max(out.tau - pos)), float(np.max(-neg - out.tau)))

    p, c, log = run(human, push, q0, 3.0, bounds=(pos, neg), every=check)
    tau = log[-1].tau
    err = np.linalg.norm(log[-1].task_errors[0])
    assert worst[0] <= 1e-6
    assert abs(tau[I_ADD]) == pytest.approx(limit, abs=1e-6)   # binds at the bound
    assert err < 0.02
    delta = tau - nominal[-1].tau
    order = np.argsort(-np.abs(delta))
    takers = [(names.COORDINATES[i], round(float(delta[i]), 2)) for i in order[:8] if i != I_ADD]
    print(f"halved {direction} bound {limit:.3f} N·m: hand error {err * 1e3:.2f} mm; torque changes "
          f"(N·m) of the joints taking over: {takers}")
    assert max(abs(d) for _, d in takers) > 0.5


def _random_state(human, seed):
    rng = np.random.default_rng(seed)
    q = human.standing_configuration({**ELBOW, "arm_flex_r": 0.3, "knee_angle_r": 0.1,
                                      "knee_angle_l": 0.1})
    v = np.zeros(human.model.nv)
    v[human.coord_v_idx] = rng.normal(0.0, 0.05, 36)
    return q, v


def test_solver_agreement_eom_and_bounds(human):
    q, v = _random_state(human, 3)
    ext = [("grip_r", np.array([0.0, -15.0, 0.0, 0.0, 0.0, 0.0]))]
    pos = human.effort_limit.copy()
    neg = human.effort_limit.copy()
    pos[I_ADD] = 2.0                      # one active torque bound
    outs = {}
    for solver, tol in (("daqp", 1e-10), ("osqp", 1e-8), ("proxqp", 1e-9), ("quadprog", 1e-9)):
        flat = {"controller.solver": solver, "controller.solver_tolerance": tol}
        c = LQPController.from_params(flat, human, q)
        outs[solver] = out = c.solve(c.build(q, v, 0.0, ext), pos, neg)
        assert not out.relaxed, (solver, out.status)
        assert np.all(out.tau <= pos + 1e-6) and np.all(out.tau >= -neg - 1e-6), solver
    ref = outs["daqp"]
    assert ref.eom_residual < 1e-8
    assert ref.tau[I_ADD] == pytest.approx(2.0, abs=1e-6)
    for solver, out in outs.items():
        print(f"{solver}: max |Δτ| vs daqp {np.abs(out.tau - ref.tau).max():.2e} N·m, "
              f"EoM residual {out.eom_residual:.1e}")
        np.testing.assert_allclose(out.tau, ref.tau, atol=5e-3)
        np.testing.assert_allclose(out.qdd, ref.qdd, atol=5e-3)
        assert out.eom_residual < 1e-3


def test_one_problem_solved_twice_equals_two_problems_solved_once(human):
    """The loop's pattern: one problem of a state, solved by the dummy (nominal bounds) and
    by the constrained controller (tighter bounds). When the tighter bounds do not bind the
    second solve returns the problem's nominal optimum unsolved; either way its answer
    equals that of a controller that built and solved the problem alone."""
    q, v = _random_state(human, 6)
    ext = [("grip_r", np.array([0.0, -15.0, 0.0, 0.0, 0.0, 0.0]))]
    nominal = human.effort_limit
    slack = nominal * 0.9                      # tighter, not binding
    binding = nominal.copy()
    binding[I_ADD] = 2.0                       # tighter and binding
    dummy = LQPController.from_params({}, human, q)
    constrained = LQPController.from_params({}, human, q)
    alone = LQPController.from_params({}, human, q)
    for bounds, reused in ((slack, True), (binding, False)):
        problem = dummy.build(q, v, 0.0, ext)
        assert problem.optimum is None
        d = dummy.solve(problem, nominal, nominal)
        assert problem.optimum is not None and "reused" not in d.status
        c = constrained.solve(problem, bounds, bounds)
        a = alone.solve(alone.build(q, v, 0.0, ext), bounds, bounds)
        assert ("reused" in c.status) == reused
        assert "reused" not in a.status
        np.testing.assert_allclose(c.tau, a.tau, atol=1e-8)
        np.testing.assert_allclose(c.qdd, a.qdd, atol=1e-8)
        np.testing.assert_allclose(c.task_errors, a.task_errors, atol=1e-12)
        if reused:
            np.testing.assert_array_equal(c.tau, d.tau)
        else:
            assert c.tau[I_ADD] == pytest.approx(2.0, abs=1e-6)
        v = v + 1e-3                           # next state: a new problem
    # looser bounds than the remembered optimum's: reused where none of them binds there
    problem = dummy.build(q, v, 0.0, ext)
    dummy.solve(problem, slack, slack)
    assert not problem.optimum.binding.any()
    assert "reused" in constrained.solve(problem, nominal, nominal).status
    # ... and solved again when a bound that binds there is loosened
    problem = dummy.build(q, v, 0.0, ext)
    dummy.solve(problem, binding, binding)
    assert "reused" not in constrained.solve(problem, nominal, nominal).status
    # a problem is solved only by a controller of the same parameters
    other = LQPController.from_params({"controller.tasks.com.weight": 1.0}, human, q)
    with pytest.raises(ValueError, match="other parameters"):
        other.solve(problem, nominal, nominal)


def test_reusing_the_optimum_equals_a_re_solve_under_random_bound_changes(human):
    """The constrained controller takes the problem's last optimum x* unsolved when x*
    satisfies the new bounds and no bound binding at x* (nonzero multiplier) was loosened.
    Against a controller that solves every new bound set itself: random changes of the
    bounds (looser and tighter, far and near) give the same optimum whenever x* was taken
    (to 1e-8 N·m), and every loosening of a binding bound is refused, which there moves
    the optimum (so reusing x* would have been wrong)."""
    q, v = _random_state(human, 11)
    ext = [("grip_r", np.array([0.0, -15.0, 0.0, 0.0, 0.0, 0.0]))]
    first = human.effort_limit.copy()
    first[I_ADD] = 2.0                                   # binds: demand ≈ 4.3 N·m
    dummy, constrained, alone = (LQPController.from_params({}, human, q) for _ in range(3))
    problem = dummy.build(q, v, 0.0, ext)
    d = dummy.solve(problem, first, first)
    opt = problem.optimum
    na = len(first)
    binding_pos, binding_neg = opt.binding[:na], opt.binding[na:]
    assert binding_pos[I_ADD] and not binding_neg[I_ADD]
    assert d.tau[I_ADD] == pytest.approx(2.0, abs=1e-9)
    # a side that is slack by more than 1e-6 N·m has no multiplier (complementary slackness)
    assert not (binding_pos & (d.tau < first - 1e-6)).any()
    assert not (binding_neg & (d.tau > -first + 1e-6)).any()
    # the binding bound alone loosened: x* stays feasible, yet it is no longer optimal
    looser = first.copy()
    looser[I_ADD] = 3.0
    c = constrained.solve(problem, looser, first)
    assert "reused" not in c.status and c.tau[I_ADD] == pytest.approx(3.0, abs=1e-9)
    rng = np.random.default_rng(5)
    counts = {"reused": 0, "refused": 0, "loosened binding": 0}
    for trial in range(40):
        pos, neg = first.copy(), first.copy()
        for side in (pos, neg):
            some = rng.random(na) < 0.5
            side[some] *= rng.uniform(0.2, 3.0, some.sum())
        if trial % 4 == 0:                               # near misses: just above |τ*|
            some = rng.random(na) < 0.5
            pos[some] = np.maximum(d.tau[some], 0.0) + rng.uniform(0.0, 1e-3, some.sum())
        if trial % 3 == 0:                               # loosen the binding bound
            pos[I_ADD] = 2.0 + rng.uniform(0.05, 2.0)
        elif trial % 3 == 1:
            pos[I_ADD] = 2.0                             # keep it
        c = constrained.solve(problem, pos, neg)
        a = alone.solve(alone.build(q, v, 0.0, ext), pos, neg)
        assert "reused" not in a.status
        np.testing.assert_allclose(c.tau, a.tau, atol=1e-8)
        np.testing.assert_allclose(c.qdd, a.qdd, atol=1e-8)
        if "reused" in c.status:
            counts["reused"] += 1
            np.testing.assert_array_equal(c.qdd, d.qdd)
        else:
            counts["refused"] += 1
        if pos[I_ADD] > 2.0:
            counts["loosened binding"] += 1
            assert "reused" not in c.status
            assert np.abs(a.tau - d.tau).max() > 1e-6    # the optimum moved off x*
    print(counts)
    assert counts["reused"] >= 5 and counts["refused"] >= 5 and counts["loosened binding"] >= 10


@pytest.mark.parametrize("solver, interface", [("osqp", "native"), ("daqp", "qpsolvers"),
                                               ("quadprog", "qpsolvers")])
def test_every_back_end_reports_the_binding_torque_bounds_as_daqp(human, solver, interface):
    """SolveResult.duals of each back end, mapped to DenseQP's order and sign: the torque
    bound sides with a nonzero multiplier are DAQP's (one binding bound here)."""
    q, v = _random_state(human, 12)
    ext = [("grip_r", np.array([0.0, -15.0, 0.0, 0.0, 0.0, 0.0]))]
    pos, neg = human.effort_limit.copy(), human.effort_limit.copy()
    pos[I_ADD] = 2.0
    ref = LQPController.from_params({}, human, q)
    problem = ref.build(q, v, 0.0, ext)
    ref.solve(problem, pos, neg)
    other = LQPController.from_params({"controller.solver": solver,
                                       "controller.solver_interface": interface}, human, q)
    problem_other = other.build(q, v, 0.0, ext)
    other.solve(problem_other, pos, neg)
    duals = other.solver_hard.solve().duals              # the same QP once more
    qp = other.qp_hard
    start = qp.n + qp.ne + other.n_fric
    y = duals[start:start + other.na]
    np.testing.assert_array_equal(np.abs(y) > 1e-6 * np.abs(y).max(),
                                  problem.optimum.binding[:other.na] | problem.optimum.binding[other.na:])
    assert y[I_ADD] > 0                                  # the upper side, as DAQP's sign


def test_daqp_and_osqp_give_the_same_closed_loop_trajectory(human):
    q0 = human.standing_configuration(ELBOW)
    traj = {}
    for solver in ("daqp", "osqp"):
        flat = {**PUSH, "controller.solver": solver}
        qs = []
        run(human, flat, q0, 1.0, every=lambda k, p, out: qs.append(np.r_[p.q, out.tau]))
        traj[solver] = np.array(qs)
    assert np.abs(traj["daqp"] - traj["osqp"]).max() < 1e-6


def test_contact_forces_respect_friction_and_unilaterality(human):
    q, v = _random_state(human, 4)
    c = LQPController.from_params({"controller.friction": 0.5, "controller.fz_min": 2.0}, human, q)
    problem = c.build(q, v, 0.0, [("grip_r", np.array([0.0, -40.0, 0.0, 0.0, 0.0, 0.0]))])
    out = c.solve(problem, human.effort_limit, human.effort_limit)
    f = out.contact_forces
    assert np.all(f[:, 2] >= 2.0 - 1e-7)
    assert np.all(np.abs(f[:, :2]) <= 0.5 / np.sqrt(2) * f[:, 2][:, None] + 1e-7)
    # Newton on the whole body: Σf + push + m g = m c̈ (c̈ from the solution's q̈)
    st = problem.state
    com_acc = st.Jcom @ out.qdd + st.acom_drift
    total = f.sum(axis=0) + np.array([0.0, -40.0, 0.0]) + np.array([0.0, 0.0, -human.mass * G])
    np.testing.assert_allclose(total, human.mass * com_acc, atol=1e-6)


def test_infeasible_bounds_relax_with_a_warning_never_nan(human, caplog):
    """No torque at all: the body cannot keep both feet still (it would need the floor to
    pull); the hard problem is infeasible, the relaxed one answers with τ = 0, lets the
    feet accelerate, logs a warning; nominal bounds afterwards solve the hard problem."""
    q, v = _random_state(human, 5)
    c = LQPController.from_params({}, human, q)
    zero = np.zeros(36)
    with caplog.at_level(logging.WARNING):
        out = c.solve(c.build(q, v, 1.0), zero, zero)
    assert out.relaxed
    assert any("infeasible" in r.message and "relax" in r.message for r in caplog.records)
    assert np.all(out.tau == 0.0) and np.all(np.isfinite(out.qdd))
    foot_acc = np.concatenate([c.state.frame_jacobian(s) @ out.qdd + c.state.frame_drift(s)
                               for s in c.soles.sole_ids])
    assert np.abs(foot_acc).max() > 1e-2           # the contact rows were relaxed
    assert out.eom_residual < 1e-8                 # dynamics still exact
    again = c.solve(c.build(q, v, 1.01), human.effort_limit, human.effort_limit)
    assert not again.relaxed


def test_controller_parameter_errors(human):
    with pytest.raises(ParameterError, match="controller.tasks.hand_r.wieght"):
        LQPController.from_params({"controller.tasks.hand_r.wieght": 1.0}, human)
    with pytest.raises(ParameterError, match="controller.solver_interface"):
        LQPController.from_params({"controller.solver_interface": "ros"}, human)
    with pytest.raises(ValueError, match="nosuchsolver"):
        LQPController.from_params({"controller.solver": "nosuchsolver"}, human)
    c = LQPController.from_params({"controller.frame_tasks": ["hand_r", "hand_l"],
                                   "controller.tasks.hand_l.target": [0.1, 0.2, 0.9]}, human)
    assert c.task_names == ("hand_r", "hand_l", "com")
    np.testing.assert_allclose(c.frame_tasks[1].target, [0.1, 0.2, 0.9])


def test_documented_parameter_snippet_is_accepted(human, tmp_path):
    """docs/reference/control-params.md's YAML block loads and every key in it is read."""
    import re
    from pathlib import Path

    from fatigue_dhm_ros.core.config.params import load_params
    from fatigue_dhm_ros.core.simulation.perturbation import PerturbationSchedule

    text = (Path(__file__).parent.parent / "docs" / "reference" / "control-params.md").read_text()
    block = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
    path = tmp_path / "p.yaml"
    path.write_text(block)
    flat = load_params(path)
    assert any(k.startswith("physics.") for k in flat) and any(k.startswith("controller.") for k in flat)
    from fatigue_dhm_ros.core.simulation.physics import PhysicsConfig
    Physics.from_params(flat, human)
    assert PhysicsConfig.from_params(flat) == PhysicsConfig.from_params({})
    assert PerturbationSchedule.from_params(flat).bodies == PerturbationSchedule.from_params({}).bodies
    c = LQPController.from_params(flat, human)
    assert c.cfg == LQPController.from_params({}, human).cfg     # documented = code defaults


def test_orientation_task_drives_the_rotation_error_back(human):
    """With orientation_weight > 0 the hand's angular acceleration follows −kp·e_R − kd·ω
    (the rotation error of a wrist moved away from the target posture)."""
    q0 = human.standing_configuration(ELBOW)
    flat = {"controller.tasks.hand_r.orientation_weight": 10.0,
            "controller.tasks.posture.weight": 1e-4}
    c = LQPController.from_params(flat, human, q0)
    q = human.standing_configuration({**ELBOW, "wrist_flex_r": 0.2, "pro_sup_r": -0.2})
    v = np.zeros(human.model.nv)
    out = c.solve(c.build(q, v, 0.0), human.effort_limit, human.effort_limit)
    task = c.frame_tasks[0]
    e_rot = task.compute_rotation_error(c.state)
    assert np.linalg.norm(e_rot) > 0.1
    alpha = c.state.frame_jacobian(task.frame_id)[3:] @ out.qdd + c.state.frame_drift(task.frame_id)[3:]
    np.testing.assert_allclose(alpha, -task.kp * e_rot, rtol=0.05, atol=0.05 * task.kp * 0.1)


def _native_daqp(qp, sense):
    """The DenseQP solved by native DAQP alone (no active-set reuse, no KKT re-solve)."""
    import daqp
    qp.sync_equalities()
    x, _, flag, _ = daqp.solve(qp.H, qp.f, qp.A, qp.upper, qp.lower, sense, primal_tol=1e-12)
    assert flag >= 1
    return np.array(x)


def test_active_set_fast_path_equals_daqp_and_falls_back_when_not_optimal(human):
    """DaqpSolver tries the previous optimal active set by one KKT solve. On a new state
    with the same active set it must be taken and equal DAQP's own optimum; when a
    tighter torque bound makes that set's KKT point infeasible it must fall back to DAQP
    (and again equal DAQP's optimum, now on the bound)."""
    q, v = _random_state(human, 7)
    ext = [("grip_r", np.array([0.0, -15.0, 0.0, 0.0, 0.0, 0.0]))]
    nominal = human.effort_limit
    c = LQPController.from_params({}, human, q)
    solver, qp = c.solver_hard, c.qp_hard
    c.solve(c.build(q, v, 0.0, ext), nominal, nominal)            # DAQP: sets the active set
    scale = np.abs(_native_daqp(qp, solver.sense)).max()
    fast = solver.fast_solves
    v2 = v + 1e-3
    out = c.solve(c.build(q, v2, 0.01, ext), nominal, nominal)
    assert solver.fast_solves == fast + 1, out.status     # the previous set was verified
    x = np.r_[out.qdd, out.contact_forces.ravel()]
    np.testing.assert_allclose(x, _native_daqp(qp, solver.sense), atol=1e-9 * scale)
    tight = nominal.copy()
    tight[I_ADD] = 2.0                                    # binds: demand ≈ 4.3 N·m
    out = c.solve(c.build(q, v2, 0.01, ext), tight, nominal)
    assert solver.fast_solves == fast + 1, out.status     # fell back to DAQP
    x = np.r_[out.qdd, out.contact_forces.ravel()]
    np.testing.assert_allclose(x, _native_daqp(qp, solver.sense), atol=1e-9 * scale)
    assert out.tau[I_ADD] == pytest.approx(2.0, abs=1e-6)


def test_reported_residual_and_wrenches_match_the_equation_of_motion(human):
    """eom_residual and the foot wrenches come from the stacked equation-of-motion rows and
    the block force generator; recompute both from M, h, Jc, J_ext of pinocchio directly."""
    q, v = _random_state(human, 8)
    w = np.array([0.0, -15.0, 0.0, 0.0, 0.0, 0.0])
    c = LQPController.from_params({}, human, q)
    tight = human.effort_limit.copy()
    tight[I_ADD] = 2.0
    out = c.solve(c.build(q, v, 0.0, [("grip_r", w)]), tight, human.effort_limit)
    m, d = human.model, human.model.createData()
    M = pin.crba(m, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(m, d, q, v)
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    jac = lambda f: pin.getFrameJacobian(m, d, f, pin.LOCAL_WORLD_ALIGNED)   # noqa: E731
    corners = [m.getFrameId(names.corner_frame(s, cn)) for s in names.SIDES for cn in names.FOOT_CORNERS]
    JcT_f = sum(jac(f)[:3].T @ out.contact_forces[i] for i, f in enumerate(corners))
    res = M @ out.qdd + h - JcT_f - jac(m.getFrameId("grip_r")).T @ w
    res[human.coord_v_idx] -= out.tau
    assert out.eom_residual == pytest.approx(np.abs(res).max(), abs=1e-9)
    for k, side in enumerate(names.SIDES):
        o = d.oMf[m.getFrameId(names.sole_frame(side))].translation
        f = out.contact_forces[4 * k:4 * k + 4]
        pos = np.array([d.oMf[i].translation for i in corners[4 * k:4 * k + 4]])
        np.testing.assert_allclose(out.contact_wrenches[k], np.r_[f.sum(0), np.cross(pos - o, f).sum(0)],
                                   atol=1e-9)


def test_non_finite_or_negative_inputs_are_rejected(human):
    """The state is checked when the problem is built, the bounds when it is solved, also
    by a controller that did not build it."""
    q, v = _random_state(human, 9)
    nominal = human.effort_limit
    dummy = LQPController.from_params({}, human, q)
    constrained = LQPController.from_params({}, human, q)
    bad_q = q.copy()
    bad_q[10] = np.nan
    with pytest.raises(ValueError, match="q is not finite"):
        dummy.solve(dummy.build(bad_q, v, 0.0), nominal, nominal)
    problem = dummy.build(q, v, 0.0)
    dummy.solve(problem, nominal, nominal)
    bad = nominal.copy()
    bad[3] = np.inf
    with pytest.raises(ValueError, match="tau_neg_max is not finite"):
        constrained.solve(problem, nominal, bad)
    with pytest.raises(ValueError, match=">= 0"):
        constrained.solve(problem, -nominal, nominal)
    with pytest.raises(ValueError, match="external wrench on 'grip_r'"):
        dummy.solve(dummy.build(q, v + 1e-3, 0.0, [("grip_r", np.full(6, np.nan))]), nominal, nominal)



def test_posture_weight_of_holds_the_girdle_when_the_shoulder_bound_binds(human):
    """controller.tasks.posture.weight_of.<coord>: a stiff posture row per coordinate. With
    the adduction bound halved, the girdle takes over (sc_elevation_r moves); weighted 1e3
    it stays within a tenth of that, and the bound still holds."""
    q0 = human.standing_configuration(ELBOW)
    _, _, nominal = run(human, PUSH, q0, 2.0)
    pos, neg = human.effort_limit.copy(), human.effort_limit.copy()
    pos[I_ADD] = 0.5 * nominal[-1].tau[I_ADD]
    i = [names.COORDINATES.index(c) for c in ("sc_elevation_r", "sc_protraction_r")]
    stiff = {**PUSH, "controller.tasks.posture.weight_of.sc_elevation_r": 1.0e3,
             "controller.tasks.posture.weight_of.sc_protraction_r": 1.0e3}
    moved = {}
    for label, flat in (("free", PUSH), ("held", stiff)):
        p, _, log = run(human, flat, q0, 3.0, bounds=(pos, neg))
        assert log[-1].tau[I_ADD] <= pos[I_ADD] + 1e-6
        moved[label] = np.abs(human.coordinates_of(p.q)[i] - human.coordinates_of(q0)[i])
    print(f"girdle displacement (rad) free {moved['free']}, held {moved['held']}")
    assert moved["free"].max() > 1e-3
    assert np.all(moved["held"] < 0.1 * moved["free"].max())
    with pytest.raises(ParameterError, match="controller.tasks.posture.weight_of.sc_elev"):
        LQPController.from_params({"controller.tasks.posture.weight_of.sc_elev": 1.0}, human)
    with pytest.raises(ParameterError, match="weight_of.sc_elevation_r"):
        LQPController.from_params({"controller.tasks.posture.weight_of.sc_elevation_r": -1.0}, human)
