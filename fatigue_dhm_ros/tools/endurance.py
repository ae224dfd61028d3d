"""CLI subcommands ``endurance`` and ``fatigue-curve``: the 3CC-r model of one joint group.

    fatigue-dhm endurance --joint shoulder --load 0.7 [--json]
    fatigue-dhm fatigue-curve --joint shoulder --load 0.7 --duration 300 --out DIR \
        [--work 10 --rest 5] [--dt 0.01]

``--joint`` is a fatigue group (shoulder, elbow, hand, trunk, knee, ankle, general) or a
coordinate name (mapped to its default group, e.g. ``arm_add_r`` -> shoulder).
``--params FILE`` reads ``fatigue.groups.*`` overrides from a ros__parameters file.

``endurance`` prints the closed-form endurance time in seconds (``inf`` when the load
is at or below the asymptote R/(F+R)); with ``--json`` it prints
``{"joint", "group", "load", "endurance_time_s", "F", "R", "min_fatiguing_load"}`` where
an infinite endurance time is JSON ``null`` (JSON has no infinity).

``fatigue-curve`` writes ``DIR/fatigue_curve.csv`` (columns t, MA, MR, MF, capacity,
target_load) and ``DIR/fatigue_curve.png`` (like Fig. 2 of the reference paper: the
three compartments, the residual capacity and the target load against time).
Bad input exits with status 2 and writes nothing.
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

from ..core.config.params import load_params
from ..core.model import fatigue, names
from ..errors import UsageError


def _group_params(joint: str, params_file: str | None) -> tuple[str, tuple]:
    flat = load_params(params_file) if params_file else {}
    config = fatigue.FatigueConfig.from_params(flat)
    if joint in config.groups:
        group = joint
    elif joint in names.COORDINATES:
        group = config.group_of[names.COORDINATES.index(joint)]
    else:
        raise UsageError(f"unknown joint '{joint}': use a group ({', '.join(config.groups)}) "
                         "or a coordinate name (e.g. arm_add_r)")
    return group, config.groups[group]


def _check_load(load: float) -> None:
    if not (math.isfinite(load) and 0.0 < load <= 1.0):
        raise UsageError(f"--load must be a fraction of maximum in (0, 1], got {load}")


def run_endurance(args) -> int:
    _check_load(args.load)
    group, (F, R, _r) = _group_params(args.joint, args.params)
    et = fatigue.endurance_time(F, R, args.load)
    if args.json:
        print(json.dumps({
            "joint": args.joint, "group": group, "load": args.load,
            "endurance_time_s": None if math.isinf(et) else et,
            "F": F, "R": R, "min_fatiguing_load": R / (F + R) if F + R > 0 else 1.0,
        }))
    else:
        print("inf" if math.isinf(et) else f"{et:.3f}")
    return 0


def run_fatigue_curve(args) -> int:
    _check_load(args.load)
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f"--duration must be > 0 s, got {args.duration}")
    if not (math.isfinite(args.dt) and 0 < args.dt <= args.duration):
        raise UsageError(f"--dt must be in (0, duration], got {args.dt}")
    if (args.work is None) != (args.rest is None):
        raise UsageError("--work and --rest go together")
    if args.work is not None and not (args.work > 0 and args.rest >= 0):
        raise UsageError(f"--work must be > 0 and --rest >= 0, got {args.work}, {args.rest}")
    if args.r is not None and not args.r >= 1.0:
        raise UsageError(f"--r must be >= 1, got {args.r}")
    group, (F, R, r) = _group_params(args.joint, args.params)
    if args.r is not None:
        r = args.r
    curve = fatigue.simulate_curve(F, R, r, args.load, args.duration, args.dt,
                                   work=args.work, rest=args.rest)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = out / "fatigue_curve.csv", out / "fatigue_curve.png"
    with csv_path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "MA", "MR", "MF", "capacity", "target_load"])
        for row in zip(curve["t"], curve["MA"], curve["MR"], curve["MF"], curve["capacity"], curve["TL"]):
            w.writerow([f"{v:.6g}" for v in row])
    label = group if args.joint == group else f"{args.joint} ({group})"
    _plot(curve, png_path, f"{label}: F={F:g}/s, R={R:g}/s, r={r:g}, "
          f"load {args.load:g}" + (f", {args.work:g} s on / {args.rest:g} s off" if args.work else ""))
    print(f"wrote {csv_path} and {png_path}")
    return 0


def _plot(curve: dict, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    t = curve["t"]
    ax.plot(t, 100 * curve["MA"], color="tab:green", label="$M_A$ active")
    ax.plot(t, 100 * curve["MR"], color="tab:orange", label="$M_R$ resting")
    ax.plot(t, 100 * curve["MF"], color="tab:red", label="$M_F$ fatigued")
    ax.plot(t, 100 * curve["capacity"], color="k", lw=1.5, label="capacity $1-M_F$")
    ax.plot(t, 100 * curve["TL"], color="tab:blue", ls="--", lw=1, label="target load")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("% of maximum")
    ax.set_ylim(-2, 102)
    ax.set_xlim(t[0], t[-1])
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="center right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def register(subparsers) -> None:
    """Add the ``endurance`` and ``fatigue-curve`` subcommands to an argparse subparsers object."""
    joint_help = ("fatigue group (shoulder, elbow, hand, trunk, knee, ankle, general) "
                  "or coordinate name")
    p = subparsers.add_parser(
        "endurance", help="closed-form 3CC endurance time of a sustained load",
        description="Print the endurance time (s) of a sustained load with the 3CC model "
                    "(Xia & Frey-Law 2008; Frey-Law et al. 2012 Table 1 parameters); "
                    "'inf' at or below the asymptote R/(F+R).")
    p.add_argument("--joint", required=True, help=joint_help)
    p.add_argument("--load", required=True, type=float, help="target load, fraction of maximum in (0, 1]")
    p.add_argument("--json", action="store_true", help="print JSON (infinite time as null)")
    p.add_argument("--params", help="ros__parameters file with fatigue.groups.* overrides")
    p.set_defaults(func=run_endurance)

    p = subparsers.add_parser(
        "fatigue-curve", help="simulate one 3CC-r unit and write CSV + PNG (Fig. 2 style)",
        description="Simulate the 3CC-r model of one joint group under a constant or "
                    "intermittent load; write fatigue_curve.csv and fatigue_curve.png to --out.")
    p.add_argument("--joint", required=True, help=joint_help)
    p.add_argument("--load", required=True, type=float, help="target load, fraction of maximum in (0, 1]")
    p.add_argument("--duration", type=float, default=300.0, help="simulated time, s (default 300)")
    p.add_argument("--out", required=True, help="output directory (created)")
    p.add_argument("--work", type=float, help="intermittent: seconds at --load per cycle (with --rest)")
    p.add_argument("--rest", type=float, help="intermittent: seconds at zero load per cycle (with --work)")
    p.add_argument("--dt", type=float, default=0.01, help="time step, s (default 0.01)")
    p.add_argument("--r", type=float, help="rest recovery factor r (default: the group's)")
    p.add_argument("--params", help="ros__parameters file with fatigue.groups.* overrides")
    p.set_defaults(func=run_fatigue_curve)


def main(argv=None) -> int:
    """Stand-alone entry (``python -m fatigue_dhm_ros.tools.endurance endurance ...``): the CLI's."""
    from ..cli import main as cli_main

    return cli_main(argv)


if __name__ == "__main__":
    sys.exit(main())
