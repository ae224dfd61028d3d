"""``fatigue-dhm bag info`` and ``bag recover``: what ros2 bag info shows, and a killed recording rebuilt
from its complete messages (SIGKILL of the recorder mid-run, truncated files, foreign files)."""
import argparse
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import check_contract, run_cli
from test_bag import write_bag
from test_launcher import CONFIG, DEADLINE, Watcher

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio import bag as bagio
from fatigue_dhm_ros.core.bagio.recover import recover_bag
from fatigue_dhm_ros.core.runtime.provenance import run_metadata
from fatigue_dhm_ros.messages.types import loop_qos
from fatigue_dhm_ros.tools import launcher


def command(*argv):
    """``fatigue-dhm ARGV`` as a process (a graph, ``play``); the other tools run through ``cli``."""
    return subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", *map(str, argv)], capture_output=True,
                          text=True, timeout=DEADLINE)


cli = run_cli


def test_info_matches_metadata_yaml(tmp_path):
    bag = tmp_path / "run"
    write_bag(bag, steps=7)
    res = cli("bag", "info", bag)
    assert res.returncode == 0, res.stderr
    doc = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert f"Messages:          {doc['message_count']}" in res.stdout
    assert "Storage id:        mcap" in res.stdout
    for t in doc["topics_with_message_count"]:
        md = t["topic_metadata"]
        assert (f"Topic: {md['name']} | Type: {md['type']} | Count: {t['message_count']} | "
                f"Serialization Format: cdr | QoS: reliable, keep_last(1000), volatile") in res.stdout
    # the rest of Jazzy's layout (rosbag2_py format_bag_metadata.cpp): "%b %e %Y" dates, the service count
    assert "Start:             Jan  1 1970 00:00:00.000000000 (0.000000000)\n" in res.stdout
    assert "\nService:           0\nService information: \n" in res.stdout
    assert "scenario: unit" in res.stdout and 'body: ["hand_r"]' in res.stdout
    assert "params: (" in res.stdout and "ros__parameters" not in res.stdout   # the YAML text is folded
    assert 'params_given: ["fatigue.groups.shoulder.F", "human.sex", "sim.dt"]' in res.stdout
    assert '"version": "0.1.0"' in res.stdout
    assert "fatigue:" in cli("bag", "info", bag, "--full").stdout


@pytest.mark.parametrize("compression", ["zstd", "lz4"])
def test_compressed_chunks_are_smaller_and_read_back(tmp_path, compression):
    plain, packed = tmp_path / "plain", tmp_path / compression
    meta = run_metadata({"sim.dt": 0.01})
    from test_messages import make_step
    for path, comp in ((plain, "none"), (packed, compression)):
        with bagio.BagWriter(path, "mcap", meta, compression=comp) as w:
            for k in range(50):
                messages.record_step(w, make_step(k, seed=0))
    size = {p: sum(f.stat().st_size for f in p.glob("*.mcap")) for p in (plain, packed)}
    assert size[packed] < 0.7 * size[plain]
    with bagio.open_bag(plain) as a, bagio.open_bag(packed) as b:
        assert list(a.raw_messages()) == list(b.raw_messages())
    assert "Compression:       none" in cli("bag", "info", packed).stdout   # storage-level: chunks, not file
    assert chunk_compressions(packed) == {compression}
    with pytest.raises(bagio.BagError, match="needs the mcap storage"):
        bagio.BagWriter(tmp_path / "s", "sqlite3", compression=compression)


def chunk_compressions(bag):
    """The compression names of a bag's mcap chunks, read by the mcap library (not rosbags)."""
    from mcap.reader import make_reader

    (mcap_file,) = bag.glob("*.mcap")
    with open(mcap_file, "rb") as f:
        return {c.compression for c in make_reader(f).get_summary().chunk_indexes}


def test_recorder_writes_compressed_bags_the_tools_read(tmp_path, ros_domain_id):
    """recorder.compression (here through ``launch --compression``): an lz4 bag of the graph
    meets the contract, and analyze and recover read it; a compressed sqlite3 bag is refused."""
    bag = tmp_path / "lz4"
    res = command("launch", CONFIG, "--duration", "0.5", "--bag", bag, "--compression", "lz4")
    assert res.returncode == 0, res.stderr
    assert chunk_compressions(bag) == {"lz4"}
    assert "contract holds: 11 topics, 50 steps" in check_contract(bag)
    assert "params:" in cli("bag", "info", bag).stdout
    out = cli("analyze", bag, "--out", tmp_path / "analysis", "--no-kinematics", "--no-plots")
    assert out.returncode == 0 and (tmp_path / "analysis" / "summary.json").is_file(), out.stderr
    # a compressed file cut short (a killed recorder) recovers as a prefix of its messages
    rec = recover_bag(_cut(bag, 0.7, tmp_path / "cut"))
    with bagio.open_bag(bag) as a, bagio.open_bag(rec.output) as b:
        original, got = list(a.raw_messages()), list(b.raw_messages())
    assert 0 < len(got) < len(original) and got == original[: len(got)]
    refused = command("launch", CONFIG, "--duration", "0.5", "--bag", tmp_path / "s", "--storage", "sqlite3",
                  "--compression", "zstd")
    assert refused.returncode == 2 and "--compression zstd needs --storage mcap" in refused.stderr


def _cut(bag, fraction, dest):
    (mcap_file,) = bag.glob("*.mcap")
    data = mcap_file.read_bytes()
    dest.mkdir()
    (dest / "cut.mcap").write_bytes(data[: int(len(data) * fraction)])
    return dest


@pytest.mark.parametrize("fraction", [0.3, 0.75, 0.999])
def test_truncated_mcap_recovers_a_prefix_of_whole_chunks(tmp_path, fraction):
    """The recovered messages are exactly the original's first ones, missing at most one chunk."""
    bag = tmp_path / "run"
    w = write_bag(bag, steps=120)
    cut = _cut(bag, fraction, tmp_path / "cut")
    rec = recover_bag(cut)
    assert not rec.finalised and rec.output == tmp_path / "cut_recovered"
    with bagio.open_bag(bag) as r:
        original = list(r.raw_messages())
    with bagio.open_bag(rec.output) as r:
        got = list(r.raw_messages())
    assert got == original[: len(got)]
    per_message = sum(len(m[3]) for m in original) / len(original)
    assert len(got) >= fraction * len(original) - bagio.CHUNK_BYTES / per_message - 30
    assert sum(rec.counts.values()) == len(got) and w.counts[messages.CLOCK] == 120


def test_recover_reports_the_steps_of_the_per_step_topics(tmp_path):
    """`bag recover` names the complete steps of the contract topics, not the count of the
    once-only /robot_description (which made every graph or simulate bag "1 complete steps"),
    and says so when no custom metadata was found."""
    bag = tmp_path / "run"
    res = cli("simulate", CONFIG, "--duration", "0.5", "--bag", bag, "--quiet")
    assert res.returncode == 0, res.stderr
    res = cli("bag", "recover", _cut(bag, 0.6, tmp_path / "cut"))
    assert res.returncode == 0, res.stderr
    with bagio.open_bag(tmp_path / "cut_recovered") as r:
        assert r.counts[messages.ROBOT_DESCRIPTION] == 1
        steps = min(r.counts[t] for t in messages.TOPICS)
    assert 10 < steps < 50 and f", {steps} complete steps;" in res.stdout, res.stdout
    assert "no custom metadata found" in res.stdout, res.stdout


def test_complete_steps_of_a_namespaced_run_without_its_metadata():
    """A graph under /subject1 whose custom metadata is lost: the steps are still those of its
    contract topics (the namespace read off the topic names), not 0."""
    from fatigue_dhm_ros.core.bagio.recover import Recovery
    from fatigue_dhm_ros.core.config.namespace import graph_name

    counts = {graph_name(t, "subject1"): 60 for t in messages.TOPICS}
    counts.update({graph_name(messages.JOINT_STATES, "subject1"): 59, "/robot_description": 1, "/tf": 6})
    assert Recovery(Path("a"), Path("b"), counts=counts).complete_steps == 59
    assert Recovery(Path("a"), Path("b"), counts=counts, namespace="/subject1").complete_steps == 59
    assert Recovery(Path("a"), Path("b"), counts={"/robot_description": 1}).complete_steps == 0


def test_sqlite3_bag_that_lost_its_metadata_yaml_is_rebuilt(tmp_path):
    """A closed sqlite3 recording keeps its metadata in the .db3: recover writes metadata.yaml back
    (open_bag refused the directory and pointed at `bag recover`, which refused every .db3)."""
    bag = tmp_path / "run"
    write_bag(bag, storage="sqlite3", steps=12)
    with bagio.open_bag(bag) as r:
        original = list(r.raw_messages())
    (bag / "metadata.yaml").unlink()
    res = cli("bag", "info", bag)
    assert res.returncode == 2 and f"`fatigue-dhm bag recover {bag}` rebuilds it" in res.stderr, res.stderr
    res = cli("bag", "recover", bag)
    assert res.returncode == 0, res.stderr
    assert "12 complete steps; custom metadata from the .db3's metadata table" in res.stdout, res.stdout
    with bagio.open_bag(tmp_path / "run_recovered") as r:
        assert list(r.raw_messages()) == original and r.metadata["scenario"] == "unit"


KILLED_SQLITE3 = """
import os, sys, types
sys.path.insert(0, {test_dir!r})
from test_messages import make_step
from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio import bag
from fatigue_dhm_ros.core.runtime.provenance import run_metadata
# the writer's wall clock, driven here: how long the writes take (a loaded host) cannot add commits
clock = [1000.0]
bag.time = types.SimpleNamespace(monotonic=lambda: clock[0])
meta = run_metadata({{"sim.dt": 0.01}}, task=["hand_r", "hand_l"], body=["hand_r"], scenario="killed")
w = bag.BagWriter({path!r}, "sqlite3", meta).__enter__()
for k in range(50):
    messages.record_step(w, make_step(k, seed=0))
clock[0] += bag.SQLITE3_COMMIT_SECONDS + 0.1
for k in range(50, 60):   # the first write (step 50, one write_many) commits the 51 steps; the rest never
    messages.record_step(w, make_step(k, seed=0))
assert w.commits == 2, w.commits   # the first write's and that one
os._exit(0)   # as SIGKILL: no close, no atexit
"""


@pytest.mark.slow   # a recording run and killed in a subprocess
def test_killed_sqlite3_recording_recovers_every_committed_message(tmp_path):
    """A killed sqlite3 recording (rosbags alone left 0 messages: it commits only on close) keeps
    what BagWriter committed, every 0.5 s: recover rebuilds exactly those messages, as an sqlite3 bag
    with the run's metadata, which analyze and params read; the damaged bag is left as it was."""
    import hashlib

    bag = tmp_path / "killed"
    code = KILLED_SQLITE3.format(test_dir=str(Path(__file__).parent), path=str(bag))
    res = subprocess.run([sys.executable, "-c", code], timeout=DEADLINE, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert (bag / "killed.db3").is_file() and not (bag / "metadata.yaml").exists()
    before = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in bag.iterdir()}
    assert "killed.db3-journal" in before     # the kill left a transaction open
    res = cli("bag", "info", bag)
    assert res.returncode == 2 and f"`fatigue-dhm bag recover {bag}` rebuilds it" in res.stderr, res.stderr
    res = cli("bag", "recover", bag)
    assert res.returncode == 0, res.stderr
    assert "killed before close; 561 committed messages, its open transaction rolled back" in res.stdout
    assert "51 complete steps; custom metadata from custom_data.partial.yaml" in res.stdout, res.stdout
    assert {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in bag.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["killed", "killed_recovered"]   # no scratch left
    full = tmp_path / "full"
    from test_messages import make_step
    with bagio.BagWriter(full, "sqlite3") as w:
        for k in range(60):
            messages.record_step(w, make_step(k, seed=0))
    out = tmp_path / "killed_recovered"
    with bagio.open_bag(full) as a, bagio.open_bag(out) as b:
        original, got = list(a.raw_messages()), list(b.raw_messages())
        assert b.metadata["scenario"] == "killed" and b.connections[0].ext.offered_qos_profiles == [loop_qos()]
    assert len(got) == 51 * len(messages.TOPICS) and got == original[: len(got)]
    assert "Storage id:        sqlite3" in cli("bag", "info", out).stdout
    res = cli("analyze", out, "--out", tmp_path / "analysis", "--no-kinematics", "--no-plots")
    assert res.returncode == 0 and (tmp_path / "analysis" / "summary.json").is_file(), res.stderr
    res = cli("params", out, "-o", tmp_path / "rerun.yaml")
    assert res.returncode == 0 and "sim:" in (tmp_path / "rerun.yaml").read_text(), res.stderr


def test_sqlite3_writer_commits_periodically(tmp_path):
    """What another connection sees of an open sqlite3 bag: every message with commit_seconds=0,
    none with inf (rosbags alone); a rosbags without storage.conn is refused up front."""
    import sqlite3

    from test_messages import make_step

    def committed(path):
        con = sqlite3.connect(f"file:{path / (path.name + '.db3')}?mode=ro", uri=True)
        try:
            return con.execute("SELECT count(*) FROM messages").fetchone()[0]
        finally:
            con.close()

    for commit_seconds, expect in ((0.0, 5 * len(messages.TOPICS)), (float("inf"), 0)):
        path = tmp_path / f"c{commit_seconds}"
        with bagio.BagWriter(path, "sqlite3", commit_seconds=commit_seconds) as w:
            for k in range(5):
                messages.record_step(w, make_step(k, seed=0))
            assert committed(path) == expect and w.commits == (5 if expect else 0)   # one commit per step written
        assert committed(path) == 5 * len(messages.TOPICS)


def test_sqlite3_writer_without_a_connection_is_refused(tmp_path, monkeypatch):
    from types import SimpleNamespace

    class NoConn(bagio.Writer):
        def open(self):
            super().open()
            self.storage = SimpleNamespace(abort=self.storage.abort)

    monkeypatch.setattr(bagio, "Writer", NoConn)
    with pytest.raises(bagio.BagError, match="no connection to commit"):
        bagio.BagWriter(tmp_path / "s", "sqlite3").open()


def test_db3_that_is_not_a_rosbag2_file_is_refused_clearly(tmp_path):
    import sqlite3

    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "junk.db3").write_text("hello, not a database\n" * 100)
    res = cli("bag", "recover", junk)
    assert res.returncode == 2 and "junk.db3 is not a readable" in res.stderr, res.stderr
    other = tmp_path / "other"
    other.mkdir()
    con = sqlite3.connect(other / "other.db3")
    con.execute("CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT)")
    con.commit()
    con.close()
    res = cli("bag", "recover", other)
    assert res.returncode == 2 and "without the topics and messages tables of a rosbag2 bag" in res.stderr
    assert not (tmp_path / "junk_recovered").exists() and not (tmp_path / "other_recovered").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk", "other"]


def test_recover_errors_are_clear(tmp_path):
    foreign = tmp_path / "notes.mcap"
    foreign.write_text("hello, not a bag\n")
    res = cli("bag", "recover", foreign)
    assert res.returncode == 2 and "notes.mcap is not an mcap file" in res.stderr, res.stderr
    bag = tmp_path / "run"
    write_bag(bag, steps=3)
    res = cli("bag", "recover", bag)
    assert res.returncode == 2 and "is finalised" in res.stderr and "nothing to recover" in res.stderr
    head = _cut(bag, 0.01, tmp_path / "head")
    res = cli("bag", "recover", head)
    assert res.returncode == 2 and "holds no complete message" in res.stderr, res.stderr
    (bag / "metadata.yaml").unlink()
    assert recover_bag(bag).finalised      # only metadata.yaml lost: rebuilt from the footer's summary
    with pytest.raises(bagio.BagError, match="exists already"):
        recover_bag(bag)
    res = cli("analyze", _cut(tmp_path / "run_recovered", 0.5, tmp_path / "half"), "--out", tmp_path / "out")
    assert res.returncode == 2 and "bag recover" in res.stderr, res.stderr


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_recorder_killed_mid_run_recovers_its_steps(tmp_path, ros_domain_id, storage):
    """SIGKILL the recorder of a running graph; recover keeps >= 99 % of the steps a second
    subscriber (the watcher, a peer of the recorder on the same topics) had seen at the kill,
    with the run's metadata. Rosbags' 1 MiB chunks would lose some 130 steps (5 %) here.
    sqlite3: the writer commits every SQLITE3_COMMIT_SECONDS (0.5 s, some 100 steps at 200 steps/s:
    ~4 % of 2500), so the bar is 99 % of the steps the watcher had seen 0.5 s before the kill
    (rosbags alone committed nothing)."""
    import time

    from sensor_msgs.msg import JointState

    bag = tmp_path / "run"
    args = argparse.Namespace(config=str(CONFIG), duration=60.0, bag=str(bag), storage=storage,
                              composed=False, executor=None, timeout=None)
    graph = launcher.Graph(args)
    w = Watcher()
    arrivals = []
    w.node.create_subscription(JointState, messages.JOINT_STATES, lambda m: arrivals.append(time.monotonic()), 10,
                               raw=True)
    try:
        graph.start()
        w.until(lambda: len(w.states) >= 2500, "2500 steps of the running graph", graph.procs.values())
        published, t_kill = len(w.states), time.monotonic()
        graph.procs["recorder_node"].send_signal(signal.SIGKILL)
        graph.procs["recorder_node"].wait(timeout=DEADLINE)
    finally:
        graph.stop()
        w.close()
    committed = sum(t <= t_kill - bagio.SQLITE3_COMMIT_SECONDS for t in arrivals) if storage == "sqlite3" else None
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(bagio.BagError, match="bag recover"):
        bagio.open_bag(bag)
    res = cli("bag", "recover", bag)
    assert res.returncode == 0, res.stderr
    out = tmp_path / "run_recovered"
    with bagio.open_bag(out) as r:
        steps = min(r.counts[t] for t in messages.TOPICS)
        assert set(messages.TOPICS) <= set(r.topics) and r.counts[messages.ROBOT_DESCRIPTION] == 1
        assert r.metadata["scenario"] == "reference" and r.metadata["task"]
    print(f"{storage}: recovered {steps} complete steps of {published} published before the kill"
          + (f", {committed} of them {bagio.SQLITE3_COMMIT_SECONDS} s before it" if committed else ""))
    assert steps >= 0.99 * (committed or published), (steps, published, committed)
    check_contract(out, strict=False)
    assert cli("analyze", out, "--out", tmp_path / "analysis", "--no-kinematics", "--no-plots").returncode == 0
    res = cli("params", out, "-o", tmp_path / "rerun.yaml")
    assert res.returncode == 0 and "sim:" in (tmp_path / "rerun.yaml").read_text(), res.stderr
    res = command("play", out, "--rate", 0, "--topics", messages.CLOCK, messages.JOINT_STATES)
    assert res.returncode == 0, res.stderr
