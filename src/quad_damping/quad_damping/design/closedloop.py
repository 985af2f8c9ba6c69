"""Offline time-domain closed loop: plant simulator + the discrete controllers of the node.

The plant is :class:`quad_plant_sim.simulator.PlantSimulator`; the controller is a
:class:`quad_damping.control.switching.LawSwitcher` around the same discrete laws the damping
node runs, and the call order is that of ``docs/architecture.md``: at sample ``k`` the
scheduled events (kicks, law or gain-state switches) are applied, the OSEM readings of
``k`` are read, the controller computes the drive from them, and the drive is held over
``[k, k+1)``. A lockstep ROS run with the same seed therefore reproduces these traces.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from quad_plant_sim.model import build_quad_model
from quad_plant_sim.osem import load_osem_geometry
from quad_plant_sim.simulator import PlantSimulator
from quad_damping.control.switching import LawSwitcher

__all__ = ["simulate", "ClosedLoopResult", "build_plant"]


@dataclass
class ClosedLoopResult:
    """Traces of one closed-loop run.

    Attributes
    ----------
    t : (k,) sample times [s]
    truth : (k, n) every generalised coordinate [m, rad] (names in ``truth_names``)
    osem : (k, 6) OSEM readings [m]
    drive : (k, 6) coil forces [N]
    euler : (k, 6) Euler-basis drive [N, N m]
    truth_names : list of str
    events : list of dict, the kicks and switches applied (with their sample index)
    """

    t: np.ndarray
    truth: np.ndarray
    osem: np.ndarray
    drive: np.ndarray
    euler: np.ndarray
    truth_names: list
    events: list = field(default_factory=list)

    def channel(self, name):
        """Truth trace of one channel, e.g. ``'L3.Y'``."""
        return self.truth[:, self.truth_names.index(name)]


def build_plant(fs, seed=0, ground=True, sensor_noise=True, model=None, geometry=None):
    """The nominal PlantSimulator (model and OSEM geometry from config).

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    seed : int
        Noise seed.
    ground, sensor_noise : bool
        Ground motion and OSEM sensor noise on or off.
    model : SuspensionModel, optional
        Default :func:`quad_plant_sim.model.build_quad_model`.
    geometry : OsemGeometry, optional
        Default :func:`quad_plant_sim.osem.load_osem_geometry`.

    Returns
    -------
    quad_plant_sim.simulator.PlantSimulator
    """
    model = build_quad_model() if model is None else model
    geometry = load_osem_geometry() if geometry is None else geometry
    return PlantSimulator(model, geometry, fs, seed=seed, ground=ground, sensor_noise=sensor_noise)


def _events(kick, switch_at, fs):
    ev = []
    for k in ([] if kick is None else (kick if isinstance(kick, list) else [kick])):
        if isinstance(k, (tuple, list)):
            k = dict(zip(("dof", "size", "kind", "t_s"), k))
        if not isinstance(k, dict) or "dof" not in k or "size" not in k:
            raise ValueError(f"kick must be {{'dof', 'size'[, 'kind', 't_s']}}, got {k!r}")
        ev.append(("kick", int(round(float(k.get("t_s", 0.0)) * fs)), k))
    for s in ([] if switch_at is None else (switch_at if isinstance(switch_at, list) else [switch_at])):
        if isinstance(s, (tuple, list)):
            s = dict(zip(("t_s", "law", "gain_state", "ramp_time_s"), s))
        if not isinstance(s, dict) or "t_s" not in s:
            raise ValueError(f"switch must be {{'t_s', 'law'/'gain_state'[, 'ramp_time_s']}}, got {s!r}")
        ev.append(("switch", int(round(float(s["t_s"]) * fs)), s))
    ev.sort(key=lambda e: e[1])
    return ev


def simulate(law, duration_s, fs, seed=0, kick=None, ground=True, sensor_noise=True,
             switch_at=None, gain_state="damping", ramp_time_s=5.0, plant=None,
             suspension=None, designs=None, **make_kwargs):
    """Run the plant with a damping law in the loop.

    Parameters
    ----------
    law : str, Controller or LawSwitcher
        A law name (wrapped in a LawSwitcher at ``gain_state``), or a ready object with
        ``step(y) -> u`` (a LawSwitcher is needed for ``switch_at``).
    duration_s : float
        Run length [s].
    fs : float
        Sample rate [Hz].
    seed : int
        Noise seed of the plant.
    kick : dict or list, optional
        ``{'dof': 'L', 'size': 1e-3, 'kind': 'impulse', 't_s': 0.0}`` (or a tuple in that
        order); M0 Euler impulse [N s] or step [N].
    ground, sensor_noise : bool
        Disturbances on or off.
    switch_at : dict or list, optional
        ``{'t_s': 60, 'law': 'interrupted', 'gain_state': 'damped', 'ramp_time_s': 5}``.
    gain_state : str
        Initial gain state when ``law`` is a name.
    ramp_time_s : float
        Default ramp of the switcher [s].
    plant : PlantSimulator, optional
        A ready plant (it is reset); default :func:`build_plant`.
    suspension, designs : str or path, optional
        Another suspension than the quad (a YAML path or a name in ``config/``) and its
        design bundle (default its own): the plant is its model and OSEM layout, and
        every law is built from the bundle as the damping node builds it
        (:meth:`quad_damping.control.stack.NodeLawStack.build`).

    Returns
    -------
    ClosedLoopResult
    """
    fs = float(fs)
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"fs must be a positive sample rate [Hz], got {fs!r}")
    d = float(duration_s)
    if not (math.isfinite(d) and d > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s!r}")
    n = int(round(d * fs))
    if suspension is not None or designs is not None:
        from quad_plant_sim import suspension as qsus
        from quad_damping.control.stack import NodeLawStack
        sus = qsus.load(suspension or qsus.DEFAULT_SUSPENSION)
        if plant is None:
            plant = build_plant(fs, seed=seed, ground=ground, sensor_noise=sensor_noise,
                                model=sus.model, geometry=sus.geometry)
        if isinstance(law, str) and "factory" not in make_kwargs:
            make_kwargs["factory"] = NodeLawStack(fs, suspension=sus, designs=designs).build
    sim = plant if plant is not None else build_plant(fs, seed=seed, ground=ground, sensor_noise=sensor_noise)
    if plant is not None:
        sim.set_disturbance(ground=ground, sensor_noise=sensor_noise)
        sim.reset()
    if isinstance(law, str):
        ctrl = LawSwitcher(fs=fs, ramp_time_s=ramp_time_s, law=law, gain_state=gain_state, **make_kwargs)
    else:
        ctrl = law
    events = _events(kick, switch_at, fs)
    if any(e[0] == "switch" for e in events) and not isinstance(ctrl, LawSwitcher):
        raise ValueError("switch_at needs a LawSwitcher (or a law name)")
    nt = len(sim.truth_names)
    Y, U, E = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 6))
    X = np.empty((n, nt))
    applied = []
    j = 0
    for k in range(n):
        while j < len(events) and events[j][1] <= k:
            kind, kk, spec = events[j]
            if kind == "kick":
                sim.kick(spec["dof"], float(spec["size"]), spec.get("kind", "impulse"))
            else:
                ctrl.switch(law=spec.get("law"), gain_state=spec.get("gain_state"),
                            ramp_time_s=spec.get("ramp_time_s"), new_state=spec.get("new_state"))
            applied.append({"type": kind, "sample": k, **spec})
            j += 1
        Y[k], X[k] = sim.output()
        U[k] = ctrl.step(Y[k])
        E[k] = ctrl.euler_output
        sim.step(U[k])
    return ClosedLoopResult(np.arange(n) / fs, X, Y, U, E, list(sim.truth_names), applied)
