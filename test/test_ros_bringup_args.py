"""quad-bringup's command line and plan (no ROS processes started)."""

import pytest

from quad_damping.nodes.bringup import build_plan, parse_args


def test_defaults_are_the_readme_scenario(tmp_path):
    a = parse_args([])
    assert a.mode == "lockstep" and a.duration == 160.0 and a.namespace == "/quad"
    assert [(k.t, k.dof, k.size, k.kind) for k in a.kicks] == [(5.0, "L", 1e-3, "impulse"),
                                                               (95.0, "L", 0.1, "impulse")]
    assert a.switches == [(80.0, "hybrid")]
    plan, info = build_plan(a, tmp_path)
    names = [p.name for p in plan]
    assert names[:3] == ["sim", "damping", "supervisor"]
    args = " ".join(plan[0].ros_args)
    assert "__ns:=/quad" in args and "mode:=lockstep" in args and "duration_s:=160.0" in args
    assert "kicks:=['5.0:L:0.001:impulse','95.0:L:0.1:impulse']" in args and "exit_when_done:=true" in args
    damping = " ".join(plan[1].ros_args)
    assert "use_sim_time:=true" in damping and "damping_enabled:=false" in damping
    assert info["rate_hz"] == 256.0 and info["bag"] in (None, str(tmp_path / "bag"))


def test_options(tmp_path):
    a = parse_args(["--duration", "30", "--mode", "realtime", "--law", "modal",
                    "--switch-at", "20:off", "--switch-at", "10:hybrid", "--kick", "3:Y:2e-4:step",
                    "--namespace", "/h1/etmx", "--seed", "7", "--rate", "512", "--no-bag",
                    "--no-supervisor", "--clock-topic", "/h1/etmx/clock"])
    assert a.switches == [(10.0, "hybrid"), (20.0, "off")]       # sorted by time
    plan, info = build_plan(a, tmp_path)
    assert [p.name for p in plan] == ["sim", "damping"]
    sim = " ".join(plan[0].ros_args)
    assert "seed:=7" in sim and "sample_rate_hz:=512.0" in sim and "mode:=realtime" in sim
    assert "/clock:=/h1/etmx/clock" in sim
    damping = " ".join(plan[1].ros_args)
    assert "use_sim_time:=false" in damping and "control_law:=modal" in damping
    assert "damping_enabled" not in damping
    assert info["bag"] is None and info["supervisor_summary"] is None


def test_none_disables_defaults():
    a = parse_args(["--kick", "none", "--switch-at", "none"])
    assert a.kicks == [] and a.switches == []


@pytest.mark.parametrize("argv, match", [
    (["--duration", "-5"], "--duration"),
    (["--law", "pid"], "unknown --law"),
    (["--switch-at", "10:pid"], "unknown law"),
    (["--switch-at", "ten:modal"], "not a number"),
    (["--kick", "5:Q:1"], "unknown DOF"),
    (["--kick", "500:L:1"], "not inside --duration"),
    (["--switch-at", "170:off"], "not inside --duration"),
    (["--namespace", "quad"], "--namespace"),
    (["--mode", "fast"], "invalid choice"),
])
def test_bad_arguments_fail_before_anything_starts(argv, match, capsys):
    with pytest.raises(SystemExit) as e:
        parse_args(argv)
    assert e.value.code == 2
    assert match in capsys.readouterr().err


def test_the_sim_waits_for_every_events_reader_and_writes_its_summary(tmp_path):
    plan, info = build_plan(parse_args([]), tmp_path)
    sim = " ".join(plan[0].ros_args)
    # bring-up's monitor, the supervisor and the recorder read events
    assert "wait_for_event_readers:=3" in sim
    assert f"summary_path:={tmp_path / 'sim_summary.json'}" in sim
    plan, _ = build_plan(parse_args(["--no-bag", "--no-supervisor"]), tmp_path)
    assert "wait_for_event_readers:=1" in " ".join(plan[0].ros_args)


def test_a_run_whose_last_event_is_lost_still_completes(tmp_path):
    """The simulator exited 0 but run_complete never arrived: bring-up calls the run
    complete and takes its figures from the simulator's summary file."""
    import json
    import types
    from quad_damping.nodes import bringup, bringup_plan
    from quad_msgs_tools.node_runtime import StopFlag
    a = parse_args(["--quiet", "--switch-at", "none"])
    _, info = build_plan(a, tmp_path)

    class Idle:                                   # an executor with nothing to run
        def spin_once(self, timeout_sec=None):
            pass
    mon = types.SimpleNamespace(run_complete=None, t_sim=0.0, states=[], metrics=None,
                                diag={}, events=[], switch_results=[])
    exited = []
    reason = bringup._wait_run(a, Idle(), mon, StopFlag(), 30.0, alive=lambda: "",
                               sim_done=lambda: bool(exited.append(1) or len(exited) > 3))
    assert reason == "complete"
    with open(info["sim_summary"], "w") as f:
        json.dump({"type": "run_complete", "samples": 40960, "missed_cycles": 2}, f)
    s = bringup_plan.summarize(a, info, mon, reason, 10.0, {"sim": 0}, {})
    assert s["ok"] and s["samples"] == 40960 and s["missed_cycles"] == 2


def _params_copy(tmp_path, edit):
    import yaml
    from quad_msgs_tools.paths import config_path
    data = yaml.safe_load(open(config_path("suite_params.yaml")))
    edit(data)
    p = tmp_path / "params.yaml"
    p.write_text(yaml.safe_dump(data))
    return str(p)


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["/**/damping"]["ros__parameters"].pop("output_limit_n"),
     r"'damping' must set \['output_limit_n'\]"),
    (lambda d: d["/**/damping"]["ros__parameters"].update(
        output_limit_N=d["/**/damping"]["ros__parameters"].pop("output_limit_n")),
     r"'damping' has no parameter\(s\) \['output_limit_N'\]"),
    (lambda d: d["/**/supervisor"]["ros__parameters"].pop("trip_rms_m"),
     r"'supervisor' must set \['trip_rms_m'\]"),
    (lambda d: d.pop("/**/damping"), r"'damping' must set"),
])
def test_a_params_file_without_a_safety_parameter_is_refused(tmp_path, capsys, edit, match):
    """A missing or misspelled safety parameter used to run at the code default (1 N,
    10x the configured 0.1 N) without a word; now bring-up refuses before starting."""
    import re
    from quad_damping.nodes import bringup
    path = _params_copy(tmp_path, edit)
    assert bringup.main(["--params", path, "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err
    assert len(err.strip().splitlines()) == 1          # one line, no traceback


def test_the_shipped_params_file_is_the_nodes_defaults():
    from quad_damping.nodes import damping_node, supervisor_node
    from quad_msgs_tools.node_params import load_params_file
    from quad_msgs_tools.paths import config_path
    shipped = load_params_file(config_path("suite_params.yaml"))
    assert shipped["damping"] == damping_node.DEFAULTS
    assert shipped["supervisor"] == supervisor_node.DEFAULTS
    from quad_plant_sim import sim_params
    declared = {n: d for n, (d, _) in {**sim_params.READ_ONLY, **sim_params.RUNTIME}.items()
                if n not in ("kicks", "kick")}
    assert shipped["sim"] == declared
    assert shipped["damping"]["output_limit_n"] == 0.1     # the configured limit, not 1 N


def test_scenario_switches_are_the_damping_nodes_schedule(tmp_path):
    """The switches go to the damping node as law_schedule (applied there at the exact
    sample); one that never reports back makes the result a failure."""
    import types
    from quad_damping.nodes import bringup_plan
    a = parse_args(["--switch-at", "20:velocity", "--switch-at", "30:modal", "--quiet"])
    plan, info = build_plan(a, tmp_path)
    assert "law_schedule:='20.0:velocity,30.0:modal'" in " ".join(plan[1].ros_args)
    mon = types.SimpleNamespace(run_complete={"samples": 10}, states=[], metrics=None,
                                diag={}, events=[], switch_results=[
                                    {"t_planned": 20.0, "t_applied": 20.0, "law": "velocity",
                                     "ok": True, "reason": ""}])
    s = bringup_plan.summarize(a, info, mon, "complete", 1.0, {"sim": 0}, {})
    assert not s["ok"] and [r["ok"] for r in s["law_switches"]] == [True, False]
    assert "not applied" in s["law_switches"][1]["reason"]


@pytest.mark.parametrize("text, match", [
    ("/**/sim:\n  ros__parameters:\n    sample_rate_hz: fast\n", r"sim.sample_rate_hz must be a float .*got str 'fast'"),
    # a whole number is a float's value (the nodes take it: accept_integers_for_floats)
    ("/**/sim:\n  ros__parameters:\n    duration_s: [10]\n", r"sim.duration_s must be a float .*got list"),
    ("/**/damping: !!python/object:os.system {}\n", r"not valid YAML"),
    ("[1, 2\n", r"not valid YAML"),
])
def test_a_malformed_params_file_is_one_line(tmp_path, capsys, text, match):
    """Malformed params files gave 11-40 line tracebacks (issue 14); now one line, exit 2."""
    import re
    from quad_damping.nodes import bringup
    p = tmp_path / "p.yaml"
    p.write_text(text)
    assert bringup.main(["--params", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert re.search(match, err) and len(err.splitlines()) == 1, err


def test_a_missing_params_file_is_one_line(tmp_path, capsys):
    from quad_damping.nodes import bringup
    assert bringup.main(["--params", str(tmp_path / "nope.yaml"), "--quiet",
                         "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "cannot read" in err and len(err.splitlines()) == 1, err


def test_perturb_seed_reaches_the_simulator_only(tmp_path):
    plan, info = build_plan(parse_args(["--perturb-seed", "4"]), tmp_path)
    assert "perturb_seed:=4" in " ".join(plan[0].ros_args)
    assert "perturb_seed:=" not in " ".join(plan[1].ros_args)  # the damping node: nominal
    assert info["perturb_seed"] == 4
    plan, info = build_plan(parse_args([]), tmp_path)
    # not given: the params file's value (suite_params.yaml: -1, the nominal plant)
    assert "perturb_seed:=" not in " ".join(plan[0].ros_args) and info["perturb_seed"] is None


@pytest.mark.parametrize("value", ["-2", "x"])
def test_a_bad_perturb_seed_fails_before_anything_starts(value, capsys):
    with pytest.raises(SystemExit) as e:
        parse_args(["--perturb-seed", value])
    assert e.value.code == 2 and "--perturb-seed" in capsys.readouterr().err
