"""EN 1005-4 zones: upper-arm elevation and trunk side-bend/twist against movement frequency.

Zones 0 acceptable, 1 conditionally acceptable, 2 not acceptable (tables.EN1005_ZONES), as
applied in DELMIA's posture monitor (see tables.py for the source and what is not verified):

- upper-arm elevation (angle between the upper arm and the vertical): < 20° acceptable;
  20-60° acceptable below 2 movements/min, conditionally acceptable at 2/min or more;
  > 60° not acceptable;
- trunk side-bend or twist: < 10° acceptable; ≥ 10° conditionally acceptable below 2/min,
  not acceptable at 2/min or more.
"""

from __future__ import annotations

import numpy as np

from . import tables as tb
from .bands import band


def upper_arm_zone(elevation_deg, frequency_per_min: float) -> np.ndarray:
    lo, hi = tb.EN1005_UPPER_ARM_DEG
    mid = 1 if frequency_per_min >= tb.EN1005_FREQUENCY_PER_MIN else 0
    return band(elevation_deg, (lo, hi), (0, mid, 2))


def trunk_zone(side_bend_deg, twist_deg, frequency_per_min: float) -> np.ndarray:
    worst = np.maximum(np.abs(np.asarray(side_bend_deg, dtype=float)), np.abs(np.asarray(twist_deg, dtype=float)))
    visible = 2 if frequency_per_min >= tb.EN1005_FREQUENCY_PER_MIN else 1
    return band(worst, (tb.EN1005_TRUNK_DEG,), (0, visible))


def score(a, frequency_per_min: float) -> dict[str, np.ndarray]:
    """Zones per step: ``upper_arm_r``, ``upper_arm_l``, ``trunk`` and the worst of them, ``overall``."""
    out = {f"upper_arm_{s}": upper_arm_zone(a[f"upper_arm_elevation_world_{s}"], frequency_per_min)
           for s in ("r", "l")}
    out["trunk"] = trunk_zone(a["trunk_side_bend"], a["trunk_twist"], frequency_per_min)
    out["overall"] = np.maximum.reduce([out["upper_arm_r"], out["upper_arm_l"], out["trunk"]])
    return out


def zone_name(z: int) -> str:
    return tb.EN1005_ZONES[int(z)]
