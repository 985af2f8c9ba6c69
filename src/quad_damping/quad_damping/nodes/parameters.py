"""Parameters of the damping and supervisor nodes: descriptions, the safety set, the
defaults (from ``config/suite_params.yaml``, the one source), the law schedule's syntax
and the supervisor's settings per suspension (:func:`suspension_supervisor`,
:func:`resolve_supervisor`). Pure (no rclpy): bring-up's plan and the tests read it
without ROS.

Supervisor settings per suspension: a suspension file may carry the supervisor's
thresholds in ``control.supervisor`` (docs/suspensions.md). Precedence, highest first:
the command line (bring-up's ``--supervisor-param``, a node's ``-p``), a params file
the user gives (``--params``), the suspension, the shipped defaults
(``config/suite_params.yaml``). bring-up knows which keys a user's file sets; a node
started by ``ros2 launch`` does not (the shipped file sets every key), so there a setting
whose start-up value is still the shipped one takes the suspension's
(:func:`node_supervisor_settings`).

Damping settings per suspension: likewise ``control.damping`` may give the damping node's
:data:`DAMPING_PER_SUSPENSION` (:func:`suspension_damping`, :func:`resolve_damping`), with
the same precedence (bring-up's ``--damping-param``). Only bring-up applies them: a damping
node started by ``ros2 launch`` keeps its params file's values.
"""

import math

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.node_params import parameter_descriptor, shipped_defaults
from quad_plant_sim.scenario import parse_switch

from quad_damping.control.excitation import KINDS as EXCITATION_KINDS
from quad_damping.control.excitation import SHAPINGS as EXCITATION_SHAPINGS
from quad_damping.control.registry import law_names
from quad_damping.control.stack import MAX_GAIN_MULTIPLIER
from quad_damping.supervisor import STATES, SupervisorConfig

__all__ = ["DAMPING_READ_ONLY", "DAMPING_RUNTIME", "DAMPING_GAINS", "DAMPING_SAFETY",
           "DAMPING_RANGES", "DAMPING_CHOICES",
           "DAMPING_DEFAULTS", "SUPERVISOR_NODE_PARAMS", "SUPERVISOR_CONFIG_NAMES",
           "SUPERVISOR_SAFETY", "SUPERVISOR_DEFAULTS", "SUPERVISOR_RUNTIME", "SUPERVISOR_RANGES",
           "SUPERVISOR_NOT_PER_SUSPENSION", "supervisor_config_values", "suspension_supervisor",
           "resolve_supervisor", "node_supervisor_settings", "DAMPING_PER_SUSPENSION",
           "damping_setting", "suspension_damping", "resolve_damping", "parse_law_schedule",
           "descriptor"]

# ----------------------------------------------------------------- damping node
DAMPING_READ_ONLY = {
    "sample_rate_hz": "sample rate of the osem stream and the laws [Hz]",
    "suspension": ("the plant the laws run on: a suspension YAML path or a name in config/ "
                   "(its OSEM layout gives the sensing and actuation matrices)"),
    "gain_states_file": "named gain sets (name in config/ or path)",
    "multimode_design": "multi-mode law design file",
    "modal_design": "modal law design file",
    "publish_wrench": "publish damping/wrench",
    "history_depth": ("history of the drive and wrench publishers [samples]: a reliable "
                      "reader lagging by more loses samples"),
    "wrench_decimation": "publish damping/wrench for every N-th answered sample",
    "diagnostics_period_s": "period of /diagnostics [s] on the steady (wall) clock",
    "law_schedule": ("scheduled law switches 'T:LAW[,T:LAW...]' [s after the first answered "
                     "sample's stamp]: the first answered sample stamped at or after it sets "
                     "control_law (exact to the sample, lockstep or realtime)"),
    "stamp_window_s": ("an osem stamp out of step with the node clock by more than this, "
                       "against the offset learnt from the stream, is dropped [s]"),
    "osem_range_m": ("plausibility range of an OSEM reading [m]: |y| beyond it is replaced "
                     "by the last good reading, like a non-finite one"),
    "osem_reliability": ("osem subscription QoS: reliable (matches reliable publishers only; "
                         "lockstep needs it) | best_effort (matches both)"),
    "drive_reliability": "drive and wrench publishers' QoS: reliable | best_effort",
    "autostart": ("configure and activate at start, the law on from the first sample "
                  "(false: a managed node, driven through its lifecycle services)"),
}
DAMPING_RUNTIME = {
    "control_law": "control law (a name of quad_damping.control.registry.LAWS)",
    "gain_state": "named set of gains (gain_states_file)",
    "damping_enabled": "false ramps the drive to zero",
    "ramp_time_s": "cross-fade time of law / gain / enable changes [s]",
    "disable_ramp_time_s": ("ramp to zero when damping_enabled turns false [s] (short: a "
                            "watchdog trip must cut the drive fast)"),
    "output_limit_n": "coil force limit [N]",
    "stale_timeout_s": "osem silence after which drives ramp to zero [s]",
    "stale_wall_timeout_s": ("osem silence on the wall (steady) clock after which drives ramp "
                             "to zero [s] (a dead lockstep simulator stops the node clock); "
                             "bring-up raises it to its maximum once a lockstep simulator "
                             "has ended its run (exit 0), while the recorder drains"),
    "designs": ("design bundle directory ('' = the suspension's own); its fingerprint must be "
                "the suspension's (or the bundle is for a fit of it: docs/suspensions.md), "
                "else the configure fails; a change at run time swaps the bundle (cross-faded "
                "over ramp_time_s after a pre-roll as long) or is refused with the reason"),
    **{f"excitation{k}": v for k, v in {
        "": ("excitation injection (LIGO's EXC point): off | multisine | sweep | noise; "
             "a kind starts one record, off stops it (ramped out over excitation_ramp_s)"),
        "_dofs": "excited Euler DOFs, 'L' or 'L,T,...'",
        "_band_hz": "excitation band [lo, hi] [Hz], 0 < lo < hi < sample_rate_hz / 2",
        "_amplitude": "rms per excited DOF over the measured periods [N for L,T,V; N m for R,P,Y]",
        "_period_s": "multisine period (resolution 1 / period), sweep duration, noise segment [s]",
        "_periods": "measured periods",
        "_settle_periods": "periods injected before the measured ones (transients die out)",
        "_ramp_s": "raised-cosine ramp on and off [s] (on: inside the first settle period)",
        "_seed": "seed of the multisine phases / the noise",
        "_orthogonal": "multisine: each DOF its own interleaved lines (all DOFs at once)",
        "_shaping": "multisine line amplitudes: flat | pink (~ 1/sqrt(f))",
        "_budget_fraction": ("the excitation's peak coil force is capped at this fraction of "
                             "output_limit_n, in (0, 1)"),
    }.items()},
}
DAMPING_GAINS = {f"gain.{d}": f"gain multiplier of the {d} loop" for d in DOFS}
#: Safety parameters: a params file given to bring-up must set them (no silent default).
DAMPING_SAFETY = ("output_limit_n", "stale_timeout_s", "disable_ramp_time_s", "osem_range_m")
#: Ranges of the numeric parameters, [lo, hi] inclusive (the parameter descriptors carry
#: them, so ``ros2 param describe`` shows them and rclpy refuses a value outside); the
#: on-set check adds the strict bounds (``> 0``) a range cannot express.
#: Upper bounds are design choices: far beyond any sensible value, short of absurd ones.
DAMPING_RANGES = {
    "sample_rate_hz": (1.0, 65536.0),
    "history_depth": (1, 1 << 20),
    "wrench_decimation": (1, 1 << 16),
    "diagnostics_period_s": (0.01, 3600.0),
    "stale_wall_timeout_s": (0.01, 3600.0),
    "stamp_window_s": (0.001, 86400.0),
    "osem_range_m": (1e-9, 1.0),
    "ramp_time_s": (0.0, 600.0),
    "disable_ramp_time_s": (0.0, 60.0),
    "output_limit_n": (0.0, 100.0),
    "stale_timeout_s": (0.001, 3600.0),
    "excitation_amplitude": (0.0, 100.0),
    "excitation_period_s": (0.01, 3600.0),
    "excitation_periods": (1, 100000),
    "excitation_settle_periods": (0, 1000),
    "excitation_ramp_s": (0.0, 600.0),
    "excitation_seed": (0, (1 << 31) - 1),
    "excitation_budget_fraction": (0.0, 1.0),
    **{f"gain.{d}": (0.0, float(MAX_GAIN_MULTIPLIER)) for d in DOFS},
}
#: The string parameters with a fixed set of values.
DAMPING_CHOICES = {"osem_reliability": ("reliable", "best_effort"),
                   "drive_reliability": ("reliable", "best_effort"),
                   "excitation": ("off", *EXCITATION_KINDS),
                   "excitation_shaping": EXCITATION_SHAPINGS}
#: Every declared parameter with its default, from config/suite_params.yaml (the one source).
DAMPING_DEFAULTS = shipped_defaults("damping", [*DAMPING_READ_ONLY, *DAMPING_RUNTIME, *DAMPING_GAINS])

# -------------------------------------------------------------- supervisor node
SUPERVISOR_NODE_PARAMS = {
    "damping_node": "name of the damping node (relative to the namespace)",
    "damping_gain_state": "gain state used in DAMPING",
    "damped_gain_state": "gain state used in DAMPED",
    "evaluate_period_s": "simulated time between state-machine evaluations [s]",
    "metrics_period_s": "period of supervisor/metrics on the node clock [s]",
    "param_timeout_s": "wall time to wait for the damping node's answer [s]",
    "summary_path": "JSON metrics summary written at shutdown ('' = none)",
    "history_depth": ("history of the osem, drive and truth subscriptions [samples]: the "
                      "supervisor may lag by that many without losing any"),
    "block_intake": ("realtime: take osem, drive and truth in blocks once per "
                     "evaluate_period_s (no executor wake-up per message); false, and always "
                     "under use_sim_time: one callback per message"),
    "silence_timeout_s": ("osem, or drive while osem flows, silent for this long on the wall "
                          "clock: TRIPPED (if damping) and ERROR [s]"),
    "silence_timeout_sim_s": ("the same when the node runs on simulated time (use_sim_time, "
                              "lockstep): a slow lockstep run pauses its streams, and the node "
                              "clock stops with a dead simulator [s wall]"),
    "suspension": ("the suspension whose control.supervisor settings replace the shipped "
                   "defaults of the settings still at them at start ('' = none; ros2 launch "
                   "sets it; quad-bringup resolves them itself)"),
}
#: The state machine's settings (quad_damping.supervisor.SupervisorConfig fields).
SUPERVISOR_CONFIG_NAMES = tuple(SupervisorConfig.__dataclass_fields__)
#: The settings that may change while running (thresholds and hold times, read live by
#: the state machine); the others shape its filters and stay read-only.
SUPERVISOR_RUNTIME = ("settle_rms_m", "settle_hold_s", "redamp_rms_m", "trip_rms_m",
                      "output_limit_n", "saturation_level", "trip_saturation_fraction",
                      "clear_fraction", "trip_holdoff_s", "saturation_grace_s", "auto_recover")
#: Ranges of the supervisor's numeric parameters, [lo, hi] inclusive (descriptors); -1
#: means "never" (inf) for redamp_rms_m and engage_after_s. Upper bounds: design choices,
#: far beyond any sensible value.
SUPERVISOR_RANGES = {
    "fs": (1.0, 65536.0), "band_order": (1, 8), "rms_time_s": (1e-3, 3600.0),
    "watchdog_time_s": (1e-3, 3600.0), "settle_rms_m": (0.0, 1.0),
    "settle_hold_s": (0.0, 3600.0), "redamp_rms_m": (-1.0, 1.0), "trip_rms_m": (0.0, 1.0),
    "output_limit_n": (0.0, 100.0), "saturation_level": (0.0, 1.0),
    "trip_saturation_fraction": (0.0, 1.0), "clear_fraction": (0.0, 1.0),
    "trip_holdoff_s": (0.0, 3600.0), "saturation_grace_s": (0.0, 3600.0),
    "engage_after_s": (-1.0, 86400.0), "evaluate_period_s": (1e-3, 60.0),
    "metrics_period_s": (0.01, 3600.0), "param_timeout_s": (0.01, 600.0),
    "history_depth": (1, 1 << 22), "silence_timeout_s": (0.01, 3600.0),
    "silence_timeout_sim_s": (0.01, 3600.0),
}
#: Safety parameters: a params file given to bring-up must set them (no silent default).
SUPERVISOR_SAFETY = ("trip_rms_m", "trip_saturation_fraction", "output_limit_n",
                     "watchdog_time_s", "saturation_level")
#: Every declared parameter with its default, from config/suite_params.yaml (the one source).
SUPERVISOR_DEFAULTS = shipped_defaults("supervisor", [*SUPERVISOR_NODE_PARAMS,
                                                     *SUPERVISOR_CONFIG_NAMES])


def parse_law_schedule(text):
    """``[(t_ns, law), ...]`` in time order from ``'T:LAW,T:LAW'`` (the damping node's
    ``law_schedule``); equal times keep their order.

    Raises
    ------
    ValueError
        A malformed entry or a law the registry does not know (with the reason).
    """
    out = []
    for spec in (x.strip() for x in str(text).split(",")):
        if not spec:
            continue
        t, law = parse_switch(spec)
        if law not in law_names():
            raise ValueError(f"law_schedule: unknown law {law!r} in {spec!r}; "
                             f"expected one of {law_names()}")
        out.append((int(round(t * 1e9)), law))
    return sorted(out, key=lambda e: e[0])     # stable: equal times keep their order


#: The nodes' descriptor builder (description, read-only flag, range, choices).
descriptor = parameter_descriptor


# ------------------------------------------------- supervisor settings per suspension
#: Settings a suspension may not give, with the reason: they belong to the run, not to
#: the plant.
SUPERVISOR_NOT_PER_SUSPENSION = {
    "fs": "the run's sample rate (bring-up's --rate sets it)",
    "output_limit_n": ("the damping node's coil limit, which the supervisor mirrors: set it "
                       "for both nodes in a params file"),
}


def supervisor_config_values(values):
    """Parameter values -> :class:`SupervisorConfig` fields (-1 = inf, the band a tuple)."""
    out = dict(values)
    for name in ("redamp_rms_m", "engage_after_s"):
        if name in out and isinstance(out[name], (int, float)) and out[name] == -1:
            out[name] = math.inf
    if "band_hz" in out:
        out["band_hz"] = tuple(out["band_hz"])
    return out


def _setting(key, value, where):
    """One supervisor setting checked against its shipped type and range; the value in
    parameter form (a float for a float setting). ``ValueError`` names ``where.key``."""
    if key not in SUPERVISOR_CONFIG_NAMES:
        raise ValueError(f"{where}.{key}: not a supervisor setting; known: "
                         f"{sorted(set(SUPERVISOR_CONFIG_NAMES) - set(SUPERVISOR_NOT_PER_SUSPENSION))}")
    shipped = SUPERVISOR_DEFAULTS[key]
    bad = ValueError(f"{where}.{key}: expected a {type(shipped).__name__} like {shipped!r}, "
                     f"got {value!r}")
    if isinstance(shipped, bool):
        if not isinstance(value, bool):
            raise bad
        return value
    if isinstance(shipped, str):
        if key == "initial_state" and value not in STATES:
            raise ValueError(f"{where}.{key}: expected one of {STATES}, got {value!r}")
        if not isinstance(value, str):
            raise bad
        return value
    if isinstance(shipped, list):
        if not isinstance(value, (list, tuple)) or len(value) != len(shipped):
            raise bad
        return [_number(float, value=v, bad=bad) for v in value]
    v = _number(type(shipped), value=value, bad=bad)
    lo, hi = SUPERVISOR_RANGES.get(key, (-math.inf, math.inf))
    if not lo <= v <= hi:
        raise ValueError(f"{where}.{key} = {value!r} is out of its range [{lo:g}, {hi:g}]")
    return v


def _number(kind, value, bad):
    # PyYAML (YAML 1.1) reads 1.0e6 (no exponent sign) as a string
    if isinstance(value, str) and kind is float:
        try:
            value = float(value)
        except ValueError:
            raise bad from None
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or (kind is int and not isinstance(value, int)) or not math.isfinite(value):
        raise bad
    return kind(value)


def suspension_supervisor(sus):
    """The supervisor settings a suspension gives (``control.supervisor``), checked.

    Parameters
    ----------
    sus : quad_plant_sim.suspension.Suspension

    Returns
    -------
    dict
        ``{setting: value}`` in parameter form (as ``config/suite_params.yaml``: -1 =
        never); empty when the suspension gives none.

    Raises
    ------
    ValueError
        Naming ``<file>: control.supervisor.<key>``: an unknown setting, one of
        :data:`SUPERVISOR_NOT_PER_SUSPENSION`, a value of the wrong type or out of its
        range.
    """
    where = f"{sus.path}: control.supervisor"
    out = {}
    for key, value in sus.supervisor_settings.items():
        if key in SUPERVISOR_NOT_PER_SUSPENSION:
            raise ValueError(f"{where}.{key}: not a suspension's setting: "
                             f"{SUPERVISOR_NOT_PER_SUSPENSION[key]}")
        out[key] = _setting(key, value, where)
    return out


def _layered(shipped, suspension, params_file, command_line):
    """``shipped`` overlaid by each layer in turn (only the keys it knows):
    ``(values, source)`` with ``source[k]`` the layer that set ``k``."""
    values, source = dict(shipped), dict.fromkeys(shipped, "shipped")
    for name, layer in (("suspension", suspension), ("params file", params_file),
                        ("command line", command_line)):
        for k, v in (layer or {}).items():
            if k in values:
                values[k], source[k] = v, name
    return values, source


def resolve_supervisor(suspension=None, params_file=None, command_line=None, fs=None):
    """The supervisor's settings and where each came from, layer over layer.

    Parameters
    ----------
    suspension, params_file, command_line : dict, optional
        ``{setting: value}`` of each layer (parameter form), lowest first after the
        shipped defaults: the suspension's (:func:`suspension_supervisor`), a user's
        params file's supervisor section (only the keys it sets), the command line's.
    fs : float, optional
        The run's sample rate [Hz] (the band is checked against it); default the shipped.

    Returns
    -------
    values : dict
        Every :class:`SupervisorConfig` setting (parameter form).
    source : dict
        ``{setting: 'shipped' | 'suspension' | 'params file' | 'command line'}``.

    Raises
    ------
    ValueError
        The settings together are not a valid configuration (e.g. ``settle_rms_m`` not
        below ``trip_rms_m``), naming the settings and where each came from.
    """
    values, source = _layered({k: SUPERVISOR_DEFAULTS[k] for k in SUPERVISOR_CONFIG_NAMES},
                              suspension, params_file, command_line)
    if fs is not None:
        values["fs"] = float(fs)
    try:
        SupervisorConfig.from_dict(supervisor_config_values(values))
    except (TypeError, ValueError) as exc:
        given = ", ".join(f"{k} = {values[k]!r} ({source[k]})" for k in sorted(values)
                          if source[k] != "shipped" and k in str(exc))
        raise ValueError(f"supervisor settings: {exc}" + (f" [{given}]" if given else "")) \
            from None
    return values, source


def node_supervisor_settings(suspension, given):
    """What a supervisor node started with ``suspension`` declares (``ros2 launch``).

    The node cannot tell a value a params file repeats from the shipped one, so a
    setting whose start-up value (``given``, the node's overrides) is absent or still the
    shipped default takes the suspension's; any other value was set on purpose and
    stays.

    Parameters
    ----------
    suspension : str
        A suspension YAML path or a name in ``config/`` ('' = none).
    given : dict
        ``{setting: value}`` the node was started with (params files and ``-p``).

    Returns
    -------
    dict
        ``{setting: value}`` to declare instead of the override; empty for ''.

    Raises
    ------
    ValueError
        The suspension does not load or its settings are bad (naming the key).
    """
    if not suspension:
        return {}
    from quad_plant_sim import suspension as qsus
    from quad_plant_sim.config import ConfigError
    try:
        sus = qsus.load(suspension)
    except ConfigError as exc:
        raise ValueError(f"suspension: {exc}") from None
    own = suspension_supervisor(sus)
    return {k: v for k, v in own.items()
            if k not in given or given[k] == SUPERVISOR_DEFAULTS[k]}


# ---------------------------------------------------- damping settings per suspension
#: The damping node's settings a suspension may give (``control.damping``): its coil
#: limit, ramps and OSEM plausibility range, which depend on the plant's coils, masses
#: and sensors. The others (rates, QoS, timeouts, laws) belong to the run.
DAMPING_PER_SUSPENSION = ("output_limit_n", "ramp_time_s", "disable_ramp_time_s",
                          "osem_range_m")


def damping_setting(key, value, where):
    """One damping setting checked against its shipped type and :data:`DAMPING_RANGES`;
    the value as a float. ``ValueError`` names ``where.key``."""
    if key not in DAMPING_PER_SUSPENSION:
        raise ValueError(f"{where}.{key}: not a damping setting a suspension may give; "
                         f"known: {sorted(DAMPING_PER_SUSPENSION)}")
    shipped = DAMPING_DEFAULTS[key]
    bad = ValueError(f"{where}.{key}: expected a {type(shipped).__name__} like {shipped!r}, "
                     f"got {value!r}")
    v = _number(float, value=value, bad=bad)
    lo, hi = DAMPING_RANGES.get(key, (-math.inf, math.inf))
    if not lo <= v <= hi:
        raise ValueError(f"{where}.{key} = {value!r} is out of its range [{lo:g}, {hi:g}]")
    if key == "output_limit_n" and v <= 0:       # the node's on-set check: > 0
        raise ValueError(f"{where}.{key} = {value!r} must be > 0 N")
    return v


def suspension_damping(sus):
    """The damping node's settings a suspension gives (``control.damping``), checked.

    Returns
    -------
    dict
        ``{setting: float}``; empty when the suspension gives none.

    Raises
    ------
    ValueError
        Naming ``<file>: control.damping.<key>``: an unknown setting, a value of the wrong
        type or out of its range.
    """
    where = f"{sus.path}: control.damping"
    return {key: damping_setting(key, value, where)
            for key, value in sus.damping_settings.items()}


def resolve_damping(suspension=None, params_file=None, command_line=None):
    """The damping node's :data:`DAMPING_PER_SUSPENSION` settings and where each came
    from, layer over layer (as :func:`resolve_supervisor`: shipped, suspension, a user's
    params file's damping section, the command line).

    Returns
    -------
    values : dict
    source : dict
        ``{setting: 'shipped' | 'suspension' | 'params file' | 'command line'}``.
    """
    values, source = _layered({k: DAMPING_DEFAULTS[k] for k in DAMPING_PER_SUSPENSION},
                              suspension, params_file, command_line)
    return values, source
