"""Benchmark of `quad-review`: throughput and peak memory on a synthetic 10-minute bag.

Writes a 512 Hz bag with the suite's topics at realistic rates (osem, drive, wrench and
truth at 512 Hz; events, supervisor state, /parameter_events sparse; diagnostics and
supervisor metrics at 1 Hz), then reviews it in a fresh process (so peak RSS is the
review's own) and, separately, writes the HTML report.

Prints the figures and writes bench/results/review.json.

Usage: .venv/bin/python bench/bench_review.py [--minutes 10] [--storage mcap] [--keep DIR]
"""

import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_CHILD = r"""
import json, resource, statistics, sys, time
t0 = time.perf_counter()
from quad_msgs_tools.review import review_bag, write_report
t_import = time.perf_counter() - t0
times = []
for _ in range(int(sys.argv[3])):
    t1 = time.perf_counter()
    res, rv = review_bag(sys.argv[1])
    times.append(time.perf_counter() - t1)
rss_review = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t2 = time.perf_counter()
if sys.argv[2] != "-":
    write_report(res, rv, sys.argv[2])
t_report = time.perf_counter() - t2
print(json.dumps({"t_import_s": t_import, "t_review_s": statistics.median(times),
                  "t_review_best_s": min(times), "t_review_all_s": times,
                  "t_report_s": t_report, "rss_review_kib": rss_review,
                  "rss_total_kib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                  "duration_s": res["duration_s"], "n_messages": res["bag"]["message_count"],
                  "settling": res["settling"][:1], "problems": res["problems"]}))
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--fs", type=float, default=512.0)
    ap.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    ap.add_argument("--keep", help="keep the bag and report in this directory")
    ap.add_argument("--repeat", type=int, default=3,
                    help="review the bag this many times; the median is reported (the 2 cores "
                         "are shared, single timings vary by 2x)")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "review.json"))
    a = ap.parse_args(argv)
    from quad_msgs_tools.synth import synth_run

    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="bench_review_"))
    work.mkdir(parents=True, exist_ok=True)
    bag = work / "bag"
    if bag.exists():
        shutil.rmtree(bag)
    dur = a.minutes * 60.0
    kicks = [(t, d, 1e-6) for t, d in zip(range(30, int(dur) - 60, 120), "LTVRPY" * 100)]
    t0 = time.perf_counter()
    synth_run(bag, duration_s=dur, fs=a.fs, storage=a.storage, kicks=kicks,
              states=((0.0, "SAFE"), (2.0, "DAMPING"), (25.0, "DAMPED")),
              law_switches=((dur / 2, "velocity", "modal"),),
              gain_changes=((dur / 2 + 10, "damping", "low_noise"),), missed_every=5000)
    t_write = time.perf_counter() - t0
    size = sum(f.stat().st_size for f in bag.iterdir())
    report = work / "report"
    out = subprocess.run([sys.executable, "-c", _CHILD, str(bag), str(report), str(max(1, a.repeat))],
                         capture_output=True, text=True, timeout=1800)
    if out.returncode != 0:
        print(out.stderr, file=sys.stderr)
        return 1
    r = json.loads(out.stdout.strip().splitlines()[-1])
    thr = r["duration_s"] / r["t_review_s"]
    result = {
        "bench": "review",
        "recorded_s": r["duration_s"], "fs_hz": a.fs, "storage": a.storage,
        "messages": r["n_messages"], "bag_bytes": size, "write_s": t_write,
        "review_wall_s": r["t_review_s"], "review_wall_best_s": r["t_review_best_s"],
        "review_wall_all_s": r["t_review_all_s"], "report_wall_s": r["t_report_s"],
        "throughput_best": r["duration_s"] / r["t_review_best_s"],
        "load_average_1min": os.getloadavg()[0],
        "import_s": r["t_import_s"],
        "throughput_recorded_s_per_wall_s": thr,
        "throughput_incl_report": r["duration_s"] / (r["t_review_s"] + r["t_report_s"]),
        "messages_per_s": r["n_messages"] / r["t_review_s"],
        "peak_rss_mb_review": r["rss_review_kib"] / 1024.0,
        "peak_rss_mb_with_report": r["rss_total_kib"] / 1024.0,
        "targets": {"throughput_min": 200.0, "peak_rss_mb_max": 500.0},
        "meets_targets": bool(thr >= 200.0 and r["rss_review_kib"] / 1024.0 < 500.0),
        "first_settling": r["settling"], "problems": r["problems"],
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                    "platform": platform.platform()},
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(result, indent=2))
    print(f"bag: {r['duration_s']:.0f} s recorded at {a.fs:.0f} Hz, {r['n_messages']} messages, "
          f"{size / 1e6:.0f} MB ({a.storage}); written in {t_write:.1f} s")
    print(f"review (median of {len(r['t_review_all_s'])}): {r['t_review_s']:.2f} s wall -> {thr:.0f}x real time "
          f"({result['messages_per_s'] / 1e3:.0f} k msg/s; best {result['throughput_best']:.0f}x); "
          f"peak RSS {result['peak_rss_mb_review']:.0f} MB; load average {result['load_average_1min']:.1f}")
    print(f"report: {r['t_report_s']:.1f} s more; peak RSS with report "
          f"{result['peak_rss_mb_with_report']:.0f} MB")
    print(f"targets (>= 200x, < 500 MB): {'met' if result['meets_targets'] else 'NOT met'}")
    print(f"-> {a.out}")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
