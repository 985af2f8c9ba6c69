"""Plant simulator node: steps ``quad_plant_sim.simulator.PlantSimulator`` over ROS.

Publishes (relative to the suspension namespace) ``osem`` and ``truth``
(sensor_msgs/JointState), ``events`` (kicks, run start/end) and ``/diagnostics``; in
lockstep mode also ``/clock``. Subscribes ``drive`` (coil forces, effort [N]). ``osem``
and ``drive`` carry the suspension's own OSEM names in its layout's order (the quad's
F1 F2 F3 LF RT SD, the small triple's T1 T2 T3 LF RT SD); a drive with other names is
counted as bad and not applied.

``mode`` ``lockstep``: publish ``/clock`` = k / fs and sample k, wait for the drive
stamped k / fs, apply it over [k, k+1) and go on at once; after ``lockstep_timeout_s``
(wall) without it, count a miss and hold the last drive. Only the drive is waited for:
parameter-service changes land after their wall-time latency times the run's speed.
``realtime``: a wall clock at ``sample_rate_hz``; each period applies the latest drive
and publishes the next sample; periods the clock slept through are stepped unpublished.

The run's rules (start, steps, misses, kicks, latency, end) are
:class:`quad_plant_sim.stepper.Stepper`'s, the parameters and their checks
:mod:`quad_plant_sim.sim_params`'s, the OSEM fault the plant's (``set_fault``); this node
wires them to timers, a thread, topics and parameters (docs/simulator.md, docs/nodes.md).
"""

import contextlib
import json
import os
import threading
import time

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from diagnostic_msgs.msg import DiagnosticArray

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES, TOPICS, euler_channels, frame_id
from quad_msgs_tools.node_runtime import (PeriodicThread, accept_integers_for_floats, event_qos,
                                          publish_status, raw_publish, run_nodes_main,
                                          sample_qos)
from quad_msgs_tools.node_params import parameter_descriptor
from quad_plant_sim.sim_params import (CHOICES, DISTURBANCE, FAULT, RANGES,
                                       READ_ONLY as _READ_ONLY, REALTIME_CLOCKS,
                                       RUNTIME as _RUNTIME, check_runtime, check_static)
from quad_plant_sim.stepper import MODES, StartGate, Stepper

__all__ = ["SimNode", "main", "MODES", "REALTIME_CLOCKS"]


def _build_plant(fs, seed, suspension, osem_config="", perturb_seed=-1):
    """The default plant: PlantSimulator over the suspension's model and OSEM layout
    (:func:`quad_plant_sim.suspension.load`; ``osem_config`` replaces its layout), or
    over ``model.perturbed(perturb_seed)`` when ``perturb_seed >= 0`` (the OSEM layout
    stays the nominal one: the perturbation moves attachment planes and inertias, not
    the sensors)."""
    from quad_plant_sim import suspension as qsus
    from quad_plant_sim.simulator import PlantSimulator
    sus = qsus.load(suspension, osems=osem_config or None)
    model = sus.model if perturb_seed < 0 else sus.model.perturbed(int(perturb_seed))
    return PlantSimulator(model, sus.geometry, fs, seed=seed)


def _channel_names(plant):
    """The ``osem`` / ``drive`` channel names of ``plant``: its OSEM layout's ``names``
    (``plant.geometry.names``), the suite's ``OSEM_NAMES`` for a plant without one."""
    return tuple(getattr(getattr(plant, "geometry", None), "names", None) or OSEM_NAMES)


def _run_attr(name):
    return property(lambda self: getattr(self.stepper, name), doc=f"``Stepper.{name}``")


class SimNode(Node):
    """The plant simulator node.

    Parameters
    ----------
    plant : object, optional
        Anything with the ``PlantSimulator`` interface (``reset()``, ``output()``,
        ``step(u)``, ``kick(dof, size, kind)``, ``set_disturbance(**kw)``,
        ``set_fault(channel, amplitude_m, frequency_hz)``); built from the parameters if
        omitted.
    node_name : str
    **kwargs
        Passed to ``rclpy.node.Node`` (``namespace``, ``context``,
        ``parameter_overrides``, ``cli_args``, ...).
    """

    # the run's counters and flags (read by the bring-up, the benches and the tests)
    k, cycles, missed, late, late_ticks, bad_drives, started, done, _t_start_wall = map(
        _run_attr, ("k", "cycles", "missed", "late", "late_ticks", "bad_drives", "started",
                    "done", "t_start"))

    def __init__(self, plant=None, node_name="sim", **kwargs):
        super().__init__(node_name, **kwargs)
        accept_integers_for_floats(self, {n: d for t in (_READ_ONLY, _RUNTIME)
                                          for n, (d, _) in t.items()})
        for table, read_only in ((_READ_ONLY, True), (_RUNTIME, False)):
            for name, (default, text) in table.items():
                # kicks: a string array or one comma-separated string, so that it has a
                # value (gettable, dumpable) when no kick is scheduled
                d = parameter_descriptor(text, read_only, RANGES.get(name),
                                         CHOICES.get(name))
                d.dynamic_typing = default is list
                self.declare_parameter(name, "" if default is list else default, d)
        p = {n: self._value(n) for n in list(_READ_ONLY) + list(_RUNTIME)}
        if isinstance(p.get("kicks"), str):
            p["kicks"] = [k.strip() for k in p["kicks"].split(",") if k.strip()]
        reason = check_static(p)
        if reason:
            raise ValueError(reason)
        self.fs = float(p["sample_rate_hz"])
        self.mode = p["mode"]
        self.realtime_clock = p["realtime_clock"]
        # Only the realtime thread clock touches the plant from a second thread.
        self._lock = (threading.Lock() if self.mode == "realtime" and
                      self.realtime_clock == "thread" else contextlib.nullcontext())
        self._thread = None
        self.timeout_s = float(p["lockstep_timeout_s"])
        n_total = int(round(p["duration_s"] * self.fs)) if p["duration_s"] > 0 else None
        self.stepper = Stepper(self.fs, self.mode, n_total, p["kicks"] or [], self.timeout_s)
        self.summary_path = p["summary_path"]
        self.publish_truth = bool(p["publish_truth"])
        self.truth_decimation = int(p["truth_decimation"])
        self.clock_every = max(1, int(round(float(p["clock_period_s"]) * self.fs)))
        self.exit_when_done = bool(p["exit_when_done"])
        self.finished = False

        self.perturb_seed = int(p["perturb_seed"])
        self.plant = plant if plant is not None else _build_plant(
            self.fs, int(p["seed"]), p["suspension_config"] or p["suspension"],
            p["osem_config"], self.perturb_seed)
        # the drawn assembly errors of a perturbed plant (logged, in the run summary)
        self.perturbation = dict(getattr(getattr(self.plant, "model", None),
                                         "perturbation", None) or {})
        if self.perturbation:
            self.get_logger().info(f"perturbed plant (perturb_seed {self.perturb_seed}): "
                                   f"{json.dumps(self.perturbation)}")
        self.plant.reset()
        self._apply_disturbance(p)
        self._set_fault()

        qos = sample_qos(int(p["history_depth"]))
        self.pub_osem = self.create_publisher(JointState, TOPICS["osem"], qos)
        self.pub_truth = self.create_publisher(JointState, TOPICS["truth"], qos)
        self.pub_events = self.create_publisher(String, TOPICS["events"], event_qos())
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPICS["diagnostics"], 10)
        self.pub_clock = (self.create_publisher(Clock, TOPICS["clock"], qos)
                          if self.mode == "lockstep" else None)
        # per-sample bytes go straight to the handles (node_runtime.raw_publish)
        self._send_osem = raw_publish(self.pub_osem)
        self._send_truth = raw_publish(self.pub_truth)
        self._send_clock = None if self.pub_clock is None else raw_publish(self.pub_clock)
        # raw: the drive's CDR bytes are read at fixed offsets (qm.JointStateReader),
        # not converted into a message object per sample
        self.sub_drive = self.create_subscription(JointState, TOPICS["drive"],
                                                  self._on_drive, qos, raw=True)
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)

        # Per-sample messages are published as refilled CDR templates (qm.SampleWriter):
        # the same bytes rclpy would serialize, without converting names each sample.
        # The channels carry the layout's own OSEM names in its order (a lab's bridge
        # publishes those; the quad's are F1..SD).
        self.osem_names = _channel_names(self.plant)
        self._osem_writer = qm.SampleWriter.jointstate(
            self.osem_names, "position", frame_id=frame_id(self.get_namespace(), "M0"))
        self._clock_writer = qm.SampleWriter.clock()
        self._truth_writer = None
        self._drive_reader = qm.JointStateReader(self.osem_names, "effort",
                                                 frame_id=frame_id(self.get_namespace()))
        self.u = np.zeros(len(self.osem_names))   # drive applied over the current sample
        self._warned = set()
        self._gate = StartGate([p[n] for n in ("lockstep_peers", "wait_for_subscribers",
                                               "wait_for_event_readers")],
                               time.monotonic(), p["start_wait_s"])

        if self.mode == "lockstep":
            self._timer = self.create_timer(min(0.05, self.timeout_s / 4), self._lockstep_watch)
        else:
            self._timer = None
            self._wait_timer = self.create_timer(0.02, self._realtime_start)
        self._diag_timer = self.create_timer(1.0, self.publish_diagnostics)

    # ------------------------------------------------------------- parameters
    def _value(self, name):
        try:
            return self.get_parameter(name).value
        except ParameterUninitializedException:   # a typed list given no value
            return None

    def _validate(self, params):
        p = {q.name: q.value for q in params}
        reason = check_runtime(p)
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _apply(self, params):
        p = {q.name: q.value for q in params}
        with self._lock:
            if p.get("kick"):
                self.stepper.request_kick(p["kick"])
            if set(DISTURBANCE) & set(p):
                self._apply_disturbance(p)
                self._event({"type": "disturbance", **{
                    k: self.get_parameter(k).value for k in DISTURBANCE}})
            if set(FAULT) & set(p):
                ch, amp, f = self._set_fault()
                self._event({"type": "fault", "channel": ch, "amplitude_m": amp,
                             "frequency_hz": f})

    def _apply_disturbance(self, p):
        # The simulator core owns (and checks) the disturbances; the node forwards them.
        self.plant.set_disturbance(**{k: p[k] for k in DISTURBANCE if k in p})

    def _set_fault(self):
        """Hand the fault parameters to the plant; returns (channel, amplitude, frequency)."""
        ch, amp, f = (self.get_parameter(n).value for n in FAULT)
        self.plant.set_fault(ch, float(amp), float(f))
        return ch, float(amp), float(f)

    # --------------------------------------------------------------- stepping
    def stamp_ns(self, k):
        """Stamp of sample ``k`` [ns] on the simulator's clock, ``round(k * 1e9 / fs)``."""
        return self.stepper.stamp_ns(k)

    def _publish_sample(self):
        s = self.stepper
        k, ns = s.k, s.stamp_ns()
        # Events of sample k come first, then its readings (quad_damping.design.closedloop's
        # order): a kick at k is visible in the outputs of k.
        for kick in s.kicks_due():
            self.plant.kick(kick.dof, kick.size, kick.kind)
            self._event(kick.to_event(t=k / self.fs,
                                      stage=getattr(self.plant, "osem_stage", "M0")))
        y, truth = self.plant.output()
        # /clock first: followers' clocks (the recorder's log time, timers) are at k when
        # the sample arrives (docs/simulator.md)
        if self._send_clock is not None and k % self.clock_every == 0:
            self._send_clock(self._clock_writer.encode(ns))
        raw = self._osem_writer.encode(ns, y)
        s.published(time.perf_counter())
        self._send_osem(raw)
        if self.publish_truth and k % self.truth_decimation == 0:
            if self._truth_writer is None:
                names = euler_channels()
                if len(names) != len(truth):
                    names = list(getattr(self.plant, "truth_names", None) or
                                 getattr(self.plant.model, "dof_names"))
                # every stage's Euler displacement, in the suspension's (world) frame
                self._truth_writer = qm.SampleWriter.jointstate(
                    names, "position", frame_id=frame_id(self.get_namespace(), "world"))
            self._send_truth(self._truth_writer.encode(ns, truth))

    def _advance(self, n=1):
        """Apply ``self.u`` over the next ``n`` samples."""
        for _ in range(n):
            self.plant.step(self.u)
        if self.stepper.advance(n):
            self._finish()

    def _next(self):
        """Lockstep: step one sample, then publish the next (unless the run is complete)."""
        self._advance()
        if not self.stepper.done:
            self._publish_sample()

    def _finish(self):
        s = self.stepper
        result = s.summary()
        if self.summary_path:
            # Written before the event: a supervising process that sees this node exit
            # by itself learns the result from the file, whether or not the event reached
            # it (a reader that DDS discovery had not matched yet never gets it).
            extra = ({"perturb_seed": self.perturb_seed, "perturbation": self.perturbation}
                     if self.perturbation else {})
            self._write_summary({**result, "t": s.t, **extra})
        self._event(result)
        self.publish_diagnostics()
        self.get_logger().info(f"run complete: {s.k} samples, {s.missed} missed cycles")
        if self._timer is not None:
            self._timer.cancel()
        if self.exit_when_done:
            self.finished = True

    def _write_summary(self, obj):
        tmp = f"{self.summary_path}.tmp"
        try:
            with open(tmp, "w") as f:
                json.dump(obj, f, indent=2)
            os.replace(tmp, self.summary_path)   # atomic: a reader never sees half a file
        except OSError as exc:
            self.get_logger().error(f"cannot write the run summary {self.summary_path}: {exc}")

    def _event(self, obj):
        obj = dict(obj)
        obj.setdefault("t", self.stepper.t)
        obj.setdefault("node", self.get_fully_qualified_name())
        self.pub_events.publish(qm.json_to_string(obj))

    def _on_drive(self, raw):
        with self._lock:
            t_rx = time.perf_counter()
            ns, u, problem = self._drive_reader.decode(raw)
            if u is None or not qm.all_finite(u):
                self.stepper.bad_drives += 1
                if u is None:
                    self._warn_once("bad_drive", f"ignoring a malformed drive: {problem}")
                else:
                    self._warn_once("nonfinite_drive", "ignoring a drive with non-finite values")
                return
            use, advance = self.stepper.drive(ns, t_rx)
            if use:
                self.u = u
            if advance:
                self._next()

    # --------------------------------------------------------------- lockstep
    def _lockstep_watch(self):
        s = self.stepper
        if s.done:
            return
        if not s.started:
            if self._peers_ready():
                self._start()
            return
        if s.timed_out(time.perf_counter()):
            self._warn_once("miss", f"no drive for t={s.t:.6f} s within "
                                    f"{self.timeout_s} s; applying the last drive")
            self._next()

    def _peers_ready(self):
        """True once the drive publishers and osem subscribers are matched (or waited out)."""
        matched = (self.count_publishers(self.sub_drive.topic_name),
                   self.pub_osem.get_subscription_count(),
                   self.pub_events.get_subscription_count())
        verdict = self._gate.check(time.monotonic(), matched)
        if verdict == "waited_out":
            (n, m, e), (pn, pm, pe) = matched, self._gate.needed
            self.get_logger().warning(
                f"starting with {n} of {pn} drive publishers, {m} of {pm} osem subscribers "
                f"and {e} of {pe} events readers after {self._gate.start_wait_s} s")
        return verdict is not None

    def _start(self):
        self.stepper.start(time.perf_counter())
        self._event({"type": "run_start", "mode": self.mode, "sample_rate_hz": self.fs})
        self.get_logger().info(
            f"{self.mode} run started at {self.fs:g} Hz with "
            f"{self.count_publishers(self.sub_drive.topic_name)} drive publisher(s) and "
            f"{self.pub_osem.get_subscription_count()} osem subscriber(s)")
        self._publish_sample()

    # --------------------------------------------------------------- realtime
    def _realtime_start(self):
        if not self._peers_ready():
            return
        self._wait_timer.cancel()
        with self._lock:
            self._start()
        if self.realtime_clock == "thread":
            self._thread = PeriodicThread(1.0 / self.fs, self._tick, self._lock)
            self._thread.start()
        else:
            self._timer = self.create_timer(1.0 / self.fs, lambda: self._tick())

    def _tick(self, late=None):
        """One realtime sample period; ``late``: periods the thread clock slept through
        (None, the rclpy timer: as many as the wall clock is behind). False ends the run."""
        s = self.stepper
        if not s.tick():
            return False
        self._advance()
        if late is None:
            late = s.periods_behind(time.perf_counter())
        self._advance(s.catch_up(late))    # stepped, not published
        if s.done:
            return False
        self._publish_sample()
        return True

    # ------------------------------------------------------------ diagnostics
    def latency_stats(self, last=None):
        """p50, p99 and max of the osem-to-drive latency [s] (``Stepper.latency_stats``)."""
        return self.stepper.latency_stats(last)

    def publish_diagnostics(self):
        """Publish this node's DiagnosticStatus on /diagnostics (``Stepper.status``;
        latency of the last 4096 samples)."""
        values, level, msg = self.stepper.status(time.perf_counter())
        status = qm.diagnostic_status(self.get_fully_qualified_name(), values, level, msg,
                                      hardware_id=self.get_namespace())
        publish_status(self, self.pub_diag, status)

    def _warn_once(self, key, text):
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text + " (reported once)")

    def on_shutdown(self):
        """Stop the realtime thread; last diagnostics before the node is destroyed."""
        if self._thread is not None:
            self._thread.stop()
        self.publish_diagnostics()

    def destroy_node(self):
        """Stop the realtime thread before the node's entities go."""
        if self._thread is not None:
            self._thread.stop()
        return super().destroy_node()


def main(args=None):
    """Console entry ``quad-sim``: run one simulator node (``--ros-args`` for parameters).

    ``-h`` / ``--help`` lists the parameters and exits 0 before ROS is initialised.
    """
    from quad_msgs_tools.node_runtime import node_usage

    def usage():        # built only when --help asks for it
        return node_usage("quad-sim", __doc__, [
            ("read-only parameters", _READ_ONLY),
            ("runtime parameters (settable while running)", _RUNTIME)])
    return run_nodes_main(lambda ctx: SimNode(context=ctx), args=args, usage=usage,
                          prog="quad-sim")


if __name__ == "__main__":
    raise SystemExit(main())
