"""The compiled physics back end (native/, ``physics.backend: compiled``) against the python
one, the reference: the same scenarios run by both agree within a cross-machine tolerance,
and a missing extension falls back to python with a one-line notice.

The extension is built by scripts/setup-venv; these tests need it (CI builds it there).
"""
import importlib
import logging
import sys

import numpy as np
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.model.human import build_human
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.simulation import physics as physics_module
from fatigue_dhm_ros.core.simulation.perturbation import PerturbationSchedule
from fatigue_dhm_ros.core.simulation.physics import COMPILED_MODULE, Physics, PhysicsConfig, SimulationDivergedError

# Relative to each quantity's largest magnitude over the run: the two back ends sum in other
# orders (Eigen against numpy/BLAS), so they differ by rounding that the contact solver's
# active-set decisions must not amplify; measured 1e-13 (q, qd) to 5e-14 (wrenches).
RTOL = 1e-8


def _require_extension():
    try:
        importlib.import_module(COMPILED_MODULE)
    except ImportError as exc:       # a real failure: scripts/setup-venv builds it
        pytest.fail(f"the compiled step core is not built ({exc}); run scripts/setup-venv")


def _loop_arrays(path, backend, steps, overrides=None):
    over = {"physics.backend": backend, **(overrides or {})}
    loop = Loop(Scenario.from_file(path, over))
    assert loop.physics.physics.backend == backend
    rows = [(d.q, d.qd, d.base, d.contact_wrenches, d.tau_cmd) for d in loop.run(steps)]
    return [np.array(column) for column in zip(*rows)]


def _assert_close(reference, compiled, names):
    for name, a, b in zip(names, reference, compiled):
        scale = max(float(np.abs(a).max()), 1e-12)
        err = float(np.abs(a - b).max())
        assert err <= RTOL * scale, f"{name}: max |python − compiled| = {err:.3g} over a scale of {scale:.3g}"


NAMES = ("q", "qd", "base", "contact_wrenches", "tau_cmd")


@pytest.mark.parametrize("path, steps", [("config/reference.yaml", 150),      # standing, push, fatigue
                                         ("config/reach_push_return.yaml", 150)])   # a moving hand task
def test_loop_trajectories_agree(path, steps):
    _require_extension()
    reference = _loop_arrays(path, "python", steps)
    compiled = _loop_arrays(path, "compiled", steps)
    assert np.abs(reference[3]).max() > 100.0          # the feet carry the body: contacts are active
    _assert_close(reference, compiled, NAMES)


def _physics(backend, **config):
    human = build_human()
    q0 = human.standing_configuration({})
    q0[2] += config.pop("drop", 0.0)
    pitch = config.pop("pitch", 0.0)          # rad about the world y axis: toes lower than heels
    q0[3:7] = [0.0, np.sin(pitch / 2), 0.0, np.cos(pitch / 2)]
    cfg = PhysicsConfig(backend=backend, **config)
    schedule = PerturbationSchedule.from_params({
        "perturbations.names": ["push"], "perturbations.push.frame": "grip_r",
        "perturbations.push.force": [2.0, -1.5, 0.0], "perturbations.push.start": 0.05,
        "perturbations.push.ramp": 0.1})
    return Physics(human, cfg, schedule, q0), human, q0


def _drop_run(backend, steps, **config):
    """The body let go (no joint torque) from above the floor; returns q, v, contact
    wrenches and corner forces per step."""
    physics, human, _ = _physics(backend, **config)
    assert physics.backend == backend
    tau = np.zeros(len(human.coord_v_idx))
    out = []
    for _ in range(steps):
        physics.step(tau)
        out.append((physics.q.copy(), physics.v.copy(), physics.contact_wrenches(), physics.corner_forces()))
    return [np.array(column) for column in zip(*out)]


def test_flight_tilted_landing_substeps_and_damping_agree():
    """Let go 10 cm above the floor, pitched by 0.15 rad: flight with no corner within reach
    (the contact-free branch), a landing on the toes with a part of the corners active, then
    on all eight; two substeps, joint damping and a push on the hand."""
    _require_extension()
    config = dict(substeps=2, joint_damping=0.05, drop=0.10, pitch=0.15)
    reference = _drop_run("python", 20, **config)
    compiled = _drop_run("compiled", 20, **config)
    touching = (np.abs(reference[3][..., 2]) > 0).sum(axis=1)
    assert (touching == 0).any() and ((touching > 0) & (touching < 8)).any() and (touching == 8).any()
    _assert_close(reference, compiled, ("q", "v", "contact wrenches", "corner forces"))


def test_divergence_is_reported_alike():
    """A torque far beyond any muscle: both back ends raise the same diverged message."""
    _require_extension()
    messages = []
    for backend in ("python", "compiled"):
        physics, human, _ = _physics(backend)
        tau = np.zeros(len(human.coord_v_idx))
        tau[0] = 5.0e4
        with pytest.raises(SimulationDivergedError) as err:
            for _ in range(20):
                physics.step(tau)
        messages.append(str(err.value))
    assert messages[0] == messages[1]


def test_missing_extension_falls_back_with_one_notice(monkeypatch, caplog):
    monkeypatch.setitem(sys.modules, COMPILED_MODULE, None)      # import raises ImportError
    with caplog.at_level(logging.WARNING, logger=physics_module.__name__):
        physics, _, _ = _physics("compiled")
    notices = [r for r in caplog.records if COMPILED_MODULE in r.getMessage()]
    assert len(notices) == 1 and "\n" not in notices[0].getMessage()
    assert "python physics runs instead" in notices[0].getMessage()
    assert physics.backend == "python"


def test_compiled_backend_needs_the_point_model():
    with pytest.raises(ValueError, match="point contact model only"):
        _physics("compiled", contact_model="rigid6d")
    with pytest.raises(ParameterError, match="physics.backend"):
        PhysicsConfig.from_params({"physics.backend": "compiled", "physics.contact_model": "rigid6d"}, dt=0.01)
    with pytest.raises(ParameterError, match="physics.backend"):
        PhysicsConfig.from_params({"physics.backend": "fortran"}, dt=0.01)
