"""``fatigue-dhm population``: print a sample of operators (ANSUR II body size, strength and
fatigability between subjects; core/model/population.py), to see and reuse a study's sample.

    fatigue-dhm population --sex both --n 8 --seed 1 --json
"""

from __future__ import annotations

import json
import sys


def register(sub) -> None:
    p = sub.add_parser("population", help="sample operators (ANSUR II stature and mass, strength, fatigability)",
                       description="Sample operators: per sex a bivariate normal on stature and log body "
                                   "mass with ANSUR II's means, SDs and correlation; a strength factor "
                                   "and an endurance-time factor between subjects (core/model/population.py).")
    p.add_argument("--sex", choices=("male", "female", "both"), default="both",
                   help="male, female or both (default): balanced, the sexes alternate (op000 male, op001 "
                        "female, ...), an odd --n has one man more; operator i is the same person as "
                        "operator i of its sex's own sample (same seed)")
    p.add_argument("--n", type=int, required=True, help="number of operators (>= 1)")
    p.add_argument("--seed", type=int, default=0, help="seed (>= 0); the same seed gives the same sample")
    p.add_argument("--strength-cv", type=float, default=None,
                   help="between-subject CV of strength of the coordinates without a published CV of their own")
    p.add_argument("--endurance-cv", type=float, default=None,
                   help="between-subject CV of endurance time of the 3CC groups without one of their own")
    p.add_argument("--no-group-cvs", action="store_true",
                   help="one CV for every group (--strength-cv, --endurance-cv) instead of the per-group CVs "
                        "of core/model/between_subject.py")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..core.model.population import ENDURANCE_CV, STRENGTH_CV, sample

    ops, resampled = sample(args.n, args.sex, args.seed,
                            STRENGTH_CV if args.strength_cv is None else args.strength_cv,
                            ENDURANCE_CV if args.endurance_cv is None else args.endurance_cv,
                            group_cvs=not args.no_group_cvs)
    if args.json:
        json.dump({"operators": [o.as_dict() for o in ops], "resampled": resampled, "seed": args.seed,
                   "sex": args.sex}, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    print(f"{'id':<6} {'sex':<6} {'stature m':>9} {'mass kg':>8} {'strength':>8} {'endurance':>9}")
    for o in ops:
        print(f"{o.id:<6} {o.sex:<6} {o.stature:9.3f} {o.mass:8.1f} {o.strength_scale:8.3f} {o.endurance_scale:9.3f}")
    men = sum(o.sex == "male" for o in ops)
    print(f"{len(ops)} operators ({men} men, {len(ops) - men} women; --sex {args.sex}), seed {args.seed}; "
          f"{resampled} draws outside the model's range resampled; "
          "strength and endurance: the factors of the groups without a CV of their own (--json: every group)")
    return 0
