"""Supervisor node: runs :class:`quad_damping.supervisor.Supervisor` on the live streams.

Subscribes ``osem``, ``drive``, ``truth`` (optional) and ``events``; publishes
``supervisor/state`` (std_msgs/String, the bare state name, transient-local),
``supervisor/metrics`` (std_msgs/String, JSON, every ``metrics_period_s`` and at
shutdown), ``state`` and ``trip`` objects on ``events``, and ``/diagnostics``.

It acts on the damping node only through that node's parameter service
(``rclpy.parameter_client.AsyncParameterClient`` on ``damping_node``):

=========== ==============================================================
state       parameters set on the damping node
=========== ==============================================================
SAFE        ``damping_enabled=false``
DAMPING     ``damping_enabled=true``, ``gain_state=<damping_gain_state>``
DAMPED      ``damping_enabled=true``, ``gain_state=<damped_gain_state>``
MEASURING   ``damping_enabled=true``, the gain state of the state it came from
            (DAMPING or DAMPED): entered on the damping node's excitation ``start``
            event, left on its ``end`` / ``aborted`` (docs/nodes.md)
TRIPPED     ``damping_enabled=false`` (which also aborts a running excitation)
=========== ==============================================================

A request that the damping node rejects, or that gets no answer within
``param_timeout_s``, is sent again at the next evaluation; the count is in the
diagnostics.

Requests: publish a state name (SAFE, DAMPING, DAMPED) on ``supervisor/request``
(std_msgs/String), or call a service (std_srvs/Trigger): ``~/engage`` (DAMPING),
``~/disengage`` (SAFE), ``~/reset_trip`` (DAMPING, only from TRIPPED: the operator's
reset after a trip, which the watchdog trips again if its cause persists). A request is
applied at the next evaluated block (``evaluate_period_s`` of sample time); the answer
says so and names the state at the time of the call. At shutdown the metrics are written
to ``summary_path`` (JSON) when that parameter is set.

Liveness: a silent ``osem`` or ``drive`` stream trips DAMPING, DAMPED or MEASURING and reports
ERROR (docs/nodes.md, "Liveness").

Channel names: ``osem`` and ``drive`` carry the suspension's own OSEM names (F1..SD on the
quad, T1 T2 T3 LF RT SD on the small triple); the node takes them from the first message
of six unique names and keeps them (trips and metrics name channels by them).
"""

import json
import math
import os
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES, TOPICS, frame_id
from quad_msgs_tools.node_runtime import (accept_integers_for_floats, attribute_docs,
                                          SampleIntake, event_qos, publish_status,
                                          run_nodes_main, sample_qos, steady_clock,
                                          undeclared_overrides)

from quad_damping.nodes.parameters import (SUPERVISOR_CONFIG_NAMES, SUPERVISOR_DEFAULTS,
                                           node_supervisor_settings,
                                           SUPERVISOR_RANGES, SUPERVISOR_RUNTIME, descriptor,
                                           SUPERVISOR_NODE_PARAMS, SUPERVISOR_SAFETY)
from quad_damping.supervisor import (DAMPING_STATES, BlockAligner, Supervisor,
                                     SupervisorConfig)

__all__ = ["SupervisorNode", "main", "DEFAULTS", "SAFETY_PARAMETERS"]

_NODE_PARAMS, _CONFIG_NAMES = SUPERVISOR_NODE_PARAMS, SUPERVISOR_CONFIG_NAMES
#: Every declared parameter with its default (config/suite_params.yaml).
DEFAULTS = SUPERVISOR_DEFAULTS
#: Parameters a params file given to bring-up must set.
SAFETY_PARAMETERS = SUPERVISOR_SAFETY


class SupervisorNode(Node):
    """The supervisor node (see the module docstring).

    Parameters
    ----------
    node_name : str
    **kwargs
        Passed to ``rclpy.node.Node``.
    """

    def __init__(self, node_name="supervisor", **kwargs):
        super().__init__(node_name, **kwargs)
        accept_integers_for_floats(self, DEFAULTS)
        for name, text in _NODE_PARAMS.items():
            self.declare_parameter(name, DEFAULTS[name], descriptor(
                text, True, SUPERVISOR_RANGES.get(name)))
        docs = attribute_docs(SupervisorConfig)
        # the suspension's thresholds replace those still at the shipped values (ros2
        # launch: the node cannot tell a repeated shipped value from none given)
        given = {n: q.value for n, q in (getattr(self, "_parameter_overrides", None)
                                         or {}).items()}
        own = node_supervisor_settings(self.get_parameter("suspension").value, given)
        for name in _CONFIG_NAMES:
            text = docs.get(name, f"supervisor setting {name} (quad_damping.supervisor)")
            if name in ("redamp_rms_m", "engage_after_s"):
                text += " (-1 = never)"
            self.declare_parameter(name, own.get(name, DEFAULTS[name]), descriptor(
                text, name not in SUPERVISOR_RUNTIME, SUPERVISOR_RANGES.get(name)),
                ignore_override=name in own)
        self.get_logger().info("supervisor thresholds: " + (
            f"suspension {self.get_parameter('suspension').value!r} for {sorted(own)}"
            if own else "the quad's defaults"))
        self.config = SupervisorConfig.from_dict(
            self._config_values({n: self.get_parameter(n).value for n in _CONFIG_NAMES}))
        self.sup = Supervisor(self.config)
        # thresholds and hold times change at run time: checked as a whole config in the
        # on-set callback, applied in the post-set one
        self._candidate = None
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)
        p = {n: self.get_parameter(n).value for n in _NODE_PARAMS}
        self.gain_states = {"DAMPING": p["damping_gain_state"], "DAMPED": p["damped_gain_state"]}
        self.param_timeout_s = float(p["param_timeout_s"])
        self.summary_path = p["summary_path"]
        self.block = max(1, int(round(p["evaluate_period_s"] * self.config.fs)))

        if p["history_depth"] < 1:
            raise ValueError(f"history_depth must be >= 1, got {p['history_depth']}")
        qos = sample_qos(int(p["history_depth"]))
        self.pub_state = self.create_publisher(String, TOPICS["supervisor_state"], event_qos(10))
        self.pub_metrics = self.create_publisher(String, TOPICS["metrics"], event_qos(10))
        self.pub_events = self.create_publisher(String, TOPICS["events"], event_qos())
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPICS["diagnostics"], 10)
        # raw: the per-sample CDR bytes are read at fixed offsets (qm.JointStateReader),
        # not turned into message objects (about a third of the supervisor's time per
        # sample went to rclpy's deserialization); another layout takes rclpy's path
        self._frame = frame_id(self.get_namespace())
        self._set_channel_names(OSEM_NAMES)
        self._names_fixed = False    # set by the first readable osem or drive sample
        self._truth_reader = None    # built from the first truth message's names
        # Realtime: the per-sample topics are taken in blocks once per evaluation period
        # (SampleIntake: no executor wake-up per message, about half the CPU per message
        # on two cores that the control loop shares). Lockstep: one callback per message,
        # so that the supervisor keeps in step with a loop running faster than real time.
        blocks = p["block_intake"] and not self.get_parameter("use_sim_time").value
        self._intake = SampleIntake(self, self.block / self.config.fs if blocks else None)
        self._intake.subscribe(JointState, TOPICS["osem"], self._on_osem, qos)
        sub = self._intake.subscribe(JointState, TOPICS["drive"], self._on_drive, qos)
        self._drive_topic = sub.topic_name
        self._intake.subscribe(JointState, TOPICS["truth"], self._on_truth, qos)
        self.create_subscription(String, TOPICS["events"], self._on_event, event_qos())
        self.create_subscription(String, "supervisor/request", self._on_request, 10)
        self.create_service(Trigger, "~/engage", lambda q, r: self._serve(r, "DAMPING"))
        self.create_service(Trigger, "~/disengage", lambda q, r: self._serve(r, "SAFE"))
        self.create_service(Trigger, "~/reset_trip",
                            lambda q, r: self._serve(r, "DAMPING", only_from="TRIPPED"))
        self.client = AsyncParameterClient(self, p["damping_node"])

        # drives paired with the OSEM samples they answered (by stamp); a block waits at
        # most one second of samples for its drives
        self.aligner = BlockAligner(self.block, len(OSEM_NAMES),
                                    max(self.block, int(round(self.config.fs))))
        self._t_done = None          # last sample of the last evaluated block [s]
        self._drive_publishers = None  # drive publishers matched (updated every second)
        self._truth = []
        self._truth_names = None
        self.bad_samples = 0
        self.param_failures = 0
        self.param_sets = 0
        self._desired = None         # parameters the damping node should have now
        self._inflight = None        # (future, wall time sent, params)
        self._applied = None
        self.transitions = []
        # liveness: last receive time of each stream on the node and the wall clock
        for name in ("silence_timeout_s", "silence_timeout_sim_s"):
            if not (math.isfinite(p[name]) and p[name] > 0):
                raise ValueError(f"{name} must be a finite number > 0 s, got {p[name]!r}")
        # Silence is judged on the wall clock: on simulated time the node clock runs
        # ahead of a lagging subscription (and stops with a dead simulator).
        sim_time = self.get_parameter("use_sim_time").value
        self.silence_timeout_s = float(p["silence_timeout_sim_s" if sim_time else
                                         "silence_timeout_s"])
        self._last_rx = {"osem": None, "drive": None}
        self.run_over = False        # the simulator said its run is complete
        self._publish_state()
        self._apply_state()
        self.create_timer(float(p["metrics_period_s"]), self.publish_metrics)
        self.create_timer(1.0, self.publish_diagnostics, clock=steady_clock())
        self.create_timer(0.1, self._check_liveness, clock=steady_clock())
        unknown = undeclared_overrides(self)
        if unknown:
            self.get_logger().warning(f"unknown parameter(s) {unknown} ignored (misspelled?)")

    # ------------------------------------------------------------- parameters
    @staticmethod
    def _config_values(values):
        """Parameter values -> SupervisorConfig fields (-1 = inf, band as a tuple)."""
        out = dict(values)
        for name in ("redamp_rms_m", "engage_after_s"):
            if name in out and isinstance(out[name], float) and out[name] == -1.0:
                out[name] = math.inf
        if "band_hz" in out:
            out["band_hz"] = tuple(out["band_hz"])
        return out

    def _validate(self, params):
        from dataclasses import replace
        from rcl_interfaces.msg import SetParametersResult
        changes = self._config_values({q.name: q.value for q in params
                                       if q.name in SUPERVISOR_RUNTIME})
        self._candidate = None
        if changes:
            try:
                cand = replace(self.sup.config, **changes)
                cand.validate()
            except (TypeError, ValueError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            self._candidate = cand
        return SetParametersResult(successful=True)

    def _apply(self, params):
        if self._candidate is not None:
            self.config = self.sup.config = self._candidate
            self._candidate = None
            self.get_logger().info("settings changed: " + ", ".join(
                f"{q.name}={q.value}" for q in params if q.name in SUPERVISOR_RUNTIME))

    # ---------------------------------------------------------------- streams
    def _set_channel_names(self, names):
        # osem and drive share one set of names; the watchdog's trips and the metrics
        # name channels by them
        self.channel_names = tuple(names)
        self._osem_reader = qm.JointStateReader(names, "position", frame_id=self._frame)
        self._drive_reader = qm.JointStateReader(names, "effort", frame_id=self._frame)
        self.sup.channels = self.channel_names

    def _decode(self, reader, raw):
        """(stamp [ns] or None, values or None) of one osem or drive message.

        The channel names are the stream's own (the suspension's OSEM layout: the
        simulator's or a lab bridge's): until the first readable sample a message of six
        other unique names replaces ``OSEM_NAMES`` for both streams; after it they are
        fixed and a message with others is a bad sample."""
        ns, v, _ = reader.decode(raw)
        if v is None and ns is not None and not self._names_fixed:
            try:
                names = tuple(deserialize_message(bytes(raw), JointState).name)
            except Exception:  # noqa: BLE001 -- not a JointState: a bad sample
                names = ()
            if len(names) == len(self.channel_names) and len(set(names)) == len(names):
                self._set_channel_names(names)
                reader = self._osem_reader if reader.field == "position" else \
                    self._drive_reader
                ns, v, _ = reader.decode(raw)
        if v is not None and not self._names_fixed:
            self._names_fixed = True
            if self.channel_names != tuple(OSEM_NAMES):
                self.get_logger().info(f"OSEM channels {' '.join(self.channel_names)}")
        return ns, v

    def _on_osem(self, raw, _received_ns=None):
        ns, y = self._decode(self._osem_reader, raw)
        if ns is None or y is None:
            self.bad_samples += 1
            return
        t = ns * 1e-9
        last = self.aligner.last_osem_t if self.aligner.last_osem_t is not None else self._t_done
        if not qm.all_finite(y) or (last is not None and t <= last):
            # The damping node guards itself; the supervisor just skips such samples.
            self.bad_samples += 1
            return
        self._alive("osem")
        self.aligner.add_osem(t, y)
        self._evaluate_ready()

    def _on_drive(self, raw, _received_ns=None):
        ns, u = self._decode(self._drive_reader, raw)
        if ns is None or u is None or not qm.all_finite(u):
            return
        self._alive("drive")
        self.aligner.add_drive(ns * 1e-9, u)
        self._evaluate_ready()

    def _on_truth(self, raw, _received_ns=None):
        if self._truth_reader is None:
            try:
                msg = deserialize_message(bytes(raw), JointState)
            except Exception:  # noqa: BLE001 -- not a JointState: skip it
                return
            self._truth_names = list(msg.name)
            self._truth_reader = qm.JointStateReader(self._truth_names, "position",
                                                     frame_id=msg.header.frame_id)
        _, x, _ = self._truth_reader.decode(raw)
        if x is None:
            return
        self._truth.append(x)
        if len(self._truth) >= 4 * self.block:
            self._flush_truth()

    def _flush_truth(self):
        if self._truth:
            X = np.array(self._truth)
            if np.all(np.isfinite(X)):
                self.sup.update_truth(self._truth_names, X)
            self._truth = []

    def _on_event(self, msg):
        self._intake.drain()         # the samples that came before the event come first
        try:
            ev = qm.string_to_json(msg)
        except qm.MessageError:
            return
        kind = ev.get("type")
        if kind == "run_complete":       # the streams end with the run: not a fault
            self.run_over = True
        elif kind == "run_start":
            self.run_over = False
            self._last_rx = {k: None for k in self._last_rx}
        changes = self.sup.note_event(ev) or []
        if changes:                      # excitation start / end: MEASURING in or out
            self._handle(changes)
            self._service_params()

    # ---------------------------------------------------------------- liveness
    def _alive(self, stream):
        self._last_rx[stream] = time.monotonic()
        if stream in self.sup.silent:
            self.sup.note_alive(stream)
            self.get_logger().info(f"{stream} resumed")
            self._event({"type": "stream_resumed", "stream": stream,
                         "t": self.sup.t_last or 0.0})

    def silence(self, stream):
        """Wall-clock seconds ``stream`` ('osem' or 'drive') has been silent; 0 for a
        stream never seen, and after the run's end."""
        last = self._last_rx[stream]
        if last is None or self.run_over:
            return 0.0
        return time.monotonic() - last

    def _check_liveness(self):
        # a desired damping-node state decided while a set was in flight goes out from
        # here too: block-wise intake evaluates many blocks in one callback, and the
        # data (which drives the other calls) may stop right after
        self._service_params()
        for stream in ("osem", "drive"):
            if stream == "drive" and "osem" in self.sup.silent:
                break                    # no osem, no drive: the osem silence says it all
            age = self.silence(stream)
            if age <= self.silence_timeout_s or stream in self.sup.silent:
                continue
            changes = self.sup.note_silence(stream, age)
            self.get_logger().error(f"{stream} silent for {age:.2f} s wall (timeout "
                                    f"{self.silence_timeout_s:g} s)")
            self._event({"type": "stream_silent", "stream": stream, "age_s": age,
                         "t": self.sup.t_last or 0.0})
            self._handle(changes)
            self._service_params()
            self.publish_diagnostics()

    def _on_request(self, msg):
        self._intake.drain()
        try:
            self.sup.request(msg.data.strip())
        except ValueError as exc:
            self.get_logger().warning(f"request refused: {exc}")
            self._event({"type": "request_refused", "state": msg.data, "reason": str(exc)})

    def _serve(self, response, state, only_from=None):
        """A Trigger service: request ``state`` (if the state is ``only_from``)."""
        self._intake.drain()         # the samples that came before the request come first
        now = self.sup.state
        if only_from is not None and now != only_from:
            response.success = False
            response.message = f"state is {now}, not {only_from}: nothing to reset"
            return response
        self.sup.request(state)
        self._event({"type": "request", "state": state, "from": now, "via": "service",
                     "t": self.sup.t_last or 0.0})
        self.get_logger().info(f"{state} requested by service (state {now})")
        response.success = True
        response.message = (f"{state} requested (state {now}); applied at the next "
                            f"evaluation")
        return response

    # ---------------------------------------------------------- state machine
    def _evaluate_ready(self):
        if self._drive_publishers is None:       # first sample: is anything answering?
            self._count_drive_publishers()
        for blk in self.aligner.pop_ready(expect_drives=self._drive_publishers > 0):
            self._evaluate(*blk)

    def _evaluate(self, t, Y, td, U):
        changes = []
        self._t_done = float(t[-1])
        try:
            if td.size:
                changes += self.sup.update_drive(td, U)
            changes += self.sup.update_osem(t, Y)
        except ValueError as exc:
            self.bad_samples += len(t)
            self.get_logger().warning(f"block skipped: {exc}")
        self._handle(changes)
        self._service_params()

    def _handle(self, changes):
        """Log and event the state machine's transitions and set the state the damping
        node should be in (the caller sends it: ``_service_params``)."""
        for tr in changes:
            self.transitions.append(tr)
            self.get_logger().info(f"{tr.from_state} -> {tr.to_state} at t={tr.t:.2f} s "
                                   f"({tr.reason})")
            self._event(tr.to_event())
            if tr.to_state == "TRIPPED":
                trips = self.sup.metrics()["trips"]
                if trips:
                    self._event({"type": "trip", **trips[-1]})
        if changes:
            self._publish_state()
            self._apply_state()

    def _apply_state(self):
        state = self.sup.state
        params = {"damping_enabled": state in DAMPING_STATES}
        # MEASURING keeps the gains of the state it came from
        gains_of = self.sup.measuring_from if state == "MEASURING" else state
        if gains_of in self.gain_states:
            params["gain_state"] = self.gain_states[gains_of]
        self._desired = params

    def _service_params(self):
        """Send the desired damping-node parameters; resend after a failure."""
        now = time.monotonic()
        if self._inflight is not None:
            fut, sent, params = self._inflight
            if fut.done():
                self._inflight = None
                res = fut.result()
                ok = res is not None and all(r.successful for r in res.results)
                if ok:
                    self._applied = params
                    self.param_sets += 1
                else:
                    self.param_failures += 1
                    reasons = [r.reason for r in res.results] if res is not None else []
                    self.get_logger().warning(f"damping node refused {params}: {reasons}")
            elif now - sent > self.param_timeout_s:
                self._inflight = None
                self.param_failures += 1
            else:
                return
        if self._desired is None or self._desired == self._applied:
            return
        if not self.client.services_are_ready():
            return
        params = dict(self._desired)
        fut = self.client.set_parameters([Parameter(k, value=v) for k, v in params.items()])
        self._inflight = (fut, now, params)

    # ---------------------------------------------------------------- outputs
    def _publish_state(self):
        self.pub_state.publish(String(data=self.sup.state))

    def _event(self, obj):
        obj = dict(obj)
        obj.setdefault("node", self.get_fully_qualified_name())
        try:
            self.pub_events.publish(qm.json_to_string(obj))
        except qm.MessageError as exc:
            self.get_logger().error(f"event not published: {exc}")

    def metrics(self):
        """The supervisor's metrics plus the node's own counters (dict)."""
        self._flush_truth()
        m = self.sup.metrics()
        m["namespace"] = self.get_namespace()
        m["bad_samples"] = self.bad_samples
        m["param_sets"] = self.param_sets
        m["param_failures"] = self.param_failures
        return m

    def publish_metrics(self):
        """Publish the metrics JSON on supervisor/metrics."""
        try:
            self.pub_metrics.publish(qm.json_to_string(_json_safe(self.metrics())))
        except Exception as exc:  # noqa: BLE001 -- at shutdown the context may be gone
            self.get_logger().debug(f"metrics not published: {exc}")

    def _count_drive_publishers(self):
        self._drive_publishers = self.count_publishers(self._drive_topic)

    def publish_diagnostics(self):
        """Publish this node's DiagnosticStatus on /diagnostics."""
        self._count_drive_publishers()
        m = self.sup
        values = {"state": m.state, "saturation_fraction": float(m.saturation_fraction),
                  "max_blrms_m": float(np.max(m.blrms)), "bad_samples": self.bad_samples,
                  "param_failures": self.param_failures, "n_trips": len(m._trips),
                  "t_last_s": m.t_last if m.t_last is not None else -1.0}
        values["silent"] = ",".join(sorted(m.silent))
        level = "WARN" if m.state == "TRIPPED" or self.param_failures else "OK"
        text = f"state {m.state}"
        if m.silent:
            level = "ERROR"
            text += "; silent: " + ", ".join(
                f"{s} for {self.silence(s):.1f} s" for s in sorted(m.silent))
        elif self.run_over:
            text += "; run complete"
        st = qm.diagnostic_status(self.get_fully_qualified_name(), values, level, text,
                                  hardware_id=self.get_namespace())
        publish_status(self, self.pub_diag, st)

    def write_summary(self, path=None):
        """Write the metrics JSON to ``path`` (default ``summary_path``); returns the path."""
        path = path or self.summary_path
        if not path:
            return None
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(_json_safe(self.metrics()), f, indent=2)
        os.replace(tmp, path)     # never a half-written summary
        return path

    def on_shutdown(self):
        """Final metrics on the topic and in the JSON summary."""
        self.publish_metrics()
        self.write_summary()

    def destroy_node(self):
        """Destroy the intake's hidden node with this one."""
        self._intake.destroy()
        return super().destroy_node()


def _json_safe(obj):
    if isinstance(obj, dict):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def main(args=None):
    """Console entry ``quad-supervisor``: run one supervisor node (``--ros-args``).

    ``-h`` / ``--help`` lists the parameters and exits 0 before ROS is initialised.
    """
    from quad_msgs_tools.node_runtime import attribute_docs, node_usage
    from quad_damping.nodes.parameters import (SUPERVISOR_CONFIG_NAMES, SUPERVISOR_DEFAULTS as D,
                                               SUPERVISOR_NODE_PARAMS)

    def usage():        # the settings' texts are SupervisorConfig's docstring
        docs = attribute_docs(SupervisorConfig)
        return node_usage("quad-supervisor", __doc__, [
            ("node parameters (read-only)",
             {n: (D[n], t) for n, t in SUPERVISOR_NODE_PARAMS.items()}),
            ("state machine settings (read-only; -1 = inf for redamp_rms_m and engage_after_s)",
             {n: (D[n], docs.get(n, "")) for n in SUPERVISOR_CONFIG_NAMES})])
    return run_nodes_main(lambda ctx: SupervisorNode(context=ctx), args=args, usage=usage,
                          prog="quad-supervisor")


if __name__ == "__main__":
    raise SystemExit(main())
