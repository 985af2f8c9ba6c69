"""``quad-design report DIR``: re-run every design study and write the paper-reproduction report.

The report re-runs, through their public functions, the design studies of the suite:

* ``plant`` -- the mode list of the nominal quad (:func:`quad_plant_sim.model.build_quad_model`);
* ``velocity`` -- the Fig. 7 velocity-damping sweep (:func:`quad_damping.design.multimode_study.velocity_sweep`);
* ``multimode`` -- the multi-mode law designs for every DOF and their Table II style
  evaluation (:func:`~quad_damping.design.multimode_study.design_all`,
  :func:`~quad_damping.design.multimode_study.multimode_report`), Figs. 8-9;
* ``modal`` -- the modal design and the Eq. (12) sweep of ``R`` per estimator family
  (:mod:`quad_damping.design.modal_study`), Figs. 3-5;
* ``robustness`` -- the two Monte Carlo tests of both methods (:func:`quad_damping.design.robustness.run_study`),
  Fig. 6.

and writes into ``DIR``: ``report.html`` (one self-contained page, figures embedded as
base64 PNG), ``report.json`` (every number), the figures as ``*.png`` and
``paper_comparison.md`` (the "paper vs this suite" table). ``--update-docs`` copies the
key figures to ``docs/figures/`` and the table to ``docs/paper_comparison.md``.

The paper's numbers and the Table I limits are read from ``config/paper_reference.yaml``.
A study that fails does not stop the others: its error is recorded in the JSON, shown
on the page, its rows in the table say "not available" with the error, and the command
exits with status 1 after writing everything it could.
"""

from __future__ import annotations

import base64
import datetime
import html
import json
import math
import shutil
import subprocess
import sys
import time
import traceback
from pathlib import Path

import numpy as np
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.paths import config_path

__all__ = [
    "ReportError", "REFERENCE_FILE", "STUDIES", "KEY_FIGURES", "load_paper_reference",
    "run_studies", "comparison_rows", "render_markdown", "render_html", "write_report",
    "write_outputs",
    "update_docs", "is_png", "plot_comparison", "add_subcommands", "run_report", "main",
]

REFERENCE_FILE = "paper_reference.yaml"
#: Studies in the order they run.
STUDIES = ("plant", "velocity", "multimode", "modal", "robustness")
#: Figures copied to ``docs/figures/`` by ``--update-docs`` (those the README shows).
KEY_FIGURES = (
    "fig3_modal_loop_bode.png", "fig4_cost_vs_R_L.png", "fig5_x_spectrum.png",
    "fig6_poles_parameter_variation_modal.png", "fig6_poles_parameter_variation_multimode.png",
    "fig7_velocity_sweep.png", "fig8_open_loop_Y.png", "fig9_noise_Y.png", "comparison_ratio.png",
)
MULTIMODE_LAWS = ("simple", "truncated", "interrupted", "resonant")
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Points of the quick mode's Eq. (12) sweep of the x family (over the configured R grid).
_QUICK_SWEEP_POINTS = 8
#: Rate [Hz] the multi-mode law is instantiated at for the robustness test; only its
#: continuous form is used (as in robustness.run_study).
_LAW_FS_HZ = 256.0


class ReportError(ValueError):
    """Invalid report request or reference file (with the reason)."""


# --------------------------------------------------------------------------------------
# Reference numbers
# --------------------------------------------------------------------------------------
_REQUIRED = {
    "table_I": ("limits_at_10hz", "band_hz"),
    "plant": ("lowest_x_mode_hz", "highest_roll_mode_hz", "n_modes", "modes_below_5hz",
              "damped_band_hz", "undamped_bounce_hz", "undamped_roll_hz", "decay_time_goal_s"),
    "velocity_damping": ("settling_time_s", "decay_time_s", "damping_kg_per_s"),
    "multimode": ("table_II_settling_time_s", "interrupted_quicker_pct",
                  "interrupted_decay_time_s", "all_meet_noise_limit", "x_floor_s"),
    "modal": ("R_opt_x", "J_at_optimum_below", "x_noise_limit_met"),
    "robustness": ("trials", "parameter_variation", "sensing_errors"),
    "conclusions": ("x_modal_faster", "multimode_more_robust"),
    "reference_modes_2005_hz": ("L/P", "T/R", "Y", "V"),
}


def load_paper_reference(path=None):
    """Load and check the paper's numbers (``config/paper_reference.yaml``).

    Parameters
    ----------
    path : str or Path or dict, optional
        A file, or an already-loaded ``paper_reference`` mapping.

    Returns
    -------
    dict
        The ``paper_reference`` mapping (sections ``table_I``, ``plant``,
        ``velocity_damping``, ``multimode``, ``modal``, ``robustness``,
        ``reference_modes_2005_hz``).

    Raises
    ------
    ReportError
        If the file is missing or unreadable, or a section or key is missing.
    """
    if isinstance(path, dict):
        ref = path
        where = "reference mapping"
    else:
        p = config_path(path or REFERENCE_FILE)
        where = str(p)
        if not Path(p).is_file():
            raise ReportError(f"reference file {p} not found")
        try:
            with open(p) as fh:
                doc = yaml.safe_load(fh)
        except yaml.YAMLError as exc:
            raise ReportError(f"{p}: not valid YAML ({exc})") from exc
        if not isinstance(doc, dict) or not isinstance(doc.get("paper_reference"), dict):
            raise ReportError(f"{p}: needs a top-level 'paper_reference' mapping")
        ref = doc["paper_reference"]
    for sec, keys in _REQUIRED.items():
        if not isinstance(ref.get(sec), dict):
            raise ReportError(f"{where}: missing section paper_reference.{sec}")
        missing = [k for k in keys if k not in ref[sec]]
        if missing:
            raise ReportError(f"{where}: paper_reference.{sec} lacks {missing}")
    laws = ref["multimode"]["table_II_settling_time_s"]
    if not isinstance(laws, dict) or set(laws) != set(MULTIMODE_LAWS):
        raise ReportError(f"{where}: multimode.table_II_settling_time_s must give {list(MULTIMODE_LAWS)}")
    for test in ("parameter_variation", "sensing_errors"):
        t = ref["robustness"][test]
        if not isinstance(t, dict) or set(t) != {"modal", "multimode"}:
            raise ReportError(f"{where}: robustness.{test} must give 'modal' and 'multimode' counts")
    return ref


# --------------------------------------------------------------------------------------
# JSON helpers
# --------------------------------------------------------------------------------------
def _jsonable(x):
    """Plain JSON types; non-finite floats become None (strict JSON has no inf/nan)."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, complex):
        return [x.real, x.imag]
    if x is None or isinstance(x, str):
        return x
    return str(x)


def _finite(v):
    return v is not None and isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(float(v))


# --------------------------------------------------------------------------------------
# The studies (thin wrappers that call the study modules and draw their figures)
# --------------------------------------------------------------------------------------
def _fig(outdir, name, paper_fig, caption):
    return {"file": name, "paper_figure": paper_fig, "caption": caption,
            "exists": (Path(outdir) / name).is_file()}


def _study_plant(ctx):
    model = ctx["model"]
    ref = ctx["reference"]
    modes = model.modes()
    rows = [{"frequency_hz": float(m.frequency_hz), "family": m.family, "dominant": m.dominant}
            for m in modes]
    f = np.array([r["frequency_hz"] for r in rows])
    band = float(ref["plant"]["damped_band_hz"])
    x_modes = [r for r in rows if r["dominant"].endswith(".L")]
    roll = [r for r in rows if r["dominant"].endswith(".R")]
    bounce = [r for r in rows if r["dominant"].endswith(".V")]
    by_family = {}
    for fam, refs in ref["reference_modes_2005_hz"].items():
        ours = sorted(r["frequency_hz"] for r in rows if r["family"] == fam)
        refs = [float(v) for v in refs]
        if len(ours) != len(refs):
            by_family[fam] = {"suite_hz": ours, "reference_hz": refs, "max_rel_dev": None,
                              "note": f"{len(ours)} modes in the suite vs {len(refs)} in the reference"}
            continue
        dev = [(a - b) / b for a, b in zip(ours, refs)]
        by_family[fam] = {"suite_hz": ours, "reference_hz": refs,
                          "max_rel_dev": float(max(dev, key=abs))}
    return {
        "modes": rows,
        "n_modes": len(rows),
        "lowest_mode_hz": float(f.min()),
        "lowest_mode_dominant": rows[int(np.argmin(f))]["dominant"],
        "lowest_x_mode_hz": min(r["frequency_hz"] for r in x_modes) if x_modes else None,
        "highest_roll_mode_hz": max(r["frequency_hz"] for r in roll) if roll else None,
        "highest_bounce_mode_hz": max(r["frequency_hz"] for r in bounce) if bounce else None,
        "modes_below_5hz": int(np.sum(f < band)),
        "modes_5_to_6hz": [float(v) for v in f[(f >= band) & (f < band + 1.0)]],
        "two_highest_hz": [float(v) for v in np.sort(f)[-2:]],
        "two_highest_dominant": [r["dominant"] for r in sorted(rows, key=lambda r: r["frequency_hz"])[-2:]],
        "reference_2005": by_family,
        "figures": [],
    }


def _study_velocity(ctx):
    from quad_damping.design import multimode_study as mm
    res = mm.velocity_sweep(ctx["model"])
    out = ctx["outdir"]
    mm.plot_velocity_sweep(res, str(Path(out) / "fig7_velocity_sweep.png"))
    res = dict(res)
    res["figures"] = [_fig(out, "fig7_velocity_sweep.png", "Fig. 7",
                           "Settling time to 2 % of each x mode and of the test-mass impulse "
                           "response against the velocity damping coefficient at M0 (4-mass "
                           "longitudinal chain); dot: the optimum.")]
    return res


def _study_multimode(ctx):
    from quad_damping.design import multimode_study as mm
    from quad_damping.control import load_design
    model = ctx["model"]
    saved = load_design()
    inputs = saved["design_inputs"]
    have = saved.get("designs") or {}
    complete = all(isinstance(have.get(law), dict) and all(d in have[law] for d in DOFS)
                   for law in MULTIMODE_LAWS)
    t0 = time.perf_counter()
    if ctx["quick"] and complete:
        # Quick: the designs saved by `quad-design multimode --dof all --write` (the same
        # study's output), evaluated afresh; a full report re-designs them.
        designs = {law: have[law] for law in MULTIMODE_LAWS}
        if mm.GENERIC_LP_VARIANT in have:
            designs[mm.GENERIC_LP_VARIANT] = have[mm.GENERIC_LP_VARIANT]
        how = "saved designs of config/multimode_design.yaml, not re-designed in quick mode"
    else:
        designs = mm.design_all(model, dofs=DOFS, laws=MULTIMODE_LAWS, inputs=inputs, velocity=False)
        how = "re-designed for every DOF and law"
    t_design = time.perf_counter() - t0
    doc = {"design_inputs": inputs, "designs": designs}
    ctx["multimode_doc"] = doc          # the robustness study tests these same designs
    ctx["multimode_how"] = how
    reports = mm.multimode_report(list(DOFS), doc, model=model, inputs=inputs, mimo=True)
    out = ctx["outdir"]
    figs = []
    for dof in ("Y", "L"):
        n8, n9 = f"fig8_open_loop_{dof}.png", f"fig9_noise_{dof}.png"
        mm.plot_open_loops(model, dof, str(Path(out) / n8), designs=doc)
        mm.plot_noise(model, dof, str(Path(out) / n9), designs=doc, inputs=inputs)
        what = "yaw (the paper's example)" if dof == "Y" else "x"
        figs.append(_fig(out, n8, "Fig. 8", f"Open loop (law x low-pass x plant) of the four "
                         f"multi-mode laws, {what}."))
        figs.append(_fig(out, n9, "Fig. 9", f"Transmissibility from the sensor input to the "
                         f"test mass, {what}, with the upper limit set by Table I."))
    return {"how": how, "reports": reports, "designs": designs, "design_elapsed_s": t_design,
            "figures": figs}


def _study_modal(ctx):
    from quad_damping.control import modal
    from quad_damping.design import modal_study as ms
    out = ctx["outdir"]
    sctx = ms.StudyContext(model=ctx["model"])
    design = modal.design_modal(sctx.model, sctx.cfg)
    if ctx["quick"]:
        # Quick: the configured R of every family (not re-optimised); the Eq. (12) sweep
        # on a coarse grid for the x family only.
        lo, hi, _n = sctx.cfg["study"]["R_grid"]
        grid = np.logspace(float(lo), float(hi), _QUICK_SWEEP_POINTS)
        results = {}
        for fam in design.families:
            ev = ms.evaluate(design, sctx, fam)
            sweep = ms.sweep_family(design, sctx, fam, grid) if fam == "L" else []
            R = [float(r) for r in design.families[fam].R]
            results[fam] = {"R_opt": R[0] if len(R) == 1 else R, "cost": ev["cost"],
                            "sweep": sweep, "evaluation": ev}
        how = "configured R (quick mode: not re-optimised)"
    else:
        design, results = ms.design_families(sctx, None, design)
        how = "R re-optimised per family (Eq. 13)"
    fams = [ms.family_report(f, results[f], sctx) for f in results]
    figs = []
    ms.plot_loop_bode(str(Path(out) / "fig3_modal_loop_bode.png"), shape=sctx.cfg["filter"])
    figs.append(_fig(out, "fig3_modal_loop_bode.png", "Fig. 3",
                     "Loop gain of a 1 Hz modal oscillator with its Eq. (7) damping filter."))
    for rep in fams:
        if rep["sweep"]:
            name = f"fig4_cost_vs_R_{rep['family']}.png"
            ms.plot_sweep(str(Path(out) / name), rep)
            figs.append(_fig(out, name, "Fig. 4", f"Eq. (12) cost terms against R, family "
                             f"{rep['family']}."))
    spec = ms.spectrum_at_test_mass(design, sctx, "L")
    ms.plot_spectrum(str(Path(out) / "fig5_x_spectrum.png"), spec, "L")
    figs.append(_fig(out, "fig5_x_spectrum.png", "Fig. 5",
                     "Test-mass x ASD with the modal design: sensor-noise and ground-motion "
                     "contributions, their sum and the Table I requirement."))
    f = spec["f"]
    i10 = int(np.argmin(np.abs(f - sctx.f_noise)))
    ctx["modal_design"] = design
    return {"how": how, "families": fams, "design": design.summary(),
            "x_spectrum_at_10hz": {"f_hz": float(f[i10]), "total": float(spec["total"][i10]),
                                   "sensor": float(spec["sensor"][i10]),
                                   "ground": float(spec["ground"][i10])},
            "figures": figs}


def _study_robustness(ctx):
    from quad_damping.design import robustness
    from quad_damping.control import make_controller
    out = ctx["outdir"]
    law = "interrupted"             # the multi-mode law the suite's robustness study tests
    doc = ctx.get("multimode_doc")
    if doc is not None:
        mm_ss = robustness.multimode_continuous_ss(make_controller(law, _LAW_FS_HZ, design=doc))
        mm_from = f"the {law} law of this report's multi-mode study: {ctx['multimode_how']}"
    else:
        mm_ss = None
        mm_from = f"the registry's {law} law (config/multimode_design.yaml; the multi-mode study did not run)"
    res = robustness.run_study(trials=ctx["trials"], seed=ctx["seed"], model=ctx["model"],
                               design=ctx.get("modal_design"), multimode=mm_ss, plots=str(out))
    summ = robustness.summary(res)
    figs = []
    for test in ("parameter_variation", "sensing_errors"):
        for name in ("modal", "multimode"):
            fn = f"fig6_poles_{test}_{name}.png"
            figs.append(_fig(out, fn, "Fig. 6", f"Closed-loop poles, {name} damping, "
                             f"{test.replace('_', ' ')}: nominal (black) and {ctx['trials']} "
                             f"random trials (red)."))
    summ = dict(summ)
    # Which mode goes unstable: the rightmost pole of every unstable trial, and the nominal
    # pole nearest to it (how much margin that mode had to begin with).
    tol = getattr(robustness, "STABILITY_TOL", 0.0)
    culprits = {}
    for test in ("parameter_variation", "sensing_errors"):
        culprits[test] = {}
        for name, poles in res["poles"][test].items():
            nom = np.asarray(res["poles"]["nominal"][name])
            fr, worst = [], None
            for p in poles:
                p = np.asarray(p)
                q = p[int(np.argmax(p.real))]
                if q.real > tol:
                    fr.append(abs(q.imag) / (2 * np.pi))
                    if worst is None or q.real > worst.real:
                        worst = q
            if worst is None:
                culprits[test][name] = None
                continue
            j = int(np.argmin(np.abs(nom - worst)))
            culprits[test][name] = {"frequency_hz_min": float(min(fr)), "frequency_hz_max": float(max(fr)),
                                    "nominal_frequency_hz": float(abs(nom[j].imag) / (2 * np.pi)),
                                    "nominal_real_per_s": float(nom[j].real)}
    summ["unstable_poles"] = culprits
    summ["multimode_controller"] = mm_from
    summ["modal_design_from"] = ("the modal study of this report" if ctx.get("modal_design") is not None
                                 else "config/modal_design.yaml (the modal study did not run)")
    summ["figures"] = figs
    return summ


_RUNNERS = {"plant": _study_plant, "velocity": _study_velocity, "multimode": _study_multimode,
            "modal": _study_modal, "robustness": _study_robustness}
_TITLES = {"plant": "suspension modes", "velocity": "velocity sweep (Fig. 7)",
           "multimode": "multi-mode designs (Table II, Figs. 8-9)",
           "modal": "modal design and R sweep (Figs. 3-5)",
           "robustness": "robustness Monte Carlo (Fig. 6)"}


def run_studies(outdir, trials=100, seed=0, quick=False, studies=STUDIES, model=None,
                progress=None):
    """Run the design studies, drawing their figures into ``outdir``.

    Parameters
    ----------
    outdir : str or Path
        Existing directory for the PNGs.
    trials : int
        Robustness trials per test (the paper: 100).
    seed : int
        Seed of the robustness draws.
    quick : bool
        Modal study at the configured R (no re-optimisation, coarse x sweep).
    studies : sequence of str
        Subset of :data:`STUDIES` (run in that order).
    model : suspension model, optional
        Default the nominal quad.
    progress : callable(str), optional
        Receives one line per study started and finished.

    Returns
    -------
    dict
        ``{name: {"ok": bool, "elapsed_s": float, "result": dict or None,
        "error": str or None}}``.
    """
    unknown = [s for s in studies if s not in STUDIES]
    if unknown:
        raise ReportError(f"unknown studies {unknown}; choose from {list(STUDIES)}")
    if int(trials) < 1:
        raise ReportError(f"trials must be >= 1, got {trials}")
    say = progress or (lambda s: None)
    if model is None:
        from quad_plant_sim.model import build_quad_model
        model = build_quad_model()
    ctx = {"model": model, "outdir": Path(outdir), "trials": int(trials), "seed": int(seed),
           "quick": bool(quick), "reference": load_paper_reference()}
    order = [s for s in STUDIES if s in studies]
    out = {}
    for i, name in enumerate(order, 1):
        say(f"[{i}/{len(order)}] {_TITLES[name]} ...")
        t0 = time.perf_counter()
        try:
            res, err = _RUNNERS[name](ctx), None
        except Exception as exc:    # one failing study must not lose the others
            res = None
            err = f"{type(exc).__name__}: {exc}"
            tb = traceback.format_exc(limit=3)
            say(f"    FAILED: {err}")
            err_detail = tb
        else:
            err_detail = None
        dt = time.perf_counter() - t0
        out[name] = {"ok": err is None, "elapsed_s": dt, "result": res, "error": err,
                     "traceback": err_detail}
        say(f"    {name}: {'done' if err is None else 'failed'} in {dt:.1f} s")
    return out


# --------------------------------------------------------------------------------------
# The comparison table
# --------------------------------------------------------------------------------------
def _fmt(v, unit="", digits=3):
    if v is None:
        return "n/a"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_fmt(x, "", digits) for x in v) + "]" + (f" {unit}" if unit else "")
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)):
        return f"{int(v)}{(' ' + unit) if unit else ''}"
    v = float(v)
    if not math.isfinite(v):
        return "does not settle" if v > 0 else "n/a"
    s = f"{v:.0f}" if 1e3 <= abs(v) < 1e6 else f"{v:.{digits}g}"
    return f"{s} {unit}".strip()


def _diff(suite, paper, unit="", digits=2, relative=True):
    """``suite - paper`` as text: absolute and (optionally) relative."""
    if not (_finite(suite) and _finite(paper)):
        return "n/a"
    d = float(suite) - float(paper)
    rel = f" ({100.0 * d / float(paper):+.0f} %)" if relative and float(paper) != 0 else ""
    ds = f"{d:+.0f}" if 1e2 <= abs(d) < 1e6 else f"{d:+.{digits}g}"
    return f"{ds} {unit}".rstrip() + rel


#: A number "agrees" with the paper's when within this fraction of it.
AGREE_REL = 0.10


def _row(section, quantity, source, paper, suite, difference, reason, paper_value=None,
         suite_value=None, key=None, verdict=None):
    r = {"section": section, "quantity": quantity, "source": source, "paper": paper,
         "suite": suite, "difference": difference, "reason": reason,
         "paper_value": _jsonable(paper_value), "suite_value": _jsonable(suite_value),
         "key": key}
    r["verdict"] = verdict or _verdict(r)
    return r


def _verdict(r):
    """``agrees``, ``differs``, ``not comparable``, ``suite only`` or ``n/a`` for one row."""
    k, p, s = r["key"] or "", r["paper_value"], r["suite_value"]
    if s is None or r["suite"] == "n/a":
        return "n/a"
    if k == "modal.R_opt_x":
        return "not comparable"
    if k.startswith("modal.family."):
        return "suite only"
    if k.startswith("plant.ref2005."):
        if not (isinstance(p, list) and isinstance(s, list) and len(p) == len(s)):
            return "differs"
        dev = max(abs(a / b - 1.0) for a, b in zip(s, p))
        return "agrees" if dev <= 1e-3 else "differs"
    if isinstance(p, bool) or isinstance(s, bool):
        return "agrees" if p == s else "differs"
    if not (_finite(p) and _finite(s)):
        return "differs"
    p, s = float(p), float(s)
    if k in ("plant.n_modes", "plant.modes_below_5hz"):
        return "agrees" if s == p else "differs"
    if k == "modal.J_x":
        return "agrees" if s < p else "differs"
    if k in ("modal.decay_x", "modal.noise_x"):
        return "agrees" if s <= p else "differs"
    if k == "multimode.x_floor":
        return "agrees" if (1.0 - AGREE_REL) * p <= s <= 1.5 * p else "differs"
    if p == 0:
        return "agrees" if s == 0 else "differs"
    return "agrees" if abs(s / p - 1.0) <= AGREE_REL + 1e-12 else "differs"   # 1e-12: round-off at the edge


def _tally(rows):
    out = {}
    for r in rows:
        out[r["verdict"]] = out.get(r["verdict"], 0) + 1
    return out


def _tally_text(rows):
    t = _tally(rows)
    order = ("agrees", "differs", "not comparable", "suite only", "n/a")
    return ", ".join(f"{t[v]} {v}" for v in order if v in t)


def _unavailable(section, quantity, source, paper_text, paper_value, key, study, why):
    return _row(section, quantity, source, paper_text, "n/a", "n/a",
                f"not available: the {study} study failed ({why})", paper_value, None, key)


def _plant_rows(ref, st):
    P = ref["plant"]
    sec = "Plant"
    specs = [
        ("plant.lowest_x_mode", "lowest x (L) mode", "Sec. II", P["lowest_x_mode_hz"], "Hz"),
        ("plant.highest_roll_mode", "highest roll (R) mode", "Sec. II", P["highest_roll_mode_hz"], "Hz"),
        ("plant.n_modes", "rigid-body modes", "Sec. II", P["n_modes"], ""),
        ("plant.modes_below_5hz", "modes below ~5 Hz (to be damped)", "Sec. II", P["modes_below_5hz"], ""),
        ("plant.undamped_bounce", "undamped vertical bounce mode", "Sec. II", P["undamped_bounce_hz"], "Hz"),
        ("plant.undamped_roll", "undamped roll mode of the lowest stage", "Sec. II / Table I caption",
         P["undamped_roll_hz"], "Hz"),
    ]
    if not st["ok"]:
        rows = [_unavailable(sec, q, s, _fmt(v, u), v, k, "plant", st["error"]) for k, q, s, v, u in specs]
        for fam in ref["reference_modes_2005_hz"]:
            rows.append(_unavailable(sec, f"{fam} modes of the 2005 parameter set", "quad-parameters.md",
                                     "see reference", None, f"plant.ref2005.{fam}", "plant", st["error"]))
        return rows
    r = st["result"]
    rows = []
    prod = ("the suite's model is the public May-2005 parameter set (quad-parameters.md); the "
            "paper used a production-series model, which quad-parameters.md says puts the lowest "
            "longitudinal mode near 0.43 Hz, the bounce near 9.7 Hz and the highest roll near 13.8 Hz")
    v = r["lowest_x_mode_hz"]
    rows.append(_row(sec, specs[0][1], specs[0][2], _fmt(P["lowest_x_mode_hz"], "Hz"), _fmt(v, "Hz", 4),
                     _diff(v, P["lowest_x_mode_hz"], "Hz"),
                     f"{prod}. The lowest L/P-family mode of the suite is {r['lowest_mode_hz']:.4g} Hz, "
                     f"dominated by {r['lowest_mode_dominant']}; the row gives the lowest mode "
                     "whose dominant coordinate is an L.", P["lowest_x_mode_hz"], v, specs[0][0]))
    v = r["highest_roll_mode_hz"]
    rows.append(_row(sec, specs[1][1], specs[1][2], "~" + _fmt(P["highest_roll_mode_hz"], "Hz"), _fmt(v, "Hz", 4),
                     _diff(v, P["highest_roll_mode_hz"], "Hz"),
                     f"{prod}. The suite's value equals the 2005 table's 12.4667 Hz.",
                     P["highest_roll_mode_hz"], v, specs[1][0]))
    v = r["n_modes"]
    rows.append(_row(sec, specs[2][1], specs[2][2], _fmt(P["n_modes"]), _fmt(v), _diff(v, P["n_modes"]),
                     "6 DOF x 4 rigid stages in both." if v == P["n_modes"] else
                     "the model's stage count differs from the quad's four.", P["n_modes"], v, specs[2][0]))
    v = r["modes_below_5hz"]
    extra = r["modes_5_to_6hz"]
    reason = ("same count." if v == P["modes_below_5hz"] else
              f"the paper's '~5 Hz' is approximate: in the 2005 set "
              f"{', '.join(f'{x:.3g} Hz' for x in extra) or 'no mode'} lie{'s' if len(extra) == 1 else ''} "
              f"between {P['damped_band_hz']:g} and {P['damped_band_hz'] + 1:g} Hz; the suite's modal design "
              f"damps the lowest {r['n_modes'] - 2} modes and leaves the two highest "
              f"({', '.join(f'{x:.3g}' for x in r['two_highest_hz'])} Hz) undamped, as the paper does.")
    rows.append(_row(sec, specs[3][1], specs[3][2], _fmt(P["modes_below_5hz"]), _fmt(v),
                     _diff(v, P["modes_below_5hz"]), reason, P["modes_below_5hz"], v, specs[3][0]))
    v = r["highest_bounce_mode_hz"]
    rows.append(_row(sec, specs[4][1], specs[4][2], "~" + _fmt(P["undamped_bounce_hz"], "Hz"),
                     _fmt(v, "Hz", 4), _diff(v, P["undamped_bounce_hz"], "Hz"),
                     f"{prod}. Equal to the 2005 table's 8.7621 Hz.", P["undamped_bounce_hz"], v, specs[4][0]))
    v = r["two_highest_hz"][-1]
    rows.append(_row(sec, specs[5][1], specs[5][2], _fmt(P["undamped_roll_hz"], "Hz"), _fmt(v, "Hz", 4),
                     _diff(v, P["undamped_roll_hz"], "Hz"),
                     "the paper is not consistent here: Sec. II gives the highest roll mode 'near "
                     "13 Hz' and, two paragraphs on, '(15 Hz mode)'; the suite's highest mode is the "
                     f"roll of the test-mass stage ({r['two_highest_dominant'][-1]} dominant), at the "
                     "2005 table's value.", P["undamped_roll_hz"], v, specs[5][0]))
    for fam, d in r["reference_2005"].items():
        dev = d["max_rel_dev"]
        suite_txt = ", ".join(f"{x:.4f}" for x in d["suite_hz"])
        ref_txt = ", ".join(f"{x:.4f}" for x in d["reference_hz"])
        if dev is None:
            rows.append(_row(sec, f"{fam} modes, 2005 parameter set [Hz]", "quad-parameters.md", ref_txt,
                             suite_txt, "n/a", d["note"], d["reference_hz"], d["suite_hz"],
                             f"plant.ref2005.{fam}"))
            continue
        rows.append(_row(sec, f"{fam} modes, 2005 parameter set [Hz]", "quad-parameters.md (not the paper)",
                         ref_txt, suite_txt, f"max {100 * dev:+.3f} %",
                         "the reference column is the 2005 model's own table; the residual comes from the "
                         "small pitch-roll products of inertia the suite's config assumes (the 2005 set has "
                         "none; docs/model.md: without them the worst deviation is 0.007 %, the table's "
                         "rounding).", d["reference_hz"], d["suite_hz"], f"plant.ref2005.{fam}"))
    return rows


def _velocity_rows(ref, st):
    V = ref["velocity_damping"]
    sec = "Velocity damping (Fig. 7)"
    specs = [("velocity.settling", "shortest 2 % settling, x, velocity damping at M0", "Fig. 7",
              V["settling_time_s"], "s", "settling_time_s"),
             ("velocity.decay", "shortest 1/e decay constant", "Sec. VI", V["decay_time_s"], "s", "decay_time_s"),
             ("velocity.damping", "damping strength at that optimum", "Fig. 7", V["damping_kg_per_s"],
              "kg/s", "damping_kg_per_s")]
    if not st["ok"]:
        return [_unavailable(sec, q, s, _fmt(v, u), v, k, "velocity", st["error"]) for k, q, s, v, u, _ in specs]
    r = st["result"]
    o = r["optimum"]
    study_reason = r.get("difference") or "the study gives no reason"
    rows = []
    for k, q, s, v, u, field in specs:
        sv = o.get(field)
        rows.append(_row(sec, q, s, _fmt(v, u), _fmt(sv, u), _diff(sv, v, u),
                         "study: " + study_reason if field != "settling_time_s" or not _finite(sv) or
                         abs(sv / v - 1) > 0.1 else
                         "within 10 %; the suite's 4-mass chain is the 2005 parameter set, the paper's a "
                         "production-series model. Study: " + study_reason, v, sv, k))
    return rows


def _why(difference):
    """The ``why:`` clause of a study's difference string, if there is one."""
    for part in (difference or "").split("; "):
        if part.startswith("why:"):
            return part[4:].strip()
    return None


def _multimode_rows(ref, st, velocity_st):
    M = ref["multimode"]
    sec = "Multi-mode damping (Sec. VI, Table II, Fig. 9)"
    t2 = M["table_II_settling_time_s"]
    specs = [(f"multimode.table_II.{law}", f"Table II: yaw settling to 2 %, {law} law", "Table II",
              t2[law], "s") for law in MULTIMODE_LAWS]
    specs += [("multimode.interrupted_quicker", "interrupted quicker than the mean of the others (yaw)",
               "Table II caption", M["interrupted_quicker_pct"], "%"),
              ("multimode.interrupted_decay", "interrupted law 1/e time (yaw)", "Sec. VI",
               M["interrupted_decay_time_s"], "s"),
              ("multimode.all_meet_noise", "all four laws meet the 10 Hz limit (yaw)", "Fig. 9",
               M["all_meet_noise_limit"], ""),
              ("multimode.x_floor", "best multi-mode x settling (the paper's floor)", "Sec. VI",
               M["x_floor_s"], "s")]
    if not st["ok"]:
        return [_unavailable(sec, q, s, ("~" if "floor" in k else "") + _fmt(v, u), v, k, "multi-mode",
                             st["error"]) for k, q, s, v, u in specs]
    reps = {r["dof"]: r for r in st["result"]["reports"]}
    y = reps["Y"]
    why = _why(y.get("difference")) or "the study gives no reason; not known"
    why = why[0].upper() + why[1:]
    rows = []
    for law in MULTIMODE_LAWS:
        e = y["laws"][law]
        sv = e["settling_time_s"]
        pm = e.get("phase_margin_deg")
        settles = _finite(sv)
        extra = "" if settles else (
            " With all six loops closed this design does not settle to 2 % within the study's horizon "
            f"({'the closed loop is unstable' if e.get('mimo_stable') is False else 'stable but too slow'}; "
            f"single channel on its family plant: {_fmt(e.get('siso_settling_time_s'), 's')}).")
        rows.append(_row(sec, f"Table II: yaw settling to 2 %, {law} law", "Table II", _fmt(t2[law], "s"),
                         _fmt(sv, "s"), _diff(sv, t2[law], "s") if settles else "does not settle",
                         f"{why}. This design: gain {_fmt(e.get('gain'))}, phase margin "
                         f"{_fmt(pm, 'deg')}, all six loops closed on the full model." + extra,
                         t2[law], sv, f"multimode.table_II.{law}", verdict=None if settles else "differs"))
    q = y.get("interrupted_quicker_than_mean_pct")
    fin = {k: v["settling_time_s"] for k, v in y["laws"].items() if _finite(v["settling_time_s"])}
    ranking = " < ".join(f"{k} {v:.1f} s" for k, v in sorted(fin.items(), key=lambda kv: kv[1]))
    unsettled = [k for k in MULTIMODE_LAWS if k not in fin]
    rows.append(_row(sec, "interrupted quicker than the mean of the others (yaw)", "Table II caption",
                     "~" + _fmt(M["interrupted_quicker_pct"], "%"), _fmt(q, "%"),
                     _diff(q, M["interrupted_quicker_pct"], "points", relative=False),
                     (f"not computable: {', '.join(unsettled)} does not settle. " if unsettled else "") +
                     f"follows from the four settling times above (ranking here: {ranking}); each law's "
                     "low-pass and gain are optimised by the suite for the shortest settling under the "
                     "phase-margin, modulus-margin and noise constraints, whereas the paper tuned its own "
                     "by hand; only the interrupted law's yaw low-pass is the paper's, tuned for the "
                     "paper's plant, so this row compares a fixed filter with three optimised ones (the "
                     "next row gives the like-for-like comparison).", M["interrupted_quicker_pct"], q,
                     "multimode.interrupted_quicker"))
    var = y.get("interrupted_generic_lowpass")
    if var is not None:
        qv = var.get("quicker_than_mean_of_others_pct")
        rows.append(_row(sec, "interrupted quicker than the mean of the others (yaw), all four low-passes "
                         "optimised", "Table II caption", "~" + _fmt(M["interrupted_quicker_pct"], "%"),
                         _fmt(qv, "%"), _diff(qv, M["interrupted_quicker_pct"], "points", relative=False),
                         f"the interrupted law given the same generic optimised low-pass as the other three "
                         f"settles in {_fmt(var.get('settling_time_s'), 's')} (1/e "
                         f"{_fmt(var.get('decay_time_s'), 's')}, phase margin "
                         f"{_fmt(var.get('phase_margin_deg'), 'deg')}): the quickest yaw law when "
                         "positive, as the paper found; the margin is smaller than the paper's, whose "
                         "other three low-passes were not optimised by the same procedure.",
                         M["interrupted_quicker_pct"], qv, "multimode.interrupted_quicker_generic_lp"))
    e = y["laws"]["interrupted"]
    dv = e["decay_time_s"]
    extra = ""
    if velocity_st["ok"] and _finite(dv):
        vd = velocity_st["result"]["optimum"]["decay_time_s"]
        extra = (f" The paper calls its 9 s 'a factor of two' above the ideal velocity damping; here "
                 f"the ratio is {dv / vd:.2f} (velocity optimum {vd:.2f} s, but on the x chain, "
                 "not yaw).")
    rows.append(_row(sec, "interrupted law 1/e time (yaw)", "Sec. VI", "~" + _fmt(M["interrupted_decay_time_s"], "s"),
                     _fmt(dv, "s"), _diff(dv, M["interrupted_decay_time_s"], "s"),
                     "the paper estimated the 1/e time from the 2 % settling time; the suite takes the "
                     "slowest pole carrying >= 2 % of the response (analysis.impulse_metrics). " + why + "."
                     + extra, M["interrupted_decay_time_s"], dv, "multimode.interrupted_decay"))
    meets = [law for law in MULTIMODE_LAWS if y["laws"][law].get("meets_noise_limit")]
    allm = len(meets) == len(MULTIMODE_LAWS)
    worst = max(MULTIMODE_LAWS, key=lambda k: (y["laws"][k].get("noise_at_10hz") or math.inf))
    we = y["laws"][worst]
    rows.append(_row(sec, "all four laws meet the 10 Hz limit (yaw)", "Fig. 9", _fmt(M["all_meet_noise_limit"]),
                     f"{_fmt(allm)} ({len(meets)}/4)", "same" if allm == M["all_meet_noise_limit"] else "differs",
                     f"the noise limit is a constraint of the suite's optimiser (designed to "
                     f"0.9 x the limit); highest: {worst} {_fmt(we.get('noise_at_10hz'), 'rad/sqrt(Hz)')} "
                     f"against {_fmt(we.get('noise_limit_at_10hz'))}." if allm else
                     f"not met by {', '.join(k for k in MULTIMODE_LAWS if k not in meets)} with all six "
                     "loops closed; the single-channel design met it (see the Table II section).",
                     M["all_meet_noise_limit"], allm, "multimode.all_meet_noise"))
    lx = reps.get("L")
    if lx is None:
        rows.append(_unavailable(sec, "best multi-mode x settling", "Sec. VI", f"~{M['x_floor_s']:g} s",
                                 M["x_floor_s"], "multimode.x_floor", "multi-mode", "no L report"))
    else:
        # the paper's "damping time" of x: compared with the 1/e time (the sentence follows
        # the yaw 1/e time of ~9 s; a 2 % settling time is ~4 x longer)
        fin = {k: v["decay_time_s"] for k, v in lx["laws"].items() if _finite(v["decay_time_s"])}
        best = min(fin, key=fin.get) if fin else None
        bv = fin.get(best)
        rows.append(_row(sec, "best multi-mode x damping (1/e) time (the paper's floor)", "Sec. VI",
                         f"~{M['x_floor_s']:g} s", f"{_fmt(bv, 's')} ({best})" if best else "n/a",
                         _diff(bv, M["x_floor_s"], "s"),
                         _floor_reason(bv, best, lx, M["x_floor_s"]) + " Study: " + (lx.get("difference") or ""),
                         M["x_floor_s"], bv, "multimode.x_floor"))
    return rows


def _ratio(e):
    n, lim = e.get("noise_at_10hz"), e.get("noise_limit_at_10hz")
    return n / lim if _finite(n) and _finite(lim) and lim > 0 else float("nan")


def _floor_reason(bv, best, lx, floor):
    if not _finite(bv):
        return "no multi-mode law settles x at all here (with all six loops closed); not known why."
    e = lx["laws"][best]
    pm = _fmt(e.get("phase_margin_deg"), "deg")
    mm = e.get("modulus_margin")
    if _finite(mm) and bv > 1.5 * floor:
        return (f"slower than the paper's ~{floor:g} s (best law {best}, phase margin {pm}, modulus "
                f"margin {mm:.2f}, 10 Hz noise at {_ratio(e):.2g} x the limit: all three constraints "
                "bind). The suite requires the modulus margin "
                "(closest approach of the loop to -1) >= 0.5 at every crossing, not only ~30 deg at the "
                "top one; docs/multimode.md measures the trade (faster x without it, but a loop that "
                "nearly touches -1 near 4 Hz and fails the sensing-error test). The paper's production "
                "model, and its hand-tuned x low-pass (not given), may allow more.")
    if bv < 0.9 * floor:
        return (f"below the paper's floor: the suite's plant (2005 set) and its re-optimised low-passes "
                f"allow more (best law {best}, phase margin {pm}, x noise limit met: "
                f"{_fmt(e.get('meets_noise_limit'))}); why the paper's production model could not is not known.")
    if bv <= 1.5 * floor:
        return (f"consistent with the paper's floor: no law settles x much faster than ~{floor:g} s under "
                f"the phase-margin and noise constraints (best {best}, phase margin {pm}).")
    ratio = (e["noise_at_10hz"] / e["noise_limit_at_10hz"]
             if _finite(e.get("noise_at_10hz")) and _finite(e.get("noise_limit_at_10hz")) else None)
    siso = e.get("siso_settling_time_s")
    facts = [f"best law {best}, phase margin {pm}"]
    if ratio is not None:
        facts.append(f"10 Hz noise {ratio:.2g} x the limit")
    if _finite(siso):
        facts.append(f"single-channel settling {siso:.3g} s")
    ruled_out = []
    if ratio is not None and ratio < 0.5:
        ruled_out.append("the noise limit (far from binding)")
    if _finite(siso) and siso > 1.5 * floor:
        ruled_out.append("the coupling of the six closed loops (the single channel is as slow)")
    return (f"far slower than the paper's ~{floor:g} s ({'; '.join(facts)}). "
            + (f"Not the cause: {' and '.join(ruled_out)}. " if ruled_out else "")
            + "Why the suite's x designs settle this slowly is not known; the paper does not give "
              "its x low-pass.")


def _modal_rows(ref, st, goal_s):
    Mo = ref["modal"]
    sec = "Modal damping (Sec. V, Figs. 4-5)"
    lim = ref["table_I"]["limits_at_10hz"]["L"]
    specs = [("modal.R_opt_x", "optimal R, x family", "Fig. 4", Mo["R_opt_x"], ""),
             ("modal.J_x", "cost J at the optimum, x", "Sec. V.B", Mo["J_at_optimum_below"], ""),
             ("modal.decay_x", "x 1/e decay time at the optimum (goal <= 10 s)", "Sec. V.B", goal_s, "s"),
             ("modal.noise_x", "x test-mass noise at 10 Hz (Table I limit)", "Fig. 5 / Table I", lim,
              "m/sqrt(Hz)")]
    if not st["ok"]:
        return [_unavailable(sec, q, s, _fmt(v, u), v, k, "modal", st["error"]) for k, q, s, v, u in specs]
    r = st["result"]
    fams = {f["family"]: f for f in r["families"]}
    x = fams.get("L")
    if x is None:
        return [_unavailable(sec, q, s, _fmt(v, u), v, k, "modal", "no L family") for k, q, s, v, u in specs]
    rows = []
    R = x["R_opt"]
    rows.append(_row(sec, "optimal R, x family", "Fig. 4", _fmt(Mo["R_opt_x"]), _fmt(R),
                     "not comparable",
                     "R weights the measurement against Q = diag(1/omega^2) on the modal state, so its "
                     "value depends on the eigenvector normalisation and units; the suite uses unit-2-norm "
                     "eigenvectors, SI units and Q on positions and velocities (config/modal_design.yaml), "
                     "the paper does not state its choices. The comparable outcome is J and the two "
                     f"requirements (next rows). {r['how']}.", Mo["R_opt_x"], R, "modal.R_opt_x"))
    J = x["cost"]
    rows.append(_row(sec, "cost J at the optimum, x", "Sec. V.B", f"< {Mo['J_at_optimum_below']:g}", _fmt(J),
                     "same (J < 1)" if J < Mo["J_at_optimum_below"] else "differs (J >= 1)",
                     "J = Ts^2 + N^2 as Eq. (12), with Ts the slowest test-mass 1/e time over the 10 s goal "
                     "and N the 10 Hz noise over the Table I limit. The paper's Ts is a 'settling time'; the "
                     "suite uses the 1/e time (the 2 % settling time is about 4x longer and could never "
                     "meet a 10 s normalisation, being ln(50) = 3.9 x the 1/e time of a single mode). Here "
                     f"Ts^2 = {(x['decay_time_s'] / goal_s) ** 2:.3g} and N^2 = "
                     f"{(x['noise_at_10hz'] / x['noise_limit_at_10hz']) ** 2:.3g}.",
                     Mo["J_at_optimum_below"], J, "modal.J_x"))
    d = x["decay_time_s"]
    rows.append(_row(sec, "x 1/e decay time at the optimum (goal <= 10 s)", "Sec. V.B", f"<= {goal_s:g} s",
                     _fmt(d, "s"), _diff(d, goal_s, "s"),
                     ("met" if d <= goal_s else "NOT met") + f" (2 % settling {_fmt(x['settling_time_s'], 's')}); "
                     + r["how"] + ".", goal_s, d, "modal.decay_x"))
    n = x["noise_at_10hz"]
    rows.append(_row(sec, "x test-mass noise at 10 Hz (Table I limit)", "Fig. 5 / Table I",
                     f"<= {lim:g} m/sqrt(Hz) (met)", _fmt(n, "m/sqrt(Hz)"),
                     f"{n / lim:.2f} x the limit" if _finite(n) else "n/a",
                     ("met, as in the paper" if x["meets_noise_limit"] else "NOT met") +
                     "; OSEM noise through the sensing matrix and the whole closed loop "
                     f"(Eq. 12 counts this term only). With ground motion added the total x ASD at "
                     f"{r['x_spectrum_at_10hz']['f_hz']:.3g} Hz is {r['x_spectrum_at_10hz']['total']:.3g} "
                     f"m/sqrt(Hz), {r['x_spectrum_at_10hz']['total'] / lim:.2g} x the limit: the ground "
                     "part passes the suspension's passive filtering whatever the damping does, and the "
                     "paper's Fig. 5 does not state the total against the limit.",
                     lim, n, "modal.noise_x"))
    for f in r["families"]:
        if f["family"] == "L":
            continue
        rows.append(_row(sec, f"family {f['family']}: 1/e time, 10 Hz noise", "Sec. V.B (no numbers)",
                         "requirements met (stated for x only)",
                         f"{_fmt(f['decay_time_s'], 's')}, {_fmt(f['noise_at_10hz'])} "
                         f"(limit {_fmt(f['noise_limit_at_10hz'])})",
                         f"goal {'met' if f['meets_decay_goal'] else 'NOT met'}, noise "
                         f"{'met' if f['meets_noise_limit'] else 'NOT met'}",
                         "the paper reports numbers for x only; shown for completeness.", None,
                         {"decay_time_s": f["decay_time_s"], "noise_at_10hz": f["noise_at_10hz"]},
                         f"modal.family.{f['family']}"))
    return rows


def _robustness_rows(ref, st):
    Rb = ref["robustness"]
    sec = "Robustness (Secs. V, VI.A, Fig. 6)"
    N0 = int(Rb["trials"])
    specs = []
    for test, label in (("parameter_variation", "parameter variation"), ("sensing_errors", "sensing errors +-10 %")):
        for ctrl in ("modal", "multimode"):
            specs.append((f"robustness.{test}.{ctrl}", f"{label}: {ctrl} unstable trials", test, ctrl))
    if not st["ok"]:
        return [_unavailable(sec, q, "Secs. V, VI.A", f"{Rb[t][c]}/{N0}", Rb[t][c], k, "robustness", st["error"])
                for k, q, t, c in specs]
    s = st["result"]
    rows = []
    for k, q, test, ctrl in specs:
        n = int(s[test][ctrl]["unstable"])
        N = int(s[test][ctrl]["trials"])
        p0 = Rb[test][ctrl] / N0
        mx = s[test][ctrl].get("max_real_pole")
        sd = math.sqrt(N * p0 * (1 - p0))
        expect = f"{p0 * N:.1f} +- {sd:.1f} (binomial) expected from the paper's rate in {N} trials"
        agree = abs(n - p0 * N) <= 2 * max(sd, 0.5)
        if Rb[test][ctrl] == n and N == N0:
            reason = "same count."
        elif n == 0 and Rb[test][ctrl] == 0:
            reason = "none unstable, as in the paper."
        elif agree:
            reason = f"consistent within sampling: {expect}."
        elif ctrl == "modal" and test == "parameter_variation":
            reason = (f"{expect}. The suite's nominal-model modal controller is "
                      f"{'more' if n < p0 * N else 'less'} tolerant than the paper's. Not known why: "
                      "the paper does not give its controller's gains or R for all families, nor how its "
                      "+-1 mm were drawn (per plane or per attachment point); the suite draws as "
                      "model.perturbed documents, on the 2005 parameter set.")
        else:
            reason = (f"{expect}; differs from the paper. Not known why: the paper reports the count only. "
                      f"Largest real part of a closed-loop pole over the trials: {_fmt(mx, '1/s')}.")
        cul = ((s.get("unstable_poles") or {}).get(test) or {}).get(ctrl)
        if n and cul:
            lo, hi = cul["frequency_hz_min"], cul["frequency_hz_max"]
            span = f"{lo:.3g} Hz" if abs(hi - lo) < 0.01 * hi else f"{lo:.3g}-{hi:.3g} Hz"
            reason += (f" Unstable poles of the trials at {span}; the worst trial's is nearest the nominal "
                       f"pole at {cul['nominal_frequency_hz']:.3g} Hz, Re(s) = {cul['nominal_real_per_s']:.3g} 1/s"
                       + (f" (1/e time {-1.0 / cul['nominal_real_per_s']:.3g} s)" if cul["nominal_real_per_s"] < 0
                          else "") + ".")
        if ctrl == "multimode" and n:
            reason += " Multi-mode controller tested: " + str(s.get("multimode_controller", "not recorded")) + "."
        if N != N0:
            reason += f" ({N} trials here, the paper {N0}; --trials {N0} for the same number.)"
        rows.append(_row(sec, q, "Secs. V, VI.A", f"{Rb[test][ctrl]}/{N0}", f"{n}/{N}",
                         f"{100.0 * (n / N - p0):+.0f} points", reason, Rb[test][ctrl], n, k,
                         verdict="agrees" if agree else "differs"))
    return rows


def _conclusion_rows(ref, st):
    """The paper's two qualitative conclusions (Sec. VII), judged from the studies' numbers."""
    C = ref["conclusions"]
    sec = "Conclusions (Sec. VII)"
    rows = []
    q1 = "x: modal damping settles faster than multi-mode damping"
    if st["modal"]["ok"] and st["multimode"]["ok"]:
        x = {f["family"]: f for f in st["modal"]["result"]["families"]}.get("L")
        lx = {r["dof"]: r for r in st["multimode"]["result"]["reports"]}.get("L")
        fin = {k: v["settling_time_s"] for k, v in (lx or {"laws": {}})["laws"].items()
               if _finite(v["settling_time_s"])}
        if x is not None and lx is not None:
            best = min(fin, key=fin.get) if fin else None
            ts = x["settling_time_s"]
            yes = bool(_finite(ts) and (best is None or ts < fin[best]))
            mm_txt = f"best multi-mode {_fmt(fin[best], 's')} ({best})" if best else "no multi-mode law settles"
            rows.append(_row(sec, q1, "Secs. VI, VII", _fmt(C["x_modal_faster"]),
                             f"{_fmt(yes)}: modal {_fmt(ts, 's')}, {mm_txt}, 2 % settling at the test mass", "same" if yes == C["x_modal_faster"]
                             else "differs", "from the modal x family and the multi-mode L rows above.",
                             C["x_modal_faster"], yes, "conclusion.x_modal_faster"))
    if not rows:
        why = "; ".join(f"{n}: {st[n]['error']}" for n in ("modal", "multimode") if not st[n]["ok"]) or "no x results"
        rows.append(_unavailable(sec, q1, "Secs. VI, VII", _fmt(C["x_modal_faster"]), C["x_modal_faster"],
                                 "conclusion.x_modal_faster", "modal or multi-mode", why))
    q2 = "multi-mode damping tolerates parameter variation better than modal"
    if st["robustness"]["ok"]:
        pv = st["robustness"]["result"]["parameter_variation"]
        nm, nmm = pv["modal"]["unstable"], pv["multimode"]["unstable"]
        N = pv["modal"]["trials"]
        # "better" only if the gap exceeds two standard deviations of the difference of
        # two binomial counts (observed rates; at least 0.5 so 0 vs 1 is no proof)
        sd = math.sqrt(sum(n * (1 - n / N) for n in (nm, nmm)))
        gap = nm - nmm
        yes = bool(gap > 2 * max(sd, 0.5))
        verdict_txt = ("yes" if yes else ("no, worse" if -gap > 2 * max(sd, 0.5) else "no clear difference"))
        rows.append(_row(sec, q2, "Secs. V, VI.A, VII", _fmt(C["multimode_more_robust"]),
                         f"{verdict_txt}: {nmm}/{N} multi-mode vs {nm}/{N} modal unstable",
                         "same" if yes == C["multimode_more_robust"] else "differs",
                         f"from the robustness rows above; 'yes' needs the gap ({gap}) to exceed two standard "
                         f"deviations of the difference ({2 * sd:.1f})"
                         + ("" if yes == C["multimode_more_robust"] else
                            "; the suite's multi-mode designs are far less robust than the paper's (see the "
                            "multi-mode robustness rows)") + ".",
                         C["multimode_more_robust"], yes, "conclusion.multimode_more_robust"))
    else:
        rows.append(_unavailable(sec, q2, "Secs. V, VI.A, VII", _fmt(C["multimode_more_robust"]),
                                 C["multimode_more_robust"], "conclusion.multimode_more_robust", "robustness",
                                 st["robustness"]["error"]))
    return rows


def comparison_rows(results, reference=None):
    """The "paper vs this suite" table from the studies' results.

    Parameters
    ----------
    results : dict
        As returned by :func:`run_studies` (a missing study counts as failed).
    reference : dict, optional
        :func:`load_paper_reference` output (default the config file).

    Returns
    -------
    list of dict
        One row per number the paper reports: ``section``, ``quantity``, ``source``,
        ``paper``, ``suite``, ``difference``, ``reason`` (text), ``paper_value``,
        ``suite_value`` (numbers or None), ``key`` (stable id), ``verdict``
        (``agrees`` within :data:`AGREE_REL` or two binomial standard deviations for the
        robustness counts, ``differs``, ``not comparable``, ``suite only``, ``n/a``).
    """
    ref = load_paper_reference(reference)
    missing = {"ok": False, "error": "not run", "result": None}
    st = {name: results.get(name, missing) for name in STUDIES}
    goal = float(ref["plant"]["decay_time_goal_s"])
    rows = []
    rows += _plant_rows(ref, st["plant"])
    rows += _velocity_rows(ref, st["velocity"])
    rows += _multimode_rows(ref, st["multimode"], st["velocity"])
    rows += _modal_rows(ref, st["modal"], goal)
    rows += _robustness_rows(ref, st["robustness"])
    rows += _conclusion_rows(ref, st)
    return rows


# --------------------------------------------------------------------------------------
# Rendering
# --------------------------------------------------------------------------------------
def _md_cell(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def render_markdown(rows, meta=None):
    """``paper_comparison.md``: the comparison table, grouped by section.

    Parameters
    ----------
    rows : list of dict from :func:`comparison_rows`
    meta : dict, optional
        ``generated_utc``, ``mode``, ``trials``, ``seed``, ``git_commit`` for the header.

    Returns
    -------
    str
    """
    meta = meta or {}
    out = ["# Paper vs this suite",
           "",
           "Strain & Shapiro, Rev. Sci. Instrum. 83, 044501 (2012), against the suite's design "
           "studies. Generated by `quad-design report DIR --update-docs` "
           f"({meta.get('generated_utc', 'unknown time')}, {meta.get('mode', '?')} mode, "
           f"{meta.get('trials', '?')} robustness trials, seed {meta.get('seed', '?')}, commit "
           f"{meta.get('git_commit', 'unknown')}); do not edit by hand. Paper numbers: "
           "`config/paper_reference.yaml`. Difference = suite - paper.", "",
           f"Verdicts ({int(100 * AGREE_REL)} % for numbers, two binomial standard deviations for the "
           f"robustness counts): {_tally_text(rows)}.", ""]
    section = None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            out += ["", f"## {section}", "",
                    "| quantity | source | paper | this suite | difference | reason |",
                    "|---|---|---|---|---|---|"]
        out.append("| " + " | ".join(_md_cell(r[k]) for k in ("quantity", "source", "paper", "suite",
                                                             "difference", "reason")) + " |")
    return "\n".join(out) + "\n"


_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:2em auto;max-width:1200px;
color:#222;line-height:1.4;padding:0 1em}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.8em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.3em .5em;vertical-align:top;text-align:left}
th{background:#f0f0f0}td.num{text-align:right;font-variant-numeric:tabular-nums}
table.cmp{table-layout:fixed;width:100%}table.cmp td{overflow-wrap:anywhere}
h3{margin-bottom:.2em}td.agree{background:#e6f4e6}td.differ{background:#fbe3e3}
.fail{color:#a00;font-weight:bold}.ok{color:#070}
figure{display:inline-block;margin:.5em;vertical-align:top;max-width:620px}
figure img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.85em;color:#444}
.meta{color:#555;font-size:.9em}pre{background:#f7f7f7;padding:.5em;overflow-x:auto;font-size:.8em}
"""


def _esc(s):
    return html.escape(str(s))


def _table(headers, body, num_cols=()):
    h = "".join(f"<th>{_esc(x)}</th>" for x in headers)
    rows = []
    for r in body:
        cells = "".join(f"<td class=\"num\">{_esc(c)}</td>" if i in num_cols else f"<td>{_esc(c)}</td>"
                        for i, c in enumerate(r))
        rows.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{h}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def _figures_html(outdir, figs):
    parts = []
    for f in figs:
        p = Path(outdir) / f["file"]
        if not p.is_file():
            parts.append(f"<p class=\"fail\">figure {_esc(f['file'])} was not written</p>")
            continue
        data = base64.b64encode(p.read_bytes()).decode("ascii")
        parts.append(f"<figure><img src=\"data:image/png;base64,{data}\" alt=\"{_esc(f['file'])}\">"
                     f"<figcaption><b>{_esc(f['paper_figure'])}{'-style' if f['paper_figure'].startswith('Fig') else ''}</b> ({_esc(f['file'])}): "
                     f"{_esc(f['caption'])}</figcaption></figure>")
    return "\n".join(parts)


def _study_tables(name, res):
    """Per-study detail tables (HTML)."""
    if name == "plant":
        body = [(i + 1, f"{m['frequency_hz']:.4f}", m["family"], m["dominant"]) for i, m in enumerate(res["modes"])]
        return _table(["#", "frequency [Hz]", "family", "dominant coordinate"], body, (0, 1))
    if name == "velocity":
        o = res["optimum"]
        fo = res.get("full_model_optimum") or {}
        body = [("4-mass x chain (the paper's model)", _fmt(o["damping_kg_per_s"], "kg/s"),
                 _fmt(o["settling_time_s"], "s"), _fmt(o["decay_time_s"], "s")),
                ("L/P family plant (pitch coupling kept)", _fmt(fo.get("damping_kg_per_s"), "kg/s"),
                 _fmt(fo.get("settling_time_s"), "s"), _fmt(fo.get("decay_time_s"), "s"))]
        return (_table(["plant", "optimal damping", "2 % settling", "1/e decay"], body, (1, 2, 3))
                + f"<p>Study's note: {_esc(res.get('difference', ''))}</p>")
    if name == "multimode":
        body = []
        for rep in res["reports"]:
            for law, e in rep["laws"].items():
                body.append((rep["dof"], law, _fmt(e.get("gain")), _fmt(e.get("settling_time_s"), "s"),
                             _fmt(e.get("decay_time_s"), "s"), _fmt(e.get("phase_margin_deg"), "deg"),
                             _fmt(e.get("top_ugf_hz"), "Hz"), _fmt(e.get("noise_at_10hz")),
                             _fmt(e.get("noise_limit_at_10hz")), _fmt(e.get("meets_noise_limit")),
                             _fmt(e.get("mimo_stable"))))
        notes = "".join(f"<li><b>{_esc(r['dof'])}</b>: {_esc(r.get('difference', ''))}</li>" for r in res["reports"])
        return (_table(["DOF", "law", "gain", "2 % settling (MIMO)", "1/e (MIMO)", "phase margin",
                        "top UGF", "noise at 10 Hz", "limit", "limit met", "6 loops stable"], body,
                       (2, 3, 4, 5, 6, 7, 8))
                + f"<p>{_esc(res.get('how', ''))}; design time {res['design_elapsed_s']:.1f} s. Settling and 1/e times with all six "
                  "loops of the law closed on the full model; phase margin and UGF of the single "
                  f"channel on its family plant.</p><ul>{notes}</ul>")
    if name == "modal":
        body = [(f["family"], _fmt(f["R_opt"]), _fmt(f["cost"]), _fmt(f["decay_time_s"], "s"),
                 _fmt(f["settling_time_s"], "s"), _fmt(f["noise_at_10hz"]), _fmt(f["noise_limit_at_10hz"]),
                 _fmt(f["meets_decay_goal"]), _fmt(f["meets_noise_limit"])) for f in res["families"]]
        return (f"<p>{_esc(res['how'])}.</p>"
                + _table(["family", "R", "J", "1/e (max DOF)", "2 % settling", "noise at 10 Hz (worst)",
                          "limit", "10 s goal met", "noise limit met"], body, (1, 2, 3, 4, 5, 6)))
    if name == "robustness":
        body = []
        for test in ("parameter_variation", "sensing_errors"):
            for ctrl, v in res[test].items():
                body.append((test.replace("_", " "), ctrl, f"{v['unstable']}/{v['trials']}",
                             _fmt(v.get("max_real_pole"), "1/s")))
        return (_table(["test", "controller", "unstable", "largest Re(pole) over trials"], body, (2, 3))
                + f"<p>Seed {_esc(res.get('seed'))}; nominal loops stable: {_esc(res.get('nominal_stable'))}; "
                  f"modal controller from {_esc(res.get('modal_design_from'))}; multi-mode controller: "
                  f"{_esc(res.get('multimode_controller'))}.</p>")
    return ""


def render_html(results, rows, outdir, meta):
    """The self-contained report page (str): metadata, comparison table, per-study sections."""
    parts = ["<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">",
             "<title>Paper-reproduction report: Strain &amp; Shapiro 2012</title>",
             f"<style>{_CSS}</style></head><body>",
             "<h1>Damping of the aLIGO quad: paper-reproduction report</h1>",
             "<p class=\"meta\">K. A. Strain and B. N. Shapiro, Rev. Sci. Instrum. 83, 044501 (2012), "
             "against this suite's design studies. Generated "
             f"{_esc(meta['generated_utc'])} by <code>{_esc(meta['command'])}</code>, commit "
             f"{_esc(meta['git_commit'])}, {_esc(meta['mode'])} mode, {meta['trials']} robustness "
             f"trials, seed {meta['seed']}, total {meta['elapsed_s']:.1f} s.</p>"]
    body = [(name, ("ok" if st["ok"] else "FAILED"), f"{st['elapsed_s']:.1f} s", st["error"] or "")
            for name, st in results.items()]
    nav = " | ".join([f"<a href=\"#comparison\">paper vs this suite</a>"]
                     + [f"<a href=\"#study-{n}\">{_esc(_TITLES[n])}</a>" for n in results])
    parts.append(f"<p class=\"meta\">{nav}</p>")
    parts.append("<h2>Studies</h2>" + _table(["study", "status", "time", "error"], body, (2,)))
    parts.append("<h2 id=\"comparison\">Paper vs this suite</h2><p>Difference = suite - paper. Paper numbers from "
                 "<code>config/paper_reference.yaml</code>. Verdicts (within "
                 f"{int(100 * AGREE_REL)} % for numbers, two binomial standard deviations for the "
                 f"robustness counts; green agrees, red differs): {_esc(_tally_text(rows))}.</p>")
    widths = (16, 9, 13, 13, 10, 39)        # % of the page, reason widest
    cols = "".join(f"<col style=\"width:{w}%\">" for w in widths)
    head = "".join(f"<th>{h}</th>" for h in ("quantity", "source", "paper", "this suite", "difference",
                                             "reason"))
    if meta.get("comparison_figure"):
        parts.append(_figures_html(outdir, [{"file": meta["comparison_figure"], "paper_figure": "Overview",
                                             "caption": "suite / paper for every row with a positive number on "
                                                        "both sides (robustness counts left out), coloured by "
                                                        "verdict."}]))
    sections = list(dict.fromkeys(r["section"] for r in rows))
    for sec in sections:
        cls = {"agrees": " class=\"agree\"", "differs": " class=\"differ\""}
        body = "".join("<tr>" + "".join(f"<td{cls.get(r['verdict'], '') if k == 'difference' else ''}>"
                                        f"{_esc(r[k])}</td>"
                                        for k in ("quantity", "source", "paper", "suite", "difference", "reason"))
                       + "</tr>" for r in rows if r["section"] == sec)
        parts.append(f"<h3>{_esc(sec)}</h3><table class=\"cmp\"><colgroup>{cols}</colgroup>"
                     f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    for name, st in results.items():
        parts.append(f"<h2 id=\"study-{name}\">{_esc(_TITLES[name][0].upper() + _TITLES[name][1:])}</h2>")
        if not st["ok"]:
            parts.append(f"<p class=\"fail\">This study failed: {_esc(st['error'])}</p>"
                         f"<pre>{_esc(st.get('traceback') or '')}</pre>")
            continue
        res = st["result"]
        parts.append(_study_tables(name, res))
        parts.append(_figures_html(outdir, res.get("figures", [])))
    parts.append("</body></html>")
    return "\n".join(parts)


COMPARISON_FIGURE = "comparison_ratio.png"


def plot_comparison(rows, path):
    """Chart of suite / paper for every row with two finite, positive numbers.

    Robustness counts are left out (they come from different numbers of trials).

    Parameters
    ----------
    rows : list of dict from :func:`comparison_rows`
    path : str or Path
        PNG to write.

    Returns
    -------
    int
        Number of rows drawn (0: nothing comparable, no file written).
    """
    pick = []
    for r in rows:
        p, s = r["paper_value"], r["suite_value"]
        if r["verdict"] in ("not comparable", "suite only", "n/a") or isinstance(p, bool) or isinstance(s, bool):
            continue
        if (r["key"] or "").startswith("robustness."):     # counts of different trial numbers
            continue
        if _finite(p) and _finite(s) and float(p) > 0 and float(s) > 0:
            pick.append((r["quantity"], float(s) / float(p), r["verdict"]))
    if not pick:
        return 0
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8.0, 0.32 * len(pick) + 1.2))
    y = np.arange(len(pick))[::-1]
    colours = ["#3a8f3a" if v == "agrees" else "#c0392b" for _, _, v in pick]
    q = np.array([v for _, v, _ in pick])
    ax.hlines(y, np.minimum(q, 1.0), np.maximum(q, 1.0), colors=colours, lw=2)
    ax.scatter(q, y, c=colours, s=30, zorder=3)
    ax.set_xscale("log")
    lo, hi = min(q.min(), 0.5), max(q.max(), 2.0)
    ax.set_xlim(lo / 1.5, hi * 1.5)
    ax.axvline(1.0, color="k", lw=0.8)
    ax.axvspan(1.0 - AGREE_REL, 1.0 + AGREE_REL, color="#3a8f3a", alpha=0.15, lw=0)
    ax.set_yticks(y)
    ax.set_yticklabels([q if len(q) <= 55 else q[:52] + "..." for q, _, _ in pick], fontsize=7)
    ax.set_xlabel(f"this suite / paper (green band: within {100 * AGREE_REL:.0f} %)")
    ax.set_title("Paper vs this suite: every number with a value on both sides", fontsize=9)
    ax.grid(True, axis="x", which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return len(pick)


def is_png(path):
    """True if ``path`` is a readable, decodable PNG with a non-empty image.

    Checks the signature, then decodes it with matplotlib (Pillow underneath).
    """
    p = Path(path)
    try:
        with open(p, "rb") as fh:
            if fh.read(8) != _PNG_SIGNATURE:
                return False
        import matplotlib.image as mpimg
        img = mpimg.imread(str(p), format="png")
    except (OSError, ValueError, SyntaxError):
        return False
    return img.ndim >= 2 and img.shape[0] > 0 and img.shape[1] > 0


def _git_commit():
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             timeout=5, cwd=Path(__file__).resolve().parent)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_report(outdir, trials=100, seed=0, quick=False, studies=STUDIES, progress=None,
                 command="quad-design report"):
    """Run the studies and write ``report.html``, ``report.json``, PNGs and ``paper_comparison.md``.

    Parameters
    ----------
    outdir : str or Path
        Output directory (created; an existing non-directory is an error).
    trials, seed, quick, studies, progress
        As :func:`run_studies`.
    command : str
        Shown on the page.

    Returns
    -------
    dict
        The JSON document written (``meta``, ``studies``, ``comparison``, ``files``).

    Raises
    ------
    ReportError
        If ``outdir`` cannot be used or the arguments are invalid (before any study runs).
    """
    outdir = Path(outdir)
    if outdir.exists() and not outdir.is_dir():
        raise ReportError(f"{outdir} exists and is not a directory")
    if int(trials) < 1:
        raise ReportError(f"trials must be >= 1, got {trials}")
    ref = load_paper_reference()        # fail on a bad reference before minutes of work
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"cannot create {outdir}: {exc}") from exc
    t0 = time.perf_counter()
    results = run_studies(outdir, trials=trials, seed=seed, quick=quick, studies=studies,
                          progress=progress)
    meta = {"mode": "quick" if quick else "full", "trials": int(trials), "seed": int(seed),
            "command": command, "elapsed_s": time.perf_counter() - t0}
    return write_outputs(outdir, results, meta, ref)


def write_outputs(outdir, results, meta=None, reference=None):
    """Write ``paper_comparison.md``, ``report.html`` and ``report.json`` from study results.

    Parameters
    ----------
    outdir : str or Path
        Existing directory holding the studies' PNGs.
    results : dict
        As returned by :func:`run_studies`.
    meta : dict, optional
        ``mode``, ``trials``, ``seed``, ``command``, ``elapsed_s`` (filled in when absent).
    reference : dict or path, optional
        Paper numbers (default ``config/paper_reference.yaml``).

    Returns
    -------
    dict
        The JSON document written.
    """
    outdir = Path(outdir)
    ref = load_paper_reference(reference)
    rows = comparison_rows(results, ref)
    meta = dict(meta or {})
    meta.setdefault("mode", "?")
    meta.setdefault("trials", 0)
    meta.setdefault("seed", 0)
    meta.setdefault("command", "quad-design report")
    meta.setdefault("elapsed_s", float(sum(s.get("elapsed_s", 0.0) for s in results.values())))
    meta["generated_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    meta["git_commit"] = _git_commit()
    meta["studies_failed"] = [n for n, s in results.items() if not s["ok"]]
    md = render_markdown(rows, meta)
    (outdir / "paper_comparison.md").write_text(md)
    n_bar = plot_comparison(rows, outdir / COMPARISON_FIGURE)
    meta["comparison_figure"] = COMPARISON_FIGURE if n_bar else None
    page = render_html(results, rows, outdir, meta)
    (outdir / "report.html").write_text(page)
    figs = [f["file"] for s in results.values() if s["ok"] for f in s["result"].get("figures", [])]
    if n_bar:
        figs.append(COMPARISON_FIGURE)
    doc = {"meta": meta,
           "studies": {n: {"ok": s["ok"], "elapsed_s": s["elapsed_s"], "error": s["error"],
                           "result": _strip(s["result"])} for n, s in results.items()},
           "comparison": rows, "paper_reference": ref,
           "files": {"html": "report.html", "json": "report.json", "comparison": "paper_comparison.md",
                     "figures": figs}}
    doc = _jsonable(doc)
    (outdir / "report.json").write_text(json.dumps(doc, indent=1, allow_nan=False))
    return doc


def _strip(res):
    """The result without the large per-trial arrays (kept out of the JSON)."""
    if res is None:
        return None
    return {k: v for k, v in res.items() if k not in ("poles",)}


def update_docs(outdir, docs_dir=None):
    """Copy the key figures and the comparison table of a written report into the docs.

    Parameters
    ----------
    outdir : str or Path
        A directory written by :func:`write_report`.
    docs_dir : str or Path, optional
        Default the repository's ``docs/``.

    Returns
    -------
    list of Path
        Files written.

    Raises
    ------
    ReportError
        If the report has no comparison table or JSON, or ``docs_dir`` does not exist.
        Key figures this report did not draw (a failed study), or that are not valid
        PNGs, are skipped, never copied stale from an earlier run.
    """
    outdir = Path(outdir)
    docs = Path(docs_dir) if docs_dir else Path(__file__).resolve().parents[3] / "docs"
    if not docs.is_dir():
        raise ReportError(f"docs directory {docs} not found; pass --docs-dir")
    md = outdir / "paper_comparison.md"
    js = outdir / "report.json"
    if not (md.is_file() and js.is_file()):
        raise ReportError(f"{md} or {js} not found; write the report first")
    try:
        made = set(json.loads(js.read_text())["files"]["figures"])
    except (ValueError, KeyError, TypeError) as exc:
        raise ReportError(f"{js} is not a report written by quad-design report ({exc})") from exc
    figdir = docs / "figures"
    figdir.mkdir(exist_ok=True)
    written = []
    for name in KEY_FIGURES:
        if name not in made:        # a PNG left from an earlier run is not this report's
            continue
        src = outdir / name
        if src.is_file() and is_png(src):
            shutil.copyfile(src, figdir / name)
            written.append(figdir / name)
    shutil.copyfile(md, docs / "paper_comparison.md")
    written.append(docs / "paper_comparison.md")
    return written


# --------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------
def add_subcommands(subparsers):
    """Add ``report`` to the ``quad-design`` argument parser."""
    p = subparsers.add_parser(
        "report", help="re-run every design study and write the paper-reproduction report",
        description="Re-run the design studies (modes, Fig. 7 velocity sweep, multi-mode designs, "
                    "modal R sweeps, robustness) and write DIR/report.html, DIR/report.json, "
                    "DIR/*.png and DIR/paper_comparison.md.")
    p.add_argument("dir", metavar="DIR", help="output directory (created)")
    p.add_argument("--trials", type=int, default=None,
                   help="robustness trials per test (default 100, or 10 with --quick)")
    p.add_argument("--seed", type=int, default=0, help="seed of the robustness draws (default 0)")
    p.add_argument("--quick", action="store_true",
                   help="modal study at the configured R (no re-optimisation, coarse x sweep), "
                        "saved multi-mode designs if complete, 10 trials")
    p.add_argument("--update-docs", action="store_true",
                   help="copy the key figures to docs/figures/ and the table to docs/paper_comparison.md")
    p.add_argument("--docs-dir", default=None, help="docs directory for --update-docs (default the repo's docs/)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=run_report)
    return p


def run_report(args):
    """``quad-design report``: returns the exit code (0 ok, 1 a study failed, 2 bad input)."""
    trials = args.trials if args.trials is not None else (10 if args.quick else 100)
    if trials < 1:
        print(f"error: --trials must be >= 1, got {trials}", file=sys.stderr)
        return 2
    say = None if args.quiet else (lambda s: print(s, file=sys.stderr, flush=True))
    cmd = " ".join(["quad-design report", str(args.dir)] + (["--quick"] if args.quick else [])
                   + [f"--trials {trials}", f"--seed {args.seed}"]
                   + (["--update-docs"] if args.update_docs else []))
    try:
        doc = write_report(args.dir, trials=trials, seed=args.seed, quick=args.quick, progress=say,
                           command=cmd)
    except ReportError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.dir)
    rows = doc["comparison"]
    failed = doc["meta"]["studies_failed"]
    print(f"wrote {out / 'report.html'}, {out / 'report.json'}, {out / 'paper_comparison.md'} and "
          f"{len(doc['files']['figures'])} figures ({doc['meta']['elapsed_s']:.0f} s); "
          f"{len(rows)} comparison rows")
    if args.update_docs:
        try:
            written = update_docs(out, args.docs_dir)
        except ReportError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"updated {len(written)} files under {Path(written[-1]).parent}")
    if failed:
        for name in failed:
            print(f"error: the {name} study failed: {doc['studies'][name]['error']}", file=sys.stderr)
        print(f"error: studies failed: {', '.join(failed)}; everything else was written "
              f"(see {out / 'report.html'})", file=sys.stderr)
        return 1
    return 0


def main(argv=None):
    """Stand-alone entry point (``python -m quad_damping.design.report DIR ...``)."""
    import argparse
    parser = argparse.ArgumentParser(prog="quad-design")
    sub = parser.add_subparsers(dest="command", required=True)
    add_subcommands(sub)
    args = parser.parse_args(["report"] + list(sys.argv[1:] if argv is None else argv))
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
