"""quad-bringup end to end: separate processes, single process, and two suspensions at once.

Each run is a short version of the default scenario: ground motion and sensor noise, a
kick, a law switch through the parameter service, the supervisor SAFE -> DAMPING ->
DAMPED, a bag that the suite's reader opens. Exit code 0 and the summary are checked.
"""

import json
import os
import subprocess
import sys

import pytest

from quad_msgs_tools.bag import BagReader
from quad_msgs_tools.ros_testing import unique_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SCENARIO = ["--duration", "50", "--kick", "3:L:1e-3", "--switch-at", "30:hybrid", "--quiet"]


def bringup(out, domain, *extra, timeout=420):
    cmd = [sys.executable, "-m", "quad_damping.nodes.bringup", "--out", str(out),
           "--domain-id", str(domain), *SCENARIO, *extra]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def finish(proc, timeout=420):
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        pytest.fail(f"bring-up did not finish in {timeout} s:\n{out[-3000:]}")
    return proc.returncode, out


def check_run(out_dir, code, text, namespace="/quad"):
    assert code == 0, text[-4000:]
    s = json.loads((out_dir / "summary.json").read_text())
    assert s["ok"] and s["end_reason"] == "complete" and s["namespace"] == namespace
    assert s["samples"] == 50 * 256 and s["missed_cycles"] == 0
    assert s["states"][:3] == ["SAFE", "DAMPING", "DAMPED"], s["states"]
    assert [r["law"] for r in s["law_switches"]] == ["hybrid"]
    assert all(r["ok"] for r in s["law_switches"])
    assert s["law_switches"][0]["t_applied"] == 30.0    # the scheduled sample, exactly
    sup = s["supervisor"]
    assert sup["n_trips"] == 0 and sup["n_law_switches"] == 1
    assert sup["disturbances"][0]["settle_time_s"] is not None
    assert "quad-bringup summary" in text and "supervisor states : SAFE -> DAMPING -> DAMPED" in text
    if s["bag"]:
        bag = BagReader(s["bag"])
        topics = bag.topics
        osem = topics[f"{namespace}/osem"].count
        # every sample of the run (bring-up sizes the lockstep histories to the run)
        assert osem == 50 * 256, topics
        assert topics[f"{namespace}/drive"].count == 50 * 256, topics
        assert f"{namespace}/supervisor/metrics" in topics
        assert f"{namespace}/events" in topics
    return s


def test_bringup_separate_processes(tmp_path):
    code, text = finish(bringup(tmp_path / "run", unique_domain_id(81)))
    s = check_run(tmp_path / "run", code, text)
    assert not s["single_process"]
    assert set(s["exit_codes"]) >= {"sim", "damping", "supervisor"}


def test_bringup_single_process(tmp_path):
    code, text = finish(bringup(tmp_path / "run", unique_domain_id(82), "--single-process"))
    s = check_run(tmp_path / "run", code, text)
    assert s["single_process"]


def test_two_suspensions_share_one_graph(tmp_path):
    domain = unique_domain_id(83)
    runs = {}
    for ns in ("/h1/etmx", "/h1/itmx"):
        d = tmp_path / ns.strip("/").replace("/", "_")
        runs[ns] = (d, bringup(d, domain, "--single-process", "--namespace", ns,
                               "--clock-topic", f"{ns}/clock"))
    for ns, (d, proc) in runs.items():
        code, text = finish(proc)
        s = check_run(d, code, text, namespace=ns)
        # each supervisor saw only its own suspension's kick and switch
        assert len(s["kicks"]) == 1 and s["supervisor"]["n_law_switches"] == 1
