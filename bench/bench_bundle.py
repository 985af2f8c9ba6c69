"""Wall and CPU time of designing a whole design bundle (issue 15 benchmark).

For the aLIGO quad and the small triple example, runs
``quad_damping.design.bundle.design_bundle`` (every law: velocity and the four
multi-mode laws for every DOF, modal for every family, the gain states; the same call
as ``quad-design bundle``) into a temporary directory, each in a fresh Python process
(so no cache of one run helps the next), and measures inside that process:

* wall time of the design (imports excluded; they are reported apart);
* CPU time of the process and its finished children (the design's worker processes).

Targets (issue 15): quad <= 15 s, triple <= 10 s wall on the 2-core machine. The load
average before and after each run is recorded: other users of the machine slow the wall
time, not the CPU time. Writes ``bench/results/bundle.json``.

    .venv/bin/python bench/bench_bundle.py [--repeat N]
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

TARGETS_S = {"quad_aligo.yaml": 15.0, "small_triple": 10.0}

_CHILD = r"""
import json, resource, sys, time
t0 = time.perf_counter()
from quad_damping.design import bundle
t_import = time.perf_counter() - t0
def cpu():
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime
c0 = cpu()
t0 = time.perf_counter()
res = bundle.design_bundle(sys.argv[1], sys.argv[2])
wall = time.perf_counter() - t0
print(json.dumps({"wall_s": wall, "cpu_s": cpu() - c0, "import_s": t_import,
                  "phases_s": res["timing_s"], "n_damped": res["n_damped"]}))
"""


def run_one(name, out):
    la0 = os.getloadavg()[0]
    p = subprocess.run([sys.executable, "-c", _CHILD, name, out], capture_output=True,
                       text=True, check=True)
    res = json.loads(p.stdout.strip().splitlines()[-1])
    res["load_average_before"], res["load_average_after"] = la0, os.getloadavg()[0]
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="runs per suspension (median kept)")
    args = ap.parse_args(argv)
    out = {"benchmark": "design_bundle", "cpus": os.cpu_count(),
           "python": platform.python_version(), "suspensions": {}}
    for name, target in TARGETS_S.items():
        runs = []
        for _ in range(max(1, args.repeat)):
            with tempfile.TemporaryDirectory() as tmp:
                runs.append(run_one(name, str(Path(tmp) / "bundle")))
        runs.sort(key=lambda r: r["wall_s"])
        med = runs[len(runs) // 2]
        out["suspensions"][name] = {
            "wall_s": med["wall_s"], "cpu_s": med["cpu_s"], "import_s": med["import_s"],
            "phases_s": med["phases_s"], "target_s": target,
            "meets_target": med["wall_s"] <= target, "runs": runs}
        print(f"{name:16s} bundle: {med['wall_s']:.1f} s wall, {med['cpu_s']:.1f} s CPU "
              f"(target {target:g} s; load average {med['load_average_before']:.1f} -> "
              f"{med['load_average_after']:.1f}; {len(runs)} run(s), median)")
    path = Path(__file__).resolve().parent / "results" / "bundle.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")
    return out


if __name__ == "__main__":
    main()
