"""RULA (McAtamney & Corlett 1993, Applied Ergonomics 24:91-99), every step, for one side.

Input: body-part angles in degrees (see :mod:`.mapping`, keys documented in
docs/guide/ergonomics.md), vectorised over time. Output: every body-part score, the table
scores, the grand score and the action level, as integer arrays.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from . import tables as tb
from .bands import (
    abducted,
    band,
    flag,
    lower_arm_base,
    neutral,
    shoulder_raised,
    upper_arm_base,
)
from .settings import ErgonomicsSettings

PARTS = ("upper_arm", "lower_arm", "wrist", "wrist_twist", "neck", "trunk", "legs")
TABLE_SCORES = ("posture_a", "posture_b", "muscle_use", "force", "score_c", "score_d")


def force_score(load_kg, static_or_repeated: bool, shock: bool):
    """Force/load score (1993, p. 94): < 2 kg intermittent 0; 2-10 kg intermittent 1;
    2-10 kg static or repeated 2; > 10 kg intermittent 2; > 10 kg static or repeated 3;
    shock or rapid build-up 3. A load below 2 kg scores 0 however it is held."""
    lo, hi = tb.RULA_FORCE_KG
    kg = np.asarray(load_kg, dtype=float)
    held = 1 if static_or_repeated else 0
    s = np.where(kg < lo, 0, np.where(kg < hi, 1 + held, 2 + held))
    return np.full_like(s, 3) if shock else s


def score(a: Mapping[str, np.ndarray], side: str, cfg: ErgonomicsSettings, load_kg,
          static: bool, repeated: bool) -> dict[str, np.ndarray]:
    """RULA of side ``side`` ('r' or 'l') from the body angles ``a``."""
    s = f"_{side}"
    # Step 1: upper arm
    ua = upper_arm_base(a["upper_arm_flexion" + s])
    ua = ua + shoulder_raised(a, side, cfg) + abducted(a, side, cfg)
    ua = np.maximum(ua - (1 if cfg.arm_supported else 0), 1)
    # Step 2: lower arm (+1 working across the midline or out to the side)
    la = lower_arm_base(a["elbow_flexion" + s])
    la = la + np.maximum(np.asarray(a["hand_past_midline_m" + s]) > 0.0,
                         np.asarray(a["hand_out_of_shoulder_m" + s]) >= cfg.out_to_side_m).astype(int)
    # Step 3: wrist (neutral 1; 0-15° 2; 15°+ 3; +1 bent from the midline)
    wf = a["wrist_flexion" + s]
    wr = np.where(neutral(wf, cfg.neutral_deg) == 1, 1, band(np.abs(wf), (15.0,), (2, 3)))
    wr = wr + flag(a["wrist_deviation" + s], cfg.flag_deg)
    # Step 4: wrist twist (mid-range 1, at or near the end of range 2)
    wt = 1 + flag(a["wrist_twist" + s], cfg.wrist_twist_end_deg)
    # Step 9: neck (0-10° 1; 10-20° 2; 20°+ 3; extension 4; +1 twisted, +1 side-bending)
    nf = np.asarray(a["neck_flexion"], dtype=float)
    nk = np.where(nf <= -cfg.neutral_deg, 4, band(nf, (10.0, 20.0), (1, 2, 3)))
    nk = nk + flag(a["neck_twist"], cfg.flag_deg) + flag(a["neck_side_bend"], cfg.flag_deg)
    # Step 10: trunk (erect 1; 0-20° 2; 20-60° 3; 60°+ 4; extension 2; +1 twisted, +1 side-bending)
    tf = np.asarray(a["trunk_flexion"], dtype=float)
    tr = np.where(neutral(tf, cfg.neutral_deg) == 1, 1, np.where(tf < 0, 2, band(tf, (20.0, 60.0), (2, 3, 4))))
    tr = tr + flag(a["trunk_twist"], cfg.flag_deg) + flag(a["trunk_side_bend"], cfg.flag_deg)
    # Step 11: legs (supported and balanced 1, otherwise 2)
    lg = np.where(np.asarray(a["foot_share_min"], dtype=float) >= cfg.balanced_fraction, 1, 2)

    pa = tb.RULA_TABLE_A[tb.clamp_index(ua, 6), tb.clamp_index(la, 3), tb.clamp_index(wr, 4), tb.clamp_index(wt, 2)]
    pb = tb.RULA_TABLE_B[tb.clamp_index(nk, 6), tb.clamp_index(tr, 6), tb.clamp_index(lg, 2)]
    muscle = 1 if (static or repeated) else 0
    force = force_score(load_kg, static or repeated, cfg.shock)
    c = pa + muscle + force
    d = pb + muscle + force
    final = tb.RULA_TABLE_C[tb.clamp_index(c, 8), tb.clamp_index(d, 7)]
    shape = np.broadcast(ua, pa, force).shape
    out = {"upper_arm": ua, "lower_arm": la, "wrist": wr, "wrist_twist": wt, "neck": nk, "trunk": tr, "legs": lg,
           "posture_a": pa, "posture_b": pb, "muscle_use": np.full(shape, muscle), "force": force,
           "score_c": c, "score_d": d, "final": final, "action_level": action_level(final)}
    return {k: np.broadcast_to(np.asarray(v, dtype=int), shape).copy() for k, v in out.items()}


def action_level(final):
    """RULA action level 1-4 of a grand score (1-2 → 1, 3-4 → 2, 5-6 → 3, 7 → 4)."""
    return band(final, (3, 5, 7), (1, 2, 3, 4))


def action_text(level: int) -> str:
    return next(t for _, _, lev, t in tb.RULA_ACTION_LEVELS if lev == int(level))
