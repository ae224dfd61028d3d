"""The published score tables of RULA, REBA and the EN 1005-4 zones, as data, in one place.

Sources:

- RULA: McAtamney L, Corlett EN (1993) "RULA: a survey method for the investigation of
  work-related upper limb disorders", Applied Ergonomics 24(2):91-99 — Table 1 (Table A,
  group A posture score), Table 2 (Table B), Figure 6 / Table 3 (grand score, Table C),
  action levels p. 95-96; force/load scores p. 94. The same tables as printed on the
  RULA employee assessment worksheet (e.g. scribd.com/document/36693774), checked cell by
  cell against its rows for Table A and Table B.
- REBA: Hignett S, McAtamney L (2000) "Rapid Entire Body Assessment (REBA)", Applied
  Ergonomics 31(2):201-205 — Table A (neck × trunk × legs), Table B (upper arm × lower arm
  × wrist), Table C, risk levels; the same values as the REBA employee assessment
  worksheet (scribd.com/document/731952909), checked cell by cell for Tables A, B and C.
- EN 1005-4:2005+A1:2008 "Safety of machinery — Human physical performance — Part 4:
  Evaluation of working postures and movements in relation to machinery", upper-arm
  elevation and trunk side-bend/twist evaluation as applied in Dassault DELMIA's posture
  monitor ("Fault Monitor" help page, help-3dexperience…/mht-t-Fault_Monitor.htm):
  0-20° acceptable; 20-60° acceptable below 2 movements/min, conditionally acceptable at
  2/min or more; above 60° not acceptable; trunk side-bend or twist ≥ 10°: conditionally
  acceptable below 2/min, not acceptable at 2/min or more. The standard's own text could
  not be read (see docs/guide/ergonomics.md: "what is not verified").
"""

from __future__ import annotations

import numpy as np

# --------------------------------------------------------------------------- RULA

RULA_TABLE_A = np.array([
    # [upper arm 1..6][lower arm 1..3][wrist 1..4][wrist twist 1..2]
    [[[1, 2], [2, 2], [2, 3], [3, 3]], [[2, 2], [2, 2], [3, 3], [3, 3]], [[2, 3], [3, 3], [3, 3], [4, 4]]],
    [[[2, 3], [3, 3], [3, 4], [4, 4]], [[3, 3], [3, 3], [3, 4], [4, 4]], [[3, 4], [4, 4], [4, 4], [5, 5]]],
    [[[3, 3], [4, 4], [4, 4], [5, 5]], [[3, 4], [4, 4], [4, 4], [5, 5]], [[4, 4], [4, 4], [4, 5], [5, 5]]],
    [[[4, 4], [4, 4], [4, 5], [5, 5]], [[4, 4], [4, 4], [4, 5], [5, 5]], [[4, 4], [4, 5], [5, 5], [6, 6]]],
    [[[5, 5], [5, 5], [5, 6], [6, 7]], [[5, 6], [6, 6], [6, 7], [7, 7]], [[6, 6], [6, 7], [7, 7], [7, 8]]],
    [[[7, 7], [7, 7], [7, 8], [8, 9]], [[8, 8], [8, 8], [8, 9], [9, 9]], [[9, 9], [9, 9], [9, 9], [9, 9]]],
], dtype=int)
"""RULA Table A (McAtamney & Corlett 1993, Table 1): posture score A."""

RULA_TABLE_B = np.array([
    # [neck 1..6][trunk 1..6][legs 1..2]
    [[1, 3], [2, 3], [3, 4], [5, 5], [6, 6], [7, 7]],
    [[2, 3], [2, 3], [4, 5], [5, 5], [6, 7], [7, 7]],
    [[3, 3], [3, 4], [4, 5], [5, 6], [6, 7], [7, 7]],
    [[5, 5], [5, 6], [6, 7], [7, 7], [7, 7], [8, 8]],
    [[7, 7], [7, 7], [7, 8], [8, 8], [8, 8], [8, 8]],
    [[8, 8], [8, 8], [8, 8], [8, 9], [9, 9], [9, 9]],
], dtype=int)
"""RULA Table B (McAtamney & Corlett 1993, Table 2): posture score B."""

RULA_TABLE_C = np.array([
    # [score C 1..8+][score D 1..7+]
    [1, 2, 3, 3, 4, 5, 5],
    [2, 2, 3, 4, 4, 5, 5],
    [3, 3, 3, 4, 4, 5, 6],
    [3, 3, 3, 4, 5, 6, 6],
    [4, 4, 4, 5, 6, 7, 7],
    [4, 4, 5, 6, 6, 7, 7],
    [5, 5, 6, 6, 7, 7, 7],
    [5, 5, 6, 7, 7, 7, 7],
], dtype=int)
"""RULA Table C (McAtamney & Corlett 1993, Figure 6): the grand score; rows beyond 8 and
columns beyond 7 use the last row/column ("8+", "7+")."""

RULA_ACTION_LEVELS = (
    (1, 2, 1, "acceptable if not maintained or repeated for long periods"),
    (3, 4, 2, "further investigation is needed and changes may be required"),
    (5, 6, 3, "investigation and changes are required soon"),
    (7, 7, 4, "investigation and changes are required immediately"),
)
"""(lowest grand score, highest, action level, meaning) — McAtamney & Corlett 1993, p. 95-96."""

# --------------------------------------------------------------------------- REBA

REBA_TABLE_A = np.array([
    # [neck 1..3][trunk 1..5][legs 1..4]
    [[1, 2, 3, 4], [2, 3, 4, 5], [2, 4, 5, 6], [3, 5, 6, 7], [4, 6, 7, 8]],
    [[1, 2, 3, 4], [3, 4, 5, 6], [4, 5, 6, 7], [5, 6, 7, 8], [6, 7, 8, 9]],
    [[3, 3, 5, 6], [4, 5, 6, 7], [5, 6, 7, 8], [6, 7, 8, 9], [7, 8, 9, 9]],
], dtype=int)
"""REBA Table A (Hignett & McAtamney 2000): posture score of neck, trunk and legs."""

REBA_TABLE_B = np.array([
    # [upper arm 1..6][lower arm 1..2][wrist 1..3]
    [[1, 2, 2], [1, 2, 3]],
    [[1, 2, 3], [2, 3, 4]],
    [[3, 4, 5], [4, 5, 5]],
    [[4, 5, 5], [5, 6, 7]],
    [[6, 7, 8], [7, 8, 8]],
    [[7, 8, 8], [8, 9, 9]],
], dtype=int)
"""REBA Table B (Hignett & McAtamney 2000): posture score of upper arm, lower arm and wrist."""

REBA_TABLE_C = np.array([
    # [score A 1..12][score B 1..12]
    [1, 1, 1, 2, 3, 3, 4, 5, 6, 7, 7, 7],
    [1, 2, 2, 3, 4, 4, 5, 6, 6, 7, 7, 8],
    [2, 3, 3, 3, 4, 5, 6, 7, 7, 8, 8, 8],
    [3, 4, 4, 4, 5, 6, 7, 8, 8, 9, 9, 9],
    [4, 4, 4, 5, 6, 7, 8, 8, 9, 9, 9, 9],
    [6, 6, 6, 7, 8, 8, 9, 9, 10, 10, 10, 10],
    [7, 7, 7, 8, 9, 9, 9, 10, 10, 11, 11, 11],
    [8, 8, 8, 9, 10, 10, 10, 10, 10, 11, 11, 11],
    [9, 9, 9, 10, 10, 10, 11, 11, 11, 12, 12, 12],
    [10, 10, 10, 11, 11, 11, 11, 12, 12, 12, 12, 12],
    [11, 11, 11, 11, 12, 12, 12, 12, 12, 12, 12, 12],
    [12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12, 12],
], dtype=int)
"""REBA Table C (Hignett & McAtamney 2000): score C from score A (rows) and score B (columns)."""

REBA_RISK_LEVELS = (
    (1, 1, 0, "negligible", "none necessary"),
    (2, 3, 1, "low", "may be necessary"),
    (4, 7, 2, "medium", "necessary"),
    (8, 10, 3, "high", "necessary soon"),
    (11, 15, 4, "very high", "necessary now"),
)
"""(lowest REBA score, highest, action level, risk, action) — Hignett & McAtamney 2000."""

REBA_COUPLING = {"good": 0, "fair": 1, "poor": 2, "unacceptable": 3}
"""REBA coupling score (Hignett & McAtamney 2000): good (well-fitting handle, mid-range power
grip) 0, fair (acceptable but not ideal hand hold) 1, poor (not acceptable but possible) 2,
unacceptable (awkward, unsafe grip, no handles) 3."""

# --------------------------------------------------------------------------- load bands

RULA_FORCE_KG = (2.0, 10.0)
"""RULA force/load bands, kg: < 2 intermittent 0; 2-10 intermittent 1; 2-10 static or
repeated 2, > 10 intermittent 2; > 10 static or repeated, or shock, 3 (1993, p. 94)."""

REBA_LOAD_KG = (5.0, 10.0)
"""REBA load/force bands, kg: < 5 → 0; 5-10 → 1; > 10 → 2; +1 for shock or rapid build-up."""

RULA_REPEATED_PER_MIN = 4.0
"""RULA muscle use: +1 if the posture is mainly static (held > 1 min) or the action is
repeated 4 times a minute or more (1993, p. 94); REBA's activity score uses the same
'> 4 per minute' for repeated small-range actions and '> 1 min' for static body parts."""
STATIC_HOLD_S = 60.0

# --------------------------------------------------------------------------- EN 1005-4

EN1005_ZONES = ("acceptable", "conditionally acceptable", "not acceptable")
EN1005_UPPER_ARM_DEG = (20.0, 60.0)
"""Upper-arm elevation zone edges, degrees: 0-20, 20-60, > 60."""
EN1005_TRUNK_DEG = 10.0
"""Trunk side-bend or twist 'clearly visible' from 10°."""
EN1005_FREQUENCY_PER_MIN = 2.0
"""Movement frequency that makes zone 2 (and a visible trunk bend/twist) worse."""

# --------------------------------------------------------------------------- ISO 11226 (static postures)

ISO11226_SOURCE = ("ISO 11226:2000 (NBN ISO 11226) as reproduced on ergonomiesite.be/iso11226 "
                   "(http://www.ergonomiesite.be/iso11226/, Dutch, read 2026-12-18): tables 'Romp' and 'Hoofd'")
"""Where the ISO 11226 numbers below were read. The standard's own text (and INSHT 2015, §7.1,
which reproduces it) was not readable; docs/guide/ergonomics.md ("EN 1005-4: what was read")."""

ISO11226_TRUNK_DEG = (20.0, 60.0)
"""Trunk inclination (hip joint to C7 against the vertical, from the reference posture):
'0 – 20° OK'; '20 – 60°' limited by the holding time; '> 60° niet aanvaardbaar' (not acceptable);
'< 0° (extensie) OK, mits volledige steun' (extension acceptable only with full trunk support)."""
ISO11226_TRUNK_HOLD_S = ((20.0, 240.0), (30.0, 195.0), (40.0, 150.0), (50.0, 105.0), (60.0, 60.0))
"""Maximum acceptable holding time of a trunk inclination, (degrees, seconds): '20° : max. 4 minuten',
'30° : max. 3'15', '40° : max. 2'30', '50° : max. 1'45', '60° : max. 1''. The points lie on a
straight line (−45 s per 10°), so linear interpolation between them reproduces every one."""

ISO11226_HEAD_DEG = (25.0, 85.0)
"""Head inclination (eye corner to ear lobe against the vertical, from the reference posture):
'0 – 25° OK'; '25 – 85°' limited by the holding time; '> 85° niet aanvaardbaar'; extension
acceptable only with full support, as for the trunk."""
ISO11226_HEAD_HOLD_S = ((25.0, 480.0), (35.0, 410.0), (45.0, 340.0), (55.0, 270.0), (65.0, 200.0),
                        (75.0, 130.0), (85.0, 60.0))
"""Maximum acceptable holding time of a head inclination, (degrees, seconds): '25° : max. 8minuten',
'35° : max. 6'50', '45° : max. 5'40', '55° : max. 4'30', '65° : max. 3'20', '75° : max. 2″10'
(read as 2 min 10 s, the only reading on the line through its neighbours), '85° : max. 1''
(−70 s per 10°)."""

ISO11226_NECK_DEG = (0.0, 25.0)
"""Neck flexion (head against the trunk): '< 0° (extensie) niet aanvaardbaar', '0 – 25° OK',
'> 25 niet aanvaardbaar'; no holding time."""


def clamp_index(score, size: int):
    """0-based table index of a 1-based score, clamped into the table ("8+" rows)."""
    return np.clip(np.asarray(score, dtype=int), 1, size) - 1
