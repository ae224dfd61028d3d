"""rundata.load_run: synthetic bags with known signals, and every kind of bad bag."""
import numpy as np
import pytest

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import BagWriter
from fatigue_dhm_ros.core.bagio.rundata import RunDataError, load_run, parse_metadata
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.provenance import run_metadata
from fatigue_dhm_ros.core.runtime.stepdata import StepData

NJ = len(names.COORDINATES)
HUMAN = {"human.stature": 1.75, "human.mass": 75.0, "human.sex": "male"}


def synthetic_step(k, dt=0.01, nb=1, nt=2):
    """StepData whose every field is a simple function of the step (identifiable per row)."""
    t = k * dt
    fat = np.zeros((NJ, 2, 3))
    fat[..., 1] = 1.0                       # all at rest
    base = np.zeros(13)
    base[:3] = (0.01 * k, 0.0, 0.95)
    base[6] = 1.0                           # identity quaternion
    return StepData(
        step=k, time=t, q=np.full(NJ, 0.001 * k), qd=np.full(NJ, 0.1), effort=np.arange(NJ) + k,
        base=base, tau_des=np.full(NJ, -float(k)), max_torque=np.full((NJ, 2), 100.0),
        fatigue_state=fat, fatigued_max_torque=np.full((NJ, 2), 100.0), tau_cmd=np.full(NJ, float(k)),
        contact_wrenches=np.full((2, 6), float(k)), external_wrench=np.full((nb, 6), 2.0 * k),
        task_errors=np.full((nt, 3), 0.5 * k))


def write_bag(path, steps, metadata=None, storage="mcap", topics=None, extra=None, params=HUMAN,
              task=("hand_r", "hand_l"), body=("hand_r",)):
    """Write StepData rows as contract messages with the project's BagWriter + encoders and
    the metadata ``provenance.run_metadata`` makes (as ``simulate`` does); ``metadata`` overrides entries.

    ``topics``: only these topics (default all); ``extra``: [(StepData, topics)] written for
    additional, partial steps.
    """
    meta = run_metadata(params or {}, task=task, body=body)
    if params is None:          # a bag without stored parameters
        del meta["params"]
    meta.update(metadata or {})
    with BagWriter(path, storage, meta) as w:
        for sd in steps:
            if topics is None:
                messages.record_step(w, sd)
                continue
            for topic, msg in messages.step_messages(sd).items():
                if topic in topics:
                    w.write(topic, messages.TOPICS[topic].msgtype, messages.time_to_ns(sd.time),
                            messages.serialize(msg))
        for sd, only in (extra or []):
            for topic, msg in messages.step_messages(sd).items():
                if topic in only:
                    w.write(topic, messages.TOPICS[topic].msgtype, messages.time_to_ns(sd.time),
                            messages.serialize(msg))
    return path


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_load_run_round_trip(tmp_path, storage):
    steps = [synthetic_step(k) for k in range(20)]
    run = load_run(write_bag(tmp_path / "run", steps, storage=storage))
    assert len(run) == 20
    np.testing.assert_array_equal(run.steps, np.arange(20))
    np.testing.assert_allclose(run.times, np.arange(20) * 0.01, atol=1e-12)
    assert run.dt == pytest.approx(0.01)
    assert run.coordinates == names.COORDINATES
    shapes = {"q": (20, NJ), "qd": (20, NJ), "effort": (20, NJ), "base": (20, 13), "tau_des": (20, NJ),
              "max_torque": (20, NJ, 2), "fatigue_state": (20, NJ, 2, 3), "fatigued_max_torque": (20, NJ, 2),
              "tau_cmd": (20, NJ), "contact_wrenches": (20, 2, 6), "external_wrench": (20, 1, 6),
              "task_errors": (20, 2, 3)}
    for key, shape in shapes.items():
        assert getattr(run, key).shape == shape, key
    for k in (0, 7, 19):
        sd = steps[k]
        for key in shapes:
            np.testing.assert_array_equal(getattr(run, key)[k], getattr(sd, key), err_msg=f"{key} step {k}")
    np.testing.assert_array_equal(run.capacity, np.ones((20, NJ, 2)))
    assert HUMAN.items() <= run.params.items()   # with every default resolved (core/runtime/provenance.py)
    assert run.tasks == ("hand_r", "hand_l") and run.bodies == ("hand_r",) and run.contacts == names.CONTACTS
    assert "ros__parameters" in run.metadata["fatigue_dhm.params"]   # raw custom data kept
    assert run.incomplete_steps == ()
    assert run.index("arm_add_r") == names.COORDINATES.index("arm_add_r")
    with pytest.raises(RunDataError, match="no coordinate 'shoulder'"):
        run.index("shoulder")


def test_partial_last_step_is_left_out(tmp_path):
    steps = [synthetic_step(k) for k in range(10)]
    partial = synthetic_step(10)
    bag = write_bag(tmp_path / "cut", steps,
                    extra=[(partial, {messages.JOINT_STATES, messages.BASE_STATE, messages.MAX_TORQUE})])
    run = load_run(bag)
    assert len(run) == 10 and run.steps[-1] == 9
    assert run.incomplete_steps == (10,)
    # a last state recorded without any array topic is counted as incomplete too
    bag = write_bag(tmp_path / "cut2", steps, extra=[(partial, {messages.JOINT_STATES, messages.TORQUE_COMMAND})])
    assert load_run(bag).incomplete_steps == (10,)


def test_missing_directory_names_it(tmp_path):
    with pytest.raises(RunDataError, match=r"nowhere.*does not exist"):
        load_run(tmp_path / "nowhere")


def test_directory_without_metadata(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunDataError, match=r"empty.*metadata.yaml"):
        load_run(tmp_path / "empty")


def test_truncated_mcap_names_the_file(tmp_path):
    bag = write_bag(tmp_path / "trunc", [synthetic_step(k) for k in range(30)])
    mcap = next(bag.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    with pytest.raises(RunDataError, match="trunc"):
        load_run(bag)


def test_foreign_bag_lists_missing_topics(tmp_path):
    from fatigue_dhm_ros.messages.types import typestore
    ts = typestore()
    String = ts.types["std_msgs/msg/String"]
    raw = ts.serialize_cdr(String(data="hello"), "std_msgs/msg/String")
    with BagWriter(tmp_path / "chatter") as w:
        w.write("/chatter", "std_msgs/msg/String", 1, raw)
    with pytest.raises(RunDataError) as exc:
        load_run(tmp_path / "chatter")
    text = str(exc.value)
    assert "chatter" in text and "/dhm/joint_states" in text and "/dhm/fatigue_state" in text
    assert "/chatter" in text  # says what the bag does have


def test_bag_missing_one_topic(tmp_path):
    topics = set(messages.TOPICS) - {messages.TASK_ERRORS}
    bag = write_bag(tmp_path / "notasks", [synthetic_step(k) for k in range(3)], topics=topics)
    with pytest.raises(RunDataError, match=r"notasks.*lacks contract topics: /dhm/task_errors"):
        load_run(bag)


def test_bad_layout_message_names_topic(tmp_path):
    sd = synthetic_step(1)
    sd.fatigue_state[3, 0] = (0.5, 0.4, 0.3)  # sums to 1.2
    bag = write_bag(tmp_path / "badfat", [synthetic_step(0), sd])
    with pytest.raises(RunDataError, match=r"badfat.*fatigue_state.*sum"):
        load_run(bag)


def test_metadata_orders_must_match_arrays(tmp_path):
    bag = write_bag(tmp_path / "mismatch", [synthetic_step(0)], task=["only_one"])
    with pytest.raises(RunDataError, match=r"mismatch.*1 task names.*arrays have 2"):
        load_run(bag)
    bag = write_bag(tmp_path / "joints", [synthetic_step(0)], metadata={"joint": list(names.COORDINATES[::-1])})
    with pytest.raises(RunDataError, match=r"joints.*joint order"):
        load_run(bag)


def test_bag_without_params_loads_with_empty_params(tmp_path):
    run = load_run(write_bag(tmp_path / "noparams", [synthetic_step(0)], params=None))
    assert run.params == {}


def test_parse_metadata_forms():
    m = parse_metadata({"params": {"human": {"mass": 70}}, "task": ["a", "b"], "body": ["x"]})
    assert m["params"] == {"human.mass": 70}
    assert m["task"] == ("a", "b") and m["body"] == ("x",) and m["contact"] is None
    m = parse_metadata(run_metadata({"human.sex": "female", "sim.dt": 0.01}))
    assert {"human.sex": "female", "sim.dt": 0.01}.items() <= m["params"].items() and m["joint"] == names.COORDINATES
    with pytest.raises(RunDataError, match="task"):
        parse_metadata({"task": "hand_r"})
    with pytest.raises(RunDataError, match="params"):
        parse_metadata({"params": "[unclosed"})
