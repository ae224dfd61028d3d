"""rosbag2 bags (mcap by default, sqlite3 selectable) written and read with ``rosbags``.

No rclpy here: :class:`BagWriter` takes CDR bytes (``messages.step_cdr`` makes them
from a step's arrays, as the nodes publish them; ``messages.serialize`` from rclpy
messages; the recorder passes what it received). Every connection is registered with the loop's offered QoS
(reliable, keep_last, volatile) so ``ros2 bag play`` republishes with it. Run metadata
goes into the bag's ``custom_data`` (metadata.yaml *and* the mcap ``rosbag2`` record):
string values as is, anything else as JSON.

A writer always finalises: leaving its ``with`` block by an exception, KeyboardInterrupt
or SystemExit closes the bag (index + metadata.yaml) instead of aborting it, and an
interpreter exit closes a writer still open (each open writer registers its own ``close``
with :mod:`atexit` and withdraws it when closed). Signals are the application's: a command
that turns SIGTERM into SystemExit (tools/stop_signals.py ``sigterm_as_exit``) passes the
writer a ``guard`` (:class:`WriteGuard`), entered and left around every ``write`` and
``close``, so a signal that arrives in the middle of one takes effect when it returns: a
write is never cut in half (rosbags stores the message and *then* counts it, so an exception
in between left a bag whose metadata.yaml disagreed with its storage by one message).

A writer killed outright (SIGKILL, power loss) cannot finalise: mcap bags are written in
small chunks (``chunk_bytes``, 64 KiB by default: rosbags' own 1 MiB would hold some 130
steps in memory) flushed to the file as each fills, and the custom metadata is kept in
:data:`PARTIAL_METADATA` beside the storage file until the bag is closed, so
``fatigue-dhm bag recover`` (core/bagio/recover.py) rebuilds such a bag from what is on disk.
rosbags' sqlite3 writer commits its one transaction only on close (a killed recording held
no message), so for sqlite3 the writer commits it every ``commit_seconds`` of wall time
(:data:`SQLITE3_COMMIT_SECONDS`, 0.5 s; ``inf``: only at close, as rosbags), checked at each
write: a kill loses the messages of the last interval at most, and ``bag recover`` rebuilds the
bag from the committed ones. A commit costs its fsyncs (rosbags keeps SQLite's rollback journal
and synchronous=FULL, so a commit also survives a power loss): some 3-16 ms here whatever its
size, hence an interval of wall time (2 commits/s at any message rate) rather than of bytes.
``compression="zstd"`` or ``"lz4"`` compresses the mcap chunks. zstd is rosbags' storage
compression; its writer offers no lz4, so for lz4 its chunk compressor is swapped for
lz4.frame (the MCAP spec's "lz4": what rosbags' and mcap's readers and rosbag2 decompress).
"""

from __future__ import annotations

import atexit
import contextlib
import json
import math
import struct
import threading
import time
import zlib
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, Protocol

from rosbags.interfaces import Qos
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer, WriterError

from ...errors import FatigueDHMError
from ...messages.types import loop_qos, typestore
from ..config.namespace import NAMESPACE, contract_name
from ..config.params import flatten
from .chunk_crc import check_mcap, mcap_files
from .formats import COMPRESSIONS, STORAGE_NAMES  # noqa: F401 (COMPRESSIONS: re-exported)

STORAGES = dict(zip(STORAGE_NAMES, (StoragePlugin.MCAP, StoragePlugin.SQLITE3)))
"""Storage name (core/bagio/formats.py) -> rosbags' writer plugin."""
CHUNK_BYTES = 64 * 1024
PARTIAL_METADATA = "custom_data.partial.yaml"
"""File in the bag directory holding the custom metadata while the bag is open (removed at close)."""
SQLITE3_COMMIT_SECONDS = 0.5
"""Wall-time interval of the sqlite3 commits (:class:`BagWriter`): what a killed recording can lose."""
SQLITE3_RECOVERABLE = (
    f"a killed sqlite3 recording of BagWriter keeps the messages committed up to "
    f"{SQLITE3_COMMIT_SECONDS:g} s before the kill, which `fatigue-dhm bag recover` rebuilds into a bag")
"""What ``bag recover`` does with a killed sqlite3 recording (open_bag's and bagrecover's hints)."""
META_PREFIX = "fatigue_dhm."
"""Prefix of this project's custom_data keys (``fatigue_dhm.params``, ``fatigue_dhm.joint`` ...)."""


class BagError(FatigueDHMError, RuntimeError):
    """A bag cannot be written or read; the message names the file and what is wrong."""


def _encode_meta(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value, sort_keys=True)


def params_from_metadata(meta: Mapping[str, Any]) -> dict[str, Any]:
    """Flat parameters back from :func:`run_metadata`'s ``params`` entry."""
    import yaml


    text = meta.get("params")
    if not isinstance(text, str):
        raise BagError("bag has no 'fatigue_dhm.params' custom metadata")
    doc = yaml.safe_load(text) or {}
    out: dict[str, Any] = {}
    for body in doc.values():
        out.update(flatten(body.get("ros__parameters", {})))
    return out


class WriteGuard(Protocol):
    """What a writer enters before and leaves after each ``write``/``close`` (a signal deferral:
    tools/stop_signals.py ``SignalDeferral``); ``leave`` may raise what arrived meanwhile."""

    def enter(self) -> None: ...

    def leave(self) -> None: ...


class Unguarded:
    """The default :class:`WriteGuard`: nothing deferred."""

    def enter(self) -> None:
        pass

    def leave(self) -> None:
        pass


class BagWriter:
    """Write a rosbag2 bag: ``with BagWriter(path, "mcap", meta) as w: w.write(topic, type, t_ns, raw)``.

    ``metadata`` keys without a dot get :data:`META_PREFIX`. Connections are added on
    the first write of a topic (or ahead with :meth:`add_topic`). ``write`` is
    thread-safe; ``close`` is idempotent.
    """

    def __init__(self, path: str | Path, storage: str = "mcap", metadata: Mapping[str, Any] | None = None,
                 qos_depth: int = 1000, compression: str = "none", chunk_bytes: int = CHUNK_BYTES,
                 commit_seconds: float = SQLITE3_COMMIT_SECONDS, guard: WriteGuard | None = None):
        if storage not in STORAGES:
            raise BagError(f"bag {path}: unknown storage '{storage}' (choose from {sorted(STORAGES)})")
        if compression not in COMPRESSIONS:
            raise BagError(f"bag {path}: unknown compression '{compression}' (choose from {list(COMPRESSIONS)})")
        if compression != "none" and storage != "mcap":
            raise BagError(f"bag {path}: compression '{compression}' needs the mcap storage")
        self.path = Path(path)
        self.storage = storage
        self.compression = compression
        self.chunk_bytes = int(chunk_bytes)
        self.commit_seconds = float(commit_seconds)
        self.commits = 0                 # sqlite3: transactions committed before close
        self._conn = None                # sqlite3: the storage's connection (committed periodically)
        self._last_commit = float("-inf")   # the first write commits: schema, topics, first message
        self.metadata = {self._key(k): v for k, v in (metadata or {}).items()}
        self.qos = loop_qos(qos_depth)
        self.counts: dict[str, int] = {}
        self._writer: Writer | None = None
        self._conns: dict[str, Any] = {}
        self._lock = threading.Lock()
        self._closed = False
        self._guard = guard if guard is not None else Unguarded()

    @staticmethod
    def _key(k: str) -> str:
        return k if "." in k else META_PREFIX + k

    def open(self) -> "BagWriter":
        if self._writer is not None:
            return self
        if self.path.exists():
            raise BagError(f"bag {self.path} exists already; not overwriting")
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[self.storage])
        if self.compression != "none":
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        try:
            self._writer.open()
        except (WriterError, OSError) as exc:
            self._writer = None
            raise BagError(f"bag {self.path}: cannot create ({exc})") from exc
        if self.compression == "lz4":
            self._use_lz4_chunks()
        if self.storage == "mcap":
            write_chunk_crcs(self._writer.storage)
        if self.storage == "sqlite3" and math.isfinite(self.commit_seconds):
            self._use_sqlite3_commits()
        atexit.register(self.close)
        self._save_partial_metadata()
        return self

    def _use_lz4_chunks(self) -> None:
        """rosbags' mcap writer (0.11) compresses chunks with zstd only: give it lz4.frame's
        compressor and the chunk records the name "lz4" (before the first chunk is closed)."""
        import lz4.frame

        storage = self._writer.storage
        if not (hasattr(storage, "compressor") and hasattr(storage, "compression")):
            raise BagError(f"bag {self.path}: this rosbags mcap writer has no chunk compressor to set to lz4")
        storage.compression, storage.compressor = "lz4", lz4.frame.compress

    def _use_sqlite3_commits(self) -> None:
        """rosbags' sqlite3 writer (0.11) keeps every message in one transaction committed in
        ``close``: take its ``sqlite3`` connection (``storage.conn``) to commit it periodically."""
        conn = getattr(self._writer.storage, "conn", None)
        if not (hasattr(conn, "commit") and hasattr(conn, "in_transaction")):
            with contextlib.suppress(Exception):
                self._writer.abort()
            self._writer = None
            raise BagError(f"bag {self.path}: this rosbags sqlite3 writer has no connection to commit "
                           f"(storage.conn); a killed recording would keep no message")
        self._conn = conn

    def _commit(self) -> None:
        """sqlite3: commit the open transaction once ``commit_seconds`` have passed since the last."""
        now = time.monotonic()
        if now - self._last_commit >= self.commit_seconds:
            if self._conn.in_transaction:
                self._conn.commit()
                self.commits += 1
            self._last_commit = now

    def set_metadata(self, key: str, value: Any) -> None:
        """Add/replace one custom_data entry (written at close, and kept on disk meanwhile)."""
        self.metadata[self._key(key)] = value
        if self._writer is not None and not self._closed:
            self._save_partial_metadata()

    def _save_partial_metadata(self) -> None:
        """The custom metadata beside the storage file, replaced atomically, for a recovery."""
        import yaml

        tmp = self.path / (PARTIAL_METADATA + ".tmp")
        tmp.write_text(yaml.safe_dump({k: _encode_meta(v) for k, v in self.metadata.items()}))
        tmp.replace(self.path / PARTIAL_METADATA)

    def _flush_chunk(self) -> None:
        """Close the pending mcap chunk once it holds ``chunk_bytes`` and push it to the file."""
        storage = getattr(self._writer, "storage", None)
        chunk = getattr(storage, "chunk", None)
        if chunk is not None and chunk.bio.tell() >= self.chunk_bytes:
            storage.close_chunk()
            storage.bio.flush()

    def add_topic(self, topic: str, msgtype: str, qos: Qos | None = None) -> None:
        """Register a topic ahead of its first message, offered with ``qos`` (default the loop's)."""
        with self._lock:
            self._add(topic, msgtype, qos)

    def _add(self, topic: str, msgtype: str, qos: Qos | None = None):
        conn = self._conns.get(topic)
        if conn is None:
            if self._writer is None:
                raise BagError(f"bag {self.path}: not open (or already closed)")
            conn = self._writer.add_connection(topic, msgtype, typestore=typestore(),
                                               offered_qos_profiles=[qos or self.qos])
            self._conns[topic] = conn
            self.counts[topic] = 0
        elif conn.msgtype != msgtype:
            raise BagError(f"bag {self.path}: topic {topic} has type {conn.msgtype}, got {msgtype}")
        return conn

    def write(self, topic: str, msgtype: str, timestamp_ns: int, raw: bytes | memoryview) -> None:
        """Append one serialized (CDR) message with bag time ``timestamp_ns`` (= sim time)."""
        self.write_many(((topic, msgtype, timestamp_ns, raw),))

    def write_many(self, records: Iterable[tuple[str, str, int, bytes | memoryview]]) -> None:
        """Append (topic, msgtype, bag time ns, CDR) records, e.g. every topic of one step, in one
        call: one lock, one guard and one chunk flush (or sqlite3 commit) check for all
        of them (rosbags' writer takes one message per call; bench/bench_bag_write.py measures it)."""
        self._guard.enter()
        try:
            with self._lock:
                if self._writer is None:
                    raise BagError(f"bag {self.path}: not open (or already closed)")
                write, conns, counts = self._writer.write, self._conns, self.counts
                for topic, msgtype, timestamp_ns, raw in records:
                    conn = conns.get(topic)
                    if conn is None or conn.msgtype != msgtype:
                        conn = self._add(topic, msgtype)
                    write(conn, int(timestamp_ns), raw)
                    counts[topic] += 1
                if self._conn is not None:
                    self._commit()
                else:
                    self._flush_chunk()
        finally:
            self._guard.leave()

    def close(self) -> None:
        """Finalise: write custom metadata, the storage index and metadata.yaml."""
        self._guard.enter()
        try:
            self._close()
        finally:
            self._guard.leave()

    def _close(self) -> None:
        with self._lock:
            if self._writer is None or self._closed:
                return
            self._closed = True
            atexit.unregister(self.close)
            for k, v in self.metadata.items():
                self._writer.set_custom_data(k, _encode_meta(v))
            try:
                self._writer.close()
            except (WriterError, OSError) as exc:
                raise BagError(f"bag {self.path}: could not finalise ({exc})") from exc
            finally:
                self._writer = self._conn = None
            (self.path / PARTIAL_METADATA).unlink(missing_ok=True)

    def __enter__(self) -> "BagWriter":
        return self.open()

    def __exit__(self, *exc) -> bool:
        self.close()  # also on exceptions, KeyboardInterrupt, SystemExit: keep what was recorded
        return False


def write_chunk_crcs(storage) -> None:
    """rosbags' mcap writer (0.11) stores 0 ("not computed", MCAP spec) as every chunk's
    ``uncompressed_crc``: wrap its ``close_chunk`` to write the CRC-32 of the chunk's data into the
    record it has just written (chunk record: opcode 1 + length 8 + start, end, size 3 x 8 bytes,
    then the CRC), so a reader can tell a damaged chunk (core/bagio/chunk_crc.py). A writer without that
    layout is left as it is (its chunks then carry no CRC, which the check reports)."""
    close_chunk = getattr(storage, "close_chunk", None)
    if close_chunk is None or not hasattr(storage, "chunk") or not hasattr(storage, "bio"):
        return

    def close_chunk_with_crc() -> None:
        crc = zlib.crc32(storage.chunk.bio.getvalue())
        start = storage.bio.tell()
        close_chunk()
        end = storage.bio.tell()
        if end > start:
            storage.bio.seek(start + 1 + 8 + 3 * 8)
            storage.bio.write(struct.pack("<I", crc))
            storage.bio.seek(end)

    storage.close_chunk = close_chunk_with_crc


# ----------------------------------------------------------------------------- reading

def decode_meta(value: str) -> Any:
    """A custom_data value as this project writes it: JSON where it parses, else the raw string."""
    try:
        return json.loads(value)
    except (TypeError, ValueError):
        return value


class BagReader:
    """A rosbag2 bag opened for reading (see :func:`open_bag`).

    ``topics``: {topic: msgtype}; ``counts``: {topic: messages}; ``metadata``: this
    project's custom_data with :data:`META_PREFIX` removed and JSON decoded; ``custom_data``:
    all of it raw.
    """

    def __init__(self, path: Path, reader, mcap_file: Path | None = None):
        self.path = path
        self._reader = reader
        self.connections = list(reader.connections)   # rosbags Connections (type, QoS, counts)
        custom = {}
        for sub in getattr(reader, "readers", []):
            md = getattr(getattr(sub, "storage", None), "metadata", None)
            custom.update(getattr(md, "custom", None) or {})
        if mcap_file is not None and not custom:
            custom = _mcap_custom_data(mcap_file)
        self.custom_data: dict[str, str] = custom
        self.metadata = {k[len(META_PREFIX):]: decode_meta(v) for k, v in custom.items()
                         if k.startswith(META_PREFIX)}
        # a run under a namespace recorded /NS/... names: read back as the contract's /dhm/...
        self.namespace = str(self.metadata.get("namespace") or f"/{NAMESPACE}")
        self.topics = {self.contract_topic(c): c.msgtype for c in reader.connections}
        self.counts: dict[str, int] = {}
        for c in reader.connections:
            self.counts[self.contract_topic(c)] = self.counts.get(self.contract_topic(c), 0) + c.msgcount
        self.start_ns = reader.start_time
        self.end_ns = reader.end_time
        self.crc_checks: list = []    # core/chunk_crc.CrcCheck per mcap file (open_bag's check_chunks)

    def contract_topic(self, connection) -> str:
        """The contract name (/dhm/...) of a connection of this bag, whatever its namespace."""
        return contract_name(connection.topic, self.namespace)

    def raw_messages(self, topics=None) -> Iterator[tuple[str, str, int, bytes]]:
        """(contract topic, msgtype, bag time ns, CDR bytes) in time order."""
        conns = [c for c in self._reader.connections if topics is None or self.contract_topic(c) in topics]
        if not conns:
            return
        try:
            for conn, t, raw in self._reader.messages(connections=conns):
                yield self.contract_topic(conn), conn.msgtype, t, raw
        except Exception as exc:  # noqa: BLE001 - the storage plugins' boundary: any error of theirs -> BagError
            raise BagError(f"bag {self.path}: unreadable after some messages, truncated? ({exc})") from exc

    def raw_by_topic(self, topics) -> dict[str, list[bytes]]:
        """{contract topic: the CDR bytes of its messages} for ``topics``, each topic's in the order
        they were written (not merged in time order across topics: what a loader that sorts
        by step needs). mcap storage is read chunk by chunk (:func:`_mcap_raw_by_topic`, 3x
        faster than the per-message iteration of :meth:`raw_messages`); any other storage, or
        an mcap without a summary (a recording not finalised), by :meth:`raw_messages`."""
        files = self._mcap_files()
        if files:
            try:
                return _mcap_raw_by_topic(files, set(topics), self.namespace)
            except _McapShortcutError:
                pass
        out: dict[str, list[bytes]] = {t: [] for t in topics}
        for topic, _msgtype, _t, raw in self.raw_messages(set(topics)):
            out[topic].append(raw)
        return out

    def _mcap_files(self) -> list[Path] | None:
        """The bag's storage files when all are uncompressed-file mcap, else None."""
        import yaml

        if self.path.is_file():
            return [self.path] if self.path.suffix == ".mcap" else None
        try:
            info = yaml.safe_load((self.path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        except (OSError, KeyError, TypeError, yaml.YAMLError):
            return None
        files = [self.path / Path(p).name for p in info.get("relative_file_paths") or []]
        if info.get("storage_identifier") != "mcap" or not files or any(f.suffix != ".mcap" for f in files):
            return None
        return files

    def messages(self, topics=None) -> Iterator[tuple[str, int, Any]]:
        """(topic, bag time ns, rosbags message) in time order."""
        from rosbags.highlevel import AnyReaderError

        for topic, msgtype, t, raw in self.raw_messages(topics):
            try:
                msg = self._reader.deserialize(raw, msgtype)
            except AnyReaderError as exc:
                raise BagError(f"bag {self.path}: {topic} message at t={t} ns cannot be decoded "
                               f"as {msgtype} ({exc})") from exc
            yield topic, t, msg

    def require(self, contract: Mapping[str, str]) -> None:
        """BagError naming every missing topic / wrong type against {topic: msgtype}."""
        missing = [t for t in contract if t not in self.topics]
        wrong = [f"{t} is {self.topics[t]}, expected {m}" for t, m in contract.items()
                 if t in self.topics and self.topics[t] != m]
        if missing or wrong:
            parts = ([f"missing topics {missing}"] if missing else []) + wrong
            raise BagError(f"bag {self.path} is not a fatigue_dhm bag: {'; '.join(parts)}")

    def close(self) -> None:
        self._reader.close()

    def __enter__(self) -> "BagReader":
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False


def check_chunks(path: Path, target: Path, reader: BagReader, damaged_ok: bool = False) -> list:
    """The chunk check of every mcap file of an opened bag (core/bagio/chunk_crc.py); a BagError naming
    the damaged spans and ``bag recover`` (which keeps every intact chunk) unless ``damaged_ok``."""

    checks = [check_mcap(f) for f in mcap_files(target)]
    damaged = [c for c in checks if c.damaged]
    if damaged and not damaged_ok:
        reader.close()
        raise BagError(f"bag {path} is damaged: {'; '.join(c.text() for c in damaged)}. Nothing was changed; "
                       f"`fatigue-dhm bag recover {path}` writes a copy with every message of the intact chunks")
    return checks
class _McapShortcutError(Exception):
    """The chunk reader cannot read this file (no summary, unknown compression): use rosbags."""


_MCAP_RECORD = struct.Struct("<BQ")      # opcode, record length
_MCAP_MESSAGE = 0x05
_MCAP_MESSAGE_HEADER = 2 + 4 + 8 + 8     # channel_id, sequence, log_time, publish_time


def _mcap_raw_by_topic(files: list[Path], topics: set[str], namespace: str) -> dict[str, list[bytes]]:
    """:meth:`BagReader.raw_by_topic` of mcap files: the mcap library reads the summary (channels,
    chunk indexes) and each chunk record, zstandard / lz4 decompress it, and the message records
    are walked here, one struct read and one slice each. Hand-written because the library's
    message iterator builds a record object per message (rosbags' iteration of a 600 s run:
    5.0 s CPU, this 1.6 s; bench/bench_analyze.py)."""
    import io

    import lz4.frame
    import zstandard
    from mcap.data_stream import ReadDataStream
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap.records import Chunk

    decompress = {"": lambda data, size: data, "zstd": zstandard.decompress,
                  "lz4": lambda data, size: lz4.frame.decompress(data)}
    out: dict[str, list[bytes]] = {t: [] for t in topics}
    for file in files:
        with open(file, "rb") as f:
            try:
                summary = make_reader(f).get_summary()
            except (McapError, struct.error, ValueError, EOFError) as exc:
                raise _McapShortcutError(str(exc)) from None
            if summary is None or not summary.chunk_indexes:
                raise _McapShortcutError("no summary or no chunks")
            wanted = {cid: out[name] for cid, ch in summary.channels.items()
                      if (name := contract_name(ch.topic, namespace)) in out}
            for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
                if index.message_index_offsets and not index.message_index_offsets.keys() & wanted.keys():
                    continue     # no message of a wanted channel in this chunk
                f.seek(index.chunk_start_offset + _MCAP_RECORD.size, io.SEEK_SET)
                chunk = Chunk.read(ReadDataStream(f))
                if chunk.compression not in decompress:
                    raise _McapShortcutError(f"chunk compression {chunk.compression!r}")
                _walk_chunk(decompress[chunk.compression](chunk.data, chunk.uncompressed_size), wanted)
    return out


def _walk_chunk(data: bytes, wanted: Mapping[int, list[bytes]]) -> None:
    """Append the data of every message record of a decompressed chunk to its channel's list."""
    view = memoryview(data)
    unpack = _MCAP_RECORD.unpack_from
    pos, end = 0, len(data)
    while pos < end:
        opcode, length = unpack(data, pos)
        body = pos + _MCAP_RECORD.size
        if opcode == _MCAP_MESSAGE:
            target = wanted.get(data[body] | data[body + 1] << 8)
            if target is not None:
                target.append(bytes(view[body + _MCAP_MESSAGE_HEADER: body + length]))
        pos = body + length
    if pos != end:
        raise BagError(f"mcap chunk: a record runs {pos - end} bytes past the end of its chunk")


def _mcap_custom_data(mcap_file: Path) -> dict[str, str]:
    """custom_data of the rosbag2 metadata record inside an mcap (when metadata.yaml is gone)."""
    import yaml
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    try:
        with open(mcap_file, "rb") as f:
            for rec in make_reader(f).iter_metadata():
                if rec.name == "rosbag2" and "serialized_metadata" in rec.metadata:
                    doc = yaml.safe_load(rec.metadata["serialized_metadata"]) or {}
                    return dict(doc.get("custom_data") or {})
    except (OSError, McapError, struct.error, yaml.YAMLError, AttributeError, TypeError, ValueError):
        return {}   # metadata is optional (analysis goes on with empty params); messages were readable
    return {}


def open_bag(path: str | Path, require: Mapping[str, str] | None = None, damaged_ok: bool = False) -> BagReader:
    """Open a rosbag2 bag with clear errors: a directory (metadata.yaml + mcap/db3), or a
    single finalised ``.mcap`` file (its summary holds the rosbag2 metadata).

    ``require`` = {topic: msgtype} additionally checks the bag is one of ours. Every mcap
    chunk is checked (:func:`check_chunks`): a damaged one is a BagError naming its span, unless
    ``damaged_ok`` (``bag info``: the damage is in ``crc_checks``).
    """
    from rosbags.highlevel import AnyReader

    path = Path(path)
    if not path.exists():
        raise BagError(f"bag {path} does not exist")
    target = path
    if path.is_file() and path.suffix != ".mcap":
        raise BagError(f"bag {path} is a file; pass the bag directory (holding metadata.yaml)")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        data = sorted(p.name for p in path.iterdir() if p.suffix in (".mcap", ".db3"))
        if not data:
            raise BagError(f"bag {path}: metadata.yaml is missing and no .mcap/.db3 file: not a rosbag2 bag")
        if len(data) == 1 and data[0].endswith(".db3"):
            raise BagError(f"bag {path}: metadata.yaml is missing: the sqlite3 recording was not finalised, "
                           f"or its metadata.yaml was lost. `fatigue-dhm bag recover {path}` rebuilds it (from the "
                           f".db3's metadata table if it was closed; {SQLITE3_RECOVERABLE})")
        if len(data) != 1:
            raise BagError(f"bag {path}: metadata.yaml is missing and it holds {data}, not one storage file: "
                           f"not a bag these tools read (`fatigue-dhm bag recover` rebuilds one .mcap)")
        target = path / data[0]
    try:
        reader = AnyReader([target], default_typestore=typestore())
        reader.open()
    except Exception as exc:  # noqa: BLE001 - the storage plugins' boundary: any error of theirs -> BagError
        why = "metadata.yaml is missing and " if target != path else ""
        if target.suffix == ".db3" or (target.is_dir() and any(target.glob("*.db3"))):
            hint = (f"was the recording finalised? `fatigue-dhm bag recover {path}` rebuilds it; "
                    f"{SQLITE3_RECOVERABLE}")
        else:
            hint = (f"was the recording finalised? `fatigue-dhm bag recover {path}` rebuilds it from its "
                    f"complete messages")
        raise BagError(f"bag {path}: {why}cannot open {target.name} ({exc}); {hint}") from exc
    out = BagReader(path, reader, target if target.suffix == ".mcap" else None)
    out.crc_checks = check_chunks(path, target, out, damaged_ok)
    if require is not None:
        try:
            out.require(require)
        except BagError:
            out.close()
            raise
    return out
