"""node_runtime.SampleIntake: block-wise intake delivers every message, in order, with its
receive time; the per-message way is an ordinary subscription; names resolve alike."""

import time

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from quad_msgs_tools import messages as qm
from quad_msgs_tools.node_runtime import SampleIntake, sample_qos
from quad_msgs_tools.ros_testing import RosHarness

pytestmark = [pytest.mark.ros]
NAMES = ["F1", "F2", "F3", "LF", "RT", "SD"]


def _stamp(raw):
    ns, _y, _ = qm.JointStateReader(NAMES, "position").decode(raw)
    return ns


def _publish(h, pub, n, k0=0):
    for k in range(k0, k0 + n):
        pub.publish(qm.array_to_jointstate(np.full(6, float(k)), NAMES, "position",
                                           stamp_ns=k * 1_000_000))
        if k % 50 == 49:
            h.spin_for(0.001)


@pytest.mark.parametrize("period", [0.02, None])
def test_every_message_arrives_in_order(period):
    with RosHarness() as h:
        node = h.node("observer", namespace="/quad")
        got = []
        intake = SampleIntake(node, period)
        assert intake.drained == (period is not None)
        sub = intake.subscribe(JointState, "osem", lambda raw, rx: got.append((raw, rx)),
                               sample_qos(5000))
        assert sub.topic_name == "/quad/osem"
        io = h.node("io", namespace="/quad")
        pub = io.create_publisher(JointState, "osem", sample_qos(5000))
        assert h.spin_until(lambda: pub.get_subscription_count() > 0, 10)
        t0 = time.time_ns()
        _publish(h, pub, 2000)
        assert h.spin_until(lambda: len(got) == 2000, 20), len(got)
        t1 = time.time_ns()
        assert [_stamp(r) for r, _ in got] == [k * 1_000_000 for k in range(2000)]
        rx = [r for _, r in got]
        if period is None:
            assert rx == [None] * 2000
        else:
            # the middleware's receive time, on the system clock, in arrival order
            assert all(t0 <= r <= t1 for r in rx) and rx == sorted(rx)
            # the subscription is not the owning node's (no executor wake-up per message)
            assert sub not in list(node.subscriptions)
        intake.destroy()
        intake.destroy()                       # idempotent


def test_a_drained_intake_takes_what_waits_only_when_asked():
    with RosHarness() as h:
        node = h.node("observer", namespace="/quad")
        got = []
        intake = SampleIntake(node, 10.0)       # the timer will not fire in this test
        intake.subscribe(JointState, "osem", lambda raw, rx: got.append(raw), sample_qos(5000))
        io = h.node("io", namespace="/quad")
        pub = io.create_publisher(JointState, "osem", sample_qos(5000))
        assert h.spin_until(lambda: pub.get_subscription_count() > 0, 10)
        _publish(h, pub, 300)
        h.spin_for(0.3)
        assert got == []                        # waiting in the reader's history
        n = 0
        t_end = time.monotonic() + 10
        while n < 300 and time.monotonic() < t_end:
            n += intake.drain()
            h.spin_for(0.01)
        assert n == 300 and [_stamp(r) for r in got] == [k * 1_000_000 for k in range(300)]
        assert intake.drain() == 0
        intake.destroy()


def test_remapped_names_resolve_on_the_owning_node():
    with RosHarness() as h:
        node = h.node("observer", namespace="/quad", cli_args=["--ros-args", "-r",
                                                                 "osem:=/lab/osem_raw"])
        intake = SampleIntake(node, 0.02)
        sub = intake.subscribe(JointState, "osem", lambda raw, rx: None, sample_qos())
        assert sub.topic_name == "/lab/osem_raw"
        intake.destroy()


def test_a_bad_period_is_refused():
    with RosHarness() as h:
        node = h.node("observer")
        for bad in (0.0, -1.0, float("nan")):
            with pytest.raises(ValueError, match="intake period"):
                SampleIntake(node, bad)
