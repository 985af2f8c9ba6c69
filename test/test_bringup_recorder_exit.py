"""Bring-up's result when the recorder fails (issue 14): a recorder that exits non-zero
(``quad-record`` exits 3 on a write error) makes the run a failure, in both modes.

Unit tests of the result logic with fake process exit codes and a fake in-process
recorder; no ROS graph is started.
"""

import json
import time
import types

from quad_damping.nodes import bringup, bringup_plan
from quad_damping.nodes.bringup_plan import build_plan, parse_args
from quad_msgs_tools.node_runtime import StopFlag


class _Idle:
    """An executor with nothing to run (what spin_until needs of one)."""

    context = types.SimpleNamespace(ok=lambda: True)

    def spin_once(self, timeout_sec=None):
        time.sleep(min(timeout_sec or 0.0, 0.001))


def _mon():
    return types.SimpleNamespace(run_complete=None, t_sim=0.0, states=[], metrics=None,
                                 diag={}, events=[], switch_results=[], recording=None)


def _complete_run(tmp_path, argv=()):
    a = parse_args(["--quiet", "--switch-at", "none", *argv])
    _, info = build_plan(a, tmp_path)
    with open(info["sim_summary"], "w") as f:
        json.dump({"type": "run_complete", "samples": 2560, "missed_cycles": 0}, f)
    return a, info


def test_a_recorder_exit_code_3_fails_a_complete_run(tmp_path, capsys):
    a, info = _complete_run(tmp_path)
    codes = {"sim": 0, "damping": 0, "supervisor": 0}
    ok = bringup_plan.summarize(a, info, _mon(), "complete", 1.0, {**codes, "recorder": 0}, {})
    assert ok["ok"]
    s = bringup_plan.summarize(a, info, _mon(), "complete", 1.0, {**codes, "recorder": 3},
                               {"recorder": "[quad-record] recording failed: disk full"})
    assert not s["ok"] and s["exit_codes"]["recorder"] == 3
    assert s["process_log_tails"]["recorder"].endswith("disk full")
    bringup_plan.print_summary(s, tmp_path)
    out = capsys.readouterr().out
    assert "result            : FAILED (complete)" in out
    assert "exit codes        : recorder 3" in out
    assert "recording failed: disk full" in out


def test_a_recorder_that_stops_mid_run_ends_the_run_as_a_failure(tmp_path):
    """The process monitor's ``alive`` check: a recorder process gone with exit 3 (or an
    in-process recorder whose ``finished`` flag a write error set) ends the run early."""
    a, info = _complete_run(tmp_path)
    reason = bringup._wait_run(a, _Idle(), _mon(), StopFlag(), 30.0,
                               alive=lambda: "recorder (exit 3)", sim_done=lambda: False)
    assert reason == "process ended early: recorder (exit 3)"
    rec = types.SimpleNamespace(finished=False, exit_code=0, write_error=None)
    assert bringup._recorder_failure(rec) == "" and bringup._recorder_failure(None) == ""
    rec.finished, rec.exit_code = True, 3
    rec.write_error = "writing /quad/osem failed: OSError: [Errno 28] No space left on device"
    reason = bringup._wait_run(a, _Idle(), _mon(), StopFlag(), 30.0,
                               alive=lambda: bringup._recorder_failure(rec),
                               sim_done=lambda: False)
    assert reason == ("process ended early: recorder (exit 3: writing /quad/osem failed: "
                      "OSError: [Errno 28] No space left on device)")
    s = bringup_plan.summarize(a, info, _mon(), reason, 1.0, {"sim": 0, "recorder": 3}, {})
    assert not s["ok"]


def test_waiting_for_a_recorder_that_died_does_not_stall(tmp_path):
    """Lockstep with a bag: bring-up waits for the recorder to hold every sample, but not
    for one that has exited (nothing more will come): incomplete at once, a failure."""
    a, info = _complete_run(tmp_path)
    mon = _mon()
    t0 = time.monotonic()
    rec = bringup._wait_recorder(a, _Idle(), mon, info, lambda: {"/quad/osem": 100},
                                 timeout_s=60.0, failed=lambda: True)
    assert time.monotonic() - t0 < 5.0
    assert rec == {"osem": 100, "drive": 0, "expected": 2560, "complete": False}
    mon.recording = rec
    s = bringup_plan.summarize(a, info, mon, "complete", 1.0, {"sim": 0, "recorder": 3}, {})
    assert not s["ok"]
    full = {"/quad/osem": 2560, "/quad/drive": 2560}
    assert bringup._wait_recorder(a, _Idle(), mon, info, lambda: full, timeout_s=5.0,
                                  failed=lambda: False)["complete"]
