#!/usr/bin/env python3
"""Noise models: broken power-law fit of the measured ground ASD, ASD accuracy and cost
of the streaming generator.

1. Fits the continuous broken power law (config/noise.yaml, ``broken_power_law``) to the
   measured suspension-point L ASD over 0.1-30 Hz and prints the bands (a, b, edges)
   and the rms log10 error.
2. Synthesises, at the simulator's rate (default 512 Hz), a long record of OSEM noise,
   measured ground L and power-law ground L, and compares the Welch ASD (Hann,
   256 s segments, 50 % overlap) with the target in 1/10-decade bands, 0.1-30 Hz:
   maximum |ratio - 1| per model.
3. Times ``next(n)`` of one generator (throughput, and the cost of one segment).

Prints the figures, writes bench/results/noise.json and a plot
bench/results/noise_asd.png.

Usage: .venv/bin/python bench/bench_noise.py [--fs 512] [--hours 4]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from quad_plant_sim import noise as nz


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fs", type=float, default=512.0, help="sample rate [Hz]")
    ap.add_argument("--hours", type=float, default=4.0, help="record length [h]")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "noise.json"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)

    cfg = nz.load_noise_config()
    bpl = cfg["suspoint"]["broken_power_law"]
    fd, ad = nz.load_suspoint_data()
    t = time.perf_counter()
    fit = nz.fit_broken_power_law(fd, ad, bpl["initial_breaks_hz"], tuple(bpl["fit_band_hz"]))
    t_fit = time.perf_counter() - t
    edges = [bpl["fit_band_hz"][0]] + fit.breaks.tolist() + [bpl["fit_band_hz"][1]]
    print(f"broken power-law fit of the measured L ASD, {edges[0]}-{edges[-1]} Hz "
          f"({t_fit * 1e3:.0f} ms): rms log10 error {fit.rms_log10_error:.3f} "
          f"(factor {10 ** fit.rms_log10_error:.2f})")
    for lo, hi, a, b in zip(edges[:-1], edges[1:], fit.amplitudes, fit.slopes):
        print(f"  {lo:7.3f} - {hi:7.3f} Hz: asd = {a:.3e} * f^-({b:.3f})")

    fs = args.fs
    n = int(args.hours * 3600 * fs)
    nperseg = int(2 ** np.ceil(np.log2(256 * fs)))
    models = {
        "osem": nz.osem_noise_asd,
        "suspoint_L_measured": lambda f: nz.suspoint_asd(f, "L", model="measured"),
        "suspoint_L_power_law": lambda f: nz.suspoint_asd(f, "L", model="broken_power_law"),
    }
    verify, curves = {}, {}
    for name, asd in models.items():
        t = time.perf_counter()
        x = nz.NoiseGenerator(asd, fs, args.seed).next(n)
        t_gen = time.perf_counter() - t
        f, a = nz.welch_asd(x, fs, nperseg)
        c, r = nz.band_average_ratio(f, a, asd, 0.1, 30.0, bands_per_decade=10)
        verify[name] = {"max_abs_ratio_minus_1": float(np.max(np.abs(r - 1))),
                        "band_centres_hz": c.tolist(), "ratio": r.tolist(),
                        "generate_s": t_gen}
        curves[name] = (f, a, asd)
        print(f"{name}: {n} samples ({args.hours:g} h at {fs:g} Hz) in {t_gen:.1f} s; "
              f"Welch ({nperseg} samples, {2 * n // nperseg - 1} averages) vs target, "
              f"0.1-30 Hz in 1/10-decade bands: max |ratio - 1| = "
              f"{verify[name]['max_abs_ratio_minus_1']:.3f}")

    g = nz.NoiseGenerator(nz.osem_noise_asd, fs, 2)
    g.next(1)
    t = time.perf_counter()
    g.next(g.hop)                  # exactly one new segment
    t_seg = time.perf_counter() - t
    t = time.perf_counter()
    reps = 2000
    for _ in range(reps):
        g.next(1)
    t_one = (time.perf_counter() - t) / reps
    print(f"generator at {fs:g} Hz: segment {g.nseg} samples, one hop block "
          f"(new segment) {t_seg * 1e3:.1f} ms, next(1) {t_one * 1e6:.1f} us")

    res = {"benchmark": "noise", "fs_hz": fs, "record_samples": n, "welch_nperseg": nperseg,
           "broken_power_law_fit": fit.as_dict(), "fit_s": t_fit, "verify": verify,
           "segment_samples": g.nseg, "hop_block_with_new_segment_s": t_seg,
           "next1_s": t_one}
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {out}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5))
    for name, (f, a, asd) in curves.items():
        m = (f >= 0.05) & (f <= 50)
        line, = ax.loglog(f[m], a[m], lw=0.6, alpha=0.7, label=f"{name} (synthesised)")
        ax.loglog(f[m], asd(f[m]), color=line.get_color(), lw=1.5, ls="--")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("ASD [m/sqrt(Hz)]")
    ax.set_title("Noise models (dashed: target)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    png = out.with_name("noise_asd.png")
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")
    return res


if __name__ == "__main__":
    main()
