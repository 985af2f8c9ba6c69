"""Multi-mode damping design studies (paper Sec. VI): velocity sweep, law designs, gain states.

* :func:`velocity_sweep` -- Fig. 7: velocity damping of variable strength at M0 on the
  four x (L) modes; settling to 2 % at the test mass and the 1/e time of the slowest mode.
* :func:`design_channel` / :func:`design_all` -- one SISO channel per DOF and law: the
  paper's damping law followed by a low-pass of its generic type (complex pole pairs and
  complex zero pairs), gain and low-pass chosen by ``scipy.optimize`` for the shortest
  settling under ~30 deg phase margin at the top unity-gain crossing, a modulus margin
  (min |1 + L|) of 0.5 at every crossing and the Table I noise limit at 10 Hz. Design is
  done per channel on the DOF's symmetry-family plant (as the paper does), with the
  partner loop of a coupled family (L/P, T/R) closed; every design is then checked with
  all six loops closed at once on the full model (:func:`evaluate_mimo`).
* :func:`write_design` -- saves designs to ``config/multimode_design.yaml`` (below the
  marker line, keeping the hand-written inputs), which :mod:`quad_damping.control.multimode` loads.
* :func:`damped_multipliers` -- the per-DOF gain multipliers of the low-noise 'damped'
  gain state.

The filter modules and the channel evaluator live in
:mod:`quad_damping.design.multimode_channels`, the Table II report in
:mod:`quad_damping.design.multimode_tables` (:func:`multimode_report`) and Figs. 7-9 in
:mod:`quad_damping.design.multimode_plots` (:func:`plot_velocity_sweep`,
:func:`plot_open_loops`, :func:`plot_noise`); their public names are importable from here
too. The ``quad-design`` subcommands are in :mod:`quad_damping.design.multimode_cli`.
"""

import math
import os
import threading
import time
from pathlib import Path

import numpy as np
import scipy.optimize as opt
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.paths import config_path

from quad_damping.design import analysis as an
from quad_damping.design.multimode_channels import (
    GENERIC_LP_VARIANT, PARTNER, _Channel, _clean, _closed_dict, _inner_closed, _model, _r,
    evaluate_channel, evaluate_mimo, law_module, load_inputs, lowpass_module, velocity_module)
from quad_damping.design.multimode_plots import plot_noise, plot_open_loops, plot_velocity_sweep
from quad_damping.design.multimode_tables import multimode_report
from quad_damping.design.numerics import single_threaded_blas
from quad_damping.control.filters import Cascade
from quad_damping.control import DESIGN_FILE, MULTIMODE_LAWS, entry_cascade, load_design

__all__ = [
    "load_inputs", "law_module", "lowpass_module", "velocity_module", "velocity_sweep",
    "velocity_design", "design_channel", "design_all", "evaluate_channel", "evaluate_mimo",
    "write_design", "multimode_report", "plot_velocity_sweep", "plot_open_loops",
    "plot_noise", "damped_multipliers", "GENERATED_MARKER", "GENERIC_LP_VARIANT",
]

GENERATED_MARKER = "# ---- generated below this line by: quad-design multimode --dof all --write (do not edit) ----"


# ------------------------------------------------------------------ velocity sweep (Fig. 7)

def _velocity_point(plant, vel, c, t_end, dt, level):
    cl = an.siso_closed_loop(plant, Cascade([vel]), c)
    met = an.impulse_metrics(cl, 1, 0, t_end=t_end, dt=dt, level=level)
    p = cl.poles()
    # per-mode settling of the plant's oscillatory modes: ln(1/level) / sigma (Fig. 7)
    osc = p[(p.imag > 1e-6)]
    osc = osc[np.argsort(osc.imag)]
    # the controller's own real pole (w_p) is not a suspension mode
    mode_ts = [float(math.log(1.0 / level) / -x.real) if x.real < 0 else math.inf for x in osc]
    return {"damping_kg_per_s": float(c), "settling_time_s": met["settling_time_s"],
            "decay_time_s": met["decay_time_s"], "mode_frequencies_hz": [float(abs(x) / (2 * math.pi)) for x in osc],
            "mode_settling_times_s": mode_ts}


def velocity_design(model, dof, inputs=None, chain=False):
    """Sweep the velocity-damping coefficient for one DOF and find the optimum.

    Parameters
    ----------
    model : SuspensionModel
    dof : str
    inputs : dict, optional
    chain : bool
        True: the ``dof`` coordinates alone (the paper's Fig. 7 model); False: the DOF's
        symmetry-family plant.

    Returns
    -------
    dict
        ``optimum`` (the point of shortest settling, refined on a dense grid between
        the neighbours of the best sweep point) and ``sweep`` (list of points).
    """
    inputs = inputs or load_inputs()
    v = inputs["velocity"]
    level = float(inputs["targets"]["settle_level"])
    plant = an.chain_plant(model, dof) if chain else an.dof_plant(model, dof, reduce="family")
    vel = velocity_module(inputs)
    cs = np.geomspace(float(v["sweep_min"]), float(v["sweep_max"]), int(v["sweep_points"]))
    sweep = [_velocity_point(plant, vel, c, float(v["t_end_s"]), float(v["dt_s"]), level) for c in cs]
    ts = np.array([p["settling_time_s"] for p in sweep])
    k = int(np.argmin(ts))
    lo, hi = cs[max(k - 1, 0)], cs[min(k + 1, len(cs) - 1)]

    # the settling time jumps where a peak of the response crosses the 2 % line, so the
    # optimum is refined on a dense local grid (not by a derivative-based search)
    fine = [_velocity_point(plant, vel, c, float(v["t_end_s"]), float(v["dt_s"]), level)
            for c in np.geomspace(lo, hi, int(v.get("refine_points", 41)))]
    best = min(fine + [sweep[k]], key=lambda p: p["settling_time_s"])
    return {"optimum": best, "sweep": sweep}


def velocity_sweep(model=None, inputs=None):
    """The Fig. 7 study on the L modes, with the paper's numbers and the differences.

    Returns
    -------
    dict
        ``{"optimum": {"damping_kg_per_s", "settling_time_s", "decay_time_s", ...},
        "sweep": [...], "full_model_optimum": {...}, "paper": {...}, "difference": str}``;
        the optimum is that of the 4-mass longitudinal chain (the paper's model),
        ``full_model_optimum`` that of the L/P family plant.
    """
    model = _model(model)
    inputs = inputs or load_inputs()
    chain = velocity_design(model, "L", inputs, chain=True)
    full = velocity_design(model, "L", inputs, chain=False)
    paper = inputs["paper"]
    o = chain["optimum"]
    diff = (
        f"settling {o['settling_time_s']:.1f} s vs paper {paper['velocity_settling_time_s']} s "
        f"({100 * (o['settling_time_s'] / paper['velocity_settling_time_s'] - 1):+.0f} %), 1/e decay "
        f"{o['decay_time_s']:.2f} s vs {paper['velocity_decay_time_s']} s "
        f"({100 * (o['decay_time_s'] / paper['velocity_decay_time_s'] - 1):+.0f} %), at "
        f"{o['damping_kg_per_s']:.0f} kg/s (force = -c v at M0) vs the quoted "
        f"{paper['velocity_damping_kg_per_s']} kg/s: the paper's unit of damping strength "
        "evidently differs (a factor ~{:.0f}); the public 2005 parameter set is not the "
        "production suspension the paper modelled. With the L/P coupling kept (full "
        "family plant) the optimum settles in {:.1f} s.".format(
            o["damping_kg_per_s"] / paper["velocity_damping_kg_per_s"],
            full["optimum"]["settling_time_s"]))
    return {"optimum": o, "sweep": chain["sweep"], "full_model_optimum": full["optimum"],
            "paper": {"settling_time_s": paper["velocity_settling_time_s"],
                      "decay_time_s": paper["velocity_decay_time_s"],
                      "damping_kg_per_s": paper["velocity_damping_kg_per_s"]},
            "difference": diff}


# ---------------------------------------------------------------- multi-mode channel design

def _lp_from_x(inputs, stages, x, max_pole_hz):
    alpha, beta, gamma = (math.exp(v) for v in x)
    top = max(f for f, _ in (list(inputs["paper_lowpass"]["poles"]) + list(inputs["paper_lowpass"].get("extra_poles", [])))[:stages])
    alpha = min(max(alpha, 0.2), max_pole_hz / top)
    beta = min(max(beta, 0.3), 3.0)
    gamma = min(max(gamma, 0.2), 4.0)
    return lowpass_module(inputs, stages, alpha, beta, gamma), (alpha, beta, gamma)


def design_channel(model, law, dof, inputs=None, noise_asd_10=None, channel=None, warm=None,
                   paper_lowpass=True):
    """Design one law's channel for one DOF.

    Gain and low-pass minimise the settling time with penalties for a phase margin
    below the target, a modulus margin below its target and noise above the limit
    (module docstring). Yaw with the interrupted law keeps the paper's own low-pass and
    optimises only the gain.

    Parameters
    ----------
    warm : dict, optional
        A previous design of this channel (``gain``, ``stages``, ``scales``): the search
        is a local one from it (no scans), as in the second pass of :func:`design_all`.
    paper_lowpass : bool
        False: optimise the low-pass of yaw/interrupted too (the generic low-pass of
        the other laws), for a like-for-like comparison of the four laws.

    Returns
    -------
    dict
        ``gain``, ``modules`` (law, lowpass as dicts), ``metrics`` (SISO design metrics),
        ``stages``, ``scales`` ``[alpha, beta, gamma]``.
    """
    model = _model(model)
    inputs = inputs or load_inputs()
    if noise_asd_10 is None:
        fn = float(inputs["targets"]["noise_frequency_hz"])
        noise_asd_10 = an.euler_sensor_noise_asd([fn])[DOFS.index(dof), 0]
    ch = channel or _Channel(model, dof, inputs, noise_asd_10)
    lawm = law_module(inputs, law)
    o = inputs["optimiser"]
    max_pole = float(o["max_pole_hz"])
    gains = np.geomspace(1e-2, 1e5, int(o["gain_scan_points"]))

    def run(stages, fixed_lp=False, grid=None, start=None):
        def lp_of(x):
            if fixed_lp:
                return lowpass_module(inputs, 3), (1.0, 1.0, 1.0)
            return _lp_from_x(inputs, stages, x, max_pole)

        # coarse scan of gain x pole-frequency scale for deterministic start points
        starts = []
        if start is not None:
            # warm start (a previous stage count or a previous pass): no scan
            x3 = np.asarray(start[1:], float)
            c0 = Cascade([lawm, lp_of(x3)[0]])
            starts.append((ch.cost(ch.evaluate(c0, math.exp(start[0]), full=False)), float(start[0]), x3))
        for la in ([] if start is not None else [0.0] if fixed_lp
                   else [math.log(a) for a in o.get("start_pole_scales", [1.0])]):
            c0 = Cascade([lawm, lp_of(np.array([la, 0.0, 0.0]))[0]])
            # the 10 Hz noise grows in proportion to the gain (loop gain << 1 there), so
            # the gain that just meets the limit is known in closed form: try it and a
            # few fractions of it besides the coarse log scan
            g_noise = ch.noise_limited_gain(c0)
            extra = [g_noise * x for x in (1.0, 0.6, 0.35, 0.2)] if math.isfinite(g_noise) else []
            best_la = (math.inf, 0.0, la)
            for g in list(gains) + extra:
                cst = ch.cost(ch.evaluate(c0, g, full=False))
                if cst < best_la[0]:
                    best_la = (cst, math.log(g), la)
            starts.append(best_la)
        if grid is not None:
            # rescue scan: every (pole scale, zero scale, Q scale) of the grid at the
            # noise-limited gain and fractions of it
            for a, b, q in grid:
                x3 = np.log([a, b, q])
                c0 = Cascade([lawm, lp_of(x3)[0]])
                g_noise = ch.noise_limited_gain(c0)
                if not math.isfinite(g_noise):
                    continue
                for frac in (1.0, 0.5, 0.25, 0.1):
                    cst = ch.cost(ch.evaluate(c0, g_noise * frac, full=False))
                    starts.append((cst, math.log(g_noise * frac), x3))
        starts.sort(key=lambda t: t[0])
        results = []
        for cst0, g0, la0 in starts[: 1 if (fixed_lp or start is not None) else int(o.get("starts", 2))]:
            x3 = np.atleast_1d(la0)
            x3 = np.array([x3[0], 0.0, 0.0]) if len(x3) == 1 else x3
            c0 = Cascade([lawm, lp_of(x3)[0]])
            if fixed_lp:
                res = opt.minimize_scalar(lambda lg: ch.cost(ch.evaluate(c0, math.exp(lg), full=False)),
                                          bounds=(g0 - 1.2, g0 + 1.2), method="bounded",
                                          options={"xatol": 1e-3})
                x = np.array([res.x, 0.0, 0.0, 0.0])
            else:
                def f(x):
                    lp, _ = lp_of(x[1:])
                    return ch.cost(ch.evaluate(Cascade([lawm, lp]), math.exp(x[0]), full=False))
                x0 = np.concatenate([[g0], x3])
                simplex = np.vstack([x0] + [x0 + d for d in np.diag([0.5, 0.15, 0.1, 0.3])])
                res = opt.minimize(f, x0, method="Nelder-Mead",
                                   options={"maxfev": int(o["max_evaluations"]), "xatol": 1e-3,
                                            "fatol": 1e-3, "initial_simplex": simplex})
                x = res.x
            lp, scales = lp_of(x[1:])
            gain = _r(math.exp(x[0]))
            casc = Cascade([lawm, lp])
            met = ch.evaluate(casc, gain)
            results.append({"gain": gain, "lp": lp, "scales": [_r(s) for s in scales],
                            "stages": stages, "metrics": met, "cost": ch.cost(met),
                            "x": np.concatenate([[math.log(gain)], np.log(scales)])})
        return min(results, key=lambda r: r["cost"])

    if law == "interrupted" and dof == "Y" and paper_lowpass:
        best = run(3, fixed_lp=True)
    elif warm is not None:
        x0 = np.concatenate([[math.log(float(warm["gain"]))], np.log(warm["scales"])])
        best = run(int(warm["stages"]), start=x0)
    else:
        best = None
        for st in o["stages"]:
            # the first stage count gets the scans; each further stage starts from the
            # best filter so far (same parametrisation: scales of the paper's pattern)
            r = run(int(st), start=None if best is None else best["x"])
            if best is not None and r["cost"] > (1.0 - float(o["stage_gain"])) * best["cost"]:
                break   # one more stage does not pay: keep the simpler filter
            best = r
        ts = best["metrics"]["settling_time_s"]
        rescue = o.get("rescue")
        if rescue and not (math.isfinite(ts) and ts < 0.9 * ch.t[-1]):
            # no settling within the horizon: wider deterministic scan of the low-pass,
            # at the stage count found above
            grid = [(a, b, q) for a in rescue["pole_scales"] for b in rescue["zero_scales"]
                    for q in rescue["q_scales"]]
            r = run(int(best["stages"]), grid=grid)
            if r["cost"] < best["cost"]:
                best = r
    return {"gain": best["gain"], "modules": [lawm.to_dict(), best["lp"].to_dict()],
            "stages": best["stages"], "scales": best["scales"], "metrics": _clean(best["metrics"])}


def design_all(model=None, dofs=DOFS, laws=MULTIMODE_LAWS, inputs=None, velocity=True,
               workers=None, suspension=None, saved=None, executor=None):
    """Design every requested law for every requested DOF (plus the velocity law).

    Inside the coupled families (L/P, T/R) each channel is designed with its partner
    loop closed: the first pass closes the partner with its velocity-damping optimum
    (a stand-in that only removes the partner's undamped modes from the settling
    metric), the second pass re-optimises each channel locally with the partner's
    multi-mode design of the same law closed (L, T, then P with the new L, R with the
    new T). The result depends only on the inputs, not on earlier saved designs,
    except that a partner outside ``dofs`` is taken from the saved file.

    Parameters
    ----------
    workers : int, optional
        Processes over which the independent jobs (per law: L/P, T/R, V, Y; and the
        velocity law) are spread (default: the number of CPUs; 1 runs everything in
        this process). The designs do not depend on it.
    suspension : str or path, optional
        A suspension (:func:`quad_plant_sim.suspension.load`): its model (unless
        ``model`` is given) and its OSEM layout's sensing matrix for the sensor noise;
        the worker processes load it by name. Default: the nominal quad.
    saved : dict, optional
        ``{law: {dof: design}}`` to take a partner outside ``dofs`` from (default the
        saved file).
    executor : concurrent.futures.Executor, optional
        Run the jobs on this pool (shared with other work, e.g. the bundle's modal
        design) instead of one of ``workers`` processes.

    Returns
    -------
    dict
        ``{law: {dof: design}}`` including ``'velocity'`` if requested.
    """
    sus_ref = None if suspension is None else str(_suspension(suspension).path)
    if model is None and sus_ref is not None:
        model = _suspension(sus_ref).model
    model = _model(model)
    inputs = inputs or load_inputs()
    if saved is None:
        try:
            saved = load_design().get("designs") or {}
        except Exception:  # noqa: BLE001 - no saved designs yet
            saved = {}
    # velocity optima: the first-pass partner stand-ins now (the multi-mode jobs need
    # them), the other DOFs' Fig. 7 laws as one more job
    stand_ins = [d for d in DOFS if d in {PARTNER[x] for x in ("L", "T") if x in dofs}]
    if executor is not None and len(stand_ins) > 1:
        # a shared pool: the other stand-ins there while this process designs the first
        futs = [executor.submit(_design_law_job, ("velocity", [d], inputs, {}, {}, sus_ref))
                for d in stand_ins[1:]]
        vel_designs = _velocity_designs(model, stand_ins[:1], inputs)
        for f in futs:
            vel_designs.update(f.result())
        vel_designs = {d: vel_designs[d] for d in stand_ins}
    else:
        vel_designs = _velocity_designs(model, stand_ins, inputs)
    # independent jobs: per law, each coupled family (L/P, T/R) and each single DOF;
    # the families (two passes) first, so the workers finish together
    jobs = []
    for g in (("L", "P"), ("T", "R"), ("V",), ("Y",)):
        sub = [d for d in g if d in dofs]
        if sub:
            jobs += [(law, sub, inputs, dict(saved.get(law, {})), vel_designs, sus_ref)
                     for law in laws]
    rest = [d for d in DOFS if velocity and d in dofs and d not in vel_designs]
    if rest:
        jobs.append(("velocity", rest, inputs, {}, {}, sus_ref))
    n = len(jobs) if workers is None else int(workers)
    n = max(1, min(n, len(jobs), os.cpu_count() or 1))
    if executor is not None:
        results = list(executor.map(_design_law_job, jobs))
    elif n > 1:
        import concurrent.futures as cf
        import multiprocessing as mp
        # fork starts a worker at once (spawn re-imports scipy & co), but is only safe
        # from a single-threaded process; otherwise a clean interpreter
        method = ("fork" if "fork" in mp.get_all_start_methods()
                  and threading.active_count() == 1 else "spawn")
        with cf.ProcessPoolExecutor(n, mp_context=mp.get_context(method)) as ex:
            results = list(ex.map(_design_law_job, jobs))
    else:
        results = [_design_law(model, *job) for job in jobs]
    out = {}
    for job, res in zip(jobs, results):
        out.setdefault(job[0], {}).update(res)
    vel_all = dict(vel_designs, **out.pop("velocity", {}))
    variant = out.get("interrupted", {}).pop(GENERIC_LP_VARIANT, None)
    out = {law: {d: out[law][d] for d in DOFS if d in out[law]} for law in out}
    if variant is not None:
        out[GENERIC_LP_VARIANT] = {"Y": variant}
    if velocity:
        out["velocity"] = {d: vel_all[d] for d in DOFS if d in dofs}
    return out


def _suspension(ref):
    from quad_plant_sim import suspension as qsus
    return qsus.load(ref)


def _sensing(sus_ref):
    """The OSEM -> Euler matrix of a suspension (None: the nominal quad's)."""
    return None if sus_ref is None else _suspension(sus_ref).geometry.sensing_matrix()


def _design_law_job(job):
    sus_ref = job[-1]
    model = None if sus_ref is None else _suspension(sus_ref).model
    return _design_law(model, *job)


def _velocity_designs(model, dofs, inputs):
    """``{dof: design}`` of the velocity law at each DOF's Fig. 7 optimum."""
    vm = velocity_module(inputs)
    out = {}
    for d in dofs:
        o = velocity_design(model, d, inputs)["optimum"]
        out[d] = {"gain": _r(o["damping_kg_per_s"]), "modules": [vm.to_dict()],
                  "metrics": _clean({"settling_time_s": o["settling_time_s"],
                                     "decay_time_s": o["decay_time_s"]})}
    return out


def _design_law(model, law, dofs, inputs, saved_law, vel_designs, sus_ref=None):
    """One law's channels for ``dofs`` (see :func:`design_all`); ``{dof: design}``."""
    # thousands of small (< 50 x 50) eigenproblems: threaded BLAS only adds contention
    with single_threaded_blas():
        if law == "velocity":
            return _velocity_designs(_model(model), dofs, inputs)
        return _design_law_1(_model(model), law, dofs, inputs, saved_law, vel_designs,
                             _sensing(sus_ref))


def _design_law_1(model, law, dofs, inputs, saved_law, vel_designs, sensing=None):
    fn = float(inputs["targets"]["noise_frequency_hz"])
    noise = an.euler_sensor_noise_asd([fn], sensing=sensing)[:, 0]
    out = {}

    def partner_of(dof):
        e = PARTNER.get(dof)
        if e is None:
            return None
        if e not in dofs:
            de = saved_law.get(e)       # partner not being designed: the saved one
        elif e in out:
            de = out[e]                 # P sees this run's L, R this run's T; pass 2 all
        else:
            de = vel_designs.get(e)     # first pass of L and T: velocity stand-in
        return _closed_dict(e, de)

    def one(dof, warm=None):
        i = DOFS.index(dof)
        ch = _Channel(model, dof, inputs, noise[i], closed=partner_of(dof))
        return design_channel(model, law, dof, inputs, noise[i], ch, warm=warm)

    for dof in [d for d in ("V", "Y", "L", "T", "P", "R") if d in dofs]:
        out[dof] = one(dof)
    passes = int(inputs["optimiser"].get("coupled_passes", 2))
    coupled = [d for d in ("L", "T", "P", "R") if d in dofs]
    for _ in range(passes - 1):
        for dof in coupled:
            out[dof] = one(dof, warm=out[dof])
    if law == "interrupted" and "Y" in dofs:
        i = DOFS.index("Y")
        out[GENERIC_LP_VARIANT] = design_channel(
            model, law, "Y", inputs, noise[i], _Channel(model, "Y", inputs, noise[i]),
            paper_lowpass=False)
    def final_metrics():
        # the saved metrics are those of the final loop: partner closed with its final design
        for dof in coupled:
            i = DOFS.index(dof)
            ch = _Channel(model, dof, inputs, noise[i], closed=partner_of(dof))
            out[dof]["metrics"] = _clean(ch.evaluate(*entry_cascade(out[dof])))

    final_metrics()
    # A channel optimised against its partner's earlier design may be unstable with the
    # partner's final one (seen on a double: L stable with pass 1's P, unstable with pass
    # 2's). Then that family is designed again from scratch (scans and all), its channels
    # in turn with the partner's latest design closed, until its final loops are stable
    # (at most `stability_passes` times). Families whose final loops are stable (every
    # family of the quad) are untouched.
    for _ in range(int(inputs["optimiser"].get("stability_passes", 2))):
        bad = {d for d in coupled if not out[d]["metrics"].get("stable", False)}
        bad |= {PARTNER[d] for d in bad if PARTNER[d] in coupled}
        if not bad:
            break
        for dof in [d for d in coupled if d in bad]:
            out[dof] = one(dof)
        final_metrics()
    return out


# ------------------------------------------------------------------------------- file I/O

def write_design(designs, path=None, provenance="quad-design multimode --dof all --write"):
    """Write ``designs`` below the marker of the design file, keeping the inputs section.

    Returns
    -------
    pathlib.Path
    """
    p = Path(config_path(path or DESIGN_FILE))
    text = p.read_text()
    if GENERATED_MARKER in text:
        head = text[: text.index(GENERATED_MARKER)]
    else:
        head = text if text.endswith("\n") else text + "\n"
    body = {"generated_by": provenance,
            "generated_utc": time.strftime("%Y-%m-%d", time.gmtime()),
            "designs": designs}
    note = ("# gain: N/m (L, T, V) or N m/rad (R, P, Y); velocity: N s/m or N m s/rad. Roots in Hz or\n"
            "# [Hz, Q]. metrics: design-time SISO values on the family plant (settling and decay in\n"
            "# s, phase margin in deg, noise in m or rad /sqrt(Hz) at 10 Hz); scales = low-pass\n"
            "# [pole-frequency, zero-frequency, pole-Q] factors on the paper's pattern.\n")
    p.write_text(head + GENERATED_MARKER + "\n" + note
                 + yaml.safe_dump(body, sort_keys=False, default_flow_style=None, width=100))
    return p


# --------------------------------------------------------------------- gain-state analysis

DAMPED_GRID = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3)


def damped_multipliers(model=None, designs=None, slowdown=1.25, grid=DAMPED_GRID,
                       sensing=None):
    """Per-DOF gain multipliers of the low-noise 'damped' state.

    Rule: for each DOF the smallest multiplier of ``grid`` for which every law whose
    nominal design settles at all keeps its (SISO, family-plant) settling time within
    ``slowdown`` x its nominal value. The 10 Hz noise falls in proportion to the
    multiplier (the loop gain there is far below 1).

    sensing : (6, 6), optional
        OSEM -> Euler matrix for the reported noise (default the nominal quad's).

    Returns
    -------
    dict
        ``{dof: {'multiplier', 'noise_reduction', 'worst_slowdown'}}``.
    """
    model = _model(model)
    d = load_design(designs)
    inputs, des = d["design_inputs"], d["designs"]
    fn = float(inputs["targets"]["noise_frequency_hz"])
    noise = an.euler_sensor_noise_asd([fn], sensing=sensing)[:, 0]
    out = {}
    for dof in DOFS:
        allowed = []
        for law in MULTIMODE_LAWS:
            e = des[law][dof]
            c = entry_cascade(e)[0]
            ch = _Channel(model, dof, inputs, noise[DOFS.index(dof)], closed=_inner_closed(des[law], dof))
            base = ch.evaluate(c, e["gain"])["settling_time_s"]
            if not math.isfinite(base):
                continue
            ok = 1.0
            worst = 1.0
            for m in grid:
                ts = ch.evaluate(c, e["gain"] * m)["settling_time_s"]
                if ts <= slowdown * base:
                    ok, worst = m, ts / base
                else:
                    break
            allowed.append((ok, worst))
        m = max(a[0] for a in allowed) if allowed else 1.0
        out[dof] = {"multiplier": m, "noise_reduction": m,
                    "worst_slowdown": max((a[1] for a in allowed if a[0] == m), default=1.0)}
    return out
