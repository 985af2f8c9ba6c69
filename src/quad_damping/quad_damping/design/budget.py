"""Noise budget of the damped suspension at the test mass (``quad-design budget``).

In the style of pygwinc and the aLIGO noise budgets: per test-mass DOF, the closed
loop's ASD from each independent source and their quadrature sum, 0.1-30 Hz, with the
Table I limits. The sources are the noise models the simulator synthesises
(:mod:`quad_plant_sim.noise`): the suspension-point motion of each of its six DOFs
(``ground SP.L`` ... ``ground SP.Y``) and the readout noise of each OSEM (``sensor F1``
... ``sensor SD``), all mutually independent. The simulator applies the drive exactly:
actuator (coil driver / DAC) noise is not modelled, and the budget says so.

The loop is the one the suite runs, built from the law the registry makes
(:func:`quad_damping.control.make_controller`, the damping node's factory):

* the plant ``M x'' + C x' + K x = F + G x_sp`` (all stages, all DOFs; the model's own
  state space, the design studies' plant, or its exact ZOH discretisation);
* the OSEM readings relative to the cage, ``y = T (x_M0 - Lambda x_sp) + n``, so ground
  motion enters twice, through the suspension (``G``) and through the sensors
  (``Lambda``, :meth:`quad_plant_sim.osem.OsemGeometry.cage_motion_matrix`), coherently;
* the law's Euler-basis realisation ``e -> u`` with its sensing and actuation matrices
  (``e = S y``, wrench ``T^T A u``) and the gains of the requested gain state.

``fs=None`` closes the continuous loop (the laws' continuous designs: what the design
studies evaluate); a sample rate closes the sampled loop the simulator and the damping
node run (exact ZOH plant, the laws' own discrete state spaces, read at ``k``, drive
held over ``[k, k+1)``), whose spectrum of the sampled test-mass motion is exactly the
stationary spectrum of a noise-only run. At 10 Hz the two differ by 0.2-0.3 %.

The frequency responses are LU solves in the models' own state bases, per independent
block (plant, filter channels, estimator families), and the loop is closed with 6 x 6
algebra per frequency (:func:`loop_frd`): the small cross-couplings keep their relative
accuracy (:func:`freqresp` says why a Schur-form solve does not).
"""

from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import dataclass, field

import numpy as np

from quad_msgs_tools.conventions import DOFS, OSEM_NAMES
from quad_plant_sim import noise as qnoise
from quad_plant_sim.model import build_model, build_quad_model
from quad_plant_sim.osem import load_osem_geometry
from quad_damping.control import make_controller
from quad_damping.control import multimode as mm
from quad_damping.control.modal.controller import HybridController, ModalController
from quad_damping.control.switching import LawSwitcher
from quad_damping.design.numerics import single_threaded_blas

__all__ = ["euler_controller", "budget_loop", "freqresp", "controller_frd", "loop_frd", "NoiseBudget", "compute_budget",
           "band_edges", "budget_json", "budget_set_json", "plot_budget", "add_subcommands",
           "review_provider",
           "run_budget", "SCHEMA", "SET_SCHEMA", "GROUND_SOURCES", "SENSOR_SOURCES",
           "DEFAULT_FS"]

SCHEMA = "quad-budget/1"
SET_SCHEMA = "quad-budget-set/1"
#: Source names, in the order of the loop's input columns.
GROUND_SOURCES = tuple(f"ground SP.{d}" for d in DOFS)
SENSOR_SOURCES = tuple(f"sensor {o}" for o in OSEM_NAMES)
#: Sample rate of the suite's nodes [Hz] (config/suite_params.yaml, damping and simulator).
DEFAULT_FS = 256.0
_TWO_PI = 2.0 * np.pi
NOT_MODELLED = ("actuator (coil driver / DAC) noise: the simulator applies the drive exactly",)


# ----------------------------------------------------------------------------- laws
def _multimode_ss(ctrl, fs):
    """``(A, B, C, D)`` of a filter-bank law, Euler signal ``e`` -> Euler force ``u``."""
    g = np.asarray(ctrl.bank.applied_gains, float)      # -(design x state x override)
    if fs is not None:
        A, B, C, D = ctrl.bank.state_space()
        return A, B, g[:, None] * C, g[:, None] * D
    blocks = []
    for i in range(6):
        c = ctrl.cascades[i]
        if c is None or g[i] == 0:
            continue
        a, b, cc, dd = c.state_space()
        blocks.append((i, a, b[:, 0], g[i] * cc[0], g[i] * dd[0, 0]))
    nk = sum(b[1].shape[0] for b in blocks)
    A, B, C, D = np.zeros((nk, nk)), np.zeros((nk, 6)), np.zeros((6, nk)), np.zeros((6, 6))
    o = 0
    for i, a, b, c, d in blocks:
        m = a.shape[0]
        A[o:o + m, o:o + m] = a
        B[o:o + m, i] = b
        C[i, o:o + m] = c
        D[i, i] = d
        o += m
    return A, B, C, D


def _modal_open(ctrl, fs):
    """Open modal realisation ``x' = A x + Be e + Bu u_applied``, ``u_raw = C x``."""
    if fs is None:
        return ctrl.design.continuous_ss(ctrl.families)
    return ctrl.design.discrete_ss(fs, ctrl.families)


def euler_controller(ctrl, fs=None):
    """The Euler-basis realisation of a law the registry made.

    Parameters
    ----------
    ctrl : quad_damping.control.multimode.Controller, ModalController, HybridController or
        LawSwitcher (its active law)
    fs : float, optional
        None: the continuous design (cascades, continuous observers); a rate: the exact
        discrete arithmetic the law runs at that rate (it must be the law's own rate).

    Returns
    -------
    A, B, C, D : numpy.ndarray
        ``x' = A x + B e`` (or ``x[k+1] = ...``), ``u = C x + D e``; ``e`` the Euler
        signals (6,), ``u`` the Euler force (6,) [N, N m], gains applied.
    sensing, actuation : numpy.ndarray (6, 6)
        The law's OSEM -> Euler and Euler -> coil matrices.

    Raises
    ------
    TypeError
        For a law whose linear realisation is not known here.
    """
    if fs is not None and not math.isclose(float(fs), float(ctrl.fs)):
        raise ValueError(f"the law runs at {ctrl.fs} Hz, not {fs} Hz")
    if isinstance(ctrl, LawSwitcher):
        ctrl = ctrl.active
    if isinstance(ctrl, mm.Controller):
        return _multimode_ss(ctrl, fs) + (np.asarray(ctrl.bank.sensing, float),
                                          np.asarray(ctrl.bank.actuation, float))
    if isinstance(ctrl, ModalController):
        A, Be, Bu, C = _modal_open(ctrl, fs)
        Cg = ctrl.applied_gains[:, None] * C
        return A + Bu @ Cg, Be, Cg, np.zeros((6, 6)), ctrl.sensing, ctrl.actuation
    if isinstance(ctrl, HybridController):
        A1, Be, Bu, C1 = _modal_open(ctrl.modal, fs)
        Cg = ctrl.modal.applied_gains[:, None] * C1
        A2, B2, C2, D2 = _multimode_ss(ctrl.multimode, fs)
        M = np.diag(ctrl._mask.astype(float))      # Euler DOFs taken from the modal law
        R = np.eye(6) - M
        n1 = A1.shape[0]
        # u = M Cg x1 + R (C2 x2 + D2 e); the estimators see the total applied u
        C = np.hstack([M @ Cg, R @ C2])
        D = R @ D2
        A = np.block([[A1 + Bu @ M @ Cg, Bu @ R @ C2], [np.zeros((A2.shape[0], n1)), A2]])
        B = np.vstack([Be + Bu @ D, B2])
        return A, B, C, D, ctrl.modal.sensing, ctrl.modal.actuation
    raise TypeError(f"no linear realisation for a law of type {type(ctrl).__name__}")


# ---------------------------------------------------------------------------- loop
def _plant(model, geometry, fs):
    """Indices of the OSEM stage and the test mass, and the plant ``(A, B_force, B_sp)``
    (continuous, or the exact ZOH discretisation at ``fs``) with the OSEM stage's Euler
    force and the suspension point as inputs; states ``[x; x']`` of the model."""
    stage = getattr(geometry, "stage", None) or model.stages[0]
    top = [model.dof_names.index(f"{stage}.{d}") for d in DOFS]
    bottom = [model.dof_names.index(f"{model.stages[-1]}.{d}") for d in DOFS]
    names = [model.dof_names[i] for i in top] + list(model.suspoint_names)
    ss = (model.state_space(inputs=names, outputs=list(model.dof_names)) if fs is None
          else model.discretize(fs, inputs=names, outputs=list(model.dof_names)))
    return top, bottom, ss.A, ss.B[:, :6], ss.B[:, 6:]


def _reference_matrix(geometry, osem_reference):
    """(6, 6) suspension-point Euler motion -> what the OSEMs read of it, in Euler terms:
    the cage's motion for ``'cage'`` (the OSEMs read relative to it), zero for
    ``'inertial'``."""
    if osem_reference == "cage":
        return geometry.cage_motion_matrix()
    if osem_reference == "inertial":
        return np.zeros((6, 6))
    raise ValueError(f"osem_reference must be 'cage' or 'inertial', got {osem_reference!r}")


def budget_loop(ctrl, model, geometry, fs=None, osem_reference="cage"):
    """Closed loop from the noise sources to the test-mass coordinates.

    Parameters
    ----------
    ctrl : a law (see :func:`euler_controller`)
    model : SuspensionModel
    geometry : OsemGeometry
        The plant's true OSEM geometry.
    fs : float, optional
        None: continuous loop; a rate: the sampled loop of the simulator.
    osem_reference : {'cage', 'inertial'}
        As :class:`quad_plant_sim.simulator.PlantSimulator`.

    Returns
    -------
    dict
        ``A`` (ns, ns); ``B`` (ns, 12) inputs ``SP.L .. SP.Y`` [m, rad] then the six
        OSEM noises [m]; ``C`` (6, ns) test-mass ``L .. Y`` [m, rad]; ``outputs``
        (names), ``sources`` (names), ``fs``, ``n_plant``.
    """
    n = model.n
    top, bottom, Ap, Bt, Bsp = _plant(model, geometry, fs)
    Ctop = np.zeros((6, 2 * n))
    Ctop[np.arange(6), top] = 1.0
    Ak, Bk, Ck, Dk, S, Act = euler_controller(ctrl, fs)
    T = geometry.euler_to_osem()
    Sm, Am = S @ T, T.T @ Act                     # true sensing / actuation in Euler terms
    Lam = _reference_matrix(geometry, osem_reference)
    # e = Sm (x_M0 - Lam x_sp) + S n ;  u = Ck xk + Dk e ;  wrench = Am u
    A = np.block([[Ap + Bt @ Am @ Dk @ Sm @ Ctop, Bt @ Am @ Ck], [Bk @ Sm @ Ctop, Ak]])
    Bg = np.vstack([Bsp - Bt @ Am @ Dk @ Sm @ Lam, -Bk @ Sm @ Lam])
    Bn = np.vstack([Bt @ Am @ Dk @ S, Bk @ S])
    C = np.zeros((6, A.shape[0]))
    C[np.arange(6), bottom] = 1.0
    return {"A": A, "B": np.hstack([Bg, Bn]), "C": C, "fs": fs, "n_plant": 2 * n,
            "outputs": [model.dof_names[i] for i in bottom],
            "sources": list(GROUND_SOURCES) + [f"sensor {o}" for o in geometry.names]}


def _components(A):
    """Index arrays of the independent state blocks of ``A`` (connected components of its
    coupling graph), so each block is solved on its own."""
    import scipy.sparse
    import scipy.sparse.csgraph
    n = A.shape[0]
    if n == 0:
        return []
    adj = scipy.sparse.csr_matrix((A != 0) | (A.T != 0))
    k, lab = scipy.sparse.csgraph.connected_components(adj, directed=False)
    return [np.flatnonzero(lab == i) for i in range(k)]


def freqresp(A, B, C, D, points, chunk=256):
    """``C (p I - A)^-1 B + D`` at complex points ``p``, one LU per point and block.

    The solve is an LU factorisation with partial pivoting of ``p I - A`` in the state
    basis as given, per independent block of ``A``. That keeps the structure exact: a
    zero coupling stays zero and a small one (a pitch-roll product of inertia, a family's
    share of another DOF) keeps its relative accuracy. (The complex Schur form, a
    unitary change of basis, does not: it mixes every state with every other at
    ``eps ||A||``, and the transfer of the roll sensor SD to the test mass's x at 25 Hz
    came out wrong by a factor 5, a vertical cross-term by 1e10; LU agrees with an
    80-bit solve to the printed digits.)

    Parameters
    ----------
    A : (n, n); B : (n, m); C : (q, n); D : (q, m) or None
    points : (k,) complex (``2 pi i f`` or ``exp(2 pi i f / fs)``)
    chunk : int
        Points per batched solve.

    Returns
    -------
    numpy.ndarray, complex, shape (k, q, m)
    """
    points = np.atleast_1d(np.asarray(points, complex))
    A, B, C = (np.asarray(x, float) for x in (A, B, C))
    q, m = C.shape[0], B.shape[1]
    out = np.zeros((points.size, q, m), complex)
    if D is not None:
        out += np.asarray(D, float)[None, :, :]
    for ix in _components(A):
        Bb, Cb = B[ix], C[:, ix]
        if not (np.any(Bb) and np.any(Cb)):
            continue
        Ab = A[np.ix_(ix, ix)]
        eye = np.eye(ix.size)
        for a in range(0, points.size, chunk):
            p = points[a:a + chunk]
            X = np.linalg.solve(p[:, None, None] * eye - Ab, Bb)
            out[a:a + chunk] += Cb @ X
    return out


def controller_frd(ctrl, points, fs=None):
    """Frequency response ``e -> u`` (k, 6, 6) of a law, closed on its own output.

    Each part is evaluated on its own state blocks (filter channels, estimator
    families) and the feedback of the applied force into the estimators is closed
    algebraically, ``U = (I - g Gu)^-1 g Ge E``.

    Returns
    -------
    K : (k, 6, 6) complex
    sensing, actuation : (6, 6)
    """
    if isinstance(ctrl, LawSwitcher):
        ctrl = ctrl.active
    eye = np.eye(6)
    if isinstance(ctrl, mm.Controller):
        A, B, C, D = _multimode_ss(ctrl, fs)
        return freqresp(A, B, C, D, points), np.asarray(ctrl.bank.sensing, float), \
            np.asarray(ctrl.bank.actuation, float)
    if isinstance(ctrl, (ModalController, HybridController)):
        mod = ctrl if isinstance(ctrl, ModalController) else ctrl.modal
        A, Be, Bu, C = _modal_open(mod, fs)
        G = freqresp(A, np.hstack([Be, Bu]), C, None, points)
        g = mod.applied_gains[None, :, None]
        Ge, Gu = g * G[:, :, :6], g * G[:, :, 6:]
        if isinstance(ctrl, ModalController):
            return np.linalg.solve(eye - Gu, Ge), mod.sensing, mod.actuation
        M = np.diag(ctrl._mask.astype(float))      # Euler DOFs taken from the modal law
        A2, B2, C2, D2 = _multimode_ss(ctrl.multimode, fs)
        K2 = freqresp(A2, B2, C2, D2, points)
        return (np.linalg.solve(eye - M @ Gu, M @ Ge + (eye - M) @ K2), mod.sensing,
                mod.actuation)
    raise TypeError(f"no linear realisation for a law of type {type(ctrl).__name__}")


def loop_frd(ctrl, model, geometry, points, fs=None, osem_reference="cage", euler=False):
    """Closed-loop response (k, 6, 12) from the sources to the test mass.

    The plant's response (LU of its 2n states) from the M0 Euler force and the
    suspension point to M0 and to the test mass, the law's :func:`controller_frd`,
    and the loop closed with 6 x 6 algebra per point::

        E   = W [Sm (P_sp,M0 - Lambda) X_sp + S N],  W = (I - Sm P_f,M0 Am K)^-1
        X_L = P_f,L Am K E + P_sp,L X_sp

    with ``Sm = S T`` and ``Am = T^T A`` (identity for the nominal matrices). Columns:
    ``SP.L .. SP.Y`` then the OSEM noises ``F1 .. SD``. With ``euler=True`` also the
    response (k, 6, 6) to a noise added to each Euler signal ``e`` (the design studies'
    "sensor input" of a channel).
    """
    n = model.n
    top, bottom, Ap, Bt, Bsp = _plant(model, geometry, fs)
    Cp = np.zeros((12, 2 * n))
    Cp[np.arange(6), top] = 1.0
    Cp[6 + np.arange(6), bottom] = 1.0
    P = freqresp(Ap, np.hstack([Bt, Bsp]), Cp, None, points)
    Pf0, Psp0, PfL, PspL = P[:, :6, :6], P[:, :6, 6:], P[:, 6:, :6], P[:, 6:, 6:]
    K, S, Act = controller_frd(ctrl, points, fs)
    T = geometry.euler_to_osem()
    Sm, Am = S @ T, T.T @ Act
    Lam = _reference_matrix(geometry, osem_reference)
    AK = Am @ K                                    # (k, 6, 6) e -> wrench
    W = np.linalg.inv(np.eye(6) - Sm @ Pf0 @ AK)
    PAKW = PfL @ AK @ W
    Hsp = PAKW @ (Sm @ (Psp0 - Lam)) + PspL
    Hn = PAKW @ S
    H = np.concatenate([Hsp, Hn], axis=2)
    return (H, PAKW) if euler else H


# -------------------------------------------------------------------------- budget
def band_edges(f_min=0.1, f_max=30.0, per_decade=10):
    """Log-spaced band edges [Hz], about ``per_decade`` bands per decade."""
    nb = max(1, int(round(math.log10(f_max / f_min) * per_decade)))
    return np.geomspace(f_min, f_max, nb + 1)


def _source_asd(f, noise_config=None):
    """(nf, 12) ASD of each source [m or rad /sqrt(Hz)] (independent)."""
    cols = [qnoise.suspoint_asd(f, d, config=noise_config) for d in DOFS]
    o = qnoise.osem_noise_asd(f, config=noise_config)
    return np.stack(cols + [o] * 6, axis=1)


def _table1(outputs):
    """Table I limits at the reference frequency and their band/slope (review.yaml)."""
    from quad_msgs_tools.review.config import load_review_config
    req = load_review_config()["requirements"]
    lim = {}
    for name in outputs:
        key = "L3." + name.split(".")[1]     # Table I is for the test mass, whatever its name
        if key in req["limits_at_10hz"]:
            lim[name] = float(req["limits_at_10hz"][key])
    return lim, req


def _poles(loop):
    lam = np.linalg.eigvals(loop["A"])
    if loop["fs"] is not None:
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = np.log(lam.astype(complex)) * loop["fs"]
    lam = lam[lam.imag >= 0]
    with np.errstate(divide="ignore"):
        tau = np.where(lam.real < 0, -1.0 / lam.real, np.inf)
    return lam.imag / _TWO_PI, tau


def _grid(f_min, f_max, n_freq, f_poles, tau, extra):
    """Log grid plus points that resolve the lightly damped closed-loop poles."""
    base = np.geomspace(f_min, f_max, int(n_freq))
    ratio = base[1] / base[0] - 1.0
    pts = [base, np.asarray(extra, float)]
    refined = []
    for fp, tp in zip(f_poles, tau):
        if not (f_min <= fp <= f_max):
            continue
        gam = 1.0 / (_TWO_PI * tp) if math.isfinite(tp) else 0.0       # half-width [Hz]
        dfl = ratio * fp
        if gam >= 4.0 * dfl:
            continue
        g = max(gam, 1e-9 * fp)
        offs = g * 2.0 ** (np.arange(-4, 2 * math.log2(2 * dfl / g) + 1) / 2.0)
        offs = offs[offs <= 2 * dfl]
        p = np.concatenate([[fp], fp + offs, fp - offs])
        refined.append((fp, gam, p))
        pts.append(p)
    f = np.unique(np.concatenate(pts))
    return f[(f >= f_min) & (f <= f_max)], refined


def _trapz(y, x):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x))) if x.size > 1 else 0.0


@dataclass
class NoiseBudget:
    """A computed budget (see :func:`compute_budget`).

    Attributes
    ----------
    law, gain_state : str
    suspension : str
    fs : float or None
        Sample rate of the sampled loop [Hz], None for the continuous one.
    frequency_hz : (nf,) [Hz]
    outputs : list of str
        Test-mass channels (``L3.L`` ... ``L3.Y``).
    sources : list of str
    asd : (nf, 6, 12) contribution of each source to each output [m or rad /sqrt(Hz)]
    total : (nf, 6) quadrature sum
    limits : {output: Table I limit at the reference frequency}
    requirement : dict, the review's ``requirements`` (reference_hz, band_hz, slope)
    lines : list of dict
        Closed-loop poles that decay slower than ``line_decay_s`` (``frequency_hz``,
        ``decay_time_s``): their lines are not in steady state in a run of that length.
    line_points : (nf,) bool, grid points that only resolve such a line
    at_hz : float; at_rel : float
    """

    law: str
    gain_state: str
    suspension: str
    fs: object
    frequency_hz: np.ndarray
    outputs: list
    sources: list
    asd: np.ndarray
    total: np.ndarray
    limits: dict
    requirement: dict
    lines: list
    line_points: np.ndarray
    at_hz: float = 10.0
    at_rel: float = 0.01
    osem_reference: str = "cage"
    notes: list = field(default_factory=list)

    def limit_curve(self, name):
        """Table I limit [m or rad /sqrt(Hz)] on the grid (nan outside its band / none)."""
        f = self.frequency_hz
        lim = self.limits.get(name)
        if lim is None:
            return np.full(f.shape, np.nan)
        lo, hi = self.requirement["band_hz"]
        c = lim * (f / self.requirement["reference_hz"]) ** self.requirement["slope"]
        return np.where((f >= lo) & (f <= hi), c, np.nan)

    def at(self, f0=None):
        """``{output: {source: ASD, 'ground', 'sensor', 'total'}}`` at ``f0`` (a grid point)."""
        f0 = self.at_hz if f0 is None else f0
        i = int(np.argmin(np.abs(self.frequency_hz - f0)))
        out = {}
        for j, name in enumerate(self.outputs):
            a = self.asd[i, j]
            d = {s: float(a[k]) for k, s in enumerate(self.sources)}
            d["ground"] = float(np.sqrt(np.sum(a[:6] ** 2)))
            d["sensor"] = float(np.sqrt(np.sum(a[6:] ** 2)))
            d["total"] = float(self.total[i, j])
            out[name] = d
        return out

    def band_mean(self, lo, hi, without_lines=False):
        """Band-mean PSD (6,) of the total, ``int PSD df / (hi - lo)`` (trapezoid).

        ``without_lines`` drops the points that resolve the slow lines (see ``lines``).
        """
        f = self.frequency_hz
        sel = (f >= lo) & (f <= hi)
        if without_lines:
            sel &= ~self.line_points
        p = self.total[sel] ** 2
        return np.array([_trapz(p[:, j], f[sel]) for j in range(p.shape[1])]) / (hi - lo)

    def bands(self, edges):
        """Band table: ``edges_hz``, ``total`` and ``total_without_lines`` (band-mean ASD,
        (nb, 6)) and ``line_fraction`` (share of the band power in the slow lines)."""
        edges = np.asarray(edges, float)
        full = np.array([self.band_mean(a, b) for a, b in zip(edges[:-1], edges[1:])])
        smooth = np.array([self.band_mean(a, b, True) for a, b in zip(edges[:-1], edges[1:])])
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.where(full > 0, np.clip(1.0 - smooth / full, 0.0, 1.0), 0.0)
        return {"edges_hz": edges, "total": np.sqrt(full), "total_without_lines": np.sqrt(smooth),
                "line_fraction": frac}


def compute_budget(law, gain_state="damping", suspension=None, fs=DEFAULT_FS, f_min=0.1,
                   f_max=30.0, n_freq=1501, line_decay_s=300.0, at_hz=10.0, at_rel=0.01,
                   osem_reference="cage", noise_config=None, model=None, geometry=None,
                   controller=None, **make_kwargs):
    """The noise budget of a law at the test mass.

    Parameters
    ----------
    law : str
        Registry name (``off``, ``velocity``, ``simple`` ... ``modal``, ``hybrid``).
    gain_state : str
        Gain state of ``config/gain_states.yaml``.
    suspension : str, optional
        Suspension YAML (path or name in config/) of the plant; default the aLIGO quad.
    fs : float or None
        Sample rate of the sampled loop [Hz] (default the suite's 256 Hz); None for the
        continuous loop of the design studies.
    f_min, f_max : float
        Band [Hz].
    n_freq : int
        Points of the log grid (more are added around lightly damped poles).
    line_decay_s : float
        Closed-loop poles slower than this [s] are listed as ``lines``.
    at_hz, at_rel : float
        Reference frequency [Hz] and the relative half-width of the band around it that
        the review averages over.
    osem_reference : {'cage', 'inertial'}
    noise_config : str or dict, optional
        Noise configuration (default config/noise.yaml).
    model, geometry : optional
        A ready model / OSEM geometry (instead of ``suspension`` / the shipped geometry).
    controller : optional
        A ready law object instead of building ``law`` (its rate must be ``fs``).
    **make_kwargs
        Passed to :func:`quad_damping.control.make_controller`.

    Returns
    -------
    NoiseBudget
    """
    if model is None:
        model = build_quad_model() if suspension is None else build_model(suspension)
    geometry = load_osem_geometry() if geometry is None else geometry
    if fs is not None:
        fs = float(fs)
        if not (math.isfinite(fs) and fs > 2 * f_max):
            raise ValueError(f"fs must exceed twice f_max = {f_max} Hz, got {fs}")
    if not 0 < f_min < at_hz < f_max:
        raise ValueError(f"need 0 < f_min < at_hz < f_max, got {f_min}, {at_hz}, {f_max}")
    ctrl = controller if controller is not None else make_controller(
        law, DEFAULT_FS if fs is None else fs, gain_state=gain_state, **make_kwargs)
    with single_threaded_blas():
        loop = budget_loop(ctrl, model, geometry, fs, osem_reference)
        fp, tau = _poles(loop)
        extra = [at_hz, at_hz * (1 - at_rel), at_hz * (1 + at_rel)]
        extra += list(band_edges(f_min, f_max))
        f, refined = _grid(f_min, f_max, n_freq, fp, tau, extra)
        pts = _TWO_PI * 1j * f if fs is None else np.exp(_TWO_PI * 1j * f / fs)
        H = loop_frd(ctrl, model, geometry, pts, fs, osem_reference)
    asd = np.abs(H) * _source_asd(f, noise_config)[:, None, :]
    total = np.sqrt(np.sum(asd ** 2, axis=2))
    lines = [{"frequency_hz": float(a), "decay_time_s": float(b)}
             for a, b in sorted(zip(fp, tau)) if f_min <= a <= f_max and b > line_decay_s]
    line_pts = np.zeros(f.size, bool)
    base_ratio = (f_max / f_min) ** (1.0 / (n_freq - 1)) - 1.0
    for fl in lines:
        fc = fl["frequency_hz"]
        gam = 1.0 / (_TWO_PI * fl["decay_time_s"]) if math.isfinite(fl["decay_time_s"]) else 0.0
        # the points that resolve the line (not the base grid beyond a few widths)
        for fr, g, p in refined:
            if fr == fc:
                line_pts |= np.isin(f, p) & (np.abs(f - fc) < 1.5 * base_ratio * fc)
        line_pts |= np.abs(f - fc) < 20.0 * gam
    lim, req = _table1(loop["outputs"])
    name = getattr(model.spec, "name", None) or (suspension or "quad_aligo")
    return NoiseBudget(law=str(law), gain_state=str(gain_state), suspension=str(name),
                       fs=fs, frequency_hz=f, outputs=loop["outputs"], sources=loop["sources"],
                       asd=asd, total=total, limits=lim, requirement=dict(req), lines=lines,
                       line_points=line_pts, at_hz=float(at_hz), at_rel=float(at_rel),
                       osem_reference=osem_reference, notes=list(NOT_MODELLED))


# ----------------------------------------------------------------------------- JSON
def _num(x, digits=6):
    """Round to ``digits`` significant digits (smaller JSON); non-finite -> None."""
    if isinstance(x, np.ndarray):
        return [_num(v, digits) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [_num(v, digits) for v in x]
    x = float(x)
    if not math.isfinite(x):
        return None
    return float(f"{x:.{digits}g}")


def budget_json(b, edges=None):
    """The JSON object of a budget (schema ``quad-budget/1``, docs/budget.md).

    ``{"schema", "law", "gain_state", "suspension", "sample_rate_hz", "osem_reference",
    "not_modelled", "lines", "at_hz", "at_band_hz", "dofs": {DOF: {"frequency_hz",
    "sources": {NAME: [...]}, "total", "limit", "at_10hz": {NAME: value, ..., "total"},
    "limit_at_10hz", "band_10hz", "bands": {"edges_hz", "total", "total_without_lines",
    "line_fraction"}}}}``.
    """
    edges = band_edges() if edges is None else np.asarray(edges, float)
    at = b.at()
    lo, hi = b.at_hz * (1 - b.at_rel), b.at_hz * (1 + b.at_rel)
    band10 = b.band_mean(lo, hi)
    band10s = b.band_mean(lo, hi, without_lines=True)
    bands = b.bands(edges)
    dofs = {}
    f_list = _num(b.frequency_hz, 8)
    for j, name in enumerate(b.outputs):
        lim = b.limits.get(name)
        dofs[name] = {
            "frequency_hz": f_list,
            "sources": {s: _num(b.asd[:, j, k]) for k, s in enumerate(b.sources)},
            "total": _num(b.total[:, j]),
            "limit": _num(b.limit_curve(name)),
            "at_10hz": {k: _num(v) for k, v in at[name].items()},
            "limit_at_10hz": None if lim is None else float(lim),
            "band_10hz": {"band_hz": [lo, hi], "total": _num(math.sqrt(band10[j])),
                          "total_without_lines": _num(math.sqrt(band10s[j]))},
            "bands": {"edges_hz": _num(edges, 8), "total": _num(bands["total"][:, j]),
                      "total_without_lines": _num(bands["total_without_lines"][:, j]),
                      "line_fraction": _num(bands["line_fraction"][:, j], 3)},
        }
    return {"schema": SCHEMA, "law": b.law, "gain_state": b.gain_state,
            "suspension": b.suspension, "sample_rate_hz": b.fs,
            "osem_reference": b.osem_reference, "units": "m/sqrt(Hz) for L, T, V; rad/sqrt(Hz) "
            "for R, P, Y", "not_modelled": list(b.notes), "lines": b.lines,
            "at_hz": b.at_hz, "at_band_hz": [lo, hi], "dofs": dofs}


def budget_set_json(budgets):
    """Several budgets in one document (``quad-budget-set/1``): ``{"schema", "budgets"}``."""
    return {"schema": SET_SCHEMA, "budgets": [budget_json(b) for b in budgets]}


# -------------------------------------------------------------------------- figures
_SOURCE_STYLE = {"ground": ("tab:blue", "-"), "sensor": ("tab:green", "--")}


def plot_budget(b, path, outputs=None):
    """pygwinc-style figure: each source, the total (black) and Table I (red), per DOF.

    Parameters
    ----------
    b : NoiseBudget
    path : str or Path
        PNG to write.
    outputs : sequence of str, optional
        Channels to draw (default all six; one gets a single large panel).
    """
    from quad_damping.design.plotting import pyplot
    plt = pyplot()
    outputs = list(b.outputs if outputs is None else outputs)
    one = len(outputs) == 1
    fig, axes = plt.subplots(1 if one else 2, 1 if one else 3, figsize=(7, 5) if one else (14, 8),
                             squeeze=False)
    f = b.frequency_hz
    cmap = plt.get_cmap("tab20")
    for ax, name in zip(axes.ravel(), outputs):
        j = b.outputs.index(name)
        for k, s in enumerate(b.sources):
            y = b.asd[:, j, k]
            if np.max(y) <= 0:
                continue
            ax.loglog(f, y, lw=0.9, ls="-" if s.startswith("ground") else "--",
                      color=cmap(k % 20), label=s)
        ax.loglog(f, b.total[:, j], "k", lw=2.2, label="total")
        lc = b.limit_curve(name)
        if np.isfinite(lc).any():
            ax.loglog(f, lc, "r", lw=2.5, label="Table I")
        for ln in b.lines:
            ax.axvline(ln["frequency_hz"], color="0.6", lw=0.6, ls=":")
        ax.set_xlim(f[0], f[-1])
        top = np.nanmax(b.total[:, j])
        ax.set_ylim(max(top * 1e-18, np.nanmin(b.total[:, j]) * 1e-2), top * 10)
        ax.grid(True, which="both", alpha=0.3)
        unit = "m" if name.split(".")[1] in "LTV" else "rad"
        ax.set_ylabel(f"{name} [{unit}/rtHz]")
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"{name}: {b.law} ({b.gain_state})", fontsize=10)
    axes.ravel()[0].legend(fontsize=6, ncol=2, loc="lower left")
    rate = "continuous" if b.fs is None else f"sampled at {b.fs:g} Hz"
    fig.suptitle(f"noise budget at the test mass, {b.suspension}\nlaw {b.law}, gain state "
                 f"{b.gain_state} ({rate}); dotted: undamped lines", fontsize=9 if one else 11)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


# ------------------------------------------------------------------------------ CLI
def add_subcommands(subparsers):
    """Add ``budget`` to the ``quad-design`` argument parser."""
    p = subparsers.add_parser(
        "budget", help="noise budget at the test mass: each source's ASD, total, Table I")
    p.add_argument("--law", default=None,
                   help="control law (a registry name), or several separated by commas")
    p.add_argument("--gain-state", default="damping",
                   help="gain state (config/gain_states.yaml), or several separated by commas "
                        "(default damping)")
    p.add_argument("--suspension", default=None,
                   help="suspension YAML of the plant (path or name in config/; default the "
                        "aLIGO quad)")
    p.add_argument("--fs", type=float, default=DEFAULT_FS,
                   help=f"sample rate of the sampled loop [Hz] (default {DEFAULT_FS:g}, the "
                        "suite's); 0 for the continuous loop of the design studies")
    p.add_argument("--json", action="store_true",
                   help="print the budget as JSON (schema quad-budget/1; several: quad-budget-set/1)")
    p.add_argument("--out", metavar="FILE", help="also write the JSON to FILE")
    p.add_argument("--plots", metavar="DIR", help="write PNG budgets to DIR")
    p.add_argument("--review", metavar="BAG",
                   help="review BAG (quad-review) with the budget of every law and gain state "
                        "that ran in it, computed here at the bag's rate (--law is then "
                        "not needed); --json prints the review's JSON")
    p.add_argument("--report", metavar="DIR", help="with --review: the review's HTML report")
    p.set_defaults(func=run_budget)
    return p


def _fmt(v):
    return "-" if v is None else f"{v:.3g}"


def _plant_of(suspension):
    """Model and OSEM geometry of ``--suspension`` (None, None: the shipped quad)."""
    if not suspension:
        return None, None
    try:
        from quad_plant_sim import suspension as qsus
    except ImportError:                       # a suite without per-suspension layouts
        return build_model(suspension), None
    sus = qsus.load(suspension)
    return sus.model, sus.geometry


def _compute(law, gs, fs, model, geometry):
    from quad_damping.control.law import ControllerError
    try:
        return compute_budget(law, gs, fs=fs, model=model, geometry=geometry)
    except ControllerError as exc:            # names the valid laws / gain states
        raise ValueError(str(exc)) from None


def review_provider(model=None, geometry=None):
    """A budget provider for :func:`quad_msgs_tools.review.review_bag`: computes the
    budget (``quad-budget/1`` dict) of the law and gain state that ran, at the bag's rate.
    The law ``off`` (supervisor SAFE, TRIPPED) is the open loop."""
    cache = {}

    def provider(law, gain_state, fs):
        gs = "damping" if gain_state in (None, "-", "unknown") else gain_state
        key = (law, gs, fs)
        if key not in cache:
            try:
                cache[key] = budget_json(_compute(law, gs, fs, model, geometry))
            except ValueError:
                cache[key] = None
        return cache[key]
    return provider


def _run_review(args, model, geometry):
    from quad_msgs_tools.review import review_bag, summary_text, to_json, write_report
    res, rv = review_bag(args.review, budgets=review_provider(model, geometry))
    if args.report:
        res["report"] = str(write_report(res, rv, args.report))
    print(to_json(res) if args.json else summary_text(res))
    return 0


def run_budget(args):
    """``quad-design budget``: returns the exit code."""
    model, geometry = _plant_of(getattr(args, "suspension", None))
    if getattr(args, "review", None):
        return _run_review(args, model, geometry)
    if not args.law:
        raise ValueError("--law is required (or --review BAG)")
    laws = [s for s in args.law.split(",") if s]
    states = [s for s in args.gain_state.split(",") if s]
    fs = None if not args.fs else float(args.fs)
    budgets = [_compute(law, gs, fs, model, geometry) for law in laws for gs in states]
    doc = budget_json(budgets[0]) if len(budgets) == 1 else budget_set_json(budgets)
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(doc, fh)
    if args.plots:
        os.makedirs(args.plots, exist_ok=True)
        for b in budgets:
            plot_budget(b, os.path.join(args.plots, f"budget_{b.law}_{b.gain_state}.png"))
            plot_budget(b, os.path.join(args.plots, f"budget_{b.law}_{b.gain_state}_x.png"),
                        outputs=[b.outputs[0]])
    if args.json:
        json.dump(doc, sys.stdout)
        print()
        return 0
    for b in budgets:
        rate = "continuous loop" if b.fs is None else f"sampled loop at {b.fs:g} Hz"
        print(f"noise budget: law {b.law}, gain state {b.gain_state}, {b.suspension}, {rate}")
        print(f"  at {b.at_hz:g} Hz [m or rad /sqrt(Hz)]")
        print(f"  {'DOF':6s} {'total':>9s} {'ground':>9s} {'sensors':>9s} {'Table I':>9s} "
              f"{'ratio':>7s}  largest source")
        for name, d in b.at().items():
            lim = b.limits.get(name)
            big = max((s for s in b.sources), key=lambda s: d[s])
            print(f"  {name:6s} {_fmt(d['total']):>9s} {_fmt(d['ground']):>9s} "
                  f"{_fmt(d['sensor']):>9s} {_fmt(lim):>9s} "
                  f"{_fmt(d['total'] / lim) if lim else '-':>7s}  {big}")
        if b.lines:
            print("  undamped lines (not in steady state in a run shorter than their decay): "
                  + ", ".join(f"{ln['frequency_hz']:.3f} Hz ({ln['decay_time_s']:.3g} s)"
                              for ln in b.lines))
        print("  not modelled: " + "; ".join(b.notes))
    return 0
