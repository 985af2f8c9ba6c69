"""Tests of quad_msgs_tools.bag: round trips, filters, bad input, killed writers."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from quad_msgs_tools.bag import BagError, BagReader, BagWriter, repair_bag
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.messages import array_to_jointstate, json_to_string, jointstate_to_array


def _fill(path, storage, n=200):
    with BagWriter(path, storage=storage) as w:
        w.add_topic("/quad/osem", "sensor_msgs/JointState")
        w.add_topic("/quad/events", "std_msgs/msg/String")
        for i in range(n):
            m = array_to_jointstate(np.full(6, float(i)), OSEM_NAMES, stamp_ns=i * 1000)
            w.write_message("/quad/osem", i * 1000, m)
            if i % 50 == 0:
                w.write_message("/quad/events", i * 1000 + 1, json_to_string({"i": i}))


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_roundtrip_and_filter(tmp_path, storage):
    p = tmp_path / "b"
    _fill(p, storage)
    with BagReader(p) as r:
        assert r.mode == "rosbags" and r.problems == [] and r.storage == storage
        assert r.topics["/quad/osem"].count == 200
        assert r.topics["/quad/events"].msgtype == "std_msgs/msg/String"
        assert (r.start_ns, r.end_ns) == (0, 199_000 + 0)
        ev = list(r.messages(topics=["/quad/events"]))
        assert [e[1] for e in ev] == [1, 50_001, 100_001, 150_001]
        osem = [m for _t, _ts, m in r.messages(topics=["/quad/osem"])]
        assert jointstate_to_array(osem[7], OSEM_NAMES)[0] == 7.0
        times = [t for _tp, t, _m in r.messages(raw=True)]
        assert times == sorted(times) and len(times) == 204
    # and the standard reader agrees
    with Reader(p) as rr:
        assert rr.message_count == 204


def test_writer_misuse(tmp_path):
    p = tmp_path / "b"
    with pytest.raises(BagError, match="unknown storage"):
        BagWriter(p, storage="zip")
    with BagWriter(p) as w:
        with pytest.raises(BagError, match="unknown to the ROS 2 Jazzy typestore"):
            w.add_topic("/x", "nope_msgs/msg/Nope")
        with pytest.raises(BagError, match="absolute"):
            w.add_topic("x", "std_msgs/msg/String")
        w.add_topic("/x", "std_msgs/msg/String")
        with pytest.raises(BagError, match="already added"):
            w.add_topic("/x", "std_msgs/msg/String")
        with pytest.raises(BagError, match="was not added"):
            w.write("/y", 0, b"")
        with pytest.raises(BagError, match="negative"):
            w.write("/x", -5, b"")
    with pytest.raises(BagError, match="cannot create bag"):
        BagWriter(p)          # exists: never overwrite


def test_not_a_bag(tmp_path):
    with pytest.raises(BagError, match="does not exist"):
        BagReader(tmp_path / "missing")
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(BagError, match="not a rosbag2"):
        BagReader(tmp_path / "notes.txt")
    d = tmp_path / "dir"
    d.mkdir()
    with pytest.raises(BagError, match="not a rosbag2"):
        BagReader(d)
    (d / "dir.mcap").write_bytes(b"this is not mcap at all")
    with pytest.raises(BagError, match="not an MCAP file"):
        BagReader(d)
    e = tmp_path / "empty"
    e.mkdir()
    (e / "empty.mcap").write_bytes(b"")
    with pytest.raises(BagError, match="empty"):
        BagReader(e)


_WRITER = textwrap.dedent("""
    import sys, time
    import numpy as np
    from quad_msgs_tools.bag import BagWriter
    from quad_msgs_tools.conventions import OSEM_NAMES
    from quad_msgs_tools.messages import array_to_jointstate
    w = BagWriter(sys.argv[1], storage=sys.argv[2], flush_period_s=0.05)
    w.add_topic('/quad/osem', 'sensor_msgs/msg/JointState')
    m = None
    i = 0
    while True:
        m = array_to_jointstate(np.full(6, float(i)), OSEM_NAMES, stamp_ns=i * 1000, msg=m)
        w.write_message('/quad/osem', i * 1000, m)
        if i == 2000:
            w.flush()                     # everything up to here must survive the kill
            print('ready', flush=True)
        i += 1
        if i % 100 == 0:
            time.sleep(0.001)
""")


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_killed_writer_stays_readable(tmp_path, storage):
    p = tmp_path / "crash"
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(p), storage],
                            stdout=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.strip() == "ready"
        time.sleep(0.3)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    assert not (p / "metadata.yaml").exists()
    with BagReader(p) as r:
        assert any("metadata.yaml is missing" in s for s in r.problems)
        vals = [jointstate_to_array(m, OSEM_NAMES)[0] for _t, _ts, m in r.messages()]
    n = len(vals)
    assert n >= 2001
    # every message up to the last complete one, in order, none invented
    assert vals == [float(i) for i in range(n)]
    notes = repair_bag(p)
    assert any("metadata.yaml regenerated" in s for s in notes)
    with BagReader(p) as r:
        assert r.mode == "rosbags" and r.problems == []
        m = r.topics["/quad/osem"].count
        # SQLite: opening the database read-write replays commits still in the WAL,
        # so the repaired bag can hold more than the read-only view of the crashed one
        assert m == n if storage == "mcap" else m >= n
        vals2 = [jointstate_to_array(x, OSEM_NAMES)[0] for _t, _ts, x in r.messages()]
        assert vals2 == [float(i) for i in range(m)]
    with Reader(p) as rr:                       # a plain rosbags reader accepts it now
        assert rr.message_count == m


def test_truncated_mcap_file(tmp_path):
    """An MCAP cut in the middle of a chunk reads up to the last complete chunk."""
    p = tmp_path / "b"
    with BagWriter(p, flush_period_s=None) as w:
        w.add_topic("/quad/osem", "sensor_msgs/msg/JointState")
        for i in range(3000):
            w.write_message("/quad/osem", i, array_to_jointstate(np.full(6, i), OSEM_NAMES))
            if i % 1000 == 999:
                w.flush()
    f = p / "b.mcap"
    data = f.read_bytes()
    f.write_bytes(data[: int(len(data) * 0.8)])
    (p / "metadata.yaml").unlink()
    with BagReader(p) as r:
        assert r.mode == "stream"
        got = [jointstate_to_array(m, OSEM_NAMES)[0] for _t, _ts, m in r.messages()]
        assert r.truncated and any("ends inside a record" in s for s in r.problems)
    assert got == [float(i) for i in range(2000)]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_batches_equal_messages(tmp_path, storage):
    """The fast block reader (MCAP chunk index / SQLite time blocks) yields exactly what the
    message-by-message reader does: same topics, log times and bytes, in time order."""
    from quad_msgs_tools.synth import synth_run
    p = tmp_path / "b"
    synth_run(p, duration_s=12.0, fs=256.0, storage=storage, kicks=((2.0, "L", 1e-6),),
              flush_period_s=0.05)
    with BagReader(p) as r:
        ref = {}
        for topic, t_ns, data in r.messages(raw=True):
            ref.setdefault(topic, []).append((t_ns, bytes(data)))
        got = {}
        last_block_start = -1
        for block in r.batches():
            starts = []
            for topic, (logs, raws) in block.items():
                assert len(logs) == len(raws)
                rows = [bytes(x) for x in raws]    # (k, L) matrix rows or bytes
                got.setdefault(topic, []).extend(zip(logs.tolist(), rows))
                starts.append(int(logs.min()))
            assert min(starts) >= last_block_start
            last_block_start = min(starts)
        assert got.keys() == ref.keys()
        for topic in ref:
            assert got[topic] == ref[topic], topic
        # topic filter
        only = [b for b in r.batches(topics=["/quad/events"])]
        assert all(set(b) == {"/quad/events"} for b in only)
        assert sum(len(b["/quad/events"][1]) for b in only) == len(ref["/quad/events"])
