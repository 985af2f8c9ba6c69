#!/usr/bin/env python3
"""Benchmark of the suspension model build (issue 2 targets).

Targets: building the quad model < 0.5 s; one perturbed model < 50 ms, so that a
100-trial Monte Carlo spends < 5 s in model building. Prints the figures and writes
bench/results/model.json.

Usage: .venv/bin/python bench/bench_model.py [--trials 100] [--repeats 20]
"""

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from quad_plant_sim.config import load_suspension
from quad_plant_sim.model import build_model


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=100, help="perturbed models to build")
    ap.add_argument("--repeats", type=int, default=20, help="nominal builds to time")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "model.json"))
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    spec = load_suspension("quad_aligo.yaml")
    model = build_model(spec)
    first = time.perf_counter() - t0          # includes YAML parse and first-call costs

    builds = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        build_model(load_suspension("quad_aligo.yaml"))
        builds.append(time.perf_counter() - t)

    pert = []
    newton = []
    t_mc = time.perf_counter()
    for seed in range(args.trials):
        t = time.perf_counter()
        m = model.perturbed(seed)
        pert.append(time.perf_counter() - t)
        newton.append(m.equilibrium["newton_iterations"])
    mc_total = time.perf_counter() - t_mc

    t = time.perf_counter()
    model.discretize(256.0)
    zoh = time.perf_counter() - t

    res = {
        "benchmark": "model",
        "machine": {"python": platform.python_version(), "processor": platform.machine()},
        "quad_first_build_s": first,
        "quad_build_median_s": float(np.median(builds)),
        "quad_build_max_s": float(np.max(builds)),
        "perturbed_median_s": float(np.median(pert)),
        "perturbed_p95_s": float(np.percentile(pert, 95)),
        "perturbed_max_s": float(np.max(pert)),
        "monte_carlo_trials": args.trials,
        "monte_carlo_build_total_s": mc_total,
        "newton_iterations_median": float(np.median(newton)),
        "discretize_256hz_s": zoh,
        "targets": {"quad_build_s": 0.5, "perturbed_s": 0.05, "monte_carlo_100_s": 5.0},
    }
    res["pass"] = bool(res["quad_first_build_s"] < 0.5 and res["perturbed_p95_s"] < 0.05
                       and mc_total * 100.0 / args.trials < 5.0)
    for k, v in res.items():
        if isinstance(v, float):
            print(f"{k:28s} {v * 1e3:10.2f} ms" if k.endswith("_s") else f"{k:28s} {v}")
    print(f"{'pass':28s} {res['pass']}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
