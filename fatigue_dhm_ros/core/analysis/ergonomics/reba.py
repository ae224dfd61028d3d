"""REBA (Hignett & McAtamney 2000, Applied Ergonomics 31:201-205), every step, for one side.

Group A (neck, trunk, legs) is the whole body's; group B (upper arm, lower arm, wrist)
is scored for the arm of ``side``. Inputs as for :mod:`.rula`.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from . import tables as tb
from .bands import (
    abducted,
    as_int,
    band,
    flag,
    lower_arm_base,
    neutral,
    shoulder_raised,
    upper_arm_base,
)
from .settings import ErgonomicsSettings

PARTS = ("neck", "trunk", "legs", "upper_arm", "lower_arm", "wrist")
TABLE_SCORES = ("posture_a", "load", "score_a", "posture_b", "coupling", "score_b", "table_c", "activity")


def load_score(load_kg, shock: bool):
    """Load/force (2000): < 5 kg 0; 5-10 kg 1; > 10 kg 2; +1 for shock or rapid build-up."""
    lo, hi = tb.REBA_LOAD_KG
    return band(load_kg, (lo, hi), (0, 1, 2)) + (1 if shock else 0)


def score(a: Mapping[str, np.ndarray], side: str, cfg: ErgonomicsSettings, load_kg,
          static: bool, repeated: bool) -> dict[str, np.ndarray]:
    """REBA with the arm of ``side`` ('r' or 'l') from the body angles ``a``."""
    s = f"_{side}"
    twist_or_bend = lambda t, b: np.maximum(flag(t, cfg.flag_deg), flag(b, cfg.flag_deg))  # noqa: E731
    # Neck: 0-20° flexion 1; > 20° flexion or extension 2; +1 twisted or side flexed
    nf = np.asarray(a["neck_flexion"], dtype=float)
    nk = np.where(nf <= -cfg.neutral_deg, 2, band(nf, (20.0,), (1, 2)))
    nk = nk + twist_or_bend(a["neck_twist"], a["neck_side_bend"])
    # Trunk: upright 1; 0-20° flexion or extension 2; 20-60° flexion or > 20° extension 3;
    # > 60° flexion 4; +1 twisted or side flexed
    tf = np.asarray(a["trunk_flexion"], dtype=float)
    flexed = band(tf, (20.0, 60.0), (2, 3, 4))
    extended = band(-tf, (20.0,), (2, 3))
    tr = np.where(neutral(tf, cfg.neutral_deg) == 1, 1, np.where(tf < 0, extended, flexed))
    tr = tr + twist_or_bend(a["trunk_twist"], a["trunk_side_bend"])
    # Legs: bilateral weight bearing 1, unilateral or unstable 2; +1 knees 30-60°, +2 > 60°
    lg = np.where(np.asarray(a["foot_share_min"], dtype=float) >= cfg.support_fraction, 1, 2)
    lg = lg + band(a["knee_flexion"], (30.0, 60.0), (0, 1, 2))
    # Upper arm: as RULA; +1 abducted or rotated, +1 shoulder raised, -1 supported
    ua = upper_arm_base(a["upper_arm_flexion" + s])
    ua = ua + np.maximum(abducted(a, side, cfg), flag(a["upper_arm_rotation" + s], cfg.arm_rotation_deg))
    ua = ua + shoulder_raised(a, side, cfg)
    ua = np.maximum(ua - (1 if cfg.arm_supported else 0), 1)
    # Lower arm: 60-100° 1, otherwise 2
    la = lower_arm_base(a["elbow_flexion" + s])
    # Wrist: 0-15° flexion/extension 1; > 15° 2; +1 deviated or twisted
    wr = band(np.abs(a["wrist_flexion" + s]), (15.0,), (1, 2))
    wr = wr + np.maximum(flag(a["wrist_deviation" + s], cfg.flag_deg), flag(a["wrist_twist" + s],
                                                                            cfg.wrist_twist_end_deg))

    pa = tb.REBA_TABLE_A[tb.clamp_index(nk, 3), tb.clamp_index(tr, 5), tb.clamp_index(lg, 4)]
    load = load_score(load_kg, cfg.shock)
    sa = pa + load
    pb = tb.REBA_TABLE_B[tb.clamp_index(ua, 6), tb.clamp_index(la, 2), tb.clamp_index(wr, 3)]
    coupling = tb.REBA_COUPLING[cfg.coupling]
    sb = pb + coupling
    tc = tb.REBA_TABLE_C[tb.clamp_index(sa, 12), tb.clamp_index(sb, 12)]
    activity = int(static) + int(repeated) + int(cfg.rapid_changes)
    final = tc + activity
    shape = np.broadcast(ua, pa, load).shape
    out = {"neck": nk, "trunk": tr, "legs": lg, "upper_arm": ua, "lower_arm": la, "wrist": wr,
           "posture_a": pa, "load": load, "score_a": sa, "posture_b": pb, "coupling": np.full(shape, coupling),
           "score_b": sb, "table_c": tc, "activity": np.full(shape, activity), "final": final,
           "action_level": action_level(final)}
    return {k: np.broadcast_to(as_int(v), shape).copy() for k, v in out.items()}


def action_level(final):
    """REBA action level 0-4 (1 → 0 negligible, 2-3 → 1 low, 4-7 → 2 medium, 8-10 → 3 high, 11+ → 4 very high)."""
    return band(final, (2, 4, 8, 11), (0, 1, 2, 3, 4))


def risk(level: int) -> str:
    return next(r for _, _, lev, r, _ in tb.REBA_RISK_LEVELS if lev == int(level))


def action_text(level: int) -> str:
    """The action of an action level ('none necessary' ... 'necessary now'), tables.REBA_RISK_LEVELS."""
    return next(a for _, _, lev, _, a in tb.REBA_RISK_LEVELS if lev == int(level))
