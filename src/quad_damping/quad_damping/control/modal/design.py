"""All estimator families of a model as one controller: :class:`ModalDesign` and
:func:`design_modal`, with the continuous realisation (for analysis) and the exact
discrete one the run-time controller uses (ZOH observer, bilinear damping filters)."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from quad_msgs_tools.conventions import DOFS
from quad_damping.control.filters import Cascade, discretize
from quad_damping.control.modal.config import (load_modal_config, merge_config, model_of,
                                               target_damping_ratios, validate_modal_config)
from quad_damping.control.modal.decomposition import (dof_coupling_groups, find_families,
                                                      modal_decomposition)
from quad_damping.control.modal.estimator import FamilyDesign, design_estimator_gain, q_weight
from quad_damping.control.modal.filters import damping_filter_module, mode_gain_for_damping

__all__ = ["ModalDesign", "design_modal"]


def _zoh(A, B, dt):
    """Exact zero-order-hold discretisation via the matrix exponential.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    dt : float
        Sample interval [s].

    Returns
    -------
    Ad : ndarray, shape (n, n)
    Bd : ndarray, shape (n, m)
    """
    n, m = B.shape
    E = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
    return E[:n, :n], E[:n, n:]


def _observer_blocks(f):
    """Observer matrix ``Am - Lm Cm`` of family ``f`` and its gain on the six Euler inputs.

    Returns
    -------
    Ao : ndarray, shape (2 m, 2 m)
    Le : ndarray, shape (2 m, 6)
        ``Lm`` in the columns of the family's channels, zero elsewhere.
    """
    m = f.modes.size
    Ao = f.Am - f.Lm @ f.Cm
    Le = np.zeros((2 * m, 6))
    Le[:, f.channels] = f.Lm
    return Ao, Le


def _filter_bank(fA, fB, fC, n_in):
    """Per-mode SISO filters side by side: filter ``j`` reads input ``j``, drives output ``j``.

    Parameters
    ----------
    fA, fB, fC : list of ndarray
        State matrix (s_j, s_j), input vector (s_j,) and output vector (s_j,) per mode.
    n_in : int
        Number of inputs (at least ``len(fA)``; the extra ones are not read).

    Returns
    -------
    Af : ndarray, shape (nf, nf)
    Bf : ndarray, shape (nf, n_in)
    Cf : ndarray, shape (len(fA), nf)
    """
    m = len(fA)
    nf = sum(a.shape[0] for a in fA)
    Af = scipy.linalg.block_diag(*fA)
    Bf = np.zeros((nf, n_in))
    Cf = np.zeros((m, nf))
    r = 0
    for j in range(m):
        s = fA[j].shape[0]
        Bf[r:r + s, j] = fB[j]
        Cf[j, r:r + s] = fC[j]
        r += s
    return Af, Bf, Cf


class ModalDesign:
    """The continuous-time modal controller of a model: all families, filters and gains.

    Build with :func:`design_modal`. Inputs are the top-mass Euler signals ``e`` (6,)
    [m, rad] and the applied top-mass Euler force ``u`` (6,) [N, N m]; the output is the
    raw (gain-state 1) Euler force demand (6,).

    Parameters
    ----------
    decomp : ModalDecomposition
    families : dict of str -> FamilyDesign
    cfg : dict
        The validated ``modal`` design mapping.
    coupling_groups : list of tuple of str, optional
        Euler DOF kinds the model's ``M`` and ``K`` couple.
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
        """A copy with new measurement weights for some families (observer redesigned).

        Parameters
        ----------
        R_by_family : dict of str -> float or sequence
            Family name -> its new ``R`` (broadcast to the family's channels).

        Returns
        -------
        ModalDesign
        """
        fams = dict(self.families)
        for name, R in R_by_family.items():
            if name not in fams:
                raise KeyError(f"no family {name!r}; have {list(fams)}")
            old = fams[name]
            Rv = np.broadcast_to(np.asarray(R, float), old.R.shape).copy()
            Q = q_weight(self.decomp, old.modes, self.cfg.get("Q_states", "both"))
            Lm = design_estimator_gain(old.Am, old.Cm, Q, Rv)
            fams[name] = FamilyDesign(old.name, old.modes, old.channels, Rv, old.zeta, old.k,
                                      old.Am, old.Bm, old.Cm, Lm)
        return ModalDesign(self.decomp, fams, self.cfg, self.coupling_groups)

    # ---- state space
    def filter_module(self, family, j):
        """Damping filter of mode ``j`` (0-based, ascending frequency) of ``family``.

        Returns
        -------
        quad_damping.control.filters.FilterModule
        """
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
            Ao, Le = _observer_blocks(f)
            # filters: one continuous state space per mode, driven by q_hat_j
            fA, fB, fC = [], [], []
            for j in range(m):
                a, b, c, d = Cascade([self.filter_module(name, j)]).state_space()
                if np.any(np.abs(d) > 0):
                    raise RuntimeError("damping filter must be strictly proper")
                fA.append(a)
                fB.append(b[:, 0])
                fC.append(c[0])
            # input j of the filters is q_hat_j (the displacement)
            Af, Bf, Cf = _filter_bank(fA, fB, fC, 2 * m)
            nf = Af.shape[0]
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
        families : sequence of str, optional
            Subset of families to include (default all).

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

        Parameters
        ----------
        fs : float
            Sample rate [Hz], finite and > 0.
        families : sequence of str, optional
            Subset of families to include (default all).
        with_layout : bool
            Also return the state layout.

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
            Ao, Le = _observer_blocks(f)
            Bo = np.hstack([Le, f.Bm])
            Phi_o, Gam = _zoh(Ao, Bo, dt)
            Cq = np.hstack([np.eye(m), np.zeros((m, m))])
            fA, fB, fC, fD = [], [], [], []
            for j in range(m):
                a, b, c, d = discretize(self.filter_module(name, j), fs).ss_matrices()
                fA.append(a)
                fB.append(b)
                fC.append(c)
                fD.append(d)
            Af, Bf, Cf = _filter_bank(fA, fB, fC, m)
            nf = Af.shape[0]
            Df = np.diag(fD)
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
        own = {k: spec[k] for k in ("target_decay_time_s",) if k in spec}   # family's own tau
        zeta = target_damping_ratios(fr, merge_config(cfg, own))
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
        Lm = design_estimator_gain(Am, Cm, q_weight(decomp, modes, cfg.get("Q_states", "both")), Rv)
        fams[name] = FamilyDesign(name, modes, channels, Rv, zeta, k, Am, Bm, Cm, Lm)
    groups = (dof_coupling_groups(model.M, model.K, model.dof_names)
              if model is not None else None)
    return ModalDesign(decomp, fams, cfg, groups)


