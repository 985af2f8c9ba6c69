#!/usr/bin/env python3
"""Benchmark of ``quad-design report`` (issue 6: "the whole report in a few minutes").

Runs the report (quick and/or full mode) into a temporary directory and records, per
mode: wall time of each study and in total, CPU time of the process, peak resident
memory, the load average before and after (the machine's 2 cores are shared, so wall
times depend on it), and the number of comparison rows and figures written.

Prints the figures and writes bench/results/report.json.

Usage: .venv/bin/python bench/bench_report.py [--modes quick full] [--trials N]
"""

import argparse
import json
import os
import platform
import resource
import tempfile
import time
from pathlib import Path

from quad_damping.design import report


def _run(mode, trials):
    with tempfile.TemporaryDirectory() as d:
        load0 = os.getloadavg()
        cpu0 = time.process_time()
        t0 = time.perf_counter()
        doc = report.write_report(Path(d) / "rep", trials=trials, quick=(mode == "quick"))
        wall = time.perf_counter() - t0
        cpu = time.process_time() - cpu0
        load1 = os.getloadavg()
    return {
        "mode": mode, "trials": trials, "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
        "studies_s": {n: round(s["elapsed_s"], 2) for n, s in doc["studies"].items()},
        "studies_failed": doc["meta"]["studies_failed"],
        "comparison_rows": len(doc["comparison"]),
        "verdicts": {v: sum(1 for r in doc["comparison"] if r["verdict"] == v)
                     for v in sorted({r["verdict"] for r in doc["comparison"]})},
        "figures": len(doc["files"]["figures"]),
        "loadavg_1min_before": round(load0[0], 2), "loadavg_1min_after": round(load1[0], 2),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", nargs="+", default=["quick", "full"], choices=["quick", "full"])
    ap.add_argument("--trials", type=int, default=None,
                    help="robustness trials (default 10 quick, 100 full)")
    args = ap.parse_args()
    runs = []
    for mode in args.modes:
        trials = args.trials or (10 if mode == "quick" else 100)
        r = _run(mode, trials)
        runs.append(r)
        print(f"{mode:5s}: {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU, load {r['loadavg_1min_before']}"
              f" -> {r['loadavg_1min_after']}; studies " +
              ", ".join(f"{n} {t:.1f} s" for n, t in r["studies_s"].items()) +
              f"; {r['comparison_rows']} rows {r['verdicts']}, {r['figures']} figures"
              + (f"; FAILED: {r['studies_failed']}" if r["studies_failed"] else ""))
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"peak resident memory {peak_mb:.0f} MB")
    out = {"benchmark": "quad-design report", "runs": runs, "peak_rss_mb": round(peak_mb, 1),
           "cpu_count": os.cpu_count(), "python": platform.python_version(),
           "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime())}
    path = Path(__file__).resolve().parent / "results" / "report.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
