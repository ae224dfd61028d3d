"""Series decimated to what a figure can show: the min/max envelope per slice.

A 10-minute run has 60 000 samples per line; an 8-inch figure at 110 dpi is under 900 pixel
columns wide, so most samples of a line fall on the same column and only its extremes there
are visible. Each line keeps, per slice of consecutive samples, the sample of its minimum and
of its maximum (in time order), plus the first and the last sample: at most
:data:`MAX_POINTS` points, peaks and short excursions kept, drawn in a fraction of the time.
"""

from __future__ import annotations

import numpy as np

MAX_POINTS = 4000
"""Points per plotted line at most: two per slice, 2000 slices, more than one per pixel column
of the widest figure here (11 in at 110 dpi: 1210 columns)."""


def envelope_indices(values: np.ndarray, max_points: int = MAX_POINTS) -> np.ndarray:
    """Sorted sample indices of the first and last sample and of the minimum and maximum of
    each of ``max_points // 2`` consecutive equal slices (all samples when there are fewer)."""
    values = np.asarray(values)
    n = len(values)
    slices = max(1, max_points // 2)
    if n <= max_points:
        return np.arange(n)
    size = -(-n // slices)
    whole = n // size
    head = values[: whole * size].reshape(whole, size)
    base = np.arange(whole) * size
    parts = [np.array([0, n - 1]), base + head.argmin(axis=1), base + head.argmax(axis=1)]
    tail = values[whole * size:]
    if len(tail):
        parts.append(whole * size + np.array([tail.argmin(), tail.argmax()]))
    return np.unique(np.concatenate(parts))


def line(x: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of one line reduced to its envelope (:func:`envelope_indices` of ``y``)."""
    idx = envelope_indices(y, max_points)
    return np.asarray(x)[idx], np.asarray(y)[idx]


def points(*coordinates: np.ndarray, max_points: int = MAX_POINTS) -> np.ndarray:
    """Indices of a point cloud (one array per coordinate, same length) keeping every
    coordinate's envelope: the union of :func:`envelope_indices` of each, each with
    ``max_points / len(coordinates)`` points."""
    share = max(2, max_points // max(1, len(coordinates)))
    return np.unique(np.concatenate([envelope_indices(c, share) for c in coordinates]))
