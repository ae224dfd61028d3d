"""The fatigue compensations of a repetitive reaching task, late against early cycles of one run.

Fuller et al. 2009 (J Electromyogr Kinesiol 19:1043) report, after repetitive pointing at
shoulder height to Borg 8, shoulder (girdle) elevation, a lower average shoulder
abduction (humerothoracic elevation) and a shift of the centre of mass towards the
non-reaching arm (their numbers were not found in searchable text: the signs only,
shared reading in docs/reference/study-format.md). Dupuis et al. 2021 (PLoS One 16:e0249403) find
the same girdle and humerothoracic signs after a shoulder fatigue protocol and more trunk
motion (increased trunk flexion and rotation); the fourth sign here, a larger range of
trunk motion per cycle, is that reading.

Per run, from its stored signals (fatigue_dhm_ros/study/runner.py ``signals.npz``: ``time``, ``q``, ``base``,
``com``, ``task_state``): the cycles are cut by core/analysis/task_analysis.py ``segment_cycles``,
the early and late ones picked by ``early_late_cycles`` (the first and last ``n`` complete
cycles after cycle 0), and each measure is the mean over the late cycles minus the mean over
the early ones:

- ``girdle_elevation_deg``: cycle-mean ``sc_elevation_<side>`` (Fuller's sign: > 0);
- ``humerothoracic_elevation_deg``: cycle-mean humerothoracic elevation
  (core/analysis/task_analysis.py ``humeral_elevation``; Fuller's sign: < 0);
- ``com_lateral_mm``: cycle-mean whole-body CoM towards the non-reaching arm (world +y
  for a right-arm task, −y for a left one; Fuller's sign: > 0);
- ``trunk_range_deg``: the mean of the per-cycle ranges of ``lumbar_extension``,
  ``lumbar_bending`` and ``lumbar_rotation`` (sign: > 0, more trunk motion).

A run *shows* a compensation when its change has that sign and is at least
:data:`MIN_CHANGE` in size (a choice: about the repeatability of optical motion capture of
joint angles, 1°, and of a CoM position, 5 mm; smaller changes are not counted).
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any, Mapping, Sequence

import numpy as np

from ..model import names
from .task_analysis import early_late_cycles, humeral_elevation, segment_cycles

COMPENSATIONS = (
    # key, label, unit, Fuller's sign
    ("girdle_elevation_deg", "shoulder-girdle elevation", "°", +1),
    ("humerothoracic_elevation_deg", "humerothoracic elevation", "°", -1),
    ("com_lateral_mm", "CoM shift towards the non-reaching arm", "mm", +1),
    ("trunk_range_deg", "trunk range of motion per cycle", "°", +1),
)
MIN_CHANGE = {"girdle_elevation_deg": 1.0, "humerothoracic_elevation_deg": 1.0, "com_lateral_mm": 5.0,
              "trunk_range_deg": 1.0}
"""Smallest change that counts as showing the compensation (module doc)."""
TRUNK = ("lumbar_extension", "lumbar_bending", "lumbar_rotation")


def reaching_side(params: Mapping[str, Any]) -> str | None:
    """'r' or 'l': the side of the frames the controller's tasks move (None: both or neither)."""
    frames = [v for k, v in params.items() if k.startswith("controller.tasks.") and k.endswith(".frame")]
    sides = {f[-1] for f in frames if isinstance(f, str) and f[-2:] in ("_r", "_l")}
    return sides.pop() if len(sides) == 1 else None


def run_compensations(signals: Mapping[str, np.ndarray], params: Mapping[str, Any], human,
                      n: int = 10) -> dict[str, Any] | None:
    """The four changes of one run (module doc) and the cycles compared; None for a run
    without a task, a reaching side, or three complete cycles."""
    side = reaching_side(params)
    if side is None or "task_state" not in signals or len(signals["time"]) < 2:
        return None
    t = np.asarray(signals["time"], dtype=float)
    segs = segment_cycles(t, signals["task_state"])
    early, late = early_late_cycles(segs, n)
    if not early:
        return None
    q = np.asarray(signals["q"], dtype=float)

    def change(per_cycle: np.ndarray) -> float:
        return float(per_cycle[late].mean() - per_cycle[early].mean())

    def cycle_means(x: np.ndarray) -> np.ndarray:
        return np.array([x[s["i0"]:s["i1"]].mean(axis=0) for s in segs])

    run = SimpleNamespace(times=t, q=q, base=np.asarray(signals["base"], dtype=float))
    lateral = 1.0 if side == "r" else -1.0
    trunk = [names.COORDINATES.index(c) for c in TRUNK]
    trunk_range = np.array([np.ptp(q[s["i0"]:s["i1"], trunk], axis=0).mean() for s in segs])
    return {
        "side": side, "early_cycles": [segs[i]["cycle"] for i in early],
        "late_cycles": [segs[i]["cycle"] for i in late],
        "girdle_elevation_deg": change(np.degrees(cycle_means(q[:, names.COORDINATES.index(f"sc_elevation_{side}")]))),
        "humerothoracic_elevation_deg": change(np.degrees(cycle_means(humeral_elevation(run, human, side)))),
        "com_lateral_mm": change(1000.0 * lateral * cycle_means(np.asarray(signals["com"], dtype=float)[:, 1])),
        "trunk_range_deg": change(np.degrees(trunk_range)),
    }


def shows(comp: Mapping[str, Any], key: str) -> bool:
    sign = next(s for k, _, _, s in COMPENSATIONS if k == key)
    return comp[key] * sign >= MIN_CHANGE[key]


def compensation_shares(per_run: Sequence[Mapping[str, Any] | None]) -> dict[str, Any]:
    """Per compensation: runs with it measured, the share that show it, the median change."""
    measured = [c for c in per_run if c is not None]
    out: dict[str, Any] = {"runs": len(measured), "min_change": dict(MIN_CHANGE)}
    for key, label, unit, sign in COMPENSATIONS:
        vals = np.array([c[key] for c in measured])
        out[key] = {"label": label, "unit": unit, "fuller_sign": "+" if sign > 0 else "-",
                    "share_showing": float(np.mean([shows(c, key) for c in measured])) if measured else None,
                    "median_change": float(np.median(vals)) if len(vals) else None}
    return out
