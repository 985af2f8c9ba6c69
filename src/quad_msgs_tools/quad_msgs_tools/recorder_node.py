"""``quad-record``: record the suite's topics into a rosbag2 (MCAP by default).

The node subscribes with ``raw=True`` (the CDR bytes are written as received, nothing is
decoded), stamps each message with its receive time on the node clock (sim time when
``use_sim_time`` is set) and hands it to a writer thread through a bounded queue, so a
slow disk never blocks the executor; when the queue is full the newest messages are
dropped and counted (reported in the log and on ``/diagnostics``). The writer flushes
every ``flush_period_s``, so a killed recorder loses at most that much
(docs/review.md, "Bags that are not as they should be").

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
- ``queue_size`` (int > 0): bound of the writer queue [messages].
- ``flush_period_s`` (float > 0, changeable): how often the bag is flushed [s].
- ``qos_depth`` (int > 0): reader history of the per-sample topics [messages].
"""

import argparse
import queue
import signal
import sys
import threading
import time

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .bag import BagError, BagWriter, normalize_msgtype
from .conventions import DEFAULT_NAMESPACE, TOPICS
from .messages import diagnostic_status
from .node_runtime import publish_status, steady_clock

__all__ = ["RecorderNode", "SUITE_TYPES", "resolve_topics", "main"]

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
_READ_ONLY = ("bag_path", "namespace", "topics", "storage", "queue_size", "qos_depth")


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
    bag_path : pathlib.Path
    """

    def __init__(self, node_name="recorder", **kwargs):
        super().__init__(node_name, **kwargs)
        stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
        self.declare_parameter("bag_path", f"quad_{stamp}")
        self.declare_parameter("namespace", DEFAULT_NAMESPACE)
        self.declare_parameter("topics", list(_ALL_TOPICS))
        self.declare_parameter("storage", "mcap")
        self.declare_parameter("queue_size", 100000)
        self.declare_parameter("flush_period_s", 1.0)
        self.declare_parameter("qos_depth", 2000)
        p = {n: self.get_parameter(n).value for n in
             ("bag_path", "namespace", "topics", "storage", "queue_size", "flush_period_s",
              "qos_depth")}
        err = self._check(p)
        if err:
            raise ValueError(err)
        self.add_on_set_parameters_callback(self._on_set)
        self.add_post_set_parameters_callback(self._post_set)
        self._flush_period = float(p["flush_period_s"])
        self._topics = resolve_topics(p["topics"], p["namespace"])
        self._q = queue.Queue(maxsize=int(p["queue_size"]))
        self.n_received = 0
        self.n_written = 0
        self.n_dropped = 0
        self._write_error = None
        self._closed = False
        self._stop = threading.Event()
        self._abort = threading.Event()
        # The writer thread owns the bag from open to close: an sqlite3 connection may only
        # be used by the thread that opened it (opened here and written there, the bag got
        # nothing and the error showed only on /diagnostics). The node waits for the open.
        self._writer = None
        self._opened = threading.Event()
        self._open_error = None
        self._thread = threading.Thread(target=self._write_loop, name="bag-writer", daemon=True,
                                        args=(p["bag_path"], p["storage"]))
        self._thread.start()
        self._opened.wait(30.0)
        if self._writer is None:
            self._stop.set()
            raise BagError(self._open_error or f"bag {p['bag_path']}: not opened within 30 s")
        self.bag_path = self._writer.path
        self._subs = []
        self.counts = {}                  # messages received per topic
        self._qos_depth = int(p["qos_depth"])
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
        self._last_drop_log = 0.0
        self.get_logger().info(f"recording {len(self._topics)} topics into {self.bag_path} "
                               f"({p['storage']})")

    def _subscribe(self, name, mt, key):
        sub = self.create_subscription(_msg_class(mt), name, self._make_cb(name),
                                       _qos_for(key, self._qos_depth), raw=True)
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

    # parameters ---------------------------------------------------------------
    @staticmethod
    def _check(p):
        if p.get("storage") is not None and p["storage"] not in ("mcap", "sqlite3"):
            return f"storage must be 'mcap' or 'sqlite3', got {p['storage']!r}"
        if p.get("queue_size") is not None and not int(p["queue_size"]) > 0:
            return f"queue_size must be > 0, got {p['queue_size']}"
        if p.get("qos_depth") is not None and not int(p["qos_depth"]) > 0:
            return f"qos_depth must be > 0, got {p['qos_depth']}"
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
    def _make_cb(self, topic):
        clock = self.get_clock()
        q = self._q
        counts = self.counts
        counts[topic] = 0

        def cb(raw):
            self.n_received += 1
            counts[topic] += 1
            try:
                q.put_nowait((topic, clock.now().nanoseconds, raw))
            except queue.Full:
                self.n_dropped += 1
                now = time.monotonic()
                if now - self._last_drop_log > 5.0:
                    self._last_drop_log = now
                    self.get_logger().warning(
                        f"writer queue full: {self.n_dropped} messages dropped so far")
        return cb

    def _write_loop(self, bag_path, storage):
        try:
            w = BagWriter(bag_path, storage=storage, flush_period_s=None)
            for name, mt, _key in self._topics:
                w.add_topic(name, mt)
        except (BagError, OSError) as exc:
            self._open_error = str(exc)
            self._opened.set()
            return
        self._writer = w
        self._opened.set()
        try:
            self._drain(w)
        finally:
            try:
                w.close()
            except Exception as exc:  # noqa: BLE001 -- reported, the thread ends anyway
                if self._write_error is None:
                    self._write_error = f"close failed: {exc}"

    def _drain(self, w):
        last_flush = time.monotonic()
        while True:
            try:
                item = self._q.get(timeout=0.05)
            except queue.Empty:
                item = None
            if item is not None:
                try:
                    w.write(item[0], item[1], item[2])
                    self.n_written += 1
                except Exception as exc:  # disk full, ...: report once, keep draining
                    if self._write_error is None:
                        self._write_error = f"{type(exc).__name__}: {exc}"
            now = time.monotonic()
            if now - last_flush >= self._flush_period:
                try:
                    w.flush()
                except Exception as exc:
                    if self._write_error is None:
                        self._write_error = f"flush failed: {exc}"
                last_flush = now
            if (item is None and self._stop.is_set()) or self._abort.is_set():
                return

    def _publish_diagnostics(self):
        level = "ERROR" if self._write_error else ("WARN" if self.n_dropped else "OK")
        st = diagnostic_status(self.get_fully_qualified_name(), {
            "received": self.n_received, "written": self.n_written, "dropped": self.n_dropped,
            "queue": self._q.qsize(), "bag": str(self.bag_path),
            **{f"count {t}": n for t, n in self.counts.items()}}, level=level,
            message=self._write_error or ("dropping messages" if self.n_dropped else "recording"),
            hardware_id=self.get_parameter("namespace").value)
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
        self._closed = True
        for s in self._subs:
            try:
                self.destroy_subscription(s)
            except Exception:
                pass
        self._subs = []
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
        self.get_logger().info(
            f"closed {self.bag_path}: {self.n_written} messages written, {self.n_dropped} "
            f"dropped" + (f" ({left} queued ones left behind on a second signal)" if left else ""))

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
    ap.add_argument("--executor", choices=("events", "single"), default="events")
    return ap.parse_args(remove_ros_args(argv)[1:])


def main(args=None):
    """Console script ``quad-record``. Returns the process exit code."""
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

    def factory(context):
        return RecorderNode(context=context, parameter_overrides=overrides)

    code = run_nodes_main(factory, args=argv, executor_kind=ns.executor)
    return code


if __name__ == "__main__":
    sys.exit(main())
