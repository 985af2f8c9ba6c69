"""The high-dynamic-range spectrum estimate (quad_msgs_tools.review.spectrum) against
closed forms: the difference filter's gain, the Hann spectral window, white noise at a
known level, a synthetic process whose spectrum falls by more than ten decades, the
float floor of a 2e-5 offset, and transients excluded from the segments."""

import math

import numpy as np
import pytest
import scipy.signal

from quad_msgs_tools.review.spectrum import (HdrWelch, band_mean, difference_gain,
                                             hann_leakage_kernel, hdr_spectrum, stretches)

FS = 64.0


def test_difference_gain_is_the_binomial_filter_response():
    f = np.linspace(0, FS / 2, 97)
    for d in (0, 1, 2, 4, 6):
        taps = np.array([math.comb(d, k) * (-1) ** k for k in range(d + 1)], float)
        _, h = scipy.signal.freqz(taps, worN=f, fs=FS)
        assert difference_gain(f, FS, d) == pytest.approx(np.abs(h) ** 2, rel=1e-10, abs=1e-14)


def test_hann_kernel_is_the_zero_padded_spectral_window():
    n, pad = 64, 256
    k = hann_leakage_kernel(n, oversample=16)
    assert k.sum() == pytest.approx(1.0, rel=1e-12)
    assert k[1:n // 2] == pytest.approx(k[n - 1:n // 2:-1], rel=1e-12)        # symmetric
    # independent: |FFT|^2 of the zero-padded window, pad points per bin, bin-averaged
    w = scipy.signal.get_window("hann", n)              # periodic, as scipy.welch uses
    w2 = np.abs(np.fft.fft(w, n * pad)) ** 2
    w2 = np.roll(w2, pad // 2)          # bin m covers offsets [m - 1/2, m + 1/2)
    ref = w2.reshape(n, pad).mean(axis=1)
    ref /= ref.sum()
    # midpoint rule at 16 points per bin vs 256 (exact to ~1e-5 there): 3 % in the main
    # lobe next to its zeros; beyond it (|m| > 4, what the floor uses) < 1 %
    assert k == pytest.approx(ref, rel=0.03)
    far = np.r_[5:n // 2, n // 2 + 1:n - 4]
    assert k[far] == pytest.approx(ref[far], rel=1e-2)
    # the far sidelobes fall as m^-6 (Hann: continuous value and slope at the ends)
    kk = hann_leakage_kernel(4096)
    m = np.array([100, 200, 400, 800])
    assert np.diff(np.log(kk[m])) / np.log(2) == pytest.approx(-6.0, abs=0.05)


def test_order_zero_is_scipy_welch():
    x = np.random.default_rng(1).standard_normal((4096, 2))
    acc = HdrWelch(FS, 256, 2, orders=(0,))
    acc.feed(x)
    f, p = scipy.signal.welch(x, fs=FS, window="hann", nperseg=256, noverlap=128,
                              detrend="constant", axis=0)
    h = acc.result()
    assert h.f == pytest.approx(f)
    assert h.psd[1:] == pytest.approx(p[1:], rel=1e-10)
    assert acc.n_segments == (4096 - 256) // 128 + 1


def test_white_noise_at_a_known_level_with_every_order():
    sigma = 3e-12
    x = sigma * np.random.default_rng(2).standard_normal(2 ** 18)
    for orders in ((0,), (2,), (4,), (6,), (0, 2, 4, 6)):
        h = hdr_spectrum(x, FS, segment_s=64.0, orders=orders)
        band = h.band(1.0, 30.0)
        # one-sided PSD of white noise: 2 sigma^2 / fs. 4095 bins x 255 segments
        # average: the band mean's relative std is < 1e-3 (6 sigma: 0.6 %); the
        # differenced estimate is exact in expectation (the gain is divided out)
        assert band["psd"][0] == pytest.approx(2 * sigma ** 2 / FS, rel=0.01)
        assert band["resolved"][0]
        # a flat spectrum's own sidelobe leakage beyond the main lobe: sum K[|m| > 4]
        # ~ 8.5e-6 of the level, a floor 3e-3 below it in ASD; differencing white noise
        # colours it (f^(2d)), whose leakage from the top of the band raises the floor
        # of a single high order to ~1.5e-2; the choice among orders takes d = 0
        assert band["floor"][0] < (5e-3 if len(orders) > 1 else 0.05) * band["asd"][0]


def _steep_process(n, seed=3):
    """White noise through an 8th-order Butterworth low-pass at 0.5 Hz, plus a white
    floor 1e-12 below: exact one-sided PSD from sosfreqz."""
    sos = scipy.signal.butter(8, 0.5, fs=FS, output="sos")
    rng = np.random.default_rng(seed)
    w = rng.standard_normal(n + 20000)
    y = scipy.signal.sosfilt(sos, w)[20000:]          # transient of the poles gone
    white = 1e-12
    x = y + white * rng.standard_normal(n)

    def psd(f):
        _, h = scipy.signal.sosfreqz(sos, worN=f, fs=FS)
        return 2.0 / FS * (np.abs(h) ** 2 + white ** 2)
    return x, psd


def test_steep_spectrum_over_ten_decades_is_resolved():
    x, psd = _steep_process(2 ** 20)
    h = hdr_spectrum(x, FS)                          # 256 s segments, orders 0/2/4/6
    assert h.segment_s == 256.0 and h.n_segments >= 20
    f_peak, f_low = 0.2, 20.0
    dyn = math.sqrt(psd(np.array([f_peak]))[0] / psd(np.array([f_low]))[0])
    assert dyn > 1e10                                # more than ten decades of ASD
    edges = np.geomspace(0.05, 30.0, 29)
    for lo, hi in zip(edges[:-1], edges[1:]):
        b = h.band(lo, hi)
        sel = (h.f >= lo) & (h.f < hi)
        truth = psd(h.f[sel]).mean()
        # >= 6 bins x 31 segments per band: band-mean std < 8 % (3 sigma of the PSD);
        # the taper's main lobe smears by +-2 bins, which biases the steep 0.5-1 Hz
        # edge by < 5 % after whitening: 0.8 .. 1.25 in PSD
        assert b["resolved"][0], (lo, hi)
        assert b["psd"][0] / truth == pytest.approx(1.0, abs=0.2), (lo, hi)
    # the white floor 1e-12 below the peak is measured where it dominates (> 10 Hz)
    b = h.band(20.0, 30.0)
    assert b["psd"][0] == pytest.approx(2.0 / FS * 1e-24, rel=0.05)
    # the plain Hann periodogram of the same data (same 256 s segments) is leakage at
    # 10 Hz: 100 x the truth
    f, p = scipy.signal.welch(x, fs=FS, window="hann", nperseg=int(256 * FS))
    assert band_mean(f, p, 9.0, 11.0)[0] > 30 * psd(np.array([10.0]))[0]


def test_unresolved_bins_say_so():
    x, psd = _steep_process(2 ** 17)
    # no pre-whitening and short segments: the leakage hides everything above ~2 Hz
    h = hdr_spectrum(x, FS, segment_s=8.0, orders=(0,))
    b = h.band(9.0, 11.0)
    assert not b["resolved"][0]
    assert b["psd"][0] > 1e3 * psd(np.array([10.0]))[0]         # the number is leakage
    assert b["floor_psd"][0] > 0.3 * b["psd"][0]                 # and the floor says so
    # below 0.3 Hz the same estimate is resolved and right
    lo = h.band(0.1, 0.3)
    assert lo["resolved"][0]


def test_float_floor_of_a_2e_5_offset():
    """White noise far below the float spacing of a 2e-5 m offset cannot be resolved."""
    n = 2 ** 16
    q = np.spacing(2e-5)                             # 3.4e-21
    assert q == pytest.approx(3.39e-21, rel=0.01)
    floor_asd = q / math.sqrt(6 * FS)
    rng = np.random.default_rng(4)
    tiny = 2e-5 + 1e-3 * floor_asd * math.sqrt(FS / 2) * rng.standard_normal(n)
    h = hdr_spectrum(tiny, FS, segment_s=32.0)
    b = h.band(1.0, 30.0)
    assert b["floor"][0] == pytest.approx(floor_asd, rel=0.3)
    assert not b["resolved"][0]
    # 100 x the floor on the same offset is resolved and measured
    big = 2e-5 + 100 * floor_asd * math.sqrt(FS / 2) * rng.standard_normal(n)
    b = hdr_spectrum(big, FS, segment_s=32.0).band(1.0, 30.0)
    assert b["resolved"][0]
    assert b["asd"][0] == pytest.approx(100 * floor_asd, rel=0.05)


def test_transients_are_excluded_from_the_segments():
    sigma = 1e-12
    n = 2 ** 17
    rng = np.random.default_rng(5)
    x = sigma * rng.standard_normal(n)
    t = np.arange(n) / FS
    k0 = n // 2
    # a kick: a decaying 0.45 Hz mode of 1e-5 (1e7 x the noise) from sample k0 on
    x[k0:] += 1e-5 * np.exp(-(t[k0:] - t[k0]) / 6.0) * np.sin(2 * np.pi * 0.45 * (t[k0:] - t[k0]))
    valid = np.ones(n, bool)
    valid[k0 - int(2 * FS):k0 + int(120 * FS)] = False        # 2 s before, 120 s after
    h = hdr_spectrum(x, FS, valid=valid, segment_s=64.0)
    b = h.band(2.0, 30.0)
    assert b["psd"][0] == pytest.approx(2 * sigma ** 2 / FS, rel=0.03)
    # with the kick inside the segments the onset's broadband step is everywhere
    h_all = hdr_spectrum(x, FS, segment_s=64.0)
    assert h_all.band(2.0, 30.0)["psd"][0] > 100 * 2 * sigma ** 2 / FS
    assert stretches(valid) == [(0, k0 - 128), (k0 + int(120 * FS), n)]


def test_streaming_in_any_blocks_equals_one_feed():
    x, _ = _steep_process(40000, seed=6)
    x = np.stack([x, -2 * x], axis=1)
    a = HdrWelch(FS, 2048, 2)
    a.feed(x)
    b = HdrWelch(FS, 2048, 2)
    rng = np.random.default_rng(7)
    i = 0
    while i < x.shape[0]:
        k = int(rng.integers(1, 5000))
        b.feed(x[i:i + k])
        i += k
    ra, rb = a.result(), b.result()
    assert a.n_segments == b.n_segments == (40000 - 2048 - 6) // 1024 + 1
    assert np.array_equal(ra.psd, rb.psd) and np.array_equal(ra.order, rb.order)
    # gap() ends a stretch: two halves fed with a gap give fewer segments
    c = HdrWelch(FS, 2048, 2)
    c.feed(x[:20000])
    c.gap()
    c.feed(x[20000:])
    assert c.n_segments < a.n_segments
    # merge adds segments of the same settings
    a.merge(c)
    assert a.n_segments == b.n_segments + c.n_segments
    with pytest.raises(ValueError, match="different settings"):
        a.merge(HdrWelch(FS, 1024, 2))


def test_misuse_is_refused():
    with pytest.raises(ValueError, match="nperseg"):
        HdrWelch(FS, 15, 1)
    with pytest.raises(ValueError, match="orders"):
        HdrWelch(FS, 64, 1, orders=(-1,))
    with pytest.raises(ValueError, match="overlap"):
        HdrWelch(FS, 64, 1, overlap=1.0)
    with pytest.raises(ValueError, match="shape"):
        HdrWelch(FS, 64, 2).feed(np.zeros((10, 3)))
    with pytest.raises(ValueError, match="valid"):
        hdr_spectrum(np.zeros(100), FS, valid=np.ones(99, bool))
    assert hdr_spectrum(np.zeros(100), FS, segment_s=8.0) is None     # no whole segment
    assert HdrWelch(FS, 64, 1).result() is None
