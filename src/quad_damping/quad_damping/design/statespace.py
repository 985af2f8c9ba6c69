"""Continuous state space of the whole suspension and of its closed loop (numpy only).

The plant ``M x'' + C x' + K x = F + G x_sp`` (all stages, all DOFs) with a top-mass
Euler force and suspension-point inputs, closed with a continuous Euler-basis
controller. numpy alone keeps it fast enough for the Monte Carlo of
:mod:`quad_damping.design.robustness` and the sweeps of :mod:`quad_damping.design.modal_study`.
"""

from __future__ import annotations

import numpy as np

from quad_damping.control import modal

__all__ = ["plant_ss", "closed_loop", "noise_asd"]

_TWO_PI = 2.0 * np.pi


def plant_ss(model):
    """Continuous plant ``[x; x']`` with top-mass Euler force and suspension-point inputs.

    Parameters
    ----------
    model : object with ``M, K, dof_names`` and optionally ``C`` (n, n), ``G`` (n, 6)

    Returns
    -------
    dict
        ``A`` (2n, 2n); ``B_top`` (2n, 6) per unit M0 Euler force [N, N m];
        ``B_sp`` (2n, 6) per unit suspension-point displacement [m, rad];
        ``C_pos`` (n, 2n) displacements; ``top`` (6,) indices of the M0 DOFs.
    """
    M = np.asarray(model.M, float)
    n = M.shape[0]
    K = np.asarray(model.K, float)
    C = np.asarray(getattr(model, "C", None) if getattr(model, "C", None) is not None
                   else np.zeros((n, n)), float)
    G = getattr(model, "G", None)
    G = np.zeros((n, 6)) if G is None else np.asarray(G, float)
    Minv = np.linalg.inv(M)
    top = modal.top_indices(model.dof_names)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    S = np.zeros((n, 6))
    S[top, np.arange(6)] = 1.0
    B_top = np.vstack([np.zeros((n, 6)), Minv @ S])
    B_sp = np.vstack([np.zeros((n, G.shape[1])), Minv @ G])
    C_pos = np.hstack([np.eye(n), np.zeros((n, n))])
    return {"A": A, "B_top": B_top, "B_sp": B_sp, "C_pos": C_pos, "top": top, "n": n}


def closed_loop(plant, controller, sens_map=None, act_map=None):
    """Close a continuous Euler-basis controller ``e -> u`` around the plant.

    ``e = sens_map @ x_M0 + n_e`` and the M0 wrench is ``act_map @ u + f``.

    Parameters
    ----------
    plant : dict from :func:`plant_ss`
    controller : tuple ``(Ac, Bc, Cc)`` or ``(Ac, Bc, Cc, Dc)``, or None
        ``x_c' = Ac x_c + Bc e``, ``u = Cc x_c + Dc e`` (None: open loop).
    sens_map, act_map : ndarray (6, 6), optional
        True sensing and actuation of the Euler signals (identity when the controller's
        matrices match the hardware).

    Returns
    -------
    dict
        ``A``; ``B_force`` (M0 wrench disturbance), ``B_noise`` (Euler sensor noise
        ``n_e``), ``B_sp``; ``C_pos`` (n rows); ``n_plant``.
    """
    Ap, Bt, Bsp, Cp, top = plant["A"], plant["B_top"], plant["B_sp"], plant["C_pos"], plant["top"]
    Ctop = Cp[top]
    if controller is None:
        return {"A": Ap, "B_force": Bt, "B_noise": np.zeros((Ap.shape[0], 6)), "B_sp": Bsp,
                "C_pos": Cp, "n_plant": Ap.shape[0]}
    Ac, Bc, Cc = controller[:3]
    Dc = controller[3] if len(controller) > 3 else None
    Sm = np.eye(6) if sens_map is None else np.asarray(sens_map, float)
    Am = np.eye(6) if act_map is None else np.asarray(act_map, float)
    npl, nc = Ap.shape[0], Ac.shape[0]
    A11 = Ap if Dc is None else Ap + Bt @ Am @ Dc @ Sm @ Ctop
    A = np.block([[A11, Bt @ Am @ Cc], [Bc @ Sm @ Ctop, Ac]])
    B_force = np.vstack([Bt, np.zeros((nc, 6))])
    B_noise = np.vstack([np.zeros((npl, 6)) if Dc is None else Bt @ Am @ Dc, Bc])
    B_sp_cl = np.vstack([Bsp, np.zeros((nc, Bsp.shape[1]))])
    C_pos = np.hstack([Cp, np.zeros((Cp.shape[0], nc))])
    return {"A": A, "B_force": B_force, "B_noise": B_noise, "B_sp": B_sp_cl, "C_pos": C_pos,
            "n_plant": npl}


def noise_asd(A, B, C, f_hz, input_asd):
    """ASD at the outputs from uncorrelated inputs at one frequency.

    Parameters
    ----------
    A : (ns, ns); B : (ns, m); C : (p, ns)
    f_hz : float
    input_asd : (m,) ASD of each input at ``f_hz``.

    Returns
    -------
    ndarray, shape (p,)
        ``sqrt(sum_j |H_ij|^2 a_j^2)``.
    """
    H = C @ np.linalg.solve(1j * _TWO_PI * f_hz * np.eye(A.shape[0]) - A, B)
    return np.sqrt((np.abs(H) ** 2) @ (np.asarray(input_asd, float) ** 2))
