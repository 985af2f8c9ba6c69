"""The run-time modal laws: :class:`ModalController` (every family, or a subset) and
:class:`HybridController` (modal L family, a multi-mode law elsewhere), the step()/block()
objects the damping node runs."""

from __future__ import annotations

import numpy as np

from quad_msgs_tools.conventions import DOFS
from quad_damping.control.gain_states import gain_state_multipliers

__all__ = ["ModalController", "HybridController", "gain_vector"]


def gain_vector(gain_state, states=None):
    """Per-DOF multipliers (6,) of a named gain state, a mapping or a sequence.

    Unlike :func:`quad_damping.control.gain_states.gain_state_multipliers`, a mapping may
    name only some DOFs; the others default to 1.

    Parameters
    ----------
    gain_state : None, str, dict or array_like
        None (all ones), a state name of ``gain_states.yaml``, ``{dof: m}`` for some of
        ``L, T, V, R, P, Y``, or six numbers.
    states : dict or path, optional
        Loaded gain-state config for a named state (default: the file).

    Returns
    -------
    ndarray, shape (6,)

    Raises
    ------
    ValueError
        Unknown DOF names, or not six finite numbers.
    quad_damping.control.law.ControllerError
        An unknown or malformed named state.
    """
    if gain_state is None:
        return np.ones(6)
    if isinstance(gain_state, str):
        return np.asarray(gain_state_multipliers(gain_state, states), float)
    if isinstance(gain_state, dict):
        bad = set(gain_state) - set(DOFS)
        if bad:
            raise ValueError(f"gain state has unknown DOFs {sorted(bad)}")
        g = np.array([float(gain_state.get(d, 1.0)) for d in DOFS])
    else:
        g = np.asarray(gain_state, float)
    if g.shape != (6,) or not np.all(np.isfinite(g)):
        raise ValueError(f"gain multipliers must be 6 finite numbers, got {g}")
    return g


def _block_by_steps(step, Y):
    """Run ``step`` over the rows of ``Y`` (k, 6) -> (k, 6): the estimator's state update
    depends on each applied output, so a block is a loop of steps by construction."""
    Y = np.asarray(Y, float)
    if Y.ndim != 2 or Y.shape[1] != 6:
        raise ValueError(f"expected (k, 6) OSEM readings, got shape {Y.shape}")
    out = np.empty_like(Y)
    for i in range(Y.shape[0]):
        out[i] = step(Y[i])
    return out


class ModalController:
    """Discrete-time modal damping law: OSEM readings in, coil forces out.

    ``e = S y`` (sensing matrix) -> estimators and damping filters of all families ->
    Euler force ``u = g * u_raw`` (gain-state multipliers x overrides ``g``, ramped
    linearly on changes) -> coil forces ``A u``, clipped at ``output_limit_n``. The
    Euler force actually applied (after clipping) is fed back into the estimators.

    A sample with a non-finite OSEM reading is not processed: the last drive is held,
    the state is not advanced and :attr:`faults` flags the Euler channels that use that
    OSEM (the filter bank's convention, so the damping node treats all laws alike).

    Parameters
    ----------
    design : ModalDesign
    fs : float
        Sample rate [Hz].
    sensing, actuation : ndarray (6, 6)
        OSEM -> Euler and Euler -> coil matrices.
    gains : array_like (6,) or str, optional
        Gain-state multipliers on the Euler output (or a gain-state name).
    families : sequence of str, optional
        Families to run (default all).
    output_limit_n : float
        Coil force limit [N] (default: none).
    ramp_time_s : float
        Default ramp of gain changes [s].
    """

    name = "modal"

    def __init__(self, design, fs, sensing, actuation, gains=None, families=None,
                 output_limit_n=np.inf, ramp_time_s=0.0):
        self.design = design
        self.fs = float(fs)
        self.sensing = np.asarray(sensing, float)
        self.actuation = np.asarray(actuation, float)
        if self.sensing.shape != (6, 6) or self.actuation.shape != (6, 6):
            raise ValueError("sensing and actuation matrices must be (6, 6)")
        self._act_inv = np.linalg.inv(self.actuation)
        self.families = list(design.families) if families is None else list(families)
        unknown = set(self.families) - set(design.families)
        if unknown:
            raise ValueError(f"unknown families {sorted(unknown)}; design has {list(design.families)}")
        self._A, self._Be, self._Bu, self._C, self._layout = design.discrete_ss(
            self.fs, self.families, with_layout=True)
        # the sensing matrix is folded into the input matrix: one product per sample
        self._By = self._Be @ self.sensing
        self.output_limit_n = float(output_limit_n)
        if not self.output_limit_n > 0:
            raise ValueError(f"output limit must be > 0 N, got {output_limit_n}")
        self.ramp_time_s = float(ramp_time_s)
        self.gain_state = gains if isinstance(gains, str) else None
        self.multipliers = gain_vector(gains)
        self.overrides = np.ones(6)
        self._g = self.multipliers.copy()        # applied (ramping) gains
        self._dg = np.zeros(6)
        self._left = 0
        self._x = np.zeros(self._A.shape[0])
        self.euler_output = np.zeros(6)
        self.euler_input = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self.faults = np.zeros(6, bool)
        self._last = np.zeros(6)
        self._uses = np.abs(self.sensing) > 0     # (Euler, OSEM) dependencies
        self._warm_time = None                    # warm start: cached on first use
        self._held = False                        # last sample held (non-finite input)
        self._warm = None

    # ---------------------------------------------------------------- inspection
    @property
    def n_states(self):
        """Size of the controller state (estimators and filters of all its families)."""
        return self._A.shape[0]

    @property
    def gains(self):
        """Target per-DOF gains (multipliers x overrides), shape (6,)."""
        return self.multipliers * self.overrides

    @property
    def applied_gains(self):
        """Gains in use at this sample (differ from :attr:`gains` during a ramp)."""
        return self._g.copy()

    @property
    def ramping(self):
        """True while a gain change is being ramped in."""
        return self._left > 0

    def estimates(self):
        """Current modal estimates per family: ``{family: (q_hat (m,), q_hat' (m,))}``.

        ``q_hat[k]`` is the prediction of ``q`` at the current sample from the samples
        before it (the observer is predictive).
        """
        out = {}
        for name, start, m, _ in self._layout:
            out[name] = (self._x[start:start + m].copy(), self._x[start + m:start + 2 * m].copy())
        return out

    # ---------------------------------------------------------------- gains
    def _ramp_to(self, ramp_time_s):
        t = self.ramp_time_s if ramp_time_s is None else float(ramp_time_s)
        if not (np.isfinite(t) and t >= 0):
            raise ValueError(f"ramp time must be finite and >= 0 s, got {ramp_time_s}")
        n = int(round(t * self.fs))
        target = self.gains
        if n <= 0:
            self._g, self._left = target.copy(), 0
        else:
            self._dg = (target - self._g) / n
            self._left = n

    def set_gains(self, gains, ramp_time_s=None):
        """New gain-state multipliers (6,) or a gain-state name; validated before use.

        The same as :meth:`set_gain_state` with the gain-state file.
        """
        self.set_gain_state(gains, ramp_time_s)

    def set_gain_state(self, gain_state, ramp_time_s=None, states=None):
        """Ramp to a named gain state (or six multipliers) over ``ramp_time_s``.

        Parameters
        ----------
        gain_state : str, dict or array_like
            See :func:`gain_vector`.
        ramp_time_s : float, optional
            Linear ramp time [s] (default :attr:`ramp_time_s`); 0 switches at once.
        states : dict or path, optional
            Loaded gain-state config (default: the file).
        """
        g = gain_vector(gain_state, states)
        self.multipliers = g
        self.gain_state = gain_state if isinstance(gain_state, str) else None
        self._ramp_to(ramp_time_s)

    def set_overrides(self, overrides, ramp_time_s=None):
        """Ramp to new per-DOF override multipliers.

        Parameters
        ----------
        overrides : dict or array_like
            ``{dof: m}`` (missing DOFs 1) or six numbers.
        ramp_time_s : float, optional
            Linear ramp time [s] (default :attr:`ramp_time_s`).
        """
        self.overrides = gain_vector(overrides)
        self._ramp_to(ramp_time_s)

    # ---------------------------------------------------------------- processing
    def reset(self):
        """Zero the estimator and filter states and the last output; gains jump to target."""
        self._x[:] = 0.0
        self._g = self.gains.copy()
        self._left = 0
        self._held = False
        self.euler_output = np.zeros(6)
        self.euler_input = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self.faults = np.zeros(6, bool)
        self._last = np.zeros(6)

    def settle_to(self, u_euler=None):
        """Start-up state for a switch-in (``LawSwitcher`` ``new_state='steady'``): unchanged.

        A multi-mode law settles its filters to the steady state of the current Euler
        input so that a DC offset causes no start-up transient. For the estimators that
        steady state is the static deflection they would infer from a constant ``e``,
        which is a poor estimate while the suspension is moving (the usual case at a
        switch); a zero start gives the smaller switching transient (see
        ``docs/modal.md``, "Measurements behind the design choices"). The switcher then
        warm-starts the law on its history (:meth:`warm_start`), which replaces the
        start. So the state is left as it is (zero for a freshly built law).

        Parameters
        ----------
        u_euler : array_like, shape (6,), optional
            Current Euler input; only validated.
        """
        if u_euler is not None:
            e = np.asarray(u_euler, float)
            if e.shape != (6,):
                raise ValueError(f"Euler input must have shape (6,), got {e.shape}")

    #: e-folds of the slowest state pole that a warm start replays (e^-7 < 1e-3: what
    #: remains of the start-up error is below 0.1 % of it, under the drive's noise)
    WARM_START_EFOLDS = 7.0
    #: Samples per chunk of the warm start's block recursion (one matrix-vector product
    #: per chunk; 256 keeps the chunk's input matrix at n x 3072)
    _CHUNK = 256

    @property
    def warm_start_time_s(self):
        """History a warm start replays [s]: :data:`WARM_START_EFOLDS` time constants of
        the slowest pole of the state update told the applied force (the estimators'
        observer poles and the damping filters, all stable); inf if one is not."""
        if self._warm_time is None:
            r = np.abs(np.linalg.eigvals(self._A)).max() if self._A.size else 0.0
            if r >= 1.0:
                self._warm_time = np.inf
            elif r == 0.0:
                self._warm_time = 0.0
            else:
                self._warm_time = self.WARM_START_EFOLDS / (-np.log(r) * self.fs)
        return self._warm_time

    def _warm_matrices(self):
        """``(A^m, [A^(m-1) B, ..., A B, B])``, ``B = [By, Bu]``, ``m`` = :data:`_CHUNK`."""
        if self._warm is None:
            B = np.hstack([self._By, self._Bu])
            m, n = self._CHUNK, self._A.shape[0]
            G = np.empty((n, m, B.shape[1]))
            P = B
            for j in range(m - 1, -1, -1):     # column block j carries A^(m-1-j) B
                G[:, j, :] = P
                P = self._A @ P
            self._warm = (np.linalg.matrix_power(self._A, m), G.reshape(n, -1))
        return self._warm

    def warm_start(self, Y, U):
        """Run the estimators and filters over past samples, told the force applied.

        The state a copy of this law would have now had it observed the last samples
        told the Euler force actually applied at each (:meth:`observe_applied`): the
        state update is then ``x' = A x + By y + Bu u_applied``, linear and stable, so
        the replay is a block recursion (no per-sample loop). Only the last
        :attr:`warm_start_time_s` of the history are used. Samples with a non-finite
        reading or force are skipped, as :meth:`step` skips them.

        Why: this law's own loop (estimator + filters + its own output fed back) is
        unstable on its own (poles at +0.93 and +0.85 /s for the quad's nominal design):
        in the shadow of another law, told its own force was applied, its state runs away.
        Told the applied force, its state converges at the observer's rate (slowest
        pole -0.16 /s for the quad, 6.3 s), too slowly for a 5 s pre-roll; the replay
        starts it converged.

        Parameters
        ----------
        Y : array_like, shape (k, 6)
            OSEM readings [m], oldest first.
        U : array_like, shape (k, 6)
            Euler force applied at each of them [N, N m].
        """
        Y, U = np.asarray(Y, float), np.asarray(U, float)
        if Y.ndim != 2 or Y.shape[1] != 6 or U.shape != Y.shape:
            raise ValueError(f"warm start needs (k, 6) readings and forces, got {Y.shape}, {U.shape}")
        keep = np.all(np.isfinite(Y), axis=1) & np.all(np.isfinite(U), axis=1)
        Y, U = Y[keep], U[keep]
        t = self.warm_start_time_s
        if np.isfinite(t):
            n = int(np.ceil(t * self.fs))
            Y, U = Y[len(Y) - min(n, len(Y)):], U[len(U) - min(n, len(U)):]
        if not len(Y):
            return
        W = np.hstack([Y, U])
        m = self._CHUNK
        r = len(W) % m
        x = self._x.copy()
        for w in W[:r]:                       # the oldest remainder sample by sample
            x = self._A @ x + self._By @ w[:6] + self._Bu @ w[6:]
        if len(W) > r:
            Am, G = self._warm_matrices()
            for c in W[r:].reshape(-1, m * 12):
                x = Am @ x + G @ c
        self._x = x
        self.euler_input = self.sensing @ Y[-1]
        self.euler_output = U[-1].copy()
        self._last = self.actuation @ U[-1]

    def _check_shape(self, y):
        y = np.asarray(y, float)
        if y.shape != (6,):
            raise ValueError(f"expected 6 OSEM readings, got shape {y.shape}")
        return y

    def _limit(self, u):
        """Coil forces of Euler force ``u``, clipped; returns (coil, applied Euler force)."""
        coil = self.actuation @ u
        sat = np.abs(coil) > self.output_limit_n
        self.saturated = sat
        if sat.any():
            coil = np.clip(coil, -self.output_limit_n, self.output_limit_n)
            u = self._act_inv @ coil
        return coil, u

    def _advance(self, y, u_applied):
        self._x = self._A @ self._x + self._By @ y + self._Bu @ u_applied
        if self._left > 0:
            self._left -= 1
            self._g = self.gains.copy() if self._left == 0 else self._g + self._dg

    def step(self, y_osem):
        """One sample: (6,) OSEM readings [m] -> (6,) coil forces [N] (:meth:`step_combined`
        with this law on every Euler DOF)."""
        return self.step_combined(y_osem)

    def step_combined(self, y_osem, other=None, own=None):
        """One sample with the Euler DOFs outside ``own`` driven by another law.

        Parameters
        ----------
        y_osem : array_like, shape (6,)
            OSEM readings [m].
        other : callable, optional
            ``other(y) -> (6,)`` Euler force [N, N m] of the other law for this sample;
            called once per sample, also for a sample with a non-finite reading (so that
            law can flag and hold its channels).
        own : numpy.ndarray of bool, shape (6,), optional
            Euler DOFs taken from this law (default all).

        Returns
        -------
        numpy.ndarray, shape (6,)
            Coil forces [N], clipped at the output limit. The estimators are fed the
            total Euler force applied, the other law's share included.
        """
        y = self._check_shape(y_osem)
        if not np.all(np.isfinite(y)):
            self.faults = self._uses[:, ~np.isfinite(y)].any(axis=1)
            self._held = True
            if other is not None:
                other(y)
            return self._last.copy()
        self.faults = np.zeros(6, bool)
        self._held = False
        self.euler_input = self.sensing @ y
        u = self._g * (self._C @ self._x)
        if other is not None:
            u = np.where(own, u, np.asarray(other(y), float))
        coil, u = self._limit(u)
        self._advance(y, u)
        self.euler_output = u
        self._last = coil
        return coil

    def block(self, Y):
        """``k`` samples at once; the same numbers as ``k`` calls of :meth:`step`.

        Parameters
        ----------
        Y : array_like, shape (k, 6)
            OSEM readings [m], one sample a row.

        Returns
        -------
        numpy.ndarray, shape (k, 6)
            Coil forces [N].
        """
        return _block_by_steps(self.step, Y)

    def observe_applied(self, u_euler):
        """Tell the estimators the Euler force actually applied at the last sample.

        :meth:`step` assumes its own output was applied. When it was not -- the law runs
        in the shadow of another (a switch's pre-roll) or is being cross-faded -- call
        this right after :meth:`step` with the force that was applied (6,) [N, N m]; the
        estimator update is corrected exactly (it is linear in the force).

        Parameters
        ----------
        u_euler : array_like, shape (6,)
            Applied Euler force [N, N m], finite.
        """
        u = np.asarray(u_euler, float)
        if u.shape != (6,) or not np.all(np.isfinite(u)):
            raise ValueError(f"applied Euler force must be 6 finite numbers, got {u}")
        if self._held:        # the last sample was held: the state did not advance on it
            return
        self._x += self._Bu @ (u - self.euler_output)
        self.euler_output = u


class HybridController:
    """Modal damping for the L family, a multi-mode law for the other Euler DOFs.

    The multi-mode law's L output is dropped; the modal estimator is fed the total
    applied Euler force, so it sees the other loops' forces too. Gain states and
    overrides go to both parts.

    Parameters
    ----------
    modal : ModalController
        Running the modal families to use (default: just ``'L'``).
    multimode : quad_damping.control.multimode.Controller
        Any multi-mode law of :mod:`quad_damping.control.multimode`.
    modal_dofs : sequence of str
        Euler DOFs taken from the modal law (default ``('L',)``).
    """

    name = "hybrid"

    def __init__(self, modal, multimode, modal_dofs=("L",)):
        bad = set(modal_dofs) - set(DOFS)
        if bad:
            raise ValueError(f"unknown DOFs {sorted(bad)}")
        self.modal = modal
        self.multimode = multimode
        self._mask = np.array([d in modal_dofs for d in DOFS])
        self.euler_output = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self._last = np.zeros(6)

    @property
    def fs(self):
        """Sample rate [Hz]."""
        return self.modal.fs

    @property
    def ramping(self):
        """True while either part ramps its gains."""
        return self.modal.ramping or bool(self.multimode.ramping)

    @property
    def euler_input(self):
        """Last Euler-basis top-mass signals (6,) [m, rad]."""
        return self.modal.euler_input

    @property
    def faults(self):
        """(6,) bool: channels held at the last sample (non-finite input)."""
        return self.modal.faults | np.asarray(self.multimode.faults, bool)

    @property
    def gain_state(self):
        """Name of the gain state (None for explicit multipliers)."""
        return self.modal.gain_state

    def set_gain_state(self, gain_state, ramp_time_s=None, states=None):
        """Ramp both parts to a gain state; validated before either part changes.

        Parameters
        ----------
        gain_state : str, dict or array_like
            A gain-state name or per-DOF multipliers (see :func:`gain_vector`).
        ramp_time_s : float, optional
            Linear ramp time [s] (default: each part's own).
        states : dict or path, optional
            Loaded gain-state config (default: the file).
        """
        g = gain_vector(gain_state, states)      # validate once, before either changes
        self.multimode.set_gain_state(gain_state, ramp_time_s=ramp_time_s, states=states)
        self.modal.set_gain_state(g if not isinstance(gain_state, str) else gain_state,
                                  ramp_time_s=ramp_time_s, states=states)

    def set_overrides(self, overrides, ramp_time_s=None):
        """Ramp both parts to new per-DOF override multipliers.

        Parameters
        ----------
        overrides : dict or array_like
            Per-DOF multipliers (the multi-mode part needs all six).
        ramp_time_s : float, optional
            Linear ramp time [s] (default: each part's own).
        """
        gain_vector(overrides)
        self.multimode.set_overrides(overrides, ramp_time_s=ramp_time_s)
        self.modal.set_overrides(overrides, ramp_time_s=ramp_time_s)

    def settle_to(self, u_euler=None):
        """Steady state of both parts for a constant Euler input."""
        self.modal.settle_to(u_euler)
        self.multimode.settle_to(u_euler)

    @property
    def warm_start_time_s(self):
        """History a warm start replays [s] (the modal part's)."""
        return self.modal.warm_start_time_s

    def warm_start(self, Y, U):
        """Warm-start the modal part (:meth:`ModalController.warm_start`; the estimator is
        told the total applied force); the multi-mode filters keep their settled state."""
        self.modal.warm_start(Y, U)
        self.euler_output = self.modal.euler_output

    def reset(self):
        """Zero both parts' states and the last output."""
        self.modal.reset()
        self.multimode.reset()
        self.euler_output = np.zeros(6)
        self.saturated = np.zeros(6, bool)
        self._last = np.zeros(6)

    def _multimode_euler(self, y):
        self.multimode.step(y)
        return self.multimode.euler_output

    def step(self, y_osem):
        """One sample: (6,) OSEM readings [m] -> (6,) coil forces [N] of the modal law's
        Euler force on ``modal_dofs`` and the multi-mode law's on the other DOFs."""
        coil = self.modal.step_combined(y_osem, self._multimode_euler, self._mask)
        self.saturated = self.modal.saturated
        self.euler_output = self.modal.euler_output
        return coil

    def block(self, Y):
        """(k, 6) -> (k, 6), the same numbers as k calls of :meth:`step`."""
        return _block_by_steps(self.step, Y)

    def observe_applied(self, u_euler):
        """As :meth:`ModalController.observe_applied` (the L estimator is corrected)."""
        self.modal.observe_applied(u_euler)
        self.euler_output = self.modal.euler_output
