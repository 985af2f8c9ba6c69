"""``quad-model``: print the modes of a suspension model and plot its transfer functions.

Usage::

    quad-model modes [--suspension S] [--json] [--perturb-seed N]
    quad-model plot --out DIR [--suspension S] [--fmin HZ] [--fmax HZ] [--points N]

``S`` is a suspension YAML path or a name in ``config/`` (default the aLIGO quad;
``--config`` is the older spelling). ``modes --json`` prints ``{"config": ..., "name",
"stages", "osems", "damped_below_hz", "damped_modes", "modes": [{"frequency_hz",
"family", "dominant"}, ...]}`` with ``family`` one of ``L/P``, ``T/R``, ``Y``, ``V`` and
``dominant`` the channel with the largest share of the mode's kinetic energy. A bad
configuration (the suspension file or its OSEM layout) prints its error (naming the
field) and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

__all__ = ["main", "mode_table", "KEY_TRANSFER_FUNCTIONS", "write_bode_plots"]

#: (input, output) pairs plotted by ``quad-model plot``, when both exist in the model;
#: ``TOP`` and ``BOTTOM`` stand for the model's first and last stage.
KEY_TRANSFER_FUNCTIONS = (
    ("TOP.L", "TOP.L"), ("TOP.L", "BOTTOM.L"), ("TOP.P", "BOTTOM.P"), ("TOP.Y", "BOTTOM.Y"),
    ("TOP.T", "BOTTOM.T"), ("TOP.V", "BOTTOM.V"), ("TOP.R", "BOTTOM.R"),
    ("SP.L", "BOTTOM.L"), ("SP.V", "BOTTOM.V"),
)


def mode_table(model):
    """Rows ``{"frequency_hz", "family", "dominant"}`` of a model's modes, ascending."""
    return [{"frequency_hz": m.frequency_hz, "family": m.family, "dominant": m.dominant}
            for m in model.modes()]


def _key_pairs(model):
    top, bottom = model.stages[0], model.stages[-1]
    pairs = []
    for i, o in KEY_TRANSFER_FUNCTIONS:
        i = i.replace("TOP", top)
        o = o.replace("TOP", top).replace("BOTTOM", bottom)
        if (i in model.dof_names or i in model.suspoint_names) and o in model.dof_names:
            if (i, o) not in pairs:
                pairs.append((i, o))
    return pairs


def write_bode_plots(model, out_dir, fmin=0.05, fmax=50.0, n=2000):
    """Write one PNG Bode plot per key transfer function and an overview.

    Parameters
    ----------
    model : SuspensionModel
    out_dir : str or pathlib.Path
        Created if missing.
    fmin, fmax : float
        Frequency range [Hz].
    n : int
        Number of log-spaced frequencies.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    f = np.logspace(np.log10(fmin), np.log10(fmax), n)
    pairs = _key_pairs(model)
    inputs = sorted({i for i, _ in pairs}, key=lambda s: (s.startswith("SP"), s))
    outputs = sorted({o for _, o in pairs})
    h = model.frequency_response(f, inputs, outputs)
    modes = model.frequencies_hz()
    written = []
    unit_in = {"L": "N", "T": "N", "V": "N", "R": "N m", "P": "N m", "Y": "N m"}
    unit_out = {"L": "m", "T": "m", "V": "m", "R": "rad", "P": "rad", "Y": "rad"}
    fig_all, ax_all = plt.subplots(figsize=(9, 6))
    for i, o in pairs:
        resp = h[:, outputs.index(o), inputs.index(i)]
        din, dout = i.split(".")[1], o.split(".")[1]
        uin = ("m" if din in "LTV" else "rad") if i.startswith("SP") else unit_in[din]
        fig, (am, ap) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        am.loglog(f, np.abs(resp))
        for fm in modes:
            am.axvline(fm, color="0.85", lw=0.5, zorder=0)
        am.set_ylabel(f"|{o}/{i}| [{unit_out[dout]}/{uin}]")
        am.grid(True, which="both", alpha=0.3)
        am.set_title(f"{model.spec.name}: {i} -> {o}")
        ap.semilogx(f, np.degrees(np.unwrap(np.angle(resp))))
        ap.set_ylabel("phase [deg]")
        ap.set_xlabel("frequency [Hz]")
        ap.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        path = out / f"bode_{i.replace('.', '')}_to_{o.replace('.', '')}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
        if not i.startswith("SP"):
            ax_all.loglog(f, np.abs(resp), label=f"{i} -> {o}")
    ax_all.set_xlabel("frequency [Hz]")
    ax_all.set_ylabel("magnitude [m/N or rad/(N m)]")
    ax_all.set_title(f"{model.spec.name}: top-mass drive to each stage")
    ax_all.grid(True, which="both", alpha=0.3)
    ax_all.legend(fontsize=8)
    fig_all.tight_layout()
    path = out / "bode_overview.png"
    fig_all.savefig(path, dpi=110)
    plt.close(fig_all)
    written.append(path)
    return written


def _build(args):
    from .suspension import load
    sus = load(args.suspension)
    model = sus.model
    seed = getattr(args, "perturb_seed", None)
    if seed is not None and seed >= 0:          # -1: the nominal plant (as the simulator)
        model = model.perturbed(seed)
    return sus, model


def main(argv=None):
    """Entry point of the ``quad-model`` console script; returns the exit status."""
    from .config import ConfigError

    parser = argparse.ArgumentParser(prog="quad-model", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p_modes = sub.add_parser("modes", help="print the mode table")
    p_plot = sub.add_parser("plot", help="write PNG Bode plots of key transfer functions")
    for p in (p_modes, p_plot):
        p.add_argument("--suspension", "--config", dest="suspension", default="quad_aligo.yaml",
                       help="suspension YAML (path or name in config/; default the aLIGO quad)")
    p_modes.add_argument("--json", action="store_true", help="print JSON")
    p_modes.add_argument("--perturb-seed", type=int, default=None,
                         help="use the paper's random perturbation drawn with this seed "
                              "(the simulator's perturb_seed; -1 = the nominal plant)")
    p_plot.add_argument("--out", required=True, help="output directory")
    p_plot.add_argument("--fmin", type=float, default=0.05, help="lowest frequency [Hz]")
    p_plot.add_argument("--fmax", type=float, default=50.0, help="highest frequency [Hz]")
    p_plot.add_argument("--points", type=int, default=2000, help="frequencies per curve")
    args = parser.parse_args(argv)

    try:
        sus, model = _build(args)
    except (ConfigError, OSError) as exc:
        print(f"quad-model: error: {exc}", file=sys.stderr)
        return 2

    if args.command == "modes":
        rows = mode_table(model)
        cut = sus.damped_below_hz
        n_damped = sus.damped_modes(model.frequencies_hz())
        if args.json:
            doc = {"config": model.spec.source, "name": model.spec.name,
                   "stages": list(model.stages), "osems": list(sus.geometry.names),
                   "osem_layout": str(sus.osem_path), "damped_below_hz": cut,
                   "damped_modes": n_damped, "modes": rows}
            if model.perturbation:
                doc["perturbation"] = model.perturbation
            print(json.dumps(doc, indent=2))
        else:
            print(f"# {model.spec.name} ({model.spec.source}): {len(rows)} modes"
                  + (f", perturbed (seed {args.perturb_seed})" if model.perturbation else ""))
            print(f"# stages {' '.join(model.stages)}; OSEMs {' '.join(sus.geometry.names)} "
                  f"on {sus.top} ({sus.osem_path.name}); damped: {n_damped} modes"
                  + (f" (below {cut:g} Hz)" if cut is not None else " (no cutoff set)"))
            print(f"{'#':>3} {'frequency [Hz]':>15} {'family':>7} {'dominant':>9} {'damped':>7}")
            for k, r in enumerate(rows, 1):
                damped = "yes" if cut is None or r["frequency_hz"] < cut else "no"
                print(f"{k:3d} {r['frequency_hz']:15.4f} {r['family']:>7} "
                      f"{r['dominant']:>9} {damped:>7}")
        return 0

    if not (0 < args.fmin < args.fmax) or args.points < 2:
        print("quad-model: error: need 0 < --fmin < --fmax and --points >= 2",
              file=sys.stderr)
        return 2
    files = write_bode_plots(model, args.out, args.fmin, args.fmax, args.points)
    for p in files:
        print(p)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
