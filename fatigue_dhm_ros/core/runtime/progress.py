"""Run progress and health, as ``launch`` prints it and physics reports it on /diagnostics.

Pure functions of counters: steps done of total, wall time, messages dropped, and the
last torque command against the fatigued bounds (a bound binds where |τ| reaches it
within ``tolerance``, the constrained controller's ``bound_tolerance``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..model import names

PROGRESS_PERIOD_S = 5.0
"""Wall seconds between two progress lines of a running graph."""


@dataclass(frozen=True)
class Progress:
    done: int          # steps done
    total: int         # steps of the run
    dt: float          # s per step
    wall: float        # s since step 0

    @property
    def rate(self) -> float:
        """Steps per wall second."""
        return self.done / self.wall if self.wall > 0 else 0.0

    @property
    def real_time_factor(self) -> float:
        return self.rate * self.dt

    @property
    def left_s(self) -> float | None:
        """Wall seconds left at the current rate (None before the first step)."""
        return (self.total - self.done) / self.rate if self.rate > 0 else None

    def line(self) -> str:
        left = self.left_s
        eta = "?" if left is None else f"{int(left // 60)} min {left % 60:02.0f} s"
        pct = 100 * self.done / max(self.total, 1)
        return (f"t = {self.done * self.dt:.2f} s of {self.total * self.dt:.2f} s ({pct:.0f} %), "
                f"{self.rate:.0f} steps/s, {self.real_time_factor:.2f}x real time, {eta} left")


LINE_PATTERN = re.compile(r"t = (?P<done>[0-9.]+) s of (?P<total>[0-9.]+) s \(")
"""What a reader of the physics log finds in :meth:`Progress.line` (``launch``'s progress bar)."""


def parse_line(text: str) -> tuple[float, float] | None:
    """(sim s done, sim s of the run) of a log line holding a :meth:`Progress.line`, else None."""
    m = LINE_PATTERN.search(text)
    return (float(m["done"]), float(m["total"])) if m else None


def binding_bounds(tau: np.ndarray, bounds: np.ndarray, tolerance: float = 1e-3) -> list[str]:
    """'coordinate:positive|negative' for every fatigued bound (joint × direction, N·m ≥ 0)
    the torque (36,) reaches within ``tolerance``."""
    tau = np.asarray(tau, float)
    bounds = np.asarray(bounds, float).reshape(len(tau), 2)
    out = []
    for i, name in enumerate(names.COORDINATES):
        if tau[i] >= bounds[i, 0] - tolerance and tau[i] > 0:
            out.append(f"{name}:positive")
        elif tau[i] <= -(bounds[i, 1] - tolerance) and tau[i] < 0:
            out.append(f"{name}:negative")
    return out


def status_values(p: Progress, dropped: dict[str, int], binding: list[str]) -> dict[str, str]:
    """The key/values of the physics node's /diagnostics status."""
    return {
        "sim_time_s": f"{p.done * p.dt:.3f}", "steps": str(p.done), "steps_total": str(p.total),
        "steps_per_s": f"{p.rate:.1f}", "real_time_factor": f"{p.real_time_factor:.3f}",
        "binding_fatigued_bounds": ", ".join(binding) or "none",
        "messages_dropped": str(sum(dropped.values())),
        **{f"dropped {topic}": str(n) for topic, n in sorted(dropped.items()) if n},
    }
