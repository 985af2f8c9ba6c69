"""``quad-bringup``'s scenario: command line, the plan of nodes and arguments, the summary.

No node here: :func:`parse_args` and :func:`build_plan` turn the command line and the
params file into the nodes to start; :func:`summarize` and :func:`print_summary` turn
what the run observed into the result. :mod:`quad_damping.nodes.bringup` runs it.

The supervisor's settings are resolved here, layer over layer (highest first): the
command line (``--supervisor-param KEY=VALUE``), a params file the user gives
(``--params``: the keys its supervisor section sets), the suspension's
``control.supervisor``, the shipped defaults (``config/suite_params.yaml``, also when it
is the params file). The supervisor gets every setting that is not the params file's with
``-p``; the summary names where each came from (:func:`supervisor_thresholds_text`).
The damping node's per-suspension safety settings (``control.damping``,
``--damping-param``) are resolved the same way (:func:`damping_settings`).
"""


import argparse
import json
import math
import os
import sys
from pathlib import Path

import yaml

from quad_msgs_tools.conventions import DEFAULT_NAMESPACE, TOPICS
from quad_msgs_tools.node_params import (SUITE_PARAMS_FILE, ParamsFileError, check_params_file,
                                        load_params_file)
from quad_msgs_tools.node_runtime import EXECUTOR_KINDS
from quad_msgs_tools.paths import config_path
from quad_plant_sim.scenario import parse_kick, parse_switch

from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import ConfigError

from quad_damping.control.bundle import BundleError, bundle_dir, check_bundle
from quad_damping.control.registry import law_names
from quad_plant_sim.sim_params import RANGES as SIM_RANGES
from quad_damping.nodes.parameters import (DAMPING_PER_SUSPENSION, DAMPING_RANGES,
                                           DAMPING_SAFETY, SUPERVISOR_CONFIG_NAMES,
                                           SUPERVISOR_NOT_PER_SUSPENSION, SUPERVISOR_RANGES,
                                           SUPERVISOR_SAFETY, _setting, damping_setting,
                                           resolve_damping, resolve_supervisor,
                                           suspension_damping, suspension_supervisor)

__all__ = ["parse_args", "build_plan", "summarize", "print_summary", "NodeSpec", "NODES",
           "DEFAULT_KICKS", "DEFAULT_SWITCHES", "BundleError", "resolve_suspension",
           "supervisor_settings", "supervisor_thresholds_text", "damping_settings"]

#: Largest per-sample history bring-up asks for in lockstep [samples]: 17 min at 256 Hz.
MAX_HISTORY_DEPTH = 262144

#: The suite's nodes: name -> (module run with ``python -m``, console script).
NODES = {
    "sim": ("quad_plant_sim.sim_node", "quad-sim"),
    "damping": ("quad_damping.nodes.damping_node", "quad-damping"),
    "supervisor": ("quad_damping.nodes.supervisor_node", "quad-supervisor"),
    "recorder": ("quad_msgs_tools.recorder_node", "quad-record"),
}

#: The default scenario's kicks [s : DOF : N s]. The first, during DAMPING, is what the
#: supervisor settles before it goes DAMPED. The second comes once the 80 s switch to
#: hybrid has finished its pre-roll and cross-fade (2 x 5 s ramp) plus 5 s, and is large
#: enough (0.1 N s, test-mass peak ~2e-4 m) for its 2 % tail to stand above the measured
#: ground motion, so `quad-review` can measure its settling and compare it with the
#: design study (test/test_review_settling.py).
DEFAULT_KICKS = ["5:L:1e-3", "95:L:0.1"]
DEFAULT_SWITCHES = ["80:hybrid"]


class NodeSpec:
    """One node to start: name, module, and its ``--ros-args`` list."""

    def __init__(self, name, module, ros_args):
        self.name, self.module, self.ros_args = name, module, list(ros_args)

    def __repr__(self):
        return f"NodeSpec({self.name!r}, {self.module!r}, {self.ros_args!r})"


# ---------------------------------------------------------------------- arguments

def _ros_value(v):
    """A value as ``-p name:=value`` text (YAML syntax, as rcl parses it)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_ros_value(x) if not isinstance(x, str) else f"'{x}'"
                              for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def parse_args(argv=None):
    """Parse the command line (``argparse``); raises ``SystemExit`` on bad input.

    Scenario strings are validated here so that a typo fails before anything starts.
    """
    ap = argparse.ArgumentParser(
        prog="quad-bringup",
        description="Run the quad damping suite (simulator, damping node, supervisor, "
                    "recorder) through a scenario and print a summary.")
    ap.add_argument("--duration", type=float, default=160.0,
                    help="simulated seconds to run (default 160)")
    ap.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    ap.add_argument("--rate", type=float, default=None,
                    help="sample rate [Hz] (default: suite_params.yaml, 256)")
    ap.add_argument("--law", default=None, help="initial control law (default: suite_params.yaml)")
    ap.add_argument("--switch-at", action="append", default=None, metavar="T:LAW",
                    help=f"switch the law at simulated time T (repeatable; default "
                         f"{' '.join(DEFAULT_SWITCHES)}; 'none' for no switch)")
    ap.add_argument("--kick", action="append", default=None, metavar="T:DOF:SIZE[:KIND]",
                    help=f"kick the top mass (N s or N; repeatable; default "
                         f"{' '.join(DEFAULT_KICKS)}; 'none' for no kick)")
    ap.add_argument("--bag", default=None, metavar="DIR",
                    help="bag directory (default out/bringup-<timestamp>/bag)")
    ap.add_argument("--no-bag", action="store_true", help="do not start the recorder")
    ap.add_argument("--no-supervisor", action="store_true",
                    help="do not start the supervisor (the damping node runs as configured)")
    ap.add_argument("--out", default=None, metavar="DIR",
                    help="output directory (default out/bringup-<timestamp>)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    ap.add_argument("--clock-topic", default=TOPICS["clock"],
                    help="topic of the simulated clock (default /clock; give each "
                         "suspension its own to run several lockstep suites at once)")
    ap.add_argument("--params", default=None, help="parameter file (default config/suite_params.yaml)")
    ap.add_argument("--suspension", default=None, metavar="S",
                    help="the plant: a suspension YAML path or a name in config/ (default: "
                         "the params file's, the aLIGO quad)")
    ap.add_argument("--perturb-seed", type=_perturb_seed, default=None, metavar="N",
                    help="run the simulator on model.perturbed(N), the paper's random "
                         "assembly errors (-1 = the nominal plant; default: the params "
                         "file's perturb_seed)")
    ap.add_argument("--designs", default=None, metavar="DIR",
                    help="design bundle directory (default: the suspension's own); refused "
                         "unless it was made for the suspension (its fingerprint)")
    ap.add_argument("--supervisor-param", action="append", default=[], metavar="KEY=VALUE",
                    help="a supervisor setting (repeatable; a SupervisorConfig name, the value "
                         "as YAML): wins over the params file and the suspension's "
                         "control.supervisor")
    ap.add_argument("--damping-param", action="append", default=[], metavar="KEY=VALUE",
                    help="a damping node safety setting (repeatable; one of "
                         f"{', '.join(DAMPING_PER_SUSPENSION)}, the value as YAML): wins over "
                         "the params file and the suspension's control.damping")
    ap.add_argument("--expect-trip", action="store_true",
                    help="the scenario expects a watchdog trip (without it a trip makes the "
                         "result a failure; with it, no trip does)")
    ap.add_argument("--single-process", action="store_true",
                    help="all nodes in this process on one executor")
    ap.add_argument("--executor", choices=EXECUTOR_KINDS, default="events")
    ap.add_argument("--observer-nice", type=int, default=10, metavar="N",
                    help="niceness of the supervisor and recorder processes (default 10): "
                         "on a small host they must not take the CPU from the control "
                         "path (simulator -> damping node); 0 = as the others")
    ap.add_argument("--timeout", type=float, default=None,
                    help="wall-clock limit [s] (default: generous, from the duration)")
    ap.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID for all nodes")
    ap.add_argument("--quiet", action="store_true", help="print only the summary")
    a = ap.parse_args(argv)

    def fail(msg):
        ap.error(msg)

    if not (math.isfinite(a.duration) and a.duration > 0):
        fail(f"--duration must be > 0 s, got {a.duration}")
    if a.rate is not None and not (math.isfinite(a.rate) and a.rate > 0):
        fail(f"--rate must be > 0 Hz, got {a.rate}")
    if not a.namespace.startswith("/") or a.namespace.endswith("/") and a.namespace != "/":
        fail(f"--namespace must be absolute without a trailing '/', got {a.namespace!r}")
    kicks = DEFAULT_KICKS if a.kick is None else [k for k in a.kick if k != "none"]
    switches = DEFAULT_SWITCHES if a.switch_at is None else [s for s in a.switch_at
                                                             if s != "none"]
    try:
        a.kicks = [parse_kick(k) for k in kicks]
        a.switches = sorted((parse_switch(s) for s in switches), key=lambda x: x[0])
    except ValueError as exc:
        fail(str(exc))
    LAW_NAMES = law_names()
    for _, law in a.switches:
        if law not in LAW_NAMES:
            fail(f"unknown law {law!r} in --switch-at; expected one of {LAW_NAMES}")
    if a.law is not None and a.law not in LAW_NAMES:
        fail(f"unknown --law {a.law!r}; expected one of {LAW_NAMES}")
    a.supervisor_params = {}
    for text in a.supervisor_param:
        key, eq, value = text.partition("=")
        key = key.strip()
        if not eq or not key:
            fail(f"--supervisor-param: expected KEY=VALUE, got {text!r}")
        if key in SUPERVISOR_NOT_PER_SUSPENSION:
            fail(f"--supervisor-param {key}: {SUPERVISOR_NOT_PER_SUSPENSION[key]}")
        try:
            a.supervisor_params[key] = _setting(key, yaml.safe_load(value),
                                                "--supervisor-param")
        except (ValueError, yaml.YAMLError) as exc:
            fail(str(exc).splitlines()[0])
    a.damping_params = {}
    for text in a.damping_param:
        key, eq, value = text.partition("=")
        key = key.strip()
        if not eq or not key:
            fail(f"--damping-param: expected KEY=VALUE, got {text!r}")
        try:
            a.damping_params[key] = damping_setting(key, yaml.safe_load(value),
                                                    "--damping-param")
        except (ValueError, yaml.YAMLError) as exc:
            fail(str(exc).splitlines()[0])
    for k in a.kicks:
        if k.t >= a.duration:
            fail(f"kick at {k.t} s is not inside --duration {a.duration} s")
    for t, _ in a.switches:
        if t >= a.duration:
            fail(f"switch at {t} s is not inside --duration {a.duration} s")
    return a


def _load_params(path, a):
    """The params file's sections, checked against the shipped file: an unknown key under
    a node or a missing safety parameter of a node that runs is a ParamsFileError."""
    shipped = load_params_file(config_path(SUITE_PARAMS_FILE))
    # the supervisor's and the damping node's safety keys are checked once the suspension
    # is known (its control.supervisor / control.damping state them too:
    # supervisor_settings, damping_settings)
    required = {}
    ranges = {"damping": DAMPING_RANGES, "supervisor": SUPERVISOR_RANGES, "sim": SIM_RANGES}
    for w in check_params_file(path, shipped, required, ranges):
        print(f"[bringup] WARNING: {w}", file=sys.stderr)
    return load_params_file(path)


def _perturb_seed(text):
    """--perturb-seed: an integer >= -1 (argparse type)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if v < -1:
        raise argparse.ArgumentTypeError(f"must be >= -1 (-1 = the nominal plant), got {v}")
    return v


def resolve_suspension(a, file_params, rate):
    """The suspension, its design bundle and their check, before anything starts.

    Returns
    -------
    (Suspension, pathlib.Path)

    Raises
    ------
    BundleError
        A suspension that does not load, no bundle, or a bundle made for another
        suspension or a lower rate (one line naming both).
    """
    sim = file_params.get("sim", {})
    name = (a.suspension or sim.get("suspension_config") or sim.get("suspension")
            or qsus.DEFAULT_SUSPENSION)
    try:
        sus = qsus.load(name)
    except ConfigError as exc:
        raise BundleError(f"--suspension: {exc}") from None
    try:
        designs = bundle_dir(sus, a.designs or file_params.get("damping", {}).get("designs")
                             or None)
    except ConfigError as exc:
        raise BundleError(str(exc)) from None
    reason = check_bundle(designs, sus, rate)
    if reason:
        raise BundleError(reason)
    return sus, designs


def _is_shipped(path):
    """True when ``path`` is the shipped params file (its values are the defaults)."""
    try:
        return Path(path).resolve() == Path(config_path(SUITE_PARAMS_FILE)).resolve()
    except (OSError, FileNotFoundError):
        return False


def supervisor_settings(a, sus, params_file, file_params, rate, damping=None):
    """The supervisor's settings for this run and where each came from.

    Parameters
    ----------
    a : argparse.Namespace
        Parsed arguments (``supervisor_params``: the command line's settings).
    sus : quad_plant_sim.suspension.Suspension
    params_file : Path
    file_params : dict
        The params file's sections.
    rate : float
        The run's sample rate [Hz].
    damping : (dict, dict), optional
        The damping node's settings and sources (:func:`damping_settings`): a coil limit
        from the suspension or the command line is mirrored into the supervisor's
        ``output_limit_n`` with the same source.

    Returns
    -------
    values, source : dict
        As :func:`quad_damping.nodes.parameters.resolve_supervisor`.

    Raises
    ------
    BundleError
        The suspension's ``control.supervisor`` is bad, or the settings together are
        (the message names the key).
    ParamsFileError
        A user's params file leaves out a safety setting no other layer gives.
    """
    try:
        own = suspension_supervisor(sus)
    except ValueError as exc:
        raise BundleError(str(exc)) from None
    section = file_params.get("supervisor", {})
    user = {} if _is_shipped(params_file) else {k: v for k, v in section.items()
                                                 if k in SUPERVISOR_CONFIG_NAMES}
    cli = dict(getattr(a, "supervisor_params", {}) or {})
    if damping is not None:
        d_values, d_source = damping
        layer = {"suspension": own, "command line": cli}.get(d_source["output_limit_n"])
        if layer is not None:
            layer["output_limit_n"] = d_values["output_limit_n"]
    # safety settings have no silent default: the file, the suspension or the command
    # line must state each
    missing = sorted(set(SUPERVISOR_SAFETY) - set(section) - set(own) - set(cli))
    if missing:
        raise ParamsFileError(f"{params_file}: node 'supervisor' must set {missing} (safety "
                              "parameters have no code default)")
    try:
        return resolve_supervisor(own, user, cli, fs=rate)
    except ValueError as exc:
        raise BundleError(str(exc)) from None


def damping_settings(a, sus, params_file, file_params):
    """The damping node's per-suspension safety settings for this run and where each
    came from (as :func:`supervisor_settings`).

    Returns
    -------
    values, source : dict
        As :func:`quad_damping.nodes.parameters.resolve_damping`.

    Raises
    ------
    BundleError
        The suspension's ``control.damping`` is bad (the message names the key).
    ParamsFileError
        The params file leaves out a safety setting no other layer gives.
    """
    try:
        own = suspension_damping(sus)
    except ValueError as exc:
        raise BundleError(str(exc)) from None
    section = file_params.get("damping", {})
    user = {} if _is_shipped(params_file) else {k: v for k, v in section.items()
                                                 if k in DAMPING_PER_SUSPENSION}
    cli = dict(getattr(a, "damping_params", {}) or {})
    missing = sorted(set(DAMPING_SAFETY) - set(section) - set(own) - set(cli))
    if missing:
        raise ParamsFileError(f"{params_file}: node 'damping' must set {missing} (safety "
                              "parameters have no code default)")
    return resolve_damping(own, user, cli)


def supervisor_thresholds_text(source, suspension_gives=True):
    """One line: where the supervisor's settings came from (summary and log)."""
    by = {}
    for k, src in sorted(source.items()):
        if k != "fs" and src != "shipped":
            by.setdefault(src, []).append(k)
    if "suspension" not in by:
        head = ("the quad's defaults" + ("" if suspension_gives else
                                         " (the suspension gives none)"))
    else:
        head = "the suspension's " + " ".join(by.pop("suspension"))
    rest = "; ".join(f"{src}: {' '.join(keys)}" for src, keys in by.items())
    return head + (f"; {rest}" if rest else "")


def build_plan(a, out_dir):
    """The nodes to start and their arguments, from parsed arguments.

    Returns
    -------
    plan : list of NodeSpec
    info : dict
        Resolved settings (rate, paths, law, ...) for the summary.

    Raises
    ------
    quad_msgs_tools.node_params.ParamsFileError
        A bad params file.
    BundleError
        The design bundle is not the suspension's (:func:`resolve_suspension`).
    """
    params_file = Path(a.params) if a.params else config_path("suite_params.yaml")
    file_params = _load_params(params_file, a)
    rate = a.rate or float(file_params.get("sim", {}).get("sample_rate_hz", 256.0))
    sus, designs = resolve_suspension(a, file_params, rate)
    damp_values, damp_source = damping_settings(a, sus, params_file, file_params)
    # the damping node gets with -p every setting the params file does not already give
    damp_args = [x for k in DAMPING_PER_SUSPENSION
                 if damp_source[k] in ("suspension", "command line")
                 for x in ("-p", f"{k}:={_ros_value(damp_values[k])}")]
    if not a.no_supervisor:
        sup_values, sup_source = supervisor_settings(a, sus, params_file, file_params, rate,
                                                     (damp_values, damp_source))
        # the supervisor gets with -p every setting the params file does not already
        # give it (fs: the run's rate, set below)
        sup_args = [x for k in SUPERVISOR_CONFIG_NAMES
                    if sup_source[k] in ("suspension", "command line")
                    for x in ("-p", f"{k}:={_ros_value(sup_values[k])}")]
    bag = None if a.no_bag else str(Path(a.bag) if a.bag else Path(out_dir) / "bag")
    summary_path = str(Path(out_dir) / "supervisor_summary.json")
    sim_summary = str(Path(out_dir) / "sim_summary.json")
    law = a.law or file_params.get("damping", {}).get("control_law", "simple")
    lockstep = a.mode == "lockstep"
    # Lockstep paces on the damping node only: the recorder may lag the run, and a
    # reliable keep-last writer or reader drops the oldest samples once it lags by more
    # than its depth (a CI run's bag lost 864 of 12800 osem at depth 1000). So in lockstep
    # the per-sample publishers and the recorder keep the whole run (bounded: memory
    # grows only with the recorder's actual lag, ~0.4 kB per sample and topic at most).
    common = ["-r", f"__ns:={a.namespace}", "--params-file", str(params_file)]
    if a.clock_topic != TOPICS["clock"]:
        common += ["-r", f"/clock:={a.clock_topic}"]
    sim_time = ["-p", f"use_sim_time:={_ros_value(lockstep)}"]
    n_listeners = 1 + (0 if a.no_supervisor else 1) + (0 if a.no_bag else 1)
    # events readers: bring-up's monitor, the supervisor, the recorder
    n_event_readers = 1 + (0 if a.no_supervisor else 1) + (0 if a.no_bag else 1)
    p = lambda name, v: ["-p", f"{name}:={_ros_value(v)}"]  # noqa: E731
    depth = min(int(round(a.duration * rate)) + 1024, MAX_HISTORY_DEPTH)
    history = p("history_depth", depth) if lockstep else []
    # the plant and its bundle, checked above: the same file for the simulator and the
    # damping node (quoted: a path is a string whatever it looks like)
    quoted = lambda name, v: ["-p", f"{name}:='{v}'"]  # noqa: E731
    plant = quoted("suspension", sus.path)
    plan = [
        NodeSpec("sim", NODES["sim"][0], common + ["-r", "__node:=sim"] + plant
                 + quoted("suspension_config", "")
                 + p("sample_rate_hz", rate) + p("mode", a.mode) + p("seed", a.seed)
                 + p("duration_s", a.duration) + p("exit_when_done", True)
                 + p("wait_for_subscribers", n_listeners)
                 + p("wait_for_event_readers", n_event_readers) + history
                 + p("summary_path", sim_summary)
                 + ([] if a.perturb_seed is None else p("perturb_seed", a.perturb_seed))
                 + (p("kicks", [f"{k.t!r}:{k.dof}:{k.size!r}:{k.kind}" for k in a.kicks])
                    if a.kicks else [])),
        NodeSpec("damping", NODES["damping"][0], common + ["-r", "__node:=damping"]
                 + plant + quoted("designs", designs)
                 + sim_time + p("sample_rate_hz", rate) + p("control_law", law) + history
                 + (["-p", "law_schedule:='" + ",".join(f"{t!r}:{law_}" for t, law_ in a.switches)
                     + "'"] if a.switches else [])
                 + damp_args
                 + ([] if a.no_supervisor else p("damping_enabled", False))
                 # a managed node: bring-up configures and activates it (and deactivates
                 # it at the end, the drive ramped to zero before the processes stop)
                 + p("autostart", False)),
    ]
    if not a.no_supervisor:
        plan.append(NodeSpec("supervisor", NODES["supervisor"][0],
                             common + ["-r", "__node:=supervisor"] + sim_time
                             + p("fs", rate) + sup_args + p("summary_path", summary_path)
                             + history))
    if bag:
        plan.append(NodeSpec("recorder", NODES["recorder"][0],
                             common + ["-r", "__node:=recorder"] + sim_time
                             + p("bag_path", bag) + p("namespace", a.namespace)
                             + (p("qos_depth", depth) if lockstep else [])))
    info = {"rate_hz": rate, "mode": a.mode, "law": law, "bag": bag,
            "suspension": {"name": sus.name, "file": str(sus.path),
                           "fingerprint": sus.fingerprint(rate), "stages": list(sus.stages)},
            "designs": str(designs), "expect_trip": bool(getattr(a, "expect_trip", False)),
            "params_file": str(params_file), "namespace": a.namespace,
            "supervisor_summary": None if a.no_supervisor else summary_path,
            "supervisor_settings": None if a.no_supervisor else {
                "values": sup_values, "source": sup_source,
                # the quad's own defaults are no omission: no "(gives none)" for it
                "text": supervisor_thresholds_text(sup_source, bool(sus.supervisor_settings)
                                                   or sus.is_default)},
            "damping_settings": {
                "values": damp_values, "source": damp_source,
                "text": supervisor_thresholds_text(damp_source, bool(sus.damping_settings)
                                                   or sus.is_default)},
            "sim_summary": sim_summary,
            "duration_s": a.duration, "seed": a.seed,
            "perturb_seed": a.perturb_seed,
            "kicks": [k.to_event() for k in a.kicks],
            "switches": [{"t": t, "law": law_} for t, law_ in a.switches],
            "single_process": a.single_process, "executor": a.executor,
            "observer_nice": a.observer_nice}
    return plan, info


def read_json(path):
    """The JSON object in ``path``, or None when there is none (or it does not parse)."""
    if not path or not os.path.isfile(path):
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def run_result(mon, info):
    """The simulator's run result: its ``run_complete`` event, else its summary file
    (the event may not reach a reader that discovery had not matched), else ``{}``."""
    return mon.run_complete or read_json(info.get("sim_summary")) or {}


def summarize(a, info, mon, reason, wall, codes, logs):
    sup = read_json(info.get("supervisor_summary")) or mon.metrics
    sim_diag = mon.diag.get("sim", ({}, ""))[0]
    rc = run_result(mon, info)
    samples = rc.get("samples", int(float(sim_diag.get("cycles", 0) or 0)))
    states = [s for _, s in mon.states]
    # collapse repeats (transient-local re-deliveries)
    seq = [s for i, s in enumerate(states) if i == 0 or s != states[i - 1]]
    switches = list(mon.switch_results)
    seen = {(r["t_planned"], r["law"]) for r in switches}
    switches += [{"t_planned": sw["t"], "law": sw["law"], "ok": False,
                  "reason": "not applied (no scheduled_switch event from the damping node)"}
                 for sw in info.get("switches", []) if (sw["t"], sw["law"]) not in seen]
    recording = getattr(mon, "recording", None)
    lifecycle = getattr(mon, "lifecycle", {})
    # a watchdog trip fails the run unless the scenario asked for one (--expect-trip),
    # which then fails a run without any
    n_trips = int((sup or {}).get("n_trips", 0) or 0)
    tripped = n_trips > 0 or "TRIPPED" in seq
    expect_trip = bool(info.get("expect_trip", False))
    trip_ok = tripped == expect_trip if expect_trip else not tripped
    out = {
        "ok": reason == "complete" and all(c == 0 for c in codes.values())
              and all(r["ok"] for r in switches)
              and (recording is None or recording["complete"]) and trip_ok,
        "tripped": tripped, "trip_ok": trip_ok,
        "recording": recording,
        "lifecycle": lifecycle,
        "end_reason": reason, "wall_time_s": wall, "samples": samples,
        "steps_per_s": samples / wall if wall > 0 else None,
        "missed_cycles": rc.get("missed_cycles", sim_diag.get("missed_cycles")),
        "late_ticks": rc.get("late_ticks"),
        "cpu_s": getattr(mon, "cpu_s", {}),
        "latency_s": {k: rc.get(f"latency_{k}_s") for k in ("p50", "p99", "max")},
        "exit_codes": codes, "states": seq, "law_switches": switches,
        "kicks": [e for e in mon.events if e.get("type") == "kick"],
        "supervisor": sup, **info,
    }
    if not out["ok"] and logs:
        out["process_log_tails"] = logs
    return out


def print_summary(s, out_dir):
    p = lambda *x: print(*x, flush=True)  # noqa: E731
    p("")
    p("=" * 72)
    p(f"quad-bringup summary ({s['namespace']}, {s['mode']}, {s['rate_hz']:g} Hz, "
      f"{'single process' if s['single_process'] else 'separate processes'})")
    p("-" * 72)
    why = s["end_reason"]
    if not s.get("trip_ok", True):
        why += ("; no trip, but --expect-trip" if s.get("expect_trip")
                else "; the watchdog tripped (not expected: --expect-trip)")
    p(f"result            : {'OK' if s['ok'] else 'FAILED'} ({why})")
    sus = s.get("suspension")
    if sus:
        p(f"suspension        : {sus['name']} ({sus['file']}, {sus['fingerprint']})")
        p(f"designs           : {s.get('designs')}")
    failed = {n: c for n, c in (s.get("exit_codes") or {}).items() if c != 0}
    if failed:      # e.g. a recorder that stopped on a write error (quad-record exits 3)
        p("exit codes        : " + ", ".join(f"{n} {c}" for n, c in failed.items()))
    p(f"simulated         : {s['samples']} samples = {s['samples'] / s['rate_hz']:.1f} s in "
      f"{s['wall_time_s']:.1f} s wall ({s['steps_per_s'] or 0:.0f} steps/s)")
    missed, n = s["missed_cycles"], s["samples"]
    frac = f" ({100 * float(missed) / n:.2f} %)" if missed is not None and n else ""
    p(f"missed cycles     : {missed}{frac}")
    if s.get("cpu_s"):
        p("CPU per node      : " + ", ".join(f"{n} {c:.1f} s" for n, c in s["cpu_s"].items()))
    lat = s.get("latency_s") or {}
    if lat.get("p50") is not None:
        p(f"osem->drive       : p50 {1e3 * lat['p50']:.2f} ms, p99 {1e3 * lat['p99']:.2f} ms, "
          f"max {1e3 * lat['max']:.2f} ms (wall, at the simulator)")
    if s.get("supervisor_settings"):
        p(f"supervisor thresh.: {s['supervisor_settings']['text']}")
    if s.get("damping_settings"):
        p(f"damping settings  : {s['damping_settings']['text']}")
    p(f"supervisor states : {' -> '.join(s['states']) or '(none seen)'}")
    for k in s["kicks"]:
        p(f"kick              : t={k['t']:.2f} s {k['dof']} {k['size']:g} ({k['kind']})")
    for r in s["law_switches"]:
        at = f"applied at t={r['t_applied']:.2f} s" if r.get("t_applied") is not None else ""
        p(f"law switch        : -> {r['law']} planned t={r['t_planned']:g} s {at} "
          f"{'ok' if r['ok'] else 'FAILED: ' + r['reason']}")
    sup = s.get("supervisor")
    if sup:
        tis = sup.get("time_in_state_s", {})
        p("time in state     : " + ", ".join(f"{k} {v:.1f} s" for k, v in tis.items() if v))
        for d in sup.get("disturbances", []):
            st = d.get("settle_time_s")
            p(f"settling          : kick at {d['t']:.2f} s settled in "
              + (f"{st:.1f} s" if st is not None else "(not settled)"))
        p(f"trips             : {sup.get('n_trips', 0)}")
        tr = sup.get("truth_rms") or {}
        bottom = ((s.get("suspension") or {}).get("stages") or ["L3"])[-1]
        l3 = {k: v for k, v in tr.items() if k.startswith(f"{bottom}.")}
        if l3:
            p("test-mass rms     : " + ", ".join(f"{k.split('.', 1)[1]} {v:.2e}"
                                                 for k, v in l3.items())
              + "  [m, rad]")
    p(f"bag               : {s['bag'] or '(none)'}")
    rec = s.get("recording")
    if rec:
        p(f"recorded          : osem {rec['osem']}/{rec['expected']}, drive {rec['drive']}/"
          f"{rec['expected']}" + ("" if rec["complete"] else "  INCOMPLETE"))
    p(f"summary JSON      : {Path(out_dir) / 'summary.json'}")
    if s.get("supervisor_summary"):
        p(f"supervisor JSON   : {s['supervisor_summary']}")
    if not s["ok"] and s.get("process_log_tails"):
        for name, text in s["process_log_tails"].items():
            p(f"--- last output of {name} ---")
            p(text.strip()[-1500:])
    p("=" * 72)
