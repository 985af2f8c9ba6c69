"""Each example suspension through a short lockstep bring-up (issue 15): its own design
bundle, a kick, a multi-mode law switched to the modal law, no trip.

``quad-bringup --suspension NAME`` (separate processes, the supervisor on, no bag): 40 s
of simulated time at 256 Hz, a 1e-3 N s kick of the top stage in L at 5 s, the
``simple`` law until the scheduled switch to ``modal`` at 20 s (5 s pre-roll, 5 s
cross-fade). Every figure checked is exact by construction (lockstep sample counts, the
switch applied at its sample) or a verdict of the run (no trip, exit codes): nothing
depends on the machine's speed.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from quad_msgs_tools.ros_testing import unique_domain_id
from quad_plant_sim import suspension as qsus

pytestmark = [pytest.mark.slow, pytest.mark.ros]
BIN = Path(sys.executable).parent
DURATION, RATE = 40.0, 256.0


@pytest.mark.parametrize("name,offset", [("small_triple", 71), ("double_example", 72)])
def test_an_example_runs_its_own_designs_with_a_kick_and_a_switch_without_a_trip(tmp_path, name,
                                                                              offset):
    out = tmp_path / "run"
    run = subprocess.run(
        [str(BIN / "quad-bringup"), "--suspension", name, "--duration", str(DURATION),
         "--rate", str(RATE), "--kick", "5:L:1e-3", "--law", "simple",
         "--switch-at", "20:modal", "--no-bag", "--out", str(out),
         "--domain-id", str(unique_domain_id(offset)), "--quiet"],
        capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    sus = qsus.load(name)
    assert s["ok"] and s["end_reason"] == "complete"
    assert s["suspension"]["fingerprint"] == sus.fingerprint(RATE)
    assert Path(s["designs"]) == sus.designs_dir
    assert s["samples"] == int(DURATION * RATE) and s["missed_cycles"] == 0
    assert not s["tripped"] and "TRIPPED" not in s["states"]
    assert s["states"][:2] == ["SAFE", "DAMPING"]
    assert [(k["t"], k["dof"], k["size"]) for k in s["kicks"]] == [(5.0, "L", 1e-3)]
    (sw,) = s["law_switches"]
    assert sw["law"] == "modal" and sw["ok"] and sw["t_applied"] == 20.0
    assert set(s["exit_codes"].values()) == {0}


def test_another_plants_bundle_stops_bringup_before_anything_starts(tmp_path):
    run = subprocess.run(
        [str(BIN / "quad-bringup"), "--suspension", "double_example", "--designs",
         str(qsus.load("small_triple").designs_dir), "--duration", "10", "--kick", "none",
         "--switch-at", "none", "--out", str(tmp_path), "--quiet"],
        capture_output=True, text=True, timeout=120)
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1, run.stderr
    assert "'small triple example (3 kg stages)'" in lines[0]
    assert "'double example (20 kg + 40 kg)'" in lines[0]
    assert not (tmp_path / "summary.json").exists()
