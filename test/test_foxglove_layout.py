"""foxglove/fatigue_dhm_layout.json: a well-formed layout whose plots read the named values of
the contract messages (indices checked on real message bytes) and whose 3D panel shows the
viewer topics."""
import json
import re
from pathlib import Path

import numpy as np

from fatigue_dhm_ros import messages as msgs
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.messages.types import typestore

LAYOUT = Path(__file__).resolve().parents[1] / "foxglove" / "fatigue_dhm_layout.json"


def panels(node):
    if isinstance(node, str):
        return [node]
    return panels(node["first"]) + panels(node["second"])


def test_layout_is_complete_and_names_known_topics():
    layout = json.loads(LAYOUT.read_text())
    shown = panels(layout["layout"])
    assert set(shown) == set(layout["configById"]) and any(p.startswith("3D!") for p in shown)
    three_d = next(v for k, v in layout["configById"].items() if k.startswith("3D!"))
    known = set(msgs.TOPICS) | set(msgs.VIEWER_TOPICS) | {"/dhm/external_wrench/grip_r"}
    assert set(three_d["topics"]) <= known
    assert any(layer.get("topic") == msgs.ROBOT_DESCRIPTION for layer in three_d["layers"].values())
    for key, cfg in layout["configById"].items():
        for p in cfg.get("paths", []):
            assert p["value"].split(".")[0] in msgs.TOPICS, p


def test_plot_indices_read_the_labelled_values():
    """Each plot label names (value, coordinate, direction); the path's index must read it
    from the message bytes the graph publishes."""
    layout = json.loads(LAYOUT.read_text())
    rng = np.random.default_rng(0)
    fatigue = rng.uniform(size=(36, 2, 3))
    bounds = rng.uniform(size=(36, 2))
    tau = rng.normal(size=36)
    ts = typestore()
    decoded = {
        msgs.FATIGUE_STATE: ts.deserialize_cdr(msgs.cdr_array(msgs.FATIGUE_STATE, 1.0, 100, fatigue),
                                               msgs.ARRAY_TYPE).data,
        msgs.FATIGUED_MAX_TORQUE: ts.deserialize_cdr(msgs.cdr_array(msgs.FATIGUED_MAX_TORQUE, 1.0, 100, bounds),
                                                     msgs.ARRAY_TYPE).data,
    }
    checked = 0
    for cfg in layout["configById"].values():
        for p in cfg.get("paths", []):
            topic, field, index = re.fullmatch(r"(/[\w/]+)\.(\w+)\[(\d+)\]", p["value"]).groups()
            what, coordinate, *direction = p["label"].split()    # e.g. "MF arm_add_r positive"
            j = names.COORDINATES.index(coordinate)
            d = names.DIRECTIONS.index(direction[0]) if direction else None
            if topic == msgs.FATIGUE_STATE:
                assert decoded[topic][int(index)] == fatigue[j, d, names.COMPARTMENTS.index(what)]
            elif topic == msgs.FATIGUED_MAX_TORQUE:
                assert what == "bound" and decoded[topic][int(index)] == bounds[j, d]
            else:
                assert field == "effort" and tau[int(index)] == tau[j]
            checked += 1
    assert checked >= 8
