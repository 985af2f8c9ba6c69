"""Switching a modal law in on a moving suspension: no start-up transient.

The modal law's own loop (estimators, damping filters, its force fed back to the
estimators) is unstable by itself, so a modal law run in the shadow of another and told
that its own force was applied runs away within a pre-roll (0.03-0.04 N at the end of a
5 s pre-roll after an L kick, the coil limit after 10 s). :class:`LawSwitcher` tells it
the applied force on every sample of a switch (``observe_applied``) and warm-starts it on
its history of readings and applied forces (``warm_start``), so its output at the end of
the pre-roll is that of a twin that has watched the loop since t = 0.

Closed loops: the quad (:class:`PlantSimulator`, seed 3, ground motion and sensor noise),
an L kick at 0 s and another 5 s before the switch, the switch at 50 s (later than the
44 s the warm start replays, so its truncation is what is measured), pre-roll = ramp =
2 s. The twin is a law of the incoming design stepped on the same readings from t = 0
and told the Euler force that was applied on every sample.
"""

import numpy as np
import pytest

from quad_plant_sim.model import build_quad_model
from quad_damping.control import make_controller
from quad_damping.control.modal import design_modal, make_modal_controller
from quad_damping.control.stack import BundleLaws, LawRequest, NodeLawStack, SwapRequest
from quad_damping.control.switching import LawSwitcher
from quad_damping.design.closedloop import build_plant
from quad_damping.design.lawss import discrete_ss

FS = 256.0
RAMP = 2.0                     # pre-roll and fade [s]
T_SWITCH = 50.0
#: Floating-point slack of the cross-fade bound (as test_bundle_swap.py): each output
#: is (1 - a) u_old + a u_new, a few roundings of the largest term; 1e-14 of it.
ROUND = 1e-14
#: Bound on |incoming - twin| at the end of the pre-roll, relative to the twin's peak
#: output over the replayed window: the warm start replays 7 time constants of the
#: slowest pole of the told law's state update, so e^-7 = 9.1e-4 of the state error at
#: the window's start (the twin's state there; the replay starts from zero) is left.
#: Measured: 8e-5 (velocity -> modal), 1.3e-5 (the swap); told the force but not
#: warm-started 0.15.
WARM_BOUND = 1e-3


class Rec:
    """A law whose every output is recorded (everything else is the law's)."""

    def __init__(self, law):
        self.__dict__.update(law=law, u=[])

    def step(self, y):
        u = np.array(self.law.step(y))
        self.u.append(u)
        return u

    def __getattr__(self, name):
        return getattr(self.law, name)


@pytest.fixture(scope="module")
def fit_design():
    """Modal design of a perturbed quad (model.perturbed(4)): a bundle fitted for the
    real plant, where the simulated plant is the nominal one."""
    return design_modal(build_quad_model().perturbed(4))


def _plant():
    sim = build_plant(FS, seed=3)
    sim.reset()
    return sim


def _run(sim, step, n, kicks, twin, applied, start=0):
    """Closed loop for ``n`` samples from sample ``start``: kicks ``{sample: size}``
    (L impulses [N s]), ``twin`` stepped and told ``applied()`` after every sample."""
    U, T = [], []
    for k in range(start, start + n):
        if k in kicks:
            sim.kick("L", kicks[k])
        y, _ = sim.output()
        u = step(y)
        T.append(np.array(twin.step(y)))
        twin.observe_applied(applied())
        U.append(np.array(u))
        sim.step(u)
    return np.array(U), np.array(T)


def _assert_fade_bound(u, uo, un, k0, n):
    """test_bundle_swap.py's criterion: pre-roll ``n`` samples from ``k0`` (drive = old
    law), fade ``n`` samples (u_k = (1 - a_k) uo_k + a_k un_k), then the new law alone;
    on every sample |u_k - u_(k-1)| <= max(|uo_k - uo_(k-1)|, |un_k - un_(k-1)|)
    + |un - uo|_(k-1) / n: no step beyond the laws' own but the fade's share of their
    gap. Returns the largest gap |un - uo| over the fade [N]."""
    np.testing.assert_array_equal(u[k0:k0 + n], uo[k0:k0 + n])
    np.testing.assert_array_equal(u[k0 + 2 * n:], un[k0 + 2 * n:])
    w = slice(k0 + n - 1, k0 + 2 * n + 1)
    du = np.abs(np.diff(u[w], axis=0))
    own = np.maximum(np.abs(np.diff(uo[w], axis=0)), np.abs(np.diff(un[w], axis=0)))
    gap = np.abs(un[w] - uo[w])[:-1] / n
    gap[-1] = 0.0
    slack = ROUND * np.abs(np.concatenate([u[w], uo[w], un[w]])).max()
    assert np.all(du <= own + gap + slack)
    return np.abs(un[w] - uo[w]).max()


def test_the_modal_laws_own_loop_is_unstable_and_its_told_state_update_is_not():
    """Why a shadow needs the applied force: the law alone (y -> coil force, its own
    force fed back) has poles outside the unit circle; told the applied force its state
    update is the observer's and filters' (stable), whose slowest pole sets the replay."""
    law = make_controller("modal", FS, gain_state="damping")
    r_own = np.abs(np.linalg.eigvals(discrete_ss(law)[0])).max()
    r_told = np.abs(np.linalg.eigvals(law._A)).max()
    assert r_own > 1.0 + 1e-3                          # +0.93 /s: |z| = 1.0036
    assert r_told < 1.0
    tau = -1.0 / (FS * np.log(r_told))                 # 6.3 s
    assert law.warm_start_time_s == pytest.approx(7.0 * tau, rel=1e-12)
    assert law.warm_start_time_s < LawSwitcher(fs=FS).history_s


def test_warm_start_is_the_told_step_loop_and_skips_held_samples():
    rng = np.random.default_rng(0)
    Y = rng.standard_normal((700, 6)) * 1e-6           # 700 = 2 chunks of 256 + 188
    U = rng.standard_normal((700, 6)) * 1e-4
    Y[100, 2] = np.nan                                  # a held sample
    ref = make_controller("modal", FS, gain_state="damping")
    for y, u in zip(Y, U):
        ref.step(y)
        ref.observe_applied(u)                         # ignored on the held sample
    law = make_controller("modal", FS, gain_state="damping")
    law.warm_start(Y, U)
    # the block recursion sums the same terms in another order: rounding only, over
    # 700 samples of a state update with |z| < 1 (measured ~1e-13 relative)
    np.testing.assert_allclose(law._x, ref._x, rtol=0, atol=1e-9 * np.abs(ref._x).max())
    y = rng.standard_normal(6) * 1e-6
    u_ref = ref.step(y)
    np.testing.assert_allclose(law.step(y), u_ref, rtol=0, atol=1e-9 * np.abs(u_ref).max())
    hyb = make_controller("hybrid", FS, gain_state="damping")
    hyb.warm_start(Y, U)
    assert np.any(hyb.modal._x != 0) and hyb.warm_start_time_s == hyb.modal.warm_start_time_s


@pytest.mark.parametrize("history_s", [50.0, 0.0])
def test_velocity_to_modal_after_a_kick_is_continuous_and_starts_converged(history_s):
    laws = {}

    def factory(name, gs):
        laws[name] = Rec(make_controller(name, FS, gain_state=gs))
        return laws[name]
    sw = LawSwitcher(factory=factory, fs=FS, ramp_time_s=RAMP, law="velocity",
                     gain_state="damping", history_s=history_s)
    sim, twin = _plant(), make_controller("modal", FS, gain_state="damping")
    k0, n = int(T_SWITCH * FS), int(RAMP * FS)
    kicks = {0: 1e-3, k0 - int(5 * FS): 1e-3}
    applied = lambda: sw.euler_output               # noqa: E731
    U0, T0 = _run(sim, sw.step, k0, kicks, twin, applied)
    sw.switch(law="modal")
    U1, T1 = _run(sim, sw.step, 2 * n + 10, kicks, twin, applied, start=k0)
    u, t = np.vstack([U0, U1]), np.vstack([T0, T1])
    uo, un = np.array(laws["velocity"].u), np.vstack([np.zeros((k0, 6)), laws["modal"].u])
    # the old law is dropped at the fade's end; its last output stands for the rest
    uo = np.vstack([uo, np.repeat(uo[-1:], len(u) - len(uo), axis=0)])
    err = np.abs(un[k0 + n - 1] - t[k0 + n - 1]).max()
    peak = np.abs(t[k0 - int(44 * FS):k0]).max()
    if history_s:
        gap = _assert_fade_bound(u, uo, un, k0, n)
        assert err <= WARM_BOUND * peak
        assert gap < 0.01            # laws' gap ~1e-4 N (0.03 N before the fix)
    else:
        assert err > 10 * WARM_BOUND * peak    # the check sees a law started from zero


def test_a_modal_bundle_swap_to_a_fitted_design_starts_converged(fit_design):
    """modal -> modal of another design through NodeLawStack.swap: the incoming stack
    inherits the running stack's history and warm-starts on it."""
    stack = NodeLawStack(FS, law="modal")
    k0, n = int(T_SWITCH * FS), int(RAMP * FS)
    sim = _plant()
    twin = make_modal_controller(FS, gain_state="damping", design=fit_design)
    kicks = {0: 1e-3, k0 - int(5 * FS): 1e-3}
    applied = lambda: stack.euler_output            # noqa: E731
    U0, T0 = _run(sim, stack.step, k0, kicks, twin, applied)
    # the incoming bundle's laws: the stack's own, with the fitted design for modal
    laws = BundleLaws(FS)
    laws._model, laws._modal_design = True, fit_design
    new_sw = LawSwitcher(factory=laws._build, fs=FS, ramp_time_s=0.0, law="modal",
                         gain_state="damping")
    old_sw = stack.sw
    req = SwapRequest(None, None, laws, new_sw, LawRequest("modal", "damping", {}, "damping"),
                      "sha256:fit", "fit", True, 0.0)
    stack.swap(req, ramp_time_s=RAMP)
    uo, un = [], []

    def step(y):
        u = stack.step(y)
        uo.append(old_sw.drive.copy())
        un.append(new_sw.drive.copy())
        return u
    U1, T1 = _run(sim, step, 2 * n + 10, kicks, twin, applied, start=k0)
    assert not stack.swapping and stack.sw is new_sw
    pad = np.zeros((k0, 6))
    u, t = np.vstack([U0, U1]), np.vstack([T0, T1])
    uo, un = np.vstack([pad, uo]), np.vstack([pad, un])
    gap = _assert_fade_bound(u, uo, un, k0, n)
    err = np.abs(un[k0 + n - 1] - t[k0 + n - 1]).max()
    assert err <= WARM_BOUND * np.abs(t[k0 - int(44 * FS):k0]).max()
    assert gap < 0.01                # the designs' gap ~1e-5 N (was 0.04 N, 0.74 N seen)
    # the new stack carries the history on (a later law switch warm-starts from it)
    Y, Ua = stack.sw.history()
    assert len(Y) == int(stack.sw.history_s * FS)
    np.testing.assert_array_equal(Ua[-1], stack.euler_output)


def test_the_history_keeps_the_last_samples_oldest_first_and_a_reset_clears_it():
    sw = LawSwitcher(fs=FS, ramp_time_s=0.0, law="velocity", gain_state="damping",
                     history_s=10 / FS)                 # 10 samples
    Y = np.arange(25 * 6, dtype=float).reshape(25, 6) * 1e-9
    U = sw.block(Y)                                     # with a history: sample by sample
    ref = LawSwitcher(fs=FS, ramp_time_s=0.0, law="velocity", gain_state="damping",
                      history_s=0.0)
    np.testing.assert_array_equal(U, np.array([ref.step(y) for y in Y]))
    Yh, Uh = sw.history()
    np.testing.assert_array_equal(Yh, Y[-10:])
    assert Uh.shape == (10, 6) and np.array_equal(Uh[-1], sw.euler_output)
    sw.observe_applied(np.ones(6))                      # the last sample's force amended
    np.testing.assert_array_equal(sw.history()[1][-1], np.ones(6))
    sw.reset()
    assert len(sw.history()[0]) == 0
