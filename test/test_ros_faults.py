"""Fault injection (issue 14): what the suite does when a node dies, when its input is
wild, and when its parameters or config files are bad. Each case asserts the reaction
docs/nodes.md documents (fault table of the damping node, the supervisor's Liveness,
bring-up's params check) and prints the time it took (``FAULT-TIMING`` lines;
docs/faults.md collects them).

Every wait is for a condition with a generous time-out (the machine may be loaded); no
assertion bounds a wall time from below or tightly from above. Where a timeout is shortened
for the test (``silence_timeout_sim_s``, ``stale_wall_timeout_s``, ``ramp_time_s``), it
is set with ``-p`` and the docs' default is named next to it.
"""

import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools import messages as qm
from quad_msgs_tools.bag import BagReader, repair_bag
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.node_params import ParamsFileError
from quad_msgs_tools.node_runtime import event_qos, sample_qos
from quad_msgs_tools.recorder_node import header_stamp_ns
from quad_msgs_tools.ros_testing import ProcessGroup, RosHarness, unique_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.slow]

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "config" / "suite_params.yaml"
FS = 256.0
NS_PER_SAMPLE = 1e9 / FS
WAIT = 60.0                 # s: time-out of every condition (a loaded 2-core machine)
MODES = ("realtime", "lockstep")
ERROR, WARN, OK = 2, 1, 0


def timing(name, seconds, **extra):
    """One line for docs/faults.md (run with -s to see them)."""
    more = "".join(f" {k}={v}" for k, v in extra.items())
    print(f"\nFAULT-TIMING {name}: {seconds:.3f} s{more}", flush=True)


# --------------------------------------------------------------------- the probe

class Probe:
    """The test's own node in the suspension's namespace: drive and osem with their
    receive (wall) times, events, supervisor state and /diagnostics."""

    def __init__(self, h, ns, depth=4096):
        self.h, self.ns = h, ns
        self.node = h.node("fault_probe", namespace=ns)
        self.drives = []          # (wall s, stamp ns, array)
        self.osem = []            # (wall s, stamp ns)
        self.events = []          # (wall s, dict)
        self.states = []          # (wall s, state)
        self.diags = []           # (wall s, DiagnosticStatus)
        n = self.node
        n.create_subscription(JointState, "drive", self._on_drive, sample_qos(depth))
        n.create_subscription(JointState, "osem", self._on_osem, sample_qos(depth))
        n.create_subscription(String, "events", self._on_event, event_qos())
        n.create_subscription(String, "supervisor/state", lambda m: self.states.append(
            (time.monotonic(), m.data)), event_qos(10))
        n.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag,
                              QoSProfile(depth=200))

    def _on_drive(self, msg):
        self.drives.append((time.monotonic(), qm.stamp_to_ns(msg.header.stamp),
                            qm.jointstate_to_array(msg, OSEM_NAMES, "effort")))

    def _on_osem(self, msg):
        self.osem.append((time.monotonic(), qm.stamp_to_ns(msg.header.stamp)))

    def _on_event(self, msg):
        try:
            self.events.append((time.monotonic(), json.loads(msg.data)))
        except ValueError:
            pass

    def _on_diag(self, msg):
        now = time.monotonic()
        for st in msg.status:
            if st.hardware_id == self.ns:
                self.diags.append((now, st))

    # queries ---------------------------------------------------------------
    def status(self, node, since=-math.inf):
        """[(wall, level, message, values)] of ``node``'s diagnostics received after ``since``."""
        out = []
        for t, st in self.diags:
            if t >= since and st.name.rstrip("/").split("/")[-1] == node:
                values, level = qm.diagnostic_values(st)
                out.append((t, level, st.message, values))
        return out

    def trips(self, since=-math.inf):
        return [(t, e) for t, e in self.events if t >= since and e.get("type") == "trip"]

    def state(self):
        return self.states[-1][1] if self.states else None

    def drive_count_since(self, t):
        return sum(1 for d in self.drives if d[0] >= t)

    def wait(self, predicate, what, procs=None, timeout=WAIT):
        if not self.h.spin_until(predicate, timeout):
            logs = "" if procs is None else "\n".join(
                f"--- {n} ---\n{procs.output(n)[-3000:]}" for n in procs.procs)
            pytest.fail(f"not within {timeout:g} s: {what}\n{logs}")


def ros(ns, node, *params):
    """``--ros-args`` of one suite node: namespace, name, the shipped params file, -p's."""
    args = ["-r", f"__ns:={ns}", "-r", f"__node:={node}", "--params-file", str(PARAMS)]
    for p in params:
        args += ["-p", p]
    return args


def start_suite(procs, ns, mode, recorder_bag=None, sim_extra=(), history=None,
                stale_wall_s=None):
    """Simulator, damping node and supervisor (and a recorder) as separate processes,
    no bring-up, no process monitor: the damping node starts disabled and the supervisor
    engages it after engage_after_s (2 s of sample time), as bring-up runs them.
    ``stale_wall_s``: the damping node's stale_wall_timeout_s (docs default 10 s; only
    the test that needs it shortens it: a loaded machine can stall a lockstep loop for
    a couple of seconds, which a 2 s timeout would call stale)."""
    lock = mode == "lockstep"
    sim_time = f"use_sim_time:={'true' if lock else 'false'}"
    depth = [] if history is None else [f"history_depth:={history}"]
    wall = [] if stale_wall_s is None else [f"stale_wall_timeout_s:={stale_wall_s}"]
    procs.start("damping", "quad_damping.nodes.damping_node", ros_args=ros(
        ns, "damping", sim_time, f"sample_rate_hz:={FS}", "damping_enabled:=false",
        # shortened for the test: the ramp to zero (docs default 5 s)
        "ramp_time_s:=1.0", *wall, *depth))
    procs.start("supervisor", "quad_damping.nodes.supervisor_node", ros_args=ros(
        ns, "supervisor", sim_time, f"fs:={FS}",
        # shortened for the test: docs default 10 s (silence on simulated time)
        "silence_timeout_sim_s:=3.0", *depth))
    listeners = 3                                   # damping, supervisor, the probe
    if recorder_bag is not None:
        listeners += 1
        procs.start("recorder", "quad_msgs_tools.recorder_node", ros_args=ros(
            ns, "recorder", sim_time, f"bag_path:={recorder_bag}", f"namespace:={ns}",
            *([] if history is None else [f"qos_depth:={history}"])))
    procs.start("sim", "quad_plant_sim.sim_node", ros_args=ros(
        ns, "sim", f"mode:={mode}", f"sample_rate_hz:={FS}", "seed:=3", "duration_s:=0.0",
        f"wait_for_subscribers:={listeners}", *depth, *sim_extra))


def wait_damping(probe, procs, n_after=int(2 * FS)):
    """Until the supervisor is in DAMPING and ``n_after`` drives have come since
    (the law is ramped in: ramp_time_s = 1 s = 256 samples)."""
    # DAMPING seen at all, not as the latest state: in lockstep it lasts ~0.5 s of wall
    # time, and the probe can receive DAMPING and DAMPED in one spin (a fresh-clone run
    # saw only DAMPED as "latest" and waited 60 s)
    probe.wait(lambda: any(s == "DAMPING" for _, s in probe.states), "supervisor DAMPING", procs)
    t = next(t for t, s in probe.states if s == "DAMPING")
    probe.wait(lambda: probe.drive_count_since(t) >= n_after, f"{n_after} drives in DAMPING",
               procs)


def kill9(procs, name):
    procs.procs[name].send_signal(signal.SIGKILL)
    t = time.monotonic()
    assert procs.wait(name, 30) == -signal.SIGKILL
    return t


def stop_survivors(procs, killed):
    codes = procs.stop()
    logs = {n: procs.output(n)[-3000:] for n in procs.procs}
    assert codes.pop(killed) == -signal.SIGKILL
    assert all(c == 0 for c in codes.values()), (codes, logs)
    for n, text in logs.items():
        assert "Traceback" not in text, (n, text)
    return logs


# ------------------------------------------------------------- kill -9, no bring-up

@pytest.mark.parametrize("mode", MODES)
def test_kill_damping_node_trips_the_supervisor(tmp_path, mode):
    """Damping node killed: realtime -> the simulator goes on, the supervisor sees osem
    without drives and trips ``drive_silent`` after silence_timeout_s (2 s). Lockstep ->
    the simulator waits for the drive that never comes (its lockstep_timeout_s is set
    beyond the test), osem stops with it, and the supervisor trips on the silence after
    silence_timeout_sim_s (3 s here). Both report ERROR "silent" on /diagnostics."""
    ns = "/fk_damp_" + mode[:2]
    domain = unique_domain_id(101 + MODES.index(mode))
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        probe = Probe(h, ns)
        # lockstep: the simulator must stay stalled for the whole test (by default it
        # applies the last drive after lockstep_timeout_s = 10 s and publishes one more
        # sample, which would make osem "resume")
        start_suite(procs, ns, mode, sim_extra=["lockstep_timeout_s:=300.0"])
        wait_damping(probe, procs)
        t_kill = kill9(procs, "damping")
        probe.wait(lambda: probe.trips(t_kill), "a trip after the kill", procs)
        t_trip, trip = probe.trips(t_kill)[0]
        probe.wait(lambda: any(lvl == ERROR and "silent" in msg
                               for _, lvl, msg, _ in probe.status("supervisor", t_kill)),
                   "supervisor ERROR on /diagnostics", procs)
        t_err, _, err_msg, err_values = next(s for s in probe.status("supervisor", t_kill)
                                             if s[1] == ERROR)
        probe.wait(lambda: probe.state() == "TRIPPED", "state TRIPPED", procs)
        n_osem_at_trip = len(probe.osem)
        if mode == "realtime":        # the simulator goes on: osem keeps coming
            probe.wait(lambda: len(probe.osem) >= n_osem_at_trip + int(FS), "osem after the trip")
        else:
            h.spin_for(1.0)
        n_osem_end = len(probe.osem)
        last_drive_k = round(probe.drives[-1][1] / NS_PER_SAMPLE)
        last_osem_k = round(probe.osem[-1][1] / NS_PER_SAMPLE)
        stop_survivors(procs, "damping")
    timing(f"kill damping ({mode}) -> supervisor trip event", t_trip - t_kill,
           reason=trip["reason"], error_diag_s=round(t_err - t_kill, 3))
    assert "silent" in err_msg and err_values["state"] == "TRIPPED"
    if mode == "realtime":
        assert trip["reason"] == "drive_silent", trip
        assert err_values["silent"] == "drive" and "drive for" in err_msg
    else:
        # The simulator stalls: no osem after the last one it published, which is the
        # one after the last drive it got (the probe may miss or see one drive in flight
        # at the kill: 0..2 samples).
        assert n_osem_end == n_osem_at_trip
        assert 0 <= last_osem_k - last_drive_k <= 2, (last_osem_k, last_drive_k)
        # Both streams stop together; the liveness check (every 0.1 s) trips on the one
        # it finds past the timeout first: osem (the simulator's last sample comes after
        # the last drive), drive if the last drive happened to arrive after it.
        assert trip["reason"] in ("osem_silent", "drive_silent"), trip
    assert trip["value"] > 0


@pytest.mark.parametrize("mode", MODES)
def test_kill_simulator_ramps_drives_to_zero_and_trips(tmp_path, mode):
    """Simulator killed: the damping node goes stale (realtime: stale_timeout_s = 0.5 s
    on its clock; lockstep: the node clock stops with the simulator, stale_wall_timeout_s
    = 2 s here, docs default 10 s), WARNs and ramps its drive linearly to zero over
    ramp_time_s (1 s here); the supervisor trips ``osem_silent`` (the ramp's drives still
    flow) and reports ERROR."""
    ns = "/fk_sim_" + mode[:2]
    domain = unique_domain_id(103 + MODES.index(mode))
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        probe = Probe(h, ns)
        start_suite(procs, ns, mode, stale_wall_s=2.0)
        wait_damping(probe, procs)
        t_kill = kill9(procs, "sim")

        def stale():
            return [s for s in probe.status("damping", t_kill) if "stale" in s[2]]
        probe.wait(stale, "damping node stale", procs)
        t_stale, stale_level, stale_msg, _ = stale()[0]
        probe.wait(lambda: not np.any(probe.drives[-1][2]) and
                   any(d[0] >= t_stale for d in probe.drives), "a zero drive", procs)
        t_zero = probe.drives[-1][0]
        probe.wait(lambda: probe.trips(t_kill), "a trip after the kill", procs)
        t_trip, trip = probe.trips(t_kill)[0]
        probe.wait(lambda: any(lvl == ERROR and "osem" in msg
                               for _, lvl, msg, _ in probe.status("supervisor", t_kill)),
                   "supervisor ERROR", procs)
        t_err = next(s[0] for s in probe.status("supervisor", t_kill) if s[1] == ERROR)
        h.spin_for(0.5)        # the ramp's timer keeps publishing zeros
        drives = list(probe.drives)
        assert procs.procs["damping"].poll() is None
        stop_survivors(procs, "sim")
    timing(f"kill sim ({mode}) -> damping stale WARN", t_stale - t_kill,
           drive_zero_s=round(t_zero - t_kill, 3), trip_s=round(t_trip - t_kill, 3),
           reason=trip["reason"], error_diag_s=round(t_err - t_kill, 3))
    assert stale_level == WARN and "no osem for" in stale_msg
    if mode == "lockstep":
        assert "wall" in stale_msg and "stale_wall_timeout_s=2.0" in stale_msg, stale_msg
    else:
        assert "stale_timeout_s=0.5" in stale_msg, stale_msg
    # the drives received after the stale report are the ramp: |u| non-increasing on
    # every channel, down to exactly zero (its last value, repeated)
    pre = [d[2] for d in drives if d[0] < t_kill]
    ramp = np.array([d[2] for d in drives if d[0] >= t_stale])
    assert np.max(np.abs(pre[-1])) > 0, "the law was driving before the kill"
    assert len(ramp) >= 2 and np.all(ramp[-1] == 0.0)
    assert np.all(np.diff(np.abs(ramp), axis=0) <= 1e-15), ramp
    assert trip["reason"] == "osem_silent", trip


@pytest.mark.parametrize("mode", MODES)
def test_kill_recorder_then_supervisor(tmp_path, mode):
    """Recorder killed -> its bag is readable up to the last complete record (no
    metadata.yaml, no footer: the suite's reader streams it; ``repair_bag`` closes it);
    then the supervisor killed -> the damping node goes on answering every osem sample."""
    ns = "/fk_rec_" + mode[:2]
    bag = tmp_path / "bag"
    domain = unique_domain_id(105 + MODES.index(mode))
    # lockstep: the recorder may lag the loop; the histories keep 256 s of samples so
    # that what it got is every sample (a keep-last history drops the oldest beyond that)
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        probe = Probe(h, ns)
        start_suite(procs, ns, mode, recorder_bag=bag,
                    history=65536 if mode == "lockstep" else None)
        wait_damping(probe, procs)

        def bag_osem():
            files = list(bag.glob("*.mcap"))
            if not files:
                return 0
            try:
                with BagReader(bag) as r:
                    return r.topics.get(f"{ns}/osem", (None, 0))[1] or 0
            except Exception:            # noqa: BLE001 -- nothing complete on disk yet
                return 0
        n_live = []
        probe.wait(lambda: n_live.append(bag_osem()) or n_live[-1] >= 2 * FS,
                   "2 s of osem flushed to the bag", procs)
        t_kill = kill9(procs, "recorder")
        # the supervisor next: the damping node must go on answering
        n_before = len(probe.drives)
        t_kill_sup = kill9(procs, "supervisor")
        probe.wait(lambda: probe.drive_count_since(t_kill_sup) >= 4 * FS,
                   "drives after the supervisor's death", procs)
        t_answering = time.monotonic()
        later = [d for d in probe.drives[n_before:] if d[0] >= t_kill_sup]
        diag_ok = probe.status("damping", t_kill_sup)
        probe.wait(lambda: probe.status("damping", t_kill_sup + 1.0), "damping diagnostics")
        last_diag = probe.status("damping", t_kill_sup + 1.0)[-1]
        alive = procs.alive()
        codes = procs.stop()
        logs = {n: procs.output(n)[-3000:] for n in procs.procs}
    assert set(alive) == {"sim", "damping"}, logs
    assert codes["recorder"] == codes["supervisor"] == -signal.SIGKILL
    assert codes["sim"] == codes["damping"] == 0, logs
    # the bag of the killed recorder
    with BagReader(bag) as r:
        problems = list(r.problems)
        osem = [(t, header_stamp_ns(d)) for _, t, d in r.messages([f"{ns}/osem"], raw=True)]
        drives = sum(1 for _ in r.messages([f"{ns}/drive"], raw=True))
        problems += [p for p in r.problems if p not in problems]
    assert any("metadata.yaml is missing" in p for p in problems), problems
    assert len(osem) >= max(n_live) >= 2 * FS and drives > 0
    k = np.array([round(s / NS_PER_SAMPLE) for _, s in osem])
    assert np.all(np.diff(k) > 0)               # in order, no duplicates
    if mode == "lockstep":
        assert np.all(np.diff(k) == 1)          # and nothing missing inside
    notes = repair_bag(bag)
    with BagReader(bag) as r:
        assert not r.problems and r.topics[f"{ns}/osem"].count == len(osem), notes
    # the damping node without its supervisor: its drives answer osem samples (stamps on
    # the sample grid, increasing: no stale ramp, whose stamps are extrapolated), and it
    # keeps the last state the supervisor set (enabled)
    assert len(later) >= 4 * FS
    ks = np.array([d[1] for d in later]) / NS_PER_SAMPLE
    bad = np.flatnonzero(np.diff(ks) <= 0)
    off = np.flatnonzero(np.abs(ks - np.round(ks)) * NS_PER_SAMPLE > 0.5)
    assert not off.size, (f"{off.size} drives off the sample grid (a stale ramp): first at "
                          f"{later[off[0]][0] - t_kill_sup:.3f} s after the supervisor's kill, "
                          f"stamps {ks[off[:5]].tolist()}", logs.get("damping", "")[-1500:])
    assert not bad.size, [(int(i), ks[max(i - 3, 0):i + 4].tolist(), later[i][0] - t_kill_sup)
                          for i in bad[:5]]
    # not stale, no error (in realtime a loaded machine may WARN: samples the simulator
    # stepped without publishing, its late ticks, are input_gap to the damping node, and
    # the law's answer to such a gap may saturate)
    assert last_diag[3]["damping_enabled"] == "True" and int(last_diag[3]["stale"]) == 0
    assert last_diag[1] == OK or (mode == "realtime" and last_diag[1] == WARN
                                  and "stale" not in last_diag[2]), last_diag
    assert any(np.any(d[2]) for d in later)
    timing(f"kill recorder ({mode}) -> bag readable", 0.0, osem_in_bag=len(osem),
           live_count_at_kill=max(n_live))
    timing(f"kill supervisor ({mode}) -> damping keeps answering", t_answering - t_kill_sup,
           drives_after=len(later), diag_reports=len(diag_ok),
           recorder_to_supervisor_kill_s=round(t_kill_sup - t_kill, 3))


# -------------------------------------------------------------- kill -9, bring-up

@pytest.mark.parametrize("mode,child", [("lockstep", "damping"), ("realtime", "recorder")])
def test_bringup_reports_a_killed_child(tmp_path, mode, child):
    """quad-bringup with a child killed by SIGKILL: its monitor ends the run, stops the
    others and exits non-zero, naming the process and its exit code."""
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "quad_damping.nodes.bringup", "--mode", mode,
           "--duration", "300", "--kick", "none", "--switch-at", "none", "--out", str(out),
           "--domain-id", str(unique_domain_id(107 if mode == "lockstep" else 108))]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    sim_log = out / "logs" / "sim.log"

    def pids():
        return {n: int(p) for n, p in re.findall(r"started (\w+) \(pid (\d+)\)", "".join(lines))}
    try:
        deadline = time.monotonic() + WAIT * 2
        while time.monotonic() < deadline and proc.poll() is None:
            if child in pids() and sim_log.exists() and "run started" in sim_log.read_text():
                break
            time.sleep(0.1)
        assert proc.poll() is None and child in pids(), "".join(lines)
        os.kill(pids()[child], signal.SIGKILL)
        t_kill = time.monotonic()
        proc.wait(timeout=WAIT * 2)
        t_exit = time.monotonic()
        reader.join(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    text = "".join(lines)
    timing(f"bring-up ({mode}), kill {child} -> bring-up exit", t_exit - t_kill,
           code=proc.returncode)
    assert proc.returncode == 1, text[-3000:]
    assert f"process ended early: {child} (exit -9)" in text, text[-3000:]
    s = json.loads((out / "summary.json").read_text())
    assert not s["ok"] and s["end_reason"] == f"process ended early: {child} (exit -9)"
    assert s["exit_codes"][child] == -9
    assert all(c == 0 for n, c in s["exit_codes"].items() if n != child), s["exit_codes"]
    assert "Traceback" not in text


# ------------------------------------------------------ glitches into a damping node

GL_N = 1600                 # samples of the main stream (6.25 s at 256 Hz)
GL_WILD, GL_MAXSTAMP, GL_DAY, GL_BYTES = 300, 400, 500, 600   # where the glitches go
BURST, BURST_DT_NS = 20000, 50_000                            # 20 000 osem at 20 kHz
GL_TAIL = 512                                                 # normal samples after it


def test_glitches_are_survived_and_named(tmp_path):
    """Two damping-node processes (real ``simple`` law) get the same 256 Hz stream: the
    reference one clean, the other with glitches -- first message stamped sec = -1, one
    reading of 1e30, one message stamped sec = 2^31 - 1, one a day ahead, two
    undecodable messages. The glitched node answers every sample of the stream with the
    drives of the reference bit for bit (the reference gets, for the 1e30 reading, the
    last good value the guard holds), never saturates, names each problem on
    /diagnostics and counts it exactly. Then a burst of 20 000 osem stamped at 20 kHz:
    the node survives, drops what comes faster than half a period (off_rate) and answers
    the 256 Hz stream that follows.

    The test's stream is not paced against the nodes' clocks, so stamp_window_s is 60 s
    (docs default 1 s; 2^31 - 1 s and a day stay far outside it) and the stale timeouts
    are 30 s / 60 s (a loaded machine must not make the input stale mid-stream)."""
    domain = unique_domain_id(109)
    common = [f"sample_rate_hz:={FS}", "control_law:=simple", "stamp_window_s:=60.0",
              "stale_timeout_s:=30.0", "stale_wall_timeout_s:=60.0"]
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        ref, gl = Probe(h, "/gl_ref", depth=8192), Probe(h, "/gl_bad", depth=8192)
        pub_ref = ref.node.create_publisher(JointState, "osem", sample_qos())
        pub_gl = gl.node.create_publisher(JointState, "osem", sample_qos())
        procs.start("ref", "quad_damping.nodes.damping_node",
                    ros_args=ros("/gl_ref", "damping", *common))
        procs.start("gl", "quad_damping.nodes.damping_node",
                    ros_args=ros("/gl_bad", "damping", *common))
        for p, probe in ((pub_ref, ref), (pub_gl, gl)):
            probe.wait(lambda p=p, probe=probe: p.get_subscription_count() > 0 and
                       probe.node.count_publishers(f"{probe.ns}/drive") > 0,
                       "damping nodes up", procs)
            # and the nodes' readers have matched the test's writers: a writer that sees
            # the reader may still send before the reader's side of discovery is done,
            # and volatile samples sent then are never delivered (a fresh-clone CI run
            # lost the first, sec = -1, message: bad_stamp 0 of 1)
            probe.wait(lambda probe=probe: any(int(v.get("osem_publishers", 0)) > 0
                                               for *_, v in probe.status("damping")),
                       "damping node's osem reader matched", procs)
        rng = np.random.default_rng(14)
        Y = 1e-8 * rng.standard_normal((GL_N, 6))      # white, OSEM-noise-like: the law
        #                                                 stays below the limit (0.1 N)
        Yref = Y.copy()
        Yref[GL_WILD, 2] = Y[GL_WILD - 1, 2]          # what the guard holds for 1e30
        Ygl = Y.copy()
        Ygl[GL_WILD, 2] = 1e30

        def msg(y, ns=None, sec=None):
            m = JointState()
            m.name = list(OSEM_NAMES)
            m.position = [float(v) for v in y]
            if sec is not None:
                m.header.stamp.sec, m.header.stamp.nanosec = int(sec), 0
            else:
                qm.ns_to_stamp(int(ns), m.header.stamp)
            return m
        garbage = [b"\x00\x01\x00\x00" + b"\xff" * 7, bytes(qm.SampleWriter.jointstate(
            OSEM_NAMES, "position").encode(0, np.zeros(6)))[:30]]
        pub_gl.publish(msg(Y[0], sec=-1))               # the first osem: sec = -1
        t0 = time.monotonic()
        for k in range(GL_N):
            while time.monotonic() < t0 + k / FS:       # ~256 Hz (not needed for the
                h.spin_for(0.0005)                      # result: see the docstring)
            ns = round(k * NS_PER_SAMPLE)
            pub_ref.publish(msg(Yref[k], ns))
            pub_gl.publish(msg(Ygl[k], ns))
            if k == GL_MAXSTAMP:
                pub_gl.publish(msg(Y[k], sec=2**31 - 1))
            if k == GL_DAY:
                pub_gl.publish(msg(Y[k], ns + 86400 * 10**9))
            if k == GL_BYTES:
                for g in garbage:
                    pub_gl.publish(g)
        stamps = [round(k * NS_PER_SAMPLE) for k in range(GL_N)]
        for probe in (ref, gl):
            probe.wait(lambda probe=probe: len(probe.drives) >= GL_N, f"{GL_N} drives", procs)
        # a report that has seen the whole stream
        t_stream = time.monotonic()
        gl.wait(lambda: any(int(v["cycles"]) >= GL_N for *_, v in gl.status("damping", t_stream)),
                "glitched node's diagnostics after the stream", procs)
        before = gl.status("damping", t_stream)[-1][3]
        messages_main = [m for _, _, m, _ in gl.status("damping")]
        ref_diag = ref.status("damping")[-1][3]
        U_ref = np.array([d[2] for d in ref.drives])
        U_gl = np.array([d[2] for d in gl.drives[:GL_N]])
        S_gl = [d[1] for d in gl.drives[:GL_N]]
        S_ref = [d[1] for d in ref.drives]

        # the burst: 20 000 samples 50 us apart, published as fast as this process can
        b0 = round(GL_N * NS_PER_SAMPLE)
        t_b = time.monotonic()
        for j in range(BURST):
            pub_gl.publish(msg(Y[j % GL_N], b0 + j * BURST_DT_NS))
            if j % 1000 == 999:
                h.spin_for(0.0)
        burst_wall = time.monotonic() - t_b
        # then the 256 Hz stream again
        r0 = b0 + BURST * BURST_DT_NS + round(NS_PER_SAMPLE)
        tail = [r0 + round(i * NS_PER_SAMPLE) for i in range(GL_TAIL)]
        t0 = time.monotonic()
        for i, ns in enumerate(tail):
            while time.monotonic() < t0 + i / FS:
                h.spin_for(0.0005)
            pub_gl.publish(msg(Y[i], ns))
        tail_set = set(tail)
        gl.wait(lambda: tail_set <= {d[1] for d in gl.drives}, "every sample after the burst "
                "answered", procs)
        t_end = time.monotonic()
        gl.wait(lambda: any(int(v["cycles"]) >= GL_N + GL_TAIL
                            for *_, v in gl.status("damping", t_end)), "final report", procs)
        after = gl.status("damping", t_end)[-1][3]
        messages_burst = [m for _, _, m, _ in gl.status("damping", t_b)]
        answered_burst = sum(1 for d in gl.drives if b0 <= d[1] < r0)
        alive = procs.alive()
        codes = procs.stop()
        logs = {n: procs.output(n) for n in procs.procs}
    assert alive == ["ref", "gl"] and codes == {"ref": 0, "gl": 0}, logs
    assert all("Traceback" not in t for t in logs.values()), logs
    # every sample answered, with the reference's drives exactly
    assert S_ref == stamps and S_gl == stamps
    assert np.array_equal(U_gl, U_ref)
    assert np.all(np.abs(U_gl) < 0.1) and np.max(np.abs(U_gl)) > 0
    # each problem counted exactly once per message, and named
    n = lambda d, k: int(d[k])                                          # noqa: E731
    assert n(before, "cycles") == GL_N
    assert n(before, "bad_stamp") == 1                  # sec = -1
    assert n(before, "stamp_window") == 2               # 2^31 - 1 s, and a day ahead
    assert n(before, "implausible_input") == 1          # 1e30
    assert n(before, "malformed") == 2                  # the two undecodable messages
    for k in ("saturated", "out_of_order", "off_rate", "input_gap", "nonfinite_input",
              "nonfinite_output", "controller_error", "stale"):
        assert n(before, k) == 0, (k, before)
    assert all(n(ref_diag, k) == 0 for k in ("bad_stamp", "stamp_window", "implausible_input",
                                              "malformed", "saturated")), ref_diag
    for kind in ("bad_stamp", "stamp_window", "implausible_input", "malformed"):
        assert any(kind in m for m in messages_main), (kind, messages_main)
    # the burst: survived, dropped as off_rate, nothing counted twice
    d_off = n(after, "off_rate") - n(before, "off_rate")
    d_gap = n(after, "input_gap") - n(before, "input_gap")
    d_win = n(after, "stamp_window") - n(before, "stamp_window")
    assert d_off > 0 and answered_burst > 0
    assert answered_burst + d_off + d_win <= BURST
    assert n(after, "out_of_order") == 0 and n(after, "saturated") == 0
    assert any("off_rate" in m for m in messages_burst), messages_burst
    timing("burst of 20000 osem at 20 kHz", burst_wall, published_per_s=round(BURST / burst_wall),
           answered=answered_burst, off_rate=d_off, input_gap=d_gap, stamp_window=d_win,
           not_seen_by_node=BURST - answered_burst - d_off - d_win)


# -------------------------------------------------- bad params and config files

def _suite_params_with(section, old, new):
    """config/suite_params.yaml with one line of ``section`` changed (``new`` None: dropped)."""
    text = PARAMS.read_text()
    start = text.index(f"/**/{section}:")
    end = text.find("\n/**/", start + 1)
    end = len(text) if end < 0 else end
    body = text[start:end]
    pat = re.compile(rf"^(\s+){re.escape(old)}:[^\n]*\n", re.M)
    assert pat.search(body), (section, old)
    repl = "" if new is None else rf"\g<1>{new}\n"
    return text[:start] + pat.sub(repl, body, count=1) + text[end:]


PWNED = "/tmp/quad-fault-test-pwned"
# name -> (file text or None for a missing file, what the refusal must name)
BAD_FILES = {
    "missing_file": (None, "cannot read"),
    "yaml_syntax": (lambda: _suite_params_with("damping", "output_limit_n",
                                               'output_limit_n: "0.1'), "not valid YAML"),
    "python_tag": (lambda: _suite_params_with(
        "damping", "output_limit_n",
        f'output_limit_n: !!python/object/apply:os.system ["touch {PWNED}"]'),
        "not valid YAML"),
    "rate_is_text": (lambda: _suite_params_with("damping", "sample_rate_hz",
                                                "sample_rate_hz: fast"), "sample_rate_hz"),
    "missing_safety_key": (lambda: _suite_params_with("damping", "output_limit_n", None),
                           "output_limit_n"),
    "misspelled_key": (lambda: _suite_params_with("damping", "output_limit_n",
                                                  "output_limit_N: 0.1"), "output_limit_N"),
    # read as YAML 1.2 (and rcl) do: a float, refused, and named, by its range
    "limit_1e300": (lambda: _suite_params_with("damping", "output_limit_n",
                                               "output_limit_n: 1e300"), "output_limit_n"),
}


def _write_case(tmp_path, name):
    make, _ = BAD_FILES[name]
    path = tmp_path / f"{name}.yaml"
    if make is None:
        return tmp_path / "no" / "such" / "params.yaml"
    path.write_text(make())
    return path


def _bringup(tmp_path, *args, timeout=WAIT * 3):
    cmd = [sys.executable, "-m", "quad_damping.nodes.bringup", "--duration", "2",
           "--kick", "none", "--switch-at", "none", "--no-bag", "--quiet",
           "--out", str(tmp_path / "out"), "--domain-id", str(unique_domain_id(110)), *args]
    t = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    return r, time.monotonic() - t


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bringup_refuses_a_bad_params_file(tmp_path, case):
    """Bring-up checks the params file before anything starts: exit 2, one line on stderr
    naming the problem (the key where there is one), no traceback, no node started."""
    path = _write_case(tmp_path, case)
    if os.path.exists(PWNED):
        os.remove(PWNED)
    r, wall = _bringup(tmp_path, "--params", str(path))
    timing(f"bring-up --params {case} -> exit {r.returncode}", wall)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("[bringup] "), r.stderr
    assert BAD_FILES[case][1] in lines[0] and str(path) in lines[0], lines
    assert "Traceback" not in r.stderr + r.stdout
    assert not (tmp_path / "out" / "logs").exists()         # nothing was started
    assert not os.path.exists(PWNED)                         # the tag ran nothing


@pytest.mark.parametrize("line", ["output_limit_n: 1.0e+300", "gain.Y: 1.0e+200"])
def test_bringup_refuses_out_of_range_values_before_starting(tmp_path, line):
    from quad_damping.nodes.bringup_plan import build_plan, parse_args
    key = line.split(":")[0]
    path = tmp_path / "p.yaml"
    path.write_text(_suite_params_with("damping", key, line))
    a = parse_args(["--params", str(path), "--duration", "2", "--kick", "none",
                    "--switch-at", "none", "--no-bag"])
    with pytest.raises(ParamsFileError, match=re.escape(key)):
        build_plan(a, tmp_path / "out")


@pytest.fixture(scope="module")
def bringup_node_dies(tmp_path_factory):
    """One bring-up run whose damping node refuses a value bring-up's own check cannot
    judge (``osem_reliability: sideways``, a string of the right type): it exits 1 at
    start, after the other nodes started."""
    tmp = tmp_path_factory.mktemp("node_dies")
    path = tmp / "p.yaml"
    path.write_text(_suite_params_with("damping", "osem_reliability",
                                       "osem_reliability: sideways"))
    r, wall = _bringup(tmp, "--params", str(path))
    timing("bring-up --params osem_reliability sideways -> exit", wall, code=r.returncode)
    return r, json.loads((tmp / "out" / "summary.json").read_text()), wall


def test_bringup_with_a_value_the_node_refuses_fails_naming_it(bringup_node_dies):
    """The damping node refuses the value at start and exits 1 with one line; bring-up
    ends the run, exits non-zero, says the damping node failed and shows that line."""
    r, s, _ = bringup_node_dies
    text = r.stdout + r.stderr
    assert r.returncode != 0, text
    assert re.search(r"result\s*: FAILED \(.*damping", text), text
    assert re.search(r"cannot start: .*osem_reliability", text), text
    assert not s["ok"] and s["exit_codes"]["damping"] == 1, s["exit_codes"]
    assert "Traceback" not in text


def test_bringup_names_a_node_that_died_at_start(bringup_node_dies):
    # the lifecycle transitions watch the processes: reported as the death it is, in
    # seconds (it used to wait 30 s and report 'refused configure')
    _r, s, wall = bringup_node_dies
    assert s["end_reason"] == "process ended early: damping (exit 1)", s["end_reason"]


def test_bringup_accepts_exponent_floats_as_rcl_does(tmp_path):
    from quad_damping.nodes.bringup_plan import build_plan, parse_args
    path = tmp_path / "p.yaml"
    path.write_text(_suite_params_with("damping", "output_limit_n", "output_limit_n: 5e-2"))
    a = parse_args(["--params", str(path), "--duration", "2", "--kick", "none",
                    "--switch-at", "none", "--no-bag"])
    build_plan(a, tmp_path / "out")         # raises ParamsFileError today


# ---- the same files given to a node directly (--ros-args --params-file), in parallel

NODE_CASES = {
    # name -> (module, file case or custom text, what the one line must contain)
    "damping:missing_file": ("quad_damping.nodes.damping_node", "missing_file",
                             "Couldn't parse params file"),
    "damping:yaml_syntax": ("quad_damping.nodes.damping_node", "yaml_syntax",
                            "Couldn't parse params file"),
    # rcl's C parser does not execute tags: the value is a string array, refused by type
    "damping:python_tag": ("quad_damping.nodes.damping_node", "python_tag",
                           "output_limit_n"),
    "damping:rate_is_text": ("quad_damping.nodes.damping_node", "rate_is_text",
                             "sample_rate_hz"),
    "damping:limit_1e300": ("quad_damping.nodes.damping_node", "output_limit_n: 1e300",
                            "output_limit_n out of range"),
    "damping:gain_1e200": ("quad_damping.nodes.damping_node", "gain.Y: 1e200",
                           "gain.Y out of range"),
    "sim:rate_is_text": ("quad_plant_sim.sim_node", "sim sample_rate_hz: fast",
                         "sample_rate_hz"),
    "supervisor:missing_file": ("quad_damping.nodes.supervisor_node", "missing_file",
                                "Couldn't parse params file"),
}


def _node_case_file(tmp_path, spec):
    if spec in BAD_FILES:
        return _write_case(tmp_path, spec)
    section = "damping"
    if spec.startswith("sim "):
        section, spec = "sim", spec[4:]
    key = spec.split(":")[0]
    path = tmp_path / f"{section}_{re.sub(r'[^A-Za-z0-9]', '_', spec)}.yaml"
    path.write_text(_suite_params_with(section, key, spec))
    return path


def _run_nodes_in_parallel(tmp_path, cases, extra=()):
    """Start one process per case at once; wait for each to exit (time-out: WAIT)."""
    procs = {}
    env = dict(os.environ, ROS_DOMAIN_ID=str(unique_domain_id(111)), PYTHONUNBUFFERED="1")
    for name, (module, args) in cases.items():
        log = open(tmp_path / f"{name.replace(':', '_')}.log", "wb")
        procs[name] = (subprocess.Popen([sys.executable, "-m", module, *extra, *args],
                                        stdout=log, stderr=subprocess.STDOUT, env=env,
                                        start_new_session=True), log, time.monotonic())
    results, ended = {}, {}
    deadline = time.monotonic() + 2 * WAIT
    while len(ended) < len(procs) and time.monotonic() < deadline:
        for name, (p, _log, _t0) in procs.items():
            if name not in ended and p.poll() is not None:
                ended[name] = time.monotonic()
        time.sleep(0.05)
    for name, (p, log, t0) in procs.items():
        if p.poll() is None:
            p.kill()
        p.wait()
        log.close()
        results[name] = (p.returncode, (tmp_path / f"{name.replace(':', '_')}.log").read_text(),
                         ended.get(name, time.monotonic()) - t0)
    return results


@pytest.fixture(scope="module")
def node_results(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("node_params")
    cases = {}
    for name, (module, spec, _) in NODE_CASES.items():
        path = _node_case_file(tmp, spec)
        cases[name] = (module, ["--ros-args", "--params-file", str(path)])
    tmp_sus = tmp_path_factory.mktemp("suspension")
    for name, path in _broken_suspensions(tmp_sus).items():
        cases[f"sim:{name}"] = ("quad_plant_sim.sim_node", [
            "--ros-args", "--params-file", str(PARAMS), "-p", f"suspension_config:={path}"])
    if os.path.exists(PWNED):
        os.remove(PWNED)
    return _run_nodes_in_parallel(tmp, cases)


@pytest.mark.parametrize("case", list(NODE_CASES))
def test_node_refuses_a_bad_params_file(node_results, case):
    """A node given the bad file directly exits non-zero with one line saying why."""
    code, text, wall = node_results[case]
    timing(f"node --params-file {case} -> exit {code}", wall)
    assert code not in (0, None) and code > 0, text
    ours = [ln for ln in text.splitlines()
            if ln.startswith(("[quad] cannot start:", "quad-damping: error:",
                              "quad-sim: error:", "quad-supervisor: error:"))]
    assert len(ours) == 1 and NODE_CASES[case][2] in ours[0], text
    assert "Traceback" not in text
    assert not os.path.exists(PWNED)


def _broken_suspensions(tmp):
    src = (REPO / "config" / "quad_aligo.yaml").read_text()
    neg = src.replace("mass_kg: 22.11 ", "mass_kg: -1.0  ", 1)
    missing = re.sub(r"\n\s+length_m: 0\.445[^\n]*", "", src, count=1)
    assert neg != src and missing != src
    out = {}
    for name, text in (("negative_mass", neg), ("missing_key", missing)):
        out[name] = tmp / f"{name}.yaml"
        out[name].write_text(text)
    return out


@pytest.mark.parametrize("case,reason", [
    ("negative_mass", "stages[0].mass_kg: must be > 0 (got -1.0)"),
    ("missing_key", "wire_sets[0].length_m: missing required field")])
def test_simulator_refuses_a_broken_suspension_config(node_results, case, reason):
    """A copy of config/quad_aligo.yaml with a stage mass of -1 or without a wire length,
    given as the simulator's suspension_config: exit 1, one line naming the field."""
    code, text, wall = node_results[f"sim:{case}"]
    timing(f"sim suspension_config {case} -> exit {code}", wall)
    assert code == 1, text
    lines = [ln for ln in text.splitlines() if ln.startswith("[quad] cannot start:")]
    assert lines == [f"[quad] cannot start: ConfigError: {reason}"], text
    assert "Traceback" not in text


def test_node_given_a_file_without_a_safety_key_runs_at_the_shipped_default(tmp_path):
    """Directly (no bring-up), a params file that does not set output_limit_n leaves the
    node at the shipped default (config/suite_params.yaml, the one source of defaults):
    0.1 N. Bring-up refuses such a file (test above)."""
    path = _write_case(tmp_path, "missing_safety_key")
    domain = unique_domain_id(112)
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        node = h.node("fault_params_probe")
        procs.start("damping", "quad_damping.nodes.damping_node",
                    ros_args=["-r", "__ns:=/fk_par", "--params-file", str(path)])
        client = AsyncParameterClient(node, "/fk_par/damping")
        assert h.spin_until(lambda: client.services_are_ready()
                            or procs.procs["damping"].poll() is not None, WAIT), \
            procs.output("damping")
        assert procs.procs["damping"].poll() is None, procs.output("damping")
        values = h.call(client.get_parameters(["output_limit_n"]), WAIT).values
        codes = procs.stop()
    assert values[0].double_value == 0.1
    assert codes == {"damping": 0}


def test_node_refuses_a_misspelled_key(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(_suite_params_with("damping", "output_limit_n", "output_limit_N: 5.0"))
    domain = unique_domain_id(113)
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        node = h.node("fault_params_probe")
        procs.start("damping", "quad_damping.nodes.damping_node",
                    ros_args=["-r", "__ns:=/fk_mis", "--params-file", str(path)])
        client = AsyncParameterClient(node, "/fk_mis/damping")
        # either it refuses (exits) or it is up and *answering* its parameter service:
        # the services exist (and are discovered) while the constructor still runs, but
        # are answered only once the node spins, after the constructor succeeded
        assert h.spin_until(lambda: client.services_are_ready()
                            or procs.procs["damping"].poll() is not None, WAIT)
        answered = {}
        if procs.procs["damping"].poll() is None:
            fut = client.get_parameters(["output_limit_n"])
            h.spin_until(lambda: fut.done() or procs.procs["damping"].poll() is not None, WAIT)
            answered["get"] = fut.done()
        code = procs.procs["damping"].poll()
        text = procs.output("damping")
        procs.stop()
    assert code is not None and code > 0, ("the node started with output_limit_N ignored",
                                           answered)
    assert "output_limit_N" in text
