"""``quad-ident``: identification from measurement bags (docs/ident.md).

``quad-ident tf BAG [--suspension S] [--json] [--plots DIR] [--save FILE]`` estimates the
6x6 top-mass plant FRF from the bag's excitation records and prints a per-DOF table
(or the JSON of :meth:`~quad_damping.ident.frf.Frf.to_json`); ``--plots`` writes Bode
plots with the nominal sampled model overlaid.

``quad-ident fit BAG --suspension S --out FITTED.yaml [--json]`` fits S's
``fit_parameters`` to that FRF (:func:`quad_plant_sim.fit.fit_frf`) and writes the fitted
suspension (S plus ``adjustments`` and ``provenance``); ``quad-ident fit-modes MODES.json
--suspension S [--out FITTED.yaml]`` does the same from measured mode frequencies
(:func:`quad_plant_sim.fit.fit_modes`). ``--help`` needs no ROS.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

__all__ = ["main", "build_parser", "summary_rows", "summary_text", "write_plots"]


def build_parser():
    """The argument parser (subcommands ``tf``, ``fit``, ``fit-modes``)."""
    p = argparse.ArgumentParser(prog="quad-ident", description=(
        "Identification of the top-mass plant from measurement bags (docs/ident.md)."))
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    tf = sub.add_parser("tf", help="estimate the 6x6 top-mass FRF from a bag's excitation",
                        description="Estimate the 6x6 top-mass plant FRF (Euler drive -> "
                                    "Euler OSEM) from the excitation records of a bag.")
    tf.add_argument("bag", metavar="BAG", help="bag directory or storage file")
    tf.add_argument("--suspension", default=None, metavar="S",
                    help="suspension YAML path or name in config/ (default the aLIGO quad)")
    tf.add_argument("--namespace", default=None, metavar="NS",
                    help="suspension namespace of the topics (default: detected)")
    tf.add_argument("--order", type=int, default=2, metavar="K",
                    help="polynomial degree across adjacent lines for orthogonal "
                         "multisines (default 2)")
    tf.add_argument("--json", action="store_true", help="print the FRF as JSON")
    tf.add_argument("--plots", default=None, metavar="DIR", help="write Bode plots to DIR")
    tf.add_argument("--save", default=None, metavar="FILE",
                    help="write the FRF to FILE (.npz or .json)")
    tf.set_defaults(func=_cmd_tf)
    fit = sub.add_parser("fit", help="fit the suspension's physical parameters to a bag's FRF",
                         description="Estimate the FRF of a measurement bag (as 'tf' does) and "
                                     "fit the suspension's fit_parameters to it; write the "
                                     "fitted suspension file.")
    fit.add_argument("bag", metavar="BAG", help="bag directory or storage file")
    fit.add_argument("--suspension", default="quad_aligo.yaml", metavar="S",
                     help="the nominal suspension (YAML path or name in config/)")
    fit.add_argument("--out", required=True, metavar="FITTED.yaml",
                     help="fitted suspension file to write")
    fit.add_argument("--namespace", default=None, metavar="NS")
    fit.add_argument("--order", type=int, default=2, metavar="K",
                     help="as for 'tf' (orthogonal multisines)")
    fit.add_argument("--json", action="store_true", help="print the fit as JSON")
    fit.set_defaults(func=_cmd_fit)
    fm = sub.add_parser("fit-modes", help="fit the physical parameters to measured mode frequencies",
                        description="Fit the suspension's fit_parameters to a list of measured "
                                    "mode frequencies: MODES.json is a list of numbers [Hz] "
                                    "(matched to the model's modes by assignment), or of "
                                    "{\"f_hz\": F, \"mode\": NAME_OR_INDEX, \"sigma_rel\": S}.")
    fm.add_argument("modes", metavar="MODES.json")
    fm.add_argument("--suspension", default="quad_aligo.yaml", metavar="S")
    fm.add_argument("--out", default=None, metavar="FITTED.yaml",
                    help="fitted suspension file to write (default: none)")
    fm.add_argument("--json", action="store_true")
    fm.set_defaults(func=_cmd_fit_modes)
    return p


def _dof_lines(data):
    """{dof: sorted excited line frequencies [Hz]} over the bag's records."""
    from quad_msgs_tools.conventions import DOFS
    out = {d: [] for d in DOFS}
    for r in data.records:
        for d, f in dict(r.event.get("lines_hz") or {}).items():
            if d in out:
                out[d].extend(float(x) for x in f)
    return {d: sorted(set(v)) for d, v in out.items()}


def summary_rows(frf, dof_lines=None):
    """Per DOF: band [Hz], lines, median coherence, median relative std of the diagonal.

    Returns
    -------
    list of dict
        ``dof``, ``band_hz`` ([lo, hi] of the excited lines, else of the estimate),
        ``lines``, ``median_coherence`` (output DOF), ``median_rel_std`` (std / |G| of
        the diagonal element).
    """
    rows = []
    for i, d in enumerate(frf.dofs):
        lines = (dof_lines or {}).get(d) or []
        band = [min(lines), max(lines)] if lines else \
            [float(frf.freqs_hz.min()), float(frf.freqs_hz.max())]
        g = np.abs(frf.G[:, i, i])
        rel = np.divide(frf.std[:, i, i], g, out=np.full(g.shape, np.inf), where=g > 0)
        rows.append({"dof": d, "band_hz": band, "lines": len(lines) or int(frf.freqs_hz.size),
                     "median_coherence": float(np.median(frf.coherence[:, i])),
                     "median_rel_std": float(np.median(rel))})
    return rows


def summary_text(frf, rows):
    """The table :func:`main` prints."""
    m = frf.meta
    head = (f"{frf.method}: {frf.freqs_hz.size} frequencies, {m.get('records', 1)} record(s), "
            f"grouping {m.get('grouping', '-')}, fs {m.get('fs_hz', float('nan')):g} Hz")
    lines = [head, f"{'DOF':<4}{'band [Hz]':>18}{'lines':>7}{'coh (median)':>14}"
                   f"{'rel. std diag':>15}"]
    for r in rows:
        lo, hi = r["band_hz"]
        lines.append(f"{r['dof']:<4}{lo:>8.3f} - {hi:<7.3f}{r['lines']:>7d}"
                     f"{r['median_coherence']:>14.3f}{r['median_rel_std']:>15.2e}")
    return "\n".join(lines)


def write_plots(frf, out_dir, model=None, fs=None):
    """Bode plots of the diagonal (magnitude, phase) and the 6x6 magnitudes, with the
    nominal sampled model (:func:`~quad_damping.ident.frf.sampled_plant_frf`) overlaid.

    Returns
    -------
    list of pathlib.Path
        ``tf_diagonal.png``, ``tf_matrix.png``.
    """
    from pathlib import Path

    from quad_damping.design.plotting import pyplot
    from .frf import sampled_plant_frf
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    f = frf.freqs_hz
    fm = gm = None
    if model is not None and fs:
        fm = np.geomspace(max(f.min() * 0.8, 1e-3), min(f.max() * 1.25, 0.49 * fs), 800)
        gm = sampled_plant_frf(model, fm, fs)
    n = len(frf.dofs)
    fig, ax = plt.subplots(2, n, figsize=(3.2 * n, 6), sharex=True, squeeze=False)
    for i, d in enumerate(frf.dofs):
        g, s = frf.G[:, i, i], frf.std[:, i, i]
        a = ax[0, i]
        a.errorbar(f, np.abs(g), yerr=s, fmt=".", ms=3, lw=0.8, label="measured")
        if gm is not None:
            a.loglog(fm, np.abs(gm[:, i, i]), "k-", lw=0.8, label="model (ZOH)")
            ax[1, i].semilogx(fm, np.degrees(np.angle(gm[:, i, i])), "k-", lw=0.8)
        a.set(xscale="log", yscale="log", title=f"{d} -> {d}")
        ax[1, i].semilogx(f, np.degrees(np.angle(g)), ".", ms=3)
        ax[1, i].set(xlabel="frequency [Hz]", ylim=(-185, 185))
    ax[0, 0].set_ylabel("|G| [m/N, rad/(N m)]")
    ax[1, 0].set_ylabel("phase [deg]")
    ax[0, 0].legend(fontsize=7)
    fig.tight_layout()
    p1 = out / "tf_diagonal.png"
    fig.savefig(p1, dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(n, n, figsize=(2.4 * n, 2.0 * n), sharex=True, squeeze=False)
    for i in range(n):
        for j in range(n):
            a = ax[i, j]
            a.loglog(f, np.abs(frf.G[:, i, j]), ".", ms=2)
            if gm is not None:
                a.loglog(fm, np.abs(gm[:, i, j]), "k-", lw=0.6)
            a.tick_params(labelsize=6)
            if i == 0:
                a.set_title(f"in {frf.dofs[j]}", fontsize=8)
            if j == 0:
                a.set_ylabel(f"out {frf.dofs[i]}", fontsize=8)
    fig.tight_layout()
    p2 = out / "tf_matrix.png"
    fig.savefig(p2, dpi=100)
    plt.close(fig)
    return [p1, p2]


def _cmd_tf(ns):
    from .bagdata import estimate_from_bag, load_bag
    data = load_bag(ns.bag, suspension=ns.suspension, namespace=ns.namespace)
    frf = estimate_from_bag(data, order=ns.order)
    frf.meta["bag"] = str(ns.bag)
    frf.meta["suspension"] = ns.suspension or "quad_aligo.yaml"
    rows = summary_rows(frf, _dof_lines(data))
    if ns.save:
        frf.save(ns.save)
    plots = []
    if ns.plots:
        from quad_plant_sim import suspension as qsus
        sus = qsus.load(ns.suspension or qsus.DEFAULT_SUSPENSION)
        plots = write_plots(frf, ns.plots, model=sus.model, fs=data.fs)
    if ns.json:
        doc = frf.to_json()
        doc["summary"] = rows
        doc["plots"] = [str(p) for p in plots]
        print(json.dumps(doc))
    else:
        print(summary_text(frf, rows))
        for p in plots:
            print(f"plot: {p}")
    return 0


def _fit_text(res, out=None):
    """A few lines: the fitted parameters (value +- stderr, nominal) and the residual."""
    lines = [f"{res.method} fit: residual rms {res.residual_rms:.3g}, condition number "
             f"{res.condition_number:.3g} ({'identified' if res.identified else 'NOT all identified: the prior holds the weak directions'}), "
             f"{res.iterations} evaluations, {res.elapsed_s:.1f} s"]
    for name, p in res.parameters.items():
        lines.append(f"  {name:32s} {p['value']:+.6g} +- {p['stderr']:.2g} (nominal {p['nominal']:+.6g})")
    for n in res.notes:
        lines.append(f"  note: {n}")
    if out:
        lines.append(f"wrote {out}")
    return "\n".join(lines)


def _cmd_fit(ns):
    import datetime
    import warnings
    from quad_plant_sim import suspension as qsus
    from quad_plant_sim.fit import fit_frf, write_fitted
    from .bagdata import estimate_from_bag, load_bag
    sus = qsus.load(ns.suspension)
    data = load_bag(ns.bag, suspension=ns.suspension, namespace=ns.namespace)
    frf = estimate_from_bag(data, order=ns.order)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")     # the result carries the notes
        res = fit_frf(sus, frf.freqs_hz, frf.G, std=frf.std, fs=data.fs)
    out = write_fitted(sus, res, ns.out, provenance={
        "bag": str(ns.bag), "tool": "quad-ident fit",
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "sample_rate_hz": data.fs})
    if ns.json:
        doc = res.to_dict()
        doc["fitted"] = str(out)
        doc["frf"] = {"lines": int(frf.freqs_hz.size), "records": len(data.records)}
        print(json.dumps(doc))
    else:
        print(_fit_text(res, out))
    return 0


def _read_modes(path):
    try:
        with open(path) as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot read a JSON list of modes: {exc}") from None
    if isinstance(doc, dict) and "modes" in doc:
        doc = doc["modes"]
    if not isinstance(doc, list) or not doc:
        raise ValueError(f"{path}: expected a non-empty JSON list of frequencies or objects")
    f, labels, sig = [], [], []
    for i, m in enumerate(doc):
        if isinstance(m, (int, float)) and not isinstance(m, bool):
            f.append(float(m))
            labels.append(None)
            sig.append(None)
        elif isinstance(m, dict) and isinstance(m.get("f_hz"), (int, float)):
            f.append(float(m["f_hz"]))
            labels.append(m.get("mode"))
            sig.append(m.get("sigma_rel"))
        else:
            raise ValueError(f"{path}: modes[{i}] must be a number [Hz] or {{\"f_hz\": ...}}, "
                             f"got {m!r}")
    if not all(np.isfinite(f)) or min(f) <= 0:
        raise ValueError(f"{path}: every frequency must be a finite number > 0 Hz")
    if any(x is not None for x in labels) and any(x is None for x in labels):
        raise ValueError(f"{path}: label every mode or none")
    return (np.array(f), None if labels[0] is None else labels,
            None if any(x is None for x in sig) else np.array(sig, dtype=float))


def _cmd_fit_modes(ns):
    import datetime
    import warnings
    from quad_plant_sim import suspension as qsus
    from quad_plant_sim.fit import fit_modes, write_fitted
    sus = qsus.load(ns.suspension)
    f, labels, sig = _read_modes(ns.modes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fit_modes(sus, f, labels=labels, sigma_rel=sig)
    out = None
    if ns.out:
        out = write_fitted(sus, res, ns.out, provenance={
            "tool": "quad-ident fit-modes", "notes": f"modes from {ns.modes}",
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")})
    if ns.json:
        doc = res.to_dict()
        doc["fitted"] = None if out is None else str(out)
        print(json.dumps(doc))
    else:
        print(_fit_text(res, out))
    return 0


def main(args=None):
    """Entry point: 0 on success, 2 on a bad bag or bad input (one line on stderr)."""
    ns = build_parser().parse_args(args)
    from quad_plant_sim.config import ConfigError
    from .frf import IdentError
    try:
        return ns.func(ns)
    except (IdentError, ConfigError, ValueError, OSError) as exc:
        print(f"quad-ident: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
