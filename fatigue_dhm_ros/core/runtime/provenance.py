"""What made a run: the software (version, git commit) and the full resolved parameter set.

A bag carries both (:func:`run_metadata`, its custom metadata), so that a bag alone re-runs its
experiment with a later version of the package, or says which of its parameters that
version no longer knows:

- :func:`software` — the package version (``importlib.metadata``, else package.xml) and,
  when the package is imported from a git checkout (a ``.git`` beside the package
  directory: nothing for an installed package), ``git rev-parse HEAD``, ``git describe
  --always --dirty`` and whether tracked files differ from that commit (``dirty``).
- :func:`resolved_params` — every parameter the run reads, with the value in effect: the
  file's or an override's, else the reader's default. The keys are those of the configuration
  tree (core/runtime/config_tree.py ``declarations``: what every node declares, plus ``analyze``'s
  ``ergonomics.*``). Not written: a default of None or ``[]`` (both mean "absent": an empty
  list has no ROS parameter type) and a key that is required.
- :func:`check_rerun` — the stored parameters checked by this version's readers;
  :class:`ParameterError` naming the key that no longer exists (or no longer parses),
  with the version and commit that wrote the bag.
"""

from __future__ import annotations

import functools
import importlib.metadata
import platform
import re
import subprocess
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..config.params import ParameterError, dump_params
from ..model.names import CONTACTS, COORDINATES
from .config_tree import declarations

PACKAGE = "fatigue_dhm_ros"
SOURCE_ROOT = Path(__file__).resolve().parents[3]
"""The directory that holds the package directory: a git checkout, or site-packages."""


def _git(*args: str) -> str | None:
    try:
        res = subprocess.run(["git", "-C", str(SOURCE_ROOT), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return res.stdout.strip() if res.returncode == 0 else None


def package_version() -> str:
    """The installed distribution's version, else package.xml's (a source tree not installed)."""
    try:
        return importlib.metadata.version(PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        xml = SOURCE_ROOT / "package.xml"
        m = re.search(r"<version>([^<]+)</version>", xml.read_text()) if xml.is_file() else None
        return m.group(1).strip() if m else "unknown"


@functools.cache
def software() -> dict[str, Any]:
    """{package, version, python, commit?, describe?, dirty?} of the running code (once per
    process: the tree does not change under a run)."""
    out: dict[str, Any] = {"package": PACKAGE, "version": package_version(), "python": platform.python_version()}
    if (SOURCE_ROOT / ".git").exists():        # a checkout (or a worktree: .git is a file)
        commit = _git("rev-parse", "HEAD")
        if commit:
            status = _git("status", "--porcelain", "--untracked-files=no")
            out.update({"commit": commit, "describe": _git("describe", "--always", "--dirty"),
                        "dirty": bool(status)})
    return out


def describe_software(sw: Mapping[str, Any] | None) -> str:
    """One line: 'fatigue_dhm_ros 0.1.0 (commit 1a2b3c4, modified)' ('unknown version' for None)."""
    if not sw:
        return "an unrecorded version of fatigue_dhm_ros (a bag written before versions were recorded)"
    text = f"{sw.get('package', PACKAGE)} {sw.get('version', '?')}"
    if sw.get("commit"):
        text += f" (commit {sw['commit'][:10]}{', with uncommitted changes' if sw.get('dirty') else ''})"
    return text


def _plain(value: Any) -> Any:
    """A default as a parameter-file value: numpy numbers and arrays, tuples -> Python ones."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (np.ndarray, list, tuple)):
        return [_plain(v) for v in value]
    return value


def _storable(value: Any) -> bool:
    return value is not ... and value is not None and not (isinstance(value, (list, tuple, np.ndarray))
                                                           and len(value) == 0)


def resolved_params(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Every parameter of the run with the value in effect (module doc)."""
    out = dict(flat)
    for key, read in declarations(flat).items():
        if key not in out and _storable(read.default):
            out[key] = _plain(read.default)
    return out


def check_rerun(flat: Mapping[str, Any], made_by: Mapping[str, Any] | None) -> None:
    """Raise ParameterError when this version cannot re-run parameters ``made_by`` wrote."""
    try:
        declarations(flat)
    except ParameterError as exc:
        raise ParameterError(f"the run was made by {describe_software(made_by)}; this is "
                             f"{describe_software(software())}, which cannot re-run it: {exc}") from None


def run_metadata(params: Mapping[str, Any], *, task=(), body=(), joint=None, contact=None,
                 scenario: Any = None, **extra: Any) -> dict[str, Any]:
    """The custom metadata every run's bag carries (contract: a bag alone re-runs a result).

    ``params``: the flat parameters of the run; stored, every default resolved
    (:func:`resolved_params`), as a ``ros__parameters`` YAML text
    (``params``, loadable with ``load_params``), with the names of the keys the run was
    given (``params_given``: the file's and the overrides') and the code that made it
    (``software``: version, git commit and dirty flag of a checkout);
    ``joint``/``contact``/``task``/``body``: the axis orders of the arrays; ``scenario``:
    its name or text; ``extra`` as given.
    """
    meta: dict[str, Any] = {
        "params": dump_params(resolved_params(params)),
        "params_given": sorted(params),
        "software": software(),
        "joint": list(joint if joint is not None else COORDINATES),
        "contact": list(contact if contact is not None else CONTACTS),
        "task": list(task),
        "body": list(body),
    }
    if scenario is not None:
        meta["scenario"] = scenario
    meta.update(extra)
    return meta
