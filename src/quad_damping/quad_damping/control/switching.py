"""Bumpless switching between damping laws and gain states.

:class:`LawSwitcher` is the single object the damping node calls per sample. It owns
the active controller and, during a switch, the outgoing one: both run on every sample
of the ramp and their coil forces are cross-faded linearly,
``u = (1 - a) u_old + a u_new`` with ``a`` rising from ``1/n`` to 1 over
``n = round(ramp_time_s * fs)`` samples, so the drive changes by at most the
difference of the two laws' outputs divided by ``n`` per sample (no step). A gain-state
change of the active law ramps its gains inside the law's filter bank (also linear).
``ramp_time_s = 0`` switches at once.

The incoming law's filters start from zero (``new_state='reset'``) or from their steady
state for the current Euler input (``new_state='steady'``, the default, which avoids a
start-up transient when the OSEM readings carry a DC offset), and the incoming law runs
in the shadow for a pre-roll (default: one ramp time) before the cross-fade starts, so
what remains of its start-up transient has died out before it reaches the drive. Switching back to a law that was
active before builds it afresh (no stale state).

**Laws with an internal model** (the modal and hybrid laws: they have
``observe_applied``) assume their own output is applied. In the shadow (pre-roll, the
fade) it is not, and the modal law's own loop -- estimator, damping filters, its force
fed back to the estimator -- is unstable by itself (+0.93 /s for the quad), so a shadow
told its own force runs away to the coil limit within a pre-roll. The switcher therefore
tells every such law, on every sample of a switch, the Euler force actually applied
(``observe_applied``); its state then converges at its observer's rate. That rate is
slow (6.3 s for the quad's slowest estimator pole), so the switcher also keeps the last
``history_s`` of OSEM readings and applied Euler forces, and a law with ``warm_start``
replays them when it is switched in (the tail it needs, ``warm_start_time_s``): it
starts the pre-roll with the state of a copy that has watched the loop all along.
Both are deterministic functions of the samples seen.
"""

import math

import numpy as np

from quad_damping.control.gain_states import gain_state_multipliers
from quad_damping.control.law import ControllerError
from quad_damping.control.registry import make_controller

__all__ = ["LawSwitcher", "SwitchError"]


class SwitchError(ValueError):
    """A switch request that cannot be honoured (with the reason); nothing changed."""


class _FrozenMix:
    """Outgoing signal of an interrupted cross-fade: ``a u_new + (1 - a) u_old``, a fixed."""

    def __init__(self, old, new, a):
        self.old, self.new, self.a = old, new, float(a)
        self.euler_output = np.zeros(6)

    def step(self, y):
        u = self.a * self.new.step(y) + (1.0 - self.a) * self.old.step(y)
        self.euler_output = self.a * self.new.euler_output + (1.0 - self.a) * self.old.euler_output
        return u

    def observe_applied(self, u_euler):
        _observe(self.new, u_euler)
        _observe(self.old, u_euler)
        self.euler_output = np.array(u_euler, float)

    @property
    def euler_input(self):
        return self.new.euler_input

    @property
    def saturated(self):
        return self.new.saturated | self.old.saturated

    @property
    def faults(self):
        return self.new.faults | self.old.faults


def _observe(law, u_euler):
    """Tell ``law`` the Euler force applied at the last sample, if it has a model."""
    f = getattr(law, "observe_applied", None)
    if f is not None:
        f(u_euler)


class _History:
    """Ring buffer of the last ``n`` samples: OSEM readings and applied Euler forces."""

    def __init__(self, n, data=None):
        self.y, self.u = np.zeros((n, 6)), np.zeros((n, 6))
        self.n, self.count, self.next = n, 0, 0
        if data is not None:
            self.load(*data)

    def load(self, Y, U):
        Y, U = np.asarray(Y, float), np.asarray(U, float)
        k = min(len(Y), self.n)
        self.count, self.next = 0, 0
        if k:
            self.y[:k], self.u[:k] = Y[len(Y) - k:], U[len(U) - k:]
            self.count, self.next = k, k % self.n

    def add(self, y, u):
        if self.n:
            self.y[self.next], self.u[self.next] = y, u
            self.next = (self.next + 1) % self.n
            self.count = min(self.count + 1, self.n)

    def amend(self, u):
        """The last sample's applied force was ``u`` (not the one recorded)."""
        if self.count:
            self.u[self.next - 1] = u

    def clear(self):
        self.count, self.next = 0, 0

    def data(self):
        """(Y, U), oldest first, copies."""
        i = (np.arange(self.count) + self.next - self.count) % max(self.n, 1)
        return self.y[i], self.u[i]


class LawSwitcher:
    """Cross-fading holder of the active damping law.

    Parameters
    ----------
    factory : callable or dict
        ``factory(name, gain_state) -> Controller``, or a dict ``{name: Controller}``
        of prebuilt laws (gain states are then applied with ``set_gain_state``).
        Default: :func:`quad_damping.control.registry.make_controller` at ``fs``.
    fs : float
        Sample rate [Hz].
    ramp_time_s : float
        Default cross-fade / gain-ramp duration [s] (>= 0).
    law : str
        Initial law.
    gain_state : str
        Initial gain state.
    new_state : {'reset', 'steady'}
        Default start of an incoming law's filters.
    preroll_s : float, optional
        Time the incoming law runs in the shadow before the cross-fade starts [s]
        (default: the ramp time of the switch; 0 for none).
    history_s : float
        OSEM readings and applied Euler forces kept for an incoming law's warm start [s]
        (0: none). The default, 50 s, covers the quad modal law's 44 s
        (``warm_start_time_s``: 7 time constants of its slowest estimator pole).
    history : tuple of two (k, 6) arrays, optional
        Initial history ``(Y, U)``, oldest first (a bundle swap's fader starts with the
        running stack's).

    Attributes
    ----------
    law, gain_state : str
        The active (target) law and gain state.
    """

    def __init__(self, factory=None, fs=256.0, ramp_time_s=5.0, law="off", gain_state="safe",
                 new_state="steady", preroll_s=None, history_s=50.0, history=None,
                 **make_kwargs):
        self.fs = float(fs)
        if not (math.isfinite(self.fs) and self.fs > 0):
            raise SwitchError(f"fs must be a positive sample rate [Hz], got {fs!r}")
        self.ramp_time_s = self._check_ramp(ramp_time_s)
        self.preroll_s = None if preroll_s is None else self._check_ramp(preroll_s)
        self.history_s = self._check_ramp(history_s)
        self._hist = _History(int(round(self.history_s * self.fs)), history)
        self._check_new_state(new_state)
        self.new_state = new_state
        if factory is None:
            def factory(name, gs, _kw=make_kwargs):
                return make_controller(name, self.fs, gain_state=gs, **_kw)
        self._factory = factory
        self.law = None
        self.gain_state = gain_state
        self._active = self._build(law, gain_state)
        self.law = law
        self._old = None
        self._a = 1.0
        self._da = 0.0
        self._left = 0
        self._pre = 0
        self.drive = np.zeros(6)
        self.switch_count = 0

    # ---------------------------------------------------------------- helpers
    @staticmethod
    def _check_ramp(t):
        try:
            t = float(t)
        except (TypeError, ValueError):
            raise SwitchError(f"ramp time must be a number of seconds, got {t!r}") from None
        if not (math.isfinite(t) and t >= 0.0):
            raise SwitchError(f"ramp time must be finite and >= 0 s, got {t!r}")
        return t

    @staticmethod
    def _check_new_state(s):
        if s not in ("reset", "steady"):
            raise SwitchError(f"new_state must be 'reset' or 'steady', got {s!r}")

    def _build(self, name, gain_state):
        if isinstance(self._factory, dict):
            if name not in self._factory:
                raise SwitchError(f"unknown law {name!r}; available: {', '.join(self._factory)}")
            c = self._factory[name]
            try:
                c.set_gain_state(gain_state, ramp_time_s=0.0)
            except ControllerError as exc:
                raise SwitchError(str(exc)) from None
            c.reset()
            return c
        try:
            return self._factory(name, gain_state)
        except ControllerError as exc:
            raise SwitchError(str(exc)) from None

    # ---------------------------------------------------------------- state
    @property
    def active(self):
        """The active (incoming, during a ramp) Controller."""
        return self._active

    @property
    def ramping(self):
        """True while a law cross-fade or a gain ramp is in progress."""
        return self._left > 0 or self._pre > 0 or bool(self._active.ramping)

    @property
    def fade(self):
        """Weight of the active law in the output (1 outside a cross-fade)."""
        return self._a

    @property
    def euler_output(self):
        """Cross-faded Euler force/torque (6,) [N, N m] of the last sample."""
        if self._old is None:
            return self._active.euler_output
        return self._last_euler

    @property
    def saturated(self):
        """(6,) bool: coils clipped by the active (or outgoing) law at the last sample."""
        s = self._active.saturated
        return s if self._old is None else (s | self._old.saturated)

    @property
    def faults(self):
        """(6,) bool: channels holding their output (non-finite input) at the last sample."""
        f = self._active.faults
        return f if self._old is None else (f | self._old.faults)

    # ---------------------------------------------------------------- history
    def history(self):
        """``(Y, U)``: the kept OSEM readings [m] and applied Euler forces [N, N m],
        (k, 6) each, oldest first (copies)."""
        return self._hist.data()

    def observe_applied(self, u_euler):
        """The Euler force applied at the last sample was ``u_euler`` (6,), not this
        switcher's output (it runs in the shadow of another, e.g. in a bundle swap): the
        history is corrected and every law with a model is told."""
        u = np.array(u_euler, float)
        self._hist.amend(u)
        _observe(self._active, u)
        if self._old is not None:
            _observe(self._old, u)
            self._last_euler = u

    def warm_start(self, Y, U):
        """Take ``(Y, U)`` as the history and warm-start the active law on it (for a
        switcher that is itself switched in, as a bundle swap's incoming stack)."""
        self._hist.load(Y, U)
        self._warm(self._active)

    def _warm(self, law):
        f = getattr(law, "warm_start", None)
        if f is not None and self._hist.count:
            f(*self._hist.data())

    # ---------------------------------------------------------------- switching
    def switch(self, law=None, gain_state=None, ramp_time_s=None, new_state=None, controller=None):
        """Switch law and/or gain state, bumplessly over ``ramp_time_s``.

        Parameters
        ----------
        law : str, optional
            New law (None: keep).
        gain_state : str, optional
            New gain state (None: keep).
        ramp_time_s : float, optional
            Ramp duration [s] (default: the switcher's).
        new_state : {'reset', 'steady'}, optional
            Start of the incoming law's filters.
        controller : Law, optional
            The incoming law already built for ``law`` and ``gain_state`` (by
            :class:`quad_damping.control.stack.NodeLawStack.prepare`); built by the
            factory if omitted.

        Raises
        ------
        SwitchError
            Unknown law or gain state, bad ramp time; the running law is untouched.
        """
        ramp = self.ramp_time_s if ramp_time_s is None else self._check_ramp(ramp_time_s)
        ns = self.new_state if new_state is None else new_state
        self._check_new_state(ns)
        gs = self.gain_state if gain_state is None else gain_state
        if isinstance(gs, str):
            try:
                gain_state_multipliers(gs)
            except ControllerError as exc:
                raise SwitchError(str(exc)) from None
        n = int(round(ramp * self.fs))
        if law is None or law == self.law:
            if gs != self.gain_state:
                try:
                    self._active.set_gain_state(gs, ramp_time_s=ramp)
                except ControllerError as exc:
                    raise SwitchError(str(exc)) from None
                self.gain_state = gs
                self.switch_count += 1
            return
        new = controller if controller is not None else self._build(law, gs)  # raises before anything changes
        if ns == "steady":
            new.settle_to(self._active.euler_input)
        # a law with a model starts from the state it would have had watching the loop
        self._warm(new)
        if n <= 0:
            self._old = None
            self._a, self._left, self._pre = 1.0, 0, 0
        else:
            if self._old is not None:
                # a cross-fade already running: its current mix (at a frozen weight)
                # becomes the outgoing signal, so nothing is dropped abruptly
                self._old = _FrozenMix(self._old, self._active, self._a)
            else:
                self._old = self._active
            self._a = 0.0
            self._da = 1.0 / n
            self._left = n
            # pre-roll: the incoming law runs in the shadow first, so its start-up
            # transient has died out before it is faded in (default: one ramp time)
            pre = ramp if self.preroll_s is None else self.preroll_s
            self._pre = int(round(pre * self.fs))
        self._active = new
        self.law = law
        self.gain_state = gs
        self.switch_count += 1

    def reset(self):
        """Reset the active law (zero state), cancel any cross-fade."""
        self._active.reset()
        self._old = None
        self._a, self._left, self._pre = 1.0, 0, 0
        self.drive = np.zeros(6)
        self._hist.clear()            # the loop's past is not the reset law's

    # ---------------------------------------------------------------- processing
    def step(self, y_osem):
        """(6,) OSEM readings [m] -> (6,) coil forces [N]."""
        u = self._active.step(y_osem)
        if self._old is not None:
            uo = self._old.step(y_osem)
            if self._pre > 0:
                self._pre -= 1
                self._last_euler = self._old.euler_output
                _observe(self._active, self._last_euler)    # the shadow is told
                self._hist.add(y_osem, self._last_euler)
                self.drive = uo
                return uo
            self._a = min(self._a + self._da, 1.0)
            self._left -= 1
            a = self._a
            self._last_euler = a * self._active.euler_output + (1.0 - a) * self._old.euler_output
            # both sides are told the mix (the incoming one's own share included)
            _observe(self._active, self._last_euler)
            _observe(self._old, self._last_euler)
            self._hist.add(y_osem, self._last_euler)
            u = a * u + (1.0 - a) * uo
            if self._left <= 0:
                self._old = None
                self._a = 1.0
            self.drive = u
            return u
        self._hist.add(y_osem, self._active.euler_output)
        self.drive = u
        return u

    def block(self, Y):
        """(k, 6) -> (k, 6): k calls of :meth:`step`."""
        Y = np.asarray(Y, dtype=float)
        if Y.ndim != 2 or Y.shape[1] != 6:
            raise SwitchError(f"block input must have shape (k, 6), got {Y.shape}")
        if self._old is None and not self._hist.n:
            return self._active.block(Y)
        return np.array([self.step(y) for y in Y], dtype=float).reshape(-1, 6)
