"""The supervisor's thresholds per suspension (issue 15): ``control.supervisor`` of a
suspension file, checked; the precedence command line > params file > suspension >
shipped defaults in bring-up's plan; the launch-file rule of the node (a setting still
at its shipped value takes the suspension's). Pure: no ROS process starts.
"""

import re
from pathlib import Path

import pytest
import yaml

from quad_msgs_tools.node_params import ParamsFileError, load_params_file
from quad_msgs_tools.paths import config_path
from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import ConfigError

from quad_damping.nodes.bringup_plan import BundleError, build_plan, parse_args
from quad_damping.nodes.parameters import (SUPERVISOR_DEFAULTS, node_supervisor_settings,
                                           resolve_supervisor, suspension_supervisor)

TRIPLE = qsus.load("small_triple")


def _variant(tmp_path, settings, base="small_triple"):
    """A copy of an example suspension whose ``control.supervisor`` is ``settings``
    (its OSEM layout and design bundle are the original's, by absolute path: the
    control section is not in the fingerprint, so the bundle still matches)."""
    sus = qsus.load(base)
    data = yaml.safe_load(sus.path.read_text())
    data["suspension"]["osems"] = str(sus.osem_path)
    data["suspension"]["control"]["designs"] = str(sus.designs_dir)
    if settings is None:
        data["suspension"]["control"].pop("supervisor", None)
    else:
        data["suspension"]["control"]["supervisor"] = settings
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def _supervisor_args(plan):
    """``{name: value text}`` of the ``-p`` arguments of the supervisor's plan entry."""
    (spec,) = [p for p in plan if p.name == "supervisor"]
    args = spec.ros_args
    return dict(args[i + 1].split(":=", 1) for i, x in enumerate(args[:-1]) if x == "-p")


def _user_params(tmp_path, **supervisor):
    """A user's params file: the shipped one with the supervisor section edited."""
    data = yaml.safe_load(Path(config_path("suite_params.yaml")).read_text())
    sec = data["/**/supervisor"]["ros__parameters"]
    for k, v in supervisor.items():
        if v is None:
            sec.pop(k)
        else:
            sec[k] = v
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


# ------------------------------------------------------------- the suspensions' own
def test_the_triple_and_the_double_carry_their_own_settle_level():
    triple = suspension_supervisor(TRIPLE)
    double = suspension_supervisor(qsus.load("double_example"))
    assert triple["settle_rms_m"] < SUPERVISOR_DEFAULTS["settle_rms_m"]
    for own in (triple, double):
        assert set(own) >= {"settle_rms_m", "trip_rms_m"}
        assert own["settle_rms_m"] < own["trip_rms_m"]
    assert suspension_supervisor(qsus.load("quad_aligo.yaml")) == {}


def test_the_triples_supervisor_gets_the_triples_values(tmp_path):
    plan, info = build_plan(parse_args(["--suspension", "small_triple", "--no-bag"]),
                            tmp_path)
    args = _supervisor_args(plan)
    own = suspension_supervisor(TRIPLE)
    for k, v in own.items():
        assert yaml.safe_load(args[k]) == v, k
    assert info["supervisor_settings"]["values"]["settle_rms_m"] == own["settle_rms_m"]
    assert {info["supervisor_settings"]["source"][k] for k in own} == {"suspension"}
    assert info["supervisor_settings"]["text"].startswith("the suspension's ")
    assert "fs" in args and "output_limit_n" not in args     # the run's, the node's


def test_the_quad_runs_on_the_shipped_values_and_says_so(tmp_path):
    plan, info = build_plan(parse_args(["--no-bag"]), tmp_path)
    args = _supervisor_args(plan)
    assert not set(args) & {"settle_rms_m", "trip_rms_m", "trip_saturation_fraction"}
    assert info["supervisor_settings"]["text"] == "the quad's defaults"
    assert set(info["supervisor_settings"]["source"].values()) == {"shipped"}


def test_a_suspension_without_settings_keeps_the_quads_and_says_so(tmp_path):
    plan, info = build_plan(parse_args(["--suspension", _variant(tmp_path, None),
                                        "--no-bag"]), tmp_path)
    assert "settle_rms_m" not in _supervisor_args(plan)
    assert info["supervisor_settings"]["text"] == ("the quad's defaults (the suspension "
                                                   "gives none)")


# ------------------------------------------------------------------- precedence
def test_precedence_command_line_over_params_file_over_suspension_over_shipped(tmp_path):
    sus = _variant(tmp_path, {"settle_rms_m": 1.0e-7, "trip_rms_m": 4.0e-4,
                              "settle_hold_s": 8.0})
    params = _user_params(tmp_path, trip_rms_m=3.0e-4, settle_hold_s=None)
    plan, info = build_plan(parse_args(
        ["--suspension", sus, "--params", params, "--no-bag",
         "--supervisor-param", "settle_rms_m=2.0e-7"]), tmp_path)
    values, source = (info["supervisor_settings"][k] for k in ("values", "source"))
    assert (values["settle_rms_m"], source["settle_rms_m"]) == (2.0e-7, "command line")
    assert (values["trip_rms_m"], source["trip_rms_m"]) == (3.0e-4, "params file")
    assert (values["settle_hold_s"], source["settle_hold_s"]) == (8.0, "suspension")
    assert (values["rms_time_s"], source["rms_time_s"]) == (2.0, "params file")
    args = _supervisor_args(plan)
    # the params file's own values reach the node through --params-file, not -p
    assert args["settle_rms_m"] == "2e-07" and args["settle_hold_s"] == "8.0"
    assert "trip_rms_m" not in args
    text = info["supervisor_settings"]["text"]
    assert text.startswith("the suspension's settle_hold_s;") and "trip_rms_m" in text


def test_the_shipped_params_file_given_explicitly_is_still_the_defaults(tmp_path):
    plan, info = build_plan(parse_args(
        ["--suspension", "small_triple", "--params", str(config_path("suite_params.yaml")),
         "--no-bag"]), tmp_path)
    assert info["supervisor_settings"]["source"]["settle_rms_m"] == "suspension"


def test_resolve_layers_without_bringup():
    values, source = resolve_supervisor({"trip_rms_m": 4e-4}, {"trip_rms_m": 3e-4}, {},
                                        fs=512.0)
    assert values["trip_rms_m"] == 3e-4 and source["trip_rms_m"] == "params file"
    assert values["fs"] == 512.0 and source["settle_rms_m"] == "shipped"


def test_a_safety_setting_the_suspension_states_need_not_be_in_the_params_file(tmp_path):
    sus = _variant(tmp_path, {"settle_rms_m": 1.0e-7, "trip_rms_m": 4.0e-4})
    params = _user_params(tmp_path, trip_rms_m=None)
    _, info = build_plan(parse_args(["--suspension", sus, "--params", params, "--no-bag"]),
                         tmp_path)
    assert info["supervisor_settings"]["values"]["trip_rms_m"] == 4.0e-4
    # ... but one nobody states is refused, naming it
    with pytest.raises(ParamsFileError, match=r"must set \['trip_rms_m'\]"):
        build_plan(parse_args(["--params", params, "--no-bag"]), tmp_path)


# -------------------------------------------------------------------- bad values
@pytest.mark.parametrize("settings, match", [
    ({"trip_rms_m": "big"}, r"control\.supervisor\.trip_rms_m: expected a float"),
    ({"trip_rms_m": 2.0}, r"control\.supervisor\.trip_rms_m = 2\.0 is out of its range"),
    ({"trip_rms": 1e-4}, r"control\.supervisor\.trip_rms: not a supervisor setting"),
    ({"output_limit_n": 0.5}, r"control\.supervisor\.output_limit_n: not a suspension's"),
    ({"fs": 512.0}, r"control\.supervisor\.fs: not a suspension's"),
    ({"band_order": 2.5}, r"control\.supervisor\.band_order: expected a int"),
    ({"auto_recover": 1}, r"control\.supervisor\.auto_recover: expected a bool"),
    ({"band_hz": [0.1]}, r"control\.supervisor\.band_hz: expected a list"),
    ({"initial_state": "ON"}, r"control\.supervisor\.initial_state: expected one of"),
    ({"settle_rms_m": 6e-4}, r"settle_rms_m .* must be below trip_rms_m.*settle_rms_m = "
                             r"0\.0006 \(suspension\)"),
])
def test_bad_suspension_settings_are_refused_naming_the_key(tmp_path, settings, match):
    a = parse_args(["--suspension", _variant(tmp_path, settings), "--no-bag"])
    with pytest.raises(BundleError, match=match):
        build_plan(a, tmp_path)


def test_a_supervisor_section_that_is_not_a_mapping_stops_the_load(tmp_path):
    with pytest.raises(ConfigError, match=r"control\.supervisor: expected a mapping"):
        qsus.load(_variant(tmp_path, [1.0e-7]))


@pytest.mark.parametrize("arg, match", [
    ("trip_rms_m", "expected KEY=VALUE"),
    ("trip_rms_m=abc", r"--supervisor-param\.trip_rms_m: expected a float"),
    ("trip=1e-4", r"--supervisor-param\.trip: not a supervisor setting"),
    ("output_limit_n=0.2", "--supervisor-param output_limit_n: the damping node's"),
    ("fs=512", r"--supervisor-param fs: the run's sample rate"),
])
def test_bad_command_line_settings_fail_before_anything_starts(arg, match, capsys):
    with pytest.raises(SystemExit) as e:
        parse_args(["--supervisor-param", arg])
    assert e.value.code == 2
    assert re.search(match, capsys.readouterr().err)


def test_a_bad_suspension_setting_is_one_line_and_exit_2(tmp_path, capsys):
    from quad_damping.nodes import bringup
    sus = _variant(tmp_path, {"trip_rms_m": -1.0})
    assert bringup.main(["--suspension", sus, "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "control.supervisor.trip_rms_m" in err[0], err


# ------------------------------------------------- the node's rule (ros2 launch)
def test_the_node_takes_the_suspensions_value_where_the_start_value_is_the_shipped_one():
    shipped = load_params_file(config_path("suite_params.yaml"))["supervisor"]
    own = suspension_supervisor(TRIPLE)
    # the launch file: the shipped params file sets every key, so all are shipped values
    assert node_supervisor_settings("small_triple", shipped) == own
    # a value set on purpose (a user's file, -p) stays
    given = dict(shipped, settle_rms_m=3.0e-7)
    assert "settle_rms_m" not in node_supervisor_settings("small_triple", given)
    assert node_supervisor_settings("", shipped) == {}
    assert node_supervisor_settings("quad_aligo.yaml", shipped) == {}
    with pytest.raises(ValueError, match="suspension"):
        node_supervisor_settings("no_such_suspension", shipped)


def test_a_supervisor_node_started_as_the_launch_file_does_runs_the_triples_values():
    """``ros2 launch ... suspension:=small_triple``: the shipped params file and
    ``suspension``; a value the command line sets on purpose stays (in-process rclpy,
    nothing timed)."""
    from rclpy.parameter import Parameter
    from quad_msgs_tools.ros_testing import RosHarness
    from quad_damping.nodes.supervisor_node import SupervisorNode
    shipped = load_params_file(config_path("suite_params.yaml"))["supervisor"]
    own = suspension_supervisor(TRIPLE)
    over = [Parameter(k, value=v) for k, v in shipped.items() if k != "suspension"]
    with RosHarness() as h:
        sup = h.add(SupervisorNode(context=h.context, parameter_overrides=over + [
            Parameter("suspension", value="small_triple"),
            Parameter("trip_rms_m", value=4.0e-4)]))
        assert sup.config.settle_rms_m == own["settle_rms_m"]
        assert sup.get_parameter("settle_rms_m").value == own["settle_rms_m"]
        assert sup.config.band_hz == tuple(own["band_hz"])
        assert sup.config.trip_rms_m == 4.0e-4           # set on purpose: kept
        plain = h.add(SupervisorNode("plain", context=h.context, parameter_overrides=over))
        assert plain.config.settle_rms_m == shipped["settle_rms_m"]
