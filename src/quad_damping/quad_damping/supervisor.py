"""Suspension supervisor: a pure state machine over gain states, with watchdog and metrics.

Modelled on the automation that runs LIGO's suspensions. States:

``SAFE``
    damping off; left on request or, with ``engage_after_s``, automatically.
``DAMPING``
    fast, high-gain damping; becomes ``DAMPED`` once the band-limited OSEM rms of every
    channel has stayed below ``settle_rms_m`` for ``settle_hold_s``.
``DAMPED``
    low-noise gains; back to ``DAMPING`` if the rms rises above ``redamp_rms_m``.
``MEASURING``
    an excitation is being injected (system identification, the damping node's
    ``excitation``): entered from ``DAMPING`` or ``DAMPED`` on its ``excitation`` event
    with ``state: start``, left back to that state on ``end`` or ``aborted``. Damping
    stays on with the gains of the state it came from. What it changes: the
    DAMPING -> DAMPED (``settle_rms_m``) and DAMPED -> DAMPING (``redamp_rms_m``)
    transitions are suspended, since the injection raises the motion on purpose, and
    after returning to ``DAMPED`` the ``redamp_rms_m`` check stays held off until the
    settle criterion (every channel below ``settle_rms_m`` for ``settle_hold_s``) holds
    again, so the injection's ring-down does not flap the gains. What it does not
    change: the watchdog (``trip_rms_m``, ``trip_saturation_fraction``, silent streams)
    trips ``MEASURING`` as any damping state, and requests are applied as usual (a
    request leaves ``MEASURING``; the record's later end event is then ignored).
``TRIPPED``
    damping off; entered from any damping state when the watchdog fires (band-limited
    OSEM rms above ``trip_rms_m`` on any channel, or the fraction of saturated drive
    samples above ``trip_saturation_fraction``). Back to ``DAMPING`` once the watchdog
    has stayed clear (rms below ``clear_fraction * trip_rms_m`` and saturation below
    ``clear_fraction * trip_saturation_fraction``) for ``trip_holdoff_s``.

Liveness: the node reports a stream (``osem`` or ``drive``) that has stopped with
:meth:`Supervisor.note_silence`; in DAMPING or DAMPED that trips (reason
``osem_silent`` / ``drive_silent``: a dead simulator, DAQ or damping node), and TRIPPED
does not clear while any stream is silent (:meth:`Supervisor.note_alive` ends it).

The saturation half of the watchdog is held off for ``saturation_grace_s`` after damping
is engaged (SAFE or TRIPPED -> DAMPING or DAMPED): a suspension that rang undamped while
TRIPPED saturates the drive legitimately while the ramped-in law takes its energy out,
and a saturation trip then would only leave it undamped again. The BLRMS half is never
held off, so a sensor fault in the watchdog band still cuts the drive at once.

Band-limited rms: each OSEM channel is band-passed (Butterworth, ``band_hz``) and its
square averaged by a one-pole low-pass of time constant ``rms_time_s`` (settling) and,
for the watchdog, of the shorter ``watchdog_time_s`` (a sensor fault must cut the drive
within a fraction of a second, before the fault itself has shaken the suspension); the
saturation fraction is the ``watchdog_time_s`` average of the indicator
``any(|drive| >= saturation_level * output_limit_n)``. Both are computed on blocks with carried filter state, so the result
does not depend on how samples are grouped.

No ROS here: ``supervisor_node`` feeds blocks of samples, forwards events and applies the
transitions this class returns.
"""

import math
from collections import deque
from dataclasses import asdict, dataclass, field, fields

import numpy as np
from scipy import signal

from quad_msgs_tools.conventions import OSEM_NAMES

__all__ = ["BlockAligner", "STATES", "DAMPING_STATES", "SupervisorConfig", "Transition",
           "Supervisor"]

#: Supervisor states.
STATES = ("SAFE", "DAMPING", "DAMPED", "MEASURING", "TRIPPED")
#: States with damping on (the watchdog and the liveness checks trip them).
DAMPING_STATES = ("DAMPING", "DAMPED", "MEASURING")


@dataclass
class SupervisorConfig:
    """Thresholds and timings of the supervisor (SI units; see the module docstring).

    Attributes
    ----------
    fs : float
        Sample rate of the OSEM and drive streams [Hz].
    band_hz : tuple of float
        Pass band of the band-limited rms [Hz], ``(low, high)``, ``0 < low < high < fs/2``.
    band_order : int
        Butterworth order of each band edge.
    rms_time_s : float
        Averaging time constant of the mean square for settling [s].
    watchdog_time_s : float
        Averaging time constant of the watchdog's mean square and saturation fraction [s].
    settle_rms_m : float
        DAMPING -> DAMPED threshold on every channel's band-limited rms [m].
    settle_hold_s : float
        How long the rms must stay below ``settle_rms_m`` [s].
    redamp_rms_m : float
        DAMPED -> DAMPING threshold [m] (``inf`` disables).
    trip_rms_m : float
        Watchdog threshold on any channel's band-limited rms [m].
    output_limit_n : float
        Drive limit of the damping node [N].
    saturation_level : float
        A drive sample counts as saturated at ``|u| >= saturation_level * output_limit_n``.
    trip_saturation_fraction : float
        Watchdog threshold on the averaged saturated fraction, in (0, 1].
    clear_fraction : float
        Hysteresis: the watchdog clears below this fraction of its thresholds, in (0, 1].
    trip_holdoff_s : float
        How long the watchdog must stay clear before TRIPPED -> DAMPING [s].
    saturation_grace_s : float
        How long after damping is engaged drive saturation cannot trip [s] (0: never
        held off).
    engage_after_s : float
        SAFE -> DAMPING automatically this long after start [s] (``inf``: only on request).
    initial_state : str
        State at ``reset()``.
    auto_recover : bool
        Whether TRIPPED returns to DAMPING by itself.
    """

    fs: float = 256.0
    band_hz: tuple = (0.1, 10.0)
    band_order: int = 2
    rms_time_s: float = 2.0
    watchdog_time_s: float = 0.25
    settle_rms_m: float = 1e-6
    settle_hold_s: float = 5.0
    redamp_rms_m: float = math.inf
    trip_rms_m: float = 1e-4
    output_limit_n: float = 1.0
    saturation_level: float = 0.999
    trip_saturation_fraction: float = 0.5
    clear_fraction: float = 0.5
    trip_holdoff_s: float = 5.0
    saturation_grace_s: float = 0.0
    engage_after_s: float = 1.0
    initial_state: str = "SAFE"
    auto_recover: bool = True

    def __post_init__(self):
        self.band_hz = tuple(float(b) for b in self.band_hz)
        self.validate()

    def validate(self):
        """Raise ``ValueError`` with a reason if any setting is unusable."""
        def positive(name, allow_inf=False):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or math.isnan(v) or v <= 0 \
                    or (math.isinf(v) and not allow_inf):
                raise ValueError(f"{name} must be a positive{' ' if allow_inf else ' finite '}"
                                 f"number, got {v!r}")
        for name in ("fs", "rms_time_s", "watchdog_time_s", "settle_rms_m", "trip_rms_m",
                     "output_limit_n"):
            positive(name)
        for name in ("redamp_rms_m", "engage_after_s"):
            positive(name, allow_inf=True)
        for name in ("settle_hold_s", "trip_holdoff_s", "saturation_grace_s"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        for name in ("saturation_level", "trip_saturation_fraction", "clear_fraction"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not 0 < v <= 1:
                raise ValueError(f"{name} must be in (0, 1], got {v!r}")
        lo, hi = self.band_hz if len(self.band_hz) == 2 else (None, None)
        if lo is None or not 0 < lo < hi < self.fs / 2:
            raise ValueError(f"band_hz must be (low, high) with 0 < low < high < fs/2 = "
                             f"{self.fs / 2}, got {self.band_hz!r}")
        if not isinstance(self.band_order, int) or not 1 <= self.band_order <= 8:
            raise ValueError(f"band_order must be an integer in 1..8, got {self.band_order!r}")
        if self.settle_rms_m >= self.trip_rms_m:
            raise ValueError(f"settle_rms_m ({self.settle_rms_m}) must be below trip_rms_m "
                             f"({self.trip_rms_m})")
        if self.initial_state not in STATES:
            raise ValueError(f"initial_state must be one of {STATES}, got {self.initial_state!r}")

    @classmethod
    def from_dict(cls, d):
        """Build from a mapping; unknown keys are an error (``ValueError``)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ValueError(f"unknown supervisor settings {unknown}; known: {sorted(known)}")
        return cls(**dict(d))


@dataclass
class Transition:
    """One state change: time [s] on the sample clock, old and new state, reason."""

    t: float
    from_state: str
    to_state: str
    reason: str

    def to_event(self):
        """The ``events``-topic JSON object of this change (docs/architecture.md)."""
        return {"type": "state", "t": self.t, "from": self.from_state, "to": self.to_state,
                "reason": self.reason}


@dataclass
class _Disturbance:
    t: float
    kind: str
    detail: dict = field(default_factory=dict)
    settle_time_s: float = None


class Supervisor:
    """The supervisor state machine with its watchdog and metrics.

    Parameters
    ----------
    config : SupervisorConfig or dict
    channels : sequence of str
        Names of the OSEM channels, in the column order of the blocks fed to
        :meth:`update_osem` (default ``OSEM_NAMES``).

    Examples
    --------
    >>> sup = Supervisor(SupervisorConfig(fs=256.0))
    >>> changes = sup.update_osem(t, Y)      # t (k,) [s], Y (k, 6) [m]
    >>> changes += sup.update_drive(t, U)    # U (k, 6) [N]
    >>> sup.state, sup.metrics()
    """

    def __init__(self, config, channels=OSEM_NAMES):
        if isinstance(config, dict):
            config = SupervisorConfig.from_dict(config)
        self.config = config
        self.channels = tuple(channels)
        c = config
        self._sos = signal.butter(c.band_order, c.band_hz, btype="bandpass", fs=c.fs,
                                  output="sos")
        # One-pole mean-square average: y[k] = a y[k-1] + (1 - a) x[k].
        self._a = math.exp(-1.0 / (c.fs * c.rms_time_s))
        self._aw = math.exp(-1.0 / (c.fs * c.watchdog_time_s))
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self):
        """Back to ``initial_state`` at t = 0 with empty filters and metrics."""
        n = len(self.channels)
        self.state = self.config.initial_state
        self._zi = np.zeros((self._sos.shape[0], 2, n))
        self._ms = np.zeros(n)              # band-limited mean square per channel [m^2]
        self._msw = np.zeros(n)             # the same, watchdog average [m^2]
        self._sat = 0.0                     # averaged saturated fraction
        self._t = None                      # last sample time seen [s]
        self._t0 = None
        self._state_since = None
        self._below_since = None            # settle criterion true since [s]
        self._clear_since = None            # watchdog clear since [s]
        self._engaged_at = None             # last SAFE/TRIPPED -> damping transition [s]
        self.measuring_from = None          # DAMPING or DAMPED while MEASURING
        self._redamp_held = False           # after MEASURING -> DAMPED, until settled again
        self._measurements = []             # excitation records seen (metrics)
        self._time_in = {s: 0.0 for s in STATES}
        self._trips = []
        self._switches = []
        self._transitions = []
        self._disturbances = []
        self._pending_request = None
        self.silent = set()                 # streams reported silent (note_silence)
        self._sum = np.zeros(n)
        self._sumsq = np.zeros(n)
        self._count = 0
        self._peak_rms = np.zeros(n)
        self._truth_names = None
        self._truth_sum = None
        self._truth_sumsq = None
        self._truth_count = 0

    @property
    def t_last(self):
        """Time of the last sample evaluated [s] (None before the first block)."""
        return self._t

    @property
    def blrms(self):
        """Current band-limited rms per channel, (n,) [m]."""
        return np.sqrt(self._ms)

    @property
    def watchdog_blrms(self):
        """Band-limited rms per channel with the watchdog's averaging, (n,) [m]."""
        return np.sqrt(self._msw)

    @property
    def saturation_fraction(self):
        """Current averaged fraction of saturated drive samples."""
        return self._sat

    def request(self, state, t=None):
        """Ask for ``state`` (SAFE, DAMPING or DAMPED); applied at the next update.

        Raises
        ------
        ValueError
            For an unknown state, TRIPPED (only the watchdog trips) or MEASURING (only an
            excitation start event enters it).
        """
        if state not in STATES:
            raise ValueError(f"unknown state {state!r}; expected one of {STATES}")
        if state == "TRIPPED":
            raise ValueError("TRIPPED cannot be requested; only the watchdog trips")
        if state == "MEASURING":
            raise ValueError("MEASURING cannot be requested; it follows the damping node's "
                             "excitation (set its excitation parameter)")
        self._pending_request = state

    def note_silence(self, stream, age_s):
        """A stream has stopped: trip if damping (the loop is open or blind).

        Parameters
        ----------
        stream : str
            ``'osem'`` or ``'drive'``.
        age_s : float
            How long it has been silent [s] (recorded with the trip).

        Returns
        -------
        list of Transition
            The trip, if the state was DAMPING or DAMPED (at the last sample's time).
        """
        out = []
        self.silent.add(str(stream))
        if self.state in DAMPING_STATES:
            t = self._t if self._t is not None else 0.0
            reason = f"{stream}_silent"
            self._trips.append({"t": t, "reason": reason, "channel": None,
                                "value": float(age_s)})
            self._goto(t, "TRIPPED", reason, out)
        return out

    def note_alive(self, stream):
        """A stream reported silent has resumed (TRIPPED may clear again)."""
        self.silent.discard(str(stream))

    def note_event(self, event):
        """Take a JSON event of the ``events`` topic (dict) into the metrics.

        ``kick`` events open a disturbance whose settling time is measured;
        ``law_switch`` and ``gain_state`` events are counted; ``excitation`` events
        (``state`` start / end / aborted) enter and leave ``MEASURING``. Other types are
        ignored.

        Returns
        -------
        list of Transition
            The MEASURING entry or exit this event caused (at the last sample's time).
        """
        kind = event.get("type")
        t = event.get("t")
        if kind == "excitation":
            return self._note_excitation(event)
        if kind == "kick" and isinstance(t, (int, float)):
            self._disturbances.append(_Disturbance(float(t), "kick", {
                k: event[k] for k in ("dof", "size", "kind") if k in event}))
        elif kind in ("law_switch", "gain_state"):
            self._switches.append({k: event.get(k) for k in ("type", "t", "from", "to")})
        return []

    def _note_excitation(self, event):
        out = []
        phase = event.get("state")
        t_ev = event.get("t") if isinstance(event.get("t"), (int, float)) else None
        # the transition is stamped on the sample clock the state machine runs on (the
        # event's own t is kept in the measurement record)
        t = self._t if self._t is not None else (t_ev or 0.0)
        if self._state_since is None:
            self._state_since = t
        if phase == "start":
            if self._measurements and self._measurements[-1]["end"] is None:
                self._measurements[-1]["end"] = "lost"      # its end event never came
            self._measurements.append({"t_start": t_ev, "t_end": None, "end": None,
                                       "kind": event.get("kind"),
                                       "dofs": event.get("dofs"), "from": self.state})
            if self.state in ("DAMPING", "DAMPED"):
                back = self.state
                self._goto(t, "MEASURING", "excitation", out)
                self.measuring_from = back
        elif phase in ("end", "aborted"):
            if self._measurements and self._measurements[-1]["end"] is None:
                self._measurements[-1].update(t_end=t_ev, end=phase)
            if self.state == "MEASURING":
                back = self.measuring_from or "DAMPING"
                self._goto(t, back, f"excitation {phase}", out)
                self._redamp_held = back == "DAMPED"
        return out

    # ---------------------------------------------------------------- updates
    def update_osem(self, t, Y):
        """Feed a block of OSEM samples and run the state machine.

        Parameters
        ----------
        t : array_like, shape (k,)
            Sample times [s], increasing.
        Y : array_like, shape (k, n)
            OSEM readings [m].

        Returns
        -------
        list of Transition
            State changes caused by this block (usually empty).

        Raises
        ------
        ValueError
            On wrong shapes, non-finite values or times not after the previous block.
        """
        t, Y = self._check_block(t, Y, "OSEM")
        if self._t0 is None:
            self._t0 = float(t[0])
            self._state_since = float(t[0])
        self._accumulate(Y)
        filt, self._zi = signal.sosfilt(self._sos, Y, axis=0, zi=self._zi)
        ms, _ = signal.lfilter([1 - self._a], [1, -self._a], filt ** 2, axis=0,
                               zi=(self._a * self._ms)[None, :])
        self._ms = ms[-1].copy()
        msw, _ = signal.lfilter([1 - self._aw], [1, -self._aw], filt ** 2, axis=0,
                                zi=(self._aw * self._msw)[None, :])
        self._msw = msw[-1].copy()
        rms_trace = np.sqrt(ms)
        self._peak_rms = np.maximum(self._peak_rms, rms_trace.max(axis=0))
        return self._evaluate(t, rms_trace)

    def update_drive(self, t, U):
        """Feed a block of coil drives [N], shape (k, 6), for the saturation watchdog.

        Returns
        -------
        list of Transition
        """
        t, U = self._check_block(t, U, "drive", check_time=False)
        limit = self.config.saturation_level * self.config.output_limit_n
        sat = np.any(np.abs(U) >= limit, axis=1).astype(float)
        avg, _ = signal.lfilter([1 - self._aw], [1, -self._aw], sat, zi=[self._aw * self._sat])
        self._sat = float(avg[-1])
        return []

    def update_truth(self, names, X):
        """Accumulate the rms of truth channels (simulator ``truth``), X (k, m) [m, rad]."""
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != len(names) or not np.all(np.isfinite(X)):
            raise ValueError(f"truth block must be finite with shape (k, {len(names)}), "
                             f"got {X.shape}")
        if self._truth_names is None:
            self._truth_names = tuple(names)
            self._truth_sum = np.zeros(len(names))
            self._truth_sumsq = np.zeros(len(names))
        elif tuple(names) != self._truth_names:
            raise ValueError("truth channel names changed during the run")
        self._truth_sum += X.sum(axis=0)
        self._truth_sumsq += (X ** 2).sum(axis=0)
        self._truth_count += X.shape[0]

    def _check_block(self, t, Y, what, check_time=True):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        Y = np.asarray(Y, dtype=float)
        if Y.ndim == 1:
            Y = Y[None, :]
        n = len(self.channels)
        if Y.shape != (t.size, n):
            raise ValueError(f"{what} block must have shape ({t.size}, {n}), got {Y.shape}")
        if not (np.all(np.isfinite(Y)) and np.all(np.isfinite(t))):
            raise ValueError(f"{what} block holds non-finite values")
        if t.size and np.any(np.diff(t) <= 0):
            raise ValueError(f"{what} sample times must increase")
        if check_time and self._t is not None and t.size and t[0] <= self._t:
            raise ValueError(f"{what} block starts at t={t[0]} s, not after the last "
                             f"sample at t={self._t} s")
        return t, Y

    def _accumulate(self, Y):
        self._sum += Y.sum(axis=0)
        self._sumsq += (Y ** 2).sum(axis=0)
        self._count += Y.shape[0]

    # ---------------------------------------------------------- state machine
    def _goto(self, t, new, reason, out):
        if new == self.state:
            return
        self._time_in[self.state] += t - self._state_since
        tr = Transition(t, self.state, new, reason)
        self._transitions.append(tr)
        out.append(tr)
        if tr.from_state in ("SAFE", "TRIPPED") and new in ("DAMPING", "DAMPED"):
            self._engaged_at = t
        self.state = new
        self._state_since = t
        self._clear_since = None
        self.measuring_from = None
        self._redamp_held = False

    def _evaluate(self, t_block, rms_trace):
        c = self.config
        out = []
        t = float(t_block[-1])
        rms = rms_trace[-1]
        self._t = t
        if self._pending_request is not None:
            req, self._pending_request = self._pending_request, None
            self._goto(t, req, "requested", out)
        # Settle criterion: every channel below settle_rms_m since _below_since.
        above = np.flatnonzero(np.any(rms_trace >= c.settle_rms_m, axis=1))
        if above.size and above[-1] == len(t_block) - 1:
            self._below_since = None
        elif above.size:
            self._below_since = float(t_block[above[-1] + 1])
        elif self._below_since is None:
            self._below_since = float(t_block[0])
        settled = self._below_since is not None and t - self._below_since >= c.settle_hold_s
        for d in self._disturbances:
            if d.settle_time_s is None and settled and t - d.t >= c.settle_hold_s:
                d.settle_time_s = max(0.0, self._below_since - d.t)

        watchdog = None
        wrms = np.sqrt(self._msw)
        worst = int(np.argmax(wrms))
        if np.any(wrms > c.trip_rms_m):
            watchdog = ("osem_blrms", self.channels[worst], float(wrms[worst]))
        elif self._sat > c.trip_saturation_fraction and (
                self._engaged_at is None or t - self._engaged_at >= c.saturation_grace_s):
            watchdog = ("drive_saturation", None, float(self._sat))

        if self.state in DAMPING_STATES and watchdog is not None:
            reason, channel, value = watchdog
            self._trips.append({"t": t, "reason": reason, "channel": channel, "value": value})
            self._goto(t, "TRIPPED", reason, out)
        elif self.state == "SAFE":
            if self._t0 is not None and t - self._t0 >= c.engage_after_s \
                    and not self._transitions:
                self._goto(t, "DAMPING", "engage", out)
        elif self.state == "DAMPING":
            if settled and t - self._state_since >= c.settle_hold_s:
                self._goto(t, "DAMPED", "settled", out)
        elif self.state == "DAMPED":
            if self._redamp_held and settled:
                self._redamp_held = False      # the measurement's ring-down is over
            if np.any(rms > c.redamp_rms_m) and not self._redamp_held:
                self._goto(t, "DAMPING", "disturbed", out)
        # MEASURING: no settle / redamp transition (the injection raises the motion on
        # purpose); the watchdog above still trips it
        elif self.state == "TRIPPED":
            # clear on the settling average: the watchdog's short one follows the envelope
            # of a ringing low mode and would flicker across the threshold
            clear = bool(np.all(rms < c.clear_fraction * c.trip_rms_m)) and \
                self._sat < c.clear_fraction * c.trip_saturation_fraction and not self.silent
            if not clear:
                self._clear_since = None
            elif self._clear_since is None:
                self._clear_since = t
            if clear and c.auto_recover and t - self._clear_since >= c.trip_holdoff_s \
                    and t - self._state_since >= c.trip_holdoff_s:
                self._goto(t, "DAMPING", "watchdog clear", out)
        return out

    # ---------------------------------------------------------------- metrics
    def metrics(self):
        """JSON-serialisable metrics of the run so far.

        Returns
        -------
        dict
            ``state``, ``t`` [s], ``time_in_state_s`` per state, ``trips`` (list),
            ``n_trips``, ``law_switches`` (list of law/gain events), ``n_law_switches``,
            ``disturbances`` (kicks with ``settle_time_s``, None while not settled),
            ``transitions``, ``measurements`` (excitation records: ``t_start``,
            ``t_end`` [s, the events' stamps], ``end`` ('end', 'aborted', 'lost' when the
            next start came first, or None while running), ``kind``, ``dofs``, ``from`` (the state at the start)), ``osem_rms_m`` (whole-run rms about the mean per channel),
            ``osem_blrms_m`` (current), ``osem_peak_blrms_m``, ``truth_rms``
            (per truth channel, about the mean, when fed), ``saturation_fraction``,
            ``config``.
        """
        time_in = dict(self._time_in)
        if self._t is not None and self._state_since is not None:
            time_in[self.state] += self._t - self._state_since

        def std(s, ss, n):
            if not n:
                return None
            return np.sqrt(np.maximum(ss / n - (s / n) ** 2, 0.0))

        osem_rms = std(self._sum, self._sumsq, self._count)
        truth = None
        if self._truth_names is not None:
            tr = std(self._truth_sum, self._truth_sumsq, self._truth_count)
            truth = {n: float(v) for n, v in zip(self._truth_names, tr)}
        cfg = asdict(self.config)
        cfg = {k: (list(v) if isinstance(v, tuple) else
                   (None if isinstance(v, float) and math.isinf(v) else v))
               for k, v in cfg.items()}
        return {
            "state": self.state,
            "t": self._t,
            "time_in_state_s": time_in,
            "trips": list(self._trips),
            "n_trips": len(self._trips),
            "law_switches": [s for s in self._switches if s["type"] == "law_switch"],
            "gain_changes": [s for s in self._switches if s["type"] == "gain_state"],
            "n_law_switches": sum(1 for s in self._switches if s["type"] == "law_switch"),
            "disturbances": [{"t": d.t, "kind": d.kind, **d.detail,
                              "settle_time_s": d.settle_time_s} for d in self._disturbances],
            "transitions": [tr.to_event() for tr in self._transitions],
            "measurements": [dict(m) for m in self._measurements],
            "osem_rms_m": None if osem_rms is None else
            {n: float(v) for n, v in zip(self.channels, osem_rms)},
            "osem_blrms_m": {n: float(v) for n, v in zip(self.channels, self.blrms)},
            "osem_peak_blrms_m": {n: float(v) for n, v in zip(self.channels, self._peak_rms)},
            "truth_rms": truth,
            "saturation_fraction": self._sat,
            "config": cfg,
        }


class BlockAligner:
    """Pairs blocks of OSEM samples with the drives that answered them, by stamp.

    The supervisor evaluates OSEM in blocks and the saturation watchdog needs the drives of
    the same samples. They come on two topics, in no fixed order between them; pairing by
    arrival made the watchdog's input (and so which of two near-simultaneous trips fired
    first) depend on delivery timing. Here a block of OSEM samples is released when the
    drive answering its last sample has arrived (each drive carries the stamp of the
    sample it answers), with the drives stamped within the block; or, when drives stop
    (a damping node that is gone), once the OSEM samples waiting exceed ``max_lag``, with
    whatever drives there are. Without a drive publisher (``expect_drives=False``: no
    damping node on the graph) blocks are released at once: there is nothing to wait for.

    Parameters
    ----------
    block : int
        OSEM samples per block (> 0).
    n_channels : int
        Width of the samples (6 OSEMs).
    max_lag : int
        OSEM samples that may wait for their drives before a block is released without
        them (>= block).

    Examples
    --------
    >>> a = BlockAligner(block=2, n_channels=6, max_lag=8)
    >>> a.add_osem(0.0, y0); a.add_osem(0.1, y1)
    >>> a.pop_ready()                      # [] until the drive stamped 0.1 has come
    >>> a.add_drive(0.0, u0); a.add_drive(0.1, u1)
    >>> [(t, Y, td, U)] = a.pop_ready()    # t, td (k,) [s]; Y, U (k, 6)
    """

    def __init__(self, block, n_channels, max_lag):
        if not (block > 0 and max_lag >= block):
            raise ValueError(f"need block > 0 and max_lag >= block, got {block}, {max_lag}")
        self.block, self.n, self.max_lag = int(block), int(n_channels), int(max_lag)
        self.reset()

    def reset(self):
        """Forget every pending sample and drive."""
        self._t, self._Y = deque(), deque()     # OSEM samples not yet released
        self._td, self._U = deque(), deque()    # drives not yet released, stamps increasing
        self.released_without_drives = 0        # blocks released by the max_lag rule
        self.drives_out_of_order = 0            # drives not newer than one already taken
        self._last_drive_t = None

    @property
    def last_osem_t(self):
        """Stamp of the newest pending OSEM sample [s], or None."""
        return self._t[-1] if self._t else None

    def add_osem(self, t, y):
        """One OSEM sample: stamp [s] (increasing) and readings (n,) [m]."""
        self._t.append(float(t))
        self._Y.append(np.asarray(y, float))

    def add_drive(self, t, u):
        """One drive: the stamp of the sample it answers [s] and coil forces (n,) [N].

        Drives come from one writer, in stamp order; one not newer than the last drive
        taken (a duplicate, or older) is dropped and counted.
        """
        t = float(t)
        if self._last_drive_t is not None and t <= self._last_drive_t:
            self.drives_out_of_order += 1
            return
        self._last_drive_t = t
        self._td.append(t)
        self._U.append(np.asarray(u, float))

    def pop_ready(self, expect_drives=True):
        """Blocks ready for evaluation, oldest first: list of ``(t, Y, td, U)``.

        ``expect_drives``: False when nothing publishes drives (then blocks do not wait).
        Constant work per sample: both queues are in stamp order.
        """
        out = []
        while len(self._t) >= self.block:
            t_end = self._t[self.block - 1]
            answered = bool(self._td) and self._td[-1] >= t_end
            if expect_drives and not answered:
                if len(self._t) < self.max_lag:
                    break
                self.released_without_drives += 1
            t = np.array([self._t.popleft() for _ in range(self.block)])
            Y = np.array([self._Y.popleft() for _ in range(self.block)])
            td, U = [], []
            while self._td and self._td[0] <= t_end:
                td.append(self._td.popleft())
                U.append(self._U.popleft())
            out.append((t, Y, np.array(td), np.array(U).reshape(len(td), self.n)))
        return out
