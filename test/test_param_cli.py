"""Issue 23.11: the declared parameters without ros2cli. `fatigue-dhm param list|get|describe NODE`
asks a running node through its rcl_interfaces services; `fatigue-dhm params --describe CONFIG`
lists the same keys offline, from the readers the nodes run."""
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.nodes.fatigue_node import FatigueNode
from fatigue_dhm_ros.nodes.recorder_node import RecorderNode

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"
DEADLINE = 120.0  # s: a guard against hangs (discovery), never a measured duration


def cli(*argv, timeout=DEADLINE):
    return subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", *map(str, argv)], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture
def running_nodes(ctx, tmp_path):
    """A fatigue node in the default namespace and a recorder under /subject1, spinning in a thread."""
    args = ["--ros-args", "--params-file", str(CONFIG), "-p", "launch.timeout:=12"]
    nodes = [FatigueNode(context=ctx, cli_args=args),
             RecorderNode(context=ctx, namespace="subject1",
                          cli_args=args + ["-p", f"recorder.path:={tmp_path / 'bag'}"])]
    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    stop = threading.Event()

    def spin():
        while not stop.is_set() and rclpy.ok(context=ctx):
            ex.spin_once(timeout_sec=0.05)

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    yield {n.get_name(): n for n in nodes}
    stop.set()
    thread.join(timeout=10)
    for n in nodes:
        n.close()
        n.destroy_node()


def test_param_list_get_describe_of_running_nodes(running_nodes):
    fatigue = running_nodes["fatigue_node"]
    res = cli("param", "list", "fatigue_node", "--timeout", 60)
    assert res.returncode == 0, res.stderr
    names = res.stdout.split()
    assert set(fatigue.declared) <= set(names) and "sim.dt" in names and "launch.timeout" in names

    res = cli("param", "get", "fatigue_node", "launch.timeout", "sim.dt", "--timeout", 60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines() == ["launch.timeout: 12.0", "sim.dt: 0.01"]

    res = cli("param", "describe", "/dhm/fatigue_node", "sim.dt", "--timeout", 60)
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert "Parameter name: sim.dt" in out and "Type: double" in out and "Read only: true" in out
    assert "Min value: 0.0001" in out and "Max value: 0.1" in out and "control period" in out

    # another namespace: --namespace, or the full name
    res = cli("param", "get", "recorder_node", "recorder.storage", "--namespace", "subject1", "--timeout", 60)
    assert res.returncode == 0 and res.stdout == 'recorder.storage: "mcap"\n', res.stderr

    # the offline description lists every key the running nodes declare
    res = cli("params", "--describe", CONFIG)
    assert res.returncode == 0, res.stderr
    offline = {line.split(" | ")[0].lstrip("| ").strip("`") for line in res.stdout.splitlines()
               if line.startswith("| ")}
    for node in running_nodes.values():
        assert set(node.declared) <= offline, sorted(set(node.declared) - offline)


def test_param_errors_name_what_is_wrong(running_nodes):
    res = cli("param", "list", "no_such_node", "--timeout", 8)
    assert res.returncode == 2
    assert "no node /dhm/no_such_node found after 8 s; nodes found:" in res.stderr
    assert "/dhm/fatigue_node" in res.stderr and "/subject1/recorder_node" in res.stderr
    res = cli("param", "get", "fatigue_node", "sim.dtt", "--timeout", 60)
    assert res.returncode == 2 and "declares no parameter 'sim.dtt'" in res.stderr, res.stderr
    assert "`fatigue-dhm param list /dhm/fatigue_node`" in res.stderr
    res = cli("param", "list", "fatigue_node", "--timeout", "0")
    assert res.returncode == 2 and "--timeout must be a number of seconds > 0" in res.stderr


def test_params_describe_offline_every_key_of_the_file(tmp_path):
    res = cli("params", "--describe", CONFIG)
    assert res.returncode == 0, res.stderr
    rows = {line.split(" | ")[0].lstrip("| ").strip("`"): line for line in res.stdout.splitlines()
            if line.startswith("| ")}
    for key in load_params(CONFIG):
        assert key in rows, key                       # every key of the file, with its reader's description
    assert "| `sim.dt` | number | 0.01 | 0.01 | s | >= 0.0001; <= 0.1 | control period" in rows["sim.dt"]
    assert rows["recorder.path"].startswith("| `recorder.path` | string | (default) | '' |")
    assert all(not line.endswith("|  |") for line in rows.values() if line.startswith("| ") and "---" not in line)
    bad = tmp_path / "bad.yaml"
    bad.write_text(CONFIG.read_text().replace("    fatigue:\n", "    fatigue:\n      bogus_key: 1\n", 1))
    res = cli("params", "--describe", bad)
    assert res.returncode == 2 and "fatigue.bogus_key" in res.stderr
    # the bag mode is unchanged, and needs its arguments
    res = cli("params")
    assert res.returncode == 2 and "give a bag and -o FILE" in res.stderr
