"""Scenario specifications shared by the simulator node and the bring-up (no ROS).

Text forms, as typed on the command line or set as string parameters:

* kick: ``"T:DOF:SIZE[:KIND]"``, e.g. ``"20:L:1e-3"`` or ``"20:Y:1e-3:step"``; ``T`` the
  simulated time [s], ``DOF`` one of ``L T V R P Y`` (M0 Euler basis), ``SIZE`` the
  impulse [N s] or step [N], ``KIND`` ``impulse`` (default) or ``step``. An immediate
  kick (the simulator's ``kick`` parameter) omits ``T``: ``"DOF:SIZE[:KIND]"``.
* law switch: ``"T:LAW"``, e.g. ``"60:modal"``.

:class:`KickSchedule` turns a list of timed kicks into the sample index at which each is
applied, ``k = round(T * fs)``, the same rule the offline closed-loop simulator uses.
"""

import math
from dataclasses import dataclass

from quad_msgs_tools.conventions import DOFS

__all__ = ["Kick", "parse_kick", "parse_switch", "KickSchedule", "KICK_KINDS"]

#: Kinds of kick a simulator accepts.
KICK_KINDS = ("impulse", "step")


@dataclass(frozen=True)
class Kick:
    """A kick of the top mass: time [s] (None = now), DOF, size [N s or N], kind."""

    t: float
    dof: str
    size: float
    kind: str = "impulse"

    def to_event(self, t=None, stage="M0"):
        """The ``events``-topic JSON object of this kick (docs/architecture.md); ``stage``
        is the top stage it acts on (the suspension's; default the quad's M0)."""
        return {"type": "kick", "t": self.t if t is None else t, "dof": self.dof,
                "size": self.size, "kind": self.kind, "stage": stage}


def _number(text, what, spec):
    try:
        v = float(text)
    except ValueError:
        raise ValueError(f"{what} {text!r} in {spec!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{what} in {spec!r} must be finite, got {text!r}")
    return v


def parse_kick(spec, timed=True):
    """Parse a kick specification.

    Parameters
    ----------
    spec : str
        ``"T:DOF:SIZE[:KIND]"`` if ``timed`` else ``"DOF:SIZE[:KIND]"``.
    timed : bool

    Returns
    -------
    Kick

    Raises
    ------
    ValueError
        With the reason: wrong number of fields, unknown DOF or kind, non-numeric,
        non-finite or negative time.
    """
    if not isinstance(spec, str):
        raise ValueError(f"kick specification must be a string, got {type(spec).__name__}")
    parts = [p.strip() for p in spec.split(":")]
    n_min = 3 if timed else 2
    if not n_min <= len(parts) <= n_min + 1:
        form = "T:DOF:SIZE[:KIND]" if timed else "DOF:SIZE[:KIND]"
        raise ValueError(f"kick {spec!r} must have the form {form}")
    t = None
    if timed:
        t = _number(parts.pop(0), "time", spec)
        if t < 0:
            raise ValueError(f"kick time in {spec!r} must be >= 0 s")
    dof, size = parts[0], _number(parts[1], "size", spec)
    if dof not in DOFS:
        raise ValueError(f"unknown DOF {dof!r} in kick {spec!r}; expected one of {DOFS}")
    kind = parts[2] if len(parts) > 2 else "impulse"
    if kind not in KICK_KINDS:
        raise ValueError(f"unknown kick kind {kind!r} in {spec!r}; expected one of {KICK_KINDS}")
    return Kick(t, dof, size, kind)


def parse_switch(spec):
    """Parse ``"T:LAW"`` into ``(t [s], law)``; ``ValueError`` with the reason if malformed."""
    if not isinstance(spec, str) or spec.count(":") != 1:
        raise ValueError(f"law switch {spec!r} must have the form T:LAW")
    t_text, law = (p.strip() for p in spec.split(":"))
    t = _number(t_text, "time", spec)
    if t < 0:
        raise ValueError(f"switch time in {spec!r} must be >= 0 s")
    if not law:
        raise ValueError(f"law switch {spec!r} names no law")
    return t, law


class KickSchedule:
    """Timed kicks, handed out by sample index.

    Parameters
    ----------
    kicks : sequence of Kick or str
        Timed kicks (strings are parsed with :func:`parse_kick`).
    fs : float
        Sample rate [Hz]; a kick at time T is due at sample ``round(T * fs)``.
    """

    def __init__(self, kicks, fs):
        parsed = [parse_kick(k) if isinstance(k, str) else k for k in kicks]
        for k in parsed:
            if k.t is None:
                raise ValueError(f"scheduled kick {k} has no time")
        self.fs = float(fs)
        self._due = {}
        for k in parsed:
            self._due.setdefault(int(round(k.t * self.fs)), []).append(k)
        self.kicks = tuple(parsed)

    def due(self, k):
        """Kicks to apply at sample ``k`` (a list, usually empty)."""
        return self._due.get(k, [])
