"""Input and output guard of the damping node: bad samples, stale data, drive limits.

Pure logic, no ROS. The damping node asks this class what to do with every OSEM sample
and every drive it computes, so that no input, however bad, produces a crash, a
non-finite drive or a drive beyond the output limit:

* a sample whose stamp is not after the last accepted one (out of order or duplicate) is
  dropped: the controller is not stepped and nothing is published for it;
* a sample that cannot be read (wrong length, unknown names) or holds non-finite values
  is replaced, channel by channel, by the last good reading (zero before the first), so
  the controller's filters see a continuous signal and a drive is still answered for
  that stamp;
* a drive is clipped to ``+-output_limit_n``; a non-finite drive becomes zero and asks
  the node to reset the controller;
* when no sample has arrived for ``stale_timeout_s`` the drive ramps linearly from its
  last value to zero over ``ramp_time_s``; when samples resume, the controller is reset
  and its output ramps in from zero over ``ramp_time_s`` (sample-stamp time).

In normal operation (finite, in-order, in-limit) the guard is the identity, which is
what lets a lockstep ROS run reproduce the offline closed-loop simulator exactly.
"""

import math

import numpy as np

from quad_msgs_tools.messages import all_finite

__all__ = ["DriveGuard", "GuardIssue"]


class GuardIssue:
    """Names of the problems the guard reports (also used as diagnostic keys)."""

    OUT_OF_ORDER = "out_of_order"
    MALFORMED = "malformed"
    NONFINITE = "nonfinite_input"
    NONFINITE_OUTPUT = "nonfinite_output"
    SATURATED = "saturated"
    STALE = "stale"
    RESUMED = "resumed"
    ALL = (OUT_OF_ORDER, MALFORMED, NONFINITE, NONFINITE_OUTPUT, SATURATED, STALE, RESUMED)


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
    """

    def __init__(self, n=6, output_limit_n=1.0, stale_timeout_s=0.5, ramp_time_s=1.0):
        self.n = int(n)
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
        self.stale = False
        self.stale_since = None
        self._stale_start_output = np.zeros(self.n)
        self._fade_in_start = None   # stamp at which the ramp-in after a resume began
        self.counts = {k: 0 for k in GuardIssue.ALL}

    # ---------------------------------------------------------------- input
    def accept(self, stamp_s, y, now_s):
        """Decide what the controller gets for one OSEM sample.

        Parameters
        ----------
        stamp_s : float
            Sample time from the message header [s].
        y : array_like of shape (n,), or None
            Readings [m] in channel order; None if the message could not be read.
        now_s : float
            Receive time on the node's clock [s] (for stale detection).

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
        issues = []
        if not isinstance(stamp_s, (int, float)) or not math.isfinite(stamp_s) or \
                (self.last_stamp is not None and stamp_s <= self.last_stamp):
            self.counts[GuardIssue.OUT_OF_ORDER] += 1
            return None, [GuardIssue.OUT_OF_ORDER], False
        if y is not None and not self.stale:
            # the normal case, decided with one reduction: finite, right shape, fresh
            y = np.asarray(y, dtype=float)
            if y.shape == (self.n,) and all_finite(y):
                y_used = y.copy()
                self.last_good = y.copy()
                self.last_stamp = float(stamp_s)
                self.last_rx = float(now_s)
                return y_used, issues, False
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
                    y_used = np.where(bad, self.last_good, y)
                else:
                    y_used = y.copy()
        self.last_good = y_used.copy()
        self.last_stamp = float(stamp_s)
        self.last_rx = float(now_s)
        reset = False
        if self.stale:
            self.stale = False
            self.stale_since = None
            self._fade_in_start = float(stamp_s)
            issues.append(GuardIssue.RESUMED)
            reset = True
        for k in issues:
            self.counts[k] += 1
        return y_used, issues, reset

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
    def check_stale(self, now_s):
        """Called periodically: the drive to publish while the input is stale.

        Parameters
        ----------
        now_s : float
            Current time on the node's clock [s].

        Returns
        -------
        numpy.ndarray of shape (n,) or None
            The ramped-down drive [N] while stale (zeros once the ramp is over); None
            when the input is fresh or no sample has ever arrived.
        """
        if self.last_rx is None:
            return None
        age = now_s - self.last_rx
        if not self.stale:
            if age <= self.stale_timeout_s:
                return None
            self.stale = True
            self.stale_since = self.last_rx + self.stale_timeout_s
            self._stale_start_output = self.last_output.copy()
            self._fade_in_start = None
            self.counts[GuardIssue.STALE] += 1
        f = 1.0 - self._ramp_fraction(now_s - self.stale_since)
        u = self._stale_start_output * max(f, 0.0)
        self.last_output = u.copy()
        return u

    def age(self, now_s):
        """Seconds since the last accepted sample (inf if none)."""
        return math.inf if self.last_rx is None else now_s - self.last_rx

    def _ramp_fraction(self, dt):
        if self.ramp_time_s <= 0:
            return 1.0
        return min(max(dt / self.ramp_time_s, 0.0), 1.0)
