"""The damping node's safety settings per suspension: ``control.damping`` of a suspension
file, checked; the precedence command line > params file > suspension > shipped defaults
in bring-up's plan (as the supervisor's, test_supervisor_suspension.py); the coil limit
mirrored into the supervisor. Pure: no ROS process starts.

The values below are test values, not recommendations: each lies inside its range
(DAMPING_RANGES) and differs from the shipped one (config/suite_params.yaml: 0.1 N, 5 s,
0.02 s, 1e-3 m), so the layer it came from is visible in the result.
"""

import re
from pathlib import Path

import pytest
import yaml

from quad_msgs_tools.node_params import ParamsFileError
from quad_msgs_tools.paths import config_path
from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import ConfigError

from quad_damping.nodes.bringup_plan import BundleError, build_plan, parse_args
from quad_damping.nodes.parameters import (DAMPING_DEFAULTS, DAMPING_PER_SUSPENSION,
                                           resolve_damping, suspension_damping)


def _variant(tmp_path, settings, base="small_triple"):
    """A copy of an example suspension whose ``control.damping`` is ``settings`` (its
    OSEM layout and design bundle by absolute path; the control section is not in the
    fingerprint, so the bundle still matches)."""
    sus = qsus.load(base)
    data = yaml.safe_load(sus.path.read_text())
    data["suspension"]["osems"] = str(sus.osem_path)
    data["suspension"]["control"]["designs"] = str(sus.designs_dir)
    if settings is None:
        data["suspension"]["control"].pop("damping", None)
    else:
        data["suspension"]["control"]["damping"] = settings
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def _args(plan, node):
    """``{name: value text}`` of the ``-p`` arguments of ``node``'s plan entry."""
    (spec,) = [p for p in plan if p.name == node]
    args = spec.ros_args
    return dict(args[i + 1].split(":=", 1) for i, x in enumerate(args[:-1]) if x == "-p")


def _user_params(tmp_path, **damping):
    """A user's params file: the shipped one with the damping section edited."""
    data = yaml.safe_load(Path(config_path("suite_params.yaml")).read_text())
    sec = data["/**/damping"]["ros__parameters"]
    for k, v in damping.items():
        if v is None:
            sec.pop(k)
        else:
            sec[k] = v
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


# ------------------------------------------------------------- the suspensions' own
def test_the_examples_give_no_damping_settings():
    for name in ("small_triple", "double_example", "quad_aligo.yaml"):
        assert suspension_damping(qsus.load(name)) == {}, name


def test_the_quad_runs_on_the_shipped_values_and_says_so(tmp_path):
    plan, info = build_plan(parse_args(["--no-bag"]), tmp_path)
    assert not set(_args(plan, "damping")) & set(DAMPING_PER_SUSPENSION)
    assert info["damping_settings"]["text"] == "the quad's defaults"
    assert set(info["damping_settings"]["source"].values()) == {"shipped"}
    assert info["damping_settings"]["values"]["output_limit_n"] == \
        DAMPING_DEFAULTS["output_limit_n"]


def test_a_suspension_without_settings_keeps_the_quads_and_says_so(tmp_path):
    plan, info = build_plan(parse_args(["--suspension", _variant(tmp_path, None),
                                        "--no-bag"]), tmp_path)
    assert "output_limit_n" not in _args(plan, "damping")
    assert info["damping_settings"]["text"] == ("the quad's defaults (the suspension "
                                                "gives none)")


def test_the_suspensions_settings_reach_the_damping_node(tmp_path):
    own = {"output_limit_n": 0.05, "osem_range_m": 5.0e-4}
    plan, info = build_plan(parse_args(["--suspension", _variant(tmp_path, own),
                                        "--no-bag"]), tmp_path)
    args = _args(plan, "damping")
    for k, v in own.items():
        assert yaml.safe_load(args[k]) == v, k
    assert "ramp_time_s" not in args                  # shipped: through --params-file
    assert info["damping_settings"]["text"] == "the suspension's osem_range_m output_limit_n"
    # the supervisor mirrors the coil limit, from the same layer
    assert yaml.safe_load(_args(plan, "supervisor")["output_limit_n"]) == 0.05
    assert info["supervisor_settings"]["source"]["output_limit_n"] == "suspension"


# ------------------------------------------------------------------- precedence
def test_precedence_command_line_over_params_file_over_suspension_over_shipped(tmp_path):
    sus = _variant(tmp_path, {"output_limit_n": 0.05, "ramp_time_s": 3.0,
                              "disable_ramp_time_s": 0.01})
    params = _user_params(tmp_path, disable_ramp_time_s=0.04, ramp_time_s=None)
    plan, info = build_plan(parse_args(
        ["--suspension", sus, "--params", params, "--no-bag",
         "--damping-param", "output_limit_n=0.07"]), tmp_path)
    values, source = (info["damping_settings"][k] for k in ("values", "source"))
    assert (values["output_limit_n"], source["output_limit_n"]) == (0.07, "command line")
    assert (values["disable_ramp_time_s"], source["disable_ramp_time_s"]) == \
        (0.04, "params file")
    assert (values["ramp_time_s"], source["ramp_time_s"]) == (3.0, "suspension")
    assert (values["osem_range_m"], source["osem_range_m"]) == (1.0e-3, "params file")
    args = _args(plan, "damping")
    # the params file's own values reach the node through --params-file, not -p
    assert yaml.safe_load(args["output_limit_n"]) == 0.07
    assert yaml.safe_load(args["ramp_time_s"]) == 3.0
    assert "disable_ramp_time_s" not in args and "osem_range_m" not in args
    assert yaml.safe_load(_args(plan, "supervisor")["output_limit_n"]) == 0.07
    text = info["damping_settings"]["text"]
    assert text.startswith("the suspension's ramp_time_s;") and "command line: " \
        "output_limit_n" in text


def test_the_shipped_params_file_given_explicitly_is_still_the_defaults(tmp_path):
    sus = _variant(tmp_path, {"ramp_time_s": 3.0})
    _, info = build_plan(parse_args(
        ["--suspension", sus, "--params", str(config_path("suite_params.yaml")),
         "--no-bag"]), tmp_path)
    assert info["damping_settings"]["source"]["ramp_time_s"] == "suspension"


def test_resolve_layers_without_bringup():
    values, source = resolve_damping({"output_limit_n": 0.05}, {"output_limit_n": 0.08}, {})
    assert values["output_limit_n"] == 0.08 and source["output_limit_n"] == "params file"
    assert source["ramp_time_s"] == "shipped"


def test_a_safety_setting_the_suspension_states_need_not_be_in_the_params_file(tmp_path):
    sus = _variant(tmp_path, {"output_limit_n": 0.05})
    params = _user_params(tmp_path, output_limit_n=None)
    _, info = build_plan(parse_args(["--suspension", sus, "--params", params, "--no-bag"]),
                         tmp_path)
    assert info["damping_settings"]["values"]["output_limit_n"] == 0.05
    # ... but one nobody states is refused, naming it
    with pytest.raises(ParamsFileError, match=r"'damping' must set \['output_limit_n'\]"):
        build_plan(parse_args(["--params", params, "--no-bag"]), tmp_path)


# -------------------------------------------------------------------- bad values
@pytest.mark.parametrize("settings, match", [
    ({"output_limit_n": "big"}, r"control\.damping\.output_limit_n: expected a float"),
    ({"output_limit_n": True}, r"control\.damping\.output_limit_n: expected a float"),
    ({"output_limit_n": 500.0},
     r"control\.damping\.output_limit_n = 500\.0 is out of its range \[0, 100\]"),
    ({"output_limit_n": 0.0}, r"control\.damping\.output_limit_n = 0\.0 must be > 0"),
    ({"osem_range_m": 2.0}, r"control\.damping\.osem_range_m = 2\.0 is out of its range"),
    ({"disable_ramp_time_s": -1.0}, r"control\.damping\.disable_ramp_time_s = -1\.0 is out"),
    ({"stale_timeout_s": 1.0}, r"control\.damping\.stale_timeout_s: not a damping setting"),
    ({"control_law": "modal"}, r"control\.damping\.control_law: not a damping setting"),
])
def test_bad_suspension_settings_are_refused_naming_the_key(tmp_path, settings, match):
    path = _variant(tmp_path, settings)
    a = parse_args(["--suspension", path, "--no-bag"])
    with pytest.raises(BundleError, match=match) as exc:
        build_plan(a, tmp_path)
    assert str(exc.value).startswith(f"{path}: control.damping.")


def test_a_damping_section_that_is_not_a_mapping_stops_the_load(tmp_path):
    with pytest.raises(ConfigError, match=r"control\.damping: expected a mapping"):
        qsus.load(_variant(tmp_path, [0.05]))


@pytest.mark.parametrize("arg, match", [
    ("output_limit_n", "expected KEY=VALUE"),
    ("output_limit_n=abc", r"--damping-param\.output_limit_n: expected a float"),
    ("output_limit_n=500", r"--damping-param\.output_limit_n = 500 is out of its range"),
    ("stale_timeout_s=1", r"--damping-param\.stale_timeout_s: not a damping setting"),
])
def test_a_bad_damping_param_is_refused_naming_the_key(capsys, arg, match):
    with pytest.raises(SystemExit):
        parse_args(["--damping-param", arg])
    assert re.search(match, capsys.readouterr().err)
