"""The law registry: one dict from law name to factory, the only list of names.

A factory is called as ``factory(name, fs, **options)`` and returns an object that
satisfies :class:`quad_damping.control.law.Law`. The options every factory accepts:
``gain_state``, ``overrides``, ``design``, ``sensing``, ``actuation``; filter-bank laws
also take ``output_limit_n``, ``ramp_time_s`` and ``gain_states``.

Adding a law: write its module (a class with the Law interface and a factory) and add
one line to :data:`LAWS` (or call :func:`register_law` from a plug-in).
"""

import math

from quad_damping.control.law import ControllerError
from quad_damping.control.modal import make_hybrid_law, make_modal_law
from quad_damping.control.multimode import FILTER_LAWS, make_filter_law

__all__ = ["LAWS", "LAW_NAMES", "make_controller", "register_law", "law_names"]

#: name -> factory(name, fs, **options). Order is the order users see.
LAWS = {name: make_filter_law for name in FILTER_LAWS}
LAWS["modal"] = make_modal_law
LAWS["hybrid"] = make_hybrid_law

#: Every name the registry accepts, in order (a snapshot of :data:`LAWS` at import;
#: :func:`law_names` sees laws registered later).
LAW_NAMES = tuple(LAWS)


def law_names():
    """Names of every registered law, in registration order (tuple of str)."""
    return tuple(LAWS)


def register_law(name, factory):
    """Add a law to the registry.

    Parameters
    ----------
    name : str
        New, non-empty law name.
    factory : callable
        ``factory(name, fs, **options) -> Law``.

    Raises
    ------
    ControllerError
        A name already taken or not a non-empty str, or a factory that is not callable.
    """
    if not isinstance(name, str) or not name:
        raise ControllerError(f"law name must be a non-empty string, got {name!r}")
    if name in LAWS:
        raise ControllerError(f"law {name!r} is already registered")
    if not callable(factory):
        raise ControllerError(f"factory of law {name!r} must be callable")
    LAWS[name] = factory


def make_controller(name, fs, **options):
    """Build a damping law by name.

    Parameters
    ----------
    name : str
        A key of :data:`LAWS`.
    fs : float
        Sample rate [Hz], finite and > 0.
    **options
        Passed to the law's factory (see the module docstring).

    Returns
    -------
    Law

    Raises
    ------
    ControllerError
        An unknown name (the message lists the valid ones), a bad rate, or whatever the
        factory refuses (a missing design, a filter the rate cannot realise, ...).
    """
    if not isinstance(name, str) or name not in LAWS:
        raise ControllerError(f"unknown control law {name!r}; valid names: {', '.join(LAWS)}")
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        raise ControllerError(f"fs must be a positive sample rate [Hz], got {fs!r}") from None
    if not (math.isfinite(fs) and fs > 0):
        raise ControllerError(f"fs must be a positive sample rate [Hz], got {fs!r}")
    return LAWS[name](name, fs, **options)
