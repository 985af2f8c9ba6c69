"""Plumbing for tests and benchmarks that run real rclpy nodes (in-process or as processes).

* :func:`unique_domain_id` -- a ROS domain per test process, so that concurrent test runs
  on the same machine do not see each other's topics.
* :class:`RosHarness` -- an isolated ``rclpy.Context`` in its own domain, an executor and
  helpers to spin until a condition holds, with time-outs on everything.
* :class:`ProcessGroup` -- start node processes with ``--ros-args``, stop them with
  SIGINT, then SIGTERM, then SIGKILL, and collect their exit codes and output.
"""

import os
import signal
import subprocess
import sys
import tempfile
import time

import rclpy

from quad_msgs_tools.node_runtime import make_executor, shutdown_context, spin_until

__all__ = ["unique_domain_id", "RosHarness", "ProcessGroup"]


_HELD_DOMAINS = {}        # offset -> (domain, lock fd), held for this process's lifetime


def unique_domain_id(offset=0):
    """A ROS domain id in 10..209 that no other process on this machine holds.

    Concurrent test runs on one machine (two suites, a suite and a benchmark) must not
    see each other's topics: a domain derived from the process id alone collided between
    two concurrent suites (one run's probe got another run's drives, one run's fault
    went to the other's simulator). Each id is claimed with an exclusive ``flock`` on
    ``<tmp>/quad-ros-domain-<id>.lock``, held until the process exits (the kernel drops
    it even on a crash); the search starts at a point derived from the process id and
    ``offset``. The same ``offset`` gives the same id for the life of the process (as a
    pid-derived id did); different offsets give different ids. ``ROS_TEST_DOMAIN_ID`` in
    the environment overrides the choice (plus ``offset``).

    Raises
    ------
    RuntimeError
        When all 200 ids are held.
    """
    import fcntl
    env = os.environ.get("ROS_TEST_DOMAIN_ID")
    if env:
        return int(env) + offset
    if offset in _HELD_DOMAINS:
        return _HELD_DOMAINS[offset][0]
    start = (os.getpid() + offset) % 200
    for i in range(200):
        dom = 10 + (start + i) % 200
        path = os.path.join(tempfile.gettempdir(), f"quad-ros-domain-{dom}.lock")
        fd = os.open(path, os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        _HELD_DOMAINS[offset] = (dom, fd)
        return dom
    raise RuntimeError("every ROS domain id 10..209 is held by a process on this machine")


class RosHarness:
    """An isolated ROS context with one executor, for in-process tests.

    Parameters
    ----------
    domain_id : int, optional
        Defaults to :func:`unique_domain_id`.
    executor : {'events', 'single'}

    Use as a context manager; nodes built with ``context=h.context`` and passed to
    :meth:`add` are destroyed at exit.
    """

    def __init__(self, domain_id=None, executor="events"):
        self.domain_id = unique_domain_id() if domain_id is None else domain_id
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.executor = make_executor(executor, context=self.context)
        self.nodes = []

    def add(self, *nodes):
        """Add nodes to the executor; returns the first one for convenience."""
        for n in nodes:
            self.executor.add_node(n)
            self.nodes.append(n)
        return nodes[0] if nodes else None

    def node(self, name, **kwargs):
        """Create and add a plain helper node in this context."""
        from rclpy.node import Node
        return self.add(Node(name, context=self.context, **kwargs))

    def spin_until(self, predicate, timeout_s=10.0):
        """Spin until ``predicate()`` is true; returns its last value (False on time-out)."""
        return spin_until(self.executor, predicate, timeout_s)

    def spin_for(self, seconds):
        """Spin for ``seconds`` of wall time."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.01, max(deadline - time.monotonic(), 0)))

    def call(self, future, timeout_s=10.0):
        """Spin until a future completes; returns its result, raises TimeoutError."""
        if not self.spin_until(future.done, timeout_s):
            raise TimeoutError(f"future not done within {timeout_s} s")
        return future.result()

    def close(self):
        """Destroy the nodes, the executor and the context."""
        shutdown_context(self.executor, list(reversed(self.nodes)), self.context)
        self.nodes = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class ProcessGroup:
    """Node processes started with ``--ros-args``, stopped cleanly (always, with a fallback).

    Parameters
    ----------
    domain_id : int
        ``ROS_DOMAIN_ID`` of every process.
    log_dir : str, optional
        Where each process's stdout+stderr go (a temporary directory if omitted).
    env : dict, optional
        Extra environment variables.
    """

    def __init__(self, domain_id, log_dir=None, env=None):
        self.domain_id = int(domain_id)
        self.log_dir = log_dir or tempfile.mkdtemp(prefix="quad-procs-")
        os.makedirs(self.log_dir, exist_ok=True)
        self.env = dict(os.environ)
        self.env["ROS_DOMAIN_ID"] = str(self.domain_id)
        self.env.setdefault("PYTHONUNBUFFERED", "1")
        self.env.update(env or {})
        self.procs = {}
        self._logs = {}

    def start(self, name, module, ros_args=(), extra_args=(), nice=0):
        """Start ``python -m module [extra_args] --ros-args ros_args`` as ``name``.

        ``nice`` > 0 lowers the process's scheduling priority (``os.nice`` in the child).

        Returns
        -------
        subprocess.Popen
        """
        if name in self.procs:
            raise ValueError(f"a process named {name!r} is already running")
        cmd = [sys.executable, "-m", module, *extra_args]
        if ros_args:
            cmd += ["--ros-args", *ros_args]
        log_path = os.path.join(self.log_dir, f"{name.replace('/', '_')}.log")
        log = open(log_path, "wb")
        lower = (lambda: os.nice(int(nice))) if nice else None
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                start_new_session=True, preexec_fn=lower)
        self.procs[name] = proc
        self._logs[name] = (log, log_path)
        return proc

    def output(self, name):
        """Text written so far by process ``name``."""
        log, path = self._logs[name]
        if not log.closed:
            log.flush()
        with open(path, "rb") as f:
            return f.read().decode(errors="replace")

    def cpu_seconds(self):
        """``{name: CPU seconds (user + system)}`` of the processes still running, from
        ``/proc/<pid>/stat`` (Linux; empty elsewhere)."""
        tick = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
        out = {}
        for name, p in self.procs.items():
            try:
                with open(f"/proc/{p.pid}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            # fields after the command: state is [0]; utime, stime are [11], [12]
            out[name] = (int(fields[11]) + int(fields[12])) / tick
        return out

    def alive(self):
        """Names of the processes still running."""
        return [n for n, p in self.procs.items() if p.poll() is None]

    def wait(self, name, timeout_s):
        """Wait for process ``name`` to exit; returns its code or None on time-out."""
        try:
            return self.procs[name].wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, names=None, sigint_wait_s=5.0, sigterm_wait_s=3.0):
        """Stop processes: SIGINT, then SIGTERM, then SIGKILL. Returns {name: exit code}.

        Escalation is per process and only to the processes this group started.
        """
        names = list(self.procs) if names is None else list(names)
        codes = {}
        for sig, wait_s in ((signal.SIGINT, sigint_wait_s), (signal.SIGTERM, sigterm_wait_s),
                            (signal.SIGKILL, 5.0)):
            running = [n for n in names if self.procs[n].poll() is None]
            for n in running:
                try:
                    self.procs[n].send_signal(sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait_s
            for n in running:
                try:
                    self.procs[n].wait(timeout=max(deadline - time.monotonic(), 0.01))
                except subprocess.TimeoutExpired:
                    pass
        for n in names:
            codes[n] = self.procs[n].poll()
            log, _ = self._logs[n]
            log.close()
        return codes

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False


class TopicLog:
    """Collect JointState arrays (by name) and JSON strings from topics, with time-outs.

    Parameters
    ----------
    node : rclpy.node.Node
        A helper node (e.g. ``RosHarness.node(...)``) in the namespace of interest.
    depth : int
        History depth of the per-sample subscriptions: a test that must see every sample
        of a lockstep run gives at least the run's length (and the publishers the same
        ``history_depth``), since a reliable keep-last reader or writer drops the oldest
        samples once the probe lags by more.
    """

    def __init__(self, node, depth=1000):
        self.node = node
        self.depth = int(depth)
        self.arrays = {}
        self.stamps = {}
        self.json = {}
        self.raw = {}

    def joint_states(self, topic, names, field="position"):
        """Record ``field`` of JointState messages on ``topic`` in ``names`` order."""
        from sensor_msgs.msg import JointState
        from quad_msgs_tools import messages as qm
        from quad_msgs_tools.node_runtime import sample_qos
        self.arrays[topic], self.stamps[topic] = [], []

        def cb(msg):
            self.arrays[topic].append(qm.jointstate_to_array(msg, names, field))
            self.stamps[topic].append(qm.stamp_to_ns(msg.header.stamp))
        self.node.create_subscription(JointState, topic, cb, sample_qos(self.depth))
        return self

    def strings(self, topic, transient=True):
        """Record JSON objects (or plain text) published on a std_msgs/String topic."""
        from std_msgs.msg import String
        from quad_msgs_tools.node_runtime import event_qos
        self.json[topic] = []

        def cb(msg):
            try:
                import json
                self.json[topic].append(json.loads(msg.data))
            except ValueError:
                self.json[topic].append(msg.data)
        self.node.create_subscription(String, topic, cb, event_qos() if transient else 10)
        return self

    def array(self, topic):
        """(k, n) array of what arrived on ``topic`` so far, and the (k,) stamps [ns]."""
        import numpy as np
        return np.array(self.arrays[topic]), np.array(self.stamps[topic], dtype=np.int64)

    def events(self, topic, kind):
        """JSON objects of one ``type`` received on ``topic``."""
        return [e for e in self.json[topic] if isinstance(e, dict) and e.get("type") == kind]

    def summary(self):
        """One line per topic: messages received and the last stamp (for failure messages)."""
        lines = [f"{t}: {len(v)} samples, last stamp {self.stamps[t][-1] if v else None}"
                 for t, v in self.arrays.items()]
        lines += [f"{t}: " + ", ".join(str(e.get("type")) if isinstance(e, dict) else repr(e)
                                      for e in v) for t, v in self.json.items()]
        return "\n".join(lines)
