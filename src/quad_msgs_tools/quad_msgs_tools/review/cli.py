"""``quad-review BAG [--json] [--report DIR] [--budget [FILE]]``: review a recorded run."""

import argparse
import sys

from ..bag import BagError
from .budget import BudgetError, BudgetSet, CommandProvider, load_budgets
from .config import ReviewConfigError, load_review_config
from .core import review_bag
from .report import summary_text, to_json, write_report

__all__ = ["main", "build_parser"]


def build_parser():
    """The command-line parser of ``quad-review``."""
    p = argparse.ArgumentParser(
        prog="quad-review",
        description="Review a rosbag2 of the quad damping suite: events, settling, rms, "
                    "spectra vs Table I, states, latency, missed cycles.")
    p.add_argument("bag", help="bag directory (or a .mcap / .db3 file)")
    p.add_argument("--json", action="store_true",
                   help="print the results as JSON on stdout instead of the summary")
    p.add_argument("--report", metavar="DIR",
                   help="write PNG figures and a self-contained index.html into DIR")
    p.add_argument("--namespace", help="suspension namespace (default: detected, e.g. /quad)")
    p.add_argument("--config", help="review settings YAML (default: config/review.yaml)")
    p.add_argument("--progress", choices=("auto", "on", "off"), default="auto",
                   help="progress bar on stderr (auto: only on a terminal)")
    p.add_argument("--budget", nargs="?", const="", default=None, metavar="FILE",
                   help="compare the noise-only test-mass ASD with the noise budget of the "
                        "law and gain state that ran: FILE from `quad-design budget --json` "
                        "(one budget or a set); without FILE `quad-design` is asked for each")
    return p


def main(args=None):
    """Entry point. Returns 0 when the bag was reviewed (possibly with problems listed),
    2 when it could not be read at all or the settings are invalid."""
    ns = build_parser().parse_args(args)
    progress = {"on": True, "off": False}.get(ns.progress, sys.stderr.isatty())
    try:
        cfg = load_review_config(ns.config)
        budgets = None
        if ns.budget is not None:
            budgets = (BudgetSet(load_budgets(ns.budget), source=ns.budget) if ns.budget
                       else CommandProvider())
        res, rv = review_bag(ns.bag, config=cfg, namespace=ns.namespace, progress=progress,
                             budgets=budgets)
    except (BagError, ReviewConfigError, BudgetError) as exc:
        print(f"quad-review: {exc}", file=sys.stderr)
        return 2
    if ns.report:
        page = write_report(res, rv, ns.report)
        res["report"] = str(page)
    if ns.json:
        print(to_json(res))
    else:
        print(summary_text(res))
        if ns.report:
            print(f"report: {res['report']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
