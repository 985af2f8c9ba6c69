"""The headline study of issue 16: measure, fit and re-tune modal damping on the paper's
perturbed plants (``quad-design robustness --retune``), with its targets.

For ``--trials`` draws of the parameter-variation test (seed ``--seed``), each trial runs
the campaign the suite plans for the nominal quad (six sequential multisine records of
64 s periods, 1 settle + 3 measured, the velocity law in the loop, OSEM noise and
ground motion on, 1536 s simulated) on the *true* perturbed plant, estimates the FRF,
fits the suspension's fit parameters, re-designs the modal law on the fitted model and
judges it on the true plant (:mod:`quad_damping.design.retune`).

Targets (issue 16, 2-core machine):

* after re-tune 0 of 100 modal controllers unstable (nominal design: 25 of 100);
* the slowest 1/e time of the closed loop (every pole below the damping cutoff, so the
  test mass's slowest too) <= 10 s in every trial;
* identified frequencies of the 22 damped modes within 0.2 % (median) and 1 % (worst) of
  the true plant's, from <= 30 min of simulated campaign;
* one fit <= 60 s; the whole study <= 30 min wall.

Prints the figures and writes ``bench/results/retune.json`` (and the figures with
``--plots``).

    .venv/bin/python bench/bench_retune.py [--trials 100] [--workers 2] [--plots DIR]
"""

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

TARGETS = {"unstable": 0, "decay_time_s_max": 10.0, "mode_error_median_rel": 2e-3,
           "mode_error_max_rel": 1e-2, "campaign_s": 1800.0, "fit_s_max": 60.0,
           "elapsed_s": 1800.0}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--plots", default=None, metavar="DIR")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "retune.json"))
    a = ap.parse_args(argv)
    from quad_damping.design import retune
    from quad_damping.design.robustness import plot_pole_map, run_study
    la0 = os.getloadavg()[0]
    t0 = time.perf_counter()

    def tick(t):
        print(f"trial {t['index']:3d}: nominal {'UNSTABLE' if t['unstable_nominal'] else 'stable  '}"
              f" retuned {'UNSTABLE' if t['unstable_retuned'] else 'stable'} 1/e "
              f"{t['decay_time_s']:5.2f} s, worst mode error {max(t['mode_error_rel']):.1e}, "
              f"fit {t['fit_s']:.1f} s, trial {t['elapsed_s']:.0f} s", flush=True)
    rr = retune.run_retune(trials=a.trials, seed=a.seed, workers=a.workers, progress=tick)
    s = retune.summary(rr)
    m = s["modal_retuned"]
    # the same draws through the existing study: its modal count must be the nominal one
    base = run_study(trials=a.trials, seed=a.seed)
    nominal_unstable = base["unstable"]["parameter_variation"]["modal"]
    met = {"unstable": m["unstable"] <= TARGETS["unstable"],
           "decay_time_s_max": m["decay_time_s_max"] <= TARGETS["decay_time_s_max"],
           "mode_error_median_rel": m["mode_error_median_rel"] <= TARGETS["mode_error_median_rel"],
           "mode_error_max_rel": m["mode_error_max_rel"] <= TARGETS["mode_error_max_rel"],
           "campaign_s": m["campaign_s"] <= TARGETS["campaign_s"],
           "fit_s_max": m["fit_s_max"] <= TARGETS["fit_s_max"],
           "elapsed_s": m["elapsed_s"] <= TARGETS["elapsed_s"]}
    per = [{k: t[k] for k in ("index", "unstable_nominal", "unstable_retuned", "decay_time_s",
                              "decay_time_nominal_s", "max_real_retuned", "campaign_s",
                              "clipped", "sim_s", "fit_s", "elapsed_s")}
           | {"mode_error_max_rel": max(t["mode_error_rel"]),
              "fit_residual_rms": t["fit"]["residual_rms"],
              "fit_condition_number": t["fit"]["condition_number"]} for t in rr["trials"]]
    out = {"benchmark": "retune", "trials": a.trials, "seed": a.seed,
           "machine": {"python": platform.python_version(), "processor": platform.machine(),
                       "cpus": os.cpu_count()},
           "load_average_before": la0, "load_average_after": os.getloadavg()[0],
           "parameter_variation": {"modal": {"unstable": nominal_unstable, "trials": a.trials},
                                   **s},
           "targets": TARGETS, "met": met, "wall_s": time.perf_counter() - t0, "per_trial": per}
    if a.plots:
        os.makedirs(a.plots, exist_ok=True)
        nominal = base["poles"]["nominal"]["modal"]
        plot_pole_map(os.path.join(a.plots, "fig6_modal_nominal_design_perturbed.png"), nominal,
                      [t["poles_nominal"] for t in rr["trials"]],
                      f"modal, nominal design: {s['modal_nominal']['unstable']} of {a.trials} unstable")
        plot_pole_map(os.path.join(a.plots, "fig6_modal_retuned_perturbed.png"), nominal,
                      [t["poles_retuned"] for t in rr["trials"]],
                      f"modal, re-tuned after measurement: {m['unstable']} of {a.trials} unstable")
        retune.plot_modes(os.path.join(a.plots, "identified_vs_true_modes.png"), rr)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    from quad_damping.design.numerics import jsonable
    Path(a.out).write_text(json.dumps(jsonable(out), indent=1) + "\n")
    print(f"\nnominal modal design: {nominal_unstable} of {a.trials} unstable "
          f"(retune's own count {s['modal_nominal']['unstable']})")
    print(f"re-tuned: {m['unstable']} of {a.trials} unstable; slowest 1/e {m['decay_time_s_max']:.2f} s;"
          f" mode error median {m['mode_error_median_rel']:.1e}, worst {m['mode_error_max_rel']:.1e};"
          f" campaign {m['campaign_s']:.0f} s simulated; slowest fit {m['fit_s_max']:.1f} s;"
          f" study {m['elapsed_s']:.0f} s wall on {m['workers']} workers")
    print("targets: " + ", ".join(f"{k} {'met' if v else 'NOT met'}" for k, v in met.items()))
    print(f"wrote {a.out}")
    return 0 if all(met.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
