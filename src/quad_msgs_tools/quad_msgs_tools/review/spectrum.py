"""High-dynamic-range spectrum estimate: pre-whitened Welch with its own floor.

The test-mass motion of a quad falls by more than ten decades between the microseism
(0.15 Hz, ~1e-6 m/sqrt(Hz)) and 10 Hz (~1e-20 m/sqrt(Hz)). A plain windowed periodogram
cannot see that far: the window's sidelobes leak the low-frequency power into every
higher bin (a Hann window's power sidelobes fall as ``m^-6`` with the distance ``m`` in
bins: 11 decades at 80 bins, the 8 s segments of the old review). This module

1. **pre-whitens** by differencing ``d`` times, ``y = (1 - z^-1)^d x``, which multiplies
   the PSD by the exact gain ``D_d(f) = (2 sin(pi f / fs))^(2 d)`` (``f^(2d)`` at low
   frequency: ~7 decades of power between 0.15 and 10 Hz for ``d = 4``);
2. estimates the PSD of ``y`` with Welch's method (Hann taper, 50 % overlap, constant
   detrend, long segments: the leakage falls as ``(f T)^-6``), segment by segment,
   never across a gap or an excluded transient;
3. divides by ``D_d(f)`` (the correction applied back), for several orders ``d`` at once,
   and keeps at each frequency the order whose **floor** is lowest relative to its
   estimate.

The floor of an estimate is what the estimator would report at that frequency if the
process had no power there: the leakage of the (whitened) spectrum's other bins through
the taper's sidelobes beyond its main lobe, computed from the whitened estimate itself
with the exact Hann spectral window, plus the white floor of the data's own float
precision, ``q^2 / (6 fs)`` with ``q^2`` the mean square spacing of the doubles at the
samples' ``|x|`` (rounding to the nearest double is an error uniform over one spacing,
variance ``q^2 / 12``; a 2e-5 m offset: ``q = 3.4e-21`` m, 8.7e-23 m/sqrt(Hz) at 256 Hz). A white
noise above the floor is resolved; one below it is not, and :class:`HdrSpectrum` says
"below the floor" (``resolved`` False) instead of giving the number as a measurement.

Pure numpy; no ROS. :class:`HdrWelch` is the streaming accumulator (the review feeds it
block by block), :func:`hdr_spectrum` the whole-array entry.
"""

import functools
import math

import numpy as np

__all__ = ["difference_gain", "hann_leakage_kernel", "HdrWelch", "HdrSpectrum",
           "hdr_spectrum", "stretches", "band_mean", "DEFAULT_ORDERS"]

#: Differencing orders tried by default (0: no pre-whitening).
DEFAULT_ORDERS = (0, 2, 4, 6)


def difference_gain(f, fs, order):
    """PSD gain of ``order`` first differences at frequency ``f``.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz], ``0 <= f <= fs / 2``.
    fs : float
        Sample rate [Hz].
    order : int
        Number of differences ``d >= 0``.

    Returns
    -------
    numpy.ndarray
        ``|1 - exp(-2 pi i f / fs)|^(2 d) = (2 sin(pi f / fs))^(2 d)`` (1 for ``d = 0``).
    """
    f = np.asarray(f, dtype=float)
    if order == 0:
        return np.ones_like(f)
    return (2.0 * np.sin(np.pi * f / fs)) ** (2 * int(order))


def _hann_dtft(nu, n):
    """DTFT of the periodic Hann window of length ``n`` at ``nu`` bins (not integers)."""
    def dirichlet(v):
        return np.exp(-1j * np.pi * v * (n - 1) / n) * np.sin(np.pi * v) / np.sin(np.pi * v / n)
    return 0.5 * dirichlet(nu) - 0.25 * dirichlet(nu - 1.0) - 0.25 * dirichlet(nu + 1.0)


@functools.lru_cache(maxsize=8)
def hann_leakage_kernel(n, oversample=16):
    """Spectral window of the periodic Hann taper, integrated over each bin.

    ``K[m]`` is the share of a white PSD one bin wide at offset ``m`` bins that a Hann
    periodogram of ``n`` samples puts into a bin: ``int_{m-1/2}^{m+1/2} |W(nu)|^2 dnu``
    normalised to ``sum K = 1`` (Parseval), evaluated with the closed-form DTFT at
    ``oversample`` points per bin (midpoint rule). The expected periodogram of a PSD
    ``S`` that is constant over each bin is the circular convolution ``K * S``.

    Parameters
    ----------
    n : int
        Segment length [samples], even, >= 16.
    oversample : int
        Evaluation points per bin.

    Returns
    -------
    numpy.ndarray, shape (n,)
        ``K[m]`` for ``m = 0 .. n-1`` (circular: ``K[n - m] = K[m]``), read-only.
    """
    n = int(n)
    if n < 16 or n % 2:
        raise ValueError(f"segment length must be even and >= 16, got {n}")
    p = int(oversample)
    # sub-bin points m - 1/2 + (i + 1/2)/p: never an integer for even p, so no 0/0
    sub = (np.arange(p) + 0.5) / p - 0.5
    half = n // 2
    m = np.arange(-half, half)
    nu = m[:, None] + sub[None, :]
    w2 = np.abs(_hann_dtft(nu, n)) ** 2
    k = w2.mean(axis=1)
    k = k / k.sum()
    out = np.empty(n)
    out[m % n] = k
    out.setflags(write=False)
    return out


def _periodic_hann(n):
    return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)


def stretches(valid):
    """Contiguous runs of True in a boolean mask.

    Parameters
    ----------
    valid : array_like of bool, shape (k,)

    Returns
    -------
    list of (start, stop)
        Index ranges ``valid[start:stop]`` all True, in order.
    """
    v = np.asarray(valid, dtype=bool).astype(np.int8)
    d = np.diff(np.concatenate([[0], v, [0]]))
    starts = np.flatnonzero(d == 1)
    stops = np.flatnonzero(d == -1)
    return list(zip(starts.tolist(), stops.tolist()))


def band_mean(f, psd, lo, hi):
    """Mean of a binned PSD over the bins with ``lo <= f < hi``.

    Parameters
    ----------
    f : (nf,) bin frequencies [Hz], uniform
    psd : (nf,) or (nf, m)
    lo, hi : float, band [Hz]

    Returns
    -------
    mean : float or (m,) ndarray (nan when no bin falls in the band)
    n_bins : int
    """
    sel = (f >= lo) & (f < hi)
    n = int(sel.sum())
    if n == 0:
        shape = np.asarray(psd).shape[1:]
        return (np.full(shape, np.nan) if shape else math.nan), 0
    return np.asarray(psd)[sel].mean(axis=0), n


class HdrSpectrum:
    """Result of the high-dynamic-range estimate.

    Attributes
    ----------
    f : (nf,) bin frequencies [Hz] (``fs / nperseg`` apart)
    psd : (nf, m) one-sided PSD [unit^2/Hz] at the chosen order per bin
    floor_psd : (nf, m) the estimate's floor at that order [unit^2/Hz]
    order : (nf, m) int, differencing order used per bin
    n_segments : int
    nperseg : int
    fs : float
    resolve_factor : float
        An ASD counts as resolved when it is at least this factor above its floor.
    quantum : (m,) rms spacing ``q`` of the doubles of the data [unit]
    """

    def __init__(self, f, psd, floor_psd, order, n_segments, nperseg, fs, resolve_factor,
                 quantum, orders):
        self.f, self.psd, self.floor_psd, self.order = f, psd, floor_psd, order
        self.n_segments, self.nperseg, self.fs = int(n_segments), int(nperseg), float(fs)
        self.resolve_factor = float(resolve_factor)
        self.quantum = quantum
        self.orders = tuple(orders)

    @property
    def asd(self):
        """One-sided ASD [unit/sqrt(Hz)], (nf, m)."""
        return np.sqrt(self.psd)

    @property
    def floor(self):
        """The floor as an ASD [unit/sqrt(Hz)], (nf, m)."""
        return np.sqrt(self.floor_psd)

    @property
    def resolved(self):
        """(nf, m) bool: ASD >= resolve_factor x floor."""
        with np.errstate(invalid="ignore"):
            return self.psd >= self.resolve_factor ** 2 * self.floor_psd

    @property
    def segment_s(self):
        """Segment length [s]."""
        return self.nperseg / self.fs

    def band(self, lo, hi):
        """Band-averaged PSD of each channel, its floor and whether it is resolved.

        Parameters
        ----------
        lo, hi : float
            Band [Hz]; the bins with ``lo <= f < hi`` are averaged.

        Returns
        -------
        dict
            ``psd`` (m,), ``floor_psd`` (m,), ``asd`` (m,), ``floor`` (m,), ``resolved``
            (m,) bool, ``n_bins``.
        """
        p, n = band_mean(self.f, self.psd, lo, hi)
        fl, _ = band_mean(self.f, self.floor_psd, lo, hi)
        p, fl = np.atleast_1d(p), np.atleast_1d(fl)
        with np.errstate(invalid="ignore"):
            res = (p >= self.resolve_factor ** 2 * fl) & np.isfinite(p) & (n > 0)
        return {"psd": p, "floor_psd": fl, "asd": np.sqrt(p), "floor": np.sqrt(fl),
                "resolved": res, "n_bins": n}

    def at(self, f0, rel_halfwidth=0.01):
        """:meth:`band` over ``f0 (1 +- rel_halfwidth)`` (at least the nearest bin).

        Returns
        -------
        dict
            As :meth:`band`, plus ``band_hz`` (lo, hi).
        """
        lo, hi = f0 * (1.0 - rel_halfwidth), f0 * (1.0 + rel_halfwidth)
        df = self.fs / self.nperseg
        if hi - lo < df:            # narrower than a bin: the nearest bin
            i = int(np.argmin(np.abs(self.f - f0)))
            lo, hi = self.f[i] - df / 2, self.f[i] + df / 2
        out = self.band(lo, hi)
        out["band_hz"] = (float(lo), float(hi))
        return out


class HdrWelch:
    """Streaming pre-whitened Welch estimate of several channels (bounded memory).

    Feed contiguous samples with :meth:`feed`; :meth:`gap` ends a stretch (a gap, a
    transient or a state change): no segment straddles it and its partial segment is
    dropped. Each complete segment of ``nperseg + max(orders)`` raw samples is
    differenced ``d`` times for every ``d`` in ``orders`` (the first ``nperseg + d``
    samples), mean-removed, Hann-tapered and transformed; the periodograms are summed.
    The raw samples of the current stretch are kept only until their last segment is
    done, and the periodogram sums are allocated with the first segment.

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    nperseg : int
        Segment length [samples], even.
    n_channels : int
    orders : sequence of int
        Differencing orders (>= 0).
    overlap : float
        Fraction of a segment shared with the next, in [0, 1).
    """

    def __init__(self, fs, nperseg, n_channels, orders=DEFAULT_ORDERS, overlap=0.5):
        if not fs > 0:
            raise ValueError(f"fs must be > 0, got {fs}")
        nperseg = int(nperseg)
        if nperseg < 16 or nperseg % 2:
            raise ValueError(f"nperseg must be even and >= 16, got {nperseg}")
        if not 0 <= overlap < 1:
            raise ValueError(f"overlap must be in [0, 1), got {overlap}")
        orders = tuple(sorted(set(int(d) for d in orders)))
        if not orders or orders[0] < 0:
            raise ValueError(f"orders must be integers >= 0, got {orders}")
        self.fs, self.nperseg, self.m = float(fs), nperseg, int(n_channels)
        self.orders = orders
        self.dmax = orders[-1]
        self.step = max(1, nperseg - int(round(overlap * nperseg)))
        self.overlap = float(overlap)
        self._w = _periodic_hann(nperseg)
        self._scale = 1.0 / (self.fs * np.sum(self._w ** 2))
        self._sums = None           # allocated with the first segment (memory)
        self._qsq = np.zeros(self.m)
        self.n_segments = 0
        self.n_skipped = 0
        self._parts, self._n = [], 0

    def gap(self):
        """End the current stretch (its partial segment is dropped)."""
        self._parts, self._n = [], 0

    def feed(self, x):
        """Add contiguous samples.

        Parameters
        ----------
        x : array_like, shape (k, n_channels)
        """
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != self.m:
            raise ValueError(f"expected shape (k, {self.m}), got {x.shape}")
        if x.shape[0] == 0:
            return
        self._parts.append(x)
        self._n += x.shape[0]
        need = self.nperseg + self.dmax
        if self._n < need:
            return
        buf = self._parts[0] if len(self._parts) == 1 else np.concatenate(self._parts)
        start = 0
        while buf.shape[0] - start >= need:
            self._segment(buf[start:start + need])
            start += self.step
        rest = buf[start:]
        self._parts, self._n = ([rest] if rest.shape[0] else []), rest.shape[0]

    def _segment(self, raw):
        if not np.isfinite(raw).all():
            self.n_skipped += 1
            return
        n = self.nperseg
        if self._sums is None:
            self._sums = {d: np.zeros((n // 2 + 1, self.m)) for d in self.orders}
        for d in self.orders:
            y = np.diff(raw[:n + d], n=d, axis=0) if d else raw[:n]
            y = y - y.mean(axis=0)
            spec = np.fft.rfft(y * self._w[:, None], axis=0)
            self._sums[d] += spec.real ** 2 + spec.imag ** 2
        self._qsq += np.mean(np.spacing(np.abs(raw[:n])) ** 2, axis=0)
        self.n_segments += 1

    def merge(self, other):
        """Add the segments accumulated by another HdrWelch of the same settings."""
        if (other.fs, other.nperseg, other.m, other.orders) != (self.fs, self.nperseg, self.m,
                                                                self.orders):
            raise ValueError("cannot merge spectra of different settings")
        if other._sums is not None:
            if self._sums is None:
                self._sums = {d: np.zeros_like(v) for d, v in other._sums.items()}
            for d in self.orders:
                self._sums[d] += other._sums[d]
        self._qsq += other._qsq
        self.n_segments += other.n_segments
        self.n_skipped += other.n_skipped

    def result(self, resolve_factor=2.0, main_lobe_bins=4):
        """The estimate, its floor and the order chosen per bin.

        Parameters
        ----------
        resolve_factor : float
            ASD factor above the floor for a bin to count as resolved.
        main_lobe_bins : int
            Offsets ``|m| <= main_lobe_bins`` are the taper's main lobe (resolution, not
            leakage); the floor counts the leakage from beyond.

        Returns
        -------
        HdrSpectrum or None
            None when no complete segment was seen.
        """
        if self.n_segments == 0:
            return None
        n = self.nperseg
        f = np.fft.rfftfreq(n, 1.0 / self.fs)
        k = np.array(hann_leakage_kernel(n))
        mlb = int(main_lobe_bins)
        k[:mlb + 1] = 0.0
        k[n - mlb:] = 0.0
        kf = np.fft.rfft(k)
        kn = np.sqrt(np.sum(k ** 2))
        qfloor = self._qsq / self.n_segments / (6.0 * self.fs)
        best_rel = np.full((f.size, self.m), np.inf)
        best_floor = np.full((f.size, self.m), np.inf)
        psd = np.full((f.size, self.m), np.nan)
        floor = np.full((f.size, self.m), np.nan)
        order = np.full((f.size, self.m), -1, dtype=int)
        for d in self.orders:
            p1 = self._sums[d] * (self._scale / self.n_segments)
            p1[1:-1] *= 2.0                       # one-sided (n even: DC and Nyquist once)
            # leakage: circular convolution of the two-sided whitened PSD with the
            # sidelobes of the Hann window (the main lobe excluded)
            s2 = p1.copy()
            s2[1:-1] *= 0.5
            full = np.concatenate([s2, s2[-2:0:-1]], axis=0)
            leak2 = np.fft.irfft(np.fft.rfft(full, axis=0) * kf[:, None], n=n, axis=0)
            # The FFT convolution is exact to ~eps ||full|| ||k|| in every bin; where the
            # true leakage is smaller than that, the computed value is round-off (it
            # changes sign from bin to bin), so the floor is at least that bound
            # (measured errors: 0.3-0.6 of eps ||full|| ||k||; the bound is 64 times it).
            bound = (4.0 * np.log2(n) * np.finfo(float).eps * kn
                     * np.sqrt(np.sum(full ** 2, axis=0)))
            leak = np.maximum(np.abs(leak2[:f.size]), bound[None, :])
            leak[1:-1] *= 2.0
            g = difference_gain(f, self.fs, d)[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                est = p1 / g
                fl = leak / g + qfloor[None, :]
                rel = fl / est
            rel = np.where(np.isfinite(rel) & (est > 0), rel, np.inf)
            # lowest floor relative to the estimate; where no order has a positive
            # estimate (data constant to the last bit), the lowest floor
            better = (rel < best_rel) | (np.isinf(best_rel) & np.isinf(rel) & (fl < best_floor))
            best_rel = np.where(better, rel, best_rel)
            best_floor = np.where(better, fl, best_floor)
            psd = np.where(better, est, psd)
            floor = np.where(better, fl, floor)
            order = np.where(better, d, order)
        return HdrSpectrum(f, psd, floor, order, self.n_segments, n, self.fs, resolve_factor,
                           np.sqrt(self._qsq / self.n_segments), self.orders)


def _pow2_at_most(n):
    return 2 ** int(math.floor(math.log2(n))) if n >= 1 else 0


def hdr_spectrum(x, fs, valid=None, segment_s=(256.0, 64.0, 16.0, 8.0), orders=DEFAULT_ORDERS,
                 overlap=0.5, min_segments=3, resolve_factor=2.0, main_lobe_bins=4):
    """High-dynamic-range PSD of a record, transients excluded.

    Parameters
    ----------
    x : array_like, shape (k,) or (k, m)
        Samples [unit], uniformly spaced at ``fs``.
    fs : float
        Sample rate [Hz].
    valid : array_like of bool, shape (k,), optional
        Samples that may enter a segment (False: a kick, trip, switch or ramp, a gap).
        Default all.
    segment_s : float or sequence of float
        Candidate segment lengths [s], each rounded down to a power of two samples. The
        longest with at least ``min_segments`` segments in the valid stretches is used
        (else the longest with any); long segments give the resolution and the low
        leakage (``(f T)^-6``) the dynamic range needs.
    orders : sequence of int
        Differencing orders tried; the one with the lowest floor relative to its
        estimate is used in each bin.
    overlap : float
        Segment overlap fraction.
    min_segments : int
    resolve_factor : float
        See :class:`HdrSpectrum`.
    main_lobe_bins : int
        See :meth:`HdrWelch.result`.

    Returns
    -------
    HdrSpectrum or None
        None when no valid stretch holds one segment of the shortest candidate.
    """
    x = np.asarray(x, dtype=np.float64)
    one = x.ndim == 1
    if one:
        x = x[:, None]
    if x.ndim != 2:
        raise ValueError(f"x must be (k,) or (k, m), got shape {x.shape}")
    valid = np.ones(x.shape[0], bool) if valid is None else np.asarray(valid, bool)
    if valid.shape != (x.shape[0],):
        raise ValueError(f"valid must have shape ({x.shape[0]},), got {valid.shape}")
    valid = valid & np.isfinite(x).all(axis=1)
    runs = stretches(valid)
    dmax = max(orders)
    cands = sorted({_pow2_at_most(s * fs) for s in np.atleast_1d(segment_s)}, reverse=True)
    cands = [n for n in cands if n >= 16]
    if not cands:
        raise ValueError(f"segment_s {segment_s} gives no segment of >= 16 samples at {fs} Hz")
    step = lambda n: max(1, n - int(round(overlap * n)))   # noqa: E731
    counts = {n: sum(max(0, (b - a - n - dmax) // step(n) + 1) for a, b in runs) for n in cands}
    good = [n for n in cands if counts[n] >= min_segments] or [n for n in cands if counts[n] > 0]
    if not good:
        return None
    n = good[0]
    acc = HdrWelch(fs, n, x.shape[1], orders=orders, overlap=overlap)
    for a, b in runs:
        acc.feed(x[a:b])
        acc.gap()
    return acc.result(resolve_factor=resolve_factor, main_lobe_bins=main_lobe_bins)
