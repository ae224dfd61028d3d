"""Perceived exertion: a Borg CR-10 proxy from the 3CC state, and the exertion stop.

The model has no perception; the proxy is the effort relative to what is left:

    B_raw(k) = 10 · max_u min(1, TL_u(k) / (1 − M_F,u(k)))

over the rated units u (``fatigue.exertion.units``, default all) that fatigue
(core/model/fatigue_units.py), TL_u their target load (fraction of
the unfatigued maximum) and 1 − M_F,u their residual capacity, so TL_u / (1 − M_F,u) is the
load as a fraction of the *current* maximum. Rationale and sources:

- Borg's CR-10 is a ratio scale anchored at 10 = maximal exertion (Borg 1982, Med Sci Sports
  Exerc 14:377; Borg 1990, Scand J Work Environ Health 16 suppl 1:55): for fresh muscle,
  CR-10 ratings of isometric efforts grow about linearly with %MVC, anchored at 0 at rest
  and 10 at the MVC (Pincivero, Coelho & Erikson 2000, J Sports Med Phys Fitness 40:319,
  quadriceps, 30 subjects: 1.87 at 10 %, 2.43 at 20 %, 3.5 at 30 %, 3.97 at 40 %, 4.73 at
  50 % MVC; the shoulder RPE of Brookham, Moreton & Dickerson 2008, Work 31:417, correlates
  with %MVF, r = 0.81), so 10 · TL is the rested rating;
- as the muscle fatigues the same load is rated higher, in step with the fall of the MVC:
  ratings of perceived fatigue fall linearly with the MVC decline (Whittaker, Sonne & Potvin
  2019, J Electromyogr Kinesiol 47:88), and the Borg rating of isometric shoulder elevation
  at 30 % MVC rises with the trapezius' EMG fatigue signs (Hummel et al. 2005, Eur J Appl
  Physiol 95:321). Dividing by the 3CC's residual capacity makes the rating reach 10 at the
  3CC's task failure (TL = 1 − M_F, Frey-Law, Looft & Heitsman 2012), where the subject can
  no longer hold the load;
- the most exerted unit sets the rating: a subject rates the region's worst sensation. The
  region is a choice of the scenario: the Fuller/Côté protocols rate the working limb
  ("fatigue ... introduced to the upper limb region as indicated by ratings of perceived
  exertion", Fuller 2011, PhD thesis, McGill), so config/fuller_reaching.yaml rates the right
  arm's units; rating every unit lets the stance's ankle units set the early rating there
  (left dorsiflexors at TL ≈ 0.15).

Departures: fresh subjects rate low efforts higher than 10 · %MVC (1.87 at 10 % MVC in
Pincivero et al. 2000, the proxy 1.0) and the shoulder's curve was not measured; central
factors (pain, motivation) are not modelled, so the proxy's Borg 8 means "80 % of the
current maximum", no more.

Smoothing. TL follows the desired torque step by step and peaks at the turns of a reach; a
subject rates over seconds. The published value is the raw proxy through a first-order
low-pass, B(k) = B(k−1) + (1 − e^{−dt/T}) (B_raw(k) − B(k−1)), B(−1) = 0 (rested), with
T = ``fatigue.exertion.smoothing`` = 2 s: one cycle of the Fuller task (two 1 s movements),
so the stop does not fire on one step's peak. T = 0 publishes the raw proxy.

The /dhm/exertion payload (names.EXERTION_FIELDS): ``borg`` (smoothed), ``borg_raw``,
``limiting_unit`` (index of the unit with the largest raw ratio, into the unit order of
/dhm/fatigue_units and the bag metadata ``unit``).
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

BORG_MAX = 10.0
"""Borg CR-10: 10 = maximal exertion (the proxy's cap; Borg 1982)."""
EXERTION_SMOOTHING_S = 2.0
"""Default time constant of the proxy's low-pass (s): one cycle of the Fuller task."""
EXERTION_STOP_BORG = 8.0
"""Default exertion stop: Borg CR-10 = 8, the stop rule of Fuller et al. 2009 and the Côté-lab
protocols (core/control/task_plan.py)."""
BORG_LEVELS = (2.0, 5.0, 8.0)
"""Levels at which the analysis compares cycles (core/analysis/task_analysis.py): CR-10 "weak",
"strong", and the stop."""


def exertion_on(flat: Mapping) -> bool:
    """Whether a run publishes /dhm/exertion and /dhm/fatigue_units: ``fatigue.exertion.enabled``,
    or a task whose stop criterion is ``exertion`` (validated values; read raw here so the node
    graph and the stages decide alike)."""
    return flat.get("fatigue.exertion.enabled") is True or flat.get("task.stop.criterion") == "exertion"


class Exertion:
    """The Borg CR-10 proxy of the module doc, updated once per step."""

    def __init__(self, dt: float, smoothing: float, active):
        """``active`` (n_units,) bool: the units that count (those that fatigue)."""
        self.alpha = 1.0 if smoothing <= 0.0 else -math.expm1(-float(dt) / float(smoothing))
        self.active = np.asarray(active, bool)
        self.borg = 0.0

    def update(self, unit_load, unit_capacity) -> np.ndarray:
        """(3,) borg, borg_raw, limiting_unit after a step with unit TL (n,) and 1 − M_F (n,)."""
        tl = np.asarray(unit_load, float)
        cap = np.asarray(unit_capacity, float)
        ratio = np.where(self.active, np.minimum(tl / np.maximum(cap, 1e-12), 1.0), 0.0)
        limiting = int(np.argmax(ratio))
        raw = BORG_MAX * float(ratio[limiting])
        self.borg += self.alpha * (raw - self.borg)
        return np.array([self.borg, raw, float(limiting)])


def first_reaching(borg: np.ndarray, levels=BORG_LEVELS) -> dict[float, int | None]:
    """{level: first sample index at which ``borg`` >= level, None if never}."""
    b = np.asarray(borg, float)
    out: dict[float, int | None] = {}
    for level in levels:
        hit = np.flatnonzero(b >= level)
        out[float(level)] = int(hit[0]) if hit.size else None
    return out
