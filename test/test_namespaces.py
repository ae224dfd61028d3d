"""Namespaces (issue 14): the contract's /dhm/... names are the default namespace's; two graphs
under two namespaces share one ROS domain without seeing each other, and their bags read back
as the contract (analyze, params, the bag checker with --namespace)."""
import json
import subprocess

from conftest import check_contract
from test_launcher import CONFIG, DEADLINE, assert_equal_to_loop, cli

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.core.config.namespace import contract_name, frame_prefix, graph_name, in_namespace, relative_name
from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.tools import launcher
from fatigue_dhm_ros.tools.simulate import simulate

DURATION = 1.0  # sim s: 100 steps per graph, both graphs at once on 2 shared cores


def test_names_under_a_namespace():
    assert relative_name(messages.JOINT_STATES) == "joint_states"
    assert relative_name(messages.CLOCK) == "/clock" and relative_name("/tf") == "/tf"
    assert in_namespace(messages.JOINT_STATES, "subject1") == "/subject1/joint_states"
    assert in_namespace(messages.JOINT_STATES, "/a/b/") == "/a/b/joint_states"
    assert in_namespace(messages.JOINT_STATES) == messages.JOINT_STATES
    assert in_namespace("/robot_description", "subject1") == "/robot_description"
    for topic in list(messages.TOPICS) + ["/dhm/external_wrench/hand_r", "/tf_static"]:
        assert contract_name(in_namespace(topic, "/a/b"), "/a/b") == topic
    assert contract_name("/subject2/joint_states", "subject1") == "/subject2/joint_states"
    assert graph_name(messages.CLOCK, "subject1") == "/subject1/clock" and graph_name(messages.CLOCK) == messages.CLOCK
    assert contract_name("/subject1/clock", "/subject1") == messages.CLOCK
    assert frame_prefix("dhm") == frame_prefix("/dhm") == "" and frame_prefix("/subject1") == "subject1/"


def test_bad_namespace_fails_before_start(tmp_path):
    res = subprocess.run(cli("launch", CONFIG, "--duration", DURATION, "--bag", tmp_path / "b",
                             "--namespace", "1st"), capture_output=True, text=True, timeout=DEADLINE)
    assert res.returncode == 2
    assert "--namespace '1st' is not a valid ROS namespace" in res.stderr
    assert not (tmp_path / "b").exists()


def test_namespace_moves_every_node_topic():
    args = launcher.ros_args(str(CONFIG), {}, "subject1")
    assert args[-4:] == ["-r", "__ns:=/subject1", "-r", "/clock:=/subject1/clock"]
    assert "-r" not in launcher.ros_args(str(CONFIG), {})   # default path: the nodes' own 'dhm'


def _frames(reader, topic):
    for _, _, msg in reader.messages([topic]):
        return {t.header.frame_id for t in msg.transforms} | {t.child_frame_id for t in msg.transforms}
    return set()


def test_two_namespaces_in_one_domain(tmp_path, ros_domain_id):
    """Processes under /subject1 and a composed graph under /subject2 at once, one domain: both
    finish, each bag has exactly one message per step on its own topics (a graph hearing the other
    would record or answer twice), and each equals the in-process loop (= a single run)."""
    runs = {ns: tmp_path / ns for ns in ("subject1", "subject2")}
    procs = {ns: subprocess.Popen(cli("launch", CONFIG, "--duration", DURATION, "--bag", bag, "--namespace", ns,
                                      *(["--composed"] if ns == "subject2" else [])),
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for ns, bag in runs.items()}
    logs = {ns: p.communicate(timeout=DEADLINE)[0] for ns, p in procs.items()}
    for ns, p in procs.items():
        assert p.returncode == 0, f"{ns}:\n{logs[ns]}"
        assert "second message" not in logs[ns] and "dropped" not in logs[ns], logs[ns]
    steps = round(DURATION / 0.01)
    for ns, bag in runs.items():
        other = next(o for o in runs if o != ns)
        with open_bag(bag) as r:
            raw = {c.topic for c in r.connections}
            assert r.metadata["namespace"] == f"/{ns}"
            assert {f"/{ns}/joint_states", f"/{ns}/torque_command", f"/{ns}/clock", "/tf"} <= raw
            assert not any(t.startswith("/dhm/") or t.startswith(f"/{other}/") for t in raw), raw
            assert all(r.counts[t] == steps for t in messages.TOPICS), r.counts   # contract names, read back
            frames = _frames(r, "/tf") | _frames(r, "/tf_static")
            # every frame of the operator under NS/; the fixed frame 'world' is the one both share
            assert "world" in frames and all(f.startswith(f"{ns}/") for f in frames - {"world"}), frames
        assert_equal_to_loop(bag, DURATION)
        check_contract(bag, namespace=ns)
    # the tools read a namespaced bag as any other
    out = tmp_path / "rerun.yaml"
    res = subprocess.run(cli("params", runs["subject1"], "-o", out), capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert load_params(out)["sim.duration"] == DURATION
    # analyze reads it as the bag of the same run in the default namespace (simulate, no DDS)
    default = tmp_path / "default"
    assert simulate(str(CONFIG), DURATION, str(default)) == steps
    summaries = []
    for bag in (runs["subject1"], default):
        res = subprocess.run(cli("analyze", bag, "--out", tmp_path / f"an_{bag.name}", "--no-kinematics",
                                 "--no-plots"),
                             capture_output=True, text=True, timeout=DEADLINE)
        assert res.returncode == 0, res.stdout + res.stderr
        summary = json.loads((tmp_path / f"an_{bag.name}" / "summary.json").read_text())
        assert summary.pop("bag") == str(bag)
        summaries.append(summary)
    assert summaries[0]["n_samples"] == round(DURATION / 0.01)
    assert summaries[0] == summaries[1]
