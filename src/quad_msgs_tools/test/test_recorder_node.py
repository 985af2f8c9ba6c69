"""quad-record: in-process recording, bad parameters, and the console script stopped by SIGINT."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools.bag import BagError, BagReader
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.messages import (array_to_jointstate, array_to_wrench, json_to_string,
                                     jointstate_to_array, string_to_json)
from quad_msgs_tools.node_runtime import make_executor, spin_until


def shutdown_context(executor, nodes, _ctx):
    """Destroy nodes and executor; the ros_ctx fixture shuts the context down."""
    for n in nodes:
        try:
            executor.remove_node(n)
        except Exception:
            pass
        n.destroy_node()
    executor.shutdown()
from quad_msgs_tools.recorder_node import RecorderNode, resolve_topics

pytestmark = pytest.mark.ros


def test_resolve_topics():
    t = resolve_topics(["osem", "diagnostics", "parameter_events", "/x:std_msgs/String"], "/q")
    assert t == [("/q/osem", "sensor_msgs/msg/JointState", "osem"),
                 ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "diagnostics"),
                 ("/parameter_events", "rcl_interfaces/msg/ParameterEvent", "parameter_events"),
                 ("/x", "std_msgs/msg/String", None)]
    with pytest.raises(ValueError, match="unknown topic"):
        resolve_topics(["osme"], "/q")
    with pytest.raises(ValueError, match="twice"):
        resolve_topics(["osem", "osem"], "/q")
    with pytest.raises(ValueError, match="unknown to the ROS 2 Jazzy"):
        resolve_topics(["/x:foo/Bar"], "/q")
    with pytest.raises(ValueError, match="namespace"):
        resolve_topics(["osem"], "q")


class _Talker(Node):
    def __init__(self, context, depth=200):
        super().__init__("talker", namespace="/t", context=context)
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        ev_qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.osem = self.create_publisher(JointState, "osem", qos)
        self.events = self.create_publisher(String, "events", ev_qos)
        self.declare_parameter("law", "velocity")

    def add_answers(self, depth=200):
        """drive and damping/wrench publishers (the recorder's gate waits for them)."""
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        self.drive = self.create_publisher(JointState, "drive", qos)
        self.wrench = self.create_publisher(WrenchStamped, "damping/wrench", qos)
        return self


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_records_in_process(tmp_path, ros_ctx, storage):
    """Every message published is in the bag, with either storage (sqlite3 used to write
    nothing: its connection was opened in one thread and used from the writer thread)."""
    ctx = ros_ctx
    ex = make_executor("events", context=ctx)
    bag = tmp_path / "rec"
    talker = rec = None
    try:
        talker = _Talker(ctx)
        rec = RecorderNode(context=ctx, parameter_overrides=[
            Parameter("bag_path", value=str(bag)), Parameter("namespace", value="/t"),
            Parameter("topics", value=["osem", "events", "parameter_events"]),
            Parameter("flush_period_s", value=0.2), Parameter("storage", value=storage)])
        ex.add_node(talker)
        ex.add_node(rec)
        # wait for discovery of the osem subscription
        assert spin_until(ex, lambda: talker.osem.get_subscription_count() > 0, 10.0)
        m = None
        for i in range(300):
            m = array_to_jointstate(np.arange(6.0) + i, OSEM_NAMES, stamp_ns=i * 1_953_125, msg=m)
            talker.osem.publish(m)
            if i == 100:
                talker.events.publish(json_to_string({"type": "kick", "t": 0.2, "dof": "L"}))
                talker.set_parameters([Parameter("law", value="modal")])
            ex.spin_once(timeout_sec=0.0)
        assert spin_until(ex, lambda: rec.n_written >= 300 + 1 + 1, 10.0), rec.n_written
        # read-only parameters are refused with a reason, flush period is changeable
        r = rec.set_parameters([Parameter("storage", value="mcap" if storage == "sqlite3"
                                          else "sqlite3")])[0]
        assert not r.successful and "fixed" in r.reason
        r = rec.set_parameters([Parameter("flush_period_s", value=-1.0)])[0]
        assert not r.successful and "> 0" in r.reason
        assert rec.set_parameters([Parameter("flush_period_s", value=0.5)])[0].successful
        rec.on_shutdown()
        assert rec.n_written == 302 and rec._write_error is None and rec.n_dropped == 0
        counts = dict(rec.counts)
    finally:
        shutdown_context(ex, [n for n in (talker, rec) if n is not None], None)
    assert (bag / "metadata.yaml").is_file()
    with BagReader(bag) as r:
        # what the recorder received per topic is exactly what the bag holds
        assert {t: i.count for t, i in r.topics.items()} == counts
        assert r.topics["/t/osem"].count == 300
        osem = [jointstate_to_array(m, OSEM_NAMES)[0] for _t, _ts, m in r.messages(["/t/osem"])]
        assert osem == [float(i) for i in range(300)]
        ev = [string_to_json(m) for _t, _ts, m in r.messages(["/t/events"])]
        assert ev == [{"type": "kick", "t": 0.2, "dof": "L"}]
        pe = [m for _t, _ts, m in r.messages(["/parameter_events"])
              if m.node == "/t/talker" and m.changed_parameters]
        assert pe and pe[0].changed_parameters[0].name == "law"
        assert pe[0].changed_parameters[0].value.string_value == "modal"


def test_bad_parameters_refused_at_start(tmp_path, ros_ctx):
    ctx = ros_ctx
    if True:
        with pytest.raises(ValueError, match="storage must be"):
            RecorderNode(context=ctx, parameter_overrides=[
                Parameter("bag_path", value=str(tmp_path / "x")), Parameter("storage", value="zip")])
        with pytest.raises(ValueError, match="unknown topic"):
            RecorderNode(context=ctx, parameter_overrides=[
                Parameter("bag_path", value=str(tmp_path / "y")), Parameter("topics", value=["nope"])])
        assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()
        (tmp_path / "z").mkdir()
        (tmp_path / "z" / "keep.txt").write_text("mine")
        with pytest.raises(BagError, match="exists already"):
            RecorderNode(context=ctx, parameter_overrides=[Parameter("bag_path", value=str(tmp_path / "z"))])
        assert (tmp_path / "z" / "keep.txt").read_text() == "mine"     # nothing overwritten


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, "twice"])
def test_console_script_stops_cleanly_on_signal(tmp_path, ros_ctx, ros_domain, sig):
    bag = tmp_path / "cli"
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain))
    exe = os.path.join(os.path.dirname(sys.executable), "quad-record")
    proc = subprocess.Popen([exe, "-o", str(bag), "--namespace", "/t", "--topics", "osem", "events"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ctx = ros_ctx
    ex = make_executor("events", context=ctx)
    talker = _Talker(ctx)
    ex.add_node(talker)
    try:
        assert spin_until(ex, lambda: talker.osem.get_subscription_count() > 0, 20.0), \
            "recorder did not subscribe"
        m = None
        for i in range(200):
            m = array_to_jointstate(np.full(6, float(i)), OSEM_NAMES, stamp_ns=i, msg=m)
            talker.osem.publish(m)
            time.sleep(0.002)
        spin_until(ex, lambda: False, 0.5)
        if sig == "twice":          # an impatient second Ctrl-C must not lose the bag
            proc.send_signal(signal.SIGINT)
            time.sleep(0.05)
            proc.send_signal(signal.SIGINT)
        else:
            proc.send_signal(sig)
        out, _ = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        shutdown_context(ex, [talker], None)
    assert proc.returncode == 0, out
    assert (bag / "metadata.yaml").is_file(), out
    with BagReader(bag) as r:
        assert r.problems == []
        assert r.topics["/t/osem"].count == 200


# ------------------------------------------------------------ offered QoS, compression

def _record_in_process(ctx, bag, storage, topics, body, compression=None):
    """Run a talker (osem, events, drive, wrench) and a recorder; ``body(ex, talker, rec)``
    publishes. Returns the recorder after its bag is closed."""
    ex = make_executor("events", context=ctx)
    talker = rec = None
    try:
        talker = _Talker(ctx).add_answers()
        prm = [Parameter("bag_path", value=str(bag)), Parameter("namespace", value="/t"),
               Parameter("topics", value=topics), Parameter("storage", value=storage),
               Parameter("flush_period_s", value=0.2)]
        if compression:
            prm.append(Parameter("compression", value=compression))
        rec = RecorderNode(context=ctx, parameter_overrides=prm)
        ex.add_node(talker)
        ex.add_node(rec)
        body(ex, talker, rec)
        rec.on_shutdown()
    finally:
        shutdown_context(ex, [n for n in (talker, rec) if n is not None], None)
    return rec


def _wait_discovered(ex, talker, rec, names):
    """Until the recorder's subscriptions are matched and its graph knows the talker's
    publishers (what it reads the offered QoS from): no race with the first message."""
    pubs = {"/t/osem": talker.osem, "/t/events": talker.events, "/t/drive": talker.drive,
            "/t/damping/wrench": talker.wrench}
    assert spin_until(ex, lambda: all(pubs[n].get_subscription_count() > 0 and
                                      rec.get_publishers_info_by_topic(n) for n in names), 20.0)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_offered_qos_recorded_per_topic(tmp_path, ros_ctx, storage):
    """Issue 13: each topic's offered_qos_profiles is its publishers' QoS (transient-local
    events, reliable volatile osem), in metadata.yaml and in the storage's own schema;
    metrics, which no one publishes, gets the recorder's subscription QoS, and the bag
    says which source each topic had. Discovery carries no history: a publisher's
    profile has history 'unknown' and depth 0, as rosbag2 records it."""
    import sqlite3
    import yaml
    bag = tmp_path / "q"

    def body(ex, talker, rec):
        _wait_discovered(ex, talker, rec, ["/t/osem", "/t/events"])
        talker.events.publish(json_to_string({"type": "kick", "t": 0.0}))
        for i in range(20):
            talker.osem.publish(array_to_jointstate(np.zeros(6), OSEM_NAMES, stamp_ns=i))
        assert spin_until(ex, lambda: rec.n_written >= 21, 10.0)

    rec = _record_in_process(ros_ctx, bag, storage, ["osem", "events", "metrics"], body)
    assert rec.qos_source == {"/t/osem": "publishers", "/t/events": "publishers",
                              "/t/supervisor/metrics": "subscription"}
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert yaml.safe_load(meta["custom_data"]["quad_record.offered_qos_source"]) == rec.qos_source
    offered = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
               for t in meta["topics_with_message_count"]}

    def policies(profiles):
        return [(q["reliability"], q["durability"], q["history"], q["depth"]) for q in profiles]
    assert policies(offered["/t/events"]) == [("reliable", "transient_local", "unknown", 0)]
    assert policies(offered["/t/osem"]) == [("reliable", "volatile", "unknown", 0)]
    assert policies(offered["/t/supervisor/metrics"]) == [
        ("reliable", "transient_local", "keep_last", 100)]
    if storage == "mcap":
        from mcap.reader import make_reader
        with open(bag / "q.mcap", "rb") as f:
            chans = make_reader(f).get_summary().channels.values()
            stored = {c.topic: c.metadata["offered_qos_profiles"] for c in chans}
    else:
        db = tmp_path / "db3"
        import zstandard
        with open(bag / "q.db3.zstd", "rb") as src, open(db, "wb") as dst:
            zstandard.ZstdDecompressor().copy_stream(src, dst)
        with sqlite3.connect(db) as c:
            stored = dict(c.execute("SELECT name, offered_qos_profiles FROM topics"))
    assert {t: yaml.safe_load(v) for t, v in stored.items()} == offered
    with BagReader(bag) as r:
        assert r.topics["/t/osem"].count == 20 and r.topics["/t/events"].count == 1
        assert r.topics["/t/supervisor/metrics"].count == 0
        assert r.compression == ("zstd" if storage == "mcap" else "zstd/file")


def test_compression_parameter(tmp_path, ros_ctx):
    """compression is read-only and checked at start (lz4 is MCAP only); 'none' and
    'lz4' give those MCAP chunks."""
    with pytest.raises(ValueError, match="compression must be one of"):
        RecorderNode(context=ros_ctx, parameter_overrides=[
            Parameter("bag_path", value=str(tmp_path / "x")), Parameter("compression", value="gz")])
    with pytest.raises(ValueError, match="zstd only"):
        RecorderNode(context=ros_ctx, parameter_overrides=[
            Parameter("bag_path", value=str(tmp_path / "y")), Parameter("storage", value="sqlite3"),
            Parameter("compression", value="lz4")])
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()
    for comp in ("none", "lz4"):
        def body(ex, talker, rec):
            r = rec.set_parameters([Parameter("compression", value="zstd")])[0]
            assert not r.successful and "fixed" in r.reason
            _wait_discovered(ex, talker, rec, ["/t/osem"])
            for i in range(10):
                talker.osem.publish(array_to_jointstate(np.zeros(6), OSEM_NAMES, stamp_ns=i))
            assert spin_until(ex, lambda: rec.n_written >= 10, 10.0)
        _record_in_process(ros_ctx, tmp_path / comp, "mcap", ["osem"], body, compression=comp)
        with BagReader(tmp_path / comp) as r:
            assert r.compression == comp and r.topics["/t/osem"].count == 10


# ------------------------------------------------------------ write errors (issue 14)

def _level(status):
    """A DiagnosticStatus level as an int (rclpy gives the byte field as bytes)."""
    lv = status.level
    return lv if isinstance(lv, int) else ord(lv)


def _failing_write(monkeypatch, after):
    """BagWriter.write raises ENOSPC from its ``after + 1``-th call on (a full disk)."""
    import errno
    from quad_msgs_tools import bag as bagmod
    real = bagmod.BagWriter.write
    calls = {"n": 0}

    def write(self, topic, t_ns, data):
        calls["n"] += 1
        if calls["n"] > after:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, topic, t_ns, data)
    monkeypatch.setattr(bagmod.BagWriter, "write", write)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_write_error_stops_the_recorder(tmp_path, ros_ctx, monkeypatch, storage):
    """A write error in the writer thread sets ``finished`` (run_nodes_main's loop ends),
    makes the exit code EXIT_WRITE_ERROR with a one-line reason, shows as ERROR on
    /diagnostics, and the bag is still closed with exactly what was written."""
    from diagnostic_msgs.msg import DiagnosticArray
    from quad_msgs_tools.recorder_node import EXIT_WRITE_ERROR
    _failing_write(monkeypatch, after=50)
    bag = tmp_path / "full"
    seen = []

    def body(ex, talker, rec):
        talker.create_subscription(DiagnosticArray, "/diagnostics",
                                   lambda m: seen.extend(s for s in m.status
                                                         if s.name.endswith("recorder")), 10)
        _wait_discovered(ex, talker, rec, ["/t/osem"])
        m = None
        for i in range(400):
            m = array_to_jointstate(np.full(6, float(i)), OSEM_NAMES, stamp_ns=i, msg=m)
            talker.osem.publish(m)
            ex.spin_once(timeout_sec=0.0)
            if rec.finished:
                break
        assert spin_until(ex, lambda: rec.finished, 10.0)
        assert spin_until(ex, lambda: any(_level(s) == 2 for s in seen), 10.0)
        assert rec.exit_code == EXIT_WRITE_ERROR

    rec = _record_in_process(ros_ctx, bag, storage, ["osem"], body)
    assert rec.exit_code == EXIT_WRITE_ERROR
    assert rec.write_error == ("writing /t/osem failed: OSError: [Errno 28] No space left on "
                               "device")
    assert "\n" not in rec.write_error
    assert rec.n_written == 50
    err = [s for s in seen if _level(s) == 2][0]
    assert err.message == rec.write_error
    with BagReader(bag) as r:                    # nothing claimed that is not in the bag
        assert r.problems == [] and r.topics["/t/osem"].count == 50
        vals = [jointstate_to_array(x, OSEM_NAMES)[0] for _t, _ts, x in r.messages()]
    assert vals == [float(i) for i in range(50)]


_FAILING_RECORDER = textwrap.dedent("""
    import errno, sys
    from quad_msgs_tools import bag
    real = bag.BagWriter.write
    n = [0]
    def write(self, *a):
        n[0] += 1
        if n[0] > 50:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, *a)
    bag.BagWriter.write = write        # the fault: a disk that fills up after 50 messages
    from quad_msgs_tools.recorder_node import main
    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.slow
def test_console_script_exits_non_zero_on_write_error(tmp_path, ros_ctx, ros_domain):
    """quad-record stops by itself on a write error: exit code 3, the reason as the last
    line on stderr (what bring-up's process monitor sees)."""
    bag = tmp_path / "cli"
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain))
    proc = subprocess.Popen([sys.executable, "-c", _FAILING_RECORDER, "-o", str(bag),
                             "--namespace", "/t", "--topics", "osem"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ex = make_executor("events", context=ros_ctx)
    talker = _Talker(ros_ctx)
    ex.add_node(talker)
    try:
        assert spin_until(ex, lambda: talker.osem.get_subscription_count() > 0, 20.0)
        m = None
        deadline = time.monotonic() + 60.0
        i = 0
        while proc.poll() is None and time.monotonic() < deadline:
            m = array_to_jointstate(np.full(6, float(i)), OSEM_NAMES, stamp_ns=i, msg=m)
            talker.osem.publish(m)
            i += 1
            spin_until(ex, lambda: False, 0.002)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        shutdown_context(ex, [talker], None)
    assert proc.returncode == 3, err
    assert err.strip().splitlines()[-1] == (
        "[quad-record] recording failed: writing /t/osem failed: OSError: [Errno 28] No "
        "space left on device"), err
    assert "recording failed, stopping" in err            # the node logger's error
    with BagReader(bag) as r:
        assert r.topics["/t/osem"].count == 50


# ------------------------------------------------- end to end: count per topic, both storages

@pytest.mark.slow
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_console_script_records_every_message(tmp_path, ros_ctx, ros_domain, storage):
    """Issue 14, "recording loses nothing it claims to have written": quad-record as a
    process (default compression), four topics; per topic the bag holds exactly what was
    published, in order. The stop comes once the recorder's own /diagnostics count every
    message as received. A gap left in the wrench stamps on purpose is counted as
    missing samples on /diagnostics."""
    from diagnostic_msgs.msg import DiagnosticArray
    from quad_msgs_tools.messages import diagnostic_values, wrench_to_array
    bag = tmp_path / "e2e"
    n = 600
    skip = set(range(300, 310))                  # wrench samples never published
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain))
    exe = os.path.join(os.path.dirname(sys.executable), "quad-record")
    proc = subprocess.Popen([exe, "-o", str(bag), "--namespace", "/t", "--storage", storage,
                             "--topics", "osem", "drive", "wrench", "events"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ex = make_executor("events", context=ros_ctx)
    talker = _Talker(ros_ctx, depth=2 * n).add_answers(depth=2 * n)
    diag = {}
    talker.create_subscription(
        DiagnosticArray, "/diagnostics",
        lambda m: diag.update({s.name: diagnostic_values(s)[0] for s in m.status
                               if s.name.endswith("recorder")}), 10)
    ex.add_node(talker)
    published = {"/t/osem": n, "/t/drive": n, "/t/damping/wrench": n - len(skip), "/t/events": 3}
    try:
        assert spin_until(ex, lambda: talker.osem.get_subscription_count() > 0
                          and talker.drive.get_subscription_count() > 0
                          and talker.wrench.get_subscription_count() > 0
                          and talker.events.get_subscription_count() > 0, 30.0)
        m = d = None
        for i in range(n):
            ns = i * 1_953_125
            m = array_to_jointstate(np.full(6, float(i)), OSEM_NAMES, stamp_ns=ns, msg=m)
            d = array_to_jointstate(np.full(6, -float(i)), OSEM_NAMES, field="effort",
                                    stamp_ns=ns, msg=d)
            talker.osem.publish(m)
            talker.drive.publish(d)
            if i not in skip:
                talker.wrench.publish(array_to_wrench(np.full(6, float(i)), stamp_ns=ns))
            if i % 200 == 0:
                talker.events.publish(json_to_string({"type": "kick", "t": i}))
            ex.spin_once(timeout_sec=0.0)

        def all_received():
            v = next(iter(diag.values()), {})
            return all(int(v.get(f"count {t}", -1)) == k for t, k in published.items())
        assert spin_until(ex, all_received, 30.0), diag
        v = next(iter(diag.values()))
        assert int(v["missing /t/damping/wrench"]) == len(skip)
        assert int(v["missing /t/osem"]) == 0 and int(v["missing /t/drive"]) == 0
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
        shutdown_context(ex, [talker], None)
    assert proc.returncode == 0, out
    with BagReader(bag) as r:
        assert r.problems == []
        assert r.compression == ("zstd" if storage == "mcap" else "zstd/file")
        assert {t: i.count for t, i in r.topics.items()} == published
        osem = [jointstate_to_array(x, OSEM_NAMES)[0] for _t, _ts, x in r.messages(["/t/osem"])]
        drive = [jointstate_to_array(x, OSEM_NAMES, "effort")[0]
                 for _t, _ts, x in r.messages(["/t/drive"])]
        wrench = [wrench_to_array(x)[0] for _t, _ts, x in r.messages(["/t/damping/wrench"])]
    assert osem == [float(i) for i in range(n)]
    assert drive == [-float(i) for i in range(n)]
    assert wrench == [float(i) for i in range(n) if i not in skip]


def test_stamp_gap_counter():
    from quad_msgs_tools.recorder_node import StampGapCounter, header_stamp_ns
    g = StampGapCounter()
    step = 1_953_125
    for k in [0, 1, 2, 3, 7, 8, 8, 9, 12]:       # 4..6 and 10..11 missing, 8 answered twice
        g.add(k * step)
    assert (g.missing, g.gaps, g.last_gap) == (5, 2, (9 * step, 12 * step))
    g.add(0)                                      # a replay that loops: no gap
    g.add(step)
    assert g.missing == 5
    dec = StampGapCounter()                       # a decimated stream has its own step
    for k in range(0, 64, 8):
        dec.add(k * step)
    assert dec.missing == 0
    dec.add(72 * step)                            # 64 missing
    assert dec.missing == 1
    from rclpy.serialization import serialize_message
    raw = serialize_message(array_to_jointstate(np.zeros(6), OSEM_NAMES, stamp_ns=12_345_678_901))
    assert header_stamp_ns(raw) == 12_345_678_901
    assert header_stamp_ns(serialize_message(array_to_wrench(np.zeros(6), stamp_ns=5))) == 5
    assert header_stamp_ns(b"\x00\x01") is None
