"""The law registry: one dict of factories; a new law is one class plus one entry.

A trivial law (a proportional spring on every Euler DOF, ``f = -k x``) is registered
here and run through every layer that takes a law by name: ``make_controller``, the
switcher's cross-fade, the node's law stack and the damping node itself.
"""

import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_runtime import sample_qos
from quad_msgs_tools.ros_testing import RosHarness
from quad_damping.control import (LAW_NAMES, LAWS, ControllerError, Law, law_names,
                                  make_controller, register_law)
from quad_damping.control import registry
from quad_damping.control.stack import NodeLawStack
from quad_damping.control.switching import LawSwitcher

FS = 256.0
K = 0.01     # [N/m]: f = -K x per Euler DOF, identity sensing and actuation


class Spring:
    """The smallest law: ``coil = -K * y`` (identity matrices), no state."""

    def __init__(self, name, fs, gain_state="damping", **_):
        self.name, self.fs, self.gain_state = name, float(fs), gain_state
        self.euler_input = np.zeros(6)
        self.euler_output = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self.faults = np.zeros(6, bool)
        self.ramping = False

    def reset(self):
        self.euler_output = np.zeros(6)

    def step(self, y_osem):
        self.euler_input = np.asarray(y_osem, float)
        self.euler_output = -K * self.euler_input
        return self.euler_output.copy()

    def block(self, Y):
        return np.array([self.step(y) for y in Y])

    def settle_to(self, u_euler=None):
        pass

    def set_gain_state(self, gain_state, ramp_time_s=None, states=None):
        self.gain_state = gain_state


@pytest.fixture
def spring():
    register_law("spring", Spring)
    yield "spring"
    del LAWS["spring"]


def test_names_come_from_the_registry_only():
    assert LAW_NAMES == tuple(LAWS) == law_names()
    assert LAW_NAMES[:2] == ("off", "velocity") and "modal" in LAW_NAMES


def test_every_registered_law_satisfies_the_protocol():
    for name in LAW_NAMES:
        law = make_controller(name, FS)
        assert isinstance(law, Law), name
        assert law.name == name and law.fs == FS
        u = law.step(np.full(6, 1e-6))
        assert u.shape == (6,) and np.all(np.isfinite(u))


def test_a_registered_law_runs_everywhere(spring):
    assert "spring" in law_names() and "spring" not in LAW_NAMES   # LAW_NAMES: import snapshot
    law = make_controller("spring", FS)
    assert isinstance(law, Law)
    np.testing.assert_allclose(law.step(np.ones(6)), -K * np.ones(6))
    # the switcher cross-fades from 'off' to it over one second (no pre-roll)
    sw = LawSwitcher(fs=FS, law="off", gain_state="damping", ramp_time_s=1.0, preroll_s=0.0)
    sw.switch(law="spring")
    u = np.array([sw.step(np.ones(6))[0] for _ in range(int(FS))])
    np.testing.assert_allclose(u, -K * np.arange(1, FS + 1) / FS, rtol=1e-12)
    # the node's law stack prepares and applies it
    stack = NodeLawStack(FS, law="off")
    req = stack.prepare("spring", "damping", {})
    stack.switch(req, ramp_time_s=0.0)
    assert stack.law == "spring"
    np.testing.assert_allclose(stack.step(np.ones(6)), -K * np.ones(6))


def test_the_damping_node_switches_to_a_registered_law(spring):
    from quad_damping.nodes.damping_node import DampingNode
    with RosHarness() as h:
        node = h.add(DampingNode(context=h.context, namespace="/reg", parameter_overrides=[
            Parameter("control_law", value="off"), Parameter("ramp_time_s", value=0.0)]))
        res = node.set_parameters([Parameter("control_law", value="spring")])[0]
        assert res.successful, res.reason
        bad = node.set_parameters([Parameter("control_law", value="springs")])[0]
        assert not bad.successful and "unknown control_law 'springs'" in bad.reason
        drives = []
        io = h.node("io", namespace="/reg")
        io.create_subscription(JointState, "drive", lambda m: drives.append(list(m.effort)),
                               sample_qos())
        pub = io.create_publisher(JointState, "osem", sample_qos())
        assert h.spin_until(lambda: pub.get_subscription_count() > 0, 10)
        msg = JointState(name=list(OSEM_NAMES), position=[1e-3] * 6)
        msg.header.stamp.sec = 1
        pub.publish(msg)
        assert h.spin_until(lambda: drives, 10)
        assert isinstance(node.switcher.sw.active, Spring)
        np.testing.assert_allclose(drives[0], -K * 1e-3 * np.ones(6), rtol=1e-12)


def test_registration_is_checked():
    with pytest.raises(ControllerError, match="already registered"):
        register_law("modal", Spring)
    with pytest.raises(ControllerError, match="non-empty"):
        register_law("", Spring)
    with pytest.raises(ControllerError, match="callable"):
        register_law("x", 3)
    with pytest.raises(ControllerError, match="unknown control law 'nope'"):
        make_controller("nope", FS)
    with pytest.raises(ControllerError, match="positive sample rate"):
        make_controller("off", float("nan"))
    assert registry.LAWS is LAWS


def test_the_stack_refuses_gains_that_would_overflow_a_law():
    stack = NodeLawStack(FS, law="simple")
    assert "in [0, 100]" in stack.check("simple", "damping", {"L": 1e308})
    assert "in [0, 100]" in stack.check("modal", "damping", {"Y": -1.0})
    assert stack.check("simple", "damping", {"L": 100.0}) is None
    stack.switch(stack.prepare("simple", "damping", {"L": 100.0}), ramp_time_s=0.0)
    assert np.all(np.isfinite(stack.step(np.full(6, 1e-6))))
