"""Maximum voluntary joint torque Γ_max(q, q̇) per coordinate and direction (N·m, ≥ 0).

    Γ_max[i, d] = S[i, d] · max(max(A[i, d](q_i), 0) · max(V[i, d](ω_c), 0), floor)

- S: peak isometric torque of the operator (N·m) at the row's peak angle, built from the
  row's source (core/model/strength_sources.py, one row per coordinate direction):
  Harbo et al. 2012's regression on age, stature, mass and sex at Harbo's test condition
  (isometric: divided by A at the test angle; isokinetic: by V at the test speed and the
  largest A over the test range), or a published value scaled by m·H (Anderson et al.
  2007's normalisation T = C1·m·g·H), women by a published sex ratio, or a ratio of
  another row; times ``strength.scale`` and ``strength.scale_of.<coord>``.
- A(q): angle factor, 1 at the peak angle: Anderson's cos(C2 (θ − C3)), a Gaussian
  exp(-(θ − θ0)² / 2σ²) (RBDL "Gymnast" widths), a table (arm26 elbow, Šarabon knee) or flat.
- V(ω_c): velocity factor, ω_c > 0 concentric (the joint moves in the torque's direction):
  concentric (1 + b ω)/(1 + d ω) — Anderson's T_ω with b, d from C4, C5, or a Hill
  hyperbola from ω_max and T(ω_max/2); eccentric 1 + (E − 1) s/(s + a), s = −ω_c,
  rising from 1 to the plateau E (1.1–1.4 as in RBDL Millard2016TorqueMuscle) with a
  slope ρ times the concentric slope at 0.
- floor: Γ_max never drops below ``strength.floor`` (default 0.1) × S anywhere (outside
  the fitted range Anderson's cosine goes negative; past ω_max the concentric term does).

Directions follow OpenSim signs (core/model/names.py): [:, 0] is the torque along +q, [:, 1]
along −q; their names are :data:`strength_sources.DIRECTION_NAMES` (arm_add: adduction,
abduction; knee_angle: flexion, extension; ankle_angle: dorsiflexion, plantarflexion …).
Angles map to Anderson 2007 as θ = q (hip and knee flexion-positive, 0 at neutral / full
extension, ankle dorsiflexion-positive): the C3 peaks then put every group strongest when
lengthened. docs/reference/strength-table.md lists every row, its source and its check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..config.params import ParameterError, ParamReader
from . import names
from . import strength_sources as src
from .constants import G  # noqa: F401  (Anderson et al. 2007 normalisation T = C1·m·g·H)
from .opensim_strength import OpenSimElbow

PREFIX = "strength"
SEXES = ("male", "female")
ANSUR_P50 = src.ANSUR_P50
ANGLE_KINDS = {"cos": 0, "gauss": 1, "table": 2, "flat": 3}


def anderson_velocity_coefficients(C4: float, C5: float) -> tuple[float, float]:
    """(b, d) of Anderson's concentric T_ω = [2C4C5 + ω(C5 − 3C4)] / [2C4C5 + ω(2C5 − 4C4)]
    written as (1 + b ω)/(1 + d ω) (1/(rad/s))."""
    A = 2.0 * C4 * C5
    return (C5 - 3.0 * C4) / A, (2.0 * C5 - 4.0 * C4) / A


def hill_velocity_coefficients(omega_max: float, t_half: float) -> tuple[float, float]:
    """(b, d) of a Hill hyperbola (1 − ω/ω_max)/(1 + ω/(k ω_max)) with T(ω_max/2) = t_half."""
    k = 0.5 * t_half / (0.5 - t_half)
    return -1.0 / omega_max, 1.0 / (k * omega_max)


def velocity_factor(omega_c, b, d, plateau, slope_ratio):
    """Torque-velocity multiplier; ω_c > 0 concentric (rad/s). 1 at 0, monotonic decreasing.

    Concentric: (1 + b ω)/(1 + d ω) (may go ≤ 0 past ω_max; the caller floors it).
    Eccentric (s = −ω_c > 0): 1 + (E − 1) s/(s + a), plateau E, slope at 0 = slope_ratio ×
    the concentric slope |b − d|.
    """
    w = np.asarray(omega_c, float)
    b, d = np.asarray(b, float), np.asarray(d, float)
    plateau, slope_ratio = np.asarray(plateau, float), np.asarray(slope_ratio, float)
    wc = np.maximum(w, 0.0)
    conc = (1.0 + b * wc) / (1.0 + d * wc)
    s = np.maximum(-w, 0.0)
    a = (plateau - 1.0) / (slope_ratio * (d - b))
    ecc = 1.0 + (plateau - 1.0) * s / (s + a)
    return np.where(w >= 0.0, conc, ecc)


def anderson_eccentric(C6: float) -> tuple[float, float]:
    """(plateau, slope ratio) for an Anderson row: RBDL's plateau 1.1 + 0.2·C6 kept in
    [1.1, 1.4], and C6 read as "eccentric slope = (1 + C6) × concentric slope" (RBDL)."""
    return min(max(1.1 + 0.2 * C6, 1.1), 1.4), 1.0 + C6


AGE_RANGE_Y = (15.0, 83.0)
"""Ages ``strength.age`` accepts: Harbo et al. 2012's sample, 15-83 y (men 15-83, women 21-75 y);
its regressions are not extrapolated outside it."""


@dataclass(frozen=True)
class StrengthConfig:
    """Parameters of :class:`StrengthModel` (prefix ``strength``)."""

    backend: str = "analytic"
    floor: float = 0.1
    scale: float = 1.0
    scale_of: tuple = (1.0,) * len(names.COORDINATES)
    velocity_dependence: bool = True
    eccentric_slope_ratio: float = 2.0
    age: float = src.AGE_DEFAULT
    opensim_model: str = ""
    opensim_resolution: float = math.radians(1.0)
    opensim_scale_to_operator: bool = True

    @classmethod
    def from_params(cls, flat: Mapping) -> "StrengthConfig":
        rd = ParamReader(flat, PREFIX)
        for key in flat:
            if key.startswith(PREFIX + ".scale_of.") and key.split(".", 2)[2] not in names.COORDINATES:
                raise ParameterError(f"unknown parameter '{key}': not a coordinate name")
        config = cls(
            backend=rd.string("backend", "analytic", choices=("analytic", "opensim")),
            floor=rd.number("floor", 0.1, minimum=0.0, maximum=1.0, exclusive_minimum=True),
            scale=rd.number("scale", 1.0, minimum=0.0, exclusive_minimum=True),
            scale_of=tuple(rd.number(f"scale_of.{c}", 1.0, minimum=0.0, exclusive_minimum=True)
                           for c in names.COORDINATES),
            velocity_dependence=rd.boolean("velocity_dependence", True),
            eccentric_slope_ratio=rd.number("eccentric_slope_ratio", 2.0, minimum=0.0, exclusive_minimum=True),
            age=rd.number("age", src.AGE_DEFAULT, minimum=AGE_RANGE_Y[0], maximum=AGE_RANGE_Y[1]),
            opensim_model=rd.string("opensim.model", ""),
            opensim_resolution=rd.number("opensim.resolution", math.radians(1.0), minimum=0.0,
                                         exclusive_minimum=True),
            opensim_scale_to_operator=rd.boolean("opensim.scale_to_operator", True),
        )
        rd.check_no_unknown()
        return config


def _base(coord: str) -> str:
    return coord[:-2] if coord.endswith(("_r", "_l")) else coord


class StrengthModel:
    """Γ_max(q, q̇) (36, 2) N·m for one operator (mass kg, stature m, sex "male"/"female").

    >>> m = StrengthModel.from_params({}, 84.6, 1.755, "male")
    >>> m.max_torque(np.zeros(36), np.zeros(36)).shape
    (36, 2)
    """

    def __init__(self, config: StrengthConfig, mass: float, stature: float, sex: str):
        if not (math.isfinite(mass) and mass > 0):
            raise ParameterError(f"operator mass must be > 0 kg, got {mass!r}")
        if not (math.isfinite(stature) and stature > 0):
            raise ParameterError(f"operator stature must be > 0 m, got {stature!r}")
        sex = {"m": "male", "f": "female"}.get(str(sex).lower(), str(sex).lower())
        if sex not in SEXES:
            raise ParameterError(f"operator sex must be 'male' or 'female', got {sex!r}")
        self.config, self.mass, self.stature, self.sex = config, float(mass), float(stature), sex
        n = len(names.COORDINATES)
        self.peak = np.zeros((n, 2))           # S, N·m
        self.kind = np.zeros((n, 2), int)
        self.p1 = np.zeros((n, 2))             # C3 or θ0
        self.p2 = np.ones((n, 2))              # C2 or σ
        self.b = np.zeros((n, 2))
        self.d = np.zeros((n, 2))
        self.plateau = np.ones((n, 2))
        self.slope_ratio = np.ones((n, 2))
        self.tables = []                       # (i, j, xs, ys)
        self.rows = {(r.coord, r.direction): r for r in src.ROWS}
        self.index = {}                        # (base coordinate, j) -> first coordinate index
        for i, coord in enumerate(names.COORDINATES):
            for j in (0, 1):
                self._fill_shape(i, j, self.rows[(_base(coord), j)])
                self.index.setdefault((_base(coord), j), i)
        self._prepare()
        base_peak = {}
        for key in sorted(self.rows, key=lambda k: self.rows[k].peak[0] == "ratio"):
            base_peak[key] = self._row_peak(self.rows[key], base_peak)
        for i, coord in enumerate(names.COORDINATES):
            for j in (0, 1):
                self.peak[i, j] = base_peak[(_base(coord), j)] * config.scale * config.scale_of[i]
        self.sources = {(c, names.DIRECTIONS[j]): self.rows[(_base(c), j)].source
                        for c in names.COORDINATES for j in (0, 1)}
        self.opensim = None
        if config.backend == "opensim":
            self.opensim = OpenSimElbow(config.opensim_model or None, resolution=config.opensim_resolution)
            # (elbow, shoulder) per side: arm26's shoulder elevation is flexion in the sagittal plane
            self._opensim_idx = [(names.COORDINATES.index(f"elbow_flex_{s}"), names.COORDINATES.index(f"arm_flex_{s}"))
                                 for s in names.SIDES]
            # arm26 is a 50th-percentile man (Holzbaur et al. 2005): scaled like the analytic
            # elbow-flexion row, by Harbo's regression for the operator over the ANSUR P50 man's
            ref_m, ref_h = ANSUR_P50["male"]
            self._opensim_factor = (src.harbo_predict("elbow_flex_iso", sex, config.age, self.stature, self.mass)
                                    / src.harbo_predict("elbow_flex_iso", "male", config.age, ref_h, ref_m)
                                    if config.opensim_scale_to_operator else 1.0)

    @classmethod
    def from_params(cls, flat: Mapping, mass, stature: float | None = None, sex: str | None = None):
        """Build from flat parameters (prefix ``strength``) and the operator's size.

        ``mass`` may also be an object with ``.mass``, ``.stature``, ``.sex`` (a HumanModel).
        """
        if stature is None and hasattr(mass, "mass"):
            mass, stature, sex = mass.mass, mass.stature, mass.sex
        if stature is None or sex is None:
            raise ParameterError("StrengthModel needs the operator's mass, stature and sex")
        return cls(StrengthConfig.from_params(flat), float(mass), float(stature), sex)

    # ------------------------------------------------------------------ construction
    def _fill_shape(self, i: int, j: int, row) -> None:
        angle = row.angle[self.sex] if isinstance(row.angle, dict) else row.angle
        kind = angle[0]
        if kind == "cos":
            _, C2, C3, *_ = src.ANDERSON[(angle[1], self.sex)]
            self.kind[i, j], self.p1[i, j], self.p2[i, j] = ANGLE_KINDS["cos"], C3, C2
        elif kind == "gauss":
            self.kind[i, j], self.p1[i, j], self.p2[i, j] = ANGLE_KINDS["gauss"], angle[1], angle[2]
        elif kind == "table":
            self.kind[i, j] = ANGLE_KINDS["table"]
            self.tables.append((i, j, np.asarray(angle[1], float), np.asarray(angle[2], float)))
        else:
            self.kind[i, j] = ANGLE_KINDS["flat"]
        v = row.velocity
        if v[0] == "anderson":
            _, _, _, C4, C5, C6 = src.ANDERSON[(v[1], self.sex)]
            self.b[i, j], self.d[i, j] = anderson_velocity_coefficients(C4, C5)
            self.plateau[i, j], self.slope_ratio[i, j] = anderson_eccentric(C6)
        else:
            _, wmax, _, _, ecc, half = src.GYM[v[1]]
            self.b[i, j], self.d[i, j] = hill_velocity_coefficients(wmax, half)
            self.plateau[i, j], self.slope_ratio[i, j] = ecc, self.config.eccentric_slope_ratio

    def row_factor(self, coord: str, direction: int, angle: float, omega_c: float = 0.0) -> float:
        """A·V of one row (base coordinate name) at angle (rad) and concentric speed ω_c (rad/s),
        without the floor."""
        i = self.index[(coord, direction)]
        q = np.zeros(len(names.COORDINATES))
        qd = np.zeros_like(q)
        q[i] = angle
        qd[i] = omega_c if direction == 0 else -omega_c
        A = self.angle_factor(q)[i, direction]
        V = self._velocity_curve(qd)[i, direction]
        return max(A, 0.0) * max(V, 0.0)

    def test_factor(self, coord: str, direction: int, angle_deg=None, rom_deg=None, speed_deg_s=0.0) -> float:
        """The factor a dynamometer measures: A·V at an isometric angle, or the largest A·V
        over an isokinetic range (1° grid) at a concentric speed (deg/s); 1 for neither."""
        w = math.radians(speed_deg_s)
        if rom_deg is not None:
            grid = np.radians(np.arange(rom_deg[0], rom_deg[1] + 0.5, 1.0))
            return max(self.row_factor(coord, direction, a, w) for a in grid)
        if angle_deg is not None:
            return self.row_factor(coord, direction, math.radians(angle_deg), w)
        return self.row_factor(coord, direction, self._peak_angle(coord, direction), w)

    def _peak_angle(self, coord, direction) -> float:
        i = self.index[(coord, direction)]
        if self.kind[i, direction] in (ANGLE_KINDS["cos"], ANGLE_KINDS["gauss"]):
            return float(self.p1[i, direction])
        return 0.0

    def _row_peak(self, row, done: dict) -> float:
        """S of one row for this operator (N·m, before ``scale``)."""
        kind = row.peak[0]
        m, h, sex = self.mass, self.stature, self.sex
        if kind == "harbo":
            key = row.peak[1]
            coord, cond, speed = src.HARBO_CONDITION[key]
            measured = src.harbo_predict(key, sex, self.config.age, h, m)
            if speed is None:
                return measured / self.test_factor(row.coord, row.direction, angle_deg=cond)
            return measured / self.test_factor(row.coord, row.direction, rom_deg=cond, speed_deg_s=speed)
        if kind == "ratio":
            return row.peak[2] * done[row.peak[1]]
        if kind == "per_kg":
            per_kg = row.peak[1] if sex == "male" else row.peak[2]
            angle = row.peak[4] if len(row.peak) > 4 else None     # the source's isometric angle, deg
            return per_kg * m / self.test_factor(row.coord, row.direction, angle_deg=angle,
                                                 speed_deg_s=row.peak[3])
        _, value, ref, female = row.peak
        if ref is None:                                 # not scaled with size
            value = value * (female[1] if sex == "female" else 1.0)
        elif sex == "female" and female[0] == "ratio":
            # the raw sex ratio applies between the P50 man and the P50 woman; then m·H
            pm, pf = src.ANSUR_P50["male"], src.ANSUR_P50["female"]
            value, ref = value * pm[0] * pm[1] / (ref[0] * ref[1]) * female[1], pf
        out = value if ref is None else value * m * h / (ref[0] * ref[1])
        return out

    def _prepare(self) -> None:
        """Constant pieces of the factors (the parameters never change after __init__)."""
        self._is_cos = self.kind == 0
        self._is_flat = self.kind >= 2                 # tables are overwritten after
        self._ecc_a = (self.plateau - 1.0) / (self.slope_ratio * (self.d - self.b))
        self._ecc_gain = self.plateau - 1.0
        self._dir = np.array([1.0, -1.0])

    # ------------------------------------------------------------------ evaluation
    def angle_factor(self, q) -> np.ndarray:
        """A (36, 2): angle dependence at posture q (36,) rad, 1 at each peak angle."""
        theta = np.broadcast_to(np.asarray(q, float)[:, None], self.p1.shape)
        dth = theta - self.p1
        cos_term = np.cos(self.p2 * dth)
        gauss = np.exp(-0.5 * (dth / self.p2) ** 2)
        A = np.where(self._is_cos, cos_term, gauss)
        A[self._is_flat] = 1.0
        for i, j, xs, ys in self.tables:
            A[i, j] = np.interp(theta[i, j], xs, ys)
        return A

    def velocity_factor(self, qd) -> np.ndarray:
        """V (36, 2) at joint velocities qd (36,) rad/s (1 when velocity_dependence is off)."""
        if not self.config.velocity_dependence:
            return np.ones((len(names.COORDINATES), 2))
        return self._velocity_curve(qd)

    def _velocity_curve(self, qd) -> np.ndarray:
        """The rows' torque-velocity curves (also when velocity_dependence is off: a source's
        isokinetic value is converted to isometric with them either way)."""
        # = velocity_factor(omega_c, b, d, plateau, slope_ratio) with the constants cached
        w = np.asarray(qd, float)[:, None] * self._dir
        wc = np.maximum(w, 0.0)
        conc = (1.0 + self.b * wc) / (1.0 + self.d * wc)
        s = np.maximum(-w, 0.0)
        ecc = 1.0 + self._ecc_gain * s / (s + self._ecc_a)
        return np.where(w >= 0.0, conc, ecc)

    def max_torque(self, q, qd) -> np.ndarray:
        """Γ_max (36, 2) N·m ≥ floor·S > 0: [:,0] along +q, [:,1] along −q (magnitudes)."""
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        if q.shape != (len(names.COORDINATES),) or qd.shape != q.shape:
            raise ValueError(f"q and qd must have shape (36,), got {q.shape}, {qd.shape}")
        S = self.peak
        A = self.angle_factor(q)
        if self.opensim is not None:
            S = S.copy()
            for i, j in self._opensim_idx:
                S[i] = self._opensim_factor * self.config.scale * self.config.scale_of[i] \
                    * np.asarray(self.opensim.max_moments(q[i], q[j]))
                A[i] = 1.0
        # each factor is clipped at 0 first: outside the fitted ranges Anderson's cosine and the
        # concentric term both go negative, and their product must not turn positive again
        AV = np.maximum(A, 0.0) * np.maximum(self.velocity_factor(qd), 0.0)
        return S * np.maximum(AV, self.config.floor)

    def angle_slope(self, q, qd, h: float = 1e-6) -> np.ndarray:
        """∂Γ_max[i, d]/∂q_i (36, 2) N·m/rad at (q, qd): the slope of each row's strength
        curve in its own coordinate, by central difference (step ``h`` rad). The analytic
        rows depend on their own angle only, so one pair of evaluations with every angle
        moved gives them all; the OpenSim rows, which also depend on a second coordinate,
        are moved in their own coordinate alone."""
        q = np.asarray(q, float)
        slope = (self.max_torque(q + h, qd) - self.max_torque(q - h, qd)) / (2.0 * h)
        if self.opensim is not None:
            for i, _j in self._opensim_idx:
                e = np.zeros_like(q)
                e[i] = h
                slope[i] = (self.max_torque(q + e, qd)[i] - self.max_torque(q - e, qd)[i]) / (2.0 * h)
        return slope

    def isometric_peak(self) -> np.ndarray:
        """S (36, 2): peak isometric torque of the operator, N·m (the value at the peak angle)."""
        return self.peak.copy()
