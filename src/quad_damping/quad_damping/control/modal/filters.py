"""The per-mode damping filter of Eq. (7) and its gain for a target damping ratio.

:func:`damping_filter_module` builds the filter of one mode as a
:class:`quad_damping.control.filters.FilterModule` (so it is discretised by the same
prewarped bilinear machinery as the multi-mode banks); :func:`mode_gain_for_damping`
finds its gain ``k`` from the mode's full-state SISO loop.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize
import scipy.signal

from quad_damping.control.filters import FilterModule

__all__ = ["damping_filter_module", "damping_filter_zpk", "damping_filter_tf",
           "mode_gain_for_damping"]

_TWO_PI = 2.0 * np.pi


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
    lp_ratio : float
        Low-pass pole-pair frequency as a multiple of ``f_mode``.
    lp_angle_deg : float
        Angle of the low-pass poles off the imaginary axis [deg], in (0, 90).
    notch_hz : float
        Notch frequency [Hz].
    notch_depth : float
        Notch depth (ratio of pole to zero damping), >= 1.
    notch_q : float
        Q of the notch zeros.

    Returns
    -------
    FilterModule

    Raises
    ------
    ValueError
        A non-positive or non-finite frequency, an angle outside (0, 90) degrees, a bad
        notch or a non-finite gain.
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
    """Continuous zeros, poles [rad/s] and gain of :func:`damping_filter_module`.

    Parameters
    ----------
    f_mode : float
        Mode frequency [Hz].
    k : float
        The filter gain of Eq. (7).
    **shape
        ``lp_ratio``, ``lp_angle_deg``, ``notch_hz``, ``notch_depth``, ``notch_q`` of
        :func:`damping_filter_module`.

    Returns
    -------
    z, p : ndarray
        Zeros and poles [rad/s].
    k : float
        Gain.
    """
    return damping_filter_module(f_mode, k, **shape).zpk()


def damping_filter_tf(f_mode, k=1.0, **shape):
    """Transfer function of :func:`damping_filter_zpk`.

    Parameters
    ----------
    f_mode, k, **shape
        As for :func:`damping_filter_module`.

    Returns
    -------
    b, a : ndarray
        Real numerator and denominator coefficients, descending powers of ``s``.
    """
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
    **shape
        Filter shape keywords of :func:`damping_filter_module`.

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

