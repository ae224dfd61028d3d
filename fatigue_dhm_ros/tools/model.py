"""``fatigue-dhm model``: write the URDF of an operator.

Without ``--preset``, the defaults are a man of 1.75 m and 75 kg: the same as a scenario
without ``human.*`` parameters (HumanModel.from_params), so the two build the same human. They are
stated in the help and, when used, in the output (stderr for ``-o -``)."""

from __future__ import annotations

import sys

from ..core.model.anthropometry import ANSUR_II_PRESETS, SEXES
from ..core.model.human import HumanModelError, build_human, build_preset
from .output import write_output

DEFAULTS = {"stature": 1.75, "mass": 75.0, "sex": "male"}
"""The body without --preset, as HumanModel.from_params's defaults of human.stature/mass/sex."""


def register(sub) -> None:
    p = sub.add_parser("model", help="write the URDF of a digital human scaled to an operator",
                       description="Build the de Leva 1996 digital human for a stature, mass and "
                                   "sex (or an ANSUR II percentile preset) and write its URDF. Without "
                                   "--preset, what is not given is a man's default: 1.75 m, 75 kg, male "
                                   "(as a scenario without human.* parameters); the output says which "
                                   "defaults it used.")
    p.add_argument("--stature", type=float, help=f"stature in m (default {DEFAULTS['stature']})")
    p.add_argument("--mass", type=float, help=f"body mass in kg (default {DEFAULTS['mass']:g})")
    p.add_argument("--sex", choices=SEXES, help=f"segment parameters of de Leva's men or women "
                                                f"(default {DEFAULTS['sex']})")
    p.add_argument("--preset", help=f"ANSUR II percentile: {', '.join(ANSUR_II_PRESETS)} (its own stature, "
                                    f"mass and sex)")
    p.add_argument("-o", "--output", required=True, help="URDF file to write ('-' for stdout)")
    p.set_defaults(func=run)


def run(args) -> int:
    given = {k: getattr(args, k) for k in DEFAULTS if getattr(args, k) is not None}
    if args.preset:
        if given:
            raise HumanModelError(f"give either --preset or --{'/--'.join(given)}, not both "
                                  f"(a preset has its own stature, mass and sex)")
        human = build_preset(args.preset)
    else:
        human = build_human(**{**DEFAULTS, **given})
    write_output(args.output, human.urdf)
    defaults = [k for k in DEFAULTS if k not in given and not args.preset]
    note = f" (defaults: {', '.join(f'{k} {DEFAULTS[k]}' for k in defaults)})" if defaults else ""
    if args.output != "-":
        print(f"wrote {args.output}: {human.sex}, {human.stature:.3f} m, {human.mass:.1f} kg, "
              f"{human.model.nv - 6} actuated coordinates{note}")
    elif note:
        print(f"fatigue-dhm model: {human.sex}, {human.stature:.3f} m, {human.mass:.1f} kg{note}", file=sys.stderr)
    return 0
