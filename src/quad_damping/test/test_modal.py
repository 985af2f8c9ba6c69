"""Tests of quad_damping.control.modal: Eq. (7), modal decomposition, families, estimator, controllers."""

import copy
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.signal

from quad_msgs_tools.conventions import DOFS, euler_channels
from quad_damping.control import modal
from quad_damping.design import modal_study as ms

warnings.filterwarnings("ignore", category=scipy.signal.BadCoefficients)

G = 9.81


def chain_model(n_stages=4, couple_lp=0.0):
    """Independent spring-mass chains per Euler DOF kind (closed form M and K).

    Masses, inertias and wire lengths are the public quad values; L and T are pendulum
    chains (``k_i = g * mass below / l_i``, T with 5 % longer wires so the two do not
    share frequencies), V blades, R/P/Y arbitrary torsion springs. ``couple_lp`` adds an
    L-P stiffness coupling on every stage.
    """
    stages = ("M0", "L1", "L2", "L3")[:n_stages]
    m = np.array([22.11, 22.011, 39.6, 39.6])[:n_stages]
    inertia = {"R": np.array([0.4558, 0.5174, 0.5722, 0.5722])[:n_stages],
               "P": np.array([0.0712, 0.0598, 0.4181, 0.4181])[:n_stages],
               "Y": np.array([0.4547, 0.5205, 0.4181, 0.4181])[:n_stages]}
    length = np.array([0.445, 0.3085, 0.341, 0.600])[:n_stages]
    below = np.cumsum(m[::-1])[::-1]
    springs = {"L": G * below / length, "T": G * below / (1.05 * length),
               "V": below * (2 * np.pi * np.array([1.2, 2.5, 3.9, 7.0])[:n_stages]) ** 2 / 2,
               "R": 60.0 * below / below[0] * np.array([1.0, 1.3, 1.7, 2.2])[:n_stages],
               "P": 2.0 * below / below[0] * np.array([1.0, 1.3, 1.7, 2.2])[:n_stages],
               "Y": 3.0 * below / below[0] * np.array([1.0, 1.3, 1.7, 2.2])[:n_stages]}
    n = 6 * n_stages
    names = euler_channels(stages)
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    for d in DOFS:
        idx = [names.index(f"{s}.{d}") for s in stages]
        mass = m if d in ("L", "T", "V") else inertia[d]
        k = springs[d]
        Kc = np.diag(k + np.r_[k[1:], 0.0]) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
        M[np.ix_(idx, idx)] = np.diag(mass)
        K[np.ix_(idx, idx)] = Kc
    for s in stages if couple_lp else ():
        i, j = names.index(f"{s}.L"), names.index(f"{s}.P")
        K[i, j] = K[j, i] = couple_lp
    return SimpleNamespace(M=M, K=K, C=np.zeros((n, n)), G=np.zeros((n, 6)), dof_names=names)


@pytest.fixture(scope="module")
def quad():
    from quad_plant_sim.model import build_quad_model
    return build_quad_model()


@pytest.fixture(scope="module")
def cfg():
    return modal.load_modal_config()


@pytest.fixture(scope="module")
def design(quad, cfg):
    return modal.design_modal(quad, cfg)


# ---------------------------------------------------------------- Eq. (7) filter
def test_eq7_coefficients_of_the_1hz_filter():
    b, a = modal.damping_filter_tf(1.0, k=1.0)
    # Eq. (7): k s (s^2 + 6.283 s + 3948) / ((s^2 + 5.455 s + 246.7)(s^2 + 62.83 s + 3948))
    np.testing.assert_allclose(b, [1.0, 6.283, 3948.0, 0.0], rtol=2e-4, atol=1e-9)
    np.testing.assert_allclose(a, np.polymul([1, 5.455, 246.7], [1, 62.83, 3948]), rtol=2e-4)


def test_filter_gain_is_the_papers_k_and_shape_shifts():
    b, a = modal.damping_filter_tf(1.0, k=7.5)
    assert b[0] == pytest.approx(7.5)
    z, p, _ = modal.damping_filter_zpk(2.0)
    wl = 2 * np.pi * 5.0                      # 2.5 x 2 Hz
    lp = p[np.argmin(np.abs(np.abs(p) - wl))]
    assert abs(lp) == pytest.approx(wl)
    assert np.degrees(np.arcsin(-lp.real / abs(lp))) == pytest.approx(10.0)
    notch_z = z[np.abs(z) > 0]
    assert np.all(np.isclose(np.abs(notch_z), 2 * np.pi * 10.0))   # notch stays at 10 Hz
    assert np.degrees(np.arcsin(-notch_z[0].real / abs(notch_z[0]))) == pytest.approx(2.866, abs=5e-3)
    # the 20 degrees of the text is available as an option
    _, p20, _ = modal.damping_filter_zpk(1.0, lp_angle_deg=20.0)
    lp20 = np.real(np.poly(p20[:2]))            # the low-pass pair comes first
    assert lp20[1] == pytest.approx(2 * 2 * np.pi * 2.5 * np.sin(np.radians(20)))
    assert lp20[2] == pytest.approx((2 * np.pi * 2.5) ** 2)


@pytest.mark.parametrize("kw", [dict(f_mode=0.0), dict(f_mode=-1.0), dict(f_mode=np.nan),
                                dict(f_mode=1.0, lp_angle_deg=95.0),
                                dict(f_mode=1.0, notch_depth=0.5), dict(f_mode=1.0, k=np.inf)])
def test_filter_rejects_bad_parameters(kw):
    with pytest.raises(ValueError):
        modal.damping_filter_module(**kw)


def test_mode_gain_gives_the_target_damping():
    f0, mm, eff = 0.7, 3.0, 0.4
    w0 = 2 * np.pi * f0
    for zeta in (0.02, 0.1, 0.2):
        k = modal.mode_gain_for_damping(f0, mm, mm * w0 ** 2, eff, zeta)
        b, a = modal.damping_filter_tf(f0, k)
        r = np.roots(np.polyadd(np.polymul([mm, 0.0, mm * w0 ** 2], a), eff * b))
        r = r[r.imag > 0]
        s = r[np.argmin(np.abs(np.abs(r) - w0))]
        assert -s.real / abs(s) == pytest.approx(zeta, rel=1e-6)
        assert np.all(np.roots(np.polyadd(np.polymul([mm, 0, mm * w0 ** 2], a), eff * b)).real < 0)
    with pytest.raises(ValueError, match="damping ratio"):
        modal.mode_gain_for_damping(f0, mm, mm * w0 ** 2, eff, 0.9)
    with pytest.raises(ValueError, match="efficiency"):
        modal.mode_gain_for_damping(f0, mm, mm * w0 ** 2, 0.0, 0.1)


# ---------------------------------------------------------------- decomposition
@pytest.mark.parametrize("which", ["chain", "quad"])
def test_modal_matrices_are_diagonal(which, quad):
    model = chain_model(couple_lp=0.3) if which == "chain" else quad
    d = modal.modal_decomposition(model.M, model.K, model.dof_names, model.C)
    Mm = d.Phi.T @ model.M @ d.Phi
    Km = d.Phi.T @ model.K @ d.Phi
    for X in (Mm, Km):
        off = X - np.diag(np.diag(X))
        assert np.max(np.abs(off)) <= 1e-10 * np.max(np.abs(np.diag(X)))
    np.testing.assert_allclose(np.diag(Mm), d.modal_mass, rtol=1e-12)
    np.testing.assert_allclose(np.sqrt(d.modal_stiffness / d.modal_mass) / (2 * np.pi),
                               d.frequencies_hz, rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(d.Phi, axis=0), 1.0, rtol=1e-12)
    # q = Phi^-1 x and P = (Phi^-1)^T Pm are consistent with x = Phi q, Pm = Phi^T P
    q = np.random.default_rng(0).normal(size=d.n)
    np.testing.assert_allclose(d.to_modal(d.Phi @ q), q, atol=1e-9)
    np.testing.assert_allclose(d.Phi.T @ d.modal_to_forces(q), q, atol=1e-9)
    if which == "quad":
        np.testing.assert_allclose(d.frequencies_hz, quad.frequencies_hz(), rtol=1e-8)


def test_chain_frequencies_match_closed_form_two_stage():
    # two-stage L chain alone: omega^2 are the eigenvalues of the 2 x 2 M^-1 K
    model = chain_model(n_stages=2)
    d = modal.modal_decomposition(model.M, model.K, model.dof_names)
    m1, m2 = 22.11, 22.011
    k1, k2 = G * (m1 + m2) / 0.445, G * m2 / 0.3085
    a = np.array([[(k1 + k2) / m1, -k2 / m1], [-k2 / m2, k2 / m2]])
    w2 = np.sort(np.linalg.eigvals(a).real)
    got = [f for f, share in zip(d.frequencies_hz, d.participation()) if share[0] > 0.99]
    np.testing.assert_allclose(np.sort(got), np.sqrt(w2) / (2 * np.pi), rtol=1e-10)


def test_decomposition_rejects_bad_input():
    m = chain_model()
    with pytest.raises(ValueError, match="must both be"):
        modal.modal_decomposition(m.M[:-1, :-1], m.K, m.dof_names)
    with pytest.raises(ValueError, match="positive definite"):
        modal.modal_decomposition(-m.M, m.K, m.dof_names)
    with pytest.raises(ValueError, match="non-oscillatory"):
        modal.modal_decomposition(m.M, -m.K, m.dof_names)
    with pytest.raises(ValueError, match="finite"):
        bad = m.K.copy()
        bad[0, 0] = np.nan
        modal.modal_decomposition(m.M, bad, m.dof_names)
    with pytest.raises(ValueError, match="all six DOFs"):
        names = [("M0.X" if n == "M0.Y" else n) for n in m.dof_names]
        modal.modal_decomposition(m.M, m.K, names)


# ---------------------------------------------------------------- families
def test_coupling_groups_from_symmetry(quad):
    c = chain_model()
    assert modal.dof_coupling_groups(c.M, c.K, c.dof_names) == [(d,) for d in DOFS]
    c = chain_model(couple_lp=0.5)
    assert ("L", "P") in modal.dof_coupling_groups(c.M, c.K, c.dof_names)
    # the quad config has a small pitch-roll product of inertia, which joins L/P and T/R
    groups = modal.dof_coupling_groups(quad.M, quad.K, quad.dof_names)
    assert ("V",) in groups and ("Y",) in groups
    assert sorted(sum(groups, ())) == sorted(DOFS)


def test_quad_families_damp_22_modes(quad, cfg):
    d = modal.modal_decomposition(quad.M, quad.K, quad.dof_names, quad.C)
    grouping = {k: v["dofs"] for k, v in cfg["families"].items()}
    fam = modal.find_families(d, grouping, n_undamped=2)
    allm = np.sort(np.concatenate(list(fam.values())))
    assert allm.size == 22
    np.testing.assert_array_equal(allm, np.arange(22))       # the two highest are left out
    f = d.frequencies_hz
    np.testing.assert_allclose(f[fam["L"]], [0.4398, 0.9848, 1.9781, 3.3892], atol=2e-3)
    np.testing.assert_allclose(f[fam["Y"]], [0.5903, 1.3357, 2.3834, 3.0133], atol=2e-3)
    np.testing.assert_allclose(f[fam["V"]], [0.6712, 2.5072, 4.2331], atol=2e-3)
    assert fam["TRP"].size == 11
    # every family mode is dominated by its family's DOF kinds
    share = d.participation()
    for name, idx in fam.items():
        cols = [DOFS.index(k) for k in grouping[name]]
        assert np.all(share[np.ix_(idx, cols)].sum(axis=1) > 0.5)


def test_triple_suspension_works():
    m = chain_model(n_stages=3)
    d = modal.modal_decomposition(m.M, m.K, m.dof_names)
    fam = modal.find_families(d, {"L": ["L"], "V": ["V"], "Y": ["Y"], "TRP": ["T", "R", "P"]})
    assert sum(v.size for v in fam.values()) == 16
    assert len(fam["L"]) == 3 and len(fam["Y"]) == 3 and len(fam["V"]) >= 1
    # this toy's two highest modes are V modes at 3.2 and 5.6 Hz, close to the damped
    # band (the quad's are at 8.8 and 12.5 Hz); without structural loss they are only
    # marginally stable, so the closed-loop check damps all 18
    cfg = dict(modal.load_modal_config(), n_undamped=0)
    des = modal.design_modal(m, cfg)
    assert des.damped_modes.size == 18
    A, B, C = des.closed_controller_ss()
    cl = ms.closed_loop(ms.plant_ss(m), (A, B, C))
    assert np.max(np.linalg.eigvals(cl["A"]).real) < 0


@pytest.mark.parametrize("grouping,match", [
    ({"A": ["L", "T"], "B": ["T", "V", "R", "P", "Y"]}, "both families"),
    ({"A": ["L", "T", "V", "R", "P"]}, "belong to no family"),
    ({"A": ["L", "T", "V", "R", "P", "Y", "X"]}, "unknown DOF kind"),
])
def test_find_families_rejects_bad_grouping(grouping, match):
    m = chain_model()
    d = modal.modal_decomposition(m.M, m.K, m.dof_names)
    with pytest.raises(ValueError, match=match):
        modal.find_families(d, grouping)


# ---------------------------------------------------------------- estimator
def test_estimator_gain_scalar_closed_form():
    # dual scalar CARE: 2 a p - p^2 c^2 / r + q = 0  ->  p = r (a + sqrt(a^2 + c^2 q / r)) / c^2
    a, c, q, r = -0.3, 2.0, 5.0, 0.7
    L = modal.design_estimator_gain([[a]], [[c]], [[q]], r)
    p = r * (a + np.sqrt(a * a + c * c * q / r)) / c ** 2
    assert L[0, 0] == pytest.approx(p * c / r, rel=1e-10)
    assert a - L[0, 0] * c == pytest.approx(-np.sqrt(a * a + c * c * q / r), rel=1e-10)


def test_estimator_gain_matches_python_control_lqe():
    control = pytest.importorskip("control")
    rng = np.random.default_rng(4)
    A = np.array([[0, 1, 0, 0], [-4, -0.01, 0, 0], [0, 0, 0, 1], [0, 0, -30, -0.02]])
    C = rng.normal(size=(2, 4))
    Q = np.diag([1 / 4, 1 / 4, 1 / 30, 1 / 30])
    R = np.array([0.02, 0.3])
    L = modal.design_estimator_gain(A, C, Q, R)
    L2, _, _ = control.lqe(A, np.eye(4), C, Q, np.diag(R))
    np.testing.assert_allclose(L, L2, rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("R", [0.0, -1.0, np.nan, [1.0, 2.0], np.ones((3, 3))])
def test_estimator_gain_rejects_bad_R(R):
    with pytest.raises(ValueError):
        modal.design_estimator_gain(np.array([[0, 1], [-1, 0]]), np.array([[1, 0]]), np.eye(2), R)


def _discrete_closed_loop(quad, design, fs):
    """Plant (exact ZOH) and the node's discrete controller: z-domain closed loop."""
    p = ms.plant_ss(quad)
    n = p["A"].shape[0]
    Ad, Bd = modal._zoh(p["A"], p["B_top"], 1.0 / fs)
    Ac, Be, Bu, Cc = design.discrete_ss(fs)
    Ctop = p["C_pos"][p["top"]]
    # x_p[k+1] = Ad x_p + Bd u[k]; x_c[k+1] = Ac x_c + Be e[k] + Bu u[k]; u = Cc x_c; e = Ctop x_p
    A = np.block([[Ad, Bd @ Cc], [Be @ Ctop, Ac + Bu @ Cc]])
    return A, n


def test_nominal_design_is_stable_continuous_and_discrete(quad, design):
    A, B, C = design.closed_controller_ss()
    cl = ms.closed_loop(ms.plant_ss(quad), (A, B, C))
    ev = np.linalg.eigvals(cl["A"])
    assert ev.real.max() < 0
    for fs in (256.0, 2048.0):
        Az, _ = _discrete_closed_loop(quad, design, fs)
        zd = np.linalg.eigvals(Az)
        assert np.abs(zd).max() < 1.0
    # the slowest damped closed-loop pole of the continuous and 2048 Hz loops agree
    zc = np.log(zd.astype(complex)) * 2048.0
    slow = lambda e: np.sort(-e.real[(np.abs(e.imag) > 2) & (np.abs(e.imag) < 25)])[:40]
    assert np.all(slow(ev) > 0)
    np.testing.assert_allclose(np.sort(slow(zc))[30], np.sort(slow(ev))[30], rtol=0.05)


def test_estimator_converges_on_the_nominal_plant(quad, design):
    fs = 256.0
    ctrl = modal.ModalController(design, fs, np.eye(6), np.eye(6))
    p = ms.plant_ss(quad)
    d = design.decomp
    Ad, Bd = modal._zoh(p["A"], p["B_top"], 1.0 / fs)
    rng = np.random.default_rng(1)
    q0 = np.zeros(d.n)
    q0[design.damped_modes] = rng.normal(size=design.damped_modes.size) * 1e-6
    x = np.concatenate([d.Phi @ q0, np.zeros(d.n)])
    errs = []
    for k in range(int(40 * fs)):
        est = ctrl.estimates()
        q = d.to_modal(x[: d.n])
        err = np.concatenate([est[f][0] - q[design.families[f].modes] for f in est])
        errs.append(np.linalg.norm(err))
        # OSEM = Euler here (identity sensing/actuation)
        u = ctrl.step(x[p["top"]])
        x = Ad @ x + Bd @ ctrl.euler_output
    errs = np.array(errs)
    assert errs[0] > 0.5 * np.linalg.norm(q0)            # the estimator starts ignorant
    assert errs[-int(fs):].max() < 2e-3 * errs[0]        # and has converged after 40 s


# ---------------------------------------------------------------- run-time controller
def test_step_and_block_give_the_same_numbers(design):
    rng = np.random.default_rng(2)
    Y = rng.normal(size=(300, 6)) * 1e-6
    a = modal.ModalController(design, 512.0, np.eye(6), np.eye(6), gains=[1, 2, 1, 1, 0.5, 1])
    b = modal.ModalController(design, 512.0, np.eye(6), np.eye(6), gains=[1, 2, 1, 1, 0.5, 1])
    U1 = np.array([a.step(y) for y in Y])
    U2 = np.vstack([b.block(Y[:117]), b.block(Y[117:])])
    assert np.array_equal(U1, U2)
    np.testing.assert_array_equal(a.euler_output, b.euler_output)
    a.reset()
    assert np.all(a.euler_output == 0) and np.all(a.step(Y[0]) == 0)   # strictly causal


def test_controller_rejects_bad_input_and_keeps_state(design):
    S = np.eye(6)
    S[0, 1] = 0.5                       # Euler L uses OSEMs 0 and 1
    c = modal.ModalController(design, 256.0, S, np.eye(6))
    c.step(np.full(6, 1e-6))
    u_last = c.step(np.full(6, 2e-6))
    before = c._x.copy()
    # a non-finite reading: drive held, state frozen, the channels using it flagged
    y = np.full(6, 1e-6)
    y[1] = np.nan
    np.testing.assert_array_equal(c.step(y), u_last)
    np.testing.assert_array_equal(c._x, before)
    assert c.faults.tolist() == [True, True, False, False, False, False]
    for bad in (np.zeros(5), np.zeros((2, 6))):
        with pytest.raises(ValueError, match="6 OSEM"):
            c.step(bad)
    with pytest.raises(ValueError):
        c.block(np.zeros((3, 5)))
    np.testing.assert_array_equal(c._x, before)
    c.step(np.full(6, 1e-6))
    assert not c.faults.any()
    with pytest.raises(ValueError, match="6 finite"):
        c.set_gains([1, 2, 3])
    with pytest.raises(ValueError, match="unknown DOFs"):
        c.set_gains({"X": 1.0})
    with pytest.raises(ValueError, match="ramp time"):
        c.set_gains([1] * 6, ramp_time_s=-1.0)
    with pytest.raises(ValueError, match="sample rate"):
        design.discrete_ss(0.0)
    with pytest.raises(ValueError, match="output limit"):
        modal.ModalController(design, 256.0, S, np.eye(6), output_limit_n=0.0)
    with pytest.raises(ValueError, match="unknown families"):
        modal.ModalController(design, 256.0, S, np.eye(6), families=["Q"])


def test_gain_ramp_is_linear_and_reaches_the_target(design):
    c = modal.ModalController(design, 100.0, np.eye(6), np.eye(6), ramp_time_s=0.5)
    c.set_gains([2.0, 1, 1, 1, 1, 0.0])
    assert c.ramping
    seen = []
    for _ in range(60):
        c.step(np.full(6, 1e-7))
        seen.append(c.applied_gains[[0, 5]])
    seen = np.array(seen)
    np.testing.assert_allclose(np.diff(seen[:49, 0]), 1.0 / 50, rtol=1e-9)
    np.testing.assert_allclose(seen[-1], [2.0, 0.0])
    assert not c.ramping


def test_output_limit_clips_and_feeds_back_the_applied_force(design):
    A = np.diag([1.0, 2.0, 1.0, 1.0, 1.0, 1.0])
    c = modal.ModalController(design, 256.0, np.eye(6), A, output_limit_n=1e-3)
    free = modal.ModalController(design, 256.0, np.eye(6), A)
    y = np.array([1e-3, 0, 0, 0, 0, 0])
    for _ in range(40):
        u = c.step(y)
        uf = free.step(y)
    assert np.max(np.abs(u)) <= 1e-3 + 1e-15
    assert c.saturated.any() and np.max(np.abs(uf)) > 1e-3
    np.testing.assert_allclose(A @ c.euler_output, u, rtol=1e-12)


def test_settle_to_leaves_the_estimators_alone_and_shadowing_is_exact(design):
    c = modal.ModalController(design, 256.0, np.eye(6), np.eye(6))
    c.step(np.full(6, 1e-6))
    before = c._x.copy()
    c.settle_to(np.array([1e-4, 0, 2e-5, 0, 1e-5, 0]))
    np.testing.assert_array_equal(c._x, before)
    with pytest.raises(ValueError, match="shape"):
        c.settle_to(np.zeros(3))
    # a law in the shadow of another, told the applied force, tracks it exactly
    a = modal.ModalController(design, 256.0, np.eye(6), np.eye(6))
    b = modal.ModalController(design, 256.0, np.eye(6), np.eye(6), gains=[0.0] * 6)
    rng = np.random.default_rng(0)
    for _ in range(50):
        y = rng.normal(size=6) * 1e-6
        a.step(y)
        b.step(y)
        b.observe_applied(a.euler_output)
    for name, start, m, _ in a._layout:
        np.testing.assert_allclose(b._x[start:start + 2 * m], a._x[start:start + 2 * m],
                                   rtol=1e-12, atol=1e-30)
    with pytest.raises(ValueError, match="6 finite"):
        b.observe_applied([np.nan] * 6)


def test_gain_state_scales_the_euler_output(design):
    rng = np.random.default_rng(3)
    Y = rng.normal(size=(50, 6)) * 1e-6
    g = np.array([2.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    a = modal.ModalController(design, 256.0, np.eye(6), np.eye(6), gains=g)
    # with the output fed back to the estimators, a gain change is not just a rescaling
    # of the output; but the first non-zero sample is exactly the raw output times g
    b = modal.ModalController(design, 256.0, np.eye(6), np.eye(6))
    a.step(Y[0]), b.step(Y[0])
    np.testing.assert_allclose(a.step(Y[1]), g * b.step(Y[1]), rtol=1e-12)


def test_discrete_controller_response_matches_continuous(design):
    fs = 512.0
    Ac, Be, Bu, Cc = design.discrete_ss(fs)
    A, B, C = design.closed_controller_ss()
    Az, Bz, Cz = Ac + Bu @ Cc, Be, Cc
    for f in (0.5, 1.0, 3.0):
        s = 2j * np.pi * f
        z = np.exp(s / fs)
        Hc = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B)
        Hd = Cz @ np.linalg.solve(z * np.eye(Az.shape[0]) - Az, Bz)
        # L row, L column: the main modal path
        assert abs(Hd[0, 0] / Hc[0, 0] - 1) < 0.03


def test_factory_keywords_and_errors(design, cfg):
    c = modal.make_modal_controller(256.0, gain_state=[1] * 6, design=design,
                                    sensing=np.eye(6), actuation=np.eye(6))
    assert isinstance(c, modal.ModalController) and c.fs == 256.0
    with pytest.raises(KeyError, match="unknown modal design keys"):
        modal.make_modal_controller(256.0, gain_state=[1] * 6, overrides={"nope": 1},
                                    sensing=np.eye(6), actuation=np.eye(6))
    with pytest.raises(TypeError):
        modal.make_modal_controller(256.0, gain_state=[1] * 6, design="x",
                                    sensing=np.eye(6), actuation=np.eye(6))
    c2 = modal.make_modal_controller(256.0, gain_state=[1] * 6, design=design,
                                     overrides={"L": 0.5}, sensing=np.eye(6), actuation=np.eye(6))
    np.testing.assert_allclose(c2.gains, [0.5, 1, 1, 1, 1, 1])
    with pytest.raises(ValueError, match=r"\(6, 6\)"):
        modal.make_modal_controller(256.0, gain_state=[1] * 6, design=design,
                                    sensing=np.eye(5), actuation=np.eye(6))
    with pytest.raises(KeyError, match="no family"):
        design.with_R({"Q": 1.0})
    bad = copy.deepcopy(cfg)
    bad["max_damping_ratio"] = 0.5
    with pytest.raises(ValueError, match="max_damping_ratio"):
        modal.design_modal(chain_model(), bad)


def _velocity_law(fs):
    from quad_damping.control import Controller
    from quad_damping.control.filters import Cascade, FilterModule
    cas = [Cascade([FilterModule(zeros=[0.0], poles=[30.0])]) for _ in DOFS]
    return Controller("velocity", fs, cas, np.array([30.0, 30, 30, 2, 2, 2]), np.ones(6),
                           sensing=np.eye(6), actuation=np.eye(6))


def test_hybrid_takes_L_from_modal_and_the_rest_from_multimode(design):
    fs = 256.0
    hy = modal.HybridController(
        modal.ModalController(design, fs, np.eye(6), np.eye(6), families=["L"]), _velocity_law(fs))
    ref_mm = _velocity_law(fs)
    rng = np.random.default_rng(5)
    Y = rng.normal(size=(200, 6)) * 1e-6
    U = hy.block(Y)
    Umm = ref_mm.block(Y)
    np.testing.assert_allclose(U[:, 1:], Umm[:, 1:], rtol=1e-12, atol=1e-20)
    assert not np.allclose(U[:, 0], Umm[:, 0])
    hy.reset()
    np.testing.assert_array_equal(hy.block(Y), U)        # reset restores the same run
    # closed loop with the quad: modal L family + velocity damping elsewhere is stable
    from quad_plant_sim.model import build_quad_model
    m = build_quad_model()
    p = ms.plant_ss(m)
    Ad, Bd = modal._zoh(p["A"], p["B_top"], 1.0 / fs)
    x = np.zeros(p["A"].shape[0])
    x[m.dof_names.index("L3.L")] = 1e-6
    hy.reset()
    amp = []
    for k in range(int(60 * fs)):
        hy.step(x[p["top"]])
        x = Ad @ x + Bd @ hy.euler_output
        amp.append(abs(x[m.dof_names.index("L3.L")]))
    assert max(amp[-int(5 * fs):]) < 0.05 * 1e-6


def test_registry_builds_modal_and_the_switcher_cross_fades_to_it(design):
    from quad_damping.control import make_controller
    from quad_damping.control.switching import LawSwitcher
    fs = 256.0
    c = make_controller("modal", fs, gain_state=[1.0] * 6, design=design,
                             sensing=np.eye(6), actuation=np.eye(6))
    assert isinstance(c, modal.ModalController)
    ones = (1.0,) * 6
    sw = LawSwitcher(factory={"velocity": _velocity_law(fs), "modal": c}, fs=fs,
                     ramp_time_s=1.0, law="velocity", gain_state=ones)
    t = np.arange(int(4 * fs)) / fs
    Y = 1e-6 * np.outer(np.sin(2 * np.pi * 0.45 * t), [1, 0.2, 0, 0, 0.1, 0])
    U = []
    for k, y in enumerate(Y):
        if k == int(2 * fs):
            sw.switch(law="modal", gain_state=ones)
        U.append(sw.step(y))
    U = np.array(U)
    assert sw.law == "modal" and not sw.ramping
    # no jump at the switch: per-sample change stays at the level of the smooth signal's
    du = np.abs(np.diff(U[:, 0]))
    k0 = int(2 * fs)
    assert du[k0 - 2:k0 + 3].max() < 5 * np.median(du[k0 - 200:k0 - 2]) + 1e-12


def test_triple_example_config_designs_a_stable_loop():
    from quad_damping.design import robustness
    cfg = modal.load_modal_config("modal_design_triple.yaml")
    d = modal.design_modal(cfg=cfg)
    assert d.decomp.n == 18 and d.damped_modes.size == 18
    model = modal.model_of(cfg)
    assert robustness.closed_loop_poles(model, d.closed_controller_ss()).real.max() < 0
    # the paper's choice (two highest undamped) is unstable for this triple: spillover
    d2 = modal.design_modal(model, dict(cfg, n_undamped=2))
    assert robustness.closed_loop_poles(model, d2.closed_controller_ss()).real.max() > 0


@pytest.mark.parametrize("edit,match", [
    (lambda c: c.pop("families"), "lacks"),
    (lambda c: c["families"]["L"].pop("R"), "needs 'dofs' and 'R'"),
    (lambda c: c["families"]["TRP"].__setitem__("R", [1.0, 2.0]), "2 values for 3"),
    (lambda c: c["families"]["V"].__setitem__("R", -1.0), "finite and > 0"),
    (lambda c: c["families"]["V"].__setitem__("target_decay_time_s", 0.0), "target_decay"),
    (lambda c: c["filter"].__setitem__("lp_angel_deg", 20), "unknown filter keys"),
    (lambda c: c.__setitem__("n_undamped", -1), "n_undamped"),
])
def test_bad_design_config_is_rejected_with_a_reason(edit, match):
    cfg = copy.deepcopy(modal.load_modal_config())
    edit(cfg)
    with pytest.raises(ValueError, match=match):
        modal.design_modal(chain_model(), cfg)


def test_design_summary(design):
    s = design.summary()
    assert s["coupling_groups"] == ["L/T/R/P", "V", "Y"]
    assert sorted(s["families"]) == ["L", "TRP", "V", "Y"]
    L = s["families"]["L"]
    assert L["channels"] == ["L"] and len(L["k"]) == len(L["zeta"]) == len(L["modes_hz"]) == 4
    assert all(0 < z <= 0.2 for f in s["families"].values() for z in f["zeta"])
    # lower modes get higher damping ratios
    assert all(np.all(np.diff(f["zeta"]) <= 0) for f in s["families"].values())
