"""Generic plumbing every node of the suite shares: executor choice, spin loop, signals, shutdown.

Measured facts behind the choices (``shared/reference/ros2-on-this-machine.md``):

* ``rclpy.experimental.EventsExecutor`` is several times faster than the default
  executor here, but its ``spin()`` runs no callbacks and ignores signals, so the suite
  always drives executors with a ``spin_once(timeout_sec=...)`` loop.
* rclpy's own signal handler can leave ``SingleThreadedExecutor.spin()`` stuck in the
  DDS wait set; the suite installs its own SIGINT/SIGTERM handlers that only set a flag,
  which the spin loop checks between short ``spin_once`` calls. A second signal raises
  ``KeyboardInterrupt`` at once.
* Publishing while the context shuts down raises ``RCLError``; such errors on the way out
  are swallowed, never during normal operation.

Everything here accepts an explicit ``rclpy.Context`` so that tests (and the
single-process bring-up) can run nodes in their own context and ROS domain.
"""

import os
import re
import signal
import sys
import textwrap
import threading
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

__all__ = [
    "EXECUTOR_KINDS", "make_executor", "StopFlag", "install_signal_handlers",
    "spin_loop", "spin_until", "spin_until_future", "init_context", "shutdown_context",
    "run_nodes_main", "add_runtime_arguments", "sample_qos", "event_qos", "PeriodicThread",
    "publish_status", "raw_publish", "steady_clock", "flush_publishers", "SampleIntake",
    "node_usage", "attribute_docs", "user_arguments", "check_command_line",
]

def publish_status(node, publisher, status):
    """Publish one DiagnosticStatus as a DiagnosticArray stamped with ``node``'s clock.

    A publish that races the context going down at shutdown (a timer firing after the
    signal) is dropped rather than raised: the last diagnostics are best effort.
    """
    from quad_msgs_tools.messages import diagnostic_array
    try:
        publisher.publish(diagnostic_array([status],
                                           max(0, node.get_clock().now().nanoseconds)))
    except Exception:  # noqa: BLE001 -- context going down at shutdown
        pass


def raw_publish(publisher):
    """The publish function for serialized bytes of ``publisher``, without the per-call
    checks of ``Publisher.publish``.

    ``Publisher.publish(bytes)`` enters the handle's context and tests the argument's
    type on every call (~0.7 us of a ~5 us publish, measured here); the per-sample
    writers always hand over ``bytes`` of the right type, so they call the handle's
    ``publish_raw`` directly. A publisher that has been destroyed raises from it as
    it would from ``publish``. Anything but ``bytes`` raises ``TypeError``.

    Parameters
    ----------
    publisher : rclpy.publisher.Publisher

    Returns
    -------
    callable
        ``f(data: bytes) -> None``.
    """
    return publisher.handle.publish_raw


def steady_clock():
    """A steady (wall, monotonic) clock for housekeeping timers: ``create_timer(...,
    clock=steady_clock())``.

    Under ``use_sim_time`` a timer on the node's ROS clock makes the EventsExecutor
    re-arm its timer thread on every ``/clock`` message: ~30 us per lockstep step at
    256 Hz with ``/clock`` every 10 ms (``bench/bench_ros.py``, one process). Timers
    whose period does not have to be simulated time (diagnostics, stale checks that
    judge ages on the node clock) run on this one instead.

    Returns
    -------
    rclpy.clock.Clock
    """
    from rclpy.clock import Clock, ClockType
    return Clock(clock_type=ClockType.STEADY_TIME)


def flush_publishers(nodes, timeout_s=5.0):
    """Wait until the matched readers have acknowledged what ``nodes`` published.

    For a node that ends by itself (``exit_when_done``): its last words, such as the
    simulator's ``run_complete`` event, go out just before the process tears down.
    Seen in 2 of ~30 runs of ``test_ros_lockstep_equivalence``: every sample arrived,
    ``run_complete`` did not. Most likely (inferred, not traced) the reader, still busy
    with the per-sample topics, dropped it, and the repair, which comes with the
    writer's next heartbeat, never came because the writer was gone.
    Waiting for the acknowledgements (reliable QoS) closes that gap; Fast DDS sends a
    heartbeat every 3 s, hence the bound. Best-effort publishers and publishers without
    readers return at once.

    Parameters
    ----------
    nodes : sequence of rclpy.node.Node
    timeout_s : float
        Longest total wait [s], shared by all publishers.

    Returns
    -------
    bool
        True when everything was acknowledged in time.
    """
    from rclpy.duration import Duration
    deadline = time.monotonic() + timeout_s
    ok = True
    for node in nodes:
        for pub in list(node.publishers):
            left = max(0.0, deadline - time.monotonic())
            try:
                ok = bool(pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))) and ok
            except Exception:  # noqa: BLE001 -- teardown, best effort
                ok = False
    return ok


#: Executor kinds accepted by :func:`make_executor`.
EXECUTOR_KINDS = ("events", "single")


def accept_integers_for_floats(node, defaults):
    """Let a double parameter be given as a whole number (``duration_s:=10``).

    rclpy refuses an integer for a parameter declared with a float default
    (``InvalidParameterTypeException``), at start and at run time, while a launch file or a
    hand-written params file writes ``10`` as easily as ``10.0``. Call before the node
    declares its parameters: the integer overrides of every name whose default is a float
    become floats, and a pre-set callback does the same for later sets.

    Parameters
    ----------
    node : rclpy.node.Node
    defaults : dict
        ``{name: default}`` of the parameters the node will declare.

    Notes
    -----
    The start-up overrides live in rclpy's ``Node._parameter_overrides`` (Jazzy), read by
    ``declare_parameter``; without that attribute only run-time sets are converted.
    """
    from rclpy.parameter import Parameter
    floats = {n for n, v in defaults.items() if isinstance(v, float)}

    def convert(params):
        return [Parameter(p.name, value=float(p.value))
                if p.name in floats and p.type_ == Parameter.Type.INTEGER else p
                for p in params]
    overrides = getattr(node, "_parameter_overrides", None)
    if isinstance(overrides, dict):
        for name in floats & set(overrides):
            (overrides[name],) = convert([overrides[name]])
    node.add_pre_set_parameters_callback(convert)


#: Parameters rclpy or rcl declare or read themselves: never "unknown" to a node.
_FRAMEWORK_PARAMETERS = ("use_sim_time", "start_type_description_service")


def undeclared_overrides(node):
    """Names given to ``node`` at start (``--params-file``, ``-p``, overrides) that it
    does not declare, sorted: rclpy keeps such overrides unused, so a misspelled
    ``output_limit_N`` would run the node at its default without a word. Call after the
    node has declared its parameters. (Reads rclpy's ``Node._parameter_overrides``.)"""
    given = getattr(node, "_parameter_overrides", None) or {}
    return sorted(n for n in given if not node.has_parameter(n)
                  and n not in _FRAMEWORK_PARAMETERS and not n.startswith("qos_overrides."))


def make_executor(kind="events", context=None):
    """Build an executor of the given kind.

    Parameters
    ----------
    kind : {'events', 'single'}
        ``'events'``: ``rclpy.experimental.EventsExecutor`` (fast; spin it only with
        :func:`spin_loop`); ``'single'``: ``SingleThreadedExecutor``.
    context : rclpy.Context, optional
        Context the executor serves; the default context if omitted.

    Returns
    -------
    rclpy.executors.Executor
    """
    if kind == "events":
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    if kind == "single":
        return SingleThreadedExecutor(context=context)
    raise ValueError(f"unknown executor kind {kind!r}; expected one of {EXECUTOR_KINDS}")


def sample_qos(depth=1000):
    """QoS of the per-sample topics (``osem``, ``drive``, ``truth``, wrench, ``/clock``).

    Reliable, volatile, keep-last ``depth``: a reader that falls behind a fast lockstep
    run (the recorder, a test probe) can lag by up to ``depth`` samples without losing
    any -- with 50 a probe lost 14 % of the drives of a lockstep run -- and memory stays
    bounded (about ``depth`` x 300 bytes per topic and reader).
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def event_qos(depth=100):
    """QoS of the sparse topics (``events``, supervisor state and metrics): reliable,
    transient-local so that a late-joining recorder still gets the last ``depth``."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


class PeriodicThread:
    """Call ``callback(late_ticks)`` on a drift-free wall-clock grid, from its own thread.

    rclpy timers on these wheels skip ticks under load and their period drifts (a 256 Hz
    timer gave 493 ticks in 2 s on a loaded 2-core machine), so a sample clock that
    must hold its rate runs here instead: deadline ``k`` is ``t0 + k * period``; the
    thread sleeps until shortly before it and spins the rest (sub-100 us jitter). When
    the thread wakes up past later deadlines, those ticks are not run but passed on as
    ``late_ticks`` so the caller can account for them. The callback runs with ``lock``
    held, which the executor-side callbacks sharing state must take too.

    Parameters
    ----------
    period_s : float
        Tick period [s], > 0.
    callback : callable
        ``callback(late_ticks: int) -> bool``; returning False stops the thread.
    lock : threading.Lock, optional
    """

    def __init__(self, period_s, callback, lock=None):
        if not period_s > 0:
            raise ValueError(f"period must be > 0 s, got {period_s!r}")
        self.period = float(period_s)
        self.callback = callback
        self.lock = lock or threading.Lock()
        self._stop = threading.Event()
        self._thread = None
        self.t0 = None

    def start(self):
        """Start ticking; the first tick is one period from now."""
        self.t0 = time.perf_counter()
        self._thread = threading.Thread(target=self._run, name="quad-periodic", daemon=True)
        self._thread.start()

    def stop(self, timeout_s=2.0):
        """Stop and join the thread."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout_s)

    def _run(self):
        k = 1
        while not self._stop.is_set():
            deadline = self.t0 + k * self.period
            now = time.perf_counter()
            if deadline > now:
                time.sleep(deadline - now)
            late = int((time.perf_counter() - deadline) / self.period)
            k += 1 + late
            with self.lock:
                if self._stop.is_set() or self.callback(late) is False:
                    return


class SampleIntake:
    """Per-sample subscriptions of an observer node (supervisor, recorder), read in blocks.

    One executor callback per message costs the receiving process ~88 us of CPU per
    message with the EventsExecutor on this 2-core host, against ~38-48 us when the same
    messages are taken in blocks (``bench/bench_intake.py``: the remainder is Fast DDS's
    own receive path). At 512 Hz the supervisor takes three such topics and the recorder
    four, and on two cores that CPU is taken from the control loop (issue 18). So, when
    ``period_s`` is given, the subscriptions live on a hidden node that no executor
    spins (``_<name>_intake``, no global arguments, no parameter services): DDS keeps
    arriving messages in each reader's keep-last history, and a timer of the owning
    node on its own clock takes all of them every ``period_s`` and hands each to its
    handler, in arrival order per topic. Handlers get ``(raw, received_ns)``:
    the CDR bytes and the middleware's receive time [ns, system clock]. Without a
    period each message is an ordinary raw subscription callback on the owning node,
    and ``received_ns`` is None (lockstep: the observers must keep in step with a loop
    that runs faster than real time, one sample at a time).

    Topic names are resolved on the owning node (its namespace and remappings), so both
    ways subscribe the same topics. A keep-last history holds ``depth`` samples: a drain
    later than that loses the oldest, which the handlers' stamp-gap counts report.

    Parameters
    ----------
    node : rclpy.node.Node
        The owning node (its timer, namespace, remappings and context).
    period_s : float or None
        Drain period [s] on the owning node's clock; None for per-message callbacks.
    """

    def __init__(self, node, period_s=None):
        self.node = node
        self.period_s = None if period_s is None else float(period_s)
        self._subs = []                   # (subscription, handler)
        self._rx = None
        self._timer = None
        if self.period_s is not None:
            if not self.period_s > 0:
                raise ValueError(f"intake period must be > 0 s, got {period_s!r}")
            self._rx = rclpy.create_node(
                f"_{node.get_name()}_intake", namespace=node.get_namespace(),
                context=node.context, use_global_arguments=False,
                start_parameter_services=False, enable_rosout=False)
            self._timer = node.create_timer(self.period_s, self.drain)

    @property
    def drained(self):
        """True when messages are taken in blocks from the timer."""
        return self._rx is not None

    def subscribe(self, msg_type, topic, handler, qos):
        """Subscribe ``topic`` (raw CDR); ``handler(raw, received_ns)`` per message.

        Returns
        -------
        rclpy.subscription.Subscription
        """
        if self._rx is None:
            return self.node.create_subscription(msg_type, topic,
                                                 lambda raw: handler(raw, None), qos, raw=True)
        name = self.node.resolve_topic_name(topic)
        sub = self._rx.create_subscription(msg_type, name, _never_called, qos, raw=True)
        self._subs.append((sub, handler))
        return sub

    def drain(self):
        """Take every waiting message of every subscription and hand it to its handler.

        Returns
        -------
        int
            Messages taken.
        """
        n = 0
        for sub, handler in list(self._subs):
            h = sub.handle
            while True:
                with h:
                    got = h.take_message(sub.msg_type, True)
                if got is None:
                    break
                n += 1
                handler(got[0], got[1].get("received_timestamp"))
        return n

    def destroy(self):
        """Destroy the timer, the subscriptions and the hidden node (idempotent)."""
        if self._timer is not None:
            try:
                self.node.destroy_timer(self._timer)
            except Exception:  # noqa: BLE001 -- the owning node is already going down
                pass
            self._timer = None
        if self._rx is not None:
            self._subs = []
            try:
                self._rx.destroy_node()
            except Exception:  # noqa: BLE001
                pass
            self._rx = None


def _never_called(_msg):
    """Callback of a drained subscription (its node is never spun)."""


class StopFlag:
    """A thread-safe stop request, set by signals or by code (``set(reason)``)."""

    def __init__(self):
        self._event = threading.Event()
        self.reason = None
        self.signals = 0

    def set(self, reason="requested"):
        """Request the spin loop to stop; the first reason given is kept."""
        if self.reason is None:
            self.reason = reason
        self._event.set()

    def is_set(self):
        """True once a stop has been requested."""
        return self._event.is_set()

    def __bool__(self):
        return self.is_set()


def install_signal_handlers(stop, signals=(signal.SIGINT, signal.SIGTERM)):
    """Route SIGINT/SIGTERM to ``stop``; a second signal raises ``KeyboardInterrupt``.

    Only possible from the main thread; elsewhere this does nothing and returns False.

    Parameters
    ----------
    stop : StopFlag
    signals : sequence of int

    Returns
    -------
    bool
        Whether the handlers were installed.
    """
    if threading.current_thread() is not threading.main_thread():
        return False

    def _handler(signum, _frame):
        stop.signals += 1
        if stop.signals > 1:
            # The first request was not honoured fast enough: leave now.
            raise KeyboardInterrupt
        stop.set(f"signal {signal.Signals(signum).name}")

    for s in signals:
        signal.signal(s, _handler)
    return True


def spin_loop(executor, stop, timeout_s=0.05, until=None):
    """Run ``executor.spin_once`` until ``stop`` is set, ``until()`` is true or ROS shuts down.

    Parameters
    ----------
    executor : rclpy.executors.Executor
    stop : StopFlag
    timeout_s : float
        Longest single wait [s]; bounds the reaction time to a stop request.
    until : callable, optional
        Checked after every ``spin_once``; the loop ends when it returns true.

    Returns
    -------
    str
        Why the loop ended: the stop reason, ``'until'`` or ``'ros shutdown'``.
    """
    context = executor.context
    try:
        while not stop.is_set():
            if not context.ok():
                return "ros shutdown"
            executor.spin_once(timeout_sec=timeout_s)
            if until is not None and until():
                return "until"
    except ExternalShutdownException:
        return "ros shutdown"
    return stop.reason or "stopped"


def spin_until(executor, predicate, timeout_s, step_s=0.01):
    """Spin until ``predicate()`` is true or ``timeout_s`` wall seconds pass.

    Returns
    -------
    bool
        The last value of ``predicate()``.
    """
    deadline = time.monotonic() + timeout_s
    while True:
        if predicate():
            return True
        remaining = deadline - time.monotonic()
        if remaining <= 0 or not executor.context.ok():
            return bool(predicate())
        executor.spin_once(timeout_sec=min(step_s, remaining))


def spin_until_future(executor, future, timeout_s):
    """Spin until ``future`` is done or ``timeout_s`` passes.

    Returns
    -------
    object
        The future's result.

    Raises
    ------
    TimeoutError
        If the future is not done in time.
    """
    if not spin_until(executor, future.done, timeout_s):
        raise TimeoutError(f"no answer within {timeout_s} s")
    return future.result()


def init_context(args=None, domain_id=None, context=None):
    """Initialise rclpy without its signal handlers (the suite installs its own).

    Parameters
    ----------
    args : list of str, optional
        Command line including ``--ros-args ...``; ``sys.argv`` if omitted.
    domain_id : int, optional
        ROS domain; ``ROS_DOMAIN_ID`` (or 0) if omitted.
    context : rclpy.Context, optional
        A fresh context to initialise; the default context if omitted.

    Returns
    -------
    rclpy.Context
    """
    if context is None:
        context = rclpy.get_default_context()
    rclpy.init(args=args, context=context, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    return context


def shutdown_context(executor=None, nodes=(), context=None):
    """Tear down in the order that avoids the 'context is invalid' errors on the way out.

    Nodes first (their timers stop publishing), then the executor, then the context.
    Errors during teardown are swallowed: there is nothing left to protect.
    """
    for node in nodes:
        try:
            if executor is not None:
                executor.remove_node(node)
        except Exception:  # noqa: BLE001 -- teardown, best effort
            pass
        try:
            node.destroy_node()
        except Exception:  # noqa: BLE001
            pass
    if executor is not None:
        try:
            executor.shutdown()
        except Exception:  # noqa: BLE001
            pass
    try:
        rclpy.try_shutdown(context=context)
    except Exception:  # noqa: BLE001
        pass


def add_runtime_arguments(parser):
    """Add the suite's common ``--executor`` option to an argparse parser."""
    parser.add_argument("--executor", choices=EXECUTOR_KINDS,
                        default=os.environ.get("QUAD_EXECUTOR", "events"),
                        help="executor driving the node(s) (default: events, or $QUAD_EXECUTOR)")
    return parser


def _ros_type(value):
    """ROS parameter type name of a declared default (``list`` = an empty string array)."""
    if value is list:
        return "string_array"
    if isinstance(value, (list, tuple)):
        return (_ros_type(value[0]) if value else "string") + "_array"
    return {bool: "bool", int: "integer", float: "double", str: "string"}.get(
        type(value), type(value).__name__)


def _ros_value(value):
    """A default as it would be written after ``-p name:=`` (YAML)."""
    if value is list:
        return "[]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_ros_value(v) for v in value) + "]"
    return repr(value)


def _plain(text):
    """Docstring text on one line, its reST markup (:class:`x`, ``x``) as plain names."""
    text = re.sub(r":\w+:`([^`]*)`", r"\1", " ".join((text or "").split()))
    return text.replace("``", "")


def node_usage(prog, summary, sections, width=88):
    """The ``--help`` text of a node's console script: usage, summary, its parameters.

    Uses no rclpy: the text is printed before ROS is initialised.

    Parameters
    ----------
    prog : str
        Console script name (``quad-sim``).
    summary : str
        What the node does; a module docstring is cut to its first paragraph.
    sections : sequence of (str, dict)
        ``(title, {name: (default, description)})`` in the order to list them; a
        default of ``list`` is an empty string array.
    width : int
        Line width of the wrapped descriptions.

    Returns
    -------
    str
    """
    first = _plain((summary or "").strip().split("\n\n")[0])
    lines = [f"usage: {prog} [-h] [--ros-args ROS_ARGUMENTS...]", ""]
    lines += textwrap.wrap(first, width) + [""]
    lines += textwrap.wrap(
        "Everything after --ros-args goes to ROS: a namespace or node name "
        "(-r __ns:=/h1/etmx, -r __node:=NAME), parameters (-p NAME:=VALUE) and "
        "parameter files (--params-file FILE, e.g. config/suite_params.yaml, where the "
        "defaults below come from). A double parameter takes a number with a point "
        "(10.0, not 10).", width)
    lines += ["", "options:", "  -h, --help  show this help and exit (starts nothing)"]
    indent = " " * 6
    for title, params in sections:
        lines += [""] + textwrap.wrap(f"{title}:", width, subsequent_indent="  ")
        for name, (default, text) in params.items():
            lines.append(f"  {name} ({_ros_type(default)}, default {_ros_value(default)})")
            lines += textwrap.wrap(_plain(text), width, initial_indent=indent,
                                   subsequent_indent=indent)
    return "\n".join(lines) + "\n"


def attribute_docs(cls):
    """``{name: description}`` of the ``Attributes`` section of a NumPy-style docstring.

    Lets a node's ``--help`` describe settings that are documented on the class they
    configure (the supervisor's ``SupervisorConfig``) without a second copy of the text.

    Parameters
    ----------
    cls : type or object
        Anything with a ``__doc__``.

    Returns
    -------
    dict
        One entry per ``name : type`` line, the description joined into one line;
        empty when there is no such section.
    """
    out, name, in_section = {}, None, False
    lines = textwrap.dedent("\n".join((cls.__doc__ or "").splitlines()[1:])).splitlines()
    for i, line in enumerate(lines):
        underlined = i + 1 < len(lines) and lines[i + 1].strip().startswith("---")
        if line.strip() == "Attributes" and underlined:
            in_section = True
            continue
        if not in_section or line.strip().startswith("---"):
            continue
        if line and not line[0].isspace():
            if " : " not in line and line.strip():
                break                   # the next section's title
            name = line.split(" : ")[0].strip()
            out[name] = ""
        elif name is not None and line.strip():
            out[name] = (out[name] + " " + line.strip()).strip()
    return out


def user_arguments(args):
    """The arguments of ``args`` (a ``sys.argv``) that are not ROS's.

    ROS's are those from ``--ros-args`` to the next ``--`` or to the end (rcl's rule, so
    ``quad-sim --ros-args -p a:=1 -- --help`` asks for help and ``quad-sim --ros-args
    -h`` does not); ``args[0]``, the program, is left out.

    Parameters
    ----------
    args : sequence of str

    Returns
    -------
    list of str
    """
    out, in_ros = [], False
    for a in list(args)[1:]:
        if a == "--ros-args":
            in_ros = True
        elif in_ros and a == "--":
            in_ros = False
        elif not in_ros:
            out.append(a)
    return out


def check_command_line(args, usage, prog=None):
    """Answer ``-h`` / ``--help`` and refuse unknown arguments, before ROS starts.

    Parameters
    ----------
    args : sequence of str
        The command line (``sys.argv``).
    usage : str or callable
        The help text, or a function returning it (built only when asked for).
    prog : str, optional
        Name in the error message; the basename of ``args[0]`` if omitted.

    Returns
    -------
    int or None
        None to go on; 0 after printing the help to stdout; 2 after a one-line error on
        stderr for arguments that are neither ours nor after ``--ros-args``.
    """
    extra = user_arguments(args)
    if any(a in ("-h", "--help") for a in extra):
        sys.stdout.write(usage() if callable(usage) else usage)
        sys.stdout.flush()
        return 0
    if extra:
        prog = prog or os.path.basename(str(args[0]) if args else "node")
        print(f"{prog}: error: unrecognized argument(s) {' '.join(extra)} (ROS arguments go "
              "after --ros-args; --help lists the parameters)", file=sys.stderr)
        return 2
    return None


def run_nodes_main(node_factory, args=None, executor_kind="events", spin_timeout_s=0.05,
                   usage=None, prog=None):
    """The body of every node's ``main``: init, build nodes, spin, stop cleanly.

    Parameters
    ----------
    node_factory : callable
        ``node_factory(context) -> Node or list of Node``. A node may expose
        ``finished`` (bool attribute) to end the loop by itself, and ``on_shutdown()``
        to flush files before it is destroyed.
    args : list of str, optional
        Command line (``sys.argv`` if omitted), including ``--ros-args``.
    executor_kind : {'events', 'single'}
    spin_timeout_s : float
        Longest single ``spin_once`` wait [s].
    usage : str or callable, optional
        The help text (:func:`node_usage`), or a function returning it. When given,
        the command line may hold nothing but ``-h`` / ``--help`` outside ``--ros-args``
        (:func:`check_command_line`): help exits 0 and anything else exits 2, both
        before rclpy is initialised. Omit it when the caller parses its own arguments
        (``quad-record``, ``quad-replay``).
    prog : str, optional
        Program name of the error message (default: the basename of ``args[0]``).

    Returns
    -------
    int
        Process exit code: 0 on a requested stop (or after ``--help``), 1 if the nodes
        failed to start, 2 for an unknown argument or ROS arguments rcl refuses.

    Notes
    -----
    Once the teardown starts, SIGINT/SIGTERM only count; on return they are blocked in
    the calling thread, so call it as the last thing of a process's ``main``.
    """
    if args is None:
        args = sys.argv
    if usage is not None:
        code = check_command_line(args, usage, prog)
        if code is not None:
            return code
    stop = StopFlag()
    install_signal_handlers(stop)
    try:
        context = init_context(args=args)
    except RuntimeError as exc:
        # rcl refused the ROS arguments (UnknownROSArgsError for `--ros-args -h`, RCLError
        # for `-p a`): a usage error, said in one line rather than a traceback
        prog = prog or os.path.basename(str(args[0]) if args else "node")
        print(f"{prog}: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    executor = None
    nodes = []
    code = 0
    ended = None
    try:
        built = node_factory(context)
        nodes = list(built) if isinstance(built, (list, tuple)) else [built]
        executor = make_executor(executor_kind, context=context)
        for node in nodes:
            executor.add_node(node)
        ended = spin_loop(executor, stop, timeout_s=spin_timeout_s,
                          until=lambda: any(getattr(n, "finished", False) for n in nodes))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as exc:  # a node that cannot start: say why, exit non-zero
        if not nodes:
            # one line on stderr (what a user and bring-up read), and the same through
            # rclpy's logging into the ROS log files, like the nodes' own messages
            text = f"cannot start: {type(exc).__name__}: {exc}"
            print(f"[quad] {text}", file=sys.stderr)
            try:
                import rclpy.logging
                rclpy.logging.get_logger(prog or "quad").fatal(text)
            except Exception:  # noqa: BLE001 -- logging must not mask the reason
                pass
            code = 1
        else:
            raise
    finally:
        # The stop has been honoured: from here a further signal (an impatient second
        # Ctrl-C) must not abort the teardown half-way, which would leave files such as
        # a bag unclosed. Signals only count from now on; rclpy's own shutdown may still
        # put the default SIGINT handler back, hence the guard around shutdown_context.
        _ignore_stop_signals()
        for node in nodes:
            hook = getattr(node, "on_shutdown", None)
            if hook is not None:
                try:
                    hook()
                except Exception as exc:  # noqa: BLE001 -- report, keep tearing down
                    print(f"[quad] {node.get_name()}: shutdown hook failed: {exc}",
                          file=sys.stderr)
        if ended == "until":
            # a node ended by itself: its last messages must reach their readers (a
            # stop by signal tears down at once)
            flush_publishers(nodes)
        # rclpy's shutdown (and its exit-time clean-up after this returns) may reset
        # SIGINT to the default disposition: a late stop signal would then kill the
        # process (exit -2) after a clean teardown. The stop is done, so the stop signals
        # stay blocked until the process exits: run_nodes_main is the end of a main().
        signal.pthread_sigmask(signal.SIG_BLOCK, (signal.SIGINT, signal.SIGTERM))
        try:
            shutdown_context(executor, nodes, context)
        except KeyboardInterrupt:
            pass
        # a process-directed signal may land on any other (DDS) thread: the disposition
        # itself must be "ignore" again once rclpy is down
        _ignore_stop_signals()
    return code


def _ignore_stop_signals(signals=(signal.SIGINT, signal.SIGTERM)):
    """Ignore SIGINT/SIGTERM process-wide (settable from the main thread only)."""
    if threading.current_thread() is threading.main_thread():
        for sig in signals:
            signal.signal(sig, signal.SIG_IGN)
