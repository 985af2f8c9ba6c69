"""Tests of quad_damping.design.retune: the measure-fit-redesign cure of the robustness
study (``quad-design robustness --retune``).

Pure (no ROS). The draws are the robustness study's (trial_rngs(0, n, 0)); the campaign
runs on a seeded simulator, so every result is the same on every run. A short campaign
(16 s periods, 2 measured) keeps the file well under a minute.
"""

import json
import math

import numpy as np
import pytest

from quad_damping.design import retune
from quad_damping.design.robustness import STABILITY_TOL, closed_loop_poles, trial_rngs

FS = 256.0
CAMPAIGN = {"period_s": 16, "periods": 2}
TWO_PI = 2 * np.pi


# ------------------------------------------------------------ slowest_decay_s
def _pair(sigma, f_hz):
    return [complex(-sigma, TWO_PI * f_hz), complex(-sigma, -TWO_PI * f_hz)]


def test_slowest_decay_closed_form():
    # 1/e times 1/sigma: 1 s at 1 Hz, 2 s at 2 Hz, 100 s at 10 Hz (above the cutoff)
    p = np.array(_pair(1.0, 1.0) + _pair(0.5, 2.0) + _pair(0.01, 10.0))
    assert retune.slowest_decay_s(p, 6.0) == pytest.approx(2.0, rel=1e-12)
    assert retune.slowest_decay_s(p, None) == pytest.approx(100.0, rel=1e-12)
    assert retune.slowest_decay_s(p, 1.5) == pytest.approx(1.0, rel=1e-12)
    # a real pole (a controller state) is below any cutoff and counts: 1/0.25 = 4 s
    assert retune.slowest_decay_s(np.append(p, -0.25), 6.0) == pytest.approx(4.0, rel=1e-12)


def test_slowest_decay_inf_on_or_right_of_the_axis_below_the_cutoff_only():
    p = np.array(_pair(1.0, 1.0))
    assert retune.slowest_decay_s(np.append(p, _pair(-1e-3, 2.0)), 6.0) == math.inf
    assert retune.slowest_decay_s(np.append(p, _pair(0.0, 2.0)), 6.0) == math.inf
    assert retune.slowest_decay_s(np.append(p, 0.0), 6.0) == math.inf         # an integrator
    # growing above the cutoff (an undamped mode's business, judged by the stability
    # test, not the decay time)
    assert retune.slowest_decay_s(np.append(p, _pair(-1e-3, 8.0)), 6.0) == \
        pytest.approx(1.0, rel=1e-12)


# ------------------------------------------------------------------ one trial
def _nominal_unstable(n):
    """Per draw of trial_rngs(0, n, 0): is the nominal modal design unstable on it?"""
    from quad_plant_sim import suspension as qsus
    from quad_damping.control import modal
    nominal = qsus.load("quad_aligo.yaml").model
    ctrl = modal.design_modal(nominal).closed_controller_ss()
    return [bool(closed_loop_poles(nominal.perturbed(r), ctrl).real.max() > STABILITY_TOL)
            for r in trial_rngs(0, n, 0)]


@pytest.fixture(scope="module")
def first_unstable():
    """Index of the first draw the nominal design is unstable on (the study finds ~25
    of 100, so 20 draws hold one with probability 1 - 0.75^20 = 99.7 %; the draws are
    fixed, so it is found or not on every run alike)."""
    from quad_plant_sim import suspension as qsus
    from quad_damping.control import modal
    nominal = qsus.load("quad_aligo.yaml").model
    ctrl = modal.design_modal(nominal).closed_controller_ss()
    for i, r in enumerate(trial_rngs(0, 20, 0)):
        if closed_loop_poles(nominal.perturbed(r), ctrl).real.max() > STABILITY_TOL:
            return i
    pytest.fail("no draw among the first 20 is unstable under the nominal modal design")


@pytest.fixture(scope="module")
def trial(first_unstable):
    i = first_unstable
    # a fresh generator: perturbed() consumes the draw, so the one used above is spent
    rng = trial_rngs(0, i + 1, 0)[i]
    return retune.retune_trial({"index": i, "rng": rng, "suspension": "quad_aligo.yaml",
                                "fs": FS, "campaign": dict(CAMPAIGN), "noise_seed": i,
                                "output_limit_n": 0.1})


def test_retune_trial_cures_an_unstable_draw(trial, first_unstable):
    from quad_plant_sim import suspension as qsus
    t = trial
    assert t["index"] == first_unstable
    assert t["unstable_nominal"] is True
    assert t["decay_time_nominal_s"] == math.inf
    assert t["unstable_retuned"] is False
    assert t["max_real_retuned"] < -STABILITY_TOL
    assert np.max(np.asarray(t["poles_retuned"]).real) == t["max_real_retuned"]
    # the modal design's goal on the quad: damped modes within 10 s (1/e); measured 6.8 s
    assert t["decay_time_s"] <= 10.0
    # the judged draw is the study's: its true damped modes, in the result
    sus = qsus.load("quad_aligo.yaml")
    true = sus.model.perturbed(trial_rngs(0, first_unstable + 1, 0)[first_unstable])
    n = sus.damped_modes()
    assert np.array_equal(t["f_true_hz"], np.sort(true.frequencies_hz())[:n])
    err = np.asarray(t["mode_error_rel"])
    assert err.shape == (22,)
    assert np.allclose(err, np.abs(np.array(t["f_fit_hz"]) / t["f_true_hz"] - 1), rtol=1e-12)
    # the targets of the FRF fit (docs/ident.md: 0.2 % median-ish, 1 % worst); with noise
    # on and this short campaign the fit measured 1.0e-4 worst, 1.4e-6 median. The
    # nominal model is several % off on such a draw, so these fail a fit that did nothing
    nominal_err = np.abs(np.sort(sus.model.frequencies_hz())[:n] / t["f_true_hz"] - 1)
    assert nominal_err.max() > 0.01
    assert err.max() < 1e-2 and np.median(err) < 2e-3


def test_retune_trial_campaign_is_the_planned_one(trial):
    from quad_damping.ident.campaign import plan_campaign
    plan = plan_campaign("quad_aligo.yaml", fs=FS, **CAMPAIGN)
    # 6 records x (4 settle + 2 measured) x 16 s: settle from the velocity law's 9 s
    assert trial["campaign_s"] == plan.duration_s == 6 * (4 + 2) * 16.0
    assert isinstance(trial["clipped"], int) and trial["clipped"] >= 0
    assert trial["fit"]["method"] == "frf"
    assert json.loads(json.dumps(trial["fit"]))["adjustments"]        # JSON-ready


# ------------------------------------------------------------------- summary
def _fake(i, unstable_nominal, unstable_retuned, decay, err, campaign_s, fit_s, clipped):
    return {"index": i, "unstable_nominal": unstable_nominal,
            "unstable_retuned": unstable_retuned, "decay_time_s": decay,
            "mode_error_rel": err, "campaign_s": campaign_s, "fit_s": fit_s,
            "clipped": clipped}


def test_summary_keys_and_aggregates():
    res = {"trials": [_fake(0, True, False, 6.5, [1e-4, 3e-6, 2e-5], 576.0, 2.0, 3),
                      _fake(1, False, True, math.inf, [5e-3, 1e-6, 4e-6], 1536.0, 1.5, 0),
                      _fake(2, True, False, 8.0, [2e-4, 7e-6, 9e-6], 576.0, 3.5, 1)],
           "elapsed_s": 12.5, "workers": 3}
    s = retune.summary(res)
    m = s["modal_retuned"]
    # the keys, and the extras the text report prints
    assert {"unstable", "trials", "decay_time_s_max", "mode_error_max_rel",
            "campaign_s"} <= set(m)
    assert m["unstable"] == 1 and m["trials"] == 3
    assert m["decay_time_s_max"] == math.inf
    assert m["mode_error_max_rel"] == 5e-3
    assert m["mode_error_median_rel"] == pytest.approx(9e-6)      # median of all nine
    assert m["campaign_s"] == 1536.0 and m["fit_s_max"] == 3.5
    assert m["clipped_samples"] == 4 and m["elapsed_s"] == 12.5 and m["workers"] == 3
    assert s["modal_nominal"] == {"unstable": 2, "trials": 3}


def test_summary_of_a_real_trial(trial):
    s = retune.summary({"trials": [trial], "elapsed_s": 1.0, "workers": 1})
    m = s["modal_retuned"]
    assert m["unstable"] == 0 and m["trials"] == 1
    assert m["decay_time_s_max"] == trial["decay_time_s"]
    assert m["mode_error_max_rel"] == max(trial["mode_error_rel"])
    assert m["campaign_s"] == trial["campaign_s"]
    assert s["modal_nominal"]["unstable"] == 1


# ----------------------------------------------------------------------- CLI
def test_quad_design_robustness_retune_json(capsys, first_unstable):
    from quad_damping.design.cli import main
    # two trials, or as many as it takes to include the first unstable draw
    n = max(2, first_unstable + 1)
    rc = main(["robustness", "--trials", str(n), "--retune", "--workers", "1", "--period-s",
               "16", "--periods", "2", "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    doc = json.loads(out)            # nothing but the JSON on stdout (no progress lines)
    pv = doc["parameter_variation"]
    m = pv["modal_retuned"]
    assert {"unstable", "trials", "decay_time_s_max", "mode_error_max_rel",
            "campaign_s"} <= set(m)
    assert m["trials"] == n and m["workers"] == 1
    assert m["unstable"] == 0 and m["decay_time_s_max"] <= 10.0
    assert m["mode_error_max_rel"] < 1e-2
    assert m["campaign_s"] == 576.0
    # the retune's own judgement of the nominal design agrees with the study's (two code
    # paths) and with the count computed here
    flags = _nominal_unstable(n)
    assert flags[first_unstable]      # the run includes a draw that needs the cure
    want = sum(flags)
    assert pv["modal_nominal"] == {"unstable": want, "trials": n}
    assert pv["modal"]["unstable"] == want
