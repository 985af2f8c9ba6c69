"""Bumpless switching of laws and gain states (quad_damping.control.switching), in closed loop."""

import numpy as np
import pytest

from quad_damping.design.closedloop import build_plant, simulate
from quad_damping.control import make_controller
from quad_damping.control.switching import LawSwitcher, SwitchError

FS = 256.0


@pytest.fixture(scope="module")
def plant():
    return build_plant(FS, seed=3)


def drive_step(res, t_switch, window_s, signal="drive"):
    """Step added to the drive by a switch, per coil, relative to the drive rms.

    A step of size h in the drive shows in its second difference as h; the smooth
    drive contributes its own, small second difference. The step is the largest
    second difference in the switching window minus the larger of the largest ones in
    windows twice as long just before (old law alone) and just after (new law alone)
    the switch, over the rms of the drive after the start-up transient.
    """
    x = getattr(res, signal)
    d2 = np.abs(np.diff(x, 2, axis=0))
    k0, k1 = int(t_switch * FS) - 2, int((t_switch + window_s) * FS)
    n = k1 - k0
    base = np.maximum(d2[max(k0 - 2 * n, int(5 * FS)):k0].max(axis=0), d2[k1:k1 + 2 * n].max(axis=0))
    rms = np.sqrt(np.mean(x[int(5 * FS):] ** 2, axis=0))
    return (d2[k0:k1].max(axis=0) - base) / rms


#: Euler channels whose drive is smooth enough for the 1 % criterion: the T and R
#: designs ring near their low-pass resonances under ground motion (their own second
#: difference varies by more than 1 % of their rms from window to window, switch or not)
SMOOTH = [0, 2, 4, 5]  # L, V, P, Y


@pytest.mark.parametrize("old, new", [("interrupted", "resonant"), ("truncated", "interrupted")])
def test_law_switch_is_bumpless_with_ground_motion(plant, old, new):
    # ground motion on, sensor noise off: the drive is the damping of real motion;
    # 5 s pre-roll + 5 s ramp
    res = simulate(old, 62.0, FS, plant=plant, sensor_noise=False,
                   switch_at={"t_s": 26.0, "law": new, "ramp_time_s": 5.0})
    # the drive's own second difference wanders by ~1 % of its rms between windows
    # (ground motion, lightly damped modes), so 2 % is the resolution of this metric;
    # an unramped switch shows > 10 % (test below)
    assert np.all(drive_step(res, 26.0, 10.5, "euler")[SMOOTH] < 0.02)
    assert res.events and res.events[0]["law"] == new


def test_immediate_switch_is_seen_by_the_metric(plant):
    res = simulate("interrupted", 25.0, FS, plant=plant, sensor_noise=False,
                   switch_at={"t_s": 15.0, "law": "resonant", "ramp_time_s": 0.0})
    assert np.max(drive_step(res, 15.0, 0.5)) > 0.1
    assert np.max(drive_step(res, 15.0, 0.5, "euler")[SMOOTH]) > 0.1


def test_gain_state_switch_is_bumpless(plant):
    res = simulate("interrupted", 30.0, FS, plant=plant, sensor_noise=False,
                   switch_at={"t_s": 12.0, "gain_state": "damped", "ramp_time_s": 5.0})
    assert np.all(drive_step(res, 12.0, 5.5, "euler")[SMOOTH] < 0.02)


def test_switch_to_safe_reaches_zero_drive():
    sw = LawSwitcher(fs=FS, ramp_time_s=0.5, law="interrupted", gain_state="damping")
    y = np.full(6, 1e-6)
    for _ in range(100):
        sw.step(y)
    sw.switch(gain_state="safe")
    assert sw.ramping
    for _ in range(int(0.5 * FS) + 2):
        u = sw.step(y)
    assert np.all(u == 0.0)
    assert sw.gain_state == "safe" and not sw.ramping


def test_ramp_zero_switches_at_once_and_runs_only_the_new_law():
    sw = LawSwitcher(fs=FS, ramp_time_s=5.0, law="off", gain_state="damping")
    y = np.random.default_rng(0).standard_normal((50, 6)) * 1e-6
    sw.switch(law="velocity", ramp_time_s=0.0, new_state="reset")
    ref = make_controller("velocity", FS, gain_state="damping")
    np.testing.assert_allclose([sw.step(v) for v in y], [ref.step(v) for v in y], rtol=1e-12, atol=0)
    assert sw.law == "velocity" and not sw.ramping


def test_cross_fade_weights_are_linear():
    sw = LawSwitcher(fs=FS, ramp_time_s=1.0, preroll_s=0.0, law="off", gain_state="damping")
    sw.switch(law="velocity", new_state="reset")
    a = []
    for _ in range(int(FS) + 3):
        sw.step(np.zeros(6))
        a.append(sw.fade)
    assert np.allclose(np.diff(a[:int(FS)]), 1.0 / FS)
    assert a[-1] == 1.0 and not sw.ramping


def test_interrupting_a_cross_fade_keeps_the_drive_continuous():
    sw = LawSwitcher(fs=FS, ramp_time_s=2.0, law="velocity", gain_state="damping")
    t = np.arange(int(12 * FS)) / FS
    y = np.column_stack([1e-6 * np.sin(2 * np.pi * 0.4 * t + k) for k in range(6)])
    out = []
    for k, v in enumerate(y):
        if k == int(2 * FS):
            sw.switch(law="interrupted")
        if k == int(5 * FS):
            sw.switch(law="resonant")     # halfway through the first cross-fade (4-6 s)
        out.append(sw.step(v))
    out = np.array(out)
    d2 = np.abs(np.diff(out, 2, axis=0))[int(2 * FS) - 2:int(10 * FS)]
    rms = np.sqrt(np.mean(out ** 2, axis=0))
    assert np.all(d2.max(axis=0) < 0.02 * rms)


@pytest.mark.parametrize("kwargs, match", [
    ({"law": "bogus"}, "unknown control law 'bogus'"),
    ({"gain_state": "turbo"}, "unknown gain state"),
    ({"law": "velocity", "ramp_time_s": -1}, "ramp time"),
    ({"law": "velocity", "new_state": "warm"}, "new_state"),
])
def test_bad_switch_requests_change_nothing(kwargs, match):
    sw = LawSwitcher(fs=FS, law="interrupted", gain_state="damping")
    before = sw.active
    with pytest.raises(SwitchError, match=match):
        sw.switch(**kwargs)
    assert sw.active is before and sw.law == "interrupted" and sw.gain_state == "damping"


def test_prebuilt_dict_of_controllers():
    laws = {n: make_controller(n, FS, gain_state="damping") for n in ("off", "velocity")}
    sw = LawSwitcher(laws, fs=FS, ramp_time_s=0.0, law="off", gain_state="damping")
    sw.switch(law="velocity")
    assert sw.active is laws["velocity"]
    with pytest.raises(SwitchError, match="available: off, velocity"):
        sw.switch(law="interrupted")
