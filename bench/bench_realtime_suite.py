#!/usr/bin/env python3
"""Realtime benchmark of the main job: the whole suite as users run it (issue 18).

``bench/bench_ros.py`` measures the closed loop alone (simulator + damping node). This
script measures ``quad-bringup --mode realtime`` itself, node by node, so that the cost
of every extra node is a measured difference, all in one run (the machine's speed drifts
within minutes, so the rows are interleaved round by round):

* ``bare``: the bare ping-pong of ``bench_ros.bare`` (nothing computed) at each rate;
* ``loop``: simulator + damping node (``--no-supervisor --no-bag``);
* ``supervised``: + the supervisor (``--no-bag``);
* ``suite``: + the recorder and its bag (the README's example);
* ``suite_nice0``: the suite with the observers (supervisor, recorder) at the control
  path's priority (``--observer-nice 0``), to measure what the default niceness buys;
* ``suite_callbacks``: the suite with the observers taking every per-sample message in
  its own executor callback (supervisor ``block_intake: false``, recorder
  ``intake_period_s: 0``, through a copy of config/suite_params.yaml), to measure what
  the block-wise intake (``node_runtime.SampleIntake``) buys;
* ``loop_2readers``: the loop with two foreign processes reading every osem and drive
  sample through the intake (``bench/_reader.py intake``): the cost of more readers on
  the control path's writers (fan-out) alone;
* ``suite_echo``: the suite with one foreign reader that takes osem and drive one
  deserialized message per callback on the default executor (``_reader.py echo``: what
  ``ros2 topic echo`` or a lab's own script costs; issue 14's "one extra subscriber");

each across processes and, for ``loop`` and ``suite``, in one process
(``--single-process``), at 256, 512 and 1024 Hz. Reported per run: missed cycles and
their fraction, late ticks (clock wake-ups the simulator's thread slept through), the
osem-to-drive latency percentiles, the CPU seconds of every node process (separate
processes) and the time a scheduled law switch landed against its plan. Beside every
figure: the host's own floor (``bench_ros.platform_floor``: a sleep loop's late
wake-ups at each rate), measured in the same run. Prints a table, writes
``bench/results/realtime_suite.json``.

Usage: ``.venv/bin/python bench/bench_realtime_suite.py [--quick] [--seconds S]
[--rates 256 512 1024] [--rounds N]``
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_ros  # noqa: E402  (the bare ping-pong and the platform floor)

ROWS = {
    "loop": ["--no-supervisor", "--no-bag"],
    "supervised": ["--no-bag"],
    "suite": [],
    "suite_nice0": ["--observer-nice", "0"],
    "suite_callbacks": ["--params", "{callbacks_params}"],
    "loop_2readers": ["--no-supervisor", "--no-bag"],
    "suite_echo": [],
}
#: Foreign reader processes started beside a row's bring-up (bench/_reader.py kinds).
READERS = {"loop_2readers": ("intake", "intake"), "suite_echo": ("echo",)}


def callbacks_params(directory):
    """A copy of the shipped suite parameters with per-message intake for the observers."""
    import yaml
    src = HERE.parent / "config" / "suite_params.yaml"
    doc = yaml.safe_load(src.read_text())
    doc["/**/supervisor"]["ros__parameters"]["block_intake"] = False
    doc["/**/recorder"]["ros__parameters"]["intake_period_s"] = 0.0
    path = Path(directory) / "suite_params_callbacks.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path
SINGLE_ROWS = ("loop", "suite")
CALLBACKS_PARAMS = None        # written by main()


def bringup(row, rate, seconds, single, domain):
    """One realtime bring-up run; the figures of its summary.json."""
    out = Path(tempfile.mkdtemp(prefix="bench-rt-"))
    t_switch = round(seconds / 2, 3)
    cmd = [sys.executable, "-m", "quad_damping.nodes.bringup", "--mode", "realtime",
           "--rate", str(rate), "--duration", str(seconds), "--kick", "2:L:1e-3",
           "--switch-at", f"{t_switch}:hybrid", "--out", str(out), "--quiet",
           "--domain-id", str(domain),
           *(x.format(callbacks_params=CALLBACKS_PARAMS) for x in ROWS[row])] \
        + (["--single-process"] if single else [])
    readers = [subprocess.Popen([sys.executable, str(HERE / "_reader.py"), str(domain), "/quad",
                                 kind, str(seconds * 4 + 120)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
               for kind in READERS.get(row, ())]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=seconds * 4 + 180)
    finally:
        reader_stats = []
        for r in readers:
            r.send_signal(2)
            try:
                out_r, _ = r.communicate(timeout=30)
                reader_stats.append(json.loads(out_r.strip().splitlines()[-1]))
            except (subprocess.TimeoutExpired, ValueError, IndexError):
                r.kill()
                reader_stats.append({"error": "reader did not report"})
    wall = time.perf_counter() - t0
    try:
        s = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return {"ok": False, "error": proc.stderr[-2000:] or proc.stdout[-2000:]}
    n = s.get("samples") or 0
    missed = s.get("missed_cycles")
    sw = (s.get("law_switches") or [{}])[0]
    late_switch = (sw.get("t_applied") - sw.get("t_planned")
                   if sw.get("t_applied") is not None else None)
    return {"ok": bool(s.get("ok")), "samples": n, "missed": missed,
            "missed_fraction": (float(missed) / n) if n and missed is not None else None,
            "late_ticks": s.get("late_ticks"), "latency_s": s.get("latency_s"),
            "cpu_s": s.get("cpu_s"), "switch_late_s": late_switch, "wall_s": wall,
            "states": s.get("states"), "readers": reader_stats}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="512 Hz only, 20 s runs, 1 round")
    ap.add_argument("--seconds", type=float, default=60.0, help="realtime run length [s]")
    ap.add_argument("--rates", type=int, nargs="+", default=[256, 512, 1024])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "results" / "realtime_suite.json"))
    a = ap.parse_args(argv)
    if a.quick:
        a.rates, a.seconds, a.rounds = [512], 20.0, 1
    from quad_msgs_tools.ros_testing import unique_domain_id
    domain = unique_domain_id(17)
    global CALLBACKS_PARAMS
    CALLBACKS_PARAMS = callbacks_params(tempfile.mkdtemp(prefix="bench-rt-params-"))
    res = {"machine": {"cpus": os.cpu_count(), "loadavg_start": os.getloadavg()},
           "settings": {"seconds": a.seconds, "rates": a.rates, "rounds": a.rounds,
                        "rows": ROWS, "readers": READERS, "single_process_rows": SINGLE_ROWS},
           "rounds": []}
    t_start = time.time()
    for i in range(a.rounds):
        rnd = {"floor": bench_ros.platform_floor(a.rates, 4.0)["sleep_loop"], "runs": {}}
        for rate in a.rates:
            print(f"[bench_rt] round {i + 1}/{a.rounds}, {rate} Hz ...", flush=True)
            r = rnd["runs"].setdefault(str(rate), {})
            r["bare"] = bench_ros.bare("processes", domain, 0, min(a.seconds, 20.0),
                                       (rate,))["realtime"][str(rate)]
            for row in ROWS:
                r[f"{row}/processes"] = bringup(row, rate, a.seconds, False, domain)
            for row in SINGLE_ROWS:
                r[f"{row}/single"] = bringup(row, rate, a.seconds, True, domain)
        res["rounds"].append(rnd)
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["wall_time_s"] = time.time() - t_start
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=2))

    def pct(x):
        return "   n/a" if x is None else f"{100 * x:5.2f}%"
    print(f"\n{'round/rate':>12} {'row':>22} {'missed':>7} {'late':>6} {'p99 ms':>7} "
          f"{'switch':>7}  floor   CPU s per node")
    for i, rnd in enumerate(res["rounds"]):
        for rate, runs in rnd["runs"].items():
            floor = rnd["floor"][rate]["later_than_period_fraction"]
            for row, v in runs.items():
                if row == "bare":
                    print(f"{i + 1:>5}/{rate:>6} {row:>22} {pct(v['missed_fraction'])} "
                          f"{'':>6} {1e3 * (v['latency_p99_s'] or 0):7.2f} {'':>7} {pct(floor)}")
                    continue
                lat = (v.get("latency_s") or {}).get("p99")
                cpu = ", ".join([f"{k} {c:.1f}" for k, c in (v.get("cpu_s") or {}).items()]
                                + [f"reader:{r['kind']} {r['cpu_s']:.1f}"
                                   for r in v.get("readers") or [] if "cpu_s" in r])
                late = v.get("late_ticks")
                late_f = late / v["samples"] if late is not None and v.get("samples") else None
                sw = v.get("switch_late_s")
                print(f"{i + 1:>5}/{rate:>6} {row:>22} {pct(v.get('missed_fraction'))} "
                      f"{pct(late_f)} {1e3 * (lat or 0):7.2f} "
                      f"{'' if sw is None else f'{sw:7.3f}':>7} {pct(floor)}  {cpu}"
                      + ("" if v.get("ok") else "  (FAILED)"))
    print(f"\nwritten {a.out} ({res['wall_time_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
