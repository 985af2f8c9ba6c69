"""Plant simulator node: steps ``quad_plant_sim.simulator.PlantSimulator`` over ROS.

Publishes (relative to the suspension namespace) ``osem`` and ``truth``
(sensor_msgs/JointState), ``events`` (kicks, run start/end) and ``/diagnostics``; in
lockstep mode also ``/clock``. Subscribes ``drive`` (coil forces, effort [N]).

Modes (parameter ``mode``, read-only):

``lockstep``
    Publish ``/clock`` = k / fs, then ``osem``/``truth`` of sample k; wait for the
    ``drive`` stamped k / fs; apply it over [k, k+1) and go on at once. If it has not
    come after ``lockstep_timeout_s`` (wall clock), count a miss and apply the last
    drive. Deterministic, faster than real time. Starts when ``lockstep_peers``
    publishers of ``drive`` are matched (or after ``start_wait_s``). Only the drive is
    waited for: changes made through the parameter services (the supervisor's, a
    user's) land after their wall-time latency times the run's speed (docs/nodes.md).
``realtime``
    A wall-clock timer at ``sample_rate_hz``; each tick applies the latest drive and
    publishes the next sample. A tick whose drive for the previous sample has not
    arrived counts as missed; late ticks are caught up by stepping without publishing.

Parameters: ``sample_rate_hz``, ``mode``, ``seed``, ``suspension_config``,
``osem_config``, ``duration_s`` (simulated, 0 = forever), ``kicks`` (schedule,
``"T:DOF:SIZE[:KIND]"``), ``lockstep_timeout_s``, ``lockstep_peers``, ``start_wait_s``,
``wait_for_subscribers``, ``wait_for_event_readers``, ``publish_truth``,
``truth_decimation``, ``exit_when_done``, ``summary_path`` -- read-only; runtime:
``kick`` (``"DOF:SIZE[:KIND]"``, applied at the next sample), ``ground``,
``sensor_noise``, ``fault_channel`` / ``fault_amplitude_m`` / ``fault_frequency_hz``
(an injected sinusoidal OSEM fault, added to the published reading only).
"""

import contextlib
import itertools
import json
import math
import os
import threading
import time
from collections import deque

import numpy as np
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from diagnostic_msgs.msg import DiagnosticArray

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES, TOPICS, euler_channels
from quad_msgs_tools.node_runtime import (PeriodicThread, event_qos, publish_status, raw_publish,
                                          run_nodes_main, sample_qos)
from quad_plant_sim.scenario import KickSchedule, parse_kick

__all__ = ["SimNode", "main", "MODES"]

MODES = ("lockstep", "realtime")
REALTIME_CLOCKS = ("thread", "timer")

_READ_ONLY = {
    "sample_rate_hz": (256.0, "sample rate of the simulation [Hz]"),
    "mode": ("lockstep", "lockstep (publishes /clock, waits for each drive) or realtime"),
    "realtime_clock": ("thread", "realtime sample clock: thread (drift-free wall-clock "
                                 "thread) or timer (rclpy timer)"),
    "seed": (0, "seed of the ground-motion and sensor-noise generators"),
    "suspension_config": ("quad_aligo.yaml", "suspension parameter file (name in config/ or path)"),
    "osem_config": ("quad_osems.yaml", "OSEM geometry file (name in config/ or path)"),
    "duration_s": (0.0, "simulated time to run [s]; 0 runs until stopped"),
    "kicks": (Parameter.Type.STRING_ARRAY, "scheduled kicks 'T:DOF:SIZE[:KIND]'"),
    "lockstep_timeout_s": (0.5, "wall time to wait for a drive before counting a miss [s]"),
    "lockstep_peers": (1, "drive publishers to wait for before lockstep starts"),
    "wait_for_subscribers": (0, "osem subscribers to wait for before the run starts"),
    "wait_for_event_readers": (0, "events subscribers to wait for before the run starts "
                                  "(a reader matched at the start gets run_complete)"),
    "start_wait_s": (20.0, "longest wall time to wait for the peers [s]"),
    "clock_period_s": (0.0, "lockstep: publish /clock every this much simulated time [s] "
                            "(0 = every sample)"),
    "history_depth": (1000, "history of the per-sample publishers (osem, truth, /clock) "
                            "[samples]: a reliable reader lagging by more loses samples"),
    "publish_truth": (True, "publish every stage's Euler displacement on truth"),
    "truth_decimation": (1, "publish truth every N-th sample"),
    "exit_when_done": (False, "end the process when duration_s is reached"),
    "summary_path": ("", "JSON run summary (samples, missed cycles) written when the run "
                         "completes ('' = none)"),
}
_RUNTIME = {
    "kick": ("", "kick at the next sample: 'DOF:SIZE[:KIND]' (N s or N)"),
    "ground": (True, "suspension-point (ground) motion on"),
    "sensor_noise": (True, "OSEM sensor noise on"),
    "ground_scale": (1.0, "factor on the configured ground-motion ASD"),
    "sensor_noise_scale": (1.0, "factor on the configured OSEM-noise ASD"),
    "fault_channel": ("", "OSEM channel of an injected sinusoidal fault ('' = none)"),
    "fault_amplitude_m": (0.0, "amplitude of the injected OSEM fault [m]"),
    "fault_frequency_hz": (3.0, "frequency of the injected OSEM fault [Hz]"),
}


def _build_plant(fs, seed, suspension_config, osem_config):
    """The default plant: PlantSimulator over the configured model and geometry."""
    from quad_plant_sim import model as qmodel
    from quad_plant_sim import osem as qosem
    from quad_plant_sim.simulator import PlantSimulator
    model = qmodel.build_quad_model(suspension_config)
    geo = qosem.load_osem_geometry(osem_config)
    return PlantSimulator(model, geo, fs, seed=seed)


class SimNode(Node):
    """The plant simulator node.

    Parameters
    ----------
    plant : object, optional
        Anything with the ``PlantSimulator`` interface (``reset()``, ``output()``,
        ``step(u)``, ``kick(dof, size, kind)``); built from the parameters if omitted.
    node_name : str
    **kwargs
        Passed to ``rclpy.node.Node`` (``namespace``, ``context``,
        ``parameter_overrides``, ``cli_args``, ...).
    """

    def __init__(self, plant=None, node_name="sim", **kwargs):
        super().__init__(node_name, **kwargs)
        for name, (default, text) in _READ_ONLY.items():
            self.declare_parameter(name, default, ParameterDescriptor(
                description=text, read_only=True))
        for name, (default, text) in _RUNTIME.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=text))
        p = {n: self._value(n) for n in list(_READ_ONLY) + list(_RUNTIME)}
        reason = self._check_static(p)
        if reason:
            raise ValueError(reason)
        self.fs = float(p["sample_rate_hz"])
        self.mode = p["mode"]
        self.realtime_clock = p["realtime_clock"]
        # Only the realtime thread clock touches the plant from a second thread.
        self._lock = (threading.Lock() if self.mode == "realtime" and
                      self.realtime_clock == "thread" else contextlib.nullcontext())
        self._thread = None
        self.dt_ns = 1e9 / self.fs
        self.n_total = int(round(p["duration_s"] * self.fs)) if p["duration_s"] > 0 else None
        self.schedule = KickSchedule(p["kicks"] or [], self.fs)
        self.timeout_s = float(p["lockstep_timeout_s"])
        self.peers = int(p["lockstep_peers"])
        self.listeners = int(p["wait_for_subscribers"])
        self.event_readers = int(p["wait_for_event_readers"])
        self.summary_path = p["summary_path"]
        self.start_wait_s = float(p["start_wait_s"])
        self.publish_truth = bool(p["publish_truth"])
        self.truth_decimation = int(p["truth_decimation"])
        self.clock_every = max(1, int(round(float(p["clock_period_s"]) * self.fs)))
        self.exit_when_done = bool(p["exit_when_done"])

        self.plant = plant if plant is not None else _build_plant(
            self.fs, int(p["seed"]), p["suspension_config"], p["osem_config"])
        self.plant.reset()
        self._apply_disturbance(p)
        self._fault = (p["fault_channel"], float(p["fault_amplitude_m"]),
                       float(p["fault_frequency_hz"]))
        self._pending_kicks = []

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
        self._osem_writer = qm.SampleWriter.jointstate(OSEM_NAMES, "position")
        self._clock_writer = qm.SampleWriter.clock()
        self._truth_writer = None
        self._drive_reader = qm.JointStateReader(OSEM_NAMES, "effort")
        self._no_kicks = not self.schedule.kicks
        # loop state
        self.k = 0                       # index of the sample published last / awaited
        self.u = np.zeros(len(OSEM_NAMES))   # drive applied over the current sample
        self.cycles = 0
        self.missed = 0
        self.late = 0                    # drives that arrived for an already passed sample
        self.late_ticks = 0              # realtime: periods the clock woke up too late to serve
        self.bad_drives = 0
        self.started = False
        self.finished = False
        self.done = False
        self._awaiting = None            # stamp [ns] of the drive we wait for
        self._got_reply = True
        self._t_pub = 0.0                # wall time the current sample was published
        self.latencies = deque(maxlen=200_000)   # osem publish -> drive receive [s]
        # realtime: publish times of the last samples, so that a drive arriving after
        # the next tick still has its latency counted (late ones are the tail)
        self._t_pub_of = {}
        self._t_start_wall = None
        self._t_created = time.monotonic()
        self._t_ready = None
        self.settle_s = 0.3 if (self.peers or self.listeners or self.event_readers) else 0.0
        self._warned = set()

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

    @staticmethod
    def _check_static(p):
        if p["mode"] not in MODES:
            return f"mode must be one of {MODES}, got {p['mode']!r}"
        if p["realtime_clock"] not in REALTIME_CLOCKS:
            return f"realtime_clock must be one of {REALTIME_CLOCKS}, got {p['realtime_clock']!r}"
        fs = p["sample_rate_hz"]
        if not isinstance(fs, float) or not math.isfinite(fs) or fs <= 0:
            return f"sample_rate_hz must be a finite number > 0 Hz, got {fs!r}"
        d = p["duration_s"]
        if not math.isfinite(d) or d < 0:
            return f"duration_s must be finite and >= 0 s, got {d!r}"
        for name in ("lockstep_timeout_s", "start_wait_s"):
            if not math.isfinite(p[name]) or p[name] <= 0:
                return f"{name} must be finite and > 0 s, got {p[name]!r}"
        if not math.isfinite(p["clock_period_s"]) or p["clock_period_s"] < 0:
            return f"clock_period_s must be finite and >= 0 s, got {p['clock_period_s']!r}"
        for name in ("lockstep_peers", "wait_for_subscribers", "wait_for_event_readers"):
            if p[name] < 0:
                return f"{name} must be >= 0, got {p[name]}"
        if p["history_depth"] < 1:
            return f"history_depth must be >= 1, got {p['history_depth']}"
        if p["truth_decimation"] < 1:
            return f"truth_decimation must be >= 1, got {p['truth_decimation']}"
        try:
            KickSchedule(p["kicks"] or [], fs)
        except ValueError as exc:
            return str(exc)
        return SimNode._check_runtime(p)

    @staticmethod
    def _check_runtime(p):
        if p.get("kick"):
            try:
                parse_kick(p["kick"], timed=False)
            except ValueError as exc:
                return str(exc)
        ch = p.get("fault_channel")
        if ch and ch not in OSEM_NAMES:
            return f"fault_channel must be '' or one of {OSEM_NAMES}, got {ch!r}"
        a = p.get("fault_amplitude_m")
        if a is not None and (not math.isfinite(a) or a < 0):
            return f"fault_amplitude_m must be finite and >= 0 m, got {a!r}"
        for name in ("ground_scale", "sensor_noise_scale"):
            v = p.get(name)
            if v is not None and (not math.isfinite(v) or v < 0):
                return f"{name} must be finite and >= 0, got {v!r}"
        f = p.get("fault_frequency_hz")
        if f is not None and (not math.isfinite(f) or f < 0):
            return f"fault_frequency_hz must be finite and >= 0 Hz, got {f!r}"
        return None

    def _validate(self, params):
        p = {q.name: q.value for q in params}
        reason = self._check_runtime(p)
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _apply(self, params):
        with self._lock:
            self._apply_locked(params)

    def _apply_locked(self, params):
        p = {q.name: q.value for q in params}
        if p.get("kick"):
            self._pending_kicks.append(parse_kick(p["kick"], timed=False))
        if {"ground", "sensor_noise", "ground_scale", "sensor_noise_scale"} & set(p):
            self._apply_disturbance(p)
            self._event({"type": "disturbance", **{
                k: self.get_parameter(k).value for k in
                ("ground", "sensor_noise", "ground_scale", "sensor_noise_scale")}})
        if {"fault_channel", "fault_amplitude_m", "fault_frequency_hz"} & set(p):
            self._fault = (self.get_parameter("fault_channel").value,
                           float(self.get_parameter("fault_amplitude_m").value),
                           float(self.get_parameter("fault_frequency_hz").value))
            self._event({"type": "fault", "channel": self._fault[0],
                         "amplitude_m": self._fault[1], "frequency_hz": self._fault[2]})

    def _apply_disturbance(self, p):
        # The simulator core owns (and checks) the disturbances; the node forwards them.
        self.plant.set_disturbance(**{k: p[k] for k in ("ground", "sensor_noise",
                                                         "ground_scale", "sensor_noise_scale")
                                      if k in p})

    # --------------------------------------------------------------- stepping
    def stamp_ns(self, k):
        """Stamp of sample ``k`` [ns] on the simulator's clock, ``round(k * 1e9 / fs)``."""
        return int(round(k * self.dt_ns))

    def _publish_sample(self):
        k = self.k
        ns = self.stamp_ns(k)
        # Events of sample k come first, then its readings (quad_damping.design.closedloop's
        # order): a kick at k is visible in the outputs of k.
        if self._pending_kicks or not self._no_kicks:
            for kick in self.schedule.due(k) + self._pending_kicks:
                self.plant.kick(kick.dof, kick.size, kick.kind)
                self._event(kick.to_event(t=k / self.fs))
            self._pending_kicks = []
        y, truth = self.plant.output()
        ch, amp, f = self._fault
        if ch and amp > 0:
            y = np.array(y, dtype=float)
            y[OSEM_NAMES.index(ch)] += amp * math.sin(2 * math.pi * f * k / self.fs)
        # /clock first: followers' clocks (the recorder's log time, timers) are at k when
        # the sample arrives (publishing it after osem measured no faster and put the
        # recorder's log times one sample behind the stamps)
        if self.pub_clock is not None and k % self.clock_every == 0:
            self._send_clock(self._clock_writer.encode(ns))
        raw = self._osem_writer.encode(ns, y)
        self._awaiting = ns
        self._got_reply = False
        self._t_pub = time.perf_counter()
        if self.mode == "realtime":
            self._t_pub_of[ns] = self._t_pub
            if len(self._t_pub_of) > 256:
                del self._t_pub_of[next(iter(self._t_pub_of))]
        self._send_osem(raw)
        if self.publish_truth and k % self.truth_decimation == 0:
            if self._truth_writer is None:
                names = euler_channels()
                if len(names) != len(truth):
                    names = list(getattr(self.plant, "truth_names", None) or
                                 getattr(self.plant.model, "dof_names"))
                self._truth_writer = qm.SampleWriter.jointstate(names, "position")
            self._send_truth(self._truth_writer.encode(ns, truth))

    def _advance(self):
        """Apply ``self.u`` over [k, k+1) and move to k + 1."""
        self.plant.step(self.u)
        self.k += 1
        self.cycles += 1
        if self.n_total is not None and self.k >= self.n_total:
            self._finish()

    def _finish(self):
        if self.done:
            return
        self.done = True
        self._awaiting = None
        result = {"type": "run_complete", "samples": self.k, "missed_cycles": self.missed,
                  "late_ticks": self.late_ticks, "late_drives": self.late,
                  "bad_drives": self.bad_drives}
        if self.summary_path:
            # Written before the event: a supervising process that sees this node exit
            # by itself learns the result from the file, whether or not the event reached
            # it (a reader that DDS discovery had not matched yet never gets it).
            self._write_summary({**result, "t": self.k / self.fs})
        self._event(result)
        self.publish_diagnostics()
        self.get_logger().info(f"run complete: {self.k} samples, {self.missed} missed cycles")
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
        obj.setdefault("t", self.k / self.fs)
        obj.setdefault("node", self.get_fully_qualified_name())
        self.pub_events.publish(qm.json_to_string(obj))

    def _on_drive(self, msg):
        with self._lock:
            self._on_drive_locked(msg, time.perf_counter())

    def _on_drive_locked(self, raw, t_rx):
        ns, u, problem = self._drive_reader.decode(raw)
        if u is None:
            self.bad_drives += 1
            self._warn_once("bad_drive", f"ignoring a malformed drive: {problem}")
            return
        if not qm.all_finite(u):
            self.bad_drives += 1
            self._warn_once("nonfinite_drive", "ignoring a drive with non-finite values")
            return
        if self._awaiting is None or ns != self._awaiting or self._got_reply:
            self.late += 1
            if self.mode == "realtime":
                self.u = u       # realtime: the latest drive is applied whatever its stamp
                t_pub = self._t_pub_of.pop(ns, None)
                if t_pub is not None:
                    self.latencies.append(t_rx - t_pub)
            return
        self._got_reply = True
        self.latencies.append(t_rx - self._t_pub)
        if self.mode == "realtime":
            self._t_pub_of.pop(ns, None)
        self.u = u
        if self.mode == "lockstep" and not self.done:
            self._advance()
            if not self.done:
                self._publish_sample()

    # --------------------------------------------------------------- lockstep
    def _lockstep_watch(self):
        if self.done:
            return
        if not self.started:
            if self._peers_ready():
                self._start()
            return
        if not self._got_reply and time.perf_counter() - self._t_pub > self.timeout_s:
            self.missed += 1
            self._warn_once("miss", f"no drive for t={self.k / self.fs:.6f} s within "
                                    f"{self.timeout_s} s; applying the last drive")
            self._advance()
            if not self.done:
                self._publish_sample()

    def _peers_ready(self):
        """True once the drive publishers and osem subscribers are matched (or waited out)."""
        n = self.count_publishers(self.sub_drive.topic_name)
        m = self.pub_osem.get_subscription_count()
        e = self.pub_events.get_subscription_count()
        if n >= self.peers and m >= self.listeners and e >= self.event_readers:
            if self._t_ready is None:
                self._t_ready = time.monotonic()
            # Discovery is matched on our side; give the other side a moment too.
            return time.monotonic() - self._t_ready >= self.settle_s
        if time.monotonic() - self._t_created < self.start_wait_s:
            return False
        self.get_logger().warning(
            f"starting with {n} of {self.peers} drive publishers, {m} of "
            f"{self.listeners} osem subscribers and {e} of {self.event_readers} events "
            f"readers after {self.start_wait_s} s")
        return True

    def _start(self):
        self.started = True
        self._t_start_wall = time.perf_counter()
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
            self._thread = PeriodicThread(1.0 / self.fs, self._thread_tick, self._lock)
            self._thread.start()
        else:
            self._timer = self.create_timer(1.0 / self.fs, self._realtime_tick)

    def _thread_tick(self, late):
        """One sample period of the wall-clock thread (lock held); False ends the thread."""
        if self.done:
            return False
        if not self._got_reply:
            self.missed += 1
        self._advance()
        for _ in range(late):          # periods the thread slept through: stepped, unpublished
            if self.done:              # (periods past the run's end are not counted)
                break
            self.missed += 1
            self.late_ticks += 1
            self._advance()
        if self.done:
            return False
        self._publish_sample()
        return True

    def _realtime_tick(self):
        if self.done:
            return
        if not self._got_reply:
            self.missed += 1
        self._advance()
        # Catch up on ticks the executor could not serve, without publishing them.
        behind = int((time.perf_counter() - self._t_start_wall) * self.fs) - self.k
        while behind > 0 and not self.done:
            self.missed += 1
            self.late_ticks += 1
            self._advance()
            behind -= 1
        if not self.done:
            self._publish_sample()

    # ------------------------------------------------------------ diagnostics
    def latency_stats(self, last=None):
        """p50, p99 and max of the osem-to-drive latency [s] (None when no data).

        Every answered sample counts, in realtime also the drives that came after the
        next tick (the run's last 200 000 samples; ``last``: only the most recent ones).
        """
        if not self.latencies:
            return None, None, None
        src = self.latencies if last is None else itertools.islice(reversed(self.latencies),
                                                                  int(last))
        a = np.fromiter(src, float)
        return float(np.percentile(a, 50)), float(np.percentile(a, 99)), float(a.max())

    def publish_diagnostics(self):
        """Publish this node's DiagnosticStatus on /diagnostics (latency of the last
        4096 samples: the whole run's would cost milliseconds per report)."""
        p50, p99, mx = self.latency_stats(last=4096)
        elapsed = (time.perf_counter() - self._t_start_wall) if self._t_start_wall else 0.0
        values = {"cycles": self.cycles, "missed_cycles": self.missed,
                  "late_drives": self.late, "bad_drives": self.bad_drives,
                  "late_ticks": self.late_ticks,
                  "rate_hz": self.cycles / elapsed if elapsed > 0 else 0.0,
                  "sim_time_s": self.k / self.fs, "mode": self.mode}
        if p50 is not None:
            values.update(latency_p50_s=p50, latency_p99_s=p99, latency_max_s=mx)
        level = "OK" if self.missed == 0 else "WARN"
        msg = "running" if self.started and not self.done else (
            "done" if self.done else "waiting for peers")
        if self.missed:
            msg += f"; {self.missed} of {self.cycles} cycles without a timely drive"
        status = qm.diagnostic_status(self.get_name(), values, level, msg,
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
    """Console entry ``quad-sim``: run one simulator node (``--ros-args`` for parameters)."""
    return run_nodes_main(lambda ctx: SimNode(context=ctx), args=args)


if __name__ == "__main__":
    raise SystemExit(main())
