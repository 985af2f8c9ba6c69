"""Names shared by the report's modules: the error type, the study list, value helpers."""

import math

import numpy as np

__all__ = ["ReportError", "STUDIES", "MULTIMODE_LAWS"]

#: Studies in the order they run.
STUDIES = ("plant", "velocity", "multimode", "modal", "robustness")
MULTIMODE_LAWS = ("simple", "truncated", "interrupted", "resonant")
_TITLES = {"plant": "suspension modes", "velocity": "velocity sweep (Fig. 7)",
           "multimode": "multi-mode designs (Table II, Figs. 8-9)",
           "modal": "modal design and R sweep (Figs. 3-5)",
           "robustness": "robustness Monte Carlo (Fig. 6)"}


class ReportError(ValueError):
    """Invalid report request or reference file (with the reason)."""


def _jsonable(x):
    """Plain JSON types; non-finite floats become None (strict JSON has no inf/nan)."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, complex):
        return [x.real, x.imag]
    if x is None or isinstance(x, str):
        return x
    return str(x)


def _finite(v):
    return v is not None and isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(float(v))


def _fmt(v, unit="", digits=3):
    if v is None:
        return "n/a"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_fmt(x, "", digits) for x in v) + "]" + (f" {unit}" if unit else "")
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)):
        return f"{int(v)}{(' ' + unit) if unit else ''}"
    v = float(v)
    if not math.isfinite(v):
        return "does not settle" if v > 0 else "n/a"
    s = f"{v:.0f}" if 1e3 <= abs(v) < 1e6 else f"{v:.{digits}g}"
    return f"{s} {unit}".strip()
