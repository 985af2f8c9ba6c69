"""Input and output guard of the damping node: bad samples, stale data, drive limits.

Pure logic, no ROS. The damping node asks this class what to do with every OSEM sample
and every drive it computes, so that no input, however bad, produces a crash, a
non-finite drive or a drive beyond the output limit:

* a sample whose stamp cannot be a ROS stamp (non-finite, negative, beyond the 32-bit
  seconds of ``builtin_interfaces/Time``) is dropped (``bad_stamp``);
* a sample whose stamp is not after the last accepted one (out of order or duplicate) is
  dropped (``out_of_order``); with ``sample_rate_hz`` set, so is one stamped less than
  half a period after it (``off_rate``: a burst, or a stream at another rate, would run
  the filters at the wrong rate);
* with ``stamp_window_s`` set, a sample whose stamp is out of step with the node clock
  by more than the window is dropped (``stamp_window``): the offset between the stamp
  clock and the node clock (zero in lockstep, the wall-clock epoch for a simulator whose
  stamps count from its start, a DAQ clock's offset) is learnt from the accepted samples,
  so one wild stamp (far future or far past) is judged against it and cannot move it;
  the learnt offset (and the order) are forgotten when the input goes stale, so a
  poisoned start or a restarted source is taken up again after ``stale_timeout_s``;
* with ``sample_rate_hz`` set, the samples missing between two accepted stamps are
  counted (``input_gap``: whatever lost them, a reader queue overflow included);
* a sample that cannot be read (wrong length, unknown names) or holds non-finite values
  or, with ``osem_range_m`` set, readings beyond that plausibility range (``implausible``)
  is replaced, channel by channel, by the last good reading (zero before the first), so
  the controller's filters see a continuous signal and a drive is still answered for
  that stamp;
* a drive is clipped to ``+-output_limit_n``; a non-finite drive becomes zero and asks
  the node to reset the controller;
* when no sample has been accepted for ``stale_timeout_s`` on the node clock, or for
  ``wall_timeout_s`` on the wall clock (a lockstep simulator that died stops the node
  clock with it), the drive ramps linearly from its last value to zero over
  ``ramp_time_s``; when samples resume, the controller is reset and its output ramps in
  from zero over ``ramp_time_s`` (sample-stamp time).

In normal operation (finite, in-order, in-limit) the guard is the identity, which is
what lets a lockstep ROS run reproduce the offline closed-loop simulator exactly.
"""

import math

import numpy as np

from quad_msgs_tools.messages import all_finite

__all__ = ["DriveGuard", "GuardIssue", "STAMP_LIMIT_S"]


class GuardIssue:
    """Names of the problems the guard reports (also used as diagnostic keys)."""

    BAD_STAMP = "bad_stamp"
    STAMP_WINDOW = "stamp_window"
    OUT_OF_ORDER = "out_of_order"
    OFF_RATE = "off_rate"
    INPUT_GAP = "input_gap"
    MALFORMED = "malformed"
    NONFINITE = "nonfinite_input"
    IMPLAUSIBLE = "implausible_input"
    NONFINITE_OUTPUT = "nonfinite_output"
    CONTROLLER_ERROR = "controller_error"
    SATURATED = "saturated"
    STALE = "stale"
    RESUMED = "resumed"
    ALL = (BAD_STAMP, STAMP_WINDOW, OUT_OF_ORDER, OFF_RATE, INPUT_GAP, MALFORMED, NONFINITE,
           IMPLAUSIBLE, NONFINITE_OUTPUT, CONTROLLER_ERROR, SATURATED, STALE, RESUMED)
    #: Issues for which the sample is dropped (not stepped, nothing answered).
    DROPPED = (BAD_STAMP, STAMP_WINDOW, OUT_OF_ORDER, OFF_RATE)


#: First time a ``builtin_interfaces/Time`` cannot hold [s] (signed 32-bit seconds).
STAMP_LIMIT_S = 2.0**31
#: Weight of each accepted sample in the learnt stamp-to-clock offset: slow, so that
#: jitter averages out, while a drift of the two clocks (ppm) is followed.
_OFFSET_WEIGHT = 0.01


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class DriveGuard:
    """Guard of one damping loop.

    Parameters
    ----------
    n : int
        Number of OSEM / coil channels.
    output_limit_n : float
        Largest allowed coil force magnitude [N], > 0.
    stale_timeout_s : float
        Age of the last accepted sample after which the input counts as stale [s], > 0.
    ramp_time_s : float
        Duration of the ramp to zero when stale and of the ramp in on resumption [s], >= 0.
    sample_rate_hz : float or None
        Nominal rate of the input [Hz]: enables the ``off_rate`` and ``input_gap``
        checks (None: off).
    stamp_window_s : float or None
        Largest step between a sample's stamp and the node clock, against the learnt
        offset [s], > 0 (None: off).
    osem_range_m : float or None
        Plausibility range of a reading: ``|y| <= osem_range_m`` [m], > 0 (None: off).
    wall_timeout_s : float or None
        Input silence on the wall clock after which it counts as stale [s], > 0
        (None: the node clock only).
    """

    def __init__(self, n=6, output_limit_n=1.0, stale_timeout_s=0.5, ramp_time_s=1.0,
                 sample_rate_hz=None, stamp_window_s=None, osem_range_m=None,
                 wall_timeout_s=None):
        self.n = int(n)
        for name, v in (("sample_rate_hz", sample_rate_hz), ("stamp_window_s", stamp_window_s),
                        ("osem_range_m", osem_range_m), ("wall_timeout_s", wall_timeout_s)):
            if v is not None and (not _number(v) or v <= 0):
                raise ValueError(f"{name} must be None or a finite number > 0, got {v!r}")
        self.fs = None if sample_rate_hz is None else float(sample_rate_hz)
        self.stamp_window_s = None if stamp_window_s is None else float(stamp_window_s)
        self.osem_range_m = None if osem_range_m is None else float(osem_range_m)
        self.wall_timeout_s = None if wall_timeout_s is None else float(wall_timeout_s)
        self.configure(output_limit_n=output_limit_n, stale_timeout_s=stale_timeout_s,
                       ramp_time_s=ramp_time_s)
        self.reset()

    @staticmethod
    def check_settings(output_limit_n=None, stale_timeout_s=None, ramp_time_s=None):
        """Return None if the given settings are valid, else the reason (str)."""
        def bad(v):
            return not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v)
        if output_limit_n is not None and (bad(output_limit_n) or output_limit_n <= 0):
            return f"output_limit_n must be a finite number > 0 N, got {output_limit_n!r}"
        if stale_timeout_s is not None and (bad(stale_timeout_s) or stale_timeout_s <= 0):
            return f"stale_timeout_s must be a finite number > 0 s, got {stale_timeout_s!r}"
        if ramp_time_s is not None and (bad(ramp_time_s) or ramp_time_s < 0):
            return f"ramp_time_s must be a finite number >= 0 s, got {ramp_time_s!r}"
        return None

    def configure(self, output_limit_n=None, stale_timeout_s=None, ramp_time_s=None):
        """Change settings; raises ``ValueError`` (and changes nothing) if any is invalid."""
        reason = self.check_settings(output_limit_n, stale_timeout_s, ramp_time_s)
        if reason:
            raise ValueError(reason)
        if output_limit_n is not None:
            self.output_limit_n = float(output_limit_n)
        if stale_timeout_s is not None:
            self.stale_timeout_s = float(stale_timeout_s)
        if ramp_time_s is not None:
            self.ramp_time_s = float(ramp_time_s)

    def reset(self):
        """Forget history and counters."""
        self.last_stamp = None
        self.last_good = np.zeros(self.n)
        self.last_output = np.zeros(self.n)
        self.last_rx = None          # receive time of the last accepted sample [s]
        self.last_rx_wall = None     # the same on the wall clock [s]
        self.offset = None           # learnt node clock - stamp [s] (None: not yet)
        self.stale = False
        self.stale_since = None
        self.stale_since_wall = None
        self.stale_cause = None      # 'node clock' or 'wall clock'
        self._stale_start_output = np.zeros(self.n)
        self._fade_in_start = None   # stamp at which the ramp-in after a resume began
        self.counts = {k: 0 for k in GuardIssue.ALL}

    # ---------------------------------------------------------------- input
    def accept(self, stamp_s, y, now_s, wall_s=None):
        """Decide what the controller gets for one OSEM sample.

        Parameters
        ----------
        stamp_s : float
            Sample time from the message header [s].
        y : array_like of shape (n,), or None
            Readings [m] in channel order; None if the message could not be read.
        now_s : float
            Receive time on the node's clock [s] (stamp window, stale detection).
        wall_s : float, optional
            Receive time on the wall (steady) clock [s] (stale detection with
            ``wall_timeout_s``).

        Returns
        -------
        y_used : numpy.ndarray of shape (n,) or None
            What to feed the controller; None means drop the sample.
        issues : list of str
            :class:`GuardIssue` names that applied (empty when all is well).
        reset_controller : bool
            True when the input resumed after being stale; the node must reset the
            controller before stepping it with ``y_used``.
        """
        drop = self._stamp_issue(stamp_s, now_s)
        if drop is not None:
            self.counts[drop] += 1
            return None, [drop], False
        stamp_s = float(stamp_s)
        issues = []
        gap = 0
        if self.fs is not None and self.last_stamp is not None:
            gap = int(round((stamp_s - self.last_stamp) * self.fs)) - 1
        lim = self.osem_range_m
        if y is not None and not self.stale and gap <= 0:
            # the normal case, decided with two reductions: finite, plausible, right shape
            y = np.asarray(y, dtype=float)
            if y.shape == (self.n,) and all_finite(y) and (lim is None or
                                                           np.abs(y).max() <= lim):
                self.last_good = y.copy()
                self._accepted(stamp_s, now_s, wall_s)
                return y, issues, False
        if gap > 0:
            issues.append(GuardIssue.INPUT_GAP)
            self.counts[GuardIssue.INPUT_GAP] += gap - 1     # + 1 below: one per sample
        if y is None:
            issues.append(GuardIssue.MALFORMED)
            y_used = self.last_good.copy()
        else:
            y = np.asarray(y, dtype=float)
            if y.shape != (self.n,):
                issues.append(GuardIssue.MALFORMED)
                y_used = self.last_good.copy()
            else:
                bad = ~np.isfinite(y)
                if bad.any():
                    issues.append(GuardIssue.NONFINITE)
                wild = np.zeros(self.n, bool) if lim is None else \
                    np.abs(np.where(bad, 0.0, y)) > lim
                if wild.any():
                    issues.append(GuardIssue.IMPLAUSIBLE)
                y_used = np.where(bad | wild, self.last_good, y)
        self.last_good = y_used.copy()
        reset = False
        if self.stale:
            self.stale = False
            self.stale_since = self.stale_since_wall = self.stale_cause = None
            self._fade_in_start = stamp_s
            issues.append(GuardIssue.RESUMED)
            reset = True
        self._accepted(stamp_s, now_s, wall_s)
        for k in issues:
            self.counts[k] += 1
        return y_used, issues, reset

    def implausible_channels(self, y):
        """Indices of the readings of ``y`` beyond ``osem_range_m`` (finite ones only)."""
        if self.osem_range_m is None or y is None:
            return []
        y = np.asarray(y, dtype=float)
        return [int(i) for i in np.flatnonzero(np.isfinite(y) & (np.abs(y) > self.osem_range_m))]

    def _stamp_issue(self, stamp_s, now_s):
        """The GuardIssue for which a sample stamped ``stamp_s`` is dropped, or None."""
        if not _number(stamp_s) or not 0.0 <= stamp_s < STAMP_LIMIT_S:
            return GuardIssue.BAD_STAMP
        if self.stamp_window_s is not None and self.offset is not None and \
                abs((now_s - stamp_s) - self.offset) > self.stamp_window_s:
            return GuardIssue.STAMP_WINDOW
        if self.last_stamp is not None:
            if stamp_s <= self.last_stamp:
                return GuardIssue.OUT_OF_ORDER
            if self.fs is not None and (stamp_s - self.last_stamp) * self.fs < 0.5:
                return GuardIssue.OFF_RATE
        return None

    def _accepted(self, stamp_s, now_s, wall_s):
        self.last_stamp = stamp_s
        self.last_rx = float(now_s)
        self.last_rx_wall = None if wall_s is None else float(wall_s)
        d = float(now_s) - stamp_s
        self.offset = d if self.offset is None else \
            self.offset + _OFFSET_WEIGHT * (d - self.offset)

    # --------------------------------------------------------------- output
    def output(self, u, stamp_s):
        """Make a controller output safe to publish.

        Parameters
        ----------
        u : array_like of shape (n,)
            Coil forces from the controller [N].
        stamp_s : float
            Stamp of the sample this drive answers [s] (times the ramp-in).

        Returns
        -------
        u_out : numpy.ndarray of shape (n,)
            Finite, within ``+-output_limit_n``.
        issues : list of str
        reset_controller : bool
            True when the controller produced a non-finite value and must be reset.
        """
        issues = []
        u = np.asarray(u, dtype=float)
        if self._fade_in_start is None and u.shape == (self.n,) and \
                np.abs(u).max() <= self.output_limit_n:
            # the normal case: finite (a NaN fails the comparison), in limits, no ramp-in
            self.last_output = u.copy()
            return u, issues, False
        reset = False
        if u.shape != (self.n,) or not np.all(np.isfinite(u)):
            issues.append(GuardIssue.NONFINITE_OUTPUT)
            u = np.zeros(self.n)
            reset = True
        if self._fade_in_start is not None:
            f = self._ramp_fraction(stamp_s - self._fade_in_start)
            if f >= 1.0:
                self._fade_in_start = None
            else:
                u = u * f
        lim = self.output_limit_n
        if np.any(np.abs(u) > lim):
            issues.append(GuardIssue.SATURATED)
            u = np.clip(u, -lim, lim)
        for k in issues:
            self.counts[k] += 1
        self.last_output = u.copy()
        return u, issues, reset

    # ---------------------------------------------------------------- stale
    def check_stale(self, now_s, wall_s=None):
        """Called periodically: the drive to publish while the input is stale.

        Parameters
        ----------
        now_s : float
            Current time on the node's clock [s].
        wall_s : float, optional
            Current time on the wall (steady) clock [s], judged with ``wall_timeout_s``.

        Returns
        -------
        numpy.ndarray of shape (n,) or None
            The ramped-down drive [N] while stale (zeros once the ramp is over); None
            when the input is fresh or no sample has ever arrived.
        """
        if self.last_rx is None:
            return None
        wall_age = self.wall_age(wall_s)
        if not self.stale:
            # the ramp runs from when the timeout expired, on the clock that noticed
            if now_s - self.last_rx > self.stale_timeout_s:
                self.stale_cause = "node clock"
                self.stale_since = self.last_rx + self.stale_timeout_s
                self.stale_since_wall = None if wall_s is None else float(wall_s)
            elif self.wall_timeout_s is not None and wall_age > self.wall_timeout_s:
                self.stale_cause = "wall clock"
                self.stale_since = float(now_s)
                self.stale_since_wall = self.last_rx_wall + self.wall_timeout_s
            else:
                return None
            self.stale = True
            self._stale_start_output = self.last_output.copy()
            self._fade_in_start = None
            # what the stamps said is forgotten: a restarted or re-anchored source (or
            # one whose first stamp was wild) is taken up again when samples resume
            self.offset = None
            self.last_stamp = None
            self.counts[GuardIssue.STALE] += 1
        elapsed = now_s - self.stale_since
        if wall_s is not None and self.stale_since_wall is not None:
            elapsed = max(elapsed, wall_s - self.stale_since_wall)
        f = 1.0 - self._ramp_fraction(elapsed)
        u = self._stale_start_output * max(f, 0.0)
        self.last_output = u.copy()
        return u

    def wall_age(self, wall_s):
        """Wall-clock seconds since the last accepted sample (-inf if unknown)."""
        if wall_s is None or self.last_rx_wall is None:
            return -math.inf
        return float(wall_s) - self.last_rx_wall

    def age(self, now_s):
        """Seconds since the last accepted sample (inf if none)."""
        return math.inf if self.last_rx is None else now_s - self.last_rx

    def _ramp_fraction(self, dt):
        if self.ramp_time_s <= 0:
            return 1.0
        return min(max(dt / self.ramp_time_s, 0.0), 1.0)
