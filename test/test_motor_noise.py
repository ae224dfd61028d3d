"""Signal-dependent motor noise (core/simulation/motor_noise.py) and its place in the physics stage."""
import math

import numpy as np
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError, load_params
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.simulation.motor_noise import MotorNoise, MotorNoiseConfig

STEPS = 40


def _noise(**params):
    flat = {f"motor_noise.{k}": v for k, v in params.items()}
    flat["motor_noise.enabled"] = True
    return MotorNoise.from_params(flat, 0.01)


def test_sd_follows_the_configured_law():
    """At a held command the noise SD is k·|τ| + c and its lag-1 autocorrelation exp(−dt/T)."""
    k, c, T = 0.1, 0.2, 0.04
    noise = _noise(signal_dependent=k, constant=c, time_constant=T, seed=1)
    tau = np.linspace(-40.0, 40.0, len(names.COORDINATES))     # one command level per coordinate
    eps = np.array([noise(tau) - tau for _ in range(60_000)])
    law = k * np.abs(tau) + c
    a = math.exp(-0.01 / T)
    # effective samples of an AR(1): n (1 − a)/(1 + a) ≈ 7500 -> SE of the SD ≈ 0.8 %
    np.testing.assert_allclose(eps.std(axis=0), law, rtol=0.04)
    np.testing.assert_allclose(eps.mean(axis=0), 0.0, atol=4 * law.max() / math.sqrt(7500))
    x = eps / law
    lag1 = np.mean(x[1:] * x[:-1], axis=0) / np.mean(x * x, axis=0)
    np.testing.assert_allclose(lag1, a, atol=0.03)
    assert np.allclose(noise.sd(tau), law)


def test_masked_coordinates_receive_the_command_exactly():
    noise = _noise(coordinates=["arm_add_r"], seed=2)
    tau = np.full(len(names.COORDINATES), 5.0)
    out = noise(tau)
    i = names.COORDINATES.index("arm_add_r")
    assert out[i] != 5.0
    assert np.array_equal(np.delete(out, i), np.delete(tau, i))


def test_bad_parameters_name_the_key():
    with pytest.raises(ParameterError, match="motor_noise.time_constant"):
        MotorNoiseConfig.from_params({"motor_noise.time_constant": 0.0})
    with pytest.raises(ParameterError, match="motor_noise.bogus"):
        MotorNoiseConfig.from_params({"motor_noise.bogus": 1})
    with pytest.raises(ParameterError, match="constant_of.elbow"):
        MotorNoiseConfig.from_params({"motor_noise.constant_of.elbow": 1.0})
    assert MotorNoise.from_params({}, 0.01) is None          # off by default


def _run(overrides):
    flat = load_params("config/reference.yaml")
    flat.update({"sim.duration": STEPS * 0.01, **overrides})
    return list(Loop(Scenario.from_params(flat)).run())


def _fields(steps):
    return np.array([np.concatenate([d.q, d.qd, d.effort, d.tau_cmd, d.base]) for d in steps])


@pytest.fixture(scope="module")
def deterministic():
    return _fields(_run({}))


def test_noise_off_is_the_deterministic_run(deterministic):
    assert np.array_equal(_fields(_run({"motor_noise.enabled": False, "motor_noise.seed": 9})), deterministic)
    # enabled with a zero law: the body receives the command bit for bit
    zero = {"motor_noise.enabled": True, "motor_noise.signal_dependent": 0.0, "motor_noise.constant": 0.0}
    assert np.array_equal(_fields(_run(zero)), deterministic)


def test_seeded_noise_repeats_bit_for_bit_and_reaches_the_body(deterministic):
    on = {"motor_noise.enabled": True, "motor_noise.seed": 4}
    a, b = _run(on), _run(on)
    assert np.array_equal(_fields(a), _fields(b))
    other = _fields(_run({**on, "motor_noise.seed": 5}))
    assert not np.array_equal(_fields(a), other)
    assert not np.array_equal(_fields(a), deterministic)
    # effort of state k+1 = what the body received = command of step k + its noise
    noise = MotorNoise.from_params(on, 0.01)
    for k in range(len(a) - 1):
        assert np.array_equal(a[k + 1].effort, noise(a[k].tau_cmd))
