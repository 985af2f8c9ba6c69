"""Tests of ``quad-design report`` (quad_damping.design.report).

Fast tests drive the comparison table and the writers with small hand-made study results
(schemas of the study modules); the slow test runs the real studies in quick mode.
"""

import argparse
import base64
import copy
import json
import re

import pytest

from quad_msgs_tools.html_check import find_chromium, render_image_check

from quad_damping.design import report


# ------------------------------------------------------------------------------ fixtures
def _png(path, w=40, h=30):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(w / 10, h / 10), dpi=10)
    fig.add_subplot(111).plot([0, 1], [0, 1])
    fig.savefig(path)
    plt.close(fig)
    return path


def _fig(name, paper="Fig. 7"):
    return {"file": name, "paper_figure": paper, "caption": "test figure", "exists": True}


def _law(ts, tau, noise, lim=1e-17, meets=True):
    return {"settling_time_s": ts, "decay_time_s": tau, "phase_margin_deg": 30.0, "noise_at_10hz": noise,
            "noise_limit_at_10hz": lim, "top_ugf_hz": 4.0, "gain": 10.0, "meets_noise_limit": meets,
            "mimo_stable": True}


def _results():
    """Hand-made results in the schema of each study (numbers chosen for the checks below)."""
    modes = ([(f, "L/P", "L3.P" if i == 0 else "L3.L") for i, f in enumerate([0.3256, 0.4398, 0.9848, 1.1911, 1.5051,
                                                                              1.9781, 2.9862, 3.3892])]
             + [(f, "T/R", "L3.T") for f in [0.4671, 0.7594, 1.0485, 2.1009, 2.6286, 3.2905, 5.5511]]
             + [(12.4667, "T/R", "L2.R")]
             + [(f, "Y", "L3.Y") for f in [0.5903, 1.3357, 2.3834, 3.0133]]
             + [(f, "V", "L3.V") for f in [0.6712, 2.5072, 4.2331]] + [(8.7621, "V", "L2.V")])
    rows = sorted(({"frequency_hz": f, "family": fam, "dominant": d} for f, fam, d in modes),
                  key=lambda r: r["frequency_hz"])
    ref = report.load_paper_reference()
    by_family = {fam: {"suite_hz": sorted(r["frequency_hz"] for r in rows if r["family"] == fam),
                       "reference_hz": list(v), "max_rel_dev": 0.0}
                 for fam, v in ref["reference_modes_2005_hz"].items()}
    plant = {"modes": rows, "n_modes": 24, "lowest_mode_hz": 0.3256, "lowest_mode_dominant": "L3.P",
             "lowest_x_mode_hz": 0.4398, "highest_roll_mode_hz": 12.4667, "highest_bounce_mode_hz": 8.7621,
             "modes_below_5hz": 21, "modes_5_to_6hz": [5.5511], "two_highest_hz": [8.7621, 12.4667],
             "two_highest_dominant": ["L2.V", "L2.R"], "reference_2005": by_family, "figures": []}
    velocity = {"optimum": {"damping_kg_per_s": 990.0, "settling_time_s": 19.8, "decay_time_s": 4.9},
                "full_model_optimum": {"damping_kg_per_s": 800.0, "settling_time_s": 21.5, "decay_time_s": 5.5},
                "sweep": [], "difference": "VELOCITY-STUDY-NOTE", "figures": [_fig("fig7_velocity_sweep.png")]}
    y_laws = {"simple": _law(40.0, 9.5, 5e-18), "truncated": _law(44.0, 10.0, 6e-18),
              "interrupted": _law(36.0, 8.0, 4e-18), "resonant": _law(40.0, 9.0, 8e-18)}
    # x: the paper's ~20 s "damping time" is compared with the 1/e time
    l_laws = {k: _law(4.0 * v, v, 1e-21, 1e-20) for k, v in
              {"simple": 30.0, "truncated": float("inf"), "interrupted": 24.0, "resonant": 28.0}.items()}
    multimode = {"how": "re-designed", "design_elapsed_s": 1.0, "designs": {}, "figures": [],
                 "reports": [{"dof": "Y", "laws": y_laws, "interrupted_quicker_than_mean_pct": 12.9,
                              "difference": "numbers; why: YAW-STUDY-REASON"},
                             {"dof": "L", "laws": l_laws, "difference": "L-STUDY-NOTE"}]}

    def fam(name, R, J, tau, noise, lim, sweep=()):
        return {"family": name, "R_opt": R, "cost": J, "settling_time_s": 4 * tau, "decay_time_s": tau,
                "noise_at_10hz": noise, "noise_limit_at_10hz": lim, "meets_decay_goal": tau <= 10,
                "meets_noise_limit": noise <= lim, "sweep": list(sweep), "per_dof": {}}
    modal = {"how": "configured R", "design": {},
             "families": [fam("L", 0.01, 0.61, 5.7, 5.4e-21, 1e-20, [{"R": 0.01, "settling_cost": 0.3,
                                                                       "noise_cost": 0.3, "cost": 0.6}]),
                          fam("TRP", [1e-3, 2e-3, 3e-3], 0.1, 3.0, 2e-18, 1e-17)],
             "x_spectrum_at_10hz": {"f_hz": 10.0, "total": 6e-21, "sensor": 5.4e-21, "ground": 2e-21},
             "figures": [_fig("fig4_cost_vs_R_L.png", "Fig. 4")]}
    robust = {"parameter_variation": {"modal": {"unstable": 3, "trials": 10, "max_real_pole": 0.01},
                                      "multimode": {"unstable": 0, "trials": 10, "max_real_pole": -0.01}},
              "sensing_errors": {"modal": {"unstable": 0, "trials": 10, "max_real_pole": -0.02},
                                 "multimode": {"unstable": 4, "trials": 10, "max_real_pole": 0.2}},
              "unstable_poles": {"parameter_variation": {"modal": {"frequency_hz_min": 3.3, "frequency_hz_max": 3.5,
                                                                   "nominal_frequency_hz": 3.4,
                                                                   "nominal_real_per_s": -0.16},
                                                         "multimode": None},
                                 "sensing_errors": {"modal": None,
                                                    "multimode": {"frequency_hz_min": 5.6, "frequency_hz_max": 5.6,
                                                                  "nominal_frequency_hz": 5.55,
                                                                  "nominal_real_per_s": -0.01}}},
              "seed": 0, "nominal_stable": {"modal": True, "multimode": True}, "elapsed_s": 1.0,
              "modal_design_from": "test", "figures": []}

    def ok(r):
        return {"ok": True, "elapsed_s": 1.0, "result": r, "error": None, "traceback": None}
    return {"plant": ok(plant), "velocity": ok(velocity), "multimode": ok(multimode), "modal": ok(modal),
            "robustness": ok(robust)}


def _by_key(rows):
    return {r["key"]: r for r in rows}


#: One row per number the paper (and the 2005 reference table) reports.
EXPECTED_KEYS = (
    {"plant.lowest_x_mode", "plant.highest_roll_mode", "plant.n_modes", "plant.modes_below_5hz",
     "plant.undamped_bounce", "plant.undamped_roll"}
    | {f"plant.ref2005.{f}" for f in ("L/P", "T/R", "Y", "V")}
    | {"velocity.settling", "velocity.decay", "velocity.damping"}
    | {f"multimode.table_II.{law}" for law in report.MULTIMODE_LAWS}
    | {"multimode.interrupted_quicker", "multimode.interrupted_decay", "multimode.all_meet_noise",
       "multimode.x_floor"}
    | {"modal.R_opt_x", "modal.J_x", "modal.decay_x", "modal.noise_x"}
    | {f"robustness.{t}.{c}" for t in ("parameter_variation", "sensing_errors") for c in ("modal", "multimode")}
    | {"conclusion.x_modal_faster", "conclusion.multimode_more_robust"}
)


# ------------------------------------------------------------------------ reference file
def test_reference_file_holds_the_papers_numbers():
    ref = report.load_paper_reference()
    assert ref["table_I"]["limits_at_10hz"] == {"L": 1e-20, "T": 1e-17, "V": 1e-17, "Y": 1e-17, "P": 1e-17}
    assert ref["multimode"]["table_II_settling_time_s"] == {"simple": 43.0, "truncated": 42.0,
                                                            "interrupted": 36.0, "resonant": 41.0}
    assert ref["velocity_damping"] == {"settling_time_s": 18.0, "decay_time_s": 4.5, "damping_kg_per_s": 55.0}
    assert ref["robustness"]["parameter_variation"] == {"modal": 16, "multimode": 0}
    assert ref["modal"]["R_opt_x"] == 0.06
    assert sum(len(v) for v in ref["reference_modes_2005_hz"].values()) == 24


def test_table_I_agrees_with_the_design_configs():
    from quad_damping.control import modal
    ref = report.load_paper_reference()["table_I"]["limits_at_10hz"]
    from quad_damping.design.multimode_study import load_inputs
    cfg = modal.load_modal_config()["study"]["limits_at_10hz"]
    assert {k: float(v) for k, v in cfg.items()} == ref
    mm = load_inputs()["targets"]["noise_limits"]
    assert {k: float(mm[k]) for k in ref} == ref          # (roll: the multi-mode design's own assumption)


@pytest.mark.parametrize("mutate, match", [
    (lambda r: r.pop("robustness"), r"missing section paper_reference\.robustness"),
    (lambda r: r["plant"].pop("modes_below_5hz"), r"paper_reference\.plant lacks \['modes_below_5hz'\]"),
    (lambda r: r["multimode"]["table_II_settling_time_s"].pop("resonant"), "table_II_settling_time_s must give"),
    (lambda r: r["robustness"]["sensing_errors"].pop("modal"), "robustness.sensing_errors must give"),
])
def test_bad_reference_mapping_is_rejected_with_the_reason(mutate, match):
    ref = copy.deepcopy(report.load_paper_reference())
    mutate(ref)
    with pytest.raises(report.ReportError, match=match):
        report.load_paper_reference(ref)


def test_bad_reference_files(tmp_path):
    with pytest.raises(report.ReportError, match="not found"):
        report.load_paper_reference(tmp_path / "nope.yaml")
    p = tmp_path / "bad.yaml"
    p.write_text("paper_reference: [1, 2\n")
    with pytest.raises(report.ReportError, match="not valid YAML"):
        report.load_paper_reference(p)
    p.write_text("something_else: {}\n")
    with pytest.raises(report.ReportError, match="top-level 'paper_reference'"):
        report.load_paper_reference(p)


# ----------------------------------------------------------------------- comparison table
def test_every_paper_number_has_a_row_with_a_reason():
    rows = report.comparison_rows(_results())
    keys = [r["key"] for r in rows]
    assert len(keys) == len(set(keys))
    assert EXPECTED_KEYS <= set(keys)
    for r in rows:
        for col in ("quantity", "paper", "suite", "difference", "reason"):
            assert isinstance(r[col], str) and r[col], (r["key"], col)


def test_differences_are_computed_from_the_results():
    rows = _by_key(report.comparison_rows(_results()))
    v = rows["velocity.settling"]
    assert v["paper_value"] == 18.0 and v["suite_value"] == 19.8
    assert v["difference"] == "+1.8 s (+10 %)"
    assert "VELOCITY-STUDY-NOTE" in rows["velocity.decay"]["reason"]       # the study's own reason
    t = rows["multimode.table_II.truncated"]
    assert t["suite"] == "44 s" and t["difference"] == "+2 s (+5 %)"
    assert "YAW-STUDY-REASON" in t["reason"]
    assert rows["multimode.interrupted_quicker"]["suite_value"] == 12.9
    assert rows["multimode.all_meet_noise"]["difference"] == "same"
    x = rows["multimode.x_floor"]
    assert x["suite_value"] == 24.0 and "interrupted" in x["suite"]       # inf (truncated) skipped
    assert rows["plant.modes_below_5hz"]["difference"] == "-1 (-5 %)"
    assert "5.55 Hz" in rows["plant.modes_below_5hz"]["reason"]
    assert rows["modal.J_x"]["difference"] == "same (J < 1)"
    assert rows["modal.noise_x"]["difference"] == "0.54 x the limit"
    assert rows["modal.R_opt_x"]["difference"] == "not comparable"
    # robustness: 3/10 modal against 16/100 is within 2 binomial sd, 4/10 multi-mode is not
    pm = rows["robustness.parameter_variation.modal"]
    assert pm["suite"] == "3/10" and "consistent within sampling" in pm["reason"]
    sm = rows["robustness.sensing_errors.multimode"]
    assert sm["suite"] == "4/10" and "differs from the paper" in sm["reason"]
    assert "10 trials here" in sm["reason"]
    c = rows["conclusion.x_modal_faster"]          # modal 4 x 5.7 s = 22.8 s < interrupted 24 s
    assert c["suite_value"] is True and c["verdict"] == "agrees" and "(interrupted)" in c["suite"]
    c = rows["conclusion.multimode_more_robust"]   # 0/10 multi-mode vs 3/10 modal: gap 3 > 2 sd (2.9)
    assert c["suite"] == "yes: 0/10 multi-mode vs 3/10 modal unstable" and c["verdict"] == "agrees"
    res = _results()
    pv = res["robustness"]["result"]["parameter_variation"]
    pv["modal"]["unstable"] = 2                     # gap 2 < 2 sd (2.5)
    c = _by_key(report.comparison_rows(res))["conclusion.multimode_more_robust"]
    assert c["suite"] == "no clear difference: 0/10 multi-mode vs 2/10 modal unstable"
    assert c["verdict"] == "differs"
    pv["modal"]["unstable"], pv["multimode"]["unstable"] = 0, 6
    c = _by_key(report.comparison_rows(res))["conclusion.multimode_more_robust"]
    assert c["suite"].startswith("no, worse: 6/10") and c["verdict"] == "differs"
    assert ("Unstable poles of the trials at 5.6 Hz; the worst trial's is nearest the nominal pole at "
            "5.55 Hz, Re(s) = -0.01 1/s (1/e time 100 s).") in sm["reason"]
    assert "at 3.3-3.5 Hz; the worst trial's is nearest the nominal pole at 3.4 Hz, Re(s) = -0.16 1/s" in pm["reason"]


def test_verdicts():
    rows = _by_key(report.comparison_rows(_results()))
    expect = {
        "velocity.settling": "agrees",                 # +10.0 %: on the limit
        "velocity.decay": "agrees",                    # 4.9 vs 4.5: +8.9 %
        "velocity.damping": "differs",
        "multimode.table_II.truncated": "agrees",      # 44 vs 42
        "multimode.table_II.simple": "agrees",         # 40 vs 43: -7 %
        "multimode.table_II.resonant": "agrees",
        "multimode.interrupted_decay": "differs",      # 8 vs 9: -11 %
        "multimode.all_meet_noise": "agrees",
        "multimode.x_floor": "agrees",                 # 24 s in [18, 30]
        "plant.modes_below_5hz": "differs",            # counts must be equal
        "plant.n_modes": "agrees",
        "plant.ref2005.V": "agrees",
        "modal.R_opt_x": "not comparable",
        "modal.J_x": "agrees", "modal.decay_x": "agrees", "modal.noise_x": "agrees",
        "modal.family.TRP": "suite only",
        "robustness.parameter_variation.modal": "agrees",
        "robustness.sensing_errors.multimode": "differs",
    }
    assert {k: rows[k]["verdict"] for k in expect} == expect
    rows["x"] = dict(rows["velocity.settling"], suite_value=19.9)
    assert report._verdict(rows["x"]) == "differs"
    md = report.render_markdown(list(rows.values()))
    assert re.search(r"Verdicts \(10 % for numbers.*\): \d+ agrees, \d+ differs, 1 not comparable, "
                     r"1 suite only\.", md)


def test_a_law_that_does_not_settle_differs():
    res = _results()
    y = res["multimode"]["result"]["reports"][0]["laws"]
    y["truncated"]["settling_time_s"] = float("inf")
    y["truncated"]["mimo_stable"] = False
    res["multimode"]["result"]["reports"][0]["interrupted_quicker_than_mean_pct"] = None
    rows = _by_key(report.comparison_rows(res))
    t = rows["multimode.table_II.truncated"]
    assert (t["suite"], t["difference"], t["verdict"]) == ("does not settle", "does not settle", "differs")
    assert "the closed loop is unstable" in t["reason"]
    q = rows["multimode.interrupted_quicker"]
    assert q["verdict"] == "n/a" and q["reason"].startswith("not computable: truncated does not settle")


def test_failed_study_rows_say_so_and_keep_the_paper_numbers():
    res = _results()
    res["multimode"] = {"ok": False, "elapsed_s": 0.1, "result": None, "error": "ValueError: boom",
                        "traceback": None}
    del res["robustness"]
    rows = _by_key(report.comparison_rows(res))
    assert EXPECTED_KEYS <= set(rows)
    t = rows["multimode.table_II.interrupted"]
    assert t["paper"] == "36 s" and t["suite"] == "n/a" and "ValueError: boom" in t["reason"]
    r = rows["robustness.parameter_variation.modal"]
    assert r["paper"] == "16/100" and "not run" in r["reason"]
    assert rows["velocity.settling"]["suite"] == "19.8 s"                # the others are kept
    assert rows["multimode.interrupted_decay"]["suite"] == "n/a"
    assert t["verdict"] == "n/a" and rows["velocity.settling"]["verdict"] == "agrees"


def test_markdown_table():
    rows = report.comparison_rows(_results())
    rows[0]["reason"] = "a | b"
    md = report.render_markdown(rows, {"mode": "quick", "trials": 10, "seed": 3})
    lines = [ln for ln in md.splitlines() if ln.startswith("| ") and not ln.startswith("| quantity")]
    assert len(lines) == len(rows)
    assert "a \\| b" in md
    assert md.count("| quantity | source | paper | this suite | difference | reason |") == 6   # sections
    assert "quick mode, 10 robustness trials, seed 3" in md


# ------------------------------------------------------------------------------ writers
def _data_images(page):
    return re.findall(r'<img src="([^"]*)"', page)


def test_write_outputs_embeds_figures_and_writes_strict_json(tmp_path):
    _png(tmp_path / "fig7_velocity_sweep.png")
    _png(tmp_path / "fig4_cost_vs_R_L.png")
    res = _results()
    res["multimode"]["result"]["figures"] = [_fig("fig8_open_loop_Y.png", "Fig. 8")]   # never written
    doc = report.write_outputs(tmp_path, res, {"mode": "quick", "trials": 10})
    page = (tmp_path / "report.html").read_text()
    srcs = _data_images(page)
    assert len(srcs) == 3                       # two study figures and the suite/paper overview
    assert report.is_png(tmp_path / report.COMPARISON_FIGURE)
    assert report.COMPARISON_FIGURE in doc["files"]["figures"]
    for s in srcs:
        assert s.startswith("data:image/png;base64,")
        raw = base64.b64decode(s.split(",", 1)[1])
        p = tmp_path / "decoded.png"
        p.write_bytes(raw)
        assert report.is_png(p)
    assert "figure fig8_open_loop_Y.png was not written" in page
    text = (tmp_path / "report.json").read_text()
    back = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    assert back == doc
    assert back["studies"]["multimode"]["result"]["reports"][1]["laws"]["truncated"]["settling_time_s"] is None
    assert {r["key"] for r in back["comparison"]} >= EXPECTED_KEYS
    assert (tmp_path / "paper_comparison.md").read_text().startswith("# Paper vs this suite")


def test_failed_study_is_shown_on_the_page(tmp_path):
    res = _results()
    res["modal"] = {"ok": False, "elapsed_s": 0.0, "result": None, "error": "KeyError: 'L'",
                    "traceback": "Traceback ..."}
    doc = report.write_outputs(tmp_path, res)
    page = (tmp_path / "report.html").read_text()
    assert "This study failed: KeyError: &#x27;L&#x27;" in page
    assert doc["meta"]["studies_failed"] == ["modal"]


def test_comparison_figure_only_with_numbers_on_both_sides(tmp_path):
    rows = report.comparison_rows(_results())
    n = report.plot_comparison(rows, tmp_path / "c.png")
    drawn = [r for r in rows if r["verdict"] in ("agrees", "differs") and isinstance(r["paper_value"], (int, float))
             and not isinstance(r["paper_value"], bool) and isinstance(r["suite_value"], (int, float))
             and not isinstance(r["suite_value"], bool) and r["paper_value"] > 0 and r["suite_value"] > 0
             and not r["key"].startswith("robustness.")]
    assert n == len(drawn) > 10 and report.is_png(tmp_path / "c.png")
    none = report.comparison_rows({})                # every study missing: nothing to draw
    assert report.plot_comparison(none, tmp_path / "d.png") == 0 and not (tmp_path / "d.png").exists()


def test_is_png(tmp_path):
    good = _png(tmp_path / "a.png")
    assert report.is_png(good)
    (tmp_path / "trunc.png").write_bytes(good.read_bytes()[:60])
    assert not report.is_png(tmp_path / "trunc.png")
    (tmp_path / "text.png").write_text("not a png")
    assert not report.is_png(tmp_path / "text.png")
    assert not report.is_png(tmp_path / "missing.png")


def test_update_docs_copies_key_figures_and_table(tmp_path):
    out, docs = tmp_path / "out", tmp_path / "docs"
    out.mkdir()
    docs.mkdir()
    with pytest.raises(report.ReportError, match="write the report first"):
        report.update_docs(out, docs)
    _png(out / "fig7_velocity_sweep.png")
    _png(out / "fig3_modal_loop_bode.png")                     # stale: not in this report's list
    (out / "fig5_x_spectrum.png").write_text("broken")          # not a PNG: not copied
    (out / "paper_comparison.md").write_text("# Paper vs this suite\n")
    (out / "report.json").write_text("{not json")
    with pytest.raises(report.ReportError, match="is not a report written by"):
        report.update_docs(out, docs)
    (out / "report.json").write_text(json.dumps(
        {"files": {"figures": ["fig7_velocity_sweep.png", "fig5_x_spectrum.png"]}}))
    written = report.update_docs(out, docs)
    assert sorted(p.name for p in written) == ["fig7_velocity_sweep.png", "paper_comparison.md"]
    assert report.is_png(docs / "figures" / "fig7_velocity_sweep.png")
    assert (docs / "paper_comparison.md").read_text() == "# Paper vs this suite\n"
    with pytest.raises(report.ReportError, match="docs directory .* not found"):
        report.update_docs(out, tmp_path / "nodocs")


# ---------------------------------------------------------------------------------- CLI
def _args(**kw):
    base = dict(dir=None, trials=None, seed=0, quick=True, update_docs=False, docs_dir=None, quiet=True)
    base.update(kw)
    return argparse.Namespace(**base)


def test_cli_rejects_bad_input_before_running(tmp_path, capsys):
    assert report.run_report(_args(dir=str(tmp_path / "r"), trials=0)) == 2
    assert "--trials must be >= 1" in capsys.readouterr().err
    f = tmp_path / "file"
    f.write_text("keep me")
    assert report.run_report(_args(dir=str(f))) == 2
    assert "exists and is not a directory" in capsys.readouterr().err
    assert f.read_text() == "keep me"
    with pytest.raises(report.ReportError, match="unknown studies"):
        report.run_studies(tmp_path, studies=("plant", "bogus"))


def test_cli_writes_everything_and_exits_1_when_a_study_fails(tmp_path, monkeypatch, capsys):
    fixture = _results()

    def fake(name):
        def run(ctx):
            if name == "modal":
                raise RuntimeError("boom")
            res = copy.deepcopy(fixture[name]["result"])
            for f in res.get("figures", []):
                _png(ctx["outdir"] / f["file"])
            return res
        return run
    for name in report.STUDIES:
        monkeypatch.setitem(report._RUNNERS, name, fake(name))
    out, docs = tmp_path / "r", tmp_path / "docs"
    docs.mkdir()
    rc = report.run_report(_args(dir=str(out), trials=3, update_docs=True, docs_dir=str(docs)))
    err = capsys.readouterr().err
    assert rc == 1 and "studies failed: modal" in err and "RuntimeError: boom" in err
    doc = json.loads((out / "report.json").read_text())
    assert doc["meta"]["studies_failed"] == ["modal"] and doc["meta"]["trials"] == 3
    assert doc["studies"]["modal"]["error"] == "RuntimeError: boom"
    rows = _by_key(doc["comparison"])
    assert "the modal study failed (RuntimeError: boom)" in rows["modal.J_x"]["reason"]
    assert rows["velocity.settling"]["suite_value"] == 19.8
    # the docs get this run's key figures only (no modal figure: that study failed)
    assert sorted(p.name for p in (docs / "figures").iterdir()) == ["comparison_ratio.png",
                                                                    "fig7_velocity_sweep.png"]
    assert (docs / "paper_comparison.md").read_text() == (out / "paper_comparison.md").read_text()


def test_subcommand_is_registered_in_quad_design():
    from quad_damping.design import cli as design_cli
    parser = design_cli.build_parser()
    args = parser.parse_args(["report", "out", "--quick", "--trials", "3", "--seed", "7"])
    assert args.func is report.run_report
    assert (args.dir, args.quick, args.trials, args.seed) == ("out", True, 3, 7)


# ---------------------------------------------------------------------- the real studies
@pytest.mark.slow
def test_quick_report_end_to_end(tmp_path):
    from quad_damping.design import cli as design_cli
    out = tmp_path / "rep"
    rc = design_cli.main(["report", str(out), "--quick", "--trials", "4", "--quiet"])
    doc = json.loads((out / "report.json").read_text())
    assert rc == 0, doc["meta"]["studies_failed"]
    assert all(s["ok"] for s in doc["studies"].values())
    # figures like the paper's Figs. 3-9, each a valid PNG
    figs = doc["files"]["figures"]
    for n in (3, 4, 5, 6, 7, 8, 9):
        assert any(f.startswith(f"fig{n}_") for f in figs), n
    for f in figs:
        assert report.is_png(out / f), f
    assert set(report.KEY_FIGURES) <= set(figs)
    # the table: every number the paper reports, with both values where the study gives one
    rows = _by_key(doc["comparison"])
    assert EXPECTED_KEYS <= set(rows)
    for k in EXPECTED_KEYS:         # every study ran: a value, or why it cannot be computed
        assert not rows[k]["reason"].startswith("not available"), k
        assert rows[k]["suite"] != "n/a" or rows[k]["reason"].startswith("not computable"), k
    assert rows["plant.n_modes"]["suite_value"] == 24
    assert abs(rows["plant.lowest_x_mode"]["suite_value"] - 0.4398) < 1e-3
    assert rows["robustness.parameter_variation.modal"]["suite"].endswith("/4")
    md = (out / "paper_comparison.md").read_text()
    assert md.count("\n| ") >= len(EXPECTED_KEYS)
    # the page: no missing images, every image a data URI of a valid PNG
    page = (out / "report.html").read_text()
    srcs = _data_images(page)
    assert len(srcs) == len(figs)
    assert "was not written" not in page
    for i, s in enumerate(srcs):
        assert s.startswith("data:image/png;base64,")
        p = tmp_path / f"img{i}.png"
        p.write_bytes(base64.b64decode(s.split(",", 1)[1]))
        assert report.is_png(p)
    # and it renders in headless Chromium with every image decoded
    if find_chromium() is None:
        pytest.skip("headless render check needs Debian's chromium (apt-get install chromium)")
    check, _log = render_image_check(page, tmp_path)
    assert check["errors"] == []
    assert len(check["widths"]) == len(srcs) and all(w > 0 for w in check["widths"])


def test_the_generic_lowpass_variant_gets_its_own_row():
    res = _results()
    y = res["multimode"]["result"]["reports"][0]
    y["interrupted_generic_lowpass"] = dict(_law(33.0, 8.5, 5e-18), quicker_than_mean_of_others_pct=-0.4)
    rows = _by_key(report.comparison_rows(res))
    v = rows["multimode.interrupted_quicker_generic_lp"]
    assert v["suite_value"] == -0.4 and v["paper_value"] == 15.0
    assert "33 s" in v["reason"]
    # without the variant there is no such row
    assert "multimode.interrupted_quicker_generic_lp" not in _by_key(report.comparison_rows(_results()))
