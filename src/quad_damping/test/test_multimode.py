"""Multi-mode design studies and the quad-design CLI (quad_damping.design.multimode_study, design_cli)."""

import importlib
import json
import math

import pytest

from quad_damping.design import cli as design_cli
from quad_damping.design import multimode_study as ms
from quad_damping.control import MULTIMODE_LAWS, load_design
from quad_msgs_tools.conventions import DOFS


@pytest.fixture(scope="module")
def model():
    from quad_plant_sim.model import build_quad_model
    return build_quad_model()


@pytest.fixture(scope="module")
def sweep(model):
    return ms.velocity_sweep(model)


def test_velocity_sweep_reproduces_fig7(sweep):
    o = sweep["optimum"]
    # paper: 18 s to 2 %, 1/e 4.5 s (Sec. VI); the 4-mass chain of the public parameters
    assert o["settling_time_s"] == pytest.approx(18.0, rel=0.10)
    assert o["decay_time_s"] == pytest.approx(4.5, rel=0.12)
    assert 500 < o["damping_kg_per_s"] < 2000
    # an optimum, not an end of the sweep: weaker and stronger damping both settle slower
    ts = [p["settling_time_s"] for p in sweep["sweep"]]
    assert ts[0] > 2 * o["settling_time_s"] and ts[-1] > 2 * o["settling_time_s"]
    assert "difference" in sweep and sweep["paper"]["settling_time_s"] == 18.0


def test_saved_designs_cover_every_law_and_dof_and_meet_the_noise_limit():
    d = load_design()
    assert d["generated_by"] == "quad-design multimode --dof all --write"
    lim = d["design_inputs"]["targets"]["noise_limits"]
    for law in MULTIMODE_LAWS:
        for dof in DOFS:
            e = d["designs"][law][dof]
            assert e["metrics"]["noise_at_10hz"] <= lim[dof]
            assert len(e["modules"]) == 2 and e["gain"] > 0
    assert set(d["designs"]["velocity"]) == set(DOFS)


def test_yaw_interrupted_design_reproduces(model):
    saved = load_design()["designs"]["interrupted"]["Y"]
    again = ms.design_channel(model, "interrupted", "Y")
    assert again["gain"] == saved["gain"]
    assert again["modules"] == saved["modules"]


def test_an_optimised_design_reproduces(model):
    saved = load_design()["designs"]["resonant"]["Y"]
    again = ms.design_channel(model, "resonant", "Y")
    assert again["gain"] == saved["gain"] and again["modules"] == saved["modules"]


def test_saved_metrics_match_a_fresh_evaluation(model):
    saved = load_design()["designs"]["truncated"]["P"]["metrics"]
    fresh = ms.evaluate_channel(model, "truncated", "P")
    assert fresh["settling_time_s"] == pytest.approx(saved["settling_time_s"], rel=1e-4)
    assert fresh["noise_at_10hz"] == pytest.approx(saved["noise_at_10hz"], rel=1e-4)


def test_cli_velocity_sweep_json_schema(capsys):
    assert design_cli.main(["velocity-sweep", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["optimum"]) >= {"damping_kg_per_s", "settling_time_s", "decay_time_s"}
    assert isinstance(out["sweep"], list) and len(out["sweep"]) > 10


def test_cli_multimode_yaw_json_schema(capsys, tmp_path):
    assert design_cli.main(["multimode", "--dof", "Y", "--json", "--plots", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["dof"] == "Y"
    assert set(out["laws"]) == {"simple", "truncated", "interrupted", "resonant"}
    for e in out["laws"].values():
        assert set(e) >= {"settling_time_s", "decay_time_s", "phase_margin_deg", "noise_at_10hz",
                          "noise_limit_at_10hz"}
        assert e["noise_at_10hz"] <= e["noise_limit_at_10hz"]
        # an unstable six-loop closed loop reports "inf" (JSON) and says so
        assert (e["mimo_stable"] and math.isfinite(e["settling_time_s"])) or \
            (not e["mimo_stable"] and e["settling_time_s"] == "inf")
    assert all(e["mimo_stable"] for e in out["laws"].values())
    assert "paper" in out and "difference" in out
    assert (tmp_path / "fig8_open_loop_Y.png").stat().st_size > 1000
    assert (tmp_path / "fig9_noise_Y.png").stat().st_size > 1000


def test_cli_rejects_bad_dof():
    with pytest.raises(SystemExit):
        design_cli.main(["multimode", "--dof", "Q"])


def test_extensions_are_optional_but_real_errors_propagate(monkeypatch):
    real = importlib.import_module

    def missing(name, *a):
        if name in design_cli.EXTENSIONS:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return real(name, *a)

    monkeypatch.setattr(importlib, "import_module", missing)
    p = design_cli.build_parser()
    assert p.parse_args(["velocity-sweep"]).command == "velocity-sweep"

    def broken(name, *a):
        if name == "quad_damping.design.report":
            raise ModuleNotFoundError("No module named 'matplotlib.nope'", name="matplotlib.nope")
        return missing(name, *a)

    monkeypatch.setattr(importlib, "import_module", broken)
    with pytest.raises(ModuleNotFoundError, match="matplotlib.nope"):
        design_cli.build_parser()


def test_extension_subcommands_are_added(monkeypatch):
    import argparse
    import types
    fake = types.ModuleType("quad_damping.design.report")
    fake.add_subcommands = lambda sub: sub.add_parser("fake-report")
    real = importlib.import_module

    def imp(name, *a):
        if name == "quad_damping.design.report":
            return fake
        if name == "quad_damping.design.modal_study":
            raise ModuleNotFoundError("x", name=name)
        return real(name, *a)

    monkeypatch.setattr(importlib, "import_module", imp)
    p = design_cli.build_parser()
    assert isinstance(p, argparse.ArgumentParser)
    assert p.parse_args(["fake-report"]).command == "fake-report"


def test_velocity_plot(sweep, tmp_path):
    path = ms.plot_velocity_sweep(sweep, tmp_path / "f7.png")
    assert path.stat().st_size > 1000


def test_damped_multipliers_match_the_gain_state_file(model):
    from quad_damping.control import gain_state_multipliers
    got = ms.damped_multipliers(model)
    saved = gain_state_multipliers("damped")
    assert [got[d]["multiplier"] for d in DOFS] == pytest.approx(list(saved))
