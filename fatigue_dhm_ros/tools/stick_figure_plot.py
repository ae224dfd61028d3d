"""The stick-figure picture of the report: nominal against fatigued posture, front and side views.

World axes of the model: x forward (the operator faces +x), y to the operator's left, z up.
Front view: y horizontal (the operator's left on the right of the picture, as seen from in
front), z up; side view (from the operator's right): x horizontal, z up. Equal scales.
"""

from __future__ import annotations

import numpy as np

from ..core.analysis.stick_figure import figure_pair, posture_samples
from .ergonomics_plots import _plt

STYLES = (("nominal", "tab:blue", 1.0), ("fatigued", "tab:red", 0.9))


def stick_figure(human, times, q, base, task_state=None, title: str = ""):
    """A matplotlib figure of the two postures (core/analysis/stick_figure.py picks the samples)."""
    plt = _plt()
    i0, i1, what = posture_samples(np.asarray(times, dtype=float), task_state)
    pair = figure_pair(human, q, base, i0, i1)
    fig, axes = plt.subplots(1, 2, figsize=(9, 5.2), constrained_layout=True)
    for ax, (h, label) in zip(axes, ((1, "front view (y: the operator's left →)"), (0, "side view (x: forward →)"))):
        for (name, color, width), seg in zip(STYLES, pair):
            for k, (a, b) in enumerate(seg):
                ax.plot([a[h], b[h]], [a[2], b[2]], color=color, lw=2.2 * width, solid_capstyle="round",
                        label=name if k == 0 else None)
            joints = seg.reshape(-1, 3)
            ax.scatter(joints[:, h], joints[:, 2], s=6, color=color)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"{'yx'[h == 0]} (m, world)")
        ax.set_ylabel("z (m)")
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower right")
    t = np.asarray(times, dtype=float)
    fig.suptitle(f"{title + ': ' if title else ''}nominal (t = {t[i0]:.2f} s) against fatigued (t = {t[i1]:.2f} s)",
                 fontsize=10)
    return fig, what
