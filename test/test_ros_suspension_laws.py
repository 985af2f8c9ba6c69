"""Every law of each example bundle through one lockstep bring-up (issue 15).

``quad-bringup --suspension NAME`` (separate processes, the supervisor on with the
suspension's own thresholds, no bag): 66 s of simulated time at 256 Hz, a 1e-3 N s kick
of the top stage in L at 3 s, the ``velocity`` law from the start and a schedule of
switches through every other law of the bundle (``simple`` at 5 s, then one every 10 s:
``truncated``, ``interrupted``, ``resonant``, ``modal``, ``hybrid``). 10 s apart: each
switch's pre-roll and cross-fade (2 x ``ramp_time_s`` = 10 s) ends before the next one
starts, and ``hybrid``'s ends at 65 s, inside the run. The damping node pre-builds the
schedule at configure, so each switch lands on its sample.

Every figure checked is exact by construction (lockstep sample counts, the switches'
samples) or a verdict of the run (no trip, exit codes, the settings the supervisor ran
with): nothing depends on the machine's speed.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from quad_msgs_tools.ros_testing import unique_domain_id
from quad_plant_sim import suspension as qsus

from quad_damping.control.bundle import bundle_dir
from quad_damping.control.registry import law_names
from quad_damping.nodes.parameters import suspension_supervisor

pytestmark = [pytest.mark.slow, pytest.mark.ros]
BIN = Path(sys.executable).parent
DURATION, RATE = 66.0, 256.0
FIRST = "velocity"
#: (time [s], law) of the schedule: every law of a bundle but off and the first
SCHEDULE = [(5.0, "simple"), (15.0, "truncated"), (25.0, "interrupted"),
            (35.0, "resonant"), (45.0, "modal"), (55.0, "hybrid")]


def test_the_schedule_covers_every_law_of_the_registry_but_off():
    assert sorted([FIRST] + [law for _, law in SCHEDULE]) == sorted(
        n for n in law_names() if n != "off")
    times = [t for t, _ in SCHEDULE]
    assert all(b - a >= 10.0 for a, b in zip(times, times[1:]))      # 2 x ramp_time_s
    assert times[-1] + 10.0 <= DURATION


@pytest.mark.parametrize("name", ["small_triple", "double_example"])
def test_the_bundle_holds_every_law_of_the_schedule(name):
    sus = qsus.load(name)
    files = {p.name for p in bundle_dir(sus).iterdir()}
    # multi-mode laws (velocity and the four), modal and hybrid, the gain states
    assert {"multimode_design.yaml", "modal_design.yaml", "gain_states.yaml"} <= files
    import yaml
    mm = yaml.safe_load((bundle_dir(sus) / "multimode_design.yaml").read_text())
    text = json.dumps(mm)
    for law in ("velocity", "simple", "truncated", "interrupted", "resonant"):
        assert law in text, law


@pytest.mark.parametrize("name,offset", [("small_triple", 73), ("double_example", 74)])
def test_every_law_of_the_bundle_runs_with_a_kick_without_a_trip(tmp_path, name, offset):
    out = tmp_path / "run"
    switches = [x for t, law in SCHEDULE for x in ("--switch-at", f"{t:g}:{law}")]
    run = subprocess.run(
        [str(BIN / "quad-bringup"), "--suspension", name, "--duration", str(DURATION),
         "--rate", str(RATE), "--kick", "3:L:1e-3", "--law", FIRST, *switches,
         "--no-bag", "--out", str(out), "--domain-id", str(unique_domain_id(offset)),
         "--quiet"],
        capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    sus = qsus.load(name)
    assert s["ok"] and s["end_reason"] == "complete"
    assert s["suspension"]["fingerprint"] == sus.fingerprint(RATE)
    assert s["samples"] == int(DURATION * RATE) and s["missed_cycles"] == 0
    assert not s["tripped"] and "TRIPPED" not in s["states"]
    assert s["supervisor"]["n_trips"] == 0
    assert s["states"][:2] == ["SAFE", "DAMPING"]
    assert [(k["t"], k["dof"], k["size"]) for k in s["kicks"]] == [(3.0, "L", 1e-3)]
    assert [(r["law"], r["ok"], r["t_applied"]) for r in s["law_switches"]] == [
        (law, True, t) for t, law in SCHEDULE]
    assert set(s["exit_codes"].values()) == {0}
    # the supervisor ran on the suspension's own thresholds
    own = suspension_supervisor(sus)
    assert own
    config = s["supervisor"]["config"]
    for k, v in own.items():
        assert config[k] == (list(v) if isinstance(v, list) else v), k
    assert {s["supervisor_settings"]["source"][k] for k in own} == {"suspension"}
