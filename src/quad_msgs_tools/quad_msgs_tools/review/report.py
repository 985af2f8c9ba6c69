"""Terminal summary, PNG figures and the single self-contained HTML page of a review."""

import base64
import html
import json
import math
from pathlib import Path

import numpy as np

__all__ = ["summary_text", "write_report", "to_json"]

_STATE_COLOURS = {"SAFE": "#9e9e9e", "DAMPING": "#ff9800", "DAMPED": "#4caf50",
                  "MEASURING": "#00acc1", "TRIPPED": "#e53935", "UNKNOWN": "#bdbdbd"}
_EVENT_COLOURS = {"kick": "#d81b60", "law_switch": "#1e88e5", "gain_state": "#8e24aa",
                  "trip": "#e53935", "watchdog": "#f4511e", "state": "#43a047"}


def _fmt(v, unit="", digits=3):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return f"{v}{unit}"
    if isinstance(v, float):
        if not math.isfinite(v):
            return str(v)
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
            return f"{v:.{digits}e}{unit}"
        return f"{v:.{digits}g}{unit}"
    return f"{v}{unit}"


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def _clean(o):
    """Replace non-finite floats by None so the output is strict JSON."""
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    return o


def to_json(results):
    """Strict JSON text of the results (non-finite numbers become null)."""
    return json.dumps(_clean(results), indent=2, default=_json_default, allow_nan=False)


# ----------------------------------------------------------------------- terminal

def summary_text(res):
    """Human summary of a review, a few screens at most.

    Parameters
    ----------
    res : dict
        Results of :func:`~quad_msgs_tools.review.core.review_bag`.

    Returns
    -------
    str
    """
    L = []
    bag = res.get("bag", {})
    L.append(f"quad-review: {bag.get('path', '?')}  ({bag.get('storage', '?')}, "
             f"{bag.get('message_count', '?')} messages"
             + (", TRUNCATED" if bag.get("truncated") else "") + ")")
    L.append(f"  namespace {res['namespace']}, duration {_fmt(res['duration_s'], ' s')}, "
             f"sample rate {_fmt(res.get('sample_rate_hz'), ' Hz')}")
    if res["problems"]:
        L.append("problems:")
        L.extend(f"  ! {p}" for p in res["problems"])
    L.append("topics:")
    for t, i in res["topics"].items():
        L.append(f"  {t:32s} {i['type']:40s} {_fmt(i['count'])}")
    if res["states"]:
        L.append("supervisor states:")
        for s in res["states"]:
            L.append(f"  {_fmt(s['t'], ' s'):>12}  {s['state']:10s} for {_fmt(s['duration_s'], ' s')}")
    evs = [e for e in res["events"] if e["type"] != "state"]
    if evs:
        L.append("events:")
        for e in evs[:40]:
            extra = ", ".join(f"{k}={v}" for k, v in e.items()
                              if k not in ("type", "t", "node", "t_from_log"))
            L.append(f"  {_fmt(e['t'], ' s'):>12}  {e['type']:11s} {extra}")
        if len(evs) > 40:
            L.append(f"  ... {len(evs) - 40} more (see --json)")
    pc = res.get("parameter_changes") or []
    if pc:
        L.append("parameter changes (/parameter_events):")
        for p in pc[:20]:
            L.append(f"  {_fmt(p['t'], ' s'):>12}  {p['node']} {p['name']} = {p['value']}")
    if res["settling"]:
        L.append("settling after kicks/trips (test mass; time after the event):")
        for s in res["settling"]:
            p = s.get("primary")
            ch = s["channels"].get(p) if p else None
            if not ch:
                L.append(f"  {_fmt(s['t'], ' s'):>12}  {s['event']}: {s.get('note', 'no data')}")
                continue
            t2 = _fmt(ch.get("t_2pct"), " s") + ("" if ch.get("t_2pct_settled") else " (not settled)")
            t2 += f" (envelope {_fmt(ch.get('t_2pct_envelope'), ' s')})"
            t1 = _fmt(ch.get("t_1e"), " s") + ("" if ch.get("t_1e_settled") else " (not settled)")
            L.append(f"  {_fmt(s['t'], ' s'):>12}  {s['event']} {s.get('dof') or ''}: {p} "
                     f"peak {_fmt(ch['peak'])}, 2 % in {t2}, 1/e in {t1}"
                     + (f"; NOISE-LIMITED: pre-event rms {_fmt(ch['noise_rms'])} > 2 % of the "
                        "peak / 3" if ch.get("noise_limited") else ""))
    if res["rms"]:
        L.append("rms per state (test mass [m, rad], OSEM [m], drive [N]):")
        for state, sigs in res["rms"].items():
            for sig, d in sigs.items():
                if d.get("n"):
                    vals = " ".join(f"{n}={_fmt(v['rms'], digits=2)}" for n, v in d.items()
                                    if n != "n")
                    L.append(f"  {state:8s} {sig:9s} {vals}")
    a = res.get("asd_at_10hz", {}).get("all", {}).get("testmass")
    if a:
        L.extend(_testmass_lines(a))
    for c in res.get("budget_comparison") or []:
        L.extend(_budget_lines(c))
    lat = res.get("latency") or {}
    if lat.get("n"):
        zero = (f"; {lat['n_nonpositive']} at zero (same recorder clock reading: sim time in "
                "lockstep)") if lat.get("n_nonpositive") else ""
        L.append(f"latency osem->drive (recorder receive times): p50 {_fmt(lat['p50'] * 1e3, ' ms')}, "
                 f"p99 {_fmt(lat['p99'] * 1e3, ' ms')}, max {_fmt(lat['max'] * 1e3, ' ms')} "
                 f"over {lat['n']} replies{zero}; unanswered osem samples: "
                 f"{_fmt(lat['n_osem_unanswered'])}, drives without a recorded osem: "
                 f"{_fmt(lat['n_drive_unmatched'])}, drives repeating an answered "
                 f"osem stamp: {_fmt(lat.get('n_drive_repeated'))}")
    for name, m in (res.get("missed_cycles") or {}).items():
        L.append(f"missed cycles ({name}): {_fmt(m.get('missed_cycles'))} of {_fmt(m.get('cycles'))}")
    for name, d in (res.get("diagnostics") or {}).items():
        if d["max_level"] >= 1:
            lp = d.get("last_problem", {})
            L.append(f"diagnostics {name}: {d['n_warn']} WARN, {d['n_error']} ERROR; last: "
                     f"{lp.get('message', '')!r} at {_fmt(lp.get('t'), ' s')}")
    return "\n".join(L)


def _testmass_lines(a):
    """Summary lines of the test-mass noise at 10 Hz (noise-only, pre-whitened)."""
    if not a.get("n_segments"):
        return [f"test-mass ASD at {_fmt(a['f_hz'], ' Hz')}: {a.get('note', 'no data')}"]
    lo, hi = a["band_hz"]
    out = [f"test-mass ASD at {_fmt(a['f_hz'], ' Hz')} ({lo:.4g}-{hi:.4g} Hz) of the noise-only "
           f"stretches ({a['n_segments']} segments of {_fmt(a['segment_s'], ' s')}, "
           "pre-whitened) vs Table I:"]
    for n in [k for k in a if "." in k and "_" not in k]:
        lim = a.get(n + "_limit")
        v = a[n]
        txt = (f"below the floor ({_fmt(a[n + '_floor'])})" if a.get(n + "_below_floor")
               else f"{_fmt(v)} (floor {_fmt(a[n + '_floor'])})")
        if lim:
            txt += f"  limit {_fmt(lim)}" + (f"  ratio {_fmt(a[n + '_ratio'])}"
                                            if a.get(n + "_ratio") is not None else "")
        else:
            txt += "  (no limit)"
        out.append(f"  {n}: {txt}")
    return out


def _budget_lines(c):
    """Summary lines of one regime's comparison with its noise budget."""
    head = f"noise budget, {c['label']}"
    if c.get("budget") is None:
        return [f"{head}: {c.get('problem', 'no budget')}"]
    b = c["budget"]
    rate = "continuous" if b.get("sample_rate_hz") is None else f"{b['sample_rate_hz']:g} Hz"
    out = [f"{head} ({c['n_segments']} segments of {_fmt(c['segment_s'], ' s')}; budget "
           f"{b['law']} ({b['gain_state']}), {rate}): measured / budget"]
    for n, d in c["budget_ratio"].items():
        at = d["at_10hz"]
        s10 = ("below the floor" if at["below_floor"] else
               f"{_fmt(at['measured'])} / {_fmt(at['budget'])} = {_fmt(at['ratio'])}")
        sm = c.get("summary", {}).get(n)
        worst = (f"; bands: worst {_fmt(sm['worst_ratio'])} of {sm['n_bands']}"
                 + ("" if sm["within"] else " (OUTSIDE 1.5)")) if sm else ""
        out.append(f"  {n}: at 10 Hz {s10}{worst}")
    return out


# ------------------------------------------------------------------------ figures

def _plt():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    fig.savefig(path, dpi=90)
    _plt().close(fig)
    return path


def _event_lines(ax, res, t_lo=-math.inf, t_hi=math.inf):
    for e in res["events"]:
        if e["type"] == "state" or not (t_lo <= e["t"] <= t_hi):
            continue
        ax.axvline(e["t"], color=_EVENT_COLOURS.get(e["type"], "k"), lw=0.8, ls="--", alpha=0.8)


def _fig_timeline(res, rv, out):
    plt = _plt()
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 4.2), sharex=True,
                                  gridspec_kw={"height_ratios": [1, 3]})
    for s in res["states"]:
        if s["t_end"] is None:
            continue
        ax.barh(0, s["t_end"] - s["t"], left=s["t"], color=_STATE_COLOURS.get(s["state"], "#607d8b"),
                edgecolor="k", lw=0.5)
        ax.text(s["t"] + 0.5 * (s["t_end"] - s["t"]), 0, s["state"], ha="center", va="center",
                fontsize=8)
    ax.set_yticks([])
    ax.set_title("supervisor state and events")
    env = rv.envelopes.get("testmass")
    if env is not None:
        t, lo, hi = env.arrays()
        names = rv._names_of("testmass")
        for i, n in enumerate(names):
            ax2.fill_between(t, lo[:, i], hi[:, i], alpha=0.5, lw=0.3, label=n)
        ax2.legend(fontsize=7, ncol=6, loc="upper right")
    ax2.set_ylabel("test mass [m, rad]")
    ax2.set_xlabel("time [s]")
    _event_lines(ax2, res)
    for kind, c in _EVENT_COLOURS.items():
        if kind != "state" and any(e["type"] == kind for e in res["events"]):
            ax2.plot([], [], color=c, ls="--", label=kind)
    handles, labels = ax2.get_legend_handles_labels()
    if handles:
        ax2.legend(handles, labels, fontsize=7, ncol=8, loc="upper right")
    fig.tight_layout()
    return _save(fig, out / "timeline.png")


def _fig_settling(res, w, i, out):
    plt = _plt()
    r = w["result"]
    t, x, names = w["t"], w["x"], w["names"]
    fig, ax = plt.subplots(figsize=(10, 3.8))
    if t.size:
        base = x[t < r["t"]].mean(axis=0) if (t < r["t"]).sum() >= 2 else x[0]
        for j, n in enumerate(names):
            lw = 1.4 if n == r.get("primary") else 0.6
            ax.plot(t - r["t"], x[:, j] - base[j], lw=lw, label=n)
        p = r.get("primary")
        ch = r["channels"].get(p) if p else None
        if ch:
            for key, ls, lab in (("t_2pct", "-", "2 %"), ("t_1e", ":", "1/e")):
                frac = 0.02 if key == "t_2pct" else math.exp(-1)
                ax.axhline(frac * ch["peak"], color="k", ls=ls, lw=0.6)
                ax.axhline(-frac * ch["peak"], color="k", ls=ls, lw=0.6)
                if ch.get(key) is not None:
                    ax.axvline(ch[key], color="k", ls=ls, lw=1.0,
                               label=f"{lab}: {ch[key]:.1f} s")
    ax.set_xlabel(f"time after {r['event']} at {r['t']:.2f} s [s]")
    ax.set_ylabel("test mass - baseline [m, rad]")
    ax.set_title(f"{r['event']} {r.get('dof') or ''} at t = {r['t']:.2f} s: test-mass response")
    ax.legend(fontsize=7, ncol=4)
    fig.tight_layout()
    return _save(fig, out / f"event_{i:02d}_{r['event']}.png")


def _fig_event_window(res, rv, e, i, out):
    plt = _plt()
    pre, post = rv.cfg["plots"]["event_window_s"]
    fig, axes = plt.subplots(2, 1, figsize=(10, 4.4), sharex=True)
    for ax, sig, ylab in ((axes[0], "testmass", "test mass [m, rad]"), (axes[1], "drive", "drive [N]")):
        env = rv.envelopes.get(sig)
        if env is None:
            ax.text(0.5, 0.5, f"no {sig} data", transform=ax.transAxes, ha="center")
            continue
        t, lo, hi = env.arrays()
        sel = (t >= e["t"] - pre) & (t <= e["t"] + post)
        for j, n in enumerate(rv._names_of(sig)):
            ax.fill_between(t[sel] - e["t"], lo[sel, j], hi[sel, j], alpha=0.5, lw=0.3, label=n)
        ax.axvline(0, color=_EVENT_COLOURS.get(e["type"], "k"), ls="--")
        ax.set_ylabel(ylab)
        ax.legend(fontsize=6, ncol=6, loc="upper right")
    desc = ", ".join(f"{k}={v}" for k, v in e.items() if k in ("from", "to", "reason", "dof"))
    axes[0].set_title(f"{e['type']} at t = {e['t']:.2f} s ({desc})")
    axes[1].set_xlabel("time after the event [s]")
    fig.tight_layout()
    return _save(fig, out / f"event_{i:02d}_{e['type']}.png")


def _limit_curve(rv, name):
    req = rv.cfg["requirements"]
    lim = req["limits_at_10hz"].get(name)
    if lim is None:
        return None
    f = np.geomspace(req["band_hz"][0], req["band_hz"][1], 50)
    return f, lim * (f / req["reference_hz"]) ** req["slope"]


def _fig_asd(res, rv, sig, out, ylabel):
    plt = _plt()
    names = rv._names_of(sig)
    if not names:
        return None
    spectra = {state: v for (s, state), v in rv.spectra.items() if s == sig}
    if not spectra:
        return None
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True)
    for j, (ax, n) in enumerate(zip(axes.ravel(), names)):
        for state, (f, a, nseg) in spectra.items():
            pos = f > 0
            ax.loglog(f[pos], a[pos, j], lw=1.2 if state == "all" else 0.8,
                      color="k" if state == "all" else _STATE_COLOURS.get(state),
                      label=f"{state} ({nseg} seg)")
        _asd_axes(ax, rv, n, j, ylabel)
    axes.ravel()[0].legend(fontsize=6)
    fig.suptitle(f"amplitude spectral density (Welch) of the {sig}")
    fig.tight_layout()
    return _save(fig, out / f"asd_{sig}.png")


def _asd_axes(ax, rv, name, j, ylabel):
    """Table I limit, title, grid and labels of panel ``j`` of a 2 x 3 ASD figure."""
    lc = _limit_curve(rv, name)
    if lc is not None:
        ax.loglog(lc[0], lc[1], color="r", lw=2, label="Table I limit")
    ax.set_title(name, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    if j % 3 == 0:
        ax.set_ylabel(ylabel)
    if j >= 3:
        ax.set_xlabel("frequency [Hz]")


def _fig_testmass(res, rv, out):
    """Test-mass ASD of the noise-only stretches per state, with floor and Table I."""
    specs = {k: v for k, v in rv.noise_states.items() if v is not None}
    names = rv._names_of("testmass")
    if not specs or not names:
        return None
    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True)
    for j, (ax, n) in enumerate(zip(axes.ravel(), names)):
        for state, h in specs.items():
            pos = (h.f >= 0.05) & (h.f <= 0.45 * h.fs)
            c = "k" if state == "all" else _STATE_COLOURS.get(state)
            ax.loglog(h.f[pos], h.asd[pos, j], lw=1.2 if state == "all" else 0.8, color=c,
                      label=f"{state} ({h.n_segments} x {h.segment_s:g} s)")
            if state == "all":
                ax.loglog(h.f[pos], h.floor[pos, j], color="0.5", lw=0.8, ls=":",
                          label="estimate's floor")
        _asd_axes(ax, rv, n, j, "ASD [m/rtHz, rad/rtHz]")
    axes.ravel()[0].legend(fontsize=6)
    fig.suptitle("test-mass ASD of the noise-only stretches (pre-whitened Welch, transients "
                 "excluded)")
    fig.tight_layout()
    return _save(fig, out / "asd_testmass.png")


def _budget_arrays(b, name):
    d = b["dofs"][name]
    f = np.array(d["frequency_hz"], float)
    arr = lambda v: np.array([np.nan if x is None else x for x in v], float)   # noqa: E731
    src = {k: arr(v) for k, v in d["sources"].items()}
    ground = np.sqrt(np.nansum([v ** 2 for k, v in src.items() if k.startswith("ground")], axis=0))
    sensor = np.sqrt(np.nansum([v ** 2 for k, v in src.items() if not k.startswith("ground")],
                               axis=0))
    return f, arr(d["total"]), ground, sensor, arr(d.get("limit") or [None] * f.size)


def _fig_budget(res, rv, c, i, out):
    """Measured noise-only ASD over the budget of the law that ran (one regime)."""
    b = rv.budget_docs.get(c["label"])
    key = (c["state"], c["law"], c["gain_state"])
    h = rv.noise_regimes.get(key)
    if b is None or h is None:
        return None
    plt = _plt()
    names = rv._names_of("testmass")
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharex=True)
    for j, (ax, n) in enumerate(zip(axes.ravel(), names)):
        if n not in b["dofs"]:
            continue
        f, tot, gr, se, lim = _budget_arrays(b, n)
        pos = (h.f >= f[0]) & (h.f <= f[-1])
        ax.loglog(h.f[pos], h.asd[pos, j], color="k", lw=0.9, label="measured")
        ax.loglog(h.f[pos], h.floor[pos, j], color="0.5", lw=0.8, ls=":", label="floor")
        ax.loglog(f, gr, color="tab:blue", lw=0.9, label="budget: ground")
        ax.loglog(f, se, color="tab:green", lw=0.9, label="budget: sensors")
        ax.loglog(f, tot, color="tab:red", lw=1.6, ls="--", label="budget: total")
        if np.isfinite(lim).any():
            ax.loglog(f, lim, color="m", lw=2, label="Table I")
        for ln in b.get("lines", []):
            ax.axvline(ln["frequency_hz"], color="0.7", lw=0.6, ls=":")
        top = np.nanmax(tot)
        ax.set_ylim(max(np.nanmin(tot) * 1e-2, top * 1e-18), top * 10)
        ax.set_title(n, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if j >= 3:
            ax.set_xlabel("frequency [Hz]")
    axes.ravel()[0].legend(fontsize=6)
    fig.suptitle(f"{c['label']}: noise-only test-mass ASD ({h.n_segments} x {h.segment_s:g} s) "
                 f"and the budget of {b['law']} ({b['gain_state']})")
    fig.tight_layout()
    return _save(fig, out / f"budget_{i:02d}.png")


def _fig_latency(res, rv, out):
    h = rv.latency
    if h.n == 0:         # nothing positive to draw (e.g. all zero on sim time)
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 3.2))
    c = h.counts[1:-1]
    e = h.edges
    ax.stairs(c, e * 1e3, fill=True, alpha=0.7)
    ax.set_xscale("log")
    ax.set_xlabel("osem -> drive latency at the recorder [ms]")
    ax.set_ylabel("replies")
    lat = res["latency"]
    ax.set_title(f"p50 {lat['p50'] * 1e3:.3g} ms, p99 {lat['p99'] * 1e3:.3g} ms, "
                 f"max {lat['max'] * 1e3:.3g} ms")
    nz = np.flatnonzero(c)
    if nz.size:
        ax.set_xlim(e[max(nz[0] - 2, 0)] * 1e3, e[min(nz[-1] + 3, e.size - 1)] * 1e3)
    fig.tight_layout()
    return _save(fig, out / "latency.png")


# --------------------------------------------------------------------------- HTML

def _table(headers, rows):
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in headers)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                   for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def _img(path, alt):
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return (f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(alt)}</figcaption></figure>")


_CSS = """
body{font-family:system-ui,sans-serif;margin:2em;max-width:1250px;color:#222}
h1{font-size:1.5em} h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0;font-size:.85em}
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left}
th{background:#f0f0f0} figure{margin:1em 0} img{max-width:100%}
.problem{color:#b71c1c} .ok{color:#1b5e20}
"""


def write_report(res, rv, out_dir):
    """Write the PNG figures and ``index.html`` (images embedded) into ``out_dir``.

    Parameters
    ----------
    res : dict
        Results of the review.
    rv : Reviewer
        The reviewer that produced them (holds the plot data).
    out_dir : str or Path
        Created if missing.

    Returns
    -------
    pathlib.Path
        The HTML page.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figs = []
    if res["states"] or rv.envelopes.get("testmass") is not None:
        figs.append(("timeline", _fig_timeline(res, rv, out), "State timeline, test-mass envelope and events"))
    maxp = int(rv.cfg["plots"]["max_event_plots"])
    event_figs = []
    for i, w in enumerate(rv.windows_done[:maxp]):
        event_figs.append((_fig_settling(res, w, i, out),
                           f"{w['result']['event']} at {w['result']['t']:.2f} s: response and settling"))
    others = [e for e in res["events"] if e["type"] not in ("kick", "trip")]
    for j, e in enumerate(others[:max(0, maxp - len(event_figs))]):
        event_figs.append((_fig_event_window(res, rv, e, len(rv.windows_done) + j, out),
                           f"{e['type']} at {e['t']:.2f} s"))
    asd_figs = [(_fig_testmass(res, rv, out),
                 "Test-mass ASD per state (noise-only stretches, pre-whitened) with its floor "
                 "and the Table I limits"),
                (_fig_asd(res, rv, "drive", out, "ASD [N/rtHz]"), "Drive (coil force) ASD per state"),
                (_fig_asd(res, rv, "osem", out, "ASD [m/rtHz]"), "OSEM ASD per state")]
    lat_fig = _fig_latency(res, rv, out)

    b = []
    bag = res.get("bag", {})
    b.append(f"<h1>quad-review: {html.escape(str(bag.get('path', '')))}</h1>")
    b.append(_table(["quantity", "value"], [
        ["namespace", res["namespace"]], ["storage", bag.get("storage")],
        ["messages", bag.get("message_count")], ["truncated", _fmt(bool(bag.get("truncated")))],
        ["duration", _fmt(res["duration_s"], " s")],
        ["sample rate", _fmt(res.get("sample_rate_hz"), " Hz")],
        ["stamp time span", f"{_fmt(res.get('t_start_s'), ' s')} .. {_fmt(res.get('t_end_s'), ' s')}"]]))
    if res["problems"]:
        b.append("<h2>Problems</h2><ul>" + "".join(
            f'<li class="problem">{html.escape(p)}</li>' for p in res["problems"]) + "</ul>")
    else:
        b.append('<p class="ok">No problems found in the bag.</p>')
    for name, path, alt in figs:
        b.append(_img(path, alt))
    b.append("<h2>Supervisor states</h2>")
    b.append(_table(["t [s]", "state", "until [s]", "duration [s]", "source"],
                    [[_fmt(s["t"]), s["state"], _fmt(s["t_end"]), _fmt(s["duration_s"]), s["source"]]
                     for s in res["states"]]))
    b.append("<h2>Events, law switches and gain changes</h2>")
    b.append(_table(["t [s]", "type", "details"],
                    [[_fmt(e["t"]), e["type"], ", ".join(f"{k}={v}" for k, v in e.items()
                                                       if k not in ("t", "type"))]
                     for e in res["events"]]))
    if res["parameter_changes"]:
        b.append("<h3>Parameter changes (/parameter_events)</h3>")
        b.append(_table(["t [s]", "node", "parameter", "value"],
                        [[_fmt(p["t"]), p["node"], p["name"], p["value"]]
                         for p in res["parameter_changes"]]))
    b.append("<h2>Settling after kicks and trips</h2>")
    rows = []
    for s in res["settling"]:
        for n, ch in s["channels"].items():
            rows.append([_fmt(s["t"]), s["event"], s.get("dof") or "", n + (" *" if n == s.get("primary") else ""),
                         _fmt(ch["peak"]), _fmt(ch.get("t_2pct")), _fmt(ch.get("t_2pct_settled")),
                         _fmt(ch.get("t_2pct_envelope")),
                         _fmt(ch.get("t_1e")), _fmt(ch.get("t_1e_settled")),
                         _fmt(ch.get("noise_rms")), _fmt(ch.get("noise_limited"))])
    b.append(_table(["t [s]", "event", "dof", "channel (* kicked)", "peak", "2 % [s]", "settled",
                     "2 % envelope [s]", "1/e [s]", "settled", "pre-event rms", "noise-limited"], rows))
    for path, alt in event_figs:
        b.append(_img(path, alt))
    b.append("<h2>RMS per state</h2>")
    rows = []
    for state, sigs in res["rms"].items():
        for sig, d in sigs.items():
            for n, v in d.items():
                if n != "n":
                    rows.append([state, sig, n, d["n"], _fmt(v["rms"]), _fmt(v["std"]), _fmt(v["mean"])])
    b.append(_table(["state", "signal", "channel", "samples", "rms", "std", "mean"], rows))
    b.append("<h2>Spectra</h2>")
    rows = []
    for state, sigs in res["asd_at_10hz"].items():
        for sig, d in sigs.items():
            for n, v in d.items():
                if "_" in n or n in ("method", "note"):
                    continue
                val = "below the floor" if d.get(n + "_below_floor") else _fmt(v)
                rows.append([state, sig, n, _fmt(d["f_hz"]), val, _fmt(d.get(n + "_floor")),
                             _fmt(d.get(n + "_limit")), _fmt(d.get(n + "_ratio"))])
            if d.get("note"):
                rows.append([state, sig, "-", _fmt(d["f_hz"]), d["note"], "", "", ""])
    b.append(_table(["state", "signal", "channel", "f [Hz]", "ASD", "floor", "Table I limit",
                     "ratio"], rows))
    for path, alt in asd_figs:
        if path is not None:
            b.append(_img(path, alt))
    if res.get("budget_comparison") is not None:
        b.append("<h2>Noise budget</h2>")
        b.append("<p>The measured ASD of each regime's noise-only stretches beside the budget of "
                 "the law and gain state that ran (<code>quad-design budget</code>); ratio = "
                 "measured / budget, band-mean ASDs. 'floor': the data do not resolve the band; "
                 "'line': the band's budget is mostly an undamped line, not in steady state in "
                 "a run this short.</p>")
        for i, c in enumerate(res["budget_comparison"]):
            b.append(f"<h3>{html.escape(c['label'])}</h3>")
            if c.get("budget") is None:
                b.append(f'<p class="problem">{html.escape(c.get("problem", "no budget"))}</p>')
                continue
            path = _fig_budget(res, rv, c, i, out)
            if path is not None:
                b.append(_img(path, f"{c['label']}: measured and budget"))
            dofs = list(c["budget_ratio"])
            bands = c["budget_ratio"][dofs[0]]["bands"] if dofs else []
            rows = []
            for k, band in enumerate(bands):
                cells = [f"{band['lo_hz']:.3g}-{band['hi_hz']:.3g}"]
                for n in dofs:
                    r = c["budget_ratio"][n]["bands"][k]
                    cells.append("line" if r["line"] else "floor" if r["below_floor"]
                                 else _fmt(r["ratio"]))
                rows.append(cells)
            at = ["10 Hz"] + [("floor" if c["budget_ratio"][n]["at_10hz"]["below_floor"]
                               else _fmt(c["budget_ratio"][n]["at_10hz"]["ratio"])) for n in dofs]
            b.append(_table(["band [Hz]"] + dofs, [at] + rows))
    b.append("<h2>Latency and missed cycles</h2>")
    lat = res["latency"]
    b.append(_table(["quantity", "value"], [[k, _fmt(v)] for k, v in lat.items()]))
    if lat_fig is not None:
        b.append(_img(lat_fig, "osem -> drive latency histogram"))
    b.append(_table(["node", "cycles", "missed cycles", "missed fraction"],
                    [[n, _fmt(m.get("cycles")), _fmt(m.get("missed_cycles")), _fmt(m.get("missed_fraction"))]
                     for n, m in res["missed_cycles"].items()]))
    b.append("<h2>Diagnostics</h2>")
    b.append(_table(["status", "messages", "max level", "WARN", "ERROR", "last message"],
                    [[n, d["n"], d["max_level"], d["n_warn"], d["n_error"], d["last_message"]]
                     for n, d in res["diagnostics"].items()]))
    b.append("<h2>Topics</h2>")
    b.append(_table(["topic", "type", "messages", "role"],
                    [[t, i["type"], _fmt(i["count"]), i["role"] or ""] for t, i in res["topics"].items()]))
    page = ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>quad-review {html.escape(str(bag.get('path', '')))}</title>"
            f"<style>{_CSS}</style></head><body>" + "\n".join(b) + "</body></html>")
    p = out / "index.html"
    p.write_text(page, encoding="utf-8")
    return p
