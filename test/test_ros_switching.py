"""Runtime law switching in a running multi-process system.

Simulator and damping node run as separate processes in lockstep. This test process
first tries invalid values through the parameter service (``AsyncParameterClient``:
unknown law, negative ramp, non-finite gain), which must be rejected with a reason and
leave the node as it was; the node then switches multimode (simple) -> modal -> hybrid
-> off at set simulated times from its ``law_schedule``, which sets its own
``control_law`` through the same validation and apply path at the exact sample. (A
switch sent through the service from outside lands after the service's wall latency
times the run's speed: two such switches 18 s apart once overlapped their 16 s of
pre-roll and cross-fade on a loaded machine, and this test failed.)

Drive step at a switch. During a cross-fade the drive is ``u = (1 - a) u_old + a u_new``;
the step the switch itself adds to a sample is ``|a[k] - a[k-1]| |u_new - u_old|`` (an
abrupt switch: the whole ``|u_new - u_old|`` at once), while the rest of the drive's
change is each law's own motion. Lockstep runs are deterministic, so ``u_old`` and
``u_new`` are recomputed here from the OSEM samples the ROS run recorded: the law stack
is replayed up to the switch, then run on without the switch and with an immediate one.
``a`` is then read off the ROS drive itself (least squares per sample) -- it must rise
monotonically from 0 to 1 -- and the largest step must stay below 1 % of each coil's
drive rms. The whole ROS drive must also equal the offline closed loop with the same
switches (``quad_damping.design.closedloop.simulate``), to 1e-9.
"""

import copy
import math

import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosgraph_msgs.msg import Clock

from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_runtime import sample_qos
from quad_msgs_tools.ros_testing import ProcessGroup, RosHarness, TopicLog, unique_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FS = 256.0
NS = "/sw"
RAMP = 8.0
SCHEDULE = [(12.0, "modal"), (30.0, "hybrid"), (48.0, "off")]
DURATION = 66.0
# Lockstep paces on the damping node only: the probe may lag behind the run, and a
# reliable keep-last writer or reader drops its oldest samples once a reader lags by more
# than its depth (a loaded CI run lost 1422 of 16896 drives at depth 1000). Every sample
# of the run is compared, so both sides keep the whole run.
DEPTH = int(DURATION * FS) + 16
START_LAW = "simple"


def test_switch_sequence_is_bumpless_and_invalid_values_change_nothing(tmp_path):
    domain = unique_domain_id(51)
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        probe = h.node("probe", namespace=NS)
        log = TopicLog(probe, depth=DEPTH).joint_states("drive", OSEM_NAMES, "effort").strings("events")
        log.joint_states("osem", OSEM_NAMES)
        clock = {"t": 0.0}

        def on_clock(m):
            clock["t"] = m.clock.sec + 1e-9 * m.clock.nanosec
        probe.create_subscription(Clock, "/clock", on_clock, sample_qos())
        client = AsyncParameterClient(probe, "damping")
        procs.start("damping", "quad_damping.nodes.damping_node", ros_args=[
            "-r", f"__ns:={NS}", "-p", f"sample_rate_hz:={FS}", "-p", f"control_law:={START_LAW}",
            "-p", f"ramp_time_s:={RAMP}", "-p", "use_sim_time:=true",
            "-p", "law_schedule:='" + ",".join(f"{t!r}:{law}" for t, law in SCHEDULE) + "'",
            "-p", "output_limit_n:=100.0", "-p", f"history_depth:={DEPTH}",
            # compared with the offline law, which has no plausibility range: readings of
            # this run go beyond the default +-1 mm
            "-p", "osem_range_m:=1.0"])
        # the probe must hear the damping node before the run starts (no lost drives)
        assert h.spin_until(lambda: h.nodes[0].count_publishers(f"{NS}/drive") > 0, 60), \
            procs.output("damping")
        assert client.wait_for_services(timeout_sec=60), procs.output("damping")

        def call(fut):
            return h.call(fut, 20.0)

        # --- invalid values through the parameter service: rejected with a reason,
        # nothing changes (before the run, so that no scheduled switch can land between
        # the sets and the read-back, whatever the machine's load)
        for name, value, match in [("control_law", "pid", "unknown control_law"),
                                   ("ramp_time_s", -1.0, "ramp_time_s"),
                                   ("gain.L", math.nan, "gain.L"),
                                   ("gain.Y", math.inf, "gain.Y")]:
            res = call(client.set_parameters([Parameter(name, value=value)]))
            assert not res.results[0].successful
            assert match in res.results[0].reason
        got = call(client.get_parameters(["control_law", "ramp_time_s", "gain.L", "gain.Y"]))
        assert [v.string_value for v in got.values[:1]] == [START_LAW]
        assert [v.double_value for v in got.values[1:]] == [RAMP, 1.0, 1.0]

        procs.start("sim", "quad_plant_sim.sim_node", ros_args=[
            "-r", f"__ns:={NS}", "-p", "mode:=lockstep", "-p", f"sample_rate_hz:={FS}",
            "-p", "seed:=5", "-p", f"duration_s:={DURATION}", "-p", "kicks:=['1.0:L:1e-3', '1.0:Y:1e-4']",
            "-p", "wait_for_subscribers:=2", "-p", "lockstep_timeout_s:=10.0",
            "-p", "wait_for_event_readers:=1", "-p", f"history_depth:={DEPTH}",
            "-p", "exit_when_done:=true"])

        # --- the switch sequence: the node's schedule, at set simulated times
        # generous: on a loaded 2-core machine lockstep may drop to ~100 steps/s
        assert h.spin_until(lambda: log.events("events", "run_complete")
                            or len(procs.alive()) < 2, 400), procs.output("sim")
        h.spin_for(0.5)
        assert log.events("events", "run_complete"), \
            procs.output("sim") + procs.output("damping")
        h.spin_for(0.5)
        assert log.events("events", "run_complete")[0]["missed_cycles"] == 0
        n_run = int(log.events("events", "run_complete")[0]["samples"])
        # wait for the probe to have taken every sample (not for a fixed time)
        assert h.spin_until(lambda: all(len(log.arrays[t]) >= n_run
                                        for t in ("osem", "drive")), 60), log.summary()
        U, stamps = log.array("drive")
        Y, _ = log.array("osem")
        switches = log.events("events", "law_switch")
        procs.wait("sim", 60)                     # exit_when_done: it ends by itself
        codes = procs.stop()
    assert codes == {"damping": 0, "sim": 0}
    assert [(e["from"], e["to"]) for e in switches] == [
        (START_LAW, "modal"), ("modal", "hybrid"), ("hybrid", "off")]
    n = int(DURATION * FS)
    assert U.shape == (n, 6) and np.all(np.isfinite(U))
    assert Y.shape == (n, 6)
    rms = U[: int(SCHEDULE[-1][0] * FS)].std(axis=0)
    assert np.all(rms > 0)
    # each switch was applied from the sample stamped at its scheduled time
    ks = [int(round(e["t"] * FS)) for e in switches]
    assert ks == [int(round(t * FS)) for t, _ in SCHEDULE]
    laws = [law for _, law in SCHEDULE]

    def offline(n_switches):
        from quad_damping.design import closedloop
        return closedloop.simulate(
            START_LAW, DURATION, FS, seed=5, gain_state="damping",
            kick=[{"dof": "L", "size": 1e-3, "t_s": 1.0}, {"dof": "Y", "size": 1e-4, "t_s": 1.0}],
            switch_at=[{"t_s": k / FS, "law": law, "ramp_time_s": RAMP}
                       for k, law in zip(ks[:n_switches], laws[:n_switches])]).drive

    full = offline(3)
    np.testing.assert_allclose(U, full, rtol=0, atol=1e-9 * np.abs(full).max())

    from quad_damping.control.switching import LawSwitcher
    sw = LawSwitcher(fs=FS, ramp_time_s=RAMP, law=START_LAW, gain_state="damping")
    n_fade = int(round(RAMP * FS))
    n_pre = n_fade                        # the switcher's default pre-roll: one ramp time
    act_inv = np.linalg.inv(sw.active.bank.actuation)    # coil drive -> Euler force
    worst, k_done = [], 0
    for i, k in enumerate(ks):
        for j in range(k_done, k):        # replay the law stack up to switch i
            sw.step(Y[j])
        k_done = k
        old, new = copy.deepcopy(sw), copy.deepcopy(sw)
        new.switch(law=laws[i], ramp_time_s=0.0)    # warm-started on the same history
        win = range(k, k + n_pre + n_fade + 4)

        def told(s, j):
            # a law with a model is told the force applied (the switcher's hook)
            u = s.step(Y[j])
            s.observe_applied(act_inv @ U[j])
            return u
        u_old = np.array([told(old, j) for j in win])
        u_new = np.array([told(new, j) for j in win])
        du = u_new - u_old
        a = np.einsum("ij,ij->i", U[k: win.stop] - u_old, du) / np.einsum("ij,ij->i", du, du)
        assert np.all(np.abs(a[:n_pre]) < 1e-9) and np.all(np.abs(a[-3:] - 1) < 1e-9), a
        assert np.all(np.diff(a) > -1e-9)                 # monotone cross-fade
        np.testing.assert_allclose(U[k: win.stop], (1 - a)[:, None] * u_old + a[:, None] * du
                                   + a[:, None] * u_old, atol=1e-12 * np.abs(U).max())
        step = np.abs(np.diff(a))[:, None] * np.abs(du[1:])
        worst.append(float(np.max(step / rms)))
        sw.switch(law=laws[i], ramp_time_s=RAMP)
    print(f"largest drive step / rms per switch: {worst}")
    assert max(worst) < 0.01, f"largest drive step / rms per switch: {worst}"
    # after 'off' has faded in (pre-roll + ramp), the drive is zero
    k_off = ks[-1] + n_pre + n_fade + 2
    assert np.all(U[k_off:] == 0.0)
