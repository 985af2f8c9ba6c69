"""Bad input on `osem` to a damping-node process running a real law: never a crash, never a
non-finite or out-of-limit drive; stale data ramps the drives to zero with a diagnostic."""

import math
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_runtime import sample_qos
from quad_msgs_tools.ros_testing import ProcessGroup, RosHarness, TopicLog, unique_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FS = 256.0
NS = "/bad"
LIMIT = 0.02


def test_bad_osem_input_is_survived(tmp_path):
    domain = unique_domain_id(71)
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        probe = h.node("probe", namespace=NS)
        log = TopicLog(probe).joint_states("drive", OSEM_NAMES, "effort")
        diags = []
        probe.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 50)
        pub = probe.create_publisher(JointState, "osem", sample_qos())
        procs.start("damping", "quad_damping.nodes.damping_node", ros_args=[
            "-r", f"__ns:={NS}", "-p", f"sample_rate_hz:={FS}", "-p", "control_law:=simple",
            "-p", f"output_limit_n:={LIMIT}", "-p", "stale_timeout_s:=0.3",
            "-p", "ramp_time_s:=0.5"])
        assert h.spin_until(lambda: pub.get_subscription_count() > 0
                            and probe.count_publishers(f"{NS}/drive") > 0, 60), \
            procs.output("damping")
        h.spin_for(0.5)
        rng = np.random.default_rng(4)
        k = 0

        def send(values, names=OSEM_NAMES, stamp_k=None):
            nonlocal k
            msg = JointState()
            msg.name = list(names)
            msg.position = [float(v) for v in values]
            kk = k if stamp_k is None else stamp_k
            qm.ns_to_stamp(round(kk * 1e9 / FS), msg.header.stamp)
            pub.publish(msg)
            k = max(k, kk) + 1
            if k % 8 == 0:
                h.spin_for(0.001)

        for _ in range(200):                     # good, with a large kick-like swing
            send(1e-4 * rng.standard_normal(6))
        bad = [
            [math.nan] * 6, [math.inf, 0, 0, 0, 0, -math.inf], [1e-5] * 5, [1e-5] * 7,
            [1e300] * 6,
        ]
        for v in bad:
            send(v)
        send([1e-5] * 6, names=["F1", "F2", "F3", "LF", "RT", "XX"])
        send([1e-5] * 6, names=["F1", "F1", "F3", "LF", "RT", "SD"])
        send([1e-5] * 6, stamp_k=3)              # out of order
        send([1e-5] * 6, stamp_k=k - 1)          # duplicate stamp
        for _ in range(100):
            send(1e-4 * rng.standard_normal(6))
        n_sent_ok = 200 + len(bad) + 2 + 100     # samples that must be answered
        assert h.spin_until(lambda: len(log.arrays["drive"]) >= n_sent_ok, 20)
        # now silence: stale -> the drive ramps to zero and the diagnostics say why
        t_silent = time.monotonic()

        def stale_reports():
            return [s for d in diags for s in d.status
                    if s.hardware_id == NS and "stale" in s.message]
        # wait for what must happen (stale reported, the ramp down to zero published),
        # not for a fixed time: the timers run late on a loaded machine
        assert h.spin_until(lambda: stale_reports() and len(log.arrays["drive"]) > n_sent_ok
                            and not np.any(log.arrays["drive"][-1]), 30), procs.output("damping")
        U, _ = log.array("drive")
        stale = stale_reports()
        assert procs.alive() == ["damping"], procs.output("damping")
        codes = procs.stop()
    assert codes == {"damping": 0}, procs.output("damping")
    assert "Traceback" not in procs.output("damping")
    assert np.all(np.isfinite(U)) and np.all(np.abs(U) <= LIMIT)
    assert np.max(np.abs(U)) == LIMIT                  # the swing did saturate
    assert len(U) > n_sent_ok                          # stale ramp drives were published
    assert np.all(U[-1] == 0.0)                        # ... down to zero
    tail = np.abs(U[n_sent_ok:]).max(axis=1)
    assert np.all(np.diff(tail) <= 1e-15)              # monotone ramp
    assert stale and "no osem" in stale[0].message and stale[0].level == b"\x01"
    assert time.monotonic() - t_silent > 0
