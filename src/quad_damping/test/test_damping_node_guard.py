"""Unit tests of the damping node's pure input/output guard (no ROS)."""

import numpy as np
import pytest

from quad_damping.control.drive_guard import DriveGuard, GuardIssue


def test_identity_in_normal_operation():
    g = DriveGuard(output_limit_n=1.0)
    rng = np.random.default_rng(0)
    for k in range(100):
        y = rng.standard_normal(6) * 1e-6
        y_used, issues, reset = g.accept(k / 256, y, now_s=k / 256)
        assert issues == [] and not reset
        np.testing.assert_array_equal(y_used, y)
        u = rng.uniform(-0.9, 0.9, 6)
        u_out, issues, reset = g.output(u, k / 256)
        assert issues == [] and not reset
        np.testing.assert_array_equal(u_out, u)
    assert all(v == 0 for v in g.counts.values())


def test_out_of_order_and_duplicate_stamps_are_dropped():
    g = DriveGuard()
    g.accept(1.0, np.ones(6), 0.0)
    for stamp in (1.0, 0.5):
        y_used, issues, _ = g.accept(stamp, np.zeros(6), 0.1)
        assert y_used is None and issues == [GuardIssue.OUT_OF_ORDER]
    assert g.counts[GuardIssue.OUT_OF_ORDER] == 2
    assert g.last_stamp == 1.0


def test_nonfinite_and_malformed_inputs_hold_the_last_good_reading():
    g = DriveGuard()
    good = np.arange(6.0)
    g.accept(0.0, good, 0.0)
    y = good + 10
    y[[1, 4]] = [np.nan, np.inf]
    y_used, issues, _ = g.accept(0.1, y, 0.1)
    assert issues == [GuardIssue.NONFINITE]
    np.testing.assert_array_equal(y_used, [10, 1, 12, 13, 4, 15])
    for bad in (None, np.zeros(5), np.zeros((2, 6))):
        y_used, issues, _ = g.accept(g.last_stamp + 0.1, bad, 0.2)
        assert issues == [GuardIssue.MALFORMED]
        np.testing.assert_array_equal(y_used, [10, 1, 12, 13, 4, 15])
    assert np.all(np.isfinite(y_used))


def test_output_clipped_and_nonfinite_zeroed():
    g = DriveGuard(output_limit_n=0.5)
    u, issues, reset = g.output(np.array([2.0, -3.0, 0.1, 0, 0, 0]), 0.0)
    np.testing.assert_array_equal(u, [0.5, -0.5, 0.1, 0, 0, 0])
    assert issues == [GuardIssue.SATURATED] and not reset
    u, issues, reset = g.output(np.array([np.nan, 1, 1, 1, 1, 1]), 0.0)
    np.testing.assert_array_equal(u, np.zeros(6))
    assert GuardIssue.NONFINITE_OUTPUT in issues and reset


def test_stale_ramps_to_zero_then_ramps_back_in():
    g = DriveGuard(output_limit_n=10.0, stale_timeout_s=0.2, ramp_time_s=1.0)
    g.accept(0.0, np.zeros(6), now_s=0.0)
    g.output(np.full(6, 2.0), 0.0)
    assert g.check_stale(0.1) is None
    u = g.check_stale(0.2 + 0.25)       # stale since 0.2 s, a quarter into the ramp
    assert g.stale
    np.testing.assert_allclose(u, 1.5)
    np.testing.assert_allclose(g.check_stale(0.2 + 0.75), 0.5)
    np.testing.assert_array_equal(g.check_stale(5.0), np.zeros(6))
    assert g.counts[GuardIssue.STALE] == 1
    # resume: controller reset requested, output fades in over ramp_time_s of stamps
    _, issues, reset = g.accept(10.0, np.zeros(6), now_s=10.0)
    assert reset and GuardIssue.RESUMED in issues
    u, _, _ = g.output(np.full(6, 4.0), 10.5)
    np.testing.assert_allclose(u, 2.0)
    u, _, _ = g.output(np.full(6, 4.0), 11.0)
    np.testing.assert_allclose(u, 4.0)
    u, _, _ = g.output(np.full(6, 4.0), 11.1)
    np.testing.assert_allclose(u, 4.0)


@pytest.mark.parametrize("kw, match", [
    (dict(output_limit_n=0.0), "output_limit_n"),
    (dict(output_limit_n=float("inf")), "output_limit_n"),
    (dict(stale_timeout_s=-1.0), "stale_timeout_s"),
    (dict(ramp_time_s=-0.1), "ramp_time_s"),
    (dict(ramp_time_s=float("nan")), "ramp_time_s"),
])
def test_invalid_settings_rejected_and_nothing_changes(kw, match):
    g = DriveGuard(output_limit_n=1.0, stale_timeout_s=0.5, ramp_time_s=1.0)
    with pytest.raises(ValueError, match=match):
        g.configure(**kw)
    assert (g.output_limit_n, g.stale_timeout_s, g.ramp_time_s) == (1.0, 0.5, 1.0)


# ------------------------------------------------- stamps, rate, gaps, plausibility
FS = 256.0


def _guard(**kw):
    base = dict(output_limit_n=1.0, stale_timeout_s=0.5, ramp_time_s=1.0, sample_rate_hz=FS,
                stamp_window_s=1.0, osem_range_m=1e-3, wall_timeout_s=10.0)
    base.update(kw)
    return DriveGuard(**base)


def _stream(g, k0, n, offset=1000.0, y=None):
    """Feed n in-rate samples from k0, received at stamp + offset; the accepted count."""
    ok = 0
    for k in range(k0, k0 + n):
        t = k / FS
        y_used, _, _ = g.accept(t, np.zeros(6) if y is None else y, t + offset, t)
        ok += y_used is not None
    return ok


@pytest.mark.parametrize("stamp", [-1.0, -1e-9, float("nan"), float("inf"), 2.0**31, 1e300])
def test_stamps_no_ros_time_can_hold_are_dropped(stamp):
    g = _guard()
    assert g.accept(stamp, np.zeros(6), 0.0, 0.0) == (None, [GuardIssue.BAD_STAMP], False)
    assert g.counts[GuardIssue.BAD_STAMP] == 1 and g.last_stamp is None
    assert _stream(g, 0, 10) == 10            # the stream behind it is untouched


@pytest.mark.parametrize("jump_s", [86400.0, 2.0**31 - 1 - 10.0, -5.0])
def test_one_wild_stamp_in_a_stream_is_dropped_and_poisons_nothing(jump_s):
    # a day ahead, the last second a ROS stamp holds, five seconds back (not out of
    # order only because the stream is already 10 s in)
    g = _guard()
    assert _stream(g, 2560, 100) == 100
    t = g.last_stamp + jump_s
    y_used, issues, _ = g.accept(t, np.zeros(6), g.last_rx + 1 / FS, 0.0)
    assert y_used is None and len(issues) == 1 and issues[0] in GuardIssue.DROPPED
    assert _stream(g, 2660, 768) == 768       # every later sample answered


def test_a_wild_first_stamp_is_forgotten_once_the_input_goes_stale():
    g = _guard(stale_timeout_s=0.5)
    assert g.accept(86400.0, np.zeros(6), 1000.0, 0.0)[0] is not None   # nothing to judge it by
    # the true stream is a day behind it: dropped, out of step ...
    assert _stream(g, 1, 64) == 0 and g.counts[GuardIssue.STAMP_WINDOW] == 64
    # ... until no sample has been accepted for stale_timeout_s: the stamps are forgotten
    assert g.check_stale(1000.0 + 0.6, 0.6) is not None and g.stale
    t = 200 / FS
    y_used, issues, reset = g.accept(t, np.zeros(6), t + 1000.0, 0.7)
    assert y_used is not None and reset and GuardIssue.RESUMED in issues
    assert _stream(g, 201, 256) == 256


def test_the_window_follows_a_slow_clock_drift():
    # 50 ppm apart for 3 hours at 256 Hz: 0.54 s of drift, inside the window throughout
    g = _guard(stamp_window_s=0.1)
    n = int(3 * 3600 * FS)
    ks = np.arange(n)
    t = ks / FS
    now = 1000.0 + t * (1 + 50e-6)
    ok = sum(g.accept(a, np.zeros(6), b)[0] is not None for a, b in zip(t[::97], now[::97]))
    assert ok == len(t[::97])


def test_a_burst_above_the_rate_is_dropped_and_counted():
    # 20 000 samples stamped at 20 kHz: only those at least half a period apart run
    g = _guard(stamp_window_s=None)
    acc = 0
    for k in range(20000):
        t = k / 20000.0
        acc += g.accept(t, np.zeros(6), t)[0] is not None
    # a sample is taken once it is >= half a period (39.06 burst samples) after the last
    # taken one: every 40th, 500 in all
    assert acc == 500
    assert g.counts[GuardIssue.OFF_RATE] == 20000 - acc
    assert g.counts[GuardIssue.OFF_RATE] > 19000


def test_missing_samples_are_counted_by_their_stamps():
    g = _guard()
    _stream(g, 0, 10)
    for k in (13, 14, 20):                 # 3 missing (10, 11, 12), then 5 (15..19)
        y_used, issues, _ = g.accept(k / FS, np.zeros(6), k / FS + 1000.0)
        assert y_used is not None
    assert g.counts[GuardIssue.INPUT_GAP] == 8


@pytest.mark.parametrize("wild", [1e30, -2e-3, 1.0000001e-3])
def test_an_implausible_reading_is_held_like_a_nonfinite_one(wild):
    g = _guard()
    good = np.full(6, 1e-4)
    _stream(g, 0, 5, y=good)
    y = good.copy()
    y[0] = wild
    t = 5 / FS
    y_used, issues, _ = g.accept(t, y, t + 1000.0)
    np.testing.assert_array_equal(y_used, good)         # F1 held, the rest as read
    assert issues == [GuardIssue.IMPLAUSIBLE] and g.implausible_channels(y) == [0]
    y[0] = 1e-3                                          # at the bound: plausible
    assert g.accept(6 / FS, y, 6 / FS + 1000.0)[1] == []


def test_a_stopped_node_clock_goes_stale_on_the_wall_clock():
    # lockstep: the simulator is dead, so the node clock (its /clock) stands still
    g = _guard(wall_timeout_s=2.0, ramp_time_s=1.0)
    g.accept(0.0, np.zeros(6), 5.0, 100.0)
    g.output(np.full(6, 0.4), 0.0)
    assert g.check_stale(5.0, 101.9) is None
    u = g.check_stale(5.0, 102.0 + 0.5)           # stale since the wall said so, half-way
    assert g.stale and g.stale_cause == "wall clock"
    np.testing.assert_allclose(u, 0.2)
    np.testing.assert_array_equal(g.check_stale(5.0, 104.0), np.zeros(6))
