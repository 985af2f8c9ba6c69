"""The damping node's law stack: a :class:`~quad_damping.switching.LawSwitcher` with the
node's parameters mapped onto it (no ROS here).

* ``control_law`` -> the switcher's law (cross-faded over ``ramp_time_s``);
* ``gain_state`` -> the switcher's gain state (ramped inside the law);
* ``gain.L`` ... ``gain.Y`` -> per-DOF multipliers on top of the gain state: when any
  differs from 1 (or a non-default gain-state file is configured) the gain state is
  passed to the laws as six explicit multipliers, ``gain_state_multipliers(name) *
  gains``, which every law accepts; with the defaults the name itself is passed, so the
  node builds exactly the controllers that ``quad_damping.closedloop.simulate`` builds.

:meth:`NodeLawStack.check` builds the requested law (so a law that cannot be built is
rejected in the node's on-set callback, with the reason, before anything changes) and
keeps it for the :meth:`switch` that follows.
"""

import math

import numpy as np

from .laws import (DESIGN_FILE, GAIN_STATES_FILE, LAW_NAMES, MULTIMODE_LAWS,
                   ControllerError, gain_state_multipliers, load_gain_states,
                   make_controller)
from .switching import LawSwitcher, SwitchError

__all__ = ["NodeLawStack", "build_switcher"]

_MODAL_DESIGN_FILE = "modal_design.yaml"


class NodeLawStack:
    """Law stack with the interface the damping node drives.

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    law : str
        Initial law (one of ``LAW_NAMES``).
    gain_state : str
        Initial gain state (a name of ``gain_states_file``).
    gains : dict, optional
        Per-DOF multipliers ``{'L': 1.0, ...}``.
    gain_states_file, multimode_design, modal_design : str
        Configuration files (names in ``config/`` or paths).
    """

    def __init__(self, fs, law="off", gain_state="damping", gains=None,
                 gain_states_file=GAIN_STATES_FILE, multimode_design=DESIGN_FILE,
                 modal_design=_MODAL_DESIGN_FILE):
        self.fs = float(fs)
        self.gain_states_file = gain_states_file
        self.multimode_design = None if multimode_design == DESIGN_FILE else multimode_design
        self.modal_design_file = None if modal_design == _MODAL_DESIGN_FILE else modal_design
        self._modal_design = None
        self._states = load_gain_states(None if gain_states_file == GAIN_STATES_FILE
                                        else gain_states_file)
        self._custom_states = gain_states_file != GAIN_STATES_FILE
        self._prebuilt = None
        gains = gains or {}
        gs = self._gain_arg(gain_state, gains)
        self.sw = LawSwitcher(factory=self._factory, fs=self.fs, ramp_time_s=0.0, law=law,
                              gain_state=gs)
        self.law, self.gain_state, self.gains = law, gain_state, dict(gains)

    # ---------------------------------------------------------------- helpers
    def _gain_arg(self, gain_state, gains):
        """What the laws get as gain state: the name, or six explicit multipliers."""
        g = np.array([float(gains.get(d, 1.0)) for d in "LTVRPY"])
        if not self._custom_states and np.all(g == 1.0):
            return gain_state
        m = gain_state_multipliers(gain_state, self._states)
        return tuple(float(v) for v in m * g)

    def _design_for(self, name):
        if name in MULTIMODE_LAWS or name == "velocity":
            return self.multimode_design
        if name in ("modal", "hybrid") and self.modal_design_file is not None:
            if self._modal_design is None:
                from . import modal
                self._modal_design = modal.design_modal(
                    cfg=modal.load_modal_config(self.modal_design_file))
            return self._modal_design
        return None

    def _factory(self, name, gain_state):
        pre = self._prebuilt
        self._prebuilt = None
        if pre is not None and pre[0] == (name, gain_state):
            return pre[1]
        kw = {}
        if self._custom_states and name not in ("modal", "hybrid"):
            kw["gain_states"] = self._states     # the laws' output limit and ramp come from it
        design = self._design_for(name)
        if design is not None:
            kw["design"] = design
        try:
            return make_controller(name, self.fs, gain_state=gain_state, **kw)
        except (ValueError, KeyError, TypeError) as exc:
            raise ControllerError(f"cannot build law {name!r}: {exc}") from None

    # ------------------------------------------------------- node interface
    def check(self, law, gain_state, gains):
        """Reason (str) why this combination cannot run, or None; builds the law."""
        if law not in LAW_NAMES:
            return f"unknown control_law {law!r}; expected one of {LAW_NAMES}"
        if not isinstance(gain_state, str) or gain_state not in self._states["gain_states"]:
            return (f"unknown gain_state {gain_state!r}; expected one of "
                    f"{sorted(self._states['gain_states'])}")
        for d, v in gains.items():
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                return f"gain.{d} must be a finite number >= 0, got {v!r}"
        try:
            gs = self._gain_arg(gain_state, gains)
        except ControllerError as exc:
            return str(exc)
        if law != self.sw.law:
            try:
                self._prebuilt = ((law, gs), self._factory(law, gs))
            except ControllerError as exc:
                return str(exc)
        return None

    def switch(self, law, gain_state, gains, ramp_time_s):
        """Move to ``law`` / ``gain_state`` / ``gains`` bumplessly over ``ramp_time_s``.

        Raises
        ------
        SwitchError
            If the switcher refuses (it then keeps the running law).
        """
        gs = self._gain_arg(gain_state, gains)
        self.sw.switch(law=law, gain_state=gs, ramp_time_s=ramp_time_s)
        self.law, self.gain_state, self.gains = law, gain_state, dict(gains)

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


def build_switcher(fs, p):
    """The damping node's default law stack from its parameter dict ``p``."""
    gains = {d: float(p[f"gain.{d}"]) for d in "LTVRPY"}
    try:
        return NodeLawStack(fs, law=p["control_law"], gain_state=p["gain_state"], gains=gains,
                            gain_states_file=p["gain_states_file"],
                            multimode_design=p["multimode_design"],
                            modal_design=p["modal_design"])
    except (ControllerError, SwitchError) as exc:
        raise ValueError(f"cannot start the law stack: {exc}") from None
