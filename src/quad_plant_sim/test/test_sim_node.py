"""The simulator node with real rclpy nodes in one process, over a small fake plant.

The fake plant has the PlantSimulator interface (reset/output/step/kick/set_fault) and
a closed form, so the node's stepping order, stamps, lockstep handshake, kicks, misses and
parameter validation are tested independently of the physics model.
"""

import json
import time

import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES, euler_channels
from quad_msgs_tools.node_runtime import event_qos, sample_qos
from quad_msgs_tools.ros_testing import RosHarness
from quad_plant_sim.sim_node import SimNode
from quad_plant_sim.simulator import OsemFault

pytestmark = pytest.mark.ros

FS = 256.0


class FakePlant:
    """x[k+1] = a x[k] + u[k] (+ kicks), y = x, truth = x tiled to 24 channels."""

    a = 0.9

    def __init__(self):
        self.disturbance = {}
        self.kicks = []
        self.fault = OsemFault()
        self.reset()

    def set_disturbance(self, **kw):
        self.disturbance.update(kw)

    def set_fault(self, channel, amplitude_m, frequency_hz):
        self.fault = OsemFault(channel, amplitude_m, frequency_hz)

    def reset(self):
        self.x = np.arange(1.0, 7.0) * 1e-6
        self.k = 0

    def output(self):
        return self.fault.apply(self.x.copy(), self.k, FS), np.tile(self.x, 4)

    def step(self, u):
        self.x = self.a * self.x + np.asarray(u)
        self.k += 1

    def kick(self, dof, size, kind="impulse"):
        self.kicks.append((self.k, dof, size, kind))
        self.x = self.x + size * (np.arange(6) == "LTVRPY".index(dof))


def responder(h, gain=-0.5):
    """A helper node answering each osem with drive = gain * y, same stamp."""
    node = h.node("responder", namespace="/quad")
    pub = node.create_publisher(JointState, "drive", sample_qos())
    seen = []

    def cb(msg):
        y = qm.jointstate_to_array(msg, OSEM_NAMES)
        seen.append((qm.stamp_to_ns(msg.header.stamp), y))
        out = qm.array_to_jointstate(gain * y, OSEM_NAMES, "effort",
                                     stamp_ns=qm.stamp_to_ns(msg.header.stamp))
        pub.publish(out)
    node.create_subscription(JointState, "osem", cb, sample_qos())
    return node, seen


def collect(h, topic, kind=JointState, qos=None):
    node = h.node(f"collect_{topic.replace('/', '_')}", namespace="/quad")
    got = []
    node.create_subscription(kind, topic, got.append, qos or sample_qos())
    return got


def params(**kw):
    base = dict(sample_rate_hz=FS, mode="lockstep", duration_s=1.0, lockstep_timeout_s=2.0)
    base.update(kw)
    return [Parameter(k, value=v) for k, v in base.items()]


def test_lockstep_reproduces_the_offline_loop_exactly():
    with RosHarness() as h:
        _, seen = responder(h)
        truth = collect(h, "truth")
        events = collect(h, "events", String, event_qos())
        plant = FakePlant()
        sim = h.add(SimNode(plant=plant, context=h.context, namespace="/quad",
                            parameter_overrides=params(kicks=["0.5:V:1e-6"])))
        assert h.spin_until(lambda: sim.done, 20.0)
        h.spin_until(lambda: len(truth) >= 256 and len(events) >= 3, 5.0)
        assert sim.missed == 0 and sim.cycles == 256 and sim.late == 0
        # offline: the same plant law, the same controller, the same kick sample
        ref = FakePlant()
        ys = []
        for k in range(256):
            if k == 128:                 # events of sample k before its readings
                ref.kick("V", 1e-6)
            y, _ = ref.output()
            ys.append(y)
            ref.step(-0.5 * y)
        np.testing.assert_array_equal(np.array([y for _, y in seen]), np.array(ys))
        assert [ns for ns, _ in seen] == [round(k * 1e9 / FS) for k in range(256)]
        assert plant.kicks == [(128, "V", 1e-6, "impulse")]
        np.testing.assert_array_equal(plant.x, ref.x)
        assert truth[0].name == euler_channels() and len(truth) == 256
        ev = [json.loads(m.data) for m in events]
        kinds = [e["type"] for e in ev]
        assert kinds[0] == "run_start" and "kick" in kinds and kinds[-1] == "run_complete"
        kick = ev[kinds.index("kick")]
        assert kick["t"] == 0.5 and kick["dof"] == "V" and kick["size"] == 1e-6


def test_lockstep_without_a_controller_counts_misses_and_applies_the_last_drive():
    with RosHarness() as h:
        plant = FakePlant()
        sim = h.add(SimNode(plant=plant, context=h.context, namespace="/quad",
                            parameter_overrides=params(duration_s=5 / FS, lockstep_peers=0,
                                                       lockstep_timeout_s=0.02)))
        assert h.spin_until(lambda: sim.done, 10.0)
        assert sim.missed == 5 and sim.cycles == 5
        np.testing.assert_allclose(plant.x, FakePlant().x * 0.9 ** 5)


def test_runtime_parameters_validated_and_applied():
    with RosHarness() as h:
        plant = FakePlant()
        sim = h.add(SimNode(plant=plant, context=h.context, namespace="/quad",
                            parameter_overrides=params(duration_s=0.0, lockstep_peers=5,
                                                       start_wait_s=100.0)))
        for name, value, match in [
            ("kick", "Q:1.0", "unknown DOF"),
            ("kick", "L:abc", "not a number"),
            ("kick", "L:1:sideways", "unknown kick kind"),
            ("fault_channel", "F9", "fault_channel"),
            ("fault_amplitude_m", -1.0, "fault_amplitude_m"),
            ("fault_amplitude_m", float("nan"), "fault_amplitude_m"),
        ]:
            (res,) = sim.set_parameters([Parameter(name, value=value)])
            assert not res.successful and match in res.reason
        assert sim.get_parameter("kick").value == ""
        assert sim.get_parameter("fault_amplitude_m").value == 0.0
        (res,) = sim.set_parameters([Parameter("sample_rate_hz", value=512.0)])
        assert not res.successful           # read-only
        (res,) = sim.set_parameters([Parameter("ground", value=False)])
        assert res.successful and plant.disturbance["ground"] is False
        (res,) = sim.set_parameters([Parameter("ground_scale", value=-1.0)])
        assert not res.successful and "ground_scale" in res.reason
        assert plant.disturbance["ground_scale"] == 1.0
        (res,) = sim.set_parameters([Parameter("kick", value="Y:2e-6:step")])
        assert res.successful and sim.stepper.pending_kicks[0].dof == "Y"
        assert plant.fault == OsemFault("", 0.0, 3.0)
        res = sim.set_parameters([Parameter("fault_channel", value="F2"),
                                  Parameter("fault_amplitude_m", value=1e-3)])
        assert all(r.successful for r in res) and plant.fault == OsemFault("F2", 1e-3, 3.0)


@pytest.mark.parametrize("bad, match", [
    (dict(mode="fast"), "mode"),
    (dict(realtime_clock="sundial"), "realtime_clock"),
    (dict(sample_rate_hz=-5.0), "sample_rate_hz"),
    (dict(kicks=["1:L"]), "form"),
    (dict(duration_s=-1.0), "duration_s"),
])
def test_bad_static_parameters_refuse_to_start(bad, match):
    from rclpy.exceptions import InvalidParameterValueException
    with RosHarness() as h:
        # refused by the check (ValueError) or by the descriptor's range (rclpy's)
        with pytest.raises((ValueError, InvalidParameterValueException), match=match):
            SimNode(plant=FakePlant(), context=h.context, parameter_overrides=params(**bad))


@pytest.mark.parametrize("clock", ["thread", "timer"])
def test_realtime_mode_publishes_at_the_sample_rate_and_injects_faults(clock):
    with RosHarness() as h:
        _, seen = responder(h, gain=0.0)
        sim = h.add(SimNode(plant=FakePlant(), context=h.context, namespace="/quad",
                            parameter_overrides=params(
                                mode="realtime", realtime_clock=clock, duration_s=0.5,
                                fault_channel="SD",
                                fault_amplitude_m=1e-3, fault_frequency_hz=10.0)))
        assert h.spin_until(lambda: sim.done, 10.0)
        wall = time.perf_counter() - sim._t_start_wall
        assert sim.cycles == 128
        assert 0.49 <= wall < 5.0     # real time: 128 samples at 256 Hz take 0.5 s
        # ticks caught up late are stepped without publishing (a loaded CI machine
        # skips some: only a loose bound here; bench_ros measures the rates)
        assert len(seen) >= 32
        assert sim.missed >= 128 - len(seen) - 1
        # the samples stepped without publishing are the late ticks (the last published
        # sample may still be in flight), and they are counted as misses
        assert 128 - len(seen) - 1 <= sim.late_ticks <= 128 - len(seen)
        assert sim.late_ticks <= sim.missed
        stamps = np.array([ns for ns, _ in seen]) * 1e-9
        y = np.array([v for _, v in seen])
        # SD carries the injected 10 Hz fault on top of the plant's decaying state
        expected = FakePlant().x[5] * 0.9 ** (stamps * FS) + 1e-3 * np.sin(2 * np.pi * 10 * stamps)
        np.testing.assert_allclose(y[:, 5], expected, atol=1e-12)
        p50, p99, _ = sim.latency_stats()
        assert p50 is not None and 0 < p50 < 0.05


def test_late_ticks_count_only_the_periods_stepped():
    """A realtime clock that wakes up late near the end of the run: only the periods the
    simulator stepped through count as late (and missed), not those past the run's end."""
    with RosHarness() as h:
        sim = h.add(SimNode(plant=FakePlant(), context=h.context, namespace="/quad",
                            parameter_overrides=params(mode="realtime", realtime_clock="thread",
                                                       duration_s=0.5)))
        with sim._lock:
            sim._start()
        while sim.cycles < 125:
            assert sim._tick(0)
        missed = sim.missed
        # 10 periods late with 3 samples left: the due sample, then 2 of the 10, then the end
        assert sim._tick(10) is False
        assert sim.done and sim.cycles == 128
        assert sim.late_ticks == 2
        assert sim.missed - missed == 3     # no reply to sample 125 came, nor to the 2 skipped


def test_whole_numbers_are_taken_for_float_parameters_and_kicks_is_gettable():
    # A launch file writes duration_s:=10; rclpy refused an integer for a double. And
    # GetParameters returned nothing for kicks (declared typed, never set), so
    # `ros2 param dump` of the simulator failed.
    from rclpy.parameter import Parameter
    from quad_msgs_tools.ros_testing import RosHarness
    from quad_plant_sim.sim_node import SimNode
    with RosHarness() as h:
        sim = h.add(SimNode(context=h.context, parameter_overrides=[
            Parameter("duration_s", value=10), Parameter("sample_rate_hz", value=128)]))
        assert sim.get_parameter("duration_s").value == 10.0
        assert isinstance(sim.get_parameter("sample_rate_hz").value, float)
        assert sim.fs == 128.0
        assert sim.get_parameter("kicks").value == ""
        (res,) = sim.set_parameters([Parameter("ground_scale", value=3)])
        assert res.successful and sim.get_parameter("ground_scale").value == 3.0
    with RosHarness() as h:                     # a comma-separated string works too
        sim = h.add(SimNode(context=h.context, parameter_overrides=[
            Parameter("kicks", value="1.0:L:1e-3, 2.0:Y:1e-4")]))
        assert [k.t for k in sim.stepper.schedule.kicks] == [1.0, 2.0]


def test_numeric_parameters_carry_their_ranges():
    from quad_msgs_tools.ros_testing import RosHarness
    from quad_plant_sim.sim_node import SimNode
    from quad_plant_sim.sim_params import RANGES
    with RosHarness() as h:
        sim = h.add(SimNode(context=h.context))
        for name, (lo, hi) in RANGES.items():
            d = sim.describe_parameter(name)
            r = d.floating_point_range or d.integer_range
            assert r and (r[0].from_value, r[0].to_value) == (lo, hi), name
        assert "lockstep" in sim.describe_parameter("mode").additional_constraints


def test_perturb_seed_runs_the_perturbed_plant_and_reports_its_draw(tmp_path):
    from quad_plant_sim import suspension as qsus
    summary = tmp_path / "sim_summary.json"
    with RosHarness() as h:
        nominal = h.add(SimNode(context=h.context, node_name="sim_nominal"))
        assert nominal.perturb_seed == -1 and nominal.perturbation == {}
        assert nominal.plant.model is qsus.load("quad_aligo.yaml").model
        sim = h.add(SimNode(context=h.context, namespace="/quad", parameter_overrides=params(
            perturb_seed=4, duration_s=2 / FS, lockstep_peers=0, lockstep_timeout_s=1e-3,
            summary_path=str(summary))))
        truth = qsus.load("quad_aligo.yaml").model.perturbed(4)
        np.testing.assert_array_equal(sim.plant.model.K, truth.K)
        np.testing.assert_array_equal(sim.plant.model.M, truth.M)
        assert sim.perturbation == truth.perturbation
        assert h.spin_until(lambda: sim.done, 20.0)
    doc = json.loads(summary.read_text())
    assert doc["perturb_seed"] == 4 and doc["perturbation"] == truth.perturbation
    with RosHarness() as h:
        with pytest.raises(Exception, match="perturb_seed"):
            SimNode(plant=FakePlant(), context=h.context,
                    parameter_overrides=params(perturb_seed=-5))


TRIPLE = ("T1", "T2", "T3", "LF", "RT", "SD")     # config/suspensions/small_triple


class TriplePlant(FakePlant):
    """FakePlant with an OSEM layout of its own names (PlantSimulator's ``geometry``)."""

    class geometry:
        names = TRIPLE


@pytest.mark.parametrize("answer_names,applied", [(TRIPLE, True), (OSEM_NAMES, False)])
def test_osem_and_drive_carry_the_layouts_own_names(answer_names, applied):
    n = 8
    with RosHarness() as h:
        node = h.node("responder", namespace="/quad")
        pub = node.create_publisher(JointState, "drive", sample_qos())
        seen = []

        def cb(msg):
            seen.append(list(msg.name))
            y = qm.jointstate_to_array(msg, TRIPLE)
            pub.publish(qm.array_to_jointstate(-0.5 * y, answer_names, "effort",
                                               stamp_ns=qm.stamp_to_ns(msg.header.stamp)))
        node.create_subscription(JointState, "osem", cb, sample_qos())
        plant = TriplePlant()
        sim = h.add(SimNode(plant=plant, context=h.context, namespace="/quad",
                            parameter_overrides=params(duration_s=n / FS,
                                                       lockstep_timeout_s=(
                                                           2.0 if applied else 0.05))))
        assert h.spin_until(lambda: sim.done, 20.0)
        assert sim.osem_names == TRIPLE and seen and all(s == list(TRIPLE) for s in seen)
        if applied:      # every drive applied: the offline loop, exactly
            ref = TriplePlant()
            for _ in range(n):
                ref.step(-0.5 * ref.output()[0])
            assert sim.bad_drives == 0 and sim.missed == 0
            np.testing.assert_array_equal(plant.x, ref.x)
        else:            # F1..SD on a triple: not its channels, never applied
            assert h.spin_until(lambda: sim.bad_drives == n, 10.0) and sim.missed == n
            np.testing.assert_allclose(plant.x, FakePlant().x * 0.9 ** n)
