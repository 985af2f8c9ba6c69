"""Modal basis of a suspension model and the estimator families of its modes.

:func:`modal_decomposition` gives the eigenvectors ``Phi`` of ``M^-1 K`` (unit 2-norm
columns, as MATLAB's ``eig`` returns them, which is the basis the paper's ``R`` refers
to), the diagonal modal mass and stiffness, ``q = Phi^-1 x`` and ``P = (Phi^-1)^T Pm``
restricted to the top-mass DOFs (no damping actuation below M0).
:func:`dof_coupling_groups` reads the model's symmetry (which Euler DOF kinds ``M`` and
``K`` couple) and :func:`find_families` groups the damped modes into estimator families
by each mode's participation (its dominant DOF kinds); the highest modes of the
suspension are left undamped.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from quad_msgs_tools.conventions import DOFS

__all__ = ["ModalDecomposition", "modal_decomposition", "dof_coupling_groups", "find_families"]

_TWO_PI = 2.0 * np.pi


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
    mass_matrix : ndarray, shape (n, n)
        ``M`` itself (for :meth:`participation`).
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
        """Modal coordinates ``q = Phi^-1 x``.

        Parameters
        ----------
        x : array_like, shape (n,) or (n, k)
            Generalised coordinates.

        Returns
        -------
        ndarray, same shape as ``x``
        """
        return self.Phi_inv @ np.asarray(x, dtype=float)

    def modal_to_forces(self, Pm):
        """Generalised forces ``P = (Phi^-1)^T Pm`` of modal forces ``Pm``.

        Parameters
        ----------
        Pm : array_like, shape (n,)
            Modal forces.

        Returns
        -------
        ndarray, shape (n,)
        """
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
        """Modal force per unit top-mass Euler force, ``Phi^T S^T``: shape (len(modes), 6)
        for mode indices ``modes`` (default all)."""
        cols = np.arange(self.n) if modes is None else np.asarray(modes, dtype=int)
        return self.Phi[np.ix_(self.top_index, cols)].T

    def actuation_efficiency(self, modes=None):
        """Diagonal of ``Phi^T S^T S (Phi^-1)^T``: how much of a modal force survives the
        restriction to the top mass (1 would be true modal actuation). Shape (len(modes),)
        for mode indices ``modes`` (default all)."""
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


def top_indices(dof_names):
    """Positions of the first stage's six DOFs (``DOFS`` order) in ``dof_names``."""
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
        top_index=top_indices(dof_names), mass_matrix=M)


def dof_coupling_groups(M, K, dof_names, rtol=1e-9):
    """Euler DOF kinds that the model's mass and stiffness matrices couple.

    Two kinds are in one group when any entry of ``M`` or ``K`` links a coordinate of one
    to a coordinate of the other (relative to the diagonal); a symmetric quad gives
    ``[('L','P'), ('T','R'), ('V',), ('Y',)]``.

    Parameters
    ----------
    M, K : array_like, shape (n, n)
        Mass and stiffness matrices [SI].
    dof_names : sequence of str
        ``n`` names ``STAGE.DOF``.
    rtol : float
        An off-diagonal entry couples when its magnitude exceeds ``rtol`` times the
        geometric mean of the two diagonal entries.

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

