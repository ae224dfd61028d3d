"""messages.bundle: the bytes of rosbags' serializer, the parts back exactly, bad bundles named."""
import pytest
from test_messages import make_step

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.messages.bundle import BUNDLE_TYPE, pack_bundle, unpack_bundle
from fatigue_dhm_ros.messages.types import typestore


def state_parts():
    cdr = messages.step_cdr(make_step(k=3, nb=2))
    return {t: cdr[t] for t in (messages.JOINT_STATES, messages.BASE_STATE, messages.CONTACT_WRENCHES,
                                messages.EXTERNAL_WRENCH)}


def test_bundle_is_a_uint8_multiarray_as_rosbags_writes_it():
    parts = state_parts()
    raw = pack_bundle(parts)
    ts = typestore()
    msg = ts.deserialize_cdr(raw, BUNDLE_TYPE)
    assert [d.label for d in msg.layout.dim] == list(parts)
    assert bytes(msg.data) == b"".join(parts.values())
    assert ts.serialize_cdr(msg, BUNDLE_TYPE) == raw
    assert unpack_bundle(raw) == parts


@pytest.mark.parametrize("cut, error", [(5, "not a bundle"), (-3, "data bytes")])
def test_truncated_bundles_are_refused(cut, error):
    raw = pack_bundle(state_parts())
    with pytest.raises(messages.MessageError, match=error):
        unpack_bundle(raw[:cut], "/dhm/bundle/state")
