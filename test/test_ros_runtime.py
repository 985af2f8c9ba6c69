"""Node processes start, report bad parameters with a reason, and stop cleanly on SIGINT."""

import signal
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray

from quad_msgs_tools import messages as qm
from quad_msgs_tools.ros_testing import ProcessGroup, RosHarness, unique_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_sim_process_runs_reports_and_stops_on_sigint(tmp_path):
    domain = unique_domain_id(31)
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        procs.start("sim", "quad_plant_sim.sim_node", ros_args=[
            "-r", "__ns:=/rt", "-p", "mode:=realtime", "-p", "lockstep_peers:=0",
            "-p", "sample_rate_hz:=128.0"])
        diags = []
        node = h.node("watch")
        node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
        assert h.spin_until(lambda: any(s.hardware_id == "/rt" and
                                        int(qm.diagnostic_values(s)[0]["cycles"]) > 50
                                        for d in diags for s in d.status), 30), \
            procs.output("sim")
        t0 = time.monotonic()
        codes = procs.stop(["sim"])
        assert codes["sim"] == 0, procs.output("sim")
        assert time.monotonic() - t0 < 5.0
        assert "Traceback" not in procs.output("sim")


def test_bad_parameter_exits_nonzero_with_the_reason(tmp_path):
    with ProcessGroup(unique_domain_id(32), log_dir=str(tmp_path)) as procs:
        procs.start("sim", "quad_plant_sim.sim_node", ros_args=["-p", "mode:=sideways"])
        assert procs.wait("sim", 60) == 1
        assert "mode must be one of" in procs.output("sim")


def test_second_signal_forces_exit(tmp_path):
    with ProcessGroup(unique_domain_id(33), log_dir=str(tmp_path)) as procs:
        p = procs.start("sim", "quad_plant_sim.sim_node", ros_args=[
            "-p", "mode:=lockstep", "-p", "lockstep_peers:=5", "-p", "start_wait_s:=1000.0"])
        time.sleep(4.0)
        p.send_signal(signal.SIGTERM)
        assert procs.wait("sim", 10) == 0, procs.output("sim")


def test_periodic_thread_keeps_a_drift_free_grid():
    import threading
    from quad_msgs_tools.node_runtime import PeriodicThread
    ticks = []

    def cb(late):
        ticks.append((time.perf_counter(), late))
        if late == 0 and len(ticks) == 10:
            time.sleep(0.035)              # oversleep by 7 periods of 5 ms
        return len(ticks) < 80
    th = PeriodicThread(0.005, cb, threading.Lock())
    th.start()
    th._thread.join(5.0)
    assert not th._thread.is_alive() and len(ticks) == 80
    covered = sum(1 + late for _, late in ticks)
    span = (ticks[-1][0] - th.t0) / 0.005
    assert abs(covered - span) <= 1.5               # every period accounted for
    assert sum(late for _, late in ticks) >= 6      # the overslept ones reported late
    with pytest.raises(ValueError):
        PeriodicThread(0.0, cb)


def test_a_process_that_ends_by_itself_delivers_its_last_event(tmp_path):
    """run_complete is published just before the simulator exits (exit_when_done); a
    reader that was matched when the run started gets it, in another process. Five runs
    in a row (twenty in the flake hunt, docs/testing.md).

    What was lost before (2 of 12 runs here): the simulator's events writer had not
    matched the probe's reader when it published (its subscription count was 0; DDS
    discovery of a new participant takes a variable few hundred ms, and the run was
    0.5 s), so nothing was sent and the process was gone before discovery could hand
    over the transient-local copy. ``wait_for_event_readers`` makes the match a
    precondition of the run; the acknowledgement wait at exit (node_runtime.
    flush_publishers) then guarantees the delivery. The summary file is the path that
    needs no delivery at all (bring-up reads it when the event does not come).
    """
    import json
    from quad_msgs_tools.ros_testing import TopicLog
    domain = unique_domain_id(34)
    with RosHarness(domain) as h:
        log = TopicLog(h.node("probe", namespace="/fin")).strings("events")
        for i in range(5):
            summary = tmp_path / f"sim_summary_{i}.json"
            with ProcessGroup(domain, log_dir=str(tmp_path / str(i))) as procs:
                procs.start("sim", "quad_plant_sim.sim_node", ros_args=[
                    "-r", "__ns:=/fin", "-p", "mode:=realtime", "-p", "lockstep_peers:=0",
                    "-p", "wait_for_subscribers:=0", "-p", "wait_for_event_readers:=1",
                    "-p", "duration_s:=0.5", "-p", f"summary_path:={summary}",
                    "-p", "sample_rate_hz:=128.0", "-p", "exit_when_done:=true"])
                assert procs.wait("sim", 60) == 0, procs.output("sim")
                # the writer waited for the acknowledgement before exiting: the event is
                # here already or in this process's queue, not on the wire
                assert h.spin_until(lambda: len(log.events("events", "run_complete")) > i,
                                    2.0), procs.output("sim")
                got = json.loads(summary.read_text())
                assert got["samples"] == 64 and got["type"] == "run_complete"
                assert log.events("events", "run_complete")[i]["samples"] == 64
