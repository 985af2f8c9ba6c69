"""End to end (issue 17): a noise-only closed-loop run, reviewed, equals the noise budget.

The run is :func:`quad_damping.design.closedloop.simulate`: the simulator core and the
discrete laws in the damping node's call order, the code path of a lockstep ROS run
(``test/test_ros_lockstep_equivalence.py`` proves the two bit-identical). Ground motion
and OSEM noise on, no kick, no switch, 1400 s at the suite's 256 Hz; the first 200 s
are the start-up transient (the run starts on the quasi-static ground response and the
slowest damped modes, 1/e in 37-75 s, take that long to reach their noise level) and
are excluded like any transient.

The measured test-mass ASD (:func:`quad_msgs_tools.review.spectrum.hdr_spectrum`, the
estimator quad-review uses: differencing pre-whitening, 256 s Hann segments) must equal
the budget's total (``quad-design budget``, the sampled loop at 256 Hz) within a factor
1.5 in every 1/10-decade band from 0.1 to 20 Hz and every DOF where the budget is above
the estimator's floor, and at 10 Hz in x. Bands whose budget power is mostly the
undamped 8.76 Hz bounce or 12.47 Hz roll line (decay times 7-10 h, so not rung up in
20 min) are not judged: the stationary budget does not describe them in such a run.
"""

import numpy as np
import pytest

from quad_msgs_tools.review.spectrum import hdr_spectrum

pytestmark = pytest.mark.slow

FS = 256.0
DURATION_S = 1800.0
START_S = 200.0
SEED = 12
FACTOR = 1.5


_RUNS = {}


def _simulate(law):
    if law not in _RUNS:
        from quad_damping.design import closedloop
        _RUNS[law] = closedloop.simulate(law, DURATION_S, FS, seed=SEED)
    return _RUNS[law]


def _run(law):
    r = _simulate(law)
    idx = [r.truth_names.index(f"L3.{d}") for d in "LTVRPY"]
    return r.truth[int(START_S * FS):, idx]


def _write_bag(path, law, r):
    """The run as the recorder would write it: truth and osem at every sample, the
    state and the law / gain state the damping node announces at the start."""
    import json

    from quad_msgs_tools.bag import BagWriter, typestore
    from quad_msgs_tools.conventions import OSEM_NAMES
    from quad_msgs_tools.messages import JointStateBatchEncoder
    ts = typestore()

    def string(text):
        return bytes(ts.serialize_cdr(ts.types["std_msgs/msg/String"](data=text),
                                      "std_msgs/msg/String"))
    stamps = np.round(np.arange(r.t.size) * (1e9 / FS)).astype(np.int64)
    enc_t = JointStateBatchEncoder(r.truth_names, "position")
    enc_o = JointStateBatchEncoder(OSEM_NAMES, "position")
    with BagWriter(path) as w:
        w.add_topic("/quad/truth", "sensor_msgs/msg/JointState")
        w.add_topic("/quad/osem", "sensor_msgs/msg/JointState")
        w.add_topic("/quad/events", "std_msgs/msg/String")
        for e in ({"type": "state", "t": 0.0, "from": "SAFE", "to": "DAMPING"},
                  {"type": "law_switch", "t": 0.0, "from": "off", "to": law, "ramp_time_s": 0.0},
                  {"type": "gain_state", "t": 0.0, "from": "safe", "to": "damping"}):
            w.write("/quad/events", 0, string(json.dumps(e)))
        step = 4096
        for a in range(0, stamps.size, step):
            s = stamps[a:a + step]
            for raw_o, raw_t, ns in zip(enc_o.encode(s, r.osem[a:a + step]),
                                        enc_t.encode(s, r.truth[a:a + step]), s):
                w.write("/quad/osem", int(ns), raw_o)
                w.write("/quad/truth", int(ns) + 1, raw_t)


@pytest.mark.parametrize("law", ["simple", "modal"])
def test_noise_only_run_equals_the_budget(law):
    from quad_damping.design import budget as bd
    x = _run(law)
    h = hdr_spectrum(x, FS)
    assert h.segment_s == 256.0 and h.n_segments == 11
    b = bd.compute_budget(law, fs=FS)
    edges = bd.band_edges()
    bands = b.bands(edges)
    judged = np.zeros(6, int)
    worst = []
    for j, name in enumerate(b.outputs):
        for i, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
            if lo >= 20.0:
                break
            if bands["line_fraction"][i, j] > 0.1:
                continue
            m = h.band(lo, hi)
            budget = bands["total_without_lines"][i, j]
            if budget < h.resolve_factor * m["floor"][j]:
                continue                       # the budget is below what the data resolve
            # 6-260 bins x 11 segments per band. The lowest band (6 bins) scatters most:
            # over seeds 11-16 (1400 s runs) its ratio ranged 0.84-1.44 (P), 1.07-1.24
            # (L: +14 % mean, the Hann main lobe smearing the steep rise below 0.1 Hz);
            # above 0.2 Hz within 0.8-1.25. The simulator's round-off adds 2-3e-23 m/rtHz
            # in x above 20 Hz (docs/budget.md), 2 x below the budget at 19-24 Hz
            r = m["asd"][j] / budget
            worst.append((abs(np.log(r)), name, lo, r))
            assert 1 / FACTOR <= r <= FACTOR, (name, lo, hi, r)
            judged[j] += 1
    # the check is not vacuous: most bands of every DOF are judged
    assert np.all(judged >= 20), judged
    # 10 Hz in x: the same narrow band the review reports
    lo, hi = b.at_hz * (1 - b.at_rel), b.at_hz * (1 + b.at_rel)
    m = h.band(lo, hi)
    want = np.sqrt(b.band_mean(lo, hi)[0])
    assert m["resolved"][0]
    assert 1 / FACTOR <= m["asd"][0] / want <= FACTOR, (m["asd"][0], want)
    print(f"{law}: x at 10 Hz measured {m['asd'][0]:.3e}, budget {want:.3e}; "
          f"worst band {max(worst)[1:]}")


@pytest.mark.parametrize("law", ["simple", "modal"])
def test_quad_review_with_the_budget_file(tmp_path, law, capsys):
    """The same run through a bag, `quad-design budget --json` and `quad-review --budget`."""
    import copy
    import json

    from quad_msgs_tools.review import load_review_config, review_bag
    from quad_msgs_tools.review.budget import BudgetSet, load_budgets
    from quad_msgs_tools.review.cli import main as review_main
    from quad_damping.design import cli as design_cli
    r = _simulate(law)
    bag = tmp_path / "bag"
    _write_bag(bag, law, r)
    out = tmp_path / "budget.json"
    assert design_cli.main(["budget", "--law", law, "--fs", str(FS), "--out", str(out)]) == 0
    assert f"noise budget: law {law}" in capsys.readouterr().out
    cfg = copy.deepcopy(load_review_config())
    cfg["noise_spectrum"]["exclude"]["start_s"] = START_S      # the start-up transient
    res, _ = review_bag(bag, config=cfg, budgets=BudgetSet(load_budgets(out)))
    (cmp,) = res["budget_comparison"]
    assert (cmp["state"], cmp["law"], cmp["gain_state"]) == ("DAMPING", law, "damping")
    assert cmp["budget"]["law"] == law and cmp["budget"]["sample_rate_hz"] == FS
    assert cmp["n_segments"] == 11 and cmp["segment_s"] == 256.0
    for name, d in cmp["budget_ratio"].items():
        n = 0
        for band in d["bands"]:
            if band["lo_hz"] >= 20.0 or band["line"] or band["ratio"] is None:
                continue
            if band["budget"] < cfg["noise_spectrum"]["resolve_factor"] * band["floor"]:
                continue
            assert 1 / FACTOR <= band["ratio"] <= FACTOR, (name, band)
            n += 1
        assert n >= 20, (name, n)
    at = cmp["budget_ratio"]["L3.L"]["at_10hz"]
    assert not at["below_floor"] and 1 / FACTOR <= at["ratio"] <= FACTOR
    tm = res["asd_at_10hz"]["DAMPING"]["testmass"]
    assert tm["L3.L"] == pytest.approx(at["measured"], rel=1e-12)
    # the command line, the report and the strict JSON
    rep = tmp_path / "report"
    cfg_file = tmp_path / "review.yaml"
    import yaml
    cfg_file.write_text(yaml.safe_dump({"review": cfg}))
    assert review_main([str(bag), "--budget", str(out), "--config", str(cfg_file), "--json",
                        "--report", str(rep), "--progress", "off"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["budget_comparison"][0]["budget_ratio"]["L3.L"]["at_10hz"]["ratio"] == \
        pytest.approx(at["ratio"], rel=1e-9)
    page = (rep / "index.html").read_text()
    assert "Noise budget" in page and "budget_00.png" in {p.name for p in rep.iterdir()}
    if law != "simple":
        return
    # the two other ways to hand the budget over: `quad-review --budget` asks the
    # quad-design program (a process, no import), and `quad-design budget --review`
    # computes the budgets itself and calls the review; both the same numbers as the file
    assert review_main([str(bag), "--budget", "--config", str(cfg_file), "--json",
                        "--progress", "off"]) == 0
    doc2 = json.loads(capsys.readouterr().out)
    assert doc2["budget_comparison"][0]["budget_ratio"]["L3.L"]["at_10hz"]["ratio"] == \
        pytest.approx(at["ratio"], rel=1e-9)
    assert design_cli.main(["budget", "--review", str(bag), "--json"]) == 0
    doc3 = json.loads(capsys.readouterr().out)
    (c3,) = doc3["budget_comparison"]
    assert c3["budget"]["law"] == law and c3["budget_ratio"]["L3.L"]["at_10hz"]["ratio"]
