"""Model fit (issue 16): given adjustments, the sampled FRF, FRF and mode fits, the
fitted suspension file."""

import copy
import warnings
from dataclasses import replace

import numpy as np
import pytest
import yaml

from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import (ConfigError, FitParameter, default_fit_parameters,
                                   parse_suspension)
from quad_plant_sim.fit import (FitWarning, fit_frf, fit_modes, mode_names,
                                top_channels, write_fitted)
from quad_plant_sim.model import _build, apply_adjustments, perturb_spec
from quad_plant_sim.simulator import PlantSimulator

FS = 256.0
SEED = 1        # the truth of the round trips: pitch modes up to 4 % off nominal


@pytest.fixture(scope="module")
def sus():
    return qsus.load("quad_aligo.yaml")


@pytest.fixture(scope="module")
def truth(sus):
    return sus.model.perturbed(SEED)


def _lines():
    """Multisine-like lines in 0.1-10 Hz: ~200 log-spaced lines on the 1/64 Hz grid of
    a 64 s record (155 distinct lines)."""
    return np.unique(np.round(np.geomspace(0.1, 10.0, 200) * 64) / 64)


def _flat_truth(model):
    p = model.perturbation
    out = {f"z_offsets_m.{k}": v for k, v in p["z_offsets_m"].items()}
    for st, d in p["inertia_factors"].items():
        out.update({f"inertia_factors.{st}.{k}": v for k, v in d.items()})
    return out


def _mode_errors(sus, fitted, truth):
    n = sus.damped_modes()
    e = np.abs(fitted.frequencies_hz()[:n] / truth.frequencies_hz()[:n] - 1)
    return float(np.median(e)), float(np.max(e))


# ------------------------------------------------------------------ adjustments

def test_given_adjustments_reproduce_the_drawn_perturbation_bit_for_bit(sus):
    q = sus.model
    for seed in (0, 3):
        drawn = q.perturbed(seed)
        given = q.adjusted(drawn.perturbation)
        np.testing.assert_array_equal(given.K, drawn.K)
        np.testing.assert_array_equal(given.M, drawn.M)
        assert given.adjustments == drawn.perturbation
    # perturb_spec is apply_adjustments of its own draw
    spec, draw = perturb_spec(q.spec, np.random.default_rng(5))
    again = apply_adjustments(q.spec, draw)
    for a, b in zip(spec.stages, again.stages):
        np.testing.assert_array_equal(a.inertia_kg_m2, b.inertia_kg_m2)


def test_blade_frequency_factor_scales_the_blade_stiffness(sus):
    spec = apply_adjustments(sus.spec, {"blade_frequency_factors": {"SP-M0": 1.1}})
    k0 = sus.spec.wire_set("SP-M0").blades.stiffness_n_m
    k1 = spec.wire_set("SP-M0").blades.stiffness_n_m
    assert np.allclose(np.array(k1) / np.array(k0), 1.21, rtol=1e-14)
    f0 = sus.model.frequencies_hz()
    f1 = sus.model.adjusted({"blade_frequency_factors": {"SP-M0": 1.1}}).frequencies_hz()
    assert np.max(f1 / f0 - 1) > 1e-3      # a stiffer top blade moves the V modes up


@pytest.mark.parametrize("values, field", [
    ({"z_offsets_m": {"M0-L1.middle": 1e-3}}, r"adjustments\.z_offsets_m\.M0-L1\.middle"),
    ({"inertia_factors": {"M9": {"roll": 1.0}}}, r"adjustments\.inertia_factors\.M9"),
    ({"inertia_factors": {"M0": {"yaw": 1.0}}}, r"adjustments\.inertia_factors\.M0"),
    ({"inertia_factors": {"M0": {"roll": -1.0}}}, r"adjustments\.inertia_factors\.M0\.roll"),
    ({"blade_frequency_factors": {"L2-L3": 1.0}}, r"blade_frequency_factors\.L2-L3"),
    ({"masses": {}}, r"adjustments: unknown entries \['masses'\]"),
])
def test_bad_adjustments_are_refused_naming_the_field(sus, values, field):
    with pytest.raises(ConfigError, match=field):
        apply_adjustments(sus.spec, values)


def test_default_fit_parameters_are_the_perturbation_widened_twice(sus):
    ps = {p.name: p for p in default_fit_parameters(sus.spec)}
    assert len(ps) == 4 + 4 * 3
    z = ps["z_offsets_m.M0-L1.upper"]
    assert (z.lower, z.upper, z.nominal, z.prior_width) == (-2e-3, 2e-3, 0.0, 1e-3)
    r = ps["inertia_factors.L3.roll"]
    assert r.lower == pytest.approx(0.9) and r.upper == pytest.approx(1.1)
    assert r.prior_width == pytest.approx(0.05)
    x = ps["inertia_factors.M0.product"]
    assert (x.lower, x.upper) == pytest.approx((0.0, 2.0))
    # every corner of the z bounds still builds (no unstable pitch inside the bounds)
    for sign in (-1, 1):
        m = sus.model.adjusted({"z_offsets_m": {n.split(".", 1)[1]: sign * 2e-3
                                                for n in ps if n.startswith("z_")}})
        assert m.n == 24


# ------------------------------------------------------------------ sampled FRF

def test_sampled_frf_is_the_discretized_model_at_z(sus):
    ch = top_channels(sus)
    f = _lines()[::5]
    d = sus.model.discretize(FS, ch, ch)
    z = np.exp(2j * np.pi * f / FS)
    ref = np.array([d.C @ np.linalg.solve(zk * np.eye(d.A.shape[0]) - d.A, d.B) for zk in z])
    got = sus.model.sampled_frequency_response(f, FS, ch, ch)
    diag = np.abs(np.einsum("fii->fi", ref))
    scale = np.sqrt(diag[:, :, None] * diag[:, None, :])
    # 1e-9 of the diagonal scale: round-off of the 48-state solve near Q = 1e6 poles
    # (measured 7e-12); the continuous FRF agrees the same way with fs -> None
    assert np.max(np.abs(got - ref) / scale) < 1e-9
    cont = sus.model.frequency_response(f, ch, ch)
    from quad_plant_sim.model import modal_frequency_response
    assert np.max(np.abs(modal_frequency_response(sus.model, f, ch, ch) - cont)
                  / scale) < 1e-9


def test_sampled_frf_matches_the_simulator_read_then_hold(sus):
    """Impulse response of PlantSimulator (ground and noise off) on a Q = 10 plant (so
    the record decays), its DFT against the sampled FRF: the simulator reads y[k], then
    holds u[k] over [k, k+1)."""
    fs = 64.0
    low_q = _build(replace(sus.spec, mechanical_q=10.0))
    sim = PlantSimulator(low_q, sus.geometry, fs, ground=False, sensor_noise=False)
    sens, act = sus.geometry.sensing_matrix(), sus.geometry.actuation_matrix()
    n = int(240 * fs)       # 240 s: the slowest mode (0.31 Hz, Q 10) decays e^-24
    f = np.array([0.2, 0.45, 1.0, 2.2, 5.0, 9.0])
    zk = np.exp(-2j * np.pi * f[:, None] * np.arange(n)[None, :] / fs)
    ref = low_q.sampled_frequency_response(f, fs, top_channels(sus), top_channels(sus))
    for j in (0, 4):        # L and P drives
        sim.reset()
        y = np.empty((n, 6))
        e = np.zeros(6)
        e[j] = 1.0
        for k in range(n):
            y[k] = sens @ sim.output()[0]
            sim.step(act @ e if k == 0 else np.zeros(6))
        dft = zk @ y            # (n_f, 6): column j of the FRF
        col = ref[:, :, j]
        scale = np.max(np.abs(col), axis=1, keepdims=True)
        # 1e-6: the truncated tail (e^-24 ~ 4e-11) and the osem round trip
        # (sensing @ T, 1e-15) are far below; a one-sample offset of the hold would be
        # an error of |1 - e^{-j w T}| = 2 % even at 0.2 Hz
        assert np.max(np.abs(dft - col) / scale) < 1e-6


# ------------------------------------------------------------------ FRF fit

@pytest.fixture(scope="module")
def frf_fit(sus, truth):
    f = _lines()
    ch = top_channels(sus)
    G = truth.sampled_frequency_response(f, FS, ch, ch)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        return fit_frf(sus, f, G, fs=FS)


def test_frf_fit_recovers_the_modes_noise_free(sus, truth, frf_fit):
    med, worst = _mode_errors(sus, frf_fit.model, truth)
    # the targets: 0.2 % (median) and 1 % (worst) over the 22 damped modes;
    # measured: median 1e-6, worst 8e-4 (nominal: 1.4e-4 and 4.1e-2)
    assert med < 2e-3 and worst < 1e-2
    n0 = _mode_errors(sus, sus.model, truth)
    assert worst < n0[1] / 10
    assert frf_fit.method == "frf" and frf_fit.sample_rate_hz == FS
    assert frf_fit.elapsed_s > 0 and frf_fit.iterations > 0
    # the z offsets, well identified, are recovered to a few % of their range
    tv = _flat_truth(truth)
    for name, p in frf_fit.parameters.items():
        assert p["lower"] <= p["value"] <= p["upper"]
        if name.startswith("z_offsets_m"):
            assert abs(p["value"] - tv[name]) < 0.05 * p["prior_width"]
    doc = frf_fit.to_dict()
    assert set(doc["parameters"]) == set(tv) and len(doc["modes"]) == 24
    assert all(m["frequency_stderr_hz"] >= 0 and m["q"] == pytest.approx(1e6, rel=1e-6)
               for m in doc["modes"])
    assert frf_fit.to_json().startswith("{")


def test_frf_fit_with_one_percent_noise(sus, truth):
    f = _lines()
    ch = top_channels(sus)
    G = truth.sampled_frequency_response(f, FS, ch, ch)
    rng = np.random.default_rng(20)
    std = 0.01 * np.abs(G)
    noise = (rng.standard_normal(G.shape) + 1j * rng.standard_normal(G.shape)) / np.sqrt(2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        res = fit_frf(sus, f, G + std * noise, std=std, fs=FS)
    med, worst = _mode_errors(sus, res.model, truth)
    assert med < 2e-3 and worst < 1e-2
    # Not the noise alone (rms 1): measured 14, from a few lines where a Q 1e6 pole of
    # the fit ends on the other side of the line from the truth's (a local minimum,
    # docs/ident.md); 30 is a regression bound, a fit stuck far away has > 50.
    assert res.residual_rms < 30
    assert all(np.isfinite(m["frequency_stderr_hz"]) for m in res.modes)


def test_frf_fit_refuses_bad_shapes_and_empty_data(sus):
    f = _lines()[:10]
    with pytest.raises(ValueError, match="expected shape"):
        fit_frf(sus, f, np.ones((10, 5, 6)))
    with pytest.raises(ValueError, match="no element carries signal"):
        fit_frf(sus, f, np.zeros((10, 6, 6)))
    with pytest.raises(ValueError, match="not a fit parameter"):
        fit_frf(sus, f, np.ones((10, 6, 6)), parameters=["z_offsets_m.SP-M0.lower"])


# ------------------------------------------------------------------ mode fit

def test_fit_modes_labelled_and_unlabelled(sus, truth):
    n = sus.damped_modes()
    meas = truth.frequencies_hz()[:n]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        lab = fit_modes(sus, meas, labels=list(range(n)))
        order = np.random.default_rng(3).permutation(n)
        unl = fit_modes(sus, meas[order])
        names = mode_names(sus.model)
        by_name = fit_modes(sus, meas[:5], labels=names[:5],
                            parameters=["z_offsets_m.M0-L1.upper",
                                        "z_offsets_m.L2-L3.lower"])
    for res in (lab, unl):
        med, worst = _mode_errors(sus, res.model, truth)
        # 22 frequencies, 16 parameters: exact frequencies are matched to 0.1 % of the
        # assumed 1e-3 sigma; measured median ~1e-7, worst < 1e-4
        assert med < 2e-3 and worst < 1e-2
        assert res.method == "modes"
    assert any("assignment" in note for note in unl.notes)
    assert set(by_name.parameters) == {"z_offsets_m.M0-L1.upper", "z_offsets_m.L2-L3.lower"}
    assert [m.get("measured_hz") for m in unl.modes[:n]] == pytest.approx(list(meas))
    with pytest.raises(ValueError, match="neither a mode index"):
        fit_modes(sus, meas[:2], labels=["X9", 0])
    with pytest.raises(ValueError, match="named twice"):
        fit_modes(sus, meas[:2], labels=[0, 0])


def test_unidentified_parameters_warn_and_stay_near_nominal(sus, truth):
    # one mode cannot determine 16 parameters: a warning, and the prior keeps every
    # parameter within a few prior widths (here all well inside one)
    with pytest.warns(FitWarning, match="condition number"):
        res = fit_modes(sus, truth.frequencies_hz()[:1], labels=[0])
    assert not res.identified
    for p in res.parameters.values():
        assert abs(p["value"] - p["nominal"]) < 2 * p["prior_width"]


# ------------------------------------------------------------------ fitted file

def test_fitted_file_loads_as_the_adjusted_model(sus, truth, tmp_path):
    out = write_fitted(sus, truth.perturbation, tmp_path / "fitted" / "quad_fitted.yaml",
                       provenance={"bag": "out/bringup-x/bag", "sample_rate_hz": FS})
    fitted = qsus.load(out)
    np.testing.assert_allclose(fitted.model.frequencies_hz(), truth.frequencies_hz(),
                               rtol=1e-12)     # the same build: round-off only
    np.testing.assert_array_equal(fitted.model.K, truth.K)
    assert fitted.fingerprint(FS) != sus.fingerprint(FS)
    assert fitted.fitted_from == sus.fingerprint(FS)
    assert fitted.nominal_fingerprint(512.0) == sus.fingerprint(512.0)
    assert sus.fitted_from is None and sus.adjustments is None
    assert fitted.osem_path == sus.osem_path
    assert fitted.designs_dir == sus.designs_dir
    text = out.read_text()
    assert "# aLIGO quadruple suspension" in text     # the nominal file's comments kept
    prov = fitted.spec.provenance
    assert prov["bag"] == "out/bringup-x/bag" and prov["tool"] == "quad_plant_sim.fit"
    assert prov["fitted_from"]["suspension"] == "quad_aligo.yaml"


def test_fitted_file_from_a_fit_result(sus, frf_fit, tmp_path):
    out = write_fitted(sus, frf_fit, tmp_path / "f.yaml")
    fitted = qsus.load(out)
    np.testing.assert_allclose(fitted.model.frequencies_hz(),
                               frf_fit.model.frequencies_hz(), rtol=1e-12)
    prov = fitted.spec.provenance
    assert prov["method"] == "frf" and prov["fitted_from"]["sample_rate_hz"] == FS
    assert set(prov["stderr"]) == set(frf_fit.parameters)


def _quad_doc():
    return yaml.safe_load(qsus.resolve_path("quad_aligo.yaml").read_text())


@pytest.mark.parametrize("edit, field", [
    (lambda s: s.update(fit_parameters={"z_offsets_m": {"M0-L1.upper": [1e-3, -1e-3]}}),
     r"fit_parameters\.z_offsets_m\.M0-L1\.upper: low"),
    (lambda s: s.update(fit_parameters={"z_offsets_m": {"M0-L1.upper": [1e-3, 2e-3]}}),
     r"fit_parameters\.z_offsets_m\.M0-L1\.upper: bounds .* exclude the nominal"),
    (lambda s: s.update(fit_parameters={"inertia_factors": {"M0": {"yaw": [0.9, 1.1]}}}),
     r"fit_parameters\.inertia_factors\.M0\.yaw: unknown factor"),
    (lambda s: s.update(fit_parameters={"masses": {}}), r"fit_parameters: unknown entries"),
    (lambda s: s.update(fit_parameters={}), r"fit_parameters: no parameters"),
    (lambda s: s.update(adjustments={"z_offsets_m": {"M0-L1.upper": "x"}}),
     r"adjustments\.z_offsets_m\.M0-L1\.upper: expected a number"),
    (lambda s: s.update(provenance={"fitted_from": {}}),
     r"provenance: given without adjustments"),
    (lambda s: s.update(adjustments={}, provenance={"fitted_from": {
        "suspension": "q", "fingerprint": "abc", "sample_rate_hz": 256}}),
     r"provenance\.fitted_from\.fingerprint: expected"),
    (lambda s: s.update(adjustments={}, provenance={"bagg": "x", "fitted_from": {
        "suspension": "q", "fingerprint": "sha256:0123456789abcdef", "sample_rate_hz": 256}}),
     r"provenance: unknown entries \['bagg'\]"),
])
def test_bad_fit_sections_are_refused(edit, field):
    doc = _quad_doc()
    edit(doc["suspension"])
    with pytest.raises(ConfigError, match=field):
        parse_suspension(doc)


def test_configured_fit_parameters_are_used(sus, truth, tmp_path):
    doc = _quad_doc()
    doc["suspension"]["fit_parameters"] = {
        "z_offsets_m": {"L2-L3.lower": [-2e-3, 2e-3]},
        "blade_frequency_factors": {"SP-M0": [0.9, 1.1]}}
    spec = parse_suspension(doc)
    assert [p.name for p in spec.fit_parameters] == [
        "z_offsets_m.L2-L3.lower", "blade_frequency_factors.SP-M0"]
    assert isinstance(spec.fit_parameters[1], FitParameter)


def test_edited_fitted_file_is_refused(sus, truth, tmp_path):
    out = write_fitted(sus, truth.perturbation, tmp_path / "f.yaml")
    doc = yaml.safe_load(out.read_text())
    doc = copy.deepcopy(doc)
    doc["suspension"]["loss"]["mechanical_q"] = 2.0e6     # in the fingerprint
    bad = tmp_path / "edited.yaml"
    bad.write_text(yaml.safe_dump(doc))
    with pytest.raises(ConfigError, match=r"provenance\.fitted_from\.fingerprint"):
        qsus.load(bad)


def test_q_continuation_reaches_the_exact_minimum_where_the_sphere_stage_stops_short(sus):
    """Noise-free data of perturbed(4): the fit from nominal with the low-Q stage lands
    on the truth (the residual is round-off); without it, the same data stop in a local
    minimum one line off on a mode (measured: worst mode 6e-4, residual rms 4.4)."""
    truth4 = sus.model.perturbed(4)
    f = _lines()
    ch = top_channels(sus)
    G = truth4.sampled_frequency_response(f, FS, ch, ch)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        res = fit_frf(sus, f, G, fs=FS)
    med, worst = _mode_errors(sus, res.model, truth4)
    # measured: worst 2.7e-8 (the optimiser's tolerance); 1e-5 is 60x below the local
    # minimum's 6e-4, so a fit that stops short fails here
    assert worst < 1e-5, worst
