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
    w = BagWriter(sys.argv[1], storage=sys.argv[2], flush_period_s=0.05, compression=sys.argv[3])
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


@pytest.mark.parametrize("storage,compression", [
    ("mcap", "none"), ("mcap", "zstd"), ("mcap", "lz4"), ("sqlite3", "none"), ("sqlite3", "zstd")])
def test_killed_writer_stays_readable(tmp_path, storage, compression):
    """SIGKILL mid-run: everything up to the last flush reads back (compressed MCAP chunks
    included: each flush closes a chunk), and repair_bag closes the bag; a repaired MCAP
    keeps the chunk compression it was written with."""
    p = tmp_path / "crash"
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(p), storage, compression],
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
        if storage == "mcap":
            assert r.compression == compression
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


@pytest.mark.parametrize("storage,compression", [
    ("mcap", "zstd"), ("mcap", "lz4"), ("sqlite3", "zstd")])
def test_compressed_bags_read_back(tmp_path, storage, compression):
    """Every compressed variant reads back exactly (messages and the fast block path), is
    smaller than the plain bag, and is what rosbag2 writes: MCAP chunk compression with
    empty rosbag2 compression fields; SQLite3 per-file zstd (.db3.zstd, mode 'file')."""
    import yaml
    from quad_msgs_tools.synth import synth_run
    plain = tmp_path / "plain"
    synth_run(plain, duration_s=6.0, fs=256.0, storage=storage, kicks=((1.0, "L", 1e-6),))
    p = tmp_path / "packed"
    with BagReader(plain) as src, BagWriter(p, storage=storage, compression=compression) as w:
        for topic, info in src.topics.items():
            w.add_topic(topic, info.msgtype)
        ref = {}
        for topic, t_ns, data in src.messages(raw=True):
            w.write(topic, t_ns, data)
            ref.setdefault(topic, []).append((t_ns, bytes(data)))

    def size(d):
        return sum(f.stat().st_size for f in d.iterdir() if f.name != "metadata.yaml")
    assert size(p) < 0.7 * size(plain)
    meta = yaml.safe_load((p / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    if storage == "mcap":
        assert (meta["compression_mode"], meta["compression_format"]) == ("", "")
        assert [f.name for f in p.glob("*.mcap")] == ["packed.mcap"]
    else:
        assert (meta["compression_mode"], meta["compression_format"]) == ("file", "zstd")
        assert sorted(f.name for f in p.iterdir()) == ["metadata.yaml", "packed.db3.zstd"]
    with BagReader(p) as r:
        assert r.problems == [] and r.mode == "rosbags"
        assert r.compression == (compression if storage == "mcap" else "zstd/file")
        got = {}
        for topic, t_ns, data in r.messages(raw=True):
            got.setdefault(topic, []).append((t_ns, bytes(data)))
        assert got == ref
        blocks = {}
        for block in r.batches():
            for topic, (logs, raws) in block.items():
                blocks.setdefault(topic, []).extend(zip(logs.tolist(), [bytes(x) for x in raws]))
        assert blocks == ref
    with Reader(p) as rr:                           # and the plain rosbags reader agrees
        assert rr.message_count == sum(len(v) for v in ref.values())


def test_compression_options_refused_before_anything_is_created(tmp_path):
    with pytest.raises(BagError, match="unknown compression"):
        BagWriter(tmp_path / "a", compression="bzip2")
    with pytest.raises(BagError, match="zstd only"):
        BagWriter(tmp_path / "b", storage="sqlite3", compression="lz4")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_offered_qos_is_stored_as_rosbag2_does(tmp_path, storage):
    """rclpy profiles given to add_topic land in metadata.yaml (a list of policy maps, as
    rosbag2 Jazzy writes version 9) and in the storage itself (MCAP channel metadata or
    the SQLite3 topics table: the same list as a YAML string); infinite durations are
    rmw's RMW_DURATION_INFINITE; a killed-and-repaired MCAP keeps them."""
    import sqlite3
    import yaml
    from rclpy.duration import Infinite
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rosbags.interfaces import QosDurability, QosReliability
    tl = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=7, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL, deadline=Infinite)
    be = QoSProfile(depth=3, reliability=ReliabilityPolicy.BEST_EFFORT,
                    durability=DurabilityPolicy.VOLATILE)
    p = tmp_path / "q"
    with BagWriter(p, storage=storage) as w:
        w.add_topic("/quad/events", "std_msgs/msg/String", [tl])
        w.add_topic("/quad/osem", "sensor_msgs/msg/JointState", [be, tl])
        w.add_topic("/none", "std_msgs/msg/String")
        w.write_message("/quad/events", 1, json_to_string({"i": 1}))
    meta = yaml.safe_load((p / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    by_topic = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
                for t in meta["topics_with_message_count"]}
    ev = by_topic["/quad/events"]
    assert [(q["history"], q["depth"], q["reliability"], q["durability"]) for q in ev] == \
        [("keep_last", 7, "reliable", "transient_local")]
    assert ev[0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert [(q["reliability"], q["durability"], q["depth"]) for q in by_topic["/quad/osem"]] == \
        [("best_effort", "volatile", 3), ("reliable", "transient_local", 7)]
    assert by_topic["/none"] == []
    if storage == "mcap":
        from mcap.reader import make_reader
        with open(p / "q.mcap", "rb") as f:
            chans = make_reader(f).get_summary().channels.values()
        stored = {c.topic: c.metadata["offered_qos_profiles"] for c in chans}
    else:
        with sqlite3.connect(p / "q.db3") as c:
            stored = dict(c.execute("SELECT name, offered_qos_profiles FROM topics"))
    assert yaml.safe_load(stored["/quad/events"]) == ev
    assert yaml.safe_load(stored["/quad/osem"]) == by_topic["/quad/osem"]
    with BagReader(p) as r:
        q = r.offered_qos
        assert q["/quad/events"][0].durability == QosDurability.TRANSIENT_LOCAL
        assert q["/quad/osem"][0].reliability == QosReliability.BEST_EFFORT
    if storage == "mcap":
        # a killed writer: no summary, no metadata.yaml; the stream reader still finds
        # the QoS in the channel records and the repair keeps them
        (p / "metadata.yaml").unlink()
        f = p / "q.mcap"
        data = f.read_bytes()
        f.write_bytes(data[:-8])                    # footer magic gone: no summary read
        with BagReader(p) as r:
            assert r.mode == "stream"
            assert r.offered_qos["/quad/events"][0].durability == QosDurability.TRANSIENT_LOCAL
        repair_bag(p)
        with BagReader(p) as r:
            assert r.mode == "rosbags"
            assert r.offered_qos["/quad/events"][0].durability == QosDurability.TRANSIENT_LOCAL
            assert r.offered_qos["/quad/osem"][1].depth == 7


@pytest.mark.parametrize("bare", [False, True])
def test_message_compressed_sqlite3_reads(tmp_path, bare):
    """A rosbag2 per-message compressed SQLite3 bag (another tool's; quad-record does not
    write them) reads through both paths; without metadata.yaml (a killed writer) the
    rows' zstd frames are recognised and decompressed all the same."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_JAZZY)
    p = tmp_path / "m"
    w = Writer(p, version=9, storage_plugin=StoragePlugin.SQLITE3)
    w.set_compression(CompressionMode.MESSAGE, CompressionFormat.ZSTD)
    w.open()
    c = w.add_connection("/quad/events", "std_msgs/msg/String", typestore=ts)
    for i in range(30):
        w.write(c, i, bytes(ts.serialize_cdr(json_to_string({"i": i}), "std_msgs/msg/String")))
    w.close()
    if bare:
        (p / "metadata.yaml").unlink()
    with BagReader(p) as r:
        assert r.compression == ("none" if bare else "zstd/message")
        got = [m.data for _t, _ts, m in r.messages()]
        blocks = [bytes(x) for b in r.batches() for x in b["/quad/events"][1]]
    assert got == [json_to_string({"i": i}).data for i in range(30)]
    assert [bytes(ts.serialize_cdr(json_to_string({"i": i}), "std_msgs/msg/String"))
            for i in range(30)] == blocks
