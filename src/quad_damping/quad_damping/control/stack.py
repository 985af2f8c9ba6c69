"""The damping node's law stack: a :class:`~quad_damping.control.switching.LawSwitcher`
with the node's parameters mapped onto it (no ROS here).

* ``control_law`` -> the switcher's law (cross-faded over ``ramp_time_s``);
* ``gain_state`` -> the switcher's gain state (ramped inside the law);
* ``gain.L`` ... ``gain.Y`` -> per-DOF multipliers on top of the gain state: when any
  differs from 1 (or a non-default gain-state file is configured) the gain state is
  passed to the laws as six explicit multipliers, ``gain_state_multipliers(name) *
  gains``, which every law accepts; with the defaults the name itself is passed, so the
  node builds exactly the controllers that ``quad_damping.design.closedloop.simulate``
  builds.

The suspension and its design bundle: with ``suspension`` (a YAML path or a name in
``config/``) and ``designs`` (a bundle directory, default the suspension's own) the
design files are the bundle's (a file parameter left at its default name is looked up
in the bundle first), every law gets the suspension's own sensing and actuation
matrices and the modal laws its model. For the shipped quad with its shipped bundle
nothing is passed that the defaults would not give, so the node builds exactly the
controllers of ``closedloop.simulate``. :func:`bundle_check` is the node's configure-time
check that the bundle is the suspension's (:func:`quad_damping.control.bundle.check_bundle`).

A change is validated and applied in two steps, as a ROS node's parameter callbacks
are: :meth:`NodeLawStack.prepare` checks the request and builds the incoming law (so
a law that cannot be built is refused, with the reason, before anything changes) and
returns a :class:`LawRequest`; :meth:`NodeLawStack.switch` applies that request.
"""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.paths import config_path
from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import ConfigError

from quad_damping.control.bundle import BundleError, bundle_dir, check_bundle
from quad_damping.control.gain_states import (GAIN_STATES_FILE, gain_state_multipliers,
                                              load_gain_states)
from quad_damping.control.law import ControllerError
from quad_damping.control.modal import design_modal, load_modal_config
from quad_damping.control.multimode import DESIGN_FILE, FILTER_LAWS
from quad_damping.control.registry import LAWS, make_controller
from quad_damping.control.switching import LawSwitcher, SwitchError

__all__ = ["NodeLawStack", "LawRequest", "build_switcher", "bundle_check",
           "MODAL_DESIGN_FILE", "MAX_GAIN_MULTIPLIER"]

MODAL_DESIGN_FILE = "modal_design.yaml"
#: Largest per-DOF gain multiplier a request may set: 100x the design is far outside any
#: stable loop, and a bound keeps design gain x multiplier finite (gain.L = 1e308 used to
#: pass validation, then overflow the filter bank's gains and kill the node).
MAX_GAIN_MULTIPLIER = 100.0


@dataclass(frozen=True)
class LawRequest:
    """A validated law / gain-state / gains request, with its incoming law built.

    Attributes
    ----------
    law, gain_state : str
    gains : dict
        ``{dof: multiplier}``.
    gain_arg : str or tuple of 6 float
        What the laws get as their gain state.
    controller : Law or None
        The incoming law when ``law`` differs from the running one (None otherwise).
    """

    law: str
    gain_state: str
    gains: dict
    gain_arg: Any
    controller: Any = None


class NodeLawStack:
    """Law stack with the interface the damping node drives.

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    law : str
        Initial law (a key of ``quad_damping.control.registry.LAWS``).
    gain_state : str
        Initial gain state (a name of ``gain_states_file``).
    gains : dict, optional
        Per-DOF multipliers ``{'L': 1.0, ...}``.
    gain_states_file, multimode_design, modal_design : str
        Configuration files (names in ``config/`` or paths; a default name is looked up
        in the bundle first).
    suspension : str, path or Suspension, optional
        The plant (default the shipped quad).
    designs : str or path, optional
        The design bundle (default the suspension's own; for the shipped quad with
        neither given, the files of ``config/``).
    """

    def __init__(self, fs, law="off", gain_state="damping", gains=None,
                 gain_states_file=GAIN_STATES_FILE, multimode_design=DESIGN_FILE,
                 modal_design=MODAL_DESIGN_FILE, suspension=None, designs=None):
        self.fs = float(fs)
        try:
            self.suspension = None if not suspension else qsus.load(suspension)
        except ConfigError as exc:
            raise ControllerError(f"suspension: {exc}") from None
        own = self.suspension is not None and not self.suspension.is_default
        self.bundle = None
        if designs or own:
            try:
                self.bundle = bundle_dir(self.suspension or qsus.DEFAULT_SUSPENSION, designs)
            except (BundleError, ConfigError) as exc:
                raise ControllerError(str(exc)) from None
        gain_states_file = _in_bundle(gain_states_file, GAIN_STATES_FILE, self.bundle)
        multimode_design = _in_bundle(multimode_design, DESIGN_FILE, self.bundle)
        modal_design = _in_bundle(modal_design, MODAL_DESIGN_FILE, self.bundle)
        # the suspension's own matrices and model, unless it is the shipped quad (whose
        # are the laws' defaults: nothing is passed, the controllers are the same)
        self._matrices = self.suspension.matrices() if own else None
        self._model = self.suspension.model if own else None
        self.gain_states_file = gain_states_file
        self.multimode_design = None if multimode_design == DESIGN_FILE else multimode_design
        self.modal_design_file = None if modal_design == MODAL_DESIGN_FILE else modal_design
        self._modal_design = None
        self._states = load_gain_states(None if gain_states_file == GAIN_STATES_FILE
                                        else gain_states_file)
        self._custom_states = gain_states_file != GAIN_STATES_FILE
        gains = gains or {}
        gs = self._gain_arg(gain_state, gains)
        self.sw = LawSwitcher(factory=self._build, fs=self.fs, ramp_time_s=0.0, law=law,
                              gain_state=gs)
        self.law, self.gain_state, self.gains = law, gain_state, dict(gains)

    # ---------------------------------------------------------------- helpers
    def _gain_arg(self, gain_state, gains):
        """What the laws get as gain state: the name, or six explicit multipliers."""
        g = np.array([float(gains.get(d, 1.0)) for d in DOFS])
        if not self._custom_states and np.all(g == 1.0):
            return gain_state
        m = gain_state_multipliers(gain_state, self._states)
        return tuple(float(v) for v in m * g)

    def _design_for(self, name):
        if name in FILTER_LAWS:
            return self.multimode_design
        if name in ("modal", "hybrid") and (self.modal_design_file is not None
                                            or self._model is not None):
            if self._modal_design is None:
                self._modal_design = design_modal(
                    model=self._model, cfg=load_modal_config(self.modal_design_file))
            return self._modal_design
        return None

    def _build(self, name, gain_state):
        kw = {}
        if self._custom_states and name in FILTER_LAWS + ("modal", "hybrid"):
            kw["gain_states"] = self._states     # the laws' output limit and ramp come from it
        design = self._design_for(name)
        if design is not None:
            kw["design"] = design
        if name == "hybrid" and self.multimode_design is not None:
            kw["multimode_design"] = self.multimode_design
        if self._matrices is not None and name in LAWS:
            kw["sensing"], kw["actuation"] = self._matrices
        try:
            return make_controller(name, self.fs, gain_state=gain_state, **kw)
        except (ValueError, KeyError, TypeError) as exc:
            raise ControllerError(f"cannot build law {name!r}: {exc}") from None

    def build(self, name, gain_state="damping"):
        """A law built as the stack builds it (the bundle's designs, the suspension's
        matrices and model); raises ControllerError with the reason."""
        return self._build(name, gain_state)

    # ------------------------------------------------------- node interface
    def prepare(self, law, gain_state, gains):
        """Validate a request and build its incoming law; nothing changes yet.

        Parameters
        ----------
        law : str
        gain_state : str
        gains : dict
            ``{dof: multiplier}``, each finite and >= 0.

        Returns
        -------
        LawRequest

        Raises
        ------
        ControllerError
            With the reason the request cannot run.
        """
        if not isinstance(law, str) or law not in LAWS:
            raise ControllerError(f"unknown control_law {law!r}; expected one of {tuple(LAWS)}")
        if not isinstance(gain_state, str) or gain_state not in self._states["gain_states"]:
            raise ControllerError(f"unknown gain_state {gain_state!r}; expected one of "
                                  f"{sorted(self._states['gain_states'])}")
        for d, v in gains.items():
            if d not in DOFS:
                raise ControllerError(f"unknown gain DOF {d!r}; valid: {', '.join(DOFS)}")
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v)
                                           and 0 <= v <= MAX_GAIN_MULTIPLIER):
                raise ControllerError(f"gain.{d} must be a number in [0, {MAX_GAIN_MULTIPLIER:g}],"
                                      f" got {v!r}")
        gs = self._gain_arg(gain_state, gains)
        built = self._build(law, gs) if law != self.sw.law else None
        return LawRequest(law, gain_state, dict(gains), gs, built)

    def check(self, law, gain_state, gains):
        """Reason (str) why this request cannot run, or None (see :meth:`prepare`)."""
        try:
            self.prepare(law, gain_state, gains)
        except ControllerError as exc:
            return str(exc)
        return None

    def switch(self, request, ramp_time_s):
        """Apply a prepared request bumplessly over ``ramp_time_s`` [s].

        Raises
        ------
        SwitchError
            If the switcher refuses (it then keeps the running law).
        """
        self.sw.switch(law=request.law, gain_state=request.gain_arg, ramp_time_s=ramp_time_s,
                       controller=request.controller if request.law != self.sw.law else None)
        self.law, self.gain_state, self.gains = request.law, request.gain_state, dict(request.gains)

    def step(self, y):
        """(6,) OSEM readings [m] -> (6,) coil forces [N]."""
        return self.sw.step(y)

    @property
    def euler_output(self):
        """Euler-basis force/torque of the last sample (6,) [N, N m]."""
        return self.sw.euler_output

    @property
    def ramping(self):
        """True during a cross-fade or gain ramp."""
        return self.sw.ramping

    def reset(self):
        """Reset the active law; cancel a cross-fade."""
        self.sw.reset()


def _in_bundle(value, default, bundle):
    """A file parameter: its default name stands for the bundle's file of that name
    when the bundle has one other than ``config/``'s own; anything else is kept."""
    if bundle is None or value != default:
        return value
    p = (bundle / default).resolve()
    if not p.is_file():
        return value
    try:
        if p == config_path(default).resolve():
            return value
    except FileNotFoundError:
        pass
    return str(p)


def bundle_check(fs, p):
    """Why the damping node's parameters ``p`` must not run at ``fs`` [Hz], or None.

    The bundle (``p['designs']``, default the suspension's own) must be the one made
    for ``p['suspension']`` (:func:`quad_damping.control.bundle.check_bundle`); one line
    naming both suspensions when it is not.
    """
    sus = p.get("suspension") or qsus.DEFAULT_SUSPENSION
    try:
        d = bundle_dir(sus, p.get("designs") or None)
    except (BundleError, ConfigError) as exc:
        return str(exc)
    return check_bundle(d, sus, fs)


def build_switcher(fs, p):
    """The damping node's default law stack from its parameter dict ``p``."""
    gains = {d: float(p[f"gain.{d}"]) for d in DOFS}
    try:
        return NodeLawStack(fs, law=p["control_law"], gain_state=p["gain_state"], gains=gains,
                            gain_states_file=p["gain_states_file"],
                            multimode_design=p["multimode_design"],
                            modal_design=p["modal_design"],
                            suspension=p.get("suspension") or None,
                            designs=p.get("designs") or None)
    except (ControllerError, SwitchError) as exc:
        raise ValueError(f"cannot start the law stack: {exc}") from None
