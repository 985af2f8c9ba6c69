"""Load and check the review settings (``config/review.yaml``)."""

from pathlib import Path

import yaml

from ..paths import config_path

__all__ = ["load_review_config", "ReviewConfigError"]


class ReviewConfigError(ValueError):
    """The review settings are missing or invalid."""


def _positive(d, key, where):
    v = d.get(key)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
        raise ReviewConfigError(f"{where}.{key} must be a number > 0, got {v!r}")
    return float(v)


def load_review_config(path=None):
    """Read the ``review`` section of ``review.yaml`` and validate it.

    Parameters
    ----------
    path : str or Path, optional
        File to read; ``config/review.yaml`` of the suite if omitted.

    Returns
    -------
    dict
        The ``review`` mapping (see the file for units and sources).

    Raises
    ------
    ReviewConfigError
        File missing or unreadable, or a value out of range.
    """
    try:
        p = Path(path) if path is not None else config_path("review.yaml")
        doc = yaml.safe_load(p.read_text())
    except (OSError, FileNotFoundError) as exc:
        raise ReviewConfigError(f"cannot read review settings: {exc}") from None
    except yaml.YAMLError as exc:
        raise ReviewConfigError(f"review settings are not valid YAML: {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("review"), dict):
        raise ReviewConfigError(f"{p} has no 'review' mapping")
    cfg = doc["review"]
    try:
        req = cfg["requirements"]
        _positive(req, "reference_hz", "requirements")
        for ch, v in req["limits_at_10hz"].items():
            if not isinstance(v, (int, float)) or not v > 0:
                raise ReviewConfigError(f"requirements.limits_at_10hz.{ch} must be > 0, got {v!r}")
        lo, hi = req["band_hz"]
        if not 0 < lo < hi:
            raise ReviewConfigError(f"requirements.band_hz must be 0 < lo < hi, got {req['band_hz']}")
        st = cfg["settling"]
        for f in st["fractions"]:
            if not 0 < f < 1:
                raise ReviewConfigError(f"settling.fractions must be in (0, 1), got {f!r}")
        for k in ("pre_s", "max_window_s"):
            _positive(st, k, "settling")
        if st["min_quiet_s"] < 0:
            raise ReviewConfigError("settling.min_quiet_s must be >= 0")
        w = cfg["welch"]
        _positive(w, "segment_s", "welch")
        _positive(w, "asd_at_hz", "welch")
        if not 0 <= w["overlap"] < 1:
            raise ReviewConfigError(f"welch.overlap must be in [0, 1), got {w['overlap']!r}")
        ns = cfg["noise_spectrum"]
        segs = ns["segment_s"]
        if not isinstance(segs, list) or not segs:
            raise ReviewConfigError("noise_spectrum.segment_s must be a list of lengths [s]")
        for v in segs:
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0:
                raise ReviewConfigError(f"noise_spectrum.segment_s must be > 0, got {v!r}")
        orders = ns["orders"]
        if (not isinstance(orders, list) or not orders
                or any(not isinstance(d, int) or isinstance(d, bool) or d < 0 for d in orders)):
            raise ReviewConfigError(f"noise_spectrum.orders must be integers >= 0, got {orders!r}")
        if not 0 <= ns["overlap"] < 1:
            raise ReviewConfigError(f"noise_spectrum.overlap must be in [0, 1), got {ns['overlap']!r}")
        for k in ("min_segments", "resolve_factor", "at_band_rel"):
            _positive(ns, k, "noise_spectrum")
        if not isinstance(ns["main_lobe_bins"], int) or ns["main_lobe_bins"] < 0:
            raise ReviewConfigError("noise_spectrum.main_lobe_bins must be an integer >= 0")
        _positive(ns, "hold_s", "noise_spectrum")
        for k in ("before_s", "start_s", "disturbance_s", "switch_s", "gain_ramp_s"):
            v = ns["exclude"][k]
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not v >= 0:
                raise ReviewConfigError(f"noise_spectrum.exclude.{k} must be a number >= 0, "
                                        f"got {v!r}")
        if ns["hold_s"] < ns["exclude"]["before_s"]:
            raise ReviewConfigError("noise_spectrum.hold_s must be >= exclude.before_s")
        pl = cfg["plots"]
        _positive(pl, "overview_bin_s", "plots")
        _positive(pl, "max_points", "plots")
        pre, post = pl["event_window_s"]
        if pre < 0 or post <= 0:
            raise ReviewConfigError("plots.event_window_s must be [pre >= 0, post > 0]")
        lat = cfg["latency"]
        lo, hi = lat["histogram_range_s"]
        if not 0 < lo < hi:
            raise ReviewConfigError("latency.histogram_range_s must be 0 < lo < hi")
        _positive(lat, "histogram_bins", "latency")
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, ReviewConfigError):
            raise
        raise ReviewConfigError(f"review settings incomplete or malformed: {exc!r}") from None
    return cfg
