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
    for stamp in (1.0, 0.5, float("nan")):
        y_used, issues, _ = g.accept(stamp, np.zeros(6), 0.1)
        assert y_used is None and issues == [GuardIssue.OUT_OF_ORDER]
    assert g.counts[GuardIssue.OUT_OF_ORDER] == 3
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
