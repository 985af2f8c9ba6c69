"""Six-channel filter bank (quad_damping.control.bank)."""

import numpy as np
import pytest
import scipy.signal as sig

from quad_damping.control.bank import BankError, FilterBank
from quad_damping.control.filters import Cascade, FilterModule, discretize

FS = 256.0
LP = FilterModule(zeros=[[9.5, 3], [9.8, 3], [9.8, 3]], poles=[[6, 3], [7, 4.5], [7.7, 7]], gain_at_hz=0.0)
LAW = FilterModule(zeros=[0.04, 2.0], poles=[0.75, 4.5])


@pytest.fixture(scope="module")
def filters():
    a = discretize(Cascade([LAW, LP]), FS)
    b = discretize(Cascade([FilterModule(zeros=[[0.2, 0.5]], poles=[[1.5, 0.5]]), LP]), FS)
    c = discretize(FilterModule(zeros=[0.0], poles=[40.0]), FS)
    return [a, b, c, a, b, c]


def _mats(seed=0):
    rng = np.random.default_rng(seed)
    return np.eye(6) + 0.3 * rng.standard_normal((6, 6)), np.eye(6) + 0.3 * rng.standard_normal((6, 6))


def test_channels_are_the_sos_filters(filters):
    S, A = _mats()
    g = np.array([1.0, -2.0, 0.5, 3.0, 1.5, -0.7])
    bank = FilterBank(filters, FS, S, A, gains=g)
    Y = np.random.default_rng(1).standard_normal((800, 6))
    U = np.array([bank.step(y) for y in Y])
    E = (Y @ S.T)
    ref = np.column_stack([sig.sosfilt(f.sos, E[:, i]) for i, f in enumerate(filters)]) * g
    np.testing.assert_allclose(U, ref @ A.T, rtol=1e-9, atol=1e-12 * np.max(np.abs(U)))


def test_block_gives_the_same_numbers_as_step(filters):
    S, A = _mats(2)
    bank = FilterBank(filters, FS, S, A, gains=2.0)
    Y = np.random.default_rng(3).standard_normal((1000, 6))
    U1 = np.array([bank.step(y) for y in Y[:500]] + [bank.step(y) for y in Y[500:]])
    bank.reset()
    U2 = np.vstack([bank.block(Y[:500]), bank.block(Y[500:])])
    np.testing.assert_allclose(U1, U2, rtol=0, atol=1e-11 * np.max(np.abs(U1)))


def test_gain_ramp_is_linear_and_reaches_target(filters):
    bank = FilterBank(filters, FS, gains=1.0, ramp_time_s=0.5)
    bank.set_gain("V", 3.0)
    n = int(0.5 * FS)
    seen = []
    for _ in range(n + 5):
        seen.append(bank.applied_gains[2])
        bank.step(np.ones(6))
    seen = np.array(seen)
    assert seen[0] == pytest.approx(1.0)
    assert np.allclose(np.diff(seen[:n]), 2.0 / n)
    assert seen[-1] == pytest.approx(3.0)
    assert not bank.ramping


def test_off_ramps_to_zero_and_back(filters):
    bank = FilterBank(filters, FS, gains=2.0, ramp_time_s=0.1)
    bank.set_enabled("Y", False)
    for _ in range(int(0.1 * FS) + 1):
        bank.step(np.ones(6) * 1e-3)
    assert bank.applied_gains[5] == 0.0
    assert bank.euler_output[5] == 0.0
    bank.set_enabled(5, True)
    for _ in range(int(0.1 * FS) + 1):
        bank.step(np.ones(6) * 1e-3)
    assert bank.applied_gains[5] == pytest.approx(2.0)


def test_output_limits_clip_and_flag(filters):
    bank = FilterBank(filters, FS, gains=1.0, output_limit=0.5, channel_limit=[1, 1, 1, 1, 1, 0.25])
    for _ in range(200):
        c = bank.step(np.full(6, 100.0))
    assert np.all(np.abs(c) <= 0.5 + 1e-15)
    assert bank.saturated.any()
    assert abs(bank.euler_output[5]) <= 0.25 + 1e-15


def test_non_finite_input_holds_flags_and_recovers(filters):
    S = np.eye(6)
    S[0, 1] = 0.5          # Euler L uses OSEMs 0 and 1
    bank = FilterBank(filters, FS, S, np.eye(6), gains=1.0)
    ref = FilterBank(filters, FS, S, np.eye(6), gains=1.0)
    Y = np.random.default_rng(7).standard_normal((400, 6))
    for y in Y[:200]:
        bank.step(y)
        ref.step(y)
    held = bank.euler_output.copy()
    state0 = bank.channel_state("L")
    bad = Y[200].copy()
    bad[1] = np.nan
    out = bank.step(bad)
    assert np.all(np.isfinite(out))
    assert bank.faults.tolist() == [True, True, False, False, False, False]
    assert bank.euler_output[0] == held[0] and bank.euler_output[1] == held[1]
    np.testing.assert_array_equal(bank.channel_state("L"), state0)   # state untouched
    assert np.isfinite(bank.channel_state("L")).all()
    # channels that do not use OSEM 1 went on normally
    r = ref.step(bad * np.where(np.isfinite(bad), 1, 0))
    np.testing.assert_allclose(bank.euler_output[2:], ref.euler_output[2:], rtol=1e-12)
    # recovery: the faulty channels continue from the held state on good data
    y = Y[201]
    out = bank.step(y)
    assert not bank.faults.any()
    assert bank.fault_count.tolist() == [1, 1, 0, 0, 0, 0]
    assert np.all(np.isfinite(out))
    for kind in (np.inf, -np.inf):
        bad = Y[202].copy()
        bad[3] = kind
        assert np.all(np.isfinite(bank.step(bad)))
    del r


def test_filter_swap_cross_fade_is_bumpless(filters):
    t = np.arange(int(20 * FS)) / FS
    y = np.column_stack([np.sin(2 * np.pi * 0.45 * t + k) * 1e-6 for k in range(6)])
    new = discretize(Cascade([FilterModule(zeros=[0.04], poles=[40.0, 3.5]), LP]), FS)

    def run(ramp):
        bank = FilterBank(filters, FS, gains=1e3)
        out = []
        for k, yk in enumerate(y):
            if k == int(10 * FS):
                bank.set_filter("L", new, ramp_time_s=ramp)
            out.append(bank.step(yk)[0])
        return np.array(out)

    jump = lambda u: np.max(np.abs(np.diff(u, 2)[int(10 * FS) - 3:int(13 * FS)]))  # noqa: E731
    smooth = run(2.0)
    abrupt = run(0.0)
    rms = np.sqrt(np.mean(smooth ** 2))
    assert jump(smooth) < 0.01 * rms
    assert jump(abrupt) > 0.1 * rms       # the metric does see an unramped swap


def test_carry_state_needs_matching_sections(filters):
    bank = FilterBank(filters, FS)
    with pytest.raises(BankError, match="cannot carry the state"):
        bank.set_filter("L", filters[2], carry_state=True)
    bank.set_filter("L", filters[3], carry_state=True)


@pytest.mark.parametrize("kwargs, match", [
    ({"sensing": np.eye(5)}, "6 x 6"),
    ({"actuation": np.full((6, 6), np.nan)}, "non-finite"),
    ({"gains": [1, 2]}, "6 elements"),
    ({"output_limit": 0.0}, "> 0"),
    ({"ramp_time_s": -1.0}, "ramp time"),
    ({"fs": 512.0}, "designed for fs"),
])
def test_bad_configuration(filters, kwargs, match):
    kw = {"fs": FS}
    kw.update(kwargs)
    with pytest.raises(BankError, match=match):
        FilterBank(filters, **kw)


def test_bad_calls_change_nothing(filters):
    bank = FilterBank(filters, FS, gains=1.0)
    with pytest.raises(BankError, match="6 OSEM readings"):
        bank.step(np.zeros(5))
    with pytest.raises(BankError, match="unknown DOF"):
        bank.set_gain("X", 1.0)
    with pytest.raises(BankError, match="finite"):
        bank.set_gain("L", float("nan"))
    with pytest.raises(BankError, match=r"shape \(k, 6\)"):
        bank.block(np.zeros((3, 5)))
    assert bank.gains.tolist() == [1.0] * 6
