"""Cost of the fatigue-aware posture adaptation per step (issue #20: at most 10 % of a step).

    .venv/bin/python bench/bench_adaptation.py [--config CONFIG] [--steps N] [--block B]

A/B in one process: two in-process loops (core/runtime/loop.py) of the same scenario, one with
``controller.adaptation.model: none`` and one with ``static_effort``, stepped in alternating
blocks of B steps (so that the load of a shared machine hits both alike) after a warm-up of
one block each. Printed: CPU time (``time.process_time``) per step of each, the difference
as a share of the bound-only step, and the CPU time inside ``PostureAdaptation.advance``
alone (its own share). Default: config/fuller_reaching.yaml (the most motion tasks, so
the largest null-space basis), 3000 steps each.
"""
import argparse
import time

from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario


def timed(advance, spent):
    def wrapper(*args, **kwargs):
        t = time.process_time()
        try:
            return advance(*args, **kwargs)
        finally:
            spent[0] += time.process_time() - t
    return wrapper


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default="config/fuller_reaching.yaml")
    ap.add_argument("--steps", type=int, default=3000, help="measured steps of each variant")
    ap.add_argument("--block", type=int, default=100, help="steps per alternating block")
    args = ap.parse_args(argv)
    loops = {model: Loop(Scenario.from_file(args.config, {"controller.adaptation.model": model}))
             for model in ("none", "static_effort")}
    spent = [0.0]
    adaptation = loops["static_effort"].controller.adaptation
    adaptation.advance = timed(adaptation.advance, spent)
    cpu = {model: 0.0 for model in loops}
    blocks = args.steps // args.block
    for b in range(blocks + 1):
        for model, loop in loops.items():
            t = time.process_time()
            for _ in range(args.block):
                loop.step()
            if b:                                   # block 0: warm-up
                cpu[model] += time.process_time() - t
        if b == 0:
            spent[0] = 0.0
    n = blocks * args.block
    base, adapted = cpu["none"] / n, cpu["static_effort"] / n
    print(f"{args.config}, {n} steps each (blocks of {args.block}), CPU time per step:")
    print(f"  none           {1e6 * base:8.1f} µs")
    print(f"  static_effort  {1e6 * adapted:8.1f} µs  ({100 * (adapted - base) / base:+.1f} % of the none step)")
    print(f"  inside PostureAdaptation.advance: {1e6 * spent[0] / n:.1f} µs per step "
          f"({100 * spent[0] / n / base:.1f} % of the none step; {adaptation.updates} target updates)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
