"""Tests of quad_damping.design.robustness: seeded Monte Carlo, continuous multi-mode form, counts."""

import warnings

import numpy as np
import pytest
import scipy.signal

from quad_msgs_tools.conventions import DOFS
from quad_damping.control import Controller
from quad_damping.control import modal
from quad_damping.design import robustness
from quad_damping.design import modal_study as ms
from quad_damping.design.analysis import match_poles
from quad_damping.control.filters import Cascade, FilterModule

warnings.filterwarnings("ignore", category=scipy.signal.BadCoefficients)


@pytest.fixture(scope="module")
def quad():
    from quad_plant_sim.model import build_quad_model
    return build_quad_model()


@pytest.fixture(scope="module")
def design(quad):
    return modal.design_modal(quad)


def velocity_law(fs=256.0, gains=(30.0, 30.0, 30.0, 2.0, 2.0, 2.0), pole_hz=30.0):
    """Velocity damping on every channel as a Controller (no design file needed)."""
    cascades = [Cascade([FilterModule(zeros=[0.0], poles=[pole_hz], name="velocity")])
                for _ in DOFS]
    return Controller("velocity", fs, cascades, np.array(gains), np.ones(6),
                           sensing=np.eye(6), actuation=np.eye(6))


def test_multimode_continuous_form_matches_the_channels(quad):
    ctrl = velocity_law()
    A, B, C, D = robustness.multimode_continuous_ss(ctrl)
    assert A.shape[0] == 6 and B.shape == (6, 6) and C.shape == (6, 6)
    # channel L at 1 Hz: -g s / (1 + s / w_p)
    s = 2j * np.pi * 1.0
    H = C @ np.linalg.solve(s * np.eye(6) - A, B) + D
    expect = -30.0 * s / (1 + s / (2 * np.pi * 30.0))
    assert H[0, 0] == pytest.approx(expect, rel=1e-10)
    assert abs(H[0, 1]) < 1e-12
    # damping, not anti-damping: the nominal loop is stable
    assert robustness.closed_loop_poles(quad, (A, B, C, D)).real.max() < 0
    with pytest.raises(TypeError, match="continuous"):
        robustness.multimode_continuous_ss(object())


def test_trial_generators_are_seeded_and_independent():
    a = [g.uniform() for g in robustness.trial_rngs(5, 4, 0)]
    b = [g.uniform() for g in robustness.trial_rngs(5, 4, 0)]
    c = [g.uniform() for g in robustness.trial_rngs(5, 4, 1)]
    d = [g.uniform() for g in robustness.trial_rngs(6, 4, 0)]
    assert a == b and a != c and a != d and len(set(a)) == 4
    with pytest.raises(ValueError, match="trials"):
        robustness.trial_rngs(0, 0, 0)


def test_counts_are_reproducible_for_a_seed(quad, design):
    mm = robustness.multimode_continuous_ss(velocity_law())
    r1 = robustness.run_study(trials=6, seed=11, model=quad, design=design, multimode=mm)
    r2 = robustness.run_study(trials=6, seed=11, model=quad, design=design, multimode=mm)
    r3 = robustness.run_study(trials=6, seed=12, model=quad, design=design, multimode=mm)
    s1, s2 = robustness.summary(r1), robustness.summary(r2)
    for test in ("parameter_variation", "sensing_errors"):
        for name in ("modal", "multimode"):
            assert s1[test][name] == s2[test][name]
            np.testing.assert_array_equal(r1["max_real"][test][name], r2["max_real"][test][name])
        assert not np.array_equal(r1["max_real"][test]["modal"], r3["max_real"][test]["modal"])
        assert s1[test]["modal"]["trials"] == 6
    assert r1["nominal_stable"] == {"modal": True, "multimode": True}


def test_perturbed_plant_and_sensing_error_change_the_poles(quad, design):
    c = design.closed_controller_ss()
    # matched one to one, the closest pairing still moves by more than 1e-3 rad/s
    p0 = robustness.closed_loop_poles(quad, c)
    p1, q0 = match_poles(robustness.closed_loop_poles(quad.perturbed(3), c), p0)
    assert np.max(np.abs(p1 - q0)) > 1e-3
    S = np.eye(6) + 0.1 * np.random.default_rng(0).uniform(-1, 1, (6, 6))
    p2, q0 = match_poles(robustness.closed_loop_poles(quad, c, sens_map=S), p0)
    assert np.max(np.abs(p2 - q0)) > 1e-3


@pytest.mark.slow
def test_paper_scale_study(quad, design, tmp_path):
    """100 trials per test (the paper's 16/100 modal, 0/100 multi-mode, both stable with
    sensing errors); the counts depend on the model's perturbation ranges and on R."""
    mm = robustness.multimode_continuous_ss(velocity_law())
    res = robustness.run_study(trials=100, seed=0, model=quad, design=design, multimode=mm,
                               plots=str(tmp_path))
    s = robustness.summary(res)
    assert 3 <= s["parameter_variation"]["modal"]["unstable"] <= 50
    assert s["sensing_errors"]["modal"]["unstable"] == 0
    # the Euler-side reading of the sensing test uses the same draws as the OSEM side
    assert s["sensing_errors_euler"]["modal"]["trials"] == 100
    assert len(list(tmp_path.glob("fig6_*.png"))) == 2 * len(robustness.TESTS)
    assert res["elapsed_s"] < 60


def test_cli_robustness_json(capsys, tmp_path):
    import argparse
    import json
    p = argparse.ArgumentParser()
    ms.add_subcommands(p.add_subparsers(dest="cmd"))
    args = p.parse_args(["robustness", "--trials", "3", "--seed", "2", "--json",
                         "--plots", str(tmp_path)])
    assert args.func(args) == 0
    out = json.loads(capsys.readouterr().out)
    for test in robustness.TESTS:
        for name in ("modal", "multimode"):
            assert out[test][name]["trials"] == 3
            assert 0 <= out[test][name]["unstable"] <= 3
    assert out["seed"] == 2 and out["nominal_stable"] == {"modal": True, "multimode": True}
    assert len(list(tmp_path.glob("fig6_*.png"))) == 2 * len(robustness.TESTS)


def test_registry_form_equals_the_built_controller():
    from quad_damping.control import make_controller
    a = robustness.registry_multimode_ss("interrupted", "damped")
    b = robustness.multimode_continuous_ss(make_controller("interrupted", 256.0,
                                                                gain_state="damped"))
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_cli_robustness_text_and_bad_law(capsys):
    import argparse
    p = argparse.ArgumentParser()
    ms.add_subcommands(p.add_subparsers(dest="cmd"))
    args = p.parse_args(["robustness", "--trials", "2", "--multimode", "velocity"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "parameter_variation: modal" in out and "multi-mode (velocity)" in out
    args = p.parse_args(["robustness", "--trials", "2", "--multimode", "modal"])
    assert args.func(args) == 2
    assert "--multimode must be one of" in capsys.readouterr().err


def test_euler_side_sensing_error_is_identity_plus_error(quad, design):
    """The Euler-side variant closes the loop on exactly (I + E) x for each draw."""
    from quad_plant_sim.osem import uniform_matrix_error
    res = robustness.run_study(trials=3, seed=5, model=quad, design=design,
                               multimode=robustness.multimode_continuous_ss(velocity_law()))
    E = uniform_matrix_error(robustness.trial_rngs(5, 3, 1)[0], 0.1)
    want = robustness.closed_loop_poles(quad, design.closed_controller_ss(), sens_map=np.eye(6) + E)
    got = res["poles"]["sensing_errors_euler"]["modal"][0]
    # The same matrix is built on both paths, so the poles differ by eigensolver
    # round-off only: LAPACK's backward error is ~n eps ||A|| (n ~ 100 states,
    # ||A|| ~ 1e3 rad/s here), i.e. ~1e-11 absolute, and the poles of this loop are
    # well separated except for conjugates and near-repeated pairs, which the matching
    # pairs correctly whatever their last bits. 1e-9 is 100x that bound and still
    # 1e6x below the 1e-3 by which a sensing error moves them (the test above).
    g, w = match_poles(got, want)
    np.testing.assert_allclose(g, w, rtol=1e-9, atol=1e-9)
