"""core.decimate: plotted lines keep every slice's extremes, in time order, within the point budget."""
import numpy as np

from fatigue_dhm_ros.core.analysis import decimate


def test_short_series_are_kept_whole():
    np.testing.assert_array_equal(decimate.envelope_indices(np.arange(10.0), 20), np.arange(10))


def test_envelope_keeps_extremes_and_spikes_within_budget():
    rng = np.random.default_rng(3)
    t = np.arange(60_000) * 0.01
    y = np.sin(t) + 0.01 * rng.normal(size=t.size)
    y[12_345] = 9.0                         # a one-sample spike
    y[40_001] = -7.0
    x2, y2 = decimate.line(t, y)
    assert len(y2) <= decimate.MAX_POINTS + 2
    assert np.all(np.diff(x2) > 0)          # time order
    assert y2.max() == 9.0 and y2.min() == -7.0
    assert x2[0] == t[0] and x2[-1] == t[-1]
    # every slice of 30 samples (60 000 / 2000) has its own min and max among the kept points
    size = -(-len(y) // (decimate.MAX_POINTS // 2))
    idx = decimate.envelope_indices(y)
    for start in (0, 300 * size, 1999 * size):
        sl = y[start:start + size]
        kept = y[idx[(idx >= start) & (idx < start + size)]]
        assert kept.max() == sl.max() and kept.min() == sl.min()


def test_uneven_tail_and_point_clouds():
    y = np.r_[np.zeros(4001), 5.0]          # the last sample in a partial slice
    idx = decimate.envelope_indices(y, 1000)
    assert idx[-1] == 4001 and len(idx) <= 1000 + 4
    a, b = np.cos(np.arange(9000.0)), np.r_[np.zeros(8999), 3.0]
    cloud = decimate.points(a, b, max_points=400)
    assert b[cloud].max() == 3.0 and a[cloud].max() == a.max() and a[cloud].min() == a.min()
