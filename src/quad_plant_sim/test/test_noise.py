"""Tests of the noise models and the streaming generator (quad_plant_sim.noise)."""

import copy

import numpy as np
import pytest

from quad_plant_sim import noise as nz

# Verification set-up of the synthesised ASDs (used by the 10 % tests below):
# fs = 64 Hz (Nyquist 32 Hz > 30 Hz), record 2**21 samples = 32768 s (9.1 h),
# Welch with a Hann window, 2**14-sample (256 s, 3.9 mHz resolution) segments, 50 %
# overlap: 255 averages. The Hann window keeps leakage of the strong sub-0.1 Hz ground
# motion below the 10-30 Hz level (12 decades of power lower); 256 s segments resolve
# the steep microseism edge (1.5 decades between 0.2 and 0.33 Hz). The estimate is
# PSD-averaged in 1/10-decade bands before comparing with the target.
FS = 64.0
NREC = 2 ** 21
NPERSEG = 2 ** 14


def test_osem_asd_knots_and_shape():
    f = np.array([0.1, 1.0, 3.0, 10.0])
    np.testing.assert_allclose(nz.osem_noise_asd(f), [1.25e-8, 1.2e-10, 9e-11, 7e-11],
                               rtol=1e-12)
    # Flat above 10 Hz, monotone decreasing below, flat below 0.1 Hz (config default).
    np.testing.assert_allclose(nz.osem_noise_asd([20.0, 100.0, 1e3]), 7e-11, rtol=1e-12)
    ff = np.geomspace(0.05, 10, 400)
    a = nz.osem_noise_asd(ff)
    assert np.all(np.diff(a) <= 0)
    np.testing.assert_allclose(nz.osem_noise_asd([0.001, 0.05]), 1.25e-8, rtol=1e-12)
    # The 'slope' option continues the first interval's log-log slope below.
    cfg = copy.deepcopy(nz.load_noise_config())
    cfg["osem"]["below_first_knot"] = "slope"
    slope = np.log10(1.25e-8 / 1.2e-10) / np.log10(0.1)
    np.testing.assert_allclose(nz.osem_noise_asd(0.01, config=cfg), 1.25e-8 * 0.1 ** slope,
                               rtol=1e-9)
    np.testing.assert_allclose(nz.osem_noise_asd(0.3, config=cfg), nz.osem_noise_asd(0.3))
    # Smooth: log-log slope continuous at the knots and at the ends of the spec (with
    # the 'slope' option; 'flat' has a kink at 0.1 Hz by construction).
    for fk in (0.1, 1.0, 3.0, 10.0):
        lo = nz.osem_noise_asd([fk * 0.999, fk], config=cfg)
        hi = nz.osem_noise_asd([fk, fk * 1.001], config=cfg)
        s_lo = np.diff(np.log10(lo)) / np.log10(1 / 0.999)
        s_hi = np.diff(np.log10(hi)) / np.log10(1.001)
        assert abs(s_lo[0] - s_hi[0]) < 0.02


def test_suspoint_measured_values():
    """Interpolation reproduces the sample values given with the data."""
    f = np.array([0.1, 0.41, 1.0, 10.0])
    a = nz.suspoint_asd(f, "L")
    np.testing.assert_allclose(a, [2.3e-7, 4.1e-10, 9.5e-12, 2.2e-13], rtol=0.03)
    fd, ad = nz.load_suspoint_data()
    np.testing.assert_allclose(nz.suspoint_asd(fd[100:110], "SP.L"), ad[100:110], rtol=1e-12)
    assert nz.suspoint_asd(0.001, "L") == 0.0          # below the data: zero (config)
    assert nz.suspoint_asd(200.0, "L") == pytest.approx(ad[-1])  # above: held


def test_suspoint_other_dofs_follow_config():
    f = np.geomspace(0.1, 30, 7)
    L = nz.suspoint_asd(f, "L")
    np.testing.assert_allclose(nz.suspoint_asd(f, "T"), L)
    np.testing.assert_allclose(nz.suspoint_asd(f, "V"), L)
    for d in "RPY":
        np.testing.assert_allclose(nz.suspoint_asd(f, d), L / 1.0)
    cfg = copy.deepcopy(nz.load_noise_config())
    cfg["suspoint"]["dofs"]["V"] = {"scale": 0.5}
    cfg["suspoint"]["dofs"]["P"] = {"from": "V", "lever_m": 2.0}
    np.testing.assert_allclose(nz.suspoint_asd(f, "P", config=cfg), 0.25 * L)


def test_broken_power_law_fit_recovers_known_law():
    f = np.geomspace(0.05, 50, 2000)
    true = nz.BrokenPowerLaw([0.3, 2.0], np.log10(1e-10), [3.0, 1.0, 2.0])
    fit = nz.fit_broken_power_law(f, true(f), [0.25, 2.5], band=(0.1, 30),
                                  bins_per_decade=None)
    np.testing.assert_allclose(fit.breaks, [0.3, 2.0], rtol=1e-3)
    np.testing.assert_allclose(fit.slopes, [3.0, 1.0, 2.0], atol=1e-3)
    assert fit.rms_log10_error < 1e-4
    # amplitudes: a_i f^-b_i continuous at the breaks
    a = fit.amplitudes
    for i, fb in enumerate(fit.breaks):
        assert a[i] * fb ** -fit.slopes[i] == pytest.approx(a[i + 1] * fb ** -fit.slopes[i + 1])


def test_broken_power_law_fit_of_measured_data():
    """The fit of the shipped data is within a factor 10^0.15 (41 %) rms in 0.1-30 Hz."""
    fd, ad = nz.load_suspoint_data()
    fit = nz.fit_broken_power_law(fd, ad, [0.15, 0.35, 1.0, 10.0])
    assert fit.rms_log10_error < 0.15
    # the microseism peak and the falling edge are where the data put them
    assert 0.14 < fit.breaks[0] < 0.17 and fit.slopes[0] < 0 < fit.slopes[1]
    m = (fd >= 0.1) & (fd <= 30)
    err = np.log10(fit(fd[m]) / ad[m])
    assert abs(np.mean(err)) < 0.02
    np.testing.assert_allclose(nz.suspoint_asd(fd[m], "L", model="broken_power_law"),
                               fit(fd[m]), rtol=1e-9)


def test_bad_inputs():
    with pytest.raises(ValueError, match="> 0"):
        nz.osem_noise_asd([0.0, 1.0])
    with pytest.raises(ValueError, match="finite"):
        nz.suspoint_asd([np.nan], "L")
    with pytest.raises(ValueError, match="unknown suspension-point DOF"):
        nz.suspoint_asd(1.0, "X")
    with pytest.raises(ValueError, match="unknown suspension-point model"):
        nz.suspoint_asd(1.0, "L", model="guess")
    with pytest.raises(ValueError, match="inside the fit band"):
        nz.fit_broken_power_law(*nz.load_suspoint_data(), [50.0])
    with pytest.raises(ValueError, match="more slope"):
        nz.BrokenPowerLaw([1.0], 0.0, [1.0])


@pytest.mark.parametrize("edit, match", [
    (lambda c: c["osem"].update(knots=[[1.0, 1e-10]]), "at least two"),
    (lambda c: c["osem"].update(knots=[[1.0, 1e-10], [0.5, 1e-10]]), "increase"),
    (lambda c: c["osem"].update(knots=[[1.0, -1e-10], [2.0, 1e-10]]), "> 0"),
    (lambda c: c["osem"].update(below_first_knot="cubic"), "below_first_knot"),
    (lambda c: c["suspoint"].update(model="fit"), "suspoint.model"),
    (lambda c: c["suspoint"]["dofs"].pop("Y"), "exactly the DOFs"),
    (lambda c: c["suspoint"]["dofs"].update(R={"from": "P", "lever_m": 1.0}), "translation"),
    (lambda c: c["suspoint"]["dofs"].update(T={"from": "V", "scale": 1.0},
                                            V={"from": "T", "scale": 1.0}), "cyclic"),
    (lambda c: c["suspoint"]["dofs"].update(R={"from": "V", "lever_m": 0.0}), "lever_m"),
    (lambda c: c["synthesis"].update(segment_duration_s=-1), "segment_duration"),
    (lambda c: c.pop("synthesis"), "missing section"),
])
def test_bad_config_rejected(edit, match):
    cfg = copy.deepcopy(nz.load_noise_config())
    edit(cfg)
    with pytest.raises(ValueError, match=match):
        nz.suspoint_asd(1.0, "L", config=cfg)


def test_vorbis_window_power_complementary():
    w = nz.vorbis_window(64)
    np.testing.assert_allclose(w[:32] ** 2 + w[32:] ** 2, 1.0, atol=1e-15)


def test_same_seed_same_samples_any_blocks():
    g = nz.NoiseGenerator(nz.osem_noise_asd, 512.0, seed=5, segment_duration=1.0)
    ref = g.next(5000)
    g.reset()
    blocks = [1, 7, 255, 256, 1, 1000, 0, 3480]
    got = np.concatenate([g.next(k) for k in blocks])
    np.testing.assert_array_equal(got, ref)
    assert g.position == 5000
    h = nz.NoiseGenerator(nz.osem_noise_asd, 512.0, seed=np.random.SeedSequence(5),
                          segment_duration=1.0)
    np.testing.assert_array_equal(h.next(5000), ref)
    # An offset stream is the same sequence, shifted (and shifts across segment joins).
    for off in (100, 300):
        o = nz.NoiseGenerator(nz.osem_noise_asd, 512.0, seed=5, segment_duration=1.0,
                              offset=off)
        np.testing.assert_array_equal(o.next(2000), ref[off:off + 2000])
        assert o.position == 2000
    with pytest.raises(ValueError, match="offset"):
        nz.NoiseGenerator(nz.osem_noise_asd, 512.0, seed=5, offset=-1)
    other = nz.NoiseGenerator(nz.osem_noise_asd, 512.0, seed=6, segment_duration=1.0)
    assert np.corrcoef(other.next(5000), ref)[0, 1] < 0.1


def test_generator_white_noise_variance_closed_form():
    """Flat ASD s: variance s^2 (fs/2) (minus the zeroed DC and Nyquist bins)."""
    s, fs = 2e-3, 100.0
    g = nz.NoiseGenerator(lambda f: np.full_like(f, s), fs, seed=1, segment_duration=10.0)
    n = g.nseg
    assert g.variance == pytest.approx(s ** 2 * fs / n * (n // 2 - 1))
    x = g.next(200_000)
    # 2e5 samples of Gaussian noise: the sample variance is within 1 % (7 sigma).
    assert np.var(x) == pytest.approx(s ** 2 * fs / 2, rel=0.01)
    # f_min = fs/4 removes the lower half of the band: half the variance.
    h = nz.NoiseGenerator(lambda f: np.full_like(f, s), fs, seed=1, segment_duration=10.0,
                          f_min=fs / 4)
    assert h.variance == pytest.approx(s ** 2 * fs / 4, rel=0.01)


def test_generator_bad_inputs():
    with pytest.raises(ValueError, match="sample rate"):
        nz.NoiseGenerator(nz.osem_noise_asd, 0.0, 1)
    with pytest.raises(ValueError, match="seed is required"):
        nz.NoiseGenerator(nz.osem_noise_asd, 10.0, None)
    with pytest.raises(ValueError, match="finite values"):
        nz.NoiseGenerator(lambda f: -np.ones_like(f), 10.0, 1)
    with pytest.raises(ValueError, match="finite values"):
        nz.NoiseGenerator(lambda f: np.ones(3), 10.0, 1)
    with pytest.raises(ValueError, match="f_min"):
        nz.NoiseGenerator(nz.osem_noise_asd, 10.0, 1, f_min=np.nan)
    g = nz.NoiseGenerator(nz.osem_noise_asd, 10.0, 1, segment_duration=10.0)
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="integer"):
            g.next(bad)
    assert g.position == 0


def _check_asd(asd, seed):
    x = nz.NoiseGenerator(asd, FS, seed).next(NREC)
    f, a = nz.welch_asd(x, FS, NPERSEG)
    centres, ratio = nz.band_average_ratio(f, a, asd, 0.1, 30.0, bands_per_decade=10)
    assert centres.size == 25
    return ratio


def test_osem_noise_synthesis_matches_asd():
    ratio = _check_asd(nz.osem_noise_asd, seed=11)
    assert np.max(np.abs(ratio - 1)) < 0.10, ratio


@pytest.mark.parametrize("dof", ["L", "P"])
def test_suspoint_synthesis_matches_measured_asd(dof):
    ratio = _check_asd(lambda f: nz.suspoint_asd(f, dof), seed=12)
    assert np.max(np.abs(ratio - 1)) < 0.10, ratio


def test_suspoint_synthesis_matches_power_law():
    ratio = _check_asd(lambda f: nz.suspoint_asd(f, "L", model="broken_power_law"), seed=13)
    assert np.max(np.abs(ratio - 1)) < 0.10, ratio


def test_verification_would_catch_a_wrong_level():
    """The same check fails for noise 15 % too high (the test can fail)."""
    x = 1.15 * nz.NoiseGenerator(nz.osem_noise_asd, FS, 11).next(NREC)
    f, a = nz.welch_asd(x, FS, NPERSEG)
    _, ratio = nz.band_average_ratio(f, a, nz.osem_noise_asd, 0.1, 30.0)
    assert np.max(np.abs(ratio - 1)) > 0.10


def test_sine_crossfade_would_leak(monkeypatch):
    """Why the Vorbis window: with the sine (sqrt-Hann) cross-fade, whose power
    sidelobes fall only as f^-4, the sub-0.1 Hz ground motion leaks into 3-30 Hz and the
    synthesised ground ASD there is a factor 1.1-6 too high (measured); the check above
    catches it."""
    monkeypatch.setattr(nz, "vorbis_window",
                        lambda n: np.sin(np.pi * (np.arange(n) + 0.5) / n))
    ratio = _check_asd(lambda f: nz.suspoint_asd(f, "L"), seed=12)
    assert np.max(np.abs(ratio - 1)) > 0.5
