#!/usr/bin/env python3
"""ROS benchmark of the suite: the bare stack's limit, then the suite's closed loop.

All in one run, so the ratios hold on a noisy machine:

1. Bare ping-pong (nothing computed): a pinger publishes a 6-channel JointState, a
   ponger answers with a WrenchStamped of the same stamp; same executor
   (EventsExecutor in a spin_once loop) and QoS (``sample_qos``) as the suite.
   Lockstep: the next ping leaves when the pong is back -> round trips per second.
   Realtime: a timer at the rate; a cycle misses when its pong is not back before the
   next tick.
2. The suite's closed loop: the simulator node (real PlantSimulator) and the damping node
   (real law, ``--law``), in lockstep -> steps per second and the ratio to (1) (the
   median over the rounds of each round's suite run over that round's bare run);
   in realtime at 256, 512, 1024, 2048 Hz -> osem-to-drive latency p50/p99 and the
   fraction of cycles whose drive missed the next sample.

Both across processes (the peer in a child process) and in one process (both nodes on one
executor). Also, in the same run: the bare ping-pong with the suite's message path
(serialized templates, ``raw=True`` subscriptions), the suite with its telemetry
(``truth``, ``damping/wrench``) decimated, and the platform's own timing floor without
ROS (a sleep loop at each rate: wake-ups later than one period; a busy loop: stretches
of lost CPU), which bounds what any realtime tick can achieve on the machine. Misses
are split into clock ticks the thread woke up too late for and replies that were not
back before the next tick. Prints a table and writes ``bench/results/ros.json``.

Usage: ``.venv/bin/python bench/bench_ros.py [--quick] [--law simple]``
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PARAMS = HERE.parent / "config" / "suite_params.yaml"
RATES = (256, 512, 1024, 2048)


# ------------------------------------------------------------------ bare stack

def _ponger_node(ctx, ns, raw=False):
    """Answer each ping with a WrenchStamped of its stamp (``raw``: as the suite's nodes
    do it, serialized templates and ``raw=True`` subscriptions)."""
    import struct
    from geometry_msgs.msg import WrenchStamped
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from quad_msgs_tools import messages as qm
    from quad_msgs_tools.node_runtime import sample_qos
    node = Node("ponger", namespace=ns, context=ctx)
    pub = node.create_publisher(WrenchStamped, "pong", sample_qos())
    msg = WrenchStamped()
    writer = qm.SampleWriter.wrench()
    zeros = np.zeros(6)

    def cb(ping):
        msg.header.stamp = ping.header.stamp
        pub.publish(msg)

    def cb_raw(data):
        sec, nsec = struct.unpack_from("<iI", data, 4)
        pub.publish(writer.encode(sec * 1_000_000_000 + nsec, zeros))
    node.create_subscription(JointState, "ping", cb_raw if raw else cb, sample_qos(), raw=raw)
    return node


class _Pinger:
    def __init__(self, ctx, ns, n_lockstep, name="pinger", raw=False):
        from geometry_msgs.msg import WrenchStamped
        from rclpy.node import Node
        from sensor_msgs.msg import JointState
        from quad_msgs_tools.conventions import OSEM_NAMES
        from quad_msgs_tools.node_runtime import sample_qos
        self.node = Node(name, namespace=ns, context=ctx)
        from quad_msgs_tools import messages as qm
        self.raw = raw
        self.pub = self.node.create_publisher(JointState, "ping", sample_qos())
        self.node.create_subscription(WrenchStamped, "pong", self._on_pong, sample_qos(),
                                      raw=raw)
        self.msg = JointState()
        self.msg.name = list(OSEM_NAMES)
        self.msg.position = [0.0] * 6
        self.writer = qm.SampleWriter.jointstate(OSEM_NAMES, "position")
        self.zeros = np.zeros(6)
        self.late_ticks = 0
        self.k = 0
        self.n = n_lockstep
        self.mode = None
        self.done = False
        self.t_sent = 0.0
        self.replied = True
        self.missed = 0
        self.lat = []
        import contextlib
        self.lock = contextlib.nullcontext()

    def _send(self):
        if self.raw:
            data = self.writer.encode(self.k, self.zeros)
        else:
            self.msg.header.stamp.sec, self.msg.header.stamp.nanosec = divmod(self.k, 10**9)
            data = self.msg
        self.replied = False
        self.t_sent = time.perf_counter()
        self.pub.publish(data)

    def _on_pong(self, m):
        with self.lock:
            self._pong(m)

    def _pong(self, m):
        if self.raw:
            import struct
            sec, nsec = struct.unpack_from("<iI", m, 4)
        else:
            sec, nsec = m.header.stamp.sec, m.header.stamp.nanosec
        if nsec + sec * 10**9 != self.k or self.replied:
            return
        self.replied = True
        self.lat.append(time.perf_counter() - self.t_sent)
        if self.mode == "lockstep":
            self.k += 1
            if self.k >= self.n:
                self.done = True
            else:
                self._send()

    def start_lockstep(self):
        self.mode = "lockstep"
        self._send()

    def start_realtime(self, rate, n):
        """Ping at ``rate`` from the suite's wall-clock thread (the simulator's clock)."""
        import threading
        from quad_msgs_tools.node_runtime import PeriodicThread
        self.mode = "realtime"
        self.n = n
        self.lock = threading.Lock()
        self.thread = PeriodicThread(1.0 / rate, self._tick, self.lock)
        with self.lock:
            self._send()
        self.thread.start()

    def _tick(self, late):
        if self.done:
            return False
        if not self.replied:
            self.missed += 1
        late = min(late, self.n - self.k - 1)   # periods past the run's end do not count
        self.missed += late                       # (as in the simulator's thread clock)
        self.late_ticks += late
        self.k += 1 + late
        if self.k >= self.n:
            self.done = True
            return False
        self._send()
        return True


def _child(role, ns, domain, extra):
    """Run a peer in this (child) process until SIGINT."""
    from quad_msgs_tools.node_runtime import run_nodes_main
    if role in ("ponger", "ponger_raw"):
        return run_nodes_main(lambda ctx: _ponger_node(ctx, ns, raw=role == "ponger_raw"),
                              args=["bench"])
    raise SystemExit(f"unknown role {role}")


def _spawn(args, domain):
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc):
    import signal
    for sig, wait in ((signal.SIGINT, 5), (signal.SIGTERM, 3), (signal.SIGKILL, 3)):
        if proc.poll() is not None:
            break
        proc.send_signal(sig)
        try:
            proc.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            pass
    return proc.returncode


def _harness(domain):
    from quad_msgs_tools.ros_testing import RosHarness
    return RosHarness(domain_id=domain)


def bare(setup, domain, n_lockstep, rt_seconds, rates, raw=False):
    """Bare ping-pong figures for one setup ('processes' or 'single').

    ``raw``: both peers use the suite's message path (serialized templates, raw
    subscriptions) instead of message objects.
    """
    out = {"message_path": "serialized templates, raw subscriptions" if raw
           else "message objects"}
    ns = "/bench_bare_raw" if raw else "/bench_bare"
    proc = None
    with _harness(domain) as h:
        if setup == "processes":
            proc = _spawn([__file__, "--child", "ponger_raw" if raw else "ponger", "--ns", ns],
                          domain)
        else:
            h.add(_ponger_node(h.context, ns, raw=raw))
        try:
            p = _Pinger(h.context, ns, n_lockstep, raw=raw)
            h.add(p.node)
            if not h.spin_until(lambda: p.pub.get_subscription_count() > 0
                                and p.node.count_publishers(f"{ns}/pong") > 0, 30):
                raise RuntimeError("bare: peer not discovered")
            h.spin_for(0.5)
            if n_lockstep:
                t0 = time.perf_counter()
                p.start_lockstep()
                h.spin_until(lambda: p.done, 120)
                wall = time.perf_counter() - t0
                out["lockstep_steps_per_s"] = p.k / wall
                out["lockstep_rtt_p50_s"] = float(np.percentile(p.lat, 50))
                out["lockstep_rtt_p99_s"] = float(np.percentile(p.lat, 99))
            out["realtime"] = {}
            for rate in rates:
                # a fresh pinger per rate on the same topics, the same peer
                h.executor.remove_node(p.node)
                h.nodes.remove(p.node)
                p.node.destroy_node()
                p = _Pinger(h.context, ns, 0, name=f"pinger_{rate}", raw=raw)
                h.add(p.node)
                # both directions matched: a pong sent before the new pinger's
                # subscription is matched would be lost and counted as a miss
                h.spin_until(lambda: p.pub.get_subscription_count() > 0
                             and p.node.count_publishers(f"{ns}/pong") > 0, 10)
                h.spin_for(0.3)
                n = int(rate * rt_seconds)
                p.start_realtime(rate, n)
                h.spin_until(lambda: p.done, rt_seconds * 3 + 10)
                lat = np.asarray(p.lat)
                out["realtime"][str(rate)] = {
                    "cycles": p.k, "missed": p.missed,
                    "missed_fraction": p.missed / max(p.k, 1),
                    "late_ticks": p.late_ticks,
                    "late_tick_fraction": p.late_ticks / max(p.k, 1),
                    "latency_p50_s": float(np.percentile(lat, 50)) if lat.size else None,
                    "latency_p99_s": float(np.percentile(lat, 99)) if lat.size else None}
        finally:
            if proc is not None:
                _stop(proc)
    return out


# ----------------------------------------------------------- the platform floor

def platform_floor(rates, seconds):
    """Timing of the machine itself, no ROS: what any wall-clock tick can achieve here.

    A sleep loop on a drift-free grid at each rate (as ``PeriodicThread`` sleeps): the
    fraction of wake-ups later than one period (such a tick is lost however fast the
    stack is), and a busy loop: how often and how long the process does not run at all
    (gaps between consecutive clock reads > 0.2 ms: host or kernel preemption).
    """
    out = {"sleep_loop": {}}
    for rate in rates:
        period = 1.0 / rate
        n = int(rate * seconds)
        t0 = time.perf_counter()
        late = np.empty(n)
        for k in range(1, n + 1):
            deadline = t0 + k * period
            now = time.perf_counter()
            if deadline > now:
                time.sleep(deadline - now)
            late[k - 1] = time.perf_counter() - deadline
        out["sleep_loop"][str(rate)] = {
            "wakeups": n, "later_than_period_fraction": float(np.mean(late > period)),
            "late_p50_s": float(np.percentile(late, 50)),
            "late_p99_s": float(np.percentile(late, 99)), "late_max_s": float(late.max())}
    gaps = []
    t_end = time.perf_counter() + seconds
    last = time.perf_counter()
    while last < t_end:
        now = time.perf_counter()
        if now - last > 2e-4:
            gaps.append(now - last)
        last = now
    g = np.asarray(gaps)
    out["busy_loop"] = {"seconds": seconds, "gaps_over_1ms_per_s": float(np.sum(g > 1e-3) / seconds),
                        "gaps_over_2ms_per_s": float(np.sum(g > 2e-3) / seconds),
                        "lost_fraction": float(g.sum() / seconds),
                        "gap_max_s": float(g.max()) if g.size else 0.0}
    return out


# ------------------------------------------------------------ the compute floor

def compute_floor(law, n=5000):
    """Per-step time of the suite's work without ROS [s]: what a lockstep step costs on
    top of moving two messages, whatever the stack.

    The same calls the two nodes make per sample, in their order: plant output, osem
    (+ truth) serialization, decoding, the input guard, the law, the output guard, drive
    (+ wrench) serialization, decoding, the plant step.
    """
    from quad_damping.control.drive_guard import DriveGuard
    from quad_damping.control.stack import build_switcher
    from quad_msgs_tools import messages as qm
    from quad_msgs_tools.conventions import OSEM_NAMES, euler_channels
    from quad_plant_sim.sim_node import _build_plant
    plant = _build_plant(256.0, 0, "quad_aligo.yaml", "quad_osems.yaml")
    plant.reset()
    gains = {f"gain.{d}": 1.0 for d in "LTVRPY"}
    sw = build_switcher(256.0, {"control_law": law, "gain_state": "damping",
                                "gain_states_file": "gain_states.yaml",
                                "multimode_design": "multimode_design.yaml",
                                "modal_design": "modal_design.yaml", **gains})
    guard = DriveGuard(6, output_limit_n=10.0, stale_timeout_s=0.5, ramp_time_s=5.0)
    w_osem = qm.SampleWriter.jointstate(OSEM_NAMES)
    w_truth = qm.SampleWriter.jointstate(euler_channels())
    w_drive = qm.SampleWriter.jointstate(OSEM_NAMES, "effort")
    w_wrench = qm.SampleWriter.wrench()
    r_osem = qm.JointStateReader(OSEM_NAMES)
    r_drive = qm.JointStateReader(OSEM_NAMES, "effort")
    parts = {k: 0.0 for k in ("plant", "law", "guards", "messages")}
    clock = time.perf_counter
    for k in range(n):
        t0 = clock()
        y, truth = plant.output()
        t1 = clock()
        raw = w_osem.encode(k, y)
        w_truth.encode(k, truth)
        ns, yy, _ = r_osem.decode(raw)
        t2 = clock()
        y_used, _, _ = guard.accept(ns * 1e-9, yy, k / 256.0)
        t3 = clock()
        u = sw.step(y_used)
        t4 = clock()
        u_out, _, _ = guard.output(u, ns * 1e-9)
        t5 = clock()
        w_wrench.encode(ns, sw.euler_output)
        _, u_in, _ = r_drive.decode(w_drive.encode(ns, u_out))
        t6 = clock()
        plant.step(u_in)
        t7 = clock()
        parts["plant"] += (t1 - t0) + (t7 - t6)
        parts["messages"] += (t2 - t1) + (t6 - t5)
        parts["guards"] += (t3 - t2) + (t5 - t4)
        parts["law"] += t4 - t3
    out = {f"{k}_s": v / n for k, v in parts.items()}
    out["total_s"] = sum(parts.values()) / n
    return out


# ------------------------------------------------------------------- the suite

#: Telemetry settings of the suite runs: as in bring-up (config/suite_params.yaml), and
#: with truth and wrench decimated (control topics unchanged).
TELEMETRY = {
    "bringup": {"publish_truth": True, "truth_decimation": 1, "publish_wrench": True,
                "wrench_decimation": 1},
    "decimated": {"publish_truth": True, "truth_decimation": 16, "publish_wrench": True,
                  "wrench_decimation": 16},
}


def suite(setup, domain, law, n_lockstep, rt_seconds, rates, telemetry="bringup",
          realtime_clock="thread"):
    """The suite's closed loop (sim + damping node) for one setup (no lockstep run if
    ``n_lockstep`` is 0)."""
    from quad_plant_sim.sim_node import SimNode
    from quad_damping.nodes.damping_node import DampingNode

    tel = TELEMETRY[telemetry]
    out = {"law": law, "telemetry": telemetry, **tel, "realtime_clock": realtime_clock}
    ns = "/bench_suite"
    runs = ([("lockstep", 256, n_lockstep / 256)] if n_lockstep else []) + \
        [("realtime", r, rt_seconds) for r in rates]
    for mode, rate, duration in runs:
        proc = None
        with _harness(domain) as h:
            # the suite as configured (config/suite_params.yaml), plus the run's settings
            common = ["-r", f"__ns:={ns}", "--params-file", str(PARAMS)]
            damping_args = common + ["-r", "__node:=damping",
                                     "-p", f"sample_rate_hz:={float(rate)!r}",
                                     "-p", f"control_law:={law}", "-p", "output_limit_n:=10.0",
                                     "-p", f"publish_wrench:={str(tel['publish_wrench']).lower()}",
                                     "-p", f"wrench_decimation:={tel['wrench_decimation']}",
                                     "-p", f"use_sim_time:={'true' if mode == 'lockstep' else 'false'}"]
            damping = None
            try:
                if setup == "processes":
                    proc = _spawn(["-m", "quad_damping.nodes.damping_node", "--ros-args",
                                   *damping_args], domain)
                else:
                    damping = h.add(DampingNode(context=h.context,
                                                cli_args=["--ros-args", *damping_args]))
                sim = SimNode(context=h.context, cli_args=[
                    "--ros-args", *common, "-r", "__node:=sim",
                    "-p", f"sample_rate_hz:={float(rate)!r}", "-p", f"mode:={mode}",
                    "-p", f"duration_s:={duration!r}",
                    "-p", f"publish_truth:={str(tel['publish_truth']).lower()}",
                    "-p", f"truth_decimation:={tel['truth_decimation']}",
                    "-p", f"realtime_clock:={realtime_clock}",
                    "-p", "lockstep_timeout_s:=1.0", "-p", "start_wait_s:=60.0",
                    "-p", "wait_for_subscribers:=1"])
                h.add(sim)
                ok = h.spin_until(lambda: sim.done, duration * 3 + 120)
                if not ok:
                    raise RuntimeError(f"suite {setup} {mode} {rate} Hz did not finish")
                wall = time.perf_counter() - sim._t_start_wall
                p50, p99, mx = sim.latency_stats()
                rec = {"rate_hz": rate, "cycles": sim.cycles, "missed": sim.missed,
                       "missed_fraction": sim.missed / max(sim.cycles, 1),
                       "late_ticks": sim.late_ticks,
                       "late_tick_fraction": sim.late_ticks / max(sim.cycles, 1),
                       "latency_p50_s": p50, "latency_p99_s": p99, "latency_max_s": mx,
                       "wall_s": wall,
                       # messages that missed the fixed-offset decoding (0 expected)
                       "drive_decode_fallbacks": sim._drive_reader.n_fallback}
                if damping is not None:
                    rec["osem_decode_fallbacks"] = damping._osem_reader.n_fallback
                if mode == "lockstep":
                    rec["steps_per_s"] = sim.cycles / wall
                    out["lockstep"] = rec
                else:
                    out.setdefault("realtime", {})[str(rate)] = rec
            finally:
                if proc is not None:
                    _stop(proc)
    return out


def _pct(x):
    return f"{100 * x:.2f}%"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs (smoke test)")
    ap.add_argument("--law", default="simple")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--ns", default="/bench", help=argparse.SUPPRESS)
    ap.add_argument("--domain-id", type=int, default=None)
    ap.add_argument("--out", default=str(HERE / "results" / "ros.json"))
    a = ap.parse_args(argv)
    if a.child:
        return _child(a.child, a.ns, None, None)
    from quad_msgs_tools.ros_testing import unique_domain_id
    domain = a.domain_id if a.domain_id is not None else unique_domain_id(7)
    # steps per lockstep run: one process runs ~10x faster, so 2 s there as well
    n_locks = {"processes": 3000, "single": 6000} if a.quick else {"processes": 10000,
                                                                      "single": 20000}
    rt_s = 3.0 if a.quick else 8.0
    t_start = time.time()
    res = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                       "loadavg_start": os.getloadavg()},
           "settings": {"lockstep_steps": n_locks, "realtime_seconds": rt_s, "law": a.law,
                        "executor": "events (spin_once loop)", "qos": "reliable, keep_last 1000",
                        "realtime_clock": "node_runtime.PeriodicThread (simulator and pinger)",
                        "telemetry": TELEMETRY,
                        "switch_interval_s": sys.getswitchinterval()}}
    print("[bench_ros] platform floor (no ROS) ...", flush=True)
    res["platform"] = platform_floor(RATES, min(rt_s, 4.0))
    res["compute_floor"] = compute_floor(a.law)
    rounds = 2 if a.quick else 7
    res["settings"]["lockstep_rounds"] = rounds
    for setup in ("processes", "single"):
        # lockstep: bare and suite interleaved, several rounds, paired -- the machine's
        # speed drifts by 2x within minutes, a single pair of runs can be far off
        runs = {"bare": [], "bare_raw": [], "suite": [], "suite_decimated": []}
        n_lock = n_locks[setup]
        for i in range(rounds):
            print(f"[bench_ros] lockstep {setup}, round {i + 1}/{rounds} ...", flush=True)
            runs["bare"].append(bare(setup, domain, n_lock, rt_s, ()))
            runs["bare_raw"].append(bare(setup, domain, n_lock, rt_s, (), raw=True))
            runs["suite"].append(suite(setup, domain, a.law, n_lock, rt_s, ()))
            runs["suite_decimated"].append(suite(setup, domain, a.law, n_lock, rt_s, (),
                                                 telemetry="decimated"))
        for key, lst in runs.items():
            if key.startswith("bare"):
                v = [r["lockstep_steps_per_s"] for r in lst]
                rec = dict(lst[int(np.argsort(v)[len(v) // 2])])
                rec["lockstep_steps_per_s"] = float(np.median(v))
            else:
                v = [r["lockstep"]["steps_per_s"] for r in lst]
                rec = dict(lst[int(np.argsort(v)[len(v) // 2])])
                rec["lockstep"] = dict(rec["lockstep"], steps_per_s=float(np.median(v)))
            rec["lockstep_rounds_steps_per_s"] = v
            rec.pop("realtime", None)
            res.setdefault(key, {})[setup] = rec
        print(f"[bench_ros] realtime {setup} ...", flush=True)
        res["bare"][setup]["realtime"] = bare(setup, domain, 0, rt_s, RATES)["realtime"]
        res["suite"][setup]["realtime"] = suite(setup, domain, a.law, 0, rt_s,
                                                RATES)["realtime"]
        res.setdefault("suite_timer_clock", {})[setup] = suite(
            setup, domain, a.law, 0, rt_s, (512, 1024), realtime_clock="timer")
        b = res["bare"][setup]["lockstep_steps_per_s"]
        for key in ("suite", "suite_decimated"):
            r = res[key][setup]
            # paired: each round's suite run against that round's bare run, seconds earlier (the
            # same machine state); the target is judged on the median of these
            paired = [s_ / b_ for s_, b_ in zip(r["lockstep_rounds_steps_per_s"],
                                                 res["bare"][setup]["lockstep_rounds_steps_per_s"])]
            r["lockstep_ratio_rounds"] = paired
            r["lockstep_ratio_paired_median"] = float(np.median(paired))
            r["lockstep_ratio_to_bare"] = r["lockstep"]["steps_per_s"] / b
            r["lockstep_ratio_to_bare_raw"] = (r["lockstep"]["steps_per_s"]
                                               / res["bare_raw"][setup]["lockstep_steps_per_s"])
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["wall_time_s"] = time.time() - t_start
    targets = {
        "ratio_processes>=0.7": res["suite"]["processes"]["lockstep_ratio_paired_median"] >= 0.7,
        "ratio_single>=0.7": res["suite"]["single"]["lockstep_ratio_paired_median"] >= 0.7,
        "missed_512Hz_processes<=0.1%":
            res["suite"]["processes"]["realtime"]["512"]["missed_fraction"] <= 0.001,
        "missed_1024Hz_single<=0.5%":
            res["suite"]["single"]["realtime"]["1024"]["missed_fraction"] <= 0.005,
    }
    res["targets_met"] = targets

    print()
    print(f"{'lockstep steps/s':36s}{'processes':>14s}{'single':>14s}")
    rows = (("bare ping-pong (message objects)", "bare"),
            ("bare ping-pong (suite's raw path)", "bare_raw"),
            ("suite, bring-up telemetry", "suite"),
            ("suite, telemetry decimated 1/16", "suite_decimated"))
    for label, key in rows:
        v = [res[key][s]["lockstep_steps_per_s"] if key.startswith("bare")
             else res[key][s]["lockstep"]["steps_per_s"] for s in ("processes", "single")]
        print(f"{label:36s}{v[0]:14.0f}{v[1]:14.0f}")
    for key, label in (("suite", "suite/bare"), ("suite_decimated", "decimated/bare")):
        print(f"{'ratio ' + label + ', paired median':36s}"
              f"{res[key]['processes']['lockstep_ratio_paired_median']:14.2f}"
              f"{res[key]['single']['lockstep_ratio_paired_median']:14.2f}")
        print(f"  rounds of {label}: " + "; ".join(
            f"{s} " + " ".join(f"{x:.2f}" for x in res[key][s]["lockstep_ratio_rounds"])
            for s in ("processes", "single")))
        print(f"{'  (ratio of the medians)':36s}{res[key]['processes']['lockstep_ratio_to_bare']:14.2f}"
              f"{res[key]['single']['lockstep_ratio_to_bare']:14.2f}")
    cf = res["compute_floor"]
    print(f"compute per step without ROS ({a.law}): {1e6 * cf['total_s']:.0f} us (plant "
          f"{1e6 * cf['plant_s']:.0f}, law {1e6 * cf['law_s']:.0f}, guards "
          f"{1e6 * cf['guards_s']:.0f}, serialization {1e6 * cf['messages_s']:.0f}); "
          f"bare round trip {1e6 / res['bare']['processes']['lockstep_steps_per_s']:.0f} us "
          f"(processes), {1e6 / res['bare']['single']['lockstep_steps_per_s']:.0f} us (single)")
    print()
    print("realtime: missed (of which clock ticks woken too late), suite latency p50/p99")
    print(f"{'rate':>7s}{'sleep loop':>12s}{'setup':>11s}{'bare miss':>20s}"
          f"{'suite miss':>20s}{'p50 ms':>8s}{'p99 ms':>8s}")
    for r in RATES:
        floor = res["platform"]["sleep_loop"][str(r)]["later_than_period_fraction"]
        for s in ("processes", "single"):
            b = res["bare"][s]["realtime"][str(r)]
            q = res["suite"][s]["realtime"][str(r)]
            print(f"{r:4d} Hz{_pct(floor):>12s}{s:>11s}"
                  f"{_pct(b['missed_fraction']) + ' (' + _pct(b['late_tick_fraction']) + ')':>20s}"
                  f"{_pct(q['missed_fraction']) + ' (' + _pct(q['late_tick_fraction']) + ')':>20s}"
                  f"{1e3 * (q['latency_p50_s'] or float('nan')):8.3f}"
                  f"{1e3 * (q['latency_p99_s'] or float('nan')):8.3f}")
    for s_ in ("processes", "single"):
        t = res["suite_timer_clock"][s_]["realtime"]
        print(f"suite with realtime_clock=timer, {s_}: missed "
              + ", ".join(f"{r} Hz {_pct(t[str(r)]['missed_fraction'])}" for r in (512, 1024)))
    bl = res["platform"]["busy_loop"]
    print(f"busy loop: {bl['gaps_over_1ms_per_s']:.1f} stalls > 1 ms per s, "
          f"{bl['gaps_over_2ms_per_s']:.1f} > 2 ms, longest {1e3 * bl['gap_max_s']:.1f} ms, "
          f"{_pct(bl['lost_fraction'])} of the time lost")
    print()
    for k, v in targets.items():
        print(f"target {k:34s} {'met' if v else 'NOT met'}")
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=2)
    print(f"[bench_ros] wrote {a.out} ({res['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
