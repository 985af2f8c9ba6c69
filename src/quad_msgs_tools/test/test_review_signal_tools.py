"""Streaming estimators of the review against their batch / closed-form answers."""

import math

import numpy as np
import pytest
import scipy.signal

from quad_msgs_tools.review.signal_tools import (Envelope, LogHistogram, RunningStats,
                                                 StreamingWelch, envelope_settling_time,
                                                 pow2_segment, settling_times)


def test_streaming_welch_equals_scipy_in_any_chunking():
    rng = np.random.default_rng(1)
    fs, n = 256.0, 256 * 40
    x = rng.normal(size=(n, 3)) + np.sin(2 * np.pi * 10 * np.arange(n) / fs)[:, None]
    f_ref, p_ref = scipy.signal.welch(x, fs=fs, nperseg=512, noverlap=256, axis=0)
    w = StreamingWelch(fs, 512, 3, overlap=0.5, batch_segments=3)
    i = 0
    while i < n:
        k = int(rng.integers(1, 900))
        w.feed(x[i:i + k])
        i += k
    f, asd = w.result()
    np.testing.assert_allclose(f, f_ref)
    np.testing.assert_allclose(asd ** 2, p_ref, rtol=1e-10)
    assert w.n_segments == (n - 512) // 256 + 1


def test_streaming_welch_gap_and_nonfinite():
    fs = 100.0
    a = np.random.default_rng(2).normal(size=(1000, 1))
    w = StreamingWelch(fs, 200, 1, overlap=0.5)
    w.feed(a[:500])
    w.gap()                    # nothing may straddle the gap
    w.feed(a[500:])
    _, asd = w.result()
    s1 = scipy.signal.welch(a[:500], fs=fs, nperseg=200, noverlap=100, axis=0)[1]
    s2 = scipy.signal.welch(a[500:], fs=fs, nperseg=200, noverlap=100, axis=0)[1]
    # 4 segments in each half
    np.testing.assert_allclose(asd ** 2, (4 * s1 + 4 * s2) / 8, rtol=1e-10)
    b = a.copy()
    b[50] = np.nan
    w2 = StreamingWelch(fs, 200, 1, overlap=0.0)
    w2.feed(b)
    assert w2.result()[1] is not None and w2.n_segments == 4      # the poisoned one dropped
    with pytest.raises(ValueError, match="expected shape"):
        w2.feed(np.zeros((3, 2)))
    assert StreamingWelch(fs, 200, 1).result() == (None, None)


def test_pow2_segment():
    assert pow2_segment(512, 8) == 4096
    assert pow2_segment(1000, 1) == 1024
    with pytest.raises(ValueError):
        pow2_segment(0, 1)


def test_running_stats_matches_numpy():
    x = np.random.default_rng(3).normal(2.0, 3.0, size=(1001, 2))
    s = RunningStats(2)
    for c in np.array_split(x, 7):
        s.add(c)
    s.add(np.array([[np.nan, 1.0]]))
    d = s.summary(["a", "b"])
    assert d["n"] == 1001 and s.n_nonfinite == 1
    assert d["a"]["rms"] == pytest.approx(np.sqrt(np.mean(x[:, 0] ** 2)), rel=1e-12)
    assert d["b"]["std"] == pytest.approx(np.std(x[:, 1]), rel=1e-9)
    assert d["a"]["max"] == x[:, 0].max()


def test_log_histogram_quantiles():
    h = LogHistogram(1e-6, 1.0, 600)
    v = np.geomspace(1e-4, 1e-2, 10001)
    h.add(v)
    h.add([-1.0, 0.0])
    s = h.summary()
    assert s["n"] == 10003 and s["n_nonpositive"] == 2
    assert s["p50"] == pytest.approx(1e-3, rel=0.03)
    assert s["p99"] == pytest.approx(10 ** (-4 + 2 * 0.99), rel=0.03)
    assert s["min"] == 0.0 and s["max"] == v[-1] and h.min == v[0]   # the two <= 0 count as 0
    with pytest.raises(ValueError):
        LogHistogram(1.0, 0.5, 10)


def test_settling_times_exponential_closed_form():
    tau, t0 = 4.0, 3.0
    t = np.arange(0, 60, 1e-3)
    y = np.where(t >= t0, 5.0 * np.exp(-(t - t0) / tau), 0.0) + 1.0
    r = settling_times(t, y, t0, fractions=(0.02, math.exp(-1)), baseline=1.0, min_quiet_s=1.0)
    assert r["peak"] == pytest.approx(5.0)
    assert r["fractions"][0.02]["t"] == pytest.approx(tau * math.log(50), abs=2e-3)
    assert r["fractions"][math.exp(-1)]["t"] == pytest.approx(tau, abs=2e-3)
    assert r["fractions"][0.02]["settled"]
    # a window too short to see it settle: a lower bound, flagged
    short = t < t0 + 10
    r2 = settling_times(t[short], y[short], t0, fractions=(0.02,), baseline=1.0)
    assert not r2["fractions"][0.02]["settled"]
    # no response at all
    r3 = settling_times(t, np.zeros_like(t), t0)
    assert all(v["settled"] and v["t"] == 0.0 for v in r3["fractions"].values())
    with pytest.raises(ValueError):
        settling_times(t, y[:-1], t0)


def test_settling_of_damped_sinusoid_within_half_period():
    tau, f = 6.0, 0.45
    t = np.arange(0, 120, 1 / 512)
    y = np.exp(-t / tau) * np.sin(2 * np.pi * f * t)
    r = settling_times(t, y, 0.0, fractions=(0.02,))
    peak = r["peak"]
    # the envelope crosses 2 % of the peak at tau ln(e^{-t_peak/tau}/0.02)
    bound = tau * math.log(1 / (0.02 * peak))
    assert bound - 1 / (2 * f) <= r["fractions"][0.02]["t"] <= bound + 1e-3


def test_envelope():
    e = Envelope(1, 1.0)
    t = np.arange(0, 10, 0.1)
    e.add(t, np.sin(t)[:, None])
    e.add(t[::-1] + 10, np.ones((t.size, 1)))         # unsorted input also works
    tc, lo, hi = e.arrays()
    assert tc.size == 20 and hi[-1, 0] == 1.0
    assert lo[0, 0] == 0.0 and hi[0, 0] == pytest.approx(np.sin(0.9))


def test_envelope_settling_time_closed_form():
    # exp(-t/tau) sin(w t): the analytic envelope is exp(-t/tau) (to O(1/(w tau))), so
    # it crosses 2 % of the real peak at tau ln(1 / (0.02 peak)) exactly
    tau, f = 6.0, 0.45
    t = np.arange(-2, 150, 1 / 512)
    y = np.where(t >= 0, np.exp(-t / tau) * np.sin(2 * np.pi * f * np.clip(t, 0, None)), 0.0)
    peak = np.abs(y).max()
    e = envelope_settling_time(t, y, 0.0, fraction=0.02, min_quiet_s=2.0)
    assert e["settled"]
    assert e["t"] == pytest.approx(tau * math.log(1 / (0.02 * peak)), rel=0.01)
    # and the zero-crossing based time is earlier by at most half a period
    r = settling_times(t, y, 0.0, fractions=(0.02,))
    assert 0 <= e["t"] - r["fractions"][0.02]["t"] <= 1 / (2 * f) + 0.05
    assert envelope_settling_time(t, np.zeros_like(t), 0.0) == {"t": 0.0, "settled": True}


def test_log_histogram_zeros_count_in_quantiles():
    h = LogHistogram(1e-6, 1.0, 100)
    h.add(np.zeros(90))
    h.add(np.full(10, 0.5))
    s = h.summary()
    assert (s["n"], s["p50"], s["max"]) == (100, 0.0, 0.5)
    assert s["p95"] == pytest.approx(0.5, rel=0.1) and s["mean"] == pytest.approx(0.05)
