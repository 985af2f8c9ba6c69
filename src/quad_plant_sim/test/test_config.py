"""Tests of the suspension configuration loader: the default files and every bad input."""

import copy

import numpy as np
import pytest
import yaml

from quad_msgs_tools.paths import config_path
from quad_plant_sim.config import ConfigError, load_suspension, parse_suspension


@pytest.fixture(scope="module")
def doc():
    with open(config_path("quad_aligo.yaml"), encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def _bad(doc, edit):
    d = copy.deepcopy(doc)
    edit(d["suspension"])
    return d


def test_default_quad_config_values():
    spec = load_suspension("quad_aligo.yaml")
    assert spec.stage_names == ("M0", "L1", "L2", "L3")
    assert [s.mass_kg for s in spec.stages] == [22.11, 22.011, 39.6, 39.6]
    assert spec.mechanical_q == 1e6
    assert [w.count for w in spec.wire_sets] == [2, 4, 4, 4]
    assert spec.wire_sets[3].blades is None
    # blade rule of the 2005 model: k = m_stage (2 pi f)^2 / 2 per blade
    k = spec.wire_sets[0].blades.stiffness_n_m[0]
    assert k == pytest.approx(0.5 * 22.11 * (2 * np.pi * 2.33) ** 2)
    assert spec.wire_sets[1].blades.tips == ((0, 1), (2, 3))
    i0 = spec.stage("M0").inertia_kg_m2
    assert i0[0, 0] == 0.4558 and i0[1, 1] == 0.0712 and i0[2, 2] == 0.4547
    assert i0[0, 1] == i0[1, 0] != 0.0          # assumed small pitch-roll product
    assert len(spec.perturbation.attachment_planes) == 4


def test_every_number_of_the_default_config_has_a_comment():
    """Config is data: every scalar number carries a unit / source comment."""
    import re
    text = config_path("quad_aligo.yaml").read_text(encoding="utf-8")
    scalar = re.compile(r"^\s*-?\s*(\w+):\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)\s*(#.*)?$")
    checked = 0
    for line in text.splitlines():
        m = scalar.match(line)
        if m:
            checked += 1
            assert m.group(3), f"number without a comment: {line.strip()}"
    assert checked > 30


def test_load_by_path_and_by_name_agree():
    a = load_suspension("quad_aligo.yaml")
    b = load_suspension(config_path("quad_aligo.yaml"))
    assert a.stage_names == b.stage_names and a.source == b.source


def test_loss_angle_alternative(doc):
    d = _bad(doc, lambda s: s.update(loss={"loss_angle": 1e-4}))
    assert parse_suspension(d).mechanical_q == pytest.approx(1e4)


@pytest.mark.parametrize("edit, match", [
    (lambda s: s["stages"][1].pop("mass_kg"), r"stages\[1\]\.mass_kg: missing"),
    (lambda s: s["stages"][1].update(mass_kg=-3.0), r"stages\[1\]\.mass_kg: must be > 0"),
    (lambda s: s["stages"][2].update(mass_kg="heavy"),
     r"stages\[2\]\.mass_kg: expected a number"),
    (lambda s: s["stages"][0]["inertia_kg_m2"].pop("yy"),
     r"stages\[0\]\.inertia_kg_m2\.yy: missing"),
    (lambda s: s["stages"][0]["inertia_kg_m2"].update(xy=1.0),
     r"stages\[0\]\.inertia_kg_m2: inertia tensor is not positive definite"),
    (lambda s: s["stages"][0]["inertia_kg_m2"].update(zz=5.0),
     r"stages\[0\]\.inertia_kg_m2: .*triangle"),
    (lambda s: s.pop("stages"), r"suspension\.stages: missing"),
    (lambda s: s["wire_sets"][1].pop("radius_m"), r"wire_sets\[1\]\.radius_m: missing"),
    (lambda s: s["wire_sets"][1].update(length_m=0.1),
     r"wire_sets\[1\]\.length_m: 0.1 m is shorter than the 0.1400 m horizontal span"),
    (lambda s: s["wire_sets"][2].update(count=3), r"wire_sets\[2\]\.upper_points_m: 4 points"),
    (lambda s: s["wire_sets"][2].update(upper="M9"), r"wire_sets\[2\]\.upper: unknown stage"),
    (lambda s: s["wire_sets"][2].update(upper="L3"),
     r"wire_sets\[2\]\.upper: 'L3' must be a stage above"),
    (lambda s: s["wire_sets"][3].update(youngs_modulus_pa=0),
     r"wire_sets\[3\]\.youngs_modulus_pa: must be > 0"),
    (lambda s: s["wire_sets"][1]["blades"].update(tips=[[0, 1], [1, 3]]),
     r"wire_sets\[1\]\.blades\.tips\[1\]: wire 1 hangs from two blade tips"),
    (lambda s: s["wire_sets"][1]["blades"].update(tips=[[0, 7]]),
     r"wire_sets\[1\]\.blades\.tips\[0\]: wire index 7 out of range"),
    (lambda s: s["wire_sets"][1]["blades"].update(stiffness_n_m=100.0),
     r"wire_sets\[1\]\.blades: give exactly one of"),
    (lambda s: s["wire_sets"].pop(3), r"stages\[3\] \(L3\): no wire set hangs this stage"),
    (lambda s: s["wire_sets"][0].update(colour="red"), r"wire_sets\[0\]: unknown entries"),
    (lambda s: s.update(loss={"mechanical_q": -5}), r"loss\.mechanical_q: must be > 0"),
    (lambda s: s["perturbation"]["attachment_planes"][0].update(end="middle"),
     r"perturbation\.attachment_planes\[0\]\.end"),
    (lambda s: s["perturbation"].update(inertia_factor=[1.05, 0.95]),
     r"perturbation\.inertia_factor: low 1.05 > high 0.95"),
])
def test_bad_config_names_the_field(doc, edit, match):
    d = _bad(doc, edit)
    with pytest.raises(ConfigError, match=match):
        parse_suspension(d)


def test_wire_longer_than_the_space_it_spans(doc):
    # with the c.o.m. spacing stated, a too-long wire would be slack
    ok = _bad(doc, lambda s: s["wire_sets"][1].update(vertical_span_m=0.2769))
    parse_suspension(ok)
    d = _bad(doc, lambda s: s["wire_sets"][1].update(vertical_span_m=0.2769, length_m=0.35))
    with pytest.raises(ConfigError, match=r"wire_sets\[1\]\.length_m: 0.35 m is longer than "
                                          r"the 0.3085 m space it spans"):
        parse_suspension(d)
    d = _bad(doc, lambda s: s["wire_sets"][1].update(vertical_span_m=0.2769, length_m=0.30))
    with pytest.raises(ConfigError, match=r"wire_sets\[1\]\.length_m: 0.3 m is shorter"):
        parse_suspension(d)


def test_bad_files(tmp_path):
    with pytest.raises(ConfigError, match="no such configuration file"):
        load_suspension(tmp_path / "nothing.yaml")
    p = tmp_path / "broken.yaml"
    p.write_text("suspension: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_suspension(p)
    p.write_text("suspension: 3\n")
    with pytest.raises(ConfigError, match="expected a mapping"):
        load_suspension(p)


def test_bad_input_loses_nothing(doc):
    """A rejected document is left unchanged, so it can be fixed and reloaded."""
    d = _bad(doc, lambda s: s["stages"][1].update(mass_kg=-3.0))
    before = copy.deepcopy(d)
    with pytest.raises(ConfigError):
        parse_suspension(d)
    assert d == before
    d["suspension"]["stages"][1]["mass_kg"] = 22.011
    assert parse_suspension(d).stage("L1").mass_kg == 22.011
