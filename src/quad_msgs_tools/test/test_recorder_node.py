"""quad-record: in-process recording, bad parameters, and the console script stopped by SIGINT."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools.bag import BagError, BagReader
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.messages import array_to_jointstate, json_to_string, jointstate_to_array, string_to_json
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
    def __init__(self, context):
        super().__init__("talker", namespace="/t", context=context)
        qos = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
        ev_qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.osem = self.create_publisher(JointState, "osem", qos)
        self.events = self.create_publisher(String, "events", ev_qos)
        self.declare_parameter("law", "velocity")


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
    finally:
        shutdown_context(ex, [n for n in (talker, rec) if n is not None], None)
    assert (bag / "metadata.yaml").is_file()
    with BagReader(bag) as r:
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
