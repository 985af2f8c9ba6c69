"""Damping node: runs the chosen control law on ``osem`` and publishes ``drive``.

Subscribes ``osem`` (sensor_msgs/JointState, position [m]); publishes ``drive``
(JointState, effort = coil force [N], stamped with the ``osem`` sample it answers),
``damping/wrench`` (geometry_msgs/WrenchStamped, Euler-basis top-mass force/torque),
``events`` (law and gain changes) and ``/diagnostics``. ``osem`` and ``drive`` carry the
channel names of the ``suspension``'s OSEM layout, in its order (``osem_names``: the
quad's F1..SD, the small triple's T1 T2 T3 LF RT SD); an ``osem`` with other names is
refused as malformed, the reason naming the expected set.

Parameters (validated in the on-set callback, rejected with a reason and nothing
changed; applied in the post-set callback):

============================ ========================================================
``control_law``              off, velocity, simple, truncated, interrupted, resonant,
                             modal, hybrid; a change cross-fades over ``ramp_time_s``
``gain_state``               a named set of gains from ``gain_states_file``
``damping_enabled``          false ramps the drive to zero over
                             ``disable_ramp_time_s`` (the supervisor's SAFE and TRIPPED),
                             true ramps the chosen law back in over ``ramp_time_s``
``ramp_time_s``              duration of every cross-fade [s], >= 0
``output_limit_n``           coil force limit [N], > 0
``gain.L`` ... ``gain.Y``    per-DOF gain multipliers (finite, >= 0)
``stale_timeout_s``          no ``osem`` for this long: drives ramp to zero [s], > 0
``stale_wall_timeout_s``     the same on the wall clock (a dead lockstep simulator stops
                             the node clock) [s], > 0; bring-up raises it to its maximum
                             once a lockstep simulator has ended its run
``stamp_window_s``           osem stamps out of step with the node clock by more are
                             dropped, read-only [s]
``osem_range_m``             readings beyond +-range are implausible: held at the last
                             good value, read-only [m]
``osem_reliability``         osem subscription: reliable | best_effort, read-only
``drive_reliability``        drive/wrench publishers: reliable | best_effort, read-only
``sample_rate_hz``           read-only [Hz]
``law_schedule``             scheduled switches ``'T:LAW,...'``, applied at the first
                             sample stamped at or after T (seconds after the first
                             answered sample's stamp), read-only
``suspension``               the plant: a YAML path or a name in config/, read-only
``designs``                  its design bundle (default the suspension's own); checked
                             at configure: a bundle made for another suspension (or a
                             lower rate) fails the configure; a change at run time swaps
                             the bundle (checked, its law stack built, then cross-faded
                             in over ``ramp_time_s`` after a pre-roll of as long; a
                             bundle for another suspension is refused with the reason)
``gain_states_file`` ...     design files (in the bundle), read-only
``excitation``               off | multisine | sweep | noise: a kind injects one record
                             of :class:`quad_damping.control.excitation.ExcitationGenerator`
                             (``excitation_*`` settings) added to the law's output before
                             the guard; off ramps it out; the node sets it back to off
                             at the end (docs/nodes.md, "Excitation")
============================ ========================================================

Every numeric parameter's descriptor carries its range (``parameters.DAMPING_RANGES``).
No input kills the node: every problem with a sample (stamp, order, rate, gaps, values)
is handled by the guard, counted and reported on ``/diagnostics`` (docs/nodes.md, fault
table); an exception inside the law is caught, the drive zeroed, the law reset and the
error logged and counted (``controller_error``).

The control law itself lives in :mod:`quad_damping.control` (registry, law stack,
switcher); the input/output guard in :mod:`quad_damping.control.drive_guard`. This
module only converts messages and parameters.
"""

import math
import time
import traceback
from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import ReliabilityPolicy
from std_srvs.srv import SetBool
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import DOFS, OSEM_NAMES, TOPICS, frame_id
from quad_msgs_tools.node_runtime import (accept_integers_for_floats, event_qos, publish_status,
                                          raw_publish, run_nodes_main, sample_qos,
                                          steady_clock, undeclared_overrides)

from quad_plant_sim import suspension as qsus

from quad_damping.control.drive_guard import STAMP_LIMIT_S, DriveGuard, GuardIssue
from quad_damping.control.excitation import ExcitationGenerator, ExcitationSpec
from quad_damping.control.law import ControllerError
from quad_damping.control.registry import law_names
from quad_damping.control.stack import MAX_GAIN_MULTIPLIER, build_switcher, bundle_check
from quad_damping.nodes.parameters import (DAMPING_CHOICES, DAMPING_DEFAULTS, DAMPING_GAINS,
                                           DAMPING_RANGES, DAMPING_READ_ONLY, DAMPING_RUNTIME,
                                           DAMPING_SAFETY, descriptor, parse_law_schedule)

__all__ = ["DampingNode", "main", "DEFAULTS", "SAFETY_PARAMETERS"]

_READ_ONLY, _RUNTIME, _GAINS = DAMPING_READ_ONLY, DAMPING_RUNTIME, DAMPING_GAINS
#: Every declared parameter with its default (config/suite_params.yaml).
DEFAULTS = DAMPING_DEFAULTS
#: Parameters a params file given to bring-up must set.
SAFETY_PARAMETERS = DAMPING_SAFETY


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _channel_names(suspension):
    """The ``osem`` / ``drive`` channel names of ``suspension``: its OSEM layout's
    ``names`` in their order (``OSEM_NAMES`` for the quad). A suspension that does not
    load gives ``OSEM_NAMES``: the configure then fails on it with the reason."""
    try:
        return tuple(qsus.load(suspension or qsus.DEFAULT_SUSPENSION).geometry.names)
    except (ValueError, OSError):          # ConfigError is a ValueError
        return tuple(OSEM_NAMES)


def _descriptor(name, text, read_only):
    """The parameter's descriptor: description, read-only flag, range (DAMPING_RANGES)."""
    return descriptor(text, read_only, DAMPING_RANGES.get(name), DAMPING_CHOICES.get(name))


def _with_reliability(qos, name):
    qos.reliability = (ReliabilityPolicy.BEST_EFFORT if name == "best_effort"
                       else ReliabilityPolicy.RELIABLE)
    return qos


class DampingNode(LifecycleNode):
    """The damping node, a managed (lifecycle) node.

    ``unconfigured``: parameters declared, nothing subscribed or published but events
    and diagnostics. ``configure``: builds and checks the law stack (every design and
    every scheduled law; a failure names the reason and stays unconfigured), creates the
    guard, the ``osem`` subscription and the ``drive``/``wrench`` publishers.
    ``inactive``: every sample is answered with a zero drive (the law is ``off``: a
    lockstep simulator still gets its replies). ``activate``: the chosen law is
    cross-faded in over ``ramp_time_s`` (on at once if no sample has been answered since
    configure: it then starts from rest with the first one, as offline). ``deactivate``:
    the drive ramps to zero over
    ``ramp_time_s`` and is held there. ``cleanup`` / ``shutdown``: the law state, the
    subscription and the publishers are freed. An exception in a transition goes to
    error processing, which zeroes the drive and cleans up (back to unconfigured).
    With ``autostart`` (the shipped default) the node configures and activates itself
    at start, as a plain node would.

    Parameters
    ----------
    switcher : object, optional
        Law stack with ``step(y) -> u``, ``euler_output``, ``reset()``,
        ``prepare(law, gain_state, gains) -> request`` (raises ControllerError with the
        reason) and ``switch(request, ramp_time_s)``: the interface of
        :class:`quad_damping.control.stack.NodeLawStack`, built from the parameters at
        configure if omitted.
    node_name : str
    **kwargs
        Passed to ``rclpy.lifecycle.LifecycleNode``.
    """

    def __init__(self, switcher=None, node_name="damping", **kwargs):
        super().__init__(node_name, **kwargs)
        accept_integers_for_floats(self, DEFAULTS)
        for name, text in _READ_ONLY.items():
            self.declare_parameter(name, DEFAULTS[name], _descriptor(name, text, True))
        for name, text in {**_RUNTIME, **_GAINS}.items():
            self.declare_parameter(name, DEFAULTS[name], _descriptor(name, text, False))
        p = {n: self.get_parameter(n).value for n in {**_READ_ONLY, **_RUNTIME, **_GAINS}}
        for name, choices in DAMPING_CHOICES.items():
            if p[name] not in choices:
                raise ValueError(f"{name} must be one of {choices}, got {p[name]!r}")
        self.fs = float(p["sample_rate_hz"])
        if not (_finite(self.fs) and self.fs > 0):
            raise ValueError(f"sample_rate_hz must be a finite number > 0, got {self.fs!r}")
        if p["wrench_decimation"] < 1:
            raise ValueError(f"wrench_decimation must be >= 1, got {p['wrench_decimation']}")
        if p["history_depth"] < 1:
            raise ValueError(f"history_depth must be >= 1, got {p['history_depth']}")
        if p["excitation"] != "off":
            raise ValueError(f"excitation must be 'off' at start, got {p['excitation']!r}: "
                             "an injection is started at runtime, once the node is active")
        self._p = p
        self._wrench_every = int(p["wrench_decimation"])
        self._schedule = parse_law_schedule(p["law_schedule"])
        self._injected = switcher
        self.switcher = None              # the law stack (configured states only)
        self.guard = None
        self.sub_osem = self.pub_drive = self.pub_wrench = None
        self._send_drive = self._send_wrench = None
        self._settings = {k: p[k] for k in {**_RUNTIME, **_GAINS}}
        self._request = None
        self._active = False              # lifecycle state 'active'
        self._zeroed = False              # ~/zero_output latch
        # excitation injection: the running generator (None when off: the only per-sample
        # check), the one built by the on-set check, and the Euler -> coil matrix
        self._exc = self._exc_next = None
        self._exc_started = False         # start event sent (at the first excited sample)
        self._exc_reason = None           # why a stopped record ends ("aborted")
        self._exc_off_pending = False     # set 'excitation' back to off from the timer
        self._actuation = None
        self.lifecycle_state = "unconfigured"
        self.failure = None               # why the last transition failed
        self.pub_events = self.create_publisher(String, TOPICS["events"], event_qos())
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPICS["diagnostics"], 10)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)
        self.create_service(SetBool, "~/zero_output", self._on_zero_output)

        # osem read, drive and wrench written as CDR at fixed offsets (qm.JointStateReader,
        # qm.SampleWriter); a message of another layout falls back to rclpy's decoding.
        # The channels are named by the suspension's OSEM layout: a message with other
        # names (a quad-named stream on a triple) is malformed, the reason names the set.
        frame = frame_id(self.get_namespace())
        self.osem_names = _channel_names(p["suspension"])
        self._osem_reader = qm.JointStateReader(self.osem_names, "position", frame_id=frame)
        self._drive_writer = qm.SampleWriter.jointstate(self.osem_names, "effort",
                                                        frame_id=frame)
        self._wrench_writer = qm.SampleWriter.wrench(frame_id=frame)
        self._t_first_ns = None           # stamp of the first answered sample [ns]
        self._logged = set()              # kinds of internal errors logged (once each)
        self._zeros = np.zeros(6)
        self._clock = self.get_clock()
        self.samples = 0
        self.last_issue = None            # (kind, text) of the most recent problem
        self.last_stamp_ns = None
        self.switches = 0
        self._prev_counts = {}
        self._t_rx = deque(maxlen=4096)   # compute time of the most recent samples [s]
        # The periodic checks run on the steady clock (node_runtime.steady_clock: cheap
        # under use_sim_time); the ages they judge are on the node clock.
        steady = steady_clock()
        period = max(0.01, min(0.1, p["stale_timeout_s"] / 5))
        self._stale_timer = self.create_timer(period, self._check_stale, clock=steady)
        self._diag_timer = self.create_timer(float(p["diagnostics_period_s"]),
                                             self.publish_diagnostics, clock=steady)
        unknown = undeclared_overrides(self)
        if unknown:      # a misspelled safety parameter must not run at its default
            raise ValueError(f"unknown parameter(s) {unknown}: the damping node declares "
                             "no such name (misspelled?)")
        if p["autostart"]:
            if self.trigger_configure() != TransitionCallbackReturn.SUCCESS:
                raise ValueError(self.failure or "configure failed")
            if self.trigger_activate() != TransitionCallbackReturn.SUCCESS:
                raise ValueError(self.failure or "activate failed")

    # -------------------------------------------------------------- lifecycle
    def _fail(self, reason):
        self.failure = reason
        self.get_logger().error(reason)
        return TransitionCallbackReturn.FAILURE

    def _entered(self, state):
        self.lifecycle_state = state
        self._event({"type": "lifecycle", "state": state, "t": self._t_now()})

    def _t_now(self):
        return None if self.last_stamp_ns is None else self.last_stamp_ns / 1e9

    def on_configure(self, state):
        """Check the design bundle against the suspension, then build and check the law
        stack, the guard and the sample topics."""
        p = {**self._p, "designs": self._settings["designs"]}   # a swapped-in bundle stays
        if self._injected is None:
            # no design on the wrong plant: the bundle must be the suspension's
            reason = bundle_check(self.fs, p)
            if reason:
                return self._fail(reason)
        try:
            sw = self._injected if self._injected is not None else build_switcher(self.fs, p)
        except (ControllerError, ValueError, OSError) as exc:
            return self._fail(f"cannot build the law stack: {exc}")
        self.switcher = sw
        self._actuation = self._actuation_matrix(sw, p)
        reason = self._check(self._settings)
        for _, law in ([] if reason else self._schedule):
            # built once now, so that a law that cannot be built fails the configure and
            # the switch itself (inside a sample's callback) finds its design cached
            try:
                self.switcher.prepare(law, self._settings["gain_state"],
                                      self._gains(self._settings))
            except ControllerError as exc:
                reason = f"law_schedule: {exc}"
        if reason:
            self.switcher = None
            return self._fail(reason)
        self.guard = DriveGuard(len(self.osem_names),
                                output_limit_n=self._settings["output_limit_n"],
                                stale_timeout_s=self._settings["stale_timeout_s"],
                                ramp_time_s=self._settings["ramp_time_s"],
                                sample_rate_hz=self.fs, stamp_window_s=p["stamp_window_s"],
                                osem_range_m=p["osem_range_m"],
                                wall_timeout_s=self._settings["stale_wall_timeout_s"])
        self.switcher.switch(self._request, ramp_time_s=0.0)    # 'off' until activated
        self.switcher.reset()
        qos_out = _with_reliability(sample_qos(int(p["history_depth"])), p["drive_reliability"])
        self.pub_drive = self.create_publisher(JointState, TOPICS["drive"], qos_out)
        self.pub_wrench = (self.create_publisher(WrenchStamped, TOPICS["wrench"], qos_out)
                           if p["publish_wrench"] else None)
        # per-sample bytes go straight to the handles (node_runtime.raw_publish)
        self._send_drive = raw_publish(self.pub_drive)
        self._send_wrench = None if self.pub_wrench is None else raw_publish(self.pub_wrench)
        qos_in = _with_reliability(sample_qos(int(p["history_depth"])), p["osem_reliability"])
        self.sub_osem = self.create_subscription(JointState, TOPICS["osem"], self._on_osem,
                                                 qos_in, raw=True)
        self.failure = None
        self._entered("inactive")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state):
        """Cross-fade the chosen law in over ``ramp_time_s`` (autostart: on at once)."""
        return self._set_active(True)

    def on_deactivate(self, state):
        """Ramp the drive to zero over ``ramp_time_s`` and hold it there."""
        return self._set_active(False)

    def _set_active(self, active):
        if not active:
            self._abort_excitation("deactivated")
        was = self._active
        self._active = active
        reason = self._check(self._settings)
        if reason:
            self._active = was
            return self._fail(reason)
        if self._t_first_ns is None:
            # nothing answered since configure: the law starts from rest with the first
            # sample (autostart, bring-up), as offline; there is nothing to fade against
            self.switcher.switch(self._request, ramp_time_s=0.0)
            self.switcher.reset()
        else:
            self.switcher.switch(self._request, ramp_time_s=float(self._settings["ramp_time_s"]))
        self._entered("active" if active else "inactive")
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state):
        """Free the law state, the subscription and the publishers."""
        self._release()
        self._entered("unconfigured")
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state=None):
        """The lifecycle's shutdown transition (``state`` given): as cleanup. Called
        without a state it is the process's last hook (``run_nodes_main``): the last
        diagnostics before the node is destroyed."""
        if state is None:
            self.publish_diagnostics()
            return None
        self._release()
        self._entered("finalized")
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state):
        """Error processing: a last zero drive, then clean up (back to unconfigured)."""
        self.get_logger().error(f"error processing (from {state.label}): drive zeroed, "
                                "law state freed")
        if self._send_drive is not None and self.last_stamp_ns is not None:
            self._publish(self._zeros, self.last_stamp_ns + 1, self._zeros)
        self._release()
        self._entered("unconfigured")
        return TransitionCallbackReturn.SUCCESS

    def _release(self):
        self._abort_excitation("cleanup")
        self._active = False
        for sub in (self.sub_osem,):
            if sub is not None:
                self.destroy_subscription(sub)
        for pub in (self.pub_drive, self.pub_wrench):
            if pub is not None:
                self.destroy_publisher(pub)
        self.sub_osem = self.pub_drive = self.pub_wrench = None
        self._send_drive = self._send_wrench = None
        self.switcher = self.guard = None
        self._t_first_ns = None

    def _on_zero_output(self, request, response):
        """``~/zero_output`` (std_srvs/SetBool): true ramps the drive to zero over
        ``disable_ramp_time_s`` and latches it there, whatever the law, the gains or the
        supervisor ask; false releases the latch (the law ramps back in over
        ``ramp_time_s`` if the node is active and damping is enabled)."""
        zero = bool(request.data)
        if zero:
            self._abort_excitation("zero_output")
        was = self._zeroed
        self._zeroed = zero
        if self.switcher is not None and zero != was:
            reason = self._check(self._settings)
            if reason:
                self._zeroed = was
                response.success, response.message = False, reason
                return response
            ramp = self._settings["disable_ramp_time_s" if zero else "ramp_time_s"]
            self.switcher.switch(self._request, ramp_time_s=float(ramp))
            self.switches += 1
        self._event({"type": "zero_output", "value": zero, "t": self._t_now()})
        if zero:
            self.get_logger().warning("zero_output: drive latched at zero")
        response.success = True
        response.message = ("drive latched at zero (zero_output false releases it)" if zero
                            else "released" + ("" if self._active else
                                               "; the node is not active"))
        return response

    # ------------------------------------------------------------- parameters
    def _run_schedule(self, ns):
        """Apply the scheduled switches due at the sample stamped ``ns`` (before it is
        stepped), through the node's own parameter path: validated, evented, visible.
        Schedule times count from the first answered sample's stamp (0 in lockstep)."""
        self.last_stamp_ns = ns
        t0 = self._t_first_ns or 0
        while self._schedule and ns - t0 >= self._schedule[0][0]:
            t_ns, law = self._schedule.pop(0)
            res = self.set_parameters([Parameter("control_law", value=law)])[0]
            self._event({"type": "scheduled_switch", "t": ns / 1e9,
                         "t_planned": (t0 + t_ns) / 1e9, "law": law,
                         "ok": bool(res.successful), "reason": res.reason})
            if not res.successful:
                self.get_logger().error(f"scheduled switch to {law!r} at t={t_ns / 1e9:g} s "
                                        f"refused: {res.reason}")

    def _effective_law(self, s):
        on = s["damping_enabled"] and self._active and not self._zeroed
        return s["control_law"] if on else "off"

    @staticmethod
    def _gains(s):
        return {d: float(s[f"gain.{d}"]) for d in DOFS}

    def _check(self, s):
        """Reason why settings ``s`` cannot run, or None; keeps the prepared law request
        for :meth:`_apply` (rclpy calls the two callbacks back to back for one change)."""
        self._request = None
        for d in DOFS:
            g = s[f"gain.{d}"]
            if not _finite(g) or not 0 <= g <= MAX_GAIN_MULTIPLIER:
                return f"gain.{d} must be a number in [0, {MAX_GAIN_MULTIPLIER:g}], got {g!r}"
        reason = DriveGuard.check_settings(s["output_limit_n"], s["stale_timeout_s"],
                                           s["ramp_time_s"])
        if reason:
            return reason
        w = s["stale_wall_timeout_s"]
        if not _finite(w) or w <= 0:
            return f"stale_wall_timeout_s must be a finite number > 0 s, got {w!r}"
        if not _finite(s["disable_ramp_time_s"]) or s["disable_ramp_time_s"] < 0:
            return (f"disable_ramp_time_s must be a finite number >= 0 s, got "
                    f"{s['disable_ramp_time_s']!r}")
        if s["control_law"] not in law_names():     # checked also while damping is disabled
            return f"unknown control_law {s['control_law']!r}; expected one of {law_names()}"
        if s["designs"] != self._settings["designs"]:
            return self._check_designs(s)
        if self.switcher is None:     # unconfigured: the law is checked at configure
            return None
        try:
            self._request = self.switcher.prepare(self._effective_law(s), s["gain_state"],
                                                  self._gains(s))
        except ControllerError as exc:
            return str(exc)
        return None

    def _check_designs(self, s):
        """Reason why bundle ``s['designs']`` cannot replace the running one, or None;
        builds its law stack (NodeLawStack.prepare_swap: ~0.5 s for a fitted model's
        modal laws, inside this callback) and keeps the swap request for :meth:`_apply`."""
        if self.switcher is None:     # unconfigured: checked now, built at configure
            return bundle_check(self.fs, {**self._p, "designs": s["designs"]})
        prepare = getattr(self.switcher, "prepare_swap", None)
        if prepare is None:
            return "designs: this law stack cannot swap bundles at run time"
        try:
            self._request = prepare(s["designs"], self._effective_law(s), s["gain_state"],
                                    self._gains(s))
        except ControllerError as exc:
            return f"designs: {exc}"
        return None

    def _validate(self, params):
        s = dict(self._settings)
        for q in params:
            if q.name in s:
                s[q.name] = q.value
        reason = self._check(s) or self._check_excitation(s, {q.name for q in params})
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _apply(self, params):
        old = dict(self._settings)
        for q in params:
            if q.name in self._settings:
                self._settings[q.name] = q.value
        s = self._settings
        if self.switcher is None:     # unconfigured: kept for the configure
            return
        self.guard.configure(output_limit_n=s["output_limit_n"],
                             stale_timeout_s=s["stale_timeout_s"], ramp_time_s=s["ramp_time_s"])
        self.guard.wall_timeout_s = float(s["stale_wall_timeout_s"])
        law_changed = self._effective_law(s) != self._effective_law(old)
        gains_changed = s["gain_state"] != old["gain_state"] or self._gains(s) != self._gains(old)
        ramp = float(s["disable_ramp_time_s"] if old["damping_enabled"] and
                     not s["damping_enabled"] else s["ramp_time_s"])
        t = None if self.last_stamp_ns is None else self.last_stamp_ns / 1e9
        if s["designs"] != old["designs"]:
            # the swap request carries the law / gains of s too: one cross-fade for all
            r = self._request
            self.switcher.swap(r, ramp_time_s=ramp)
            self._event({"type": "bundle_swap", "t": t, "from": str(r.previous),
                         "to": str(r.designs), "fingerprint": r.fingerprint,
                         "suspension": r.suspension, "fitted": r.fitted, "ramp_time_s": ramp,
                         "build_time_s": round(r.build_time_s, 4)})
        elif law_changed or gains_changed:
            self.switcher.switch(self._request, ramp_time_s=ramp)
            self.switches += 1
        if s["control_law"] != old["control_law"]:
            self._event({"type": "law_switch", "t": t, "from": old["control_law"],
                         "to": s["control_law"], "ramp_time_s": s["ramp_time_s"]})
        if s["gain_state"] != old["gain_state"]:
            self._event({"type": "gain_state", "t": t, "from": old["gain_state"],
                         "to": s["gain_state"]})
        if s["damping_enabled"] != old["damping_enabled"]:
            self._event({"type": "damping_enabled", "t": t, "value": s["damping_enabled"]})
        if old["damping_enabled"] and not s["damping_enabled"]:
            # the supervisor's SAFE and TRIPPED cut the injection with the law; the
            # parameter is set back to off from the timer (not inside this callback)
            self._abort_excitation("damping disabled", defer=True)
        elif s["excitation"] != old["excitation"]:
            if old["excitation"] == "off" and self._exc_next is not None:
                self._exc, self._exc_next = self._exc_next, None
                self._exc_started, self._exc_reason = False, None
            elif s["excitation"] == "off" and self._exc is not None:
                self._exc.stop()          # ramped out over excitation_ramp_s, then aborted
                self._exc_reason = "excitation set off"

    def _event(self, obj):
        obj.setdefault("node", self.get_fully_qualified_name())
        if obj.get("t") is None:
            obj["t"] = 0.0
        try:
            self.pub_events.publish(qm.json_to_string(obj))
        except qm.MessageError as exc:
            self.get_logger().error(f"event not published: {exc}")

    # ------------------------------------------------------------- excitation
    @staticmethod
    def _actuation_matrix(switcher, p):
        """Euler -> coil matrix of the law stack, (6, 6): the stack's own if it says
        (``actuation_matrix``), else the suspension's nominal one (what NodeLawStack
        gives its laws; for the shipped quad that of ``quad_osems.yaml``). None if the
        suspension cannot be loaded (an injection is then refused with the reason)."""
        a = getattr(switcher, "actuation_matrix", None)
        if a is not None:
            return np.asarray(a() if callable(a) else a, dtype=float)
        try:
            return qsus.load(p.get("suspension") or qsus.DEFAULT_SUSPENSION).matrices()[1]
        except Exception:  # noqa: BLE001 -- the configure must not fail for the EXC point
            return None

    @staticmethod
    def _excitation_spec(s):
        return ExcitationSpec(
            kind=s["excitation"], dofs=str(s["excitation_dofs"]),
            band_hz=tuple(s["excitation_band_hz"]), amplitude=s["excitation_amplitude"],
            period_s=s["excitation_period_s"], periods=s["excitation_periods"],
            settle_periods=s["excitation_settle_periods"], ramp_s=s["excitation_ramp_s"],
            seed=s["excitation_seed"], orthogonal=s["excitation_orthogonal"],
            shaping=s["excitation_shaping"])

    def _check_excitation(self, s, names):
        """Reason why the excitation part of settings ``s`` (changing ``names``) cannot
        run, or None; a start (off -> a kind) builds the generator for :meth:`_apply`."""
        self._exc_next = None
        changed = {n for n in names if n.startswith("excitation")}
        if not changed:
            return None
        f = s["excitation_budget_fraction"]
        if not (_finite(f) and 0 < f < 1):
            return f"excitation_budget_fraction must be a number in (0, 1), got {f!r}"
        old, new = self._settings["excitation"], s["excitation"]
        if self._exc is not None:
            if new == "off" and changed == {"excitation"}:
                return None               # stop: ramped out
            return (f"an excitation ({old}) is running ({100 * self._exc.progress:.0f} %): "
                    "set excitation off first")
        if new == "off":
            return None
        if old != "off":
            return (f"excitation is {old!r} (its record is ending): set it off, then start "
                    "again")
        if self.switcher is None or not self._active:
            return f"excitation needs an active node (it is {self.lifecycle_state})"
        if self._zeroed:
            return "excitation refused: zero_output is latched"
        if not s["damping_enabled"]:
            return "excitation refused: damping_enabled is false (supervisor SAFE or TRIPPED)"
        if self._actuation is None:
            return "excitation refused: no actuation matrix (the suspension did not load)"
        try:
            self._exc_next = ExcitationGenerator(
                self._excitation_spec(s), self.fs, actuation=self._actuation,
                coil_budget_n=f * float(s["output_limit_n"]))
        except (ValueError, TypeError) as exc:
            return str(exc)
        return None

    def _inject(self, u, euler, ns):
        """Add the next excitation sample (coil forces) to the law's drive ``u``; event
        the start and the end of the record."""
        gen = self._exc
        if not self._exc_started:
            self._exc_started = True
            self._event({"type": "excitation", "state": "start", "t": ns / 1e9,
                         **gen.metadata()})
        e = gen.step()
        u = u + self._actuation @ e
        if euler is not None:
            euler = euler + e             # the wrench: the total Euler force commanded
        if gen.done:
            self._end_excitation("aborted" if self._exc_reason else "end", ns / 1e9)
            self._set_excitation_off()    # inside the sample callback: safe to set
        return u, euler

    def _abort_excitation(self, reason, defer=False):
        """Stop a running injection at once (drive zero from the next sample)."""
        if self._exc is None:
            self._exc_next = None
            return
        self._exc.abort()
        self._exc_reason = reason
        self.get_logger().warning(f"excitation aborted: {reason}")
        self._end_excitation("aborted", self._t_now())
        if defer:
            self._exc_off_pending = True
        else:
            self._set_excitation_off()

    def _end_excitation(self, state, t):
        gen, self._exc = self._exc, None
        ev = {"type": "excitation", "state": state, "t": t, "kind": gen.spec.kind,
              "samples": int(min(gen.k, gen.n_total)), "n_total": gen.n_total}
        if state == "aborted":
            ev["reason"] = self._exc_reason
        self._event(ev)

    def _set_excitation_off(self):
        """``excitation`` back to off through the node's own parameter path (visible on
        /parameter_events, as the law schedule's switches)."""
        if self._settings["excitation"] == "off":
            return
        res = self.set_parameters([Parameter("excitation", value="off")])[0]
        if not res.successful:
            self.get_logger().error(f"excitation not reset to off: {res.reason}")

    def _excitation_state(self):
        if self._exc is None:
            return "off"
        return f"{self._exc.spec.kind} " + ("ramping out" if self._exc.stopping else "running")

    # ----------------------------------------------------------------- sample
    def _note(self, issues, text=None):
        # The guard counts; the node keeps the latest reason for the diagnostic (a
        # resumption says less than the problem that came with it, so it never replaces it).
        kinds = [k for k in issues if k != GuardIssue.RESUMED]
        if kinds:
            self.last_issue = (kinds[0], text or kinds[0])

    def _issue_text(self, issues, ns, y):
        """One line saying what was wrong with the sample stamped ``ns``."""
        t = ns * 1e-9
        if GuardIssue.BAD_STAMP in issues:
            return f"osem stamp {t:.9f} s is not a valid ROS time; dropped"
        if GuardIssue.STAMP_WINDOW in issues:
            off = self.guard.offset or 0.0
            return (f"osem stamp {t:.9f} s is {self.guard.last_rx - off - t:+.3f} s out of "
                    f"step with the node clock (stamp_window_s={self.guard.stamp_window_s}); "
                    "dropped")
        if GuardIssue.OUT_OF_ORDER in issues:
            return (f"osem stamp {t:.9f} s not after the last "
                    f"{(self.last_stamp_ns or 0) * 1e-9:.9f} s; dropped")
        if GuardIssue.OFF_RATE in issues:
            return (f"osem stamp {t:.9f} s less than half a period after the last "
                    f"(sample_rate_hz={self.fs:g}); dropped")
        if GuardIssue.NONFINITE in issues:
            return f"osem non-finite on {qm.nonfinite_channels(y, self.osem_names)}; held"
        if GuardIssue.IMPLAUSIBLE in issues:
            chans = [self.osem_names[i] for i in self.guard.implausible_channels(y)]
            return (f"osem reading beyond +-{self.guard.osem_range_m:g} m (osem_range_m) on "
                    f"{chans}; held at the last good value")
        if GuardIssue.INPUT_GAP in issues:
            return (f"osem samples missing before {t:.9f} s "
                    f"({self.guard.counts[GuardIssue.INPUT_GAP]} so far)")
        return None

    def _on_osem(self, raw):
        t0 = time.perf_counter()
        now = self._clock.now().nanoseconds * 1e-9
        ns, y, problem = self._osem_reader.decode(raw)
        if ns is None:      # not a JointState at all: no stamp, nothing to answer
            self.guard.counts[GuardIssue.MALFORMED] += 1
            self._note([GuardIssue.MALFORMED], f"osem unreadable: {problem}")
            return
        y_used, issues, reset = self.guard.accept(ns * 1e-9, y, now, time.monotonic())
        if issues:
            text = f"osem malformed: {problem}" if y is None else \
                self._issue_text(issues, ns, y)
            self._note(issues, text)
        if y_used is None:
            return
        if self._t_first_ns is None:
            self._t_first_ns = ns
        try:
            if reset:
                self.switcher.reset()
            if self._schedule and ns - self._t_first_ns >= self._schedule[0][0]:
                self._run_schedule(ns)
            u = self.switcher.step(y_used)
            euler = self.switcher.euler_output
        except Exception as exc:  # noqa: BLE001 -- the node must outlive a law's bug
            u, euler = self._controller_failed(exc)
            reset = True
        if self._exc is not None:         # before the guard: it bounds the total
            u, euler = self._inject(u, euler, ns)
        u_out, issues, out_reset = self.guard.output(u, ns * 1e-9)
        if out_reset:
            self._note(issues, "controller output non-finite; controller reset")
            self._reset_law()
            self._abort_excitation("nonfinite_output")
        self.last_stamp_ns = ns
        self.samples += 1
        self._publish(u_out, ns, None if (reset or out_reset) else euler,
                      self.samples % self._wrench_every == 0)
        self._t_rx.append(time.perf_counter() - t0)

    def _controller_failed(self, exc):
        """An exception in the law: count, log (once per kind, with the traceback), zero
        drive; the law is reset so that the next sample starts from a clean state."""
        self.guard.counts[GuardIssue.CONTROLLER_ERROR] += 1
        self._abort_excitation("controller_error")
        text = f"control law {self._settings['control_law']!r} raised {type(exc).__name__}: {exc}"
        self._note([GuardIssue.CONTROLLER_ERROR], text + "; drive zeroed, law reset")
        if type(exc) not in self._logged:
            self._logged.add(type(exc))
            self.get_logger().error(text + "\n" + traceback.format_exc())
        self._reset_law()
        return self._zeros, None

    def _reset_law(self):
        try:
            self.switcher.reset()
        except Exception as exc:  # noqa: BLE001
            self.get_logger().error(f"control law reset failed: {exc}")

    def _publish(self, u, ns, euler, wrench=True):
        # the drive first: it is what the simulator (or the hardware) waits for
        if self._send_drive is None:
            return
        try:
            self._send_drive(self._drive_writer.encode(ns, u))
            if wrench and self.pub_wrench is not None:
                e = self._zeros if euler is None else np.asarray(euler, dtype=float)
                if e.shape != (6,) or not qm.all_finite(e):
                    e = self._zeros
                self._send_wrench(self._wrench_writer.encode(ns, e))
        except qm.MessageError as exc:      # a stamp the guard let through cannot be sent
            self.guard.counts[GuardIssue.BAD_STAMP] += 1
            self._note([GuardIssue.BAD_STAMP], f"drive not published: {exc}")

    def _check_stale(self):
        if self._exc_off_pending:
            self._exc_off_pending = False
            self._set_excitation_off()
        if self.guard is None:
            return
        now = self._clock.now().nanoseconds * 1e-9
        was = self.guard.stale
        u = self.guard.check_stale(now, time.monotonic())
        if u is None:
            return
        if not was:
            self._abort_excitation("stale input")
            self._note([GuardIssue.STALE], self._stale_text(now))
            self.publish_diagnostics()
        # Stamp on the osem clock, extrapolated (a stale drive answers no sample), inside
        # what a ROS stamp can hold.
        ns = int((self.last_stamp_ns or 0) + round(max(self.guard.age(now), 0.0) * 1e9))
        self._publish(u, min(ns, int(STAMP_LIMIT_S) * 10**9 - 1), np.zeros(6))

    def _stale_text(self, now):
        g = self.guard
        if g.stale_cause == "wall clock":
            return (f"no osem for {g.wall_age(time.monotonic()):.3f} s wall "
                    f"(stale_wall_timeout_s={g.wall_timeout_s}; the node clock stopped with "
                    "its source?); ramping drives to zero")
        return (f"no osem for {g.age(now):.3f} s (stale_timeout_s={g.stale_timeout_s}); "
                "ramping drives to zero")

    # ------------------------------------------------------------ diagnostics
    def _designs_dir(self):
        """The running (incoming, during a swap) bundle directory, or the parameter."""
        laws = getattr(self.switcher, "laws", None)
        d = getattr(laws, "directory", None)
        return str(d) if d is not None else self._settings["designs"]

    def publish_diagnostics(self):
        """Publish this node's DiagnosticStatus on /diagnostics."""
        values = {"lifecycle": self.lifecycle_state, "cycles": self.samples,
                  "control_law": self._settings["control_law"],
                  "gain_state": self._settings["gain_state"],
                  "damping_enabled": self._settings["damping_enabled"],
                  "zero_output": self._zeroed, "switches": self.switches,
                  "designs": self._designs_dir(),
                  "bundle_swapping": bool(getattr(self.switcher, "swapping", False)),
                  "excitation": self._excitation_state(),
                  "excitation_progress": 0.0 if self._exc is None else self._exc.progress,
                  # osem writers this node's reader has matched (its own side of discovery:
                  # a sample sent before this is > 0 may never arrive)
                  "osem_publishers": (0 if self.sub_osem is None
                                      else self.sub_osem.get_publisher_count())}
        if self.guard is None:           # not configured: nothing to judge
            level = "ERROR" if self.failure else "OK"
            msg = self.failure or f"{self.lifecycle_state}: not answering osem"
            publish_status(self, self.pub_diag, qm.diagnostic_status(
                self.get_fully_qualified_name(), values, level, msg,
                hardware_id=self.get_namespace()))
            return
        counts = self.guard.counts
        values["stale"] = self.guard.stale
        values.update({k: counts[k] for k in GuardIssue.ALL})
        if self._t_rx:
            a = np.fromiter(self._t_rx, float)
            values["compute_p50_s"] = float(np.percentile(a, 50))
            values["compute_max_s"] = float(a.max())
        fresh = {k for k in GuardIssue.ALL
                 if counts[k] > self._prev_counts.get(k, 0) and k != GuardIssue.RESUMED}
        self._prev_counts = dict(counts)
        if self.guard.stale:
            level = "WARN"
            msg = "stale: " + self._stale_text(self.get_clock().now().nanoseconds * 1e-9)
        elif fresh and self.last_issue is not None:
            # Only problems since the last report make it a warning; a law that raised
            # is an error (a bug: the drive was zeroed).
            level = "ERROR" if GuardIssue.CONTROLLER_ERROR in fresh else "WARN"
            msg = f"{', '.join(sorted(fresh))} since last report; latest: {self.last_issue[1]}"
        else:
            level = "OK"
            msg = ("running" if self.samples else "waiting for osem") + (
                "" if self._active else f" ({self.lifecycle_state}: zero drive)") + (
                "; zero_output latched" if self._zeroed else "")
        status = qm.diagnostic_status(self.get_fully_qualified_name(), values, level, msg,
                                      hardware_id=self.get_namespace())
        publish_status(self, self.pub_diag, status)



def main(args=None):
    """Console entry ``quad-damping``: run one damping node (``--ros-args`` for parameters).

    ``-h`` / ``--help`` lists the parameters and exits 0 before ROS is initialised.
    """
    from quad_msgs_tools.node_runtime import node_usage
    from quad_damping.nodes.parameters import (DAMPING_DEFAULTS as D, DAMPING_GAINS,
                                               DAMPING_READ_ONLY, DAMPING_RUNTIME)

    def usage():        # built only when --help asks for it
        return node_usage("quad-damping", __doc__, [
            ("read-only parameters", {n: (D[n], t) for n, t in DAMPING_READ_ONLY.items()}),
            ("runtime parameters (settable while running)",
             {n: (D[n], t) for n, t in {**DAMPING_RUNTIME, **DAMPING_GAINS}.items()})])
    return run_nodes_main(lambda ctx: DampingNode(context=ctx), args=args, usage=usage,
                          prog="quad-damping")


if __name__ == "__main__":
    raise SystemExit(main())
