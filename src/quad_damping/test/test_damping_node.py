"""The damping node with real rclpy nodes in one process, over a small fake law stack.

The fake stack has the interface the node drives (prepare / switch / step / reset /
euler_output) and a closed form (drive = -k y, k cross-faded linearly), so message
handling, bad input, stale data, limits and parameter validation are tested here on
their own; the real laws are exercised by the ROS integration tests.
"""

import json
import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_runtime import event_qos, sample_qos
from quad_msgs_tools.ros_testing import RosHarness
from quad_damping.control import LAW_NAMES, ControllerError
from quad_damping.nodes.damping_node import DampingNode

pytestmark = pytest.mark.ros

FS = 256.0
LAW_GAIN = {name: (0.0 if name == "off" else 1.0 + i) for i, name in enumerate(LAW_NAMES)}
GAIN_STATES = {"damping": 1.0, "low_noise": 0.25}


class FakeSwitcher:
    def __init__(self):
        self.k = np.zeros(6)
        self._from = self._to = self.k
        self._n = self._i = 0
        self.euler_output = np.zeros(6)
        self.resets = 0

    def prepare(self, law, gain_state, gains):
        if gain_state not in GAIN_STATES:
            raise ControllerError(f"unknown gain_state {gain_state!r}")
        return (law, gain_state, dict(gains))

    def switch(self, request, ramp_time_s):
        law, gain_state, gains = request
        target = LAW_GAIN[law] * GAIN_STATES[gain_state] * np.array(
            [gains[d] for d in "LTVRPY"])
        self._from, self._to = self.current(), target
        self._n, self._i = int(round(ramp_time_s * FS)), 0

    def current(self):
        if self._n == 0 or self._i >= self._n:
            return np.array(self._to, dtype=float)
        f = self._i / self._n
        return (1 - f) * self._from + f * self._to

    def step(self, y):
        k = self.current()
        self._i += 1
        self.euler_output = -k * y
        return -k * y

    def reset(self):
        self.resets += 1


class Rig:
    def __init__(self, h, **params):
        base = dict(sample_rate_hz=FS, control_law="simple", ramp_time_s=0.0,
                    output_limit_n=1.0, stale_timeout_s=0.3)
        base.update(params)
        self.h = h
        self.sw = FakeSwitcher()
        self.node = h.add(DampingNode(switcher=self.sw, context=h.context, namespace="/quad",
                                      parameter_overrides=[Parameter(k, value=v)
                                                           for k, v in base.items()]))
        self.io = h.node("io", namespace="/quad")
        self.pub = self.io.create_publisher(JointState, "osem", sample_qos())
        self.drives, self.wrenches, self.events, self.diags = [], [], [], []
        self.io.create_subscription(JointState, "drive", self.drives.append, sample_qos())
        self.io.create_subscription(WrenchStamped, "damping/wrench", self.wrenches.append,
                                    sample_qos())
        self.io.create_subscription(String, "events", self.events.append, event_qos())
        self.io.create_subscription(DiagnosticArray, "/diagnostics", self.diags.append, 10)
        assert h.spin_until(lambda: self.pub.get_subscription_count() > 0
                            and self.node.pub_drive.get_subscription_count() > 0, 10)
        self.k = 0

    def send(self, y=None, names=OSEM_NAMES, stamp_k=None, values=None):
        k = self.k if stamp_k is None else stamp_k
        msg = JointState()
        msg.name = list(names)
        msg.position = list(values) if values is not None else list(map(float, y))
        qm.ns_to_stamp(round(k * 1e9 / FS), msg.header.stamp)
        self.pub.publish(msg)
        self.k = max(self.k, k) + 1

    def wait_drives(self, n, timeout=5.0):
        assert self.h.spin_until(lambda: len(self.drives) >= n, timeout), \
            f"{len(self.drives)} drives of {n}"

    def drive_array(self):
        return np.array([qm.jointstate_to_array(m, OSEM_NAMES, "effort") for m in self.drives])


def test_drive_answers_each_sample_with_its_stamp():
    with RosHarness() as h:
        rig = Rig(h)
        ys = np.random.default_rng(0).uniform(-0.1, 0.1, (20, 6))
        for y in ys:
            rig.send(y)
        rig.wait_drives(20)
        np.testing.assert_allclose(rig.drive_array(), -LAW_GAIN["simple"] * ys, rtol=1e-15)
        assert [qm.stamp_to_ns(m.header.stamp) for m in rig.drives] == \
            [round(k * 1e9 / FS) for k in range(20)]
        h.spin_until(lambda: len(rig.wrenches) >= 20, 2)
        np.testing.assert_allclose(qm.wrench_to_array(rig.wrenches[-1]),
                                   -LAW_GAIN["simple"] * ys[-1])


def test_a_scheduled_switch_lands_on_its_sample():
    """law_schedule switches at the first sample stamped at or after T, whatever the
    wall-clock latency (in lockstep a parameter set lands after the service's wall
    latency times the run speed: bring-up saw 0.8-1.5 s late switches)."""
    t_switch = 10 / FS                          # sample 10
    with RosHarness() as h:
        rig = Rig(h, law_schedule=f"{t_switch!r}:velocity,{t_switch!r}:modal")
        ys = np.full((20, 6), 1e-3)
        for y in ys:
            rig.send(y)
        rig.wait_drives(20)
        u = rig.drive_array()[:, 0]
        np.testing.assert_array_equal(u[:10], -LAW_GAIN["simple"] * 1e-3)
        np.testing.assert_array_equal(u[10:], -LAW_GAIN["modal"] * 1e-3)   # both due: last wins
        assert h.spin_until(lambda: len([e for e in rig.events if "scheduled" in e.data]) >= 2, 2)
        ev = [json.loads(e.data) for e in rig.events if "scheduled_switch" in e.data]
        assert [(e["law"], e["ok"], e["t"]) for e in ev] == [("velocity", True, t_switch),
                                                             ("modal", True, t_switch)]
        assert rig.node.get_parameter("control_law").value == "modal"


def test_a_bad_schedule_stops_the_node_with_the_reason():
    with RosHarness() as h, pytest.raises(ValueError, match="unknown law 'pid'"):
        Rig(h, law_schedule="5:pid")


def test_wrench_decimation_thins_only_the_wrench():
    with RosHarness() as h:
        rig = Rig(h, wrench_decimation=4)
        ys = np.random.default_rng(1).uniform(-0.1, 0.1, (12, 6))
        for y in ys:
            rig.send(y)
        rig.wait_drives(12)
        h.spin_until(lambda: len(rig.wrenches) >= 3, 2)
        h.spin_for(0.2)
        # every sample answered; the wrench of every 4th answered sample (the 4th, 8th, 12th)
        assert [qm.stamp_to_ns(m.header.stamp) for m in rig.wrenches] == \
            [round(k * 1e9 / FS) for k in (3, 7, 11)]
        np.testing.assert_allclose(qm.wrench_to_array(rig.wrenches[-1]),
                                   -LAW_GAIN["simple"] * ys[-1])
    with RosHarness() as h:
        with pytest.raises(ValueError, match="wrench_decimation"):
            DampingNode(switcher=FakeSwitcher(), context=h.context,
                        parameter_overrides=[Parameter("wrench_decimation", value=0)])


def test_bytes_that_are_no_jointstate_are_counted_and_not_answered():
    with RosHarness() as h:
        rig = Rig(h)
        rig.send(np.full(6, 0.01))
        rig.wait_drives(1)
        rig.pub.publish(b"\x00\x01\x00\x00\x07")      # raw bytes, no JointState
        rig.send(np.full(6, 0.02))
        rig.wait_drives(2)
        h.spin_for(0.2)
        assert len(rig.drives) == 2
        assert rig.node.guard.counts["malformed"] == 1
        assert "osem unreadable" in rig.node.last_issue[1]


def test_bad_input_never_crashes_nor_yields_bad_drives():
    with RosHarness() as h:
        rig = Rig(h, output_limit_n=0.05)
        good = np.full(6, 0.01)
        rig.send(good)
        nan = good.copy(); nan[2] = np.nan
        inf = good.copy(); inf[0] = -np.inf
        rig.send(nan)
        rig.send(inf)
        rig.send(values=[0.01] * 5)                                   # wrong length
        rig.send(good, names=["F1", "F2", "F3", "LF", "RT", "XX"])    # unknown name
        rig.send(good, names=OSEM_NAMES[:5], values=[0.01] * 5)       # missing name
        rig.send(np.full(6, 10.0))                                    # saturating
        rig.send(good, stamp_k=2)                                     # out of order
        rig.send(good, stamp_k=6)                                     # duplicate stamp
        rig.wait_drives(7)
        h.spin_for(0.2)
        U = rig.drive_array()
        assert U.shape == (7, 6)                  # the two out-of-order samples: no drive
        assert np.all(np.isfinite(U)) and np.all(np.abs(U) <= 0.05)
        # non-finite channels held their last good value: same drive as the good sample
        np.testing.assert_allclose(U[1], U[0])
        np.testing.assert_allclose(U[2], U[0])
        np.testing.assert_allclose(U[6], -0.05)   # clipped at the limit
        c = rig.node.guard.counts
        assert c["nonfinite_input"] == 2 and c["malformed"] == 3
        assert c["out_of_order"] == 2 and c["saturated"] == 1
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: any(d.status[0].level == b"\x01" for d in rig.diags), 2)
        warn = [d.status[0] for d in rig.diags if d.status[0].level == b"\x01"][-1]
        values, level = qm.diagnostic_values(warn)
        assert "out_of_order" in warn.message and "saturated" in warn.message
        assert values["out_of_order"] == "2" and values["malformed"] == "3"


def test_stale_input_ramps_drives_to_zero_and_says_why():
    with RosHarness() as h:
        rig = Rig(h, stale_timeout_s=0.2, ramp_time_s=0.5, output_limit_n=10.0)
        for _ in range(5):
            rig.send(np.full(6, 1.0))
        rig.wait_drives(5)
        assert h.spin_until(lambda: rig.node.guard.stale, 3.0)
        h.spin_for(1.0)
        U = rig.drive_array()
        tail = U[5:]
        assert len(tail) >= 3
        assert np.all(np.isfinite(tail)) and np.all(np.abs(tail) <= LAW_GAIN["simple"] + 1e-12)
        mags = np.abs(tail[:, 0])
        assert np.all(np.diff(mags) <= 1e-12)     # monotone ramp down
        assert mags[-1] == 0.0
        stale = [d.status[0] for d in rig.diags if "stale" in d.status[0].message]
        assert stale and stale[0].level == b"\x01" and "no osem" in stale[0].message
        # data resumes: the law is reset and drives answer again (wait for the answer to
        # that sample: the stale timer keeps publishing zero drives until it is processed)
        k = rig.k
        rig.send(np.full(6, 1.0))
        assert h.spin_until(lambda: any(qm.stamp_to_ns(m.header.stamp) == round(k * 1e9 / FS)
                                        for m in rig.drives), 5.0)
        assert not rig.node.guard.stale and rig.sw.resets >= 2


@pytest.mark.parametrize("name, value, match", [
    ("control_law", "pid", "unknown control_law"),
    ("ramp_time_s", -1.0, "ramp_time_s"),
    ("ramp_time_s", math.inf, "ramp_time_s"),
    ("gain.P", math.nan, "gain.P"),
    ("gain.L", -2.0, "gain.L"),
    ("gain.L", 1e308, "gain.L must be a number in [0, 100]"),   # used to overflow the bank
    ("output_limit_n", 0.0, "output_limit_n"),
    ("stale_timeout_s", -0.1, "stale_timeout_s"),
    ("gain_state", "turbo", "unknown gain_state"),
])
def test_invalid_parameters_rejected_and_nothing_changes(name, value, match):
    with RosHarness() as h:
        rig = Rig(h)
        before = {n: rig.node.get_parameter(n).value
                  for n in ("control_law", "gain_state", "ramp_time_s", "gain.P", "gain.L",
                            "output_limit_n", "stale_timeout_s")}
        (res,) = rig.node.set_parameters([Parameter(name, value=value)])
        assert not res.successful and match in res.reason
        after = {n: rig.node.get_parameter(n).value for n in before}
        assert after == before
        rig.send(np.full(6, 0.1))
        rig.wait_drives(1)
        np.testing.assert_allclose(rig.drive_array()[0], -LAW_GAIN["simple"] * 0.1)
        assert rig.node.switches == 0


def test_read_only_parameters_cannot_change():
    with RosHarness() as h:
        rig = Rig(h)
        (res,) = rig.node.set_parameters([Parameter("sample_rate_hz", value=512.0)])
        assert not res.successful


def test_switches_ramp_and_publish_events():
    with RosHarness() as h:
        rig = Rig(h, ramp_time_s=10 / FS, output_limit_n=100.0)
        (res,) = rig.node.set_parameters([Parameter("control_law", value="modal")])
        assert res.successful
        (res,) = rig.node.set_parameters([Parameter("gain_state", value="low_noise")])
        assert res.successful
        (res,) = rig.node.set_parameters([Parameter("damping_enabled", value=False)])
        assert res.successful
        for _ in range(30):
            rig.send(np.ones(6))
        rig.wait_drives(30)
        U = rig.drive_array()[:, 0]
        assert abs(U[-1]) < 1e-15                    # disabled: faded to zero
        assert np.max(np.abs(np.diff(U))) < 0.2 * LAW_GAIN["modal"]   # no step
        assert h.spin_until(lambda: len(rig.events) >= 3, 2)
        ev = [json.loads(m.data) for m in rig.events]
        assert [e["type"] for e in ev] == ["law_switch", "gain_state", "damping_enabled"]
        assert ev[0]["from"] == "simple" and ev[0]["to"] == "modal"
