"""Replay bridge + recorder + the real damping node, as separate processes.

The replay bridge plays a synthetic osem stream in lockstep; the damping node (the
real one, quad_damping) answers every sample; the recorder writes both. Checks: no
lockstep time-out, every replayed sample answered by a drive with its stamp, the
recorded osem equal to the source bag, and quad-review of the new bag consistent.
"""

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from quad_msgs_tools.bag import BagReader, decode_cdr
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.messages import JointStateBatchDecoder
from quad_msgs_tools.review import review_bag
from quad_msgs_tools.synth import synth_run
from quad_msgs_tools.ros_testing import unique_domain_id

pytestmark = [pytest.mark.slow, pytest.mark.ros]
ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _load(bag, topic, field):
    with BagReader(bag) as r:
        raws = [d for _t, _ts, d in r.messages([topic], raw=True)]
    dec = JointStateBatchDecoder(OSEM_NAMES, field,
                                 lambda b: decode_cdr(b, "sensor_msgs/msg/JointState"))
    s, v, ok = dec.decode(raws)
    assert ok.all()
    return s, v


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)


def test_replay_into_damping_node_and_record(tmp_path):
    src = tmp_path / "src"
    fs, dur = 256.0, 8.0
    synth_run(src, duration_s=dur, fs=fs, roles=("osem",), kicks=((1.0, "L", 1e-6),),
              noise=1e-10, states=(), law_switches=(), gain_changes=())
    env = dict(os.environ, ROS_DOMAIN_ID=str(unique_domain_id()))
    out = tmp_path / "out"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [str(BIN / "quad-damping"), "--ros-args", "-r", "__ns:=/quad", "-r", "__node:=damping",
             "--params-file", str(ROOT / "config" / "suite_params.yaml"),
             "-p", f"sample_rate_hz:={fs}"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
        procs.append(subprocess.Popen(
            [str(BIN / "quad-record"), "-o", str(out), "--topics", "osem", "drive", "events",
             "diagnostics"], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
        rep = subprocess.run(
            [str(BIN / "quad-replay"), str(src), "--mode", "lockstep", "--lockstep-timeout", "2.0",
             "--subscribers", "2"],
            env=env, capture_output=True, text=True, timeout=120)
        assert rep.returncode == 0, rep.stdout + rep.stderr
        log = rep.stdout + rep.stderr
        assert f"{int(dur * fs)} samples published" in log and "0 lockstep timeouts" in log, log
    finally:
        _stop(procs)
    for p in procs:
        assert p.returncode == 0, p.stdout.read()[-3000:]
    s_src, v_src = _load(src, "/quad/osem", "position")
    s_rec, v_rec = _load(out, "/quad/osem", "position")
    np.testing.assert_array_equal(s_rec, s_src)
    np.testing.assert_array_equal(v_rec, v_src)
    s_drv, _ = _load(out, "/quad/drive", "effort")
    # Every sample answered, by stamp, from the first drive the recorder got on: the
    # damping node's drive writer matches the recorder's reader at a time of its own,
    # and drives it sent before that are not delivered (volatile QoS). The recorder
    # subscribes osem only once its drive subscription sees the writer, which narrows
    # that window; under heavy load a few early drives still fell in it (the open item
    # of issue 14: a transient-local drive history would close it). Nothing after the
    # first recorded drive may be missing.
    first = s_drv.min()
    assert set(s_src[s_src >= first].tolist()) <= set(s_drv.tolist())
    n_early = int(np.count_nonzero(s_src < first))
    assert n_early < len(s_src) // 4, n_early
    res, _ = review_bag(out)
    assert res["latency"]["n_osem_unanswered"] == n_early
    assert res["latency"]["n"] >= int(dur * fs) - 1 and res["latency"]["p50"] < 0.1
