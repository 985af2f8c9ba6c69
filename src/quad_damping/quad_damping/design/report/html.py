"""``report.html``: the self-contained report page (CSS inline, figures as base64 PNG)."""

import base64
import html
from pathlib import Path

from quad_damping.design.report.common import _TITLES, _fmt
from quad_damping.design.report.comparison import AGREE_REL, _tally_text

__all__ = ["render_html"]

_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:2em auto;max-width:1200px;
color:#222;line-height:1.4;padding:0 1em}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.8em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.3em .5em;vertical-align:top;text-align:left}
th{background:#f0f0f0}td.num{text-align:right;font-variant-numeric:tabular-nums}
table.cmp{table-layout:fixed;width:100%}table.cmp td{overflow-wrap:anywhere}
h3{margin-bottom:.2em}td.agree{background:#e6f4e6}td.differ{background:#fbe3e3}
.fail{color:#a00;font-weight:bold}.ok{color:#070}
figure{display:inline-block;margin:.5em;vertical-align:top;max-width:620px}
figure img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.85em;color:#444}
.meta{color:#555;font-size:.9em}pre{background:#f7f7f7;padding:.5em;overflow-x:auto;font-size:.8em}
"""


def _esc(s):
    return html.escape(str(s))


def _table(headers, body, num_cols=()):
    h = "".join(f"<th>{_esc(x)}</th>" for x in headers)
    rows = []
    for r in body:
        cells = "".join(f"<td class=\"num\">{_esc(c)}</td>" if i in num_cols else f"<td>{_esc(c)}</td>"
                        for i, c in enumerate(r))
        rows.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{h}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def _figures_html(outdir, figs):
    parts = []
    for f in figs:
        p = Path(outdir) / f["file"]
        if not p.is_file():
            parts.append(f"<p class=\"fail\">figure {_esc(f['file'])} was not written</p>")
            continue
        data = base64.b64encode(p.read_bytes()).decode("ascii")
        parts.append(f"<figure><img src=\"data:image/png;base64,{data}\" alt=\"{_esc(f['file'])}\">"
                     f"<figcaption><b>{_esc(f['paper_figure'])}{'-style' if f['paper_figure'].startswith('Fig') else ''}</b> ({_esc(f['file'])}): "
                     f"{_esc(f['caption'])}</figcaption></figure>")
    return "\n".join(parts)


def _study_tables(name, res):
    """Per-study detail tables (HTML)."""
    if name == "plant":
        body = [(i + 1, f"{m['frequency_hz']:.4f}", m["family"], m["dominant"]) for i, m in enumerate(res["modes"])]
        return _table(["#", "frequency [Hz]", "family", "dominant coordinate"], body, (0, 1))
    if name == "velocity":
        o = res["optimum"]
        fo = res.get("full_model_optimum") or {}
        body = [("4-mass x chain (the paper's model)", _fmt(o["damping_kg_per_s"], "kg/s"),
                 _fmt(o["settling_time_s"], "s"), _fmt(o["decay_time_s"], "s")),
                ("L/P family plant (pitch coupling kept)", _fmt(fo.get("damping_kg_per_s"), "kg/s"),
                 _fmt(fo.get("settling_time_s"), "s"), _fmt(fo.get("decay_time_s"), "s"))]
        return (_table(["plant", "optimal damping", "2 % settling", "1/e decay"], body, (1, 2, 3))
                + f"<p>Study's note: {_esc(res.get('difference', ''))}</p>")
    if name == "multimode":
        body = []
        for rep in res["reports"]:
            for law, e in rep["laws"].items():
                body.append((rep["dof"], law, _fmt(e.get("gain")), _fmt(e.get("settling_time_s"), "s"),
                             _fmt(e.get("decay_time_s"), "s"), _fmt(e.get("phase_margin_deg"), "deg"),
                             _fmt(e.get("top_ugf_hz"), "Hz"), _fmt(e.get("noise_at_10hz")),
                             _fmt(e.get("noise_limit_at_10hz")), _fmt(e.get("meets_noise_limit")),
                             _fmt(e.get("mimo_stable"))))
        notes = "".join(f"<li><b>{_esc(r['dof'])}</b>: {_esc(r.get('difference', ''))}</li>" for r in res["reports"])
        return (_table(["DOF", "law", "gain", "2 % settling (MIMO)", "1/e (MIMO)", "phase margin",
                        "top UGF", "noise at 10 Hz", "limit", "limit met", "6 loops stable"], body,
                       (2, 3, 4, 5, 6, 7, 8))
                + f"<p>{_esc(res.get('how', ''))}; design time {res['design_elapsed_s']:.1f} s. Settling and 1/e times with all six "
                  "loops of the law closed on the full model; phase margin and UGF of the single "
                  f"channel on its family plant.</p><ul>{notes}</ul>")
    if name == "modal":
        body = [(f["family"], _fmt(f["R_opt"]), _fmt(f["cost"]), _fmt(f["decay_time_s"], "s"),
                 _fmt(f["settling_time_s"], "s"), _fmt(f["noise_at_10hz"]), _fmt(f["noise_limit_at_10hz"]),
                 _fmt(f["meets_decay_goal"]), _fmt(f["meets_noise_limit"])) for f in res["families"]]
        return (f"<p>{_esc(res['how'])}.</p>"
                + _table(["family", "R", "J", "1/e (max DOF)", "2 % settling", "noise at 10 Hz (worst)",
                          "limit", "10 s goal met", "noise limit met"], body, (1, 2, 3, 4, 5, 6)))
    if name == "robustness":
        body = []
        for test in ("parameter_variation", "sensing_errors"):
            for ctrl, v in res[test].items():
                body.append((test.replace("_", " "), ctrl, f"{v['unstable']}/{v['trials']}",
                             _fmt(v.get("max_real_pole"), "1/s")))
        return (_table(["test", "controller", "unstable", "largest Re(pole) over trials"], body, (2, 3))
                + f"<p>Seed {_esc(res.get('seed'))}; nominal loops stable: {_esc(res.get('nominal_stable'))}; "
                  f"modal controller from {_esc(res.get('modal_design_from'))}; multi-mode controller: "
                  f"{_esc(res.get('multimode_controller'))}.</p>")
    return ""


def render_html(results, rows, outdir, meta):
    """The self-contained report page: metadata, comparison table, per-study sections.

    Parameters
    ----------
    results : dict
        As returned by :func:`~quad_damping.design.report.studies.run_studies`.
    rows : list of dict
        From :func:`~quad_damping.design.report.comparison.comparison_rows`.
    outdir : str or Path
        Directory holding the figures (embedded as base64 PNG).
    meta : dict
        ``generated_utc``, ``command``, ``git_commit``, ``mode``, ``trials``, ``seed``,
        ``elapsed_s`` and optionally ``comparison_figure``.

    Returns
    -------
    str
        The HTML page.
    """
    parts = ["<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">",
             "<title>Paper-reproduction report: Strain &amp; Shapiro 2012</title>",
             f"<style>{_CSS}</style></head><body>",
             "<h1>Damping of the aLIGO quad: paper-reproduction report</h1>",
             "<p class=\"meta\">K. A. Strain and B. N. Shapiro, Rev. Sci. Instrum. 83, 044501 (2012), "
             "against this suite's design studies. Generated "
             f"{_esc(meta['generated_utc'])} by <code>{_esc(meta['command'])}</code>, commit "
             f"{_esc(meta['git_commit'])}, {_esc(meta['mode'])} mode, {meta['trials']} robustness "
             f"trials, seed {meta['seed']}, total {meta['elapsed_s']:.1f} s.</p>"]
    body = [(name, ("ok" if st["ok"] else "FAILED"), f"{st['elapsed_s']:.1f} s", st["error"] or "")
            for name, st in results.items()]
    nav = " | ".join(["<a href=\"#comparison\">paper vs this suite</a>"]
                     + [f"<a href=\"#study-{n}\">{_esc(_TITLES[n])}</a>" for n in results])
    parts.append(f"<p class=\"meta\">{nav}</p>")
    parts.append("<h2>Studies</h2>" + _table(["study", "status", "time", "error"], body, (2,)))
    parts.append("<h2 id=\"comparison\">Paper vs this suite</h2><p>Difference = suite - paper. Paper numbers from "
                 "<code>config/paper_reference.yaml</code>. Verdicts (within "
                 f"{int(100 * AGREE_REL)} % for numbers, two binomial standard deviations for the "
                 f"robustness counts; green agrees, red differs): {_esc(_tally_text(rows))}.</p>")
    widths = (16, 9, 13, 13, 10, 39)        # % of the page, reason widest
    cols = "".join(f"<col style=\"width:{w}%\">" for w in widths)
    head = "".join(f"<th>{h}</th>" for h in ("quantity", "source", "paper", "this suite", "difference",
                                             "reason"))
    if meta.get("comparison_figure"):
        parts.append(_figures_html(outdir, [{"file": meta["comparison_figure"], "paper_figure": "Overview",
                                             "caption": "suite / paper for every row with a positive number on "
                                                        "both sides (robustness counts left out), coloured by "
                                                        "verdict."}]))
    sections = list(dict.fromkeys(r["section"] for r in rows))
    for sec in sections:
        cls = {"agrees": " class=\"agree\"", "differs": " class=\"differ\""}
        body = "".join("<tr>" + "".join(f"<td{cls.get(r['verdict'], '') if k == 'difference' else ''}>"
                                        f"{_esc(r[k])}</td>"
                                        for k in ("quantity", "source", "paper", "suite", "difference", "reason"))
                       + "</tr>" for r in rows if r["section"] == sec)
        parts.append(f"<h3>{_esc(sec)}</h3><table class=\"cmp\"><colgroup>{cols}</colgroup>"
                     f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    for name, st in results.items():
        parts.append(f"<h2 id=\"study-{name}\">{_esc(_TITLES[name][0].upper() + _TITLES[name][1:])}</h2>")
        if not st["ok"]:
            parts.append(f"<p class=\"fail\">This study failed: {_esc(st['error'])}</p>"
                         f"<pre>{_esc(st.get('traceback') or '')}</pre>")
            continue
        res = st["result"]
        parts.append(_study_tables(name, res))
        parts.append(_figures_html(outdir, res.get("figures", [])))
    parts.append("</body></html>")
    return "\n".join(parts)
