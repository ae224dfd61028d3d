"""``fatigue-dhm ergonomics``: RULA, REBA and EN 1005-4 of one posture (with ``--static``,
ISO 11226's zones and maximum holding times too).

Unnamed coordinates are 0 (standing, arms hanging); angles in degrees, OpenSim names and
signs (core/model/names.py), each inside its range of motion (core/model/human.py ``ROM_DEG``, as for
``fatigue-dhm strength``). The operator is the default (male, 1.75 m, 75 kg) unless
``--preset`` says otherwise; orientations do not depend on it, the hand position relative to
the shoulder (lower arm 'out to the side') slightly does.
"""

from __future__ import annotations

import json

import numpy as np

from ..core.model import names
from ..errors import UsageError
from .coordinate_args import posture_values, preset_value


def _settings(args):
    from ..core.analysis.ergonomics.settings import ErgonomicsSettings

    flat = {"ergonomics.coupling": args.coupling, "ergonomics.arm_supported": args.arm_supported,
            "ergonomics.static": "true" if args.static else "false",
            "ergonomics.repeated": "true" if args.repeated else "false",
            "ergonomics.frequency_per_min": args.frequency, "ergonomics.shock": args.shock,
            "ergonomics.rapid_changes": args.rapid_changes}
    return ErgonomicsSettings.from_params(flat)


def score_posture(posture_deg: dict[str, float], load_kg: float = 0.0, settings=None, human=None) -> dict:
    """{"rula": {...}, "reba": {...}, "en1005": {...}, "angles_deg": {...}} of one posture."""
    from ..core.analysis.ergonomics import assess, en1005, iso11226, reba, rula
    from ..core.analysis.ergonomics import tables as tb
    from ..core.analysis.ergonomics.mapping import body_angles, posture_coordinates
    from ..core.analysis.ergonomics.settings import ErgonomicsSettings
    from ..core.model.human import build_human

    cfg = settings or ErgonomicsSettings()
    human = human or build_human()
    q = posture_coordinates(posture_deg)
    a = body_angles(human, q)
    freq = max(cfg.frequency_per_min, 0.0)
    factors = assess.TaskFactors(freq, cfg.static == "true", cfg.repeated == "true", 0, "command line")
    loads = {"r": np.array([load_kg]), "l": np.array([load_kg])}
    # REBA's load is the load handled: the one given, not both hands' sum
    sc = {}
    for s in names.SIDES:
        sc[f"rula_{s}"] = rula.score(a, s, cfg, loads[s], factors.static, factors.repeated)
        sc[f"reba_{s}"] = reba.score(a, s, cfg, np.array([load_kg]), factors.static, factors.repeated)
    out = {}
    for m in ("rula", "reba"):
        side = "r" if sc[f"{m}_r"]["final"][0] >= sc[f"{m}_l"]["final"][0] else "l"
        d = {k: int(v[0]) for k, v in sc[f"{m}_{side}"].items()}
        d["side"] = side
        d["left"] = {k: int(v[0]) for k, v in sc[f"{m}_l"].items()}
        d["right"] = {k: int(v[0]) for k, v in sc[f"{m}_r"].items()}
        out[m] = d
    out["rula"]["action"] = rula.action_text(out["rula"]["action_level"])
    out["reba"]["risk"] = reba.risk(out["reba"]["action_level"])
    out["reba"]["action"] = reba.action_text(out["reba"]["action_level"])
    zones = en1005.score(a, freq)
    out["en1005"] = {k: en1005.zone_name(v[0]) for k, v in zones.items()}
    out["en1005"]["frequency_per_min"] = freq
    if factors.static:
        iso = iso11226.score(a, np.zeros(1), cfg.neutral_deg)
        out["iso11226"] = {p: iso11226.zone_name(iso[p][0]) for p in iso11226.PARTS}
        for p, angle, pts in (("trunk", "trunk_flexion", tb.ISO11226_TRUNK_HOLD_S),
                              ("head", "head_inclination", tb.ISO11226_HEAD_HOLD_S)):
            limit = float(iso11226.max_holding_time_s(a[angle][0], pts))
            out["iso11226"][f"{p}_max_hold_s"] = None if np.isinf(limit) else limit  # None: no limit
    out["angles_deg"] = {k: round(float(v[0]), 3) for k, v in a.items()}
    out["load_kg"] = load_kg
    return out


def format_text(res: dict) -> str:
    r, b = res["rula"], res["reba"]
    lines = [f"RULA (McAtamney & Corlett 1993), {'right' if r['side'] == 'r' else 'left'} side (the higher):",
             "  body parts: " + ", ".join(f"{p} {r[p]}" for p in
                                          ("upper_arm", "lower_arm", "wrist", "wrist_twist", "neck", "trunk", "legs")),
             f"  table A {r['posture_a']}, muscle use +{r['muscle_use']}, force +{r['force']} "
             f"-> score C {r['score_c']}; "
             f"table B {r['posture_b']} -> score D {r['score_d']}",
             f"  final score {r['final']}, action level {r['action_level']}: {r['action']}",
             f"REBA (Hignett & McAtamney 2000), {'right' if b['side'] == 'r' else 'left'} arm:",
             "  body parts: " + ", ".join(f"{p} {b[p]}" for p in
                                          ("neck", "trunk", "legs", "upper_arm", "lower_arm", "wrist")),
             f"  table A {b['posture_a']} + load {b['load']} = score A {b['score_a']}; table B {b['posture_b']} + "
             f"coupling {b['coupling']} = score B {b['score_b']}; table C {b['table_c']} + activity {b['activity']}",
             f"  final score {b['final']}, risk {b['risk']} (action level {b['action_level']}): action {b['action']}",
             f"EN 1005-4 at {res['en1005']['frequency_per_min']:g} movements/min: right upper arm "
             f"{res['en1005']['upper_arm_r']}, left upper arm {res['en1005']['upper_arm_l']}, "
             f"trunk {res['en1005']['trunk']}"]
    if "iso11226" in res:
        iso = res["iso11226"]

        def hold(p):
            s = iso[f"{p}_max_hold_s"]
            return "no limit" if s is None else f"held at most {s:g} s"
        lines.append(f"ISO 11226 (static posture): trunk {iso['trunk']} ({hold('trunk')}), head {iso['head']} "
                     f"({hold('head')}), neck {iso['neck']}")
    return "\n".join(lines)


def run_ergonomics(args) -> int:
    from ..core.model.human import HumanModel

    posture = posture_values(args.posture or [])
    if not (np.isfinite(args.load_kg) and args.load_kg >= 0):
        raise UsageError(f"--load-kg {args.load_kg}: must be a finite number >= 0")
    if not (np.isfinite(args.frequency) and args.frequency >= 0):
        raise UsageError(f"--frequency {args.frequency}: must be a finite number >= 0")
    cfg = _settings(args)
    if args.preset:
        preset_value(args.preset)
    human = HumanModel.from_params({"human.preset": args.preset}) if args.preset else None
    res = score_posture(posture, args.load_kg, cfg, human)
    print(json.dumps(res, indent=1) if args.json else format_text(res))
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "ergonomics", help="RULA, REBA and EN 1005-4 of one posture",
        description="Score one posture (unnamed coordinates at 0) with RULA, REBA and the EN 1005-4 zones: "
                    "body-part scores, table scores, final score and action level.")
    p.add_argument("--posture", nargs="*", action="extend", metavar="COORD=DEG",
                   help="coordinate angles in degrees, OpenSim names (repeats add up)")
    p.add_argument("--load-kg", type=float, default=0.0, help="load or force on the hands, kg (default 0)")
    p.add_argument("--static", action="store_true",
                   help="posture held longer than 1 min (muscle use / activity +1; ISO 11226 zones)")
    p.add_argument("--repeated", action="store_true", help="action repeated 4 times a minute or more")
    p.add_argument("--frequency", type=float, default=0.0, help="movements per minute for EN 1005-4 (default 0)")
    p.add_argument("--coupling", default="good", choices=("good", "fair", "poor", "unacceptable"),
                   help="REBA coupling (default good)")
    p.add_argument("--arm-supported", action="store_true", help="upper arm supported or person leaning (−1)")
    p.add_argument("--shock", action="store_true", help="load with shock or rapid build-up")
    p.add_argument("--rapid-changes", action="store_true",
                   help="REBA activity: rapid large-range changes in posture or an unstable base (+1)")
    p.add_argument("--preset", default="", help="operator preset, e.g. female-p5 (default: male 1.75 m 75 kg)")
    p.add_argument("--json", action="store_true", help="print the scores as JSON")
    p.set_defaults(func=run_ergonomics)
