"""Population envelopes over task cycles: early and late cycles of every run, time-normalised.

For a study whose base scenario has a ``task`` (core/control/task_plan.py), each run's compact
signals carry the /dhm/task_state rows of their samples (``task_state``, fatigue_dhm_ros/study/runner.py).
Per run, the cycles are cut by core/analysis/task_analysis.py (:func:`segment_cycles`), the early
and late ones picked by :func:`early_late_cycles` (the first and last ``n`` complete cycles
after the first, which starts from the initial posture), each resampled on 0-100 % of its
duration (:func:`normalised`, 101 points) and averaged: one early and one late curve per
run. The envelope is the 5th/50th/95th percentile of those curves over the runs, at each %
of the cycle: the joint angle and the moment (τ_cmd) of every coordinate and the hand path
(grip point, world frame). Runs stop at different times (the task's stop criterion), so
"late" is each run's own last cycles.

At matched exertion (:func:`exertion_cycle_envelopes`): in runs with the Borg CR-10 proxy
(signals ``exertion``, core/model/exertion.py), per run the cycle compared at Borg 2 and at Borg 8
is the one the single-run analysis compares (core/analysis/task_analysis.py
:func:`matched_exertion_cycles`: the complete cycle during which the level is first reached,
or the last complete one before it; cycle 0, from the initial posture, is left out as for
early and late: a level reached in it is compared on cycle 1), time-normalised the same way; the bands are over the
runs that reach Borg 8 (so both levels are compared on the same operators), and the runs
that do not are counted.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from ..model import names
from .task_analysis import (
    NORMALISED_POINTS,
    early_late_cycles,
    matched_exertion_cycles,
    normalised,
    segment_cycles,
)

PERCENTILES = (5, 50, 95)
SIGNALS = {"angle": "q", "moment": "tau_cmd", "hand": "hand"}
"""Envelope -> compact signal (fatigue_dhm_ros/study/runner.py signals.npz) it is computed from."""
EXERTION_LEVELS = (2.0, 8.0)
"""Borg CR-10 levels of the matched-exertion envelopes: "weak" and the protocols' stop (core/model/exertion.py)."""
UNITS = {"angle": "rad", "moment": "N m (torque command)", "hand": "m, grip_r, world frame"}


def level_key(level: float) -> str:
    return f"borg_{level:g}"


def run_cycle_means(signals: Mapping[str, np.ndarray], n: int, skip: int = 1) -> dict[str, Any] | None:
    """Per-run early/late cycle means: {"early"|"late": {"cycles": [...], angle, moment, hand:
    (points, ...)}}, None when the run has no task state or too few complete cycles."""
    ts = signals.get("task_state")
    if ts is None or len(ts) < 2:
        return None
    segments = segment_cycles(signals["time"], ts)
    early, late = early_late_cycles(segments, n=n, skip=skip)
    if not early:
        return None
    out: dict[str, Any] = {}
    for label, picked in (("early", early), ("late", late)):
        entry: dict[str, Any] = {"cycles": [segments[i]["cycle"] for i in picked]}
        for key, sig in SIGNALS.items():
            curves = [normalised(signals[sig], segments[i]["i0"], segments[i]["i1"]) for i in picked]
            entry[key] = np.mean(curves, axis=0)
        out[label] = entry
    return out


def _bands(curves: Sequence[np.ndarray]) -> dict[str, np.ndarray]:
    p = np.percentile(np.stack(curves), PERCENTILES, axis=0)
    return {f"p{q}": p[i] for i, q in enumerate(PERCENTILES)}


def run_exertion_cycles(signals: Mapping[str, np.ndarray], levels: Sequence[float] = EXERTION_LEVELS,
                        skip: int = 1) -> dict[str, Any] | None:
    """Per run, at each Borg level: {level key: {"cycle", "reached_s", angle, moment, hand:
    (points, ...)} or None (not reached)}; None when the run has no task state or no exertion."""
    ts, borg = signals.get("task_state"), signals.get("exertion")
    if ts is None or borg is None or len(ts) < 2 or len(borg) != len(ts):
        return None
    t = np.asarray(signals["time"], dtype=float)
    segments = segment_cycles(t, ts)
    complete = [seg for seg in segments if seg["complete"]]
    exact = dict(zip(np.asarray(signals.get("exertion_levels", ()), dtype=float).tolist(),
                     np.asarray(signals.get("exertion_reached_s", ()), dtype=float).tolist()))
    out: dict[str, Any] = {}
    for level, m in matched_exertion_cycles(segments, borg, levels, skip).items():
        if m is None:
            out[level_key(level)] = None
            continue
        seg = complete[m["position"]]
        curves = {key: normalised(signals[sig], seg["i0"], seg["i1"]) for key, sig in SIGNALS.items()}
        reached = exact.get(float(level), float(t[m["reached_index"]]))   # at the control rate where stored
        out[level_key(level)] = {"cycle": m["cycle"], "reached_s": reached, **curves}
    return out


def exertion_cycle_envelopes(signals: Sequence[Mapping[str, np.ndarray]],
                             levels: Sequence[float] = EXERTION_LEVELS, skip: int = 1) -> dict[str, Any]:
    """Percentile bands over the runs that reach every level of their cycle at each level
    ({} when no run has exertion and cycles): {"percent", "levels", "runs", "runs_without_exertion",
    "runs_not_reaching", level key: {"cycles", "reached_s": per run, angle|moment|hand: bands}}."""
    per_run = [run_exertion_cycles(s, levels, skip) for s in signals]
    have = [m for m in per_run if m is not None]
    if not have:
        return {}
    keys = [level_key(lv) for lv in levels]
    reach = [m for m in have if all(m[k] is not None for k in keys)]
    out: dict[str, Any] = {"percent": np.linspace(0.0, 100.0, NORMALISED_POINTS), "levels": list(levels),
                           "runs": len(reach), "runs_without_exertion": len(per_run) - len(have),
                           "runs_not_reaching": len(have) - len(reach)}
    if not reach:
        return out
    for k in keys:
        out[k] = {"cycles": [m[k]["cycle"] for m in reach], "reached_s": [m[k]["reached_s"] for m in reach],
                  **{key: _bands([m[k][key] for m in reach]) for key in SIGNALS}}
    return out


def cycle_envelopes(signals: Sequence[Mapping[str, np.ndarray]], n: int = 10, skip: int = 1) -> dict[str, Any]:
    """Percentile bands over the runs of their early and late cycle means ({} when no run has
    cycles): {"percent": (P,), "runs", "runs_without_cycles", "early"|"late": {"cycles":
    [[cycle numbers] per run], angle|moment|hand: {"p5","p50","p95"}: (P, ...)}}."""
    means = [run_cycle_means(s, n, skip) for s in signals]
    have = [m for m in means if m is not None]
    if not have:
        return {}
    out: dict[str, Any] = {"percent": np.linspace(0.0, 100.0, NORMALISED_POINTS), "runs": len(have),
                           "runs_without_cycles": len(means) - len(have), "n": n, "skip": skip}
    for label in ("early", "late"):
        entry: dict[str, Any] = {"cycles": [m[label]["cycles"] for m in have]}
        for key in SIGNALS:
            entry[key] = _bands([m[label][key] for m in have])
        out[label] = entry
    return out


def cycle_envelope_json(env: Mapping[str, Any]) -> dict[str, Any]:
    """The cycle envelopes as the JSON of summary.json ``envelopes.cycles``."""
    if not env:
        return {}
    out: dict[str, Any] = {
        "runs": env["runs"], "runs_without_cycles": env["runs_without_cycles"],
        "percent": np.round(env["percent"], 6).tolist(),
        "over": (f"runs: per run the mean of its first (early) and last (late) {env['n']} complete cycles after "
                 f"the first {env['skip']}, each on 0-100 % of its duration; then percentiles over the runs"),
        "units": dict(UNITS), "n": env["n"]}
    for label in ("early", "late"):
        e = env[label]
        out[label] = {"cycles": e["cycles"], "angle": _per_coord(e["angle"]), "moment": _per_coord(e["moment"]),
                      "hand": _per_axis(e["hand"])}
    return out


def _per_coord(b):
    return {c: {k: np.round(v[:, i], 6).tolist() for k, v in b.items()} for i, c in enumerate(names.COORDINATES)}


def _per_axis(b):
    return {ax: {k: np.round(v[:, i], 6).tolist() for k, v in b.items()} for i, ax in enumerate("xyz")}


def exertion_envelope_json(env: Mapping[str, Any]) -> dict[str, Any]:
    """The matched-exertion envelopes as the JSON of summary.json ``envelopes.exertion_cycles``."""
    if not env:
        return {}
    keys = [level_key(lv) for lv in env["levels"]]
    out: dict[str, Any] = {
        "runs": env["runs"], "runs_without_exertion": env["runs_without_exertion"],
        "runs_not_reaching": env["runs_not_reaching"], "levels": env["levels"],
        "percent": np.round(env["percent"], 6).tolist(),
        "over": ("runs that reach every level: per run the complete cycle during which its smoothed Borg CR-10 "
                 "first reaches the level (or the last complete one before it; cycle 0, from the initial "
                 "posture, is left out: a level reached in it is compared on cycle 1), on 0-100 % of its "
                 "duration; then percentiles over the runs"),
        "units": dict(UNITS)}
    for k in keys:
        if k in env:
            e = env[k]
            out[k] = {"cycles": e["cycles"], "reached_s": [round(x, 6) for x in e["reached_s"]],
                      "angle": _per_coord(e["angle"]), "moment": _per_coord(e["moment"]), "hand": _per_axis(e["hand"])}
    return out


def envelopes_from_json(doc: Mapping[str, Any], labels: Sequence[str]) -> dict[str, Any]:
    """summary.json's ``envelopes.cycles`` or ``envelopes.exertion_cycles`` back as the arrays
    of :func:`cycle_envelopes` (the study report draws them with tools/study_plots.py); only
    the ``labels`` present ({} when none is)."""
    present = [lb for lb in labels if isinstance(doc.get(lb), Mapping)]
    if not present:
        return {}
    out: dict[str, Any] = {"percent": np.asarray(doc["percent"], dtype=float), "runs": doc["runs"],
                           "n": doc.get("n"), "levels": doc.get("levels")}
    for lb in present:
        e = doc[lb]
        out[lb] = {key: {p: np.stack([np.asarray(e[key][c][p], dtype=float) for c in cols], axis=1)
                         for p in ("p5", "p50", "p95")}
                   for key, cols in (("angle", names.COORDINATES), ("moment", names.COORDINATES), ("hand", "xyz"))}
    return out


def cycle_envelope_arrays(env: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The cycle envelopes as flat arrays for envelopes.npz (``cycle_percent``,
    ``cycle_<early|late>_<angle|moment|hand>_<p5|p50|p95>``)."""
    if not env:
        return {}
    out = {"cycle_percent": np.asarray(env["percent"])}
    for label in ("early", "late"):
        for key in SIGNALS:
            for p, v in env[label][key].items():
                out[f"cycle_{label}_{key}_{p}"] = np.asarray(v)
    return out


def exertion_envelope_arrays(env: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The matched-exertion envelopes as flat arrays for envelopes.npz
    (``exertion_cycle_<borg_2|borg_8>_<angle|moment|hand>_<p5|p50|p95>``)."""
    out = {}
    for k in (level_key(lv) for lv in env.get("levels", ())):
        for key in SIGNALS if k in env else ():
            for p, v in env[k][key].items():
                out[f"exertion_cycle_{k}_{key}_{p}"] = np.asarray(v)
    return out
