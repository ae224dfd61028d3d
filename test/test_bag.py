"""core/bagio/bag.py: writing contract bags (mcap, sqlite3), metadata, finalising on stops, clear read errors."""
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import check_contract
from test_messages import make_step

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio import bag
from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.core.runtime.provenance import run_metadata
from fatigue_dhm_ros.tools.stop_signals import sigterm_as_exit

CONTRACT = {t: s.msgtype for t, s in messages.TOPICS.items()}
PARAMS = {"sim.dt": 0.01, "fatigue.groups.shoulder.F": 0.01, "human.sex": "female"}


def write_bag(path, storage="mcap", steps=5):
    meta = run_metadata(PARAMS, task=["hand_r", "hand_l"], body=["hand_r"], scenario="unit")
    with bag.BagWriter(path, storage, meta) as w:
        for k in range(steps):
            messages.record_step(w, make_step(k, seed=k))
    return w


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_contract_bag_round_trip(tmp_path, storage):
    path = tmp_path / "run"
    w = write_bag(path, storage, steps=5)
    assert w.counts == {t: 5 for t in messages.TOPICS}
    assert "contract holds: 11 topics, 5 steps" in check_contract(path)
    with bag.open_bag(path, require=CONTRACT) as r:
        assert r.counts == {t: 5 for t in messages.TOPICS}
        assert r.metadata["task"] == ["hand_r", "hand_l"] and r.metadata["scenario"] == "unit"
        assert PARAMS.items() <= bag.params_from_metadata(r.metadata).items()
        got = [(topic, t) for topic, t, _ in r.messages([messages.TASK_ERRORS])]
        assert got == [(messages.TASK_ERRORS, messages.time_to_ns(k * 0.01)) for k in range(5)]
        for topic, t, msg in r.messages([messages.MAX_TORQUE]):
            k = round(t / 1e7)
            np.testing.assert_array_equal(messages.decode(topic, msg).array, make_step(k, seed=k).max_torque)
    text = (path / "metadata.yaml").read_text()
    assert "reliability: reliable" in text and "durability: volatile" in text and "history: keep_last" in text


def test_params_metadata_is_a_loadable_params_file(tmp_path):
    path = tmp_path / "run"
    write_bag(path, steps=1)
    with bag.open_bag(path) as r:
        f = tmp_path / "p.yaml"
        f.write_text(r.metadata["params"])
    assert PARAMS.items() <= load_params(f).items()


def test_independent_mcap_reader(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path = tmp_path / "run"
    write_bag(path, steps=3)
    (mcap_file,) = path.glob("*.mcap")
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        seen = {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
            if channel.topic == messages.FATIGUE_STATE:
                k = round(message.log_time / 1e7)
                t, step, a = messages.decode(messages.FATIGUE_STATE, decoded)
                assert step == k
                np.testing.assert_array_equal(a, make_step(k, seed=k).fatigue_state)
            if channel.topic == messages.JOINT_STATES:
                assert list(decoded.name)[:2] == ["lumbar_extension", "lumbar_bending"]
        assert seen == {t: 3 for t in messages.TOPICS}
        f.seek(0)
        records = list(make_reader(f).iter_metadata())
    meta = {r.name: r.metadata for r in records}
    custom = meta["rosbag2"]["serialized_metadata"]
    assert "fatigue_dhm.task" in custom and "hand_l" in custom


def test_exception_in_block_still_finalises(tmp_path):
    path = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        with bag.BagWriter(path, "mcap", {"note": "interrupted"}) as w:
            messages.record_step(w, make_step(0))
            raise KeyboardInterrupt
    with bag.open_bag(path) as r:
        assert r.counts[messages.JOINT_STATES] == 1 and r.metadata["note"] == "interrupted"


SIGTERM_SCRIPT = """
import sys, itertools
from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio import bag
from fatigue_dhm_ros.tools.stop_signals import sigterm_as_exit
sys.path.insert(0, {testdir!r})
from test_messages import make_step
with sigterm_as_exit() as guard, bag.BagWriter({path!r}, {storage!r}, {{"note": "sigterm"}}, guard=guard) as w:
    for k in itertools.count():
        messages.record_step(w, make_step(k))
        if k == 2:
            print("ready", flush=True)
"""


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_sigterm_leaves_readable_bag(tmp_path, storage):
    path = tmp_path / "run"
    script = SIGTERM_SCRIPT.format(path=str(path), storage=storage, testdir=str(Path(__file__).parent))
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 143
    with bag.open_bag(path, require=CONTRACT) as r:
        n = r.counts[messages.JOINT_STATES]
        assert n >= 3 and r.metadata["note"] == "sigterm"
        assert sum(1 for _ in r.raw_messages()) == sum(r.counts.values())
    check_contract(path, strict=False)


def test_atexit_closes_forgotten_writer(tmp_path):
    path = tmp_path / "run"
    script = (f"from fatigue_dhm_ros.core.bagio import bag\n"
              f"w = bag.BagWriter({str(path)!r}).open()\n"
              f"w.write('/x', 'std_msgs/msg/Float64MultiArray', 5, bytes(16))\n")
    subprocess.run([sys.executable, "-c", script], check=True)
    with bag.open_bag(path) as r:
        assert r.counts == {"/x": 1}


def test_open_errors_name_file_and_fault(tmp_path):
    with pytest.raises(bag.BagError, match=r"bag .*nope does not exist"):
        bag.open_bag(tmp_path / "nope")
    f = tmp_path / "file.db3"
    f.write_bytes(b"x")
    with pytest.raises(bag.BagError, match="is a file; pass the bag directory"):
        bag.open_bag(f)
    f = tmp_path / "file.mcap"
    f.write_bytes(b"x")
    with pytest.raises(bag.BagError, match="file.mcap: cannot open file.mcap .File magic is invalid"):
        bag.open_bag(f)
    d = tmp_path / "unfinished"
    d.mkdir()
    (d / "unfinished_0.mcap").write_bytes(b"\x89MCAP0\r\n")
    with pytest.raises(bag.BagError, match=r"unfinished: metadata.yaml is missing and cannot open unfinished_0.mcap"):
        bag.open_bag(d)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(bag.BagError, match="no .mcap/.db3 file: not a rosbag2 bag"):
        bag.open_bag(empty)


def test_foreign_bag_names_missing_topics(tmp_path):
    path = tmp_path / "foreign"
    with bag.BagWriter(path) as w:
        w.write(messages.CLOCK, messages.CLOCK_TYPE, 0, messages.serialize(messages.encode_clock(0.0)))
        raw = messages.serialize(messages.encode_array(messages.BASE_STATE, 0, 0, np.zeros(13)))
        w.write(messages.JOINT_STATES, messages.ARRAY_TYPE, 0, raw)
    with pytest.raises(bag.BagError) as err:
        bag.open_bag(path, require=CONTRACT)
    text = str(err.value)
    assert str(path) in text and "/dhm/task_errors" in text and "/clock" not in text.split("missing")[1].split("]")[0]
    assert "/dhm/joint_states is std_msgs/msg/Float64MultiArray, expected sensor_msgs/msg/JointState" in text


def test_mcap_without_metadata_yaml_still_opens(tmp_path):
    path = tmp_path / "run"
    write_bag(path, steps=2)
    (path / "metadata.yaml").unlink()
    with bag.open_bag(path, require=CONTRACT) as r:
        assert r.counts[messages.FATIGUE_STATE] == 2 and r.metadata["body"] == ["hand_r"]
    (mcap_file,) = path.glob("*.mcap")
    with bag.open_bag(mcap_file) as r:
        assert r.counts[messages.CLOCK] == 2


def test_truncated_mcap_is_reported(tmp_path):
    path = tmp_path / "run"
    write_bag(path, steps=20)
    (mcap_file,) = path.glob("*.mcap")
    data = mcap_file.read_bytes()
    mcap_file.write_bytes(data[: len(data) // 2])
    with pytest.raises(bag.BagError, match=str(path)):
        with bag.open_bag(path) as r:
            for _ in r.messages():
                pass


def test_writer_refuses_existing_and_unknown_storage(tmp_path):
    with pytest.raises(bag.BagError, match="exists already"):
        bag.BagWriter(tmp_path).open()
    with pytest.raises(bag.BagError, match="unknown storage 'rosbag1'"):
        bag.BagWriter(tmp_path / "x", "rosbag1")
    w = bag.BagWriter(tmp_path / "y").open()
    w.write("/a", messages.CLOCK_TYPE, 0, messages.serialize(messages.encode_clock(0.0)))
    with pytest.raises(bag.BagError, match="topic /a has type rosgraph_msgs/msg/Clock"):
        w.write("/a", messages.ARRAY_TYPE, 0, b"")
    w.close()
    w.close()
    assert os.path.isfile(tmp_path / "y" / "metadata.yaml")


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_signal_inside_a_write_takes_effect_after_it(tmp_path, storage):
    """SIGTERM landing between rosbags storing a message and counting it (the 35 vs 34 flake
    of test_sigterm_leaves_readable_bag) must not split the write: metadata == storage."""
    path = tmp_path / "run"
    with pytest.raises(SystemExit):
        with sigterm_as_exit() as guard, bag.BagWriter(path, storage, {"note": "mid-write"}, guard=guard) as w:
            messages.record_step(w, make_step(0))
            store = w._writer.storage.write

            def store_then_signal(*args):
                store(*args)
                signal.raise_signal(signal.SIGTERM)  # the handler runs before this returns

            w._writer.storage.write = store_then_signal
            messages.record_step(w, make_step(1))
    with bag.open_bag(path, require=CONTRACT) as r:
        # step 0, and the step in progress: record_step writes a step in one write_many call
        assert sum(r.counts.values()) == 2 * len(messages.TOPICS)
        assert sum(1 for _ in r.raw_messages()) == sum(r.counts.values())
