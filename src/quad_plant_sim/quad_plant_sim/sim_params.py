"""Parameters of the simulator node: names, defaults, descriptions and checks (no ROS).

:data:`READ_ONLY` and :data:`RUNTIME` map each parameter name to ``(default,
description)``; the node declares them (a default of ``list`` is an empty string array,
declared by its type). :func:`check_static` and :func:`check_runtime` return the reason
a set of values is refused, or None; the node refuses to start, or refuses the change,
with that reason.
"""

import math

from quad_msgs_tools.node_params import shipped_defaults

from quad_plant_sim.scenario import KickSchedule, parse_kick
from quad_plant_sim.simulator import check_fault
from quad_plant_sim.stepper import MODES

__all__ = ["READ_ONLY", "RUNTIME", "RANGES", "CHOICES", "DISTURBANCE", "FAULT",
           "REALTIME_CLOCKS", "check_static", "check_runtime"]

#: Clocks of the realtime mode: a drift-free wall-clock thread or an rclpy timer.
REALTIME_CLOCKS = ("thread", "timer")

READ_ONLY = {
    "sample_rate_hz": (256.0, "sample rate of the simulation [Hz]"),
    "mode": ("lockstep", "lockstep (publishes /clock, waits for each drive) or realtime"),
    "realtime_clock": ("thread", "realtime sample clock: thread (drift-free wall-clock "
                                 "thread) or timer (rclpy timer)"),
    "seed": (0, "seed of the ground-motion and sensor-noise generators"),
    "perturb_seed": (-1, "-1 = the nominal plant; N >= 0 = model.perturbed(N), the paper's "
                         "random assembly errors"),
    "suspension": ("quad_aligo.yaml", "the suspension: a YAML path or a name in config/ "
                                      "(its file names its OSEM layout)"),
    "suspension_config": ("", "older name of suspension; when set it is used instead"),
    "osem_config": ("", "OSEM layout file to use instead of the one the suspension names "
                        "('' = the suspension's own)"),
    "duration_s": (0.0, "simulated time to run [s]; 0 runs until stopped"),
    "kicks": (list, "scheduled kicks 'T:DOF:SIZE[:KIND]'"),
    "lockstep_timeout_s": (0.5, "wall time to wait for a drive before counting a miss [s]"),
    "lockstep_peers": (1, "drive publishers to wait for before lockstep starts"),
    "wait_for_subscribers": (0, "osem subscribers to wait for before the run starts"),
    "wait_for_event_readers": (0, "events subscribers to wait for before the run starts "
                                  "(a reader matched at the start gets run_complete)"),
    "start_wait_s": (20.0, "longest wall time to wait for the peers [s]"),
    "clock_period_s": (0.0, "lockstep: publish /clock every this much simulated time [s] "
                            "(0 = every sample)"),
    "history_depth": (1000, "history of the per-sample publishers (osem, truth, /clock) "
                            "[samples]: a reliable reader lagging by more loses samples"),
    "publish_truth": (True, "publish every stage's Euler displacement on truth"),
    "truth_decimation": (1, "publish truth every N-th sample"),
    "exit_when_done": (False, "end the process when duration_s is reached"),
    "summary_path": ("", "JSON run summary (samples, missed cycles) written when the run "
                         "completes ('' = none)"),
}
RUNTIME = {
    "kick": ("", "kick at the next sample: 'DOF:SIZE[:KIND]' (N s or N)"),
    "ground": (True, "suspension-point (ground) motion on"),
    "sensor_noise": (True, "OSEM sensor noise on"),
    "ground_scale": (1.0, "factor on the configured ground-motion ASD"),
    "sensor_noise_scale": (1.0, "factor on the configured OSEM-noise ASD"),
    "fault_channel": ("", "OSEM channel of an injected sinusoidal fault ('' = none)"),
    "fault_amplitude_m": (0.0, "amplitude of the injected OSEM fault [m]"),
    "fault_frequency_hz": (3.0, "frequency of the injected OSEM fault [Hz]"),
}
# The defaults come from config/suite_params.yaml, the one source of node parameter
# defaults; the tables above give the type and the description. Not in that file: the
# timed kicks (an empty typed list) and the one-shot kick command.
_COMMANDS = ("kicks", "kick")
_SHIPPED = shipped_defaults("sim", [n for n in {**READ_ONLY, **RUNTIME} if n not in _COMMANDS])
READ_ONLY = {n: (_SHIPPED.get(n, d), text) for n, (d, text) in READ_ONLY.items()}
RUNTIME = {n: (_SHIPPED.get(n, d), text) for n, (d, text) in RUNTIME.items()}

#: Ranges of the numeric parameters, [lo, hi] inclusive (their descriptors carry them;
#: check_static / check_runtime add the strict bounds). Upper bounds: design choices, far
#: beyond any sensible value.
RANGES = {
    "sample_rate_hz": (1.0, 65536.0), "seed": (0, 2**31 - 1), "duration_s": (0.0, 1e7),
    "perturb_seed": (-1, 2**31 - 1),
    "lockstep_timeout_s": (1e-3, 3600.0), "lockstep_peers": (0, 64),
    "wait_for_subscribers": (0, 64), "wait_for_event_readers": (0, 64),
    "start_wait_s": (0.0, 3600.0), "clock_period_s": (0.0, 60.0),
    "history_depth": (1, 1 << 22), "truth_decimation": (1, 1 << 16),
    "ground_scale": (0.0, 1e6), "sensor_noise_scale": (0.0, 1e6),
    "fault_amplitude_m": (0.0, 1.0), "fault_frequency_hz": (0.0, 1e4),
}
#: The string parameters with a fixed set of values.
CHOICES = {"mode": MODES, "realtime_clock": REALTIME_CLOCKS}

#: Runtime parameters forwarded to ``PlantSimulator.set_disturbance``.
DISTURBANCE = ("ground", "sensor_noise", "ground_scale", "sensor_noise_scale")
#: Runtime parameters of ``PlantSimulator.set_fault``, in its argument order.
FAULT = ("fault_channel", "fault_amplitude_m", "fault_frequency_hz")


def _positive(v):
    return math.isfinite(v) and v > 0


def _nonnegative(v):
    return math.isfinite(v) and v >= 0


# Read-only parameters with a range, checked in this order: (name, valid, what it must be).
_RANGES = (
    ("mode", lambda v: v in MODES, f"one of {MODES}"),
    ("realtime_clock", lambda v: v in REALTIME_CLOCKS, f"one of {REALTIME_CLOCKS}"),
    ("sample_rate_hz", lambda v: isinstance(v, float) and _positive(v), "a finite number > 0 Hz"),
    ("duration_s", _nonnegative, "finite and >= 0 s"),
    ("lockstep_timeout_s", _positive, "finite and > 0 s"),
    ("start_wait_s", _positive, "finite and > 0 s"),
    ("clock_period_s", _nonnegative, "finite and >= 0 s"),
    *((n, lambda v: v >= 0, ">= 0") for n in ("lockstep_peers", "wait_for_subscribers",
                                             "wait_for_event_readers")),
    ("history_depth", lambda v: v >= 1, ">= 1"),
    ("perturb_seed", lambda v: v >= -1, ">= -1 (-1 = the nominal plant)"),
    ("truth_decimation", lambda v: v >= 1, ">= 1"),
)


def check_static(p):
    """Why the node's start values are refused, or None.

    Parameters
    ----------
    p : dict
        Every parameter of :data:`READ_ONLY` and :data:`RUNTIME` by name (``kicks``
        None or a list of str).

    Returns
    -------
    str or None
        The first problem, in the order of the ranges, the kick schedule, then
        :func:`check_runtime`.
    """
    for name, valid, what in _RANGES:
        if not valid(p[name]):
            return f"{name} must be {what}, got {p[name]!r}"
    try:
        KickSchedule(p["kicks"] or [], p["sample_rate_hz"])
    except ValueError as exc:
        return str(exc)
    return check_runtime(p)


def check_runtime(p):
    """Why a change of runtime parameters is refused, or None.

    Parameters
    ----------
    p : dict
        The changed parameters by name (any subset of :data:`RUNTIME`; others are
        ignored).

    Returns
    -------
    str or None
        The first problem: the kick, the fault channel and amplitude, the scales, the
        fault frequency.
    """
    try:
        if p.get("kick"):
            parse_kick(p["kick"], timed=False)
        check_fault(p.get("fault_channel"), p.get("fault_amplitude_m"))
        for name in ("ground_scale", "sensor_noise_scale"):
            v = p.get(name)
            if v is not None and not _nonnegative(v):
                return f"{name} must be finite and >= 0, got {v!r}"
        check_fault(frequency_hz=p.get("fault_frequency_hz"))
    except ValueError as exc:
        return str(exc)
    return None
