"""quad-review on a bag of the real bring-up: the commanded kick, law switch and state
changes are found at their times, every sample was recorded and answered."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from quad_msgs_tools.ros_testing import unique_domain_id

pytestmark = [pytest.mark.slow, pytest.mark.ros]
BIN = Path(sys.executable).parent


def test_review_finds_what_the_bringup_commanded(tmp_path):
    out = tmp_path / "run"
    dom = unique_domain_id()
    dur, rate = 40.0, 256.0
    run = subprocess.run(
        [str(BIN / "quad-bringup"), "--duration", str(dur), "--rate", str(rate),
         "--kick", "5:L:1e-3", "--switch-at", "20:velocity", "--out", str(out),
         "--domain-id", str(dom), "--single-process", "--quiet"],
        capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    bag = out / "bag"
    rv = subprocess.run([str(BIN / "quad-review"), str(bag), "--json"], capture_output=True,
                        text=True, timeout=300)
    assert rv.returncode == 0, rv.stderr[-3000:]
    res = json.loads(rv.stdout)
    n = int(dur * rate)
    assert res["sample_rate_hz"] == pytest.approx(rate)
    for t in ("/quad/osem", "/quad/drive", "/quad/truth"):
        assert res["topics"][t]["count"] == n, (t, res["topics"][t])
    assert [(k["t"], k["dof"], k["size"]) for k in res["kicks"]] == [(5.0, "L", 1e-3)]
    sw = res["law_switches"]
    # the switch is the damping node's law_schedule: applied at the sample stamped 20 s
    # exactly (20 s x 256 Hz is a whole sample), whatever the machine's load
    assert len(sw) == 1 and sw[0]["to"] == "velocity" and sw[0]["t"] == 20.0
    # the parameter event's stamp is the damping node's clock, fed by /clock every 10 ms
    # of simulated time: at most a couple of /clock periods behind the sample
    assert any(p["name"] == "control_law" and p["value"] == "velocity" and
               abs(p["t"] - sw[0]["t"]) < 0.05 for p in res["parameter_changes"])
    states = [s["state"] for s in res["states"]]
    assert states[:2] == ["SAFE", "DAMPING"]
    assert all(a["t_end"] == pytest.approx(b["t"]) for a, b in zip(res["states"], res["states"][1:]))
    assert res["states"][0]["t"] == pytest.approx(0.0, abs=0.1)
    lat = res["latency"]
    assert lat["n_osem_unanswered"] == 0 and lat["n_drive_unmatched"] == 0
    assert lat["n_drive_repeated"] == 0     # nothing published after the run's last sample
    # keyed by the status name: the simulator's fully qualified name
    sim = res["missed_cycles"]["/quad/sim"]
    assert sim["cycles"] == n
    assert res["settling"][0]["primary"] == "L3.L" and res["settling"][0]["t"] == 5.0
    assert not [p for p in res["problems"] if not p.startswith("missing topics")], res["problems"]
