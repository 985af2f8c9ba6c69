"""``quad-bringup``: start the suite, run a scenario, stop it cleanly, print a summary.

Starts the simulator, the damping node, the supervisor and the recorder -- as separate
processes (default) or, with ``--single-process``, as node objects on one
EventsExecutor in this process (the ROS 2 composition idea) -- with parameters from
``config/suite_params.yaml`` plus the command line; drives the scenario (law switches
through the damping node's parameter service at set simulated times); waits for the
simulator to finish ``--duration`` simulated seconds; stops every process (SIGINT, then
SIGTERM, then SIGKILL); prints and writes a summary.

With no arguments it runs the default scenario of the README: lockstep at 256 Hz for
160 simulated seconds, ground motion and sensor noise, a kick of the top mass at 5 s,
the supervisor going SAFE -> DAMPING -> DAMPED, a law switch at 80 s, a bag and a JSON
summary in ``out/bringup-<UTC timestamp>/``.
"""

import argparse
import json
import math
import os
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

import yaml

from quad_msgs_tools.conventions import DEFAULT_NAMESPACE, TOPICS
from quad_msgs_tools.node_runtime import (EXECUTOR_KINDS, StopFlag, event_qos,
                                          install_signal_handlers, make_executor,
                                          shutdown_context, spin_until)
from quad_msgs_tools.paths import config_path
from quad_plant_sim.scenario import parse_kick, parse_switch

__all__ = ["main", "parse_args", "build_plan", "NodeSpec"]

#: The suite's nodes: name -> (module run with ``python -m``, console script).
NODES = {
    "sim": ("quad_plant_sim.sim_node", "quad-sim"),
    "damping": ("quad_damping.nodes.damping_node", "quad-damping"),
    "supervisor": ("quad_damping.nodes.supervisor_node", "quad-supervisor"),
    "recorder": ("quad_msgs_tools.recorder_node", "quad-record"),
}

#: The default scenario's kicks [s : DOF : N s]. The first, during DAMPING, is what the
#: supervisor settles before it goes DAMPED. The second comes once the 80 s switch to
#: hybrid has finished its pre-roll and cross-fade (2 x 5 s ramp) plus 5 s, and is large
#: enough (0.1 N s, test-mass peak ~2e-4 m) for its 2 % tail to stand above the measured
#: ground motion, so `quad-review` can measure its settling and compare it with the
#: design study (test/test_review_settling.py).
DEFAULT_KICKS = ["5:L:1e-3", "95:L:0.1"]
DEFAULT_SWITCHES = ["80:hybrid"]


class NodeSpec:
    """One node to start: name, module, and its ``--ros-args`` list."""

    def __init__(self, name, module, ros_args):
        self.name, self.module, self.ros_args = name, module, list(ros_args)

    def __repr__(self):
        return f"NodeSpec({self.name!r}, {self.module!r}, {self.ros_args!r})"


# ---------------------------------------------------------------------- arguments

def _ros_value(v):
    """A value as ``-p name:=value`` text (YAML syntax, as rcl parses it)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_ros_value(x) if not isinstance(x, str) else f"'{x}'"
                              for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def parse_args(argv=None):
    """Parse the command line (``argparse``); raises ``SystemExit`` on bad input.

    Scenario strings are validated here so that a typo fails before anything starts.
    """
    ap = argparse.ArgumentParser(
        prog="quad-bringup",
        description="Run the quad damping suite (simulator, damping node, supervisor, "
                    "recorder) through a scenario and print a summary.")
    ap.add_argument("--duration", type=float, default=160.0,
                    help="simulated seconds to run (default 160)")
    ap.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    ap.add_argument("--rate", type=float, default=None,
                    help="sample rate [Hz] (default: suite_params.yaml, 256)")
    ap.add_argument("--law", default=None, help="initial control law (default: suite_params.yaml)")
    ap.add_argument("--switch-at", action="append", default=None, metavar="T:LAW",
                    help=f"switch the law at simulated time T (repeatable; default "
                         f"{' '.join(DEFAULT_SWITCHES)}; 'none' for no switch)")
    ap.add_argument("--kick", action="append", default=None, metavar="T:DOF:SIZE[:KIND]",
                    help=f"kick the top mass (N s or N; repeatable; default "
                         f"{' '.join(DEFAULT_KICKS)}; 'none' for no kick)")
    ap.add_argument("--bag", default=None, metavar="DIR",
                    help="bag directory (default out/bringup-<timestamp>/bag)")
    ap.add_argument("--no-bag", action="store_true", help="do not start the recorder")
    ap.add_argument("--no-supervisor", action="store_true",
                    help="do not start the supervisor (the damping node runs as configured)")
    ap.add_argument("--out", default=None, metavar="DIR",
                    help="output directory (default out/bringup-<timestamp>)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    ap.add_argument("--clock-topic", default=TOPICS["clock"],
                    help="topic of the simulated clock (default /clock; give each "
                         "suspension its own to run several lockstep suites at once)")
    ap.add_argument("--params", default=None, help="parameter file (default config/suite_params.yaml)")
    ap.add_argument("--single-process", action="store_true",
                    help="all nodes in this process on one executor")
    ap.add_argument("--executor", choices=EXECUTOR_KINDS, default="events")
    ap.add_argument("--timeout", type=float, default=None,
                    help="wall-clock limit [s] (default: generous, from the duration)")
    ap.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID for all nodes")
    ap.add_argument("--quiet", action="store_true", help="print only the summary")
    a = ap.parse_args(argv)

    def fail(msg):
        ap.error(msg)

    if not (math.isfinite(a.duration) and a.duration > 0):
        fail(f"--duration must be > 0 s, got {a.duration}")
    if a.rate is not None and not (math.isfinite(a.rate) and a.rate > 0):
        fail(f"--rate must be > 0 Hz, got {a.rate}")
    if not a.namespace.startswith("/") or a.namespace.endswith("/") and a.namespace != "/":
        fail(f"--namespace must be absolute without a trailing '/', got {a.namespace!r}")
    kicks = DEFAULT_KICKS if a.kick is None else [k for k in a.kick if k != "none"]
    switches = DEFAULT_SWITCHES if a.switch_at is None else [s for s in a.switch_at
                                                             if s != "none"]
    try:
        a.kicks = [parse_kick(k) for k in kicks]
        a.switches = sorted((parse_switch(s) for s in switches), key=lambda x: x[0])
    except ValueError as exc:
        fail(str(exc))
    from quad_damping.control.registry import law_names
    LAW_NAMES = law_names()
    for _, law in a.switches:
        if law not in LAW_NAMES:
            fail(f"unknown law {law!r} in --switch-at; expected one of {LAW_NAMES}")
    if a.law is not None and a.law not in LAW_NAMES:
        fail(f"unknown --law {a.law!r}; expected one of {LAW_NAMES}")
    for k in a.kicks:
        if k.t >= a.duration:
            fail(f"kick at {k.t} s is not inside --duration {a.duration} s")
    for t, _ in a.switches:
        if t >= a.duration:
            fail(f"switch at {t} s is not inside --duration {a.duration} s")
    return a


def _load_params(path):
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    out = {}
    for key, section in data.items():
        name = key.split("/")[-1]
        if not isinstance(section, dict) or "ros__parameters" not in section:
            raise ValueError(f"{path}: section {key!r} has no ros__parameters")
        out[name] = dict(section["ros__parameters"] or {})
    return out


def build_plan(a, out_dir):
    """The nodes to start and their arguments, from parsed arguments.

    Returns
    -------
    plan : list of NodeSpec
    info : dict
        Resolved settings (rate, paths, law, ...) for the summary.
    """
    params_file = Path(a.params) if a.params else config_path("suite_params.yaml")
    file_params = _load_params(params_file)
    rate = a.rate or float(file_params.get("sim", {}).get("sample_rate_hz", 256.0))
    bag = None if a.no_bag else str(Path(a.bag) if a.bag else Path(out_dir) / "bag")
    summary_path = str(Path(out_dir) / "supervisor_summary.json")
    sim_summary = str(Path(out_dir) / "sim_summary.json")
    law = a.law or file_params.get("damping", {}).get("control_law", "simple")
    lockstep = a.mode == "lockstep"
    common = ["-r", f"__ns:={a.namespace}", "--params-file", str(params_file)]
    if a.clock_topic != TOPICS["clock"]:
        common += ["-r", f"/clock:={a.clock_topic}"]
    sim_time = ["-p", f"use_sim_time:={_ros_value(lockstep)}"]
    n_listeners = 1 + (0 if a.no_supervisor else 1) + (0 if a.no_bag else 1)
    # events readers: bring-up's monitor, the supervisor, the recorder
    n_event_readers = 1 + (0 if a.no_supervisor else 1) + (0 if a.no_bag else 1)
    p = lambda name, v: ["-p", f"{name}:={_ros_value(v)}"]  # noqa: E731
    plan = [
        NodeSpec("sim", NODES["sim"][0], common + ["-r", "__node:=sim"]
                 + p("sample_rate_hz", rate) + p("mode", a.mode) + p("seed", a.seed)
                 + p("duration_s", a.duration) + p("exit_when_done", True)
                 + p("wait_for_subscribers", n_listeners)
                 + p("wait_for_event_readers", n_event_readers)
                 + p("summary_path", sim_summary)
                 + (p("kicks", [f"{k.t!r}:{k.dof}:{k.size!r}:{k.kind}" for k in a.kicks])
                    if a.kicks else [])),
        NodeSpec("damping", NODES["damping"][0], common + ["-r", "__node:=damping"]
                 + sim_time + p("sample_rate_hz", rate) + p("control_law", law)
                 + ([] if a.no_supervisor else p("damping_enabled", False))),
    ]
    if not a.no_supervisor:
        plan.append(NodeSpec("supervisor", NODES["supervisor"][0],
                             common + ["-r", "__node:=supervisor"] + sim_time
                             + p("fs", rate) + p("summary_path", summary_path)))
    if bag:
        plan.append(NodeSpec("recorder", NODES["recorder"][0],
                             common + ["-r", "__node:=recorder"] + sim_time
                             + p("bag_path", bag) + p("namespace", a.namespace)))
    info = {"rate_hz": rate, "mode": a.mode, "law": law, "bag": bag,
            "params_file": str(params_file), "namespace": a.namespace,
            "supervisor_summary": None if a.no_supervisor else summary_path,
            "sim_summary": sim_summary,
            "duration_s": a.duration, "seed": a.seed,
            "kicks": [k.to_event() for k in a.kicks],
            "switches": [{"t": t, "law": law_} for t, law_ in a.switches],
            "single_process": a.single_process, "executor": a.executor}
    return plan, info


# ------------------------------------------------------------------ the monitor

class _Monitor:
    """Bring-up's own node: watches the run, performs the scheduled law switches."""

    def __init__(self, context, a, info):
        from rclpy.node import Node
        from rclpy.parameter_client import AsyncParameterClient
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
        self._pending = list(a.switches)
        self._inflight = None
        self.client = AsyncParameterClient(self.node, "damping")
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

    def _on_metrics(self, msg):
        try:
            self.metrics = json.loads(msg.data)
        except ValueError:
            pass

    def _on_diag(self, msg):
        for st in msg.status:
            if st.hardware_id == self.a.namespace:
                self.diag[st.name] = ({kv.key: kv.value for kv in st.values}, st.message)

    def _tick(self):
        if self.a.mode == "realtime" and self.run_start_wall is not None \
                and self.run_complete is None:
            self.t_sim = time.monotonic() - self.run_start_wall
        if self._inflight is not None:
            fut, t, law, sent = self._inflight
            if fut.done():
                res = fut.result()
                ok = res is not None and all(r.successful for r in res.results)
                reason = "" if ok else "; ".join(r.reason for r in res.results)
                self.switch_results.append({"t_planned": t, "t_applied": self.t_sim,
                                            "law": law, "ok": ok, "reason": reason})
                self._inflight = None
            elif time.monotonic() - sent > 10.0:
                self.switch_results.append({"t_planned": t, "law": law, "ok": False,
                                            "reason": "no answer in 10 s"})
                self._inflight = None
            return
        if self._pending and self.t_sim >= self._pending[0][0] and self.run_complete is None:
            from rclpy.parameter import Parameter
            t, law = self._pending.pop(0)
            if not self.client.services_are_ready():
                self.client.wait_for_services(timeout_sec=0.5)
            fut = self.client.set_parameters([Parameter("control_law", value=law)])
            self._inflight = (fut, t, law, time.monotonic())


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
            procs.start(spec.name, spec.module, ros_args=spec.ros_args)
            _log(a, f"started {spec.name} (pid {procs.procs[spec.name].pid})")

        def dead():
            gone = [n for n, p in procs.procs.items() if p.poll() is not None
                    and not (n == "sim" and p.returncode == 0)]
            return ", ".join(f"{n} (exit {procs.procs[n].returncode})" for n in gone)
        def sim_done():
            p = procs.procs["sim"]
            return p.poll() is not None and p.returncode == 0
        t0 = time.monotonic()
        reason = _wait_run(a, ex, mon, stop, timeout_s, alive=dead, sim_done=sim_done)
        wall = time.monotonic() - t0
        procs.wait("sim", 5.0)
        codes = procs.stop()
    finally:
        if procs.alive():
            codes = procs.stop()
        logs = {n: procs.output(n)[-2000:] for n in procs.procs}
        shutdown_context(ex, [mon.node], ctx)
    return mon, reason, wall, codes, logs


def _run_single(a, plan, info, out_dir, stop, timeout_s):
    import rclpy
    from quad_msgs_tools.node_runtime import init_context
    from quad_plant_sim.sim_node import SimNode
    from quad_damping.nodes.damping_node import DampingNode
    from quad_damping.nodes.supervisor_node import SupervisorNode

    domain = a.domain_id if a.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0"))
    ctx = rclpy.Context()
    init_context(args=[], domain_id=domain, context=ctx)
    ex = make_executor(a.executor, context=ctx)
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
            ex.add_node(nodes[spec.name])
            _log(a, f"created {spec.name} in-process")
        mon = _Monitor(ctx, a, info)
        ex.add_node(mon.node)
        t0 = time.monotonic()
        reason = _wait_run(a, ex, mon, stop, timeout_s, sim_done=lambda: nodes["sim"].done)
        wall = time.monotonic() - t0
        for name, n in nodes.items():
            hook = getattr(n, "on_shutdown", None)
            if hook is not None:
                try:
                    hook()
                except Exception as exc:  # noqa: BLE001 -- report, keep stopping
                    print(f"[bringup] {name}: shutdown hook failed: {exc}", file=sys.stderr)
        spin_until(ex, lambda: False, 0.3)
    finally:
        shutdown_context(ex, list(nodes.values())[::-1], ctx)
    codes = {name: 0 for name in nodes}
    return mon, reason, wall, codes, {}


def _read_json(path):
    """The JSON object in ``path``, or None when there is none (or it does not parse)."""
    if not path or not os.path.isfile(path):
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def _summary(a, info, mon, reason, wall, codes, logs):
    sup = _read_json(info.get("supervisor_summary")) or mon.metrics
    sim_diag = mon.diag.get("sim", ({}, ""))[0]
    rc = mon.run_complete or _read_json(info.get("sim_summary")) or {}
    samples = rc.get("samples", int(float(sim_diag.get("cycles", 0) or 0)))
    states = [s for _, s in mon.states]
    # collapse repeats (transient-local re-deliveries)
    seq = [s for i, s in enumerate(states) if i == 0 or s != states[i - 1]]
    out = {
        "ok": reason == "complete" and all(c == 0 for c in codes.values())
              and all(r["ok"] for r in mon.switch_results),
        "end_reason": reason, "wall_time_s": wall, "samples": samples,
        "steps_per_s": samples / wall if wall > 0 else None,
        "missed_cycles": rc.get("missed_cycles", sim_diag.get("missed_cycles")),
        "exit_codes": codes, "states": seq, "law_switches": mon.switch_results,
        "kicks": [e for e in mon.events if e.get("type") == "kick"],
        "supervisor": sup, **info,
    }
    if not out["ok"] and logs:
        out["process_log_tails"] = logs
    return out


def _print_summary(s, out_dir):
    p = lambda *x: print(*x, flush=True)  # noqa: E731
    p("")
    p("=" * 72)
    p(f"quad-bringup summary ({s['namespace']}, {s['mode']}, {s['rate_hz']:g} Hz, "
      f"{'single process' if s['single_process'] else 'separate processes'})")
    p("-" * 72)
    p(f"result            : {'OK' if s['ok'] else 'FAILED'} ({s['end_reason']})")
    p(f"simulated         : {s['samples']} samples = {s['samples'] / s['rate_hz']:.1f} s in "
      f"{s['wall_time_s']:.1f} s wall ({s['steps_per_s'] or 0:.0f} steps/s)")
    p(f"missed cycles     : {s['missed_cycles']}")
    p(f"supervisor states : {' -> '.join(s['states']) or '(none seen)'}")
    for k in s["kicks"]:
        p(f"kick              : t={k['t']:.2f} s {k['dof']} {k['size']:g} ({k['kind']})")
    for r in s["law_switches"]:
        at = f"applied at t={r['t_applied']:.2f} s" if r.get("t_applied") is not None else ""
        p(f"law switch        : -> {r['law']} planned t={r['t_planned']:g} s {at} "
          f"{'ok' if r['ok'] else 'FAILED: ' + r['reason']}")
    sup = s.get("supervisor")
    if sup:
        tis = sup.get("time_in_state_s", {})
        p("time in state     : " + ", ".join(f"{k} {v:.1f} s" for k, v in tis.items() if v))
        for d in sup.get("disturbances", []):
            st = d.get("settle_time_s")
            p(f"settling          : kick at {d['t']:.2f} s settled in "
              + (f"{st:.1f} s" if st is not None else "(not settled)"))
        p(f"trips             : {sup.get('n_trips', 0)}")
        tr = sup.get("truth_rms") or {}
        l3 = {k: v for k, v in tr.items() if k.startswith("L3.")}
        if l3:
            p("test-mass rms     : " + ", ".join(f"{k[3:]} {v:.2e}" for k, v in l3.items())
              + "  [m, rad]")
    p(f"bag               : {s['bag'] or '(none)'}")
    p(f"summary JSON      : {Path(out_dir) / 'summary.json'}")
    if s.get("supervisor_summary"):
        p(f"supervisor JSON   : {s['supervisor_summary']}")
    if not s["ok"] and s.get("process_log_tails"):
        for name, text in s["process_log_tails"].items():
            p(f"--- last output of {name} ---")
            p(text.strip()[-1500:])
    p("=" * 72)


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
    plan, info = build_plan(a, out_dir)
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
    s = _summary(a, info, mon, reason, wall, codes, logs)
    with open(out_dir / "summary.json", "w") as f:
        json.dump(s, f, indent=2, default=str)
    _print_summary(s, out_dir)
    return 0 if s["ok"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
