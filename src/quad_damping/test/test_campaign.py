"""Tests of quad_damping.ident.campaign: the planning rules, the plan against the damping
node's parameters, and the offline run through the FRF estimator.

Pure (no ROS). Every signal is deterministic (seeded phases, a noise-free simulator), so
each check passes or fails the same way on every run.
"""

import math
import types

import numpy as np
import pytest

from quad_msgs_tools.conventions import DOFS
from quad_damping.control.excitation import ExcitationGenerator, ExcitationSpec
from quad_damping.control.registry import make_controller
from quad_damping.ident import campaign
from quad_damping.ident.campaign import (LINES_PER_GAP, RAMP_S, TRANSIENT_LEVEL, frf_from_records,
                                         plan_campaign, run_offline, slowest_decay_s, spec_of)
from quad_damping.nodes.parameters import (DAMPING_CHOICES, DAMPING_DEFAULTS, DAMPING_RANGES,
                                           DAMPING_RUNTIME)

FS = 256.0


@pytest.fixture(scope="module")
def quad():
    from quad_plant_sim import suspension as qsus
    return qsus.load("quad_aligo.yaml")


@pytest.fixture(scope="module")
def default_plan(quad):
    return plan_campaign(quad)


def _damped_freqs(sus):
    f = np.sort(np.asarray(sus.model.frequencies_hz(), dtype=float))
    return f[f < sus.damped_below_hz]


def _sus_with_model(sus, model):
    """What slowest_decay_s reads of a suspension, with another model in it."""
    return types.SimpleNamespace(model=model, geometry=sus.geometry,
                                 damped_below_hz=sus.damped_below_hz)


# ------------------------------------------------------------------ the rules
def test_default_quad_plan_follows_the_resolution_and_ringdown_rules(quad, default_plan):
    p = default_plan
    # resolution: computed here from the model, not from campaign.closest_gap_hz
    f = _damped_freqs(quad)
    assert f.size == 22                      # the quad's damped modes (below 6 Hz)
    gap = float(np.min(np.diff(f)))
    assert p.reasoning["gap_hz"] == pytest.approx(gap, rel=1e-12)
    n = 1 << math.ceil(math.log2(LINES_PER_GAP / gap * FS))
    assert n == 16384 and p.period_s == n / FS == 64.0     # the docstring's 64 s at 256 Hz
    # at least LINES_PER_GAP lines between the two closest modes
    assert gap * p.period_s >= LINES_PER_GAP
    # ringdown: tau of the velocity law's sampled loop on the nominal model
    tau = slowest_decay_s(quad, make_controller("velocity", FS))
    assert p.reasoning["tau_max_s"] == tau
    assert tau == pytest.approx(9.0, abs=0.05)          # the docstring's 9.0 s
    settle_s = tau * math.log(1.0 / TRANSIENT_LEVEL)
    assert p.reasoning["settle_s"] == pytest.approx(settle_s, rel=1e-12)
    assert p.settle_periods == math.ceil((settle_s + RAMP_S) / p.period_s) == 1
    assert p.periods == 3 and p.fs == FS and p.law == "velocity"
    assert p.duration_s == 6 * (1 + 3) * 64.0


def test_settle_periods_from_the_slowest_decay_when_the_period_is_short(quad):
    # with an 8 s period the ringdown (4 + 55.7 s) needs ceil(59.7 / 8) = 8 periods:
    # the rule, not the floor of one period, decides
    p = plan_campaign(quad, period_s=8, periods=2)
    tau = p.reasoning["tau_max_s"]
    want = math.ceil((RAMP_S + tau * math.log(1.0 / TRANSIENT_LEVEL)) / 8.0)
    assert p.settle_periods == want == 8
    assert p.duration_s == 6 * (8 + 2) * 8.0
    # a looser transient level settles sooner: ln(1/0.5) tau = 6.2 s -> 2 periods
    q = plan_campaign(quad, period_s=8, periods=2, transient_level=0.5)
    assert q.settle_periods == math.ceil((RAMP_S + tau * math.log(2.0)) / 8.0) == 2


def test_sequential_records_one_dof_each_with_distinct_seeds(default_plan, quad):
    recs = default_plan.records
    assert [r["excitation_dofs"] for r in recs] == list(DOFS)
    assert [r["excitation_seed"] for r in recs] == list(range(6))
    assert not any(r["excitation_orthogonal"] for r in recs)
    assert all(r["excitation"] == "multisine" and r["excitation_period_s"] == 64.0
               and r["excitation_settle_periods"] == 1 and r["excitation_periods"] == 3
               for r in recs)
    p = plan_campaign(quad, seed=7, dofs=("P", "L"), periods=2)
    assert [(r["excitation_dofs"], r["excitation_seed"]) for r in p.records] == \
        [("P", 7), ("L", 8)]
    assert p.duration_s == 2 * (1 + 2) * 64.0


def test_orthogonal_one_record_all_dofs_six_times_longer_period(quad):
    # 6 DOFs on interleaved lines: each DOF's lines are 6x sparser, so T_p is rounded
    # up from 6 x 1.5 / gap (330 s) to 2^17 samples = 512 s; 4 x 512 s > 1800 s
    with pytest.raises(ValueError, match=r"campaign of 2048 s .* longer than max_duration_s=1800"):
        plan_campaign(quad, mode="orthogonal")
    p = plan_campaign(quad, mode="orthogonal", max_duration_s=3000)
    gap = float(np.min(np.diff(_damped_freqs(quad))))
    assert p.period_s == (1 << math.ceil(math.log2(6 * LINES_PER_GAP / gap * FS))) / FS == 512.0
    assert len(p.records) == 1
    r = p.records[0]
    assert r["excitation_dofs"] == ",".join(DOFS) and r["excitation_orthogonal"] is True
    assert p.duration_s == (p.settle_periods + 3) * 512.0
    assert p.reasoning["per_dof_resolution_hz"] == pytest.approx(6 / 512.0)
    gen = ExcitationGenerator(spec_of(r), FS)
    bins = gen.lines_bins
    assert sorted(bins) == sorted(DOFS)
    allb = np.concatenate(list(bins.values()))
    assert allb.size == np.unique(allb).size          # disjoint line sets


# ----------------------------------------------------------------- refusals
@pytest.mark.parametrize("kw, match", [
    ({"periods": 1}, r"periods must be >= 2"),
    ({"mode": "zipper"}, r"mode must be 'sequential' or 'orthogonal'"),
    ({"dofs": ("L", "Q")}, r"dofs must be a non-empty subset"),
    ({"dofs": ()}, r"dofs must be a non-empty subset"),
    ({"periods": 50}, r"campaign of \d+ s \(6 record\(s\) x \(1 settle \+ 50 measured\) x 64 s\) "
                      r"is longer than max_duration_s=1800"),
    ({"max_duration_s": 1000}, r"longer than max_duration_s=1000"),
    # the undamped loop: tau ~ 1e6 s, so its settling alone is refused as too long
    ({"law": "off"}, r"longer than max_duration_s"),
    # what the node would refuse is refused when planning
    ({"period_s": 0}, r"period_s must be a finite number of at least one sample"),
    ({"period_s": float("inf")}, r"period_s must be a finite number"),
    ({"period_s": 2}, r"ramp_s 4 s is longer than one period"),
    ({"band_hz": (5.0, 1.0)}, r"0 < lo < hi"),
    ({"band_hz": (1.0, 200.0)}, r"below fs/2"),
    ({"amplitude": -1.0}, r"amplitude must be a finite number > 0"),
    ({"budget_fraction": 1.0}, r"budget_fraction must be a number in \(0, 1\)"),
])
def test_bad_plans_are_refused_with_a_reason(quad, kw, match):
    with pytest.raises(ValueError, match=match) as e:
        plan_campaign(quad, **kw)
    assert "\n" not in str(e.value)


def test_an_unstable_measuring_loop_is_refused(quad, monkeypatch):
    monkeypatch.setattr(campaign, "slowest_decay_s", lambda sus, law: math.inf)
    with pytest.raises(ValueError, match=r"measuring law 'velocity' is unstable on"):
        plan_campaign(quad)


def test_slowest_decay_is_inf_for_a_really_unstable_loop(quad):
    # the modal law designed on the nominal quad, on the first perturbed draw of the
    # robustness study whose continuous closed loop is unstable (found, not assumed)
    from quad_damping.control import modal
    from quad_damping.design.robustness import STABILITY_TOL, closed_loop_poles, trial_rngs
    ctrl = modal.design_modal(quad.model).closed_controller_ss()
    for rng in trial_rngs(0, 20, 0):
        m = quad.model.perturbed(rng)
        if closed_loop_poles(m, ctrl).real.max() > STABILITY_TOL:
            break
    else:
        pytest.fail("no unstable draw among 20 (the study finds ~25 %)")
    law = make_controller("modal", FS)
    assert math.isfinite(slowest_decay_s(quad, law))          # nominal: stable
    assert slowest_decay_s(_sus_with_model(quad, m), law) == math.inf


# ------------------------------------------------------- plan vs the node
def test_records_are_damping_node_parameters_of_the_declared_types(default_plan, quad):
    declared = {k for k in DAMPING_RUNTIME if k.startswith("excitation")}
    orth = plan_campaign(quad, mode="orthogonal", max_duration_s=3000).records
    for rec in default_plan.records + orth:
        assert set(rec) <= set(DAMPING_RUNTIME), set(rec) - set(DAMPING_RUNTIME)
        # the plan sets every excitation parameter but the shaping (the node's own
        # setting, flat by default): a parameter added to the node shows up here
        assert declared - set(rec) == {"excitation_shaping"}
        for k, v in rec.items():
            # ROS parameters are typed: a float parameter refuses an int and vice versa
            d = DAMPING_DEFAULTS[k]
            assert type(v) is type(d), (k, v, d)
            if isinstance(v, list):
                assert all(type(x) is type(d[0]) for x in v), (k, v)
            if k in DAMPING_RANGES:
                lo, hi = DAMPING_RANGES[k]
                assert lo <= v <= hi, (k, v)
            if k in DAMPING_CHOICES:
                assert v in DAMPING_CHOICES[k], (k, v)


def test_spec_of_maps_the_record_to_a_valid_spec(default_plan):
    for i, rec in enumerate(default_plan.records):
        spec = spec_of(rec)
        assert isinstance(spec, ExcitationSpec)
        assert spec.validate(FS) is spec
        assert spec.kind == "multisine" and spec.dofs == (DOFS[i],)
        assert spec.band_hz == (0.1, 10.0) and spec.period_s == 64.0
        assert (spec.periods, spec.settle_periods, spec.seed) == (3, 1, i)
        assert spec.ramp_s == RAMP_S and spec.orthogonal is False
        gen = ExcitationGenerator(spec, FS)
        f = np.asarray(gen.lines_hz[DOFS[i]])
        # every bin of 1/64 Hz in [0.1, 10] Hz: 7/64 .. 640/64
        assert f.size == 640 - 7 + 1 and f.min() >= 0.1 and f.max() <= 10.0
    with pytest.raises(ValueError, match="unknown excitation setting"):
        spec_of(dict(default_plan.records[0], excitation_bogus=1))


def test_plan_json_is_plain_and_complete(default_plan):
    import json
    doc = json.loads(json.dumps(default_plan.to_json()))
    assert doc["records"] == default_plan.records
    assert doc["period_s"] == 64.0 and doc["duration_s"] == 1536.0
    assert set(doc["reasoning"]) >= {"tau_max_s", "settle_s", "gap_hz", "rule"}


# ------------------------------------------------------------ offline run
def _matrices(geo):
    return (geo.actuation_matrix(np.zeros((6, 6))), geo.sensing_matrix(np.zeros((6, 6))),
            geo.euler_to_osem())


@pytest.fixture(scope="module")
def offline(quad):
    """A short noise-free campaign on a perturbed quad with the velocity law closed."""
    from quad_plant_sim.simulator import PlantSimulator
    true = quad.model.perturbed(4)
    plan = plan_campaign(quad, period_s=8, periods=2, band_hz=(0.5, 5.0))
    plant = PlantSimulator(true, quad.geometry, FS, ground=False, sensor_noise=False)
    A, S, T = _matrices(quad.geometry)
    recs = run_offline(plan, plant, make_controller("velocity", FS), A, S, T.T,
                       output_limit_n=0.1)
    return types.SimpleNamespace(true=true, plan=plan, recs=recs, T=T,
                                 frf=frf_from_records(recs, FS))


def test_offline_records_carry_the_generators_metadata(offline):
    plan, recs = offline.plan, offline.recs
    assert [r["params"] for r in recs] == plan.records
    for r, d in zip(recs, DOFS):
        m = r["meta"]
        assert m["dofs"] == [d] and m["period_samples"] == 8 * 256
        assert m["settle_periods"] == plan.settle_periods == 8 and m["periods"] == 2
        n = (8 + 2) * 2048 + int(RAMP_S * FS)
        assert r["u"].shape == r["y"].shape == (n, 6) == (m["n_total"], 6)


def test_offline_frf_matches_the_true_sampled_plant_not_the_nominal(offline, quad):
    from quad_damping.ident.frf import sampled_plant_frf
    frf, true = offline.frf, offline.true
    # the lines: every 1/8 Hz bin of 0.5-5 Hz, each solved from the six records
    assert np.allclose(frf.freqs_hz, np.arange(4, 41) / 8.0)
    Gt = sampled_plant_frf(true, frf.freqs_hz, FS)
    Gn = sampled_plant_frf(quad.model, frf.freqs_hz, FS)
    dt = np.abs(np.einsum("fii->fi", Gt))
    scale = np.sqrt(dt[:, :, None] * dt[:, None, :])     # per element, sqrt|G_oo G_ii|
    err = np.abs(frf.G - Gt) / scale
    # Noise-free, so the only error is what is left of the switch-on transient at the
    # first measured sample: it decays as exp(-t / tau) with tau the slowest damped
    # mode of the velocity law's loop on the *true* plant, from the end of the ramp to
    # the end of the settle periods. Its start is at most of the order of the steady
    # response (a mode switched on at its own frequency), the ramp makes it smaller,
    # and averaging over the measured periods only lowers it further; the factor 10
    # leaves room for the 6x6 inversion mixing the records (measured: 2.4e-3 against
    # a bound of 1.2e-2 (tau 8.95 s), i.e. ~2x the decay factor). The nominal model is off by O(1)
    # at the moved modes, far outside this.
    tau = slowest_decay_s(_sus_with_model(quad, true), make_controller("velocity", FS))
    t_free = offline.plan.settle_periods * offline.plan.period_s - RAMP_S
    bound = 10.0 * math.exp(-t_free / tau)
    assert 5e-3 < bound < 3e-2, bound                 # tau ~ 9 s, t_free = 60 s
    assert np.max(err) < bound, np.max(err)
    # the nominal model near the modes the perturbation moved: the diagonal lines
    # where it is > 10 % off the truth (the V column is not perturbed)
    rel_n = np.abs(np.einsum("fii->fi", Gn - Gt)) / dt
    rel_e = np.abs(np.einsum("fii->fi", frf.G - Gt)) / dt
    moved = rel_n > 0.1
    assert moved.sum() >= 5 and moved[:, [1, 3, 4]].any(axis=0).all()   # T, R, P lines
    assert np.all(rel_e[moved] < bound)
    # far closer to the truth than the nominal is (measured: 1.7e-3 of its error; 0.05
    # still fails an estimate that is only a partial step from nominal to true)
    assert np.all(rel_e[moved] < 0.05 * rel_n[moved])


def test_offline_drive_respects_the_output_limit(offline):
    T = offline.T
    for r in offline.recs:
        coil = r["u"] @ np.linalg.inv(T)                 # u = T.T f  ->  f
        assert r["clipped"] == 0
        # the law's velocity drive plus an excitation capped at 0.5 x 0.1 N
        assert np.max(np.abs(coil)) <= 0.1 * (1 + 1e-9)
        assert np.max(np.abs(coil)) > 1e-3               # it did drive


class _ConstantLaw:
    """A stand-in law: the same coil forces every sample."""

    def __init__(self, value):
        self.value = np.asarray(value, dtype=float)

    def step(self, y):
        return self.value.copy()


def test_offline_clips_the_total_drive_and_counts_the_clipped_samples(quad):
    from quad_plant_sim.simulator import PlantSimulator
    lim = 0.1
    plan = plan_campaign(quad, period_s=8, periods=2, band_hz=(0.5, 5.0), dofs=("L",))
    plant = PlantSimulator(quad.model, quad.geometry, FS, ground=False, sensor_noise=False)
    A, S, T = _matrices(quad.geometry)
    # 0.08 N on every coil plus an excitation of peak 0.05 N: over the limit now and then
    c = np.full(6, 0.08)
    rec, = run_offline(plan, plant, _ConstantLaw(c), A, S, T.T, output_limit_n=lim)
    gen = ExcitationGenerator(spec_of(plan.records[0]), FS, actuation=A,
                              coil_budget_n=0.5 * lim)
    raw = c + gen.record() @ A.T
    want = np.clip(raw, -lim, lim)
    coil = rec["u"] @ np.linalg.inv(T)
    # the conversion back through inv(T) (cond ~ 10-20) costs ~1e-16 x cond
    assert np.max(np.abs(coil - want)) < 1e-12
    n_over = int(np.sum(np.any(np.abs(raw) > lim, axis=1)))
    assert 0 < n_over < raw.shape[0] and rec["clipped"] == n_over
