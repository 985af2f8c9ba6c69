"""Sample bookkeeping of a stepped simulation run: lockstep and realtime rules, kicks.

:class:`Stepper` decides *when* the plant steps and what the run counts; it owns no
plant, no ROS entity and no clock: every method that depends on wall time takes the
time as an argument [s] (the simulator node passes ``time.perf_counter()``). The
caller steps its plant as many samples as a method says, then calls :meth:`advance`.

One sample ``k``, as the simulator node uses it:

1. :meth:`kicks_due` -- the kicks to apply at ``k`` (timed schedule, then requested),
   before the readings of ``k`` are taken;
2. :meth:`published` -- the readings of ``k`` were sent at wall time ``t``; the drive
   stamped :meth:`stamp_ns` ``(k)`` is now awaited;
3. :meth:`drive` -- a drive arrived: the awaited reply, or a late one;
4. lockstep advances one sample on the reply, or when :meth:`timed_out` (a miss: the
   last drive is held); realtime advances on its clock, :meth:`tick` then
   :meth:`catch_up` (periods the clock slept through, stepped without publishing);
5. :meth:`advance` -- the plant was stepped ``n`` samples; True when the run is complete.

:class:`StartGate` decides when the run may start: once the peers it waits for are
matched and have had ``settle_s`` to match the other way, or after ``start_wait_s``.
"""

import itertools
import math
from collections import deque

import numpy as np

from quad_plant_sim.scenario import Kick, KickSchedule, parse_kick

__all__ = ["Stepper", "StartGate", "MODES"]

#: Stepping modes: wait for each drive (lockstep) or follow a wall clock (realtime).
MODES = ("lockstep", "realtime")


class StartGate:
    """When a run may start: its peers matched (and settled), or the wait is over.

    Parameters
    ----------
    needed : sequence of int
        Peers of each kind to wait for (the node: drive publishers, osem subscribers,
        events readers).
    t0 : float
        Wall time the wait began [s].
    start_wait_s : float
        Longest wait [s]; then the run starts with whatever is matched.
    settle_s : float
        Wait once all are matched [s] (discovery is matched on this side; the other
        side gets a moment too); none if no peer is needed.
    """

    def __init__(self, needed, t0, start_wait_s, settle_s=0.3):
        self.needed = tuple(int(n) for n in needed)
        self.t0, self.start_wait_s = t0, float(start_wait_s)
        self.settle_s = float(settle_s) if any(self.needed) else 0.0
        self._t_ready = None

    def check(self, t, matched):
        """Whether the run may start at wall time ``t`` [s].

        Parameters
        ----------
        t : float
            Wall time [s], on the clock of ``t0``.
        matched : sequence of int
            Peers of each kind matched now (as ``needed``).

        Returns
        -------
        {None, 'ready', 'waited_out'}
            None: wait on; 'ready': all matched and settled; 'waited_out': the
            longest wait is over without them.
        """
        if all(m >= n for m, n in zip(matched, self.needed)):
            if self._t_ready is None:
                self._t_ready = t
            return "ready" if t - self._t_ready >= self.settle_s else None
        return None if t - self.t0 < self.start_wait_s else "waited_out"


class Stepper:
    """Lockstep / realtime bookkeeping of one simulation run.

    Parameters
    ----------
    fs : float
        Sample rate [Hz]; sample ``k`` is stamped ``round(k * 1e9 / fs)`` ns.
    mode : {'lockstep', 'realtime'}
    n_total : int or None
        Samples in the run (None: until stopped); the run is complete once ``k >= n_total``.
    kicks : sequence of Kick or str
        Timed kicks ``"T:DOF:SIZE[:KIND]"``, due at sample ``round(T * fs)``.
    timeout_s : float
        Lockstep: wall time to wait for a drive before counting a miss [s].
    latency_window : int
        Latencies kept for :meth:`latency_stats` [samples].
    publish_memory : int
        Realtime: publish times remembered, so that a drive arriving after the next tick
        still has its latency counted [samples].

    Attributes
    ----------
    k : int
        Index of the sample published last (the one whose drive is awaited).
    cycles : int
        Samples stepped.
    missed : int
        Samples stepped without their own drive (lockstep timeouts, realtime ticks
        without a reply and the late ticks).
    late : int
        Drives that came for another than the awaited sample, or after its reply.
    late_ticks : int
        Realtime: periods the clock woke up too late to serve (stepped, not published).
    bad_drives : int
        Malformed or non-finite drives (counted by the caller, which decodes them).
    started, done : bool
        The run has started / is complete.
    awaiting : int or None
        Stamp [ns] of the drive waited for (None before the start and after the end).
    got_reply : bool
        The drive of sample ``k`` has arrived.
    t_start : float or None
        Wall time of the start [s].
    pending_kicks : list of Kick
        Kicks requested for the next published sample.
    """

    def __init__(self, fs, mode="lockstep", n_total=None, kicks=(), timeout_s=0.5,
                 latency_window=200_000, publish_memory=256):
        fs = float(fs)
        if not math.isfinite(fs) or fs <= 0:
            raise ValueError(f"sample rate must be finite and > 0 Hz, got {fs!r}")
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        if n_total is not None and (int(n_total) != n_total or n_total < 0):
            raise ValueError(f"n_total must be None or an integer >= 0, got {n_total!r}")
        if not math.isfinite(timeout_s) or timeout_s <= 0:
            raise ValueError(f"timeout_s must be finite and > 0 s, got {timeout_s!r}")
        self.fs, self.mode = fs, mode
        self.n_total = None if n_total is None else int(n_total)
        self.timeout_s = float(timeout_s)
        self.schedule = KickSchedule(kicks, fs)
        self._dt_ns = 1e9 / fs
        self._window, self._memory = int(latency_window), int(publish_memory)
        self.reset()

    def reset(self):
        """Back to before the start: sample 0, counters zero, no kicks requested."""
        self.k = self.cycles = self.missed = self.late = self.late_ticks = 0
        self.bad_drives = 0
        self.started = self.done = False
        self.awaiting = None
        self.got_reply = True
        self.t_pub = 0.0
        self.t_start = None
        self.latencies = deque(maxlen=self._window)   # osem publish -> drive receive [s]
        self._t_pub_of = {}
        self.pending_kicks = []

    # ------------------------------------------------------------------ time
    def stamp_ns(self, k=None):
        """Stamp of sample ``k`` (default: the current one) [ns], ``round(k * 1e9 / fs)``."""
        return int(round((self.k if k is None else k) * self._dt_ns))

    @property
    def t(self):
        """Simulated time of the current sample [s], ``k / fs``."""
        return self.k / self.fs

    # ----------------------------------------------------------------- kicks
    def request_kick(self, kick):
        """Apply a kick at the next published sample.

        Parameters
        ----------
        kick : Kick or str
            ``"DOF:SIZE[:KIND]"`` (parsed, ``ValueError`` with the reason if malformed).
        """
        self.pending_kicks.append(kick if isinstance(kick, Kick) else
                                  parse_kick(kick, timed=False))

    def kicks_due(self):
        """The kicks of the current sample: the scheduled ones, then those requested.

        Returns
        -------
        list of Kick
            Usually empty; the requested kicks are handed out once.
        """
        if not self.pending_kicks and not self.schedule.kicks:
            return []
        due = self.schedule.due(self.k) + self.pending_kicks
        self.pending_kicks = []
        return due

    # -------------------------------------------------------------- stepping
    def start(self, t):
        """The run starts at wall time ``t`` [s] (sample 0 is published next)."""
        self.started = True
        self.t_start = t

    def published(self, t):
        """The readings of sample ``k`` were sent at wall time ``t`` [s]; await its drive.

        Returns
        -------
        int
            The awaited stamp [ns].
        """
        ns = self.stamp_ns()
        self.awaiting = ns
        self.got_reply = False
        self.t_pub = t
        if self.mode == "realtime":
            self._t_pub_of[ns] = t
            if len(self._t_pub_of) > self._memory:
                del self._t_pub_of[next(iter(self._t_pub_of))]
        return ns

    def drive(self, ns, t):
        """A valid drive stamped ``ns`` [ns] arrived at wall time ``t`` [s].

        The awaited reply counts its latency. Any other drive is late; realtime still
        applies it (the latest drive is held, whatever its stamp) and counts its latency
        if its sample was published recently.

        Returns
        -------
        use : bool
            Hold this drive from now on.
        advance : bool
            Lockstep: step one sample now (the reply of a running run).
        """
        realtime = self.mode == "realtime"
        if self.awaiting is None or ns != self.awaiting or self.got_reply:
            self.late += 1
            if realtime:
                t_pub = self._t_pub_of.pop(ns, None)
                if t_pub is not None:
                    self.latencies.append(t - t_pub)
            return realtime, False
        self.got_reply = True
        self.latencies.append(t - self.t_pub)
        if realtime:
            self._t_pub_of.pop(ns, None)
        return True, not realtime and not self.done

    def timed_out(self, t):
        """Lockstep: True (and a miss counted) if the awaited drive is overdue at ``t`` [s]."""
        if self.done or not self.started or self.got_reply or \
                t - self.t_pub <= self.timeout_s:
            return False
        self.missed += 1
        return True

    def tick(self):
        """Realtime: a clock period has come. False if the run is complete; else the
        sample is due to be stepped (1 sample), a miss counted if its drive has not come."""
        if self.done:
            return False
        if not self.got_reply:
            self.missed += 1
        return True

    def periods_behind(self, t):
        """Realtime: periods the clock is behind at wall time ``t`` [s] (may be <= 0)."""
        return int((t - self.t_start) * self.fs) - self.k

    def catch_up(self, periods):
        """Realtime: samples to step without publishing for ``periods`` the clock slept
        through, each a miss and a late tick; none past the run's end.

        Returns
        -------
        int
            Samples to step (>= 0).
        """
        if self.done or periods <= 0:
            return 0
        n = int(periods) if self.n_total is None else min(int(periods),
                                                            self.n_total - self.k)
        self.missed += n
        self.late_ticks += n
        return n

    def advance(self, n=1):
        """The plant was stepped ``n`` samples (0 changes nothing). True if that
        completed the run (then no drive is awaited any more)."""
        self.k += n
        self.cycles += n
        if not n or self.done or self.n_total is None or self.k < self.n_total:
            return False
        self.done = True
        self.awaiting = None
        return True

    # ---------------------------------------------------------------- results
    def summary(self):
        """The ``run_complete`` event's fields (without ``t``), a dict: counts and the
        publish-to-drive latency percentiles [s] (None without data)."""
        p50, p99, mx = self.latency_stats()
        return {"type": "run_complete", "samples": self.k, "missed_cycles": self.missed,
                "late_ticks": self.late_ticks, "late_drives": self.late,
                "bad_drives": self.bad_drives, "latency_p50_s": p50, "latency_p99_s": p99,
                "latency_max_s": mx}

    def latency_stats(self, last=None):
        """p50, p99 and max of the publish-to-drive latency [s]; (None, None, None)
        without data.

        Every answered sample counts, in realtime also the drives that came after the
        next tick (the last ``latency_window`` samples; ``last``: only the most recent).
        """
        if not self.latencies:
            return None, None, None
        src = self.latencies if last is None else itertools.islice(
            reversed(self.latencies), int(last))
        a = np.fromiter(src, float)
        return float(np.percentile(a, 50)), float(np.percentile(a, 99)), float(a.max())

    def status(self, t, last=4096):
        """The run's diagnostic values, level and message at wall time ``t`` [s].

        Returns
        -------
        values : dict
            ``cycles``, ``missed_cycles``, ``late_drives``, ``bad_drives``,
            ``late_ticks``, ``rate_hz`` (samples per wall second since the start),
            ``sim_time_s`` [s], ``mode`` and, with data, ``latency_p50_s``,
            ``latency_p99_s``, ``latency_max_s`` [s] of the ``last`` samples.
        level : {'OK', 'WARN'}
            WARN once a sample was missed.
        message : str
        """
        p50, p99, mx = self.latency_stats(last=last)
        elapsed = (t - self.t_start) if self.t_start is not None else 0.0
        values = {"cycles": self.cycles, "missed_cycles": self.missed,
                  "late_drives": self.late, "bad_drives": self.bad_drives,
                  "late_ticks": self.late_ticks,
                  "rate_hz": self.cycles / elapsed if elapsed > 0 else 0.0,
                  "sim_time_s": self.t, "mode": self.mode}
        if p50 is not None:
            values.update(latency_p50_s=p50, latency_p99_s=p99, latency_max_s=mx)
        msg = "running" if self.started and not self.done else (
            "done" if self.done else "waiting for peers")
        if self.missed:
            msg += f"; {self.missed} of {self.cycles} cycles without a timely drive"
        return values, ("OK" if self.missed == 0 else "WARN"), msg
