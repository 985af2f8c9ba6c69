"""Registry factories of the ``'modal'`` and ``'hybrid'`` laws and their defaults: the
configured design (cached), the nominal OSEM geometry and the gain-state file's coil
limit and ramp time."""

from __future__ import annotations

import functools

import numpy as np

from quad_msgs_tools.conventions import DOFS
from quad_damping.control.gain_states import load_gain_states
from quad_damping.control.modal.config import load_modal_config, merge_config
from quad_damping.control.modal.controller import HybridController, ModalController, gain_vector
from quad_damping.control.modal.design import ModalDesign, design_modal
from quad_damping.control.multimode import default_matrices, make_filter_law

__all__ = ["make_modal_controller", "make_hybrid_controller", "make_modal_law",
           "make_hybrid_law"]


def _default_geometry(sensing, actuation):
    """Sensing and actuation matrices (6, 6); the nominal ``config/quad_osems.yaml`` ones
    for whichever is None."""
    sensing, actuation = default_matrices(sensing, actuation)
    S = np.asarray(sensing, float)
    A = np.asarray(actuation, float)
    if S.shape != (6, 6) or A.shape != (6, 6):
        raise ValueError(f"sensing and actuation matrices must be (6, 6), got {S.shape}, {A.shape}")
    return S, A


@functools.lru_cache(maxsize=4)
def _default_design():
    """The design of ``config/modal_design.yaml``, computed once."""
    return design_modal()


def _design_from(design, overrides):
    """The design to run: a given ModalDesign, or the configured one.

    ``overrides`` of the registry are per-DOF gain multipliers (as for every law); a
    mapping whose keys are keys of ``config/modal_design.yaml`` instead redesigns with
    those entries replaced.
    """
    if design is not None:
        if not isinstance(design, ModalDesign):
            raise TypeError(f"design must be a ModalDesign, got {type(design).__name__}")
        return design
    if _design_overrides(overrides):
        base = load_modal_config()
        return design_modal(cfg=merge_config(base, overrides))
    return _default_design()


def _design_overrides(overrides):
    """True when ``overrides`` is a mapping of design keys (a redesign), False for
    per-DOF gain multipliers; a mapping of neither kind raises ``KeyError``."""
    if not isinstance(overrides, dict) or not overrides:
        return False
    keys = set(overrides)
    if keys <= set(DOFS):
        return False
    base = load_modal_config()
    bad = keys - set(base)
    if bad:
        raise KeyError(f"unknown modal design keys {sorted(bad)}; valid: {sorted(base)} "
                       f"(or per-DOF gain overrides {list(DOFS)})")
    return True


def _registry_defaults(gain_states=None):
    """Output limit [N] and gain-ramp time [s] of the gain-state file (inf and 0 where
    the file gives none)."""
    g = load_gain_states(gain_states)
    return float(g.get("output_limit_n", np.inf)), float(g.get("ramp_time_s", 0.0))


def make_modal_controller(fs, gain_state="damping", overrides=None, design=None,
                          sensing=None, actuation=None, gain_states=None):
    """The registry's ``'modal'`` law: all families of the nominal quad.

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    gain_state : str, mapping or (6,) sequence
        Gain state name in ``config/gain_states.yaml``, or per-DOF multipliers.
    overrides : dict or (6,), optional
        Per-DOF gain multipliers (as for every law), or a mapping of
        ``config/modal_design.yaml`` ``modal`` keys to replace (a redesign).
    design : ModalDesign, optional
        A precomputed design (e.g. for a perturbed or identified suspension).
    sensing, actuation : ndarray (6, 6), optional
        Default: the nominal matrices of ``config/quad_osems.yaml``.
    gain_states : dict or path, optional
        Gain-state config (named states, coil limit, ramp time; default the file).

    Returns
    -------
    ModalController
    """
    d = _design_from(design, overrides)
    S, A = _default_geometry(sensing, actuation)
    limit, ramp = _registry_defaults(gain_states)
    c = ModalController(d, fs, S, A, gains=gain_vector(gain_state, gain_states),
                        output_limit_n=limit, ramp_time_s=ramp)
    c.gain_state = gain_state if isinstance(gain_state, str) else None
    if overrides is not None and not _design_overrides(overrides):
        c.set_overrides(overrides, ramp_time_s=0.0)
    return c


def make_hybrid_controller(fs, gain_state="damping", overrides=None, design=None,
                           sensing=None, actuation=None, multimode="interrupted",
                           multimode_design=None, gain_states=None):
    """The registry's ``'hybrid'`` law: modal L family, multi-mode elsewhere.

    Parameters
    ----------
    fs, gain_state, overrides, design, sensing, actuation, gain_states
        As for :func:`make_modal_controller`.
    multimode : str
        Name of the multi-mode law of :mod:`quad_damping.control.multimode` for the
        other DOFs (default ``'interrupted'``).
    multimode_design : dict or path, optional
        Its design file (default ``config/multimode_design.yaml``).

    Returns
    -------
    HybridController

    Raises
    ------
    ValueError
        The design has no ``'L'`` family.
    """
    d = _design_from(design, overrides)
    if "L" not in d.families:
        raise ValueError("the hybrid law needs an 'L' modal family")
    S, A = _default_geometry(sensing, actuation)
    limit, ramp = _registry_defaults(gain_states)
    modal_part = ModalController(d, fs, S, A, gains=gain_vector(gain_state, gain_states),
                                 families=["L"], output_limit_n=limit, ramp_time_s=ramp)
    modal_part.gain_state = gain_state if isinstance(gain_state, str) else None
    gain_overrides = overrides if (overrides is not None and not _design_overrides(overrides)) else None
    mm = make_filter_law(multimode, fs, gain_state=gain_state, overrides=gain_overrides,
                         sensing=S, actuation=A, output_limit_n=np.inf,
                         design=multimode_design, gain_states=gain_states)
    if gain_overrides is not None:
        modal_part.set_overrides(gain_overrides, ramp_time_s=0.0)
    return HybridController(modal_part, mm)


def make_modal_law(name, fs, **options):
    """Registry factory of ``'modal'``.

    Parameters
    ----------
    name : str
        The registry name (``'modal'``; not used).
    fs : float
        Sample rate [Hz].
    **options
        Keywords of :func:`make_modal_controller`.

    Returns
    -------
    ModalController
    """
    return make_modal_controller(fs, **options)


def make_hybrid_law(name, fs, **options):
    """Registry factory of ``'hybrid'``.

    Parameters
    ----------
    name, fs, **options
        As for :func:`make_modal_law`; ``options`` go to :func:`make_hybrid_controller`.

    Returns
    -------
    HybridController
    """
    return make_hybrid_controller(fs, **options)
