"""Issue 6 acceptance: ``quad-review`` of the bring-up agrees with the offline design study.

The run: ``quad-bringup`` (lockstep, single process, its own ROS domain) with the default
law, the default law switch and the default supervisor, in two cases that each change
as little as possible of the default scenario so that the kick's settling can be measured
at all and compared with one linear time-invariant closed loop:

* ``ground: false`` (a copy of ``config/suite_params.yaml`` with that one value changed).
  With the measured microseism on, the test mass moves 0.38 um rms (simple law, seed 0,
  10-40 s; it follows the suspension point almost 1:1 below the pendulum modes) and
  3e-8 to 2e-7 m rms over the review's 2 s baseline in our runs, while 2 % of the
  default 1e-3 N s kick's peak is 3.7e-8 m: the review rightly reports
  ``noise_limited``. OSEM sensor noise stays on (its test-mass motion is 2.4e-10 m rms,
  far below the threshold). The second test is the default scenario itself: every
  default parameter, ground motion included, with its second kick 100x harder (0.1 N s: 2 % of its peak is 16-120x
  the baseline motion; the hybrid law's largest coil force is then 0.036 N, inside the
  node's 0.1 N ``output_limit_n``, so the loop stays linear; the simple law would need
  0.71 N).
  The kick's part of the response is then the same as without ground motion (linear,
  checked offline to 1e-4 s), but the slow ground motion on top makes the lobes of
  |x - baseline| unequal, so another oscillation peak can be the last one above 2 %: the
  measured settling moves by about one oscillation half-period either way with the
  microseism's phase at the kick (offline, kick at 8 s: 23.15 s; this bring-up, kick at
  95 s: 26.82 s; design 24.74 s). Measured ratios 0.994 (ground off) and 1.084 (ground on).
* in both cases the kick (in L, as the default) comes after the default law switch
  (80 s -> hybrid) has been pre-rolled and cross-faded in (2 x ``ramp_time_s``), so the
  whole response sees one law in one gain state. With the
  default kick at 5 s that is impossible: 2-7 s is the engage pre-roll (no drive at all),
  7-12 s the cross-fade, and the simple law's L3.L settling time (128 s in the damping,
  141 s in the damped gain state) is longer than the whole stretch before the switch.

The review must find the kick, the law switch (event and ``/parameter_events``) and the
supervisor's state changes at their commanded times, and its 2 %-of-peak-envelope
settling time of L3.L after the kick must agree within 10 % with the continuous MIMO
closed loop (``quad_damping.design.analysis``) of the law and gain state active then, driven by
the same M0 force impulse (in both cases). ``test/test_ros_review_bringup.py`` covers
the default-time kick, a velocity switch, sample counts and latency of a noisy run; this
file does not repeat those.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_msgs_tools.paths import config_path
from quad_msgs_tools.ros_testing import unique_domain_id

BIN = Path(sys.executable).parent
FS = 256.0                   # Hz, the suite's default rate (config/suite_params.yaml)
KICK_DOF, KICK_SIZE = "L", 1e-3   # the default kick (quad_damping.nodes.bringup.DEFAULT_KICKS)
                                  #   [DOF, N s]
AFTER_FADE_S = 5.0           # s between the end of the switch's cross-fade and the kick
RUN_AFTER_KICK_S = 35.0      # s recorded after the kick (design settling ~25 s + 2 s quiet)
TOLERANCE = 0.10             # issue 6: settling within 10 % of the design study


# ---------------------------------------------------------------- design study helpers

def _plant_and_geometry():
    from quad_plant_sim.model import build_quad_model
    from quad_plant_sim.osem import load_osem_geometry
    return build_quad_model(), load_osem_geometry()


def _multimode_blocks(ctrl, dofs):
    """Block-diagonal continuous state space of a multi-mode law's channels ``dofs``.

    Returns ``(Ak, Bk, Ck, Dk)`` with ``x' = Ak x + Bk u``, ``y = Ck x + Dk u`` (u, y in
    the Euler basis, (6,)); the Euler force is ``-y`` (the laws' negative feedback).
    """
    from quad_damping.design.analysis import _controller_ss
    blocks = []
    for i, d in enumerate(DOFS):
        casc, g = ctrl.continuous(d)
        if d in dofs and casc is not None and g != 0:
            blocks.append((i, _controller_ss(casc, g)))
    nk = sum(b[1][0].shape[0] for b in blocks)
    Ak, Bk, Ck, Dk = np.zeros((nk, nk)), np.zeros((nk, 6)), np.zeros((6, nk)), np.zeros((6, 6))
    o = 0
    for i, (a, b, c, dd) in blocks:
        m = a.shape[0]
        Ak[o:o + m, o:o + m], Bk[o:o + m, i], Ck[i, o:o + m], Dk[i, i] = a, b[:, 0], c[0], dd[0, 0]
        o += m
    return Ak, Bk, Ck, Dk


def force_impulse_loop(law, gain_state, fs=FS):
    """Continuous closed loop of a registry law, input = M0 Euler force impulses.

    ``quad_damping.design.analysis.mimo_closed_loop`` takes sensor-noise inputs; a kick is a
    force on M0, so the input matrix is replaced by the plant's force columns (the
    controller states are not kicked). The hybrid law (modal L estimator fed the total
    applied Euler force + a multi-mode law for the other DOFs) has no continuous loop in
    ``analysis``; it is assembled here from ``ModalDesign.continuous_ss`` and the
    multi-mode cascades, the way ``HybridController.step`` combines them.

    Parameters
    ----------
    law : str
        Registry name (multi-mode laws, ``modal`` or ``hybrid``).
    gain_state : str
        Gain state of ``config/gain_states.yaml``.

    Returns
    -------
    quad_damping.design.analysis.ClosedLoop
        Inputs ``F.M0.L ... F.M0.Y`` [N, N m] (an impulse input is a unit N s kick),
        outputs every coordinate ``M0.L ... L3.Y`` [m, rad].
    """
    from quad_damping.design import analysis as an
    from quad_damping.control import make_controller
    from quad_damping.control.modal import HybridController, ModalController
    model, geo = _plant_and_geometry()
    ss = model.state_space(inputs=[f"M0.{d}" for d in DOFS], outputs=list(model.dof_names))
    Ap, Bp, Cp = ss.A, ss.B, ss.C
    ctrl = make_controller(law, fs, gain_state=gain_state)
    if isinstance(ctrl, (HybridController, ModalController)):
        modal = ctrl.modal if isinstance(ctrl, HybridController) else ctrl
        T = geo.euler_to_osem()
        s_eff = modal.sensing @ T            # OSEM readings T x_M0 -> controller's Euler input
        a_eff = T.T @ modal.actuation        # controller's Euler force -> wrench on M0
        E = s_eff @ Cp[[model.dof_names.index(f"M0.{d}") for d in DOFS]]
        Am, Be, Bu, Cm = modal.design.continuous_ss(modal.families)
        if isinstance(ctrl, HybridController):
            mask = ctrl._mask.astype(float)  # Euler DOFs taken from the modal part
            Ak, Bk, Ck, Dk = _multimode_blocks(ctrl.multimode,
                                               [d for d, m in zip(DOFS, mask) if not m])
        else:
            mask = np.ones(6)
            Ak, Bk, Ck, Dk = np.zeros((0, 0)), np.zeros((0, 6)), np.zeros((6, 0)), np.zeros((6, 6))
        # applied Euler force u = Fp xp + Fm xm + Fk xk (modal DOFs from the estimator,
        # the rest from the cascades); the estimator is told u
        Fm = (mask * modal.gains)[:, None] * Cm
        Fk, Fp = -Ck, -Dk @ E
        Bpa = Bp @ a_eff
        npl, nm, nk = Ap.shape[0], Am.shape[0], Ak.shape[0]
        A = np.block([[Ap + Bpa @ Fp, Bpa @ Fm, Bpa @ Fk],
                      [Be @ E + Bu @ Fp, Am + Bu @ Fm, Bu @ Fk],
                      [Bk @ E, np.zeros((nk, nm)), Ak]])
        nc = nm + nk
    else:
        cl = an.mimo_closed_loop(model, {d: ctrl.continuous(d) for d in DOFS}, geometry=geo)
        A, nc = cl.A, cl.A.shape[0] - Ap.shape[0]
    B = np.vstack([Bp, np.zeros((nc, 6))])
    C = np.hstack([Cp, np.zeros((Cp.shape[0], nc))])
    return an.ClosedLoop(A, B, C, [f"F.M0.{d}" for d in DOFS], list(model.dof_names))


def design_settling(law, gain_state, dof=KICK_DOF, t_end=300.0, dt=0.01):
    """Design-study settling of ``L3.<dof>`` after a unit M0.<dof> force impulse.

    ``quad_damping.design.analysis.envelope_metrics``: time after which the modal envelope
    stays below 2 % of the response peak.

    Returns
    -------
    dict
        ``settling_time_s`` [s], ``decay_time_s`` [s], ``peak_per_ns`` [m per N s],
        ``stable`` (bool), ``loop`` (the ClosedLoop).
    """
    from quad_damping.design import analysis as an
    cl = force_impulse_loop(law, gain_state)
    t = np.arange(0.0, t_end + dt / 2, dt)
    ts, tau, peak = an.envelope_metrics(cl, cl.output_names.index(f"L3.{dof}"),
                                        DOFS.index(dof), t)
    return {"settling_time_s": ts, "decay_time_s": tau, "peak_per_ns": peak,
            "stable": cl.stable(), "loop": cl}


# ------------------------------------------------------------- offline cross-checks

@pytest.mark.parametrize("law,gain_state", [("hybrid", "damped"), ("simple", "damping")])
def test_force_impulse_loop_matches_the_offline_closed_loop(law, gain_state):
    """The continuous force-input loop is the node's law: the discrete offline closed loop
    (``closedloop.simulate``: PlantSimulator + LawSwitcher, no disturbances) after a
    1e-3 N s kick follows it within 3 % of the peak (256 Hz sampling, one-sample modal
    prediction and bilinear filters make up the difference)."""
    from quad_damping.design import analysis as an
    from quad_damping.design.closedloop import simulate
    cl = force_impulse_loop(law, gain_state)
    assert cl.stable()
    dur = 30.0
    res = simulate(law, dur, FS, kick={"dof": KICK_DOF, "size": KICK_SIZE, "t_s": 0.0},
                   ground=False, sensor_noise=False, gain_state=gain_state, ramp_time_s=0.0)
    x = res.channel(f"L3.{KICK_DOF}")
    ref = KICK_SIZE * an.modal_impulse(cl, cl.output_names.index(f"L3.{KICK_DOF}"),
                                       DOFS.index(KICK_DOF), res.t)[0]
    peak = np.max(np.abs(ref))
    err = np.max(np.abs(x - ref)) / peak
    print(f"{law}/{gain_state}: peak {peak:.3e} m, max deviation {err:.4f} of the peak")
    assert peak > 1e-7 and err < 0.03, err
    # and the loop can tell laws apart: the wrong gain state's loop deviates measurably
    other = force_impulse_loop(law, "damping" if gain_state == "damped" else "damped")
    ref2 = KICK_SIZE * an.modal_impulse(other, other.output_names.index(f"L3.{KICK_DOF}"),
                                        DOFS.index(KICK_DOF), res.t)[0]
    assert np.max(np.abs(x - ref2)) / peak > 2 * err


def test_force_impulse_loop_rejects_an_unknown_law():
    from quad_damping.control import ControllerError
    with pytest.raises(ControllerError, match="valid"):
        force_impulse_loop("fastest", "damping")


# ------------------------------------------------------------------ the ROS acceptance

def _params(tmp_path, ground):
    """The default parameter file, with the suspension-point motion off unless ``ground``."""
    src = config_path("suite_params.yaml")
    with open(src) as f:
        data = yaml.safe_load(f)
    sections = {k.split("/")[-1]: v["ros__parameters"] for k, v in data.items()}
    assert sections["sim"]["ground"] is True, "the default has ground motion on"
    if ground:
        return src, sections
    sections["sim"]["ground"] = False
    dst = tmp_path / "suite_params_ground_off.yaml"
    with open(dst, "w") as f:
        yaml.safe_dump(data, f, sort_keys=False)
    return dst, sections


#: (ground motion on, kick size [N s]); see the module docstring
#: (the ground-on, 0.1 N s case is the default scenario itself: see
#: test_review_of_the_default_scenario_agrees_with_the_design_study)
CASES = {"ground_off": (False, 1e-3)}


@pytest.mark.slow
@pytest.mark.ros
@pytest.mark.parametrize("case", list(CASES))
def test_review_of_the_bringup_agrees_with_the_design_study(tmp_path, case):
    from quad_damping.nodes.bringup_plan import DEFAULT_SWITCHES
    from quad_msgs_tools.review import load_review_config, review_bag
    from quad_plant_sim.scenario import parse_switch

    ground, size = CASES[case]
    params, P = _params(tmp_path, ground)
    sim, damping, sup = P["sim"], P["damping"], P["supervisor"]
    assert float(sim["sample_rate_hz"]) == FS
    dt = 1.0 / FS
    ramp = float(damping["ramp_time_s"])
    switches = sorted(parse_switch(s) for s in DEFAULT_SWITCHES)
    t_sw, law_after = switches[-1]
    # the kick comes once the last switch's pre-roll and cross-fade (one ramp each) are over
    t_kick = round((t_sw + 2 * ramp + AFTER_FADE_S) * FS) / FS
    duration = t_kick + RUN_AFTER_KICK_S
    out = tmp_path / "run"
    dom = unique_domain_id()
    run = subprocess.run(
        [str(BIN / "quad-bringup"), "--duration", str(duration), "--rate", str(FS),
         "--kick", f"{t_kick!r}:{KICK_DOF}:{size!r}", "--params", str(params),
         "--out", str(out), "--domain-id", str(dom), "--single-process", "--quiet"],
        capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    with open(out / "summary.json") as f:
        summary = json.load(f)
    law_before = summary["law"]
    assert law_before == damping["control_law"]          # the default law
    assert [(s["t"], s["law"]) for s in summary["switches"]] == switches  # the default switch
    res, _ = review_bag(out / "bag")
    assert not [p for p in res["problems"] if not p.startswith("missing topics")], res["problems"]

    # -- the kick: at its sample, as commanded
    assert [(k["t"], k["dof"], k["size"], k["kind"]) for k in res["kicks"]] == \
        [(pytest.approx(t_kick, abs=1e-9), KICK_DOF, size, "impulse")]

    # -- the law switch: the damping node's schedule applies it at the first sample at or
    # after the commanded time, and bring-up reports that sample; on /parameter_events too
    # (stamped with the damping node's clock, which follows /clock every clock_period_s)
    (sw,) = res["law_switches"]
    (applied,) = summary["law_switches"]
    clock = float(sim["clock_period_s"])
    assert (sw["from"], sw["to"]) == (law_before, law_after)
    assert t_sw <= sw["t"] < t_sw + dt and applied["t_applied"] == sw["t"], (sw, applied)
    pc = [p for p in res["parameter_changes"] if p["name"] == "control_law"]
    assert len(pc) == 1 and pc[0]["value"] == law_after
    assert abs(pc[0]["t"] - sw["t"]) <= clock + 2 * dt, (pc, sw)

    # -- the states: SAFE from the start, DAMPING at engage_after_s (the supervisor decides
    # every evaluate_period_s), DAMPED once the OSEM BLRMS was below settle_rms_m for
    # settle_hold_s; the damping node carried out each command (damping_enabled,
    # gain_state) at the state change's sample
    states = res["states"]
    assert [s["state"] for s in states] == ["SAFE", "DAMPING", "DAMPED"], states
    assert all(a["t_end"] == pytest.approx(b["t"]) for a, b in zip(states, states[1:]))
    assert states[0]["t"] <= dt
    ev_period = float(sup["evaluate_period_s"])
    engage = float(sup["engage_after_s"])
    t_damping, t_damped = states[1]["t"], states[2]["t"]
    assert engage - dt <= t_damping <= engage + ev_period + dt, states
    hold = float(sup["settle_hold_s"])
    assert t_damped >= t_damping + hold - dt, states
    if not ground:   # nothing to damp: below the level from the engage on
        assert t_damped <= t_damping + hold + float(sup["rms_time_s"]) + ev_period, states
    events = res["events"]
    (en,) = [e for e in events if e["type"] == "damping_enabled" and e["value"] is True]
    (gs,) = [e for e in events if e["type"] == "gain_state"]
    assert t_damping - dt <= en["t"] <= t_damping + ev_period, (en, t_damping)
    assert gs["to"] == sup["damped_gain_state"]
    assert t_damped - dt <= gs["t"] <= t_damped + ev_period, (gs, t_damped)
    # the premise of the comparison: no ramp of any kind is running at the kick
    assert gs["t"] + ramp < t_kick and sw["t"] + 2 * ramp < t_kick
    assert summary["supervisor"]["n_trips"] == 0

    # -- settling after the kick vs the design study of the loop active then
    (st,) = res["settling"]
    assert st["t"] == pytest.approx(t_kick) and st["primary"] == f"L3.{KICK_DOF}"
    ch = st["channels"][st["primary"]]
    design = design_settling(law_after, gs["to"])
    assert design["stable"] and math.isfinite(design["settling_time_s"])
    t_design = design["settling_time_s"]
    t_review = ch["t_2pct_envelope"]
    min_quiet = float(load_review_config()["settling"]["min_quiet_s"])
    print(f"\n[{case}] law {law_after}, gain state {gs['to']}, kick {size:g} N s in "
          f"{KICK_DOF} at {t_kick:g} s, wall {summary['wall_time_s']:.1f} s\n"
          f"  quad-review: 2 % envelope settling {t_review} s "
          f"(settled {ch['t_2pct_envelope_settled']}; last 2 % crossing {ch['t_2pct']} s), "
          f"peak {ch['peak']:.4e} m, noise rms {ch['noise_rms']:.2e} m\n"
          f"  design study (continuous MIMO, M0 force impulse): {t_design:.3f} s, "
          f"peak {design['peak_per_ns'] * size:.4e} m\n"
          f"  ratio review / design = {t_review / t_design if t_review else float('nan'):.4f}")
    assert st["window_s"] >= t_design + min_quiet, "the run ends too early to settle"
    assert not ch["noise_limited"], ch
    assert ch["t_2pct_envelope_settled"], ch
    assert abs(t_review / t_design - 1.0) <= TOLERANCE, (t_review, t_design)
    # the same input: the kick's peak at the test mass is the design loop's
    assert ch["peak"] == pytest.approx(design["peak_per_ns"] * size, rel=0.05)


@pytest.mark.slow
@pytest.mark.ros
def test_review_of_the_default_scenario_agrees_with_the_design_study(tmp_path):
    """The default bring-up scenario, unchanged (only the process layout is one process,
    which lockstep makes bit-identical): quad-review finds both default kicks, the law
    switch and the states at their commanded times, and the settling of the post-switch
    kick (the one large enough to stand above the ground motion) agrees with the design
    study of the law and gain state active then within 10 %."""
    from quad_damping.nodes.bringup_plan import DEFAULT_KICKS, DEFAULT_SWITCHES
    from quad_msgs_tools.review import review_bag
    from quad_plant_sim.scenario import parse_switch

    P = yaml.safe_load(open(config_path("suite_params.yaml")))
    P = {k.split("/")[-1]: v["ros__parameters"] for k, v in P.items()}
    clock, ev_period = float(P["sim"]["clock_period_s"]), float(P["supervisor"]["evaluate_period_s"])
    dt = 1.0 / float(P["sim"]["sample_rate_hz"])
    ramp = float(P["damping"]["ramp_time_s"])
    out = tmp_path / "run"
    dom = unique_domain_id()
    run = subprocess.run([str(BIN / "quad-bringup"), "--out", str(out), "--domain-id", str(dom),
                          "--single-process", "--quiet"], capture_output=True, text=True,
                         timeout=900)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    res, _ = review_bag(out / "bag")

    kicks = [k.split(":") for k in DEFAULT_KICKS]
    assert [(k["t"], k["dof"], k["size"]) for k in res["kicks"]] == \
        [(float(t), d, float(z)) for t, d, z in kicks]
    (t_sw, law_after), = [parse_switch(s) for s in DEFAULT_SWITCHES]
    (sw,) = res["law_switches"]
    assert sw["to"] == law_after and t_sw - dt <= sw["t"] <= t_sw + 0.5, sw
    states = res["states"]
    assert [s["state"] for s in states] == ["SAFE", "DAMPING", "DAMPED"], states
    engage = float(P["supervisor"]["engage_after_s"])
    assert engage - dt <= states[1]["t"] <= engage + ev_period + dt, states
    assert summary["supervisor"]["n_trips"] == 0

    # the kick after the switch's pre-roll and cross-fade sees one law in one gain state
    (gs,) = [e for e in res["events"] if e["type"] == "gain_state"]
    late = [s for s in res["settling"] if s["t"] > sw["t"] + 2 * ramp]
    assert len(late) == 1 and gs["t"] + ramp < late[0]["t"]
    ch = late[0]["channels"]["L3.L"]
    design = design_settling(law_after, gs["to"])
    ratio = ch["t_2pct_envelope"] / design["settling_time_s"]
    print(f"\n[default] review {ch['t_2pct_envelope']:.3f} s, design "
          f"{design['settling_time_s']:.3f} s, ratio {ratio:.4f}")
    assert not ch["noise_limited"] and ch["t_2pct_envelope_settled"], ch
    assert abs(ratio - 1.0) <= TOLERANCE, (ch["t_2pct_envelope"], design["settling_time_s"])
    # the first, small kick is under the ground motion: the review says so rather than
    # reporting a number
    assert res["settling"][0]["channels"]["L3.L"]["noise_limited"]
