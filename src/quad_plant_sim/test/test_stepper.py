"""The run bookkeeping of the simulator node (quad_plant_sim.stepper), pure, no ROS.

Wall times are injected: no sleeps, no clock.
"""

import pytest

from quad_plant_sim.scenario import Kick
from quad_plant_sim.stepper import StartGate, Stepper

FS = 256.0
DT_NS = 3906250          # 1e9 / 256


def lockstep(n_total=4, **kw):
    s = Stepper(FS, "lockstep", n_total=n_total, timeout_s=0.5, **kw)
    s.start(100.0)
    return s


def run_to(s, k):
    """Answer every sample until sample k is published (realtime or lockstep)."""
    while s.k < k:
        s.published(100.0 + s.k / FS)
        s.drive(s.stamp_ns(), 100.0 + s.k / FS + 1e-4)
        s.advance()
    s.published(100.0 + s.k / FS)


def test_stamps_are_rounded_nanoseconds():
    s = Stepper(FS)
    assert [s.stamp_ns(k) for k in (0, 1, 3)] == [0, DT_NS, 3 * DT_NS]
    assert Stepper(3.0).stamp_ns(1) == 333333333       # round(1e9 / 3)
    s.advance(2)
    assert s.stamp_ns() == 2 * DT_NS and s.t == 2 / FS


def test_lockstep_handshake_reply_advances_and_counts_latency():
    s = lockstep()
    assert s.started and s.t_start == 100.0 and s.awaiting is None
    assert s.published(100.0) == 0 and s.awaiting == 0 and not s.got_reply
    assert s.drive(0, 100.002) == (True, True)
    assert s.got_reply and list(s.latencies) == [pytest.approx(0.002)]
    assert s.advance() is False and s.k == 1 and s.cycles == 1
    assert s.published(100.01) == DT_NS
    assert s.missed == s.late == 0


def test_lockstep_late_and_repeated_drives_are_late_and_not_used():
    s = lockstep()
    s.published(100.0)
    assert s.drive(DT_NS, 100.001) == (False, False)      # not the awaited stamp
    assert s.late == 1 and not s.got_reply
    assert s.drive(0, 100.002) == (True, True)
    assert s.drive(0, 100.003) == (False, False)          # a second reply
    assert s.late == 2 and len(s.latencies) == 1
    assert Stepper(FS).drive(0, 1.0) == (False, False)    # before the start: nothing awaited


def test_lockstep_timeout_counts_one_miss_per_overdue_sample():
    s = lockstep()
    assert s.timed_out(100.0) is False                    # nothing published yet
    s.published(100.0)
    assert s.timed_out(100.5) is False                    # exactly the timeout: not yet
    assert s.timed_out(100.5001) is True and s.missed == 1
    s.advance()
    s.published(100.6)
    assert s.timed_out(100.7) is False
    s.drive(DT_NS, 100.7)
    assert s.timed_out(200.0) is False                    # answered
    assert Stepper(FS, timeout_s=0.5).timed_out(1e9) is False     # not started


def test_run_completes_once_at_n_total():
    s = lockstep(n_total=3)
    run_to(s, 2)
    assert s.drive(2 * DT_NS, 100.02) == (True, True)
    assert s.advance() is True
    assert s.done and s.awaiting is None and s.k == s.cycles == 3
    assert s.advance(0) is False and s.k == 3            # nothing more
    assert s.drive(2 * DT_NS, 100.03) == (False, False) and s.late == 1
    assert s.timed_out(1e9) is False and s.tick() is False
    summary = s.summary()
    lat = {k: summary.pop(k) for k in ("latency_p50_s", "latency_p99_s", "latency_max_s")}
    assert summary == {"type": "run_complete", "samples": 3, "missed_cycles": 0,
                       "late_ticks": 0, "late_drives": 1, "bad_drives": 0}
    assert lat == dict(zip(lat, s.latency_stats()))
    forever = lockstep(n_total=None)
    assert forever.advance(10_000) is False and not forever.done


def test_realtime_tick_counts_a_miss_without_a_reply():
    s = Stepper(FS, "realtime", n_total=10)
    s.start(0.0)
    s.published(0.0)
    assert s.tick() is True and s.missed == 1            # no drive for sample 0
    s.advance()
    s.published(1 / FS)
    s.drive(DT_NS, 1 / FS + 1e-4)
    assert s.tick() is True and s.missed == 1            # answered in time


def test_realtime_catch_up_stops_at_the_end_of_the_run():
    """10 periods late with 3 samples left: the due sample, then 2 of the 10."""
    s = Stepper(FS, "realtime", n_total=128)
    s.start(0.0)
    run_to(s, 125)
    assert s.tick() is True                   # no reply to sample 125: a miss
    assert s.advance() is False
    n = s.catch_up(10)
    assert n == 2 and s.late_ticks == 2 and s.missed == 3
    assert s.advance(n) is True and s.k == s.cycles == 128
    assert s.catch_up(5) == 0 and s.late_ticks == 2 and s.tick() is False


def test_realtime_periods_behind_follow_the_injected_clock():
    s = Stepper(FS, "realtime")
    s.start(50.0)
    s.advance(5)
    assert s.periods_behind(50.0 + 8.5 / FS) == 3        # 8 periods due, 5 stepped
    assert s.periods_behind(50.0 + 4.0 / FS) == -1
    assert s.catch_up(-1) == s.catch_up(0) == 0 and s.missed == 0
    assert s.catch_up(3) == 3 and s.missed == s.late_ticks == 3   # n_total None: no cap


def test_realtime_uses_late_drives_and_counts_their_latency():
    s = Stepper(FS, "realtime", publish_memory=2)
    s.start(0.0)
    s.published(1.0)                           # sample 0
    s.tick()
    s.advance()
    s.published(2.0)                           # sample 1: the drive of 0 is late now
    assert s.drive(0, 2.5) == (True, False)   # used (latest drive), latency from its publish
    assert s.late == 1 and list(s.latencies) == [1.5]
    assert s.drive(0, 2.6) == (True, False) and len(s.latencies) == 1   # counted once
    assert s.drive(DT_NS, 2.25) == (True, False) and list(s.latencies) == [1.5, 0.25]
    for k in (2, 3, 4):                       # only the last 2 publish times are kept
        s.advance()
        s.published(float(k + 1))
    s.drive(2 * DT_NS, 9.0)
    assert len(s.latencies) == 2 and s.late == 3


def test_latency_stats_percentiles_window_and_recent():
    s = Stepper(FS, latency_window=100)
    assert s.latency_stats() == (None, None, None)
    s.latencies.extend(float(i) for i in range(1, 201))   # the window keeps 101..200
    p50, p99, mx = s.latency_stats()
    assert (p50, p99, mx) == (150.5, pytest.approx(199.01), 200.0)
    assert s.latency_stats(last=3) == (199.0, pytest.approx(199.98), 200.0)


def test_kicks_scheduled_then_requested_each_once():
    s = Stepper(FS, kicks=["0.5:V:1e-6", Kick(0.5, "L", 2e-6)])
    assert s.kicks_due() == []
    s.request_kick("Y:2e-6:step")
    s.request_kick(Kick(None, "P", 1.0))
    assert s.kicks_due() == [Kick(None, "Y", 2e-6, "step"), Kick(None, "P", 1.0)]
    assert s.kicks_due() == []
    s.advance(128)
    s.request_kick("T:1")
    assert [(k.dof, k.t) for k in s.kicks_due()] == [("V", 0.5), ("L", 0.5), ("T", None)]
    with pytest.raises(ValueError, match="unknown DOF"):
        s.request_kick("Q:1")
    assert s.pending_kicks == []
    assert Stepper(FS).kicks_due() == []


def test_status_values_level_and_message():
    s = lockstep(n_total=3)
    values, level, msg = Stepper(FS).status(5.0)
    assert msg == "waiting for peers" and level == "OK" and values["rate_hz"] == 0.0
    run_to(s, 2)
    values, level, msg = s.status(102.0)
    assert set(values) == {"cycles", "missed_cycles", "late_drives", "bad_drives",
                           "late_ticks", "rate_hz", "sim_time_s", "mode", "latency_p50_s",
                           "latency_p99_s", "latency_max_s"}
    assert values["rate_hz"] == 1.0 and values["sim_time_s"] == 2 / FS
    assert values["mode"] == "lockstep" and values["latency_max_s"] == pytest.approx(1e-4)
    assert (level, msg) == ("OK", "running")
    assert s.timed_out(1e3)
    s.advance()
    values, level, msg = s.status(103.0)
    assert level == "WARN" and msg == "done; 1 of 3 cycles without a timely drive"
    assert values["missed_cycles"] == 1


def test_reset_forgets_the_run():
    s = Stepper(FS, "realtime", n_total=2)
    s.start(1.0)
    s.published(1.0)
    s.request_kick("L:1")
    s.bad_drives += 1
    s.tick()
    s.advance(2)
    s.reset()
    assert (s.k, s.cycles, s.missed, s.late, s.late_ticks, s.bad_drives) == (0,) * 6
    assert not s.started and not s.done and s.awaiting is None and s.got_reply
    assert s.t_start is None and not s.latencies and s.pending_kicks == []
    assert s.drive(0, 2.0) == (True, False) and not s.latencies   # no publish time kept


@pytest.mark.parametrize("kw, match", [
    (dict(fs=0.0), "sample rate"), (dict(fs=float("nan")), "sample rate"),
    (dict(mode="fast"), "mode"), (dict(n_total=-1), "n_total"), (dict(n_total=2.5), "n_total"),
    (dict(timeout_s=0.0), "timeout_s"), (dict(kicks=["1:L"]), "form"),
])
def test_bad_construction(kw, match):
    with pytest.raises(ValueError, match=match):
        Stepper(**{"fs": FS, **kw})


def test_start_gate_waits_for_the_peers_then_settles():
    g = StartGate((1, 2, 0), t0=10.0, start_wait_s=20.0, settle_s=0.3)
    assert g.check(10.1, (0, 2, 0)) is None
    assert g.check(11.0, (1, 2, 0)) is None               # matched: settling from 11.0
    assert g.check(11.29, (1, 3, 5)) is None
    assert g.check(11.3, (1, 2, 0)) == "ready"


def test_start_gate_waits_out_missing_peers():
    g = StartGate((1, 0, 1), t0=0.0, start_wait_s=20.0)
    assert g.check(19.99, (1, 0, 0)) is None
    assert g.check(20.0, (1, 0, 0)) == "waited_out"


def test_start_gate_without_peers_starts_at_once():
    g = StartGate((0, 0, 0), t0=0.0, start_wait_s=20.0, settle_s=0.3)
    assert g.settle_s == 0.0 and g.check(0.0, (0, 0, 0)) == "ready"
