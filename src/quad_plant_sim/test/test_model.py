"""Tests of the suspension model against closed-form answers and the 2005 reference modes."""

import copy

import numpy as np
import pytest
import scipy.linalg
import yaml

from quad_msgs_tools.paths import config_path
from quad_plant_sim import model as qmodel
from quad_plant_sim.config import ConfigError, load_suspension, parse_suspension
from quad_plant_sim.model import build_model, build_quad_model

# Reference modes of the 2005 parameter set (shared/reference/quad-parameters.md), Hz.
REFERENCE = {
    "L/P": [0.3256, 0.4398, 0.9848, 1.1911, 1.5051, 1.9781, 2.9862, 3.3892],
    "T/R": [0.4671, 0.7594, 1.0485, 2.1009, 2.6286, 3.2905, 5.5511, 12.4667],
    "Y": [0.5903, 1.3357, 2.3834, 3.0133],
    "V": [0.6712, 2.5072, 4.2331, 8.7621],
}
# Requirement of issue 2: every mode within 2 %.
REQUIRED_TOL = 0.02
# What this model achieves (measured 2026-12-12, max |dev| 0.013 %): a regression guard so
# that a physics change that moves any mode by more than 0.05 % is noticed. No mode needs
# a wider per-mode tolerance.
ACHIEVED_TOL = 5e-4

G = 9.81


@pytest.fixture(scope="module")
def quad():
    return build_quad_model()


def _by_family(model):
    out = {}
    for m in model.modes():
        out.setdefault(m.family, []).append(m.frequency_hz)
    return out


def test_quad_modes_match_reference_family_by_family(quad):
    fams = _by_family(quad)
    assert {k: len(v) for k, v in fams.items()} == {k: len(v) for k, v in REFERENCE.items()}
    worst = 0.0
    for fam, ref in REFERENCE.items():
        dev = np.array(fams[fam]) / np.array(ref) - 1
        assert np.all(np.abs(dev) < REQUIRED_TOL), (fam, dev)
        assert np.all(np.abs(dev) < ACHIEVED_TOL), (fam, dev)
        worst = max(worst, np.max(np.abs(dev)))
    assert worst < ACHIEVED_TOL


def test_quad_mode_count_and_the_two_highest(quad):
    modes = quad.modes()
    assert len(modes) == 24
    f = np.array([m.frequency_hz for m in modes])
    assert np.all(np.diff(f) > 0)
    assert np.sum(f < 6.0) == 22
    top = modes[-2:]
    assert {m.family for m in top} == {"V", "T/R"}
    names = quad.dof_names
    for m, dof in zip(top, ("V", "R")):
        # lowest stage (fibres + test mass): L2 and L3 move against each other
        i2, i3 = names.index(f"L2.{dof}"), names.index(f"L3.{dof}")
        assert m.participation[i2] + m.participation[i3] > 0.9
        assert m.participation[i3] > 0.25
        assert m.shape[i2] * m.shape[i3] < 0


def test_modes_are_mass_normalised_and_participations_sum_to_one(quad):
    for m in quad.modes():
        assert m.shape @ quad.M @ m.shape == pytest.approx(1.0, rel=1e-10)
        assert np.sum(m.participation) == pytest.approx(1.0, rel=1e-12)
        assert m.dominant in quad.dof_names
        assert m.family in qmodel.FAMILIES


def test_triple_from_config_alone():
    tri = build_model("triple_example.yaml")
    assert tri.stages == ("M0", "L1", "L2")
    assert len(tri.modes()) == 18
    assert tri.M.shape == (18, 18) and tri.G.shape == (18, 6)
    counts = {}
    for m in tri.modes():
        counts[m.family] = counts.get(m.family, 0) + 1
    assert counts == {"L/P": 6, "T/R": 6, "Y": 3, "V": 3}


def test_matrices_symmetric_positive_definite(quad):
    assert quad.M.shape == quad.K.shape == quad.C.shape == (24, 24)
    np.testing.assert_allclose(quad.K, quad.K.T, atol=1e-9 * np.abs(quad.K).max())
    np.testing.assert_allclose(quad.M, quad.M.T)
    assert np.linalg.eigvalsh(quad.M).min() > 0
    assert scipy.linalg.eigh(quad.K, quad.M, eigvals_only=True).min() > 0
    # products of inertia of the config appear in the rotational blocks
    i = quad.dof_names.index("M0.R")
    assert quad.M[i, i + 1] == pytest.approx(0.0018)


def test_equilibrium_statics(quad):
    eq = quad.equilibrium
    assert eq["newton_iterations"] == 0          # nominal geometry is the equilibrium
    spec = quad.spec
    total = sum(s.mass_kg for s in spec.stages) * G
    # vertical components of the top wires carry the whole chain
    ws = spec.wire_sets[0]
    horiz = np.hypot(*(ws.upper_points_m[:, :2] - ws.lower_points_m[:, :2]).T)
    cos = np.sqrt(ws.length_m ** 2 - horiz ** 2) / ws.length_m
    assert np.sum(eq["tension_n"]["SP-M0"] * cos) == pytest.approx(total, rel=1e-9)
    # fibres are vertical: each carries a quarter of the test mass
    np.testing.assert_allclose(eq["tension_n"]["L2-L3"], 39.6 * G / 4, rtol=1e-9)
    # c.o.m. spacings of quad-parameters.md (0.4162, 0.2769, 0.3411, 0.6020 m)
    z = eq["com_m"][:, 2]
    np.testing.assert_allclose(-np.diff(np.concatenate([[0.0], z])),
                               [0.4162, 0.2769, 0.3411, 0.6020], atol=6e-5)


def test_rigid_translation_and_yaw_of_suspension_point(quad):
    """Static response to SP translation / yaw is the rigid-body motion (exactly)."""
    x = np.linalg.solve(quad.K, quad.G)
    names = quad.dof_names
    for col, dof in ((0, "L"), (1, "T"), (2, "V"), (5, "Y")):
        expect = np.array([1.0 if n.endswith("." + dof) else 0.0 for n in names])
        np.testing.assert_allclose(x[:, col], expect, atol=1e-8)


# ----------------------------------------------------------------- closed forms

def _single_stage(d=0.0, sx=0.05, sy=0.1, blades=False, length=0.5):
    """One body on four vertical wires from SP (closed-form test fixture)."""
    pts_up = [[sx, sy, 0.0], [-sx, sy, 0.0], [sx, -sy, 0.0], [-sx, -sy, 0.0]]
    pts_lo = [[p[0], p[1], d] for p in pts_up]
    doc = {"suspension": {
        "name": "single", "gravity_m_s2": G, "loss": {"mechanical_q": 1e6},
        "stages": [{"name": "M0", "mass_kg": 10.0,
                    "inertia_kg_m2": {"xx": 0.2, "yy": 0.1, "zz": 0.25}}],
        "wire_sets": [{"name": "w", "upper": "SP", "lower": "M0", "count": 4,
                       "length_m": length, "radius_m": 2e-4, "youngs_modulus_pa": 2e11,
                       "upper_points_m": pts_up, "lower_points_m": pts_lo}],
    }}
    if blades:
        doc["suspension"]["wire_sets"][0]["blades"] = {"tips": [[0, 1], [2, 3]],
                                                       "stiffness_n_m": 2000.0}
    return parse_suspension(doc)


def test_single_pendulum_closed_form():
    spec = _single_stage()
    m = build_model(spec)
    ws = spec.wire_sets[0]
    k = ws.axial_stiffness_n_m
    mass, l = 10.0, ws.length_m
    i = {n: j for j, n in enumerate(m.dof_names)}
    kk = m.K
    assert kk[i["M0.L"], i["M0.L"]] == pytest.approx(mass * G / l, rel=1e-9)
    assert kk[i["M0.T"], i["M0.T"]] == pytest.approx(mass * G / l, rel=1e-9)
    assert kk[i["M0.V"], i["M0.V"]] == pytest.approx(4 * k, rel=1e-9)
    assert kk[i["M0.R"], i["M0.R"]] == pytest.approx(4 * k * 0.1 ** 2, rel=1e-9)
    assert kk[i["M0.P"], i["M0.P"]] == pytest.approx(4 * k * 0.05 ** 2, rel=1e-9)
    # torsion pendulum: (m g / l) * r^2
    assert kk[i["M0.Y"], i["M0.Y"]] == pytest.approx(mass * G / l * (0.05 ** 2 + 0.1 ** 2),
                                                     rel=1e-9)
    f = m.frequencies_hz()
    f_pend = np.sqrt(G / l) / (2 * np.pi)
    assert np.sum(np.isclose(f, f_pend, rtol=1e-9)) == 2        # L and T
    assert np.any(np.isclose(f, np.sqrt(mass * G / l * 0.0125 / 0.25) / (2 * np.pi),
                             rtol=1e-9))                           # yaw


def test_d_offset_couples_pendulum_and_pitch():
    d, sx = 0.004, 0.05
    spec = _single_stage(d=d, sx=sx)
    m = build_model(spec)
    k = spec.wire_sets[0].axial_stiffness_n_m
    mass, l = 10.0, spec.wire_sets[0].length_m
    i = {n: j for j, n in enumerate(m.dof_names)}
    mg = mass * G
    assert m.K[i["M0.L"], i["M0.P"]] == pytest.approx(mg * d / l, rel=1e-9)
    assert m.K[i["M0.P"], i["M0.P"]] == pytest.approx(mg * d ** 2 / l + 4 * k * sx ** 2
                                                      + mg * d, rel=1e-9)
    assert m.K[i["M0.T"], i["M0.R"]] == pytest.approx(-mg * d / l, rel=1e-9)


def test_blade_tips_in_series_with_wire_pairs():
    spec = _single_stage(blades=True)
    m = build_model(spec)
    k = spec.wire_sets[0].axial_stiffness_n_m
    side = 1.0 / (1.0 / 2000.0 + 1.0 / (2 * k))
    i = m.dof_names.index("M0.V")
    assert m.K[i, i] == pytest.approx(2 * side, rel=1e-9)
    # pitch: the two wires of a side share a tip, so the blade does not enter pitch
    j = m.dof_names.index("M0.P")
    assert m.K[j, j] == pytest.approx(4 * k * 0.05 ** 2, rel=1e-9)


def test_analytic_hessian_matches_finite_differences():
    """Gradient vs FD of the energy, Hessian vs FD of the gradient, away from equilibrium."""
    spec = load_suspension("quad_aligo.yaml")
    asm = qmodel._Assembly(spec)
    c, rot, w = asm.nominal_state()
    l0, w0 = asm.rest_from_statics(c, rot, w)
    rng = np.random.default_rng(3)
    state = asm._apply(c, rot, w, 1e-3 * rng.standard_normal(asm.nq + asm.nt))
    grad, hess, _ = asm.grad_hess(*state, l0, w0)
    free = asm.nq + asm.nt
    h = 1e-7
    fd_h = np.zeros((free, free))
    fd_g = np.zeros(free)
    for j in range(free):
        e = np.zeros(free)
        e[j] = h
        gp, _, _ = asm.grad_hess(*asm._apply(*state, e), l0, w0, hessian=False)
        gm, _, _ = asm.grad_hess(*asm._apply(*state, -e), l0, w0, hessian=False)
        fd_h[:, j] = (gp[:free] - gm[:free]) / (2 * h)
        fd_g[j] = (asm.energy(*asm._apply(*state, e), l0, w0)
                   - asm.energy(*asm._apply(*state, -e), l0, w0)) / (2 * h)
    scale = np.abs(hess[:free, :free]).max()
    # the FD Jacobian of the gradient is not symmetric away from equilibrium (the
    # coordinates are a chart, not a vector space); its symmetric part is the Hessian
    # up to the gradient-dependent chart terms, which vanish at equilibrium
    np.testing.assert_allclose(0.5 * (fd_h + fd_h.T), hess[:free, :free],
                               atol=5e-3 * np.abs(grad).max() + 1e-6 * scale)
    np.testing.assert_allclose(fd_g, grad[:free], atol=1e-6 * np.abs(grad).max())


def test_analytic_hessian_at_equilibrium_matches_fd_tightly(quad):
    spec = quad.spec
    asm = qmodel._Assembly(spec)
    c, rot, w = asm.nominal_state()
    l0, w0 = asm.rest_from_statics(c, rot, w)
    _, hess, _ = asm.grad_hess(c, rot, w, l0, w0)
    free = asm.nq + asm.nt
    h = 1e-7
    fd = np.zeros((free, free))
    for j in range(free):
        e = np.zeros(free)
        e[j] = h
        gp, _, _ = asm.grad_hess(*asm._apply(c, rot, w, e), l0, w0, hessian=False)
        gm, _, _ = asm.grad_hess(*asm._apply(c, rot, w, -e), l0, w0, hessian=False)
        fd[:, j] = (gp[:free] - gm[:free]) / (2 * h)
    np.testing.assert_allclose(fd, hess[:free, :free],
                               atol=1e-6 * np.abs(hess).max(), rtol=1e-5)


# ----------------------------------------------------------------- responses

def test_transfer_function_shapes(quad):
    f = np.array([12.0, 24.0])
    h = quad.frequency_response(f, ["M0.L"], ["M0.L", "L3.L"])
    slope = np.log(np.abs(h[1] / h[0])) / np.log(f[1] / f[0])
    assert slope[0, 0] == pytest.approx(-2.0, abs=0.1)    # 1/f^2 at the top mass
    assert slope[1, 0] == pytest.approx(-8.0, abs=0.3)    # 1/f^8 through four stages
    # high-frequency limit of the top mass is the free mass 1 / (m w^2)
    hm = quad.frequency_response([20.0], ["M0.L"], ["M0.L"])[0, 0, 0]
    assert abs(hm) * 22.11 * (2 * np.pi * 20) ** 2 == pytest.approx(1.0, rel=0.05)
    # DC: static compliance
    h0 = quad.frequency_response([0.0], ["M0.L"], ["L3.L"])[0, 0, 0]
    assert h0.real == pytest.approx(np.linalg.inv(quad.K)[18, 0], rel=1e-9)


def test_state_space_matches_second_order_form(quad):
    ins, outs = ["M0.L", "M0.P", "SP.L"], ["M0.L", "L3.L", "L3.P"]
    ss = quad.state_space(ins, outs)
    assert ss.A.shape == (48, 48) and ss.B.shape == (48, 3) and ss.C.shape == (3, 48)
    assert ss.input_names == ins and ss.output_names == outs
    assert len(ss.state_names) == 48
    for fk in (0.3, 1.7, 9.0):
        s = 2j * np.pi * fk
        h_ss = ss.C @ np.linalg.solve(s * np.eye(48) - ss.A, ss.B)
        h_2 = quad.frequency_response([fk], ins, outs)[0]
        np.testing.assert_allclose(h_ss, h_2, rtol=1e-6, atol=1e-12 * np.abs(h_2).max())


def test_default_channels(quad):
    ss = quad.state_space()
    assert ss.input_names == quad.dof_names + ["SP.L", "SP.T", "SP.V", "SP.R", "SP.P", "SP.Y"]
    assert ss.output_names == quad.dof_names
    assert quad.dof_names[0] == "M0.L" and quad.dof_names[-1] == "L3.Y"


def test_structural_q_of_every_mode(quad):
    ev = np.linalg.eigvals(quad.state_space().A)
    zeta = -ev.real / np.abs(ev)
    np.testing.assert_allclose(zeta, 1 / (2 * quad.spec.mechanical_q), rtol=1e-3)


def test_to_control_named_signals(quad):
    sys = quad.to_control(["M0.L"], ["L3.L"])
    # python-control reserves '.', so channel names carry '_'
    assert sys.input_labels == ["M0_L"] and sys.output_labels == ["L3_L"]
    assert quad.to_control().nstates == 48
    h = sys(2j * np.pi * 5.0)
    ref = quad.frequency_response([5.0], ["M0.L"], ["L3.L"])[0, 0, 0]
    assert complex(np.squeeze(h)) == pytest.approx(ref, rel=1e-6)


def test_discretize_exact_zoh(quad):
    fs = 256.0
    dss = quad.discretize(fs, ["M0.L"], ["M0.L", "L3.L"])
    ss = quad.state_space(["M0.L"], ["M0.L", "L3.L"])
    dt = 1 / fs
    assert dss.dt == pytest.approx(dt)
    np.testing.assert_allclose(dss.A, scipy.linalg.expm(ss.A * dt), atol=1e-12)
    # B_d = int_0^dt expm(A s) ds B, via the augmented matrix
    n = ss.A.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = ss.A * dt
    aug[:n, n:] = ss.B * dt
    np.testing.assert_allclose(dss.B, scipy.linalg.expm(aug)[:n, n:], rtol=1e-9,
                               atol=1e-15)
    # a held unit force for a long time: DC gain equals the continuous one
    dc_d = dss.C @ np.linalg.solve(np.eye(n) - dss.A, dss.B)
    dc_c = -ss.C @ np.linalg.solve(ss.A, ss.B)
    np.testing.assert_allclose(dc_d, dc_c, rtol=1e-6)


def test_bad_channel_and_rate_raise(quad):
    with pytest.raises(ValueError, match="unknown input 'M9.L'"):
        quad.state_space(["M9.L"])
    with pytest.raises(ValueError, match="unknown output 'SP.L'"):
        quad.state_space(None, ["SP.L"])
    with pytest.raises(ValueError, match="positive sample rate"):
        quad.discretize(0.0)
    with pytest.raises(ValueError):
        quad.M[0, 0] = 1.0           # matrices are read-only


# ----------------------------------------------------------------- perturbation

def test_perturbed_is_reproducible_and_within_ranges(quad):
    a = quad.perturbed(7)
    b = quad.perturbed(np.random.default_rng(7))
    c = quad.perturbed(8)
    np.testing.assert_array_equal(a.K, b.K)
    np.testing.assert_array_equal(a.M, b.M)
    assert not np.allclose(a.K, c.K)
    p = a.perturbation
    assert set(p["z_offsets_m"]) == {"M0-L1.upper", "L1-L2.upper", "L2-L3.upper",
                                     "L2-L3.lower"}
    assert all(abs(v) <= 1e-3 for v in p["z_offsets_m"].values())
    for st, fac in p["inertia_factors"].items():
        assert 0.95 <= fac["roll"] <= 1.05 and 0.95 <= fac["pitch"] <= 1.05
        assert 0.5 <= fac["product"] <= 1.5
        nominal = quad.spec.stage(st).inertia_kg_m2
        got = a.spec.stage(st).inertia_kg_m2
        assert got[0, 1] == pytest.approx(nominal[0, 1] * fac["product"])
        assert got[0, 0] == pytest.approx(nominal[0, 0] * fac["roll"])
    # the moved attachment planes changed d, so pitch modes moved; 24 modes remain
    assert len(a.modes()) == 24
    fa, fn = a.frequencies_hz(), quad.frequencies_hz()
    assert 1e-4 < np.max(np.abs(fa / fn - 1)) < 0.2


def test_perturbed_equilibrium_moves_and_is_solved(quad):
    spec = quad.spec
    shifted, _ = qmodel.perturb_spec(spec, np.random.default_rng(1))
    # an asymmetric offset of one wire: Newton must find a tilted equilibrium
    ws = shifted.wire_set("L2-L3")
    pts = ws.lower_points_m.copy()
    pts[0, 2] += 1e-3
    shifted = shifted.replace_wire_set("L2-L3", lower_points_m=pts)
    m = qmodel._build(shifted, rest=quad._rest)
    assert m.equilibrium["newton_iterations"] >= 1
    rot = m.equilibrium["rotation"][3]
    assert np.linalg.norm(rot - np.eye(3)) > 1e-6
    assert len(m.modes()) == 24


def test_unstable_equilibrium_is_rejected():
    doc = yaml.safe_load(open(config_path("quad_aligo.yaml")))
    bad = copy.deepcopy(doc)
    for p in bad["suspension"]["wire_sets"][3]["lower_points_m"]:
        p[2] = -0.30           # fibres clamped 0.3 m below the test-mass c.o.m.: inverted
    spec = parse_suspension(bad)
    with pytest.raises(ConfigError, match=r"wire_sets\[3\]\.lower_points_m.*unstable in L3"):
        build_model(spec)


def test_rayleigh_loss_keeps_topology_and_roll_off(quad):
    from dataclasses import replace
    ray = build_model(replace(quad.spec, damping_model="rayleigh"))
    np.testing.assert_allclose(ray.K, quad.K)
    # C has no entry where neither M nor K couples
    zero = (np.abs(quad.K) < 1e-12 * np.abs(quad.K).max()) & (quad.M == 0)
    assert np.all(np.abs(ray.C[zero]) < 1e-12 * np.abs(ray.C).max())
    i, j = quad.dof_names.index("M0.L"), quad.dof_names.index("L3.L")
    assert zero[i, j]
    assert abs(quad.C[i, j]) > 1e-3 * abs(quad.C[i, i])     # modal C couples M0 to L3
    ev = np.linalg.eigvals(ray.state_space().A)
    q = np.abs(ev) / (-2 * ev.real)
    assert q.min() == pytest.approx(quad.spec.mechanical_q, rel=1e-3)
    assert q.max() < 4 * quad.spec.mechanical_q
    f = np.array([50.0, 100.0])
    for mdl, lo, hi in ((ray, -8.3, -7.7), (quad, -7.0, -1.0)):
        h = np.abs(mdl.frequency_response(f, ["M0.L"], ["L3.L"])[:, 0, 0])
        slope = np.log(h[1] / h[0]) / np.log(2.0)
        # modal C's direct path flattens the roll-off far above the modes (documented)
        assert lo < slope < hi, (mdl.spec.damping_model, slope)


def test_without_assumed_products_of_inertia_matches_to_printed_precision(quad):
    """The 2005 set has no products of inertia; without the config's assumed ones the
    model reproduces the printed table to its 4-digit rounding (|dev| < 0.01 %)."""
    spec = quad.spec
    for s in spec.stages:
        inertia = s.inertia_kg_m2.copy()
        inertia[0, 1] = inertia[1, 0] = 0.0
        spec = spec.replace_stage(s.name, inertia_kg_m2=inertia)
    fams = _by_family(build_model(spec))
    for fam, ref in REFERENCE.items():
        got = np.array(fams[fam])
        # half a unit of the 4th printed digit, relative
        assert np.all(np.abs(got - np.array(ref)) <= 1e-4 * np.array(ref) + 5e-5), fam


def test_newton_failure_and_compressed_wire_are_reported():
    spec = load_suspension("quad_aligo.yaml")
    asm = qmodel._Assembly(spec)
    c, rot, w = asm.nominal_state()
    l0, w0 = asm.rest_from_statics(c, rot, w)
    start = asm._apply(c, rot, w, np.r_[np.full(asm.nq, 2e-3), np.zeros(asm.nt)])
    with pytest.raises(ConfigError, match="equilibrium: Newton iteration did not converge"):
        asm.solve_equilibrium(*start, l0, w0, max_iter=1)
    # converges from the same start with the default budget
    asm.solve_equilibrium(*start, l0, w0)
    # all four wires on one side of the c.o.m.: the far pair would have to push
    one_side = {"suspension": {
        "name": "lopsided", "stages": [{"name": "M0", "mass_kg": 10.0,
                                        "inertia_kg_m2": {"xx": 0.2, "yy": 0.1, "zz": 0.25}}],
        "wire_sets": [{"upper": "SP", "lower": "M0", "count": 4, "length_m": 0.5,
                       "radius_m": 2e-4, "youngs_modulus_pa": 2e11,
                       "upper_points_m": [[0.05, 0.1, 0], [-0.05, 0.1, 0], [0.05, 0.2, 0],
                                          [-0.05, 0.2, 0]],
                       "lower_points_m": [[0.05, 0.1, 0], [-0.05, 0.1, 0], [0.05, 0.2, 0],
                                          [-0.05, 0.2, 0]]}]}}
    with pytest.raises(ConfigError, match=r"wire_sets\[0\]: wire \d would need a tension of "
                                          r"-.* a wire cannot push"):
        build_model(parse_suspension(one_side))


def test_suspension_point_coupling_matches_finite_differences(quad):
    """H[free, SP] (which gives G after condensation) against FD of the free gradient."""
    asm = qmodel._Assembly(quad.spec)
    c, rot, w = asm.nominal_state()
    l0, w0 = asm.rest_from_statics(c, rot, w)
    _, hess, _ = asm.grad_hess(c, rot, w, l0, w0)
    free = asm.nq + asm.nt
    h = 1e-7
    fd = np.zeros((free, 6))
    for j in range(6):
        grads = []
        for sgn in (1, -1):
            e = np.zeros(6)
            e[j] = sgn * h
            cc, rr = c.copy(), rot.copy()
            cc[0] += e[:3]
            rr[0] = qmodel._rotation(e[3:]) @ rr[0]
            g, _, _ = asm.grad_hess(cc, rr, w, l0, w0, hessian=False)
            grads.append(g[:free])
        fd[:, j] = (grads[0] - grads[1]) / (2 * h)
    np.testing.assert_allclose(fd, hess[:free, free:], atol=1e-6 * np.abs(hess).max(),
                               rtol=1e-5)
    # and G is the condensed coupling: G = -(K_qs - K_qt K_tt^-1 K_ts)
    t = np.arange(asm.nq, free)
    q = np.arange(asm.nq)
    s = np.arange(free, free + 6)
    kqs = hess[np.ix_(q, s)] - hess[np.ix_(q, t)] @ np.linalg.solve(hess[np.ix_(t, t)],
                                                                   hess[np.ix_(t, s)])
    np.testing.assert_allclose(quad.G, -kqs, atol=1e-9 * np.abs(kqs).max())
