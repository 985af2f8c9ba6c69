"""Filter-bank damping laws: ``off``, ``velocity`` and the four multi-mode laws.

Every law here is a :class:`Controller`: six SISO channels (L, T, V, R, P, Y) between the
sensing matrix (OSEM -> Euler) and the actuation matrix (Euler -> coils), realised by a
:class:`quad_damping.control.bank.FilterBank`. Channel ``d`` computes the Euler
force/torque::

    e_d = -g_d * K_d(s) * u_d,   g_d = design gain x gain-state multiplier x override

with ``u_d`` the Euler displacement [m, rad] and ``K_d`` the law's filter cascade
(damping law then low-pass). The minus sign makes it negative feedback: a positive
displacement is pushed back.

``off``
    zero drive.
``velocity``
    velocity damping at M0, the baseline of Fig. 7: ``K = s / (1 + s / w_p)`` (an ideal
    derivative rolled off at ``velocity.pole_hz`` so it can be sampled), gain = damping
    coefficient [N s/m or N m s/rad].
``simple``, ``truncated``, ``interrupted``, ``resonant``
    the four multi-mode laws of Sec. VI, each followed by a low-pass of the paper's
    generic type; designs in ``config/multimode_design.yaml``.

:func:`make_filter_law` builds any of them; the registry
(:mod:`quad_damping.control.registry`) names them.
"""

import math

import numpy as np
import scipy.signal

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim.osem import load_osem_geometry

from quad_damping.control.bank import BankError, FilterBank
from quad_damping.control.filters import Cascade, FilterError, FilterModule, discretize
from quad_damping.control.gain_states import (gain_state_multipliers, load_gain_states,
                                              multipliers_from_mapping, read_config)
from quad_damping.control.law import ControllerError

__all__ = [
    "MULTIMODE_LAWS", "FILTER_LAWS", "Controller", "make_filter_law", "load_design",
    "law_cascade", "entry_cascade", "default_matrices", "DESIGN_FILE",
]

#: The multi-mode laws of Sec. VI.
MULTIMODE_LAWS = ("simple", "truncated", "interrupted", "resonant")
#: Every law this module builds.
FILTER_LAWS = ("off", "velocity") + MULTIMODE_LAWS

DESIGN_FILE = "multimode_design.yaml"


def load_design(path=None):
    """Load the multi-mode design file (``config/multimode_design.yaml``).

    Parameters
    ----------
    path : str or Path or dict, optional
        A path, or an already-loaded mapping (returned after validation).

    Returns
    -------
    dict
        With ``design_inputs`` and ``designs`` sections.

    Raises
    ------
    ControllerError
        If the file is missing, is not a mapping or lacks a section.
    """
    d = read_config(path, DESIGN_FILE, "design file",
                    "run `quad-design multimode --dof all --write`")
    if not isinstance(d, dict) or "design_inputs" not in d:
        raise ControllerError("design file must be a mapping with a 'design_inputs' section")
    d.setdefault("designs", {})
    return d


def law_cascade(law, dof, design=None):
    """Continuous filter cascade and design gain of one law's channel.

    Parameters
    ----------
    law : str
        'velocity' or one of ``MULTIMODE_LAWS``.
    dof : str
        'L' ... 'Y'.
    design : dict, optional
        Loaded design (default: the file).

    Returns
    -------
    (Cascade, float)
        The filter ``K_d`` (unit gain modules) and the design gain ``g_d``
        [N/m, N m/rad; for 'velocity' N s/m, N m s/rad].
    """
    if dof not in DOFS:
        raise ControllerError(f"unknown DOF {dof!r}; valid: {', '.join(DOFS)}")
    d = load_design(design)
    designs = d.get("designs") or {}
    if law not in designs or dof not in (designs[law] or {}):
        raise ControllerError(
            f"no design for law {law!r}, DOF {dof}; run `quad-design multimode --dof all --write`")
    entry = designs[law][dof]
    try:
        cascade, gain = entry_cascade(entry)
    except (KeyError, TypeError, FilterError) as exc:
        raise ControllerError(f"design {law}/{dof} is malformed: {exc}") from None
    if not math.isfinite(gain):
        raise ControllerError(f"design {law}/{dof}: gain must be finite")
    return cascade, gain


def entry_cascade(entry):
    """``(Cascade, gain)`` of one saved channel design (``{"modules": [...], "gain": g}``).

    Raises KeyError, TypeError or FilterError for a malformed entry.
    """
    return Cascade([FilterModule.from_dict(m) for m in entry["modules"]]), float(entry["gain"])


class Controller:
    """A damping law over the six Euler channels (see module docstring).

    Parameters
    ----------
    name : str
        Law name (for reports).
    fs : float
        Sample rate [Hz].
    cascades : sequence of 6 Cascade or None
        Continuous filter per DOF (None: the channel is off).
    design_gains : (6,)
        Design gains g_d.
    multipliers : (6,)
        Gain-state multipliers.
    overrides : (6,) or dict, optional
        Per-DOF extra multipliers (default 1).
    sensing, actuation : (6, 6)
        Matrices (OSEM -> Euler, Euler -> coil).
    output_limit_n : float
        Coil force limit [N] (inf: none).
    ramp_time_s : float
        Default ramp for gain changes inside the controller [s].
    """

    def __init__(self, name, fs, cascades, design_gains, multipliers, overrides=None,
                 sensing=None, actuation=None, output_limit_n=math.inf, ramp_time_s=0.0,
                 gain_state_name=None):
        self.name = str(name)
        self.fs = float(fs)
        self.cascades = list(cascades)
        if len(self.cascades) != 6:
            raise ControllerError(f"need 6 cascades, got {len(self.cascades)}")
        self.design_gains = np.asarray(design_gains, dtype=float).copy()
        self.multipliers = np.asarray(multipliers, dtype=float).copy()
        self.overrides = np.ones(6) if overrides is None else multipliers_from_mapping(overrides, "overrides")
        self.gain_state = gain_state_name
        filters = []
        for d, c in zip(DOFS, self.cascades):
            if c is None:
                filters.append(discretize(FilterModule(gain=0.0, name="off"), self.fs))
            else:
                try:
                    filters.append(discretize(c, self.fs))
                except FilterError as exc:
                    raise ControllerError(f"law {self.name!r}, DOF {d}: {exc}") from None
        try:
            self.bank = FilterBank(filters, self.fs, sensing=sensing, actuation=actuation,
                                   gains=-self.total_gains(), output_limit=output_limit_n,
                                   ramp_time_s=ramp_time_s)
        except BankError as exc:
            raise ControllerError(str(exc)) from None

    def total_gains(self):
        """Per-DOF g_d = design x multiplier x override, shape (6,)."""
        return self.design_gains * self.multipliers * self.overrides

    # -- the Law interface (quad_damping.control.law) ----------------------------------
    def reset(self):
        """Zero all filter states and outputs."""
        self.bank.reset()

    def step(self, y_osem):
        """(6,) OSEM readings [m] -> (6,) coil forces [N]."""
        return self.bank.step(y_osem)

    def block(self, Y):
        """(k, 6) -> (k, 6), the same numbers as k calls of :meth:`step`."""
        return self.bank.block(Y)

    @property
    def euler_output(self):
        """Last Euler-basis force/torque (6,) [N, N m]."""
        return self.bank.euler_output

    @property
    def euler_input(self):
        """Last Euler-basis displacement (6,) [m, rad]."""
        return self.bank.euler_input

    @property
    def saturated(self):
        """(6,) bool: coils clipped at the last sample."""
        return self.bank.saturated

    @property
    def faults(self):
        """(6,) bool: channels that held their output at the last sample (non-finite input)."""
        return self.bank.faults

    @property
    def ramping(self):
        """True while a gain change is ramped in the bank."""
        return bool(self.bank.ramping)

    # -- gain changes --------------------------------------------------------------
    def set_gain_state(self, gain_state, ramp_time_s=None, states=None):
        """Ramp to another gain state (name or six multipliers) over ``ramp_time_s``."""
        m = gain_state_multipliers(gain_state, states)
        self.multipliers = m
        self.gain_state = gain_state if isinstance(gain_state, str) else None
        self.bank.set_gains(-self.total_gains(), ramp_time_s=ramp_time_s)

    def set_overrides(self, overrides, ramp_time_s=None):
        """Ramp to new per-DOF override multipliers."""
        self.overrides = multipliers_from_mapping(overrides, "overrides")
        self.bank.set_gains(-self.total_gains(), ramp_time_s=ramp_time_s)

    def settle_to(self, u_euler=None):
        """Set every channel's filter state to its steady state for a constant Euler input.

        Used when a law is switched in with ``new_state='steady'``: a DC offset in the
        OSEM readings then causes no start-up transient.
        """
        u = self.bank.euler_input if u_euler is None else np.asarray(u_euler, float)
        u = np.where(np.isfinite(u), u, 0.0)
        for i, f in enumerate(self.bank.filters):
            self.bank.set_channel_state(i, scipy.signal.sosfilt_zi(f.sos) * u[i])

    def continuous(self, dof):
        """(Cascade, g_d) of one channel, for loop analysis; Cascade None if off."""
        i = DOFS.index(dof)
        return self.cascades[i], float(self.total_gains()[i])

    def __repr__(self):
        return f"Controller({self.name!r}, fs={self.fs}, gains={self.total_gains().tolist()})"


def default_matrices(sensing=None, actuation=None):
    """Sensing (OSEM -> Euler) and actuation (Euler -> coil) matrices, (6, 6) each;
    the nominal ones of ``config/quad_osems.yaml`` for those not given."""
    if sensing is not None and actuation is not None:
        return sensing, actuation
    geo = load_osem_geometry()
    return (geo.sensing_matrix() if sensing is None else sensing,
            geo.actuation_matrix() if actuation is None else actuation)


def make_filter_law(name, fs, gain_state="damping", overrides=None, design=None,
                    sensing=None, actuation=None, output_limit_n=None, ramp_time_s=0.0,
                    gain_states=None):
    """Build one of ``FILTER_LAWS`` (the registry's factory for them).

    Parameters
    ----------
    name : str
        One of ``FILTER_LAWS``.
    fs : float
        Sample rate [Hz], finite and > 0 (the registry checks it).
    gain_state : str, dict or (6,)
        Named state of ``config/gain_states.yaml`` or explicit multipliers.
    overrides : dict or (6,), optional
        Per-DOF extra gain multipliers.
    design : dict or path, optional
        Design file contents (default ``config/multimode_design.yaml``).
    sensing, actuation : (6, 6), optional
        Matrices; default the nominal ones of ``config/quad_osems.yaml``.
    output_limit_n : float, optional
        Coil force limit [N]; default from the gain-state file.
    ramp_time_s : float
        Default ramp of gain changes inside the controller [s].
    gain_states : dict or path, optional
        Gain-state config (default the file).

    Returns
    -------
    Controller

    Raises
    ------
    ControllerError
        A name not in ``FILTER_LAWS``, a missing design or a filter the sample rate
        cannot realise.
    """
    if name not in FILTER_LAWS:
        raise ControllerError(f"{name!r} is not a filter-bank law; these are {', '.join(FILTER_LAWS)}")
    gcfg = load_gain_states(gain_states)
    if output_limit_n is None:
        output_limit_n = float(gcfg.get("output_limit_n", math.inf))
    mult = gain_state_multipliers(gain_state, gcfg)
    sensing, actuation = default_matrices(sensing, actuation)
    if name == "off":
        cascades = [None] * 6
        gains = np.zeros(6)
    else:
        cascades, gains = [], []
        design = load_design(design)      # once, not once per DOF
        for d in DOFS:
            c, g = law_cascade(name, d, design)
            cascades.append(c)
            gains.append(g)
    return Controller(name, fs, cascades, gains, mult, overrides=overrides, sensing=sensing,
                      actuation=actuation, output_limit_n=output_limit_n, ramp_time_s=ramp_time_s,
                      gain_state_name=gain_state if isinstance(gain_state, str) else None)
