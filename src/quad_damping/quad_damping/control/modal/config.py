"""The modal design configuration (``config/modal_design.yaml``): loading, checking,
merging, the suspension it is for and the per-mode target damping ratios."""

from __future__ import annotations

import copy

import numpy as np
import yaml

from quad_msgs_tools.paths import config_path
from quad_plant_sim.config import load_suspension
from quad_plant_sim.model import build_model, build_quad_model

__all__ = ["load_modal_config", "validate_modal_config", "model_of", "merge_config",
           "target_damping_ratios"]

_TWO_PI = 2.0 * np.pi

_REQUIRED = ("n_undamped", "filter", "target_decay_time_s", "max_damping_ratio", "families")

_FILTER_KEYS = {"lp_ratio", "lp_angle_deg", "notch_hz", "notch_depth", "notch_q"}


def load_modal_config(path=None):
    """Read the ``modal`` mapping of a modal design file.

    Parameters
    ----------
    path : str or path-like, optional
        A file name in the config directory or a path; default
        ``config/modal_design.yaml``.

    Returns
    -------
    dict
        The file's top-level ``modal`` mapping (not validated, see
        :func:`validate_modal_config`).

    Raises
    ------
    ValueError
        The file has no top-level ``modal`` mapping.
    """
    p = config_path(path or "modal_design.yaml")
    with open(p) as fh:
        data = yaml.safe_load(fh)
    if not isinstance(data, dict) or "modal" not in data:
        raise ValueError(f"{p}: expected a top-level 'modal' mapping")
    return data["modal"]


def validate_modal_config(cfg):
    """Check a ``modal`` design mapping.

    Parameters
    ----------
    cfg : dict
        ``modal`` mapping of a design file: ``n_undamped``, ``filter`` (keywords of
        :func:`~quad_damping.control.modal.filters.damping_filter_module`),
        ``target_decay_time_s``, ``max_damping_ratio`` and ``families`` (each with
        ``dofs``, ``R`` and optionally its own ``target_decay_time_s``).

    Returns
    -------
    dict
        ``cfg`` itself.

    Raises
    ------
    ValueError
        Naming what is missing or wrong.
    """
    if not isinstance(cfg, dict):
        raise ValueError(f"modal design config must be a mapping, got {type(cfg).__name__}")
    missing = [k for k in _REQUIRED if k not in cfg]
    if missing:
        raise ValueError(f"modal design config lacks {missing}")
    fams = cfg["families"]
    if not isinstance(fams, dict) or not fams:
        raise ValueError("modal design 'families' must be a non-empty mapping")
    for name, spec in fams.items():
        if not isinstance(spec, dict) or "dofs" not in spec or "R" not in spec:
            raise ValueError(f"family {name!r} needs 'dofs' and 'R'")
        dofs = list(spec["dofs"])
        R = np.atleast_1d(np.asarray(spec["R"], dtype=float))
        if R.size not in (1, len(dofs)):
            raise ValueError(f"family {name!r}: R has {R.size} values for {len(dofs)} channels")
        if not np.all(np.isfinite(R)) or np.any(R <= 0):
            raise ValueError(f"family {name!r}: R must be finite and > 0, got {R.tolist()}")
        tau = spec.get("target_decay_time_s")
        if tau is not None and not (np.isfinite(float(tau)) and float(tau) > 0):
            raise ValueError(f"family {name!r}: target_decay_time_s must be > 0, got {tau}")
    if not isinstance(cfg["filter"], dict):
        raise ValueError("modal design 'filter' must be a mapping of damping_filter_module keywords")
    bad = set(cfg["filter"]) - _FILTER_KEYS
    if bad:
        raise ValueError(f"unknown filter keys {sorted(bad)}")
    n = cfg["n_undamped"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"n_undamped must be an integer >= 0, got {n!r}")
    return cfg


def model_of(cfg):
    """The suspension model a modal design config is for (its ``suspension`` entry).

    Parameters
    ----------
    cfg : dict
        ``modal`` mapping; ``suspension`` names a suspension (a path, or a name in
        ``config/`` as :func:`quad_plant_sim.suspension.resolve_path` finds it; default
        ``quad_aligo.yaml``, the cached nominal quad).

    Returns
    -------
    quad_plant_sim.model.SuspensionModel
    """
    name = cfg.get("suspension", "quad_aligo.yaml")
    if name == "quad_aligo.yaml":
        return build_quad_model()
    from quad_plant_sim import suspension as qsus
    try:
        return qsus.load(name).model
    except Exception:  # noqa: BLE001 - not a suspension qsus can check: the file alone
        return build_model(load_suspension(name))


def merge_config(base, over):
    """A deep copy of ``base`` with the entries of ``over`` replaced, recursively.

    Parameters
    ----------
    base : dict
        The configuration (left unchanged).
    over : dict or None
        Entries to replace; a mapping value merges into a mapping of ``base``, anything
        else replaces the entry.

    Returns
    -------
    dict
        The merged configuration; it shares no mutable value with ``base`` or ``over``.
    """
    out = copy.deepcopy(base)
    for key, val in (over or {}).items():
        if isinstance(val, dict) and isinstance(out.get(key), dict):
            out[key] = merge_config(out[key], val)
        else:
            out[key] = copy.deepcopy(val)
    return out


def target_damping_ratios(freqs_hz, cfg):
    """Target damping ratios: just enough for ``target_decay_time_s``, at most zeta_max.

    ``zeta_i = min(zeta_max, 1 / (tau omega_i))`` -- a 1/e time of ``tau`` for every mode,
    which gives the lower modes the higher ratios, as the paper wants.

    Parameters
    ----------
    freqs_hz : array_like
        Mode frequencies [Hz].
    cfg : dict
        ``target_decay_time_s`` (``tau`` [s], > 0), ``max_damping_ratio`` (in (0, 0.2])
        and optionally ``min_damping_ratio`` (default 0).

    Returns
    -------
    ndarray
        ``zeta_i``, the shape of ``freqs_hz``.

    Raises
    ------
    ValueError
        ``tau`` or ``max_damping_ratio`` out of range.
    """
    tau = float(cfg["target_decay_time_s"])
    zmax = float(cfg["max_damping_ratio"])
    zmin = float(cfg.get("min_damping_ratio", 0.0))
    if not (tau > 0 and 0 < zmax <= 0.2 + 1e-12):
        raise ValueError(f"target_decay_time_s must be > 0 and max_damping_ratio in (0, 0.2], "
                         f"got {tau}, {zmax}")
    return np.clip(1.0 / (tau * _TWO_PI * np.asarray(freqs_hz)), zmin, zmax)
