"""The damping node swaps its design bundle at run time (``designs`` parameter, issue 16).

A real damping node (its own law stack, the shipped quad) in one process; the test
sends one ``osem`` sample at a time and waits for its ``drive``, so the swap lands
between two known samples. The drives are compared with the pure stack
(:class:`NodeLawStack`) fed the same readings with the same swap: equal to the bit, so
the node's swap is the stack's (whose continuity test_bundle_swap.py checks). A bundle
for another suspension is refused with the reason and the node runs on with its own;
a cleanup and a configure keep the swapped-in bundle.
"""

import json
import shutil

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String
import yaml

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_runtime import event_qos, sample_qos
from quad_msgs_tools.paths import config_dir
from quad_msgs_tools.ros_testing import RosHarness
from quad_plant_sim import suspension as qsus

from quad_damping.control.bundle import BUNDLE_FILE, DESIGN_FILES
from quad_damping.control.stack import NodeLawStack
from quad_damping.nodes.damping_node import DampingNode

pytestmark = pytest.mark.ros

FS = 256.0
RAMP_S = 0.25
CONFIG = config_dir().resolve()


def _bundle(dst, factor=1.0):
    """A copy of the shipped quad bundle, every simple-law gain times ``factor``."""
    dst.mkdir()
    for name in (BUNDLE_FILE, *DESIGN_FILES.values()):
        shutil.copy(CONFIG / name, dst / name)
    p = dst / DESIGN_FILES["multimode"]
    doc = yaml.safe_load(p.read_text())
    for d in doc["designs"]["simple"].values():
        d["gain"] *= factor
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return dst.resolve()


def _readings(n):
    """OSEM readings [m]: 1e-7 m slow sines from zero (a moving drive well inside the
    node's 0.1 N coil limit, checked below, so that the guard passes it unchanged)."""
    t = np.arange(n)[:, None] / FS
    f = np.array([0.45, 0.7, 1.1, 0.9, 1.3, 0.6])
    return 1e-7 * np.sin(2 * np.pi * f * t)


class SwapRig:
    def __init__(self, h, designs):
        self.h = h
        params = dict(sample_rate_hz=FS, control_law="simple", ramp_time_s=RAMP_S,
                      osem_range_m=1.0, stamp_window_s=86400.0, stale_timeout_s=3600.0,
                      designs=str(designs))
        self.node = h.add(DampingNode(context=h.context, namespace="/swap",
                                      parameter_overrides=[Parameter(k, value=v)
                                                           for k, v in params.items()]))
        self.io = h.node("io", namespace="/swap")
        self.pub = self.io.create_publisher(JointState, "osem", sample_qos())
        self.drives, self.events, self.diags = [], [], []
        self.io.create_subscription(JointState, "drive", self.drives.append, sample_qos())
        self.io.create_subscription(String, "events", self.events.append, event_qos())
        self.io.create_subscription(DiagnosticArray, "/diagnostics", self.diags.append, 10)
        assert h.spin_until(lambda: self.pub.get_subscription_count() > 0
                            and self.node.pub_drive.get_subscription_count() > 0, 10)
        self.k = 0

    def send(self, Y):
        """One sample at a time, each answered before the next goes out."""
        for y in Y:
            msg = JointState(name=list(OSEM_NAMES), position=[float(v) for v in y])
            qm.ns_to_stamp(round((self.k + 1) * 1e9 / FS), msg.header.stamp)
            self.pub.publish(msg)
            self.k += 1
            assert self.h.spin_until(lambda: len(self.drives) >= self.k, 5.0), \
                f"{len(self.drives)} drives of {self.k}"

    def drive_array(self):
        return np.array([qm.jointstate_to_array(m, OSEM_NAMES, "effort") for m in self.drives])

    def set(self, **kw):
        return self.node.set_parameters([Parameter(k, value=v) for k, v in kw.items()])[0]

    def typed(self, kind):
        return [e for e in map(qm.string_to_json, self.events) if e.get("type") == kind]


def test_the_node_swaps_its_bundle_at_run_time_refuses_another_plants_and_keeps_it(tmp_path):
    a, b = _bundle(tmp_path / "a"), _bundle(tmp_path / "b", factor=1.25)
    n, k_swap = int(RAMP_S * FS), 64
    Y = _readings(k_swap + 3 * n + 32)
    # what the node must send: the pure stack with the same swap before sample k_swap
    ref = NodeLawStack(FS, law="simple", designs=str(a))
    expect = []
    for k, y in enumerate(Y):
        if k == k_swap:
            ref.swap(ref.prepare_swap(str(b)), RAMP_S)
        expect.append(ref.step(y))
    assert 1e-5 < np.abs(expect).max() < 0.5 * 0.1        # moving, and within the limit
    with RosHarness() as h:
        rig = SwapRig(h, a)
        rig.send(Y[:k_swap])
        res = rig.set(designs=str(b))
        assert res.successful, res.reason
        assert rig.node.switcher.swapping
        # a second swap while the first runs: refused, the reason says why
        again = rig.set(designs=str(a))
        assert not again.successful and "is running" in again.reason
        rig.send(Y[k_swap:])
        np.testing.assert_array_equal(rig.drive_array(), np.array(expect))
        assert not rig.node.switcher.swapping and rig.node.switcher.bundle == b
        assert h.spin_until(lambda: rig.typed("bundle_swap"), 5.0)
        ev = rig.typed("bundle_swap")[0]
        assert ev["from"] == str(a) and ev["to"] == str(b) and ev["ramp_time_s"] == RAMP_S
        assert ev["fingerprint"] == qsus.load("quad_aligo.yaml").fingerprint(FS)
        assert ev["suspension"] == "aLIGO quad (2005 design model)" and ev["fitted"] is False
        assert ev["t"] == pytest.approx(k_swap / FS, abs=0.5 / FS)

        # another plant's bundle: refused in one line, the node keeps running its own
        triple = qsus.load("small_triple").designs_dir
        bad = rig.set(designs=str(triple))
        assert not bad.successful and "refusing to run another plant's designs" in bad.reason
        assert "'small triple example (3 kg stages)'" in bad.reason and "\n" not in bad.reason
        assert rig.node.get_parameter("designs").value == str(b)
        Z = _readings(16)
        rig.send(Z)
        np.testing.assert_array_equal(rig.drive_array()[-16:], [ref.step(y) for y in Z])

        rig.diags.clear()
        rig.node.publish_diagnostics()
        assert h.spin_until(lambda: rig.diags, 5.0)
        values = {kv.key: kv.value for kv in rig.diags[-1].status[0].values}
        assert values["designs"] == str(b) and values["bundle_swapping"] == "False"

        # the lifecycle: cleanup and configure build the swapped-in bundle again
        from rclpy.lifecycle import TransitionCallbackReturn as R
        assert rig.node.trigger_deactivate() == R.SUCCESS
        assert rig.node.trigger_cleanup() == R.SUCCESS and rig.node.switcher is None
        assert rig.node.trigger_configure() == R.SUCCESS, rig.node.failure
        assert rig.node.switcher.bundle == b
        np.testing.assert_array_equal(rig.node.switcher.build("simple").design_gains,
                                      ref.build("simple").design_gains)


def test_an_unconfigured_node_checks_the_bundle_and_builds_it_at_configure(tmp_path):
    b = _bundle(tmp_path / "b", factor=1.25)
    with RosHarness() as h:
        node = h.add(DampingNode(context=h.context, namespace="/uncfg", parameter_overrides=[
            Parameter("autostart", value=False)]))
        bad = node.set_parameters([Parameter("designs", value=str(tmp_path))])[0]
        assert not bad.successful and "is not a design bundle" in bad.reason
        ok = node.set_parameters([Parameter("designs", value=str(b))])[0]
        assert ok.successful, ok.reason
        from rclpy.lifecycle import TransitionCallbackReturn as R
        assert node.trigger_configure() == R.SUCCESS, node.failure
        assert node.switcher.bundle == b
