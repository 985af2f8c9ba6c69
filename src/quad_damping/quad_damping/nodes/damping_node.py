"""Damping node: runs the chosen control law on ``osem`` and publishes ``drive``.

Subscribes ``osem`` (sensor_msgs/JointState, position [m]); publishes ``drive``
(JointState, effort = coil force [N], stamped with the ``osem`` sample it answers),
``damping/wrench`` (geometry_msgs/WrenchStamped, Euler-basis top-mass force/torque),
``events`` (law and gain changes) and ``/diagnostics``.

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
``sample_rate_hz``           read-only [Hz]
``law_schedule``             scheduled switches ``'T:LAW,...'``, applied at the first
                             sample stamped at or after T, read-only
``gain_states_file`` ...     design files, read-only
============================ ========================================================

The control law itself lives in :mod:`quad_damping.control` (registry, law stack,
switcher); the input/output guard in :mod:`quad_damping.control.drive_guard`. This
module only converts messages and parameters.
"""

import math
import time
from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import DOFS, OSEM_NAMES, TOPICS
from quad_msgs_tools.node_runtime import (event_qos, publish_status, raw_publish, run_nodes_main,
                                          sample_qos, steady_clock)

from quad_damping.control.drive_guard import DriveGuard, GuardIssue
from quad_damping.control.law import ControllerError
from quad_damping.control.registry import law_names
from quad_damping.control.stack import MAX_GAIN_MULTIPLIER, build_switcher
from quad_damping.nodes.parameters import (DAMPING_DEFAULTS, DAMPING_GAINS, DAMPING_READ_ONLY,
                                           DAMPING_RUNTIME, DAMPING_SAFETY, parse_law_schedule)

__all__ = ["DampingNode", "main", "DEFAULTS", "SAFETY_PARAMETERS"]

_READ_ONLY, _RUNTIME, _GAINS = DAMPING_READ_ONLY, DAMPING_RUNTIME, DAMPING_GAINS
#: Every declared parameter with its default (config/suite_params.yaml).
DEFAULTS = DAMPING_DEFAULTS
#: Parameters a params file given to bring-up must set.
SAFETY_PARAMETERS = DAMPING_SAFETY


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class DampingNode(Node):
    """The damping node.

    Parameters
    ----------
    switcher : object, optional
        Law stack with ``step(y) -> u``, ``euler_output``, ``reset()``,
        ``prepare(law, gain_state, gains) -> request`` (raises ControllerError with the
        reason) and ``switch(request, ramp_time_s)``: the interface of
        :class:`quad_damping.control.stack.NodeLawStack`, built from the parameters if
        omitted.
    node_name : str
    **kwargs
        Passed to ``rclpy.node.Node``.
    """

    def __init__(self, switcher=None, node_name="damping", **kwargs):
        super().__init__(node_name, **kwargs)
        for name, text in _READ_ONLY.items():
            self.declare_parameter(name, DEFAULTS[name], ParameterDescriptor(
                description=text, read_only=True))
        for name, text in {**_RUNTIME, **_GAINS}.items():
            self.declare_parameter(name, DEFAULTS[name], ParameterDescriptor(description=text))
        p = {n: self.get_parameter(n).value for n in {**_READ_ONLY, **_RUNTIME, **_GAINS}}
        self.fs = float(p["sample_rate_hz"])
        if not (_finite(self.fs) and self.fs > 0):
            raise ValueError(f"sample_rate_hz must be a finite number > 0, got {self.fs!r}")
        if p["wrench_decimation"] < 1:
            raise ValueError(f"wrench_decimation must be >= 1, got {p['wrench_decimation']}")
        self._wrench_every = int(p["wrench_decimation"])
        self._schedule = parse_law_schedule(p["law_schedule"])
        if switcher is None:
            switcher = build_switcher(self.fs, p)
        self.switcher = switcher
        self._settings = {k: p[k] for k in {**_RUNTIME, **_GAINS}}
        self._request = None
        reason = self._check(self._settings)
        if reason:
            raise ValueError(reason)
        self.guard = DriveGuard(len(OSEM_NAMES), output_limit_n=p["output_limit_n"],
                                stale_timeout_s=p["stale_timeout_s"],
                                ramp_time_s=p["ramp_time_s"])
        self.switcher.switch(self._request, ramp_time_s=0.0)
        self.switcher.reset()
        for _, law in self._schedule:
            # built once now, so that a law that cannot be built stops the node at start
            # and the switch itself (inside a sample's callback) finds its design cached
            try:
                self.switcher.prepare(law, p["gain_state"], self._gains(self._settings))
            except ControllerError as exc:
                raise ValueError(f"law_schedule: {exc}") from None

        if p["history_depth"] < 1:
            raise ValueError(f"history_depth must be >= 1, got {p['history_depth']}")
        qos = sample_qos(int(p["history_depth"]))
        self.pub_drive = self.create_publisher(JointState, TOPICS["drive"], qos)
        self.pub_wrench = (self.create_publisher(WrenchStamped, TOPICS["wrench"], qos)
                           if p["publish_wrench"] else None)
        # per-sample bytes go straight to the handles (node_runtime.raw_publish)
        self._send_drive = raw_publish(self.pub_drive)
        self._send_wrench = None if self.pub_wrench is None else raw_publish(self.pub_wrench)
        self.pub_events = self.create_publisher(String, TOPICS["events"], event_qos())
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPICS["diagnostics"], 10)
        # raw: the osem CDR bytes are read at fixed offsets (qm.JointStateReader); a
        # message of another layout falls back to rclpy's decoding, with the same result
        self.sub_osem = self.create_subscription(JointState, TOPICS["osem"], self._on_osem, qos,
                                                 raw=True)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)

        # drive and wrench go out as refilled CDR templates (qm.SampleWriter)
        self._osem_reader = qm.JointStateReader(OSEM_NAMES, "position")
        self._drive_writer = qm.SampleWriter.jointstate(OSEM_NAMES, "effort")
        self._wrench_writer = qm.SampleWriter.wrench()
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

    # ------------------------------------------------------------- parameters
    def _run_schedule(self, ns):
        """Apply the scheduled switches due at the sample stamped ``ns`` (before it is
        stepped), through the node's own parameter path: validated, evented, visible."""
        self.last_stamp_ns = ns
        while self._schedule and ns >= self._schedule[0][0]:
            t_ns, law = self._schedule.pop(0)
            res = self.set_parameters([Parameter("control_law", value=law)])[0]
            self._event({"type": "scheduled_switch", "t": ns / 1e9, "t_planned": t_ns / 1e9,
                         "law": law, "ok": bool(res.successful), "reason": res.reason})
            if not res.successful:
                self.get_logger().error(f"scheduled switch to {law!r} at t={t_ns / 1e9:g} s "
                                        f"refused: {res.reason}")

    @staticmethod
    def _effective_law(s):
        return s["control_law"] if s["damping_enabled"] else "off"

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
        if not _finite(s["disable_ramp_time_s"]) or s["disable_ramp_time_s"] < 0:
            return (f"disable_ramp_time_s must be a finite number >= 0 s, got "
                    f"{s['disable_ramp_time_s']!r}")
        if s["control_law"] not in law_names():     # checked also while damping is disabled
            return f"unknown control_law {s['control_law']!r}; expected one of {law_names()}"
        try:
            self._request = self.switcher.prepare(self._effective_law(s), s["gain_state"],
                                                  self._gains(s))
        except ControllerError as exc:
            return str(exc)
        return None

    def _validate(self, params):
        s = dict(self._settings)
        for q in params:
            if q.name in s:
                s[q.name] = q.value
        reason = self._check(s)
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _apply(self, params):
        old = dict(self._settings)
        for q in params:
            if q.name in self._settings:
                self._settings[q.name] = q.value
        s = self._settings
        self.guard.configure(output_limit_n=s["output_limit_n"],
                             stale_timeout_s=s["stale_timeout_s"], ramp_time_s=s["ramp_time_s"])
        law_changed = self._effective_law(s) != self._effective_law(old)
        gains_changed = s["gain_state"] != old["gain_state"] or self._gains(s) != self._gains(old)
        if law_changed or gains_changed:
            ramp = float(s["disable_ramp_time_s"] if old["damping_enabled"] and
                         not s["damping_enabled"] else s["ramp_time_s"])
            self.switcher.switch(self._request, ramp_time_s=ramp)
            self.switches += 1
        t = None if self.last_stamp_ns is None else self.last_stamp_ns / 1e9
        if s["control_law"] != old["control_law"]:
            self._event({"type": "law_switch", "t": t, "from": old["control_law"],
                         "to": s["control_law"], "ramp_time_s": s["ramp_time_s"]})
        if s["gain_state"] != old["gain_state"]:
            self._event({"type": "gain_state", "t": t, "from": old["gain_state"],
                         "to": s["gain_state"]})
        if s["damping_enabled"] != old["damping_enabled"]:
            self._event({"type": "damping_enabled", "t": t, "value": s["damping_enabled"]})

    def _event(self, obj):
        obj.setdefault("node", self.get_fully_qualified_name())
        if obj.get("t") is None:
            obj["t"] = 0.0
        try:
            self.pub_events.publish(qm.json_to_string(obj))
        except qm.MessageError as exc:
            self.get_logger().error(f"event not published: {exc}")

    # ----------------------------------------------------------------- sample
    def _note(self, issues, text=None):
        # The guard counts; the node keeps the latest reason for the diagnostic.
        if issues:
            self.last_issue = (issues[0], text or issues[0])

    def _on_osem(self, raw):
        t0 = time.perf_counter()
        now = self._clock.now().nanoseconds * 1e-9
        ns, y, problem = self._osem_reader.decode(raw)
        if ns is None:      # not a JointState at all: no stamp, nothing to answer
            self.guard.counts[GuardIssue.MALFORMED] += 1
            self._note([GuardIssue.MALFORMED], f"osem unreadable: {problem}")
            return
        text = None if y is not None else f"osem malformed: {problem}"
        y_used, issues, reset = self.guard.accept(ns * 1e-9, y, now)
        if issues:
            if GuardIssue.NONFINITE in issues:
                text = f"osem non-finite on {qm.nonfinite_channels(y, OSEM_NAMES)}"
            elif GuardIssue.OUT_OF_ORDER in issues:
                text = (f"osem stamp {ns * 1e-9:.9f} s not after the last "
                        f"{(self.last_stamp_ns or 0) * 1e-9:.9f} s; dropped")
            self._note(issues, text)
        if y_used is None:
            return
        if reset:
            self.switcher.reset()
        if self._schedule and ns >= self._schedule[0][0]:
            self._run_schedule(ns)
        u = self.switcher.step(y_used)
        u_out, issues, reset = self.guard.output(u, ns * 1e-9)
        if reset:
            self._note(issues, "controller output non-finite; controller reset")
            self.switcher.reset()
        self.last_stamp_ns = ns
        self.samples += 1
        self._publish(u_out, ns, None if reset else self.switcher.euler_output,
                      self.samples % self._wrench_every == 0)
        self._t_rx.append(time.perf_counter() - t0)

    def _publish(self, u, ns, euler, wrench=True):
        # the drive first: it is what the simulator (or the hardware) waits for
        self._send_drive(self._drive_writer.encode(ns, u))
        if wrench and self.pub_wrench is not None:
            e = self._zeros if euler is None else np.asarray(euler, dtype=float)
            if e.shape != (6,) or not qm.all_finite(e):
                e = self._zeros
            self._send_wrench(self._wrench_writer.encode(ns, e))

    def _check_stale(self):
        now = self._clock.now().nanoseconds * 1e-9
        was = self.guard.stale
        u = self.guard.check_stale(now)
        if u is None:
            return
        if not was:
            self._note([GuardIssue.STALE], f"no osem for {self.guard.age(now):.3f} s "
                       f"(stale_timeout_s={self.guard.stale_timeout_s}); ramping drives to zero")
            self.publish_diagnostics()
        # Stamp on the osem clock, extrapolated: a stale drive answers no sample.
        ns = int((self.last_stamp_ns or 0) + round(self.guard.age(now) * 1e9))
        self._publish(u, ns, np.zeros(6))

    # ------------------------------------------------------------ diagnostics
    def publish_diagnostics(self):
        """Publish this node's DiagnosticStatus on /diagnostics."""
        counts = self.guard.counts
        values = {"cycles": self.samples, "control_law": self._settings["control_law"],
                  "gain_state": self._settings["gain_state"],
                  "damping_enabled": self._settings["damping_enabled"],
                  "switches": self.switches, "stale": self.guard.stale}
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
            msg = (f"stale: no osem for {self.guard.age(self.get_clock().now().nanoseconds * 1e-9):.3f} s"
                   f" > stale_timeout_s={self.guard.stale_timeout_s}; drives ramped to zero")
        elif fresh and self.last_issue is not None:
            # Only problems since the last report make it a warning.
            level = "WARN"
            msg = f"{', '.join(sorted(fresh))} since last report; latest: {self.last_issue[1]}"
        else:
            level, msg = "OK", "running" if self.samples else "waiting for osem"
        status = qm.diagnostic_status(self.get_name(), values, level, msg,
                                      hardware_id=self.get_namespace())
        publish_status(self, self.pub_diag, status)

    def on_shutdown(self):
        """Last diagnostics before the node is destroyed."""
        self.publish_diagnostics()


def main(args=None):
    """Console entry ``quad-damping``: run one damping node (``--ros-args`` for parameters)."""
    return run_nodes_main(lambda ctx: DampingNode(context=ctx), args=args)


if __name__ == "__main__":
    raise SystemExit(main())
