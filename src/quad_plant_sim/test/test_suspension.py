"""Any suspension (issue 15): names, OSEM layouts checked against the suspension, the
damping cutoff, the fingerprint, near-slack wires, 2 to 4 stages."""

import copy
import json

import numpy as np
import pytest
import yaml

from quad_msgs_tools.paths import config_dir, config_path
from quad_plant_sim import suspension as qsus
from quad_plant_sim.cli import main as model_cli
from quad_plant_sim.config import ConfigError, load_suspension, parse_suspension
from quad_plant_sim.model import MIN_TENSION_FRACTION, build_model
from quad_plant_sim.osem import load_osem_geometry
from quad_plant_sim.simulator import PlantSimulator

EXAMPLES = {"quad_aligo": (4, 24, 22), "small_triple": (3, 18, 16), "double_example": (2, 12, 12)}


def _doc(name):
    return yaml.safe_load(qsus.resolve_path(name).read_text())


def _write(tmp_path, doc, name="sus.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_two_three_and_four_stages_load_with_their_cutoff(name):
    sus = qsus.load(name)
    n_stages, n_modes, n_damped = EXAMPLES[name]
    assert len(sus.stages) == n_stages and sus.model.n == n_modes
    assert sus.damped_modes() == n_damped
    assert sus.geometry.stage == sus.top == sus.stages[0]
    f = sus.model.frequencies_hz()
    assert np.all(f[:n_damped] < sus.damped_below_hz)
    assert np.all(f[n_damped:] >= sus.damped_below_hz)


def test_names_resolve_in_config_and_its_suspensions_folder(tmp_path):
    base = config_dir().resolve()
    assert qsus.resolve_path("quad_aligo") == base / "quad_aligo.yaml"
    assert qsus.resolve_path("quad_aligo.yaml") == base / "quad_aligo.yaml"
    assert qsus.resolve_path("small_triple") == base / "suspensions/small_triple/suspension.yaml"
    p = _write(tmp_path, _doc("quad_aligo"))
    assert qsus.resolve_path(str(p)) == p.resolve()
    with pytest.raises(ConfigError, match="no such suspension.*looked for"):
        qsus.resolve_path("no_such_suspension")


def test_the_default_is_the_shipped_quad_with_the_shipped_matrices():
    sus = qsus.load()
    assert sus.is_default and not qsus.load("small_triple").is_default
    geo = load_osem_geometry("quad_osems.yaml")
    S, A = sus.matrices()
    # the same numbers the laws' defaults use: the quad path stays bit-identical
    assert np.array_equal(S, geo.sensing_matrix()) and np.array_equal(A, geo.actuation_matrix())
    assert np.array_equal(sus.geometry.cage_motion_matrix(), geo.cage_motion_matrix())
    assert sus.model is qsus.load().model


def test_the_layout_names_and_order_come_from_its_file():
    tri = qsus.load("small_triple")
    assert tri.geometry.names == ("T1", "T2", "T3", "LF", "RT", "SD")
    assert tri.geometry.slot("T1") == 0 and tri.geometry.slot("F1") == 0
    assert tri.geometry.slot("SD") == 5
    with pytest.raises(ValueError, match="unknown OSEM 'F9'"):
        tri.geometry.slot("F9")


def test_the_simulator_reads_and_drives_the_layouts_stage_by_its_own_names():
    tri = qsus.load("small_triple")
    sim = PlantSimulator(tri.model, tri.geometry, 256.0, seed=0, ground=False,
                         sensor_noise=False)
    assert sim.osem_stage == "M1" and sim.osem_names == ("F1", "F2", "F3", "LF", "RT", "SD")
    sim.reset()
    sim.kick("L", 1e-3)            # a top-stage Euler impulse: M1.L
    for _ in range(20):
        y, x = sim.output()
        sim.step(np.zeros(6))
    assert x[sim.truth_names.index("M1.L")] > 0
    # longitudinal motion is seen by the face sensors LF, RT (slots 3, 4); the top ones
    # see only the pitch the L/P family couples in (600x weaker after 20 samples)
    assert y[3] > 0 and y[4] > 0
    assert np.max(np.abs(y[[0, 1, 2, 5]])) < 1e-2 * y[3]
    sim.set_fault("T2", 1e-4, 3.0)      # a fault given by the layout's own name ...
    assert sim._fault.channel == "F2"   # ... lands on its channel


def test_an_osem_outside_the_top_stage_is_an_error_naming_it(tmp_path):
    # the case: the quad's layout on a 0.16 m wide top mass (its SD at y = 0.239 m)
    doc = _doc("small_triple")
    doc["suspension"]["osems"] = str(config_path("quad_osems.yaml"))
    with pytest.raises(ConfigError, match=r"stage: the OSEMs are on 'M0'.*top stage 'M1'"):
        qsus.load(_write(tmp_path, doc))
    lay = yaml.safe_load(config_path("quad_osems.yaml").read_text())
    lay["stage"] = "M1"
    lay.pop("suspension_point_to_com_m")
    (tmp_path / "lay.yaml").write_text(yaml.safe_dump(lay))
    doc["suspension"]["osems"] = "lay.yaml"          # relative to the suspension file
    with pytest.raises(ConfigError, match=r"osems\.F1\.position_m: z = 0\.0567 m is outside "
                                          r"the top stage 'M1' \(z edge 0\.07 m, from size_m"):
        qsus.load(_write(tmp_path, doc))
    # the triple's own layout with its side sensor where the quad has it (y = 0.2386 m)
    lay = yaml.safe_load(qsus.load("small_triple").osem_path.read_text())
    lay["osems"]["SD"]["position_m"] = [0.0, 0.2386, 0.0]
    (tmp_path / "lay.yaml").write_text(yaml.safe_dump(lay))
    with pytest.raises(ConfigError, match=r"osems\.SD\.position_m: y = 0\.2386 m is outside "
                                          r"the top stage 'M1' \(y edge 0\.16 m"):
        qsus.load(_write(tmp_path, doc))


def test_a_wrong_suspension_point_spacing_is_an_error_and_a_missing_one_is_the_models(tmp_path):
    tri = qsus.load("small_triple")
    assert not yaml.safe_load(tri.osem_path.read_text()).get("suspension_point_to_com_m")
    from quad_plant_sim.model import nominal_com_m
    assert np.array_equal(tri.geometry.suspension_point_to_com, nominal_com_m(tri.spec)[0])
    lay = yaml.safe_load(tri.osem_path.read_text())
    lay["suspension_point_to_com_m"] = [0.0, 0.0, -0.4162]   # the quad's
    (tmp_path / "osems.yaml").write_text(yaml.safe_dump(lay))
    doc = _doc("small_triple")
    with pytest.raises(ConfigError, match=r"suspension_point_to_com_m: .*off by 0\.169 m"):
        qsus.load(_write(tmp_path, doc))


def test_a_layout_file_names_six_unique_osems(tmp_path):
    lay = yaml.safe_load(qsus.load("small_triple").osem_path.read_text())
    del lay["osems"]["T3"]
    (tmp_path / "osems.yaml").write_text(yaml.safe_dump(lay))
    with pytest.raises(ConfigError, match=r"six OSEMs needed.*got 5"):
        qsus.load(_write(tmp_path, _doc("small_triple")))


def test_fingerprint_follows_the_physics_and_the_rate_only(tmp_path):
    quad = qsus.load()
    fp = quad.fingerprint(256.0)
    assert fp.startswith("sha256:") and len(fp) == 7 + 16
    assert quad.fingerprint(256.0) == fp and quad.fingerprint(512.0) != fp
    doc = _doc("quad_aligo")
    doc["suspension"]["osems"] = str(config_path("quad_osems.yaml"))
    renamed = copy.deepcopy(doc)
    renamed["suspension"]["name"] = "my quad"
    renamed["suspension"]["control"]["damped_below_hz"] = 7.0     # a design input, not physics
    assert qsus.load(_write(tmp_path, renamed, "a.yaml")).fingerprint(256.0) == fp
    heavier = copy.deepcopy(doc)
    heavier["suspension"]["stages"][3]["mass_kg"] = 39.6 * (1 + 1e-9)
    assert qsus.load(_write(tmp_path, heavier, "b.yaml")).fingerprint(256.0) != fp
    lay = yaml.safe_load(config_path("quad_osems.yaml").read_text())
    lay["osems"]["SD"]["position_m"][1] = 0.2380
    (tmp_path / "lay.yaml").write_text(yaml.safe_dump(lay))
    moved = copy.deepcopy(doc)
    moved["suspension"]["osems"] = "lay.yaml"
    assert qsus.load(_write(tmp_path, moved, "c.yaml")).fingerprint(256.0) != fp


def test_a_near_slack_wire_is_a_load_time_error_naming_it():
    # the case: an asymmetric fibre attachment that leaves two fibres unloaded
    spec = load_suspension("quad_aligo.yaml")
    ws = spec.wire_set("L2-L3")
    lo, up = ws.lower_points_m.copy(), ws.upper_points_m.copy()
    lo[:, 0] = up[:, 0] = [0.03, 0.0, 0.03, 0.0]     # c.o.m. under the x = 0 pair
    bad = spec.replace_wire_set("L2-L3", lower_points_m=lo, upper_points_m=up)
    with pytest.raises(ConfigError, match=r"wire_sets\[3\] \(L2-L3\): wire 0 is near-slack at "
                                          r"the configured geometry: .* limit 10 %"):
        build_model(bad)
    # just inside the limit still builds: 0.1 of the mean tension is the line
    lo[:, 0] = up[:, 0] = [0.03, -0.01, 0.03, -0.01]
    t = build_model(spec.replace_wire_set("L2-L3", lower_points_m=lo, upper_points_m=up)
                    ).equilibrium["tension_n"]["L2-L3"]
    assert np.min(t) / np.mean(t) > MIN_TENSION_FRACTION


def test_control_section_is_validated():
    doc = _doc("quad_aligo")
    for edit, match in ((lambda c: c.update(damped_below=6.0), r"control: unknown entries"),
                        (lambda c: c.update(damped_below_hz=-1.0), r"damped_below_hz: must be > 0"),
                        (lambda c: c["noise_limits_at_10hz"].update(Q=1.0), r"unknown DOFs \['Q'\]")):
        d = copy.deepcopy(doc)
        edit(d["suspension"]["control"])
        with pytest.raises(ConfigError, match=match):
            parse_suspension(d)
    d = copy.deepcopy(doc)
    d["suspension"]["stages"][0]["name"] = "M.0"
    with pytest.raises(ConfigError, match=r"stages\[0\]\.name: 'M\.0' is not a valid stage name"):
        parse_suspension(d)
    d = copy.deepcopy(doc)
    d["suspension"]["dampedbelow"] = 1
    with pytest.raises(ConfigError, match=r"suspension: unknown entries \['dampedbelow'\]"):
        parse_suspension(d)


def test_quad_model_for_a_triple_with_its_own_stage_and_osem_names(capsys, tmp_path):
    assert model_cli(["modes", "--suspension", "small_triple", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["stages"] == ["M1", "M2", "M3"] and doc["osems"][:3] == ["T1", "T2", "T3"]
    assert doc["damped_modes"] == 16 and len(doc["modes"]) == 18
    assert model_cli(["plot", "--suspension", "small_triple", "--out", str(tmp_path),
                      "--points", "100"]) == 0
    files = {p.name for p in tmp_path.glob("*.png")}
    # every key transfer function of the top stage M1 (the issue: 2 of 9 with 'M0' assumed)
    assert {"bode_M1L_to_M1L.png", "bode_M1L_to_M3L.png", "bode_M1P_to_M3P.png",
            "bode_M1Y_to_M3Y.png", "bode_M1T_to_M3T.png", "bode_M1V_to_M3V.png",
            "bode_M1R_to_M3R.png", "bode_SPL_to_M3L.png", "bode_SPV_to_M3V.png"} <= files
