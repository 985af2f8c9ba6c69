"""Tests of quad_damping.design.modal_study: cost function, sweep, x result, spectrum, CLI."""

import argparse
import json
import warnings

import numpy as np
import pytest
import scipy.signal
import yaml

from quad_damping.control import modal
from quad_damping.design import modal_study as ms

warnings.filterwarnings("ignore", category=scipy.signal.BadCoefficients)


@pytest.fixture(scope="module")
def ctx():
    return ms.StudyContext()


@pytest.fixture(scope="module")
def design(ctx):
    return modal.design_modal(ctx.model, ctx.cfg)


def test_context_uses_table_I_and_the_osem_noise(ctx):
    assert ctx.limits["L"] == 1e-20 and ctx.limits["P"] == 1e-17 and "R" not in ctx.limits
    assert ctx.osem_asd == pytest.approx(7e-11, rel=0.05)
    assert ctx.goal_s == 10.0 and ctx.f_noise == 10.0
    assert ctx.bottom == "L3"


def test_evaluate_terms(design, ctx):
    ev = ms.evaluate(design, ctx, "TRP")
    assert ev["stable"]
    assert set(ev["decay_time_s"]) == {"T", "R", "P"}
    Ts = max(ev["decay_time_s"].values()) / 10.0
    N = max(ev["noise_at_10hz"][d] / ctx.limits[d] for d in ("T", "P"))
    assert ev["cost"] == pytest.approx(Ts ** 2 + N ** 2, rel=1e-12)
    assert all(ev["settling_time_s"][d] > ev["decay_time_s"][d] for d in ev["decay_time_s"])


def test_sweep_has_the_shape_of_fig4(design, ctx):
    sw = ms.sweep_family(design, ctx, "L", [1e-4, 1e-3, 1e-2, 1e-1])
    noise = [s["noise_cost"] for s in sw]
    settle = [s["settling_cost"] for s in sw]
    # a lighter measurement weight (small R) trusts the noisy sensor more: more noise,
    # faster damping; a heavy one the opposite
    assert all(a > b for a, b in zip(noise, noise[1:]))
    assert settle[-1] > 5 * settle[0]
    assert all(s["cost"] == pytest.approx(s["noise_cost"] + s["settling_cost"]) for s in sw)


def test_x_optimum_meets_both_requirements(design, ctx):
    new, res = ms.optimise_family(design, ctx, "L", grid=np.logspace(-3, -1, 7))
    rep = ms.family_report("L", res, ctx)
    # the paper: an optimum with J < 1, i.e. 1/e within 10 s and 1e-20 m/rtHz at 10 Hz
    assert rep["cost"] < 1.0
    assert rep["meets_decay_goal"] and rep["meets_noise_limit"]
    assert rep["decay_time_s"] < 10.0 and rep["noise_at_10hz"] < 1e-20
    assert 1e-3 < rep["R_opt"] < 1e-1
    assert new.families["L"].R[0] == pytest.approx(rep["R_opt"])
    assert rep["cost"] <= min(s["cost"] for s in rep["sweep"]) + 1e-12
    with pytest.raises(ValueError, match="at least 3"):
        ms.optimise_family(design, ctx, "L", grid=[1e-3, 1e-2])


def test_spectrum_components(design, ctx):
    sp = ms.spectrum_at_test_mass(design, ctx, "L", f_hz=np.array([0.3, 1.0, 10.0, 20.0]))
    assert np.all(np.isfinite(sp["ground"])) and np.all(sp["sensor"] > 0)
    np.testing.assert_allclose(sp["total"] ** 2, sp["ground"] ** 2 + sp["sensor"] ** 2)
    assert np.isnan(sp["requirement"][0]) and sp["requirement"][2] == pytest.approx(1e-20)
    assert sp["requirement"][3] == pytest.approx(1e-20 / 4)
    # sensor-noise contribution at 10 Hz = evaluate()'s figure
    ev = ms.evaluate(design, ctx, "L")
    assert sp["sensor"][2] == pytest.approx(ev["noise_at_10hz"]["L"], rel=0.05)


def test_loop_bode_of_the_1hz_example():
    f = np.array([0.5, 1.0, 10.0])
    L, k = ms.modal_loop_bode(1.0, 0.1, f)
    assert k > 0
    assert abs(L[1]) > 1.0 > abs(L[2])         # resonant peak above 1, notch far below


def _parser():
    p = argparse.ArgumentParser()
    ms.add_subcommands(p.add_subparsers(dest="cmd"))
    return p


@pytest.mark.slow
def test_cli_modal_json_and_plots(tmp_path, capsys):
    cfg = {"modal": modal.load_modal_config()}
    cfg["modal"]["study"]["R_grid"] = [-3.0, -1.0, 5]
    path = tmp_path / "modal_small.yaml"
    path.write_text(yaml.safe_dump(cfg))
    args = _parser().parse_args(["modal", "--family", "L", "--json", "--plots",
                                 str(tmp_path / "fig"), "--config", str(path)])
    assert args.func(args) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("family", "R_opt", "cost", "settling_time_s", "decay_time_s", "noise_at_10hz",
                "noise_limit_at_10hz", "sweep"):
        assert key in out
    assert out["family"] == "L" and len(out["sweep"]) == 5
    assert set(out["sweep"][0]) == {"R", "settling_cost", "noise_cost", "cost"}
    names = sorted(p.name for p in (tmp_path / "fig").iterdir())
    assert names == ["fig3_modal_loop_bode.png", "fig4_cost_vs_R_L.png", "fig5_x_spectrum.png"]


def test_cli_rejects_unknown_family(capsys):
    args = _parser().parse_args(["modal", "--family", "Q"])
    assert args.func(args) == 2
    assert "unknown family" in capsys.readouterr().err
    args = _parser().parse_args(["robustness", "--trials", "0"])
    assert args.func(args) == 2


def test_jsonable_handles_non_finite():
    assert ms._jsonable({"a": np.float64(np.inf), "b": [np.nan, 1]}) == {"a": "inf", "b": [None, 1]}
