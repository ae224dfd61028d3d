"""3CC units of functional muscle groups: which coordinate directions share one unit.

Without a unit map every coordinate × direction is one 3CC unit (core/model/fatigue.py), so a
muscle group that produces torque about two axes, the anterior and middle deltoid in
shoulder flexion and in abduction, fatigues twice, once per direction, at half its real
use. A unit map joins such directions into one unit::

    fatigue:
      unit_map: upper_limb              # a preset below (default none: no unit is joined)
      units:                            # units of one's own, added to (or replacing) the preset's
        deltoid_r:
          directions: [arm_flex_r+, arm_add_r-]   # coordinate + (τ > 0) or - (τ < 0)
          row: shoulder                 # 3CC row (fatigue.groups.<row>); default: the group
                                        # of the first direction's coordinate (fatigue.group_of)

A direction no unit names keeps a unit of its own (named like ``arm_rot_r+``) on its
coordinate's group row: a scenario without these keys behaves exactly as before.

Combined load. A unit serving directions d with target loads TL_d = τ_d / Γ_max,d works at

    TL_u = min(1, sqrt(Σ_d TL_d²)).

The directions of a coordinate pair are orthogonal torque components (flexion and abduction
act about perpendicular axes), so the muscle group produces the resultant moment, whose size
relative to the group's strength is the Euclidean norm of the components when its strength
envelope is an ellipse with the semi-axes Γ_max,d (the assumption made here, no fitted
envelope for the shoulder was retrieved). The two alternatives bracket it: max(TL_d) assumes
the directions use disjoint motor units and ignores half the work of a diagonal effort, the
sum Σ TL_d charges a 45° effort √2 times its norm. The cap at 1 is the 3CC's own (a demand
beyond the maximum is a maximal effort, :func:`fatigue.target_load`). A unit of one direction
carries its TL unchanged (not through the square root, so unjoined units stay bit-identical).

Capacity. The unit's residual capacity 1 − M_F scales Γ_max of every direction it serves:
τ_max(f)_d = Γ_max,d (1 − M_F,u); /dhm/fatigue_state gives each direction its unit's state.

The ``upper_limb`` preset (both sides), grouping by the muscles' primary actions (Moore,
Dalley & Agur, Clinically Oriented Anatomy, 7th ed. 2014, Tables 6.4-6.6 and 6.10; Kendall
et al., Muscles: Testing and Function, 5th ed. 2005, ch. 6):

- ``deltoid_ant_mid`` = arm_flex+ (flexion) and arm_add- (abduction): anterior and middle
  deltoid with supraspinatus; the anterior part flexes, the middle part abducts, one muscle;
- ``shoulder_ext_add`` = arm_flex- (extension) and arm_add+ (adduction): latissimus dorsi and
  teres major (both extend and adduct), with the posterior deltoid (extension) and the sternal
  head of pectoralis major (adduction);
- ``internal_rotators`` = arm_rot+: subscapularis, with pectoralis major, latissimus dorsi and
  teres major; ``external_rotators`` = arm_rot-: infraspinatus and teres minor;
- ``upper_trapezius`` = sc_elevation+: descending trapezius with levator scapulae, on its own
  row ``trapezius`` (core/model/fatigue.py: no published 3CC fit exists, the row's assumption is
  stated there);
- ``elbow_flexors`` = elbow_flex+: biceps brachii, brachialis, brachioradialis;
  ``elbow_extensors`` = elbow_flex-: triceps brachii, anconeus.

Girdle depression, protraction and retraction, forearm rotation and the wrist keep a unit
per direction (their muscles, serratus anterior, rhomboids, pronators, forearm flexors and
extensors, each serve one direction of one coordinate here).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..config.params import ParameterError, ParamReader
from . import names

SIGNS = ("+", "-")
"""Direction suffix of a unit's direction: '+' is τ > 0 (index 0), '-' is τ < 0 (index 1)."""

UNIT_MAPS = ("none", "upper_limb")
"""Values of ``fatigue.unit_map``."""

_UPPER_LIMB_SIDE = {
    # unit: (directions as (coordinate base name, sign), row); anatomy: module doc
    "deltoid_ant_mid": ((("arm_flex", "+"), ("arm_add", "-")), "shoulder"),
    "shoulder_ext_add": ((("arm_flex", "-"), ("arm_add", "+")), "shoulder"),
    "internal_rotators": ((("arm_rot", "+"),), "shoulder"),
    "external_rotators": ((("arm_rot", "-"),), "shoulder"),
    "upper_trapezius": ((("sc_elevation", "+"),), "trapezius"),
    "elbow_flexors": ((("elbow_flex", "+"),), "elbow"),
    "elbow_extensors": ((("elbow_flex", "-"),), "elbow"),
}


def _preset(name: str) -> dict[str, tuple[tuple[str, ...], str]]:
    """unit name -> (directions, row) of a ``fatigue.unit_map`` preset."""
    if name == "none":
        return {}
    out = {}
    for side in names.SIDES:
        for unit, (dirs, row) in _UPPER_LIMB_SIDE.items():
            out[f"{unit}_{side}"] = (tuple(f"{names.sided(c, side)}{s}" for c, s in dirs), row)
    return out


def direction_label(index: int) -> str:
    """Flat direction index (coordinate × 2 + direction) -> 'arm_flex_r+' / 'arm_flex_r-'."""
    c, d = divmod(int(index), 2)
    return names.COORDINATES[c] + SIGNS[d]


def direction_index(label: str) -> int:
    """'arm_flex_r+' -> its flat index into the (36, 2) arrays; KeyError if not a direction."""
    if len(label) < 2 or label[-1] not in SIGNS or label[:-1] not in names.COORDINATES:
        raise KeyError(label)
    return 2 * names.COORDINATES.index(label[:-1]) + SIGNS.index(label[-1])


@dataclass(frozen=True)
class UnitMap:
    """The 3CC units of a run: ``names``, ``rows`` (3CC group of each), ``members`` (flat
    direction indices of each) and ``unit_of`` (the unit of each of the 72 directions).
    Units are ordered by their first direction (names.COORDINATES × DIRECTIONS order)."""

    names: tuple
    rows: tuple
    members: tuple
    unit_of: tuple

    @classmethod
    def build(cls, units: Mapping[str, tuple[tuple[str, ...], str]], group_of) -> "UnitMap":
        """From {unit: (direction labels, row)}; every other direction gets its own unit on
        the row ``group_of[coordinate]``. ParameterError for a direction of two units."""
        n = 2 * len(names.COORDINATES)
        owner: dict[int, str] = {}
        for unit, (dirs, _row) in units.items():
            for d in dirs:
                i = direction_index(d)
                if i in owner:
                    raise ParameterError(f"parameter 'fatigue.units.{unit}.directions': direction '{d}' is "
                                         f"already in unit '{owner[i]}' (a direction belongs to one unit)")
                owner[i] = unit
        ordered: list[tuple[str, tuple, str]] = []     # (name, members, row) by first direction
        seen: set[str] = set()
        for i in range(n):
            unit = owner.get(i)
            if unit is None:
                ordered.append((direction_label(i), (i,), group_of[i // 2]))
            elif unit not in seen:
                seen.add(unit)
                ordered.append((unit, tuple(sorted(j for j, u in owner.items() if u == unit)), units[unit][1]))
        unit_of = [0] * n
        for k, (_name, members, _row) in enumerate(ordered):
            for j in members:
                unit_of[j] = k
        return cls(tuple(u[0] for u in ordered), tuple(u[2] for u in ordered), tuple(u[1] for u in ordered),
                   tuple(unit_of))

    @property
    def joined(self) -> bool:
        """Some unit serves more than one direction."""
        return any(len(m) > 1 for m in self.members)


def read_units(rd: ParamReader, flat: Mapping, group_of, groups) -> UnitMap:
    """``fatigue.unit_map`` and ``fatigue.units.<unit>.directions|row`` (see module doc)."""
    preset = rd.string("unit_map", "none", choices=UNIT_MAPS,
                       description="preset map of coordinate directions to muscle-group units")
    units = _preset(preset)
    prefix = rd.key("units.")
    declared = sorted({k[len(prefix):].split(".")[0] for k in flat if k.startswith(prefix)})
    for unit in declared:
        if not unit.isidentifier():
            raise ParameterError(f"parameter '{prefix}{unit}': a unit name must be a plain identifier")
        dirs = rd.strings(f"units.{unit}.directions")
        if not dirs:
            raise ParameterError(f"parameter '{prefix}{unit}.directions' must list at least one direction")
        for d in dirs:
            try:
                direction_index(d)
            except KeyError:
                raise ParameterError(f"parameter '{prefix}{unit}.directions': '{d}' is not a coordinate "
                                     "direction (a name of names.COORDINATES followed by + or -, "
                                     "e.g. arm_flex_r+)") from None
        if len(set(dirs)) != len(dirs):
            raise ParameterError(f"parameter '{prefix}{unit}.directions' lists a direction twice: {dirs}")
        first = names.COORDINATES.index(dirs[0][:-1])
        row = rd.string(f"units.{unit}.row", group_of[first], choices=groups)
        units[unit] = (tuple(dirs), row)
    labels = {direction_label(i) for i in range(2 * len(names.COORDINATES))}
    for unit in units:
        if unit in labels:
            raise ParameterError(f"parameter '{prefix}{unit}': a unit may not be named like a direction")
    return UnitMap.build(units, group_of)


class UnitLoad:
    """TL (72,) of the directions -> TL (n_units,) of the units (module doc: combined load)."""

    def __init__(self, unit_map: UnitMap):
        members = unit_map.members
        self.n = len(members)
        self._single_units = np.array([k for k, m in enumerate(members) if len(m) == 1], dtype=int)
        self._single_dirs = np.array([m[0] for m in members if len(m) == 1], dtype=int)
        multi = [(k, m) for k, m in enumerate(members) if len(m) > 1]
        self._multi_units = np.array([k for k, _ in multi], dtype=int)
        width = max((len(m) for _, m in multi), default=0)
        pad = 2 * len(names.COORDINATES)       # index of an appended zero load
        self._multi_dirs = np.array([list(m) + [pad] * (width - len(m)) for _, m in multi], dtype=int)
        self._identity = not multi and np.array_equal(self._single_dirs, np.arange(self.n))

    def __call__(self, tl_directions: np.ndarray) -> np.ndarray:
        tl = np.asarray(tl_directions, float).reshape(-1)
        if self._identity:
            return tl.copy()
        out = np.empty(self.n)
        out[self._single_units] = tl[self._single_dirs]
        if len(self._multi_units):
            ext = np.append(tl, 0.0)[self._multi_dirs]
            out[self._multi_units] = np.minimum(np.sqrt((ext * ext).sum(axis=1)), 1.0)
        return out
