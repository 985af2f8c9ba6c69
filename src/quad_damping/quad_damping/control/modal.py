"""Modal damping with an LQR-designed state estimator (Strain & Shapiro 2012, Sec. V).

The pieces, in signal order:

1. :func:`modal_decomposition` -- eigenvectors ``Phi`` of ``M^-1 K`` (unit 2-norm columns,
   as MATLAB's ``eig`` returns them, which is the basis the paper's ``R`` refers to),
   the diagonal modal mass and stiffness, ``q = Phi^-1 x`` and ``P = (Phi^-1)^T Pm``
   restricted to the top-mass DOFs (no damping actuation below M0).
2. :func:`find_families` -- modes grouped into estimator families from the model's
   symmetry (which Euler DOFs couple) and each mode's participation (its dominant DOF);
   the two highest modes of the suspension are left undamped.
3. :func:`damping_filter_zpk` -- the per-mode damping filter of Eq. (7), and
   :func:`mode_gain_for_damping` -- its gain ``k`` for a target closed-loop damping ratio.
4. :func:`design_estimator_gain` -- the observer gain ``Lm`` of Eq. (8) from LQR duality
   (``scipy.linalg.solve_continuous_are``), ``Q = diag(1/omega_i^2)``, ``R`` per channel.
5. :class:`ModalDesign` -- all families together as one continuous-time controller
   (Euler top-mass signals and applied Euler force in, Euler force out), and its exact
   discrete-time realisation; :class:`ModalController` / :class:`HybridController` --
   the step()/block() objects the damping node runs.

No rclpy here: pure numerics.
"""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.signal
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_damping.control.filters import Cascade, FilterModule, discretize
from quad_damping.control.gain_states import gain_state_multipliers, load_gain_states
from quad_damping.control.multimode import make_filter_law

__all__ = [
    "ModalDecomposition", "modal_decomposition", "dof_coupling_groups", "find_families",
    "damping_filter_module", "damping_filter_zpk", "damping_filter_tf", "mode_gain_for_damping",
    "design_estimator_gain", "FamilyDesign", "ModalDesign", "design_modal",
    "load_modal_config", "validate_modal_config", "model_of", "ModalController", "HybridController",
    "make_modal_controller", "make_hybrid_controller", "make_modal_law", "make_hybrid_law",
]

_TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------------------
# Modal decomposition
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ModalDecomposition:
    """Modal basis of ``M x'' + C x' + K x = P``.

    Attributes
    ----------
    dof_names : tuple of str
        ``n`` generalised coordinates ``STAGE.DOF``.
    Phi : ndarray, shape (n, n)
        Eigenvectors of ``M^-1 K`` as columns, unit 2-norm, sorted by frequency, sign
        fixed so that the largest-magnitude component is positive.
    Phi_inv : ndarray, shape (n, n)
        ``Phi^-1``; ``q = Phi_inv @ x``.
    modal_mass, modal_stiffness, modal_damping : ndarray, shape (n,)
        Diagonals of ``Phi^T M Phi`` [kg-like], ``Phi^T K Phi`` [N/m-like] and of
        ``Phi^T C Phi`` (the off-diagonal part of the latter is dropped).
    frequencies_hz : ndarray, shape (n,)
    top_index : ndarray of int, shape (6,)
        Positions of the top-stage DOFs (``L, T, V, R, P, Y`` order) in ``dof_names``.
    """

    dof_names: tuple
    Phi: np.ndarray
    Phi_inv: np.ndarray
    modal_mass: np.ndarray
    modal_stiffness: np.ndarray
    modal_damping: np.ndarray
    frequencies_hz: np.ndarray
    top_index: np.ndarray
    mass_matrix: np.ndarray = field(repr=False)

    @property
    def n(self):
        """Number of generalised coordinates (and of modes)."""
        return len(self.dof_names)

    @property
    def omega(self):
        """Mode angular frequencies [rad/s], shape (n,)."""
        return _TWO_PI * self.frequencies_hz

    def to_modal(self, x):
        """``q = Phi^-1 x`` for ``x`` of shape (n,) or (n, k)."""
        return self.Phi_inv @ np.asarray(x, dtype=float)

    def modal_to_forces(self, Pm):
        """``P = (Phi^-1)^T Pm``: generalised forces (n,) from modal forces (n,)."""
        return self.Phi_inv.T @ np.asarray(Pm, dtype=float)

    def top_projection(self, modes=None):
        """Top-mass Euler force per unit modal force, the M0 rows of ``(Phi^-1)^T``.

        Parameters
        ----------
        modes : sequence of int, optional
            Mode indices (columns); all modes by default.

        Returns
        -------
        ndarray, shape (6, len(modes))
        """
        cols = np.arange(self.n) if modes is None else np.asarray(modes, dtype=int)
        return self.Phi_inv.T[np.ix_(self.top_index, cols)]

    def top_modal_input(self, modes=None):
        """Modal force per unit top-mass Euler force, ``Phi^T S^T``: shape (len(modes), 6)."""
        cols = np.arange(self.n) if modes is None else np.asarray(modes, dtype=int)
        return self.Phi[np.ix_(self.top_index, cols)].T

    def actuation_efficiency(self, modes=None):
        """Diagonal of ``Phi^T S^T S (Phi^-1)^T``: how much of a modal force survives the
        restriction to the top mass (1 would be true modal actuation). Shape (len(modes),)."""
        cols = np.arange(self.n) if modes is None else np.asarray(modes, dtype=int)
        return np.einsum("ij,ji->i", self.top_modal_input(cols), self.top_projection(cols))

    def participation(self):
        """Kinetic-energy fraction of each mode in each Euler DOF kind.

        Returns
        -------
        ndarray, shape (n_modes, 6)
            Row ``i``: share of ``phi_i^T M phi_i`` carried by the DOFs of kind
            ``L, T, V, R, P, Y`` (summed over stages); rows sum to 1.
        """
        kinds = np.array([DOFS.index(name.split(".")[1]) for name in self.dof_names])
        energy = self.Phi * (self.mass_matrix @ self.Phi)     # (n, modes), per DOF
        share = np.zeros((self.n, len(DOFS)))
        for k in range(len(DOFS)):
            share[:, k] = energy[kinds == k, :].sum(axis=0)
        return share / share.sum(axis=1, keepdims=True)


def _top_indices(dof_names):
    names = list(dof_names)
    top = names[0].split(".")[0]
    try:
        return np.array([names.index(f"{top}.{d}") for d in DOFS], dtype=int)
    except ValueError as exc:
        raise ValueError(f"the top stage {top!r} must have all six DOFs {DOFS}") from exc


def modal_decomposition(M, K, dof_names, C=None):
    """Modal decomposition of a suspension model.

    Parameters
    ----------
    M, K : array_like, shape (n, n)
        Symmetric mass (positive definite) and stiffness matrices [SI].
    dof_names : sequence of str
        ``n`` names ``STAGE.DOF``; the first stage is the actuated top mass.
    C : array_like, shape (n, n), optional
        Viscous damping matrix; only its modal diagonal is kept.

    Returns
    -------
    ModalDecomposition

    Raises
    ------
    ValueError
        Shapes disagree, ``M`` is not positive definite or a mode is not oscillatory.
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    n = len(dof_names)
    if M.shape != (n, n) or K.shape != (n, n):
        raise ValueError(f"M {M.shape} and K {K.shape} must both be ({n}, {n}) for {n} DOF names")
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(K))):
        raise ValueError("M and K must be finite")
    Ms, Ks = 0.5 * (M + M.T), 0.5 * (K + K.T)
    try:
        w2, V = scipy.linalg.eigh(Ks, Ms)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"mass matrix is not positive definite: {exc}") from exc
    if np.any(w2 <= 0):
        raise ValueError(f"non-oscillatory mode(s): omega^2 = {w2[w2 <= 0]}")
    V = V / np.linalg.norm(V, axis=0)
    big = np.argmax(np.abs(V), axis=0)
    V = V * np.sign(V[big, np.arange(n)])
    Mm = np.diag(V.T @ M @ V).copy()
    Km = np.diag(V.T @ K @ V).copy()
    Cm = np.zeros(n) if C is None else np.diag(V.T @ np.asarray(C, float) @ V).copy()
    return ModalDecomposition(
        dof_names=tuple(dof_names), Phi=V, Phi_inv=np.linalg.inv(V), modal_mass=Mm,
        modal_stiffness=Km, modal_damping=Cm, frequencies_hz=np.sqrt(w2) / _TWO_PI,
        top_index=_top_indices(dof_names), mass_matrix=M)


# --------------------------------------------------------------------------------------
# Families
# --------------------------------------------------------------------------------------
def dof_coupling_groups(M, K, dof_names, rtol=1e-9):
    """Euler DOF kinds that the model's mass and stiffness matrices couple.

    Two kinds are in one group when any entry of ``M`` or ``K`` links a coordinate of one
    to a coordinate of the other (relative to the diagonal); a symmetric quad gives
    ``[('L','P'), ('T','R'), ('V',), ('Y',)]``.

    Returns
    -------
    list of tuple of str
        Groups in ``DOFS`` order of their first member.
    """
    kinds = [name.split(".")[1] for name in dof_names]
    parent = {d: d for d in DOFS}

    def root(d):
        while parent[d] != d:
            d = parent[d]
        return d

    for A in (np.asarray(M, float), np.asarray(K, float)):
        d = np.sqrt(np.abs(np.diag(A)))
        scale = np.outer(d, d)
        scale[scale == 0] = 1.0
        ii, jj = np.nonzero(np.abs(A) > rtol * scale)
        for i, j in zip(ii, jj):
            a, b = root(kinds[i]), root(kinds[j])
            if a != b:
                parent[b] = a
    groups = {}
    for d in DOFS:
        if d in kinds:
            groups.setdefault(root(d), []).append(d)
    return [tuple(g) for g in sorted(groups.values(), key=lambda g: DOFS.index(g[0]))]


def find_families(decomp, grouping, n_undamped=2):
    """Assign the damped modes to estimator families.

    Each mode goes to the family whose DOF kinds carry the largest share of its kinetic
    energy (:meth:`ModalDecomposition.participation`); the ``n_undamped`` highest modes
    of the whole suspension are left out.

    Parameters
    ----------
    decomp : ModalDecomposition
    grouping : dict of str -> sequence of str
        Family name -> the Euler DOF kinds it owns, e.g.
        ``{'L': ['L'], 'V': ['V'], 'Y': ['Y'], 'TRP': ['T', 'R', 'P']}``; every kind
        must belong to exactly one family.
    n_undamped : int
        Number of highest modes not damped (the paper: 2).

    Returns
    -------
    dict of str -> ndarray of int
        Family -> indices of its damped modes, ascending frequency. Families that get no
        mode are dropped.
    """
    owner = {}
    for fam, kinds in grouping.items():
        for k in kinds:
            if k not in DOFS:
                raise ValueError(f"family {fam!r}: unknown DOF kind {k!r} (expected one of {DOFS})")
            if k in owner:
                raise ValueError(f"DOF kind {k!r} is in both families {owner[k]!r} and {fam!r}")
            owner[k] = fam
    missing = [k for k in DOFS if k not in owner]
    if missing:
        raise ValueError(f"DOF kinds {missing} belong to no family")
    if not 0 <= int(n_undamped) < decomp.n:
        raise ValueError(f"n_undamped must be in [0, {decomp.n}), got {n_undamped}")
    share = decomp.participation()
    fams = list(grouping)
    fam_share = np.stack([share[:, [DOFS.index(k) for k in grouping[f]]].sum(axis=1)
                          for f in fams], axis=1)
    label = np.argmax(fam_share, axis=1)
    damped = np.argsort(decomp.frequencies_hz)[: decomp.n - int(n_undamped)]
    out = {}
    for j, f in enumerate(fams):
        idx = np.sort(damped[label[damped] == j])
        if idx.size:
            out[f] = idx
    return out


# --------------------------------------------------------------------------------------
# Damping filter (Eq. 7) and its gain
# --------------------------------------------------------------------------------------
def damping_filter_module(f_mode, k=1.0, lp_ratio=2.5, lp_angle_deg=10.0, notch_hz=10.0,
                          notch_depth=10.0, notch_q=10.0):
    """The per-mode damping filter as a :class:`quad_damping.control.filters.FilterModule`.

    ``G(s) = k s (s^2 + 2 w_n z_z s + w_n^2) / ((s^2 + 2 w_lp sin(a) s + w_lp^2)
    (s^2 + 2 w_n z_p s + w_n^2))`` with ``w_lp = 2 pi lp_ratio f_mode``, ``z_z = 1/(2 Q)``
    and ``z_p = depth z_z``: a zero at 0 Hz, a low-pass pole pair ``a`` degrees off the
    imaginary axis and a notch at ``notch_hz``. The default ``a = 10`` degrees reproduces
    Eq. (7) (``5.455 = 2 w_lp sin 10 deg``; the paper's text says 20); depth 10 and Q 10
    put the notch zeros 2.87 and its poles 30 degrees off the imaginary axis.

    Parameters
    ----------
    f_mode : float
        Mode frequency [Hz].
    k : float
        The paper's gain ``k`` (the numerator multiplier of Eq. (7)), [modal force per
        modal displacement, s^-1 scaled]; the module's unit-factor gain is ``k / w_lp^2``.

    Returns
    -------
    FilterModule
    """
    if not (np.isfinite(f_mode) and f_mode > 0):
        raise ValueError(f"mode frequency must be positive and finite, got {f_mode}")
    if not (0.0 < lp_angle_deg < 90.0):
        raise ValueError(f"low-pass angle must be in (0, 90) degrees, got {lp_angle_deg}")
    if not (notch_depth >= 1 and notch_q > 0 and notch_hz > 0 and lp_ratio > 0):
        raise ValueError("need notch depth >= 1, notch Q > 0, notch and low-pass frequencies > 0")
    if not np.isfinite(k):
        raise ValueError(f"gain must be finite, got {k}")
    f_lp = lp_ratio * f_mode
    q_lp = 1.0 / (2.0 * np.sin(np.deg2rad(lp_angle_deg)))
    q_p = notch_q / notch_depth
    return FilterModule(zeros=[0.0, [notch_hz, notch_q]], poles=[[f_lp, q_lp], [notch_hz, q_p]],
                        gain=float(k) / (_TWO_PI * f_lp) ** 2, name=f"modal {f_mode:.4g} Hz")


def damping_filter_zpk(f_mode, k=1.0, **shape):
    """Continuous zeros, poles [rad/s] and gain of :func:`damping_filter_module`."""
    return damping_filter_module(f_mode, k, **shape).zpk()


def damping_filter_tf(f_mode, k=1.0, **shape):
    """Numerator and denominator (descending powers of s) of :func:`damping_filter_zpk`."""
    z, p, kk = damping_filter_zpk(f_mode, k, **shape)
    b, a = scipy.signal.zpk2tf(z, p, kk)
    return np.real(b), np.real(a)


def _branch_damping(den_plant, num_f, den_f, gain, w0):
    """Damping ratio of the closed-loop root nearest the mode at ``w0``."""
    poly = np.polyadd(np.polymul(den_plant, den_f), gain * num_f)
    r = np.roots(poly)
    r = r[np.imag(r) > 0]
    s = r[np.argmin(np.abs(np.abs(r) - w0))]
    return -np.real(s) / np.abs(s)


def mode_gain_for_damping(f_mode, modal_mass, modal_stiffness, efficiency, zeta,
                          modal_damping=0.0, **shape):
    """Gain ``k`` of one mode's damping filter for a closed-loop damping ratio ``zeta``.

    Full-state SISO loop of the mode alone: ``Mm q'' + Cm q' + Km q = -b G(s) q`` with
    ``b`` the top-mass actuation efficiency; ``k`` is found by root finding on the
    damping ratio of the mode's closed-loop root.

    Parameters
    ----------
    f_mode : float
        Mode frequency [Hz] (sets the filter shape).
    modal_mass, modal_stiffness, modal_damping : float
        Diagonal modal quantities of the mode.
    efficiency : float
        ``b > 0`` (:meth:`ModalDecomposition.actuation_efficiency`).
    zeta : float
        Target damping ratio, ``0 < zeta <= 0.5``.

    Returns
    -------
    float
        ``k``.

    Raises
    ------
    ValueError
        If the target cannot be reached by this filter shape.
    """
    if not (0.0 < zeta <= 0.5):
        raise ValueError(f"target damping ratio must be in (0, 0.5], got {zeta}")
    if not efficiency > 0:
        raise ValueError(f"actuation efficiency must be > 0, got {efficiency} (mode not "
                         "controllable from the top mass)")
    b_f, a_f = damping_filter_tf(f_mode, 1.0, **shape)
    w0 = _TWO_PI * f_mode
    den_p = np.array([modal_mass, modal_damping, modal_stiffness])
    num = efficiency * b_f

    def err(logk):
        return _branch_damping(den_p, num, a_f, 10.0 ** logk, w0) - zeta

    # velocity-damping estimate: k |F(j w0)| b / (w0 Mm) = 2 zeta w0
    F0 = np.polyval(b_f, 1j * w0) / np.polyval(a_f, 1j * w0)
    k0 = 2 * zeta * w0 * modal_mass * w0 / (efficiency * abs(F0))
    lo, hi = np.log10(k0) - 2, np.log10(k0) + 1.5
    grid = np.linspace(lo, hi, 36)
    vals = np.array([err(g) for g in grid])
    idx = np.nonzero((vals[:-1] < 0) & (vals[1:] >= 0))[0]
    if idx.size == 0:
        raise ValueError(f"mode at {f_mode:.4g} Hz: damping ratio {zeta} not reachable with "
                         f"this filter (max {vals.max() + zeta:.3g})")
    i = idx[0]
    return float(10.0 ** scipy.optimize.brentq(err, grid[i], grid[i + 1], xtol=1e-10))


# --------------------------------------------------------------------------------------
# Estimator (Eq. 8)
# --------------------------------------------------------------------------------------
def design_estimator_gain(Am, Cm, Q, R):
    """Observer gain ``Lm`` of Eq. (8) by LQR duality.

    Solves the continuous algebraic Riccati equation of the dual regulator problem
    ``(Am^T, Cm^T, Q, R)`` with :func:`scipy.linalg.solve_continuous_are`; then
    ``Lm = P Cm^T R^-1`` and ``Am - Lm Cm`` is Hurwitz.

    Parameters
    ----------
    Am : ndarray, shape (ns, ns)
    Cm : ndarray, shape (ny, ns)
    Q : ndarray, shape (ns, ns)
        Symmetric positive semi-definite state weight.
    R : float or ndarray, shape (ny,) or (ny, ny)
        Measurement weight; scalar or diagonal entries must be > 0.

    Returns
    -------
    ndarray, shape (ns, ny)
    """
    Am = np.asarray(Am, float)
    Cm = np.atleast_2d(np.asarray(Cm, float))
    ny = Cm.shape[0]
    R = np.asarray(R, float)
    if R.ndim == 0:
        R = np.eye(ny) * float(R)
    elif R.ndim == 1:
        R = np.diag(R)
    if R.shape != (ny, ny):
        raise ValueError(f"R must be scalar, ({ny},) or ({ny}, {ny}), got shape {R.shape}")
    if not np.all(np.isfinite(R)) or np.any(np.linalg.eigvalsh(0.5 * (R + R.T)) <= 0):
        raise ValueError(f"R must be finite and positive definite, got {np.diag(R)}")
    P = scipy.linalg.solve_continuous_are(Am.T, Cm.T, Q, R)
    return P @ Cm.T @ np.linalg.inv(R)


# --------------------------------------------------------------------------------------
# Design: all families as one controller
# --------------------------------------------------------------------------------------
@dataclass
class FamilyDesign:
    """One estimator family: its modes, channels, weights, gains and observer."""

    name: str
    modes: np.ndarray            # indices into the decomposition, ascending frequency
    channels: np.ndarray         # top-mass Euler DOF indices (0..5) the estimator reads
    R: np.ndarray                # (len(channels),) measurement weights
    zeta: np.ndarray             # (m,) target damping ratios
    k: np.ndarray                # (m,) filter gains
    Am: np.ndarray               # (2m, 2m)
    Bm: np.ndarray               # (2m, 6) per unit top-mass Euler force
    Cm: np.ndarray               # (nch, 2m)
    Lm: np.ndarray               # (2m, nch)

    def observer_poles(self):
        """Poles of ``Am - Lm Cm`` [rad/s]."""
        return np.linalg.eigvals(self.Am - self.Lm @ self.Cm)


def load_modal_config(path=None):
    """Read ``config/modal_design.yaml`` (or ``path``) and return the ``modal`` mapping."""
    from quad_msgs_tools.paths import config_path
    p = config_path(path or "modal_design.yaml")
    with open(p) as fh:
        data = yaml.safe_load(fh)
    if not isinstance(data, dict) or "modal" not in data:
        raise ValueError(f"{p}: expected a top-level 'modal' mapping")
    return data["modal"]


_REQUIRED = ("n_undamped", "filter", "target_decay_time_s", "max_damping_ratio", "families")


def validate_modal_config(cfg):
    """Check a ``modal`` design mapping; raise ``ValueError`` naming what is wrong.

    Returns
    -------
    dict
        ``cfg`` itself.
    """
    if not isinstance(cfg, dict):
        raise ValueError(f"modal design config must be a mapping, got {type(cfg).__name__}")
    missing = [k for k in _REQUIRED if k not in cfg]
    if missing:
        raise ValueError(f"modal design config lacks {missing}")
    fams = cfg["families"]
    if not isinstance(fams, dict) or not fams:
        raise ValueError("modal design 'families' must be a non-empty mapping")
    for name, spec in fams.items():
        if not isinstance(spec, dict) or "dofs" not in spec or "R" not in spec:
            raise ValueError(f"family {name!r} needs 'dofs' and 'R'")
        dofs = list(spec["dofs"])
        R = np.atleast_1d(np.asarray(spec["R"], dtype=float))
        if R.size not in (1, len(dofs)):
            raise ValueError(f"family {name!r}: R has {R.size} values for {len(dofs)} channels")
        if not np.all(np.isfinite(R)) or np.any(R <= 0):
            raise ValueError(f"family {name!r}: R must be finite and > 0, got {R.tolist()}")
        tau = spec.get("target_decay_time_s")
        if tau is not None and not (np.isfinite(float(tau)) and float(tau) > 0):
            raise ValueError(f"family {name!r}: target_decay_time_s must be > 0, got {tau}")
    if not isinstance(cfg["filter"], dict):
        raise ValueError("modal design 'filter' must be a mapping of damping_filter_module keywords")
    bad = set(cfg["filter"]) - {"lp_ratio", "lp_angle_deg", "notch_hz", "notch_depth", "notch_q"}
    if bad:
        raise ValueError(f"unknown filter keys {sorted(bad)}")
    n = cfg["n_undamped"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"n_undamped must be an integer >= 0, got {n!r}")
    return cfg


def model_of(cfg):
    """The suspension model a modal design config is for (its ``suspension`` entry).

    Parameters
    ----------
    cfg : dict
        ``modal`` mapping; ``suspension`` names a config file (default
        ``quad_aligo.yaml``, the cached nominal quad).

    Returns
    -------
    quad_plant_sim.model.SuspensionModel
    """
    name = cfg.get("suspension", "quad_aligo.yaml")
    from quad_plant_sim.model import build_model, build_quad_model
    if name == "quad_aligo.yaml":
        return build_quad_model()
    from quad_plant_sim.config import load_suspension
    return build_model(load_suspension(name))


def _merge(base, over):
    out = copy.deepcopy(base)
    for key, val in (over or {}).items():
        if isinstance(val, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], val)
        else:
            out[key] = copy.deepcopy(val)
    return out


def _target_zetas(freqs_hz, cfg):
    """Target damping ratios: just enough for ``target_decay_time_s``, at most zeta_max.

    ``zeta_i = min(zeta_max, 1 / (tau omega_i))`` -- a 1/e time of ``tau`` for every mode,
    which gives the lower modes the higher ratios, as the paper wants.
    """
    tau = float(cfg["target_decay_time_s"])
    zmax = float(cfg["max_damping_ratio"])
    zmin = float(cfg.get("min_damping_ratio", 0.0))
    if not (tau > 0 and 0 < zmax <= 0.2 + 1e-12):
        raise ValueError(f"target_decay_time_s must be > 0 and max_damping_ratio in (0, 0.2], "
                         f"got {tau}, {zmax}")
    return np.clip(1.0 / (tau * _TWO_PI * np.asarray(freqs_hz)), zmin, zmax)


class ModalDesign:
    """The continuous-time modal controller of a model: all families, filters and gains.

    Build with :func:`design_modal`. Inputs are the top-mass Euler signals ``e`` (6,)
    [m, rad] and the applied top-mass Euler force ``u`` (6,) [N, N m]; the output is the
    raw (gain-state 1) Euler force demand (6,).
    """

    def __init__(self, decomp, families, cfg, coupling_groups=None):
        self.decomp = decomp
        self.families = families          # dict name -> FamilyDesign
        self.cfg = cfg
        #: Euler DOF kinds the model's M and K couple (:func:`dof_coupling_groups`).
        self.coupling_groups = coupling_groups

    # ---- bookkeeping
    @property
    def damped_modes(self):
        """Indices of all damped modes (every family), ascending."""
        return np.sort(np.concatenate([f.modes for f in self.families.values()]))

    def summary(self):
        """JSON-friendly description: ``{"coupling_groups": [...], "families": {...}}``."""
        fams = {}
        for name, f in self.families.items():
            fams[name] = {
                "modes_hz": [round(float(x), 5) for x in self.decomp.frequencies_hz[f.modes]],
                "channels": [DOFS[c] for c in f.channels],
                "R": [float(r) for r in f.R],
                "zeta": [float(z) for z in f.zeta],
                "k": [float(k) for k in f.k],
            }
        groups = None if self.coupling_groups is None else ["/".join(g) for g in self.coupling_groups]
        return {"coupling_groups": groups, "families": fams}

    def with_R(self, R_by_family):
        """A copy with new measurement weights for some families (observer redesigned)."""
        fams = dict(self.families)
        for name, R in R_by_family.items():
            if name not in fams:
                raise KeyError(f"no family {name!r}; have {list(fams)}")
            old = fams[name]
            Rv = np.broadcast_to(np.asarray(R, float), old.R.shape).copy()
            Lm = design_estimator_gain(old.Am, old.Cm,
                                       _q_weight(self.decomp, old.modes, self.cfg.get("Q_states", "both")), Rv)
            fams[name] = FamilyDesign(old.name, old.modes, old.channels, Rv, old.zeta, old.k,
                                      old.Am, old.Bm, old.Cm, Lm)
        return ModalDesign(self.decomp, fams, self.cfg, self.coupling_groups)

    # ---- state space
    def filter_module(self, family, j):
        """Mode ``j`` of ``family``'s damping filter (a :class:`FilterModule`)."""
        f = self.families[family]
        return damping_filter_module(self.decomp.frequencies_hz[f.modes[j]], f.k[j],
                                     **self.cfg["filter"])

    def continuous_ss(self, families=None):
        """Continuous realisation ``(A, Be, Bu, C)`` of the controller.

        ``x' = A x + Be e + Bu u``, ``u_raw = C x`` (no direct feedthrough).

        Parameters
        ----------
        families : sequence of str, optional
            Subset of families to include (default all).

        Returns
        -------
        A : ndarray (nx, nx); Be, Bu : ndarray (nx, 6); C : ndarray (6, nx)
        """
        names = list(self.families) if families is None else list(families)
        blocks_A, blocks_Be, blocks_Bu, blocks_C = [], [], [], []
        for name in names:
            f = self.families[name]
            m = f.modes.size
            Ao = f.Am - f.Lm @ f.Cm
            Le = np.zeros((2 * m, 6))
            Le[:, f.channels] = f.Lm
            # filters: one continuous state space per mode, driven by q_hat_j
            fA, fB, fC = [], [], []
            for j in range(m):
                a, b, c, d = Cascade([self.filter_module(name, j)]).state_space()
                if np.any(np.abs(d) > 0):
                    raise RuntimeError("damping filter must be strictly proper")
                fA.append(a), fB.append(b[:, 0]), fC.append(c[0])
            nf = sum(a.shape[0] for a in fA)
            Af = scipy.linalg.block_diag(*fA)
            Bf = np.zeros((nf, 2 * m))
            Cf = np.zeros((m, nf))
            r = 0
            for j in range(m):
                s = fA[j].shape[0]
                Bf[r:r + s, j] = fB[j]            # input q_hat_j (the displacement)
                Cf[j, r:r + s] = fC[j]
                r += s
            # u_raw = -Pproj Pm (negative feedback: Pm = -G q)
            Pproj = self.decomp.top_projection(f.modes)          # (6, m)
            A = np.block([[Ao, np.zeros((2 * m, nf))], [Bf, Af]])
            blocks_A.append(A)
            blocks_Be.append(np.vstack([Le, np.zeros((nf, 6))]))
            blocks_Bu.append(np.vstack([f.Bm, np.zeros((nf, 6))]))
            blocks_C.append(np.hstack([np.zeros((6, 2 * m)), -Pproj @ Cf]))
        return (scipy.linalg.block_diag(*blocks_A), np.vstack(blocks_Be),
                np.vstack(blocks_Bu), np.hstack(blocks_C))

    def closed_controller_ss(self, gains=None, families=None):
        """Controller with its own output fed back as the applied force: ``e -> u``.

        Parameters
        ----------
        gains : array_like, shape (6,), optional
            Per-DOF gain-state multipliers on the Euler output (default ones).

        Returns
        -------
        A, B, C : ndarrays; ``x' = A x + B e``, ``u = C x``.
        """
        A, Be, Bu, C = self.continuous_ss(families)
        g = np.ones(6) if gains is None else np.asarray(gains, float)
        Cg = g[:, None] * C
        return A + Bu @ Cg, Be, Cg

    def discrete_ss(self, fs, families=None, with_layout=False):
        """Discrete realisation at ``fs`` [Hz]: exact ZOH observer, bilinear filters.

        ``x[k+1] = Ad x[k] + Bde e[k] + Bdu u[k]``, ``u_raw[k] = Cd x[k]``. The observer
        is predictive (uses ``e[k]``, ``u[k]`` to form ``x_hat[k+1]``), so ``u_raw[k]``
        depends on past samples only and the loop has no algebraic path.

        Returns
        -------
        Ad, Bde, Bdu, Cd : ndarrays
        layout : list of (family, start, n_modes, n_filter_states)
            Only with ``with_layout=True``: where each family's ``[x_hat; filters]``
            block starts in the state vector (``x_hat = [q_hat; q_hat']``).
        """
        if not (np.isfinite(fs) and fs > 0):
            raise ValueError(f"sample rate must be positive, got {fs}")
        dt = 1.0 / fs
        names = list(self.families) if families is None else list(families)
        As, Bes, Bus, Cs, layout = [], [], [], [], []
        start = 0
        for name in names:
            f = self.families[name]
            m = f.modes.size
            Ao = f.Am - f.Lm @ f.Cm
            Le = np.zeros((2 * m, 6))
            Le[:, f.channels] = f.Lm
            Bo = np.hstack([Le, f.Bm])
            Phi_o, Gam = _zoh(Ao, Bo, dt)
            Cq = np.hstack([np.eye(m), np.zeros((m, m))])
            fA, fB, fC, fD = [], [], [], []
            for j in range(m):
                a, b, c, d = discretize(self.filter_module(name, j), fs).ss_matrices()
                fA.append(a), fB.append(b), fC.append(c), fD.append(d)
            nf = sum(a.shape[0] for a in fA)
            Af = scipy.linalg.block_diag(*fA)
            Bf = np.zeros((nf, m))
            Cf = np.zeros((m, nf))
            Df = np.diag(fD)
            r = 0
            for j in range(m):
                s = fA[j].shape[0]
                Bf[r:r + s, j] = fB[j]
                Cf[j, r:r + s] = fC[j]
                r += s
            Pproj = self.decomp.top_projection(f.modes)
            no = 2 * m
            A = np.block([[Phi_o, np.zeros((no, nf))], [Bf @ Cq, Af]])
            As.append(A)
            Bes.append(np.vstack([Gam[:, :6], np.zeros((nf, 6))]))
            Bus.append(np.vstack([Gam[:, 6:], np.zeros((nf, 6))]))
            Cs.append(np.hstack([-Pproj @ Df @ Cq, -Pproj @ Cf]))
            layout.append((name, start, m, nf))
            start += no + nf
        out = (scipy.linalg.block_diag(*As), np.vstack(Bes), np.vstack(Bus), np.hstack(Cs))
        return out + (layout,) if with_layout else out


def _zoh(A, B, dt):
    """Exact zero-order-hold discretisation via the matrix exponential."""
    n, m = B.shape
    E = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
    return E[:n, :n], E[:n, n:]


_Q_STATES = {"both": (1.0, 1.0), "position": (1.0, 0.0), "velocity": (0.0, 1.0)}


def _q_weight(decomp, modes, states="both"):
    """``Q = diag(1/omega_i^2)`` on the modal positions and/or velocities of ``modes``."""
    if states not in _Q_STATES:
        raise ValueError(f"Q_states must be one of {sorted(_Q_STATES)}, got {states!r}")
    a, b = _Q_STATES[states]
    w2 = decomp.omega[modes] ** 2
    return np.diag(np.concatenate([a / w2, b / w2]))


def design_modal(model=None, cfg=None, R=None, decomp=None):
    """Design the modal controller of a model.

    Parameters
    ----------
    model : object with ``M``, ``K``, ``dof_names`` (and optionally ``C``), optional
        Default: the config's ``suspension`` (:func:`model_of`; the nominal quad).
    cfg : dict, optional
        The ``modal`` mapping of ``config/modal_design.yaml`` (default: that file).
    R : dict of str -> float or sequence, optional
        Measurement weights per family; default ``cfg['families'][name]['R']``.
    decomp : ModalDecomposition, optional
        Reuse a decomposition (must be of ``model``).

    Returns
    -------
    ModalDesign
    """
    cfg = validate_modal_config(load_modal_config() if cfg is None else cfg)
    if model is None and decomp is None:
        model = model_of(cfg)
    if decomp is None:
        decomp = modal_decomposition(model.M, model.K, model.dof_names, getattr(model, "C", None))
    fcfg = cfg["families"]
    grouping = {name: list(spec["dofs"]) for name, spec in fcfg.items()}
    fam_modes = find_families(decomp, grouping, int(cfg.get("n_undamped", 2)))
    R = R or {}
    unknown = set(R) - set(fcfg)
    if unknown:
        raise KeyError(f"R given for unknown families {sorted(unknown)}; have {list(fcfg)}")
    fams = {}
    for name, modes in fam_modes.items():
        spec = fcfg[name]
        channels = np.array([DOFS.index(d) for d in spec["dofs"]], dtype=int)
        Rv = np.broadcast_to(np.asarray(R.get(name, spec["R"]), float), channels.shape).copy()
        fr = decomp.frequencies_hz[modes]
        zeta = _target_zetas(fr, _merge(cfg, {k: spec[k] for k in ("target_decay_time_s",)
                                              if k in spec}))
        eff = decomp.actuation_efficiency(modes)
        k = np.array([mode_gain_for_damping(fr[j], decomp.modal_mass[i], decomp.modal_stiffness[i],
                                            eff[j], zeta[j], decomp.modal_damping[i], **cfg["filter"])
                      for j, i in enumerate(modes)])
        m = modes.size
        Mm, Km, Cmd = (decomp.modal_mass[modes], decomp.modal_stiffness[modes],
                       decomp.modal_damping[modes])
        Am = np.block([[np.zeros((m, m)), np.eye(m)],
                       [-np.diag(Km / Mm), -np.diag(Cmd / Mm)]])
        Bm = np.vstack([np.zeros((m, 6)), decomp.top_modal_input(modes) / Mm[:, None]])
        Cm = np.hstack([decomp.Phi[np.ix_(decomp.top_index[channels], modes)],
                        np.zeros((channels.size, m))])
        Lm = design_estimator_gain(Am, Cm, _q_weight(decomp, modes, cfg.get("Q_states", "both")), Rv)
        fams[name] = FamilyDesign(name, modes, channels, Rv, zeta, k, Am, Bm, Cm, Lm)
    groups = (dof_coupling_groups(model.M, model.K, model.dof_names)
              if model is not None else None)
    return ModalDesign(decomp, fams, cfg, groups)


# --------------------------------------------------------------------------------------
# Run-time controllers
# --------------------------------------------------------------------------------------
def _default_geometry(sensing, actuation):
    if sensing is None or actuation is None:
        from quad_plant_sim.osem import load_osem_geometry
        geo = load_osem_geometry("quad_osems.yaml")
        sensing = geo.sensing_matrix() if sensing is None else sensing
        actuation = geo.actuation_matrix() if actuation is None else actuation
    S = np.asarray(sensing, float)
    A = np.asarray(actuation, float)
    if S.shape != (6, 6) or A.shape != (6, 6):
        raise ValueError(f"sensing and actuation matrices must be (6, 6), got {S.shape}, {A.shape}")
    return S, A


def _gain_vector(gain_state, states=None):
    """Per-DOF multipliers (6,) of a named gain state, a mapping or a sequence."""
    if gain_state is None:
        return np.ones(6)
    if isinstance(gain_state, str):
        return np.asarray(gain_state_multipliers(gain_state, states), float)
    if isinstance(gain_state, dict):
        bad = set(gain_state) - set(DOFS)
        if bad:
            raise ValueError(f"gain state has unknown DOFs {sorted(bad)}")
        g = np.array([float(gain_state.get(d, 1.0)) for d in DOFS])
    else:
        g = np.asarray(gain_state, float)
    if g.shape != (6,) or not np.all(np.isfinite(g)):
        raise ValueError(f"gain multipliers must be 6 finite numbers, got {g}")
    return g


def _block_by_steps(step, Y):
    """Run ``step`` over the rows of ``Y`` (k, 6) -> (k, 6): the estimator's state update
    depends on each applied output, so a block is a loop of steps by construction."""
    Y = np.asarray(Y, float)
    if Y.ndim != 2 or Y.shape[1] != 6:
        raise ValueError(f"expected (k, 6) OSEM readings, got shape {Y.shape}")
    out = np.empty_like(Y)
    for i in range(Y.shape[0]):
        out[i] = step(Y[i])
    return out


class ModalController:
    """Discrete-time modal damping law: OSEM readings in, coil forces out.

    ``e = S y`` (sensing matrix) -> estimators and damping filters of all families ->
    Euler force ``u = g * u_raw`` (gain-state multipliers x overrides ``g``, ramped
    linearly on changes) -> coil forces ``A u``, clipped at ``output_limit_n``. The
    Euler force actually applied (after clipping) is fed back into the estimators.

    A sample with a non-finite OSEM reading is not processed: the last drive is held,
    the state is not advanced and :attr:`faults` flags the Euler channels that use that
    OSEM (the filter bank's convention, so the damping node treats all laws alike).

    Parameters
    ----------
    design : ModalDesign
    fs : float
        Sample rate [Hz].
    sensing, actuation : ndarray (6, 6)
        OSEM -> Euler and Euler -> coil matrices.
    gains : array_like (6,) or str, optional
        Gain-state multipliers on the Euler output (or a gain-state name).
    families : sequence of str, optional
        Families to run (default all).
    output_limit_n : float
        Coil force limit [N] (default: none).
    ramp_time_s : float
        Default ramp of gain changes [s].
    """

    name = "modal"

    def __init__(self, design, fs, sensing, actuation, gains=None, families=None,
                 output_limit_n=np.inf, ramp_time_s=0.0):
        self.design = design
        self.fs = float(fs)
        self.sensing = np.asarray(sensing, float)
        self.actuation = np.asarray(actuation, float)
        if self.sensing.shape != (6, 6) or self.actuation.shape != (6, 6):
            raise ValueError("sensing and actuation matrices must be (6, 6)")
        self._act_inv = np.linalg.inv(self.actuation)
        self.families = list(design.families) if families is None else list(families)
        unknown = set(self.families) - set(design.families)
        if unknown:
            raise ValueError(f"unknown families {sorted(unknown)}; design has {list(design.families)}")
        self._A, self._Be, self._Bu, self._C, self._layout = design.discrete_ss(
            self.fs, self.families, with_layout=True)
        # the sensing matrix is folded into the input matrix: one product per sample
        self._By = self._Be @ self.sensing
        self.output_limit_n = float(output_limit_n)
        if not self.output_limit_n > 0:
            raise ValueError(f"output limit must be > 0 N, got {output_limit_n}")
        self.ramp_time_s = float(ramp_time_s)
        self.gain_state = gains if isinstance(gains, str) else None
        self.multipliers = _gain_vector(gains)
        self.overrides = np.ones(6)
        self._g = self.multipliers.copy()        # applied (ramping) gains
        self._dg = np.zeros(6)
        self._left = 0
        self._x = np.zeros(self._A.shape[0])
        self.euler_output = np.zeros(6)
        self.euler_input = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self.faults = np.zeros(6, bool)
        self._last = np.zeros(6)
        self._uses = np.abs(self.sensing) > 0     # (Euler, OSEM) dependencies

    # ---------------------------------------------------------------- inspection
    @property
    def n_states(self):
        """Size of the controller state (estimators and filters of all its families)."""
        return self._A.shape[0]

    @property
    def gains(self):
        """Target per-DOF gains (multipliers x overrides), shape (6,)."""
        return self.multipliers * self.overrides

    @property
    def applied_gains(self):
        """Gains in use at this sample (differ from :attr:`gains` during a ramp)."""
        return self._g.copy()

    @property
    def ramping(self):
        """True while a gain change is being ramped in."""
        return self._left > 0

    def estimates(self):
        """Current modal estimates per family: ``{family: (q_hat (m,), q_hat' (m,))}``.

        ``q_hat[k]`` is the prediction of ``q`` at the current sample from the samples
        before it (the observer is predictive).
        """
        out = {}
        for name, start, m, _ in self._layout:
            out[name] = (self._x[start:start + m].copy(), self._x[start + m:start + 2 * m].copy())
        return out

    # ---------------------------------------------------------------- gains
    def _ramp_to(self, ramp_time_s):
        t = self.ramp_time_s if ramp_time_s is None else float(ramp_time_s)
        if not (np.isfinite(t) and t >= 0):
            raise ValueError(f"ramp time must be finite and >= 0 s, got {ramp_time_s}")
        n = int(round(t * self.fs))
        target = self.gains
        if n <= 0:
            self._g, self._left = target.copy(), 0
        else:
            self._dg = (target - self._g) / n
            self._left = n

    def set_gains(self, gains, ramp_time_s=None):
        """New gain-state multipliers (6,) or a gain-state name; validated before use."""
        g = _gain_vector(gains)
        self.multipliers = g
        self.gain_state = gains if isinstance(gains, str) else None
        self._ramp_to(ramp_time_s)

    def set_gain_state(self, gain_state, ramp_time_s=None, states=None):
        """Ramp to a named gain state (or six multipliers) over ``ramp_time_s``."""
        g = _gain_vector(gain_state, states)
        self.multipliers = g
        self.gain_state = gain_state if isinstance(gain_state, str) else None
        self._ramp_to(ramp_time_s)

    def set_overrides(self, overrides, ramp_time_s=None):
        """Ramp to new per-DOF override multipliers (mapping or six numbers)."""
        self.overrides = _gain_vector(overrides)
        self._ramp_to(ramp_time_s)

    # ---------------------------------------------------------------- processing
    def reset(self):
        """Zero the estimator and filter states and the last output; gains jump to target."""
        self._x[:] = 0.0
        self._g = self.gains.copy()
        self._left = 0
        self.euler_output = np.zeros(6)
        self.euler_input = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self.faults = np.zeros(6, bool)
        self._last = np.zeros(6)

    def settle_to(self, u_euler=None):
        """Start-up state for a switch-in (``LawSwitcher`` ``new_state='steady'``): unchanged.

        A multi-mode law settles its filters to the steady state of the current Euler
        input so that a DC offset causes no start-up transient. For the estimators that
        steady state is the static deflection they would infer from a constant ``e``;
        when the suspension is moving (the usual case at a switch) that guess is far off
        (an estimate error up to 17 times the L modal amplitude at a switch 12 s after
        an L kick), and starting from zero
        gave the smallest switching transient of the options measured (interrupted ->
        modal -> hybrid after a kick: residual 1.2e-8 m vs 1.0e-7 m with the steady
        start). The switcher's pre-roll runs the estimators in the shadow long enough for
        a DC offset's transient to pass. So the state is left as it is (zero for a freshly
        built law); ``u_euler`` is only validated.
        """
        if u_euler is not None:
            e = np.asarray(u_euler, float)
            if e.shape != (6,):
                raise ValueError(f"Euler input must have shape (6,), got {e.shape}")

    def _check_shape(self, y):
        y = np.asarray(y, float)
        if y.shape != (6,):
            raise ValueError(f"expected 6 OSEM readings, got shape {y.shape}")
        return y

    def _limit(self, u):
        """Coil forces of Euler force ``u``, clipped; returns (coil, applied Euler force)."""
        coil = self.actuation @ u
        sat = np.abs(coil) > self.output_limit_n
        self.saturated = sat
        if sat.any():
            coil = np.clip(coil, -self.output_limit_n, self.output_limit_n)
            u = self._act_inv @ coil
        return coil, u

    def _advance(self, y, u_applied):
        self._x = self._A @ self._x + self._By @ y + self._Bu @ u_applied
        if self._left > 0:
            self._left -= 1
            self._g = self.gains.copy() if self._left == 0 else self._g + self._dg

    def step(self, y_osem):
        """One sample: (6,) OSEM readings [m] -> (6,) coil forces [N]."""
        return self.step_combined(y_osem)

    def step_combined(self, y_osem, other=None, own=None):
        """One sample with the Euler DOFs outside ``own`` driven by another law.

        Parameters
        ----------
        y_osem : array_like, shape (6,)
            OSEM readings [m].
        other : callable, optional
            ``other(y) -> (6,)`` Euler force [N, N m] of the other law for this sample;
            called once per sample, also for a sample with a non-finite reading (so that
            law can flag and hold its channels).
        own : numpy.ndarray of bool, shape (6,), optional
            Euler DOFs taken from this law (default all).

        Returns
        -------
        numpy.ndarray, shape (6,)
            Coil forces [N], clipped at the output limit. The estimators are fed the
            total Euler force applied, the other law's share included.
        """
        y = self._check_shape(y_osem)
        if not np.all(np.isfinite(y)):
            self.faults = self._uses[:, ~np.isfinite(y)].any(axis=1)
            if other is not None:
                other(y)
            return self._last.copy()
        self.faults = np.zeros(6, bool)
        self.euler_input = self.sensing @ y
        u = self._g * (self._C @ self._x)
        if other is not None:
            u = np.where(own, u, np.asarray(other(y), float))
        coil, u = self._limit(u)
        self._advance(y, u)
        self.euler_output = u
        self._last = coil
        return coil

    def block(self, Y):
        """``k`` samples at once, (k, 6) -> (k, 6); the same numbers as ``k`` step calls."""
        return _block_by_steps(self.step, Y)

    def observe_applied(self, u_euler):
        """Tell the estimators the Euler force actually applied at the last sample.

        :meth:`step` assumes its own output was applied. When it was not -- the law runs
        in the shadow of another (a switch's pre-roll) or is being cross-faded -- call
        this right after :meth:`step` with the force that was applied (6,) [N, N m]; the
        estimator update is corrected exactly (it is linear in the force).
        """
        u = np.asarray(u_euler, float)
        if u.shape != (6,) or not np.all(np.isfinite(u)):
            raise ValueError(f"applied Euler force must be 6 finite numbers, got {u}")
        self._x += self._Bu @ (u - self.euler_output)
        self.euler_output = u


class HybridController:
    """Modal damping for the L family, a multi-mode law for the other Euler DOFs.

    The multi-mode law's L output is dropped; the modal estimator is fed the total
    applied Euler force, so it sees the other loops' forces too. Gain states and
    overrides go to both parts.

    Parameters
    ----------
    modal : ModalController
        Running the modal families to use (default: just ``'L'``).
    multimode : quad_damping.control.multimode.Controller
        Any multi-mode law of :mod:`quad_damping.control.multimode`.
    modal_dofs : sequence of str
        Euler DOFs taken from the modal law (default ``('L',)``).
    """

    name = "hybrid"

    def __init__(self, modal, multimode, modal_dofs=("L",)):
        bad = set(modal_dofs) - set(DOFS)
        if bad:
            raise ValueError(f"unknown DOFs {sorted(bad)}")
        self.modal = modal
        self.multimode = multimode
        self._mask = np.array([d in modal_dofs for d in DOFS])
        self.euler_output = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self._last = np.zeros(6)

    @property
    def fs(self):
        """Sample rate [Hz]."""
        return self.modal.fs

    @property
    def ramping(self):
        """True while either part ramps its gains."""
        return self.modal.ramping or bool(self.multimode.ramping)

    @property
    def euler_input(self):
        """Last Euler-basis top-mass signals (6,) [m, rad]."""
        return self.modal.euler_input

    @property
    def faults(self):
        """(6,) bool: channels held at the last sample (non-finite input)."""
        return self.modal.faults | np.asarray(self.multimode.faults, bool)

    @property
    def gain_state(self):
        """Name of the gain state (None for explicit multipliers)."""
        return self.modal.gain_state

    def set_gain_state(self, gain_state, ramp_time_s=None, states=None):
        """Ramp both parts to a gain state (name or six multipliers)."""
        g = _gain_vector(gain_state, states)      # validate once, before either changes
        self.multimode.set_gain_state(gain_state, ramp_time_s=ramp_time_s, states=states)
        self.modal.set_gain_state(g if not isinstance(gain_state, str) else gain_state,
                                  ramp_time_s=ramp_time_s, states=states)

    def set_overrides(self, overrides, ramp_time_s=None):
        """Ramp both parts to new per-DOF override multipliers."""
        _gain_vector(overrides)
        self.multimode.set_overrides(overrides, ramp_time_s=ramp_time_s)
        self.modal.set_overrides(overrides, ramp_time_s=ramp_time_s)

    def settle_to(self, u_euler=None):
        """Steady state of both parts for a constant Euler input."""
        self.modal.settle_to(u_euler)
        self.multimode.settle_to(u_euler)

    def reset(self):
        """Zero both parts' states and the last output."""
        self.modal.reset()
        self.multimode.reset()
        self.euler_output = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self._last = np.zeros(6)

    def _multimode_euler(self, y):
        self.multimode.step(y)
        return self.multimode.euler_output

    def step(self, y_osem):
        """One sample: (6,) OSEM readings [m] -> (6,) coil forces [N]."""
        coil = self.modal.step_combined(y_osem, self._multimode_euler, self._mask)
        self.saturated = self.modal.saturated
        self.euler_output = self.modal.euler_output
        return coil

    def block(self, Y):
        """(k, 6) -> (k, 6), the same numbers as k calls of :meth:`step`."""
        return _block_by_steps(self.step, Y)

    def observe_applied(self, u_euler):
        """As :meth:`ModalController.observe_applied` (the L estimator is corrected)."""
        self.modal.observe_applied(u_euler)
        self.euler_output = self.modal.euler_output


@functools.lru_cache(maxsize=4)
def _default_design():
    return design_modal()


def _design_from(design, overrides):
    """The design to run: a given ModalDesign, or the configured one.

    ``overrides`` of the registry are per-DOF gain multipliers (as for every law); a
    mapping whose keys are keys of ``config/modal_design.yaml`` instead redesigns with
    those entries replaced.
    """
    if design is not None:
        if not isinstance(design, ModalDesign):
            raise TypeError(f"design must be a ModalDesign, got {type(design).__name__}")
        return design
    if _design_overrides(overrides):
        base = load_modal_config()
        return design_modal(cfg=_merge(base, overrides))
    return _default_design()


def _design_overrides(overrides):
    if not isinstance(overrides, dict) or not overrides:
        return False
    keys = set(overrides)
    if keys <= set(DOFS):
        return False
    base = load_modal_config()
    bad = keys - set(base)
    if bad:
        raise KeyError(f"unknown modal design keys {sorted(bad)}; valid: {sorted(base)} "
                       f"(or per-DOF gain overrides {list(DOFS)})")
    return True


def _registry_defaults(gain_states=None):
    """Output limit [N] and gain-ramp time [s] of the gain-state file (inf and 0 where
    the file gives none)."""
    g = load_gain_states(gain_states)
    return float(g.get("output_limit_n", np.inf)), float(g.get("ramp_time_s", 0.0))


def make_modal_controller(fs, gain_state="damping", overrides=None, design=None,
                          sensing=None, actuation=None):
    """The registry's ``'modal'`` law: all families of the nominal quad.

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    gain_state : str, mapping or (6,) sequence
        Gain state name in ``config/gain_states.yaml``, or per-DOF multipliers.
    overrides : dict or (6,), optional
        Per-DOF gain multipliers (as for every law), or a mapping of
        ``config/modal_design.yaml`` ``modal`` keys to replace (a redesign).
    design : ModalDesign, optional
        A precomputed design (e.g. for a perturbed or identified suspension).
    sensing, actuation : ndarray (6, 6), optional
        Default: the nominal matrices of ``config/quad_osems.yaml``.

    Returns
    -------
    ModalController
    """
    d = _design_from(design, overrides)
    S, A = _default_geometry(sensing, actuation)
    limit, ramp = _registry_defaults()
    c = ModalController(d, fs, S, A, gains=_gain_vector(gain_state), output_limit_n=limit,
                        ramp_time_s=ramp)
    c.gain_state = gain_state if isinstance(gain_state, str) else None
    if overrides is not None and not _design_overrides(overrides):
        c.set_overrides(overrides, ramp_time_s=0.0)
    return c


def make_hybrid_controller(fs, gain_state="damping", overrides=None, design=None,
                           sensing=None, actuation=None, multimode="interrupted"):
    """The registry's ``'hybrid'`` law: modal L family, multi-mode elsewhere.

    Same keywords as :func:`make_modal_controller`, plus ``multimode``: the name of the
    multi-mode law of :mod:`quad_damping.control.multimode` for the other DOFs (default
    ``'interrupted'``).
    """
    d = _design_from(design, overrides)
    if "L" not in d.families:
        raise ValueError("the hybrid law needs an 'L' modal family")
    S, A = _default_geometry(sensing, actuation)
    limit, ramp = _registry_defaults()
    modal_part = ModalController(d, fs, S, A, gains=_gain_vector(gain_state), families=["L"],
                                 output_limit_n=limit, ramp_time_s=ramp)
    modal_part.gain_state = gain_state if isinstance(gain_state, str) else None
    gain_overrides = overrides if (overrides is not None and not _design_overrides(overrides)) else None
    mm = make_filter_law(multimode, fs, gain_state=gain_state, overrides=gain_overrides,
                         sensing=S, actuation=A, output_limit_n=np.inf)
    if gain_overrides is not None:
        modal_part.set_overrides(gain_overrides, ramp_time_s=0.0)
    return HybridController(modal_part, mm)


def make_modal_law(name, fs, **options):
    """Registry factory of ``'modal'``: :func:`make_modal_controller`."""
    return make_modal_controller(fs, **options)


def make_hybrid_law(name, fs, **options):
    """Registry factory of ``'hybrid'``: :func:`make_hybrid_controller`."""
    return make_hybrid_controller(fs, **options)
