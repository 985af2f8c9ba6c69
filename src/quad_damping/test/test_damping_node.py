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
from rclpy.exceptions import InvalidParameterValueException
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
        # readings of order 0.1 and stamps sent faster than their rate: the plausibility
        # range and the stamp window are opened (their own tests close them)
        base = dict(sample_rate_hz=FS, control_law="simple", ramp_time_s=0.0,
                    output_limit_n=1.0, stale_timeout_s=0.3, osem_range_m=1.0,
                    stamp_window_s=86400.0)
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
        # refused by the descriptor's range (rclpy's InvalidParameterValueException),
        # naming the parameter
        with pytest.raises((ValueError, InvalidParameterValueException), match="wrench_decimation"):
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
        rig.send(np.full(6, 0.9))                                     # saturating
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
    ("gain.L", 1e308, "gain.L out of range"),    # used to overflow the bank; the descriptor's range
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
        assert h.spin_until(lambda: len(rig.events) >= 5, 2)
        ev = [json.loads(m.data) for m in rig.events]
        # autostart's two transitions, then the three changes
        assert [e["type"] for e in ev] == ["lifecycle", "lifecycle", "law_switch",
                                          "gain_state", "damping_enabled"]
        assert [e["state"] for e in ev[:2]] == ["inactive", "active"]
        ev = ev[2:]
        assert ev[0]["from"] == "simple" and ev[0]["to"] == "modal"


# --------------------------------------------------- issue 14: stamps, range, liveness
def _send_stamp(rig, sec, nanosec=0, y=None):
    msg = JointState()
    msg.name = list(OSEM_NAMES)
    msg.position = [0.0] * 6 if y is None else list(map(float, y))
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(sec), int(nanosec)
    rig.pub.publish(msg)


def _answered(rig):
    return {qm.stamp_to_ns(m.header.stamp) for m in rig.drives}


@pytest.mark.parametrize("first", [False, True])
@pytest.mark.parametrize("sec", [2**31 - 1, -1, 86400])
def test_wild_stamps_neither_kill_the_node_nor_silence_it(sec, first):
    # The issue's cases: a stamp at the last second a ROS time holds (the node used to die
    # extrapolating it), a negative one as the first sample (died at once), one a day
    # ahead (no later sample was answered again). As the first sample, a wild stamp that
    # a ROS time can hold is all the node has to judge by: it answers it, drops the true
    # stream as out of step, goes stale and takes the stream up again.
    with RosHarness() as h:
        rig = Rig(h, stamp_window_s=10.0, osem_range_m=1e-3, stale_timeout_s=0.3)
        if not first:
            for _ in range(50):
                rig.send(np.zeros(6))
            rig.wait_drives(50)
        _send_stamp(rig, sec)
        k0 = rig.k
        for _ in range(200):
            rig.send(np.zeros(6))
        want = {round(k * 1e9 / FS) for k in range(k0, k0 + 200)}
        c = rig.node.guard.counts
        if first and sec >= 0:
            # the true stream is out of step with the wild first stamp: dropped, until the
            # stale timeout has made the node forget that stamp; the next stream is answered
            assert h.spin_until(lambda: c["stamp_window"] == 200, 5.0)
            assert h.spin_until(lambda: rig.node.guard.stale, 5.0)
            k1 = rig.k
            for _ in range(200):
                rig.send(np.zeros(6))
            want = {round(k * 1e9 / FS) for k in range(k1, k1 + 200)}
        assert h.spin_until(lambda: want <= _answered(rig), 10.0), \
            f"{len(want - _answered(rig))} of {len(want)} samples unanswered"
        assert c["bad_stamp"] == (sec < 0) and c["stamp_window"] == \
            (200 if first and sec >= 0 else int(sec >= 0))
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: rig.diags and any(
            "stamp" in d.status[0].message or "stale" in d.status[0].message
            for d in rig.diags), 3.0)


def test_a_wild_reading_is_held_and_does_not_hold_the_drive_at_its_limit():
    # One 1e30 reading in a stream held the drive at the limit for 22 s (F1 only: 16 s).
    with RosHarness() as h:
        rig = Rig(h, osem_range_m=1e-3, output_limit_n=0.05)
        good = np.full(6, 1e-4)
        for k in range(10):
            y = good.copy()
            if k == 5:
                y[0] = 1e30
            rig.send(y)
        rig.wait_drives(10)
        U = rig.drive_array()
        np.testing.assert_allclose(U, -LAW_GAIN["simple"] * np.tile(good, (10, 1)))
        assert rig.node.guard.counts["implausible_input"] == 1
        assert rig.node.guard.counts["saturated"] == 0
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: any("osem_range_m" in d.status[0].message and "F1" in
                                        d.status[0].message for d in rig.diags), 3.0)


def test_a_burst_and_a_gap_are_counted_on_diagnostics():
    with RosHarness() as h:
        rig = Rig(h)
        rig.send(np.zeros(6))
        rig.send(np.zeros(6), stamp_k=10)       # samples 1..9 missing
        rig.wait_drives(2)
        assert rig.node.guard.counts["input_gap"] == 9
        # then a burst of 400 samples stamped at 20 kHz: one taken per half period
        # (every 40th burst sample, 0.512 periods apart: no gap counted), 390 dropped
        t0_ns = round(10 * 1e9 / FS)
        for j in range(1, 401):
            ns = t0_ns + round(j * 1e9 / 20000.0)
            _send_stamp(rig, ns // 10**9, ns % 10**9, np.zeros(6))
        assert h.spin_until(lambda: rig.node.guard.counts["off_rate"] +
                            len(rig.drives) >= 402, 10.0)
        assert len(rig.drives) == 12 and rig.node.guard.counts["off_rate"] == 390
        assert rig.node.guard.counts["input_gap"] == 9
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: any(
            {(kv.key, kv.value) for kv in d.status[0].values} >=
            {("off_rate", "390"), ("input_gap", "9")} for d in rig.diags), 3.0)


def test_a_stopped_node_clock_is_noticed_on_the_wall_clock():
    # use_sim_time with no /clock: the node clock stands still, as in a lockstep run whose
    # simulator died. The drive must still ramp to zero, after stale_wall_timeout_s.
    with RosHarness() as h:
        rig = Rig(h, use_sim_time=True, stale_wall_timeout_s=0.5, ramp_time_s=0.0,
                  disable_ramp_time_s=0.0)
        rig.send(np.full(6, 0.1))
        rig.wait_drives(1)
        assert h.spin_until(lambda: rig.node.guard.stale, 5.0)
        assert rig.node.guard.stale_cause == "wall clock"
        assert h.spin_until(lambda: np.all(rig.drive_array()[-1] == 0.0), 3.0)
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: any("wall" in d.status[0].message for d in rig.diags), 3.0)


def test_the_wall_clock_watchdog_is_a_runtime_setting():
    # bring-up raises it once a lockstep simulator has ended its run (the recorder's drain
    # may outlast it): raised before the silence, the node stays quiet past the old value
    with RosHarness() as h:
        rig = Rig(h, use_sim_time=True, stale_wall_timeout_s=0.3, ramp_time_s=0.0,
                  disable_ramp_time_s=0.0)
        for bad in (0.0, -1.0, math.nan, math.inf):
            res = rig.node.set_parameters([Parameter("stale_wall_timeout_s", value=bad)])[0]
            assert not res.successful and "stale_wall_timeout_s" in res.reason, bad
        assert rig.node.guard.wall_timeout_s == 0.3
        assert rig.node.set_parameters([Parameter("stale_wall_timeout_s",
                                                  value=3600.0)])[0].successful
        assert rig.node.guard.wall_timeout_s == 3600.0
        rig.send(np.full(6, 0.1))
        rig.wait_drives(1)
        h.spin_for(1.5)                 # five times the old timeout
        assert not rig.node.guard.stale and len(rig.drives) == 1
        # lowered again, the same silence is noticed at once
        assert rig.node.set_parameters([Parameter("stale_wall_timeout_s",
                                                  value=0.3)])[0].successful
        assert h.spin_until(lambda: rig.node.guard.stale, 5.0)
        assert rig.node.guard.stale_cause == "wall clock"


def test_an_exception_in_the_law_zeroes_the_drive_and_the_node_lives_on():
    with RosHarness() as h:
        rig = Rig(h)
        real = rig.sw.step
        calls = {"n": 0}

        def flaky(y):
            calls["n"] += 1
            if calls["n"] == 3:
                raise ZeroDivisionError("a law's bug")
            return real(y)
        rig.sw.step = flaky
        for _ in range(6):
            rig.send(np.full(6, 0.1))
        rig.wait_drives(6)
        U = rig.drive_array()
        np.testing.assert_array_equal(U[2], 0.0)
        np.testing.assert_allclose(U[3], -LAW_GAIN["simple"] * 0.1)
        assert rig.node.guard.counts["controller_error"] == 1
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: any(d.status[0].level == b"\x02" and
                                        "ZeroDivisionError" in d.status[0].message
                                        for d in rig.diags), 3.0)


def test_best_effort_osem_is_answered_when_the_node_subscribes_best_effort():
    from rclpy.qos import qos_profile_sensor_data
    with RosHarness() as h:
        rig = Rig(h, osem_reliability="best_effort")
        pub = rig.io.create_publisher(JointState, "osem", qos_profile_sensor_data)
        assert h.spin_until(lambda: pub.get_subscription_count() > 0, 10)
        rig.pub = pub
        for _ in range(100):
            rig.send(np.zeros(6))
            h.spin_for(0.002)
        assert h.spin_until(lambda: len(rig.drives) >= 99, 10.0), len(rig.drives)


def test_stamped_messages_carry_the_stage_frame_and_diagnostics_the_full_name():
    with RosHarness() as h:
        rig = Rig(h)
        rig.send(np.zeros(6))
        rig.wait_drives(1)
        assert rig.drives[0].header.frame_id == "quad/M0"
        assert h.spin_until(lambda: rig.wrenches, 3.0)
        assert rig.wrenches[0].header.frame_id == "quad/M0"
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: any(d.status[0].name == "/quad/damping" and
                                        d.status[0].hardware_id == "/quad" for d in rig.diags), 3)


# ----------------------------------------------------------- issue 13: lifecycle
def _managed(h, **params):
    from lifecycle_msgs.srv import ChangeState, GetState
    base = dict(sample_rate_hz=FS, control_law="simple", ramp_time_s=0.1,
                output_limit_n=1.0, osem_range_m=1.0, stamp_window_s=86400.0,
                autostart=False)
    base.update(params)
    sw = FakeSwitcher()
    node = h.add(DampingNode(switcher=sw, context=h.context, namespace="/quad",
                             parameter_overrides=[Parameter(k, value=v)
                                                  for k, v in base.items()]))
    io = h.node("io", namespace="/quad")
    rig = type("R", (), {})()
    rig.node, rig.sw, rig.io, rig.h, rig.k = node, sw, io, h, 0
    rig.pub = io.create_publisher(JointState, "osem", sample_qos())
    rig.drives = []
    io.create_subscription(JointState, "drive", rig.drives.append, sample_qos())
    rig.change = io.create_client(ChangeState, "damping/change_state")
    rig.get = io.create_client(GetState, "damping/get_state")
    assert h.spin_until(lambda: rig.change.service_is_ready() and rig.get.service_is_ready(), 10)
    return rig


def _transition(rig, tid):
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState
    res = rig.h.call(rig.change.call_async(ChangeState.Request(transition=Transition(id=tid))))
    return res.success


def _state(rig):
    from lifecycle_msgs.srv import GetState
    return rig.h.call(rig.get.call_async(GetState.Request())).current_state.label


def _send_n(rig, n, value=0.1):
    start = len(rig.drives)
    for _ in range(n):
        Rig.send(rig, np.full(6, value))
    assert rig.h.spin_until(lambda: len(rig.drives) >= start + n, 10), len(rig.drives)
    return np.array([qm.jointstate_to_array(m, OSEM_NAMES, "effort")
                     for m in rig.drives[start:]])[:, 0]


def test_lifecycle_transitions_ramp_the_drive_in_and_out():
    from lifecycle_msgs.msg import Transition as T
    with RosHarness() as h:
        rig = _managed(h)
        n_ramp = int(round(0.1 * FS))             # the fake stack's cross-fade [samples]
        # unconfigured: nothing subscribed, nothing answered
        assert _state(rig) == "unconfigured" and rig.node.sub_osem is None
        h.spin_for(0.2)
        assert rig.pub.get_subscription_count() == 0
        assert _transition(rig, T.TRANSITION_CONFIGURE) and _state(rig) == "inactive"
        assert h.spin_until(lambda: rig.pub.get_subscription_count() > 0 and
                            rig.node.pub_drive.get_subscription_count() > 0, 10)
        # inactive: every sample answered, with a zero drive
        np.testing.assert_array_equal(_send_n(rig, 10), 0.0)
        assert _transition(rig, T.TRANSITION_ACTIVATE) and _state(rig) == "active"
        U = _send_n(rig, 2 * n_ramp)
        full = -LAW_GAIN["simple"] * 0.1
        assert np.all(np.diff(U) <= 0) and U[0] > 0.5 * full     # ramps in, no step
        np.testing.assert_allclose(U[n_ramp:], full)             # on within ramp_time_s
        assert _transition(rig, T.TRANSITION_DEACTIVATE) and _state(rig) == "inactive"
        U = _send_n(rig, 2 * n_ramp)
        assert np.all(np.diff(U) >= 0)
        np.testing.assert_array_equal(U[n_ramp:], 0.0)           # zero within ramp_time_s, held
        assert _transition(rig, T.TRANSITION_CLEANUP) and _state(rig) == "unconfigured"
        assert rig.node.switcher is None and rig.node.sub_osem is None
        assert _transition(rig, T.TRANSITION_CONFIGURE)          # and back again
        assert _transition(rig, T.TRANSITION_INACTIVE_SHUTDOWN)
        assert _state(rig) == "finalized" and rig.node.switcher is None


def test_a_configure_that_cannot_build_its_law_fails_and_says_why():
    from lifecycle_msgs.msg import Transition as T
    from diagnostic_msgs.msg import DiagnosticArray
    with RosHarness() as h:
        rig = _managed(h, gain_state="turbo")
        diags = []
        rig.io.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
        assert not _transition(rig, T.TRANSITION_CONFIGURE)
        assert _state(rig) == "unconfigured" and "turbo" in rig.node.failure
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: any(d.status[0].level == b"\x02" and "turbo" in
                                        d.status[0].message for d in diags), 3)
    with RosHarness() as h:                       # autostart: the node does not start
        with pytest.raises(ValueError, match="turbo"):
            DampingNode(switcher=FakeSwitcher(), context=h.context, parameter_overrides=[
                Parameter("gain_state", value="turbo")])


def test_zero_output_latches_the_drive_at_zero_until_released():
    from std_srvs.srv import SetBool
    with RosHarness() as h:
        rig = Rig(h, disable_ramp_time_s=0.0, ramp_time_s=0.0)
        cli = rig.io.create_client(SetBool, "damping/zero_output")
        assert h.spin_until(cli.service_is_ready, 10)
        assert _send_n(rig, 3)[-1] == pytest.approx(-LAW_GAIN["simple"] * 0.1)
        res = h.call(cli.call_async(SetBool.Request(data=True)))
        assert res.success and "latched" in res.message
        np.testing.assert_array_equal(_send_n(rig, 5), 0.0)
        # neither a law change nor damping_enabled (the supervisor's) undo the latch
        rig.node.set_parameters([Parameter("control_law", value="modal"),
                                 Parameter("damping_enabled", value=True)])
        np.testing.assert_array_equal(_send_n(rig, 5), 0.0)
        res = h.call(cli.call_async(SetBool.Request(data=False)))
        assert res.success
        assert _send_n(rig, 3)[-1] == pytest.approx(-LAW_GAIN["modal"] * 0.1)


TRIPLE = ("T1", "T2", "T3", "LF", "RT", "SD")     # config/suspensions/small_triple


def test_a_triple_reads_and_writes_its_own_channel_names_and_refuses_the_quads():
    with RosHarness() as h:
        rig = Rig(h, suspension="small_triple")
        assert rig.node.osem_names == TRIPLE
        y = np.array([0.01, 0.02, 0.03, 0.04, 0.05, 0.06])
        rig.send(y, names=TRIPLE)
        rig.wait_drives(1)
        assert list(rig.drives[0].name) == list(TRIPLE)
        np.testing.assert_allclose(rig.drives[0].effort, -LAW_GAIN["simple"] * y, rtol=1e-15)
        # reordered by name, as any stream
        order = [5, 0, 4, 1, 3, 2]
        rig.send(values=y[order], names=[TRIPLE[i] for i in order])
        rig.wait_drives(2)
        np.testing.assert_allclose(rig.drives[1].effort, rig.drives[0].effort, rtol=1e-15)
        assert rig.node.guard.counts["malformed"] == 0
        # the quad's F1..SD on a triple: refused as malformed, the reason names the set
        rig.send(2 * y, names=OSEM_NAMES)
        rig.wait_drives(3)
        assert rig.node.guard.counts["malformed"] == 1
        kind, text = rig.node.last_issue
        assert kind == "malformed" and "osem malformed" in text
        assert str(list(TRIPLE)) in text and "'F1'" in text
        # held at the last good reading, not read as the triple's channels
        np.testing.assert_allclose(rig.drives[2].effort, rig.drives[0].effort, rtol=1e-15)


def test_the_quad_still_carries_f1_to_sd():
    with RosHarness() as h:
        rig = Rig(h)
        assert rig.node.osem_names == tuple(OSEM_NAMES)
        rig.send(np.full(6, 0.01))
        rig.send(np.full(6, 0.01), names=TRIPLE)
        rig.send(np.full(6, 0.01))
        rig.wait_drives(3)
        assert all(list(m.name) == list(OSEM_NAMES) for m in rig.drives)
        assert rig.node.guard.counts["malformed"] == 1
        assert str(list(OSEM_NAMES)) in rig.node.last_issue[1]
