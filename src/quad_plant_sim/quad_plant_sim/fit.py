"""Fit the physical suspension model to measurements (issue 16).

The paper's modal damping, designed on the nominal quad, is unstable on a quarter of
the perturbed plants (assembly errors: attachment-plane heights, roll / pitch inertias,
pitch-roll products). The cure is to measure the suspension, fit those parameters and
design again on the fitted model. Two measurements are fitted:

* :func:`fit_frf`: the 6x6 top-stage Euler frequency response (Euler force / torque at
  the top stage -> its OSEM Euler displacement), as the sampled loop sees it (zero-order
  hold, :meth:`~quad_plant_sim.model.SuspensionModel.sampled_frequency_response`);
* :func:`fit_modes`: a list of measured mode frequencies, labelled or not.

Both are nonlinear least squares (``scipy.optimize.least_squares``, trust region with
bounds) over the parameters of :func:`quad_plant_sim.config.fit_parameter_set` (a
suspension file's ``fit_parameters``, default the paper's perturbation set with bounds
widened 2x), each model built as ``nominal.adjusted(values)`` (nominal rest lengths,
the equilibrium solved again, as :meth:`~quad_plant_sim.model.SuspensionModel.perturbed`).
A weak Gaussian prior toward the nominal value, one residual per parameter with the
width of its perturbation range, keeps directions the data cannot see at nominal instead
of letting them wander to a bound; :attr:`FitResult.condition_number` says how
well the data alone determine the parameters. :func:`write_fitted` writes the fitted
suspension file (the nominal file plus ``adjustments`` and ``provenance``), which
:func:`quad_plant_sim.suspension.load` builds as the adjusted model.

Pure (no rclpy, no quad_damping).
"""

from __future__ import annotations

import datetime
import json
import os
import re
import time
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import scipy.optimize
import yaml

from quad_msgs_tools.conventions import DOFS

from .config import ConfigError, FitParameter, fit_parameter_set
from .model import _build

__all__ = ["FitResult", "FitWarning", "fit_frf", "fit_modes", "write_fitted",
           "top_channels", "mode_names", "parameters_to_adjustments",
           "IDENTIFIABILITY_LIMIT", "NO_SIGNAL_LEVEL", "MAX_SIGMA_LOG",
           "DEFAULT_SIGMA_LOG", "DEFAULT_SIGMA_REL_HZ"]

#: Condition number of the column-scaled data normal matrix (J^T J with each
#: parameter's column normalised) above which the fit warns that some combination of
#: parameters is not identified by the data. sqrt(1e4) = 100: the worst combination
#: is then determined 100x worse than a parameter on its own; with the suite's
#: measurement (1 % noise, parameters individually to ~1e-3 of their range) that is
#: the prior width, i.e. the prior and not the data fixes it. Design choice.
IDENTIFIABILITY_LIMIT = 1e4
#: An element of the measured 6x6 FRF below this fraction of its diagonal scale
#: sqrt(|G_oo| |G_ii|) at a line carries no signal (structural zeros such as L -> V of
#: a symmetric plant: round-off, 1e-16 of the diagonal); 1e-6 is below any
#: measurement's dynamic range (60 dB under the 1e-3 noise of a good FRF). Masked.
NO_SIGNAL_LEVEL = 1e-6
#: Q of the model in the continuation stages before stage 1 (see fit_frf). Design
#: choice, measured on 100 simulated campaigns: at Q 30 the quad's lowest damped mode
#: (0.28 Hz) is 9 mHz wide, about half the 1/64 Hz line spacing, the 3 Hz ones 0.1 Hz,
#: so no model pole can hide between two lines; the Q 1e6 stages then sharpen it.
#: Q 100 left the lowest mode 2.4 % off in one campaign of 100 (its width 3 mHz).
CONTINUATION_Q = (30.0,)
#: Elements whose log standard deviation exceeds this are masked: at an SNR below 2
#: the log of a noisy complex value is biased and far from Gaussian.
MAX_SIGMA_LOG = 0.5
#: Standard deviation of the log FRF assumed when neither ``std`` nor ``coherence``
#: is given: 1 %, a good averaged measurement. Sets only the prior's weight.
DEFAULT_SIGMA_LOG = 0.01
#: Relative standard deviation of a measured mode frequency assumed by
#: :func:`fit_modes` when none is given: 1e-3 (a peak located to a tenth of a percent).
DEFAULT_SIGMA_REL_HZ = 1e-3
# Finite-difference step of the Jacobian in units of the prior width: 1e-4 of the
# perturbation range is far above the build's round-off (equilibrium solved to 1e-10
# of the weight) and far below the curvature scale of the residual.
_DIFF_STEP = 1e-4
# Residual per component of a build that fails (unstable equilibrium inside the
# bounds): large, so the trust region rejects the step.
_FAILED = 1e3


class FitWarning(UserWarning):
    """A fit whose parameters are not all identified (see IDENTIFIABILITY_LIMIT)."""


def top_channels(suspension):
    """``["TOP.L", ..., "TOP.Y"]``: the inputs and outputs of the top-stage Euler FRF."""
    top = suspension.spec.stage_names[0]
    return [f"{top}.{d}" for d in DOFS]


def parameters_to_adjustments(params, values):
    """The nested ``adjustments`` form of flat parameter values.

    Parameters
    ----------
    params : sequence of FitParameter
    values : array_like, shape (n_params,)

    Returns
    -------
    dict
        ``{"z_offsets_m": {plane: dz}, "inertia_factors": {stage: {key: f}},
        "blade_frequency_factors": {set: f}}`` (kinds without parameters left out).
    """
    out = {}
    for p, v in zip(params, values):
        kind, rest = p.name.split(".", 1)
        if kind == "inertia_factors":
            stage, key = rest.rsplit(".", 1)
            out.setdefault(kind, {}).setdefault(stage, {})[key] = float(v)
        else:
            out.setdefault(kind, {})[rest] = float(v)
    return out


def _flatten(adjustments):
    flat = {}
    for kind, d in (adjustments or {}).items():
        for k, v in d.items():
            if isinstance(v, dict):
                for kk, vv in v.items():
                    flat[f"{kind}.{k}.{kk}"] = float(vv)
            else:
                flat[f"{kind}.{k}"] = float(v)
    return flat


def mode_names(model):
    """Names of a model's modes in ascending frequency: ``"<family><k>"``, the k-th
    mode (1-based) of its family (``"L/P1"``, ``"T/R3"``, ``"V2"``, ``"Y1"``)."""
    count, names = {}, []
    for m in model.modes():
        count[m.family] = count.get(m.family, 0) + 1
        names.append(f"{m.family}{count[m.family]}")
    return names


@dataclass
class FitResult:
    """The outcome of :func:`fit_frf` or :func:`fit_modes`.

    Attributes
    ----------
    parameters : dict
        name -> ``{"value", "stderr", "nominal", "lower", "upper", "prior_width"}``
        [m for z offsets, 1 for factors]; stderr from (J^T J)^-1 scaled by the
        residual variance (prior rows included, so an unidentified parameter's stderr
        is about its prior width).
    adjustments : dict
        The fitted values in :func:`quad_plant_sim.model.apply_adjustments`' form.
    modes : list of dict
        Modes of the fitted model, ascending: ``index``, ``name``, ``family``,
        ``dominant``, ``frequency_hz``, ``q`` (the model's, from its loss),
        ``frequency_stderr_hz`` (propagated from the parameter covariance).
    residual_rms : float
        RMS of the weighted data residuals at the solution (1 for a fit whose residuals
        are the assumed noise) [1].
    condition_number : float
        Of the column-scaled data normal matrix (IDENTIFIABILITY_LIMIT).
    iterations : int
        Residual evaluations of the optimiser (excluding the Jacobian's).
    elapsed_s : float
        Wall time of the fit [s].
    method : str
        ``"frf"`` or ``"modes"``.
    identified : bool
        condition_number <= IDENTIFIABILITY_LIMIT.
    notes : list of str
        Warnings and how the prior acted.
    covariance : numpy.ndarray, shape (n_params, n_params)
        Parameter covariance [units of the parameters squared].
    model : SuspensionModel
        The fitted model (not in :meth:`to_json`).
    sample_rate_hz : float or None
        The loop rate of an FRF fit (None for a mode fit).
    """

    parameters: dict
    adjustments: dict
    modes: list
    residual_rms: float
    condition_number: float
    iterations: int
    elapsed_s: float
    method: str
    identified: bool
    notes: list
    covariance: np.ndarray = field(repr=False)
    model: object = field(repr=False, default=None)
    sample_rate_hz: float | None = None
    success: bool = True
    message: str = ""
    data_points: int = 0

    def to_dict(self):
        """JSON-ready dict of everything but the model and the covariance matrix."""
        return {"method": self.method, "parameters": self.parameters,
                "adjustments": self.adjustments, "modes": self.modes,
                "residual_rms": self.residual_rms,
                "condition_number": self.condition_number, "identified": self.identified,
                "iterations": self.iterations, "elapsed_s": self.elapsed_s,
                "sample_rate_hz": self.sample_rate_hz, "success": self.success,
                "message": self.message, "data_points": self.data_points,
                "notes": list(self.notes)}

    def to_json(self, **kw):
        """:meth:`to_dict` as a JSON string (``json.dumps`` keywords passed on)."""
        return json.dumps(self.to_dict(), **kw)


# ------------------------------------------------------------------ the problem

class _Problem:
    """Parameters scaled by their prior widths: x = (theta - nominal) / width."""

    def __init__(self, suspension, parameters, start):
        spec = suspension.spec
        self.nominal_spec = replace(spec, adjustments=None, provenance=None)
        self.nominal = _build(self.nominal_spec)
        self.params = _select_parameters(spec, parameters)
        self.theta0 = np.array([p.nominal for p in self.params])
        self.width = np.array([p.prior_width for p in self.params])
        self.lo = (np.array([p.lower for p in self.params]) - self.theta0) / self.width
        self.hi = (np.array([p.upper for p in self.params]) - self.theta0) / self.width
        flat = _flatten(start if start is not None else spec.adjustments)
        unknown = set(flat) - {p.name for p in self.params}
        if unknown:
            raise ValueError(f"start: values for parameters not fitted: {sorted(unknown)}")
        th = np.array([flat.get(p.name, p.nominal) for p in self.params])
        self.x0 = np.clip((th - self.theta0) / self.width, self.lo, self.hi)
        self._cache = {}

    def theta(self, x):
        return self.theta0 + self.width * np.asarray(x)

    def model(self, x):
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._cache:
            if len(self._cache) > 64:
                self._cache.clear()
            try:
                m = self.nominal.adjusted(parameters_to_adjustments(self.params,
                                                                    self.theta(x)))
            except ConfigError:
                m = None
            self._cache[key] = m
        return self._cache[key]


def _select_parameters(spec, parameters):
    avail = fit_parameter_set(spec)
    if parameters is None:
        return tuple(avail)
    by_name = {p.name: p for p in avail}
    out = []
    for p in parameters:
        if isinstance(p, FitParameter):
            out.append(p)
        elif str(p) in by_name:
            out.append(by_name[str(p)])
        else:
            raise ValueError(f"parameters: {p!r} is not a fit parameter of "
                             f"{spec.name!r} (available: {sorted(by_name)})")
    if not out:
        raise ValueError("parameters: none given")
    return tuple(out)


def _solve(prob, residual_data, max_nfev, prior_weight=1.0):
    n = len(prob.params)

    def fun(x):
        return np.concatenate([residual_data(x), prior_weight * x])

    sol = scipy.optimize.least_squares(
        fun, prob.x0, bounds=(prob.lo, prob.hi), method="trf", x_scale=1.0,
        diff_step=_DIFF_STEP, max_nfev=max_nfev, xtol=1e-10, ftol=1e-12, gtol=1e-10)
    r_data = sol.fun[:-n]
    jac = sol.jac
    return sol, r_data, jac


def _finish(prob, sol, r_data, jac, method, t0, fs, model_at, extra_notes=()):
    n = len(prob.params)
    m = r_data.size
    notes = list(extra_notes)
    # covariance of x: (J^T J)^-1 scaled by the residual variance of the data rows
    jtj = jac.T @ jac
    dof = max(m - n, 1)
    s2 = float(np.sum(r_data ** 2) / dof)
    try:
        cov_x = np.linalg.inv(jtj) * s2
    except np.linalg.LinAlgError:
        cov_x = np.linalg.pinv(jtj) * s2
    cov = cov_x * np.outer(prob.width, prob.width)
    # identifiability from the data rows alone, columns normalised (scale-free)
    jd = jac[:m]
    norms = np.linalg.norm(jd, axis=0)
    if np.any(norms == 0):
        cond = float("inf")
    else:
        cond = float(np.linalg.cond((jd / norms).T @ (jd / norms)))
    identified = bool(cond <= IDENTIFIABILITY_LIMIT)
    if not identified:
        msg = (f"the data do not identify every parameter combination (condition "
               f"number {cond:.3g} > {IDENTIFIABILITY_LIMIT:g}); the prior toward the "
               "nominal fixes the weak directions")
        notes.append(msg)
        warnings.warn(msg, FitWarning, stacklevel=3)
    theta = prob.theta(sol.x)
    at_bound = [p.name for p, x, lo, hi in zip(prob.params, sol.x, prob.lo, prob.hi)
                if np.isclose(x, lo, atol=1e-6) or np.isclose(x, hi, atol=1e-6)]
    if at_bound:
        notes.append(f"at a bound: {', '.join(at_bound)}")
    notes.append("weak prior: each parameter is pulled toward its nominal value with a "
                 "Gaussian of one prior width (the perturbation's half-range)")
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    params = {p.name: {"value": float(v), "stderr": float(e), "nominal": p.nominal,
                       "lower": p.lower, "upper": p.upper, "prior_width": p.prior_width}
              for p, v, e in zip(prob.params, theta, std)}
    model = model_at(sol.x)
    modes = _mode_table(prob, model, sol.x, cov_x)
    return FitResult(params, parameters_to_adjustments(prob.params, theta), modes,
                     float(np.sqrt(np.mean(r_data ** 2))) if m else 0.0, cond,
                     int(sol.nfev), time.perf_counter() - t0, method, identified, notes,
                     cov, model, fs, bool(sol.success), str(sol.message), int(m))


def _mode_table(prob, model, x, cov_x):
    f = model.frequencies_hz()
    # frequency sensitivities by central differences, one prior width * _DIFF_STEP
    jf = np.zeros((f.size, x.size))
    for k in range(x.size):
        h = np.zeros_like(x)
        h[k] = 1e-3          # 1e-3 prior widths: well inside the bounds' curvature
        mp, mm = prob.model(np.clip(x + h, prob.lo, prob.hi)), \
            prob.model(np.clip(x - h, prob.lo, prob.hi))
        if mp is None or mm is None:
            continue
        span = np.clip(x + h, prob.lo, prob.hi)[k] - np.clip(x - h, prob.lo, prob.hi)[k]
        if span > 0:
            jf[:, k] = (mp.frequencies_hz() - mm.frequencies_hz()) / span
    sf = np.sqrt(np.maximum(np.einsum("ik,kl,il->i", jf, cov_x, jf), 0.0))
    phi = model._phi
    c = np.einsum("ij,ik,kj->j", phi, model.C, phi)
    q = model._w / np.where(c > 0, c, np.nan)
    names = mode_names(model)
    return [{"index": i, "name": names[i], "family": md.family, "dominant": md.dominant,
             "frequency_hz": float(f[i]), "q": float(q[i]),
             "frequency_stderr_hz": float(sf[i])}
            for i, md in enumerate(model.modes())]


# ------------------------------------------------------------------ FRF fit

def _sphere(z):
    """Inverse stereographic projection of complex z onto the unit sphere, shape
    (3, ...): smooth everywhere including z -> infinity (the north pole)."""
    a2 = np.abs(z) ** 2
    with np.errstate(over="ignore", invalid="ignore"):
        d = 1.0 + a2
        out = np.stack([2 * z.real / d, 2 * z.imag / d, (a2 - 1.0) / d])
    out[:, ~np.isfinite(a2)] = np.array([0.0, 0.0, 1.0])[:, None]
    return out


def _sigma_log(G, std, coherence, averages, sigma):
    mag = np.abs(G)
    if std is not None:
        std = np.broadcast_to(np.asarray(std, dtype=float), G.shape)
        # std: sqrt(E|dG|^2) of the complex estimate; each of the log's real and
        # imaginary parts then has std / |G| / sqrt(2)
        with np.errstate(divide="ignore", invalid="ignore"):
            return std / mag / np.sqrt(2.0)
    if coherence is not None:
        g2 = np.clip(np.broadcast_to(np.asarray(coherence, dtype=float), G.shape),
                     0.0, 1.0)
        # Bendat & Piersol: relative random error of |G| from n averages at
        # coherence g2 is sqrt((1 - g2) / (2 n g2)); the phase's [rad] is the same
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.sqrt((1.0 - g2) / (2.0 * averages * g2))
    return np.full(G.shape, float(sigma))


def fit_frf(suspension, freqs_hz, G, std=None, coherence=None, fs=256.0,
            parameters=None, averages=1, sigma=DEFAULT_SIGMA_LOG, start=None,
            max_nfev=200, inputs=None, outputs=None, continuous=False,
            continuation_q=CONTINUATION_Q):
    """Fit the adjustment parameters to a measured top-stage Euler FRF.

    Parameters
    ----------
    suspension : Suspension or str
        The nominal suspension (:func:`quad_plant_sim.suspension.load`); a fitted one is
        fitted again from its nominal part, starting at its adjustments.
    freqs_hz : array_like, shape (n_f,)
        Measurement lines [Hz], 0 < f < fs / 2.
    G : array_like, complex, shape (n_f, 6, 6)
        Measured FRF, ``G[k, o, i]`` = output ``outputs[o]`` per input ``inputs[i]``
        [m/N, rad/(N m) ...]; default channels ``TOP.L .. TOP.Y`` both ways.
    std : array_like, shape (n_f, 6, 6) or broadcastable, optional
        Standard deviation of the complex estimate, sqrt(E|dG|^2) [units of G].
    coherence : array_like, shape (n_f, 6, 6), optional
        Multiple coherence of each element [0, 1] (used when ``std`` is None), with
        ``averages`` averages.
    fs : float
        Sample rate of the loop the FRF was measured in [Hz] (the model includes its
        zero-order hold); ignored with ``continuous=True``.
    parameters : sequence of str or FitParameter, optional
        Default: the suspension's :func:`~quad_plant_sim.config.fit_parameter_set`.
    averages : int
        Averages behind ``coherence``.
    sigma : float
        Standard deviation of the log FRF when neither std nor coherence is given.
    start : dict, optional
        Starting adjustments (default: nominal, or a fitted file's adjustments).
    max_nfev : int
        Limit of residual evaluations of the optimiser.
    inputs, outputs : list of str, optional
        Channel names of G's columns / rows (default :func:`top_channels`).
    continuous : bool
        Compare with the continuous FRF instead of the sampled one.
    continuation_q : sequence of float
        Model Q of the continuation stages run before stage 1 (default
        CONTINUATION_Q; ``()`` for none).

    Returns
    -------
    FitResult

    Notes
    -----
    Residual per unmasked element and line: log|rho| / sigma and (rho/|rho| - 1) /
    sigma (real and imaginary part) with rho = G_model / G_measured: the log magnitude
    and, to first order, the phase difference [rad], continuous through a phase of pi
    (where a wrapped angle would jump by 2 pi). Masked: non-finite or zero elements,
    elements below NO_SIGNAL_LEVEL of their diagonal scale, elements with sigma above
    MAX_SIGMA_LOG, lines at or above fs / 2.
    """
    from .suspension import load
    t0 = time.perf_counter()
    sus = load(suspension)
    prob = _Problem(sus, parameters, start)
    chans = top_channels(sus)
    inputs = list(inputs) if inputs is not None else chans
    outputs = list(outputs) if outputs is not None else chans
    f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    G = np.asarray(G, dtype=complex)
    if G.shape != (f.size, len(outputs), len(inputs)):
        raise ValueError(f"G: expected shape {(f.size, len(outputs), len(inputs))}, got "
                         f"{G.shape}")
    sig = _sigma_log(G, std, coherence, int(averages), sigma)
    mag = np.abs(G)
    with np.errstate(invalid="ignore"):
        diag = {}
        for k, name in enumerate(outputs):
            if name in inputs:
                diag[name] = mag[:, k, inputs.index(name)]
        scale = np.ones_like(mag)
        for o, on in enumerate(outputs):
            for i, inn in enumerate(inputs):
                if on in diag and inn in diag:
                    scale[:, o, i] = np.sqrt(diag[on] * diag[inn])
                else:
                    scale[:, o, i] = np.nan
        rel = mag / scale
    mask = (np.isfinite(G) & (mag > 0) & np.isfinite(sig) & (sig > 0)
            & (sig <= MAX_SIGMA_LOG) & ~(rel < NO_SIGNAL_LEVEL))
    if not continuous:
        mask &= (f < float(fs) / 2.0)[:, None, None]
    if not np.any(mask):
        raise ValueError("G: no element carries signal (every element masked)")
    Gm, sm = G[mask], sig[mask]
    n_data = 3 * Gm.size

    def model_frf(model):
        if continuous:
            return model.frequency_response(f, inputs, outputs)
        return model.sampled_frequency_response(f, fs, inputs, outputs)

    g_unit = Gm / np.abs(Gm)
    p_meas = _sphere(g_unit)

    def residual_data(x, kind="log", q=None):
        model = prob.model(x)
        if model is None:
            return np.full(n_data, _FAILED)
        if q is not None:
            model = _with_q(model, q)
        H = model_frf(model)[mask]
        if kind == "sphere":
            # H / |G| on the Riemann sphere against G / |G|: to first order the log
            # residual, but bounded and smooth through a model pole at a line
            return (_sphere(H / np.abs(Gm)) - p_meas).ravel() / np.tile(sm, 3)
        rho = H / Gm
        a = np.abs(rho)
        u = rho / np.where(a > 0, a, 1.0)
        lm = np.log(np.maximum(a, 1e-300))
        return np.concatenate([lm / sm, (u.real - 1.0) / sm, u.imag / sm])

    # Stage 1, on the sphere: at Q ~ 1e6 a resonance is a pole between two lines; with
    # the log residual a line between the model's and the true pole is a barrier (the
    # log ratio grows without bound as the model pole approaches it), the sphere
    # residual lets the pole pass. Before it, stage 0 (one per continuation_q) on the
    # sphere with the model's Q lowered: its resonances are then about a line wide or
    # more, so a pole slides across a line where at Q 1e6 the sphere fit can still stop
    # one line short (one campaign in ten did, worst mode 0.5-3 %). Stage 2, the log
    # residual from there: the statistically weighted estimate and its covariance.
    nfev0 = 0
    for q in continuation_q:
        sol0, _, _ = _solve(prob, lambda x, q=q: residual_data(x, "sphere", q), max_nfev)
        prob.x0 = sol0.x
        nfev0 += sol0.nfev
    sol1, _, _ = _solve(prob, lambda x: residual_data(x, "sphere"), max_nfev)
    sol1.nfev += nfev0
    prob.x0 = sol1.x
    sol, r_data, jac = _solve(prob, residual_data, max_nfev)
    sol.nfev += sol1.nfev
    notes = [f"{int(mask.sum())} of {mask.size} FRF values used ({mask.sum() // f.size} "
             f"elements per line on average)",
             f"stage 1 (sphere residual): {sol1.nfev} evaluations, {sol1.message}"]
    return _finish(prob, sol, r_data, jac, "frf", t0,
                   None if continuous else float(fs), prob.model, notes)


def _with_q(model, q):
    """The same mechanics with every mode's Q set to ``q`` (continuation stages)."""
    from .model import SuspensionModel
    return SuspensionModel(replace(model.spec, mechanical_q=float(q)), model.M, model.K,
                           model.G, model.equilibrium)


# ------------------------------------------------------------------ mode fit

def _label_index(label, names, n):
    if isinstance(label, (int, np.integer)) and not isinstance(label, bool):
        if not 0 <= int(label) < n:
            raise ValueError(f"labels: mode index {label} out of range 0..{n - 1}")
        return int(label)
    if str(label) in names:
        return names.index(str(label))
    raise ValueError(f"labels: {label!r} is neither a mode index (0-based, ascending "
                     f"frequency) nor a mode name ({', '.join(names)})")


def _assign(measured, model_f):
    """Measured mode j -> model mode index by minimum total relative difference."""
    cost = np.abs(model_f[None, :] / measured[:, None] - 1.0)
    rows, cols = scipy.optimize.linear_sum_assignment(cost)
    out = np.empty(measured.size, dtype=int)
    out[rows] = cols
    return out


def fit_modes(suspension, measured_hz, labels=None, parameters=None, sigma_rel=None,
              start=None, max_nfev=200, max_rounds=6):
    """Fit the adjustment parameters to measured mode frequencies.

    Parameters
    ----------
    suspension : Suspension or str
    measured_hz : array_like, shape (n_m,)
        Measured mode frequencies [Hz].
    labels : sequence, optional
        Per measured frequency, the model mode it is: an index (0-based, ascending
        frequency of the model) or a name of :func:`mode_names` (``"L/P2"``). None:
        matched to the model's modes by assignment (``linear_sum_assignment`` on the
        relative frequency difference) at the start, again at each round's solution,
        until the match no longer changes (at most ``max_rounds`` rounds).
    parameters : sequence of str or FitParameter, optional
    sigma_rel : float or array_like, shape (n_m,), optional
        Relative standard deviation of each measured frequency (default
        DEFAULT_SIGMA_REL_HZ).
    start : dict, optional
    max_nfev : int
        Per round.

    Returns
    -------
    FitResult
        ``residual_rms`` of (f_model / f_measured - 1) / sigma_rel.
    """
    from .suspension import load
    t0 = time.perf_counter()
    sus = load(suspension)
    prob = _Problem(sus, parameters, start)
    meas = np.atleast_1d(np.asarray(measured_hz, dtype=float))
    if meas.ndim != 1 or not np.all(np.isfinite(meas)) or np.any(meas <= 0):
        raise ValueError("measured_hz: expected positive finite frequencies [Hz]")
    n_model = prob.nominal.n
    if meas.size > n_model:
        raise ValueError(f"measured_hz: {meas.size} frequencies, the model has "
                         f"{n_model} modes")
    sr = np.broadcast_to(np.asarray(DEFAULT_SIGMA_REL_HZ if sigma_rel is None
                                    else sigma_rel, dtype=float), meas.shape)
    notes = []
    if labels is not None:
        if len(labels) != meas.size:
            raise ValueError("labels: one per measured frequency")
        names = mode_names(prob.nominal)
        idx = np.array([_label_index(lb, names, n_model) for lb in labels])
        if len(set(idx.tolist())) != idx.size:
            raise ValueError("labels: a model mode is named twice")
        rounds = 1
    else:
        start_model = prob.model(prob.x0)
        idx = _assign(meas, start_model.frequencies_hz())
        rounds = max_rounds

    nfev = 0
    for rnd in range(rounds):
        cur = idx.copy()

        def residual_data(x, cur=cur):
            model = prob.model(x)
            if model is None:
                return np.full(meas.size, _FAILED)
            return (model.frequencies_hz()[cur] / meas - 1.0) / sr

        sol, r_data, jac = _solve(prob, residual_data, max_nfev)
        nfev += sol.nfev
        prob.x0 = sol.x
        if labels is not None:
            break
        idx = _assign(meas, prob.model(sol.x).frequencies_hz())
        if np.array_equal(idx, cur):
            notes.append(f"unlabelled: matched by assignment, stable after {rnd + 1} "
                         "round(s)")
            break
    else:
        if labels is None:
            notes.append(f"unlabelled: the match still changed after {rounds} rounds")
    sol.nfev = nfev
    res = _finish(prob, sol, r_data, jac, "modes", t0, None, prob.model, notes)
    for j, i in enumerate(cur):
        res.modes[int(i)]["measured_hz"] = float(meas[j])
    return res


# ------------------------------------------------------------------ fitted file

def _rel_or_abs(target, out_dir):
    target = Path(target).resolve()
    try:
        return os.path.relpath(target, out_dir)
    except ValueError:          # another drive (Windows): absolute
        return str(target)


def write_fitted(suspension, result, out_path, provenance=None):
    """Write the fitted suspension file: the suspension's own YAML plus ``adjustments``
    and ``provenance``.

    The file's text is kept (comments included) when its layout allows (one top-level
    ``suspension:`` mapping, indented blocks), else it is written from the parsed
    document; either way the result is checked to parse to the intended document.
    ``osems:`` and ``control.designs`` are rewritten relative to the new location so
    they resolve to the same files (the layout the fit used, the suspension's bundle).

    Parameters
    ----------
    suspension : Suspension or str
        The nominal suspension (or a fitted one: its adjustments are replaced).
    result : FitResult or dict
        The fit, or an adjustments dict.
    out_path : str or pathlib.Path
    provenance : dict, optional
        ``bag``, ``date`` (default now, UTC ISO 8601), ``tool`` (default
        ``quad_plant_sim.fit``), ``notes``, ``sample_rate_hz`` (of the fingerprint in
        ``fitted_from``; default the FRF fit's rate, else 256 Hz, the suite's rate).

    Returns
    -------
    pathlib.Path
        The file written; loading it gives the adjusted model.
    """
    from .suspension import fingerprint, load, reference
    sus = load(suspension)
    out = Path(out_path).expanduser().resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    prov_in = dict(provenance or {})
    if isinstance(result, FitResult):
        adjustments = result.adjustments
        fs = prov_in.pop("sample_rate_hz", None) or result.sample_rate_hz or 256.0
    else:
        adjustments = dict(result)
        fs = prov_in.pop("sample_rate_hz", None) or 256.0
    nominal_spec = replace(sus.spec, adjustments=None, provenance=None)
    prov = {"fitted_from": {"suspension": (sus.spec.provenance["fitted_from"]["suspension"]
                                           if sus.spec.provenance else reference(sus.path)),
                            "fingerprint": fingerprint(nominal_spec, sus.geometry, fs),
                            "sample_rate_hz": float(fs)},
            "date": prov_in.pop("date", None) or datetime.datetime.now(
                datetime.timezone.utc).replace(microsecond=0).isoformat(),
            "tool": prov_in.pop("tool", None) or "quad_plant_sim.fit"}
    if isinstance(result, FitResult):
        prov["method"] = result.method
        prov["residual_rms"] = float(result.residual_rms)
        prov["condition_number"] = float(result.condition_number)
        prov["stderr"] = {k: float(v["stderr"]) for k, v in result.parameters.items()}
    prov.update(prov_in)

    text = sus.path.read_text(encoding="utf-8")
    doc = yaml.safe_load(text)
    inner = doc["suspension"] if isinstance(doc, dict) and "suspension" in doc else doc
    want = dict(inner)
    want.pop("adjustments", None)
    want.pop("provenance", None)
    want["osems"] = _rel_or_abs(sus.osem_path, out.parent)
    if sus.designs_dir is not None:
        ctrl = dict(want.get("control") or {})
        ctrl["designs"] = _rel_or_abs(sus.designs_dir, out.parent)
        want["control"] = ctrl
    want["adjustments"] = _plain(adjustments)
    want["provenance"] = _plain(prov)
    want_doc = {"suspension": want} if inner is not doc else want

    new = _edit_text(text, inner, want, nested=inner is not doc)
    if new is None or yaml.safe_load(new) != want_doc:
        new = ("# fitted suspension written by quad_plant_sim.fit (comments of the "
               "nominal file not kept)\n" + yaml.safe_dump(want_doc, sort_keys=False))
    out.write_text(new, encoding="utf-8")
    return out


def _plain(obj):
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    return obj


def _edit_text(text, inner, want, nested):
    """The nominal file's text with osems / designs rewritten and the two sections
    appended, or None when its layout is not the simple one this handles."""
    if any(k in inner for k in ("adjustments", "provenance")):
        return None
    ind = "  " if nested else ""
    if nested:
        top = [ln for ln in text.splitlines() if ln and not ln[0].isspace()
               and not ln.startswith("#")]
        if len(top) != 1 or not top[0].startswith("suspension:"):
            return None
        m = re.search(r"^( +)name:", text, re.M)
        ind = m.group(1) if m else "  "
    lines = text.splitlines()

    def set_key(key, value, indent, required_parent=None):
        pat = re.compile(rf"^{re.escape(indent)}{key}:\s*([^#\s][^#]*?)?\s*(#.*)?$")
        hits = [i for i, ln in enumerate(lines) if pat.match(ln)]
        if len(hits) > 1:
            return False
        val = json.dumps(value)
        if hits:
            i = hits[0]
            mm = pat.match(lines[i])
            comment = f"  {mm.group(2)}" if mm.group(2) else ""
            lines[i] = f"{indent}{key}: {val}{comment}"
            return True
        if required_parent is None:
            lines.append(f"{indent}{key}: {val}")
            return True
        return False

    if not set_key("osems", want["osems"], ind):
        return None
    if "designs" in (want.get("control") or {}) and (inner.get("control") or {}).get(
            "designs") is not None:
        if not set_key("designs", want["control"]["designs"], ind * 2, required_parent=1):
            return None
    elif "designs" in (want.get("control") or {}):
        return None
    block = yaml.safe_dump({"adjustments": want["adjustments"],
                            "provenance": want["provenance"]}, sort_keys=False)
    body = "\n".join(ind + ln if ln else ln for ln in block.splitlines())
    return ("\n".join(lines).rstrip("\n") + "\n\n" + ind
            + "# fitted by quad_plant_sim.fit: the nominal suspension above with these "
              "adjustments\n" + body + "\n")
