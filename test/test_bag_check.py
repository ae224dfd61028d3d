"""``fatigue-dhm bag check`` (core/bagio/check.py): a bag written by simulate passes, every kind of
broken bag fails naming what is wrong, an unreadable one exits 2.

The broken bags are copies of a good one written message by message with rosbags' own writer
and typestore (not this project's BagWriter or CDR templates); what the checker reports is
compared with what the independent mcap + mcap-ros2-support reader sees in the same files."""
import copy
import json
import math
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import fatigue_dhm_command, run_cli
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import BagError
from fatigue_dhm_ros.core.bagio.check import check_bag
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.tools.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "reference.yaml"
STEPS = 20
TYPES = get_typestore(Stores.ROS2_JAZZY)
# the contract's array layouts as docs/reference/contract.md writes them (axis labels)
LABELS = {"/dhm/base_state": ["field"], "/dhm/max_torque": ["joint", "direction"],
          "/dhm/fatigue_state": ["joint", "direction", "compartment"],
          "/dhm/fatigued_max_torque": ["joint", "direction"], "/dhm/contact_wrenches": ["contact", "field"],
          "/dhm/external_wrench": ["body", "field"], "/dhm/task_errors": ["task", "field"]}


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A bag of STEPS steps of the reference scenario, written by ``simulate``."""
    bag = tmp_path_factory.mktemp("check") / "good"
    assert simulate(str(CONFIG), STEPS * 0.01, str(bag)) == STEPS
    return bag


def cli(*argv):
    """``fatigue-dhm bag check ARGV`` in this process (the command itself: test_the_installed_command)."""
    return run_cli("bag", "check", *argv)


def custom_data(bag):
    return dict(yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]["custom_data"])


def rewrite(src, dst, edit=None, rename=None, metadata=None):
    """Copy bag ``src`` to ``dst`` with rosbags' reader and writer.

    ``edit = (topic, change)``: ``change(k, msg) -> [msg, ...]`` (k: the message's index on
    ``topic``) may change, drop ([]) or repeat a deserialized message of ``topic``, or give
    bytes to write as they are;
    ``rename(topic) -> topic`` (None: leave the topic out); ``metadata(dict)`` edits the custom data."""
    meta = custom_data(src)
    if metadata is not None:
        metadata(meta)
    seen = {}
    with AnyReader([src], default_typestore=TYPES) as reader:
        writer = Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        conns = {}
        for c in reader.connections:
            topic = rename(c.topic) if rename else c.topic
            if topic is None:
                continue
            conns[c.id] = writer.add_connection(topic, c.msgtype, typestore=TYPES,
                                                offered_qos_profiles=c.ext.offered_qos_profiles)
        for c, t, raw in reader.messages(connections=[c for c in reader.connections if c.id in conns]):
            k = seen[c.topic] = seen.get(c.topic, -1) + 1
            msgs = [raw] if edit is None or edit[0] != c.topic else [
                m if isinstance(m, bytes) else TYPES.serialize_cdr(m, c.msgtype)
                for m in edit[1](k, TYPES.deserialize_cdr(raw, c.msgtype))]
            for m in msgs:
                writer.write(conns[c.id], t, m)
        for key, value in meta.items():
            writer.set_custom_data(key, value)
        writer.close()
    return dst


def on(topic, step, change):
    """An ``edit`` that applies ``change(msg) -> [msgs]`` to message ``step`` of ``topic``."""
    return topic, lambda k, msg: change(msg) if k == step else [msg]


def mcap_messages(bag):
    """(topic, log time ns, decoded message) of the bag's mcap, read by mcap + mcap-ros2-support."""
    (mcap_file,) = Path(bag).glob("*.mcap")
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(ch.topic, m.log_time, d) for _, ch, m, d in reader.iter_decoded_messages()]


def test_a_simulated_bag_holds_the_contract(good):
    res = cli(good, "--strict")
    assert res.returncode == 0, res.stdout + res.stderr
    assert f"contract holds: 11 topics, {STEPS} steps" in res.stdout
    verdict = json.loads(cli(good, "--strict", "--json").stdout)
    assert verdict["ok"] and verdict["steps"] == STEPS and verdict["problems"] == []
    # the checker's counts and the independent reader's
    counts = {}
    for topic, _, _ in mcap_messages(good):
        counts[topic] = counts.get(topic, 0) + 1
    assert {t: v["count"] for t, v in verdict["topics"].items()} == {t: counts[t] for t in messages.TOPICS}


def test_the_independent_reader_sees_the_documented_layout(good):
    """What the check accepts is what the contract page says, read without this project's code:
    every array carries data_offset 2, data[0] = sim time = bag time, data[1] = step, then a
    row-major payload; JointState stamps are the sim time; joint names in the contract order."""
    for topic, log_ns, msg in mcap_messages(good):
        if topic in LABELS:
            dims = msg.layout.dim
            assert [d.label for d in dims] == LABELS[topic] and msg.layout.data_offset == 2, topic
            sizes = [d.size for d in dims]
            assert [d.stride for d in dims] == [math.prod(sizes[i:]) for i in range(len(sizes))], topic
            assert len(msg.data) == 2 + math.prod(sizes), topic
            t, k = msg.data[0], msg.data[1]
            assert round(t * 1e9) == log_ns and k == round(t / 0.01), topic
        elif topic in ("/dhm/joint_states", "/dhm/desired_torque", "/dhm/torque_command"):
            assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == log_ns
            assert list(msg.name) == list(names.COORDINATES)
    state = [m for t, _, m in mcap_messages(good) if t == "/dhm/fatigue_state"]
    a = np.array([m.data[2:] for m in state]).reshape(len(state), len(names.COORDINATES), 2, 3)
    np.testing.assert_allclose(a.sum(axis=-1), 1.0, atol=1e-9)


def test_a_copy_by_rosbags_holds_the_contract_too(good, tmp_path):
    """The broken bags below are such copies: the copy itself is not what breaks them."""
    assert check_bag(rewrite(good, tmp_path / "copy"), strict=True).ok


def _relabel(msg):
    msg.layout.dim[1].label = "side"
    return [msg]


def _nan(msg):
    msg.data = msg.data.copy()
    msg.data[2 + 7] = math.nan
    return [msg]


def _offset0(msg):
    msg.layout.data_offset = 0
    return [msg]


def _negative(msg):
    msg.data = msg.data.copy()
    msg.data[2 + 2 * 5 + 1] = -1.0
    return [msg]


def _compartments(msg):
    msg.data = msg.data.copy()
    msg.data[2] += 0.01          # MA of lumbar_extension, positive: the three no longer sum to 1
    return [msg]


def _names(msg):
    msg.name = [msg.name[1], msg.name[0], *msg.name[2:]]
    return [msg]


def _twice(msg):
    return [msg, copy.deepcopy(msg)]


def _off_grid(msg):
    msg.header.stamp.nanosec += 3_000_000
    return [msg]


def _step(msg):
    msg.data = msg.data.copy()
    msg.data[1] += 1
    return [msg]


BROKEN = {   # edit -> what the report names (one line of it)
    "wrong label": (on("/dhm/max_torque", 4, _relabel),
                    "/dhm/max_torque: labels ['joint', 'side'], expected ['joint', 'direction']"),
    "NaN": (on("/dhm/fatigued_max_torque", 9, _nan),
            "/dhm/fatigued_max_torque: non-finite value nan at joint=neck_flexion, direction=negative "
            "(message at bag time 0.09 s)"),
    "data_offset": (on("/dhm/base_state", 0, _offset0), "/dhm/base_state: data_offset 0, expected 2"),
    "negative maximum": (on("/dhm/max_torque", 2, _negative),
                         "/dhm/max_torque: negative maximum -1.0 at joint=neck_rotation, direction=negative"),
    "compartments": (on("/dhm/fatigue_state", 3, _compartments),
                     "/dhm/fatigue_state: compartments sum to 1.01, not 1, at joint=lumbar_extension, "
                     "direction=positive"),
    "joint order": (on("/dhm/torque_command", 1, _names),
                    "/dhm/torque_command: joint name order differs at index 0: 'lumbar_bending'"),
    "duplicate step": (on("/dhm/contact_wrenches", 6, _twice),
                       "/dhm/contact_wrenches: sim time 0.06 s (step 6) recorded twice"),
    "off the dt grid": (on("/dhm/desired_torque", 5, _off_grid),
                        "/dhm/desired_torque: stamp 0.053"),
    "step index": (on("/dhm/task_errors", 8, _step),
                   "/dhm/task_errors: step data[1] = 9 at sim time 0.08 s, expected 8"),
    "truncated CDR": (on("/dhm/base_state", 7, lambda m: [bytes(TYPES.serialize_cdr(m, messages.ARRAY_TYPE))[:40]]),
                      "/dhm/base_state: message at bag time 0.07 s cannot be deserialized"),
    "no message": (("/dhm/external_wrench", lambda k, m: []),
                   "/dhm/external_wrench: recorded, but holds no message"),
}


def test_a_missing_topic_is_named(good, tmp_path):
    bag = rewrite(good, tmp_path / "missing", rename=lambda t: None if t == "/dhm/task_errors" else t)
    res = cli(bag)
    assert res.returncode == 1 and "  - /dhm/task_errors: missing\n" in res.stdout, res.stdout
    assert "/dhm/task_errors" not in {t for t, _, _ in mcap_messages(bag)}


@pytest.mark.parametrize("case", BROKEN)
def test_a_broken_bag_fails_naming_what_is_wrong(good, tmp_path, case):
    edit, named = BROKEN[case]
    bag = rewrite(good, tmp_path / "broken", edit)
    res = cli(bag)
    assert res.returncode == 1, res.stdout + res.stderr
    assert "contract broken:" in res.stdout and named in res.stdout, res.stdout
    # the broken bag is what the independent reader reads: the fault is in the file, not in the copy
    topic = named.split(":")[0]
    if case == "truncated CDR":
        with pytest.raises(struct.error):
            mcap_messages(bag)
        return
    got = [m for t, _, m in mcap_messages(bag) if t == topic]
    assert (not got) if case == "no message" else len(got) in (STEPS, STEPS + 1), case


def test_strict_wants_one_message_per_topic_per_step_and_the_metadata(good, tmp_path):
    dropped = rewrite(good, tmp_path / "dropped", on("/dhm/torque_command", 12, lambda m: []))
    assert check_bag(dropped).ok                       # a gap is no fault of the messages themselves
    strict = check_bag(dropped, strict=True)
    assert strict.problems == [f"/dhm/torque_command: {STEPS - 1} messages for {STEPS} steps "
                               f"(first step missing: 12)"]
    bare = rewrite(good, tmp_path / "bare", metadata=lambda m: [m.pop(k) for k in ("fatigue_dhm.params",
                                                                                   "fatigue_dhm.task")])
    assert check_bag(bare).ok
    assert check_bag(bare, strict=True).problems == [
        "custom metadata: missing fatigue_dhm.params, fatigue_dhm.task"]


def test_metadata_must_agree_with_the_arrays(good, tmp_path):
    def two_tasks(meta):
        meta["fatigue_dhm.task"] = json.dumps(["hand_r"])
    bag = rewrite(good, tmp_path / "tasks", metadata=two_tasks)
    problems = check_bag(bag).problems
    assert len(problems) == 1 and problems[0].startswith(
        "/dhm/task_errors: axis 'task' has size 2, expected 1"), problems


def test_a_bag_under_a_namespace(good, tmp_path):
    """Under namespace /subject1 the /dhm/ names are /subject1/ and /clock is /subject1/clock;
    the bag's 'namespace' metadata says so, or --namespace."""
    def move(topic):
        return "/subject1/clock" if topic == "/clock" else topic.replace("/dhm/", "/subject1/", 1)
    bag = rewrite(good, tmp_path / "ns", rename=move,
                  metadata=lambda m: m.update({"fatigue_dhm.namespace": "/subject1"}))
    res = check_bag(bag, strict=True)
    assert res.ok and res.topics["/dhm/joint_states"].recorded_as == "/subject1/joint_states", res.problems
    assert res.topics["/clock"].recorded_as == "/subject1/clock"
    assert cli(bag, "--strict", "--namespace", "subject1").returncode == 0
    res = cli(bag, "--namespace", "subject2")
    assert res.returncode == 1 and "/dhm/joint_states: missing (looked for it under /subject2)" in res.stdout
    assert "custom metadata 'namespace': /subject1, checked as /subject2" in res.stdout
    unlabelled = rewrite(good, tmp_path / "ns_no_meta", rename=move)
    assert "/dhm/joint_states: missing" in cli(unlabelled).stdout
    assert cli(unlabelled, "--strict", "--namespace", "/subject1").returncode == 0


def test_a_wrong_type_is_named(good, tmp_path):
    src, dst = good, tmp_path / "typed"
    with AnyReader([src], default_typestore=TYPES) as reader:
        writer = Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        for c in reader.connections:
            conn = writer.add_connection(c.topic, "std_msgs/msg/String" if c.topic == "/dhm/base_state" else c.msgtype,
                                         typestore=TYPES)
            for _, t, raw in reader.messages(connections=[c]):
                if c.topic == "/dhm/base_state":
                    raw = TYPES.serialize_cdr(TYPES.types["std_msgs/msg/String"](data="x"), "std_msgs/msg/String")
                writer.write(conn, t, raw)
        for key, value in custom_data(src).items():
            writer.set_custom_data(key, value)
        writer.close()
    res = cli(dst)
    assert res.returncode == 1
    assert "/dhm/base_state: type std_msgs/msg/String, expected std_msgs/msg/Float64MultiArray" in res.stdout


def test_an_unreadable_bag_exits_2(tmp_path):
    res = cli(tmp_path / "nothing")
    assert res.returncode == 2 and "does not exist" in res.stderr, res.stderr
    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "junk.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(100))
    res = cli(junk)
    assert res.returncode == 2 and "fatigue-dhm bag check" in res.stderr and "Traceback" not in res.stderr, res.stderr
    with pytest.raises(BagError):
        check_bag(junk)


def test_the_installed_command(good, tmp_path):
    """The console script exits with what main() returns (0, 1, 2: the tests above): 1 on a broken bag."""
    broken = rewrite(good, tmp_path / "broken", on("/dhm/max_torque", 4, _relabel))
    res = subprocess.run([*fatigue_dhm_command(), "bag", "check", str(broken), "--strict"], capture_output=True,
                         text=True)
    assert res.returncode == 1 and "/dhm/max_torque: labels ['joint', 'side']" in res.stdout, res.stdout + res.stderr
