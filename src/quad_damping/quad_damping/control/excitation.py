"""Excitation injection for system identification (LIGO's EXC point), pure (no rclpy).

An :class:`ExcitationGenerator` produces, sample by sample, a force/torque in the
Euler basis of the top mass (``L, T, V, R, P, Y``; N for L, T, V and N m for R, P, Y)
that the damping node adds to its law's output before the drive guard. Three kinds:

``multisine``
    Periodic random-phase multisine. One period holds ``N = round(period_s * fs)``
    samples and its lines are the DFT bins ``k`` of that period with
    ``f_lo <= k fs / N <= f_hi`` (``0 < k < N / 2``), so the signal is periodic in
    whole samples and the frequency resolution is ``fs / N`` (~ ``1 / period_s``).
    Phases are uniform random from ``seed`` (one seeded stream per DOF). With several
    DOFs and ``orthogonal`` the lines are zippered: DOF ``i`` (in ``DOFS`` order) gets
    lines ``i, i + n, i + 2 n, ...`` of the band, so every DOF is excited at once and each
    line belongs to one DOF only (separable per line); otherwise every DOF gets every
    line with its own phases. Shaping: ``flat`` (equal line amplitudes) or ``pink``
    (line amplitude ~ 1 / sqrt(f), i.e. equal power per octave-fraction ~ 1 / f).
``sweep``
    Logarithmic sine sweep from ``f_lo`` to ``f_hi`` over one period, repeated. The
    sweep rate is scaled by ``c = round(n) / n`` (``n`` its number of cycles in a
    period, ``|c - 1| <= 0.5 / n``) so that a period holds whole cycles and the repetition
    is continuous. ``orthogonal`` does not apply: every excited DOF gets the same sweep.
``noise``
    Band-limited Gaussian noise: white noise from ``seed`` (one stream per DOF) through
    a Butterworth band-pass (SOS, order :data:`NOISE_ORDER` per edge), not periodic.

Timeline (sample indices relative to the first excited sample, half-open ranges):
``settle`` ``[0, S N)``, ``measured`` ``[S N, (S + P) N)``, ``ramp_out``
``[(S + P) N, (S + P) N + R)`` with ``S = settle_periods``, ``P = periods``,
``R = round(ramp_s * fs)``. The amplitude is ramped on with a raised cosine over the
first ``R`` samples (inside the first settle period when ``S >= 1``) and off over the
``ramp_out`` segment, whose last sample is exactly zero; the measured periods are at
full amplitude (with ``S = 0`` the on-ramp overlaps the first measured period). The rms
of each excited DOF over the measured periods is ``amplitude * scale``.

Drive budget: given the Euler -> coil ``actuation`` matrix and ``coil_budget_n``, the
largest coil force of the excitation (over one period for the periodic kinds, the
envelope never exceeds 1; over the whole generated record for noise) is computed and
the signal scaled down, if needed, so that it is ``<= coil_budget_n`` exactly
(``scale``, ``capped`` in :meth:`ExcitationGenerator.metadata`).
"""

import math
from dataclasses import asdict, dataclass, fields

import numpy as np
from scipy import signal

from quad_msgs_tools.conventions import DOFS

__all__ = ["ExcitationSpec", "ExcitationGenerator", "KINDS", "SHAPINGS", "UNITS",
           "NOISE_ORDER", "MAX_SAMPLES", "SCHEMA"]

#: Excitation kinds.
KINDS = ("multisine", "sweep", "noise")
#: Line-amplitude shapings of the multisine.
SHAPINGS = ("flat", "pink")
#: Unit of each Euler DOF's force or torque.
UNITS = {"L": "N", "T": "N", "V": "N", "R": "N m", "P": "N m", "Y": "N m"}
#: Butterworth order of each edge of the noise band-pass (design choice: -24 dB per
#: octave outside the band, well conditioned as SOS down to f_lo / fs ~ 1e-4).
NOISE_ORDER = 4
#: Longest record [samples]: 4.2 M samples (4.5 h at 256 Hz); a noise record is stored
#: whole, at most 6 x 8 bytes per sample (~200 MB), which bounds the memory.
MAX_SAMPLES = 1 << 22
#: Name and version of the metadata layout.
SCHEMA = "quad-excitation/1"


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _integer(v):
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


@dataclass(frozen=True)
class ExcitationSpec:
    """What to inject; checked by :meth:`check` (the generator refuses a bad spec).

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    dofs : tuple of str
        Excited Euler DOFs, non-empty, no repeats; stored in ``DOFS`` order (a string
        ``"L,T"`` is accepted).
    band_hz : tuple of float
        ``(f_lo, f_hi)`` [Hz], ``0 < f_lo < f_hi < fs / 2``.
    amplitude : float
        Rms of each excited DOF over the measured periods, before the budget scale
        [N for L, T, V; N m for R, P, Y], > 0.
    period_s : float
        Period [s]: the multisine's period (resolution ``1 / period_s``), the sweep's
        duration, the noise record's segment length.
    periods : int
        Measured periods, >= 1.
    settle_periods : int
        Periods before the measured ones (transients die out), >= 0.
    ramp_s : float
        Raised-cosine ramp on and off [s], >= 0; at most one period when
        ``settle_periods >= 1`` (the on-ramp stays inside the first settle period).
    seed : int
        Seed of the phases (multisine) or the noise, >= 0.
    orthogonal : bool
        Multisine with several DOFs: disjoint, interleaved line sets per DOF.
    shaping : str
        One of :data:`SHAPINGS` (multisine).
    """

    kind: str = "multisine"
    dofs: tuple = ("L",)
    band_hz: tuple = (0.1, 5.0)
    amplitude: float = 1e-3
    period_s: float = 20.0
    periods: int = 4
    settle_periods: int = 1
    ramp_s: float = 2.0
    seed: int = 0
    orthogonal: bool = True
    shaping: str = "flat"

    def __post_init__(self):
        # normalise the containers only; values are judged by check()
        dofs = self.dofs
        if isinstance(dofs, str):
            dofs = [d.strip() for d in dofs.split(",") if d.strip()]
        try:
            dofs = tuple(dofs)
        except TypeError:
            dofs = (dofs,)
        if all(d in DOFS for d in dofs) and len(set(dofs)) == len(dofs):
            dofs = tuple(d for d in DOFS if d in dofs)
        object.__setattr__(self, "dofs", dofs)
        try:
            band = tuple(self.band_hz)
        except TypeError:
            band = (self.band_hz,)
        object.__setattr__(self, "band_hz", band)

    @classmethod
    def from_params(cls, d):
        """A spec from a dict of its field names (unknown keys refused).

        Raises
        ------
        ValueError
            An unknown key, with the valid ones.
        """
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown excitation setting(s) {unknown}; expected "
                             f"{sorted(names)}")
        return cls(**d)

    def to_dict(self):
        """JSON-ready dict of the fields."""
        out = asdict(self)
        out["dofs"], out["band_hz"] = list(self.dofs), list(self.band_hz)
        return out

    def period_samples(self, fs):
        """Samples per period at ``fs`` [Hz]: ``round(period_s * fs)``."""
        return int(round(self.period_s * fs))

    def check(self, fs=None):
        """Why this spec cannot run (at ``fs`` [Hz] when given), or None."""
        if self.kind not in KINDS:
            return f"excitation kind must be one of {KINDS}, got {self.kind!r}"
        if not self.dofs:
            return "excitation dofs must name at least one DOF"
        bad = [d for d in self.dofs if d not in DOFS]
        if bad:
            return f"excitation dofs {bad} unknown; expected a subset of {', '.join(DOFS)}"
        if len(set(self.dofs)) != len(self.dofs):
            return f"excitation dofs {list(self.dofs)} repeat a DOF"
        if len(self.band_hz) != 2 or not all(_number(f) for f in self.band_hz):
            return f"excitation band_hz must be two finite numbers [lo, hi] Hz, got " \
                   f"{list(self.band_hz)!r}"
        lo, hi = self.band_hz
        if not 0 < lo < hi:
            return f"excitation band_hz must have 0 < lo < hi, got [{lo:g}, {hi:g}] Hz"
        if fs is not None and not hi < fs / 2:
            return f"excitation band_hz upper edge {hi:g} Hz must be below fs/2 = {fs / 2:g} Hz"
        if not _number(self.amplitude) or self.amplitude <= 0:
            return f"excitation amplitude must be a finite number > 0, got {self.amplitude!r}"
        if not _number(self.period_s) or self.period_s <= 0:
            return f"excitation period_s must be a finite number > 0 s, got {self.period_s!r}"
        if not _integer(self.periods) or self.periods < 1:
            return f"excitation periods must be an integer >= 1, got {self.periods!r}"
        if not _integer(self.settle_periods) or self.settle_periods < 0:
            return (f"excitation settle_periods must be an integer >= 0, got "
                    f"{self.settle_periods!r}")
        if not _number(self.ramp_s) or self.ramp_s < 0:
            return f"excitation ramp_s must be a finite number >= 0 s, got {self.ramp_s!r}"
        if not _integer(self.seed) or self.seed < 0:
            return f"excitation seed must be an integer >= 0, got {self.seed!r}"
        if not isinstance(self.orthogonal, (bool, np.bool_)):
            return f"excitation orthogonal must be a bool, got {self.orthogonal!r}"
        if self.shaping not in SHAPINGS:
            return f"excitation shaping must be one of {SHAPINGS}, got {self.shaping!r}"
        if fs is None:
            return None
        n = self.period_samples(fs)
        r = int(round(self.ramp_s * fs))
        if self.settle_periods >= 1 and r > n:
            return (f"excitation ramp_s {self.ramp_s:g} s is longer than one period "
                    f"({n / fs:g} s): the on-ramp must fit in the first settle period")
        if r > self.periods * n:
            return (f"excitation ramp_s {self.ramp_s:g} s is longer than the measured "
                    f"record ({self.periods * n / fs:g} s)")
        total = (self.settle_periods + self.periods) * n + r
        if total > MAX_SAMPLES:
            return (f"excitation record of {total} samples exceeds {MAX_SAMPLES} "
                    f"({MAX_SAMPLES / fs:g} s at {fs:g} Hz)")
        if self.kind == "multisine":
            bins = _band_bins(n, fs, lo, hi)
            need = len(self.dofs) if self.orthogonal else 1
            if bins.size < need:
                return (f"excitation band [{lo:g}, {hi:g}] Hz holds {bins.size} line(s) at "
                        f"the resolution fs/N = {fs / n:g} Hz (period_s {self.period_s:g} s); "
                        f"{need} needed" + (" (one per DOF, orthogonal)" if need > 1 else "")
                        + ": widen the band or lengthen the period")
        elif self.kind == "sweep":
            if _sweep_cycles(n / fs, lo, hi) < 1:
                return (f"excitation sweep over [{lo:g}, {hi:g}] Hz in {n / fs:g} s holds less "
                        "than one cycle: lengthen the period")
        return None

    def validate(self, fs=None):
        """Raise ValueError with the reason of :meth:`check`."""
        reason = self.check(fs)
        if reason:
            raise ValueError(reason)
        return self


def _band_bins(n, fs, lo, hi):
    """DFT bins k of an n-sample period with lo <= k fs / n <= hi, 0 < k < n / 2."""
    k = np.arange(1, (n + 1) // 2)          # excludes DC and (even n) Nyquist
    f = k * fs / n
    return k[(f >= lo) & (f <= hi)]


def _sweep_cycles(T, lo, hi):
    """Cycles of a log sweep lo -> hi over T seconds."""
    return lo * T * (hi / lo - 1.0) / math.log(hi / lo)


class ExcitationGenerator:
    """Sample-by-sample excitation of an :class:`ExcitationSpec` at rate ``fs``.

    Parameters
    ----------
    spec : ExcitationSpec or dict
    fs : float
        Sample rate [Hz], > 0.
    actuation : array_like, shape (6, 6), optional
        Euler force/torque -> coil force matrix (for the budget and ``peak_coil_n``).
    coil_budget_n : float, optional
        Largest coil force the excitation may command [N], > 0 (needs ``actuation``).

    Raises
    ------
    ValueError
        A spec that cannot run, a bad matrix or budget, with the reason.

    Examples
    --------
    >>> gen = ExcitationGenerator(ExcitationSpec(dofs=("L",)), fs=256.0)
    >>> e = gen.step()           # (6,) Euler force of the next sample [N, N m]
    >>> E = gen.block(100)       # (100, 6), the same numbers as 100 steps
    """

    def __init__(self, spec, fs, actuation=None, coil_budget_n=None):
        if isinstance(spec, dict):
            spec = ExcitationSpec.from_params(spec)
        if not _number(fs) or fs <= 0:
            raise ValueError(f"fs must be a finite number > 0 Hz, got {fs!r}")
        self.fs = float(fs)
        spec.validate(self.fs)
        self.spec = spec
        self.actuation = None
        if actuation is not None:
            a = np.asarray(actuation, dtype=float)
            if a.shape != (6, 6) or not np.all(np.isfinite(a)):
                raise ValueError(f"actuation must be a finite (6, 6) matrix, got shape {a.shape}")
            self.actuation = a
        if coil_budget_n is not None:
            if self.actuation is None:
                raise ValueError("coil_budget_n needs the actuation matrix")
            if not _number(coil_budget_n) or coil_budget_n <= 0:
                raise ValueError(f"coil_budget_n must be a finite number > 0 N, got "
                                 f"{coil_budget_n!r}")
        self.coil_budget_n = None if coil_budget_n is None else float(coil_budget_n)
        self.period_samples = spec.period_samples(self.fs)
        self.ramp_samples = int(round(spec.ramp_s * self.fs))
        n, r = self.period_samples, self.ramp_samples
        self.measured_start = spec.settle_periods * n
        self.measured_end = (spec.settle_periods + spec.periods) * n
        self.n_total = self.measured_end + r
        self._idx = [DOFS.index(d) for d in spec.dofs]
        # raised-cosine ramps: on starts at exactly 0, off ends at exactly 0
        j = np.arange(r)
        self._ramp_on = 0.5 * (1.0 - np.cos(np.pi * j / r)) if r else np.ones(0)
        self._ramp_off = 0.5 * (1.0 + np.cos(np.pi * (j + 1) / r)) if r else np.ones(0)
        self._bins = {}
        if spec.kind == "noise":
            self._base = self._noise()            # (n_total, 6), envelope applied
            self.periodic = False
        else:
            self._base = self._multisine() if spec.kind == "multisine" else self._sweep()
            self.periodic = True                  # (n, 6), one period, unit envelope
        self.scale, self.peak_coil_n = 1.0, None
        if self.actuation is not None:
            peak = self._peak_coil(self._base)
            if self.coil_budget_n is not None and peak > self.coil_budget_n:
                self.scale = self.coil_budget_n / peak
                # computed, not estimated: step the scale down until the rounded product
                # holds (one or two ulps at most)
                while self._peak_coil(self._base * self.scale) > self.coil_budget_n:
                    self.scale = float(np.nextafter(self.scale, 0.0))
            self._base = self._base * self.scale
            self.peak_coil_n = self._peak_coil(self._base)
        self.capped = self.scale < 1.0
        self.reset()

    # ------------------------------------------------------------ synthesis
    def _rng(self, i):
        # one stream per DOF (its index in DOFS): adding a DOF leaves the others' alone
        return np.random.default_rng(np.random.SeedSequence(self.spec.seed, spawn_key=(i,)))

    def _multisine(self):
        s, n = self.spec, self.period_samples
        bins = _band_bins(n, self.fs, *s.band_hz)
        out = np.zeros((n, 6))
        for j, i in enumerate(self._idx):
            k = bins[j::len(self._idx)] if s.orthogonal else bins
            self._bins[DOFS[i]] = k
            a = np.ones(k.size) if s.shaping == "flat" else 1.0 / np.sqrt(k * self.fs / n)
            phase = self._rng(i).uniform(0.0, 2.0 * np.pi, bins.size)[:k.size]
            spec = np.zeros(n // 2 + 1, dtype=complex)
            spec[k] = a * np.exp(1j * phase)
            x = np.fft.irfft(spec, n=n)           # exactly on the bins k, nothing else
            out[:, i] = x * (s.amplitude / np.sqrt(np.mean(x * x)))
        return out

    def _sweep(self):
        s, n = self.spec, self.period_samples
        lo, hi = s.band_hz
        T = n / self.fs
        cycles = _sweep_cycles(T, lo, hi)
        c = round(cycles) / cycles                # whole cycles per period: continuous
        self.sweep_hz = (c * lo, c * hi)
        t = np.arange(n) / self.fs
        rate = math.log(hi / lo) / T
        x = np.sin(2.0 * np.pi * c * lo * np.expm1(rate * t) / rate)
        x *= s.amplitude / np.sqrt(np.mean(x * x))
        out = np.zeros((n, 6))
        out[:, self._idx] = x[:, None]
        return out

    def _noise(self):
        s = self.spec
        sos = signal.butter(NOISE_ORDER, s.band_hz, btype="bandpass", fs=self.fs,
                            output="sos")
        env = self._envelope(np.arange(self.n_total))
        meas = slice(self.measured_start, self.measured_end)
        out = np.zeros((self.n_total, 6))
        for i in self._idx:
            x = signal.sosfilt(sos, self._rng(i).standard_normal(self.n_total))
            x *= s.amplitude / np.sqrt(np.mean(x[meas] ** 2))   # exact rms when measured
            out[:, i] = x * env
        return out

    def _envelope(self, k):
        """Ramp envelope at the sample indices ``k`` (int array), in [0, 1]."""
        r = self.ramp_samples
        w = np.ones(k.shape)
        if r:
            on = k < r
            w[on] = self._ramp_on[k[on]]
            off = k >= self.measured_end
            w[off] *= self._ramp_off[np.minimum(k[off] - self.measured_end, r - 1)]
        w[(k < 0) | (k >= self.n_total)] = 0.0
        return w

    def _peak_coil(self, base):
        return float(np.max(np.abs(base @ self.actuation.T)))

    # ------------------------------------------------------------- stepping
    def reset(self):
        """Back to the first sample; cancels a stop."""
        self.k = 0
        self._stop_at = None
        self._end = self.n_total

    @property
    def done(self):
        """True once every sample of the record (or of the stop's ramp) was produced."""
        return self.k >= self._end

    @property
    def stopping(self):
        """True while ramping out after :meth:`stop`."""
        return self._stop_at is not None and not self.done

    @property
    def progress(self):
        """Fraction of the record produced, in [0, 1]."""
        return min(self.k / self.n_total, 1.0)

    def stop(self):
        """Ramp out from the next sample over ``ramp_s`` (at once when 0), then done.

        Returns
        -------
        bool
            False if already done or stopping (nothing changed).
        """
        if self.done or self._stop_at is not None:
            return False
        self._stop_at = self.k
        self._end = min(self.n_total, self.k + self.ramp_samples)
        return True

    def abort(self):
        """Done at once: every further sample is zero."""
        self._end = self.k

    def _values(self, k):
        """(len(k), 6) excitation at sample indices ``k`` (all < the end)."""
        if self.periodic:
            e = self._base[k % self.period_samples] * self._envelope(k)[:, None]
        else:
            e = self._base[k]
        if self._stop_at is not None and self.ramp_samples:
            j = np.clip(k - self._stop_at, 0, self.ramp_samples - 1)
            e = e * self._ramp_off[j][:, None]
        return e

    def step(self):
        """Euler force/torque of the next sample, (6,) [N, N m]; zeros once done."""
        if self.k >= self._end:
            return np.zeros(6)
        e = self._values(np.array([self.k]))[0]
        self.k += 1
        return e

    def block(self, n):
        """The next ``n`` samples, (n, 6) [N, N m]: the same numbers as ``n`` steps."""
        k = self.k + np.arange(int(n))
        out = np.zeros((k.size, 6))
        live = k < self._end
        out[live] = self._values(k[live])
        self.k += int(n)
        return out

    def record(self):
        """The whole record as generated (no stop), (n_total, 6); the state is unchanged."""
        k = np.arange(self.n_total)
        if self.periodic:
            return self._base[k % self.period_samples] * self._envelope(k)[:, None]
        return self._base.copy()

    # ------------------------------------------------------------- metadata
    @property
    def lines_hz(self):
        """Multisine lines per excited DOF, ``{dof: (m,) [Hz]}`` (empty otherwise)."""
        n = self.period_samples
        return {d: k * self.fs / n for d, k in self._bins.items()}

    @property
    def lines_bins(self):
        """Multisine lines per DOF as DFT bin indices of one period, ``{dof: (m,) int}``."""
        return {d: k.copy() for d, k in self._bins.items()}

    def segments(self):
        """Sample ranges ``[start, end)`` relative to the first excited sample:
        ``{'settle', 'measured', 'ramp_out'}``."""
        return {"settle": [0, self.measured_start],
                "measured": [self.measured_start, self.measured_end],
                "ramp_out": [self.measured_end, self.n_total]}

    def metadata(self):
        """JSON-ready description for an FRF estimator (see the module docstring).

        Returns
        -------
        dict
            ``schema``, ``kind``, ``dofs``, ``units`` ({dof: unit}), ``band_hz``,
            ``fs`` [Hz], ``period_samples``, ``period_s`` (= period_samples / fs),
            ``periods``, ``settle_periods``, ``ramp_samples``, ``n_total``,
            ``segments`` ({name: [start, end)} samples), ``lines_hz`` and ``lines_bins``
            ({dof: list}; multisine, else empty), ``sweep_hz`` (sweep: the actual
            [start, end] Hz, else None), ``shaping``, ``orthogonal``, ``seed``,
            ``amplitude`` (requested rms), ``rms`` ({dof: applied rms over the measured
            periods}), ``scale``, ``capped``, ``coil_budget_n``, ``peak_coil_n`` (None
            without actuation), ``spec`` (the spec's fields).
        """
        s = self.spec
        rms = float(s.amplitude * self.scale)
        return {
            "schema": SCHEMA, "kind": s.kind, "dofs": list(s.dofs),
            "units": {d: UNITS[d] for d in s.dofs}, "band_hz": [float(f) for f in s.band_hz],
            "fs": self.fs, "period_samples": self.period_samples,
            "period_s": self.period_samples / self.fs, "periods": int(s.periods),
            "settle_periods": int(s.settle_periods), "ramp_samples": self.ramp_samples,
            "n_total": self.n_total, "segments": self.segments(),
            "lines_hz": {d: [float(f) for f in v] for d, v in self.lines_hz.items()},
            "lines_bins": {d: [int(k) for k in v] for d, v in self._bins.items()},
            "sweep_hz": ([float(f) for f in self.sweep_hz] if s.kind == "sweep" else None),
            "shaping": s.shaping, "orthogonal": bool(s.orthogonal), "seed": int(s.seed),
            "amplitude": float(s.amplitude), "rms": {d: rms for d in s.dofs},
            "scale": float(self.scale), "capped": bool(self.capped),
            "coil_budget_n": self.coil_budget_n, "peak_coil_n": self.peak_coil_n,
            "spec": s.to_dict(),
        }
