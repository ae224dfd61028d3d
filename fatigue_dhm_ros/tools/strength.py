"""``fatigue-dhm strength``: Γ_max of every coordinate, both directions, for one operator.

    fatigue-dhm strength (--preset NAME | --stature M --mass KG --sex S) [--age Y]
        [--posture COORD=DEG ...] [--velocity COORD=DEG_PER_S ...] [--params FILE] [--json]

Coordinates not named in ``--posture`` are at 0 (standing, arms hanging), and at rest
unless named in ``--velocity`` (deg/s; > 0 moves along +q, so it is concentric for the
positive direction). Prints N·m with the name of each direction (``arm_add_r``: positive
"adduction", negative "abduction"); ``--json`` prints ``{"operator": {...}, "coordinates":
{name: {"positive": x, "negative": y, "positive_name": "...", "negative_name": "..."}}}``.
``--params FILE`` reads ``strength.*`` from a ros__parameters file. Unknown coordinates,
angles outside the range of motion (core/model/human.py ROM_DEG), non-numbers and bad operator
values exit with status 2 and a message naming the argument.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..core.config.params import load_params
from ..core.model import names
from ..core.model.anthropometry import ANSUR_II_PRESETS, MASS_RANGE_KG, SEXES, STATURE_RANGE_M
from ..core.model.human import base_name
from ..core.model.strength import AGE_RANGE_Y, StrengthModel
from ..core.model.strength_sources import DIRECTION_NAMES
from ..errors import UsageError
from .coordinate_args import coordinate_values, posture_values, preset_value


def register(sub) -> None:
    p = sub.add_parser("strength", help="maximum joint torques Γ_max of an operator, every coordinate",
                       description="Print Γ_max (N·m) of every coordinate in both directions for an "
                                   "operator at a posture and joint velocities (docs/reference/strength-table.md).")
    p.add_argument("--preset", help=f"ANSUR II percentile: {', '.join(ANSUR_II_PRESETS)}")
    p.add_argument("--stature", help="stature in m")
    p.add_argument("--mass", help="body mass in kg")
    p.add_argument("--sex", help=f"one of {', '.join(SEXES)}")
    p.add_argument("--age", help="age in years for Harbo's regressions (default: strength.age, 30)")
    p.add_argument("--posture", nargs="+", action="extend", default=[], metavar="COORD=DEG",
                   help="joint angles in degrees, OpenSim signs (e.g. arm_add_r=-30 elbow_flex_r=90)")
    p.add_argument("--velocity", nargs="+", action="extend", default=[], metavar="COORD=DEG_PER_S",
                   help="joint velocities in deg/s (> 0 along +q)")
    p.add_argument("--params", help="ros__parameters file with strength.* overrides")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise UsageError(f"{what}: '{text}' is not a number") from None
    if not math.isfinite(value):
        raise UsageError(f"{what}: '{text}' is not a finite number")
    return value


def _operator(args) -> tuple[float, float, str, str]:
    """(mass kg, stature m, sex, label)."""
    if args.preset:
        if args.stature is not None or args.mass is not None or args.sex is not None:
            raise UsageError("give either --preset or --stature/--mass/--sex, not both")
        stature, mass, _breadth, sex = preset_value(args.preset)
        return mass, stature, sex, args.preset
    missing = [o for o, v in (("--stature", args.stature), ("--mass", args.mass), ("--sex", args.sex)) if v is None]
    if missing:
        raise UsageError(f"give --preset NAME, or --stature, --mass and --sex (missing {', '.join(missing)})")
    stature = _number(args.stature, "--stature")
    mass = _number(args.mass, "--mass")
    if not STATURE_RANGE_M[0] <= stature <= STATURE_RANGE_M[1]:
        raise UsageError(f"--stature {stature:g} m is outside the plausible adult range "
                         f"[{STATURE_RANGE_M[0]}, {STATURE_RANGE_M[1]}] m")
    if not MASS_RANGE_KG[0] <= mass <= MASS_RANGE_KG[1]:
        raise UsageError(f"--mass {mass:g} kg is outside the plausible adult range "
                         f"[{MASS_RANGE_KG[0]}, {MASS_RANGE_KG[1]}] kg")
    if args.sex not in SEXES:
        raise UsageError(f"--sex '{args.sex}': one of {', '.join(SEXES)}")
    return mass, stature, args.sex, f"{args.sex}, {stature:g} m, {mass:g} kg"


def gamma_table(model: StrengthModel, posture_deg: dict, velocity_deg_s: dict) -> dict:
    """{coordinate: {positive, negative, positive_name, negative_name}} at a posture (deg) and
    velocities (deg/s); coordinates not given are at 0."""
    q, qd = np.zeros(len(names.COORDINATES)), np.zeros(len(names.COORDINATES))
    for c, v in posture_deg.items():
        q[names.COORDINATES.index(c)] = math.radians(v)
    for c, v in velocity_deg_s.items():
        qd[names.COORDINATES.index(c)] = math.radians(v)
    g = model.max_torque(q, qd)
    out = {}
    for i, c in enumerate(names.COORDINATES):
        pos, neg = DIRECTION_NAMES[base_name(c)]
        out[c] = {"positive": float(g[i, 0]), "negative": float(g[i, 1]),
                  "positive_name": pos, "negative_name": neg}
    return out


def run(args) -> int:
    mass, stature, sex, label = _operator(args)
    posture = posture_values(args.posture)
    velocity = coordinate_values(args.velocity, "--velocity", "degrees per second")
    flat = load_params(args.params) if args.params else {}
    flat = {k: v for k, v in flat.items() if k.startswith("strength.")}
    if args.age is not None:
        age = _number(args.age, "--age")
        if not AGE_RANGE_Y[0] <= age <= AGE_RANGE_Y[1]:
            raise UsageError(f"--age {age:g} y is outside the ages of Harbo's sample "
                             f"[{AGE_RANGE_Y[0]:g}, {AGE_RANGE_Y[1]:g}] y, whose regressions scale the rows")
        flat["strength.age"] = age
    model = StrengthModel.from_params(flat, mass, stature, sex)
    table = gamma_table(model, posture, velocity)
    if args.json:
        print(json.dumps({"operator": {"label": label, "mass_kg": mass, "stature_m": stature, "sex": sex,
                                       "age_y": model.config.age},
                          "posture_deg": posture, "velocity_deg_s": velocity, "coordinates": table}, indent=1))
        return 0
    print(f"Γ_max, N·m: {label}, age {model.config.age:g} y"
          + (f"; posture {', '.join(f'{c}={v:g}°' for c, v in posture.items())}" if posture else "; posture 0")
          + (f"; velocity {', '.join(f'{c}={v:g}°/s' for c, v in velocity.items())}" if velocity else ""))
    print(f"{'coordinate':18s} {'positive direction':>20s} {'N·m':>7s}   {'negative direction':>20s} {'N·m':>7s}")
    for c, row in table.items():
        print(f"{c:18s} {row['positive_name']:>20s} {row['positive']:7.1f}   "
              f"{row['negative_name']:>20s} {row['negative']:7.1f}")
    return 0
