#!/usr/bin/env python3
"""Benchmark of the plant simulator core: per-sample cost of the quad at 512 Hz.

One sample is ``output()`` then ``step(u)`` (what the simulator node does per cycle),
with ground motion and OSEM noise on and a non-zero drive. Reports the median, p99 and
maximum of the per-sample wall time, the cost of a noise-segment renewal (every
``segment_duration_s / 2`` of simulated time all 12 streams synthesise a new segment,
which is the maximum), construction and first-output times, and the real-time factor.
Prints the figures and writes bench/results/simulator.json.

Usage: .venv/bin/python bench/bench_simulator.py [--fs 512] [--seconds 300]
"""

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from quad_plant_sim.model import build_quad_model
from quad_plant_sim.osem import load_osem_geometry
from quad_plant_sim.simulator import PlantSimulator


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fs", type=float, default=512.0, help="sample rate [Hz]")
    ap.add_argument("--seconds", type=float, default=300.0,
                    help="simulated time to time [s] (>= 128 s includes a segment renewal)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "simulator.json"))
    args = ap.parse_args(argv)

    model = build_quad_model()
    geo = load_osem_geometry("quad_osems.yaml")
    t = time.perf_counter()
    sim = PlantSimulator(model, geo, args.fs, seed=1, ground=True, sensor_noise=True)
    construct = time.perf_counter() - t
    t = time.perf_counter()
    sim.output()
    first_output = time.perf_counter() - t

    n = int(args.seconds * args.fs)
    u = geo.actuation_matrix() @ np.array([1e-3, 0, 0, 0, 0, 1e-4])
    per = np.empty(n)
    clock = time.perf_counter
    t_all = clock()
    for i in range(n):
        t0 = clock()
        sim.output()
        sim.step(u)
        per[i] = clock() - t0
    total = clock() - t_all
    # Samples at which some stream synthesises a new segment: stream with offset o
    # needs one when k + o crosses a multiple of the hop; the simulator draws noise in
    # blocks of B samples, so the work happens at the block's first sample.
    hop, B = sim._gen_sp[0].hop, sim._block
    offsets = [g.offset for g in sim._gen_osem + sim._gen_sp]
    ks = sorted({((j * hop - o) // B) * B for o in offsets for j in range(1, n // hop + 2)
                 if 0 < j * hop - o < n})
    renew = per[ks] if ks else np.array([])
    others = np.delete(per, ks)

    sim2 = PlantSimulator(model, geo, args.fs, seed=1, ground=False, sensor_noise=False)
    m = min(n, int(60 * args.fs))
    per2 = np.empty(m)
    for i in range(m):
        t0 = clock()
        sim2.output()
        sim2.step(u)
        per2[i] = clock() - t0
    quiet = float(np.median(per2))

    us = per * 1e6
    res = {
        "benchmark": "simulator",
        "machine": {"python": platform.python_version(), "processor": platform.machine()},
        "fs_hz": args.fs, "samples": n, "simulated_s": n / args.fs,
        "states": sim.nx, "noise_segment_samples": sim._gen_sp[0].nseg,
        "construct_s": construct, "first_output_s": first_output,
        "sample_median_us": float(np.median(us)),
        "sample_p99_us": float(np.percentile(us, 99)),
        "sample_p999_us": float(np.percentile(us, 99.9)),
        "sample_max_us": float(us.max()),
        "sample_max_excluding_renewals_us": float(others.max() * 1e6),
        "segment_renewals": int(renew.size),
        "segment_renewal_median_us": float(np.median(renew) * 1e6) if renew.size else None,
        "segment_renewal_max_us": float(renew.max() * 1e6) if renew.size else None,
        "load_average_1min": os.getloadavg()[0],
        "sample_median_noise_off_us": quiet * 1e6,
        "realtime_factor": (n / args.fs) / total,
        "budget_us_at_fs": 1e6 / args.fs,
    }
    print(f"quad simulator at {args.fs:g} Hz, {n} samples ({n / args.fs:g} s simulated), "
          f"{sim.nx} states, noise on")
    print(f"  construct {construct * 1e3:.1f} ms, first output {first_output * 1e3:.1f} ms")
    print(f"  per sample (output + step): median {res['sample_median_us']:.1f} us, "
          f"p99 {res['sample_p99_us']:.1f} us, p99.9 {res['sample_p999_us']:.1f} us, "
          f"max {res['sample_max_us']:.0f} us (budget {res['budget_us_at_fs']:.0f} us)")
    if renew.size:
        print(f"  noise-segment renewals: {renew.size} (each stream every "
              f"{hop / args.fs:g} s, staggered): median {np.median(renew) * 1e3:.1f} ms, "
              f"max {renew.max() * 1e3:.1f} ms; max of the other samples "
              f"{others.max() * 1e3:.2f} ms")
    print(f"  machine load average (1 min) {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"  noise off: median {quiet * 1e6:.1f} us/sample; real-time factor with noise "
          f"{res['realtime_factor']:.0f}x")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {out}")
    return res


if __name__ == "__main__":
    main()
