"""Each example suspension through a short lockstep bring-up (issue 15): its own design
bundle, a kick, a multi-mode law switched to the modal law, no trip.

``quad-bringup --suspension NAME`` (separate processes, the supervisor on): 40 s
of simulated time at 256 Hz, a 1e-3 N s kick of the top stage in L at 5 s, the
``simple`` law until the scheduled switch to ``modal`` at 20 s (5 s pre-roll, 5 s
cross-fade). Every figure checked is exact by construction (lockstep sample counts, the
switch applied at its sample) or a verdict of the run (no trip, exit codes): nothing
depends on the machine's speed.

The small triple's run records a bag: its ``osem`` and ``drive`` carry the triple's own
OSEM names (T1 T2 T3 LF RT SD), ``quad-review`` reads it and the identification bag
reader decodes both streams.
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


@pytest.mark.parametrize("name,offset,bag", [("small_triple", 71, True),
                                             ("double_example", 72, False)])
def test_an_example_runs_its_own_designs_with_a_kick_and_a_switch_without_a_trip(tmp_path, name,
                                                                              offset, bag):
    out = tmp_path / "run"
    run = subprocess.run(
        [str(BIN / "quad-bringup"), "--suspension", name, "--duration", str(DURATION),
         "--rate", str(RATE), "--kick", "5:L:1e-3", "--law", "simple",
         "--switch-at", "20:modal", "--out", str(out),
         "--domain-id", str(unique_domain_id(offset)), "--quiet"]
        + ([] if bag else ["--no-bag"]),
        capture_output=True, text=True, timeout=900)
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
    if bag:
        check_bag(out / "bag", name, sus)


def check_bag(bag, name, sus):
    """The bag's osem / drive carry the layout's names; quad-review and the ident reader
    read it."""
    from quad_damping.ident.bagdata import load_bag
    from quad_damping.ident.frf import IdentError
    from quad_msgs_tools.bag import BagReader, decode_cdr

    names = list(sus.geometry.names)
    assert names == ["T1", "T2", "T3", "LF", "RT", "SD"]
    seen = {}
    reader = BagReader(bag)
    try:
        for block in reader.batches(topics=["/quad/osem", "/quad/drive"]):
            for topic, (_logs, raws) in block.items():
                seen.setdefault(topic, set()).update(
                    tuple(decode_cdr(bytes(r), "sensor_msgs/msg/JointState").name)
                    for r in raws)
    finally:
        reader.close()
    assert seen == {"/quad/osem": {tuple(names)}, "/quad/drive": {tuple(names)}}

    rv = subprocess.run([str(BIN / "quad-review"), str(bag), "--json"], capture_output=True,
                        text=True, timeout=600)
    assert rv.returncode == 0, rv.stderr[-3000:]
    res = json.loads(rv.stdout)
    n = int(DURATION * RATE)
    for t in ("/quad/osem", "/quad/drive"):
        assert res["topics"][t]["count"] == n, (t, res["topics"][t])
    assert not res["nonfinite_samples"], res["nonfinite_samples"]
    for sig in ("osem", "drive"):
        assert [c for c in names if c in res["rms"]["all"][sig]] == names
    assert res["latency"]["n_osem_unanswered"] == 0 and res["latency"]["n_drive_unmatched"] == 0
    assert res["latency"]["n_drive_repeated"] == 0
    assert [(k["t"], k["dof"]) for k in res["kicks"]] == [(5.0, "L")]
    assert res["settling"][0]["primary"] == f"{sus.bottom}.L"
    # both streams decode under the triple's names: the reader gets as far as the
    # excitation records, of which a kick run has none
    with pytest.raises(IdentError, match="no excitation events"):
        load_bag(bag, suspension=name)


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
