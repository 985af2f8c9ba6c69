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

**Swapping the bundle at run time** (issue 16) takes the same two steps:
:meth:`NodeLawStack.prepare_swap` checks the new bundle
(:func:`quad_damping.control.bundle.match_bundle`: the node's suspension's, or a fitted
suspension's whose ``fitted_from`` is the node's suspension and whose OSEMs are its)
and builds a complete law stack for it (:class:`BundleLaws` and a
:class:`LawSwitcher` running the same law, gain state and gains);
:meth:`NodeLawStack.swap` makes that stack the incoming side of a
:class:`LawSwitcher` cross-fade whose outgoing side is the running stack: the new stack
runs in the shadow on the live readings for one ramp time (from the steady state of
the current Euler input, its laws with a model warm-started on the running stack's
history of readings and applied forces), is faded in over ``ramp_time_s``, and the old
stack is then dropped. During a swap the old stack follows every law / gain request too; a second
swap is refused until the first has ended; a swap during a law switch or gain ramp is
accepted (the old stack's running cross-fade is the outgoing signal). A bundle with the
running designs (same files, same design suspension) hands over at once, the laws and
their state carrying on.
"""

import hashlib
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.paths import config_path
from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import ConfigError

from quad_damping.control.bundle import BundleError, bundle_dir, check_bundle, match_bundle
from quad_damping.control.gain_states import (GAIN_STATES_FILE, gain_state_multipliers,
                                              load_gain_states)
from quad_damping.control.law import ControllerError
from quad_damping.control.modal import design_modal, load_modal_config
from quad_damping.control.multimode import DESIGN_FILE, FILTER_LAWS
from quad_damping.control.registry import LAWS, make_controller
from quad_damping.control.switching import LawSwitcher, SwitchError

__all__ = ["NodeLawStack", "BundleLaws", "LawRequest", "SwapRequest", "build_switcher",
           "bundle_check",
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
    outgoing : LawRequest or None
        During a bundle swap: the same request for the outgoing bundle's stack, which
        keeps running (and following every request) until it is faded out.
    """

    law: str
    gain_state: str
    gains: dict
    gain_arg: Any
    controller: Any = None
    outgoing: Any = None


@dataclass(frozen=True)
class SwapRequest:
    """A validated bundle swap with the incoming bundle's law stack built
    (:meth:`NodeLawStack.prepare_swap`).

    Attributes
    ----------
    designs, previous : pathlib.Path or None
        The incoming and the running bundle directories.
    laws : BundleLaws
        The incoming bundle's laws.
    switcher : LawSwitcher or None
        The incoming stack, running ``request``'s law; None when the incoming bundle's
        designs are the running ones (the running laws then carry on, state and all).
    request : LawRequest
        The law, gain state and gains the incoming stack runs.
    fingerprint : str
        The incoming bundle's fingerprint (``bundle.yaml``).
    suspension : str
        Name of the suspension the incoming bundle was made for.
    fitted : bool
        That suspension is a fit of the node's (accepted by its ``fitted_from``).
    build_time_s : float
        Wall time the validation and the build took [s].
    """

    designs: Any
    previous: Any
    laws: Any
    switcher: Any
    request: LawRequest
    fingerprint: str
    suspension: str
    fitted: bool
    build_time_s: float


def _file_digest(value, default):
    """Content hash of a design-file parameter's file (its value when unreadable)."""
    try:
        p = config_path(default) if value is None else Path(value)
        p = p if p.is_file() else config_path(str(value))
        return hashlib.sha256(Path(p).read_bytes()).hexdigest()
    except OSError:          # FileNotFoundError included
        return f"unreadable:{value}"


class BundleLaws:
    """The laws of one design bundle on the node's suspension: the files, matrices and
    model they are built from (no law state; :class:`NodeLawStack` runs them).

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    suspension, designs, gain_states_file, multimode_design, modal_design
        As :class:`NodeLawStack`'s.
    strict : bool
        Refuse (``ControllerError``, the reason) a bundle that
        :func:`quad_damping.control.bundle.match_bundle` refuses; by default the caller
        has checked it (the node at configure, bring-up) and the designs are built as
        given.

    Attributes
    ----------
    suspension : Suspension or None
        The node's suspension (None: the shipped quad); its OSEM layout gives the laws'
        sensing and actuation.
    bundle : pathlib.Path or None
        The bundle directory (None: the shipped quad's ``config/`` defaults).
    design_suspension : Suspension or None
        The suspension the designs are for: the node's, or a fitted one the bundle was
        made for (its model is the modal laws').
    match : BundleMatch or None
        The bundle check's result.
    """

    def __init__(self, fs, suspension=None, designs=None, gain_states_file=GAIN_STATES_FILE,
                 multimode_design=DESIGN_FILE, modal_design=MODAL_DESIGN_FILE, strict=False):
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
        self.match = None
        design = self.suspension
        if self.bundle is not None:
            self.match = match_bundle(self.bundle, self.suspension or qsus.DEFAULT_SUSPENSION,
                                      self.fs)
            if self.match.reason and strict:
                raise ControllerError(self.match.reason)
            design = self.match.design or design
        self.design_suspension = design
        gain_states_file = _in_bundle(gain_states_file, GAIN_STATES_FILE, self.bundle)
        multimode_design = _in_bundle(multimode_design, DESIGN_FILE, self.bundle)
        modal_design = _in_bundle(modal_design, MODAL_DESIGN_FILE, self.bundle)
        # the suspension's own matrices and model, unless it is the shipped quad (whose
        # are the laws' defaults: nothing is passed, the controllers are the same); the
        # model is that of the suspension the designs are for (a fitted one's own), the
        # matrices the node's (a fit moves no OSEM: match_bundle)
        self._matrices = self.suspension.matrices() if own else None
        self._model = design.model if design is not None and not design.is_default else None
        self.gain_states_file = gain_states_file
        self.multimode_design = None if multimode_design == DESIGN_FILE else multimode_design
        self.modal_design_file = None if modal_design == MODAL_DESIGN_FILE else modal_design
        self._modal_design = None
        try:
            self._states = load_gain_states(None if gain_states_file == GAIN_STATES_FILE
                                            else gain_states_file)
        except (ValueError, KeyError, TypeError, OSError, yaml.YAMLError) as exc:
            raise ControllerError(f"gain_states_file {gain_states_file}: {exc}") from None
        self._custom_states = gain_states_file != GAIN_STATES_FILE

    @property
    def directory(self):
        """The bundle directory, resolved (the shipped quad's: ``config/``), or None."""
        try:
            return self.bundle or bundle_dir(self.suspension or qsus.DEFAULT_SUSPENSION)
        except (BundleError, ConfigError):
            return None

    def design_key(self):
        """What the laws built here are made of (file contents, the design suspension's
        fingerprint, the matrices): two bundles with equal keys build the same laws."""
        return (self._custom_states, self.multimode_design is None,
                self.modal_design_file is None,
                _file_digest(self.gain_states_file, GAIN_STATES_FILE),
                _file_digest(self.multimode_design, DESIGN_FILE),
                _file_digest(self.modal_design_file, MODAL_DESIGN_FILE),
                None if self._model is None else self.design_suspension.fingerprint(self.fs),
                None if self._matrices is None else tuple(m.tobytes() for m in self._matrices))

    def gain_arg(self, gain_state, gains):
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
        if self._matrices is not None and name in LAWS:
            kw["sensing"], kw["actuation"] = self._matrices
        if name == "hybrid" and self.multimode_design is not None:
            kw["multimode_design"] = self.multimode_design
        try:
            design = self._design_for(name)    # a design file that does not parse: refused
            if design is not None:
                kw["design"] = design
            return make_controller(name, self.fs, gain_state=gain_state, **kw)
        except (ValueError, KeyError, TypeError, OSError, yaml.YAMLError) as exc:
            raise ControllerError(f"cannot build law {name!r}: {exc}") from None

    def build(self, name, gain_state="damping"):
        """A law built from this bundle; raises ControllerError with the reason."""
        return self._build(name, gain_state)

    def request(self, law, gain_state, gains, running=None):
        """Validate a request and build its law unless it is ``running``.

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
        gs = self.gain_arg(gain_state, gains)
        built = self._build(law, gs) if law != running else None
        return LawRequest(law, gain_state, dict(gains), gs, built)


class _Side:
    """A law stack (its switcher) seen as one law: a side of a bundle swap's cross-fade,
    so that the swap is a :class:`LawSwitcher` switch from one stack to the other."""

    def __init__(self, sw, name):
        self.sw, self.name = sw, name

    def step(self, y):
        return self.sw.step(y)

    def block(self, Y):
        return self.sw.block(Y)

    def reset(self):
        self.sw.reset()

    def settle_to(self, u_euler=None):
        self.sw.active.settle_to(u_euler)

    def observe_applied(self, u_euler):
        # the fade's mix is what reached the coils: the side's history and models learn it
        self.sw.observe_applied(u_euler)

    def warm_start(self, Y, U):
        # the incoming stack inherits the running stack's history (and warm-starts on it)
        self.sw.warm_start(Y, U)

    @property
    def euler_input(self):
        return self.sw.active.euler_input

    @property
    def euler_output(self):
        return self.sw.euler_output

    @property
    def saturated(self):
        return self.sw.saturated

    @property
    def faults(self):
        return self.sw.faults

    @property
    def ramping(self):
        return self.sw.ramping


@dataclass
class _Swap:
    """A running bundle swap: the outgoing stack and the cross-fade."""

    laws: Any              # the outgoing bundle's laws
    sw: Any                # the outgoing stack (still following every request)
    fader: Any             # LawSwitcher from _Side(outgoing) to _Side(incoming)
    left: int              # samples to the end (pre-roll + fade), for reporting
    steps: int = 0


#: Gain state of the swap's fader (never changed: the sides carry their own).
_UNITY = (1.0,) * 6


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
        in the bundle first, also in a bundle swapped in later).
    suspension : str, path or Suspension, optional
        The plant (default the shipped quad).
    designs : str or path, optional
        The design bundle (default the suspension's own; for the shipped quad with
        neither given, the files of ``config/``).

    Attributes
    ----------
    laws : BundleLaws
        The running bundle's laws (the incoming one's during a swap); its attributes
        (``bundle``, ``suspension``, ``design_suspension``, ``multimode_design`` ...) are
        the stack's too.
    sw : LawSwitcher
        The running (incoming, during a swap) bundle's law switcher.
    swaps : int
        Bundle swaps started.
    """

    def __init__(self, fs, law="off", gain_state="damping", gains=None,
                 gain_states_file=GAIN_STATES_FILE, multimode_design=DESIGN_FILE,
                 modal_design=MODAL_DESIGN_FILE, suspension=None, designs=None):
        self.fs = float(fs)
        self._files = {"gain_states_file": gain_states_file,
                       "multimode_design": multimode_design, "modal_design": modal_design}
        self.laws = BundleLaws(self.fs, suspension, designs, **self._files)
        gains = dict(gains or {})
        self.sw = LawSwitcher(factory=self.laws._build, fs=self.fs, ramp_time_s=0.0, law=law,
                              gain_state=self.laws.gain_arg(gain_state, gains))
        self.law, self.gain_state, self.gains = law, gain_state, gains
        self._swap = None
        self.swaps = 0

    def __getattr__(self, name):
        # the running bundle's attributes (bundle, suspension, _matrices, ...)
        laws = self.__dict__.get("laws")
        if laws is None:
            raise AttributeError(name)
        return getattr(laws, name)

    def build(self, name, gain_state="damping"):
        """A law built as the stack builds it (the bundle's designs, the suspension's
        matrices and model); raises ControllerError with the reason."""
        return self.laws.build(name, gain_state)

    # ------------------------------------------------------- node interface
    def prepare(self, law, gain_state, gains):
        """Validate a request and build its incoming law; nothing changes yet.

        During a bundle swap the request is prepared for both stacks (the outgoing one
        follows every request until it is faded out, so that a ramp to zero, say, takes
        its own time and not the rest of the swap).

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
        req = self.laws.request(law, gain_state, gains, self.sw.law)
        if self._swap is None:
            return req
        try:
            out = self._swap.laws.request(law, gain_state, gains, self._swap.sw.law)
        except ControllerError as exc:
            raise ControllerError(f"{exc} (in the outgoing bundle {self._swap.laws.directory}, "
                                  "still faded out)") from None
        return replace(req, outgoing=out)

    def check(self, law, gain_state, gains):
        """Reason (str) why this request cannot run, or None (see :meth:`prepare`)."""
        try:
            self.prepare(law, gain_state, gains)
        except ControllerError as exc:
            return str(exc)
        return None

    @staticmethod
    def _apply(sw, request, ramp_time_s):
        sw.switch(law=request.law, gain_state=request.gain_arg, ramp_time_s=ramp_time_s,
                  controller=request.controller if request.law != sw.law else None)

    def switch(self, request, ramp_time_s):
        """Apply a prepared request bumplessly over ``ramp_time_s`` [s].

        Raises
        ------
        SwitchError
            If the switcher refuses (it then keeps the running law), or the request was
            prepared before the running bundle swap began.
        """
        if self._swap is not None and request.outgoing is None:
            raise SwitchError("the request was prepared before the bundle swap began; "
                              "prepare it again")
        self._apply(self.sw, request, ramp_time_s)
        if self._swap is not None:
            self._apply(self._swap.sw, request.outgoing, ramp_time_s)
        self.law, self.gain_state, self.gains = request.law, request.gain_state, dict(request.gains)

    # ------------------------------------------------------------ bundle swap
    @property
    def swapping(self):
        """True while a bundle swap runs (pre-roll and cross-fade)."""
        return self._swap is not None

    @property
    def swap_time_left_s(self):
        """Time to the end of the running bundle swap [s] (0 when none runs)."""
        return 0.0 if self._swap is None else max(self._swap.left, 0) / self.fs

    def prepare_swap(self, designs, law=None, gain_state=None, gains=None):
        """Validate a new bundle and build its law stack; nothing changes yet.

        Parameters
        ----------
        designs : str or path
            The new bundle directory ('' or None: the suspension's own).
        law, gain_state, gains : optional
            What the new stack runs (default: the running request's).

        Returns
        -------
        SwapRequest

        Raises
        ------
        ControllerError
            With the reason: another swap running, the bundle refused
            (:func:`quad_damping.control.bundle.match_bundle`: one line naming both
            suspensions), a file or law that cannot be built.
        """
        t0 = time.perf_counter()
        if self._swap is not None:
            raise ControllerError(
                f"a bundle swap to {self.laws.directory} is running "
                f"({self.swap_time_left_s:.3g} s left): swap again when it has ended")
        if not designs:             # '' = the suspension's own bundle
            try:
                designs = bundle_dir(self.laws.suspension or qsus.DEFAULT_SUSPENSION)
            except (BundleError, ConfigError) as exc:
                raise ControllerError(str(exc)) from None
        law = self.law if law is None else law
        gain_state = self.gain_state if gain_state is None else gain_state
        gains = self.gains if gains is None else dict(gains)
        new = BundleLaws(self.fs, self.laws.suspension, designs, strict=True, **self._files)
        if new.design_key() == self.laws.design_key():
            # the same designs: the running laws are the new bundle's laws already
            req, sw = new.request(law, gain_state, gains, self.sw.law), None
        else:
            req = new.request(law, gain_state, gains, running=law)     # built by the switcher
            try:
                sw = LawSwitcher(factory=new._build, fs=self.fs, ramp_time_s=0.0, law=law,
                                 gain_state=req.gain_arg)
            except SwitchError as exc:
                raise ControllerError(str(exc)) from None
        m = new.match
        return SwapRequest(new.bundle, self.laws.directory, new, sw, req, m.fingerprint, m.name,
                           m.fitted, time.perf_counter() - t0)

    def swap(self, request, ramp_time_s):
        """Start a prepared bundle swap: the incoming stack runs in the shadow on the
        live OSEM readings for one ramp time (from the steady state of the current Euler
        input), then is cross-faded in over ``ramp_time_s`` [s] (0: at once), as a law
        switch is (:class:`LawSwitcher`); the outgoing stack is then dropped. Bundles of
        the same designs (:meth:`BundleLaws.design_key`) hand over at once: the running
        laws carry on, the drive unchanged to the bit.

        Raises
        ------
        SwitchError
            A bad ramp time, or another swap running; nothing changed.
        """
        try:
            ramp = float(ramp_time_s)
        except (TypeError, ValueError):
            raise SwitchError(f"ramp time must be a number of seconds, got {ramp_time_s!r}") from None
        if not (math.isfinite(ramp) and ramp >= 0.0):
            raise SwitchError(f"ramp time must be finite and >= 0 s, got {ramp_time_s!r}")
        if self._swap is not None:
            raise SwitchError(f"a bundle swap to {self.laws.directory} is running")
        r = request.request
        if request.switcher is None:
            if r.law != self.sw.law or r.gain_arg != self.sw.gain_state:
                self._apply(self.sw, r, ramp)
            self.laws = request.laws
        else:
            out = _Side(self.sw, "outgoing")
            fader = LawSwitcher(factory=lambda name, gs: out, fs=self.fs, ramp_time_s=0.0,
                                law=out.name, gain_state=_UNITY, history_s=self.sw.history_s,
                                history=self.sw.history())
            fader.switch(law="incoming", ramp_time_s=ramp,
                         controller=_Side(request.switcher, "incoming"))
            self._swap = _Swap(self.laws, self.sw, fader, 2 * int(round(ramp * self.fs)))
            self.laws, self.sw = request.laws, request.switcher
            if fader.fade == 1.0:           # ramp 0: at once
                self._swap = None
        self.law, self.gain_state, self.gains = r.law, r.gain_state, dict(r.gains)
        self.swaps += 1

    # ------------------------------------------------------------ per sample
    def step(self, y):
        """(6,) OSEM readings [m] -> (6,) coil forces [N]."""
        s = self._swap
        if s is None:
            return self.sw.step(y)
        u = s.fader.step(y)
        s.steps += 1
        s.left -= 1
        if s.fader.fade == 1.0:      # faded in: the outgoing stack is dropped
            self._swap = None
        return u

    @property
    def euler_output(self):
        """Euler-basis force/torque of the last sample (6,) [N, N m]."""
        s = self._swap
        if s is None:
            return self.sw.euler_output
        return s.fader.euler_output if s.steps else s.sw.euler_output

    @property
    def ramping(self):
        """True during a cross-fade, a gain ramp or a bundle swap."""
        return self._swap is not None or self.sw.ramping

    def reset(self):
        """Reset the active law; cancel a cross-fade (a bundle swap ends at once: the
        incoming stack is kept, reset)."""
        self._swap = None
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
