"""quad-replay: lockstep against an echoing controller, timed pacing, looping, bad input."""

import time

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from quad_msgs_tools.bag import BagReader
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.messages import array_to_jointstate, jointstate_to_array, stamp_to_ns
from quad_msgs_tools.node_runtime import make_executor, spin_until
from quad_msgs_tools.replay_node import ReplayNode
from quad_msgs_tools.synth import synth_run

pytestmark = pytest.mark.ros
FS, DUR = 64.0, 3.0


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    p = tmp_path_factory.mktemp("replay") / "osem"
    synth_run(p, duration_s=DUR, fs=FS, roles=("osem", "events"), kicks=((0.5, "L", 1e-6),),
              noise=1e-9, states=(), law_switches=(), gain_changes=())
    with BagReader(p) as r:
        ref = [(stamp_to_ns(m.header.stamp), jointstate_to_array(m, OSEM_NAMES))
               for _t, _ts, m in r.messages(["/quad/osem"])]
    return p, ref


class _Controller(Node):
    """Echoes every osem sample as a drive with the same stamp (if ``echo``)."""

    def __init__(self, context, echo=True):
        super().__init__("ctrl", context=context)
        qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        self.got = []
        self.t_first = None
        self.echo = echo
        self.pub = self.create_publisher(JointState, "/quad/drive", qos)
        self.create_subscription(JointState, "/quad/osem", self._cb, qos)
        self._m = None

    def _cb(self, m):
        if self.t_first is None:
            self.t_first = time.monotonic()
        self.got.append((stamp_to_ns(m.header.stamp), jointstate_to_array(m, OSEM_NAMES)))
        if self.echo:
            self._m = array_to_jointstate(np.zeros(6), OSEM_NAMES, field="effort", msg=self._m)
            self._m.header.stamp = m.header.stamp
            self.pub.publish(self._m)


def _run(ctx, bag_path, until, timeout, echo=True, **params):
    ex = make_executor("events", context=ctx)
    ctrl = _Controller(ctx, echo=echo)
    rp = ReplayNode(context=ctx, parameter_overrides=[
        Parameter("bag_path", value=str(bag_path))] + [Parameter(k, value=v) for k, v in params.items()])
    ex.add_node(ctrl)
    ex.add_node(rp)
    try:
        spin_until(ex, lambda: until(rp, ctrl), timeout, step_s=0.001)
        spin_until(ex, lambda: False, 0.2, step_s=0.01)     # let the last samples arrive
        return rp, ctrl, time.monotonic()
    finally:
        rp.on_shutdown()
        for n in (ctrl, rp):
            ex.remove_node(n)
            n.destroy_node()
        ex.shutdown()


def test_lockstep_replays_every_sample_in_order(ros_ctx, bag):
    p, ref = bag
    rp, ctrl, _ = _run(ros_ctx, p, lambda r, c: r.finished, 30.0, mode="lockstep")
    assert rp.finished and rp.n_timeouts == 0
    assert len(ctrl.got) == len(ref) == int(DUR * FS)
    assert [s for s, _ in ctrl.got] == [s for s, _ in ref]
    np.testing.assert_array_equal(np.array([v for _, v in ctrl.got]), np.array([v for _, v in ref]))


def test_lockstep_times_out_without_controller_and_loops(ros_ctx, bag):
    p, ref = bag
    n = len(ref)
    rp, ctrl, _ = _run(ros_ctx, p, lambda r, c: r.n_published >= n + 10, 30.0, echo=False,
                       mode="lockstep", lockstep_timeout_s=0.002, loop=True)
    assert rp.n_loops >= 1 and rp.n_timeouts >= n and not rp.finished
    stamps = [s for s, _ in ctrl.got]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))          # time keeps increasing
    dt = ref[1][0] - ref[0][0]
    assert stamps[n] == ref[-1][0] + dt                             # one sample after the end
    np.testing.assert_array_equal(ctrl.got[n][1], ref[0][1])


def test_timed_mode_follows_recorded_timing(ros_ctx, bag):
    p, ref = bag
    rate = 3.0
    t0 = time.monotonic()
    rp, ctrl, t_end = _run(ros_ctx, p, lambda r, c: r.finished, 30.0, mode="timed", rate=rate)
    assert rp.finished and len(ctrl.got) == len(ref)
    span = (ctrl.t_first or t0)
    wall = t_end - 0.2 - span
    expect = (ref[-1][0] - ref[0][0]) * 1e-9 / rate
    assert expect * 0.9 < wall < expect + 1.5


def test_bad_input(ros_ctx, tmp_path, bag):
    with pytest.raises(ValueError, match="bag_path is required"):
        ReplayNode(context=ros_ctx)
    with pytest.raises(ValueError, match="cannot replay"):
        ReplayNode(context=ros_ctx, parameter_overrides=[Parameter("bag_path", value=str(tmp_path / "no"))])
    with pytest.raises(ValueError, match="mode must be"):
        ReplayNode(context=ros_ctx, parameter_overrides=[Parameter("bag_path", value=str(bag[0])),
                                                         Parameter("mode", value="fast")])
    with pytest.raises(ValueError, match="rate must be > 0"):
        ReplayNode(context=ros_ctx, parameter_overrides=[Parameter("bag_path", value=str(bag[0])),
                                                         Parameter("rate", value=0.0)])
    q = tmp_path / "noosem"
    synth_run(q, duration_s=1.0, roles=("events",), states=(), law_switches=(), gain_changes=())
    with pytest.raises(ValueError, match="no \\*/osem JointState topic"):
        ReplayNode(context=ros_ctx, parameter_overrides=[Parameter("bag_path", value=str(q))])
