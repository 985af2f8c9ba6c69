"""Six-channel filter bank between a sensing matrix and an actuation matrix.

Signal flow of one sample (what a LIGO front end does for the top-mass damping)::

    y (6,) OSEM [m] --S--> u (6,) Euler [m, rad] --six SISO filters--> v (6,)
        --x per-channel gain (ramped)--> clip to per-channel limit --> e (6,) [N, N m]
        --A--> coil forces (6,) [N], clipped to the coil limit

The six SISO filters are realised together as one block-diagonal discrete state space
whose state is the stacked direct-form-II-transposed state of every second-order
section (:meth:`quad_damping.control.filters.SosFilter.ss_matrices`), so a single
matrix-vector product advances all channels; this is what keeps the per-sample cost of
a bank with 12 sections per channel near 10 us in Python.

Bumpless changes: gains (and on/off, which ramps the gain to or from zero) move linearly
over ``ramp_time_s``; replacing a channel's filter cross-fades the old filter's output
into the new one's over ``ramp_time_s`` with both running, the new one starting from a
reset state or from the old state (``carry_state=True``, same section count only).

Non-finite input: an OSEM reading that is NaN or inf marks every Euler channel that uses
it (non-zero sensing-matrix element) as faulty for that sample; a faulty channel holds
its last good output, its filter state is not advanced, and it recovers on the next good
sample. ``faults`` reports which channels held.
"""

import math

import numpy as np
import scipy.signal as sig

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.messages import all_finite

from quad_damping.control.filters import SosFilter

__all__ = ["FilterBank", "BankError"]


class BankError(ValueError):
    """Invalid bank configuration or input (with the reason)."""


def _as_matrix(m, what):
    if m is None:
        return np.eye(6)
    a = np.asarray(m, dtype=float)
    if a.shape != (6, 6):
        raise BankError(f"{what} must be a 6 x 6 matrix, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise BankError(f"{what} has non-finite elements")
    return a


def _as_vector(v, what, default, allow_inf=False, positive=False):
    if v is None:
        v = default
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        a = np.full(6, float(a))
    if a.shape != (6,):
        raise BankError(f"{what} must be a scalar or have 6 elements (L, T, V, R, P, Y), got shape {a.shape}")
    if np.any(np.isnan(a)) or (not allow_inf and not np.all(np.isfinite(a))):
        raise BankError(f"{what} must be finite, got {a.tolist()}")
    if positive and np.any(a <= 0):
        raise BankError(f"{what} must be > 0, got {a.tolist()}")
    return a.copy()


class _Core:
    """Block-diagonal state space of six SOS filters; state = stacked DF2T states."""

    def __init__(self, filters):
        self.filters = list(filters)
        blocks = [f.ss_matrices() for f in self.filters]
        n = [len(b[1]) for b in blocks]
        N = int(sum(n))
        self.N = N
        self.offsets = np.cumsum([0] + n)
        M = np.zeros((N + 6, N + 6))
        chan = np.zeros(N, dtype=int)
        for i, (A, B, C, D) in enumerate(blocks):
            a, b = self.offsets[i], self.offsets[i + 1]
            M[a:b, a:b] = A
            M[a:b, N + i] = B
            M[N + i, a:b] = C
            M[N + i, N + i] = D
            chan[a:b] = i
        self.M = M
        self.chan = chan
        # v = [z; u]; M @ v = [z_next; y]
        self.v = np.zeros(N + 6)

    def reset(self, channels=None):
        if channels is None:
            self.v[:] = 0.0
        else:
            for i in channels:
                self.v[self.offsets[i]:self.offsets[i + 1]] = 0.0

    def state(self, i):
        return self.v[self.offsets[i]:self.offsets[i + 1]].reshape(-1, 2).copy()

    def set_state(self, i, zi):
        self.v[self.offsets[i]:self.offsets[i + 1]] = np.asarray(zi, float).ravel()

    def step(self, u):
        N = self.N
        self.v[N:] = u
        w = self.M @ self.v
        self.v[:N] = w[:N]
        return w[N:]

    def step_masked(self, u, bad):
        """Step with channels ``bad`` (6,) bool frozen (state kept, output undefined)."""
        N = self.N
        self.v[N:] = np.where(bad, 0.0, u)
        w = self.M @ self.v
        keep = bad[self.chan]
        self.v[:N] = np.where(keep, self.v[:N], w[:N])
        return w[N:]


class FilterBank:
    """Six SISO filter channels (L, T, V, R, P, Y) between sensing and actuation matrices.

    Parameters
    ----------
    filters : sequence of 6 SosFilter
        One discrete filter per Euler DOF, in ``DOFS`` order, all at sample rate ``fs``.
    fs : float
        Sample rate [Hz].
    sensing : array_like (6, 6), optional
        OSEM readings -> Euler displacements (identity if None).
    actuation : array_like (6, 6), optional
        Euler forces/torques -> coil forces (identity if None).
    gains : float or (6,), optional
        Per-channel gain applied after the filter (default 1).
    enabled : bool or (6,), optional
        Channel on/off (default all on).
    channel_limit : float or (6,), optional
        Limit of each channel's Euler output [N, N m] (default inf).
    output_limit : float or (6,), optional
        Limit of each coil force [N] (default inf); exceeding it clips and sets
        ``saturated``.
    ramp_time_s : float
        Default duration of gain ramps and filter cross-fades [s] (>= 0).

    Attributes
    ----------
    euler_input : (6,) last Euler-basis sensor signal [m, rad] (NaN where faulty)
    euler_output : (6,) last Euler-basis drive [N, N m]
    coil_output : (6,) last coil forces [N]
    faults : (6,) bool, channels that held their output at the last sample
    saturated : (6,) bool, coils clipped at the last sample
    fault_count : (6,) int, samples held since construction or reset
    """

    def __init__(self, filters, fs, sensing=None, actuation=None, gains=1.0, enabled=True,
                 channel_limit=math.inf, output_limit=math.inf, ramp_time_s=0.0):
        self.fs = float(fs)
        if not (math.isfinite(self.fs) and self.fs > 0):
            raise BankError(f"fs must be a positive number, got {fs!r}")
        filters = list(filters)
        if len(filters) != 6:
            raise BankError(f"need 6 filters (L, T, V, R, P, Y), got {len(filters)}")
        for d, f in zip(DOFS, filters):
            if not isinstance(f, SosFilter):
                raise BankError(f"filter for {d} must be a SosFilter, got {type(f).__name__}")
            if abs(f.fs - self.fs) > 1e-9 * self.fs:
                raise BankError(f"filter for {d} is designed for fs = {f.fs} Hz, bank runs at {self.fs} Hz")
        self.sensing = _as_matrix(sensing, "sensing matrix")
        self.actuation = _as_matrix(actuation, "actuation matrix")
        self._uses = np.abs(self.sensing) > 0.0          # (6 Euler, 6 OSEM)
        self._core = _Core(filters)
        self._fade_core = None       # old core during a filter cross-fade
        self._fade_w = np.ones(6)    # weight of the new core per channel
        self._fade_step = np.zeros(6)
        self._fade_left = 0
        self.ramp_time_s = self._check_ramp(ramp_time_s)
        gains = _as_vector(gains, "gains", 1.0)
        en = np.asarray(enabled, dtype=bool)
        en = np.full(6, bool(en)) if en.ndim == 0 else en
        if en.shape != (6,):
            raise BankError(f"enabled must be a bool or 6 bools, got shape {en.shape}")
        self._gain = gains
        self._enabled = en.copy()
        self._mult = np.where(en, gains, 0.0)    # the gain actually applied now
        self._mult_target = self._mult.copy()
        self._mult_step = np.zeros(6)
        self._mult_left = 0
        self.channel_limit = _as_vector(channel_limit, "channel_limit", math.inf, allow_inf=True, positive=True)
        self.output_limit = _as_vector(output_limit, "output_limit", math.inf, allow_inf=True, positive=True)
        self._clip_chan = bool(np.any(np.isfinite(self.channel_limit)))
        self._clip_out = bool(np.any(np.isfinite(self.output_limit)))
        self._last_good = np.zeros(6)
        self.euler_input = np.zeros(6)
        self.euler_output = np.zeros(6)
        self.coil_output = np.zeros(6)
        self.faults = np.zeros(6, dtype=bool)
        self._faulted = False       # faults may have a True (saves a reduction per sample)
        self.saturated = np.zeros(6, dtype=bool)
        self.fault_count = np.zeros(6, dtype=int)

    # ------------------------------------------------------------------ configuration
    @staticmethod
    def _check_ramp(t):
        t = float(t)
        if not (math.isfinite(t) and t >= 0.0):
            raise BankError(f"ramp time must be a finite number >= 0 s, got {t!r}")
        return t

    def _n_ramp(self, ramp_time_s):
        t = self.ramp_time_s if ramp_time_s is None else self._check_ramp(ramp_time_s)
        return int(round(t * self.fs))

    @property
    def filters(self):
        """The six current SosFilter objects (their own state is not the bank's state)."""
        return list(self._core.filters)

    @property
    def gains(self):
        """Target per-channel gains (6,)."""
        return self._gain.copy()

    @property
    def enabled(self):
        """Per-channel on/off (6,) bool."""
        return self._enabled.copy()

    @property
    def applied_gains(self):
        """Gains applied at the next sample, including ramps and on/off (6,)."""
        return self._mult.copy()

    @property
    def ramping(self):
        """True while a gain ramp or a filter cross-fade is in progress."""
        return self._mult_left > 0 or self._fade_left > 0

    def _index(self, dof):
        if isinstance(dof, str):
            if dof not in DOFS:
                raise BankError(f"unknown DOF {dof!r}; valid: {', '.join(DOFS)}")
            return DOFS.index(dof)
        i = int(dof)
        if not 0 <= i < 6:
            raise BankError(f"channel index must be 0..5, got {dof!r}")
        return i

    def _start_gain_ramp(self, ramp_time_s):
        target = np.where(self._enabled, self._gain, 0.0)
        n = self._n_ramp(ramp_time_s)
        if n <= 0:
            self._mult = target.copy()
            self._mult_left = 0
            self._mult_step[:] = 0.0
        else:
            self._mult_step = (target - self._mult) / n
            self._mult_left = n
        self._mult_target = target

    def set_gains(self, gains, ramp_time_s=None):
        """Ramp all six gains to new values over ``ramp_time_s`` (default: the bank's).

        Parameters
        ----------
        gains : float or (6,)
            New gains; validated before anything changes.
        """
        g = _as_vector(gains, "gains", 1.0)
        self._gain = g
        self._start_gain_ramp(ramp_time_s)

    def set_gain(self, dof, gain, ramp_time_s=None):
        """Ramp one channel's gain (``dof`` a name 'L'... or index 0..5)."""
        i = self._index(dof)
        g = float(gain)
        if not math.isfinite(g):
            raise BankError(f"gain for {DOFS[i]} must be finite, got {gain!r}")
        new = self._gain.copy()
        new[i] = g
        self._gain = new
        self._start_gain_ramp(ramp_time_s)

    def set_enabled(self, dof, on, ramp_time_s=None):
        """Switch a channel on or off, ramping its gain from or to zero."""
        i = self._index(dof)
        self._enabled[i] = bool(on)
        self._start_gain_ramp(ramp_time_s)

    def set_filter(self, dof, new_filter, carry_state=False, ramp_time_s=None):
        """Replace one channel's filter, cross-fading old into new over ``ramp_time_s``.

        Parameters
        ----------
        dof : str or int
        new_filter : SosFilter
            At the bank's sample rate.
        carry_state : bool
            Start the new filter from the old one's state (requires the same number of
            sections); otherwise from zero.
        """
        self.set_filters({dof: new_filter}, carry_state=carry_state, ramp_time_s=ramp_time_s)

    def set_filters(self, mapping, carry_state=False, ramp_time_s=None):
        """Replace several channels' filters at once (``{dof: SosFilter}``); see :meth:`set_filter`."""
        idx = {}
        for dof, f in mapping.items():
            i = self._index(dof)
            if not isinstance(f, SosFilter):
                raise BankError(f"filter for {DOFS[i]} must be a SosFilter, got {type(f).__name__}")
            if abs(f.fs - self.fs) > 1e-9 * self.fs:
                raise BankError(f"filter for {DOFS[i]} is designed for fs = {f.fs} Hz, bank runs at {self.fs} Hz")
            if carry_state and f.n_sections != self._core.filters[i].n_sections:
                raise BankError(
                    f"cannot carry the state of {DOFS[i]}: old filter has "
                    f"{self._core.filters[i].n_sections} sections, new has {f.n_sections}")
            idx[i] = f
        if not idx:
            return
        old = self._core
        filters = list(old.filters)
        for i, f in idx.items():
            filters[i] = f
        new = _Core(filters)
        for i in range(6):
            if i not in idx or carry_state:
                new.set_state(i, old.state(i))
        n = self._n_ramp(ramp_time_s)
        if n > 0:
            if self._fade_core is not None:
                # a fade already running: finish it now (old-old output is dropped at
                # its current weight) to keep only two cores alive
                self._fade_w[:] = 1.0
            self._fade_core = old
            w = np.ones(6)
            st = np.zeros(6)
            for i in idx:
                w[i] = 0.0
                st[i] = 1.0 / n
            self._fade_w = w
            self._fade_step = st
            self._fade_left = n
        else:
            self._fade_core = None
            self._fade_left = 0
        self._core = new

    def reset(self):
        """Zero all filter states, outputs and fault flags; finish ramps at their targets."""
        self._core.reset()
        self._fade_core = None
        self._fade_left = 0
        self._fade_w = np.ones(6)
        self._mult = np.where(self._enabled, self._gain, 0.0)
        self._mult_target = self._mult.copy()
        self._mult_left = 0
        self._last_good[:] = 0.0
        self.euler_input[:] = 0.0
        self.euler_output[:] = 0.0
        self.coil_output[:] = 0.0
        self.faults[:] = False
        self.saturated[:] = False
        self.fault_count[:] = 0

    def channel_state(self, dof):
        """DF2T state of one channel, (n_sections, 2)."""
        return self._core.state(self._index(dof))

    def set_channel_state(self, dof, zi):
        """Set the DF2T state of one channel (``dof`` name or index), (n_sections, 2)."""
        i = self._index(dof)
        zi = np.asarray(zi, float)
        if zi.size != self._core.offsets[i + 1] - self._core.offsets[i] or not np.all(np.isfinite(zi)):
            raise BankError(f"channel {DOFS[i]}: state must be {self._core.filters[i].n_sections}"
                            f" x 2 finite numbers, got shape {zi.shape}")
        self._core.set_state(i, zi)

    def state_space(self):
        """The six filters as one discrete state space (before gains and matrices).

        Returns
        -------
        A, B, C, D : numpy.ndarray
            ``z[k+1] = A z[k] + B u[k]``, ``v[k] = C z[k] + D u[k]`` with ``u`` the
            Euler input (6,) and ``v`` the unit-gain filter outputs (6,): the arithmetic
            :meth:`step` runs, block diagonal by channel. Shapes (N, N), (N, 6), (6, N),
            (6, 6) with N the total state size.
        """
        N, M = self._core.N, self._core.M
        return (M[:N, :N].copy(), M[:N, N:].copy(), M[N:, :N].copy(), M[N:, N:].copy())

    # --------------------------------------------------------------------- processing
    def step(self, y):
        """Process one sample.

        Parameters
        ----------
        y : array_like, shape (6,)
            OSEM readings [m] in ``F1..SD`` order (non-finite values allowed: see the
            module docstring).

        Returns
        -------
        numpy.ndarray, shape (6,)
            Coil forces [N] (a new array).
        """
        y = np.asarray(y, dtype=float)
        if y.shape != (6,):
            raise BankError(f"input must have 6 OSEM readings, got shape {y.shape}")
        if all_finite(y):
            u = self.sensing @ y
            v = self._core.step(u)
            if self._fade_core is not None:
                v = self._fade(v, self._fade_core.step(u))
            bad = None
        else:
            finite = np.isfinite(y)
            bad = (self._uses & ~finite[None, :]).any(axis=1)
            u = self.sensing @ np.where(finite, y, 0.0)
            u[bad] = np.nan
            v = self._core.step_masked(u, bad)
            if self._fade_core is not None:
                v = self._fade(v, self._fade_core.step_masked(u, bad))
        self.euler_input = u
        if self._mult_left > 0:
            self._mult = self._mult + self._mult_step
            self._mult_left -= 1
            if self._mult_left == 0:
                self._mult = self._mult_target.copy()
        e = self._mult * v
        if self._clip_chan:
            e = np.clip(e, -self.channel_limit, self.channel_limit)
        if bad is not None:
            e = np.where(bad, self._last_good, e)
            self.faults = bad
            self._faulted = True
            self.fault_count += bad
        elif self._faulted:
            self.faults = np.zeros(6, dtype=bool)
            self._faulted = False
        self._last_good = e
        self.euler_output = e
        c = self.actuation @ e
        if self._clip_out:
            sat = np.abs(c) > self.output_limit
            if sat.any():
                c = np.clip(c, -self.output_limit, self.output_limit)
            self.saturated = sat
        self.coil_output = c
        return c

    def _fade(self, v_new, v_old):
        w = self._fade_w
        out = w * v_new + (1.0 - w) * v_old
        self._fade_left -= 1
        if self._fade_left <= 0:
            self._fade_core = None
            self._fade_w = np.ones(6)
        else:
            self._fade_w = np.minimum(w + self._fade_step, 1.0)
        return out

    def block(self, Y):
        """Process a block, giving the same numbers as ``len(Y)`` calls of :meth:`step`.

        When the block is all finite and no ramp is running, the filters run through
        ``scipy.signal.sosfilt`` (agreement with :meth:`step` to rounding, ~1e-12
        relative); otherwise the samples are stepped one by one.

        Parameters
        ----------
        Y : array_like, shape (k, 6)
            OSEM readings [m].

        Returns
        -------
        numpy.ndarray, shape (k, 6)
            Coil forces [N].
        """
        Y = np.asarray(Y, dtype=float)
        if Y.ndim != 2 or Y.shape[1] != 6:
            raise BankError(f"block input must have shape (k, 6), got {Y.shape}")
        if len(Y) == 0:
            return np.zeros((0, 6))
        if self.ramping or not np.all(np.isfinite(Y)):
            return np.array([self.step(y) for y in Y])
        U = Y @ self.sensing.T
        V = np.empty_like(U)
        for i, f in enumerate(self._core.filters):
            zi = self._core.state(i)
            V[:, i], zf = sig.sosfilt(f.sos, U[:, i], zi=zi)
            self._core.set_state(i, zf)
        E = V * self._mult
        if self._clip_chan:
            E = np.clip(E, -self.channel_limit, self.channel_limit)
        C = E @ self.actuation.T
        sat = np.zeros_like(C, dtype=bool)
        if self._clip_out:
            sat = np.abs(C) > self.output_limit
            C = np.clip(C, -self.output_limit, self.output_limit)
        self.euler_input = U[-1].copy()
        self.euler_output = E[-1].copy()
        self._last_good = E[-1].copy()
        self.coil_output = C[-1].copy()
        self.saturated = sat[-1].copy()
        self.faults = np.zeros(6, dtype=bool)
        return C
