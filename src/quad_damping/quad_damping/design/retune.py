"""Measure, fit and re-tune: the robustness study's cure (``quad-design robustness --retune``).

For each of the paper's perturbed plants (the same draws as the parameter-variation test
of :mod:`quad_damping.design.robustness`), the commissioning a lab would do is run
offline with the suite's own code:

1. **campaign** -- :func:`quad_damping.ident.campaign.plan_campaign` on the *nominal*
   model (what a lab knows before it measures), run by
   :func:`quad_damping.ident.campaign.run_offline` on a
   :class:`~quad_plant_sim.simulator.PlantSimulator` of the *true* perturbed plant with
   OSEM noise and ground motion on, the measuring law in the loop and the drive limited
   as the node limits it;
2. **transfer functions** -- :func:`quad_damping.ident.campaign.frf_from_records` (period
   averaged spectra, G = Y U^-1 per line from the total drive);
3. **fit** -- :func:`quad_plant_sim.fit.fit_frf` of the suspension's fit parameters;
4. **re-design** -- :func:`quad_damping.control.modal.design_modal` of the fitted model
   (the same design inputs as the nominal);
5. **judge** on the true plant: the continuous closed loop's poles (unstable when a pole
   has ``Re s > STABILITY_TOL``), the slowest 1/e time of the poles below the damping
   cutoff, and the identified damped modes against the true plant's.

Trials run in parallel worker processes (one BLAS thread each).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from quad_damping.design.numerics import single_threaded_blas
from quad_damping.design.robustness import STABILITY_TOL, closed_loop_poles, trial_rngs

__all__ = ["retune_trial", "run_retune", "slowest_decay_s", "summary", "plot_modes"]


def slowest_decay_s(poles, below_hz):
    """Slowest 1/e time [s] of the poles whose frequency is below ``below_hz``.

    Parameters
    ----------
    poles : ndarray of complex
        Continuous closed-loop poles [1/s].
    below_hz : float or None

    Returns
    -------
    float
        ``inf`` for a pole on or right of the axis.
    """
    p = np.asarray(poles)
    f = np.abs(p.imag) / (2 * np.pi)
    sel = f < (below_hz if below_hz is not None else np.inf)
    # real poles of the controller's own states count too: they decay the same way
    re = p.real[sel]
    if np.any(re >= 0):
        return math.inf
    return float(np.max(-1.0 / re))


def _damped(freqs, n):
    return np.sort(np.asarray(freqs, dtype=float))[:n]


def retune_trial(job):
    """One trial: campaign on the true plant, fit, re-design, judge.

    Parameters
    ----------
    job : dict
        ``index``, ``rng`` (the draw's numpy Generator), ``suspension`` (path),
        ``fs``, ``campaign`` (keyword arguments of ``plan_campaign``), ``noise_seed``,
        ``output_limit_n``.

    Returns
    -------
    dict
        ``index``, ``unstable_nominal``, ``unstable_retuned``, ``decay_time_s`` (retuned,
        on the true plant), ``mode_error_rel`` (per damped mode), ``campaign_s``,
        ``fit`` (the fit's JSON), ``poles_retuned``, ``poles_nominal``, ``elapsed_s``.
    """
    from quad_plant_sim import suspension as qsus
    from quad_plant_sim.fit import fit_frf
    from quad_plant_sim.simulator import PlantSimulator
    from quad_damping.control import modal
    from quad_damping.control.registry import make_controller
    from quad_damping.ident.campaign import frf_from_records, plan_campaign, run_offline
    t0 = time.perf_counter()
    with single_threaded_blas():
        sus = qsus.load(job["suspension"])
        fs = float(job["fs"])
        nominal = sus.model
        true = nominal.perturbed(job["rng"])
        geo = sus.geometry
        cfg = job.get("modal_cfg")
        nominal_design = modal.design_modal(nominal, cfg)
        p_nom = closed_loop_poles(true, nominal_design.closed_controller_ss())
        plan = plan_campaign(sus, fs=fs, **job.get("campaign", {}))
        plant = PlantSimulator(true, geo, fs, seed=int(job["noise_seed"]))
        law = make_controller(plan.law, fs)
        S = geo.sensing_matrix(np.zeros((6, 6)))
        A = geo.actuation_matrix(np.zeros((6, 6)))
        T = geo.euler_to_osem()
        t1 = time.perf_counter()
        records = run_offline(plan, plant, law, A, S, T.T, output_limit_n=job["output_limit_n"])
        t_sim = time.perf_counter() - t1
        frf = frf_from_records(records, fs)
        t2 = time.perf_counter()
        fit = fit_frf(sus, frf.freqs_hz, frf.G, std=frf.std, coherence=frf.coherence, fs=fs)
        t_fit = time.perf_counter() - t2
        fitted = fit.model if fit.model is not None else nominal.adjusted(fit.adjustments)
        design = modal.design_modal(fitted, cfg)
        p_re = closed_loop_poles(true, design.closed_controller_ss())
        n = sus.damped_modes()
        f_true = _damped(true.frequencies_hz(), n)
        f_fit = _damped(fitted.frequencies_hz(), n)
    return {"index": int(job["index"]),
            "unstable_nominal": bool(p_nom.real.max() > STABILITY_TOL),
            "unstable_retuned": bool(p_re.real.max() > STABILITY_TOL),
            "max_real_retuned": float(p_re.real.max()),
            "decay_time_s": slowest_decay_s(p_re, sus.damped_below_hz),
            "decay_time_nominal_s": slowest_decay_s(p_nom, sus.damped_below_hz),
            "mode_error_rel": (np.abs(f_fit - f_true) / f_true).tolist(),
            "f_true_hz": f_true.tolist(), "f_fit_hz": f_fit.tolist(),
            "campaign_s": float(plan.duration_s), "clipped": int(sum(r["clipped"] for r in records)),
            "fit": fit.to_dict(), "sim_s": t_sim, "fit_s": t_fit,
            "poles_retuned": p_re, "poles_nominal": p_nom,
            "elapsed_s": time.perf_counter() - t0}


def _pool(workers):
    import concurrent.futures as cf
    import multiprocessing as mp
    import threading
    n = min((os.cpu_count() or 1) if workers is None else int(workers), os.cpu_count() or 1)
    if n < 2:
        return None
    method = ("fork" if "fork" in mp.get_all_start_methods()
              and threading.active_count() == 1 else "spawn")
    return cf.ProcessPoolExecutor(n, mp_context=mp.get_context(method))


def run_retune(trials=100, seed=0, suspension="quad_aligo.yaml", fs=256.0, campaign=None,
               workers=None, output_limit_n=0.1, progress=None, modal_cfg=None):
    """The re-tune study over ``trials`` perturbed plants.

    Parameters
    ----------
    trials, seed : int
        The same draws as :func:`quad_damping.design.robustness.run_study`'s
        parameter-variation test (``trial_rngs(seed, trials, 0)``).
    suspension : str
    fs : float
        Sample rate of the campaign and the measuring law [Hz].
    campaign : dict, optional
        Keyword arguments of :func:`~quad_damping.ident.campaign.plan_campaign`.
    workers : int, optional
        Worker processes (default the CPU count).
    output_limit_n : float
        The node's coil limit [N] (config/suite_params.yaml).
    progress : callable, optional
        Called with each finished trial's result.
    modal_cfg : dict, optional
        Modal design inputs (default the shipped ones).

    Returns
    -------
    dict
        ``trials`` (list of per-trial results, in order), ``elapsed_s``, ``workers``.
    """
    t0 = time.perf_counter()
    jobs = [{"index": i, "rng": r, "suspension": suspension, "fs": fs,
             "campaign": dict(campaign or {}), "noise_seed": int(seed) * 100003 + i,
             "output_limit_n": output_limit_n, "modal_cfg": modal_cfg}
            for i, r in enumerate(trial_rngs(seed, trials, 0))]
    pool = _pool(workers)
    results = []
    if pool is None:
        for j in jobs:
            results.append(retune_trial(j))
            if progress:
                progress(results[-1])
        nw = 1
    else:
        with pool:
            futs = [pool.submit(retune_trial, j) for j in jobs]
            for f in futs:
                results.append(f.result())
                if progress:
                    progress(results[-1])
        nw = pool._max_workers
    results.sort(key=lambda r: r["index"])
    return {"trials": results, "elapsed_s": time.perf_counter() - t0, "workers": nw}


def summary(res):
    """The ``parameter_variation.modal_retuned`` JSON object and the before/after counts."""
    tr = res["trials"]
    err = np.array([max(t["mode_error_rel"]) for t in tr])
    all_err = np.concatenate([np.asarray(t["mode_error_rel"]) for t in tr])
    return {"modal_retuned": {
        "unstable": int(sum(t["unstable_retuned"] for t in tr)), "trials": len(tr),
        "decay_time_s_max": float(max(t["decay_time_s"] for t in tr)),
        "mode_error_max_rel": float(err.max()),
        "mode_error_median_rel": float(np.median(all_err)),
        "campaign_s": float(max(t["campaign_s"] for t in tr)),
        "fit_s_max": float(max(t["fit_s"] for t in tr)),
        "clipped_samples": int(sum(t["clipped"] for t in tr)),
        "elapsed_s": float(res["elapsed_s"]), "workers": int(res["workers"])},
        "modal_nominal": {"unstable": int(sum(t["unstable_nominal"] for t in tr)),
                          "trials": len(tr)}}


def plot_modes(path, res):
    """Identified against true damped-mode frequencies, every trial (relative error)."""
    from quad_damping.design.plotting import pyplot
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for t in res["trials"]:
        ax.semilogy(t["f_true_hz"], np.maximum(t["mode_error_rel"], 1e-9), "k.", ms=2, alpha=0.5)
    ax.axhline(2e-3, color="tab:orange", lw=0.8, label="0.2 %")
    ax.axhline(1e-2, color="tab:red", lw=0.8, label="1 %")
    ax.set_xlabel("true mode frequency [Hz]")
    ax.set_ylabel("|identified - true| / true")
    ax.set_title(f"identified vs true damped modes, {len(res['trials'])} plants", fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
