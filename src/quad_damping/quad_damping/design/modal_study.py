"""Modal-damping design study: closed loops, the R sweep of Eqs. (12)-(13), figures, CLI.

The closed loop is continuous time (:mod:`quad_damping.design.statespace`): the plant
``M x'' + C x' + K x = F + G x_sp`` (all stages, all DOFs) with the continuous modal
controller of :class:`quad_damping.control.modal.ModalDesign` (the node runs its exact
ZOH / bilinear discretisation, whose poles at the node's rates match these to well below
the margins that matter here).

Per family, for each trial ``R``:

- ``Ts`` -- the stage-4 (test-mass) 1/e decay time after a unit impulse at the Euler
  sensor input of each of the family's DOFs, observed in the same DOF at the test mass
  (:func:`quad_damping.design.analysis.impulse_metrics`, the suite's common definition), the max
  over DOFs, divided by the 10 s goal;
- ``N`` -- the OSEM sensor-noise contribution to the test-mass ASD at 10 Hz, per DOF with
  a Table I limit, divided by that limit, the max over DOFs;
- ``J = Ts^2 + N^2`` (Eq. 12) and ``R_opt = argmin J`` (Eq. 13).

While one family is swept the others stay closed at their configured (or already
optimised) ``R``.
"""

from __future__ import annotations

import json
import os
import sys
import time

import numpy as np
import scipy.optimize

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim import noise as qnoise
from quad_plant_sim.osem import load_osem_geometry
from quad_damping.control import MULTIMODE_LAWS, modal
from quad_damping.design import robustness
from quad_damping.design.analysis import ClosedLoop, impulse_metrics
from quad_damping.design.numerics import jsonable as _jsonable, single_threaded_blas
from quad_damping.design.plotting import pyplot
from quad_damping.design.statespace import closed_loop, noise_asd, plant_ss

__all__ = [
    "plant_ss", "closed_loop", "analysis_loop", "noise_asd", "StudyContext",
    "evaluate", "sweep_family", "optimise_family", "design_families",
    "modal_loop_bode", "plot_loop_bode", "plot_sweep", "plot_spectrum",
    "add_subcommands", "run_modal", "run_robustness",
]

_TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------------------
# Study context: model, geometry, noise, limits
# --------------------------------------------------------------------------------------
class StudyContext:
    """What every evaluation needs, computed once.

    Parameters
    ----------
    model : suspension model (``M, K, C, G, dof_names``); default the config's
        ``suspension`` (the nominal quad).
    cfg : dict
        ``modal`` mapping of ``config/modal_design.yaml``; default that file.
    sensing : ndarray (6, 6), optional
        OSEM -> Euler matrix (default the nominal geometry's); sets how the six OSEM
        noises reach each Euler signal.
    osem_asd_at_f : float, optional
        OSEM sensor noise ASD at the evaluation frequency [m/sqrt(Hz)]; default
        ``quad_plant_sim.noise.osem_noise_asd``.
    """

    def __init__(self, model=None, cfg=None, sensing=None, osem_asd_at_f=None):
        self.cfg = modal.load_modal_config() if cfg is None else cfg
        if model is None:
            model = modal.model_of(self.cfg)
        self.model = model
        self.plant = plant_ss(model)
        self.stages = tuple(dict.fromkeys(n.split(".")[0] for n in model.dof_names))
        self.bottom = self.stages[-1]
        names = list(model.dof_names)
        self.bottom_index = np.array([names.index(f"{self.bottom}.{d}") for d in DOFS])
        if sensing is None:
            sensing = load_osem_geometry("quad_osems.yaml").sensing_matrix(np.zeros((6, 6)))
        self.sensing = np.asarray(sensing, float)
        st = self.cfg["study"]
        self.f_noise = float(st["noise_frequency_hz"])
        if osem_asd_at_f is None:
            osem_asd_at_f = float(np.asarray(qnoise.osem_noise_asd(np.array([self.f_noise])))[0])
        self.osem_asd = float(osem_asd_at_f)
        self.limits = {d: float(v) for d, v in st["limits_at_10hz"].items()}
        self.goal_s = float(st["decay_time_goal_s"])

    def family_dofs(self, family):
        """Euler DOF indices (0..5) of a configured family."""
        return [DOFS.index(d) for d in self.cfg["families"][family]["dofs"]]


def analysis_loop(cl, dof_names):
    """The closed loop as a :class:`quad_damping.design.analysis.ClosedLoop`.

    Inputs: Euler sensor noise ``n.L .. n.Y`` (added to the controller's Euler signals);
    outputs: every coordinate. This is the loop the multi-mode analysis uses, so both
    laws are measured with the same impulse metrics.
    """
    return ClosedLoop(cl["A"], cl["B_noise"], cl["C_pos"], [f"n.{d}" for d in DOFS],
                      list(dof_names))


def evaluate(design, ctx, family, gains=None):
    """Settling, decay and 10 Hz noise of one family's DOFs with all of ``design`` closed.

    Decay and settling times are those of :func:`quad_damping.design.analysis.impulse_metrics`
    (unit impulse at the Euler sensor input of the DOF, observed at the test mass in the
    same DOF: 2 % envelope settling time, and the 1/e time of the slowest pole carrying
    at least 2 % of the response). The 10 Hz noise is the test-mass ASD from the six
    independent OSEM noises through the sensing matrix and the whole loop (so the
    correlation of the Euler signals is kept).

    Returns
    -------
    dict
        ``decay_time_s``, ``settling_time_s``, ``noise_at_10hz`` per DOF name,
        ``settling_cost`` (Ts^2), ``noise_cost`` (N^2), ``cost``, ``stable``.
    """
    cl = closed_loop(ctx.plant, design.closed_controller_ss(gains))
    acl = analysis_loop(cl, ctx.model.dof_names)
    dofs = ctx.family_dofs(family)
    st = ctx.cfg["study"]
    names = [DOFS[d] for d in dofs]
    decay, settle = [], []
    acl.modal()                 # one eigen-decomposition serves poles and all responses
    stable = acl.stable()
    for d in dofs:
        met = impulse_metrics(acl, int(ctx.bottom_index[d]), d, t_end=float(st["horizon_s"]),
                              dt=float(st["dt_s"]))
        decay.append(met["decay_time_s"])
        settle.append(met["settling_time_s"])
    Cb = cl["C_pos"][ctx.bottom_index[dofs]]
    Bn = cl["B_noise"] @ ctx.sensing      # OSEM noise -> Euler signals -> controller
    asd = noise_asd(cl["A"], Bn, Cb, ctx.f_noise, np.full(6, ctx.osem_asd))
    Ts = np.max(decay) / ctx.goal_s
    lim = [(asd[i] / ctx.limits[n]) for i, n in enumerate(names) if n in ctx.limits]
    Nn = max(lim) if lim else 0.0
    cap = float(st.get("cost_cap", 1e3))
    sc = min(Ts ** 2, cap)
    nc = min(Nn ** 2, cap)
    return {
        "stable": bool(stable),
        "decay_time_s": {n: float(decay[i]) for i, n in enumerate(names)},
        "settling_time_s": {n: float(settle[i]) for i, n in enumerate(names)},
        "noise_at_10hz": {n: float(asd[i]) for i, n in enumerate(names)},
        "settling_cost": float(sc), "noise_cost": float(nc), "cost": float(sc + nc),
    }


def sweep_family(design, ctx, family, R_values):
    """Eq. (12) over a list of ``R`` (scalar, or one value for every channel of the family).

    Returns
    -------
    list of dict
        ``{"R", "settling_cost", "noise_cost", "cost"}`` per value.
    """
    out = []
    for R in R_values:
        d = design.with_R({family: R})
        ev = evaluate(d, ctx, family)
        out.append({"R": float(R) if np.ndim(R) == 0 else [float(r) for r in R],
                    "settling_cost": ev["settling_cost"], "noise_cost": ev["noise_cost"],
                    "cost": ev["cost"]})
    return out


def optimise_family(design, ctx, family, grid=None):
    """``R_opt = argmin J(R)`` (Eq. 13) for one family, others held.

    Scalar-channel families: a log grid (``study.R_grid``) refined by a bounded scalar
    search in ``log10 R``. Multi-channel families: a diagonal ``R`` -- the best common
    value on the grid, then a Nelder-Mead search over ``log10`` of each diagonal entry.

    Returns
    -------
    design : ModalDesign
        With the family's observer at ``R_opt``.
    result : dict
        ``R_opt`` (float or list), ``cost``, ``sweep`` (the grid), ``evaluation``.
    """
    st = ctx.cfg["study"]
    if grid is None:
        lo, hi, npts = st["R_grid"]
        grid = np.logspace(float(lo), float(hi), int(npts))
    grid = np.asarray(grid, float)
    if grid.ndim != 1 or grid.size < 3 or np.any(grid <= 0):
        raise ValueError("R grid must hold at least 3 positive values")
    sweep = sweep_family(design, ctx, family, grid)
    costs = np.array([s["cost"] for s in sweep])
    i = int(np.argmin(costs))
    nch = design.families[family].channels.size
    lg = np.log10(grid)

    def J(logR):
        return evaluate(design.with_R({family: 10.0 ** np.asarray(logR)}), ctx, family)["cost"]

    if nch == 1:
        a, b = lg[max(i - 1, 0)], lg[min(i + 1, grid.size - 1)]
        res = scipy.optimize.minimize_scalar(J, bounds=(a, b), method="bounded",
                                             options={"xatol": 0.02, "maxiter": 25})
        best = 10.0 ** res.x if res.fun <= costs[i] else grid[i]
    else:
        x0 = np.full(nch, lg[i])
        res = scipy.optimize.minimize(J, x0, method="Nelder-Mead",
                                      options={"xatol": 0.05, "fatol": 1e-3,
                                               "maxfev": int(st.get("max_evaluations", 80)),
                                               "initial_simplex": np.vstack([x0] + [x0 + 0.5 * e
                                                                            for e in np.eye(nch)])})
        best = 10.0 ** res.x if res.fun <= costs[i] else np.full(nch, grid[i])
    new = design.with_R({family: best})
    ev = evaluate(new, ctx, family)
    R_opt = float(best) if np.ndim(best) == 0 else [float(r) for r in np.atleast_1d(best)]
    return new, {"R_opt": R_opt, "cost": ev["cost"], "sweep": sweep, "evaluation": ev}


def design_families(ctx, families=None, design=None):
    """Optimise ``R`` family by family (each with the others closed at their current R).

    Returns
    -------
    design : ModalDesign
    results : dict family -> result of :func:`optimise_family`
    """
    design = modal.design_modal(ctx.model, ctx.cfg) if design is None else design
    names = list(design.families) if families is None else list(families)
    for f in names:
        if f not in design.families:
            raise ValueError(f"unknown family {f!r}; the model has {list(design.families)}")
    results = {}
    for f in names:
        design, results[f] = optimise_family(design, ctx, f)
    return design, results


def family_report(family, result, ctx):
    """The JSON record of one family (the schema of ``quad-design modal --json``)."""
    ev = result["evaluation"]
    dofs = list(ev["decay_time_s"])
    lim_dofs = [d for d in dofs if d in ctx.limits]
    worst_noise = max(lim_dofs, key=lambda d: ev["noise_at_10hz"][d] / ctx.limits[d]) if lim_dofs else None
    return {
        "family": family,
        "R_opt": result["R_opt"],
        "cost": result["cost"],
        "settling_time_s": max(ev["settling_time_s"].values()),
        "decay_time_s": max(ev["decay_time_s"].values()),
        "noise_at_10hz": ev["noise_at_10hz"][worst_noise] if worst_noise else None,
        "noise_limit_at_10hz": ctx.limits[worst_noise] if worst_noise else None,
        "per_dof": {"decay_time_s": ev["decay_time_s"], "settling_time_s": ev["settling_time_s"],
                    "noise_at_10hz": ev["noise_at_10hz"],
                    "noise_limit_at_10hz": {d: ctx.limits[d] for d in lim_dofs}},
        "meets_decay_goal": bool(max(ev["decay_time_s"].values()) <= ctx.goal_s),
        "meets_noise_limit": bool(all(ev["noise_at_10hz"][d] <= ctx.limits[d] for d in lim_dofs)),
        "sweep": [{k: s[k] for k in ("R", "settling_cost", "noise_cost", "cost")}
                  for s in result["sweep"]],
    }


# --------------------------------------------------------------------------------------
# Figures (matplotlib, Agg)
# --------------------------------------------------------------------------------------
def modal_loop_bode(f_mode, zeta, f_hz, shape=None, modal_mass=1.0, plant_q=1e6):
    """Loop gain of a single modal oscillator with its damping filter (Fig. 3).

    The oscillator has unit actuation efficiency and structural quality factor ``plant_q``.

    Returns
    -------
    L : ndarray of complex, shape like ``f_hz``
    k : float
        The filter gain for ``zeta``.
    """
    shape = shape or {}
    w0 = _TWO_PI * f_mode
    k = modal.mode_gain_for_damping(f_mode, modal_mass, modal_mass * w0 ** 2, 1.0, zeta, **shape)
    filt = modal.damping_filter_module(f_mode, k, **shape)
    s = 1j * _TWO_PI * np.asarray(f_hz, float)
    return filt.freqresp(f_hz) / (modal_mass * (s ** 2 + w0 / plant_q * s + w0 ** 2)), k


def plot_loop_bode(path, f_mode=1.0, zeta=0.1, shape=None):
    """Fig. 3: Bode plot of :func:`modal_loop_bode` for one mode, written to ``path``."""
    plt = pyplot()
    f = np.geomspace(0.05, 100, 2000)
    L, k = modal_loop_bode(f_mode, zeta, f, shape)
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(6, 5))
    a1.loglog(f, np.abs(L))
    a1.axhline(1.0, color="k", lw=0.5)
    a1.set_ylabel("|loop gain|")
    a1.set_title(f"{f_mode:g} Hz modal loop, k = {k:.4g} (closed-loop zeta {zeta:g})")
    a2.semilogx(f, np.degrees(np.unwrap(np.angle(L))))
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("frequency [Hz]")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_sweep(path, report):
    """Fig. 4: the cost terms of a family report against R, written to ``path``."""
    plt = pyplot()
    sw = report["sweep"]
    R = [s["R"] if np.ndim(s["R"]) == 0 else s["R"][0] for s in sw]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(R, [s["settling_cost"] for s in sw], label="settling Ts^2")
    ax.loglog(R, [s["noise_cost"] for s in sw], label="noise N^2")
    ax.loglog(R, [s["cost"] for s in sw], "k", label="J = Ts^2 + N^2")
    ax.axhline(1.0, color="grey", lw=0.5)
    ax.set_xlabel("R")
    ax.set_ylabel("cost")
    ax.set_title(f"family {report['family']}: R_opt = {report['R_opt']}, J = {report['cost']:.3g}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def spectrum_at_test_mass(design, ctx, dof="L", f_hz=None):
    """Test-mass ASD in ``dof`` from ground motion and from OSEM noise (Fig. 5).

    Returns
    -------
    dict of ndarray
        ``f``, ``ground``, ``sensor``, ``total``, ``sensor_noise`` (Euler signal ASD),
        ``requirement`` (nan outside 10-30 Hz).
    """
    f = np.geomspace(0.1, 30.0, 600) if f_hz is None else np.asarray(f_hz, float)
    cl = closed_loop(ctx.plant, design.closed_controller_ss())
    j = DOFS.index(dof)
    Cb = cl["C_pos"][ctx.bottom_index[[j]]]
    osem = np.asarray(qnoise.osem_noise_asd(f), float)
    sp = np.asarray(qnoise.suspoint_asd(f, dof), float)
    Bn = cl["B_noise"] @ ctx.sensing
    Bg = cl["B_sp"][:, [j]]
    ground = np.empty_like(f)
    sensor = np.empty_like(f)
    for i, fi in enumerate(f):
        X = np.linalg.solve(1j * _TWO_PI * fi * np.eye(cl["A"].shape[0]) - cl["A"],
                            np.hstack([Bg, Bn]))
        H = (Cb @ X)[0]
        ground[i] = abs(H[0]) * sp[i]
        sensor[i] = np.sqrt(np.sum(np.abs(H[1:]) ** 2)) * osem[i]
    lim = ctx.limits.get(dof, np.nan)
    req = np.where((f >= 10) & (f <= 30), lim * (10.0 / f) ** 2, np.nan)
    sens_e = osem * np.sqrt(np.sum(ctx.sensing[j] ** 2))
    return {"f": f, "ground": ground, "sensor": sensor, "total": np.hypot(ground, sensor),
            "sensor_noise": sens_e, "requirement": req}


def plot_spectrum(path, spec, dof="L"):
    """Fig. 5: the test-mass spectrum of :func:`spectrum_at_test_mass`, written to ``path``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    f = spec["f"]
    ax.loglog(f, spec["sensor_noise"], "k--", label="sensor noise (M0 Euler)")
    ax.loglog(f, spec["sensor"], "g", label="sensor noise at test mass")
    ax.loglog(f, spec["ground"], "b", label="ground motion at test mass")
    ax.loglog(f, spec["total"], "r", label="total")
    ax.loglog(f, spec["requirement"], "m", lw=2, label="requirement")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"L3.{dof} ASD [SI/sqrt(Hz)]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# --------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------
def add_subcommands(subparsers):
    """Add ``modal`` and ``robustness`` to the ``quad-design`` argument parser."""
    p = subparsers.add_parser("modal", help="modal damping design: R sweep of Eq. (12) per family")
    p.add_argument("--family", default="L",
                   help="estimator family (L, V, Y, TRP as in config/modal_design.yaml) or 'all'")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plots", metavar="DIR", help="write Figs. 3-5 style PNGs to DIR")
    p.add_argument("--config", default=None,
                   help="modal design YAML (default: the suspension's bundle's, else "
                        "config/modal_design.yaml with the suspension's damped modes)")
    p.add_argument("--suspension", default=None, metavar="S",
                   help="suspension YAML path or name in config/ (default: the design "
                        "file's suspension, the aLIGO quad)")
    p.set_defaults(func=run_modal)
    r = subparsers.add_parser("robustness", help="Monte Carlo robustness of modal vs multi-mode damping")
    r.add_argument("--trials", type=int, default=100, help="trials per test (default 100)")
    r.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    r.add_argument("--json", action="store_true", help="print the result as JSON")
    r.add_argument("--plots", metavar="DIR", help="write Fig. 6 style pole maps to DIR")
    r.add_argument("--multimode", default="interrupted",
                   help="multi-mode law of the registry to compare (default interrupted)")
    r.add_argument("--suspension", default=None, metavar="S",
                   help="suspension YAML path or name in config/ (default the aLIGO quad)")
    r.add_argument("--designs", default=None, metavar="DIR",
                   help="its design bundle (default the suspension's own)")
    r.add_argument("--retune", action="store_true",
                   help="also measure each perturbed plant offline (excitation campaign with "
                        "noise on), fit the model, re-design modal and judge it on the true "
                        "plant (parameter_variation.modal_retuned)")
    r.add_argument("--workers", type=int, default=None,
                   help="worker processes of --retune (default the CPU count)")
    r.add_argument("--periods", type=int, default=3,
                   help="measured periods per campaign record of --retune (default 3)")
    r.add_argument("--period-s", type=float, default=None,
                   help="multisine period of --retune [s] (default from the resolution rule)")
    r.add_argument("--rate", type=float, default=256.0,
                   help="sample rate of the --retune campaign [Hz] (default 256)")
    r.set_defaults(func=run_robustness)
    return p, r


def run_modal(args):
    """``quad-design modal``: returns the exit code."""
    sus = None
    if getattr(args, "suspension", None):
        from quad_plant_sim import suspension as qsus
        sus = qsus.load(args.suspension)
    if sus is None or sus.is_default or args.config:
        cfg = modal.load_modal_config(args.config)
    elif sus.designs_dir is not None and (sus.designs_dir / "modal_design.yaml").is_file():
        cfg = modal.load_modal_config(sus.designs_dir / "modal_design.yaml")
    else:                       # the shipped inputs with this suspension's damped modes
        from quad_damping.design.bundle import bundle_inputs
        cfg = bundle_inputs(sus)["modal"]
    names = list(cfg["families"])
    fam = args.family
    if fam != "all" and fam not in names:
        print(f"error: unknown family {fam!r}; choose from {names} or 'all'", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    if sus is None or sus.is_default:
        ctx = StudyContext(cfg=cfg)
    else:
        ctx = StudyContext(model=sus.model, cfg=cfg,
                           sensing=sus.geometry.sensing_matrix(np.zeros((6, 6))))
    design = modal.design_modal(ctx.model, cfg)
    todo = list(design.families) if fam == "all" else [fam]
    with single_threaded_blas():
        design, results = design_families(ctx, todo, design)
    reports = [family_report(f, results[f], ctx) for f in todo]
    if args.plots:
        os.makedirs(args.plots, exist_ok=True)
        plot_loop_bode(os.path.join(args.plots, "fig3_modal_loop_bode.png"), shape=cfg["filter"])
        for rep in reports:
            plot_sweep(os.path.join(args.plots, f"fig4_cost_vs_R_{rep['family']}.png"), rep)
        if "L" in todo:
            plot_spectrum(os.path.join(args.plots, "fig5_x_spectrum.png"),
                          spectrum_at_test_mass(design, ctx, "L"), "L")
    out = reports[0] if fam != "all" else {"families": reports,
                                           "design": design.summary(),
                                           "elapsed_s": time.perf_counter() - t0}
    if args.json:
        print(json.dumps(_jsonable(out), indent=1))
    else:
        for rep in reports:
            print(f"family {rep['family']}: R_opt = {rep['R_opt']}, J = {rep['cost']:.3g}, "
                  f"1/e decay {rep['decay_time_s']:.2f} s, 2 % settling {rep['settling_time_s']:.1f} s, "
                  f"noise at 10 Hz {rep['noise_at_10hz']:.3g} (limit {rep['noise_limit_at_10hz']:.3g}); "
                  f"decay goal {'met' if rep['meets_decay_goal'] else 'NOT met'}, "
                  f"noise limit {'met' if rep['meets_noise_limit'] else 'NOT met'}")
    return 0


def _retune(args, res):
    """``--retune``: the measure-fit-redesign study on the same draws (quad_damping.design.retune)."""
    from quad_damping.design import retune
    from quad_damping.design.robustness import plot_pole_map
    sus = getattr(args, "suspension", None) or "quad_aligo.yaml"
    campaign = {"periods": args.periods}
    if args.period_s:
        campaign["period_s"] = args.period_s

    def tick(t):
        if not args.json:
            print(f"  trial {t['index']}: nominal {'UNSTABLE' if t['unstable_nominal'] else 'stable'}"
                  f", retuned {'UNSTABLE' if t['unstable_retuned'] else 'stable'} (1/e "
                  f"{t['decay_time_s']:.1f} s), worst mode error {max(t['mode_error_rel']):.2e}, "
                  f"{t['elapsed_s']:.0f} s", flush=True)
    rr = retune.run_retune(trials=args.trials, seed=args.seed, suspension=sus, fs=args.rate,
                           campaign=campaign, workers=args.workers, progress=tick)
    out = retune.summary(rr)
    if args.plots:
        os.makedirs(args.plots, exist_ok=True)
        nominal = res["poles"]["nominal"]["modal"]
        before = [t["poles_nominal"] for t in rr["trials"]]
        after = [t["poles_retuned"] for t in rr["trials"]]
        n = len(before)
        plot_pole_map(os.path.join(args.plots, "fig6_poles_parameter_variation_modal_before_retune.png"),
                      nominal, before, f"modal, nominal design on perturbed plants: "
                      f"{out['modal_nominal']['unstable']} of {n} unstable")
        plot_pole_map(os.path.join(args.plots, "fig6_poles_parameter_variation_modal_retuned.png"),
                      nominal, after, f"modal, re-tuned after measurement and fit: "
                      f"{out['modal_retuned']['unstable']} of {n} unstable")
        retune.plot_modes(os.path.join(args.plots, "identified_vs_true_modes.png"), rr)
    return out


def run_robustness(args):
    """``quad-design robustness``: returns the exit code."""
    if args.trials < 1:
        print(f"error: --trials must be >= 1, got {args.trials}", file=sys.stderr)
        return 2
    if args.multimode not in MULTIMODE_LAWS + ("velocity",):
        print(f"error: --multimode must be one of {MULTIMODE_LAWS + ('velocity',)}, "
              f"got {args.multimode!r}", file=sys.stderr)
        return 2
    kw = {}
    if getattr(args, "suspension", None):
        from quad_plant_sim import suspension as qsus
        from quad_damping.design.cli_common import designs_of
        sus = qsus.load(args.suspension)
        if not sus.is_default or args.designs:
            mm_file = designs_of(args, sus, "multimode")
            modal_file = designs_of(args, sus, "modal")
            kw = {"model": sus.model, "geometry": sus.geometry, "multimode_design": mm_file,
                  "design": modal.design_modal(sus.model, modal.load_modal_config(modal_file))}
    res = robustness.run_study(trials=args.trials, seed=args.seed, plots=args.plots,
                               multimode_law=args.multimode, **kw)
    summary = robustness.summary(res)
    if getattr(args, "retune", False):
        summary["parameter_variation"].update(_retune(args, res))
    if args.json:
        print(json.dumps(_jsonable(summary), indent=1))
    else:
        for test in robustness.TESTS:
            by = summary[test]
            print(f"{test}: modal {by['modal']['unstable']}/{by['modal']['trials']} unstable, "
                  f"multi-mode ({summary['multimode_law']}) {by['multimode']['unstable']}/"
                  f"{by['multimode']['trials']} unstable")
        if "modal_retuned" in summary["parameter_variation"]:
            m = summary["parameter_variation"]["modal_retuned"]
            print(f"parameter_variation: modal re-tuned after measurement {m['unstable']}/"
                  f"{m['trials']} unstable, slowest 1/e {m['decay_time_s_max']:.1f} s, worst "
                  f"mode error {m['mode_error_max_rel']:.2e} (median "
                  f"{m['mode_error_median_rel']:.2e}), campaign {m['campaign_s']:.0f} s, "
                  f"{m['elapsed_s']:.0f} s wall on {m['workers']} worker(s)")
        print(f"nominal loops stable: {summary['nominal_stable']}; {summary['elapsed_s']:.1f} s")
    return 0
