"""The excitation generator (pure core): periodicity, lines, rms, zippered lines, the
coil budget, ramps, determinism and refused specs."""

import json

import numpy as np
import pytest
from scipy import signal

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim.osem import load_osem_geometry
from quad_damping.control.excitation import (KINDS, SCHEMA, ExcitationGenerator,
                                             ExcitationSpec)

FS = 256.0
A = load_osem_geometry("quad_osems.yaml").actuation_matrix()
# short records: 1 s periods (256 samples, 1 Hz resolution), 2 Hz .. 40 Hz
SHORT = dict(band_hz=(2.0, 40.0), period_s=1.0, periods=3, settle_periods=1, ramp_s=0.25,
             amplitude=2e-3)


def gen(kind="multisine", fs=FS, actuation=None, coil_budget_n=None, **kw):
    return ExcitationGenerator(ExcitationSpec(kind=kind, **{**SHORT, **kw}), fs,
                               actuation=actuation, coil_budget_n=coil_budget_n)


def one_period(g, p=0):
    """Measured period p of the record, (N, 6)."""
    a = g.measured_start + p * g.period_samples
    return g.record()[a:a + g.period_samples]


def test_multisine_is_periodic_in_whole_samples():
    g = gen(dofs=("L", "P"), period_s=1.3)
    n = g.period_samples
    assert n == round(1.3 * FS)
    rec = g.record()
    # every sample of the settle period after the ramp and of the measured periods repeats
    # with period n; exact (the same stored period is indexed), so no tolerance is needed
    seg = rec[g.ramp_samples:g.measured_end]
    np.testing.assert_array_equal(seg[n:], seg[:-n])


@pytest.mark.parametrize("period_s", [1.0, 1.3, 0.77])
def test_multisine_lines_sit_on_the_requested_bins_and_nowhere_else(period_s):
    g = gen(dofs=("L",), period_s=period_s)
    n = g.period_samples
    X = np.abs(np.fft.rfft(one_period(g)[:, 0]))
    k = g.lines_bins["L"]
    f = np.arange(X.size) * FS / n
    expected = np.flatnonzero((f >= 2.0) & (f <= 40.0) & (np.arange(X.size) > 0)
                              & (np.arange(X.size) < n / 2))
    np.testing.assert_array_equal(k, expected)
    np.testing.assert_allclose(g.lines_hz["L"], k * FS / n, rtol=0, atol=0)
    off = np.ones(X.size, bool)
    off[k] = False
    # irfft then rfft of an n-sample period: off-bin leakage is round-off only, of order
    # n * eps ~ 1e-13 of the line height; 1e-10 leaves three decades of margin
    assert X[off].max() < 1e-10 * X[k].min()
    # flat shaping: every line the same height (round-off as above)
    np.testing.assert_allclose(X[k], X[k].mean(), rtol=1e-10)


def test_pink_shaping_falls_as_one_over_sqrt_f():
    g = gen(dofs=("T",), shaping="pink")
    X = np.abs(np.fft.rfft(one_period(g)[:, 1]))
    k = g.lines_bins["T"]
    # |X_k| sqrt(f_k) constant to round-off (rfft of the irfft'd lines, as above)
    np.testing.assert_allclose(X[k] * np.sqrt(k), (X[k] * np.sqrt(k)).mean(), rtol=1e-10)


@pytest.mark.parametrize("kind", KINDS)
def test_rms_over_the_measured_periods_is_the_amplitude(kind):
    g = gen(kind, dofs=("L", "V", "Y"), amplitude=3e-3)
    rec = g.record()
    a, b = g.segments()["measured"]
    rms = np.sqrt(np.mean(rec[a:b] ** 2, axis=0))
    # the scale is computed from these very samples: round-off of a mean of ~800 squares
    np.testing.assert_allclose(rms[[0, 2, 5]], 3e-3, rtol=1e-12)
    np.testing.assert_array_equal(rec[:, [1, 3, 4]], 0.0)      # only the excited DOFs
    assert g.metadata()["rms"] == {"L": 3e-3, "V": 3e-3, "Y": 3e-3}


def test_orthogonal_line_sets_are_disjoint_interleaved_and_cover_the_band():
    g = gen(dofs=("Y", "L", "T"), orthogonal=True)
    bins = g.lines_bins
    assert list(bins) == ["L", "T", "Y"]                # DOFS order, whatever the input
    allk = np.sort(np.concatenate(list(bins.values())))
    band = np.arange(2, 41)                             # 1 Hz resolution, 2 .. 40 Hz
    np.testing.assert_array_equal(allk, band)           # covering, no line twice
    for j, d in enumerate(["L", "T", "Y"]):
        np.testing.assert_array_equal(bins[d], band[j::3])   # zippered
        X = np.abs(np.fft.rfft(one_period(g)[:, DOFS.index(d)]))
        off = np.ones(X.size, bool)
        off[bins[d]] = False
        assert X[off].max() < 1e-10 * X[bins[d]].min()      # round-off, as above


def test_without_orthogonal_every_dof_gets_every_line_with_its_own_phases():
    g = gen(dofs=("L", "T"), orthogonal=False)
    np.testing.assert_array_equal(g.lines_bins["L"], g.lines_bins["T"])
    P = one_period(g)
    assert not np.allclose(P[:, 0], P[:, 1])


@pytest.mark.parametrize("kind", KINDS)
def test_the_coil_budget_is_respected_exactly(kind):
    budget = 1e-3
    g = gen(kind, dofs=("L", "P", "Y"), amplitude=1e-2, actuation=A, coil_budget_n=budget)
    peak = np.abs(g.record() @ A.T).max()
    assert peak <= budget                                # exactly, no tolerance
    # capped to the budget itself: the scale is budget / peak, then at most a few ulps less
    np.testing.assert_allclose(peak, budget, rtol=1e-14)
    m = g.metadata()
    assert m["capped"] and 0 < m["scale"] < 1 and m["peak_coil_n"] == peak
    np.testing.assert_allclose(m["rms"]["L"], 1e-2 * m["scale"], rtol=0)
    loose = gen(kind, dofs=("L",), amplitude=1e-6, actuation=A, coil_budget_n=1.0)
    assert loose.scale == 1.0 and not loose.capped


def test_ramps_are_raised_cosines_and_the_record_ends_at_zero():
    g = gen(dofs=("L",), ramp_s=0.25)
    r, n = g.ramp_samples, g.period_samples
    assert r == 64
    rec = g.record()[:, 0]
    base = one_period(g)[:, 0]                     # full-amplitude period, phase 0
    j = np.arange(r)
    np.testing.assert_allclose(rec[:r], base[:r] * 0.5 * (1 - np.cos(np.pi * j / r)),
                               rtol=1e-15, atol=0)         # the same products, in order
    assert rec[0] == 0.0 and rec[-1] == 0.0
    e = g.measured_end
    np.testing.assert_allclose(rec[e:], base[:r] * 0.5 * (1 + np.cos(np.pi * (j + 1) / r)),
                               rtol=1e-15, atol=0)
    assert g.n_total == (1 + 3) * n + r
    assert g.segments() == {"settle": [0, n], "measured": [n, 4 * n],
                            "ramp_out": [4 * n, 4 * n + r]}


@pytest.mark.parametrize("kind", KINDS)
def test_steps_blocks_and_seeds_are_deterministic(kind):
    a, b = gen(kind, dofs=("L", "T"), seed=7), gen(kind, dofs=("L", "T"), seed=7)
    steps = np.array([a.step() for _ in range(a.n_total + 5)])
    blocks = np.vstack([b.block(m) for m in (1, 100, 333, b.n_total + 5 - 434)])
    np.testing.assert_array_equal(steps, blocks)
    np.testing.assert_array_equal(steps[:a.n_total], a.record())
    np.testing.assert_array_equal(steps[a.n_total:], 0.0)
    assert a.done and b.done
    a.reset()
    assert not a.done and a.k == 0
    np.testing.assert_array_equal(a.block(10), steps[:10])
    other = gen(kind, dofs=("L", "T"), seed=8)
    if kind != "sweep":                            # the sweep has no random part
        assert not np.allclose(other.record(), steps[:a.n_total])


def test_stop_ramps_out_and_abort_cuts_at_once():
    g = gen(dofs=("L",))
    g.block(300)
    assert g.stop() and g.stopping and not g.stop()
    tail = g.block(g.ramp_samples + 10)[:, 0]
    free = gen(dofs=("L",)).record()[300:300 + g.ramp_samples, 0]
    j = np.arange(g.ramp_samples)
    np.testing.assert_allclose(tail[:g.ramp_samples],
                               free * 0.5 * (1 + np.cos(np.pi * (j + 1) / g.ramp_samples)),
                               rtol=1e-15, atol=0)
    assert tail[g.ramp_samples - 1] == 0.0 and np.all(tail[g.ramp_samples:] == 0) and g.done
    h = gen(dofs=("L",))
    h.block(10)
    h.abort()
    assert h.done and np.all(h.block(5) == 0)


def test_sweep_is_periodic_continuous_and_in_band():
    g = gen("sweep", dofs=("R",), band_hz=(2.0, 40.0), period_s=2.0)
    x = one_period(g)[:, 3]
    n = g.period_samples
    # whole cycles per period: the wrap x[n-1] -> x[0] is no larger a step than any
    # inside the period (a plain sweep would jump by up to its amplitude)
    assert abs(x[0] - x[-1]) <= np.abs(np.diff(x)).max()
    lo, hi = g.metadata()["sweep_hz"]
    cycles = 2.0 * 2.0 * (40.0 / 2.0 - 1) / np.log(40.0 / 2.0)   # of the unscaled sweep
    # the rate scale c = round(cycles) / cycles moves both ends by |c - 1| <= 0.5 / cycles
    assert abs(lo / 2.0 - 1) <= 0.5 / cycles and abs(hi / 40.0 - 1) <= 0.5 / cycles
    np.testing.assert_allclose(lo / 2.0, hi / 40.0, rtol=1e-12)     # one factor, both ends
    P = np.abs(np.fft.rfft(x)) ** 2
    f = np.arange(P.size) * FS / n
    # a sweep's spectrum leaks past its edges by a few 1/T; 95 % inside [lo/2, 2 hi] is
    # a loose bound that still fails for a sweep over the wrong band
    assert P[(f >= 1.0) & (f <= 80.0)].sum() > 0.95 * P.sum()


def test_noise_is_band_limited_and_seeded_per_dof():
    g = gen("noise", dofs=("L", "T"), period_s=8.0, band_hz=(4.0, 20.0), periods=4)
    a, b = g.segments()["measured"]
    x = g.record()[a:b]
    f, p = signal.welch(x[:, 0], fs=FS, nperseg=512)
    # 4th-order Butterworth edges: an octave out of band is >= 24 dB down, so more than
    # 99 % of the power lies within an octave of the band (Welch of 8192 samples)
    inside = (f >= 2.0) & (f <= 40.0)
    assert p[inside].sum() > 0.99 * p.sum()
    # independent streams: correlation of 8192 independent samples is ~ 1/sqrt(8192)
    # = 0.011, band-limiting to 16 Hz of 128 leaves ~2000 independent ones (0.022);
    # 0.15 is more than six standard deviations
    assert abs(np.corrcoef(x[:, 0], x[:, 1])[0, 1]) < 0.15
    assert g.metadata()["lines_hz"] == {}


def test_metadata_is_json_ready_and_complete():
    g = gen(dofs=("L", "T"), actuation=A, coil_budget_n=0.05)
    m = json.loads(json.dumps(g.metadata()))
    assert m["schema"] == SCHEMA and m["kind"] == "multisine" and m["dofs"] == ["L", "T"]
    assert m["units"] == {"L": "N", "T": "N"}
    assert m["period_samples"] == 256 and m["n_total"] == g.n_total
    assert m["segments"]["measured"] == [256, 1024]
    assert m["lines_bins"]["L"] == list(range(2, 41, 2))
    assert m["lines_hz"]["T"] == [float(k) for k in range(3, 41, 2)]
    for key in ("band_hz", "seed", "scale", "capped", "coil_budget_n", "peak_coil_n",
                "orthogonal", "shaping", "amplitude", "rms", "fs", "ramp_samples", "spec"):
        assert key in m


@pytest.mark.parametrize("change, reason", [
    (dict(kind="chirp"), "kind must be one of"),
    (dict(dofs=()), "at least one DOF"),
    (dict(dofs=("L", "Q")), "unknown"),
    (dict(dofs=("L", "L")), "repeat"),
    (dict(band_hz=(5.0, 2.0)), "0 < lo < hi"),
    (dict(band_hz=(0.0, 2.0)), "0 < lo < hi"),
    (dict(band_hz=(2.0, 128.0)), "below fs/2"),
    (dict(band_hz=(2.0,)), "two finite numbers"),
    (dict(amplitude=0.0), "amplitude"),
    (dict(amplitude=float("nan")), "amplitude"),
    (dict(period_s=-1.0), "period_s"),
    (dict(periods=0), "periods must be an integer >= 1"),
    (dict(periods=2.5), "periods must be an integer"),
    (dict(settle_periods=-1), "settle_periods"),
    (dict(ramp_s=2.0), "first settle period"),
    (dict(settle_periods=0, ramp_s=5.0), "longer than the measured record"),
    (dict(seed=-3), "seed"),
    (dict(shaping="blue"), "shaping"),
    (dict(band_hz=(2.2, 2.8)), "0 line(s)"),
    (dict(band_hz=(2.0, 3.0), dofs=("L", "T", "V")), "one per DOF"),
    (dict(period_s=1e4, periods=1000), "exceeds"),
])
def test_bad_specs_are_refused_with_a_reason(change, reason):
    spec = ExcitationSpec(**{**SHORT, **change})
    assert reason in spec.check(FS)
    with pytest.raises(ValueError, match=reason.replace("(", r"\(").replace(")", r"\)")):
        ExcitationGenerator(spec, FS)


def test_from_params_and_bad_budgets():
    s = ExcitationSpec.from_params({"kind": "noise", "dofs": "T,L", "band_hz": [1.0, 3.0]})
    assert s.dofs == ("L", "T") and s.band_hz == (1.0, 3.0) and s.check(FS) is None
    with pytest.raises(ValueError, match="unknown excitation setting"):
        ExcitationSpec.from_params({"amplitud": 1.0})
    with pytest.raises(ValueError, match="needs the actuation"):
        gen(coil_budget_n=1.0)
    with pytest.raises(ValueError, match="coil_budget_n must be"):
        gen(actuation=A, coil_budget_n=-1.0)
    with pytest.raises(ValueError, match=r"\(6, 6\)"):
        gen(actuation=np.eye(3))
