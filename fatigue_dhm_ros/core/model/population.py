"""Operators of a population: body size from ANSUR II, strength and fatigability between subjects.

An :class:`Operator` is sex, stature, body mass and two between-subject factors; its
:meth:`Operator.overrides` turn a base scenario into that operator's scenario through
parameters every stage already reads (``human.*``, ``strength.scale``,
``fatigue.groups.<group>.F|R``), so a run of a sampled operator is an ordinary scenario.

Sources of the numbers (each again next to its constant):

- Body size: ANSUR II public data (US Army 2012; Gordon et al. 2014, NATICK/TR-15/007),
  unweighted sample statistics of ``ANSUR II MALE/FEMALE Public.csv``
  (shared/research/tasks-variability-population.md §3): per sex a bivariate normal on
  stature and log body mass with the published means, SDs and correlation.
- Strength between subjects: per coordinate a log-normal factor on Γ_max. Where Harbo et
  al. (2012) give a regression for the coordinate, its CV is the regression's residual SD
  over the mean, per sex (18-28 %; core/model/between_subject.py). Elsewhere the CV of isometric
  MVC torque in a homogeneous group of 73 untrained young men, 18.9 % (Stebbings et al.
  2014, Muscle Nerve 49:879, knee extensors; Harbo 2012: age, height and mass explain only
  25 % (men) and 31 % (women) of strength variance, so most of the spread is not captured by
  the body-size scaling the strength model applies; Benfica et al. 2018, Braz J Phys Ther
  22:355, find CVs of 20.1-30 % over 14 muscle groups in mixed samples).
- Fatigability between subjects: the spread of endurance times. Scaling both 3CC rates
  F and R of a unit by c divides every endurance time at a constant load by c exactly
  (ET = −ln(1 − R(1−TL)/(F·TL))/R, REFERENCES.md §1) and keeps the residual-capacity
  floor F/(F+R); so an operator's endurance factor e = 1/c of a 3CC group is drawn
  log-normal with mean 1 and the published between-subject CV of endurance time at a fixed
  %MVC: knee and elbow per sex (Maughan et al. 1986; Hunter et al. 2004), the other groups
  ``endurance_cv``, by default the mean of those four CVs, 33.3 % (core/model/between_subject.py).

One standard normal draw per operator sets every strength factor (each with its group's
CV), another every endurance factor: strength across groups is fully correlated within a
person (an assumption), strength and endurance independent.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Mapping

import numpy as np

from ..config.params import ParameterError
from . import names
from .anthropometry import ANSUR_II_PRESETS, MASS_RANGE_KG, STATURE_RANGE_M
from .between_subject import ENDURANCE_CV_OF, ENDURANCE_CV_POOLED, STRENGTH_CV_OF
from .fatigue import DEFAULT_GROUPS

# ANSUR II public data, unweighted (research note §3): n, stature mean/SD mm, mass mean/SD kg,
# r(stature, log mass).
ANSUR_II = {
    "male": {"n": 4082, "stature_mm": (1756.0, 69.0), "mass_kg": (85.5, 14.2), "r_log": 0.47},
    "female": {"n": 1986, "stature_mm": (1629.0, 64.0), "mass_kg": (67.8, 11.0), "r_log": 0.54},
}
STRENGTH_CV = 0.189     # Stebbings et al. 2014, Muscle Nerve 49:879 (isometric MVC torque, 73 men)
ENDURANCE_CV = round(ENDURANCE_CV_POOLED, 3)   # 0.333: Maughan 1986, Hunter 2004 (core/model/between_subject.py)
SEX_CHOICES = ("male", "female", "both")


def lognormal_params(mean: float, sd: float) -> tuple[float, float]:
    """(μ, σ) of log X for a log-normal X with the given mean and SD."""
    s2 = math.log1p((sd / mean) ** 2)
    return math.log(mean) - 0.5 * s2, math.sqrt(s2)


def stature_log_mass(sex: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean (stature m, log mass) and covariance of ANSUR II's ``sex``: the mass's log-normal
    (μ, σ) reproduce the published mean and SD of mass, the correlation is r(stature, log mass)."""
    a = ANSUR_II[sex]
    mu_s, sd_s = a["stature_mm"][0] / 1000.0, a["stature_mm"][1] / 1000.0
    mu_m, sd_m = lognormal_params(*a["mass_kg"])
    r = a["r_log"]
    cov = np.array([[sd_s * sd_s, r * sd_s * sd_m], [r * sd_s * sd_m, sd_m * sd_m]])
    return np.array([mu_s, mu_m]), cov


@dataclass(frozen=True)
class Operator:
    """One operator: the inputs of a run that make it this person."""

    id: str
    sex: str
    stature: float              # m
    mass: float                 # kg
    strength_scale: float = 1.0  # multiplies Γ_max of every coordinate without its own entry below
    endurance_scale: float = 1.0  # multiplies every endurance time of a 3CC group without its own entry
    preset: str = ""            # ANSUR II preset name when the operator is one
    resampled: int = 0          # draws rejected outside the model's range before this one
    # per coordinate base name (both sides) / per 3CC group: the factor at that group's CV
    strength_scale_of: dict = field(default_factory=dict, hash=False)
    endurance_scale_of: dict = field(default_factory=dict, hash=False)

    def strength_factor(self, coordinate: str) -> float:
        """The factor on Γ_max of ``coordinate`` (a coordinate name, either side)."""
        return self.strength_scale_of.get(names.base_name(coordinate), self.strength_scale)

    def endurance_factor(self, group: str) -> float:
        """The factor on every endurance time of 3CC ``group`` (F and R divided by it)."""
        return self.endurance_scale_of.get(group, self.endurance_scale)

    def as_dict(self) -> dict:
        return asdict(self)

    def overrides(self, base: Mapping) -> dict:
        """Flat parameters that make ``base`` this operator's scenario."""
        out: dict = {}
        if self.preset:
            out["human.preset"] = self.preset
        else:
            out.update({"human.stature": self.stature, "human.mass": self.mass, "human.sex": self.sex})
        out["strength.scale"] = float(base.get("strength.scale", 1.0))
        for c in names.COORDINATES:
            key = f"strength.scale_of.{c}"
            out[key] = float(base.get(key, 1.0)) * self.strength_factor(c)
        for g, (F0, R0, _r) in DEFAULT_GROUPS.items():
            e = self.endurance_factor(g)
            out[f"fatigue.groups.{g}.F"] = float(base.get(f"fatigue.groups.{g}.F", F0)) / e
            out[f"fatigue.groups.{g}.R"] = float(base.get(f"fatigue.groups.{g}.R", R0)) / e
        return out


def apply_operator(base: Mapping, op: Operator) -> dict:
    """``base`` flat parameters with the operator's body, strength and fatigability."""
    flat = {k: v for k, v in base.items() if k not in ("human.preset", "human.stature", "human.mass", "human.sex")}
    flat.update(op.overrides(base))
    return flat


def _check_cv(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and 0.0 <= value <= 1.0):
        raise ParameterError(f"{name} must be a number in [0, 1], got {value!r}")
    return float(value)


def _factor(z: float, cv: float) -> float:
    """Log-normal factor of mean 1 and coefficient of variation ``cv`` at standard normal ``z``."""
    _, s = lognormal_params(1.0, cv)
    return math.exp(s * z - 0.5 * s * s)


def sex_of(i: int, sex: str) -> str:
    """The sex of operator ``i`` of a sample of ``sex`` ("both": men at even i, women at odd i)."""
    if sex != "both":
        return sex
    return "male" if i % 2 == 0 else "female"


def sample(n: int, sex: str = "both", seed: int = 0, strength_cv: float = STRENGTH_CV,
           endurance_cv: float = ENDURANCE_CV, group_cvs: bool = True) -> tuple[list[Operator], int]:
    """``n`` operators and the number of draws resampled because they left the model's range.

    ``strength_cv`` / ``endurance_cv``: the CVs of the coordinates / 3CC groups without a
    published CV of their own (core/model/between_subject.py), of all of them when ``group_cvs`` is
    false.

    Operator i uses its own generator seeded with (seed, i): the first n operators of a
    larger sample are the same, and the same seed gives the same sample. ``sex`` "both":
    balanced, the sexes alternate (:func:`sex_of`: even i male, odd i female), so n operators
    hold ceil(n/2) men and floor(n/2) women (an odd n: one man more), every prefix of the sample
    is as balanced as it can be, and operator i of "both" is operator i of its sex's own sample
    (the same body, strength and fatigability). (Until issue 23 each operator's sex was a
    seeded coin toss: n = 8 could give 7 men and 1 woman.) A (stature, mass) draw outside
    ``STATURE_RANGE_M`` × ``MASS_RANGE_KG`` (core/model/anthropometry.py) is drawn again.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError(f"number of operators must be an integer >= 1, got {n!r}")
    if sex not in SEX_CHOICES:
        raise ParameterError(f"sex must be one of {', '.join(SEX_CHOICES)}, got {sex!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    strength_cv = _check_cv("strength_cv", strength_cv)
    endurance_cv = _check_cv("endurance_cv", endurance_cv)
    ops, total_resampled = [], 0
    for i in range(n):
        rng = np.random.default_rng([seed, i])
        who = sex_of(i, sex)
        mean, cov = stature_log_mass(who)
        chol = np.linalg.cholesky(cov)
        resampled = 0
        while True:
            stature, log_mass = mean + chol @ rng.standard_normal(2)
            mass = math.exp(log_mass)
            if STATURE_RANGE_M[0] <= stature <= STATURE_RANGE_M[1] and MASS_RANGE_KG[0] <= mass <= MASS_RANGE_KG[1]:
                break
            resampled += 1
        z_strength, z_endurance = rng.standard_normal(2)
        strength_of = {c: round(_factor(z_strength, cv), 4) for (c, s), cv in STRENGTH_CV_OF.items()
                       if s == who} if group_cvs else {}
        endurance_of = {g: round(_factor(z_endurance, cv), 4) for (g, s), cv in ENDURANCE_CV_OF.items()
                        if s == who} if group_cvs else {}
        total_resampled += resampled
        ops.append(Operator(f"op{i:03d}", who, round(float(stature), 4), round(mass, 2),
                            round(_factor(z_strength, strength_cv), 4), round(_factor(z_endurance, endurance_cv), 4),
                            "", resampled, strength_of, endurance_of))
    return ops, total_resampled


def presets(which=None) -> list[Operator]:
    """The ANSUR II percentile presets (core/model/anthropometry.py) as operators of average strength
    and fatigability; ``which``: names, default all six."""
    which = list(ANSUR_II_PRESETS) if which is None else list(which)
    out = []
    for name in which:
        if name not in ANSUR_II_PRESETS:
            raise ParameterError(f"unknown preset {name!r} (presets: {', '.join(ANSUR_II_PRESETS)})")
        stature, mass, _breadth, sex = ANSUR_II_PRESETS[name]
        out.append(Operator(name, sex, stature, mass, preset=name))
    return out
