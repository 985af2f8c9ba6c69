"""Tests of ``quad-measure`` (quad_damping.ident.measure) without ROS: ``--plan`` prints
the campaign plan_campaign makes for the same options, bad options exit 2 with one line.
The ROS side (parameter client, events, recorder) needs a running suite and is not
exercised here."""

import json
import subprocess
import sys

import pytest

from quad_damping.ident.campaign import plan_campaign
from quad_damping.ident.measure import EXIT_USAGE, build_parser, main


def _run(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def test_plan_text_needs_no_ros(capsys):
    rc, out, err = _run(capsys, ["--plan"])
    assert rc == 0 and err == ""
    # the default quad campaign: six 64 s records of 1 settle + 3 measured periods
    assert out.strip() == ("6 record(s), period 64 s, 1 settle + 3 measured periods each, "
                           "1536 s in all (law velocity; slowest 1/e 9.0 s, closest modes "
                           "27.3 mHz apart)")


@pytest.mark.parametrize("opts, kw", [
    ([], {}),
    (["--periods", "2", "--period-s", "16", "--band", "0.5", "5", "--seed", "3",
      "--dofs", "P, L", "--amplitude", "0.5", "--budget-fraction", "0.25"],
     {"periods": 2, "period_s": 16.0, "band_hz": (0.5, 5.0), "seed": 3, "dofs": ("P", "L"),
      "amplitude": 0.5, "budget_fraction": 0.25}),
    (["--mode", "orthogonal", "--max-duration-s", "3000"],
     {"mode": "orthogonal", "max_duration_s": 3000.0}),
    # 'keep' still plans the settling with the measuring law (the running one is unknown
    # offline)
    (["--law", "keep", "--periods", "2"], {"periods": 2}),
])
def test_plan_json_is_plan_campaign_of_the_same_options(capsys, opts, kw):
    rc, out, err = _run(capsys, ["--plan", "--json"] + opts)
    assert rc == 0 and err == ""
    doc = json.loads(out)
    want = plan_campaign("quad_aligo.yaml", **kw).to_json()
    assert doc == json.loads(json.dumps(want))
    # the options really reached the plan (not just the defaults on both sides)
    if "periods" in kw:
        assert doc["periods"] == kw["periods"]
    if "dofs" in kw:
        assert [r["excitation_dofs"] for r in doc["records"]] == list(kw["dofs"])
        assert [r["excitation_seed"] for r in doc["records"]] == [3, 4]
        assert all(r["excitation_budget_fraction"] == 0.25 for r in doc["records"])


@pytest.mark.parametrize("opts, match", [
    (["--periods", "1"], "periods must be >= 2"),
    (["--periods", "50"], "longer than max_duration_s=1800"),
    (["--max-duration-s", "100"], "longer than max_duration_s=100"),
    (["--mode", "orthogonal"], "campaign of 2048 s"),
    (["--dofs", "L,Q"], "dofs must be a non-empty subset"),
    (["--law", "nosuch"], "unknown control law 'nosuch'"),
    (["--suspension", "nosuch_suspension.yaml"], "no such suspension"),
    (["--period-s", "2"], "ramp_s 4 s is longer than one period"),
    (["--band", "5", "1"], "0 < lo < hi"),
    (["--budget-fraction", "1.5"], r"budget_fraction must be a number in (0, 1)"),
])
def test_bad_options_exit_2_with_one_line(capsys, opts, match):
    for extra in (["--plan"], ["--plan", "--json"], []):     # refused before any ROS
        rc, out, err = _run(capsys, extra + opts)
        assert rc == EXIT_USAGE == 2
        assert out == ""
        assert err.startswith("quad-measure: ") and err.count("\n") == 1, err
        assert match in err, err


def test_argparse_errors_are_usage_errors(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--plan", "--mode", "zipper"])
    assert e.value.code == 2 and "invalid choice" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0 and "--plan" in capsys.readouterr().out


def test_parser_defaults_are_plan_campaigns():
    a = build_parser().parse_args([])
    assert (a.rate, a.periods, a.mode, a.law, a.max_duration_s, a.budget_fraction) == \
        (256.0, 3, "sequential", "velocity", 1800.0, 0.5)


def test_console_script_module_runs_in_a_process():
    # the entry point as a user calls it: python -m, exit status and stdout
    r = subprocess.run([sys.executable, "-m", "quad_damping.ident.measure", "--plan", "--json",
                        "--periods", "2"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["periods"] == 2
    r = subprocess.run([sys.executable, "-m", "quad_damping.ident.measure", "--plan",
                        "--periods", "1"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stdout == "" and r.stderr.count("\n") == 1
    # --plan imports nothing of ROS (checked in a fresh interpreter: in this one another
    # test may have imported rclpy already)
    code = ("import sys; from quad_damping.ident.measure import main; rc = main(['--plan']); "
            "sys.exit(rc + 10 * ('rclpy' in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, (r.returncode, r.stderr)
