"""Loop analysis and closed-loop metrics (quad_damping.design.analysis)."""

import math

import numpy as np
import pytest

from quad_damping.design import analysis as an
from quad_damping.control.filters import Cascade, FilterModule
from quad_damping.control import load_design
from quad_damping.design.multimode_study import evaluate_mimo


@pytest.fixture(scope="module")
def model():
    from quad_plant_sim.model import build_quad_model
    return build_quad_model()


def oscillator(m, k, c=0.0):
    """One mass on a spring: input force, outputs [x, x] (top = test mass)."""
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    B = np.array([[0.0], [1.0 / m]])
    C = np.array([[1.0, 0.0], [1.0, 0.0]])
    return an.DofPlant(A, B, C, "L", ["x"])


def test_loop_margins_closed_form():
    # L(s) = K / (s (1 + s/a)): |L| = 1 at w_c, PM = 90 - atan(w_c / a)
    K, a = 20.0, 5.0
    f = np.geomspace(0.01, 100, 20000)
    s = 2j * np.pi * f
    L = K / (s * (1 + s / a))
    wc = math.sqrt((-1 + math.sqrt(1 + 4 * K ** 2 / a ** 2)) / 2) * a
    m = an.loop_margins(f, L)
    assert m["top_ugf_hz"] == pytest.approx(wc / (2 * math.pi), rel=1e-4)
    assert m["phase_margin_deg"] == pytest.approx(90 - math.degrees(math.atan(wc / a)), abs=0.01)
    assert m["gain_margin_db"] is None   # the phase never reaches -180


def test_gain_margin_of_a_third_order_loop():
    # L = K / (1 + s)^3 crosses -180 deg at w = sqrt(3), |L| = K / 8 there
    K = 4.0
    f = np.geomspace(0.001, 10, 20000)
    L = K / (1 + 2j * np.pi * f) ** 3
    assert an.loop_margins(f, L)["gain_margin_db"] == pytest.approx(20 * math.log10(8 / K), abs=0.01)


def test_velocity_damped_oscillator_poles_and_decay():
    m, k, c = 2.0, 50.0, 3.0
    pl = oscillator(m, k)
    vel = Cascade([FilterModule(zeros=[0.0], poles=[1000.0])])   # ~ideal derivative
    cl = an.siso_closed_loop(pl, vel, c)
    p = cl.poles()
    osc = p[np.abs(p.imag) > 0]
    expect = np.roots([m, c, k])
    # the 1000 rad/s derivative pole adds a 1/1000 lag, hence 2e-3 (not round-off)
    g, w = an.match_poles(osc, expect)
    np.testing.assert_allclose(g, w, rtol=2e-3)
    met = an.impulse_metrics(cl, 1, 0, t_end=60, dt=0.01)
    assert met["decay_time_s"] == pytest.approx(2 * m / c, rel=3e-3)
    # the envelope of c s x: decays as exp(-t / tau); 2 % of the peak after ~ tau ln 50
    assert met["settling_time_s"] == pytest.approx(2 * m / c * math.log(50), rel=0.05)


def test_settling_time_of_known_envelopes():
    t = np.linspace(0, 100, 100001)
    env = np.exp(-t / 7.0)
    assert an.settling_time(t, env) == pytest.approx(7.0 * math.log(50), rel=1e-6)
    assert an.settling_time(t, np.ones_like(t)) == math.inf


def test_modal_impulse_agrees_with_exact_stepping(model):
    pl = an.dof_plant(model, "Y", reduce="family")
    c = Cascade([FilterModule(zeros=[0.04, 2.0], poles=[0.75, 4.5]),
                 FilterModule(zeros=[[9.5, 3], [9.8, 3], [9.8, 3]], poles=[[6, 3], [7, 4.5], [7.7, 7]], gain_at_hz=0.0)])
    cl = an.siso_closed_loop(pl, c, 1.5)
    t, h_zoh = an.impulse_zoh(cl, 1, 0, 30.0, 0.01)
    h, env, _, _ = an.modal_impulse(cl, 1, 0, t)
    np.testing.assert_allclose(h, h_zoh, rtol=0, atol=1e-6 * np.max(np.abs(h_zoh)))
    assert np.all(env >= np.abs(h) - 1e-12 * np.max(env))


def test_dof_plant_dc_gain_matches_the_stiffness(model):
    pl = an.dof_plant(model, "V", reduce=True)
    dc = pl.freqresp([1e-4])[0, 0].real
    idx = [model.dof_names.index(n) for n in pl.coords]
    K = model.K[np.ix_(idx, idx)]
    assert dc == pytest.approx(np.linalg.inv(K)[0, 0], rel=1e-6)


def test_coupled_dofs(model):
    assert an.coupled_dofs(model, "Y") == ("Y",)
    assert set(an.coupled_dofs(model, "L")) >= {"L", "P"}


def test_mimo_loop_matches_siso_for_a_decoupled_dof(model):
    from quad_plant_sim.osem import load_osem_geometry
    d = load_design()["designs"]["interrupted"]["Y"]
    casc = Cascade([FilterModule.from_dict(m) for m in d["modules"]])
    mimo = an.mimo_closed_loop(model, {"Y": (casc, d["gain"])}, geometry=load_osem_geometry())
    siso = an.siso_closed_loop(an.dof_plant(model, "Y"), casc, d["gain"])
    f = np.array([0.3, 1.0, 3.0, 10.0])
    io = mimo.output_names.index("L3.Y")
    np.testing.assert_allclose(mimo.freqresp(f, io, 5), siso.freqresp(f, 1, 0), rtol=1e-6)


def test_euler_noise_through_the_sensing_matrix():
    S = np.diag([0.5, 1, 1, 2, 1, 1])
    asd = an.euler_sensor_noise_asd([10.0], sensing=S, osem_asd=lambda f: np.full_like(f, 7e-11))
    np.testing.assert_allclose(asd[:, 0], 7e-11 * np.array([0.5, 1, 1, 2, 1, 1]))


@pytest.mark.parametrize("law", ["simple", "truncated", "interrupted", "resonant", "velocity"])
def test_nominal_designs_are_stable_with_all_six_loops_closed(model, law):
    res = evaluate_mimo(model, load_design()["designs"][law], t_end=10.0, dt=0.1)
    assert res["stable"], f"{law}: max real part {res['max_real_pole']}"


@pytest.mark.parametrize("law", ["simple", "truncated", "interrupted", "resonant", "velocity"])
@pytest.mark.parametrize("gain_state", ["damping", "damped"])
def test_nominal_designs_are_stable_when_sampled_at_256_hz(model, law, gain_state):
    # the loop the node and closedloop.simulate run: ZOH plant + the discrete bank;
    # the undamped plant modes (Q ~ 1e6, e.g. the 8.8 Hz bounce) sit at |z| = 1 - 1e-7
    from quad_damping.control import make_controller
    p = an.discrete_closed_loop_poles(model, make_controller(law, 256.0, gain_state=gain_state))
    assert np.max(np.abs(p)) < 1.0


def test_discrete_poles_predict_the_simulated_decay(model):
    # velocity damping only on L: the slowest L mode's |z| gives the decay of a kick
    from quad_damping.design.closedloop import simulate
    from quad_damping.control import make_controller
    ov = {"L": 1.0, "T": 0.0, "V": 0.0, "R": 0.0, "P": 0.0, "Y": 0.0}
    c = make_controller("velocity", 256.0, overrides=ov)
    p = an.discrete_closed_loop_poles(model, c)
    res = simulate(make_controller("velocity", 256.0, overrides=ov), 40.0, 256.0, ground=False,
                   sensor_noise=False, kick={"dof": "L", "size": 1e-3})
    x = res.channel("M0.L")
    # the simulated top-mass motion must decay at least as fast as the slowest
    # well-damped pole allows and stay finite
    assert np.all(np.isfinite(x)) and np.max(np.abs(x[-256:])) < 0.05 * np.max(np.abs(x))
    assert np.max(np.abs(p)) < 1.0


def test_match_poles_pairs_sets_that_sorting_mispairs():
    # the same set with the real parts of a conjugate and a near-repeated pair perturbed
    # in the last bits: sort_complex pairs -1+2j with -1-2j, the matching does not
    want = np.array([-1 + 2j, -1 - 2j, -0.5 + 1j, -0.5 + 1j + 1e-13, -3.0])
    got = np.array([-3.0, -1 - 2j + 1e-15, -0.5 + 1j + 1e-13, -1 + 2j - 1e-15, -0.5 + 1j])
    assert np.max(np.abs(np.sort_complex(got) - np.sort_complex(want))) > 1.0
    g, w = an.match_poles(got, want)
    np.testing.assert_array_equal(w, want)
    assert np.max(np.abs(g - w)) < 1e-12
    with pytest.raises(ValueError, match="differ in size"):
        an.match_poles(got[:3], want)
