"""``quad-bringup``: start the suite, run a scenario, stop it cleanly, print a summary.

Starts the simulator, the damping node, the supervisor and the recorder -- as separate
processes (default) or, with ``--single-process``, as node objects on one
EventsExecutor in this process (the ROS 2 composition idea) -- with parameters from
``config/suite_params.yaml`` plus the command line; hands the scenario's law switches to
the damping node as its ``law_schedule`` (applied at the exact sample); waits for the
simulator to finish ``--duration`` simulated seconds (and, in lockstep with a bag, for
the recorder to hold every sample); stops every process (SIGINT, then SIGTERM, then
SIGKILL); prints and writes a summary.

With no arguments it runs the default scenario of the README: lockstep at 256 Hz for
160 simulated seconds, ground motion and sensor noise, a kick of the top mass at 5 s,
the supervisor going SAFE -> DAMPING -> DAMPED, a law switch at 80 s, a bag and a JSON
summary in ``out/bringup-<UTC timestamp>/``.
"""

import json
import os
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from quad_msgs_tools.conventions import TOPICS
from quad_msgs_tools.node_params import ParamsFileError
from quad_msgs_tools.node_runtime import (StopFlag, event_qos, install_signal_handlers,
                                          make_executor, shutdown_context, spin_until,
                                          spin_until_future)

from quad_damping.nodes.bringup_plan import (NODES, BundleError, build_plan, parse_args,
                                            print_summary, run_result, summarize)
from quad_damping.nodes.parameters import DAMPING_RANGES

__all__ = ["main", "parse_args", "build_plan", "OBSERVERS"]

#: The processes that watch the loop rather than close it: started at a lower priority
#: (``--observer-nice``) so that on a small host they cannot starve the control path.
OBSERVERS = ("supervisor", "recorder")

# ------------------------------------------------------------------ the monitor

class _Monitor:
    """Bring-up's own node: watches the run. The law switches of the scenario are the
    damping node's ``law_schedule`` (applied there at the exact sample); the monitor
    collects their ``scheduled_switch`` events."""

    def __init__(self, context, a, info):
        from rclpy.node import Node
        from rclpy.qos import QoSProfile
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String
        from diagnostic_msgs.msg import DiagnosticArray
        from quad_msgs_tools.node_runtime import sample_qos

        self.node = Node("bringup", namespace=a.namespace, context=context)
        self.a, self.info = a, info
        self.t_sim = 0.0
        self.run_complete = None
        self.run_start_wall = None
        self.states = []
        self.metrics = None
        self.events = []
        self.diag = {}
        self.switch_results = []
        self.recording = None             # what the recorder received (lockstep, with a bag)
        self.lifecycle = {}               # the damping node's transitions: label -> ok
        self.cpu_s = {}                   # CPU seconds per node process (separate processes)
        n = self.node
        if a.mode == "lockstep":
            n.create_subscription(Clock, a.clock_topic, self._on_clock, sample_qos())
        n.create_subscription(String, TOPICS["events"], self._on_event, event_qos())
        n.create_subscription(String, TOPICS["supervisor_state"],
                              lambda m: self.states.append((self.t_sim, m.data)), event_qos(10))
        n.create_subscription(String, TOPICS["metrics"], self._on_metrics, event_qos(10))
        n.create_subscription(DiagnosticArray, TOPICS["diagnostics"], self._on_diag,
                              QoSProfile(depth=50))
        self._timer = n.create_timer(0.02, self._tick)

    def _on_clock(self, msg):
        self.t_sim = msg.clock.sec + msg.clock.nanosec * 1e-9

    def _on_event(self, msg):
        try:
            ev = json.loads(msg.data)
        except ValueError:
            return
        self.events.append(ev)
        if ev.get("type") == "run_start" and self.run_start_wall is None:
            self.run_start_wall = time.monotonic()
        if ev.get("type") == "run_complete":
            self.run_complete = ev
        if ev.get("type") == "scheduled_switch":
            self.switch_results.append({"t_planned": ev.get("t_planned"),
                                        "t_applied": ev.get("t"), "law": ev.get("law"),
                                        "ok": bool(ev.get("ok")), "reason": ev.get("reason", "")})

    def _on_metrics(self, msg):
        try:
            self.metrics = json.loads(msg.data)
        except ValueError:
            pass

    def _on_diag(self, msg):
        for st in msg.status:
            if st.hardware_id == self.a.namespace:
                # keyed by the node's own name: status names are fully qualified
                self.diag[st.name.rsplit("/", 1)[-1]] = (
                    {kv.key: kv.value for kv in st.values}, st.message)

    def _tick(self):
        if self.a.mode == "realtime" and self.run_start_wall is not None \
                and self.run_complete is None:
            self.t_sim = time.monotonic() - self.run_start_wall


# ---------------------------------------------------------------------- running

def _default_out_dir():
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    root = Path(os.environ.get("QUAD_OUT_DIR", Path.cwd() / "out"))
    return root / f"bringup-{stamp}"


def _log(a, text):
    if not a.quiet:
        print(f"[bringup] {text}", flush=True)


def _wait_run(a, ex, mon, stop, timeout_s, alive=None, sim_done=None):
    """Spin the monitor until the run completes, a process dies, a stop or the timeout.

    The run is complete when the simulator's ``run_complete`` event arrives or when
    ``sim_done()`` says the simulator ended its run by itself (exit code 0): the event
    is the fast path, not a dependency, since DDS cannot deliver it to a reader that
    discovery had not matched before the simulator's process went away.
    """
    deadline = time.monotonic() + timeout_s
    last = time.monotonic()
    reason = None
    while reason is None:
        ex.spin_once(timeout_sec=0.05)
        now = time.monotonic()
        if mon.run_complete is not None or (sim_done is not None and sim_done()):
            reason = "complete"
        elif stop.is_set():
            reason = stop.reason or "stopped"
        elif now > deadline:
            reason = f"timeout after {timeout_s:.0f} s"
        elif alive is not None:
            dead = alive()
            if dead:
                reason = f"process ended early: {dead}"
        if now - last > 10.0 and not a.quiet:
            last = now
            _log(a, f"t_sim = {mon.t_sim:7.1f} s of {a.duration:g} s; "
                    f"supervisor {mon.states[-1][1] if mon.states else '?'}")
    # let the last events, metrics and switch answers arrive
    t_end = time.monotonic() + 0.5
    while time.monotonic() < t_end:
        ex.spin_once(timeout_sec=0.05)
    return reason


def _wait_recorder(a, ex, mon, info, counts, timeout_s=60.0, failed=None):
    """Lockstep with a bag: spin until the recorder has received every osem and drive
    sample of the run (it may lag the loop; stopping it early loses the tail), the
    recorder has stopped by itself (``failed()`` true: a write error, nothing more will
    come) or the time-out. Returns ``{"osem": n, "drive": n, "expected": n, "complete": bool}``."""
    rc = run_result(mon, info)
    if a.mode != "lockstep" or not info.get("bag") or "samples" not in rc:
        return None
    n = int(rc["samples"])
    topics = {k: f"{a.namespace.rstrip('/')}/{k}" for k in ("osem", "drive")}
    got = {}

    def done():
        c = counts()
        got.update({k: int(float(c.get(t, 0))) for k, t in topics.items()})
        return all(v >= n for v in got.values())
    ok = spin_until(ex, lambda: done() or bool(failed and failed()), timeout_s) and done()
    if not ok:
        when = "when it stopped" if failed and failed() else f"after {timeout_s:g} s"
        _log(a, f"recorder has {got} of {n} samples {when}")
    return {**got, "expected": n, "complete": bool(ok)}


#: ``stale_wall_timeout_s`` for the drain after a lockstep run (its range's maximum).
DRAIN_WALL_TIMEOUT_S = DAMPING_RANGES["stale_wall_timeout_s"][1]


def _quiet_after_lockstep(a, set_param):
    """A lockstep simulator that ended its run (exit 0) leaves the damping node's input
    silent on the wall clock while the recorder drains (it may lag the loop by more than
    ``stale_wall_timeout_s`` on a loaded host). Its wall-clock watchdog would then ramp
    the drive from the timer: drives stamped after the run's last sample, which no osem
    asked for, in the bag. There is no plant left to protect, so the watchdog is raised
    to its maximum first. ``set_param(name, value) -> str`` returns '' or the refusal.
    Realtime runs (a hardware bridge among them) keep it."""
    if a.mode != "lockstep":
        return
    reason = set_param("stale_wall_timeout_s", float(DRAIN_WALL_TIMEOUT_S))
    if reason:
        _log(a, f"stale_wall_timeout_s not raised for the drain: {reason}")


def _remote_param_setter(ex, node, timeout_s=5.0):
    """``set_param(name, value) -> str`` on the damping node through its parameter
    services, asked from ``node``."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    client = AsyncParameterClient(node, "damping")

    def set_param(name, value):
        if not spin_until(ex, client.services_are_ready, timeout_s):
            return "parameter services not ready"
        fut = client.set_parameters([Parameter(name, value=value)])
        if not spin_until(ex, fut.done, timeout_s):
            return f"no answer in {timeout_s:g} s"
        res = fut.result().results[0]
        return "" if res.successful else res.reason
    return set_param


def _local_param_setter(node):
    """``set_param(name, value) -> str`` on an in-process damping node."""
    from rclpy.parameter import Parameter

    def set_param(name, value):
        res = node.set_parameters([Parameter(name, value=value)])[0]
        return "" if res.successful else res.reason
    return set_param


def _lifecycle_service(ex, node, dead=None):
    """``step(label, timeout_s=30) -> bool``: one transition of the damping node through
    its ``change_state`` service (lifecycle_msgs/ChangeState), asked from ``node``;
    gives up at once when ``dead()`` names a process that ended (a node that died at
    start is reported as such, not as a refusal 30 s later)."""
    dead = dead or (lambda: "")
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState
    ids = {"configure": Transition.TRANSITION_CONFIGURE,
           "activate": Transition.TRANSITION_ACTIVATE,
           "deactivate": Transition.TRANSITION_DEACTIVATE}
    cli = node.create_client(ChangeState, "damping/change_state")

    def step(label, timeout_s=30.0):
        if not spin_until(ex, lambda: cli.service_is_ready() or bool(dead()), timeout_s) \
                or dead():
            return False
        fut = cli.call_async(ChangeState.Request(transition=Transition(id=ids[label])))
        if not spin_until(ex, lambda: fut.done() or bool(dead()), timeout_s) or not fut.done():
            return False
        try:
            res = spin_until_future(ex, fut, 0.1)
        except TimeoutError:
            return False
        return res is not None and bool(res.success)
    return step


def _drive_lifecycle(a, mon, step, labels, dead=None):
    """Run the damping node's transitions ``labels`` in order (``step(label) -> bool``),
    stopping at the first refused one; recorded in ``mon.lifecycle``. Returns the end
    reason (a process that ended, named by ``dead()``, or the refusal) or None."""
    for label in labels:
        ok = step(label)
        mon.lifecycle[label] = ok
        _log(a, f"damping node {label}: {'ok' if ok else 'FAILED'}")
        if not ok:
            gone = dead() if dead is not None else ""
            return f"process ended early: {gone}" if gone else \
                f"damping node refused {label} (see its log)"
    return None


def _recorder_counts_from(mon):
    """Per-topic counts from the recorder's diagnostics (``count <topic>`` values)."""
    def counts():
        for name, (values, _msg) in mon.diag.items():
            if name.rstrip("/").endswith("recorder"):
                return {k[len("count "):]: v for k, v in values.items() if k.startswith("count ")}
        return {}
    return counts


def _run_processes(a, plan, info, out_dir, stop, timeout_s):
    from quad_msgs_tools.ros_testing import ProcessGroup
    import rclpy
    from quad_msgs_tools.node_runtime import init_context

    domain = a.domain_id if a.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0"))
    procs = ProcessGroup(domain, log_dir=str(Path(out_dir) / "logs"))
    ctx = rclpy.Context()
    init_context(args=[], domain_id=domain, context=ctx)
    ex = make_executor(a.executor, context=ctx)
    mon = _Monitor(ctx, a, info)
    ex.add_node(mon.node)
    codes = {}
    try:
        # Listeners first, the simulator last: it waits for them anyway.
        for spec in sorted(plan, key=lambda s: s.name == "sim"):
            procs.start(spec.name, spec.module, ros_args=spec.ros_args,
                        nice=a.observer_nice if spec.name in OBSERVERS else 0)
            _log(a, f"started {spec.name} (pid {procs.procs[spec.name].pid})")

        def dead():
            gone = [n for n, p in procs.procs.items() if p.poll() is not None
                    and not (n == "sim" and p.returncode == 0)]
            return ", ".join(f"{n} (exit {procs.procs[n].returncode})" for n in gone)
        def sim_done():
            p = procs.procs["sim"]
            return p.poll() is not None and p.returncode == 0
        step = _lifecycle_service(ex, mon.node, dead=dead)
        t0 = time.monotonic()
        reason = _drive_lifecycle(a, mon, step, ("configure", "activate"), dead=dead) or \
            _wait_run(a, ex, mon, stop, timeout_s, alive=dead, sim_done=sim_done)
        wall = time.monotonic() - t0
        if reason == "complete":
            _quiet_after_lockstep(a, _remote_param_setter(ex, mon.node))
            rec = procs.procs.get("recorder")
            mon.recording = _wait_recorder(a, ex, mon, info, _recorder_counts_from(mon),
                                           failed=lambda: rec is not None and rec.poll() is not None)
        mon.cpu_s = procs.cpu_seconds()    # before the stop: what each node cost the run
        if procs.procs["damping"].poll() is None:
            _drive_lifecycle(a, mon, lambda label: step(label, 5.0), ("deactivate",))
        procs.wait("sim", 5.0)
        codes = procs.stop()
    finally:
        if procs.alive():
            codes = procs.stop()
        logs = {n: procs.output(n)[-2000:] for n in procs.procs}
        shutdown_context(ex, [mon.node], ctx)
    return mon, reason, wall, codes, logs


class _ObserverThread:
    """The observers' own executor, spun in a thread of its own (``--single-process``,
    realtime):
    the control path (simulator -> damping node) is served by the main executor and does
    not queue behind the supervisor's and the recorder's callbacks."""

    def __init__(self, executor):
        import threading
        self.executor = executor
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="observers", daemon=True)

    def _run(self):
        while not self._stop.is_set():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception as exc:  # noqa: BLE001 -- teardown races end the thread
                if not self._stop.is_set():
                    print(f"[bringup] observer executor stopped: {exc}", file=sys.stderr)
                return

    def start(self):
        self._thread.start()

    def stop(self):
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)


def _run_single(a, plan, info, out_dir, stop, timeout_s):
    import rclpy
    from quad_msgs_tools.node_runtime import init_context
    from quad_plant_sim.sim_node import SimNode
    from rclpy.lifecycle import TransitionCallbackReturn
    from quad_damping.nodes.damping_node import DampingNode
    from quad_damping.nodes.supervisor_node import SupervisorNode

    domain = a.domain_id if a.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0"))
    ctx = rclpy.Context()
    init_context(args=[], domain_id=domain, context=ctx)
    ex = make_executor(a.executor, context=ctx)
    # Realtime: the observers on their own executor and thread, so that the control path
    # does not queue behind them. Lockstep keeps one executor: there the supervisor's
    # commands must land within an evaluation period of the sample that caused them
    # (test/test_review_settling.py), and a second thread let the loop run ~1 s of
    # simulated time ahead of them (and starved the recorder: 8518 of 33280 samples).
    observers = (_ObserverThread(make_executor(a.executor, context=ctx))
                 if a.mode == "realtime" else None)
    classes = {"sim": SimNode, "damping": DampingNode, "supervisor": SupervisorNode}
    nodes = {}
    try:
        for spec in sorted(plan, key=lambda s: s.name == "sim"):
            cli = ["--ros-args", *spec.ros_args]
            if spec.name == "recorder":
                from quad_msgs_tools.recorder_node import RecorderNode
                nodes[spec.name] = RecorderNode(context=ctx, cli_args=cli)
            else:
                nodes[spec.name] = classes[spec.name](context=ctx, cli_args=cli)
            (observers.executor if observers and spec.name in OBSERVERS else ex).add_node(
                nodes[spec.name])
            _log(a, f"created {spec.name} in-process")
        mon = _Monitor(ctx, a, info)
        ex.add_node(mon.node)
        if observers:
            observers.start()
        t0 = time.monotonic()
        damping = nodes["damping"]
        trigger = {"configure": damping.trigger_configure, "activate": damping.trigger_activate,
                   "deactivate": damping.trigger_deactivate}
        step = lambda label: trigger[label]() == TransitionCallbackReturn.SUCCESS  # noqa: E731
        # an in-process recorder that stopped on a write error is a dead process
        reason = _drive_lifecycle(a, mon, step, ("configure", "activate")) or \
            _wait_run(a, ex, mon, stop, timeout_s, sim_done=lambda: nodes["sim"].done,
                      alive=lambda: _recorder_failure(nodes.get("recorder")))
        wall = time.monotonic() - t0
        if reason == "complete":
            _quiet_after_lockstep(a, _local_param_setter(damping))
        if reason == "complete" and "recorder" in nodes:
            mon.recording = _wait_recorder(a, ex, mon, info, lambda: nodes["recorder"].counts,
                                           failed=lambda: nodes["recorder"].finished)
        if damping.lifecycle_state == "active":
            _drive_lifecycle(a, mon, step, ("deactivate",))
        if observers:
            observers.stop()       # the hooks below run with nothing spinning the observers
        for name, n in nodes.items():
            hook = getattr(n, "on_shutdown", None)
            if hook is not None:
                try:
                    hook()
                except Exception as exc:  # noqa: BLE001 -- report, keep stopping
                    print(f"[bringup] {name}: shutdown hook failed: {exc}", file=sys.stderr)
        spin_until(ex, lambda: False, 0.3)
    finally:
        if observers:
            observers.stop()
            for name in OBSERVERS:
                if name in nodes:
                    try:
                        observers.executor.remove_node(nodes[name])
                    except Exception:  # noqa: BLE001 -- teardown, best effort
                        pass
            try:
                observers.executor.shutdown()
            except Exception:  # noqa: BLE001
                pass
        shutdown_context(ex, list(nodes.values())[::-1], ctx)
    codes = {name: 0 for name in nodes}
    if "recorder" in nodes:
        codes["recorder"] = nodes["recorder"].exit_code     # what quad-record would exit with
    return mon, reason, wall, codes, {}


def _recorder_failure(node):
    """What stopped an in-process recorder (``''`` while it records), for the run monitor."""
    if node is None or not getattr(node, "finished", False):
        return ""
    return f"recorder (exit {node.exit_code}: {node.write_error})"


def main(args=None):
    """Console entry ``quad-bringup``. Returns 0 when the scenario ran to its end."""
    a = parse_args(sys.argv[1:] if args is None else args)
    import importlib.util
    if not a.no_bag and importlib.util.find_spec(NODES["recorder"][0]) is None:
        print(f"[bringup] WARNING: {NODES['recorder'][0]} is not installed; running "
              "without a bag", file=sys.stderr)
        a.no_bag = True
    out_dir = Path(a.out) if a.out else _default_out_dir()
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        plan, info = build_plan(a, out_dir)
    except (ParamsFileError, BundleError) as exc:
        print(f"[bringup] {exc}", file=sys.stderr)
        return 2
    if a.domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(a.domain_id)
    stop = StopFlag()
    install_signal_handlers(stop)
    # Lockstep runs much faster than real time; realtime takes the duration itself.
    # (lockstep: allow for as little as 100 steps/s on a loaded machine)
    timeout_s = a.timeout or (120.0 + (a.duration * 1.5 if a.mode == "realtime"
                                       else a.duration * info["rate_hz"] / 100.0))
    _log(a, f"output in {out_dir}")
    runner = _run_single if a.single_process else _run_processes
    mon, reason, wall, codes, logs = runner(a, plan, info, out_dir, stop, timeout_s)
    s = summarize(a, info, mon, reason, wall, codes, logs)
    with open(out_dir / "summary.json", "w") as f:
        json.dump(s, f, indent=2, default=str)
    print_summary(s, out_dir)
    return 0 if s["ok"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
