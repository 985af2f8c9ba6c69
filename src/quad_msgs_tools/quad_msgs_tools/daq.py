"""DAQ backends and the drive deadline of the hardware bridge (pure: no rclpy).

The bridge node (:mod:`quad_msgs_tools.bridge_node`) stands where the simulator stands in
the suite: it reads the six top-mass OSEMs from an ADC, publishes them on ``osem`` and
writes the coil forces that come back on ``drive`` to a DAC. What it needs from the
hardware is the small interface :class:`DaqBackend`; a lab wraps its DAQ in a subclass
(docs/bridge.md). :class:`FakeDaq` is the one backend shipped: a static or first-order
response of the readings to the applied forces, deterministic for a seed, that records
every DAC write with the time it was applied.

:class:`DriveDeadline` is the bridge's rule for which drives reach the DAC. A drive
answers one ``osem`` sample (its stamp is that sample's stamp, docs/nodes.md). It is
applied if it arrives, judged on the DAQ's own clock, within ``deadline_ns`` (one sample
period by default) of that stamp; a late, duplicate, malformed or unknown-stamp drive is
dropped and counted, and the DAC holds the last applied value. After ``silence_timeout_s``
without an applied drive the output ramps linearly to zero over ``silence_ramp_s``.

Units: readings [m], forces [N], stamps and clock readings [ns] (int), durations [s]
unless the name says ``_ns``. Channel order is the backend's ``channels`` (the bridge's
``channel_names``): the suspension's OSEM layout, :data:`conventions.OSEM_NAMES`
(F1 F2 F3 LF RT SD) on the quad.
"""

import abc
import math
import time
from collections import deque, namedtuple

import numpy as np

from quad_msgs_tools.conventions import OSEM_NAMES

__all__ = ["DaqError", "DaqBackend", "FakeDaq", "DriveDeadline", "Verdict", "VERDICTS",
           "DEFAULT_FAKE_OFFSET_M"]

#: Number of ADC and DAC channels: the six top-mass OSEMs / coils.
N_CHANNELS = len(OSEM_NAMES)

#: Default per-channel offsets of :class:`FakeDaq` [m]: distinct, so that a channel
#: swapped anywhere between the ADC and a subscriber shows up as a wrong number.
DEFAULT_FAKE_OFFSET_M = (1e-4, 2e-4, 3e-4, 4e-4, 5e-4, 6e-4)


class DaqError(RuntimeError):
    """A DAQ operation failed (not open, hardware error, a value it must not write)."""


class DaqBackend(abc.ABC):
    """What the bridge node needs from a DAQ: six ADC channels in, six DAC channels out.

    A lab subclasses this for its hardware (docs/bridge.md). The bridge calls, all with
    its own lock held (so an implementation need not be thread-safe):

    * :meth:`open` once before the first read, :meth:`close` once at the end (after
      writing zeros to the DAC);
    * :meth:`read_adc` once per tick of its sample clock, at ``1 / sample_period_s``;
    * :meth:`write_dac` for every drive that passes the deadline, and for the silence
      ramp;
    * :meth:`now_ns` to judge a drive's age against the stamp of the sample it answers,
      so it must be the clock that :meth:`read_adc` stamps with.

    Readings and forces are in :attr:`channels` order (the bridge's ``channel_names``,
    whose default this is): the suspension's OSEM layout, F1, F2, F3, LF, RT, SD on the
    quad. A backend for another layout sets its own six names.
    """

    #: Channel names of the ADC readings and the DAC forces, in array order (the default
    #: of the bridge's ``channel_names``; the suspension's OSEM layout names).
    channels = OSEM_NAMES

    @property
    @abc.abstractmethod
    def sample_period_s(self):
        """ADC sample period [s], > 0: the bridge's clock ticks at its inverse."""

    @abc.abstractmethod
    def open(self):
        """Acquire the device. Raises :class:`DaqError` when it cannot."""

    @abc.abstractmethod
    def close(self):
        """Release the device; safe to call more than once."""

    @abc.abstractmethod
    def read_adc(self):
        """Read the six OSEMs once.

        Returns
        -------
        stamp_ns : int
            Time of the reading on the DAQ's clock [ns since the Unix epoch]; strictly
            increasing from one read to the next. It becomes the ``osem`` header stamp.
        readings : numpy.ndarray, shape (6,), float64
            OSEM readings [m] in OSEM order. A non-finite value is published as it is
            (the damping node holds the channel's last good reading).
        """

    @abc.abstractmethod
    def write_dac(self, forces):
        """Apply six coil forces, held until the next write.

        Parameters
        ----------
        forces : numpy.ndarray, shape (6,), float64
            Coil forces [N] in OSEM order; the bridge only passes finite values.
        """

    def now_ns(self):
        """Current time on the clock that stamps :meth:`read_adc` [ns].

        The default is the system clock, which can be stepped (NTP); a DAQ with its own
        timing (GPS, IRIG-B) returns that instead.
        """
        return time.time_ns()

    def __enter__(self):
        self.open()
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _anchored_monotonic_clock():
    """A clock in Unix-epoch nanoseconds that never steps: the wall time at creation
    plus the monotonic time since. Stamps look like system time (what ROS tools expect)
    while the deadline arithmetic stays immune to NTP steps."""
    anchor = time.time_ns() - time.monotonic_ns()
    return lambda: anchor + time.monotonic_ns()


def _gain_matrix(gain, n):
    g = np.asarray(gain, dtype=np.float64)
    if g.ndim == 0:
        g = g * np.eye(n)
    elif g.shape == (n,):
        g = np.diag(g)
    if g.shape != (n, n) or not np.isfinite(g).all():
        raise ValueError(f"gain_m_per_n must be a finite scalar, ({n},) or ({n}, {n}), "
                         f"got shape {np.shape(gain)}")
    return g


class FakeDaq(DaqBackend):
    """A DAQ with a simple suspension behind it, for tests and for trying the bridge.

    ``readings = offset_m + gain_m_per_n @ x + noise``, where ``x`` [N] follows the
    applied DAC forces ``u`` through ``dx/dt = (u - x) / time_constant_s`` (exact for
    the piecewise-constant ``u`` a DAC holds; ``time_constant_s = 0`` makes ``x = u``, a
    static gain). The noise is white, Gaussian, ``noise_m`` rms per channel, from a
    generator seeded with ``seed``: the same calls at the same clock readings give the
    same numbers.

    Stamps are on the ADC's sample grid, ``t_open + k * sample_period_s`` (the latest
    grid time at or before the read), as a hardware-clocked ADC stamps its samples: a
    read that comes late is stamped with the sample time, not the read time, so the
    lateness counts against the drive's deadline as it would on hardware, and the
    stamps stay a whole number of periods apart (the damping node drops samples
    stamped less than half a period after the previous one). Two reads within one
    period get the same stamp (the same sample). ``grid=False`` stamps the read time.
    The readings are the model's at the read time either way.

    Parameters
    ----------
    sample_period_s : float
        ADC sample period [s], > 0.
    offset_m : array_like, shape (6,) or scalar
        Readings with zero force [m].
    gain_m_per_n : float, array_like of shape (6,) or (6, 6)
        Static response [m/N]: a scalar times the identity, a diagonal, or a full matrix
        (reading i per unit force on coil j).
    time_constant_s : float
        First-order time constant of the response [s], >= 0.
    noise_m : float
        Rms of the white reading noise [m], >= 0.
    seed : int
        Seed of the noise generator.
    clock_ns : callable, optional
        ``clock_ns() -> int`` [ns]; the default is the system time at creation plus the
        monotonic time since (never steps). Tests pass a fake clock.
    record_limit : int or None
        Keep the most recent ``record_limit`` DAC writes in :attr:`writes` (None: all).
    grid : bool
        Stamp with the sample grid (default) or with the read time.

    Attributes
    ----------
    writes : collections.deque of (int, numpy.ndarray)
        ``(t_ns, forces (6,))`` of every DAC write, on :meth:`now_ns`'s clock, oldest
        first (bounded by ``record_limit``).
    n_reads, n_writes : int
        ADC reads and DAC writes since creation.
    """

    def __init__(self, sample_period_s, offset_m=DEFAULT_FAKE_OFFSET_M, gain_m_per_n=1e-3,
                 time_constant_s=0.0, noise_m=0.0, seed=0, clock_ns=None,
                 record_limit=100_000, grid=True):
        period = float(sample_period_s)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"sample_period_s must be finite and > 0, got {sample_period_s!r}")
        self._period = period
        self._period_ns = max(1, round(period * 1e9))
        self.grid = bool(grid)
        self._t_open = None                 # origin of the sample grid [ns]
        self.offset_m = np.broadcast_to(np.asarray(offset_m, dtype=np.float64),
                                        (N_CHANNELS,)).copy()
        if not np.isfinite(self.offset_m).all():
            raise ValueError(f"offset_m must be finite, got {offset_m!r}")
        self.gain_m_per_n = _gain_matrix(gain_m_per_n, N_CHANNELS)
        self.time_constant_s = float(time_constant_s)
        if not (math.isfinite(self.time_constant_s) and self.time_constant_s >= 0):
            raise ValueError(f"time_constant_s must be finite and >= 0, got {time_constant_s!r}")
        self.noise_m = float(noise_m)
        if not (math.isfinite(self.noise_m) and self.noise_m >= 0):
            raise ValueError(f"noise_m must be finite and >= 0, got {noise_m!r}")
        self.seed = int(seed)
        self._clock = clock_ns if clock_ns is not None else _anchored_monotonic_clock()
        self._rng = np.random.default_rng(self.seed)
        self.writes = deque(maxlen=record_limit)
        self.n_reads = 0
        self.n_writes = 0
        self.is_open = False
        self._u = np.zeros(N_CHANNELS)      # force on the DAC now [N]
        self._x = np.zeros(N_CHANNELS)      # filtered force the readings see [N]
        self._t_ns = None                   # time _x was last brought up to date [ns]

    @property
    def sample_period_s(self):
        """ADC sample period [s]."""
        return self._period

    @property
    def applied(self):
        """The forces on the DAC now [N], shape (6,) (a copy)."""
        return self._u.copy()

    def now_ns(self):
        """The fake DAQ's clock [ns]."""
        return int(self._clock())

    def open(self):
        """Start with zero force and the noise generator at its seed."""
        self._rng = np.random.default_rng(self.seed)
        self._u = np.zeros(N_CHANNELS)
        self._x = np.zeros(N_CHANNELS)
        self._t_ns = self._t_open = self.now_ns()
        self.is_open = True

    def close(self):
        """Mark the device closed (reads and writes then raise DaqError)."""
        self.is_open = False

    def _advance(self, t_ns):
        # The DAC held _u since _t_ns: move the first-order state to t_ns exactly.
        if self.time_constant_s == 0.0:
            self._x = self._u.copy()
        else:
            dt = max(0, t_ns - self._t_ns) * 1e-9
            self._x += (self._u - self._x) * -math.expm1(-dt / self.time_constant_s)
        self._t_ns = max(self._t_ns, t_ns)

    def read_adc(self):
        """Readings [m] at the clock's current time; see the class docstring.

        Returns
        -------
        stamp_ns : int
            The grid time of the latest sample (``grid``) or the read time [ns].
        readings : numpy.ndarray, shape (6,)
        """
        if not self.is_open:
            raise DaqError("FakeDaq.read_adc: the device is not open")
        t = self.now_ns()
        self._advance(t)
        y = self.offset_m + self.gain_m_per_n @ self._x
        if self.noise_m > 0:
            y = y + self.noise_m * self._rng.standard_normal(N_CHANNELS)
        self.n_reads += 1
        if self.grid:
            t = self._t_open + (t - self._t_open) // self._period_ns * self._period_ns
        return t, y

    def write_dac(self, forces):
        """Apply forces [N] (6,) from now on and record the write.

        Raises
        ------
        DaqError
            Not open, wrong shape or a non-finite force: a coil must never get one.
        """
        if not self.is_open:
            raise DaqError("FakeDaq.write_dac: the device is not open")
        u = np.asarray(forces, dtype=np.float64)
        if u.shape != (N_CHANNELS,) or not np.isfinite(u).all():
            raise DaqError(f"FakeDaq.write_dac: need {N_CHANNELS} finite forces, got {forces!r}")
        t = self.now_ns()
        self._advance(t)
        self._u = u.copy()
        self.writes.append((t, self._u.copy()))
        self.n_writes += 1


#: What :meth:`DriveDeadline.drive` can decide.
VERDICTS = ("applied", "late", "duplicate", "unknown", "malformed")

Verdict = namedtuple("Verdict", "kind forces latency_ns reason")
Verdict.__doc__ = """What became of one drive.

kind : str
    One of :data:`VERDICTS`.
forces : numpy.ndarray of shape (6,) or None
    What to write to the DAC now (clipped to the limit), None when the drive is dropped.
latency_ns : int or None
    Arrival time minus the stamp it answers [ns] (applied and late drives only).
reason : str
    Why a drive was dropped or clipped ('' for a plain application).
"""


def _check_duration(name, value):
    v = float(value)
    if not (math.isfinite(v) and v >= 0):
        raise ValueError(f"{name} must be a finite number >= 0 s, got {value!r}")
    return v


class DriveDeadline:
    """Which drives reach the DAC, and what it holds between them (pure, not thread-safe).

    Feed it the stamp of every published sample (:meth:`sample`), every drive that
    arrives (:meth:`drive`) and the clock at every sample tick (:meth:`tick`, for the
    silence ramp). All times are on the DAQ's clock [ns].

    A drive is judged in this order:

    1. ``malformed`` -- no decodable stamp, no values, wrong length or a non-finite
       value;
    2. ``duplicate`` -- its sample was already answered (applied or late);
    3. ``unknown`` -- a stamp the bridge never published (not one of the last
       ``memory`` samples, and not older than all of them either: before the first
       sample, in the future, or between two samples);
    4. ``late`` -- arrival minus stamp is more than ``deadline_ns``, or a drive for a
       later sample has already been applied (it is superseded), or the stamp is older
       than the remembered samples but after the first (forgotten, so far older than
       the deadline);
    5. ``applied`` -- otherwise: clipped to ``+-limit_n`` (counted ``clipped`` when any
       channel was), and the DAC holds it.

    Nothing but an applied drive or the silence ramp changes the DAC's value. The
    silence ramp: once ``silence_timeout_s`` have passed since the last applied drive
    (never before the first one), the held value ramps linearly to zero over
    ``silence_ramp_s`` (0: a step to zero), evaluated at every :meth:`tick`. The next
    applied drive takes over at once; ramping back in is the controller's business (the
    damping node resets its law and ramps in when its input resumes).
    ``silence_timeout_s = 0`` disables the ramp: the DAC holds the last value for ever.

    Parameters
    ----------
    period_ns : int
        Sample period [ns], > 0.
    deadline_ns : int, optional
        Largest accepted age of a drive [ns]; one period if omitted.
    limit_n : float
        Coil force limit [N], > 0 (``inf``: no clipping).
    silence_timeout_s, silence_ramp_s : float
        See above [s], >= 0.
    memory : int
        Published stamps remembered for matching, >= 2 and enough to span the deadline.
    n_channels : int

    Attributes
    ----------
    counts : dict
        ``samples``, ``applied``, ``late``, ``duplicate``, ``unknown``, ``malformed``,
        ``clipped``, ``silences`` (ints).
    held : numpy.ndarray, shape (6,)
        The value on the DAC [N].
    latencies_ns : collections.deque of int
        Arrival minus stamp [ns] of the last 4096 applied or late drives.
    """

    def __init__(self, period_ns, deadline_ns=None, limit_n=math.inf, silence_timeout_s=0.0,
                 silence_ramp_s=0.0, memory=4096, n_channels=N_CHANNELS):
        self.period_ns = int(period_ns)
        if self.period_ns <= 0:
            raise ValueError(f"period_ns must be > 0, got {period_ns!r}")
        self.deadline_ns = self.period_ns if deadline_ns is None else int(deadline_ns)
        if self.deadline_ns <= 0:
            raise ValueError(f"deadline_ns must be > 0, got {deadline_ns!r}")
        self.memory = int(memory)
        # The memory must outlast the deadline, so that a forgotten stamp is surely late.
        if self.memory < 2 or (self.memory - 1) * self.period_ns <= self.deadline_ns:
            raise ValueError(f"memory of {memory} samples does not span the deadline of "
                             f"{self.deadline_ns} ns at a period of {self.period_ns} ns")
        self.n = int(n_channels)
        self.limit_n = math.inf
        self.silence_timeout_s = self.silence_ramp_s = 0.0
        self.configure(limit_n=limit_n, silence_timeout_s=silence_timeout_s,
                       silence_ramp_s=silence_ramp_s)
        self.counts = {"samples": 0, "applied": 0, "late": 0, "duplicate": 0, "unknown": 0,
                       "malformed": 0, "clipped": 0, "silences": 0}
        self.held = np.zeros(self.n)        # the value on the DAC [N]
        self.last_latency_ns = None         # of the last applied or late drive
        self.latencies_ns = deque(maxlen=4096)
        self.max_latency_ns = None
        self.last_applied_ns = None         # arrival time of the last applied drive
        self.silent = False
        self._answered = {}                 # stamp -> answered? for remembered samples
        self._order = deque()               # remembered stamps, oldest first
        self._first_ns = None
        self._last_sample_ns = None
        self._last_applied_stamp = None
        self._ramp_from = None
        self._ramp_start_ns = None

    def configure(self, limit_n=None, silence_timeout_s=None, silence_ramp_s=None):
        """Change the limit [N] or the silence settings [s] (None: unchanged).

        Raises
        ------
        ValueError
            A non-positive or NaN limit, a negative or non-finite duration.
        """
        if limit_n is not None:
            lim = float(limit_n)
            if not lim > 0:      # NaN fails this too
                raise ValueError(f"limit_n must be > 0 N, got {limit_n!r}")
            self.limit_n = lim
        if silence_timeout_s is not None:
            self.silence_timeout_s = _check_duration("silence_timeout_s", silence_timeout_s)
        if silence_ramp_s is not None:
            self.silence_ramp_s = _check_duration("silence_ramp_s", silence_ramp_s)

    def sample(self, stamp_ns):
        """Record a sample about to be published.

        Parameters
        ----------
        stamp_ns : int
            Its stamp [ns].

        Returns
        -------
        bool
            False (nothing recorded) when the stamp is not after the previous one: the
            bridge must not publish that sample, since its drive could not be matched.
        """
        stamp_ns = int(stamp_ns)
        if self._last_sample_ns is not None and stamp_ns <= self._last_sample_ns:
            return False
        if self._first_ns is None:
            self._first_ns = stamp_ns
        self._last_sample_ns = stamp_ns
        self._answered[stamp_ns] = False
        self._order.append(stamp_ns)
        if len(self._order) > self.memory:
            del self._answered[self._order.popleft()]
        self.counts["samples"] += 1
        return True

    def _drop(self, kind, reason, latency_ns=None):
        self.counts[kind] += 1
        return Verdict(kind, None, latency_ns, reason)

    def drive(self, stamp_ns, forces, now_ns):
        """Judge one drive that arrived at ``now_ns``.

        Parameters
        ----------
        stamp_ns : int or None
            The stamp of the sample it answers [ns]; None when it could not be decoded.
        forces : array_like of shape (6,), or None
            Coil forces [N] in OSEM order; None when the channels did not match.
        now_ns : int
            Arrival time on the DAQ clock [ns].

        Returns
        -------
        Verdict
        """
        if stamp_ns is None or forces is None:
            return self._drop("malformed", "undecodable drive or wrong channel names")
        u = np.asarray(forces, dtype=np.float64)
        if u.shape != (self.n,):
            return self._drop("malformed", f"drive has shape {u.shape}, expected ({self.n},)")
        if not np.isfinite(u).all():
            return self._drop("malformed", "drive has non-finite values")
        stamp_ns = int(stamp_ns)
        answered = self._answered.get(stamp_ns)
        if answered:
            return self._drop("duplicate", f"sample {stamp_ns} ns was already answered")
        if answered is None:
            if self._first_ns is not None and self._first_ns <= stamp_ns < self._order[0]:
                return self._drop("late", f"sample {stamp_ns} ns is older than the "
                                  f"{self.memory} samples remembered")
            return self._drop("unknown", f"no sample was published with stamp {stamp_ns} ns")
        self._answered[stamp_ns] = True
        latency = int(now_ns) - stamp_ns
        self.last_latency_ns = latency
        self.latencies_ns.append(latency)
        self.max_latency_ns = latency if self.max_latency_ns is None else max(
            self.max_latency_ns, latency)
        if latency > self.deadline_ns:
            return self._drop("late", f"drive {latency * 1e-6:.3f} ms after its sample, "
                              f"deadline {self.deadline_ns * 1e-6:.3f} ms", latency)
        if self._last_applied_stamp is not None and stamp_ns < self._last_applied_stamp:
            return self._drop("late", "superseded: the drive of a later sample is applied",
                              latency)
        reason = ""
        if np.abs(u).max() > self.limit_n:
            u = np.clip(u, -self.limit_n, self.limit_n)
            self.counts["clipped"] += 1
            reason = f"clipped to +-{self.limit_n:g} N"
        self.counts["applied"] += 1
        self.held = u.copy()
        self.last_applied_ns = int(now_ns)
        self._last_applied_stamp = stamp_ns
        self.silent = False
        return Verdict("applied", u, latency, reason)

    def tick(self, now_ns):
        """The silence ramp at ``now_ns`` [ns].

        Returns
        -------
        numpy.ndarray of shape (6,) or None
            A new value to write to the DAC, or None when the held value stands.
        """
        if self.silence_timeout_s <= 0 or self.last_applied_ns is None:
            return None
        start = self.last_applied_ns + round(self.silence_timeout_s * 1e9)
        if now_ns < start:
            return None
        if not self.silent:
            self.silent = True
            self.counts["silences"] += 1
            self._ramp_from = self.held.copy()
        if not self.held.any():
            return None                     # already at zero: nothing to write
        ramp_ns = self.silence_ramp_s * 1e9
        left = 0.0 if ramp_ns <= 0 else max(0.0, 1.0 - (now_ns - start) / ramp_ns)
        self.held = self._ramp_from * left
        return self.held.copy()

    def snapshot(self):
        """Counts and state as plain numbers (for diagnostics).

        Returns
        -------
        dict
            The :attr:`counts`, ``last_latency_s``, ``max_latency_s`` (None before the
            first judged drive), ``silent`` and ``held_n`` (list of 6 [N]).
        """
        out = dict(self.counts)
        out["last_latency_s"] = (None if self.last_latency_ns is None
                                 else self.last_latency_ns * 1e-9)
        out["max_latency_s"] = (None if self.max_latency_ns is None
                                else self.max_latency_ns * 1e-9)
        out["silent"] = self.silent
        out["held_n"] = self.held.tolist()
        return out
