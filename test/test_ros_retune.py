"""Measure, fit, re-design and hot-swap on a running suite (issue 16's closed-loop check).

The simulator runs the paper's perturbed plant ``perturb_seed = 4`` (its truth stays in
the simulator); the controller knows only the nominal quad. In lockstep, with separate
processes as users run them:

1. the nominal modal law on that plant is unstable: a 60 s bring-up with a kick trips;
2. a suite damped by the velocity law is measured by ``quad-measure`` with its own plan
   (six sequential multisine records, 64 s periods, 1 settle + 3 measured: 1536 s
   simulated), recorded to a bag; a period the in-process recorder loses samples of
   (it can lag behind a lockstep run on a loaded machine) is dropped by the estimator;
3. ``quad-ident fit`` fits the quad's fit parameters to the bag's FRF and writes the
   fitted suspension; ``quad-design bundle`` designs every law for it;
4. the new bundle is handed to the *running* damping node (``designs``), which accepts it
   because the fitted suspension was fitted from the node's own; the law is switched to
   modal, the top mass kicked in L, and the test mass's ringdown measured.

Everything judged is exact by construction or a verdict of the run (trip, exit codes,
the swap event) except two figures, each with its margin: the identified damped-mode
frequencies (offline, the same campaign's fit lands within 2e-6 of the true plant's on
the worst mode; 1 % and 0.2 % are asserted, the issue's targets; a 32 s period, coarser
than the 27 mHz gap of the closest modes, missed the lowest mode by 18 %) and the kicked test
mass's 1/e time, fitted to the decay of its L motion's 1 s running rms after a 0.1 N s
kick of the top mass (test-mass peak ~1e-4 m, 1 s rms ~180 times the ground motion's
floor before the kick). The re-tuned design's slowest closed-loop pole on this plant is
6.6 s; the fitted decay was 5.7 s in the ROS run here (the first crossing of 1/e, a
beating mixture of modes, moved between 8.8 and 10.7 s with the kick's phase offline and
is not used); 10 s is asserted, the issue's target. A 1e-2 N s kick's tail sank into the
ground motion (~1.4e-6 m rms at the test mass) and gave 16.4 s on one machine: the fit
now stops at three times that floor. The nominal design on this plant is unstable.
"""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from quad_msgs_tools.ros_testing import RosHarness, TopicLog, unique_domain_id

pytestmark = [pytest.mark.slow, pytest.mark.ros]
BIN = Path(sys.executable).parent
RATE = 256.0
SEED = 4          # a draw on which the nominal modal design is unstable (Re s = +0.46 /s)
NS = "/quad"
#: The ringdown's kick of the top mass in L [N s]: the default scenario's second kick
#: (bringup_plan.DEFAULT_KICKS), test-mass peak ~1e-4 m, so that its e^-3 tail stands
#: above the ~1.4e-6 m rms of the ground motion (a 1e-2 N s kick's did not).
KICK_NS = 0.1


def _run(cmd, env, timeout):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)


def _running_rms(x, n):
    return np.sqrt(np.convolve(x ** 2, np.ones(n) / n, mode="valid"))


def _one_over_e_s(t, x, t_kick):
    """1/e time [s] of the ringdown after ``t_kick``: -1 / slope of a straight-line fit
    to the log of the 1 s running rms of ``x`` (baseline removed), from its peak until it
    has fallen by e^3 or to three times the largest 1 s rms of the 15 s before the kick
    (the ground motion's floor), whichever comes first. A fit, not the first crossing of
    1/e: the crossing of a beating mixture of modes moved between 8.8 and 10.7 s with the
    kick's phase against the same law. The floor matters: with a 1e-2 N s kick (test-mass
    peak ~1e-5 m against the ~1.4e-6 m rms of the ground motion) the e^-3 level was under
    the floor, the fit ran into it and gave 16.4 s on one machine for a 6.6 s design."""
    n = int(RATE)
    pre = x[(t > t_kick - 15.0) & (t < t_kick)]
    assert pre.size > 2 * n, "no ground-motion record before the kick"
    sel = t >= t_kick
    tt, xx = t[sel], x[sel] - pre.mean()
    floor = float(_running_rms(pre - pre.mean(), n).max())
    rms = _running_rms(xx, n)
    tr = tt[n - 1:]
    k = int(np.argmax(rms))
    level = max(rms[k] * np.exp(-3.0), 3.0 * floor)
    assert rms[k] > 3.0 * floor * np.exp(2.0), \
        f"peak 1 s rms {rms[k]:.3g} stands less than e^2 above 3x the floor {floor:.3g}"
    below = np.flatnonzero(rms[k:] < level)
    j = k + (int(below[0]) if below.size else rms.size - k)
    assert j - k > 5 * n, f"only {(j - k) / RATE:.1f} s of ringdown to fit"
    slope = np.polyfit(tr[k:j], np.log(rms[k:j]), 1)[0]
    assert slope < 0, f"the response grows after the kick (slope {slope:.3g} /s)"
    return float(-1.0 / slope)


def test_measure_fit_retune_and_swap_damp_a_plant_the_nominal_modal_law_cannot(tmp_path):
    from quad_plant_sim import suspension as qsus
    dom = unique_domain_id(91)
    env = dict(os.environ, ROS_DOMAIN_ID=str(dom))
    sus = qsus.load()
    true = sus.model.perturbed(SEED)
    n_damped = sus.damped_modes()

    # 1. the nominal modal design on the perturbed plant trips: a kick seeds the growing
    # mode (Re s = +0.46 /s: the 1e-3 N s kick's ~1e-5 reaches the coil limit in ~20 s;
    # from the noise alone it took 40 s or more)
    run = _run([str(BIN / "quad-bringup"), "--perturb-seed", str(SEED), "--law", "modal",
                "--duration", "60", "--kick", "5:L:1e-3", "--switch-at", "none", "--no-bag",
                "--expect-trip", "--out", str(tmp_path / "nominal"), "--domain-id", str(dom),
                "--quiet"], env, 600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    s = json.loads((tmp_path / "nominal" / "summary.json").read_text())
    assert s["tripped"] and "TRIPPED" in s["states"], s["states"]

    # 2. the suite damped by the velocity law, measured
    suite = subprocess.Popen(
        [str(BIN / "quad-bringup"), "--perturb-seed", str(SEED), "--law", "velocity",
         "--duration", "100000", "--kick", "none", "--switch-at", "none", "--no-bag",
         "--out", str(tmp_path / "suite"), "--domain-id", str(dom), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        bag = tmp_path / "measurement"
        meas = _run([str(BIN / "quad-measure"), "--namespace", NS, "--use-sim-time",
                     "--bag", str(bag), "--json"], env, 2400)
        assert meas.returncode == 0, meas.stdout[-3000:] + meas.stderr[-3000:]
        m = json.loads(meas.stdout)
        assert m["ok"] and [r["dofs"] for r in m["records"]] == list("LTVRPY")
        assert all(r["state"] == "end" for r in m["records"])

        # 3. fit and bundle
        fitted = tmp_path / "fitted.yaml"
        fit = _run([str(BIN / "quad-ident"), "fit", str(bag), "--suspension", "quad_aligo.yaml",
                    "--out", str(fitted), "--json"], env, 600)
        assert fit.returncode == 0, fit.stderr[-3000:]
        fsus = qsus.load(fitted)
        assert fsus.fitted_from == sus.fingerprint(RATE)
        f_true = np.sort(true.frequencies_hz())[:n_damped]
        f_fit = np.sort(fsus.model.frequencies_hz())[:n_damped]
        err = np.abs(f_fit - f_true) / f_true
        assert err.max() < 1e-2 and np.median(err) < 2e-3, err
        bundle = tmp_path / "bundle"
        des = _run([str(BIN / "quad-design"), "bundle", "--suspension", str(fitted), "--out",
                    str(bundle), "--json"], env, 900)
        assert des.returncode == 0, des.stderr[-3000:]
        assert json.loads(des.stdout)["laws"]["modal"]["stable"]

        # 4. hot swap, modal, kick, ringdown
        with RosHarness(domain_id=dom, executor="events") as h:
            from rclpy.parameter import Parameter
            from rclpy.parameter_client import AsyncParameterClient
            from quad_msgs_tools.conventions import euler_channels
            node = h.node("retune_probe", namespace=NS)
            log = TopicLog(node, depth=100000).strings("events").strings(
                "supervisor/state", transient=False)
            names = euler_channels(true.stages)
            log.joint_states("truth", names)
            damping = AsyncParameterClient(node, "damping")
            sim = AsyncParameterClient(node, "sim")
            assert h.spin_until(lambda: damping.services_are_ready() and sim.services_are_ready(), 30)
            res = h.call(damping.set_parameters([Parameter("designs", value=str(bundle))]), 60)
            assert res.results[0].successful, res.results[0].reason
            assert h.spin_until(lambda: log.events("events", "bundle_swap"), 60), log.summary()
            (swap,) = log.events("events", "bundle_swap")
            assert swap["fitted"] and Path(swap["to"]) == bundle
            # the swap's fade (ramp_time_s of node time), then the law switch
            n0 = len(log.arrays["truth"])
            assert h.spin_until(lambda: len(log.arrays["truth"]) > n0 + 12 * RATE, 120)
            res = h.call(damping.set_parameters([Parameter("control_law", value="modal")]), 30)
            assert res.results[0].successful, res.results[0].reason
            n1 = len(log.arrays["truth"])
            assert h.spin_until(lambda: len(log.arrays["truth"]) > n1 + 20 * RATE, 120)
            res = h.call(sim.set_parameters([Parameter("kick", value=f"L:{KICK_NS:g}")]), 30)
            assert res.results[0].successful, res.results[0].reason
            assert h.spin_until(lambda: log.events("events", "kick"), 30), log.summary()
            n2 = len(log.arrays["truth"])
            assert h.spin_until(lambda: len(log.arrays["truth"]) > n2 + 60 * RATE, 240)
            x, stamps = log.array("truth")
            kick = log.events("events", "kick")[-1]
            t = stamps * 1e-9
            xl = x[:, names.index(f"{true.stages[-1]}.L")]
            np.savez(tmp_path / "ringdown.npz", t=t, x=xl, t_kick=float(kick["t"]))
            tau = _one_over_e_s(t, xl, float(kick["t"]))
            assert tau <= 10.0, tau
            states = [s for s in log.json["supervisor/state"] if isinstance(s, str)]
            assert "TRIPPED" not in states, states
    finally:
        suite.send_signal(signal.SIGINT)
        try:
            suite.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            suite.kill()
            suite.communicate()
