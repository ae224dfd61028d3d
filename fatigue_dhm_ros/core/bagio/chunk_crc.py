"""Damage inside a finalised mcap: every chunk's CRC and every message index, checked at open.

A finalised mcap's summary lists its chunks (ChunkIndex: file offset and length, time range,
the channels of its message indexes). :func:`check_mcap` reads each chunk record whole,
decompresses it and compares the CRC-32 of its data with the one the chunk carries (the MCAP
spec's ``uncompressed_crc``; 0 = not computed, then the chunk cannot be checked), then parses its
message index records. A chunk whose record, data or indexes do not check out is a
:class:`DamagedChunk`: its byte range, time range and topics, so the error names what is lost.
Reading uses the ``mcap`` library's record parsers and decompressors (the same as
``bag recover``); the check is a separate pass so that the bag's reading path stays as it is.

Not covered: the summary itself (rosbags' reader parses it at open and fails on a damaged one)
and the records outside chunks (schemas and channels are inside the chunks of this project's
bags). Cost: one read and decompression of the file, about what reading every message costs.
"""

from __future__ import annotations

import io
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

CHUNK_OPCODE = 0x06
MESSAGE_INDEX_OPCODE = 0x07


@dataclass(frozen=True)
class DamagedChunk:
    """One chunk that failed the check: bytes [start, end) of the file, messages [t0, t1] ns."""

    start: int
    end: int
    t0_ns: int
    t1_ns: int
    topics: tuple[str, ...]
    why: str

    def describe(self) -> str:
        return (f"bytes {self.start}-{self.end} (messages {self.t0_ns / 1e9:.3f}-{self.t1_ns / 1e9:.3f} s "
                f"bag time on {', '.join(self.topics) or 'no topic'}): {self.why}")


@dataclass
class CrcCheck:
    """The result of :func:`check_mcap` for one file."""

    file: Path
    chunks: int = 0                  # chunks in the summary
    unchecked: int = 0               # of them without a stored CRC (data not checkable)
    damaged: list[DamagedChunk] = field(default_factory=list)

    def text(self) -> str:
        """One line: what was checked and what is damaged."""
        if self.damaged:
            spans = "; ".join(d.describe() for d in self.damaged)
            return (f"{self.file.name}: {len(self.damaged)} of {self.chunks} chunks damaged: {spans}")
        if self.chunks and self.unchecked == self.chunks:
            return (f"{self.file.name}: {self.chunks} chunks without a stored CRC (the writer computed none): "
                    f"not checkable")
        return f"{self.file.name}: {self.chunks - self.unchecked} chunk CRCs intact" + (
            f", {self.unchecked} chunks without a CRC" if self.unchecked else "")


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == "zstd":
        import zstandard
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame
        return lz4.frame.decompress(data)
    if compression == "":
        return data
    raise ValueError(f"unknown chunk compression {compression!r}")


def read_checked_chunk(f, ci):
    """(Chunk, None) for the chunk of ChunkIndex ``ci`` of the open file ``f`` when it checks out
    (its ``uncompressed_crc`` 0: not checkable), else (None, why it is damaged). The record is read
    whole, ``ci.chunk_length`` bytes, so an overwritten length field cannot make it read more."""
    from mcap.data_stream import ReadDataStream
    from mcap.exceptions import McapError
    from mcap.records import Chunk, MessageIndex

    f.seek(ci.chunk_start_offset)
    raw = f.read(ci.chunk_length)
    if len(raw) != ci.chunk_length:
        return None, f"the file ends inside the chunk ({len(raw)} of {ci.chunk_length} bytes)"
    opcode, length = struct.unpack_from("<BQ", raw)
    if opcode != CHUNK_OPCODE or length != ci.chunk_length - 9:
        return None, f"the chunk record's header is overwritten (opcode 0x{opcode:02x}, length {length})"
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(raw[9:])))
    except (McapError, EOFError, struct.error, ValueError, UnicodeDecodeError) as exc:
        return None, f"the chunk record does not parse ({type(exc).__name__}: {exc})"
    if chunk.compression != ci.compression or len(chunk.data) != ci.compressed_size:
        return None, "the chunk record's fields disagree with the summary's chunk index"
    try:
        data = _decompress(chunk.compression, chunk.data, chunk.uncompressed_size)
    except Exception as exc:  # noqa: BLE001 - any decompressor's error on damaged data is damage
        return None, f"its {chunk.compression} data does not decompress ({type(exc).__name__}: {exc})"
    if len(data) != chunk.uncompressed_size:
        return None, f"it decompresses to {len(data)} bytes, not {chunk.uncompressed_size}"
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        return None, f"CRC mismatch (stored 0x{chunk.uncompressed_crc:08x}, computed 0x{zlib.crc32(data):08x})"
    for channel_id, offset in ci.message_index_offsets.items():
        f.seek(offset)
        head = f.read(9)
        opcode, length = struct.unpack("<BQ", head) if len(head) == 9 else (None, 0)
        body = f.read(length) if opcode == MESSAGE_INDEX_OPCODE and length <= ci.message_index_length else b""
        try:
            index = MessageIndex.read(ReadDataStream(io.BytesIO(body))) if len(body) == length and body else None
        except (McapError, EOFError, struct.error, ValueError):
            index = None
        if index is None or index.channel_id != channel_id or any(o >= len(data) for _, o in index.records):
            return None, f"the message index of channel {channel_id} is overwritten"
    return chunk, None


def check_mcap(path: str | Path) -> CrcCheck:
    """Check every chunk of the finalised mcap at ``path`` (an unfinalised one has no chunk
    index: nothing is checked, ``bag recover`` reads such a file record by record)."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    path = Path(path)
    out = CrcCheck(path)
    with open(path, "rb") as f:
        try:
            summary = make_reader(f).get_summary()
        except (McapError, EOFError, struct.error, ValueError):
            return out
        if summary is None:
            return out
        topics = {cid: ch.topic for cid, ch in summary.channels.items()}
        indexes = sorted(summary.chunk_indexes, key=lambda ci: ci.chunk_start_offset)
        out.chunks = len(indexes)
        for ci in indexes:
            chunk, problem = read_checked_chunk(f, ci)
            if problem is not None:
                out.damaged.append(damaged_chunk(ci, topics, problem))
            elif not chunk.uncompressed_crc:
                out.unchecked += 1
    return out


def damaged_chunk(ci, topics: dict, why: str) -> DamagedChunk:
    """The DamagedChunk of ChunkIndex ``ci`` (its record and message indexes); ``topics``: {channel id: topic}."""
    end = ci.chunk_start_offset + ci.chunk_length + ci.message_index_length
    return DamagedChunk(ci.chunk_start_offset, end, ci.message_start_time, ci.message_end_time,
                        tuple(sorted({topics.get(c, f"channel {c}") for c in ci.message_index_offsets})), why)


def mcap_files(target: Path) -> list[Path]:
    """The mcap storage files of an opened bag: the file itself, or those in the directory."""
    if target.is_file():
        return [target] if target.suffix == ".mcap" else []
    return sorted(target.glob("*.mcap"))
