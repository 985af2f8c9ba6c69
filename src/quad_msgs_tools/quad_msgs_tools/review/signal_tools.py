"""Streaming estimators used by the review: Welch ASD, running moments, settling times,
log-binned histograms and a min/max envelope. Pure numpy/scipy, no ROS."""

import math

import numpy as np
import scipy.signal

__all__ = ["StreamingWelch", "RunningStats", "LogHistogram", "settling_times",
           "envelope_settling_time", "Envelope", "pow2_segment"]


def pow2_segment(fs, segment_s):
    """Power-of-two number of samples closest to ``segment_s * fs`` (at least 16)."""
    if not (fs > 0 and segment_s > 0):
        raise ValueError(f"fs ({fs}) and segment_s ({segment_s}) must be > 0")
    return max(16, 2 ** int(round(math.log2(fs * segment_s))))


class StreamingWelch:
    """Welch's averaged periodogram computed block by block with ``scipy.signal.welch``.

    Samples are buffered until a block of several segments is available; that block goes
    through ``scipy.signal.welch`` (mean over its segments), the sum of periodograms and
    the segment count are accumulated, and the overlap tail is kept. Feeding a signal in
    any block sizes gives the same result as ``scipy.signal.welch`` on the whole signal;
    :meth:`gap` breaks continuity (a state change or lost samples) so that no segment
    straddles it. Memory: ``O(batch_segments * nperseg * n_channels)``.

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    nperseg : int
        Segment length [samples].
    n_channels : int
    overlap : float
        Fraction of a segment shared with the next, in [0, 1).
    window, detrend : as for ``scipy.signal.welch``
    batch_segments : int
        Segments per call of ``scipy.signal.welch`` (trades call overhead for memory).
    """

    def __init__(self, fs, nperseg, n_channels, overlap=0.5, window="hann",
                 detrend="constant", batch_segments=32):
        if not fs > 0:
            raise ValueError(f"fs must be > 0, got {fs}")
        if int(nperseg) < 2:
            raise ValueError(f"nperseg must be >= 2, got {nperseg}")
        if not 0 <= overlap < 1:
            raise ValueError(f"overlap must be in [0, 1), got {overlap}")
        self.fs = float(fs)
        self.nperseg = int(nperseg)
        self.noverlap = int(round(overlap * self.nperseg))
        self.step = self.nperseg - self.noverlap
        self.m = int(n_channels)
        self.window = window
        self.detrend = detrend
        self.batch_segments = int(batch_segments)
        self.reset()

    def reset(self):
        """Forget everything."""
        self._parts = []          # pending sample blocks, joined only when consumed
        self._n_buf = 0
        self._sum = None
        self.n_segments = 0
        self.n_samples = 0

    def gap(self):
        """End a contiguous stretch: use its whole segments, drop the partial one."""
        self._consume()
        self._parts = []
        self._n_buf = 0

    def feed(self, x):
        """Add samples.

        Parameters
        ----------
        x : array_like, shape (k, n_channels)
        """
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != self.m:
            raise ValueError(f"expected shape (k, {self.m}), got {x.shape}")
        if x.shape[0] == 0:
            return
        self.n_samples += x.shape[0]
        self._parts.append(x)
        self._n_buf += x.shape[0]
        if self._n_buf >= self.nperseg + self.batch_segments * self.step:
            self._consume()

    def _consume(self):
        n = self._n_buf
        if n < self.nperseg:
            return
        buf = self._parts[0] if len(self._parts) == 1 else np.concatenate(self._parts)
        s = (n - self.nperseg) // self.step + 1          # whole segments available
        used = self.nperseg + (s - 1) * self.step
        block = buf[:used]
        ok = np.isfinite(block).all(axis=1)
        if ok.all():
            _f, p = scipy.signal.welch(block, fs=self.fs, window=self.window,
                                       nperseg=self.nperseg, noverlap=self.noverlap,
                                       detrend=self.detrend, axis=0)
            self._sum = p * s if self._sum is None else self._sum + p * s
            self.n_segments += s
        else:
            # a non-finite sample poisons every segment it is in: do them one by one
            for i in range(s):
                seg = block[i * self.step:i * self.step + self.nperseg]
                if not np.isfinite(seg).all():
                    continue
                _f, p = scipy.signal.welch(seg, fs=self.fs, window=self.window,
                                           nperseg=self.nperseg, noverlap=0,
                                           detrend=self.detrend, axis=0)
                self._sum = p if self._sum is None else self._sum + p
                self.n_segments += 1
        rest = buf[s * self.step:].copy()
        self._parts = [rest] if rest.shape[0] else []
        self._n_buf = rest.shape[0]

    def result(self):
        """Frequencies [Hz] and one-sided ASD [unit/sqrt(Hz)] (None if no full segment).

        Returns
        -------
        f : numpy.ndarray, shape (nperseg // 2 + 1,) or None
        asd : numpy.ndarray, shape (nf, n_channels) or None
        """
        self._consume()
        if self._sum is None:
            return None, None
        f = np.fft.rfftfreq(self.nperseg, 1.0 / self.fs)
        return f, np.sqrt(self._sum / self.n_segments)


class RunningStats:
    """Count, mean, rms, min and max per channel, accumulated over blocks (bounded memory)."""

    def __init__(self, n_channels):
        self.m = int(n_channels)
        self.n = 0
        self._sum = np.zeros(self.m)
        self._sumsq = np.zeros(self.m)
        self._min = np.full(self.m, np.inf)
        self._max = np.full(self.m, -np.inf)
        self.n_nonfinite = 0

    def add(self, x):
        """Add samples, shape (k, n_channels); non-finite rows are counted and skipped."""
        x = np.asarray(x, dtype=np.float64)
        if x.size == 0:
            return
        good = np.isfinite(x).all(axis=1)
        if not good.all():
            self.n_nonfinite += int((~good).sum())
            x = x[good]
            if x.size == 0:
                return
        self.n += x.shape[0]
        self._sum += x.sum(axis=0)
        self._sumsq += np.einsum("ij,ij->j", x, x)
        self._min = np.minimum(self._min, x.min(axis=0))
        self._max = np.maximum(self._max, x.max(axis=0))

    def merge(self, other):
        """Add the samples accumulated by another RunningStats of the same width."""
        if other.m != self.m:
            raise ValueError(f"cannot merge {other.m} channels into {self.m}")
        self.n += other.n
        self._sum += other._sum
        self._sumsq += other._sumsq
        self._min = np.minimum(self._min, other._min)
        self._max = np.maximum(self._max, other._max)
        self.n_nonfinite += other.n_nonfinite

    def summary(self, names):
        """Dict name -> {mean, rms, std, min, max} (units of the data), plus ``n``."""
        if self.n == 0:
            return {"n": 0}
        mean = self._sum / self.n
        ms = self._sumsq / self.n
        std = np.sqrt(np.maximum(ms - mean ** 2, 0.0))
        out = {"n": int(self.n)}
        for i, name in enumerate(names):
            out[name] = {"mean": float(mean[i]), "rms": float(math.sqrt(ms[i])),
                         "std": float(std[i]), "min": float(self._min[i]),
                         "max": float(self._max[i])}
        return out


class LogHistogram:
    """Histogram with log-spaced bins for positive values; exact count/mean/min/max."""

    def __init__(self, lo, hi, bins):
        if not (0 < lo < hi) or int(bins) < 2:
            raise ValueError(f"need 0 < lo < hi and bins >= 2, got {lo}, {hi}, {bins}")
        self.edges = np.geomspace(lo, hi, int(bins) + 1)
        self.counts = np.zeros(int(bins) + 2, dtype=np.int64)   # + under/overflow
        self.n = 0
        self.total = 0.0
        self.min = math.inf
        self.max = -math.inf
        self.n_nonpositive = 0

    def add(self, v):
        """Add values (array_like); values <= 0 are counted separately."""
        v = np.asarray(v, dtype=np.float64).ravel()
        v = v[np.isfinite(v)]
        pos = v > 0
        self.n_nonpositive += int((~pos).sum())
        v = v[pos]
        if v.size == 0:
            return
        self.n += v.size
        self.total += float(v.sum())
        self.min = min(self.min, float(v.min()))
        self.max = max(self.max, float(v.max()))
        idx = np.searchsorted(self.edges, v, side="right")
        self.counts += np.bincount(idx, minlength=self.counts.size)

    def quantile(self, q):
        """Approximate quantile over all values added, values <= 0 counted as 0
        (geometric bin centre; exact min/max at the ends)."""
        total = self.n + self.n_nonpositive
        if total == 0:
            return None
        if q * total <= self.n_nonpositive:
            return 0.0
        c = np.cumsum(self.counts)
        i = int(np.searchsorted(c, q * total - self.n_nonpositive, side="left"))
        if i == 0:
            return self.min
        if i >= len(self.edges):
            return self.max
        val = math.sqrt(self.edges[i - 1] * self.edges[i])
        return float(min(max(val, self.min), self.max))

    def summary(self):
        """Dict with n (all values), n_nonpositive, mean, min, p50, p95, p99, max over all
        values (those <= 0 as 0) [units of the data]."""
        total = self.n + self.n_nonpositive
        if total == 0:
            return {"n": 0, "n_nonpositive": 0}
        return {"n": int(total), "n_nonpositive": int(self.n_nonpositive),
                "mean": self.total / total, "min": 0.0 if self.n_nonpositive else self.min,
                "p50": self.quantile(0.5), "p95": self.quantile(0.95),
                "p99": self.quantile(0.99), "max": self.max if self.n else 0.0}


def settling_times(t, y, t0, fractions=(0.02, math.exp(-1)), baseline=0.0,
                   t_end=None, min_quiet_s=0.0):
    """Settling times of a response after ``t0``: when ``|y - baseline|`` last exceeds
    ``fraction * peak``.

    Parameters
    ----------
    t : array_like, shape (k,)
        Sample times [s], increasing.
    y : array_like, shape (k,)
        Response [m or rad].
    t0 : float
        Time of the disturbance [s].
    fractions : sequence of float
        Thresholds relative to the peak |deviation| after ``t0`` (0.02: 2 %; 1/e).
    baseline : float
        Value the response settles to (the pre-disturbance mean).
    t_end : float, optional
        End of the observation [s]; the last sample time if omitted.
    min_quiet_s : float
        The response must stay below the threshold for at least this long before
        ``t_end`` for the time to count as settled.

    Returns
    -------
    dict
        ``peak`` (max |y - baseline|), ``t_peak`` (after t0) and per fraction
        ``{fraction: {"t": seconds after t0, "settled": bool}}``; ``t`` is a lower bound
        when ``settled`` is False.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if t.shape != y.shape or t.ndim != 1:
        raise ValueError(f"t and y must be 1-D of equal length, got {t.shape}, {y.shape}")
    sel = t >= t0
    tt, yy = t[sel], np.abs(y[sel] - baseline)
    if t_end is None:
        t_end = float(tt[-1]) if tt.size else t0
    out = {"peak": 0.0, "t_peak": None, "fractions": {}}
    if tt.size == 0 or not np.isfinite(yy).any():
        for f in fractions:
            out["fractions"][f] = {"t": None, "settled": False}
        return out
    ip = int(np.nanargmax(yy))
    peak = float(yy[ip])
    out["peak"] = peak
    out["t_peak"] = float(tt[ip] - t0)
    for f in fractions:
        above = np.flatnonzero(yy > f * peak)
        if above.size == 0:          # no response at all (peak 0): settled at once
            out["fractions"][f] = {"t": 0.0, "settled": True}
            continue
        last = int(above[-1])
        if last + 1 < tt.size:
            # linear interpolation of the crossing between the last sample above and the next
            a, b = yy[last], yy[last + 1]
            thr = f * peak
            frac = (a - thr) / (a - b) if a != b else 0.0
            ts = tt[last] + frac * (tt[last + 1] - tt[last]) - t0
            settled = (t_end - (t0 + ts)) >= min_quiet_s
        else:
            ts = tt[-1] - t0
            settled = False
        out["fractions"][f] = {"t": float(ts), "settled": bool(settled)}
    return out


def envelope_settling_time(t, y, t0, fraction=0.02, baseline=0.0, t_end=None, min_quiet_s=0.0):
    """Settling time on the peak envelope of the response (zero-crossing independent).

    The envelope joins the successive local maxima of ``|y - baseline|`` after ``t0``
    (``scipy.signal.find_peaks``), geometrically (linear in log), and the time is where it
    falls below ``fraction`` times the peak for good. For an exponentially decaying
    oscillation this is the crossing of its exponential envelope, which is what the
    design studies' modal envelope measures (``quad_damping.design.analysis``), whereas
    :func:`settling_times` returns the last oscillation peak above the threshold (up to
    half a period earlier). (A Hilbert envelope is not used: the Hilbert transform of a
    causal transient has a 1/t tail from its mean that biases late times.)

    Returns
    -------
    dict
        ``{"t": seconds after t0 or None, "settled": bool}``.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    sel = t >= t0
    tt, yy = t[sel], np.abs(y[sel] - baseline)
    if tt.size < 4 or not np.isfinite(yy).all():
        return {"t": None, "settled": False}
    if t_end is None:
        t_end = float(tt[-1])
    peak = float(np.max(yy))
    if peak == 0:
        return {"t": 0.0, "settled": True}
    thr = fraction * peak
    pk, _ = scipy.signal.find_peaks(yy)
    pk = np.concatenate([[int(np.argmax(yy))], pk[pk > int(np.argmax(yy))]])
    above = np.flatnonzero(yy[pk] > thr)
    last = int(above[-1])
    if last + 1 >= pk.size:
        return {"t": float(tt[-1] - t0), "settled": False}
    i0, i1 = pk[last], pk[last + 1]
    la, lb, lt = math.log(yy[i0]), math.log(max(yy[i1], 1e-300)), math.log(thr)
    frac = (la - lt) / (la - lb) if la != lb else 0.0
    ts = float(tt[i0] + frac * (tt[i1] - tt[i0]) - t0)
    return {"t": ts, "settled": bool((t_end - (t0 + ts)) >= min_quiet_s)}


class Envelope:
    """Min/max per time bin of a multichannel stream, for whole-run plots (bounded memory:
    one pair of rows per bin)."""

    def __init__(self, n_channels, bin_s):
        if not bin_s > 0:
            raise ValueError(f"bin_s must be > 0, got {bin_s}")
        self.m = int(n_channels)
        self.bin_s = float(bin_s)
        self.t0 = None
        self._lo = np.full((0, self.m), np.inf)
        self._hi = np.full((0, self.m), -np.inf)

    def add(self, t, x):
        """Add samples at times ``t`` [s] (k,), values ``x`` (k, n_channels)."""
        t = np.asarray(t, dtype=np.float64)
        x = np.asarray(x, dtype=np.float64)
        if t.size == 0:
            return
        if self.t0 is None:
            self.t0 = float(t[0])
        b = np.floor((t - self.t0) / self.bin_s).astype(np.int64)
        keep = b >= 0
        if not keep.all():
            b, x = b[keep], x[keep]
            if b.size == 0:
                return
        need = int(b.max()) + 1
        if need > self._lo.shape[0]:
            grow = max(need, 2 * self._lo.shape[0], 64)
            lo = np.full((grow, self.m), np.inf)
            hi = np.full((grow, self.m), -np.inf)
            lo[:self._lo.shape[0]] = self._lo
            hi[:self._hi.shape[0]] = self._hi
            self._lo, self._hi = lo, hi
        if np.all(np.diff(b) >= 0):
            starts = np.concatenate([[0], np.flatnonzero(np.diff(b)) + 1])
            ub = b[starts]
            with np.errstate(invalid="ignore"):
                self._lo[ub] = np.minimum(self._lo[ub], np.minimum.reduceat(x, starts, axis=0))
                self._hi[ub] = np.maximum(self._hi[ub], np.maximum.reduceat(x, starts, axis=0))
        else:
            np.minimum.at(self._lo, b, x)
            np.maximum.at(self._hi, b, x)

    def arrays(self):
        """Bin-centre times [s] and lo/hi arrays (bins without data removed)."""
        if self.t0 is None:
            return np.zeros(0), np.zeros((0, self.m)), np.zeros((0, self.m))
        have = np.isfinite(self._lo).any(axis=1)
        idx = np.flatnonzero(have)
        t = self.t0 + (idx + 0.5) * self.bin_s
        return t, self._lo[idx], self._hi[idx]
