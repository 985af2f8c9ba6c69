"""Tests of ``quad-ident fit-modes`` and ``quad-ident fit`` (quad_damping.ident.cli): the
fitted suspension file they write, its provenance, and the one-line refusals.

Pure (no ROS): the bag for ``fit`` is written with the suite's own BagWriter from an
offline campaign (quad_damping.ident.campaign.run_offline) on a noise-free perturbed
simulator, so every number is deterministic.
"""

import json

import numpy as np
import pytest

from quad_damping.ident import cli

FS = 256.0
#: fit_modes' default relative standard deviation of a measured mode frequency
#: (quad_plant_sim.fit.DEFAULT_SIGMA_REL_HZ): the accuracy the mode fit is asked for.
SIGMA_REL = 1e-3


@pytest.fixture(scope="module")
def quad():
    from quad_plant_sim import suspension as qsus
    return qsus.load("quad_aligo.yaml")


def _damped(model, n):
    return np.sort(np.asarray(model.frequencies_hz(), dtype=float))[:n]


def _main_json(capsys, argv):
    rc = cli.main(argv)
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def _refused(capsys, argv, match):
    rc = cli.main(argv)
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    assert err.startswith("quad-ident: ") and err.count("\n") == 1, err
    assert match in err, err


# ----------------------------------------------------------------- fit-modes
@pytest.fixture(scope="module")
def truth(quad):
    true = quad.model.perturbed(4)
    n = quad.damped_modes()
    return true, n, _damped(true, n)


@pytest.mark.parametrize("form", ["unlabelled", "labelled"])
def test_fit_modes_writes_a_fitted_file_with_the_truths_modes(tmp_path, capsys, quad, truth,
                                                              form):
    from quad_plant_sim import suspension as qsus
    from quad_plant_sim.fit import mode_names
    true, n, f_true = truth
    assert n == 22
    rng = np.random.default_rng(11)
    order = rng.permutation(n)                        # shuffled: the file order means nothing
    if form == "unlabelled":
        doc = [float(f_true[i]) for i in order]
    else:
        # labels as indices and as names, mixed (both forms are documented)
        names = mode_names(quad.model)
        doc = [{"f_hz": float(f_true[i]), "mode": int(i) if k % 2 else names[i]}
               for k, i in enumerate(order)]
    (tmp_path / "modes.json").write_text(json.dumps(doc))
    out = tmp_path / "fitted" / "FITTED.yaml"
    res = _main_json(capsys, ["fit-modes", str(tmp_path / "modes.json"), "--out", str(out),
                              "--json"])
    assert res["method"] == "modes" and res["fitted"] == str(out.resolve())
    assert res["data_points"] == n
    fitted = qsus.load(out)
    f_fit = _damped(fitted.model, n)
    err = np.abs(f_fit / f_true - 1.0)
    nominal_err = np.abs(_damped(quad.model, n) / f_true - 1.0)
    # The nominal model is 18 % off at worst on this draw; the fit from the 22
    # frequencies is asked for SIGMA_REL per mode (measured: 4.2e-4 worst, 1.2e-5
    # median; the prior toward nominal keeps it from reaching 0).
    assert nominal_err.max() > 0.1
    assert err.max() < SIGMA_REL, err.max()
    assert np.median(err) < 0.1 * SIGMA_REL
    # The file's model is the fit's model (same adjustments, rebuilt from the file):
    # its modes are those the fit reports, and its misfit obeys the reported rms,
    # max |r| <= sqrt(n) rms with r = (f / f_meas - 1) / SIGMA_REL
    reported = np.array([m["frequency_hz"] for m in res["modes"]])[:n]
    assert np.allclose(f_fit, reported, rtol=1e-12, atol=0)
    assert err.max() <= np.sqrt(n) * res["residual_rms"] * SIGMA_REL * (1 + 1e-9)
    # provenance: fitted from the nominal quad, its fingerprint at the suite's rate
    assert fitted.adjustments is not None and fitted.fitted_from_rate_hz == FS
    assert fitted.fitted_from == quad.fingerprint(FS) == fitted.nominal_fingerprint(FS)
    assert fitted.fingerprint(FS) != quad.fingerprint(FS)      # the adjustments count


def test_fit_modes_text_and_no_out(tmp_path, capsys, truth):
    _, n, f_true = truth
    (tmp_path / "m.json").write_text(json.dumps({"modes": [float(x) for x in f_true[:8]]}))
    assert cli.main(["fit-modes", str(tmp_path / "m.json")]) == 0
    text = capsys.readouterr().out
    assert text.startswith("modes fit: residual rms") and "wrote" not in text
    assert list(tmp_path.iterdir()) == [tmp_path / "m.json"]       # nothing written


@pytest.mark.parametrize("content, match", [
    ('{"f": 1.0}', "expected a non-empty JSON list"),
    ("[]", "expected a non-empty JSON list"),
    ("[0.5, -0.7]", "every frequency must be a finite number > 0 Hz"),
    ("[0.5, 0.0]", "every frequency must be a finite number > 0 Hz"),
    ('[0.5, {"f_hz": 0.7, "mode": 3}]', "label every mode or none"),
    ('[0.5, "0.7"]', "modes[1] must be a number [Hz]"),
    ('[0.5, true]', "modes[1] must be a number [Hz]"),
    ('[{"f_hz": 0.5, "mode": 99}]', "mode index 99 out of range"),
    ('[{"f_hz": 0.5, "mode": 1}, {"f_hz": 0.6, "mode": 1}]', "a model mode is named twice"),
    ("[0.5, ", "cannot read a JSON list of modes"),
])
def test_fit_modes_malformed_input_exits_2_with_one_line(tmp_path, capsys, content, match):
    p = tmp_path / "MODES.json"
    p.write_text(content)
    out = tmp_path / "FITTED.yaml"
    _refused(capsys, ["fit-modes", str(p), "--out", str(out)], match)
    assert not out.exists()


def test_fit_modes_missing_file_exits_2(tmp_path, capsys):
    _refused(capsys, ["fit-modes", str(tmp_path / "none.json")], "cannot read")


# ----------------------------------------------------------------------- fit
def write_campaign_bag(path, records, geometry, fs=FS):
    """A suite-like bag of run_offline records: osem (JointState position) and drive
    (JointState effort, stamped with the osem sample it answers) back to back, each
    record opened by the damping node's start event (the generator's metadata, stamped
    with its first sample) and closed by its end event (stamped, as the node does, with
    the last excited sample: the next record's start is a later sample)."""
    from quad_msgs_tools.bag import BagWriter
    from quad_msgs_tools.conventions import OSEM_NAMES
    from quad_msgs_tools.messages import JointStateBatchEncoder, json_to_string
    T = geometry.euler_to_osem()
    enc_o = JointStateBatchEncoder(OSEM_NAMES, "position")
    enc_d = JointStateBatchEncoder(OSEM_NAMES, "effort")
    t0, dt = 2_000_000_000, int(round(1e9 / fs))
    k0 = 16                                     # a few quiet samples before the first record
    with BagWriter(path) as w:
        w.add_topic("/quad/osem", "sensor_msgs/msg/JointState")
        w.add_topic("/quad/drive", "sensor_msgs/msg/JointState")
        w.add_topic("/quad/events", "std_msgs/msg/String")
        quiet = np.arange(k0)
        segs = [(quiet, np.zeros((k0, 6)), np.zeros((k0, 6)), None)]
        for r in records:
            n = r["u"].shape[0]
            segs.append((np.arange(k0, k0 + n), r["y"] @ T.T, r["u"] @ np.linalg.inv(T),
                         r["meta"]))
            k0 += n
        for idx, osem, coil, meta in segs:
            stamps = t0 + idx * dt
            if meta is not None:
                w.write_message("/quad/events", int(stamps[0]) - 1, json_to_string(
                    dict(meta, type="excitation", state="start", t=stamps[0] * 1e-9)))
            for s, ro, rd in zip(stamps, enc_o.encode(stamps, osem), enc_d.encode(stamps, coil)):
                w.write("/quad/osem", int(s), ro)
                w.write("/quad/drive", int(s) + 1000, rd)
            if meta is not None:
                w.write_message("/quad/events", int(stamps[-1]) + 2, json_to_string(
                    {"type": "excitation", "state": "end", "t": stamps[-1] * 1e-9}))
    return path


@pytest.fixture(scope="module")
def campaign_bag(tmp_path_factory, quad):
    """A short six-record campaign on perturbed(4): 4 s periods, 3 settle + 2 measured,
    1/4 Hz lines over 0.5-5 Hz (accuracy is not the point here: test_fit.py and
    test_campaign.py cover it)."""
    from quad_plant_sim.simulator import PlantSimulator
    from quad_damping.control.registry import make_controller
    from quad_damping.ident.campaign import plan_campaign, run_offline
    geo = quad.geometry
    plan = plan_campaign(quad, period_s=4, periods=2, band_hz=(0.5, 5.0), ramp_s=2.0,
                         transient_level=0.5)
    true = quad.model.perturbed(4)
    plant = PlantSimulator(true, geo, FS, ground=False, sensor_noise=False)
    recs = run_offline(plan, plant, make_controller("velocity", FS),
                       geo.actuation_matrix(np.zeros((6, 6))),
                       geo.sensing_matrix(np.zeros((6, 6))), geo.euler_to_osem().T)
    bag = write_campaign_bag(tmp_path_factory.mktemp("fitbag") / "bag", recs, geo)
    return bag, true, plan


def test_fit_bag_json_writes_a_loadable_fitted_file(tmp_path, capsys, quad, campaign_bag):
    from quad_plant_sim import suspension as qsus
    bag, true, plan = campaign_bag
    out = tmp_path / "FITTED.yaml"
    res = _main_json(capsys, ["fit", str(bag), "--out", str(out), "--json"])
    assert res["method"] == "frf" and res["fitted"] == str(out.resolve())
    # 1/4 Hz bins 2..20 of the 4 s period, all six records cut from the bag
    assert res["frf"] == {"lines": 19, "records": 6}
    assert res["sample_rate_hz"] == pytest.approx(FS, rel=1e-9)
    fitted = qsus.load(out)
    assert fitted.fitted_from == quad.fingerprint(fitted.fitted_from_rate_hz)
    assert fitted.fitted_from_rate_hz == pytest.approx(FS, rel=1e-9)
    assert fitted.spec.provenance["bag"] == str(bag)
    # the written adjustments are the fit's (the file's model is rebuilt from them)
    f_fit = _damped(fitted.model, 22)
    reported = np.array([m["frequency_hz"] for m in res["modes"]])[:22]
    assert np.allclose(f_fit, reported, rtol=1e-12, atol=0)
    # coarse sanity only: closer to the truth than the nominal is, in the median
    f_true = _damped(true, 22)
    assert np.median(np.abs(f_fit / f_true - 1)) < np.median(
        np.abs(_damped(quad.model, 22) / f_true - 1))


def test_fit_bag_text_and_refusals(tmp_path, capsys, campaign_bag):
    bag, _, _ = campaign_bag
    out = tmp_path / "F.yaml"
    assert cli.main(["fit", str(bag), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("frf fit: residual rms") and f"wrote {out.resolve()}" in text
    _refused(capsys, ["fit", str(tmp_path / "missing"), "--out", str(tmp_path / "G.yaml")],
             "does not exist")
    assert not (tmp_path / "G.yaml").exists()
    _refused(capsys, ["fit", str(bag), "--out", str(tmp_path / "H.yaml"), "--suspension",
                      "nosuch_suspension.yaml"], "no such suspension")
