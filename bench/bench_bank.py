"""Per-sample cost of the six-channel filter bank (issue 3 benchmark).

A bank of six channels with 12 second-order sections each, between two dense 6 x 6
matrices (sensing and actuation), stepped one sample at a time as the damping node
does. Compared in the same run with the naive alternative: one
``scipy.signal.sosfilt`` call per channel per sample (with its state carried in
``zi``) plus the two matrix products.

Prints the figures and writes ``bench/results/bank.json``. Targets (issue 3):
median <= 20 us, p99 <= 60 us per sample.
"""

import json
import platform
import time
from pathlib import Path

import numpy as np
import scipy.signal as sig

from quad_damping.control.bank import FilterBank
from quad_damping.control.filters import Cascade, FilterModule, discretize

FS = 256.0
N_SAMPLES = 20000
N_NAIVE = 3000
TARGET_MEDIAN_US = 20.0
TARGET_P99_US = 60.0


def twelve_section_filter():
    """A 12-section cascade of the suite's kind: the interrupted law, the paper's
    low-pass and two more low-pass blocks (24 poles in all)."""
    law = FilterModule(zeros=[0.04, 2.0], poles=[0.75, 4.5], name="law")
    lp = FilterModule(zeros=[[9.5, 3], [9.8, 3], [9.8, 3]], poles=[[6, 3], [7, 4.5], [7.7, 7]],
                      gain_at_hz=0.0, name="lp")
    lp2 = FilterModule(zeros=[[12, 3], [14, 3], [16, 3], [18, 3]],
                       poles=[[5, 2], [8, 3], [11, 4], [13, 5]], gain_at_hz=0.0, name="lp2")
    lp3 = FilterModule(zeros=[[20, 2], [25, 2], [30, 2], [35, 2]],
                       poles=[[22, 1], [27, 1], [33, 1], [38, 1]], gain_at_hz=0.0, name="lp3")
    f = discretize(Cascade([law, lp, lp2, lp3]), FS)
    assert f.n_sections == 12, f.n_sections
    return f


def percentiles(t):
    t = np.asarray(t) * 1e6
    return {"median_us": float(np.median(t)), "p99_us": float(np.percentile(t, 99)),
            "mean_us": float(np.mean(t)), "max_us": float(np.max(t))}


def main():
    rng = np.random.default_rng(0)
    f = twelve_section_filter()
    S = np.eye(6) + 0.2 * rng.standard_normal((6, 6))
    A = np.eye(6) + 0.2 * rng.standard_normal((6, 6))
    bank = FilterBank([f] * 6, FS, S, A, gains=rng.uniform(0.5, 2.0, 6), output_limit=1.0)
    Y = rng.standard_normal((N_SAMPLES, 6)) * 1e-6
    for y in Y[:500]:          # warm-up
        bank.step(y)
    times = np.empty(N_SAMPLES)
    clock = time.perf_counter
    for i, y in enumerate(Y):
        t0 = clock()
        bank.step(y)
        times[i] = clock() - t0

    # naive: sosfilt once per channel per sample
    zi = np.zeros((6, f.n_sections, 2))
    g = bank.gains
    tn = np.empty(N_NAIVE)
    for i, y in enumerate(Y[:N_NAIVE]):
        t0 = clock()
        u = S @ y
        v = np.empty(6)
        for c in range(6):
            out, zi[c] = sig.sosfilt(f.sos, u[c:c + 1], zi=zi[c])
            v[c] = out[0]
        np.clip(A @ (g * v), -1.0, 1.0)
        tn[i] = clock() - t0

    res = {"benchmark": "bank_step", "fs_hz": FS, "channels": 6, "sections_per_channel": f.n_sections,
           "samples": N_SAMPLES, "bank": percentiles(times), "naive_sosfilt_per_sample": percentiles(tn),
           "targets": {"median_us": TARGET_MEDIAN_US, "p99_us": TARGET_P99_US},
           "python": platform.python_version(), "machine": platform.machine()}
    res["ratio_naive_over_bank_median"] = res["naive_sosfilt_per_sample"]["median_us"] / res["bank"]["median_us"]
    res["meets_targets"] = bool(res["bank"]["median_us"] <= TARGET_MEDIAN_US and res["bank"]["p99_us"] <= TARGET_P99_US)
    out = Path(__file__).resolve().parent / "results" / "bank.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1))
    b, n = res["bank"], res["naive_sosfilt_per_sample"]
    print(f"bank step (6 ch x {f.n_sections} SOS + 2 matrices): median {b['median_us']:.1f} us, "
          f"p99 {b['p99_us']:.1f} us (targets {TARGET_MEDIAN_US:.0f} / {TARGET_P99_US:.0f} us)")
    print(f"per-sample sosfilt: median {n['median_us']:.1f} us, p99 {n['p99_us']:.1f} us; "
          f"ratio {res['ratio_naive_over_bank_median']:.1f}x")
    print(f"wrote {out}")
    return res


if __name__ == "__main__":
    main()
