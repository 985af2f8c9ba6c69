"""The supervisor in a running multi-process system: DAMPED after a kick, TRIPPED under an
injected OSEM fault, recovery back to DAMPED; metrics on the topic and in the summary."""

import json
from pathlib import Path

import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock

from quad_msgs_tools import messages as qm
from quad_msgs_tools.node_runtime import sample_qos
from quad_msgs_tools.ros_testing import ProcessGroup, RosHarness, TopicLog, unique_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FS = 256.0
NS = "/supv"
FAULT_ON, FAULT_OFF = 40.0, 44.0
# The trip's saturated burst (~0.12 s of +-0.1 N before the cut) excites the lowest L, V
# and T modes, whose 1/e times with the default `simple` law are 42-55 s (docs/multimode.md).
# Back in DAMPING at ~56 s, the OSEM BLRMS took 54-140 s to settle below settle_rms_m in
# eight timed runs (two 160 s runs ended before it did): the spread follows the ~10 ms
# (lockstep, wall-time) jitter of when the fault and the supervisor's cut land. 300 s
# leaves over 100 s (two 1/e times) beyond the slowest.
DURATION = 300.0
# Lockstep paces on the damping node only, and the supervisor may lag it: every node keeps
# the whole run (a keep-last reader that lags by more than its depth loses samples), and
# the test waits for the supervisor to have evaluated the last sample before stopping it
# (a loaded run stopped it 1.84 s of samples behind: time in states summed to 298.16 s).
DEPTH = int(DURATION * FS) + 16


def test_kick_settles_fault_trips_and_recovers(tmp_path):
    domain = unique_domain_id(61)
    summary = tmp_path / "supervisor.json"
    params = ["--params-file", str(Path(__file__).resolve().parents[1] / "config" /
                                   "suite_params.yaml")]
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        probe = h.node("probe", namespace=NS)
        log = TopicLog(probe).strings("supervisor/state").strings("events")
        log.strings("supervisor/metrics")
        clock = {"t": 0.0}
        probe.create_subscription(Clock, "/clock", lambda m: clock.update(
            t=m.clock.sec + 1e-9 * m.clock.nanosec), sample_qos())
        sim_params = AsyncParameterClient(probe, "sim")
        ns = ["-r", f"__ns:={NS}"] + params + ["-p", f"history_depth:={DEPTH}"]
        diags = []
        probe.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 50)

        def supervisor_at_end():
            t_end = (int(DURATION * FS) - 1) / FS
            return any(st.hardware_id == NS and st.name == f"{NS}/supervisor"
                       and float(qm.diagnostic_values(st)[0].get("t_last_s", -1)) >= t_end - 0.1
                       for d in diags[-20:] for st in d.status)
        procs.start("damping", "quad_damping.nodes.damping_node", ros_args=ns + [
            "-p", f"sample_rate_hz:={FS}", "-p", "use_sim_time:=true",
            "-p", "damping_enabled:=false"])
        procs.start("supervisor", "quad_damping.nodes.supervisor_node", ros_args=ns + [
            "-p", f"fs:={FS}", "-p", "use_sim_time:=true", "-p", f"summary_path:={summary}",
            "-p", "metrics_period_s:=2.0"])
        procs.start("sim", "quad_plant_sim.sim_node", ros_args=ns + [
            "-p", "mode:=lockstep", "-p", f"sample_rate_hz:={FS}", "-p", "seed:=2",
            "-p", f"duration_s:={DURATION}", "-p", "kicks:=['5.0:L:1e-3']",
            "-p", "wait_for_subscribers:=2", "-p", "exit_when_done:=true",
            "-p", "wait_for_event_readers:=2",
            "-p", "fault_channel:=F1", "-p", "fault_frequency_hz:=3.0"])
        assert sim_params.wait_for_services(timeout_sec=60), procs.output("sim")
        assert h.spin_until(lambda: clock["t"] >= FAULT_ON, 240), procs.output("supervisor")
        states_before = [s for s in log.json["supervisor/state"]]
        res = h.call(sim_params.set_parameters([Parameter("fault_amplitude_m", value=3e-3)]))
        assert res.results[0].successful
        assert h.spin_until(lambda: clock["t"] >= FAULT_OFF, 120)
        res = h.call(sim_params.set_parameters([Parameter("fault_amplitude_m", value=0.0)]))
        assert res.results[0].successful
        assert h.spin_until(lambda: log.events("events", "run_complete"), 400)
        assert h.spin_until(supervisor_at_end, 120), (procs.output("supervisor"), [
            (st.name, st.message, qm.diagnostic_values(st)[0].get("t_last_s"))
            for d in diags[-12:] for st in d.status])
        h.spin_for(1.0)
        states = log.json["supervisor/state"]
        # when the damping node applied each enable / cut, and when the fault changed
        # (simulated time): what a failure needs to tell load-dependent delays apart
        timeline = [(e.get("type"), e.get("t"), e.get("value", e.get("amplitude_m")))
                    for e in log.json["events"]
                    if e.get("type") in ("damping_enabled", "fault", "trip")]
        codes = procs.stop()
        logs = {n: procs.output(n) for n in procs.procs}
    assert codes == {"damping": 0, "supervisor": 0, "sim": 0}, logs
    seq = [s for i, s in enumerate(states) if i == 0 or s != states[i - 1]]
    m = json.loads(summary.read_text())
    brief = {k: m[k] for k in ("state", "t", "time_in_state_s", "trips", "osem_blrms_m",
                               "transitions")}
    brief["timeline"] = timeline
    assert seq[:3] == ["SAFE", "DAMPING", "DAMPED"], (seq, logs["supervisor"])
    assert states_before[-1] == "DAMPED"
    assert seq[3:] == ["TRIPPED", "DAMPING", "DAMPED"], (seq, brief)
    assert m["state"] == "DAMPED" and m["n_trips"] == 1
    assert m["trips"][0]["reason"] == "osem_blrms" and m["trips"][0]["channel"] == "F1"
    # the fault is set through the simulator's parameter service at clock >= FAULT_ON and
    # lands after the service's wall latency times the run's speed: the trip is judged
    # from when the simulator applied it (its fault event), not from FAULT_ON
    t_fault = next(t for kind, t, amp in timeline if kind == "fault" and amp and amp > 0)
    assert FAULT_ON <= t_fault
    assert t_fault <= m["trips"][0]["t"] <= t_fault + 2.0, brief
    (kick,) = m["disturbances"]
    assert kick["t"] == 5.0 and 0 < kick["settle_time_s"] < FAULT_ON - 5.0
    assert sum(m["time_in_state_s"].values()) == pytest.approx(DURATION, abs=1.0)
    assert m["param_failures"] == 0
