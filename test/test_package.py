"""The ament_python package: package.xml, console scripts, colcon build layout, CI wiring."""
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from conftest import fatigue_dhm_command

from fatigue_dhm_ros.cli import main as cli_main
from fatigue_dhm_ros.node_list import NODES

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = Path(sys.executable).parent


def test_package_xml_is_format3_with_real_dependencies():
    root = ET.parse(ROOT / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == "fatigue_dhm_ros"
    deps = {e.text for e in root.iter("depend")}
    assert {"rclpy", "std_msgs", "sensor_msgs", "geometry_msgs", "rosgraph_msgs"} <= deps
    assert root.find("export/build_type").text == "ament_python"
    for field in ("version", "description", "license"):
        assert root.findtext(field)
    assert root.find("maintainer").get("email")


# requirements.txt name -> rosdep key in package.xml. Keys of ros/rosdistro (rosdep/python.yaml,
# base.yaml, jazzy/distribution.yaml) as of 2026-08; the others are defined in rosdep/fatigue_dhm_ros.yaml.
ROSDEP_KEYS = {
    "ros-jazzy-rclpy": "rclpy", "ros-jazzy-common-interfaces": "std_msgs", "pin": "pinocchio",
    "proxsuite": "proxsuite", "numpy": "python3-numpy", "scipy": "python3-scipy", "pyyaml": "python3-yaml",
    "matplotlib": "python3-matplotlib", "tqdm": "python3-tqdm", "rosbags": "python3-rosbags-pip",
    "qpsolvers": "python3-qpsolvers-pip", "quadprog": "quadprog-pip", "mcap-ros2-support": "mcap-ros2-support",
    "daqp": "python3-daqp-pip", "osqp": "python3-osqp-pip", "mcap": "python3-mcap-pip",
    "ray": "python3-ray-pip", "pytest": "python3-pytest", "mujoco": "python3-mujoco-pip",
    "colcon-core": "python3-colcon-common-extensions", "colcon-ros": "python3-colcon-common-extensions",
    "opensim": "python3-opensim-pip", "ruff": "python3-ruff-pip", "zstandard": "python3-zstandard-pip",
    "nanobind": "python3-nanobind-pip", "scikit-build-core": "python3-scikit-build-core-pip",
    "cmeel-eigen": "cmeel-eigen-pip",
}


# pip keys of package.xml that ros/rosdistro defines (rosdep/python.yaml at 8468e88, 2026-08-22;
# python3-ruff-pip since ros/rosdistro#39543, 2024-01-16)
ROSDISTRO_PIP_KEYS = {"python3-rosbags-pip", "python3-qpsolvers-pip", "quadprog-pip", "python3-mujoco-pip",
                      "python3-ruff-pip"}


def requirement_names():
    lines = [ln.split("#")[0].strip() for ln in (ROOT / "requirements.txt").read_text().splitlines()]
    return [r.split("[")[0].split(">")[0].split("<")[0].split("=")[0] for r in lines if r]


def test_package_xml_has_a_rosdep_key_for_every_requirement():
    """`rosdep install` finds everything requirements.txt installs; pip keys rosdistro lacks are in
    rosdep/fatigue_dhm_ros.yaml, naming the same pip package."""
    root = ET.parse(ROOT / "package.xml").getroot()
    keys = {e.text for tag in ("depend", "exec_depend", "test_depend") for e in root.iter(tag)}
    missing = {n: ROSDEP_KEYS.get(n) for n in requirement_names() if ROSDEP_KEYS.get(n) not in keys}
    assert not missing, f"requirements without a package.xml rosdep key: {missing}"
    local = yaml.safe_load((ROOT / "rosdep" / "fatigue_dhm_ros.yaml").read_text())
    for pip_name, key in ROSDEP_KEYS.items():
        if key in local:
            assert local[key]["ubuntu"]["pip"]["packages"] == [pip_name], key
    for key in keys:
        if key.endswith("-pip") and key not in local:
            assert key in ROSDISTRO_PIP_KEYS, key
    # the local file defines only what rosdistro lacks: a key both define is resolved by whichever
    # source rosdep lists first, and docs/guide/install.md's list of missing keys would be wrong
    assert not set(local) & ROSDISTRO_PIP_KEYS, set(local) & ROSDISTRO_PIP_KEYS
    assert {"visualization_msgs", "diagnostic_msgs", "tf2_msgs", "launch", "launch_ros"} <= keys


def test_license_file_matches_package_xml_and_setup_py():
    license_xml = ET.parse(ROOT / "package.xml").getroot().findtext("license")
    assert license_xml == "BSD-3-Clause"
    assert f'license="{license_xml}"' in (ROOT / "setup.py").read_text()
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License") and "Neither the name of the copyright holder" in text


def test_every_dependency_is_declared_once_with_a_range():
    lines = [ln.split("#")[0].strip() for ln in (ROOT / "requirements.txt").read_text().splitlines()]
    reqs = [ln for ln in lines if ln]
    names = [r.split("[")[0].split(">")[0].split("<")[0].split("=")[0] for r in reqs]
    assert len(names) == len(set(names))
    assert all((">=" in r or "==" in r) for r in reqs), reqs
    for needed in ("ros-jazzy-rclpy", "ros-jazzy-common-interfaces", "pin", "qpsolvers", "osqp", "rosbags"):
        assert needed in names


def test_ci_runs_exactly_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    assert "scripts/test" in readme and "scripts/main" in readme
    ci = (ROOT / ".ci/run").read_text()
    assert "scripts/test" in ci
    lines = (ROOT / "scripts" / "test").read_text().splitlines()
    lint = next(i for i, ln in enumerate(lines) if "ruff\" check" in ln)
    assert lint < next(i for i, ln in enumerate(lines) if "pytest" in ln and not ln.startswith("#"))
    assert all(d in lines[lint].split() for d in ("fatigue_dhm_ros", "test", "bench", "launch"))


@pytest.mark.slow   # a colcon build
def test_colcon_build_installs_nodes_where_ros2_run_looks(tmp_path):
    colcon = shutil.which("colcon", path=str(VENV_BIN))
    assert colcon, "colcon-core is a test dependency (requirements.txt)"
    src = tmp_path / "ws" / "src" / "fatigue_dhm_ros"
    keep = ["package.xml", "setup.py", "setup.cfg", "resource", "fatigue_dhm_ros", "config", "launch",
            "foxglove", "README.md", "LICENSE"]
    src.mkdir(parents=True)
    for name in keep:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        elif p.exists():
            shutil.copy(p, src / name)
    env = {"PATH": f"{VENV_BIN}:/usr/bin:/bin", "HOME": str(tmp_path)}
    r = subprocess.run([colcon, "build", "--event-handlers", "console_direct-"], cwd=tmp_path / "ws",
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    install = tmp_path / "ws" / "install" / "fatigue_dhm_ros"
    for exe in NODES + ("fatigue-dhm",):
        assert (install / "lib" / "fatigue_dhm_ros" / exe).is_file(), exe
    assert (install / "share" / "ament_index" / "resource_index" / "packages" / "fatigue_dhm_ros").is_file()
    assert (install / "share" / "fatigue_dhm_ros" / "package.xml").is_file()
    assert (install / "share" / "fatigue_dhm_ros" / "config" / "reference.yaml").is_file()
    assert (install / "share" / "fatigue_dhm_ros" / "LICENSE").is_file()
    # the Foxglove layout docs/guide/bags-and-viewing.md tells a user to import, also in an install
    # without the source tree
    assert (install / "share" / "fatigue_dhm_ros" / "foxglove" / "fatigue_dhm_layout.json").is_file()
    # the tests' lookup finds the colcon-installed command (as after sourcing install/setup.sh), and it runs
    site = next(install.glob("lib/python3*/site-packages"))
    env = {"PATH": "/usr/bin:/bin", "AMENT_PREFIX_PATH": str(install), "PYTHONPATH": str(site), "HOME": str(tmp_path)}
    import os
    old = {k: os.environ.get(k) for k in env}
    try:
        os.environ.update(env)
        command = fatigue_dhm_command()
    finally:
        for k, v in old.items():
            os.environ.pop(k) if v is None else os.environ.__setitem__(k, v)
    assert command == [str(install / "lib" / "fatigue_dhm_ros" / "fatigue-dhm")]
    r = subprocess.run([*command, "bag", "--help"], capture_output=True, text=True, env=env)
    assert r.returncode == 0 and "recover" in r.stdout, r.stderr


def test_setup_console_scripts_are_the_node_list(monkeypatch):
    """setup.py takes its node entry points from fatigue_dhm_ros/node_list.py (one list),
    each pointing at a node module with a main, and the graph table has a role per node."""
    import importlib
    import runpy

    import setuptools

    from fatigue_dhm_ros.nodes.base import GRAPH

    captured = {}
    monkeypatch.setattr(setuptools, "setup", lambda **kw: captured.update(kw))
    monkeypatch.chdir(ROOT)
    runpy.run_path(str(ROOT / "setup.py"))
    scripts = captured["entry_points"]["console_scripts"]
    nodes = [f"{n} = fatigue_dhm_ros.nodes.{n}:main" for n in NODES]
    assert scripts == nodes + ["fatigue-dhm = fatigue_dhm_ros.cli:main"]
    for line in scripts:
        module, func = line.split(" = ")[1].split(":")
        assert callable(getattr(importlib.import_module(module), func)), line
    assert set(GRAPH) == set(NODES)


def test_the_installed_command_prints_its_help():
    r = subprocess.run([*fatigue_dhm_command(), "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "usage: fatigue-dhm" in r.stdout


@pytest.mark.parametrize("command", [[c, "--help"] for c in (
    "model", "simulate", "endurance", "fatigue-curve", "launch", "play", "topic", "analyze", "params", "bag")] +
    [["topic", c, "--help"] for c in ("list", "info", "echo", "hz")] +
    [["bag", c, "--help"] for c in ("info", "check", "recover")])
def test_cli_help(command, capsys):
    """Every subcommand's help, from the parser the command builds (in this process: one
    interpreter start per subcommand cost 3-8 s on a loaded 2-core host)."""
    with pytest.raises(SystemExit) as stop:
        cli_main(command)
    assert stop.value.code == 0 and f"usage: fatigue-dhm {' '.join(command[:-1])}" in capsys.readouterr().out


@pytest.mark.parametrize("module, user", [("fatigue_dhm_ros.nodes.fatigue_node", None),
                                          ("fatigue_dhm_ros.cli", None),
                                          ("fatigue_dhm_ros.nodes.fatigue_node", "2")])
def test_processes_run_blas_single_threaded_unless_the_user_says(module, user):
    """Node and tool processes default OpenBLAS to one thread before numpy loads (small
    matrices, six processes on few cores); a user's setting wins."""
    import os
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    if user is not None:
        env["OPENBLAS_NUM_THREADS"] = user
    # the thread count OpenBLAS itself reports (numpy's bundled scipy-openblas)
    code = (f"import importlib, ctypes, glob, os; importlib.import_module({module!r}); import numpy; "
            "lib = glob.glob(os.path.join(os.path.dirname(numpy.__file__) + '.libs', '*openblas*'))[0]; "
            "print(ctypes.CDLL(lib).scipy_openblas_get_num_threads64_())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == [user or "1"]
