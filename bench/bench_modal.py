#!/usr/bin/env python3
"""Benchmark of modal damping (issue 4 targets).

1. One ``ModalController.step`` (sensing matrix, estimators and damping filters of all
   families, projection to the top mass, actuation matrix) at the node's rate: median and
   p99 per sample [us]; target median <= 40 us. ``block`` over the same samples too.
2. The full robustness study (the paper's 2 tests, plus the Euler-side reading of the
   sensing test, x ``trials`` trials x 2 controllers, closed-loop
   eigenvalues): wall time [s]; target <= 20 s for 100 trials.
3. Design time of the nominal modal controller (decomposition, gains, four CAREs).

Prints the figures and writes bench/results/modal.json.

Usage: .venv/bin/python bench/bench_modal.py [--fs 256] [--samples 20000] [--trials 100]
"""

import argparse
import json
import platform
import time
import warnings
from pathlib import Path

import numpy as np
import scipy.signal

from quad_damping.control import modal

from quad_damping.design import robustness

warnings.filterwarnings("ignore", category=scipy.signal.BadCoefficients)


def _multimode(fs):
    """The registry's interrupted law if its design exists, else velocity damping."""
    from quad_damping.control import Controller
    try:
        return "interrupted", robustness.registry_multimode_ss("interrupted", "damping")
    except Exception as exc:  # design or gain-state file not there yet
        from quad_msgs_tools.conventions import DOFS
        from quad_damping.control.filters import Cascade, FilterModule
        cas = [Cascade([FilterModule(zeros=[0.0], poles=[30.0])]) for _ in DOFS]
        c = Controller("velocity", fs, cas, np.array([30.0, 30, 30, 2, 2, 2]), np.ones(6),
                            sensing=np.eye(6), actuation=np.eye(6))
        return f"velocity (stand-in: {exc})", robustness.multimode_continuous_ss(c)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fs", type=float, default=256.0, help="sample rate [Hz] (node default)")
    ap.add_argument("--samples", type=int, default=20000, help="timed steps")
    ap.add_argument("--trials", type=int, default=100, help="robustness trials per test")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "modal.json"))
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    design = modal.design_modal()
    t_design = time.perf_counter() - t0
    from quad_plant_sim.osem import load_osem_geometry
    geo = load_osem_geometry()
    ctrl = modal.ModalController(design, args.fs, geo.sensing_matrix(), geo.actuation_matrix())
    rng = np.random.default_rng(args.seed)
    Y = rng.normal(scale=1e-7, size=(args.samples, 6))
    for y in Y[:500]:
        ctrl.step(y)
    ctrl.reset()
    dt = np.empty(args.samples)
    clock = time.perf_counter
    for i in range(args.samples):
        t = clock()
        ctrl.step(Y[i])
        dt[i] = clock() - t
    ctrl.reset()
    t = clock()
    ctrl.block(Y)
    t_block = (clock() - t) / args.samples
    step = {"median_us": float(np.median(dt) * 1e6), "p99_us": float(np.percentile(dt, 99) * 1e6),
            "max_us": float(dt.max() * 1e6), "block_per_sample_us": t_block * 1e6,
            "n_states": int(ctrl.n_states), "fs_hz": args.fs, "samples": args.samples,
            "target_median_us": 40.0}
    step["meets_target"] = step["median_us"] <= 40.0

    mm_name, mm = _multimode(args.fs)
    t = clock()
    res = robustness.run_study(trials=args.trials, seed=args.seed, design=design, multimode=mm)
    t_rob = clock() - t
    rob = robustness.summary(res)
    rob.update({"wall_time_s": t_rob, "target_s": 20.0, "meets_target": t_rob <= 20.0,
                "multimode_law": mm_name, "trials": args.trials})

    out = {"step": step, "robustness": rob, "design_time_s": t_design,
           "damped_modes": int(design.damped_modes.size),
           "families": {k: len(v.modes) for k, v in design.families.items()},
           "machine": {"python": platform.python_version(), "processor": platform.processor(),
                       "node": platform.node()}}
    print(f"modal step at {args.fs:g} Hz ({ctrl.n_states} states, {design.damped_modes.size} modes): "
          f"median {step['median_us']:.1f} us, p99 {step['p99_us']:.1f} us "
          f"(target median <= 40 us: {'met' if step['meets_target'] else 'NOT met'}); "
          f"block {t_block * 1e6:.1f} us/sample")
    print(f"robustness study, {len(robustness.TESTS)} tests x {args.trials} trials x 2 controllers: {t_rob:.2f} s "
          f"(target <= 20 s: {'met' if rob['meets_target'] else 'NOT met'}); multi-mode law: {mm_name}")
    for test in robustness.TESTS:
        print(f"  {test}: modal {rob[test]['modal']['unstable']}/{args.trials} unstable, "
              f"multi-mode {rob[test]['multimode']['unstable']}/{args.trials} unstable")
    print(f"design of the nominal modal controller: {t_design:.3f} s")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
