#!/usr/bin/env python3
"""Soak benchmark of the suite (issue 14): a long lockstep run and a long realtime run
under ``quad-bringup`` (separate processes, supervisor, recorder), with the memory of
every node process at the start and at the end, and every trip, drop and miss.

For each run:

* **memory**: ``VmRSS`` (and ``VmHWM``, the peak) of each node process from
  ``/proc/<pid>/status`` (psutil is not a dependency), sampled every ``--rss-period``
  seconds; *start* is the first sample once the simulator reports cycles on
  ``/diagnostics`` (imports, designs and DDS are up), *end* the last sample before the
  simulator ended its run; the slope is a least-squares fit over the samples in between
  (MB per hour);
* **trips**: the supervisor's summary (``supervisor_summary.json``: every trip with its
  time and reason, the states, parameter failures, bad samples);
* **misses**: the simulator's run summary (``sim_summary.json``: ``missed_cycles``,
  ``late_ticks``, ``late_drives``, ``bad_drives``) and its last ``/diagnostics``
  (latency percentiles);
* **drops**: the damping node's guard counts from its last ``/diagnostics`` before the
  simulator ended (``bad_stamp`` ... ``input_gap``, ``stale``), the recorder's
  ``dropped`` and ``missing by stamp`` (its last diagnostics and its closing log line) and
  bring-up's ``recorded`` check (lockstep: every osem and drive sample in the bag);
* bring-up's own result (``summary.json``: ``ok``, ``end_reason``, exit codes).

The bench's own listener subscribes only ``/diagnostics`` (volatile): it is not one of
the readers the simulator waits for before it starts (osem subscribers, events readers).

Usage::

    .venv/bin/python bench/bench_soak.py                   # 1800 s lockstep + 600 s realtime
    .venv/bin/python bench/bench_soak.py --quick           # 120 s lockstep + 60 s realtime
    .venv/bin/python bench/bench_soak.py --lockstep-s 600 --realtime-s 0 --rate 512

Writes ``bench/results/soak.json`` (``--out``); the bags go to a temporary directory and
are deleted unless ``--keep``.
"""

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
NODE_NAMES = ("sim", "damping", "supervisor", "recorder")
_STARTED = re.compile(r"\[bringup\] started (\w+) \(pid (\d+)\)")
_CLOSED = re.compile(r"closed .*?: (\d+) messages written, (\d+) dropped")


def read_status_kb(pid, keys=("VmRSS", "VmHWM")):
    """``{key: kB}`` from ``/proc/<pid>/status``; None when the process is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            text = f.read()
    except OSError:
        return None
    out = {}
    for line in text.splitlines():
        k, _, v = line.partition(":")
        if k in keys:
            out[k] = int(v.split()[0])
    return out


def _loadavg():
    try:
        return os.getloadavg()
    except OSError:
        return None


def scenario_args(duration_s):
    """Kicks and a law switch inside ``duration_s``: a 1e-3 N s kick of the top mass in L
    at 5 s and then every 300 s, a switch to hybrid at half the run (the default scenario's
    kinds of event, spread over a long run)."""
    kicks = [5.0] + [float(t) for t in np.arange(300.0, duration_s - 1.0, 300.0)]
    args = []
    for t in kicks:
        if t < duration_s:
            args += ["--kick", f"{t:g}:L:1e-3"]
    if duration_s > 20:
        args += ["--switch-at", f"{round(duration_s / 2):g}:hybrid"]
    else:
        args += ["--switch-at", "none"]
    return args


class _DiagListener:
    """Last /diagnostics status of each suite node (by name), with receive times."""

    def __init__(self, harness, namespace):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import QoSProfile
        self.ns = namespace
        self.last = {}            # short node name -> (wall time, values, level, message)
        self.history = {}         # short node name -> [(wall time, values, level, message)]
        node = harness.node("soak_listener")
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag,
                                 QoSProfile(depth=100))

    def _on_diag(self, msg):
        from quad_msgs_tools import messages as qm
        now = time.monotonic()
        for st in msg.status:
            if st.hardware_id != self.ns:
                continue
            name = st.name.rstrip("/").split("/")[-1]
            values, level = qm.diagnostic_values(st)
            rec = (now, values, level, st.message)
            self.last[name] = rec
            self.history.setdefault(name, []).append(rec)

    def before(self, name, t_wall):
        """The last status of ``name`` received before wall time ``t_wall``."""
        got = [r for r in self.history.get(name, []) if r[0] <= t_wall]
        return got[-1] if got else self.last.get(name)


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return v
    return int(f) if f.is_integer() else f


def run_one(mode, duration_s, rate, work_dir, rss_period_s, verbose=True):
    """One bring-up run; returns its figures (dict)."""
    from quad_msgs_tools.ros_testing import RosHarness, unique_domain_id
    domain = unique_domain_id(140 if mode == "lockstep" else 141)
    out = Path(work_dir) / f"soak-{mode}"
    if out.exists():
        shutil.rmtree(out)
    cmd = [sys.executable, "-m", "quad_damping.nodes.bringup", "--mode", mode,
           "--duration", f"{duration_s:g}", "--rate", f"{rate:g}", "--out", str(out),
           "--domain-id", str(domain), *scenario_args(duration_s)]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    load0 = _loadavg()
    started_utc = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env, start_new_session=True)
    lines, pids = [], {}

    def reader():
        for line in proc.stdout:
            lines.append(line)
            m = _STARTED.search(line)
            if m:
                pids[m.group(1)] = int(m.group(2))
            if verbose and ("t_sim" in line or "started" in line):
                print(f"  [{mode}] {line.rstrip()}", flush=True)
    th = threading.Thread(target=reader, daemon=True)
    th.start()
    samples = {n: [] for n in NODE_NAMES}      # name -> [(wall s since t0, rss kB, hwm kB)]
    t_run = None                               # wall time the simulator reported cycles
    t_sim_end = None                           # wall time the simulator process was gone
    with RosHarness(domain) as h:
        diag = _DiagListener(h, "/quad")
        next_sample = time.monotonic()
        while proc.poll() is None:
            h.spin_for(0.2)
            now = time.monotonic()
            sim = diag.last.get("sim")
            if t_run is None and sim is not None and float(sim[1].get("cycles", 0)) > 0:
                t_run = now
                next_sample = now
            if t_sim_end is None and sim is not None and sim[3].startswith("done"):
                t_sim_end = now       # the run is over (the process may flush for 5 s)
            if now >= next_sample:
                next_sample += rss_period_s
                for name, pid in list(pids.items()):
                    st = read_status_kb(pid)
                    if st is None:
                        if name == "sim" and t_sim_end is None:
                            t_sim_end = now
                        continue
                    samples.setdefault(name, []).append(
                        (now - t0, st.get("VmRSS"), st.get("VmHWM")))
            if t_sim_end is None and "sim" in pids and read_status_kb(pids["sim"]) is None:
                t_sim_end = now
        h.spin_for(0.5)
        th.join(timeout=10)
        wall = time.monotonic() - t0
        t_end = t_sim_end or time.monotonic()
        t_start_rel = (t_run - t0) if t_run else 0.0
        t_end_rel = t_end - t0
        memory = {}
        for name, ss in samples.items():
            run = [s for s in ss if t_start_rel <= s[0] <= t_end_rel]
            if not run:
                continue
            tt = np.array([s[0] for s in run]) / 3600.0
            rss = np.array([s[1] for s in run], float) / 1024.0
            slope = float(np.polyfit(tt, rss, 1)[0]) if len(run) >= 3 and np.ptp(tt) > 0 else None
            memory[name] = {
                "rss_start_mb": round(float(rss[0]), 1), "rss_end_mb": round(float(rss[-1]), 1),
                "rss_growth_mb": round(float(rss[-1] - rss[0]), 1),
                "rss_max_mb": round(float(rss.max()), 1),
                "hwm_end_mb": round(run[-1][2] / 1024.0, 1),
                "slope_mb_per_hour": None if slope is None else round(slope, 2),
                "n_samples": len(run),
                "t_start_s": round(run[0][0], 1), "t_end_s": round(run[-1][0], 1),
                # [wall s since bring-up started, RSS MB], every --rss-period
                "series": [[round(t_, 1), round(r_ / 1024.0, 1)] for t_, r_, _h in run]}
        damping_last = diag.before("damping", t_end)
        damping_final = diag.last.get("damping")
        recorder_last = diag.before("recorder", t_end)
        recorder_final = diag.last.get("recorder")
        sim_last = diag.before("sim", t_end)
        supervisor_last = diag.before("supervisor", t_end)
    text = "".join(lines)
    summary = _read_json(out / "summary.json") or {}
    sim_summary = _read_json(out / "sim_summary.json") or {}
    sup = _read_json(out / "supervisor_summary.json") or summary.get("supervisor") or {}
    rec_log = ""
    try:
        rec_log = (out / "logs" / "recorder.log").read_text(errors="replace")
    except OSError:
        pass
    m = _CLOSED.findall(rec_log)
    guard_keys = ("cycles", "bad_stamp", "stamp_window", "out_of_order", "off_rate", "input_gap",
                  "malformed", "nonfinite_input", "implausible_input", "nonfinite_output",
                  "controller_error", "saturated", "stale", "resumed", "compute_p50_s",
                  "compute_max_s")

    rec_keys = ("received", "written", "dropped", "missing by stamp", "queue",
                "missing /quad/osem", "missing /quad/drive", "missing /quad/truth",
                "missing /quad/damping/wrench")

    def pick(rec, keys):
        if rec is None:
            return None
        return {k: _num(rec[1][k]) for k in keys if k in rec[1]}

    res = {
        "mode": mode, "duration_s": duration_s, "started_utc": started_utc, "rate_hz": rate, "wall_time_s": round(wall, 1),
        "command": " ".join(cmd[1:]), "load_average_start": load0, "load_average_end": _loadavg(),
        "bringup": {"exit_code": proc.returncode, "ok": summary.get("ok"),
                    "end_reason": summary.get("end_reason"),
                    "exit_codes": summary.get("exit_codes"),
                    "steps_per_s": summary.get("steps_per_s"),
                    "states": summary.get("states"), "recording": summary.get("recording"),
                    "law_switches": summary.get("law_switches")},
        "memory": memory,
        "trips": {"n_trips": sup.get("n_trips"), "trips": sup.get("trips"),
                  "time_in_state_s": sup.get("time_in_state_s"),
                  "param_failures": sup.get("param_failures"),
                  "bad_samples": sup.get("bad_samples"),
                  "supervisor_diag": pick(supervisor_last, ("state", "n_trips", "silent",
                                                            "param_failures", "bad_samples"))},
        "misses": {**{k: sim_summary.get(k) for k in ("samples", "missed_cycles", "late_ticks",
                                                     "late_drives", "bad_drives")},
                   "sim_diag": pick(sim_last, ("cycles", "missed_cycles", "late_ticks",
                                               "late_drives", "rate_hz", "latency_p50_s",
                                               "latency_p99_s", "latency_max_s"))},
        "drops": {"damping_during_run": pick(damping_last, guard_keys),
                  "damping_at_exit": pick(damping_final, guard_keys),
                  "recorder_during_run": pick(recorder_last, rec_keys),
                  "recorder_at_exit": pick(recorder_final, rec_keys),
                  "recorder_closed": ({"written": int(m[-1][0]), "dropped": int(m[-1][1])}
                                      if m else None)},
    }
    if proc.returncode != 0:
        res["bringup"]["output_tail"] = text[-4000:]
    bag = out / "bag"
    if bag.exists():
        res["bag_mb"] = round(sum(f.stat().st_size for f in bag.rglob("*") if f.is_file())
                              / 2**20, 1)
    return res


def _code_state():
    """Where the suite's packages were imported from, and that tree's git HEAD (if any)."""
    import quad_damping
    src = Path(quad_damping.__file__).resolve().parents[3]
    out = {"source": str(src)}
    try:
        out["head"] = subprocess.run(["git", "-C", str(src), "rev-parse", "HEAD"],
                                     capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(src), "status", "--porcelain", "--", "src"],
                               capture_output=True, text=True, timeout=10).stdout
        out["src_modified_files"] = len(dirty.splitlines())
    except (OSError, subprocess.SubprocessError):
        pass
    return out


def _read_json(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def _fmt(v, spec=""):
    return "-" if v is None else format(v, spec)


def print_run(r):
    b = r["bringup"]
    print(f"\n== {r['mode']}: {r['duration_s']:g} s at {r['rate_hz']:g} Hz, {r['wall_time_s']:.0f} s "
          f"wall; bring-up exit {b['exit_code']} ({b['end_reason']}), "
          f"{_fmt(b['steps_per_s'], '.0f')} steps/s, load {r['load_average_start']} -> "
          f"{r['load_average_end']}")
    print(f"   states {' -> '.join(b['states'] or [])}; recording {b['recording']}")
    print(f"   {'process':11s}{'RSS start':>11s}{'RSS end':>10s}{'growth':>9s}{'peak':>8s}"
          f"{'MB/h':>8s}")
    for n, m in r["memory"].items():
        print(f"   {n:11s}{m['rss_start_mb']:9.1f}MB{m['rss_end_mb']:8.1f}MB"
              f"{m['rss_growth_mb']:+8.1f}{m['hwm_end_mb']:8.1f}{_fmt(m['slope_mb_per_hour'], '8.2f')}")
    t = r["trips"]
    print(f"   trips: {t['n_trips']} {[(x.get('t'), x.get('reason')) for x in t['trips'] or []]}; "
          f"param failures {t['param_failures']}, supervisor bad samples {t['bad_samples']}")
    mi = r["misses"]
    sd = mi.get("sim_diag") or {}
    print(f"   misses: missed_cycles {mi['missed_cycles']}, late_ticks {mi['late_ticks']}, "
          f"late_drives {mi['late_drives']}, bad_drives {mi['bad_drives']} of {mi['samples']} "
          f"samples; latency p50/p99/max {sd.get('latency_p50_s')}/{sd.get('latency_p99_s')}/"
          f"{sd.get('latency_max_s')} s")
    d = r["drops"]
    dd = d["damping_during_run"] or {}
    nz = {k: v for k, v in dd.items() if k not in ("cycles", "compute_p50_s", "compute_max_s")
          and v}
    print(f"   damping node: {dd.get('cycles')} cycles, non-zero counts {nz or 'none'}; "
          f"compute p50 {dd.get('compute_p50_s')} s, max {dd.get('compute_max_s')} s")
    print(f"   recorder during the run: {d['recorder_during_run']}")
    print(f"   recorder at exit: {d['recorder_at_exit']}, closed {d['recorder_closed']}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lockstep-s", type=float, default=1800.0,
                    help="simulated seconds of the lockstep run (0: skip; default 1800)")
    ap.add_argument("--realtime-s", type=float, default=600.0,
                    help="seconds of the realtime run (0: skip; default 600)")
    ap.add_argument("--rate", type=float, default=256.0, help="sample rate [Hz] (default 256)")
    ap.add_argument("--quick", action="store_true", help="120 s lockstep + 60 s realtime")
    ap.add_argument("--rss-period", type=float, default=5.0,
                    help="wall seconds between memory samples (default 5)")
    ap.add_argument("--out", default=str(HERE / "results" / "soak.json"))
    ap.add_argument("--keep", action="store_true", help="keep the run directories (bags)")
    ap.add_argument("--work-dir", default=None, help="where the runs go (default: a temp dir)")
    ap.add_argument("--note", default="", help="a note stored in the JSON (e.g. the code state)")
    ap.add_argument("--merge", action="store_true",
                    help="replace only the runs made now in an existing --out file")
    a = ap.parse_args(argv)
    if a.quick:
        a.lockstep_s, a.realtime_s = 120.0, 60.0
    work = Path(a.work_dir) if a.work_dir else Path(tempfile.mkdtemp(prefix="quad-soak-"))
    work.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    runs = []
    try:
        for mode, dur in (("lockstep", a.lockstep_s), ("realtime", a.realtime_s)):
            if dur > 0:
                print(f"[bench_soak] {mode} {dur:g} s at {a.rate:g} Hz ...", flush=True)
                runs.append(run_one(mode, dur, a.rate, work, a.rss_period))
                print_run(runs[-1])
    finally:
        if not a.keep and not a.work_dir:
            shutil.rmtree(work, ignore_errors=True)
    res = {"host": {"machine": platform.machine(), "cpus": os.cpu_count(),
                    "python": platform.python_version()},
           "code": _code_state(), "note": a.note,
           "quick": a.quick, "rate_hz": a.rate, "wall_time_s": round(time.monotonic() - t0, 1),
           "runs": {r["mode"]: r for r in runs}}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    if Path(a.out).exists() and a.merge:
        old = json.loads(Path(a.out).read_text())
        old.setdefault("runs", {}).update(res["runs"])
        old["wall_time_s"] = None
        res = old
    elif Path(a.out).exists() and a.quick:
        # a quick run does not replace the figures of a full one: it goes beside them
        try:
            old = json.loads(Path(a.out).read_text())
        except ValueError:
            old = {}
        if not old.get("quick", True):
            old["quick_run"] = res
            res = old
    with open(a.out, "w") as f:
        json.dump(res, f, indent=2, default=str)
    print(f"\n[bench_soak] wrote {a.out} ({time.monotonic() - t0:.0f} s)")
    ok = all(r["bringup"]["exit_code"] == 0 for r in runs)
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
