"""Noise models of the plant simulator and a seeded streaming Gaussian-noise generator.

Amplitude spectral densities (one-sided, [unit/sqrt(Hz)]) are plain functions of
frequency [Hz]:

* :func:`osem_noise_asd` -- per-sensor OSEM readout noise, a monotone cubic (PCHIP) in
  log-log through the knots of ``config/noise.yaml``;
* :func:`suspoint_asd` -- suspension-point motion per DOF: the measured L spectrum
  (``data/suspoint_L.mat``) or a broken power law fitted to it, scaled to the other DOFs
  by the documented assumptions of ``config/noise.yaml``.

:class:`NoiseGenerator` turns an ASD into a stationary Gaussian time series.

Method (and why). Each segment ``j`` of ``N`` samples is synthesised in the frequency
domain: complex Gaussian bins scaled by the target ASD, inverse real FFT. Segments
overlap by half and are cross-faded with a power-complementary window ``w``
(``w(t)^2 + w(t + N/2)^2 = 1``), so the variance is constant and the output's PSD is the
target convolved with ``|W(f)|^2`` -- a kernel a few ``1/(N dt)`` wide. Segment ``j``
draws its numbers from its own ``SeedSequence(seed, spawn_key=(..., j))``, so any sample
depends only on the seed and its index: the same seed gives the same samples whatever
the block sizes of ``next(n)``. An IIR fit was rejected: the measured ground ASD spans
six decades between 0.1 and 10 Hz with a sharp microseism edge, which no low-order
filter at a 512 Hz rate follows to 10 %. The window is the Vorbis window
``sin(pi/2 sin^2(pi t / N))``, whose sidelobes fall as ``f^-3`` (power ``f^-6``) instead
of the sine window's ``f^-2``: the strong sub-0.1 Hz ground motion then leaks nothing
measurable to 10 Hz, 12 decades of power below it.
"""

import functools
from pathlib import Path

import numpy as np
import scipy.interpolate
import scipy.io
import scipy.optimize
import scipy.signal
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.paths import config_path

__all__ = [
    "load_noise_config", "osem_noise_asd", "load_suspoint_data", "suspoint_asd",
    "BrokenPowerLaw", "fit_broken_power_law", "NoiseGenerator", "synthesize",
    "vorbis_window", "welch_asd", "band_average_ratio",
]

DATA_DIR = Path(__file__).resolve().parent / "data"
SUSPOINT_MAT = DATA_DIR / "suspoint_L.mat"
DEFAULT_CONFIG = "noise.yaml"


# ---------------------------------------------------------------------------- config

def _validate_config(cfg):
    if not isinstance(cfg, dict):
        raise ValueError("noise config must be a mapping")
    for key in ("osem", "suspoint", "synthesis"):
        if not isinstance(cfg.get(key), dict):
            raise ValueError(f"noise config: missing section '{key}'")
    knots = np.asarray(cfg["osem"].get("knots"), dtype=float)
    if knots.ndim != 2 or knots.shape[1] != 2 or knots.shape[0] < 2:
        raise ValueError("osem.knots must be a list of at least two [f_Hz, asd] pairs")
    if not np.all(np.isfinite(knots)) or np.any(knots <= 0):
        raise ValueError("osem.knots: frequencies and ASDs must be finite and > 0")
    if np.any(np.diff(knots[:, 0]) <= 0):
        raise ValueError("osem.knots: frequencies must increase strictly")
    if cfg["osem"].get("below_first_knot", "flat") not in ("flat", "slope"):
        raise ValueError("osem.below_first_knot must be 'flat' or 'slope'")
    sp = cfg["suspoint"]
    if sp.get("model") not in ("measured", "broken_power_law"):
        raise ValueError(f"suspoint.model must be 'measured' or 'broken_power_law', "
                         f"got {sp.get('model')!r}")
    if sp.get("below_data") not in ("zero", "hold"):
        raise ValueError(f"suspoint.below_data must be 'zero' or 'hold', "
                         f"got {sp.get('below_data')!r}")
    dofs = sp.get("dofs")
    if not isinstance(dofs, dict) or set(dofs) != set(DOFS):
        raise ValueError(f"suspoint.dofs must give exactly the DOFs {DOFS}")
    for d in DOFS:
        _dof_factor(dofs, d)  # raises on a bad entry or a cycle
    seg = float(cfg["synthesis"].get("segment_duration_s", 0))
    if not np.isfinite(seg) or seg <= 0:
        raise ValueError("synthesis.segment_duration_s must be > 0")
    return cfg


@functools.lru_cache(maxsize=8)
def _load_config_cached(path):
    with open(path) as fh:
        cfg = yaml.safe_load(fh)
    try:
        return _validate_config(cfg)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def load_noise_config(name=DEFAULT_CONFIG):
    """Load and validate the noise configuration.

    Parameters
    ----------
    name : str, pathlib.Path or dict
        A path or a file name in the config directory, or an already parsed mapping
        (validated and returned).

    Returns
    -------
    dict
        The parsed YAML (cached; do not modify it in place).

    Raises
    ------
    ValueError
        With the file name and the reason, for a malformed configuration.
    """
    if isinstance(name, dict):
        return _validate_config(name)
    return _load_config_cached(str(Path(config_path(name)).resolve()))


def _cfg(config):
    return load_noise_config() if config is None else load_noise_config(config)


def _freqs(f):
    f = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequencies must be finite and > 0 Hz")
    return f


# ------------------------------------------------------------------------ OSEM noise

@functools.lru_cache(maxsize=8)
def _osem_interpolant(knots):
    k = np.asarray(knots)
    lf, la = np.log10(k[:, 0]), np.log10(k[:, 1])
    slope0 = (la[1] - la[0]) / (lf[1] - lf[0])
    # Guard knots one decade outside: flat above, on the first-interval line below.
    # PCHIP's end slopes then match these extrapolations (smooth joints), and the shape
    # inside the specified band does not depend on the choice made below it.
    x = np.concatenate([[lf[0] - 1.0], lf, [lf[-1] + 1.0]])
    y = np.concatenate([[la[0] - slope0], la, [la[-1]]])
    return lf, la, slope0, scipy.interpolate.PchipInterpolator(x, y, extrapolate=False)


def osem_noise_asd(f, config=None):
    """OSEM readout noise of one sensor.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz], > 0.
    config : dict or str, optional
        Noise config (default ``config/noise.yaml``).

    Returns
    -------
    numpy.ndarray, same shape as ``f``
        ASD [m/sqrt(Hz)]: PCHIP in log-log through the knots, flat above the last knot;
        below the first knot flat (``osem.below_first_knot: flat``) or the
        first-interval log-log slope continued (``slope``).
    """
    f = _freqs(f)
    osem = _cfg(config)["osem"]
    knots = tuple(map(tuple, osem["knots"]))
    below = osem.get("below_first_knot", "flat")
    lf, la, slope0, interp = _osem_interpolant(knots)
    x = np.log10(f)
    y = interp(x)
    y = np.where(x < lf[0], la[0] + (slope0 * (x - lf[0]) if below == "slope" else 0.0), y)
    y = np.where(x > lf[-1], la[-1], y)
    return 10.0 ** y


# ------------------------------------------------------------- suspension-point motion

@functools.lru_cache(maxsize=1)
def load_suspoint_data(path=None):
    """Measured suspension-point L spectrum.

    Parameters
    ----------
    path : str, optional
        MAT file (default: the shipped ``data/suspoint_L.mat``).

    Returns
    -------
    freq : numpy.ndarray, shape (m,)
        Frequencies [Hz], increasing.
    asd : numpy.ndarray, shape (m,)
        ASD [m/sqrt(Hz)] (LHO ETMX GS13, ER7, LIGO T1500318).
    """
    s = scipy.io.loadmat(str(path or SUSPOINT_MAT))["suspoint_L"]
    f = np.asarray(s["freq"][0, 0], dtype=float).ravel()
    a = np.asarray(s["asd"][0, 0], dtype=float).ravel()
    if f.shape != a.shape or np.any(np.diff(f) <= 0) or np.any(a <= 0):
        raise ValueError(f"{path or SUSPOINT_MAT}: malformed suspoint_L data")
    f.setflags(write=False)
    a.setflags(write=False)
    return f, a


def _dof_factor(dofs, dof, _seen=()):
    """Factor [m/m or rad/m] of a DOF's spectrum relative to the L spectrum."""
    if dof in _seen:
        raise ValueError(f"suspoint.dofs: cyclic 'from' reference through {dof}")
    e = dofs.get(dof)
    if not isinstance(e, dict):
        raise ValueError(f"suspoint.dofs.{dof} must be a mapping")
    if "scale" in e:
        s = float(e["scale"])
        if not np.isfinite(s) or s < 0:
            raise ValueError(f"suspoint.dofs.{dof}.scale must be finite and >= 0")
        src = e.get("from", "L")
        if dof == "L":
            if src != "L":
                raise ValueError("suspoint.dofs.L is the measured spectrum; it has no 'from'")
            return s
        return s * _dof_factor(dofs, src, _seen + (dof,))
    if "lever_m" in e:
        lever = float(e["lever_m"])
        if not np.isfinite(lever) or lever <= 0:
            raise ValueError(f"suspoint.dofs.{dof}.lever_m must be finite and > 0")
        src = e.get("from")
        if src not in DOFS[:3]:
            raise ValueError(f"suspoint.dofs.{dof}: 'from' must be a translation L, T or V")
        return _dof_factor(dofs, src, _seen + (dof,)) / lever
    raise ValueError(f"suspoint.dofs.{dof} needs 'scale' or 'lever_m'")


def suspoint_asd(f, dof="L", model=None, config=None):
    """Suspension-point motion ASD of one DOF.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz], > 0.
    dof : str
        One of ``L, T, V`` [m/sqrt(Hz)] or ``R, P, Y`` [rad/sqrt(Hz)] (``SP.`` prefix
        allowed).
    model : {'measured', 'broken_power_law'}, optional
        L spectrum to use; the config's ``suspoint.model`` if None.
    config : dict or str, optional
        Noise config.

    Returns
    -------
    numpy.ndarray, same shape as ``f``
    """
    cfg = _cfg(config)
    sp = cfg["suspoint"]
    d = dof[3:] if isinstance(dof, str) and dof.startswith("SP.") else dof
    if d not in DOFS:
        raise ValueError(f"unknown suspension-point DOF {dof!r}; expected one of {DOFS}")
    f = _freqs(f)
    model = model or sp["model"]
    if model == "measured":
        fd, ad = load_suspoint_data()
        y = 10.0 ** np.interp(np.log10(f), np.log10(fd), np.log10(ad))
        if sp["below_data"] == "zero":
            y = np.where(f < fd[0], 0.0, y)
    elif model == "broken_power_law":
        y = _fitted_suspoint(tuple(sp["broken_power_law"]["fit_band_hz"]),
                             tuple(sp["broken_power_law"]["initial_breaks_hz"]))(f)
    else:
        raise ValueError(f"unknown suspension-point model {model!r}")
    return _dof_factor(sp["dofs"], d) * y


class BrokenPowerLaw:
    """Continuous broken power law: ``asd = a_i f^-b_i`` in band ``i``.

    Parameters
    ----------
    breaks : array_like, shape (k,)
        Break frequencies [Hz], increasing.
    log10_a0 : float
        ``log10`` of the first band's amplitude at 1 Hz [unit/sqrt(Hz)].
    slopes : array_like, shape (k + 1,)
        Exponents ``b_i`` (ASD ~ ``f^-b_i``) of the bands, lowest first.
    """

    def __init__(self, breaks, log10_a0, slopes):
        self.breaks = np.asarray(breaks, dtype=float)
        self.slopes = np.asarray(slopes, dtype=float)
        self.log10_a0 = float(log10_a0)
        if self.slopes.shape != (self.breaks.size + 1,):
            raise ValueError("need one more slope than breaks")
        if np.any(np.diff(self.breaks) <= 0) or np.any(self.breaks <= 0):
            raise ValueError("breaks must be > 0 and increasing")
        self.rms_log10_error = np.nan
        self.fit_band = (np.nan, np.nan)

    def log10(self, f):
        """``log10`` of the ASD at ``f`` [Hz]."""
        x = np.log10(_freqs(f))
        y = self.log10_a0 - self.slopes[0] * x
        for lb, db in zip(np.log10(self.breaks), np.diff(self.slopes)):
            y = y - db * np.maximum(0.0, x - lb)
        return y

    def __call__(self, f):
        return 10.0 ** self.log10(f)

    @property
    def amplitudes(self):
        """``a_i`` of each band (value of its power law extended to 1 Hz)."""
        out, la = [], self.log10_a0
        out.append(10 ** la)
        for lb, db in zip(np.log10(self.breaks), np.diff(self.slopes)):
            la = la + db * lb
            out.append(10 ** la)
        return np.array(out)

    def as_dict(self):
        """Fit result as plain numbers (for JSON reports)."""
        return {"breaks_hz": self.breaks.tolist(), "slopes_b": self.slopes.tolist(),
                "amplitudes_a": self.amplitudes.tolist(),
                "rms_log10_error": float(self.rms_log10_error),
                "fit_band_hz": list(self.fit_band)}


def _hinge_design(x, log_breaks):
    cols = [np.ones_like(x), -x] + [-np.maximum(0.0, x - lb) for lb in log_breaks]
    return np.stack(cols, axis=1)


def fit_broken_power_law(f, asd, initial_breaks, band=(0.1, 30.0), free_breaks=True,
                         bins_per_decade=100):
    """Least-squares fit of a continuous broken power law in log10(ASD).

    The data are first PSD-averaged in log-spaced bins, so that every part of the band
    weighs the same (the measured spectrum is linearly spaced: two thirds of its points
    lie between 10 and 30 Hz) and the fit is fast.

    Parameters
    ----------
    f, asd : array_like, shape (m,)
        Frequencies [Hz] and ASD values (> 0).
    initial_breaks : array_like, shape (k,)
        Break frequencies [Hz] (start values if ``free_breaks``), inside ``band``.
    band : (float, float)
        Fit band [Hz].
    free_breaks : bool
        Optimise the break positions (variable projection: amplitudes and slopes are
        solved linearly for each trial set of breaks).
    bins_per_decade : int or None
        Log-spaced averaging bins (None: fit the points as given).

    Returns
    -------
    BrokenPowerLaw
        With ``rms_log10_error``: rms of ``log10(fit / data)`` over the data points in
        the band (not the bins).
    """
    f = np.asarray(f, dtype=float)
    asd = np.asarray(asd, dtype=float)
    if f.shape != asd.shape or f.ndim != 1:
        raise ValueError("f and asd must be 1-D arrays of the same length")
    if np.any(asd <= 0) or np.any(f <= 0):
        raise ValueError("f and asd must be > 0")
    lo, hi = band
    m = (f >= lo) & (f <= hi)
    x_all, y_all = np.log10(f[m]), np.log10(asd[m])
    if m.sum() < 3:
        raise ValueError("fewer than 3 data points in the fit band")
    if bins_per_decade:
        nb = int(np.ceil((x_all.max() - x_all.min()) * bins_per_decade))
        idx = np.minimum(((x_all - x_all.min()) * bins_per_decade).astype(int), nb - 1)
        cnt = np.bincount(idx, minlength=nb)
        keep = cnt > 0
        x = (np.bincount(idx, x_all, nb)[keep]) / cnt[keep]
        y = 0.5 * np.log10(np.bincount(idx, asd[m] ** 2, nb)[keep] / cnt[keep])
    else:
        x, y = x_all, y_all
    b0 = np.log10(np.asarray(initial_breaks, dtype=float))
    if b0.size == 0 or np.any(b0 <= x.min()) or np.any(b0 >= x.max()) or np.any(np.diff(b0) <= 0):
        raise ValueError("initial breaks must be increasing and inside the fit band")

    def solve(lb):
        A = _hinge_design(x, np.sort(lb))
        c, *_ = np.linalg.lstsq(A, y, rcond=None)
        return c, A @ c - y

    lb = b0
    if free_breaks:
        res = scipy.optimize.least_squares(
            lambda v: solve(v)[1], b0, bounds=(x.min() + 1e-3, x.max() - 1e-3),
            diff_step=1e-3)
        lb = np.sort(res.x)
    c, _ = solve(lb)
    slopes = np.concatenate([[c[1]], c[1] + np.cumsum(c[2:])])
    out = BrokenPowerLaw(10 ** lb, c[0], slopes)
    out.rms_log10_error = float(np.sqrt(np.mean((out.log10(10 ** x_all) - y_all) ** 2)))
    out.fit_band = (float(lo), float(hi))
    return out


@functools.lru_cache(maxsize=4)
def _fitted_suspoint(band, initial_breaks):
    fd, ad = load_suspoint_data()
    return fit_broken_power_law(fd, ad, initial_breaks, band)


# -------------------------------------------------------------------- time series

def vorbis_window(n):
    """Power-complementary window of length ``n`` (even): ``w[i]^2 + w[i + n/2]^2 = 1``.

    Parameters
    ----------
    n : int

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    t = (np.arange(n) + 0.5) / n
    return np.sin(0.5 * np.pi * np.sin(np.pi * t) ** 2)


class NoiseGenerator:
    """Seeded stationary Gaussian noise with a given ASD, produced in any block sizes.

    Parameters
    ----------
    asd : callable
        ``asd(f) -> ASD`` for an array of frequencies [Hz] > 0, one-sided
        [unit/sqrt(Hz)]; evaluated once, on the segment's FFT grid.
    fs : float
        Sample rate [Hz].
    seed : int or numpy.random.SeedSequence
        Seed; the same seed gives the same samples.
    segment_duration : float, optional
        Synthesis segment length [s] (rounded up to a power of two samples); the
        frequency grid is its inverse. Default: ``synthesis.segment_duration_s`` of the
        noise config (256 s).
    f_min : float, optional
        Nothing is synthesised below this frequency [Hz] (default: all bins above DC).
    offset : int, optional
        The stream starts (and restarts on ``reset``) at this sample of the underlying
        seeded sequence. Streams that share a segment length but differ in offset
        synthesise their new segments at different times (spreads the cost).

    Notes
    -----
    Sample ``t`` (counted from ``reset``) is the cross-fade of segments ``m`` and
    ``m + 1``, ``m = t // H``, ``H = N / 2``, each a periodic Gaussian record of ``N``
    samples whose FFT bins have variance ``asd(f_k)^2 fs N / 2`` (so that the variance
    of the record is the integral of the PSD). DC and Nyquist bins are zero.
    """

    def __init__(self, asd, fs, seed, segment_duration=None, f_min=None, offset=0):
        if isinstance(offset, bool) or int(offset) != offset or offset < 0:
            raise ValueError(f"offset must be an integer >= 0, got {offset!r}")
        self.offset = int(offset)
        fs = float(fs)
        if not np.isfinite(fs) or fs <= 0:
            raise ValueError(f"sample rate must be finite and > 0 Hz, got {fs}")
        if segment_duration is None:
            segment_duration = load_noise_config()["synthesis"]["segment_duration_s"]
        segment_duration = float(segment_duration)
        if not np.isfinite(segment_duration) or segment_duration * fs < 4:
            raise ValueError("segment_duration must be finite and at least 4 samples long")
        n = int(2 ** np.ceil(np.log2(segment_duration * fs)))
        self.fs, self.nseg, self.hop = fs, n, n // 2
        f = np.fft.rfftfreq(n, 1.0 / fs)
        inner = np.asarray(asd(f[1:-1]), dtype=float)
        if inner.shape != f[1:-1].shape or not np.all(np.isfinite(inner)) or np.any(inner < 0):
            raise ValueError("asd(f) must return finite values >= 0 of the shape of f")
        a = np.zeros(f.size)
        a[1:-1] = inner
        if f_min is not None:
            f_min = float(f_min)
            if not np.isfinite(f_min) or f_min < 0:
                raise ValueError(f"f_min must be finite and >= 0 Hz, got {f_min}")
            a[f < f_min] = 0.0
        # E|X_k|^2 = P_k fs N / 2 with X_k = amp_k (g1 + i g2), E|g1 + i g2|^2 = 2.
        self._amp = a * np.sqrt(fs * n / 4.0)
        self._win = vorbis_window(n)
        self.variance = float(np.sum(a[1:-1] ** 2) * fs / n)  # [unit^2], integral of PSD
        if isinstance(seed, np.random.SeedSequence):
            self._entropy, self._key = seed.entropy, tuple(seed.spawn_key)
        else:
            if seed is None:
                raise ValueError("a seed is required (determinism)")
            self._entropy, self._key = int(seed), ()
        self.reset()

    def reset(self):
        """Restart the stream (the same samples again)."""
        self._pos = self.offset
        self._block_index = -1
        self._block = np.zeros(0)
        self._seg_cache = {}

    def _segment(self, j):
        seg = self._seg_cache.get(j)
        if seg is None:
            rng = np.random.default_rng(
                np.random.SeedSequence(self._entropy, spawn_key=self._key + (j,)))
            g = rng.standard_normal((2, self._amp.size))
            seg = np.fft.irfft(self._amp * (g[0] + 1j * g[1]), n=self.nseg) * self._win
            # Keep only what the next hop block needs (segments j and j + 1).
            self._seg_cache = {k: v for k, v in self._seg_cache.items() if k >= j - 1}
            self._seg_cache[j] = seg
        return seg

    def _hop_block(self, m):
        h = self.hop
        return self._segment(m)[h:] + self._segment(m + 1)[:h]

    def next(self, n):
        """The next ``n`` samples of the stream.

        Parameters
        ----------
        n : int
            Number of samples (>= 0).

        Returns
        -------
        numpy.ndarray, shape (n,)
        """
        if isinstance(n, bool) or int(n) != n or n < 0:
            raise ValueError(f"number of samples must be an integer >= 0, got {n!r}")
        n = int(n)
        out = np.empty(n)
        i = 0
        while i < n:
            m, off = divmod(self._pos, self.hop)
            if m != self._block_index:
                self._block = self._hop_block(m)
                self._block_index = m
            take = min(n - i, self.hop - off)
            out[i:i + take] = self._block[off:off + take]
            i += take
            self._pos += take
        return out

    @property
    def position(self):
        """Samples delivered since the last ``reset``."""
        return self._pos - self.offset


def synthesize(asd, fs, n, seed, **kwargs):
    """``n`` samples of noise with ASD ``asd`` at ``fs`` (see :class:`NoiseGenerator`)."""
    return NoiseGenerator(asd, fs, seed, **kwargs).next(n)


# ------------------------------------------------------------------- verification

def welch_asd(x, fs, nperseg, window="hann"):
    """Welch ASD estimate (mean of 50 %-overlapping windowed periodograms).

    Parameters
    ----------
    x : array_like, shape (n,)
    fs : float
        Sample rate [Hz].
    nperseg : int
        Samples per periodogram; resolution ``fs / nperseg``.
    window : str
        Window; Hann keeps leakage from strong low-frequency content (sidelobes fall
        18 dB/octave) below the steep high-frequency ground spectrum.

    Returns
    -------
    f : numpy.ndarray
        Frequencies [Hz].
    asd : numpy.ndarray
        ASD [unit/sqrt(Hz)].
    """
    f, p = scipy.signal.welch(np.asarray(x, dtype=float), fs=fs, window=window,
                              nperseg=nperseg, noverlap=nperseg // 2, detrend="constant")
    return f, np.sqrt(p)


def band_average_ratio(f, asd_est, asd_target, fmin, fmax, bands_per_decade=10):
    """Ratio of an estimated to a target ASD, PSD-averaged in log-spaced bands.

    Averaging the PSD over the bins of a band removes the estimate's scatter (and the
    measured target's) without biasing the level.

    Parameters
    ----------
    f : numpy.ndarray, shape (m,)
        Frequencies [Hz] of the estimate.
    asd_est : numpy.ndarray, shape (m,)
    asd_target : callable or numpy.ndarray
        Target ASD function or its values at ``f``.
    fmin, fmax : float
        Band [Hz] of the comparison.
    bands_per_decade : int

    Returns
    -------
    centres : numpy.ndarray, shape (b,)
        Band centres [Hz] (geometric), bands with at least one bin only.
    ratio : numpy.ndarray, shape (b,)
        ``sqrt(mean PSD_est / mean PSD_target)`` per band.
    """
    tgt = asd_target(f[f > 0]) if callable(asd_target) else np.asarray(asd_target)[f > 0]
    est = np.asarray(asd_est)[f > 0]
    ff = f[f > 0]
    nb = int(np.ceil(np.log10(fmax / fmin) * bands_per_decade))
    edges = np.geomspace(fmin, fmax, nb + 1)
    centres, ratio = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (ff >= lo) & (ff < hi)
        if m.any():
            centres.append(np.sqrt(lo * hi))
            ratio.append(np.sqrt(np.mean(est[m] ** 2) / np.mean(tgt[m] ** 2)))
    return np.array(centres), np.array(ratio)
