"""What ``ros2 bag info`` prints about a bag, from rosbags' reader (no rosbag2 needed).

Files and size, storage id, ROS distro, duration, start and end (UTC and seconds; bag
time is sim time, so a run starts near 0 s = 1970-01-01), message count, and per topic
its type, count, serialization format and offered QoS, the count of recorded services as
Jazzy's ``ros2 bag info`` prints it; then the run's custom metadata
(this project's keys without the ``fatigue_dhm.`` prefix; multi-line values shortened
unless ``full``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import yaml

from .bag import META_PREFIX, open_bag


@dataclass
class TopicInfo:
    topic: str
    msgtype: str
    count: int
    serialization: str
    qos: str


@dataclass
class BagInfo:
    path: Path
    files: list[tuple[str, int]]    # (name, bytes)
    storage: str
    ros_distro: str
    compression: str
    start_ns: int
    end_ns: int
    topics: list[TopicInfo]
    custom_data: dict[str, str]
    chunk_checks: list = field(default_factory=list)   # core/chunk_crc.CrcCheck per mcap file

    @property
    def messages(self) -> int:
        return sum(t.count for t in self.topics)

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns)


def _qos_text(profiles) -> str:
    if not profiles:
        return "(none offered: the player uses keep_last 10, reliable)"
    out = []
    for q in profiles:
        out.append(f"{q.reliability.name.lower()}, {q.history.name.lower()}({q.depth}), "
                   f"{q.durability.name.lower()}")
    return "; ".join(out)


def bag_info(path: str | Path) -> BagInfo:
    """Read the summary of the bag at ``path`` (directory or .mcap file)."""
    path = Path(path)
    meta = {}
    if path.is_dir() and (path / "metadata.yaml").is_file():
        meta = (yaml.safe_load((path / "metadata.yaml").read_text()) or {}).get("rosbag2_bagfile_information", {})
    with open_bag(path, damaged_ok=True) as r:   # a damaged chunk is shown, not an error
        topics = [TopicInfo(c.topic, c.msgtype, c.msgcount,
                            getattr(c.ext, "serialization_format", "cdr"),
                            _qos_text(getattr(c.ext, "offered_qos_profiles", [])))
                  for c in r.connections]
        start, end, custom, checks = r.start_ns, r.end_ns, dict(r.custom_data), r.crc_checks
    data_files = [path] if path.is_file() else sorted(p for p in path.iterdir() if p.suffix in (".mcap", ".db3"))
    storage = meta.get("storage_identifier") or (data_files[0].suffix.lstrip(".").replace("db3", "sqlite3")
                                                 if data_files else "?")
    compression = " ".join(x for x in (meta.get("compression_mode"), meta.get("compression_format")) if x)
    return BagInfo(path=path, files=[(p.name, p.stat().st_size) for p in data_files], storage=storage,
                   ros_distro=str(meta.get("ros_distro", "")), compression=compression or "none",
                   start_ns=start, end_ns=end, topics=sorted(topics, key=lambda t: t.topic), custom_data=custom,
                   chunk_checks=checks)


def _size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{n} B"
        n /= 1024
    return str(n)


def _stamp(ns: int) -> str:
    t = datetime.fromtimestamp(ns // 1_000_000_000, tz=timezone.utc)
    # rosbag2's "%b %e %Y" (day padded with a space), in UTC: bag time is sim time here
    return (f"{t:%b} {t.day:2d} {t:%Y %H:%M:%S}.{ns % 1_000_000_000:09d} "
            f"({ns // 1_000_000_000}.{ns % 1_000_000_000:09d})")


def format_info(info: BagInfo, full: bool = False) -> str:
    """The ``ros2 bag info`` layout, plus QoS per topic and the custom metadata."""

    w = 19
    lines = [f"{'Files:':<{w}}{(chr(10) + ' ' * w).join(n for n, _ in info.files)}",
             f"{'Bag size:':<{w}}{_size(sum(s for _, s in info.files))}",
             f"{'Storage id:':<{w}}{info.storage}",
             f"{'ROS Distro:':<{w}}{info.ros_distro or '(not recorded)'}",
             f"{'Compression:':<{w}}{info.compression}",
             f"{'Duration:':<{w}}{info.duration_ns / 1e9:.9f}s",
             f"{'Start:':<{w}}{_stamp(info.start_ns)}",
             f"{'End:':<{w}}{_stamp(info.end_ns)}",
             f"{'Messages:':<{w}}{info.messages}"]
    for check in info.chunk_checks:
        damaged = (f" -- DAMAGED: `fatigue-dhm bag recover {info.path}` writes a copy with every message of "
                   f"the intact chunks") if check.damaged else ""
        lines.append(f"{'Chunk check:':<{w}}{check.text()}{damaged}")
    topics = [f"Topic: {t.topic} | Type: {t.msgtype} | Count: {t.count} | "
              f"Serialization Format: {t.serialization} | QoS: {t.qos}" for t in info.topics]
    lines += _block("Topic information:", topics, w)
    # Jazzy's rosbag2 (rosbag2_py format_bag_metadata.cpp) counts the recorded services next: their
    # event topics end in /_service_event (listed above here; this project's bags have none)
    services = sum(t.topic.endswith("/_service_event") for t in info.topics)
    lines += [f"{'Service:':<{w}}{services}", "Service information: "]
    custom = []
    for k, v in sorted(info.custom_data.items()):
        key = k[len(META_PREFIX):] if k.startswith(META_PREFIX) else k
        text = str(v)
        if "\n" in text and not full:
            text = f"({text.count(chr(10)) + 1} lines; --full prints them)"
        elif len(text) > 200 and not full:
            text = text[:200] + " ..."
        custom.append(f"{key}: {text}")
    lines += _block("Custom data:", custom, w)
    return "\n".join(lines)


def _block(title: str, items: list[str], w: int) -> list[str]:
    """``title`` then the first item on its line, the others aligned under it."""
    if not items:
        return [f"{title:<{w}}(none)"]
    return [f"{title:<{w}}{items[0]}"] + [" " * w + x for x in items[1:]]
