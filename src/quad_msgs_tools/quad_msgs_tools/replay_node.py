"""``quad-replay``: a hardware bridge that plays recorded OSEM readings back.

The bridge contract of the suite is "publish ``osem``, apply ``drive``"; this node
publishes the ``osem`` messages of a bag (and ignores what the controller drives), so a
damping controller can be run open-loop on recorded data. Two pacings:

- ``timed``: at the recorded timing (log-time differences of the bag), sped up by
  ``rate``; a 1 ms timer publishes every sample that is due, so a late tick catches up.
- ``lockstep``: the next sample goes out as soon as a ``drive`` stamped with the last
  published sample's stamp comes back (docs/architecture.md), or after
  ``lockstep_timeout_s`` (counted as a timeout): as fast as the controller keeps up.

``loop`` starts again at the end, shifting the stamps by the bag's span plus one sample
so that time keeps increasing. Messages are published as the recorded CDR bytes; only
the stamp bytes are rewritten when looping (so the channel names are the recorded
suspension's own; a lockstep drive is matched by its stamp alone, whatever its names).
With ``publish_clock`` each sample's stamp is also published on ``/clock`` before it
(for controllers running on sim time).

The bag is streamed (one message ahead), never loaded whole. The class creates no
executor; ``main()`` runs it with :func:`quad_msgs_tools.node_runtime.run_nodes_main`
and ends when the bag is played out (``finished``).

Parameters (read-only after start): ``bag_path`` (str, required), ``namespace``
(target, default ``/quad``), ``source_topic`` (default: the bag's ``*/osem``), ``mode``
(``timed`` | ``lockstep``), ``rate`` (> 0), ``loop`` (bool), ``lockstep_timeout_s``
(> 0, s), ``publish_clock`` (bool), ``wait_for_subscriber`` (bool: start once ``osem``
has ``min_subscribers`` subscribers and, in lockstep, ``drive`` a publisher),
``min_subscribers`` (int >= 1).
"""

import argparse
import struct
import sys
import time

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .bag import BagError, BagReader
from .conventions import DEFAULT_NAMESPACE

__all__ = ["ReplayNode", "main"]

_JS = "sensor_msgs/msg/JointState"
_STAMP = struct.Struct("<iI")


def _qos():
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def _stamp_ns(raw):
    sec, nsec = _STAMP.unpack_from(raw, 4)
    return sec * 1_000_000_000 + nsec


def _restamp(raw, ns):
    sec, nsec = divmod(ns, 1_000_000_000)
    return raw[:4] + _STAMP.pack(sec, nsec) + raw[12:]


class ReplayNode(Node):
    """Publish ``osem`` from a bag (see the module docstring for parameters).

    Attributes
    ----------
    n_published, n_timeouts, n_loops : int
    finished : bool
        True once the bag is played out (never with ``loop``).
    """

    def __init__(self, node_name="replay", **kwargs):
        super().__init__(node_name, **kwargs)
        self.declare_parameter("bag_path", "")
        self.declare_parameter("namespace", DEFAULT_NAMESPACE)
        self.declare_parameter("source_topic", "")
        self.declare_parameter("mode", "timed")
        self.declare_parameter("rate", 1.0)
        self.declare_parameter("loop", False)
        self.declare_parameter("lockstep_timeout_s", 1.0)
        self.declare_parameter("publish_clock", False)
        self.declare_parameter("wait_for_subscriber", True)
        self.declare_parameter("min_subscribers", 1)
        p = {n: self.get_parameter(n).value for n in (
            "bag_path", "namespace", "source_topic", "mode", "rate", "loop",
            "lockstep_timeout_s", "publish_clock", "wait_for_subscriber", "min_subscribers")}
        err = self._check(p)
        if err:
            raise ValueError(err)
        self.add_on_set_parameters_callback(
            lambda params: SetParametersResult(
                successful=False, reason="replay parameters are fixed once the node started"))
        try:
            self._reader = BagReader(p["bag_path"])
        except BagError as exc:
            raise ValueError(f"cannot replay: {exc}") from None
        topics = self._reader.topics
        src = p["source_topic"]
        if not src:
            cands = sorted(t for t, i in topics.items() if t.endswith("/osem") and i.msgtype == _JS)
            if not cands:
                self._reader.close()
                raise ValueError(f"bag {p['bag_path']} has no */osem JointState topic; "
                                 f"topics: {sorted(topics)}")
            src = cands[0]
        elif src not in topics or topics[src].msgtype != _JS:
            self._reader.close()
            raise ValueError(f"source_topic {src!r} is not a JointState topic of the bag")
        self.source_topic = src
        self.mode = p["mode"]
        self.rate = float(p["rate"])
        self.loop = bool(p["loop"])
        self.timeout_s = float(p["lockstep_timeout_s"])
        self.wait_for_subscriber = bool(p["wait_for_subscriber"])
        self.min_subscribers = int(p["min_subscribers"])
        from sensor_msgs.msg import JointState
        ns = p["namespace"].rstrip("/")
        self._pub = self.create_publisher(JointState, f"{ns}/osem", _qos())
        self._clock_pub = None
        if p["publish_clock"]:
            from rosgraph_msgs.msg import Clock
            self._clock_pub = self.create_publisher(Clock, "/clock", 10)
        self._drive_topic = f"{ns}/drive"
        if self.mode == "lockstep":
            self._drive_sub = self.create_subscription(JointState, self._drive_topic,
                                                       self._on_drive, _qos(), raw=True)
        self.n_published = 0
        self.n_timeouts = 0
        self.n_loops = 0
        self.finished = False
        self._started = False
        self._it = None
        self._next = None
        self._first = None          # (log, stamp) of the bag's first sample
        self._last_stamp_in_bag = None
        self._dt = 0
        self._shift = 0             # stamp/log shift of the current loop pass [ns]
        self._t0_wall = None
        self._awaiting = None       # stamp of the sample whose drive we wait for
        self._sent_at = 0.0
        self._open()
        self._timer = self.create_timer(0.001, self._tick)
        self.get_logger().info(f"replaying {src} of {p['bag_path']} as {ns}/osem ({self.mode}"
                               + (f", x{self.rate:g}" if self.mode == "timed" else "")
                               + (", loop" if self.loop else "") + ")")

    @staticmethod
    def _check(p):
        if not p["bag_path"]:
            return "bag_path is required"
        if p["mode"] not in ("timed", "lockstep"):
            return f"mode must be 'timed' or 'lockstep', got {p['mode']!r}"
        if not float(p["rate"]) > 0:
            return f"rate must be > 0, got {p['rate']}"
        if not float(p["lockstep_timeout_s"]) > 0:
            return f"lockstep_timeout_s must be > 0, got {p['lockstep_timeout_s']}"
        if int(p["min_subscribers"]) < 1:
            return f"min_subscribers must be >= 1, got {p['min_subscribers']}"
        if not str(p["namespace"]).startswith("/"):
            return f"namespace must start with '/', got {p['namespace']!r}"
        return None

    # bag stream -----------------------------------------------------------
    def _open(self):
        self._it = self._reader.messages(topics=[self.source_topic], raw=True)
        self._advance()
        if self._next is None and self._first is None:
            raise ValueError(f"{self.source_topic} holds no messages")

    def _advance(self):
        """Load the next (log, stamp, raw) into self._next (None at the end)."""
        for _topic, log_ns, raw in self._it:
            raw = bytes(raw)
            try:
                stamp = _stamp_ns(raw)
            except struct.error:
                continue                 # a torn message: skip it
            if self._first is None:
                self._first = (log_ns, stamp)
            elif self._dt == 0 and stamp > self._first[1]:
                self._dt = stamp - self._first[1]
            self._last_stamp_in_bag = stamp
            self._next = (log_ns, stamp, raw)
            return
        self._next = None

    def _end_of_bag(self):
        if not self.loop:
            self.finished = True
            return False
        self.n_loops += 1
        self._shift += (self._last_stamp_in_bag - self._first[1]) + max(self._dt, 1)
        self._it = self._reader.messages(topics=[self.source_topic], raw=True)
        self._advance()
        return self._next is not None

    def _publish_next(self):
        log_ns, stamp, raw = self._next
        stamp += self._shift
        if self._shift:
            raw = _restamp(raw, stamp)
        if self._clock_pub is not None:
            from rosgraph_msgs.msg import Clock
            c = Clock()
            c.clock.sec, c.clock.nanosec = divmod(stamp, 1_000_000_000)
            self._clock_pub.publish(c)
        self._pub.publish(raw)
        self.n_published += 1
        self._awaiting = stamp
        self._sent_at = time.monotonic()
        self._advance()
        if self._next is None:
            self._end_of_bag()

    # pacing -------------------------------------------------------------------
    def _tick(self):
        if self.finished or self._next is None:
            return
        if not self._started:
            if self.wait_for_subscriber:
                if self._pub.get_subscription_count() < self.min_subscribers:
                    return
                # lockstep needs someone to answer: wait for a drive publisher too
                if self.mode == "lockstep" and self.count_publishers(self._drive_topic) < 1:
                    return
            self._started = True
            self._t0_wall = time.monotonic()
            if self.mode == "lockstep":
                self._publish_next()
                return
        if self.mode == "timed":
            elapsed_ns = (time.monotonic() - self._t0_wall) * self.rate * 1e9
            while self._next is not None and not self.finished:
                due = (self._next[0] + self._shift) - self._first[0]
                if due > elapsed_ns:
                    break
                self._publish_next()
        elif time.monotonic() - self._sent_at > self.timeout_s:
            self.n_timeouts += 1
            self._publish_next()

    def _on_drive(self, raw):
        if self.finished or self._awaiting is None or self._next is None:
            return
        try:
            stamp = _stamp_ns(raw)
        except struct.error:
            return
        if stamp == self._awaiting:
            self._publish_next()

    def on_shutdown(self):
        """Close the bag (idempotent)."""
        if self._reader is not None:
            self._reader.close()
            self._reader = None
            self.get_logger().info(f"replay stopped: {self.n_published} samples published, "
                                   f"{self.n_loops} loops, {self.n_timeouts} lockstep timeouts")


def main(args=None):
    """Console script ``quad-replay BAG [--namespace NS] [--mode timed|lockstep] [--rate R]
    [--loop] [--publish-clock]``. Returns the exit code."""
    from rclpy.parameter import Parameter
    from rclpy.utilities import remove_ros_args
    from .node_runtime import run_nodes_main
    argv = list(sys.argv if args is None else args)
    if args is not None and (not argv or not argv[0].endswith("quad-replay")):
        argv = ["quad-replay"] + argv
    ap = argparse.ArgumentParser(prog="quad-replay", description=__doc__.splitlines()[0])
    ap.add_argument("bag")
    ap.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    ap.add_argument("--topic", default="", help="source topic in the bag (default */osem)")
    ap.add_argument("--mode", choices=("timed", "lockstep"), default="timed")
    ap.add_argument("--rate", type=float, default=1.0, help="speed factor of timed mode")
    ap.add_argument("--loop", action="store_true")
    ap.add_argument("--lockstep-timeout", type=float, default=1.0, metavar="S")
    ap.add_argument("--publish-clock", action="store_true")
    ap.add_argument("--no-wait", action="store_true", help="start without waiting for a subscriber")
    ap.add_argument("--subscribers", type=int, default=1,
                    help="osem subscribers to wait for before starting (default 1)")
    ap.add_argument("--executor", choices=("events", "single"), default="events")
    ns = ap.parse_args(remove_ros_args(argv)[1:])
    overrides = [Parameter("bag_path", value=ns.bag), Parameter("namespace", value=ns.namespace),
                 Parameter("source_topic", value=ns.topic), Parameter("mode", value=ns.mode),
                 Parameter("rate", value=float(ns.rate)), Parameter("loop", value=bool(ns.loop)),
                 Parameter("lockstep_timeout_s", value=float(ns.lockstep_timeout)),
                 Parameter("publish_clock", value=bool(ns.publish_clock)),
                 Parameter("wait_for_subscriber", value=not ns.no_wait),
                 Parameter("min_subscribers", value=int(ns.subscribers))]

    def factory(context):
        return ReplayNode(context=context, parameter_overrides=overrides)

    return run_nodes_main(factory, args=argv, executor_kind=ns.executor, spin_timeout_s=0.01)


if __name__ == "__main__":
    sys.exit(main())
