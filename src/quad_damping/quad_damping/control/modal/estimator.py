"""The estimator of Eq. (8): observer gain by LQR duality, its weights, one family's design.

:func:`design_estimator_gain` solves the dual regulator's Riccati equation
(``scipy.linalg.solve_continuous_are``); :func:`q_weight` is the state weight
``Q = diag(1/omega_i^2)`` on a family's modal states; :class:`FamilyDesign` holds one
family's modes, channels, measurement weights ``R``, filter gains and observer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["design_estimator_gain", "FamilyDesign", "q_weight"]

# ``Q_states`` config values -> weights of (modal positions, modal velocities) in ``Q``.
_Q_STATES = {"both": (1.0, 1.0), "position": (1.0, 0.0), "velocity": (0.0, 1.0)}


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

    Raises
    ------
    ValueError
        ``R`` of the wrong shape, not finite or not positive definite.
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



def q_weight(decomp, modes, states="both"):
    """State weight ``Q = diag(1/omega_i^2)`` on the modal positions and/or velocities.

    Parameters
    ----------
    decomp : ModalDecomposition
    modes : sequence of int
        The family's mode indices.
    states : {'both', 'position', 'velocity'}
        Which of ``[q; q']`` carry the weight (the config's ``Q_states``).

    Returns
    -------
    ndarray, shape (2 m, 2 m)

    Raises
    ------
    ValueError
        An unknown ``states``.
    """
    if states not in _Q_STATES:
        raise ValueError(f"Q_states must be one of {sorted(_Q_STATES)}, got {states!r}")
    a, b = _Q_STATES[states]
    w2 = decomp.omega[modes] ** 2
    return np.diag(np.concatenate([a / w2, b / w2]))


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

