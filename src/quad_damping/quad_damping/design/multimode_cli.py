"""``quad-design velocity-sweep`` and ``quad-design multimode``: the multi-mode study's subcommands.

Their options are listed in :mod:`quad_damping.design.cli`, which adds them to its parser;
the studies themselves are in :mod:`quad_damping.design.multimode_study`.
"""

import json
import sys
import time
from pathlib import Path

from quad_msgs_tools.conventions import DOFS

from quad_damping.control import load_design
from quad_damping.design import multimode_study as ms
from quad_damping.design.cli_common import add_suspension_arguments, designs_of, suspension_of
from quad_damping.design.numerics import jsonable

__all__ = ["add_subcommands"]


def add_subcommands(subparsers):
    """Add ``velocity-sweep`` and ``multimode`` to the ``quad-design`` argument parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        What ``ArgumentParser.add_subparsers`` returned.
    """
    v = subparsers.add_parser("velocity-sweep", help="Fig. 7: velocity damping sweep on the x modes")
    v.add_argument("--json", action="store_true", help="print JSON")
    v.add_argument("--plots", metavar="DIR", help="write PNG figures to DIR")
    add_suspension_arguments(v)
    v.set_defaults(func=_velocity_sweep)
    m = subparsers.add_parser("multimode", help="Table II: the four multi-mode laws for a DOF")
    m.add_argument("--dof", choices=list(DOFS) + ["all"], default="Y")
    m.add_argument("--json", action="store_true", help="print JSON")
    m.add_argument("--plots", metavar="DIR", help="write PNG figures to DIR")
    m.add_argument("--write", action="store_true",
                   help="re-run the design and save it to config/multimode_design.yaml (or "
                        "the bundle's file with --suspension/--designs)")
    add_suspension_arguments(m, designs=True)
    m.set_defaults(func=_multimode)


def _velocity_sweep(args):
    """``quad-design velocity-sweep``: returns the exit code."""
    sus = suspension_of(args)
    res = ms.velocity_sweep(None if sus.is_default else sus.model)
    if args.plots:
        d = Path(args.plots)
        d.mkdir(parents=True, exist_ok=True)
        ms.plot_velocity_sweep(res, d / "fig7_velocity_sweep.png")
    if args.json:
        print(json.dumps(jsonable(res), indent=1))
    else:
        o = res["optimum"]
        print(f"velocity damping at {sus.top}, the {len(sus.stages)} x modes (Fig. 7)")
        print(f"  optimum: c = {o['damping_kg_per_s']:.0f} kg/s, settling (2 %) "
              f"{o['settling_time_s']:.1f} s, 1/e decay {o['decay_time_s']:.2f} s")
        print(f"  paper:   settling {res['paper']['settling_time_s']} s, decay "
              f"{res['paper']['decay_time_s']} s, quoted {res['paper']['damping_kg_per_s']} kg/s")
        print(f"  {res['difference']}")
    return 0


def _multimode(args):
    """``quad-design multimode``: returns the exit code."""
    dofs = list(DOFS) if args.dof == "all" else [args.dof]
    sus = suspension_of(args)
    design_file = designs_of(args, sus, "multimode")      # None: config/'s (the quad)
    model = None if sus.is_default else sus.model
    geometry = None if sus.is_default else sus.geometry
    if args.write:
        t0 = time.perf_counter()
        inputs = ms.load_inputs(design_file)
        try:
            old = load_design(design_file).get("designs") or {}
        except Exception:  # noqa: BLE001 - a first write has no designs yet
            old = {}
        new = ms.design_all(model=model, dofs=dofs, inputs=inputs, saved=old,
                            suspension=None if sus.is_default else str(sus.path))
        elapsed = time.perf_counter() - t0
        for law, per in new.items():
            old.setdefault(law, {}).update(per)
        path = ms.write_design(old, design_file)
        print(f"wrote {path} ({elapsed:.1f} s of design)", file=sys.stderr)
    reports = ms.multimode_report(dofs, designs=design_file, model=model, geometry=geometry)
    if args.plots:
        d = Path(args.plots)
        d.mkdir(parents=True, exist_ok=True)
        for dof in dofs:
            ms.plot_open_loops(model, dof, d / f"fig8_open_loop_{dof}.png", designs=design_file)
            ms.plot_noise(model, dof, d / f"fig9_noise_{dof}.png", designs=design_file)
    if args.json:
        out = reports[0] if len(reports) == 1 else {"dofs": reports}
        print(json.dumps(jsonable(out), indent=1))
        return 0
    for rep in reports:
        print(f"DOF {rep['dof']}: settling to 2 % after a unit sensor impulse, at the test mass "
              "(all six loops closed)")
        print(f"  {'law':<26}{'settle s':>10}{'1/e s':>8}{'PM deg':>8}{'MM':>6}{'noise@10Hz':>12}"
              f"{'limit':>10}")
        rows = list(rep["laws"].items())
        if ms.GENERIC_LP_VARIANT in rep:
            rows.append(("interrupted, generic LP", rep[ms.GENERIC_LP_VARIANT]))
        for law, e in rows:
            pm, mm = e["phase_margin_deg"], e.get("modulus_margin")
            print(f"  {law:<26}{e['settling_time_s']:>10.1f}{e['decay_time_s']:>8.1f}"
                  f"{(pm if pm is not None else float('nan')):>8.1f}"
                  f"{(mm if mm is not None else float('nan')):>6.2f}{e['noise_at_10hz']:>12.2e}"
                  f"{e['noise_limit_at_10hz']:>10.1e}")
        print(f"  {rep['difference']}")
    return 0
