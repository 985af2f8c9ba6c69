"""The damping node's excitation injection, with rclpy in one process over a fake law.

The fake law answers ``-k y`` (``k = 0`` for ``off``), so with the law off the drive is
the excitation alone: it must equal ``actuation @ e`` of a twin
:class:`~quad_damping.control.excitation.ExcitationGenerator` built from the same
settings, sample for sample.
"""

import json

import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_runtime import event_qos, sample_qos
from quad_msgs_tools.ros_testing import RosHarness
from quad_plant_sim.osem import load_osem_geometry
from quad_damping.control import ControllerError
from quad_damping.control.excitation import ExcitationGenerator, ExcitationSpec
from quad_damping.nodes.damping_node import DampingNode

pytestmark = pytest.mark.ros

FS = 256.0
A = load_osem_geometry("quad_osems.yaml").actuation_matrix()
LIMIT = 0.02
# a short record: 64-sample periods (4 Hz resolution), lines 8 .. 64 Hz, 1 settle + 2
# measured periods and 16-sample ramps: 208 samples; 0.05 N rms on L and P is far above
# the budget (0.5 x 0.02 N), so the cap is exercised
EXC = {"excitation_dofs": "L,P", "excitation_band_hz": [8.0, 64.0],
       "excitation_amplitude": 0.05, "excitation_period_s": 0.25, "excitation_periods": 2,
       "excitation_settle_periods": 1, "excitation_ramp_s": 0.0625, "excitation_seed": 3,
       "excitation_orthogonal": True, "excitation_budget_fraction": 0.5}
GAIN = {"off": 0.0, "simple": 2.0}


class FakeLaw:
    """``u = -k y`` with ``k`` set at once by a switch (no cross-fade)."""

    def __init__(self):
        self.k = 0.0
        self.euler_output = np.zeros(6)

    def prepare(self, law, gain_state, gains):
        if law not in GAIN:
            raise ControllerError(f"unknown control_law {law!r}")
        return law

    def switch(self, request, ramp_time_s):
        self.k = GAIN[request]

    def step(self, y):
        self.euler_output = -self.k * y
        return -self.k * y

    def reset(self):
        pass


def twin(kind="multisine", **over):
    s = {**EXC, **over}
    spec = ExcitationSpec(kind=kind, dofs=s["excitation_dofs"],
                          band_hz=tuple(s["excitation_band_hz"]),
                          amplitude=s["excitation_amplitude"],
                          period_s=s["excitation_period_s"], periods=s["excitation_periods"],
                          settle_periods=s["excitation_settle_periods"],
                          ramp_s=s["excitation_ramp_s"], seed=s["excitation_seed"],
                          orthogonal=s["excitation_orthogonal"])
    return ExcitationGenerator(spec, FS, actuation=A,
                               coil_budget_n=s["excitation_budget_fraction"] * LIMIT)


class Rig:
    def __init__(self, h, law="off", **params):
        base = dict(sample_rate_hz=FS, control_law=law, ramp_time_s=0.0,
                    disable_ramp_time_s=0.0, output_limit_n=LIMIT, stale_timeout_s=30.0,
                    osem_range_m=1.0, stamp_window_s=86400.0, **EXC)
        base.update(params)
        self.h = h
        self.node = h.add(DampingNode(switcher=FakeLaw(), context=h.context, namespace="/quad",
                                      parameter_overrides=[Parameter(k, value=v)
                                                           for k, v in base.items()]))
        self.io = h.node("io", namespace="/quad")
        self.pub = self.io.create_publisher(JointState, "osem", sample_qos())
        self.drives, self.events = [], []
        self.io.create_subscription(JointState, "drive", self.drives.append, sample_qos())
        self.io.create_subscription(String, "events", self.events.append, event_qos())
        assert h.spin_until(lambda: self.pub.get_subscription_count() > 0
                            and self.node.pub_drive.get_subscription_count() > 0, 10)
        self.k = 0

    def send(self, n, y=0.0):
        """Send n samples of constant reading y [m]; wait for their drives."""
        want = len(self.drives) + n
        for _ in range(n):
            msg = JointState()
            msg.name = list(OSEM_NAMES)
            msg.position = [float(y)] * 6
            qm.ns_to_stamp(round(self.k * 1e9 / FS), msg.header.stamp)
            self.pub.publish(msg)
            self.k += 1
        assert self.h.spin_until(lambda: len(self.drives) >= want, 10), \
            f"{len(self.drives)} drives of {want}"
        return self.drive_array()[-n:]

    def drive_array(self):
        return np.array([qm.jointstate_to_array(m, OSEM_NAMES, "effort") for m in self.drives])

    def set(self, **kw):
        # atomically: one validation of the whole change, as `ros2 param load` does
        return self.node.set_parameters_atomically(
            [Parameter(k, value=v) for k, v in kw.items()])

    def exc_events(self, n, timeout=5.0):
        def get():
            return [e for e in map(lambda m: json.loads(m.data), self.events)
                    if e.get("type") == "excitation"]
        assert self.h.spin_until(lambda: len(get()) >= n, timeout), get()
        return get()

    def back_off(self):
        assert self.h.spin_until(
            lambda: self.node.get_parameter("excitation").value == "off", 5)


def stamp(k):
    return round(k * 1e9 / FS) / 1e9


def test_with_the_law_off_the_drive_is_actuation_times_the_twin_generator():
    with RosHarness() as h:
        rig = Rig(h)
        np.testing.assert_array_equal(rig.send(5), 0.0)
        res = rig.set(excitation="multisine")
        assert res.successful, res.reason
        ref = twin()
        n = ref.n_total
        assert n == 3 * 64 + 16
        u = rig.send(n + 10)
        expect = np.array([A @ ref.step() for _ in range(n)])
        # the node computes 0 + A @ e with the same operands: equal but for the order a
        # BLAS may sum six terms in (an ulp; 1e-15 relative and 1e-18 N absolute)
        np.testing.assert_allclose(u[:n], expect, rtol=1e-15, atol=1e-18)
        np.testing.assert_array_equal(u[n:], 0.0)              # done: the law's zero again
        # the budget: 0.5 x output_limit_n, exactly, and the cap is reported
        assert np.abs(u).max() <= 0.5 * LIMIT
        start, end = rig.exc_events(2)
        meta = json.loads(json.dumps(ref.metadata()))
        assert start["state"] == "start" and start["t"] == stamp(5)
        assert {k: start[k] for k in meta} == meta
        assert start["capped"] and start["scale"] < 1
        assert start["segments"] == {"settle": [0, 64], "measured": [64, 192],
                                     "ramp_out": [192, 208]}
        assert end["state"] == "end" and end["t"] == stamp(5 + n - 1)
        assert end["samples"] == n
        rig.back_off()                    # the node set its own parameter back
        diag_state = rig.node._excitation_state()
        assert diag_state == "off"


def test_with_the_law_on_the_injection_adds_to_its_drive():
    with RosHarness() as h:
        rig = Rig(h, law="simple")
        rig.send(3, y=1e-3)
        assert rig.set(excitation="noise").successful
        ref = twin("noise")
        u = rig.send(40, y=1e-3)
        expect = np.array([-GAIN["simple"] * 1e-3 + A @ ref.step() for _ in range(40)])
        # law + excitation: one addition more than above, same operands (an ulp)
        np.testing.assert_allclose(u, expect, rtol=1e-15, atol=1e-18)
        assert rig.node.publish_diagnostics() is None   # diagnostics with a running record


@pytest.mark.parametrize("params, match", [
    (dict(excitation_band_hz=[64.0, 8.0]), "0 < lo < hi"),
    (dict(excitation_band_hz=[8.0, 200.0]), "below fs/2"),
    (dict(excitation_dofs="L,Q"), "unknown"),
    (dict(excitation_ramp_s=1.0), "first settle period"),
    (dict(excitation_budget_fraction=1.0), "(0, 1)"),
    (dict(excitation_period_s=0.02, excitation_ramp_s=0.0), "line(s)"),   # 1 line, 2 DOFs
    (dict(excitation="chirp"), "kind must be one of"),
])
def test_bad_settings_are_refused_with_the_reason_and_nothing_starts(params, match):
    with RosHarness() as h:
        rig = Rig(h)
        params = {"excitation": "multisine", **params}
        res = rig.set(**params)
        assert not res.successful and match in res.reason, res.reason
        assert rig.node.get_parameter("excitation").value == "off"
        np.testing.assert_array_equal(rig.send(5), 0.0)


def test_no_start_while_disabled_or_latched_and_no_change_while_running():
    with RosHarness() as h:
        rig = Rig(h)
        assert rig.set(damping_enabled=False).successful
        res = rig.set(excitation="multisine")
        assert not res.successful and "damping_enabled is false" in res.reason
        assert rig.set(damping_enabled=True).successful
        assert rig.set(excitation="multisine").successful
        rig.send(3)
        res = rig.set(excitation_amplitude=0.01)
        assert not res.successful and "set excitation off first" in res.reason
        res = rig.set(excitation="noise")
        assert not res.successful and "set excitation off first" in res.reason


def test_setting_off_mid_way_ramps_out_then_aborts():
    with RosHarness() as h:
        rig = Rig(h)
        assert rig.set(excitation="multisine").successful
        ref = twin()
        rig.send(50)
        ref.block(50)
        assert rig.set(excitation="off").successful
        ref.stop()
        r = ref.ramp_samples
        u = rig.send(r + 5)
        expect = np.array([A @ ref.step() for _ in range(r)])
        np.testing.assert_allclose(u[:r], expect, rtol=1e-15, atol=1e-18)   # as above
        np.testing.assert_array_equal(u[r:], 0.0)
        start, ab = rig.exc_events(2)
        assert ab["state"] == "aborted" and ab["reason"] == "excitation set off"
        assert ab["t"] == stamp(50 + r - 1) and ab["samples"] == 50 + r


def test_zero_output_aborts_at_once():
    with RosHarness() as h:
        rig = Rig(h)
        cli = rig.io.create_client(SetBool, "damping/zero_output")
        assert h.spin_until(cli.service_is_ready, 10)
        assert rig.set(excitation="multisine").successful
        assert np.abs(rig.send(100)).max() > 0
        assert h.call(cli.call_async(SetBool.Request(data=True))).success
        np.testing.assert_array_equal(rig.send(20), 0.0)
        _, ab = rig.exc_events(2)
        assert ab["state"] == "aborted" and ab["reason"] == "zero_output"
        assert ab["samples"] == 100 and ab["t"] == stamp(99)
        rig.back_off()
        res = rig.set(excitation="multisine")
        assert not res.successful and "zero_output is latched" in res.reason


def test_damping_disabled_aborts_at_once_as_a_supervisor_trip_does():
    with RosHarness() as h:
        rig = Rig(h)
        assert rig.set(excitation="sweep").successful
        rig.send(30)
        assert rig.set(damping_enabled=False).successful
        np.testing.assert_array_equal(rig.send(10), 0.0)
        _, ab = rig.exc_events(2)
        assert ab["state"] == "aborted" and ab["reason"] == "damping disabled"
        rig.back_off()                    # from the timer, not inside the parameter callback


def test_deactivate_aborts_and_a_new_record_starts_from_its_first_sample():
    with RosHarness() as h:
        rig = Rig(h)
        assert rig.set(excitation="multisine").successful
        rig.send(10)
        rig.node.trigger_deactivate()
        rig.send(3)
        assert rig.exc_events(2)[1]["reason"] == "deactivated"
        rig.back_off()
        rig.node.trigger_activate()
        assert rig.set(excitation="multisine").successful
        u = rig.send(20)
        ref = twin()
        np.testing.assert_allclose(u, [A @ ref.step() for _ in range(20)],
                                   rtol=1e-15, atol=1e-18)            # as above
