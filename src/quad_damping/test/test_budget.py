"""``quad-design budget``: the closed loop's noise budget at the test mass.

Checked against the design studies' own 10 Hz numbers (the modal study's sensor noise,
the multi-mode study's in-channel noise, the modal study's ground spectrum), against a
dense solve of the whole closed loop, and for its JSON schema and command line."""

import json

import numpy as np
import pytest

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim import noise as qnoise
from quad_plant_sim.model import build_quad_model
from quad_plant_sim.osem import load_osem_geometry
from quad_damping.control import make_controller
from quad_damping.control.multimode import load_design
from quad_damping.design import budget as bd
from quad_damping.design import cli
from quad_damping.design import modal_study
from quad_damping.design import multimode_channels as mc
from quad_damping.design.analysis import euler_sensor_noise_asd

FS = 256.0


@pytest.fixture(scope="module")
def plant():
    return build_quad_model(), load_osem_geometry()


@pytest.mark.parametrize("law", ["modal", "simple", "hybrid", "resonant"])
@pytest.mark.parametrize("fs", [None, FS])
def test_blockwise_response_equals_a_dense_solve_of_the_whole_loop(plant, law, fs):
    model, geo = plant
    ctrl = make_controller(law, FS)
    loop = bd.budget_loop(ctrl, model, geo, fs)
    f = np.array([0.2, 0.44, 1.0, 3.0, 10.0, 25.0])
    pts = 2j * np.pi * f if fs is None else np.exp(2j * np.pi * f / fs)
    A, B, C = loop["A"], loop["B"], loop["C"]
    dense = np.stack([C @ np.linalg.solve(p * np.eye(A.shape[0]) - A, B) for p in pts])
    got = bd.loop_frd(ctrl, model, geo, pts, fs)
    # two LU factorisations in the same basis, eliminating in different orders: equal to
    # ~1e-9 relative where the response is not itself at round-off level (8e-6 measured
    # on a 1e-14 cross-term of the sampled simple law); entries below 1e-12 of their
    # column's largest carry only an absolute bound
    col = np.max(np.abs(dense), axis=(0, 1), keepdims=True)
    assert np.all(np.abs(got - dense) <= 1e-5 * np.abs(dense) + 1e-12 * col)


def test_sensor_noise_is_the_modal_studys(plant):
    """The modal study's N (six OSEM noises through the whole continuous loop) per DOF."""
    ctx = modal_study.StudyContext()
    design = make_controller("modal", FS).design
    b = bd.compute_budget("modal", fs=None)
    at = b.at(10.0)
    for fam in design.families:
        ev = modal_study.evaluate(design, ctx, fam)
        for dof, value in ev["noise_at_10hz"].items():
            # same loop, same noise, different solves: round-off only
            assert at[f"L3.{dof}"]["sensor"] == pytest.approx(value, rel=1e-8), (fam, dof)


def test_ground_path_is_the_modal_studys_fig5_plus_the_cage(plant):
    ctx = modal_study.StudyContext()
    design = make_controller("modal", FS).design
    inertial = bd.compute_budget("modal", fs=None, osem_reference="inertial")
    cage = bd.compute_budget("modal", fs=None)
    i = [int(np.argmin(np.abs(inertial.frequency_hz - x))) for x in (0.3, 1.0, 10.0)]
    spec = modal_study.spectrum_at_test_mass(design, ctx, "L", inertial.frequency_hz[i])
    # Fig. 5's ground line is SP.L through the suspension only (OSEMs read inertially)
    got = inertial.asd[i, 0, bd.GROUND_SOURCES.index("ground SP.L")]
    assert got == pytest.approx(spec["ground"], rel=1e-8)
    # the suite's OSEMs read relative to the cage: below the modes the controller then
    # cancels part of the suspension-point motion it would otherwise see as M0 motion
    # (a different number at 0.3 Hz), but at 10 Hz the loop gain is small and the cage
    # term changes the x ground contribution by < 1 %
    c = cage.asd[i, 0, 0]
    assert c[2] == pytest.approx(got[2], rel=0.01)
    assert abs(c[0] / got[0] - 1) > 0.01


@pytest.mark.parametrize("law", ["simple", "interrupted"])
def test_in_channel_sensor_noise_is_the_multimode_studys(plant, law):
    model, geo = plant
    study = mc.evaluate_mimo(model, load_design()["designs"][law], geometry=geo)
    ctrl = make_controller(law, FS)
    _, He = bd.loop_frd(ctrl, model, geo, np.array([2j * np.pi * 10.0]), None, euler=True)
    en = euler_sensor_noise_asd([10.0])[:, 0]
    for i, d in enumerate(DOFS):
        mine = abs(He[0, i, i]) * en[i]
        # the study closes each loop with a one-sample Pade delay (its design margin);
        # at 10 Hz the loop gain is small and the delay moves |T| by < 1 %
        assert mine == pytest.approx(study["dofs"][d]["noise_at_10hz"], rel=0.01), d
    # the whole budget counts every Euler channel's noise: the pitch channel's
    # (10.8 rad/m of OSEM noise) reaches x through the L/P coupling of the chain and
    # is 4.5 x the x channel's own at 10 Hz for these laws
    b = bd.compute_budget(law, fs=None)
    assert b.at(10.0)["L3.L"]["sensor"] > 3.0 * study["dofs"]["L"]["noise_at_10hz"]


@pytest.mark.parametrize("law", ["simple", "modal"])
def test_sampled_loop_agrees_with_the_continuous_at_10hz(law):
    c = bd.compute_budget(law, fs=None).at(10.0)
    s = bd.compute_budget(law, fs=FS).at(10.0)
    for name in c:
        # ZOH plant, bilinear filters, ZOH observer at 256 Hz: 0.2-0.3 % at 10 Hz in x
        # (measured); the tolerance leaves room for the other DOFs (2 %)
        assert s[name]["total"] == pytest.approx(c[name]["total"], rel=0.02), name


def test_sources_add_in_quadrature_and_the_json_schema():
    b = bd.compute_budget("modal")
    assert np.allclose(b.total ** 2, np.sum(b.asd ** 2, axis=2), rtol=1e-12)
    assert b.frequency_hz[0] == pytest.approx(0.1) and b.frequency_hz[-1] == pytest.approx(30.0)
    assert np.all(np.diff(b.frequency_hz) > 0)
    doc = json.loads(json.dumps(bd.budget_json(b)))         # plain JSON
    assert doc["schema"] == bd.SCHEMA and doc["law"] == "modal"
    assert doc["sample_rate_hz"] == FS
    assert set(doc["dofs"]) == {f"L3.{d}" for d in DOFS}
    x = doc["dofs"]["L3.L"]
    n = len(x["frequency_hz"])
    assert set(x["sources"]) == set(bd.GROUND_SOURCES + bd.SENSOR_SOURCES)
    assert all(len(v) == n for v in x["sources"].values()) and len(x["total"]) == n
    assert x["limit_at_10hz"] == 1e-20 and doc["dofs"]["L3.R"]["limit_at_10hz"] is None
    assert set(x["at_10hz"]) >= set(x["sources"]) | {"total"}
    assert x["at_10hz"]["total"] == pytest.approx(b.at()["L3.L"]["total"], rel=1e-5)
    # Table I in the band only
    lim = np.array([np.nan if v is None else v for v in x["limit"]], float)
    f = np.array(x["frequency_hz"])
    assert np.all(np.isnan(lim[f < 10.0])) and lim[np.argmin(abs(f - 20))] == pytest.approx(
        2.5e-21, rel=1e-3)
    # the undamped bounce and roll modes are listed as lines, and dominate their bands
    assert [round(ln["frequency_hz"], 2) for ln in doc["lines"]] == [8.76, 12.47]
    bands = doc["dofs"]["L3.V"]["bands"]
    k = next(i for i, (lo, hi) in enumerate(zip(bands["edges_hz"][:-1], bands["edges_hz"][1:]))
             if lo <= 8.762 < hi)
    assert bands["line_fraction"][k] > 0.9
    assert doc["not_modelled"] and "actuator" in doc["not_modelled"][0]


def test_off_law_has_no_sensor_noise_and_every_mode_a_line():
    b = bd.compute_budget("off")
    assert np.all(b.asd[:, :, 6:] == 0)
    assert len(b.lines) == 24


def test_ground_is_the_noise_models(plant):
    """With the loop open, each ground source is the suspension's transfer times the
    configured suspension-point ASD."""
    model, geo = plant
    b = bd.compute_budget("off", fs=None)
    f = np.array([2.0])
    i = int(np.argmin(np.abs(b.frequency_hz - 2.0)))
    f = b.frequency_hz[i:i + 1]
    H = model.frequency_response(f, inputs=["SP.L"], outputs=["L3.L"])[0, 0, 0]
    assert b.asd[i, 0, 0] == pytest.approx(abs(H) * qnoise.suspoint_asd(f, "L")[0], rel=1e-8)


def test_cli_budget_json_text_and_plots(tmp_path, capsys):
    assert cli.main(["budget", "--law", "simple", "--json", "--plots", str(tmp_path),
                     "--out", str(tmp_path / "b.json")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["law"] == "simple" and doc["gain_state"] == "damping"
    assert json.loads((tmp_path / "b.json").read_text()) == doc
    assert (tmp_path / "budget_simple_damping.png").stat().st_size > 10000
    assert (tmp_path / "budget_simple_damping_x.png").is_file()
    assert cli.main(["budget", "--law", "modal,simple", "--gain-state", "damping,damped",
                     "--fs", "0"]) == 0
    out = capsys.readouterr().out
    assert out.count("noise budget: law") == 4 and "continuous loop" in out
    assert "L3.L" in out and "not modelled" in out


def test_cli_refuses_an_unknown_law(capsys):
    assert cli.main(["budget", "--law", "nonsense"]) == 2
    err = capsys.readouterr().err
    assert "nonsense" in err and "modal" in err
