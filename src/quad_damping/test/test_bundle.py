"""Design bundles (issue 15): made for the suspension they run on, refused on any other.

Fast tests: the bundle check (fingerprint, rate), the law stack on a bundle, the damping
node's configure-time refusal, bring-up's plan and result, every shipped bundle's laws
stable on the full closed loop of its suspension. Slow tests (``-m slow``): the bundle
designed afresh for the quad reproduces the shipped config/ designs, and for each
example it reproduces the shipped example bundle.
"""

import json
import shutil

import numpy as np
import pytest
import yaml

from quad_msgs_tools.paths import config_dir
from quad_msgs_tools.ros_testing import RosHarness, unique_domain_id
from quad_plant_sim import suspension as qsus

from quad_damping.control import ControllerError, load_design
from quad_damping.control.bundle import (BUNDLE_FILE, DESIGN_FILES, BundleError, bundle_dir,
                                         check_bundle, load_bundle)
from quad_damping.control.stack import NodeLawStack, bundle_check
from quad_damping.design import bundle as B
from quad_damping.nodes import bringup_plan
from quad_damping.nodes.bringup_plan import build_plan, parse_args

FS = 256.0
EXAMPLES = ("small_triple", "double_example")
CONFIG = config_dir().resolve()


def _copy_with_mass(tmp_path, name, stage, factor):
    """A copy of a suspension (beside a copy of its layout) with one stage's mass scaled."""
    sus = qsus.load(name)
    doc = yaml.safe_load(sus.path.read_text())
    doc["suspension"]["stages"][stage]["mass_kg"] *= factor
    doc["suspension"]["osems"] = str(sus.osem_path)
    doc["suspension"]["control"].pop("designs", None)
    p = tmp_path / "copy.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def test_the_shipped_bundles_are_their_suspensions():
    assert bundle_dir("quad_aligo.yaml") == CONFIG
    for name in ("quad_aligo.yaml",) + EXAMPLES:
        d = bundle_dir(name)
        assert check_bundle(d, name, FS) is None
        doc = load_bundle(d)
        assert doc["fingerprint"] == qsus.load(name).fingerprint(doc["sample_rate_hz"])
        assert set(doc["files"]) == set(DESIGN_FILES)
        assert all((d / f).is_file() for f in DESIGN_FILES.values())
        assert doc["suite_version"] and doc["generated_utc"] and doc["design_inputs"]


def test_another_plants_bundle_is_refused_with_one_line_naming_both(tmp_path):
    why = check_bundle(CONFIG, "small_triple", FS)
    assert "\n" not in why and "refusing to run another plant's designs" in why
    assert "'aLIGO quad (2005 design model)'" in why and "'small triple example (3 kg stages)'" in why
    # a copy of the triple with one mass 1 % off is another plant
    p = _copy_with_mass(tmp_path, "small_triple", 2, 1.01)
    why = check_bundle(bundle_dir("small_triple"), p, FS)
    assert "refusing" in why and str(p) in why


def test_the_rate_a_bundle_was_designed_at_is_the_lowest_it_runs_at():
    assert check_bundle(CONFIG, "quad_aligo.yaml", 512.0) is None     # less loop delay
    why = check_bundle(CONFIG, "quad_aligo.yaml", 128.0)
    assert "designed at 256 Hz" in why and "128 Hz" in why


def test_a_directory_without_bundle_file_and_a_suspension_without_bundle(tmp_path):
    assert "is not a design bundle" in check_bundle(tmp_path, "quad_aligo.yaml", FS)
    with pytest.raises(BundleError, match="names no design bundle.*quad-design bundle"):
        bundle_dir("triple_example.yaml")
    (tmp_path / BUNDLE_FILE).write_text("bundle: {suspension: {name: x}}\n")
    assert "missing ['fingerprint', 'sample_rate_hz']" in check_bundle(tmp_path, "quad_aligo.yaml", FS)


def test_the_damping_nodes_check_of_its_parameters():
    assert bundle_check(FS, {"suspension": "quad_aligo.yaml", "designs": ""}) is None
    assert bundle_check(FS, {"suspension": "small_triple", "designs": ""}) is None
    assert "refusing" in bundle_check(FS, {"suspension": "small_triple", "designs": str(CONFIG)})
    assert "names no design bundle" in bundle_check(FS, {"suspension": "triple_example.yaml"})


def test_the_law_stack_runs_the_bundles_designs_with_the_suspensions_matrices():
    sus = qsus.load("small_triple")
    stack = NodeLawStack(FS, suspension="small_triple")
    assert stack.bundle == bundle_dir("small_triple")
    mm = load_design(stack.bundle / DESIGN_FILES["multimode"])["designs"]
    S, A = sus.matrices()
    law = stack.build("interrupted")
    assert np.array_equal(law.bank.sensing, S) and np.array_equal(law.bank.actuation, A)
    np.testing.assert_array_equal(law.design_gains, [mm["interrupted"][d]["gain"] for d in "LTVRPY"])
    hyb = stack.build("hybrid")      # its multi-mode half is the bundle's interrupted law
    np.testing.assert_array_equal(hyb.multimode.design_gains, law.design_gains)
    assert hyb.modal.design.decomp.n == sus.model.n == 18
    modal_law = stack.build("modal")
    assert sum(f.modes.size for f in modal_law.design.families.values()) == 16
    # the shipped quad with its shipped bundle: nothing passed beyond the defaults
    quad = NodeLawStack(FS, suspension="quad_aligo.yaml", designs=str(CONFIG))
    assert quad._matrices is None and quad.multimode_design is None
    with pytest.raises(ControllerError, match="names no design bundle"):
        NodeLawStack(FS, suspension="triple_example.yaml")


def test_the_damping_node_refuses_another_plants_bundle_at_configure():
    from rclpy.lifecycle import TransitionCallbackReturn
    from rclpy.parameter import Parameter
    from quad_damping.nodes.damping_node import DampingNode
    with RosHarness(unique_domain_id(61)) as h:
        node = h.add(DampingNode(context=h.context, namespace="/refuse", parameter_overrides=[
            Parameter("autostart", value=False), Parameter("suspension", value="small_triple"),
            Parameter("designs", value=str(CONFIG))]))
        assert node.trigger_configure() == TransitionCallbackReturn.FAILURE
        assert node.lifecycle_state == "unconfigured" and node.switcher is None
        assert "refusing to run another plant's designs" in node.failure
        assert "'small triple example (3 kg stages)'" in node.failure
        ok = h.add(DampingNode(context=h.context, namespace="/accept", parameter_overrides=[
            Parameter("autostart", value=False), Parameter("suspension", value="small_triple"),
            Parameter("control_law", value="modal")]))
        assert ok.trigger_configure() == TransitionCallbackReturn.SUCCESS, ok.failure


def test_bringup_passes_the_suspension_and_refuses_a_mismatch_before_anything_starts(tmp_path):
    plan, info = build_plan(parse_args(["--suspension", "small_triple"]), tmp_path)
    sus = qsus.load("small_triple")
    sim, damping = (" ".join(p.ros_args) for p in plan[:2])
    assert f"suspension:='{sus.path}'" in sim and f"suspension:='{sus.path}'" in damping
    assert f"designs:='{bundle_dir('small_triple')}'" in damping
    assert info["suspension"]["fingerprint"] == sus.fingerprint(FS)
    with pytest.raises(BundleError, match="refusing to run another plant's designs"):
        build_plan(parse_args(["--suspension", "small_triple", "--designs", str(CONFIG)]), tmp_path)
    # the scenario: a params file pointing the simulator at another suspension
    params = yaml.safe_load((CONFIG / "suite_params.yaml").read_text())
    params["/**/sim"]["ros__parameters"]["suspension_config"] = "triple_example.yaml"
    pf = tmp_path / "params.yaml"
    pf.write_text(yaml.safe_dump(params))
    with pytest.raises(BundleError, match="names no design bundle"):
        build_plan(parse_args(["--params", str(pf)]), tmp_path)


def test_bringup_main_exits_2_with_one_line(tmp_path, capsys):
    from quad_damping.nodes import bringup
    code = bringup.main(["--suspension", "small_triple", "--designs", str(CONFIG), "--out",
                         str(tmp_path), "--quiet", "--kick", "none", "--switch-at", "none",
                         "--duration", "5"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("[bringup] design bundle")


def _summary(tmp_path, argv, states, n_trips):
    import types
    a = parse_args(["--quiet", "--switch-at", "none", "--kick", "none", *argv])
    _, info = build_plan(a, tmp_path)
    with open(info["sim_summary"], "w") as f:
        json.dump({"type": "run_complete", "samples": 2560, "missed_cycles": 0}, f)
    with open(info["supervisor_summary"], "w") as f:
        json.dump({"n_trips": n_trips}, f)
    mon = types.SimpleNamespace(run_complete=None, states=[(0.0, s) for s in states],
                                metrics=None, diag={}, events=[], switch_results=[],
                                recording=None)
    return bringup_plan.summarize(a, info, mon, "complete", 1.0, {"sim": 0, "damping": 0}, {})


def test_a_trip_fails_the_run_unless_the_scenario_expects_one(tmp_path, capsys):
    calm = ["SAFE", "DAMPING", "DAMPED"]
    tripped = ["SAFE", "DAMPING", "TRIPPED", "DAMPING"]
    assert _summary(tmp_path, [], calm, 0)["ok"]
    s = _summary(tmp_path, [], tripped, 1)
    assert not s["ok"] and s["tripped"] and not s["trip_ok"]
    bringup_plan.print_summary(s, tmp_path)
    assert "the watchdog tripped (not expected: --expect-trip)" in capsys.readouterr().out
    assert _summary(tmp_path, ["--expect-trip"], tripped, 1)["ok"]
    assert not _summary(tmp_path, ["--expect-trip"], calm, 0)["ok"]


@pytest.mark.parametrize("name", ("quad_aligo.yaml",) + EXAMPLES)
def test_every_law_of_the_shipped_bundles_is_stable_on_the_full_loop(name):
    rep = B.evaluate_bundle(name, bundle_dir(name))
    assert rep["suspension"] == qsus.load(name).name and rep["sample_rate_hz"] == FS
    assert rep["modes"] == qsus.load(name).model.n
    assert set(rep["laws"]) == set(B.JSON_LAWS)
    for law, r in rep["laws"].items():
        # continuous loop: Re s < 1e-7 /s (the undamped modes of Q = 1e5 .. 1e6 sit at
        # -3e-6 /s or below); sampled loop at 256 Hz: |z| < 1
        assert r["stable"], (law, r["max_real_pole_per_s"], r["max_abs_z"])
        assert set(r["dofs"]) == set("LTVRPY")
        for d, e in r["dofs"].items():
            assert set(e) == {"settling_time_s", "decay_time_s", "noise_at_10hz",
                              "noise_limit_at_10hz"}
            assert np.isfinite(e["settling_time_s"]) and e["noise_at_10hz"] > 0, (law, d)
    assert set(rep["laws"]["modal"]["families"]) == {"L", "V", "Y", "TRP"}
    assert set(rep["laws"]["hybrid"]["families"]) == {"L"}


def test_bundle_cli_schema(tmp_path, capsys, monkeypatch):
    """``--json`` prints the issue's schema (design mocked: the shipped triple bundle is
    copied in, so this test does not spend the design's CPU time)."""
    from quad_damping.design import cli

    def fake_design(suspension, out, fs=256.0, workers=None, progress=None):
        shutil.copytree(bundle_dir("small_triple"), out, dirs_exist_ok=True)
        return {"directory": str(out), "timing_s": {"total": 0.0}}

    monkeypatch.setattr(B, "design_bundle", fake_design)
    assert cli.main(["bundle", "--suspension", "small_triple", "--out", str(tmp_path / "b"),
                     "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"suspension", "fingerprint", "sample_rate_hz", "modes", "laws"}
    assert doc["modes"] == 18 and doc["fingerprint"] == qsus.load("small_triple").fingerprint(FS)
    assert all(r["stable"] for r in doc["laws"].values())


def _same_designs(a, b):
    da, db = load_design(a)["designs"], load_design(b)["designs"]
    assert sorted(da) == sorted(db)
    for law in db:
        for d in db[law]:
            assert da[law][d]["gain"] == db[law][d]["gain"], (law, d)
            assert da[law][d]["modules"] == db[law][d]["modules"], (law, d)


def _same_modal_and_gains(a, b):
    ma = yaml.safe_load((a / DESIGN_FILES["modal"]).read_text())["modal"]
    mb = yaml.safe_load((b / DESIGN_FILES["modal"]).read_text())["modal"]
    # R to the 3 digits both files hold; the rest of the design inputs exactly
    assert {f: v["R"] for f, v in ma["families"].items()} == \
        {f: v["R"] for f, v in mb["families"].items()}
    assert ma["n_undamped"] == mb["n_undamped"] and ma["filter"] == mb["filter"]
    ga = yaml.safe_load((a / DESIGN_FILES["gain_states"]).read_text())
    gb = yaml.safe_load((b / DESIGN_FILES["gain_states"]).read_text())
    assert ga["gain_states"] == gb["gain_states"]
    assert ga["output_limit_n"] == gb["output_limit_n"] and ga["ramp_time_s"] == gb["ramp_time_s"]


@pytest.mark.slow
def test_the_quads_bundle_reproduces_the_shipped_config_designs(tmp_path):
    out = tmp_path / "quad"
    B.design_bundle("quad_aligo.yaml", out)
    _same_designs(out / DESIGN_FILES["multimode"], CONFIG / DESIGN_FILES["multimode"])
    _same_modal_and_gains(out, CONFIG)
    assert load_bundle(out)["fingerprint"] == load_bundle(CONFIG)["fingerprint"]


@pytest.mark.slow
@pytest.mark.parametrize("name", EXAMPLES)
def test_an_example_bundle_is_designed_afresh_and_reproduces_the_shipped_one(tmp_path, name):
    out = tmp_path / name
    B.design_bundle(name, out)
    assert check_bundle(out, name, FS) is None
    rep = B.evaluate_bundle(name, out)
    assert all(r["stable"] for r in rep["laws"].values()), \
        {k: (r["max_real_pole_per_s"], r["max_abs_z"]) for k, r in rep["laws"].items()}
    shipped = bundle_dir(name)
    _same_designs(out / DESIGN_FILES["multimode"], shipped / DESIGN_FILES["multimode"])
    _same_modal_and_gains(out, shipped)


@pytest.mark.parametrize("name", EXAMPLES)
@pytest.mark.parametrize("law", ["simple", "modal"])
def test_offline_closed_loop_of_an_example_damps_a_kick(name, law):
    """``closedloop.simulate(..., suspension=NAME)``: the example's plant and layout with
    its bundle's law, no disturbances; the full-loop settling times of the bundle are
    below 35 s for these laws, so 40 s after the kick the bottom stage's L motion is
    below 2 % of its peak (the settling criterion itself, with margin)."""
    from quad_damping.design import closedloop
    sus = qsus.load(name)
    r = closedloop.simulate(law, 45.0, FS, kick={"dof": "L", "size": 1e-3, "t_s": 1.0},
                            ground=False, sensor_noise=False, suspension=name)
    x = np.abs(r.channel(f"{sus.bottom}.L"))
    assert r.truth_names[0] == f"{sus.top}.L"
    assert np.max(x[r.t >= 41.0]) < 0.02 * np.max(x)
    assert np.all(np.isfinite(r.drive)) and np.max(np.abs(r.drive)) < 0.1   # the node's coil limit
