"""Shared fixtures. Tests that start DDS nodes take ``ros_domain_id`` so runs never cross."""
import fcntl
import io
import os
import random
import tempfile
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from types import SimpleNamespace

import pytest

from fatigue_dhm_ros.cli import main as cli_main
from fatigue_dhm_ros.core.bagio.check import check_bag

LOCK_DIR = Path(tempfile.gettempdir()) / "fatigue_dhm_ros_domains"
_LIBRARY_ENV = {k: os.environ.get(k) for k in ("LD_LIBRARY_PATH", "PATH")}


@pytest.fixture(autouse=True)
def _library_env(monkeypatch):
    """Give every test the LD_LIBRARY_PATH/PATH the session started with.

    ``import opensim`` (collected by test_opensim_strength.py) *replaces* LD_LIBRARY_PATH
    with its own directory + PATH; every subprocess started afterwards (nodes, the CLI)
    then fails to load rclpy's C extension from the ROS wheels.
    """
    for key, value in _LIBRARY_ENV.items():
        if value is None:
            monkeypatch.delenv(key, raising=False)
        else:
            monkeypatch.setenv(key, value)
DOMAINS = range(1, 233)  # Fast DDS maps ids 0..232 to valid UDP ports


def pytest_collection_modifyitems(items):
    """Every test that takes ``ros_domain_id`` (directly or through ``ctx``) starts DDS nodes:
    mark it ``dds`` and ``slow``, so ``scripts/test --fast`` (-m "not slow") leaves it out."""
    for item in items:
        if "ros_domain_id" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.dds)
            item.add_marker(pytest.mark.slow)


@pytest.fixture
def ros_domain_id(monkeypatch):
    """A ROS_DOMAIN_ID that no other test — of this session or of any pytest running on this
    machine at the same time — holds, set in os.environ for the test's duration.

    Each id is claimed with an exclusive flock on a file in /tmp, released at teardown (or
    by the kernel when a crashed process dies), so parallel sessions never share a domain.
    """
    LOCK_DIR.mkdir(exist_ok=True)
    ids = list(DOMAINS)
    random.Random(os.getpid() ^ id(monkeypatch)).shuffle(ids)
    for domain in ids:
        fd = os.open(LOCK_DIR / f"{domain}.lock", os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
        try:
            yield domain
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
        return
    pytest.fail(f"no free ROS_DOMAIN_ID in {DOMAINS} (all locked under {LOCK_DIR})")


def check_contract(bag, strict: bool = True, namespace: str | None = None) -> str:
    """``fatigue-dhm bag check BAG [--strict] [--namespace NS]`` (core/bagio/check.py, the contract of
    docs/reference/contract.md) in this process: fails the test listing every violation, else
    returns the report ("contract holds: N topics, S steps")."""
    result = check_bag(bag, strict=strict, namespace=namespace)
    assert result.ok, result.text()
    return result.text()


def run_cli(*argv) -> SimpleNamespace:
    """``fatigue-dhm ARGV`` through ``cli.main`` in this process (an interpreter start costs 2-6 s
    on a loaded 2-core host): ``returncode``, ``stdout``, ``stderr`` as ``subprocess.run`` gives
    them. For the tools that run and return; a graph (``launch``) or ``play`` runs as a process."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = cli_main([str(a) for a in argv])
        except SystemExit as stop:      # argparse's usage errors and --help
            code = stop.code
    return SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())


def launch_overridden(tmp_path, config, overrides: dict):
    """Run the node graph (composed, events executor) on ``config`` with ``overrides`` written
    into a params file in ``tmp_path``; returns the bag directory (the launch must succeed)."""
    import argparse

    from fatigue_dhm_ros.core.config.params import dump_params, load_params
    from fatigue_dhm_ros.tools import launcher

    cfg = tmp_path / "overridden.yaml"
    cfg.write_text(dump_params({**load_params(config), **overrides}))
    bag = tmp_path / "run"
    args = argparse.Namespace(config=str(cfg), duration=None, bag=str(bag), storage="mcap", composed=True,
                              executor="events", timeout=None)
    assert launcher.run(args) == 0
    return bag


def fatigue_dhm_command() -> list[str]:
    """The installed ``fatigue-dhm`` command: on PATH (a venv, pip), else in
    ``<prefix>/lib/fatigue_dhm_ros/`` of an ament prefix (where `colcon build` installs it,
    found through AMENT_PREFIX_PATH / COLCON_PREFIX_PATH after sourcing), else beside this
    Python; as a last resort the module itself (``python -m fatigue_dhm_ros.cli``)."""
    import shutil
    import sys
    from pathlib import Path

    found = shutil.which("fatigue-dhm")
    if found:
        return [found]
    prefixes = [p for var in ("AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH")
                for p in os.environ.get(var, "").split(os.pathsep) if p]
    for prefix in prefixes:
        for candidate in (Path(prefix) / "lib" / "fatigue_dhm_ros" / "fatigue-dhm",
                          Path(prefix) / "fatigue_dhm_ros" / "lib" / "fatigue_dhm_ros" / "fatigue-dhm"):
            if candidate.is_file() and os.access(candidate, os.X_OK):
                return [str(candidate)]
    beside = Path(sys.executable).parent / "fatigue-dhm"
    if beside.is_file():
        return [str(beside)]
    return [sys.executable, "-m", "fatigue_dhm_ros.cli"]


@pytest.fixture
def ctx(ros_domain_id):
    """An rclpy context of its own in the test's ROS domain."""
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)
