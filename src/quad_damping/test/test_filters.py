"""Filter modules, cascades and their discrete realisation (quad_damping.control.filters)."""

import math

import numpy as np
import pytest
import scipy.signal as sig

from quad_damping.control.filters import Cascade, FilterError, FilterModule, SosFilter, discretize

W = lambda f: 2 * math.pi * f  # noqa: E731


def s_of(f):
    return 1j * 2 * math.pi * np.asarray(f, float)


PAPER_LP = FilterModule(zeros=[[9.5, 3], [9.8, 3], [9.8, 3]], poles=[[6, 3], [7, 4.5], [7.7, 7]],
                        gain=1.0, gain_at_hz=0.0, name="lp")


def pair(s, f, q):
    return 1 + s / (W(f) * q) + (s / W(f)) ** 2


# ------------------------------------------------------------------ continuous forms

def test_unit_factor_forms_match_closed_forms():
    f = np.geomspace(0.01, 100, 300)
    s = s_of(f)
    m = FilterModule(zeros=[0.0, 2.0, [1.0, 5.0]], poles=[3.0, [4.0, 0.7], [10.0, 2.0]], gain=2.5)
    expect = 2.5 * s * (1 + s / W(2)) * pair(s, 1, 5) / ((1 + s / W(3)) * pair(s, 4, 0.7) * pair(s, 10, 2))
    np.testing.assert_allclose(m.freqresp(f), expect, rtol=1e-12)


@pytest.mark.parametrize("f0", [0.0, 1.0, 7.3])
def test_gain_at_named_frequency(f0):
    m = FilterModule(zeros=[[9.5, 3]], poles=[[6, 3], 2.0], gain=3.0, gain_at_hz=f0)
    assert abs(m.freqresp([f0])[0]) == pytest.approx(3.0, rel=1e-12)


def test_negative_gain_inverts():
    a = FilterModule(zeros=[1.0], poles=[5.0], gain=2.0, gain_at_hz=0.0)
    b = FilterModule(zeros=[1.0], poles=[5.0], gain=-2.0, gain_at_hz=0.0)
    f = np.geomspace(0.1, 10, 20)
    np.testing.assert_allclose(a.freqresp(f), -b.freqresp(f), rtol=1e-12)


def test_gain_at_a_root_is_refused():
    with pytest.raises(FilterError, match="cannot fix the gain at DC"):
        FilterModule(zeros=[0.0], poles=[5.0], gain=1.0, gain_at_hz=0.0)


@pytest.mark.parametrize("bad, match", [
    ({"zeros": [[1.0]]}, "resonant pair must be"),
    ({"poles": [[0.0, 1.0]]}, "needs f_hz > 0"),
    ({"poles": [[1.0, 0.0]]}, "Q must be non-zero"),
    ({"poles": ["abc"]}, "expected a frequency"),
    ({"poles": [float("nan")]}, "finite"),
    ({"gain": float("inf")}, "gain must be finite"),
    ({"gain_at_hz": -1.0}, "gain_at_hz must be >= 0"),
])
def test_bad_module_specs(bad, match):
    with pytest.raises(FilterError, match=match):
        FilterModule(**bad)


def test_from_dict_round_trip_and_unknown_keys():
    m = FilterModule(zeros=[1.0, [2.0, 3.0]], poles=[[4.0, 1.0], 9.0], gain=2.0, gain_at_hz=1.0, name="x")
    m2 = FilterModule.from_dict(m.to_dict())
    f = np.geomspace(0.1, 20, 30)
    np.testing.assert_allclose(m.freqresp(f), m2.freqresp(f), rtol=1e-14)
    with pytest.raises(FilterError, match="unknown keys"):
        FilterModule.from_dict({"zeros": [], "pols": []})


def test_cascade_is_product_and_state_space_agrees():
    a = FilterModule(zeros=[0.04, 2.0], poles=[0.75, 4.5], name="law")
    c = Cascade([a, PAPER_LP])
    f = np.geomspace(0.01, 50, 200)
    np.testing.assert_allclose(c.freqresp(f), a.freqresp(f) * PAPER_LP.freqresp(f), rtol=1e-12)
    A, B, C, D = c.state_space()
    h = np.array([(C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D)[0, 0] for s in s_of(f)])
    np.testing.assert_allclose(h, c.freqresp(f), rtol=1e-8)


# ------------------------------------------------------------------- discretisation

def _max_rel_err(c, fs, fmax):
    d = c.discretize(fs)
    f = np.geomspace(0.01, fmax, 1500)
    return float(np.max(np.abs(d.freqresp(f) / c.freqresp(f) - 1))), d


LAWS = {
    "interrupted": FilterModule(zeros=[0.04, 2.0], poles=[0.75, 4.5]),
    "resonant": FilterModule(zeros=[[0.2, 0.5]], poles=[[1.5, 0.5]]),
    "simple": FilterModule(zeros=[0.04], poles=[40.0]),
    "truncated": FilterModule(zeros=[0.04], poles=[40.0, 3.5]),
}


@pytest.mark.parametrize("law, fs, fmax, tol", [
    ("interrupted", 256.0, 25.6, 0.01), ("resonant", 256.0, 25.6, 0.01),
    ("truncated", 256.0, 25.6, 0.01), ("interrupted", 2048.0, 204.8, 0.01),
    ("resonant", 2048.0, 204.8, 0.01), ("simple", 2048.0, 204.8, 0.01),
    # a law whose zero and pole counts differ above its roots carries the bilinear warp
    # tan(w T/2)/(w T/2) (3.4 % at fs/10) per excess root; the refined prewarp brings
    # it to 1.9 % (simple, 256 Hz) and 2.0 % (truncated, 2048 Hz) at fs/10
    ("simple", 256.0, 25.6, 0.02), ("simple", 256.0, 256.0 / 14, 0.01),
    ("truncated", 2048.0, 204.8, 0.021), ("truncated", 2048.0, 2048.0 / 25, 0.01),
])
def test_discrete_matches_continuous(law, fs, fmax, tol):
    err, _ = _max_rel_err(Cascade([LAWS[law], PAPER_LP]), fs, fmax)
    assert err < tol


def test_resonance_frequency_and_q_are_kept():
    # a Q = 7 pole pair at 7.7 Hz sampled at 128 Hz (7.7 Hz is above fs/20)
    m = FilterModule(poles=[[7.7, 7.0]], gain=1.0, gain_at_hz=0.0)
    d = discretize(m, 128.0)
    f = np.linspace(7.0, 8.4, 2001)
    h = np.abs(d.freqresp(f))
    hc = np.abs(m.freqresp(f))
    assert f[np.argmax(h)] == pytest.approx(f[np.argmax(hc)], abs=0.012)
    assert np.max(h) == pytest.approx(np.max(hc), rel=0.015)


def test_pole_at_or_above_nyquist_refused():
    with pytest.raises(FilterError, match="at or above the Nyquist"):
        discretize(FilterModule(poles=[128.0]), 256.0)
    with pytest.raises(FilterError, match="at or above the Nyquist"):
        discretize(FilterModule(poles=[[200.0, 1.0]]), 256.0)


@pytest.mark.parametrize("m", [FilterModule(poles=[-1.0]), FilterModule(poles=[[2.0, -3.0]]),
                               FilterModule(poles=[0.0])])
def test_unstable_or_marginal_refused(m):
    with pytest.raises(FilterError, match="open left half-plane"):
        discretize(m, 256.0)


def test_improper_refused():
    with pytest.raises(FilterError, match="improper"):
        discretize(FilterModule(zeros=[1.0, 2.0], poles=[3.0]), 256.0)


def test_bad_sample_rate_refused():
    with pytest.raises(FilterError, match="sample rate"):
        discretize(PAPER_LP, 0.0)


def test_unstable_sos_refused():
    with pytest.raises(FilterError, match="unstable second-order section"):
        SosFilter([[1, 0, 0, 1, -2.5, 1.5]], 256.0)


# ----------------------------------------------------------------- step and block

def test_step_matches_block_and_sosfilt():
    d = Cascade([LAWS["interrupted"], PAPER_LP]).discretize(256.0)
    x = np.random.default_rng(3).standard_normal(3000)
    y_step = np.array([d.step(v) for v in x])
    d.reset()
    y_block = d.block(x)
    np.testing.assert_array_equal(y_step, y_block)
    np.testing.assert_allclose(y_block, sig.sosfilt(d.sos, x), rtol=0, atol=1e-12 * np.max(np.abs(y_block)))


def test_step_and_block_interleave():
    d = Cascade([LAWS["resonant"], PAPER_LP]).discretize(256.0)
    x = np.random.default_rng(4).standard_normal(1000)
    ref = sig.sosfilt(d.sos, x)
    out = list(d.block(x[:300])) + [d.step(v) for v in x[300:700]] + list(d.block(x[700:]))
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))


def test_non_finite_step_raises_and_keeps_state():
    d = Cascade([LAWS["interrupted"]]).discretize(256.0)
    for v in np.linspace(0, 1, 50):
        d.step(v)
    before = d.get_state()
    with pytest.raises(FilterError, match="non-finite"):
        d.step(float("nan"))
    with pytest.raises(FilterError, match="non-finite"):
        d.block(np.array([1.0, np.inf]))
    np.testing.assert_array_equal(d.get_state(), before)


def test_ss_matrices_share_the_df2t_state():
    d = Cascade([LAWS["truncated"], PAPER_LP]).discretize(256.0)
    A, B, C, D = d.ss_matrices()
    x = np.random.default_rng(5).standard_normal(400)
    z = np.zeros(len(B))
    for v in x:
        y_ss = C @ z + D * v
        z = A @ z + B * v
        y = d.step(v)
        assert y_ss == pytest.approx(y, rel=1e-9, abs=1e-12)
    np.testing.assert_allclose(z, d.get_state().ravel(), rtol=1e-9, atol=1e-12)
