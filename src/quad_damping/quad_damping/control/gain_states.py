"""Named gain states (``config/gain_states.yaml``): per-DOF multipliers on a law's gains."""

import copy
from pathlib import Path

import numpy as np
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.paths import config_path

from quad_damping.control.law import ControllerError

__all__ = ["GAIN_STATES_FILE", "read_config", "load_gain_states", "gain_state_multipliers",
           "multipliers_from_mapping"]

GAIN_STATES_FILE = "gain_states.yaml"

# Parsed config files by (path, mtime, size): a law is built in the damping node's
# callbacks (a switch, an engage), and parsing the 800-line design file for it took
# ~1 s of a 2 s lockstep timeout on a loaded machine. A changed file is read again.
_CACHE = {}


def read_config(path, default, what, hint=""):
    """The YAML content of a config file, or ``path`` itself when it is a loaded mapping.

    Parameters
    ----------
    path : str, Path, dict or None
        A name in ``config/``, a file, or an already-loaded mapping (returned as is).
    default : str
        File name used when ``path`` is None.
    what : str
        What the file is, for the error message ("design file", ...).
    hint : str
        Appended to the not-found message (how to make the file).

    Raises
    ------
    ControllerError
        A missing file or one that is not valid YAML, with the file named.
    """
    if isinstance(path, dict):
        return path
    p = config_path(path or default)
    if not Path(p).is_file():
        raise ControllerError(f"{what} {p} not found" + (f"; {hint}" if hint else ""))
    st = Path(p).stat()
    key = (str(Path(p).resolve()), st.st_mtime_ns, st.st_size)
    if key not in _CACHE:
        try:
            with open(p) as fh:
                _CACHE[key] = yaml.safe_load(fh)
        except yaml.YAMLError as exc:
            raise ControllerError(f"{what} {p} is not valid YAML: "
                                  f"{str(exc).splitlines()[0]}") from None
    # a copy: callers may change what they get, the cache must not change
    return copy.deepcopy(_CACHE[key])


def load_gain_states(path=None):
    """Load ``config/gain_states.yaml``: ``{state: {dof: multiplier}}`` plus settings.

    Parameters
    ----------
    path : str or Path or dict, optional
        A path (name in ``config/`` or file), or an already-loaded mapping.

    Returns
    -------
    dict
        ``{'gain_states': {...}, 'output_limit_n': float, 'ramp_time_s': float}``.

    Raises
    ------
    ControllerError
        If the file is missing or a state is malformed.
    """
    d = read_config(path, GAIN_STATES_FILE, "gain-state file")
    if not isinstance(d, dict) or not isinstance(d.get("gain_states"), dict):
        raise ControllerError("gain-state file must have a 'gain_states' mapping")
    for name, m in d["gain_states"].items():
        multipliers_from_mapping(m, f"gain state {name!r}")
    return d


def multipliers_from_mapping(m, what):
    """Six finite multipliers (6,) from ``{dof: m}``, six numbers or one number.

    Raises
    ------
    ControllerError
        Unknown or missing DOFs, wrong length, non-finite values (``what`` names it).
    """
    if isinstance(m, dict):
        unknown = set(m) - set(DOFS)
        if unknown:
            raise ControllerError(f"{what}: unknown DOFs {sorted(unknown)}; valid: {', '.join(DOFS)}")
        missing = [d for d in DOFS if d not in m]
        if missing:
            raise ControllerError(f"{what}: missing DOFs {missing}")
        v = np.array([m[d] for d in DOFS], dtype=float)
    else:
        try:
            v = np.asarray(m, dtype=float)
        except (TypeError, ValueError):
            raise ControllerError(f"{what}: need six finite multipliers, got {m!r}") from None
        if v.ndim == 0:
            v = np.full(6, float(v))
    if v.shape != (6,) or not np.all(np.isfinite(v)):
        raise ControllerError(f"{what}: need six finite multipliers (L, T, V, R, P, Y), got {m!r}")
    return v


def gain_state_multipliers(gain_state, states=None):
    """Per-DOF multipliers (6,) of a named gain state, or of explicit multipliers.

    Parameters
    ----------
    gain_state : str, dict or array_like
        A state name of ``gain_states.yaml`` or ``{dof: m}`` / six numbers.
    states : dict or path, optional
        Loaded gain-state config (default: the file).
    """
    if isinstance(gain_state, str):
        cfg = load_gain_states(states)
        table = cfg["gain_states"]
        if gain_state not in table:
            raise ControllerError(f"unknown gain state {gain_state!r}; valid: {', '.join(table)}")
        return multipliers_from_mapping(table[gain_state], f"gain state {gain_state!r}")
    return multipliers_from_mapping(gain_state, "gain state")
