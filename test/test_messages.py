"""messages.py: encode/decode round trips (rclpy and rosbags objects) and every rejection."""
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.stepdata import StepData
from fatigue_dhm_ros.messages import wire as cdr_wire
from fatigue_dhm_ros.tools.message_text import format_message

NJ = len(names.COORDINATES)
TS = get_typestore(Stores.ROS2_JAZZY)


def make_step(k=7, dt=0.01, nb=1, nt=2, seed=0):
    rng = np.random.default_rng(seed)
    fat = rng.random((NJ, 2, 3))
    fat /= fat.sum(axis=-1, keepdims=True)
    return StepData(
        step=k, time=k * dt, q=rng.normal(size=NJ), qd=rng.normal(size=NJ), effort=rng.normal(size=NJ),
        base=rng.normal(size=13), tau_des=rng.normal(size=NJ), max_torque=rng.random((NJ, 2)) * 100,
        fatigue_state=fat, fatigued_max_torque=rng.random((NJ, 2)) * 50, tau_cmd=rng.normal(size=NJ),
        contact_wrenches=rng.normal(size=(2, 6)), external_wrench=rng.normal(size=(nb, 6)),
        task_errors=rng.normal(size=(nt, 3)))


def via_rosbags(msg, msgtype):
    return TS.deserialize_cdr(messages.serialize(msg), msgtype)


def decode_by(path, topic, msg, **kw):
    """The decoders of a message object, or decode_cdr of its rclpy serialization (what
    a node takes from the wire: its own layout is read in place, others deserialized)."""
    if path == "cdr":
        return messages.decode_cdr(topic, messages.serialize(msg), **kw)
    if messages.TOPICS[topic].labels is not None:
        return messages.decode_array(topic, msg, **kw)
    return messages.decode(topic, msg)


@pytest.mark.parametrize("backend", ["rclpy", "rosbags"])
def test_step_round_trip(backend):
    sd = make_step()
    msgs = messages.step_messages(sd)
    assert list(msgs) == list(messages.TOPICS)
    got = {}
    for topic, msg in msgs.items():
        if backend == "rosbags":
            msg = via_rosbags(msg, messages.TOPICS[topic].msgtype)
        got[topic] = messages.decode(topic, msg)
    assert messages.step_of(got[messages.CLOCK], 0.01) == sd.step
    js = got[messages.JOINT_STATES]
    assert messages.step_of(js.time, 0.01) == 7
    np.testing.assert_array_equal(js.position, sd.q)
    np.testing.assert_array_equal(js.velocity, sd.qd)
    np.testing.assert_array_equal(js.effort, sd.effort)
    np.testing.assert_array_equal(got[messages.DESIRED_TORQUE].effort, sd.tau_des)
    assert got[messages.DESIRED_TORQUE].position.size == 0
    np.testing.assert_array_equal(got[messages.TORQUE_COMMAND].effort, sd.tau_cmd)
    for topic, field in [(messages.BASE_STATE, "base"), (messages.MAX_TORQUE, "max_torque"),
                         (messages.FATIGUE_STATE, "fatigue_state"),
                         (messages.FATIGUED_MAX_TORQUE, "fatigued_max_torque"),
                         (messages.CONTACT_WRENCHES, "contact_wrenches"), (messages.EXTERNAL_WRENCH, "external_wrench"),
                         (messages.TASK_ERRORS, "task_errors")]:
        t, k, a = got[topic]
        assert (t, k) == (sd.time, sd.step), topic
        np.testing.assert_array_equal(a, getattr(sd, field), err_msg=topic)


def test_layout_matches_ros_docs():
    msg = messages.encode_array(messages.FATIGUE_STATE, 0.5, 50, make_step().fatigue_state)
    dims = [(d.label, d.size, d.stride) for d in msg.layout.dim]
    assert dims == [("joint", NJ, NJ * 6), ("direction", 2, 6), ("compartment", 3, 3)]
    assert msg.layout.data_offset == 2 and len(msg.data) == 2 + NJ * 6
    assert msg.data[0] == 0.5 and msg.data[1] == 50


def test_empty_body_axis_round_trips():
    msg = messages.encode_array(messages.EXTERNAL_WRENCH, 0.0, 0, np.zeros((0, 6)))
    assert messages.decode_array(messages.EXTERNAL_WRENCH, msg).array.shape == (0, 6)


def _arr(topic=messages.MAX_TORQUE, k=3):
    sd = make_step(k)
    field = {messages.MAX_TORQUE: "max_torque", messages.FATIGUE_STATE: "fatigue_state", messages.BASE_STATE: "base",
             messages.TASK_ERRORS: "task_errors"}[topic]
    return messages.encode_array(topic, sd.time, sd.step, getattr(sd, field))


@pytest.mark.parametrize("mutate, words", [
    (lambda m: setattr(m.layout.dim[0], "label", "joints"), "labels"),
    (lambda m: setattr(m.layout.dim[1], "size", 3), "axis 'direction' has size 3"),
    (lambda m: setattr(m.layout.dim[0], "stride", 2), "strides"),
    (lambda m: setattr(m.layout, "data_offset", 0), "data_offset 0"),
    (lambda m: setattr(m, "data", list(m.data)[:-1]), "data length"),
    (lambda m: m.data.__setitem__(5, float("nan")), "non-finite value nan at joint=lumbar_bending"),
    (lambda m: m.data.__setitem__(2, float("inf")), "non-finite value inf at joint=lumbar_extension"),
    (lambda m: m.data.__setitem__(3, -1.0), "negative maximum -1.0 at joint=lumbar_extension, direction=negative"),
    (lambda m: m.data.__setitem__(1, 2.5), "step data[1] = 2.5"),
    (lambda m: m.data.__setitem__(0, float("nan")), "sim time data[0]"),
])
@pytest.mark.parametrize("path", ["object", "cdr"])
def test_array_rejections(mutate, words, path):
    msg = _arr()
    mutate(msg)
    with pytest.raises(messages.MessageError) as err:
        decode_by(path, messages.MAX_TORQUE, msg)
    assert words in str(err.value) and "/dhm/max_torque" in str(err.value)


def test_array_rejections_on_rosbags_object():
    msg = via_rosbags(_arr(), messages.ARRAY_TYPE)
    msg.data = msg.data.copy()
    msg.data[4] = -np.inf
    with pytest.raises(messages.MessageError, match="non-finite value -inf"):
        messages.decode_array(messages.MAX_TORQUE, msg)


def test_wrong_joint_count_and_pinned_shape():
    sd = make_step()
    msg = messages.encode_array(messages.TASK_ERRORS, sd.time, sd.step, sd.task_errors)
    assert messages.decode_array(messages.TASK_ERRORS, msg, shape=(2, 3)).array.shape == (2, 3)
    with pytest.raises(messages.MessageError, match="axis 'task' has size 2, expected 4"):
        messages.decode_array(messages.TASK_ERRORS, msg, shape=(4, None))
    with pytest.raises(messages.MessageError, match="axis 'joint' has size 35, expected 36"):
        messages.encode_array(messages.MAX_TORQUE, 0.0, 0, np.ones((35, 2)))
    with pytest.raises(messages.MessageError, match="axis 'field' has size 12, expected 13"):
        messages.encode_array(messages.BASE_STATE, 0.0, 0, np.ones(12))


@pytest.mark.parametrize("path", ["object", "cdr"])
def test_fatigue_compartments_checked(path):
    msg = _arr(messages.FATIGUE_STATE)
    msg.data[2] += 0.01
    with pytest.raises(messages.MessageError, match="sum to 1.01.*joint=lumbar_extension, direction=positive"):
        decode_by(path, messages.FATIGUE_STATE, msg)
    msg = _arr(messages.FATIGUE_STATE)
    msg.data[2], msg.data[3] = -0.5, msg.data[3] + msg.data[2] + 0.5
    with pytest.raises(messages.MessageError, match="outside"):
        decode_by(path, messages.FATIGUE_STATE, msg)


def _js():
    sd = make_step()
    return messages.encode_joint_state(sd.time, sd.q, sd.qd, sd.effort)


@pytest.mark.parametrize("mutate, words", [
    (lambda m: m.name.__setitem__(4, "elbow"), "unknown joint names ['elbow']"),
    (lambda m: setattr(m, "name", m.name[:-1]), "missing joint names ['subtalar_angle_l']"),
    (lambda m: setattr(m, "name", [m.name[1], m.name[0]] + m.name[2:]),
     "order differs at index 0: 'lumbar_bending', expected 'lumbar_extension'"),
    (lambda m: setattr(m, "velocity", list(m.velocity)[:-1]), "velocity has 35 values"),
    (lambda m: setattr(m, "effort", []), "effort has 0 values"),
    (lambda m: m.position.__setitem__(9, float("nan")), "non-finite position nan at joint arm_add_r"),
    (lambda m: m.effort.__setitem__(0, float("inf")), "non-finite effort inf at joint lumbar_extension"),
])
@pytest.mark.parametrize("path", ["object", "cdr"])
def test_joint_state_rejections(mutate, words, path):
    msg = _js()
    mutate(msg)
    with pytest.raises(messages.MessageError) as err:
        decode_by(path, messages.JOINT_STATES, msg)
    assert words in str(err.value)


@pytest.mark.parametrize("path", ["object", "cdr"])
def test_torque_topic_requires_only_effort(path):
    msg = messages.encode_joint_state(0.02, effort=np.ones(NJ))
    assert decode_by(path, messages.TORQUE_COMMAND, msg).effort.tolist() == [1.0] * NJ
    with pytest.raises(messages.MessageError, match="effort has 0 values"):
        decode_by(path, messages.TORQUE_COMMAND, messages.encode_joint_state(0.02, position=np.ones(NJ)))
    with pytest.raises(messages.MessageError, match="position has 0 values"):
        decode_by(path, messages.JOINT_STATES, messages.encode_joint_state(0.02, effort=np.ones(NJ)))
    # extra fields of the right size are accepted (a foreign publisher): the deserializing path
    full = messages.encode_joint_state(0.02, np.zeros(NJ), np.zeros(NJ), np.ones(NJ))
    assert decode_by(path, messages.TORQUE_COMMAND, full).position.tolist() == [0.0] * NJ


# ----------------------------------------------------------------------------- CDR codec

def _wire_values(value):
    """Comparable form of a decoded value (float, JointStateData, Stamped)."""
    if isinstance(value, float):
        return value
    return tuple(np.asarray(v).tobytes() if isinstance(v, np.ndarray) else v for v in value) \
        + tuple(np.asarray(v).shape for v in value if isinstance(v, np.ndarray))


@pytest.mark.parametrize("nb, nt", [(0, 1), (1, 2), (3, 5)])
def test_cdr_bytes_equal_rosbags_serialization(nb, nt):
    """cdr_* against a second implementation: rosbags' serializer of the same message
    (zero padding both), and the same length as rclpy's (its padding bytes are arbitrary)."""
    sd = make_step(k=4321, nb=nb, nt=nt, seed=nb)
    objects, wire = messages.step_messages(sd), messages.step_cdr(sd)
    assert list(wire) == list(messages.TOPICS)
    for topic, raw in wire.items():
        msgtype = messages.TOPICS[topic].msgtype
        via_rclpy = messages.serialize(objects[topic])
        assert raw == bytes(TS.serialize_cdr(TS.deserialize_cdr(via_rclpy, msgtype), msgtype)), topic
        assert len(raw) == len(via_rclpy), topic


def test_decode_cdr_equals_decoding_the_object():
    """Same values bit for bit from our bytes, from rclpy's bytes, from big-endian bytes
    (deserializing path) and from the message object."""
    sd = make_step(k=99, nb=2, nt=3)
    objects, wire = messages.step_messages(sd), messages.step_cdr(sd)
    for topic, msg in objects.items():
        msgtype = messages.TOPICS[topic].msgtype
        want = _wire_values(messages.decode(topic, msg))
        big = bytes(TS.serialize_cdr(TS.deserialize_cdr(wire[topic], msgtype), msgtype, little_endian=False))
        for raw in (wire[topic], messages.serialize(msg), big):
            assert _wire_values(messages.decode_cdr(topic, raw)) == want, topic


def test_decode_cdr_reads_its_own_layout_without_deserializing(monkeypatch):
    sd = make_step(k=5, nb=1, nt=2)
    wire = messages.step_cdr(sd)

    def refuse(topic, raw):
        raise AssertionError(f"{topic}: deserialized")
    monkeypatch.setattr(cdr_wire, "_deserialize", refuse)
    for topic, raw in wire.items():
        messages.decode_cdr(topic, raw)
    with pytest.raises(AssertionError, match="deserialized"):   # a pinned size it lacks
        messages.decode_cdr(messages.TASK_ERRORS, wire[messages.TASK_ERRORS], shape=(4, None))


@pytest.mark.parametrize("cut", [0, 3, 11, 40, 500])
def test_decode_cdr_names_truncated_and_foreign_bytes(cut):
    raw = messages.step_cdr(make_step())[messages.JOINT_STATES][:cut]
    with pytest.raises(messages.MessageError, match="/dhm/joint_states: not a valid CDR sensor_msgs/msg/JointState"):
        messages.decode_cdr(messages.JOINT_STATES, raw)
    clock = messages.cdr_clock(1.0)
    with pytest.raises(messages.MessageError, match="/dhm/max_torque: not a valid CDR"):
        messages.decode_cdr(messages.MAX_TORQUE, clock)


def test_step_of_grid():
    assert messages.step_of(123 * 0.01, 0.01) == 123
    assert messages.step_of(messages.time_to_ns(123 * 0.01) * 1e-9, 0.01) == 123
    with pytest.raises(messages.MessageError, match="not on the dt = 0.01 s grid"):
        messages.step_of(0.015, 0.01)


def test_serialize_trims_rmw_size_estimate():
    """rmw_fastrtps' serialize_message pads to its size estimate (junk bytes after the
    payload, e.g. +8 for an effort-only JointState); rosbags readers reject that."""
    msg = messages.encode_joint_state(0.07, effort=np.ones(NJ))
    raw = messages.serialize(msg)
    assert len(raw) <= len(serialize_message(msg))
    assert TS.deserialize_cdr(raw, messages.JOINT_STATE_TYPE).effort.tolist() == [1.0] * NJ
    # same length as rosbags' own serialization (alignment padding bytes are arbitrary)
    js = messages.JOINT_STATE_TYPE
    assert len(raw) == len(TS.serialize_cdr(TS.deserialize_cdr(raw, js), js))


def test_stamp_of_cdr_matches_all_types():
    sd = make_step(k=12345)
    want = messages.time_to_ns(sd.time)
    for topic, msg in messages.step_messages(sd).items():
        assert messages.stamp_ns_of_cdr(messages.TOPICS[topic].msgtype, serialize_message(msg)) == want, topic


def test_format_names_rows_and_columns():
    sd = make_step()
    text = format_message(messages.FATIGUE_STATE, messages.step_messages(sd)[messages.FATIGUE_STATE])
    assert "positive/MA" in text and "negative/MF" in text and "wrist_dev_l" in text
    text = format_message(messages.TASK_ERRORS, messages.step_messages(sd)[messages.TASK_ERRORS],
                          {"task": ["hand_r", "hand_l"]})
    assert "hand_l" in text
    assert "knee_angle_r" in format_message(messages.JOINT_STATES, messages.step_messages(sd)[messages.JOINT_STATES])


def test_stamp_of_cdr_matches_deserialization_for_odd_layouts():
    """The hand-walked CDR (label padding, 8-byte alignment of the doubles) on layouts with
    label lengths 1..8 and 0..3 dims, against rclpy's own deserialization."""
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension
    for ndim in range(4):
        for n in range(1, 9):
            msg = Float64MultiArray()
            msg.layout.dim = [MultiArrayDimension(label="x" * (n + i), size=1, stride=1) for i in range(ndim)]
            msg.layout.data_offset = 2
            msg.data = [0.125 * n + ndim, 3.0, 4.0]
            raw = messages.serialize(msg)
            want = deserialize_message(raw, Float64MultiArray).data[0]
            assert messages.stamp_ns_of_cdr(messages.ARRAY_TYPE, raw) == messages.time_to_ns(want)
    empty = messages.serialize(Float64MultiArray())
    with pytest.raises(messages.MessageError, match="no sim time"):
        messages.stamp_ns_of_cdr(messages.ARRAY_TYPE, empty)


def test_cdr_template_refuses_arrays_of_another_size():
    tpl = cdr_wire.array_template(messages.MAX_TORQUE, (NJ, 2))
    with pytest.raises(messages.MessageError, match="values for a sequence of 74"):
        tpl.fill(0, 0, np.zeros(73))
    with pytest.raises(messages.MessageError, match="1 arrays for 0 sequences"):
        cdr_wire.clock_template().fill(0, 0, np.zeros(1))


def test_big_endian_bytes_are_read_in_place_with_the_same_values(monkeypatch):
    """Both byte orders alike: rosbags' big-endian serialization of every contract message
    matches the big-endian template and decodes in place to the little-endian values."""
    sd = make_step(k=77, nb=2, nt=3)
    wire_le = messages.step_cdr(sd)
    big = {t: bytes(TS.serialize_cdr(TS.deserialize_cdr(raw, messages.TOPICS[t].msgtype), messages.TOPICS[t].msgtype,
                                     little_endian=False)) for t, raw in wire_le.items()}
    want = {t: _wire_values(messages.decode_cdr(t, raw)) for t, raw in wire_le.items()}

    def refuse(topic, raw):
        raise AssertionError(f"{topic}: deserialized")
    monkeypatch.setattr(cdr_wire, "_deserialize", refuse)
    for topic, raw in big.items():
        assert _wire_values(messages.decode_cdr(topic, raw)) == want[topic], topic
        assert messages.stamp_ns_of_cdr(messages.TOPICS[topic].msgtype, raw) == messages.time_to_ns(sd.time), topic


def test_big_endian_template_equals_rosbags_serialization():
    payload = np.arange(NJ * 2, dtype=float).reshape(NJ, 2)
    tpl = cdr_wire.array_template(messages.MAX_TORQUE, (NJ, 2), cdr_wire.BIG)
    raw = tpl.fill(0, 0, np.r_[0.5, 50, payload.ravel()])
    msg = TS.deserialize_cdr(messages.cdr_array(messages.MAX_TORQUE, 0.5, 50, payload), messages.ARRAY_TYPE)
    assert raw == bytes(TS.serialize_cdr(msg, messages.ARRAY_TYPE, little_endian=False))


def test_contract_registry_owns_required_and_optional_topics():
    """One registry: TOPICS (published every run, publish order) and the optional topics;
    the bag loader's topic list is derived from it, and an optional topic decodes like any."""
    from fatigue_dhm_ros.core.bagio import rundata
    assert messages.TASK_STATE in messages.SPECS and messages.TASK_STATE in messages.OPTIONAL_TOPICS
    assert messages.TASK_STATE not in messages.TOPICS
    assert list(messages.step_cdr(make_step())) == list(messages.TOPICS)
    assert list(rundata.TOPIC_FIELDS) == [t for t in messages.TOPICS if t != messages.CLOCK]
    assert {f for f in rundata.TOPIC_FIELDS.values() if f} == set(messages.STEP_FIELDS.values())
    raw = messages.cdr_array(messages.TASK_STATE, 0.25, 25, [2.0, 1.0, 0.125])
    st = messages.decode_cdr(messages.TASK_STATE, raw)
    assert (st.time, st.step, st.array.tolist()) == (0.25, 25, [2.0, 1.0, 0.125])
    rosbags_msg = TS.deserialize_cdr(raw, messages.ARRAY_TYPE)
    assert messages.decode_array(messages.TASK_STATE, rosbags_msg).array.tolist() == [2.0, 1.0, 0.125]
    with pytest.raises(messages.MessageError, match="axis 'field' has size 2, expected 3"):
        messages.cdr_array(messages.TASK_STATE, 0.0, 0, [1.0, 2.0])


def test_message_error_is_a_project_error_and_a_value_error():
    from fatigue_dhm_ros.errors import FatigueDHMError
    assert issubclass(messages.MessageError, FatigueDHMError) and issubclass(messages.MessageError, ValueError)
    assert messages.MessageError.exit_code == 2
