"""messages.decode_columns against a second implementation: rosbags' deserialized messages.

A short real run (core.loop.Loop, recorded as ``simulate`` records) is read back both ways and
every array must be equal exactly; messages in another layout or byte order in the middle
take the full decoders, and a bad value anywhere raises the decoders' error."""
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import BagWriter, open_bag
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.provenance import run_metadata
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.messages import columns
from fatigue_dhm_ros.messages.types import typestore

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """{topic: [raw CDR]} of a 40-step reference run, as its bag holds them."""
    path = tmp_path_factory.mktemp("columns") / "run"
    loop = Loop(Scenario.from_file(CONFIG, {"sim.duration": 0.4}))
    with BagWriter(path, "mcap", run_metadata({})) as w:
        for sd in loop.run():
            messages.record_step(w, sd)
    out: dict[str, list[bytes]] = {}
    with open_bag(path) as bag:
        for topic, _, _, raw in bag.raw_messages():
            out.setdefault(topic, []).append(bytes(raw))
    return out


def reference(topic, raws):
    """The arrays of rosbags' deserializer: what the columns must equal."""
    msgs = [typestore().deserialize_cdr(r, messages.SPECS[topic].msgtype) for r in raws]
    if messages.SPECS[topic].labels is not None:
        data = np.array([m.data for m in msgs])
        sizes = [d.size for d in msgs[0].layout.dim]
        return {"times": data[:, 0], "steps": data[:, 1], "array": data[:, 2:].reshape(-1, *sizes)}
    return {"times": np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in msgs]),
            **{f: np.array([getattr(m, f) for m in msgs]).reshape(len(msgs), -1)
               for f in messages.JOINT_STATE_FIELDS}}


def assert_columns_equal(columns, want):
    for key, value in want.items():
        np.testing.assert_array_equal(getattr(columns, key), value, err_msg=key)


@pytest.mark.parametrize("topic", list(messages.RUN_TOPICS))
def test_columns_equal_rosbags(recorded, topic, monkeypatch):
    raws = recorded[topic]
    assert len(raws) == 40

    def per_message(*args, **kwargs):
        raise AssertionError("a message of the first one's layout went the per-message way")

    monkeypatch.setattr(columns, "decode_cdr", per_message)   # only the first is decoded one by one
    assert_columns_equal(messages.decode_columns(topic, raws), reference(topic, raws))


def test_other_layout_and_byte_order_take_the_full_decoder(recorded):
    ts = typestore()
    raws = list(recorded[messages.JOINT_STATES])
    msg = ts.deserialize_cdr(raws[5], messages.JOINT_STATE_TYPE)
    big = ts.serialize_cdr(msg, messages.JOINT_STATE_TYPE, little_endian=False)
    msg.header.frame_id = "world"          # another length: not the first message's layout
    framed = ts.serialize_cdr(msg, messages.JOINT_STATE_TYPE)
    padded = bytearray(raws[9])
    padded[2] = 7                          # encapsulation options differ: a fixed byte of the header
    raws[5], raws[7], raws[9] = big, framed, bytes(padded)
    got = messages.decode_columns(messages.JOINT_STATES, raws)
    want = reference(messages.JOINT_STATES, recorded[messages.JOINT_STATES])
    want["times"][7] = want["times"][5]
    for f in messages.JOINT_STATE_FIELDS:
        want[f][7] = want[f][5]
    assert_columns_equal(got, want)


@pytest.mark.parametrize("topic, index, value, error", [
    (messages.FATIGUE_STATE, 2 + 5, 0.9, "compartments sum"),
    (messages.MAX_TORQUE, 2 + 3, -1.0, "negative maximum"),
    (messages.BASE_STATE, 2 + 0, np.nan, "non-finite value"),
    (messages.TASK_ERRORS, 1, 2.5, "step data"),
])
def test_bad_value_in_any_row_raises_the_decoders_error(recorded, topic, index, value, error):
    raws = list(recorded[topic])
    template = messages.wire.array_template(topic, messages.decode_cdr(topic, raws[0]).array.shape)
    off, _ = template.doubles[0]
    bad = bytearray(raws[30])
    bad[off + 8 * index: off + 8 * index + 8] = np.float64(value).tobytes()
    raws[30] = bytes(bad)
    with pytest.raises(messages.MessageError, match=error):
        messages.decode_columns(topic, raws)


def test_non_finite_joint_state_names_the_joint(recorded):
    raws = list(recorded[messages.JOINT_STATES])
    js = messages.decode_cdr(messages.JOINT_STATES, raws[12])
    js.velocity[4] = np.inf
    raws[12] = messages.cdr_joint_state(js.time, js.position, js.velocity, js.effort)
    with pytest.raises(messages.MessageError, match="non-finite velocity inf at joint"):
        messages.decode_columns(messages.JOINT_STATES, raws)


def test_a_big_endian_first_message_sends_the_rest_the_per_message_way(recorded):
    """The layout bytes are the first message's: after a big-endian first message every
    little-endian one differs from them and takes the per-message decoders."""
    ts = typestore()
    raws = list(recorded[messages.CONTACT_WRENCHES])
    msg = ts.deserialize_cdr(raws[0], messages.ARRAY_TYPE)
    raws[0] = ts.serialize_cdr(msg, messages.ARRAY_TYPE, little_endian=False)
    assert_columns_equal(messages.decode_columns(messages.CONTACT_WRENCHES, raws),
                         reference(messages.CONTACT_WRENCHES, recorded[messages.CONTACT_WRENCHES]))


@pytest.mark.parametrize("storage, compression", [("mcap", "none"), ("mcap", "zstd"), ("mcap", "lz4"),
                                                  ("sqlite3", "none")])
def test_raw_by_topic_equals_rosbags_iteration(tmp_path, storage, compression, monkeypatch):
    """The mcap chunk reader (and the sqlite3 fallback) give every topic's bytes as rosbags does."""
    path = tmp_path / "run"
    loop = Loop(Scenario.from_file(CONFIG, {"sim.duration": 0.3}))
    with BagWriter(path, storage, run_metadata({}), compression=compression, chunk_bytes=4096) as w:
        for sd in loop.run():
            messages.record_step(w, sd)
    topics = [messages.JOINT_STATES, messages.FATIGUE_STATE, messages.TASK_ERRORS]
    with open_bag(path) as bag:
        want = {t: [] for t in topics}
        for topic, _, _, raw in bag.raw_messages(set(topics)):
            want[topic].append(bytes(raw))
        if storage == "mcap":    # read by the chunk reader, not by rosbags' iteration
            monkeypatch.setattr(type(bag), "raw_messages", lambda *a: pytest.fail("rosbags iteration used"))
        got = bag.raw_by_topic(topics)
    assert got == want and all(len(v) == 30 for v in got.values())
