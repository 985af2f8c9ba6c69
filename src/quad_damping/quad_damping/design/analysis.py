"""Loop analysis of damping laws on the suspension model: SISO loops and the MIMO closed loop.

Conventions. The plant is the continuous model of :mod:`quad_plant_sim.model`
(``M x'' + C x' + K x = F``). A damping channel ``d`` measures the top-mass Euler
displacement ``u_d`` (plus sensor noise ``n_d``) and applies the Euler force
``F_d = -g_d K_d(s) (u_d + n_d)`` at M0. The open-loop gain of channel ``d`` is
``L_d(s) = g_d K_d(s) P_d(s)`` with ``P_d`` the M0.d / F_M0.d transfer function; the
closed loop is stable iff ``1 + L`` has no right-half-plane zeros (checked from the
closed-loop poles, not from a Nyquist plot).

Metrics (per DOF, as the paper's Table II and Fig. 9 use them):

settling time
    response at the test mass (L3.d) to a unit impulse at the sensor input n_d; the
    time after which the envelope stays below 2 % of its peak. The envelope is the
    modulus of the analytic (positive-frequency) modal sum, so it is smooth and does
    not depend on where the oscillation's zero crossings fall.
1/e decay time
    ``1/|Re p|`` of the slowest closed-loop pole whose modal amplitude in that impulse
    response is at least 2 % of the response peak (a mode below that level can never
    hold the response above the settling threshold; this is what excludes, e.g., the
    nearly undamped 8.8 Hz bounce mode, which the paper too leaves undamped).
noise at 10 Hz
    ``|T(j 2 pi 10)| * ASD_d(10 Hz)``, the sensor-noise transmissibility from n_d to
    L3.d times the Euler-basis sensor noise (OSEM noise through the sensing matrix),
    to compare with the Table I limit.
phase margin
    at the highest unity-gain crossing of ``L_d``; gain margin = ``1/|L_d|`` at the
    -180 deg crossings above it.
"""

import math

import numpy as np
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim.noise import osem_noise_asd
from quad_plant_sim.osem import load_osem_geometry

__all__ = [
    "FAMILY_OF", "DofPlant", "dof_plant", "coupled_dofs", "chain_plant", "loop_response", "loop_margins",
    "siso_closed_loop", "mimo_closed_loop", "modal_impulse", "impulse_zoh",
    "settling_time", "decay_time", "impulse_metrics", "envelope_metrics", "euler_sensor_noise_asd",
    "stability", "ClosedLoop", "discrete_closed_loop_poles",
]

#: Coordinates coupled with each DOF in a balanced suspension (paper Sec. II).
FAMILY_OF = {"L": ("L", "P"), "P": ("L", "P"), "T": ("T", "R"), "R": ("T", "R"),
             "V": ("V",), "Y": ("Y",)}

SETTLE_LEVEL = 0.02


class DofPlant:
    """Continuous plant of one Euler DOF: input F_M0.d, outputs [M0.d, L3.d].

    Attributes
    ----------
    A (n, n), B (n, 1), C (2, n) : numpy arrays
    dof : str
    coords : list of str, the generalised coordinates kept
    """

    def __init__(self, A, B, C, dof, coords):
        self.A, self.B, self.C = A, B, C
        self.dof = dof
        self.coords = coords

    def freqresp(self, f):
        """Complex responses (2, len(f)) of [M0.d, L3.d] to F_M0.d at ``f`` [Hz]."""
        f = np.atleast_1d(np.asarray(f, dtype=float))
        # diagonalise once: A = V diag(lam) V^-1 (the structural damping keeps the
        # plant's modes distinct)
        if not hasattr(self, "_eig"):
            lam, V = np.linalg.eig(self.A)
            Vi = np.linalg.solve(V, self.B)
            self._eig = (lam, self.C @ V, Vi[:, 0])
        lam, CV, ViB = self._eig
        s = 2j * np.pi * f
        return (CV * ViB) @ (1.0 / (s[None, :] - lam[:, None]))


def _subsystem(model, coords):
    idx = [model.dof_names.index(c) for c in coords]
    M = model.M[np.ix_(idx, idx)]
    K = model.K[np.ix_(idx, idx)]
    Cd = model.C[np.ix_(idx, idx)]
    n = len(idx)
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ Cd]])
    return A, Mi, n


def coupled_dofs(model, dof, tol=1e-9):
    """Euler DOFs (letters) mechanically coupled with ``dof`` in the model.

    Two DOF letters are coupled if any element of M, K or C between their coordinates
    exceeds ``tol`` times that matrix's largest element; the result is the connected
    component of ``dof`` (e.g. ``('L', 'P')`` for a balanced suspension, or
    ``('L', 'T', 'R', 'P')`` when a pitch-roll product of inertia links the two
    families).
    """
    letters = [c.split(".")[1] for c in model.dof_names]
    adj = {d: set() for d in DOFS}
    for Mx in (model.M, model.K, model.C):
        big = np.abs(Mx) > tol * max(np.max(np.abs(Mx)), 1e-300)
        ii, jj = np.nonzero(big)
        for i, j in zip(ii, jj):
            adj[letters[i]].add(letters[j])
    seen, todo = {dof}, [dof]
    while todo:
        for e in adj[todo.pop()]:
            if e not in seen:
                seen.add(e)
                todo.append(e)
    return tuple(d for d in DOFS if d in seen)


def dof_plant(model, dof, reduce=True, tol=1e-9, closed=None):
    """SISO plant of one DOF from the model.

    Parameters
    ----------
    model : quad_plant_sim.model.SuspensionModel
    dof : str
    reduce : bool or 'family'
        True: keep only the coordinates mechanically coupled with the DOF
        (:func:`coupled_dofs`; exact, the rest cannot respond to an M0.d force).
        'family': keep the DOF's symmetry family of a balanced suspension
        (``FAMILY_OF``), dropping weak couplings such as a pitch-roll product of
        inertia (an approximation, used for per-channel design as in the paper).
        False: the full model.
    closed : dict, optional
        ``{dof: (Cascade, gain)}`` of other channels to close first (sequential loop
        closing within a family, e.g. the L loop while designing P).

    Returns
    -------
    DofPlant
    """
    if dof not in DOFS:
        raise ValueError(f"unknown DOF {dof!r}; valid: {', '.join(DOFS)}")
    if reduce == "family":
        fam = FAMILY_OF[dof]
    elif reduce:
        fam = coupled_dofs(model, dof, tol)
    else:
        fam = DOFS
    coords = [c for c in model.dof_names if c.split(".")[1] in fam]
    A, Mi, n = _subsystem(model, coords)
    top, bottom = model.stages[0], model.stages[-1]

    def col(d):
        return np.concatenate([np.zeros(n), Mi[:, coords.index(f"{top}.{d}")]])

    def row(name):
        r = np.zeros(2 * n)
        r[coords.index(name)] = 1.0
        return r

    B = col(dof)[:, None]
    C = np.vstack([row(f"{top}.{dof}"), row(f"{bottom}.{dof}")])
    # close the loops of other channels of the family (sequential loop closing):
    # F_e = -g_e K_e(s) u_e appended as controller states
    for e, (casc, g) in (closed or {}).items():
        if e == dof or f"{top}.{e}" not in coords or casc is None or g == 0:
            continue
        Ak, Bk, Ck, Dk = _controller_ss(casc, g)
        be, ce = col(e)[:, None], row(f"{top}.{e}")[None, :]
        nk = Ak.shape[0]
        A = np.block([[A - be @ Dk @ ce, -be @ Ck], [Bk @ ce, Ak]])
        B = np.vstack([B, np.zeros((nk, 1))])
        C = np.hstack([C, np.zeros((2, nk))])
        n_extra = nk
        coords = coords  # states beyond 2n are controller states
        col_old, row_old = col, row

        def col(d, _c=col_old, _k=n_extra):  # noqa: E306 - extend with zero rows
            return np.concatenate([_c(d), np.zeros(_k)])

        def row(name, _r=row_old, _k=n_extra):
            return np.concatenate([_r(name), np.zeros(_k)])
    return DofPlant(A, B, C, dof, coords)


def chain_plant(model, dof):
    """Plant of the ``dof`` coordinates alone (e.g. the 4-mass longitudinal chain).

    The paper's Fig. 7 model: "a model of the four x DOFs ... with velocity damping
    applied at stage 1"; every coupling to other coordinates is dropped.
    """
    coords = [c for c in model.dof_names if c.split(".")[1] == dof]
    A, Mi, n = _subsystem(model, coords)
    B = np.concatenate([np.zeros(n), Mi[:, 0]])[:, None]
    C = np.zeros((2, 2 * n))
    C[0, 0] = 1.0
    C[1, n - 1] = 1.0
    return DofPlant(A, B, C, dof, coords)


def loop_response(plant, cascade, gain, f):
    """Open-loop gain ``L = g K(j w) P_d(j w)`` at ``f`` [Hz] (complex array)."""
    P = plant.freqresp(f)[0]
    return gain * cascade.freqresp(f) * P


def loop_margins(f, L):
    """Unity-gain crossings, phase margin at the top crossing and gain margin.

    Parameters
    ----------
    f : (m,) increasing frequencies [Hz]
    L : (m,) complex open-loop gain

    Returns
    -------
    dict
        ``ugf_hz`` (list, all crossings), ``top_ugf_hz``, ``phase_margin_deg`` (at the
        top crossing, 180 - |phase|; None if no crossing), ``gain_margin_db`` (smallest
        over -180 deg crossings above the top UGF; None if none).
    """
    f = np.asarray(f, dtype=float)
    mag = np.abs(L)
    lm = np.log(mag)
    idx = np.nonzero(np.sign(lm[:-1]) != np.sign(lm[1:]))[0]
    ugf = []
    for i in idx:
        # log-log interpolation of the crossing
        t = lm[i] / (lm[i] - lm[i + 1])
        ugf.append(float(math.exp(math.log(f[i]) + t * (math.log(f[i + 1]) - math.log(f[i])))))
    out = {"ugf_hz": ugf, "top_ugf_hz": None, "phase_margin_deg": None, "gain_margin_db": None}
    if not ugf:
        return out
    i = idx[-1]
    t = lm[i] / (lm[i] - lm[i + 1])
    Lc = L[i] * (L[i + 1] / L[i]) ** t  # geometric interpolation of the complex gain
    ph = math.degrees(np.angle(Lc))
    out["top_ugf_hz"] = ugf[-1]
    out["phase_margin_deg"] = 180.0 - abs(ph)
    # -180 crossings (imaginary part changes sign with negative real part) above top UGF
    above = np.arange(len(f)) > i
    im = L.imag
    cr = np.nonzero((np.sign(im[:-1]) != np.sign(im[1:])) & (L.real[:-1] < 0) & above[:-1])[0]
    if len(cr):
        gm = min(1.0 / mag[j] for j in cr)
        out["gain_margin_db"] = 20.0 * math.log10(gm)
    return out


class ClosedLoop:
    """Closed-loop state space ``x' = A x + B n``, ``y = C x`` (inputs = sensor noise)."""

    def __init__(self, A, B, C, input_names, output_names):
        self.A, self.B, self.C = A, B, C
        self.input_names = list(input_names)
        self.output_names = list(output_names)

    def poles(self):
        """Closed-loop poles [rad/s]."""
        if getattr(self, "_modal", None) is not None:
            return self._modal[0].copy()
        return np.linalg.eigvals(self.A)

    def modal(self):
        """Cached ``(poles, V, W)`` with ``A = V diag(poles) W^T`` (``W^T = V^-1``)."""
        if getattr(self, "_modal", None) is None:
            lam, Vr = np.linalg.eig(self.A)
            try:
                Winv = np.linalg.inv(Vr)
            except np.linalg.LinAlgError:
                Winv = np.linalg.pinv(Vr)
            self._modal = (lam, Vr, Winv.T)
        return self._modal

    def stable(self, margin=0.0):
        """True if every pole has Re < -margin."""
        return bool(np.all(self.poles().real < -margin))

    def freqresp(self, f, i_out=0, i_in=0):
        """Complex response from input ``i_in`` to output ``i_out`` at ``f`` [Hz]."""
        f = np.atleast_1d(np.asarray(f, dtype=float))
        n = self.A.shape[0]
        out = np.empty(len(f), complex)
        for k, fk in enumerate(f):
            x = np.linalg.solve(2j * np.pi * fk * np.eye(n) - self.A, self.B[:, i_in])
            out[k] = self.C[i_out] @ x
        return out


def _controller_ss(cascade, gain, delay_s=0.0):
    """Controller state space, optionally followed by a first-order Pade delay.

    The delay stands for what the sampled loop adds to the continuous one: the
    zero-order hold (half a sample) and the discretisation of the filters; a design
    that is stable with it keeps its margin when run at ``fs``.
    """
    # a precomputed (A, B, C, D) of the cascade may be passed instead of the cascade
    A, B, C, D = cascade if isinstance(cascade, tuple) else cascade.state_space()
    C, D = C * gain, D * gain
    if delay_s and delay_s > 0:
        # (1 - s tau/2) / (1 + s tau/2) = -1 + (4/tau) / (s + 2/tau)
        a, b, c, d = -2.0 / delay_s, 1.0, 4.0 / delay_s, -1.0
        n = A.shape[0]
        A = np.block([[A, np.zeros((n, 1))], [b * C, np.array([[a]])]])
        B = np.vstack([B, b * D])
        C = np.hstack([d * C, np.array([[c]])])
        D = d * D
    return A, B, C, D


def siso_closed_loop(plant, cascade, gain, delay_s=0.0):
    """Closed loop of one channel: input n_d (sensor), outputs [M0.d, L3.d].

    Returns
    -------
    ClosedLoop
    """
    Ak, Bk, Ck, Dk = _controller_ss(cascade, gain, delay_s)
    Ap, Bp, Cp = plant.A, plant.B, plant.C
    cm = Cp[0:1]
    # F = -(Ck xk + Dk (cm xp + n)); xk' = Ak xk + Bk (cm xp + n)
    A = np.block([[Ap - Bp @ Dk @ cm, -Bp @ Ck], [Bk @ cm, Ak]])
    B = np.vstack([-Bp @ Dk, Bk])
    C = np.hstack([Cp, np.zeros((2, Ak.shape[0]))])
    return ClosedLoop(A, B, C, [f"n.{plant.dof}"], [f"M0.{plant.dof}", f"L3.{plant.dof}"])


def mimo_closed_loop(model, channels, geometry=None, sensing=None, actuation=None, delay_s=0.0):
    """Full-model closed loop with all six channels closed at once.

    Parameters
    ----------
    model : SuspensionModel
    channels : dict
        ``{dof: (Cascade, gain)}`` for the closed channels (missing or None: open).
    geometry : quad_plant_sim.osem.OsemGeometry, optional
        True OSEM geometry (default: identity matrices, i.e. perfect Euler sensing).
    sensing, actuation : (6, 6), optional
        The controller's matrices (default: the geometry's nominal ones).
    delay_s : float
        Pade delay after each controller (see :func:`siso_closed_loop`).

    Returns
    -------
    ClosedLoop
        Inputs: Euler sensor noise ``n.L .. n.Y`` added after the sensing matrix;
        outputs: every coordinate ``M0.L .. L3.Y``.

    Notes
    -----
    The OSEMs read ``T x_M0``, the controller forms ``u = S T x_M0 + n``, computes
    ``e = -G K u`` and drives coils ``A_c e``, which apply the wrench ``T^T A_c e``.
    With the nominal matrices ``S T = T^T A_c = I``.
    """
    top = model.stages[0]
    ss = model.state_space(inputs=[f"{top}.{d}" for d in DOFS], outputs=list(model.dof_names))
    Ap, Bp, Cp = ss.A, ss.B, ss.C
    if geometry is not None:
        T = geometry.euler_to_osem()
        S = geometry.sensing_matrix() if sensing is None else np.asarray(sensing, float)
        Ac = geometry.actuation_matrix() if actuation is None else np.asarray(actuation, float)
        s_eff = S @ T
        a_eff = T.T @ Ac
    else:
        s_eff = np.eye(6) if sensing is None else np.asarray(sensing, float)
        a_eff = np.eye(6) if actuation is None else np.asarray(actuation, float)
    i_m0 = [model.dof_names.index(f"{top}.{d}") for d in DOFS]
    Cm = Cp[i_m0]                      # (6, 2n) M0 Euler displacement
    blocks = []
    for i, d in enumerate(DOFS):
        ch = channels.get(d) if channels else None
        if ch is None or ch[0] is None or ch[1] == 0:
            continue
        blocks.append((i, _controller_ss(ch[0], ch[1], delay_s)))
    nk = sum(b[1][0].shape[0] for b in blocks)
    Ak = np.zeros((nk, nk))
    Bk = np.zeros((nk, 6))
    Ck = np.zeros((6, nk))
    Dk = np.zeros((6, 6))
    o = 0
    for i, (a, b, c, dd) in blocks:
        m = a.shape[0]
        Ak[o:o + m, o:o + m] = a
        Bk[o:o + m, i] = b[:, 0]
        Ck[i, o:o + m] = c[0]
        Dk[i, i] = dd[0, 0]
        o += m
    # u = s_eff Cm xp + n ; e = -(Ck xk + Dk u) ; xp' = Ap xp + Bp a_eff e
    Bpa = Bp @ a_eff
    A = np.block([[Ap - Bpa @ Dk @ s_eff @ Cm, -Bpa @ Ck], [Bk @ s_eff @ Cm, Ak]])
    B = np.vstack([-Bpa @ Dk, Bk])
    C = np.hstack([Cp, np.zeros((Cp.shape[0], nk))])
    return ClosedLoop(A, B, C, [f"n.{d}" for d in DOFS], list(model.dof_names))


def stability(cl, margin=0.0):
    """``(stable, max_real_part)`` of a ClosedLoop's poles."""
    p = cl.poles()
    mr = float(np.max(p.real))
    return mr < -margin, mr


def modal_impulse(cl, i_out, i_in, t):
    """Impulse response and its analytic envelope from the closed-loop eigen-decomposition.

    Parameters
    ----------
    cl : ClosedLoop
    i_out, i_in : int
    t : (m,) times [s]

    Returns
    -------
    h : (m,) real impulse response
    env : (m,) smooth envelope (modulus of the positive-frequency modal sum)
    poles : (k,) poles [rad/s], residues : (k,) complex
    """
    lam, Vr, Wl = cl.modal()
    r = (cl.C[i_out] @ Vr) * (Wl.T @ cl.B[:, i_in])
    pos = lam.imag >= 0
    w = np.where(lam.imag > 0, 2.0, 1.0)[pos]
    lp = lam[pos]
    t = np.asarray(t, float)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    n_t = len(t)
    if (n_t > 2 and t[0] == 0.0 and dt > 0
            and abs(t[-1] - dt * (n_t - 1)) <= 1e-9 * t[-1]
            and abs(t[n_t // 2] - dt * (n_t // 2)) <= 1e-9 * t[-1]):
        # uniform grid from 0: powers of exp(lam dt) by a running product instead of
        # one complex exp per sample and mode
        E = np.empty((len(t), len(lp)), complex)
        E[0] = 1.0
        E[1:] = np.exp(lp * dt)
        np.cumprod(E, axis=0, out=E)
    else:
        E = np.exp(np.outer(t, lp))
    z = E @ (w * r[pos])
    h = np.real(z)
    env = np.abs(z)
    return h, env, lam, r


def impulse_zoh(cl, i_out, i_in, t_end, dt):
    """Impulse response by exact stepping (``expm``), for checking :func:`modal_impulse`.

    Returns
    -------
    t : (m,), h : (m,)
    """
    Ad = sla.expm(cl.A * dt)
    x = cl.B[:, i_in].astype(float).copy()
    m = int(round(t_end / dt)) + 1
    c = cl.C[i_out].astype(float)
    # blocks of nb samples: h[b nb + j] = (c Ad^j) x_b with x_{b+1} = Ad^nb x_b, so the
    # Python loop runs ~2 sqrt(m) matrix-vector steps instead of m
    nb = max(1, int(math.sqrt(m)))
    rows = np.empty((nb, len(c)))
    r = c.copy()
    for j in range(nb):
        rows[j] = r
        r = r @ Ad
    Anb = np.linalg.matrix_power(Ad, nb)
    h = np.empty(((m + nb - 1) // nb) * nb)
    for b in range(len(h) // nb):
        h[b * nb:(b + 1) * nb] = rows @ x
        x = Anb @ x
    return np.arange(m) * dt, h[:m]


def settling_time_abs(t, env, thr):
    """Time after which ``env`` stays at or below the absolute threshold ``thr``."""
    env = np.asarray(env, dtype=float)
    above = np.nonzero(env > thr)[0]
    if len(above) == 0:
        return float(t[0])
    i = above[-1]
    if i == len(env) - 1:
        return math.inf
    a, b = env[i], env[i + 1]
    frac = (a - thr) / (a - b) if a != b else 0.0
    return float(t[i] + frac * (t[i + 1] - t[i]))


def settling_time(t, env, level=SETTLE_LEVEL):
    """Time after which ``env`` stays below ``level`` times its peak (linear interpolation).

    Returns ``inf`` if it is still above at the end of ``t``.
    """
    env = np.asarray(env, dtype=float)
    return settling_time_abs(t, env, level * np.max(env))


def decay_time(poles, residues, peak, level=SETTLE_LEVEL):
    """1/e time [s] of the slowest pole whose modal amplitude is >= ``level * peak``.

    The modal amplitude of a complex pair is ``2 |r|``, of a real pole ``|r|``.
    """
    amp = np.where(np.abs(poles.imag) > 0, 2.0, 1.0) * np.abs(residues)
    sel = amp >= level * peak
    if not np.any(sel):
        return 0.0
    sig = -poles.real[sel]
    if np.any(sig <= 0):
        return math.inf
    return float(1.0 / np.min(sig))


#: Modal sums whose terms exceed the response peak by more than this factor are
#: ill-conditioned (near-defective poles, e.g. the Q = 0.5 pairs of the resonant law).
MODAL_CANCELLATION_LIMIT = 1e5


def envelope_metrics(cl, i_out, i_in, t, level=SETTLE_LEVEL):
    """Settling time, decay time and peak of one impulse response (robust).

    Uses the modal envelope (:func:`modal_impulse`) when the modal sum is well
    conditioned; otherwise (near-defective poles) the response is stepped exactly with
    ``expm`` at ``min(dt, 0.02 s)`` and the envelope is its modulus, and the decay
    time comes from poles whose eigenvectors are well conditioned.
    """
    h, env, lam, r = modal_impulse(cl, i_out, i_in, t)
    # the peak is that of the real response, sampled finely over the first 25 s (the
    # analytic envelope of fast, low-Q controller modes overstates it near t = 0)
    tf = np.arange(0.0, min(float(t[-1]), 25.0), 0.02)
    hf = modal_impulse(cl, i_out, i_in, tf)[0]
    peak = float(max(np.max(np.abs(hf)), np.max(np.abs(h))))
    terms = float(np.sum(np.abs(r)))
    if np.isfinite(peak) and peak > 0 and terms <= MODAL_CANCELLATION_LIMIT * peak:
        late = t > 5.0   # the envelope is meaningful once the fast controller terms are gone
        env_l = np.where(late, env, np.minimum(env, peak))
        return settling_time_abs(t, env_l, level * peak), decay_time(lam, r, peak, level), peak
    dt = min(float(t[1] - t[0]), 0.02)
    tt, hh = impulse_zoh(cl, i_out, i_in, float(t[-1]), dt)
    env2 = np.abs(hh)
    peak2 = float(np.max(env2))
    # for the decay time, trust only modes whose residue is not part of a cancelling pair
    ok = np.abs(r) <= MODAL_CANCELLATION_LIMIT * peak2
    return settling_time(tt, env2, level), decay_time(lam[ok], r[ok], peak2, level), peak2


def impulse_metrics(cl, i_out, i_in, t_end=300.0, dt=0.02, level=SETTLE_LEVEL):
    """Settling time and 1/e decay time of the response ``i_in -> i_out``.

    Returns
    -------
    dict
        ``settling_time_s``, ``decay_time_s``, ``peak``, ``stable``.
    """
    st, _ = stability(cl)
    if not st:
        return {"settling_time_s": math.inf, "decay_time_s": math.inf, "peak": math.nan, "stable": False}
    t = np.arange(0.0, t_end + dt / 2, dt)
    ts, tau, peak = envelope_metrics(cl, i_out, i_in, t, level)
    return {"settling_time_s": ts, "decay_time_s": tau, "peak": peak, "stable": True}


def euler_sensor_noise_asd(f, sensing=None, osem_asd=None):
    """Euler-basis sensor noise ASD (6, len(f)) [m or rad /sqrt(Hz)].

    Independent, identical OSEM noise through the sensing matrix:
    ``ASD_d = sqrt(sum_j S_dj^2) * ASD_osem``.

    Parameters
    ----------
    f : array_like [Hz]
    sensing : (6, 6), optional (default the nominal geometry's)
    osem_asd : callable, optional (default ``quad_plant_sim.noise.osem_noise_asd``)
    """
    f = np.atleast_1d(np.asarray(f, dtype=float))
    if sensing is None:
        sensing = load_osem_geometry().sensing_matrix()
    if osem_asd is None:
        osem_asd = osem_noise_asd
    S = np.asarray(sensing, dtype=float)
    return np.sqrt(np.sum(S ** 2, axis=1))[:, None] * np.asarray(osem_asd(f), float)[None, :]


def discrete_closed_loop_poles(model, controller, geometry=None):
    """Poles (z-plane) of the sampled loop: ZOH plant at the controller's rate + its bank.

    The plant is ``model.discretize(fs)`` driven by the coil forces through the true
    OSEM geometry and read through it; the controller is the bank's own state space
    (the exact arithmetic of :meth:`quad_damping.control.bank.FilterBank.step`, no limits).
    Sample k is read, the drive computed from it is held over [k, k+1).

    Returns
    -------
    numpy.ndarray of complex; the loop is stable iff every ``|z| < 1``.
    """
    if geometry is None:
        geometry = load_osem_geometry()
    T = geometry.euler_to_osem()
    bank = controller.bank
    forces = [f"{model.stages[0]}.{d}" for d in DOFS]
    dss = model.discretize(bank.fs, inputs=forces, outputs=forces)
    Ad, Bd, Cd = dss.A, dss.B @ T.T, T @ dss.C
    Ac, Bc, Cc, Dc = bank.state_space()
    S, Act = bank.sensing, bank.actuation
    G = np.diag(bank.applied_gains)
    A = np.block([[Ad + Bd @ Act @ G @ Dc @ S @ Cd, Bd @ Act @ G @ Cc], [Bc @ S @ Cd, Ac]])
    return np.linalg.eigvals(A)


def match_poles(got, want):
    """Pair two pole sets one to one so that the total distance is smallest.

    Sorting is not a matching: ``np.sort_complex`` orders by real part first, so two
    sets that agree to 1e-12 but hold conjugate or repeated pairs whose real parts
    differ in the last bits (as between BLAS kernels) are sorted into different
    pairings. The assignment on ``|got_i - want_j|`` (scipy's Hungarian solver) is
    independent of such ties.

    Parameters
    ----------
    got, want : array_like of complex, shape (n,)
        Two pole sets of the same size (s- or z-plane).

    Returns
    -------
    got_matched, want_matched : numpy.ndarray of complex, shape (n,)
        ``want`` in its given order and ``got`` reordered to match it.
    """
    got = np.asarray(got, complex).ravel()
    want = np.asarray(want, complex).ravel()
    if got.shape != want.shape:
        raise ValueError(f"pole sets differ in size: {got.size} vs {want.size}")
    rows, cols = linear_sum_assignment(np.abs(got[:, None] - want[None, :]))
    order = np.empty(want.size, int)
    order[cols] = rows
    return got[order], want
