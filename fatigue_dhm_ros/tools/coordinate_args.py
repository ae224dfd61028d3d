"""``COORD=VALUE`` command-line arguments (``--posture``, ``--velocity``) and the operator
``--preset``, parsed and checked in one place for every tool (postures also against the range
of motion): a bad one is a UsageError naming the option and the argument (``cli.main`` prints
it as one line, exit code 2)."""

from __future__ import annotations

import math

from ..core.model import names
from ..errors import UsageError


def coordinate_values(items: list[str], option: str, unit: str) -> dict[str, float]:
    """``["arm_flex_r=45", ...]`` → ``{"arm_flex_r": 45.0}``; ``unit`` names the value in the
    messages ("degrees", "degrees per second"). Refused: no '=', an unknown coordinate, a
    value that is not a finite number, a coordinate given twice (a typo more often than not;
    silently keeping one of the two would hide it)."""
    out: dict[str, float] = {}
    for item in items:
        coord, sep, text = item.partition("=")
        where = f"{option} '{item}'"
        if not sep:
            raise UsageError(f"{where}: expected COORD=VALUE in {unit}, e.g. arm_flex_r=45")
        if coord not in names.COORDINATES:
            raise UsageError(f"{where}: '{coord}' is not a coordinate "
                             f"(names as in OpenSim, e.g. arm_flex_r, elbow_flex_r, lumbar_extension)")
        if coord in out:
            raise UsageError(f"{where}: {coord} given twice")
        try:
            value = float(text)
        except ValueError:
            raise UsageError(f"{where}: '{text}' is not a number of {unit}") from None
        if not math.isfinite(value):
            raise UsageError(f"{where}: '{text}' is not a finite number of {unit}")
        out[coord] = value
    return out


def posture_values(items: list[str], option: str = "--posture") -> dict[str, float]:
    """:func:`coordinate_values` in degrees, each angle also inside its coordinate's range of
    motion (core/model/human.py ``ROM_DEG``): a posture the model cannot take is refused, not
    scored or evaluated as if it could (``arm_add_r=500`` is not 140° of adduction)."""
    from ..core.model.human import ROM_DEG

    out = coordinate_values(items, option, "degrees")
    for coord, value in out.items():
        lo, hi = ROM_DEG[names.base_name(coord)]
        if not lo <= value <= hi:
            raise UsageError(f"{option} '{coord}={value:g}': outside the range of motion of {coord}, "
                             f"[{lo}, {hi}] deg")
    return out


def preset_value(name: str, option: str = "--preset") -> tuple:
    """The ANSUR II preset ``name`` (core/model/anthropometry.py: stature, mass, breadth, sex), or a
    UsageError naming the option and listing the presets."""
    from ..core.model.anthropometry import ANSUR_II_PRESETS

    if name not in ANSUR_II_PRESETS:
        raise UsageError(f"{option} '{name}': unknown preset (one of {', '.join(ANSUR_II_PRESETS)})")
    return ANSUR_II_PRESETS[name]
