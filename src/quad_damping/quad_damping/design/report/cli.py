"""The ``quad-design report`` subcommand (argparse) and its stand-alone entry point."""

import argparse
import sys
from pathlib import Path

from quad_damping.design.report.common import ReportError
from quad_damping.design.report.outputs import update_docs, write_report

__all__ = ["add_subcommands", "run_report", "main"]


def add_subcommands(subparsers):
    """Add ``report`` to the ``quad-design`` argument parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``add_subparsers()`` object of the ``quad-design`` parser.

    Returns
    -------
    argparse.ArgumentParser
        The ``report`` subparser (its ``func`` default is :func:`run_report`).
    """
    p = subparsers.add_parser(
        "report", help="re-run every design study and write the paper-reproduction report",
        description="Re-run the design studies (modes, Fig. 7 velocity sweep, multi-mode designs, "
                    "modal R sweeps, robustness) and write DIR/report.html, DIR/report.json, "
                    "DIR/*.png and DIR/paper_comparison.md.")
    p.add_argument("dir", metavar="DIR", help="output directory (created)")
    p.add_argument("--trials", type=int, default=None,
                   help="robustness trials per test (default 100, or 10 with --quick)")
    p.add_argument("--seed", type=int, default=0, help="seed of the robustness draws (default 0)")
    p.add_argument("--quick", action="store_true",
                   help="modal study at the configured R (no re-optimisation, coarse x sweep), "
                        "saved multi-mode designs if complete, 10 trials")
    p.add_argument("--update-docs", action="store_true",
                   help="copy the key figures to docs/figures/ and the table to docs/paper_comparison.md")
    p.add_argument("--docs-dir", default=None, help="docs directory for --update-docs (default the repo's docs/)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.add_argument("--suspension", default=None, metavar="S",
                   help="suspension YAML path or name in config/ (default the aLIGO quad; "
                        "another one is studied with its own design bundle, and compared "
                        "with the paper's quad figures)")
    p.set_defaults(func=run_report)
    return p


def run_report(args):
    """Run ``quad-design report``: write the report and, with ``--update-docs``, copy it.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed by the parser of :func:`add_subcommands` (``dir``, ``trials``, ``seed``,
        ``quick``, ``update_docs``, ``docs_dir``, ``quiet``).

    Returns
    -------
    int
        Exit code: 0 ok, 1 a study failed (everything else is written), 2 bad input.
    """
    trials = args.trials if args.trials is not None else (10 if args.quick else 100)
    if trials < 1:
        print(f"error: --trials must be >= 1, got {trials}", file=sys.stderr)
        return 2
    say = None if args.quiet else (lambda s: print(s, file=sys.stderr, flush=True))
    cmd = " ".join(["quad-design report", str(args.dir)] + (["--quick"] if args.quick else [])
                   + [f"--trials {trials}", f"--seed {args.seed}"]
                   + (["--update-docs"] if args.update_docs else []))
    try:
        doc = write_report(args.dir, trials=trials, seed=args.seed, quick=args.quick, progress=say,
                           command=cmd, suspension=getattr(args, "suspension", None))
    except (ReportError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.dir)
    rows = doc["comparison"]
    failed = doc["meta"]["studies_failed"]
    print(f"wrote {out / 'report.html'}, {out / 'report.json'}, {out / 'paper_comparison.md'} and "
          f"{len(doc['files']['figures'])} figures ({doc['meta']['elapsed_s']:.0f} s); "
          f"{len(rows)} comparison rows")
    if args.update_docs:
        try:
            written = update_docs(out, args.docs_dir)
        except ReportError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"updated {len(written)} files under {Path(written[-1]).parent}")
    if failed:
        for name in failed:
            print(f"error: the {name} study failed: {doc['studies'][name]['error']}", file=sys.stderr)
        print(f"error: studies failed: {', '.join(failed)}; everything else was written "
              f"(see {out / 'report.html'})", file=sys.stderr)
        return 1
    return 0


def main(argv=None):
    """Stand-alone entry point (``python -m quad_damping.design.report DIR ...``).

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``report`` (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code of :func:`run_report`.
    """
    parser = argparse.ArgumentParser(prog="quad-design")
    sub = parser.add_subparsers(dest="command", required=True)
    add_subcommands(sub)
    args = parser.parse_args(["report"] + list(sys.argv[1:] if argv is None else argv))
    return args.func(args)
