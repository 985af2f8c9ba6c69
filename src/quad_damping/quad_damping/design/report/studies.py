"""Running the design studies through their public functions and collecting their results.

Each study is a thin wrapper that calls the study module and draws its figures into the
output directory; :func:`run_studies` runs them in order and records a failing study's
error without stopping the others.
"""

import time
import traceback
from pathlib import Path

import numpy as np

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim.model import build_quad_model

from quad_damping.control import load_design, make_controller, modal
from quad_damping.design import modal_study as ms
from quad_damping.design import multimode_study as mm
from quad_damping.design import robustness
from quad_damping.design.report.common import _TITLES, MULTIMODE_LAWS, STUDIES, ReportError
from quad_damping.design.report.reference import load_paper_reference

__all__ = ["run_studies"]

#: Points of the quick mode's Eq. (12) sweep of the x family (over the configured R grid).
_QUICK_SWEEP_POINTS = 8
#: Rate [Hz] the multi-mode law is instantiated at for the robustness test; only its
#: continuous form is used (as in robustness.run_study).
_LAW_FS_HZ = 256.0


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
    model = ctx["model"]
    sus = ctx.get("suspension")
    saved = load_design(ctx.get("multimode_file"))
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
        designs = mm.design_all(model, dofs=DOFS, laws=MULTIMODE_LAWS, inputs=inputs, velocity=False,
                                suspension=None if sus is None else str(sus.path))
        how = "re-designed for every DOF and law"
    t_design = time.perf_counter() - t0
    doc = {"design_inputs": inputs, "designs": designs}
    ctx["multimode_doc"] = doc          # the robustness study tests these same designs
    ctx["multimode_how"] = how
    reports = mm.multimode_report(list(DOFS), doc, model=model, inputs=inputs, mimo=True,
                                  geometry=None if sus is None else sus.geometry)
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
    out = ctx["outdir"]
    sus = ctx.get("suspension")
    if sus is None:
        sctx = ms.StudyContext(model=ctx["model"])
    else:
        sctx = ms.StudyContext(model=ctx["model"], cfg=modal.load_modal_config(ctx["modal_file"]),
                               sensing=sus.geometry.sensing_matrix(np.zeros((6, 6))))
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
    out = ctx["outdir"]
    law = "interrupted"             # the multi-mode law the suite's robustness study tests
    doc = ctx.get("multimode_doc")
    if doc is not None:
        kw = {} if ctx.get("suspension") is None else dict(zip(
            ("sensing", "actuation"), ctx["suspension"].matrices()))
        mm_ss = robustness.multimode_continuous_ss(make_controller(law, _LAW_FS_HZ, design=doc,
                                                                   **kw))
        mm_from = f"the {law} law of this report's multi-mode study: {ctx['multimode_how']}"
    else:
        mm_ss = None
        mm_from = f"the registry's {law} law (config/multimode_design.yaml; the multi-mode study did not run)"
    sus = ctx.get("suspension")
    res = robustness.run_study(trials=ctx["trials"], seed=ctx["seed"], model=ctx["model"],
                               design=ctx.get("modal_design"), multimode=mm_ss, plots=str(out),
                               geometry=None if sus is None else sus.geometry)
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


def run_studies(outdir, trials=100, seed=0, quick=False, studies=STUDIES, model=None,
                progress=None, suspension=None):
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
    suspension : str or path, optional
        Another suspension than the quad: its model, OSEM layout and design bundle.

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
    ctx = {}
    if suspension is not None:
        # another suspension: its model, OSEM layout and bundle (the comparison with the
        # paper's numbers stays that of the quad the paper describes)
        from quad_plant_sim import suspension as qsus
        from quad_damping.control.bundle import DESIGN_FILES, bundle_dir
        sus = qsus.load(suspension)
        if not sus.is_default:
            d = bundle_dir(sus)
            ctx = {"suspension": sus, "multimode_file": str(d / DESIGN_FILES["multimode"]),
                   "modal_file": str(d / DESIGN_FILES["modal"])}
            model = sus.model if model is None else model
    if model is None:
        model = build_quad_model()
    ctx.update({"model": model, "outdir": Path(outdir), "trials": int(trials), "seed": int(seed),
                "quick": bool(quick), "reference": load_paper_reference()})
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
