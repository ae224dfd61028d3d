"""Issue 23.15: 4 KiB of random bytes written inside an mcap went unnoticed (`analyze` exited 0):
rosbags' mcap writer stored no chunk CRC (0, "not computed"), so nothing could tell. BagWriter now
stores them, open_bag checks every chunk (core/bagio/chunk_crc.py) and names the damaged span; `bag info`
shows it; `bag recover` keeps every intact chunk."""
import numpy as np
import pytest
from conftest import run_cli
from mcap.reader import make_reader
from rosbags.rosbag2 import StoragePlugin, Writer

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import BagError, open_bag
from fatigue_dhm_ros.core.bagio.chunk_crc import check_mcap
from fatigue_dhm_ros.messages.types import typestore

T = 400   # steps: some 20 chunks of 64 KiB


cli = run_cli   # the tools through cli.main in this process: no fresh process is the point here


def _bag(path, compression="none"):
    from test_analysis import make_run, steps_of
    from test_rundata import HUMAN

    from fatigue_dhm_ros.core.bagio.bag import BagWriter
    from fatigue_dhm_ros.core.runtime.provenance import run_metadata
    with BagWriter(path, "mcap", run_metadata(HUMAN, task=("hand_r", "hand_l"), body=("hand_r",)),
                   compression=compression) as w:
        for sd in steps_of(make_run(T=T)):
            messages.record_step(w, sd)
    return path


def _chunks(mcap):
    with open(mcap, "rb") as f:
        return sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)


def _damage(mcap, chunk, seed=0):
    """4 KiB of random bytes over the middle of ``chunk``'s data, in place."""
    at = chunk.chunk_start_offset + chunk.chunk_length // 2 - 2048
    with open(mcap, "r+b") as f:
        f.seek(at)
        f.write(np.random.default_rng(seed).bytes(4096))
    return at


@pytest.mark.parametrize("compression", ["none", "zstd", "lz4"])
def test_bag_writer_stores_every_chunk_crc_and_the_check_passes(tmp_path, compression):
    bag = _bag(tmp_path / "run", compression)
    (mcap,) = bag.glob("*.mcap")
    check = check_mcap(mcap)
    assert check.chunks == len(_chunks(mcap)) >= 3
    assert check.unchecked == 0 and not check.damaged, check.text()
    with open_bag(bag) as r:
        assert r.counts[messages.CLOCK] == T and len(r.crc_checks) == 1


@pytest.mark.parametrize("compression", ["none", "zstd"])
def test_random_bytes_inside_a_chunk_are_named_and_recover_keeps_the_rest(tmp_path, compression):
    bag = _bag(tmp_path / "run", compression)
    (mcap,) = bag.glob("*.mcap")
    chunks = _chunks(mcap)
    at = _damage(mcap, chunks[len(chunks) // 2])
    # every chunk whose record or message indexes the 4 KiB overlap (zstd chunks are ~4 KiB: two)
    hits = [c for c in chunks if c.chunk_start_offset < at + 4096
            and at < c.chunk_start_offset + c.chunk_length + c.message_index_length]
    with pytest.raises(BagError) as err:
        open_bag(bag)
    text = str(err.value)
    assert f"{len(hits)} of {len(chunks)} chunks damaged" in text, text
    for hit in hits:
        assert f"bytes {hit.chunk_start_offset}-" in text
        assert f"messages {hit.message_start_time / 1e9:.3f}-{hit.message_end_time / 1e9:.3f} s" in text
    span = f"bytes {hits[0].chunk_start_offset}-"
    assert messages.JOINT_STATES in text and f"`fatigue-dhm bag recover {bag}`" in text

    res = cli("analyze", bag, "--out", tmp_path / "out")          # exited 0 before
    assert res.returncode == 2 and span in res.stderr and "bag recover" in res.stderr, res.stderr
    res = cli("bag", "info", bag)                                  # shows it, still prints the rest
    assert res.returncode == 0 and "DAMAGED" in res.stdout and span in res.stdout, res.stdout + res.stderr
    res = cli("params", bag, "-o", "-")                            # the parameters are not in a chunk
    assert res.returncode == 0 and "ros__parameters" in res.stdout

    res = cli("bag", "recover", bag)
    assert res.returncode == 0, res.stderr
    assert f"finalised, {len(hits)} damaged chunks" in res.stdout and "left out a damaged chunk" in res.stdout
    recovered = tmp_path / "run_recovered"
    with open_bag(recovered) as r:              # a recovered bag is checked too, and passes
        lost = T - r.counts[messages.CLOCK]
        assert 0 < lost < T // 4
        assert all(not c.damaged and c.unchecked == 0 for c in r.crc_checks)


def test_a_bag_without_crcs_opens_and_says_it_is_not_checkable(tmp_path):
    """A bag of rosbags' own writer (or an older one of this project) carries no CRC: nothing to check."""
    bag = tmp_path / "plain"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(messages.CLOCK, "rosgraph_msgs/msg/Clock", typestore=typestore())
        Clock = typestore().types["rosgraph_msgs/msg/Clock"]
        Time = typestore().types["builtin_interfaces/msg/Time"]
        for k in range(10):
            w.write(conn, k, typestore().serialize_cdr(Clock(clock=Time(sec=k, nanosec=0)), Clock.__msgtype__))
    with open_bag(bag) as r:
        (check,) = r.crc_checks
    assert check.chunks == check.unchecked == 1 and "without a stored CRC" in check.text()
