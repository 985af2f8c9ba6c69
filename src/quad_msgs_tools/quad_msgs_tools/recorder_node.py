"""``quad-record``: record the suite's topics into a rosbag2 (MCAP by default).

The node subscribes with ``raw=True`` (the CDR bytes are written as received, nothing is
decoded), stamps each message with its receive time on the node clock (sim time when
``use_sim_time`` is set) and hands it to a writer thread through a bounded queue, so a
slow disk never blocks the executor; when the queue is full the newest messages are
dropped and counted (reported in the log and on ``/diagnostics``). The writer flushes
every ``flush_period_s``, so a killed recorder loses at most that much
(docs/review.md, "Bags that are not as they should be").

What the bag says about each topic, as rosbag2 records it:

- ``offered_qos_profiles``: the QoS of the topic's publishers
  (``get_publishers_info_by_topic``) when its first message arrives, so ``ros2 bag
  play`` republishes a transient-local topic (``events``, ``supervisor/state``) as
  such; a topic that got no message is declared at close with its publishers' QoS if
  one is known by then, else with the QoS the recorder subscribed with. Which of the
  two each topic got is in the bag's ``custom_data`` (``quad_record.offered_qos_source``:
  ``{topic: "publishers" | "subscription"}``) and in the log. A topic is declared in the
  bag when its first message is written (before it, in the same chunk), not at open.
- Compression (``compression``): zstd MCAP chunks by default (see
  :mod:`quad_msgs_tools.bag`).

A write error (disk full, closed storage, an exception from ``rosbags``) stops the
recorder: it is logged as an error, the node's ``finished`` flag ends its spin loop,
the bag is closed as far as the storage allows, and ``main()`` returns
:data:`EXIT_WRITE_ERROR` with a one-line reason on stderr.

Samples that never reached the recorder (a publisher's or the recorder's keep-last
history overwritten while it lagged: DDS drops those silently) are counted from the
header stamps of the per-sample topics (``osem``, ``truth``, ``drive``, ``wrench``): a
stamp step above 1.5 times the topic's own smallest step is a gap of
``round(step / smallest) - 1`` samples (``missing <topic>`` on ``/diagnostics``, level
WARN, and a warning in the log).

The class builds no executor: the single-process bring-up adds it to its own; ``main()``
runs it with :func:`quad_msgs_tools.node_runtime.run_nodes_main` (EventsExecutor in a
``spin_once`` loop, SIGINT/SIGTERM -> clean stop and a closed bag, a second signal ->
immediate stop, the bag still closed by :meth:`RecorderNode.on_shutdown`).

Parameters (read-only after start unless noted):

- ``bag_path`` (str): bag directory to create; default ``quad_<UTC time>`` in the cwd.
- ``namespace`` (str, default ``/quad``): suspension namespace of the relative topics.
- ``topics`` (str[]): topics to record: suite topic keys (``osem``, ``drive``, ``wrench``,
  ``truth``, ``supervisor_state``, ``metrics``, ``events``, ``diagnostics``, ``clock``,
  ``parameter_events``) or ``name:pkg/msg/Type``; default all suite topics except
  ``/clock``.
- ``storage`` (str, ``mcap`` | ``sqlite3``).
- ``compression`` (str, ``zstd`` | ``lz4`` | ``none``, default ``zstd``): MCAP chunk
  compression; with ``sqlite3``, ``zstd`` is rosbag2's per-file compression at close and
  ``lz4`` is refused.
- ``queue_size`` (int > 0): bound of the writer queue [messages].
- ``flush_period_s`` (float > 0, changeable): how often the bag is flushed [s].
- ``qos_depth`` (int > 0): reader history of the per-sample topics [messages].
- ``intake_period_s`` (float in [0, 1], default 0.02): in realtime the per-sample topics
  are taken in blocks this often (``node_runtime.SampleIntake``: no executor wake-up per
  message) and logged at the middleware's receive time; 0, and always under
  ``use_sim_time``, one callback per message logged on the node clock [s].
"""

import argparse
import json
import queue
import signal
import struct
import sys
import threading
import time

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .bag import BagError, BagWriter, COMPRESSIONS, bag_qos, check_compression, normalize_msgtype
from .conventions import DEFAULT_NAMESPACE, TOPICS
from .messages import diagnostic_status
from .node_runtime import SampleIntake, publish_status, steady_clock

__all__ = ["RecorderNode", "SUITE_TYPES", "StampGapCounter", "header_stamp_ns",
           "resolve_topics", "main", "EXIT_WRITE_ERROR"]

#: Exit code of ``quad-record`` when writing the bag failed (1: could not start).
EXIT_WRITE_ERROR = 3

#: Message type of every suite topic key (docs/architecture.md topic table).
SUITE_TYPES = {
    "osem": "sensor_msgs/msg/JointState",
    "drive": "sensor_msgs/msg/JointState",
    "wrench": "geometry_msgs/msg/WrenchStamped",
    "truth": "sensor_msgs/msg/JointState",
    "supervisor_state": "std_msgs/msg/String",
    "metrics": "std_msgs/msg/String",
    "events": "std_msgs/msg/String",
    "diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "clock": "rosgraph_msgs/msg/Clock",
    "parameter_events": "rcl_interfaces/msg/ParameterEvent",
}
_ALL_TOPICS = ("osem", "drive", "wrench", "truth", "supervisor_state", "metrics", "events",
               "diagnostics", "parameter_events")
_SPARSE = ("supervisor_state", "metrics", "events")
# The per-sample topics the damping node answers with, and the ones that pace a run
# (the simulator or a bridge publishes osem only once its osem readers are matched).
# The recorder subscribes the pacing topics only after the answering topics are
# matched to a publisher (or MATCH_WAIT_S has passed): otherwise the first drives of a
# run could go out before the recorder's drive subscription was matched, and be lost.
_ANSWERS = ("drive", "wrench")
_PACING = ("osem", "truth")
#: Longest wall time to wait for the answering topics' publishers before recording
#: the pacing topics anyway [s].
MATCH_WAIT_S = 10.0
# Per-sample topics: their first field is a std_msgs/Header whose stamp is the sample time
_STAMPED = _PACING + _ANSWERS
_READ_ONLY = ("bag_path", "namespace", "topics", "storage", "compression", "queue_size",
              "qos_depth", "intake_period_s")
#: Period of the block-wise intake of the per-sample topics in realtime [s] (0: one
#: callback per message, as in lockstep).
INTAKE_PERIOD_S = 0.02
#: custom_data key of the bag: where each topic's offered_qos_profiles came from
QOS_SOURCE_KEY = "quad_record.offered_qos_source"
_STAMP_LE = struct.Struct("<iI")
_STAMP_BE = struct.Struct(">iI")


def header_stamp_ns(cdr):
    """The header stamp [ns] of a CDR message whose first field is a std_msgs/Header.

    Parameters
    ----------
    cdr : bytes-like
        Serialized message (4-byte encapsulation header, then ``stamp.sec`` (int32) and
        ``stamp.nanosec`` (uint32)).

    Returns
    -------
    int or None
        None when the buffer is too short to hold a stamp.
    """
    if len(cdr) < 12:
        return None
    sec, nsec = (_STAMP_LE if cdr[1] & 1 else _STAMP_BE).unpack_from(cdr, 4)
    return sec * 1_000_000_000 + nsec


class StampGapCounter:
    """Samples missing from one per-sample topic, counted from consecutive stamps.

    The topic's sample step is its smallest positive stamp step seen so far (so a
    decimated stream, e.g. ``truth`` or ``wrench`` every N-th sample, has its own); a
    step above 1.5 times it is a gap of ``round(step / smallest) - 1`` samples. A
    repeated stamp (a second answer to one sample) or a stamp going back (a replay that
    loops, a restarted source) is no gap and restarts the comparison. Gaps before the
    first two samples or in the first step are not seen.

    Attributes
    ----------
    missing : int
        Samples missing in all.
    gaps : int
        Number of gaps.
    last_gap : tuple of int or None
        ``(stamp before, stamp after)`` [ns] of the latest gap.
    """

    __slots__ = ("last", "step", "missing", "gaps", "last_gap")

    def __init__(self):
        self.last = None
        self.step = None
        self.missing = 0
        self.gaps = 0
        self.last_gap = None

    def add(self, stamp_ns):
        """Account for the next sample's stamp [ns]; returns the samples missing before it."""
        last, self.last = self.last, stamp_ns
        if last is None or stamp_ns is None:
            return 0
        d = stamp_ns - last
        if d <= 0:
            return 0
        step = self.step
        if step is None or d < step:
            self.step = d
            return 0
        if 2 * d <= 3 * step:
            return 0
        n = int(round(d / step)) - 1
        self.missing += n
        self.gaps += 1
        self.last_gap = (last, stamp_ns)
        return n


def resolve_topics(entries, namespace):
    """Turn the ``topics`` parameter into ``[(absolute name, msgtype, key or None)]``.

    Parameters
    ----------
    entries : sequence of str
        Suite topic keys or ``name:pkg/msg/Type``.
    namespace : str

    Raises
    ------
    ValueError
        Unknown key, malformed entry, unknown type or a duplicate topic.
    """
    if not namespace.startswith("/"):
        raise ValueError(f"namespace must start with '/', got {namespace!r}")
    out, seen = [], set()
    for e in entries:
        e = str(e).strip()
        if ":" in e:
            name, mt = e.split(":", 1)
            try:
                mt = normalize_msgtype(mt)
            except BagError as exc:
                raise ValueError(str(exc)) from None
            key = None
        elif e == "parameter_events":
            name, mt, key = "/parameter_events", SUITE_TYPES[e], e
        elif e in TOPICS:
            name, mt, key = TOPICS[e], SUITE_TYPES[e], e
        else:
            raise ValueError(f"unknown topic {e!r}: use a suite key "
                             f"({', '.join(SUITE_TYPES)}) or 'name:pkg/msg/Type'")
        if not name:
            raise ValueError(f"empty topic name in {e!r}")
        if not name.startswith("/"):
            name = namespace.rstrip("/") + "/" + name
        if name in seen:
            raise ValueError(f"topic {name} listed twice")
        seen.add(name)
        out.append((name, mt, key))
    if not out:
        raise ValueError("no topics to record")
    return out


def _msg_class(msgtype):
    import importlib
    pkg, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def _qos_for(key, depth=2000):
    if key in _SPARSE:
        # the suite publishes these transient-local: a late recorder still gets the last ones
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    if key == "parameter_events":
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    # a deep reader history absorbs the bursts of a recorder briefly starved of CPU
    # (measured: depth 200 lost ~3 % of osem with 4 suite processes on 2 loaded cores)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


class RecorderNode(Node):
    """Record topics into a bag (see the module docstring for parameters).

    Parameters
    ----------
    node_name : str
    context : rclpy.Context, optional
    parameter_overrides : list of rclpy.parameter.Parameter, optional
    **kwargs
        Passed to ``rclpy.node.Node``.

    Attributes
    ----------
    n_received, n_written, n_dropped : int
    counts : dict
        Messages received per topic.
    gaps : dict
        Topic -> :class:`StampGapCounter` of the per-sample topics.
    qos_source : dict
        Topic -> ``"publishers"`` or ``"subscription"``: where the QoS written to the
        bag for it came from (filled as topics are declared in the bag).
    finished : bool
        True once a write error stopped the recorder (ends ``run_nodes_main``'s loop).
    bag_path : pathlib.Path
    """

    def __init__(self, node_name="recorder", **kwargs):
        super().__init__(node_name, **kwargs)
        stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
        self.declare_parameter("bag_path", f"quad_{stamp}")
        self.declare_parameter("namespace", DEFAULT_NAMESPACE)
        self.declare_parameter("topics", list(_ALL_TOPICS))
        self.declare_parameter("storage", "mcap")
        self.declare_parameter("compression", "zstd")
        self.declare_parameter("queue_size", 100000)
        self.declare_parameter("flush_period_s", 1.0)
        self.declare_parameter("qos_depth", 2000)
        self.declare_parameter("intake_period_s", INTAKE_PERIOD_S)
        p = {n: self.get_parameter(n).value for n in
             ("bag_path", "namespace", "topics", "storage", "compression", "queue_size",
              "flush_period_s", "qos_depth", "intake_period_s")}
        err = self._check(p)
        if err:
            raise ValueError(err)
        self.add_on_set_parameters_callback(self._on_set)
        self.add_post_set_parameters_callback(self._post_set)
        self._flush_period = float(p["flush_period_s"])
        self._topics = resolve_topics(p["topics"], p["namespace"])
        self._types = {name: mt for name, mt, _key in self._topics}
        self._qos_depth = int(p["qos_depth"])
        # Realtime: the per-sample topics are taken in blocks (SampleIntake), logged at
        # the middleware's receive time; lockstep (sim time): one callback per message,
        # logged on the node clock, so the recorder keeps in step with the loop.
        self._sim_time = bool(self.get_parameter("use_sim_time").value)
        period = float(p["intake_period_s"])
        self._intake = SampleIntake(self, period if period > 0 and not self._sim_time else None)
        # What the bag gets for a topic no publisher was known for: the QoS the recorder
        # subscribes with (reliable/transient-local for the sparse topics, as the suite
        # publishes them, so a replay keeps their latching).
        self._fallback_qos = {name: [bag_qos(_qos_for(key, self._qos_depth))]
                              for name, _mt, key in self._topics}
        self._offered = {}                # topic -> ([Qos], source), set at the first message
        self.qos_source = {}
        self._q = queue.Queue(maxsize=int(p["queue_size"]))
        self.n_received = 0
        self.n_written = 0
        self.n_dropped = 0
        self.finished = False
        self._write_error = None
        self._closed = False
        self._stop = threading.Event()
        self._abort = threading.Event()
        self._last_drop_log = 0.0
        self._last_gap_log = 0.0
        # The writer thread owns the bag from open to close: an sqlite3 connection may only
        # be used by the thread that opened it (opened here and written there, the bag got
        # nothing and the error showed only on /diagnostics). The node waits for the open.
        self._writer = None
        self._opened = threading.Event()
        self._open_error = None
        self._thread = threading.Thread(target=self._write_loop, name="bag-writer", daemon=True,
                                        args=(p["bag_path"], p["storage"], p["compression"]))
        self._thread.start()
        self._opened.wait(30.0)
        if self._writer is None:
            self._stop.set()
            raise BagError(self._open_error or f"bag {p['bag_path']}: not opened within 30 s")
        self.bag_path = self._writer.path
        self._subs = []
        self.counts = {}                  # messages received per topic
        self.gaps = {}
        self._answer_subs = []
        for name, mt, key in self._topics:
            if key in _PACING:
                continue
            sub = self._subscribe(name, mt, key)
            if key in _ANSWERS:
                self._answer_subs.append(sub)
        self._t_created = time.monotonic()
        self._paced = False
        self._gate_timer = self.create_timer(0.02, self._open_gate, clock=steady_clock())
        self._diag_pub = self.create_publisher(_msg_class("diagnostic_msgs/msg/DiagnosticArray"),
                                               "/diagnostics", 10)
        self._diag_timer = self.create_timer(1.0, self._publish_diagnostics, clock=steady_clock())
        self.get_logger().info(f"recording {len(self._topics)} topics into {self.bag_path} "
                               f"({p['storage']}, compression {p['compression']})")

    @property
    def write_error(self):
        """Why writing the bag failed (one line), or None."""
        return self._write_error

    @property
    def exit_code(self):
        """The process exit code this recorder's run deserves: 0, or :data:`EXIT_WRITE_ERROR`."""
        return EXIT_WRITE_ERROR if self._write_error else 0

    def _subscribe(self, name, mt, key):
        cb, qos = self._make_cb(name, key), _qos_for(key, self._qos_depth)
        if key in _STAMPED:
            sub = self._intake.subscribe(_msg_class(mt), name, cb, qos)
        else:
            sub = self.create_subscription(_msg_class(mt), name, lambda raw: cb(raw, None),
                                           qos, raw=True)
        self._subs.append(sub)
        return sub

    def _open_gate(self):
        """Subscribe the pacing topics once the answering ones are matched (or waited out)."""
        if self._paced or self._closed:
            return
        matched = all(s.get_publisher_count() > 0 for s in self._answer_subs)
        waited = time.monotonic() - self._t_created >= MATCH_WAIT_S
        if not (matched or waited):
            return
        if not matched:
            missing = [s.topic_name for s in self._answer_subs if not s.get_publisher_count()]
            self.get_logger().warning(f"no publisher of {', '.join(missing)} after "
                                      f"{MATCH_WAIT_S:g} s; recording osem anyway")
        self._paced = True
        self._gate_timer.cancel()
        for name, mt, key in self._topics:
            if key in _PACING:
                self._subscribe(name, mt, key)

    def _publisher_qos(self, topic):
        """``([Qos], source)`` for a topic: its publishers' offered QoS as discovered
        (one profile per publisher, as rosbag2 stores them), else the recorder's own."""
        try:
            infos = self.get_publishers_info_by_topic(topic)
        except Exception:  # noqa: BLE001 -- a graph query failing must not lose the message
            infos = []
        if infos:
            return [bag_qos(i.qos_profile) for i in infos], "publishers"
        return self._fallback_qos[topic], "subscription"

    # parameters ---------------------------------------------------------------
    @staticmethod
    def _check(p):
        if p.get("storage") is not None and p["storage"] not in ("mcap", "sqlite3"):
            return f"storage must be 'mcap' or 'sqlite3', got {p['storage']!r}"
        if p.get("compression") is not None:
            if p["compression"] not in COMPRESSIONS:
                return (f"compression must be one of {', '.join(COMPRESSIONS)}, "
                        f"got {p['compression']!r}")
            try:
                check_compression(p.get("storage") or "mcap", p["compression"])
            except BagError as exc:
                return str(exc)
        if p.get("queue_size") is not None and not int(p["queue_size"]) > 0:
            return f"queue_size must be > 0, got {p['queue_size']}"
        if p.get("qos_depth") is not None and not int(p["qos_depth"]) > 0:
            return f"qos_depth must be > 0, got {p['qos_depth']}"
        if p.get("intake_period_s") is not None and not 0 <= float(p["intake_period_s"]) <= 1.0:
            return f"intake_period_s must be in [0, 1] s, got {p['intake_period_s']}"
        if p.get("flush_period_s") is not None and not float(p["flush_period_s"]) > 0:
            return f"flush_period_s must be > 0, got {p['flush_period_s']}"
        if p.get("topics") is not None and p.get("namespace") is not None:
            try:
                resolve_topics(p["topics"], p["namespace"])
            except ValueError as exc:
                return str(exc)
        return None

    def _on_set(self, params):
        for prm in params:
            if prm.name in _READ_ONLY:
                return SetParametersResult(successful=False,
                                           reason=f"{prm.name} is fixed once recording started")
            if prm.name == "flush_period_s":
                err = self._check({"flush_period_s": prm.value})
                if err:
                    return SetParametersResult(successful=False, reason=err)
        return SetParametersResult(successful=True)

    def _post_set(self, params):
        for prm in params:
            if prm.name == "flush_period_s":
                self._flush_period = float(prm.value)

    # receiving ----------------------------------------------------------------
    def _make_cb(self, topic, key):
        clock = self.get_clock()
        q = self._q
        counts = self.counts
        counts[topic] = 0
        offered = self._offered
        gaps = None
        if key in _STAMPED:
            gaps = self.gaps[topic] = StampGapCounter()

        def cb(raw, received_ns):
            self.n_received += 1
            counts[topic] += 1
            if topic not in offered:
                # before the message is queued: the writer declares the topic with it
                offered[topic] = self._publisher_qos(topic)
            if gaps is not None:
                n = gaps.add(header_stamp_ns(raw))
                if n:
                    self._log_gap(topic, gaps, n)
            try:
                # received_ns only comes from the drained (realtime) intake
                log_ns = received_ns or clock.now().nanoseconds
                q.put_nowait((topic, log_ns, raw))
            except queue.Full:
                self.n_dropped += 1
                now = time.monotonic()
                if now - self._last_drop_log > 5.0:
                    self._last_drop_log = now
                    self.get_logger().warning(
                        f"writer queue full: {self.n_dropped} messages dropped so far")
        return cb

    def _log_gap(self, topic, gaps, n):
        now = time.monotonic()
        if now - self._last_gap_log > 5.0:
            self._last_gap_log = now
            a, b = gaps.last_gap
            self.get_logger().warning(
                f"{topic}: {n} samples missing by stamp between {a * 1e-9:.6f} s and "
                f"{b * 1e-9:.6f} s ({gaps.missing} in {gaps.gaps} gaps so far; never "
                "received: lost in a keep-last history while the recorder lagged?)")

    # writing (the writer thread) -------------------------------------------------
    def _fail(self, reason):
        """Stop recording after a write error: keep the first reason, log it, finish."""
        if self._write_error is not None:
            return
        self._write_error = " ".join(str(reason).split())     # one line
        self.finished = True
        try:
            self.get_logger().error(f"recording failed, stopping: {self._write_error}")
        except Exception:  # noqa: BLE001 -- the logger of a node being destroyed
            pass

    def _write_loop(self, bag_path, storage, compression):
        try:
            w = BagWriter(bag_path, storage=storage, flush_period_s=None,
                          compression=compression)
        except (BagError, OSError) as exc:
            self._open_error = str(exc)
            self._opened.set()
            return
        self._writer = w
        self._opened.set()
        try:
            if self._drain(w):
                self._declare_rest(w)
        except Exception as exc:  # noqa: BLE001 -- any storage error ends the recording
            self._fail(f"{type(exc).__name__}: {exc}")
        finally:
            try:
                w.close()
            except Exception as exc:  # noqa: BLE001 -- reported; the thread ends anyway
                self._fail(f"closing the bag failed: {type(exc).__name__}: {exc}")

    def _declare(self, w, topic):
        qos, source = self._offered.get(topic) or (self._fallback_qos[topic], "subscription")
        w.add_topic(topic, self._types[topic], qos)
        self.qos_source[topic] = source     # also the writer thread's "declared" set

    def _declare_rest(self, w):
        """At close: declare the topics that got no message, and say where QoS came from."""
        for name, _mt, _key in self._topics:
            if name not in self.qos_source:
                self._declare(w, name)
        w.set_custom_data(QOS_SOURCE_KEY, json.dumps(self.qos_source, sort_keys=True))
        own = sorted(t for t, src in self.qos_source.items() if src == "subscription")
        try:
            self.get_logger().info(
                "offered QoS in the bag: the publishers' for "
                f"{len(self.qos_source) - len(own)} topics"
                + (f"; the recorder's own subscription QoS (no publisher known) for "
                   f"{', '.join(own)}" if own else ""))
        except Exception:  # noqa: BLE001 -- the logger of a node being destroyed
            pass

    def _drain(self, w):
        """Write queued messages until stopped; False when a write error ended it."""
        last_flush = time.monotonic()
        while True:
            try:
                item = self._q.get(timeout=0.05)
            except queue.Empty:
                item = None
            if item is not None:
                topic = item[0]
                try:
                    if topic not in self.qos_source:
                        self._declare(w, topic)
                    w.write(topic, item[1], item[2])
                except Exception as exc:  # noqa: BLE001 -- disk full, closed storage, ...
                    self.n_dropped += 1
                    self._fail(f"writing {topic} failed: {type(exc).__name__}: {exc}")
                    return False
                self.n_written += 1
            now = time.monotonic()
            if now - last_flush >= self._flush_period:
                try:
                    w.flush()
                except Exception as exc:  # noqa: BLE001
                    self._fail(f"flushing the bag failed: {type(exc).__name__}: {exc}")
                    return False
                last_flush = now
            if (item is None and self._stop.is_set()) or self._abort.is_set():
                return True

    def _publish_diagnostics(self):
        missing = {t: g.missing for t, g in self.gaps.items()}
        n_missing = sum(missing.values())
        if self._write_error:
            level, message = "ERROR", self._write_error
        elif self.n_dropped:
            level, message = "WARN", "dropping messages"
        elif n_missing:
            level = "WARN"
            message = (f"{n_missing} samples missing by stamp ("
                       + ", ".join(f"{t} {n}" for t, n in missing.items() if n) + ")")
        else:
            level, message = "OK", "recording"
        st = diagnostic_status(self.get_fully_qualified_name(), {
            "received": self.n_received, "written": self.n_written, "dropped": self.n_dropped,
            "missing by stamp": n_missing, "queue": self._q.qsize(), "bag": str(self.bag_path),
            **{f"count {t}": n for t, n in self.counts.items()},
            **{f"missing {t}": n for t, n in missing.items()}}, level=level,
            message=message, hardware_id=self.get_parameter("namespace").value)
        publish_status(self, self._diag_pub, st)

    # stopping -----------------------------------------------------------------
    def on_shutdown(self):
        """Stop receiving, drain the queue into the bag and close it (idempotent).

        A SIGINT/SIGTERM arriving meanwhile (an impatient second Ctrl-C) does not
        interrupt the close: the rest of the queue is dropped (counted) and the bag is
        still finished, so it never needs a repair.
        """
        if self._closed:
            return
        try:
            self._intake.drain()          # what DDS holds for the recorder goes in too
        except Exception as exc:  # noqa: BLE001 -- a context going down: nothing more to take
            self.get_logger().warning(f"last intake drain failed: {exc}")
        self._closed = True
        # topics without a message yet: their publishers' QoS, if any is known by now
        for name, _mt, _key in self._topics:
            if name not in self._offered:
                qos = self._publisher_qos(name)
                if qos[1] == "publishers":
                    self._offered[name] = qos
        for s in self._subs:
            if s in self.subscriptions:
                try:
                    self.destroy_subscription(s)
                except Exception:
                    pass
        self._subs = []
        self._intake.destroy()
        old = {}
        if threading.current_thread() is threading.main_thread():
            def _hurry(_signum, _frame):
                self._abort.set()
            for sig in (signal.SIGINT, signal.SIGTERM):
                try:
                    old[sig] = signal.signal(sig, _hurry)
                except (ValueError, OSError):
                    pass
        try:
            self._stop.set()
            self._thread.join(timeout=30.0)      # the thread closes the bag
        finally:
            for sig, h in old.items():
                signal.signal(sig, h)
        left = self._q.qsize()
        self.n_dropped += left
        n_missing = sum(g.missing for g in self.gaps.values())
        text = (f"closed {self.bag_path}: {self.n_written} messages written, {self.n_dropped} "
                f"dropped" + (f" ({left} queued ones left behind)" if left else "")
                + (f", {n_missing} samples missing by stamp" if n_missing else ""))
        if self._write_error:
            self.get_logger().error(f"{text}; recording FAILED: {self._write_error}")
        else:
            self.get_logger().info(text)

    def destroy_node(self):
        self.on_shutdown()
        return super().destroy_node()


def _parse(argv):
    from rclpy.utilities import remove_ros_args
    ap = argparse.ArgumentParser(prog="quad-record", description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", help="bag directory to create (parameter bag_path)")
    ap.add_argument("--namespace", help=f"suspension namespace (default {DEFAULT_NAMESPACE})")
    ap.add_argument("--topics", nargs="+", help="suite topic keys or name:pkg/msg/Type")
    ap.add_argument("--storage", choices=("mcap", "sqlite3"))
    ap.add_argument("--compression", choices=COMPRESSIONS,
                    help="MCAP chunk compression (sqlite3: zstd per file); default zstd")
    ap.add_argument("--executor", choices=("events", "single"), default="events")
    return ap.parse_args(remove_ros_args(argv)[1:])


def main(args=None):
    """Console script ``quad-record``. Returns the process exit code.

    0 after a requested stop, 1 when the recorder could not start, and
    :data:`EXIT_WRITE_ERROR` when writing the bag failed (the reason on stderr).
    """
    from rclpy.parameter import Parameter
    from .node_runtime import run_nodes_main
    argv = list(sys.argv if args is None else args)
    if args is not None and (not argv or argv[0].startswith("-")):
        argv = ["quad-record"] + argv
    ns = _parse(argv)
    overrides = []
    if ns.output:
        overrides.append(Parameter("bag_path", value=ns.output))
    if ns.namespace:
        overrides.append(Parameter("namespace", value=ns.namespace))
    if ns.topics:
        overrides.append(Parameter("topics", value=list(ns.topics)))
    if ns.storage:
        overrides.append(Parameter("storage", value=ns.storage))
    if ns.compression:
        overrides.append(Parameter("compression", value=ns.compression))
    built = []

    def factory(context):
        built.append(RecorderNode(context=context, parameter_overrides=overrides))
        return built[-1]

    code = run_nodes_main(factory, args=argv, executor_kind=ns.executor)
    if code == 0 and built and built[0].write_error:
        print(f"[quad-record] recording failed: {built[0].write_error}", file=sys.stderr,
              flush=True)
        return built[0].exit_code
    return code


if __name__ == "__main__":
    sys.exit(main())
