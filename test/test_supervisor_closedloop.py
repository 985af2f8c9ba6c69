"""The supervisor in the offline closed loop: plant + LawSwitcher + coil clip + Supervisor.

The scenario of test_ros_supervisor (kick, a 3e-3 m 3 Hz fault on F1 from 40 to 44 s),
with the supervisor's actions reaching the law a fixed number of samples late. In
lockstep ROS runs that delay is the wall-time latency of the parameter service times
the speed of the simulation, so it grows with the host's load; here it is fixed, so the
run is deterministic.
"""

import math
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_damping.design.closedloop import build_plant
from quad_damping.supervisor import Supervisor, SupervisorConfig
from quad_damping.control.switching import LawSwitcher

FS = 256.0
PARAMS = Path(__file__).resolve().parents[1] / "config" / "suite_params.yaml"
FAULT = (40.0, 44.0, 0, 3e-3, 3.0)        # on [s], off [s], OSEM index (F1), m, Hz
BLOCK = 5                                 # samples per evaluation (evaluate_period_s 0.02 s)


def _settings():
    data = yaml.safe_load(PARAMS.read_text())
    sup = data["/**/supervisor"]["ros__parameters"]
    known = {f.name for f in fields(SupervisorConfig)}
    cfg = {k: (tuple(v) if isinstance(v, list) else v) for k, v in sup.items() if k in known}
    cfg["fs"] = FS
    for k in ("redamp_rms_m", "engage_after_s"):      # the node's -1 = never
        if cfg[k] == -1.0:
            cfg[k] = math.inf
    return cfg, data["/**/damping"]["ros__parameters"]


def run(duration_s, action_lag, **overrides):
    """Run the scenario; returns the supervisor and the largest saturated fraction seen
    after the first trip while damping."""
    cfg, damping = _settings()
    cfg.update(overrides)
    sup = Supervisor(SupervisorConfig(**cfg))
    plant = build_plant(FS, seed=2)
    law = LawSwitcher(fs=FS, ramp_time_s=damping["ramp_time_s"], law="off",
                      gain_state=damping["gain_state"])
    limit = damping["output_limit_n"]
    t_on, t_off, ch, amp, f = FAULT
    pending, t, Y, U = [], [], [], []
    sat_after_trip = 0.0
    for k in range(int(duration_s * FS)):
        while pending and pending[0][0] <= k:
            _, args = pending.pop(0)
            law.switch(*args[:2], ramp_time_s=args[2])
        if k == int(5.0 * FS):
            plant.kick("L", 1e-3, "impulse")
        y = np.array(plant.output()[0])
        if t_on * FS <= k < t_off * FS:
            y[ch] += amp * math.sin(2 * math.pi * f * k / FS)
        u = np.clip(law.step(y), -limit, limit)
        plant.step(u)
        t.append(k / FS)
        Y.append(y)
        U.append(u)
        if len(t) == BLOCK:
            changes = sup.update_drive(t, np.array(U)) + sup.update_osem(t, np.array(Y))
            for tr in changes:        # what the supervisor node asks of the damping node
                if tr.to_state in ("SAFE", "TRIPPED"):
                    args = ("off", None, damping["disable_ramp_time_s"])
                else:
                    args = ("simple", tr.to_state.lower(), damping["ramp_time_s"])
                pending.append((k + 1 + action_lag, args))
            if sup.state == "DAMPING" and sup.metrics()["n_trips"]:
                sat_after_trip = max(sat_after_trip, sup.saturation_fraction)
            t, Y, U = [], [], []
    return sup, sat_after_trip


@pytest.mark.slow
def test_late_cut_then_saturated_reengagement_trips_again_only_without_grace():
    """A cut 1.6 s late (410 samples: 0.3 s of wall latency at the lockstep speed) lets
    the fault drive the coils saturated for longer; the suspension then rings hard enough
    that re-engaging saturates the drive. Without a grace that trips the watchdog again;
    with config's saturation_grace_s the run stays in DAMPING after its single trip."""
    sup, sat = run(100.0, 410, saturation_grace_s=0.0)
    reasons = [tr["reason"] for tr in sup.metrics()["trips"]]
    assert reasons == ["osem_blrms", "drive_saturation"], reasons

    sup, sat = run(100.0, 410)
    m = sup.metrics()
    assert [tr["reason"] for tr in m["trips"]] == ["osem_blrms"]
    assert m["trips"][0]["t"] == pytest.approx(40.13, abs=0.05)
    assert sup.state == "DAMPING"
    # the grace is what kept it: the saturated fraction did pass the trip level
    assert sat > sup.config.trip_saturation_fraction


@pytest.mark.slow
def test_prompt_cut_recovers_without_saturating():
    """With a 3-sample delay (what lockstep runs see on a quiet host) re-engaging never
    saturates, and the suspension is DAMPED again within the ROS test's 300 s."""
    sup, sat = run(300.0, 3)
    m = sup.metrics()
    assert [tr["reason"] for tr in m["trips"]] == ["osem_blrms"]
    assert sat < 1e-6      # no saturated sample: one would lift the average to ~0.016
    assert sup.state == "DAMPED"
    back = [tr for tr in m["transitions"] if tr["to"] == "DAMPED"]
    assert len(back) == 2 and back[1]["t"] < 200.0
