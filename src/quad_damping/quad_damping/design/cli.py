"""``quad-design``: design studies of the damping laws (command-line entry point).

Always present (:mod:`quad_damping.design.multimode_cli`):

``velocity-sweep [--json] [--plots DIR]``
    Fig. 7: velocity damping at M0 on the four x modes.
``multimode --dof L|T|V|R|P|Y|all [--json] [--plots DIR] [--write]``
    Table II for a DOF (or all) from the saved designs; ``--write`` re-runs the design
    and saves it to ``config/multimode_design.yaml`` first.

Other modules add their own subcommands: ``quad_damping.design.modal_study``,
``quad_damping.design.report`` and ``quad_damping.design.bundle`` (``bundle --suspension S
--out DIR [--json]``: every law designed for one suspension) are imported if present and
their ``add_subcommands(subparsers)`` is called (a missing module is skipped; any other
error propagates). Every study takes ``--suspension S`` (a YAML path or a name in
``config/``; default the aLIGO quad).
"""

import argparse
import importlib
import sys

from quad_damping.design import multimode_cli

__all__ = ["main", "build_parser"]

EXTENSIONS = ("quad_damping.design.modal_study", "quad_damping.design.report",
              "quad_damping.design.bundle", "quad_damping.design.budget")


def build_parser():
    """The argparse parser with the multi-mode and the extensions' subcommands.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = argparse.ArgumentParser(prog="quad-design", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    multimode_cli.add_subcommands(sub)
    for name in EXTENSIONS:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        mod.add_subcommands(sub)
    return p


def main(argv=None):
    """Entry point of ``quad-design``; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as exc:
        print(f"quad-design: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
