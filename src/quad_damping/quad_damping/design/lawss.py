"""State-space forms of the run-time laws, and their closed loops on a whole suspension.

Any law the registry builds -- a filter-bank :class:`~quad_damping.control.multimode.Controller`
(velocity, the four multi-mode laws), a :class:`~quad_damping.control.modal.ModalController`
or a :class:`~quad_damping.control.modal.HybridController` -- is linear below its coil
limit, so it has

* a continuous form ``e -> u`` (:func:`continuous_ss`): Euler signals [m, rad] to the
  Euler force [N, N m], the form the designs are made in;
* a discrete form ``y -> f`` (:func:`discrete_ss`): OSEM readings [m] to coil forces [N]
  at the law's rate, with exactly the arithmetic of its ``step`` (filter-bank state
  space, ZOH observer, bilinear filters; no limits).

:func:`continuous_closed_loop` closes the continuous form around the full plant (every
stage, every DOF) through the true OSEM geometry; :func:`sampled_closed_loop_poles`
closes the discrete form around the exact ZOH plant (sample ``k`` read, the drive of
``k`` held over ``[k, k+1)``: the node's order). Both are what ``quad-design bundle``
judges a law by.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from quad_msgs_tools.conventions import DOFS

from quad_damping.control.modal.controller import HybridController, ModalController
from quad_damping.control.multimode import Controller
from quad_damping.design.analysis import ClosedLoop
from quad_damping.design.robustness import multimode_continuous_ss
from quad_damping.design.statespace import closed_loop, plant_ss

__all__ = ["continuous_ss", "discrete_ss", "continuous_closed_loop",
           "sampled_closed_loop_poles", "law_matrices"]


def law_matrices(law):
    """``(sensing, actuation)`` (6, 6) each, the matrices a law runs with."""
    if isinstance(law, Controller):
        return law.bank.sensing, law.bank.actuation
    if isinstance(law, ModalController):
        return law.sensing, law.actuation
    if isinstance(law, HybridController):
        return law.modal.sensing, law.modal.actuation
    raise TypeError(f"no state-space form for {type(law).__name__}")


def _bank_discrete(ctrl):
    """Filter bank: ``x' = A x + B e``, Euler force ``u = G (C x + D e)``."""
    bank = ctrl.bank
    A, B, C, D = bank.state_space()
    G = np.diag(bank.applied_gains)
    return A, B, G @ C, G @ D


def _modal_parts(m, continuous):
    """Modal law as ``x' = A x + Be e + Bu u``, ``u_own = Cg x`` (gains applied)."""
    g = np.asarray(m.applied_gains, float)
    if continuous:
        A, Be, Bu, C = m.design.continuous_ss(m.families)
    else:
        A, Be, Bu, C = m._A, m._Be, m._Bu, m._C
    return A, Be, Bu, g[:, None] * C


def _hybrid(law, continuous):
    """``(A, B, C, D)`` e -> u of a hybrid law: modal on its DOFs, the multi-mode law on
    the others, the estimator fed the total force (the run-time arithmetic)."""
    Am, Be, Bu, Cm = _modal_parts(law.modal, continuous)
    if continuous:
        Ab, Bb, Cb, Db = multimode_continuous_ss(law.multimode)
    else:
        Ab, Bb, Cb, Db = _bank_discrete(law.multimode)
    own = np.diag(law._mask.astype(float))
    other = np.eye(6) - own
    Cu = np.hstack([own @ Cm, other @ Cb])          # u = Cu x + Du e
    Du = other @ Db
    A = np.block([[Am + Bu @ own @ Cm, Bu @ other @ Cb],
                  [np.zeros((Ab.shape[0], Am.shape[0])), Ab]])
    B = np.vstack([Be + Bu @ Du, Bb])
    return A, B, Cu, Du


def continuous_ss(law):
    """Continuous ``(A, B, C, D)``: Euler signals ``e`` (6) -> Euler force ``u`` (6).

    Filter-bank laws: every channel's cascade with its total gain and the minus sign
    (:func:`quad_damping.design.robustness.multimode_continuous_ss`); modal: the
    estimators and damping filters with the law's own force fed back
    (:meth:`~quad_damping.control.modal.ModalDesign.continuous_ss`); hybrid: both, the
    estimator fed the total force.
    """
    if isinstance(law, Controller):
        return multimode_continuous_ss(law)
    if isinstance(law, ModalController):
        A, Be, Bu, Cg = _modal_parts(law, True)
        return A + Bu @ Cg, Be, Cg, np.zeros((6, 6))
    if isinstance(law, HybridController):
        return _hybrid(law, True)
    raise TypeError(f"no state-space form for {type(law).__name__}")


def discrete_ss(law):
    """Discrete ``(A, B, C, D)`` at the law's rate: OSEM readings ``y`` -> coil forces.

    ``x[k+1] = A x[k] + B y[k]``, ``f[k] = C x[k] + D y[k]``: the arithmetic of the law's
    ``step`` without its coil limit.
    """
    S, Act = law_matrices(law)
    if isinstance(law, Controller):
        A, B, C, D = _bank_discrete(law)
    elif isinstance(law, ModalController):
        A, Be, Bu, Cg = _modal_parts(law, False)
        A, B, C, D = A + Bu @ Cg, Be, Cg, np.zeros((6, 6))
    elif isinstance(law, HybridController):
        A, B, C, D = _hybrid(law, False)
    else:
        raise TypeError(f"no state-space form for {type(law).__name__}")
    return A, B @ S, Act @ C, Act @ D @ S


def continuous_closed_loop(model, geometry, law):
    """The continuous closed loop of ``law`` on the whole ``model``.

    The controller sees ``e = S T x_top + n`` (its sensing matrix ``S``, the true OSEM
    matrix ``T``) and its Euler force reaches the top stage as ``T^T A u`` (its
    actuation matrix ``A``): the identity for the nominal matrices.

    Returns
    -------
    cl : dict
        :func:`quad_damping.design.statespace.closed_loop` (``A``, ``B_noise``,
        ``C_pos`` ...).
    acl : ClosedLoop
        Inputs the Euler sensor noise ``n.L .. n.Y``, outputs every coordinate.
    """
    S, Act = law_matrices(law)
    T = geometry.euler_to_osem()
    cl = closed_loop(plant_ss(model), continuous_ss(law), sens_map=S @ T, act_map=T.T @ Act)
    acl = ClosedLoop(cl["A"], cl["B_noise"], cl["C_pos"], [f"n.{d}" for d in DOFS],
                     list(model.dof_names))
    return cl, acl


def sampled_closed_loop_poles(model, geometry, law):
    """z-plane poles of the sampled loop: the exact ZOH plant at the law's rate read and
    driven through the true OSEM geometry, and :func:`discrete_ss`; stable iff every
    ``|z| < 1``."""
    T = geometry.euler_to_osem()
    top = getattr(geometry, "stage", None) or model.stages[0]
    forces = [f"{top}.{d}" for d in DOFS]
    dss = model.discretize(law.fs, inputs=forces, outputs=forces)
    Ad, Bd, Cd = dss.A, dss.B @ T.T, T @ dss.C
    Ac, Bc, Cc, Dc = discrete_ss(law)
    A = np.block([[Ad + Bd @ Dc @ Cd, Bd @ Cc], [Bc @ Cd, Ac]])
    return scipy.linalg.eigvals(A)
