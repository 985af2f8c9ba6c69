"""Writing a report directory (HTML, JSON, PNGs, Markdown) and copying it into the docs."""

import datetime
import json
import shutil
import subprocess
import time
from pathlib import Path

from quad_damping.design.report.common import STUDIES, ReportError, _jsonable
from quad_damping.design.report.comparison import comparison_rows
from quad_damping.design.report.html import render_html
from quad_damping.design.report.markdown import render_markdown
from quad_damping.design.report.plots import COMPARISON_FIGURE, is_png, plot_comparison
from quad_damping.design.report.reference import load_paper_reference
from quad_damping.design.report.studies import run_studies

__all__ = ["KEY_FIGURES", "write_report", "write_outputs", "update_docs"]

#: Figures copied to ``docs/figures/`` by ``--update-docs`` (those the README shows).
KEY_FIGURES = (
    "fig3_modal_loop_bode.png", "fig4_cost_vs_R_L.png", "fig5_x_spectrum.png",
    "fig6_poles_parameter_variation_modal.png", "fig6_poles_parameter_variation_multimode.png",
    "fig7_velocity_sweep.png", "fig8_open_loop_Y.png", "fig9_noise_Y.png", "comparison_ratio.png",
)


def _git_commit():
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             timeout=5, cwd=Path(__file__).resolve().parent)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_report(outdir, trials=100, seed=0, quick=False, studies=STUDIES, progress=None,
                 command="quad-design report", suspension=None):
    """Run the studies and write ``report.html``, ``report.json``, PNGs and ``paper_comparison.md``.

    Parameters
    ----------
    outdir : str or Path
        Output directory (created; an existing non-directory is an error).
    trials, seed, quick, studies, progress
        As :func:`run_studies`.
    command : str
        Shown on the page.
    suspension : str or path, optional
        As :func:`run_studies` (default the aLIGO quad).

    Returns
    -------
    dict
        The JSON document written (``meta``, ``studies``, ``comparison``, ``files``).

    Raises
    ------
    ReportError
        If ``outdir`` cannot be used or the arguments are invalid (before any study runs).
    """
    outdir = Path(outdir)
    if outdir.exists() and not outdir.is_dir():
        raise ReportError(f"{outdir} exists and is not a directory")
    if int(trials) < 1:
        raise ReportError(f"trials must be >= 1, got {trials}")
    ref = load_paper_reference()        # fail on a bad reference before minutes of work
    try:
        outdir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"cannot create {outdir}: {exc}") from exc
    t0 = time.perf_counter()
    results = run_studies(outdir, trials=trials, seed=seed, quick=quick, studies=studies,
                          progress=progress, suspension=suspension)
    meta = {"mode": "quick" if quick else "full", "trials": int(trials), "seed": int(seed),
            "command": command, "elapsed_s": time.perf_counter() - t0}
    return write_outputs(outdir, results, meta, ref)


def write_outputs(outdir, results, meta=None, reference=None):
    """Write ``paper_comparison.md``, ``report.html`` and ``report.json`` from study results.

    Parameters
    ----------
    outdir : str or Path
        Existing directory holding the studies' PNGs.
    results : dict
        As returned by :func:`run_studies`.
    meta : dict, optional
        ``mode``, ``trials``, ``seed``, ``command``, ``elapsed_s`` (filled in when absent).
    reference : dict or path, optional
        Paper numbers (default ``config/paper_reference.yaml``).

    Returns
    -------
    dict
        The JSON document written.
    """
    outdir = Path(outdir)
    ref = load_paper_reference(reference)
    rows = comparison_rows(results, ref)
    meta = dict(meta or {})
    meta.setdefault("mode", "?")
    meta.setdefault("trials", 0)
    meta.setdefault("seed", 0)
    meta.setdefault("command", "quad-design report")
    meta.setdefault("elapsed_s", float(sum(s.get("elapsed_s", 0.0) for s in results.values())))
    meta["generated_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    meta["git_commit"] = _git_commit()
    meta["studies_failed"] = [n for n, s in results.items() if not s["ok"]]
    md = render_markdown(rows, meta)
    (outdir / "paper_comparison.md").write_text(md)
    n_bar = plot_comparison(rows, outdir / COMPARISON_FIGURE)
    meta["comparison_figure"] = COMPARISON_FIGURE if n_bar else None
    page = render_html(results, rows, outdir, meta)
    (outdir / "report.html").write_text(page)
    figs = [f["file"] for s in results.values() if s["ok"] for f in s["result"].get("figures", [])]
    if n_bar:
        figs.append(COMPARISON_FIGURE)
    doc = {"meta": meta,
           "studies": {n: {"ok": s["ok"], "elapsed_s": s["elapsed_s"], "error": s["error"],
                           "result": _strip(s["result"])} for n, s in results.items()},
           "comparison": rows, "paper_reference": ref,
           "files": {"html": "report.html", "json": "report.json", "comparison": "paper_comparison.md",
                     "figures": figs}}
    doc = _jsonable(doc)
    (outdir / "report.json").write_text(json.dumps(doc, indent=1, allow_nan=False))
    return doc


def _strip(res):
    """The result without the large per-trial arrays (kept out of the JSON)."""
    if res is None:
        return None
    return {k: v for k, v in res.items() if k not in ("poles",)}


def update_docs(outdir, docs_dir=None):
    """Copy the key figures and the comparison table of a written report into the docs.

    Parameters
    ----------
    outdir : str or Path
        A directory written by :func:`write_report`.
    docs_dir : str or Path, optional
        Default the repository's ``docs/``.

    Returns
    -------
    list of Path
        Files written.

    Raises
    ------
    ReportError
        If the report has no comparison table or JSON, or ``docs_dir`` does not exist.
        Key figures this report did not draw (a failed study), or that are not valid
        PNGs, are skipped, never copied stale from an earlier run.
    """
    outdir = Path(outdir)
    docs = Path(docs_dir) if docs_dir else Path(__file__).resolve().parents[5] / "docs"
    if not docs.is_dir():
        raise ReportError(f"docs directory {docs} not found; pass --docs-dir")
    md = outdir / "paper_comparison.md"
    js = outdir / "report.json"
    if not (md.is_file() and js.is_file()):
        raise ReportError(f"{md} or {js} not found; write the report first")
    try:
        made = set(json.loads(js.read_text())["files"]["figures"])
    except (ValueError, KeyError, TypeError) as exc:
        raise ReportError(f"{js} is not a report written by quad-design report ({exc})") from exc
    figdir = docs / "figures"
    figdir.mkdir(exist_ok=True)
    written = []
    for name in KEY_FIGURES:
        if name not in made:        # a PNG left from an earlier run is not this report's
            continue
        src = outdir / name
        if src.is_file() and is_png(src):
            shutil.copyfile(src, figdir / name)
            written.append(figdir / name)
    shutil.copyfile(md, docs / "paper_comparison.md")
    written.append(docs / "paper_comparison.md")
    return written
