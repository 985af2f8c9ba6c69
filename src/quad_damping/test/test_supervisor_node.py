"""The supervisor node with real rclpy nodes in one process.

A stand-in damping node (a plain node with the two parameters the supervisor sets)
records what the supervisor asks of it through the parameter service; synthetic OSEM
streams drive the state machine through SAFE -> DAMPING -> DAMPED -> TRIPPED -> ...
"""

import json

import numpy as np
import pytest
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_runtime import event_qos, sample_qos
from quad_msgs_tools.ros_testing import RosHarness
from quad_damping.nodes.supervisor_node import SupervisorNode
from quad_damping.supervisor import STATES

pytestmark = pytest.mark.ros

FS = 128.0


def _core_settings():
    """SupervisorConfig's own defaults as node parameters (the node's come from
    config/suite_params.yaml; these tests are written for the core's reference set)."""
    import math
    from quad_damping.supervisor import SupervisorConfig
    out = {}
    for k, v in vars(SupervisorConfig()).items():
        out[k] = [float(x) for x in v] if isinstance(v, tuple) else (
            -1.0 if isinstance(v, float) and math.isinf(v) else v)
    return out


def make_rig(h, tmp_path, **over):
    params = dict(_core_settings(), fs=FS, band_hz=[0.1, 10.0], rms_time_s=0.5, settle_rms_m=1e-6,
                  settle_hold_s=1.0, trip_rms_m=1e-4, trip_holdoff_s=1.0, engage_after_s=0.5,
                  evaluate_period_s=0.125, summary_path=str(tmp_path / "summary.json"),
                  # the synthetic streams come in bursts with pauses between: liveness has
                  # its own test
                  silence_timeout_s=1e3, silence_timeout_sim_s=1e3)
    params.update(over)
    sup = h.add(SupervisorNode(context=h.context, namespace="/quad", parameter_overrides=[
        Parameter(k, value=v) for k, v in params.items()]))
    damp = h.node("damping", namespace="/quad")
    damp.declare_parameter("damping_enabled", True)
    damp.declare_parameter("gain_state", "damping")
    sets = []

    def on_set(ps):
        bad = [p for p in ps if p.name == "gain_state" and p.value == "refuse_me"]
        if bad:
            return SetParametersResult(successful=False, reason="refused")
        sets.extend((p.name, p.value) for p in ps)
        return SetParametersResult(successful=True)
    damp.add_on_set_parameters_callback(on_set)
    io = h.node("io", namespace="/quad")
    pub = io.create_publisher(JointState, "osem", sample_qos())
    ev_pub = io.create_publisher(String, "events", event_qos())
    req_pub = io.create_publisher(String, "supervisor/request", 10)
    states, metrics = [], []
    io.create_subscription(String, "supervisor/state", lambda m: states.append(m.data),
                           event_qos(10))
    io.create_subscription(String, "supervisor/metrics", lambda m: metrics.append(m.data),
                           event_qos(10))
    assert h.spin_until(lambda: pub.get_subscription_count() > 0
                        and sup.client.services_are_ready(), 10)
    return sup, damp, sets, pub, ev_pub, req_pub, states, metrics


def send_block(h, pub, t0, Y, names=OSEM_NAMES):
    for i, y in enumerate(Y):
        msg = qm.array_to_jointstate(y, names, "position",
                                     stamp_ns=round((t0 + i / FS) * 1e9))
        pub.publish(msg)
        if i % 16 == 15:
            h.spin_for(0.002)
    h.spin_for(0.05)


def test_states_follow_settling_and_faults_and_drive_the_damping_node(tmp_path):
    with RosHarness() as h:
        sup, damp, sets, pub, ev_pub, _, states, metrics = make_rig(h, tmp_path)
        t = np.arange(int(20 * FS)) / FS
        Y = np.zeros((t.size, 6))
        kick = t >= 1.0
        Y[kick, 0] = 1e-5 * np.exp(-(t[kick] - 1.0) / 0.5) * np.sin(2 * np.pi * 1.0 * t[kick])
        fault = (t >= 7.0) & (t < 8.0)
        Y[fault, 3] = 1e-3 * np.sin(2 * np.pi * 3.0 * t[fault])
        ev_pub.publish(qm.json_to_string({"type": "kick", "t": 1.0, "dof": "L", "size": 1e-3}))
        ev_pub.publish(qm.json_to_string({"type": "law_switch", "t": 2.0, "from": "simple",
                                          "to": "modal"}))
        h.spin_for(0.1)
        send_block(h, pub, 0.0, Y)
        assert h.spin_until(lambda: states[-1:] == ["DAMPED"] and len(states) >= 5, 5), states
        assert states[:3] == ["SAFE", "DAMPING", "DAMPED"]
        assert states[3:] == ["TRIPPED", "DAMPING", "DAMPED"]
        # what the damping node was told, in order (the latest wish wins, so fast
        # successive states may merge into one request)
        assert h.spin_until(lambda: sets[-2:] == [("damping_enabled", True),
                                                  ("gain_state", "damped")], 5), sets
        assert sets[0] == ("damping_enabled", False)
        enabled = [v for n, v in sets if n == "damping_enabled"]
        assert enabled[:2] == [False, True]
        assert False in enabled[2:] and enabled[-1] is True      # tripped, then back
        assert damp.get_parameter("damping_enabled").value is True
        assert damp.get_parameter("gain_state").value == "damped"
        m = sup.metrics()
        assert m["n_trips"] == 1 and m["trips"][0]["channel"] == "LF"
        assert m["n_law_switches"] == 1
        (d,) = m["disturbances"]
        assert d["settle_time_s"] is not None and 0 < d["settle_time_s"] < 5
        sup.on_shutdown()
        summary = json.loads((tmp_path / "summary.json").read_text())
        assert summary["n_trips"] == 1 and summary["state"] == "DAMPED"
        assert set(summary["time_in_state_s"]) == set(STATES)
        assert h.spin_until(lambda: metrics, 2)
        assert json.loads(metrics[-1])["namespace"] == "/quad"


def test_requests_and_refusals(tmp_path):
    with RosHarness() as h:
        sup, damp, sets, pub, _, req_pub, states, _ = make_rig(
            h, tmp_path, engage_after_s=-1.0, damped_gain_state="refuse_me")
        t = np.arange(int(1 * FS)) / FS
        send_block(h, pub, 0.0, np.zeros((t.size, 6)))
        assert h.spin_until(lambda: states == ["SAFE"], 5), states
        req_pub.publish(String(data="BOGUS"))
        req_pub.publish(String(data="DAMPED"))
        h.spin_for(0.1)
        send_block(h, pub, 1.0, np.zeros((t.size, 6)))
        assert h.spin_until(lambda: states[-1] == "DAMPED", 3), states
        # the damping node refused the DAMPED gain state: counted, retried, not applied
        h.spin_for(0.2)
        send_block(h, pub, 2.0, np.zeros((t.size, 6)))
        # the refusal comes back through the parameter service: wait for it, not a
        # fixed time
        assert h.spin_until(lambda: sup.param_failures >= 1, 5), sup.param_failures
        assert damp.get_parameter("gain_state").value == "damping"


def test_bad_configuration_refuses_to_start(tmp_path):
    with RosHarness() as h:
        with pytest.raises(ValueError, match="below trip_rms_m"):
            SupervisorNode(context=h.context, parameter_overrides=[
                Parameter("settle_rms_m", value=1.0), Parameter("trip_rms_m", value=0.5)])


@pytest.mark.parametrize("clock", ["node", "wall"])
def test_a_stream_that_stops_trips_and_reports_error(tmp_path, clock):
    # The rows: a killed damping node (drive stops, osem flows) or simulator
    # (osem stops) left the supervisor DAMPED and OK. On wall time (realtime) and on
    # simulated time (lockstep, whose node clock stops with the simulator; no /clock here).
    from diagnostic_msgs.msg import DiagnosticArray
    over = (dict(silence_timeout_s=0.5) if clock == "node" else
            dict(silence_timeout_sim_s=0.5, use_sim_time=True))
    with RosHarness() as h:
        sup, damp, sets, pub, ev_pub, _, states, _ = make_rig(h, tmp_path, **over)
        diags, events = [], []
        io = h.node("probe", namespace="/quad")
        io.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 50)
        io.create_subscription(String, "events", events.append, event_qos())
        t = np.arange(int(1.0 * FS)) / FS
        send_block(h, pub, 0.0, np.zeros((t.size, 6)))
        assert h.spin_until(lambda: states[-1:] == ["DAMPING"], 5), states
        assert h.spin_until(lambda: states[-1:] == ["TRIPPED"], 5), states
        trip = sup.sup.metrics()["trips"][-1]
        assert trip["reason"] == "osem_silent" and trip["value"] >= 0.5
        assert h.spin_until(lambda: any(
            st.level == b"\x02" and "osem" in st.message and st.name == "/quad/supervisor"
            for d in diags for st in d.status), 3)
        assert h.spin_until(lambda: any(json.loads(m.data).get("type") == "stream_silent"
                                        for m in events), 3)
        # data again: the stream is alive, the trip may clear (the watchdog decides)
        send_block(h, pub, 1.0, np.zeros((int(3 * FS), 6)))
        assert "osem" not in sup.sup.silent


def test_streams_that_end_with_the_run_are_no_fault(tmp_path):
    with RosHarness() as h:
        sup, damp, sets, pub, ev_pub, _, states, _ = make_rig(h, tmp_path,
                                                              silence_timeout_s=0.3)
        t = np.arange(int(1.0 * FS)) / FS
        send_block(h, pub, 0.0, np.zeros((t.size, 6)))
        assert h.spin_until(lambda: states[-1:] == ["DAMPING"], 5), states
        ev_pub.publish(qm.json_to_string({"type": "run_complete", "t": 1.0}))
        assert h.spin_until(lambda: sup.run_over, 3)
        h.spin_for(1.0)
        assert states[-1] == "DAMPING" and not sup.sup.silent


def test_engage_disengage_and_reset_trip_services(tmp_path):
    from std_srvs.srv import Trigger
    with RosHarness() as h:
        sup, damp, sets, pub, _, _, states, _ = make_rig(h, tmp_path, engage_after_s=-1.0,
                                                         auto_recover=False)
        io = h.node("operator", namespace="/quad")
        cli = {n: io.create_client(Trigger, f"supervisor/{n}")
               for n in ("engage", "disengage", "reset_trip")}
        assert h.spin_until(lambda: all(c.service_is_ready() for c in cli.values()), 10)

        def call(name):
            return h.call(cli[name].call_async(Trigger.Request()))
        t0 = [0.0]

        def run(seconds, Y=None):
            n = int(seconds * FS)
            send_block(h, pub, t0[0], np.zeros((n, 6)) if Y is None else Y)
            t0[0] += n / FS
        run(0.5)
        assert h.spin_until(lambda: states == ["SAFE"], 5), states
        res = call("reset_trip")                  # not tripped: refused, nothing changes
        assert not res.success and "SAFE" in res.message
        res = call("engage")
        assert res.success and "DAMPING requested" in res.message
        run(0.5)
        assert h.spin_until(lambda: states[-1] in ("DAMPING", "DAMPED"), 3), states
        # a fault trips it; reset_trip asks for DAMPING again once the fault is gone
        n = int(1.0 * FS)
        tt = np.arange(n) / FS
        Y = np.zeros((n, 6))
        Y[:, 3] = 1e-3 * np.sin(2 * np.pi * 3.0 * tt)
        run(1.0, Y)
        assert h.spin_until(lambda: states[-1] == "TRIPPED", 3), states
        run(3.0)                                  # the fault is gone; no auto-recovery here
        assert states[-1] == "TRIPPED"
        assert call("reset_trip").success
        run(0.5)
        assert h.spin_until(lambda: states[-1] == "DAMPING", 3), states
        assert call("disengage").success
        run(0.5)
        assert h.spin_until(lambda: states[-1] == "SAFE", 3), states
        assert ("damping_enabled", False) in sets


def test_thresholds_change_at_run_time_and_filters_do_not(tmp_path):
    from rclpy.parameter import Parameter as P
    with RosHarness() as h:
        sup = make_rig(h, tmp_path)[0]
        (res,) = sup.set_parameters([P("trip_rms_m", value=2e-4)])
        assert res.successful and sup.sup.config.trip_rms_m == 2e-4
        (res,) = sup.set_parameters([P("clear_fraction", value=1.5)])      # range: [0, 1]
        assert not res.successful and sup.sup.config.clear_fraction != 1.5
        (res,) = sup.set_parameters([P("trip_rms_m", value=0.0)])          # validate: > 0
        assert not res.successful and "trip_rms_m" in res.reason
        assert sup.sup.config.trip_rms_m == 2e-4
        (res,) = sup.set_parameters([P("band_order", value=3)])            # read-only
        assert not res.successful
        (res,) = sup.set_parameters([P("redamp_rms_m", value=-1.0)])       # -1 = never
        assert res.successful and sup.sup.config.redamp_rms_m == float("inf")


def test_an_excitation_start_event_enters_measuring_and_its_end_leaves_it(tmp_path):
    with RosHarness() as h:
        sup, damp, sets, pub, ev_pub, req_pub, states, metrics = make_rig(h, tmp_path)
        send_block(h, pub, 0.0, np.zeros((int(4 * FS), 6)))
        assert h.spin_until(lambda: states[-1:] == ["DAMPED"], 5), states
        assert h.spin_until(lambda: sets[-1:] == [("gain_state", "damped")], 5), sets
        n = len(sets)
        ev_pub.publish(qm.json_to_string({"type": "excitation", "state": "start", "t": 4.0,
                                          "kind": "multisine", "dofs": ["L"]}))
        assert h.spin_until(lambda: states[-1:] == ["MEASURING"], 5), states
        # MEASURING keeps damping on with DAMPED's gains: nothing new to tell the node
        h.spin_for(0.3)
        assert sets[n:] == []
        ev_pub.publish(qm.json_to_string({"type": "excitation", "state": "end", "t": 5.0}))
        assert h.spin_until(lambda: states[-1:] == ["DAMPED"], 5), states
        m = sup.metrics()
        assert [x["end"] for x in m["measurements"]] == ["end"]
        assert sets[n:] == []


def test_the_channels_are_named_by_the_stream_a_triples_own(tmp_path):
    triple = ("T1", "T2", "T3", "LF", "RT", "SD")      # config/suspensions/small_triple
    with RosHarness() as h:
        sup, _, _, pub, _, _, states, _ = make_rig(h, tmp_path)
        t = np.arange(int(6 * FS)) / FS
        Y = np.zeros((t.size, 6))
        fault = (t >= 3.0) & (t < 4.0)
        Y[fault, 0] = 1e-3 * np.sin(2 * np.pi * 3.0 * t[fault])
        send_block(h, pub, 0.0, Y, names=triple)
        assert h.spin_until(lambda: "TRIPPED" in states, 5), states
        assert sup.channel_names == triple and sup.bad_samples == 0
        m = sup.metrics()
        assert m["trips"][0]["channel"] == "T1"
        assert list(m["osem_rms_m"]) == list(triple)
        # the names are fixed by the first sample: F1..SD are now not its channels
        send_block(h, pub, 6.0, np.zeros((2, 6)))
        assert h.spin_until(lambda: sup.bad_samples == 2, 5), sup.bad_samples
        assert sup.channel_names == triple
