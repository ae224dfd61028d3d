"""Several serialized contract messages of one step in one std_msgs/UInt8MultiArray.

A DDS delivery costs the publisher and each reader about 0.1-0.2 ms of CPU on 2 cores, whatever
its size below a few kB, so physics sends the state of a step (joint_states, base_state,
contact_wrenches, external_wrench) to the stages that read all of it in one message beside the
contract topics (nodes/base.py ``STATE_BUNDLE``). Layout: one ``layout.dim`` per part, ``label`` =
its contract topic, ``size`` = ``stride`` = its byte length; ``data`` = the parts' CDR bytes,
encapsulation header included, one after the other. A reader takes the parts back as the bytes
the contract topics carry and decodes each as it would the topic's own message
(``wire.decode_cdr``: validated), so a bundle adds no path around the checks.
"""

from __future__ import annotations

import struct

from .validation import MessageError

BUNDLE_TYPE = "std_msgs/msg/UInt8MultiArray"
_LE = b"\x00\x01\x00\x00"


def _u32(value: int) -> bytes:
    return struct.pack("<I", value)


def pack_bundle(parts: dict[str, bytes]) -> bytes:
    """CDR (little endian) of the UInt8MultiArray holding ``parts`` {topic: CDR bytes}, in order
    (byte-equal to rosbags' serializer of that message: test/test_bundle.py)."""
    body = bytearray(_u32(len(parts)))
    for topic, raw in parts.items():
        label = topic.encode() + b"\0"
        body += _u32(len(label)) + label + bytes(-len(label) % 4) + _u32(len(raw)) + _u32(len(raw))
    data = b"".join(parts.values())
    body += _u32(0) + _u32(len(data))
    return _LE + bytes(body) + data


def unpack_bundle(raw: bytes, topic: str = "bundle") -> dict[str, bytes]:
    """{topic: CDR bytes} of a bundle; MessageError naming ``topic`` for bytes that are not one
    (plain little-endian CDR, labels, sizes summing to the data's length)."""
    raw = bytes(raw)
    try:
        if raw[:2] != _LE[:2]:
            raise MessageError(f"{topic}: not little-endian plain CDR")
        (ndim,) = struct.unpack_from("<I", raw, 4)
        pos, spans = 8, []
        for _ in range(ndim):
            (n,) = struct.unpack_from("<I", raw, pos)
            label = raw[pos + 4: pos + 4 + n]
            if n == 0 or len(label) != n or label[-1] != 0:
                raise MessageError(f"{topic}: a part's label is not a string")
            pos = 4 + ((pos - 4 + 4 + n + 3) & ~3)
            size, _stride = struct.unpack_from("<II", raw, pos)
            spans.append((label[:-1].decode(), size))
            pos += 8
        _offset, count = struct.unpack_from("<II", raw, pos)
    except (struct.error, UnicodeDecodeError, IndexError) as exc:
        raise MessageError(f"{topic}: not a bundle of serialized messages ({exc})") from None
    pos += 8
    if count != len(raw) - pos or count != sum(size for _, size in spans):
        raise MessageError(f"{topic}: {len(raw) - pos} data bytes for parts of {sum(s for _, s in spans)}")
    out = {}
    for name, size in spans:
        out[name] = raw[pos: pos + size]
        pos += size
    return out
