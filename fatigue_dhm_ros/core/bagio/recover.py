"""Rebuild an unfinalised rosbag2 bag (mcap or sqlite3) from every complete message in it.

A recorder killed outright (SIGKILL, power loss) leaves an mcap without summary and
footer, and no metadata.yaml: rosbags' reader cannot open it. The mcap stream reader
(``mcap.stream_reader.StreamReader``) reads such a file record by record; every chunk
that reached the file whole yields its schemas, channels and messages, and reading stops
at the first record cut short. A finalised mcap whose bytes were overwritten in place (a chunk
whose CRC, data or message indexes do not check out, core/bagio/chunk_crc.py) is read through its
summary instead, each chunk at its indexed offset: the damaged chunks are left out, every other
one is kept. Those messages go, in file order, into a new finalised bag (rosbags ``Writer``,
the same QoS the channels offered, chunk CRCs written), with the run's custom metadata
taken from the mcap's rosbag2 record when the file was finalised, else from
:data:`~.bag.PARTIAL_METADATA` (which :class:`~.bag.BagWriter` keeps up to date), else
from a metadata.yaml beside it. The damaged bag is left as it is.

An sqlite3 bag (.db3) of a closed recording whose metadata.yaml was lost is copied with the
metadata its ``metadata`` table holds. A killed one (no row in that table) holds what its
writer committed: rosbags' writer commits only on close, :class:`~.bag.BagWriter` every
:data:`~.bag.SQLITE3_COMMIT_SECONDS`. The .db3 is copied, with its rollback journal, into a
scratch directory beside the output, where opening it rolls back the transaction the kill
left open (the damaged bag is left as it is: a read-only open could not roll it back, and
reading the file as it is would take uncommitted pages SQLite had spilled into it). Its
topics (name, type, serialization format, offered QoS; the type hash checked against the
Jazzy typestore) and messages, in the order written, go into a new sqlite3 bag with the
custom metadata of :data:`~.bag.PARTIAL_METADATA`.
"""

from __future__ import annotations

import shutil
import sqlite3
import struct
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.exceptions import EndOfFile, InvalidMagic, McapError
from mcap.records import Channel, Chunk, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.metadata import parse_qos

from ...messages import TOPICS as STEP_TOPICS
from ...messages.types import typestore
from ..config.namespace import NAMESPACE, contract_name
from .bag import (
    META_PREFIX,
    PARTIAL_METADATA,
    STORAGES,
    BagError,
    decode_meta,
    write_chunk_crcs,
)
from .chunk_crc import damaged_chunk, read_checked_chunk

MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass
class Recovery:
    """What :func:`recover_bag` found and wrote."""

    source: Path
    output: Path
    counts: dict[str, int] = field(default_factory=dict)   # messages per topic written
    finalised: bool = False        # the mcap had its footer (only metadata.yaml was missing)
    stopped_at: str = ""           # why reading stopped before a footer ("" when it had one)
    metadata_source: str = ""      # where the custom metadata came from ("" when none was found)
    namespace: str = f"/{NAMESPACE}"   # the run's namespace (custom metadata ``namespace``)
    skipped: list[str] = field(default_factory=list)   # damaged chunks left out (their time span, why)

    @property
    def complete_steps(self) -> int:
        """Steps every per-step contract topic has: the fewest messages of those topics (the
        once-only /robot_description and /tf_static and the decimated viewer topics do not
        count); 0 when the bag has none of them."""
        # the namespace of the metadata, else (metadata lost) the one that names most contract topics
        spaces = [self.namespace] + sorted({t.rsplit("/", 1)[0] for t in self.counts if t.count("/") > 1})
        best = max(spaces, key=lambda ns: sum(contract_name(t, ns) in STEP_TOPICS for t in self.counts))
        per_step = [n for topic, n in self.counts.items() if contract_name(topic, best) in STEP_TOPICS]
        return min(per_step) if per_step else 0


def _storage_file(path: Path) -> Path:
    if not path.exists():
        raise BagError(f"bag {path} does not exist")
    if path.is_file():
        return path
    files = sorted(p for p in path.iterdir() if p.suffix in (".mcap", ".db3"))
    if not files:
        raise BagError(f"bag {path}: no .mcap or .db3 file in it: nothing to recover")
    if len(files) != 1:
        raise BagError(f"bag {path}: holds {[p.name for p in files]}; recover reads one storage file")
    return files[0]


def _recover_sqlite3(db3: Path, result: Recovery) -> Recovery:
    """An sqlite3 bag without metadata.yaml: a closed recording's .db3 is copied with the
    metadata its ``metadata`` table holds (rosbags and rosbag2 write it on close); a killed
    one is rebuilt from its committed messages (:func:`_rebuild_sqlite3`)."""
    bag_dir = db3.parent
    if (bag_dir / "metadata.yaml").is_file():
        raise BagError(f"bag {bag_dir} is finalised (metadata.yaml present): nothing to recover")
    result.output.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{result.output.name}.", dir=result.output.parent) as tmp:
        copy = Path(tmp) / db3.name
        shutil.copy2(db3, copy)
        journals = [side for side in (db3.with_name(db3.name + "-journal"), db3.with_name(db3.name + "-wal"))
                    if side.is_file()]
        for side in journals:
            shutil.copy2(side, copy.with_name(side.name))
        try:
            con = sqlite3.connect(copy)   # read-write: the first read rolls back a hot journal
        except sqlite3.Error as exc:
            raise BagError(f"bag {result.source}: {db3.name} is not a readable sqlite3 file ({exc})") from exc
        try:
            return _read_sqlite3(con, db3, journals, result)
        except sqlite3.Error as exc:
            raise BagError(f"bag {result.source}: {db3.name} is not a readable rosbag2 sqlite3 file "
                           f"({exc})") from exc
        finally:
            con.close()


def _read_sqlite3(con, db3: Path, journals: list[Path], result: Recovery) -> Recovery:
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    if not {"topics", "messages"} <= tables:
        raise BagError(f"bag {result.source}: {db3.name} is an sqlite3 file without the topics and messages "
                       f"tables of a rosbag2 bag (it has {sorted(tables)}): nothing to recover")
    counts = dict(con.execute("SELECT t.name, count(m.id) FROM topics t LEFT JOIN messages m "
                              "ON m.topic_id = t.id GROUP BY t.id").fetchall())
    rows = con.execute("SELECT metadata FROM metadata").fetchall() if "metadata" in tables else []
    if not sum(counts.values()):
        raise BagError(f"bag {result.source}: {db3.name} holds no committed message (killed before its writer's "
                       f"first commit); nothing to recover")
    if rows:   # closed: only metadata.yaml was lost
        doc = yaml.safe_load(rows[-1][0]) or {}
        info = doc.get("rosbag2_bagfile_information", doc)
        result.output.mkdir(parents=True)
        shutil.copy2(db3, result.output / db3.name)
        (result.output / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": info},
                                                                    sort_keys=False))
        result.finalised, result.counts = True, counts
        custom = info.get("custom_data") or {}
        result.metadata_source = "the .db3's metadata table" if custom else ""
        _set_namespace(result, custom)
        return result
    _rebuild_sqlite3(con, db3, result)
    rolled = f", its open transaction rolled back from {journals[0].name}" if journals else ""
    result.stopped_at = (f"no metadata record: killed before close; {sum(result.counts.values())} committed "
                         f"messages{rolled}")
    return result


def _rebuild_sqlite3(con, db3: Path, result: Recovery) -> None:
    """The topics and committed messages of a killed recording into a new sqlite3 bag."""
    ts = typestore()
    columns = {r[1] for r in con.execute("PRAGMA table_info(topics)")}
    qos_col = "offered_qos_profiles" if "offered_qos_profiles" in columns else "''"
    hash_col = "type_description_hash" if "type_description_hash" in columns else "''"
    topics = []
    for tid, name, msgtype, fmt, qos_text, digest in con.execute(
            f"SELECT id, name, type, serialization_format, {qos_col}, {hash_col} FROM topics ORDER BY id"):
        if msgtype not in ts.types:
            raise BagError(f"bag {result.source}: topic {name} has type '{msgtype}', not a ROS 2 Jazzy type "
                           f"this tool knows")
        if digest and digest != ts.hash_rihs01(msgtype):
            raise BagError(f"bag {result.source}: topic {name} has type {msgtype} of hash {digest}, not the "
                           f"Jazzy definition's {ts.hash_rihs01(msgtype)}: its messages would not decode")
        try:
            qos = parse_qos(qos_text) if qos_text else []
        except Exception as exc:  # noqa: BLE001 - rosbags' QoS parser on a foreign text: any error -> BagError
            raise BagError(f"bag {result.source}: topic {name}: unreadable offered_qos_profiles ({exc})") from exc
        topics.append((tid, name, msgtype, fmt, qos))
    custom, result.metadata_source = _custom_data(db3.parent, None)
    _set_namespace(result, custom)
    messages = con.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY id")
    _write(result.output, "sqlite3", topics, messages, custom, result)


def _set_namespace(result: Recovery, custom: dict) -> None:
    ns = custom.get(META_PREFIX + "namespace")
    if ns:
        result.namespace = str(decode_meta(ns) if isinstance(ns, str) else ns)


def _custom_data(bag_dir: Path, rosbag2_record: dict | None) -> tuple[dict[str, str], str]:
    if rosbag2_record:
        doc = yaml.safe_load(rosbag2_record.get("serialized_metadata", "")) or {}
        custom = doc.get("rosbag2_bagfile_information", doc).get("custom_data")
        if custom:
            return dict(custom), "the mcap's rosbag2 metadata record"
    partial = bag_dir / PARTIAL_METADATA
    if partial.is_file():
        return dict(yaml.safe_load(partial.read_text()) or {}), PARTIAL_METADATA
    meta = bag_dir / "metadata.yaml"
    if meta.is_file():
        doc = yaml.safe_load(meta.read_text()) or {}
        custom = doc.get("rosbag2_bagfile_information", {}).get("custom_data")
        if custom:
            return dict(custom), "metadata.yaml"
    return {}, ""


def recover_bag(source: str | Path, output: str | Path | None = None) -> Recovery:
    """Write a finalised copy of the bag at ``source`` (directory or .mcap) to ``output``
    (default: ``<source>_recovered``, beside it) from every complete message; BagError on a foreign
    file, a file with no complete message, or an existing output. An sqlite3 bag (.db3) is copied
    with the metadata.yaml its own metadata table holds, or, killed, rebuilt as an sqlite3 bag from
    its committed messages (:func:`_recover_sqlite3`)."""
    source = Path(source)
    mcap_file = _storage_file(source)
    bag_dir = mcap_file.parent
    if output is None:
        stem = source.resolve().stem if source.is_file() else source.resolve().name
        output = source.resolve().with_name(stem + "_recovered")
    output = Path(output)
    if output.exists():
        raise BagError(f"bag {output} exists already; not overwriting (give another output)")
    result = Recovery(source=source, output=output)
    if mcap_file.suffix == ".db3":
        return _recover_sqlite3(mcap_file, result)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    rosbag2_record = None
    with open(mcap_file, "rb") as f:
        head = f.read(len(MCAP_MAGIC))
        if head != MCAP_MAGIC:
            raise BagError(f"bag {source}: {mcap_file.name} is not an mcap file (it starts with {head[:8]!r}, "
                           f"not the mcap magic)")
        f.seek(0)
        indexed = _indexed_records(f, result)
        f.seek(0)
        try:
            for rec in indexed if indexed is not None else _records(StreamReader(f, emit_chunks=True).records,
                                                                   result):
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    messages.append(rec)
                elif isinstance(rec, Metadata) and rec.name == "rosbag2":
                    rosbag2_record = dict(rec.metadata)
                elif isinstance(rec, Footer):
                    result.finalised = True
        except InvalidMagic as exc:
            raise BagError(f"bag {source}: {mcap_file.name} is not an mcap file ({exc})") from exc
        except (EndOfFile, McapError, struct.error, ValueError):
            result.stopped_at = f"record cut short at byte {f.tell()} of {mcap_file.stat().st_size}"
    if result.finalised and (bag_dir / "metadata.yaml").is_file() and not result.skipped:
        raise BagError(f"bag {bag_dir} is finalised (footer and metadata.yaml present): nothing to recover")
    if not messages:
        why = f" (reading stopped: {result.stopped_at})" if result.stopped_at else ""
        raise BagError(f"bag {source}: {mcap_file.name} holds no complete message{why}; nothing to recover")
    custom, result.metadata_source = _custom_data(bag_dir, rosbag2_record)
    _set_namespace(result, custom)
    topics = []
    for cid, ch in channels.items():
        msgtype = schemas[ch.schema_id].name if ch.schema_id in schemas else ""
        if msgtype not in typestore().types:
            raise BagError(f"bag {result.source}: topic {ch.topic} has type '{msgtype}', not a ROS 2 "
                           f"Jazzy type this tool knows")
        qos = parse_qos(ch.metadata.get("offered_qos_profiles", "[]"))
        topics.append((cid, ch.topic, msgtype, ch.message_encoding or "cdr", qos))
    _write(output, "mcap", topics, ((m.channel_id, m.log_time, m.data) for m in messages), custom, result)
    return result


def _indexed_records(f, result: Recovery) -> list | None:
    """The records of a finalised mcap read through its summary (schemas, channels, the metadata
    records, each chunk at its indexed offset), None when it has no readable summary. A damaged
    chunk (core/bagio/chunk_crc.py) is left out and noted in ``result.skipped``; as each chunk is read
    at its own offset, the chunks after it are kept even when the damage broke the file's record
    framing (an overwritten length field)."""
    from mcap.reader import make_reader


    try:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None or not summary.chunk_indexes:
            return None
        records = [*summary.schemas.values(), *summary.channels.values(), *reader.iter_metadata()]
    except (EndOfFile, McapError, struct.error, ValueError):
        return None
    topics = {cid: ch.topic for cid, ch in summary.channels.items()}
    for ci in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        chunk, problem = read_checked_chunk(f, ci)
        if problem is not None:
            result.skipped.append(damaged_chunk(ci, topics, problem).describe())
            continue
        records += breakup_chunk(chunk)
    result.finalised = True
    return records


def _records(records, result: Recovery):
    """The records of an mcap stream with every chunk broken up into its own, a chunk whose CRC or
    data does not check out (core/bagio/chunk_crc.py) left out and noted in ``result.skipped``."""
    for rec in records:
        if not isinstance(rec, Chunk):
            yield rec
            continue
        try:
            inner = breakup_chunk(rec, validate_crc=True)
        except Exception as exc:  # noqa: BLE001 - any decompressor's or parser's error on damaged data: skip it
            result.skipped.append(f"messages {rec.message_start_time / 1e9:.3f}-{rec.message_end_time / 1e9:.3f} s "
                                  f"({type(exc).__name__}: {exc})")
            continue
        yield from inner


def _write(output: Path, storage: str, topics, messages, custom: dict, result: Recovery) -> None:
    """A finalised bag of ``storage``: ``topics`` = (key, name, msgtype, serialization format,
    offered QoS list), ``messages`` = (topic key, time ns, data) in the order to write them."""
    ts = typestore()
    writer = Writer(output, version=9, storage_plugin=STORAGES[storage])
    with writer:
        if storage == "mcap":
            write_chunk_crcs(writer.storage)
        conns = {}
        for key, name, msgtype, fmt, qos in topics:
            conns[key] = writer.add_connection(name, msgtype, typestore=ts, serialization_format=fmt,
                                               offered_qos_profiles=qos)
            result.counts[name] = 0
        for key, t, data in messages:
            conn = conns.get(key)
            if conn is None:
                continue
            writer.write(conn, t, data)
            result.counts[conn.topic] += 1
        for key, value in custom.items():
            writer.set_custom_data(str(key), value if isinstance(value, str) else yaml.safe_dump(value))
