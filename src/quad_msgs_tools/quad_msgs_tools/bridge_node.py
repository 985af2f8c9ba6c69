"""``quad-bridge``: a hardware-bridge template between a DAQ and the damping node.

The bridge stands where the simulator stands (docs/bridge.md): a wall-clock thread reads
the ADC at ``sample_rate_hz`` and publishes ``osem`` (sensor_msgs/JointState, names
``channel_names``, position = reading [m], stamped with the DAQ's time of the sample,
frame ``<namespace>/M0``); every ``drive`` (JointState, effort = coil force [N], the
same names in any order, stamped with the ``osem`` sample it answers) goes through
:class:`quad_msgs_tools.daq.DriveDeadline` and, if it is on time and well formed, to the
DAC, which holds it until the next one.
Counts go to ``/diagnostics`` under the node's fully qualified name.

A lab copies this module, writes a :class:`quad_msgs_tools.daq.DaqBackend` for its DAQ
and adds it to :data:`BACKENDS` (the one place to touch here); ``fake`` is the only
backend shipped (:class:`quad_msgs_tools.daq.FakeDaq`).

Parameters (read-only unless marked runtime; ranges are in the descriptors):

======================== ===========================================================
``backend``              DAQ backend, a key of :data:`BACKENDS` (``fake``)
``sample_rate_hz``       ADC rate [Hz]; the backend's sample period must agree
``osem_reliability``     best_effort (default, as sensor drivers publish) | reliable
``drive_reliability``    drive subscription: best_effort (matches any publisher) |
                         reliable
``history_depth``        keep-last depth of the osem publisher and drive subscription
``deadline_periods``     a drive older than this many sample periods is late
``dac_limit_n``          runtime: coil force limit [N]; a drive beyond is clipped
``silence_timeout_s``    runtime: no applied drive for this long ramps the DAC to zero
                         (0: hold the last value for ever) [s]
``silence_ramp_s``       runtime: duration of that ramp [s] (0: step to zero)
``channel_names``        the six OSEM channel names in ADC / DAC order: the suspension's
                         layout ``names`` (default: the backend's ``channels``, F1..SD
                         for ``fake``; a triple's bridge: T1 T2 T3 LF RT SD)
``frame_id``             osem ``header.frame_id`` ('' = ``<namespace>/M0``)
``hardware_id``          diagnostics ``hardware_id`` ('' = the namespace)
``diagnostics_period_s`` period of the ``/diagnostics`` report [s]
``fake.*``               the fake backend's model (declared only with ``backend=fake``)
======================== ===========================================================
"""

import math
import threading
import time
from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from quad_msgs_tools import messages as qm
from quad_msgs_tools.conventions import OSEM_NAMES, TOPICS, frame_id as stage_frame_id
from quad_msgs_tools.daq import DEFAULT_FAKE_OFFSET_M, DriveDeadline, FakeDaq
from quad_msgs_tools.node_params import parameter_descriptor
from quad_msgs_tools.node_runtime import (PeriodicThread, node_usage, publish_status,
                                          raw_publish, run_nodes_main, steady_clock)

__all__ = ["BridgeNode", "BACKENDS", "register_backend", "PARAMETERS", "FAKE_PARAMETERS",
           "RELIABILITIES", "check_channel_names", "main"]

#: Accepted values of ``osem_reliability`` and ``drive_reliability``.
RELIABILITIES = ("best_effort", "reliable")

#: The bridge's parameters: name -> (default, description, range or choices, read_only).
#: A range is ``(low, high)`` (ints: an IntegerRange, floats: a FloatingPointRange,
#: both enforced by rclpy, NaN included); choices are a tuple of strings.
PARAMETERS = {
    "backend": ("fake", "DAQ backend: a key of bridge_node.BACKENDS (shipped: fake)",
                None, True),
    "sample_rate_hz": (256.0, "ADC sample rate [Hz] of the bridge's wall clock; the "
                       "backend's sample period must be its inverse", (1.0, 65536.0), True),
    "osem_reliability": ("best_effort", "QoS reliability of the osem publisher: "
                         "best_effort (sensor-data practice; matched only by best-effort "
                         "readers) or reliable", RELIABILITIES, True),
    "drive_reliability": ("best_effort", "QoS reliability of the drive subscription: "
                          "best_effort matches reliable and best-effort publishers alike",
                          RELIABILITIES, True),
    "history_depth": (1000, "keep-last depth of the osem publisher and the drive "
                      "subscription [samples]", (1, 100000), True),
    "deadline_periods": (1.0, "a drive that arrives more than this many sample periods "
                         "after the stamp of the sample it answers is dropped as late",
                         (0.01, 1000.0), True),
    "dac_limit_n": (1.0, "coil force limit [N]: a drive beyond it is clipped to it and "
                    "counted (runtime)", (1e-9, 1000.0), False),
    "silence_timeout_s": (0.5, "no applied drive for this long [s] starts the ramp of "
                          "the DAC to zero; 0 holds the last value for ever (runtime)",
                          (0.0, 3600.0), False),
    "silence_ramp_s": (1.0, "duration of the ramp to zero after a silence [s]; 0 steps "
                       "to zero (runtime)", (0.0, 3600.0), False),
    "frame_id": ("", "header.frame_id of osem; '' = '<namespace>/M0' without the "
                 "leading slash ('M0' in the root namespace)", None, True),
    "hardware_id": ("", "hardware_id of the diagnostics status; '' = the namespace",
                    None, True),
    "diagnostics_period_s": (1.0, "period of the /diagnostics report [s]",
                             (0.01, 3600.0), True),
}

#: Parameters of the ``fake`` backend (declared by :func:`fake_backend`), same layout.
FAKE_PARAMETERS = {
    "fake.offset_m": (list(DEFAULT_FAKE_OFFSET_M), "readings with zero force, per channel [m]",
                      None, True),
    "fake.gain_m_per_n": (1e-3, "static response of each reading to its own coil [m/N]",
                          (-1.0, 1.0), True),
    "fake.time_constant_s": (0.0, "first-order time constant of that response [s] "
                             "(0 = static)", (0.0, 1000.0), True),
    "fake.noise_m": (0.0, "rms of white Gaussian reading noise [m]", (0.0, 1.0), True),
    "fake.seed": (0, "seed of the noise generator", (0, 2**31 - 1), True),
}


#: Description of ``channel_names`` (declared after the backend: its default is the
#: backend's ``channels``).
CHANNEL_NAMES_TEXT = ("the six OSEM channel names of osem and drive, in ADC / DAC channel "
                      "order: the suspension's OSEM layout names (default: the backend's "
                      "channels, F1..SD)")


def check_channel_names(names):
    """Six unique non-empty channel names (tuple of str); raises ValueError otherwise."""
    names = tuple(names or ())
    if len(names) != len(OSEM_NAMES) or len(set(names)) != len(names) or \
            not all(isinstance(n, str) and n for n in names):
        raise ValueError(f"channel_names must be {len(OSEM_NAMES)} unique non-empty names "
                         f"(the suspension's OSEM layout, e.g. {list(OSEM_NAMES)}), "
                         f"got {list(names)}")
    return names


def _descriptor(text, limits, read_only):
    # limits: a (lo, hi) range or a tuple of allowed strings
    if isinstance(limits, tuple) and len(limits) == 2 and not isinstance(limits[0], str):
        return parameter_descriptor(text, read_only, lo_hi=limits)
    return parameter_descriptor(text, read_only, choices=limits or None)


def declare_table(node, table):
    """Declare ``table``'s parameters on ``node`` and return their values.

    Parameters
    ----------
    node : rclpy.node.Node
    table : dict
        ``{name: (default, description, range or choices, read_only)}`` as
        :data:`PARAMETERS`.

    Returns
    -------
    dict
        ``{name: value}``.

    Raises
    ------
    ValueError
        A value outside its choices (rclpy itself refuses values outside a range).
    """
    out = {}
    for name, (default, text, limits, read_only) in table.items():
        node.declare_parameter(name, default, _descriptor(text, limits, read_only))
        out[name] = node.get_parameter(name).value
        if isinstance(limits, tuple) and limits and isinstance(limits[0], str) \
                and out[name] not in limits:
            raise ValueError(f"{name} must be one of {limits}, got {out[name]!r}")
    return out


def fake_backend(node, sample_period_s):
    """Build the ``fake`` backend from the node's ``fake.*`` parameters.

    Parameters
    ----------
    node : rclpy.node.Node
        The bridge, for declaring the backend's own parameters.
    sample_period_s : float
        ``1 / sample_rate_hz`` [s].

    Returns
    -------
    quad_msgs_tools.daq.FakeDaq
    """
    p = declare_table(node, FAKE_PARAMETERS)
    offset = list(p["fake.offset_m"])
    if len(offset) != len(OSEM_NAMES):
        raise ValueError(f"fake.offset_m needs {len(OSEM_NAMES)} values (one per channel), "
                         f"got {len(offset)}")
    return FakeDaq(sample_period_s, offset_m=offset, gain_m_per_n=p["fake.gain_m_per_n"],
                   time_constant_s=p["fake.time_constant_s"], noise_m=p["fake.noise_m"],
                   seed=p["fake.seed"])


#: Backends by the name the ``backend`` parameter gives: ``factory(node,
#: sample_period_s) -> DaqBackend`` (not yet opened). A factory may declare parameters
#: of its own on ``node``, prefixed with its name (``mydaq.device``).
#: **A lab adds its backend here**, e.g. ``BACKENDS["mydaq"] = mylab_daq.make_backend``,
#: or calls :func:`register_backend` before :func:`main`.
BACKENDS = {
    "fake": fake_backend,
}


def register_backend(name, factory):
    """Make ``factory`` selectable as ``backend:=name`` (see :data:`BACKENDS`)."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"a backend name must be a non-empty string, got {name!r}")
    BACKENDS[name] = factory


def _qos(reliability, depth):
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=int(depth),
                      reliability=(ReliabilityPolicy.BEST_EFFORT if reliability == "best_effort"
                                   else ReliabilityPolicy.RELIABLE),
                      durability=DurabilityPolicy.VOLATILE)


# Counts whose growth since the last report makes the report a warning.
_TROUBLE = ("drives_late", "drives_malformed", "drives_unknown", "drives_duplicate",
            "drives_clipped", "adc_errors", "dac_errors", "adc_late_ticks", "adc_repeats")


class BridgeNode(Node):
    """The hardware bridge: ADC -> ``osem``, ``drive`` -> deadline -> DAC.

    Parameters
    ----------
    daq : quad_msgs_tools.daq.DaqBackend, optional
        Not yet opened; built by ``BACKENDS[backend]`` if omitted. Its
        ``sample_period_s`` must equal ``1 / sample_rate_hz`` (within 1 ppm).
    node_name : str
    **kwargs
        Passed to ``rclpy.node.Node`` (``namespace``, ``context``,
        ``parameter_overrides``, ...).

    Attributes
    ----------
    daq : DaqBackend
    gate : quad_msgs_tools.daq.DriveDeadline
        Touch it only with :attr:`lock` held (the sample thread shares it).
    lock : threading.Lock
    """

    def __init__(self, daq=None, node_name="bridge", **kwargs):
        super().__init__(node_name, **kwargs)
        p = declare_table(self, PARAMETERS)
        self.params = p
        self.fs = float(p["sample_rate_hz"])
        period_s = 1.0 / self.fs
        if daq is None:
            if p["backend"] not in BACKENDS:
                raise ValueError(f"unknown backend {p['backend']!r}; expected one of "
                                 f"{sorted(BACKENDS)}")
            daq = BACKENDS[p["backend"]](self, period_s)
        if not math.isclose(daq.sample_period_s, period_s, rel_tol=1e-6):
            raise ValueError(f"the backend's sample period {daq.sample_period_s!r} s is not "
                             f"1 / sample_rate_hz = {period_s!r} s")
        self.daq = daq
        # the channels carry the suspension's own OSEM names (its layout's, in the DAQ's
        # channel order): declared after the backend, whose ``channels`` is the default
        self.declare_parameter("channel_names", list(getattr(daq, "channels", OSEM_NAMES)),
                               parameter_descriptor(CHANNEL_NAMES_TEXT, True))
        self.channel_names = check_channel_names(self.get_parameter("channel_names").value)
        period_ns = round(1e9 / self.fs)
        deadline_ns = round(p["deadline_periods"] * 1e9 / self.fs)
        # Remember at least 16 s of samples, and always more than the deadline spans.
        memory = max(16 * int(self.fs), int(math.ceil(p["deadline_periods"])) + 8)
        self.gate = DriveDeadline(period_ns, deadline_ns=deadline_ns,
                                  limit_n=p["dac_limit_n"],
                                  silence_timeout_s=p["silence_timeout_s"],
                                  silence_ramp_s=p["silence_ramp_s"], memory=memory,
                                  n_channels=len(self.channel_names))
        self.lock = threading.Lock()
        self.frame_id = p["frame_id"] or stage_frame_id(self.get_namespace())
        self.hardware_id = p["hardware_id"] or self.get_namespace()
        self.adc_errors = self.dac_errors = self.adc_late_ticks = self.adc_repeats = 0
        # How late the sample thread woke after each tick's deadline [s]: the host's
        # share of every latency (a starved process shows here before anywhere else).
        self._wake_late = deque(maxlen=4096)
        self._k = 1                       # index of the next tick's deadline
        self.last_issue = None            # latest problem, for the diagnostics message
        self._warned = set()
        self._prev = {}
        self._stopped = False

        self.pub_osem = self.create_publisher(
            JointState, TOPICS["osem"], _qos(p["osem_reliability"], p["history_depth"]))
        self._send_osem = raw_publish(self.pub_osem)
        self._osem_writer = qm.SampleWriter.jointstate(self.channel_names, "position",
                                                       frame_id=self.frame_id)
        self.pub_diag = self.create_publisher(DiagnosticArray, TOPICS["diagnostics"], 10)
        # raw: drives are read at fixed offsets when they have the suite's layout
        # (qm.JointStateReader); any other JointState is decoded by name
        self._drive_reader = qm.JointStateReader(self.channel_names, "effort")
        self.sub_drive = self.create_subscription(
            JointState, TOPICS["drive"], self._on_drive,
            _qos(p["drive_reliability"], p["history_depth"]), raw=True)
        self.add_post_set_parameters_callback(self._apply)
        self._diag_timer = self.create_timer(float(p["diagnostics_period_s"]),
                                             self.publish_diagnostics, clock=steady_clock())

        self.daq.open()
        # The sample clock: rclpy timers skip ticks and drift under load, a
        # PeriodicThread holds the rate (node_runtime.PeriodicThread).
        self._thread = PeriodicThread(period_s, self._tick)
        self._thread.start()

    # ------------------------------------------------------------ parameters
    def _apply(self, params):
        # rclpy has already checked the ranges (and refused sets of read-only ones)
        new = {q.name: q.value for q in params}
        with self.lock:
            self.gate.configure(limit_n=new.get("dac_limit_n"),
                                silence_timeout_s=new.get("silence_timeout_s"),
                                silence_ramp_s=new.get("silence_ramp_s"))

    # ---------------------------------------------------------------- sample
    def _tick(self, late):
        """One ADC period, on the sample thread. ``late``: periods it slept through,
        whose samples are lost (a real DAQ with a FIFO would deliver them)."""
        # PeriodicThread's grid: tick k is due at t0 + k * period (node_runtime)
        woke = time.perf_counter() - (self._thread.t0 + self._k * self._thread.period)
        self._k += 1 + late
        with self.lock:
            if self._stopped:
                return False
            self.adc_late_ticks += late
            self._wake_late.append(woke)
            try:
                stamp, y = self.daq.read_adc()
                data = self._osem_writer.encode(stamp, y)     # checks stamp and shape
            except Exception as exc:  # noqa: BLE001 -- a DAQ error must not stop the clock
                self.adc_errors += 1
                self._issue("adc", f"ADC read failed: {type(exc).__name__}: {exc}")
                return True
            # the stamp is recorded before the sample goes out, so that its drive,
            # however fast, finds it
            if not self.gate.sample(stamp):
                # no new sample since the last read: the read before came late enough
                # to get this period's sample already (or the backend's clock is wrong)
                self.adc_repeats += 1
                self._issue("adc_stamp", f"ADC stamp {stamp} ns is not after the previous "
                            "one (no new sample); not published")
                return True
            u = self.gate.tick(self.daq.now_ns())
            if u is not None:
                self._write(u)
        try:
            self._send_osem(data)
        except Exception as exc:  # noqa: BLE001 -- the clock must keep running
            if not self.context.ok():
                return False        # the context is going down: stop the clock
            with self.lock:
                self.adc_errors += 1
                self._issue("publish", f"osem publish failed: {type(exc).__name__}: {exc}")
        return True

    def _write(self, u):
        # with self.lock held
        try:
            self.daq.write_dac(u)
        except Exception as exc:  # noqa: BLE001 -- count, hold, keep running
            self.dac_errors += 1
            self._issue("dac", f"DAC write failed: {type(exc).__name__}: {exc}")

    def _on_drive(self, raw):
        ns, u, problem = self._drive_reader.decode(raw)
        with self.lock:
            if self._stopped:
                return
            v = self.gate.drive(ns, u, self.daq.now_ns())
            if v.forces is not None:
                self._write(v.forces)
            if v.kind != "applied" or v.reason:
                self._issue(v.kind, f"drive {v.kind}: {problem or v.reason}")

    def _issue(self, key, text):
        # with self.lock held: the latest reason for the diagnostics, logged once per kind
        self.last_issue = text
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text + " (further ones only counted)")

    # ----------------------------------------------------------- diagnostics
    def counts(self, percentiles=False):
        """Consistent snapshot of the bridge's counts (one lock, one instant).

        Parameters
        ----------
        percentiles : bool
            Also the latency and clock percentiles (~0.5 ms of numpy: the diagnostics
            want them, a loop polling the counts does not).

        Returns
        -------
        dict
            ``samples_read``, ``drives_applied``, ``drives_late``, ``drives_malformed``,
            ``drives_unknown``, ``drives_duplicate``, ``drives_clipped``, ``silences``,
            ``silent`` (bool), ``adc_errors``, ``dac_errors``, ``adc_late_ticks``,
            ``adc_repeats`` (ints),
            ``last_latency_s``, ``max_latency_s``, ``latency_p50_s``, ``latency_p99_s``
            (arrival minus stamp of the drives that answered a published sample, the
            percentiles over the last 4096 of them), ``clock_late_p99_s``,
            ``clock_late_max_s`` (how late the sample thread woke after its deadlines,
            last 4096 ticks): floats [s], NaN before there is one; the last four only
            with ``percentiles``.
        """
        with self.lock:
            if percentiles:      # copies only: the sample thread waits for this lock
                lat = list(self.gate.latencies_ns)
                woke = list(self._wake_late)
            s = self.gate.snapshot()
            out = {"samples_read": s["samples"], "drives_applied": s["applied"],
                   "drives_late": s["late"], "drives_malformed": s["malformed"],
                   "drives_unknown": s["unknown"], "drives_duplicate": s["duplicate"],
                   "drives_clipped": s["clipped"], "silences": s["silences"],
                   "silent": s["silent"], "adc_errors": self.adc_errors,
                   "dac_errors": self.dac_errors, "adc_late_ticks": self.adc_late_ticks,
                   "adc_repeats": self.adc_repeats}
            for k in ("last_latency_s", "max_latency_s"):
                out[k] = math.nan if s[k] is None else float(s[k])
            out["last_issue"] = self.last_issue
        if percentiles:
            def pct(a, q):
                return float(np.percentile(a, q)) if a else math.nan
            out["latency_p50_s"] = pct(lat, 50) * 1e-9
            out["latency_p99_s"] = pct(lat, 99) * 1e-9
            out["clock_late_p99_s"], out["clock_late_max_s"] = pct(woke, 99), pct(woke, 100)
        return out

    def publish_diagnostics(self):
        """Publish the bridge's DiagnosticStatus (name: the node's fully qualified name).

        Level WARN while the DAC is ramped to zero after a silence, or when a trouble
        count (late, malformed, unknown, duplicate or clipped drives, ADC/DAC errors,
        late ADC ticks, repeated ADC stamps) grew since the last report; OK otherwise.
        """
        c = self.counts(percentiles=True)
        issue = c.pop("last_issue")
        values = dict(c, backend=self.params["backend"], sample_rate_hz=self.fs,
                      osem_reliability=self.params["osem_reliability"],
                      frame_id=self.frame_id)
        grew = [k for k in _TROUBLE if c[k] > self._prev.get(k, 0)]
        self._prev = {k: c[k] for k in _TROUBLE}
        if c["silent"]:
            level = "WARN"
            msg = (f"no drive applied for over silence_timeout_s="
                   f"{self.gate.silence_timeout_s:g} s: DAC ramped to zero")
        elif grew:
            level, msg = "WARN", f"{', '.join(grew)} grew; latest: {issue}"
        else:
            level = "OK"
            msg = "running" if c["drives_applied"] else "waiting for drive"
        publish_status(self, self.pub_diag, qm.diagnostic_status(
            self.get_fully_qualified_name(), values, level, msg, hardware_id=self.hardware_id))

    # -------------------------------------------------------------- shutdown
    def stop(self):
        """Stop the sample clock, put zero on the DAC and close it (idempotent).

        Zero rather than hold: a DAC left holding a force by a process that is gone
        drives the suspension with nobody watching.
        """
        thread = getattr(self, "_thread", None)
        if thread is None:          # the constructor failed before the clock started
            return
        thread.stop()
        with self.lock:
            if self._stopped:
                return
            self._stopped = True
            try:
                self.daq.write_dac(np.zeros(len(self.channel_names)))
            except Exception as exc:  # noqa: BLE001 -- still close it
                self.get_logger().error(f"could not zero the DAC: {exc}")
            finally:
                self.daq.close()

    def on_shutdown(self):
        """``run_nodes_main``'s hook: stop, then the last diagnostics."""
        self.stop()
        self.publish_diagnostics()

    def destroy_node(self):
        """Stop the sample thread and release the DAQ before the node's entities go."""
        self.stop()
        return super().destroy_node()


def usage():
    """The ``--help`` text of ``quad-bridge``."""
    def plain(table):
        return {n: (d, t) for n, (d, t, _, _) in table.items()}
    names = {"channel_names": (list(OSEM_NAMES), CHANNEL_NAMES_TEXT)}
    return node_usage("quad-bridge", __doc__, [("parameters", {**plain(PARAMETERS), **names}),
                                               ("fake backend (backend:=fake)",
                                                plain(FAKE_PARAMETERS))])


def main(args=None):
    """Console entry ``quad-bridge``: run one bridge (``--ros-args`` for parameters)."""
    return run_nodes_main(lambda ctx: BridgeNode(context=ctx), args=args, usage=usage,
                          prog="quad-bridge")


if __name__ == "__main__":
    raise SystemExit(main())
