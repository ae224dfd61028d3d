"""Angle bands and flags shared by RULA and REBA.

Convention (docs/guide/ergonomics.md): a value exactly on a band edge takes the higher score,
the conservative reading ergonomists apply to borderline postures; a flag is raised from
its threshold on (|x| ≥ threshold). Inputs are numpy arrays (or scalars) of degrees.
"""

from __future__ import annotations

import numpy as np


def band(x, edges, scores):
    """``scores[i]`` for ``edges[i-1] <= x < edges[i]`` (``len(scores) == len(edges) + 1``)."""
    idx = np.searchsorted(np.asarray(edges, dtype=float), np.asarray(x, dtype=float), side="right")
    return np.asarray(scores, dtype=int)[idx]


def flag(x, threshold) -> np.ndarray:
    """1 where |x| ≥ threshold, else 0."""
    return (np.abs(np.asarray(x, dtype=float)) >= threshold).astype(int)


def upper_arm_base(flexion):
    """Upper-arm position score (RULA 1993 Fig. 1; REBA 2000 the same): 20° extension to 20°
    flexion 1; more than 20° extension or 20-45° flexion 2; 45-90° 3; 90° or more 4."""
    f = np.asarray(flexion, dtype=float)
    flexed = band(f, (20.0, 45.0, 90.0), (1, 2, 3, 4))
    return np.where(f <= -20.0, 2, flexed)


def lower_arm_base(elbow_flexion):
    """Lower arm: 60-100° flexion 1, otherwise 2 (RULA 1993; REBA 2000). Edges 60 and 100 → 2."""
    e = np.asarray(elbow_flexion, dtype=float)
    return np.where((e > 60.0) & (e < 100.0), 1, 2)


def neutral(x, tolerance):
    """1 where |x| < tolerance: 'neutral', 'upright', 'not in extension'."""
    return (np.abs(np.asarray(x, dtype=float)) < tolerance).astype(int)


def as_int(x) -> np.ndarray:
    return np.asarray(x).astype(int)


def shoulder_raised(a, side: str, cfg) -> np.ndarray:
    """1 where the shoulder girdle is elevated by ``cfg.shoulder_raise_deg`` or more."""
    return flag(np.maximum(np.asarray(a[f"shoulder_raise_{side}"], dtype=float), 0.0), cfg.shoulder_raise_deg)


def abducted(a, side: str, cfg) -> np.ndarray:
    """1 where the upper arm points outward of the trunk's sagittal plane by ``cfg.abduction_deg`` or more."""
    return flag(np.maximum(np.asarray(a[f"upper_arm_abduction_{side}"], dtype=float), 0.0), cfg.abduction_deg)
