"""Three-compartment muscle fatigue (3CC-r) per coordinate and torque direction.

Model: Xia & Frey-Law 2008 (J Biomech 41:3046), equations as in the open appendix of
Frey-Law, Looft & Heitsman 2012 (J Biomech 45:1803); rest recovery factor r of Looft,
Herkert & Frey-Law 2018 (J Biomech 77:16). Fractions of the motor-unit pool::

    dM_A/dt =  C - F M_A
    dM_R/dt = -C + R_eff M_F
    dM_F/dt =  F M_A - R_eff M_F            M_A + M_R + M_F = 1, start (0, 1, 0)

    C = L_D (TL - M_A)   if M_A < TL and M_R >  TL - M_A
        L_D M_R          if M_A < TL and M_R <= TL - M_A   (every resting unit recruited)
        L_R (TL - M_A)   if M_A >= TL

TL is the target load as a fraction of the unfatigued maximum Γ_max; the residual
capacity is 1 - M_F, so the fatigued maximum torque is τ_max(f) = Γ_max (1 - M_F).
R_eff = r R during rest and R otherwise (see :data:`REST_RULES`).

Like bioptim's ``XiaTauFatigue`` (pyomeca/bioptim, bioptim/dynamics/fatigue), each
coordinate has two independent units by default: index 0 fatigues with positive torque,
index 1 with negative torque (agonists and antagonists). A unit map (core/model/fatigue_units.py,
``fatigue.unit_map``, ``fatigue.units.*``) joins the directions one muscle group serves into
one unit (combined load √(Σ TL_d²), capped at 1), whose capacity scales Γ_max of each of them.

Integration (any dt, conservative). One step is split in two exactly integrated parts:

1. recruitment/relaxation: C is a first-order pull of M_A towards TL (or drains M_R),
   integrated exactly, ``transfer = min(TL - M_A, M_R) (1 - exp(-L_D dt))`` or
   ``(TL - M_A)(1 - exp(-L_R dt))`` — MyoSuite's "effective rate" 1 - exp(-L dt);
2. the linear chain A -F-> F -R_eff-> R, integrated in closed form.

Each part moves mass between compartments as flows (never compartment-wise clipping),
so the three fractions stay in [0, 1] and sum to 1 to rounding, at any dt. The
splitting error is O(F dt) (F ≈ 0.01 1/s): negligible at dt = 0.01 s and small even at
dt = 1 s, where explicit Euler with L = 10 1/s diverges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..config.params import ParameterError, ParamReader
from . import names
from .exertion import EXERTION_SMOOTHING_S
from .fatigue_units import UnitLoad, UnitMap, read_units

PREFIX = "fatigue"

# Frey-Law, Looft & Heitsman 2012, J Biomech 45:1803, Table 1 (F, R in 1/s), and
# r from Looft & Frey-Law 2020, J Biomech 106:109762 (r = 15 best for ankle, knee,
# elbow and shoulder, r = 30 for hand/grip; trunk and general not fitted there: 15).
DEFAULT_GROUPS = {
    "shoulder": (0.01820, 0.00168, 15.0),  # Frey-Law 2012 Table 1; r: Looft & Frey-Law 2020
    "elbow": (0.00912, 0.00094, 15.0),     # Frey-Law 2012 Table 1 (also bioptim FatigueParameters)
    "hand": (0.00980, 0.00064, 30.0),      # Frey-Law 2012 Table 1 "hand/grip"; r = 30: Looft & Frey-Law 2020
    "trunk": (0.00755, 0.00075, 15.0),     # Frey-Law 2012 Table 1; r not fitted, default 15
    "knee": (0.01500, 0.00149, 15.0),      # Frey-Law 2012 Table 1; r: Looft & Frey-Law 2020
    "ankle": (0.00589, 0.00058, 15.0),     # Frey-Law 2012 Table 1; r: Looft & Frey-Law 2020
    # not in Frey-Law 2012 Table 1 (seen in MyoSuite only; not traceable to a publication):
    # kept for configurations that name it, no coordinate uses it by default
    "general": (0.00970, 0.00091, 15.0),
    # upper trapezius (girdle elevators): NO published 3CC fit exists. Assumption: the shoulder
    # row with F and R divided by one factor e = 2.493, which keeps its fatigue threshold
    # R/(F+R) = 0.0845 and multiplies every endurance time by e, so that ET at 30 % MVC is
    # 360 s: Hummel et al. 2005 (Eur J Appl Physiol 95:321) had 32 women hold isometric
    # shoulder elevation at 30 % MVC for up to 6 min, twice (the shoulder row gives 144 s).
    # 360 s is the task's cap, so the row errs towards fatigue. r: the shoulder's (Looft &
    # Frey-Law 2020). The population spread varies it like every row (core/model/population.py:
    # pooled endurance CV); ±20 % sensitivity: fatigue.groups.trapezius.F|R. Used only by the
    # unit map's upper_trapezius units (core/model/fatigue_units.py), no coordinate by default.
    "trapezius": (0.00730, 0.000674, 15.0),
}
"""Group name -> (F 1/s, R 1/s, r). Keys ``fatigue.groups.<group>.F|R|r``."""

TRAPEZIUS_ENDURANCE = (0.30, 360.0)
"""(TL, ET s) the ``trapezius`` row is fitted to: Hummel et al. 2005, isometric shoulder
elevation at 30 % MVC for up to 6 min (32 women; DEFAULT_GROUPS comment)."""

L_DEFAULT = 10.0
"""L_D = L_R = 10 1/s: the value of every public 3CC implementation (Xia & Frey-Law 2008)."""

REST_RULES = ("target_zero", "active_above_target")
"""When R_eff = r R applies:

- ``target_zero``: the unit rests when TL <= ``rest_threshold`` (Rakshit et al. 2021;
  MyoSuite >= 3 uses 0.01). This is the default: r models true rest periods.
- ``active_above_target``: whenever M_A >= TL (older MyoSuite code), i.e. also while
  the load is decreasing but non-zero.
"""


def default_group(coordinate: str) -> str:
    """Default fatigue group of a coordinate (override with ``fatigue.group_of.<coord>``).

    - ``lumbar_*`` -> trunk; ``neck_*`` -> trunk as the nearest published group (no
      neck row in Frey-Law 2012; neck extensors are axial postural muscles like trunk).
    - ``sc_*``, ``arm_*`` -> shoulder; ``elbow_flex``, ``pro_sup`` -> elbow (forearm
      rotators act across the elbow/forearm, the elbow row is the nearest);
      ``wrist_*`` -> hand (wrist flexors/extensors are the forearm grip muscles).
    - ``hip_*`` -> knee: Frey-Law 2012 publish no hip row; the knee row is the nearest
      published one (large lower-limb groups, and rectus femoris and the hamstrings act at
      both joints). Of the published rows the shoulder is the most fatigable (F = 0.0182
      1/s), then the knee (0.0150).
    - ``knee_angle`` -> knee; ``ankle_angle``, ``subtalar_angle`` -> ankle.
    """
    base = names.base_name(coordinate)
    if base.startswith(("lumbar_", "neck_")):
        return "trunk"
    if base.startswith(("sc_", "arm_")):
        return "shoulder"
    if base in ("elbow_flex", "pro_sup"):
        return "elbow"
    if base.startswith("wrist_"):
        return "hand"
    if base.startswith("hip_") or base == "knee_angle":
        return "knee"
    if base in ("ankle_angle", "subtalar_angle"):
        return "ankle"
    raise KeyError(f"no fatigue group for coordinate '{coordinate}'")


def endurance_time(F: float, R: float, TL: float) -> float:
    """Closed-form endurance time (s) of a sustained load TL (fraction of max), 3CC.

    Once M_A = TL, dM_F/dt = F TL - R M_F, and the task fails when 1 - M_F = TL:
    ET = -ln(1 - R (1 - TL) / (F TL)) / R, ``inf`` when TL <= R / (F + R). With R = 0,
    ET = (1 - TL) / (F TL). Counted from the moment M_A reaches TL.
    """
    if not 0.0 < TL <= 1.0:
        raise ValueError(f"target load must be in (0, 1], got {TL}")
    if F <= 0.0:
        return math.inf
    if R == 0.0:
        return (1.0 - TL) / (F * TL)
    x = R * (1.0 - TL) / (F * TL)
    if x >= 1.0:
        return math.inf
    return -math.log1p(-x) / R


class ThreeCompartment:
    """Vectorised 3CC-r units (any array shape), integrated with :meth:`step`.

    Parameters are arrays broadcastable to ``shape``: F, R (1/s), r (-), L_D, L_R (1/s).
    State ``ma``, ``mr``, ``mf`` (fractions), start (0, 1, 0).
    """

    def __init__(self, shape, F, R, r, dt: float, *, L_D: float = L_DEFAULT,
                 L_R: float = L_DEFAULT, rest_rule: str = "target_zero",
                 rest_threshold: float = 0.01):
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        if rest_rule not in REST_RULES:
            raise ValueError(f"rest_rule must be one of {REST_RULES}, got {rest_rule!r}")
        self.shape = (int(shape),) if np.ndim(shape) == 0 else tuple(int(n) for n in shape)
        self.dt = float(dt)
        self.F = np.broadcast_to(np.asarray(F, float), self.shape).copy()
        self.R = np.broadcast_to(np.asarray(R, float), self.shape).copy()
        self.r = np.broadcast_to(np.asarray(r, float), self.shape).copy()
        self.rest_rule = rest_rule
        self.rest_threshold = float(rest_threshold)
        # exact first-order responses over one step
        self._kD = -math.expm1(-L_D * self.dt)
        self._kR = -math.expm1(-L_R * self.dt)
        self._eF = np.exp(-self.F * self.dt)
        self._one_minus_eF = -np.expm1(-self.F * self.dt)
        # (exp(-R_eff dt), F φ) stacked, for rest and for work
        self._rest_coef = self._chain(self.r * self.R)
        self._work_coef = self._chain(self.R)
        self.reset()

    def _chain(self, R_eff):
        """Closed form of A -F-> F -R_eff-> R over dt: MF(dt) = MF e^{-R dt} + MA F φ,

        φ = (e^{-F dt} - e^{-R dt}) / (R - F) (→ dt e^{-(F+R) dt/2} as R → F). Returns
        the stacked array (e^{-R dt}, F φ).
        """
        dt, F = self.dt, self.F
        eR = np.exp(-R_eff * dt)
        diff = R_eff - F
        close = np.abs(diff) * dt < 1e-8
        safe = np.where(close, 1.0, diff)
        phi = np.where(close, dt * np.exp(-0.5 * (F + R_eff) * dt), (self._eF - eR) / safe)
        return np.stack([eR, F * phi])

    def reset(self) -> None:
        """Back to the rested state (0, 1, 0)."""
        self.ma = np.zeros(self.shape)
        self.mr = np.ones(self.shape)
        self.mf = np.zeros(self.shape)

    @property
    def capacity(self) -> np.ndarray:
        """Residual capacity 1 - M_F (fraction of Γ_max)."""
        return 1.0 - self.mf

    def step(self, target_load) -> None:
        """Advance by dt under target load TL (scalar or ``shape``; clipped to [0, 1])."""
        TL = np.minimum(np.maximum(target_load, 0.0), 1.0)  # (np.clip is slower for small arrays)
        ma, mr, mf = self.ma, self.mr, self.mf
        rest = (TL <= self.rest_threshold) if self.rest_rule == "target_zero" else (ma >= TL)
        # 1. controller C, exact: recruit R->A towards TL (limited by M_R), or relax A->R
        gap = TL - ma
        transfer = np.where(gap > 0.0, np.minimum(gap, mr) * self._kD, gap * self._kR)
        ma = ma + transfer
        mr = mr - transfer
        # 2. linear chain A -> F -> R in closed form, applied as two non-negative flows
        if rest.all():
            eR, Fphi = self._rest_coef
        elif not rest.any():
            eR, Fphi = self._work_coef
        else:
            eR, Fphi = np.where(rest, self._rest_coef, self._work_coef)
        a2f = ma * self._one_minus_eF
        f2r = np.maximum(mf + a2f - (mf * eR + ma * Fphi), 0.0)  # >= 0 but for rounding
        ma = ma - a2f
        mf = mf + a2f - f2r
        mr = mr + f2r
        # every flow conserves mass; dividing by the sum removes the rounding drift
        # (~1e-16 a step) so the sum stays 1 over any run, with no compartment clipped
        total = ma + mr + mf
        self.ma, self.mr, self.mf = ma / total, mr / total, mf / total


@dataclass(frozen=True)
class FatigueConfig:
    """Parameters of :class:`FatigueModel` (prefix ``fatigue``)."""

    groups: Mapping[str, tuple] = field(default_factory=lambda: dict(DEFAULT_GROUPS))
    group_of: tuple = tuple(default_group(c) for c in names.COORDINATES)
    fatigued: tuple = (True,) * len(names.COORDINATES)
    imposed: tuple = (False,) * len(names.COORDINATES)
    imposed_load: float = 0.7
    imposed_start: float = 0.0
    rest_rule: str = "target_zero"
    rest_threshold: float = 0.01
    L_D: float = L_DEFAULT
    L_R: float = L_DEFAULT
    unit_map: UnitMap = field(default_factory=lambda: UnitMap.build(
        {}, tuple(default_group(c) for c in names.COORDINATES)))
    exertion: bool = False          # publish /dhm/exertion and /dhm/fatigue_units (core/model/exertion.py)
    exertion_smoothing: float = 2.0  # s, EXERTION_SMOOTHING_S of core/model/exertion.py
    exertion_units: tuple = ("all",)  # units the Borg proxy rates (names of unit_map, or "all")

    @classmethod
    def from_params(cls, flat: Mapping) -> "FatigueConfig":
        rd = ParamReader(flat, PREFIX)
        groups = {}
        for g, (F0, R0, r0) in DEFAULT_GROUPS.items():
            F = rd.number(f"groups.{g}.F", F0, minimum=0.0)
            R = rd.number(f"groups.{g}.R", R0, minimum=0.0)
            r = rd.number(f"groups.{g}.r", r0, minimum=1.0)
            groups[g] = (F, R, r)
        for key in flat:
            if key.startswith(PREFIX + ".groups."):
                parts = key.split(".")
                if len(parts) != 4 or parts[2] not in DEFAULT_GROUPS or parts[3] not in ("F", "R", "r"):
                    raise ParameterError(f"unknown parameter '{key}' (groups: {', '.join(DEFAULT_GROUPS)};"
                                         " fields F, R, r)")
        group_of = []
        for c in names.COORDINATES:
            g = rd.string(f"group_of.{c}", default_group(c), choices=DEFAULT_GROUPS)
            group_of.append(g)
        for key in flat:
            if key.startswith(PREFIX + ".group_of.") and key.split(".", 2)[2] not in names.COORDINATES:
                raise ParameterError(f"unknown parameter '{key}': not a coordinate name")
        fatigued = _coordinate_mask(rd, "coordinates", ["all"])
        imposed = _coordinate_mask(rd, "imposed.coordinates", ["none"])
        unit_map = read_units(rd, flat, tuple(group_of), DEFAULT_GROUPS)
        config = cls(
            groups=groups, group_of=tuple(group_of),
            fatigued=tuple(bool(f or i) for f, i in zip(fatigued, imposed)),
            imposed=tuple(imposed),
            imposed_load=rd.number("imposed.load", 0.7, minimum=0.0, maximum=1.0),
            imposed_start=rd.number("imposed.start", 0.0, minimum=0.0),
            rest_rule=rd.string("rest_rule", "target_zero", choices=REST_RULES),
            rest_threshold=rd.number("rest_threshold", 0.01, minimum=0.0, maximum=1.0),
            L_D=rd.number("L_D", L_DEFAULT, minimum=0.0, exclusive_minimum=True),
            L_R=rd.number("L_R", L_DEFAULT, minimum=0.0, exclusive_minimum=True),
            unit_map=unit_map,
            exertion=rd.boolean("exertion.enabled", False, description="publish the perceived-exertion "
                                "proxy (/dhm/exertion) and the unit states (/dhm/fatigue_units); always on with "
                                "task.stop.criterion: exertion"),
            exertion_smoothing=rd.number("exertion.smoothing", EXERTION_SMOOTHING_S, minimum=0.0, unit="s",
                                         description="time constant of the first-order low-pass on the "
                                         "Borg CR-10 proxy (0: none)"),
            exertion_units=tuple(rd.strings("exertion.units", ["all"])),
        )
        unknown = [u for u in config.exertion_units if u not in unit_map.names and u != "all"]
        if unknown or not config.exertion_units:
            raise ParameterError(f"parameter '{rd.key('exertion.units')}': " + (
                f"unknown unit '{unknown[0]}' (units: the names of fatigue.unit_map and fatigue.units, or "
                f"<coordinate>+/- for a direction in no unit, e.g. {unit_map.names[0]}; or [\"all\"])" if unknown
                else "lists no unit (use [\"all\"] for every unit)"))
        rd.check_no_unknown()
        return config

    def exertion_rated(self) -> np.ndarray:
        """(n_units,) bool: the units the Borg proxy rates (``exertion.units``)."""
        names_ = self.unit_map.names
        if "all" in self.exertion_units:
            return np.ones(len(names_), bool)
        return np.array([u in self.exertion_units for u in names_])


def _coordinate_mask(rd: ParamReader, name: str, default: list) -> list:
    """["all"] -> all True, [] or ["none"] -> all False, else the named coordinates."""
    value = rd.raw(name, default)
    if isinstance(value, (list, tuple)) and len(value) == 0:
        return [False] * len(names.COORDINATES)
    wanted = rd.strings(name, default)
    if wanted == ["all"]:
        return [True] * len(names.COORDINATES)
    if wanted == ["none"]:
        return [False] * len(names.COORDINATES)
    for c in wanted:
        if c not in names.COORDINATES:
            raise ParameterError(f"parameter '{rd.key(name)}': unknown coordinate '{c}' "
                                 "(use names from names.COORDINATES, [\"all\"] or [\"none\"])")
    return [c in wanted for c in names.COORDINATES]


def target_load(tau_des, gamma_max) -> np.ndarray:
    """TL (36, 2) from desired torque τ_des (36,) N·m and Γ_max (36, 2) N·m magnitudes.

    τ_des > 0 loads the positive unit, τ_des < 0 the negative unit, the other gets 0.
    TL is clipped to [0, 1]: the 3CC is defined for loads up to the maximum (TL > 1
    would push M_A above 1 and break conservation); a demand beyond Γ_max is a maximal
    effort. A zero Γ_max with non-zero demand counts as TL = 1.
    """
    tau = np.asarray(tau_des, float)
    gmax = np.asarray(gamma_max, float)
    demand = np.empty(tau.shape + (2,))
    np.maximum(tau, 0.0, out=demand[..., 0])
    np.maximum(-tau, 0.0, out=demand[..., 1])
    pos = gmax > 0.0
    if pos.all():                          # the usual case: Γ_max ≥ floor·S > 0
        tl = demand / gmax
    else:
        tl = np.where(pos, demand / np.where(pos, gmax, 1.0), np.where(demand > 0.0, 1.0, 0.0))
    return np.minimum(np.maximum(tl, 0.0), 1.0)   # = np.clip, cheaper on small arrays


class FatigueModel:
    """3CC-r units for the 36 coordinates × 2 directions; the stage between strength and control.

    Each direction belongs to one 3CC unit (``config.unit_map``, core/model/fatigue_units.py):
    without a unit map, a unit per direction. A unit is driven by the combined target load
    of its directions and its capacity scales Γ_max of each of them.

    >>> m = FatigueModel.from_params({}, dt=0.01)
    >>> m.step(np.zeros((36, 2))); m.state.shape
    (36, 2, 3)
    """

    SHAPE = (len(names.COORDINATES), 2)

    def __init__(self, config: FatigueConfig, dt: float):
        self.config = config
        self.dt = float(dt)
        umap = config.unit_map
        rows = [config.groups[g] for g in umap.rows]
        self.units = ThreeCompartment((len(umap.names),), [r[0] for r in rows], [r[1] for r in rows],
                                      [r[2] for r in rows], self.dt, L_D=config.L_D, L_R=config.L_R,
                                      rest_rule=config.rest_rule, rest_threshold=config.rest_threshold)
        self.unit_load = UnitLoad(umap)
        self._unit_of = np.array(umap.unit_of, dtype=int)
        fatigued = np.repeat(np.array(config.fatigued, bool), 2)         # per flat direction
        imposed = np.repeat(np.array(config.imposed, bool), 2)
        self._not_fatigued = ~fatigued
        self._some_not_fatigued = bool(self._not_fatigued.any())
        n = len(umap.names)
        # a unit fatigues when one of its directions does; imposed when one of them is imposed
        self._unit_rests = ~np.bincount(self._unit_of, weights=fatigued, minlength=n).astype(bool)
        self._unit_imposed = np.bincount(self._unit_of, weights=imposed, minlength=n).astype(bool)
        self._any_imposed = bool(self._unit_imposed.any())
        self._some_units_rest = bool(self._unit_rests.any())
        self.target_load = np.zeros(n)       # TL of each unit in the last step
        self.step_index = 0

    @classmethod
    def from_params(cls, flat: Mapping, dt: float) -> "FatigueModel":
        """Build from flat parameters (prefix ``fatigue``), control period dt (s)."""
        if not (isinstance(dt, (int, float)) and dt > 0 and math.isfinite(dt)):
            raise ParameterError(f"fatigue time step dt must be a positive number, got {dt!r}")
        return cls(FatigueConfig.from_params(flat), dt)

    @property
    def time(self) -> float:
        """Time (s) of the current state, from the first step."""
        return self.step_index * self.dt

    @property
    def unit_names(self) -> tuple:
        return self.config.unit_map.names

    @property
    def units_at_rest(self) -> np.ndarray:
        """(n_units,) bool: units none of whose directions fatigue (fatigue.coordinates)."""
        return self._unit_rests.copy()

    def reset(self) -> None:
        self.units.reset()
        self.target_load = np.zeros(len(self.unit_names))
        self.step_index = 0

    def step(self, target_load: np.ndarray) -> None:
        """Advance by dt under TL (36, 2) (fractions of Γ_max; clipped to [0, 1]).

        Imposed coordinates ignore TL: their units get ``imposed.load`` from
        ``imposed.start`` on (0 before). Non-fatigued directions add no load to their unit
        and read (0, 1, 0); a unit none of whose directions fatigues stays at (0, 1, 0).
        """
        tl = np.asarray(target_load, float)
        if tl.shape != self.SHAPE:
            raise ValueError(f"target_load must have shape {self.SHAPE}, got {tl.shape}")
        if not np.isfinite(tl).all():
            raise ValueError("target_load has non-finite values")
        tl = tl.reshape(-1)
        if self._some_not_fatigued:
            tl = np.where(self._not_fatigued, 0.0, tl)
        unit_tl = self.unit_load(np.minimum(np.maximum(tl, 0.0), 1.0))
        if self._any_imposed:
            on = self.time >= self.config.imposed_start - 1e-12
            unit_tl[self._unit_imposed] = self.config.imposed_load if on else 0.0
        self.units.step(unit_tl)
        if self._some_units_rest:
            u = self.units                       # fresh arrays after step: set in place
            u.ma[self._unit_rests] = 0.0
            u.mr[self._unit_rests] = 1.0
            u.mf[self._unit_rests] = 0.0
        self.target_load = np.minimum(np.maximum(unit_tl, 0.0), 1.0)
        self.step_index += 1

    @property
    def unit_state(self) -> np.ndarray:
        """(n_units, 3): MA, MR, MF of each unit (``unit_names`` order)."""
        u = self.units
        return np.stack([u.ma, u.mr, u.mf], axis=-1)

    @property
    def state(self) -> np.ndarray:
        """(36, 2, 3): MA, MR, MF per coordinate and direction (names.COMPARTMENTS): the state
        of the direction's unit, (0, 1, 0) for a direction that does not fatigue."""
        u, idx = self.units, self._unit_of
        out = np.empty((idx.size, 3))            # a fresh array
        out[:, 0] = u.ma[idx]
        out[:, 1] = u.mr[idx]
        out[:, 2] = u.mf[idx]
        if self._some_not_fatigued:
            out[self._not_fatigued] = (0.0, 1.0, 0.0)
        return out.reshape(self.SHAPE + (3,))

    @property
    def capacity(self) -> np.ndarray:
        """(36, 2) residual capacity 1 - MF of each direction's unit; τ_max(f) = Γ_max · capacity."""
        cap = (1.0 - self.units.mf)[self._unit_of]
        if self._some_not_fatigued:
            cap[self._not_fatigued] = 1.0
        return cap.reshape(self.SHAPE)

    def fatigued_max_torque(self, gamma_max: np.ndarray) -> np.ndarray:
        """τ_max(f) (36, 2) N·m = Γ_max (1 - M_F)."""
        return np.asarray(gamma_max, float) * self.capacity


def load_profile(load: float, work: float | None = None, rest: float | None = None):
    """TL(t): constant ``load``, or ``work`` s at ``load`` then ``rest`` s at 0, repeated."""
    if work is None or rest is None or rest <= 0.0:
        return lambda t: load
    period = work + rest
    return lambda t: load if (t % period) < work - 1e-9 else 0.0


def simulate_curve(F: float, R: float, r: float, load: float, duration: float, dt: float = 0.01,
                   *, work: float | None = None, rest: float | None = None,
                   rest_rule: str = "target_zero", rest_threshold: float = 0.01,
                   L_D: float = L_DEFAULT, L_R: float = L_DEFAULT) -> dict:
    """Open-loop 3CC-r of one unit: arrays t, TL, MA, MR, MF, capacity (t = 0 … duration).

    Sample k is the state at t = k dt; TL[k] is the load applied during [t_k, t_k + dt).
    """
    n = int(round(duration / dt))
    unit = ThreeCompartment((1,), F, R, r, dt, L_D=L_D, L_R=L_R, rest_rule=rest_rule,
                            rest_threshold=rest_threshold)
    profile = load_profile(load, work, rest)
    out = {k: np.empty(n + 1) for k in ("t", "TL", "MA", "MR", "MF")}
    for k in range(n + 1):
        t = k * dt
        tl = profile(t)
        out["t"][k], out["TL"][k] = t, tl
        out["MA"][k], out["MR"][k], out["MF"][k] = unit.ma[0], unit.mr[0], unit.mf[0]
        if k < n:
            unit.step(tl)
    out["capacity"] = 1.0 - out["MF"]
    return out


def simulated_endurance_time(F: float, R: float, TL: float, dt: float = 0.01, *,
                             L_D: float = L_DEFAULT, L_R: float = L_DEFAULT,
                             t_max: float = 36000.0) -> float:
    """Endurance time (s) of a sustained TL by simulation: first t with 1 - M_F < TL.

    Counted from the start of the exertion, so it includes the recruitment lag
    (≈ 1/L_D = 0.1 s) that :func:`endurance_time` leaves out. ``inf`` if not reached
    by ``t_max``. Failure instant interpolated linearly within the step.
    """
    unit = ThreeCompartment((1,), F, R, 1.0, dt, L_D=L_D, L_R=L_R)
    cap_prev = 1.0
    for k in range(int(math.ceil(t_max / dt))):
        unit.step(TL)
        cap = 1.0 - unit.mf[0]
        if cap < TL:
            frac = (cap_prev - TL) / (cap_prev - cap) if cap_prev > cap else 1.0
            return (k + frac) * dt
        cap_prev = cap
    return math.inf
