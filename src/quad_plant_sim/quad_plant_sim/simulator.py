"""Plant simulator core: the suspension model stepped at a fixed rate, with noise.

:class:`PlantSimulator` integrates the exact zero-order-hold discretisation of a
:class:`~quad_plant_sim.model.SuspensionModel` (``model.discretize(fs)``), states
``[x; x']``. One sample, in the fixed order of ``docs/architecture.md``:

1. ``output()`` -- the OSEM readings and the truth at sample ``k``;
2. the controller computes the coil drive from them;
3. ``step(coil_forces)`` -- the drive is held over ``[k, k+1)`` and the state advances.

The coil forces act on the top mass through the true OSEM geometry, wrench
``T.T @ f``. Suspension-point motion (6 DOF) enters as the ``SP.*`` inputs, held over
the sample like the drive. The OSEMs are relative sensors: their bodies sit on the
suspension cage, which moves rigidly with the suspension point, so a reading is
``T @ (x_M0 - Lambda @ x_sp) + n`` (``Lambda`` from
:meth:`~quad_plant_sim.osem.OsemGeometry.cage_motion_matrix`; ``osem_reference=
'inertial'`` drops the cage term). ``n`` is independent noise per sensor.

Noise is deterministic from the seed: stream ``i`` (OSEMs F1..SD are 0..5, the
suspension-point DOFs L..Y are 6..11) is a :class:`~quad_plant_sim.noise.NoiseGenerator`
seeded with ``SeedSequence(seed, spawn_key=(i,))`` and started at sample
``offset = i * H // 12`` of that sequence (``H`` = half a synthesis segment; the
offsets spread the segment renewals), and sample ``k`` always uses the
``k``-th sample of each stream, whether a disturbance is switched on or off (switching
only multiplies it by 0 or its scale), so runs with the same seed and the same inputs
are identical.

Kicks. ``kick(dof, J, 'impulse')`` realises an impulse ``J`` [N s] on a generalised
coordinate exactly: it adds ``J * B_c[:, dof]`` (the velocity increment ``M^-1 e J``)
to the state at sample ``k``, so the later samples are exact samples of the continuous
impulse response (the ZOH discretisation is exact for the free motion). ``'step'`` adds
a force (or torque) [N, N m] held from sample ``k`` on until :meth:`clear_steps`.

Faults. :meth:`PlantSimulator.set_fault` injects an :class:`OsemFault`, a sinusoid
``a sin(2 pi f k / fs)`` added to one OSEM reading of sample ``k`` (the phase origin is
sample 0, whenever the fault is switched on). It is a sensor fault: the truth and the
state do not see it.
"""

import math
from dataclasses import dataclass

import numpy as np

from quad_msgs_tools.conventions import DOFS, OSEM_NAMES, suspoint_channels
from quad_msgs_tools.messages import all_finite
from quad_plant_sim import noise as qnoise

__all__ = ["PlantSimulator", "OsemFault", "check_fault", "KICK_KINDS", "OSEM_REFERENCES"]

#: Kinds of kick accepted by :meth:`PlantSimulator.kick`.
KICK_KINDS = ("impulse", "step")
#: What the OSEM readings are referred to.
OSEM_REFERENCES = ("cage", "inertial")

def _rows_times(V, M):
    """``V @ M.T`` for V (m, j) and M (i, j), summed over j in order [same units as the
    product]: row r is bit-identical for any m (a BLAS product may block differently)."""
    out = V[:, :1] * M[:, 0]
    for j in range(1, M.shape[1]):
        out = out + V[:, j:j + 1] * M[:, j]
    return out


def _finite_scale(value, what):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v < 0:
        raise ValueError(f"{what} must be finite and >= 0, got {value!r}")
    return v


def _nonnegative(value):
    try:
        return math.isfinite(value) and value >= 0
    except TypeError:
        return False


def check_fault(channel=None, amplitude_m=None, frequency_hz=None):
    """Check the settings of an OSEM fault (None: not checked).

    Parameters
    ----------
    channel : str, optional
        ``''`` (no fault) or an OSEM name F1..SD.
    amplitude_m : float, optional
        Amplitude [m], finite and >= 0.
    frequency_hz : float, optional
        Frequency [Hz], finite and >= 0.

    Raises
    ------
    ValueError
        Naming the first bad setting (as its node parameter ``fault_*``).
    """
    if channel and channel not in OSEM_NAMES:
        raise ValueError(f"fault_channel must be '' or one of {OSEM_NAMES}, got {channel!r}")
    for name, v, unit in (("fault_amplitude_m", amplitude_m, "m"),
                          ("fault_frequency_hz", frequency_hz, "Hz")):
        if v is not None and not _nonnegative(v):
            raise ValueError(f"{name} must be finite and >= 0 {unit}, got {v!r}")


@dataclass(frozen=True)
class OsemFault:
    """A sinusoidal fault on one OSEM reading: ``a sin(2 pi f k / fs)`` at sample ``k``.

    Parameters
    ----------
    channel : str
        OSEM F1..SD, or ``''`` (or None) for none.
    amplitude_m : float
        Amplitude ``a`` [m] (>= 0; 0 is no fault).
    frequency_hz : float
        Frequency ``f`` [Hz] (>= 0).
    """

    channel: str = ""
    amplitude_m: float = 0.0
    frequency_hz: float = 0.0

    def __post_init__(self):
        check_fault(self.channel, self.amplitude_m, self.frequency_hz)
        object.__setattr__(self, "channel", self.channel or "")
        object.__setattr__(self, "amplitude_m", float(self.amplitude_m))
        object.__setattr__(self, "frequency_hz", float(self.frequency_hz))

    @property
    def active(self):
        """True if the fault changes a reading (a channel and an amplitude > 0)."""
        return bool(self.channel) and self.amplitude_m > 0

    def value(self, k, fs):
        """The fault at sample ``k`` of a run at ``fs`` [Hz], ``a sin(2 pi f k / fs)`` [m]
        (0.0 when not active)."""
        if not self.active:
            return 0.0
        return self.amplitude_m * math.sin(2 * math.pi * self.frequency_hz * k / fs)

    def apply(self, y, k, fs):
        """Add the fault of sample ``k`` to the readings ``y`` (6,) [m] in place; returns
        ``y``."""
        if self.active:
            y[OSEM_NAMES.index(self.channel)] += self.value(k, fs)
        return y


def _flag(value, what):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and value in (0, 1):
        return bool(value)
    raise ValueError(f"{what} must be True or False, got {value!r}")


class PlantSimulator:
    """Sampled suspension with OSEM readout, coil drive, ground motion and kicks.

    Parameters
    ----------
    model : SuspensionModel
        Needs ``stages``, ``dof_names``, ``state_space(inputs, outputs)`` and
        ``discretize(fs, inputs, outputs)`` (docs/architecture.md); the first stage is
        the top mass carrying the OSEMs.
    geometry : OsemGeometry
        True OSEM geometry of the plant (its configured matrix errors belong to the
        controller and are not used here).
    fs : float
        Sample rate [Hz].
    seed : int
        Seed of all noise streams.
    ground, sensor_noise : bool
        Suspension-point motion and OSEM noise on at start.
    ground_scale, sensor_noise_scale : float
        Factors on the configured ASDs (>= 0).
    osem_reference : {'cage', 'inertial'}
        Readings relative to the cage (moving with the suspension point) or absolute.
    noise_config : str or dict, optional
        Noise configuration (default ``config/noise.yaml``).
    suspoint_model : {'measured', 'broken_power_law'}, optional
        L spectrum of the ground motion (default: the config's).
    noise_block : int
        Noise samples drawn per stream at a time (any value gives the same numbers).

    Attributes
    ----------
    k : int
        Index of the current sample.
    truth_names : list of str
        Names of the truth vector (``model.dof_names``).
    """

    def __init__(self, model, geometry, fs, seed=0, ground=True, sensor_noise=True,
                 ground_scale=1.0, sensor_noise_scale=1.0, osem_reference="cage",
                 noise_config=None, suspoint_model=None, noise_block=256):
        fs = float(fs)
        if not np.isfinite(fs) or fs <= 0:
            raise ValueError(f"sample rate must be finite and > 0 Hz, got {fs}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
        if osem_reference not in OSEM_REFERENCES:
            raise ValueError(f"osem_reference must be one of {OSEM_REFERENCES}, "
                             f"got {osem_reference!r}")
        if int(noise_block) != noise_block or noise_block < 1:
            raise ValueError(f"noise_block must be an integer >= 1, got {noise_block!r}")
        if len(tuple(geometry.names)) != len(OSEM_NAMES):
            raise ValueError(f"geometry must have six OSEMs (the suite's channels "
                             f"{OSEM_NAMES}), got {tuple(geometry.names)}")
        top = getattr(geometry, "stage", None) or model.stages[0]
        if top not in model.stages:
            raise ValueError(f"the OSEMs are on stage {top!r}, which the model "
                             f"{tuple(model.stages)} does not have")
        self.model, self.geometry, self.fs, self.dt = model, geometry, fs, 1.0 / fs
        self.seed = int(seed)
        self.osem_reference = osem_reference
        #: The suite's six channel (slot) names, in the geometry's order.
        self.osem_names = tuple(OSEM_NAMES)
        #: The stage that carries the OSEMs (the geometry's ``stage``, else the top one).
        self.osem_stage = top

        forces = list(model.dof_names)
        sp = suspoint_channels()
        self._top = np.array([forces.index(f"{top}.{d}") for d in DOFS], dtype=np.intp)
        self.force_names = forces
        disc = model.discretize(fs, inputs=forces + sp, outputs=forces)
        cont = model.state_space(inputs=forces + sp, outputs=forces)
        if list(disc.state_names) != list(cont.state_names):
            raise ValueError("model: discrete and continuous state bases differ")
        nf = len(forces)
        if np.any(disc.D[:, :nf] != 0):
            raise ValueError("model outputs have direct force feedthrough; the simulator "
                             "reads outputs before the drive of the sample is known")
        self.truth_names = list(disc.output_names)
        self.state_names = list(disc.state_names)
        T = geometry.euler_to_osem()
        self._A = np.ascontiguousarray(disc.A)
        self._B_force = np.ascontiguousarray(disc.B[:, :nf])
        self._B_coil = np.ascontiguousarray(disc.B[:, :nf][:, self._top] @ T.T)
        self._B_sp = np.ascontiguousarray(disc.B[:, nf:])
        self._C = np.ascontiguousarray(disc.C)
        self._D_sp = np.ascontiguousarray(disc.D[:, nf:])
        self._B_cont = np.ascontiguousarray(cont.B[:, :nf])
        self._T = T
        self._T_cage = T @ geometry.cage_motion_matrix()
        self.nx = self._A.shape[0]

        self._ground, self._sensor_noise = _flag(ground, "ground"), _flag(sensor_noise,
                                                                           "sensor_noise")
        self._ground_scale = _finite_scale(ground_scale, "ground_scale")
        self._noise_scale = _finite_scale(sensor_noise_scale, "sensor_noise_scale")

        cfg = qnoise.load_noise_config(
            qnoise.DEFAULT_CONFIG if noise_config is None else noise_config)
        seg = cfg["synthesis"]["segment_duration_s"]
        fmin = cfg["synthesis"].get("f_min_hz")
        ss = lambda i: np.random.SeedSequence(self.seed, spawn_key=(i,))  # noqa: E731
        # Stream i starts at sample i * H / 12 of its sequence (H = half a segment), so
        # the 12 streams renew their segments at different samples (docs/simulator.md).
        hop = qnoise.NoiseGenerator(lambda f: np.zeros_like(f), fs, 0, seg).hop
        off = [(i * hop) // 12 for i in range(12)]
        self._gen_osem = [qnoise.NoiseGenerator(
            lambda f: qnoise.osem_noise_asd(f, config=cfg), fs, ss(i), seg, fmin, off[i])
            for i in range(6)]
        self._gen_sp = [qnoise.NoiseGenerator(
            lambda f, d=d: qnoise.suspoint_asd(f, d, model=suspoint_model, config=cfg),
            fs, ss(6 + i), seg, fmin, off[6 + i]) for i, d in enumerate(DOFS)]
        self._block = max(int(noise_block), 2)
        self._fault = OsemFault()
        self.reset()

    # ---------------------------------------------------------------- state
    def reset(self, state=None):
        """Back to sample 0: steps cleared, noise streams restarted, and the state
        ``state`` or, by default, the state that follows the ground quasi-statically.

        Starting at rest at zero while the suspension point is displaced (by up to
        microns, mostly below 0.1 Hz) would ring the Q ~ 1e6 modes; the default start is
        the static response to the ground position of sample 0, ``(I - A)^-1 B_sp
        x_sp[0]``, with the velocities of the static response's change to sample 1
        (all zero when the ground is off). It is computed at the first use after the
        reset (output, step, kick, state), so disturbance settings made between the
        reset and the first sample count. Disturbance switches and scales and the OSEM
        fault are kept.
        A change of the ground switch or scale later, at runtime, is a step of the
        suspension point and excites the modes, as it would physically.

        Parameters
        ----------
        state : array_like, shape (2n,), optional
            Initial ``[x; x']`` [m, rad, m/s, rad/s].
        """
        if state is not None:
            x = np.asarray(state, dtype=float)
            if x.shape != (self.nx,) or not np.all(np.isfinite(x)):
                raise ValueError(f"state must be {self.nx} finite numbers, got shape "
                                 f"{x.shape}")
            x = x.copy()
        self.k = 0
        self._step_force = np.zeros(len(self.force_names))
        self._b_step = np.zeros(self.nx)
        self._has_step = False
        for g in self._gen_osem + self._gen_sp:
            g.reset()
        self._buf_osem = np.zeros((0, 6))
        self._buf_sp = np.zeros((0, 6))
        self._buf_pos = 0
        self._dist = None
        self._noise_now()  # synthesise the first segments now, not in the first sample
        self._x = np.zeros(self.nx) if state is None else x
        self._pending_init = state is None

    def _ensure_init(self):
        """Put the state on the quasi-static ground response (first use after reset)."""
        if not self._pending_init:
            return
        self._pending_init = False
        if not (self._ground and self._ground_scale):
            return
        self._noise_now()  # fills the buffer (at least 2 samples)
        sp = self._ground_now(self._buf_sp[self._buf_pos:self._buf_pos + 2])
        xs = np.linalg.solve(np.eye(self.nx) - self._A, self._B_sp @ sp.T)  # (nx, 2)
        x = xs[:, 0].copy()
        for j, name in enumerate(self.state_names):
            if name + ".vel" in self.state_names:
                x[self.state_names.index(name + ".vel")] = (xs[j, 1] - xs[j, 0]) * self.fs
        self._x = x

    @property
    def t(self):
        """Time of the current sample [s], ``k / fs``."""
        return self.k / self.fs

    @property
    def state(self):
        """Copy of the current state ``[x; x']`` (2n,)."""
        self._ensure_init()
        return self._x.copy()

    @property
    def step_forces(self):
        """Persistent step forces per generalised coordinate (n,) [N, N m]."""
        return self._step_force.copy()

    # --------------------------------------------------------- disturbances
    @property
    def ground(self):
        """Suspension-point motion on (bool)."""
        return self._ground

    @ground.setter
    def ground(self, value):
        self._ground = _flag(value, "ground")
        self._dist = None

    @property
    def sensor_noise(self):
        """OSEM sensor noise on (bool)."""
        return self._sensor_noise

    @sensor_noise.setter
    def sensor_noise(self, value):
        self._sensor_noise = _flag(value, "sensor_noise")
        self._dist = None

    @property
    def ground_scale(self):
        """Factor on the ground-motion ASD."""
        return self._ground_scale

    @ground_scale.setter
    def ground_scale(self, value):
        self._ground_scale = _finite_scale(value, "ground_scale")
        self._dist = None

    @property
    def sensor_noise_scale(self):
        """Factor on the OSEM-noise ASD."""
        return self._noise_scale

    @sensor_noise_scale.setter
    def sensor_noise_scale(self, value):
        self._noise_scale = _finite_scale(value, "sensor_noise_scale")
        self._dist = None

    def set_disturbance(self, ground=None, sensor_noise=None, ground_scale=None,
                        sensor_noise_scale=None):
        """Change the disturbances from the next output on; all checked before any is set.

        Parameters
        ----------
        ground, sensor_noise : bool, optional
        ground_scale, sensor_noise_scale : float, optional
            Factors (>= 0) on the configured ASDs.
        """
        new = {}
        if ground is not None:
            new["_ground"] = _flag(ground, "ground")
        if sensor_noise is not None:
            new["_sensor_noise"] = _flag(sensor_noise, "sensor_noise")
        if ground_scale is not None:
            new["_ground_scale"] = _finite_scale(ground_scale, "ground_scale")
        if sensor_noise_scale is not None:
            new["_noise_scale"] = _finite_scale(sensor_noise_scale, "sensor_noise_scale")
        for k, v in new.items():
            setattr(self, k, v)
        self._dist = None

    @property
    def fault(self):
        """The injected OSEM fault (:class:`OsemFault`; inactive by default)."""
        return self._fault

    def set_fault(self, channel="", amplitude_m=0.0, frequency_hz=0.0):
        """Inject a sinusoidal OSEM fault from the next output on (replaces the last one).

        The reading of ``channel`` at sample ``k`` gets ``amplitude_m * sin(2 pi
        frequency_hz k / fs)`` added; the truth and the dynamics do not. ``''`` or an
        amplitude of 0 removes the fault.

        Parameters
        ----------
        channel : str
            A suite channel F1..SD, an OSEM name of the geometry (its slot), or ``''``.
        amplitude_m : float
            Amplitude [m], >= 0.
        frequency_hz : float
            Frequency [Hz], >= 0.

        Raises
        ------
        ValueError
            A bad setting; the fault is unchanged.
        """
        names = tuple(getattr(self.geometry, "names", OSEM_NAMES))
        if channel and channel not in OSEM_NAMES and channel in names:
            channel = OSEM_NAMES[names.index(channel)]
        self._fault = OsemFault(channel, amplitude_m, frequency_hz)

    def _noise_now(self):
        """Raw (unscaled) OSEM noise and ground motion of sample k, each (6,)."""
        if self._buf_pos >= self._buf_osem.shape[0]:
            b = self._block
            self._buf_osem = np.stack([g.next(b) for g in self._gen_osem], axis=1)
            self._buf_sp = np.stack([g.next(b) for g in self._gen_sp], axis=1)
            self._buf_pos = 0
            self._dist = None
        i = self._buf_pos
        return self._buf_osem[i], self._buf_sp[i]

    def _ground_now(self, raw_sp):
        g = self._ground_scale if self._ground else 0.0
        return raw_sp * g

    def _disturbance_now(self):
        """Index of sample k in the noise block and the block's disturbance terms.

        The ground and noise enter linearly, so their contributions to the truth, the
        readings and the next state are computed once per noise block (and again after
        a disturbance change), not per sample: ``truth_d = D_sp sp``, ``y_d = -T_cage sp
        + s n`` and ``x_d = B_sp sp``, each (block, n). Summed column by column in a fixed
        order, so the bits do not depend on the block length.
        """
        d = self._dist
        if d is not None and self._buf_pos < d[1].shape[0]:
            return self._buf_pos, d
        self._noise_now()
        d = self._dist
        if d is None:
            sp = self._ground_now(self._buf_sp)
            y = np.zeros((sp.shape[0], 6))
            if self.osem_reference == "cage":
                y = y - _rows_times(sp, self._T_cage)
            if self._sensor_noise and self._noise_scale:
                y = y + self._noise_scale * self._buf_osem
            d = self._dist = (_rows_times(sp, self._D_sp), y, _rows_times(sp, self._B_sp))
        return self._buf_pos, d

    # --------------------------------------------------------------- sample
    def output(self):
        """Readings of sample ``k``.

        Returns
        -------
        y_osem : numpy.ndarray, shape (6,)
            OSEM readings F1..SD [m] (with noise, cage motion and fault as configured).
        truth : numpy.ndarray, shape (n,)
            Every stage's Euler displacement ``M0.L ... L3.Y`` [m, rad].
        """
        self._ensure_init()
        i, (truth_d, y_d, _) = self._disturbance_now()
        truth = self._C @ self._x + truth_d[i]
        return self._fault.apply(self._T @ truth[self._top] + y_d[i], self.k, self.fs), truth

    def suspoint(self):
        """Suspension-point displacement of sample ``k`` (6,) [m, rad], as applied."""
        return self._ground_now(self._noise_now()[1])

    def _check_drive(self, coil_forces):
        if type(coil_forces) is np.ndarray and coil_forces.shape == (6,) and \
                coil_forces.dtype == np.float64 and all_finite(coil_forces):
            return coil_forces   # the common case, decided in one reduction
        try:
            u = np.asarray(coil_forces, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"coil forces must be 6 numbers [N], got {coil_forces!r}") \
                from None
        if u.shape != (6,):
            raise ValueError(f"coil forces must have shape (6,) (F1..SD), got {u.shape}")
        if not np.all(np.isfinite(u)):
            bad = [OSEM_NAMES[i] for i in np.flatnonzero(~np.isfinite(u))]
            raise ValueError(f"coil forces not finite for {bad}; sample not advanced")
        return u

    def step(self, coil_forces):
        """Hold the coil forces over ``[k, k+1)`` and advance to sample ``k + 1``.

        Parameters
        ----------
        coil_forces : array_like, shape (6,)
            Coil forces F1..SD [N] along the OSEM axes.

        Raises
        ------
        ValueError
            Wrong shape or non-finite value; the state and sample index are untouched.
        """
        u = self._check_drive(coil_forces)
        self._ensure_init()
        i, (_, _, x_d) = self._disturbance_now()
        x = self._A @ self._x + self._B_coil @ u + x_d[i]
        if self._has_step:          # adding the zero vector would change no bit
            x += self._b_step
        self._x = x
        self.k += 1
        self._buf_pos += 1

    # ---------------------------------------------------------------- kicks
    def _force_index(self, dof):
        if not isinstance(dof, str):
            raise ValueError(f"kick DOF must be a string, got {dof!r}")
        name = f"{self.osem_stage}.{dof}" if dof in DOFS else dof
        if name not in self.force_names:
            raise ValueError(f"unknown kick DOF {dof!r}: use one of {DOFS} (top mass) or a "
                             f"channel {self.force_names[0]} ... {self.force_names[-1]}")
        return self.force_names.index(name)

    def kick(self, dof, size, kind="impulse"):
        """Kick a generalised coordinate at the current sample.

        Parameters
        ----------
        dof : str
            ``'L' ... 'Y'`` (top mass, Euler basis) or a channel name such as ``'L3.P'``.
        size : float
            Impulse [N s, N m s] or step force [N, N m].
        kind : {'impulse', 'step'}
            Impulse: velocity increment ``M^-1 e size`` now (exact for the ZOH model).
            Step: a force held from this sample on (adds to earlier steps).

        Raises
        ------
        ValueError
            Unknown DOF or kind, non-finite size; nothing is changed.
        """
        i = self._force_index(dof)
        if kind not in KICK_KINDS:
            raise ValueError(f"kick kind must be one of {KICK_KINDS}, got {kind!r}")
        try:
            s = float(size)
        except (TypeError, ValueError):
            raise ValueError(f"kick size must be a number, got {size!r}") from None
        if not np.isfinite(s):
            raise ValueError(f"kick size must be finite, got {size!r}")
        self._ensure_init()
        if kind == "impulse":
            self._x = self._x + self._B_cont[:, i] * s
        else:
            self._step_force[i] += s
            self._b_step = self._B_force @ self._step_force
            self._has_step = True

    def clear_steps(self):
        """Remove all step forces (from the current sample on)."""
        self._step_force[:] = 0.0
        self._b_step = np.zeros(self.nx)
        self._has_step = False

    # ---------------------------------------------------------- block helpers
    def run_block(self, coil_forces):
        """Read, then drive, for each row of a block of coil forces.

        Parameters
        ----------
        coil_forces : array_like, shape (m, 6)
            Drive of samples ``k ... k+m-1`` [N]. Checked whole before the first step.

        Returns
        -------
        y_osem : numpy.ndarray, shape (m, 6)
            Readings of samples ``k ... k+m-1`` (each read before its drive).
        truth : numpy.ndarray, shape (m, n)
        """
        try:
            U = np.asarray(coil_forces, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("coil-force block must be numbers of shape (m, 6)") from None
        if U.ndim != 2 or U.shape[1] != 6:
            raise ValueError("coil-force block must have shape (m, 6)")
        if not np.all(np.isfinite(U)):
            raise ValueError("coil-force block has non-finite values; nothing was run")
        m = U.shape[0]
        Y = np.empty((m, 6))
        X = np.empty((m, len(self.truth_names)))
        for j in range(m):
            Y[j], X[j] = self.output()
            self.step(U[j])
        return Y, X

    def run_open_loop(self, n, coil_forces=None):
        """Run ``n`` samples with a constant drive (zero by default).

        Parameters
        ----------
        n : int
        coil_forces : array_like, shape (6,), optional
            Constant drive [N].

        Returns
        -------
        y_osem : numpy.ndarray, shape (n, 6)
        truth : numpy.ndarray, shape (n, len(truth_names))
        """
        if isinstance(n, bool) or int(n) != n or n < 0:
            raise ValueError(f"number of samples must be an integer >= 0, got {n!r}")
        u = np.zeros(6) if coil_forces is None else self._check_drive(coil_forces)
        return self.run_block(np.tile(u, (int(n), 1)))

    def run_closed_loop(self, controller, n):
        """Run ``n`` samples with a controller in the loop (read at k, drive over [k, k+1)).

        Parameters
        ----------
        controller : object
            With ``step(y_osem) -> coil_forces`` ((6,) [m] -> (6,) [N]).
        n : int

        Returns
        -------
        y_osem : numpy.ndarray, shape (n, 6)
        drive : numpy.ndarray, shape (n, 6)
        truth : numpy.ndarray, shape (n, len(truth_names))

        Raises
        ------
        ValueError
            If the controller returns a bad drive; the samples before it were run.
        """
        if isinstance(n, bool) or int(n) != n or n < 0:
            raise ValueError(f"number of samples must be an integer >= 0, got {n!r}")
        n = int(n)
        Y, U = np.empty((n, 6)), np.empty((n, 6))
        X = np.empty((n, len(self.truth_names)))
        for j in range(n):
            Y[j], X[j] = self.output()
            U[j] = self._check_drive(controller.step(Y[j]))
            self.step(U[j])
        return Y, U, X

    def __repr__(self):
        return (f"PlantSimulator(fs={self.fs:g} Hz, k={self.k}, ground={self._ground}, "
                f"sensor_noise={self._sensor_noise}, seed={self.seed})")
