"""Filter modules and cascades specified as in the field, and their real-time realisation.

A filter module is given by zeros and poles in Hz, each either real (a frequency ``f``,
root at ``s = -2 pi f``; ``f = 0`` is a root at ``s = 0``) or a resonant pair ``[f, Q]``
(roots of ``s^2 + (w/Q) s + w^2`` with ``w = 2 pi f``), and an overall gain fixed either
as the magnitude at a named frequency (``gain_at_hz``; ``0`` is DC) or, with
``gain_at_hz=None``, in "unit-factor" form::

    H(s) = gain * prod_i F(s; z_i) / prod_j F(s; p_j)

with ``F = s`` for a root at zero, ``F = 1 + s / w`` for a real root and
``F = 1 + s / (w Q) + s^2 / w^2`` for a pair (so a zero at 0 Hz with gain ``c`` is the
ideal differentiator ``c s`` in SI units).

Discretisation is the bilinear transform (``scipy.signal.bilinear_zpk``) with every
root prewarped to its own frequency, so that resonances keep their frequency and Q,
followed by a gain fit to the continuous response; the result is realised as
second-order sections (``scipy.signal.zpk2sos``). :class:`SosFilter` steps them one
sample at a time (a direct-form-II-transposed loop, the same state convention as
``scipy.signal.sosfilt``) and filters blocks with ``sosfilt``, giving the same numbers.
"""

import functools
import math

import numpy as np
import scipy.signal as sig

__all__ = [
    "FilterError", "FilterModule", "Cascade", "SosFilter", "discretize",
    "roots_from_spec", "cascade_from_spec",
]

TWO_PI = 2.0 * math.pi


class FilterError(ValueError):
    """A filter specification or realisation that cannot be used (with the reason)."""


def _root_spec_to_s(spec, what):
    """Roots [rad/s] of one real root or resonant pair given in Hz."""
    if isinstance(spec, (list, tuple, np.ndarray)):
        if len(spec) != 2:
            raise FilterError(f"{what} {spec!r}: a resonant pair must be [f_hz, Q]")
        f, q = float(spec[0]), float(spec[1])
        if not (math.isfinite(f) and math.isfinite(q)):
            raise FilterError(f"{what} {spec!r}: frequency and Q must be finite")
        if f <= 0.0:
            raise FilterError(f"{what} {spec!r}: a resonant pair needs f_hz > 0")
        if q == 0.0:
            raise FilterError(f"{what} {spec!r}: Q must be non-zero")
        w = TWO_PI * f
        # roots of s^2 + (w/Q) s + w^2 in closed form (np.roots per pair dominated the
        # cost of building filters in the design optimiser); Q < 0 gives right-half-plane
        # roots (refused later for poles, allowed for zeros)
        a = -w / (2.0 * q)
        disc = 1.0 - 4.0 * q * q
        if disc < 0.0:
            b = w * math.sqrt(-disc) / (2.0 * abs(q))
            return [complex(a, b), complex(a, -b)]
        r = abs(a) * math.sqrt(disc)
        return [complex(a - r), complex(a + r)]
    try:
        f = float(spec)
    except (TypeError, ValueError):
        raise FilterError(f"{what} {spec!r}: expected a frequency in Hz or [f_hz, Q]") from None
    if not math.isfinite(f):
        raise FilterError(f"{what} {spec!r}: frequency must be finite")
    return [complex(-TWO_PI * f)]


def roots_from_spec(specs, what="root"):
    """Convert a list of root specs in Hz to roots in rad/s.

    Parameters
    ----------
    specs : sequence
        Each item a real frequency ``f`` [Hz] or a resonant pair ``[f, Q]``.
    what : str
        Word used in error messages ('zero', 'pole').

    Returns
    -------
    numpy.ndarray of complex, shape (m,)
    """
    out = []
    for s in specs or []:
        out.extend(_root_spec_to_s(s, what))
    return np.asarray(out, dtype=complex)


class FilterModule:
    """One filter module: zeros, poles (in Hz) and a gain, continuous time.

    Parameters
    ----------
    zeros, poles : sequence
        Root specs: a frequency ``f`` [Hz] (real root at ``-2 pi f``) or ``[f, Q]``.
    gain : float
        Magnitude at ``gain_at_hz`` or, if that is None, the unit-factor gain
        (module docstring). Its sign is kept (a negative gain inverts the module).
    gain_at_hz : float or None
        Frequency [Hz] at which ``|H| = |gain|``; 0 means DC.
    name : str
        Label (free text).
    """

    def __init__(self, zeros=(), poles=(), gain=1.0, gain_at_hz=None, name=""):
        self.zero_specs = [self._canon(z) for z in (zeros or [])]
        self.pole_specs = [self._canon(p) for p in (poles or [])]
        self.gain = float(gain)
        if not math.isfinite(self.gain):
            raise FilterError(f"module {name!r}: gain must be finite, got {gain!r}")
        self.gain_at_hz = None if gain_at_hz is None else float(gain_at_hz)
        if self.gain_at_hz is not None and not (math.isfinite(self.gain_at_hz) and self.gain_at_hz >= 0):
            raise FilterError(f"module {name!r}: gain_at_hz must be >= 0, got {gain_at_hz!r}")
        self.name = str(name)
        self._z = roots_from_spec(self.zero_specs, f"module {name!r} zero")
        self._p = roots_from_spec(self.pole_specs, f"module {name!r} pole")
        self._k = self._compute_k()

    @staticmethod
    def _canon(spec):
        if isinstance(spec, (list, tuple, np.ndarray)):
            return [float(spec[0]), float(spec[1])] if len(spec) == 2 else list(spec)
        return spec

    @staticmethod
    def _unit_factor_scale(spec):
        """c such that the unit factor F(s) = c * (monic polynomial of its roots)."""
        if isinstance(spec, (list, tuple, np.ndarray)):
            return 1.0 / (TWO_PI * float(spec[0])) ** 2
        f = float(spec)
        return 1.0 if f == 0.0 else 1.0 / (TWO_PI * f)

    def _compute_k(self):
        """Gain k of the monic form k prod(s - z) / prod(s - p)."""
        if self.gain_at_hz is None:
            k = self.gain
            for z in self.zero_specs:
                k *= self._unit_factor_scale(z)
            for p in self.pole_specs:
                k /= self._unit_factor_scale(p)
            return k
        s0 = 1j * TWO_PI * self.gain_at_hz
        with np.errstate(divide="ignore", invalid="ignore"):
            monic = np.prod(s0 - self._z) / np.prod(s0 - self._p)
        if not np.isfinite(monic) or abs(monic) == 0.0:
            where = "DC" if self.gain_at_hz == 0.0 else f"{self.gain_at_hz} Hz"
            raise FilterError(
                f"module {self.name!r}: cannot fix the gain at {where}: the response "
                "there is zero or infinite (a root sits at that frequency)")
        return self.gain / abs(monic)

    def zpk(self):
        """Continuous zeros, poles [rad/s] and gain of the monic form ``k prod(s-z)/prod(s-p)``."""
        return self._z.copy(), self._p.copy(), self._k

    def freqresp(self, f):
        """Complex response at frequencies ``f`` [Hz], shape like ``f``."""
        return _zpk_resp(self._z, self._p, self._k, f)

    def to_dict(self):
        """Specification as plain data (round-trips through :meth:`from_dict`)."""
        return {"name": self.name, "zeros": list(self.zero_specs), "poles": list(self.pole_specs),
                "gain": self.gain, "gain_at_hz": self.gain_at_hz}

    @classmethod
    def from_dict(cls, d):
        """Build from ``{'zeros', 'poles', 'gain', 'gain_at_hz', 'name'}`` (unknown keys raise)."""
        if not isinstance(d, dict):
            raise FilterError(f"filter module spec must be a mapping, got {type(d).__name__}")
        allowed = {"name", "zeros", "poles", "gain", "gain_at_hz"}
        extra = set(d) - allowed
        if extra:
            raise FilterError(f"filter module spec has unknown keys {sorted(extra)}; allowed {sorted(allowed)}")
        return cls(zeros=d.get("zeros", ()), poles=d.get("poles", ()), gain=d.get("gain", 1.0),
                   gain_at_hz=d.get("gain_at_hz"), name=d.get("name", ""))

    def __repr__(self):
        return (f"FilterModule(name={self.name!r}, zeros={self.zero_specs}, poles={self.pole_specs}, "
                f"gain={self.gain}, gain_at_hz={self.gain_at_hz})")


def _zpk_resp(z, p, k, f):
    f = np.asarray(f, dtype=float)
    s = 1j * TWO_PI * f
    h = np.full(s.shape, complex(k))
    for zz in z:
        h = h * (s - zz)
    for pp in p:
        h = h / (s - pp)
    return h


class Cascade:
    """A series connection of :class:`FilterModule` (continuous time).

    Parameters
    ----------
    modules : sequence of FilterModule or dict
        Modules in signal order (dicts go through :meth:`FilterModule.from_dict`).
    """

    def __init__(self, modules=()):
        self.modules = [m if isinstance(m, FilterModule) else FilterModule.from_dict(m) for m in modules]

    def zpk(self):
        """Concatenated continuous zeros, poles [rad/s] and gain."""
        zs, ps, k = [np.zeros(0, complex)], [np.zeros(0, complex)], 1.0
        for m in self.modules:
            z, p, kk = m.zpk()
            zs.append(z)
            ps.append(p)
            k *= kk
        return np.concatenate(zs), np.concatenate(ps), k

    def freqresp(self, f):
        """Complex response at ``f`` [Hz]."""
        z, p, k = self.zpk()
        return _zpk_resp(z, p, k, f)

    def tf(self):
        """Continuous ``scipy.signal.ZerosPolesGain`` of the cascade."""
        z, p, k = self.zpk()
        return sig.ZerosPolesGain(z, p, k)

    def to_control(self):
        """``control.TransferFunction`` of the cascade (for loop analysis)."""
        import control
        z, p, k = self.zpk()
        num = np.real_if_close(k * np.poly(z)) if len(z) else np.array([k])
        den = np.real_if_close(np.poly(p)) if len(p) else np.array([1.0])
        return control.tf(np.real(num), np.real(den))

    def state_space(self):
        """Continuous (A, B, C, D) realisation, well conditioned (cascade of SOS blocks).

        Returns
        -------
        A : (n, n), B : (n, 1), C : (1, n), D : (1, 1) numpy arrays
        """
        z, p, k = self.zpk()
        return zpk_to_ss_cascade(z, p, k)

    def discretize(self, fs):
        """Discrete :class:`SosFilter` at sample rate ``fs`` [Hz] (see :func:`discretize`)."""
        return discretize(self, fs)

    def to_list(self):
        """List of module dicts."""
        return [m.to_dict() for m in self.modules]

    def __len__(self):
        return len(self.modules)


def cascade_from_spec(spec):
    """Build a :class:`Cascade` from a list of module dicts (or a single module dict)."""
    if isinstance(spec, Cascade):
        return spec
    if isinstance(spec, FilterModule):
        return Cascade([spec])
    if isinstance(spec, dict):
        return Cascade([FilterModule.from_dict(spec)])
    if isinstance(spec, (list, tuple)):
        return Cascade(spec)
    raise FilterError(f"cannot build a filter cascade from {type(spec).__name__}")


def _pair_roots(r, tol=1e-9):
    """Group roots into conjugate pairs and reals; returns list of real-coefficient polys."""
    r = list(np.asarray(r, dtype=complex))
    polys = []
    cplx = [x for x in r if abs(x.imag) > tol * max(1.0, abs(x))]
    reals = [x.real for x in r if abs(x.imag) <= tol * max(1.0, abs(x))]
    cplx_pos = sorted([x for x in cplx if x.imag > 0], key=lambda x: abs(x))
    for x in cplx_pos:
        polys.append(np.array([1.0, -2.0 * x.real, abs(x) ** 2]))
    reals.sort(key=abs)
    for i in range(0, len(reals) - 1, 2):
        polys.append(np.array([1.0, -(reals[i] + reals[i + 1]), reals[i] * reals[i + 1]]))
    if len(reals) % 2:
        polys.append(np.array([0.0, 1.0, -reals[-1]]))
    return polys


def _block_ss(num, den):
    """Controllable-canonical (A, B, C, D) of a proper first- or second-order block."""
    den = np.asarray(den, float)
    num = np.asarray(num, float)
    if len(den) == 2:
        a1 = den[1] / den[0]
        n = np.concatenate([np.zeros(2 - len(num)), num]) / den[0]
        d = n[0]
        return (np.array([[-a1]]), np.array([[1.0]]), np.array([[n[1] - d * a1]]), np.array([[d]]))
    a1, a2 = den[1] / den[0], den[2] / den[0]
    n = np.concatenate([np.zeros(3 - len(num)), num]) / den[0]
    d = n[0]
    A = np.array([[-a1, -a2], [1.0, 0.0]])
    B = np.array([[1.0], [0.0]])
    C = np.array([[n[1] - d * a1, n[2] - d * a2]])
    return A, B, C, np.array([[d]])


def zpk_to_ss_cascade(z, p, k):
    """Continuous state space of ``k prod(s-z)/prod(s-p)`` built as a cascade of 2nd-order blocks.

    Better conditioned than ``tf2ss`` of the expanded polynomials for the high-order,
    widely spread filters used here. Requires ``len(z) <= len(p)``.

    Returns
    -------
    A : (n, n), B : (n, 1), C : (1, n), D : (1, 1)
    """
    z = np.asarray(z, complex)
    p = np.asarray(p, complex)
    if len(z) > len(p):
        raise FilterError(f"improper filter: {len(z)} zeros > {len(p)} poles")
    den_polys = _pair_roots(p)
    num_polys = _pair_roots(z)
    # pair numerators with denominators in order of frequency (both sorted by |root|);
    # a block with a degree-2 numerator needs a degree-2 denominator
    den_polys.sort(key=lambda q: (np.count_nonzero(q[:2]) < 2, abs(q[-1])))
    num_polys.sort(key=lambda q: (np.count_nonzero(q[:2]) < 2, abs(q[-1])))
    blocks = []
    nums = list(num_polys)
    for d in den_polys:
        deg_d = 2 if d[0] != 0 else 1
        chosen = None
        for i, n in enumerate(nums):
            deg_n = 2 if n[0] != 0 else 1
            if deg_n <= deg_d:
                chosen = nums.pop(i)
                break
        if chosen is None:
            chosen = np.array([0.0, 0.0, 1.0])
        blocks.append((chosen, d))
    if nums:
        raise FilterError("internal: could not pair the filter's zeros with its poles")
    ss = []
    for n, d in blocks:
        if d[0] == 0:
            n1, d1 = np.trim_zeros(n, 'f'), np.trim_zeros(d, 'f')
        else:
            n1, d1 = n, d
        ss.append(_block_ss(n1, d1))
    # series connection, filled in place: block j sees the output of blocks < j,
    #   x_j' = a_j x_j + b_j (C_<j x_<j + D_<j u),  y = dd_j (C_<j x_<j + D_<j u) + c_j x_j
    N = sum(a.shape[0] for a, _, _, _ in ss)
    A = np.zeros((N, N))
    B = np.zeros((N, 1))
    C = np.zeros((1, N))
    D = float(np.real(k))
    o = 0
    for a, b, c, dd in ss:
        m = a.shape[0]
        A[o:o + m, :o] = b * C[:, :o]
        A[o:o + m, o:o + m] = a
        B[o:o + m, 0] = b[:, 0] * D
        g = dd[0, 0]
        C[0, :o] *= g
        C[0, o:o + m] = c[0]
        D = g * D
        o += m
    return A, B, C, np.array([[D]])


def _check_stable_below_nyquist(z, p, fs, label):
    nyq = 0.5 * fs
    for pp in p:
        if pp.real >= 0.0:
            raise FilterError(
                f"{label}: pole at s = {pp:.4g} rad/s ({abs(pp) / TWO_PI:.4g} Hz) is not in the "
                "open left half-plane: unstable or marginal filters are refused")
        if abs(pp) / TWO_PI >= nyq:
            raise FilterError(
                f"{label}: pole at {abs(pp) / TWO_PI:.4g} Hz is at or above the Nyquist "
                f"frequency {nyq:g} Hz for fs = {fs:g} Hz")
    for zz in z:
        if abs(zz) / TWO_PI >= nyq:
            raise FilterError(
                f"{label}: zero at {abs(zz) / TWO_PI:.4g} Hz is at or above the Nyquist "
                f"frequency {nyq:g} Hz for fs = {fs:g} Hz")


def _prewarp(r, fs):
    """Prewarp each root so that the bilinear transform keeps its frequency and its Q.

    A root of magnitude ``w`` moves to ``W = 2 fs tan(w T / 2)``; a complex pair also
    gets ``Q' = Q sin(w T) / (w T)``, which compensates the bilinear compression of
    its bandwidth (``dW/dw = 1 / cos^2(w T / 2)``), so the discrete resonance has the
    continuous frequency and half-power bandwidth.
    """
    out = np.array(r, dtype=complex)
    T = 1.0 / fs
    for i, x in enumerate(out):
        w = abs(x)
        if w == 0.0:
            continue
        W = 2.0 * fs * math.tan(0.5 * w * T)
        if abs(x.imag) > 1e-12 * w and x.real != 0.0:
            q = w / (-2.0 * x.real)
            q2 = q * math.sin(w * T) / (w * T)
            re = -W / (2.0 * q2)
            im = math.sqrt(max(W * W - re * re, 0.0))
            out[i] = complex(re, math.copysign(im, x.imag))
        else:
            out[i] = x * (W / w)
    return out


def discretize(cascade, fs, fit_band=None):
    """Bilinear transform with per-root prewarping, realised as second-order sections.

    Parameters
    ----------
    cascade : Cascade, FilterModule, dict or list
        The continuous filter.
    fs : float
        Sample rate [Hz].
    fit_band : (f_lo, f_hi) or None
        Band [Hz] over which the discrete response is matched to the continuous one
        (overall gain, and the prewarp factors where the closed-form prewarp is not
        within 0.5 %); default ``(fs/1e4, fs/10)``.

    Returns
    -------
    SosFilter

    Raises
    ------
    FilterError
        For a pole in the closed right half-plane, a pole or zero at or above Nyquist,
        more zeros than poles, or a non-positive sample rate.
    """
    cascade = cascade_from_spec(cascade)
    fs = float(fs)
    if not (math.isfinite(fs) and fs > 0):
        raise FilterError(f"sample rate must be a positive number, got {fs!r}")
    z, p, k = cascade.zpk()
    label = "filter " + "+".join(m.name or "?" for m in cascade.modules)
    _check_stable_below_nyquist(z, p, fs, label)
    if len(z) > len(p):
        raise FilterError(f"{label}: {len(z)} zeros > {len(p)} poles (improper, not realisable)")
    if len(p) == 0:
        return SosFilter(np.array([[k, 0.0, 0.0, 1.0, 0.0, 0.0]]), fs, cascade=cascade)
    if fit_band is None:
        fit_band = (fs / 1e4, fs / 10.0)
    key = (tuple(np.round(z, 12)), tuple(np.round(p, 12)), float(np.real(k)), fs,
           float(fit_band[0]), float(fit_band[1]))
    try:
        zd, pd, gain = _bilinear_refined(*key)
    except _FitFailure as exc:
        raise FilterError(f"{label}: {exc}") from None
    sos = sig.zpk2sos(zd, pd, gain, pairing="nearest")
    return SosFilter(sos, fs, cascade=cascade)


class _FitFailure(Exception):
    pass


#: Relative response error (band of the fit) below which the closed-form prewarp is kept.
PREWARP_TOL = 5e-3


def _groups(r):
    """Split roots into (zeros at s=0, real roots, upper complex roots)."""
    r = np.asarray(r, complex)
    zero = [x for x in r if abs(x) == 0.0]
    tol = 1e-9
    real = [x.real for x in r if abs(x) > 0 and abs(x.imag) <= tol * abs(x)]
    upper = [x for x in r if x.imag > tol * abs(x)]
    return zero, real, upper


def _roots_from(zero, real, upper, par):
    """Roots with the real roots scaled by exp(par[i]); zeros at 0 and pairs unchanged."""
    out = [complex(0.0)] * len(zero)
    for i, x in enumerate(real):
        out.append(complex(x * math.exp(par[i])))
    for x in upper:
        out += [x, np.conj(x)]
    return np.array(out, complex)


@functools.lru_cache(maxsize=256)
def _bilinear_refined(zk, pk, k, fs, f_lo, f_hi):
    """Digital zeros, poles and gain; cached on the continuous zpk and fs.

    The analog prototype's roots are first prewarped in closed form (:func:`_prewarp`);
    if the discrete response then deviates from the continuous one by more than
    ``PREWARP_TOL`` over ``[f_lo, f_hi]`` (filters whose zero and pole counts differ
    above their roots, where the bilinear warp accumulates), the prewarp factors of
    the real roots and the overall gain are refined by ``scipy.optimize.least_squares`` on
    the complex log-ratio of the two responses.
    """
    import scipy.optimize as opt
    z = np.array(zk, complex)
    p = np.array(pk, complex)
    zw, pw = _prewarp(z, fs), _prewarp(p, fs)
    # log grid plus a linear one over the top decade, where the warp error concentrates
    grids = [np.geomspace(f_lo, f_hi, 120), np.linspace(f_hi / 10, f_hi, 120)]
    # resonant pairs above the band keep their own neighbourhood in the fit (so a
    # resonance just above fs/10 is not traded for accuracy below it)
    for x in np.concatenate([z, p]):
        fr = abs(x) / (2 * math.pi)
        if x.imag > 0 and f_hi < fr < 0.45 * fs:
            grids.append(np.linspace(0.8 * fr, min(1.2 * fr, 0.45 * fs), 30))
    f = np.unique(np.concatenate(grids))
    hc = _zpk_resp(z, p, k, f)
    good = np.isfinite(hc) & (np.abs(hc) > 0)
    if not np.any(good):
        raise _FitFailure(f"response is zero over the fit band [{f_lo:g}, {f_hi:g}] Hz")
    f, hc = f[good], hc[good]
    gz, gp = _groups(zw), _groups(pw)
    # only the real roots' prewarp factors are refined (with the gain): the closed-form
    # prewarp already keeps every resonant pair's frequency and Q
    nz = len(gz[1])
    npar = nz + len(gp[1])
    sign = 1.0 if k >= 0 else -1.0

    def digital(par):
        zz = _roots_from(*gz, par[:nz])
        pp = _roots_from(*gp, par[nz:npar])
        zd, pd, _ = sig.bilinear_zpk(zz, pp, 1.0, fs)
        _, hd = sig.freqz_zpk(zd, pd, 1.0, worN=f, fs=fs)
        return zd, pd, hd

    def resid(par):
        _, _, hd = digital(par)
        lr = np.log(sign * math.exp(par[npar]) * hd / hc)
        # wrap the phase residual to (-pi, pi]
        return np.concatenate([lr.real, np.angle(np.exp(1j * lr.imag))])

    par0 = np.zeros(npar + 1)
    _, _, hd0 = digital(par0)
    par0[npar] = float(np.mean(np.log(np.abs(hc) / np.abs(hd0))))
    zd, pd, hd = digital(par0)
    err0 = float(np.max(np.abs(sign * math.exp(par0[npar]) * hd / hc - 1)))
    if err0 > PREWARP_TOL and npar > 0:
        lim = np.full(npar + 1, math.log(2.0))
        lim[npar] = 5.0
        res = opt.least_squares(resid, par0, bounds=(par0 - lim, par0 + lim), xtol=1e-12,
                                ftol=1e-12, max_nfev=40)
        zd1, pd1, hd1 = digital(res.x)
        err1 = float(np.max(np.abs(sign * math.exp(res.x[npar]) * hd1 / hc - 1)))
        if err1 < err0:
            zd, pd, par0 = zd1, pd1, res.x
    return zd, pd, sign * math.exp(par0[npar])


class SosFilter:
    """Second-order-section filter with per-sample and block processing.

    The state ``zi`` has shape (n_sections, 2) in the direct-form-II-transposed
    convention of ``scipy.signal.sosfilt``, so :meth:`step` and :meth:`block` can be
    interleaved freely.

    Parameters
    ----------
    sos : array_like, shape (n_sections, 6)
        ``[b0, b1, b2, 1, a1, a2]`` rows.
    fs : float
        Sample rate [Hz] (kept for reference and frequency responses).
    cascade : Cascade, optional
        The continuous filter it came from.
    """

    def __init__(self, sos, fs, cascade=None):
        sos = np.atleast_2d(np.asarray(sos, dtype=float))
        if sos.ndim != 2 or sos.shape[1] != 6:
            raise FilterError(f"sos must have shape (n, 6), got {sos.shape}")
        if not np.all(np.isfinite(sos)):
            raise FilterError("sos coefficients must be finite")
        if not np.allclose(sos[:, 3], 1.0):
            sos = sos / sos[:, 3:4]
        # stability of the discrete poles (|z| < 1)
        for row in sos:
            r = np.roots(row[3:])
            if np.any(np.abs(r) >= 1.0):
                raise FilterError(f"unstable second-order section {row.tolist()}: pole radius "
                                  f"{np.max(np.abs(r)):.6g} >= 1")
        self.sos = sos
        self.fs = float(fs)
        self.cascade = cascade
        self._coef = [tuple(map(float, row[[0, 1, 2, 4, 5]])) for row in sos]
        self._state = [[0.0, 0.0] for _ in range(sos.shape[0])]

    @property
    def n_sections(self):
        return self.sos.shape[0]

    def reset(self):
        """Zero the state."""
        for s in self._state:
            s[0] = s[1] = 0.0

    def get_state(self):
        """Copy of the state, shape (n_sections, 2)."""
        return np.array(self._state, dtype=float)

    def set_state(self, zi):
        """Set the state from an (n_sections, 2) array (finite values only)."""
        zi = np.asarray(zi, dtype=float)
        if zi.shape != (self.n_sections, 2):
            raise FilterError(f"state must have shape {(self.n_sections, 2)}, got {zi.shape}")
        if not np.all(np.isfinite(zi)):
            raise FilterError("state must be finite")
        self._state = [[float(a), float(b)] for a, b in zi]

    def step(self, x):
        """Filter one sample.

        Parameters
        ----------
        x : float

        Returns
        -------
        float

        Raises
        ------
        FilterError
            For a non-finite input (the state is left untouched).
        """
        x = float(x)
        if not math.isfinite(x):
            raise FilterError(f"non-finite input {x!r}; the filter state was not changed")
        for (b0, b1, b2, a1, a2), st in zip(self._coef, self._state):
            y = b0 * x + st[0]
            st[0] = b1 * x - a1 * y + st[1]
            st[1] = b2 * x - a2 * y
            x = y
        return x

    def block(self, x):
        """Filter a block with ``scipy.signal.sosfilt``, continuing from (and updating) the state.

        Parameters
        ----------
        x : array_like, shape (k,)

        Returns
        -------
        numpy.ndarray, shape (k,)
        """
        x = np.asarray(x, dtype=float)
        if x.ndim != 1:
            raise FilterError(f"block input must be 1-D, got shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise FilterError("non-finite value in block input; the filter state was not changed")
        y, zf = sig.sosfilt(self.sos, x, zi=self.get_state())
        self.set_state(zf)
        return y

    def freqresp(self, f):
        """Discrete complex response at ``f`` [Hz]."""
        _, h = sig.sosfreqz(self.sos, worN=np.asarray(f, dtype=float), fs=self.fs)
        return h

    def ss_matrices(self):
        """Discrete state space (A, B, C, D) whose state is the stacked DF2T state.

        The state vector is ``[zi[0,0], zi[0,1], zi[1,0], ...]``, identical to
        :meth:`get_state` flattened, so the bank's vectorised step and this filter's
        own step evolve the same variables.

        Returns
        -------
        A : (2m, 2m), B : (2m,), C : (2m,), D : float
        """
        m = self.n_sections
        n = 2 * m
        A = np.zeros((n, n))
        B = np.zeros(n)
        C = np.zeros(n)
        # input to section i as an affine function of state and input: x_i = cx . z + dx u
        cx = np.zeros(n)
        dx = 1.0
        for i, (b0, b1, b2, a1, a2) in enumerate(self._coef):
            j = 2 * i
            # y_i = b0 x_i + z_i0
            cy = b0 * cx
            cy[j] += 1.0
            dy = b0 * dx
            # z_i0' = b1 x_i - a1 y_i + z_i1 ; z_i1' = b2 x_i - a2 y_i
            A[j] = b1 * cx - a1 * cy
            A[j, j + 1] += 1.0
            B[j] = b1 * dx - a1 * dy
            A[j + 1] = b2 * cx - a2 * cy
            B[j + 1] = b2 * dx - a2 * dy
            cx, dx = cy, dy
        C[:] = cx
        return A, B, C, float(dx)
