"""OSEM geometry of the top mass: sensing and actuation matrices.

Six co-located shadow sensors / coil actuators (OSEMs) sit around the top mass M0. OSEM
``i`` at position ``r_i`` (from the M0 centre of mass) with unit sensing axis ``a_i``
reads the displacement of the mass at ``r_i`` projected on ``a_i``. For a small motion
``x = (d, theta)`` (translation [m], rotation [rad] about x, y, z) the point moves by
``d + theta x r_i``, so the reading is ``a_i . d + theta . (r_i x a_i)``: row ``i`` of
the Euler -> OSEM matrix ``T`` is ``[a_i, r_i x a_i]``.

A coil force ``f_i`` along ``a_i`` applied at ``r_i`` gives the force ``f_i a_i`` and the
torque ``r_i x (f_i a_i)`` about the centre of mass: the wrench is ``T.T @ f`` (this is
why a co-located sensor/actuator set has actuation matrix ``inv(T.T)``).

The OSEM names and the stage that carries them come from the layout file (``stage:``;
``osems:`` in the file's order): aLIGO's quad names its top-mass OSEMs F1 F2 F3 LF RT
SD, its small triples T1 T2 T3 LF RT SD. The suite's topics carry six channels in the
file's order under the suite's slot names (:data:`quad_msgs_tools.conventions.OSEM_NAMES`).

The controller's matrices may carry a configured error (misalignment, gain error) for
robustness studies: ``sensing_matrix = inv(T) @ (I + E_s)`` and
``actuation_matrix = (I + E_a) @ inv(T.T)``; both errors act on the OSEM side (sensor or
coil), where a 6 x 6 error of a few per cent is dimensionally meaningful.
"""

from pathlib import Path

import re

import numpy as np
import yaml

from quad_msgs_tools.conventions import DOFS, OSEM_NAMES
from quad_msgs_tools.paths import config_path

__all__ = [
    "OsemGeometry", "load_osem_geometry", "osem_geometry_from_dict",
    "uniform_matrix_error", "skew",
]

#: Largest acceptable deviation of a sensing axis from unit length.
AXIS_NORM_TOL = 1e-6
#: Condition number of T above which a placement is rejected as singular.
MAX_CONDITION = 1e8
#: An OSEM name: a letter, then letters, digits or ``_``.
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def check_names(names):
    """Six unique OSEM names (tuple of str); raises ValueError naming the problem."""
    names = tuple(names)
    if len(names) != len(OSEM_NAMES):
        raise ValueError(f"OSEM names must be six (the suite's six-channel layout), got "
                         f"{len(names)}: {list(names)}")
    bad = [n for n in names if not isinstance(n, str) or not _NAME_RE.match(n)]
    if bad:
        raise ValueError(f"OSEM names must be a letter then letters, digits or '_', got {bad}")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"OSEM names must be unique, {dup} used twice")
    return names


def skew(v):
    """Cross-product matrix: ``skew(v) @ w == np.cross(v, w)``.

    Parameters
    ----------
    v : array_like, shape (3,)

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def uniform_matrix_error(seed, peak=0.1, size=6):
    """Random matrix error of the paper's robustness test.

    Parameters
    ----------
    seed : int or numpy.random.Generator
        Seed (or generator) of the uniform random numbers.
    peak : float
        Peak relative error; elements are uniform in ``[-peak, peak]`` (0.1 in the paper).
    size : int
        Matrix size.

    Returns
    -------
    numpy.ndarray, shape (size, size)
        ``E``; the perturbed matrix is ``I + E``.
    """
    peak = float(peak)
    if not np.isfinite(peak) or peak < 0:
        raise ValueError(f"uniform error peak must be finite and >= 0, got {peak}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    return rng.uniform(-peak, peak, size=(size, size))


def _check_error(error, what):
    """Validate a 6 x 6 error matrix; returns a float array (zeros for None)."""
    if error is None:
        return np.zeros((6, 6))
    e = np.asarray(error, dtype=float)
    if e.shape != (6, 6):
        raise ValueError(f"{what} error must be a 6 x 6 matrix, got shape {e.shape}")
    if not np.all(np.isfinite(e)):
        raise ValueError(f"{what} error has non-finite elements")
    if np.linalg.cond(np.eye(6) + e) > MAX_CONDITION:
        raise ValueError(f"{what} error makes I + E singular")
    return e


class OsemGeometry:
    """Positions and sensing axes of the six top-mass OSEMs.

    Parameters
    ----------
    positions : array_like, shape (6, 3)
        OSEM positions from the M0 centre of mass [m], rows in ``OSEM_NAMES`` order.
    axes : array_like, shape (6, 3)
        Unit sensing (and coil force) axes, same order.
    names : sequence of str
        Six unique OSEM names (default the quad's ``F1 F2 F3 LF RT SD``), in the order of
        the suite's six channels.
    sensing_error, actuation_error : array_like, shape (6, 6), optional
        Configured errors of the controller's matrices (see module docstring).
    suspension_point_to_com : array_like, shape (3,), optional
        Vector from the suspension point to the M0 centre of mass [m]; defines where the
        cage (which carries the OSEM bodies) is relative to M0. Zeros if not given
        (``suspension_point_given`` False).
    stage : str, optional
        The stage that carries the OSEMs (None: the top stage of the suspension).

    Raises
    ------
    ValueError
        On a wrong shape, non-finite number, zero or non-unit axis, or a placement whose
        Euler -> OSEM matrix is singular (the message names the unresolved motion).
    """

    def __init__(self, positions, axes, names=OSEM_NAMES, sensing_error=None,
                 actuation_error=None, suspension_point_to_com=None, stage=None):
        names = check_names(names)
        pos = np.asarray(positions, dtype=float)
        ax = np.asarray(axes, dtype=float)
        for arr, what in ((pos, "positions"), (ax, "axes")):
            if arr.shape != (6, 3):
                raise ValueError(f"OSEM {what} must have shape (6, 3), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                bad = [names[i] for i in range(6) if not np.all(np.isfinite(arr[i]))]
                raise ValueError(f"OSEM {what} not finite for {bad}")
        norms = np.linalg.norm(ax, axis=1)
        for name, nrm in zip(names, norms):
            if nrm == 0.0:
                raise ValueError(f"OSEM {name}: sensing axis is the zero vector")
            if abs(nrm - 1.0) > AXIS_NORM_TOL:
                raise ValueError(
                    f"OSEM {name}: sensing axis is not a unit vector (norm {nrm:.6g}); "
                    "give a unit vector")
        self.names = names
        self.positions = pos.copy()
        self.axes = ax.copy()
        self._T = np.hstack([ax, np.cross(pos, ax)])
        sv = np.linalg.svd(self._T, compute_uv=False)
        cond = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
        if cond > MAX_CONDITION:
            # Name the Euler motion that the placement cannot see: the right null vector.
            null = np.linalg.svd(self._T)[2][-1]
            dofs = [DOFS[i] for i in np.argsort(-np.abs(null)) if abs(null[i]) > 0.1]
            raise ValueError(
                f"OSEM placement is singular (condition number {cond:.3g}): no combination "
                f"of the readings resolves the motion mixing {dofs}")
        self.condition_number = float(cond)
        self.sensing_error = _check_error(sensing_error, "sensing")
        self.actuation_error = _check_error(actuation_error, "actuation")
        self.suspension_point_given = suspension_point_to_com is not None
        p = np.zeros(3) if suspension_point_to_com is None else np.asarray(
            suspension_point_to_com, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError("suspension_point_to_com must be 3 finite numbers [m]")
        self.suspension_point_to_com = p
        if stage is not None and (not isinstance(stage, str) or not stage):
            raise ValueError(f"OSEM stage must be a stage name, got {stage!r}")
        self.stage = stage

    def replaced(self, **changes):
        """A copy with constructor arguments replaced (``suspension_point_to_com``,
        ``stage``, ``names`` ...)."""
        kw = {"positions": self.positions, "axes": self.axes, "names": self.names,
              "sensing_error": self.sensing_error, "actuation_error": self.actuation_error,
              "suspension_point_to_com": (self.suspension_point_to_com
                                          if self.suspension_point_given else None),
              "stage": self.stage}
        kw.update(changes)
        return OsemGeometry(**kw)

    def slot(self, name):
        """Index (0..5) of an OSEM given by its own name or by the suite's slot name
        (``F1 .. SD``); raises ValueError for neither."""
        if name in self.names:
            return self.names.index(name)
        if name in OSEM_NAMES:
            return OSEM_NAMES.index(name)
        raise ValueError(f"unknown OSEM {name!r}; this layout has {list(self.names)} "
                         f"(suite channels {list(OSEM_NAMES)})")

    def euler_to_osem(self):
        """Euler -> OSEM matrix ``T``: readings = ``T @ x_M0``.

        Returns
        -------
        numpy.ndarray, shape (6, 6)
            Rows F1..SD; columns L, T, V [m/m] and R, P, Y [m/rad].
        """
        return self._T.copy()

    def sensing_matrix(self, error=None):
        """OSEM -> Euler matrix of the controller, ``inv(T) @ (I + E)``.

        Parameters
        ----------
        error : array_like, shape (6, 6), optional
            Error ``E`` on the OSEM side; the configured sensing error if None. Pass
            ``np.zeros((6, 6))`` for the nominal matrix.

        Returns
        -------
        numpy.ndarray, shape (6, 6)
            Rows L..Y [m/m, rad/m], columns F1..SD.
        """
        e = self.sensing_error if error is None else _check_error(error, "sensing")
        return np.linalg.solve(self._T, np.eye(6) + e)

    def actuation_matrix(self, error=None):
        """Euler force/torque -> coil force matrix, ``(I + E) @ inv(T.T)``.

        Parameters
        ----------
        error : array_like, shape (6, 6), optional
            Error ``E`` on the coil side; the configured actuation error if None.

        Returns
        -------
        numpy.ndarray, shape (6, 6)
            Rows F1..SD, columns L, T, V [N/N] and R, P, Y [N/(N m)].
        """
        e = self.actuation_error if error is None else _check_error(error, "actuation")
        return (np.eye(6) + e) @ np.linalg.inv(self._T.T)

    def wrench_from_coils(self, coil_forces):
        """M0 Euler wrench of the given coil forces, ``T.T @ f`` (true geometry).

        Parameters
        ----------
        coil_forces : array_like, shape (6,) or (k, 6)
            Coil forces [N] along each OSEM axis.

        Returns
        -------
        numpy.ndarray, shape (6,) or (k, 6)
            Force [N] along x, y, z and torque [N m] about x, y, z.
        """
        f = np.asarray(coil_forces, dtype=float)
        if f.shape[-1:] != (6,) or f.ndim > 2:
            raise ValueError(f"coil forces must have shape (6,) or (k, 6), got {f.shape}")
        return f @ self._T

    def cage_motion_matrix(self):
        """Map suspension-point motion to the cage motion at the M0 centre of mass.

        The cage is rigid and moves with the suspension point, so its point at
        ``p = suspension_point_to_com`` moves by ``d_sp + theta_sp x p``.

        Returns
        -------
        numpy.ndarray, shape (6, 6)
            ``x_cage = Lambda @ x_sp`` (both in L, T, V [m], R, P, Y [rad]).
        """
        lam = np.eye(6)
        lam[:3, 3:] = -skew(self.suspension_point_to_com)
        return lam

    def __repr__(self):
        return (f"OsemGeometry(names={self.names}, stage={self.stage!r}, "
                f"cond(T)={self.condition_number:.3g})")


def _error_from_config(entry, what):
    if entry is None:
        return None
    if isinstance(entry, dict):
        unknown = set(entry) - {"uniform_peak", "seed"}
        if unknown or "uniform_peak" not in entry:
            raise ValueError(
                f"errors.{what} must be null, a 6 x 6 list or {{uniform_peak, seed}}, "
                f"got keys {sorted(entry)}")
        return uniform_matrix_error(entry.get("seed"), entry["uniform_peak"])
    return entry


def osem_geometry_from_dict(cfg):
    """Build an :class:`OsemGeometry` from a parsed ``quad_osems.yaml`` mapping.

    Parameters
    ----------
    cfg : dict
        With ``osems`` (name -> ``{position_m, axis}``, six of them, in the order of the
        suite's channels), optional ``stage``, ``suspension_point_to_com_m`` and
        ``errors`` (``sensing``, ``actuation``).

    Returns
    -------
    OsemGeometry

    Raises
    ------
    ValueError
        On a number of OSEMs other than six, bad names or keys, or any geometry error.
    """
    if not isinstance(cfg, dict) or not isinstance(cfg.get("osems"), dict):
        raise ValueError("OSEM config needs a mapping 'osems: {F1: {...}, ...}'")
    osems = cfg["osems"]
    if len(osems) != len(OSEM_NAMES):
        # say it against the quad's names, the usual starting point of a layout file
        missing = [n for n in OSEM_NAMES if n not in osems]
        extra = [n for n in osems if n not in OSEM_NAMES]
        raise ValueError(f"OSEM config: six OSEMs needed (the suite's six-channel layout), "
                         f"got {len(osems)}: missing {missing}, unknown {extra} "
                         f"(against {list(OSEM_NAMES)})")
    names = check_names([str(n) for n in osems])
    unknown = set(cfg) - {"stage", "osems", "suspension_point_to_com_m", "errors"}
    if unknown:
        raise ValueError(f"OSEM config: unknown entries {sorted(unknown)}")
    pos, ax = [], []
    for n in names:
        entry = osems[n]
        if not isinstance(entry, dict) or "position_m" not in entry or "axis" not in entry:
            raise ValueError(f"OSEM {n}: needs 'position_m' and 'axis'")
        p, a = np.asarray(entry["position_m"], dtype=float), np.asarray(entry["axis"], dtype=float)
        if p.shape != (3,) or a.shape != (3,):
            raise ValueError(f"OSEM {n}: position_m and axis must be 3 numbers each")
        pos.append(p)
        ax.append(a)
    errors = cfg.get("errors") or {}
    stage = cfg.get("stage")
    return OsemGeometry(
        pos, ax, names,
        sensing_error=_error_from_config(errors.get("sensing"), "sensing"),
        actuation_error=_error_from_config(errors.get("actuation"), "actuation"),
        suspension_point_to_com=cfg.get("suspension_point_to_com_m"),
        stage=None if stage is None else str(stage))


def load_osem_geometry(name="quad_osems.yaml"):
    """Load the OSEM geometry from YAML.

    Parameters
    ----------
    name : str or pathlib.Path
        A path, or a file name in the suite's config directory.

    Returns
    -------
    OsemGeometry
    """
    p = Path(name)
    path = p if p.is_file() else config_path(name)
    with open(path) as fh:
        cfg = yaml.safe_load(fh)
    try:
        return osem_geometry_from_dict(cfg)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
