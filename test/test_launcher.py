"""``fatigue-dhm launch``: the node graph (processes and composed) records a contract bag
equal to the in-process loop; bad parameters, a dying node and SIGTERM stop it cleanly."""
import argparse
import functools
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from conftest import check_contract
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import open_bag, params_from_metadata
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.nodes.base import READY, READY_SUB_QOS
from fatigue_dhm_ros.tools import launcher
from fatigue_dhm_ros.tools.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "reference.yaml"
DEADLINE = 300.0  # s: a guard against hangs, never a measured duration
EQUALITY_S = 10.0  # sim s over which graph, composed graph, simulate and loop must agree (issue 5)
FIELDS = {
    messages.JOINT_STATES: ("q", "qd", "effort"), messages.BASE_STATE: "base", messages.DESIRED_TORQUE: "tau_des",
    messages.MAX_TORQUE: "max_torque", messages.FATIGUE_STATE: "fatigue_state",
    messages.FATIGUED_MAX_TORQUE: "fatigued_max_torque", messages.TORQUE_COMMAND: "tau_cmd",
    messages.CONTACT_WRENCHES: "contact_wrenches", messages.EXTERNAL_WRENCH: "external_wrench",
    messages.TASK_ERRORS: "task_errors",
}


def cli(*argv):
    return [sys.executable, "-m", "fatigue_dhm_ros.cli", *map(str, argv)]


def bag_arrays(path):
    out = {}
    with open_bag(path) as r:
        for topic, t, msg in r.messages(list(messages.TOPICS)):
            v = messages.decode(topic, msg)
            if topic == messages.CLOCK:
                a = np.array(v)
            elif isinstance(v, messages.Stamped):
                a = v.array
            else:
                a = np.r_[v.position, v.velocity, v.effort] if topic == messages.JOINT_STATES else v.effort
            out.setdefault(topic, []).append(a)
    return {k: np.array(v) for k, v in out.items()}


@functools.lru_cache(maxsize=None)
def loop_arrays(duration):
    """Every contract topic of the in-process loop over ``duration`` sim s (cached per duration)."""
    sc = Scenario.from_file(CONFIG, {"sim.duration": duration})
    steps = list(Loop(sc).run())
    out = {messages.CLOCK: np.array([s.time for s in steps])}
    for topic, f in FIELDS.items():
        out[topic] = np.array([np.r_[tuple(getattr(s, x) for x in f)] if isinstance(f, tuple)
                               else getattr(s, f) for s in steps])
    return out


def assert_equal_to_loop(bag, duration):
    got, want = bag_arrays(bag), loop_arrays(duration)
    assert set(got) == set(want)
    for topic in want:
        assert got[topic].shape == want[topic].shape, topic
        assert np.abs(got[topic] - want[topic]).max(initial=0.0) <= 1e-9, topic


def test_processes_record_contract_bag_equal_to_loop(tmp_path, ros_domain_id):
    bag = tmp_path / "run"
    res = subprocess.run(cli("launch", CONFIG, "--duration", EQUALITY_S, "--bag", bag), capture_output=True,
                         text=True, timeout=DEADLINE)
    assert res.returncode == 0, res.stderr
    assert "graph connected" in res.stderr and "done: 1000 steps" in res.stderr
    assert "contract holds: 11 topics, 1000 steps" in check_contract(bag)
    with open_bag(bag) as r:
        assert {t: r.counts[t] for t in messages.TOPICS} == {t: 1000 for t in messages.TOPICS}
        # viewer topics, viz.decimation 10: /tf from the recorder, markers and wrenches from the viewer node
        assert r.counts[messages.TF] == 100 and r.counts[messages.ROBOT_DESCRIPTION] == 1
        assert r.counts[messages.MARKERS] == 100 and r.counts["/dhm/foot_wrench/left"] == 100
        assert r.metadata["task"] == list(Loop(Scenario.from_file(CONFIG)).task_names)
        assert params_from_metadata(r.metadata)["sim.duration"] == EQUALITY_S
        assert r.metadata["scenario"] == "reference"
    assert_equal_to_loop(bag, EQUALITY_S)
    # an independent reader of the recorder's bytes
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    (mcap_file,) = bag.glob("*.mcap")
    with open(mcap_file, "rb") as f:
        topics = [ch.topic for _, ch, _, _ in make_reader(f, decoder_factories=[DecoderFactory()])
                  .iter_decoded_messages()]
    assert sum(t in messages.TOPICS for t in topics) == 1000 * len(messages.TOPICS)
    # decodable by mcap_ros2 too
    assert {messages.TF, messages.TF_STATIC, messages.MARKERS, messages.ROBOT_DESCRIPTION} <= set(topics)


@pytest.mark.slow   # 10 sim s through simulate and the loop
def test_simulate_bag_equal_to_loop(tmp_path):
    """`fatigue-dhm simulate` records exactly what the loop computes (same layouts, stamps)."""
    bag = tmp_path / "sim"
    assert simulate(str(CONFIG), EQUALITY_S, str(bag)) == 1000      # the command's function, in this process
    assert "contract holds: 11 topics, 1000 steps" in check_contract(bag)
    assert_equal_to_loop(bag, EQUALITY_S)


@pytest.mark.parametrize("executor, duration", [("events", EQUALITY_S), ("single", 0.5)])
def test_composed_sqlite3_equal_to_loop(tmp_path, ros_domain_id, executor, duration):
    bag = tmp_path / "run"
    args = argparse.Namespace(config=str(CONFIG), duration=duration, bag=str(bag), storage="sqlite3",
                              composed=True, executor=executor, timeout=None)
    assert launcher.run(args) == 0
    assert list(bag.glob("*.db3"))
    check_contract(bag)
    assert_equal_to_loop(bag, duration)


def test_bad_params_fail_before_start_naming_key(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(CONFIG.read_text().replace("    sim:\n", "    sim:\n      substeps: 3\n"))
    res = subprocess.run(cli("launch", cfg, "--bag", tmp_path / "bag"), capture_output=True, text=True,
                         timeout=DEADLINE)
    assert res.returncode == 2 and "'sim.substeps'" in res.stderr, res.stderr
    assert not (tmp_path / "bag").exists()


class Watcher:
    """A test node that sees the graph's ready messages and its states (handshake, no sleeping):
    ``states`` holds the /dhm/joint_states bytes, one per step (/clock is decimated)."""

    def __init__(self):
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("watcher", context=self.ctx)
        self.roles, self.states = set(), []
        self.node.create_subscription(String, READY, lambda m: self.roles.add(json.loads(m.data)["role"]),
                                      READY_SUB_QOS)
        self.node.create_subscription(JointState, messages.JOINT_STATES, self.states.append, 10, raw=True)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)

    def until(self, cond, what, procs=()):
        end = time.monotonic() + DEADLINE
        while not cond():
            assert time.monotonic() < end, f"gave up waiting for {what}"
            assert all(p.poll() is None for p in procs), f"a process exited while waiting for {what}"
            self.ex.spin_once(timeout_sec=0.05)

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def test_dying_node_is_named_and_bag_finalised(tmp_path, ros_domain_id, capsys):
    bag = tmp_path / "run"
    args = argparse.Namespace(config=str(CONFIG), duration=30.0, bag=str(bag), storage="mcap",
                              composed=False, executor=None, timeout=None)
    graph = launcher.Graph(args)
    w = Watcher()
    try:
        graph.start()
        w.until(lambda: {"recorder_node", "dummy_controller_node"} <= w.roles, "recorder and dummy ready",
                graph.procs.values())
        graph.procs["dummy_controller_node"].send_signal(signal.SIGKILL)
        assert graph.watch(recorder_grace=30.0) == 1
    finally:
        graph.stop()
        w.close()
    assert "dummy_controller_node was killed by SIGKILL (exit code -9)" in capsys.readouterr().err
    assert all(p.returncode is not None for p in graph.procs.values())
    with open_bag(bag) as r:
        assert set(messages.TOPICS) <= set(r.topics)


def _stand_in_graph(exit_after: dict) -> launcher.Graph:
    """A Graph whose processes are stand-ins: node -> seconds until it exits 0 (None: runs on)."""
    graph = launcher.Graph(argparse.Namespace(quiet=True))
    for node in launcher.LAUNCHED:
        after = exit_after.get(node)
        code = "import time; time.sleep(600)" if after is None else f"import time; time.sleep({after})"
        graph.procs[node] = subprocess.Popen([sys.executable, "-c", code])
    return graph


def test_recorder_done_before_physics_exits_is_a_complete_run(capsys):
    """The recorder exits once it holds every message of the last step, which may be before
    physics has flushed and exited (it said 'recorder finished before physics' and failed)."""
    graph = _stand_in_graph({"recorder_node": 0.0, "physics_node": 1.0})
    try:
        graph.procs["recorder_node"].wait(timeout=DEADLINE)
        assert graph.watch(recorder_grace=30.0) == 0
    finally:
        graph.stop()
    assert "recorder" not in capsys.readouterr().err
    assert graph.procs["physics_node"].returncode == 0


def test_physics_not_exiting_after_the_recorder_is_named(capsys):
    graph = _stand_in_graph({"recorder_node": 0.0})
    try:
        assert graph.watch(recorder_grace=0.5) == 1
    finally:
        graph.stop()
    assert "physics did not exit within 0.5 s of the recorder, which had recorded every step" in \
        capsys.readouterr().err


def test_a_node_killed_by_a_signal_is_named_with_the_signal_and_its_log(tmp_path, monkeypatch, capsys):
    """Issue 23.16: a node killed by a signal was 'exited with code -15 (failed, see its log
    above)', and it had logged nothing. The signal is named, and the node's ROS log file when
    there is one (rcl's <executable>_<pid>_<ms>.log in ROS_LOG_DIR)."""
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path))
    graph = _stand_in_graph({})
    victim = graph.procs["fatigue_node"]
    log = tmp_path / f"python3_{victim.pid}_1797927955565.log"
    log.write_text("[INFO] [fatigue_node]: ready\n")
    try:
        victim.send_signal(signal.SIGTERM)
        victim.wait(timeout=DEADLINE)
        assert graph.watch(recorder_grace=30.0) == 1
    finally:
        graph.stop()
    err = capsys.readouterr().err
    assert "fatigue_node was killed by SIGTERM (exit code -15)" in err and "see its log above" not in err
    assert f"its ROS log: {log}" in err
    assert "no ROS log file" in launcher.exit_text(-9, 2 ** 22 + 7) and "SIGKILL" in launcher.exit_text(-9, 1)
    assert launcher.exit_text(2, 2 ** 22 + 7).startswith("exited with code 2 (bad parameters;")


def test_a_killed_recorder_names_bag_recover(tmp_path, ros_domain_id):
    """Issue 23.14: a recorder killed by SIGKILL made `launch` exit 1 with no hint; it names
    `fatigue-dhm bag recover BAG`, and that command rebuilds a bag analyze can read."""
    bag = tmp_path / "run"
    proc = subprocess.Popen(cli("launch", CONFIG, "--duration", 60, "--bag", bag), stderr=subprocess.PIPE,
                            text=True)
    w = Watcher()
    try:
        w.until(lambda: len(w.states) >= 5, "five steps of the running graph", [proc])
        recorder = _processes_mentioning(f"recorder.path:={bag.absolute()}")
        assert len(recorder) == 1, recorder
        # the mcap writer flushes 64 KiB chunks: wait for one on disk, so recover has steps to keep
        w.until(lambda: sum(f.stat().st_size for f in bag.glob("*.mcap")) > 70_000, "a flushed chunk", [proc])
        os.kill(recorder[0], signal.SIGKILL)
    finally:
        w.close()
    _, err = proc.communicate(timeout=DEADLINE)
    assert proc.returncode == 1, err
    assert "recorder_node was killed by SIGKILL" in err
    assert f"`fatigue-dhm bag recover {bag}` rebuilds it" in err
    res = subprocess.run(cli("bag", "recover", bag), capture_output=True, text=True, timeout=DEADLINE)
    assert res.returncode == 0, res.stderr
    with open_bag(tmp_path / "run_recovered") as r:
        assert r.counts[messages.CLOCK] >= 1


def test_sigterm_stops_graph_and_finalises_bag(tmp_path, ros_domain_id):
    bag = tmp_path / "run"
    proc = subprocess.Popen(cli("launch", CONFIG, "--duration", 60, "--bag", bag),
                            stderr=subprocess.PIPE, text=True)
    w = Watcher()
    try:
        w.until(lambda: len(w.states) >= 5, "five steps of the running graph", [proc])
    finally:
        w.close()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=DEADLINE)
    assert proc.returncode == 130, err
    assert "interrupted; stopping the graph" in err
    out = check_contract(bag, strict=False)
    steps = int(out.split("contract holds: 11 topics, ")[1].split()[0])
    assert 5 <= steps < 6000


def _processes_mentioning(text: str) -> list[int]:
    """Pids of this machine's processes whose command line contains ``text`` (Linux /proc)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if text in (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace"):
                    pids.append(int(d.name))
            except OSError:       # ended meanwhile
                pass
    return pids


def test_nodes_of_a_killed_launcher_stop_and_finalise_the_bag(tmp_path, ros_domain_id):
    """A launcher killed with SIGKILL cannot stop its nodes; each notices it has been re-parented
    (nodes/base.launcher_gone) and stops itself: the recorder finalises the bag, and no node is
    left to answer the next graph of the same ROS_DOMAIN_ID (a CI run failed on such leftovers)."""
    config = tmp_path / "reference_copy.yaml"          # a path only this run's processes carry
    config.write_text(CONFIG.read_text())
    bag = tmp_path / "run"
    proc = subprocess.Popen(cli("launch", config, "--duration", 60, "--bag", bag), stderr=subprocess.DEVNULL)
    w = Watcher()
    try:
        w.until(lambda: len(w.states) >= 5, "five steps of the running graph", [proc])
        nodes = [pid for pid in _processes_mentioning(str(config)) if pid != proc.pid]
        assert len(nodes) == len(launcher.LAUNCHED), nodes
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=DEADLINE)
        end = time.monotonic() + DEADLINE
        while _processes_mentioning(str(config)):
            assert time.monotonic() < end, "nodes of the killed launcher still running"
            time.sleep(0.1)
    finally:
        w.close()
        if proc.poll() is None:              # failed before the kill: stop the graph the usual way
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=DEADLINE)
    out = check_contract(bag, strict=False)
    steps = int(out.split("contract holds: 11 topics, ")[1].split()[0])
    assert 5 <= steps < 6000


def test_launch_file_matches_launcher():
    """launch/fatigue_dhm.launch.py (ros2 launch is not installed here) starts the nodes of
    the one node list, as the launcher does, with the same overrides."""
    import ast

    from fatigue_dhm_ros import node_list
    text = (ROOT / "launch" / "fatigue_dhm.launch.py").read_text()
    tree = ast.parse(text)
    imported = {a.name for n in tree.body if isinstance(n, ast.ImportFrom) and n.module == "fatigue_dhm_ros.node_list"
                for a in n.names}
    assert {"LAUNCHED", "RECORDER"} <= imported
    assigned = {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
    assert not assigned & {"STAGE_NODES", "RECORDER", "NODES"}, "the launch file restates the node list"
    assert launcher.LAUNCHED is node_list.LAUNCHED and launcher.RECORDER == node_list.RECORDER
    assert set(node_list.LAUNCHED) == set(node_list.NODES)
    assert '"launch.record": True, "use_sim_time": True' in text
    assert '"recorder.path"' in text and '"sim.duration"' in text
