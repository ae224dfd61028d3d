"""ISO 11226 static postures: trunk and head inclination against their maximum holding time,
neck flexion against its zone (the rule EN 1005-4 refers to for static postures).

Scored only where the project knows the posture is static (``TaskFactors.static``: the run has
no task cycles and lasts more than a minute, or ``ergonomics.static = true``). Zones as for
EN 1005-4 (tables.EN1005_ZONES): 0 acceptable, 1 acceptable for the time held so far, 2 not
acceptable. Numbers: tables.ISO11226_* (source tables.ISO11226_SOURCE).

- trunk inclination (``trunk_flexion``, the thorax axis against the vertical): up to 20°
  acceptable; 20-60° (both edges included, as the source lists '20° : max. 4 minuten' and
  '60° : max. 1'') acceptable while the time held in that band is within the maximum holding
  time at the current angle, then not acceptable; above 60° not acceptable;
- head inclination (``head_inclination``, the head axis against the vertical): the same with
  25° / 85° and the head's holding times;
- extension of either (beyond ``neutral_deg``, the observer's resolution) is acceptable only
  with full support, which the model does not have: not acceptable;
- neck flexion (``neck_flexion``, head against the trunk): 0-25° acceptable, extension beyond
  ``neutral_deg`` or more than 25° not acceptable; no holding time.

The time held is the time since the angle last entered the time-limited band (contiguous
steps inside it); it is compared with the limit at the current angle.
"""

from __future__ import annotations

import numpy as np

from . import tables as tb

PARTS = ("trunk", "head", "neck", "overall")


def max_holding_time_s(angle_deg, points) -> np.ndarray:
    """Maximum acceptable holding time (s) at an inclination: ``inf`` below the first tabulated
    angle, linear between the tabulated (angle, seconds) points, 0 above the last one."""
    x = np.asarray(angle_deg, dtype=float)
    deg, sec = (np.array(c, dtype=float) for c in zip(*points))
    return np.where(x < deg[0], np.inf, np.where(x > deg[-1], 0.0, np.interp(x, deg, sec)))


def held_s(inside, times) -> np.ndarray:
    """Per step, the time since the contiguous stretch of ``inside`` steps containing it began
    (0 outside, and at the first step of a stretch)."""
    inside = np.asarray(inside, dtype=bool)
    t = np.asarray(times, dtype=float)
    start = np.maximum.accumulate(np.where(inside & ~np.r_[False, inside[:-1]], np.arange(len(t)), 0))
    return np.where(inside, t - t[start], 0.0)


def inclination_zone(angle_deg, times, band, points, neutral_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """(zone per step, time held in the limited band) of a trunk or head inclination."""
    x = np.asarray(angle_deg, dtype=float)
    lo, hi = band
    limited = (x >= lo) & (x <= hi)
    held = held_s(limited, times)
    zone = np.where(limited, np.where(held > max_holding_time_s(x, points), 2, 1), 0)
    zone = np.where((x > hi) | (x <= -neutral_deg), 2, zone)
    return zone.astype(int), held


def neck_zone(neck_flexion_deg, neutral_deg: float) -> np.ndarray:
    x = np.asarray(neck_flexion_deg, dtype=float)
    return np.where((x > tb.ISO11226_NECK_DEG[1]) | (x <= -neutral_deg), 2, 0).astype(int)


def score(a, times, neutral_deg: float) -> dict[str, np.ndarray]:
    """Zones per step (``trunk``, ``head``, ``neck``, their worst ``overall``) and the time held
    in the limited band (``trunk_held_s``, ``head_held_s``)."""
    trunk, trunk_held = inclination_zone(a["trunk_flexion"], times, tb.ISO11226_TRUNK_DEG,
                                         tb.ISO11226_TRUNK_HOLD_S, neutral_deg)
    head, head_held = inclination_zone(a["head_inclination"], times, tb.ISO11226_HEAD_DEG,
                                       tb.ISO11226_HEAD_HOLD_S, neutral_deg)
    neck = neck_zone(a["neck_flexion"], neutral_deg)
    return {"trunk": trunk, "head": head, "neck": neck, "overall": np.maximum.reduce([trunk, head, neck]),
            "trunk_held_s": trunk_held, "head_held_s": head_held}


def summary(a, times, static: bool, neutral_deg: float) -> dict:
    """The ``iso11226`` entry of an assessment: whether it applies (a static posture), and if so
    the worst zone of each part, the share of steps per zone of ``overall``, the longest hold in
    each limited band and the per-step zones (arrays; run-length encoded in summary.json)."""
    out: dict = {"applies": bool(static), "source": tb.ISO11226_SOURCE}
    if not static:
        out["reason"] = "not a static posture (task cycles, or held 1 min or less): ISO 11226 not applied"
        return out
    sc = score(a, times, neutral_deg)
    n = len(np.asarray(times))
    out["max"] = {p: int(sc[p].max()) for p in PARTS}
    out["max_zone"] = {p: zone_name(out["max"][p]) for p in PARTS}
    out["share"] = {tb.EN1005_ZONES[z]: float(np.count_nonzero(sc["overall"] == z)) / n for z in range(3)}
    out["longest_hold_s"] = {p: float(sc[f"{p}_held_s"].max()) for p in ("trunk", "head")}
    out["steps"] = {p: sc[p] for p in PARTS}
    return out


def zone_name(z: int) -> str:
    return tb.EN1005_ZONES[int(z)]
