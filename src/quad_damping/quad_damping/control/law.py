"""The interface every damping law implements, and the error it raises.

A law maps the six top-mass OSEM readings [m] of one sample to six coil forces [N]. The
switcher (:mod:`quad_damping.control.switching`), the node's law stack
(:mod:`quad_damping.control.stack`) and the offline closed loop
(:mod:`quad_damping.design.closedloop`) use only what :class:`Law` names, so a new law is
one module with a class that satisfies it plus one entry in
:data:`quad_damping.control.registry.LAWS`.
"""

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Law", "ControllerError"]


class ControllerError(ValueError):
    """Invalid controller request or configuration (with the reason)."""


@runtime_checkable
class Law(Protocol):
    """A damping law (structural type: nothing needs to inherit from it).

    Attributes
    ----------
    name : str
        Registry name of the law.
    fs : float
        Sample rate [Hz].
    gain_state : str or None
        Name of the gain state in use (None for explicit multipliers).
    euler_input : numpy.ndarray, shape (6,)
        Euler-basis top-mass displacement of the last sample [m, rad].
    euler_output : numpy.ndarray, shape (6,)
        Euler-basis force/torque applied at the last sample [N, N m].
    saturated : numpy.ndarray of bool, shape (6,)
        Coils clipped at the output limit at the last sample.
    faults : numpy.ndarray of bool, shape (6,)
        Euler channels that held their output at the last sample (non-finite input).
    ramping : bool
        True while a gain change is being ramped in.
    """

    name: str
    fs: float
    gain_state: "str | None"
    euler_input: np.ndarray
    euler_output: np.ndarray
    saturated: np.ndarray
    faults: np.ndarray

    @property
    def ramping(self) -> bool: ...

    def reset(self) -> None:
        """Zero every internal state and the last output."""

    def step(self, y_osem) -> np.ndarray:
        """(6,) OSEM readings [m] -> (6,) coil forces [N]."""

    def block(self, Y) -> np.ndarray:
        """(k, 6) -> (k, 6): the same numbers as k calls of :meth:`step`."""

    def settle_to(self, u_euler=None) -> None:
        """Put the state where a constant Euler input ``u_euler`` (6,) leaves it."""

    def set_gain_state(self, gain_state, ramp_time_s=None, states=None) -> None:
        """Ramp to a named gain state or six multipliers over ``ramp_time_s`` [s]."""

    # Optional, for a law with an internal model (the modal laws), used by LawSwitcher
    # when present: observe_applied(u_euler) -- the Euler force actually applied at the
    # last sample; warm_start(Y, U) -- replay past readings (k, 6) [m] with the applied
    # Euler forces (k, 6); warm_start_time_s -- the history it needs [s].
