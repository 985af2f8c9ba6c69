"""Damping laws and the controller registry (quad_damping.control.laws)."""

import math

import numpy as np
import pytest

from quad_damping.control import gain_state_multipliers, law_cascade
from quad_damping.control import ControllerError, LAW_NAMES, load_design, make_controller
from quad_damping.design.multimode_study import law_module, load_inputs

FS = 256.0
W = lambda f: 2 * math.pi * f  # noqa: E731


def s_of(f):
    return 1j * W(np.asarray(f, float))


def pair(s, f, q):
    return 1 + s / (W(f) * q) + (s / W(f)) ** 2


ANALYTIC = {
    "simple": lambda s: (1 + s / W(0.04)) / (1 + s / W(40.0)),
    "truncated": lambda s: (1 + s / W(0.04)) / ((1 + s / W(40.0)) * (1 + s / W(3.5))),
    "interrupted": lambda s: (1 + s / W(0.04)) * (1 + s / W(2.0)) / ((1 + s / W(0.75)) * (1 + s / W(4.5))),
    "resonant": lambda s: pair(s, 0.2, 0.5) / pair(s, 1.5, 0.5),
}


@pytest.mark.parametrize("law", list(ANALYTIC))
def test_law_frequency_response_matches_analytic_form(law):
    f = np.geomspace(0.005, 100, 400)
    np.testing.assert_allclose(law_module(load_inputs(), law).freqresp(f), ANALYTIC[law](s_of(f)), rtol=1e-12)


def test_paper_lowpass_of_the_interrupted_law_is_used_for_yaw():
    d = load_design()["designs"]["interrupted"]["Y"]
    lp = d["modules"][1]
    assert lp["poles"] == [[6.0, 3.0], [7.0, 4.5], [7.7, 7.0]]
    assert lp["zeros"] == [[9.5, 3.0], [9.8, 3.0], [9.8, 3.0]]
    f = np.geomspace(0.1, 30, 200)
    s = s_of(f)
    expect = (pair(s, 9.5, 3) * pair(s, 9.8, 3) ** 2) / (pair(s, 6, 3) * pair(s, 7, 4.5) * pair(s, 7.7, 7))
    c, g = law_cascade("interrupted", "Y")
    np.testing.assert_allclose(c.freqresp(f), ANALYTIC["interrupted"](s) * expect, rtol=1e-10)


def test_velocity_law_is_a_rolled_off_derivative():
    c, g = law_cascade("velocity", "L")
    f = np.geomspace(0.01, 5, 50)
    s = s_of(f)
    np.testing.assert_allclose(c.freqresp(f), s / (1 + s / W(50.0)), rtol=1e-12)
    assert g > 100.0      # N s/m, the Fig. 7 optimum is ~1e3


@pytest.mark.parametrize("name", ["off", "velocity", "simple", "truncated", "interrupted", "resonant"])
def test_every_law_builds_and_steps(name):
    c = make_controller(name, FS)
    y = np.random.default_rng(1).standard_normal((300, 6)) * 1e-6
    u = np.array([c.step(v) for v in y])
    assert u.shape == (300, 6) and np.all(np.isfinite(u))
    c.reset()
    np.testing.assert_allclose(c.block(y), u, rtol=0, atol=1e-12 * max(np.max(np.abs(u)), 1e-30))
    assert c.euler_output.shape == (6,) and c.saturated.shape == (6,) and c.faults.shape == (6,)
    if name == "off":
        assert np.all(u == 0)


def test_unknown_name_lists_the_valid_ones():
    with pytest.raises(ControllerError) as exc:
        make_controller("pid", FS)
    for n in LAW_NAMES:
        assert n in str(exc.value)


def test_gain_is_design_times_state_times_override():
    c = make_controller("interrupted", FS, gain_state="damped", overrides={"L": 2, "T": 1, "V": 1, "R": 1, "P": 1, "Y": 0.5})
    m = gain_state_multipliers("damped")
    design = np.array([law_cascade("interrupted", d)[1] for d in "LTVRPY"])
    np.testing.assert_allclose(c.total_gains(), design * m * [2, 1, 1, 1, 1, 0.5])
    np.testing.assert_allclose(c.bank.applied_gains, -c.total_gains())


def test_negative_feedback_sign():
    # a slow positive L displacement of the top mass must be pushed back (negative force)
    from quad_plant_sim.osem import load_osem_geometry
    T = load_osem_geometry().euler_to_osem()
    c = make_controller("velocity", FS, gain_state="damping")
    x = np.zeros(6)
    for k in range(50):
        x[0] = 1e-6 * k / FS          # moving in +L at 1 um/s
        c.step(T @ x)
    assert c.euler_output[0] < 0
    assert c.euler_output[0] == pytest.approx(-law_cascade("velocity", "L")[1] * 1e-6, rel=0.05)


def test_safe_state_gives_zero_drive():
    c = make_controller("resonant", FS, gain_state="safe")
    u = [c.step(v) for v in np.random.default_rng(2).standard_normal((50, 6))]
    assert np.all(np.array(u) == 0.0)


def test_non_finite_osem_holds_and_recovers():
    c = make_controller("interrupted", FS)
    rng = np.random.default_rng(3)
    for v in rng.standard_normal((100, 6)) * 1e-6:
        c.step(v)
    last = c.euler_output.copy()
    y = rng.standard_normal(6) * 1e-6
    y[4] = np.nan                # RT: used by V and R
    u = c.step(y)
    assert np.all(np.isfinite(u))
    assert c.faults[2] and c.faults[3] and not c.faults[0]
    assert c.euler_output[2] == last[2] and c.euler_output[3] == last[3]
    c.step(rng.standard_normal(6) * 1e-6)
    assert not c.faults.any()


def test_output_limit_saturates_with_flag():
    c = make_controller("velocity", FS, output_limit_n=1e-3)
    for k in range(20):
        u = c.step(np.full(6, 1e-3 * k))
    assert np.all(np.abs(u) <= 1e-3 + 1e-18) and c.saturated.any()


@pytest.mark.parametrize("kwargs, match", [
    ({"gain_state": "boost"}, "unknown gain state"),
    ({"overrides": {"L": 1.0}}, "missing DOFs"),
    ({"overrides": {"X": 1.0}}, "unknown DOFs"),
    ({"gain_state": [1, 2, 3]}, "six finite multipliers"),
])
def test_bad_requests(kwargs, match):
    with pytest.raises(ControllerError, match=match):
        make_controller("interrupted", FS, **kwargs)


def test_bad_sample_rate():
    with pytest.raises(ControllerError, match="fs must be"):
        make_controller("interrupted", -1.0)
    # the simple law's 40 Hz pole cannot be sampled at 64 Hz
    with pytest.raises(ControllerError, match="Nyquist"):
        make_controller("simple", 64.0)


def test_missing_design_is_a_clear_error(tmp_path):
    p = tmp_path / "d.yaml"
    p.write_text("design_inputs: {}\n")
    with pytest.raises(ControllerError, match="no design for law 'simple'"):
        make_controller("simple", FS, design=str(p))
    with pytest.raises(ControllerError, match="not found"):
        make_controller("simple", FS, design=str(tmp_path / "nope.yaml"))


def test_broken_config_files_are_named_in_the_error(tmp_path):
    from quad_damping.control import load_gain_states
    bad = tmp_path / "bad.yaml"
    bad.write_text("gain_states: [unclosed\n")
    with pytest.raises(ControllerError, match=r"gain-state file .*bad.yaml is not valid YAML"):
        load_gain_states(str(bad))
    with pytest.raises(ControllerError, match=r"design file .*bad.yaml is not valid YAML"):
        load_design(str(bad))
    with pytest.raises(ControllerError, match="not found; run `quad-design multimode"):
        load_design(str(tmp_path / "missing.yaml"))
