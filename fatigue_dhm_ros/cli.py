"""``fatigue-dhm``: one command line for the whole project, a subcommand per task.

Each tool module in ``fatigue_dhm_ros.tools`` adds its subcommands through
``register(subparsers)``; a subcommand's function takes the parsed arguments and
returns the exit code. A listed module that fails to import stops the CLI naming it
(never a subcommand silently missing). Any error of the project (``errors.FatigueDHMError``)
a subcommand raises becomes one line on stderr and its exit code: tools raise, they do not
print their own errors. The line names the subcommand (``command_name`` of the parsed
arguments when a tool sets one, e.g. "bag info", else the subcommand).
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys

from .errors import FatigueDHMError
from .threads import single_threaded_blas

single_threaded_blas()   # before the tools import numpy (and for the nodes the launcher starts)

TOOL_MODULES = (
    "model", "simulate", "endurance", "launcher", "play", "topic", "analyze", "params",
    "population", "study", "capable", "strength", "bag", "ergonomics", "report", "param",
)


BROKEN_PIPE_EXIT = 128 + signal.SIGPIPE
"""141: what the shell reports for a command that a closed pipe stops (``yes | head`` under
``set -o pipefail``), so a script tells a cut-off output from a complete one as it does for
any Unix tool; the default SIGPIPE action would give the same status, but Python ignores SIGPIPE
and raises BrokenPipeError instead."""


class ToolModuleError(FatigueDHMError):
    """A module of TOOL_MODULES cannot be imported (a broken install): exit code 1."""

    exit_code = 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fatigue-dhm",
        description="Fatigue-induced movement variability of a digital human model (ROS 2).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in TOOL_MODULES:
        try:
            module = importlib.import_module(f"fatigue_dhm_ros.tools.{name}")
        except ImportError as exc:
            raise ToolModuleError(f"tool module fatigue_dhm_ros.tools.{name} cannot be imported: "
                                  f"{type(exc).__name__}: {exc}") from exc
        module.register(sub)
    return parser


def error_line(prefix: str, exc: FatigueDHMError) -> str:
    """The one stderr line of an error: ``prefix: error: text`` (line breaks folded)."""
    return f"{prefix}: error: {' '.join(str(exc).split())}"


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand; its exit code. Output into a pipe whose reader has gone (``| head``)
    ends the command quietly with :data:`BROKEN_PIPE_EXIT`."""
    try:
        code = _run(argv)
        sys.stdout.flush()   # the last buffered output meets a closed pipe here, if not before
        return code
    except BrokenPipeError:
        return _quiet_broken_pipe()


def _quiet_broken_pipe() -> int:
    """The Python docs' recipe (library/signal.html, "Note on SIGPIPE"): point stdout at
    /dev/null so the interpreter's exit flush of what is still buffered raises nothing."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return BROKEN_PIPE_EXIT


def _run(argv: list[str] | None) -> int:
    try:
        parser = build_parser()
    except ToolModuleError as exc:
        print(error_line("fatigue-dhm", exc), file=sys.stderr)
        return exc.exit_code
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except FatigueDHMError as exc:
        name = getattr(args, "command_name", None) or args.command
        print(error_line(f"fatigue-dhm {name}", exc), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
