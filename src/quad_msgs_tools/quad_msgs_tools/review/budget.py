"""Noise budgets in the review: loading them, finding the one that ran, the ratios.

The budget of a law is computed by ``quad_damping`` (``quad-design budget --json``,
schema ``quad-budget/1``; several in one ``quad-budget-set/1`` document) and handed to
the review as data: this package never imports ``quad_damping``. A *provider* is any
callable ``provider(law, gain_state, fs) -> budget dict or None``:

* :class:`BudgetSet` looks the budget up in loaded documents (``quad-review --budget FILE``);
* :class:`CommandProvider` asks the ``quad-design`` program for it (``quad-review
  --budget`` without a file): the JSON interface again, through a process, not an import;
* ``quad_damping.design.budget`` passes its own function (``quad-design budget --review
  BAG``).

:func:`compare` puts a measured :class:`~quad_msgs_tools.review.spectrum.HdrSpectrum`
beside a budget: per test-mass DOF and band of the budget's ``bands``, the measured
band-mean ASD over the estimate's bins, its floor, the budget's band-mean ASD (without
the slow lines) and their ratio; bands the data do not resolve say ``below_floor``, and
bands whose budget power is mostly an undamped line (not in steady state in a run of
minutes) say ``line``, and bands whose budget is below what the data resolve say
``budget_below_floor`` (the measurement there is the data's own floor, e.g. a
simulator's round-off).
"""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

__all__ = ["load_budgets", "BudgetSet", "CommandProvider", "compare", "ratio_summary", "BudgetError",
           "LINE_FRACTION", "MIN_BINS"]

#: A band whose budget power is more than this share in slow lines is not compared.
LINE_FRACTION = 0.1
#: Bins a band needs to be judged: the Hann main lobe is +-2 bins wide, so a band of
#: fewer bins mostly measures its neighbours (short segments, low frequencies).
MIN_BINS = 4


class BudgetError(ValueError):
    """A budget file that cannot be used."""


def _budgets_of(doc, where):
    if isinstance(doc, list):
        items = doc
    elif isinstance(doc, dict) and doc.get("schema") == "quad-budget-set/1":
        items = doc.get("budgets") or []
    elif isinstance(doc, dict) and doc.get("schema") == "quad-budget/1":
        items = [doc]
    else:
        raise BudgetError(f"{where}: not a noise budget (schema quad-budget/1 or "
                          "quad-budget-set/1, from `quad-design budget --json`)")
    for b in items:
        if not isinstance(b, dict) or "law" not in b or not isinstance(b.get("dofs"), dict):
            raise BudgetError(f"{where}: a budget without 'law' or 'dofs'")
    return list(items)


def load_budgets(path):
    """The budgets of a JSON file (one budget, a budget set, or a list of budgets).

    Raises
    ------
    BudgetError
        Unreadable, not JSON, or not a budget.
    """
    try:
        doc = json.loads(Path(path).read_text())
    except OSError as exc:
        raise BudgetError(f"cannot read budget file: {exc}") from None
    except ValueError as exc:
        raise BudgetError(f"budget file {path} is not JSON: {exc}") from None
    return _budgets_of(doc, str(path))


class BudgetSet:
    """A provider over loaded budgets: same law (and gain state, except for ``off``),
    preferring the sample rate of the run."""

    def __init__(self, budgets, source="file"):
        self.budgets = list(budgets)
        self.source = source

    def __call__(self, law, gain_state, fs):
        cands = [b for b in self.budgets if b.get("law") == law
                 and (law == "off" or b.get("gain_state") == gain_state)]
        if not cands:
            return None
        same = [b for b in cands if b.get("sample_rate_hz") is not None and fs
                and abs(float(b["sample_rate_hz"]) - float(fs)) < 1e-6]
        return (same or cands)[0]


class CommandProvider:
    """A provider that runs ``quad-design budget --law L --gain-state G --fs FS --json``.

    The program is looked up next to the running Python (a virtual environment's
    ``bin``) and on ``PATH``. Results are cached per (law, gain state, rate); a failure
    is remembered in :attr:`problems` and gives None.
    """

    source = "quad-design"

    def __init__(self, program="quad-design", timeout_s=300.0):
        exe = Path(sys.executable).with_name(program)
        self.program = str(exe) if exe.is_file() and os.access(exe, os.X_OK) else shutil.which(program)
        self.timeout_s = float(timeout_s)
        self.problems = []
        self._cache = {}

    def __call__(self, law, gain_state, fs):
        key = (law, gain_state, fs)
        if key in self._cache:
            return self._cache[key]
        out = None
        if self.program is None:
            self.problems.append("no budget: quad-design is not installed; give "
                                 "--budget FILE (from `quad-design budget --json`)")
        else:
            cmd = [self.program, "budget", "--law", law, "--gain-state",
                   gain_state if gain_state not in (None, "-") else "damping", "--json"]
            if fs:
                cmd += ["--fs", repr(float(fs))]
            try:
                p = subprocess.run(cmd, capture_output=True, text=True, timeout=self.timeout_s)
                if p.returncode == 0:
                    out = _budgets_of(json.loads(p.stdout), " ".join(cmd))[0]
                else:
                    self.problems.append(f"no budget for {law} ({gain_state}): "
                                         f"{p.stderr.strip().splitlines()[-1] if p.stderr.strip() else p.returncode}")
            except (OSError, subprocess.TimeoutExpired, ValueError) as exc:
                self.problems.append(f"no budget for {law} ({gain_state}): {exc}")
        self._cache[key] = out
        return out


def _arr(v):
    return np.array([np.nan if x is None else x for x in v], float)


def compare(spec, budget, names, rel_halfwidth=None):
    """Measured noise-only ASD against a budget, per DOF and band.

    Parameters
    ----------
    spec : HdrSpectrum
        The measured test-mass spectrum (channels ``names``).
    budget : dict
        One ``quad-budget/1`` budget.
    names : list of str
        Channel names of ``spec`` (``L3.L`` ...).
    rel_halfwidth : float, optional
        Half-width of the 10 Hz band; default the budget's ``at_band_hz``.

    Returns
    -------
    dict
        ``{DOF: {"bands": [{"lo_hz", "hi_hz", "measured", "floor", "budget", "ratio",
        "below_floor", "line"}], "at_10hz": {"band_hz", "measured", "floor", "budget",
        "ratio", "below_floor", "limit"}}}``; ``ratio`` = measured / budget (None when
        below the floor or no budget value). DOFs the budget lacks are left out.
    """
    out = {}
    for j, name in enumerate(names):
        d = budget["dofs"].get(name)
        if d is None:
            continue
        rows = []
        bands = d.get("bands") or {}
        edges = _arr(bands.get("edges_hz", []))
        tot = _arr(bands.get("total_without_lines", bands.get("total", [])))
        frac = _arr(bands.get("line_fraction", [0.0] * max(len(edges) - 1, 0)))
        for i in range(max(len(edges) - 1, 0)):
            lo, hi = float(edges[i]), float(edges[i + 1])
            m = spec.band(lo, hi)
            if m["n_bins"] == 0:
                continue
            meas, fl, res = float(m["asd"][j]), float(m["floor"][j]), bool(m["resolved"][j])
            bud = float(tot[i]) if i < tot.size and np.isfinite(tot[i]) else None
            line = bool(i < frac.size and frac[i] > LINE_FRACTION)
            ratio = meas / bud if (res and bud) else None
            rows.append({"lo_hz": lo, "hi_hz": hi, "n_bins": int(m["n_bins"]),
                         "measured": meas if res else None,
                         "floor": fl, "budget": bud, "ratio": ratio,
                         "below_floor": not res, "line": line,
                         "budget_below_floor": bool(bud is not None
                                                    and bud < spec.resolve_factor * fl)})
        b10 = d.get("band_10hz") or {}
        lo, hi = b10.get("band_hz") or budget.get("at_band_hz") or (9.9, 10.1)
        if rel_halfwidth is not None:
            f0 = budget.get("at_hz", 10.0)
            lo, hi = f0 * (1 - rel_halfwidth), f0 * (1 + rel_halfwidth)
        m = spec.band(float(lo), float(hi))
        if m["n_bins"] == 0:                 # narrower than a bin: the nearest bin
            m = spec.at(0.5 * (lo + hi), 0.5 * (hi - lo) / (0.5 * (lo + hi)))
        res = bool(m["resolved"][j])
        bud = b10.get("total_without_lines", b10.get("total"))
        meas = float(m["asd"][j])
        at = {"band_hz": [float(lo), float(hi)], "measured": meas if res else None,
              "floor": float(m["floor"][j]), "budget": bud,
              "ratio": (meas / bud) if (res and bud) else None, "below_floor": not res,
              "limit": d.get("limit_at_10hz")}
        out[name] = {"bands": rows, "at_10hz": at}
    return out


def ratio_summary(cmp, factor=1.5):
    """Worst band ratio per DOF among the judged bands: resolved, not a line, a budget
    above what the data resolve (``resolve_factor`` x the floor), at least
    :data:`MIN_BINS` bins."""
    out = {}
    for name, d in cmp.items():
        rs = [r["ratio"] for r in d["bands"] if r["ratio"] is not None and not r["line"]
              and not r.get("budget_below_floor") and r.get("n_bins", MIN_BINS) >= MIN_BINS]
        if rs:
            worst = max(rs, key=lambda r: abs(math.log(r)))
            out[name] = {"worst_ratio": worst, "n_bands": len(rs),
                         "within": bool(all(1 / factor <= r <= factor for r in rs))}
    return out
