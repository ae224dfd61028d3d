"""``fatigue-dhm params``: the parameter file a bag was recorded with, to re-run it; or, with
``--describe``, every parameter a configuration's run reads, without a running graph.

    fatigue-dhm params bags/reference -o rerun.yaml
    fatigue-dhm simulate rerun.yaml --bag bags/rerun        # or: fatigue-dhm launch rerun.yaml ...
    fatigue-dhm params --describe config/reference.yaml     # key, type, value, default, unit, range, description

``--describe`` lists the configuration tree of the file (core/runtime/config_tree.py: every key the
nodes declare, and ``analyze``'s ``ergonomics.*``), so it shows what ``fatigue-dhm param list``
shows on the running nodes, with the descriptions of their parameter descriptors. A file
with a wrong key or value fails as ``simulate`` would, naming the key (exit 2).

A bag of this version stores every parameter with its resolved default and the version
and commit that made it (core/runtime/provenance.py). The file is written, then checked by this
version's readers: a parameter it no longer knows fails with exit 2, naming the key and
both versions.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import UsageError
from .output import write_output


def register(sub) -> None:
    p = sub.add_parser("params", help="write the ros__parameters file a bag was recorded with; --describe: "
                                      "every parameter of a configuration",
                       description="Extract the run's full parameters from a bag's custom metadata "
                                   "as a ros__parameters YAML file, loadable by simulate, launch "
                                   "and --ros-args --params-file: a bag alone re-runs its result. "
                                   "With --describe [CONFIG]: every parameter a run of CONFIG reads "
                                   "(key, type, value, default, unit, range or choices, description), "
                                   "offline; `fatigue-dhm param` asks a running node.")
    p.add_argument("bag", nargs="?", help="rosbag2 directory of a run (with --describe: a configuration file, "
                                          "default the installed reference scenario)")
    p.add_argument("-o", "--output", help="YAML file to write ('-' for stdout); with --describe: the table "
                                          "(default stdout)")
    p.add_argument("--describe", action="store_true",
                   help="describe every parameter of the configuration BAG names instead")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.describe:
        return run_describe(args)
    if args.bag is None or args.output is None:
        raise UsageError("give a bag and -o FILE (or --describe [CONFIG])")
    from ..core.bagio.bag import open_bag, params_from_metadata
    from ..core.config.params import dump_params
    from ..core.runtime.provenance import check_rerun, describe_software

    with open_bag(args.bag, damaged_ok=True) as reader:   # the parameters only: a damaged chunk loses none
        flat = params_from_metadata(reader.metadata)
        made_by = reader.metadata.get("software")
    # where a launched run was recorded is not part of the experiment
    flat = {k: v for k, v in flat.items() if k not in ("recorder.path", "launch.record")}
    text = (f"# parameters of the run recorded in {args.bag}\n# made by {describe_software(made_by)}\n"
            + dump_params(flat))
    write_output(args.output, text)
    if args.output != "-":
        print(f"wrote {args.output}: {len(flat)} parameters of {args.bag}")
    # written either way (nothing lost: a parameter this version no longer has can be removed by hand)
    check_rerun(flat, made_by)
    return 0


def run_describe(args) -> int:
    from ..core.config.params import load_params
    from ..core.runtime.config_tree import declarations
    from ..core.runtime.param_reference import key_table
    from ..launch_defaults import default_config

    config = Path(args.bag) if args.bag is not None else default_config()
    flat = load_params(config)
    reads = declarations(flat)
    table = key_table(reads, values=flat, joined=False)
    write_output(args.output or "-", f"Parameters of {config} ({len(reads)} keys)\n\n" + table)
    return 0
