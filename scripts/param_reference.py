#!/usr/bin/env python3
"""Write docs/reference/parameters-generated.md from the configuration tree (core/runtime/config_tree.py).

    python scripts/param_reference.py            # rewrite the page
    python scripts/param_reference.py --check    # exit 1 when the committed page is not current

The keys are those the tree reads over the shipped scenarios (:data:`CONFIGS`), so every
family (a task per hand, a phase, a perturbation) appears at least once.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.core.runtime.param_reference import reference_page

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "reference" / "parameters-generated.md"
CONFIGS = ("reference.yaml", "reference_binding.yaml", "reference_closed_loop.yaml",
           "reference_girdle_locked.yaml", "reference_posture_yield.yaml", "reach_push_return.yaml",
           "fuller_reaching.yaml")
"""The scenarios of config/ (the study files are another format: docs/reference/study-format.md)."""


def page() -> str:
    return reference_page({name: load_params(ROOT / "config" / name) for name in CONFIGS})


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="only check that the page is current")
    args = p.parse_args(argv)
    text = page()
    if args.check:
        if not PAGE.is_file() or PAGE.read_text() != text:
            print(f"{PAGE.relative_to(ROOT)} is not current: run python scripts/param_reference.py",
                  file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(text)
    print(f"wrote {PAGE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
