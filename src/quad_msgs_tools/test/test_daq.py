"""The bridge's pure parts: the fake DAQ's model and the drive deadline (no rclpy).

Time is a fake clock the tests move by hand, so every verdict here is exact: no test
depends on how fast the machine is.
"""

import math

import numpy as np
import pytest

from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.daq import (DEFAULT_FAKE_OFFSET_M, DaqBackend, DaqError, DriveDeadline,
                                 FakeDaq, VERDICTS)

FS = 256.0
T_NS = round(1e9 / FS)            # one sample period [ns]
T0 = 1_700_000_000_000_000_000    # a Unix-epoch start time [ns]


class Clock:
    """A hand-moved clock [ns]."""

    def __init__(self, t=T0):
        self.t = t

    def __call__(self):
        return self.t


def fake(clock, **kw):
    d = FakeDaq(1.0 / FS, clock_ns=clock, **kw)
    d.open()
    return d


# ---------------------------------------------------------------- the fake DAQ

def test_fake_daq_is_a_backend_with_the_osem_channels():
    d = FakeDaq(1.0 / FS)
    assert isinstance(d, DaqBackend)
    assert d.channels == OSEM_NAMES
    assert d.sample_period_s == 1.0 / FS
    with pytest.raises(TypeError):
        DaqBackend()                 # abstract: a lab must implement the interface


def test_fake_static_gain_and_offset_in_osem_order():
    c = Clock()
    g = np.arange(36, dtype=float).reshape(6, 6) * 1e-4
    d = fake(c, gain_m_per_n=g)
    t, y = d.read_adc()
    assert t == T0
    np.testing.assert_array_equal(y, DEFAULT_FAKE_OFFSET_M)   # zero force: the offsets
    u = np.array([0.1, -0.2, 0.3, 0.0, 0.05, -0.01])
    c.t += 10
    d.write_dac(u)
    c.t += T_NS
    _, y = d.read_adc()
    np.testing.assert_allclose(y, np.asarray(DEFAULT_FAKE_OFFSET_M) + g @ u, rtol=1e-15)


def test_fake_first_order_response_is_exact_for_held_forces():
    c = Clock()
    tau = 0.05
    d = fake(c, gain_m_per_n=2e-3, time_constant_s=tau, offset_m=0.0)
    d.write_dac(np.ones(6))
    c.t += 20_000_000                       # 20 ms
    d.write_dac(np.zeros(6))                # released after 20 ms
    c.t += 30_000_000                       # read 30 ms later
    _, y = d.read_adc()
    x20 = 1 - math.exp(-0.020 / tau)
    np.testing.assert_allclose(y, 2e-3 * x20 * math.exp(-0.030 / tau), rtol=1e-12)


def test_fake_noise_is_deterministic_for_a_seed():
    def run(seed):
        c = Clock()
        d = fake(c, noise_m=1e-6, seed=seed)
        out = []
        for _ in range(50):
            c.t += T_NS
            out.append(d.read_adc()[1])
        return np.array(out)
    a, b, other = run(3), run(3), run(4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, other)
    assert 0.5e-6 < np.std(a - np.asarray(DEFAULT_FAKE_OFFSET_M)) < 2e-6


def test_fake_records_every_write_with_its_time_and_refuses_bad_ones():
    c = Clock()
    d = fake(c, record_limit=3)
    for k in range(5):
        c.t = T0 + k * T_NS
        d.write_dac(np.full(6, k * 0.01))
    assert d.n_writes == 5
    assert [t for t, _ in d.writes] == [T0 + k * T_NS for k in (2, 3, 4)]
    np.testing.assert_array_equal(d.writes[-1][1], np.full(6, 0.04))
    for bad in (np.full(6, np.nan), np.ones(5), [0, 0, 0, 0, 0, np.inf]):
        with pytest.raises(DaqError):
            d.write_dac(bad)
    np.testing.assert_array_equal(d.applied, np.full(6, 0.04))   # nothing changed
    d.close()
    with pytest.raises(DaqError, match="not open"):
        d.read_adc()
    with pytest.raises(DaqError, match="not open"):
        d.write_dac(np.zeros(6))


def test_fake_default_clock_is_epoch_nanoseconds_and_never_goes_back():
    import time
    d = FakeDaq(1.0 / FS)
    with d:
        a = d.read_adc()[0]
        b = d.now_ns()
        assert abs(a - time.time_ns()) < 60 * 10**9     # looks like system time
        assert b >= a
        c = d.read_adc()[0]
        assert a <= c <= d.now_ns()


def test_fake_stamps_lie_on_the_sample_grid():
    c = Clock()
    d = fake(c)                         # the grid starts at open(): T0
    jitter = [0, 10_000, T_NS - 1, 1_500_000, 3]
    stamps = []
    for k, j in enumerate(jitter, start=1):
        c.t = T0 + k * T_NS + j
        stamps.append(d.read_adc()[0])
    assert stamps == [T0 + k * T_NS for k in range(1, 6)]
    c.t = T0 + 7 * T_NS + T_NS // 2     # a read late by 1.5 periods: sample 7
    assert d.read_adc()[0] == T0 + 7 * T_NS
    assert d.read_adc()[0] == T0 + 7 * T_NS      # the same sample again
    r = fake(Clock(T0 + 123), grid=False)
    assert r.read_adc()[0] == T0 + 123


@pytest.mark.parametrize("kw", [dict(gain_m_per_n=np.ones(5)), dict(time_constant_s=-1),
                                dict(noise_m=math.nan), dict(offset_m=[math.inf] * 6)])
def test_fake_refuses_bad_settings(kw):
    with pytest.raises(ValueError):
        FakeDaq(1.0 / FS, **kw)
    with pytest.raises(ValueError):
        FakeDaq(0.0)


# ------------------------------------------------------------ the drive deadline

class Rig:
    """A DriveDeadline wired to a FakeDaq the way the bridge node wires them."""

    def __init__(self, grid=True, **kw):
        self.clock = Clock()
        self.daq = fake(self.clock, grid=grid)
        self.gate = DriveDeadline(T_NS, **kw)
        self.stamps = []

    def read(self):
        """One sample tick at the clock's time; returns the stamp."""
        stamp, _ = self.daq.read_adc()
        assert self.gate.sample(stamp)
        u = self.gate.tick(self.daq.now_ns())
        if u is not None:
            self.daq.write_dac(u)
        self.stamps.append(stamp)
        return stamp

    def drive(self, stamp, u, at_ns):
        self.clock.t = at_ns
        v = self.gate.drive(stamp, u, self.daq.now_ns())
        if v.forces is not None:
            self.daq.write_dac(v.forces)
        return v


def test_on_time_drives_are_applied_and_held():
    r = Rig()
    u = np.linspace(-0.1, 0.1, 6)
    s = r.read()
    v = r.drive(s, u, s + T_NS // 2)
    assert v.kind == "applied" and v.latency_ns == T_NS // 2 and v.reason == ""
    np.testing.assert_array_equal(r.daq.applied, u)
    r.clock.t = s + T_NS
    r.read()                           # no drive for this one: the DAC holds u
    np.testing.assert_array_equal(r.daq.applied, u)
    assert r.gate.counts["applied"] == 1 and r.gate.counts["samples"] == 2
    assert r.gate.last_latency_ns == T_NS // 2


def test_the_deadline_is_one_period_on_the_daq_clock():
    r = Rig()
    s = r.read()
    assert r.drive(s, np.ones(6) * 0.01, s + T_NS).kind == "applied"     # exactly at it
    r.clock.t = s + T_NS
    s2 = r.read()
    v = r.drive(s2, np.ones(6) * 0.02, s2 + T_NS + 1)                      # 1 ns past it
    assert v.kind == "late" and v.forces is None and v.latency_ns == T_NS + 1
    np.testing.assert_array_equal(r.daq.applied, np.ones(6) * 0.01)      # held
    assert r.gate.counts["late"] == 1
    # every write the DAQ recorded answered its sample within one period
    for t, _ in r.daq.writes:
        assert t - s <= T_NS


def test_a_longer_deadline_is_honoured():
    r = Rig(deadline_ns=3 * T_NS)
    s = r.read()
    assert r.drive(s, np.zeros(6), s + 3 * T_NS).kind == "applied"


def test_unknown_duplicate_and_superseded_drives_are_dropped_and_counted():
    r = Rig()
    s0 = r.read()
    r.clock.t += T_NS
    s1 = r.read()
    u = np.full(6, 0.01)
    assert r.drive(s0 + 1, u, s1).kind == "unknown"              # between two samples
    assert r.drive(s1 + T_NS, u, s1 + 10).kind == "unknown"      # never published (yet)
    assert r.drive(s0 - T_NS, u, s1 + 10).kind == "unknown"      # before the first sample
    assert r.drive(s1, u, s1 + 10).kind == "applied"
    assert r.drive(s1, 2 * u, s1 + 20).kind == "duplicate"
    assert r.drive(s0, 3 * u, s1 + 30).kind == "late"            # a period and 30 ns
    assert r.drive(s0, 3 * u, s1 + 40).kind == "duplicate"       # s0 has been judged now
    c = r.gate.counts
    assert (c["unknown"], c["duplicate"], c["late"], c["applied"]) == (3, 2, 1, 1)
    np.testing.assert_array_equal(r.daq.applied, u)
    assert r.daq.n_writes == 1


def test_a_drive_overtaken_by_a_later_samples_drive_is_superseded():
    # Stamps closer than a period (a tick that came late, then one on time): the drive of
    # the later sample gets there first; the earlier one, still within its deadline,
    # must not put an older answer back on the DAC. Read-time stamps (grid=False) are
    # what let two samples come closer than a period.
    r = Rig(grid=False)
    s0 = r.read()
    r.clock.t += T_NS // 2
    s1 = r.read()
    assert r.drive(s1, np.full(6, 0.02), s1 + 10).kind == "applied"
    v = r.drive(s0, np.full(6, 0.01), s1 + 20)
    assert v.kind == "late" and "superseded" in v.reason and v.latency_ns < T_NS
    np.testing.assert_array_equal(r.daq.applied, np.full(6, 0.02))


def test_malformed_drives_are_dropped_and_counted():
    r = Rig()
    s = r.read()
    for stamp, u in ((None, np.zeros(6)), (s, None), (s, np.zeros(5)),
                     (s, [0, 0, np.nan, 0, 0, 0]), (s, [np.inf] + [0] * 5)):
        v = r.drive(stamp, u, s + 10)
        assert v.kind == "malformed" and v.forces is None, v
    assert r.gate.counts["malformed"] == 5
    assert r.daq.n_writes == 0
    # a malformed drive does not use up its sample: a good one still gets through
    assert r.drive(s, np.zeros(6), s + 20).kind == "applied"


def test_forgotten_samples_count_as_late_not_unknown():
    r = Rig(memory=8)
    first = r.read()
    for _ in range(20):
        r.clock.t += T_NS
        r.read()
    assert r.drive(first, np.zeros(6), r.clock.t).kind == "late"
    assert r.drive(r.stamps[5], np.zeros(6), r.clock.t).kind == "late"
    with pytest.raises(ValueError, match="span"):
        DriveDeadline(T_NS, deadline_ns=10 * T_NS, memory=8)


def test_limit_clips_and_counts():
    r = Rig(limit_n=0.05)
    s = r.read()
    v = r.drive(s, [0.1, -0.2, 0.01, 0, 0, 0.05], s + 1)
    assert v.kind == "applied" and "clipped" in v.reason
    np.testing.assert_array_equal(r.daq.applied, [0.05, -0.05, 0.01, 0, 0, 0.05])
    assert r.gate.counts["clipped"] == 1


def test_silence_ramps_the_dac_linearly_to_zero_then_holds_zero():
    r = Rig(silence_timeout_s=0.1, silence_ramp_s=0.2)
    u = np.array([0.1, -0.1, 0.02, 0.0, 0.04, -0.08])
    s = r.read()
    assert r.drive(s, u, s + 1000).kind == "applied"
    t_applied = s + 1000
    seen = []
    for k in range(1, 120):                     # 119 ticks ~ 0.46 s, no drives
        r.clock.t = s + k * T_NS
        r.read()
        seen.append((r.clock.t, r.daq.applied))
    for t, held in seen:
        after = (t - t_applied) * 1e-9 - 0.1
        want = u * min(1.0, max(0.0, 1 - after / 0.2)) if after >= 0 else u
        np.testing.assert_allclose(held, want, atol=1e-15)
    assert r.gate.silent and r.gate.counts["silences"] == 1
    n = r.daq.n_writes
    r.clock.t += T_NS
    r.read()
    assert r.daq.n_writes == n                  # at zero: no further writes
    # a drive takes over at once; the ramp back in is the controller's business
    s = r.stamps[-1]
    assert r.drive(s, u, s + 1).kind == "applied"
    np.testing.assert_array_equal(r.daq.applied, u)
    assert not r.gate.silent


def test_silence_timeout_zero_holds_for_ever_and_no_ramp_before_a_first_drive():
    r = Rig(silence_timeout_s=0.0)
    s = r.read()
    r.drive(s, np.full(6, 0.03), s + 1)
    r.clock.t += 3600 * 10**9
    r.read()
    np.testing.assert_array_equal(r.daq.applied, np.full(6, 0.03))
    q = Rig(silence_timeout_s=0.01)
    for _ in range(10):
        q.clock.t += T_NS
        q.read()
    assert not q.gate.silent and q.daq.n_writes == 0


def test_silence_ramp_zero_steps_to_zero():
    r = Rig(silence_timeout_s=0.01, silence_ramp_s=0.0)
    s = r.read()
    r.drive(s, np.ones(6) * 0.1, s)
    r.clock.t = s + 10_000_000
    r.read()
    np.testing.assert_array_equal(r.daq.applied, np.zeros(6))


def test_samples_must_have_increasing_stamps():
    g = DriveDeadline(T_NS)
    assert g.sample(T0)
    assert not g.sample(T0)
    assert not g.sample(T0 - 1)
    assert g.counts["samples"] == 1


def test_configure_checks_its_values():
    g = DriveDeadline(T_NS)
    for kw in (dict(limit_n=0.0), dict(limit_n=math.nan), dict(silence_timeout_s=-1.0),
               dict(silence_ramp_s=math.inf)):
        with pytest.raises(ValueError):
            g.configure(**kw)
    g.configure(limit_n=2.0, silence_timeout_s=1.0, silence_ramp_s=3.0)
    assert (g.limit_n, g.silence_timeout_s, g.silence_ramp_s) == (2.0, 1.0, 3.0)


def test_snapshot_has_every_count_and_latencies():
    r = Rig()
    snap = r.gate.snapshot()
    assert snap["last_latency_s"] is None and snap["max_latency_s"] is None
    s = r.read()
    r.drive(s, np.zeros(6), s + 2_000_000)
    snap = r.gate.snapshot()
    assert snap["last_latency_s"] == pytest.approx(2e-3)
    assert set(VERDICTS) <= set(snap) and {"samples", "clipped", "silences"} <= set(snap)
