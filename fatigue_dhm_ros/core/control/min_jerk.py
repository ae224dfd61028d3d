"""Minimum-jerk point-to-point paths (Flash & Hogan 1985, J Neurosci 5:1688).

The path from rest at ``p0`` to rest at ``p1`` in ``T`` s that minimises the integrated
squared jerk is, with s = t / T,

    p(t) = p0 + (p1 − p0) (10 s³ − 15 s⁴ + 6 s⁵)
    v(t) = (p1 − p0) (30 s² − 60 s³ + 30 s⁴) / T
    a(t) = (p1 − p0) (60 s − 180 s² + 120 s³) / T²

clamped to p0 before t = 0 and to p1 after t = T (velocity and acceleration zero there).
Flash & Hogan derived it for planar reaching and found it matches the straight, bell-shaped
velocity profiles of unconstrained point-to-point arm movements. :func:`min_jerk_rotation`
applies the same time law to the angle of the relative rotation (a geodesic on SO(3)).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def min_jerk_scale(t: float, duration: float) -> tuple[float, float, float]:
    """(s, ds/dt, d²s/dt²) of the minimum-jerk time law, s from 0 at t ≤ 0 to 1 at t ≥ duration."""
    if duration <= 0.0:
        raise ValueError(f"minimum-jerk duration must be > 0 s, got {duration}")
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    if t >= duration:
        return 1.0, 0.0, 0.0
    s = t / duration
    s2 = s * s
    return (s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
            s2 * (30.0 - 60.0 * s + 30.0 * s2) / duration,
            s * (60.0 - 180.0 * s + 120.0 * s2) / duration ** 2)


def min_jerk(p0, p1, duration: float, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration at ``t`` of the minimum-jerk path p0 -> p1 (any shape)."""
    p0 = np.asarray(p0, dtype=float)
    d = np.asarray(p1, dtype=float) - p0
    s, ds, dds = min_jerk_scale(t, duration)
    return p0 + s * d, ds * d, dds * d


def min_jerk_rotation(R0, R1, duration: float, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotation, angular velocity and angular acceleration (world frame) at ``t`` of the
    minimum-jerk rotation R0 -> R1 about the fixed axis of R1 R0ᵀ."""
    R0 = np.asarray(R0, dtype=float)
    w = pin.log3(np.asarray(R1, dtype=float) @ R0.T)      # world-frame rotation vector
    s, ds, dds = min_jerk_scale(t, duration)
    return pin.exp3(s * w) @ R0, ds * w, dds * w
