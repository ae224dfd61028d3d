"""A real, non-editable install into a temporary prefix (issue 23, item 8): ``fatigue-dhm`` is in
``<prefix>/bin`` and ``study`` finds the shipped base scenarios in
``<prefix>/share/fatigue_dhm_ros/config`` (CONFIG_DIR pointed into site-packages, where there are none).

Installed with ``setup.py install --single-version-externally-managed`` (what colcon runs for an
ament_python package; ~3 s, no dependency install: the venv's packages are reused). Not with
``pip install --prefix``: pip would first uninstall the venv's editable install of the package.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("setup.py", "setup.cfg", "package.xml", "LICENSE", "fatigue_dhm_ros", "config", "launch", "foxglove",
           "resource")


def install(tmp_path) -> tuple[Path, dict]:
    """The package installed into tmp_path/prefix from a copy of the shipped files; (prefix, env
    that runs the installed copy: its site-packages on PYTHONPATH, its bin first on PATH)."""
    src, prefix = tmp_path / "src", tmp_path / "prefix"
    src.mkdir()
    for name in SHIPPED:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(ROOT / name, src / name)
    res = subprocess.run([sys.executable, "setup.py", "-q", "install", "--prefix", str(prefix),
                          "--single-version-externally-managed", "--record", str(tmp_path / "record.txt")],
                         cwd=src, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages"
    env = {k: v for k, v in os.environ.items() if k != "AMENT_PREFIX_PATH"}   # no index: the prefix itself
    env.update(PYTHONPATH=str(site), PATH=f"{prefix / 'bin'}{os.pathsep}{os.environ['PATH']}")
    return prefix, env


def test_an_installed_study_finds_the_shipped_base_scenarios_and_the_cli_is_on_path(tmp_path):
    prefix, env = install(tmp_path)
    work = tmp_path / "work"                 # not the checkout: nothing resolves against ROOT
    work.mkdir()
    exe = shutil.which("fatigue-dhm", path=env["PATH"])
    assert exe == str(prefix / "bin" / "fatigue-dhm")
    assert str(prefix / "bin" / "fatigue-dhm") in (tmp_path / "record.txt").read_text()   # colcon removes it too
    res = subprocess.run([sys.executable, "-c", "import fatigue_dhm_ros.study.runner as s; print(s.__file__); "
                          "print(s.resolve_base('reference', s.Path('study.yaml')))"],
                         cwd=work, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    module, base = res.stdout.split()
    assert module.startswith(str(prefix))    # the installed copy ran, not the checkout
    assert base == str(prefix / "share" / "fatigue_dhm_ros" / "config" / "reference.yaml")
    # the installed command resolves a study's base (then stops at a later check: no Ray start needed)
    study = work / "study.yaml"
    study.write_text("/**:\n  ros__parameters:\n    study:\n      base: reference\n"
                     "      population:\n        source: presets\n        n: 3\n")
    res = subprocess.run([exe, "study", str(study), "--out", str(work / "out")], cwd=work, env=env,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    assert "'study.population.n' needs 'study.population.source: sample'" in res.stderr, res.stderr


def test_the_ament_index_finds_the_share_directory(tmp_path, monkeypatch):
    """Through AMENT_PREFIX_PATH (a sourced workspace), after the checkout and the package's own prefix."""
    from fatigue_dhm_ros import share

    prefix = tmp_path / "ws"
    (prefix / "share" / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (prefix / "share" / "ament_index" / "resource_index" / "packages" / share.PACKAGE).touch()
    (prefix / "share" / share.PACKAGE).mkdir()
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert prefix / "share" / share.PACKAGE in share.share_candidates()
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    assert prefix / "share" / share.PACKAGE not in share.share_candidates()
