"""Signal-dependent motor noise on the joint torques the body receives (prefix ``motor_noise``).

The law, per coordinate i and control step k (τ_i(k) the controller's command):

    ε_i(k) = σ_i(k) · x_i(k),   σ_i(k) = k_s · |τ_i(k)| + σ0_i
    x_i(k+1) = a · x_i(k) + sqrt(1 − a²) · w_i(k),   a = exp(−dt / T),   w ~ N(0, 1) i.i.d.

x is a first-order low-pass (Ornstein-Uhlenbeck) process scaled to unit variance, so at
a held command the torque noise has exactly the standard deviation σ(τ) of the law and
the autocorrelation exp(−|Δt|/T) of a muscle-like filter; the body receives τ + ε.

Sources and choices:
- SD growing linearly with the control signal: Harris & Wolpert 1998 (Nature 394:780);
  a roughly constant coefficient of variation of voluntary force over a wide range, and
  none under electrical stimulation (the noise comes from the voluntary drive): Jones,
  Hamilton & Wolpert 2002 (J Neurophysiol 88:1533). Signal-dependent plus constant noise
  on the command: van Beers, Haggard & Wolpert 2004 (J Neurophysiol 91:1050).
- ``signal_dependent`` default 0.103: the coefficient Fischer et al. 2021 (Sci Rep,
  doi 10.1038/s41598-021-93760-1) took from van Beers et al. 2004 for normalised per-DOF
  commands of an arm model; here it multiplies the commanded joint torque.
- ``constant`` default 0.05 N·m per coordinate: a small floor so that a joint with zero
  command is not noise-free (van Beers 2004's constant term). Fischer et al.'s constant
  0.185 is in normalised activation units and has no torque equivalent without the
  joint's maximum; this value is a choice (unverified), set it per joint with
  ``constant_of.<coordinate>``.
- ``time_constant`` default 0.04 s: the order of muscle activation/deactivation time
  constants (Thelen 2003 / OpenSim Thelen2003Muscle: 0.015 s activation, 0.05 s
  deactivation); a choice inside that range.
- Seeded (``seed``): numpy's PCG64 generator, so a run with noise repeats bit for bit.
  Off by default (``enabled: false``): then the torque is passed through untouched.

A caution (PLoS Comput Biol, doi 10.1371/journal.pcbi.1008707): much measured force
variability is not motor noise; this module implements the command-noise law above and
nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..config.params import ParameterError, ParamReader
from ..model import names

PREFIX = "motor_noise"


@dataclass(frozen=True)
class MotorNoiseConfig:
    """Parameters of :class:`MotorNoise` (prefix ``motor_noise``)."""

    enabled: bool = False
    seed: int = 0
    signal_dependent: float = 0.103        # Fischer et al. 2021 after van Beers et al. 2004
    constant: tuple = (0.05,) * len(names.COORDINATES)   # N·m, a choice (see module doc)
    time_constant: float = 0.04            # s, muscle-like (Thelen 2003 range)
    coordinates: tuple = field(default=(True,) * len(names.COORDINATES))

    @classmethod
    def from_params(cls, flat: Mapping) -> "MotorNoiseConfig":
        rd = ParamReader(flat, PREFIX)
        for key in flat:
            if key.startswith(PREFIX + ".constant_of.") and key.split(".", 2)[2] not in names.COORDINATES:
                raise ParameterError(f"unknown parameter '{key}': not a coordinate name")
        base = rd.number("constant", 0.05, minimum=0.0)
        constant = tuple(rd.number(f"constant_of.{c}", base, minimum=0.0) for c in names.COORDINATES)
        wanted = rd.strings("coordinates", ["all"])
        if wanted != ["all"]:
            for c in wanted:
                if c not in names.COORDINATES:
                    raise ParameterError(f"parameter '{rd.key('coordinates')}': unknown coordinate '{c}'")
        mask = tuple(wanted == ["all"] or c in wanted for c in names.COORDINATES)
        config = cls(
            enabled=rd.boolean("enabled", False),
            seed=rd.integer("seed", 0, minimum=0),
            signal_dependent=rd.number("signal_dependent", 0.103, minimum=0.0),
            constant=constant,
            time_constant=rd.number("time_constant", 0.04, minimum=0.0, exclusive_minimum=True),
            coordinates=mask,
        )
        rd.check_no_unknown()
        return config

    def stored_params(self) -> dict:
        """The flat ``motor_noise.*`` parameters that rebuild this configuration (for a bag)."""
        out = {f"{PREFIX}.enabled": self.enabled, f"{PREFIX}.seed": self.seed,
               f"{PREFIX}.signal_dependent": self.signal_dependent,
               f"{PREFIX}.time_constant": self.time_constant,
               f"{PREFIX}.coordinates": [c for c, m in zip(names.COORDINATES, self.coordinates) if m]}
        for c, v in zip(names.COORDINATES, self.constant):
            out[f"{PREFIX}.constant_of.{c}"] = v
        return out


class MotorNoise:
    """Adds the filtered signal-dependent noise to one torque command per control step."""

    def __init__(self, config: MotorNoiseConfig, dt: float):
        self.config = config
        self.dt = float(dt)
        self.a = math.exp(-self.dt / config.time_constant)
        self.b = math.sqrt(1.0 - self.a * self.a)
        self.mask = np.array(config.coordinates, bool)
        self.constant = np.where(self.mask, np.array(config.constant, float), 0.0)
        self.gain = np.where(self.mask, config.signal_dependent, 0.0)
        self.rng = np.random.Generator(np.random.PCG64(config.seed))
        self.x = self.rng.standard_normal(len(names.COORDINATES))   # stationary start

    @classmethod
    def from_params(cls, flat: Mapping, dt: float) -> "MotorNoise | None":
        """The noise of a run, or None when ``motor_noise.enabled`` is false (the default)."""
        cfg = MotorNoiseConfig.from_params(flat)
        return cls(cfg, dt) if cfg.enabled else None

    def sd(self, tau_cmd) -> np.ndarray:
        """σ(τ) per coordinate, N·m: the law's standard deviation at command ``tau_cmd``."""
        return self.gain * np.abs(np.asarray(tau_cmd, float)) + self.constant

    def __call__(self, tau_cmd) -> np.ndarray:
        """τ + ε for this step; advances the filter by one step."""
        tau = np.asarray(tau_cmd, float)
        noisy = tau + self.sd(tau) * self.x
        self.x = self.a * self.x + self.b * self.rng.standard_normal(self.x.shape[0])
        return noisy
