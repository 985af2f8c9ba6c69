"""Robustness Monte Carlo of modal and multi-mode damping (Strain & Shapiro 2012, Secs. V, VI.A).

Two tests, each ``trials`` random draws from one seed:

1. parameter variation -- ``model.perturbed(rng)`` (attachment-point heights, pitch/roll
   inertias, pitch-roll product; see :meth:`quad_plant_sim.model.SuspensionModel.perturbed`)
   closed with the controllers designed for the *nominal* model;
2. sensing-matrix errors -- the nominal plant, the controller's OSEM -> Euler matrix
   replaced by ``quad_plant_sim.osem`` ``sensing_matrix(E)`` with ``E`` uniform in
   +-10 % in all 36 elements (``uniform_matrix_error``), all six loops at nominal gain.
   The paper does not say on which side of the matrix its errors act ("summed with the
   identity ... applied to represent errors in the sensing matrix"), so the same draws
   are applied twice: on the OSEM side (``sensing_errors``: a sensor that also sees
   other motions, ``inv(T) (I + E)``) and on the Euler side (``sensing_errors_euler``:
   channels that leak into each other, ``(I + E) inv(T)``). With OSEM levers of
   0.06-0.14 m, an OSEM-side error is amplified in the angular channels by up to
   cond(T) ~ 19, which is why the two tests differ.

Stability is judged from the eigenvalues of the full continuous closed loop (plant with
all stages and DOFs, plus the continuous controller) built with numpy; a trial is
unstable when a closed-loop pole has ``Re(s) > stability_tol`` [1/s].
"""

from __future__ import annotations

import os
import time

import numpy as np
import scipy.linalg

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim.model import build_quad_model
from quad_plant_sim.osem import load_osem_geometry, uniform_matrix_error
from quad_damping.control import gain_state_multipliers, law_cascade, load_design, modal
from quad_damping.design.numerics import single_threaded_blas
from quad_damping.design.plotting import pyplot
from quad_damping.design.statespace import closed_loop, plant_ss

__all__ = ["trial_rngs", "closed_loop_poles", "multimode_continuous_ss", "registry_multimode_ss", "single_threaded_blas", "run_study",
           "summary", "plot_pole_map"]

#: The Monte Carlo tests, in report order.
TESTS = ("parameter_variation", "sensing_errors", "sensing_errors_euler")

#: A pole with Re(s) above this [1/s] counts as unstable. The undamped modes of a
#: Q = 1e6 suspension sit near -3e-6 1/s and eigenvalue round-off of these ~200-state
#: matrices is ~1e-9 1/s, so 1e-7 separates them cleanly.
STABILITY_TOL = 1e-7


def trial_rngs(seed, trials, stream):
    """Independent, reproducible generators for ``trials`` draws of one test.

    Parameters
    ----------
    seed : int
    trials : int
    stream : int
        Test number (0, 1), so the two tests draw independent numbers.

    Returns
    -------
    list of numpy.random.Generator
    """
    if int(trials) < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    ss = np.random.SeedSequence([int(seed), int(stream)])
    return [np.random.default_rng(s) for s in ss.spawn(int(trials))]


def closed_loop_poles(model, controller, sens_map=None):
    """Eigenvalues [1/s] of the continuous closed loop of ``model`` and ``controller``.

    Parameters
    ----------
    model : suspension model
    controller : tuple ``(A, B, C[, D])`` continuous, Euler signals in, Euler force out
    sens_map : ndarray (6, 6), optional
        True map from M0 Euler displacement to the controller's Euler signals.

    Returns
    -------
    ndarray of complex
    """
    cl = closed_loop(plant_ss(model), controller, sens_map=sens_map)
    return np.linalg.eigvals(cl["A"])


def multimode_continuous_ss(ctrl):
    """Continuous ``(A, B, C, D)`` of a multi-mode law, Euler signals -> Euler force.

    Channel ``d`` applies ``-g_d K_d(s)`` (:meth:`quad_damping.control.multimode.Controller.continuous`
    gives the cascade ``K_d`` and the total gain ``g_d``); channels that are off are left
    out.
    """
    if not hasattr(ctrl, "continuous"):
        raise TypeError(f"{type(ctrl).__name__} has no continuous() channel description")
    As, Bs, Cs, Ds = [], [], [], []
    for i, d in enumerate(DOFS):
        cascade, g = ctrl.continuous(d)
        b_col = np.zeros((1, 6))
        b_col[0, i] = 1.0
        c_row = np.zeros((6, 1))
        c_row[i, 0] = -g
        if cascade is None or g == 0:
            continue
        a, b, c, dd = cascade.state_space()
        As.append(a)
        Bs.append(b @ b_col)
        Cs.append(c_row @ c)
        Ds.append(c_row @ dd @ b_col)
    if not As:
        return np.zeros((0, 0)), np.zeros((0, 6)), np.zeros((6, 0)), np.zeros((6, 6))
    return (scipy.linalg.block_diag(*As), np.vstack(Bs), np.hstack(Cs), sum(Ds))


class _Channels:
    """``continuous(dof)`` of a registry law without building its discrete bank."""

    def __init__(self, law, gain_state, design=None):
        design = load_design(design)      # read the YAML once, not once per DOF
        mult = gain_state_multipliers(gain_state)
        self._ch = {}
        for i, d in enumerate(DOFS):
            cascade, g = law_cascade(law, d, design)
            self._ch[d] = (cascade, g * float(mult[i]))

    def continuous(self, dof):
        """(Cascade, total gain) of one channel, as ``Controller.continuous``."""
        return self._ch[dof]


def registry_multimode_ss(law="interrupted", gain_state="damping", design=None):
    """Continuous form of a registry multi-mode law at a gain state (see
    :func:`multimode_continuous_ss`); the same channels ``make_controller`` builds
    (``design``: the design file, default ``config/multimode_design.yaml``)."""
    return multimode_continuous_ss(_Channels(law, gain_state, design))


def run_study(trials=100, seed=0, model=None, design=None, multimode=None, peak=0.1,
              plots=None, fs=256.0, multimode_law="interrupted", geometry=None,
              multimode_design=None):
    """Both robustness tests for both controllers.

    Parameters
    ----------
    trials : int
        Draws per test (the paper: 100).
    seed : int
        Seed of everything random.
    model : nominal suspension model (default the quad).
    design : ModalDesign, optional
        Nominal modal design (default :func:`quad_damping.control.modal.design_modal` of ``model``).
    multimode : tuple ``(A, B, C, D)``, optional
        Continuous multi-mode controller (default the registry's ``multimode_law``).
    peak : float
        Sensing error peak (the paper: 0.1).
    multimode_law : str
        Registry law used when ``multimode`` is None (gain state 'damping').
    plots : str, optional
        Directory for the Fig. 6 style pole maps.
    fs : float
        Sample rate used only to instantiate the multi-mode law [Hz].
    geometry : OsemGeometry, optional
        The suspension's OSEM layout (default ``config/quad_osems.yaml``).
    multimode_design : str or dict, optional
        Design file of ``multimode_law`` (default ``config/multimode_design.yaml``).

    Returns
    -------
    dict
        ``poles`` (nominal and per-trial arrays), ``unstable`` counts, ``elapsed_s``.

    Notes
    -----
    The hundreds of eigen-decompositions of ~200 x 200 matrices run with BLAS on one
    thread (:func:`quad_damping.design.numerics.single_threaded_blas`).
    """
    with single_threaded_blas():
        return _run_study(trials, seed, model, design, multimode, peak, plots, fs, multimode_law,
                          geometry, multimode_design)


def _run_study(trials, seed, model, design, multimode, peak, plots, fs, multimode_law,
               geometry=None, multimode_design=None):
    t0 = time.perf_counter()
    if model is None:
        model = build_quad_model() if design is None else None
    if design is None:
        design = modal.design_modal(model)
    if model is None:
        model = modal.model_of(design.cfg)
    ctrls = {"modal": design.closed_controller_ss(),
             "multimode": (registry_multimode_ss(multimode_law, "damping", multimode_design)
                           if multimode is None else multimode)}
    geo = load_osem_geometry("quad_osems.yaml") if geometry is None else geometry
    T = geo.euler_to_osem()
    res = {"trials": int(trials), "seed": int(seed), "poles": {}, "unstable": {},
           "max_real": {}}
    nominal = {k: closed_loop_poles(model, c) for k, c in ctrls.items()}
    res["poles"]["nominal"] = nominal
    # 1. parameter variation
    models = [model.perturbed(r) for r in trial_rngs(seed, trials, 0)]
    # 2. sensing errors: the controller sees S_err T x instead of S0 T x = x
    errors = [uniform_matrix_error(r, peak) for r in trial_rngs(seed, trials, 1)]
    sens = {"sensing_errors": [geo.sensing_matrix(E) @ T for E in errors],
            # Euler side: (I + E) S0 T = I + E
            "sensing_errors_euler": [np.eye(6) + E for E in errors]}
    for test in TESTS:
        res["poles"][test], res["unstable"][test], res["max_real"][test] = {}, {}, {}
        for name, c in ctrls.items():
            if test == "parameter_variation":
                poles = [closed_loop_poles(m, c) for m in models]
            else:
                poles = [closed_loop_poles(model, c, sens_map=S) for S in sens[test]]
            mx = np.array([p.real.max() for p in poles])
            res["poles"][test][name] = poles
            res["max_real"][test][name] = mx
            res["unstable"][test][name] = int(np.sum(mx > STABILITY_TOL))
    res["nominal_stable"] = {k: bool(p.real.max() < STABILITY_TOL) for k, p in nominal.items()}
    res["multimode_law"] = multimode_law if multimode is None else "given"
    res["elapsed_s"] = time.perf_counter() - t0
    if plots:
        os.makedirs(plots, exist_ok=True)
        for test in TESTS:
            for name in ctrls:
                plot_pole_map(os.path.join(plots, f"fig6_poles_{test}_{name}.png"), nominal[name],
                              res["poles"][test][name],
                              f"{name}, {test.replace('_', ' ')}: {res['unstable'][test][name]} of "
                              f"{trials} unstable")
    return res


def summary(res):
    """JSON-friendly counts: ``{test: {controller: {"unstable", "trials"}}}`` plus metadata."""
    out = {}
    for test in TESTS:
        out[test] = {name: {"unstable": n, "trials": res["trials"],
                            "max_real_pole": float(np.max(res["max_real"][test][name]))}
                     for name, n in res["unstable"][test].items()}
    out["seed"] = res["seed"]
    out["multimode_law"] = res.get("multimode_law")
    out["nominal_stable"] = res["nominal_stable"]
    out["elapsed_s"] = res["elapsed_s"]
    return out


def plot_pole_map(path, nominal, trials, title, f_max_hz=6.0):
    """s-plane map like Fig. 6: nominal poles bold black, trial poles small red."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 5))
    wmax = 2 * np.pi * f_max_hz
    for p in trials:
        q = p[(p.imag >= 0) & (p.imag <= wmax) & (p.real > -wmax)]
        ax.plot(q.real, q.imag, "r.", ms=2, alpha=0.5)
    q = nominal[(nominal.imag >= 0) & (nominal.imag <= wmax) & (nominal.real > -wmax)]
    ax.plot(q.real, q.imag, "kx", ms=7, mew=2, label="nominal")
    ax.axvline(0.0, color="grey", lw=0.5)
    ax.set_xlim(-3.0, 0.5)
    ax.set_xlabel("Re(s) [1/s]")
    ax.set_ylabel("Im(s) [rad/s]")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
